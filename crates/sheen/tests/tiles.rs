//! Frames and tiles as tasks: `sheen render --frames`, `--tiles CxR --tile
//! I`, `--crop`, `--resume` and `sheen stitch`. Stitched tiles must be the
//! whole render's files byte for byte, in every format and for every
//! display; bad sets of tiles are refused with one clear error and nothing
//! written.

mod common;

use common::sheen;
use std::path::{Path, PathBuf};
use std::process::Output;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sheen-tiles-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// An odd-sized frame with a wide filter (its reach crosses every tile
/// border), dither on, a scene crop window, ray-traced occlusion and
/// displays in every format: 8-bit TIFF, a float EXR of an output
/// variable, a 16-bit PNG, a depth zfile and a window display.
const SCENE: &str = r#"Format 45 31 1
PixelSamples 2 2
PixelFilter "catmull-rom" 5 5
CropWindow 0.05 0.97 0 0.9
Display "all.tif" "file" "rgba"
Display "+all_N.exr" "openexr" "N"
Display "+all16.png" "png" "rgb" "quantize" [0 65535 0 65535]
Display "+all.z" "zfile" "z"
Display "+all_window.tif" "framebuffer" "rgb"
Projection "perspective" "fov" [40]
Translate 0 -0.3 5
WorldBegin
LightSource "distantlight" 1 "from" [-1 1 -1] "to" [0 0 0]
Attribute "visibility" "trace" [1]
AttributeBegin
Color [0.8 0.5 0.3]
Surface "plastic"
Sphere 1 -1 1 360
AttributeEnd
AttributeBegin
Surface "occlusion_probe"
Translate 0 -1 0
Rotate 90 1 0 0
Disk 0 4 360
AttributeEnd
WorldEnd
"#;

const PROBE: &str =
    "surface occlusion_probe() { normal Nn = normalize(N); Ci = Cs * (1 - occlusion(P, Nn, 16)); Oi = 1; }\n";

const FILES: [&str; 5] = ["all.tif", "all_N.exr", "all16.png", "all.z", "all_window.tif"];

fn scene_dir(name: &str) -> PathBuf {
    let dir = scratch(name);
    std::fs::write(dir.join("s.rib"), format!("Option \"searchpath\" \"shader\" [\".:&\"]\n{SCENE}"))
        .unwrap();
    std::fs::write(dir.join("occlusion_probe.sl"), PROBE).unwrap();
    dir
}

/// The whole render's files, moved into `whole/`.
fn render_whole(dir: &Path) {
    ok(&sheen(dir, &["render", "-q", "s.rib"]));
    std::fs::create_dir_all(dir.join("whole")).unwrap();
    for f in FILES {
        std::fs::rename(dir.join(f), dir.join("whole").join(f)).unwrap();
    }
}

fn assert_same_as_whole(dir: &Path) {
    for f in FILES {
        let (a, b) = (std::fs::read(dir.join(f)).unwrap(), std::fs::read(dir.join("whole").join(f)).unwrap());
        assert!(a == b, "{f} differs from the whole render's");
    }
}

fn tile_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".sheentile"))
        .collect();
    names.sort();
    names
}

#[test]
fn tiles_stitch_into_the_whole_renders_files_byte_for_byte() {
    let dir = scene_dir("tiles");
    render_whole(&dir);
    for i in 0..6 {
        ok(&sheen(&dir, &["render", "-q", "--tiles", "3x2", "--tile", &i.to_string(), "s.rib"]));
    }
    let names = tile_names(&dir);
    assert_eq!(names, (0..6).map(|i| format!("all.tif.tile{i}of6.sheentile")).collect::<Vec<_>>());
    for f in FILES {
        assert!(!dir.join(f).exists(), "a tile task writes no image");
    }
    let mut args = vec!["stitch"];
    args.extend(names.iter().map(String::as_str));
    ok(&sheen(&dir, &args));
    assert_same_as_whole(&dir);
    // -o puts the first display there (format by its extension) and the
    // others beside it.
    std::fs::create_dir_all(dir.join("out")).unwrap();
    args.extend(["-o", "out/frame.tif"]);
    ok(&sheen(&dir, &args));
    let same = |a: &str, b: &str| std::fs::read(dir.join(a)).unwrap() == std::fs::read(dir.join(b)).unwrap();
    assert!(same("out/frame.tif", "whole/all.tif"));
    assert!(same("out/all_N.exr", "whole/all_N.exr"));
}

