//! Tokens to the syntax tree: recursive descent for items and statements,
//! precedence climbing for expressions (rsl.md §2.1).
//!
//! The parser never stops at a mistake. It reports it, leaves an `Error`
//! node and resynchronises at `;`, `}` or a keyword that starts a statement,
//! and it reports nothing more until it has moved past the place of the last
//! error, so one typo gives one message. It knows the typos people make when
//! they type in a listing: a forgotten `;` at the end of a line (the next
//! line is read as the next statement), a `(` where a block's `{` belongs,
//! and a line cut off after an operator. Nesting is limited to
//! [`MAX_DEPTH`] levels, so no input can overflow the stack.

use super::pp::Preprocessed;
use super::{spelling, sym, Expansion, Interner, Sym, Tok, Token, AFTER_ERROR};
use crate::ast::*;
use sheen_diag::{Diagnostic, Diagnostics, SourceMap, Span};

/// Deepest nesting of blocks, statements and expressions accepted.
pub(crate) const MAX_DEPTH: u32 = 256;
/// The most elements an array may have: a varying array is held for every
/// point of a grid, so much larger ones cannot be shaded.
pub(crate) const MAX_ARRAY: u32 = 1 << 16;

pub(crate) fn parse(map: &SourceMap, pp: &Preprocessed, diags: &mut Diagnostics) -> File {
    let mut p = Parser {
        map,
        toks: &pp.tokens,
        interner: &pp.interner,
        expansions: &pp.expansions,
        diags,
        pos: 0,
        last_error: None,
        last_error_expansion: 0,
        silent: false,
        depth: 0,
        structs: Vec::new(),
        struct_names: std::collections::HashMap::new(),
        pending: Vec::new(),
        split: None,
        stmt_end: None,
        broken_lines: Vec::new(),
    };
    p.file()
}

struct Parser<'a> {
    map: &'a SourceMap,
    toks: &'a [Token],
    interner: &'a Interner,
    expansions: &'a [Expansion],
    diags: &'a mut Diagnostics,
    pos: usize,
    /// The position at the last reported error: nothing more is reported
    /// until the parser has moved past it.
    last_error: Option<usize>,
    /// The macro expansion the last error was in (0: none).
    last_error_expansion: u32,
    /// Set by an error after which nothing sensible can follow (too deep,
    /// RSL 2.0): the rest of the file is skipped without messages.
    silent: bool,
    depth: u32,
    /// Statements to place after the current one (the next line of a
    /// statement that was cut off).
    pending: Vec<Stmt>,
    /// Set by an assignment expression that turned out to be the start of
    /// the next line: the assignment to make a statement of, and the token
    /// index where the current statement really ends.
    split: Option<(Expr, usize)>,
    /// The last token of the statement being finished, when it is not the
    /// last token read (see `split`).
    stmt_end: Option<usize>,
    /// Binary operators whose right operand starts on a later line: the
    /// operand's span and the operator's token index.
    broken_lines: Vec<(Span, usize)>,
    /// The `struct` definitions read so far (RSL 2.0), and their indices by
    /// name: a struct's name is a type from its definition on.
    structs: Vec<StructDef>,
    struct_names: std::collections::HashMap<String, u32>,
}

fn base_type(k: Tok) -> Option<BaseType> {
    Some(match k {
        Tok::Float => BaseType::Float,
        Tok::String => BaseType::String,
        Tok::Color => BaseType::Color,
        Tok::Point => BaseType::Point,
        Tok::Vector => BaseType::Vector,
        Tok::Normal => BaseType::Normal,
        Tok::Matrix => BaseType::Matrix,
        Tok::Void => BaseType::Void,
        _ => return None,
    })
}

fn shader_kind(s: Sym) -> Option<ShaderKind> {
    Some(match s {
        sym::SURFACE => ShaderKind::Surface,
        sym::DISPLACEMENT => ShaderKind::Displacement,
        sym::LIGHT => ShaderKind::Light,
        sym::VOLUME | sym::ATMOSPHERE => ShaderKind::Volume,
        sym::IMAGER => ShaderKind::Imager,
        sym::TRANSFORMATION => ShaderKind::Transformation,
        _ => return None,
    })
}

fn binary_op(k: Tok) -> Option<(BinaryOp, u8)> {
    Some(match k {
        Tok::OrOr => (BinaryOp::Or, 1),
        Tok::AndAnd => (BinaryOp::And, 2),
        Tok::EqEq => (BinaryOp::Eq, 3),
        Tok::NotEq => (BinaryOp::Ne, 3),
        Tok::Lt => (BinaryOp::Lt, 4),
        Tok::Le => (BinaryOp::Le, 4),
        Tok::Gt => (BinaryOp::Gt, 4),
        Tok::Ge => (BinaryOp::Ge, 4),
        Tok::Plus => (BinaryOp::Add, 5),
        Tok::Minus => (BinaryOp::Sub, 5),
        Tok::Caret => (BinaryOp::Cross, 6),
        Tok::Star => (BinaryOp::Mul, 7),
        Tok::Slash => (BinaryOp::Div, 7),
        Tok::Dot => (BinaryOp::Dot, 8),
        _ => return None,
    })
}

fn assign_op(k: Tok) -> Option<AssignOp> {
    Some(match k {
        Tok::Assign => AssignOp::Assign,
        Tok::PlusEq => AssignOp::Add,
        Tok::MinusEq => AssignOp::Sub,
        Tok::StarEq => AssignOp::Mul,
        Tok::SlashEq => AssignOp::Div,
        _ => return None,
    })
}

fn assign_symbol(op: AssignOp) -> &'static str {
    match op {
        AssignOp::Assign => "=",
        AssignOp::Add => "+=",
        AssignOp::Sub => "-=",
        AssignOp::Mul => "*=",
        AssignOp::Div => "/=",
    }
}

/// Keywords that can only start a statement (where resynchronising stops).
fn starts_statement(k: Tok) -> bool {
    matches!(
        k,
        Tok::If
            | Tok::For
            | Tok::While
            | Tok::Return
            | Tok::Break
            | Tok::Continue
            | Tok::Illuminance
            | Tok::Illuminate
            | Tok::Solar
            | Tok::Gather
            | Tok::Extern
            | Tok::Uniform
            | Tok::Varying
    ) || k.is_type()
}

fn is_lvalue(e: &Expr) -> bool {
    match &e.kind {
        ExprKind::Ident(_) | ExprKind::Member { .. } => true,
        ExprKind::Index { base, .. } => matches!(base.kind, ExprKind::Ident(_) | ExprKind::Member { .. }),
        _ => false,
    }
}

fn error_expr(span: Span) -> Expr {
    Expr { kind: ExprKind::Error, span }
}

/// Takes the right operand of the binary node `depth` steps down the right
/// spine of `e`, leaves an `Error` in its place (spanning `hole`) and
/// shortens the spans above it.
fn cut_rhs(e: &mut Expr, depth: usize, hole: Span) -> Option<Expr> {
    let ExprKind::Binary { lhs, rhs, .. } = &mut e.kind else { return None };
    let taken = if depth == 0 {
        Some(std::mem::replace(&mut **rhs, error_expr(hole)))
    } else {
        cut_rhs(rhs, depth - 1, hole)
    };
    e.span = lhs.span.to(rhs.span);
    taken
}

