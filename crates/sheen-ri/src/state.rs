//! The interface's state: the contexts `RiBegin` makes, the one current on
//! this thread, the declarations of `RiDeclare`, and how problems reach the
//! error handler.
//!
//! A rendering context owns a `Reader` and a `Scene` that borrows the
//! context's own parts (source map, reporter, shader loader, frame sink);
//! those parts are boxed and outlive the scene, which is dropped first.

use sheen_diag::{CollectingReporter, Diagnostic, FileId, Reporter, Severity, SourceMap, Span};
use sheen_reyes::RenderSettings;
use sheen_rib::{Decl, Dictionary, Include, Loc, Reader, Recording, Ri, RibWriter};
use sheen_rsl::ShaderProgram;
use sheen_scene::plugins::{self, ForeignProcedural};
use sheen_scene::{FileShaderLoader, Frame, FrameSink, LoadError, Scene, ShaderLoader};
use std::cell::RefCell;
use std::ffi::{c_char, CString};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::mem::ManuallyDrop;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::rc::Rc;
use std::sync::atomic::{AtomicI32, AtomicUsize, Ordering};
use std::sync::Arc;

// Error codes and severities of RI 3.2 (ri.h spells them RIE_…).
pub const RIE_SYSTEM: i32 = 2;
pub const RIE_NOFILE: i32 = 3;
pub const RIE_UNIMPLEMENT: i32 = 12;
pub const RIE_LIMIT: i32 = 13;
pub const RIE_BUG: i32 = 14;
pub const RIE_NOTSTARTED: i32 = 23;
pub const RIE_NESTING: i32 = 24;
pub const RIE_ILLSTATE: i32 = 28;
pub const RIE_BADTOKEN: i32 = 41;
pub const RIE_RANGE: i32 = 42;
pub const RIE_CONSISTENCY: i32 = 43;
pub const RIE_BADHANDLE: i32 = 44;
pub const RIE_NOSHADER: i32 = 45;
pub const RIE_MISSINGDATA: i32 = 46;
pub const RIE_INFO: i32 = 0;
pub const RIE_WARNING: i32 = 1;
pub const RIE_ERROR: i32 = 2;
pub const RIE_SEVERE: i32 = 3;

/// `RiLastError`: the code of the last problem reported.
#[no_mangle]
#[allow(non_upper_case_globals)]
pub static RiLastError: AtomicI32 = AtomicI32::new(0);

/// A problem on its way to the error handler.
#[derive(Clone, Debug)]
pub struct Problem {
    pub code: i32,
    pub severity: i32,
    pub message: String,
}

impl Problem {
    pub fn error(code: i32, message: impl Into<String>) -> Problem {
        Problem { code, severity: RIE_ERROR, message: message.into() }
    }

    pub fn warning(code: i32, message: impl Into<String>) -> Problem {
        Problem { code, severity: RIE_WARNING, message: message.into() }
    }
}

pub type ErrorFn = extern "C" fn(i32, i32, *mut c_char);

/// The handler `RiErrorHandler` set (0: `RiErrorPrint`); process-wide, as a
/// C program expects of a global setting.
static HANDLER: AtomicUsize = AtomicUsize::new(0);

pub fn set_handler(f: Option<ErrorFn>) {
    HANDLER.store(f.map_or(0, |f| f as usize), Ordering::SeqCst);
}

pub fn handler() -> ErrorFn {
    match HANDLER.load(Ordering::SeqCst) {
        0 => crate::api::RiErrorPrint,
        // SAFETY: only `set_handler` stores here, and it stores a function
        // pointer of this type.
        f => unsafe { std::mem::transmute::<usize, ErrorFn>(f) },
    }
}

/// Hands problems to the error handler, in order. Called with no state
/// borrowed, since a handler may call back into the interface.
pub fn deliver(problems: Vec<Problem>) {
    let h = handler();
    for p in problems {
        RiLastError.store(p.code, Ordering::SeqCst);
        let text = CString::new(p.message.replace('\0', " ")).unwrap_or_default();
        let raw = text.into_raw();
        h(p.code, p.severity, raw);
        // SAFETY: made by `into_raw` just above; the handler had it only
        // for the call.
        drop(unsafe { CString::from_raw(raw) });
    }
}

