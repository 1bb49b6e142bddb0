//! Shader layers (`ShaderLayer`, `ConnectShaderLayers`, rsl2.md §6): the
//! compiled shaders of a layered surface or displacement linked into one
//! program. The layers' code runs one after another in declaration order
//! over the same grid and one set of globals — a layer sees the `P`, `N`,
//! `Ci`, `Oi` … earlier layers left — and after each layer its outgoing
//! connections copy a value into a later layer's parameter or a global.
//! Being one ordinary [`ShaderProgram`], a layered shader needs nothing
//! new from the interpreter, the hider or the ray tracer: uniform work is
//! still done once per grid, message passing and output variables find
//! the parameters of every layer (the last layer's first, as
//! [`ShaderProgram::param`] searches from the end).

use crate::ir::{Code, GlobalVar, Inst, Reg, RegInfo, RegKind};
use crate::program::{ShaderProgram, Type, ValueType};
use sheen_diag::Span;

/// A variable one end of a connection names on a layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LayerVar {
    /// Parameter `index` of the layer's shader.
    Param(usize),
    /// A global variable — shared by all the layers — named by a layer
    /// that has no parameter of that name (Aqsis connects `Cout` to `Cs`
    /// this way).
    Global(GlobalVar),
}

/// What a name means as an end of a connection on one layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LayerVarInfo {
    pub var: LayerVar,
    pub ty: Type,
    pub varying: bool,
}

impl ShaderProgram {
    /// `name` as an end of a connection: the layer's parameter, or else the
    /// global variable of that name; `None` when it is neither.
    pub fn layer_var(&self, name: &str) -> Option<LayerVarInfo> {
        if let Some((i, p)) = self.param(name) {
            return Some(LayerVarInfo { var: LayerVar::Param(i), ty: p.ty, varying: p.varying });
        }
        let g = GlobalVar::from_name(name)?;
        let (base, varying) = g.ty();
        Some(LayerVarInfo { var: LayerVar::Global(g), ty: Type::scalar(base), varying })
    }
}

/// Why a value cannot flow along a connection.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mismatch {
    /// Different types, and not a float promoted to a triple or a matrix
    /// (the one conversion RSL's assignment makes by itself).
    Type,
    /// A varying value into a uniform input, which holds one value per grid.
    Storage,
}

/// Whether `from` can feed `to`: the same type, or a float into a colour,
/// point, vector, normal or matrix; a uniform value may feed a varying
/// input, not the other way round.
pub fn connection_mismatch(from: &LayerVarInfo, to: &LayerVarInfo) -> Option<Mismatch> {
    let promoted = from.ty == Type::scalar(ValueType::Float)
        && to.ty.array.is_none()
        && (to.ty.base.is_triple() || to.ty.base == ValueType::Matrix);
    if from.ty != to.ty && !promoted {
        return Some(Mismatch::Type);
    }
    if from.varying && !to.varying {
        return Some(Mismatch::Storage);
    }
    None
}

/// One connection between two layers, by their positions in the list
/// given to [`link_layers`]. A connection into a layer that is not later
/// than its source never carries a value (that layer has already run) and
/// is left out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Connection {
    pub from_layer: usize,
    pub from: LayerVar,
    pub to_layer: usize,
    pub to: LayerVar,
    /// The `ConnectShaderLayers` request, for the copy's instructions.
    pub span: Span,
}

