//! Motion blocks, object instances, archives, procedurals, conditionals and
//! `ErrorHandler` (rib.md §2, §8.12, §9, §10, §11.2), through the real
//! reader.

mod common;

use common::{frame, run, TestLoader};
use sheen_diag::{render, CollectingReporter, SourceMap};
use sheen_math::{Color, Matrix, Vec3};
use sheen_rsl::ParamValue;
use sheen_scene::*;
use std::path::{Path, PathBuf};

fn origin(m: &Matrix) -> Vec3 {
    m.transform_point(Vec3::ZERO)
}

fn errors_and_warnings(diags: &str) -> Vec<&str> {
    diags.lines().filter(|l| l.starts_with("error") || l.starts_with("warning")).collect()
}

/// A motion block in the camera transformation (before `WorldBegin`)
/// moves the camera: the frame keeps world→camera at each key, its first
/// as the camera's placement; the world's own transformations start afresh.
#[test]
fn a_motion_block_before_the_world_moves_the_camera() {
    let f = frame(
        "Translate 0 0 5 MotionBegin [0 1] Translate -1 0 0 Translate 1 0 0 MotionEnd\n\
         WorldBegin Sphere 1 -1 1 360 WorldEnd",
    );
    let keys: Vec<(f32, Vec3)> = f.camera.motion.iter().map(|(t, m)| (*t, origin(m))).collect();
    assert_eq!(keys, [(0.0, Vec3::new(-1.0, 0.0, 5.0)), (1.0, Vec3::new(1.0, 0.0, 5.0))]);
    assert_eq!(f.camera.world_to_camera, f.camera.motion[0].1);
    assert!(f.primitives[0].transform_keys.is_empty());
    assert!(frame("Translate 0 0 5 WorldBegin Sphere 1 -1 1 360 WorldEnd").camera.motion.is_empty());
}

#[test]
fn moving_transforms_combine_with_the_ones_around_them() {
    let f = frame(
        "WorldBegin Translate 1 0 0 MotionBegin [0 1] Translate 0 0 0 Translate 0 2 0 MotionEnd Scale 2 2 2\n\
         Sphere 1 -1 1 360 WorldEnd",
    );
    let p = &f.primitives[0];
    let keys: Vec<(f32, Vec3, Vec3)> = p
        .transform_keys
        .iter()
        .map(|(t, m)| (*t, origin(m), m.transform_point(Vec3::new(1.0, 0.0, 0.0))))
        .collect();
    assert_eq!(
        keys,
        [
            (0.0, Vec3::new(1.0, 0.0, 0.0), Vec3::new(3.0, 0.0, 0.0)),
            (1.0, Vec3::new(1.0, 2.0, 0.0), Vec3::new(3.0, 2.0, 0.0))
        ]
    );
    assert_eq!(p.object_to_world, p.transform_keys[0].1);
    assert!(p.deformation_keys.is_empty());
    // A second moving block at other times samples the first linearly.
    let f = frame(
        "WorldBegin MotionBegin [0 1] Translate 0 0 0 Translate 4 0 0 MotionEnd\n\
         MotionBegin [0.5 1] Rotate 0 0 0 1 Rotate 90 0 0 1 MotionEnd Sphere 1 -1 1 360 WorldEnd",
    );
    let keys: Vec<(f32, Vec3)> = f.primitives[0]
        .transform_keys
        .iter()
        .map(|(t, m)| (*t, m.transform_point(Vec3::new(1.0, 0.0, 0.0))))
        .collect();
    assert_eq!(keys.len(), 2);
    assert_eq!(keys[0].0, 0.5);
    assert!((keys[0].1 - Vec3::new(3.0, 0.0, 0.0)).length() < 1e-5, "{keys:?}");
    assert!((keys[1].1 - Vec3::new(4.0, 1.0, 0.0)).length() < 1e-5, "{keys:?}");
    // Transform replaces the CTM at each time; an attribute block restores the keys.
    let f = frame(
        "WorldBegin AttributeBegin MotionBegin [0 1] Transform [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] Transform [1 0 0 0 0 1 0 0 0 0 1 0 0 0 1 1] MotionEnd\n\
         Sphere 1 -1 1 360 AttributeEnd Sphere 1 -1 1 360 WorldEnd",
    );
    let ends: Vec<Vec3> = f.primitives[0].transform_keys.iter().map(|(_, m)| origin(m)).collect();
    assert_eq!(ends, [Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)]);
    assert!(f.primitives[1].transform_keys.is_empty());
}

