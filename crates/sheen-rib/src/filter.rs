//! `ErrorHandler` applied to a reporter.

use crate::ri::ErrorHandler;
use sheen_diag::{Diagnostic, Reporter, Severity};
use std::collections::HashSet;
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::sync::Mutex;

/// A reporter as `ErrorHandler` filters it: "ignore" drops warnings,
/// "abort" notes the first error (reading stops after it), "printonce"
/// drops a message already reported, "print" passes everything. The
/// handler can change while reports are made.
pub struct ErrorFilter<'a> {
    inner: &'a dyn Reporter,
    /// An [`ErrorHandler`] as a number, so that changing it needs no `&mut`.
    mode: AtomicU8,
    failed: AtomicBool,
    /// Under "printonce": the messages reported so far.
    reported: Mutex<HashSet<(bool, String)>>,
}

impl<'a> ErrorFilter<'a> {
    pub fn new(inner: &'a dyn Reporter, handler: ErrorHandler) -> ErrorFilter<'a> {
        ErrorFilter {
            inner,
            mode: AtomicU8::new(handler as u8),
            failed: AtomicBool::new(false),
            reported: Mutex::new(HashSet::new()),
        }
    }

    pub fn set(&self, handler: ErrorHandler) {
        self.mode.store(handler as u8, Ordering::Relaxed);
    }

    pub fn handler(&self) -> ErrorHandler {
        match self.mode.load(Ordering::Relaxed) {
            m if m == ErrorHandler::Abort as u8 => ErrorHandler::Abort,
            m if m == ErrorHandler::Ignore as u8 => ErrorHandler::Ignore,
            m if m == ErrorHandler::PrintOnce as u8 => ErrorHandler::PrintOnce,
            _ => ErrorHandler::Print,
        }
    }

    /// Whether an error was reported under "abort".
    pub fn failed(&self) -> bool {
        self.failed.load(Ordering::Relaxed)
    }
}

impl Reporter for ErrorFilter<'_> {
    fn report(&self, d: Diagnostic) {
        match self.handler() {
            ErrorHandler::Ignore if d.severity == Severity::Warning => return,
            ErrorHandler::Abort if d.is_error() => self.failed.store(true, Ordering::Relaxed),
            ErrorHandler::PrintOnce => {
                let mut reported = self.reported.lock().unwrap_or_else(|e| e.into_inner());
                if !reported.insert((d.is_error(), d.message.clone())) {
                    return;
                }
            }
            _ => {}
        }
        self.inner.report(d);
    }
}
