//! Every primitive rendered and checked against closed forms: the area it
//! covers (the sum of the alpha channel under a box filter one pixel wide,
//! so that each sample weighs 1/16 of a pixel), its silhouette, and that
//! the grids of one primitive meet without cracks.
//!
//! Tolerances: the samples are jittered, so an edge pixel's coverage is
//! right only on average; along a silhouette of length L pixels the sum
//! is off by about √L/16 px² at most, a few parts in 10⁴ of the areas
//! here. Curved outlines are polygons of micropolygon edges, short by
//! about (2π/n)²/6 of the area for n edges around — below 10⁻⁴ at the
//! rates used. The tests allow 0.3% (0.5% for the disk, as issue 6 asks),
//! ten times both.

use sheen_diag::{CollectingReporter, Diagnostic};
use sheen_math::{Matrix, Vec3};
use sheen_reyes::testing::{closed_form_options, frame, primitive, trim_circle, unit_circle, CIRCLE_KNOTS};
use sheen_reyes::{render, RenderSettings, RenderedImage};
use sheen_scene::{Attributes, Frame, Geometry, Options, PrimVars, Projection, Quantize};
use std::f64::consts::PI;

fn run(frame: &Frame) -> (RenderedImage, Vec<Diagnostic>) {
    let reporter = CollectingReporter::default();
    let mut out = render(frame, &RenderSettings::default(), &reporter);
    assert_eq!(out.images.len(), 1);
    (out.images.remove(0), reporter.take())
}

fn messages(d: &[Diagnostic]) -> Vec<String> {
    d.iter().map(|d| format!("{}: {}", d.severity, d.message)).collect()
}

/// Float output over a `size`-pixel square showing [-h, h]² of screen
/// space (orthographic), 4 × 4 samples, box filter 1 × 1.
fn options(size: u32, h: f32) -> Options {
    Options {
        quantize: Quantize { one: 0.0, min: 0.0, max: 0.0, dither: 0.0 },
        screen_window: Some([-h, h, -h, h]),
        ..closed_form_options(size)
    }
}

fn alpha_sum(image: &RenderedImage) -> f64 {
    let mut sum = 0.0;
    for y in 0..image.height {
        for x in 0..image.width {
            sum += image.value(x, y, 3) as f64;
        }
    }
    sum
}

/// The area a primitive covers on screen, in screen units², rendered at
/// `size` pixels over [-h, h]², with no warnings.
fn coverage(geometry: Geometry, at: Matrix, size: u32, h: f32) -> f64 {
    let p = primitive(geometry, Attributes::default(), at);
    let (image, diags) = run(&frame(options(size, h), Projection::Orthographic, vec![p], vec![]));
    assert!(diags.is_empty(), "{:?}", messages(&diags));
    let pixel = (2.0 * h as f64 / size as f64).powi(2);
    alpha_sum(&image) * pixel
}

fn close(got: f64, want: f64, tolerance: f64, what: &str) {
    let err = got / want - 1.0;
    eprintln!("{what}: {got:.5} vs {want:.5} (relative error {err:+.2e})");
    assert!(err.abs() < tolerance, "{what}: {got} vs {want}");
}

/// Object space turned so that its z axis runs along camera y (seen from
/// the side), 10 units away.
fn side_on() -> Matrix {
    Matrix::rotate(-std::f32::consts::FRAC_PI_2, Vec3::new(1.0, 0.0, 0.0))
        * Matrix::translate(Vec3::new(0.0, 0.0, 10.0))
}

/// Object space 10 units down the view axis, looking along its z.
fn end_on() -> Matrix {
    Matrix::translate(Vec3::new(0.0, 0.0, 10.0))
}

const V: PrimVars = PrimVars { list: vec![] };

#[test]
fn a_disk_covers_pi_r_squared() {
    let disk = |thetamax: f32| Geometry::Disk { height: 0.5, radius: 1.7, thetamax, vars: V };
    close(coverage(disk(360.0), end_on(), 201, 2.0), PI * 1.7 * 1.7, 0.005, "disk");
    close(coverage(disk(90.0), end_on(), 201, 2.0), PI * 1.7 * 1.7 / 4.0, 0.005, "quarter disk");
    close(coverage(disk(-270.0), end_on(), 201, 2.0), PI * 1.7 * 1.7 * 0.75, 0.005, "three-quarter disk");
}

#[test]
fn cylinders_and_cones_cover_their_projections() {
    let cylinder = Geometry::Cylinder { radius: 0.8, zmin: -1.0, zmax: 1.5, thetamax: 360.0, vars: V };
    close(coverage(cylinder, side_on(), 201, 2.0), 1.6 * 2.5, 0.003, "cylinder from the side");
    // Half a turn seen from the side still spans the full width.
    let half = Geometry::Cylinder { radius: 0.8, zmin: -1.0, zmax: 1.5, thetamax: 180.0, vars: V };
    close(coverage(half, side_on(), 201, 2.0), 1.6 * 2.5, 0.003, "half cylinder from the side");
    let cone = Geometry::Cone { height: 1.5, radius: 1.2, thetamax: 360.0, vars: V };
    close(coverage(cone.clone(), side_on(), 201, 2.0), 1.2 * 1.5, 0.003, "cone from the side");
    close(coverage(cone, end_on(), 201, 2.0), PI * 1.44, 0.003, "cone end on");
}

