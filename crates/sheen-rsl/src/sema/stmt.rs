//! Statements: declarations, control flow with masks, and the lighting
//! constructs.

use super::scope::{Binding, VarInfo, VarKind};
use super::types::{Ty, Val};
use super::{LoopCtx, Lower};
use crate::ast::{self, ShaderKind, StmtKind};
use crate::ir::{GlobalVar, Inst, RegKind};
use crate::program::ValueType;
use sheen_diag::Span;

impl<'a> Lower<'a> {
    pub(super) fn stmt(&mut self, s: &'a ast::Stmt) {
        match &s.kind {
            StmtKind::VarDecl { is_extern, ty, vars } => {
                for d in vars {
                    if *is_extern {
                        self.extern_decl(ty, d);
                    } else {
                        self.local_decl(ty, d);
                    }
                }
            }
            StmtKind::Function(f) => self.define_function(f),
            StmtKind::Expr(e) => {
                self.expr(e, None);
            }
            StmtKind::Return(value) => self.return_stmt(value.as_ref(), s.span, false),
            StmtKind::Break { levels } => self.break_stmt(*levels, s.span, false),
            StmtKind::Continue { levels } => self.break_stmt(*levels, s.span, true),
            StmtKind::If { cond, then, otherwise } => self.if_stmt(cond, then, otherwise.as_deref(), s.span),
            StmtKind::While { cond, body } => self.loop_stmt(None, Some(cond), None, body, s.span),
            StmtKind::For { init, cond, step, body } => {
                let scope = self.cur;
                self.push_scope();
                self.loop_stmt(init.as_deref(), cond.as_ref(), step.as_ref(), body, s.span);
                self.pop_scope(scope);
            }
            StmtKind::Illuminance { args, body } => self.illuminance(args, body, s.span),
            StmtKind::Illuminate { args, body } => self.illuminate(args, body, s.span, false),
            StmtKind::Solar { args, body } => self.illuminate(args, body, s.span, true),
            StmtKind::Gather { args, body, otherwise } => {
                self.gather(args, body, otherwise.as_deref(), s.span)
            }
            StmtKind::Block(b) => {
                let scope = self.cur;
                self.push_scope();
                for st in &b.stmts {
                    self.stmt(st);
                }
                self.pop_scope(scope);
            }
            StmtKind::Empty | StmtKind::Error => {}
        }
    }

    fn local_decl(&mut self, ty: &'a ast::TypeSpec, d: &'a ast::Declarator) {
        if let ast::BaseType::Struct(sid) = ty.ty {
            return self.struct_local(ty, d, sid);
        }
        if ty.ty == ast::BaseType::Shader {
            self.shader_local(ty, d);
            return;
        }
        let base = self.value_type(ty.ty, ty.span);
        let vty = match &d.array {
            _ if ty.ty == ast::BaseType::Error => Ty::Error,
            None => Ty::Val(base),
            Some(ast::ArraySize::Fixed(n, _)) => Ty::Array(base, *n),
            Some(ast::ArraySize::Bad(_)) => Ty::Error,
            // RSL 2.0: `color c[n];` is a resizable array of n elements.
            Some(ast::ArraySize::Expr(..)) => Ty::Dyn(base),
            Some(ast::ArraySize::Open(_)) => match &d.init {
                Some(ast::Init::List(items, _)) => Ty::Array(base, items.len() as u32),
                // RSL 2.0: `color list[];` is a resizable array, empty at
                // first and grown with `push` or `resize`.
                _ => Ty::Dyn(base),
            },
        };
        // Locals are varying unless declared uniform (rsl.md §4).
        let varying = ty.detail != Some(ast::Detail::Uniform);
        let array = match vty {
            Ty::Array(_, n) => Some(n),
            Ty::Dyn(_) => Some(0),
            _ => None,
        };
        let reg = self.new_reg(base, array, varying, RegKind::Var, Some(&d.name.name));
        self.code.regs[reg as usize].resizable = matches!(vty, Ty::Dyn(_));
        let normalized = match &d.init {
            Some(ast::Init::Expr(ast::Expr { kind: ast::ExprKind::Call { name, args }, span })) => {
                match (name.name.as_str(), args.as_slice()) {
                    ("normalize", [ast::Expr { kind: ast::ExprKind::Ident(arg), .. }]) => {
                        Some((*span, arg.clone()))
                    }
                    _ => None,
                }
            }
            _ => None,
        };
        let id = self.declare_var(VarInfo {
            name: d.name.name.clone(),
            ty: vty,
            varying,
            reg,
            kind: VarKind::Local,
            span: d.name.span,
            varying_depth: self.varying_depth,
            used: false,
            alias_of: None,
            normalized,
        });
        if let Some(ast::ArraySize::Expr(size, _)) = &d.array {
            let n = self.expr(size, Some(Ty::FLOAT));
            if let Some(n) = self.coerce(n, Ty::FLOAT, size.span) {
                if n.varying {
                    self.error(
                        size.span,
                        "a resizable array has one length for the whole grid, so this length must be uniform",
                    );
                } else if !vty.is_error() {
                    let op = crate::ir::ArrayOpKind::Resize;
                    self.emit(Inst::ArrayOp { op, dst: None, array: reg, arg: Some(n.reg) }, d.span);
                }
            }
            if let Some(ast::Init::List(_, span)) = &d.init {
                self.error(*span, "an array whose length is computed cannot also be given a list");
                return;
            }
        }
        match &d.init {
            // Without its type (reported when parsed), a list has nothing
            // to be checked against.
            Some(ast::Init::List(..)) if vty.is_error() => {}
            Some(init) => self.initialize(id, init, d.span),
            None => {}
        }
    }

