//! Point-based occlusion and colour bleeding (rsl2.md §9; Christensen
//! 2008, "Point-Based Approximate Color Bleeding"): a baked cloud's points
//! are discs, gathered into an octree whose every node also holds one
//! aggregate disc standing for all of it (area-weighted position, normal
//! and radiosity; the area summed). To shade a point, the tree is walked
//! near to far: a node whose aggregate subtends less than
//! "maxsolidangle" is drawn as that one disc, else its children (or, at a
//! leaf, its own discs) are. Each disc is drawn into a small cube of
//! directions around the point (the "microbuffer", six faces of
//! "microbufres"² texels) — nearby discs exactly (each texel's direction
//! hits the disc or not), far ones and aggregates as a square of their
//! projected area, partly covering the texels at its edges. A texel's
//! coverage fills up to 1 front to back, taking each disc's radiosity in
//! proportion, so near discs hide far ones. Integrating the texels with
//! the cosine weight of the cone about N then gives each disc's
//! disc-to-point form factor without counting twice what overlaps:
//! occlusion is the weighted covered fraction, colour bleeding the
//! weighted radiosity, divided by the total weight (a point enclosed by
//! an emitter of radiosity 1 receives 1).
//!
//! Unlike Aqsis 1.8, whose exact drawing of near discs never runs (its
//! face loop is empty), discs near the point are drawn, so a point next
//! to a wall is occluded by it.

use crate::points::PointCloud;
use sheen_math::Vec3;
use std::f32::consts::PI;

/// Points at most in a leaf of the octree.
const LEAF: usize = 8;
/// Deepest the octree goes (points closer than its cells share a leaf).
const MAX_DEPTH: u32 = 20;
/// A disc subtending more than this (steradians), or nearer than twice
/// its radius, is drawn exactly; smaller ones are squares a few texels
/// wide at most, where the difference is lost in the texels.
const EXACT_SOLID_ANGLE: f32 = 0.25;
/// Points around a disc's rim that bound where it projects.
const RIM: usize = 16;

/// Which sides of a disc occlude ("hitsides").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sides {
    /// The side its normal points out of (Aqsis's only choice).
    Front,
    Back,
    Both,
}

/// What a point-based call asks for.
#[derive(Clone, Copy, Debug)]
pub struct Gather {
    pub max_solid_angle: f32,
    /// Half-angle of the cone about N (π/2: the hemisphere).
    pub cone_angle: f32,
    pub sides: Sides,
    /// Discs farther than this are ignored.
    pub max_dist: f32,
}

impl Default for Gather {
    fn default() -> Gather {
        Gather { max_solid_angle: 0.03, cone_angle: PI / 2.0, sides: Sides::Front, max_dist: f32::INFINITY }
    }
}

struct Node {
    /// The centre and radius of a sphere bounding the node's discs.
    centre: Vec3,
    bound: f32,
    /// The aggregate disc.
    position: Vec3,
    normal: Vec3,
    radius: f32,
    colour: [f32; 3],
    /// Children `first..first + count` of `nodes` for an inner node;
    /// points `first..first + count` of `order` for a leaf.
    first: u32,
    count: u32,
    leaf: bool,
}

/// A cloud's discs arranged for gathering.
pub struct Octree {
    nodes: Vec<Node>,
    order: Vec<u32>,
    /// Radiosity per point (black without a "_radiosity" colour channel).
    colours: Vec<[f32; 3]>,
}