impl Parser<'_> {
    // ---- tokens ------------------------------------------------------------

    fn tok(&self) -> &Token {
        &self.toks[self.pos]
    }

    fn kind(&self) -> Tok {
        self.toks[self.pos].kind
    }

    fn nth(&self, n: usize) -> &Token {
        &self.toks[(self.pos + n).min(self.toks.len() - 1)]
    }

    fn bump(&mut self) -> Token {
        let t = self.toks[self.pos];
        if t.kind != Tok::Eof {
            self.pos += 1;
        }
        t
    }

    fn eat(&mut self, k: Tok) -> bool {
        if self.kind() == k {
            self.bump();
            true
        } else {
            false
        }
    }

    fn eof(&self) -> usize {
        self.toks.len() - 1
    }

    /// The span from token `start` through the last token read.
    fn span_from(&self, start: usize) -> Span {
        let last = self.pos.saturating_sub(1).max(start);
        self.toks[start].span.to(self.toks[last].span)
    }

    /// An empty span just after the last token read: where a missing `;`
    /// or `)` belongs.
    fn after_prev(&self) -> Span {
        if self.pos == 0 {
            return self.tok().span;
        }
        self.after_prev_of(self.pos)
    }

    /// An empty span just after token `i - 1`.
    fn after_prev_of(&self, i: usize) -> Span {
        let s = self.toks[i.saturating_sub(1)].span;
        Span { start: s.end, ..s }
    }

    fn text(&self, t: &Token) -> &str {
        spelling(self.interner, t)
    }

    fn name(&self, t: &Token) -> String {
        self.interner.get(t.sym).to_string()
    }

    fn describe(&self, t: &Token) -> String {
        match t.kind {
            Tok::Eof => "the end of the file".into(),
            Tok::Str => "a string".into(),
            _ => format!("`{}`", self.text(t)),
        }
    }

    fn describe_here(&self) -> String {
        self.describe(self.tok())
    }

    // ---- diagnostics ---------------------------------------------------------

    /// Reports `d` unless the parser has not moved since the last error.
    /// `about` is the token the message is about (for the macro note).
    fn report(&mut self, about: usize, mut d: Diagnostic) {
        let t = self.tok();
        let just_reported = t.kind == Tok::Error || t.flags & AFTER_ERROR != 0;
        let e = self.toks[about.min(self.eof())].expansion;
        // One message per macro call: its tokens all point at the call.
        let same_call = e != 0 && e == self.last_error_expansion;
        if self.silent || just_reported || same_call || self.last_error.is_some_and(|p| self.pos <= p) {
            return;
        }
        self.last_error = Some(self.pos);
        self.last_error_expansion = e;
        if let Some(note) = self.macro_note(e, "this code comes from") {
            d = d.with_note(note);
        }
        self.diags.push(d);
    }

    /// "`lead` the macro `NAME` (defined at …)" for expansion `e` (0: none).
    fn macro_note(&self, e: u32, lead: &str) -> Option<String> {
        let x = e.checked_sub(1).and_then(|i| self.expansions.get(i as usize))?;
        let name = self.interner.get(x.name);
        Some(match x.def {
            Some(def) => format!("{lead} the macro `{name}` (defined at {})", self.map.location(def)),
            None => format!("{lead} the predefined macro `{name}`"),
        })
    }

    /// An error about the current token.
    fn error_here(&mut self, message: String) {
        let d = Diagnostic::error(message).at(self.tok().span);
        self.report(self.pos, d);
    }

    /// Stops parsing: reports once and skips to the end of the file.
    fn abandon(&mut self, d: Diagnostic) {
        self.report(self.pos, d);
        self.silent = true;
        self.pos = self.eof();
    }

    /// Counts one more level of nesting; false (after reporting) when there
    /// are too many.
    fn enter(&mut self) -> bool {
        if self.depth >= MAX_DEPTH {
            self.too_deep();
            return false;
        }
        self.depth += 1;
        true
    }

    fn too_deep(&mut self) {
        let d = Diagnostic::error(format!(
            "this is nested too deeply: more than {MAX_DEPTH} levels of blocks, parentheses or operators"
        ))
        .at(self.tok().span);
        self.abandon(d);
    }

    /// Expects `;` at the end of a statement. When the next token is on a
    /// later line (or closes the block) the `;` was forgotten: report just
    /// after the statement and read on. Otherwise skip to a sensible place;
    /// false when the rest of the statement was skipped.
    fn expect_semi(&mut self) -> bool {
        if self.eat(Tok::Semi) {
            return true;
        }
        let t = *self.tok();
        if t.line_start() || matches!(t.kind, Tok::RBrace | Tok::Eof) {
            let d = Diagnostic::error("expected `;` at the end of this statement").at(self.after_prev());
            self.report(self.pos.saturating_sub(1), d);
            return true;
        } else if matches!(t.kind, Tok::RParen | Tok::RBracket) {
            let (c, o) = if t.kind == Tok::RParen { (")", "(") } else { ("]", "[") };
            let d = Diagnostic::error(format!("this `{c}` has no matching `{o}`")).at(t.span);
            self.report(self.pos, d);
        } else {
            let mut d = Diagnostic::error(format!("expected `;` before {}", self.describe(&t))).at(t.span);
            // When what came before is a macro's expansion (`float sqr (float
            // x) {` with `sqr` a macro), say so.
            let prev = self.toks[self.pos.saturating_sub(1)].expansion;
            if t.expansion == 0 && self.pos > 0 {
                if let Some(note) = self.macro_note(prev, "the code before it comes from") {
                    d = d.with_note(note);
                }
            }
            self.report(self.pos, d);
        }
        self.sync_statement();
        false
    }

    /// Skips to the end of the broken statement: past a `;`, or up to a `}`
    /// or a statement keyword that starts a line.
    fn sync_statement(&mut self) {
        let mut depth = 0usize;
        loop {
            let t = *self.tok();
            match t.kind {
                Tok::Eof => return,
                Tok::Semi if depth == 0 => {
                    self.bump();
                    return;
                }
                Tok::LBrace => depth += 1,
                Tok::RBrace if depth == 0 => return,
                Tok::RBrace => {
                    depth -= 1;
                    if depth == 0 {
                        self.bump();
                        return;
                    }
                }
                k if depth == 0 && t.line_start() && starts_statement(k) => return,
                _ => {}
            }
            self.bump();
        }
    }

    /// Skips to the `)` that closes an already-open `(` (and reads it), or
    /// stops before a `;`, `{` or `}` outside parentheses.
    fn skip_to_rparen(&mut self) {
        let mut depth = 0usize;
        loop {
            match self.kind() {
                Tok::Eof | Tok::Semi | Tok::LBrace | Tok::RBrace if depth == 0 => return,
                Tok::Eof => return,
                Tok::LParen => depth += 1,
                Tok::RParen if depth == 0 => {
                    self.bump();
                    return;
                }
                Tok::RParen => depth -= 1,
                _ => {}
            }
            self.bump();
        }
    }

    /// Reads the `)`, `]` or `}` that closes the opener at token `open`;
    /// `after` says what came before it, for the message. False when
    /// tokens had to be skipped to get there (the list inside is broken).
    fn close(&mut self, open: usize, closer: Tok, after: &str) -> bool {
        if self.eat(closer) {
            return true;
        }
        let o = self.toks[open];
        let (os, cs) = (o.kind.spelling(), closer.spelling());
        let t = *self.tok();
        if t.kind == Tok::Eof {
            let d = Diagnostic::error(format!("this `{os}` is never closed"))
                .at_labelled(o.span, format!("the file ends before its `{cs}`"));
            self.report(open, d);
        } else if t.line_start() || matches!(t.kind, Tok::Semi | Tok::LBrace | Tok::RBrace) {
            let d = Diagnostic::error(format!(
                "this `{os}` is not closed: expected `{cs}` before {}",
                self.describe(&t)
            ))
            .at_labelled(self.after_prev(), format!("`{cs}` expected here"))
            .with_secondary(o.span, format!("this `{os}`"));
            self.report(open, d);
        } else {
            let d = Diagnostic::error(format!("expected `{cs}` {after}, found {}", self.describe(&t)))
                .at(t.span)
                .with_secondary(o.span, format!("the `{os}` to close"));
            self.report(self.pos, d);
            if closer == Tok::RParen {
                self.skip_to_rparen();
            }
            return false;
        }
        true
    }

    // ---- items ---------------------------------------------------------------

    fn file(&mut self) -> File {
        let mut items = Vec::new();
        while self.kind() != Tok::Eof {
            let before = self.pos;
            let errors = self.diags.error_count();
            if let Some(item) = self.item() {
                items.push(item);
            }
            if self.pos == before {
                self.bump();
            }
            // An error at file scope leaves the parser among statements that
            // lost their definition (a `{` missing, one `}` too many): what
            // follows up to the next line that starts a definition is part
            // of the same mistake, and is skipped without more messages.
            if self.diags.error_count() > errors {
                while self.kind() != Tok::Eof && !(self.tok().line_start() && self.definition_at(self.pos)) {
                    self.bump();
                }
            }
        }
        File { items, structs: std::mem::take(&mut self.structs) }
    }

    fn item(&mut self) -> Option<Item> {
        let start = self.pos;
        let t = *self.tok();
        match t.kind {
            Tok::Semi => {
                self.bump();
                None
            }
            Tok::RBrace => {
                let d = Diagnostic::error("unexpected `}`: there is no open `{` for it to close").at(t.span);
                self.report(self.pos, d);
                self.bump();
                None
            }
            Tok::Ident if t.sym == sym::STRUCT && self.nth(1).kind == Tok::Ident => {
                self.struct_def();
                None
            }
            Tok::Ident if t.sym == sym::CLASS && self.nth(1).kind == Tok::Ident => Some(self.class_def()),
            Tok::Ident if self.nth(1).kind == Tok::Ident && shader_kind(t.sym).is_some() => {
                Some(self.shader())
            }
            Tok::Ident if self.nth(1).kind == Tok::LParen && shader_kind(t.sym).is_some() => {
                let d = Diagnostic::error(format!("this `{}` shader has no name", self.text(&t)))
                    .at_labelled(self.after_prev_of(self.pos + 1), "the shader's name goes here");
                self.report(self.pos, d);
                self.bump();
                self.formals("the shader");
                if self.kind() == Tok::LBrace {
                    self.block();
                }
                Some(Item::Error(self.span_from(start)))
            }
            Tok::Ident if self.nth(1).kind == Tok::LParen => Some(match self.function(start, None) {
                Some(f) => Item::Function(f),
                None => Item::Error(self.span_from(start)),
            }),
            k if k.is_type()
                || matches!(k, Tok::Uniform | Tok::Varying | Tok::Extern | Tok::Output)
                || self.named_type_at(self.pos).is_some() =>
            {
                let ty = self.qualified_type_at_file_scope()?;
                if self.kind() == Tok::Ident && self.nth(1).kind == Tok::LParen {
                    return Some(match self.function(start, Some(ty)) {
                        Some(f) => Item::Function(f),
                        None => Item::Error(self.span_from(start)),
                    });
                }
                let mut d = Diagnostic::error("variables cannot be declared outside a shader or function")
                    .at(self.toks[start].span.to(self.tok().span));
                // Statements left over from a definition that a stray `}`
                // ended early: one error, and the rest of them up to their
                // own `}` are skipped.
                let close = start.checked_sub(1).map(|i| self.toks[i]).filter(|p| p.kind == Tok::RBrace);
                match close.filter(|_| self.leftovers_ahead()) {
                    Some(close) => {
                        d = d.with_secondary(
                            close.span,
                            "this `}` ends the definition above: is it one too many?",
                        );
                        self.report(start, d);
                        self.skip_item();
                    }
                    None => {
                        self.report(start, d);
                        self.sync_statement();
                    }
                }
                Some(Item::Error(self.span_from(start)))
            }
            _ => {
                let mut d = Diagnostic::error(format!(
                    "expected a shader or function definition, found {}",
                    self.describe(&t)
                ))
                .at(t.span);
                if let Some(close) =
                    start.checked_sub(1).map(|i| self.toks[i]).filter(|p| p.kind == Tok::RBrace)
                {
                    d = d.with_secondary(
                        close.span,
                        "this `}` ends the definition above: is it one too many?",
                    );
                }
                self.report(start, d);
                self.skip_item();
                Some(Item::Error(self.span_from(start)))
            }
        }
    }

    /// `[extern|output] [uniform|varying] type` before a file-scope name.
    fn qualified_type_at_file_scope(&mut self) -> Option<TypeSpec> {
        while matches!(self.kind(), Tok::Extern | Tok::Output) {
            self.bump();
        }
        let ty = self.type_spec();
        if ty.is_none() {
            self.error_here(format!("expected a type such as `float`, found {}", self.describe_here()));
            self.skip_item();
        }
        ty
    }

    /// Whether the tokens from here are statements left over from a
    /// definition: a `}` with no `{` comes before the next line that starts
    /// a definition.
    fn leftovers_ahead(&self) -> bool {
        let mut depth = 0usize;
        for (i, t) in self.toks[self.pos..].iter().enumerate() {
            match t.kind {
                Tok::Eof => return false,
                Tok::LBrace => depth += 1,
                Tok::RBrace if depth == 0 => return true,
                Tok::RBrace => depth -= 1,
                _ if i > 0 && depth == 0 && t.line_start() && self.definition_at(self.pos + i) => {
                    return false
                }
                _ => {}
            }
        }
        false
    }

    /// Whether the token at `i` starts a line that defines a shader or a
    /// function: `surface name`, `type name (`, `name (`.
    fn definition_at(&self, i: usize) -> bool {
        let (t, next) = (self.toks[i], self.toks.get(i + 1).map_or(Tok::Eof, |n| n.kind));
        let third = self.toks.get(i + 2).map_or(Tok::Eof, |n| n.kind);
        (t.kind == Tok::Ident && shader_kind(t.sym).is_some() && next == Tok::Ident)
            || (t.kind.is_type() && next == Tok::Ident && third == Tok::LParen)
            || (t.kind == Tok::Ident && next == Tok::LParen)
    }

    /// After a stray token at file scope: skip to what looks like the start
    /// of the next definition (statements left over from a definition that
    /// ended early go too, up to their closing `}`).
    fn skip_item(&mut self) {
        let mut depth = 0usize;
        loop {
            let t = *self.tok();
            match t.kind {
                Tok::Eof => return,
                Tok::LBrace => depth += 1,
                Tok::RBrace if depth <= 1 => {
                    self.bump();
                    return;
                }
                Tok::RBrace => depth -= 1,
                _ if depth == 0 && t.line_start() && self.definition_at(self.pos) => return,
                _ => {}
            }
            self.bump();
        }
    }

    /// `surface name (`: the start of a shader definition.
    fn starts_shader(&self) -> bool {
        shader_kind(self.tok().sym).is_some()
            && self.nth(1).kind == Tok::Ident
            && self.nth(2).kind == Tok::LParen
    }

    /// The RSL 2.0 type a name at token `i` spells, if any: a struct
    /// defined above, or `shader` (a handle) before a name.
    fn named_type_at(&self, i: usize) -> Option<BaseType> {
        let t = self.toks.get(i)?;
        if t.kind != Tok::Ident {
            return None;
        }
        let name = self.text(t);
        if let Some(&id) = self.struct_names.get(name) {
            return Some(BaseType::Struct(id));
        }
        let next = self.toks.get(i + 1).map_or(Tok::Eof, |n| n.kind);
        (name == "shader" && next == Tok::Ident).then_some(BaseType::Shader)
    }

    /// A value type or an RSL 2.0 named type at token `i`.
    fn type_at(&self, i: usize) -> Option<BaseType> {
        base_type(self.toks.get(i)?.kind).or_else(|| self.named_type_at(i))
    }

    /// `struct name { members }` (the trailing `;` is optional): registered
    /// as a type from here on.
    fn struct_def(&mut self) {
        let start = self.pos;
        self.bump();
        let name_tok = self.bump();
        let name = Ident { name: self.name(&name_tok), span: name_tok.span };
        let mut members = Vec::new();
        if self.kind() == Tok::LBrace {
            let open = self.pos;
            self.bump();
            self.members(open, &name.name, &mut members, None);
        } else {
            self.error_here(format!(
                "expected `{{` and the members of the struct `{}`, found {}",
                name.name,
                self.describe_here()
            ));
        }
        self.eat(Tok::Semi);
        if self.struct_names.contains_key(&name.name) {
            // PRMan ignores an identical second definition (a header
            // included twice); a different one is a mistake.
            let id = self.struct_names[&name.name] as usize;
            let same = self.structs[id].members.len() == members.len()
                && self.structs[id].members.iter().zip(&members).all(|(a, b)| a.decl.name == b.decl.name);
            if !same {
                let d =
                    Diagnostic::error(format!("the struct `{}` is already defined differently", name.name))
                        .at(name.span)
                        .with_secondary(self.structs[id].name.span, "first defined here");
                self.report(start + 1, d);
            }
            return;
        }
        let id = self.structs.len() as u32;
        self.struct_names.insert(name.name.clone(), id);
        self.structs.push(StructDef { name, members, span: self.span_from(start) });
    }

    /// `class name(params) { members and methods }`.
    fn class_def(&mut self) -> Item {
        let start = self.pos;
        self.bump();
        let name_tok = self.bump();
        let name = Ident { name: self.name(&name_tok), span: name_tok.span };
        let params = if self.kind() == Tok::LParen { self.formals(&name.name) } else { Vec::new() };
        let mut members = Vec::new();
        let mut methods = Vec::new();
        if self.kind() != Tok::LBrace {
            self.error_here(format!(
                "expected `{{` to start the body of the class `{}`, found {}",
                name.name,
                self.describe_here()
            ));
            self.skip_item();
            return Item::Error(self.span_from(start));
        }
        let open = self.pos;
        self.bump();
        self.members(open, &name.name, &mut members, Some(&mut methods));
        self.eat(Tok::Semi);
        Item::Class(ClassDef { name, params, members, methods, span: self.span_from(start) })
    }

    /// The members of a struct, or the members and methods of a class,
    /// up to the `}` closing the `{` at `open`.
    fn members(
        &mut self,
        open: usize,
        owner: &str,
        out: &mut Vec<Member>,
        mut methods: Option<&mut Vec<Method>>,
    ) {
        loop {
            let start = self.pos;
            let before = self.pos;
            match self.kind() {
                Tok::RBrace => {
                    self.bump();
                    return;
                }
                Tok::Eof => {
                    let o = self.toks[open];
                    let d = Diagnostic::error(format!("the `{{` of `{owner}` is never closed"))
                        .at_labelled(o.span, "the file ends before its `}`");
                    self.report(open, d);
                    return;
                }
                Tok::Semi => {
                    self.bump();
                    continue;
                }
                _ => {}
            }
            if self.tok().sym == sym::STRUCT && self.nth(1).kind == Tok::Ident {
                self.struct_def();
                continue;
            }
            // `public`, `private` and 3Delight's `constant` qualifiers.
            let mut public = false;
            while self.kind() == Tok::Ident
                && matches!(self.text(self.tok()), "public" | "private" | "constant")
            {
                public |= self.text(self.tok()) == "public";
                self.bump();
            }
            let ty = self.type_spec();
            match ty {
                Some(ty) if self.kind() == Tok::Ident && self.nth(1).kind == Tok::LParen => {
                    let Some(list) = methods.as_deref_mut() else {
                        self.error_here(format!(
                            "a struct holds member variables only; `{}` looks like a method",
                            self.text(self.tok())
                        ));
                        self.skip_item();
                        continue;
                    };
                    let ret = (ty.ty != BaseType::Void).then_some(ty);
                    if let Some(def) = self.function(start, ret) {
                        list.push(Method { public, def });
                    }
                }
                Some(ty) => {
                    let what = format!("a name for the `{}` member", ty.ty.name());
                    loop {
                        let Some(decl) = self.declarator(&what, false) else {
                            self.sync_statement();
                            break;
                        };
                        out.push(Member { public, ty: ty.clone(), decl });
                        if !self.eat(Tok::Comma) {
                            self.expect_semi();
                            break;
                        }
                    }
                }
                None => {
                    self.error_here(format!(
                        "expected a member or method of `{owner}` (a type such as `float`), found {}",
                        self.describe_here()
                    ));
                    self.sync_statement();
                }
            }
            if self.pos == before {
                self.bump();
            }
        }
    }

    fn shader(&mut self) -> Item {
        let start = self.pos;
        let kw = self.bump();
        let kind = shader_kind(kw.sym).unwrap_or(ShaderKind::Surface);
        let name_tok = self.bump();
        let name = Ident { name: self.name(&name_tok), span: name_tok.span };
        let params = if self.kind() == Tok::LParen {
            self.formals(&name.name)
        } else {
            self.error_here(format!(
                "expected `(` and the parameters of the shader `{}`, found {}",
                name.name,
                self.describe_here()
            ));
            Vec::new()
        };
        match self.body(&name.name) {
            Some(body) => Item::Shader(ShaderDef { kind, name, params, body, span: self.span_from(start) }),
            None => Item::Error(self.span_from(start)),
        }
    }

    /// `[type] name(formals) { … }`, at `name` (the type already read).
    fn function(&mut self, start: usize, ret: Option<TypeSpec>) -> Option<FunctionDef> {
        let name_tok = self.bump();
        let name = Ident { name: self.name(&name_tok), span: name_tok.span };
        let params = self.formals(&name.name);
        let body = self.body(&name.name)?;
        Some(FunctionDef { ret, name, params, body, span: self.span_from(start) })
    }

    /// The `{ … }` body of the shader or function `name`.
    fn body(&mut self, name: &str) -> Option<Block> {
        if self.kind() == Tok::LBrace {
            return Some(self.block());
        }
        self.error_here(format!(
            "expected `{{` to start the body of `{name}`, found {}",
            self.describe_here()
        ));
        self.skip_item();
        None
    }

    /// `( group ; group … )` — each group `[output] [uniform|varying] type
    /// name [= default], name …`.
    fn formals(&mut self, owner: &str) -> Vec<Formal> {
        let open = self.pos;
        self.bump();
        let mut out = Vec::new();
        loop {
            match self.kind() {
                Tok::RParen => {
                    self.bump();
                    return out;
                }
                Tok::Eof | Tok::LBrace => {
                    self.close(open, Tok::RParen, "after the parameters");
                    return out;
                }
                // An empty group, as a macro that ends in `;` leaves
                // before the `;` written after it: PRMan reads past it.
                Tok::Semi => {
                    self.bump();
                    continue;
                }
                _ => {}
            }
            if !self.formal_group(&mut out) {
                // Skip the broken group.
                while !matches!(self.kind(), Tok::Semi | Tok::RParen | Tok::LBrace | Tok::Eof) {
                    self.bump();
                }
                self.eat(Tok::Semi);
                continue;
            }
            if self.toks[self.pos - 1].kind == Tok::Comma {
                continue; // `, type …` started the next group
            }
            match self.kind() {
                Tok::Semi => {
                    self.bump();
                }
                Tok::RParen | Tok::Eof | Tok::LBrace => {}
                k if k.is_type() || matches!(k, Tok::Output | Tok::Uniform | Tok::Varying) => {
                    let d = Diagnostic::error("expected `;` between these parameters").at(self.after_prev());
                    self.report(self.pos.saturating_sub(1), d);
                }
                _ => {
                    self.error_here(format!(
                        "expected `;`, `,` or `)` in the parameters of `{owner}`, found {}",
                        self.describe_here()
                    ));
                    while !matches!(self.kind(), Tok::Semi | Tok::RParen | Tok::LBrace | Tok::Eof) {
                        self.bump();
                    }
                    self.eat(Tok::Semi);
                }
            }
        }
    }

    /// One formal group; false (after reporting) when it is broken.
    fn formal_group(&mut self, out: &mut Vec<Formal>) -> bool {
        let mut output = false;
        let mut detail = None;
        let ty_start = loop {
            match self.kind() {
                Tok::Output => output = true,
                Tok::Uniform => detail = Some(Detail::Uniform),
                Tok::Varying => detail = Some(Detail::Varying),
                _ => break self.pos,
            }
            self.bump();
        };
        let detail_start = if detail.is_some() { ty_start - 1 } else { ty_start };
        let ty = match self.type_at(self.pos) {
            Some(ty) => {
                self.bump();
                let spec = TypeSpec { detail, ty, span: self.span_from(detail_start) };
                // `float float Kd`: a word too many before the name; one
                // error, and the parameter is read without it.
                if (self.kind().is_type() || matches!(self.kind(), Tok::Uniform | Tok::Varying))
                    && self.nth(1).kind == Tok::Ident
                {
                    let t = *self.tok();
                    let d = Diagnostic::error(format!(
                        "`{}` is one word too many here: expected the name of the `{}` parameter",
                        self.text(&t),
                        ty.name()
                    ))
                    .at(t.span);
                    self.report(self.pos, d);
                    self.bump();
                }
                spec
            }
            // `colr Kd = 1`: a misspelt type. `Kd = 1`: none at all. Either
            // way the parameter is declared (with the error type), so its
            // uses are not reported again.
            None if self.kind() == Tok::Ident && self.nth(1).kind == Tok::Ident => {
                let span = self.misspelt_type();
                TypeSpec { detail, ty: BaseType::Error, span }
            }
            None if self.kind() == Tok::Ident
                && matches!(
                    self.nth(1).kind,
                    Tok::Assign | Tok::Semi | Tok::Comma | Tok::RParen | Tok::LBracket
                ) =>
            {
                let t = *self.tok();
                let name = self.text(&t).to_string();
                // A string default says which type was meant.
                let guess = if self.nth(2).kind == Tok::Str { "string" } else { "float" };
                let d = Diagnostic::error(format!("the parameter `{name}` has no type"))
                    .at(t.span)
                    .with_note(format!("write its type first, as in `{guess} {name}`"));
                self.report(self.pos, d);
                TypeSpec { detail, ty: BaseType::Error, span: t.span }
            }
            None => {
                self.error_here(format!(
                    "expected a parameter type such as `float` or `color`, found {}",
                    self.describe_here()
                ));
                // A stray token before a type (`( (float Kd`): read on from
                // the type, so that the parameters after it still exist.
                let next = self.nth(1).kind;
                if next.is_type() || matches!(next, Tok::Output | Tok::Uniform | Tok::Varying) {
                    self.bump();
                    return self.formal_group(out);
                }
                return false;
            }
        };
        loop {
            let Some(d) = self.declarator("a parameter name", false) else { return false };
            out.push(Formal {
                output,
                ty: ty.clone(),
                name: d.name,
                array: d.array,
                default: d.init,
                span: d.span,
            });
            if self.kind() != Tok::Comma {
                return true;
            }
            let next = self.nth(1).kind;
            if next.is_type() || matches!(next, Tok::Output | Tok::Uniform | Tok::Varying) {
                // PRMan's `float a = 1, color c = 0`: a new group.
                self.bump();
                return true;
            }
            self.bump();
        }
    }

    /// `name [ [n] | [] ] [= init]`; `what` names the expected name.
    fn declarator(&mut self, what: &str, allow_split: bool) -> Option<Declarator> {
        let start = self.pos;
        let t = *self.tok();
        if t.kind != Tok::Ident {
            self.error_here(format!("expected {what}, found {}", self.describe(&t)));
            return None;
        }
        self.bump();
        let name = Ident { name: self.name(&t), span: t.span };
        let mut array = None;
        if self.kind() == Tok::LBracket {
            let open = self.pos;
            self.bump();
            if self.kind() == Tok::RBracket {
                self.bump();
                array = Some(ArraySize::Open(self.span_from(open)));
            } else {
                let n = self.array_size();
                self.close(open, Tok::RBracket, "after the array size");
                let span = self.span_from(open);
                array = Some(match n {
                    Ok(n) => ArraySize::Fixed(n, span),
                    Err(Some(e)) => ArraySize::Expr(Box::new(e), span),
                    Err(None) => ArraySize::Bad(span),
                });
            }
        }
        let init = if self.eat(Tok::Assign) {
            // `x = = 1`: one `=` too many; one error, read without it.
            if self.kind() == Tok::Assign {
                self.error_here("one `=` too many".into());
                self.bump();
            }
            Some(self.init(allow_split))
        } else {
            None
        };
        Some(Declarator { name, array, init, span: self.span_from(start) })
    }

    /// The size in `name[size]`: a whole number, or a constant expression
    /// of numbers such as `(1+1+1)` or `2*4` (what a macro often expands
    /// to), folded here.
    /// `Err(Some(size))` for a size that is an expression of names (a
    /// resizable array's length, RSL 2.0: sema decides where that is
    /// allowed), `Err(None)` for one already reported.
    fn array_size(&mut self) -> Result<u32, Option<Expr>> {
        let t = *self.tok();
        let start = self.pos;
        let e = self.expr();
        let value = constant_number(&e);
        if let Some(n) = value.filter(|n| *n >= 1.0 && n.fract() == 0.0 && *n <= MAX_ARRAY as f64) {
            return Ok(n as u32);
        }
        if value.is_none()
            && !matches!(e.kind, ExprKind::Error | ExprKind::Str(_))
            && self.kind() == Tok::RBracket
        {
            return Err(Some(e));
        }
        if let Some(n) = value.filter(|n| *n > MAX_ARRAY as f64) {
            let d = Diagnostic::error(format!(
                "an array of {n} elements is larger than the {MAX_ARRAY} an RSL array may hold"
            ))
            .at(e.span);
            self.report(start, d);
        } else if !matches!(e.kind, ExprKind::Error) {
            let what = match value {
                Some(n) => format!("`{n}`"),
                _ => self.describe(&t),
            };
            let d = Diagnostic::error(format!(
                "the size of an array must be a whole number such as `3`, not {what}"
            ))
            .at(e.span);
            self.report(start, d);
        }
        while !matches!(self.kind(), Tok::RBracket | Tok::Semi | Tok::Eof) {
            self.bump();
        }
        Err(None)
    }

    fn init(&mut self, allow_split: bool) -> Init {
        if self.kind() != Tok::LBrace {
            return Init::Expr(self.assign(allow_split));
        }
        let open = self.pos;
        self.bump();
        let mut list = Vec::new();
        while !matches!(self.kind(), Tok::RBrace | Tok::Eof | Tok::Semi) {
            list.push(self.expr());
            if !self.eat(Tok::Comma) {
                break;
            }
        }
        if !self.close(open, Tok::RBrace, "or `,`") {
            // Mark the list as broken, so its length is not checked.
            list.push(error_expr(self.after_prev()));
            while !matches!(self.kind(), Tok::RBrace | Tok::Eof | Tok::Semi | Tok::RParen) {
                self.bump();
            }
            self.eat(Tok::RBrace);
        }
        Init::List(list, self.span_from(open))
    }

    /// `[uniform|varying] type`, if that is what comes next.
    fn type_spec(&mut self) -> Option<TypeSpec> {
        let start = self.pos;
        let detail = match self.kind() {
            Tok::Uniform => Some(Detail::Uniform),
            Tok::Varying => Some(Detail::Varying),
            _ => None,
        };
        let ty = self.type_at(self.pos + detail.is_some() as usize)?;
        self.pos += detail.is_some() as usize;
        self.bump();
        Some(TypeSpec { detail, ty, span: self.span_from(start) })
    }

    // ---- statements ----------------------------------------------------------

    /// `{ statements }`, at the `{`.
    fn block(&mut self) -> Block {
        let open = self.pos;
        self.bump();
        let stmts = self.statements(open, false);
        Block { stmts, span: self.span_from(open) }
    }

    /// The statements up to the `}` closing the opener at `open` (or `)`
    /// too, for a block that was opened with `(` by mistake).
    fn statements(&mut self, open: usize, paren_opened: bool) -> Vec<Stmt> {
        let mut stmts = Vec::new();
        loop {
            match self.kind() {
                Tok::RBrace => {
                    self.bump();
                    break;
                }
                Tok::RParen if paren_opened => {
                    self.bump();
                    break;
                }
                Tok::Eof => {
                    let o = self.toks[open];
                    let d = Diagnostic::error(format!("this `{}` is never closed", o.kind.spelling()))
                        .at_labelled(o.span, "the file ends before its `}`");
                    self.report(open, d);
                    break;
                }
                Tok::Ident if self.tok().line_start() && self.starts_shader() => {
                    // A `}` is missing: the next shader cannot be inside this one.
                    let (o, t, name) = (self.toks[open], *self.tok(), self.name(self.nth(1)));
                    let d = Diagnostic::error(format!(
                        "this `{}` is not closed before the shader `{name}` begins",
                        o.kind.spelling()
                    ))
                    .at_labelled(o.span, "this needs a `}`")
                    .with_secondary(t.span.to(self.nth(1).span), format!("`{name}` begins here"));
                    self.report(open, d);
                    break;
                }
                _ => {}
            }
            let before = self.pos;
            let s = self.statement(None);
            stmts.push(s);
            stmts.append(&mut self.pending);
            if self.pos == before {
                self.bump();
            }
        }
        stmts
    }

    /// One statement; `body_of` names the construct whose body it is.
    fn statement(&mut self, body_of: Option<&str>) -> Stmt {
        let start = self.pos;
        if !self.enter() {
            return Stmt { kind: StmtKind::Error, span: self.tok().span };
        }
        let kind = self.statement_kind(start, body_of);
        self.depth -= 1;
        let end = self.stmt_end.take().unwrap_or(self.pos.saturating_sub(1)).max(start);
        Stmt { kind, span: self.toks[start].span.to(self.toks[end].span) }
    }

    fn statement_kind(&mut self, start: usize, body_of: Option<&str>) -> StmtKind {
        let t = *self.tok();
        match t.kind {
            Tok::LBrace => StmtKind::Block(self.block()),
            Tok::Semi => {
                self.bump();
                StmtKind::Empty
            }
            Tok::If => {
                self.bump();
                self.doubled_keyword(Tok::If, "if");
                self.if_from_condition()
            }
            Tok::While => {
                self.bump();
                self.doubled_keyword(Tok::While, "while");
                let cond = self.condition("while");
                StmtKind::While { cond, body: Box::new(self.statement(Some("while"))) }
            }
            Tok::For => self.for_loop(),
            Tok::Return => {
                self.bump();
                let value = match self.kind() {
                    Tok::Semi | Tok::RBrace | Tok::Eof => None,
                    _ => Some(self.expr()),
                };
                self.expect_semi();
                StmtKind::Return(value)
            }
            Tok::Break | Tok::Continue => {
                self.bump();
                let levels = self.loop_levels(&t);
                self.expect_semi();
                if t.kind == Tok::Break {
                    StmtKind::Break { levels }
                } else {
                    StmtKind::Continue { levels }
                }
            }
            Tok::Illuminance | Tok::Illuminate | Tok::Solar | Tok::Gather => {
                self.bump();
                let what = self.text(&t).to_string();
                let args = if self.kind() == Tok::LParen {
                    self.call_args()
                } else {
                    self.error_here(format!("expected `(` after `{what}`, found {}", self.describe_here()));
                    Vec::new()
                };
                let body = Box::new(self.statement(Some(&what)));
                match t.kind {
                    Tok::Illuminance => StmtKind::Illuminance { args, body },
                    Tok::Illuminate => StmtKind::Illuminate { args, body },
                    Tok::Solar => StmtKind::Solar { args, body },
                    _ => {
                        let otherwise = if self.eat(Tok::Else) {
                            Some(Box::new(self.statement(Some("else"))))
                        } else {
                            None
                        };
                        StmtKind::Gather { args, body, otherwise }
                    }
                }
            }
            Tok::Else => {
                self.error_here("`else` without a matching `if`".into());
                self.bump();
                StmtKind::Error
            }
            Tok::Extern => {
                self.bump();
                match self.type_spec() {
                    Some(ty) => self.declaration(true, ty),
                    None => {
                        self.error_here(format!(
                            "expected a type after `extern`, found {}",
                            self.describe_here()
                        ));
                        self.sync_statement();
                        StmtKind::Error
                    }
                }
            }
            Tok::Output => {
                self.error_here("`output` can only be used on parameters of shaders and functions".into());
                self.bump();
                self.statement_kind(start, body_of)
            }
            Tok::Uniform | Tok::Varying => match self.type_spec() {
                Some(ty) => self.declaration_or_function(start, ty),
                None => {
                    self.bump();
                    self.error_here(format!(
                        "expected a type such as `float`, found {}",
                        self.describe_here()
                    ));
                    self.sync_statement();
                    StmtKind::Error
                }
            },
            k if k.is_type() && !matches!(self.nth(1).kind, Tok::Str | Tok::LParen) => {
                let ty = self.type_spec().expect("a type keyword");
                self.declaration_or_function(start, ty)
            }
            Tok::Ident if self.tok().sym == sym::STRUCT && self.nth(1).kind == Tok::Ident => {
                self.struct_def();
                StmtKind::Empty
            }
            Tok::Ident if self.named_type_at(self.pos).is_some() && self.nth(1).kind == Tok::Ident => {
                let ty = self.type_spec().expect("a named type");
                self.declaration_or_function(start, ty)
            }
            Tok::Ident if self.nth(1).kind == Tok::LParen && self.is_definition_ahead() => {
                match self.function(start, None) {
                    Some(f) => StmtKind::Function(f),
                    None => StmtKind::Error,
                }
            }
            // `a[3] = {1, 2, 3};`: an array declared without its type (only
            // a declaration takes `{…}`). One error; `a` is declared with
            // the error type so its uses are not reported again.
            Tok::Ident
                if self.nth(1).kind == Tok::LBracket
                    && self.nth(3).kind == Tok::RBracket
                    && self.nth(4).kind == Tok::Assign
                    && self.nth(5).kind == Tok::LBrace =>
            {
                let name = self.text(&t).to_string();
                let d = Diagnostic::error(format!("the array `{name}` is declared without a type"))
                    .at(t.span)
                    .with_note(format!("write its type first, as in `float {name}[…] = {{…}}`"));
                self.report(self.pos, d);
                self.declaration(false, TypeSpec { detail: None, ty: BaseType::Error, span: t.span })
            }
            // `colr c = 0;`: a declaration whose type is misspelt. One error
            // here; the variable is declared with the error type so its uses
            // are not reported again.
            Tok::Ident
                if self.nth(1).kind == Tok::Ident
                    && matches!(self.nth(2).kind, Tok::Assign | Tok::Semi | Tok::Comma | Tok::LBracket) =>
            {
                let span = self.misspelt_type();
                self.declaration(false, TypeSpec { detail: None, ty: BaseType::Error, span })
            }
            // `(s > 0.5) { … } else { … }`: an `if` lost before its
            // condition. One error, and the statement is read as the `if`
            // (so its `else` still has one).
            Tok::LParen if self.is_condition_then_block() => {
                let d = Diagnostic::error("a condition in parentheses followed by a block: is `if` missing?")
                    .at(t.span)
                    .with_note("write `if (…) { … }` (or `while (…) { … }` for a loop)");
                self.report(self.pos, d);
                self.if_from_condition()
            }
            Tok::LParen if self.is_paren_block() => {
                let what = match body_of {
                    Some(c) => format!("the body of `{c}` must start with `{{`, not `(`"),
                    None => "a block must start with `{`, not `(`".to_string(),
                };
                let d = Diagnostic::error(what).at(t.span);
                self.report(self.pos, d);
                let open = self.pos;
                self.bump();
                let stmts = self.statements(open, true);
                StmtKind::Block(Block { stmts, span: self.span_from(open) })
            }
            Tok::RBrace | Tok::Eof => {
                self.error_here(format!("expected a statement, found {}", self.describe(&t)));
                StmtKind::Error
            }
            Tok::RParen | Tok::RBracket | Tok::Comma | Tok::Colon | Tok::Question => {
                self.error_here(format!("unexpected {} at the start of a statement", self.describe(&t)));
                self.bump();
                StmtKind::Error
            }
            _ => self.expression_statement(),
        }
    }

    /// After `type`: `name(…) {…}` is a nested function, anything else a
    /// variable declaration.
    fn declaration_or_function(&mut self, start: usize, ty: TypeSpec) -> StmtKind {
        if self.kind() == Tok::Ident && self.nth(1).kind == Tok::LParen {
            return match self.function(start, Some(ty)) {
                Some(f) => StmtKind::Function(f),
                None => StmtKind::Error,
            };
        }
        self.declaration(false, ty)
    }

    /// `name = init, name …;` after the type.
    fn declaration(&mut self, is_extern: bool, ty: TypeSpec) -> StmtKind {
        self.broken_lines.clear();
        // `color color c`, `float uniform x`: a word too many before the
        // name. One error, and the declaration is read without it, so its
        // variable is declared and its uses are not reported again.
        if (self.kind().is_type() || matches!(self.kind(), Tok::Uniform | Tok::Varying))
            && self.nth(1).kind == Tok::Ident
        {
            let t = *self.tok();
            let d = Diagnostic::error(format!(
                "`{}` is one word too many here: expected the name of the `{}` variable",
                self.text(&t),
                ty.ty.name()
            ))
            .at(t.span);
            self.report(self.pos, d);
            self.bump();
        }
        let mut vars = Vec::new();
        let what = format!("a name for the `{}` variable", ty.ty.name());
        loop {
            let Some(d) = self.declarator(&what, true) else {
                self.sync_statement();
                return StmtKind::Error;
            };
            vars.push(d);
            if self.split.is_some() || !self.eat(Tok::Comma) {
                break;
            }
        }
        self.end_statement();
        StmtKind::VarDecl { is_extern, ty, vars }
    }

    fn expression_statement(&mut self) -> StmtKind {
        self.broken_lines.clear();
        let e = self.assign(true);
        // A statement whose end had to be skipped is not checked further:
        // what was read of it is likely not what was meant.
        if !self.end_statement() {
            return StmtKind::Error;
        }
        StmtKind::Expr(e)
    }

    /// The `;` of a declaration or expression statement, unless its last
    /// line turned out to be a statement of its own (then that one gets it).
    /// False when the end of the statement was skipped.
    fn end_statement(&mut self) -> bool {
        let Some((tail, end)) = self.split.take() else {
            return self.expect_semi();
        };
        self.stmt_end = Some(end);
        let before = self.pos;
        let ok = self.expect_semi();
        let span = if self.pos > before { tail.span.to(self.toks[self.pos - 1].span) } else { tail.span };
        self.pending.push(Stmt { kind: StmtKind::Expr(tail), span });
        ok
    }

    /// `( expr )` after `if` or `while`.
    /// At a name used as a type that is none (`colr`): one error with the
    /// nearest type, the name skipped; its span.
    fn misspelt_type(&mut self) -> Span {
        let t = *self.tok();
        let name = self.text(&t).to_string();
        let mut d = Diagnostic::error(format!("`{name}` is not a type")).at(t.span);
        let types = ["float", "string", "color", "point", "vector", "normal", "matrix"];
        let sugg = crate::sema::scope::suggestions(&name, types.iter().map(|s| s.to_string()));
        if let Some(best) = sugg.first() {
            d = d.with_note(format!("did you mean `{best}`?"));
        }
        self.report(self.pos, d);
        self.bump();
        t.span
    }

    /// An `if` statement from its condition on (the `if` already read).
    fn if_from_condition(&mut self) -> StmtKind {
        let cond = self.condition("if");
        let then = Box::new(self.statement(Some("if")));
        let otherwise = if self.eat(Tok::Else) { Some(Box::new(self.statement(Some("else")))) } else { None };
        StmtKind::If { cond, then, otherwise }
    }

    /// `for for (…)`: one error for the second keyword, which is skipped.
    fn doubled_keyword(&mut self, keyword: Tok, name: &str) {
        if self.kind() == keyword {
            self.error_here(format!("`{name}` is written twice"));
            self.bump();
        }
    }

    /// At a `(`: whether its matching `)` comes before any `;` and is
    /// followed by `{` — a condition and a body whose `if` is missing.
    fn is_condition_then_block(&self) -> bool {
        let mut depth = 0usize;
        for (k, t) in self.toks[self.pos..].iter().enumerate() {
            match t.kind {
                Tok::LParen => depth += 1,
                Tok::RParen => {
                    depth -= 1;
                    if depth == 0 {
                        return self.nth(k + 1).kind == Tok::LBrace;
                    }
                }
                Tok::Semi | Tok::LBrace | Tok::RBrace | Tok::Eof => return false,
                _ => {}
            }
        }
        false
    }

    fn condition(&mut self, what: &str) -> Expr {
        let open = self.pos;
        if !self.eat(Tok::LParen) {
            self.error_here(format!("expected `(` after `{what}`, found {}", self.describe_here()));
            let e = self.expr();
            self.eat(Tok::RParen);
            return e;
        }
        let e = self.expr();
        self.close(open, Tok::RParen, &format!("after the condition of `{what}`"));
        e
    }

    fn for_loop(&mut self) -> StmtKind {
        self.bump();
        self.doubled_keyword(Tok::For, "for");
        let open = self.pos;
        let paren = self.eat(Tok::LParen);
        if !paren {
            self.error_here(format!("expected `(` after `for`, found {}", self.describe_here()));
        }
        let init = match self.kind() {
            Tok::Semi => None,
            _ => {
                let start = self.pos;
                let kind = match self.type_spec() {
                    Some(ty) => self.for_declaration(ty),
                    None => StmtKind::Expr(self.expr()),
                };
                Some(Box::new(Stmt { kind, span: self.span_from(start) }))
            }
        };
        self.for_semi();
        let cond = if self.kind() == Tok::Semi { None } else { Some(self.expr()) };
        self.for_semi();
        let step = if self.kind() == Tok::RParen { None } else { Some(self.expr()) };
        if paren {
            self.close(open, Tok::RParen, "after the parts of `for`");
        }
        let body = Box::new(self.statement(Some("for")));
        StmtKind::For { init, cond, step, body }
    }

    fn for_declaration(&mut self, ty: TypeSpec) -> StmtKind {
        let mut vars = Vec::new();
        let what = format!("a name for the `{}` variable", ty.ty.name());
        while let Some(d) = self.declarator(&what, false) {
            vars.push(d);
            if !self.eat(Tok::Comma) {
                break;
            }
        }
        StmtKind::VarDecl { is_extern: false, ty, vars }
    }

    fn for_semi(&mut self) {
        if self.eat(Tok::Semi) {
            return;
        }
        let d = Diagnostic::error(format!(
            "expected `;` between the parts of `for (…; …; …)`, found {}",
            self.describe_here()
        ))
        .at(self.tok().span);
        self.report(self.pos, d);
        // `for (i = 0, i < n, …)`: read the `,` as the `;` it stands for.
        if self.eat(Tok::Comma) {
            return;
        }
        // `for (i = 0 0; …)`: the rest of this part is skipped, up to its
        // `;` (or the `)` of the header), so the parts after it are read.
        let mut depth = 0usize;
        loop {
            match self.kind() {
                Tok::LParen => depth += 1,
                Tok::RParen if depth == 0 => return,
                Tok::RParen => depth -= 1,
                Tok::Semi if depth == 0 => {
                    self.bump();
                    return;
                }
                Tok::LBrace | Tok::RBrace | Tok::Eof => return,
                _ => {}
            }
            self.bump();
        }
    }

    /// The optional literal level after `break` or `continue`.
    fn loop_levels(&mut self, kw: &Token) -> Option<u32> {
        let t = *self.tok();
        if t.kind != Tok::Number {
            return None;
        }
        self.bump();
        let n = number_value(self.text(&t));
        if n >= 1.0 && n.fract() == 0.0 && n <= u32::MAX as f64 {
            return Some(n as u32);
        }
        let d = Diagnostic::error(format!(
            "the number after `{}` must be a whole number of loops, such as `2`",
            self.text(kw)
        ))
        .at(t.span);
        self.report(self.pos - 1, d);
        None
    }

    /// At `name (`: whether a `{` follows the matching `)` (a nested
    /// function without a return type rather than a call).
    fn is_definition_ahead(&self) -> bool {
        let mut depth = 0usize;
        for (k, t) in self.toks[self.pos + 1..].iter().enumerate() {
            match t.kind {
                Tok::LParen => depth += 1,
                Tok::RParen => {
                    depth -= 1;
                    if depth == 0 {
                        return self.toks.get(self.pos + k + 2).is_some_and(|t| t.kind == Tok::LBrace);
                    }
                }
                // Formal groups have `;` inside the parentheses.
                Tok::LBrace | Tok::RBrace | Tok::Eof => return false,
                _ => {}
            }
        }
        false
    }

    /// At `(` in statement position: whether it opens statements (a `{`
    /// mistyped), seen from a declaration or statement keyword right after
    /// it, or a `;` before its `)`.
    fn is_paren_block(&self) -> bool {
        let next = self.nth(1);
        if starts_statement(next.kind) && !next.kind.is_type() || next.kind == Tok::LBrace {
            return true;
        }
        let mut depth = 0usize;
        for t in &self.toks[self.pos..] {
            match t.kind {
                Tok::LParen => depth += 1,
                Tok::RParen => {
                    depth -= 1;
                    if depth == 0 {
                        return false;
                    }
                }
                Tok::Semi => return depth == 1,
                Tok::RBrace | Tok::Eof => return false,
                _ => {}
            }
        }
        false
    }

    // ---- expressions -----------------------------------------------------------

    fn expr(&mut self) -> Expr {
        self.assign(false)
    }

    /// Assignment (lowest, right-associative). `top` is true for the
    /// outermost expression of a statement, where a cut-off line may be
    /// split into two statements.
    fn assign(&mut self, top: bool) -> Expr {
        let target = self.ternary();
        let Some(op) = assign_op(self.kind()) else { return target };
        let op_tok = self.pos;
        self.bump();
        if !self.enter() {
            return error_expr(target.span);
        }
        let value = self.assign(false);
        self.depth -= 1;
        let span = target.span.to(value.span);
        if is_lvalue(&target) || matches!(target.kind, ExprKind::Error) {
            return Expr {
                kind: ExprKind::Assign { op, target: Box::new(target), value: Box::new(value) },
                span,
            };
        }
        if let Some(e) = self.cut_off_line(target.clone(), op, value, top) {
            return e;
        }
        let d = Diagnostic::error(format!(
            "the left side of `{}` must be a variable or an array element",
            assign_symbol(op)
        ))
        .at_labelled(target.span, "this cannot be assigned to");
        self.report(op_tok, d);
        error_expr(span)
    }

    /// `x = a + b *` ⏎ `y = …;` reads as an assignment to `a + b * y`. When
    /// the target ends in an operator whose right operand starts a later
    /// line, report the cut-off line at the operator; at the top of a
    /// statement, the next line becomes a statement of its own.
    fn cut_off_line(&mut self, mut target: Expr, op: AssignOp, value: Expr, top: bool) -> Option<Expr> {
        // The deepest broken operator on the right spine of the target.
        let mut found = None;
        let mut node = &target;
        let mut depth = 0;
        while let ExprKind::Binary { lhs, rhs, .. } = &node.kind {
            if let Some(&(_, op_idx)) = self.broken_lines.iter().rev().find(|(s, _)| *s == rhs.span) {
                found = Some((depth, op_idx, lhs.span));
            }
            node = rhs;
            depth += 1;
        }
        let (depth, op_idx, lhs_span) = found?;
        let op_t = self.toks[op_idx];
        let sym = op_t.kind.spelling();
        let cut_text = self.source_text(lhs_span.to(op_t.span));
        let message = match cut_text {
            Some(text) => {
                format!("the statement is cut off after `{text}`: `{sym}` is missing its right operand")
            }
            None => format!("the statement is cut off after `{sym}`, which is missing its right operand"),
        };
        let d = Diagnostic::error(message)
            .at_labelled(op_t.span, "the line ends here")
            .with_note("the next line is read as a statement of its own");
        self.report(op_idx, d);
        let hole = Span { start: op_t.span.end, ..op_t.span };
        let span = target.span;
        let rest = cut_rhs(&mut target, depth, hole)?;
        if !top {
            return Some(error_expr(span.to(value.span)));
        }
        let tail_span = rest.span.to(value.span);
        let tail = if is_lvalue(&rest) {
            Expr {
                kind: ExprKind::Assign { op, target: Box::new(rest), value: Box::new(value) },
                span: tail_span,
            }
        } else {
            error_expr(tail_span)
        };
        self.split = Some((tail, op_idx));
        Some(target)
    }

    /// The source text of a span on one line (its last line if it spans
    /// several), shortened to at most 40 characters.
    fn source_text(&self, span: Span) -> Option<String> {
        let f = self.map.get(span.file)?;
        let text = f.text.get(span.range())?;
        let text = text.rsplit(['\n', '\r']).next()?.trim();
        let n = text.chars().count();
        Some(if n > 40 {
            format!("…{}", text.chars().skip(n - 39).collect::<String>())
        } else {
            text.to_string()
        })
    }

    fn ternary(&mut self) -> Expr {
        let cond = self.binary(1);
        if self.kind() != Tok::Question {
            return cond;
        }
        let q = self.pos;
        self.bump();
        if !self.enter() {
            return error_expr(cond.span);
        }
        let then = self.expr();
        let otherwise = if self.eat(Tok::Colon) {
            self.ternary()
        } else {
            let d = Diagnostic::error(format!("expected `:` for this `?`, found {}", self.describe_here()))
                .at(self.tok().span)
                .with_secondary(self.toks[q].span, "the `?`");
            self.report(self.pos, d);
            error_expr(self.after_prev())
        };
        self.depth -= 1;
        let span = cond.span.to(otherwise.span).to(then.span);
        Expr {
            kind: ExprKind::Ternary {
                cond: Box::new(cond),
                then: Box::new(then),
                otherwise: Box::new(otherwise),
            },
            span,
        }
    }

    /// Binary operators of precedence `min` and tighter, left-associative.
    fn binary(&mut self, min: u8) -> Expr {
        let mut lhs = self.unary();
        let mut chain = 0;
        while let Some((op, prec)) = binary_op(self.kind()) {
            if prec < min {
                break;
            }
            chain += 1;
            if self.depth + chain > MAX_DEPTH {
                self.too_deep();
                break;
            }
            let op_idx = self.pos;
            self.bump();
            let rhs = self.binary(prec + 1);
            if self.toks[op_idx + 1].line_start() {
                self.broken_lines.push((rhs.span, op_idx));
            }
            let span = lhs.span.to(rhs.span);
            lhs = Expr { kind: ExprKind::Binary { op, lhs: Box::new(lhs), rhs: Box::new(rhs) }, span };
        }
        lhs
    }

    /// Unary operators and typecasts apply to the unary expression after
    /// them: `float noise(P) * 2` is `(float noise(P)) * 2`.
    fn unary(&mut self) -> Expr {
        if !self.enter() {
            return error_expr(self.tok().span);
        }
        let e = self.unary_inner();
        self.depth -= 1;
        e
    }

    fn unary_inner(&mut self) -> Expr {
        let start = self.pos;
        let t = *self.tok();
        let op = match t.kind {
            Tok::Minus => Some(UnaryOp::Neg),
            Tok::Not => Some(UnaryOp::Not),
            Tok::Plus => Some(UnaryOp::Plus),
            _ => None,
        };
        if let Some(op) = op {
            self.bump();
            let operand = self.unary();
            let span = t.span.to(operand.span);
            return Expr { kind: ExprKind::Unary { op, operand: Box::new(operand) }, span };
        }
        if let Some(ty) = base_type(t.kind).filter(|&b| b != BaseType::Void) {
            self.bump();
            let spatial = !matches!(ty, BaseType::Float | BaseType::String);
            let space = if spatial && self.kind() == Tok::Str && self.starts_operand(self.nth(1).kind) {
                let s = self.bump();
                Some((decode_string(self.interner.get(s.sym)), s.span))
            } else {
                None
            };
            let operand = self.unary();
            let span = self.toks[start].span.to(operand.span);
            return Expr { kind: ExprKind::Cast { ty, space, operand: Box::new(operand) }, span };
        }
        let e = self.primary();
        self.postfix(e)
    }

    /// Whether `k` can begin an operand (after a cast's space name).
    fn starts_operand(&self, k: Tok) -> bool {
        matches!(
            k,
            Tok::Number
                | Tok::Str
                | Tok::Ident
                | Tok::LParen
                | Tok::Minus
                | Tok::Plus
                | Tok::Not
                | Tok::Error
        ) || k.is_type()
    }

    /// `e[index]` (arrays and the channel of a texture name).
    fn postfix(&mut self, mut e: Expr) -> Expr {
        let mut chain = 0;
        loop {
            match self.kind() {
                Tok::LBracket => {
                    chain += 1;
                    if self.depth + chain > MAX_DEPTH {
                        self.too_deep();
                        return error_expr(e.span);
                    }
                    let open = self.pos;
                    self.bump();
                    let index = self.expr();
                    self.close(open, Tok::RBracket, "after the index");
                    let span = e.span.to(self.toks[self.pos - 1].span);
                    e = Expr { kind: ExprKind::Index { base: Box::new(e), index: Box::new(index) }, span };
                }
                Tok::Arrow => {
                    chain += 1;
                    if self.depth + chain > MAX_DEPTH {
                        self.too_deep();
                        return error_expr(e.span);
                    }
                    self.bump();
                    let t = *self.tok();
                    if t.kind != Tok::Ident {
                        self.error_here(format!(
                            "expected a member or method name after `->`, found {}",
                            self.describe(&t)
                        ));
                        return error_expr(e.span);
                    }
                    self.bump();
                    let member = Ident { name: self.name(&t), span: t.span };
                    if self.kind() == Tok::LParen {
                        let args = self.call_args();
                        let span = e.span.to(self.toks[self.pos - 1].span);
                        e = Expr {
                            kind: ExprKind::MethodCall { base: Box::new(e), method: member, args },
                            span,
                        };
                    } else {
                        let span = e.span.to(t.span);
                        e = Expr { kind: ExprKind::Member { base: Box::new(e), member }, span };
                    }
                }
                _ => return e,
            }
        }
    }

    fn primary(&mut self) -> Expr {
        let t = *self.tok();
        match t.kind {
            Tok::Number => {
                self.bump();
                Expr { kind: ExprKind::Number(number_value(self.text(&t))), span: t.span }
            }
            Tok::Str => {
                let start = self.pos;
                let mut s = String::new();
                while self.kind() == Tok::Str {
                    let t = self.bump();
                    s.push_str(&decode_string(self.interner.get(t.sym)));
                }
                Expr { kind: ExprKind::Str(s), span: self.span_from(start) }
            }
            Tok::Ident if self.nth(1).kind == Tok::LParen => {
                self.bump();
                let name = Ident { name: self.name(&t), span: t.span };
                let args = self.call_args();
                Expr { kind: ExprKind::Call { name, args }, span: t.span.to(self.toks[self.pos - 1].span) }
            }
            Tok::Ident => {
                self.bump();
                Expr { kind: ExprKind::Ident(self.name(&t)), span: t.span }
            }
            Tok::LParen => {
                let open = self.pos;
                let mut items = self.call_args();
                let span = self.span_from(open);
                if items.is_empty() {
                    let d = Diagnostic::error("expected an expression between `(` and `)`").at(span);
                    self.report(open, d);
                    return error_expr(span);
                }
                if items.len() == 1 {
                    let mut e = items.pop().expect("one item");
                    e.span = span;
                    return e;
                }
                Expr { kind: ExprKind::Tuple(items), span }
            }
            Tok::Error => {
                self.bump();
                error_expr(t.span)
            }
            _ => {
                self.error_here(format!("expected an expression, found {}", self.describe(&t)));
                error_expr(t.span)
            }
        }
    }

    /// `( expr, expr, … )` at the `(`.
    fn call_args(&mut self) -> Vec<Expr> {
        let open = self.pos;
        self.bump();
        let mut args = Vec::new();
        if self.eat(Tok::RParen) {
            return args;
        }
        loop {
            args.push(self.expr());
            if !self.eat(Tok::Comma) {
                break;
            }
        }
        if !self.close(open, Tok::RParen, "or `,`") {
            // Mark the list as broken, so its length is not checked.
            args.push(error_expr(self.after_prev()));
        }
        args
    }
}

