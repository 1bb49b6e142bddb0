//! `sheen farm`: a scene split into render tasks (one per frame, or per
//! frame and tile) and a stitch, handed to a scheduler.
//!
//! `submit` reads the scene once — which compiles every shader it uses
//! into the farm's shared cache, so tasks never compile — and writes the
//! plan into the farm directory: a Slurm job array (`render.sbatch`) and a
//! stitch job (`stitch.sbatch`) that waits for it, the same plan as a plain
//! task list (`tasks.txt`: name, the tasks it waits for, the command) and
//! as one command a line per stage (`render.cmds`, `stitch.cmds`) for
//! other schedulers, then submits the two jobs with `sbatch` and records
//! their ids in `plan.json`. `status` and `cancel` follow them with
//! `squeue`, `sacct` and `scancel`.
//!
//! Every task is `sheen render --resume …` run in the directory `submit`
//! ran in, with the scene, the shader cache and `SHEEN_SHADERS` as
//! absolute paths, so relative paths in the scene (archives, textures,
//! search paths) mean the same on every node of a shared file system; a
//! task run again (requeued after a node failure, or by hand) does only
//! what is not done yet. Each task records its outcome in the farm's
//! `state/` directory; a task that fails says which frame and tile in its
//! log, and `status` repeats it. A task that exits non-zero requeues
//! itself (`scontrol requeue`, what `--requeue` allows) up to `--retries`
//! times, its log kept across attempts; after that it has failed for good,
//! named as such in its log and by `status`.

use crate::report::StderrReporter;
use serde_json::{json, Value};
use sheen::tiles::{self, FrameSet, Tiling};
use sheen_diag::{Diagnostic, Reporter, SourceMap};
use sheen_scene::{FileShaderLoader, Frame, FrameSink, Scene};
use std::path::{Path, PathBuf};
use std::process::Command;

/// What `sheen farm submit` is asked for.
pub struct SubmitOptions {
    pub scene: PathBuf,
    pub tiles: Option<String>,
    pub frames: Option<String>,
    /// "slurm", or "list" (only the task list and command files).
    pub scheduler: String,
    pub dir: Option<PathBuf>,
    pub dry_run: bool,
    pub cores: Option<u32>,
    pub mem_mb: Option<u64>,
    pub partition: Option<String>,
    pub time: Option<String>,
    /// Times a failed render task is requeued before it fails for good.
    pub retries: u32,
}

/// What the scan of the scene learns about one frame.
#[derive(Clone, Debug)]
struct FrameInfo {
    number: Option<i32>,
    /// The frame's first display (tiles are named after it).
    first_display: String,
    /// Pixels of the frame (its crop window) and samples per pixel.
    pixels: u64,
    samples: u64,
    /// Channels over all its displays.
    channels: u64,
}

/// Keeps what the plan needs of each frame and drops the frame.
struct Scan {
    frames: Vec<FrameInfo>,
}

impl FrameSink for Scan {
    fn frame(&mut self, frame: Frame) {
        let o = &frame.options;
        let region = tiles::frame_region(o);
        let displays =
            if o.displays.is_empty() { vec![sheen_reyes::default_display()] } else { o.displays.clone() };
        let channels = displays.iter().map(|d| mode_channels(&d.mode)).sum();
        self.frames.push(FrameInfo {
            number: frame.number,
            first_display: displays[0].name.clone(),
            pixels: region.width() as u64 * region.height() as u64,
            samples: o.pixel_samples.0.max(1) as u64 * o.pixel_samples.1.max(1) as u64,
            channels,
        });
    }
}

/// Channels a display mode makes, near enough for a memory estimate.
fn mode_channels(mode: &str) -> u64 {
    match mode {
        "rgb" => 3,
        "rgba" => 4,
        "rgbz" | "rgbaz" => 5,
        "z" | "a" => 1,
        _ => 3,
    }
}

/// One render task of the plan.
struct Task {
    name: String,
    frame: Option<i32>,
    tile: Option<u32>,
}

struct Plan {
    scene: PathBuf,
    workdir: PathBuf,
    dir: PathBuf,
    sheen: PathBuf,
    tiling: Option<Tiling>,
    frames: Vec<FrameInfo>,
    tasks: Vec<Task>,
    cores: u32,
    /// Why the cores are fewer than the estimate asked for, if they are.
    cores_note: Option<String>,
    mem_mb: u64,
    retries: u32,
    env: Vec<(String, String)>,
    job_name: String,
}

