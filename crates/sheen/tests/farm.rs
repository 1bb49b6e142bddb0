//! `sheen farm` without a cluster: the plan it writes (Slurm job files and
//! the plain task list), run here task by task in its dependency order,
//! gives the whole render's files; a scheduler that cannot be reached is
//! one clear error with nothing submitted or recorded. (The same plan on a
//! real one-node Slurm cluster: scripts/slurm_test.sh.)

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sheen-farm-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn sheen(dir: &Path, args: &[&str], path: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sheen"));
    c.args(args).current_dir(dir).env_remove("SHEEN_SHADERS").env("SHEEN_SHADER_CACHE", "off");
    if let Some(p) = path {
        c.env("PATH", p);
    }
    c.output().unwrap()
}

/// `sheen` with the shaders of `SHEEN_SHADERS=lib`, a relative directory.
fn sheen_with_lib(dir: &Path, args: &[&str]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sheen"));
    c.args(args).current_dir(dir).env("SHEEN_SHADERS", "lib").env("SHEEN_SHADER_CACHE", "off");
    c.output().unwrap()
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Two frames, a shader of the scene's own beside it (found through a
/// relative search path) and an AOV.
fn scene(dir: &Path) {
    let mut rib = String::from(
        "Option \"searchpath\" \"shader\" [\"shaders:&\"]\nFormat 30 20 1\nPixelFilter \"gaussian\" 3 3\n",
    );
    for n in [1, 2] {
        rib += &format!(
            "FrameBegin {n}\nDisplay \"out/seq.{n}.tif\" \"file\" \"rgba\"\nDisplay \"+out/seq.{n}.st.exr\" \"openexr\" \"s\"\n\
             Projection \"perspective\"\nWorldBegin\nSurface \"stripes\"\nTranslate {} 0 3\nSphere 1 -1 1 360\nWorldEnd\nFrameEnd\n",
            n as f32 * 0.1
        );
    }
    std::fs::write(dir.join("seq.rib"), rib).unwrap();
    std::fs::create_dir_all(dir.join("shaders")).unwrap();
    std::fs::create_dir_all(dir.join("out")).unwrap();
    std::fs::write(
        dir.join("shaders/stripes.sl"),
        "surface stripes() { Ci = mix(color(1, 0.2, 0), color(0, 0.3, 1), step(0.5, mod(s * 8, 1))); Oi = 1; }\n",
    )
    .unwrap();
}

/// Runs a task list's commands in order, each after the tasks it names
/// (the list is written in an order that respects them: checked).
fn run_task_list(list: &str) {
    let mut done: Vec<String> = vec![];
    for line in list.lines().filter(|l| !l.starts_with('#')) {
        let fields: Vec<&str> = line.splitn(3, '\t').collect();
        let [name, after, command] = fields[..] else { panic!("not NAME<TAB>AFTER<TAB>COMMAND: {line}") };
        if after != "-" {
            for a in after.split(',') {
                assert!(done.iter().any(|d| d == a), "{name} runs after {a}, which has not run");
            }
        }
        let o = Command::new("sh").arg("-c").arg(command).output().unwrap();
        ok(&o);
        done.push(name.to_string());
    }
}

#[test]
fn the_task_list_run_in_order_gives_the_whole_renders_files() {
    let dir = scratch("list");
    scene(&dir);
    // The scene's shader is found through SHEEN_SHADERS, given relative.
    std::fs::create_dir_all(dir.join("lib")).unwrap();
    std::fs::rename(dir.join("shaders/stripes.sl"), dir.join("lib/stripes.sl")).unwrap();
    ok(&sheen_with_lib(&dir, &["render", "-q", "seq.rib"]));
    let names = ["seq.1.tif", "seq.1.st.exr", "seq.2.tif", "seq.2.st.exr"];
    let whole: Vec<Vec<u8>> = names.iter().map(|n| std::fs::read(dir.join("out").join(n)).unwrap()).collect();
    for n in names {
        std::fs::remove_file(dir.join("out").join(n)).unwrap();
    }
    let o = sheen_with_lib(&dir, &["farm", "submit", "seq.rib", "--tiles", "3x2", "--scheduler", "list"]);
    ok(&o);
    let farm = dir.join("seq.farm");
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        format!(
            "14 tasks written: {} (name, the tasks it waits for, the command), {} and {}\n",
            farm.join("tasks.txt").display(),
            farm.join("render.cmds").display(),
            farm.join("stitch.cmds").display()
        )
    );
    // The scene's shader was compiled once, into the farm's cache.
    let compiled = || -> Vec<(std::ffi::OsString, std::time::SystemTime)> {
        let mut v: Vec<_> = std::fs::read_dir(farm.join("shaders"))
            .unwrap()
            .map(|e| e.unwrap())
            .map(|e| (e.file_name(), e.metadata().unwrap().modified().unwrap()))
            .collect();
        v.sort();
        v
    };
    let cache = compiled();
    assert!(!cache.is_empty());
    let list = std::fs::read_to_string(farm.join("tasks.txt")).unwrap();
    let names_in_list: Vec<&str> =
        list.lines().filter(|l| !l.starts_with('#')).map(|l| l.split('\t').next().unwrap()).collect();
    assert_eq!(names_in_list.len(), 14);
    assert_eq!(names_in_list[0], "render.f1.t0");
    assert_eq!(names_in_list[12], "stitch.f1");
    assert!(list.contains(&format!(
        "\tcd {} && env SHEEN_SHADER_CACHE={} SHEEN_SHADERS={} ",
        dir.display(),
        farm.join("shaders").display(),
        dir.join("lib").display()
    )));
    assert_eq!(std::fs::read_to_string(farm.join("render.cmds")).unwrap().lines().count(), 12);
    // Run from anywhere: every path in it is absolute.
    run_task_list(&list);
    for (n, bytes) in names.iter().zip(&whole) {
        assert!(
            &std::fs::read(dir.join("out").join(n)).unwrap() == bytes,
            "{n} differs from the whole render's"
        );
    }
    // No task compiled: a task that compiles stores the program in the
    // cache (a new file, or the same name written again).
    assert_eq!(compiled(), cache, "a task compiled a shader instead of taking it from the farm's cache");
    // Run again, it does nothing new (every task is already done).
    let before =
        std::fs::metadata(dir.join("out/seq.2.tif.f2.tile5of6.sheentile")).unwrap().modified().unwrap();
    run_task_list(&list);
    assert_eq!(
        std::fs::metadata(dir.join("out/seq.2.tif.f2.tile5of6.sheentile")).unwrap().modified().unwrap(),
        before
    );
}

