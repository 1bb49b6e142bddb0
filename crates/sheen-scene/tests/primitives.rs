//! Every primitive of rib.md §8 into its `Geometry` record: the positional
//! arguments, the value counts of every class of primitive variable (§8.1
//! table), and the errors for arguments that do not agree.

mod common;

use common::{frame, run};
use sheen_rsl::{ParamValue, ValueType};
use sheen_scene::*;

/// The only primitive of a RIB world body that must read without a word.
fn geometry(body: &str) -> Geometry {
    let f = frame(&format!("WorldBegin\n{body}\nWorldEnd"));
    assert_eq!(f.primitives.len(), 1, "{body}");
    f.primitives.into_iter().next().unwrap().geometry
}

/// `n` numbers 0, 1, 2, … as RIB.
fn numbers(n: u64) -> String {
    (0..n).map(|i| i.to_string()).collect::<Vec<_>>().join(" ")
}

fn points(n: u64) -> String {
    format!("\"P\" [{}]", numbers(3 * n))
}

const CLASSES: [&str; 6] = ["constant", "uniform", "varying", "vertex", "facevarying", "facevertex"];

/// For each class, a float variable with the right count is kept (with
/// that class), and one value more is one exact error that drops the
/// variable and keeps the primitive. `None`: the class means nothing here.
fn check_counts(prefix: &str, request: &str, [uniform, varying, vertex, facevarying]: [Option<u64>; 4]) {
    let counts = [Some(1), uniform, varying, vertex, facevarying, facevarying];
    for (class, n) in CLASSES.into_iter().zip(counts) {
        let Some(n) = n else {
            let (frames, diags) = run(&format!("WorldBegin {prefix} \"{class} float q\" [1] WorldEnd"));
            assert_eq!(frames[0].primitives.len(), 1, "{prefix}");
            assert_eq!(
                diags.lines().next().unwrap(),
                format!("error: `{class} float q`: `{request}` has no face-varying values; ignoring it"),
            );
            continue;
        };
        let g = geometry(&format!("{prefix} \"{class} float q\" [{}]", numbers(n)));
        let q = g.vars().get("q").unwrap_or_else(|| panic!("{class} q on {prefix}"));
        assert_eq!(
            (q.class.name(), q.data.clone()),
            (class, ParamValue::Floats((0..n).map(|i| i as f32).collect()))
        );
        let (frames, diags) =
            run(&format!("WorldBegin {prefix} \"{class} float q\" [{}] WorldEnd", numbers(n + 1)));
        let [p] = &frames[0].primitives[..] else { panic!("{class}: the primitive stays: {prefix}") };
        assert!(p.geometry.vars().get("q").is_none());
        let needs = if n == 1 { "1 number".to_string() } else { format!("{n} numbers") };
        assert_eq!(
            diags.lines().next().unwrap(),
            format!("error: `{class} float q` on this `{request}` needs {needs}, but {} were given", n + 1),
            "{prefix}"
        );
        assert_eq!(diags.matches("error").count(), 1, "{diags}");
    }
}

#[test]
fn counts_of_every_class_on_every_primitive() {
    let quadric = [Some(1), Some(4), Some(4), Some(4)];
    for (prefix, request) in [
        ("Sphere 1 -1 1 360", "Sphere"),
        ("Cylinder 1 0 1 360", "Cylinder"),
        ("Cone 1 1 360", "Cone"),
        ("Disk 0 1 360", "Disk"),
        ("Paraboloid 1 0 1 360", "Paraboloid"),
        ("Hyperboloid 1 0 0 1 1 1 360", "Hyperboloid"),
        ("Torus 1 0.25 0 360 360", "Torus"),
    ] {
        check_counts(prefix, request, quadric);
    }
    let cases: &[(String, &str, [Option<u64>; 4])] = &[
        (format!("Polygon {}", points(4)), "Polygon", [Some(1), Some(4), Some(4), Some(4)]),
        (format!("GeneralPolygon [4 3] {}", points(7)), "GeneralPolygon", [Some(1), Some(7), Some(7), Some(7)]),
        (
            format!("PointsPolygons [3 3] [0 1 2 2 1 3] {}", points(4)),
            "PointsPolygons",
            [Some(2), Some(4), Some(4), Some(6)],
        ),
        (
            format!("PointsGeneralPolygons [2 1] [4 3 3] [0 1 2 3 4 5 6 4 5 7] {}", points(8)),
            "PointsGeneralPolygons",
            [Some(2), Some(8), Some(8), Some(10)],
        ),
        (format!("Patch \"bilinear\" {}", points(4)), "Patch", [Some(1), Some(4), Some(4), Some(4)]),
        (format!("Patch \"bicubic\" {}", points(16)), "Patch", [Some(1), Some(4), Some(16), Some(4)]),
        (
            format!("PatchMesh \"bilinear\" 3 \"nonperiodic\" 2 \"nonperiodic\" {}", points(6)),
            "PatchMesh",
            [Some(2), Some(6), Some(6), Some(6)],
        ),
        (
            format!("PatchMesh \"bilinear\" 3 \"periodic\" 2 \"nonperiodic\" {}", points(6)),
            "PatchMesh",
            [Some(3), Some(6), Some(6), Some(6)],
        ),
        // Bezier, step 3: 7 vertices make 2 patches in u.
        (
            format!("PatchMesh \"bicubic\" 7 \"nonperiodic\" 4 \"nonperiodic\" {}", points(28)),
            "PatchMesh",
            [Some(2), Some(6), Some(28), Some(6)],
        ),
        (
            format!("Basis \"b-spline\" 1 \"b-spline\" 1 PatchMesh \"bicubic\" 6 \"periodic\" 4 \"nonperiodic\" {}", points(24)),
            "PatchMesh",
            [Some(6), Some(12), Some(24), Some(12)],
        ),
        (
            format!("NuPatch 5 3 [0 0 0 1 2 3 3 3] 0 3 4 2 [0 0 1 2 3 3] 0 3 {}", points(20)),
            "NuPatch",
            [Some(9), Some(16), Some(20), Some(16)],
        ),
        (
            format!("SubdivisionMesh \"catmull-clark\" [4 4] [0 1 4 3 1 2 5 4] [] [] [] [] {}", points(6)),
            "SubdivisionMesh",
            [Some(2), Some(6), Some(6), Some(8)],
        ),
        (format!("Points {}", points(5)), "Points", [Some(1), Some(5), Some(5), None]),
        (format!("Curves \"linear\" [3 2] \"nonperiodic\" {}", points(5)), "Curves", [Some(2), Some(5), Some(5), None]),
        (format!("Curves \"linear\" [3] \"periodic\" {}", points(3)), "Curves", [Some(1), Some(3), Some(3), None]),
        // Bezier, step 3: 1 and 2 segments.
        (format!("Curves \"cubic\" [4 7] \"nonperiodic\" {}", points(11)), "Curves", [Some(2), Some(5), Some(11), None]),
        (
            format!("Basis \"catmull-rom\" 1 \"catmull-rom\" 1 Curves \"cubic\" [4 6] \"periodic\" {}", points(10)),
            "Curves",
            [Some(2), Some(10), Some(10), None],
        ),
        (
            format!("Blobby 2 [1001 0 1001 16 0 2 0 1] [{}] []", numbers(32)),
            "Blobby",
            [Some(1), Some(2), Some(2), None],
        ),
    ];
    for (prefix, request, counts) in cases {
        check_counts(prefix, request, *counts);
    }
}

