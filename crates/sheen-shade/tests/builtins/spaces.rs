//! rsl.md §10: transform, vtransform and ntransform between named spaces
//! and by matrices, and faceforward's default reference normal Ng.

use super::*;
use sheen_math::Vec3;

/// Runs `body` on one point with the named coordinate systems; Ci, Oi.
fn run(body: &str, systems: &[(String, Matrix)]) -> ([f32; 3], [f32; 3], Vec<String>) {
    let p = shader(&format!("surface probe() {{ {body} }}"));
    let mut g = row(2);
    g.set3(Global::P, 0, Vec3::new(1.0, 2.0, 3.0));
    let shaders = GridShaders { surface: Some(binding(&p, &[])), ..Default::default() };
    let ((), w) = with_env(systems, |env| ShadingContext::new().shade(env, &object(), &mut g, &shaders));
    let (c, o) = (g.color(Global::Ci, 0), g.color(Global::Oi, 0));
    ([c.r, c.g, c.b], [o.r, o.g, o.b], w)
}

fn near(a: [f32; 3], b: [f64; 3]) -> bool {
    a.iter().zip(b).all(|(x, y)| (*x as f64 - y).abs() < 1e-4)
}

/// p·m with the homogeneous divide, rows of m as in RenderMan.
fn by(m: [[f64; 4]; 4], p: [f64; 3], w: f64) -> [f64; 3] {
    let r: Vec<f64> =
        (0..4).map(|j| p[0] * m[0][j] + p[1] * m[1][j] + p[2] * m[2][j] + w * m[3][j]).collect();
    let h = if w == 0.0 { 1.0 } else { r[3] };
    [r[0] / h, r[1] / h, r[2] / h]
}

#[test]
fn points_vectors_and_normals_between_spaces() {
    // "myspace" → world: scale x by 2, then move by (10, 0, 0).
    let to_world = [[2.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [10.0, 0.0, 0.0, 1.0]];
    let m = Matrix { m: to_world.map(|r| r.map(|x| x as f32)) };
    let systems = [("myspace".to_string(), m)];
    let rgb = |v: &str| format!("color(xcomp({v}), ycomp({v}), zcomp({v}))");
    let (ci, oi, w) = run(
        &format!(
            "point a = transform(\"myspace\", P); Ci = {}; vector b = vtransform(\"myspace\", vector(1, 2, 3)); Oi = {};",
            rgb("a"),
            rgb("b")
        ),
        &systems,
    );
    assert!(w.is_empty(), "{w:?}");
    // Current (= world here) to myspace: x' = (x − 10)/2.
    assert!(near(ci, [(1.0 - 10.0) / 2.0, 2.0, 3.0]), "{ci:?}");
    assert!(near(oi, [0.5, 2.0, 3.0]), "{oi:?}");
    // Normals go by the inverse transpose: (1, 1, 0) stays perpendicular to
    // the tangent (1, −1, 0) carried into myspace as (0.5, −1, 0).
    let (ci, oi, _) = run(
        &format!(
            "normal n = ntransform(\"myspace\", normal(1, 1, 0)); Ci = {};
             point q = transform(\"myspace\", \"world\", point(1, 2, 3)); Oi = {};",
            rgb("n"),
            rgb("q")
        ),
        &systems,
    );
    assert!(near(ci, [2.0, 1.0, 0.0]), "{ci:?}");
    assert!((0.5 * ci[0] - ci[1]).abs() < 1e-5);
    assert!(near(oi, [12.0, 2.0, 3.0]), "{oi:?}");
    // By a matrix: points with the homogeneous divide, vectors without translation.
    let persp = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.0], [5.0, 0.0, 0.0, 0.0]];
    let mat = persp.iter().flatten().map(|x| x.to_string()).collect::<Vec<_>>().join(", ");
    let (ci, oi, _) = run(
        &format!(
            "matrix m = matrix({mat}); point a = transform(m, point(1, 2, 4)); Ci = {};
             vector b = vtransform(m, vector(1, 2, 4)); Oi = {};",
            rgb("a"),
            rgb("b")
        ),
        &systems,
    );
    assert!(near(ci, by(persp, [1.0, 2.0, 4.0], 1.0)), "{ci:?}");
    assert!(near(oi, by(persp, [1.0, 2.0, 4.0], 0.0)), "{oi:?}");
}

