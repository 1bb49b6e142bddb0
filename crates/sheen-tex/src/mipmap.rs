//! Resampling pictures (to a power of two, or to the next mip level) with
//! a separable filter, honouring the wrap modes at the edges.

use crate::file::level_sizes;
use crate::{Image, Wrap};

/// The filter that makes each texel of a resized picture or of a coarser
/// mip level. Widths are in texels of the picture being made, so "box" 1×1
/// makes each texel of the next level the mean of the 2×2 it covers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResampleFilter {
    pub shape: Shape,
    pub swidth: f32,
    pub twidth: f32,
}

/// The filters `MakeTexture` and `sheen txmake` know (rib.md §4 shapes, one
/// dimension at a time).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    Box,
    Triangle,
    Gaussian,
    CatmullRom,
    Mitchell,
    /// Lanczos-windowed sinc.
    Sinc,
}

impl Default for ResampleFilter {
    fn default() -> ResampleFilter {
        ResampleFilter { shape: Shape::Box, swidth: 1.0, twidth: 1.0 }
    }
}

impl ResampleFilter {
    /// What makes mip levels unless a filter is asked for (`sheen txmake`
    /// without `-filter`, pictures mip-mapped when first used): the
    /// Mitchell–Netravali cubic 2.5 texels of the level wide (five of the
    /// level above). The box of four lets through much of what lies past
    /// the level's Nyquist limit while blurring what lies below it; the
    /// cubic cuts near the limit. Two texels wide it is sharpest, but
    /// trilinear lookups then alias; 2.5 keeps the near checks of the
    /// floor test sharper than the box does and its horizon grey
    /// (docs/texture-filtering.md).
    pub const MIPMAP: ResampleFilter = ResampleFilter { shape: Shape::Mitchell, swidth: 2.5, twidth: 2.5 };

    /// The filter a `MakeTexture` name and widths mean; an unknown name or
    /// an unusable width is an error naming what is accepted.
    pub fn parse(name: &str, swidth: f32, twidth: f32) -> Result<ResampleFilter, String> {
        let shape = match name.to_ascii_lowercase().as_str() {
            "box" => Shape::Box,
            "triangle" => Shape::Triangle,
            "gaussian" => Shape::Gaussian,
            "catmull-rom" | "separable-catmull-rom" => Shape::CatmullRom,
            "mitchell" => Shape::Mitchell,
            "sinc" | "lanczos" => Shape::Sinc,
            other => {
                return Err(format!(
                    "there is no texture filter \"{other}\"; use box, triangle, gaussian, catmull-rom, mitchell or sinc"
                ))
            }
        };
        for w in [swidth, twidth] {
            if !(w.is_finite() && (0.5..=16.0).contains(&w)) {
                return Err(format!("the filter width {w} is not between 0.5 and 16"));
            }
        }
        Ok(ResampleFilter { shape, swidth, twidth })
    }

    /// The weight at `d` texels from the centre for a filter `width` wide.
    fn weight(&self, d: f32, width: f32) -> f32 {
        let h = width * 0.5;
        if d < -h || d >= h {
            return 0.0;
        }
        let t = 4.0 * d.abs() / width;
        match self.shape {
            Shape::Box => 1.0,
            Shape::Triangle => 1.0 - d.abs() / h,
            Shape::Gaussian => (-8.0 * (d / width) * (d / width)).exp(),
            Shape::CatmullRom => cubic(t, 0.0, 0.5),
            Shape::Mitchell => cubic(t, 1.0 / 3.0, 1.0 / 3.0),
            Shape::Sinc => sinc(d) * sinc(d / h),
        }
    }
}

fn sinc(x: f32) -> f32 {
    if x.abs() < 1e-4 {
        1.0
    } else {
        let px = std::f32::consts::PI * x;
        px.sin() / px
    }
}

/// The Mitchell–Netravali cubic on t ∈ [0, 2).
fn cubic(t: f32, b: f32, c: f32) -> f32 {
    let (t2, t3) = (t * t, t * t * t);
    if t < 1.0 {
        ((12.0 - 9.0 * b - 6.0 * c) * t3 + (-18.0 + 12.0 * b + 6.0 * c) * t2 + (6.0 - 2.0 * b)) / 6.0
    } else if t < 2.0 {
        ((-b - 6.0 * c) * t3 + (6.0 * b + 30.0 * c) * t2 + (-12.0 * b - 48.0 * c) * t + (8.0 * b + 24.0 * c))
            / 6.0
    } else {
        0.0
    }
}

/// `-resize`: what to round a side to (PRMan's names; the trailing "-"
/// variants mean the same here, since s and t always span [0, 1]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resize {
    None,
    /// The next power of two at or above.
    Up,
    /// The power of two at or below.
    Down,
    /// The nearer power of two.
    Round,
}

impl Resize {
    pub fn parse(name: &str) -> Option<Resize> {
        Some(match name.trim_end_matches('-') {
            "none" | "" => Resize::None,
            "up" => Resize::Up,
            "down" => Resize::Down,
            "round" => Resize::Round,
            _ => return None,
        })
    }

    pub fn size(self, n: u32) -> u32 {
        let n = n.max(1);
        let up = n.next_power_of_two();
        let down = if up == n { n } else { up / 2 };
        match self {
            Resize::None => n,
            Resize::Up => up,
            Resize::Down => down,
            Resize::Round => {
                if n - down < up - n {
                    down
                } else {
                    up
                }
            }
        }
    }
}

/// The taps of one output texel: first source index and weights (already
/// normalised), for one axis.
struct Taps {
    first: i32,
    weights: Vec<f32>,
}