#[test]
fn a_wrong_position_drops_the_primitive() {
    for (body, message) in [
        (
            "PointsPolygons [3] [0 1 2] \"P\" [0 0 0 1 0 0 1 1 0 5 5 5]",
            "error: `vertex point P` on this `PointsPolygons` needs 9 numbers (3 × 3), but 12 were given",
        ),
        (
            "Patch \"bilinear\" \"Pz\" [1 2 3]",
            "error: `vertex float Pz` on this `Patch` needs 4 numbers, but 3 were given",
        ),
        (
            "Points \"P\" [0 0 0 1]",
            "error: `vertex point P` on this `Points` needs 6 numbers (2 × 3), but 4 were given",
        ),
        (
            "Curves \"linear\" [2] \"nonperiodic\" \"P\" [\"a\"]",
            "error: `vertex point P` on this `Curves` takes numbers, not strings",
        ),
    ] {
        let (frames, diags) = run(&format!("WorldBegin {body} WorldEnd"));
        assert!(frames[0].primitives.is_empty(), "{body}");
        assert_eq!(diags.lines().next().unwrap(), message);
        assert_eq!(diags.matches("error").count(), 1, "{diags}");
    }
}

#[test]
fn quadric_records() {
    let cases = [
        (
            "Cylinder [2 -1 1 270]",
            Geometry::Cylinder {
                radius: 2.0,
                zmin: -1.0,
                zmax: 1.0,
                thetamax: 270.0,
                vars: PrimVars::default(),
            },
        ),
        (
            "Cone 3 1 90",
            Geometry::Cone { height: 3.0, radius: 1.0, thetamax: 90.0, vars: PrimVars::default() },
        ),
        (
            "Disk 0.5 2 -360",
            Geometry::Disk { height: 0.5, radius: 2.0, thetamax: -360.0, vars: PrimVars::default() },
        ),
        (
            "Paraboloid 1 0.5 2 180",
            Geometry::Paraboloid {
                rmax: 1.0,
                zmin: 0.5,
                zmax: 2.0,
                thetamax: 180.0,
                vars: PrimVars::default(),
            },
        ),
        (
            "Hyperboloid [1 0 -1] [0 1 1] 360",
            Geometry::Hyperboloid {
                point1: [1.0, 0.0, -1.0],
                point2: [0.0, 1.0, 1.0],
                thetamax: 360.0,
                vars: PrimVars::default(),
            },
        ),
        (
            "Hyperboloid 1 0 -1 0 1 1 360",
            Geometry::Hyperboloid {
                point1: [1.0, 0.0, -1.0],
                point2: [0.0, 1.0, 1.0],
                thetamax: 360.0,
                vars: PrimVars::default(),
            },
        ),
        (
            "Torus 1 0.25 -90 90 360",
            Geometry::Torus {
                major_radius: 1.0,
                minor_radius: 0.25,
                phimin: -90.0,
                phimax: 90.0,
                thetamax: 360.0,
                vars: PrimVars::default(),
            },
        ),
    ];
    for (body, expected) in cases {
        assert_eq!(geometry(body), expected, "{body}");
    }
}

