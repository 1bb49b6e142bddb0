//! The one interface every render-time primitive implements — bound, plan
//! the dicing, split, dice (reyes.md §3–4) — and the generic piece of a
//! parametric surface that quadrics, patches, NURBS and curves share: a
//! sub-range of the surface's parameter domain over an analytic map, so that
//! u, v, du, dv and interpolated variables stay global however the surface
//! is split.
//!
//! Cracks. Neighbouring pieces of one curved surface can be diced at
//! different rates, and where a finer grid's edge has points the coarser
//! one lacks, the finer edge bulges away from the coarser one's straight
//! micropolygon edges: a crack. Pieces of curved surfaces are therefore
//! diced at powers of two along each parameter, so that along any shared
//! edge the coarser grid's points are a subset of the finer one's, and the
//! splitter tells every piece where a neighbour across one of its edges is
//! coarser ([`Seam`]); the piece then puts its extra edge points on the
//! neighbour's straight edges — when dicing, and again after displacement
//! has moved the points they lie between. Both sides evaluate the shared
//! points at the same parameters with the same arithmetic, so they agree
//! exactly.
//! Pieces of surfaces whose parameter lines are straight (bilinear patches,
//! polygons) meet without cracks at any rates and are diced at any rate.

use crate::camera::Camera;
use sheen_math::{Bound3, Vec3};
use sheen_shade::{Global, Grid};
use std::sync::Arc;

/// Points per side of the grid on which a piece's size is measured.
pub(crate) const TEST_SIDE: usize = 5;
pub(crate) type TestPoints = [Vec3; TEST_SIDE * TEST_SIDE];

/// What a piece's dicing rate is measured against.
pub(crate) struct View<'a> {
    pub camera: &'a Camera,
    /// The piece reaches behind the eye plane, so it cannot be projected:
    /// it is measured in camera space, only to choose how to split it.
    pub behind_eye: bool,
    /// √ShadingRate: the wanted micropolygon side in pixels.
    pub sqrt_rate: f32,
    /// Most micropolygons per grid.
    pub grid_size: usize,
}

impl View<'_> {
    /// Where a camera-space point is measured: its raster position (z = 0),
    /// or the point itself behind the eye; NaN where it cannot be placed.
    #[inline]
    pub(crate) fn place(&self, p: Vec3) -> Vec3 {
        if self.behind_eye {
            return p;
        }
        self.camera.project(p).map_or(Vec3::splat(f32::NAN), |(x, y)| Vec3::new(x, y, 0.0))
    }

    /// The micropolygons wanted along a measured length (not rounded): at
    /// least 1, and at least `TEST_SIDE − 1` where the piece bends through
    /// more than about half a turn (its length well beyond the chord
    /// between its ends), however coarse the shading rate.
    pub(crate) fn rate(&self, length: f32, chord: f32) -> f64 {
        let least = if length > 1.5 * chord { (TEST_SIDE - 1) as f64 } else { 1.0 };
        (length as f64 / self.sqrt_rate as f64).max(least)
    }
}

/// How a piece wants to be diced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Dicing {
    /// Micropolygons along u and v.
    pub nu: usize,
    pub nv: usize,
    /// One grid holds the piece at that rate.
    pub fits: bool,
    /// Which way to split it when it must be split.
    pub split_u: bool,
}

/// A piece of geometry in camera space that can be bounded, split in two,
/// and diced into a grid of `nu × nv` micropolygons.
pub(crate) trait Surface: Send + Sync {
    /// A camera-space box containing the piece.
    fn bound(&self) -> Bound3;

    /// How the piece wants to be diced for `view`; `None` when its points
    /// are not finite.
    fn dicing(&self, view: &View) -> Option<Dicing>;

    /// The two halves of the piece, split across u (`along_u`) or v.
    fn split(&self, along_u: bool) -> [Box<dyn Surface>; 2];

    /// Fills a grid of (nu+1) × (nv+1) points (already reset to that size):
    /// P, dPdu, dPdv, Ng (= `orientation` · normalize(dPdu × dPdv)), N, u,
    /// v, du, dv, and every primitive variable (s, t, Cs, Os, N, user
    /// variables) the piece carries.
    fn dice(&self, nu: usize, nv: usize, orientation: f32, grid: &mut Grid);

    /// Where the piece lies in the parameter domain of its surface, for
    /// stitching it to its neighbours; `None` when it needs no stitching.
    fn place(&self) -> Option<Place>;

    /// Tells the piece which of its neighbours are coarser (see [`Seam`]).
    fn stitch(&mut self, seams: Seams);

