//! What the leniencies the compiler has for public shaders (sheen-rsl's
//! tests/compat.rs) mean when the shader runs: each is given the meaning
//! the peer that accepts it gives.

use sheen_diag::{CollectingReporter, SourceMap};
use sheen_math::{Matrix, Vec3};
use sheen_rsl::{compile, CompileOptions, ShaderProgram};
use sheen_shade::{Global, Grid, GridShaders, ObjectInfo, ShaderBinding, ShadingContext, ShadingEnv};
use std::sync::Arc;

fn program(src: &str) -> Arc<ShaderProgram> {
    let map = SourceMap::new();
    let file = map.add("t.sl", src);
    let (prog, diags) = compile(&map, file, &CompileOptions::default());
    assert!(!diags.has_errors(), "{}", diags.render(&map));
    prog.unwrap()
}

fn env_for<R>(f: impl FnOnce(&ShadingEnv) -> R) -> R {
    let reporter = CollectingReporter::default();
    let env = ShadingEnv {
        world_to_camera: Matrix::IDENTITY,
        camera_to_screen: Matrix::IDENTITY,
        screen_to_ndc: Matrix::IDENTITY,
        ndc_to_raster: Matrix::IDENTITY,
        coordinate_systems: &[],
        orthographic: false,
        clipping: (0.1, 100.0),
        ..ShadingEnv::new(&reporter)
    };
    f(&env)
}

/// Shades a row of 4 points with s = 0, 1, 2, 3 and returns Ci's red.
fn surface(src: &str) -> Vec<f32> {
    let prog = program(src);
    let mut grid = Grid::new(4, 1);
    for i in 0..4 {
        grid.set3(Global::P, i, Vec3::new(i as f32, 0.0, 5.0));
        grid.set3(Global::N, i, Vec3::new(0.0, 0.0, -1.0));
        grid.set3(Global::Ng, i, Vec3::new(0.0, 0.0, -1.0));
        grid.set1(Global::s, i, i as f32);
    }
    let object = ObjectInfo { name: "t".into(), ..Default::default() };
    let binding = ShaderBinding { program: &prog, overrides: &[], shader_to_world: Matrix::IDENTITY };
    let shaders = GridShaders { surface: Some(binding), ..Default::default() };
    env_for(|env| ShadingContext::new().shade(env, &object, &mut grid, &shaders));
    (0..4).map(|i| grid.get3(Global::Ci, i).x).collect()
}

#[test]
fn assigning_to_a_parameter_that_is_not_output_leaves_the_callers_variable() {
    let ci = surface(
        r#"
        float clamped(float x) { if (x > 2) x = 2; return x * 10; }
        surface t() { float a = s; float b = clamped(a); Ci = a + b; }
        "#,
    );
    // a keeps s; b is 10·min(s, 2).
    assert_eq!(ci, [0.0, 11.0, 22.0, 23.0]);
}

#[test]
fn a_uniform_counter_of_a_varying_loop_counts_while_any_point_loops() {
    let ci = surface(
        r#"
        surface t()
        {
            uniform float i;
            float n = 0;
            for (i = 0; i < 10 && i < s; i += 1)
                n += 1;
            Ci = n + 100 * i;
        }
        "#,
    );
    // Each point counts its own iterations; the counter ends where the
    // last point stopped (s = 3).
    assert_eq!(ci, [300.0, 301.0, 302.0, 303.0]);
}

#[test]
fn comp_reads_and_writes_point_components() {
    let ci = surface("surface t() { point p = point(s, 2 * s, 3); setcomp(p, 0, comp(p, 1) + comp(p, 2)); Ci = xcomp(p); }");
    assert_eq!(ci, [3.0, 5.0, 7.0, 9.0]);
}

#[test]
fn an_imagers_s_and_t_are_the_pixels_raster_position() {
    let prog = program("imager t() { Ci = color(s, t, xcomp(P) - s); }");
    let mut grid = Grid::new(2, 1);
    grid.set3(Global::P, 0, Vec3::new(10.5, 20.5, 0.0));
    grid.set3(Global::P, 1, Vec3::new(11.5, 20.5, 0.0));
    let binding = ShaderBinding { program: &prog, overrides: &[], shader_to_world: Matrix::IDENTITY };
    env_for(|env| ShadingContext::new().shade_imager(env, &binding, &mut grid, 1.0));
    assert_eq!(grid.get3(Global::Ci, 0), Vec3::new(10.5, 20.5, 0.0));
    assert_eq!(grid.get3(Global::Ci, 1), Vec3::new(11.5, 20.5, 0.0));
}