#[test]
fn deforming_primitives_keep_a_shape_per_time() {
    let f = frame("WorldBegin MotionBegin [0 0.5] Sphere 1 -1 1 360 Sphere 2 -2 2 360 MotionEnd WorldEnd");
    let p = &f.primitives[0];
    assert_eq!(f.primitives.len(), 1);
    assert!(matches!(p.geometry, Geometry::Sphere { radius: 1.0, .. }));
    let radii: Vec<(f32, f32)> = p
        .deformation_keys
        .iter()
        .map(|(t, g)| match g {
            Geometry::Sphere { radius, .. } => (*t, *radius),
            _ => panic!(),
        })
        .collect();
    assert_eq!(radii, [(0.0, 1.0), (0.5, 2.0)]);
    let f = frame(
        "WorldBegin MotionBegin [0 1] PointsPolygons [3] [0 1 2] \"P\" [0 0 0 1 0 0 0 1 0] PointsPolygons [3] [0 1 2] \"P\" [0 0 1 1 0 1 0 1 1] MotionEnd WorldEnd",
    );
    assert_eq!(f.primitives[0].deformation_keys.len(), 2);
}

#[test]
fn motion_block_mistakes_take_the_first_sample() {
    let cases = [
        (
            "MotionBegin [0 1] Polygon \"P\" [0 0 0 1 0 0 0 1 0] Polygon \"P\" [0 0 0 1 0 0 0 1 0 1 1 0] MotionEnd",
            "error: sample 2 of this motion block is not the same shape as the first: its \"P\" is declared or counted differently; the first is used",
        ),
        (
            "MotionBegin [0 1] Sphere 1 -1 1 360 \"Cs\" [1 0 0 1 0 0 1 0 0 1 0 0] Sphere 1 -1 1 360 MotionEnd",
            "error: sample 2 of this motion block is not the same shape as the first: it has no \"Cs\"; the first is used",
        ),
        ("MotionBegin [0 1] Sphere 1 -1 1 360 MotionEnd", "error: this motion block has 1 sample for its 2 times"),
        (
            "MotionBegin [0 1] Sphere 1 -1 1 360 Sphere 2 -1 1 360 Sphere 3 -1 1 360 MotionEnd",
            "error: this motion block has more samples than its 2 times; ignoring this one",
        ),
        (
            "MotionBegin [0 1] Sphere 1 -1 1 360 Cylinder 1 0 1 360 MotionEnd",
            "error: `Cylinder` in a motion block of `Sphere` requests: every sample must be the same request; ignoring it",
        ),
        (
            "MotionBegin [1 0] Sphere 1 -1 1 360 Sphere 2 -1 1 360 MotionEnd",
            "error: the times of `MotionBegin` must increase, but 0 follows 1",
        ),
        (
            "MotionBegin [0 1] Sphere 1 -1 1 360 AttributeBegin Sphere 2 -1 1 360 MotionEnd",
            "error: `AttributeBegin` cannot be inside a motion block; ignoring it",
        ),
    ];
    for (body, message) in cases {
        let (frames, diags) = run(&format!("WorldBegin {body} WorldEnd"));
        let p = &frames[0].primitives;
        assert_eq!(p.len(), 1, "{body}");
        assert!(p[0].deformation_keys.is_empty() && p[0].transform_keys.is_empty(), "{body}");
        assert_eq!(errors_and_warnings(&diags), [message], "{body}");
    }
    assert_eq!(
        errors_and_warnings(&run("WorldBegin MotionEnd WorldEnd").1),
        ["error: `MotionEnd` without a matching `MotionBegin`; ignoring it"]
    );
    let (frames, diags) = run("WorldBegin MotionBegin [0 1] Translate 1 0 0");
    assert_eq!(origin(&frames[0].camera.world_to_camera), Vec3::ZERO);
    assert_eq!(errors_and_warnings(&diags)[0], "error: this `MotionBegin` is never closed by a `MotionEnd`");
    // A `MotionEnd` forgotten before the end of a block is one error there;
    // the block (and the world) still close where the file says.
    for end in ["AttributeEnd", "TransformEnd"] {
        let begin = end.replace("End", "Begin");
        let (frames, diags) = run(&format!(
            "WorldBegin {begin} MotionBegin [0 1] Sphere 1 -1 1 360 {end} Color 1 0 0 Disk 0 1 360 WorldEnd"
        ));
        let p = &frames[0].primitives;
        assert_eq!(p.len(), 2, "{end}");
        assert_eq!(
            errors_and_warnings(&diags),
            [format!("error: `{end}` inside a motion block: its `MotionEnd` is missing, so the motion block ends here")]
        );
    }
    let (frames, diags) = run("WorldBegin MotionBegin [0 1] Sphere 1 -1 1 360 WorldEnd");
    assert_eq!(frames[0].primitives.len(), 1);
    assert_eq!(
        errors_and_warnings(&diags),
        ["error: `WorldEnd` inside a motion block: its `MotionEnd` is missing, so the motion block ends here"]
    );
}