fn shell_quote(s: &str) -> String {
    if !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "/._-=:,+@%".contains(c)) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

fn path_text(p: &Path) -> String {
    shell_quote(&p.to_string_lossy())
}

impl Plan {
    fn frame_label(n: Option<i32>) -> String {
        n.map(|n| format!("f{n}")).unwrap_or_else(|| "frame".into())
    }

    /// The environment every command runs with, as `NAME=value` words.
    fn env_words(&self) -> String {
        self.env.iter().map(|(k, v)| format!("{k}={}", shell_quote(v))).collect::<Vec<_>>().join(" ")
    }

    /// The `sheen render` arguments of a task, after the program name:
    /// `frame` is the `--frames` value (empty for an unnumbered frame) and
    /// `tile` the tile's number, as shell words.
    fn render_args(&self, frame: &str, tile: &str) -> String {
        let mut a = vec!["render".to_string(), "--resume".into()];
        if !frame.is_empty() {
            a.push(format!("--frames {frame}"));
        }
        if let Some(t) = self.tiling {
            a.push(format!("--tiles {}x{} --tile {tile}", t.columns, t.rows));
        }
        a.push(path_text(&self.scene));
        a.join(" ")
    }

    /// The tiles of one frame, as `stitch` is given them.
    fn tile_paths(&self, f: &FrameInfo) -> Vec<String> {
        let Some(tiling) = self.tiling else { return vec![] };
        (0..tiling.count())
            .map(|index| {
                let region = tiles::Region::Tile { tiling, index };
                // The name depends on the rectangle only for crops.
                let path = tiles::tile_path(&f.first_display, f.number, &region, Default::default());
                path_text(&self.workdir.join(path))
            })
            .collect()
    }

    fn render_script(&self) -> String {
        let per_frame = self.tiling.map_or(1, |t| t.count());
        let frames: Vec<String> =
            self.frames.iter().map(|f| f.number.map(|n| n.to_string()).unwrap_or_default()).collect();
        let (dir, logs) = (path_text(&self.dir), path_text(&self.dir.join("logs")));
        let mut s = String::from("#!/bin/bash\n");
        s += &format!("#SBATCH --job-name={}\n", shell_quote(&self.job_name));
        s += &format!("#SBATCH --array=0-{}\n", self.tasks.len() - 1);
        s += &format!("#SBATCH --cpus-per-task={}\n", self.cores);
        s += &format!("#SBATCH --mem={}M\n", self.mem_mb);
        s += "#SBATCH --requeue\n#SBATCH --open-mode=append\n";
        s += &format!("#SBATCH --chdir={}\n", path_text(&self.workdir));
        s += &format!("#SBATCH --output={logs}/render-%A_%a.log\n");
        s += "# Written by `sheen farm submit`. Task k renders frame FRAMES[k / PER_FRAME]";
        s += if self.tiling.is_some() { ", tile k % PER_FRAME.\n" } else { ".\n" };
        if let Some(note) = &self.cores_note {
            s += &format!("# Cores: {note}.\n");
        }
        s += "# A task run again (--requeue) skips what it already finished (--resume). One that\n";
        s += "# fails is requeued up to RETRIES times (Slurm starts it again after its requeue\n";
        s += "# delay, AuthInfo=cred_expire, 120 s by default); then it has failed for good.\n";
        s += "set -u\n";
        s += &format!(
            "FRAMES=({})\n",
            frames
                .iter()
                .map(|f| if f.is_empty() { "''".into() } else { f.clone() })
                .collect::<Vec<_>>()
                .join(" ")
        );
        s += &format!("PER_FRAME={per_frame}\nRETRIES={}\n", self.retries);
        s += "k=$SLURM_ARRAY_TASK_ID\nframe=${FRAMES[$((k / PER_FRAME))]}\ntile=$((k % PER_FRAME))\n";
        // What the task is, for people: "frame 3, tile 5 of 4x4", "tile 5
        // of 4x4" (a scene without `FrameBegin`), "frame 3", "the frame".
        s += &match self.tiling {
            Some(t) => format!("what=\"${{frame:+frame $frame, }}tile $tile of {}x{}\"\n", t.columns, t.rows),
            None => "what=\"${frame:+frame $frame}\"\nwhat=${what:-the frame}\n".to_string(),
        };
        s += "attempt=$((${SLURM_RESTART_COUNT:-0} + 1))\n";
        s += &format!("state={dir}/state\nrm -f \"$state/render-$k.done\" \"$state/render-$k.failed\"\n");
        for (k, v) in &self.env {
            s += &format!("export {k}={}\n", shell_quote(v));
        }
        s += "echo \"sheen farm: task $k ($what), attempt $attempt of $((RETRIES + 1)), on $(hostname)\" >&2\n";
        // An unnumbered frame (a scene without `FrameBegin`) takes no --frames.
        let args = self.render_args("", "\"$tile\"").replacen(
            "render --resume",
            "render --resume ${frame:+--frames \"$frame\"}",
            1,
        );
        s += &format!("{} {args} --threads \"${{SLURM_CPUS_PER_TASK:-1}}\"\n", path_text(&self.sheen));
        s += "status=$?\n";
        s += "if [ $status -eq 0 ]; then\n  : > \"$state/render-$k.done\"\n  exit 0\nfi\n";
        s += "if [ $attempt -le $RETRIES ]; then\n";
        s += "  echo \"sheen farm: task $k ($what) failed with exit status $status on attempt $attempt; requeueing it\" >&2\n";
        s += "  echo \"$attempt $status $what\" >> \"$state/render-$k.retried\"\n";
        s += "  # Requeueing ends this run of the script.\n";
        s += "  scontrol requeue \"$SLURM_JOB_ID\" && exit $status\n";
        s += "  echo \"sheen farm: task $k could not be requeued\" >&2\nfi\n";
        s += "echo \"sheen farm: task $k ($what) failed for good with exit status $status after $attempt attempt(s)\" >&2\n";
        s += "echo \"$status $attempt $what\" > \"$state/render-$k.failed\"\nexit $status\n";
        s
    }

