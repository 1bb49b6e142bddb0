//! The standard header library (shaders/*.h, issue #14 item 1): a shader
//! using each header's main functions compiles, and the main functions
//! give their closed forms, run on a real grid.

use sheen_diag::{CollectingReporter, SourceMap};
use sheen_math::{Matrix, Vec3};
use sheen_rsl::{compile, CompileOptions, ShaderProgram, STANDARD_HEADERS};
use sheen_shade::{Global, Grid, GridShaders, ObjectInfo, ShaderBinding, ShadingContext, ShadingEnv};
use std::sync::Arc;

fn shader(source: &str) -> Arc<ShaderProgram> {
    let map = SourceMap::new();
    let file = map.add("probe.sl", source);
    let (prog, diags) = compile(&map, file, &CompileOptions::default());
    assert!(!diags.has_errors(), "{}\n{source}", diags.render(&map));
    assert!(diags.is_empty(), "{}\n{source}", diags.render(&map));
    prog.expect("a shader")
}

const NU: usize = 11;
const NV: usize = 5;

/// Shades `source` on an 11×5 grid with s = u, t = v in [0, 1] and
/// P = (s, t, 0), N = (0, 0, 1); returns (s, t, Ci, Oi) at each point.
fn run(source: &str) -> Vec<(f64, f64, [f64; 3], [f64; 3])> {
    let p = shader(source);
    let mut g = Grid::new(NU, NV);
    g.fill1(Global::du, 1.0 / (NU - 1) as f32);
    g.fill1(Global::dv, 1.0 / (NV - 1) as f32);
    for j in 0..NV {
        for i in 0..NU {
            let (u, v) = (i as f32 / (NU - 1) as f32, j as f32 / (NV - 1) as f32);
            let k = j * NU + i;
            for (gl, x) in [(Global::u, u), (Global::v, v), (Global::s, u), (Global::t, v)] {
                g.set1(gl, k, x);
            }
            g.set3(Global::P, k, Vec3::new(u, v, 0.0));
            g.set3(Global::N, k, Vec3::new(0.0, 0.0, 1.0));
            g.set3(Global::Ng, k, Vec3::new(0.0, 0.0, 1.0));
            g.set3(Global::I, k, Vec3::new(u, v, 5.0));
        }
    }
    let reporter = CollectingReporter::default();
    let env = ShadingEnv {
        world_to_camera: Matrix::IDENTITY,
        camera_to_screen: Matrix::orthographic(0.5, 100.0),
        screen_to_ndc: Matrix::IDENTITY,
        ndc_to_raster: Matrix::IDENTITY,
        coordinate_systems: &[],
        orthographic: true,
        clipping: (0.5, 100.0),
        ..ShadingEnv::new(&reporter)
    };
    let binding = ShaderBinding { program: &p, overrides: &[], shader_to_world: Matrix::IDENTITY };
    let shaders = GridShaders { surface: Some(binding), lights: &[], ..Default::default() };
    let object = ObjectInfo { name: "probe".into(), ..Default::default() };
    ShadingContext::new().shade(&env, &object, &mut g, &shaders);
    let warnings: Vec<String> = reporter.take().into_iter().map(|d| d.message).collect();
    assert!(warnings.is_empty(), "{warnings:?}\n{source}");
    (0..g.len())
        .map(|k| {
            let (c, o) = (g.color(Global::Ci, k), g.color(Global::Oi, k));
            (
                g.get1(Global::s, k) as f64,
                g.get1(Global::t, k) as f64,
                [c.r as f64, c.g as f64, c.b as f64],
                [o.r as f64, o.g as f64, o.b as f64],
            )
        })
        .collect()
}

fn near(got: [f64; 3], want: [f64; 3], tol: f64, what: &str, s: f64, t: f64) {
    for k in 0..3 {
        assert!(
            (got[k] - want[k]).abs() <= tol * want[k].abs().max(1.0),
            "{what} at s={s} t={t}: got {got:?}, expected {want:?}"
        );
    }
}

/// The average of `f` over [x − w/2, x + w/2], by the midpoint rule.
fn box_average(f: impl Fn(f64) -> f64, x: f64, w: f64) -> f64 {
    let n = 20000;
    (0..n).map(|i| f(x - w / 2.0 + w * (i as f64 + 0.5) / n as f64)).sum::<f64>() / n as f64
}

fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// One shader per header, using its main functions; each must compile
/// without a warning, and every standard header must have one.
const USES: &[(&str, &str)] = &[
    (
        "filterwidth.h",
        "#include \"filterwidth.h\"
surface u() {
    float w = filterwidth(s) + filterwidthp(P) + filterwidth_point(P) + MINFILTWIDTH + MINFILTERWIDTH;
    Ci = fadeout(s, 0.5, 0.1, w);
}",
    ),
    (
        "patterns.h",
        "#include \"patterns.h\"
surface u() {
    float fw = filterwidth(s);
    float a = filteredpulse(0.2, 0.4, s, fw) + filteredstep(0.5, t) + filteredstep(0.5, t, fw)
        + filteredabs(s - 0.5, fw) + filteredsmoothstep(0.2, 0.8, s, fw)
        + filteredpulsetrain(0.5, 0.1, s, fw) + smoothpulse(.1, .2, .3, .4, s)
        + smoothpulsetrain(.1, .2, .3, .4, .5, s) + filteredsmoothpulse(.1, .2, .3, .4, s, fw)
        + sqr(s) + pulsetrain(.5, 1, s) + pulse(.1, .2, s);
    float sw, tw, st, tt; float c, r, xt, yt;
    a += tilepattern(s * 10, t * 10, filterwidth(s * 10), filterwidth(t * 10), .1, .1, sw, tw, st, tt);
    basicbrick(s, t, .25, .1, .5, .2, 4, .01, c, r, xt, yt);
    Ci = varyEach(Cs, c + 13 * r, .1, .2, .3) * a;
}",
    ),
    (
        "noises.h",
        "#include \"noises.h\"
surface u() {
    point PP = transform(\"shader\", P) * 4; float fw = filterwidthp(PP);
    float a = fBm(PP, fw, 6, 2, .5) + turbulence(PP, fw, 4, 2, .5) + fBm_default(PP)
        + turbulence_default(PP) + turb(PP) + VLNoise(PP, 1) + filteredVLNoise(PP, fw, 1)
        + VLfBm(PP, fw, 4, 2, .5, 1) + VLfBm_default(PP) + filteredsnoise(PP, fw)
        + filterednoise(PP, fw) + snoise(PP) + snoise2(s, t) + snoisexy(s, t);
    vector v = vfBm(PP, fw, 4, 2, .5) + vfBm_default(PP) + filteredvsnoise(PP, fw) + vsnoise(PP);
    float f1, f2, s1, t1, s2, t2; point p1, p2;
    voronoi_f1_3d(PP, 1, f1, p1); voronoi_f1f2_3d(PP, 1, f1, p1, f2, p2);
    voronoi_f1_2d(s * 8, t * 8, 1, f1, s1, t1); voronoi_f1f2_2d(s * 8, t * 8, 1, f1, s1, t1, f2, s2, t2);
    Ci = a + f1 + f2 + color(v);
}",
    ),
    (
        "displace.h",
        "#include \"displace.h\"
displacement u() { N = Displace(normalize(N), \"shader\", 0.1 * noise(P * 4), 1); }",
    ),
    (
        "raysphere.h",
        "#include \"raysphere.h\"
surface u() { float t0, t1; Ci = raysphere(P, normalize(I), 1, 1e-4, t0, t1) * t0 * t1; }",
    ),
    (
        "rayserver.h",
        "#include \"rayserver.h\"
surface u() {
    point ph, pm; normal nh; vector rm; color ch; float hd;
    color c = rayserver(worldp(P), worldv(reflect(I, N)));
    float d = rayserver(worldp(P), worldv(I), ph, nh);
    float q = rayserver(worldp(P), worldv(I), ch, hd, ph, nh, pm, rm);
    Ci = c + d + q + rayserver_indirect(worldp(P), worldv(N));
}",
    ),
    (
        "locillum.h",
        "#include \"locillum.h\"
surface u() {
    normal Nf = faceforward(normalize(N), I); vector V = -normalize(I);
    Ci = LocIllumOrenNayar(Nf, V, .3) + LocIllumWardAnisotropic(Nf, V, dPdu, .1, .3)
       + LocIllumGlossy(Nf, V, .1, .5);
}",
    ),
    (
        "reflections.h",
        "#include \"reflections.h\"
surface u(DECLARE_DEFAULTED_ENVPARAMS; string rm = \"\") {
    normal Nf = faceforward(normalize(N), I); float a;
    Ci = SampleEnvironment(P, reflect(I, Nf), 1, 0, ENVPARAMS) + ReflMap(rm, P, 0, a)
       + Environment(envname, envspace, envrad, P, reflect(I, Nf), 0, a)
       + RayTrace(P, reflect(I, Nf), 1, .1, 1, 4, a);
}",
    ),
    (
        "material.h",
        "#include \"material.h\"
surface u(DECLARE_DEFAULTED_ENVPARAMS;) {
    normal Nf = faceforward(normalize(N), I); vector V = -normalize(I);
    Ci = MaterialMatte(Nf, Cs, 1, 1) + MaterialPlastic(Nf, Cs, 1, .5, .5, .1)
       + MaterialRoughMetal(Nf, Cs, 1, .5, .5, .1) + MaterialThinPlastic(Nf, V, Cs, 1, .5, .5, .5, .1)
       + MaterialClay(Nf, Cs, 1, .7, .3) + MaterialCeramic(Nf, Cs, 1, .5, .5, .1, .5)
       + MaterialBrushedMetal(Nf, Cs, 1, .5, .5, dPdu, .1, .3)
       + MaterialShinyMetal(Nf, Cs, 1, .1, 1, .1, 1, 0, 1, ENVPARAMS)
       + MaterialShinyPlastic(Nf, Cs, 1, .5, .5, .1, 1, 0, 1.5, 1, ENVPARAMS)
       + MaterialGlass(Nf, Cs, 0, 0, .5, .1, 1, 0, 1, 0, 1.5, color 1, 0, 1, ENVPARAMS);
}",
    ),
    (
        "pshad.h",
        "#define USE_PREF 1
#include \"pshad.h\"
surface u(PSHAD_PARAMS(\"object\", 2)) { GET_PSHAD; Ci = noise(Pshad) * dPshad; }",
    ),
    (
        "project.h",
        "#include \"project.h\"
surface u(string tex = \"\"; string proj = \"planar\"; matrix mx = 1) {
    float ss, tt, ds, dt, a;
    spherical_projection(P, ss, tt, ds, dt); cylindrical_projection(P, ss, tt, ds, dt);
    ProjectTo2D(proj, P, \"shader\", mx, ss, tt, ds, dt);
    color c = GetColorTextureAndAlpha(tex, proj, P, \"shader\", mx, 0, 3, a);
    float f = GetFloatTextureAndAlpha(tex, proj, P, \"shader\", mx, 0, 1, a)
        + ApplyFloatTextureOver(1, tex, proj, P, \"shader\", mx, 0);
    Ci = ApplyColorTextureOver(Cs, tex, proj, P, \"shader\", mx, 0) + c + f + ss;
}",
    ),
    (
        "illumination.h",
        "#include \"illumination.h\"
surface u() { Ci = wrapdiffuse(normalize(N), 1, 1); }",
    ),
    (
        "rmannotes.h",
        "#include \"rmannotes.h\"
surface u() {
    float x, y, r, th;
    rotate2d(s, t, 0.5, 0.5, 0.5, x, y);
    topolar2d(x, y, r, th);
    float a = pulse(.2, .4, .05, s) + boxstep(.2, .8, t) + repeat(s, 4) + whichtile(s, 4)
        + union(s, t) + intersection(s, t) + difference(s, t) + complement(s) + blend(s, t, .5)
        + lerp(s, t, .5) + udn(P, 0, 1) + udn2(s, t, 0, 1) + snoise(P) + filterwidth(s) + r + th;
    Ci = (odd(whichtile(s, 4)) || even(3)) ? a : 0;
}",
    ),
    (
        "normals.h",
        "#include \"normals.h\"
surface u() { Ci = color(shadingnormal(N)); }",
    ),
    (
        "rmannotes.sl",
        "#include \"rmannotes.sl\"
surface u() { Ci = pulse(.2, .4, .05, s) + pulse(.2, .4, s); }",
    ),
];

#[test]
fn a_shader_using_each_header_compiles() {
    for (name, _) in STANDARD_HEADERS {
        assert!(USES.iter().any(|(n, _)| n == name), "no test shader uses {name}");
    }
    for (_, src) in USES {
        shader(src);
    }
}

#[test]
fn the_width_of_a_constant_is_minfiltwidth_and_of_a_ramp_its_slope_times_du() {
    let out = run("#include \"filterwidth.h\"
surface p() {
    Ci = color(filterwidth(0.25), filterwidth(3 * s + 2 * t), filterwidthp(P));
    Oi = color(MINFILTERWIDTH, fadeout(1, 0, 1, 0.1), fadeout(1, 0, 1, 0.8));
}");
    let (du, dv) = (1.0 / (NU - 1) as f64, 1.0 / (NV - 1) as f64);
    for (s, t, ci, oi) in out {
        near(ci, [1e-6, 3.0 * du + 2.0 * dv, (du * dv).sqrt()], 1e-4, "filterwidth", s, t);
        near(oi, [1e-6, 1.0, 0.0], 1e-6, "MINFILTERWIDTH, fadeout", s, t);
    }
}

#[test]
fn filtered_patterns_are_box_filtered_integrals() {
    let out = run("#include \"patterns.h\"
surface p() {
    float x = 1.4 * s - 0.2;
    Ci = color(filteredpulse(0.3, 0.6, x, 0.25), filteredstep(0.5, x, 0.2), filteredabs(x - 0.5, 0.3));
    Oi = color(filteredpulsetrain(0.15, 0.25, 3 * x, 0.1), filteredsmoothstep(0.2, 0.7, x, 0.3),
               smoothpulsetrain(0.1, 0.2, 0.3, 0.35, 0.5, x));
}");
    let pulse = |a: f64, b: f64, x: f64| if x >= a && x < b { 1.0 } else { 0.0 };
    for (s, t, ci, oi) in out {
        let x = 1.4 * s - 0.2;
        let want_c = [
            box_average(|y| pulse(0.3, 0.6, y), x, 0.25),
            box_average(|y| if y >= 0.5 { 1.0 } else { 0.0 }, x, 0.2),
            box_average(|y| (y - 0.5).abs(), x, 0.3),
        ];
        near(ci, want_c, 1e-3, "filteredpulse, filteredstep, filteredabs", s, t);
        // pulsetrain(edge, period, y) is 1 on [edge, period) of each period.
        let train = |y: f64| if y.rem_euclid(0.25) >= 0.15 { 1.0 } else { 0.0 };
        let m = |y: f64| y.rem_euclid(0.5);
        let sp = smoothstep(0.1, 0.2, m(x)) - smoothstep(0.3, 0.35, m(x));
        let want_o = [box_average(train, 3.0 * x, 0.1), box_average(|y| smoothstep(0.2, 0.7, y), x, 0.3), sp];
        near(oi, want_o, 1e-3, "filteredpulsetrain, filteredsmoothstep, smoothpulsetrain", s, t);
    }
}

#[test]
fn a_pulsetrain_with_its_edge_inside_the_period_averages_its_duty_cycle() {
    let out = run("#include \"patterns.h\"
surface p() {
    float x = 1.4 * s - 0.2;
    Ci = color(filteredpulsetrain(0.1, 0.25, 3 * x, 0.07), filteredpulsetrain(0.1, 0.25, x, 1.0),
               tilepattern(4 * s + 0.3, 3 * t + 0.3, 0.2, 0.2, 0.1, 0.1, x, x, x, x));
}");
    for (s, t, ci, _) in out {
        let x = 1.4 * s - 0.2;
        let train = |y: f64| if y.rem_euclid(0.25) >= 0.1 { 1.0 } else { 0.0 };
        // Tiles of width 1 with grooves 0.1 wide centred on the integers.
        let tile = |y: f64| if (y + 0.05).rem_euclid(1.0) >= 0.1 { 1.0 } else { 0.0 };
        let want = [
            box_average(train, 3.0 * x, 0.07),
            box_average(train, x, 1.0),
            box_average(tile, 4.0 * s + 0.3, 0.2) * box_average(tile, 3.0 * t + 0.3, 0.2),
        ];
        near(ci, want, 2e-3, "filteredpulsetrain, tilepattern", s, t);
    }
}

#[test]
fn fbm_of_one_octave_is_the_filtered_noise_it_is_built_from() {
    let out = run("#include \"noises.h\"
surface p() {
    point q = point(3.3 * s + 0.1, 2.1 * t - 0.4, 0.7);
    float fw = 0.3;
    float n1 = (2 * float noise(q) - 1) * (1 - smoothstep(0.2, 0.75, fw));
    float n2 = (2 * float noise(2 * q) - 1) * (1 - smoothstep(0.2, 0.75, 2 * fw));
    Ci = color(fBm(q, fw, 1, 2, 0.5) - n1, fBm(q, fw, 2, 2, 0.5) - (n1 + 0.5 * n2),
               turbulence(q, fw, 1, 2, 0.5) - filteredabs(n1, fw));
    vector v = vfBm(q, fw, 1, 2, 0.5) - (2 * vector noise(q) - 1) * (1 - smoothstep(0.2, 0.75, fw));
    Oi = color(length(v), fBm_default(q) - fBm(q, filterwidthp(q), 4, 2, 0.5),
               VLNoise(q, 0) - (2 * float noise(q) - 1));
}");
    for (s, t, ci, oi) in out {
        near(ci, [0.0; 3], 1e-6, "fBm, turbulence", s, t);
        near(oi, [0.0; 3], 1e-6, "vfBm, fBm_default, VLNoise", s, t);
    }
}

#[test]
fn voronoi_without_jitter_finds_the_nearest_cell_centres() {
    let out = run("#include \"noises.h\"
surface p() {
    point q = point(3.3 * s + 0.1, 2.1 * t - 0.4, 0.7);
    float f1, f2; point p1, p2;
    voronoi_f1f2_3d(q, 0, f1, p1, f2, p2);
    Ci = color(f1, distance(p1, q), f2);
    float g1, g2, s1, t1, s2, t2;
    voronoi_f1f2_2d(xcomp(q), ycomp(q), 0, g1, s1, t1, g2, s2, t2);
    float h1; point r1;
    voronoi_f1_3d(q, 0.8, h1, r1);
    Oi = color(g1, g2, step(h1, distance(r1, q) + 1e-5) * step(distance(r1, q), h1 + 1e-5));
}");
    for (s, t, ci, oi) in out {
        let q = [3.3 * s + 0.1, 2.1 * t - 0.4, 0.7];
        // Centres on the lattice (k + 0.5): the nearest is in q's own cell;
        // the second nearest is one step along the axis q is nearest a face on.
        let off: Vec<f64> = q.iter().map(|x| x - (x.floor() + 0.5)).collect();
        let f1 = off.iter().map(|d| d * d).sum::<f64>().sqrt();
        let grow = |k: usize| {
            let mut o = off.clone();
            o[k] = 1.0 - o[k].abs();
            o.iter().map(|x| x * x).sum::<f64>().sqrt()
        };
        let f2 = (0..3).map(grow).fold(f64::MAX, f64::min);
        near(ci, [f1, f1, f2], 1e-5, "voronoi_f1f2_3d", s, t);
        let f1_2 = (off[0] * off[0] + off[1] * off[1]).sqrt();
        let f2_2 = (0..2)
            .map(|k| {
                let mut o = [off[0], off[1]];
                o[k] = 1.0 - o[k].abs();
                (o[0] * o[0] + o[1] * o[1]).sqrt()
            })
            .fold(f64::MAX, f64::min);
        near(oi, [f1_2, f2_2, 1.0], 1e-5, "voronoi_f1f2_2d, voronoi_f1_3d", s, t);
    }
}

#[test]
fn raysphere_gives_the_two_roots_ahead_or_the_one() {
    let out = run("#include \"raysphere.h\"
surface p() {
    float a0, a1, b0, b1, c0, c1;
    float na = raysphere(point(s, 0, -3), vector(0, 0, 1), 1, 1e-4, a0, a1);
    float nb = raysphere(point(0, 0, 0), vector(0, 0, 1), 1, 1e-4, b0, b1);
    float nc = raysphere(point(0, 2, -3), vector(0, 0, 1), 1, 1e-4, c0, c1);
    Ci = color(na, a0, a1);
    Oi = color(nb, b0, nc);
}");
    for (s, t, ci, oi) in out {
        let h = (1.0 - s * s).sqrt();
        if s < 1.0 - 1e-6 {
            near(ci, [2.0, 3.0 - h, 3.0 + h], 1e-5, "raysphere ahead", s, t);
        }
        near(oi, [1.0, 1.0, 0.0], 1e-6, "raysphere inside, missing", s, t);
    }
}

#[test]
fn pshad_scales_the_shading_point_and_project_maps_planes_and_spheres() {
    let out = run("#include \"pshad.h\"
#include \"project.h\"
surface p(PSHAD_PARAMS(\"current\", 2.5)) {
    GET_PSHAD;
    float ss, tt, ds, dt, a, b, c, d;
    ProjectTo2D(\"planar\", P, \"current\", matrix 1, ss, tt, ds, dt);
    spherical_projection(point(-1, 0, 0), a, b, c, d);
    Ci = color(xcomp(Pshad) - 2.5 * s, ss - s, tt - t) + 0 * dPshad;
    float e, f;
    spherical_projection(point(0, 0, 1), e, f, c, d);
    Oi = color(a, b, f);
    // A matrix from a float array, row by row: row 3 is the translation.
    float m[16] = {1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  2, 3, 4, 1};
    point moved = transform(array_to_mx(m), point(1, 1, 1));
    if (moved != point(3, 4, 5) || comp(array_to_mx(m), 3, 1) != 3) {
        Oi = 0;
    }
}");
    for (s, t, ci, oi) in out {
        near(ci, [0.0; 3], 1e-6, "GET_PSHAD, ProjectTo2D planar", s, t);
        // -x is the seam (longitude 0 or 1) on the equator; +z the top.
        assert!(oi[0].abs() < 1e-6 || (oi[0] - 1.0).abs() < 1e-6, "longitude of -x: {oi:?}");
        near([oi[1], oi[2], 0.0], [0.5, 1.0, 0.0], 1e-6, "latitudes", s, t);
    }
}

#[test]
fn displace_moves_p_by_amp_along_the_direction() {
    let out = run("#include \"displace.h\"
surface p() {
    point P0 = P;
    normal Nn = Displace(normalize(N), \"current\", 0.3, 1);
    Ci = color(P - P0);
    Oi = color(Nn);
}");
    for (s, t, ci, oi) in out {
        near(ci, [0.0, 0.0, 0.3], 1e-6, "Displace moves P", s, t);
        near(oi, [0.0, 0.0, 1.0], 1e-5, "Displace's normal on a plane", s, t);
    }
}

#[test]
fn rmannotes_gives_its_tiles_fuzzy_sets_and_turns() {
    let out = run("#include \"rmannotes.h\"
surface p() {
    float x, y;
    rotate2d(s, t, radians(90), 0.5, 0.5, x, y);
    Ci = color(pulse(0.3, 0.7, 0.1, s), repeat(s, 3) + 10 * whichtile(s, 3), union(s, t));
    Oi = color(difference(s, t) + 10 * boxstep(0.25, 0.75, t), x, y);
}");
    for (s, t, ci, oi) in out {
        let pulse = smoothstep(0.2, 0.3, s) - smoothstep(0.6, 0.7, s);
        let tile = (s * 3.0).floor();
        near(ci, [pulse, s * 3.0 - tile + 10.0 * tile, s + t - s * t], 1e-5, "pulse, repeat, union", s, t);
        let boxstep = ((t - 0.25) / 0.5).clamp(0.0, 1.0);
        // A quarter turn about (0.5, 0.5) takes (s, t) to (1 - t, s).
        near(oi, [s - s * t + 10.0 * boxstep, 1.0 - t, s], 1e-5, "difference, boxstep, rotate2d", s, t);
    }
}

#[test]
fn shadingnormal_is_the_unit_normal_faced_against_i() {
    // The probe's I is 0 (no camera), so faceforward keeps the normal and
    // shadingnormal gives it unit length.
    let out = run("#include \"normals.h\"
surface p() { Ci = color(shadingnormal(normal(2, 2, 1))); }");
    for (s, t, ci, _) in out {
        near(ci, [2.0 / 3.0, 2.0 / 3.0, 1.0 / 3.0], 1e-6, "shadingnormal", s, t);
    }
}