    fn extern_decl(&mut self, ty: &ast::TypeSpec, d: &'a ast::Declarator) {
        let name = &d.name.name;
        if let Some(init) = &d.init {
            let span = match init {
                ast::Init::Expr(e) => e.span,
                ast::Init::List(_, s) => *s,
            };
            self.error(
                span,
                format!("an `extern` declaration refers to an existing `{name}` and cannot give it a value"),
            );
        }
        let declared = Ty::Val(self.value_type(ty.ty, ty.span));
        let target = match self.scopes.lookup(self.cur, name, false) {
            Some(found) => match found.binding {
                Binding::Var(id) => Some(id),
                Binding::Func(_) => None,
            },
            None => None,
        };
        let target = target.or_else(|| match GlobalVar::from_name(name) {
            Some(g) => self.global_var(g, d.name.span),
            None => None,
        });
        let Some(target) = target else {
            if self.kind.is_some() || self.inlines.len() > 1 {
                self.error(
                    d.name.span,
                    format!(
                        "`extern` refers to `{name}`, but no enclosing function, shader parameter \
                         or global variable has that name"
                    ),
                );
            }
            // Outside a shader the enclosing variables are unknown: accept
            // the declaration as written, to check the rest of the body.
            let varying = ty.detail != Some(ast::Detail::Uniform);
            let reg = self.new_reg(declared.storage(), None, varying, RegKind::Var, Some(name));
            self.declare_var(VarInfo {
                name: name.clone(),
                ty: declared,
                varying,
                reg,
                kind: VarKind::Extern,
                span: d.name.span,
                varying_depth: 0,
                used: false,
                alias_of: None,
                normalized: None,
            });
            return;
        };
        let t = self.vars[target].clone();
        let compatible = t.ty == declared
            || t.ty.is_error()
            || matches!((t.ty, declared), (Ty::Val(a), Ty::Val(b)) if a.is_spatial() && b.is_spatial());
        if !compatible {
            let mut d = sheen_diag::Diagnostic::error(format!(
                "`extern` declares `{name}` as a {}, but it is a {}",
                declared.name(),
                t.ty.name()
            ))
            .at(d.name.span);
            if !matches!(t.kind, VarKind::Global(_)) {
                d = d.with_secondary(t.span, "declared here");
            }
            self.report(d);
        }
        // `mark_used` on the alias reaches the target; the alias itself
        // starts unused so an extern nobody reads is reported.
        let used_before = self.vars[target].used;
        self.declare_var(VarInfo {
            name: name.clone(),
            // A mismatch is reported once; later uses of the name stay quiet.
            ty: if compatible { t.ty } else { Ty::Error },
            varying: t.varying,
            reg: t.reg,
            kind: VarKind::Extern,
            span: d.name.span,
            varying_depth: t.varying_depth,
            used: false,
            alias_of: Some(target),
            normalized: None,
        });
        self.vars[target].used = used_before;
    }

