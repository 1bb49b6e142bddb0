//! Deterministic "random" numbers: a hash of integer coordinates and a fixed
//! seed, so that sample positions and dither depend only on where they are,
//! never on which thread computed them or in what order.

/// Seed of the sample positions within pixels.
pub(crate) const SAMPLE_SEED: u32 = 0x5eed_0001;
/// Seed of the quantizer's dither.
pub(crate) const DITHER_SEED: u32 = 0x5eed_0002;
/// Seeds of the samples' times in the shutter and points on the lens.
pub(crate) const TIME_SEED: u32 = 0x5eed_0003;
pub(crate) const LENS_SEED: u32 = 0x5eed_0004;
/// Per-sample values for dissolving level-of-detail representations.
pub(crate) const DISSOLVE_SEED: u32 = 0x5eed_0005;

/// The finalizer of MurmurHash3: every input bit flips each output bit with
/// probability about ½.
#[inline]
fn mix(mut h: u32) -> u32 {
    h ^= h >> 16;
    h = h.wrapping_mul(0x85eb_ca6b);
    h ^= h >> 13;
    h = h.wrapping_mul(0xc2b2_ae35);
    h ^ (h >> 16)
}

/// A well-mixed 32-bit hash of (x, y, k) under `seed`.
#[inline]
pub(crate) fn hash(x: i32, y: i32, k: u32, seed: u32) -> u32 {
    hash_last(hash_first(x, y, seed), k)
}

/// [`hash`] in two steps, for many values of k at the same (x, y): the
/// part that depends on (x, y) and the seed only...
#[inline]
pub(crate) fn hash_first(x: i32, y: i32, seed: u32) -> u32 {
    let h = mix(seed ^ (x as u32).wrapping_mul(0x9e37_79b1));
    mix(h ^ (y as u32).wrapping_mul(0x7feb_352d))
}

/// ...and the rest: `hash(x, y, k, seed) == hash_last(hash_first(x, y, seed), k)`.
#[inline]
pub(crate) fn hash_last(first: u32, k: u32) -> u32 {
    mix(first ^ k.wrapping_mul(0x846c_a68b))
}

/// Two values spread over [0, 1) (16 bits each) for item `k` of the thing
/// whose hash is `h`.
#[inline]
pub(crate) fn pair(h: u32, k: u32) -> (f32, f32) {
    let h = mix(h ^ (k + 1).wrapping_mul(0x9e37_79b9));
    ((h & 0xffff) as f32 * (1.0 / 65536.0), (h >> 16) as f32 * (1.0 / 65536.0))
}

/// 32 well-mixed bits for item `k` of the thing whose hash is `h` (four
/// bytes of jitter on a lattice of 256 steps).
#[inline]
pub(crate) fn lattice_bits(h: u32, k: u32) -> u32 {
    mix(h ^ (k + 1).wrapping_mul(0x9e37_79b9))
}

/// A hash as a float uniformly spread over [0, 1) (24 bits).
#[inline]
pub(crate) fn unit(h: u32) -> f32 {
    (h >> 8) as f32 * (1.0 / 16_777_216.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_values_are_spread_over_the_interval() {
        let mut buckets = [0u32; 10];
        let n = 100_000;
        for i in 0..n {
            let u = unit(hash(i % 317, i / 317, 3, SAMPLE_SEED));
            assert!((0.0..1.0).contains(&u));
            buckets[(u * 10.0) as usize] += 1;
        }
        for b in buckets {
            assert!((b as f32 - 10_000.0).abs() < 400.0, "{buckets:?}");
        }
    }

    #[test]
    fn pairs_are_uniform_and_uncorrelated() {
        let (mut sx, mut sy, mut sxy) = (0.0f64, 0.0f64, 0.0f64);
        let n = 50_000;
        for i in 0..n {
            let (x, y) = pair(hash(i % 100, i / 100, 0, SAMPLE_SEED), (i % 16) as u32);
            assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
            sx += x as f64;
            sy += y as f64;
            sxy += (x as f64 - 0.5) * (y as f64 - 0.5);
        }
        let n = n as f64;
        assert!((sx / n - 0.5).abs() < 0.01 && (sy / n - 0.5).abs() < 0.01);
        // The covariance of independent uniforms is 0 (variance is 1/12).
        assert!((sxy / n).abs() < 0.002, "{}", sxy / n);
    }

    #[test]
    fn neighbouring_inputs_give_unrelated_outputs() {
        assert_ne!(hash(0, 0, 0, 1), hash(1, 0, 0, 1));
        assert_ne!(hash(0, 0, 0, 1), hash(0, 1, 0, 1));
        assert_ne!(hash(0, 0, 0, 1), hash(0, 0, 1, 1));
        assert_ne!(hash(0, 0, 0, 1), hash(0, 0, 0, 2));
        assert_eq!(hash(-5, 7, 2, 9), hash(-5, 7, 2, 9));
    }
}