#[test]
fn a_dry_run_prints_the_slurm_job_files_and_writes_nothing() {
    let dir = scratch("dry");
    scene(&dir);
    let o = sheen(
        &dir,
        &["farm", "submit", "seq.rib", "--tiles", "2x2", "--frames", "2", "--dry-run", "--mem", "300"],
        None,
    );
    ok(&o);
    let out = String::from_utf8_lossy(&o.stdout);
    let farm = dir.join("seq.farm");
    let (d, f) = (dir.display(), farm.display());
    let sheen = env!("CARGO_BIN_EXE_sheen");
    let render = format!(
        r#"==> {f}/render.sbatch <==
#!/bin/bash
#SBATCH --job-name=sheen-seq
#SBATCH --array=0-3
#SBATCH --cpus-per-task=1
#SBATCH --mem=300M
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --chdir={d}
#SBATCH --output={f}/logs/render-%A_%a.log
# Written by `sheen farm submit`. Task k renders frame FRAMES[k / PER_FRAME], tile k % PER_FRAME.
# A task run again (--requeue) skips what it already finished (--resume). One that
# fails is requeued up to RETRIES times (Slurm starts it again after its requeue
# delay, AuthInfo=cred_expire, 120 s by default); then it has failed for good.
set -u
FRAMES=(2)
PER_FRAME=4
RETRIES=2
k=$SLURM_ARRAY_TASK_ID
frame=${{FRAMES[$((k / PER_FRAME))]}}
tile=$((k % PER_FRAME))
what="${{frame:+frame $frame, }}tile $tile of 2x2"
attempt=$((${{SLURM_RESTART_COUNT:-0}} + 1))
state={f}/state
rm -f "$state/render-$k.done" "$state/render-$k.failed"
export SHEEN_SHADER_CACHE={f}/shaders
echo "sheen farm: task $k ($what), attempt $attempt of $((RETRIES + 1)), on $(hostname)" >&2
{sheen} render --resume ${{frame:+--frames "$frame"}} --tiles 2x2 --tile "$tile" {d}/seq.rib --threads "${{SLURM_CPUS_PER_TASK:-1}}"
status=$?
if [ $status -eq 0 ]; then
  : > "$state/render-$k.done"
  exit 0
fi
if [ $attempt -le $RETRIES ]; then
  echo "sheen farm: task $k ($what) failed with exit status $status on attempt $attempt; requeueing it" >&2
  echo "$attempt $status $what" >> "$state/render-$k.retried"
  # Requeueing ends this run of the script.
  scontrol requeue "$SLURM_JOB_ID" && exit $status
  echo "sheen farm: task $k could not be requeued" >&2
fi
echo "sheen farm: task $k ($what) failed for good with exit status $status after $attempt attempt(s)" >&2
echo "$status $attempt $what" > "$state/render-$k.failed"
exit $status

"#
    );
    assert!(out.starts_with(&render), "render.sbatch is not as expected:\n{out}");
    for expected in [
        format!("==> {f}/stitch.sbatch <==\n"),
        format!("stitch {d}/out/seq.2.tif.f2.tile0of4.sheentile"),
        format!("==> {f}/tasks.txt <==\n"),
    ] {
        assert!(out.contains(&expected), "missing {expected:?} in\n{out}");
    }
    assert!(!farm.exists(), "a dry run writes nothing");
}