/// The error code a message of the scene or reader stands for.
fn code_of(d: &Diagnostic) -> i32 {
    let m = d.message.as_str();
    if m.contains("no shader called") {
        RIE_NOSHADER
    } else if m.contains("cannot read")
        || m.contains("cannot open")
        || m.contains("no such file")
        || (m.starts_with("there is no ") && (m.contains(" file `") || m.contains("plug-in")))
    {
        RIE_NOFILE
    } else if m.contains("cannot write") {
        RIE_SYSTEM
    } else if m.contains("not closed") || m.contains("without") || m.contains("nest") {
        RIE_NESTING
    } else if m.contains("handle") {
        RIE_BADHANDLE
    } else if m.contains("not supported") || m.contains("has no display driver") || m.contains("Sheen has no")
    {
        RIE_UNIMPLEMENT
    } else if m.contains("needs") || m.contains("must") {
        RIE_CONSISTENCY
    } else if m.contains("unknown") || m.contains("no parameter") || m.contains("not declared") {
        RIE_BADTOKEN
    } else if d.severity == Severity::Error {
        RIE_ILLSTATE
    } else {
        RIE_CONSISTENCY
    }
}

/// The shader loader, shared between the scene and the parameter typing
/// (which asks shaders for the types of undeclared parameters): each shader
/// is compiled once, and its problems reported once.
#[derive(Clone)]
pub struct SharedLoader(Rc<RefCell<FileShaderLoader>>);

impl ShaderLoader for SharedLoader {
    fn load(
        &mut self,
        name: &str,
        search_path: &str,
        map: &SourceMap,
        reporter: &dyn Reporter,
    ) -> Result<Arc<ShaderProgram>, LoadError> {
        match self.0.try_borrow_mut() {
            Ok(mut l) => l.load(name, search_path, map, reporter),
            Err(_) => Err(LoadError::Failed { path: name.to_string() }),
        }
    }
}

/// Images of displays with the driver "memory", kept for the program that
/// asked (the Python module) rather than written.
pub type Memory = Rc<RefCell<Vec<sheen_reyes::RenderedImage>>>;

/// Renders each frame and writes its images, as `sheen render` does (and
/// keeps the "memory" ones, when there is somewhere to keep them).
struct Sink {
    reporter: Arc<CollectingReporter>,
    settings: RenderSettings,
    memory: Option<Memory>,
}

impl FrameSink for Sink {
    fn frame(&mut self, frame: Frame) {
        let output = sheen_reyes::render(&frame, &self.settings, &*self.reporter);
        match &self.memory {
            Some(m) => sheen_front::keep_or_write(output.images, &mut m.borrow_mut(), &*self.reporter),
            None => sheen_front::write_images(output.images, &*self.reporter),
        }
    }
}

/// What a rendering scene borrows: boxed so that it stays put.
struct Parts {
    map: Arc<SourceMap>,
    reporter: Arc<CollectingReporter>,
    loader: SharedLoader,
    sink: Sink,
    textures: sheen_front::resources::TextureMaker,
}

/// A reader and scene over parts they borrow.
struct Renderer {
    scene: ManuallyDrop<Scene<'static>>,
    reader: Reader,
    parts: *mut Parts,
}

impl Renderer {
    fn new(
        map: Arc<SourceMap>,
        reporter: Arc<CollectingReporter>,
        loader: SharedLoader,
        memory: Option<Memory>,
    ) -> Renderer {
        let settings = sheen_front::progress::settings(None, true);
        let sink = Sink { reporter: reporter.clone(), settings, memory };
        let parts = Box::into_raw(Box::new(Parts {
            map,
            reporter,
            loader,
            sink,
            textures: sheen_front::resources::TextureMaker,
        }));
        // SAFETY: `parts` lives until `drop`, which drops the scene (the
        // only holder of these borrows) first.
        let p: &'static mut Parts = unsafe { &mut *parts };
        let scene =
            Scene::new(&p.map, &*p.reporter, &mut p.loader, &mut p.sink).with_resources(&mut p.textures);
        Renderer { scene: ManuallyDrop::new(scene), reader: Reader::new(), parts }
    }

    /// Reads `text` (RIB) into the scene, registered as `name`.
    fn read(&mut self, name: &str, text: &str) {
        // SAFETY: see `new`; map and reporter are only read through shared
        // references.
        let p = unsafe { &*self.parts };
        self.reader.read_bytes(name, text.as_bytes(), &p.map, &mut *self.scene, &*p.reporter);
    }

