//! Types as the checker sees them: value types, arrays, the untyped triple
//! of a bare `(x, y, z)`, and an error type that silences follow-on errors.

use crate::ir::Reg;
use crate::program::ValueType;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Ty {
    Val(ValueType),
    Array(ValueType, u32),
    /// An RSL 2.0 resizable array (`float a[];`): its length is set at run
    /// time, one length for the whole grid.
    Dyn(ValueType),
    /// `(x, y, z)` before context decides whether it is a colour or a point.
    Triple,
    /// An RSL 2.0 struct (its index in the file's structs); a value of it
    /// is a record of member variables ([`super::rsl2`]).
    Struct(u32),
    /// An RSL 2.0 shader handle (a co-shader, a light or `null`): a uniform
    /// string register holding the handle.
    Shader,
    /// A resizable array of shader handles (`shader s[]`, `getshaders()`).
    ShaderDyn,
    Void,
    /// Something already reported; every use of it is silently accepted.
    Error,
}

impl Ty {
    pub(crate) const FLOAT: Ty = Ty::Val(ValueType::Float);
    pub(crate) const STRING: Ty = Ty::Val(ValueType::String);

    pub(crate) fn name(self) -> String {
        match self {
            Ty::Val(v) => v.name().to_string(),
            Ty::Array(v, n) => format!("{}[{}]", v.name(), n),
            Ty::Dyn(v) => format!("{}[]", v.name()),
            Ty::Triple => "triple".to_string(),
            Ty::Struct(_) => "struct".to_string(),
            Ty::Shader => "shader".to_string(),
            Ty::ShaderDyn => "shader[]".to_string(),
            Ty::Void => "void".to_string(),
            Ty::Error => "<error>".to_string(),
        }
    }

    /// The value type a register of this type is stored as.
    pub(crate) fn storage(self) -> ValueType {
        match self {
            Ty::Val(v) | Ty::Array(v, _) | Ty::Dyn(v) => v,
            Ty::Triple => ValueType::Point,
            Ty::Shader | Ty::ShaderDyn => ValueType::String,
            Ty::Struct(_) | Ty::Void | Ty::Error => ValueType::Float,
        }
    }

    pub(crate) fn is_triple(self) -> bool {
        matches!(self, Ty::Triple) || matches!(self, Ty::Val(v) if v.is_triple())
    }

    pub(crate) fn is_spatial_or_triple(self) -> bool {
        matches!(self, Ty::Triple) || matches!(self, Ty::Val(v) if v.is_spatial())
    }

    pub(crate) fn is_error(self) -> bool {
        self == Ty::Error
    }
}

/// A value produced while lowering: where it lives and what it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Val {
    pub reg: Reg,
    pub ty: Ty,
    pub varying: bool,
}

/// How well an argument of type `from` fits a parameter of type `to`:
/// `None` if it cannot, otherwise a cost (0 = exact) used to rank overloads.
pub(crate) fn conversion_cost(from: Ty, to: ValueType) -> Option<u32> {
    use ValueType as V;
    match from {
        Ty::Error => Some(0),
        Ty::Void | Ty::Array(..) | Ty::Dyn(_) | Ty::Struct(_) | Ty::Shader | Ty::ShaderDyn => None,
        Ty::Triple => to.is_triple().then_some(1),
        Ty::Val(f) if f == to => Some(0),
        Ty::Val(f) if f.is_spatial() && to.is_spatial() => Some(2),
        Ty::Val(V::Float) if to.is_triple() => Some(3),
        Ty::Val(V::Float) if to == V::Matrix => Some(4),
        Ty::Val(_) => None,
    }
}
