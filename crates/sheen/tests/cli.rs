//! The command line as a user meets it: exact messages for bad input, exit
//! status 0 only without errors, and images that are either complete or
//! absent.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sheen-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn sheen(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sheen"))
        .args(args)
        .current_dir(dir)
        .env_remove("SHEEN_SHADERS")
        .env("SHEEN_SHADER_CACHE", dir.join("shader-cache"))
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const SCENE: &str = "Format 32 32 1\nDisplay \"out.png\" \"png\" \"rgba\"\nProjection \"perspective\"\nWorldBegin\nTranslate 0 0 3\nSphere 1 -1 1 360\nWorldEnd\n";

#[test]
fn a_missing_rib_file_is_one_error() {
    let dir = scratch("missing");
    let o = sheen(&dir, &["render", "nothere.rib"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: cannot read `nothere.rib`: No such file or directory (os error 2)\n\n1 error, 0 warnings\n"
    );
}

#[test]
fn a_rib_syntax_error_points_at_the_place() {
    let dir = scratch("syntax");
    std::fs::write(
        dir.join("s.rib"),
        "Format 32 32 1\nWorldBegin\nSphere 1 -1 1 [360\nSurfce \"plastic\"\nWorldEnd\n",
    )
    .unwrap();
    let o = sheen(&dir, &["render", "s.rib"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: this array is not closed before `Surfce`
  --> s.rib:3:15
  |
3 | Sphere 1 -1 1 [360
  |               ^ array starts here

warning: unknown request `Surfce`; skipping it
  --> s.rib:4:1
  |
4 | Surfce \"plastic\"
  | ^^^^^^
  |
  = did you mean `Surface`?

1 error, 1 warning
"
    );
}

#[test]
fn a_shader_that_does_not_compile_leaves_the_default_surface_and_fails() {
    let dir = scratch("shader");
    std::fs::create_dir_all(dir.join("sh")).unwrap();
    std::fs::write(
        dir.join("sh/broken.sl"),
        "surface broken(float Kd = 1;)\n{\n    Ci = Kd * diffuse(N)\n    Oi = Os;\n}\n",
    )
    .unwrap();
    let scene = SCENE.replace("WorldBegin\n", "WorldBegin\nSurface \"broken\"\n");
    std::fs::write(dir.join("s.rib"), format!("Option \"searchpath\" \"shader\" [\"sh:&\"]\n{scene}"))
        .unwrap();
    let o = sheen(&dir, &["render", "s.rib"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: expected `;` at the end of this statement
  --> sh/broken.sl:3:25
  |
3 |     Ci = Kd * diffuse(N)
  |                         ^

error: shader `broken` from `sh/broken.sl` has errors; the object gets the default surface
  --> s.rib:6:9
  |
6 | Surface \"broken\"
  |         ^^^^^^^^

2 errors, 0 warnings
"
    );
    // The sphere is still there, in the default surface.
    assert!(dir.join("out.png").is_file());
}

#[test]
fn standard_input_renders_and_a_clean_render_says_nothing() {
    let dir = scratch("stdin");
    let mut child = Command::new(env!("CARGO_BIN_EXE_sheen"))
        .args(["render", "-"])
        .current_dir(&dir)
        .env("SHEEN_SHADER_CACHE", "off")
        .stdin(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    child.stdin.take().unwrap().write_all(SCENE.as_bytes()).unwrap();
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(stderr(&o), "");
    let bytes = std::fs::read(dir.join("out.png")).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn a_display_that_cannot_be_written_leaves_no_file_behind() {
    let dir = scratch("unwritable");
    let scene = SCENE.replace("out.png", "no/such/dir/out.png");
    std::fs::write(dir.join("s.rib"), scene).unwrap();
    let o = sheen(&dir, &["render", "s.rib"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).starts_with("error: cannot write the image no/such/dir/out.png:"), "{}", stderr(&o));
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left, vec![std::ffi::OsString::from("s.rib")]);
}

#[test]
fn tiff_output_is_a_tiff_of_the_right_size() {
    let dir = scratch("tiff");
    std::fs::write(dir.join("s.rib"), SCENE.replace("\"out.png\" \"png\"", "\"out.tif\" \"file\"")).unwrap();
    let o = sheen(&dir, &["render", "s.rib"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mut dec = tiff::decoder::Decoder::new(std::fs::File::open(dir.join("out.tif")).unwrap()).unwrap();
    assert_eq!(dec.dimensions().unwrap(), (32, 32));
    assert_eq!(dec.colortype().unwrap(), tiff::ColorType::RGBA(8));
    let _ = std::fs::remove_dir_all(&dir);
}

/// RGBA TIFFs mark their alpha associated (ExtraSamples = 1: colour
/// premultiplied, as RenderMan renderers write it) at 8 and 16 bits and in
/// floats, read back by the decoder; RGB has no extra sample to mark.
#[test]
fn rgba_tiffs_say_their_alpha_is_associated() {
    let dir = scratch("tiff-alpha");
    let cases = [
        ("", "rgba", tiff::ColorType::RGBA(8)),
        ("Quantize \"rgba\" 65535 0 65535 0.5\n", "rgba", tiff::ColorType::RGBA(16)),
        ("Quantize \"rgba\" 0 0 0 0\n", "rgba", tiff::ColorType::RGBA(32)),
        ("", "rgb", tiff::ColorType::RGB(8)),
    ];
    for (quantize, mode, colortype) in cases {
        let scene = SCENE
            .replace("\"out.png\" \"png\" \"rgba\"", &format!("\"out.tif\" \"file\" \"{mode}\"\n{quantize}"));
        std::fs::write(dir.join("s.rib"), scene).unwrap();
        let o = sheen(&dir, &["render", "s.rib"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let mut dec = tiff::decoder::Decoder::new(std::fs::File::open(dir.join("out.tif")).unwrap()).unwrap();
        assert_eq!(dec.colortype().unwrap(), colortype, "{quantize}{mode}");
        let extra = dec.find_tag(tiff::tags::Tag::ExtraSamples).unwrap().map(|v| v.into_u16_vec().unwrap());
        let expected = if mode == "rgba" { Some(vec![1u16]) } else { None };
        assert_eq!(extra, expected, "{quantize}{mode}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn check_reports_every_problem_and_renders_nothing() {
    let dir = scratch("check");
    std::fs::write(dir.join("ok.sl"), "surface ok() { Ci = Cs; }\n").unwrap();
    std::fs::write(dir.join("bad.sl"), "surface bad() { Ci = Cz; }\n").unwrap();
    let o = sheen(&dir, &["check", "ok.sl"]);
    assert_eq!((o.status.code(), stderr(&o).as_str()), (Some(0), "0 errors, 0 warnings\n"));
    let o = sheen(&dir, &["check", "ok.sl", "bad.sl"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: `Cz` is not declared
  --> bad.sl:1:22
  |
1 | surface bad() { Ci = Cz; }
  |                      ^^
  |
  = did you mean `Ci` or `Cs`?

1 error, 0 warnings
"
    );
    std::fs::write(dir.join("s.rib"), SCENE).unwrap();
    let o = sheen(&dir, &["check", "s.rib"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!dir.join("out.png").exists());
}

/// A file of geometry with no world block — an archive, meant for
/// `ReadArchive` — is checked as if read inside a world block, with one
/// note that says so; a scene that merely lost its `WorldBegin` is not.
#[test]
fn check_reads_an_archive_as_if_inside_a_world_block() {
    let dir = scratch("archive");
    std::fs::write(
        dir.join("a.rib"),
        "AttributeBegin\nColor 1 0 0\nSphere 1 -1 1 360\nAttributeEnd\nSides 3\n",
    )
    .unwrap();
    let o = sheen(&dir, &["check", "a.rib"]);
    assert_eq!(
        stderr(&o),
        "note: this file has no world block: checked as an archive, as if `ReadArchive` read it inside one
  --> a.rib:1:1
  |
1 | AttributeBegin
  | ^

error: `Sides` must be 1 or 2, not 3
  --> a.rib:5:7
  |
5 | Sides 3
  |       ^

1 error, 0 warnings
"
    );
    assert_eq!(o.status.code(), Some(1));
    // A .rib whose first word is a misspelt request is still read as RIB.
    std::fs::write(dir.join("typo.rib"), "Sphre 1 -1 1 360\n").unwrap();
    let o = sheen(&dir, &["check", "typo.rib"]);
    assert!(stderr(&o).starts_with("warning: unknown request `Sphre`; skipping it\n"), "{}", stderr(&o));
    std::fs::write(dir.join("lost.rib"), "Format 8 8 1\nSphere 1 -1 1 360\nWorldEnd\n").unwrap();

    let o = sheen(&dir, &["check", "lost.rib"]);
    assert!(
        stderr(&o).starts_with("error: `Sphere` outside a world block is ignored\n  --> lost.rib:2:1\n"),
        "{}",
        stderr(&o)
    );
    assert_eq!(o.status.code(), Some(1));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn macros_given_with_d_are_defined_before_the_file() {
    let dir = scratch("defines");
    std::fs::write(dir.join("d.sl"), "surface d(float k = FREQ) {\n#ifdef BRIGHT\n    Ci = k;\n#endif\n}\n")
        .unwrap();
    let o = sheen(&dir, &["check", "d.sl"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).starts_with("error: `FREQ` is not declared"), "{}", stderr(&o));
    let o = sheen(&dir, &["info", "-D", "FREQ=2.5", "-DBRIGHT", "d.sl"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = sheen(&dir, &["compile", "-D", "FREQ=2.5", "-D", "BRIGHT", "d.sl", "--emit", "ir"]);
    let ir = String::from_utf8_lossy(&o.stdout);
    assert!(ir.contains("Float(2.5)") && ir.contains("Ci = k;"), "{ir}");
}

#[test]
fn one_message_at_many_places_is_shown_twenty_times_and_counted_every_time() {
    let dir = scratch("repeats");
    std::fs::write(dir.join("s.rib"), format!("WorldBegin\n{}WorldEnd\n", "AttributeEnd\n".repeat(30)))
        .unwrap();
    let o = sheen(&dir, &["check", "s.rib"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(err.matches("error: `AttributeEnd` without a matching `AttributeBegin`").count(), 20);
    assert!(err.contains("--> s.rib:21:1") && !err.contains("--> s.rib:22:1"), "{err}");
    assert!(
        err.ends_with(
            "note: the error \"`AttributeEnd` without a matching `AttributeBegin`; ignoring it\" comes up at \
             more than 20 places; the rest are counted in the total but not shown\n\n30 errors, 0 warnings\n"
        ),
        "{err}"
    );
}

#[test]
fn info_describes_a_standard_shader() {
    let dir = scratch("info");
    let o = sheen(&dir, &["info", "spotlight"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        r#"light "spotlight"
    uniform float intensity = 1
    uniform color lightcolor = 1
    uniform point from = point "shader" (0, 0, 0)
    uniform point to = point "shader" (0, 0, 1)
    uniform float coneangle = radians(30)
    uniform float conedeltaangle = radians(5)
    uniform float beamdistribution = 2
"#
    );
    let o = sheen(&dir, &["info", "nosuchshader"]);
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn compile_emits_ir_under_its_source_lines() {
    let dir = scratch("emit");
    std::fs::write(dir.join("flat.sl"), "surface flat(float k = 2;)\n{\n    Ci = k * Cs;\n}\n").unwrap();
    let o = sheen(&dir, &["compile", "flat.sl", "--emit", "ir"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.starts_with("; sheen-ir 1\n"), "{text}");
    let body: Vec<&str> = text.lines().skip_while(|l| !l.starts_with("; flat.sl")).collect();
    assert_eq!(
        body,
        [
            "; flat.sl:1: surface flat(float k = 2;)",
            "@0: param-default 0 skip @2",
            "@1: %0:k = copy %1",
            "; flat.sl:3: Ci = k * Cs;",
            "@2: %4 = mul %0:k %3:Cs",
            "@3: %2:Ci = copy %4",
        ]
    );
}

#[test]
fn info_speaks_json() {
    let dir = scratch("json");
    let o = sheen(&dir, &["info", "matte", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        r#"{
  "type": "surface",
  "name": "matte",
  "parameters": [
    {"name": "Ka", "type": "float", "array": null, "storage": "uniform", "output": false, "default": "1", "value": [1]},
    {"name": "Kd", "type": "float", "array": null, "storage": "uniform", "output": false, "default": "1", "value": [1]}
  ]
}
"#
    );
}

#[test]
fn compiled_shaders_are_kept_between_renders() {
    let dir = scratch("cache");
    std::fs::create_dir_all(dir.join("sh")).unwrap();
    std::fs::write(
        dir.join("sh/warm.sl"),
        "surface warm() { float unused = 1; Ci = Cs * color(1, 0.5, 0); }\n",
    )
    .unwrap();
    let scene = SCENE.replace("WorldBegin\n", "WorldBegin\nSurface \"warm\"\n");
    std::fs::write(dir.join("s.rib"), format!("Option \"searchpath\" \"shader\" [\"sh:&\"]\n{scene}"))
        .unwrap();
    let first = sheen(&dir, &["render", "s.rib"]);
    let image = std::fs::read(dir.join("out.png")).unwrap();
    let cached: Vec<_> = std::fs::read_dir(dir.join("shader-cache")).unwrap().collect();
    assert_eq!(cached.len(), 1, "one compiled shader on disk");
    let second = sheen(&dir, &["render", "s.rib"]);
    // The same picture, and the same warning, from the cached program.
    assert_eq!(std::fs::read(dir.join("out.png")).unwrap(), image);
    assert_eq!(stderr(&second), stderr(&first));
    assert!(
        stderr(&first).contains("the variable `unused` is declared but never used"),
        "{}",
        stderr(&first)
    );
    // An edited shader is compiled again.
    std::fs::write(dir.join("sh/warm.sl"), "surface warm() { Ci = Cs; }\n").unwrap();
    let third = sheen(&dir, &["render", "s.rib"]);
    assert_eq!(stderr(&third), "");
    assert_eq!(std::fs::read_dir(dir.join("shader-cache")).unwrap().count(), 2);
}

#[test]
fn a_display_named_for_a_directory_or_nothing_says_so_and_writes_nothing() {
    let dir = scratch("display-dir");
    for (name, why) in [
        (".", "that is a directory; give the display the name of a file"),
        ("", "the display gives no file name"),
    ] {
        std::fs::write(dir.join("s.rib"), SCENE.replace("out.png", name)).unwrap();
        let o = sheen(&dir, &["render", "s.rib"]);
        assert_eq!(o.status.code(), Some(1));
        let expected = format!(
            "error: cannot write the image {name}: {why}\n  --> s.rib:2:1\n  |\n2 | Display \"{name}\" \"png\" \"rgba\"\n  | ^^^^^^^\n\n1 error, 0 warnings\n"
        );
        assert_eq!(stderr(&o), expected);
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left, vec![std::ffi::OsString::from("s.rib")], "{name:?}");
    }
}

/// A `framebuffer` (or `it`) display has no window here. Beside a file
/// display of the same name — Aqsis's examples all say `Display "x.tif"
/// "file"` then `Display "+x.tif" "framebuffer"` — it writes nothing (the
/// TIFF stays a TIFF); alone it writes the file its name says, in the
/// format its extension names, or a PNG when the name names none.
#[test]
fn a_window_display_never_writes_over_a_file_display() {
    let dir = scratch("window");
    let world = "Format 16 16 1\nWorldBegin\nTranslate 0 0 3\nSphere 1 -1 1 360\nWorldEnd\n";
    std::fs::write(
        dir.join("both.rib"),
        format!("Display \"x.tif\" \"file\" \"rgba\"\nDisplay \"+x.tif\" \"framebuffer\" \"rgb\"\n{world}"),
    )
    .unwrap();
    let o = sheen(&dir, &["render", "both.rib"]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(stderr(&o), "");
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        "no window can open here: the `framebuffer` display of x.tif is not written (another display of the \
         frame writes that file)\n"
    );
    assert_eq!(&std::fs::read(dir.join("x.tif")).unwrap()[..2], b"II", "x.tif is a TIFF");
    std::fs::write(dir.join("alone.rib"), format!("Display \"y.tif\" \"it\" \"rgb\"\n{world}")).unwrap();
    let o = sheen(&dir, &["render", "alone.rib"]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        "no window can open here: the `it` display is written to y.tif\n"
    );
    let mut dec = tiff::decoder::Decoder::new(std::fs::File::open(dir.join("y.tif")).unwrap()).unwrap();
    assert_eq!(dec.colortype().unwrap(), tiff::ColorType::RGB(8), "y.tif is a TIFF");
    std::fs::write(dir.join("bare.rib"), format!("Display \"+bike\" \"framebuffer\" \"rgb\"\n{world}"))
        .unwrap();
    let o = sheen(&dir, &["render", "bare.rib"]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        "no window can open here: the `framebuffer` display is written to bike.png\n"
    );
    assert_eq!(&std::fs::read(dir.join("bike.png")).unwrap()[1..4], b"PNG");
    assert!(!dir.join("bike").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A header holds functions, not a shader: `sheen check` finds its mistakes
/// but does not ask it for a shader, while a `.sl` file of functions alone
/// is still told it defines none (a renderer could not use it).
#[test]
fn a_header_is_checked_without_asking_for_a_shader() {
    let dir = scratch("header");
    let functions = "float twice(float x) { return 2 * x; }\n";
    std::fs::write(dir.join("lib.h"), functions).unwrap();
    std::fs::write(dir.join("lib.sl"), functions).unwrap();
    std::fs::write(dir.join("bad.h"), "float twice(float x) { return 2 * y; }\n").unwrap();
    let o = sheen(&dir, &["check", "lib.h"]);
    assert_eq!((o.status.code(), stderr(&o).as_str()), (Some(0), "0 errors, 0 warnings\n"));
    let o = sheen(&dir, &["check", "lib.sl"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).starts_with("error: this file defines no shader"), "{}", stderr(&o));
    let o = sheen(&dir, &["check", "bad.h"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: `y` is not declared\n  --> bad.h:1:35\n  |\n1 | float twice(float x) { return 2 * y; }\n  |                                   ^\n\n1 error, 0 warnings\n"
    );
}

/// A fragment (no world block) names lights and objects that the file
/// reading it declares; so may an archive that cannot be found. `sheen
/// check` warns about such a handle; in a complete scene that reads every
/// archive, an unknown handle stays an error.
#[test]
fn check_warns_of_handles_a_fragment_or_a_missing_archive_may_declare() {
    let dir = scratch("handles");
    std::fs::write(dir.join("lights.rib"), "Illuminate 1 1\n").unwrap();
    let o = sheen(&dir, &["check", "lights.rib"]);
    assert_eq!(
        stderr(&o),
        "warning: there is no light with handle `1`; ignoring it
  --> lights.rib:1:12
  |
1 | Illuminate 1 1
  |            ^
  |
  = this file has no world block: the file that reads it may declare it

0 errors, 1 warning
"
    );
    assert_eq!(o.status.code(), Some(0));
    let scene = "ReadArchive \"objects.rib\"\nWorldBegin\nObjectInstance 1\nWorldEnd\n";
    std::fs::write(dir.join("scene.rib"), scene).unwrap();
    let o = sheen(&dir, &["check", "scene.rib"]);
    assert!(
        stderr(&o).ends_with(
            "warning: there is no object with handle `1`; ignoring it
  --> scene.rib:3:16
  |
3 | ObjectInstance 1
  |                ^
  |
  = the archive `objects.rib`, not found, may declare it

0 errors, 2 warnings
"
        ),
        "{}",
        stderr(&o)
    );
    assert_eq!(o.status.code(), Some(0));
    std::fs::write(
        dir.join("typo.rib"),
        "WorldBegin\nObjectBegin 1\nObjectEnd\nObjectInstance 2\nWorldEnd\n",
    )
    .unwrap();
    let o = sheen(&dir, &["check", "typo.rib"]);
    assert_eq!(
        stderr(&o),
        "error: there is no object with handle `2`
  --> typo.rib:4:16
  |
4 | ObjectInstance 2
  |                ^

1 error, 0 warnings
"
    );
    assert_eq!(o.status.code(), Some(1));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_scenes_own_shader_beside_it_wins_over_the_standard_one() {
    // The default shader path is `.:@`, as Aqsis's: a `plastic.sl` in the
    // directory the render runs in is the one used, and `sheen info`
    // describes it.
    let dir = scratch("own-shader");
    std::fs::write(
        dir.join("plastic.sl"),
        "surface plastic(float mine = 1) { Ci = color(1, 0, 0); Oi = 1; }\n",
    )
    .unwrap();
    std::fs::write(dir.join("s.rib"), SCENE.replace("WorldBegin\n", "WorldBegin\nSurface \"plastic\"\n"))
        .unwrap();
    let o = sheen(&dir, &["render", "s.rib"]);
    assert_eq!(stderr(&o), "");
    let file = std::io::BufReader::new(std::fs::File::open(dir.join("out.png")).unwrap());
    let mut reader = png::Decoder::new(file).read_info().unwrap();
    let mut rgba = vec![0; reader.output_buffer_size().unwrap()];
    reader.next_frame(&mut rgba).unwrap();
    let centre = (16 * 32 + 16) * 4;
    assert_eq!(rgba[centre..centre + 4], [255, 0, 0, 255]);
    let info = sheen(&dir, &["info", "plastic"]);
    assert!(
        String::from_utf8_lossy(&info.stdout).contains("mine"),
        "{}",
        String::from_utf8_lossy(&info.stdout)
    );
}
