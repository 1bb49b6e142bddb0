//! Shading throughput on one core: `plastic` and the noise marble of the
//! `displaced` benchmark scene (`marbleprobe`: five octaves of 3-D noise)
//! under the three lights of `bench/make_scenes.py` (ambient, distant, point),
//! on the grid of a 32×32-micropolygon patch (33×33 points), as REYES
//! dices it. Reported as shaded points per second of the benchmark thread's
//! own CPU time (on Linux; wall time elsewhere), so that other work on a
//! shared machine does not count against it.
//! `cargo bench -p sheen-shade --bench shading`

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use sheen_diag::{CollectingReporter, SourceMap};
use sheen_math::clock::thread_cpu_ns;
use sheen_math::{Matrix, Vec3};
use sheen_rsl::{compile, CompileOptions, ParamOverride, ParamValue, ShaderProgram};
use sheen_shade::{Global, Grid, GridShaders, ObjectInfo, ShaderBinding, ShadingContext, ShadingEnv};
use std::sync::Arc;

fn shader(relative: &str) -> Arc<ShaderProgram> {
    let path = format!("{}/../../{relative}", env!("CARGO_MANIFEST_DIR"));
    let map = SourceMap::new();
    let file = map.add(path.as_str(), std::fs::read_to_string(&path).unwrap());
    let (p, d) = compile(&map, file, &CompileOptions::default());
    assert!(!d.has_errors(), "{}", d.render(&map));
    p.unwrap()
}

fn set(p: &ShaderProgram, name: &str, v: &[f32]) -> ParamOverride {
    ParamOverride { index: p.param(name).unwrap().0, value: ParamValue::Floats(v.to_vec()) }
}

/// Points of a patch facing the camera ten units away, normals spread over
/// a cone so that the distant and point lights reach some points and miss
/// others, as on a sphere.
fn patch(k: usize) -> Grid {
    let mut g = Grid::new(k, k);
    let step = 1.0 / (k - 1) as f32;
    for j in 0..k {
        for i in 0..k {
            let (u, v) = (i as f32 * step, j as f32 * step);
            let n = Vec3::new(u - 0.5, v - 0.5, -0.7).normalize();
            let idx = j * k + i;
            g.set3(Global::P, idx, n + Vec3::new(0.0, 0.0, 10.0));
            g.set3(Global::N, idx, n);
            g.set3(Global::Ng, idx, n);
            g.set1(Global::u, idx, u);
            g.set1(Global::v, idx, v);
            g.set1(Global::s, idx, u);
            g.set1(Global::t, idx, v);
        }
    }
    g.fill1(Global::du, step);
    g.fill1(Global::dv, step);
    g
}

/// Criterion's measurement as the benchmark thread's CPU time.
struct ThreadCpu;

impl Measurement for ThreadCpu {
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

/// Nanoseconds of CPU time, and points per CPU second.
struct CpuFormatter;

impl ValueFormatter for CpuFormatter {
    fn scale_values(&self, _typical: f64, values: &mut [f64]) -> &'static str {
        for v in values {
            *v /= 1e3;
        }
        "µs cpu"
    }
    fn scale_throughputs(&self, _typical: f64, throughput: &Throughput, values: &mut [f64]) -> &'static str {
        let per = match *throughput {
            Throughput::Elements(n)
            | Throughput::Bytes(n)
            | Throughput::BytesDecimal(n)
            | Throughput::Bits(n) => n as f64,
        };
        for v in values {
            *v = per * 1e3 / *v;
        }
        "M points/s/core"
    }
    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

fn shading(c: &mut Criterion<ThreadCpu>) {
    let plastic = shader("shaders/plastic.sl");
    let marble = shader("crates/sheen-rsl/tests/corpus/marbleprobe.sl");
    let amb = shader("shaders/ambientlight.sl");
    let dist = shader("shaders/distantlight.sl");
    let point = shader("shaders/pointlight.sl");
    // The lights of bench/make_scenes.py.
    let a = [set(&amb, "intensity", &[0.08])];
    let d = [
        set(&dist, "intensity", &[0.9]),
        set(&dist, "from", &[-4.0, 6.0, -5.0]),
        set(&dist, "to", &[0.0; 3]),
    ];
    let p = [
        set(&point, "intensity", &[40.0]),
        set(&point, "from", &[5.0, 4.0, -6.0]),
        set(&point, "lightcolor", &[1.0, 0.9, 0.8]),
    ];
    let bind = |program, overrides| ShaderBinding { program, overrides, shader_to_world: Matrix::IDENTITY };
    let lights = [bind(&amb, &a[..]), bind(&dist, &d[..]), bind(&point, &p[..])];
    let reporter = CollectingReporter::default();
    let env = ShadingEnv {
        camera_to_screen: Matrix::perspective(0.7, 0.1, 1000.0),
        clipping: (0.1, 1000.0),
        ..ShadingEnv::new(&reporter)
    };
    let object = ObjectInfo { name: "bench".into(), ..Default::default() };
    let k = 33;
    let mut group = c.benchmark_group("shading a 33x33 grid under 3 lights");
    group.throughput(Throughput::Elements((k * k) as u64));
    for (name, surface) in [("plastic", &plastic), ("marbleprobe", &marble)] {
        let shaders =
            GridShaders { surface: Some(bind(surface, &[])), lights: &lights, ..Default::default() };
        // Shading reads P, N and Ng and writes I, Ci and Oi, so the same
        // grid can be shaded again and again.
        let mut grid = patch(k);
        let mut ctx = ShadingContext::new();
        group.bench_function(name, |b| b.iter(|| ctx.shade(&env, &object, &mut grid, &shaders)));
        assert!(reporter.take().is_empty(), "{name} warned");
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(ThreadCpu);
    targets = shading
}
criterion_main!(benches);
