//! The noise family (rsl.md §9.2): gradient ("Perlin") noise in one to four
//! dimensions mapped to [0, 1] with the spread of Aqsis 1.8's (docs/noise.md),
//! its periodic form `pnoise`, cellular noise
//! constant on each unit cell, and `random()`. All are pure functions of their inputs, so results are
//! the same on every grid, bucket, thread and frame.

use super::BuiltinFn;
use crate::exec::Exec;
use crate::lanes::{self, Plane};
use crate::regs::RegFile;
use sheen_rsl::ir::Reg;

pub(super) fn lookup(imp: &str) -> Option<BuiltinFn> {
    let f: BuiltinFn = match imp {
        "noise" => |_, rf, a, d| per_component::<Noise>(rf, a, d),
        "pnoise" => pnoise,
        "cellnoise" => |_, rf, a, d| per_component::<CellNoise>(rf, a, d),
        "random" => random,
        _ => return None,
    };
    Some(f)
}

/// The coordinate planes the arguments give (a float, two floats, a point,
/// a point and a float) and their number.
fn coordinate_planes<'a>(rf: &'a RegFile, args: &[Reg]) -> ([Plane<'a>; 4], usize) {
    let mut p = [Plane::Uniform(0.0); 4];
    let mut dims = 0;
    for &a in args {
        let (v, al) = (&rf.f[a as usize], rf.lanes(a).max(1));
        for c in 0..v.len() / al {
            if dims < 4 {
                p[dims] = lanes::planes::<1>(v, al, c)[0];
                dims += 1;
            }
        }
    }
    (p, dims)
}

/// Evaluates `f(coordinates, dims, component)` for every lane and result
/// component, as a lane loop per number of dimensions (so that `f`, inlined
/// with its dimension known, vectorises). The components of colour and
/// point results differ by the component number seeding the lattice hash
/// (not by shifted coordinates, which would move cellnoise's cells and blur
/// pnoise's period).
#[inline(always)]
fn per_component<F: Field>(rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    let Some(dst) = dst else { return };
    let mut d = rf.take(dst);
    let lanes = rf.lanes(dst).max(1);
    let (p, dims) = coordinate_planes(rf, args);
    for (c, out) in d.chunks_exact_mut(lanes).enumerate() {
        let c = c as u32;
        // The dimension a constant in each arm and every closure inlined, so
        // that one lattice loop is left and it vectorises.
        match dims {
            0 => out.fill(F::at::<0>([0.0; 4], c).clamp(0.0, 1.0)),
            1 => lanes::map(
                [p[0]],
                [out],
                #[inline(always)]
                |[x]| [F::at::<1>([x, 0.0, 0.0, 0.0], c).clamp(0.0, 1.0)],
            ),
            2 => lanes::map(
                [p[0], p[1]],
                [out],
                #[inline(always)]
                |[x, y]| [F::at::<2>([x, y, 0.0, 0.0], c).clamp(0.0, 1.0)],
            ),
            3 => lanes::map(
                [p[0], p[1], p[2]],
                [out],
                #[inline(always)]
                |[x, y, z]| [F::at::<3>([x, y, z, 0.0], c).clamp(0.0, 1.0)],
            ),
            _ => lanes::map(
                p,
                [out],
                #[inline(always)]
                |x| [F::at::<4>(x, c).clamp(0.0, 1.0)],
            ),
        }
    }
    rf.put(dst, d);
}

/// A 32-bit integer hash of a lattice point, one of a family chosen by `seed`.
/// The hash's starting value for a seed.
#[inline(always)]
fn hash_start(seed: u32) -> u32 {
    0x9e37_79b9 ^ seed.wrapping_mul(0x632b_e5ab)
}

/// One lattice coordinate mixed into a hash.
#[inline(always)]
fn hash_mix(mut h: u32, c: i32) -> u32 {
    h ^= c as u32;
    h = h.wrapping_mul(0x85eb_ca6b);
    h ^= h >> 13;
    h = h.wrapping_mul(0xc2b2_ae35);
    h ^ (h >> 16)
}

/// A 32-bit hash of a lattice point (its first `dims` coordinates).
#[inline]
fn hash(cell: [i32; 4], dims: usize, seed: u32) -> u32 {
    cell[..dims].iter().fold(hash_start(seed), |h, &c| hash_mix(h, c))
}

/// A coordinate brought within ±2²⁴, where every float is a whole number
/// anyway (so nothing of the pattern is lost), and 0 when it is not a
/// number: noise far out is still a number, never the NaN of an
/// overflowing lattice index. Branch-free, so that lane loops vectorize:
/// within ±2²⁴ the quotient truncates to 0 and `x` comes back exactly.
#[inline(always)]
fn in_lattice(x: f32) -> f32 {
    const WHOLE: f32 = 16_777_216.0;
    let r = x - (x * (1.0 / WHOLE)).trunc() * WHOLE;
    if r.is_nan() {
        0.0
    } else {
        r
    }
}

/// The lattice cell of a coordinate from [`in_lattice`]: `x.floor()` as an
/// integer, converted without the saturating cast's checks for NaN and
/// overflow (which cannot occur within ±2²⁴), so that lane loops convert
/// eight lanes in one instruction instead of one lane at a time.
#[inline(always)]
fn lattice_cell(x: f32) -> i32 {
    let f = x.floor();
    if f.abs() <= 16_777_216.0 {
        // SAFETY: f is a whole number within ±2²⁴, so it is no NaN and
        // fits an i32.
        unsafe { f.to_int_unchecked::<i32>() }
    } else {
        0
    }
}

/// The gradient's k-th coordinate from a lattice hash: byte k of the hash
/// over 127.5, less 1.
#[inline(always)]
fn grad(h: u32, k: usize) -> f32 {
    let bits = ((h >> (8 * k)) & 0xff) as f32;
    over_127_5(bits) - 1.0
}

/// `b / 127.5` for a whole number b from 0 to 255, without dividing: b/128
/// (exact) plus b times the rest of 1/127.5 gives the correctly rounded
/// quotient for each of those 256 numbers (a test checks every one), at the
/// cost of two multiplications and an addition instead of a division, the
/// slowest step of a noise lane loop.
#[inline(always)]
fn over_127_5(b: f32) -> f32 {
    const REST: f32 = (1.0f64 / 127.5 - 1.0 / 128.0) as f32;
    b * (1.0 / 128.0) + b * REST
}

#[inline]
fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// `pnoise(x…, period…)`: the second half of the arguments gives one
/// period per coordinate, rounded to the nearest integer and at least 1.
fn pnoise(_: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    let Some(dst) = dst else { return };
    let (coords, periods) = args.split_at(args.len() / 2);
    let mut d = rf.take(dst);
    let lanes = rf.lanes(dst).max(1);
    let ((x, dims), (q, _)) = (coordinate_planes(rf, coords), coordinate_planes(rf, periods));
    for (c, out) in d.chunks_exact_mut(lanes).enumerate() {
        let c = c as u32;
        let z = 0.0;
        match dims {
            0 => out.fill(periodic::<0>([z; 4], [z; 4], c)),
            1 => lanes::map(
                [x[0], q[0]],
                [out],
                #[inline(always)]
                |[x, p]| [periodic::<1>([x, z, z, z], [p, z, z, z], c)],
            ),
            2 => lanes::map(
                [x[0], x[1], q[0], q[1]],
                [out],
                #[inline(always)]
                |[x, y, p, r]| [periodic::<2>([x, y, z, z], [p, r, z, z], c)],
            ),
            3 => lanes::map(
                [x[0], x[1], x[2], q[0], q[1], q[2]],
                [out],
                #[inline(always)]
                |[x, y, w, p, r, t]| [periodic::<3>([x, y, w, z], [p, r, t, z], c)],
            ),
            _ => lanes::map(
                [x[0], x[1], x[2], x[3], q[0], q[1], q[2], q[3]],
                [out],
                #[inline(always)]
                |v| [periodic::<4>([v[0], v[1], v[2], v[3]], [v[4], v[5], v[6], v[7]], c)],
            ),
        }
    }
    rf.put(dst, d);
}

/// `pnoise()` in `D` dimensions at `x` with the periods `p` (unrounded).
#[inline(always)]
fn periodic<const D: usize>(x: [f32; 4], p: [f32; 4], seed: u32) -> f32 {
    (0.5 + 0.5 * periodic_gradient(x, D, seed, p.map(rounded_period))).clamp(0.0, 1.0)
}

/// A period as `pnoise` uses it: floor(p + 0.5), at least 1 (and at most
/// 2²⁴, past which floats no longer tell cells apart).
#[inline]
pub(crate) fn rounded_period(p: f32) -> i32 {
    let r = (p + 0.5).floor();
    if r >= 1.0 {
        r.min((1 << 24) as f32) as i32
    } else {
        1
    }
}

/// A function of lattice coordinates that [`per_component`] evaluates: a
/// trait rather than a closure, so that it is inlined into the lane loop
/// whatever its size.
trait Field {
    /// The value at `x`, of which the first `D` coordinates count.
    fn at<const D: usize>(x: [f32; 4], seed: u32) -> f32;
}

/// `noise()`: gradient noise mapped about 0.5 (clamped to [0, 1] by the
/// caller).
struct Noise;

impl Field for Noise {
    #[inline(always)]
    fn at<const D: usize>(x: [f32; 4], seed: u32) -> f32 {
        0.5 + 0.5 * gradient(x, D, seed)
    }
}

/// `cellnoise()`.
struct CellNoise;

impl Field for CellNoise {
    #[inline(always)]
    fn at<const D: usize>(x: [f32; 4], seed: u32) -> f32 {
        cell(x, D, seed)
    }
}

/// Signed gradient noise in `dims` dimensions, zero at lattice points,
/// scaled to the spread of Aqsis's (see [`AMPLITUDE`]): standard deviation
/// about 0.24 to 0.26, within about [−1.15, 1.15] and outside [−1, 1] at a
/// few points in a million.
#[inline(always)]
pub(crate) fn gradient(x: [f32; 4], dims: usize, seed: u32) -> f32 {
    dispatch(x, dims, seed, |_, c| c)
}

#[inline(always)]
pub(crate) fn periodic_gradient(x: [f32; 4], dims: usize, seed: u32, period: [i32; 4]) -> f32 {
    dispatch(x, dims, seed, |k, c| c.rem_euclid(period[k]))
}

#[inline(always)]
fn dispatch(x: [f32; 4], dims: usize, seed: u32, wrap: impl Fn(usize, i32) -> i32) -> f32 {
    match dims {
        0 => 0.0,
        1 => lattice_noise::<1, 2>(x, seed, wrap),
        2 => lattice_noise::<2, 4>(x, seed, wrap),
        3 => lattice_noise::<3, 8>(x, seed, wrap),
        _ => lattice_noise::<4, 16>(x, seed, wrap),
    }
}

/// Gradient noise in `D` dimensions (`C` = 2^D corners), the loops
/// unrolled by the compiler. Corner k's hash shares its prefix with its
/// neighbours': the hashes are built one dimension at a time, two per
/// prefix, instead of from scratch for every corner.
#[inline(always)]
fn lattice_noise<const D: usize, const C: usize>(
    x: [f32; 4],
    seed: u32,
    wrap: impl Fn(usize, i32) -> i32,
) -> f32 {
    let mut cell = [0i32; 4];
    let mut frac = [0.0f32; 4];
    let mut w = [0.0f32; 4];
    for k in 0..D {
        let xk = in_lattice(x[k]);
        cell[k] = lattice_cell(xk);
        frac[k] = xk - cell[k] as f32;
        w[k] = fade(frac[k]);
    }
    // Corner index bit k set: dimension k takes the next lattice line.
    let mut hashes = [0u32; C];
    hashes[0] = hash_start(seed);
    let mut count = 1;
    for k in 0..D {
        let (c0, c1) = (wrap(k, cell[k]), wrap(k, cell[k] + 1));
        for j in 0..count {
            let h = hashes[j];
            hashes[j] = hash_mix(h, c0);
            hashes[j + count] = hash_mix(h, c1);
        }
        count *= 2;
    }
    let mut total = 0.0;
    for (corner, &h) in hashes.iter().enumerate() {
        let mut weight = 1.0;
        let mut dot = 0.0;
        for k in 0..D {
            let bit = (corner >> k) & 1;
            let offset = frac[k] - bit as f32;
            weight *= if bit == 1 { w[k] } else { 1.0 - w[k] };
            dot += grad(h, k) * offset;
        }
        total += weight * dot;
    }
    total * AMPLITUDE[D]
}

/// The scale of [`lattice_noise`]'s sum in each number of dimensions, so
/// that `noise = 0.5 + 0.5 · AMPLITUDE[D] · sum` has the spread Aqsis 1.8's
/// noise has, measured on an oblique plane of a million points (standard
/// deviation 0.1205, 0.1217, 0.1262 and 0.1294 in one to four dimensions;
/// docs/noise.md has the table and the scene). Each is that figure over the
/// unscaled sum's own spread on the same points. A few points in a thousand
/// of the 2-D and 4-D noise then fall outside [0, 1] and are clamped.
const AMPLITUDE: [f32; 5] = [1.0, 1.7070, 1.3778, 1.3172, 1.3222];

#[inline(always)]
fn cell(x: [f32; 4], dims: usize, seed: u32) -> f32 {
    let mut c = [0i32; 4];
    for k in 0..dims {
        c[k] = lattice_cell(in_lattice(x[k]));
    }
    (hash(c, dims.max(1), seed) >> 8) as f32 / (1u32 << 24) as f32
}

/// A new uniform random number in [0, 1) per point and per call, a hash of
/// the point's position and the call's place in the shader.
fn random(ex: &mut Exec, rf: &mut RegFile, _: &[Reg], dst: Option<Reg>) {
    let Some(dst) = dst else { return };
    let mut d = rf.take(dst);
    let lanes = rf.lanes(dst);
    let comps = d.len() / lanes.max(1);
    ex.random_calls = ex.random_calls.wrapping_add(1);
    let seed = ex.random_seed ^ ex.random_calls.wrapping_mul(0x27d4_eb2d);
    for i in 0..lanes {
        for c in 0..comps {
            let h = hash([seed as i32, i as i32, c as i32, 0], 3, 0);
            d[c * lanes + i] = (h >> 8) as f32 / (1u32 << 24) as f32;
        }
    }
    rf.put(dst, d);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A million points of a low-discrepancy sequence through `dims`
    /// dimensions, scaled to span many lattice cells.
    fn points(dims: usize) -> impl Iterator<Item = [f32; 4]> {
        const STEPS: [f64; 4] = [0.618_033_988_7, 0.754_877_666_2, 0.569_840_290_9, 0.438_289_623_4];
        (0..1_000_000u32).map(move |k| {
            let mut x = [0.0f32; 4];
            for d in 0..dims {
                x[d] = ((k as f64 * STEPS[d]).fract() * 200.0 - 100.0) as f32;
            }
            x
        })
    }

    #[test]
    fn noise_lies_in_zero_one_with_mean_one_half_over_a_million_points() {
        for dims in 1..=4 {
            // Component seeds 0, 1 and 2 among the dimensions.
            let seed = dims as u32 % 3;
            let (mut sum, mut lo, mut hi) = (0.0f64, f32::MAX, f32::MIN);
            for x in points(dims) {
                let v = noise_at(x, dims, seed);
                sum += v as f64;
                lo = lo.min(v);
                hi = hi.max(v);
            }
            let mean = sum / 1e6;
            assert!((mean - 0.5).abs() < 0.02, "{dims}-D: mean {mean}");
            assert!(lo >= 0.0 && hi <= 1.0 && hi - lo > 0.5, "{dims}-D: range {lo}..{hi}");
        }
    }

    /// Points of an oblique plane through `dims` dimensions, as the
    /// measuring scene samples it: a 1024×1024 grid of spacing 0.25 at
    /// frequency 1.7, the third coordinate 0.61x + 0.37y + 0.3, the fourth
    /// 0.53x − 0.71y + 0.2 (1-D: x + 67.3y, a long line folded into rows).
    fn plane(dims: usize) -> impl Iterator<Item = [f32; 4]> {
        (0..1024 * 1024).map(move |k| {
            let f = |i: u32| (((i as f64) + 0.5) * 0.25 - 128.0) * 1.7;
            let (x, y) = (f(k % 1024), f(k / 1024));
            let v = match dims {
                1 => [x + 67.3 * y, 0.0, 0.0, 0.0],
                2 => [x, y, 0.0, 0.0],
                _ => [x, y, 0.61 * x + 0.37 * y + 0.3, 0.53 * x - 0.71 * y + 0.2],
            };
            v.map(|c| c as f32)
        })
    }

    /// Mean, standard deviation, least and greatest of `f` over the plane.
    fn plane_stats(dims: usize, f: impl Fn([f32; 4]) -> f32) -> [f64; 4] {
        let (mut sum, mut sq, mut lo, mut hi) = (0.0f64, 0.0f64, f64::MAX, f64::MIN);
        let mut n = 0.0;
        for x in plane(dims) {
            let v = f(x) as f64;
            sum += v;
            sq += v * v;
            lo = lo.min(v);
            hi = hi.max(v);
            n += 1.0;
        }
        let mean = sum / n;
        [mean, (sq / n - mean * mean).sqrt(), lo, hi]
    }

    /// Aqsis 1.8's standard deviation of `noise()` on the plane
    /// [`plane`] samples, in one to four dimensions (docs/noise.md).
    const AQSIS_STD: [f64; 4] = [0.1205, 0.1217, 0.1262, 0.1294];

    /// `noise()` and `pnoise()` as a shader gets them (clamped) at `x`.
    fn noise_at(x: [f32; 4], dims: usize, seed: u32) -> f32 {
        (match dims {
            1 => Noise::at::<1>(x, seed),
            2 => Noise::at::<2>(x, seed),
            3 => Noise::at::<3>(x, seed),
            _ => Noise::at::<4>(x, seed),
        })
        .clamp(0.0, 1.0)
    }

    fn pnoise_at(x: [f32; 4], dims: usize, seed: u32, p: [f32; 4]) -> f32 {
        match dims {
            1 => periodic::<1>(x, p, seed),
            2 => periodic::<2>(x, p, seed),
            3 => periodic::<3>(x, p, seed),
            _ => periodic::<4>(x, p, seed),
        }
    }

    fn assert_like_aqsis(what: &str, dims: usize, [mean, std, lo, hi]: [f64; 4]) {
        let want = AQSIS_STD[dims - 1];
        assert!((std / want - 1.0).abs() < 0.03, "{what}, {dims}-D: std {std}, Aqsis {want}");
        assert!((mean - 0.5).abs() < 0.005, "{what}, {dims}-D: mean {mean}");
        assert!(lo >= 0.0 && hi <= 1.0, "{what}, {dims}-D: range {lo}..{hi}");
        // Most of the unit range is reached, as Aqsis's is.
        assert!(lo < 0.2 && hi > 0.8, "{what}, {dims}-D: range {lo}..{hi}");
    }

    /// The spread Aqsis gives, for each component seed (the components
    /// of vector and colour noise) and for pnoise with periods long enough
    /// to hold many lattice cells of the plane.
    #[test]
    fn noise_spread_on_a_plane_matches_aqsis() {
        for dims in 1..=4 {
            for seed in 0..3 {
                assert_like_aqsis(
                    &format!("noise seed {seed}"),
                    dims,
                    plane_stats(dims, |x| noise_at(x, dims, seed)),
                );
            }
            let p = [[4096.0; 4], [256.0; 4], [64.0; 4], [32.0; 4]][dims - 1];
            assert_like_aqsis("pnoise", dims, plane_stats(dims, |x| pnoise_at(x, dims, 1, p)));
        }
    }

    /// The unclamped noise leaves [0, 1] at only a few points in a million
    /// (so the clamp is a rare flattening of the highest peaks, and the
    /// noise stays continuous).
    #[test]
    fn noise_is_clamped_at_few_points() {
        for dims in 1..=4 {
            let raw = |x| 0.5 + 0.5 * gradient(x, dims, 0);
            let [out, ..] = plane_stats(dims, |x| if (0.0..=1.0).contains(&raw(x)) { 0.0 } else { 1.0 });
            let [_, _, lo, hi] = plane_stats(dims, raw);
            assert!(out < 1e-4 && lo > -0.15 && hi < 1.15, "{dims}-D: {out} clamped, range {lo}..{hi}");
        }
    }

    #[test]
    fn noise_far_out_and_at_infinity_is_still_a_number() {
        for x in [2.1e9f32, 2.2e9, -3e12, 1e38, f32::INFINITY, f32::NAN] {
            for dims in 1..=4 {
                let v = gradient([x; 4], dims, 0);
                assert!(v.is_finite() && v.abs() <= 1.0, "{dims}-D noise at {x}: {v}");
                assert!(cell([x; 4], dims, 0).is_finite(), "{dims}-D cellnoise at {x}");
            }
        }
    }

    /// The lane loops (vectorised, for AVX2 where the processor has it)
    /// give the bits of the scalar functions.
    #[test]
    fn lane_loops_match_the_scalar_noise() {
        let pts: Vec<[f32; 4]> = points(4).step_by(997).collect();
        let planes: Vec<Vec<f32>> = (0..4).map(|d| pts.iter().map(|p| p[d]).collect()).collect();
        let ins: [Plane; 4] = std::array::from_fn(|d| Plane::Varying(&planes[d]));
        let period = [Plane::Uniform(3.0), Plane::Uniform(5.4), Plane::Uniform(2.0), Plane::Uniform(7.0)];
        let mut out = vec![0.0; pts.len()];
        let check = |out: &[f32], f: &dyn Fn([f32; 4]) -> f32| {
            for (p, v) in pts.iter().zip(out) {
                assert_eq!(v.to_bits(), f(*p).to_bits(), "at {p:?}");
            }
        };
        lanes::map([ins[0], ins[1], ins[2]], [&mut out[..]], |[x, y, z]| [Noise::at::<3>([x, y, z, 0.0], 1)]);
        check(&out, &|p| 0.5 + 0.5 * gradient([p[0], p[1], p[2], 0.0], 3, 1));
        lanes::map(ins, [&mut out[..]], |x| [CellNoise::at::<4>(x, 2)]);
        check(&out, &|p| cell(p, 4, 2));
        lanes::map([ins[0], ins[1], period[0], period[1]], [&mut out[..]], |[x, y, p, q]| {
            [periodic::<2>([x, y, 0.0, 0.0], [p, q, 0.0, 0.0], 0)]
        });
        let pq = [3, 5, 1, 1];
        check(&out, &|p| (0.5 + 0.5 * periodic_gradient([p[0], p[1], 0.0, 0.0], 2, 0, pq)).clamp(0.0, 1.0));
    }

    #[test]
    fn gradient_bytes_scale_as_by_division() {
        for b in 0..=255u32 {
            let b = b as f32;
            assert_eq!(over_127_5(b).to_bits(), (b / 127.5).to_bits(), "{b}");
        }
    }

    #[test]
    fn noise_is_half_at_lattice_points() {
        for dims in 1..=4 {
            assert_eq!(0.5 + 0.5 * gradient([3.0, -2.0, 7.0, -11.0], dims, 1), 0.5);
        }
    }

    #[test]
    fn periodic_noise_repeats_exactly() {
        let period = [3, 5, 2, 7];
        for dims in 1..=4 {
            for x in points(dims).step_by(997) {
                // Points on a 1/64 lattice, so that the shift is exact.
                let x = x.map(|v| (v * 64.0).round() / 64.0);
                let base = periodic_gradient(x, dims, 1, period);
                let mut shifted = x;
                for d in 0..dims {
                    shifted[d] += (period[d] * (d as i32 - 2)) as f32;
                }
                assert!(
                    (periodic_gradient(shifted, dims, 1, period) - base).abs() <= 1e-6,
                    "{dims}-D at {x:?}"
                );
            }
        }
        assert_eq!(rounded_period(3.4), 3);
        assert_eq!(rounded_period(3.5), 4);
        assert_eq!(rounded_period(0.0), 1);
        assert_eq!(rounded_period(-5.0), 1);
    }

    #[test]
    fn cellnoise_is_constant_in_a_cell_and_seeds_differ() {
        let a = cell([2.1, 5.5, -0.7, 0.0], 3, 0);
        let b = cell([2.9, 5.01, -0.01, 0.0], 3, 0);
        let c = cell([3.1, 5.5, -0.7, 0.0], 3, 0);
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, cell([2.1, 5.5, -0.7, 0.0], 3, 1));
        assert!((0.0..1.0).contains(&a));
    }
}