/// The value of a number token: C float forms with an optional `f`/`l`
/// suffix, or a hex integer.
/// The value of an expression made only of numbers, parentheses and
/// `+ - * /` (an array size such as `(1+1+1)`), or None.
fn constant_number(e: &Expr) -> Option<f64> {
    match &e.kind {
        ExprKind::Number(n) => Some(*n),
        ExprKind::Unary { op: UnaryOp::Neg, operand } => constant_number(operand).map(|n| -n),
        ExprKind::Unary { op: UnaryOp::Plus, operand } => constant_number(operand),
        ExprKind::Binary { op, lhs, rhs } => {
            let (a, b) = (constant_number(lhs)?, constant_number(rhs)?);
            match op {
                BinaryOp::Add => Some(a + b),
                BinaryOp::Sub => Some(a - b),
                BinaryOp::Mul => Some(a * b),
                BinaryOp::Div if b != 0.0 => Some(a / b),
                _ => None,
            }
        }
        _ => None,
    }
}

fn number_value(text: &str) -> f64 {
    if let Some(hex) = text.strip_prefix("0x").or_else(|| text.strip_prefix("0X")) {
        return u64::from_str_radix(hex, 16).map(|v| v as f64).unwrap_or(f64::INFINITY);
    }
    text.trim_end_matches(['f', 'F', 'l', 'L']).parse().unwrap_or(0.0)
}

