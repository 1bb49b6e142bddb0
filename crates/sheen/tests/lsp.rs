//! `sheen lsp` spoken to as an editor speaks to it: the chapter's `bdiff`
//! listing as printed (typos and all) is opened and gets exactly the
//! diagnostics `sheen check` prints for the file, then is fixed and gets
//! none; hover, definition, completion and symbols answer on it.

mod common;

use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};

const PRINTED: &str = include_str!("../../sheen-rsl/tests/errors/bdiff_as_printed.sl");

/// The listing with its mistakes corrected.
const FIXED: &str = "float biasFunc(float t;float a;)
{
    return pow(t,-(log(a)/log(2)));
}
color bdiff (float bias;)
{
    color C = 0;
    extern point P;
    extern normal N;
    illuminance (P, N, PI/2)
        {
        extern vector L;
        vector Ln = normalize(L);
        normal Nn = normalize(N);
        float cos_theta_i = Ln.Nn;
        C += biasFunc(cos_theta_i,bias);
    }
    return C;
}
";

struct Client {
    child: Child,
    input: ChildStdin,
    output: BufReader<ChildStdout>,
    next_id: i64,
}

impl Client {
    fn start() -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_sheen"))
            .arg("lsp")
            .env("SHEEN_SHADER_CACHE", "off")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let input = child.stdin.take().unwrap();
        let output = BufReader::new(child.stdout.take().unwrap());
        Client { child, input, output, next_id: 1 }
    }

    fn send(&mut self, message: Value) {
        let text = message.to_string();
        write!(self.input, "Content-Length: {}\r\n\r\n{text}", text.len()).unwrap();
        self.input.flush().unwrap();
    }

    fn read(&mut self) -> Value {
        let mut length = 0;
        loop {
            let mut line = String::new();
            assert!(self.output.read_line(&mut line).unwrap() > 0, "the server closed its output");
            let line = line.trim_end();
            if line.is_empty() {
                break;
            }
            if let Some(n) = line.strip_prefix("Content-Length: ") {
                length = n.parse().unwrap();
            }
        }
        let mut body = vec![0; length];
        self.output.read_exact(&mut body).unwrap();
        serde_json::from_slice(&body).unwrap()
    }

    fn request(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}));
        loop {
            let m = self.read();
            if m.get("id") == Some(&json!(id)) {
                return m;
            }
        }
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({"jsonrpc": "2.0", "method": method, "params": params}));
    }

    /// The next diagnostics published for `uri`.
    fn diagnostics_for(&mut self, uri: &str) -> Vec<Value> {
        loop {
            let m = self.read();
            if m["method"] == "textDocument/publishDiagnostics" && m["params"]["uri"] == uri {
                return m["params"]["diagnostics"].as_array().unwrap().clone();
            }
        }
    }
}

fn uri_of(path: &Path) -> String {
    format!("file://{}", path.display())
}

/// `sheen check`'s diagnostics for a file: (severity, sentence, line, column).
fn checked(path: &Path) -> Vec<(String, String, u64, u64)> {
    let out = Command::new(env!("CARGO_BIN_EXE_sheen")).arg("check").arg(path).output().unwrap();
    let text = String::from_utf8(out.stderr).unwrap();
    let mut found = Vec::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        let Some((severity, message)) = line.split_once(": ") else { continue };
        if severity != "error" && severity != "warning" {
            continue;
        }
        let at = lines.next().unwrap().trim_start().strip_prefix("--> ").unwrap().to_string();
        let mut parts = at.rsplitn(3, ':');
        let col = parts.next().unwrap().parse().unwrap();
        let line_no = parts.next().unwrap().parse().unwrap();
        found.push((severity.to_string(), message.to_string(), line_no, col));
    }
    found
}

/// The same four facts of the server's diagnostics.
fn served(list: &[Value]) -> Vec<(String, String, u64, u64)> {
    list.iter()
        .map(|d| {
            let severity = if d["severity"] == 1 { "error" } else { "warning" };
            let message = d["message"].as_str().unwrap().lines().next().unwrap().to_string();
            let start = &d["range"]["start"];
            (
                severity.to_string(),
                message,
                start["line"].as_u64().unwrap() + 1,
                start["character"].as_u64().unwrap() + 1,
            )
        })
        .collect()
}

fn position_of(text: &str, needle: &str, nth: usize) -> Value {
    let at = text.match_indices(needle).nth(nth).unwrap().0;
    let line = text[..at].matches('\n').count();
    let column = at - text[..at].rfind('\n').map_or(0, |i| i + 1);
    json!({"line": line, "character": column + 1})
}

