//! The `sheen` command line's library face: what the front ends share
//! (display drivers, the texture maker, render settings, [`RenderSink`])
//! lives in `sheen-front`, a crate of its own so that the C library
//! (`sheen-ri`) can use it and this binary can link that library in (to
//! export the RI's C symbols to `Procedural "DynamicLoad"` plug-ins); it is
//! re-exported here under its old paths. Here live the live look-dev server
//! of `sheen serve` (`serve`), and frames and tiles rendered as tasks of a
//! farm and stitched back byte for byte (`tasks`, `tiles`).

pub mod serve;
pub mod tasks;
pub mod tiles;

pub use sheen_front::*;

use sheen_diag::{Diagnostic, Reporter};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Passes diagnostics on and counts the errors among them.
pub struct ErrorCount<'a> {
    inner: &'a dyn Reporter,
    errors: AtomicUsize,
}

impl<'a> ErrorCount<'a> {
    pub fn new(inner: &'a dyn Reporter) -> ErrorCount<'a> {
        ErrorCount { inner, errors: AtomicUsize::new(0) }
    }

    pub fn errors(&self) -> usize {
        self.errors.load(Ordering::Relaxed)
    }
}

impl Reporter for ErrorCount<'_> {
    fn report(&self, d: Diagnostic) {
        if d.is_error() {
            self.errors.fetch_add(1, Ordering::Relaxed);
        }
        self.inner.report(d);
    }
}
