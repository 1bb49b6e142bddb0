//! Requests from tokens: each request keyword with everything up to the next
//! one, matched against the request table, typed, and handed to [`Ri`].
//!
//! A request ends where the next request keyword starts (rib.md §1), so a
//! mistake inside one request never spills into the next: the request is
//! reported once and dropped, and reading goes on at the next keyword.

use crate::decl::{
    array_after_name, is_inline_declaration, parse_declaration, Decl, DeclSource, DeclType, Dictionary,
};
use crate::filter::ErrorFilter;
use crate::lexer::{ArrayBuilder, Lexer, Token, TokenKind};
use crate::params::{Param, ParamList, Values};
use crate::requests::{Action, ArgSpec, Call, RequestDef, StreamRequest, REQUESTS};
use crate::ri::{Arg, ErrorHandler, GenericRequest, Include, Loc, Recording, Ri};
use crate::suggest::closest_name;
use sheen_diag::{Diagnostic, FileId, Reporter, SourceMap, Span};
use std::borrow::Cow;
use std::collections::{HashMap, HashSet};
use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};

/// Reads RIB streams into calls on an [`Ri`]. One reader per rendering
/// context: its dictionary of `Declare`d tokens lasts across every file it
/// reads (the main file and, later, its archives).
pub struct Reader {
    dictionary: Dictionary,
    requests: HashMap<&'static str, &'static RequestDef>,
    warned_unknown: HashSet<String>,
    /// The files and recordings being read, outermost first.
    open: Vec<Source>,
    /// The `ObjectBegin` or `ArchiveBegin` block being recorded.
    recording: Option<Record>,
    /// False while the requests read are in a conditional branch not taken.
    active: bool,
    handler: ErrorHandler,
    /// Set when reading must stop for good (`ErrorHandler "abort"`).
    stopped: bool,
    /// Which `FrameBegin` numbers are carried out (`None`: all of them).
    frames: Option<Box<dyn Fn(i32) -> bool>>,
    /// Inside a frame not chosen: requests are read and typed (`Declare`
    /// included, as it is not scoped to the frame) but not carried out,
    /// up to its `FrameEnd`.
    skipping_frame: bool,
    /// Every `FrameBegin` number met, chosen or not, in order.
    frames_seen: Vec<i32>,
    /// Told of each comment read (structure comment or not, its text after
    /// the `#`s), while `RiReadArchive`'s callback wants them.
    comments: Option<CommentListener>,
}

/// Told of each comment the reader passes over: whether it is a structure
/// comment (`##`) and its text after the `#`s.
pub type CommentListener = Box<dyn FnMut(bool, &str)>;

impl Default for Reader {
    fn default() -> Reader {
        Reader::new()
    }
}

/// One request, parsed and typed: what the table's action receives, and
/// what a [`Recording`] keeps.
#[derive(Clone, Debug)]
pub(crate) struct Recorded {
    def: &'static RequestDef,
    args: Vec<Arg>,
    params: ParamList,
    /// One per positional argument.
    spans: Vec<Span>,
    /// The request keyword.
    request: Span,
}

/// Something being read, for finding cycles and saying where they go.
#[derive(Clone, Debug, PartialEq)]
enum Source {
    File(PathBuf),
    /// A recording, by the address of its requests.
    Recording(usize, String),
    /// RIB from memory (a program's output): never a cycle.
    Bytes(String),
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Source::File(p) => write!(f, "`{}`", p.display()),
            Source::Recording(_, label) => f.write_str(label),
            Source::Bytes(name) => write!(f, "`{name}`"),
        }
    }
}

/// A block being recorded.
struct Record {
    /// The request that ends it, and the one that would open another.
    end: StreamRequest,
    begin_kind: StreamRequest,
    /// "object 3", "archive `lamp`": for messages.
    label: String,
    /// Blocks of the same kind opened inside it and not yet closed.
    depth: u32,
    begin: Span,
    requests: Vec<Recorded>,
}

/// Most files and recordings read inside one another.
const MAX_NESTING: usize = 40;

/// What every step of reading needs.
struct Context<'a> {
    map: &'a SourceMap,
    reporter: &'a ErrorFilter<'a>,
}

/// The reader as [`Include`] sees it, during one request.
struct Includer<'r, 'a> {
    reader: &'r mut Reader,
    cx: &'r Context<'a>,
}

impl Include for Includer<'_, '_> {
    fn replay(&mut self, recording: &Recording, at: Span, ri: &mut dyn Ri) -> bool {
        let source = Source::Recording(recording.requests.as_ptr() as usize, recording.label.clone());
        if !self.reader.enter(source, at, self.cx) {
            return false;
        }
        for r in recording.requests.iter() {
            if self.reader.stopped {
                break;
            }
            self.reader.execute(Cow::Borrowed(r), ri, self.cx);
        }
        self.reader.open.pop();
        true
    }

    fn read_file(&mut self, path: &Path, at: Span, ri: &mut dyn Ri) -> bool {
        let key = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        if !self.reader.enter(Source::File(key), at, self.cx) {
            return false;
        }
        let read = match std::fs::read(path) {
            Ok(bytes) => {
                self.reader.read_file_bytes(&path.display().to_string(), Cow::Owned(bytes), ri, self.cx);
                true
            }
            Err(e) => {
                self.cx.reporter.report(
                    Diagnostic::error(format!("cannot read `{}`: {}", path.display(), io_reason(&e))).at(at),
                );
                false
            }
        };
        self.reader.open.pop();
        read
    }

    fn read_bytes(&mut self, name: &str, bytes: &[u8], at: Span, ri: &mut dyn Ri) -> bool {
        if !self.reader.enter(Source::Bytes(name.to_string()), at, self.cx) {
            return false;
        }
        self.reader.read_file_bytes(name, Cow::Borrowed(bytes), ri, self.cx);
        self.reader.open.pop();
        true
    }
}

/// An I/O error in a few words.
fn io_reason(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".into(),
        std::io::ErrorKind::PermissionDenied => "permission denied".into(),
        _ => e.to_string(),
    }
}

/// One value between two request keywords.
#[derive(Debug)]
struct Item {
    kind: ItemKind,
    span: Span,
}

