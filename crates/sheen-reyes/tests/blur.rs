//! Motion blur and depth of field against their closed forms: a disc moving
//! across the shutter leaves the smear of its coverage over time, and a
//! defocused disc becomes its image convolved with the circle of confusion
//! the thin-lens formula predicts.

use sheen_diag::CollectingReporter;
use sheen_math::{Matrix, Vec3};
use sheen_reyes::testing::{frame, polygon, primitive, sphere};
use sheen_reyes::{render, RenderSettings, RenderedImage};
use sheen_scene::{Attributes, FilterKind, Frame, Options, PixelFilter, Projection, Quantize};

fn float_options(xres: u32, yres: u32, samples: u32) -> Options {
    Options {
        xres,
        yres,
        pixel_samples: (samples, samples),
        filter: PixelFilter { kind: FilterKind::Box, xwidth: 1.0, ywidth: 1.0 },
        quantize: Quantize { one: 0.0, min: 0.0, max: 0.0, dither: 0.0 },
        ..Options::default()
    }
}

fn run(frame: &Frame, threads: usize) -> RenderedImage {
    let reporter = CollectingReporter::default();
    let settings = RenderSettings { threads: Some(threads), ..Default::default() };
    let mut out = render(frame, &settings, &reporter);
    let diags = reporter.take();
    assert!(diags.is_empty(), "{:?}", diags.iter().map(|d| &d.message).collect::<Vec<_>>());
    out.images.remove(0)
}

fn alpha(image: &RenderedImage, x: u32, y: u32) -> f64 {
    image.value(x, y, 3) as f64
}

fn alpha_sum(image: &RenderedImage) -> f64 {
    (0..image.height)
        .flat_map(|y| (0..image.width).map(move |x| (x, y)))
        .map(|(x, y)| alpha(image, x, y))
        .sum()
}

/// 80 × 40 pixels over [-4, 4] × [-2, 2], orthographic: 10 pixels a unit.
/// A unit sphere at depth 10 moves from x = −1.5 at time 0 to +1.5 at 1.
fn moving_sphere(shutter: (f32, f32)) -> Frame {
    let mut options = float_options(80, 40, 4);
    options.screen_window = Some([-4.0, 4.0, -2.0, 2.0]);
    options.shutter = shutter;
    let start = Matrix::translate(Vec3::new(-1.5, 0.0, 10.0));
    let end = Matrix::translate(Vec3::new(1.5, 0.0, 10.0));
    let mut p = primitive(sphere(1.0), Attributes::default(), start);
    p.transform_keys = vec![(0.0, start), (1.0, end)];
    frame(options, Projection::Orthographic, vec![p], vec![])
}

/// The fraction of the shutter [0, 1] during which the disc of radius 1
/// centred at (−1.5 + 3t, 0) covers the point (x, y).
fn smear(x: f64, y: f64) -> f64 {
    if y.abs() >= 1.0 {
        return 0.0;
    }
    let h = (1.0 - y * y).sqrt();
    let (t0, t1) = (((x + 1.5 - h) / 3.0).max(0.0), ((x + 1.5 + h) / 3.0).min(1.0));
    (t1 - t0).max(0.0)
}

#[test]
fn a_sphere_moving_across_the_shutter_leaves_the_analytic_smear() {
    let image = run(&moving_sphere((0.0, 1.0)), 2);
    // Each instant covers π r² = 100π pixels, so the smear does too.
    let total = alpha_sum(&image);
    let expect = 100.0 * std::f64::consts::PI;
    eprintln!("smear coverage {total:.1} px² vs {expect:.1}");
    assert!((total - expect).abs() / expect < 0.005, "{total}");
    // Pixel by pixel against the coverage over time at the pixel centre.
    let (mut err, mut n, mut worst) = (0.0, 0, 0.0f64);
    for py in 0..40 {
        for px in 0..80 {
            let (x, y) = ((px as f64 + 0.5) / 10.0 - 4.0, 2.0 - (py as f64 + 0.5) / 10.0);
            let e = (alpha(&image, px, py) - smear(x, y)).abs();
            err += e;
            worst = worst.max(e);
            n += 1;
        }
    }
    eprintln!("smear MAE {:.4}, worst pixel {worst:.3}", err / n as f64);
    assert!(err / (n as f64) < 0.01, "{}", err / n as f64);
    // 16 time strata a pixel: no pixel strays by more than a few strata.
    assert!(worst < 0.3, "{worst}");
    // The middle of the path is covered two thirds of the time.
    assert!((alpha(&image, 40, 20) - 2.0 / 3.0).abs() < 0.1);
}

