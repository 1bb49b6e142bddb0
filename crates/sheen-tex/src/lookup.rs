//! Filtered lookups (reyes.md §6, §11).
//!
//! A region of texture space is a [`Footprint`]: its centre and the
//! covariance of the region (for a parallelogram with edges a and b,
//! (a·aᵀ + b·bᵀ)/12, which is also what its four corners give, in any
//! order). `width` scales it, `blur` widens it (variances add, as they do
//! when box filters are convolved), and it becomes a rectangle of the
//! same spread: sides L = √(12·λ) along the eigenvectors.
//!
//! Texture and environment lookups place probes evenly along the long side
//! (one per short side's length, at most `samples`, 8 by default, beyond
//! which the short side is widened to keep the probes that far apart) and read each probe bilinearly from the mip level
//! whose texels are as wide as the short side, blending the two nearest
//! levels (`lerp`, on by default). A region no larger than a texel reads
//! level 0 bilinearly, so texel centres give texels exactly. Shadow lookups
//! compare the point's depth with `samples` stratified, jittered depths of
//! the region (percentage-closer filtering).

use crate::cache::{add, texel_index, Sampler};
use crate::file::TileData;
use crate::{TextureKind, Wrap};
use sheen_math::{Matrix, Vec3};

/// The weighting of the probes along a region.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    Box,
    Gaussian,
}

impl Filter {
    /// RenderMan's names; "disk" and "radial-bspline" (PRMan) are taken as
    /// gaussian, their nearest shape here.
    pub fn parse(name: &str) -> Option<Filter> {
        match name {
            "box" => Some(Filter::Box),
            "gaussian" | "disk" | "radial-bspline" => Some(Filter::Gaussian),
            _ => None,
        }
    }
}

/// The optional parameters of one lookup (rsl.md §12.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LookupOptions {
    /// Added to the region's extent, in texture coordinates.
    pub sblur: f32,
    pub tblur: f32,
    /// Multiply the region's extent (0: point sampling).
    pub swidth: f32,
    pub twidth: f32,
    pub filter: Filter,
    /// For channels the texture does not have.
    pub fill: f32,
    /// Most probes (texture, environment; 0 takes 8) or depth samples
    /// (shadow; 0 takes 16).
    pub samples: f32,
    /// Blend the two nearest mip levels.
    pub lerp: bool,
    /// Depth offset for shadows (`"bias"`, `"bias0"`); `None` takes the
    /// cache's default.
    pub bias: Option<f32>,
    /// With it, each depth sample's offset lies between `bias` and this
    /// (`"bias1"`; `bias` alone is 0 then).
    pub bias1: Option<f32>,
}

impl Default for LookupOptions {
    fn default() -> LookupOptions {
        LookupOptions {
            sblur: 0.0,
            tblur: 0.0,
            swidth: 1.0,
            twidth: 1.0,
            filter: Filter::Box,
            fill: 0.0,
            samples: 0.0,
            lerp: true,
            bias: None,
            bias1: None,
        }
    }
}

impl LookupOptions {
    fn samples(&self) -> usize {
        if self.samples >= 1.0 {
            self.samples.min(256.0) as usize
        } else {
            16
        }
    }

    /// Most probes along a texture or environment region: "samples", 8
    /// by default. On the floor test 8 probes filter as well as 16 (the
    /// short side widens to a sixteenth of the long one instead of an
    /// eighth only beyond 8:1, where the region is grey anyway) at half
    /// the cost (docs/texture-filtering.md).
    fn probes(&self) -> usize {
        if self.samples >= 1.0 {
            self.samples.min(256.0) as usize
        } else {
            8
        }
    }
}

/// A region of texture space: its centre and its covariance (s·s, s·t, t·t).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    pub s: f32,
    pub t: f32,
    pub ss: f32,
    pub st: f32,
    pub tt: f32,
}

impl Footprint {
    /// A single point.
    pub fn point(s: f32, t: f32) -> Footprint {
        Footprint { s, t, ss: 0.0, st: 0.0, tt: 0.0 }
    }

    /// The parallelogram with one corner at `corner` and edges `a`, `b`
    /// (a micropolygon: the point and its steps along u and v).
    pub fn parallelogram(corner: (f32, f32), a: (f32, f32), b: (f32, f32)) -> Footprint {
        Footprint::centred((corner.0 + 0.5 * (a.0 + b.0), corner.1 + 0.5 * (a.1 + b.1)), a, b)
    }