/// A frame of 2048×1024 pixels and 25 samples each (52 M samples: 4
/// cores by the estimate), planned where `sinfo` (a stand-in here) says
/// the largest node has 2 CPUs, and where there is no `sinfo` at all.
#[test]
fn the_cores_a_task_asks_for_are_capped_by_the_largest_node() {
    let dir = scratch("cores");
    std::fs::write(
        dir.join("big.rib"),
        "Format 2048 1024 1\nPixelSamples 5 5\nDisplay \"big.tif\" \"file\" \"rgb\"\nWorldBegin\nWorldEnd\n",
    )
    .unwrap();
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let fake = bin.join("sinfo");
    // One line per node (-N), CPUs of each (%c); what it was asked goes to args.
    std::fs::write(&fake, format!("#!/bin/sh\necho \"$@\" > {}/args\nprintf '2\\n1\\n'\n", dir.display()))
        .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!("{}:/usr/bin:/bin", bin.display());
    let o = sheen(&dir, &["farm", "submit", "big.rib", "--dry-run", "--partition", "render"], Some(&path));
    ok(&o);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("#SBATCH --cpus-per-task=2\n"), "{out}");
    assert!(
        out.contains("# Cores: 4 by the estimate, 2 the most a node of partition render has (sinfo).\n"),
        "{out}"
    );
    assert_eq!(std::fs::read_to_string(dir.join("args")).unwrap(), "-h -N -o %c -p render\n");
    // --cores is taken as given.
    let o = sheen(&dir, &["farm", "submit", "big.rib", "--dry-run", "--cores", "3"], Some(&path));
    assert!(String::from_utf8_lossy(&o.stdout).contains("#SBATCH --cpus-per-task=3\n"));
    // No cluster to ask: the estimate.
    let empty = dir.join("nobin");
    std::fs::create_dir_all(&empty).unwrap();
    let o = sheen(&dir, &["farm", "submit", "big.rib", "--dry-run"], Some(empty.to_str().unwrap()));
    ok(&o);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("#SBATCH --cpus-per-task=4\n") && !out.contains("# Cores:"), "{out}");
}

#[test]
fn a_scheduler_that_cannot_be_reached_is_one_error_and_nothing_is_recorded() {
    let dir = scratch("unreachable");
    scene(&dir);
    // No sbatch at all.
    let empty = dir.join("nobin");
    std::fs::create_dir_all(&empty).unwrap();
    let o = sheen(&dir, &["farm", "submit", "seq.rib", "--tiles", "2x2"], Some(empty.to_str().unwrap()));
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: `sbatch` is not on the PATH: is Slurm installed and this a machine that can submit to it?; nothing \
         was submitted\n\n1 error, 0 warnings\n"
    );
    assert!(!dir.join("seq.farm/plan.json").exists());
    // An sbatch whose controller does not answer.
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let fake = bin.join("sbatch");
    std::fs::write(
        &fake,
        "#!/bin/sh\necho 'sbatch: error: Batch job submission failed: Unable to contact slurm controller (connect failure)' >&2\nexit 1\n",
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let o = sheen(
        &dir,
        &["farm", "submit", "seq.rib", "--frames", "1"],
        Some(&format!("{}:/usr/bin:/bin", bin.display())),
    );
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        format!(
            "error: `sbatch --parsable {}` failed: sbatch: error: Batch job submission failed: Unable to contact slurm \
             controller (connect failure); nothing was submitted\n\n1 error, 0 warnings\n",
            dir.join("seq.farm/render.sbatch").display()
        )
    );
    assert!(!dir.join("seq.farm/plan.json").exists());
    let o = sheen(&dir, &["farm", "status", "seq.farm"], None);
    assert_eq!(
        stderr(&o),
        "error: cannot read seq.farm/plan.json: No such file or directory (os error 2) (is seq.farm a directory `sheen \
         farm submit` made?)\n\n1 error, 0 warnings\n"
    );
}

#[test]
fn a_scene_with_errors_or_no_chosen_frame_is_not_submitted() {
    let dir = scratch("bad");
    scene(&dir);
    let o = sheen(&dir, &["farm", "submit", "seq.rib", "--frames", "7", "--scheduler", "list"], None);
    assert_eq!(
        stderr(&o),
        "error: no frame of seq.rib is numbered 7 (its frames: 1-2)\n\n1 error, 0 warnings\n"
    );
    std::fs::write(dir.join("broken.rib"), "WorldBegin\nSurface \"nosuch\"\nSphere 1 -1 1 360\nWorldEnd\n")
        .unwrap();
    let o = sheen(&dir, &["farm", "submit", "broken.rib", "--scheduler", "list"], None);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).ends_with(
            "error: broken.rib has errors (above); fix them before submitting\n\n2 errors, 0 warnings\n"
        ),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("broken.farm/tasks.txt").exists());
}