impl Octree {
    pub fn new(cloud: &PointCloud) -> Octree {
        let colours: Vec<[f32; 3]> = match cloud.channel("_radiosity").filter(|c| c.ty.count() == 3) {
            Some(c) => (0..cloud.len())
                .map(|i| {
                    let v = cloud.value(c, i);
                    [v[0], v[1], v[2]]
                })
                .collect(),
            None => vec![[0.0; 3]; cloud.len()],
        };
        let mut tree = Octree { nodes: vec![], order: (0..cloud.len() as u32).collect(), colours };
        if cloud.is_empty() {
            return tree;
        }
        let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(-f32::MAX));
        for &p in &cloud.positions {
            (lo, hi) = (lo.min(p), hi.max(p));
        }
        tree.nodes.push(placeholder());
        let n = tree.order.len();
        tree.build(cloud, 0, 0, n, lo, hi, 0);
        tree
    }

    #[allow(clippy::too_many_arguments)]
    fn build(
        &mut self,
        cloud: &PointCloud,
        node: usize,
        lo: usize,
        hi: usize,
        blo: Vec3,
        bhi: Vec3,
        depth: u32,
    ) {
        let points = &mut self.order[lo..hi];
        let mid = (blo + bhi) * 0.5;
        if points.len() <= LEAF || depth >= MAX_DEPTH {
            let n = &mut self.nodes[node];
            n.first = lo as u32;
            n.count = (hi - lo) as u32;
            n.leaf = true;
        } else {
            // Sort the points by octant, then make one child per octant
            // that has any.
            let octant = |i: u32| {
                let p = cloud.positions[i as usize];
                (p.x > mid.x) as usize | ((p.y > mid.y) as usize) << 1 | ((p.z > mid.z) as usize) << 2
            };
            points.sort_by_key(|&i| (octant(i), i));
            let mut ranges = vec![];
            let mut start = lo;
            for o in 0..8 {
                let end = start + self.order[start..hi].iter().take_while(|&&i| octant(i) == o).count();
                if end > start {
                    ranges.push((o, start, end));
                }
                start = end;
            }
            let first = self.nodes.len();
            for _ in &ranges {
                self.nodes.push(placeholder());
            }
            self.nodes[node].first = first as u32;
            self.nodes[node].count = ranges.len() as u32;
            self.nodes[node].leaf = false;
            for (k, &(o, a, b)) in ranges.iter().enumerate() {
                let pick = |bit: usize, l: f32, m: f32, h: f32| if o & bit != 0 { (m, h) } else { (l, m) };
                let (x0, x1) = pick(1, blo.x, mid.x, bhi.x);
                let (y0, y1) = pick(2, blo.y, mid.y, bhi.y);
                let (z0, z1) = pick(4, blo.z, mid.z, bhi.z);
                self.build(cloud, first + k, a, b, Vec3::new(x0, y0, z0), Vec3::new(x1, y1, z1), depth + 1);
            }
        }
        self.aggregate(cloud, node);
    }

    /// The node's aggregate disc and bounding sphere, from its points or
    /// its children (already made).
    fn aggregate(&mut self, cloud: &PointCloud, node: usize) {
        let (first, count, leaf) = {
            let n = &self.nodes[node];
            (n.first as usize, n.count as usize, n.leaf)
        };
        let (mut area, mut p, mut nsum, mut col) = (0.0f32, Vec3::ZERO, Vec3::ZERO, [0.0f32; 3]);
        let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(-f32::MAX));
        // Each part: its disc (area, position, normal, colour) and a
        // sphere bounding it.
        let parts: Vec<(f32, Vec3, Vec3, [f32; 3], Vec3, f32)> = if leaf {
            self.order[first..first + count]
                .iter()
                .map(|&i| {
                    let i = i as usize;
                    let r = cloud.radii[i].max(0.0);
                    let pos = cloud.positions[i];
                    (PI * r * r, pos, cloud.normals[i], self.colours[i], pos, r)
                })
                .collect()
        } else {
            self.nodes[first..first + count]
                .iter()
                .map(|c| (PI * c.radius * c.radius, c.position, c.normal, c.colour, c.centre, c.bound))
                .collect()
        };
        for (a, pos, nrm, c, centre, r) in parts {
            area += a;
            p += pos * a;
            nsum += nrm * a;
            for k in 0..3 {
                col[k] += c[k] * a;
            }
            (lo, hi) = (lo.min(centre - Vec3::splat(r)), hi.max(centre + Vec3::splat(r)));
        }
        let n = &mut self.nodes[node];
        n.centre = (lo + hi) * 0.5;
        n.bound = (hi - lo).length() * 0.5;
        if area > 0.0 {
            n.position = p / area;
            n.normal = nsum.normalize();
            n.radius = (area / PI).sqrt();
            n.colour = col.map(|c| c / area);
        } else {
            n.position = n.centre;
        }
    }

    /// Gathers the discs seen from `p` (already moved off its surface by
    /// the bias) about the unit normal `n` into `buf`; returns the
    /// occlusion and the colour received.
    pub fn gather(
        &self,
        cloud: &PointCloud,
        p: Vec3,
        n: Vec3,
        g: &Gather,
        buf: &mut MicroBuffer,
    ) -> (f32, [f32; 3]) {
        buf.clear();
        buf.normal = n;
        buf.base = g.cone_angle.cos();
        if self.nodes.is_empty() {
            return (0.0, [0.0; 3]);
        }
        let cos_cone = g.cone_angle.cos();
        let mut stack: Vec<u32> = std::mem::take(&mut buf.stack);
        stack.clear();
        stack.push(0);
        while let Some(k) = stack.pop() {
            let node = &self.nodes[k as usize];
            let to = node.centre - p;
            let d = to.length();
            if d - node.bound > g.max_dist || outside_cone(to, d, node.bound, n, g.cone_angle) {
                continue;
            }
            let agg = node.position - p;
            let agg_d2 = agg.length_squared();
            let far = d > node.bound && PI * node.radius * node.radius < g.max_solid_angle * agg_d2;
            if far {
                buf.disc(agg, node.normal, node.radius, node.colour, g.sides);
            } else if node.leaf {
                let pts = &self.order[node.first as usize..(node.first + node.count) as usize];
                let mut near: [(f32, u32); LEAF] = [(0.0, 0); LEAF];
                let mut m = 0;
                for &i in pts.iter().take(LEAF) {
                    near[m] = ((cloud.positions[i as usize] - p).length_squared(), i);
                    m += 1;
                }
                near[..m].sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                for &(_, i) in &near[..m] {
                    let i = i as usize;
                    let c = cloud.positions[i] - p;
                    if c.length() <= g.max_dist {
                        buf.disc(c, cloud.normals[i], cloud.radii[i], self.colours[i], g.sides);
                    }
                }
                // A leaf deeper than MAX_DEPTH may hold more than LEAF.
                for &i in pts.iter().skip(LEAF) {
                    let i = i as usize;
                    buf.disc(
                        cloud.positions[i] - p,
                        cloud.normals[i],
                        cloud.radii[i],
                        self.colours[i],
                        g.sides,
                    );
                }
            } else {
                // Children far to near on the stack, so the nearest is drawn first.
                let first = node.first as usize;
                let mut kids: [(f32, u32); 8] = [(0.0, 0); 8];
                let count = node.count as usize;
                for (j, kid) in kids.iter_mut().enumerate().take(count) {
                    let c = &self.nodes[first + j];
                    *kid = ((c.centre - p).length_squared(), (first + j) as u32);
                }
                kids[..count].sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.cmp(&a.1)));
                stack.extend(kids[..count].iter().map(|k| k.1));
            }
        }
        buf.stack = stack;
        buf.integrate(n, cos_cone)
    }
}

