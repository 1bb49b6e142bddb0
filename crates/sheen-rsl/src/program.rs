//! A compiled shader as the rest of Sheen sees it: its name, its kind, its
//! parameters (for binding RIB parameter lists and for `sheen info`) and its
//! IR (for the interpreter in `sheen-shade`).

use crate::ast::ShaderKind;
use crate::ir;
use sheen_diag::Span;

/// The value types of RSL (everything but `void`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ValueType {
    Float,
    String,
    Color,
    Point,
    Vector,
    Normal,
    Matrix,
}

impl ValueType {
    pub fn name(self) -> &'static str {
        match self {
            ValueType::Float => "float",
            ValueType::String => "string",
            ValueType::Color => "color",
            ValueType::Point => "point",
            ValueType::Vector => "vector",
            ValueType::Normal => "normal",
            ValueType::Matrix => "matrix",
        }
    }

    /// Floats per value: 1, 3 or 16 (strings count 1).
    pub fn components(self) -> usize {
        match self {
            ValueType::Float | ValueType::String => 1,
            ValueType::Color | ValueType::Point | ValueType::Vector | ValueType::Normal => 3,
            ValueType::Matrix => 16,
        }
    }

    /// Point, vector and normal: the types that change with coordinate space.
    pub fn is_spatial(self) -> bool {
        matches!(self, ValueType::Point | ValueType::Vector | ValueType::Normal)
    }

    pub fn is_triple(self) -> bool {
        matches!(self, ValueType::Color | ValueType::Point | ValueType::Vector | ValueType::Normal)
    }
}

/// A value type with an optional fixed array length.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Type {
    pub base: ValueType,
    pub array: Option<u32>,
}

impl Type {
    pub const fn scalar(base: ValueType) -> Type {
        Type { base, array: None }
    }

    /// Number of elements (1 for a non-array).
    pub fn len(&self) -> usize {
        self.array.map(|n| n as usize).unwrap_or(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Floats (or strings) needed for one value of this type.
    pub fn item_count(&self) -> usize {
        self.base.components() * self.len()
    }
}

impl std::fmt::Display for Type {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.array {
            Some(n) => write!(f, "{}[{}]", self.base.name(), n),
            None => f.write_str(self.base.name()),
        }
    }
}

/// A constant parameter value: the numbers or strings of one RIB parameter,
/// or a default that folded to a constant. Spatial values are in the space
/// they were given in (see [`ParamOverride`]).
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    Floats(Vec<f32>),
    Strings(Vec<String>),
}

/// A value supplied for parameter `index` of a shader instance (from the
/// `Surface`/`LightSource` parameter list). Points, vectors and normals are
/// in the instance's "shader" space; the shading engine carries them to
/// "current" space.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamOverride {
    pub index: usize,
    pub value: ParamValue,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ParamInfo {
    pub name: String,
    pub ty: Type,
    /// Declared (or defaulted) `varying`; shader parameters are uniform
    /// unless declared varying.
    pub varying: bool,
    pub output: bool,
    /// The default as written in the source (empty when there is none).
    pub default_text: String,
    /// The default folded to a constant, when it is one.
    pub default_value: Option<ParamValue>,
    pub span: Span,
}

/// One compiled shader.
#[derive(Clone, Debug)]
pub struct ShaderProgram {
    pub name: String,
    pub kind: ShaderKind,
    pub params: Vec<ParamInfo>,
    /// Display name of the file the shader came from.
    pub source_name: String,
    pub code: ir::Code,
}

impl ShaderProgram {
    /// The parameter called `name`, with its index. A layered shader
    /// (see [`crate::link_layers`]) has a parameter list per layer: the
    /// last layer's comes first, as Aqsis looks up a layered shader's
    /// parameters for message passing and output variables.
    pub fn param(&self, name: &str) -> Option<(usize, &ParamInfo)> {
        self.params.iter().enumerate().rev().find(|(_, p)| p.name == name)
    }

    /// Every parameter called `name`, with its index: one per layer of a
    /// layered shader that has it (a primitive variable reaches them all).
    pub fn params_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = (usize, &'a ParamInfo)> + 'a {
        self.params.iter().enumerate().filter(move |(_, p)| p.name == name)
    }
}