    fn stitch_commands(&self) -> Vec<(String, String, Vec<String>)> {
        let Some(tiling) = self.tiling else { return vec![] };
        let per = tiling.count() as usize;
        self.frames
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let name = format!("stitch.{}", Self::frame_label(f.number));
                let after = self.tasks[i * per..(i + 1) * per].iter().map(|t| t.name.clone()).collect();
                let cmd = format!("{} stitch {}", path_text(&self.sheen), self.tile_paths(f).join(" "));
                (name, cmd, after)
            })
            .collect()
    }

    fn stitch_script(&self) -> String {
        let dir = path_text(&self.dir);
        let mut s = String::from("#!/bin/bash\n");
        s += &format!("#SBATCH --job-name={}\n", shell_quote(&format!("{}-stitch", self.job_name)));
        s += "#SBATCH --cpus-per-task=1\n";
        s += &format!("#SBATCH --mem={}M\n", self.mem_mb);
        s += &format!("#SBATCH --chdir={}\n", path_text(&self.workdir));
        s += &format!("#SBATCH --output={dir}/logs/stitch-%j.log\n");
        s += "# Written by `sheen farm submit`; submitted to start after every render task succeeded.\n";
        s += "# Each frame is stitched from its tiles, or refused (and nothing written) if any is wrong.\n";
        s += &format!(
            "set -u\nstate={dir}/state\nrm -f \"$state/stitch.done\" \"$state/stitch.failed\"\nfailed=0\n"
        );
        for (k, v) in &self.env {
            s += &format!("export {k}={}\n", shell_quote(v));
        }
        for (name, cmd, _) in self.stitch_commands() {
            s += &format!(
                "{cmd} || {{ echo \"sheen farm: {name} failed\" >&2; echo {name} >> \"$state/stitch.failed\"; failed=1; }}\n"
            );
        }
        s += "[ $failed -eq 0 ] && : > \"$state/stitch.done\"\nexit $failed\n";
        s
    }

    /// The plan as a task list: `name<TAB>after<TAB>command`, `after` the
    /// names of the tasks it waits for (comma-separated, `-` for none).
    fn task_list(&self) -> String {
        let mut s = String::from(
            "# sheen farm task list: NAME<TAB>AFTER (tasks it waits for, comma-separated; - for none)<TAB>COMMAND\n",
        );
        s += &format!(
            "# Each command runs in {} (the scene's relative paths are there).\n",
            self.workdir.display()
        );
        for line in self.render_commands() {
            s += &format!("{}\t-\t{}\n", line.0, line.1);
        }
        for (name, cmd, after) in self.stitch_commands() {
            s += &format!("{name}\t{}\t{}\n", after.join(","), self.command_line(&cmd));
        }
        s
    }

    /// `cd DIR && ENV… COMMAND`: a command any scheduler can run as it is.
    fn command_line(&self, cmd: &str) -> String {
        format!("cd {} && env {} {cmd}", path_text(&self.workdir), self.env_words())
    }

    fn render_commands(&self) -> Vec<(String, String)> {
        self.tasks
            .iter()
            .map(|t| {
                let frame = t.frame.map(|n| n.to_string()).unwrap_or_default();
                let tile = t.tile.map(|i| i.to_string()).unwrap_or_default();
                let cmd = format!(
                    "{} {} --threads {}",
                    path_text(&self.sheen),
                    self.render_args(&frame, &tile),
                    self.cores
                );
                (t.name.clone(), self.command_line(&cmd))
            })
            .collect()
    }

    fn files(&self, slurm: bool) -> Vec<(&'static str, String)> {
        let mut files = vec![];
        if slurm {
            files.push(("render.sbatch", self.render_script()));
            if self.tiling.is_some() {
                files.push(("stitch.sbatch", self.stitch_script()));
            }
        }
        files.push(("tasks.txt", self.task_list()));
        let lines = |v: Vec<String>| v.into_iter().map(|l| l + "\n").collect::<String>();
        files.push(("render.cmds", lines(self.render_commands().into_iter().map(|c| c.1).collect())));
        if self.tiling.is_some() {
            files.push((
                "stitch.cmds",
                lines(self.stitch_commands().into_iter().map(|(_, c, _)| self.command_line(&c)).collect()),
            ));
        }
        files
    }

    fn record(&self, jobs: Value) -> Value {
        json!({
            "scene": self.scene.to_string_lossy(),
            "workdir": self.workdir.to_string_lossy(),
            "tiling": self.tiling.map(|t| format!("{}x{}", t.columns, t.rows)),
            "tasks": self.tasks.iter().map(|t| json!({"name": t.name, "frame": t.frame, "tile": t.tile})).collect::<Vec<_>>(),
            "stitches": self.stitch_commands().into_iter().map(|s| s.0).collect::<Vec<_>>(),
            "cores": self.cores,
            "mem_mb": self.mem_mb,
            "jobs": jobs,
        })
    }
}

