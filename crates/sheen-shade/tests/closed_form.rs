//! Shading on hand-built grids, checked against the closed form of each
//! illumination model (ARCHITECTURE.md, Testing).

use sheen_diag::{CollectingReporter, SourceMap};
use sheen_math::{Color, Matrix, Vec3};
use sheen_rsl::{compile, CompileOptions, ParamOverride, ParamValue, ShaderProgram};
use sheen_shade::{Global, Grid, GridShaders, ObjectInfo, ShaderBinding, ShadingContext, ShadingEnv};
use std::sync::Arc;

fn shader(source: &str) -> Arc<ShaderProgram> {
    let map = SourceMap::new();
    let file = map.add("test.sl", source);
    let (prog, diags) = compile(&map, file, &CompileOptions::default());
    assert!(!diags.has_errors(), "{}", diags.render(&map));
    prog.expect("a shader")
}

fn standard(name: &str) -> Arc<ShaderProgram> {
    let path = format!("{}/../../shaders/{name}.sl", env!("CARGO_MANIFEST_DIR"));
    shader(&std::fs::read_to_string(path).unwrap())
}

fn set(prog: &ShaderProgram, name: &str, v: &[f32]) -> ParamOverride {
    let (index, _) = prog.param(name).unwrap_or_else(|| panic!("no parameter {name}"));
    ParamOverride { index, value: ParamValue::Floats(v.to_vec()) }
}

/// A grid of points on the visible half of a unit sphere centred 1000 units
/// down +z, seen by an orthographic camera: point (x, y) has normal
/// (x, y, −√(1−x²−y²)).
fn sphere_grid(k: usize) -> (Grid, Vec<Vec3>) {
    let mut g = Grid::new(k, k);
    let mut normals = vec![];
    for j in 0..k {
        for i in 0..k {
            let x = -0.85 + 1.7 * i as f32 / (k - 1) as f32;
            let y = -0.85 + 1.7 * j as f32 / (k - 1) as f32;
            let r2 = (x * x + y * y).min(0.999);
            let n = Vec3::new(x, y, -(1.0 - r2).sqrt());
            let idx = j * k + i;
            g.set3(Global::P, idx, n + Vec3::new(0.0, 0.0, 1000.0));
            g.set3(Global::N, idx, n);
            g.set3(Global::Ng, idx, n);
            normals.push(n);
        }
    }
    g.fill1(Global::du, 1.0 / (k - 1) as f32);
    g.fill1(Global::dv, 1.0 / (k - 1) as f32);
    (g, normals)
}

fn shade(grid: &mut Grid, surface: ShaderBinding, lights: &[ShaderBinding]) -> Vec<String> {
    let reporter = CollectingReporter::default();
    let env = ShadingEnv {
        world_to_camera: Matrix::IDENTITY,
        camera_to_screen: Matrix::orthographic(0.1, 10000.0),
        screen_to_ndc: Matrix::IDENTITY,
        ndc_to_raster: Matrix::IDENTITY,
        coordinate_systems: &[],
        orthographic: true,
        clipping: (0.1, 10000.0),
        ..ShadingEnv::new(&reporter)
    };
    let object = ObjectInfo { name: "sphere".into(), ..Default::default() };
    let shaders = GridShaders { surface: Some(surface), lights, ..Default::default() };
    ShadingContext::new().shade(&env, &object, grid, &shaders);
    reporter.take().into_iter().map(|d| d.message).collect()
}

fn binding<'a>(p: &'a ShaderProgram, o: &'a [ParamOverride]) -> ShaderBinding<'a> {
    ShaderBinding { program: p, overrides: o, shader_to_world: Matrix::IDENTITY }
}

fn max_error(grid: &Grid, expected: impl Fn(usize) -> Color) -> f32 {
    (0..grid.len())
        .map(|i| {
            let (c, e) = (grid.color(Global::Ci, i), expected(i));
            (c.r - e.r).abs().max((c.g - e.g).abs()).max((c.b - e.b).abs())
        })
        .fold(0.0, f32::max)
}

