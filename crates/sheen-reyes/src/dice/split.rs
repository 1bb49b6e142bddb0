//! From a primitive's surfaces to diceable pieces (reyes.md §3–4): cull by
//! depth and by the screen, split pieces that cross the eye plane, measure
//! each piece on a test grid to choose its dicing rate, and split it until
//! one grid holds it.

use crate::camera::{Camera, PixelRect};
use crate::dice::scale::Scale;
use crate::dice::surface::{Seam, Seams, Surface, View};
use sheen_math::{Bound3, Vec3};

/// Pieces whose bound comes closer to the eye than this (in homogeneous w,
/// camera z under a plain perspective) cannot be projected reliably and are
/// split instead of diced.
const EYE_PLANE: f32 = 1e-5;

/// After this many splits of one lineage a piece is diced as it is: it has
/// stopped shrinking (its parameter range is at the limit of precision).
const MAX_SPLIT_DEPTH: u32 = 64;

/// At most this many splits for one primitive, and this many more for each
/// part of the surfaces it starts as (`Surface::parts`: a mesh or a blob
/// is many small lattices). Culling
/// by bounding box cannot cull a thin ring of a sphere far larger than the
/// screen (the ring's box holds its centre), so without a budget such a
/// sphere splits into more rings at every level down to `MAX_SPLIT_DEPTH`.
const SPLIT_BUDGET: u64 = 1 << 18;
const SPLIT_BUDGET_PER_SURFACE: u64 = 16;

/// A piece ready to be diced into `nu × nv` micropolygons.
pub(crate) struct DiceJob {
    /// Index of the object in the frame's primitive order.
    pub object: usize,
    pub surface: Box<dyn Surface>,
    pub nu: usize,
    pub nv: usize,
}

/// The frame-wide rules for splitting.
pub(crate) struct Splitter<'a> {
    camera: &'a Camera,
    /// The screen-space rectangle (x0, x1, y0, y1) that holds every sample
    /// of the produced pixels.
    window: [f32; 4],
    grid_size: usize,
    eye_splits: u32,
}

struct Item {
    surface: Box<dyn Surface>,
    eye_splits: u32,
    depth: u32,
}

