//! The hider's sampler alone (`sheen_reyes::bench`): one 32×32-pixel
//! bucket at 4×4 samples under three layers of opaque half-pixel
//! micropolygons, still and moving across the shutter, in micropolygons
//! and samples per second on one thread. Timed in the thread's own CPU
//! time (Linux's per-thread CPU clock; wall time elsewhere), so that other
//! work on the machine's two cores does not count.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use sheen_reyes::bench::SamplerBench;
use std::time::{Duration, Instant};

/// The calling thread's CPU time, from Linux's per-thread CPU clock (to
/// the nanosecond: the scheduler's statistics move in ticks, coarser than
/// a bucket); wall time elsewhere.
fn thread_cpu(start: Instant) -> Duration {
    #[cfg(target_os = "linux")]
    {
        #[repr(C)]
        struct Timespec {
            sec: i64,
            nsec: i64,
        }
        extern "C" {
            fn clock_gettime(clock: i32, t: *mut Timespec) -> i32;
        }
        const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
        let mut t = Timespec { sec: 0, nsec: 0 };
        // SAFETY: `t` is a valid timespec (two 64-bit fields on 64-bit
        // Linux) for the call to fill.
        if unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut t) } == 0 {
            return Duration::new(t.sec as u64, t.nsec as u32);
        }
    }
    start.elapsed()
}

fn sampler(c: &mut Criterion) {
    let benches = [("still", SamplerBench::still()), ("moving", SamplerBench::moving())];
    for (name, mut bench) in benches {
        let mut group = c.benchmark_group(format!("sampler/{name}"));
        for (unit, count) in [("micropolygons", bench.micropolygons()), ("samples", bench.samples())] {
            group.throughput(Throughput::Elements(count as u64));
            group.bench_function(unit, |b| {
                b.iter_custom(|iters| {
                    let start = Instant::now();
                    let t0 = thread_cpu(start);
                    for _ in 0..iters {
                        std::hint::black_box(bench.run());
                    }
                    thread_cpu(start) - t0
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, sampler);
criterion_main!(benches);
