//! The texture family run by real shaders on hand-built grids, reading maps
//! made here through a real texture cache: regions from the grid's
//! derivatives, every call form, channels and fill, missing and damaged
//! maps, environment and shadow lookups, bump and textureinfo.

use sheen_diag::{CollectingReporter, SourceMap};
use sheen_math::{Matrix, Vec3};
use sheen_rsl::{compile, CompileOptions, ParamOverride, ParamValue};
use sheen_shade::{Global, Grid, GridShaders, ObjectInfo, ShaderBinding, ShadingContext, ShadingEnv};
use sheen_tex::make::{texture_from_image, TextureSettings};
use sheen_tex::{CacheOptions, DepthMap, Image, SampleType, TextureCache, TextureKind};
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sheen-shade-texture-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Texel (x, y) channel c of the test maps: every sample different.
fn texel(x: u32, y: u32, c: usize) -> f32 {
    ((x * 37 + y * 11 + c as u32 * 71) % 256) as f32 / 255.0
}

/// A w×h map of `channels` channels of [`texel`], 8 bits.
fn make_map(path: &Path, kind: TextureKind, w: u32, h: u32, channels: usize) {
    let mut img = Image::new(w, h, channels, SampleType::U8);
    for y in 0..h {
        for x in 0..w {
            for c in 0..channels {
                img.set(x, y, c, texel(x, y, c));
            }
        }
    }
    texture_from_image(kind, img, path, &TextureSettings::default()).unwrap();
}