#[test]
fn paraboloids_hyperboloids_and_tori_cover_their_projections() {
    // From the side: 2∫ rmax √(z/zmax) dz over [0, zmax] = (4/3) rmax zmax.
    let para = Geometry::Paraboloid { rmax: 1.2, zmin: 0.0, zmax: 1.8, thetamax: 360.0, vars: V };
    close(
        coverage(para.clone(), side_on(), 201, 2.0),
        4.0 / 3.0 * 1.2 * 1.8,
        0.003,
        "paraboloid from the side",
    );
    close(coverage(para, end_on(), 201, 2.0), PI * 1.44, 0.003, "paraboloid end on");
    // The line from (1, 0, −1) to (0, 1, 1) sweeps out radii from 1/√2 to
    // 1: end on, an annulus.
    let hyper =
        Geometry::Hyperboloid { point1: [1.0, 0.0, -1.0], point2: [0.0, 1.0, 1.0], thetamax: 360.0, vars: V };
    close(coverage(hyper, end_on(), 201, 1.2), PI * 0.5, 0.003, "hyperboloid end on");
    // End on, a torus is the annulus from R − r to R + r: 4πRr.
    let torus = Geometry::Torus {
        major_radius: 1.2,
        minor_radius: 0.4,
        phimin: 0.0,
        phimax: 360.0,
        thetamax: 360.0,
        vars: V,
    };
    close(coverage(torus, end_on(), 201, 2.0), 4.0 * PI * 1.2 * 0.4, 0.003, "torus end on");
    // Its upper half seen from the side: at height z ∈ [0, r] it spans
    // |x| ≤ R + √(r² − z²), so it covers 2Rr + πr²/2.
    let upper = Geometry::Torus {
        major_radius: 1.2,
        minor_radius: 0.4,
        phimin: 0.0,
        phimax: 180.0,
        thetamax: 360.0,
        vars: V,
    };
    let (big, r) = (1.2f64, 0.4f64);
    let want = 2.0 * big * r + PI * r * r / 2.0;
    close(coverage(upper, side_on(), 201, 2.0), want, 0.003, "upper half torus from the side");
}

/// Pixels whose centres lie at least a pixel inside the disc of radius
/// `r` (pixels) about the image centre, and whose alpha is not 1.
fn holes_inside(image: &RenderedImage, r: f32) -> Vec<(u32, u32, f32)> {
    let c = image.width as f32 / 2.0;
    let mut holes = vec![];
    for y in 0..image.height {
        for x in 0..image.width {
            let (dx, dy) = (x as f32 + 0.5 - c, y as f32 + 0.5 - c);
            if (dx * dx + dy * dy).sqrt() < r - 1.0 && image.value(x, y, 3) != 1.0 {
                holes.push((x, y, image.value(x, y, 3)));
            }
        }
    }
    holes
}

#[test]
fn grids_of_one_sphere_meet_without_cracks() {
    // Close under a wide lens, the sphere's pieces differ a lot in size;
    // tiny grids make many of them, at many different rates. Its near
    // half only, so that nothing behind can fill a crack: from 2 units
    // away its rim (z = 0, radius 1) is at half the half width, and inside
    // that only the near side covers the screen.
    let mut o = options(160, 1.0);
    o.grid_size = 4;
    o.screen_window = None;
    let at = Matrix::rotate(0.5, Vec3::new(0.0, 0.0, 1.0)) * Matrix::translate(Vec3::new(0.0, 0.0, 2.0));
    let sphere = Geometry::Sphere { radius: 1.0, zmin: -1.0, zmax: 0.0, thetamax: 360.0, vars: V };
    let attributes = Attributes { shading_rate: 6.0, ..Attributes::default() };
    let f = frame(o, Projection::Perspective { fov: 90.0 }, vec![primitive(sphere, attributes, at)], vec![]);
    let (image, diags) = run(&f);
    assert!(diags.is_empty(), "{:?}", messages(&diags));
    let holes = holes_inside(&image, 40.0);
    assert!(
        holes.is_empty(),
        "{} pixels let the background through: {:?}",
        holes.len(),
        &holes[..holes.len().min(10)]
    );
}

fn points_var(name: &str, array: Option<u32>, data: Vec<f32>) -> sheen_scene::PrimVar {
    let ty = if array.is_some() { sheen_rsl::ValueType::Float } else { sheen_rsl::ValueType::Point };
    sheen_scene::PrimVar {
        name: name.into(),
        class: sheen_scene::VarClass::Vertex,
        ty,
        array,
        data: sheen_rsl::ParamValue::Floats(data),
    }
}

/// A 4 × 4 grid of control points one unit apart in the plane z = 0,
/// centred on the origin.
fn flat_grid() -> PrimVars {
    let p = (0..16).flat_map(|k| [(k % 4) as f32 - 1.5, (k / 4) as f32 - 1.5, 0.0]).collect();
    PrimVars { list: vec![points_var("P", None, p)] }
}

