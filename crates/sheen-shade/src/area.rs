//! Area lights (raytrace.md §5): the surface of an `AreaLightSource`'s
//! geometry as a set of triangles that points can be drawn from uniformly
//! by area, and the planes of light-surface globals (P, N, u, v, …) one
//! sample puts in front of the light shader for a whole surface grid.
//!
//! The renderer dices the light's primitives into grids (any primitive it
//! can dice) and hands them to [`AreaLight::add_grid`]; this crate knows
//! nothing of what they were. Each micropolygon is two triangles, so the
//! points drawn are exactly uniform over the diced surface. A sample
//! (ξ₁, ξ₂) in [0, 1)² is carried to the surface by inverting cumulative
//! areas — ξ₁ picks a grid, then a row of it; ξ₂ a micropolygon along the
//! row — so a stratified pattern in the square stays stratified over the
//! surface: nearby strata land on nearby parts of the light.

use crate::grid::{Global, Grid};
use sheen_math::Vec3;

/// Most samples an area light takes per shading point: a bigger count
/// is cut to this with a warning. Each sample is one run of the light
/// shader over the grid and, for illuminance, one contribution of the
/// grid's size (about 50 bytes a point), so the bound is on memory too.
pub const MAX_AREA_SAMPLES: u32 = 256;

/// Samples per shading point when neither the light's parameter list nor
/// its attributes say (BMRT's `"light" "nsamples"` default is not
/// documented; one sample gives a penumbra of noise, 16 a usable one).
pub const DEFAULT_AREA_SAMPLES: u32 = 16;

/// One vertex of the diced light surface, in "current" space.
#[derive(Clone, Copy, Debug, Default)]
struct Vertex {
    p: Vec3,
    n: Vec3,
    ng: Vec3,
    dpdu: Vec3,
    dpdv: Vec3,
    u: f32,
    v: f32,
    s: f32,
    t: f32,
}

/// One diced grid of the light's surface.
#[derive(Clone, Debug)]
struct Patch {
    /// Micropolygons along u and v.
    nu: usize,
    nv: usize,
    /// Its first vertex in [`AreaLight::vertices`]; (nu+1)(nv+1) follow.
    first_vertex: usize,
    /// Its first entry in `rows` (nv + 1 of them) and `cells` (nv rows of
    /// nu + 1).
    first_row: usize,
    first_cell: usize,
    /// Its first micropolygon in `split` (nu·nv of them).
    first_quad: usize,
    du: f32,
    dv: f32,
}

/// The sampleable surface of one area light, with how many samples each
/// shading point takes of it.
#[derive(Clone, Debug, Default)]
pub struct AreaLight {
    /// Points taken per shading point (1 ..= [`MAX_AREA_SAMPLES`]).
    pub samples: u32,
    vertices: Vec<Vertex>,
    patches: Vec<Patch>,
    /// Running sums of the patches' areas, from 0.
    patch_cdf: Vec<f64>,
    /// Per patch, the running sums of its rows' areas (from 0).
    rows: Vec<f64>,
    /// Per patch and row, the running sums of its micropolygons' areas.
    cells: Vec<f64>,
    /// Per micropolygon, the share of its area in its first triangle.
    split: Vec<f32>,
    area: f64,
}

/// A point drawn from an area light's surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightPoint {
    pub p: Vec3,
    /// The shading normal (unit), and the geometric one.
    pub n: Vec3,
    pub ng: Vec3,
    pub dpdu: Vec3,
    pub dpdv: Vec3,
    pub u: f32,
    pub v: f32,
    pub s: f32,
    pub t: f32,
    pub du: f32,
    pub dv: f32,
}

fn triangle_area(a: Vec3, b: Vec3, c: Vec3) -> f64 {
    let area = 0.5 * (b - a).cross(c - a).length() as f64;
    if area.is_finite() {
        area
    } else {
        0.0
    }
}