    /// A program's own `RiProcedural`, the scene's to subdivide when its
    /// bound may be seen; registered as the source `name`, shown as `text`.
    fn procedural(&mut self, p: ForeignProcedural, bound: [f32; 6], name: &str, text: String) {
        // SAFETY: see `read`.
        let parts = unsafe { &*self.parts };
        let len = text.trim_end().len();
        let file = parts.map.add(name, text);
        let at = Span::new(file, 0, len);
        let scene = &mut *self.scene;
        self.reader
            .include(&parts.map, &*parts.reporter, |include| scene.program_procedural(p, bound, at, include));
    }

    fn finish(&mut self) {
        self.scene.finish();
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // SAFETY: the scene goes first; then nothing borrows the parts.
        unsafe {
            ManuallyDrop::drop(&mut self.scene);
            drop(Box::from_raw(self.parts));
        }
    }
}

enum Output {
    Render(Box<Renderer>),
    Write {
        file: BufWriter<File>,
        path: String,
    },
    /// Calls of foreign code a scene is running (a `DynamicLoad` plug-in's
    /// `Subdivide`): kept until the call is done, then handed to that scene
    /// (`sheen_scene::plugins::in_place`).
    InPlace(Vec<Pending>),
}

/// What a call of foreign code hands to the scene running it.
pub enum Pending {
    Rib(String),
    Procedural(ForeignProcedural, [f32; 6]),
}

/// An `ObjectBegin` or `ArchiveBegin` block being collected: the reader
/// records a block only within one source, so its calls are read together
/// at its end.
struct Block {
    text: String,
    depth: u32,
    first_call: u64,
}

/// One `RiBegin` … `RiEnd`.
pub struct Context {
    out: Output,
    pub loader: SharedLoader,
    pub map: Arc<SourceMap>,
    pub reporter: Arc<CollectingReporter>,
    /// `Option "searchpath" "shader"` as the program set it.
    pub shader_path: String,
    calls: u64,
    block: Option<Block>,
    /// The current `RiBasis` steps (u, v), saved by attribute blocks.
    pub steps: (i32, i32),
    pub saved_steps: Vec<(i32, i32)>,
    pub lights: i32,
    pub objects: i32,
    /// Components of a colour (`RiColorSamples`).
    pub color_samples: i32,
    /// `RiErrorAbort` has stopped this context: calls are ignored.
    pub stopped: bool,
    /// The program's own filter functions given to `RiPixelFilter`, by
    /// address: the n-th is the scene's "program filter n".
    filters: Vec<usize>,
}

/// A `Loc` for the writer, which does not look at it.
fn nowhere() -> Span {
    Span::new(FileId(u32::MAX), 0, 0)
}

/// The writer's requests take an `Include` they never use.
struct NoInclude;

impl Include for NoInclude {
    fn replay(&mut self, _: &Recording, _: Span, _: &mut dyn Ri) -> bool {
        false
    }
    fn read_file(&mut self, _: &std::path::Path, _: Span, _: &mut dyn Ri) -> bool {
        false
    }
    fn read_bytes(&mut self, _: &str, _: &[u8], _: Span, _: &mut dyn Ri) -> bool {
        false
    }
}

impl Context {
    /// `RiBegin(name)`: `None` renders, a name writes that RIB file.
    pub fn begin(name: Option<&str>) -> Result<Context, Problem> {
        Context::begin_keeping(name, None)
    }

    /// `RiBegin(name)`, with the images of "memory" displays kept in
    /// `memory` (for a program's own use) instead of reported as unknown.
    pub fn begin_keeping(name: Option<&str>, memory: Option<Memory>) -> Result<Context, Problem> {
        let map = Arc::new(SourceMap::new());
        let reporter = Arc::new(CollectingReporter::default());
        let loader = SharedLoader(Rc::new(RefCell::new(FileShaderLoader::from_env())));
        let out = match name {
            None => {
                Output::Render(Box::new(Renderer::new(map.clone(), reporter.clone(), loader.clone(), memory)))
            }
            Some(path) => match File::create(path) {
                Ok(f) => Output::Write { file: BufWriter::new(f), path: path.to_string() },
                Err(e) => {
                    return Err(Problem::error(
                        RIE_NOFILE,
                        format!("RiBegin: cannot write the RIB file `{path}`: {e}"),
                    ))
                }
            },
        };
        Ok(Context::with_output(out, map, reporter, loader))
    }

