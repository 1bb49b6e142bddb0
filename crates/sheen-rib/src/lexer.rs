//! RIB tokens from bytes (rib.md §1).
//!
//! The lexer works on bytes, not text, because the binary encoding of
//! rib.md §1.1 mixes freely with ASCII at token granularity: every token
//! starts with one byte, and a byte with the top bit set introduces an
//! encoded token. [`Lexer::next`] dispatches on that first byte; the binary
//! decoder (`binary.rs`) is one branch producing the same [`Token`]s. Problems inside a token (an unclosed string, a malformed
//! number) are reported here, once, and the token comes out as
//! [`TokenKind::Bad`] so the parser drops the request without another word.

use crate::params::Values;
use crate::requests::REQUESTS;
use sheen_diag::{Diagnostic, FileId, Reporter, Span};
use std::collections::HashMap;

mod binary;

#[derive(Clone, Debug, PartialEq)]
pub(crate) enum TokenKind {
    /// A bare word: a request name, or something the parser will refuse.
    /// Its text is [`Lexer::text`] of the span.
    Word,
    /// A request named by an encoded token (binary RIB).
    Request(String),
    Int(i32),
    Real(f32),
    Str(String),
    /// A whole array of floats in one encoded token (binary RIB).
    Floats(Vec<f32>),
    ArrayOpen,
    ArrayClose,
    /// A token that was malformed and has been reported already.
    Bad,
    Eof,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Token {
    pub kind: TokenKind,
    pub span: Span,
}

pub(crate) struct Lexer<'a> {
    bytes: &'a [u8],
    pos: usize,
    file: FileId,
    reporter: &'a dyn Reporter,
    /// Binary RIB: request names bound to codes (0314) and strings bound to
    /// numbers (0315), for the rest of the file.
    requests: HashMap<u8, String>,
    strings: HashMap<u16, String>,
    /// Where the last line whose quotes were counted ends.
    checked_to: usize,
    /// The comments passed over since the last [`Lexer::take_comments`]
    /// (byte ranges, `#` included), when they are asked for
    /// (`RiReadArchive`'s callback); `None` when they are not kept.
    comments: Option<Vec<(usize, usize)>>,
}

/// An array being read: integers until the first real (rib.md §1).
pub(crate) enum ArrayBuilder {
    Empty,
    Ints(Vec<i32>),
    Floats(Vec<f32>),
    Strings(Vec<String>),
}

impl ArrayBuilder {
    /// Adds one element; false if it mixes strings and numbers.
    pub fn push(&mut self, kind: TokenKind) -> bool {
        match (&mut *self, kind) {
            (ArrayBuilder::Empty, TokenKind::Int(i)) => *self = ArrayBuilder::Ints(vec![i]),
            (ArrayBuilder::Empty, TokenKind::Real(r)) => *self = ArrayBuilder::Floats(vec![r]),
            (ArrayBuilder::Empty, TokenKind::Str(s)) => *self = ArrayBuilder::Strings(vec![s]),
            (ArrayBuilder::Ints(v), TokenKind::Int(i)) => v.push(i),
            (ArrayBuilder::Ints(v), TokenKind::Real(r)) => {
                // In place: no second array of the same size.
                let mut f: Vec<f32> = std::mem::take(v).into_iter().map(|i| i as f32).collect();
                f.push(r);
                *self = ArrayBuilder::Floats(f);
            }
            (ArrayBuilder::Floats(v), TokenKind::Int(i)) => v.push(i as f32),
            (ArrayBuilder::Floats(v), TokenKind::Real(r)) => v.push(r),
            (ArrayBuilder::Strings(v), TokenKind::Str(s)) => v.push(s),
            _ => return false,
        }
        true
    }

    /// The array, trimmed to its length: a scene's long arrays are held
    /// while later ones grow.
    pub fn finish(self) -> Values {
        match self {
            ArrayBuilder::Empty => Values::Floats(vec![]),
            ArrayBuilder::Ints(mut v) => {
                v.shrink_to_fit();
                Values::Ints(v)
            }
            ArrayBuilder::Floats(mut v) => {
                v.shrink_to_fit();
                Values::Floats(v)
            }
            ArrayBuilder::Strings(v) => Values::Strings(v),
        }
    }
}