fn absolute(p: &Path, base: &Path) -> PathBuf {
    let joined = if p.is_absolute() { p.to_path_buf() } else { base.join(p) };
    // Tidy `./` and `a/../` without following links.
    let mut out = PathBuf::new();
    for c in joined.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                out.pop();
            }
            c => out.push(c),
        }
    }
    out
}

/// Runs a scheduler command; its standard output, or why it failed.
fn run(program: &str, args: &[String]) -> Result<String, String> {
    let out = Command::new(program).args(args).output().map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            format!("`{program}` is not on the PATH: is Slurm installed and this a machine that can submit to it?")
        } else {
            format!("cannot run `{program}`: {e}")
        }
    })?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let err = err.trim();
        return Err(format!(
            "`{program} {}` failed: {}",
            args.join(" "),
            if err.is_empty() { format!("exit status {}", out.status) } else { err.replace('\n', "; ") }
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The most CPUs a node of the cluster (of `partition`) has, by `sinfo`;
/// `None` when it does not answer.
fn node_cpus(partition: Option<&str>) -> Option<u32> {
    let mut args: Vec<String> = vec!["-h".into(), "-N".into(), "-o".into(), "%c".into()];
    if let Some(p) = partition {
        args.extend(["-p".into(), p.to_string()]);
    }
    let out = run("sinfo", &args).ok()?;
    out.lines().filter_map(|l| l.trim().trim_end_matches('+').parse::<u32>().ok()).filter(|&c| c > 0).max()
}

/// `sbatch --parsable` prints `id` or `id;cluster`.
fn job_id(out: &str) -> String {
    out.trim().split(';').next().unwrap_or("").to_string()
}

pub fn submit(map: &SourceMap, reporter: &StderrReporter, o: &SubmitOptions) {
    let err = |m: String| reporter.report(Diagnostic::error(m));
    if o.scheduler != "slurm" && o.scheduler != "list" {
        return err(format!(
            "--scheduler {}: Sheen submits to \"slurm\"; \"list\" writes the plan for any other scheduler",
            o.scheduler
        ));
    }
    let tiling = match o.tiles.as_deref().map(Tiling::parse).transpose() {
        Ok(t) => t,
        Err(e) => return err(e),
    };
    let chosen = match o.frames.as_deref().map(FrameSet::parse).transpose() {
        Ok(f) => f,
        Err(e) => return err(e),
    };
    let workdir = match std::env::current_dir() {
        Ok(d) => d,
        Err(e) => return err(format!("cannot tell the current directory: {e}")),
    };
    let scene = absolute(&o.scene, &workdir);
    let stem = scene.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into());
    let dir = absolute(o.dir.as_deref().unwrap_or(Path::new(&format!("{stem}.farm"))), &workdir);
    let cache = dir.join("shaders");
    if !o.dry_run {
        if let Err(e) = std::fs::create_dir_all(dir.join("logs"))
            .and_then(|()| std::fs::create_dir_all(dir.join("state")))
        {
            return err(format!("cannot make the farm directory {}: {e}", dir.display()));
        }
    }
    // Read the scene as a task would (the chosen frames only): this
    // compiles every shader it uses into the shared cache.
    // `SHEEN_SHADERS` as absolute paths, here as in the tasks: a cached
    // program is keyed by its files' names, so the tasks find what this
    // compiled only if they name the files the same way.
    let shader_dirs: Option<Vec<String>> = std::env::var("SHEEN_SHADERS").ok().map(|dirs| {
        sheen_scene::split_search_path(&dirs)
            .iter()
            .map(|d| absolute(Path::new(d), &workdir).to_string_lossy().into_owned())
            .collect()
    });
    let mut loader = FileShaderLoader::new(shader_dirs.clone().unwrap_or_default());
    if !o.dry_run {
        loader = loader.with_cache_dir(cache.clone());
    }
    let mut scan = Scan { frames: vec![] };
    let errors = sheen::ErrorCount::new(reporter);
    let mut reader = sheen_rib::Reader::new();
    if let Some(set) = chosen.clone() {
        reader = reader.only_frames(move |n| set.contains(n));
    }
    {
        let mut scene_state = Scene::new(map, &errors, &mut loader, &mut scan);
        if reader.read_file(&scene, map, &mut scene_state, &errors).is_none() {
            return;
        }
        scene_state.finish();
    }
    if errors.errors() > 0 {
        return err(format!("{} has errors (above); fix them before submitting", o.scene.display()));
    }
    if let Some(set) = &chosen {
        if reader.frames_seen().is_empty() {
            return err(format!(
                "{} has no `FrameBegin`: --frames {set} chooses nothing in it",
                o.scene.display()
            ));
        }
        if scan.frames.is_empty() {
            return err(format!(
                "no frame of {} is numbered {set} (its frames: {})",
                o.scene.display(),
                FrameSet::of(reader.frames_seen())
            ));
        }
    }
    if scan.frames.is_empty() {
        return err(format!("{} holds no frame to render (no `WorldEnd`)", o.scene.display()));
    }
    let per = tiling.map_or(1, |t| t.count() as u64);
    // The estimate: the scene's text three times over (read, parsed and
    // kept for messages: every task reads the whole scene), the pixels of
    // the task's region for every channel of every display twice (the
    // image and what is written), filter weights, and 64 MB for the
    // program, threads and the grids of a row of buckets; half as much
    // again for safety, and at least 256 MB. Cores: 1 for a task of up to
    // 8 M samples, 2 up to 32 M, else 4.
    let rib_bytes = std::fs::metadata(&scene).map(|m| m.len()).unwrap_or(0);
    let biggest =
        scan.frames.iter().map(|f| (f.pixels / per, f.samples, f.channels)).max().unwrap_or((0, 1, 4));
    let (pixels, samples, channels) = biggest;
    let estimate = (64 << 20) + 3 * rib_bytes + pixels * (8 * channels + 16);
    let mem_mb = o.mem_mb.unwrap_or(((estimate * 3 / 2) >> 20).max(256));
    let work = pixels * samples;
    let estimate = if work <= 8 << 20 {
        1
    } else if work <= 32 << 20 {
        2
    } else {
        4
    };
    // A task asking for more CPUs than any node has would never start:
    // the estimate is capped by the largest node of the partition, as
    // `sinfo` reports it (without an answer, the estimate stands).
    let (cores, cores_note) = match o.cores {
        Some(c) => (c, None),
        None => match (o.scheduler == "slurm").then(|| node_cpus(o.partition.as_deref())).flatten() {
            Some(most) if most < estimate => (
                most,
                Some(format!(
                    "{estimate} by the estimate, {most} the most a node {}has (sinfo)",
                    o.partition.as_deref().map(|p| format!("of partition {p} ")).unwrap_or_default()
                )),
            ),
            _ => (estimate, None),
        },
    };
    let mut tasks = vec![];
    for f in &scan.frames {
        for t in 0..per as u32 {
            let tile = tiling.map(|_| t);
            let name = match tile {
                Some(t) => format!("render.{}.t{t}", Plan::frame_label(f.number)),
                None => format!("render.{}", Plan::frame_label(f.number)),
            };
            tasks.push(Task { name, frame: f.number, tile });
        }
    }
    let mut env = vec![("SHEEN_SHADER_CACHE".to_string(), cache.to_string_lossy().into_owned())];
    if let Some(dirs) = shader_dirs {
        env.push(("SHEEN_SHADERS".into(), dirs.join(":")));
    }
    let sheen = std::env::current_exe().unwrap_or_else(|_| PathBuf::from("sheen"));
    let plan = Plan {
        scene,
        workdir,
        dir: dir.clone(),
        sheen,
        tiling,
        frames: scan.frames,
        tasks,
        cores,
        cores_note,
        mem_mb,
        retries: o.retries,
        env,
        job_name: format!("sheen-{stem}"),
    };
    let slurm = o.scheduler == "slurm";
    let files = plan.files(slurm);
    if o.dry_run {
        // Printed with write!, not println!: output cut short (`| head`)
        // is no reason to panic.
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        for (name, text) in &files {
            if writeln!(out, "==> {} <==\n{text}", dir.join(name).display()).is_err() {
                break;
            }
        }
        return;
    }
    // What a previous plan in this directory left: its results and files
    // that this plan does not have would mislead `status`.
    for stale in ["stitch.sbatch", "stitch.cmds", "plan.json"] {
        if !files.iter().any(|(n, _)| *n == stale) {
            let _ = std::fs::remove_file(dir.join(stale));
        }
    }
    if let Ok(entries) = std::fs::read_dir(dir.join("state")) {
        for e in entries.flatten() {
            let _ = std::fs::remove_file(e.path());
        }
    }
    for (name, text) in &files {
        if let Err(e) = sheen::display::write_atomically(&dir.join(name), text.as_bytes()) {
            return err(e);
        }
    }
    if !slurm {
        println!(
            "{} tasks written: {} (name, the tasks it waits for, the command), {} and {}",
            plan.tasks.len() + plan.stitch_commands().len(),
            dir.join("tasks.txt").display(),
            dir.join("render.cmds").display(),
            if plan.tiling.is_some() {
                dir.join("stitch.cmds").display().to_string()
            } else {
                "no stitch".into()
            }
        );
        return;
    }
    let mut sbatch_args = vec!["--parsable".to_string()];
    if let Some(p) = &o.partition {
        sbatch_args.push(format!("--partition={p}"));
    }
    if let Some(t) = &o.time {
        sbatch_args.push(format!("--time={t}"));
    }
    let with = |extra: &[String], file: &str| {
        let mut a = sbatch_args.clone();
        a.extend(extra.iter().cloned());
        a.push(dir.join(file).to_string_lossy().into_owned());
        a
    };
    let render = match run("sbatch", &with(&[], "render.sbatch")).map(|o| job_id(&o)) {
        Ok(id) => id,
        Err(e) => return err(format!("{e}; nothing was submitted")),
    };
    let mut jobs = json!({"render": render});
    if plan.tiling.is_some() {
        let dep = [format!("--dependency=afterok:{render}"), "--kill-on-invalid-dep=yes".into()];
        match run("sbatch", &with(&dep, "stitch.sbatch")).map(|o| job_id(&o)) {
            Ok(id) => jobs["stitch"] = json!(id),
            Err(e) => {
                let _ = run("scancel", std::slice::from_ref(&render));
                return err(format!(
                    "{e}; the render job {render} was cancelled again, so nothing is left submitted"
                ));
            }
        }
    }
    let record = plan.record(jobs.clone());
    if let Err(e) =
        sheen::display::write_atomically(&dir.join("plan.json"), format!("{record:#}\n").as_bytes())
    {
        reporter.report(Diagnostic::warning(format!("{e}: `sheen farm status` cannot follow this job")));
    }
    println!(
        "submitted job {render}: {} render task{} ({} core{}, {} MB each){}",
        plan.tasks.len(),
        if plan.tasks.len() == 1 { "" } else { "s" },
        cores,
        if cores == 1 { "" } else { "s" },
        mem_mb,
        jobs["stitch"].as_str().map(|s| format!(", then stitch job {s}")).unwrap_or_default()
    );
    println!("follow it with: sheen farm status {}", dir.display());
}

fn read_plan(dir: &Path) -> Result<Value, String> {
    let path = dir.join("plan.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "cannot read {}: {e} (is {} a directory `sheen farm submit` made?)",
            path.display(),
            dir.display()
        )
    })?;
    serde_json::from_str(&text).map_err(|e| format!("{} is damaged: {e}", path.display()))
}

