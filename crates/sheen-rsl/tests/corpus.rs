//! The team's shader corpus (`tests/shaders/*.sl`, issue 3): realistic
//! shaders of every kind that together use every construct of RSL. Each
//! must compile with `tests/shaders/include` as the include directory and
//! give no diagnostics at all, except the warnings listed in
//! [`EXPECTED_WARNINGS`] for shaders written to show one. A second test
//! walks the syntax trees and the raw text and fails if the corpus stops
//! covering a construct, so removing or simplifying a shader cannot
//! quietly shrink what is tested. `tests/shaders/pending/` holds shaders
//! that do not compile yet and is not read here.

use sheen_rsl::ast::{
    ArraySize, AssignOp, BaseType, BinaryOp, Block, Detail, Expr, ExprKind, File, Formal, FunctionDef, Init,
    Item, Stmt, StmtKind,
};
use sheen_rsl::{compile, parse, CompileOptions, SourceMap};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Warnings that are the right answer, by file: the exact messages.
const EXPECTED_WARNINGS: &[(&str, &[&str])] = &[
    ("unusedextern.sl", &["`extern` declares `I` here, but the function never uses it"]),
    ("outerreach.sl", &["`gain` belongs to an enclosing function; declare it with `extern` to use it here"]),
];

/// The corpus files, sorted, with names relative to the crate root (the
/// working directory of tests) so that `#include "…"` resolves next to
/// each file and messages read the same on every machine.
fn corpus() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<PathBuf> = std::fs::read_dir(root.join("tests/shaders"))
        .expect("tests/shaders")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "sl"))
        .map(|p| Path::new("tests/shaders").join(p.file_name().unwrap()))
        .collect();
    files.sort();
    files
}

fn options() -> CompileOptions {
    CompileOptions { include_dirs: vec!["tests/shaders/include".into()], ..Default::default() }
}

fn load(map: &SourceMap, path: &Path) -> sheen_rsl::FileId {
    let bytes = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).expect("corpus file");
    map.add_bytes(path.to_string_lossy().into_owned(), &bytes)
}

#[test]
fn every_corpus_shader_compiles_cleanly() {
    std::env::set_current_dir(env!("CARGO_MANIFEST_DIR")).expect("crate root");
    let files = corpus();
    assert!(files.len() >= 80, "the corpus has only {} shaders", files.len());
    for (name, _) in EXPECTED_WARNINGS {
        assert!(files.iter().any(|f| f.file_name().unwrap() == *name), "{name} is listed but missing");
    }
    let mut failures = vec![];
    for path in &files {
        let file_name = path.file_name().unwrap().to_string_lossy().into_owned();
        let map = SourceMap::new();
        let file = load(&map, path);
        let (prog, diags) = compile(&map, file, &options());
        let mut got: Vec<&str> = diags.list.iter().map(|d| d.message.as_str()).collect();
        let mut want: Vec<&str> = EXPECTED_WARNINGS
            .iter()
            .find(|(n, _)| *n == file_name)
            .map(|(_, w)| w.to_vec())
            .unwrap_or_default();
        got.sort();
        want.sort();
        if diags.has_errors() || got != want {
            failures.push(format!("{file_name}: expected warnings {want:?}, got:\n{}", diags.render(&map)));
            continue;
        }
        let prog = prog.expect("no errors, so a program");
        let stem = path.file_stem().unwrap().to_string_lossy();
        if prog.name != stem {
            failures.push(format!("{file_name}: the shader is called `{}`, not after its file", prog.name));
        }
    }
    assert!(failures.is_empty(), "{} of {} shaders:\n{}", failures.len(), files.len(), failures.join("\n"));
}

/// What a walk over one syntax tree found.
#[derive(Default)]
struct Seen {
    features: BTreeSet<String>,
    /// Functions by name: (parameter types, return type) of each overload.
    functions: BTreeMap<String, Vec<(Vec<String>, String)>>,
    calls: BTreeSet<String>,
}

impl Seen {
    fn add(&mut self, f: impl Into<String>) {
        self.features.insert(f.into());
    }