/// Bytes that end a bare word or number.
fn is_delimiter(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | b'\r' | 0x0b | 0x0c | b'"' | b'[' | b']' | b'#') || b >= 0x80
}

fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | b'\r' | 0x0b | 0x0c)
}

/// Whether `w` is a C-style number: an optional sign, digits with an
/// optional `.` (or a `.` and digits), then an optional exponent.
/// Returns whether it is an integer (no `.`, no exponent).
fn number_shape(w: &[u8]) -> Option<bool> {
    let mut i = 0;
    if matches!(w.first(), Some(b'+' | b'-')) {
        i = 1;
    }
    let digits = |i: &mut usize| {
        let start = *i;
        while *i < w.len() && w[*i].is_ascii_digit() {
            *i += 1;
        }
        *i - start
    };
    let int_digits = digits(&mut i);
    let mut integer = true;
    let mut frac_digits = 0;
    if w.get(i) == Some(&b'.') {
        integer = false;
        i += 1;
        frac_digits = digits(&mut i);
    }
    if int_digits + frac_digits == 0 {
        return None;
    }
    if matches!(w.get(i), Some(b'e' | b'E')) {
        integer = false;
        i += 1;
        if matches!(w.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        if digits(&mut i) == 0 {
            return None;
        }
    }
    (i == w.len()).then_some(integer)
}

/// `nan`, `inf`, `infinity` in any case, with an optional sign: words a C
/// library would read as numbers but that RenderMan cannot use.
fn is_non_finite_word(w: &[u8]) -> bool {
    let w = w.strip_prefix(b"+").or_else(|| w.strip_prefix(b"-")).unwrap_or(w);
    [&b"nan"[..], b"inf", b"infinity"].iter().any(|k| w.eq_ignore_ascii_case(k))
}

impl<'a> Lexer<'a> {
    pub fn new(bytes: &'a [u8], file: FileId, reporter: &'a dyn Reporter) -> Lexer<'a> {
        Lexer {
            bytes,
            pos: 0,
            file,
            reporter,
            requests: HashMap::new(),
            strings: HashMap::new(),
            checked_to: 0,
            comments: None,
        }
    }

    /// Keeps the comments passed over from now on, for [`Lexer::take_comments`].
    pub fn keep_comments(&mut self) {
        self.comments.get_or_insert_with(Vec::new);
    }

    /// The comments passed over since the last call, in order: each one's
    /// text after its `#` (or `##`) and whether it was a structure comment
    /// (`##`).
    pub fn take_comments(&mut self) -> Vec<(bool, String)> {
        let Some(kept) = self.comments.as_mut() else { return Vec::new() };
        kept.drain(..)
            .map(|(start, end)| {
                let text = &self.bytes[start..end];
                let structure = text.starts_with(b"##");
                let body = &text[if structure { 2 } else { 1 }..];
                (structure, String::from_utf8_lossy(body).into_owned())
            })
            .collect()
    }

    /// Built here rather than by `Span::new`: a call into another crate
    /// for every token is a good part of the lexing time.
    #[inline]
    fn span(&self, start: usize, end: usize) -> Span {
        Span { file: self.file, start: start as u32, end: end.max(start) as u32 }
    }

    /// The source text of a span (lossy for bytes that are not UTF-8).
    pub fn text(&self, span: Span) -> std::borrow::Cow<'a, str> {
        let end = (span.end as usize).min(self.bytes.len());
        let start = (span.start as usize).min(end);
        String::from_utf8_lossy(&self.bytes[start..end])
    }

    /// Whether only blank space comes before `span` on its line.
    pub fn starts_line(&self, span: Span) -> bool {
        let before = &self.bytes[..(span.start as usize).min(self.bytes.len())];
        match before.iter().rposition(|&b| !matches!(b, b' ' | b'\t')) {
            None => true,
            Some(i) => matches!(before[i], b'\n' | b'\r'),
        }
    }

    fn error(&self, message: String, start: usize, end: usize, label: &str) {
        self.reporter.report(Diagnostic::error(message).at_labelled(self.span(start, end), label));
    }

    fn skip_space_and_comments(&mut self) {
        while let Some(&b) = self.bytes.get(self.pos) {
            if is_space(b) {
                self.pos += 1;
            } else if b == b'#' {
                let start = self.pos;
                while self.pos < self.bytes.len() && !matches!(self.bytes[self.pos], b'\n' | b'\r') {
                    self.pos += 1;
                }
                if let Some(kept) = &mut self.comments {
                    kept.push((start, self.pos));
                }
            } else {
                break;
            }
        }
    }

    pub fn next(&mut self) -> Token {
        loop {
            self.skip_space_and_comments();
            let start = self.pos;
            let Some(&b) = self.bytes.get(start) else {
                return Token { kind: TokenKind::Eof, span: self.span(start, start) };
            };
            if start >= self.checked_to && self.skip_line_of_odd_quotes(start) {
                continue;
            }
            let kind = match b {
                b'"' => self.string(),
                b'[' => {
                    self.pos += 1;
                    TokenKind::ArrayOpen
                }
                b']' => {
                    self.pos += 1;
                    TokenKind::ArrayClose
                }
                // An encoded token; a definition yields none, so read on.
                0x80.. => match self.binary() {
                    Some(kind) => kind,
                    None => continue,
                },
                _ => self.bare(),
            };
            return Token { kind, span: self.span(start, self.pos) };
        }
    }

    /// Adds to `array` the plainly written numbers that follow, up to the
    /// first thing that is not one (left for [`Lexer::next`]): the fast path
    /// through the long arrays of real scenes.
    pub fn plain_numbers(&mut self, array: &mut ArrayBuilder) {
        if let ArrayBuilder::Strings(_) = array {
            return;
        }
        loop {
            while self.bytes.get(self.pos).is_some_and(|&b| is_space(b)) {
                self.pos += 1;
            }
            if !self
                .bytes
                .get(self.pos)
                .is_some_and(|&b| b.is_ascii_digit() || matches!(b, b'-' | b'+' | b'.'))
            {
                return;
            }
            match (self.plain_number(), &mut *array) {
                (Some(TokenKind::Int(i)), ArrayBuilder::Ints(v)) => v.push(i),
                (Some(TokenKind::Int(i)), ArrayBuilder::Floats(v)) => v.push(i as f32),
                (Some(TokenKind::Real(r)), ArrayBuilder::Floats(v)) => v.push(r),
                (Some(k), _) => {
                    array.push(k);
                }
                (None, _) => return,
            }
        }
    }

    /// A number or a word, up to the next delimiter.
    fn bare(&mut self) -> TokenKind {
        if let Some(number) = self.plain_number() {
            return number;
        }
        let start = self.pos;
        let first = self.bytes[start];
        if first == b'\'' {
            return self.single_quoted();
        }
        if self.bytes[start..].starts_with(b"$(") {
            return self.placeholder();
        }
        while self.pos < self.bytes.len() && !is_delimiter(self.bytes[self.pos]) {
            self.pos += 1;
        }
        let word = &self.bytes[start..self.pos];
        if is_non_finite_word(word) {
            let w = String::from_utf8_lossy(word);
            self.error(format!("`{w}` is not a number RenderMan can use"), start, self.pos, "not finite");
            return TokenKind::Bad;
        }
        if !(first.is_ascii_digit() || matches!(first, b'+' | b'-' | b'.')) {
            return TokenKind::Word;
        }
        match number_shape(word) {
            // A number's shape is all ASCII, so it is valid UTF-8.
            Some(integer) => {
                let text = std::str::from_utf8(word).unwrap_or_default();
                match (integer, text.parse::<i32>()) {
                    (true, Ok(i)) => TokenKind::Int(i),
                    _ => self.real(text, start),
                }
            }
            None => {
                let text = String::from_utf8_lossy(word);
                self.error(format!("`{text}` is not a number"), start, self.pos, "malformed number");
                TokenKind::Bad
            }
        }
    }

    /// The number at the current byte if it is written plainly — an
    /// optional sign, at most 19 digits with an optional `.`, no exponent —
    /// and ends at a delimiter; it is converted as it is scanned. Anything
    /// else is left for the general path (`None`, nothing consumed).
    #[inline(always)]
    fn plain_number(&mut self) -> Option<TokenKind> {
        let b = self.bytes;
        let start = self.pos;
        let mut i = start;
        let negative = b[i] == b'-';
        if negative || b[i] == b'+' {
            i += 1;
        }
        let mut mantissa: u64 = 0;
        let mut digits = 0;
        while let Some(d) = b.get(i).map(|c| c.wrapping_sub(b'0')).filter(|d| *d < 10) {
            mantissa = mantissa.wrapping_mul(10).wrapping_add(d as u64);
            digits += 1;
            i += 1;
        }
        let mut fraction = 0;
        let point = b.get(i) == Some(&b'.');
        if point {
            i += 1;
            while let Some(d) = b.get(i).map(|c| c.wrapping_sub(b'0')).filter(|d| *d < 10) {
                mantissa = mantissa.wrapping_mul(10).wrapping_add(d as u64);
                fraction += 1;
                i += 1;
            }
            digits += fraction;
        }
        if digits == 0 || digits > 19 || !b.get(i).is_none_or(|&c| is_delimiter(c)) {
            return None;
        }
        let kind = if !point && (mantissa as i64) <= i32::MAX as i64 + negative as i64 {
            let v = mantissa as i64;
            TokenKind::Int(if negative { -v } else { v } as i32)
        } else {
            // Exact operands and one rounding: the nearest f32, as a
            // correct decimal conversion gives.
            const POW10: [f32; 11] = [1.0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10];
            let v = if mantissa <= 1 << 24 && fraction <= 10 {
                mantissa as f32 / POW10[fraction]
            } else if fraction == 0 && mantissa <= 1 << 53 {
                mantissa as f64 as f32
            } else {
                return None;
            };
            TokenKind::Real(if negative { -v } else { v })
        };
        self.pos = i;
        Some(kind)
    }

    fn real(&mut self, text: &str, start: usize) -> TokenKind {
        let v = text.parse::<f32>().unwrap_or(f32::NAN);
        if v.is_finite() {
            TokenKind::Real(v)
        } else {
            self.error(
                format!("`{text}` is too large for a single-precision number"),
                start,
                self.pos,
                "out of range",
            );
            TokenKind::Bad
        }
    }

    /// `'…'`: a string in the wrong quotes, reported as one mistake.
    fn single_quoted(&mut self) -> TokenKind {
        let start = self.pos;
        self.pos += 1;
        while self.pos < self.bytes.len() && !matches!(self.bytes[self.pos], b'\'' | b'\n' | b'\r') {
            self.pos += 1;
        }
        if self.bytes.get(self.pos) == Some(&b'\'') {
            self.pos += 1;
        }
        self.error(
            "strings in RIB are written in double quotes, not single quotes".to_string(),
            start,
            self.pos,
            "use \"…\"",
        );
        TokenKind::Bad
    }

    /// `$(…)`: a template placeholder an exporter or script never replaced.
    fn placeholder(&mut self) -> TokenKind {
        let start = self.pos;
        while self.pos < self.bytes.len() && !matches!(self.bytes[self.pos], b')' | b'\n' | b'\r') {
            self.pos += 1;
        }
        if self.bytes.get(self.pos) == Some(&b')') {
            self.pos += 1;
        }
        let text = String::from_utf8_lossy(&self.bytes[start..self.pos]).into_owned();
        self.error(
            format!("`{text}` looks like a template placeholder that was never filled in"),
            start,
            self.pos,
            "not RIB",
        );
        TokenKind::Bad
    }

    /// A `"…"` string with the escapes of rib.md §1; unknown escapes are
    /// kept as written and `\ ` is a space, as Aqsis reads them.
    fn string(&mut self) -> TokenKind {
        let start = self.pos;
        self.pos += 1;
        let mut out: Vec<u8> = Vec::new();
        loop {
            let Some(&b) = self.bytes.get(self.pos) else {
                let message = "this string is not closed before the end of the file";
                let mut d =
                    Diagnostic::error(message).at_labelled(self.span(start, start + 1), "string starts here");
                // A closing quote forgotten: the rest of the file is not one
                // string. It is taken to end with its line, so what follows
                // (`WorldEnd` most of all) is read and not reported again.
                if let Some(nl) = self.bytes[start..].iter().position(|&b| b == b'\n') {
                    self.pos = start + nl;
                    d = d
                        .with_note("it is taken to end with its line, and the file is read on from the next");
                }
                self.reporter.report(d);
                return TokenKind::Bad;
            };
            self.pos += 1;
            match b {
                b'"' => break,
                b'\\' => self.escape(&mut out),
                // A string may hold a line break, but one that runs on into
                // a line starting with a request has lost its closing quote:
                // it ends with its line, and the requests after it are read
                // as written rather than each inside out.
                b'\n' if self.request_starts(self.pos).is_some() => {
                    let next = self.request_starts(self.pos).unwrap_or_default();
                    let d = Diagnostic::error("this string is not closed on its line")
                        .at_labelled(self.span(start, start + 1), "string starts here")
                        .with_note(format!(
                            "the next line starts with `{next}`, so the string is taken to end with its line"
                        ));
                    self.reporter.report(d);
                    self.pos -= 1;
                    return TokenKind::Bad;
                }
                _ => out.push(b),
            }
        }
        TokenKind::Str(match String::from_utf8(out) {
            Ok(s) => s,
            Err(e) => String::from_utf8_lossy(e.as_bytes()).into_owned(),
        })
    }

    /// A line with an odd number of `"` before a line that starts with a
    /// request has lost a quote (or has one too many): its strings cannot
    /// be told apart from the words between them, and read as they stand
    /// each would be a mistake of its own. One error, and the rest of the
    /// line from `start` is skipped. Lines with binary bytes are not
    /// counted (their data may hold any byte).
    fn skip_line_of_odd_quotes(&mut self, start: usize) -> bool {
        let rest = &self.bytes[start..];
        let end = start + rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
        self.checked_to = end + 1;
        let line = &self.bytes[start..end];
        if line.iter().any(|&b| b >= 0x80) || self.request_starts(end).is_none() {
            return false;
        }
        let (mut open, mut i) = (None, 0);
        while i < line.len() {
            match line[i] {
                b'"' => open = if open.is_some() { None } else { Some(start + i) },
                b'\\' if open.is_some() => i += 1,
                b'#' if open.is_none() => break,
                _ => {}
            }
            i += 1;
        }
        if open.is_none() {
            return false;
        }
        let shown_end = start + line.iter().rposition(|b| !b.is_ascii_whitespace()).map_or(0, |i| i + 1);
        let d = Diagnostic::error("this line has an odd number of `\"`: a quote is missing or one too many")
            .at_labelled(self.span(start, shown_end), "skipped")
            .with_note("its strings cannot be told from the words between them, so the line is skipped");
        self.reporter.report(d);
        self.pos = end;
        true
    }

    /// The request named by the first word at or after `at` (past blank
    /// space and comments), if it is one.
    fn request_starts(&self, at: usize) -> Option<&'static str> {
        let mut rest = &self.bytes[at.min(self.bytes.len())..];
        // Past blank space and comment lines.
        loop {
            let from = rest.iter().position(|b| !b.is_ascii_whitespace())?;
            rest = &rest[from..];
            if rest[0] != b'#' {
                break;
            }
            rest = &rest[rest.iter().position(|&b| b == b'\n')?..];
        }
        let word = rest;
        let len = word.iter().position(|b| !b.is_ascii_alphanumeric()).unwrap_or(word.len());
        let word = std::str::from_utf8(&word[..len]).ok()?;
        REQUESTS.iter().map(|d| d.name).find(|&name| name == word)
    }

    /// The escape after a backslash (already consumed).
    fn escape(&mut self, out: &mut Vec<u8>) {
        let Some(&c) = self.bytes.get(self.pos) else {
            return; // the caller reports the unclosed string
        };
        self.pos += 1;
        match c {
            b'n' => out.push(b'\n'),
            b'r' => out.push(b'\r'),
            b't' => out.push(b'\t'),
            b'b' => out.push(0x08),
            b'f' => out.push(0x0c),
            b'\\' => out.push(b'\\'),
            b'"' => out.push(b'"'),
            b' ' => out.push(b' '),
            b'\n' => {}
            b'\r' => {
                if self.bytes.get(self.pos) == Some(&b'\n') {
                    self.pos += 1;
                }
            }
            b'0'..=b'7' => {
                let mut v = (c - b'0') as u32;
                for _ in 0..2 {
                    match self.bytes.get(self.pos) {
                        Some(&d @ b'0'..=b'7') => {
                            v = v * 8 + (d - b'0') as u32;
                            self.pos += 1;
                        }
                        _ => break,
                    }
                }
                out.push(v as u8);
            }
            _ => {
                out.push(b'\\');
                out.push(c);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sheen_diag::{render, CollectingReporter, SourceMap};

    fn tokens(text: &str) -> (Vec<TokenKind>, String) {
        let map = SourceMap::new();
        let f = map.add("t.rib", text);
        let rep = CollectingReporter::default();
        let mut out = vec![];
        {
            let mut lex = Lexer::new(text.as_bytes(), f, &rep);
            loop {
                let t = lex.next();
                if t.kind == TokenKind::Eof {
                    break;
                }
                out.push(match t.kind {
                    TokenKind::Word => TokenKind::Str(format!("word:{}", lex.text(t.span))),
                    k => k,
                });
            }
        }
        let diags: String = rep.take().iter().map(|d| render(&map, d)).collect();
        (out, diags)
    }

    fn word(w: &str) -> TokenKind {
        TokenKind::Str(format!("word:{w}"))
    }

    #[test]
    fn integers_and_reals_in_every_form() {
        let (t, d) = tokens("0 12 -12 +3 1. .5 -2.5e-3 1e10 1E+2 +.25 -0.0 2147483648");
        assert_eq!(d, "");
        use TokenKind::*;
        assert_eq!(
            t,
            vec![
                Int(0),
                Int(12),
                Int(-12),
                Int(3),
                Real(1.0),
                Real(0.5),
                Real(-2.5e-3),
                Real(1e10),
                Real(100.0),
                Real(0.25),
                Real(-0.0),
                Real(2147483648.0)
            ]
        );
    }

    #[test]
    fn words_arrays_and_delimiters() {
        let (t, d) = tokens("Sphere[1 2]\"a\"Polygon]#c\nWorldEnd");
        assert_eq!(d, "");
        use TokenKind::*;
        assert_eq!(
            t,
            vec![
                word("Sphere"),
                ArrayOpen,
                Int(1),
                Int(2),
                ArrayClose,
                Str("a".into()),
                word("Polygon"),
                ArrayClose,
                word("WorldEnd")
            ]
        );
    }

    #[test]
    fn comments_and_crlf() {
        let (t, d) = tokens("## structure comment\r\nFormat 1 2 # trailing\r\n\t3 #\rWorldBegin");
        assert_eq!(d, "");
        use TokenKind::*;
        assert_eq!(t, vec![word("Format"), Int(1), Int(2), Int(3), word("WorldBegin")]);
    }

    #[test]
    fn string_escapes() {
        let (t, d) = tokens(
            r#""a\nb\rc\td\be\ff\\g\"h\101\0612\7i" "x\qy\ z" "1\
2" "3\
4""#,
        );
        assert_eq!(d, "");
        assert_eq!(
            t,
            vec![
                TokenKind::Str("a\nb\rc\td\x08e\x0cf\\g\"hA12\x07i".into()),
                TokenKind::Str("x\\qy z".into()),
                TokenKind::Str("12".into()),
                TokenKind::Str("34".into()),
            ]
        );
        let (t, _) = tokens("\"a\\\r\nb\" \"é \\303\\251\" \"line\nbreak\"");
        assert_eq!(
            t,
            vec![
                TokenKind::Str("ab".into()),
                TokenKind::Str("é é".into()),
                TokenKind::Str("line\nbreak".into())
            ]
        );
    }

    #[test]
    fn malformed_numbers_are_one_error_each() {
        let (t, d) = tokens("1.2.3 4");
        assert_eq!(t, vec![TokenKind::Bad, TokenKind::Int(4)]);
        assert_eq!(
            d,
            "error: `1.2.3` is not a number\n  --> t.rib:1:1\n  |\n1 | 1.2.3 4\n  | ^^^^^ malformed number\n\n"
        );
        for bad in ["1e", "-", "+.", "1x", "1e+", ".e1"] {
            let (t, d) = tokens(bad);
            assert_eq!(t, vec![TokenKind::Bad], "{bad}");
            assert!(d.starts_with(&format!("error: `{bad}` is not a number")), "{bad}: {d}");
        }
    }

    #[test]
    fn non_finite_and_out_of_range() {
        let (t, d) = tokens("NaN -inf 1e39");
        assert_eq!(t, vec![TokenKind::Bad, TokenKind::Bad, TokenKind::Bad]);
        assert!(d.contains("error: `NaN` is not a number RenderMan can use"));
        assert!(d.contains("error: `-inf` is not a number RenderMan can use"));
        assert!(d.contains("error: `1e39` is too large for a single-precision number"));
    }

    #[test]
    fn unclosed_string_is_one_error() {
        let (t, d) = tokens("Surface \"plas");
        assert_eq!(t, vec![word("Surface"), TokenKind::Bad]);
        assert_eq!(
            d,
            "error: this string is not closed before the end of the file\n  --> t.rib:1:9\n  |\n1 | Surface \"plas\n  |         ^ string starts here\n\n"
        );
        let (t, _) = tokens("\"ends in backslash\\");
        assert_eq!(t, vec![TokenKind::Bad]);
        // A line break in a string is kept, unless the next line starts
        // with a request: then the quote was lost.
        let (t, d) = tokens("Option \"user\" \"string s\" \"two\nlines\" Sides 1\n");
        assert_eq!(t[3], TokenKind::Str("two\nlines".into()));
        assert_eq!(d, "");
        // A line of odd quotes before a request is one error, and skipped
        // (read as it stands, `gaussian` would be an unknown request and
        // `PixelFilter` short of its arguments).
        let (t, d) = tokens("PixelFilter gaussian\" 2 2\nSides 1 \"x\"\n");
        assert_eq!(t, vec![word("Sides"), TokenKind::Int(1), TokenKind::Str("x".into())]);
        assert_eq!(
            d,
            "error: this line has an odd number of `\"`: a quote is missing or one too many\n  --> t.rib:1:1\n  |\n1 | PixelFilter gaussian\" 2 2\n  | ^^^^^^^^^^^^^^^^^^^^^^^^^ skipped\n  |\n  = its strings cannot be told from the words between them, so the line is skipped\n\n"
        );
        // Blank lines and comments before the request do not matter.
        let (t, _) = tokens("PixelFilter gaussian\" 2 2\n\n  # the lights\nSides 1\n");
        assert_eq!(t, vec![word("Sides"), TokenKind::Int(1)]);
        // With bytes beyond ASCII on the line the string alone is cut.
        let (t, d) = tokens("Surface \"mätte\nSides 1 \"x\"\n");
        assert_eq!(
            t,
            vec![
                word("Surface"),
                TokenKind::Bad,
                word("Sides"),
                TokenKind::Int(1),
                TokenKind::Str("x".into())
            ]
        );
        assert_eq!(
            d,
            "error: this string is not closed on its line\n  --> t.rib:1:9\n  |\n1 | Surface \"mätte\n  |         ^ string starts here\n  |\n  = the next line starts with `Sides`, so the string is taken to end with its line\n\n"
        );
        // Over several lines: it ends with its own, and the next is read.
        let (t, d) = tokens("Surface \"matte\n[1]\n");
        assert_eq!(
            t,
            vec![
                word("Surface"),
                TokenKind::Bad,
                TokenKind::ArrayOpen,
                TokenKind::Int(1),
                TokenKind::ArrayClose
            ]
        );
        assert_eq!(
            d,
            "error: this string is not closed before the end of the file\n  --> t.rib:1:9\n  |\n1 | Surface \"matte\n  |         ^ string starts here\n  |\n  = it is taken to end with its line, and the file is read on from the next\n\n"
        );
    }

    #[test]
    fn single_quotes_and_placeholders() {
        let (t, d) = tokens("Surface 'plastic' $(shader) 1");
        assert_eq!(t, vec![word("Surface"), TokenKind::Bad, TokenKind::Bad, TokenKind::Int(1)]);
        assert!(d.contains("error: strings in RIB are written in double quotes, not single quotes"));
        assert!(d.contains("error: `$(shader)` looks like a template placeholder that was never filled in"));
    }
}