#[test]
fn plastic_under_ambient_and_distant_light() {
    let (plastic, amb, dist) = (standard("plastic"), standard("ambientlight"), standard("distantlight"));
    let surf = [
        set(&plastic, "Ka", &[1.0]),
        set(&plastic, "Kd", &[0.6]),
        set(&plastic, "Ks", &[0.4]),
        set(&plastic, "roughness", &[0.2]),
    ];
    let a = [set(&amb, "intensity", &[0.2])];
    let d = [
        set(&dist, "intensity", &[0.8]),
        set(&dist, "from", &[1.0, 0.0, 0.0]),
        set(&dist, "to", &[0.0, 0.0, 0.0]),
    ];
    let (mut grid, normals) = sphere_grid(17);
    let cs = Color::new(1.0, 0.5, 0.25);
    for i in 0..grid.len() {
        grid.set_color(Global::Cs, i, cs);
    }
    let lights = [binding(&amb, &a), binding(&dist, &d)];
    let warnings = shade(&mut grid, binding(&plastic, &surf), &lights);
    assert!(warnings.is_empty(), "{warnings:?}");
    let l = Vec3::new(1.0, 0.0, 0.0);
    let v = Vec3::new(0.0, 0.0, -1.0);
    let h = (l + v).normalize();
    let err = max_error(&grid, |i| {
        let n = normals[i].normalize();
        let diffuse = 0.8 * n.dot(l).max(0.0);
        let spec = 0.8 * n.dot(h).max(0.0).powf(8.0 / 0.2) * if n.dot(l) >= 0.0 { 1.0 } else { 0.0 };
        cs * (0.2 + 0.6 * diffuse) + Color::grey(0.4 * spec)
    });
    assert!(err < 1e-4, "max error {err}");
}

#[test]
fn metal_is_the_tinted_highlight_of_every_light_with_opacity() {
    let (metal, amb, dist, point) =
        (standard("metal"), standard("ambientlight"), standard("distantlight"), standard("pointlight"));
    let surf = [set(&metal, "Ka", &[0.5]), set(&metal, "Ks", &[0.9]), set(&metal, "roughness", &[0.25])];
    let a = [set(&amb, "intensity", &[0.1])];
    let d =
        [set(&dist, "intensity", &[0.7]), set(&dist, "from", &[0.0, 1.0, 0.0]), set(&dist, "to", &[0.0; 3])];
    let from = Vec3::new(-2.0, 0.5, 997.0);
    let pl = [set(&point, "intensity", &[6.0]), set(&point, "from", &from.to_array())];
    let (mut grid, normals) = sphere_grid(15);
    let (cs, os) = (Color::new(0.9, 0.6, 0.2), Color::new(0.5, 0.75, 1.0));
    for i in 0..grid.len() {
        grid.set_color(Global::Cs, i, cs);
        grid.set_color(Global::Os, i, os);
    }
    let lights = [binding(&amb, &a), binding(&dist, &d), binding(&point, &pl)];
    let warnings = shade(&mut grid, binding(&metal, &surf), &lights);
    assert!(warnings.is_empty(), "{warnings:?}");
    let v = Vec3::new(0.0, 0.0, -1.0);
    let lobe = |n: Vec3, l: Vec3| {
        let l = l.normalize();
        if n.dot(l) < 0.0 {
            return 0.0;
        }
        n.dot((l + v).normalize()).max(0.0).powf(8.0 / 0.25)
    };
    let err = max_error(&grid, |i| {
        let n = normals[i].normalize();
        let p = normals[i] + Vec3::new(0.0, 0.0, 1000.0);
        let spec =
            0.7 * lobe(n, Vec3::new(0.0, 1.0, 0.0)) + 6.0 / (from - p).length_squared() * lobe(n, from - p);
        os * cs * (Color::grey(0.5 * 0.1) + Color::grey(0.9 * spec))
    });
    assert!(err < 1e-4, "max error {err}");
    for i in 0..grid.len() {
        assert_eq!(grid.color(Global::Oi, i), os);
    }
}

