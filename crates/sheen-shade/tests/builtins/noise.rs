//! rsl.md §9.2: the noise family's ranges, means, periods, cells and
//! determinism, through shaders; and that uniform arguments give exactly
//! what varying ones give at the same place.

use super::*;

/// Runs `body` (which sets Ci) on `pts.len()` points whose P, s and t are
/// given; Ci per point.
fn run_at(body: &str, pts: &[[f32; 3]]) -> Vec<[f32; 3]> {
    let p = shader(&format!("surface probe() {{ {body} }}"));
    let mut g = row(pts.len());
    for (i, q) in pts.iter().enumerate() {
        g.set3(Global::P, i, sheen_math::Vec3::new(q[0], q[1], q[2]));
        g.set1(Global::s, i, q[0]);
        g.set1(Global::t, i, q[1]);
    }
    let w = shade(&mut g, binding(&p, &[]), &[]);
    assert!(w.is_empty(), "{w:?}");
    (0..pts.len()).map(|i| g.color(Global::Ci, i)).map(|c| [c.r, c.g, c.b]).collect()
}

/// Points on a 1/256 lattice, so that shifting them by whole numbers in
/// a shader is exact.
fn scattered(n: usize, scale: f32) -> Vec<[f32; 3]> {
    let mut r = Lcg(77);
    let mut q = || (r.next(-scale, scale) * 256.0).round() / 256.0;
    (0..n).map(|_| [q(), q(), q()]).collect()
}

/// Every form and return type of `noise`, `pnoise` and `cellnoise`.
fn forms(name: &str) -> Vec<String> {
    let args: &[&str] = match name {
        // Periods long enough to hold many lattice gradients.
        "pnoise" => &["s, 37", "s, t, 31, 29", "P, point(13, 17, 19)", "P, t, point(13, 17, 19), 11"],
        // Scaled up so the 20,000 points fall in thousands of cells.
        "cellnoise" => &["s * 97", "s * 97, t * 89", "P * 53", "P * 53, t * 7"],
        _ => &["s", "s, t", "P", "P, t"],
    };
    let mut out = vec![];
    for a in args {
        out.push(format!("Ci = float {name}({a});"));
        for ty in ["color", "point", "vector"] {
            let conv = if ty == "color" {
                "x".to_string()
            } else {
                "color(xcomp(x), ycomp(x), zcomp(x))".to_string()
            };
            out.push(format!("{ty} x = {ty} {name}({a}); Ci = {conv};"));
        }
    }
    out
}

