//! rsl.md §11: colour components and colour spaces.

use super::*;

#[test]
fn comp_and_setcomp_of_colours() {
    let mut r = Lcg(31);
    let mut cases: Vec<Vec<V>> =
        (0..6).map(|k| vec![r.triple(0.0, 1.0), f((k % 3) as f32 + 0.5), f(k as f32 - 2.5)]).collect();
    cases.push(vec![t(0.1, 0.2, 0.3), f(3.0), f(9.0)]);
    cases.push(vec![t(0.1, 0.2, 0.3), f(-0.5), f(9.0)]);
    let in_range = |i: f32| (0.0..3.0).contains(&i.floor());
    Probe::new("color", &["color", "float", "float"], "color c = a0; setcomp(c, a1, a2); r = c;").check_with(
        &cases,
        0.0,
        |a| {
            let mut c = a[0].t();
            if in_range(a[1].f()) {
                c[a[1].f().floor() as usize] = a[2].f();
            }
            Some(V::T(c))
        },
        |a| {
            if in_range(a[1].f()) {
                vec![]
            } else {
                vec![warning("setcomp() index is not 0, 1 or 2; the colour is left unchanged")]
            }
        },
    );
    let reads: Vec<Vec<V>> = cases.iter().map(|c| c[..2].to_vec()).collect();
    Probe::expr("float", &["color", "float"], "comp(a0, a1)").check_with(
        &reads,
        0.0,
        |a| Some(f(if in_range(a[1].f()) { a[0].t()[a[1].f().floor() as usize] } else { 0.0 })),
        |a| {
            if in_range(a[1].f()) {
                vec![]
            } else {
                vec![warning("comp() index is not 0, 1 or 2; the result is 0")]
            }
        },
    );
}

/// Hue, saturation and value by the chroma formulation: C = max − min,
/// H′ = ((G − B)/C mod 6, (B − R)/C + 2, (R − G)/C + 4) by the largest.
fn hsv(c: [f32; 3]) -> [f32; 3] {
    let [r, g, b] = c.map(|x| x as f64);
    let max = r.max(g).max(b);
    let chroma = max - r.min(g).min(b);
    let h = if chroma == 0.0 {
        0.0
    } else if max == r {
        ((g - b) / chroma).rem_euclid(6.0)
    } else if max == g {
        (b - r) / chroma + 2.0
    } else {
        (r - g) / chroma + 4.0
    };
    [(h / 6.0) as f32, if max == 0.0 { 0.0 } else { (chroma / max) as f32 }, max as f32]
}

#[test]
fn ctransform_between_rgb_hsv_yiq_and_xyz() {
    let mut r = Lcg(41);
    let mut cases: Vec<Vec<V>> = (0..6).map(|_| vec![r.triple(0.0, 1.0)]).collect();
    cases.extend(
        [t(1.0, 0.0, 0.0), t(0.0, 1.0, 0.0), t(0.0, 0.0, 1.0), t(0.5, 0.5, 0.5), t(0.0, 0.0, 0.0)]
            .map(|c| vec![c]),
    );
    Probe::expr("color", &["color"], "ctransform(\"hsv\", a0)").check(&cases, 1e-5, |a| V::T(hsv(a[0].t())));
    // The matrices of rsl.md §11.
    let yiq = [[0.299, 0.587, 0.114], [0.596, -0.274, -0.322], [0.212, -0.523, 0.311]];
    let xyz = [[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]];
    let apply =
        |m: [[f32; 3]; 3], c: [f32; 3]| V::T(m.map(|row| row[0] * c[0] + row[1] * c[1] + row[2] * c[2]));
    Probe::expr("color", &["color"], "ctransform(\"YIQ\", a0)").check(&cases, 1e-5, |a| apply(yiq, a[0].t()));
    Probe::expr("color", &["color"], "ctransform(\"rgb\", \"XYZ\", a0)")
        .check(&cases, 1e-5, |a| apply(xyz, a[0].t()));
    // Back to rgb from each space gives the colour again.
    for space in ["hsv", "hsl", "YIQ", "xyz", "xyY"] {
        let tol = if space == "YIQ" { 5e-3 } else { 1e-4 };
        Probe::expr(
            "color",
            &["color"],
            &format!("ctransform(\"{space}\", \"rgb\", ctransform(\"{space}\", a0))"),
        )
        .check(&cases[..6], tol, |a| a[0].clone());
        Probe::expr("color", &["color"], &format!("color \"{space}\" (ctransform(\"{space}\", a0))")).check(
            &cases[..6],
            tol,
            |a| a[0].clone(),
        );
    }
}

#[test]
fn an_unknown_colour_space_warns_and_keeps_the_colour() {
    Probe::expr("color", &["color"], "ctransform(\"cmyk\", a0)").check_with(
        &[vec![t(0.1, 0.2, 0.3)]],
        0.0,
        |a| Some(a[0].clone()),
        |_| vec![warning("unknown colour space \"cmyk\"; the colour is left unchanged")],
    );
}

/// The overloads peers accept on colours: `pow(color, float)` and
/// `pow(color, color)` per component; a colour ordered against a float or
/// a colour (the float promoted) when every component is, as Aqsis orders
/// them.
#[test]
fn pow_and_ordering_of_colours() {
    let mut r = Lcg(7);
    let cases: Vec<Vec<V>> = (0..8).map(|_| vec![r.triple(0.0, 2.0), f(r.next(0.0, 3.0))]).collect();
    Probe::new("color", &["color", "float"], "r = pow(a0, a1);").check_with(
        &cases,
        1e-5,
        |a| Some(V::T(a[0].t().map(|c| c.powf(a[1].f())))),
        |_| vec![],
    );
    let cases: Vec<Vec<V>> = (0..8).map(|_| vec![r.triple(0.0, 2.0), r.triple(0.0, 2.0)]).collect();
    Probe::new("color", &["color", "color"], "r = pow(a0, a1);").check_with(
        &cases,
        1e-5,
        |a| Some(V::T(std::array::from_fn(|k| a[0].t()[k].powf(a[1].t()[k])))),
        |_| vec![],
    );
    let cases = vec![
        vec![t(0.6, 0.7, 0.8), f(0.5)],
        vec![t(0.6, 0.4, 0.8), f(0.5)],
        vec![t(0.5, 0.5, 0.5), f(0.5)],
        vec![t(0.1, 0.2, 0.3), f(0.5)],
    ];
    let all = |c: [f32; 3], p: &dyn Fn(f32) -> bool| c.iter().all(|&x| p(x)) as u8 as f32;
    Probe::new(
        "float",
        &["color", "float"],
        "r = (a0 > a1) + 2 * (a0 <= a1) + 4 * (a1 < a0) + 8 * (a0 >= a1);",
    )
    .check_with(
        &cases,
        0.0,
        |a| {
            let (c, x) = (a[0].t(), a[1].f());
            Some(f(all(c, &|v| v > x)
                + 2.0 * all(c, &|v| v <= x)
                + 4.0 * all(c, &|v| v > x)
                + 8.0 * all(c, &|v| v >= x)))
        },
        |_| vec![],
    );
}