/// The same smear made by the camera instead: the sphere stays at the
/// origin at depth 10 and the camera's world→camera transformation moves
/// it from x = −1.5 at time 0 to +1.5 at 1 (a motion block before
/// `WorldBegin`); moving both the camera and the sphere by half each
/// makes it again.
#[test]
fn a_moving_camera_smears_what_it_sees_as_a_moving_object_does() {
    let still = Matrix::translate(Vec3::new(0.0, 0.0, 10.0));
    let camera_keys = |x: f32| {
        vec![
            (0.0, Matrix::translate(Vec3::new(-x, 0.0, 0.0))),
            (1.0, Matrix::translate(Vec3::new(x, 0.0, 0.0))),
        ]
    };
    let mut by_camera = moving_sphere((0.0, 1.0));
    by_camera.primitives[0].transform_keys.clear();
    by_camera.primitives[0].object_to_world = still;
    by_camera.camera.motion = camera_keys(1.5);
    by_camera.camera.world_to_camera = by_camera.camera.motion[0].1;
    let mut both = moving_sphere((0.0, 1.0));
    let (start, end) =
        (Matrix::translate(Vec3::new(-0.75, 0.0, 10.0)), Matrix::translate(Vec3::new(0.75, 0.0, 10.0)));
    both.primitives[0].object_to_world = start;
    both.primitives[0].transform_keys = vec![(0.0, start), (1.0, end)];
    both.camera.motion = camera_keys(0.75);
    both.camera.world_to_camera = both.camera.motion[0].1;
    for (name, frame) in [("camera", by_camera), ("camera and object", both)] {
        let image = run(&frame, 2);
        let (mut err, mut n) = (0.0, 0);
        for py in 0..40 {
            for px in 0..80 {
                let (x, y) = ((px as f64 + 0.5) / 10.0 - 4.0, 2.0 - (py as f64 + 0.5) / 10.0);
                err += (alpha(&image, px, py) - smear(x, y)).abs();
                n += 1;
            }
        }
        eprintln!("{name}: smear MAE {:.4}", err / n as f64);
        assert!(err / (n as f64) < 0.01, "{name}: {}", err / n as f64);
        assert!((alpha(&image, 40, 20) - 2.0 / 3.0).abs() < 0.1, "{name}");
    }
}

#[test]
fn a_closed_shutter_renders_the_sphere_where_it_is_then() {
    // Shutter 0.5 0.5: the sphere sits at x = 0, sharp.
    let image = run(&moving_sphere((0.5, 0.5)), 2);
    for (px, py, a) in [(40, 20, 1.0), (48, 20, 1.0), (32, 20, 1.0), (52, 20, 0.0), (27, 20, 0.0)] {
        assert_eq!(alpha(&image, px, py), a, "({px}, {py})");
    }
}