    pub(super) fn return_stmt(&mut self, value: Option<&'a ast::Expr>, span: Span, tail: bool) {
        let Some(ctx) = self.inlines.last().cloned() else {
            match value {
                Some(e) => {
                    self.error(e.span, "a shader cannot return a value; assign `Ci` and `Oi` instead");
                }
                None => {
                    // `return;` in a shader body: nothing more runs.
                    self.emit(Inst::ClearActive { frames: self.mask_depth + 1 }, span);
                }
            }
            return;
        };
        match (value, ctx.ret) {
            (Some(e), Ty::Void) => {
                self.expr(e, None);
                self.error(e.span, format!("`{}` is a void function, so it cannot return a value", ctx.name));
            }
            (None, Ty::Void) => {}
            (None, t) => {
                self.error(span, format!("`{}` must return a {} value here", ctx.name, t.name()));
            }
            (Some(e), ret) => {
                let v = self.expr(e, Some(ret));
                if let Some(v) = self.coerce(v, ret, e.span) {
                    let varying = v.varying || self.varying_depth > ctx.varying_depth_at_entry;
                    let result = match ctx.result {
                        Some(r) => {
                            if varying {
                                self.code.regs[r as usize].varying = true;
                            }
                            r
                        }
                        None => {
                            let r = self.new_reg(ret.storage(), None, varying, RegKind::Var, None);
                            if let Some(c) = self.inlines.last_mut() {
                                c.result = Some(r);
                            }
                            r
                        }
                    };
                    self.emit(Inst::Copy { dst: result, src: v.reg }, span);
                }
            }
        }
        if let Some(c) = self.inlines.last_mut() {
            c.returned = true;
        }
        if !tail {
            if let Some(m) = ctx.mask {
                self.emit(Inst::ClearActive { frames: self.mask_depth - m + 1 }, span);
            }
        }
    }

    fn break_stmt(&mut self, levels: Option<u32>, span: Span, is_continue: bool) {
        let word = if is_continue { "continue" } else { "break" };
        let floor = self.inlines.last().map(|c| c.loops_at_entry).unwrap_or(0);
        let available = self.loops.len() - floor;
        let n = levels.unwrap_or(1) as usize;
        if available == 0 {
            self.error(span, format!("`{word}` is only allowed inside a loop"));
            return;
        }
        if n == 0 || n > available {
            self.error(
                span,
                format!("`{word} {n}` needs {n} enclosing loops, but there are only {available}"),
            );
            return;
        }
        let lp = self.loops[self.loops.len() - n];
        let stop = if is_continue { lp.iter_mask } else { lp.loop_mask };
        self.emit(Inst::ClearActive { frames: self.mask_depth - stop + 1 }, span);
    }

    fn if_stmt(
        &mut self,
        cond: &'a ast::Expr,
        then: &'a ast::Stmt,
        otherwise: Option<&'a ast::Stmt>,
        span: Span,
    ) {
        let c = self.condition(cond);
        if !c.varying {
            let jump = self.emit(Inst::JumpIfNot { cond: c.reg, target: 0 }, span);
            self.stmt(then);
            if let Some(e) = otherwise {
                let skip = self.emit(Inst::Jump { target: 0 }, span);
                self.patch_target(jump);
                self.stmt(e);
                self.patch_target(skip);
            } else {
                self.patch_target(jump);
            }
            return;
        }
        let begin = self.emit(Inst::IfBegin { cond: c.reg, else_pc: 0 }, span);
        self.mask_depth += 1;
        self.varying_depth += 1;
        self.stmt(then);
        let else_pc = match otherwise {
            Some(e) => {
                let el = self.emit(Inst::Else { cond: c.reg, end_pc: 0 }, span);
                self.stmt(e);
                let end = self.emit(Inst::EndIf, span);
                if let Inst::Else { end_pc, .. } = &mut self.code.insts[el as usize] {
                    *end_pc = end;
                }
                el
            }
            None => self.emit(Inst::EndIf, span),
        };
        if let Inst::IfBegin { else_pc: e, .. } = &mut self.code.insts[begin as usize] {
            *e = else_pc;
        }
        self.mask_depth -= 1;
        self.varying_depth -= 1;
    }

    /// Points a `Jump`/`JumpIfNot` at the next instruction to be emitted.
    fn patch_target(&mut self, at: u32) {
        let here = self.pc();
        match &mut self.code.insts[at as usize] {
            Inst::Jump { target } | Inst::JumpIfNot { target, .. } => *target = here,
            _ => unreachable!("patching a non-jump"),
        }
    }

