//! Transformations and named spaces (rib.md §6): the CTM, moving or not,
//! and `CoordinateSystem` and its kin.

use crate::frame::{Camera, Options};
use crate::motion::Sample;
use crate::scene::Scene;
use sheen_diag::{Diagnostic, Reporter};
use sheen_math::{Matrix, Vec3};
use sheen_rib::{closest_name, Loc};

/// How the scene's spaces stand at this point of the stream, for a program
/// that asks to transform points between them (`RiTransformPoints`): each
/// space's matrix to camera space, and the options and camera that carry
/// camera space on to "screen", "NDC" and "raster" (`sheen-reyes` builds
/// those matrices from them, as it does for the render).
#[derive(Clone, Debug)]
pub struct SpacesNow {
    pub options: Options,
    /// Outside a world block: the camera as `WorldBegin` would place it now.
    pub camera: Camera,
    /// "object": the CTM.
    pub object_to_camera: Matrix,
    /// "world"; `None` outside a world block, where it does not exist yet.
    pub world_to_camera: Option<Matrix>,
    /// "shader": the space of the current surface shader (the CTM at its
    /// `Surface`); `None` when there is none.
    pub shader_to_camera: Option<Matrix>,
    /// `CoordinateSystem` and `ScopedCoordinateSystem` spaces, the one a
    /// name finds first.
    pub named: Vec<(String, Matrix)>,
}

impl SpacesNow {
    /// The named coordinate system `name`, to camera space.
    pub fn named(&self, name: &str) -> Option<Matrix> {
        self.named.iter().find(|(n, _)| n == name).map(|(_, m)| *m)
    }
}

