//! Filtered lookups per second on one core, into a 1024×1024 RGB texture
//! (8 bits, streamed from Sheen's file through the cache): regions from a
//! tenth of a texel to 64 texels across, up to 8:1 anisotropic, at random
//! places (the worst case: every lookup in new tiles); one-texel regions at
//! random places; and the regions of a shading grid (16×16 neighbours, 3×1.5
//! texels each, 2:1 anisotropic, grid after grid across the texture); and
//! the regions of shading grids 2 texels across at anisotropy 1, 4, 16
//! and 64 (what the anisotropic filter costs: at 16 at most 4× an
//! isotropic lookup).

mod common;

use common::{rand, COUNT};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use sheen_tex::{CacheOptions, Footprint, LookupOptions, TextureCache};

fn lookups(c: &mut Criterion) {
    let n = common::SIDE;
    let path = std::env::temp_dir().join(format!("sheen-bench-{}.tx", std::process::id()));
    common::make_texture(&path);
    let cache = TextureCache::new(CacheOptions::default());
    let opened = cache.open(path.to_str().unwrap());
    let tex = opened.texture().unwrap();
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
    // By anisotropy: the regions of shading grids 2 texels across and 1,
    // 4, 16 or 64 times that along (common::grid_regions).
    let mut group = c.benchmark_group("texture lookups by anisotropy");
    group.throughput(Throughput::Elements(COUNT as u64));
    for ratio in [1.0f32, 4.0, 16.0, 64.0] {
        let set = common::grid_regions(ratio);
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
