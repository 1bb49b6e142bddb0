//! Source text, positions and diagnostics for everything Sheen reads.
//!
//! In: the text of RIB and RSL files (registered in a [`SourceMap`]) and the
//! [`Diagnostic`]s the readers produce with [`Span`]s into that text. Out:
//! each diagnostic rendered for a person — `file:line:col`, the source line,
//! a caret under the culprit and one plain sentence (see [`render`]).
//! Library code never prints: it collects diagnostics and the command line
//! decides where they go. A span that no longer fits its file is clamped,
//! never a panic.

use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::{self, Files};
use codespan_reporting::term;
use std::fmt;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, RwLock};

/// Identifies one file in a [`SourceMap`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FileId(pub u32);

/// A byte range in one source file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Span {
    pub file: FileId,
    pub start: u32,
    pub end: u32,
}

impl Span {
    pub fn new(file: FileId, start: usize, end: usize) -> Span {
        Span { file, start: start as u32, end: end.max(start) as u32 }
    }

    /// The smallest span covering both (which must be in the same file; if
    /// not, `self` is returned).
    pub fn to(self, other: Span) -> Span {
        if self.file != other.file {
            return self;
        }
        Span { file: self.file, start: self.start.min(other.start), end: self.end.max(other.end) }
    }

    pub fn range(&self) -> Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// One registered file: its display name, its text and where its lines start.
#[derive(Debug)]
pub struct SourceFile {
    pub name: String,
    pub text: String,
    /// [`fingerprint`] of the bytes the file was registered from (before
    /// any lossy conversion to text), when the map keeps them (see
    /// [`SourceMap::keep_fingerprints`]).
    pub fingerprint: Option<u64>,
    line_starts: Vec<usize>,
    /// Per line: whether it is all ASCII, so that its columns are byte
    /// counts (a diagnostic on a line of a million characters costs no
    /// more than on a short one).
    ascii_lines: Vec<bool>,
}

impl SourceFile {
    fn new(name: String, text: String) -> SourceFile {
        let line_starts = line_starts(&text);
        let ascii_lines = (0..line_starts.len())
            .map(|i| {
                let end = line_starts.get(i + 1).copied().unwrap_or(text.len());
                text.as_bytes()[line_starts[i]..end].is_ascii()
            })
            .collect();
        SourceFile { name, text, fingerprint: None, line_starts, ascii_lines }
    }

    /// The 0-based line of byte offset `pos`.
    fn line_index(&self, pos: usize) -> usize {
        match self.line_starts.binary_search(&pos.min(self.text.len())) {
            Ok(i) => i,
            Err(i) => i - 1,
        }
    }

    /// Characters in bytes `start..end` of 0-based line `line`.
    fn chars_on_line(&self, line: usize, start: usize, end: usize) -> usize {
        if self.ascii_lines.get(line).copied().unwrap_or(false) {
            end - start
        } else {
            self.text.get(start..end).map(|s| s.chars().count()).unwrap_or(end - start)
        }
    }

    /// 1-based line and column (in characters) of byte offset `pos`.
    pub fn line_col(&self, pos: usize) -> (usize, usize) {
        let pos = pos.min(self.text.len());
        let line = self.line_index(pos);
        let start = self.line_starts[line];
        (line + 1, self.chars_on_line(line, start, pos) + 1)
    }

    /// The text of 1-based line `line` without its line end.
    pub fn line_text(&self, line: usize) -> &str {
        let Some(&start) = self.line_starts.get(line.wrapping_sub(1)) else {
            return "";
        };
        let end = self.line_starts.get(line).copied().unwrap_or(self.text.len());
        self.text[start..end].trim_end_matches(['\n', '\r'])
    }
}

/// Line starts for LF, CRLF and bare-CR line ends alike.
fn line_starts(text: &str) -> Vec<usize> {
    let b = text.as_bytes();
    let mut v = vec![0];
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'\n' => v.push(i + 1),
            b'\r' if b.get(i + 1) != Some(&b'\n') => v.push(i + 1),
            _ => {}
        }
        i += 1;
    }
    v
}