    /// After displacement has moved a diced grid's points: puts the points
    /// of edges shared with coarser neighbours back on the neighbours'
    /// (displaced) straight edges.
    fn close_seams(&self, grid: &mut Grid);

    /// After shading: moves points that were shaded somewhere other than
    /// where they are drawn (a point's disc is shaded at its centre).
    fn finish(&self, grid: &mut Grid);

    /// Whether, under constant shading, the piece's grid is shaded at the
    /// centres of its micropolygons (`Grid::move_to_centres`): true for a
    /// lattice of micropolygon corners, as diced pieces are.
    fn shades_at_centres(&self) -> bool {
        true
    }

    /// For a piece made of whole flat faces (a polygon mesh's lattice):
    /// its faces along u and v. Rays trace such a piece as its faces
    /// themselves, whose corners its neighbours share bit for bit, so no
    /// ray slips between them.
    fn ray_lattice(&self) -> Option<(usize, usize)> {
        None
    }

    /// How many separate parts the piece holds, which splitting it must
    /// take apart whatever its size on screen (a polygon mesh's
    /// lattices): each brings its own share of the splitter's budget.
    fn parts(&self) -> u64 {
        1
    }
}

/// A piece's place in its surface's parameter domain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Place {
    /// Identifies the surface (pieces with equal `domain` can touch).
    pub domain: usize,
    pub range: UvRange,
    /// The domain's extent (it is [0, su] × [0, sv]).
    pub spans: (u32, u32),
    /// Closed in u or v: the domain's edges at 0 and su (sv) coincide.
    pub periodic: (bool, bool),
}

/// A coarser neighbour across one edge of a piece: its own edge covers
/// [a, b] along the shared line with `n` segments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Seam {
    pub a: f32,
    pub b: f32,
    pub n: u32,
}

/// Coarser neighbours across the edges v = v0, v = v1, u = u0 and u = u1.
pub(crate) type Seams = [Vec<Seam>; 4];

/// A rectangle of parameter space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct UvRange {
    pub u0: f32,
    pub u1: f32,
    pub v0: f32,
    pub v1: f32,
}

/// `lo` to `hi` at step i of n, exactly `lo` at 0 and `hi` at n, so that
/// pieces agree on the points of their shared edges.
#[inline]
pub(crate) fn lerp_at(lo: f32, hi: f32, i: usize, n: usize) -> f32 {
    let t = i as f32 / n as f32;
    lo * (1.0 - t) + hi * t
}

impl UvRange {
    pub(crate) const UNIT: UvRange = UvRange { u0: 0.0, u1: 1.0, v0: 0.0, v1: 1.0 };

    #[inline]
    pub(crate) fn u_at(&self, i: usize, n: usize) -> f32 {
        lerp_at(self.u0, self.u1, i, n)
    }

    #[inline]
    pub(crate) fn v_at(&self, j: usize, n: usize) -> f32 {
        lerp_at(self.v0, self.v1, j, n)
    }

    /// The two halves across u or v: at the span border nearest the middle
    /// when the range covers several spans, else at the middle.
    pub(crate) fn halves(&self, along_u: bool) -> [UvRange; 2] {
        let cut = |a: f32, b: f32| {
            let (first, last) = (a.floor() + 1.0, b.ceil() - 1.0);
            if first <= last {
                (0.5 * (a + b)).round().clamp(first, last)
            } else {
                0.5 * (a + b)
            }
        };
        if along_u {
            let m = cut(self.u0, self.u1);
            [UvRange { u1: m, ..*self }, UvRange { u0: m, ..*self }]
        } else {
            let m = cut(self.v0, self.v1);
            [UvRange { v1: m, ..*self }, UvRange { v0: m, ..*self }]
        }
    }

    /// Whether the range crosses a span border along u (or v).
    pub(crate) fn crosses_span(&self, along_u: bool) -> bool {
        let (a, b) = if along_u { (self.u0, self.u1) } else { (self.v0, self.v1) };
        a.floor() + 1.0 < b
    }
}

/// A piece's size on its test grid: the longest polyline along u (over
/// the rows) and along v (over the columns), and the longest straight
/// distance between the ends of a row and of a column.
pub(crate) struct Measure {
    pub lu: f32,
    pub lv: f32,
    pub cu: f32,
    pub cv: f32,
}

