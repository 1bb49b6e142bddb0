//! `RiTransformPoints`: the matrix that carries points from one named space
//! to another, as the scene stands at the call.
//!
//! Every space is taken to camera space first — "object" by the CTM,
//! "world" by the camera transformation, "shader" by the CTM at the current
//! `Surface`, a `CoordinateSystem` by the CTM it recorded — and "screen",
//! "NDC" and "raster" through the camera `sheen-reyes` builds for the render
//! (the same projection, screen window and clipping planes), so a point
//! lands on the pixel the renderer puts it on. "current" is camera space,
//! as in the shading language. A name given to `CoordinateSystem` wins over
//! a standard one, as `CoordSysTransform` finds it.

use sheen_diag::CollectingReporter;
use sheen_math::{Matrix, Vec3};
use sheen_scene::SpacesNow;

/// The matrix from space `from` to space `to` (points are carried with the
/// perspective divide), or why there is none.
pub fn between(spaces: &SpacesNow, from: &str, to: &str) -> Result<Matrix, String> {
    // Out-of-range options were reported when the frame was rendered, or
    // will be; here the camera is only measured.
    let camera =
        sheen_reyes::camera::Camera::new(&spaces.options, &spaces.camera, &CollectingReporter::default());
    let m = to_camera(spaces, &camera, from)? * from_camera(spaces, &camera, to)?;
    if m.is_finite() {
        Ok(m)
    } else {
        Err(format!("the matrix from \"{from}\" to \"{to}\" space is not finite"))
    }
}

/// Transforms `points` (x, y, z after one another) in place by `m`.
pub fn apply(m: &Matrix, points: &mut [f32]) {
    for p in points.chunks_exact_mut(3) {
        let q = m.transform_point(Vec3::new(p[0], p[1], p[2]));
        p.copy_from_slice(&q.to_array());
    }
}

fn to_camera(spaces: &SpacesNow, camera: &sheen_reyes::camera::Camera, name: &str) -> Result<Matrix, String> {
    if let Some(m) = spaces.named(name) {
        return Ok(m);
    }
    let singular = || format!("the matrix to \"{name}\" space cannot be inverted");
    match name {
        "camera" | "eye" | "current" => Ok(Matrix::IDENTITY),
        "object" => Ok(spaces.object_to_camera),
        "world" => spaces
            .world_to_camera
            .ok_or_else(|| "there is no \"world\" space before RiWorldBegin".to_string()),
        "shader" => spaces
            .shader_to_camera
            .ok_or_else(|| "there is no \"shader\" space: no surface shader has been given".to_string()),
        "screen" => camera.camera_to_screen.inverse().ok_or_else(singular),
        "NDC" => (camera.camera_to_screen * camera.screen_to_ndc).inverse().ok_or_else(singular),
        "raster" => camera.camera_to_raster.inverse().ok_or_else(singular),
        _ => Err(unknown(spaces, name)),
    }
}

fn from_camera(
    spaces: &SpacesNow,
    camera: &sheen_reyes::camera::Camera,
    name: &str,
) -> Result<Matrix, String> {
    let singular = || format!("the matrix from \"{name}\" space cannot be inverted");
    match name {
        "screen" if spaces.named(name).is_none() => Ok(camera.camera_to_screen),
        "NDC" if spaces.named(name).is_none() => Ok(camera.camera_to_screen * camera.screen_to_ndc),
        "raster" if spaces.named(name).is_none() => Ok(camera.camera_to_raster),
        _ => to_camera(spaces, camera, name)?.inverse().ok_or_else(singular),
    }
}

fn unknown(spaces: &SpacesNow, name: &str) -> String {
    let standard = ["object", "world", "camera", "screen", "raster", "NDC", "current", "shader"];
    let names = spaces.named.iter().map(|(n, _)| n.as_str()).chain(standard);
    match sheen_rib::closest_name(name, names) {
        Some(s) => format!("there is no coordinate system called `{name}` (did you mean `{s}`?)"),
        None => format!("there is no coordinate system called `{name}`"),
    }
}
