//! The camera: camera → screen → NDC → raster exactly as rib.md §6.4–6.5
//! defines them, the default screen window, and the crop window's pixels
//! (§3.5).

use sheen_diag::{Diagnostic, Reporter};
use sheen_math::{Matrix, Vec3};
use sheen_scene::{Options, Projection};

/// A rectangle of pixels, half-open: x0 ≤ x < x1, y0 ≤ y < y1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PixelRect {
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
}

impl PixelRect {
    pub fn width(&self) -> u32 {
        (self.x1 - self.x0).max(0) as u32
    }

    pub fn height(&self) -> u32 {
        (self.y1 - self.y0).max(0) as u32
    }

    pub fn is_empty(&self) -> bool {
        self.width() == 0 || self.height() == 0
    }

    /// Grown by `dx` pixels left and right and `dy` above and below.
    pub fn padded(&self, dx: i32, dy: i32) -> PixelRect {
        PixelRect { x0: self.x0 - dx, y0: self.y0 - dy, x1: self.x1 + dx, y1: self.y1 + dy }
    }
}

/// The ScreenWindow used when none is given: the frame aspect ratio `a`
/// spans x when the frame is wide and y when it is tall (rib.md §3.1).
pub fn default_screen_window(aspect: f32) -> [f32; 4] {
    if aspect >= 1.0 {
        [-aspect, aspect, -1.0, 1.0]
    } else {
        [-1.0, 1.0, -1.0 / aspect, 1.0 / aspect]
    }
}

/// The pixels a `CropWindow xmin xmax ymin ymax` produces (rib.md §3.5);
/// empty when the window selects none.
pub fn crop_pixels(xres: u32, yres: u32, crop: [f32; 4]) -> PixelRect {
    let edge = |res: u32, v: f32, minus_one: bool| -> i32 {
        let r = res as f32 * v - if minus_one { 1.0 } else { 0.0 };
        (r.ceil().max(0.0) as i64).min(res as i64 - 1) as i32
    };
    let [xmin, xmax, ymin, ymax] = crop.map(|v| if v.is_finite() { v.clamp(0.0, 1.0) } else { 0.0 });
    let (x0, x1) = (edge(xres, xmin, false), edge(xres, xmax, true));
    let (y0, y1) = (edge(yres, ymin, false), edge(yres, ymax, true));
    if xmin > xmax || ymin > ymax {
        return PixelRect { x0, y0, x1: x0, y1: y0 };
    }
    PixelRect { x0, y0, x1: x1 + 1, y1: y1 + 1 }
}

/// Every transform between camera space and pixels for one frame.
#[derive(Clone, Debug)]
pub struct Camera {
    pub xres: u32,
    pub yres: u32,
    /// (left, right, bottom, top) in screen space.
    pub screen_window: [f32; 4],
    pub camera_to_screen: Matrix,
    pub screen_to_ndc: Matrix,
    pub ndc_to_raster: Matrix,
    pub camera_to_raster: Matrix,
    /// No perspective divide: `I` runs along +z.
    pub orthographic: bool,
    /// Clipping planes in camera z.
    pub near: f32,
    pub far: f32,
    /// The pixels to produce.
    pub crop: PixelRect,
    /// The raster extent of the screen window (W, H of rib.md §6.5).
    frame_size: (f32, f32),
}