/// 64 × 64 pixels, perspective fov 90 (32 pixels per unit of x/z), a sphere
/// of radius 1 at depth 20 (an image 1.6 pixels in radius) seen through a
/// lens of radius 4 focused at 10: its circle of confusion is
/// 4 · (1/10 − 1/20) · 32 = 6.4 pixels in radius.
fn defocused(lens: bool) -> Frame {
    let mut options = float_options(64, 64, 16);
    if lens {
        // Radius f / (2 fstop) = 4.
        options.depth_of_field = Some((0.5, 4.0, 10.0));
    }
    // Finely diced: at 1.6 pixels a coarse polygon would lose area.
    let fine = Attributes { shading_rate: 0.05, ..Attributes::default() };
    let p = primitive(sphere(1.0), fine, Matrix::translate(Vec3::new(0.0, 0.0, 20.0)));
    frame(options, Projection::Perspective { fov: 90.0 }, vec![p], vec![])
}

#[test]
fn a_defocused_sphere_becomes_the_thin_lens_disc() {
    let sharp = run(&defocused(false), 2);
    let blurred = run(&defocused(true), 2);
    // The image of the sphere: its silhouette seen from 20 has radius
    // 32 / √(20² − 1) pixels.
    let a = 32.0 / (400.0f64 - 1.0).sqrt();
    let c = 4.0 * (0.1 - 0.05) * 32.0;
    let area = std::f64::consts::PI * a * a;
    for (name, image) in [("sharp", &sharp), ("blurred", &blurred)] {
        let total = alpha_sum(image);
        eprintln!("{name}: coverage {total:.3} px² vs {area:.3}");
        assert!((total - area).abs() / area < 0.02, "{name}: {total}");
    }
    // Uniform inside r < c − a, at the disc's share a²/c², and nothing
    // beyond c + a.
    let (mut inner, mut inner_n, mut rings) = (0.0, 0, [(0.0, 0); 2]);
    for py in 0..64 {
        for px in 0..64 {
            let r = ((px as f64 + 0.5 - 32.0).powi(2) + (py as f64 + 0.5 - 32.0).powi(2)).sqrt();
            let v = alpha(&blurred, px, py);
            if r < c - a - 0.8 {
                inner += v;
                inner_n += 1;
                let ring = &mut rings[(r > 0.5 * (c - a - 0.8)) as usize];
                *ring = (ring.0 + v, ring.1 + 1);
            } else if r > c + a + 0.8 {
                assert_eq!(v, 0.0, "pixel ({px}, {py}) at radius {r}");
            }
            if r > a + 0.8 {
                assert_eq!(alpha(&sharp, px, py), 0.0, "sharp pixel ({px}, {py})");
            }
        }
    }
    let level = inner / inner_n as f64;
    let expect = a * a / (c * c);
    eprintln!("disc level {level:.4} vs a²/c² = {expect:.4}; rings {rings:?}");
    assert!((level - expect).abs() / expect < 0.05, "{level}");
    let (r0, r1) = (rings[0].0 / rings[0].1 as f64, rings[1].0 / rings[1].1 as f64);
    assert!((r0 - r1).abs() / expect < 0.1, "centre {r0} vs rim {r1}");
}

#[test]
fn blurred_renders_are_identical_for_any_thread_count() {
    let mut f = defocused(true);
    f.options.pixel_samples = (3, 3);
    f.options.shutter = (0.0, 1.0);
    let at = Matrix::translate(Vec3::new(0.0, 0.0, 20.0));
    f.primitives[0].transform_keys = vec![(0.0, at), (1.0, Matrix::translate(Vec3::new(3.0, 1.0, 14.0)))];
    f.options.bucket_size = (8, 8);
    let one = run(&f, 1);
    assert!(alpha_sum(&one) > 1.0);
    assert_eq!(one.pixels, run(&f, 2).pixels);
    assert_eq!(one.pixels, run(&f, 3).pixels);
}

