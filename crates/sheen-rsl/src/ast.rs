//! The syntax tree of one RSL source file, as the parser builds it.
//!
//! Every node carries the [`Span`] of the text it came from (after the
//! preprocessor: spans point into the original files, not into expanded
//! text). The parser never fails: where the text is broken it records a
//! diagnostic and leaves an `Error` node, so later stages can keep going
//! without reporting the same mistake again.

use sheen_diag::Span;

/// A whole source file: shader and function definitions in source order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct File {
    pub items: Vec<Item>,
    /// RSL 2.0 `struct` definitions, in source order; `BaseType::Struct(i)`
    /// names `structs[i]`.
    pub structs: Vec<StructDef>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Shader(ShaderDef),
    Function(FunctionDef),
    /// An RSL 2.0 shader class.
    Class(ClassDef),
    /// A top-level construct that could not be parsed (already reported).
    Error(Span),
}

/// RSL 2.0 `struct name { members }` (PRMan 15). Members are declared like
/// variables, each with a constant default.
#[derive(Clone, Debug, PartialEq)]
pub struct StructDef {
    pub name: Ident,
    pub members: Vec<Member>,
    pub span: Span,
}

/// One member variable of a struct or class: `[public] [uniform|varying]
/// type name [= default]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Member {
    pub public: bool,
    pub ty: TypeSpec,
    pub decl: Declarator,
}

/// RSL 2.0 `class name(params) { members; methods }` (PRMan 13.5): a shader
/// object whose methods the renderer (or another shader) calls.
#[derive(Clone, Debug, PartialEq)]
pub struct ClassDef {
    pub name: Ident,
    pub params: Vec<Formal>,
    pub members: Vec<Member>,
    pub methods: Vec<Method>,
    pub span: Span,
}

/// A method of a class: a function that is `public` (callable by other
/// shaders and the renderer) or private.
#[derive(Clone, Debug, PartialEq)]
pub struct Method {
    pub public: bool,
    pub def: FunctionDef,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShaderKind {
    Surface,
    Displacement,
    Light,
    Volume,
    Imager,
    /// RSL 3.1's `transformation` shaders; parsed, refused by sema.
    Transformation,
}

impl ShaderKind {
    pub fn name(self) -> &'static str {
        match self {
            ShaderKind::Surface => "surface",
            ShaderKind::Displacement => "displacement",
            ShaderKind::Light => "light",
            ShaderKind::Volume => "volume",
            ShaderKind::Imager => "imager",
            ShaderKind::Transformation => "transformation",
        }
    }