#[test]
fn constant_is_the_surface_colour_times_opacity_whatever_the_lights() {
    let (constant, dist) = (standard("constant"), standard("distantlight"));
    let (mut grid, _) = sphere_grid(9);
    for i in 0..grid.len() {
        let f = i as f32 / grid.len() as f32;
        grid.set_color(Global::Cs, i, Color::new(f, 1.0 - f, 0.5));
        grid.set_color(Global::Os, i, Color::new(0.25, 0.5, f));
    }
    let warnings = shade(&mut grid, binding(&constant, &[]), &[binding(&dist, &[])]);
    assert!(warnings.is_empty(), "{warnings:?}");
    let err = max_error(&grid, |i| {
        let f = i as f32 / grid.len() as f32;
        Color::new(f * 0.25, (1.0 - f) * 0.5, 0.5 * f)
    });
    assert_eq!(err, 0.0);
}

/// The standard atmospheres over a constant surface: Ci and Oi mixed
/// toward the background and white by the fraction each one's formula
/// gives (rsl.md §13). The camera is orthographic: I = (0, 0, Pz).
#[test]
fn fog_and_depthcue_mix_toward_the_background_by_distance_and_depth() {
    let constant = standard("constant");
    let (fog, depthcue) = (standard("fog"), standard("depthcue"));
    let bg = Color::new(0.2, 0.4, 0.6);
    let fog_params = [set(&fog, "distance", &[800.0]), set(&fog, "background", &[0.2, 0.4, 0.6])];
    let cue_params = [
        set(&depthcue, "mindistance", &[0.0999]),
        set(&depthcue, "maxdistance", &[0.09998]),
        set(&depthcue, "background", &[0.2, 0.4, 0.6]),
    ];
    let fraction_fog = |pz: f32| 1.0 - (-pz / 800.0).exp();
    // depth(P) = (Pz − near)/(far − near) for clipping 0.1 to 10000.
    let fraction_cue = |pz: f32| (((pz - 0.1) / 9999.9 - 0.0999) / (0.09998 - 0.0999)).clamp(0.0, 1.0);
    for (volume, params, fraction) in [
        (&fog, &fog_params[..], &fraction_fog as &dyn Fn(f32) -> f32),
        (&depthcue, &cue_params[..], &fraction_cue),
    ] {
        let (mut grid, normals) = sphere_grid(11);
        let (cs, os) = (Color::new(0.9, 0.5, 0.1), Color::new(0.5, 0.5, 0.5));
        for i in 0..grid.len() {
            grid.set_color(Global::Cs, i, cs);
            grid.set_color(Global::Os, i, os);
        }
        let reporter = CollectingReporter::default();
        let env = ShadingEnv {
            camera_to_screen: Matrix::orthographic(0.1, 10000.0),
            orthographic: true,
            clipping: (0.1, 10000.0),
            ..ShadingEnv::new(&reporter)
        };
        let shaders = GridShaders {
            surface: Some(binding(&constant, &[])),
            atmosphere: Some(binding(volume, params)),
            ..Default::default()
        };
        ShadingContext::new().shade(&env, &ObjectInfo::default(), &mut grid, &shaders);
        assert!(reporter.take().is_empty());
        let mut fractions = vec![];
        for (i, n) in normals.iter().enumerate() {
            let d = fraction(1000.0 + n.z);
            fractions.push(d);
            let mix = |a: Color, b: Color| a * (1.0 - d) + b * d;
            let (ci, oi) = (grid.color(Global::Ci, i), grid.color(Global::Oi, i));
            let (want_ci, want_oi) = (mix(os * cs, bg), mix(os, Color::grey(1.0)));
            for (got, want) in [(ci, want_ci), (oi, want_oi)] {
                let err = (got.r - want.r).abs().max((got.g - want.g).abs()).max((got.b - want.b).abs());
                assert!(err < 2e-3, "{}: point {i}, fraction {d}: {got:?} vs {want:?}", volume.name);
            }
        }
        // Both shaders reach well into their ranges over the sphere.
        let (lo, hi) = fractions.iter().fold((1.0f32, 0.0f32), |(lo, hi), &d| (lo.min(d), hi.max(d)));
        assert!(hi - lo > 0.3 || volume.name == "fog", "{}: {lo}..{hi}", volume.name);
        assert!(lo > 0.5 || volume.name == "depthcue", "fog: {lo}");
    }
}

