//! Running the shaders of sheen-rsl's corpus (`tests/shaders/`) on
//! hand-built grids: loading them, binding parameters, lighting them with
//! the standard lights, and comparing what they wrote with values the test
//! computes on its own.

use sheen_diag::{CollectingReporter, SourceMap};
use sheen_math::{Matrix, Vec3};
use sheen_rsl::{compile, CompileOptions, ParamOverride, ParamValue, ShaderProgram};
use sheen_shade::{Global, Grid, GridShaders, ObjectInfo, ShaderBinding, ShadingContext, ShadingEnv};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn compile_file(path: &Path, include: Vec<PathBuf>) -> Arc<ShaderProgram> {
    let map = SourceMap::new();
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let file = map.add_bytes(path.to_string_lossy().into_owned(), &bytes);
    let opts = CompileOptions { include_dirs: include, ..Default::default() };
    let (prog, diags) = compile(&map, file, &opts);
    assert!(!diags.has_errors(), "{}", diags.render(&map));
    prog.expect("a shader")
}

/// A shader of the corpus, by name.
pub fn corpus(name: &str) -> Arc<ShaderProgram> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sheen-rsl/tests/shaders");
    compile_file(&dir.join(format!("{name}.sl")), vec![dir.join("include")])
}

/// A standard shader of `shaders/`.
pub fn standard(name: &str) -> Arc<ShaderProgram> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../shaders/{name}.sl"));
    compile_file(&path, vec![])
}

/// A shader written in the test.
pub fn source(text: &str) -> Arc<ShaderProgram> {
    let map = SourceMap::new();
    let file = map.add("test.sl", text);
    let (prog, diags) = compile(&map, file, &CompileOptions::default());
    assert!(!diags.has_errors(), "{}", diags.render(&map));
    prog.expect("a shader")
}

pub fn floats(p: &ShaderProgram, name: &str, v: &[f32]) -> ParamOverride {
    let (index, _) = p.param(name).unwrap_or_else(|| panic!("{} has no parameter {name}", p.name));
    ParamOverride { index, value: ParamValue::Floats(v.to_vec()) }
}

pub fn string(p: &ShaderProgram, name: &str, v: &str) -> ParamOverride {
    let (index, _) = p.param(name).unwrap_or_else(|| panic!("{} has no parameter {name}", p.name));
    ParamOverride { index, value: ParamValue::Strings(vec![v.to_string()]) }
}

/// A shader with its instance parameters and its "shader" space (world
/// space unless placed).
pub struct Inst {
    pub prog: Arc<ShaderProgram>,
    pub params: Vec<ParamOverride>,
    pub shader_to_world: Matrix,
}

impl Inst {
    pub fn new(prog: Arc<ShaderProgram>) -> Inst {
        Inst { prog, params: vec![], shader_to_world: Matrix::IDENTITY }
    }

    /// Declares the shader under `shader_to_world` (the CTM of its request).
    pub fn placed(mut self, shader_to_world: Matrix) -> Inst {
        self.shader_to_world = shader_to_world;
        self
    }

    pub fn set(mut self, name: &str, v: &[f32]) -> Inst {
        let o = floats(&self.prog, name, v);
        self.params.push(o);
        self
    }

    pub fn set_str(mut self, name: &str, v: &str) -> Inst {
        let o = string(&self.prog, name, v);
        self.params.push(o);
        self
    }

    fn binding(&self) -> ShaderBinding<'_> {
        ShaderBinding { program: &self.prog, overrides: &self.params, shader_to_world: self.shader_to_world }
    }
}

/// What one grid is shaded with, and where (identity spaces by default).
#[derive(Default)]
pub struct Setup<'a> {
    pub displacement: Option<&'a Inst>,
    pub surface: Option<&'a Inst>,
    pub atmosphere: Option<&'a Inst>,
    pub lights: Vec<&'a Inst>,
    pub world_to_camera: Matrix,
    pub object_to_world: Matrix,
    /// What `attribute()` and `option()` find.
    pub attributes: Vec<(String, ParamValue)>,
    pub options: Vec<(String, ParamValue)>,
}

/// The camera's projection in every test: orthographic, clipping 0.1 to
/// 10000 (camera → screen; NDC is screen space).
pub fn projection() -> Matrix {
    Matrix::orthographic(0.1, 10000.0)
}

/// Shades `grid` under an orthographic camera looking down +z; returns
/// the runtime warnings' messages.
pub fn run(grid: &mut Grid, setup: &Setup) -> Vec<String> {
    let reporter = CollectingReporter::default();
    let env = ShadingEnv {
        world_to_camera: setup.world_to_camera,
        camera_to_screen: projection(),
        orthographic: true,
        clipping: (0.1, 10000.0),
        options: &setup.options,
        ..ShadingEnv::new(&reporter)
    };
    let object = ObjectInfo {
        name: "corpus".into(),
        object_to_world: setup.object_to_world,
        attributes: setup.attributes.clone().into(),
        ..Default::default()
    };
    let lights: Vec<ShaderBinding> = setup.lights.iter().map(|l| l.binding()).collect();
    let shaders = GridShaders {
        displacement: setup.displacement.map(Inst::binding),
        surface: setup.surface.map(Inst::binding),
        atmosphere: setup.atmosphere.map(Inst::binding),
        lights: &lights,
        shadowed_lights: &[],
        area_lights: &[],
        ..Default::default()
    };
    ShadingContext::new().shade(&env, &object, grid, &shaders);
    reporter.take().into_iter().map(|d| d.message).collect()
}

