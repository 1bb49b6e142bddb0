//! Runs the benchmark's lookups by anisotropy (`benches/lookups.rs`)
//! `passes` times, for counting instructions rather than timing them on
//! a loaded machine:
//!
//! ```text
//! valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null \
//!     target/release/examples/lookup_instructions 16 3
//! ```
//!
//! The difference between the counts of 3 passes and of 1, divided by
//! 2 × 4096, is the cost of one lookup with the texture's tiles already
//! read; the first argument is the anisotropy (1, 4, 16, 64).

#[path = "../benches/common/mod.rs"]
mod common;

use sheen_tex::{CacheOptions, LookupOptions, TextureCache};

fn main() {
    let mut args = std::env::args().skip(1);
    let ratio: f32 = args.next().and_then(|a| a.parse().ok()).unwrap_or(1.0);
    let passes: u32 = args.next().and_then(|a| a.parse().ok()).unwrap_or(1);
    let path = std::env::temp_dir().join(format!("sheen-lookup-instructions-{}.tx", std::process::id()));
    common::make_texture(&path);
    let cache = TextureCache::new(CacheOptions::default());
    let opened = cache.open(path.to_str().unwrap());
    let tex = opened.texture().unwrap();
    let set = common::grid_regions(ratio);
    let o = LookupOptions::default();
    let mut s = cache.sampler(tex);
    let mut out = [0.0f32; 3];
    let mut sum = 0.0;
    for _ in 0..passes {
        for fp in &set {
            s.texture(fp, &o, 0, &mut out);
            sum += out[0];
        }
    }
    println!("{ratio}:1, {passes} passes of {} lookups: sum {sum}", set.len());
    let _ = std::fs::remove_file(&path);
}