fn taps(src: u32, dst: u32, width: f32, filter: &ResampleFilter) -> Vec<Taps> {
    let scale = src as f32 / dst as f32;
    let stretch = scale.max(1.0);
    let half = 0.5 * width * stretch;
    (0..dst)
        .map(|x| {
            let centre = (x as f32 + 0.5) * scale;
            let first = (centre - half).floor() as i32;
            let last = (centre + half).ceil() as i32;
            let mut weights: Vec<f32> =
                (first..=last).map(|i| filter.weight((i as f32 + 0.5 - centre) / stretch, width)).collect();
            let sum: f32 = weights.iter().sum();
            if sum.abs() > 1e-6 {
                weights.iter_mut().for_each(|w| *w /= sum);
            } else {
                // Only possible for a filter narrower than the spacing:
                // take the nearest texel.
                weights.iter_mut().for_each(|w| *w = 0.0);
                let k = ((centre.floor() as i32 - first) as usize).min(weights.len() - 1);
                weights[k] = 1.0;
            }
            Taps { first, weights }
        })
        .collect()
}

/// `img` resampled to w×h.
pub(crate) fn resample(img: &Image, w: u32, h: u32, filter: &ResampleFilter, wrap: [Wrap; 2]) -> Image {
    if (w, h) == (img.width, img.height)
        && filter.shape == Shape::Box
        && filter.swidth <= 1.0
        && filter.twidth <= 1.0
    {
        return img.clone();
    }
    let c = img.channels;
    // Along s first, into an intermediate w × img.height picture.
    let xs = taps(img.width, w, filter.swidth, filter);
    let mut mid = Image::new(w, img.height, c, img.sample);
    let mut acc = vec![0.0f32; c];
    for y in 0..img.height {
        for (x, tap) in xs.iter().enumerate() {
            acc.fill(0.0);
            for (k, &wt) in tap.weights.iter().enumerate() {
                if let Some(i) = wrap[0].index(tap.first + k as i32, img.width) {
                    for (ch, a) in acc.iter_mut().enumerate() {
                        *a += wt * img.get(i, y, ch);
                    }
                }
            }
            for (ch, a) in acc.iter().enumerate() {
                mid.set(x as u32, y, ch, *a);
            }
        }
    }
    let ys = taps(img.height, h, filter.twidth, filter);
    let mut out = Image::new(w, h, c, img.sample);
    out.tags = img.tags.clone();
    for (y, tap) in ys.iter().enumerate() {
        for x in 0..w {
            acc.fill(0.0);
            for (k, &wt) in tap.weights.iter().enumerate() {
                if let Some(j) = wrap[1].index(tap.first + k as i32, img.height) {
                    for (ch, a) in acc.iter_mut().enumerate() {
                        *a += wt * mid.get(x, j, ch);
                    }
                }
            }
            for (ch, a) in acc.iter().enumerate() {
                out.set(x, y as u32, ch, *a);
            }
        }
    }
    out
}

/// Every mip level of `img`, itself first, down to 1×1.
pub(crate) fn pyramid(img: Image, filter: &ResampleFilter, wrap: [Wrap; 2]) -> Vec<Image> {
    let sizes = level_sizes(img.width, img.height);
    let mut levels = vec![img];
    for &(w, h) in &sizes[1..] {
        let next = resample(levels.last().expect("level 0"), w, h, filter, wrap);
        levels.push(next);
    }
    levels
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SampleType;

    fn ramp(w: u32, h: u32) -> Image {
        let mut img = Image::new(w, h, 1, SampleType::F32);
        for y in 0..h {
            for x in 0..w {
                img.set(x, y, 0, (y * w + x + 1) as f32);
            }
        }
        img
    }

    #[test]
    fn box_levels_average_the_texels_they_cover() {
        let levels = pyramid(ramp(4, 2), &ResampleFilter::default(), [Wrap::Clamp; 2]);
        let sizes: Vec<(u32, u32)> = levels.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(sizes, vec![(4, 2), (2, 1), (1, 1)]);
        // Texels 1 2 5 6 → 3.5; 3 4 7 8 → 5.5; then their mean.
        assert_eq!(levels[1].data, vec![3.5, 5.5]);
        assert_eq!(levels[2].data, vec![4.5]);
    }

    #[test]
    fn resize_rounds_to_powers_of_two() {
        assert_eq!([Resize::Up.size(300), Resize::Down.size(300), Resize::Round.size(300)], [512, 256, 256]);
        assert_eq!([Resize::Round.size(400), Resize::Up.size(256), Resize::None.size(300)], [512, 256, 300]);
    }

    #[test]
    fn wrap_modes_decide_the_texels_beyond_the_edge() {
        // A 2-texel-wide triangle filter reaches one texel past each edge.
        let f = ResampleFilter { shape: Shape::Triangle, swidth: 2.0, twidth: 1.0 };
        let img = ramp(4, 1);
        let at_left = |wrap| resample(&img, 2, 1, &f, [wrap, Wrap::Clamp]).data[0];
        // Texels 1 2 3 4; taps at −1, 0, 1, 2 weigh 1/8, 3/8, 3/8, 1/8, and
        // texel −1 is 1 (clamp), 4 (periodic) or 0 (black).
        assert!((at_left(Wrap::Clamp) - 13.0 / 8.0).abs() < 1e-6);
        assert!((at_left(Wrap::Periodic) - 16.0 / 8.0).abs() < 1e-6);
        assert!((at_left(Wrap::Black) - 12.0 / 8.0).abs() < 1e-6);
    }
}
