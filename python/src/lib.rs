//! `sheen._sheen`: the Rust half of the Python module `sheen`.
//!
//! In: RIB requests as text (the Python `Ri` class in `sheen/__init__.py`
//! spells each call of the prman module as one RIB request), RIB files or
//! text to render or check, shader names. Out: the problems found, each
//! rendered for people (file:line:col, the source line, a caret) and marked
//! error or not — the Python half raises `sheen.SheenError` on errors —
//! and the images of `Display "name" "memory" …` as raw bytes the Python
//! half makes NumPy arrays of.
//!
//! A `Context` is one `Begin` … `End`: rendering through `sheen-ri`'s
//! context (the same reader, scene, renderer and display drivers as `sheen
//! render`), or, given a file name, writing RIB — each request read back
//! and written by Sheen's RIB writer, so the file is what `sheen rib
//! --format` gives back unchanged. Renders run with the GIL released.

use pyo3::prelude::*;
use pyo3::types::PyBytes;
use sheen_diag::{CollectingReporter, Diagnostic, Reporter, Severity, SourceMap};
use sheen_reyes::{PixelData, RenderedImage};
use sheen_rib::{Reader, RibWriter};
use sheen_rsl::{CompileOptions, ShaderProgram};
use sheen_scene::{FileShaderLoader, Frame, FrameSink, Scene, ShaderSource};
use std::path::Path;
use std::sync::Arc;

/// A problem: whether it is an error, and its text.
type Problem = (bool, String);

/// One "memory" display's image: name, mode, width, height, channel names,
/// NumPy dtype, pixels (row by row, channels interleaved).
type Image = (String, String, u32, u32, Vec<String>, &'static str, Py<PyBytes>);

fn problems_of(map: &SourceMap, reporter: &CollectingReporter) -> Vec<Problem> {
    reporter
        .take()
        .into_iter()
        .map(|d| (d.severity == Severity::Error, sheen_diag::render(map, &d).trim_end().to_string()))
        .collect()
}

fn images_to_py(py: Python<'_>, images: Vec<RenderedImage>) -> Vec<Image> {
    images
        .into_iter()
        .map(|i| {
            let (dtype, bytes): (&'static str, Vec<u8>) = match &i.pixels {
                PixelData::U8(v) => ("uint8", v.clone()),
                PixelData::U16(v) => ("uint16", v.iter().flat_map(|x| x.to_ne_bytes()).collect()),
                PixelData::F32(v) => ("float32", v.iter().flat_map(|x| x.to_ne_bytes()).collect()),
            };
            let bytes = PyBytes::new(py, &bytes).unbind();
            (
                i.display.name.clone(),
                i.display.mode.clone(),
                i.width,
                i.height,
                i.channel_names.clone(),
                dtype,
                bytes,
            )
        })
        .collect()
}

/// Renders each frame, keeping the "memory" images and writing the others.
struct KeepSink<'a> {
    reporter: &'a dyn Reporter,
    settings: sheen_reyes::RenderSettings,
    memory: Vec<RenderedImage>,
}

impl FrameSink for KeepSink<'_> {
    fn frame(&mut self, frame: Frame) {
        let output = sheen_reyes::render(&frame, &self.settings, self.reporter);
        sheen_front::keep_or_write(output.images, &mut self.memory, self.reporter);
    }
}

struct DiscardFrames;

impl FrameSink for DiscardFrames {
    fn frame(&mut self, _: Frame) {}
}

/// Reads `source` — a RIB file's path, or RIB text — into `ri`.
fn read(source: &str, map: &SourceMap, ri: &mut dyn sheen_rib::Ri, reporter: &dyn Reporter) -> bool {
    if Path::new(source).is_file() {
        sheen_rib::read_file(Path::new(source), map, ri, reporter).is_some()
    } else {
        sheen_rib::read_bytes("<rib text>", source.as_bytes(), map, ri, reporter);
        true
    }
}

/// `sheen.render(path_or_rib_text)`: the "memory" images and the problems.
#[pyfunction]
fn render(py: Python<'_>, source: String) -> (Vec<Image>, Vec<Problem>) {
    let (images, problems) = py.detach(move || {
        let map = SourceMap::new();
        let reporter = CollectingReporter::default();
        let mut loader = FileShaderLoader::from_env();
        let settings = sheen_front::progress::settings(None, true);
        let mut sink = KeepSink { reporter: &reporter, settings, memory: Vec::new() };
        let mut textures = sheen_front::resources::TextureMaker;
        {
            let mut scene = Scene::new(&map, &reporter, &mut loader, &mut sink).with_resources(&mut textures);
            if read(&source, &map, &mut scene, &reporter) {
                scene.finish();
            }
        }
        let images = std::mem::take(&mut sink.memory);
        (images, problems_of(&map, &reporter))
    });
    (images_to_py(py, images), problems)
}

