//! Filtered lookups per second on one core, into a 1024×1024 RGB texture
//! (8 bits, streamed from Sheen's file through the cache): regions from a
//! tenth of a texel to 64 texels across, up to 8:1 anisotropic, at random
//! places (the worst case: every lookup in new tiles); one-texel regions at
//! random places; and the regions of a shading grid (16×16 neighbours, 3×1.5
//! texels each, 2:1 anisotropic, grid after grid across the texture); and
//! the regions of shading grids 2 texels across at anisotropy 1, 4, 16
//! and 64 (what the anisotropic filter costs: at 16 at most 4× an
//! isotropic lookup).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use sheen_tex::make::{texture_from_image, TextureSettings};
use sheen_tex::{CacheOptions, Footprint, Image, LookupOptions, SampleType, TextureCache, TextureKind, Wrap};

fn rand(k: u32) -> f32 {
    let mut h = k.wrapping_mul(0x9E37_79B9) ^ 0x5bd1_e995;
    h ^= h >> 15;
    h = h.wrapping_mul(0x2c1b_3c6d);
    h ^= h >> 12;
    (h >> 8) as f32 / (1 << 24) as f32
}

fn lookups(c: &mut Criterion) {
    let n = 1024u32;
    let mut img = Image::new(n, n, 3, SampleType::U8);
    for (k, v) in img.data.iter_mut().enumerate() {
        *v = rand(k as u32);
    }
    let path = std::env::temp_dir().join(format!("sheen-bench-{}.tx", std::process::id()));
    let settings = TextureSettings { wrap: [Wrap::Periodic; 2], ..TextureSettings::default() };
    texture_from_image(TextureKind::Plain, img, &path, &settings).unwrap();
    let cache = TextureCache::new(CacheOptions::default());
    let opened = cache.open(path.to_str().unwrap());
    let tex = opened.texture().unwrap();
    const COUNT: u32 = 4096;
    let regions: Vec<Footprint> = (0..COUNT)
        .map(|k| {
            let size = 2f32.powf(rand(4 * k) * 9.3 - 3.3) / n as f32;
            let angle = rand(4 * k + 1) * std::f32::consts::TAU;
            let ratio = 1.0 + 7.0 * rand(4 * k + 2);
            let (c, s) = (angle.cos(), angle.sin());
            let a = (c * size * ratio, s * size * ratio);
            let b = (-s * size, c * size);
            Footprint::parallelogram((rand(4 * k + 3), rand(4 * k + 5)), a, b)
        })
        .collect();
    let texels: Vec<Footprint> = (0..COUNT)
        .map(|k| {
            let (x, y) = ((rand(2 * k) * n as f32).floor(), (rand(2 * k + 1) * n as f32).floor());
            let t = 1.0 / n as f32;
            Footprint::parallelogram((x * t, y * t), (t, 0.0), (0.0, t))
        })
        .collect();
    let grids: Vec<Footprint> = (0..COUNT)
        .map(|k| {
            let (grid, i) = (k / 256, k % 256);
            let t = 1.0 / n as f32;
            let origin = (rand(2 * grid), rand(2 * grid + 1));
            let (u, v) = ((i % 16) as f32, (i / 16) as f32);
            let (a, b) = ((3.0 * t, 0.4 * t), (-0.3 * t, 1.5 * t));
            let corner = (origin.0 + u * a.0 + v * b.0, origin.1 + u * a.1 + v * b.1);
            Footprint::parallelogram(corner, a, b)
        })
        .collect();
    let mut group = c.benchmark_group("texture lookups");
    group.throughput(Throughput::Elements(COUNT as u64));
    let o = LookupOptions::default();
    for (name, set) in [("random regions", &regions), ("one texel", &texels), ("grids", &grids)] {
        group.bench_function(name, |b| {
            let mut s = cache.sampler(tex);
            let mut out = [0.0f32; 3];
            b.iter(|| {
                let mut sum = 0.0;
                for fp in set.iter() {
                    s.texture(fp, &o, 0, &mut out);
                    sum += out[0];
                }
                sum
            })
        });
    }
    group.finish();
    // By anisotropy: the regions of shading grids (16×16 neighbours a
    // short side apart, each grid at a random place and angle), 2 texels
    // across their short side and 1, 4, 16 or 64 times that along: what
    // the probes cost, the tiles and cache lines being shared by
    // neighbours as they are when a grid is shaded.
    let mut group = c.benchmark_group("texture lookups by anisotropy");
    group.throughput(Throughput::Elements(COUNT as u64));
    for ratio in [1.0f32, 4.0, 16.0, 64.0] {
        let set: Vec<Footprint> = (0..COUNT)
            .map(|k| {
                let (grid, i) = (k / 256, k % 256);
                let size = 2.0 / n as f32;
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
            .collect();
        group.bench_function(format!("{ratio}:1"), |b| {
            let mut s = cache.sampler(tex);
            let mut out = [0.0f32; 3];
            b.iter(|| {
                let mut sum = 0.0;
                for fp in set.iter() {
                    s.texture(fp, &o, 0, &mut out);
                    sum += out[0];
                }
                sum
            })
        });
    }
    group.finish();
    let _ = std::fs::remove_file(&path);
}

criterion_group!(benches, lookups);
criterion_main!(benches);