/// Where the fraction `x` in [0, 1) of the running sums `cdf` (ascending
/// from 0) falls: the interval k with cdf[k] ≤ x·total < cdf[k+1] holding
/// some area, and x's place within it, in [0, 1).
fn invert(cdf: &[f64], x: f64) -> (usize, f64) {
    let last = cdf.len().saturating_sub(2);
    let x = x * cdf.last().copied().unwrap_or(0.0);
    let k = cdf.partition_point(|&c| c <= x).saturating_sub(1).min(last);
    // Intervals of no area are never picked: step past them.
    let mut k = k;
    while k < last && cdf[k + 1] <= cdf[k] {
        k += 1;
    }
    while k > 0 && cdf[k + 1] <= cdf[k] {
        k -= 1;
    }
    let width = cdf[k + 1] - cdf[k];
    let f = if width > 0.0 { ((x - cdf[k]) / width).clamp(0.0, 1.0 - f64::EPSILON) } else { 0.5 };
    (k, f)
}

/// Appends the running sums of `areas` to `out`, from 0; returns the total.
fn cumulative(areas: impl Iterator<Item = f64>, out: &mut Vec<f64>) -> f64 {
    out.push(0.0);
    let mut sum = 0.0;
    for a in areas {
        sum += a;
        out.push(sum);
    }
    sum
}

impl AreaLight {
    /// A light with no surface yet, taking `samples` points per shading
    /// point (made to lie in 1 ..= [`MAX_AREA_SAMPLES`]).
    pub fn new(samples: u32) -> AreaLight {
        AreaLight { samples: samples.clamp(1, MAX_AREA_SAMPLES), ..AreaLight::default() }
    }

    /// Adds a diced grid of the light's geometry: `grid` holds its
    /// (nu+1)×(nv+1) vertices (P, N, Ng, dPdu, dPdv, u, v, s, t, du, dv in
    /// "current" space, as dicing leaves them). Micropolygons whose
    /// corners are not finite count as having no area.
    pub fn add_grid(&mut self, grid: &Grid) {
        let (pu, pv) = (grid.nu, grid.nv);
        if pu < 2 || pv < 2 || grid.blocks != 1 {
            return;
        }
        let (nu, nv) = (pu - 1, pv - 1);
        let first_vertex = self.vertices.len();
        let at3 = |g: Global, k: usize| grid.get3(g, k);
        let at1 = |g: Global, k: usize| grid.plane(g)[k];
        for k in 0..grid.len() {
            let p = at3(Global::P, k);
            let ng = at3(Global::Ng, k);
            let n = at3(Global::N, k);
            self.vertices.push(Vertex {
                p: if p.x.is_finite() && p.y.is_finite() && p.z.is_finite() {
                    p
                } else {
                    Vec3::splat(f32::NAN)
                },
                n: if n == Vec3::ZERO { ng } else { n },
                ng,
                dpdu: at3(Global::dPdu, k),
                dpdv: at3(Global::dPdv, k),
                u: at1(Global::u, k),
                v: at1(Global::v, k),
                s: at1(Global::s, k),
                t: at1(Global::t, k),
            });
        }
        let first_quad = self.split.len();
        let mut quad_areas = Vec::with_capacity(nu * nv);
        for j in 0..nv {
            for i in 0..nu {
                let [a, b, c, d] = self.corners(first_vertex, nu, i, j).map(|v| self.vertices[v].p);
                let (t0, t1) = (triangle_area(a, b, c), triangle_area(a, c, d));
                let total = t0 + t1;
                self.split.push(if total > 0.0 { (t0 / total) as f32 } else { 0.5 });
                quad_areas.push(total);
            }
        }
        let first_row = self.rows.len();
        let area = cumulative((0..nv).map(|j| quad_areas[j * nu..(j + 1) * nu].iter().sum()), &mut self.rows);
        let first_cell = self.cells.len();
        for j in 0..nv {
            cumulative(quad_areas[j * nu..(j + 1) * nu].iter().copied(), &mut self.cells);
        }
        if area <= 0.0 {
            // Nothing to draw from: forget the grid.
            self.vertices.truncate(first_vertex);
            self.split.truncate(first_quad);
            self.rows.truncate(first_row);
            self.cells.truncate(first_cell);
            return;
        }
        let steps = (at1(Global::du, 0), at1(Global::dv, 0));
        self.patches.push(Patch {
            nu,
            nv,
            first_vertex,
            first_row,
            first_cell,
            first_quad,
            du: steps.0,
            dv: steps.1,
        });
        if self.patch_cdf.is_empty() {
            self.patch_cdf.push(0.0);
        }
        self.area += area;
        self.patch_cdf.push(self.area);
    }