#[derive(Debug)]
enum ItemKind {
    Int(i32),
    Real(f32),
    Str(String),
    Array(Values),
}

impl ItemKind {
    fn describe(&self) -> String {
        match self {
            ItemKind::Int(_) | ItemKind::Real(_) => "a number".to_string(),
            ItemKind::Str(_) => "a string".to_string(),
            ItemKind::Array(v) if v.is_empty() => "an empty array".to_string(),
            ItemKind::Array(v) => {
                let what = if v.is_strings() { "string" } else { "number" };
                match v.len() {
                    1 => format!("an array of one {what}"),
                    n => format!("an array of {n} {what}s"),
                }
            }
        }
    }

    fn number(&self) -> Option<f32> {
        match self {
            ItemKind::Int(i) => Some(*i as f32),
            ItemKind::Real(r) => Some(*r),
            _ => None,
        }
    }

    fn into_values(self) -> Values {
        match self {
            ItemKind::Int(i) => Values::Ints(vec![i]),
            ItemKind::Real(r) => Values::Floats(vec![r]),
            ItemKind::Str(s) => Values::Strings(vec![s]),
            ItemKind::Array(v) => v,
        }
    }

    fn into_arg(self) -> Arg {
        match self {
            ItemKind::Int(i) => Arg::Int(i),
            ItemKind::Real(r) => Arg::Float(r),
            ItemKind::Str(s) => Arg::Str(s),
            ItemKind::Array(v) => Arg::Array(v),
        }
    }
}

