//! The pixel filter alone (`sheen_reyes::bench`): one 16×16-pixel bucket
//! (the renderer's default) of resolved samples, over the bucket grown by
//! the filter's reach as the sampler hands them over, filtered into its
//! pixels, in pixels per second on one thread. First the `spheres` scene's
//! filter, Gaussian 2×2 at 4×4 samples, then the same with three floats of
//! output variables, the default box, wider separable filters, and the
//! radial Catmull–Rom and the disk (not separable: the direct 2-D path).
//! Timed in the thread's own CPU time (Linux's per-thread CPU clock; wall
//! time elsewhere), so that other work on the machine's two cores does not
//! count.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use sheen_math::clock::thread_cpu_ns;
use sheen_reyes::bench::FilterBench;
use sheen_scene::FilterKind;
use std::time::Duration;

fn filter(c: &mut Criterion) {
    let cases = [
        ("gaussian 2, 4x4", FilterKind::Gaussian, 2.0, (4, 4), 0),
        ("gaussian 2, 4x4, 3 aov floats", FilterKind::Gaussian, 2.0, (4, 4), 3),
        ("box 1, 4x4", FilterKind::Box, 1.0, (4, 4), 0),
        ("gaussian 2, 3x3", FilterKind::Gaussian, 2.0, (3, 3), 0),
        ("separable-catmull-rom 4, 4x4", FilterKind::SeparableCatmullRom, 4.0, (4, 4), 0),
        ("sinc 4, 3x3", FilterKind::Sinc, 4.0, (3, 3), 0),
        ("catmull-rom 4, 4x4 (2-D)", FilterKind::CatmullRom, 4.0, (4, 4), 0),
        ("disk 2, 4x4 (2-D)", FilterKind::Disk, 2.0, (4, 4), 0),
    ];
    let mut group = c.benchmark_group("filter");
    for (name, kind, width, samples, stride) in cases {
        let mut bench = FilterBench::new(kind, width, samples, 16, stride);
        group.throughput(Throughput::Elements(bench.pixels() as u64));
        group.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let t0 = thread_cpu_ns();
                for _ in 0..iters {
                    std::hint::black_box(bench.run());
                }
                Duration::from_nanos(thread_cpu_ns() - t0)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, filter);
criterion_main!(benches);
