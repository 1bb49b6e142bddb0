//! The names a shader file defines and uses, read off the compiler's syntax
//! tree: each use of a variable with the declaration in scope there, each
//! call, each declaration, the user's functions (with the comment above
//! each), and the outline of shaders, parameters and functions.

use lsp_types::{CompletionItemKind, SymbolKind};
use sheen_diag::{FileId, SourceMap, Span};
use sheen_rsl::ast::{
    Block, Declarator, Expr, ExprKind, File, Formal, FunctionDef, Item, Stmt, StmtKind, TypeSpec,
};
use std::collections::HashMap;

/// A declared name: where, and how it reads (`varying normal Nf`).
#[derive(Clone, Debug)]
pub struct Declared {
    pub span: Span,
    pub describe: String,
}

/// A user function: its name's place, its signature and the comment above it.
#[derive(Clone, Debug)]
pub struct FunctionInfo {
    pub span: Span,
    pub describe: String,
    pub doc: Option<String>,
}

/// What sits at a place in the file.
#[derive(Debug)]
pub enum Occurrence<'a> {
    /// A variable read or written, with the declaration it refers to
    /// (`None` for a global variable or an undeclared name).
    Use { name: &'a str, declared: Option<&'a Declared> },
    /// A function called (the user's or a built-in).
    Call { name: &'a str },
    /// A name being declared.
    Declaration(&'a Declared),
}

/// A name to offer in completion.
pub struct Name {
    pub name: String,
    pub kind: CompletionItemKind,
    pub describe: String,
}

/// A document symbol: a shader or function, with its parameters below.
pub struct Outline {
    pub name: String,
    pub detail: String,
    pub kind: SymbolKind,
    pub span: Span,
    pub name_span: Span,
    pub children: Vec<Outline>,
}

enum Found {
    Use { name: String, declared: Option<usize> },
    Call { name: String },
    Declaration(usize),
}

#[derive(Default)]
pub struct Symbols {
    declarations: Vec<Declared>,
    found: Vec<(Span, Found)>,
    functions: HashMap<String, FunctionInfo>,
    names: Vec<Name>,
    outline: Vec<Outline>,
}

impl Symbols {
    pub fn of(ast: &File, map: &SourceMap) -> Symbols {
        let mut walk = Walk { symbols: Symbols::default(), scopes: vec![HashMap::new()], map };
        // Top-level functions are callable from anywhere in the file.
        for item in &ast.items {
            if let Item::Function(f) = item {
                walk.function_info(f);
            }
        }
        for item in &ast.items {
            walk.item(item);
        }
        walk.symbols
    }

    /// The innermost name at byte `offset` of `file` (a cursor just after a
    /// name is on it).
    pub fn at(&self, file: FileId, offset: usize) -> Option<Occurrence<'_>> {
        let (_, found) = self
            .found
            .iter()
            .filter(|(s, _)| s.file == file && (s.start as usize) <= offset && offset <= s.end as usize)
            .min_by_key(|(s, _)| s.end - s.start)?;
        Some(match found {
            Found::Use { name, declared } => {
                Occurrence::Use { name, declared: declared.map(|i| &self.declarations[i]) }
            }
            Found::Call { name } => Occurrence::Call { name },
            Found::Declaration(i) => Occurrence::Declaration(&self.declarations[*i]),
        })
    }

    pub fn function(&self, name: &str) -> Option<&FunctionInfo> {
        self.functions.get(name)
    }

    pub fn names(&self) -> &[Name] {
        &self.names
    }

    pub fn outline(&self) -> &[Outline] {
        &self.outline
    }
}

struct Walk<'m> {
    symbols: Symbols,
    /// Innermost last: name → index into `declarations`.
    scopes: Vec<HashMap<String, usize>>,
    map: &'m SourceMap,
}

fn type_text(ty: &TypeSpec) -> String {
    match ty.detail {
        Some(sheen_rsl::ast::Detail::Uniform) => format!("uniform {}", ty.ty.name()),
        Some(sheen_rsl::ast::Detail::Varying) => format!("varying {}", ty.ty.name()),
        None => ty.ty.name().to_string(),
    }
}

fn formal_text(f: &Formal) -> String {
    let array = if f.array.is_some() { "[]" } else { "" };
    format!("{}{} {}{array}", if f.output { "output " } else { "" }, type_text(&f.ty), f.name.name)
}