/// Links `layers` (each with the span of its `ShaderLayer` request), all of
/// one kind, into one program running them in order, with `connections`
/// (checked with [`connection_mismatch`]) copying values between them. The
/// program's parameters are the layers' parameters one layer after
/// another, so parameter `i` of layer `k` is parameter `i` plus the
/// parameter counts of the layers before `k`.
pub fn link_layers(
    name: &str,
    layers: &[(&ShaderProgram, Span)],
    connections: &[Connection],
) -> ShaderProgram {
    let mut code = Code::default();
    // Each layer's registers, renumbered: its globals become the shared
    // ones (the first layer to use a global owns its register).
    let mut maps: Vec<Vec<Reg>> = Vec::with_capacity(layers.len());
    for (program, _) in layers {
        let c = &program.code;
        let base = code.regs.len() as Reg;
        let mut map: Vec<Reg> = (0..c.regs.len() as Reg).map(|r| base + r).collect();
        code.regs.extend(c.regs.iter().cloned());
        for &(g, r) in &c.globals {
            match code.global(g) {
                Some(shared) => {
                    map[r as usize] = shared;
                    // Nothing refers to this copy of the global any more.
                    code.regs[(base + r) as usize] = dead_register();
                }
                None => code.globals.push((g, base + r)),
            }
        }
        maps.push(map);
    }
    // A global that a connection names but no layer uses.
    for conn in connections {
        for var in [conn.from, conn.to] {
            if let LayerVar::Global(g) = var {
                if code.global(g).is_none() {
                    let (ty, varying) = g.ty();
                    let r = code.regs.len() as Reg;
                    code.regs.push(RegInfo {
                        ty,
                        array: None,
                        varying,
                        kind: RegKind::Global,
                        name: Some(g.name().to_string()),
                        resizable: false,
                    });
                    code.globals.push((g, r));
                }
            }
        }
    }
    let reg_of = |code: &Code, layer: usize, var: LayerVar| -> Option<Reg> {
        match var {
            LayerVar::Param(i) => {
                let r = *layers[layer].0.code.params.get(i)?;
                maps[layer].get(r as usize).copied()
            }
            LayerVar::Global(g) => code.global(g),
        }
    };
    let forward = |c: &&Connection| c.from_layer < c.to_layer && c.to_layer < layers.len();
    let mut param_base = 0u32;
    let mut params = Vec::new();
    for (k, (program, span)) in layers.iter().enumerate() {
        let c = &program.code;
        let map = &maps[k];
        // A top-level `return` clears the points from the base mask; in
        // a function mask of its own, a layer's `return` ends only itself.
        let own_mask = c.insts.iter().any(|i| matches!(i, Inst::ClearActive { .. }));
        if own_mask {
            code.insts.push(Inst::FuncBegin);
            code.spans.push(*span);
        }
        let pc_base = code.insts.len() as u32;
        let args_base = code.args.len() as u32;
        // A parameter fed by a connection skips its default: the value is
        // already in (copied after its source layer ran), as in Aqsis,
        // where a connection also wins over the `ShaderLayer` value.
        let fed: Vec<usize> = connections
            .iter()
            .filter(forward)
            .filter(|conn| conn.to_layer == k)
            .filter_map(|conn| match conn.to {
                LayerVar::Param(i) => Some(i),
                LayerVar::Global(_) => None,
            })
            .collect();
        let reg = |r: Reg| map.get(r as usize).copied().unwrap_or(r);
        // The body only: a class's method entries are for co-shader calls.
        let body = &c.insts[..c.body_len()];
        for inst in body {
            let moved = match *inst {
                Inst::ParamInit { param, skip_pc } if fed.contains(&(param as usize)) => {
                    Inst::Jump { target: skip_pc + pc_base }
                }
                _ => renumber(inst, &reg, pc_base, args_base, param_base),
            };
            code.insts.push(moved);
        }
        code.spans.extend(c.spans.iter().take(body.len()).copied());
        code.spans.resize(code.insts.len(), *span);
        code.args.extend(c.args.iter().map(|&r| reg(r)));
        code.consts.extend(c.consts.iter().map(|(r, v)| (reg(*r), v.clone())));
        if own_mask {
            code.insts.push(Inst::FuncEnd);
            code.spans.push(*span);
        }
        for conn in connections.iter().filter(forward).filter(|conn| conn.from_layer == k) {
            let (Some(src), Some(dst)) = (reg_of(&code, k, conn.from), reg_of(&code, conn.to_layer, conn.to))
            else {
                continue;
            };
            let (s, d) = (&code.regs[src as usize], &code.regs[dst as usize]);
            let inst = if s.ty == ValueType::Float && d.ty.is_triple() && d.array.is_none() {
                Inst::FloatToTriple { dst, src }
            } else if s.ty == ValueType::Float && d.ty == ValueType::Matrix && d.array.is_none() {
                Inst::FloatToMatrix { dst, src }
            } else {
                Inst::Copy { dst, src }
            };
            code.insts.push(inst);
            code.spans.push(conn.span);
        }
        code.params.extend(c.params.iter().map(|&r| reg(r)));
        // One register per parameter keeps every later layer's parameter
        // numbers in step (a program made by hand may have no code).
        for _ in c.params.len()..program.params.len() {
            code.params.push(code.regs.len() as Reg);
            code.regs.push(dead_register());
        }
        code.uses_lights |= c.uses_lights;
        code.has_illuminate |= c.has_illuminate;
        params.extend(program.params.iter().cloned());
        param_base += program.params.len() as u32;
    }
    let first = layers.first().map(|(p, _)| *p);
    ShaderProgram {
        name: name.to_string(),
        kind: first.map(|p| p.kind).unwrap_or(crate::ast::ShaderKind::Surface),
        params,
        source_name: first.map(|p| p.source_name.clone()).unwrap_or_default(),
        code,
    }
}

