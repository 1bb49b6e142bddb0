//! What the lookup benchmark and the instruction counter
//! (`examples/lookup_instructions.rs`) share: the texture and the regions.

use sheen_tex::make::{texture_from_image, TextureSettings};
use sheen_tex::{Footprint, Image, SampleType, TextureKind, Wrap};
use std::path::Path;

/// The side of the benchmark's texture.
pub const SIDE: u32 = 1024;

/// Lookups in each set of regions.
pub const COUNT: u32 = 4096;

/// A number in [0, 1) from `k`.
pub fn rand(k: u32) -> f32 {
    let mut h = k.wrapping_mul(0x9E37_79B9) ^ 0x5bd1_e995;
    h ^= h >> 15;
    h = h.wrapping_mul(0x2c1b_3c6d);
    h ^= h >> 12;
    (h >> 8) as f32 / (1 << 24) as f32
}

/// Writes a 1024² RGB 8-bit texture of random texels to `path`.
pub fn make_texture(path: &Path) {
    let mut img = Image::new(SIDE, SIDE, 3, SampleType::U8);
    for (k, v) in img.data.iter_mut().enumerate() {
        *v = rand(k as u32);
    }
    let settings = TextureSettings { wrap: [Wrap::Periodic; 2], ..TextureSettings::default() };
    texture_from_image(TextureKind::Plain, img, path, &settings).unwrap();
}

/// The regions of shading grids (16×16 neighbours a short side apart,
/// each grid at a random place and angle), 2 texels across their short
/// side and `ratio` times that along: what the probes cost, the tiles
/// and cache lines being shared by neighbours as they are when a grid is
/// shaded.
pub fn grid_regions(ratio: f32) -> Vec<Footprint> {
    (0..COUNT)
        .map(|k| {
            let (grid, i) = (k / 256, k % 256);
            let size = 2.0 / SIDE as f32;
            let angle = rand(3 * grid + 1) * std::f32::consts::TAU;
            let (c, s) = (angle.cos(), angle.sin());
            let long = (c * size * ratio, s * size * ratio);
            let short = (-s * size, c * size);
            let (u, v) = ((i % 16) as f32, (i / 16) as f32);
            let (x, y) = (rand(3 * grid), rand(3 * grid + 2));
            // Neighbours along u are a long side apart, along v a short one.
            let centre = (x + u * long.0 + v * short.0, y + u * long.1 + v * short.1);
            Footprint::centred(centre, long, short)
        })
        .collect()
}