    /// The parallelogram centred on `centre` with edges `a`, `b` (a
    /// shading point and its steps along u and v: the micropolygon it is
    /// the centre of).
    pub fn centred(centre: (f32, f32), a: (f32, f32), b: (f32, f32)) -> Footprint {
        Footprint {
            s: centre.0,
            t: centre.1,
            ss: (a.0 * a.0 + b.0 * b.0) / 12.0,
            st: (a.0 * a.1 + b.0 * b.1) / 12.0,
            tt: (a.1 * a.1 + b.1 * b.1) / 12.0,
        }
    }

    /// The quadrilateral with these corners (in any order).
    pub fn quad(c: [(f32, f32); 4]) -> Footprint {
        let s = 0.25 * (c[0].0 + c[1].0 + c[2].0 + c[3].0);
        let t = 0.25 * (c[0].1 + c[1].1 + c[2].1 + c[3].1);
        let (mut ss, mut st, mut tt) = (0.0, 0.0, 0.0);
        for (cs, ct) in c {
            let (ds, dt) = (cs - s, ct - t);
            ss += ds * ds;
            st += ds * dt;
            tt += dt * dt;
        }
        // The corners' own covariance is 3× the region's.
        Footprint { s, t, ss: ss / 12.0, st: st / 12.0, tt: tt / 12.0 }
    }

    fn is_finite(&self) -> bool {
        [self.s, self.t, self.ss, self.st, self.tt].iter().all(|v| v.is_finite())
    }
}

/// The rectangle of a region in texels of a w×h level: its long and short
/// sides and the long side's direction.
#[derive(Clone, Copy, Debug)]
struct Axes {
    major: f32,
    minor: f32,
    dir: (f32, f32),
}

fn axes(fp: &Footprint, o: &LookupOptions, w: f32, h: f32) -> Axes {
    let (sw, tw) = (o.swidth.max(0.0), o.twidth.max(0.0));
    let xx = (fp.ss * sw * sw + o.sblur * o.sblur / 12.0) * w * w;
    let xy = fp.st * sw * tw * w * h;
    let yy = (fp.tt * tw * tw + o.tblur * o.tblur / 12.0) * h * h;
    if !(xx.is_finite() && xy.is_finite() && yy.is_finite()) {
        return Axes { major: 0.0, minor: 0.0, dir: (1.0, 0.0) };
    }
    let mid = 0.5 * (xx + yy);
    let d = (0.25 * (xx - yy) * (xx - yy) + xy * xy).sqrt();
    let (l1, l2) = (mid + d, (mid - d).max(0.0));
    let dir = if xy.abs() > 1e-12 * (xx + yy) {
        let (x, y) = (l1 - yy, xy);
        let n = (x * x + y * y).sqrt();
        (x / n, y / n)
    } else if xx >= yy {
        (1.0, 0.0)
    } else {
        (0.0, 1.0)
    };
    Axes { major: (12.0 * l1).sqrt(), minor: (12.0 * l2).sqrt(), dir }
}