#[test]
fn matte_under_a_point_light_falls_off_with_the_square_of_distance() {
    let (matte, point) = (standard("matte"), standard("pointlight"));
    let from = Vec3::new(3.0, 1.0, 997.0);
    let pl = [set(&point, "intensity", &[5.0]), set(&point, "from", &from.to_array())];
    let (mut grid, normals) = sphere_grid(13);
    let warnings = shade(&mut grid, binding(&matte, &[]), &[binding(&point, &pl)]);
    assert!(warnings.is_empty(), "{warnings:?}");
    let err = max_error(&grid, |i| {
        let p = normals[i] + Vec3::new(0.0, 0.0, 1000.0);
        let to_light = from - p;
        let d = 5.0 / to_light.length_squared() * normals[i].normalize().dot(to_light.normalize()).max(0.0);
        Color::grey(d)
    });
    assert!(err < 1e-4, "max error {err}");
}

#[test]
fn spotlight_cone_and_beam_distribution() {
    let (matte, spot) = (standard("matte"), standard("spotlight"));
    let from = Vec3::new(0.0, 0.0, 990.0);
    let sl = [
        set(&spot, "intensity", &[100.0]),
        set(&spot, "from", &from.to_array()),
        set(&spot, "to", &[0.0, 0.0, 1000.0]),
        set(&spot, "coneangle", &[0.05]),
        set(&spot, "conedeltaangle", &[0.02]),
    ];
    let (mut grid, normals) = sphere_grid(21);
    shade(&mut grid, binding(&matte, &[]), &[binding(&spot, &sl)]);
    let axis = Vec3::new(0.0, 0.0, 1.0);
    let smooth = |a: f32, b: f32, x: f32| {
        if x < a {
            0.0
        } else if x >= b {
            1.0
        } else {
            let t = (x - a) / (b - a);
            t * t * (3.0 - 2.0 * t)
        }
    };
    let err = max_error(&grid, |i| {
        let p = normals[i] + Vec3::new(0.0, 0.0, 1000.0);
        let l = p - from;
        let cosangle = l.normalize().dot(axis);
        if cosangle < 0.05f32.cos() {
            return Color::BLACK;
        }
        let atten = cosangle.powf(2.0) / l.length_squared() * smooth(0.05f32.cos(), 0.03f32.cos(), cosangle);
        Color::grey(100.0 * atten * normals[i].normalize().dot(-l.normalize()).max(0.0))
    });
    assert!(err < 1e-4, "max error {err}");
}

#[test]
fn user_functions_with_extern_and_varying_control_flow() {
    // Wrapped diffuse written the chapter's way: a function with extern
    // globals, an illuminance cone wider than a hemisphere, a varying if.
    let wrap = shader(
        r#"
        color wrapdiffuse(normal Nn; float wrap; float gam) {
            extern point P;
            color C = 0;
            illuminance (P, Nn, acos(1 - wrap)) {
                float d = (normalize(L) . Nn - (1 - wrap)) / wrap;
                if (d > 0)
                    C += Cl * pow(clamp(d, 0, 1), gam);
            }
            return C;
        }
        surface wrapped(float wrap = 1.5; float gam = 2;) {
            normal Nf = faceforward(normalize(N), I);
            Oi = Os;
            Ci = Os * Cs * wrapdiffuse(Nf, wrap, gam);
        }"#,
    );
    let dist = standard("distantlight");
    let d = [set(&dist, "from", &[1.0, 0.0, 0.0]), set(&dist, "to", &[0.0, 0.0, 0.0])];
    let (mut grid, normals) = sphere_grid(15);
    let warnings = shade(&mut grid, binding(&wrap, &[]), &[binding(&dist, &d)]);
    assert!(warnings.is_empty(), "{warnings:?}");
    let err = max_error(&grid, |i| {
        let n = normals[i].normalize();
        let x = ((n.x - (1.0 - 1.5)) / 1.5).clamp(0.0, 1.0);
        let inside = n.x >= (1.0f32 - 1.5).clamp(-1.0, 1.0).acos().cos() - 1e-6;
        Color::grey(if inside && x > 0.0 { x.powf(2.0) } else { 0.0 })
    });
    assert!(err < 1e-4, "max error {err}");
}

