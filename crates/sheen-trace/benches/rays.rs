//! Rays per second on one core, and build times, on the project's
//! `occlusion` benchmark scene (`shared/bench/make_scenes.py`): the torus
//! knot tube (2000×100 quads, closed both ways, its vertices rounded to 5
//! decimals as the RIB prints them) under `Rotate -90 1 0 0`, on the
//! 24×24 ground plane at y = −1.4. From the centre of every knot quad
//! (12.8 M rays), 64 directions cosine-distributed about the quad's outward
//! normal (stratified 8×8, jittered by a hash: deterministic), tmin 0.01,
//! tmax ∞ — the rays of the scene's 64-sample `aomatte`.
//!
//! Scenes: `flat` (everything in scene space in one mesh, the tube as one
//! 2000×100 grid), `grids` (the same, the tube diced into 800 grids of
//! 25×10 quads as a REYES renderer would give them), `instanced` (the knot
//! mesh in its own space under the rotation, and the plane, as two
//! instances). `SHEEN_TRACE_STRIDE=N` keeps the rays of every N-th quad
//! only, for a quicker run (they are less coherent, so slower per ray).
//!
//! Ray queries are timed in the benchmarking thread's CPU time (Linux's
//! per-thread scheduler statistics; wall time elsewhere), so the other
//! builds sharing the machine's two cores do not count against them; the
//! builds, which run on several threads, are timed on the wall clock.

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion, SamplingMode, Throughput};
mod knot;

use knot::*;
use sheen_math::clock::thread_cpu_ns;
use sheen_trace::{Mesh, Scene};

struct CpuTime;

impl Measurement for CpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns().saturating_sub(start)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &CpuFormatter
    }
}

/// Shows CPU nanoseconds as milliseconds and element throughput as M/s.
struct CpuFormatter;

impl ValueFormatter for CpuFormatter {
    fn scale_values(&self, _typical: f64, values: &mut [f64]) -> &'static str {
        values.iter_mut().for_each(|v| *v *= 1e-6);
        "ms cpu"
    }
    fn scale_throughputs(&self, _typical: f64, t: &Throughput, values: &mut [f64]) -> &'static str {
        let n = match *t {
            Throughput::Elements(n)
            | Throughput::Bytes(n)
            | Throughput::BytesDecimal(n)
            | Throughput::Bits(n) => n,
        };
        values.iter_mut().for_each(|v| *v = n as f64 * 1e3 / *v);
        "M/s cpu"
    }
    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

fn one_thread<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map(|p| p.install(f))
        .unwrap_or_else(|_| panic!("pool"))
}

fn ray_benches(c: &mut Criterion<CpuTime>) {
    let stride =
        std::env::var("SHEEN_TRACE_STRIDE").ok().and_then(|s| s.parse().ok()).unwrap_or(1usize).max(1);
    let pts = knot_points();
    let rays = rays(&pts, stride);
    let scenes = [
        ("flat", Scene::from_grids(flat_grids(&pts, NU, NV))),
        ("grids", Scene::from_grids(flat_grids(&pts, 25, 10))),
        ("instanced", instanced(&pts)),
    ];
    for (name, s) in &scenes {
        let st = s.stats();
        let mut occ = vec![false; rays.len()];
        s.occluded_batch(&rays, &mut occ);
        let frac = occ.iter().filter(|&&o| o).count() as f64 / rays.len() as f64;
        eprintln!(
            "{name}: {} grids, {} triangles in {} quad blocks, {} nodes, {} leaves, depth {}, \
             structure {:.1} MB, positions {:.1} MB, built in {:.3} s (all cores); {} rays, {:.1}% occluded",
            s.grid_count(),
            st.triangles,
            st.quad_blocks,
            st.nodes,
            st.leaves,
            st.depth,
            st.memory_bytes as f64 / 1e6,
            st.geometry_bytes as f64 / 1e6,
            st.build_seconds,
            rays.len(),
            100.0 * frac
        );
    }

    let mut g = c.benchmark_group("rays");
    g.sampling_mode(SamplingMode::Flat).sample_size(10).throughput(Throughput::Elements(rays.len() as u64));
    for (name, s) in &scenes {
        let mut occ = vec![false; rays.len()];
        g.bench_function(format!("occlusion/{name}"), |b| b.iter(|| s.occluded_batch(&rays, &mut occ)));
        let mut hits = vec![None; rays.len()];
        g.bench_function(format!("closest/{name}"), |b| b.iter(|| s.intersect_batch(&rays, &mut hits)));
    }
    g.finish();
}

fn build_benches(c: &mut Criterion) {
    let pts = knot_points();
    let mut g = c.benchmark_group("build");
    g.sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .throughput(Throughput::Elements((NU * NV + 1) as u64));
    g.bench_function("flat/all-cores", |b| {
        b.iter_batched(|| flat_grids(&pts, NU, NV), Mesh::new, BatchSize::PerIteration)
    });
    g.bench_function("flat/one-core", |b| {
        b.iter_batched(
            || flat_grids(&pts, NU, NV),
            |grids| one_thread(|| Mesh::new(grids)),
            BatchSize::PerIteration,
        )
    });
    g.bench_function("grids/all-cores", |b| {
        b.iter_batched(|| flat_grids(&pts, 25, 10), Mesh::new, BatchSize::PerIteration)
    });
    g.finish();
}

criterion_group! {
    name = rays_group;
    config = Criterion::default().with_measurement(CpuTime);
    targets = ray_benches
}
criterion_group!(build_group, build_benches);
criterion_main!(rays_group, build_group);
