//! Pixel reconstruction: the filters of rib.md §4 and the weighted average
//! of a bucket's samples into its pixels (reyes.md §10.1).

use crate::camera::PixelRect;
use crate::floor;
use crate::hider::samples::{step_taken, SampleRegion, LATTICE};
use sheen_scene::FilterKind;

/// A pixel filter with its total support in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Filter {
    pub kind: FilterKind,
    pub xwidth: f32,
    pub ywidth: f32,
}

impl Filter {
    /// The filter's weight for a sample at offset (x, y) pixels from the
    /// pixel centre: the formula of rib.md §4 inside the support
    /// |x| ≤ xwidth/2, |y| ≤ ywidth/2, and 0 outside it. Not normalised.
    ///
    /// Width conventions where the reference leaves them open: mitchell,
    /// separable-catmull-rom and lanczos stretch their kernel's natural
    /// support [−2, 2] over the filter width (t = 4|x|/width), so that at
    /// width 4 separable-catmull-rom is the 1-D Catmull–Rom spline (half
    /// the radial kernel's scale) and lanczos is Lanczos-2 in pixels;
    /// blackman-harris spans the width with its window.
    pub fn weight(&self, x: f32, y: f32) -> f32 {
        let (hx, hy) = (self.xwidth * 0.5, self.ywidth * 0.5);
        if !(x.abs() <= hx && y.abs() <= hy) {
            return 0.0;
        }
        match self.kind {
            FilterKind::Program(f) => f.weight(x, y, self.xwidth, self.ywidth),
            FilterKind::CatmullRom => catmull_rom((x * x + y * y).sqrt()),
            FilterKind::Disk => {
                let e = (x / hx) * (x / hx) + (y / hy) * (y / hy);
                if e < 1.0 {
                    1.0
                } else {
                    0.0
                }
            }
            FilterKind::Bessel => {
                let e = (x / hx) * (x / hx) + (y / hy) * (y / hy);
                if e >= 1.0 {
                    return 0.0;
                }
                let r = (x * x + y * y).sqrt() as f64;
                let jinc = if r < 1e-6 {
                    std::f64::consts::PI
                } else {
                    2.0 * bessel_j1(std::f64::consts::PI * r) / r
                };
                ((0.5 * std::f64::consts::PI * (e as f64).sqrt()).cos() * jinc) as f32
            }
            _ => self.factor(x, self.xwidth) * self.factor(y, self.ywidth),
        }
    }

    /// One axis of a separable filter, for an offset inside the support.
    #[inline]
    fn factor(&self, d: f32, width: f32) -> f32 {
        let h = width * 0.5;
        match self.kind {
            FilterKind::Box => 1.0,
            FilterKind::Triangle => (h - d.abs()) / h,
            FilterKind::Gaussian => {
                let r = d / width;
                (-8.0 * r * r).exp()
            }
            FilterKind::Sinc => {
                if d.abs() < 0.001 {
                    1.0
                } else {
                    d.sin() / d
                }
            }
            FilterKind::Mitchell => mitchell_netravali(4.0 * d.abs() / width, 1.0 / 3.0, 1.0 / 3.0),
            FilterKind::SeparableCatmullRom => mitchell_netravali(4.0 * d.abs() / width, 0.0, 0.5),
            FilterKind::BlackmanHarris => {
                let phase = 2.0 * std::f32::consts::PI * (d / width + 0.5);
                0.35875 - 0.48829 * phase.cos() + 0.14128 * (2.0 * phase).cos()
                    - 0.01168 * (3.0 * phase).cos()
            }
            FilterKind::Lanczos => {
                let t = 4.0 * d.abs() / width;
                normalised_sinc(t) * normalised_sinc(t * 0.5)
            }
            // Not separable: never asked for one axis.
            FilterKind::CatmullRom | FilterKind::Disk | FilterKind::Bessel | FilterKind::Program(_) => 0.0,
        }
    }

    /// A program's own filter is a function of x and y together, called
    /// for every sample and pixel it reaches.
    fn separable(&self) -> bool {
        !matches!(
            self.kind,
            FilterKind::CatmullRom | FilterKind::Disk | FilterKind::Bessel | FilterKind::Program(_)
        )
    }

    /// Whole pixels the sample region must extend beyond a bucket so that
    /// every sample within half a filter width of a pixel centre is there.
    pub(crate) fn padding(&self) -> (i32, i32) {
        let pad = |w: f32| (w * 0.5 - 0.5).ceil().max(0.0) as i32;
        (pad(self.xwidth), pad(self.ywidth))
    }
}

/// The radial Catmull–Rom kernel of the spec (support radius 2 pixels,
/// independent of the filter width).
fn catmull_rom(r: f32) -> f32 {
    if r >= 2.0 {
        0.0
    } else if r < 1.0 {
        3.0 * r * r * r - 5.0 * r * r + 2.0
    } else {
        -r * r * r + 5.0 * r * r - 8.0 * r + 4.0
    }
}

/// The Mitchell–Netravali cubic with parameters B and C at t = |x| ≥ 0
/// (support [0, 2]).
fn mitchell_netravali(t: f32, b: f32, c: f32) -> f32 {
    let (t2, t3) = (t * t, t * t * t);
    let v = if t < 1.0 {
        (12.0 - 9.0 * b - 6.0 * c) * t3 + (-18.0 + 12.0 * b + 6.0 * c) * t2 + (6.0 - 2.0 * b)
    } else if t < 2.0 {
        (-b - 6.0 * c) * t3 + (6.0 * b + 30.0 * c) * t2 + (-12.0 * b - 48.0 * c) * t + (8.0 * b + 24.0 * c)
    } else {
        0.0
    };
    v / 6.0
}

/// sin(πt)/(πt), 1 at 0.
fn normalised_sinc(t: f32) -> f32 {
    if t.abs() < 1e-4 {
        1.0
    } else {
        let a = std::f32::consts::PI * t;
        a.sin() / a
    }
}