fn placeholder() -> Node {
    Node {
        centre: Vec3::ZERO,
        bound: 0.0,
        position: Vec3::ZERO,
        normal: Vec3::ZERO,
        radius: 0.0,
        colour: [0.0; 3],
        first: 0,
        count: 0,
        leaf: true,
    }
}

/// The sphere at `to` (distance `d`) of radius `r` lies wholly outside the
/// cone of half-angle `cone` about `n`.
fn outside_cone(to: Vec3, d: f32, r: f32, n: Vec3, cone: f32) -> bool {
    if d <= r {
        return false;
    }
    // The angle A to the sphere's centre less its angular radius S exceeds
    // the cone: A > S and cos(A − S) < cos(cone).
    let cos_a = (to.dot(n) / d).clamp(-1.0, 1.0);
    let sin_s = r / d;
    let cos_s = (1.0 - sin_s * sin_s).max(0.0).sqrt();
    if cos_a >= cos_s {
        return false;
    }
    let sin_a = (1.0 - cos_a * cos_a).max(0.0).sqrt();
    cos_a * cos_s + sin_a * sin_s < cone.cos()
}

/// The cube of directions a point's discs are drawn into: per face
/// (+x −x +y −y +z −z) `res`² texels, each with its direction, its solid
/// angle, the coverage drawn into it and the colour that came with it.
pub struct MicroBuffer {
    res: usize,
    dirs: Vec<Vec3>,
    solid: Vec<f32>,
    cover: Vec<f32>,
    /// The nearest distance drawn into each texel.
    depth: Vec<f32>,
    colour: Vec<[f32; 3]>,
    stack: Vec<u32>,
    /// The normal and cos(cone angle) of the point being gathered at.
    normal: Vec3,
    base: f32,
}

