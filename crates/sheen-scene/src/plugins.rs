//! Compiled procedurals (rib.md §8.12): `Procedural "DynamicLoad"`
//! plug-ins, and the subdivide functions a program hands to `RiProcedural`
//! — foreign code that calls the RenderMan Interface back while it runs.
//!
//! A plug-in is a shared library found along the procedural search path
//! (`.so` added to a name without it, as PRMan does) and opened once per
//! scene, with every symbol resolved at once: a plug-in that calls an `Ri…`
//! procedure the process does not have fails to load (one message) rather
//! than killing the process at the call. Its entry points have the RI 3.2 /
//! PRMan signatures: `RtPointer ConvertParameters(RtString paramstr)` when
//! the request is read, `RtVoid Subdivide(RtPointer data, RtFloat detail)`,
//! `RtVoid Free(RtPointer data)`. Like the other procedurals, one whose
//! bound the camera cannot see is never loaded or subdivided; one that is
//! seen is subdivided at once, inside an attribute block, with the raster
//! area of its bound as the detail, and then freed.
//!
//! While foreign code runs the scene is this thread's *target*: the C
//! library (`sheen-ri`) finds it with [`in_place`] and reads each `Ri…` call
//! the code makes, as RIB, into the scene right there — so the geometry
//! takes the attributes and transformation in force at the `Procedural` —
//! and runs each `RiProcedural` the code makes as a nested foreign
//! procedural, deferred by its bound in the same way.
//!
//! What cannot be helped: the code runs in Sheen's process, so a plug-in
//! that crashes (a bad pointer, `abort()`) or corrupts memory ends the
//! process; it cannot be caught safely in-process. Everything Sheen can see
//! — no such file, not loadable, a missing entry point, a bad call, Sheen
//! failing inside a call — is one message at the `Procedural`.

use crate::scene::{BlockKind, Scene};
use sheen_diag::{Diagnostic, Reporter, Severity, Span};
use sheen_rib::{Include, Loc};
use std::cell::RefCell;
use std::ffi::{c_char, c_void, CString};
use std::path::PathBuf;
use std::rc::Rc;

/// `RtVoid (*)(RtPointer data, RtFloat detail)`.
pub type SubdivideFn = unsafe extern "C" fn(*mut c_void, f32);
/// `RtVoid (*)(RtPointer data)`.
pub type FreeFn = unsafe extern "C" fn(*mut c_void);
/// `RtPointer (*)(RtString paramstr)`.
type ConvertFn = unsafe extern "C" fn(*mut c_char) -> *mut c_void;

/// A procedural made of foreign code: its data and the functions that
/// subdivide and free it.
#[derive(Clone, Copy, Debug)]
pub struct ForeignProcedural {
    pub data: *mut c_void,
    pub subdivide: SubdivideFn,
    pub free: Option<FreeFn>,
}

/// A loaded plug-in's entry points (the library stays open while the
/// scene lasts: data it made may be freed late).
pub(crate) struct Plugin {
    convert: ConvertFn,
    subdivide: SubdivideFn,
    free: FreeFn,
    _library: libloading::Library,
}

/// Most foreign procedurals run inside one another: beyond, a plug-in
/// that subdivides into itself without end is stopped.
const MAX_DEPTH: usize = 40;

/// A scene running foreign code on this thread.
struct Target {
    scene: *mut Scene<'static>,
    include: *mut (dyn Include + 'static),
    /// The `Procedural` request: where problems are reported.
    at: Span,
    /// The plug-in's file name, for the names of the calls' sources.
    label: String,
    calls: u64,
    shader_path: String,
}

thread_local! {
    /// Innermost last.
    static TARGETS: RefCell<Vec<Target>> = const { RefCell::new(Vec::new()) };
}

/// Whether foreign code that a scene is running on this thread is calling.
pub fn subdividing() -> bool {
    TARGETS.with(|t| !t.borrow().is_empty())
}

/// `Option "searchpath" "shader"` of the scene running foreign code on this
/// thread (for the types of the shader parameters its calls pass).
pub fn shader_search_path() -> Option<String> {
    TARGETS.with(|t| t.borrow().last().map(|t| t.shader_path.clone()))
}

/// The scene running foreign code on this thread, as the C library sees it
/// while that code calls the interface.
pub struct InPlace<'s> {
    scene: &'s mut Scene<'static>,
    include: &'s mut dyn Include,
    at: Span,
    label: String,
}