/// The Bessel function of the first kind of order one: its power series
/// below 12 (in double precision, where its terms stay well within range)
/// and the leading asymptotic terms beyond.
fn bessel_j1(z: f64) -> f64 {
    if z.abs() < 12.0 {
        let q = -0.25 * z * z;
        let (mut term, mut sum) = (0.5 * z, 0.5 * z);
        for k in 1..60 {
            term *= q / (k as f64 * (k + 1) as f64);
            sum += term;
            if term.abs() < 1e-17 * sum.abs() {
                break;
            }
        }
        sum
    } else {
        let w = z - 0.75 * std::f64::consts::PI;
        let s = (2.0 / (std::f64::consts::PI * z)).sqrt();
        let (p, q) = (1.0 + 15.0 / (128.0 * z * z), 3.0 / (8.0 * z));
        s * (p * w.cos() - q * w.sin())
    }
}

/// Widest pixel filter, in pixels.
pub(crate) const MAX_WIDTH: f32 = 16.0;
/// Most pixels along one axis that a sample reaches.
const MAX_TAPS: usize = MAX_WIDTH as usize + 2;
/// Entries of a filter table over half the support.
const TABLE_STEPS: usize = 512;

/// One axis of a separable filter tabulated over [0, half width], read
/// with linear interpolation (the exact formula at every entry; between
/// entries within about 1e-5 for the smooth filters, exact for box and
/// triangle).
struct AxisTable {
    scale: f32,
    /// Per entry: the factor there and the step to the next entry.
    entries: Box<[[f32; 2]; TABLE_STEPS + 1]>,
}

impl AxisTable {
    fn new(filter: &Filter, width: f32) -> AxisTable {
        let h = width * 0.5;
        let at = |k: usize| filter.factor(k.min(TABLE_STEPS) as f32 * h / TABLE_STEPS as f32, width);
        let mut entries = Box::new([[0.0; 2]; TABLE_STEPS + 1]);
        for (k, e) in entries.iter_mut().enumerate() {
            *e = [at(k), at(k + 1) - at(k)];
        }
        AxisTable { scale: TABLE_STEPS as f32 / h, entries }
    }

    /// The factor at offset `d`, |d| ≤ half the width.
    #[inline]
    fn get(&self, d: f32) -> f32 {
        let t = d.abs() * self.scale;
        let k = (t as usize).min(TABLE_STEPS);
        let [a, step] = self.entries[k];
        a + step * (t - k as f32)
    }
}

/// Reusable memory for filtering one bucket.
#[derive(Default)]
pub(crate) struct Reconstruction {
    /// Per bucket pixel: Σ w·(r, g, b, a), Σ w·(extra channels), and Σ w.
    sums: Vec<[f32; 4]>,
    extra_sums: Vec<f32>,
    weights: Vec<f32>,
    /// The same over the sample region grown by the filter's reach, for
    /// the lattice tables.
    wide_sums: Vec<[f32; 4]>,
    wide_weights: Vec<f32>,
    /// The lattice tables of the filter and samples a pixel they were
    /// made for.
    lattice: Option<((Filter, i32, i32), LatticeTable, LatticeTable)>,
    /// The same trimmed to the pixels that the positions samples actually
    /// take reach (jittered samples never sit where a wider reach begins),
    /// for [`splat_rows`], with whether the samples were jittered.
    trimmed: Option<((Filter, i32, i32, bool), LatticeTable, LatticeTable)>,
    /// The tables of the filter they were made for.
    tables: Option<(Filter, AxisTable, AxisTable)>,
}

/// A bucket's resolved samples: `rgba[i]` and `extra[i·stride..]` at
/// `region.position(i)`.
pub(crate) struct Samples<'a> {
    pub region: &'a SampleRegion,
    pub rgba: &'a [[f32; 4]],
    pub extra: &'a [f32],
    pub stride: usize,
}

/// The pixels in [lo, hi] (along one axis) whose centres are within `h`
/// of the sample coordinate `v`; empty when first > last.
#[inline]
fn reach(v: f32, h: f32, lo: i32, hi: i32) -> (i32, i32) {
    ((-floor(0.5 + h - v)).max(lo), floor(v - 0.5 + h).min(hi))
}