/// The area a patch covers under `basis` in u and v.
fn patch_coverage(geometry: Geometry, basis: sheen_scene::CubicBasis) -> f64 {
    let attributes = Attributes { basis: (basis, basis), ..Attributes::default() };
    let p = primitive(geometry, attributes, end_on());
    let (image, diags) = run(&frame(options(201, 2.0), Projection::Orthographic, vec![p], vec![]));
    assert!(diags.is_empty(), "{:?}", messages(&diags));
    alpha_sum(&image) * (4.0 / 201.0f64).powi(2)
}

#[test]
fn flat_patches_cover_their_areas() {
    use sheen_scene::{CubicBasis, PatchKind};
    let bilinear = Geometry::Patch {
        kind: PatchKind::Bilinear,
        vars: PrimVars {
            list: vec![points_var(
                "P",
                None,
                vec![-1.0, -1.0, 0.0, 1.5, -1.0, 0.0, -0.5, 1.0, 0.0, 2.0, 1.0, 0.0],
            )],
        },
    };
    // A parallelogram 2.5 wide and 2 high.
    close(patch_coverage(bilinear, CubicBasis::BEZIER), 5.0, 0.003, "bilinear patch");
    let bicubic = || Geometry::Patch { kind: PatchKind::Bicubic, vars: flat_grid() };
    // Evenly spaced points: a Bézier patch spans the whole 3 × 3; a
    // uniform B-spline or a Catmull–Rom spline the middle 1 × 1.
    close(patch_coverage(bicubic(), CubicBasis::BEZIER), 9.0, 0.003, "bezier patch");
    close(patch_coverage(bicubic(), CubicBasis::B_SPLINE), 1.0, 0.003, "b-spline patch");
    close(patch_coverage(bicubic(), CubicBasis::CATMULL_ROM), 1.0, 0.003, "catmull-rom patch");
    // A B-spline mesh of 4 × 5 points: 1 × 2 patches of 1 × 1.
    let p = (0..20).flat_map(|k| [(k % 4) as f32 - 1.5, (k / 4) as f32 - 2.0, 0.0]).collect();
    let mesh = Geometry::PatchMesh {
        kind: PatchKind::Bicubic,
        nu: 4,
        uperiodic: false,
        nv: 5,
        vperiodic: false,
        vars: PrimVars { list: vec![points_var("P", None, p)] },
    };
    close(patch_coverage(mesh, CubicBasis::B_SPLINE), 2.0, 0.003, "b-spline patch mesh");
}

#[test]
fn a_nurbs_disk_covers_pi_r_squared() {
    // The exact rational circle of radius 1.6 swept to its centre.
    let mut pw = vec![];
    for scale in [1.6, 0.0] {
        for ((x, y), w) in unit_circle() {
            pw.extend([scale * x * w, scale * y * w, 0.0, w]);
        }
    }
    let disk = Geometry::NuPatch {
        nu: 9,
        uorder: 3,
        uknot: CIRCLE_KNOTS.to_vec(),
        umin: 0.0,
        umax: 1.0,
        nv: 2,
        vorder: 2,
        vknot: vec![0.0, 0.0, 1.0, 1.0],
        vmin: 0.0,
        vmax: 1.0,
        vars: PrimVars { list: vec![points_var("Pw", Some(4), pw)] },
    };
    close(coverage(disk, end_on(), 201, 2.0), PI * 1.6 * 1.6, 0.003, "NURBS disk");
}

#[test]
fn trimmed_patches_cover_exactly_what_the_curves_leave() {
    // A flat bilinear NURBS square [-1.5, 1.5]², u, v ∈ [0, 1], with a
    // circle of radius 0.3 in (u, v) — 0.9 on screen — cut out of it, or
    // (the other sense) kept alone.
    let square = Geometry::NuPatch {
        nu: 2,
        uorder: 2,
        uknot: vec![0.0, 0.0, 1.0, 1.0],
        umin: 0.0,
        umax: 1.0,
        nv: 2,
        vorder: 2,
        vknot: vec![0.0, 0.0, 1.0, 1.0],
        vmin: 0.0,
        vmax: 1.0,
        vars: PrimVars {
            list: vec![points_var(
                "P",
                None,
                vec![-1.5, -1.5, 0.0, 1.5, -1.5, 0.0, -1.5, 1.5, 0.0, 1.5, 1.5, 0.0],
            )],
        },
    };
    let hole = PI * 0.9 * 0.9;
    for (outside, want, what) in
        [(false, 9.0 - hole, "square with a hole"), (true, hole, "disc kept by the outside sense")]
    {
        let trim = Some(std::sync::Arc::new(trim_circle(0.45, 0.55, 0.3, outside)));
        // Coarse micropolygons, so that most samples near the circle are
        // decided by the curve rather than by whole micropolygons.
        let attributes = Attributes { trim_curves: trim, shading_rate: 16.0, ..Attributes::default() };
        let p = primitive(square.clone(), attributes, end_on());
        let (image, diags) = run(&frame(options(201, 2.0), Projection::Orthographic, vec![p], vec![]));
        assert!(diags.is_empty(), "{:?}", messages(&diags));
        close(alpha_sum(&image) * (4.0 / 201.0f64).powi(2), want, 0.003, what);
    }
}