#[test]
fn crops_of_unequal_sizes_stitch_into_the_whole_picture() {
    let dir = scene_dir("crops");
    // --crop replaces the scene's crop window: the crops make the whole
    // picture, so compare with a render without one.
    let rib = std::fs::read_to_string(dir.join("s.rib")).unwrap().replace("CropWindow 0.05 0.97 0 0.9\n", "");
    std::fs::write(dir.join("s.rib"), rib).unwrap();
    render_whole(&dir);
    for c in [["0", "0.3", "0", "1"], ["0.3", "1", "0", "0.6"], ["0.3", "1", "0.6", "1"]] {
        let mut args = vec!["render", "-q", "--crop"];
        args.extend(c);
        args.push("s.rib");
        ok(&sheen(&dir, &args));
    }
    let names = tile_names(&dir);
    assert_eq!(
        names,
        [
            "all.tif.crop-0-14-0-31.sheentile",
            "all.tif.crop-14-45-0-19.sheentile",
            "all.tif.crop-14-45-19-31.sheentile"
        ]
    );
    let mut args = vec!["stitch"];
    args.extend(names.iter().map(String::as_str));
    ok(&sheen(&dir, &args));
    assert_same_as_whole(&dir);
}

/// Three numbered frames; frame 1 names a shader that does not exist.
const FRAMES: &str = r#"Format 24 16 1
FrameBegin 1
Display "f1.tif" "file" "rgba"
WorldBegin
Surface "nosuchshader"
Translate 0 0 3
Sphere 1 -1 1 360
WorldEnd
FrameEnd
FrameBegin 2
Display "f2.tif" "file" "rgba"
Projection "perspective"
WorldBegin
Translate 0.2 0 3
Sphere 1 -1 1 360
WorldEnd
FrameEnd
FrameBegin 3
Display "f3.tif" "file" "rgba"
Projection "perspective"
WorldBegin
Translate -0.2 0 3
Sphere 1 -1 1 360
WorldEnd
FrameEnd
"#;

#[test]
fn frames_not_chosen_are_read_but_nothing_in_them_is_done() {
    let dir = scratch("frames");
    std::fs::write(dir.join("seq.rib"), FRAMES).unwrap();
    let o = sheen(&dir, &["render", "--frames", "2", "seq.rib"]);
    // Frame 1's missing shader is never looked for.
    assert_eq!(stderr(&o), "");
    ok(&o);
    assert!(dir.join("f2.tif").exists() && !dir.join("f1.tif").exists() && !dir.join("f3.tif").exists());
    let chosen = std::fs::read(dir.join("f2.tif")).unwrap();
    let o = sheen(&dir, &["render", "-q", "seq.rib"]);
    assert_eq!(o.status.code(), Some(1), "frame 1's shader is missing");
    assert_eq!(std::fs::read(dir.join("f2.tif")).unwrap(), chosen, "the same as in a render of every frame");

    let o = sheen(&dir, &["render", "--frames", "3,7-9", "seq.rib"]);
    ok(&o);
    let o = sheen(&dir, &["render", "--frames", "5", "seq.rib"]);
    assert_eq!(
        stderr(&o),
        "error: no frame of seq.rib is numbered 5 (its frames: 1-3)\n\n1 error, 0 warnings\n"
    );
    let o = sheen(&dir, &["render", "--frames", "2,6", "seq.rib"]);
    assert_eq!(stderr(&o), "warning: seq.rib has no frame 6 (its frames: 1-3)\n\n0 errors, 1 warning\n");
    let o = sheen(&dir, &["render", "--frames", "3-1", "seq.rib"]);
    assert_eq!(
        stderr(&o),
        "error: the range `3-1` in --frames runs backwards; write 1-3\n\n1 error, 0 warnings\n"
    );
    let o = sheen(&dir, &["render", "--frames", "two", "seq.rib"]);
    assert_eq!(
        stderr(&o),
        "error: `two` in --frames is not a frame number or a range such as 10-20\n\n1 error, 0 warnings\n"
    );
    std::fs::write(dir.join("one.rib"), "Format 8 8 1\nWorldBegin\nWorldEnd\n").unwrap();
    let o = sheen(&dir, &["render", "--frames", "1", "one.rib"]);
    assert_eq!(
        stderr(&o),
        "error: one.rib has no `FrameBegin`: --frames 1 chooses nothing in it\n\n1 error, 0 warnings\n"
    );
}

