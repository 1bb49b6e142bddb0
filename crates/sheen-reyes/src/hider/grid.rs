//! A shaded grid busted into micropolygons (reyes.md §7.1): per vertex its
//! raster position, camera depth, final Ci, Oi and output variables, and its
//! positions at every motion key when it moves; per micropolygon whether it
//! can be seen at all. Vertex data is shared by the micropolygons around
//! it, never copied per micropolygon.

use crate::camera::Camera;
use crate::detail::Dissolve;
use crate::hider::blur::{bracket, Lens};
use crate::output::{Aov, AovSource};
use crate::primitives::trim::{TrimRegion, Trimmed};
use sheen_math::Vec3;
use sheen_scene::{Attributes, ShadingInterpolation};
use sheen_shade::{Global, Grid, ShadingContext};
use std::sync::Arc;

pub(crate) struct ShadedGrid {
    /// Micropolygons along u and v; vertex (i, j) is `j * (nu + 1) + i`.
    pub nu: usize,
    pub nv: usize,
    /// Raster x, y and camera z per vertex (at the first motion key).
    pub pos: Vec<[f32; 3]>,
    pub ci: Vec<[f32; 3]>,
    /// Per vertex, Oi; empty when every vertex is opaque (Oi exactly 1),
    /// as most grids are: `oi_at` reads it either way.
    pub oi: Vec<[f32; 3]>,
    /// Per vertex, every output variable's floats (`aov_floats` of them).
    pub aov: Vec<f32>,
    /// Per micropolygon (`j * nu + i`): culled, clipped, transparent or
    /// not projectable.
    pub skip: Vec<bool>,
    pub matte: bool,
    /// Level of detail: the samples that show it, when not all.
    pub dissolve: Option<Dissolve>,
    pub smooth: bool,
    /// Raster box (x0, y0, x1, y1) of the live micropolygons, over the
    /// shutter and the lens.
    pub bound: [f32; 4],
    /// The nearest depth of a live micropolygon.
    pub zmin: f32,
    /// Orders hits at equal depth (the grid's number in the frame).
    pub key: u32,
    pub motion: Option<Motion>,
    /// Trim curves crossing some of the micropolygons.
    pub trim: Option<GridTrim>,
    /// The primitive solid it bounds when it is a surface of constructive
    /// solid geometry ([`crate::hider::solids::SolidTree::member`]).
    pub solid: Option<u32>,
}

/// Trim curves through a grid: the micropolygons they cross decide sample
/// by sample, from the (u, v) interpolated to the sample.
pub(crate) struct GridTrim {
    pub region: Arc<TrimRegion>,
    /// Per vertex, its u, v.
    pub uv: Vec<[f32; 2]>,
    /// Per micropolygon, whether a trim curve may cross it.
    pub partial: Vec<bool>,
}

impl GridTrim {
    /// Whether the surface is kept at the point of micropolygon `m` with
    /// barycentric weights `w` on the vertices `v`.
    #[inline]
    pub(crate) fn keeps(&self, m: usize, v: [usize; 3], w: [f32; 3]) -> bool {
        if !self.partial[m] {
            return true;
        }
        let at = |c: usize| w[0] * self.uv[v[0]][c] + w[1] * self.uv[v[1]][c] + w[2] * self.uv[v[2]][c];
        self.region.keeps(at(0), at(1))
    }
}

/// Where a moving grid's vertices are at each motion key.
pub(crate) struct Motion {
    /// The keys' times, ascending.
    pub times: Vec<f32>,
    /// Per key, raster x, y and camera z per vertex.
    pub pos: Vec<Vec<[f32; 3]>>,
}

/// What busting needs beyond the grid: the camera, the primitive's motion,
/// the lens, and the output variables to carry.
pub(crate) struct Bust<'a> {
    pub camera: &'a Camera,
    /// Camera-space motion of the grid: per key (ascending) its time and
    /// every vertex's position then. Empty when it does not move.
    pub motion: &'a [(f32, Vec<Vec3>)],
    /// `Shutter`: positions are taken at `open` when it does not open.
    pub shutter: (f32, f32),
    pub lens: Option<Lens>,
    pub aovs: &'a [Aov],
    pub aov_floats: usize,
    /// `zthreshold` is black: fully transparent micropolygons still count
    /// for depth.
    pub keep_transparent: bool,
    /// Trim curves cutting the grid, in its u, v.
    pub trim: Option<&'a Arc<TrimRegion>>,
    /// Level of detail: the samples that show the grid, when not all.
    pub dissolve: Option<Dissolve>,
    /// The primitive solid the grid bounds, if it is a surface of
    /// constructive solid geometry.
    pub solid: Option<u32>,
}

