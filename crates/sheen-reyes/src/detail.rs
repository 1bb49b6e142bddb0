//! Level of detail (rib.md `Detail`, `DetailRange`, `RelativeDetail`): a
//! primitive given a `Detail` bound and a `DetailRange` is one of several
//! representations of a model, drawn where the bound's size on the image
//! is in its range. The detail is the raster area of the bound's
//! projection (the rectangle around its eight projected corners) times
//! `RelativeDetail`. Full in [lowertransition, uppertransition], none
//! below minvisible or above maxvisible, and between them a fraction of
//! it: the representations of a model dissolve into each other there, each
//! sample showing one of them — the rising one at samples whose dissolve
//! value u is at least 1 − importance, the falling one where u is below
//! its importance, so that ranges that hand over (one's upper transition
//! the next one's lower) share out every sample exactly once.

use crate::camera::Camera;
use sheen_math::Vec3;
use sheen_scene::{Frame, Primitive};

/// How much of a representation shows, and which way it is going.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Dissolve {
    /// In (0, 1): the fraction of samples that show it.
    pub importance: f32,
    /// Its detail is below its lower transition (it grows with detail),
    /// rather than above its upper one.
    pub rising: bool,
}

impl Dissolve {
    /// Whether a sample with dissolve value `u` (uniform in [0, 1)) shows
    /// the representation.
    #[inline]
    pub fn shows(&self, u: f32) -> bool {
        if self.rising {
            u >= 1.0 - self.importance
        } else {
            u < self.importance
        }
    }
}

/// The representation's share of the picture: `None` when it shows fully
/// (no `Detail`, or a detail within its transitions), `Some(None)` when it
/// does not show at all, else how it dissolves.
pub(crate) fn level(p: &Primitive, frame: &Frame, camera: &Camera) -> Option<Option<Dissolve>> {
    let a = &p.attributes;
    let bound = a.detail?;
    let [min, lower, upper, max] = a.detail_range;
    if min <= 0.0 && lower <= 0.0 && upper == f32::INFINITY && max == f32::INFINITY {
        return None;
    }
    let d = detail(bound, a.detail_to_world * frame.camera.world_to_camera, camera)
        * frame.options.relative_detail;
    if d < min || d > max {
        return Some(None);
    }
    if d < lower {
        return Some(Some(Dissolve { importance: (d - min) / (lower - min), rising: true }));
    }
    if d > upper {
        return Some(Some(Dissolve { importance: (max - d) / (max - upper), rising: false }));
    }
    None
}

/// The raster area of the box `[xmin xmax ymin ymax zmin zmax]` in the
/// space `to_camera` takes to camera space; unbounded when a corner is at
/// or behind the eye (the model is right at the camera).
fn detail(b: [f32; 6], to_camera: sheen_math::Matrix, camera: &Camera) -> f32 {
    let (mut x0, mut y0, mut x1, mut y1) =
        (f32::INFINITY, f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY);
    for k in 0..8 {
        let corner = Vec3::new(b[k & 1], b[2 + ((k >> 1) & 1)], b[4 + ((k >> 2) & 1)]);
        let Some((x, y)) = camera.project(to_camera.transform_point(corner)) else { return f32::INFINITY };
        (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
    }
    (x1 - x0) * (y1 - y0)
}