impl Camera {
    /// Builds the camera of a frame; out-of-range options are replaced by
    /// their defaults with a warning.
    pub fn new(options: &Options, camera: &sheen_scene::Camera, reporter: &dyn Reporter) -> Camera {
        let warn = |msg: String| reporter.report(Diagnostic::warning(msg));
        let (xres, yres) = (options.xres.max(1), options.yres.max(1));
        let mut pixel_aspect = options.pixel_aspect;
        if !(pixel_aspect > 0.0 && pixel_aspect.is_finite()) {
            warn(format!("the pixel aspect ratio {pixel_aspect} is not positive; using 1"));
            pixel_aspect = 1.0;
        }
        let natural = xres as f32 * pixel_aspect / yres as f32;
        let aspect = match options.frame_aspect {
            Some(a) if a > 0.0 && a.is_finite() => a,
            Some(a) => {
                warn(format!("the frame aspect ratio {a} is not positive; using {natural}"));
                natural
            }
            None => natural,
        };
        let screen_window = match options.screen_window {
            Some(w) if w.iter().all(|v| v.is_finite()) && w[0] != w[1] && w[2] != w[3] => w,
            Some(w) => {
                warn(format!("the screen window {w:?} is empty or not finite; using the default"));
                default_screen_window(aspect)
            }
            None => default_screen_window(aspect),
        };
        let (mut near, mut far) = options.clipping;
        if !(near > 0.0 && far > near && near.is_finite()) {
            warn(format!("the clipping range {near} {far} is invalid; using the defaults"));
            (near, far) = (1e-10, 1e38);
        }
        let far = far.min(f32::MAX);
        let (projection, orthographic) = match camera.projection {
            Projection::Perspective { fov } => {
                let fov = if fov > 0.0 && fov < 180.0 {
                    fov
                } else {
                    warn(format!("the field of view {fov} is not between 0 and 180 degrees; using 90"));
                    90.0
                };
                (Matrix::perspective(fov.to_radians(), near, far), false)
            }
            Projection::Orthographic => (Matrix::orthographic(near, far), true),
            Projection::None => (Matrix::IDENTITY, true),
        };
        let camera_to_screen = camera.pre_projection * projection;
        let [l, r, b, t] = screen_window;
        let mut screen_to_ndc = Matrix::scale(Vec3::new(1.0 / (r - l), -1.0 / (t - b), 1.0));
        screen_to_ndc.m[3] = [-l / (r - l), t / (t - b), 0.0, 1.0];
        let frame_size = if aspect >= 1.0 {
            (xres as f32, xres as f32 * pixel_aspect / aspect)
        } else {
            (yres as f32 * aspect / pixel_aspect, yres as f32)
        };
        let ndc_to_raster = Matrix::scale(Vec3::new(frame_size.0, frame_size.1, 1.0));
        Camera {
            xres,
            yres,
            screen_window,
            camera_to_screen,
            screen_to_ndc,
            ndc_to_raster,
            camera_to_raster: camera_to_screen * screen_to_ndc * ndc_to_raster,
            orthographic,
            near,
            far,
            crop: crop_pixels(xres, yres, options.crop_window),
            frame_size,
        }
    }

    /// The raster position of a camera-space point; `None` for a point
    /// the projection cannot place (at or behind the eye).
    #[inline]
    pub fn project(&self, p: Vec3) -> Option<(f32, f32)> {
        let m = &self.camera_to_raster.m;
        let col = |c: usize| p.x * m[0][c] + p.y * m[1][c] + p.z * m[2][c] + m[3][c];
        let w = col(3);
        if w <= 0.0 || w.is_nan() {
            return None;
        }
        let (x, y) = if w == 1.0 { (col(0), col(1)) } else { (col(0) / w, col(1) / w) };
        (x.is_finite() && y.is_finite()).then_some((x, y))
    }

    /// The homogeneous screen coordinates (x, y, w) of a camera-space point,
    /// before the perspective divide: inside the screen rectangle
    /// [x0, x1] × [y0, y1] iff x0·w ≤ x ≤ x1·w and y0·w ≤ y ≤ y1·w.
    #[inline]
    pub fn homogeneous(&self, p: Vec3) -> [f32; 3] {
        let m = &self.camera_to_screen.m;
        let row = |c: usize| p.x * m[0][c] + p.y * m[1][c] + p.z * m[2][c] + m[3][c];
        [row(0), row(1), row(3)]
    }