impl Scene<'_> {
    /// CTM ← `ctm`: a transform that does not move.
    pub(crate) fn set_ctm(&mut self, ctm: Matrix, request: &str, at: Loc) {
        if ctm.is_finite() {
            self.state.ctm = ctm;
            self.state.ctm_keys.clear();
        } else {
            self.infinite(request, at);
        }
    }

    fn infinite(&self, request: &str, at: Loc) {
        self.error(
            format!("this `{request}` makes the current transformation infinite; ignoring it"),
            at.request,
        );
    }

    /// CTM ← T · CTM (the newest transform applies to the object first),
    /// at every time of a moving CTM.
    pub(crate) fn concat(&mut self, t: Matrix, request: &str, at: Loc) {
        let ctm = t * self.state.ctm;
        let keys: Vec<(f32, Matrix)> = self.state.ctm_keys.iter().map(|(time, m)| (*time, t * *m)).collect();
        if !ctm.is_finite() || keys.iter().any(|(_, m)| !m.is_finite()) {
            return self.infinite(request, at);
        }
        self.state.ctm = ctm;
        self.state.ctm_keys = keys;
    }

    /// A relative transform: concatenated, or one time sample of a motion
    /// block.
    pub(crate) fn moving_concat(&mut self, t: Matrix, request: &'static str, at: Loc) {
        match self.transform_sample(request, at) {
            Sample::Outside => self.concat(t, request, at),
            Sample::Inside => self.add_transform_sample(t, false),
            Sample::Refused => {}
        }
    }

    /// `Transform`: inside a world block the matrix places the object
    /// relative to the camera (Aqsis and PRMan practice, rib.md §6.3).
    /// `Transform m`: the CTM becomes m — before `WorldBegin` the camera
    /// transformation, inside the world block object→world (the spec's
    /// CTM there; what Aqsis does, and what the Maya, K-3D and RenderMan
    /// for Maya exporters write world matrices for).
    pub(crate) fn transform_to(&mut self, m: &[f32; 16], at: Loc) {
        let ctm = Matrix::from_row_major(m);
        match self.transform_sample("Transform", at) {
            Sample::Outside => self.set_ctm(ctm, "Transform", at),
            Sample::Inside => self.add_transform_sample(ctm, true),
            Sample::Refused => {}
        }
    }

    pub(crate) fn concat_rotate(&mut self, angle: f32, axis: [f32; 3], at: Loc) {
        if axis == [0.0; 3] {
            self.warn("`Rotate` about a zero axis does nothing", at.request);
        }
        self.moving_concat(Matrix::rotate(angle.to_radians(), Vec3::from_array(axis)), "Rotate", at);
    }

    /// `Perspective fov`: the PRMan-compatible matrix of rib.md §6.3.
    pub(crate) fn concat_perspective(&mut self, fov: f32, at: Loc) {
        let t = if fov > 0.0 && fov < 180.0 {
            let t = (fov.to_radians() * 0.5).tan();
            let mut m = Matrix::IDENTITY;
            m.m[2] = [0.0, 0.0, t, t];
            m.m[3] = [0.0, 0.0, -t, 0.0];
            m
        } else {
            self.error(
                format!("`Perspective` needs a field of view between 0 and 180 degrees, not {fov}"),
                at.arg(0),
            );
            Matrix::IDENTITY
        };
        self.moving_concat(t, "Perspective", at);
    }

    /// `Skew`: the shear that turns `d1` by `angle` towards `d2`, moving
    /// points parallel to `d2` (rib.md §6.3).
    pub(crate) fn concat_skew(&mut self, angle: f32, d1: [f32; 3], d2: [f32; 3], at: Loc) {
        let t = match skew(angle, d1, d2) {
            Ok(m) => m,
            Err(message) => {
                self.error(message, at.arg(0));
                Matrix::IDENTITY
            }
        };
        self.moving_concat(t, "Skew", at);
    }

    /// `CoordinateSystem` (global for the rest of the frame, or outside a
    /// world block for good) and `ScopedCoordinateSystem` (until the end of
    /// the attribute block; renderers see it among the frame's spaces too).
    pub(crate) fn define_space(&mut self, name: &str, scoped: bool) {
        let m = self.state.ctm;
        if scoped {
            self.state.scoped_spaces.retain(|(n, _)| n != name);
            self.state.scoped_spaces.push((name.to_string(), m));
        }
        let spaces = match &mut self.world {
            Some(w) => &mut w.frame.coordinate_systems,
            None => &mut self.outer_spaces,
        };
        spaces.retain(|(n, _)| n != name);
        spaces.push((name.to_string(), m));
    }

    /// `CoordSysTransform`: the CTM becomes the named space's matrix.
    pub(crate) fn place_in_space(&mut self, name: &str, at: Loc) {
        let defined =
            self.state.scoped_spaces.iter().rev().chain(self.spaces().iter().rev()).find(|(n, _)| n == name);
        let m = match (defined, name, &self.world) {
            (Some((_, m)), _, _) => *m,
            (None, "world", Some(_)) => Matrix::IDENTITY,
            (None, "camera" | "eye", Some(w)) => w.camera_to_world,
            (None, "camera" | "eye", None) => Matrix::IDENTITY,
            (None, "world", None) => {
                return self.error("the \"world\" space does not exist before `WorldBegin`", at.arg(0));
            }
            (None, "screen" | "NDC" | "raster", _) => {
                return self.error(
                    format!("`CoordSysTransform` cannot place objects in \"{name}\" space"),
                    at.arg(0),
                );
            }
            (None, _, _) => {
                let mut d =
                    Diagnostic::error(format!("there is no coordinate system called `{name}`")).at(at.arg(0));
                let names = self.state.scoped_spaces.iter().chain(self.spaces()).map(|(n, _)| n.as_str());
                if let Some(s) = closest_name(name, names.chain(["world", "camera"])) {
                    d = d.with_note(format!("did you mean `{s}`?"));
                }
                return self.reporter.report(d);
            }
        };
        self.set_ctm(m, "CoordSysTransform", at);
    }

    /// Where the spaces stand now (see [`SpacesNow`]).
    pub fn spaces_now(&self) -> SpacesNow {
        // Inside a world block the CTM and the spaces recorded there are
        // object → world; outside, current → camera.
        let (options, camera, to_camera) = match &self.world {
            Some(w) => (w.frame.options.clone(), w.frame.camera.clone(), w.frame.camera.world_to_camera),
            None => {
                let o = &self.options;
                let camera = Camera {
                    world_to_camera: self.state.ctm,
                    motion: Vec::new(),
                    projection: o.projection.clone(),
                    pre_projection: o.pre_projection,
                };
                (o.options.clone(), camera, Matrix::IDENTITY)
            }
        };
        let named = self
            .state
            .scoped_spaces
            .iter()
            .rev()
            .chain(self.spaces().iter().rev())
            .map(|(n, m)| (n.clone(), *m * to_camera))
            .collect();
        SpacesNow {
            options,
            camera,
            object_to_camera: self.state.ctm * to_camera,
            world_to_camera: self.world.as_ref().map(|_| to_camera),
            shader_to_camera: self.state.attributes.surface.as_ref().map(|s| s.shader_to_world * to_camera),
            named,
        }
    }

    /// The `CoordinateSystem` spaces in force: the frame's in a world
    /// block, the lasting ones outside.
    fn spaces(&self) -> &[(String, Matrix)] {
        match &self.world {
            Some(w) => &w.frame.coordinate_systems,
            None => &self.outer_spaces,
        }
    }
}