impl Sampler<'_> {
    /// A filtered 2-D lookup: channels `first..first + out.len()` (the
    /// fill value where the texture has none).
    pub fn texture(&mut self, fp: &Footprint, o: &LookupOptions, first: usize, out: &mut [f32]) {
        self.filtered(0, fp, o, first, out);
    }

    /// An environment lookup over the directions `dirs` bounding the
    /// region (all four equal for a single direction).
    pub fn environment(&mut self, dirs: &[Vec3; 4], o: &LookupOptions, first: usize, out: &mut [f32]) {
        let centre = dirs[0] + dirs[1] + dirs[2] + dirs[3];
        let tex = self.texture;
        let meta = &tex.meta;
        if !(centre.length_squared() > 0.0 && centre.is_finite()) {
            out.fill(o.fill);
            return;
        }
        if meta.kind == TextureKind::CubeFace && meta.faces == 6 {
            let face = cube_face(centre);
            let corners = dirs.map(|d| cube_st(face, d, meta.fov_cot));
            self.filtered(face as u32, &Footprint::quad(corners), o, first, out);
        } else {
            let (cs, _) = latlong_st(centre);
            let corners = dirs.map(|d| {
                let (s, t) = latlong_st(d);
                // Unwrapped next to the centre across the seam at s = 0.
                (s + (cs - s).round(), t)
            });
            let mut fp = Footprint::quad(corners);
            // Near a pole a small region spans every longitude: at most
            // the whole circle.
            fp.ss = fp.ss.min(1.0 / 12.0);
            self.filtered(0, &fp, o, first, out);
        }
    }

    /// The fraction of the region bounded by the world-space points
    /// `corners` that is in shadow (0 lit, 1 shadowed); `seed` decorrelates
    /// the jitter of different points. 0 for a texture that is not a depth
    /// map with its camera.
    pub fn shadow(&mut self, corners: &[Vec3; 4], o: &LookupOptions, seed: u32) -> f32 {
        let tex = self.texture;
        let meta = &tex.meta;
        let (Some(to_ndc), Some(to_camera)) = (meta.world_to_ndc, meta.world_to_camera) else {
            return 0.0;
        };
        let mut st = [(0.0, 0.0); 4];
        let mut depth = 0.0;
        for (k, p) in corners.iter().enumerate() {
            let Some(ndc) = project(&to_ndc, *p) else {
                return 0.0;
            };
            st[k] = ndc;
            depth += 0.25 * to_camera.transform_point(*p).z;
        }
        let fp = Footprint::quad(st);
        if !fp.is_finite() || !depth.is_finite() {
            return 0.0;
        }
        let (w, h) = meta.levels[0];
        let a = axes(&fp, o, w as f32, h as f32);
        // A bias range (PRMan 3's and Aqsis's bias0 and bias1) gives each
        // depth sample its own offset within it.
        let (low, high) = if o.bias.is_some() || o.bias1.is_some() {
            let low = o.bias.unwrap_or(0.0);
            (low, o.bias1.unwrap_or(low))
        } else {
            let c = self.cache.options();
            (c.shadow_bias, c.shadow_bias1.unwrap_or(c.shadow_bias))
        };
        let (cx, cy) = (fp.s * w as f32, fp.t * h as f32);
        let n = if a.major < 1e-3 { 1 } else { o.samples() };
        let nx = (n as f32).sqrt().ceil() as usize;
        let ny = n.div_ceil(nx);
        let mut shadowed = 0usize;
        let mut z = [0.0f32];
        for k in 0..n {
            let (i, j) = (k % nx, k / nx);
            let (r1, r2) = jitter(seed, k as u32);
            let u = a.major * ((i as f32 + r1) / nx as f32 - 0.5);
            let v = a.minor * ((j as f32 + r2) / ny as f32 - 0.5);
            let x = cx + u * a.dir.0 - v * a.dir.1;
            let y = cy + u * a.dir.1 + v * a.dir.0;
            // Beyond the map nothing is known to cast a shadow.
            if !(x >= 0.0 && y >= 0.0 && x < w as f32 && y < h as f32) {
                continue;
            }
            z[0] = 0.0;
            self.add_texel(0, 0, x as u32, y as u32, 1.0, 0, &mut z);
            let bias =
                if high == low { low } else { low + (high - low) * jitter(seed ^ 0x5BD1_E995, k as u32).0 };
            if depth > z[0] / meta.sample.scale() + bias {
                shadowed += 1;
            }
        }
        shadowed as f32 / n as f32
    }

    fn filtered(&mut self, face: u32, fp: &Footprint, o: &LookupOptions, first: usize, out: &mut [f32]) {
        let tex = self.texture;
        let meta = &tex.meta;
        let channels = meta.channels;
        if !fp.is_finite() {
            out.fill(o.fill);
            return;
        }
        let (w0, h0) = meta.levels[0];
        let a = axes(fp, o, w0 as f32, h0 as f32);
        let most = o.probes();
        let minor = a.minor.max(a.major / most as f32);
        let probes = ((a.major / minor.max(1.0)).ceil() as usize).clamp(1, most);
        let level = minor.max(1.0).log2();
        out.fill(0.0);
        let mut total = 0.0;
        for k in 0..probes {
            let u = (k as f32 + 0.5) / probes as f32 - 0.5;
            // Gaussian: probes over ±2σ of a gaussian as spread as the box.
            let (offset, weight) = match o.filter {
                Filter::Box => (u * a.major, 1.0),
                Filter::Gaussian => (u * a.major * (4.0 / 12f32.sqrt()), (-8.0 * u * u).exp()),
            };
            let s = fp.s + offset * a.dir.0 / w0 as f32;
            let t = fp.t + offset * a.dir.1 / h0 as f32;
            self.trilinear(face, s, t, level, o.lerp, weight, first, out);
            total += weight;
        }
        // Texels were summed in their stored units (0..255 for 8 bits):
        // one division makes a texel read alone exactly its value.
        let norm = total * meta.sample.scale();
        for v in out.iter_mut() {
            *v /= norm;
        }
        fill_missing(out, first, channels, o.fill);
    }

    #[allow(clippy::too_many_arguments)]
    fn trilinear(
        &mut self,
        face: u32,
        s: f32,
        t: f32,
        level: f32,
        lerp: bool,
        weight: f32,
        first: usize,
        acc: &mut [f32],
    ) {
        let last = self.texture.meta.levels.len() - 1;
        if !lerp {
            let l = (level.round() as usize).min(last);
            self.bilinear(face, l, s, t, weight, first, acc);
            return;
        }
        // level ≥ 0: truncation is the floor.
        let l0 = (level as usize).min(last);
        let f = level - level as usize as f32;
        if l0 == last || f < 1e-4 {
            self.bilinear(face, l0, s, t, weight, first, acc);
        } else {
            self.bilinear(face, l0, s, t, weight * (1.0 - f), first, acc);
            self.bilinear(face, l0 + 1, s, t, weight * f, first, acc);
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn bilinear(
        &mut self,
        face: u32,
        level: usize,
        s: f32,
        t: f32,
        weight: f32,
        first: usize,
        acc: &mut [f32],
    ) {
        let tex = self.texture;
        let meta = &tex.meta;
        let (w, h) = meta.levels[level];
        let [ws, wt] = meta.wrap;
        let (Some(s), Some(t)) = (reduce(s, ws), reduce(t, wt)) else { return };
        let (x0, fx) = snap(s * w as f32 - 0.5);
        let (y0, fy) = snap(t * h as f32 - 0.5);
        // The two columns and rows (the second only when it has weight).
        let xs = [(ws.index(x0, w), 1.0 - fx), (if fx > 0.0 { ws.index(x0 + 1, w) } else { None }, fx)];
        let ys = [(wt.index(y0, h), 1.0 - fy), (if fy > 0.0 { wt.index(y0 + 1, h) } else { None }, fy)];
        let (log2, c) = (meta.tile_log2, meta.channels);
        // The common case: all four texels inside the level and in one
        // tile: one memo search, one match on the stored type.
        let mask = (1i32 << log2) - 1;
        if x0 >= 0
            && y0 >= 0
            && x0 + 1 < w as i32
            && y0 + 1 < h as i32
            && x0 & mask != mask
            && y0 & mask != mask
        {
            let (x, y) = (x0 as u32, y0 as u32);
            let (tx, ty) = (x >> log2, y >> log2);
            let slot = self.slot(self.key(face, level, tx, ty), face, level, tx, ty);
            let base = texel_index(log2, x, y, c);
            let row = (1usize << log2) * c;
            let weights = [(1.0 - fx) * (1.0 - fy), fx * (1.0 - fy), (1.0 - fx) * fy, fx * fy];
            add_quad(
                self.tile_in(slot),
                [base, base + c, base + row, base + row + c],
                weights,
                weight,
                c,
                first,
                acc,
            );
            return;
        }
        let mut last = (u64::MAX, 0);
        for (y, wy) in ys {
            let Some(y) = y else { continue };
            for (x, wx) in xs {
                let Some(x) = x else { continue };
                let (tx, ty) = (x >> log2, y >> log2);
                let key = self.key(face, level, tx, ty);
                // The four texels usually share a tile: one memo search.
                let slot = if key == last.0 { last.1 } else { self.slot(key, face, level, tx, ty) };
                last = (key, slot);
                add(self.tile_in(slot), texel_index(log2, x, y, c), c, weight * wx * wy, first, acc);
            }
        }
    }
}

/// `acc[k] += weight × Σ wᵢ × channel first + k` of the four texels at
/// `at` (in stored units), for the channels the texture has.
#[inline(always)]
fn add_quad(
    tile: &TileData,
    at: [usize; 4],
    w: [f32; 4],
    weight: f32,
    channels: usize,
    first: usize,
    acc: &mut [f32],
) {
    let n = acc.len().min(channels.saturating_sub(first));
    let w = w.map(|x| x * weight);
    macro_rules! sum {
        ($v:expr) => {
            for (k, a) in acc[..n].iter_mut().enumerate() {
                let j = first + k;
                *a += w[0] * $v[at[0] + j] as f32
                    + w[1] * $v[at[1] + j] as f32
                    + w[2] * $v[at[2] + j] as f32
                    + w[3] * $v[at[3] + j] as f32;
            }
        };
    }
    match tile {
        TileData::U8(v) => sum!(v),
        TileData::U16(v) => sum!(v),
        TileData::F32(v) => sum!(v),
    }
}

/// A texel position split into its texel and the fraction beyond it; a
/// position within 1/10000 of a texel centre is that centre (s·w does not
/// always round back to the centre exactly).
#[inline]
fn snap(x: f32) -> (i32, f32) {
    let i = floor(x);
    let f = x - i as f32;
    if f < 1e-4 {
        (i, 0.0)
    } else if f > 1.0 - 1e-4 {
        (i + 1, 0.0)
    } else {
        (i, f)
    }
}

/// ⌊x⌋ for |x| < 2³¹, without a call into libm.
#[inline(always)]
fn floor(x: f32) -> i32 {
    let i = x as i32;
    if i as f32 > x {
        i - 1
    } else {
        i
    }
}

/// A coordinate brought near [0, 1) so that texel indices stay small:
/// `None` where only black can lie.
#[inline]
fn reduce(s: f32, wrap: Wrap) -> Option<f32> {
    match wrap {
        Wrap::Periodic if s.abs() < 1e9 => Some(s - floor(s) as f32),
        Wrap::Periodic => Some(s - s.floor()),
        Wrap::Clamp => Some(s.clamp(-1.0, 2.0)),
        Wrap::Black => (-1.0..2.0).contains(&s).then_some(s),
    }
}

/// Channels beyond the texture's get the fill value.
fn fill_missing(out: &mut [f32], first: usize, channels: usize, fill: f32) {
    for v in out.iter_mut().skip(channels.saturating_sub(first)) {
        *v = fill;
    }
}

/// (s, t) of a direction in a latitude-longitude map (rib.md §11.2):
/// s = ½ + atan2(y, x)/2π, t = acos(z/|d|)/π, +z at the top row.
pub fn latlong_st(d: Vec3) -> (f32, f32) {
    let len = d.length();
    let s = 0.5 + d.y.atan2(d.x) / (2.0 * std::f32::consts::PI);
    let t = (d.z / len).clamp(-1.0, 1.0).acos() / std::f32::consts::PI;
    (s, t)
}

/// The cube faces' viewing directions, up and right vectors, in the order
/// +x −x +y −y +z −z: what a camera at the origin sees looking along each
/// axis with RenderMan's left-handed camera (x right, y up).
const CUBE: [(Vec3, Vec3, Vec3); 6] = [
    (Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 0.0, -1.0)),
    (Vec3::new(-1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 0.0, 1.0)),
    (Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 0.0, -1.0), Vec3::new(1.0, 0.0, 0.0)),
    (Vec3::new(0.0, -1.0, 0.0), Vec3::new(0.0, 0.0, 1.0), Vec3::new(1.0, 0.0, 0.0)),
    (Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 1.0, 0.0), Vec3::new(1.0, 0.0, 0.0)),
    (Vec3::new(0.0, 0.0, -1.0), Vec3::new(0.0, 1.0, 0.0), Vec3::new(-1.0, 0.0, 0.0)),
];

