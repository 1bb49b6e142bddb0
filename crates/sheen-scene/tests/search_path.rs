//! Finding shaders on disk: `&`, `@`, the `SHEEN_SHADERS` directories, and
//! compiling each file once.

use sheen_diag::{CollectingReporter, FileId, SourceMap};
use sheen_scene::{expand_search_path, FileShaderLoader, LoadError, Scene, ShaderLoader, ShaderSource};
use std::path::{Path, PathBuf};

/// A fresh directory under the system temp dir, with `files` written in it.
fn temp_dir(test: &str, files: &[&str]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sheen-scene-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for f in files {
        let path = dir.join(f);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(
            &path,
            format!("surface {}() {{ Ci = Cs; }}\n", path.file_stem().unwrap().to_str().unwrap()),
        )
        .unwrap();
    }
    dir
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

#[test]
fn search_order_and_resolution() {
    let dir = temp_dir("resolve", &["a/wood.sl", "a/plastic.sl", "b/marble.sl"]);
    let (a, b) = (s(&dir.join("a")), s(&dir.join("b")));
    let loader = FileShaderLoader::new(vec![b.clone()]);
    let file = |name: &str, path: &str| match loader.resolve(name, path) {
        Ok(ShaderSource::File(p)) => p.strip_prefix(&dir).unwrap().display().to_string(),
        Ok(ShaderSource::Standard { name, text }) => {
            assert!(text.contains(&format!(" {name}(")));
            format!("@{name}")
        }
        Err(e) => format!("{e:?}"),
    };
    // `@` is the SHEEN_SHADERS directories, then the built-in library.
    assert_eq!(file("plastic", "@"), "@plastic");
    assert_eq!(file("marble", "@"), "b/marble.sl");
    let b_plastic = temp_dir("resolve-b", &["plastic.sl"]);
    let site = FileShaderLoader::new(vec![s(&b_plastic)]);
    assert!(
        matches!(site.resolve("plastic", "@"), Ok(ShaderSource::File(p)) if p == b_plastic.join("plastic.sl"))
    );
    std::fs::remove_dir_all(&b_plastic).unwrap();
    // Earlier entries win, so a directory before `@` overrides a standard shader.
    let first_a = expand_search_path(&format!("{a}:&"), "@");
    assert_eq!(first_a, format!("{a}:@"));
    assert_eq!(file("plastic", &first_a), "a/plastic.sl");
    assert_eq!(file("plastic", &format!("@;{a}")), "@plastic");
    assert_eq!(file("wood", &first_a), "a/wood.sl");
    // Without `@` the built-in library is still searched, last.
    assert_eq!(file("matte", &a), "@matte");
    assert_eq!(file("wood.sl", &a), "a/wood.sl");
    assert_eq!(loader.search_order(&first_a), [a.clone(), b.clone(), "@".into()]);
    assert_eq!(loader.search_order(&format!("@;{a}")), [b.clone(), "@".into(), a.clone()]);
    assert_eq!(loader.search_order(&a), [a.clone(), b.clone(), "@".into()]);
    match loader.resolve("wod", &a) {
        Err(LoadError::NotFound { searched, available }) => {
            assert_eq!(searched, [a.clone(), b.clone(), "@".into()]);
            assert_eq!(sheen_rib::closest_name("wod", available.iter().map(String::as_str)), Some("wood"));
        }
        other => panic!("{other:?}"),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn each_file_is_compiled_once() {
    let dir = temp_dir("once", &["a/wood.sl"]);
    let a = s(&dir.join("a"));
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut loader = FileShaderLoader::new(vec![]);
    let first = loader.load("wood", &a, &map, &rep);
    let wood = map.get(FileId(0)).unwrap();
    assert_eq!(wood.name, s(&dir.join("a/wood.sl")));
    assert_eq!(wood.text, "surface wood() { Ci = Cs; }\n");
    let again = loader.load("wood", &a, &map, &rep);
    assert_eq!(first.is_ok(), again.is_ok());
    assert!(map.get(FileId(1)).is_none(), "loaded twice");
    let _ = loader.load("plastic", "@", &map, &rep);
    let plastic = map.get(FileId(1)).unwrap();
    assert_eq!(plastic.name, "@/plastic.sl");
    assert_eq!(plastic.text, sheen_scene::stdlib::standard_shader("plastic").unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_missing_shader_names_the_directories_searched() {
    let dir = temp_dir("missing", &["a/wood.sl"]);
    let a = s(&dir.join("a"));
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut loader = FileShaderLoader::new(vec![]);
    let mut frames = Vec::new();
    let text = format!("Option \"searchpath\" \"shader\" \"{a}\"\nWorldBegin\nSurface \"wod\"\nWorldEnd\n");
    {
        let mut scene = Scene::new(&map, &rep, &mut loader, &mut frames);
        sheen_rib::read_bytes("t.rib", text.as_bytes(), &map, &mut scene, &rep);
        scene.finish();
    }
    let d = rep.take();
    assert_eq!(d.len(), 1);
    assert_eq!(
        sheen_diag::render(&map, &d[0]),
        format!(
            "error: no shader called `wod` on the shader search path (searched: {a}, @ (built in)); the object gets the default surface\n  \
             --> t.rib:3:9\n  |\n3 | Surface \"wod\"\n  |         ^^^^^\n  |\n  = did you mean `wood`?\n\n"
        )
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_standard_shaders_compile_and_broken_files_are_reported() {
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut loader = FileShaderLoader::new(vec![]);
    for (name, _) in sheen_scene::stdlib::STANDARD_SHADERS {
        let program = loader.load(name, "@", &map, &rep).unwrap_or_else(|e| panic!("{name}: {e:?}"));
        assert_eq!(program.name, *name);
    }
    assert!(rep.take().is_empty());
    let plastic = loader.load("plastic", "@", &map, &rep).unwrap();
    let params: Vec<String> = plastic.params.iter().map(|p| format!("{} {}", p.ty, p.name)).collect();
    assert_eq!(params, ["float Ka", "float Kd", "float Ks", "float roughness", "color specularcolor"]);

    let dir = temp_dir("broken", &[]);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("oops.sl"), "surface oops() { Ci = ; }\n").unwrap();
    let d = s(&dir);
    match loader.load("oops", &d, &map, &rep) {
        Err(LoadError::Failed { path }) => assert_eq!(path, s(&dir.join("oops.sl"))),
        other => panic!("{other:?}"),
    }
    let diags = rep.take();
    assert!(!diags.is_empty() && diags.iter().all(|x| x.is_error()));
    // Remembered: not compiled (nor reported) again.
    assert!(loader.load("oops", &d, &map, &rep).is_err());
    assert!(rep.take().is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn includes_are_found_beside_the_shader_then_along_the_search_path() {
    let dir = std::env::temp_dir().join(format!("sheen-scene-includes-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for sub in ["shaders", "lib"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
    }
    std::fs::write(dir.join("shaders/local.h"), "#define LOCAL 0.5\n").unwrap();
    std::fs::write(dir.join("lib/shared.h"), "float half(float x) { return x * LOCAL; }\n").unwrap();
    std::fs::write(
        dir.join("shaders/halftone.sl"),
        "#include \"local.h\"\n#include <shared.h>\nsurface halftone() { Ci = half(1) * Cs; }\n",
    )
    .unwrap();
    let path = format!("{}:{}:@", s(&dir.join("shaders")), s(&dir.join("lib")));
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut loader = FileShaderLoader::new(vec![]);
    let loaded = loader.load("halftone", &path, &map, &rep);
    let messages: Vec<String> = rep.take().into_iter().map(|d| d.message).collect();
    assert!(loaded.is_ok() && messages.is_empty(), "{messages:?}");
    // Off the search path, the library header is not found.
    let mut loader = FileShaderLoader::new(vec![]);
    let rep = CollectingReporter::default();
    assert!(loader.load("halftone", &format!("{}:@", s(&dir.join("shaders"))), &map, &rep).is_err());
    let messages: Vec<String> = rep.take().into_iter().map(|d| d.message).collect();
    assert!(messages.iter().any(|m| m.contains("shared.h")), "{messages:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