#[test]
fn shading_requests_in_a_motion_block_take_their_first_sample() {
    let (frames, diags) = run(
        "WorldBegin MotionBegin [0 1] Color 1 0 0 Color 0 1 0 MotionEnd MotionBegin [0 1] Color 0 0 1 Color 1 1 1 MotionEnd\n\
         Sphere 1 -1 1 360 WorldEnd",
    );
    assert_eq!(frames[0].primitives[0].attributes.color, Color::new(0.0, 0.0, 1.0));
    assert_eq!(
        errors_and_warnings(&diags),
        ["warning: `Color` cannot change during the shutter: only its first sample in a motion block is used"]
    );
}

#[test]
fn instances_take_the_attributes_and_transform_in_force_where_they_are_made() {
    let f = frame(
        "ObjectBegin 1 Translate 1 0 0 Sphere 1 -1 1 360 ObjectEnd\n\
         WorldBegin ObjectBegin \"blue\" Color 0 0 1 Sphere 1 -1 1 360 ObjectEnd\n\
         Color 1 0 0 Translate 0 5 0 ObjectInstance 1 Color 0 1 0 ObjectInstance 1 ObjectInstance \"blue\"\n\
         Sphere 1 -1 1 360 WorldEnd",
    );
    let got: Vec<(Color, Vec3)> =
        f.primitives.iter().map(|p| (p.attributes.color, origin(&p.object_to_world))).collect();
    assert_eq!(
        got,
        [
            (Color::new(1.0, 0.0, 0.0), Vec3::new(1.0, 5.0, 0.0)),
            (Color::new(0.0, 1.0, 0.0), Vec3::new(1.0, 5.0, 0.0)),
            // The object's own attributes apply inside the instance only.
            (Color::new(0.0, 0.0, 1.0), Vec3::new(0.0, 5.0, 0.0)),
            (Color::new(0.0, 1.0, 0.0), Vec3::new(0.0, 5.0, 0.0)),
        ]
    );
}

#[test]
fn object_mistakes() {
    // Objects made in a world block end with it.
    let (frames, diags) = run(
        "WorldBegin ObjectBegin 2 Sphere 1 -1 1 360 ObjectEnd WorldEnd WorldBegin ObjectInstance 2 WorldEnd",
    );
    assert_eq!(frames[1].primitives.len(), 0);
    assert_eq!(errors_and_warnings(&diags), ["error: there is no object with handle `2`"]);
    let (_, diags) = run("ObjectBegin 1 Sphere 1 -1 1 360 ObjectEnd ObjectInstance 1 ObjectEnd");
    assert_eq!(
        errors_and_warnings(&diags),
        [
            "error: `ObjectInstance` outside a world block is ignored",
            "error: `ObjectEnd` without a matching `ObjectBegin`; ignoring it"
        ]
    );
    // The blocks of an object cannot reach outside its instance.
    let (frames, diags) = run(
        "ObjectBegin 1\nAttributeEnd\nAttributeBegin\nColor 1 0 0\nObjectEnd\nWorldBegin AttributeBegin ObjectInstance 1 Sphere 1 -1 1 360 AttributeEnd WorldEnd",
    );
    assert_eq!(frames[0].primitives[0].attributes.color, Color::WHITE);
    assert_eq!(
        errors_and_warnings(&diags),
        [
            "error: `AttributeEnd` without a matching `AttributeBegin`; ignoring it",
            "error: this `AttributeBegin` in object 1 is never closed by a `AttributeEnd`",
        ]
    );
    assert!(diags.contains("--> t.rib:2:1"), "{diags}");
}

