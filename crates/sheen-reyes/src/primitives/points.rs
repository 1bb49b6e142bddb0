//! `Points` (rib.md §8.9): each point a disc of diameter "width" (or
//! "constantwidth") facing the eye. A disc is a (2m + 1)² block of grid
//! points laid out in m concentric rings: ring k holds 8k points evenly
//! around a circle of radius k/m of the corner radius, so the disc's edge
//! is a regular 8m-gon whose corners are placed so that it covers exactly
//! the disc's area. m is 1 (an octagon of four micropolygons) for small
//! discs and grows with the largest disc's size on screen in a grid, so
//! that large points stay round (the edge strays less than a quarter
//! pixel from the circle). A disc is shaded once: all its points are
//! shaded at its centre with the point's own values and no derivatives
//! (du = dv = 0), then spread over the polygon. Many discs share one grid —
//! rows of points that are not numbers between them kill the micropolygons
//! that would join them — and the points are sorted along a space-filling
//! curve so that the discs of one grid lie together.

use crate::dice::surface::{Dicing, Place, Seams, Surface, View};
use crate::dice::vars::{write_var, Class, Counts, Spaces, Target, Vars};
use sheen_math::{Bound3, Vec3};
use sheen_scene::PrimVars;
use sheen_shade::{Global, Grid};
use std::sync::Arc;

/// The most rings of a disc.
const MAX_RINGS: usize = 8;

struct PointSet {
    /// Camera-space centres, in the order points are batched.
    centres: Vec<Vec3>,
    /// The discs' radii (camera space): one, or one per point.
    radii: Vec<f32>,
    /// Each batched point's number in the request (for its variables).
    index: Vec<u32>,
    vars: Vars,
    orthographic: bool,
}

/// Some consecutive points of a set.
struct PointBatch {
    set: Arc<PointSet>,
    first: usize,
    last: usize,
}

/// A regular 8m-gon of corner radius R covers 4m·sin(π/4m)·R²: R for a
/// disc of radius r (m = 1, an octagon: 2√2 R²).
fn corner_radius(r: f32, rings: usize) -> f32 {
    let n = 8.0 * rings as f32;
    r * (2.0 * std::f32::consts::PI / (n * (2.0 * std::f32::consts::PI / n).sin())).sqrt()
}

/// Grid rows per disc of `rings` rings, with the separating row.
fn rows(rings: usize) -> usize {
    2 * rings + 2
}

/// Checks a `Points` request and builds its points.
pub(crate) fn build(
    vars: &PrimVars,
    orthographic: bool,
    spaces: &Spaces,
    problems: &mut Vec<String>,
) -> Result<Option<Box<dyn Surface>>, String> {
    let p = vars.floats("P").unwrap_or(&[]);
    if p.len() % 3 != 0 {
        return Err(format!("has {} values in \"P\"; it needs three per point; it is skipped", p.len()));
    }
    let n = p.len() / 3;
    if n == 0 {
        return Ok(None);
    }
    let counts = Counts { uniform: 1, varying: n, vertex: n, facevarying: n };
    let mut vars = Vars::new(vars, counts, spaces, problems);
    vars.reclass(Class::Vertex, Class::Varying);
    vars.reclass(Class::FaceVarying, Class::Varying);
    let m = &spaces.object_to_camera;
    let scale = m.determinant().abs().cbrt();
    let named = |name: &str| vars.list.iter().find(|v| matches!(&v.target, Target::User(n) if n == name));
    let diameters: Vec<f32> = match (named("width"), named("constantwidth")) {
        (Some(w), _) if w.class == Class::Varying => w.values.clone(),
        (_, Some(c)) => vec![c.values[0]],
        _ => vec![1.0],
    };
    let camera: Vec<Vec3> =
        p.chunks_exact(3).map(|c| m.transform_point(Vec3::new(c[0], c[1], c[2]))).collect();
    let finite: Vec<bool> =
        (0..n).map(|k| camera[k].is_finite() && diameters[k.min(diameters.len() - 1)].is_finite()).collect();
    let skipped = finite.iter().filter(|&&f| !f).count();
    if skipped > 0 {
        let points = if skipped == 1 { "1 point".to_string() } else { format!("{skipped} points") };
        problems
            .push(format!("has {points} whose position or width is not a finite number; they are skipped"));
    }
    let mut index: Vec<u32> = (0..n as u32).filter(|&k| finite[k as usize]).collect();
    if index.is_empty() {
        return Ok(None);
    }
    sort_along_space(&mut index, &camera);
    let centres = index.iter().map(|&k| camera[k as usize]).collect();
    let radii = if diameters.len() == 1 {
        vec![0.5 * diameters[0] * scale]
    } else {
        index.iter().map(|&k| 0.5 * diameters[k as usize] * scale).collect()
    };
    let last = index.len();
    let set = Arc::new(PointSet { centres, radii, index, vars, orthographic });
    Ok(Some(Box::new(PointBatch { set, first: 0, last })))
}