    /// The context of the calls foreign code makes while a scene runs it.
    fn in_place() -> Context {
        let map = Arc::new(SourceMap::new());
        let reporter = Arc::new(CollectingReporter::default());
        let loader = SharedLoader(Rc::new(RefCell::new(FileShaderLoader::from_env())));
        Context::with_output(Output::InPlace(Vec::new()), map, reporter, loader)
    }

    fn with_output(
        out: Output,
        map: Arc<SourceMap>,
        reporter: Arc<CollectingReporter>,
        loader: SharedLoader,
    ) -> Context {
        Context {
            out,
            loader,
            map,
            reporter,
            shader_path: "@".to_string(),
            calls: 0,
            block: None,
            steps: (3, 3),
            saved_steps: Vec::new(),
            lights: 0,
            objects: 0,
            color_samples: 3,
            stopped: false,
            filters: Vec::new(),
        }
    }

    /// Writes one request with the RIB writer and sends it on.
    pub fn emit(
        &mut self,
        problems: &mut Vec<Problem>,
        f: impl FnOnce(&mut RibWriter, Loc, &mut dyn Include),
    ) {
        let mut w = RibWriter::default();
        f(&mut w, Loc { request: nowhere(), args: &[] }, &mut NoInclude);
        self.send(w.text, problems);
    }

    /// RIB text, one or more whole requests, to the file or the scene.
    pub fn send(&mut self, text: String, problems: &mut Vec<Problem>) {
        self.calls += 1;
        match &mut self.out {
            Output::Write { file, path } => {
                if let Err(e) = file.write_all(text.as_bytes()) {
                    problems
                        .push(Problem::error(RIE_SYSTEM, format!("cannot write the RIB file `{path}`: {e}")));
                }
            }
            Output::Render(r) => match &mut self.block {
                Some(b) => b.text.push_str(&text),
                None => r.read(&format!("<Ri call {}>", self.calls), &text),
            },
            Output::InPlace(pending) => match &mut self.block {
                Some(b) => b.text.push_str(&text),
                None => pending.push(Pending::Rib(text)),
            },
        }
    }

    /// A `RiProcedural` of foreign code, made by foreign code: handed to
    /// the scene running that code (subdivided when its bound may be seen).
    /// `false` when this context is not in place, or is collecting an
    /// object or archive: the caller subdivides it at once.
    pub fn nested_procedural(&mut self, p: ForeignProcedural, bound: [f32; 6]) -> bool {
        match (&mut self.out, &self.block) {
            (Output::InPlace(pending), None) => {
                pending.push(Pending::Procedural(p, bound));
                true
            }
            _ => false,
        }
    }

    /// A program's own `RiProcedural`: handed to the scene, which
    /// subdivides it when its bound may be seen (in the hider's place:
    /// Sheen expands procedurals as the scene is read, by their bounds) and
    /// then frees it. `false` when this context writes RIB or is collecting
    /// an object or archive: the caller subdivides it at once.
    pub fn program_procedural(&mut self, p: ForeignProcedural, bound: [f32; 6]) -> bool {
        match (&mut self.out, &self.block) {
            (Output::Render(r), None) => {
                self.calls += 1;
                let [x0, x1, y0, y1, z0, z1] = bound;
                let text = format!("RiProcedural(data, [{x0} {x1} {y0} {y1} {z0} {z1}], subdivide, free)\n");
                r.procedural(p, bound, &format!("<Ri call {}>", self.calls), text);
                true
            }
            _ => self.nested_procedural(p, bound),
        }
    }

    /// The calls of foreign code made since the last time.
    fn take_pending(&mut self) -> Vec<Pending> {
        match &mut self.out {
            Output::InPlace(pending) => std::mem::take(pending),
            _ => Vec::new(),
        }
    }

