//! `sheen`: the command line of the Sheen renderer.
//!
//! In: RIB scenes (files, `-` for standard input) and RSL shader sources.
//! Out: images (through the display drivers), or diagnostics for people on
//! standard error. `sheen render` renders, `sheen check` reports every
//! problem without rendering, `sheen info` describes a shader, `sheen lsp`
//! answers an editor over the Language Server Protocol (the `lsp` module),
//! `sheen serve` serves live look-dev to a browser (`sheen::serve`).
//! `sheen stitch` joins tiles that `sheen render --tile` made, and `sheen
//! farm` hands frames and tiles to a scheduler (the `farm` module).
//! The exit status is 0 only when no error was reported (warnings do not
//! count).

mod farm;
mod lsp;
mod report;
mod rib_format;
mod txmake;

use clap::{Args, Parser, Subcommand};
use report::StderrReporter;
use sheen::{progress, resources, tasks, tiles, RenderSink};
use sheen_diag::{Diagnostic, Reporter, SourceMap};
use sheen_reyes::RenderSettings;
// The RI's C symbols, exported for `Procedural "DynamicLoad"` plug-ins (build.rs).
use sheen_ri as _;
use sheen_rsl::{CompileOptions, ShaderProgram};
use sheen_scene::{FileShaderLoader, Frame, FrameSink, Scene, ShaderSource};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

#[derive(Parser)]
#[command(name = "sheen", version, about = "A RenderMan-compatible renderer: RIB and RSL in, images out")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a RIB scene (`-` reads standard input); images go where its
    /// `Display` requests say.
    Render {
        file: String,
        /// Worker threads (default: every core).
        #[arg(long)]
        threads: Option<usize>,
        /// Do not print warnings (nor the progress bar).
        #[arg(long, short)]
        quiet: bool,
        /// Print counts and times of each render.
        #[arg(long)]
        stats: bool,
        #[command(flatten)]
        task: TaskFlags,
    },
    /// Join tiles made by `sheen render --tiles … --tile I` (or `--crop`)
    /// into the images of their frames, byte for byte those a whole render
    /// writes; refuses tiles that overlap, leave a gap or come from another
    /// scene or other settings, writing nothing then.
    Stitch {
        #[arg(required = true, value_name = "TILES")]
        tiles: Vec<PathBuf>,
        /// Write the frame's first display here (its format by the
        /// extension: .tif, .png, .exr), the others beside it. Without it,
        /// every display goes where the whole render would write it.
        #[arg(short, long, value_name = "FILE")]
        output: Option<PathBuf>,
    },
    /// Compile shaders (.sl) or read scenes (.rib) and report every problem,
    /// rendering nothing.
    Check {
        #[arg(required = true)]
        files: Vec<PathBuf>,
        #[command(flatten)]
        flags: CompilerFlags,
    },
    /// Read a RIB scene (`-` reads standard input) and print it back as
    /// clean ASCII RIB: one request a line, numbers normalised,
    /// declarations inlined.
    Rib {
        file: String,
        #[arg(long, required = true)]
        format: bool,
    },
    /// Describe a shader: its type, name and parameters (`--headers`: list
    /// the standard headers `#include` finds without an include directory).
    Info {
        /// A shader name on the search path, or a path to a .sl file.
        #[arg(required_unless_present = "headers")]
        shader: Option<String>,
        /// List the standard headers (and the names each gives) instead.
        #[arg(long)]
        headers: bool,
        #[command(flatten)]
        flags: CompilerFlags,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Compile a shader, reporting every problem; `--emit ir` prints the
    /// compiled program (one instruction a line, under its source line).
    Compile {
        file: PathBuf,
        #[command(flatten)]
        flags: CompilerFlags,
        /// What to print: `ir`.
        #[arg(long, value_name = "WHAT", value_parser = ["ir"])]
        emit: Option<String>,
    },
    /// Make a mip-mapped texture, environment or shadow map from pictures:
    /// `[-mode|-smode|-tmode black|periodic|clamp] [-filter NAME]
    /// [-filterwidth W] [-resize up|down|round|none] [-envlatl | -envcube
    /// PX NX PY NY PZ NZ [-fov DEG] | -shadow] [-byte|-short|-float] IN OUT`.
    Txmake {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true, value_name = "ARGS")]
        args: Vec<String>,
    },
    /// Run a scene on a render farm: `submit` splits it into tasks (a
    /// frame, or a frame's tile, each) and a stitch, and hands them to
    /// Slurm or writes them as a task list; `status` and `cancel` follow
    /// what was submitted.
    Farm {
        #[command(subcommand)]
        action: FarmAction,
    },
    /// Serve the Language Server Protocol on standard input and output, for
    /// editors: diagnostics as you type, hover, go-to-definition,
    /// completion and document symbols for `.sl` files.
    Lsp,
    /// Serve live look-dev of a scene on http://127.0.0.1: the render as
    /// it happens, every shader instance's parameters to edit, and each
    /// shader's source to change and save.
    Serve {
        file: PathBuf,
        /// The port to listen on (0: any free one); the address is printed.
        #[arg(long, default_value_t = sheen::serve::DEFAULT_PORT)]
        port: u16,
        /// Worker threads of each render (default: every core).
        #[arg(long)]
        threads: Option<usize>,
        /// Most megabytes of diced geometry kept between renders, so that
        /// an edit dices again only what it changes (0: none).
        #[arg(long, value_name = "MB", default_value_t = sheen_reyes::DEFAULT_GEOMETRY_BUDGET >> 20)]
        geometry_memory: usize,
    },
}