/// A bare word that can be a request name (anything else is junk).
fn is_identifier(w: &str) -> bool {
    let mut chars = w.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// "a", "a and b", "a, b and c".
fn name_list(names: &[&str]) -> String {
    match names {
        [] => String::new(),
        [a] => a.to_string(),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}

/// What went wrong matching one positional argument.
enum ArgError {
    /// The request ended early; these arguments were never given.
    Missing(Vec<&'static str>),
    /// The item at this span does not fit.
    Wrong(Span, String),
}

/// The tokens of one file and the state of reading them.
struct Stream<'a> {
    lex: Lexer<'a>,
    pending: Option<Token>,
    reporter: &'a dyn Reporter,
}

impl<'a> Stream<'a> {
    fn next(&mut self) -> Token {
        self.pending.take().unwrap_or_else(|| self.lex.next())
    }

    fn error(&self, message: impl Into<String>, span: Span, label: &str) {
        self.reporter.report(Diagnostic::error(message).at_labelled(span, label));
    }

    /// Reports a problem unless one was reported already.
    fn problem(&self, quiet: &mut bool, message: String, span: Span, label: &str) {
        if !*quiet {
            self.error(message, span, label);
            *quiet = true;
        }
    }

    /// Reads the values after a request keyword, up to the next word that
    /// could be a request (left pending) or the end of the file. Returns
    /// false if something in them was malformed (and already reported).
    fn items(&mut self, items: &mut Vec<Item>) -> bool {
        items.clear();
        let mut ok = true;
        loop {
            let tok = self.next();
            let kind = match tok.kind {
                TokenKind::Eof => {
                    self.pending = Some(tok);
                    return ok;
                }
                TokenKind::Word => {
                    let w = self.lex.text(tok.span);
                    if is_identifier(&w) {
                        self.pending = Some(tok);
                        return ok;
                    }
                    if ok {
                        self.error(
                            format!("`{w}` is not a number, a string or an array"),
                            tok.span,
                            "unexpected",
                        );
                    }
                    ok = false;
                    continue;
                }
                TokenKind::Request(_) => {
                    self.pending = Some(tok);
                    return ok;
                }
                TokenKind::Bad => {
                    ok = false;
                    continue;
                }
                TokenKind::Floats(v) => ItemKind::Array(Values::Floats(v)),
                TokenKind::ArrayClose => {
                    if ok {
                        self.error("this `]` has no matching `[`", tok.span, "unmatched");
                    }
                    ok = false;
                    continue;
                }
                TokenKind::ArrayOpen => match self.array(tok.span, !ok) {
                    Some((values, span)) => {
                        items.push(Item { kind: ItemKind::Array(values), span });
                        continue;
                    }
                    None => {
                        ok = false;
                        continue;
                    }
                },
                TokenKind::Int(i) => ItemKind::Int(i),
                TokenKind::Real(r) => ItemKind::Real(r),
                TokenKind::Str(s) => ItemKind::Str(s),
            };
            items.push(Item { kind, span: tok.span });
        }
    }

    /// The rest of an array whose `[` is at `open`; `None` if it was
    /// malformed. Only the first problem is reported, and none if the
    /// request already had one (`quiet`).
    fn array(&mut self, open: Span, mut quiet: bool) -> Option<(Values, Span)> {
        let mut values = ArrayBuilder::Empty;
        let mut ok = true;
        let mut depth = 0;
        loop {
            if self.pending.is_none() && ok {
                self.lex.plain_numbers(&mut values);
            }
            let tok = self.next();
            match tok.kind {
                TokenKind::ArrayClose if depth == 0 => {
                    return ok.then(|| (values.finish(), open.to(tok.span)));
                }
                TokenKind::ArrayClose => depth -= 1,
                TokenKind::ArrayOpen => {
                    self.problem(&mut quiet, "arrays cannot be nested".into(), tok.span, "second `[`");
                    ok = false;
                    depth += 1;
                }
                TokenKind::Eof => {
                    let message = "this array is not closed before the end of the file".into();
                    self.problem(&mut quiet, message, open, "array starts here");
                    self.pending = Some(tok);
                    return None;
                }
                TokenKind::Word => {
                    let w = self.lex.text(tok.span);
                    // A request, or a word starting a line, is where the
                    // `]` was forgotten; any other word is a bad element
                    // (`0 e0 1`), and the array goes on to its `]`.
                    let request = REQUESTS.iter().any(|d| d.name == w) || self.lex.starts_line(tok.span);
                    if is_identifier(&w) && request {
                        self.problem(
                            &mut quiet,
                            format!("this array is not closed before `{w}`"),
                            open,
                            "array starts here",
                        );
                        self.pending = Some(tok);
                        return None;
                    }
                    self.problem(
                        &mut quiet,
                        format!("`{w}` is not a number or a string"),
                        tok.span,
                        "in this array",
                    );
                    ok = false;
                }
                TokenKind::Request(name) => {
                    let message = format!("this array is not closed before `{name}`");
                    self.problem(&mut quiet, message, open, "array starts here");
                    self.pending = Some(Token { kind: TokenKind::Request(name), span: tok.span });
                    return None;
                }
                TokenKind::Floats(_) => {
                    self.problem(&mut quiet, "arrays cannot be nested".into(), tok.span, "an encoded array");
                    ok = false;
                }
                TokenKind::Bad => {
                    quiet = true;
                    ok = false;
                }
                kind => {
                    if !values.push(kind) {
                        let message = "an array holds numbers or strings, not both".into();
                        self.problem(&mut quiet, message, tok.span, "does not match the first element");
                        ok = false;
                    }
                }
            }
        }
    }
}

impl Reader {
    pub fn new() -> Reader {
        Reader {
            dictionary: Dictionary::default(),
            requests: REQUESTS.iter().map(|d| (d.name, d)).collect(),
            warned_unknown: HashSet::new(),
            open: Vec::new(),
            recording: None,
            active: true,
            handler: ErrorHandler::Print,
            stopped: false,
            frames: None,
            skipping_frame: false,
            frames_seen: Vec::new(),
            comments: None,
        }
    }

    /// Tells `listener` of every comment read from now on, in every file
    /// and archive (`None`: no longer); the listener set before is returned.
    /// Comments inside recorded blocks (`ObjectBegin`, `ArchiveBegin`) are
    /// told when the block is read, not when it is replayed.
    pub fn listen_to_comments(&mut self, listener: Option<CommentListener>) -> Option<CommentListener> {
        std::mem::replace(&mut self.comments, listener)
    }

    /// Runs `f` with this reader as the [`Include`] of a request that was
    /// not read from RIB (a C program's `RiProcedural`), so that what `f`
    /// reads is read as this reader reads, problems to `reporter`.
    pub fn include<R>(
        &mut self,
        map: &SourceMap,
        reporter: &dyn Reporter,
        f: impl FnOnce(&mut dyn Include) -> R,
    ) -> R {
        let handled = ErrorFilter::new(reporter, self.handler);
        let cx = Context { map, reporter: &handled };
        let r = f(&mut Includer { reader: self, cx: &cx });
        self.handler = handled.handler();
        r
    }

    /// Carries out only the frames whose `FrameBegin` number `chosen`
    /// accepts. The others are still read to their `FrameEnd` (so errors
    /// in them are reported and `Declare`s in them last), but nothing in
    /// them reaches the [`Ri`]: no shader is compiled, no archive read, no
    /// frame rendered. Requests outside frames are always carried out.
    pub fn only_frames(mut self, chosen: impl Fn(i32) -> bool + 'static) -> Reader {
        self.frames = Some(Box::new(chosen));
        self
    }

    /// The `FrameBegin` numbers read so far (chosen or not), in order.
    pub fn frames_seen(&self) -> &[i32] {
        &self.frames_seen
    }

    /// The token dictionary as the stream has left it so far.
    pub fn dictionary(&self) -> &Dictionary {
        &self.dictionary
    }

    /// Reads a RIB file (ASCII or binary, either of them gzip-compressed). A
    /// file that cannot be read is reported and gives `None`.
    pub fn read_file(
        &mut self,
        path: &Path,
        map: &SourceMap,
        ri: &mut dyn Ri,
        reporter: &dyn Reporter,
    ) -> Option<FileId> {
        match std::fs::read(path) {
            Ok(bytes) => {
                // Open, like the archives it reads: one that reads this file
                // again is a cycle from the first time.
                let key = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
                self.open.push(Source::File(key));
                let file = self.read_top(&path.display().to_string(), Cow::Owned(bytes), map, ri, reporter);
                self.open.pop();
                Some(file)
            }
            Err(e) => {
                reporter.report(Diagnostic::error(format!("cannot read `{}`: {e}", path.display())));
                None
            }
        }
    }

    /// Reads RIB from memory (standard input is read this way, named
    /// `<stdin>`). The text is registered in `map` under `name`; gzip input
    /// is inflated first and its text registered instead.
    pub fn read_bytes(
        &mut self,
        name: &str,
        bytes: &[u8],
        map: &SourceMap,
        ri: &mut dyn Ri,
        reporter: &dyn Reporter,
    ) -> FileId {
        self.read_top(name, Cow::Borrowed(bytes), map, ri, reporter)
    }

    /// A stream read from the top: the `ErrorHandler` in force carries on
    /// from one to the next.
    fn read_top(
        &mut self,
        name: &str,
        bytes: Cow<[u8]>,
        map: &SourceMap,
        ri: &mut dyn Ri,
        reporter: &dyn Reporter,
    ) -> FileId {
        let handled = ErrorFilter::new(reporter, self.handler);
        let cx = Context { map, reporter: &handled };
        let file = self.read_file_bytes(name, bytes, ri, &cx);
        self.handler = handled.handler();
        file
    }

    /// Enters `source` for reading at `at`, unless that would be a cycle or
    /// nest too deep (reported).
    fn enter(&mut self, source: Source, at: Span, cx: &Context) -> bool {
        // A program's output may ask for the same program again (a
        // recursive procedural): only the depth stops it.
        let cycle = !matches!(source, Source::Bytes(_)) && self.open.contains(&source);
        let problem = if cycle {
            let chain: Vec<String> = self
                .open
                .iter()
                .skip_while(|s| **s != source)
                .chain(std::iter::once(&source))
                .map(|s| s.to_string())
                .collect();
            format!("reading {source} here would read it inside itself ({}); skipping it", chain.join(" → "))
        } else if self.open.len() >= MAX_NESTING {
            format!("archives and objects are read more than {MAX_NESTING} deep here; skipping {source}")
        } else {
            self.open.push(source);
            return true;
        };
        cx.reporter.report(Diagnostic::error(problem).at(at));
        false
    }

    /// Registers one file's text and reads its requests.
    /// Registers one file's text and reads its requests. The source map
    /// keeps the text for messages: bytes that are ours (read from a file,
    /// inflated) move there rather than being copied.
    fn read_file_bytes(&mut self, name: &str, bytes: Cow<[u8]>, ri: &mut dyn Ri, cx: &Context) -> FileId {
        // Spans are byte offsets: text that is not UTF-8 keeps one
        // character per byte.
        let lossy = |b: &[u8]| b.iter().map(|&b| if b < 0x80 { b as char } else { '?' }).collect::<String>();
        let (text, problem) = inflate(bytes);
        let (file, kept, registered) = match text {
            Cow::Owned(v) => match String::from_utf8(v) {
                Ok(t) => {
                    let file = cx.map.add(name, t);
                    (file, Cow::Borrowed(&[][..]), cx.map.get(file))
                }
                Err(e) => {
                    let v = e.into_bytes();
                    (cx.map.add_converted(name, lossy(&v), &v), Cow::Owned(v), None)
                }
            },
            Cow::Borrowed(b) => match std::str::from_utf8(b) {
                Ok(t) => (cx.map.add(name, t), Cow::Borrowed(b), None),
                Err(_) => (cx.map.add_converted(name, lossy(b), b), Cow::Borrowed(b), None),
            },
        };
        let text: &[u8] = registered.as_ref().map_or(&kept, |f| f.text.as_bytes());
        if let Some(message) = problem {
            let end = text.len();
            cx.reporter.report(
                Diagnostic::error(message).at_labelled(Span::new(file, end, end), "reading stops here"),
            );
        }
        let recording_before = self.recording.is_some();
        self.read_tokens(text, file, ri, cx);
        // A block recorded here must end here too.
        if !recording_before {
            if let Some(r) = self.recording.as_ref().filter(|r| r.begin.file == file) {
                let end = Span::new(file, text.len(), text.len());
                cx.reporter.report(
                    Diagnostic::error(format!(
                        "this `{}` is never closed by an `{}` in its file",
                        begin_name(r.begin_kind),
                        begin_name(r.end)
                    ))
                    .at_labelled(r.begin, "opened here"),
                );
                self.finish_recording(end, ri);
            }
        }
        file
    }

    fn read_tokens(&mut self, bytes: &[u8], file: FileId, ri: &mut dyn Ri, cx: &Context) {
        let mut stream =
            Stream { lex: Lexer::new(bytes, file, cx.reporter), pending: None, reporter: cx.reporter };
        if self.comments.is_some() {
            stream.lex.keep_comments();
        }
        let mut items = Vec::new();
        // After one piece of junk between requests, say nothing more until
        // the next request.
        let mut in_junk = false;
        while !self.stopped {
            let tok = stream.next();
            // The comments before this request, before it is carried out.
            if let Some(listener) = &mut self.comments {
                for (structure, text) in stream.lex.take_comments() {
                    listener(structure, &text);
                }
            }
            match tok.kind {
                TokenKind::Eof => return,
                kind @ (TokenKind::Word | TokenKind::Request(_)) => {
                    let word = match kind {
                        TokenKind::Request(name) => std::borrow::Cow::Owned(name),
                        _ => stream.lex.text(tok.span),
                    };
                    let ok = stream.items(&mut items);
                    if let Some(def) = self.requests.get(&*word).copied() {
                        in_junk = false;
                        if ok {
                            self.request(def, tok.span, &mut items, ri, cx);
                        }
                    } else if is_identifier(&word) {
                        in_junk = false;
                        self.unknown(&word, tok.span, &mut items, ri, cx);
                    } else if !in_junk {
                        in_junk = true;
                        stream.error(
                            format!("`{word}` is not a RIB request"),
                            tok.span,
                            "expected a request",
                        );
                    }
                }
                TokenKind::Bad => in_junk = true,
                _ => {
                    if !in_junk {
                        let what = match tok.kind {
                            TokenKind::Str(_) => "a string",
                            TokenKind::ArrayOpen | TokenKind::ArrayClose | TokenKind::Floats(_) => "an array",
                            _ => "a number",
                        };
                        stream.error(
                            format!("expected a request, found {what}"),
                            tok.span,
                            "not part of any request",
                        );
                    }
                    in_junk = true;
                }
            }
            if cx.reporter.failed() || ri.aborted() {
                self.stopped = true;
            }
        }
    }

    fn unknown(&mut self, word: &str, span: Span, items: &mut Vec<Item>, ri: &mut dyn Ri, cx: &Context) {
        if self.warned_unknown.insert(word.to_string()) {
            let mut d = Diagnostic::warning(format!("unknown request `{word}`; skipping it")).at(span);
            if let Some(s) = closest_name(word, REQUESTS.iter().map(|d| d.name)) {
                d = d.with_note(format!("did you mean `{s}`?"));
            }
            cx.reporter.report(d);
        }
        // Recordings keep requests the reader knows only.
        if self.recording.is_some() || !self.active {
            return;
        }
        let spans: Vec<Span> = items.iter().map(|i| i.span).collect();
        let args: Vec<Arg> = items.drain(..).map(|i| i.kind.into_arg()).collect();
        let params = ParamList::default();
        ri.other(&GenericRequest {
            name: word,
            known: false,
            args: &args,
            params: &params,
            loc: Loc { request: span, args: &spans },
        });
    }

    /// Matches the items after a request keyword against the request's
    /// definition and carries the request out.
    fn request(
        &mut self,
        def: &'static RequestDef,
        span: Span,
        items: &mut [Item],
        ri: &mut dyn Ri,
        cx: &Context,
    ) {
        let report_arg_error = |e: ArgError| {
            let d = match e {
                ArgError::Missing(names) => {
                    Diagnostic::error(format!("`{}` is missing {}", def.name, name_list(&names))).at(span)
                }
                ArgError::Wrong(at, message) => Diagnostic::error(message).at(at),
            };
            cx.reporter.report(d.with_note(format!("usage: {}", def.usage())));
        };
        let mut args = Vec::with_capacity(def.args.len());
        let mut spans = Vec::with_capacity(def.args.len());
        let mut i = 0;
        for (k, spec) in def.args.iter().enumerate() {
            if let ArgSpec::Rest = spec {
                for item in &mut items[i..] {
                    spans.push(item.span);
                    args.push(take(item).into_arg());
                }
                i = items.len();
                continue;
            }
            match take_arg(def.name, span, spec, items, &mut i) {
                Ok((arg, s)) => {
                    args.push(arg);
                    spans.push(s);
                }
                Err(ArgError::Missing(mut names)) => {
                    names.extend(def.args[k + 1..].iter().map(|a| a.name()));
                    // A matrix is one name for its 16 numbers.
                    names.dedup();
                    return report_arg_error(ArgError::Missing(names));
                }
                Err(e) => return report_arg_error(e),
            }
        }
        let params = if def.params {
            match self.params(def, &mut items[i..], cx.reporter) {
                Some(p) => p,
                None => return,
            }
        } else {
            if let Some(extra) = items.get(i) {
                report_arg_error(ArgError::Wrong(
                    extra.span,
                    format!("`{}` has more arguments than it takes", def.name),
                ));
                // A request of no arguments (`AttributeBegin`, `WorldEnd` …)
                // is still carried out: what follows it is most likely the
                // rest of a request whose name was lost, and skipping a
                // block's beginning or end would unbalance every block
                // after it.
                if !def.args.is_empty() {
                    return;
                }
            }
            ParamList::default()
        };
        if let Action::Stream(StreamRequest::Declare) = def.action {
            // The dictionary types what is read from here on, in a recording
            // too; a declaration in a branch not taken is not made.
            let Some(decl) = declaration(&args, spans.get(1).copied().unwrap_or(span), cx.reporter) else {
                return;
            };
            if self.recording.is_some() || self.active {
                if let Some(Arg::Str(name)) = args.first() {
                    self.dictionary.declare(name, Decl { source: DeclSource::Declared(span), ..decl });
                }
            }
        }
        self.execute(Cow::Owned(Recorded { def, args, params, spans, request: span }), ri, cx);
    }

    /// Carries out one request (read now, or replayed): recorded if a block
    /// is being recorded, skipped in a branch not taken, otherwise passed
    /// to its [`Ri`] method.
    fn execute(&mut self, r: Cow<Recorded>, ri: &mut dyn Ri, cx: &Context) {
        if let Some(rec) = &mut self.recording {
            match r.def.action {
                Action::Stream(s) if s == rec.begin_kind => rec.depth += 1,
                Action::Stream(s) if s == rec.end && rec.depth > 0 => rec.depth -= 1,
                Action::Stream(s) if s == rec.end => return self.finish_recording(r.request, ri),
                _ => {}
            }
            rec.requests.push(r.into_owned());
            return;
        }
        if self.skipping_frame {
            self.skipping_frame = r.def.name != "FrameEnd";
            return;
        }
        let loc = Loc { request: r.request, args: &r.spans };
        let call = Call { name: r.def.name, args: &r.args, params: &r.params, loc };
        if r.def.name == "FrameBegin" && self.active {
            let number = call.int(0);
            self.frames_seen.push(number);
            if self.frames.as_ref().is_some_and(|chosen| !chosen(number)) {
                self.skipping_frame = true;
                return;
            }
        }
        let stream = match r.def.action {
            Action::Call(_) | Action::Stream(_) if !self.active && !is_conditional(r.def) => return,
            Action::Call(f) => return f(ri, &call),
            Action::Stream(s) => s,
        };
        match stream {
            StreamRequest::Declare => {
                if let Some(decl) = declaration(call.args, loc.arg(1), cx.reporter) {
                    ri.declare(call.str(0), &Decl { source: DeclSource::Declared(loc.request), ..decl }, loc);
                }
            }
            StreamRequest::ObjectBegin => {
                let handle = call.handle(0);
                if ri.object_begin(handle, loc) {
                    self.start_recording(StreamRequest::ObjectBegin, format!("object {handle}"), loc.request);
                }
            }
            StreamRequest::ObjectEnd => ri.object_end(None, loc),
            StreamRequest::ObjectInstance => {
                ri.object_instance(call.handle(0), loc, &mut Includer { reader: self, cx })
            }
            StreamRequest::ArchiveBegin => {
                if ri.archive_begin(call.str(0), call.params, loc) {
                    let label = format!("archive `{}`", call.str(0));
                    self.start_recording(StreamRequest::ArchiveBegin, label, loc.request);
                }
            }
            StreamRequest::ArchiveEnd => ri.archive_end(None, loc),
            StreamRequest::ReadArchive => {
                ri.read_archive(call.str(0), call.params, loc, &mut Includer { reader: self, cx })
            }
            StreamRequest::Procedural => {
                let include = &mut Includer { reader: self, cx };
                ri.procedural(call.str(0), call.strings(1), call.floats(2), loc, include)
            }
            StreamRequest::Procedural2 => {
                // The one generator that is RIB: a delayed archive, read as
                // `Procedural "DelayedReadArchive"` is.
                let generator = call.str(0);
                let filename = call.params.get("filename").and_then(|p| p.values.string(0));
                let bound = call.params.get("bound").and_then(|p| p.values.to_floats());
                match (generator, filename) {
                    ("DelayedReadArchive2", Some(filename)) => {
                        let bound = match bound.as_deref() {
                            Some(&[a, b, c, d, e, f]) => [a, b, c, d, e, f],
                            _ => [-1e30, 1e30, -1e30, 1e30, -1e30, 1e30],
                        };
                        let include = &mut Includer { reader: self, cx };
                        ri.procedural("DelayedReadArchive", &[filename.to_string()], bound, loc, include)
                    }
                    ("DelayedReadArchive2", None) => cx.reporter.report(
                        Diagnostic::error(
                            "`Procedural2 \"DelayedReadArchive2\"` needs a \"string filename\"",
                        )
                        .at(loc.request),
                    ),
                    _ => {
                        if self.warned_unknown.insert(format!("Procedural2 {generator}")) {
                            let message = format!(
                                "`Procedural2` generator `{generator}` is not supported (only \"DelayedReadArchive2\"); \
                                 ignoring it"
                            );
                            cx.reporter.report(Diagnostic::warning(message).at(loc.arg(0)));
                        }
                    }
                }
            }
            StreamRequest::IfBegin => self.active = ri.if_begin(call.str(0), loc),
            StreamRequest::ElseIf => self.active = ri.else_if(call.str(0), loc),
            StreamRequest::Else => self.active = ri.else_begin(loc),
            StreamRequest::IfEnd => self.active = ri.if_end(loc),
            StreamRequest::ErrorHandler => {
                let handler = match call.str(0) {
                    "print" => ErrorHandler::Print,
                    "abort" => ErrorHandler::Abort,
                    "ignore" => ErrorHandler::Ignore,
                    "printonce" => ErrorHandler::PrintOnce,
                    other => {
                        let message = format!(
                            "unknown error handler `{other}`; expected \"print\", \"printonce\", \"abort\" or \"ignore\""
                        );
                        return cx.reporter.report(Diagnostic::error(message).at(loc.arg(0)));
                    }
                };
                cx.reporter.set(handler);
                ri.error_handler(handler, loc);
            }
        }
    }

    fn start_recording(&mut self, begin_kind: StreamRequest, label: String, begin: Span) {
        let end = match begin_kind {
            StreamRequest::ObjectBegin => StreamRequest::ObjectEnd,
            _ => StreamRequest::ArchiveEnd,
        };
        self.recording = Some(Record { end, begin_kind, label, depth: 0, begin, requests: Vec::new() });
    }

    /// Hands the block being recorded to its end request, at `end`.
    fn finish_recording(&mut self, end: Span, ri: &mut dyn Ri) {
        let Some(r) = self.recording.take() else { return };
        let body = Some(Recording { label: r.label, requests: r.requests.into() });
        let loc = Loc { request: end, args: &[] };
        match r.end {
            StreamRequest::ObjectEnd => ri.object_end(body, loc),
            _ => ri.archive_end(body, loc),
        }
    }

    /// The parameter list; `None` if any of it was wrong (reported).
    fn params(&self, def: &RequestDef, items: &mut [Item], reporter: &dyn Reporter) -> Option<ParamList> {
        let mut list = Vec::with_capacity(items.len() / 2);
        let mut pairs = items.chunks_mut(2);
        for pair in &mut pairs {
            let [token_item, rest @ ..] = pair else { break };
            if !matches!(token_item.kind, ItemKind::Str(_)) {
                reporter.report(
                    Diagnostic::error(format!(
                        "`{}` expects a parameter name (a string) here, not {}",
                        def.name,
                        token_item.kind.describe()
                    ))
                    .at(token_item.span)
                    .with_note(format!("usage: {}", def.usage())),
                );
                return None;
            }
            let ItemKind::Str(token) = take(token_item) else { return None };
            let Some(value_item) = rest.first_mut() else {
                reporter.report(
                    Diagnostic::error(format!("parameter `{token}` has no value"))
                        .at_labelled(token_item.span, "needs a value after it"),
                );
                return None;
            };
            let (name, decl) = if is_inline_declaration(&token) {
                match parse_declaration(&token, true) {
                    Ok((decl, name)) => {
                        let name = name.unwrap_or_default();
                        if array_after_name(&token) {
                            reporter.report(
                                Diagnostic::warning(format!(
                                    "`{token}` puts the array length after the name; read as `{decl} {name}`"
                                ))
                                .at(token_item.span),
                            );
                        }
                        (name, Some(decl))
                    }
                    Err(message) => {
                        reporter.report(Diagnostic::error(message).at(token_item.span));
                        return None;
                    }
                }
            } else {
                let decl = self.dictionary.get(&token).copied();
                (token, decl)
            };
            let values = take(value_item).into_values();
            let decl = match decl {
                Some(d) if values.is_empty() || (d.ty == DeclType::String) == values.is_strings() => Some(d),
                // A standard declaration the values contradict is RenderMan's
                // guess, not the user's: leave the typing to the consumer.
                Some(Decl { source: DeclSource::Standard, .. }) => None,
                Some(d) => {
                    let mut diag = Diagnostic::error(format!(
                        "parameter `{name}` is declared `{d}` but is given {}",
                        if values.is_strings() { "strings" } else { "numbers" }
                    ))
                    .at_labelled(value_item.span, "wrong kind of value");
                    if let DeclSource::Declared(at) = d.source {
                        diag = diag.with_secondary(at, "declared here");
                    }
                    reporter.report(diag);
                    return None;
                }
                None => None,
            };
            list.push(Param { name, decl, values, span: token_item.span, value_span: value_item.span });
        }
        Some(ParamList { list })
    }
}

/// `Declare`'s declaration (its second argument, at `at`); `None` if it
/// does not parse (reported).
fn declaration(args: &[Arg], at: Span, reporter: &dyn Reporter) -> Option<Decl> {
    let Some(Arg::Str(text)) = args.get(1) else { return None };
    if text.trim().is_empty() {
        // Liquid writes `Declare "cubic" ""`: it declares nothing, and
        // the peers pass over it.
        let name = match args.first() {
            Some(Arg::Str(name)) => name.as_str(),
            _ => "",
        };
        reporter.report(
            Diagnostic::warning(format!("this declaration of `{name}` gives no type; ignoring it")).at(at),
        );
        return None;
    }
    match parse_declaration(text, false) {
        Ok((decl, _)) => Some(decl),
        Err(message) => {
            reporter.report(Diagnostic::error(message).at(at));
            None
        }
    }
}

/// `IfBegin`, `ElseIf`, `Else` and `IfEnd`, which are passed on even in a
/// branch not taken.
fn is_conditional(def: &RequestDef) -> bool {
    matches!(
        def.action,
        Action::Stream(
            StreamRequest::IfBegin | StreamRequest::ElseIf | StreamRequest::Else | StreamRequest::IfEnd
        )
    )
}

/// The request name of a block's begin or end.
fn begin_name(s: StreamRequest) -> &'static str {
    match s {
        StreamRequest::ObjectBegin => "ObjectBegin",
        StreamRequest::ObjectEnd => "ObjectEnd",
        StreamRequest::ArchiveBegin => "ArchiveBegin",
        _ => "ArchiveEnd",
    }
}

/// Moves an item's value out, leaving a cheap marker of the same kind of
/// thing.
fn take(item: &mut Item) -> ItemKind {
    let marker = match &item.kind {
        ItemKind::Int(i) => ItemKind::Int(*i),
        ItemKind::Real(r) => ItemKind::Real(*r),
        ItemKind::Str(_) => ItemKind::Str(String::new()),
        ItemKind::Array(_) => ItemKind::Array(Values::Floats(Vec::new())),
    };
    std::mem::replace(&mut item.kind, marker)
}

/// Reads one positional argument of shape `spec` from `items[*i..]`.
fn take_arg(
    request: &str,
    at: Span,
    spec: &ArgSpec,
    items: &mut [Item],
    i: &mut usize,
) -> Result<(Arg, Span), ArgError> {
    match spec {
        ArgSpec::OptionalFloats(_) if *i >= items.len() => {
            return Ok((Arg::Array(Values::Floats(vec![])), at))
        }
        ArgSpec::Floats(_) | ArgSpec::OptionalFloats(_) | ArgSpec::Matrix(_) => {
            return fixed_numbers(request, spec, items, i)
        }
        ArgSpec::Numbers(name) => return any_numbers(request, at, name, items, i),
        ArgSpec::TrailingStrArray(_) | ArgSpec::TrailingIntArray(_) | ArgSpec::TrailingFloatArray(_)
            if items.get(*i).is_none_or(|item| matches!(item.kind, ItemKind::Str(_)))
                && !lone_tag(spec, items, *i) =>
        {
            let empty = match spec {
                ArgSpec::TrailingStrArray(_) => Values::Strings(vec![]),
                ArgSpec::TrailingIntArray(_) => Values::Ints(vec![]),
                _ => Values::Floats(vec![]),
            };
            return Ok((Arg::Array(empty), at));
        }
        _ => {}
    }
    let Some(item) = items.get_mut(*i) else {
        return Err(ArgError::Missing(vec![spec.name()]));
    };
    let span = item.span;
    let kind = take(item);
    *i += 1;
    let wrong = |expected: &str, found: &ItemKind| {
        ArgError::Wrong(
            span,
            format!("`{request}` expects {expected} for {}, not {}", spec.name(), found.describe()),
        )
    };
    let integral = |x: f32| x.fract() == 0.0 && x.abs() < 2.0e9;
    // A scalar argument may also be written as a one-element array.
    let scalar = |k: ItemKind| match k {
        ItemKind::Array(Values::Ints(v)) if v.len() == 1 => ItemKind::Int(v[0]),
        ItemKind::Array(Values::Floats(v)) if v.len() == 1 => ItemKind::Real(v[0]),
        ItemKind::Array(Values::Strings(mut v)) if v.len() == 1 => ItemKind::Str(v.pop().unwrap_or_default()),
        k => k,
    };
    let arg = match spec {
        ArgSpec::Int(_) => match scalar(kind) {
            ItemKind::Int(v) => Arg::Int(v),
            ItemKind::Real(r) if integral(r) => Arg::Int(r as i32),
            k => return Err(wrong("an integer", &k)),
        },
        ArgSpec::Float(_) => {
            let k = scalar(kind);
            match k.number() {
                Some(v) => Arg::Float(v),
                None => return Err(wrong("a number", &k)),
            }
        }
        ArgSpec::Str(_) => match scalar(kind) {
            ItemKind::Str(s) => Arg::Str(s),
            k => return Err(wrong("a string", &k)),
        },
        ArgSpec::Handle(_) => match scalar(kind) {
            ItemKind::Int(v) => Arg::Int(v),
            ItemKind::Str(s) => Arg::Str(s),
            k => return Err(wrong("a number or a string", &k)),
        },
        ArgSpec::Basis(_) => match kind {
            ItemKind::Str(s) => Arg::Str(s),
            ItemKind::Array(v) if v.len() == 16 && !v.is_strings() => {
                Arg::Array(Values::Floats(v.into_floats().unwrap_or_default()))
            }
            k => return Err(wrong("a basis name or 16 numbers", &k)),
        },
        ArgSpec::FloatArray(_) | ArgSpec::TrailingFloatArray(_) => match kind {
            k @ (ItemKind::Str(_) | ItemKind::Array(Values::Strings(_))) => {
                return Err(wrong("an array of numbers", &k))
            }
            k => Arg::Array(Values::Floats(k.into_values().into_floats().unwrap_or_default())),
        },
        ArgSpec::IntArray(_) | ArgSpec::TrailingIntArray(_) => match kind {
            ItemKind::Int(v) => Arg::Array(Values::Ints(vec![v])),
            ItemKind::Array(Values::Ints(v)) => Arg::Array(Values::Ints(v)),
            ItemKind::Array(Values::Floats(v)) if v.iter().all(|&x| integral(x)) => {
                Arg::Array(Values::Ints(v.iter().map(|&x| x as i32).collect()))
            }
            k => return Err(wrong("an array of integers", &k)),
        },
        ArgSpec::StrArray(_) | ArgSpec::TrailingStrArray(_) => match kind {
            ItemKind::Str(s) => Arg::Array(Values::Strings(vec![s])),
            ItemKind::Array(Values::Strings(v)) => Arg::Array(Values::Strings(v)),
            ItemKind::Array(v) if v.is_empty() => Arg::Array(Values::Strings(vec![])),
            k => return Err(wrong("an array of strings", &k)),
        },
        // Number groups were read above; `Rest` by the caller.
        ArgSpec::Floats(_)
        | ArgSpec::OptionalFloats(_)
        | ArgSpec::Matrix(_)
        | ArgSpec::Numbers(_)
        | ArgSpec::Rest => return Err(ArgError::Missing(vec![])),
    };
    Ok((arg, span))
}

/// Whether the bare string at `items[i]` is a single tag written without
/// brackets (its two argument counts follow, as integers) rather than the
/// first parameter name, whose values would not be two integers.
fn lone_tag(spec: &ArgSpec, items: &[Item], i: usize) -> bool {
    matches!(spec, ArgSpec::TrailingStrArray(_))
        && matches!(items.get(i + 1).map(|item| &item.kind), Some(ItemKind::Array(Values::Ints(n))) if n.len() == 2)
}

/// Any count of numbers (even none), bare or in one array.
fn any_numbers(
    request: &str,
    at: Span,
    name: &str,
    items: &mut [Item],
    i: &mut usize,
) -> Result<(Arg, Span), ArgError> {
    let Some(first) = items.get_mut(*i) else {
        return Ok((Arg::Array(Values::Floats(vec![])), at));
    };
    let span = first.span;
    match &first.kind {
        ItemKind::Array(v) if !v.is_strings() => {
            let f = take(first).into_values().into_floats().unwrap_or_default();
            *i += 1;
            return Ok((Arg::Array(Values::Floats(f)), span));
        }
        ItemKind::Array(_) | ItemKind::Str(_) => {
            return Err(ArgError::Wrong(
                span,
                format!("`{request}` expects numbers for {name}, not {}", first.kind.describe()),
            ))
        }
        _ => {}
    }
    let mut f = Vec::new();
    let mut end = span;
    while let Some(v) = items.get(*i).and_then(|it| it.kind.number()) {
        f.push(v);
        end = items[*i].span;
        *i += 1;
    }
    Ok((Arg::Array(Values::Floats(f)), span.to(end)))
}

/// The names of the numbers of a fixed-size group from the `k`th on (a
/// matrix has one name for all of them).
fn group_names(spec: &ArgSpec, k: usize) -> Vec<&'static str> {
    match *spec {
        ArgSpec::Floats(names) | ArgSpec::OptionalFloats(names) => names.split(' ').skip(k).collect(),
        _ => vec![spec.name()],
    }
}