#[test]
fn polygon_mesh_records() {
    let g = geometry("PointsGeneralPolygons [2 1] [4 3 3] [0 1 2 3 4 5 6 4 5 7] \"Pw\" [0 0 0 1 1 0 0 1 1 1 0 1 0 1 0 1 2 2 2 2 4 0 0 2 0 0 4 2 0 0 0 1]");
    let Geometry::PointsGeneralPolygons { nloops, nverts, verts, vars } = g else { panic!() };
    assert_eq!((nloops, nverts), (vec![2, 1], vec![4, 3, 3]));
    assert_eq!(verts, [0, 1, 2, 3, 4, 5, 6, 4, 5, 7]);
    // Polygons are not rational: "Pw" is divided into "P".
    let p = vars.get("P").unwrap();
    assert_eq!((p.class, p.ty), (VarClass::Vertex, ValueType::Point));
    assert_eq!(
        &vars.floats("P").unwrap()[12..],
        &[1.0, 1.0, 1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0]
    );
    assert!(vars.get("Pw").is_none());
    let g = geometry(&format!("GeneralPolygon [4 3] {} \"N\" [{}]", points(7), numbers(21)));
    let Geometry::GeneralPolygon { loops, vars } = g else { panic!() };
    assert_eq!(loops, [4, 3]);
    assert_eq!(vars.get("N").map(|v| (v.class, v.ty)), Some((VarClass::Varying, ValueType::Normal)));
}

fn attributes_of(body: &str) -> std::sync::Arc<Attributes> {
    let f = frame(&format!("WorldBegin\n{body}\nSphere 1 -1 1 360\nWorldEnd"));
    f.primitives[0].attributes.clone()
}

#[test]
fn patch_records_and_bases() {
    let g = geometry(&format!("Patch \"bicubic\" \"Pw\" [{}]", numbers(64)));
    let Geometry::Patch { kind: PatchKind::Bicubic, vars } = g else { panic!() };
    // hpoint variables are kept as float[4].
    let pw = vars.get("Pw").unwrap();
    assert_eq!((pw.class, pw.ty, pw.array), (VarClass::Vertex, ValueType::Float, Some(4)));
    let mut m = [0.0f32; 16];
    for (i, x) in m.iter_mut().enumerate() {
        *x = i as f32;
    }
    let body = format!("Basis \"catmull-rom\" 1 [{}] 2", numbers(16));
    let a = attributes_of(&body);
    assert_eq!(
        a.basis,
        (CubicBasis { step: 1, ..CubicBasis::CATMULL_ROM }, CubicBasis { matrix: m, step: 2 })
    );
    assert_eq!(
        attributes_of("Basis \"bspline\" 1 \"power\" 4").basis,
        (CubicBasis::B_SPLINE, CubicBasis::POWER)
    );
    assert_eq!(attributes_of("").basis, (CubicBasis::BEZIER, CubicBasis::BEZIER));
    // The v basis steps a periodic patch mesh in v: Hermite, step 2.
    let g = geometry(&format!(
        "Basis \"bezier\" 3 \"hermite\" 2 PatchMesh \"bicubic\" 7 \"nonperiodic\" 4 \"periodic\" {}",
        points(28)
    ));
    assert!(matches!(
        g,
        Geometry::PatchMesh { kind: PatchKind::Bicubic, nu: 7, uperiodic: false, nv: 4, vperiodic: true, .. }
    ));
}

#[test]
fn nurbs_subdivision_curves_points_and_blobs() {
    let g = geometry(&format!("NuPatch 5 3 [0 0 0 1 2 3 3 3] 0 3 4 2 [0 0 1 2 3 3] 0.5 2 {}", points(20)));
    let Geometry::NuPatch { nu, uorder, uknot, umin, umax, nv, vorder, vknot, vmin, vmax, .. } = g else {
        panic!()
    };
    assert_eq!((nu, uorder, nv, vorder), (5, 3, 4, 2));
    assert_eq!(
        (uknot.len(), vknot, umin, umax, vmin, vmax),
        (8, vec![0.0, 0.0, 1.0, 2.0, 3.0, 3.0], 0.0, 3.0, 0.5, 2.0)
    );
    let g = geometry(&format!(
        "SubdivisionMesh \"loop\" [3 3] [0 1 2 2 1 3] [\"crease\" \"hole\" \"interpolateboundary\"] [2 1 1 0 0 0] [1 2 1] [2.5] {}",
        points(4)
    ));
    let Geometry::SubdivisionMesh { scheme, nverts, verts, tags, .. } = g else { panic!() };
    assert_eq!((scheme.as_str(), nverts, verts), ("loop", vec![3, 3], vec![0, 1, 2, 2, 1, 3]));
    assert_eq!(
        tags,
        [
            SubdivisionTag { name: "crease".into(), ints: vec![1, 2], floats: vec![2.5] },
            SubdivisionTag { name: "hole".into(), ints: vec![1], floats: vec![] },
            SubdivisionTag { name: "interpolateboundary".into(), ints: vec![], floats: vec![] },
        ]
    );
    // Tags and their arguments left out, as Aqsis's examples write it: the
    // parameter list starts where the tags would be.
    let g = geometry(&format!("SubdivisionMesh \"catmull-clark\" [3 3] [0 1 2 2 1 3] {}", points(4)));
    let Geometry::SubdivisionMesh { nverts, tags, vars, .. } = g else { panic!() };
    assert_eq!((nverts, tags.len()), (vec![3, 3], 0));
    assert_eq!(vars.floats("P").map(|p| p.len()), Some(12));
    // A single tag may still come without brackets.
    let g = geometry(&format!(
        "SubdivisionMesh \"catmull-clark\" [3 3] [0 1 2 2 1 3] \"interpolateboundary\" [0 0] [] [] {}",
        points(4)
    ));
    let Geometry::SubdivisionMesh { tags, .. } = g else { panic!() };
    assert_eq!(tags, [SubdivisionTag { name: "interpolateboundary".into(), ints: vec![], floats: vec![] }]);
    let g = geometry(&format!("Curves \"cubic\" [4 7] \"nonperiodic\" {} \"constantwidth\" 0.1", points(11)));
    let Geometry::Curves { cubic: true, nverts, periodic: false, vars } = g else { panic!() };
    assert_eq!(nverts, [4, 7]);
    assert_eq!(vars.get("constantwidth").map(|v| v.class), Some(VarClass::Constant));
    let g = geometry(&format!("Points {} \"width\" [1 2 3]", points(3)));
    let Geometry::Points { vars } = g else { panic!() };
    assert_eq!(vars.floats("width"), Some(&[1.0, 2.0, 3.0][..]));
    let g = geometry(&format!("Blobby 2 [1001 0 1003 0 16 0 2 0 1] [{}] [\"flat.zfile\"]", numbers(20)));
    let Geometry::Blobby { nleaf: 2, code, floats, strings, .. } = g else { panic!() };
    assert_eq!((code.len(), floats.len(), strings), (9, 20, vec!["flat.zfile".to_string()]));
}