#[derive(Subcommand)]
enum FarmAction {
    /// Plan a scene's render tasks and submit them (`--dry-run`: print the
    /// files instead). Prints the job ids and where the plan is kept.
    Submit {
        scene: PathBuf,
        /// Split each frame into COLUMNSxROWS tiles, one task each, and
        /// stitch them when all are done.
        #[arg(long, value_name = "CxR")]
        tiles: Option<String>,
        /// Only these frames (`FrameBegin` numbers): `1-10,12`.
        #[arg(long, value_name = "LIST")]
        frames: Option<String>,
        /// `slurm` submits with sbatch; `list` only writes the plan as a
        /// task list and command files for any other scheduler.
        #[arg(long, default_value = "slurm")]
        scheduler: String,
        /// The farm directory: job files, logs, task results, the shared
        /// shader cache (default: SCENE.farm in the current directory).
        #[arg(long, value_name = "DIR")]
        dir: Option<PathBuf>,
        /// Print the files that would be written and submitted; do nothing.
        #[arg(long)]
        dry_run: bool,
        /// Cores of each render task (default: from the task's samples).
        #[arg(long)]
        cores: Option<u32>,
        /// Memory of each task in MB (default: estimated from the scene).
        #[arg(long, value_name = "MB")]
        mem: Option<u64>,
        /// The Slurm partition to submit to.
        #[arg(long)]
        partition: Option<String>,
        /// The Slurm time limit of each task (`--time`, such as 30:00).
        #[arg(long)]
        time: Option<String>,
        /// How many times Slurm runs a task again after it failed (exited
        /// non-zero) before it is reported as failed for good.
        #[arg(long, value_name = "N", default_value_t = 2)]
        retries: u32,
    },
    /// How the tasks of a submitted scene are doing, and which failed.
    Status {
        /// The farm directory `submit` printed.
        dir: PathBuf,
    },
    /// Cancel a submitted scene's jobs.
    Cancel {
        /// The farm directory `submit` printed.
        dir: PathBuf,
    },
}

