//! `sheen lsp`: a Language Server Protocol server for RSL on standard I/O.
//!
//! In: the editor's JSON-RPC messages (open, change, save and close of
//! `.sl` and `.h` files; hover, definition, completion, document symbols).
//! Out: the compiler's own diagnostics for each file as it is typed —
//! exactly what `sheen check` reports, at the same places, except that a
//! file of functions alone is not an error — and answers
//! found from the compiler's syntax tree and spans (no second parser) and
//! the built-in function table. A malformed message gets a JSON-RPC error
//! and the server goes on; it stops at `exit` or at the end of its input.

mod docs;
mod symbols;

use lsp_server::{ErrorCode, Message, Notification, Request, Response};
use lsp_types as lsp;
use serde_json::{json, Value};
use sheen_diag::{Diagnostic, FileId, Severity, SourceMap, Span};
use sheen_rsl::CompileOptions;
use std::collections::{HashMap, HashSet};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use symbols::{Occurrence, Symbols};

/// Runs the server over standard input and output until `exit` (or the
/// end of input). True when the client shut the server down first, as the
/// protocol asks.
pub fn run() -> bool {
    let stdin = std::io::stdin();
    let mut input = stdin.lock();
    let stdout = std::io::stdout();
    let mut output = stdout.lock();
    let mut server = Server::default();
    serve(&mut server, &mut input, &mut output)
}

fn serve(server: &mut Server, input: &mut impl BufRead, output: &mut impl Write) -> bool {
    loop {
        let message = match Message::read(input) {
            Ok(Some(m)) => m,
            Ok(None) => return server.shut_down,
            Err(e) if e.kind() == std::io::ErrorKind::InvalidData => {
                // The message was read whole but is not JSON-RPC: say so
                // (with no id, as JSON-RPC does when it cannot tell one).
                let body = json!({"jsonrpc": "2.0", "id": null, "error": {
                    "code": ErrorCode::ParseError as i32, "message": e.to_string()}});
                let text = body.to_string();
                let _ = write!(output, "Content-Length: {}\r\n\r\n{text}", text.len());
                let _ = output.flush();
                continue;
            }
            Err(_) => return server.shut_down,
        };
        let replies = match message {
            Message::Request(r) => server.request(r),
            Message::Notification(n) if n.method == "exit" => return server.shut_down,
            Message::Notification(n) => server.notification(n),
            Message::Response(_) => Vec::new(),
        };
        for reply in replies {
            if reply.write(output).is_err() {
                return server.shut_down;
            }
        }
    }
}

/// The open documents and what has been published about them.
#[derive(Default)]
struct Server {
    documents: HashMap<String, String>,
    /// Per open document, the files its last diagnostics were published
    /// for (itself and the headers it includes), so they can be cleared.
    published: HashMap<String, HashSet<String>>,
    shut_down: bool,
}

/// A document compiled: its source map, its file, what the compiler said
/// and the names it defines and uses.
struct Analysis {
    uri: String,
    map: SourceMap,
    file: FileId,
    diagnostics: Vec<Diagnostic>,
    symbols: Symbols,
}

impl Server {
    fn request(&mut self, r: Request) -> Vec<Message> {
        let result = match r.method.as_str() {
            "initialize" => Ok(initialize_result()),
            "shutdown" => {
                self.shut_down = true;
                Ok(Value::Null)
            }
            "textDocument/hover" => self.with_position(&r.params, |s, a, at| s.hover(a, at)),
            "textDocument/definition" => self.with_position(&r.params, |s, a, at| s.definition(a, at)),
            "textDocument/completion" => self.with_position(&r.params, |s, a, at| s.completion(a, at)),
            "textDocument/documentSymbol" => self.document_symbols(&r.params),
            _ => Err((
                ErrorCode::MethodNotFound,
                format!("`{}` is not something this server answers", r.method),
            )),
        };
        let response = match result {
            Ok(v) => Response::new_ok(r.id, v),
            Err((code, message)) => Response::new_err(r.id, code as i32, message),
        };
        vec![Message::Response(response)]
    }

