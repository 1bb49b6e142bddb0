//! Requests that bring in more RIB (rib.md §8.12, §9, §11.2): objects
//! (`ObjectBegin` … `ObjectInstance`) and inline archives (`ArchiveBegin`
//! … `ReadArchive`), both recorded by the reader and read again where they
//! are used; `ReadArchive` of a file along the archive search path; and the
//! procedurals `DelayedReadArchive` and `RunProgram`, each inside an
//! attribute block (`DynamicLoad` is `plugins.rs`). A procedural whose bound the camera cannot see — off
//! the image, or wholly nearer or farther than the clipping planes — is
//! never read or run, as in renderers that expand procedurals when their
//! bound first reaches a bucket; one that is seen is expanded at once.

use crate::frame::{InstanceOf, Projection};
use crate::scene::{BlockKind, Scene};
use crate::shaders::split_search_path;
use sheen_diag::{Diagnostic, Reporter, Span};
use sheen_math::Vec3;
use sheen_rib::{Include, Loc, Make, ParamList, Recording, Values};
use sheen_rsl::{ShaderProgram, ValueType};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{sync_channel, Receiver, RecvTimeoutError};
use std::time::Duration;

/// A running `RunProgram` helper: asked for one expansion at a time. Its
/// output is read by a thread of its own, so that a helper that stops
/// talking (or never started) is given up on instead of hanging the render.
pub(crate) struct Program {
    child: Child,
    stdin: ChildStdin,
    /// Chunks of the helper's output; an empty chunk or an error when it ends.
    output: Receiver<std::io::Result<Vec<u8>>>,
    /// Bytes read after the end of the last reply: the start of the next.
    pending: Vec<u8>,
}

/// How long a helper may go without sending anything while a reply is
/// awaited, and how large one reply may grow: beyond either, it is stopped.
const REPLY_SILENCE: Duration = Duration::from_secs(30);
const REPLY_BYTES: usize = 512 << 20;

impl Program {
    fn start(mut child: Child) -> Option<Program> {
        let (stdin, mut stdout) = (child.stdin.take()?, child.stdout.take()?);
        // Bounded, so a helper that writes without end waits for the reader.
        let (send, output) = sync_channel(16);
        std::thread::spawn(move || loop {
            let mut chunk = vec![0; 64 << 10];
            match stdout.read(&mut chunk) {
                Ok(n) => {
                    chunk.truncate(n);
                    if send.send(Ok(chunk)).is_err() || n == 0 {
                        return;
                    }
                }
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => {
                    let _ = send.send(Err(e));
                    return;
                }
            }
        });
        Some(Program { child, stdin, output, pending: Vec::new() })
    }

    /// The next reply, up to (not including) the byte 0377.
    fn reply(&mut self, name: &str, silence: Duration, most: usize) -> Result<Vec<u8>, String> {
        let mut rib = std::mem::take(&mut self.pending);
        let mut searched = 0;
        loop {
            if let Some(i) = rib[searched..].iter().position(|&b| b == 0o377) {
                self.pending = rib.split_off(searched + i + 1);
                rib.pop();
                return Ok(rib);
            }
            if rib.len() > most {
                return Err(format!(
                    "`{name}` sent more than {} MB without finishing its reply with the byte \\377; stopping it",
                    most >> 20
                ));
            }
            searched = rib.len();
            match self.output.recv_timeout(silence) {
                Ok(Ok(chunk)) if !chunk.is_empty() => rib.extend_from_slice(&chunk),
                Err(RecvTimeoutError::Timeout) => {
                    return Err(format!(
                        "`{name}` sent nothing for {} s without finishing its reply with the byte \\377; stopping it",
                        silence.as_secs_f32()
                    ))
                }
                _ => return Err(format!("`{name}` ended without finishing its reply with the byte \\377")),
            }
        }
    }
}

