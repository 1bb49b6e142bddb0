#![allow(dead_code)] // each test file uses a different part
//! Helpers shared by the scene tests: shader programs built by hand (the
//! compiler is not needed to test the state machine) and a one-call reader.

use sheen_diag::{render, CollectingReporter, FileId, Reporter, SourceMap, Span};
use sheen_rsl::ast::ShaderKind;
use sheen_rsl::{ParamInfo, ShaderProgram, Type, ValueType};
use sheen_scene::{Frame, LoadError, Scene, ShaderLoader};
use std::sync::Arc;

pub fn program(kind: ShaderKind, name: &str, params: &[(&str, Type)]) -> Arc<ShaderProgram> {
    Arc::new(ShaderProgram {
        name: name.to_string(),
        kind,
        params: params
            .iter()
            .map(|(n, ty)| ParamInfo {
                name: n.to_string(),
                ty: *ty,
                varying: false,
                output: false,
                default_text: String::new(),
                default_value: None,
                span: Span::new(FileId(0), 0, 0),
            })
            .collect(),
        source_name: format!("{name}.sl"),
        code: Default::default(),
    })
}

pub const F: Type = Type::scalar(ValueType::Float);
pub const C: Type = Type::scalar(ValueType::Color);
pub const P: Type = Type::scalar(ValueType::Point);
pub const S: Type = Type::scalar(ValueType::String);

/// Knows the standard shaders' signatures; `broken` fails to compile.
pub struct TestLoader {
    pub programs: Vec<Arc<ShaderProgram>>,
    /// (name, search path) of every load.
    pub loads: Vec<(String, String)>,
}

impl Default for TestLoader {
    fn default() -> TestLoader {
        use ShaderKind::*;
        TestLoader {
            programs: vec![
                program(
                    Surface,
                    "plastic",
                    &[("Ka", F), ("Kd", F), ("Ks", F), ("roughness", F), ("specularcolor", C)],
                ),
                program(Surface, "matte", &[("Ka", F), ("Kd", F)]),
                program(Surface, "paintedplastic", &[("Kd", F), ("texturename", S), ("bumpiness", F)]),
                program(Light, "pointlight", &[("intensity", F), ("lightcolor", C), ("from", P)]),
                program(
                    Light,
                    "distantlight",
                    &[("intensity", F), ("lightcolor", C), ("from", P), ("to", P)],
                ),
                program(Light, "ambientlight", &[("intensity", F), ("lightcolor", C)]),
                program(Displacement, "bumpy", &[("Km", F)]),
                program(Volume, "fog", &[("distance", F)]),
                program(Imager, "background", &[("background", C), ("bgalpha", F)]),
            ],
            loads: vec![],
        }
    }
}

impl ShaderLoader for TestLoader {
    fn load(
        &mut self,
        name: &str,
        path: &str,
        _: &SourceMap,
        _: &dyn Reporter,
    ) -> Result<Arc<ShaderProgram>, LoadError> {
        self.loads.push((name.to_string(), path.to_string()));
        if name == "broken" {
            return Err(LoadError::Failed { path: "shaders/broken.sl".into() });
        }
        self.programs.iter().find(|p| p.name == name).cloned().ok_or_else(|| LoadError::NotFound {
            searched: path.split(':').map(String::from).collect(),
            available: self.programs.iter().map(|p| p.name.clone()).collect(),
        })
    }
}

/// The frames of `text` and its rendered diagnostics.
pub fn run_with(text: &str, loader: &mut TestLoader) -> (Vec<Frame>, String) {
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut frames = Vec::new();
    {
        let mut scene = Scene::new(&map, &rep, loader, &mut frames);
        sheen_rib::read_bytes("t.rib", text.as_bytes(), &map, &mut scene, &rep);
        scene.finish();
    }
    let diags = rep.take().iter().map(|d| render(&map, d)).collect();
    (frames, diags)
}

pub fn run(text: &str) -> (Vec<Frame>, String) {
    run_with(text, &mut TestLoader::default())
}

/// The single frame of a RIB text that must read without a word.
pub fn frame(text: &str) -> Frame {
    let (mut frames, diags) = run(text);
    assert_eq!(diags, "", "unexpected diagnostics");
    assert_eq!(frames.len(), 1);
    frames.remove(0)
}