#[test]
fn a_finished_task_run_again_with_resume_does_nothing() {
    let dir = scratch("resume");
    std::fs::write(dir.join("seq.rib"), FRAMES).unwrap();
    let run = |args: &[&str]| {
        let mut all = vec!["render"];
        all.extend(args);
        all.push("seq.rib");
        sheen(&dir, &all)
    };
    ok(&run(&["--frames", "2-3", "--resume"]));
    let modified = |f: &str| std::fs::metadata(dir.join(f)).unwrap().modified().unwrap();
    let before = modified("f2.tif");
    let o = run(&["--frames", "2-3", "--resume"]);
    ok(&o);
    assert_eq!(
        stdout(&o),
        "frame 2 is already rendered from this scene; skipping it (--resume)\n\
         frame 3 is already rendered from this scene; skipping it (--resume)\n"
    );
    assert_eq!(modified("f2.tif"), before);
    // A frame whose image is gone is rendered again.
    std::fs::remove_file(dir.join("f3.tif")).unwrap();
    let o = run(&["--frames", "2-3", "--resume"]);
    assert_eq!(stdout(&o), "frame 2 is already rendered from this scene; skipping it (--resume)\n");
    assert!(dir.join("f3.tif").exists());
    // Tiles: done once; a changed scene renders them again.
    ok(&run(&["--frames", "2", "--tiles", "2x1", "--tile", "1", "--resume"]));
    let o = run(&["--frames", "2", "--tiles", "2x1", "--tile", "1", "--resume"]);
    assert_eq!(
        stdout(&o),
        "f2.tif.f2.tile1of2.sheentile is already rendered from this scene; skipping it (--resume)\n"
    );
    std::fs::write(dir.join("seq.rib"), FRAMES.replace("Translate 0.2", "Translate 0.3")).unwrap();
    let o = run(&["--frames", "2", "--tiles", "2x1", "--tile", "1", "--resume"]);
    assert_eq!((stdout(&o).as_str(), stderr(&o).as_str()), ("", ""));
}

fn stitch_fails(dir: &Path, tiles: &[&str], expected: &str) {
    let mut args = vec!["stitch"];
    args.extend(tiles);
    args.extend(["-o", "final.tif"]);
    let o = sheen(dir, &args);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(stderr(&o), format!("error: {expected}\n\n1 error, 0 warnings\n"));
    assert!(!dir.join("final.tif").exists());
    let stray: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.contains("final"))
        .collect();
    assert!(stray.is_empty(), "{stray:?}");
}