/// A register nothing refers to.
fn dead_register() -> RegInfo {
    RegInfo {
        ty: ValueType::Float,
        array: None,
        varying: false,
        kind: RegKind::Temp,
        name: None,
        resizable: false,
    }
}

/// `inst` with its registers mapped by `reg`, its program counters moved by
/// `pc`, its argument lists by `args` and its parameter number by `param`.
fn renumber(inst: &Inst, reg: &impl Fn(Reg) -> Reg, pc: u32, args: u32, param: u32) -> Inst {
    let o = |r: Option<Reg>| r.map(reg);
    match *inst {
        Inst::Copy { dst, src } => Inst::Copy { dst: reg(dst), src: reg(src) },
        Inst::FloatToTriple { dst, src } => Inst::FloatToTriple { dst: reg(dst), src: reg(src) },
        Inst::FloatToMatrix { dst, src } => Inst::FloatToMatrix { dst: reg(dst), src: reg(src) },
        Inst::MakeTriple { dst, x, y, z } => {
            Inst::MakeTriple { dst: reg(dst), x: reg(x), y: reg(y), z: reg(z) }
        }
        Inst::MakeMatrix { dst, start } => Inst::MakeMatrix { dst: reg(dst), start: start + args },
        Inst::Unary { op, dst, a } => Inst::Unary { op, dst: reg(dst), a: reg(a) },
        Inst::Binary { op, dst, a, b } => Inst::Binary { op, dst: reg(dst), a: reg(a), b: reg(b) },
        Inst::Select { dst, cond, a, b } => {
            Inst::Select { dst: reg(dst), cond: reg(cond), a: reg(a), b: reg(b) }
        }
        Inst::ArrayGet { dst, array, index } => {
            Inst::ArrayGet { dst: reg(dst), array: reg(array), index: reg(index) }
        }
        Inst::ArraySet { array, index, src } => {
            Inst::ArraySet { array: reg(array), index: reg(index), src: reg(src) }
        }
        Inst::Call { builtin, dst, start, len } => {
            Inst::Call { builtin, dst: o(dst), start: start + args, len }
        }
        Inst::ArrayOp { op, dst, array, arg } => {
            Inst::ArrayOp { op, dst: o(dst), array: reg(array), arg: o(arg) }
        }
        Inst::CoShader { op, dst, start, len } => {
            Inst::CoShader { op, dst: o(dst), start: start + args, len }
        }
        Inst::Jump { target } => Inst::Jump { target: target + pc },
        Inst::JumpIfNot { cond, target } => Inst::JumpIfNot { cond: reg(cond), target: target + pc },
        Inst::IfBegin { cond, else_pc } => Inst::IfBegin { cond: reg(cond), else_pc: else_pc + pc },
        Inst::Else { cond, end_pc } => Inst::Else { cond: reg(cond), end_pc: end_pc + pc },
        Inst::EndIf => Inst::EndIf,
        Inst::LoopBegin => Inst::LoopBegin,
        Inst::LoopTest { cond, exit_pc } => Inst::LoopTest { cond: reg(cond), exit_pc: exit_pc + pc },
        Inst::IterEnd => Inst::IterEnd,
        Inst::LoopEnd => Inst::LoopEnd,
        Inst::ClearActive { frames } => Inst::ClearActive { frames },
        Inst::FuncBegin => Inst::FuncBegin,
        Inst::FuncEnd => Inst::FuncEnd,
        Inst::IlluminanceBegin { category, position, axis, angle, l, cl, ol } => Inst::IlluminanceBegin {
            category: o(category),
            position: reg(position),
            axis: o(axis),
            angle: o(angle),
            l: reg(l),
            cl: reg(cl),
            ol: reg(ol),
        },
        Inst::IlluminanceNext { exit_pc } => Inst::IlluminanceNext { exit_pc: exit_pc + pc },
        Inst::IlluminanceIterEnd { next_pc } => Inst::IlluminanceIterEnd { next_pc: next_pc + pc },
        Inst::IlluminanceEnd => Inst::IlluminanceEnd,
        Inst::IlluminateBegin { position, axis, angle, l, end_pc } => Inst::IlluminateBegin {
            position: o(position),
            axis: o(axis),
            angle: o(angle),
            l: reg(l),
            end_pc: end_pc + pc,
        },
        Inst::IlluminateEnd { l, cl, ol } => Inst::IlluminateEnd { l: reg(l), cl: reg(cl), ol: reg(ol) },
        Inst::GatherBegin { start, len } => Inst::GatherBegin { start: start + args, len },
        Inst::GatherNext { else_pc, exit_pc } => {
            Inst::GatherNext { else_pc: else_pc + pc, exit_pc: exit_pc + pc }
        }
        Inst::GatherElse { end_pc } => Inst::GatherElse { end_pc: end_pc + pc },
        Inst::GatherIterEnd { next_pc } => Inst::GatherIterEnd { next_pc: next_pc + pc },
        Inst::GatherEnd => Inst::GatherEnd,
        Inst::ParamInit { param: p, skip_pc } => Inst::ParamInit { param: p + param, skip_pc: skip_pc + pc },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{compile, CompileOptions, SourceMap};

    fn shader(map: &SourceMap, name: &str, text: &str) -> std::sync::Arc<ShaderProgram> {
        let file = map.add(name, text);
        compile(map, file, &CompileOptions::default()).0.expect("compiles")
    }

    /// Two layers become one program: parameters one layer after another,
    /// one register per global, the fed parameter's default skipped and
    /// the copy right after the first layer's code.
    #[test]
    fn layers_share_globals_and_a_connection_copies_after_its_source() {
        let map = SourceMap::new();
        let a = shader(&map, "a.sl", "surface a(output varying float f = 0;) { f = s; Ci = 1; }");
        let b = shader(&map, "b.sl", "surface b(varying float g = 3; float k = 1;) { Ci = Ci * g * k; }");
        let span = Span::new(sheen_diag::FileId(0), 0, 0);
        let conn =
            Connection { from_layer: 0, from: LayerVar::Param(0), to_layer: 1, to: LayerVar::Param(0), span };
        let linked = link_layers("a+b", &[(&a, span), (&b, span)], &[conn]);
        let names: Vec<&str> = linked.params.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["f", "g", "k"]);
        assert_eq!(linked.code.params.len(), 3);
        let ci: Vec<_> = linked.code.globals.iter().filter(|(g, _)| *g == GlobalVar::Ci).collect();
        assert_eq!(ci.len(), 1);
        let (f, g) = (linked.code.params[0], linked.code.params[1]);
        let copy =
            linked.code.insts.iter().position(|i| *i == Inst::Copy { dst: g, src: f }).expect("the copy");
        assert_eq!(copy, a.code.insts.len(), "right after the first layer");
        let inits: Vec<u32> = linked
            .code
            .insts
            .iter()
            .filter_map(|i| match i {
                Inst::ParamInit { param, .. } => Some(*param),
                _ => None,
            })
            .collect();
        assert_eq!(inits, [0, 2], "g's default is skipped, k's is not");
    }

    #[test]
    fn only_a_float_is_promoted_and_never_varying_into_uniform() {
        let info = |base, varying| LayerVarInfo { var: LayerVar::Param(0), ty: Type::scalar(base), varying };
        let (f, c) = (ValueType::Float, ValueType::Color);
        assert_eq!(connection_mismatch(&info(f, false), &info(c, true)), None);
        assert_eq!(connection_mismatch(&info(c, false), &info(f, false)), Some(Mismatch::Type));
        assert_eq!(connection_mismatch(&info(c, true), &info(c, false)), Some(Mismatch::Storage));
        assert_eq!(connection_mismatch(&info(ValueType::Point, true), &info(c, true)), Some(Mismatch::Type));
    }
}