impl Measure {
    /// `None` when a point is not finite.
    pub(crate) fn of(points: &TestPoints) -> Option<Measure> {
        if !points.iter().all(|p| p.is_finite()) {
            return None;
        }
        let n = TEST_SIDE - 1;
        let at = |i: usize, j: usize| points[j * TEST_SIDE + i];
        let mut m = Measure { lu: 0.0, lv: 0.0, cu: 0.0, cv: 0.0 };
        for a in 0..TEST_SIDE {
            let row: f32 = (0..n).map(|i| (at(i + 1, a) - at(i, a)).length()).sum();
            let column: f32 = (0..n).map(|j| (at(a, j + 1) - at(a, j)).length()).sum();
            m.lu = m.lu.max(row);
            m.lv = m.lv.max(column);
            m.cu = m.cu.max((at(n, a) - at(0, a)).length());
            m.cv = m.cv.max((at(a, n) - at(a, 0)).length());
        }
        Some(m)
    }
}

/// The power of two nearest `x` in ratio (at least 1).
fn nearest_power_of_two(x: f64) -> usize {
    if x <= 1.0 {
        return 1;
    }
    1usize << (x.log2().round() as u32).min(30)
}

/// A surface given by a smooth map of its parameter domain into camera
/// space.
pub(crate) trait Parametric: Send + Sync + 'static {
    /// P, dPdu and dPdv at the domain point (u, v), in camera space, the
    /// derivatives taken with respect to the shading parameters u, v.
    fn eval(&self, u: f32, v: f32) -> [Vec3; 3];

    /// A camera-space box containing the surface over `range`.
    fn bound(&self, range: &UvRange) -> Bound3;

    /// The domain: [0, su] × [0, sv], made of unit spans (patches, knot
    /// intervals, curve segments), at whose borders pieces are split first.
    fn spans(&self) -> (u32, u32) {
        (1, 1)
    }

    /// Closed in u or v: the domain's opposite edges are the same points.
    fn periodic(&self) -> (bool, bool) {
        (false, false)
    }

    /// Whether its parameter lines curve (so that pieces need stitching);
    /// a bilinear patch's are straight.
    fn curved(&self) -> bool {
        true
    }

    /// Whether Ng follows the primitive's orientation (rib.md §7.8); a
    /// surface that orients its own normals (a ribbon facing the eye) says
    /// no.
    fn oriented(&self) -> bool {
        true
    }

    /// The shading parameters u, v at a domain point (affine within a
    /// span).
    fn shading_uv(&self, u: f32, v: f32) -> (f32, f32) {
        (u, v)
    }

    /// Writes every primitive variable of the surface at the points of a
    /// grid diced over `range` with `nu × nv` micropolygons (u, v already
    /// written).
    fn write_vars(&self, range: &UvRange, nu: usize, nv: usize, grid: &mut Grid);
}

/// The part of a parametric surface over a range of its parameters.
pub(crate) struct Piece<S> {
    pub surface: Arc<S>,
    pub range: UvRange,
    seams: Option<Box<Seams>>,
}

impl<S: Parametric> Piece<S> {
    pub(crate) fn whole(surface: S) -> Box<dyn Surface> {
        let (su, sv) = surface.spans();
        let range = UvRange { u0: 0.0, u1: su as f32, v0: 0.0, v1: sv as f32 };
        Box::new(Piece { surface: Arc::new(surface), range, seams: None })
    }

    /// The surface at a domain point, the far edge of a closed domain
    /// evaluated as the near one so that the seam's points agree exactly.
    #[inline]
    fn at(&self, u: f32, v: f32) -> [Vec3; 3] {
        let (pu, pv) = self.surface.periodic();
        let (su, sv) = self.surface.spans();
        let u = if pu && u == su as f32 { 0.0 } else { u };
        let v = if pv && v == sv as f32 { 0.0 } else { v };
        self.surface.eval(u, v)
    }

    /// normalize(dPdu × dPdv). Where the derivatives are (nearly) parallel
    /// or vanish — a sphere's pole, a cone's apex, the repeated corner of a
    /// triangle — the normal is taken a hair inside the piece, where it is
    /// the limit of the normals around that point.
    #[inline]
    fn normal(&self, u: f32, v: f32, dpdu: Vec3, dpdv: Vec3) -> Vec3 {
        let n = dpdu.cross(dpdv);
        let scale = dpdu.length_squared() + dpdv.length_squared();
        if n.length_squared() > 1e-8 * scale * scale {
            return n.normalize();
        }
        let r = &self.range;
        let (uc, vc) = (0.5 * (r.u0 + r.u1), 0.5 * (r.v0 + r.v1));
        for step in [1e-6, 1e-3] {
            let [_, a, b] = self.at(u + step * (uc - u), v + step * (vc - v));
            let n = a.cross(b);
            if n.length_squared() > 0.0 {
                return n.normalize();
            }
        }
        n
    }