#[test]
fn bad_sets_of_tiles_are_refused_and_nothing_is_written() {
    let dir = scratch("bad");
    std::fs::write(dir.join("a.rib"), FRAMES).unwrap();
    for i in 0..4 {
        ok(&sheen(
            &dir,
            &["render", "-q", "--frames", "2", "--tiles", "2x2", "--tile", &i.to_string(), "a.rib"],
        ));
    }
    let t = |i: u32| format!("f2.tif.f2.tile{i}of4.sheentile");
    let (t0, t1, t2, t3) = (t(0), t(1), t(2), t(3));
    stitch_fails(
        &dir,
        &[&t0, &t1, &t3],
        "the tiles do not cover the frame 2: tile 2 of 4 is missing; nothing is written",
    );
    stitch_fails(
        &dir,
        &[&t0],
        "the tiles do not cover the frame 2: tiles 1, 2, 3 of 4 are missing; nothing is written",
    );
    stitch_fails(
        &dir,
        &[&t0, &t1, &t2, &t3, &t1],
        &format!("{t1} and {t1} overlap at pixels x 12..24, y 0..8 (the same tile twice?); give each part of the frame once"),
    );
    // A crop over two tiles.
    ok(&sheen(&dir, &["render", "-q", "--frames", "2", "--crop", "0", "1", "0", "0.5", "a.rib"]));
    stitch_fails(
        &dir,
        &[&t2, &t3, "f2.tif.f2.crop-0-24-0-8.sheentile"],
        &format!("f2.tif.f2.crop-0-24-0-8.sheentile is a tile of --crop and {t2} of a 2x2 grid: different settings"),
    );
    // The same tile of a changed scene.
    std::fs::create_dir_all(dir.join("changed")).unwrap();
    std::fs::write(dir.join("changed/a.rib"), FRAMES.replace("Translate 0.2", "Translate 0.3")).unwrap();
    ok(&sheen(
        &dir.join("changed"),
        &["render", "-q", "--frames", "2", "--tiles", "2x2", "--tile", "3", "a.rib"],
    ));
    let other = format!("changed/{t3}");
    stitch_fails(
        &dir,
        &[&t0, &t1, &t2, &other],
        &format!("{other} and {t0} were rendered from different scenes (a.rib and a.rib, whose contents differ); render all tiles from the same scene"),
    );
    // Another grid of the same scene.
    ok(&sheen(&dir, &["render", "-q", "--frames", "2", "--tiles", "1x2", "--tile", "1", "a.rib"]));
    stitch_fails(
        &dir,
        &[&t0, &t1, "f2.tif.f2.tile1of2.sheentile"],
        &format!(
            "f2.tif.f2.tile1of2.sheentile is a tile of a 1x2 grid and {t0} of a 2x2 grid: different settings"
        ),
    );
    // Tiles of two frames cannot make one image.
    ok(&sheen(&dir, &["render", "-q", "--frames", "3", "--tiles", "2x2", "--tile", "0", "a.rib"]));
    stitch_fails(
        &dir,
        &[&t0, "f3.tif.f3.tile0of4.sheentile"],
        "the tiles are of 2 frames; -o names one image, so give the tiles of one frame (or leave out -o to write each frame's images under their own names)",
    );
    // Not a tile, or a tile cut short.
    std::fs::write(dir.join("junk.sheentile"), "hello").unwrap();
    stitch_fails(&dir, &["junk.sheentile"], "junk.sheentile is not a Sheen tile (written by `sheen render --tile` or `--crop`); nothing is written");
    let whole = std::fs::read(dir.join(&t0)).unwrap();
    std::fs::write(dir.join("cut.sheentile"), &whole[..whole.len() - 10]).unwrap();
    stitch_fails(
        &dir,
        &["cut.sheentile"],
        "the tile cut.sheentile is cut short or damaged; render it again; nothing is written",
    );
    // Finally the good set works.
    let o = sheen(&dir, &["stitch", &t0, &t1, &t2, &t3, "-o", "final.tif"]);
    ok(&o);
    assert!(dir.join("final.tif").exists());
}

#[test]
fn bad_tile_options_are_one_error_each() {
    let dir = scratch("options");
    std::fs::write(dir.join("a.rib"), FRAMES).unwrap();
    let err = |args: &[&str], expected: &str| {
        let mut all = vec!["render"];
        all.extend(args);
        all.push("a.rib");
        let o = sheen(&dir, &all);
        assert_eq!(o.status.code(), Some(1));
        assert_eq!(stderr(&o), format!("error: {expected}\n\n1 error, 0 warnings\n"));
    };
    err(
        &["--tiles", "4x4", "--tile", "16"],
        "--tile 16 is not one of the 16 tiles of 4x4 (they are numbered 0 to 15)",
    );
    err(&["--tiles", "4", "--tile", "1"], "--tiles takes COLUMNSxROWS, such as 4x4, not `4`");
    err(
        &["--crop", "0.5", "0.2", "0", "1"],
        "--crop 0.5 0.2 0 1: give X0 < X1 and Y0 < Y1, fractions of the frame from 0 to 1",
    );
    // More columns than the frame has pixels.
    err(
        &["--frames", "2", "--tiles", "32x1", "--tile", "0"],
        "tile 0 of 32x1 holds no pixel of frame 2 (24×16 pixels); use fewer tiles or a wider crop",
    );
}

