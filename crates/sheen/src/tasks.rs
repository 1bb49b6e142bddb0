//! `sheen render` as a task of a larger job: some frames of a sequence, or
//! one region of each frame written as a tile (the `tiles` module), and
//! with `--resume` nothing at all when the task's output already records
//! the same inputs — so a farm can run a task again after a crash, or run
//! it twice, and get the same files.
//!
//! How a task knows it is done: a tile records what it was rendered from
//! (scene fingerprint, frame, version, its pixels and its frame's, and
//! every file read — archives, shaders, textures — with its contents'
//! fingerprint) and is written atomically, so a tile that reads back whole
//! with the same record, and whose textures still have those contents, is
//! finished. A whole frame gets a small marker beside its first display
//! (`.NAME.sheen-done`) written only after every display of the frame was
//! written without error, recording the same things and the images.

use crate::tiles::{self, Input, InputKind, Region, TileOrigin};
use crate::{progress, write_images, ErrorCount};
use serde_json::json;
use sheen_diag::{Diagnostic, Reporter, SourceMap};
use sheen_reyes::RenderSettings;
use sheen_scene::{Frame, FrameSink};
use sheen_tex::TextureCache;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What a task is: the scene it reads and what part of it it makes.
#[derive(Clone, Debug)]
pub struct Task {
    /// The RIB file as given, and its [`tiles::fingerprint`].
    pub scene: String,
    pub scene_hash: String,
    pub region: Option<Region>,
    /// Skip a frame or tile whose output already records these inputs.
    pub resume: bool,
    /// The directory the task runs in (relative display names are there).
    pub workdir: PathBuf,
}

/// Renders each frame as a task and writes its images or its tile.
pub struct TaskSink<'a> {
    /// Where the scene's files were registered, with their fingerprints
    /// ([`SourceMap::keep_fingerprints`] on before the scene is read).
    pub map: &'a SourceMap,
    pub reporter: &'a dyn Reporter,
    pub settings: &'a RenderSettings,
    pub stats: bool,
    pub task: &'a Task,
}

impl FrameSink for TaskSink<'_> {
    fn frame(&mut self, mut frame: Frame) {
        let first = match frame.options.displays.first() {
            Some(d) => d.name.clone(),
            None => sheen_reyes::default_display().name,
        };
        let Some(region) = self.task.region else {
            return self.whole_frame(&frame, &first);
        };
        let mut whole = tiles::frame_region(&frame.options);
        if let Region::Crop(_) = region {
            // `--crop` replaces the scene's crop window, so its tiles are
            // parts of the whole picture.
            frame.options.crop_window = [0.0, 1.0, 0.0, 1.0];
            whole = tiles::frame_region(&frame.options);
        }
        let rect = region.rect(frame.options.xres, frame.options.yres, whole);
        let at = frame_name(frame.number);
        if rect.is_empty() {
            self.reporter.report(Diagnostic::error(format!(
                "{} holds no pixel of {at} ({}×{} pixels); use fewer tiles or a wider crop",
                describe(&region),
                whole.width(),
                whole.height()
            )));
            return;
        }
        let path = tiles::tile_path(&first, frame.number, &region, rect);
        let origin = TileOrigin {
            version: tiles::VERSION.to_string(),
            scene: self.task.scene.clone(),
            scene_hash: self.task.scene_hash.clone(),
            frame: frame.number,
            whole,
            rect,
            tiling: match region {
                Region::Tile { tiling, index } => Some((tiling, index)),
                Region::Crop(_) => None,
            },
            workdir: self.task.workdir.clone(),
            inputs: self.scene_inputs(),
        };
        let lookup = sheen_reyes::texture_cache(&frame);
        let resolve = |name: &str| lookup.resolve(name).ok();
        if self.task.resume
            && tiles::read_tile_origin(&path).is_some_and(|o| o.still_current(&origin, resolve))
        {
            self.reporter.report(Diagnostic::note_only(format!(
                "{} is already rendered from this scene; skipping it (--resume)",
                path.display()
            )));
            return;
        }
        let (settings, textures) = self.with_textures(&frame);
        let settings = RenderSettings { region: Some(rect), ..settings };
        let output = sheen_reyes::render(&frame, &settings, self.reporter);
        if self.stats {
            eprint!("{}", progress::stats_text(&output.stats));
        }
        if output.images.is_empty() {
            return;
        }
        let mut origin = origin;
        origin.inputs.extend(self.texture_inputs(&textures));
        if let Err(e) = tiles::write_tile(&path, &origin, &output.images) {
            self.reporter.report(Diagnostic::error(format!("{e} (the tile of {at})")));
        }
    }
}