impl Reconstruction {
    /// Filters the samples into the pixels of `bucket`, row-major into
    /// `out` (and the extra channels into `extra_out`, `stride` a pixel). A
    /// pixel whose weights sum to about zero takes its nearest sample.
    pub(crate) fn run(
        &mut self,
        filter: &Filter,
        bucket: PixelRect,
        samples: &Samples,
        out: &mut Vec<[f32; 4]>,
        extra_out: &mut Vec<f32>,
    ) {
        if self.tables.as_ref().is_none_or(|(f, _, _)| f != filter) {
            self.tables =
                Some((*filter, AxisTable::new(filter, filter.xwidth), AxisTable::new(filter, filter.ywidth)));
        }
        let (region, stride) = (samples.region, samples.stride);
        let (bw, bh) = (bucket.width() as usize, bucket.height() as usize);
        self.sums.clear();
        self.sums.resize(bw * bh, [0.0; 4]);
        self.extra_sums.clear();
        self.extra_sums.resize(bw * bh * stride, 0.0);
        self.weights.clear();
        self.weights.resize(bw * bh, 0.0);
        let (xs, ys) = region.per_pixel();
        if filter.separable()
            && stride == 0
            && self.lattice.as_ref().is_none_or(|(key, _, _)| *key != (*filter, xs, ys))
        {
            let (tx, ty) =
                (LatticeTable::new(filter, filter.xwidth, xs), LatticeTable::new(filter, filter.ywidth, ys));
            self.lattice = Some(((*filter, xs, ys), tx, ty));
        }
        let jitter = region.jittered();
        if filter.separable()
            && stride == 0
            && self.trimmed.as_ref().is_none_or(|(key, _, _)| *key != (*filter, xs, ys, jitter))
        {
            let (tx, ty) = (
                LatticeTable::trimmed(filter, filter.xwidth, xs, jitter),
                LatticeTable::trimmed(filter, filter.ywidth, ys, jitter),
            );
            self.trimmed = Some(((*filter, xs, ys, jitter), tx, ty));
        }
        let taps = match &self.lattice {
            Some((_, tx, ty)) if filter.separable() && stride == 0 && tx.taps == ty.taps => tx.taps,
            _ => 0,
        };
        // The trimmed tables leave out only factors of exactly 0, which add
        // nothing to a sum of finite values (a sum that starts at +0 never
        // becomes −0, so ±0 leaves it as it is); an infinite or NaN sample
        // times 0 is NaN, so such buckets keep every factor.
        let trimmed = match &self.trimmed {
            Some((_, tx, ty)) if taps > 0 && tx.taps == ty.taps && all_finite(samples.rgba) => tx.taps,
            _ => 0,
        };
        match (trimmed, taps) {
            (1, _) => splat_rows::<1, 2>(self, bucket, samples),
            (2, _) => splat_rows::<2, 3>(self, bucket, samples),
            (3, _) => splat_rows::<3, 4>(self, bucket, samples),
            (4, _) => splat_rows::<4, 5>(self, bucket, samples),
            (_, 1) => splat_lattice::<1>(self, bucket, samples),
            (_, 2) => splat_lattice::<2>(self, bucket, samples),
            (_, 3) => splat_lattice::<3>(self, bucket, samples),
            (_, 4) => splat_lattice::<4>(self, bucket, samples),
            _ if filter.separable() => splat::<true>(self, filter, bucket, samples),
            _ => splat::<false>(self, filter, bucket, samples),
        }
        out.clear();
        extra_out.clear();
        for (k, (s, &w)) in self.sums.iter().zip(&self.weights).enumerate() {
            let (px, py) = (bucket.x0 + (k % bw) as i32, bucket.y0 + (k / bw) as i32);
            if w.abs() > 1e-6 {
                let inv = 1.0 / w;
                out.push([s[0] * inv, s[1] * inv, s[2] * inv, s[3] * inv]);
                extra_out.extend(self.extra_sums[k * stride..(k + 1) * stride].iter().map(|e| e * inv));
            } else {
                let nearest = region.nearest(px, py);
                out.push(nearest.map_or([0.0; 4], |i| samples.rgba[i]));
                match nearest {
                    Some(i) => extra_out.extend_from_slice(&samples.extra[i * stride..(i + 1) * stride]),
                    None => extra_out.extend(std::iter::repeat_n(0.0, stride)),
                }
            }
        }
    }
}

/// One axis of a separable filter for samples on the jitter lattice
/// (`LATTICE` steps a stratum): for each position a sample can take within
/// its pixel, the offset of the first pixel whose centre is within half
/// the width, and the exact weights of `taps` pixels from there (0 past
/// the support).
struct LatticeTable {
    taps: usize,
    first: Vec<i32>,
    weights: Vec<f32>,
    /// The largest |offset| of a pixel any sample reaches.
    reach: i32,
    /// Per stratum of a pixel: the least and greatest first pixel of the
    /// positions taken in it.
    strata: Vec<(i32, i32)>,
}

impl LatticeTable {
    fn new(filter: &Filter, width: f32, per_pixel: i32) -> LatticeTable {
        LatticeTable::over(filter, width, per_pixel, |_| true)
    }

    /// The table with only as many taps as the positions samples take
    /// (jittered or not) need: the other positions' entries are cut to
    /// that many and must not be read.
    fn trimmed(filter: &Filter, width: f32, per_pixel: i32, jitter: bool) -> LatticeTable {
        LatticeTable::over(filter, width, per_pixel, |i| step_taken(i % LATTICE, jitter))
    }

    /// The table with taps enough for the positions `taken` accepts (in
    /// lattice steps into the pixel).
    fn over(filter: &Filter, width: f32, per_pixel: i32, taken: impl Fn(u32) -> bool) -> LatticeTable {
        let h = width * 0.5;
        let steps = LATTICE as i32 * per_pixel;
        let ranges: Vec<(i32, i32)> = (0..steps)
            .map(|i| {
                // d = f − ½ − o for the pixel o to the right: |d| ≤ h.
                let f = i as f32 / steps as f32;
                ((f - 0.5 - h).ceil() as i32, (f - 0.5 + h).floor() as i32)
            })
            .collect();
        let taken = |i: usize| taken(i as u32);
        let taps = ranges
            .iter()
            .enumerate()
            .filter(|&(i, _)| taken(i))
            .map(|(_, (a, b))| (b - a + 1).max(1) as usize)
            .max()
            .unwrap_or(1);
        let mut weights = vec![0.0; steps as usize * taps];
        for (i, &(a, b)) in ranges.iter().enumerate() {
            let f = i as f32 / steps as f32;
            for o in a..=b.min(a + taps as i32 - 1) {
                weights[i * taps + (o - a) as usize] = filter.factor(f - 0.5 - o as f32, width);
            }
        }
        let reach = ranges
            .iter()
            .enumerate()
            .filter(|&(i, _)| taken(i))
            .map(|(_, &(a, _))| a.abs().max((a + taps as i32 - 1).abs()))
            .max()
            .unwrap_or(0);
        let strata = (0..per_pixel as usize)
            .map(|k| {
                let l = LATTICE as usize;
                let firsts = (k * l..(k + 1) * l).filter(|&i| taken(i)).map(|i| ranges[i].0);
                firsts.clone().min().zip(firsts.max()).unwrap_or((0, 0))
            })
            .collect();
        LatticeTable { taps, first: ranges.iter().map(|r| r.0).collect(), weights, reach, strata }
    }
}

