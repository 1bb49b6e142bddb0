//! Frames built in code, for the tests of this crate and of the crates
//! above it — above all the closed-form layout of issue 2: a unit sphere
//! 1000 units down +z under an orthographic camera, `ScreenWindow -1.1 1.1
//! -1.1 1.1`, 201×201 pixels, `PixelSamples 4 4`, `PixelFilter "box" 1 1`,
//! `Quantize "rgba" 255 0 255 0`. The pixel whose centre is at screen (x, y)
//! sees the sphere's point with normal (x, y, −√(1 − x² − y²)).

use crate::RenderedImage;
use sheen_math::{Color, Matrix, Vec3};
use sheen_rsl::{ParamValue, ValueType};
use sheen_scene::{
    Attributes, Camera, FilterKind, Frame, Geometry, LightInstance, Options, PixelFilter, PrimVar, PrimVars,
    Primitive, Projection, Quantize, VarClass,
};
use std::sync::Arc;

/// Pixels across the closed-form frame.
pub const SPHERE_FRAME_SIZE: u32 = 201;
/// Half the width of its screen window.
pub const SPHERE_FRAME_HALF_WIDTH: f32 = 1.1;

/// The options of the closed-form layout at `size × size` pixels.
pub fn closed_form_options(size: u32) -> Options {
    let h = SPHERE_FRAME_HALF_WIDTH;
    Options {
        xres: size,
        yres: size,
        screen_window: Some([-h, h, -h, h]),
        pixel_samples: (4, 4),
        filter: PixelFilter { kind: FilterKind::Box, xwidth: 1.0, ywidth: 1.0 },
        quantize: Quantize { one: 255.0, min: 0.0, max: 255.0, dither: 0.0 },
        ..Options::default()
    }
}

/// A frame with the given options and camera projection, the world equal
/// to camera space, and these primitives and lights.
pub fn frame(
    options: Options,
    projection: Projection,
    primitives: Vec<Primitive>,
    lights: Vec<LightInstance>,
) -> Frame {
    Frame {
        number: None,
        options,
        camera: Camera {
            world_to_camera: Matrix::IDENTITY,
            motion: Vec::new(),
            projection,
            pre_projection: Matrix::IDENTITY,
        },
        lights,
        primitives,
        solids: vec![],
        coordinate_systems: vec![],
    }
}

/// The closed-form layout: the unit sphere at (0, 0, 1000) with
/// `attributes`, lit by `lights` (which `attributes.lights` should name).
pub fn sphere_frame(attributes: Attributes, lights: Vec<LightInstance>) -> Frame {
    let sphere = primitive(sphere(1.0), attributes, Matrix::translate(Vec3::new(0.0, 0.0, 1000.0)));
    frame(closed_form_options(SPHERE_FRAME_SIZE), Projection::Orthographic, vec![sphere], lights)
}

/// A primitive placed by `object_to_world`, with default orientation.
pub fn primitive(geometry: Geometry, attributes: Attributes, object_to_world: Matrix) -> Primitive {
    Primitive {
        geometry,
        attributes: Arc::new(attributes),
        object_to_world,
        flip_normals: false,
        solid: None,
        source: None,
        transform_keys: vec![],
        deformation_keys: vec![],
        instance: None,
    }
}

/// A full sphere.
pub fn sphere(radius: f32) -> Geometry {
    Geometry::Sphere { radius, zmin: -radius, zmax: radius, thetamax: 360.0, vars: PrimVars::default() }
}

/// A polygon through `points` (object space), with extra variables.
pub fn polygon(points: &[[f32; 3]], vars: Vec<PrimVar>) -> Geometry {
    let p = PrimVar {
        name: "P".into(),
        class: VarClass::Vertex,
        ty: ValueType::Point,
        array: None,
        data: ParamValue::Floats(points.iter().flatten().copied().collect()),
    };
    Geometry::Polygon { vars: PrimVars { list: std::iter::once(p).chain(vars).collect() } }
}