/// A string literal's value: quotes removed and C escapes resolved.
pub(crate) fn decode_string(raw: &str) -> String {
    let body = raw.strip_prefix('"').unwrap_or(raw);
    let mut out = String::with_capacity(body.len());
    let mut chars = body.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' => break,
            '\\' => match chars.next() {
                Some('n') => out.push('\n'),
                Some('t') => out.push('\t'),
                Some('r') => out.push('\r'),
                Some('b') => out.push('\u{8}'),
                Some('f') => out.push('\u{c}'),
                Some('v') => out.push('\u{b}'),
                Some('a') => out.push('\u{7}'),
                Some('\r') if chars.peek() == Some(&'\n') => {
                    chars.next();
                }
                Some('\r') => {}
                Some('\n') => {}
                Some(d @ '0'..='7') => {
                    let mut v = d.to_digit(8).unwrap_or(0);
                    for _ in 0..2 {
                        match chars.peek().and_then(|c| c.to_digit(8)) {
                            Some(x) => {
                                v = v * 8 + x;
                                chars.next();
                            }
                            None => break,
                        }
                    }
                    out.push(char::from_u32(v).unwrap_or('\u{fffd}'));
                }
                Some(other) => out.push(other),
                None => {}
            },
            _ => out.push(c),
        }
    }
    out
}