    fn notification(&mut self, n: Notification) -> Vec<Message> {
        let uri = n.params.pointer("/textDocument/uri").and_then(Value::as_str).map(str::to_string);
        let Some(uri) = uri else { return Vec::new() };
        match n.method.as_str() {
            "textDocument/didOpen" => {
                let text = n.params.pointer("/textDocument/text").and_then(Value::as_str).unwrap_or("");
                self.documents.insert(uri.clone(), text.to_string());
            }
            "textDocument/didChange" => {
                // Whole-document sync: the last change holds the text.
                let changes = n.params.get("contentChanges").and_then(Value::as_array);
                if let Some(text) =
                    changes.and_then(|c| c.last()).and_then(|c| c.get("text")).and_then(Value::as_str)
                {
                    self.documents.insert(uri.clone(), text.to_string());
                }
            }
            "textDocument/didSave" => {
                if let Some(text) = n.params.get("text").and_then(Value::as_str) {
                    self.documents.insert(uri.clone(), text.to_string());
                }
            }
            "textDocument/didClose" => {
                self.documents.remove(&uri);
                let files = self.published.remove(&uri).unwrap_or_default();
                return files.into_iter().map(|f| publish(&f, Vec::new())).collect();
            }
            _ => return Vec::new(),
        }
        self.publish_diagnostics(&uri)
    }

    /// Compiles the document as `sheen check` would (its own directory,
    /// then SHEEN_SHADERS, searched for `#include`s) and publishes the
    /// diagnostics of each file they fall in.
    fn publish_diagnostics(&mut self, uri: &str) -> Vec<Message> {
        let Some(analysis) = self.analyse(uri) else { return Vec::new() };
        let mut by_file: HashMap<String, Vec<lsp::Diagnostic>> = HashMap::new();
        by_file.insert(uri.to_string(), Vec::new());
        for d in &analysis.diagnostics {
            let (target, diagnostic) = to_lsp(&analysis.map, analysis.file, uri, d);
            by_file.entry(target).or_default().push(diagnostic);
        }
        let before =
            self.published.insert(uri.to_string(), by_file.keys().cloned().collect()).unwrap_or_default();
        let mut out: Vec<Message> =
            before.iter().filter(|f| !by_file.contains_key(*f)).map(|f| publish(f, Vec::new())).collect();
        let mut files: Vec<_> = by_file.into_iter().collect();
        files.sort_by(|a, b| a.0.cmp(&b.0));
        out.extend(files.into_iter().map(|(f, list)| publish(&f, list)));
        out
    }

    fn analyse(&self, uri: &str) -> Option<Analysis> {
        let text = self.documents.get(uri)?;
        let map = SourceMap::new();
        let path = uri_to_path(uri);
        let name = path.as_ref().map(|p| p.to_string_lossy().into_owned()).unwrap_or_else(|| uri.to_string());
        let file = map.add(name, text.clone());
        let options = CompileOptions { include_dirs: include_dirs(path.as_deref()), defines: Vec::new() };
        // A file of functions (a header, a library) is not an error here.
        let diags = sheen_rsl::check_functions(&map, file, &options);
        let (ast, _) = sheen_rsl::parse(&map, file, &options);
        let symbols = Symbols::of(&ast, &map);
        Some(Analysis { uri: uri.to_string(), map, file, diagnostics: diags.list, symbols })
    }

    /// Runs `answer` on the document and offset a position request names.
    fn with_position(
        &mut self,
        params: &Value,
        answer: impl FnOnce(&Self, &Analysis, usize) -> Value,
    ) -> Result<Value, (ErrorCode, String)> {
        let uri = params.pointer("/textDocument/uri").and_then(Value::as_str);
        let position =
            params.get("position").and_then(|p| serde_json::from_value::<lsp::Position>(p.clone()).ok());
        let (Some(uri), Some(position)) = (uri, position) else {
            return Err((
                ErrorCode::InvalidParams,
                "the request needs a textDocument uri and a position".into(),
            ));
        };
        let Some(analysis) = self.analyse(uri) else {
            return Err((ErrorCode::InvalidParams, format!("{uri} is not open")));
        };
        let text = analysis.map.get(analysis.file).map(|f| f.text.clone()).unwrap_or_default();
        Ok(answer(self, &analysis, offset_of(&text, position)))
    }