    fn formal(&mut self, f: &Formal, of: &str) {
        self.add(format!("type {}", f.ty.ty.name()));
        if let Some(d) = f.ty.detail {
            self.add(format!("{} {of} parameter", if d == Detail::Uniform { "uniform" } else { "varying" }));
        }
        if f.output {
            self.add(format!("output {of} parameter"));
        }
        match (&f.array, &f.default) {
            (Some(ArraySize::Open(_)), _) => self.add(format!("open array {of} parameter")),
            (Some(ArraySize::Fixed(..)), Some(Init::List(..))) => {
                self.add(format!("array {of} parameter with {{}}"))
            }
            _ => {}
        }
        if of == "shader" && f.default.is_none() {
            self.add("shader parameter without default");
        }
        if let Some(init) = &f.default {
            self.init(init);
        }
    }

    fn init(&mut self, init: &Init) {
        match init {
            Init::Expr(e) => self.expr(e),
            Init::List(items, _) => items.iter().for_each(|e| self.expr(e)),
        }
    }

    fn function(&mut self, f: &FunctionDef, nested: bool) {
        match &f.ret {
            None => self.add("function without return type"),
            Some(t) if t.ty == BaseType::Void => self.add("void function"),
            Some(_) => {}
        }
        if nested {
            self.add("nested function");
        }
        let params = f
            .params
            .iter()
            .map(|p| format!("{}{}", p.ty.ty.name(), if p.array.is_some() { "[]" } else { "" }));
        let ret = f.ret.as_ref().map(|t| t.ty.name()).unwrap_or("void").to_string();
        self.functions.entry(f.name.name.clone()).or_default().push((params.collect(), ret));
        f.params.iter().for_each(|p| self.formal(p, "function"));
        self.block(&f.body, true);
    }

    fn block(&mut self, b: &Block, in_function: bool) {
        b.stmts.iter().for_each(|s| self.stmt(s, in_function, 0));
    }

    fn stmt(&mut self, s: &Stmt, in_function: bool, loops: u32) {
        let body = |me: &mut Seen, s: &Stmt, l| me.stmt(s, in_function, l);
        match &s.kind {
            StmtKind::VarDecl { is_extern, ty, vars } => {
                self.add(format!("type {}", ty.ty.name()));
                if *is_extern {
                    self.add("extern");
                }
                if let Some(d) = ty.detail {
                    self.add(format!("{} local", if d == Detail::Uniform { "uniform" } else { "varying" }));
                }
                for v in vars {
                    if let (Some(ArraySize::Fixed(..)), Some(Init::List(..))) = (&v.array, &v.init) {
                        self.add("local array with {}");
                    }
                    if let Some(init) = &v.init {
                        self.init(init);
                    }
                }
            }
            StmtKind::Function(f) => self.function(f, true),
            StmtKind::Expr(e) => self.expr(e),
            StmtKind::Return(e) => {
                self.add(if in_function { "return in function" } else { "return in shader body" });
                if let Some(e) = e {
                    self.expr(e);
                }
            }
            StmtKind::Break { levels } => {
                self.add(if levels.is_some() { "break n" } else { "break" });
            }
            StmtKind::Continue { levels } => {
                self.add(if levels.is_some() { "continue n" } else { "continue" });
            }
            StmtKind::If { cond, then, otherwise } => {
                if !is_relation(cond) {
                    self.add("float condition");
                }
                self.expr(cond);
                body(self, then, loops);
                if let Some(o) = otherwise {
                    body(self, o, loops);
                }
            }
            StmtKind::While { cond, body: b } => {
                self.add("while");
                if !is_relation(cond) {
                    self.add("float condition");
                }
                self.expr(cond);
                body(self, b, loops + 1);
            }
            StmtKind::For { init, cond, step, body: b } => {
                self.add("for");
                if let Some(i) = init {
                    if matches!(i.kind, StmtKind::VarDecl { .. }) {
                        self.add("for with a declaration");
                    }
                    body(self, i, loops);
                }
                cond.iter().chain(step).for_each(|e| self.expr(e));
                body(self, b, loops + 1);
            }
            StmtKind::Illuminance { args, body: b } => {
                let category = matches!(args.first().map(|a| &a.kind), Some(ExprKind::Str(_)));
                if let Some(ExprKind::Str(c)) = args.first().map(|a| &a.kind) {
                    if c.starts_with('-') {
                        self.add("illuminance category exclusion");
                    }
                }
                let shape = if args.len() - category as usize >= 3 { "P, axis, angle" } else { "P" };
                self.add(format!("illuminance({}{shape})", if category { "category, " } else { "" }));
                if in_function {
                    self.add("illuminance in a function");
                }
                args.iter().for_each(|e| self.expr(e));
                body(self, b, loops + 1);
            }
            StmtKind::Illuminate { args, body: b } => {
                self.add(if args.len() >= 3 { "illuminate(P, axis, angle)" } else { "illuminate(P)" });
                args.iter().for_each(|e| self.expr(e));
                body(self, b, loops);
            }
            StmtKind::Solar { args, body: b } => {
                self.add(if args.is_empty() { "solar()" } else { "solar(axis, angle)" });
                args.iter().for_each(|e| self.expr(e));
                body(self, b, loops);
            }
            StmtKind::Gather { args, body: b, otherwise } => {
                self.add(if otherwise.is_some() { "gather with else" } else { "gather" });
                args.iter().for_each(|e| self.expr(e));
                body(self, b, loops + 1);
                if let Some(o) = otherwise {
                    body(self, o, loops);
                }
            }
            StmtKind::Block(b) => b.stmts.iter().for_each(|s| body(self, s, loops)),
            StmtKind::Empty | StmtKind::Error => {}
        }
    }