    /// The vertex indices of micropolygon (i, j): (i, j), (i+1, j),
    /// (i+1, j+1), (i, j+1).
    #[inline]
    fn corners(&self, first: usize, nu: usize, i: usize, j: usize) -> [usize; 4] {
        let w = nu + 1;
        let k = first + j * w + i;
        [k, k + 1, k + w + 1, k + w]
    }

    /// Whether there is any surface to draw from.
    pub fn is_empty(&self) -> bool {
        self.patches.is_empty()
    }

    /// The total area of the diced surface.
    pub fn area(&self) -> f32 {
        self.area as f32
    }

    /// The point that sample (ξ₁, ξ₂) ∈ [0, 1)² stands for; points are
    /// uniform over the surface when the samples are uniform over the
    /// square. `None` when the light has no surface.
    pub fn sample(&self, x1: f32, x2: f32) -> Option<LightPoint> {
        if self.patches.is_empty() {
            return None;
        }
        let (x1, x2) = (f64::from(x1.clamp(0.0, 1.0)), f64::from(x2.clamp(0.0, 1.0)));
        let (k, x1) = invert(&self.patch_cdf, x1);
        let p = &self.patches[k];
        let (j, x1) = invert(&self.rows[p.first_row..p.first_row + p.nv + 1], x1);
        let row = p.first_cell + j * (p.nu + 1);
        let (i, x2) = invert(&self.cells[row..row + p.nu + 1], x2);
        let [a, b, c, d] = self.corners(p.first_vertex, p.nu, i, j).map(|v| &self.vertices[v]);
        // The first triangle (a, b, c) or the second (a, c, d), by area.
        let share = f64::from(self.split[p.first_quad + j * p.nu + i]);
        let (tri, x1) = if x1 < share {
            ([a, b, c], if share > 0.0 { x1 / share } else { 0.0 })
        } else {
            ([a, c, d], if share < 1.0 { (x1 - share) / (1.0 - share) } else { 0.0 })
        };
        // Uniform over a triangle: barycentrics (1 − √ξ₁, ξ₂√ξ₁, …).
        let r = x1.sqrt();
        let (w1, w2) = ((x2 * r) as f32, ((1.0 - x2) * r) as f32);
        let w0 = 1.0 - w1 - w2;
        let mix3 = |f: fn(&Vertex) -> Vec3| f(tri[0]) * w0 + f(tri[2]) * w1 + f(tri[1]) * w2;
        let mix1 = |f: fn(&Vertex) -> f32| f(tri[0]) * w0 + f(tri[2]) * w1 + f(tri[1]) * w2;
        let unit = |v: Vec3, or: Vec3| {
            let len = v.length();
            if len > 0.0 && len.is_finite() {
                v * (1.0 / len)
            } else {
                or
            }
        };
        let ng = unit(mix3(|v| v.ng), Vec3::new(0.0, 0.0, 1.0));
        Some(LightPoint {
            p: mix3(|v| v.p),
            n: unit(mix3(|v| v.n), ng),
            ng,
            dpdu: mix3(|v| v.dpdu),
            dpdv: mix3(|v| v.dpdv),
            u: mix1(|v| v.u),
            v: mix1(|v| v.v),
            s: mix1(|v| v.s),
            t: mix1(|v| v.t),
            du: p.du,
            dv: p.dv,
        })
    }
}

/// The light-surface globals of one sample for every point of a surface
/// grid (planar, as registers are), kept from grid to grid.
#[derive(Clone, Debug, Default)]
pub(crate) struct SamplePlanes {
    /// P, N, Ng, dPdu, dPdv: 3n each; u, v, s, t, du, dv: n each.
    pub triples: [Vec<f32>; 5],
    pub floats: [Vec<f32>; 6],
    /// Each surface point's pattern seed.
    pub seeds: Vec<u32>,
}

