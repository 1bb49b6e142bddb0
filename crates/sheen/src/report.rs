//! The command line's reporter: prints every diagnostic once, as people
//! read them, and counts the errors for the exit status. The same message
//! at more than [`SHOWN_REPEATS`] places is printed that many times, then
//! once more as a one-line note; the counts still take in every one.

use sheen_diag::{render, Diagnostic, Reporter, Severity, SourceMap};
use std::collections::{HashMap, HashSet};
use std::io::Write;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// How many places one message is shown at (1000 stray `AttributeEnd`s
/// are one mistake made 1000 times, not 1000 pages to read).
const SHOWN_REPEATS: usize = 20;

pub struct StderrReporter {
    map: Arc<SourceMap>,
    seen: Mutex<HashSet<(String, Option<(u32, u32)>)>>,
    /// Places each message has been reported at.
    repeats: Mutex<HashMap<String, usize>>,
    errors: AtomicUsize,
    warnings: AtomicUsize,
    quiet_warnings: bool,
}

impl StderrReporter {
    pub fn new(map: Arc<SourceMap>, quiet_warnings: bool) -> StderrReporter {
        StderrReporter {
            map,
            seen: Mutex::new(HashSet::new()),
            repeats: Mutex::new(HashMap::new()),
            errors: AtomicUsize::new(0),
            warnings: AtomicUsize::new(0),
            quiet_warnings,
        }
    }

    pub fn errors(&self) -> usize {
        self.errors.load(Ordering::Relaxed)
    }

    pub fn warnings(&self) -> usize {
        self.warnings.load(Ordering::Relaxed)
    }
}

impl Reporter for StderrReporter {
    fn report(&self, d: Diagnostic) {
        // A note with no place is shader output (`printf`): print it as is.
        if d.severity == Severity::Note && d.primary.is_none() {
            let mut out = std::io::stdout().lock();
            let _ = writeln!(out, "{}", d.message);
            return;
        }
        // The same problem seen again (by another thread, another grid)
        // is not news.
        let key = (d.message.clone(), d.primary.as_ref().map(|(s, _)| (s.file.0, s.start)));
        if !self.seen.lock().unwrap_or_else(|e| e.into_inner()).insert(key) {
            return;
        }
        match d.severity {
            Severity::Error => {
                self.errors.fetch_add(1, Ordering::Relaxed);
            }
            Severity::Warning => {
                self.warnings.fetch_add(1, Ordering::Relaxed);
                if self.quiet_warnings {
                    return;
                }
            }
            Severity::Note => {}
        }
        let times = {
            let mut repeats = self.repeats.lock().unwrap_or_else(|e| e.into_inner());
            let n = repeats.entry(d.message.clone()).or_insert(0);
            *n += 1;
            *n
        };
        let text = match times {
            t if t <= SHOWN_REPEATS => render(&self.map, &d),
            t if t == SHOWN_REPEATS + 1 => {
                let what = if d.severity == Severity::Error { "error" } else { "warning" };
                format!(
                    "note: the {what} \"{}\" comes up at more than {SHOWN_REPEATS} places; \
                     the rest are counted in the total but not shown\n\n",
                    d.message
                )
            }
            _ => return,
        };
        let _ = std::io::stderr().lock().write_all(text.as_bytes());
    }
}
