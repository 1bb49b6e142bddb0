//! Area lights end to end, against closed forms (docs/area-lights.md).
//!
//! The layout: an orthographic camera (world = camera space) looks along
//! +z at a ground square at z = 10 facing it; the light is between them,
//! hidden from the camera, facing the ground. The ground's shader writes
//! into each pixel its `diffuse()` (red) and the x and y of its shading
//! point (green, blue), and one sample a pixel with a 1×1 box filter and
//! no jitter makes each pixel exactly one shading point — so every pixel
//! is compared with the closed form at the very point it was shaded at.
//!
//! With the standard `arealight` shader the samples average
//! I·cosθₗ/d² over the light's surface, so a point receives
//! E = I/A · ∫ cosθₗ cosθₛ / d² dA = I·F/A·π… in the form used below:
//! E = (I / A) · π · F, where F is the form factor from the point to the
//! light. Under a disc of radius r at height h, on its axis, πF = π r² /
//! (r² + h²), so E = I / (r² + h²).
//!
//! Tolerances come from the sample count n: the light is stratified (the
//! Sobol' (0, 2)-sequence, scrambled per point), so where the integrand is
//! smooth the error is far below 1/√n, and across a shadow's edge it is
//! about n^(−3/4) of the unshadowed value.

use sheen_tex::read_image;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sheen-area-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const PROBE: &str = r#"surface probe() {
    normal Nf = faceforward(normalize(N), I);
    color d = diffuse(Nf);
    Ci = color(comp(d, 0), xcomp(P), ycomp(P));
    Oi = 1;
}"#;

/// One shading point of the ground: its diffuse() and where it is.
#[derive(Clone, Copy, Debug)]
struct Point {
    e: f64,
    x: f64,
    y: f64,
}

/// Renders `lights` (and whatever else, before the ground) over a strip
/// of `width` × 3 pixels covering x in [−half, half]; the middle row.
fn strip(
    dir: &Path,
    width: u32,
    half: f64,
    world: &str,
    threads: Option<&str>,
) -> (Vec<Point>, String, Vec<u8>) {
    std::fs::write(dir.join("probe.sl"), PROBE).unwrap();
    let hy = half * 1.5 / width as f64;
    let rib = format!(
        "Option \"searchpath\" \"shader\" [\".:@\"]\nFormat {width} 3 1\nScreenWindow -{half} {half} -{hy} {hy}\n\
         Projection \"orthographic\"\nPixelSamples 1 1\nPixelFilter \"box\" 1 1\nHider \"hidden\" \"jitter\" [0]\n\
         ShadingRate 0.5\nQuantize \"rgba\" 0 0 0 0\nDisplay \"out.tif\" \"file\" \"rgb\"\nWorldBegin\n{world}\n\
         Surface \"probe\"\nPolygon \"P\" [-20 -20 10  20 -20 10  20 20 10  -20 20 10]\nWorldEnd\n"
    );
    std::fs::write(dir.join("s.rib"), rib).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_sheen"));
    cmd.args(["render", "s.rib"])
        .current_dir(dir)
        .env_remove("SHEEN_SHADERS")
        .env("SHEEN_SHADER_CACHE", "off");
    if let Some(t) = threads {
        cmd.args(["--threads", t]);
    }
    let o = cmd.output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    let bytes = std::fs::read(dir.join("out.tif")).unwrap();
    let image = read_image(&dir.join("out.tif")).unwrap();
    assert_eq!((image.width, image.height, image.channels), (width, 3, 3));
    let row = &image.data[3 * width as usize..6 * width as usize];
    let points = row.chunks(3).map(|p| Point { e: p[0] as f64, x: p[1] as f64, y: p[2] as f64 }).collect();
    (points, stderr, bytes)
}