    /// An `ObjectBegin` or `ArchiveBegin` was just sent: collect until its end.
    pub fn open_block(&mut self, text: String, problems: &mut Vec<Problem>) {
        if matches!(self.out, Output::Render(_) | Output::InPlace(_)) {
            match &mut self.block {
                Some(b) => b.depth += 1,
                None => {
                    self.block = Some(Block { text: String::new(), depth: 1, first_call: self.calls + 1 })
                }
            }
        }
        self.send(text, problems);
    }

    /// An `ObjectEnd` or `ArchiveEnd`: the block is read when its last end
    /// comes.
    pub fn close_block(&mut self, text: String, problems: &mut Vec<Problem>) {
        self.send(text, problems);
        let done = match &mut self.block {
            Some(b) => {
                b.depth -= 1;
                b.depth == 0
            }
            None => false,
        };
        if done {
            self.flush_block();
        }
    }

    fn flush_block(&mut self) {
        match (self.block.take(), &mut self.out) {
            (Some(b), Output::Render(r)) => {
                r.read(&format!("<Ri calls {}–{}>", b.first_call, self.calls), &b.text)
            }
            (Some(b), Output::InPlace(pending)) => pending.push(Pending::Rib(b.text)),
            _ => {}
        }
    }

    /// `RiTransformPoints`: `points` (x, y, z after one another) carried
    /// from space `from` to space `to` as the scene stands now, in place.
    pub fn transform_points(&mut self, from: &str, to: &str, points: &mut [f32]) -> Result<(), String> {
        let spaces = match &mut self.out {
            Output::Render(r) => {
                // Calls collected for an object or archive block are not in
                // the scene yet; the spaces are those around the block.
                r.scene.spaces_now()
            }
            Output::InPlace(_) => plugins::in_place(|t| t.spaces_now())
                .ok_or_else(|| "no scene is running this procedural".to_string())?,
            Output::Write { .. } => {
                return Err(
                    "a context writing RIB has no scene whose spaces it could ask (begin it with RI_NULL to render)"
                        .to_string(),
                )
            }
        };
        let m = crate::spaces::between(&spaces, from, to)?;
        crate::spaces::apply(&m, points);
        Ok(())
    }

    /// A program's own filter function for `RiPixelFilter`, named for the
    /// scene to find: the name to send, or `None` where there is no scene
    /// to tell (a context writing RIB, or foreign code a scene runs).
    pub fn program_filter(&mut self, f: extern "C" fn(f32, f32, f32, f32) -> f32) -> Option<String> {
        let Output::Render(r) = &mut self.out else { return None };
        let known = self.filters.iter().position(|&g| g == f as usize);
        let n = known.unwrap_or_else(|| {
            self.filters.push(f as usize);
            self.filters.len() - 1
        });
        let name = format!("program filter {}", n + 1);
        r.scene.define_program_filter(&name, sheen_scene::ProgramFilter(f));
        Some(name)
    }

    /// Runs `f` (which sends a `ReadArchive`) with the reader telling of
    /// every comment it reads: the comments (structure comment or not, the
    /// text after the `#`s), in order. None where nothing is read now (a
    /// context writing RIB, a block being collected, foreign code).
    pub fn with_comments(&mut self, f: impl FnOnce(&mut Context)) -> Vec<(bool, String)> {
        let kept = Rc::new(RefCell::new(Vec::new()));
        if let (Output::Render(r), None) = (&mut self.out, &self.block) {
            let k = kept.clone();
            r.reader.listen_to_comments(Some(Box::new(move |structure: bool, text: &str| {
                k.borrow_mut().push((structure, text.to_string()))
            })));
        }
        f(self);
        if let Output::Render(r) = &mut self.out {
            r.reader.listen_to_comments(None);
        }
        kept.take()
    }

    /// Whether this context writes RIB rather than rendering.
    pub fn writes_rib(&self) -> bool {
        matches!(self.out, Output::Write { .. })
    }

    /// The problems the scene, the reader and the renderer reported so far.
    pub fn collect(&self, problems: &mut Vec<Problem>) {
        for d in self.reporter.take() {
            let severity = match d.severity {
                Severity::Error => RIE_ERROR,
                Severity::Warning => RIE_WARNING,
                Severity::Note => RIE_INFO,
            };
            let message = sheen_diag::render(&self.map, &d).trim_end().to_string();
            problems.push(Problem { code: code_of(&d), severity, message });
        }
    }