/// [`splat`] for separable filters by the lattice tables: every sample
/// adds to T × T pixels from the first its filter reaches, into sums over
/// the sample region grown by the farthest reach, so that nothing needs
/// clipping. `T` is the tables' tap count.
#[inline(never)]
fn splat_lattice<const T: usize>(r: &mut Reconstruction, bucket: PixelRect, samples: &Samples) {
    let Some((_, tx, ty)) = &r.lattice else { return };
    let region = samples.region;
    let (xs, ys) = region.per_pixel();
    let pixels = region.pixels();
    let margin = tx.reach.max(ty.reach);
    let area = pixels.padded(margin, margin);
    let aw = area.width() as usize;
    let n = aw * area.height() as usize;
    r.wide_sums.clear();
    r.wide_sums.resize(n, [0.0; 4]);
    r.wide_weights.clear();
    r.wide_weights.resize(n, 0.0);
    let tw = pixels.width() as usize * xs as usize;
    let mut i = 0;
    for py in pixels.y0..pixels.y1 {
        for _ in 0..ys {
            for k in 0..tw {
                let px = pixels.x0 + (k / xs as usize) as i32;
                let [sx, sy] = region.sub(i);
                let v = samples.rgba[i];
                i += 1;
                let (sx, sy) = (sx as usize, sy as usize);
                let wx: [f32; T] = std::array::from_fn(|k| tx.weights[sx * T + k]);
                let wy: [f32; T] = std::array::from_fn(|k| ty.weights[sy * T + k]);
                let base =
                    (py + ty.first[sy] - area.y0) as usize * aw + (px + tx.first[sx] - area.x0) as usize;
                for (ky, fy) in wy.into_iter().enumerate() {
                    let row = base + ky * aw;
                    let sums = r.wide_sums[row..row + T].iter_mut();
                    let weights = r.wide_weights[row..row + T].iter_mut();
                    for ((s, ws), fx) in sums.zip(weights).zip(wx) {
                        let w = fx * fy;
                        s[0] += w * v[0];
                        s[1] += w * v[1];
                        s[2] += w * v[2];
                        s[3] += w * v[3];
                        *ws += w;
                    }
                }
            }
        }
    }
    let bw = bucket.width() as usize;
    for row in 0..bucket.height() as usize {
        let from = (bucket.y0 - area.y0) as usize * aw + row * aw + (bucket.x0 - area.x0) as usize;
        r.sums[row * bw..(row + 1) * bw].copy_from_slice(&r.wide_sums[from..from + bw]);
        r.weights[row * bw..(row + 1) * bw].copy_from_slice(&r.wide_weights[from..from + bw]);
    }
}

/// Whether no value is infinite or NaN (counted rather than searched, so
/// that the test runs a vector at a time).
fn all_finite(values: &[[f32; 4]]) -> bool {
    let bad = |v: &f32| (v.to_bits() & 0x7f80_0000 == 0x7f80_0000) as u32;
    values.as_flattened().iter().map(bad).sum::<u32>() == 0
}

/// [`splat_lattice`] by the trimmed tables, a row of cells at a time: its
/// samples are walked left to right with the pixels they reach held in
/// registers, written back as the samples move on. Samples and pixels both
/// run left to right, so a sample's first pixel never lies left of the one
/// before it (were it to, the window would be stored and loaded afresh):
/// each pixel's sum is loaded and stored once a row of cells instead of
/// once a sample, and its additions come in the order they did sample by
/// sample, the same bits. A row of cells reaches T rows of pixels, or
/// T + 1 (= `R`) when its stratum straddles a change of first row; then
/// each sample adds ±0 to the row it does not reach, which leaves a sum of
/// finite values as it was (a sum starting at +0 never becomes −0).
#[inline(never)]
fn splat_rows<const T: usize, const R: usize>(r: &mut Reconstruction, bucket: PixelRect, samples: &Samples) {
    debug_assert_eq!(R, T + 1);
    let Some((_, tx, ty)) = &r.trimmed else { return };
    let region = samples.region;
    let xs = region.per_pixel().0;
    let pixels = region.pixels();
    let margin = tx.reach.max(ty.reach);
    let area = pixels.padded(margin, margin);
    let aw = area.width() as usize;
    let n = aw * area.height() as usize;
    r.wide_sums.clear();
    r.wide_sums.resize(n, [0.0; 4]);
    r.wide_weights.clear();
    r.wide_weights.resize(n, 0.0);
    let tw = pixels.width() as usize * xs as usize;
    let mut wide = Wide { sums: &mut r.wide_sums, weights: &mut r.wide_weights, width: aw };
    let mut start = 0;
    for py in pixels.y0..pixels.y1 {
        for &(lo, hi) in &ty.strata {
            let cells = start..start + tw;
            start += tw;
            let row = CellRow { samples, cells, x0: pixels.x0 - area.x0, xs, top: py + lo - area.y0, lo };
            if lo == hi {
                row.splat::<T, T>(&mut wide, (tx, ty));
            } else {
                row.splat::<T, R>(&mut wide, (tx, ty));
            }
        }
    }
    let bw = bucket.width() as usize;
    for row in 0..bucket.height() as usize {
        let from = (bucket.y0 - area.y0) as usize * aw + row * aw + (bucket.x0 - area.x0) as usize;
        r.sums[row * bw..(row + 1) * bw].copy_from_slice(&r.wide_sums[from..from + bw]);
        r.weights[row * bw..(row + 1) * bw].copy_from_slice(&r.wide_weights[from..from + bw]);
    }
}

/// The sums over the sample region grown by the filter's reach, `width`
/// pixels a row.
struct Wide<'a> {
    sums: &'a mut [[f32; 4]],
    weights: &'a mut [f32],
    width: usize,
}

/// One row of cells for [`splat_rows`]: samples `cells`, `xs` a pixel,
/// their pixels' columns from `x0` in the wide sums, the first row they
/// reach `top` there, `lo` pixels from theirs.
struct CellRow<'a> {
    samples: &'a Samples<'a>,
    cells: std::ops::Range<usize>,
    x0: i32,
    xs: i32,
    top: i32,
    lo: i32,
}

