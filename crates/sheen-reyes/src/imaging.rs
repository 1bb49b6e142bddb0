//! The imaging pipeline after filtering (rib.md §5): exposure on colour,
//! then quantization with dither on colour and alpha (or on whatever
//! channels a display quantizes).

use crate::rng;
use sheen_scene::Quantize;

/// `Exposure gain gamma` and `Quantize one min max dither`, checked, with
/// the value that 0 maps to (a display's `"quantize" [zero one min max]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Imaging {
    pub gain: f32,
    pub gamma: f32,
    pub zero: f32,
    pub quantize: Quantize,
}

impl Imaging {
    /// c = (c·gain)^(1/gamma) for a colour channel; negative values (from
    /// negative filter lobes) become 0 before a gamma other than 1.
    #[inline]
    pub(crate) fn expose(&self, c: f32) -> f32 {
        let c = c * self.gain;
        if self.gamma == 1.0 {
            c
        } else {
            c.max(0.0).powf(1.0 / self.gamma)
        }
    }

    /// v = clamp(round(zero + (one − zero)·v + dither·ξ), min, max) with
    /// ξ ∈ [−1, 1) drawn from pixel (x, y) and channel `ch`; `one = 0`
    /// leaves v as it is. (The renderer calls [`Imaging::quantize_at`].)
    #[cfg(test)]
    pub(crate) fn quantize(&self, v: f32, x: i32, y: i32, ch: u32) -> f32 {
        self.quantize_at(v, Imaging::dither_pixel(x, y), ch)
    }

    /// The part of pixel (x, y)'s dither that its channels share, for
    /// [`Imaging::quantize_at`].
    #[inline]
    pub(crate) fn dither_pixel(x: i32, y: i32) -> u32 {
        rng::hash_first(x, y, rng::DITHER_SEED)
    }

    /// Quantizes channel `ch` of the pixel whose [`Imaging::dither_pixel`]
    /// is `pixel`: v = clamp(round(zero + (one − zero)·v + dither·ξ), min,
    /// max) with ξ ∈ [−1, 1) drawn from the pixel and channel (the hash's
    /// pixel part made once for all its channels); `one = 0` leaves v as it
    /// is.
    #[inline]
    pub(crate) fn quantize_at(&self, v: f32, pixel: u32, ch: u32) -> f32 {
        let q = &self.quantize;
        if q.one == 0.0 {
            return v;
        }
        let xi = 2.0 * rng::unit(rng::hash_last(pixel, ch)) - 1.0;
        round_half_away(self.zero + (q.one - self.zero) * v + q.dither * xi).clamp(q.min, q.max)
    }
}

/// `f32::round` (halves away from zero) without its libm call, which x86-64
/// has no instruction for before SSE4.1: the same value for every input.
/// Below 2^23 the truncation is exact through i32 and so are `a − t` (t is
/// within a factor of two of a, or 0) and `t + 1`; from 2^23 on every float
/// is whole, and infinities and NaN pass through as they do there.
#[inline]
fn round_half_away(x: f32) -> f32 {
    let a = x.abs();
    if a < 8_388_608.0 {
        let t = a as i32 as f32;
        let r = if a - t >= 0.5 { t + 1.0 } else { t };
        r.copysign(x)
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn imaging(gain: f32, gamma: f32, one: f32, min: f32, max: f32, dither: f32) -> Imaging {
        Imaging { gain, gamma, zero: 0.0, quantize: Quantize { one, min, max, dither } }
    }

    #[test]
    fn exposure_applies_gain_then_gamma() {
        let im = imaging(2.0, 2.2, 0.0, 0.0, 0.0, 0.0);
        assert!((im.expose(0.2) - 0.4f32.powf(1.0 / 2.2)).abs() < 1e-6);
        assert_eq!(im.expose(-1.0), 0.0);
        assert_eq!(imaging(1.5, 1.0, 0.0, 0.0, 0.0, 0.0).expose(0.3), 0.3 * 1.5);
    }

    #[test]
    fn quantize_without_dither_rounds_and_clamps_exactly() {
        let im = imaging(1.0, 1.0, 255.0, 0.0, 255.0, 0.0);
        for (v, q) in
            [(0.0, 0.0), (0.5, 128.0), (0.499, 127.0), (1.0, 255.0), (1.7, 255.0), (-0.2, 0.0), (0.2, 51.0)]
        {
            assert_eq!(im.quantize(v, 3, 4, 0), q, "{v}");
        }
        let im = imaging(1.0, 1.0, 1000.0, 10.0, 900.0, 0.0);
        assert_eq!(im.quantize(0.0, 0, 0, 1), 10.0);
        assert_eq!(im.quantize(0.95, 0, 0, 1), 900.0);
        assert_eq!(im.quantize(0.3333, 0, 0, 1), 333.0);
        assert_eq!(imaging(1.0, 1.0, 0.0, 0.0, 0.0, 0.5).quantize(0.123, 1, 1, 0), 0.123, "one = 0: float");
        // A display's zero: [zero one min max] = [10 110 0 255] maps 0.5 to 60.
        let im = Imaging { zero: 10.0, ..imaging(1.0, 1.0, 110.0, 0.0, 255.0, 0.0) };
        assert_eq!(im.quantize(0.5, 0, 0, 0), 60.0);
    }

    #[test]
    fn rounding_without_libm_matches_round_to_the_bit() {
        let mut values = vec![0.0f32, -0.0, 0.5, -0.5, 1.5, 2.5, -2.5, 0.49999997, 8_388_607.5, 8_388_608.0];
        values.extend([16_777_217.0, f32::MAX, f32::MIN_POSITIVE, 1e-45, f32::INFINITY, f32::NEG_INFINITY]);
        for k in 0..200_000u32 {
            let h = rng::hash(k as i32, 3, 1, 9);
            // Whole range by bits, and the quantizer's range finely.
            values.push(f32::from_bits(h));
            values.push((h >> 8) as f32 / 16_384.0 - 300.0);
            values.push(k as f32 * 0.5 - 50_000.0);
        }
        for v in values {
            let (want, got) = (v.round(), round_half_away(v));
            assert!(
                want.to_bits() == got.to_bits() || (want.is_nan() && got.is_nan()),
                "{v}: {want} vs {got}"
            );
        }
    }

    #[test]
    fn dither_stays_within_its_amplitude_and_averages_out() {
        let im = imaging(1.0, 1.0, 255.0, 0.0, 255.0, 0.5);
        let v = 100.3 / 255.0;
        let (mut sum, mut seen) = (0.0, std::collections::BTreeSet::new());
        let n = 20_000;
        for k in 0..n {
            let q = im.quantize(v, k % 200, k / 200, (k % 4) as u32);
            // round(100.3 + [-0.5, 0.5)) ∈ {100, 101}
            assert!(q == 100.0 || q == 101.0, "{q}");
            seen.insert(q as i32);
            sum += q as f64;
        }
        assert_eq!(seen.len(), 2);
        // E[round(100.3 + ξ/2)] = 100.3 for ξ uniform in [-1, 1].
        assert!((sum / n as f64 - 100.3).abs() < 0.02, "{}", sum / n as f64);
        // The same pixel and channel always dither the same way.
        assert_eq!(im.quantize(v, 7, 9, 2), im.quantize(v, 7, 9, 2));
    }
}