/// A grid of (n+1)² points with s = (i + ½)/n, t = (j + ½)/n (one texel a
/// step on an n×n map, each point at a texel's centre, as constant shading
/// puts points at their micropolygons' centres), on the plane z = 5
/// facing the camera.
fn st_grid(n: usize) -> Grid {
    let m = n + 1;
    let mut g = Grid::new(m, m);
    for j in 0..m {
        for i in 0..m {
            let k = j * m + i;
            let (x, y) = ((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
            g.set1(Global::s, k, x);
            g.set1(Global::t, k, y);
            g.set1(Global::u, k, x);
            g.set1(Global::v, k, y);
            g.set3(Global::P, k, Vec3::new(x - 0.5, 0.5 - y, 5.0));
        }
    }
    g.fill1(Global::du, 1.0 / n as f32);
    g.fill1(Global::dv, 1.0 / n as f32);
    g.fill3(Global::N, Vec3::new(0.0, 0.0, -1.0));
    g.fill3(Global::Ng, Vec3::new(0.0, 0.0, -1.0));
    g
}

/// Shades `grid` with `source` (its parameters set to `params`), reading
/// maps through `cache`; the runtime diagnostics' messages.
fn shade(
    grid: &mut Grid,
    source: &str,
    params: &[(&str, ParamValue)],
    cache: Option<&TextureCache>,
) -> Vec<String> {
    shade_with_attributes(grid, source, params, cache, &[])
}

/// [`shade`] for a primitive with these attributes (what `attribute()` reads).
fn shade_with_attributes(
    grid: &mut Grid,
    source: &str,
    params: &[(&str, ParamValue)],
    cache: Option<&TextureCache>,
    attributes: &[(String, ParamValue)],
) -> Vec<String> {
    let map = SourceMap::new();
    let file = map.add("t.sl", source);
    let (prog, diags) = compile(&map, file, &CompileOptions::default());
    assert!(!diags.has_errors(), "{}", diags.render(&map));
    let prog = prog.unwrap();
    let overrides: Vec<ParamOverride> = params
        .iter()
        .map(|(name, value)| ParamOverride { index: prog.param(name).unwrap().0, value: value.clone() })
        .collect();
    let reporter = CollectingReporter::default();
    let env = ShadingEnv { clipping: (0.1, 100.0), textures: cache, ..ShadingEnv::new(&reporter) };
    let object = ObjectInfo { name: "t".into(), attributes: attributes.into(), ..Default::default() };
    let binding = ShaderBinding { program: &prog, overrides: &overrides, shader_to_world: Matrix::IDENTITY };
    let shaders = GridShaders { surface: Some(binding), ..Default::default() };
    ShadingContext::new().shade(&env, &object, grid, &shaders);
    reporter.take().into_iter().map(|d| d.message).collect()
}

fn name(p: &Path) -> ParamValue {
    ParamValue::Strings(vec![p.to_str().unwrap().into()])
}

#[test]
fn a_grid_one_texel_a_step_reads_every_texel_exactly() {
    let d = dir("exact");
    let path = d.join("rgb.tx");
    make_map(&path, TextureKind::Plain, 16, 16, 3);
    let cache = TextureCache::new(CacheOptions::default());
    for body in [
        "Ci = color texture(map);",
        "Ci = color texture(map, s, t);",
        // The micropolygon's four corners, in grid order.
        "float h = 1/32; Ci = color texture(map, s - h, t - h, s + h, t - h, s - h, t + h, s + h, t + h);",
    ] {
        let mut g = st_grid(16);
        let w = shade(
            &mut g,
            &format!("surface t(string map = \"\") {{ {body} }}"),
            &[("map", name(&path))],
            Some(&cache),
        );
        assert!(w.is_empty(), "{w:?}");
        for j in 0..16u32 {
            for i in 0..16u32 {
                let ci = g.get3(Global::Ci, (j * 17 + i) as usize);
                assert_eq!(ci.to_array(), [0, 1, 2].map(|c| texel(i, j, c)), "{body} at ({i}, {j})");
            }
        }
    }
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn channels_are_chosen_and_missing_ones_filled() {
    let d = dir("channels");
    let path = d.join("rgb.tx");
    make_map(&path, TextureKind::Plain, 16, 16, 3);
    let cache = TextureCache::new(CacheOptions::default());
    let cases = [
        // A float reads one channel, the first unless one is chosen.
        ("Ci = float texture(map);", [0usize, 0, 0].map(Some)),
        ("Ci = float texture(map[2]);", [2usize, 2, 2].map(Some)),
        // A colour from channel 1 on: channels 1, 2, then the fill.
        ("Ci = color texture(map[1], \"fill\", 0.5);", [Some(1), Some(2), None]),
    ];
    for (body, want) in cases {
        let mut g = st_grid(16);
        shade(
            &mut g,
            &format!("surface t(string map = \"\") {{ {body} }}"),
            &[("map", name(&path))],
            Some(&cache),
        );
        let ci = g.get3(Global::Ci, 3 * 17 + 5);
        let expect = want.map(|c| c.map_or(0.5, |c| texel(5, 3, c)));
        assert_eq!(ci.to_array(), expect, "{body}");
    }
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn points_a_condition_skips_do_not_widen_the_region() {
    // Only the left half computes s' = s; the right half's values of s' are
    // never computed, and the left half's edge must not difference them.
    let d = dir("masked");
    let path = d.join("rgb.tx");
    make_map(&path, TextureKind::Plain, 16, 16, 3);
    let cache = TextureCache::new(CacheOptions::default());
    let mut g = st_grid(16);
    let body = "float ss = 100; if (s < 0.5) { ss = s; Ci = color texture(map, ss, t); }";
    shade(
        &mut g,
        &format!("surface t(string map = \"\") {{ {body} }}"),
        &[("map", name(&path))],
        Some(&cache),
    );
    for j in 0..16u32 {
        for i in 0..8u32 {
            let ci = g.get3(Global::Ci, (j * 17 + i) as usize);
            assert_eq!(ci.to_array(), [0, 1, 2].map(|c| texel(i, j, c)), "({i}, {j})");
        }
    }
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn missing_and_damaged_maps_warn_once_each_and_give_the_fill_value() {
    let d = dir("missing");
    std::fs::write(d.join("junk.tx"), b"not a texture").unwrap();
    let cache =
        TextureCache::new(CacheOptions { search_path: d.to_str().unwrap().into(), ..Default::default() });
    let src = "surface t() { Ci = color texture(\"junk.tx\", \"fill\", 0.25) + texture(\"gone.tx\"); }";
    let mut first = vec![];
    for round in 0..2 {
        let mut g = st_grid(4);
        let w = shade(&mut g, src, &[], Some(&cache));
        assert_eq!(g.get3(Global::Ci, 7), Vec3::splat(0.25));
        if round == 0 {
            first = w;
        } else {
            assert_eq!(w, Vec::<String>::new(), "a second grid warns no more");
        }
    }
    assert_eq!(
        first,
        [
            "in shader `t`: cannot open the map `junk.tx`: it is not a TIFF, PNG, JPEG, OpenEXR or depth (zfile) \
             file; `texture` gives the fill value 0.25"
                .to_string(),
            format!("in shader `t`: cannot open the map `gone.tx`: no such file (looked in {}); `texture` gives 0", d.display()),
        ]
    );
    // A bump of a missing map leaves the normal as it was.
    let mut g = st_grid(4);
    let src_bump = "surface t() { normal n = bump(\"gone.tx\", N, dPdu, dPdv); Ci = color(xcomp(n), ycomp(n), zcomp(n)); }";
    shade(&mut g, src_bump, &[], Some(&cache));
    assert_eq!(g.get3(Global::Ci, 7), Vec3::new(0.0, 0.0, -1.0));
    // Without a texture cache at all: one warning per shader.
    let mut g = st_grid(4);
    let w = shade(&mut g, src, &[], None);
    assert_eq!(
        w,
        ["in shader `t`: no texture maps can be read here: `texture(\"junk.tx\")` gives the fill value 0.25"]
    );
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn environment_reads_the_latlong_texel_of_a_direction() {
    let d = dir("env");
    let path = d.join("env.tx");
    make_map(&path, TextureKind::LatLong, 16, 8, 3);
    let cache = TextureCache::new(CacheOptions::default());
    // Texel (5, 2)'s centre: s = 5.5/16, t = 2.5/8.
    let (phi, theta) = ((5.5 / 16.0 - 0.5) * std::f32::consts::TAU, 2.5 / 8.0 * std::f32::consts::PI);
    let dir = [theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()];
    let mut g = st_grid(4);
    let src = "surface t(string map = \"\"; vector D = 0) { Ci = color environment(map, D); }";
    let w =
        shade(&mut g, src, &[("map", name(&path)), ("D", ParamValue::Floats(dir.to_vec()))], Some(&cache));
    assert!(w.is_empty(), "{w:?}");
    let ci = g.get3(Global::Ci, 6).to_array();
    for c in 0..3 {
        assert!((ci[c] - texel(5, 2, c)).abs() < 1e-5, "{ci:?}");
    }
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn shadow_gives_the_fraction_hidden_from_the_light() {
    // The light looks along +z from the origin, orthographic over [−1, 1]²;
    // an occluder at depth 1 covers x < 0. The grid lies at depth 5 across
    // x ∈ [−0.5, 0.5] (camera space = world space here).
    let d = dir("shadow");
    let path = d.join("s.shd");
    let n = 64u32;
    let to_ndc = Matrix::scale(Vec3::new(0.5, -0.5, 1.0)) * Matrix::translate(Vec3::new(0.5, 0.5, 0.0));
    let depth = (0..n * n).map(|k| if (k % n) < n / 2 { 1.0 } else { f32::INFINITY }).collect();
    DepthMap { width: n, height: n, depth, world_to_camera: Matrix::IDENTITY, world_to_ndc: to_ndc }
        .write(&path)
        .unwrap();
    let cache = TextureCache::new(CacheOptions::default());
    let mut g = st_grid(16);
    let w = shade(
        &mut g,
        "surface t(string map = \"\") { Ci = shadow(map, P); }",
        &[("map", name(&path))],
        Some(&cache),
    );
    assert!(w.is_empty(), "{w:?}");
    for i in 0..16usize {
        // Micropolygon i spans x ∈ [i/16 − ½, (i+1)/16 − ½] about point i.
        let v = g.get3(Global::Ci, 17 * 3 + i).x;
        let want = if i < 8 { 1.0 } else { 0.0 };
        assert_eq!(v, want, "point {i}");
    }
    // An occluder just in front of the grid (depth 4.9 over x < 0): a
    // bias of 0.2 from `Attribute "shadow" "bias"` lets the light through,
    // unless the call gives its own.
    let near = d.join("near.shd");
    let depth = (0..n * n).map(|k| if (k % n) < n / 2 { 4.9 } else { f32::INFINITY }).collect();
    DepthMap { width: n, height: n, depth, world_to_camera: Matrix::IDENTITY, world_to_ndc: to_ndc }
        .write(&near)
        .unwrap();
    let attributes = [("shadow:bias".to_string(), ParamValue::Floats(vec![0.2]))];
    for (source, want) in [
        ("surface t(string map = \"\") { Ci = shadow(map, P); }", 0.0),
        ("surface t(string map = \"\") { Ci = shadow(map, P, \"bias\", 0); }", 1.0),
    ] {
        let mut g = st_grid(16);
        let w = shade_with_attributes(&mut g, source, &[("map", name(&near))], Some(&cache), &attributes);
        assert!(w.is_empty(), "{w:?}");
        assert_eq!(g.get3(Global::Ci, 17 * 3 + 2).x, want, "{source}");
        assert_eq!(g.get3(Global::Ci, 17 * 3 + 12).x, 0.0, "{source}");
    }
    // A plain texture is no shadow map: one warning, 0.
    let plain = d.join("plain.tx");
    make_map(&plain, TextureKind::Plain, 4, 4, 1);
    let mut g = st_grid(4);
    let w = shade(
        &mut g,
        "surface t(string map = \"\") { Ci = shadow(map, P); }",
        &[("map", name(&plain))],
        Some(&cache),
    );
    assert_eq!(
        w,
        ["in shader `t`: this map is not a shadow map (it has no camera matrices); `shadow` gives 0"]
    );
    assert_eq!(g.get3(Global::Ci, 3), Vec3::ZERO);
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn textureinfo_answers_what_the_map_is() {
    let d = dir("info");
    let path = d.join("rgb.tx");
    make_map(&path, TextureKind::Plain, 16, 8, 3);
    let shd = d.join("s.shd");
    let (to_camera, to_ndc) =
        (Matrix::translate(Vec3::new(1.0, 2.0, 3.0)), Matrix::scale(Vec3::new(0.5, 0.25, 1.0)));
    DepthMap { width: 2, height: 2, depth: vec![1.0; 4], world_to_camera: to_camera, world_to_ndc: to_ndc }
        .write(&shd)
        .unwrap();
    let cache = TextureCache::new(CacheOptions::default());
    let src = r#"surface t(string map = ""; string shd = "") {
        float res[2] = {0, 0}; float ch = 0; string ty = ""; matrix v = 0, p = 0; float e1 = 7, e2 = 7;
        float ok = textureinfo(map, "resolution", res) + textureinfo(map, "channels", ch)
            + textureinfo(shd, "type", ty) + textureinfo(shd, "viewingmatrix", v)
            + textureinfo(shd, "projectionmatrix", p) + textureinfo(map, "exists", e1)
            + textureinfo("nothing.tx", "exists", e2);
        float wrong = textureinfo(map, "resolution", ch) + textureinfo(map, "viewingmatrix", v)
            + textureinfo("nothing.tx", "channels", ch);
        Ci = color(ok * 100 + wrong, res[0] * 100 + res[1], ch);
        if (ty == "shadow" && v == matrix(1,0,0,0, 0,1,0,0, 0,0,1,0, 1,2,3,1)
            && p == matrix(0.5,0,0,0, 0,0.25,0,0, 0,0,1,0, 0,0,0,1) && e1 == 1 && e2 == 0) {
            Oi = 0.5;
        }
    }"#;
    let mut g = st_grid(2);
    let w = shade(&mut g, src, &[("map", name(&path)), ("shd", name(&shd))], Some(&cache));
    assert!(w.is_empty(), "{w:?}");
    // Seven questions answered, three refused (a wrong type, no matrix, no map).
    assert_eq!(g.get3(Global::Ci, 0), Vec3::new(700.0, 1608.0, 3.0));
    assert_eq!(g.get3(Global::Oi, 0), Vec3::splat(0.5));
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn bump_tilts_the_normal_by_the_slope_of_the_map() {
    // h(s, t) = s on a 64×64 map (a ramp, 16 bits): ∂h/∂s = 1, ∂h/∂t = 0.
    // On the plane with dPds = (1, 0, 0), dPdt = (0, −1, 0), N = (0, 0, −1):
    // N' = N + h_s·(N × dPdt) = (0, 0, −1) + (−1, 0, 0).
    let d = dir("bump");
    let path = d.join("ramp.tx");
    let mut img = Image::new(64, 64, 1, SampleType::U16);
    for y in 0..64 {
        for x in 0..64 {
            img.set(x, y, 0, (x as f32 + 0.5) / 64.0);
        }
    }
    let settings = TextureSettings { wrap: [sheen_tex::Wrap::Clamp; 2], ..TextureSettings::default() };
    texture_from_image(TextureKind::Plain, img, &path, &settings).unwrap();
    let cache = TextureCache::new(CacheOptions::default());
    let mut g = st_grid(8);
    let src = "surface t(string map = \"\") { normal n = bump(map, N, vector(1, 0, 0), vector(0, -1, 0)); \
               Ci = color(xcomp(n), ycomp(n), zcomp(n)); }";
    let w = shade(&mut g, src, &[("map", name(&path))], Some(&cache));
    assert!(w.is_empty(), "{w:?}");
    let n = g.get3(Global::Ci, 4 * 9 + 4);
    assert!((n - Vec3::new(-1.0, 0.0, -1.0)).length() < 1e-3, "{n:?}");
    std::fs::remove_dir_all(d).unwrap();
}