impl CellRow<'_> {
    #[inline(always)]
    fn splat<const T: usize, const R: usize>(
        &self,
        wide: &mut Wide,
        (tx, ty): (&LatticeTable, &LatticeTable),
    ) {
        let region = self.samples.region;
        let top = self.top as usize * wide.width;
        let mut window = Window::<T, R>::load(wide, top);
        let mut i = self.cells.start;
        for column in self.x0..self.x0 + (self.cells.len() / self.xs as usize) as i32 {
            for _ in 0..self.xs {
                let [sx, sy] = region.sub(i);
                let v = self.samples.rgba[i];
                i += 1;
                let (sx, sy) = (sx as usize, sy as usize);
                window.move_to(top + (column + tx.first[sx]) as usize, wide);
                let wx: [f32; T] = std::array::from_fn(|k| tx.weights[sx * T + k]);
                let fy: [f32; R] = if R == T {
                    std::array::from_fn(|k| ty.weights[sy * T + k])
                } else {
                    // The rows from `lo`: this sample's from 0 or 1.
                    let skip = (ty.first[sy] - self.lo) as usize;
                    std::array::from_fn(|k| match k.checked_sub(skip) {
                        Some(k) if k < T => ty.weights[sy * T + k],
                        _ => 0.0,
                    })
                };
                for (sums, (weights, fy)) in window.sums.iter_mut().zip(window.weights.iter_mut().zip(fy)) {
                    for (s, (ws, fx)) in sums.iter_mut().zip(weights.iter_mut().zip(wx)) {
                        let w = fx * fy;
                        s[0] += w * v[0];
                        s[1] += w * v[1];
                        s[2] += w * v[2];
                        s[3] += w * v[3];
                        *ws += w;
                    }
                }
            }
        }
        window.store(wide);
    }
}

/// R rows of T consecutive pixels of the wide sums, held while samples add
/// to them; `at` is the top left one's index.
struct Window<const T: usize, const R: usize> {
    at: usize,
    sums: [[[f32; 4]; T]; R],
    weights: [[f32; T]; R],
}

impl<const T: usize, const R: usize> Window<T, R> {
    #[inline(always)]
    fn load(wide: &Wide, at: usize) -> Window<T, R> {
        let w = wide.width;
        Window {
            at,
            sums: std::array::from_fn(|r| std::array::from_fn(|k| wide.sums[at + r * w + k])),
            weights: std::array::from_fn(|r| std::array::from_fn(|k| wide.weights[at + r * w + k])),
        }
    }

    #[inline(always)]
    fn store(&self, wide: &mut Wide) {
        for r in 0..R {
            let at = self.at + r * wide.width;
            wide.sums[at..at + T].copy_from_slice(&self.sums[r]);
            wide.weights[at..at + T].copy_from_slice(&self.weights[r]);
        }
    }

    /// Holds the pixels from index `at` on: a step or a few to the right by
    /// shifting, anything else by storing all and loading afresh.
    #[inline(always)]
    fn move_to(&mut self, at: usize, wide: &mut Wide) {
        if at == self.at {
            return;
        }
        if at > self.at && at - self.at < T {
            while self.at < at {
                for r in 0..R {
                    let row = self.at + r * wide.width;
                    wide.sums[row] = self.sums[r][0];
                    wide.weights[row] = self.weights[r][0];
                    for k in 1..T {
                        self.sums[r][k - 1] = self.sums[r][k];
                        self.weights[r][k - 1] = self.weights[r][k];
                    }
                    self.sums[r][T - 1] = wide.sums[row + T];
                    self.weights[r][T - 1] = wide.weights[row + T];
                }
                self.at += 1;
            }
        } else {
            self.store(wide);
            *self = Window::load(wide, at);
        }
    }
}

/// Per bucket pixel: Σ w·(r, g, b, a), Σ w, and Σ w·(extra channels).
struct Accumulators<'a> {
    sums: &'a mut [[f32; 4]],
    weights: &'a mut [f32],
    extra: &'a mut [f32],
}

/// Adds every sample's weighted values to the pixels its filter reaches.
#[inline(never)]
fn splat<const SEPARABLE: bool>(
    r: &mut Reconstruction,
    filter: &Filter,
    bucket: PixelRect,
    samples: &Samples,
) {
    let Some((_, tx, ty)) = &r.tables else { return };
    let mut acc = Accumulators { sums: &mut r.sums, weights: &mut r.weights, extra: &mut r.extra_sums };
    for i in 0..samples.rgba.len() {
        splat_one::<SEPARABLE>(&mut acc, filter, (tx, ty), bucket, samples, i);
    }
}