    fn expr(&mut self, e: &Expr) {
        match &e.kind {
            ExprKind::Number(_) | ExprKind::Str(_) | ExprKind::Ident(_) | ExprKind::Error => {}
            ExprKind::Index { base, index } => {
                if matches!(base.kind, ExprKind::Str(_)) {
                    self.add("channel selection on a literal");
                }
                self.expr(base);
                self.expr(index);
            }
            ExprKind::Member { base, .. } => {
                self.add("struct member");
                self.expr(base);
            }
            ExprKind::MethodCall { base, args, .. } => {
                self.add("method call");
                self.expr(base);
                args.iter().for_each(|a| self.expr(a));
            }
            ExprKind::Call { name, args } => {
                self.calls.insert(name.name.clone());
                if let Some(Expr { kind: ExprKind::Index { .. }, .. }) = args.first() {
                    self.add("channel selection");
                }
                args.iter().for_each(|a| self.expr(a));
            }
            ExprKind::Unary { operand, .. } => self.expr(operand),
            ExprKind::Binary { op, lhs, rhs } => {
                match op {
                    BinaryOp::Dot => self.add("."),
                    BinaryOp::Cross => self.add("^"),
                    BinaryOp::And | BinaryOp::Or => self.add("&& ||"),
                    _ => {}
                }
                self.expr(lhs);
                self.expr(rhs);
            }
            ExprKind::Ternary { cond, then, otherwise } => {
                self.add("?:");
                [cond, then, otherwise].iter().for_each(|e| self.expr(e));
            }
            ExprKind::Assign { op, target, value } => {
                let name = match op {
                    AssignOp::Assign => "=",
                    AssignOp::Add => "+=",
                    AssignOp::Sub => "-=",
                    AssignOp::Mul => "*=",
                    AssignOp::Div => "/=",
                };
                self.add(name);
                if let ExprKind::Index { .. } = target.kind {
                    self.add("array element assignment");
                }
                self.expr(target);
                self.expr(value);
            }
            ExprKind::Cast { ty, space, operand } => {
                let what = match (&operand.kind, space) {
                    (ExprKind::Tuple(_), Some(_)) => "constructor with space",
                    (_, Some(_)) => "cast with space",
                    (ExprKind::Call { .. }, None) => "typecast of a call",
                    _ => "typecast",
                };
                self.add(format!("{} {what}", ty.name()));
                self.expr(operand);
            }
            ExprKind::Tuple(items) => {
                if items.len() == 16 {
                    self.add("matrix literal");
                }
                items.iter().for_each(|e| self.expr(e));
            }
        }
    }
}