fn float_var(name: &str, class: sheen_scene::VarClass, data: Vec<f32>) -> sheen_scene::PrimVar {
    sheen_scene::PrimVar {
        name: name.into(),
        class,
        ty: sheen_rsl::ValueType::Float,
        array: None,
        data: sheen_rsl::ParamValue::Floats(data),
    }
}

#[test]
fn a_straight_curve_covers_width_times_length() {
    use sheen_scene::VarClass;
    // From (-1.2, -0.7) to (1.3, 0.9): length √(2.5² + 1.6²); its ends are
    // cut square across it.
    let length = (2.5f64 * 2.5 + 1.6 * 1.6).sqrt();
    let p = |z: f32| points_var("P", None, vec![-1.2, -0.7, z, 1.3, 0.9, z]);
    let width = float_var("constantwidth", VarClass::Constant, vec![0.3]);
    let linear = Geometry::Curves {
        cubic: false,
        nverts: vec![2],
        periodic: false,
        vars: PrimVars { list: vec![p(0.0), width.clone()] },
    };
    close(coverage(linear, end_on(), 201, 2.0), 0.3 * length, 0.003, "linear curve");
    // The same line as a cubic Bézier with its inner points on it, and a
    // width varying from 0.2 to 0.4 (a trapezoid of mean width 0.3).
    let (a, b) = ([-1.2f32, -0.7], [1.3f32, 0.9]);
    let at = |t: f32| [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, 0.0];
    let pts: Vec<f32> = [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0].iter().flat_map(|&t| at(t)).collect();
    let widths = float_var("width", VarClass::Varying, vec![0.2, 0.4]);
    let cubic = Geometry::Curves {
        cubic: true,
        nverts: vec![4],
        periodic: false,
        vars: PrimVars { list: vec![points_var("P", None, pts), widths] },
    };
    close(coverage(cubic, end_on(), 201, 2.0), 0.3 * length, 0.003, "cubic curve of varying width");
}

#[test]
fn a_point_covers_a_disc_of_its_width() {
    use sheen_scene::VarClass;
    // One point of width 1.5, and a row of five of width 0.4 across the
    // view (constant width).
    let one = Geometry::Points {
        vars: PrimVars {
            list: vec![
                points_var("P", None, vec![0.3, -0.2, 0.0]),
                float_var("width", VarClass::Varying, vec![1.5]),
            ],
        },
    };
    close(coverage(one, end_on(), 201, 2.0), PI * 0.75 * 0.75, 0.003, "one point");
    let row: Vec<f32> = (0..5).flat_map(|k| [-1.5 + 0.75 * k as f32, 1.0, 0.0]).collect();
    let five = Geometry::Points {
        vars: PrimVars {
            list: vec![points_var("P", None, row), float_var("constantwidth", VarClass::Constant, vec![0.4])],
        },
    };
    close(coverage(five, end_on(), 201, 2.0), 5.0 * PI * 0.2 * 0.2, 0.003, "five points");
}

#[test]
fn a_large_point_is_round() {
    use sheen_scene::VarClass;
    // 37.7 pixels in radius: every pixel whose centre is a pixel inside the
    // circle is covered, and every one a pixel outside it is not (an
    // octagon's edges fell 2.9 pixels short of the circle between corners).
    let one = Geometry::Points {
        vars: PrimVars {
            list: vec![points_var("P", None, vec![0.0; 3]), float_var("width", VarClass::Varying, vec![1.5])],
        },
    };
    let p = primitive(one, Attributes::default(), end_on());
    let (image, diags) = run(&frame(options(201, 2.0), Projection::Orthographic, vec![p], vec![]));
    assert!(diags.is_empty(), "{:?}", messages(&diags));
    let r = 0.75 * 201.0 / 4.0;
    for y in 0..201 {
        for x in 0..201 {
            let d = ((x as f32 + 0.5 - 100.5).powi(2) + (y as f32 + 0.5 - 100.5).powi(2)).sqrt();
            let a = image.value(x, y, 3);
            if d < r - 1.0 {
                assert_eq!(a, 1.0, "({x}, {y}) {d} px from the centre");
            } else if d > r + 1.0 {
                assert_eq!(a, 0.0, "({x}, {y}) {d} px from the centre");
            }
        }
    }
}