/// FNV-1a over bytes: tells apart files whose contents differ (not a
/// defence against anyone forging one).
pub fn fingerprint(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Every file Sheen has read in this run, shared between threads. Files are
/// only ever added, so a [`FileId`] stays valid for the whole run.
#[derive(Default, Debug)]
pub struct SourceMap {
    files: RwLock<Vec<Arc<SourceFile>>>,
    /// Whether each file's [`fingerprint`] is taken as it is registered.
    fingerprints: AtomicBool,
}

impl SourceMap {
    pub fn new() -> SourceMap {
        SourceMap::default()
    }

    /// From now on, fingerprint every file as it is registered, so that a
    /// render can record exactly what it read (a farm's tiles and frames
    /// do). Off by default: an ordinary render does not pay for it.
    pub fn keep_fingerprints(&self) {
        self.fingerprints.store(true, Ordering::Relaxed);
    }

    /// Registers a file's text under a display name.
    pub fn add(&self, name: impl Into<String>, text: impl Into<String>) -> FileId {
        let text = text.into();
        let raw = self.fingerprints.load(Ordering::Relaxed).then(|| fingerprint(text.as_bytes()));
        self.push(name.into(), text, raw)
    }

    /// Registers `text` made from the bytes `raw` by a lossy conversion
    /// (binary RIB with one character per byte): its fingerprint is of
    /// `raw`, so a change the text cannot show still tells the files apart.
    pub fn add_converted(&self, name: impl Into<String>, text: String, raw: &[u8]) -> FileId {
        let raw = self.fingerprints.load(Ordering::Relaxed).then(|| fingerprint(raw));
        self.push(name.into(), text, raw)
    }

    fn push(&self, name: String, text: String, fingerprint: Option<u64>) -> FileId {
        let file = SourceFile { fingerprint, ..SourceFile::new(name, text) };
        let mut files = self.files.write().unwrap_or_else(|e| e.into_inner());
        files.push(Arc::new(file));
        FileId(files.len() as u32 - 1)
    }

    /// Registers bytes that should be text; invalid UTF-8 is replaced so that
    /// binary junk still gets positions and messages.
    pub fn add_bytes(&self, name: impl Into<String>, bytes: &[u8]) -> FileId {
        self.add_converted(name, String::from_utf8_lossy(bytes).into_owned(), bytes)
    }

    pub fn get(&self, id: FileId) -> Option<Arc<SourceFile>> {
        self.files.read().unwrap_or_else(|e| e.into_inner()).get(id.0 as usize).cloned()
    }

    /// Every file registered so far, in the order they were.
    pub fn files(&self) -> Vec<Arc<SourceFile>> {
        self.files.read().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// `file:line:col` of the start of a span.
    pub fn location(&self, span: Span) -> String {
        match self.get(span.file) {
            Some(f) => {
                let (l, c) = f.line_col(span.start as usize);
                format!("{}:{}:{}", f.name, l, c)
            }
            None => "<unknown>".to_string(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    Note,
    Warning,
    Error,
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Severity::Note => "note",
            Severity::Warning => "warning",
            Severity::Error => "error",
        })
    }
}

/// One problem found in the input, in words for the person who wrote it.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub severity: Severity,
    /// One plain sentence: what is wrong.
    pub message: String,
    /// Where: the caret goes under this span, with an optional short label.
    pub primary: Option<(Span, String)>,
    /// Other places worth pointing at (where a name was declared, …).
    pub secondary: Vec<(Span, String)>,
    /// Extra lines: hints, the include chain, candidate signatures.
    pub notes: Vec<String>,
}

impl Diagnostic {
    pub fn new(severity: Severity, message: impl Into<String>) -> Diagnostic {
        Diagnostic { severity, message: message.into(), primary: None, secondary: vec![], notes: vec![] }
    }

    pub fn error(message: impl Into<String>) -> Diagnostic {
        Diagnostic::new(Severity::Error, message)
    }

    pub fn warning(message: impl Into<String>) -> Diagnostic {
        Diagnostic::new(Severity::Warning, message)
    }

    pub fn note_only(message: impl Into<String>) -> Diagnostic {
        Diagnostic::new(Severity::Note, message)
    }

    pub fn at(mut self, span: Span) -> Diagnostic {
        self.primary = Some((span, String::new()));
        self
    }

    pub fn at_labelled(mut self, span: Span, label: impl Into<String>) -> Diagnostic {
        self.primary = Some((span, label.into()));
        self
    }

    pub fn with_secondary(mut self, span: Span, label: impl Into<String>) -> Diagnostic {
        self.secondary.push((span, label.into()));
        self
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Diagnostic {
        self.notes.push(note.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// A list of diagnostics gathered by one reader or one stage.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Diagnostics {
    pub list: Vec<Diagnostic>,
}

impl Diagnostics {
    pub fn new() -> Diagnostics {
        Diagnostics::default()
    }

    pub fn push(&mut self, d: Diagnostic) {
        self.list.push(d);
    }

    pub fn extend(&mut self, other: Diagnostics) {
        self.list.extend(other.list);
    }

    pub fn has_errors(&self) -> bool {
        self.list.iter().any(Diagnostic::is_error)
    }

    pub fn error_count(&self) -> usize {
        self.list.iter().filter(|d| d.is_error()).count()
    }

    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// All of them rendered, one after another.
    pub fn render(&self, map: &SourceMap) -> String {
        self.list.iter().map(|d| render(map, d)).collect()
    }
}

/// Where diagnostics go while a render is running (from any thread).
pub trait Reporter: Send + Sync {
    fn report(&self, d: Diagnostic);
}

/// A reporter that keeps everything, for tests and for `sheen check`.
#[derive(Default)]
pub struct CollectingReporter {
    pub list: std::sync::Mutex<Vec<Diagnostic>>,
}

impl Reporter for CollectingReporter {
    fn report(&self, d: Diagnostic) {
        self.list.lock().unwrap_or_else(|e| e.into_inner()).push(d);
    }
}

impl CollectingReporter {
    pub fn take(&self) -> Vec<Diagnostic> {
        std::mem::take(&mut *self.list.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

/// The most characters of one source line a diagnostic shows; longer lines
/// (a RIB array of a million numbers) are cut to a window around the caret.
const MAX_LINE_CHARS: usize = 120;
/// Characters kept before the caret when a long line is cut.
const CONTEXT_CHARS: usize = 40;

/// Renders one diagnostic as plain text in the rustc-like layout:
///
/// ```text
/// error: `Nn` is not declared
///   --> bdiff.sl:11:33
///    |
/// 11 |         float cos_theta_i = Ln.Nn
///    |                                ^^
/// ```
pub fn render(map: &SourceMap, d: &Diagnostic) -> String {
    let config = term::Config { chars: term::Chars::ascii(), ..term::Config::default() };
    let view = Excerpts::new(map, d);
    let cs = view.diagnostic(d);
    term::emit_into_string(&config, &view, &cs).unwrap_or_else(|_| format!("{}: {}\n", d.severity, d.message))
}

/// One shown line: a window of a real line, with where it came from.
struct ShownLine {
    /// 1-based line number in the real file.
    number: usize,
    /// Byte range of the window in the real file.
    real: Range<usize>,
    /// Characters of the real line before the window (for columns).
    chars_before: usize,
    /// Where the window's text starts in the excerpt (after any "…").
    start: usize,
}

/// The lines of one file that a diagnostic touches, each cut to a window,
/// as one small text codespan can lay out; line and column numbers stay
/// those of the real file.
struct Excerpt {
    name: String,
    text: String,
    lines: Vec<ShownLine>,
    line_starts: Vec<usize>,
}

impl Excerpt {
    /// The excerpt offset of real byte offset `pos` (clamped into the
    /// window of its line).
    fn map(&self, pos: usize) -> usize {
        let line = self.lines.iter().rfind(|l| l.real.start <= pos).or(self.lines.first());
        match line {
            Some(l) => l.start + pos.clamp(l.real.start, l.real.end) - l.real.start,
            None => 0,
        }
    }
}

struct Excerpts {
    files: Vec<(FileId, Excerpt)>,
}

impl Excerpts {
    fn new(map: &SourceMap, d: &Diagnostic) -> Excerpts {
        let spans: Vec<Span> = d.primary.iter().chain(&d.secondary).map(|(s, _)| *s).collect();
        let mut files: Vec<(FileId, Excerpt)> = vec![];
        for file in spans.iter().map(|s| s.file) {
            if files.iter().any(|(f, _)| *f == file) {
                continue;
            }
            let Some(src) = map.get(file) else { continue };
            let len = src.text.len();
            let clamp = |p: u32| {
                let mut p = (p as usize).min(len);
                while p > 0 && !src.text.is_char_boundary(p) {
                    p -= 1;
                }
                p
            };
            // Every line a span starts or ends on, with the span points on it.
            let mut points: Vec<(usize, usize)> = vec![];
            for s in spans.iter().filter(|s| s.file == file) {
                let (a, b) = (clamp(s.start), clamp(s.end.max(s.start)));
                points.push((src.line_index(a) + 1, a));
                points.push((src.line_index(b) + 1, b));
            }
            points.sort();
            // The lines between the first and the last touched one are shown
            // too (codespan draws them, and multi-line labels need them),
            // unless they are many.
            let (lo, hi) = (points[0].0, points[points.len() - 1].0);
            let numbers: Vec<usize> = if hi - lo <= 20 {
                (lo..=hi).collect()
            } else {
                let mut v: Vec<usize> = points.iter().map(|p| p.0).collect();
                v.dedup();
                v
            };
            let mut text = String::new();
            let mut lines = vec![];
            let mut line_starts = vec![];
            for number in numbers {
                let ls = src.line_starts[number - 1];
                let le = ls + src.line_text(number).len();
                let on_line = points.iter().filter(|p| p.0 == number).map(|p| p.1.clamp(ls, le));
                let (first, last) = on_line.fold((le, ls), |(a, b), p| (a.min(p), b.max(p)));
                let (first, last) = if first > last { (ls, ls) } else { (first, last) };
                let ascii = src.ascii_lines[number - 1];
                let (ws, we) = window(&src.text, ascii, ls, le, first, last);
                line_starts.push(text.len());
                if ws > ls {
                    text.push('…');
                }
                let start = text.len();
                text.push_str(&src.text[ws..we]);
                if we < le {
                    text.push('…');
                }
                text.push('\n');
                lines.push(ShownLine {
                    number,
                    real: ws..we,
                    chars_before: src.chars_on_line(number - 1, ls, ws),
                    start,
                });
            }
            files.push((file, Excerpt { name: src.name.clone(), text, lines, line_starts }));
        }
        Excerpts { files }
    }

    fn excerpt(&self, id: FileId) -> Option<&Excerpt> {
        self.files.iter().find(|(f, _)| *f == id).map(|(_, e)| e)
    }

    fn diagnostic(&self, d: &Diagnostic) -> cs::Diagnostic<FileId> {
        let sev = match d.severity {
            Severity::Error => cs::Severity::Error,
            Severity::Warning => cs::Severity::Warning,
            Severity::Note => cs::Severity::Note,
        };
        let label = |primary: bool, (s, l): &(Span, String)| {
            let e = self.excerpt(s.file)?;
            let (a, b) = (e.map(s.start as usize), e.map(s.end.max(s.start) as usize));
            let style = if primary { cs::LabelStyle::Primary } else { cs::LabelStyle::Secondary };
            Some(cs::Label::new(style, s.file, a..b.max(a)).with_message(l.clone()))
        };
        let mut labels: Vec<_> = d.primary.iter().filter_map(|p| label(true, p)).collect();
        labels.extend(d.secondary.iter().filter_map(|p| label(false, p)));
        cs::Diagnostic::new(sev)
            .with_message(d.message.clone())
            .with_labels(labels)
            .with_notes(d.notes.clone())
    }
}

/// The part of line `ls..le` to show so that `first..last` is visible: the
/// whole line when it is short, else a window of `MAX_LINE_CHARS`
/// characters starting a little before `first`.
fn window(text: &str, ascii: bool, ls: usize, le: usize, first: usize, last: usize) -> (usize, usize) {
    let line = &text[ls..le];
    let count = |s: &str| if ascii { s.len() } else { s.chars().count() };
    if count(line) <= MAX_LINE_CHARS {
        return (ls, le);
    }
    let skip = count(&text[ls..first]).saturating_sub(CONTEXT_CHARS);
    let offset = |n: usize| {
        if ascii {
            (ls + n).min(le)
        } else {
            line.char_indices().nth(n).map(|(i, _)| ls + i).unwrap_or(le)
        }
    };
    let ws = offset(skip);
    let we = offset(skip + MAX_LINE_CHARS).max(last.min(le).min(offset(skip + 2 * MAX_LINE_CHARS)));
    (ws, we)
}

impl<'a> Files<'a> for Excerpts {
    type FileId = FileId;
    type Name = &'a str;
    type Source = &'a str;

    fn name(&'a self, id: FileId) -> Result<&'a str, files::Error> {
        self.excerpt(id).map(|e| e.name.as_str()).ok_or(files::Error::FileMissing)
    }

    fn source(&'a self, id: FileId) -> Result<&'a str, files::Error> {
        self.excerpt(id).map(|e| e.text.as_str()).ok_or(files::Error::FileMissing)
    }

    fn line_index(&'a self, id: FileId, byte_index: usize) -> Result<usize, files::Error> {
        let e = self.excerpt(id).ok_or(files::Error::FileMissing)?;
        Ok(match e.line_starts.binary_search(&byte_index) {
            Ok(i) => i,
            Err(i) => i.saturating_sub(1),
        })
    }

    fn line_number(&'a self, id: FileId, line_index: usize) -> Result<usize, files::Error> {
        let e = self.excerpt(id).ok_or(files::Error::FileMissing)?;
        Ok(e.lines.get(line_index).map(|l| l.number).unwrap_or(line_index + 1))
    }

    fn column_number(
        &'a self,
        id: FileId,
        line_index: usize,
        byte_index: usize,
    ) -> Result<usize, files::Error> {
        let e = self.excerpt(id).ok_or(files::Error::FileMissing)?;
        let Some(l) = e.lines.get(line_index) else { return Ok(1) };
        let shown = e.text.get(l.start..byte_index.max(l.start)).map(|t| t.chars().count()).unwrap_or(0);
        Ok(l.chars_before + shown + 1)
    }

    fn line_range(&'a self, id: FileId, line_index: usize) -> Result<Range<usize>, files::Error> {
        let e = self.excerpt(id).ok_or(files::Error::FileMissing)?;
        let start = *e.line_starts.get(line_index).ok_or(files::Error::LineTooLarge {
            given: line_index,
            max: e.line_starts.len().saturating_sub(1),
        })?;
        let end = e.line_starts.get(line_index + 1).copied().unwrap_or(e.text.len());
        Ok(start..end)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_location_line_and_caret() {
        let map = SourceMap::new();
        let f = map.add("bdiff.sl", "color C = 0;\nfloat x = Ln.Nn\n");
        let d = Diagnostic::error("`Nn` is not declared").at(Span::new(f, 26, 28));
        let text = render(&map, &d);
        assert_eq!(
            text,
            "error: `Nn` is not declared\n  --> bdiff.sl:2:14\n  |\n2 | float x = Ln.Nn\n  |              ^^\n\n"
        );
    }

    #[test]
    fn line_col_handles_crlf_and_bare_cr() {
        let map = SourceMap::new();
        let f = map.get(map.add("a", "ab\r\ncd\ref\n")).unwrap();
        assert_eq!(f.line_col(4), (2, 1));
        assert_eq!(f.line_col(7), (3, 1));
        assert_eq!(f.line_text(2), "cd");
    }

    #[test]
    fn a_huge_line_is_cut_to_a_window_around_the_caret() {
        let map = SourceMap::new();
        let mut text = String::from("Polygon \"P\" [");
        for _ in 0..10_000 {
            text.push_str("0 1 2 ");
        }
        let at = text.len();
        text.push_str("oops ]\n");
        let f = map.add("big.rib", text);
        let d = Diagnostic::error("not a number").at(Span::new(f, at, at + 4));
        let out = render(&map, &d);
        assert!(out.len() < 600, "{out}");
        assert!(out.contains("--> big.rib:1:60014"), "{out}");
        assert!(out.contains("1 | …") && out.contains("0 1 2 0 1 2 oops ]"), "{out}");
        let column = |line: &str, pat: &str| line.find(pat).map(|b| line[..b].chars().count());
        let caret_line = out.lines().find(|l| l.contains('^')).unwrap();
        let source_line = out.lines().find(|l| l.contains("oops")).unwrap();
        assert_eq!(column(caret_line, "^"), column(source_line, "oops"));
        // A span at the very start of a long line keeps the start in view.
        let d = Diagnostic::error("here").at(Span::new(f, 0, 7));
        assert!(render(&map, &d).contains("1 | Polygon \"P\" [0 1 2"));
    }

    #[test]
    fn out_of_range_spans_do_not_panic() {
        let map = SourceMap::new();
        let f = map.add("a", "short");
        let d = Diagnostic::error("x").at(Span::new(f, 100, 200));
        assert!(render(&map, &d).contains("a:1:6"));
    }
}