/// The array indices a `squeue` job id names: `123_4`, `123_[5-9,12]`,
/// `123_[5-9%2]`.
fn array_indices(id: &str, job: &str) -> Vec<usize> {
    let Some(rest) = id.strip_prefix(job).and_then(|r| r.strip_prefix('_')) else { return vec![] };
    let rest = rest.trim_start_matches('[').trim_end_matches(']');
    let rest = rest.split('%').next().unwrap_or("");
    let mut out = vec![];
    for part in rest.split(',') {
        match part.split_once('-') {
            Some((a, b)) => {
                if let (Ok(a), Ok(b)) = (a.parse::<usize>(), b.parse::<usize>()) {
                    out.extend(a..=b);
                }
            }
            None => out.extend(part.parse::<usize>().ok()),
        }
    }
    out
}

/// A task's failed attempts that were requeued: (attempt, exit status)
/// each, and what the task renders.
struct Retried {
    task: usize,
    attempts: Vec<(String, String)>,
    what: String,
}

pub fn status(reporter: &dyn Reporter, dir: &Path) {
    let plan = match read_plan(dir) {
        Ok(p) => p,
        Err(e) => return reporter.report(Diagnostic::error(e)),
    };
    let render = plan["jobs"]["render"].as_str().unwrap_or("").to_string();
    let stitch = plan["jobs"]["stitch"].as_str().map(String::from);
    let tasks = plan["tasks"].as_array().cloned().unwrap_or_default();
    let n = tasks.len();
    let state = dir.join("state");
    // Logs are named in full, to be opened from anywhere.
    let logs = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf()).join("logs");
    let mut states: Vec<String> = vec![String::new(); n];
    let mut failures = vec![];
    // Failed attempts that were requeued: "ATTEMPT STATUS WHAT" a line.
    let mut retried: Vec<Retried> = vec![];
    for (k, s) in states.iter_mut().enumerate() {
        if state.join(format!("render-{k}.done")).exists() {
            *s = "done".into();
        } else if let Ok(text) = std::fs::read_to_string(state.join(format!("render-{k}.failed"))) {
            *s = "failed".into();
            failures.push((k, text.trim().to_string()));
        }
        if let Ok(text) = std::fs::read_to_string(state.join(format!("render-{k}.retried"))) {
            let mut what = String::new();
            let attempts: Vec<(String, String)> = text
                .lines()
                .filter_map(|l| {
                    let mut w = l.splitn(3, ' ');
                    let (a, st) = (w.next()?.to_string(), w.next()?.to_string());
                    what = w.next().unwrap_or("").to_string();
                    Some((a, st))
                })
                .collect();
            if !attempts.is_empty() {
                retried.push(Retried { task: k, attempts, what });
            }
        }
    }
    // The queue says what is pending or running (a requeued task that
    // failed once is running again).
    let mut ids = vec![render.clone()];
    ids.extend(stitch.clone());
    let mut stitch_state = None;
    match run("squeue", &["-h".into(), "-j".into(), ids.join(","), "-o".into(), "%i %T".into()]) {
        Ok(out) => {
            for line in out.lines() {
                let mut words = line.split_whitespace();
                let (Some(id), Some(st)) = (words.next(), words.next()) else { continue };
                if Some(id) == stitch.as_deref() {
                    stitch_state = Some(st.to_ascii_lowercase());
                }
                for k in array_indices(id, &render) {
                    if let Some(s) = states.get_mut(k) {
                        *s = st.to_ascii_lowercase();
                    }
                }
            }
        }
        Err(e) => reporter.report(Diagnostic::error(format!(
            "cannot ask the scheduler about job {render}: {e}; what the tasks recorded themselves follows"
        ))),
    }
    // Accounting, where the cluster keeps it, names what ended without
    // recording anything (cancelled, out of memory, timed out, node lost).
    if states.iter().any(String::is_empty) {
        if let Ok(out) = run(
            "sacct",
            &[
                "-n".into(),
                "-P".into(),
                "-X".into(),
                "-j".into(),
                render.clone(),
                "-o".into(),
                "JobID,State".into(),
            ],
        ) {
            for line in out.lines() {
                let Some((id, st)) = line.split_once('|') else { continue };
                for k in array_indices(id, &render) {
                    if let Some(s) = states.get_mut(k).filter(|s| s.is_empty()) {
                        *s = st.split_whitespace().next().unwrap_or("").to_ascii_lowercase();
                    }
                }
            }
        }
    }
    let mut counts: Vec<(String, usize)> = vec![];
    for s in &states {
        let s = if s.is_empty() { "not in the queue, no result".to_string() } else { s.clone() };
        match counts.iter_mut().find(|(k, _)| *k == s) {
            Some((_, c)) => *c += 1,
            None => counts.push((s, 1)),
        }
    }
    println!(
        "render job {render}: {n} task{}: {}",
        if n == 1 { "" } else { "s" },
        counts.iter().map(|(s, c)| format!("{c} {s}")).collect::<Vec<_>>().join(", ")
    );
    let log = |k: usize| logs.join(format!("render-{render}_{k}.log")).display().to_string();
    for (k, text) in &failures {
        if states[*k] == "failed" {
            let mut w = text.splitn(3, ' ');
            let (code, attempts, what) =
                (w.next().unwrap_or(""), w.next().unwrap_or("1"), w.next().unwrap_or(""));
            let tries =
                if attempts == "1" { "1 attempt".to_string() } else { format!("{attempts} attempts") };
            println!(
                "  task {k} ({what}) failed for good with exit status {code} after {tries}; its log: {}",
                log(*k)
            );
        }
    }
    for Retried { task: k, attempts, what } in &retried {
        if states[*k] != "failed" {
            let said: Vec<String> =
                attempts.iter().map(|(a, st)| format!("attempt {a} exit status {st}")).collect();
            println!(
                "  task {k} ({what}) failed and was requeued ({}); now {}; its log: {}",
                said.join(", "),
                if states[*k].is_empty() { "not in the queue" } else { &states[*k] },
                log(*k)
            );
        }
    }
    if let Some(id) = &stitch {
        let st = if state.join("stitch.done").exists() {
            "done".to_string()
        } else if let Ok(text) = std::fs::read_to_string(state.join("stitch.failed")) {
            format!(
                "failed ({}); its log: {}",
                text.split_whitespace().collect::<Vec<_>>().join(", "),
                logs.join(format!("stitch-{id}.log")).display()
            )
        } else {
            match stitch_state.as_deref() {
                Some("pending") => "pending (it starts when every render task has succeeded)".to_string(),
                Some(s) => s.to_string(),
                None => "not in the queue, no result (cancelled, or a render task failed for good)".into(),
            }
        };
        println!("stitch job {id}: {st}");
    }
}

pub fn cancel(reporter: &dyn Reporter, dir: &Path) {
    let plan = match read_plan(dir) {
        Ok(p) => p,
        Err(e) => return reporter.report(Diagnostic::error(e)),
    };
    let ids: Vec<String> =
        ["render", "stitch"].iter().filter_map(|k| plan["jobs"][k].as_str().map(String::from)).collect();
    match run("scancel", &ids) {
        Ok(_) => println!("cancelled job{} {}", if ids.len() == 1 { "" } else { "s" }, ids.join(" and ")),
        Err(e) => reporter.report(Diagnostic::error(e)),
    }
}