/// `sheen.check(path_or_rib_text)`: every problem, nothing rendered (files
/// that cannot be found are warnings, as in `sheen check`).
#[pyfunction]
fn check(py: Python<'_>, source: String) -> Vec<Problem> {
    py.detach(move || {
        let map = SourceMap::new();
        let reporter = CollectingReporter::default();
        let mut loader = FileShaderLoader::from_env();
        let mut sink = DiscardFrames;
        {
            let mut scene = Scene::new(&map, &reporter, &mut loader, &mut sink).checking();
            if read(&source, &map, &mut scene, &reporter) {
                scene.finish();
            }
        }
        problems_of(&map, &reporter)
    })
}

/// `sheen.shader_info(name)`: `sheen info --json` for a `.sl` file or a
/// shader found by name (SHEEN_SHADERS, then the standard shaders).
#[pyfunction]
fn shader_info(name: &str) -> (Option<String>, Vec<Problem>) {
    let map = SourceMap::new();
    let reporter = CollectingReporter::default();
    let program = load_shader(&map, &reporter, name);
    (program.map(|p| sheen_front::info::shader_json(&p)), problems_of(&map, &reporter))
}

fn load_shader(map: &SourceMap, reporter: &dyn Reporter, name: &str) -> Option<Arc<ShaderProgram>> {
    let path = Path::new(name);
    let (file, dirs) = if name.ends_with(".sl") || path.is_file() {
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) => {
                reporter.report(Diagnostic::error(format!("cannot read {name}: {e}")));
                return None;
            }
        };
        (map.add_bytes(name.to_string(), &bytes), path.parent().map(|p| vec![p.to_path_buf()]))
    } else {
        match FileShaderLoader::from_env().resolve(name, "@") {
            Ok(ShaderSource::File(p)) => return load_shader(map, reporter, &p.to_string_lossy()),
            Ok(ShaderSource::Standard { name, text }) => (map.add(format!("{name}.sl"), text), None),
            Err(_) => {
                reporter.report(Diagnostic::error(format!(
                    "no shader called `{name}`: give a path to a .sl file, or a name found in the \
                     directories of SHEEN_SHADERS or among the standard shaders"
                )));
                return None;
            }
        }
    };
    let mut include_dirs = dirs.unwrap_or_default();
    include_dirs.extend(std::env::var_os("SHEEN_SHADERS").iter().flat_map(std::env::split_paths));
    let (program, diags) =
        sheen_rsl::compile(map, file, &CompileOptions { include_dirs, ..Default::default() });
    for d in diags.list {
        reporter.report(d);
    }
    program
}

/// Requests written to a RIB file as Sheen's RIB writer spells them: read
/// back with one reader (its `Declare`s last), written again.
struct Canonical {
    reader: Reader,
    map: SourceMap,
    reporter: CollectingReporter,
    writer: RibWriter,
    calls: u64,
}

impl Canonical {
    fn format(&mut self, text: &str) -> (String, Vec<Problem>) {
        self.calls += 1;
        let name = format!("<Ri call {}>", self.calls);
        self.reader.read_bytes(&name, text.as_bytes(), &self.map, &mut self.writer, &self.reporter);
        (std::mem::take(&mut self.writer.text), problems_of(&self.map, &self.reporter))
    }
}

/// One `Begin` … `End`.
#[pyclass(unsendable)]
struct Context {
    inner: Option<sheen_ri::Context>,
    memory: sheen_ri::Memory,
    canonical: Option<Canonical>,
}

fn from_ri(problems: Vec<sheen_ri::Problem>) -> Vec<Problem> {
    problems.into_iter().map(|p| (p.severity >= sheen_ri::RIE_ERROR, p.message)).collect()
}

#[pymethods]
impl Context {
    /// `None` renders; a file name writes RIB there. A file that cannot be
    /// made is an `OSError`.
    #[new]
    #[pyo3(signature = (name=None))]
    fn new(name: Option<String>) -> PyResult<Context> {
        let memory = sheen_ri::Memory::default();
        let inner = sheen_ri::Context::begin_keeping(name.as_deref(), Some(memory.clone()))
            .map_err(|p| pyo3::exceptions::PyOSError::new_err(p.message))?;
        let canonical = name.map(|_| Canonical {
            reader: Reader::new(),
            map: SourceMap::new(),
            reporter: CollectingReporter::default(),
            writer: RibWriter::default(),
            calls: 0,
        });
        Ok(Context { inner: Some(inner), memory, canonical })
    }