/// The overloads peers accept: `transform(fromspace, m, p)` takes p from
/// fromspace to "current", then by m (Pixie's and PRMan's meaning), for
/// points, vectors and normals; BMRT's `ptransform` is `transform`.
#[test]
fn a_space_then_a_matrix_and_the_old_ptransform() {
    let to_world = [[2.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [10.0, 0.0, 0.0, 1.0]];
    let systems = [("myspace".to_string(), Matrix { m: to_world.map(|r| r.map(|x| x as f32)) })];
    let rgb = |v: &str| format!("color(xcomp({v}), ycomp({v}), zcomp({v}))");
    // m: translate by (0, 0, 7) then nothing else.
    let mat = "1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 7, 1";
    let (ci, oi, w) = run(
        &format!(
            "matrix m = matrix({mat}); point a = transform(\"myspace\", m, point(1, 2, 3)); Ci = {};
             vector b = vtransform(\"myspace\", m, vector(1, 2, 3)); Oi = {};",
            rgb("a"),
            rgb("b")
        ),
        &systems,
    );
    assert!(w.is_empty(), "{w:?}");
    // myspace → current: (2x + 10, y, z); then + (0, 0, 7) for the point.
    assert!(near(ci, [12.0, 2.0, 10.0]), "{ci:?}");
    assert!(near(oi, [2.0, 2.0, 3.0]), "{oi:?}");
    // A normal by the inverse transposes: (1, 1, 0) from myspace is (0.5, 1, 0).
    let (ci, oi, _) = run(
        &format!(
            "matrix m = matrix({mat}); normal n = ntransform(\"myspace\", m, normal(1, 1, 0)); Ci = {};
             point q = ptransform(\"myspace\", point(1, 2, 3)) + ptransform(\"myspace\", \"world\", point(1, 2, 3));
             Oi = {};",
            rgb("n"),
            rgb("q")
        ),
        &systems,
    );
    assert!(near(ci, [0.5, 1.0, 0.0]), "{ci:?}");
    assert!(near(oi, [(1.0 - 10.0) / 2.0 + 12.0, 4.0, 6.0]), "{oi:?}");
}

#[test]
fn an_unknown_space_warns_and_keeps_the_value() {
    let (ci, _, w) =
        run("point a = transform(\"nowhere\", P); Ci = color(xcomp(a), ycomp(a), zcomp(a));", &[]);
    assert_eq!(w, [warning("unknown coordinate system \"nowhere\"; the value is left unchanged")]);
    assert_eq!(ci, [1.0, 2.0, 3.0]);
}

#[test]
fn faceforward_defaults_to_ng() {
    let p =
        shader("surface probe() { vector f = faceforward(N, I); Ci = color(xcomp(f), ycomp(f), zcomp(f)); }");
    let mut g = row(3);
    // I (along +z from the orthographic eye, here (0, 0, −5)) meets Ng
    // pointing back at the eye, away from it, and edge-on.
    for (i, ng) in
        [Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, -1.0), Vec3::new(1.0, 0.0, 0.0)].iter().enumerate()
    {
        g.set3(Global::P, i, Vec3::new(0.0, 0.0, -5.0));
        g.set3(Global::N, i, Vec3::new(0.0, 0.6, 0.8));
        g.set3(Global::Ng, i, *ng);
    }
    assert!(shade(&mut g, binding(&p, &[]), &[]).is_empty());
    // sign(−I·Ng)·N, a zero product keeping N.
    let want = [[0.0, 0.6, 0.8], [0.0, -0.6, -0.8], [0.0, 0.6, 0.8]];
    for (i, w) in want.iter().enumerate() {
        let c = g.color(Global::Ci, i);
        assert_eq!([c.r, c.g, c.b], *w, "point {i}");
    }
}