/// The count of numbers a fixed-size group holds.
fn group_len(spec: &ArgSpec) -> usize {
    match *spec {
        ArgSpec::Floats(names) | ArgSpec::OptionalFloats(names) => names.split(' ').count(),
        _ => 16,
    }
}

/// "4 numbers (radius zmin zmax thetamax)", for messages.
fn group_expected(spec: &ArgSpec) -> String {
    match *spec {
        ArgSpec::Floats(names) | ArgSpec::OptionalFloats(names) => {
            format!("{} numbers ({names})", group_len(spec))
        }
        _ => "16 numbers (a 4×4 matrix)".to_string(),
    }
}

/// A fixed-size group of numbers: bare, in one array, or in arrays that add
/// up to it (`Hyperboloid [x1 y1 z1] [x2 y2 z2] thetamax`).
fn fixed_numbers(
    request: &str,
    spec: &ArgSpec,
    items: &mut [Item],
    i: &mut usize,
) -> Result<(Arg, Span), ArgError> {
    let n = group_len(spec);
    let Some(first) = items.get(*i) else {
        return Err(ArgError::Missing(group_names(spec, 0)));
    };
    let span = first.span;
    if let ItemKind::Array(v) = &first.kind {
        let mut count = 0;
        let mut end = *i;
        while count < n {
            match items.get(end).map(|it| &it.kind) {
                Some(ItemKind::Array(a)) if !a.is_strings() => count += a.len(),
                Some(ItemKind::Int(_) | ItemKind::Real(_)) if end > *i => count += 1,
                _ => break,
            }
            end += 1;
        }
        if v.is_strings() || count != n {
            return Err(ArgError::Wrong(
                span,
                format!("`{request}` expects {}, but this array has {}", group_expected(spec), v.describe()),
            ));
        }
        let mut f = Vec::with_capacity(n);
        for it in &mut items[*i..end] {
            match take(it) {
                ItemKind::Array(a) => f.extend(a.into_floats().unwrap_or_default()),
                k => f.extend(k.number()),
            }
        }
        let last = items[end - 1].span;
        *i = end;
        return Ok((Arg::Array(Values::Floats(f)), span.to(last)));
    }
    let mut f = Vec::with_capacity(n);
    let mut end = span;
    while f.len() < n {
        let Some(it) = items.get(*i) else {
            return Err(ArgError::Missing(group_names(spec, f.len())));
        };
        match it.kind.number() {
            Some(v) => {
                f.push(v);
                end = it.span;
                *i += 1;
            }
            None => {
                let name = group_names(spec, f.len()).first().copied().unwrap_or_default();
                return Err(ArgError::Wrong(
                    it.span,
                    format!("`{request}` expects a number for {name}, not {}", it.kind.describe()),
                ));
            }
        }
    }
    Ok((Arg::Array(Values::Floats(f)), span.to(end)))
}