/// What makes `sheen render` one task of a job split over frames or tiles.
#[derive(Args)]
struct TaskFlags {
    /// Render only these frames (`FrameBegin` numbers): `3,10-20`. The
    /// others are read but nothing in them is carried out.
    #[arg(long, value_name = "LIST")]
    frames: Option<String>,
    /// Split each frame into COLUMNSxROWS tiles (with --tile).
    #[arg(long, value_name = "CxR", requires = "tile")]
    tiles: Option<String>,
    /// Render tile I of --tiles (0 is the top left, numbered row by row)
    /// into its own file, NAME[.fN].tileIofN.sheentile beside the frame's
    /// first display NAME.
    #[arg(long, value_name = "I", requires = "tiles")]
    tile: Option<u32>,
    /// Render the pixels `CropWindow X0 X1 Y0 Y1` selects (instead of the
    /// scene's crop window) into their own file, like a tile.
    #[arg(long, num_args = 4, value_names = ["X0", "X1", "Y0", "Y1"], conflicts_with = "tiles", allow_negative_numbers = true)]
    crop: Option<Vec<f32>>,
    /// Skip each frame or tile whose output already records the same
    /// scene and settings (what a farm reruns is then done only once).
    #[arg(long)]
    resume: bool,
}

impl TaskFlags {
    /// The region and frames asked for, or the reason they cannot be.
    fn parse(&self) -> Result<(Option<tiles::Region>, Option<tiles::FrameSet>), String> {
        let frames = self.frames.as_deref().map(tiles::FrameSet::parse).transpose()?;
        let region = match (&self.tiles, self.tile, &self.crop) {
            (Some(t), Some(index), _) => {
                let tiling = tiles::Tiling::parse(t)?;
                if index >= tiling.count() {
                    return Err(format!(
                        "--tile {index} is not one of the {} tiles of {t} (they are numbered 0 to {})",
                        tiling.count(),
                        tiling.count() - 1
                    ));
                }
                Some(tiles::Region::Tile { tiling, index })
            }
            (_, _, Some(c)) => {
                let w = [c[0], c[1], c[2], c[3]];
                if !(w.iter().all(|v| (0.0..=1.0).contains(v)) && w[0] < w[1] && w[2] < w[3]) {
                    return Err(format!(
                        "--crop {} {} {} {}: give X0 < X1 and Y0 < Y1, fractions of the frame from 0 to 1",
                        w[0], w[1], w[2], w[3]
                    ));
                }
                Some(tiles::Region::Crop(w))
            }
            _ => None,
        };
        Ok((region, frames))
    }

    fn is_task(&self) -> bool {
        self.frames.is_some() || self.tile.is_some() || self.crop.is_some() || self.resume
    }
}

/// What a shader compiler takes on its command line besides the file.
#[derive(Args)]
struct CompilerFlags {
    /// Directories searched for `#include` files.
    #[arg(short = 'I', value_name = "DIR")]
    include: Vec<PathBuf>,
    /// A macro defined before the file is read, as by `#define NAME VALUE`
    /// (`1` when no value is given).
    #[arg(short = 'D', value_name = "NAME[=VALUE]")]
    define: Vec<String>,
}