impl<'a> Splitter<'a> {
    /// `samples`: the pixels whose samples are taken (the crop window
    /// grown by the filter's reach).
    pub(crate) fn new(
        camera: &'a Camera,
        samples: PixelRect,
        grid_size: usize,
        eye_splits: u32,
    ) -> Splitter<'a> {
        let (ax, ay) = camera.screen_of_raster(samples.x0 as f32, samples.y0 as f32);
        let (bx, by) = camera.screen_of_raster(samples.x1 as f32, samples.y1 as f32);
        Splitter { camera, window: [ax.min(bx), ax.max(bx), ay.min(by), ay.max(by)], grid_size, eye_splits }
    }

    /// Splits the surfaces of object number `index`, shaded at
    /// `shading_rate`, into dice jobs. Each kind of problem is described
    /// once in `problems`.
    pub(crate) fn run(
        &self,
        index: usize,
        shading_rate: f32,
        surfaces: Vec<Box<dyn Surface>>,
        jobs: &mut Vec<DiceJob>,
        problems: &mut Vec<String>,
    ) {
        let mut once = |flag: &mut bool, text: &str| {
            if !std::mem::replace(flag, true) {
                problems.push(text.to_string());
            }
        };
        let (mut not_finite, mut behind_eye, mut too_deep) = (false, false, false);
        let mut budget =
            SPLIT_BUDGET + SPLIT_BUDGET_PER_SURFACE * surfaces.iter().map(|s| s.parts()).sum::<u64>();
        let sqrt_rate = shading_rate.sqrt();
        let first_job = jobs.len();
        let mut stack: Vec<Item> =
            surfaces.into_iter().rev().map(|surface| Item { surface, eye_splits: 0, depth: 0 }).collect();
        while let Some(item) = stack.pop() {
            let b = item.surface.bound();
            if !(b.min.is_finite() && b.max.is_finite()) {
                once(&mut not_finite, "has coordinates that are not finite numbers; those parts are skipped");
                continue;
            }
            let Some(min_w) = self.visible(&b) else { continue };
            let eye_split = min_w < EYE_PLANE;
            if eye_split && item.eye_splits >= self.eye_splits {
                once(
                    &mut behind_eye,
                    "crosses the eye plane and cannot be split further there; that part is not rendered",
                );
                continue;
            }
            // Measured in raster space, or in camera space where there is
            // no projection.
            let view =
                View { camera: self.camera, behind_eye: eye_split, sqrt_rate, grid_size: self.grid_size };
            let Some(d) = item.surface.dicing(&view) else {
                once(&mut not_finite, "has coordinates that are not finite numbers; those parts are skipped");
                continue;
            };
            if !eye_split && (d.fits || item.depth >= MAX_SPLIT_DEPTH) {
                let (mut nu, mut nv) = (d.nu, d.nv);
                if !d.fits {
                    once(
                        &mut too_deep,
                        "cannot be split finely enough; it is diced coarser than its shading rate",
                    );
                    nu = nu.clamp(1, self.grid_size);
                    nv = nv.min((self.grid_size / nu).max(1));
                }
                jobs.push(DiceJob { object: index, surface: item.surface, nu, nv });
                continue;
            }
            if item.depth >= MAX_SPLIT_DEPTH {
                once(
                    &mut behind_eye,
                    "crosses the eye plane and cannot be split further there; that part is not rendered",
                );
                continue;
            }
            if budget == 0 {
                problems.push(
                    "needs too many splits (it is far larger than the screen); the rest of it is not rendered".into(),
                );
                break;
            }
            budget -= 1;
            let eye_splits = item.eye_splits + eye_split as u32;
            let [a, b] = item.surface.split(d.split_u);
            // Push the second half first so that the first is done first.
            stack.push(Item { surface: b, eye_splits, depth: item.depth + 1 });
            stack.push(Item { surface: a, eye_splits, depth: item.depth + 1 });
        }
        stitch(&mut jobs[first_job..]);
    }

    /// `None` when the camera-space box is outside the clipping range or
    /// the screen window; otherwise the least homogeneous w of its corners
    /// (≤ 0 when it reaches behind the eye). The screen test works on the
    /// homogeneous coordinates, so it is exact also for boxes that cross
    /// the eye plane.
    fn visible(&self, b: &Bound3) -> Option<f32> {
        if b.max.z < self.camera.near || b.min.z > self.camera.far {
            return None;
        }
        let [x0, x1, y0, y1] = self.window;
        let mut outside = [true; 4];
        let mut min_w = f32::INFINITY;
        for c in b.corners() {
            let [x, y, w] = self.camera.homogeneous(c);
            outside[0] &= x < x0 * w;
            outside[1] &= x > x1 * w;
            outside[2] &= y < y0 * w;
            outside[3] &= y > y1 * w;
            min_w = min_w.min(w);
        }
        (!outside.iter().any(|&o| o)).then_some(min_w)
    }
}

/// The rules for splitting what rays see (raytrace.md §4.3): every piece
/// of a primitive wherever it is — behind the camera, off the screen —
/// measured in camera space, so that its micropolygons are about as wide
/// as `coarseness` pixels would be at the piece's distance from the eye
/// (its shading rate's side at 1).
pub(crate) struct RaySplitter<'a> {
    pub camera: &'a Camera,
    pub scale: Scale,
    pub grid_size: usize,
    pub coarseness: f32,
    /// Rays see the primitive displaced: even flat faces are diced finely.
    pub displaced: bool,
}

impl RaySplitter<'_> {
    /// Splits the surfaces of object number `index` into dice jobs for
    /// rays. Each kind of problem is described once in `problems`.
    pub(crate) fn run(
        &self,
        index: usize,
        shading_rate: f32,
        surfaces: Vec<Box<dyn Surface>>,
        jobs: &mut Vec<DiceJob>,
        problems: &mut Vec<String>,
    ) {
        let (mut not_finite, mut too_deep) = (false, false);
        let mut once = |flag: &mut bool, text: &str| {
            if !std::mem::replace(flag, true) {
                problems.push(text.to_string());
            }
        };
        let mut budget =
            SPLIT_BUDGET + SPLIT_BUDGET_PER_SURFACE * surfaces.iter().map(|s| s.parts()).sum::<u64>();
        let side = shading_rate.sqrt() * self.coarseness;
        let exact_faces = !self.displaced;
        let first_job = jobs.len();
        let mut stack: Vec<(Box<dyn Surface>, u32)> = surfaces.into_iter().rev().map(|s| (s, 0)).collect();
        while let Some((surface, depth)) = stack.pop() {
            let b = surface.bound();
            if !(b.min.is_finite() && b.max.is_finite()) {
                once(&mut not_finite, "has coordinates that are not finite numbers; those parts are skipped");
                continue;
            }
            if let Some((nu, nv)) = surface.ray_lattice().filter(|_| exact_faces) {
                // Flat faces are traced as they are.
                if nu * nv <= self.grid_size || depth >= MAX_SPLIT_DEPTH || budget == 0 {
                    jobs.push(DiceJob { object: index, surface, nu, nv });
                } else {
                    budget -= 1;
                    let [a, b] = surface.split(nu >= nv);
                    stack.push((b, depth + 1));
                    stack.push((a, depth + 1));
                }
                continue;
            }
            // The nearest the box comes to the eye.
            let near = Vec3::ZERO.max(b.min).min(b.max).length();
            let sqrt_rate = side / self.scale.at(near);
            let view = View { camera: self.camera, behind_eye: true, sqrt_rate, grid_size: self.grid_size };
            let Some(d) = surface.dicing(&view) else {
                once(&mut not_finite, "has coordinates that are not finite numbers; those parts are skipped");
                continue;
            };
            if d.fits || depth >= MAX_SPLIT_DEPTH || budget == 0 {
                let (mut nu, mut nv) = (d.nu, d.nv);
                if !d.fits {
                    once(&mut too_deep, "cannot be split finely enough for rays; it is traced coarser");
                    nu = nu.clamp(1, self.grid_size);
                    nv = nv.min((self.grid_size / nu).max(1));
                }
                jobs.push(DiceJob { object: index, surface, nu, nv });
                continue;
            }
            budget -= 1;
            let [a, b] = surface.split(d.split_u);
            stack.push((b, depth + 1));
            stack.push((a, depth + 1));
        }
        stitch(&mut jobs[first_job..]);
    }
}