    /// Where a coarser neighbour of `seams` covers `t` without a point
    /// there: its points on either side and the fraction of the way from
    /// the first to the second.
    fn seam_at(seams: &[Seam], t: f32) -> Option<(f32, f32, f32)> {
        let s = seams.iter().find(|s| s.a <= t && t <= s.b)?;
        let k = (t - s.a) / (s.b - s.a) * s.n as f32;
        let below = k.floor();
        if k == below {
            return None;
        }
        let i = below as usize;
        let (t0, t1) = (lerp_at(s.a, s.b, i, s.n as usize), lerp_at(s.a, s.b, i + 1, s.n as usize));
        Some((t0, t1, (t - t0) / (t1 - t0)))
    }

    /// The grid points of the edges shared with coarser neighbours that
    /// those neighbours lack: (point, (t0, t1, fraction), the edge's
    /// other parameter, along u), the corner points once.
    fn seam_points(&self, nu: usize, nv: usize, mut f: impl FnMut(usize, (f32, f32, f32), f32, bool)) {
        let Some(seams) = &self.seams else { return };
        let r = &self.range;
        let mut point = |i: usize, j: usize| {
            let (u, v) = (r.u_at(i, nu), r.v_at(j, nv));
            let edges = [(j == 0, 0, true, r.v0, u), (j == nv, 1, true, r.v1, u)];
            let sides = [(i == 0, 2, false, r.u0, v), (i == nu, 3, false, r.u1, v)];
            for (on, e, along_u, fixed, t) in edges.into_iter().chain(sides) {
                if let Some(seam) = on.then(|| Self::seam_at(&seams[e], t)).flatten() {
                    f(j * (nu + 1) + i, seam, fixed, along_u);
                    return;
                }
            }
        };
        for i in 0..=nu {
            point(i, 0);
            if nv > 0 {
                point(i, nv);
            }
        }
        for j in 1..nv {
            point(0, j);
            point(nu, j);
        }
    }
}

impl<S: Parametric> Surface for Piece<S> {
    /// The bound of its range, grown along each edge shared with a coarser
    /// neighbour to the neighbour's points around the edge's ends: the
    /// points dicing puts on the neighbour's chords lie between those.
    fn bound(&self) -> Bound3 {
        let Some(seams) = &self.seams else { return self.surface.bound(&self.range) };
        let r = self.range;
        let mut grown = r;
        for (e, seams) in seams.iter().enumerate() {
            let along_u = e < 2;
            let (lo, hi) =
                if along_u { (r.u0.min(r.u1), r.u0.max(r.u1)) } else { (r.v0.min(r.v1), r.v0.max(r.v1)) };
            for end in [lo, hi] {
                let Some((t0, t1, _)) = Self::seam_at(seams, end) else { continue };
                for t in [t0, t1] {
                    let (a, b) =
                        if along_u { (&mut grown.u0, &mut grown.u1) } else { (&mut grown.v0, &mut grown.v1) };
                    // Keeps the range's direction.
                    if *a <= *b {
                        (*a, *b) = (a.min(t), b.max(t));
                    } else {
                        (*a, *b) = (a.max(t), b.min(t));
                    }
                }
            }
        }
        self.surface.bound(&grown)
    }

    fn dicing(&self, view: &View) -> Option<Dicing> {
        let r = &self.range;
        let n = TEST_SIDE - 1;
        let mut points: TestPoints = [Vec3::ZERO; TEST_SIDE * TEST_SIDE];
        for j in 0..=n {
            for i in 0..=n {
                points[j * TEST_SIDE + i] = view.place(self.at(r.u_at(i, n), r.v_at(j, n))[0]);
            }
        }
        let m = Measure::of(&points)?;
        let (nu, nv) = (view.rate(m.lu, m.cu), view.rate(m.lv, m.cv));
        let (nu, nv) = if self.surface.curved() {
            (nearest_power_of_two(nu) as f64, nearest_power_of_two(nv) as f64)
        } else {
            (nu.ceil(), nv.ceil())
        };
        let (cross_u, cross_v) = (r.crosses_span(true), r.crosses_span(false));
        let fits = !cross_u && !cross_v && nu * nv <= view.grid_size as f64;
        let split_u = if cross_u != cross_v { cross_u } else { m.lu > m.lv };
        Some(Dicing { nu: nu.min(1e9) as usize, nv: nv.min(1e9) as usize, fits, split_u })
    }

    fn split(&self, along_u: bool) -> [Box<dyn Surface>; 2] {
        self.range.halves(along_u).map(|range| {
            Box::new(Piece { surface: self.surface.clone(), range, seams: None }) as Box<dyn Surface>
        })
    }