#[test]
fn a_nupatch_with_fewer_vertices_than_its_order_has_its_order_reduced() {
    // Two vertices in u with order 4 (and the six knots written for it):
    // a linear span, the knots trimmed one from each end. An odd number
    // of knots to drop takes the extra one from the end.
    let body = format!("NuPatch 2 4 [0 0 0 1 1 1] 0 1 3 5 [0 0 0 0 1 1 1 2] 0 1 {}", points(6));
    let (frames, diags) = run(&format!("WorldBegin\n{body}\nWorldEnd"));
    let Geometry::NuPatch { nu, uorder, uknot, nv, vorder, vknot, .. } = &frames[0].primitives[0].geometry
    else {
        panic!("{diags}")
    };
    assert_eq!((*nu, *uorder, uknot.as_slice()), (2, 2, &[0.0, 0.0, 1.0, 1.0][..]));
    assert_eq!((*nv, *vorder, vknot.as_slice()), (3, 3, &[0.0, 0.0, 0.0, 1.0, 1.0, 1.0][..]));
    assert_eq!(
        diags.lines().filter(|l| l.starts_with("warning")).collect::<Vec<_>>(),
        [
            "warning: this `NuPatch` has 2 vertices in u, fewer than its u order 4; its u order is reduced to 2",
            "warning: this `NuPatch` has 3 vertices in v, fewer than its v order 5; its v order is reduced to 3",
        ]
    );
    assert!(!diags.contains("error"), "{diags}");
}

/// The first line of the only diagnostic of a world body, which must drop
/// its primitive.
fn refused(body: &str) -> String {
    let (frames, diags) = run(&format!("WorldBegin\n{body}\nWorldEnd"));
    assert!(frames[0].primitives.is_empty(), "kept: {body}");
    assert_eq!(diags.matches("\nerror").count() + diags.starts_with("error") as usize, 1, "{diags}");
    diags.lines().next().unwrap().to_string()
}