/// Runs `f` with the scene that is running foreign code on this thread (the
/// innermost, if procedurals are nested); `None` when there is none.
pub fn in_place<R>(f: impl FnOnce(&mut InPlace) -> R) -> Option<R> {
    let (scene, include, at, label) =
        TARGETS.with(|t| t.borrow().last().map(|t| (t.scene, t.include, t.at, t.label.clone())))?;
    // SAFETY: a target is pushed by `Scene::foreign_procedural` from its own
    // `&mut self` and the include it was given, and popped before that call
    // returns; while it is on the stack the scene is used through these
    // pointers only (the foreign code is running).
    let mut target = unsafe { InPlace { scene: &mut *scene, include: &mut *include, at, label } };
    Some(f(&mut target))
}

impl InPlace<'_> {
    /// Reads `rib` (one or more whole requests, from one call) into the
    /// scene, as a source named for the plug-in and the call's number.
    pub fn read(&mut self, rib: &str) {
        let n = TARGETS.with(|t| {
            let mut t = t.borrow_mut();
            t.last_mut().map_or(0, |t| {
                t.calls += 1;
                t.calls
            })
        });
        let name = format!("<{} call {n}>", self.label);
        self.include.read_bytes(&name, rib.as_bytes(), self.at, self.scene);
    }

    /// A `RiProcedural` the foreign code made: subdivided in place when its
    /// bound (in the current space) may be seen.
    pub fn procedural(&mut self, p: ForeignProcedural, bound: [f32; 6]) {
        let label = self.label.clone();
        self.scene.foreign_procedural(p, bound, self.at, &label, self.include);
    }

    /// Where the scene's spaces stand (for `RiTransformPoints`).
    pub fn spaces_now(&self) -> crate::SpacesNow {
        self.scene.spaces_now()
    }

    /// A problem the C library found in a call: reported at the `Procedural`.
    pub fn report(&mut self, severity: Severity, message: &str) {
        let message = format!("in the procedural `{}`: {message}", self.label);
        let d = match severity {
            Severity::Error => Diagnostic::error(message),
            Severity::Warning => Diagnostic::warning(message),
            Severity::Note => Diagnostic::note_only(message),
        };
        self.scene.reporter.report(d.at(self.at));
    }
}

/// Pops the target pushed for one subdivision, however it ends.
struct Pushed;

impl Drop for Pushed {
    fn drop(&mut self) {
        TARGETS.with(|t| t.borrow_mut().pop());
    }
}