/// A 2 × 2 square at depth 10 whose shape moves from x ∈ [−2, 0] at time 0
/// to x ∈ [0, 2] at time 1 (deformation keys, not a moving transform).
#[test]
fn a_deforming_square_smears_like_its_keys() {
    let mut options = float_options(80, 40, 4);
    options.screen_window = Some([-4.0, 4.0, -2.0, 2.0]);
    options.shutter = (0.0, 1.0);
    let square = |x0: f32| {
        sheen_reyes::testing::polygon(
            &[[x0, -1.0, 10.0], [x0, 1.0, 10.0], [x0 + 2.0, 1.0, 10.0], [x0 + 2.0, -1.0, 10.0]],
            vec![],
        )
    };
    let mut p = primitive(square(-2.0), Attributes::default(), Matrix::IDENTITY);
    p.deformation_keys = vec![(0.0, square(-2.0)), (1.0, square(0.0))];
    // The same smear from half the move by deformation and half by a
    // moving transform around it: both count.
    let mut q = primitive(square(-2.0), Attributes::default(), Matrix::IDENTITY);
    q.deformation_keys = vec![(0.0, square(-2.0)), (1.0, square(-1.0))];
    q.transform_keys = vec![(0.0, Matrix::IDENTITY), (1.0, Matrix::translate(Vec3::new(1.0, 0.0, 0.0)))];
    for p in [p, q] {
        check_square_smear(run(&frame(options.clone(), Projection::Orthographic, vec![p], vec![]), 2));
    }
    // And half by deformation, half by the camera moving the other way.
    let mut r = primitive(square(-2.0), Attributes::default(), Matrix::IDENTITY);
    r.deformation_keys = vec![(0.0, square(-2.0)), (1.0, square(-1.0))];
    let mut moving_camera = frame(options, Projection::Orthographic, vec![r], vec![]);
    moving_camera.camera.motion =
        vec![(0.0, Matrix::IDENTITY), (1.0, Matrix::translate(Vec3::new(1.0, 0.0, 0.0)))];
    check_square_smear(run(&moving_camera, 2));
}

fn check_square_smear(image: RenderedImage) {
    let total = alpha_sum(&image);
    assert!((total - 400.0).abs() / 400.0 < 0.005, "{total}");
    let mut err = 0.0;
    for py in 0..40 {
        for px in 0..80 {
            let (x, y) = ((px as f64 + 0.5) / 10.0 - 4.0, 2.0 - (py as f64 + 0.5) / 10.0);
            // Covered while −2 + 2t ≤ x ≤ 2t.
            let want = if y.abs() < 1.0 { ((x + 2.0) / 2.0).min(1.0) - (x / 2.0).max(0.0) } else { 0.0 };
            err += (alpha(&image, px, py) - want.max(0.0)).abs();
        }
    }
    let mae = err / 3200.0;
    eprintln!("deformation smear MAE {mae:.4}");
    assert!(mae < 0.01, "{mae}");
}

/// A floor strip at y = −1 receding from depth 1.2 to 12, seen through a
/// lens of radius 0.5 focused far beyond it (64 × 64 pixels, fov 90, 16-pixel
/// buckets): its near end is badly out of focus and its far end barely. Each
/// vertex spreads over its own depth's circle of confusion, so a grid reaches
/// no higher than its piece's lens-grown bound; bounding it by its nearest
/// depth's (widest) circle everywhere made its far, higher edge seem to reach
/// a bucket row above the bound, with a false "displaced beyond its
/// displacement bound" warning on a surface with no displacement at all.
#[test]
fn a_receding_defocused_floor_stays_within_its_bound() {
    let mut options = float_options(64, 64, 2);
    options.depth_of_field = Some((0.5, 0.5, 1000.0));
    options.bucket_size = (16, 16);
    let floor =
        polygon(&[[-0.5, -1.0, 1.2], [0.5, -1.0, 1.2], [0.5, -1.0, 12.0], [-0.5, -1.0, 12.0]], vec![]);
    let p = primitive(floor, Attributes { sides: 2, ..Attributes::default() }, Matrix::IDENTITY);
    // `run` fails on any diagnostic.
    let image = run(&frame(options, Projection::Perspective { fov: 90.0 }, vec![p], vec![]), 2);
    assert!(alpha_sum(&image) > 10.0);
}