#[test]
fn positional_arguments_that_do_not_agree() {
    let cases = [
        ("Polygon \"P\" [0 0 0 1 0 0]", "error: \"P\" of this `Polygon` has 6 numbers; a polygon needs at least 3 vertices"),
        ("Polygon \"Cs\" [1 0 0]", "error: `Polygon` has no \"P\" (vertex positions)"),
        ("GeneralPolygon [4 2] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0 0 0 0 1 1 1]", "error: loop 1 of this `GeneralPolygon` has 2 vertices; a loop needs at least 3"),
        ("GeneralPolygon [] \"P\" [0 0 0 1 0 0 1 1 0]", "error: `GeneralPolygon` needs at least one loop"),
        ("GeneralPolygon [3] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]", "error: \"P\" of this `GeneralPolygon` has 4 points, but its loops have 3 vertices"),
        ("PointsPolygons [3 2] [0 1 2 0 1] \"P\" [0 0 0 1 0 0 1 1 0]", "error: polygon 1 of this `PointsPolygons` has 2 vertices; a polygon needs at least 3"),
        ("PointsPolygons [3 3] [0 1 2 0 1] \"P\" [0 0 0 1 0 0 1 1 0]", "error: `vertices` of this `PointsPolygons` has 5 indices, but `nvertices` adds up to 6"),
        ("PointsPolygons [3] [0 -1 2] \"P\" [0 0 0 1 0 0 1 1 0]", "error: `vertices` of this `PointsPolygons` holds the index -1; indices start at 0"),
        ("PointsPolygons [3] [0 1 3] \"P\" [0 0 0 1 0 0 1 1 0]", "error: `vertices` of this `PointsPolygons` refers to point 3, but \"P\" has 3 points"),
        ("PointsGeneralPolygons [1 0] [3] [0 1 2] \"P\" [0 0 0 1 0 0 1 1 0]", "error: polygon 1 of this `PointsGeneralPolygons` has 0 loops; a polygon needs at least 1"),
        ("PointsGeneralPolygons [2] [3] [0 1 2] \"P\" [0 0 0 1 0 0 1 1 0]", "error: `nvertices` of this `PointsGeneralPolygons` has 1 loops, but `nloops` adds up to 2"),
        ("Patch \"bilinaer\" \"P\" [0 0 0 1 0 0 0 1 0 1 1 0]", "error: unknown `Patch` type `bilinaer`; expected \"bilinear\" or \"bicubic\""),
        ("Patch \"bilinear\" \"Cs\" [1 1 1 1 1 1 1 1 1 1 1 1]", "error: `Patch` has no \"P\", \"Pw\" or \"Pz\" (vertex positions)"),
        ("PatchMesh \"bicubic\" 5 \"nonperiodic\" 4 \"nonperiodic\" \"Pz\" [0]", "error: a nonperiodic bicubic `PatchMesh` with u step 3 needs 4, 7, 10, … vertices in u, not 5"),
        ("PatchMesh \"bicubic\" 6 \"periodic\" 4 \"periodic\" \"Pz\" [0]", "error: a periodic bicubic `PatchMesh` with v step 3 needs a multiple of 3 vertices in v, not 4"),
        ("PatchMesh \"bilinear\" 1 \"nonperiodic\" 4 \"nonperiodic\" \"Pz\" [0]", "error: a bilinear `PatchMesh` needs at least 2 vertices in u, not 1"),
        ("PatchMesh \"bilinear\" 2 \"wrapped\" 2 \"nonperiodic\" \"Pz\" [0 0 0 0]", "error: unknown `PatchMesh` wrap `wrapped`; expected \"periodic\" or \"nonperiodic\""),
        ("NuPatch 4 4 [0 0 0 0 1 1 1] 0 1 2 2 [0 0 1 1] 0 1 \"Pz\" [0]", "error: `uknot` of this `NuPatch` has 7 knots; nu + uorder = 8"),
        ("NuPatch 4 4 [0 0 0 0 1 1 1 1] 0 1 2 2 [0 1 0 1] 0 1 \"Pz\" [0]", "error: `vknot` of this `NuPatch` decreases: knot 2 is 0 after 1"),
        ("NuPatch 0 4 [0 0 0 0] 0 1 2 2 [0 0 1 1] 0 1 \"Pz\" [0]", "error: this `NuPatch` needs at least 1 vertex in u, not 0"),
        ("NuPatch 4 0 [0 0 0 0] 0 1 2 2 [0 0 1 1] 0 1 \"Pz\" [0]", "error: `uorder` of this `NuPatch` must be at least 1, not 0"),
        ("NuPatch 4 4 [0 0 0 0 1 1 1 1] 0 2 2 2 [0 0 1 1] 0 1 \"Pz\" [0]", "error: the u range 0 to 2 of this `NuPatch` must be increasing and within its knots' range 0 to 1"),
        ("NuPatch 4 4 [0 0 0 0 1 1 1 1] 0 1 2 2 [0 0 1 1] 0 1 \"Pz\" [0 0 0 0 0 0 0 0]", "error: `NuPatch` has no \"P\" or \"Pw\" (vertex positions)"),
        ("SubdivisionMesh \"catmull-clark\" [4 2] [0 1 2 3 0 1] [] [] [] [] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]", "error: face 1 of this `SubdivisionMesh` has 2 vertices; a face needs at least 3"),
        ("SubdivisionMesh \"loop\" [4] [0 1 2 3] [] [] [] [] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]", "error: face 0 of this `SubdivisionMesh` has 4 vertices; the \"loop\" scheme needs triangles"),
        ("SubdivisionMesh \"catmull-clark\" [3] [0 1 2] [\"crease\"] [2] [0 1] [1] \"P\" [0 0 0 1 0 0 1 1 0]", "error: `nargs` of this `SubdivisionMesh` has 1 numbers; it needs 2 per tag, 2"),
        ("SubdivisionMesh \"catmull-clark\" [3] [0 1 2] [\"crease\"] [2 1] [0] [1] \"P\" [0 0 0 1 0 0 1 1 0]", "error: `intargs` of this `SubdivisionMesh` has 1 integers, but `nargs` asks for 2"),
        ("SubdivisionMesh \"catmull-clark\" [3] [0 1 2] [\"crease\"] [2 1] [0 1] [] \"P\" [0 0 0 1 0 0 1 1 0]", "error: `floatargs` of this `SubdivisionMesh` has 0 numbers, but `nargs` asks for 1"),
        ("Curves \"linear\" [1] \"nonperiodic\" \"P\" [0 0 0]", "error: curve 0 of this `Curves` has 1 vertices; a linear curve needs at least 2"),
        ("Curves \"cubic\" [4 5] \"nonperiodic\" \"P\" [0 0 0]", "error: curve 1 of this `Curves` has 5 vertices; a nonperiodic cubic curve with v step 3 needs 4, 7, 10, …"),
        ("Curves \"cubic\" [4] \"periodic\" \"P\" [0 0 0]", "error: curve 0 of this `Curves` has 4 vertices; a periodic cubic curve with v step 3 needs a multiple of 3"),
        ("Curves \"quadratic\" [4] \"periodic\" \"P\" [0 0 0]", "error: unknown curve type `quadratic`; expected \"linear\" or \"cubic\""),
        ("Curves \"linear\" [] \"periodic\" \"P\" [0 0 0]", "error: `Curves` needs at least one curve"),
        ("Points \"Cs\" [1 1 1]", "error: `Points` has no \"P\" (vertex positions)"),
        ("Blobby 1 [1001 0] [1 2 3] []", "error: the `Blobby` instruction at 0 reads floats 0 to 15 of 3"),
        ("Blobby 1 [1001] [] []", "error: the `Blobby` code ends in the middle of the instruction at 0"),
        ("Blobby 2 [1000 0 0 2 0 1] [1] []", "error: the `Blobby` instruction at 2 uses result 1, but only 1 are made before it"),
        ("Blobby 2 [1000 0] [1] []", "error: this `Blobby` says it has 2 leaves, but its code makes 1"),
        ("Blobby 1 [1003 0 0] [] []", "error: the `Blobby` instruction at 0 reads string 0 of 0"),
        ("Blobby 1 [9] [] []", "error: `9` at 0 is not a `Blobby` operation"),
        ("Blobby 1 [9000 3 0 1] [] []", "error: the `Blobby` instruction at 0 has 3 operands beyond the code"),
    ];
    for (body, message) in cases {
        assert_eq!(refused(body), message, "{body}");
    }
}