impl Scene<'_> {
    /// `Procedural "DynamicLoad" [library parameters] bound`, seen.
    pub(crate) fn dynamic_load(
        &mut self,
        library: &str,
        parameters: &str,
        bound: [f32; 6],
        at: Loc,
        include: &mut dyn Include,
    ) {
        let Some(plugin) = self.plugin(library, at.arg(1)) else { return };
        let Ok(parameters) = CString::new(parameters) else {
            self.error("the parameters of a `DynamicLoad` procedural cannot hold the byte 0", at.arg(1));
            return;
        };
        // The string stays alive until the data is freed: a plug-in may
        // keep pointers into it.
        let raw = parameters.into_raw();
        // SAFETY: the entry point has the documented signature (RI 3.2).
        let data = unsafe { (plugin.convert)(raw) };
        let p = ForeignProcedural { data, subdivide: plugin.subdivide, free: Some(plugin.free) };
        let label = file_name(library);
        self.foreign_procedural(p, bound, at.request, &label, include);
        // SAFETY: made by `into_raw` above, no longer lent to the plug-in.
        drop(unsafe { CString::from_raw(raw) });
    }

    /// A C program's own `RiProcedural` (a subdivide function of its own,
    /// not one of the standard three), as the request `Procedural` at `at`:
    /// subdivided when its bound may be seen, as the plug-ins are, and
    /// freed in any case.
    pub fn program_procedural(
        &mut self,
        p: ForeignProcedural,
        bound: [f32; 6],
        at: Span,
        include: &mut dyn Include,
    ) {
        let loc = Loc { request: at, args: &[] };
        if !self.refused_in_motion("Procedural", loc) && self.world_for("Procedural", loc) {
            self.foreign_procedural(p, bound, at, "RiProcedural", include);
        } else if let Some(free) = p.free {
            // SAFETY: as in `foreign_procedural`.
            unsafe { free(p.data) };
        }
    }

    /// Subdivides foreign code in place (when its bound may be seen), with
    /// this scene as the thread's target, then frees its data.
    pub fn foreign_procedural(
        &mut self,
        p: ForeignProcedural,
        bound: [f32; 6],
        at: Span,
        label: &str,
        include: &mut dyn Include,
    ) {
        let depth = TARGETS.with(|t| t.borrow().len());
        let seen = self.checking || self.may_be_seen(bound);
        if depth >= MAX_DEPTH {
            self.error(
                format!("procedurals are nested more than {MAX_DEPTH} deep in `{label}`; skipping the rest"),
                at,
            );
        } else if seen && !self.reporter.failed() {
            let detail = self.raster_area(bound);
            self.begin(BlockKind::Barrier, at);
            let shader_path = self.options.options.search_paths.get("shader").to_string();
            // SAFETY (of the later use, in `in_place`): see there. The
            // lifetimes are erased only for the stack, which this call
            // empties of its entry before returning (`Pushed`).
            let scene = (self as *mut Scene<'_>).cast::<Scene<'static>>();
            let include: *mut (dyn Include + '_) = include;
            let include = unsafe {
                std::mem::transmute::<*mut (dyn Include + '_), *mut (dyn Include + 'static)>(include)
            };
            TARGETS.with(|t| {
                t.borrow_mut().push(Target {
                    scene,
                    include,
                    at,
                    label: label.to_string(),
                    calls: 0,
                    shader_path,
                })
            });
            {
                let _pushed = Pushed;
                // SAFETY: foreign code with the documented signature; what
                // it does inside is beyond Sheen's reach (module doc).
                unsafe { (p.subdivide)(p.data, detail) };
            }
            self.end_barrier(&format!("the procedural `{label}`"));
        }
        if let Some(free) = p.free {
            // SAFETY: as above.
            unsafe { free(p.data) };
        }
    }

    /// The plug-in `library`, loaded on first use; a failure is reported
    /// once, at `at`.
    fn plugin(&mut self, library: &str, at: Span) -> Option<Rc<Plugin>> {
        if let Some(p) = self.plugins.get(library) {
            return p.clone();
        }
        let loaded = self.load_plugin(library, at);
        if let Err(message) = &loaded {
            let severity = if message.starts_with("there is no") { self.missing() } else { Severity::Error };
            let d = match severity {
                Severity::Warning => Diagnostic::warning(message.clone()),
                _ => Diagnostic::error(message.clone()),
            };
            self.reporter.report(d.at(at));
        }
        let plugin = loaded.ok().map(Rc::new);
        self.plugins.insert(library.to_string(), plugin.clone());
        plugin
    }

    fn load_plugin(&self, library: &str, at: Span) -> Result<Plugin, String> {
        let has_suffix = [".so", ".dylib", ".dll"].iter().any(|s| library.ends_with(s));
        let name = if has_suffix { library.to_string() } else { format!("{library}.so") };
        let path: PathBuf = self.search("procedural", &name, at).map_err(|dirs| {
            let searched = if dirs.is_empty() {
                String::new()
            } else {
                let list: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
                format!(" (searched: {})", list.join(", "))
            };
            format!("there is no procedural plug-in `{name}`{searched}")
        })?;
        let shown = path.display().to_string();
        // SAFETY: loading runs the library's initialisers, foreign code the
        // scene asked for (module doc).
        let library = unsafe { open(&path) }.map_err(|e| {
            format!("cannot load the procedural plug-in `{shown}`: {}", reason(&e.to_string(), &shown))
        })?;
        // SAFETY: each symbol is read with the type RI 3.2 gives it.
        unsafe {
            let missing = |entry: &str| {
                format!("the procedural plug-in `{shown}` has no entry point `{entry}` (it needs ConvertParameters, Subdivide and Free)")
            };
            let convert = *library
                .get::<ConvertFn>(b"ConvertParameters\0")
                .map_err(|_| missing("ConvertParameters"))?;
            let subdivide = *library.get::<SubdivideFn>(b"Subdivide\0").map_err(|_| missing("Subdivide"))?;
            let free = *library.get::<FreeFn>(b"Free\0").map_err(|_| missing("Free"))?;
            Ok(Plugin { convert, subdivide, free, _library: library })
        }
    }
}

/// Opens a shared library with every symbol resolved now.
unsafe fn open(path: &std::path::Path) -> Result<libloading::Library, libloading::Error> {
    #[cfg(unix)]
    {
        use libloading::os::unix::{Library, RTLD_LOCAL, RTLD_NOW};
        Library::open(Some(path), RTLD_NOW | RTLD_LOCAL).map(Into::into)
    }
    #[cfg(not(unix))]
    {
        libloading::Library::new(path)
    }
}

/// The loader's message without the path it repeats, with a hint when a
/// symbol of the interface is missing.
fn reason(message: &str, path: &str) -> String {
    let short = message.split_once(&format!("{path}: ")).map_or(message, |(_, rest)| rest).trim();
    if ["Ri", "RI_", "sheen_ri_"].iter().any(|p| message.contains(&format!("undefined symbol: {p}"))) {
        format!(
            "{short} (the plug-in's `Ri…` calls are resolved against the program that loads it: `sheen`, a program linked with -lsheen_ri, or one linked with libsheen_ri.a and -rdynamic)"
        )
    } else {
        short.to_string()
    }
}

fn file_name(library: &str) -> String {
    std::path::Path::new(library)
        .file_name()
        .map_or(library.to_string(), |n| n.to_string_lossy().into_owned())
}