/// The camera that renders cube face `face` (+x −x +y −y +z −z): world →
/// camera for a camera at the origin.
pub fn cube_face_camera(face: usize) -> Matrix {
    let (f, u, r) = CUBE[face];
    // Rows of the inverse rotation: camera x = r, y = u, z = f; for row
    // vectors p_cam = p · [r u f] (columns).
    Matrix { m: [[r.x, u.x, f.x, 0.0], [r.y, u.y, f.y, 0.0], [r.z, u.z, f.z, 0.0], [0.0, 0.0, 0.0, 1.0]] }
}

fn cube_face(d: Vec3) -> usize {
    let (ax, ay, az) = (d.x.abs(), d.y.abs(), d.z.abs());
    if ax >= ay && ax >= az {
        if d.x >= 0.0 {
            0
        } else {
            1
        }
    } else if ay >= az {
        if d.y >= 0.0 {
            2
        } else {
            3
        }
    } else if d.z >= 0.0 {
        4
    } else {
        5
    }
}

/// (s, t) of a direction on a cube face rendered with cot(fov/2) = `cot`.
fn cube_st(face: usize, d: Vec3, cot: f32) -> (f32, f32) {
    let (f, u, r) = CUBE[face];
    let z = d.dot(f).max(1e-6 * d.length());
    let x = d.dot(r) / z * cot;
    let y = d.dot(u) / z * cot;
    (0.5 * (1.0 + x), 0.5 * (1.0 - y))
}