    /// The name with its indefinite article: "a surface", "an imager".
    pub fn with_article(self) -> &'static str {
        match self {
            ShaderKind::Surface => "a surface",
            ShaderKind::Displacement => "a displacement",
            ShaderKind::Light => "a light",
            ShaderKind::Volume => "a volume",
            ShaderKind::Imager => "an imager",
            ShaderKind::Transformation => "a transformation",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// `surface plastic(float Ka = 1; …) { … }`
#[derive(Clone, Debug, PartialEq)]
pub struct ShaderDef {
    pub kind: ShaderKind,
    pub name: Ident,
    pub params: Vec<Formal>,
    pub body: Block,
    pub span: Span,
}

/// `color bdiff(float bias) { … }`. `ret` is `None` when the return type was
/// left out (Aqsis reads that as `void`).
#[derive(Clone, Debug, PartialEq)]
pub struct FunctionDef {
    pub ret: Option<TypeSpec>,
    pub name: Ident,
    pub params: Vec<Formal>,
    pub body: Block,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BaseType {
    Float,
    String,
    Color,
    Point,
    Vector,
    Normal,
    Matrix,
    Void,
    /// An RSL 2.0 struct: an index into [`File::structs`].
    Struct(u32),
    /// An RSL 2.0 shader handle (`shader s = getshader("name")`).
    Shader,
    /// A name used as a type that is not one (already reported): whatever is
    /// declared with it has the error type, so its uses are not reported again.
    Error,
}

impl BaseType {
    pub fn name(self) -> &'static str {
        match self {
            BaseType::Float => "float",
            BaseType::String => "string",
            BaseType::Color => "color",
            BaseType::Point => "point",
            BaseType::Vector => "vector",
            BaseType::Normal => "normal",
            BaseType::Matrix => "matrix",
            BaseType::Void => "void",
            BaseType::Struct(_) => "struct",
            BaseType::Shader => "shader",
            BaseType::Error => "<error>",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Detail {
    Uniform,
    Varying,
}

/// `[uniform|varying] type`, e.g. `uniform float`. The span covers the
/// whole specifier.
#[derive(Clone, Debug, PartialEq)]
pub struct TypeSpec {
    pub detail: Option<Detail>,
    pub ty: BaseType,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ArraySize {
    /// `name[3]`
    Fixed(u32, Span),
    /// `name[]` — length from the initialiser (or, for function
    /// parameters, from the argument).
    Open(Span),
    /// `name[n]` with a size known only at run time (RSL 2.0): a local
    /// becomes a resizable array of that length.
    Expr(Box<Expr>, Span),
    /// A size that is not a whole number (already reported): the name is
    /// still an array, so its uses are not reported again.
    Bad(Span),
}

/// An initialiser: `= expr` or `= { e1, e2, … }`.
#[derive(Clone, Debug, PartialEq)]
pub enum Init {
    Expr(Expr),
    List(Vec<Expr>, Span),
}

/// One declared parameter of a shader or function. A formal group such as
/// `output float Kr, Kt` becomes one `Formal` per name, each with a copy of
/// the group's `output` flag and type.
#[derive(Clone, Debug, PartialEq)]
pub struct Formal {
    pub output: bool,
    pub ty: TypeSpec,
    pub name: Ident,
    pub array: Option<ArraySize>,
    pub default: Option<Init>,
    pub span: Span,
}

/// One name in a variable declaration: `x`, `a[3] = {1,2,3}`, `C = 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct Declarator {
    pub name: Ident,
    pub array: Option<ArraySize>,
    pub init: Option<Init>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    pub stmts: Vec<Stmt>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Stmt {
    pub kind: StmtKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum StmtKind {
    /// `[extern] [uniform|varying] type decl, decl, …;`
    VarDecl {
        is_extern: bool,
        ty: TypeSpec,
        vars: Vec<Declarator>,
    },
    /// A function defined inside a block (nested function).
    Function(FunctionDef),
    /// An expression statement: an assignment or a call.
    Expr(Expr),
    /// `return [expr];`
    Return(Option<Expr>),
    /// `break [n];` — `levels` is the literal n if given.
    Break {
        levels: Option<u32>,
    },
    /// `continue [n];`
    Continue {
        levels: Option<u32>,
    },
    If {
        cond: Expr,
        then: Box<Stmt>,
        otherwise: Option<Box<Stmt>>,
    },
    While {
        cond: Expr,
        body: Box<Stmt>,
    },
    /// `for (init; cond; step) body`; `init` is an expression statement or
    /// (PRMan) a declaration.
    For {
        init: Option<Box<Stmt>>,
        cond: Option<Expr>,
        step: Option<Expr>,
        body: Box<Stmt>,
    },
    /// `illuminance([category,] P [, axis, angle]) body` — `args` holds the
    /// arguments exactly as written (sema tells the forms apart by type).
    Illuminance {
        args: Vec<Expr>,
        body: Box<Stmt>,
    },
    /// `illuminate(P [, axis, angle]) body`
    Illuminate {
        args: Vec<Expr>,
        body: Box<Stmt>,
    },
    /// `solar([axis, angle]) body`
    Solar {
        args: Vec<Expr>,
        body: Box<Stmt>,
    },
    /// `gather(category, P, dir, angle, samples, …) body [else body]`
    Gather {
        args: Vec<Expr>,
        body: Box<Stmt>,
        otherwise: Option<Box<Stmt>>,
    },
    Block(Block),
    /// `;`
    Empty,
    /// A statement that could not be parsed (already reported).
    Error,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnaryOp {
    Neg,
    Not,
    /// Unary `+` (accepted, means nothing).
    Plus,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinaryOp {
    Add,
    Sub,
    Mul,
    Div,
    /// `.` — dot product
    Dot,
    /// `^` — cross product
    Cross,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    And,
    Or,
}

impl BinaryOp {
    pub fn symbol(self) -> &'static str {
        match self {
            BinaryOp::Add => "+",
            BinaryOp::Sub => "-",
            BinaryOp::Mul => "*",
            BinaryOp::Div => "/",
            BinaryOp::Dot => ".",
            BinaryOp::Cross => "^",
            BinaryOp::Lt => "<",
            BinaryOp::Le => "<=",
            BinaryOp::Gt => ">",
            BinaryOp::Ge => ">=",
            BinaryOp::Eq => "==",
            BinaryOp::Ne => "!=",
            BinaryOp::And => "&&",
            BinaryOp::Or => "||",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AssignOp {
    Assign,
    Add,
    Sub,
    Mul,
    Div,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A numeric literal (RSL has only floats).
    Number(f64),
    /// A string literal, escapes resolved and adjacent literals joined.
    Str(String),
    Ident(String),
    /// `base[index]`: an array element — or, as the first argument of a
    /// texture-family call, the channel selection `"map"[1]`.
    Index {
        base: Box<Expr>,
        index: Box<Expr>,
    },
    /// `name(args)`, including built-ins, texture calls and message-passing
    /// functions such as `surface("Kd", x)`.
    Call {
        name: Ident,
        args: Vec<Expr>,
    },
    Unary {
        op: UnaryOp,
        operand: Box<Expr>,
    },
    Binary {
        op: BinaryOp,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
    },
    /// `cond ? a : b`
    Ternary {
        cond: Box<Expr>,
        then: Box<Expr>,
        otherwise: Box<Expr>,
    },
    /// `target op= value` (an expression in RSL, as in C)
    Assign {
        op: AssignOp,
        target: Box<Expr>,
        value: Box<Expr>,
    },
    /// `type ["space"] expr` — a typecast, a space-qualified constructor or
    /// cast (`point "world" (0,0,1)`, `color "hsv" (h,s,v)`, `float noise(P)`).
    Cast {
        ty: BaseType,
        space: Option<(String, Span)>,
        operand: Box<Expr>,
    },
    /// `base->member`: a member of a struct (RSL 2.0).
    Member {
        base: Box<Expr>,
        member: Ident,
    },
    /// `base->method(args)`: a method of a struct, of the class itself
    /// (`this`) or of another shader (RSL 2.0).
    MethodCall {
        base: Box<Expr>,
        method: Ident,
        args: Vec<Expr>,
    },
    /// `(a, b, c)` or the 16-element matrix literal; a parenthesised single
    /// expression is not a tuple.
    Tuple(Vec<Expr>),
    /// An expression that could not be parsed (already reported).
    Error,
}