#[test]
fn a_bad_tag_drops_the_tag_only() {
    let (frames, diags) = run(
        "WorldBegin SubdivisionMesh \"catmull-clark\" [3] [0 1 2] [\"hole\" \"smooth\" \"crease\"] [1 0 0 0 1 1] [5 0] [1] \"P\" [0 0 0 1 0 0 1 1 0] WorldEnd",
    );
    let Geometry::SubdivisionMesh { tags, .. } = &frames[0].primitives[0].geometry else { panic!() };
    assert!(tags.is_empty());
    let errors: Vec<&str> = diags.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(
        errors,
        [
            "error: the `hole` tag of this `SubdivisionMesh` names face 5, but the mesh has 1 face; ignoring it",
            "error: unknown subdivision tag `smooth`; ignoring it",
            "error: the `crease` tag of this `SubdivisionMesh` needs at least 2 vertex indices and 1 sharpness, not 1 integers and 1 floats; ignoring it",
        ]
    );
    // Creases and corners on vertices the mesh does not have (they were
    // kept without a word).
    let (frames, diags) = run(
        "WorldBegin SubdivisionMesh \"catmull-clark\" [3] [0 1 2] [\"corner\" \"crease\" \"corner\"] [1 1 2 1 1 1] [77 0 3 -1] [1 2 3] \"P\" [0 0 0 1 0 0 1 1 0] WorldEnd",
    );
    let Geometry::SubdivisionMesh { tags, .. } = &frames[0].primitives[0].geometry else { panic!() };
    assert!(tags.is_empty());
    let errors: Vec<&str> = diags.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(
        errors,
        [
            "error: the `corner` tag of this `SubdivisionMesh` names vertex 77, but the mesh has 3 vertices; ignoring it",
            "error: the `crease` tag of this `SubdivisionMesh` names vertex 3, but the mesh has 3 vertices; ignoring it",
            "error: the `corner` tag of this `SubdivisionMesh` names vertex -1, but the mesh has 3 vertices; ignoring it",
        ]
    );
}

#[test]
fn count_errors_point_at_the_values() {
    let (_, diags) = run(
        "WorldBegin\nCurves \"linear\" [2] \"nonperiodic\" \"P\" [0 0 0 1 1 1] \"width\" [1 2 3]\nWorldEnd",
    );
    assert_eq!(
        diags,
        "error: `varying float width` on this `Curves` needs 2 numbers, but 3 were given\n  --> t.rib:2:61\n  |\n\
         2 | Curves \"linear\" [2] \"nonperiodic\" \"P\" [0 0 0 1 1 1] \"width\" [1 2 3]\n  |                                                             ^^^^^^^ 3 numbers\n\n"
    );
    let (_, diags) = run("WorldBegin\nPointsPolygons [3] [0 1 4] \"P\" [0 0 0 1 0 0 1 1 0]\nWorldEnd");
    assert_eq!(
        diags,
        "error: `vertices` of this `PointsPolygons` refers to point 4, but \"P\" has 3 points\n  --> t.rib:2:20\n  |\n\
         2 | PointsPolygons [3] [0 1 4] \"P\" [0 0 0 1 0 0 1 1 0]\n  |                    ^^^^^^^\n\n"
    );
}