/// Shades with a surface and lights, asserting no runtime warnings.
pub fn shade(grid: &mut Grid, surface: &Inst, lights: &[&Inst]) {
    let warnings =
        run(grid, &Setup { surface: Some(surface), lights: lights.to_vec(), ..Default::default() });
    assert!(warnings.is_empty(), "{}: {warnings:?}", surface.prog.name);
}

/// A flat patch 5 units in front of the camera facing it: point (i, j)
/// at x = -1 + 2i/(nu-1), y = 1 - 2j/(nv-1) (t runs down the picture, so
/// dPdu ^ dPdv points at the camera like N), with s = u = i/(nu-1) and
/// t = v = j/(nv-1), N = Ng = (0, 0, -1).
pub fn flat(nu: usize, nv: usize) -> Grid {
    let mut g = Grid::new(nu, nv);
    let (su, sv) = ((nu.max(2) - 1) as f32, (nv.max(2) - 1) as f32);
    for j in 0..nv {
        for i in 0..nu {
            let k = j * nu + i;
            let (s, t) = (i as f32 / su, j as f32 / sv);
            g.set3(Global::P, k, Vec3::new(-1.0 + 2.0 * s, 1.0 - 2.0 * t, 5.0));
            g.set3(Global::N, k, Vec3::new(0.0, 0.0, -1.0));
            g.set3(Global::Ng, k, Vec3::new(0.0, 0.0, -1.0));
            g.set3(Global::dPdu, k, Vec3::new(2.0, 0.0, 0.0));
            g.set3(Global::dPdv, k, Vec3::new(0.0, -2.0, 0.0));
            for (gl, x) in [(Global::s, s), (Global::u, s), (Global::t, t), (Global::v, t)] {
                g.set1(gl, k, x);
            }
        }
    }
    g.fill1(Global::du, 1.0 / su);
    g.fill1(Global::dv, 1.0 / sv);
    g
}

/// The visible half of a unit sphere 1000 units down +z (the set-up of
/// closed_form.rs): point (x, y) has normal (x, y, −√(1−x²−y²)). Returns
/// the grid and the normals.
pub fn sphere(k: usize) -> (Grid, Vec<Vec3>) {
    let mut g = Grid::new(k, k);
    let mut normals = vec![];
    for j in 0..k {
        for i in 0..k {
            let x = -0.85 + 1.7 * i as f32 / (k - 1) as f32;
            let y = -0.85 + 1.7 * j as f32 / (k - 1) as f32;
            let n = Vec3::new(x, y, -(1.0 - (x * x + y * y).min(0.999)).sqrt());
            let idx = j * k + i;
            g.set3(Global::P, idx, n + Vec3::new(0.0, 0.0, 1000.0));
            g.set3(Global::N, idx, n);
            g.set3(Global::Ng, idx, n);
            g.set1(Global::s, idx, i as f32 / (k - 1) as f32);
            g.set1(Global::t, idx, j as f32 / (k - 1) as f32);
            normals.push(n);
        }
    }
    g.fill1(Global::du, 1.0 / (k - 1) as f32);
    g.fill1(Global::dv, 1.0 / (k - 1) as f32);
    (g, normals)
}

/// A distant light (standard `distantlight`) shining along `dir`.
pub fn distant(intensity: f32, dir: [f32; 3]) -> Inst {
    Inst::new(standard("distantlight")).set("intensity", &[intensity]).set("from", &[0.0; 3]).set("to", &dir)
}

pub fn ambient(intensity: f32) -> Inst {
    Inst::new(standard("ambientlight")).set("intensity", &[intensity])
}

/// Checks a colour global at every point against `expected` (`None`: not
/// checked), within `tol` absolute (relative above 1).
pub fn check(
    grid: &Grid,
    g: Global,
    tol: f32,
    what: &str,
    mut expected: impl FnMut(usize) -> Option<[f32; 3]>,
) {
    let mut checked = 0;
    for i in 0..grid.len() {
        let Some(want) = expected(i) else { continue };
        let got = grid.get3(g, i).to_array();
        let ok = got.iter().zip(want).all(|(a, b)| (a - b).abs() <= tol * b.abs().max(1.0));
        assert!(ok, "{what}: point {i}: {} is {got:?}, expected {want:?}", g.name());
        checked += 1;
    }
    assert!(checked > 0, "{what}: no point was checked");
}

pub fn grey(x: f32) -> [f32; 3] {
    [x; 3]
}

pub fn scale(c: [f32; 3], k: f32) -> [f32; 3] {
    c.map(|x| x * k)
}

pub fn mul(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2]]
}

pub fn add(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub fn mix3(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [mix(a[0], b[0], t), mix(a[1], b[1], t), mix(a[2], b[2], t)]
}

pub fn mix(a: f32, b: f32, t: f32) -> f32 {
    a * (1.0 - t) + b * t
}

pub fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    if x < e0 {
        0.0
    } else if x >= e1 {
        1.0
    } else {
        let t = (x - e0) / (e1 - e0);
        t * t * (3.0 - 2.0 * t)
    }
}

/// RSL's mod: a − b·floor(a/b).
pub fn rmod(a: f32, b: f32) -> f32 {
    a - b * (a / b).floor()
}

/// HSV (hue in [0, 1)) to RGB by the hexcone.
pub fn hsv(h: f32, s: f32, v: f32) -> [f32; 3] {
    let h6 = rmod(h, 1.0) * 6.0;
    let sector = h6.floor();
    let f = h6 - sector;
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - s * f), v * (1.0 - s * (1.0 - f)));
    match sector as i32 {
        0 => [v, t, p],
        1 => [q, v, p],
        2 => [p, v, t],
        3 => [p, q, v],
        4 => [t, p, v],
        _ => [v, p, q],
    }
}