impl TaskSink<'_> {
    /// The scene's files read so far (the RIB file, archives, shaders and
    /// their includes), by absolute path; the standard shaders and text
    /// that is no file (`<stdin>`, `-D` macros) are Sheen's version's or
    /// the command's, recorded otherwise.
    fn scene_inputs(&self) -> Vec<Input> {
        let not_a_file = |n: &str| n.starts_with("@/") || (n.starts_with('<') && n.ends_with('>'));
        self.map
            .files()
            .iter()
            .filter(|f| !not_a_file(&f.name))
            .map(|f| Input {
                kind: InputKind::Scene,
                name: absolute(&self.task.workdir, Path::new(&f.name)).to_string_lossy().into_owned(),
                file: None,
                hash: f.fingerprint.map(|h| format!("{h:016x}")),
            })
            .collect()
    }

    /// The render's settings with a texture cache this task keeps, to ask
    /// it afterwards which files it read.
    fn with_textures(&self, frame: &Frame) -> (RenderSettings, Arc<TextureCache>) {
        let textures =
            self.settings.textures.clone().unwrap_or_else(|| Arc::new(sheen_reyes::texture_cache(frame)));
        (RenderSettings { textures: Some(textures.clone()), ..self.settings.clone() }, textures)
    }

    /// The textures (and point clouds) a render looked up, each with the
    /// fingerprint of the file it was found as.
    fn texture_inputs(&self, textures: &TextureCache) -> Vec<Input> {
        textures
            .files_read()
            .into_iter()
            .map(|(name, file)| {
                let file = file.map(|p| absolute(&self.task.workdir, &p));
                Input {
                    kind: InputKind::Texture,
                    hash: file.as_deref().and_then(tiles::file_fingerprint),
                    file: file.map(|p| p.to_string_lossy().into_owned()),
                    name,
                }
            })
            .collect()
    }

    fn whole_frame(&mut self, frame: &Frame, first: &str) {
        let marker = done_marker(Path::new(first));
        let record = json!({
            "version": tiles::VERSION,
            "scene": self.task.scene,
            "scene_hash": self.task.scene_hash,
            "frame": frame.number,
            "workdir": self.task.workdir.to_string_lossy(),
        });
        let scene_inputs = self.scene_inputs();
        let lookup = sheen_reyes::texture_cache(frame);
        let resolve = |name: &str| lookup.resolve(name).ok();
        if self.task.resume && is_done(&marker, &record, &scene_inputs, resolve) {
            self.reporter.report(Diagnostic::note_only(format!(
                "{} is already rendered from this scene; skipping it (--resume)",
                frame_name(frame.number)
            )));
            return;
        }
        let (settings, textures) = self.with_textures(frame);
        let output = sheen_reyes::render(frame, &settings, self.reporter);
        if self.stats {
            eprint!("{}", progress::stats_text(&output.stats));
        }
        let files: Vec<String> = output.images.iter().map(|i| i.display.name.clone()).collect();
        let errors = ErrorCount::new(self.reporter);
        write_images(output.images, &errors);
        if self.task.resume && errors.errors() == 0 {
            let mut record = record;
            record["files"] = json!(files);
            let inputs = scene_inputs.into_iter().chain(self.texture_inputs(&textures));
            record["inputs"] = json!(inputs.map(|i| i.to_json()).collect::<Vec<_>>());
            if let Err(e) = crate::display::write_atomically(&marker, record.to_string().as_bytes()) {
                self.reporter
                    .report(Diagnostic::warning(format!("{e}: a rerun will render the frame again")));
            }
        }
    }
}

/// `path` made absolute from `workdir`, without `./` in it.
fn absolute(workdir: &Path, path: &Path) -> PathBuf {
    let joined = workdir.join(path);
    joined.components().filter(|c| *c != std::path::Component::CurDir).collect()
}

/// `dir/.NAME.sheen-done` beside a frame's first display `dir/NAME`.
fn done_marker(first: &Path) -> PathBuf {
    let name = first.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    first.with_file_name(format!(".{name}.sheen-done"))
}

/// Whether `marker` records `record`, every image it lists still exists,
/// and the files it was rendered from are still what they were (see
/// [`tiles::inputs_current`]).
fn is_done(
    marker: &Path,
    record: &serde_json::Value,
    scene_inputs: &[Input],
    resolve: impl Fn(&str) -> Option<PathBuf>,
) -> bool {
    let Ok(text) = std::fs::read_to_string(marker) else { return false };
    let Ok(mut found) = serde_json::from_str::<serde_json::Value>(&text) else { return false };
    let files = found.as_object_mut().and_then(|o| o.remove("files"));
    let inputs = found.as_object_mut().and_then(|o| o.remove("inputs"));
    let files_exist = files
        .as_ref()
        .and_then(|f| f.as_array())
        .is_some_and(|f| f.iter().all(|n| n.as_str().is_some_and(|n| Path::new(n).is_file())));
    let inputs: Option<Vec<Input>> =
        inputs.as_ref().and_then(|i| i.as_array()).and_then(|i| i.iter().map(Input::from_json).collect());
    files_exist
        && &found == record
        && inputs.is_some_and(|recorded| tiles::inputs_current(&recorded, scene_inputs, resolve))
}

fn frame_name(number: Option<i32>) -> String {
    number.map(|n| format!("frame {n}")).unwrap_or_else(|| "the frame".into())
}

fn describe(region: &Region) -> String {
    match region {
        Region::Tile { tiling, index } => format!("tile {index} of {}x{}", tiling.columns, tiling.rows),
        Region::Crop([a, b, c, d]) => format!("--crop {a} {b} {c} {d}"),
    }
}