/// Orders points along a Morton curve through their bound, so that runs
/// of them lie close together.
fn sort_along_space(index: &mut [u32], points: &[Vec3]) {
    let b = Bound3::from_points(index.iter().map(|&k| points[k as usize]));
    let size = b.max - b.min;
    let spread = |x: u32| -> u64 {
        let mut x = x as u64 & 0x1f_ffff;
        x = (x | x << 32) & 0x1f00000000ffff;
        x = (x | x << 16) & 0x1f0000ff0000ff;
        x = (x | x << 8) & 0x100f00f00f00f00f;
        x = (x | x << 4) & 0x10c30c30c30c30c3;
        (x | x << 2) & 0x1249249249249249
    };
    let cell = |v: f32, lo: f32, len: f32| if len > 0.0 { ((v - lo) / len * 2_097_151.0) as u32 } else { 0 };
    let code = |k: u32| {
        let p = points[k as usize];
        spread(cell(p.x, b.min.x, size.x))
            | spread(cell(p.y, b.min.y, size.y)) << 1
            | spread(cell(p.z, b.min.z, size.z)) << 2
    };
    index.sort_by_cached_key(|&k| code(k));
}

impl PointBatch {
    fn radius(&self, k: usize) -> f32 {
        let r = &self.set.radii;
        r[k.min(r.len() - 1)]
    }

    /// The point whose disc grid row j belongs to (discs of `rings`).
    fn point_of_row(&self, j: usize, rings: usize) -> usize {
        (self.first + j / rows(rings)).min(self.last - 1)
    }