impl ShadedGrid {
    /// Busts a shaded grid of `nu × nv` micropolygons; `away` marks the
    /// vertices whose micropolygon faces away from a one-sided primitive's
    /// camera. `None` when none of them can be seen.
    pub(crate) fn bust(
        grid: &Grid,
        shading: &ShadingContext,
        b: &Bust,
        attributes: &Attributes,
        away: Option<&[bool]>,
        key: u32,
    ) -> Option<ShadedGrid> {
        let camera = b.camera;
        let (nu, nv) = (grid.nu - 1, grid.nv - 1);
        let n = grid.len();
        let mut valid = vec![true; n];
        let project = |p: Vec3| match camera.project(p) {
            Some((x, y)) if p.z.is_finite() => Some([x, y, p.z]),
            _ => None,
        };
        let positions = |at: &dyn Fn(usize) -> Vec3, valid: &mut [bool]| -> Vec<[f32; 3]> {
            (0..n)
                .map(|k| {
                    project(at(k)).unwrap_or_else(|| {
                        valid[k] = false;
                        [f32::NAN; 3]
                    })
                })
                .collect()
        };
        let (open, close) = b.shutter;
        let mut motion = None;
        let pos = if b.motion.is_empty() {
            positions(&|k| grid.get3(Global::P, k), &mut valid)
        } else if close > open {
            let keys: Vec<Vec<[f32; 3]>> =
                b.motion.iter().map(|(_, p)| positions(&|k| p[k], &mut valid)).collect();
            let first = keys[0].clone();
            motion = Some(Motion { times: b.motion.iter().map(|(t, _)| *t).collect(), pos: keys });
            first
        } else {
            // The shutter does not open: the points where they are then.
            let times: Vec<f32> = b.motion.iter().map(|(t, _)| *t).collect();
            let (a, c, f) = bracket(&times, open);
            let (pa, pc) = (&b.motion[a].1, &b.motion[c].1);
            positions(&|k| pa[k] + (pc[k] - pa[k]) * f, &mut valid)
        };
        let ci = triples(grid.plane(Global::Ci));
        let oi_plane = grid.plane(Global::Oi);
        let oi = if oi_plane.iter().all(|&o| o == 1.0) { vec![] } else { triples(oi_plane) };
        let opaque = oi.is_empty();
        let smooth = attributes.shading_interpolation == ShadingInterpolation::Smooth;
        let (near, far) = (camera.near, camera.far);
        let mut skip = Vec::with_capacity(nu * nv);
        let uv = |k: usize| [grid.get1(Global::u, k), grid.get1(Global::v, k)];
        let trimmed = |v00: usize| {
            let corners = [v00, v00 + 1, v00 + nu + 1, v00 + nu + 2];
            b.trim.map(|t| t.classify(&corners.map(uv)))
        };
        let mut partial: Option<Vec<bool>> = None;
        let mut bound = [f32::INFINITY, f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY];
        let mut zmin = f32::INFINITY;
        let key_positions: Vec<&Vec<[f32; 3]>> = match &motion {
            Some(m) => m.pos.iter().collect(),
            None => vec![&pos],
        };
        for j in 0..nv {
            for i in 0..nu {
                let v00 = j * (nu + 1) + i;
                let corners = [v00, v00 + 1, v00 + nu + 1, v00 + nu + 2];
                let transparent = |k: usize| !opaque && oi[k] == [0.0; 3] && !b.keep_transparent;
                let dead = !corners.iter().all(|&k| valid[k])
                    || corners.iter().all(|&k| pos[k][2] < near)
                    || corners.iter().all(|&k| pos[k][2] > far)
                    || if smooth { corners.iter().all(|&k| transparent(k)) } else { transparent(v00) }
                    || away.is_some_and(|a| a[v00]);
                let cut = if dead { None } else { trimmed(v00) };
                let dead = dead || cut == Some(Trimmed::Removed);
                if cut == Some(Trimmed::Partial) {
                    partial.get_or_insert_with(|| vec![false; nu * nv])[j * nu + i] = true;
                }
                skip.push(dead);
                if !dead {
                    for k in corners {
                        // Over the shutter a vertex stays within the box of
                        // its keys and its depth between theirs; the hider
                        // spreads it over its own depth's circle of
                        // confusion, at most the widest of its keys'. So the
                        // grid is bound by each vertex's circle, not by the
                        // widest circle of any depth in the grid.
                        let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
                        let mut coc = [0.0f32; 2];
                        for p in &key_positions {
                            let [x, y, z] = p[k];
                            lo = [lo[0].min(x), lo[1].min(y)];
                            hi = [hi[0].max(x), hi[1].max(y)];
                            if let Some(lens) = &b.lens {
                                let [rx, ry] = lens.coc_range(z, z);
                                coc = [coc[0].max(rx), coc[1].max(ry)];
                            }
                            zmin = zmin.min(z);
                        }
                        bound = [
                            bound[0].min(lo[0] - coc[0]),
                            bound[1].min(lo[1] - coc[1]),
                            bound[2].max(hi[0] + coc[0]),
                            bound[3].max(hi[1] + coc[1]),
                        ];
                    }
                }
            }
        }
        if bound[0] > bound[2] {
            return None;
        }
        let mut aov = vec![];
        if b.aov_floats > 0 {
            aov.resize(n * b.aov_floats, 0.0);
            for a in b.aovs {
                let plane = match a.source {
                    AovSource::Global(g) => Some(grid.plane(g)),
                    AovSource::Output(i) => shading.kept_output(i),
                };
                let Some(plane) = plane else { continue };
                for c in 0..a.components {
                    for k in 0..n {
                        aov[k * b.aov_floats + a.offset + c] = plane[c * n + k];
                    }
                }
            }
        }
        Some(ShadedGrid {
            nu,
            nv,
            pos,
            ci,
            oi,
            aov,
            skip,
            matte: attributes.matte,
            dissolve: b.dissolve,
            smooth,
            bound,
            zmin,
            key,
            motion,
            solid: b.solid,
            trim: partial.map(|partial| GridTrim {
                region: Arc::clone(b.trim.expect("partial micropolygons come from trim curves")),
                uv: (0..n).map(uv).collect(),
                partial,
            }),
        })
    }