/// A point's (x, y) in NDC, `None` behind the camera.
fn project(m: &Matrix, p: Vec3) -> Option<(f32, f32)> {
    let m = &m.m;
    let x = p.x * m[0][0] + p.y * m[1][0] + p.z * m[2][0] + m[3][0];
    let y = p.x * m[0][1] + p.y * m[1][1] + p.z * m[2][1] + m[3][1];
    let w = p.x * m[0][3] + p.y * m[1][3] + p.z * m[2][3] + m[3][3];
    (w > 0.0).then(|| (x / w, y / w))
}

/// Two numbers in [0, 1) from a seed and a sample number.
fn jitter(seed: u32, k: u32) -> (f32, f32) {
    let mut h = seed ^ k.wrapping_mul(0x9E37_79B9);
    let mut next = || {
        h ^= h >> 16;
        h = h.wrapping_mul(0x7FEB_352D);
        h ^= h >> 15;
        h = h.wrapping_mul(0x846C_A68B);
        h ^= h >> 16;
        (h >> 8) as f32 / (1u32 << 24) as f32
    };
    (next(), next())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_parallelogram_and_its_corners_give_the_same_footprint() {
        let a = (0.3, 0.1);
        let b = (-0.05, 0.2);
        let p = Footprint::parallelogram((1.0, 2.0), a, b);
        let corners = [(1.0, 2.0), (1.3, 2.1), (1.25, 2.3), (0.95, 2.2)];
        let q = Footprint::quad(corners);
        for (x, y) in [(p.s, q.s), (p.t, q.t), (p.ss, q.ss), (p.st, q.st), (p.tt, q.tt)] {
            assert!((x - y).abs() < 1e-6, "{p:?} vs {q:?}");
        }
    }

    #[test]
    fn an_axis_aligned_rectangle_keeps_its_sides() {
        let fp = Footprint::parallelogram((0.0, 0.0), (8.0, 0.0), (0.0, 2.0));
        let a = axes(&fp, &LookupOptions::default(), 1.0, 1.0);
        assert!((a.major - 8.0).abs() < 1e-5 && (a.minor - 2.0).abs() < 1e-5 && a.dir == (1.0, 0.0), "{a:?}");
        // Rotated by 45°, the same sides.
        let r = std::f32::consts::FRAC_1_SQRT_2;
        let fp = Footprint::parallelogram((0.0, 0.0), (8.0 * r, 8.0 * r), (-2.0 * r, 2.0 * r));
        let a = axes(&fp, &LookupOptions::default(), 1.0, 1.0);
        assert!((a.major - 8.0).abs() < 1e-4 && (a.minor - 2.0).abs() < 1e-4, "{a:?}");
        assert!((a.dir.0 - r).abs() < 1e-5 && (a.dir.1 - r).abs() < 1e-5);
    }

    #[test]
    fn the_cube_cameras_look_along_their_axes() {
        for (k, (f, u, r)) in CUBE.iter().enumerate() {
            let m = cube_face_camera(k);
            assert_eq!(m.transform_vector(*f), Vec3::new(0.0, 0.0, 1.0));
            assert_eq!(m.transform_vector(*u), Vec3::new(0.0, 1.0, 0.0));
            assert_eq!(m.transform_vector(*r), Vec3::new(1.0, 0.0, 0.0));
            // Left-handed: right = up × forward.
            assert_eq!(u.cross(*f), *r);
            assert_eq!(cube_face(*f), k);
            assert_eq!(cube_st(k, *f, 1.0), (0.5, 0.5));
        }
    }
}
