//! The hider's sampler alone (`sheen_reyes::bench`): one 32×32-pixel
//! bucket at 4×4 samples under three layers of opaque half-pixel
//! micropolygons, still and moving across the shutter, in micropolygons
//! and samples per second on one thread. Timed in the thread's own CPU
//! time (Linux's per-thread CPU clock; wall time elsewhere), so that other
//! work on the machine's two cores does not count.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use sheen_math::clock::thread_cpu_ns;
use sheen_reyes::bench::SamplerBench;
use std::time::Duration;

fn sampler(c: &mut Criterion) {
    let benches = [("still", SamplerBench::still()), ("moving", SamplerBench::moving())];
    for (name, mut bench) in benches {
        let mut group = c.benchmark_group(format!("sampler/{name}"));
        for (unit, count) in [("micropolygons", bench.micropolygons()), ("samples", bench.samples())] {
            group.throughput(Throughput::Elements(count as u64));
            group.bench_function(unit, |b| {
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
}

criterion_group!(benches, sampler);
criterion_main!(benches);