impl SamplePlanes {
    pub fn resize(&mut self, n: usize) {
        self.triples.iter_mut().for_each(|v| v.resize(3 * n, 0.0));
        self.floats.iter_mut().for_each(|v| v.resize(n, 0.0));
    }

    /// Writes light point `lp` as point i of n.
    #[inline]
    pub fn set(&mut self, i: usize, n: usize, lp: &LightPoint) {
        for (plane, v) in self.triples.iter_mut().zip([lp.p, lp.n, lp.ng, lp.dpdu, lp.dpdv]) {
            plane[i] = v.x;
            plane[n + i] = v.y;
            plane[2 * n + i] = v.z;
        }
        for (plane, v) in self.floats.iter_mut().zip([lp.u, lp.v, lp.s, lp.t, lp.du, lp.dv]) {
            plane[i] = v;
        }
    }

    /// The plane of a light-surface global, if it is one of these.
    pub fn plane(&self, g: sheen_rsl::ir::GlobalVar) -> Option<&[f32]> {
        use sheen_rsl::ir::GlobalVar as G;
        Some(match g {
            G::P => &self.triples[0],
            G::N => &self.triples[1],
            G::Ng => &self.triples[2],
            G::dPdu => &self.triples[3],
            G::dPdv => &self.triples[4],
            G::u => &self.floats[0],
            G::v => &self.floats[1],
            G::s => &self.floats[2],
            G::t => &self.floats[3],
            G::du => &self.floats[4],
            G::dv => &self.floats[5],
            _ => return None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat grid over [x0, x1] × [y0, y1] at z, normal +z.
    fn flat(nu: usize, nv: usize, x: (f32, f32), y: (f32, f32)) -> Grid {
        let mut g = Grid::new(nu + 1, nv + 1);
        for j in 0..=nv {
            for i in 0..=nu {
                let k = j * (nu + 1) + i;
                let (fu, fv) = (i as f32 / nu as f32, j as f32 / nv as f32);
                g.set3(Global::P, k, Vec3::new(x.0 + (x.1 - x.0) * fu, y.0 + (y.1 - y.0) * fv, 0.0));
                g.set3(Global::Ng, k, Vec3::new(0.0, 0.0, 1.0));
                g.set3(Global::N, k, Vec3::new(0.0, 0.0, 1.0));
                g.set1(Global::u, k, fu);
                g.set1(Global::v, k, fv);
            }
        }
        g
    }

    #[test]
    fn samples_are_uniform_by_area_and_stratified() {
        // Two patches, the second three times the first's area.
        let mut light = AreaLight::new(16);
        light.add_grid(&flat(2, 3, (0.0, 1.0), (0.0, 1.0)));
        light.add_grid(&flat(4, 1, (2.0, 5.0), (0.0, 1.0)));
        assert!((light.area() - 4.0).abs() < 1e-6);
        // A 64×64 stratified lattice of samples: a quarter in the first.
        let (mut first, mut sum) = (0, Vec3::ZERO);
        let m = 64;
        for a in 0..m {
            for b in 0..m {
                let (x1, x2) = ((a as f32 + 0.5) / m as f32, (b as f32 + 0.5) / m as f32);
                let lp = light.sample(x1, x2).expect("a point");
                assert_eq!(lp.n, Vec3::new(0.0, 0.0, 1.0));
                if lp.p.x <= 1.0 {
                    first += 1;
                }
                sum += lp.p;
            }
        }
        assert_eq!(first, m * m / 4);
        // The centroid: (0.5·1 + 3.5·3) / 4 = 2.75 in x, 0.5 in y.
        let c = sum * (1.0 / (m * m) as f32);
        assert!((c.x - 2.75).abs() < 1e-3 && (c.y - 0.5).abs() < 1e-3, "{c:?}");
    }

    #[test]
    fn a_grid_of_no_area_is_left_out() {
        let mut light = AreaLight::new(0);
        assert_eq!(light.samples, 1);
        light.add_grid(&flat(2, 2, (1.0, 1.0), (0.0, 0.0)));
        assert!(light.is_empty());
        assert_eq!(light.sample(0.5, 0.5), None);
        assert_eq!(AreaLight::new(u32::MAX).samples, MAX_AREA_SAMPLES);
    }
}