/// A float-valued primitive variable.
pub fn var(name: &str, class: VarClass, ty: ValueType, data: &[f32]) -> PrimVar {
    PrimVar { name: name.into(), class, ty, array: None, data: ParamValue::Floats(data.to_vec()) }
}

/// The screen position of the centre of pixel (px, py) in a closed-form
/// frame of `size` pixels.
pub fn pixel_centre(px: u32, py: u32, size: u32) -> (f32, f32) {
    let h = SPHERE_FRAME_HALF_WIDTH;
    let step = 2.0 * h / size as f32;
    (-h + (px as f32 + 0.5) * step, h - (py as f32 + 0.5) * step)
}

/// The mean absolute error per channel, over the pixels whose centre lies
/// within `radius` of the image centre, between a closed-form render
/// (quantized to 255) and `expected(N)` where N = (x, y, −√(1 − x² − y²)).
pub fn sphere_error(image: &RenderedImage, radius: f32, expected: impl Fn(Vec3) -> Color) -> [f32; 3] {
    let (mut sum, mut count) = ([0.0f64; 3], 0usize);
    for py in 0..image.height {
        for px in 0..image.width {
            let (x, y) = pixel_centre(px, py, image.width);
            if x * x + y * y > radius * radius {
                continue;
            }
            let n = Vec3::new(x, y, -(1.0 - x * x - y * y).sqrt());
            let want = expected(n).to_array();
            for (c, s) in sum.iter_mut().enumerate() {
                *s += (image.value(px, py, c as u32) / 255.0 - want[c]).abs() as f64;
            }
            count += 1;
        }
    }
    sum.map(|s| (s / count.max(1) as f64) as f32)
}

/// An orthographic camera of `size × size` pixels over the screen window
/// `window`, for measuring pieces in tests.
pub fn orthographic_camera(size: u32, window: [f32; 4]) -> crate::camera::Camera {
    let options = Options { xres: size, yres: size, screen_window: Some(window), ..Options::default() };
    let camera = Camera {
        world_to_camera: Matrix::IDENTITY,
        motion: Vec::new(),
        projection: Projection::Orthographic,
        pre_projection: Matrix::IDENTITY,
    };
    crate::camera::Camera::new(&options, &camera, &sheen_diag::CollectingReporter::default())
}

/// Knots of [`unit_circle`]: quadratic, a double knot at each quarter.
pub const CIRCLE_KNOTS: [f32; 12] = [0.0, 0.0, 0.0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1.0, 1.0, 1.0];

/// The exact rational unit circle as a quadratic NURBS over
/// [`CIRCLE_KNOTS`]: nine control points (x, y), counter-clockwise from
/// (1, 0), each with its weight (1 at the corners' neighbours, √½ at the
/// corners of the square).
pub fn unit_circle() -> [((f32, f32), f32); 9] {
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let unit = [
        (1.0, 0.0),
        (1.0, 1.0),
        (0.0, 1.0),
        (-1.0, 1.0),
        (-1.0, 0.0),
        (-1.0, -1.0),
        (0.0, -1.0),
        (1.0, -1.0),
        (1.0, 0.0),
    ];
    std::array::from_fn(|k| (unit[k], if k % 2 == 1 { h } else { 1.0 }))
}

/// One trim loop: the circle of radius r about (cu, cv) in parameter space,
/// removing its inside (or, with `sense_outside`, its outside).
pub fn trim_circle(cu: f32, cv: f32, r: f32, sense_outside: bool) -> sheen_scene::TrimCurves {
    let circle = unit_circle();
    sheen_scene::TrimCurves {
        ncurves: vec![1],
        order: vec![3],
        knot: CIRCLE_KNOTS.to_vec(),
        min: vec![0.0],
        max: vec![1.0],
        n: vec![9],
        u: circle.iter().map(|((x, _), w)| (cu + r * x) * w).collect(),
        v: circle.iter().map(|((_, y), w)| (cv + r * y) * w).collect(),
        w: circle.iter().map(|(_, w)| *w).collect(),
        sense_outside,
    }
}