    /// The rings the batch's discs get: enough that a regular 8m-gon
    /// strays less than a quarter pixel from the largest disc's circle
    /// (its sagitta R·(π/8m)²/2), and that one disc fits in a grid.
    fn rings(&self, view: &View) -> usize {
        let camera = view.camera;
        let mut largest = 0.0f32;
        for k in self.first..self.last {
            let (c, r) = (self.set.centres[k], self.radius(k));
            if let (Some(a), Some(b)) = (camera.project(c), camera.project(c + Vec3::new(r, 0.0, 0.0))) {
                largest = largest.max(((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt());
            }
        }
        let wanted = (std::f32::consts::PI / 8.0 * (2.0 * largest).sqrt()).ceil();
        let fit = ((view.grid_size as f32).sqrt() / 2.0).floor().max(1.0);
        (wanted.clamp(1.0, MAX_RINGS as f32).min(fit)) as usize
    }

    /// The directions across (right, up) a point's disc, and toward it
    /// from the eye.
    fn frame(&self, k: usize) -> [Vec3; 3] {
        let c = self.set.centres[k];
        let toward = if self.set.orthographic { Vec3::new(0.0, 0.0, 1.0) } else { c.normalize() };
        let hint = if toward.y.abs() < 0.9 { Vec3::new(0.0, 1.0, 0.0) } else { Vec3::new(1.0, 0.0, 0.0) };
        let right = hint.cross(toward).normalize();
        [right, toward.cross(right), toward]
    }

    /// The most discs of `rings` one grid holds: each takes 2·rings
    /// micropolygons per row over its rows.
    fn per_grid(grid_size: usize, rings: usize) -> usize {
        ((grid_size / (2 * rings) + 2) / rows(rings)).max(1)
    }
}

impl Surface for PointBatch {
    fn bound(&self) -> Bound3 {
        if self.first == self.last {
            // Nothing: a box behind the eye, which every camera culls.
            return Bound3::new(Vec3::new(0.0, 0.0, -1e30), Vec3::new(0.0, 0.0, -1e30));
        }
        (self.first..self.last).fold(Bound3::EMPTY, |b, k| {
            // The octagon's corners reach furthest.
            let (c, r) = (self.set.centres[k], corner_radius(self.radius(k), 1));
            b.union(&Bound3::new(c - Vec3::splat(r), c + Vec3::splat(r)))
        })
    }

    fn dicing(&self, view: &View) -> Option<Dicing> {
        let count = self.last - self.first;
        let rings = if view.behind_eye { 1 } else { self.rings(view) };
        let fits = count <= Self::per_grid(view.grid_size, rings);
        Some(Dicing {
            nu: 2 * rings,
            nv: (rows(rings) * count).saturating_sub(2).max(1),
            fits,
            split_u: true,
        })
    }

    fn split(&self, _: bool) -> [Box<dyn Surface>; 2] {
        let mid = self.first + (self.last - self.first).div_ceil(2);
        let half = |first: usize, last: usize| -> Box<dyn Surface> {
            Box::new(PointBatch { set: self.set.clone(), first, last })
        };
        [half(self.first, mid), half(mid, self.last)]
    }

    /// Shades every point of a disc at its centre (so that the disc has
    /// the point's one colour); `finish` spreads them over the disc.
    fn dice(&self, nu: usize, nv: usize, _: f32, grid: &mut Grid) {
        let columns = nu + 1;
        let rings = (nu / 2).max(1);
        let (per_disc, across) = (rows(rings), (2 * rings) as f32);
        for j in 0..=nv {
            let k = self.point_of_row(j, rings);
            let (c, radius) = (self.set.centres[k], corner_radius(self.radius(k), rings));
            let [right, up, toward] = self.frame(k);
            for i in 0..columns {
                let at = j * columns + i;
                let p = if j % per_disc == per_disc - 1 { Vec3::splat(f32::NAN) } else { c };
                grid.set3(Global::P, at, p);
                grid.set3(Global::dPdu, at, right * radius);
                grid.set3(Global::dPdv, at, up * radius);
                grid.set3(Global::Ng, at, -toward);
                grid.set3(Global::N, at, -toward);
                grid.set1(Global::u, at, i as f32 / across);
                grid.set1(Global::v, at, (j % per_disc) as f32 / across);
            }
        }
        grid.fill1(Global::du, 0.0);
        grid.fill1(Global::dv, 0.0);
        for var in &self.set.vars.list {
            let (target, comps) = (&var.target, var.components);
            match var.class {
                Class::Varying => write_var(grid, target, comps, true, |at, out| {
                    let k = self.point_of_row(at / columns, rings);
                    out.copy_from_slice(var.item(self.set.index[k] as usize))
                }),
                _ => write_var(grid, target, comps, false, |_, out| out.copy_from_slice(var.item(0))),
            }
        }
    }

    /// Moves each disc's points from its (shaded, perhaps displaced)
    /// centre onto its rings: the point (dx, dy) from the block's centre
    /// lies on ring k = max(|dx|, |dy|), at its place along that square
    /// ring's 8k points turned into an angle (the corner (k, k) at 45°).
    /// Each disc is shaded at its centre already (see `finish`).
    fn shades_at_centres(&self) -> bool {
        false
    }

    fn finish(&self, grid: &mut Grid) {
        let columns = grid.nu;
        let rings = (columns / 2).max(1);
        let per_disc = rows(rings);
        for j in 0..grid.nv {
            let r = j % per_disc;
            if r == per_disc - 1 {
                continue;
            }
            let k = self.point_of_row(j, rings);
            let [right, up, _] = self.frame(k);
            let radius = corner_radius(self.radius(k), rings);
            for i in 0..columns {
                let (dx, dy) = (i as i32 - rings as i32, r as i32 - rings as i32);
                let ring = dx.abs().max(dy.abs());
                if ring == 0 {
                    continue;
                }
                let along = if dx == ring {
                    dy + ring
                } else if dy == ring {
                    3 * ring - dx
                } else if dx == -ring {
                    5 * ring - dy
                } else {
                    7 * ring + dx
                };
                let angle =
                    std::f32::consts::TAU * along as f32 / (8 * ring) as f32 - std::f32::consts::FRAC_PI_4;
                let reach = radius * ring as f32 / rings as f32;
                let at = j * columns + i;
                let p = grid.get3(Global::P, at) + (right * angle.cos() + up * angle.sin()) * reach;
                grid.set3(Global::P, at, p);
            }
        }
    }

    fn place(&self) -> Option<Place> {
        None
    }

    fn stitch(&mut self, _: Seams) {}

    fn close_seams(&self, _: &mut Grid) {}
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::quadric::tests::spaces;
    use sheen_math::Matrix;
    use sheen_rsl::{ParamValue, ValueType};
    use sheen_scene::{PrimVar, VarClass};

    fn var(name: &str, class: VarClass, ty: ValueType, data: Vec<f32>) -> PrimVar {
        PrimVar { name: name.into(), class, ty, array: None, data: ParamValue::Floats(data) }
    }

    #[test]
    fn discs_face_the_eye_and_keep_each_points_values() {
        let p = var("P", VarClass::Vertex, ValueType::Point, vec![0.0, 0.0, 5.0, 1.0, 2.0, 5.0]);
        let w = var("width", VarClass::Varying, ValueType::Float, vec![0.5, 1.0]);
        let k = var("k", VarClass::Varying, ValueType::Float, vec![10.0, 20.0]);
        let s = build(&PrimVars { list: vec![p, w, k] }, true, &spaces(Matrix::IDENTITY), &mut vec![])
            .unwrap()
            .unwrap();
        // Discs at most a pixel across: one ring, octagons.
        let camera = crate::testing::orthographic_camera(8, [-2.0, 2.0, -2.0, 2.0]);
        let view = View { camera: &camera, behind_eye: false, sqrt_rate: 1.0, grid_size: 256 };
        let d = s.dicing(&view).unwrap();
        assert_eq!((d.nu, d.nv, d.fits), (2, 6, true));
        // 12.5 pixels in radius: two rings; 250: the most, eight.
        for (size, rings) in [(100, 2), (2000, 8)] {
            let camera = crate::testing::orthographic_camera(size, [-2.0, 2.0, -2.0, 2.0]);
            let view = View { camera: &camera, behind_eye: false, sqrt_rate: 1.0, grid_size: 256 };
            assert_eq!(s.dicing(&view).unwrap().nu, 2 * rings, "{size}");
        }
        let mut grid = Grid::new(3, 7);
        s.dice(2, 6, 1.0, &mut grid);
        // Shaded at the centre…
        assert_eq!(grid.get3(Global::P, 0), grid.get3(Global::P, 4));
        s.finish(&mut grid);
        let kp = &grid.primvars.iter().find(|v| v.name == "k").unwrap().data;
        for disc in 0..2 {
            let centre = grid.get3(Global::P, disc * 12 + 4);
            let value = kp[disc * 12 + 4];
            let r = corner_radius(if value == 10.0 { 0.25 } else { 0.5 }, 1);
            for (at, &k) in kp.iter().enumerate().skip(disc * 12).take(9) {
                assert_eq!(k, value);
                if at != disc * 12 + 4 {
                    assert!(((grid.get3(Global::P, at) - centre).length() - r).abs() < 1e-5);
                }
                assert_eq!(grid.get3(Global::Ng, at), Vec3::new(0.0, 0.0, -1.0));
            }
        }
        // The row between the discs holds no points.
        assert!(grid.get3(Global::P, 9).x.is_nan());
        assert_eq!(grid.get1(Global::du, 0), 0.0);
    }

    #[test]
    fn points_that_are_not_numbers_are_skipped() {
        let p = var("P", VarClass::Vertex, ValueType::Point, vec![0.0, 0.0, 5.0, f32::NAN, 0.0, 5.0]);
        let mut problems = vec![];
        let s = build(&PrimVars { list: vec![p] }, false, &spaces(Matrix::IDENTITY), &mut problems).unwrap();
        assert!(s.is_some());
        assert_eq!(
            problems,
            ["has 1 point whose position or width is not a finite number; they are skipped"]
        );
    }
}