/// Adds sample i's weighted values to the pixels of `bucket` its filter
/// reaches. `SEPARABLE` filters read their tables, one lookup per pixel
/// column and row; the others evaluate the formula at every pixel.
#[inline]
fn splat_one<const SEPARABLE: bool>(
    acc: &mut Accumulators,
    filter: &Filter,
    (tx, ty): (&AxisTable, &AxisTable),
    bucket: PixelRect,
    samples: &Samples,
    i: usize,
) {
    let stride = samples.stride;
    let bw = bucket.width() as usize;
    let (hx, hy) = (filter.xwidth * 0.5, filter.ywidth * 0.5);
    let (mut wx, mut wy) = ([0.0f32; MAX_TAPS], [0.0f32; MAX_TAPS]);
    let [x, y] = samples.region.position(i);
    let (c0, c1) = reach(x, hx, bucket.x0, bucket.x1 - 1);
    let (r0, r1) = reach(y, hy, bucket.y0, bucket.y1 - 1);
    if c0 > c1 || r0 > r1 {
        return;
    }
    let nx = ((c1 - c0 + 1) as usize).min(MAX_TAPS);
    let ny = ((r1 - r0 + 1) as usize).min(MAX_TAPS);
    // Separable: the factors; otherwise the offsets.
    for (k, w) in wx[..nx].iter_mut().enumerate() {
        let dx = x - ((c0 + k as i32) as f32 + 0.5);
        *w = if SEPARABLE { tx.get(dx) } else { dx };
    }
    for (k, w) in wy[..ny].iter_mut().enumerate() {
        let dy = y - ((r0 + k as i32) as f32 + 0.5);
        *w = if SEPARABLE { ty.get(dy) } else { dy };
    }
    let v = samples.rgba[i];
    for (ky, &fy) in wy[..ny].iter().enumerate() {
        let base = (r0 - bucket.y0) as usize * bw + ky * bw + (c0 - bucket.x0) as usize;
        let sums = &mut acc.sums[base..base + nx];
        let weights = &mut acc.weights[base..base + nx];
        for ((s, ws), &fx) in sums.iter_mut().zip(weights.iter_mut()).zip(&wx[..nx]) {
            let w = if SEPARABLE { fx * fy } else { filter.weight(fx, fy) };
            s[0] += w * v[0];
            s[1] += w * v[1];
            s[2] += w * v[2];
            s[3] += w * v[3];
            *ws += w;
        }
        if stride > 0 {
            let extra = &samples.extra[i * stride..(i + 1) * stride];
            let sums = &mut acc.extra[base * stride..(base + nx) * stride];
            for (s, &fx) in sums.chunks_exact_mut(stride).zip(&wx[..nx]) {
                let w = if SEPARABLE { fx * fy } else { filter.weight(fx, fy) };
                for (s, e) in s.iter_mut().zip(extra) {
                    *s += w * e;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn filter(kind: FilterKind, w: f32) -> Filter {
        Filter { kind, xwidth: w, ywidth: w }
    }

    fn run(
        f: &Filter,
        bucket: PixelRect,
        region: &SampleRegion,
        values: &[[f32; 4]],
        out: &mut Vec<[f32; 4]>,
    ) {
        let samples = Samples { region, rgba: values, extra: &[], stride: 0 };
        Reconstruction::default().run(f, bucket, &samples, out, &mut vec![]);
    }

    #[test]
    fn weights_follow_the_formulas() {
        let b = filter(FilterKind::Box, 1.0);
        assert_eq!((b.weight(0.0, 0.0), b.weight(0.5, -0.5), b.weight(0.51, 0.0)), (1.0, 1.0, 0.0));

        let t = Filter { kind: FilterKind::Triangle, xwidth: 4.0, ywidth: 2.0 };
        // ((hx − |x|)/hx)·((hy − |y|)/hy), hx = 2, hy = 1.
        assert!((t.weight(1.0, 0.5) - 0.5 * 0.5).abs() < 1e-6);
        assert!((t.weight(-0.5, 0.0) - 0.75).abs() < 1e-6);
        assert_eq!(t.weight(0.0, 1.5), 0.0);

        let c = filter(FilterKind::CatmullRom, 4.0);
        assert!((c.weight(0.0, 0.0) - 2.0).abs() < 1e-6);
        // r = 0.5: 3/8 − 5/4 + 2.
        assert!((c.weight(0.3, 0.4) - (0.375 - 1.25 + 2.0)).abs() < 1e-5);
        // r = 1.5: −3.375 + 11.25 − 12 + 4 (the negative lobe).
        assert!((c.weight(0.9, 1.2) + 0.125).abs() < 1e-5);
        assert_eq!(c.weight(1.9, 1.9), 0.0);

        let g = Filter { kind: FilterKind::Gaussian, xwidth: 2.0, ywidth: 3.0 };
        let (x, y) = (0.7f32, -0.4f32);
        let expect = (-2.0 * ((2.0 * x / 2.0).powi(2) + (2.0 * y / 3.0).powi(2))).exp();
        assert!((g.weight(x, y) - expect).abs() < 1e-6);

        let s = filter(FilterKind::Sinc, 6.0);
        assert!((s.weight(1.3, 2.0) - (1.3f32.sin() / 1.3) * (2.0f32.sin() / 2.0)).abs() < 1e-6);
        assert!((s.weight(0.0005, 0.0) - 1.0).abs() < 1e-6);
        assert_eq!(s.weight(3.1, 0.0), 0.0);
    }

    #[test]
    fn the_extension_filters_follow_their_formulas() {
        let close = |a: f32, b: f32| (a - b).abs() < 1e-5;
        // Mitchell B = C = 1/3 on t = 4|x|/width: (6 − 2B)/6 at 0, and at
        // t = 1.5 ((−B − 6C)t³ + (6B + 30C)t² + (−12B − 48C)t + 8B + 24C)/6.
        let m = filter(FilterKind::Mitchell, 4.0);
        let b = 1.0f32 / 3.0;
        assert!(close(m.weight(0.0, 0.0), ((6.0 - 2.0 * b) / 6.0).powi(2)));
        let t = 1.5f32;
        let far = ((-b - 6.0 * b) * t.powi(3)
            + (6.0 * b + 30.0 * b) * t * t
            + (-12.0 * b - 48.0 * b) * t
            + (8.0 * b + 24.0 * b))
            / 6.0;
        assert!(close(m.weight(1.5, 0.0), far * (6.0 - 2.0 * b) / 6.0));
        // Separable Catmull–Rom: 1 at 0, 0 at t = 1 and 2, −0.0625 at 1.5.
        let c = filter(FilterKind::SeparableCatmullRom, 4.0);
        assert!(close(c.weight(0.0, 0.0), 1.0) && close(c.weight(1.0, 0.0), 0.0));
        assert!(close(c.weight(1.5, 0.5), -0.0625 * (1.5 * 0.125 - 2.5 * 0.25 + 1.0)));
        // Disk: inside the ellipse of the half widths.
        let d = Filter { kind: FilterKind::Disk, xwidth: 4.0, ywidth: 2.0 };
        assert_eq!((d.weight(1.9, 0.0), d.weight(1.5, 0.7), d.weight(0.0, 0.99)), (1.0, 0.0, 1.0));
        // Bessel: π at the centre, cos(½π√e)·2·J1(πr)/r elsewhere, with
        // J1(π/2) = 0.5668240889.
        let j = filter(FilterKind::Bessel, 6.0);
        assert!(close(j.weight(0.0, 0.0), std::f32::consts::PI));
        let e = (0.5f32 / 3.0).powi(2);
        let want = (0.5 * std::f32::consts::PI * e.sqrt()).cos() * 2.0 * 0.566_824_1 / 0.5;
        assert!(close(j.weight(0.5, 0.0), want), "{} vs {want}", j.weight(0.5, 0.0));
        // J1 by its series and, from 12 on, its asymptotic form.
        for (z, j1) in
            [(3.0 * std::f64::consts::PI, 0.176_725_199), (12.5, -0.165_483_805), (20.0, 0.066_833_124)]
        {
            assert!((bessel_j1(z) - j1).abs() < 2e-5, "J1({z}) = {} vs {j1}", bessel_j1(z));
        }
        assert!((bessel_j1(3.831_705_97)).abs() < 1e-7, "the first zero of J1");
        // Blackman–Harris: 1 at the centre, its end value at the edges.
        let h = filter(FilterKind::BlackmanHarris, 3.0);
        assert!(close(h.weight(0.0, 0.0), 1.0));
        assert!(close(h.weight(1.5, 0.0), 0.35875 - 0.48829 + 0.14128 - 0.01168));
        // Lanczos-2 at width 4: sinc(x)·sinc(x/2), zero at whole pixels.
        let l = filter(FilterKind::Lanczos, 4.0);
        assert!(close(l.weight(1.0, 0.0), 0.0) && close(l.weight(0.0, 0.0), 1.0));
        let s = |x: f32| (std::f32::consts::PI * x).sin() / (std::f32::consts::PI * x);
        assert!(close(l.weight(0.5, 0.0), s(0.5) * s(0.25)));
    }

    /// One sample of value 1 among zeros: every pixel gets w(d) / Σ w over
    /// the samples within its support, w the filter's formula.
    #[test]
    fn a_point_spreads_by_each_filter_formula() {
        let bucket = PixelRect { x0: 0, y0: 0, x1: 7, y1: 7 };
        let kinds = [
            FilterKind::Box,
            FilterKind::Triangle,
            FilterKind::CatmullRom,
            FilterKind::Gaussian,
            FilterKind::Sinc,
            FilterKind::Mitchell,
            FilterKind::Disk,
            FilterKind::Bessel,
            FilterKind::SeparableCatmullRom,
            FilterKind::BlackmanHarris,
            FilterKind::Lanczos,
        ];
        // Wide and narrow filters, jittered samples and samples exactly on
        // the pixel centres (at a distance of exactly half the width).
        let cases = kinds
            .iter()
            .flat_map(|&k| [(k, 4.0, 3.0, 2, true), (k, 2.0, 1.5, 2, true), (k, 2.0, 2.0, 1, false)]);
        for (kind, xwidth, ywidth, per_pixel, jitter) in cases {
            let f = Filter { kind, xwidth, ywidth };
            let (px, py) = f.padding();
            let region = SampleRegion::new(bucket.padded(px, py), per_pixel, per_pixel, jitter);
            let point = region.index_of_cell(7 * per_pixel as i32 / 2, 6 * per_pixel as i32 / 2);
            let mut values = vec![[0.0; 4]; region.len()];
            values[point] = [1.0; 4];
            let mut out = vec![];
            run(&f, bucket, &region, &values, &mut out);
            let [sx, sy] = region.position(point);
            for (k, p) in out.iter().enumerate() {
                let (cx, cy) = ((k % 7) as f32 + 0.5, (k / 7) as f32 + 0.5);
                let total: f32 = (0..region.len())
                    .map(|i| {
                        let [x, y] = region.position(i);
                        f.weight(x - cx, y - cy)
                    })
                    .sum();
                let want = f.weight(sx - cx, sy - cy) / total;
                assert!((p[0] - want).abs() < 2e-4, "{kind:?} pixel {k}: {} vs {want}", p[0]);
            }
        }
    }

    /// The row walk over trimmed tables gives the sample-by-sample
    /// lattice splat's sums to the bit, over separable filters, widths that
    /// do and do not line up with the strata, and jittered and centred
    /// samples; and buckets with a NaN sample keep every factor.
    #[test]
    fn rows_over_trimmed_tables_add_like_the_lattice_splat() {
        let kinds = [
            FilterKind::Box,
            FilterKind::Triangle,
            FilterKind::Gaussian,
            FilterKind::Sinc,
            FilterKind::Mitchell,
            FilterKind::SeparableCatmullRom,
            FilterKind::BlackmanHarris,
            FilterKind::Lanczos,
        ];
        let bucket = PixelRect { x0: 16, y0: 48, x1: 29, y1: 59 };
        let mut checked = 0;
        for kind in kinds {
            for (xwidth, ywidth) in
                [(1.0, 1.0), (2.0, 2.0), (1.5, 1.5), (3.0, 3.0), (2.5, 2.5), (4.0, 4.0), (2.0, 3.0)]
            {
                for (xs, ys) in [(1, 1), (2, 2), (3, 3), (4, 4), (3, 2), (5, 5)] {
                    for jitter in [true, false] {
                        let f = Filter { kind, xwidth, ywidth };
                        let (px, py) = f.padding();
                        let region = SampleRegion::new(bucket.padded(px, py), xs, ys, jitter);
                        let values: Vec<[f32; 4]> = (0..region.len())
                            .map(|i| {
                                std::array::from_fn(|c| {
                                    crate::rng::unit(crate::rng::hash(i as i32, c as i32, 1, 2)) - 0.3
                                })
                            })
                            .collect();
                        let samples = Samples { region: &region, rgba: &values, extra: &[], stride: 0 };
                        let mut r = Reconstruction::default();
                        r.run(&f, bucket, &samples, &mut vec![], &mut vec![]);
                        let (Some((_, fx, fy)), Some((_, tx, ty))) = (&r.lattice, &r.trimmed) else {
                            continue;
                        };
                        if fx.taps != fy.taps || tx.taps != ty.taps || fx.taps > 4 {
                            continue;
                        }
                        let (full, trim) = (fx.taps, tx.taps);
                        assert!(trim <= full);
                        match full {
                            1 => splat_lattice::<1>(&mut r, bucket, &samples),
                            2 => splat_lattice::<2>(&mut r, bucket, &samples),
                            3 => splat_lattice::<3>(&mut r, bucket, &samples),
                            _ => splat_lattice::<4>(&mut r, bucket, &samples),
                        }
                        let want = (r.sums.clone(), r.weights.clone());
                        match trim {
                            1 => splat_rows::<1, 2>(&mut r, bucket, &samples),
                            2 => splat_rows::<2, 3>(&mut r, bucket, &samples),
                            3 => splat_rows::<3, 4>(&mut r, bucket, &samples),
                            _ => splat_rows::<4, 5>(&mut r, bucket, &samples),
                        }
                        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                        let case = format!("{kind:?} {xwidth}x{ywidth} at {xs}x{ys} jitter {jitter}");
                        assert_eq!(bits(want.0.as_flattened()), bits(r.sums.as_flattened()), "{case}");
                        assert_eq!(bits(&want.1), bits(&r.weights), "{case}");
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 400, "{checked}");
        // A NaN sample: the full tables' zero factors spread it (0 × NaN),
        // as they always did.
        let f = filter(FilterKind::Gaussian, 2.0);
        let region = SampleRegion::new(bucket.padded(1, 1), 4, 4, true);
        let mut values = vec![[0.5; 4]; region.len()];
        let i = region.index_of_cell(20 * 4 + 1, 52 * 4 + 1);
        values[i] = [f32::NAN; 4];
        let mut out = vec![];
        run(&f, bucket, &region, &values, &mut out);
        let nan = out.iter().filter(|p| p[0].is_nan()).count();
        assert_eq!(nan, 9, "3 × 3 pixels, one more each way than the sample reaches");
    }

    #[test]
    fn padding_covers_half_the_width() {
        assert_eq!(filter(FilterKind::Box, 1.0).padding(), (0, 0));
        assert_eq!(filter(FilterKind::Gaussian, 2.0).padding(), (1, 1));
        assert_eq!(Filter { kind: FilterKind::Sinc, xwidth: 4.0, ywidth: 3.2 }.padding(), (2, 2));
    }

    #[test]
    fn a_constant_image_stays_constant_under_every_filter() {
        let bucket = PixelRect { x0: 3, y0: 5, x1: 9, y1: 10 };
        for kind in [
            FilterKind::Box,
            FilterKind::Triangle,
            FilterKind::CatmullRom,
            FilterKind::Gaussian,
            FilterKind::Sinc,
            FilterKind::Mitchell,
            FilterKind::Disk,
            FilterKind::Bessel,
            FilterKind::SeparableCatmullRom,
            FilterKind::BlackmanHarris,
            FilterKind::Lanczos,
        ] {
            for width in [1.0, 2.0, 3.5] {
                let f = filter(kind, width);
                let (px, py) = f.padding();
                let region = SampleRegion::new(bucket.padded(px, py), 3, 2, true);
                let value = [0.3, 0.6, 0.9, 0.75];
                let values = vec![value; region.len()];
                let mut out = vec![];
                run(&f, bucket, &region, &values, &mut out);
                assert_eq!(out.len(), 30);
                for p in out {
                    for c in 0..4 {
                        assert!((p[c] - value[c]).abs() < 1e-5, "{kind:?} {width}: {p:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_point_of_light_spreads_by_the_filter() {
        // One bright sample: each pixel gets w/Σw of it where Σw is its
        // own weight sum; with box 3×3 and one sample per pixel centre
        // (no jitter) every pixel within 1 of the sample averages 9.
        let bucket = PixelRect { x0: 0, y0: 0, x1: 5, y1: 5 };
        let f = filter(FilterKind::Box, 3.0);
        let region = SampleRegion::new(bucket.padded(1, 1), 1, 1, false);
        let mut values = vec![[0.0; 4]; region.len()];
        let centre = region.index_of_cell(2, 2);
        values[centre] = [9.0; 4];
        let mut out = vec![];
        run(&f, bucket, &region, &values, &mut out);
        for y in 0..5 {
            for x in 0..5 {
                let expect = if (x as i32 - 2).abs() <= 1 && (y as i32 - 2).abs() <= 1 { 1.0 } else { 0.0 };
                assert!((out[y * 5 + x][0] - expect).abs() < 1e-6, "({x}, {y}) {:?}", out[y * 5 + x]);
            }
        }
    }

    #[test]
    fn an_empty_support_falls_back_to_the_nearest_sample() {
        // Box 0.2 wide: no jittered sample is within 0.1 of most centres.
        let bucket = PixelRect { x0: 0, y0: 0, x1: 4, y1: 4 };
        let f = filter(FilterKind::Box, 0.2);
        let region = SampleRegion::new(bucket, 1, 1, true);
        let values: Vec<[f32; 4]> = (0..region.len()).map(|i| [i as f32; 4]).collect();
        let mut out = vec![];
        run(&f, bucket, &region, &values, &mut out);
        for (k, p) in out.iter().enumerate() {
            let (cx, cy) = ((k % 4) as f32 + 0.5, (k / 4) as f32 + 0.5);
            let nearest = (0..region.len())
                .min_by(|&a, &b| {
                    let d = |i: usize| {
                        let [x, y] = region.position(i);
                        (x - cx).powi(2) + (y - cy).powi(2)
                    };
                    d(a).total_cmp(&d(b))
                })
                .unwrap();
            assert_eq!(p[0], nearest as f32);
        }
    }
}