    fn loop_stmt(
        &mut self,
        init: Option<&'a ast::Stmt>,
        cond: Option<&'a ast::Expr>,
        step: Option<&'a ast::Expr>,
        body: &'a ast::Stmt,
        span: Span,
    ) {
        if let Some(init) = init {
            self.stmt(init);
        }
        self.emit(Inst::LoopBegin, span);
        self.mask_depth += 1;
        let loop_mask = self.mask_depth;
        let cond_pc = self.pc();
        let c = match cond {
            Some(c) => self.condition(c),
            None => self.const_float(1.0),
        };
        let test = self.emit(Inst::LoopTest { cond: c.reg, exit_pc: 0 }, span);
        self.mask_depth += 1;
        let iter_mask = self.mask_depth;
        self.loops.push(LoopCtx { loop_mask, iter_mask });
        if c.varying {
            self.varying_depth += 1;
        }
        self.stmt(body);
        self.loops.pop();
        self.emit(Inst::IterEnd, span);
        self.mask_depth -= 1;
        if let Some(step) = step {
            self.expr(step, None);
        }
        if c.varying {
            self.varying_depth -= 1;
        }
        self.emit(Inst::Jump { target: cond_pc }, span);
        let end = self.emit(Inst::LoopEnd, span);
        if let Inst::LoopTest { exit_pc, .. } = &mut self.code.insts[test as usize] {
            *exit_pc = end;
        }
        self.mask_depth -= 1;
    }

    /// Lowers and type-checks one argument of a lighting construct.
    fn construct_arg(&mut self, e: &'a ast::Expr, ty: ValueType, what: &str, construct: &str) -> Option<Val> {
        let v = self.expr(e, Some(Ty::Val(ty)));
        if v.ty.is_error() {
            return None;
        }
        // A float stands for the triple of it, as everywhere in RSL
        // (PRMan's environment `gather` passes its unused position as 0).
        if v.ty == Ty::Val(ValueType::Float) && ty.is_triple() {
            return self.coerce(v, Ty::Val(ty), e.span);
        }
        let ok = v.ty == Ty::Val(ty)
            || (ty.is_spatial() && v.ty.is_spatial_or_triple())
            || (ty.is_triple() && v.ty == Ty::Triple);
        if !ok {
            self.error(
                e.span,
                format!("the {what} of `{construct}` must be a {}, not a {}", ty.name(), v.ty.name()),
            );
            return None;
        }
        Some(v)
    }

    fn illuminance(&mut self, args: &'a [ast::Expr], body: &'a ast::Stmt, span: Span) {
        if matches!(self.kind, Some(ShaderKind::Light | ShaderKind::Displacement | ShaderKind::Imager)) {
            let kind = self.kind.map(|k| k.with_article()).unwrap_or_default();
            self.error(
                span,
                format!("`illuminance` gathers light in surface shaders; it cannot be used in {kind} shader"),
            );
        }
        if self.in_illuminance > 0 || self.in_illuminate > 0 {
            self.error(
                keyword(span, "illuminance"),
                "`illuminance` cannot be nested inside another lighting loop",
            );
        }
        // (P), (category, P), (P, axis, angle), (category, P, axis, angle)
        let (category, rest) =
            if args.len() == 2 || args.len() == 4 { (Some(&args[0]), &args[1..]) } else { (None, args) };
        let category =
            category.and_then(|c| self.construct_arg(c, ValueType::String, "category", "illuminance"));
        let (position, axis, angle) = match rest {
            [p] => (self.construct_arg(p, ValueType::Point, "position", "illuminance"), None, None),
            [p, ax, an] => (
                self.construct_arg(p, ValueType::Point, "position", "illuminance"),
                self.construct_arg(ax, ValueType::Vector, "axis", "illuminance"),
                self.construct_arg(an, ValueType::Float, "angle", "illuminance"),
            ),
            _ => {
                self.error(
                    span,
                    "`illuminance` takes a position, optionally with an axis and an angle: \
                     `illuminance(P, N, PI/2)`",
                );
                (None, None, None)
            }
        };
        let (l, cl, ol) = (self.global(GlobalVar::L), self.global(GlobalVar::Cl), self.global(GlobalVar::Ol));
        let position = position.map(|p| p.reg).unwrap_or_else(|| self.error_val().reg);
        self.emit(
            Inst::IlluminanceBegin {
                category: category.map(|c| c.reg),
                position,
                axis: axis.map(|a| a.reg),
                angle: angle.map(|a| a.reg),
                l,
                cl,
                ol,
            },
            span,
        );
        self.code.uses_lights = true;
        self.mask_depth += 1;
        let loop_mask = self.mask_depth;
        let next = self.emit(Inst::IlluminanceNext { exit_pc: 0 }, span);
        self.mask_depth += 1;
        self.loops.push(LoopCtx { loop_mask, iter_mask: self.mask_depth });
        self.varying_depth += 1;
        self.in_illuminance += 1;
        self.light_loops.push(self.varying_depth);
        self.stmt(body);
        self.light_loops.pop();
        self.in_illuminance -= 1;
        self.varying_depth -= 1;
        self.loops.pop();
        self.emit(Inst::IlluminanceIterEnd { next_pc: next }, span);
        self.mask_depth -= 1;
        let end = self.emit(Inst::IlluminanceEnd, span);
        if let Inst::IlluminanceNext { exit_pc } = &mut self.code.insts[next as usize] {
            *exit_pc = end;
        }
        self.mask_depth -= 1;
    }