    /// `RiEnd`: a block still open is read as it is, the scene finishes
    /// (rendering a world still open, as `sheen render` would), the file is
    /// flushed.
    pub fn end(mut self, problems: &mut Vec<Problem>) {
        self.flush_block();
        match &mut self.out {
            Output::Render(r) => r.finish(),
            Output::InPlace(_) => {}
            Output::Write { file, path } => {
                if let Err(e) = file.flush() {
                    problems
                        .push(Problem::error(RIE_SYSTEM, format!("cannot write the RIB file `{path}`: {e}")));
                }
            }
        }
        self.collect(problems);
    }

    /// The compiled shader `name` along the program's shader search path.
    pub fn shader(&mut self, name: &str) -> Option<Arc<ShaderProgram>> {
        let map = self.map.clone();
        let reporter = self.reporter.clone();
        let path = self.shader_path.clone();
        self.loader.load(name, &path, &map, &*reporter).ok()
    }
}

/// Everything the interface keeps on one thread.
#[derive(Default)]
pub struct State {
    contexts: Vec<Option<Context>>,
    current: Option<usize>,
    /// Tokens `RiDeclare` declared, for every context.
    pub dictionary: Dictionary,
    /// Tokens handed back to C (`RiDeclare`'s result): never freed.
    pub tokens: Vec<CString>,
    pub problems: Vec<Problem>,
}

impl State {
    pub fn context(&mut self) -> Option<&mut Context> {
        let i = self.current?;
        self.contexts.get_mut(i)?.as_mut()
    }

    /// Makes `c` current; its handle.
    pub fn add(&mut self, c: Context) -> usize {
        let i = match self.contexts.iter().position(Option::is_none) {
            Some(i) => {
                self.contexts[i] = Some(c);
                i
            }
            None => {
                self.contexts.push(Some(c));
                self.contexts.len() - 1
            }
        };
        self.current = Some(i);
        i + 1
    }

    pub fn remove_current(&mut self) -> Option<Context> {
        let i = self.current.take()?;
        self.contexts.get_mut(i)?.take()
    }

    pub fn current_handle(&self) -> usize {
        self.current.map_or(0, |i| i + 1)
    }

    /// `RiContext(handle)`: false if there is no such context.
    pub fn switch(&mut self, handle: usize) -> bool {
        match handle.checked_sub(1) {
            Some(i) if self.contexts.get(i).is_some_and(Option::is_some) => {
                self.current = Some(i);
                true
            }
            _ => false,
        }
    }

    pub fn declared(&self, name: &str) -> Option<Decl> {
        self.dictionary.get(name).copied().filter(|d| d.source != sheen_rib::DeclSource::Standard)
    }
}

thread_local! {
    static STATE: RefCell<State> = RefCell::new(State::default());
    /// The state of the calls foreign code makes while a scene runs it (a
    /// state of its own: the program's may be in the middle of the call
    /// that led to the scene running that code).
    static IN_PLACE: RefCell<State> = RefCell::new(State::default());
}

/// Runs one interface call: `f` with the state, then the problems it left
/// to the handler. A panic inside is caught and reported; a call made while
/// another is under way on this thread (from inside a handler the library
/// is calling) is refused.
pub fn call<R: Default>(request: &str, f: impl FnOnce(&mut State) -> R) -> R {
    if plugins::subdividing() {
        return call_in_place(request, f);
    }
    let run = catch_unwind(AssertUnwindSafe(|| {
        STATE.with(|s| match s.try_borrow_mut() {
            Ok(mut st) => {
                let r = f(&mut st);
                if let Some(c) = st.context() {
                    let mut found = Vec::new();
                    c.collect(&mut found);
                    st.problems.extend(found);
                }
                (r, std::mem::take(&mut st.problems))
            }
            Err(_) => (
                R::default(),
                vec![Problem::error(
                    RIE_ILLSTATE,
                    format!("{request}: called while another Ri call is under way on this thread; ignored"),
                )],
            ),
        })
    }));
    match run {
        Ok((r, problems)) => {
            deliver(problems);
            r
        }
        Err(payload) => {
            let why = why(&*payload);
            // Whatever the call left half done is dropped with its problems.
            let _ = STATE.try_with(|s| s.try_borrow_mut().map(|mut st| st.problems.clear()));
            deliver(vec![Problem {
                code: RIE_BUG,
                severity: RIE_SEVERE,
                message: format!("{request}: Sheen failed inside this call ({why}); the call is ignored"),
            }]);
            R::default()
        }
    }
}