impl Drop for Program {
    fn drop(&mut self) {
        // Its requests have all been answered (or it is being given up on).
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Scene<'_> {
    /// `ObjectBegin` or `ArchiveBegin`: the reader is asked to record the
    /// block under `name`.
    pub(crate) fn begin_definition(&mut self, request: &str, name: String, at: Loc) -> bool {
        if self.refused_in_motion(request, at) {
            return false;
        }
        self.defining = Some((name, at.request));
        true
    }

    /// `ObjectEnd` or `ArchiveEnd` with the block recorded.
    pub(crate) fn end_definition(
        &mut self,
        request: &str,
        begin: &str,
        body: Option<Recording>,
        at: Loc,
        object: bool,
    ) {
        let (Some(body), Some((name, _))) = (body, self.defining.take()) else {
            self.error(format!("`{request}` without a matching `{begin}`; ignoring it"), at.request);
            return;
        };
        // Those defined in a world block end with it.
        let table = match (&mut self.world, object) {
            (Some(w), true) => &mut w.objects,
            (Some(w), false) => &mut w.archives,
            (None, true) => &mut self.outer_objects,
            (None, false) => &mut self.outer_archives,
        };
        table.insert(name, body);
    }

    /// `ObjectInstance`: the object's requests read again in an attribute
    /// block, so that it takes the attributes and transformation in force
    /// here (rib.md §9) and changes none of them.
    pub(crate) fn instance(&mut self, handle: &str, at: Loc, include: &mut dyn Include) {
        if self.refused_in_motion("ObjectInstance", at) || !self.world_for("ObjectInstance", at) {
            return;
        }
        let found = self
            .world
            .as_ref()
            .and_then(|w| w.objects.get(handle))
            .or_else(|| self.outer_objects.get(handle));
        let Some(body) = found.cloned() else {
            self.unknown_handle("object", handle, at.arg(0));
            return;
        };
        // The primitives of the outermost copy are marked as such (a copy
        // of an object holding copies of others is one copy of it all).
        let outermost = self.instancing.is_none();
        if outermost {
            self.copies += 1;
            let placement = self.state.ctm;
            self.instancing = Some(InstanceOf { object: body.id(), copy: self.copies, index: 0, placement });
        }
        self.begin(BlockKind::Barrier, at.request);
        include.replay(&body, at.arg(0), self);
        self.end_barrier(body.label());
        if outermost {
            self.instancing = None;
        }
    }

    /// `ReadArchive`: an inline archive of that name, else a file on the
    /// archive search path.
    pub(crate) fn read_archive_named(&mut self, name: &str, at: Loc, include: &mut dyn Include) {
        let inline =
            self.world.as_ref().and_then(|w| w.archives.get(name)).or_else(|| self.outer_archives.get(name));
        if let Some(body) = inline.cloned() {
            include.replay(&body, at.arg(0), self);
        } else if let Some(path) = self.find_file("archive", name, at.arg(0)) {
            include.read_file(&path, at.arg(0), self);
        }
    }

    /// Finds `name` along the `kind` search path (rib.md §3.4), where `@`
    /// stands for the directory of the file being read and the working
    /// directory; that file's directory is searched last in any case. Not
    /// found is reported at `at`: an error in a render, a warning in a
    /// check.
    pub(crate) fn find_file(&mut self, kind: &str, name: &str, at: Span) -> Option<PathBuf> {
        let searched = match self.search(kind, name, at) {
            Ok(found) => return Some(found),
            Err(dirs) if dirs.is_empty() => String::new(),
            Err(dirs) => {
                let list: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
                format!(" (searched: {})", list.join(", "))
            }
        };
        self.reporter.report(
            Diagnostic::new(self.missing(), format!("there is no {kind} file `{name}`{searched}")).at(at),
        );
        if self.checking && kind == "archive" && self.handles_elsewhere.is_none() {
            self.handles_elsewhere = Some(format!("the archive `{name}`, not found, may declare it"));
        }
        None
    }

    /// Where `name` is along the `kind` search path for the file read at
    /// `at`, or the directories searched in vain.
    pub(crate) fn search(&self, kind: &str, name: &str, at: Span) -> Result<PathBuf, Vec<PathBuf>> {
        let here = self
            .map
            .get(at.file)
            .and_then(|f| Path::new(&f.name).parent().map(Path::to_path_buf))
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or_else(|| PathBuf::from("."));
        let mut dirs: Vec<PathBuf> = Vec::new();
        if Path::new(name).is_absolute() {
            if Path::new(name).is_file() {
                return Ok(PathBuf::from(name));
            }
        } else {
            for entry in split_search_path(self.options.options.search_paths.get(kind)) {
                if entry == "@" {
                    dirs.extend([here.clone(), PathBuf::from(".")]);
                } else {
                    dirs.push(PathBuf::from(entry));
                }
            }
            dirs.push(here);
            let mut seen = Vec::new();
            dirs.retain(|d| {
                let new = !seen.contains(d);
                seen.push(d.clone());
                new
            });
            if let Some(found) = dirs.iter().map(|d| d.join(name)).find(|p| p.is_file()) {
                return Ok(found);
            }
        }
        Err(dirs)
    }

    /// The pictures a `MakeTexture`-family request reads (named relative
    /// to the working directory), each missing one reported at its
    /// argument.
    pub(crate) fn check_pictures(&self, request: &Make, at: Loc) {
        let pictures: Vec<(usize, &str)> = match *request {
            Make::Texture { picture, .. }
            | Make::LatLongEnvironment { picture, .. }
            | Make::Shadow { picture, .. } => {
                vec![(0, picture)]
            }
            Make::CubeFaceEnvironment { faces, .. } => faces.into_iter().enumerate().collect(),
            Make::Occlusion { pictures, .. } => pictures.iter().map(|p| (0, p.as_str())).collect(),
        };
        for (arg, picture) in pictures {
            if !Path::new(picture).is_file() && !self.produced.contains(picture) {
                let message =
                    format!("there is no picture `{picture}` for this `{}`", request.request_name());
                self.reporter.report(Diagnostic::new(self.missing(), message).at(at.arg(arg)));
            }
        }
    }

    /// `sheen check`: a string the shader is given that names a texture,
    /// environment or shadow map file (by its extension) must name a file
    /// along the texture search path, or one the scene makes first.
    pub(crate) fn check_texture_params(&self, program: &ShaderProgram, params: &ParamList) {
        const MAP_EXTENSIONS: &[&str] = &[
            "tx", "tex", "tdl", "tif", "tiff", "png", "exr", "jpg", "jpeg", "shd", "sm", "zfile", "env",
            "map",
        ];
        for p in params {
            let Some((_, info)) = program.param(&p.name) else { continue };
            let Values::Strings(values) = &p.values else { continue };
            if info.ty.base != ValueType::String {
                continue;
            }
            for name in values {
                let ext = Path::new(name).extension().and_then(|e| e.to_str()).unwrap_or("");
                let is_map = MAP_EXTENSIONS.iter().any(|m| m.eq_ignore_ascii_case(ext));
                if !is_map || self.produced.contains(name.as_str()) || Path::new(name).is_file() {
                    continue;
                }
                if self.search("texture", name, p.value_span).is_err() {
                    let message = format!(
                        "there is no texture file `{name}` for parameter `{}` of shader `{}`",
                        p.name, program.name
                    );
                    self.reporter.report(Diagnostic::warning(message).at(p.value_span));
                }
            }
        }
    }

    pub(crate) fn run_procedural(
        &mut self,
        kind: &str,
        args: &[String],
        bound: [f32; 6],
        at: Loc,
        include: &mut dyn Include,
    ) {
        let known = matches!(kind, "DelayedReadArchive" | "RunProgram" | "DynamicLoad");
        if known && !self.checking && !self.may_be_seen(bound) {
            return;
        }
        match (kind, args) {
            ("DelayedReadArchive", [file, ..]) => {
                let Some(path) = self.find_file("archive", file, at.arg(1)) else { return };
                self.begin(BlockKind::Barrier, at.request);
                include.read_file(&path, at.arg(1), self);
                self.end_barrier(&format!("`{}`", path.display()));
            }
            ("RunProgram", [command, data, ..]) => {
                let detail = self.raster_area(bound);
                match self.run_program(command, data, detail, at.arg(1)) {
                    Ok(rib) => {
                        self.begin(BlockKind::Barrier, at.request);
                        include.read_bytes(command, &rib, at.arg(1), self);
                        self.end_barrier(&format!("the output of `{command}`"));
                    }
                    // Once per program: the same helper fails the same way.
                    Err(message) => {
                        if self.said.insert(format!("program {command}")) {
                            self.error(message, at.arg(1));
                        }
                    }
                }
            }
            ("DynamicLoad", [library, parameters, ..]) => {
                self.dynamic_load(library, parameters, bound, at, include);
            }
            ("DelayedReadArchive" | "RunProgram" | "DynamicLoad", _) => {
                let needs = match kind {
                    "DelayedReadArchive" => "the file to read",
                    "RunProgram" => "the program to run and the data it is given",
                    _ => "the library to load and its arguments",
                };
                self.error(format!("`Procedural \"{kind}\"` needs {needs}"), at.arg(1));
            }
            (other, _) => self.error(
                format!(
                    "unknown procedural `{other}`; expected \"DelayedReadArchive\", \"RunProgram\" or \"DynamicLoad\""
                ),
                at.arg(0),
            ),
        }
    }

    /// Asks the `RunProgram` helper `command` (started on first use and
    /// kept running) for one expansion, with the protocol of rib.md §8.12:
    /// the line "detail datablock", answered by RIB ending in the byte 0377.
    /// The program is looked for along the procedural search path, then
    /// the system's.
    fn run_program(&mut self, command: &str, data: &str, detail: f32, at: Span) -> Result<Vec<u8>, String> {
        let name = command.split_whitespace().next().unwrap_or_default().to_string();
        if !self.programs.contains_key(command) {
            let mut words = command.split_whitespace();
            let Some(program) = words.next() else {
                return Err("`Procedural \"RunProgram\"` names no program".to_string());
            };
            let path = self.search("procedural", program, at).unwrap_or_else(|_| PathBuf::from(program));
            let child = Command::new(path)
                .args(words)
                .stdin(Stdio::piped())
                .stdout(Stdio::piped())
                .spawn()
                .map_err(|e| format!("cannot run `{program}`: {}", io_reason(&e)))?;
            let Some(helper) = Program::start(child) else {
                return Err(format!("cannot talk to `{program}`"));
            };
            self.programs.insert(command.to_string(), helper);
        }
        let Some(p) = self.programs.get_mut(command) else { return Err(format!("cannot talk to `{name}`")) };
        let reply = match writeln!(p.stdin, "{detail} {data}").and_then(|_| p.stdin.flush()) {
            Ok(()) => p.reply(&name, REPLY_SILENCE, REPLY_BYTES),
            Err(_) => Err(format!("`{name}` ended without finishing its reply with the byte \\377")),
        };
        if reply.is_err() {
            self.programs.remove(command);
        }
        reply
    }

    pub(crate) fn stop_programs(&mut self) {
        self.programs.clear();
    }

    /// The area in pixels that a box in the current space covers on the
    /// screen, for a procedural's detail; a box reaching behind the eye
    /// covers "everything" (1e30).
    /// The raster-space rectangle (x0, y0, x1, y1) of an object-space bound
    /// and its nearest and farthest camera depths; the rectangle is `None`
    /// when the bound reaches behind the eye, so it has no rectangle.
    fn raster_rect(&self, b: [f32; 6]) -> Option<(Option<[f32; 4]>, f32, f32)> {
        let w = self.world.as_ref()?;
        let (camera, o) = (&w.frame.camera, &w.frame.options);
        let to_camera = self.state.ctm * camera.world_to_camera;
        let aspect = o.frame_aspect.unwrap_or(o.xres as f32 * o.pixel_aspect / o.yres as f32);
        let [l, r, bottom, top] = o.screen_window.unwrap_or(if aspect >= 1.0 {
            [-aspect, aspect, -1.0, 1.0]
        } else {
            [-1.0, 1.0, -1.0 / aspect, 1.0 / aspect]
        });
        let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
        let (mut near, mut far) = (f32::INFINITY, f32::NEG_INFINITY);
        let mut behind_eye = false;
        for i in 0..8 {
            let corner = Vec3::new(b[i & 1], b[2 + (i >> 1 & 1)], b[4 + (i >> 2 & 1)]);
            let c = camera.pre_projection.transform_point(to_camera.transform_point(corner));
            (near, far) = (near.min(c.z), far.max(c.z));
            let (x, y) = match camera.projection {
                Projection::Perspective { fov } => {
                    if c.z <= 1e-6 {
                        behind_eye = true;
                        continue;
                    }
                    let s = (fov.to_radians() * 0.5).tan();
                    (c.x / (s * c.z), c.y / (s * c.z))
                }
                Projection::Orthographic | Projection::None => (c.x, c.y),
            };
            let raster = [(x - l) / (r - l) * o.xres as f32, (top - y) / (top - bottom) * o.yres as f32];
            for k in 0..2 {
                lo[k] = lo[k].min(raster[k]);
                hi[k] = hi[k].max(raster[k]);
            }
        }
        let rect = (!behind_eye).then_some([lo[0], lo[1], hi[0], hi[1]]);
        Some((rect, near, far))
    }

    /// The raster area a procedural's bound covers (its "detail").
    pub(crate) fn raster_area(&self, b: [f32; 6]) -> f32 {
        match self.raster_rect(b) {
            Some((Some([x0, y0, x1, y1]), _, _)) => (x1 - x0) * (y1 - y0),
            Some((None, _, _)) => 1e30,
            None => 0.0,
        }
    }

    /// Whether anything inside the object-space bound `b` could reach the
    /// image: false only when the bound lies wholly outside the clipping
    /// range, or (for a still camera in focus) wholly off the image and its
    /// crop window grown by the pixel filter.
    pub(crate) fn may_be_seen(&self, b: [f32; 6]) -> bool {
        let Some((rect, near, far)) = self.raster_rect(b) else { return true };
        let Some(w) = &self.world else { return true };
        let o = &w.frame.options;
        if far < o.clipping.0 || near > o.clipping.1 {
            return false;
        }
        // Blur can carry geometry anywhere on the image.
        let blurred = o.depth_of_field.is_some()
            || !self.state.ctm_keys.is_empty()
            || !w.frame.camera.motion.is_empty();
        let Some([x0, y0, x1, y1]) = rect.filter(|_| !blurred) else { return true };
        let [cx0, cx1, cy0, cy1] = o.crop_window;
        let (mx, my) = (0.5 * o.filter.xwidth + 1.0, 0.5 * o.filter.ywidth + 1.0);
        let (xres, yres) = (o.xres as f32, o.yres as f32);
        !(x1 < cx0 * xres - mx || x0 > cx1 * xres + mx || y1 < cy0 * yres - my || y0 > cy1 * yres + my)
    }
}

/// The file a `Make*` request writes.
pub(crate) fn made_file<'a>(request: &Make<'a>) -> &'a str {
    match *request {
        Make::Texture { texture, .. }
        | Make::LatLongEnvironment { texture, .. }
        | Make::CubeFaceEnvironment { texture, .. }
        | Make::Shadow { texture, .. }
        | Make::Occlusion { texture, .. } => texture,
    }
}