    fn illuminate(&mut self, args: &'a [ast::Expr], body: &'a ast::Stmt, span: Span, solar: bool) {
        let construct = if solar { "solar" } else { "illuminate" };
        if matches!(self.kind, Some(k) if k != ShaderKind::Light) {
            let kind = self.kind.map(|k| k.with_article()).unwrap_or_default();
            self.error(
                keyword(span, construct),
                format!("`{construct}` belongs in light shaders; it cannot be used in {kind} shader"),
            );
            return;
        }
        if self.in_illuminance > 0 || self.in_illuminate > 0 {
            self.error(
                keyword(span, construct),
                format!("`{construct}` cannot be nested inside another lighting construct"),
            );
        }
        let (position, axis, angle) = match (solar, args) {
            (true, []) => (None, None, None),
            (true, [ax, an]) => (
                None,
                self.construct_arg(ax, ValueType::Vector, "axis", construct),
                self.construct_arg(an, ValueType::Float, "angle", construct),
            ),
            (false, [p]) => (self.construct_arg(p, ValueType::Point, "position", construct), None, None),
            (false, [p, ax, an]) => (
                self.construct_arg(p, ValueType::Point, "position", construct),
                self.construct_arg(ax, ValueType::Vector, "axis", construct),
                self.construct_arg(an, ValueType::Float, "angle", construct),
            ),
            (true, _) => {
                self.error(span, "`solar` takes no arguments, or an axis and an angle: `solar(A, 0)`");
                (None, None, None)
            }
            (false, _) => {
                self.error(
                    span,
                    "`illuminate` takes a position, optionally with an axis and an angle: `illuminate(from)`",
                );
                (None, None, None)
            }
        };
        let l = self.global(GlobalVar::L);
        let begin = self.emit(
            Inst::IlluminateBegin {
                position: position.map(|p| p.reg),
                axis: axis.map(|a| a.reg),
                angle: angle.map(|a| a.reg),
                l,
                end_pc: 0,
            },
            span,
        );
        self.code.has_illuminate = true;
        self.mask_depth += 1;
        self.varying_depth += 1;
        self.in_illuminate += 1;
        self.light_loops.push(self.varying_depth);
        self.stmt(body);
        self.light_loops.pop();
        self.in_illuminate -= 1;
        self.varying_depth -= 1;
        self.mask_depth -= 1;
        let (cl, ol) = (self.global(GlobalVar::Cl), self.global(GlobalVar::Ol));
        let end = self.emit(Inst::IlluminateEnd { l, cl, ol }, span);
        if let Inst::IlluminateBegin { end_pc, .. } = &mut self.code.insts[begin as usize] {
            *end_pc = end;
        }
    }