/// A call made by foreign code a scene is running: `f` with the in-place
/// state, then (with nothing borrowed, since the scene may run more
/// foreign code) what it sent handed to the scene, and its problems
/// reported there, at the `Procedural`.
fn call_in_place<R: Default>(request: &str, f: impl FnOnce(&mut State) -> R) -> R {
    let run = catch_unwind(AssertUnwindSafe(|| {
        IN_PLACE.with(|s| match s.try_borrow_mut() {
            Ok(mut st) => {
                if st.context().is_none() {
                    st.add(Context::in_place());
                }
                if matches!(request, "RiBegin" | "RiEnd" | "RiContext") {
                    let message = format!("{request} called inside a procedural's Subdivide; ignored");
                    return (R::default(), Vec::new(), vec![Problem::error(RIE_ILLSTATE, message)]);
                }
                if let (Some(c), Some(path)) = (st.context(), plugins::shader_search_path()) {
                    c.shader_path = path;
                }
                let r = f(&mut st);
                let pending = st.context().map(Context::take_pending).unwrap_or_default();
                (r, pending, std::mem::take(&mut st.problems))
            }
            Err(_) => {
                let message =
                    format!("{request}: called while another Ri call is under way on this thread; ignored");
                (R::default(), Vec::new(), vec![Problem::error(RIE_ILLSTATE, message)])
            }
        })
    }));
    let (r, pending, problems) = match run {
        Ok(done) => done,
        Err(payload) => {
            let _ = IN_PLACE.try_with(|s| {
                s.try_borrow_mut().map(|mut st| {
                    st.problems.clear();
                    st.context().map(Context::take_pending);
                })
            });
            let message =
                format!("{request}: Sheen failed inside this call ({}); the call is ignored", why(&*payload));
            (R::default(), Vec::new(), vec![Problem { code: RIE_BUG, severity: RIE_SEVERE, message }])
        }
    };
    let handed = catch_unwind(AssertUnwindSafe(|| {
        plugins::in_place(|t| {
            for p in pending {
                match p {
                    Pending::Rib(text) => t.read(&text),
                    Pending::Procedural(p, bound) => t.procedural(p, bound),
                }
            }
            for p in problems {
                RiLastError.store(p.code, Ordering::SeqCst);
                let severity = match p.severity {
                    RIE_INFO => Severity::Note,
                    RIE_WARNING => Severity::Warning,
                    _ => Severity::Error,
                };
                t.report(severity, &p.message);
            }
        })
    }));
    if let Err(payload) = handed {
        let message =
            format!("{request}: Sheen failed inside this call ({}); the call is ignored", why(&*payload));
        plugins::in_place(|t| t.report(Severity::Error, &message));
    }
    r
}

/// What a panic said.
fn why(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_default()
}

/// Runs `f` on the current context, or reports that there is none.
pub fn with_context<R: Default>(request: &str, f: impl FnOnce(&mut Context, &mut State) -> R) -> R {
    call(request, |st| {
        let Some(i) = st.current.filter(|&i| st.contexts.get(i).is_some_and(Option::is_some)) else {
            st.problems.push(Problem::error(
                RIE_NOTSTARTED,
                format!("{request} called before RiBegin (or after RiEnd); ignored"),
            ));
            return R::default();
        };
        // Taken out for the call so that `f` can use the rest of the state.
        let Some(mut c) = st.contexts[i].take() else { return R::default() };
        // Put back even if `f` fails: the next call finds its context.
        let r =
            if c.stopped { Ok(R::default()) } else { catch_unwind(AssertUnwindSafe(|| f(&mut c, &mut *st))) };
        st.contexts[i] = Some(c);
        match r {
            Ok(r) => r,
            Err(payload) => std::panic::resume_unwind(payload),
        }
    })
}

/// `RiErrorAbort` saw an error: the current context stops.
pub fn stop_current() {
    let _ = STATE.try_with(|s| {
        if let Ok(mut st) = s.try_borrow_mut() {
            if let Some(i) = st.current {
                if let Some(Some(c)) = st.contexts.get_mut(i) {
                    c.stopped = true;
                }
            }
        }
    });
}