/// An I/O error in a few words.
fn io_reason(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such program".into(),
        std::io::ErrorKind::PermissionDenied => "permission denied".into(),
        _ => e.to_string(),
    }
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    fn helper(script: &str) -> Program {
        let child = Command::new("/bin/sh")
            .args(["-c", script])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        Program::start(child).unwrap()
    }

    #[test]
    fn replies_are_split_at_the_byte_0377() {
        let mut p = helper("printf 'Sphere 1 -1 1 360\\377Disk 0 1 360\\377'");
        let s = Duration::from_secs(5);
        assert_eq!(p.reply("h", s, 1 << 20).unwrap(), b"Sphere 1 -1 1 360");
        assert_eq!(p.reply("h", s, 1 << 20).unwrap(), b"Disk 0 1 360");
        assert_eq!(
            p.reply("h", s, 1 << 20),
            Err("`h` ended without finishing its reply with the byte \\377".into())
        );
    }

    #[test]
    fn a_helper_that_stops_talking_is_given_up_on() {
        // `cat` echoes the request and then waits for more: it never answers.
        let mut p = helper("printf 'Sphere'; exec sleep 60");
        assert_eq!(
            p.reply("cat", Duration::from_millis(200), 1 << 20),
            Err("`cat` sent nothing for 0.2 s without finishing its reply with the byte \\377; stopping it"
                .into())
        );
    }

    #[test]
    fn a_helper_that_talks_without_end_is_stopped() {
        let mut p = helper("exec yes");
        assert_eq!(
            p.reply("yes", Duration::from_secs(5), 1 << 20),
            Err("`yes` sent more than 1 MB without finishing its reply with the byte \\377; stopping it"
                .into())
        );
    }
}