/// A disc light of radius `r` at height `h` above the ground, facing it.
fn disc_light(r: f64, h: f64, samples: u32) -> String {
    format!(
        "AttributeBegin\n  Attribute \"visibility\" \"camera\" [0]\n  Translate 0 0 {}\n  \
         AreaLightSource \"arealight\" 1 \"intensity\" [1] \"samples\" [{samples}]\n  Disk 0 {r} 360\nAttributeEnd\nIlluminate 1 1\n",
        10.0 - h
    )
}

/// π times the form factor from a ground point at distance ρ from the axis
/// of a parallel disc of radius r at height h (facing each other).
fn disc_pi_f(r: f64, h: f64, rho: f64) -> f64 {
    let a = h * h + rho * rho - r * r;
    let b = ((h * h + rho * rho + r * r).powi(2) - 4.0 * r * r * rho * rho).sqrt();
    PI * 0.5 * (1.0 - a / b)
}

/// Relative errors against a smooth closed form, with n samples a point:
/// stratified sampling's error falls as 1/n here (measured: 64 → 256
/// samples cut it 3.5 to 4.3 times, and its mean is not biased), so at
/// these counts every point is within 3% and the mean within 1.2% — or,
/// for a sphere, whose far half lights nothing and so wastes half the
/// samples, 5% and 2% at 256 samples.
fn check_errors(errors: &[f64], what: &str, (worst_limit, mean_limit): (f64, f64)) {
    let worst = errors.iter().copied().fold(0.0, f64::max);
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    assert!(worst < worst_limit && mean < mean_limit, "{what}: worst relative error {worst}, mean {mean}");
}

const SMOOTH: (f64, f64) = (0.03, 0.012);

