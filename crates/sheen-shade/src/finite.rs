//! The guard that keeps NaN and infinity out of pictures: after a shader
//! runs, its results that are not finite numbers are replaced by 0 and
//! counted per shader, for one warning per shader with the total.

use sheen_diag::{Diagnostic, Reporter};
use std::collections::BTreeMap;
use std::sync::Mutex;

/// Non-finite shading results seen over a render, by shader name; shared
/// by every thread and reported once at the end (so the warning and its
/// count do not depend on how the work was split).
#[derive(Default)]
pub struct NonFiniteTally {
    points: Mutex<BTreeMap<String, u64>>,
}

impl NonFiniteTally {
    pub fn new() -> NonFiniteTally {
        NonFiniteTally::default()
    }

    fn add(&self, shader: &str, points: u64) {
        let mut counts = self.points.lock().unwrap_or_else(|e| e.into_inner());
        *counts.entry(shader.to_string()).or_default() += points;
    }

    /// One warning per shader that gave non-finite results, with how many
    /// shaded points were repaired.
    pub fn report(&self, reporter: &dyn Reporter) {
        let counts = self.points.lock().unwrap_or_else(|e| e.into_inner());
        for (shader, &points) in counts.iter() {
            reporter.report(message(shader, points));
        }
    }
}

fn message(shader: &str, points: u64) -> Diagnostic {
    let plural = if points == 1 { "" } else { "s" };
    Diagnostic::warning(format!(
        "shader `{shader}` gave a value that is not a number (NaN or infinity) at {points} shaded point{plural}; \
         it was replaced by 0 (look for a division by something that can be 0, or sqrt, log or pow out of its domain)"
    ))
}

/// Replaces the non-finite values in `values` by those of `fallback` (or 0
/// without one), returning how many points (of `points`, the values
/// planar with `values.len() / points` components) had any.
pub(crate) fn repair(values: &mut [f32], points: usize, fallback: Option<&[f32]>) -> u64 {
    if points == 0 || all_finite(values) {
        return 0;
    }
    let components = values.len() / points;
    let mut bad = 0;
    for i in 0..points {
        let mut any = false;
        for c in 0..components {
            let k = c * points + i;
            if !values[k].is_finite() {
                values[k] = fallback.and_then(|f| f.get(k)).copied().filter(|v| v.is_finite()).unwrap_or(0.0);
                any = true;
            }
        }
        bad += any as u64;
    }
    bad
}

/// Every value is a finite number: a test of chunks without a branch per
/// value, so that it vectorises (every grid's colours pass through it).
fn all_finite(values: &[f32]) -> bool {
    let mut ok = true;
    all_finite_lanes(values, &mut ok);
    ok
}

crate::lanes::simd_fn! {
    /// [`all_finite`] as wide as the processor goes.
    fn all_finite_lanes(values: &[f32], ok: &mut bool) {
        const LANES: usize = 64;
        let mut chunks = values.chunks_exact(LANES);
        let whole = chunks.all(|c| c.iter().fold(true, |ok, v| ok & v.is_finite()));
        *ok = whole && chunks.remainder().iter().all(|v| v.is_finite());
    }
}

/// Counts `points` repaired results of `shader`: in the render's tally, or
/// with no tally (a library user shading grids by hand) as a warning now.
pub(crate) fn note(tally: Option<&NonFiniteTally>, reporter: &dyn Reporter, shader: &str, points: u64) {
    if points == 0 {
        return;
    }
    match tally {
        Some(t) => t.add(shader, points),
        None => reporter.report(message(shader, points)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repair_counts_points_not_components() {
        // Two points of a colour, planar: point 1 has NaN in r and inf in b.
        let mut v = vec![0.5, f32::NAN, 0.2, 0.3, 0.1, f32::INFINITY];
        assert_eq!(repair(&mut v, 2, None), 1);
        assert_eq!(v, vec![0.5, 0.0, 0.2, 0.3, 0.1, 0.0]);
        let mut p = vec![f32::NAN, 2.0];
        assert_eq!(repair(&mut p, 2, Some(&[7.0, 8.0])), 1);
        assert_eq!(p, vec![7.0, 2.0]);
    }
}