/// A scene whose sphere, seen by both tiles of a 2x1 grid, comes from an
/// archive and is shaded by a shader of its own that looks up a texture.
fn scene_with_files(dir: &Path) {
    std::fs::create_dir_all(dir.join("shaders")).unwrap();
    std::fs::write(
        dir.join("t.rib"),
        "Option \"searchpath\" \"shader\" [\"shaders:&\"]\nFormat 24 12 1\nDisplay \"t.tif\" \"file\" \"rgba\"\n\
         Projection \"perspective\" \"fov\" [40]\nWorldBegin\nTranslate 0 0 4\nReadArchive \"part.rib\"\nWorldEnd\n",
    )
    .unwrap();
    std::fs::write(dir.join("part.rib"), "Surface \"painted\"\nSphere 1 -1 1 360\n").unwrap();
    std::fs::write(
        dir.join("shaders/painted.sl"),
        "surface painted() { Ci = color texture(\"t.tex\"); Oi = 1; }\n",
    )
    .unwrap();
    // Two pictures to make the texture from.
    for (name, colour) in [("red", "1 0 0"), ("blue", "0 0 1")] {
        std::fs::write(
            dir.join(format!("{name}.rib")),
            format!("Format 8 8 1\nDisplay \"{name}.tif\" \"file\" \"rgb\"\nImager \"background\" \"color background\" [{colour}]\nWorldBegin\nWorldEnd\n"),
        )
        .unwrap();
        ok(&sheen(dir, &["render", "-q", &format!("{name}.rib")]));
    }
    ok(&sheen(dir, &["txmake", "red.tif", "t.tex"]));
}

#[test]
fn tiles_record_their_archives_shaders_and_textures_and_stitch_refuses_a_changed_one() {
    let dir = scratch("inputs");
    scene_with_files(&dir);
    let tile = |i: &str| {
        let o = sheen(&dir, &["render", "--resume", "--tiles", "2x1", "--tile", i, "t.rib"]);
        ok(&o);
        stdout(&o)
    };
    let (t0, t1) = ("t.tif.tile0of2.sheentile", "t.tif.tile1of2.sheentile");
    tile("0");
    tile("1");
    ok(&sheen(&dir, &["stitch", t0, t1, "-o", "first.tif"]));
    let d = dir.display();
    let refused = |what: &str| {
        format!(
            "{t1} and {t0} were rendered from different files: {what}; render all tiles from the same files"
        )
    };
    // A changed shader: tile 1 is rendered again, and no longer joins tile 0.
    let shader = dir.join("shaders/painted.sl");
    let original = std::fs::read_to_string(&shader).unwrap();
    std::fs::write(&shader, original.replace("Ci = ", "Ci = 0.5 * ")).unwrap();
    assert_eq!(tile("1"), "", "a changed shader is not already rendered");
    stitch_fails(
        &dir,
        &[t0, t1],
        &refused(&format!("{d}/shaders/painted.sl differs between them (its contents changed)")),
    );
    // Put back, tile 1 is rendered again and joins as before.
    std::fs::write(&shader, &original).unwrap();
    assert_eq!(tile("1"), "");
    ok(&sheen(&dir, &["stitch", t0, t1, "-o", "again.tif"]));
    assert!(std::fs::read(dir.join("again.tif")).unwrap() == std::fs::read(dir.join("first.tif")).unwrap());
    assert_eq!(tile("1"), format!("{t1} is already rendered from this scene; skipping it (--resume)\n"));
    // A changed archive.
    std::fs::write(dir.join("part.rib"), "Surface \"painted\"\nSphere 0.9 -1 1 360\n").unwrap();
    assert_eq!(tile("1"), "");
    stitch_fails(
        &dir,
        &[t0, t1],
        &refused(&format!("{d}/part.rib differs between them (its contents changed)")),
    );
    std::fs::write(dir.join("part.rib"), "Surface \"painted\"\nSphere 1 -1 1 360\n").unwrap();
    tile("1");
    // A texture made again from another picture: found out by --resume
    // and by stitch, though the scene's text is the same.
    ok(&sheen(&dir, &["txmake", "blue.tif", "t.tex"]));
    assert_eq!(tile("1"), "", "a changed texture is not already rendered");
    stitch_fails(
        &dir,
        &[t0, t1],
        &refused("the texture \"t.tex\" differs between them (its contents changed)"),
    );
    // And one gone.
    std::fs::remove_file(dir.join("t.tex")).unwrap();
    let o = sheen(&dir, &["render", "-q", "--resume", "--tiles", "2x1", "--tile", "1", "t.rib"]);
    assert!(!stderr(&o).contains("skipping"), "{}", stderr(&o));
    stitch_fails(
        &dir,
        &[t0, t1],
        &refused("the texture \"t.tex\" was found for one and missing for the other"),
    );
}