/// The axes of face f: the one it faces along, its sign, and the two
/// across it (u, v).
fn face_axes(f: usize) -> (usize, f32, usize, usize) {
    let a = f / 2;
    let s = if f.is_multiple_of(2) { 1.0 } else { -1.0 };
    let (b, c) = match a {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    (a, s, b, c)
}

impl MicroBuffer {
    /// A buffer of `res` texels a face side (clamped to 1..=128).
    pub fn new(res: usize) -> MicroBuffer {
        let res = res.clamp(1, 128);
        let mut dirs = Vec::with_capacity(6 * res * res);
        let mut solid = Vec::with_capacity(6 * res * res);
        let step = 2.0 / res as f32;
        for f in 0..6 {
            let (a, s, b, c) = face_axes(f);
            for iv in 0..res {
                for iu in 0..res {
                    let u = -1.0 + (iu as f32 + 0.5) * step;
                    let v = -1.0 + (iv as f32 + 0.5) * step;
                    let mut d = [0.0f32; 3];
                    d[a] = s;
                    d[b] = u;
                    d[c] = v;
                    let q = 1.0 + u * u + v * v;
                    dirs.push(Vec3::from_array(d).normalize());
                    solid.push(step * step / (q * q.sqrt()));
                }
            }
        }
        let n = dirs.len();
        MicroBuffer {
            res,
            dirs,
            solid,
            cover: vec![0.0; n],
            depth: vec![f32::INFINITY; n],
            colour: vec![[0.0; 3]; n],
            stack: vec![],
            normal: Vec3::new(0.0, 0.0, 1.0),
            base: 0.0,
        }
    }

    pub fn res(&self) -> usize {
        self.res
    }

    fn clear(&mut self) {
        self.cover.iter_mut().for_each(|c| *c = 0.0);
        self.depth.iter_mut().for_each(|d| *d = f32::INFINITY);
        self.colour.iter_mut().for_each(|c| *c = [0.0; 3]);
    }

    /// Adds `amount` of texel `k`'s coverage at distance `depth` from a
    /// disc of radius `r`. The walk draws discs only roughly near to far
    /// (node by node), so a texel keeps the nearest depth drawn into it:
    /// a disc clearly in front of that (by more than its radius) goes over
    /// what is there, hiding its share of it; anything else fills the room
    /// left, up to full (neighbouring discs of one surface add up).
    #[inline]
    fn add(&mut self, k: usize, amount: f32, colour: [f32; 3], depth: f32, r: f32) {
        let cover = self.cover[k];
        let c = &mut self.colour[k];
        if cover > 0.0 && depth + r < self.depth[k] {
            let a = amount.min(1.0);
            let keep = 1.0 - a;
            self.cover[k] = a + keep * cover;
            for j in 0..3 {
                c[j] = a * colour[j] + keep * c[j];
            }
            self.depth[k] = depth;
            return;
        }
        let room = 1.0 - cover;
        if room <= 0.0 {
            return;
        }
        let a = amount.min(room);
        self.cover[k] += a;
        for j in 0..3 {
            c[j] += a * colour[j];
        }
        self.depth[k] = self.depth[k].min(depth);
    }

    /// Draws the disc at `c` (relative to the point) with normal `m` and
    /// radius `r`.
    pub fn disc(&mut self, c: Vec3, m: Vec3, r: f32, colour: [f32; 3], sides: Sides) {
        let d2 = c.length_squared();
        if r.is_nan() || r <= 0.0 || d2.is_nan() || d2 <= 0.0 || !c.is_finite() {
            return;
        }
        // Nothing of a disc below the cone's base counts: its highest
        // point above the point's tangent plane (tilted by the cone) is
        // c·N + r·sin(angle between its normal and N).
        let m_n = m.dot(self.normal);
        let highest = c.dot(self.normal) + r * (1.0 - m_n * m_n).max(0.0).sqrt();
        let d = d2.sqrt();
        let lowest_counted =
            if self.base >= 0.0 { self.base * (d - r).max(0.0) } else { self.base * (d + r) };
        if highest <= lowest_counted {
            return;
        }
        // Seen edge-on (within a thousandth of a radian) it covers nothing.
        if m.length_squared() > 0.0 && c.dot(m).abs() < 1e-3 * d {
            return;
        }
        let facing = c.dot(m);
        // A disc without a normal (a volume point) faces every way.
        let has_normal = m.length_squared() > 0.0;
        if has_normal {
            let shown = match sides {
                Sides::Front => facing < 0.0,
                Sides::Back => facing > 0.0,
                Sides::Both => facing != 0.0,
            };
            if !shown {
                return;
            }
        }
        let solid = PI * r * r / d2;
        if has_normal && (solid > EXACT_SOLID_ANGLE || d2 < 4.0 * r * r) {
            self.exact(c, m, r, colour);
        } else {
            self.splat(c, m, r, colour, has_normal);
        }
    }

    /// Each texel whose direction meets the disc is covered.
    fn exact(&mut self, c: Vec3, m: Vec3, r: f32, colour: [f32; 3]) {
        let m = m.normalize();
        let (e1, e2) = {
            let t = if m.x.abs() < 0.9 { Vec3::new(1.0, 0.0, 0.0) } else { Vec3::new(0.0, 1.0, 0.0) };
            let e1 = m.cross(t).normalize();
            (e1, m.cross(e1))
        };
        let cm = c.dot(m);
        let res = self.res;
        let half = res as f32 * 0.5;
        let rim: [Vec3; RIM] = std::array::from_fn(|k| {
            let (sin, cos) = (k as f32 * (2.0 * PI / RIM as f32)).sin_cos();
            c + (e1 * cos + e2 * sin) * r
        });
        for f in 0..6 {
            let (a, s, b, cc) = face_axes(f);
            // The texels the disc's rim projects within (all of the face
            // if part of the disc lies behind its plane).
            let (mut u0, mut u1, mut v0, mut v1) = (f32::MAX, -f32::MAX, f32::MAX, -f32::MAX);
            let (mut ahead, mut behind) = (false, false);
            for q in &rim {
                let depth = s * q[a];
                if depth <= 0.0 {
                    behind = true;
                    continue;
                }
                ahead = true;
                let (u, v) = (q[b] / depth, q[cc] / depth);
                (u0, u1, v0, v1) = (u0.min(u), u1.max(u), v0.min(v), v1.max(v));
            }
            if !ahead && s * c[a] <= 0.0 {
                continue;
            }
            let range = |lo: f32, hi: f32| {
                if behind {
                    (0, res)
                } else {
                    let lo = (((lo + 1.0) * half).floor() as i64 - 1).clamp(0, res as i64) as usize;
                    let hi = (((hi + 1.0) * half).ceil() as i64 + 1).clamp(0, res as i64) as usize;
                    (lo, hi)
                }
            };
            let ((iu0, iu1), (iv0, iv1)) = (range(u0, u1), range(v0, v1));
            for iv in iv0..iv1 {
                for iu in iu0..iu1 {
                    let k = (f * res + iv) * res + iu;
                    let dir = self.dirs[k];
                    let den = dir.dot(m);
                    if den.abs() < 1e-12 {
                        continue;
                    }
                    let t = cm / den;
                    if t > 0.0 && (dir * t - c).length_squared() < r * r {
                        self.add(k, 1.0, colour, t, r);
                    }
                }
            }
        }
    }

    /// A far disc as a square of its projected area on each face it
    /// reaches, partly covering the texels at its edges.
    fn splat(&mut self, c: Vec3, m: Vec3, r: f32, colour: [f32; 3], has_normal: bool) {
        let area = PI * r * r;
        let distance = c.length();
        let tilt = if has_normal { c.dot(m.normalize()).abs() } else { distance };
        let res = self.res;
        let half = res as f32 * 0.5;
        // The square is laid on the face the disc's centre lies in, and on
        // a neighbouring face only where it crosses that face's edge: seen
        // from a face whose plane the centre nearly lies in, the square
        // would blow up to cover all of it.
        let dominant = if c.x.abs() >= c.y.abs() && c.x.abs() >= c.z.abs() {
            0
        } else if c.y.abs() >= c.z.abs() {
            1
        } else {
            2
        };
        let dominant_depth = c[dominant].abs();
        let dominant_w = (area * tilt / (dominant_depth * dominant_depth * dominant_depth)).sqrt() * 0.5;
        for f in 0..6 {
            let (a, s, b, cc) = face_axes(f);
            let depth = s * c[a];
            if depth <= 0.0 {
                continue;
            }
            if a != dominant && s * c[a] / dominant_depth + dominant_w <= 1.0 {
                continue;
            }
            let projected = area * tilt / (depth * depth * depth);
            let w = projected.sqrt() * half * 0.5;
            let (x, y) = ((c[b] / depth + 1.0) * half, (c[cc] / depth + 1.0) * half);
            let (x0, x1, y0, y1) = (x - w, x + w, y - w, y + w);
            if x1 <= 0.0 || y1 <= 0.0 || x0 >= res as f32 || y0 >= res as f32 {
                continue;
            }
            let iu0 = x0.max(0.0) as usize;
            let iu1 = (x1.ceil().max(0.0) as usize).min(res);
            let iv0 = y0.max(0.0) as usize;
            let iv1 = (y1.ceil().max(0.0) as usize).min(res);
            for iv in iv0..iv1 {
                let dv = (y1.min(iv as f32 + 1.0) - y0.max(iv as f32)).max(0.0);
                for iu in iu0..iu1 {
                    let du = (x1.min(iu as f32 + 1.0) - x0.max(iu as f32)).max(0.0);
                    let amount = du * dv;
                    if amount > 0.0 {
                        self.add((f * res + iv) * res + iu, amount, colour, distance, r);
                    }
                }
            }
        }
    }

    /// The covered fraction and the colour received, each weighted by
    /// `cos θ − cos(cone)` and the texels' solid angles, over the weight
    /// of the whole cone.
    fn integrate(&self, n: Vec3, cos_cone: f32) -> (f32, [f32; 3]) {
        let (mut occ, mut col, mut total) = (0.0f32, [0.0f32; 3], 0.0f32);
        for k in 0..self.dirs.len() {
            let w = self.dirs[k].dot(n) - cos_cone;
            if w > 0.0 {
                let w = w * self.solid[k];
                occ += w * self.cover[k];
                for (c, v) in col.iter_mut().zip(self.colour[k]) {
                    *c += w * v;
                }
                total += w;
            }
        }
        if total > 0.0 {
            (occ / total, col.map(|c| c / total))
        } else {
            (0.0, [0.0; 3])
        }
    }
}
