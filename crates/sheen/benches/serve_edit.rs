//! `sheen serve`'s answer to a parameter edit: from setting `Kd` of a
//! `plastic` instance in the bench's `spheres` scene (1280×720, 4×4
//! samples) to the first finished bucket of the new image, through the
//! same `Session` the server's worker uses. Each render is stopped after
//! its first bucket, as the next edit would stop it.
//!
//! `cargo bench -p sheen --bench serve_edit` (needs python3 for
//! bench/make_scenes.py).

use criterion::{criterion_group, criterion_main, Criterion};
use serde_json::json;
use sheen::serve::session::Session;
use sheen_reyes::{FinishedBucket, Progress};
use std::path::Path;
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

/// Notes when the first bucket finished, then asks the render to stop.
#[derive(Debug, Default)]
struct FirstBucket {
    at: OnceLock<Instant>,
}

impl Progress for FirstBucket {
    fn report(&self, _: usize, _: usize) {}
    fn bucket(&self, _: &FinishedBucket) {
        self.at.get_or_init(Instant::now);
    }
    fn cancelled(&self) -> bool {
        self.at.get().is_some()
    }
}

fn edit_to_first_bucket(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("sheen-bench-serve-{}", std::process::id()));
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench/make_scenes.py");
    let made = std::process::Command::new("python3").arg(&script).arg(&dir).status();
    assert!(made.is_ok_and(|s| s.success()), "python3 {} failed", script.display());
    let mut session = Session::open(&dir.join("spheres.rib")).expect("the spheres scene");
    let scene = session.to_json();
    let instance = scene["instances"]
        .as_array()
        .and_then(|list| list.iter().find(|i| i["shader"] == "plastic"))
        .and_then(|i| i["id"].as_u64())
        .expect("a plastic instance") as usize;
    let mut kd = 0.5;
    let mut group = c.benchmark_group("serve");
    group.sample_size(20).measurement_time(Duration::from_secs(8));
    group.bench_function("spheres: Kd edit to first bucket", |b| {
        b.iter_custom(|iterations| {
            let mut total = Duration::ZERO;
            for _ in 0..iterations {
                kd = if kd == 0.5 { 0.9 } else { 0.5 };
                let first = Arc::new(FirstBucket::default());
                let start = Instant::now();
                session.set_param(instance, "Kd", &json!([kd])).expect("Kd is set");
                session.render(first.clone(), None).expect("a frame");
                total += first.at.get().expect("a bucket finished").duration_since(start);
            }
            total
        })
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, edit_to_first_bucket);
criterion_main!(benches);
