//! `texture3d` lookups in a point cloud (rsl2.md §8.3): the four points
//! nearest the lookup, found in a k-d tree, each weighted by how well its
//! normal agrees and how near it is for its size,
//! `max(0, N·Nᵢ) · exp(−1.3 dᵢ²/rᵢ²)`, the weights normalised — the filter
//! Aqsis 1.8 applies, so a cloud baked by either renderer reads back the
//! same. Fewer than four points in the cloud: nothing is found.

use crate::points::{Channel, PointCloud};
use sheen_math::Vec3;

/// Points a lookup filters.
pub const FILTER_POINTS: usize = 4;

/// How sharply the weight falls with distance, in radii squared.
const INVERSE_WIDTH_SQUARED: f32 = 1.3;

/// A balanced k-d tree over a cloud's points: `order` holds point numbers;
/// the node of a range is its middle element, split along `axes[middle]`.
pub struct KdTree {
    order: Vec<u32>,
    axes: Vec<u8>,
}

impl KdTree {
    pub fn new(positions: &[Vec3]) -> KdTree {
        let mut order: Vec<u32> = (0..positions.len() as u32).collect();
        let mut axes = vec![0u8; positions.len()];
        build(positions, &mut order, &mut axes, 0);
        KdTree { order, axes }
    }

    /// The `k` (at most 8) points nearest `p`, nearest first (ties by point
    /// number), with their squared distances; fewer if the cloud has fewer.
    pub fn nearest(&self, positions: &[Vec3], p: Vec3, k: usize, found: &mut Vec<(f32, u32)>) {
        found.clear();
        let k = k.min(8);
        if k == 0 {
            return;
        }
        self.search(positions, p, k, 0, self.order.len(), found);
    }

    fn search(
        &self,
        positions: &[Vec3],
        p: Vec3,
        k: usize,
        lo: usize,
        hi: usize,
        found: &mut Vec<(f32, u32)>,
    ) {
        if lo >= hi {
            return;
        }
        let mid = lo + (hi - lo) / 2;
        let i = self.order[mid];
        let q = positions[i as usize];
        let d2 = (q - p).length_squared();
        let entry = (d2, i);
        if found.len() < k || entry < found[found.len() - 1] {
            let at = found.partition_point(|e| *e < entry);
            found.insert(at, entry);
            found.truncate(k);
        }
        let axis = self.axes[mid] as usize;
        let delta = p[axis] - q[axis];
        let (near, far) = if delta < 0.0 { ((lo, mid), (mid + 1, hi)) } else { ((mid + 1, hi), (lo, mid)) };
        self.search(positions, p, k, near.0, near.1, found);
        if found.len() < k || delta * delta <= found[found.len() - 1].0 {
            self.search(positions, p, k, far.0, far.1, found);
        }
    }
}

fn build(positions: &[Vec3], order: &mut [u32], axes: &mut [u8], depth: u32) {
    if order.len() <= 1 || depth > 64 {
        return;
    }
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(-f32::MAX));
    for &i in order.iter() {
        let p = positions[i as usize];
        (lo, hi) = (lo.min(p), hi.max(p));
    }
    let e = hi - lo;
    let axis = if e.x >= e.y && e.x >= e.z {
        0
    } else if e.y >= e.z {
        1
    } else {
        2
    };
    let mid = order.len() / 2;
    let key = |i: &u32| (positions[*i as usize][axis], *i);
    order.select_nth_unstable_by(mid, |a, b| key(a).0.total_cmp(&key(b).0).then(a.cmp(b)));
    axes[mid] = axis as u8;
    let (left, right) = order.split_at_mut(mid);
    let (laxes, raxes) = axes.split_at_mut(mid);
    build(positions, left, laxes, depth + 1);
    build(positions, &mut right[1..], &mut raxes[1..], depth + 1);
}

/// A cloud ready for `texture3d`.
pub struct Lookup3d<'a> {
    pub cloud: &'a PointCloud,
    pub tree: &'a KdTree,
}

impl Lookup3d<'_> {
    /// Filters `channels` at `p` with normal `n` (both in the cloud's
    /// space) into `out` (their floats one after the other). False when
    /// the cloud has fewer than [`FILTER_POINTS`] points; `out` is then
    /// zero. Where no point's normal agrees, every weight is 0 and so is
    /// the answer.
    pub fn filter(
        &self,
        p: Vec3,
        n: Vec3,
        channels: &[&Channel],
        out: &mut [f32],
        found: &mut Vec<(f32, u32)>,
    ) -> bool {
        out.iter_mut().for_each(|v| *v = 0.0);
        self.tree.nearest(&self.cloud.positions, p, FILTER_POINTS, found);
        if found.len() < FILTER_POINTS {
            return false;
        }
        let mut weights = [0.0f32; FILTER_POINTS];
        let mut total = 0.0;
        for (w, &(d2, i)) in weights.iter_mut().zip(found.iter()) {
            let i = i as usize;
            let r = self.cloud.radii[i];
            let along = n.dot(self.cloud.normals[i]).max(0.0);
            let near = if r > 0.0 {
                (-INVERSE_WIDTH_SQUARED * d2 / (r * r)).exp()
            } else {
                (d2 == 0.0) as u8 as f32
            };
            *w = along * near;
            total += *w;
        }
        if total > 0.0 {
            for w in &mut weights {
                *w /= total;
            }
        } else {
            weights = [0.0; FILTER_POINTS];
        }
        for (&w, &(_, i)) in weights.iter().zip(found.iter()) {
            let mut at = 0;
            for c in channels {
                for &v in self.cloud.value(c, i as usize) {
                    if let Some(o) = out.get_mut(at) {
                        *o += w * v;
                    }
                    at += 1;
                }
            }
        }
        true
    }
}