/// The chapter's bias function, as printed (it is correct).
const BIAS: &str = "float biasFunc(float t; float a;) { return pow(t, -(log(a)/log(2))); }\n";

fn bias(t: f32, a: f32) -> f32 {
    t.powf(-(a.ln() / 2f32.ln()))
}

#[test]
fn the_chapters_biased_diffuse_corrected() {
    // The listing of seed/ with its typos mended: `{` opens the loop body,
    // `Ln` is normalize(L), `Nn` is declared, the `;` is there, and the
    // light colour weights the sum.
    for b in [0.3f32, 0.5, 0.8] {
        let src = format!(
            "{BIAS}
            color bdiff (float bias;)
            {{
                color C = 0;
                extern point P;
                extern normal N;
                illuminance (P, N, PI/2)
                {{
                    extern vector L;
                    vector Ln = normalize(L);
                    normal Nn = normalize(N);
                    float cos_theta_i = Ln.Nn;
                    C += Cl * biasFunc(cos_theta_i,bias);
                }}
                return C;
            }}
            surface biased(float bias = 0.5;) {{ Oi = Os; Ci = Os * Cs * bdiff(bias); }}"
        );
        let prog = shader(&src);
        let dist = standard("distantlight");
        let d = [set(&dist, "from", &[1.0, 0.0, 0.0]), set(&dist, "to", &[0.0, 0.0, 0.0])];
        let over = [set(&prog, "bias", &[b])];
        let (mut grid, normals) = sphere_grid(15);
        let warnings = shade(&mut grid, binding(&prog, &over), &[binding(&dist, &d)]);
        assert!(warnings.is_empty(), "{warnings:?}");
        let err = max_error(&grid, |i| {
            let c = normals[i].normalize().x;
            Color::grey(if c >= 0.0 { bias(c, b) } else { 0.0 })
        });
        assert!(err < 1e-4, "bias {b}: max error {err}");
    }
}

#[test]
fn the_chapters_schlick_fresnel_corrected() {
    // The cut-off line restored: Kr = eta + (1-eta)*pow(1-dotnv,5).
    let src = format!(
        "{BIAS}
        color FresnelSchlickFunc(float bias;float eta;float Kfr)
        {{
            color C = 0;
            extern normal N;
            extern vector I;
            normal Nn = normalize(N);
            vector Vn = -normalize(I);
            float dotnv = abs(Nn.Vn);
            float Kr = eta + (1-eta)*pow(1-dotnv,5);
            Kr = Kfr*biasFunc(Kr,bias);
            C = color(Kr,Kr,Kr);
            return C;
        }}
        surface schlick(float bias = 0.5; float eta = 0.04; float Kfr = 1;)
        {{ Oi = Os; Ci = FresnelSchlickFunc(bias, eta, Kfr); }}"
    );
    let prog = shader(&src);
    for (eta, b) in [(0.04f32, 0.5f32), (0.2, 0.7)] {
        let over = [set(&prog, "eta", &[eta]), set(&prog, "bias", &[b])];
        let (mut grid, normals) = sphere_grid(15);
        shade(&mut grid, binding(&prog, &over), &[]);
        let err = max_error(&grid, |i| {
            let dotnv = normals[i].normalize().dot(Vec3::new(0.0, 0.0, -1.0)).abs();
            Color::grey(bias(eta + (1.0 - eta) * (1.0 - dotnv).powi(5), b))
        });
        assert!(err < 1e-4, "eta {eta}: max error {err}");
    }
}