/// A fresh directory with these files in it.
fn files(test: &str, files: &[(&str, &str)]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sheen-scene-blocks-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for (name, text) in files {
        let path = dir.join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text).unwrap();
    }
    dir
}

/// The frames of the RIB file `path` and its rendered diagnostics, read in
/// check mode if `checking`.
fn read_file(path: &Path, checking: bool) -> (Vec<Frame>, String) {
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut loader = TestLoader::default();
    let mut frames = Vec::new();
    {
        let scene = Scene::new(&map, &rep, &mut loader, &mut frames);
        let mut scene = if checking { scene.checking() } else { scene };
        sheen_rib::read_file(path, &map, &mut scene, &rep);
        scene.finish();
    }
    let diags = rep.take().iter().map(|d| render(&map, d)).collect();
    (frames, diags)
}

#[test]
fn inline_archives_are_read_where_they_are_named() {
    let f = frame(
        "ArchiveBegin \"lamp\" Color 1 0 0 Sphere 1 -1 1 360 ArchiveEnd WorldBegin ReadArchive \"lamp\" Translate 1 0 0 ReadArchive \"lamp\" WorldEnd",
    );
    assert_eq!(f.primitives.len(), 2);
    // ReadArchive is an inclusion: what the archive sets stays set.
    assert_eq!(f.primitives[1].attributes.color, Color::new(1.0, 0.0, 0.0));
    assert_eq!(origin(&f.primitives[1].object_to_world), Vec3::new(1.0, 0.0, 0.0));
}