    fn hover(&self, a: &Analysis, at: usize) -> Value {
        let Some(occurrence) = a.symbols.at(a.file, at) else { return Value::Null };
        let text = match occurrence {
            Occurrence::Use { name, declared, .. } => match declared {
                Some(d) => format!("```rsl\n{}\n```", d.describe),
                None => match docs::global(name) {
                    Some(meaning) => format!("```rsl\n{name}\n```\nGlobal variable. {meaning}"),
                    None => return Value::Null,
                },
            },
            Occurrence::Call { name, .. } => match a.symbols.function(name) {
                Some(f) => format!(
                    "```rsl\n{}\n```{}",
                    f.describe,
                    f.doc.as_deref().map(|d| format!("\n{d}")).unwrap_or_default()
                ),
                None => {
                    let signatures: Vec<String> =
                        sheen_rsl::builtins::overloads(name).map(|(_, b)| b.describe()).collect();
                    if signatures.is_empty() {
                        return Value::Null;
                    }
                    let meaning = docs::builtin(name).map(|m| format!("\n{m}")).unwrap_or_default();
                    format!("```rsl\n{}\n```{meaning}", signatures.join("\n"))
                }
            },
            Occurrence::Declaration(d) => format!("```rsl\n{}\n```", d.describe),
        };
        json!({"contents": {"kind": "markdown", "value": text}})
    }

    fn definition(&self, a: &Analysis, at: usize) -> Value {
        let span = match a.symbols.at(a.file, at) {
            Some(Occurrence::Use { declared: Some(d), .. }) => Some(d.span),
            Some(Occurrence::Call { name, .. }) => a.symbols.function(name).map(|f| f.span),
            Some(Occurrence::Declaration(d)) => Some(d.span),
            _ => None,
        };
        if let Some(span) = span {
            return location(&a.map, a.file, &a.uri, span)
                .map_or(Value::Null, |l| serde_json::to_value(l).unwrap_or(Value::Null));
        }
        // `#include "name"` on the line: the header it reads.
        let Some(source) = a.map.get(a.file) else { return Value::Null };
        let line_start = source.text[..at.min(source.text.len())].rfind('\n').map_or(0, |i| i + 1);
        let line = source.text[line_start..].lines().next().unwrap_or("");
        let Some(name) = included_name(line) else { return Value::Null };
        let dir = Path::new(&source.name).parent().map(Path::to_path_buf);
        let found = dir.into_iter().chain(include_dirs(None)).map(|d| d.join(&name)).find(|p| p.is_file());
        match found {
            Some(p) => {
                json!({"uri": path_to_uri(&p), "range": {"start": {"line": 0, "character": 0}, "end": {"line": 0, "character": 0}}})
            }
            None => Value::Null,
        }
    }

    fn completion(&self, a: &Analysis, _at: usize) -> Value {
        let mut items = Vec::new();
        let mut seen = HashSet::new();
        for name in a.symbols.names() {
            if seen.insert(name.name.clone()) {
                items.push(json!({"label": name.name, "kind": name.kind, "detail": name.describe}));
            }
        }
        for (name, meaning) in docs::GLOBALS {
            if seen.insert(name.to_string()) {
                items.push(
                    json!({"label": name, "kind": lsp::CompletionItemKind::VARIABLE, "detail": meaning}),
                );
            }
        }
        for b in sheen_rsl::builtins::table() {
            if b.name.starts_with("__") || !seen.insert(b.name.to_string()) {
                continue;
            }
            let mut item =
                json!({"label": b.name, "kind": lsp::CompletionItemKind::FUNCTION, "detail": b.describe()});
            if let Some(m) = docs::builtin(b.name) {
                item["documentation"] = json!(m);
            }
            items.push(item);
        }
        json!({"isIncomplete": false, "items": items})
    }

    fn document_symbols(&self, params: &Value) -> Result<Value, (ErrorCode, String)> {
        let Some(uri) = params.pointer("/textDocument/uri").and_then(Value::as_str) else {
            return Err((ErrorCode::InvalidParams, "the request needs a textDocument uri".into()));
        };
        let Some(a) = self.analyse(uri) else {
            return Err((ErrorCode::InvalidParams, format!("{uri} is not open")));
        };
        // The file's own symbols, not those of the headers it includes.
        let symbol = |s: &symbols::Outline| -> Option<Value> {
            if s.span.file != a.file {
                return None;
            }
            let range = range_in(&a.map, a.file, s.span)?;
            let selection = range_in(&a.map, a.file, s.name_span)?;
            Some(
                json!({"name": s.name, "detail": s.detail, "kind": s.kind, "range": range, "selectionRange": selection}),
            )
        };
        let list: Vec<Value> = a
            .symbols
            .outline()
            .iter()
            .filter_map(|s| {
                let mut v = symbol(s)?;
                v["children"] = Value::Array(s.children.iter().filter_map(symbol).collect());
                Some(v)
            })
            .collect();
        Ok(Value::Array(list))
    }
}