#[test]
fn broken_primitives_warn_and_never_panic() {
    use sheen_scene::{PatchKind, VarClass};
    let nan = f32::NAN;
    let inf = f32::INFINITY;
    let pv = |p: Vec<f32>| PrimVars { list: vec![points_var("P", None, p)] };
    let quad = vec![-1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 1.0, 1.0, 0.0, -1.0, 1.0, 0.0];
    let mut with_nan = quad.clone();
    with_nan[4] = nan;
    let mut with_inf = quad.clone();
    with_inf[6] = inf;
    let geometry = vec![
        Geometry::Sphere { radius: nan, zmin: -1.0, zmax: 1.0, thetamax: 360.0, vars: V },
        Geometry::Cylinder { radius: 1.0, zmin: inf, zmax: 1.0, thetamax: 360.0, vars: V },
        Geometry::Torus {
            major_radius: 1.0,
            minor_radius: 0.5,
            phimin: 0.0,
            phimax: nan,
            thetamax: 360.0,
            vars: V,
        },
        Geometry::Hyperboloid { point1: [0.0; 3], point2: [0.0, 0.0, 1.0], thetamax: 360.0, vars: V },
        Geometry::Polygon { vars: pv(with_nan.clone()) },
        Geometry::GeneralPolygon {
            loops: vec![4, 3],
            vars: pv([quad.clone(), vec![5.0, 5.0, 0.0, 6.0, 5.0, 0.0, 6.0, 6.0, 0.0]].concat()),
        },
        // A bow tie, a face with an index out of range, a face with an
        // infinite vertex, a face of zero area, too few indices.
        Geometry::GeneralPolygon {
            loops: vec![4],
            vars: pv(vec![0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]),
        },
        Geometry::PointsPolygons {
            nverts: vec![4, 3, 3, 3],
            verts: vec![0, 1, 2, 3, 0, 1, 9, 0, 1, 3, 3, 1, 1],
            vars: pv(with_inf.clone()),
        },
        Geometry::PointsPolygons { nverts: vec![4], verts: vec![0, 1], vars: pv(quad.clone()) },
        Geometry::PointsGeneralPolygons {
            nloops: vec![2],
            nverts: vec![4],
            verts: vec![0, 1, 2, 3],
            vars: pv(quad.clone()),
        },
        Geometry::Patch { kind: PatchKind::Bilinear, vars: pv(with_nan.clone()) },
        Geometry::Patch { kind: PatchKind::Bicubic, vars: pv(quad.clone()) },
        Geometry::PatchMesh {
            kind: PatchKind::Bicubic,
            nu: 5,
            uperiodic: false,
            nv: 4,
            vperiodic: true,
            vars: pv(vec![0.0; 60]),
        },
        Geometry::NuPatch {
            nu: 2,
            uorder: 2,
            uknot: vec![0.0, 1.0, 0.5, 1.0],
            umin: 0.0,
            umax: 1.0,
            nv: 2,
            vorder: 2,
            vknot: vec![0.0, 0.0, 1.0, 1.0],
            vmin: 0.0,
            vmax: 1.0,
            vars: pv(quad.clone()),
        },
        Geometry::NuPatch {
            nu: 2,
            uorder: 2,
            uknot: vec![0.0, 0.0, 1.0, 1.0],
            umin: nan,
            umax: inf,
            nv: 2,
            vorder: 2,
            vknot: vec![0.0, 0.0, 1.0, 1.0],
            vmin: 0.0,
            vmax: 1.0,
            vars: PrimVars { list: vec![points_var("Pw", Some(4), [0.0, 0.0, 0.0, 0.0].repeat(4))] },
        },
        Geometry::Curves { cubic: true, nverts: vec![3], periodic: false, vars: pv(quad[..9].to_vec()) },
        Geometry::Curves { cubic: false, nverts: vec![4], periodic: true, vars: pv(with_nan.clone()) },
        Geometry::Points {
            vars: PrimVars {
                list: vec![
                    points_var("P", None, with_inf.clone()),
                    float_var("width", VarClass::Varying, vec![nan, 1.0, -1.0, 0.0]),
                ],
            },
        },
    ];
    let prims = geometry.into_iter().map(|g| primitive(g, Attributes::default(), end_on())).collect();
    let start = std::time::Instant::now();
    let (_, diags) = run(&frame(options(48, 2.0), Projection::Orthographic, prims, vec![]));
    assert!(start.elapsed().as_secs() < 30);
    let text = messages(&diags);
    eprintln!("{text:#?}");
    assert!(text.iter().all(|m| m.starts_with("warning: ")), "{text:?}");
    for expected in [
        "warning: Sphere has a parameter that is not a finite number; it is skipped",
        "warning: Polygon has a vertex that is not a finite number; it is skipped",
        "warning: PointsPolygons has 1 face with vertex indices out of range; it is skipped",
        "warning: PointsPolygons has 1 face with vertices that are not finite numbers; it is skipped",
        "warning: GeneralPolygon has 1 face that is not a simple polygon; it is triangulated as well as it can be",
        "warning: NuPatch has knots along u that decrease; it is skipped",
        "warning: Points has 2 points whose position or width is not a finite number; they are skipped",
    ] {
        assert!(text.iter().any(|m| m == expected), "missing {expected:?} in {text:#?}");
    }
}