    /// `gather(category, P, dir, angle, samples, "name", value…) body
    /// [else body]`: a loop over the rays of each point, the body run by
    /// the points whose ray hit, the `else` by those whose ray missed.
    /// Outputs ("surface:Ci", "ray:length", …) must be variables; they are
    /// written in place where the ray's points are active.
    fn gather(
        &mut self,
        args: &'a [ast::Expr],
        body: &'a ast::Stmt,
        otherwise: Option<&'a ast::Stmt>,
        span: Span,
    ) {
        if matches!(self.kind, Some(ShaderKind::Imager)) {
            self.error(
                keyword(span, "gather"),
                "`gather` traces rays from the scene; it cannot be used in an imager shader",
            );
        }
        let mut regs = vec![];
        let fixed = [
            (ValueType::String, "category"),
            (ValueType::Point, "position"),
            (ValueType::Vector, "direction"),
            (ValueType::Float, "cone angle"),
            (ValueType::Float, "sample count"),
        ];
        let mut ok = args.len() >= fixed.len();
        for (a, (ty, what)) in args.iter().zip(fixed) {
            match self.construct_arg(a, ty, what, "gather") {
                Some(v) => regs.push(v.reg),
                None => ok = false,
            }
        }
        if args.len() < fixed.len() {
            self.error(
                span,
                "`gather` needs a category, a position, a direction, a cone angle and a sample count",
            );
        }
        let rest = args.get(fixed.len()..).unwrap_or(&[]);
        for pair in rest.chunks(2) {
            let name = self.expr(&pair[0], Some(Ty::Val(ValueType::String)));
            let Some(value) = pair.get(1) else {
                self.error(
                    pair[0].span,
                    "this optional argument of `gather` has a name but no value after it",
                );
                ok = false;
                break;
            };
            if name.ty != Ty::Val(ValueType::String) {
                if !name.ty.is_error() {
                    self.error(
                        pair[0].span,
                        "the optional arguments of `gather` come as pairs of a name (a string) and a value",
                    );
                }
                self.expr(value, None);
                ok = false;
                continue;
            }
            let output = self.const_string_value(name.reg).is_some_and(|n| is_gather_output(&n));
            let v = self.expr(value, None);
            if output {
                match self.gather_output(value, v) {
                    Some(reg) => {
                        regs.push(name.reg);
                        regs.push(reg);
                    }
                    None => ok = false,
                }
            } else {
                regs.push(name.reg);
                regs.push(v.reg);
            }
        }
        if !ok {
            // Checked, but not run: the body still is, for its own errors.
            self.varying_depth += 1;
            self.stmt(body);
            if let Some(e) = otherwise {
                self.stmt(e);
            }
            self.varying_depth -= 1;
            return;
        }
        let start = self.code.args.len() as u32;
        let len = regs.len() as u32;
        self.code.args.extend(regs);
        self.emit(Inst::GatherBegin { start, len }, span);
        self.mask_depth += 1;
        let loop_mask = self.mask_depth;
        let next = self.emit(Inst::GatherNext { else_pc: 0, exit_pc: 0 }, span);
        self.mask_depth += 1;
        self.loops.push(LoopCtx { loop_mask, iter_mask: self.mask_depth });
        self.varying_depth += 1;
        self.stmt(body);
        let else_pc = self.emit(Inst::GatherElse { end_pc: 0 }, span);
        if let Some(e) = otherwise {
            self.stmt(e);
        }
        self.varying_depth -= 1;
        self.loops.pop();
        let iter_end = self.emit(Inst::GatherIterEnd { next_pc: next }, span);
        self.mask_depth -= 1;
        let end = self.emit(Inst::GatherEnd, span);
        if let Inst::GatherNext { else_pc: e, exit_pc } = &mut self.code.insts[next as usize] {
            *e = else_pc;
            *exit_pc = end;
        }
        if let Inst::GatherElse { end_pc } = &mut self.code.insts[else_pc as usize] {
            *end_pc = iter_end;
        }
        self.mask_depth -= 1;
    }

    /// The register a `gather` output writes: the variable's own, which
    /// must be writable and varying.
    fn gather_output(&mut self, e: &'a ast::Expr, v: Val) -> Option<u32> {
        if v.ty.is_error() {
            return None;
        }
        let Some(var) = self.lvalue_of(e) else {
            self.error(e.span, "an output of `gather` must be a variable, which the hits write into");
            return None;
        };
        self.check_writable(var, e.span);
        if !self.vars[var].varying {
            let name = self.vars[var].name.clone();
            self.error(e.span, format!("`{name}` is uniform, but `gather` gives it a value that varies"));
            return None;
        }
        Some(self.vars[var].reg)
    }
}