fn is_relation(e: &Expr) -> bool {
    match &e.kind {
        ExprKind::Binary { op, .. } => {
            matches!(
                op,
                BinaryOp::Lt
                    | BinaryOp::Le
                    | BinaryOp::Gt
                    | BinaryOp::Ge
                    | BinaryOp::Eq
                    | BinaryOp::Ne
                    | BinaryOp::And
                    | BinaryOp::Or
            )
        }
        ExprKind::Unary { op: sheen_rsl::ast::UnaryOp::Not, .. } => true,
        _ => false,
    }
}

fn walk(tree: &File, seen: &mut Seen) {
    for item in &tree.items {
        match item {
            Item::Shader(s) => {
                seen.add(format!("shader {}", s.kind.name()));
                s.params.iter().for_each(|p| seen.formal(p, "shader"));
                seen.block(&s.body, false);
            }
            Item::Function(f) => seen.function(f, false),
            Item::Class(c) => {
                seen.add("shader class".to_string());
                c.params.iter().for_each(|p| seen.formal(p, "shader"));
                c.methods.iter().for_each(|m| seen.function(&m.def, false));
            }
            Item::Error(_) => panic!("a corpus file does not parse"),
        }
    }
}

/// Whether two string literals stand next to each other (only white space
/// or comments between), which the compiler joins into one.
fn has_adjacent_string_literals(text: &str) -> bool {
    let b = text.as_bytes();
    let (mut i, mut last_was_string) = (0, false);
    while i < b.len() {
        match b[i] {
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i = text[i + 2..].find("*/").map(|k| i + 4 + k).unwrap_or(b.len());
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'/') => {
                i = text[i..].find(['\n', '\r']).map(|k| i + k).unwrap_or(b.len());
                continue;
            }
            b'"' => {
                if last_was_string {
                    return true;
                }
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
                last_was_string = true;
            }
            c if c.is_ascii_whitespace() => {}
            _ => last_was_string = false,
        }
        i += 1;
    }
    false
}