#[test]
fn noise_lies_in_zero_one_with_mean_one_half() {
    let pts = scattered(20_000, 40.0);
    for name in ["noise", "pnoise", "cellnoise"] {
        for body in forms(name) {
            let out = run_at(&body, &pts);
            for c in 0..3 {
                let vals: Vec<f32> = out.iter().map(|v| v[c]).collect();
                let mean = vals.iter().map(|&v| v as f64).sum::<f64>() / vals.len() as f64;
                let (lo, hi) = vals.iter().fold((f32::MAX, f32::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
                assert!((mean - 0.5).abs() < 0.02, "{body}: component {c} has mean {mean}");
                assert!(lo >= 0.0 && hi <= 1.0, "{body}: component {c} ranges {lo}..{hi}");
                // Not a constant: the values spread.
                assert!(hi - lo > 0.4, "{body}: component {c} only spans {lo}..{hi}");
                if name == "cellnoise" {
                    assert!(hi < 1.0, "{body}: cellnoise reached 1");
                }
            }
        }
    }
}

/// The spread of `noise()` and `pnoise()` through shaders, on 60,000
/// random points of an oblique plane (other points than the library's own
/// test and the measuring scene use): standard deviation within 5% of
/// Aqsis 1.8's (0.1205, 0.1217, 0.1262, 0.1294 in one to four
/// dimensions; docs/noise.md), mean 0.5, within [0, 1]; `2 * noise - 1`
/// (the usual `snoise`) twice that spread about 0.
#[test]
fn noise_spread_matches_aqsis() {
    let mut r = Lcg(5);
    let pts: Vec<[f32; 3]> =
        (0..60_000).map(|_| [r.next(-300.0, 300.0), r.next(-300.0, 300.0), 0.0]).collect();
    let coords = "float x = xcomp(P), y = ycomp(P); point Q = point(x, y, 0.43 * x - 0.29 * y + 0.17); \
                  float w = 0.31 * x + 0.57 * y - 0.4;";
    // (the expression, its dimensions)
    let cases = [
        ("float noise(x + 53.1 * y)", 1),
        ("float noise(x, y)", 2),
        ("float noise(Q)", 3),
        ("float noise(Q, w)", 4),
        ("float pnoise(x + 53.1 * y, 5000)", 1),
        ("float pnoise(x, y, 300, 300)", 2),
        ("float pnoise(Q, point(70, 70, 70))", 3),
        ("float pnoise(Q, w, point(30, 30, 30), 30)", 4),
        ("color noise(Q)", 3),
        ("color noise(x, y)", 2),
        ("vector noise(x + 53.1 * y)", 1),
        ("point noise(Q, w)", 4),
        ("2 * float noise(Q) - 1", 3),
        ("2 * float noise(x, y) - 1", 2),
    ];
    let aqsis = [0.1205, 0.1217, 0.1262, 0.1294];
    for (e, dims) in cases {
        let body = if e.starts_with("vector") || e.starts_with("point") {
            format!("{coords} vector v = {e}; Ci = color(xcomp(v), ycomp(v), zcomp(v));")
        } else {
            format!("{coords} Ci = {e};")
        };
        let out = run_at(&body, &pts);
        let comps = if e.starts_with("float") || e.starts_with('2') { 1 } else { 3 };
        // `2 * noise - 1` spreads twice as far about 0 within [-1, 1].
        let (centre, scale) = if e.starts_with('2') { (0.0, 2.0) } else { (0.5, 1.0) };
        for c in 0..comps {
            let vals: Vec<f64> = out.iter().map(|v| v[c] as f64).collect();
            let n = vals.len() as f64;
            let mean = vals.iter().sum::<f64>() / n;
            let std = (vals.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n).sqrt();
            let (lo, hi) = vals.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
            let want = scale * aqsis[dims - 1];
            assert!((std / want - 1.0).abs() < 0.05, "{e}: component {c} has std {std}, Aqsis {want}");
            assert!((mean - centre).abs() < 0.01 * scale, "{e}: component {c} has mean {mean}");
            let (bot, top) = (centre - 0.5 * scale, centre + 0.5 * scale);
            assert!(lo >= bot && hi <= top, "{e}: component {c} ranges {lo}..{hi}");
        }
    }
}

#[test]
fn gradient_noise_is_one_half_at_lattice_points() {
    let pts: Vec<[f32; 3]> =
        (0..30).map(|k| [(k % 5) as f32 - 2.0, (k / 5) as f32, -((k % 3) as f32)]).collect();
    for body in
        ["Ci = float noise(s);", "Ci = float noise(s, t);", "Ci = float noise(P);", "Ci = float noise(P, 2);"]
    {
        for v in run_at(body, &pts) {
            assert_eq!(v[0], 0.5, "{body}");
        }
    }
}

#[test]
fn pnoise_repeats_with_rounded_periods() {
    let pts = scattered(400, 3.0);
    // (coordinates at the point, the same shifted by whole periods):
    // periods 3.4 → 3, 0 → 1, 5.5 → 6 and the point period (2, 3, 4).
    let pairs = [
        ("float pnoise(s, 3.4)", "float pnoise(s + 6, 3.4)"),
        ("float pnoise(s, 0)", "float pnoise(s - 2, 0)"),
        ("float pnoise(s, t, 5.5, 2)", "float pnoise(s + 12, t - 4, 5.5, 2)"),
        ("float pnoise(P, point(2, 3, 4))", "float pnoise(P + vector(2, -3, 8), point(2, 3, 4))"),
        (
            "float pnoise(P, t, point(2, 3, 4), 3)",
            "float pnoise(P + vector(-4, 3, 4), t + 3, point(2, 3, 4), 3)",
        ),
        ("color pnoise(P, point(2, 3, 4))", "color pnoise(P - vector(2, 3, 4), point(2, 3, 4))"),
        ("vector pnoise(s, t, 2, 2)", "vector pnoise(s + 2, t + 2, 2, 2)"),
    ];
    for (a, b) in pairs {
        let ty = a.split(' ').next().unwrap();
        let body = match ty {
            "float" => format!("Ci = color({a}, {b}, 0);"),
            "color" => format!("Ci = {a} - {b};"),
            _ => format!("vector d = {a} - {b}; Ci = color(xcomp(d), ycomp(d), zcomp(d));"),
        };
        let out = run_at(&body, &pts);
        for v in &out {
            if ty == "float" {
                assert!((v[0] - v[1]).abs() <= 1e-6, "{a} vs {b}: {} {}", v[0], v[1]);
            } else {
                assert!(v.iter().all(|d| d.abs() <= 1e-6), "{a} vs {b}: {v:?}");
            }
        }
    }
    // A non-integer shift does not repeat, and the periodic noise is not
    // the plain one.
    let out = run_at("Ci = color(float pnoise(s, 3), float pnoise(s + 1.5, 3), float noise(s));", &pts);
    assert!(out.iter().any(|v| (v[0] - v[1]).abs() > 0.05));
    assert!(out.iter().any(|v| (v[0] - v[2]).abs() > 0.05));
}

#[test]
fn cellnoise_is_constant_on_each_integer_cell() {
    // Ten points in each of 20 cells, spread inside the cell.
    let mut r = Lcg(12);
    let mut pts = vec![];
    let cells: Vec<[f32; 3]> = (0..20)
        .map(|_| [r.next(-9.0, 9.0).floor(), r.next(-9.0, 9.0).floor(), r.next(-9.0, 9.0).floor()])
        .collect();
    for c in &cells {
        for _ in 0..10 {
            pts.push([c[0] + r.next(0.0, 0.999), c[1] + r.next(0.0, 0.999), c[2] + r.next(0.0, 0.999)]);
        }
    }
    // (the shader, how many coordinates of P it reads)
    for (body, dims) in [
        ("Ci = float cellnoise(P);", 3),
        ("Ci = color cellnoise(P);", 3),
        ("Ci = float cellnoise(s);", 1),
        ("Ci = float cellnoise(s, t);", 2),
        ("Ci = color cellnoise(P, 3.5);", 3),
    ] {
        let out = run_at(body, &pts);
        for (k, cell) in out.chunks(10).enumerate() {
            assert!(
                cell.iter().all(|v| *v == cell[0]),
                "{body}: cell {:?} is not constant: {cell:?}",
                cells[k]
            );
        }
        // Cells that differ in the coordinates read (almost always) differ.
        let key = |k: usize| cells[k][..dims].iter().map(|c| *c as i32).collect::<Vec<_>>();
        let (mut pairs, mut same) = (0, 0);
        for a in 0..cells.len() {
            for b in a + 1..cells.len() {
                if key(a) != key(b) {
                    pairs += 1;
                    same += (out[a * 10] == out[b * 10]) as usize;
                }
            }
        }
        assert!(pairs > 100 && same <= 1, "{body}: {same} of {pairs} different cells share a value");
    }
    // One step across a cell border changes the value.
    let out = run_at("Ci = float cellnoise(s);", &[[2.999, 0.0, 0.0], [3.0, 0.0, 0.0], [3.5, 0.0, 0.0]]);
    assert_ne!(out[0][0], out[1][0]);
    assert_eq!(out[1][0], out[2][0]);
}

#[test]
fn uniform_arguments_give_what_varying_ones_give() {
    let pts = scattered(8, 5.0);
    for (name, args) in [("noise", 4), ("cellnoise", 4), ("pnoise", 8)] {
        let params: String = (0..args).map(|k| format!("uniform float a{k} = 0; ")).collect();
        let call = |a: &[String]| match (name, args) {
            ("pnoise", _) => format!(
                "{name}(point({}, {}, {}), {}, point({}, {}, {}), {})",
                a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7]
            ),
            _ => format!("{name}(point({}, {}, {}), {})", a[0], a[1], a[2], a[3]),
        };
        let uniform: Vec<String> = (0..args).map(|k| format!("a{k}")).collect();
        let varying: Vec<String> = (0..args).map(|k| format!("(a{k} + 0 * s)")).collect();
        let p = shader(&format!(
            "surface probe({params}) {{ color u = color {}; color v = color {}; Ci = u; Oi = v; }}",
            call(&uniform),
            call(&varying)
        ));
        for q in &pts {
            let vals = [q[0], q[1], q[2], q[0] * 0.7, 3.0, 4.6, 2.2, 5.0];
            let o: Vec<ParamOverride> = (0..args)
                .map(|k| ParamOverride { index: k, value: ParamValue::Floats(vec![vals[k]]) })
                .collect();
            let mut g = row(3);
            assert!(shade(&mut g, binding(&p, &o), &[]).is_empty());
            for i in 0..3 {
                assert_eq!(g.color(Global::Ci, i), g.color(Global::Oi, i), "{name} at {vals:?}");
            }
        }
    }
}

#[test]
fn noise_is_the_same_on_every_grid() {
    let pts = scattered(50, 10.0);
    let body = "Ci = color noise(P, s * 0.3) + color pnoise(P, point(2, 2, 2)) * 2 + color cellnoise(P) * 4;";
    let whole = run_at(body, &pts);
    let reversed: Vec<[f32; 3]> = pts.iter().rev().copied().collect();
    let back = run_at(body, &reversed);
    for (i, v) in whole.iter().enumerate() {
        assert_eq!(*v, back[pts.len() - 1 - i]);
        assert_eq!(*v, run_at(body, &[pts[i]])[0]);
    }
}

#[test]
fn random_numbers_are_uniform_in_zero_one_and_new_per_point_and_call() {
    let pts = scattered(5000, 1.0);
    let out = run_at(
        "float a = random(); color c = random(); point p = random(); Ci = color(a, comp(c, 1), ycomp(p));",
        &pts,
    );
    for c in 0..3 {
        let mean = out.iter().map(|v| v[c] as f64).sum::<f64>() / out.len() as f64;
        assert!((mean - 0.5).abs() < 0.02, "random component {c}: mean {mean}");
        assert!(out.iter().all(|v| (0.0..1.0).contains(&v[c])));
    }
    assert!(out.iter().filter(|v| v[0] == v[1] || v[1] == v[2]).count() < 5, "calls repeat each other");
    let distinct: std::collections::HashSet<u32> = out.iter().map(|v| v[0].to_bits()).collect();
    assert!(distinct.len() > 4900, "points repeat each other: {}", distinct.len());
}