/// The `Skew` matrix, or why there is none.
fn skew(angle: f32, d1: [f32; 3], d2: [f32; 3]) -> Result<Matrix, String> {
    let v = |d: [f32; 3]| [d[0] as f64, d[1] as f64, d[2] as f64];
    let (a, b) = (v(d1), v(d2));
    let dot = |x: [f64; 3], y: [f64; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
    let cross = |x: [f64; 3], y: [f64; 3]| {
        [x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]]
    };
    let unit = |x: [f64; 3]| {
        let l = dot(x, x).sqrt();
        (l > 1e-12).then(|| [x[0] / l, x[1] / l, x[2] / l])
    };
    let (Some(n1), Some(n2)) = (unit(a), unit(b)) else {
        return Err("`Skew` directions must not be zero".to_string());
    };
    let Some(r) = unit(cross(n1, n2)) else {
        return Err("`Skew` directions must not be parallel".to_string());
    };
    // n1 = q·e + p·n2, with e the unit direction in their plane
    // perpendicular to n2; turning n1 by `angle` towards n2 shears the e
    // component into n2 by s.
    let e = cross(n2, r);
    let (p, q) = (dot(n1, n2), dot(n1, e));
    let phi = p.clamp(-1.0, 1.0).acos();
    let theta = (angle as f64).to_radians();
    if !(theta > phi - std::f64::consts::PI && theta < phi) {
        return Err(format!(
            "`Skew` by {angle}° would turn the first direction past the second (it must be between {:.4}° and {:.4}°)",
            (phi - std::f64::consts::PI).to_degrees(),
            phi.to_degrees()
        ));
    }
    let s = (p.atan2(q) + theta).tan() - p / q;
    let mut m = Matrix::IDENTITY;
    for (i, row) in m.m.iter_mut().take(3).enumerate() {
        for (j, x) in row.iter_mut().take(3).enumerate() {
            *x += (s * e[i] * n2[j]) as f32;
        }
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn apply(m: &Matrix, p: [f32; 3]) -> [f32; 3] {
        m.transform_point(Vec3::from_array(p)).to_array()
    }

    fn close(a: [f32; 3], b: [f32; 3]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5)
    }

    #[test]
    fn skew_turns_the_first_direction_towards_the_second() {
        // y turned 45° towards x becomes (1, 1, 0); x itself does not move.
        let m = skew(45.0, [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]).unwrap();
        assert!(close(apply(&m, [0.0, 1.0, 0.0]), [1.0, 1.0, 0.0]));
        assert!(close(apply(&m, [1.0, 0.0, 0.0]), [1.0, 0.0, 0.0]));
        assert!(close(apply(&m, [0.0, 0.0, 1.0]), [0.0, 0.0, 1.0]));
        // Directions 60° apart: d1 turned by 30° lies along d2's 30° line.
        let d1 = [0.5f32, 3f32.sqrt() / 2.0, 0.0];
        let m = skew(30.0, d1, [1.0, 0.0, 0.0]).unwrap();
        let out = apply(&m, d1);
        let angle = (out[1] / out[0]).atan().to_degrees();
        assert!((angle - 30.0).abs() < 1e-3, "{angle}");
        // Only the component along d2 changes.
        assert!((out[1] - d1[1]).abs() < 1e-6 && out[2] == 0.0);
        assert!(skew(90.0, [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]).is_err());
        assert!(skew(-90.0, [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]).is_err());
        assert!(skew(10.0, [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]).is_err());
        assert!(skew(10.0, [0.0; 3], [1.0, 0.0, 0.0]).is_err());
    }
}