    /// Sends one request (`block`: 1 opens an object or archive block, -1
    /// closes one, 0 neither); the problems it caused.
    fn send(&mut self, py: Python<'_>, text: &str, block: i32) -> Vec<Problem> {
        let Some(c) = self.inner.as_mut() else {
            return vec![(true, "the context has ended (End was called)".to_string())];
        };
        let mut found = Vec::new();
        let text = match &mut self.canonical {
            Some(canonical) => {
                let (rib, problems) = canonical.format(text);
                found.extend(problems);
                rib
            }
            None => text.to_string(),
        };
        let mut problems = Vec::new();
        // A request may render a frame (`WorldEnd`): without the GIL, so
        // other Python threads go on. The context stays on this thread.
        let c = SendPtr(c as *mut sheen_ri::Context);
        py.detach(move || {
            let c = c;
            // SAFETY: `c` is this object's context, borrowed mutably by
            // this call; the closure runs on this thread and ends before
            // the call returns.
            let c = unsafe { &mut *c.0 };
            match block {
                1 => c.open_block(text, &mut problems),
                -1 => c.close_block(text, &mut problems),
                _ => c.send(text, &mut problems),
            }
            c.collect(&mut problems);
            found.extend(from_ri(problems));
            found
        })
    }

    /// `End`: a world still open is rendered; the "memory" images of the
    /// whole context and the problems.
    fn end(&mut self, py: Python<'_>) -> (Vec<Image>, Vec<Problem>) {
        let mut problems = Vec::new();
        if let Some(c) = self.inner.take() {
            let c = SendPtr(Box::into_raw(Box::new(c)));
            py.detach(|| {
                let c = c;
                // SAFETY: made by `into_raw` just above, owned here.
                let c = unsafe { Box::from_raw(c.0) };
                c.end(&mut problems);
            });
        }
        let images = std::mem::take(&mut *self.memory.borrow_mut());
        (images_to_py(py, images), from_ri(problems))
    }

    /// `TransformPoints`: the points (x, y, z after one another) carried
    /// from space `from` to space `to` as the scene stands now, or why not.
    fn transform_points(&mut self, from: &str, to: &str, mut points: Vec<f32>) -> (Option<Vec<f32>>, String) {
        let Some(c) = self.inner.as_mut() else {
            return (None, "the context has ended (End was called)".to_string());
        };
        match c.transform_points(from, to, &mut points) {
            Ok(()) => (Some(points), String::new()),
            Err(why) => (None, why),
        }
    }

    /// Whether `End` has been called.
    fn ended(&self) -> bool {
        self.inner.is_none()
    }
}

/// A pointer to state that stays on this thread, carried into a closure
/// that `detach` requires to be `Send` (it runs on the same thread).
struct SendPtr<T>(*mut T);
// SAFETY: see the uses: the pointee is only touched on the thread that
// owns it, inside `detach`, which runs its closure on that thread.
unsafe impl<T> Send for SendPtr<T> {}

/// Python loads an extension's symbols privately (`RTLD_LOCAL`), so a
/// `Procedural "DynamicLoad"` plug-in would not find the `Ri…` procedures
/// this module carries: it is opened again, globally, once (glibc promotes
/// a library already loaded when given `RTLD_NOLOAD | RTLD_GLOBAL`).
#[cfg(target_os = "linux")]
fn export_ri_symbols() {
    use std::ffi::{c_char, c_int, c_void};
    #[repr(C)]
    struct DlInfo {
        fname: *const c_char,
        fbase: *mut c_void,
        sname: *const c_char,
        saddr: *mut c_void,
    }
    extern "C" {
        fn dladdr(addr: *const c_void, info: *mut DlInfo) -> c_int;
        fn dlopen(filename: *const c_char, flags: c_int) -> *mut c_void;
    }
    // glibc's <dlfcn.h>.
    const RTLD_NOW: c_int = 2;
    const RTLD_NOLOAD: c_int = 4;
    const RTLD_GLOBAL: c_int = 0x100;
    let mut info = DlInfo {
        fname: std::ptr::null(),
        fbase: std::ptr::null_mut(),
        sname: std::ptr::null(),
        saddr: std::ptr::null_mut(),
    };
    let here = sheen_ri::RiSphereV as *const c_void;
    // SAFETY: `here` is a function of this library; dladdr fills `info`,
    // whose file name is read while the library is loaded. The handle
    // dlopen gives is kept (never closed): the library stays loaded anyway.
    unsafe {
        if dladdr(here, &mut info) != 0 && !info.fname.is_null() {
            dlopen(info.fname, RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL);
        }
    }
}

#[pymodule]
fn _sheen(m: &Bound<'_, PyModule>) -> PyResult<()> {
    #[cfg(target_os = "linux")]
    export_ri_symbols();
    m.add_class::<Context>()?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(shader_info, m)?)?;
    Ok(())
}