#[test]
fn a_smoothstep_thresholded_glossy_highlight() {
    // Gritz and Apodaca's LocIllumGlossy, as the chapter derives Glossy().
    let prog = shader(
        "color Glossy(normal Nn; vector V; float roughness, sharpness)
        {
            color C = 0;
            float w = .18 * (1 - sharpness);
            extern point P;
            illuminance (P, Nn, PI/2) {
                vector H = normalize(normalize(L) + V);
                C += Cl * smoothstep(.72 - w, .72 + w, pow(max(0, Nn.H), 1/roughness));
            }
            return C;
        }
        surface glossy(float roughness = 0.1, sharpness = 0.5;)
        { Oi = Os; Ci = Glossy(normalize(N), -normalize(I), roughness, sharpness); }",
    );
    let dist = standard("distantlight");
    let d = [set(&dist, "from", &[1.0, 0.0, -1.0]), set(&dist, "to", &[0.0, 0.0, 0.0])];
    let smooth = |a: f32, b: f32, x: f32| {
        if x < a {
            0.0
        } else if x >= b {
            1.0
        } else {
            let t = (x - a) / (b - a);
            t * t * (3.0 - 2.0 * t)
        }
    };
    for (r, s) in [(0.1f32, 0.5f32), (0.2, 0.9)] {
        let over = [set(&prog, "roughness", &[r]), set(&prog, "sharpness", &[s])];
        let (mut grid, normals) = sphere_grid(25);
        shade(&mut grid, binding(&prog, &over), &[binding(&dist, &d)]);
        let l = Vec3::new(1.0, 0.0, -1.0).normalize();
        let h = (l + Vec3::new(0.0, 0.0, -1.0)).normalize();
        let w = 0.18 * (1.0 - s);
        let err = max_error(&grid, |i| {
            let n = normals[i].normalize();
            if n.dot(l) < 0.0 {
                return Color::BLACK;
            }
            Color::grey(smooth(0.72 - w, 0.72 + w, n.dot(h).max(0.0).powf(1.0 / r)))
        });
        assert!(err < 1e-4, "roughness {r}, sharpness {s}: max error {err}");
    }
}

#[test]
fn kajiya_kay_hair_along_the_fibre() {
    // Fibre points along v with the tangent T = dPdv in a fixed direction,
    // lit by a distant light; the standard `hair` shader against the
    // Kajiya–Kay formulas of illumination.h.
    let hair = standard("hair");
    let dist = standard("distantlight");
    let from = Vec3::new(0.3, 1.0, -0.8);
    let d = [set(&dist, "from", &from.to_array()), set(&dist, "to", &[0.0, 0.0, 0.0])];
    let over = [set(&hair, "Ka", &[0.0]), set(&hair, "shine", &[12.0])];
    let k = 9;
    let mut grid = Grid::new(2, k);
    let mut tangents = vec![];
    for j in 0..k {
        for i in 0..2 {
            let idx = j * 2 + i;
            let t = Vec3::new(1.0, 0.2 * j as f32, 0.1).normalize();
            grid.set3(Global::P, idx, Vec3::new(i as f32 * 0.01, j as f32 * 0.1, 10.0));
            grid.set3(Global::dPdv, idx, t * 3.0);
            grid.set3(Global::N, idx, Vec3::new(0.0, 0.0, -1.0));
            grid.set3(Global::Ng, idx, Vec3::new(0.0, 0.0, -1.0));
            grid.set1(Global::v, idx, j as f32 / (k - 1) as f32);
            tangents.push(t);
        }
    }
    shade(&mut grid, binding(&hair, &over), &[binding(&dist, &d)]);
    let l = from.normalize();
    let (root, tip) = (Color::new(0.25, 0.15, 0.08), Color::new(0.8, 0.6, 0.35));
    let err = max_error(&grid, |idx| {
        let t = tangents[idx];
        // The test camera is orthographic: V is -z everywhere.
        let v = Vec3::new(0.0, 0.0, -1.0);
        let (tl, tv) = (t.dot(l), t.dot(v));
        let (sinl, sinv) = ((1.0 - tl * tl).max(0.0).sqrt(), (1.0 - tv * tv).max(0.0).sqrt());
        let vv = grid.get1(Global::v, idx);
        let base = root * (1.0 - vv) + tip * vv;
        base * (0.6 * sinl) + Color::grey(0.35 * (sinl * sinv - tl * tv).max(0.0).powf(12.0))
    });
    assert!(err < 1e-4, "max error {err}");
}