#[test]
fn the_corpus_covers_the_language() {
    std::env::set_current_dir(env!("CARGO_MANIFEST_DIR")).expect("crate root");
    let mut seen = Seen::default();
    let mut texts = vec![];
    for path in corpus() {
        let map = SourceMap::new();
        let file = load(&map, &path);
        let (tree, diags) = parse(&map, file, &options());
        assert!(!diags.has_errors(), "{}", diags.render(&map));
        walk(&tree, &mut seen);
        texts.push(String::from_utf8_lossy(&std::fs::read(&path).unwrap()).into_owned());
    }
    for dir in ["tests/shaders/include"] {
        for e in std::fs::read_dir(dir).unwrap() {
            texts.push(String::from_utf8_lossy(&std::fs::read(e.unwrap().path()).unwrap()).into_owned());
        }
    }
    // Overloads: same name, different parameter types / same parameters,
    // different return types.
    for overloads in seen.functions.values() {
        for (i, a) in overloads.iter().enumerate() {
            for b in &overloads[i + 1..] {
                if a.0 != b.0 {
                    seen.features.insert("overloading by argument types".into());
                } else if a.1 != b.1 {
                    seen.features.insert("overloading by return type".into());
                }
            }
        }
    }
    // The preprocessor and the file format, from the text.
    let any = |f: &dyn Fn(&str) -> bool| texts.iter().any(|t| f(t));
    let text_features: &[(&str, bool)] = &[
        ("#include \"…\"", any(&|t| t.contains("#include \""))),
        ("#include <…>", any(&|t| t.contains("#include <"))),
        ("object-like #define", any(&|t| t.lines().any(|l| l.starts_with("#define ") && !l.contains('(')))),
        ("function-like #define", any(&|t| t.contains("#define TINTPARAM(") || t.contains("#define pulse("))),
        ("## pasting", any(&|t| t.contains("##"))),
        ("# stringising", any(&|t| t.contains("#define NAME_OF(x) #x"))),
        ("#if with defined()", any(&|t| t.contains("#elif") && t.contains("defined("))),
        ("#ifndef guard", any(&|t| t.contains("#ifndef "))),
        ("#undef", any(&|t| t.contains("#undef "))),
        ("#error in a skipped group", any(&|t| t.contains("#  error"))),
        ("#line", any(&|t| t.contains("#line "))),
        ("#pragma", any(&|t| t.contains("#pragma "))),
        ("backslash continuation", any(&|t| t.contains("\\\n"))),
        ("backslash continuation with CRLF", any(&|t| t.contains("\\\r\n"))),
        ("CRLF line ends", any(&|t| t.contains("\r\n"))),
        ("bare CR line ends", any(&|t| t.contains('\r') && !t.contains("\r\n"))),
        ("atmosphere keyword", any(&|t| t.contains("\natmosphere "))),
        ("adjacent string literals", any(&|t| has_adjacent_string_literals(t))),
    ];
    for (name, found) in text_features {
        if *found {
            seen.features.insert(name.to_string());
        }
    }
    let wanted = [
        // Shader kinds and types.
        "shader surface",
        "shader displacement",
        "shader light",
        "shader volume",
        "shader imager",
        "atmosphere keyword",
        "type float",
        "type string",
        "type color",
        "type point",
        "type vector",
        "type normal",
        "type matrix",
        // Declarations.
        "array shader parameter with {}",
        "local array with {}",
        "open array function parameter",
        "array element assignment",
        "uniform shader parameter",
        "varying shader parameter",
        "uniform local",
        "varying local",
        "uniform function parameter",
        "varying function parameter",
        "output shader parameter",
        "output function parameter",
        "shader parameter without default",
        "extern",
        // Functions.
        "nested function",
        "void function",
        "function without return type",
        "return in function",
        "return in shader body",
        "overloading by argument types",
        "overloading by return type",
        "illuminance in a function",
        // Casts and constructors.
        "point constructor with space",
        "vector constructor with space",
        "normal constructor with space",
        "color constructor with space",
        "matrix cast with space",
        "point cast with space",
        "float typecast of a call",
        "color typecast of a call",
        "vector typecast of a call",
        "point typecast of a call",
        "matrix literal",
        "channel selection",
        "channel selection on a literal",
        // Lighting.
        "illuminance(P)",
        "illuminance(P, axis, angle)",
        "illuminance(category, P)",
        "illuminance(category, P, axis, angle)",
        "illuminance category exclusion",
        "illuminate(P)",
        "illuminate(P, axis, angle)",
        "solar()",
        "solar(axis, angle)",
        "gather with else",
        // Control flow and operators.
        "for",
        "for with a declaration",
        "while",
        "break",
        "break n",
        "continue",
        "continue n",
        "float condition",
        "?:",
        ".",
        "^",
        "&& ||",
        "+=",
        "-=",
        "*=",
        "/=",
        // Preprocessor and file format.
        "#include \"…\"",
        "#include <…>",
        "object-like #define",
        "function-like #define",
        "## pasting",
        "# stringising",
        "#if with defined()",
        "#ifndef guard",
        "#undef",
        "#error in a skipped group",
        "#line",
        "#pragma",
        "backslash continuation",
        "backslash continuation with CRLF",
        "CRLF line ends",
        "bare CR line ends",
        "adjacent string literals",
    ];
    let missing: Vec<&str> = wanted.iter().copied().filter(|w| !seen.features.contains(*w)).collect();
    assert!(missing.is_empty(), "the corpus no longer uses: {missing:?}");
    // Built-ins real shaders call (usage.md), each called somewhere.
    let builtins = "normalize faceforward ambient diffuse specular mix transform pow smoothstep abs max \
        texture clamp calculatenormal xcomp ycomp zcomp mod length noise sqrt vtransform floor min comp \
        reflect sin cos environment shadow exp acos Du Dv lightsource random radians atan cellnoise \
        fresnel distance step tan spline ntransform surface area filterstep log ctransform ceil \
        textureinfo printf setcomp setxcomp setycomp setzcomp rotate sign specularbrdf refract \
        displacement depth pnoise concat Deriv round asin ptlined format match scale phong degrees \
        inversesqrt translate determinant shadername rendererinfo arraylength atmosphere erf erfc trace \
        occlusion indirectdiffuse transmission rayinfo bake3d texture3d incident opposite attribute option \
        photonmap shadingnormal";
    let uncalled: Vec<&str> = builtins.split_whitespace().filter(|b| !seen.calls.contains(*b)).collect();
    assert!(uncalled.is_empty(), "no corpus shader calls {uncalled:?}");
}