#[test]
fn a_number_compared_with_a_color_is_promoted() {
    let ci = surface("surface t() { color c = color(s, 0, 0); Ci = (c != 0) ? 1 : 0; Ci += (c == color(s, 0, 0)) ? 10 : 0; }");
    assert_eq!(ci, [10.0, 11.0, 11.0, 11.0]);
}

#[test]
fn random_into_a_uniform_is_one_value_and_elsewhere_one_a_point() {
    let ci = surface("surface t() { uniform float r = random(); Ci = r; }");
    assert!(ci.iter().all(|&x| x == ci[0]) && (0.0..1.0).contains(&ci[0]), "{ci:?}");
    let ci = surface("surface t() { float r = random(); Ci = r; }");
    assert!(ci.iter().any(|&x| x != ci[0]), "{ci:?}");
}

#[test]
fn bake_writes_one_record_per_point() {
    let prog = program(r#"surface t() { bake("out.bake", s, t, Cs); Ci = 1; }"#);
    let mut grid = Grid::new(2, 1);
    for (i, s) in [0.25f32, 0.75].into_iter().enumerate() {
        grid.set1(Global::s, i, s);
        grid.set1(Global::t, i, 0.5);
    }
    let object = ObjectInfo { name: "t".into(), ..Default::default() };
    let binding = ShaderBinding { program: &prog, overrides: &[], shader_to_world: Matrix::IDENTITY };
    let shaders = GridShaders { surface: Some(binding), ..Default::default() };
    let reporter = CollectingReporter::default();
    let dir = std::env::temp_dir().join(format!("sheen-shade-bake-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("out.bake");
    let prog = program(&format!(r#"surface t() {{ bake("{}", s, t, Cs); Ci = 1; }}"#, file.display()));
    let binding = ShaderBinding { program: &prog, ..binding };
    let shaders = GridShaders { surface: Some(binding), ..shaders };
    let store = sheen_tex::bake::BakeStore::new(Matrix::IDENTITY, Matrix::IDENTITY, [1.0; 3]);
    let env = ShadingEnv { coordinate_systems: &[], bakes: Some(&store), ..ShadingEnv::new(&reporter) };
    ShadingContext::new().shade(&env, &object, &mut grid, &shaders);
    assert!(reporter.take().is_empty());
    assert_eq!(store.finish().len(), 1);
    let text = std::fs::read_to_string(&file).unwrap();
    assert_eq!(text, "Aqsis bake file\n3\n0.25 0.5 1 1 1\n0.75 0.5 1 1 1\n");
    assert_eq!(grid.get3(Global::Ci, 1), Vec3::splat(1.0));
}

#[test]
fn scaling_cl_in_one_illuminance_loop_leaves_the_light_for_the_next() {
    let light = program("light l() { solar() { Cl = 1; } }");
    let surf = program("surface t() { color c = 0; illuminance (P) { Cl *= 0.5; c += Cl; } illuminance (P) c += Cl; Ci = c; }");
    let mut grid = Grid::new(2, 1);
    for i in 0..2 {
        grid.set3(Global::N, i, Vec3::new(0.0, 0.0, -1.0));
        grid.set3(Global::Ng, i, Vec3::new(0.0, 0.0, -1.0));
    }
    let object = ObjectInfo { name: "t".into(), ..Default::default() };
    let lights = [ShaderBinding { program: &light, overrides: &[], shader_to_world: Matrix::IDENTITY }];
    let binding = ShaderBinding { program: &surf, overrides: &[], shader_to_world: Matrix::IDENTITY };
    let shaders = GridShaders { surface: Some(binding), lights: &lights, ..Default::default() };
    env_for(|env| ShadingContext::new().shade(env, &object, &mut grid, &shaders));
    assert_eq!(grid.get3(Global::Ci, 0), Vec3::splat(1.5));
}

#[test]
fn caustic_is_black_with_one_warning_until_photon_maps_exist() {
    let prog = program("surface t() { Ci = 1 + caustic(P, N) + caustic(P, N); }");
    let mut grid = Grid::new(2, 1);
    let object = ObjectInfo { name: "t".into(), ..Default::default() };
    let binding = ShaderBinding { program: &prog, overrides: &[], shader_to_world: Matrix::IDENTITY };
    let shaders = GridShaders { surface: Some(binding), ..Default::default() };
    let reporter = CollectingReporter::default();
    let env = ShadingEnv { coordinate_systems: &[], ..ShadingEnv::new(&reporter) };
    ShadingContext::new().shade(&env, &object, &mut grid, &shaders);
    let w: Vec<String> = reporter.take().into_iter().map(|d| d.message).collect();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].ends_with("`caustic()` gives black"), "{w:?}");
    assert_eq!(grid.get3(Global::Ci, 1), Vec3::splat(1.0));
}

#[test]
fn the_dicing_area_is_the_micropolygons_area() {
    // P moves 1 along u per point (du = 1 on a row of 4), so Du(P)·du × Dv(P)·dv
    // is the same whichever measure is asked for.
    let a = surface(r#"surface t() { Ci = area(P); }"#);
    let b = surface(r#"surface t() { Ci = area(P, "dicing"); }"#);
    let c = surface(r#"surface t() { Ci = area(P, "shading"); }"#);
    assert_eq!(a, b);
    assert_eq!(a, c);
}

#[test]
fn assigning_to_a_shader_parameter_works_on_a_varying_copy() {
    let ci = surface("surface t(float k = 2) { k = k * s; Ci = k; }");
    assert_eq!(ci, [0.0, 2.0, 4.0, 6.0]);
}

#[test]
fn indexing_a_colour_or_point_reads_and_writes_its_components() {
    // PRMan's RSL 2.0 `c[i]` (NCCA's Marble.sl builds colours with
    // `Ca[0] - rC`): the same as comp and setcomp, also under a mask.
    let ci = surface(
        r#"
        surface t()
        {
            color c = color(1, 2, 3);
            point p = P;
            c[0] = c[1] + c[2];
            c[2] *= 2;
            if (s > 1)
                c[0] -= 100;
            p[1] += 10 + P[0];
            Ci = c[0] + 1000 * c[2] + p[1] * 10000;
        }
        "#,
    );
    // c = (5 or -95, 2, 6); p.y = 10 + s.
    let expected: Vec<f32> =
        (0..4).map(|i| if i > 1 { -95.0 } else { 5.0 } + 6000.0 + (10.0 + i as f32) * 10000.0).collect();
    assert_eq!(ci, expected);
}

#[test]
fn casting_a_point_to_a_colour_copies_its_components() {
    // Aqsis's show_N.sl shows a normal as `color(N)`.
    let ci = surface("surface t() { point p = point(s, 2 * s, 3); color c = color(p); Ci = comp(c, 0) + comp(color(vector(c)), 1) * 10; }");
    assert_eq!(ci, [0.0, 21.0, 42.0, 63.0]);
}

#[test]
fn raylevel_and_isshadowray_say_a_camera_ray() {
    // Sheen shades camera rays only, as rayinfo("depth") says.
    let ci = surface("surface t() { float d = -1; rayinfo(\"depth\", d); Ci = 1 + raylevel() * 10 + isshadowray() * 100 + d * 1000; }");
    assert_eq!(ci, [1.0; 4]);
}

#[test]
fn bmrts_visibility_is_transmission() {
    // BMRT's visibility(p1, p2) is PRMan's transmission(p1, p2): with
    // nothing to trace against, everything is visible, silently.
    let prog = program("surface t() { Ci = visibility(P, point(0, 0, 0)) + visibility(P, P); }");
    let mut grid = Grid::new(2, 1);
    let object = ObjectInfo { name: "t".into(), ..Default::default() };
    let binding = ShaderBinding { program: &prog, overrides: &[], shader_to_world: Matrix::IDENTITY };
    let shaders = GridShaders { surface: Some(binding), ..Default::default() };
    let reporter = CollectingReporter::default();
    let env = ShadingEnv { coordinate_systems: &[], ..ShadingEnv::new(&reporter) };
    ShadingContext::new().shade(&env, &object, &mut grid, &shaders);
    let w: Vec<String> = reporter.take().into_iter().map(|d| d.message).collect();
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(grid.get3(Global::Ci, 1), Vec3::splat(2.0));
}