    fn dice(&self, nu: usize, nv: usize, orientation: f32, grid: &mut Grid) {
        let r = &self.range;
        let orientation = if self.surface.oriented() { orientation } else { 1.0 };
        for j in 0..=nv {
            let v = r.v_at(j, nv);
            for i in 0..=nu {
                let u = r.u_at(i, nu);
                let [p, dpdu, dpdv] = self.at(u, v);
                let ng = self.normal(u, v, dpdu, dpdv) * orientation;
                let (su, sv) = self.surface.shading_uv(u, v);
                let k = j * (nu + 1) + i;
                grid.set3(Global::P, k, p);
                grid.set3(Global::dPdu, k, dpdu);
                grid.set3(Global::dPdv, k, dpdv);
                grid.set3(Global::Ng, k, ng);
                grid.set3(Global::N, k, ng);
                grid.set1(Global::u, k, su);
                grid.set1(Global::v, k, sv);
            }
        }
        let (su0, sv0) = self.surface.shading_uv(r.u0, r.v0);
        let (su1, sv1) = self.surface.shading_uv(r.u1, r.v1);
        grid.fill1(Global::du, (su1 - su0) / nu as f32);
        grid.fill1(Global::dv, (sv1 - sv0) / nv as f32);
        self.surface.write_vars(r, nu, nv, grid);
        self.seam_points(nu, nv, |k, (t0, t1, f), fixed, along_u| {
            let at = |t: f32| if along_u { self.at(t, fixed)[0] } else { self.at(fixed, t)[0] };
            grid.set3(Global::P, k, at(t0).lerp(at(t1), f));
        });
    }

    fn place(&self) -> Option<Place> {
        self.surface.curved().then(|| Place {
            domain: Arc::as_ptr(&self.surface) as *const () as usize,
            range: self.range,
            spans: self.surface.spans(),
            periodic: self.surface.periodic(),
        })
    }

    fn stitch(&mut self, seams: Seams) {
        self.seams = seams.iter().any(|s| !s.is_empty()).then(|| Box::new(seams));
    }

    /// The neighbour's points on either side are grid points too (the
    /// rates nest), except where a corner of this piece lies inside the
    /// neighbour's edge beyond the next grid point: that point keeps its
    /// place from dicing.
    fn close_seams(&self, grid: &mut Grid) {
        let (nu, nv) = (grid.nu - 1, grid.nv - 1);
        let r = self.range;
        let mut moves = vec![];
        self.seam_points(nu, nv, |k, (t0, t1, f), _, along_u| {
            let (i, j) = (k % (nu + 1), k / (nu + 1));
            let index = |t: f32| -> Option<usize> {
                let (lo, hi, n) = if along_u { (r.u0, r.u1, nu) } else { (r.v0, r.v1, nv) };
                let x = ((t - lo) / (hi - lo) * n as f32).round();
                (x >= 0.0 && x <= n as f32 && lerp_at(lo, hi, x as usize, n) == t).then_some(x as usize)
            };
            let grid_point = |m: usize| if along_u { j * (nu + 1) + m } else { m * (nu + 1) + i };
            if let (Some(a), Some(b)) = (index(t0), index(t1)) {
                moves.push((k, grid_point(a), grid_point(b), f));
            }
        });
        for (k, a, b, f) in moves {
            let p = grid.get3(Global::P, a).lerp(grid.get3(Global::P, b), f);
            grid.set3(Global::P, k, p);
        }
    }

    fn finish(&self, _: &mut Grid) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_split_at_span_borders_first() {
        let r = UvRange { u0: 0.0, u1: 5.0, v0: 2.0, v1: 2.5 };
        assert!(r.crosses_span(true) && !r.crosses_span(false));
        let [a, b] = r.halves(true);
        assert_eq!((a.u1, b.u0), (3.0, 3.0));
        let [a, _] = a.halves(true);
        assert_eq!(a.u1, 2.0);
        let [c, d] = r.halves(false);
        assert_eq!((c.v1, d.v0), (2.25, 2.25));
        assert!(!UvRange { u0: 3.0, u1: 4.0, v0: 0.0, v1: 1.0 }.crosses_span(true));
    }

    #[test]
    fn rates_round_to_powers_of_two() {
        let p: Vec<usize> = [0.3, 1.0, 1.4, 1.5, 2.9, 3.0, 5.0, 6.0, 12.0].map(nearest_power_of_two).to_vec();
        assert_eq!(p, [1, 1, 1, 2, 4, 4, 4, 8, 16]);
    }
}
