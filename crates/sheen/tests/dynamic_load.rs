//! `Procedural "DynamicLoad"` through `sheen render`: plug-ins compiled
//! here with the system C compiler (`cc`, or `$CC`). The spheres plug-in of
//! `examples/c/` renders the bytes its spheres written directly in RIB
//! render; each way a plug-in can fail that Sheen can see is one error at
//! the `Procedural`, and the render goes on.

mod common;

use common::sheen;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sheen-dso-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Compiles C source into the plug-in `dir/<name>.so`.
fn plugin(source: &Path, dir: &Path, name: &str) {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let out = Command::new(cc)
        .arg(source)
        .args(["-std=c99", "-Wall", "-Werror", "-shared", "-fPIC", "-I"])
        .arg(root().join("crates/sheen-ri/include"))
        .arg("-o")
        .arg(dir.join(format!("{name}.so")))
        .output()
        .expect("running the C compiler");
    assert!(out.status.success(), "building {name}.so failed:\n{}", String::from_utf8_lossy(&out.stderr));
}

/// A plug-in from C text written here.
fn plugin_from(text: &str, dir: &Path, name: &str) {
    let source = dir.join(format!("{name}.c"));
    std::fs::write(&source, text).unwrap();
    plugin(&source, dir, name);
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_compiled_procedural_renders_the_bytes_of_its_spheres_written_in_rib() {
    let dir = scratch("spheres");
    plugin(&root().join("examples/c/spheres_procedural.c"), &dir, "spheres_procedural");
    let examples = root().join("examples/c");
    let o = sheen(&dir, &["render", "-q", examples.join("spheres_procedural.rib").to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o), "");
    let o = sheen(&dir, &["render", "-q", examples.join("spheres.rib").to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let loaded = std::fs::read(dir.join("spheres_procedural.tif")).unwrap();
    let direct = std::fs::read(dir.join("spheres.tif")).unwrap();
    assert!(loaded.len() > 64 * 48 * 4, "a 64×48 RGBA image");
    assert!(loaded == direct, "the plug-in's spheres differ from the same spheres in RIB");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A scene with one `Procedural "DynamicLoad"` of `plugin`, seen by the camera.
fn scene_with(plugin: &str, bound: &str) -> String {
    format!(
        "Format 16 16 1\nDisplay \"out.tif\" \"file\" \"rgba\"\nProjection \"orthographic\"\n\
         WorldBegin\nTranslate 0 0 2\nProcedural \"DynamicLoad\" [\"{plugin}\" \"\"] [{bound}]\n\
         Sphere 0.5 -0.5 0.5 360\nWorldEnd\n"
    )
}

/// Renders `rib` in `dir`: the exit status and what was said.
fn render(dir: &Path, rib: &str) -> (Option<i32>, String) {
    std::fs::write(dir.join("s.rib"), rib).unwrap();
    let o = sheen(dir, &["render", "-q", "s.rib"]);
    // The rest of the scene is rendered in any case.
    assert!(dir.join("out.tif").exists(), "{}", stderr(&o));
    let _ = std::fs::remove_file(dir.join("out.tif"));
    (o.status.code(), stderr(&o).replace(&dir.display().to_string(), "DIR"))
}

const PROCEDURAL_LINE: &str = "  |\n6 | Procedural \"DynamicLoad\" [\"{}\" \"\"] [-1 1 -1 1 -1 1]\n";

fn caret_at_args(name: &str) -> String {
    let line = PROCEDURAL_LINE.replace("{}", name);
    let width = name.len() + 7;
    format!("  --> s.rib:6:26\n{line}  |                          {}\n", "^".repeat(width))
}

fn caret_at_request(name: &str) -> String {
    let line = PROCEDURAL_LINE.replace("{}", name);
    format!("  --> s.rib:6:1\n{line}  |{}\n", format!(" {}", "^".repeat(10)))
}

#[test]
fn a_plugin_that_is_not_there_is_one_error_naming_where_it_was_looked_for() {
    let dir = scratch("missing");
    let (code, said) = render(&dir, &scene_with("trees", "-1 1 -1 1 -1 1"));
    assert_eq!(code, Some(1));
    assert_eq!(
        said,
        format!(
            "error: there is no procedural plug-in `trees.so` (searched: .)\n{}\n1 error, 0 warnings\n",
            caret_at_args("trees")
        )
    );
    // A bound the camera cannot see is never loaded: nothing to say.
    let (code, said) = render(&dir, &scene_with("trees", "10 11 10 11 -1 1"));
    assert_eq!((code, said.as_str()), (Some(0), ""));
}

#[test]
fn a_plugin_without_an_entry_point_is_one_error() {
    let dir = scratch("entry");
    plugin_from("#include <ri.h>\nRtPointer ConvertParameters(RtString s) { return s; }\n", &dir, "half");
    let (code, said) = render(&dir, &scene_with("half.so", "-1 1 -1 1 -1 1"));
    assert_eq!(code, Some(1));
    assert_eq!(
        said,
        format!(
            "error: the procedural plug-in `./half.so` has no entry point `Subdivide` (it needs \
             ConvertParameters, Subdivide and Free)\n{}\n1 error, 0 warnings\n",
            caret_at_args("half.so")
        )
    );
}

#[test]
fn a_plugin_calling_what_the_interface_lacks_does_not_load() {
    let dir = scratch("symbol");
    plugin_from(
        "#include <ri.h>\nvoid RiTeapotV(int n, RtToken t[], RtPointer p[]);\n\
         RtPointer ConvertParameters(RtString s) { return s; }\n\
         RtVoid Subdivide(RtPointer d, RtFloat detail) { RiTeapotV(0, 0, 0); }\nRtVoid Free(RtPointer d) {}\n",
        &dir,
        "teapot",
    );
    let (code, said) = render(&dir, &scene_with("teapot", "-1 1 -1 1 -1 1"));
    assert_eq!(code, Some(1));
    assert_eq!(
        said,
        format!(
            "error: cannot load the procedural plug-in `./teapot.so`: undefined symbol: RiTeapotV (the \
             plug-in's `Ri…` calls are resolved against the program that loads it: `sheen`, a program linked \
             with -lsheen_ri, or one linked with libsheen_ri.a and -rdynamic)\n{}\n1 error, 0 warnings\n",
            caret_at_args("teapot")
        )
    );
}

#[test]
fn a_bad_call_from_a_plugin_is_reported_at_its_procedural_and_the_rest_is_kept() {
    let dir = scratch("calls");
    plugin_from(
        "#include <ri.h>\nRtPointer ConvertParameters(RtString s) { return s; }\n\
         RtVoid Subdivide(RtPointer d, RtFloat detail) {\n\
           RtFloat shine = 2;\n\
           RiSphere(0.5f, -0.5f, 0.5f, 360.0f, \"shininess\", &shine, RI_NULL);\n\
           RiAttributeBegin();\n\
           RiWorldBegin();\n\
         }\nRtVoid Free(RtPointer d) {}\n",
        &dir,
        "bad",
    );
    let (code, said) = render(&dir, &scene_with("bad", "-1 1 -1 1 -1 1"));
    assert_eq!(code, Some(1));
    assert_eq!(
        said,
        format!(
            "error: in the procedural `bad`: RiSphere: unknown token `shininess`: declare it with \
             RiDeclare(\"shininess\", \"uniform float\") or inline (\"uniform float shininess\"); the \
             parameter is ignored\n{}\n\
             error: `WorldBegin` inside a world block; ignoring it\n  --> <bad call 3>:1:1\n  |\n\
             1 | WorldBegin\n  | ^^^^^^^^^^\n  |\n  --> s.rib:4:1\n  |\n4 | WorldBegin\n  \
             | ---------- the world block begins here\n\n\
             error: this `AttributeBegin` in the procedural `bad` is never closed by a `AttributeEnd`\n  \
             --> <bad call 2>:1:1\n  |\n1 | AttributeBegin\n  | ^^^^^^^^^^^^^^\n\n\
             3 errors, 0 warnings\n",
            caret_at_request("bad")
        )
    );
}

#[test]
fn a_plugin_that_subdivides_into_itself_without_end_is_stopped() {
    let dir = scratch("deep");
    plugin_from(
        "#include <ri.h>\nRtPointer ConvertParameters(RtString s) { return s; }\n\
         RtVoid Subdivide(RtPointer d, RtFloat detail) {\n\
           RtBound b = {-1, 1, -1, 1, -1, 1};\n\
           RiProcedural(d, b, Subdivide, 0);\n\
         }\nRtVoid Free(RtPointer d) {}\n",
        &dir,
        "deep",
    );
    let (code, said) = render(&dir, &scene_with("deep", "-1 1 -1 1 -1 1"));
    assert_eq!(code, Some(1));
    assert_eq!(
        said,
        format!(
            "error: procedurals are nested more than 40 deep in `deep`; skipping the rest\n{}\n\
             1 error, 0 warnings\n",
            caret_at_request("deep")
        )
    );
}