fn signature(f: &FunctionDef) -> String {
    let ret = f.ret.as_ref().map_or("void".to_string(), type_text);
    let params: Vec<String> = f.params.iter().map(formal_text).collect();
    format!("{ret} {}({})", f.name.name, params.join("; "))
}

impl Walk<'_> {
    fn declare(&mut self, name: &str, span: Span, describe: String, kind: CompletionItemKind) {
        let index = self.symbols.declarations.len();
        self.symbols.declarations.push(Declared { span, describe: describe.clone() });
        self.symbols.found.push((span, Found::Declaration(index)));
        self.symbols.names.push(Name { name: name.to_string(), kind, describe });
        self.scopes.last_mut().expect("a scope").insert(name.to_string(), index);
    }

    fn resolve(&self, name: &str) -> Option<usize> {
        self.scopes.iter().rev().find_map(|s| s.get(name).copied())
    }

    /// The comment just above `span` (its first line), if any.
    fn comment_above(&self, span: Span) -> Option<String> {
        let file = self.map.get(span.file)?;
        let before = file.text.get(..span.start as usize)?.trim_end();
        let comment = if let Some(body) = before.strip_suffix("*/") {
            let start = body.rfind("/*")?;
            body[start + 2..].trim().trim_start_matches('*').to_string()
        } else {
            let last = before.rsplit('\n').next()?.trim();
            last.strip_prefix("//")?.trim().to_string()
        };
        let first: Vec<&str> = comment
            .lines()
            .map(|l| l.trim().trim_start_matches('*').trim())
            .filter(|l| !l.is_empty())
            .collect();
        (!first.is_empty()).then(|| first.join(" "))
    }

    fn function_info(&mut self, f: &FunctionDef) {
        let info =
            FunctionInfo { span: f.name.span, describe: signature(f), doc: self.comment_above(f.span) };
        self.symbols.names.push(Name {
            name: f.name.name.clone(),
            kind: CompletionItemKind::FUNCTION,
            describe: info.describe.clone(),
        });
        self.symbols.functions.insert(f.name.name.clone(), info);
    }

    fn item(&mut self, item: &Item) {
        match item {
            Item::Shader(s) => {
                self.scopes.push(HashMap::new());
                let mut children = Vec::new();
                for p in &s.params {
                    children.push(Outline {
                        name: p.name.name.clone(),
                        detail: formal_text(p),
                        kind: SymbolKind::FIELD,
                        span: p.span,
                        name_span: p.name.span,
                        children: Vec::new(),
                    });
                    self.formal(p);
                }
                self.block(&s.body);
                self.scopes.pop();
                self.symbols.outline.push(Outline {
                    name: s.name.name.clone(),
                    detail: format!("{:?} shader", s.kind).to_lowercase(),
                    kind: SymbolKind::MODULE,
                    span: s.span,
                    name_span: s.name.span,
                    children,
                });
            }
            Item::Function(f) => {
                self.function_body(f);
                self.symbols.outline.push(Outline {
                    name: f.name.name.clone(),
                    detail: signature(f),
                    kind: SymbolKind::FUNCTION,
                    span: f.span,
                    name_span: f.name.span,
                    children: Vec::new(),
                });
            }
            Item::Class(c) => {
                self.scopes.push(HashMap::new());
                let mut children = Vec::new();
                for p in &c.params {
                    children.push(Outline {
                        name: p.name.name.clone(),
                        detail: formal_text(p),
                        kind: SymbolKind::FIELD,
                        span: p.span,
                        name_span: p.name.span,
                        children: Vec::new(),
                    });
                    self.formal(p);
                }
                for m in &c.members {
                    if let Some(i) = &m.decl.init {
                        self.init(i);
                    }
                    let detail = m.ty.ty.name().to_string();
                    self.declare(&m.decl.name.name, m.decl.name.span, detail, CompletionItemKind::VARIABLE);
                }
                for m in &c.methods {
                    self.function_info(&m.def);
                    children.push(Outline {
                        name: m.def.name.name.clone(),
                        detail: signature(&m.def),
                        kind: SymbolKind::METHOD,
                        span: m.def.span,
                        name_span: m.def.name.span,
                        children: Vec::new(),
                    });
                }
                for m in &c.methods {
                    self.function_body(&m.def);
                }
                self.scopes.pop();
                self.symbols.outline.push(Outline {
                    name: c.name.name.clone(),
                    detail: "shader class".to_string(),
                    kind: SymbolKind::CLASS,
                    span: c.span,
                    name_span: c.name.span,
                    children,
                });
            }
            Item::Error(_) => {}
        }
    }

    fn formal(&mut self, p: &Formal) {
        if let Some(i) = &p.default {
            self.init(i);
        }
        self.declare(&p.name.name, p.name.span, formal_text(p), CompletionItemKind::VARIABLE);
    }

    fn init(&mut self, i: &sheen_rsl::ast::Init) {
        match i {
            sheen_rsl::ast::Init::Expr(e) => self.expr(e),
            sheen_rsl::ast::Init::List(items, _) => items.iter().for_each(|e| self.expr(e)),
        }
    }

    fn function_body(&mut self, f: &FunctionDef) {
        self.symbols.found.push((f.name.span, Found::Call { name: f.name.name.clone() }));
        self.scopes.push(HashMap::new());
        for p in &f.params {
            self.formal(p);
        }
        self.block(&f.body);
        self.scopes.pop();
    }

    fn block(&mut self, b: &Block) {
        self.scopes.push(HashMap::new());
        for s in &b.stmts {
            self.stmt(s);
        }
        self.scopes.pop();
    }

    fn declarator(&mut self, ty: &TypeSpec, d: &Declarator) {
        if let Some(i) = &d.init {
            self.init(i);
        }
        let array = if d.array.is_some() { "[]" } else { "" };
        self.declare(
            &d.name.name,
            d.name.span,
            format!("{} {}{array}", type_text(ty), d.name.name),
            CompletionItemKind::VARIABLE,
        );
    }

    fn stmt(&mut self, s: &Stmt) {
        match &s.kind {
            StmtKind::VarDecl { ty, vars, .. } => vars.iter().for_each(|d| self.declarator(ty, d)),
            StmtKind::Function(f) => {
                self.function_info(f);
                self.function_body(f);
            }
            StmtKind::Expr(e) | StmtKind::Return(Some(e)) => self.expr(e),
            StmtKind::If { cond, then, otherwise } => {
                self.expr(cond);
                self.stmt(then);
                if let Some(o) = otherwise {
                    self.stmt(o);
                }
            }
            StmtKind::While { cond, body } => {
                self.expr(cond);
                self.stmt(body);
            }
            StmtKind::For { init, cond, step, body } => {
                self.scopes.push(HashMap::new());
                if let Some(i) = init {
                    self.stmt(i);
                }
                cond.iter().chain(step.iter()).for_each(|e| self.expr(e));
                self.stmt(body);
                self.scopes.pop();
            }
            StmtKind::Illuminance { args, body }
            | StmtKind::Illuminate { args, body }
            | StmtKind::Solar { args, body } => {
                args.iter().for_each(|e| self.expr(e));
                self.stmt(body);
            }
            StmtKind::Gather { args, body, otherwise } => {
                args.iter().for_each(|e| self.expr(e));
                self.stmt(body);
                if let Some(o) = otherwise {
                    self.stmt(o);
                }
            }
            StmtKind::Block(b) => self.block(b),
            StmtKind::Return(None)
            | StmtKind::Break { .. }
            | StmtKind::Continue { .. }
            | StmtKind::Empty
            | StmtKind::Error => {}
        }
    }

    fn expr(&mut self, e: &Expr) {
        match &e.kind {
            ExprKind::Ident(name) => {
                let declared = self.resolve(name);
                self.symbols.found.push((e.span, Found::Use { name: name.clone(), declared }));
            }
            ExprKind::Call { name, args } => {
                self.symbols.found.push((name.span, Found::Call { name: name.name.clone() }));
                args.iter().for_each(|a| self.expr(a));
            }
            ExprKind::Index { base, index } => {
                self.expr(base);
                self.expr(index);
            }
            ExprKind::Member { base, .. } => self.expr(base),
            ExprKind::MethodCall { base, args, .. } => {
                self.expr(base);
                args.iter().for_each(|a| self.expr(a));
            }
            ExprKind::Unary { operand, .. } | ExprKind::Cast { operand, .. } => self.expr(operand),
            ExprKind::Binary { lhs, rhs, .. } => {
                self.expr(lhs);
                self.expr(rhs);
            }
            ExprKind::Ternary { cond, then, otherwise } => {
                self.expr(cond);
                self.expr(then);
                self.expr(otherwise);
            }
            ExprKind::Assign { target, value, .. } => {
                self.expr(value);
                self.expr(target);
            }
            ExprKind::Tuple(items) => items.iter().for_each(|i| self.expr(i)),
            ExprKind::Number(_) | ExprKind::Str(_) | ExprKind::Error => {}
        }
    }
}