#[test]
fn an_editor_sees_what_sheen_check_says_then_finds_its_way_around() {
    let dir = common::scratch("lsp");
    let path = dir.join("bdiff_as_printed.sl");
    std::fs::write(&path, PRINTED).unwrap();
    let uri = uri_of(&path);
    let mut client = Client::start();
    let init = client.request("initialize", json!({"processId": null, "rootUri": null, "capabilities": {}}));
    let caps = &init["result"]["capabilities"];
    assert_eq!(caps["hoverProvider"], true, "{init}");
    assert_eq!(caps["definitionProvider"], true);
    assert_eq!(caps["documentSymbolProvider"], true);
    client.notify("initialized", json!({}));

    // As printed: exactly `sheen check`'s diagnostics.
    client.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": uri, "languageId": "rsl", "version": 1, "text": PRINTED}}),
    );
    let printed = client.diagnostics_for(&uri);
    let expected = checked(&path);
    assert_eq!(expected.len(), 4, "{expected:?}");
    assert_eq!(served(&printed), expected);
    // The warning's "did you mean" label travels as related information.
    let related = printed.iter().find_map(|d| d.get("relatedInformation")).expect("related information");
    assert!(related[0]["message"].as_str().unwrap().contains("normalize(L)"), "{related}");

    // Fixed: none.
    client.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 2}, "contentChanges": [{"text": FIXED}]}),
    );
    assert_eq!(client.diagnostics_for(&uri), Vec::<Value>::new());

    let at = |needle: &str, nth: usize| json!({"textDocument": {"uri": uri}, "position": position_of(FIXED, needle, nth)});
    // Hover: a built-in's signatures and meaning; the user's function; a variable.
    let hover = client.request("textDocument/hover", at("normalize", 0));
    let text = hover["result"]["contents"]["value"].as_str().unwrap().to_string();
    assert!(text.contains("vector normalize(vector)") && text.contains("length 1"), "{text}");
    let hover = client.request("textDocument/hover", at("biasFunc", 1));
    assert!(
        hover["result"]["contents"]["value"].as_str().unwrap().contains("float biasFunc(float t; float a)"),
        "{hover}"
    );
    let hover = client.request("textDocument/hover", at("Nn;", 0));
    assert!(hover["result"]["contents"]["value"].as_str().unwrap().contains("normal Nn"), "{hover}");
    let hover = client.request("textDocument/hover", at("P, N", 0));
    assert!(hover["result"]["contents"]["value"].as_str().unwrap().contains("point P"), "{hover}");

    // Definition: the function's name on line 1; the variable's declaration.
    let def = client.request("textDocument/definition", at("biasFunc", 1));
    assert_eq!(def["result"]["uri"], uri);
    assert_eq!(def["result"]["range"]["start"], json!({"line": 0, "character": 6}));
    let def = client.request("textDocument/definition", at("Ln.", 0));
    assert_eq!(def["result"]["range"]["start"]["line"], 12, "{def}");

    // Completion: built-ins, globals and the file's own names.
    let completion = client.request("textDocument/completion", at("C +=", 0));
    let labels: Vec<&str> = completion["result"]["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["label"].as_str().unwrap())
        .collect();
    for name in ["biasFunc", "bdiff", "cos_theta_i", "normalize", "specular", "Cl"] {
        assert!(labels.contains(&name), "{name} missing from completion");
    }

    // Symbols: the two functions.
    let symbols = client.request("textDocument/documentSymbol", json!({"textDocument": {"uri": uri}}));
    let names: Vec<&str> =
        symbols["result"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["biasFunc", "bdiff"]);

    // A malformed message gets an error and the server goes on.
    write!(client.input, "Content-Length: 7\r\n\r\n{{broken").unwrap();
    client.input.flush().unwrap();
    let error = client.read();
    assert_eq!(error["error"]["code"], -32700, "{error}");
    let unknown = client.request("textDocument/rename", json!({}));
    assert_eq!(unknown["error"]["code"], -32601, "{unknown}");

    // A chapter shader: its model comes from illumination.h beside it.
    let shaders = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders").canonicalize().unwrap();
    let glossy = std::fs::read_to_string(shaders.join("glossy.sl")).unwrap();
    let glossy_uri = uri_of(&shaders.join("glossy.sl"));
    client.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": glossy_uri, "languageId": "rsl", "version": 1, "text": glossy}}),
    );
    assert_eq!(client.diagnostics_for(&glossy_uri), Vec::<Value>::new());
    let on = |needle: &str| json!({"textDocument": {"uri": glossy_uri}, "position": position_of(&glossy, needle, 0)});
    let hover = client.request("textDocument/hover", on("Glossy("));
    let text = hover["result"]["contents"]["value"].as_str().unwrap();
    assert!(text.contains("color Glossy(normal Nn; vector V; float roughness; float sharpness)"), "{text}");
    assert!(text.contains("A flat-topped highlight"), "{text}");
    let def = client.request("textDocument/definition", on("Glossy("));
    assert_eq!(def["result"]["uri"], uri_of(&shaders.join("illumination.h")));
    let header = std::fs::read_to_string(shaders.join("illumination.h")).unwrap();
    assert_eq!(
        def["result"]["range"]["start"]["line"],
        header[..header.find("color Glossy(").unwrap()].matches('\n').count()
    );
    let def = client.request("textDocument/definition", on("\"illumination.h\""));
    assert_eq!(def["result"]["uri"], uri_of(&shaders.join("illumination.h")), "{def}");
    let hover = client.request("textDocument/hover", on("roughness,"));
    assert!(hover["result"]["contents"]["value"].as_str().unwrap().contains("float roughness"), "{hover}");
    let symbols = client.request("textDocument/documentSymbol", json!({"textDocument": {"uri": glossy_uri}}));
    let shader = &symbols["result"][0];
    assert_eq!(shader["name"], "glossy");
    let params: Vec<&str> =
        shader["children"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap()).collect();
    assert_eq!(params, ["Ka", "Kd", "Ks", "roughness", "sharpness", "specularcolor"]);

    assert_eq!(client.request("shutdown", Value::Null)["result"], Value::Null);
    client.notify("exit", Value::Null);
    assert!(client.child.wait().unwrap().success());
    let _ = std::fs::remove_dir_all(&dir);
}