#[test]
fn trim_curves_and_their_sense() {
    let a = attributes_of("TrimCurve [1] [2] [0 0 1 1] [0] [1] [2] [0 1] [0 1] [1 1]");
    let t = a.trim_curves.as_ref().unwrap();
    assert_eq!(
        (t.ncurves.clone(), t.order.clone(), t.n.clone(), t.sense_outside),
        (vec![1], vec![2], vec![2], false)
    );
    assert_eq!((t.u.clone(), t.v.clone(), t.w.clone()), (vec![0.0, 1.0], vec![0.0, 1.0], vec![1.0, 1.0]));
    // The sense may be set before or after the curves; no loops clears them.
    let a = attributes_of("Attribute \"trimcurve\" \"sense\" \"outside\" TrimCurve [1] [2] [0 0 1 1] [0] [1] [2] [0 1] [0 1] [1 1]");
    assert!(a.trim_curves.as_ref().unwrap().sense_outside);
    let a = attributes_of("TrimCurve [1] [2] [0 0 1 1] [0] [1] [2] [0 1] [0 1] [1 1] Attribute \"trimcurve\" \"sense\" \"outside\" TrimCurve [] [] [] [] [] [] [] [] []");
    let t = a.trim_curves.as_ref().unwrap();
    assert!(t.ncurves.is_empty() && t.sense_outside);
    for (body, message) in [
        ("TrimCurve [1] [2 2] [0 0 1 1] [0] [1] [2] [0 1] [0 1] [1 1]", "error: `order` of this `TrimCurve` has 2 values, but the loops hold 1 curves"),
        ("TrimCurve [1] [2] [0 0 1] [0] [1] [2] [0 1] [0 1] [1 1]", "error: `knot` of this `TrimCurve` has 3 values; its curves need n + order each, 4 in all"),
        ("TrimCurve [1] [2] [0 0 1 1] [0] [1] [2] [0 1] [0 1] [1]", "error: `w` of this `TrimCurve` has 1 values, but its curves have 2 control points"),
        ("TrimCurve [1] [3] [0 0 1 1 1] [0] [1] [2] [0 1] [0 1] [1 1]", "error: curve 0 of this `TrimCurve` has 2 control points, fewer than its order 3"),
        ("TrimCurve [0] [] [] [] [] [] [] [] []", "error: `ncurves` of this `TrimCurve` holds 0; each must be at least 1"),
        ("TrimCurve [1] [2] [0 1 0 1] [0] [1] [2] [0 1] [0 1] [1 1]", "error: the knots of curve 0 of this `TrimCurve` decrease"),
        ("Basis \"bezeir\" 3 \"bezier\" 3", "error: unknown basis `bezeir`; expected \"bezier\", \"b-spline\", \"catmull-rom\", \"hermite\", \"power\" or 16 numbers"),
        ("Basis \"bezier\" 0 \"bezier\" 3", "error: a basis step must be a positive integer, not 0"),
    ] {
        let (_, diags) = run(&format!("WorldBegin {body} WorldEnd"));
        assert_eq!(diags.lines().next().unwrap(), message, "{body}");
    }
}

#[test]
fn geometry_teapot_is_the_utah_teapot_in_bezier_patch_meshes() {
    // NCCA's lecture scenes and many examples draw PRMan's built-in teapot.
    let (frames, diags) = run(
        "WorldBegin Basis \"catmull-rom\" 1 \"catmull-rom\" 1 Geometry \"teapot\" Sphere 1 -1 1 360 WorldEnd",
    );
    assert_eq!(diags, "");
    let f = &frames[0];
    // Body, lid, and two halves each of handle and spout; then the sphere.
    assert_eq!(f.primitives.len(), 7);
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    let mut shapes = vec![];
    for p in &f.primitives[..6] {
        // Bézier whatever the current basis, which the sphere after it keeps.
        assert_eq!(p.attributes.basis, (CubicBasis::BEZIER, CubicBasis::BEZIER));
        let Geometry::PatchMesh {
            kind: PatchKind::Bicubic,
            nu,
            uperiodic: false,
            nv,
            vperiodic: false,
            vars,
        } = &p.geometry
        else {
            panic!("{:?}", p.geometry)
        };
        shapes.push((*nu, *nv));
        let Some(ParamValue::Floats(v)) = vars.list.iter().find(|v| v.name == "P").map(|v| &v.data) else {
            panic!("no P")
        };
        assert_eq!(v.len() as u32, nu * nv * 3);
        for q in v.chunks(3) {
            for c in 0..3 {
                lo[c] = lo[c].min(q[c]);
                hi[c] = hi[c].max(q[c]);
            }
        }
    }
    assert_eq!(shapes, [(13, 10), (13, 7), (4, 7), (4, 7), (4, 7), (4, 7)]);
    // z up from its base at 0 to the lid's knob at 3; the handle at −x, the
    // spout's tip at +x.
    assert_eq!((lo, hi), ([-3.0, -2.0, 0.0], [3.525, 2.0, 3.0]));
    assert_eq!(f.primitives[6].attributes.basis.0, CubicBasis::CATMULL_ROM);
    let (_, diags) =
        run("WorldBegin MotionBegin [0 1] Geometry \"teapot\" Geometry \"teapot\" MotionEnd WorldEnd");
    assert!(
        diags.starts_with("error: `Geometry \"teapot\"` cannot be a sample of a motion block"),
        "{diags}"
    );
}

/// "nowrap", which some exporters write for a wrap mode, is read as the
/// peers read it — "nonperiodic" — with a warning, and the mesh is kept.
#[test]
fn a_nowrap_patch_mesh_is_read_as_nonperiodic_with_a_warning() {
    let (frames, diags) =
        run("WorldBegin\nPatchMesh \"bilinear\" 2 \"nowrap\" 2 \"nonperiodic\" \"P\" [0 0 0 1 0 0 0 1 0 1 1 0]\nWorldEnd\n");
    assert_eq!(
        diags,
        "warning: `PatchMesh` wrap `nowrap` is not RenderMan's; read as \"nonperiodic\"
  --> t.rib:2:24
  |
2 | PatchMesh \"bilinear\" 2 \"nowrap\" 2 \"nonperiodic\" \"P\" [0 0 0 1 0 0 0 1 0 1 1 0]
  |                        ^^^^^^^^

"
    );
    assert_eq!(frames[0].primitives.len(), 1);
    let same = geometry(
        "PatchMesh \"bilinear\" 2 \"nonperiodic\" 2 \"nonperiodic\" \"P\" [0 0 0 1 0 0 0 1 0 1 1 0]",
    );
    assert_eq!(format!("{:?}", frames[0].primitives[0].geometry), format!("{same:?}"));
}

