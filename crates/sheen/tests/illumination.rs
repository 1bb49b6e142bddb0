//! The chapter's illumination models (shaders/illumination.h and the
//! shaders built on it), rendered on the closed-form sphere and compared
//! with their formulas at every pixel.

mod common;

use common::*;

/// A distant light of intensity 1 whose light travels from `from` to the
/// origin, so L (toward the light) is `from` normalized.
fn light(from: [f64; 3]) -> String {
    format!(r#"LightSource "distantlight" 1 "from" [{} {} {}] "to" [0 0 0]"#, from[0], from[1], from[2])
}

fn bias(t: f64, a: f64) -> f64 {
    t.powf(-(a.ln() / 2f64.ln()))
}

fn smoothstep(a: f64, b: f64, x: f64) -> f64 {
    if x < a {
        0.0
    } else if x >= b {
        1.0
    } else {
        let t = (x - a) / (b - a);
        t * t * (3.0 - 2.0 * t)
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn check(name: &str, err: [f64; 3], bound: f64) {
    eprintln!("{name}: mean absolute error per channel {err:?}");
    assert!(err.iter().all(|&e| e < bound), "{name}: mean absolute error per channel {err:?}");
}

#[test]
fn wrapped_diffuse_wraps_past_the_terminator() {
    let l = [1.0, 0.0, 0.0];
    for (wrap, gam) in [(1.0, 1.0), (1.5, 1.0), (2.0, 1.0), (1.5, 2.0), (2.0, 2.0)] {
        let world = format!(
            r#"{}
Surface "wrapdiffuse" "Ka" [0] "Kd" [1] "wrap" [{wrap}] "gam" [{gam}]"#,
            light(l)
        );
        let pixels = render(&format!("wrap-{wrap}-{gam}"), &world);
        let err = mean_error(&pixels, 0.88, |n| {
            let d = ((dot(n, l) - (1.0 - wrap)) / wrap).clamp(0.0, 1.0);
            [d.powf(gam); 3]
        });
        check(&format!("wrap {wrap} gam {gam}"), err, 0.01);
    }
}

#[test]
fn biased_diffuse_remaps_the_falloff() {
    let l = normalize([1.0, 0.3, -0.5]);
    for b in [0.3, 0.5, 0.8] {
        let world = format!(
            r#"{}
Surface "biaseddiffuse" "Ka" [0] "Kd" [1] "bias" [{b}]"#,
            light(l)
        );
        let pixels = render(&format!("bias-{b}"), &world);
        let err = mean_error(&pixels, 0.88, |n| [if dot(n, l) >= 0.0 { bias(dot(n, l), b) } else { 0.0 }; 3]);
        check(&format!("bias {b}"), err, 0.01);
    }
}

/// The chapter's glossy surface (roughness `r`, sharpness `s`) under a
/// distant light from the viewer's upper right, rendered on the sphere,
/// with its formula as a function of the normal.
fn glossy(r: f64, s: f64, name: &str) -> (Vec<[f64; 3]>, impl Fn([f64; 3]) -> [f64; 3]) {
    let l = normalize([1.0, 0.0, -1.0]);
    let h = normalize([l[0], l[1], l[2] - 1.0]);
    let world = format!(
        r#"{}
Surface "glossy" "Ka" [0] "Kd" [0] "Ks" [1] "roughness" [{r}] "sharpness" [{s}]"#,
        light(l)
    );
    let pixels = render(&format!("{name}-{r}-{s}"), &world);
    let w = 0.18 * (1.0 - s);
    let model = move |n: [f64; 3]| {
        let v = if dot(n, l) >= 0.0 {
            smoothstep(0.72 - w, 0.72 + w, dot(n, h).max(0.0).powf(1.0 / r))
        } else {
            0.0
        };
        [v; 3]
    };
    (pixels, model)
}

#[test]
fn the_glossy_highlight_is_flat_topped() {
    for (r, s) in [(0.1, 0.5), (0.2, 0.9)] {
        let (pixels, model) = glossy(r, s, "glossy");
        check(&format!("glossy {r} {s}"), mean_error(&pixels, 0.88, model), 0.01);
    }
}

/// The chapter's flat glossy spot stays where its formula puts it with
/// the default `ShadingInterpolation` ("constant"): each micropolygon is
/// shaded at its centre, so the spot's edge neither grows nor shifts by
/// half a micropolygon (pixels compared with the formula averaged over
/// each pixel, as the box filter averages).
#[test]
fn the_glossy_spot_sits_where_its_formula_puts_it_by_default() {
    for (r, s) in [(0.1, 0.5), (0.2, 0.9), (0.05, 1.0)] {
        let (pixels, model) = glossy(r, s, "glossy-spot");
        let errors = pixel_errors(&pixels, 0.95, model);
        let mean = errors.iter().sum::<f64>() / errors.len() as f64;
        let p98 = errors[errors.len() * 98 / 100];
        eprintln!(
            "glossy {r} {s}: mean {mean:.4}, 98th percentile {p98:.4}, largest {:.4}",
            errors[errors.len() - 1]
        );
        assert!(mean < 0.01 && p98 < 0.05, "glossy {r} {s}: mean {mean}, 98th percentile {p98}");
    }
}

#[test]
fn schlicks_fresnel_brightens_the_rim() {
    for (eta, b) in [(0.04, 0.5), (0.2, 0.5), (0.04, 0.3)] {
        let world = format!(r#"Surface "fresnelschlick" "Ka" [0] "Kd" [0] "eta" [{eta}] "bias" [{b}]"#);
        let pixels = render(&format!("fresnel-{eta}-{b}"), &world);
        let err = mean_error(&pixels, 0.88, |n| {
            let dotnv = n[2].abs();
            [bias(eta + (1.0 - eta) * (1.0 - dotnv).powi(5), b); 3]
        });
        check(&format!("fresnel eta {eta} bias {b}"), err, 0.01);
    }
    // A refractive index instead: 1.5 is eta 0.04.
    let a = render("fresnel-ior", r#"Surface "fresnelschlick" "Ka" [0] "Kd" [0] "ior" [1.5] "eta" [0.9]"#);
    let b = render("fresnel-eta", r#"Surface "fresnelschlick" "Ka" [0] "Kd" [0] "eta" [0.04]"#);
    assert_eq!(a, b);
}

#[test]
fn wards_highlight_is_stretched_along_u() {
    let l = normalize([1.0, 0.5, -1.0]);
    let v = [0.0, 0.0, -1.0];
    let (ax, ay) = (0.15, 0.45);
    let world = format!(
        r#"{}
Surface "anisotropic" "Ka" [0] "Kd" [0] "Ks" [1] "xroughness" [{ax}] "yroughness" [{ay}]"#,
        light(l)
    );
    let pixels = render("ward", &world);
    let model = |n: [f64; 3]| {
        // The sphere's u direction (its longitude lines) at normal n.
        let x = normalize([-n[1], n[0], 0.0]);
        let y = cross(n, x);
        let (cos_i, cos_r) = (dot(l, n), dot(n, v).clamp(1e-4, 1.0));
        if cos_i <= 0.0 {
            return [0.0; 3];
        }
        let h = normalize([l[0] + v[0], l[1] + v[1], l[2] + v[2]]);
        let (hx, hy) = (dot(h, x) / ax, dot(h, y) / ay);
        let lobe = (-2.0 * (hx * hx + hy * hy) / (1.0 + dot(h, n))).exp();
        [cos_i * lobe / (4.0 * ax * ay * (cos_i * cos_r).sqrt()); 3]
    };
    // The sphere's pole faces the camera; around it the u direction turns
    // quickly (and at it, it is undefined): compare outside it.
    check("ward", mean_error_between(&pixels, 0.15, 0.88, model), 0.01);
}

#[test]
fn hair_on_a_single_straight_curve() {
    // One cubic curve, straight from (-0.8, -0.5) to (0.8, 0.5), a wide
    // ribbon facing the camera: its tangent dPdv is the same everywhere,
    // so every pixel inside it has the one Kajiya-Kay value.
    let from = [0.3, 1.0, -0.8];
    let dir = normalize([1.6, 1.0, 0.0]);
    let control_points = "-0.8 -0.5 0  -0.2667 -0.1667 0  0.2667 0.1667 0  0.8 0.5 0";
    let work = scratch("hair");
    let image = work.join("out.png");
    let rib = format!(
        r#"Format {SIZE} {SIZE} 1
ScreenWindow -{HALF_WIDTH} {HALF_WIDTH} -{HALF_WIDTH} {HALF_WIDTH}
Projection "orthographic"
PixelSamples 4 4
PixelFilter "box" 1 1
Quantize "rgba" 255 0 255 0
Display "{}" "png" "rgb"
WorldBegin
{}
Surface "hair" "Ka" [0] "shine" [12] "rootcolor" [1 1 1] "tipcolor" [1 1 1]
Translate 0 0 10
Basis "bezier" 3 "bezier" 3
Curves "cubic" [4] "nonperiodic" "P" [{control_points}] "constantwidth" [0.4]
WorldEnd
"#,
        image.display(),
        light(from)
    );
    let rib_path = work.join("scene.rib");
    std::fs::write(&rib_path, rib).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sheen"))
        .arg("render")
        .arg(&rib_path)
        .env("SHEEN_SHADER_CACHE", "off")
        .output()
        .unwrap();
    assert!(out.status.success() && out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
    let pixels = read_png(&image);
    let _ = std::fs::remove_dir_all(&work);
    let l = normalize(from);
    let v = [0.0, 0.0, -1.0];
    let (tl, tv) = (dot(dir, l), dot(dir, v));
    let (sinl, sinv) = ((1.0 - tl * tl).sqrt(), (1.0 - tv * tv).sqrt());
    let expected = 0.6 * sinl + 0.35 * (sinl * sinv - tl * tv).max(0.0).powf(12.0);
    let (mut inside, mut outside) = (0, 0);
    let pixel = 2.0 * HALF_WIDTH / SIZE as f64;
    for (k, p) in pixels.iter().enumerate() {
        // The pixel centre in screen space (y up), relative to the curve.
        let x = ((k % SIZE as usize) as f64 + 0.5) * pixel - HALF_WIDTH;
        let y = HALF_WIDTH - ((k / SIZE as usize) as f64 + 0.5) * pixel;
        let along = x * dir[0] + y * dir[1];
        let across = (-x * dir[1] + y * dir[0]).abs();
        let half_length = (0.8f64 * 0.8 + 0.5 * 0.5).sqrt();
        if across < 0.2 - 1.5 * pixel && along.abs() < half_length - 1.5 * pixel {
            inside += 1;
            for c in p {
                assert!((c - expected).abs() < 1.5 / 255.0, "pixel ({x}, {y}): {p:?}, expected {expected}");
            }
        } else if across > 0.2 + 1.5 * pixel || along.abs() > half_length + 0.25 {
            outside += 1;
            assert_eq!(*p, [0.0; 3], "pixel ({x}, {y}) is outside the curve");
        }
    }
    assert!(inside > 2000 && outside > 20000, "{inside} inside, {outside} outside");
}