fn initialize_result() -> Value {
    let capabilities = lsp::ServerCapabilities {
        text_document_sync: Some(lsp::TextDocumentSyncCapability::Options(lsp::TextDocumentSyncOptions {
            open_close: Some(true),
            change: Some(lsp::TextDocumentSyncKind::FULL),
            save: Some(lsp::TextDocumentSyncSaveOptions::SaveOptions(lsp::SaveOptions {
                include_text: Some(true),
            })),
            ..Default::default()
        })),
        hover_provider: Some(lsp::HoverProviderCapability::Simple(true)),
        definition_provider: Some(lsp::OneOf::Left(true)),
        completion_provider: Some(lsp::CompletionOptions::default()),
        document_symbol_provider: Some(lsp::OneOf::Left(true)),
        ..Default::default()
    };
    json!({"capabilities": capabilities, "serverInfo": {"name": "sheen", "version": env!("CARGO_PKG_VERSION")}})
}

fn publish(uri: &str, diagnostics: Vec<lsp::Diagnostic>) -> Message {
    Message::Notification(Notification {
        method: "textDocument/publishDiagnostics".into(),
        params: json!({"uri": uri, "diagnostics": diagnostics}),
    })
}

/// The compiler's diagnostic as the protocol has it, and the document it
/// belongs to (its primary span's file; the compiled document when it has
/// none or that file is not on disk). The message is `sheen check`'s
/// sentence, then its label and notes; secondary labels are related
/// information.
fn to_lsp(map: &SourceMap, main: FileId, main_uri: &str, d: &Diagnostic) -> (String, lsp::Diagnostic) {
    let severity = match d.severity {
        Severity::Error => lsp::DiagnosticSeverity::ERROR,
        Severity::Warning => lsp::DiagnosticSeverity::WARNING,
        _ => lsp::DiagnosticSeverity::INFORMATION,
    };
    let mut message = d.message.clone();
    let (mut target, mut range) = (main_uri.to_string(), lsp::Range::default());
    if let Some((span, label)) = &d.primary {
        if !label.is_empty() {
            message.push_str(&format!("\n{label}"));
        }
        let in_other = span.file != main && map.get(span.file).is_some_and(|f| Path::new(&f.name).is_file());
        if span.file == main || in_other {
            if let Some(r) = range_in(map, span.file, *span) {
                range = r;
                if in_other {
                    target = path_to_uri(Path::new(
                        &map.get(span.file).map(|f| f.name.clone()).unwrap_or_default(),
                    ));
                }
            }
        }
    }
    for note in &d.notes {
        message.push_str(&format!("\nnote: {note}"));
    }
    let related: Vec<lsp::DiagnosticRelatedInformation> = d
        .secondary
        .iter()
        .filter_map(|(span, label)| {
            Some(lsp::DiagnosticRelatedInformation {
                location: location(map, main, main_uri, *span)?,
                message: label.clone(),
            })
        })
        .collect();
    let diagnostic = lsp::Diagnostic {
        range,
        severity: Some(severity),
        source: Some("sheen".into()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..Default::default()
    };
    (target, diagnostic)
}

/// Where `span` is, for the editor: in the document itself (by its URI,
/// saved or not) or in a file on disk. Sheen's built-in headers
/// (`@/noises.h`) are no file an editor can open.
fn location(map: &SourceMap, main: FileId, main_uri: &str, span: Span) -> Option<lsp::Location> {
    let range = range_in(map, span.file, span)?;
    let uri = if span.file == main {
        main_uri.to_string()
    } else {
        let name = map.get(span.file)?.name.clone();
        let path = Path::new(&name);
        if !path.is_file() {
            return None;
        }
        path_to_uri(&std::path::absolute(path).ok()?)
    };
    Some(lsp::Location { uri: uri.parse().ok()?, range })
}

fn range_in(map: &SourceMap, file: FileId, span: Span) -> Option<lsp::Range> {
    let text = &map.get(file)?.text;
    let r = span.range();
    Some(lsp::Range { start: position_of(text, r.start), end: position_of(text, r.end) })
}

/// The protocol's position (line, UTF-16 column) of a byte offset.
fn position_of(text: &str, offset: usize) -> lsp::Position {
    let offset = floor_char_boundary(text, offset);
    let before = &text[..offset];
    let line = before.matches('\n').count();
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    let character = text[start..offset].encode_utf16().count();
    lsp::Position { line: line as u32, character: character as u32 }
}

/// The byte offset of the protocol's position (clamped to the text).
fn offset_of(text: &str, p: lsp::Position) -> usize {
    let mut start = 0;
    for _ in 0..p.line {
        match text[start..].find('\n') {
            Some(i) => start += i + 1,
            None => return text.len(),
        }
    }
    let line = text[start..].split('\n').next().unwrap_or("");
    let mut units = 0;
    for (i, c) in line.char_indices() {
        if units >= p.character as usize {
            return start + i;
        }
        units += c.len_utf16();
    }
    start + line.len()
}

fn floor_char_boundary(text: &str, mut i: usize) -> usize {
    i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Where `#include` looks after the including file's directory: the
/// directories of SHEEN_SHADERS, as for `sheen check`.
fn include_dirs(path: Option<&Path>) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> =
        path.and_then(Path::parent).map(|p| vec![p.to_path_buf()]).unwrap_or_default();
    dirs.extend(std::env::var_os("SHEEN_SHADERS").iter().flat_map(std::env::split_paths));
    dirs
}

/// The file an `#include "name"` (or `<name>`) line names.
fn included_name(line: &str) -> Option<String> {
    let rest = line.trim_start().strip_prefix('#')?.trim_start().strip_prefix("include")?.trim();
    let (open, close) = match rest.chars().next()? {
        '"' => ('"', '"'),
        '<' => ('<', '>'),
        _ => return None,
    };
    let inner = rest.strip_prefix(open)?;
    Some(inner[..inner.find(close)?].to_string())
}

/// A `file:` URI's path (percent escapes decoded); `None` for other schemes.
fn uri_to_path(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file://")?;
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let Ok(b) = u8::from_str_radix(&rest[i + 1..i + 3], 16) {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    Some(PathBuf::from(String::from_utf8_lossy(&out).into_owned()))
}

/// The `file:` URI of a path, escaping what a URI cannot hold.
fn path_to_uri(path: &Path) -> String {
    let mut uri = String::from("file://");
    for b in path.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-_.~".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

#[cfg(test)]
mod tests {
    use super::*;
    use lsp_server::RequestId;

    #[test]
    fn positions_count_utf16_units_and_round_trip() {
        let text = "a\nxé𝄞y\n";
        let p = position_of(text, text.find('y').unwrap());
        assert_eq!((p.line, p.character), (1, 4));
        assert_eq!(offset_of(text, p), text.find('y').unwrap());
        assert_eq!(offset_of(text, lsp::Position { line: 9, character: 0 }), text.len());
    }

    #[test]
    fn file_uris_and_paths_convert_both_ways() {
        let path = Path::new("/tmp/a dir/shader#1.sl");
        let uri = path_to_uri(path);
        assert_eq!(uri, "file:///tmp/a%20dir/shader%231.sl");
        assert_eq!(uri_to_path(&uri).unwrap(), path);
        assert_eq!(uri_to_path("untitled:1"), None);
    }

    #[test]
    fn include_lines_name_their_file() {
        assert_eq!(included_name("#include \"noises.h\"").as_deref(), Some("noises.h"));
        assert_eq!(included_name("  #  include <a/b.h> // x").as_deref(), Some("a/b.h"));
        assert_eq!(included_name("float include = 1;"), None);
    }

    #[test]
    fn malformed_messages_get_a_parse_error_and_the_server_goes_on() {
        let shutdown = r#"{"jsonrpc":"2.0","id":1,"method":"shutdown"}"#;
        let input = format!(
            "Content-Length: 5\r\n\r\n{{oops\r\nContent-Length: {}\r\n\r\n{shutdown}",
            shutdown.len()
        );
        let mut out = Vec::new();
        let mut server = Server::default();
        assert!(!serve(&mut server, &mut input.as_bytes(), &mut out) || server.shut_down);
        let out = String::from_utf8(out).unwrap();
        assert!(out.contains("\"code\":-32700") && out.contains("\"id\":null"), "{out}");
        assert!(out.contains("\"id\":1") && out.contains("\"result\":null"), "{out}");
        assert!(server.shut_down);
    }

    #[test]
    fn requests_it_does_not_answer_get_method_not_found() {
        let mut server = Server::default();
        let replies =
            server.request(Request { id: RequestId::from(7), method: "x/y".into(), params: Value::Null });
        let Message::Response(r) = &replies[0] else { panic!() };
        assert_eq!(r.error.as_ref().unwrap().code, ErrorCode::MethodNotFound as i32);
    }
}