#[test]
fn a_disc_light_gives_the_disc_form_factor() {
    let dir = scratch("disc");
    // A small light far off (almost a point) and a wide one close by,
    // where a point light would be five times too bright on the axis (its
    // integrand is 25 times larger at the centre than at the rim, so it
    // takes more samples for the same error).
    for (r, h, n) in [(1.0, 4.0, 64), (2.0, 1.0, 256)] {
        let (points, stderr, _) = strip(&dir, 121, 3.0, &disc_light(r, h, n), None);
        assert!(stderr.is_empty(), "{stderr}");
        let area = PI * r * r;
        let errors: Vec<f64> = points
            .iter()
            .map(|p| {
                let want = disc_pi_f(r, h, p.x.hypot(p.y)) / area;
                (p.e - want).abs() / want
            })
            .collect();
        // On the axis: E = I / (r² + h²), i.e. proportional to r²/(r²+h²).
        let axis = points.iter().min_by(|p, q| p.x.abs().total_cmp(&q.x.abs())).expect("points");
        let on_axis = 1.0 / (r * r + h * h);
        assert!((disc_pi_f(r, h, 0.0) / area - on_axis).abs() < 1e-12);
        let rho = axis.x.hypot(axis.y);
        assert!(
            (axis.e - on_axis).abs() < 0.03 * on_axis + 0.05 * rho,
            "r {r} h {h}: {} against {on_axis}",
            axis.e
        );
        check_errors(&errors, &format!("disc r {r} h {h}"), SMOOTH);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// π F from a ground point (x, y) to the rectangle [x0, x1] × [y0, y1] at
/// height h above it: the corner form sum (each corner of a rectangle
/// from a point beneath one corner: (1/2π)(A/√(1+A²)·atan(B/√(1+A²)) + …)).
fn rect_pi_f(x0: f64, x1: f64, y0: f64, y1: f64, h: f64, x: f64, y: f64) -> f64 {
    let corner = |a: f64, b: f64| {
        let s = a.signum() * b.signum();
        let (a, b) = (a.abs() / h, b.abs() / h);
        let (ra, rb) = ((1.0 + a * a).sqrt(), (1.0 + b * b).sqrt());
        s * 0.5 * (a / ra * (b / ra).atan() + b / rb * (a / rb).atan())
    };
    corner(x1 - x, y1 - y) - corner(x0 - x, y1 - y) - corner(x1 - x, y0 - y) + corner(x0 - x, y0 - y)
}

#[test]
fn polygon_and_sphere_lights_give_their_closed_forms() {
    let dir = scratch("shapes");
    // A 2 × 1 rectangle at height 1.5.
    let polygon = "AttributeBegin\n  Attribute \"visibility\" \"camera\" [0]\n  \
         AreaLightSource \"arealight\" 1 \"samples\" [64]\n  \
         Polygon \"P\" [-1 -0.5 8.5  1 -0.5 8.5  1 0.5 8.5  -1 0.5 8.5]\nAttributeEnd\nIlluminate 1 1\n";
    let (points, stderr, _) = strip(&dir, 81, 2.5, polygon, None);
    assert!(stderr.is_empty(), "{stderr}");
    let errors: Vec<f64> = points
        .iter()
        .map(|p| {
            let want = rect_pi_f(-1.0, 1.0, -0.5, 0.5, 1.5, p.x, p.y) / 2.0;
            (p.e - want).abs() / want
        })
        .collect();
    check_errors(&errors, "rectangle", SMOOTH);
    // A sphere of radius 0.5 centred 2 above the ground: from a point that
    // sees all of it above its horizon, the lit cap's projected solid angle
    // is π (r/D)² cos β, so E = I cos β / (4 D²) whatever r.
    let sphere = "AttributeBegin\n  Attribute \"visibility\" \"camera\" [0]\n  Translate 0 0 8\n  \
         AreaLightSource \"arealight\" 1 \"samples\" [256]\n  Sphere 0.5 -0.5 0.5 360\nAttributeEnd\nIlluminate 1 1\n";
    let (points, stderr, _) = strip(&dir, 81, 2.5, sphere, None);
    assert!(stderr.is_empty(), "{stderr}");
    let errors: Vec<f64> = points
        .iter()
        .map(|p| {
            let d2 = p.x * p.x + p.y * p.y + 4.0;
            let want = 2.0 / d2.sqrt() / (4.0 * d2);
            (p.e - want).abs() / want
        })
        .collect();
    check_errors(&errors, "sphere", (0.05, 0.02));
    let _ = std::fs::remove_dir_all(&dir);
}

/// E at ground point (x, y) under a disc light (radius r, height h) with
/// an opaque disc (radius a, height h0) on the same axis between: the
/// arealight integrand over the light's unblocked part, by a fine polar
/// quadrature (a segment from the point to a light point is blocked where
/// it crosses the occluder's plane inside its radius).
fn shadowed_disc(r: f64, h: f64, a: f64, h0: f64, x: f64, y: f64) -> f64 {
    let (nr, nt) = (400, 800);
    let mut sum = 0.0;
    for i in 0..nr {
        let rho = r * ((i as f64 + 0.5) / nr as f64);
        let da = rho * (r / nr as f64) * (2.0 * PI / nt as f64);
        for j in 0..nt {
            let t = 2.0 * PI * (j as f64 + 0.5) / nt as f64;
            let (lx, ly) = (rho * t.cos(), rho * t.sin());
            let f = h0 / h;
            let (qx, qy) = (x + (lx - x) * f, y + (ly - y) * f);
            if qx * qx + qy * qy < a * a {
                continue;
            }
            let d2 = (lx - x).powi(2) + (ly - y).powi(2) + h * h;
            sum += h * h / (d2 * d2) * da;
        }
    }
    sum / (PI * r * r)
}

#[test]
fn a_disc_lights_shadow_has_the_penumbra_of_similar_triangles() {
    let dir = scratch("penumbra");
    // Light: radius R = 1 at height H = 4; occluder: radius a = 1 at
    // h0 = 2, visible only to shadow rays. By similar triangles the umbra
    // ends at ρ = (aH − R·h0)/(H − h0) = 1 and the penumbra at
    // (aH + R·h0)/(H − h0) = 3: 2 R h0 / (H − h0) = 2 wide.
    let (r, h, a, h0) = (1.0, 4.0, 1.0, 2.0);
    let (inner, outer) = ((a * h - r * h0) / (h - h0), (a * h + r * h0) / (h - h0));
    let n = 64;
    let occluder = format!(
        "AttributeBegin\n  Attribute \"visibility\" \"camera\" [0] \"transmission\" [1]\n  Translate 0 0 {}\n  Disk 0 {a} 360\nAttributeEnd\n",
        10.0 - h0
    );
    let (open, ..) = strip(&dir, 141, 3.5, &disc_light(r, h, n), None);
    let (shadowed, stderr, _) = strip(&dir, 141, 3.5, &(disc_light(r, h, n) + &occluder), None);
    assert!(stderr.is_empty(), "{stderr}");
    let unshadowed_on_axis = 1.0 / (r * r + h * h);
    let (mut last_dark, mut first_lit) = (0.0f64, f64::INFINITY);
    let (mut err_sum, mut count) = (0.0, 0);
    for (p, q) in shadowed.iter().zip(&open) {
        assert_eq!((p.x, p.y), (q.x, q.y));
        let rho = p.x.hypot(p.y);
        // Outside the penumbra no sample can be blocked, inside the umbra
        // every one is: exactly the open value, and exactly 0.
        if rho >= outer + 1e-3 {
            assert_eq!(p.e, q.e, "at ρ = {rho}, beyond the penumbra");
        }
        if rho <= inner - 1e-3 {
            assert_eq!(p.e, 0.0, "at ρ = {rho}, in the umbra");
        }
        if p.x > 0.0 {
            if p.e == 0.0 {
                last_dark = last_dark.max(rho);
            }
            if p.e == q.e && p.e > 0.0 {
                first_lit = first_lit.min(rho);
            }
        }
        if rho > inner && rho < outer {
            let want = shadowed_disc(r, h, a, h0, p.x, p.y);
            let e = (p.e - want).abs();
            // Across the shadow's edge the error is about n^(−3/4) of the
            // open value; three times that at any one point.
            assert!(
                e < 3.0 * (n as f64).powf(-0.75) * unshadowed_on_axis,
                "at ρ = {rho}: {} against {want}",
                p.e
            );
            err_sum += e;
            count += 1;
        }
    }
    let mean = err_sum / count as f64;
    assert!(mean < (n as f64).powf(-0.75) * unshadowed_on_axis, "mean error in the penumbra {mean}");
    // The penumbra seen: where the last point of the umbra and the first
    // fully lit one are. A sample pattern of n points leaves uncovered
    // slivers of the light about √(A/n) wide at its edge, so each end may
    // come in by up to √(π/n)/2 of the penumbra's width (and a pixel).
    let slack = (PI / n as f64).sqrt() / 2.0 * (outer - inner) + 7.0 / 141.0;
    assert!(
        last_dark > inner - 7.0 / 141.0 && last_dark < inner + slack,
        "umbra ends at {last_dark}, not {inner}"
    );
    assert!(
        first_lit < outer + 7.0 / 141.0 && first_lit > outer - slack,
        "penumbra ends at {first_lit}, not {outer}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn area_light_images_do_not_depend_on_threads() {
    let dir = scratch("threads");
    let occluder = "AttributeBegin\n  Attribute \"visibility\" \"camera\" [0] \"transmission\" [1]\n  Translate 0 0 8\n  Disk 0 1 360\nAttributeEnd\n";
    let world = disc_light(1.0, 4.0, 16) + occluder;
    let (_, _, one) = strip(&dir, 141, 3.5, &world, Some("1"));
    let (_, _, two) = strip(&dir, 141, 3.5, &world, Some("2"));
    assert_eq!(one, two);
    let _ = std::fs::remove_dir_all(&dir);
}