impl CompilerFlags {
    fn defines(&self) -> Vec<(String, String)> {
        self.define
            .iter()
            .map(|d| match d.split_once('=') {
                Some((name, value)) => (name.to_string(), value.to_string()),
                None => (d.clone(), "1".to_string()),
            })
            .collect()
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let map = Arc::new(SourceMap::new());
    let (quiet, ok) = match cli.command {
        Command::Render { file, threads, quiet, stats, task } => {
            let reporter = StderrReporter::new(map.clone(), quiet);
            let settings = progress::settings(threads, quiet);
            if task.is_task() {
                render_task(&map, &reporter, &file, &settings, stats, &task);
            } else {
                render(&map, &reporter, &file, &settings, stats);
            }
            (quiet, summary(&reporter, false))
        }
        Command::Stitch { tiles, output } => {
            let reporter = StderrReporter::new(map.clone(), false);
            tiles::stitch(&tiles, output.as_deref(), &reporter);
            (false, summary(&reporter, false))
        }
        Command::Check { files, flags } => {
            let reporter = StderrReporter::new(map.clone(), false);
            for f in &files {
                check(&map, &reporter, f, &flags);
            }
            (false, summary(&reporter, true))
        }
        Command::Rib { file, .. } => {
            let reporter = StderrReporter::new(map.clone(), false);
            print!("{}", rib_format::format(&map, &reporter, &file));
            (false, summary(&reporter, false))
        }
        Command::Info { headers: true, .. } => {
            print!("{}", describe_headers());
            (false, true)
        }
        Command::Info { shader, flags, json, .. } => {
            let reporter = StderrReporter::new(map.clone(), false);
            let shader = shader.unwrap_or_default();
            if let Some(p) = load_shader(&map, &reporter, &shader, &flags) {
                print!("{}", if json { sheen::info::shader_json(&p) } else { describe(&p) });
            }
            (false, summary(&reporter, false))
        }
        Command::Compile { file, flags, emit } => {
            let reporter = StderrReporter::new(map.clone(), false);
            let program = compile_file(&map, &reporter, &file, &flags);
            if let (Some(p), Some(_)) = (program, emit) {
                print!("{}", p.code.listing(&map));
            }
            (false, summary(&reporter, false))
        }
        Command::Txmake { args } => {
            let reporter = StderrReporter::new(map.clone(), false);
            txmake::run(&reporter, &args);
            (false, summary(&reporter, false))
        }
        Command::Farm { action } => {
            let reporter = StderrReporter::new(map.clone(), false);
            match action {
                FarmAction::Submit {
                    scene,
                    tiles,
                    frames,
                    scheduler,
                    dir,
                    dry_run,
                    cores,
                    mem,
                    partition,
                    time,
                    retries,
                } => {
                    let options = farm::SubmitOptions {
                        scene,
                        tiles,
                        frames,
                        scheduler,
                        dir,
                        dry_run,
                        cores,
                        mem_mb: mem,
                        partition,
                        time,
                        retries,
                    };
                    farm::submit(&map, &reporter, &options);
                }
                FarmAction::Status { dir } => farm::status(&reporter, &dir),
                FarmAction::Cancel { dir } => farm::cancel(&reporter, &dir),
            }
            (false, summary(&reporter, false))
        }
        Command::Lsp => (true, lsp::run()),
        Command::Serve { file, port, threads, geometry_memory } => {
            (false, sheen::serve::run(&file, port, threads, geometry_memory.saturating_mul(1 << 20)))
        }
    };
    let _ = quiet;
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

/// Whether no error was reported; prints a count line when there were
/// problems (or, for `check`, always).
fn summary(r: &StderrReporter, always: bool) -> bool {
    let (e, w) = (r.errors(), r.warnings());
    if e > 0 || w > 0 || always {
        let plural = |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
        eprintln!("{}, {}", plural(e, "error"), plural(w, "warning"));
    }
    e == 0
}

/// Frames are read and checked, not rendered.
struct DiscardFrames;

impl FrameSink for DiscardFrames {
    fn frame(&mut self, _: Frame) {}
}

fn render(map: &SourceMap, reporter: &StderrReporter, file: &str, settings: &RenderSettings, stats: bool) {
    let mut loader = FileShaderLoader::from_env();
    let mut sink = RenderSink { reporter, settings, stats };
    let mut textures = resources::TextureMaker;
    let mut scene = Scene::new(map, reporter, &mut loader, &mut sink).with_resources(&mut textures);
    if read_rib(map, reporter, file, &mut scene) {
        scene.finish();
    }
}

/// `sheen render` with task flags: the chosen frames, or one region of
/// each as a tile, skipping what is already done with `--resume`.
fn render_task(
    map: &SourceMap,
    reporter: &StderrReporter,
    file: &str,
    settings: &RenderSettings,
    stats: bool,
    flags: &TaskFlags,
) {
    let (region, frames) = match flags.parse() {
        Ok(parsed) => parsed,
        Err(e) => return reporter.report(Diagnostic::error(e)),
    };
    let bytes = if file == "-" {
        let mut bytes = vec![];
        std::io::stdin().read_to_end(&mut bytes).map(|_| bytes)
    } else {
        std::fs::read(file)
    };
    let bytes = match bytes {
        Ok(b) => b,
        Err(e) => return reporter.report(Diagnostic::error(format!("cannot read `{file}`: {e}"))),
    };
    let workdir = std::env::current_dir().unwrap_or_default();
    let scene_name = if file == "-" { "<stdin>".to_string() } else { file.to_string() };
    let task = tasks::Task {
        scene: scene_name.clone(),
        scene_hash: tiles::fingerprint(&bytes),
        region,
        resume: flags.resume,
        workdir,
    };
    // The tiles and frames record every file read, by its contents.
    map.keep_fingerprints();
    let mut loader = FileShaderLoader::from_env();
    let mut sink = tasks::TaskSink { map, reporter, settings, stats, task: &task };
    let mut textures = resources::TextureMaker;
    let mut scene = Scene::new(map, reporter, &mut loader, &mut sink).with_resources(&mut textures);
    let mut reader = sheen_rib::Reader::new();
    if let Some(set) = frames.clone() {
        reader = reader.only_frames(move |n| set.contains(n));
    }
    if file == "-" {
        reader.read_bytes("<stdin>", &bytes, map, &mut scene, reporter);
    } else {
        // Read from the file again so archives it names are found beside it.
        drop(bytes);
        if reader.read_file(Path::new(file), map, &mut scene, reporter).is_none() {
            return;
        }
    }
    scene.finish();
    if let Some(set) = frames {
        let seen = reader.frames_seen();
        if seen.is_empty() {
            reporter.report(Diagnostic::error(format!(
                "{scene_name} has no `FrameBegin`: --frames {set} chooses nothing in it"
            )));
        } else if !seen.iter().any(|&n| set.contains(n)) {
            reporter.report(Diagnostic::error(format!(
                "no frame of {scene_name} is numbered {set} (its frames: {})",
                tiles::FrameSet::of(seen)
            )));
        } else {
            let absent: Vec<String> = set
                .0
                .iter()
                .filter(|(a, b)| a == b && !seen.contains(a))
                .map(|(a, _)| a.to_string())
                .collect();
            if !absent.is_empty() {
                reporter.report(Diagnostic::warning(format!(
                    "{scene_name} has no frame {} (its frames: {})",
                    absent.join(", "),
                    tiles::FrameSet::of(seen)
                )));
            }
        }
    }
}

/// Reads a RIB file (or standard input for `-`) into `ri`; false when it
/// could not be read at all (reported).
fn read_rib(map: &SourceMap, reporter: &dyn Reporter, file: &str, ri: &mut dyn sheen_rib::Ri) -> bool {
    if file == "-" {
        let mut bytes = vec![];
        if let Err(e) = std::io::stdin().read_to_end(&mut bytes) {
            reporter.report(Diagnostic::error(format!("cannot read standard input: {e}")));
            return false;
        }
        sheen_rib::read_bytes("<stdin>", &bytes, map, ri, reporter);
        true
    } else {
        sheen_rib::read_file(Path::new(file), map, ri, reporter).is_some()
    }
}

fn check(map: &SourceMap, reporter: &StderrReporter, file: &Path, flags: &CompilerFlags) {
    if holds_rib(file) {
        check_rib(map, reporter, file);
    } else if file.extension().is_some_and(|e| e == "h") {
        // A header need not define a shader.
        compile_with(map, reporter, file, flags, |map, id, options| {
            (None, sheen_rsl::check_functions(map, id, options))
        });
    } else {
        compile_file(map, reporter, file, flags);
    }
}

/// Whether `path` holds RIB rather than RSL, by what is in it before what
/// it is called: gzip's magic number or binary RIB's encoded bytes, the
/// `##RenderMan` header, or a RIB request as the first word after any
/// comments. A file that cannot be read goes by its extension (the reader
/// then reports it).
fn holds_rib(path: &Path) -> bool {
    let by_name = {
        let name = path.to_string_lossy().to_ascii_lowercase();
        name.ends_with(".rib") || name.ends_with(".rib.gz") || name.ends_with(".ribz")
    };
    let mut head = Vec::new();
    match std::fs::File::open(path) {
        Ok(f) => {
            if f.take(4096).read_to_end(&mut head).is_err() {
                return by_name;
            }
        }
        Err(_) => return by_name,
    }
    if head.starts_with(&[0x1f, 0x8b]) || head.starts_with(b"##RenderMan") {
        return true;
    }
    let text = String::from_utf8_lossy(&head);
    let mut rest = text.as_ref();
    loop {
        rest = rest.trim_start();
        if rest.starts_with('#') || rest.starts_with("//") {
            // A RIB comment, or a preprocessor line or comment of RSL.
            rest = rest.find('\n').map_or("", |e| &rest[e..]);
        } else if let Some(body) = rest.strip_prefix("/*") {
            rest = body.find("*/").map_or("", |e| &body[e + 2..]);
        } else {
            break;
        }
    }
    match rest.bytes().next() {
        // Binary RIB: every encoded token starts with a byte of 0x80 or more.
        Some(b) if b >= 0x80 => true,
        Some(_) => {
            let word: String = rest.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
            sheen_rib::is_request(&word) || by_name
        }
        None => by_name,
    }
}

/// `sheen check` on a RIB file. A file with no world block whose requests
/// need one — an archive meant for `ReadArchive` — is checked as if read
/// inside a world block, with a note that says so.
fn check_rib(map: &SourceMap, reporter: &StderrReporter, file: &Path) {
    let name = file.to_string_lossy();
    let fragment = !has_world_block(map, &name);
    let check = |reporter: &dyn Reporter, archive: Option<sheen_diag::Span>| {
        let mut loader = FileShaderLoader::from_env();
        let mut sink = DiscardFrames;
        // Files that cannot be found are warnings here, errors in a render.
        let mut scene = Scene::new(map, reporter, &mut loader, &mut sink).checking();
        if fragment {
            scene = scene.fragment();
        }
        let at = archive.map(|span| (span, [span]));
        let loc = at.as_ref().map(|(request, args)| sheen_rib::Loc { request: *request, args });
        if let Some(loc) = loc {
            sheen_rib::Ri::world_begin(&mut scene, loc);
        }
        let read = read_rib(map, reporter, &name, &mut scene);
        if let (Some(loc), true) = (loc, read) {
            sheen_rib::Ri::world_end(&mut scene, loc);
        }
        if read {
            scene.finish();
        }
    };
    let first = sheen_diag::CollectingReporter::default();
    check(&first, None);
    let found = first.take();
    let needs_world =
        found.iter().any(|d| d.is_error() && d.message.ends_with("outside a world block is ignored"));
    let archive = needs_world
        .then(|| found.iter().find_map(|d| d.primary.as_ref().map(|(span, _)| span.file)))
        .flatten();
    match archive {
        Some(file_id) if fragment => {
            let start = sheen_diag::Span::new(file_id, 0, 0);
            reporter.report(
                Diagnostic::note_only(
                    "this file has no world block: checked as an archive, as if `ReadArchive` read it inside one",
                )
                .at(start),
            );
            check(reporter, Some(start));
        }
        _ => found.into_iter().for_each(|d| reporter.report(d)),
    }
}

/// Whether the RIB stream in `file` opens or closes a world block or a
/// frame anywhere (read again, quietly: only for files that look like
/// archives).
fn has_world_block(map: &SourceMap, file: &str) -> bool {
    let quiet = sheen_diag::CollectingReporter::default();
    let mut writer = sheen_rib::RibWriter::default();
    read_rib(map, &quiet, file, &mut writer);
    let blocks = ["WorldBegin", "WorldEnd", "FrameBegin", "FrameEnd"];
    writer.text.lines().any(|l| blocks.iter().any(|b| l.split_whitespace().next() == Some(b)))
}

/// Compiles a .sl file, reporting every diagnostic.
fn compile_file(
    map: &SourceMap,
    reporter: &dyn Reporter,
    path: &Path,
    flags: &CompilerFlags,
) -> Option<Arc<ShaderProgram>> {
    compile_with(map, reporter, path, flags, sheen_rsl::compile)
}

/// Reads `path` and runs `compile` on it with the include directories and
/// macros `sheen check` uses, reporting what it says.
fn compile_with(
    map: &SourceMap,
    reporter: &dyn Reporter,
    path: &Path,
    flags: &CompilerFlags,
    compile: impl FnOnce(
        &SourceMap,
        sheen_diag::FileId,
        &CompileOptions,
    ) -> (Option<Arc<ShaderProgram>>, sheen_rsl::Diagnostics),
) -> Option<Arc<ShaderProgram>> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) => {
            reporter.report(Diagnostic::error(format!("cannot read {}: {}", path.display(), io_reason(&e))));
            return None;
        }
    };
    let file = map.add_bytes(path.to_string_lossy(), &bytes);
    // Beside the file, then `-I`, then the shader directories of
    // SHEEN_SHADERS (the search path a render would use).
    let mut dirs: Vec<PathBuf> = path.parent().map(|p| vec![p.to_path_buf()]).unwrap_or_default();
    dirs.extend(flags.include.iter().cloned());
    dirs.extend(std::env::var_os("SHEEN_SHADERS").iter().flat_map(std::env::split_paths));
    let (program, diags) =
        compile(map, file, &CompileOptions { include_dirs: dirs, defines: flags.defines() });
    for d in diags.list {
        reporter.report(d);
    }
    program
}