    /// Oi at vertex `k`.
    #[inline]
    pub(crate) fn oi_at(&self, k: usize) -> [f32; 3] {
        if self.oi.is_empty() {
            [1.0; 3]
        } else {
            self.oi[k]
        }
    }

    pub(crate) fn micropolygons(&self) -> usize {
        self.nu * self.nv
    }
}

/// Which vertices of a one-sided grid belong to micropolygons that face
/// away from the eye (reyes.md §5.1 step 6): (σ·Ng)·I ≥ 0 with I = P under
/// perspective and (0, 0, Pz) under an orthographic camera, where σ is the
/// sign of N·Ng when the primitive supplied its own normals (honouring
/// normals flipped on purpose) and 1 otherwise. `None` when every
/// micropolygon faces away.
pub(crate) fn facing_away(grid: &Grid, orthographic: bool, user_normals: bool) -> Option<Vec<bool>> {
    let n = grid.len();
    let away: Vec<bool> = (0..n)
        .map(|k| {
            let mut ng = grid.get3(Global::Ng, k);
            if user_normals && grid.get3(Global::N, k).dot(ng) < 0.0 {
                ng = -ng;
            }
            let p = grid.get3(Global::P, k);
            let facing = if orthographic { ng.z * p.z } else { ng.dot(p) };
            facing >= 0.0
        })
        .collect();
    let (nu, nv) = (grid.nu - 1, grid.nv - 1);
    let all_away = (0..nv).all(|j| (0..nu).all(|i| away[j * (nu + 1) + i]));
    (!all_away).then_some(away)
}

/// A planar 3-component global as one triple per point.
fn triples(plane: &[f32]) -> Vec<[f32; 3]> {
    let n = plane.len() / 3;
    (0..n).map(|k| [plane[k], plane[n + k], plane[2 * n + k]]).collect()
}