#[test]
fn archive_files_on_the_search_path_and_beside_the_file() {
    let dir = files(
        "archives",
        &[("part.rib", "Sphere 1 -1 1 360\nSides 3\n"), ("lib/shared.rib", "Cylinder 1 0 1 360\n")],
    );
    let d = dir.display().to_string();
    let main = format!(
        "Option \"searchpath\" \"archive\" [\"{d}/lib:&\"]\nWorldBegin\nReadArchive \"part.rib\"\nReadArchive \"shared.rib\"\nReadArchive \"nope.rib\"\nWorldEnd\n"
    );
    std::fs::write(dir.join("main.rib"), main).unwrap();
    let (frames, diags) = read_file(&dir.join("main.rib"), false);
    assert_eq!(frames[0].primitives.len(), 2);
    assert_eq!(
        diags,
        format!(
            "error: `Sides` must be 1 or 2, not 3\n  --> {d}/part.rib:2:7\n  |\n2 | Sides 3\n  |       ^\n\n\
             error: there is no archive file `nope.rib` (searched: {d}/lib, {d}, .)\n  --> {d}/main.rib:5:13\n  |\n\
             5 | ReadArchive \"nope.rib\"\n  |             ^^^^^^^^^^\n\n"
        )
    );
    // `sheen check` makes a missing archive a warning.
    let (_, diags) = read_file(&dir.join("main.rib"), true);
    assert!(diags.contains("warning: there is no archive file `nope.rib`"), "{diags}");
    assert!(!diags.contains("error: there is no archive"), "{diags}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_archive_cycle_is_one_error_in_the_archive() {
    let dir = files(
        "cycle",
        &[
            ("main.rib", "WorldBegin\nReadArchive \"a.rib\"\nWorldEnd\n"),
            ("a.rib", "Sphere 1 -1 1 360\nReadArchive \"a.rib\"\n"),
        ],
    );
    let (frames, diags) = read_file(&dir.join("main.rib"), false);
    assert_eq!(frames[0].primitives.len(), 1);
    let a = std::fs::canonicalize(dir.join("a.rib")).unwrap().display().to_string();
    let shown = dir.join("a.rib").display().to_string();
    assert_eq!(
        diags,
        format!(
            "error: reading `{a}` here would read it inside itself (`{a}` → `{a}`); skipping it\n  --> {shown}:2:13\n  |\n\
             2 | ReadArchive \"a.rib\"\n  |             ^^^^^^^\n\n"
        )
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn delayed_read_archive_is_read_at_the_request_in_an_attribute_block() {
    let dir = files("delayed", &[("tree.rib", "Color 0 1 0\nSphere 1 -1 1 360\n")]);
    let tree = dir.join("tree.rib").display().to_string();
    let f = frame(&format!(
        "WorldBegin Procedural \"DelayedReadArchive\" [\"{tree}\"] [-1 1 -1 1 -1 1] Sphere 1 -1 1 360 WorldEnd"
    ));
    let colors: Vec<Color> = f.primitives.iter().map(|p| p.attributes.color).collect();
    assert_eq!(colors, [Color::new(0.0, 1.0, 0.0), Color::WHITE]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn procedurals_the_camera_cannot_see_are_never_expanded() {
    // Files that do not exist: reading one would be an error.
    let (frames, diags) =
        run("Format 100 100 1 Projection \"perspective\" \"fov\" [90] Clipping 0.1 100 WorldBegin\n\
         Procedural \"DelayedReadArchive\" [\"/nonexistent/left.rib\"] [-30 -20 -1 1 5 6]\n\
         Procedural \"DelayedReadArchive\" [\"/nonexistent/behind.rib\"] [-1 1 -1 1 -6 -5]\n\
         Procedural \"DelayedReadArchive\" [\"/nonexistent/beyond.rib\"] [-1 1 -1 1 200 300]\n\
         Procedural \"RunProgram\" [\"/nonexistent/helper\" \"\"] [5 6 40 50 5 6]\n\
         Procedural \"DelayedReadArchive\" [\"/nonexistent/seen.rib\"] [-1 1 -1 1 5 6]\n\
         WorldEnd");
    assert!(frames[0].primitives.is_empty());
    assert_eq!(errors_and_warnings(&diags), ["error: there is no archive file `/nonexistent/seen.rib`"]);
    // Under depth of field anything on the image plane's side may blur in.
    let (_, diags) =
        run("Format 100 100 1 Projection \"perspective\" \"fov\" [90] DepthOfField 2.8 0.05 5 WorldBegin\n\
         Procedural \"DelayedReadArchive\" [\"/nonexistent/left.rib\"] [-30 -20 -1 1 5 6] WorldEnd");
    assert_eq!(errors_and_warnings(&diags), ["error: there is no archive file `/nonexistent/left.rib`"]);
    // `sheen check` looks at every one.
    let text = "Format 100 100 1 Projection \"perspective\" \"fov\" [90] WorldBegin\n\
                Procedural \"DelayedReadArchive\" [\"/nonexistent/left.rib\"] [-30 -20 -1 1 5 6] WorldEnd\n";
    let dir = files("unseen", &[("main.rib", text)]);
    let (_, diags) = read_file(&dir.join("main.rib"), true);
    assert_eq!(errors_and_warnings(&diags), ["warning: there is no archive file `/nonexistent/left.rib`"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn run_program_answers_each_request_with_rib() {
    // A helper that echoes its detail into an attribute and makes a sphere
    // of the radius it is given, for as many requests as it gets.
    let dir = files(
        "program",
        &[(
            "spheres.sh",
            "#!/bin/sh\nwhile read detail radius; do\n  echo \"Attribute \\\"user\\\" \\\"float detail\\\" [$detail] Sphere $radius -1 1 360\"\n  printf '\\377'\ndone\n",
        )],
    );
    let script = dir.join("spheres.sh");
    let (frames, diags) = run(&format!(
        "Format 100 100 1 WorldBegin Procedural \"RunProgram\" [\"/bin/sh {0}\" \"2\"] [-0.5 0.5 -0.5 0.5 1 2]\n\
         Procedural \"RunProgram\" [\"/bin/sh {0}\" \"3\"] [-1 1 -1 1 1 2] Sphere 1 -1 1 360 WorldEnd",
        script.display()
    ));
    assert_eq!(diags, "");
    let got: Vec<(Option<f32>, ParamValue)> = frames[0]
        .primitives
        .iter()
        .map(|p| {
            let radius = match p.geometry {
                Geometry::Sphere { radius, .. } => Some(radius),
                _ => None,
            };
            let detail = p.attributes.user.first().map_or(ParamValue::Floats(vec![]), |(_, v)| v.clone());
            (radius, detail)
        })
        .collect();
    assert_eq!(
        got,
        [
            // Orthographic, 100 × 100 pixels over [-1, 1]²: a 1 × 1 box covers 50 × 50 pixels.
            (Some(2.0), ParamValue::Floats(vec![2500.0])),
            (Some(3.0), ParamValue::Floats(vec![10000.0])),
            // The helper's RIB was read in an attribute block.
            (Some(1.0), ParamValue::Floats(vec![])),
        ]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_run_program_helper_may_ask_for_itself_again() {
    // A recursive procedural: each answer asks the same helper for the next
    // level (this was refused as reading the program "inside itself").
    let dir = files(
        "recursive",
        &[(
            "grow.sh",
            "#!/bin/sh\nwhile read detail level; do\n  if [ \"$level\" -lt 3 ]; then\n    echo \"Sphere 1 -1 1 360 Procedural \\\"RunProgram\\\" [\\\"/bin/sh $0\\\" \\\"$((level+1))\\\"] [-1 1 -1 1 1 2]\"\n  fi\n  printf '\\377'\ndone\n",
        )],
    );
    let script = dir.join("grow.sh").display().to_string();
    let (frames, diags) = run(&format!(
        "WorldBegin Procedural \"RunProgram\" [\"/bin/sh {script}\" \"0\"] [-1 1 -1 1 1 2] WorldEnd"
    ));
    assert_eq!(diags, "");
    assert_eq!(frames[0].primitives.len(), 3);
    // One that never stops is stopped by the depth, once.
    std::fs::write(
        dir.join("grow.sh"),
        "#!/bin/sh\nwhile read detail level; do\n  echo \"Procedural \\\"RunProgram\\\" [\\\"/bin/sh $0\\\" \\\"x\\\"] [-1 1 -1 1 1 2]\"\n  printf '\\377'\ndone\n",
    )
    .unwrap();
    let (_, diags) = run(&format!(
        "WorldBegin Procedural \"RunProgram\" [\"/bin/sh {script}\" \"0\"] [-1 1 -1 1 1 2] WorldEnd"
    ));
    assert_eq!(
        errors_and_warnings(&diags),
        [format!("error: archives and objects are read more than 40 deep here; skipping `/bin/sh {script}`")]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(unix)]
#[test]
fn run_program_finds_its_helper_on_the_procedural_search_path() {
    use std::os::unix::fs::PermissionsExt;
    let dir = files(
        "procedural",
        &[(
            "disk.sh",
            "#!/bin/sh\nwhile read detail data; do echo \"Disk 0 $data 360\"; printf '\\377'; done\n",
        )],
    );
    let script = dir.join("disk.sh");
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    let f = frame(&format!(
        "Option \"searchpath\" \"procedural\" [\"{}\"] WorldBegin Procedural \"RunProgram\" [\"disk.sh\" \"5\"] [0 1 0 1 0 1] WorldEnd",
        dir.display()
    ));
    assert!(matches!(f.primitives[0].geometry, Geometry::Disk { radius: 5.0, .. }));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn procedural_mistakes() {
    for (body, message) in [
        (
            "Procedural \"RunProgram\" [\"/nonexistent/helper\" \"\"] [0 1 0 1 0 1]",
            "error: cannot run `/nonexistent/helper`: no such program",
        ),
        (
            "Procedural \"RunProgram\" [\"/bin/true\" \"\"] [0 1 0 1 0 1]",
            "error: `/bin/true` ended without finishing its reply with the byte \\377",
        ),
        (
            "Procedural \"DynamicLoad\" [\"trees.so\" \"\"] [0 1 0 1 0 1] Procedural \"DynamicLoad\" [\"trees.so\" \"\"] [0 1 0 1 0 1]",
            "error: there is no procedural plug-in `trees.so` (searched: .)",
        ),
        ("Procedural \"RunProgram\" [\"x\"] [0 1 0 1 0 1]", "error: `Procedural \"RunProgram\"` needs the program to run and the data it is given"),
        (
            "Procedural \"Grow\" [] [0 1 0 1 0 1]",
            "error: unknown procedural `Grow`; expected \"DelayedReadArchive\", \"RunProgram\" or \"DynamicLoad\"",
        ),
        ("Procedural \"DelayedReadArchive\" [\"/nonexistent/x.rib\"] [0 1 0 1 0 1]", "error: there is no archive file `/nonexistent/x.rib`"),
    ] {
        let (_, diags) = run(&format!("WorldBegin {body} WorldEnd"));
        assert_eq!(errors_and_warnings(&diags), [message], "{body}");
    }
}

#[test]
fn conditions_choose_a_branch() {
    let kinds = |text: &str| -> Vec<&'static str> {
        let (frames, diags) = run(text);
        assert_eq!(diags, "", "{text}");
        frames[0].primitives.iter().map(|p| p.geometry.request_name()).collect()
    };
    let pass = "Option \"user\" \"string pass\" \"shadow\" \"float level\" 2 FrameBegin 3 WorldBegin";
    let end = "WorldEnd FrameEnd";
    for (condition, taken) in [
        ("IfBegin \"$user:pass == 'beauty'\" Sphere 1 -1 1 360 ElseIf \"$user:pass =~ 'sha.*'\" Cylinder 1 0 1 360 Else Disk 0 1 360 IfEnd", vec!["Cylinder"]),
        ("IfBegin \"$Frame > 2 && $Frame <= 3\" Sphere 1 -1 1 360 Else Disk 0 1 360 IfEnd", vec!["Sphere"]),
        ("IfBegin \"!($Option:user:level >= 2) || $Frame != 3\" Sphere 1 -1 1 360 Else Disk 0 1 360 IfEnd", vec!["Disk"]),
        ("IfBegin \"defined(user:pass) && !defined(user:nope)\" Sphere 1 -1 1 360 IfEnd", vec!["Sphere"]),
        ("IfBegin \"${user:pass} == \\\"shadow\\\"\" Sphere 1 -1 1 360 IfEnd", vec!["Sphere"]),
        ("IfBegin \"0\" IfBegin \"1\" Sphere 1 -1 1 360 Else Cone 1 1 360 IfEnd Else Disk 0 1 360 IfEnd", vec!["Disk"]),
        ("Attribute \"user\" \"float lod\" 1 IfBegin \"$Attribute:user:lod < 2\" Sphere 1 -1 1 360 IfEnd", vec!["Sphere"]),
        ("IfBegin \"'abc' < 'abd' && 10 > 9\" Sphere 1 -1 1 360 IfEnd", vec!["Sphere"]),
    ] {
        assert_eq!(kinds(&format!("{pass} {condition} {end}")), taken, "{condition}");
    }
}

#[test]
fn condition_mistakes() {
    for (body, messages) in [
        (
            "IfBegin \"$nope == 1\" IfEnd",
            vec!["warning: `$nope` is not set; the condition takes it as an empty string"],
        ),
        ("IfBegin \"1 == \" IfEnd", vec!["error: cannot read the condition `1 == `: it ends too early"]),
        ("IfBegin \"(1\" IfEnd", vec!["error: cannot read the condition `(1`: a `(` is not closed"]),
        ("IfBegin \"1 2\" IfEnd", vec!["error: cannot read the condition `1 2`: `2` was not expected"]),
        (
            "IfBegin \"'x\" IfEnd",
            vec!["error: cannot read the condition `'x`: the string starting ' is not closed"],
        ),
        (
            "IfBegin \"1 # 2\" IfEnd",
            vec!["error: cannot read the condition `1 # 2`: `#` is not part of a condition"],
        ),
        (
            "IfBegin \"'a' =~ '('\" IfEnd",
            vec!["error: cannot read the condition `'a' =~ '('`: `(` is not a regular expression"],
        ),
        ("IfEnd", vec!["error: `IfEnd` without a matching `IfBegin`; ignoring it"]),
        ("Else", vec!["error: `Else` without a matching `IfBegin`; ignoring it"]),
        (
            "IfBegin \"1\" Else ElseIf \"1\" Sphere 1 -1 1 360 IfEnd",
            vec!["error: `ElseIf` after the `Else` of this `IfBegin`; its requests are skipped"],
        ),
        ("IfBegin \"1\"", vec!["error: this `IfBegin` is never closed by an `IfEnd`"]),
    ] {
        let (frames, diags) = run(&format!("WorldBegin {body} WorldEnd"));
        assert!(frames[0].primitives.is_empty(), "{body}");
        assert_eq!(errors_and_warnings(&diags), messages, "{body}");
    }
}

#[test]
fn error_handler_in_the_scene() {
    // "ignore": the scene's warnings are not shown; errors still are.
    let (_, diags) = run("ErrorHandler \"ignore\" WorldBegin Surface \"plastic\" \"Kdd\" 1 Sides 3 WorldEnd");
    assert_eq!(errors_and_warnings(&diags), ["error: `Sides` must be 1 or 2, not 3"]);
    // "abort": the first error, here the scene's, ends everything.
    let (frames, diags) = run(
        "ErrorHandler \"abort\" WorldBegin Sphere 1 -1 1 360 WorldEnd WorldBegin Surface \"nosuch\" Sides 7 Sphere 1 -1 1 360 WorldEnd",
    );
    assert_eq!(frames.len(), 1);
    assert_eq!(
        errors_and_warnings(&diags),
        ["error: no shader called `nosuch` on the shader search path (searched: . (the current directory), @ (built in)); the object gets the default surface"]
    );
}

#[test]
fn check_mode_makes_missing_files_warnings() {
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let (mut loader, mut frames) = (TestLoader::default(), Vec::new());
    {
        let mut scene = Scene::new(&map, &rep, &mut loader, &mut frames).checking();
        let text = b"MakeTexture \"none.tif\" \"none.tex\" \"periodic\" \"periodic\" \"box\" 1 1\n\
                     WorldBegin Surface \"nosuch\" ReadArchive \"none.rib\" WorldEnd";
        sheen_rib::read_bytes("t.rib", text, &map, &mut scene, &rep);
        scene.finish();
    }
    let diags: Vec<String> = rep.take().iter().map(|d| format!("{}: {}", d.severity, d.message)).collect();
    assert_eq!(
        diags,
        [
            "warning: there is no picture `none.tif` for this `MakeTexture`",
            "warning: no shader called `nosuch` on the shader search path (searched: . (the current directory), @ (built in)); the object gets the default surface",
            "warning: there is no archive file `none.rib` (searched: .)",
        ]
    );
}

#[test]
fn check_mode_looks_for_the_maps_shaders_are_given() {
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let (mut loader, mut frames) = (TestLoader::default(), Vec::new());
    {
        let mut scene = Scene::new(&map, &rep, &mut loader, &mut frames).checking();
        // The shadow pass makes `key.shd` before the beauty pass reads it;
        // `grain.tx` is made by nobody; `Wood` is not a file name.
        let text = b"FrameBegin 1 Display \"key.z\" \"zfile\" \"z\" WorldBegin WorldEnd FrameEnd\n\
                     MakeShadow \"key.z\" \"key.shd\"\n\
                     FrameBegin 2 WorldBegin\n\
                     Surface \"paintedplastic\" \"texturename\" \"key.shd\"\n\
                     Surface \"paintedplastic\" \"texturename\" \"Wood\"\n\
                     Surface \"paintedplastic\" \"texturename\" \"grain.tx\"\n\
                     WorldEnd FrameEnd";
        sheen_rib::read_bytes("t.rib", text, &map, &mut scene, &rep);
        scene.finish();
    }
    let diags: Vec<String> = rep.take().iter().map(|d| render(&map, d)).collect();
    assert_eq!(
        diags,
        ["warning: there is no texture file `grain.tx` for parameter `texturename` of shader `paintedplastic`\n  \
          --> t.rib:6:40\n  |\n6 | Surface \"paintedplastic\" \"texturename\" \"grain.tx\"\n  \
          |                                        ^^^^^^^^^^\n\n"]
    );
}