#[test]
fn an_mpoint_variable_is_ignored_and_its_blobby_kept() {
    // PRMan's blobby examples give each element a reference frame as
    // `"vertex mpoint Pref"` (16 numbers per element); the type is read,
    // the variable ignored with a warning, and the blobby still renders.
    let matrix = "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1";
    let (frames, diags) = run(&format!(
        "WorldBegin\nBlobby 2 [1001 0 1001 16 0 2 0 1] [{matrix} {matrix}] [\"\"]\n\"vertex mpoint Pref\" [{matrix} {matrix}]\nWorldEnd"
    ));
    assert_eq!(
        diags,
        "warning: `vertex mpoint Pref` on this `Blobby`: `mpoint` variables (PRMan's per-element reference transformations) are not supported; ignoring it
  --> t.rib:3:1
  |
3 | \"vertex mpoint Pref\" [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1]
  | ^^^^^^^^^^^^^^^^^^^^

"
    );
    assert_eq!(frames[0].primitives.len(), 1);
    let Geometry::Blobby { nleaf: 2, vars, .. } = &frames[0].primitives[0].geometry else {
        panic!("not the blobby")
    };
    assert!(vars.list.iter().all(|v| v.name != "Pref"));
}

/// Exporters written for PRMan give `hole` and `interpolateboundary` a
/// float they do not take, and PRMan's own tags (`smoothtriangles`, …): the
/// floats and those tags are dropped with a warning, the mesh and its holes
/// kept. A tag no renderer knows stays an error.
#[test]
fn prman_subdivision_tags_and_stray_floats_are_warnings() {
    let mesh = "SubdivisionMesh \"catmull-clark\" [4 4] [0 1 2 3 1 4 5 2]";
    let p = "\"P\" [0 0 0 1 0 0 1 1 0 0 1 0 2 0 0 2 1 0]";
    let tags = "[\"hole\" \"interpolateboundary\" \"smoothtriangles\"] [1 1 0 1 1 0] [1 1] [0 0]";
    let (frames, diags) = run(&format!("WorldBegin\n{mesh}\n{tags}\n{p}\nWorldEnd\n"));
    let at = "  --> t.rib:3:1
  |
3 | [\"hole\" \"interpolateboundary\" \"smoothtriangles\"] [1 1 0 1 1 0] [1 1] [0 0]
  | ^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^

";
    assert_eq!(
        diags,
        format!(
            "warning: the `hole` tag of this `SubdivisionMesh` takes no floats; ignoring its 1 float
{at}warning: the `interpolateboundary` tag of this `SubdivisionMesh` takes no floats; ignoring its 1 float
{at}warning: PRMan's subdivision tag `smoothtriangles` is not supported; ignoring it
{at}"
        )
    );
    let tags = match &frames[0].primitives[0].geometry {
        Geometry::SubdivisionMesh { tags, .. } => tags.clone(),
        other => panic!("{other:?}"),
    };
    let kept: Vec<_> = tags.iter().map(|t| (t.name.as_str(), t.ints.clone(), t.floats.len())).collect();
    assert_eq!(kept, [("hole", vec![1], 0), ("interpolateboundary", vec![], 0)]);
    let (_, diags) = run(&format!("WorldBegin\n{mesh}\n[\"hloe\"] [1 0] [1] []\n{p}\nWorldEnd\n"));
    assert!(diags.starts_with("error: unknown subdivision tag `hloe`; ignoring it\n"), "{diags}");
}

/// Exporters for Aqsis leave its plug-in leaves (9000) out of `nleaf`, and
/// PRMan's blobby examples give one `Cs` for all the leaves: both are read
/// as Aqsis reads them, with a warning. A count that is simply wrong stays
/// an error.
#[test]
fn a_blobby_nleaf_without_its_plugin_leaves_and_one_cs_for_all_are_warnings() {
    let e = "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1";
    let (frames, diags) = run(&format!(
        "WorldBegin\nBlobby 2\n[1001 0 1001 16 9000 0 0 3 0 1 2]\n[{e} {e}] [\"\"]\n\"varying color Cs\" [1 0 0]\nWorldEnd\n"
    ));
    assert_eq!(
        diags,
        "warning: this `Blobby` says it has 2 leaves and its code makes 3: its plug-in leaves are left out of the count, as Aqsis leaves them
  --> t.rib:2:8
  |
2 | Blobby 2
  |        ^

warning: `varying color Cs` on this `Blobby` needs 6 numbers (2 × 3), but 3 were given: the one value is used for every leaf, as Aqsis uses it
  --> t.rib:5:20
  |
5 | \"varying color Cs\" [1 0 0]
  |                    ^^^^^^^ 3 numbers

"
    );
    assert!(matches!(frames[0].primitives[0].geometry, Geometry::Blobby { nleaf: 2, .. }));
    let (_, diags) =
        run(&format!("WorldBegin\nBlobby 3 [1001 0 1001 16 0 2 0 1] [{e} {e}] [\"\"]\nWorldEnd\n"));
    assert!(
        diags.starts_with("error: this `Blobby` says it has 3 leaves, but its code makes 2\n"),
        "{diags}"
    );
}