#[test]
fn a_flat_subdivision_mesh_covers_its_area_less_its_holes() {
    use sheen_scene::SubdivisionTag;
    // 3 × 3 quads of side 1 in the plane: evenly spaced vertices stay
    // where they are in the limit (Catmull–Clark reproduces linear
    // functions), so with its boundary interpolated the surface is the
    // 3 × 3 square, and a hole is one unit square.
    let p: Vec<f32> = (0..16).flat_map(|k| [(k % 4) as f32 - 1.5, (k / 4) as f32 - 1.5, 0.0]).collect();
    let mut verts = vec![];
    for j in 0..3 {
        for i in 0..3 {
            let at = |i: u32, j: u32| j * 4 + i;
            verts.extend([at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    let tag = |name: &str, ints: Vec<i32>| SubdivisionTag { name: name.into(), ints, floats: vec![] };
    let mesh = |tags: Vec<SubdivisionTag>| Geometry::SubdivisionMesh {
        scheme: "catmull-clark".into(),
        nverts: vec![4; 9],
        verts: verts.clone(),
        tags,
        vars: PrimVars { list: vec![points_var("P", None, p.clone())] },
    };
    close(
        coverage(mesh(vec![tag("interpolateboundary", vec![])]), end_on(), 201, 2.0),
        9.0,
        0.003,
        "flat subdivision mesh",
    );
    let holed = mesh(vec![tag("interpolateboundary", vec![]), tag("hole", vec![4])]);
    close(coverage(holed, end_on(), 201, 2.0), 8.0, 0.003, "with a hole");
    // Without the boundary tag only the middle face has a limit surface.
    close(coverage(mesh(vec![]), end_on(), 201, 2.0), 1.0, 0.003, "boundary not interpolated");
}

#[test]
fn a_blob_is_a_sphere_where_its_field_is_a_half() {
    // One ellipsoid: the unit sphere scaled by 3, whose field (1 − r²)³
    // is ½ at r = 3·√(1 − ½^⅓). The surface is cut from a lattice of 72
    // cubes across the blob's bound, its vertices on the true surface and
    // its flat triangles within about (cell / r)²/8 of it: 0.1% of the
    // area here, so the test allows 0.5%.
    let floats = Matrix::scale(Vec3::splat(3.0)).to_row_major().to_vec();
    let blob = Geometry::Blobby { nleaf: 1, code: vec![1001, 0], floats, strings: vec![], vars: V };
    let r = 3.0 * (1.0 - 0.5f64.cbrt()).sqrt();
    close(coverage(blob, end_on(), 201, 2.0), PI * r * r, 0.005, "blob");
    // Two ellipsoids far apart are two such spheres; one code with no
    // operator adds its leaves.
    let mut floats = (Matrix::scale(Vec3::splat(1.5)) * Matrix::translate(Vec3::new(-1.0, 0.0, 0.0)))
        .to_row_major()
        .to_vec();
    floats.extend(
        (Matrix::scale(Vec3::splat(1.5)) * Matrix::translate(Vec3::new(1.0, 0.0, 0.0))).to_row_major(),
    );
    let r = 1.5 * (1.0 - 0.5f64.cbrt()).sqrt();
    let two = Geometry::Blobby { nleaf: 2, code: vec![1001, 0, 1001, 16], floats, strings: vec![], vars: V };
    close(coverage(two, end_on(), 201, 2.0), 2.0 * PI * r * r, 0.005, "two blobs");
}

#[test]
fn primitive_variables_of_every_class_reach_the_shader() {
    use sheen_diag::SourceMap;
    use sheen_rsl::CompileOptions;
    use sheen_scene::{ShaderInstance, ShadingInterpolation, VarClass};
    let source =
        "surface show(varying float k = 0; uniform float f = 0; varying point q = 0; float c = 0) { \
                  Ci = color(k + c, f, zcomp(q)); Oi = 1; }";
    let map = SourceMap::new();
    let file = map.add("show.sl", source);
    let (program, diags) = sheen_rsl::compile(&map, file, &CompileOptions::default());
    let program =
        program.unwrap_or_else(|| panic!("{:?}", diags.list.iter().map(|d| &d.message).collect::<Vec<_>>()));
    let surface = std::sync::Arc::new(ShaderInstance {
        program,
        overrides: vec![],
        shader_to_world: Matrix::IDENTITY,
        source: None,
    });
    // Two quads side by side over x ∈ [-1.5, 1.5], y ∈ [-0.5, 0.5]: k per
    // face corner (0.1 on the left face, 0.9 on the right), f per face, q
    // per vertex (object space, so its z in camera space is 10 more), c
    // constant.
    let p =
        vec![-1.5, -0.5, 0.0, 0.0, -0.5, 0.0, 1.5, -0.5, 0.0, -1.5, 0.5, 0.0, 0.0, 0.5, 0.0, 1.5, 0.5, 0.0];
    let q_var = sheen_scene::PrimVar {
        name: "q".into(),
        class: VarClass::Vertex,
        ty: sheen_rsl::ValueType::Point,
        array: None,
        data: sheen_rsl::ParamValue::Floats([0.0, 0.0, 1.0].repeat(6)),
    };
    let vars = PrimVars {
        list: vec![
            points_var("P", None, p),
            float_var("k", VarClass::FaceVarying, [[0.1; 4], [0.9; 4]].concat()),
            float_var("f", VarClass::Uniform, vec![0.25, 0.75]),
            q_var,
            float_var("c", VarClass::Constant, vec![0.05]),
        ],
    };
    let mesh = Geometry::PointsPolygons { nverts: vec![4, 4], verts: vec![0, 1, 4, 3, 1, 2, 5, 4], vars };
    let attributes = Attributes {
        surface: Some(surface),
        shading_interpolation: ShadingInterpolation::Smooth,
        ..Attributes::default()
    };
    let p = primitive(mesh, attributes, end_on());
    let (image, diags) = run(&frame(options(40, 2.0), Projection::Orthographic, vec![p], vec![]));
    assert!(diags.is_empty(), "{:?}", messages(&diags));
    // Pixel (10, 20) is at x = −0.95, pixel (30, 20) at x = 1.05.
    let at = |x: u32| [0, 1, 2].map(|c| image.value(x, 20, c));
    for (x, want) in [(10, [0.15, 0.25, 11.0]), (30, [0.95, 0.75, 11.0])] {
        let got = at(x);
        for c in 0..3 {
            assert!((got[c] - want[c]).abs() < 1e-4, "pixel {x}: {got:?} vs {want:?}");
        }
    }
}

#[test]
fn concave_polygons_and_polygons_with_holes_cover_their_areas() {
    // An L: the square [-1.5, 1.5]² less its upper-right quarter…
    let l =
        vec![-1.5, -1.5, 0.0, 1.5, -1.5, 0.0, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.5, 0.0, -1.5, 1.5, 0.0];
    let concave = Geometry::GeneralPolygon {
        loops: vec![6],
        vars: PrimVars { list: vec![points_var("P", None, l.clone())] },
    };
    close(coverage(concave, end_on(), 201, 2.0), 9.0 - 2.25, 0.003, "concave polygon");
    // …with a square hole and a triangular one (wound either way), as a
    // GeneralPolygon and as one face of a PointsGeneralPolygons.
    let square = [-1.0, -1.0, 0.0, -0.5, -1.0, 0.0, -0.5, -0.5, 0.0, -1.0, -0.5, 0.0];
    let triangle = [0.5, -1.0, 0.0, 1.0, -0.5, 0.0, 1.2, -1.2, 0.0];
    let p = [l.as_slice(), &square, &triangle].concat();
    let area =
        9.0 - 2.25 - 0.25 - 0.5 * ((1.0f64 - 0.5) * (-1.2f64 + 1.0) - (1.2 - 0.5) * (-0.5 + 1.0f64)).abs();
    let holed = Geometry::GeneralPolygon {
        loops: vec![6, 4, 3],
        vars: PrimVars { list: vec![points_var("P", None, p.clone())] },
    };
    close(coverage(holed, end_on(), 201, 2.0), area, 0.003, "polygon with holes");
    let faces = Geometry::PointsGeneralPolygons {
        nloops: vec![3],
        nverts: vec![6, 4, 3],
        verts: (0..13).collect(),
        vars: PrimVars { list: vec![points_var("P", None, p)] },
    };
    close(coverage(faces, end_on(), 201, 2.0), area, 0.003, "points general polygon with holes");
}

#[test]
fn grids_of_a_patch_mesh_meet_without_cracks() {
    use sheen_scene::{CubicBasis, PatchKind};
    // A wavy B-spline mesh of 7 × 7 patches over x, y ∈ [-2, 2] (the
    // B-spline spans the middle of its 10 × 10 control points), 3 units
    // away under a wide lens, in grids of 4 micropolygons; the camera sees
    // only the mesh's inside, so every pixel must be covered.
    let n = 10;
    let p: Vec<f32> = (0..n * n)
        .flat_map(|k| {
            let (i, j) = ((k % n) as f32, (k / n) as f32);
            let (x, y) = (-2.0 + 4.0 * (i - 1.0) / 7.0, -2.0 + 4.0 * (j - 1.0) / 7.0);
            [x * 1.6, y * 1.6, 0.5 * (2.5 * x).sin() * (2.0 * y).cos()]
        })
        .collect();
    let mesh = Geometry::PatchMesh {
        kind: PatchKind::Bicubic,
        nu: n as u32,
        uperiodic: false,
        nv: n as u32,
        vperiodic: false,
        vars: PrimVars { list: vec![points_var("P", None, p)] },
    };
    let mut o = options(120, 1.0);
    o.grid_size = 4;
    o.screen_window = None;
    let attributes = Attributes {
        shading_rate: 12.0,
        basis: (CubicBasis::B_SPLINE, CubicBasis::B_SPLINE),
        ..Attributes::default()
    };
    let at = Matrix::rotate(0.6, Vec3::new(1.0, 0.4, 0.0)) * Matrix::translate(Vec3::new(0.0, 0.0, 3.0));
    let f = frame(o, Projection::Perspective { fov: 50.0 }, vec![primitive(mesh, attributes, at)], vec![]);
    let (image, diags) = run(&f);
    assert!(diags.is_empty(), "{:?}", messages(&diags));
    let holes = holes_inside(&image, 1e9);
    assert!(
        holes.is_empty(),
        "{} pixels let the background through: {:?}",
        holes.len(),
        &holes[..holes.len().min(10)]
    );
}

#[test]
fn displaced_grids_of_one_sphere_meet_without_cracks() {
    use sheen_diag::SourceMap;
    use sheen_rsl::CompileOptions;
    use sheen_scene::ShaderInstance;
    let source =
        "displacement lumpy() { P += normalize(N) * 0.08 * (noise(P * 9) - 0.5); N = calculatenormal(P); }";
    let map = SourceMap::new();
    let file = map.add("lumpy.sl", source);
    let (program, diags) = sheen_rsl::compile(&map, file, &CompileOptions::default());
    let program =
        program.unwrap_or_else(|| panic!("{:?}", diags.list.iter().map(|d| &d.message).collect::<Vec<_>>()));
    let lumpy = std::sync::Arc::new(ShaderInstance {
        program,
        overrides: vec![],
        shader_to_world: Matrix::IDENTITY,
        source: None,
    });
    let mut o = options(160, 1.0);
    o.grid_size = 4;
    o.screen_window = None;
    let at = Matrix::rotate(0.5, Vec3::new(0.0, 0.0, 1.0)) * Matrix::translate(Vec3::new(0.0, 0.0, 2.0));
    let sphere = Geometry::Sphere { radius: 1.0, zmin: -1.0, zmax: 0.0, thetamax: 360.0, vars: V };
    let attributes = Attributes {
        shading_rate: 6.0,
        displacement: Some(lumpy),
        displacement_bound: Some((0.05, "object".into())),
        ..Attributes::default()
    };
    let f = frame(o, Projection::Perspective { fov: 90.0 }, vec![primitive(sphere, attributes, at)], vec![]);
    let (image, diags) = run(&f);
    assert!(diags.is_empty(), "{:?}", messages(&diags));
    let holes = holes_inside(&image, 36.0);
    assert!(
        holes.is_empty(),
        "{} pixels let the background through: {:?}",
        holes.len(),
        &holes[..holes.len().min(10)]
    );
}

#[test]
fn a_point_is_shaded_once() {
    use sheen_diag::SourceMap;
    use sheen_rsl::CompileOptions;
    use sheen_scene::{ShaderInstance, ShadingInterpolation, VarClass};
    // Ci from P: a disc shaded point by point would be a gradient.
    let map = SourceMap::new();
    let file = map.add("where.sl", "surface where() { Ci = color(xcomp(P), ycomp(P), 0); Oi = 1; }");
    let (program, _) = sheen_rsl::compile(&map, file, &CompileOptions::default());
    let surface = std::sync::Arc::new(ShaderInstance {
        program: program.unwrap(),
        overrides: vec![],
        shader_to_world: Matrix::IDENTITY,
        source: None,
    });
    let point = Geometry::Points {
        vars: PrimVars {
            list: vec![
                points_var("P", None, vec![0.5, -0.25, 0.0]),
                float_var("width", VarClass::Varying, vec![2.0]),
            ],
        },
    };
    let attributes = Attributes {
        surface: Some(surface),
        shading_interpolation: ShadingInterpolation::Smooth,
        ..Attributes::default()
    };
    let (image, _) = run(&frame(
        options(40, 2.0),
        Projection::Orthographic,
        vec![primitive(point, attributes, end_on())],
        vec![],
    ));
    let mut covered = 0;
    for y in 0..40 {
        for x in 0..40 {
            if image.value(x, y, 3) == 1.0 {
                covered += 1;
                assert!(
                    (image.value(x, y, 0) - 0.5).abs() < 1e-5 && (image.value(x, y, 1) + 0.25).abs() < 1e-5,
                    "({x}, {y})"
                );
            }
        }
    }
    assert!(covered > 200, "{covered}");
}

/// A floor at y = −1 from 10 units behind the eye to 30 in front, seen in
/// perspective (fov 40, 16 × 16 pixels): once as a bilinear patch, once as
/// the same plane made a single-interval bicubic NuPatch (Liquid's Maya
/// planes are). The NuPatch's bound within its one knot interval is the box
/// of the piece's own Bézier points, so the pieces that cross the eye plane
/// shrink as they are split; bound by all its control points it could not,
/// and the whole floor was lost with a "crosses the eye plane" warning.
#[test]
fn a_single_span_nupatch_crossing_the_eye_plane_is_split_there() {
    let render_floor = |g: Geometry| {
        let mut o = options(16, 1.0);
        o.screen_window = None;
        let p = primitive(g, Attributes { sides: 2, ..Attributes::default() }, Matrix::IDENTITY);
        let (image, diags) = run(&frame(o, Projection::Perspective { fov: 40.0 }, vec![p], vec![]));
        assert!(diags.is_empty(), "{:?}", messages(&diags));
        alpha_sum(&image)
    };
    let corners = [[-30.0, -1.0, 30.0], [30.0, -1.0, 30.0], [-30.0, -1.0, -10.0], [30.0, -1.0, -10.0]];
    let bilinear = Geometry::Patch {
        kind: sheen_scene::PatchKind::Bilinear,
        vars: PrimVars { list: vec![points_var("P", None, corners.concat())] },
    };
    let mut pw = vec![];
    for z in [30.0f32, 50.0 / 3.0, 10.0 / 3.0, -10.0] {
        for x in [-30.0f32, -10.0, 10.0, 30.0] {
            pw.extend([x, -1.0, z, 1.0]);
        }
    }
    let knots = vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0];
    let nurbs = Geometry::NuPatch {
        nu: 4,
        uorder: 4,
        uknot: knots.clone(),
        umin: 0.0,
        umax: 1.0,
        nv: 4,
        vorder: 4,
        vknot: knots,
        vmin: 0.0,
        vmax: 1.0,
        vars: PrimVars { list: vec![points_var("Pw", Some(4), pw)] },
    };
    let (want, got) = (render_floor(bilinear), render_floor(nurbs));
    // The lower half of the frame, less the strip near the horizon.
    assert!(want > 100.0, "{want}");
    close(got, want, 0.01, "single-span NuPatch floor");
}