/// Whether an optional argument of `gather` names an output.
fn is_gather_output(name: &str) -> bool {
    ["surface:", "displacement:", "atmosphere:", "volume:", "primitive:", "ray:", "environment:"]
        .iter()
        .any(|p| name.starts_with(p))
}

/// The span of a statement's leading keyword (for a caret on one line).
fn keyword(stmt: Span, word: &str) -> Span {
    Span { end: (stmt.start + word.len() as u32).min(stmt.end), ..stmt }
}

/// Whether a statement list contains a `return` anywhere (not counting
/// nested function definitions).
pub(super) fn contains_return(stmts: &[ast::Stmt]) -> bool {
    stmts.iter().any(stmt_returns)
}

fn stmt_returns(s: &ast::Stmt) -> bool {
    match &s.kind {
        StmtKind::Return(_) => true,
        StmtKind::If { then, otherwise, .. } => {
            stmt_returns(then) || otherwise.as_deref().is_some_and(stmt_returns)
        }
        StmtKind::While { body, .. }
        | StmtKind::For { body, .. }
        | StmtKind::Illuminance { body, .. }
        | StmtKind::Illuminate { body, .. }
        | StmtKind::Solar { body, .. } => stmt_returns(body),
        StmtKind::Gather { body, otherwise, .. } => {
            stmt_returns(body) || otherwise.as_deref().is_some_and(stmt_returns)
        }
        StmtKind::Block(b) => contains_return(&b.stmts),
        _ => false,
    }
}

/// Whether the parser left an error node anywhere in these statements.
pub(super) fn has_parse_errors(stmts: &[ast::Stmt]) -> bool {
    stmts.iter().any(stmt_has_error)
}

fn stmt_has_error(s: &ast::Stmt) -> bool {
    let init_err = |i: &Option<ast::Init>| match i {
        Some(ast::Init::Expr(e)) => expr_has_error(e),
        Some(ast::Init::List(items, _)) => items.iter().any(expr_has_error),
        None => false,
    };
    match &s.kind {
        StmtKind::Error => true,
        StmtKind::VarDecl { vars, .. } => vars.iter().any(|d| init_err(&d.init)),
        StmtKind::Function(_) | StmtKind::Empty | StmtKind::Break { .. } | StmtKind::Continue { .. } => false,
        StmtKind::Expr(e) => expr_has_error(e),
        StmtKind::Return(e) => e.as_ref().is_some_and(expr_has_error),
        StmtKind::If { cond, then, otherwise } => {
            expr_has_error(cond) || stmt_has_error(then) || otherwise.as_deref().is_some_and(stmt_has_error)
        }
        StmtKind::While { cond, body } => expr_has_error(cond) || stmt_has_error(body),
        StmtKind::For { init, cond, step, body } => {
            init.as_deref().is_some_and(stmt_has_error)
                || cond.as_ref().is_some_and(expr_has_error)
                || step.as_ref().is_some_and(expr_has_error)
                || stmt_has_error(body)
        }
        StmtKind::Illuminance { args, body }
        | StmtKind::Illuminate { args, body }
        | StmtKind::Solar { args, body } => args.iter().any(expr_has_error) || stmt_has_error(body),
        StmtKind::Gather { args, body, otherwise } => {
            args.iter().any(expr_has_error)
                || stmt_has_error(body)
                || otherwise.as_deref().is_some_and(stmt_has_error)
        }
        StmtKind::Block(b) => has_parse_errors(&b.stmts),
    }
}

fn expr_has_error(e: &ast::Expr) -> bool {
    use ast::ExprKind as K;
    match &e.kind {
        K::Error => true,
        K::Number(_) | K::Str(_) | K::Ident(_) => false,
        K::Member { base, .. } => expr_has_error(base),
        K::MethodCall { base, args, .. } => expr_has_error(base) || args.iter().any(expr_has_error),
        K::Index { base, index } => expr_has_error(base) || expr_has_error(index),
        K::Call { args, .. } | K::Tuple(args) => args.iter().any(expr_has_error),
        K::Unary { operand, .. } | K::Cast { operand, .. } => expr_has_error(operand),
        K::Binary { lhs, rhs, .. } => expr_has_error(lhs) || expr_has_error(rhs),
        K::Ternary { cond, then, otherwise } => {
            expr_has_error(cond) || expr_has_error(then) || expr_has_error(otherwise)
        }
        K::Assign { target, value, .. } => expr_has_error(target) || expr_has_error(value),
    }
}