/// A shader given by path or by name on the shader search path.
fn load_shader(
    map: &SourceMap,
    reporter: &dyn Reporter,
    name: &str,
    flags: &CompilerFlags,
) -> Option<Arc<ShaderProgram>> {
    let path = Path::new(name);
    if name.ends_with(".sl") || path.is_file() {
        return compile_file(map, reporter, path, flags);
    }
    match FileShaderLoader::from_env().resolve(name, sheen_scene::DEFAULT_SHADER_PATH) {
        Ok(ShaderSource::File(p)) => compile_file(map, reporter, &p, flags),
        Ok(ShaderSource::Standard { name, text }) => {
            let file = map.add(format!("{name}.sl"), text);
            let (program, diags) = sheen_rsl::compile(map, file, &CompileOptions::default());
            for d in diags.list {
                reporter.report(d);
            }
            program
        }
        Err(_) => {
            reporter.report(Diagnostic::error(format!(
                "no shader called `{name}`: give a path to a .sl file, or a name found in the \
                 current directory, the directories of SHEEN_SHADERS or among the standard shaders"
            )));
            None
        }
    }
}

/// `sheen info --headers`: each standard header and the first line of what
/// its opening comment says it gives.
fn describe_headers() -> String {
    let mut out = String::new();
    for (name, text) in sheen_rsl::STANDARD_HEADERS {
        // The opening comment's first paragraph, up to its first colon or
        // full stop: "name — what it gives".
        let mut words = Vec::new();
        for line in text.lines().skip_while(|l| !l.contains(&format!("{name} \u{2014} "))) {
            let l = line.trim().trim_start_matches(['/', '*']).trim();
            if l.is_empty() {
                break;
            }
            words.push(l.to_string());
        }
        let para = words.join(" ");
        let para = para.split_once(" \u{2014} ").map(|(_, r)| r).unwrap_or("");
        let mut summary = para.split(':').next().unwrap_or("");
        // A full stop ends it when a capital follows (so "ch. 11" does not).
        let b = summary.as_bytes();
        if let Some(i) = (0..b.len().saturating_sub(2))
            .find(|&i| b[i] == b'.' && b[i + 1] == b' ' && b[i + 2].is_ascii_uppercase())
        {
            summary = &summary[..i];
        }
        let summary = summary.trim_end_matches([',', '.']);
        out.push_str(&format!("{name:16} {summary}\n"));
    }
    out
}

/// `sheen info`'s text: the shader's kind and name, then one parameter a line.
fn describe(p: &ShaderProgram) -> String {
    let mut out = format!("{} \"{}\"\n", p.kind.name(), p.name);
    for param in &p.params {
        let output = if param.output { "output " } else { "" };
        let class = if param.varying { "varying" } else { "uniform" };
        let default = if param.default_text.is_empty() {
            " (no default)".to_string()
        } else {
            format!(" = {}", param.default_text)
        };
        out.push_str(&format!("    {output}{class} {} {}{default}\n", param.ty, param.name));
    }
    out
}

fn io_reason(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".into(),
        std::io::ErrorKind::PermissionDenied => "permission denied".into(),
        _ => e.to_string(),
    }
}