/// The bytes to read: gzip input (magic 1f 8b) inflated, anything else as
/// it is. A problem inflating is returned as a message; the bytes inflated
/// before it are still read.
fn inflate(mut bytes: Cow<[u8]>) -> (Cow<[u8]>, Option<String>) {
    // Spans are 32-bit offsets, so no file may exceed 4 GiB.
    const LIMIT: u64 = u32::MAX as u64;
    if !bytes.starts_with(&[0x1f, 0x8b]) {
        if bytes.len() as u64 > LIMIT {
            let msg =
                "this file is larger than 4 GiB, which Sheen cannot read; reading stops here".to_string();
            match &mut bytes {
                Cow::Borrowed(b) => *b = &b[..LIMIT as usize],
                Cow::Owned(v) => v.truncate(LIMIT as usize),
            }
            return (bytes, Some(msg));
        }
        return (bytes, None);
    }
    let mut out = Vec::new();
    let mut decoder = flate2::read::MultiGzDecoder::new(&bytes[..]).take(LIMIT + 1);
    let problem = match decoder.read_to_end(&mut out) {
        Ok(_) if out.len() as u64 > LIMIT => {
            out.truncate(LIMIT as usize);
            Some("this gzip-compressed file inflates to more than 4 GiB, which Sheen cannot read".to_string())
        }
        Ok(_) => None,
        Err(e) => {
            // Keep whole lines only: a request cut in the middle by the damage
            // is not worth a second message.
            let keep = out.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            out.truncate(keep);
            Some(format!(
                "the gzip-compressed data of this file is damaged ({e}); only the lines before it are read"
            ))
        }
    };
    (Cow::Owned(out), problem)
}