    /// The screen-space point of a raster position (the inverse of the
    /// screen → raster mapping).
    pub fn screen_of_raster(&self, x: f32, y: f32) -> (f32, f32) {
        let [l, r, b, t] = self.screen_window;
        (l + x / self.frame_size.0 * (r - l), t - y / self.frame_size.1 * (t - b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sheen_diag::CollectingReporter;

    fn camera(xres: u32, yres: u32, projection: Projection) -> Camera {
        let options = Options { xres, yres, ..Options::default() };
        let cam = sheen_scene::Camera {
            world_to_camera: Matrix::IDENTITY,
            motion: Vec::new(),
            projection,
            pre_projection: Matrix::IDENTITY,
        };
        Camera::new(&options, &cam, &CollectingReporter::default())
    }

    fn near(a: Option<(f32, f32)>, b: (f32, f32)) -> bool {
        let a = a.expect("projectable");
        (a.0 - b.0).abs() < 1e-3 && (a.1 - b.1).abs() < 1e-3
    }

    #[test]
    fn perspective_projects_known_points() {
        // 640×480, fov 90: screen window (-4/3, 4/3, -1, 1), s = tan 45° = 1.
        let c = camera(640, 480, Projection::Perspective { fov: 90.0 });
        assert!(near(c.project(Vec3::new(0.0, 0.0, 5.0)), (320.0, 240.0)));
        // xs = 1 → NDC (1 + 4/3)/(8/3) = 7/8.
        assert!(near(c.project(Vec3::new(2.0, 0.0, 2.0)), (560.0, 240.0)));
        // ys = 1 (the top edge) → raster y 0; ys = -0.5 → 360.
        assert!(near(c.project(Vec3::new(0.0, 3.0, 3.0)), (320.0, 0.0)));
        assert!(near(c.project(Vec3::new(0.0, -1.0, 2.0)), (320.0, 360.0)));
        // fov 60: s = tan 30°, so x = s·z lands at xs = 1.
        let c = camera(640, 480, Projection::Perspective { fov: 60.0 });
        let s = 30f32.to_radians().tan();
        assert!(near(c.project(Vec3::new(s * 4.0, -s * 4.0, 4.0)), (560.0, 480.0)));
    }

    #[test]
    fn orthographic_maps_screen_units_directly() {
        let c = camera(400, 200, Projection::Orthographic);
        // Aspect 2: window (-2, 2, -1, 1) → 100 pixels per unit.
        assert!(near(c.project(Vec3::new(0.0, 0.0, 1000.0)), (200.0, 100.0)));
        assert!(near(c.project(Vec3::new(-2.0, 1.0, 7.0)), (0.0, 0.0)));
        assert!(near(c.project(Vec3::new(1.5, -0.25, 0.5)), (350.0, 125.0)));
        assert!(near(Some(c.screen_of_raster(350.0, 125.0)), (1.5, -0.25)));
        assert!(c.orthographic);
    }

    #[test]
    fn default_screen_window_follows_the_aspect() {
        let wide = camera(640, 480, Projection::Orthographic);
        assert_eq!(wide.screen_window, [-4.0 / 3.0, 4.0 / 3.0, -1.0, 1.0]);
        let tall = camera(480, 640, Projection::Orthographic);
        assert_eq!(tall.screen_window, [-1.0, 1.0, -4.0 / 3.0, 4.0 / 3.0]);
        // 3:4 under perspective fov 90: y = ±(4/3)·z are the top and bottom.
        let tall = camera(480, 640, Projection::Perspective { fov: 90.0 });
        assert!(near(tall.project(Vec3::new(1.0, 4.0 / 3.0, 1.0)), (480.0, 0.0)));
        assert_eq!(tall.project(Vec3::new(1.0, 1.0, -1.0)), None, "behind the eye");
    }

    #[test]
    fn crop_window_pixel_ranges() {
        let full = crop_pixels(640, 480, [0.0, 1.0, 0.0, 1.0]);
        assert_eq!(full, PixelRect { x0: 0, y0: 0, x1: 640, y1: 480 });
        // xres·xmin = 160 → 160; xres·xmax − 1 = 319 → 319 inclusive.
        let left = crop_pixels(640, 480, [0.25, 0.5, 0.0, 0.5]);
        assert_eq!(left, PixelRect { x0: 160, y0: 0, x1: 320, y1: 240 });
        // Abutting windows tile exactly, also at fractional edges.
        let a = crop_pixels(10, 10, [0.0, 0.33, 0.0, 1.0]);
        let b = crop_pixels(10, 10, [0.33, 1.0, 0.0, 1.0]);
        assert_eq!((a.x0, a.x1, b.x0, b.x1), (0, 4, 4, 10));
        assert!(crop_pixels(10, 10, [0.6, 0.4, 0.0, 1.0]).is_empty());
        // Values outside [0, 1] clamp to the image.
        assert_eq!(crop_pixels(8, 8, [-1.0, 2.0, 0.5, 9.0]), PixelRect { x0: 0, y0: 4, x1: 8, y1: 8 });
    }
}