/// Tells every piece of a curved surface where a neighbour across one of
/// its edges is diced more coarsely (see `surface.rs` on cracks). Pieces of
/// one surface partition its domain, so along any parameter line the pieces
/// on one side do not overlap, and a sweep pairs them with the other side's.
fn stitch(jobs: &mut [DiceJob]) {
    /// One piece's edge on a parameter line.
    struct Edge {
        /// (surface, along u, the line's parameter as bits).
        line: (usize, bool, u32),
        /// Whether the piece lies on the far side of the line.
        above: bool,
        a: f32,
        b: f32,
        n: u32,
        job: usize,
        edge: usize,
    }
    let mut edges = vec![];
    for (job, j) in jobs.iter().enumerate() {
        let Some(p) = j.surface.place() else { continue };
        let r = p.range;
        let wrap = |c: f32, spans: u32, periodic: bool| if periodic && c == spans as f32 { 0.0 } else { c };
        let along_u = |c: f32| (p.domain, true, wrap(c, p.spans.1, p.periodic.1).to_bits());
        let along_v = |c: f32| (p.domain, false, wrap(c, p.spans.0, p.periodic.0).to_bits());
        let (nu, nv) = (j.nu as u32, j.nv as u32);
        edges.push(Edge { line: along_u(r.v0), above: true, a: r.u0, b: r.u1, n: nu, job, edge: 0 });
        edges.push(Edge { line: along_u(r.v1), above: false, a: r.u0, b: r.u1, n: nu, job, edge: 1 });
        edges.push(Edge { line: along_v(r.u0), above: true, a: r.v0, b: r.v1, n: nv, job, edge: 2 });
        edges.push(Edge { line: along_v(r.u1), above: false, a: r.v0, b: r.v1, n: nv, job, edge: 3 });
    }
    if edges.is_empty() {
        return;
    }
    edges.sort_by(|x, y| (x.line, x.above).cmp(&(y.line, y.above)).then(x.a.total_cmp(&y.a)));
    let mut seams: Vec<Seams> = (0..jobs.len()).map(|_| Seams::default()).collect();
    let mut start = 0;
    while start < edges.len() {
        let end = start + edges[start..].iter().take_while(|e| e.line == edges[start].line).count();
        let line = &edges[start..end];
        let split = line.iter().position(|e| e.above).unwrap_or(line.len());
        let (below, above) = line.split_at(split);
        let (mut i, mut k) = (0, 0);
        while i < below.len() && k < above.len() {
            let (x, y) = (&below[i], &above[k]);
            if x.a.max(y.a) < x.b.min(y.b) {
                let (hx, hy) = ((x.b - x.a) / x.n as f32, (y.b - y.a) / y.n as f32);
                let (fine, coarse) = if hx < hy { (x, y) } else { (y, x) };
                if hx != hy {
                    seams[fine.job][fine.edge].push(Seam { a: coarse.a, b: coarse.b, n: coarse.n });
                }
            }
            if x.b <= y.b {
                i += 1;
            } else {
                k += 1;
            }
        }
        start = end;
    }
    for (job, seams) in jobs.iter_mut().zip(seams) {
        if job.surface.place().is_some() {
            job.surface.stitch(seams);
        }
    }
}
