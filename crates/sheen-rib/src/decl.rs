//! Declarations: what a parameter-list token means (rib.md §1.2).
//!
//! A token is typed by an inline declaration (`"uniform float Kd"`), by an
//! earlier `Declare`, or by the standard tokens RenderMan predeclares; the
//! [`Dictionary`] holds the last two for the rest of the stream.

use sheen_diag::Span;
use std::collections::HashMap;
use std::fmt;

/// The storage class of a primitive variable (rib.md §8.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VarClass {
    Constant,
    Uniform,
    Varying,
    Vertex,
    FaceVarying,
    FaceVertex,
}

impl VarClass {
    pub fn name(self) -> &'static str {
        match self {
            VarClass::Constant => "constant",
            VarClass::Uniform => "uniform",
            VarClass::Varying => "varying",
            VarClass::Vertex => "vertex",
            VarClass::FaceVarying => "facevarying",
            VarClass::FaceVertex => "facevertex",
        }
    }

    fn from_word(w: &str) -> Option<VarClass> {
        Some(match w {
            "constant" => VarClass::Constant,
            "uniform" => VarClass::Uniform,
            "varying" => VarClass::Varying,
            "vertex" => VarClass::Vertex,
            "facevarying" => VarClass::FaceVarying,
            "facevertex" => VarClass::FaceVertex,
            _ => return None,
        })
    }
}

/// The value type of a declaration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DeclType {
    Float,
    Integer,
    String,
    Color,
    Point,
    Vector,
    Normal,
    HPoint,
    Matrix,
    /// PRMan's `mpoint`: a point given as a 4×4 transformation (a blobby
    /// element's reference frame, for `"vertex mpoint Pref"`), 16 numbers.
    MPoint,
}

impl DeclType {
    pub fn name(self) -> &'static str {
        match self {
            DeclType::Float => "float",
            DeclType::Integer => "integer",
            DeclType::String => "string",
            DeclType::Color => "color",
            DeclType::Point => "point",
            DeclType::Vector => "vector",
            DeclType::Normal => "normal",
            DeclType::HPoint => "hpoint",
            DeclType::Matrix => "matrix",
            DeclType::MPoint => "mpoint",
        }
    }

    fn from_word(w: &str) -> Option<DeclType> {
        Some(match w {
            "float" => DeclType::Float,
            "integer" | "int" => DeclType::Integer,
            // 3Delight's exporters declare a co-shader handle parameter
            // `"shader name"`; its value is the handle, a string.
            "string" | "shader" => DeclType::String,
            "color" => DeclType::Color,
            "point" => DeclType::Point,
            "vector" => DeclType::Vector,
            "normal" => DeclType::Normal,
            "hpoint" => DeclType::HPoint,
            "matrix" => DeclType::Matrix,
            "mpoint" => DeclType::MPoint,
            _ => return None,
        })
    }

    /// Numbers (or strings) per item: colours have 3 components (no
    /// `ColorSamples` yet).
    pub fn components(self) -> usize {
        match self {
            DeclType::Float | DeclType::Integer | DeclType::String => 1,
            DeclType::Color | DeclType::Point | DeclType::Vector | DeclType::Normal => 3,
            DeclType::HPoint => 4,
            DeclType::Matrix | DeclType::MPoint => 16,
        }
    }
}

/// Where a declaration came from; consumers trust a declaration the user
/// wrote more than one RenderMan supplies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeclSource {
    /// Written into the token itself: `"uniform float Kd"`.
    Inline,
    /// Made by the `Declare` request at this span.
    Declared(Span),
    /// One of the tokens RenderMan predeclares (`P`, `Cs`, `Kd`, `from`, …).
    Standard,
}

/// `[class] type ['[' n ']']`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Decl {
    /// `None` when the declaration has no class word; the consumer applies
    /// its default (uniform for shader parameters, rib.md §8.2 for the
    /// standard primitive variables).
    pub class: Option<VarClass>,
    pub ty: DeclType,
    pub array: Option<u32>,
    pub source: DeclSource,
}

impl Decl {
    /// Numbers (or strings) per item: components × array length.
    pub fn item_count(&self) -> u64 {
        self.ty.components() as u64 * self.array.unwrap_or(1) as u64
    }
}

impl fmt::Display for Decl {
    /// The declaration as RIB spells it: `varying float[2]`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(c) = self.class {
            write!(f, "{} ", c.name())?;
        }
        f.write_str(self.ty.name())?;
        if let Some(n) = self.array {
            write!(f, "[{n}]")?;
        }
        Ok(())
    }
}

/// Parses a declaration. With `with_name` it is an inline declaration and
/// must end in the parameter's name, which is returned; otherwise (the second
/// argument of `Declare`) there must be nothing after the type.
pub fn parse_declaration(text: &str, with_name: bool) -> Result<(Decl, Option<String>), String> {
    let spaced = text.replace('[', " [ ").replace(']', " ] ");
    let mut words = spaced.split_whitespace().peekable();
    let class = words.peek().and_then(|w| VarClass::from_word(w));
    if class.is_some() {
        words.next();
    }
    let Some(ty_word) = words.next() else {
        return Err(format!("the declaration `{text}` has no type"));
    };
    let Some(ty) = DeclType::from_word(ty_word) else {
        return Err(format!("`{ty_word}` is not a type, in the declaration `{text}`"));
    };
    let mut array = None;
    let bracketed = |words: &mut std::iter::Peekable<std::str::SplitWhitespace<'_>>| {
        words.next();
        let n = words.next().and_then(|w| w.parse::<u32>().ok()).filter(|&n| n > 0);
        if n.is_none() || words.next() != Some("]") {
            return Err(format!(
                "the array length in the declaration `{text}` must be a positive integer in brackets"
            ));
        }
        Ok(n)
    };
    if words.peek() == Some(&"[") {
        array = bracketed(&mut words)?;
    }
    let name = if with_name {
        match words.next() {
            Some(n) if n != "[" && n != "]" => Some(n.to_string()),
            _ => return Err(format!("the declaration `{text}` has no parameter name")),
        }
    } else {
        None
    };
    // C's spelling, `float name[2]`, which the peers take as `float[2] name`.
    if name.is_some() && array.is_none() && words.peek() == Some(&"[") {
        array = bracketed(&mut words)?;
    }
    if words.next().is_some() {
        return Err(format!("the declaration `{text}` has unexpected words at the end"));
    }
    Ok((Decl { class, ty, array, source: DeclSource::Inline }, name))
}

/// Whether an inline declaration that parsed spells its array length after
/// the name, as C does (`float name[2]`), rather than after the type.
pub(crate) fn array_after_name(text: &str) -> bool {
    text.trim_end().ends_with(']')
}

/// Whether a token string carries an inline declaration (more than one word).
pub(crate) fn is_inline_declaration(token: &str) -> bool {
    token.contains(|c: char| c.is_whitespace() || c == '[')
}

/// The tokens RenderMan predeclares: the standard primitive variables
/// (rib.md §8.2) and the parameters of the standard shaders and of
/// `Projection`/`Display` as ri.h declares them.
const STANDARD_TOKENS: &[(&str, &str)] = &[
    ("P", "vertex point"),
    ("Pz", "vertex float"),
    ("Pw", "vertex hpoint"),
    ("N", "varying normal"),
    ("Np", "uniform normal"),
    ("Cs", "varying color"),
    ("Os", "varying color"),
    ("s", "varying float"),
    ("t", "varying float"),
    ("st", "varying float[2]"),
    ("width", "varying float"),
    ("constantwidth", "constant float"),
    ("Ka", "uniform float"),
    ("Kd", "uniform float"),
    ("Ks", "uniform float"),
    ("Kr", "uniform float"),
    ("Km", "uniform float"),
    ("roughness", "uniform float"),
    ("specularcolor", "uniform color"),
    ("texturename", "uniform string"),
    ("intensity", "uniform float"),
    ("lightcolor", "uniform color"),
    ("from", "uniform point"),
    ("to", "uniform point"),
    ("coneangle", "uniform float"),
    ("conedeltaangle", "uniform float"),
    ("beamdistribution", "uniform float"),
    ("amplitude", "uniform float"),
    ("mindistance", "uniform float"),
    ("maxdistance", "uniform float"),
    ("distance", "uniform float"),
    ("background", "uniform color"),
    ("fov", "uniform float"),
    ("origin", "uniform integer[2]"),
];

/// The token dictionary of one RIB stream: `Declare`d names over the
/// standard ones.
#[derive(Clone, Debug)]
pub struct Dictionary {
    map: HashMap<String, Decl>,
}

impl Default for Dictionary {
    fn default() -> Dictionary {
        let map = STANDARD_TOKENS
            .iter()
            .filter_map(|(name, text)| {
                let (decl, _) = parse_declaration(text, false).ok()?;
                Some((name.to_string(), Decl { source: DeclSource::Standard, ..decl }))
            })
            .collect();
        Dictionary { map }
    }
}

impl Dictionary {
    pub fn get(&self, name: &str) -> Option<&Decl> {
        self.map.get(name)
    }

    pub fn declare(&mut self, name: &str, decl: Decl) {
        self.map.insert(name.to_string(), decl);
    }
}

/// The declaration RenderMan gives a standard token (`P`, `st`, `Kd`, …),
/// if `name` is one.
pub fn standard_declaration(name: &str) -> Option<Decl> {
    static STANDARD: std::sync::OnceLock<Dictionary> = std::sync::OnceLock::new();
    STANDARD.get_or_init(Dictionary::default).get(name).copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> String {
        match parse_declaration(text, true) {
            Ok((d, n)) => format!("{d} {}", n.unwrap_or_default()),
            Err(e) => e,
        }
    }

    #[test]
    fn inline_declarations() {
        assert_eq!(parse("uniform float Kd"), "uniform float Kd");
        assert_eq!(parse("varying color Cs"), "varying color Cs");
        assert_eq!(parse("float[2] st"), "float[2] st");
        assert_eq!(parse("float [ 2 ]st"), "float[2] st");
        assert_eq!(parse("constant string texname"), "constant string texname");
        assert_eq!(parse("  facevarying   int  ids "), "facevarying integer ids");
        assert_eq!(parse("vertex hpoint Pw"), "vertex hpoint Pw");
        assert_eq!(parse("float filterwidth[2]"), "float[2] filterwidth");
        assert_eq!(parse("uniform point p [ 3 ] "), "uniform point[3] p");
        assert!(array_after_name("float filterwidth[2]") && !array_after_name("float[2] st"));
    }

    #[test]
    fn bad_declarations() {
        assert_eq!(parse("uniform flaot Kd"), "`flaot` is not a type, in the declaration `uniform flaot Kd`");
        assert_eq!(parse("uniform"), "the declaration `uniform` has no type");
        assert_eq!(parse("float[2] a[2]"), "the declaration `float[2] a[2]` has unexpected words at the end");
        assert_eq!(
            parse("float a[x]"),
            "the array length in the declaration `float a[x]` must be a positive integer in brackets"
        );
        assert_eq!(
            parse("float[0] a"),
            "the array length in the declaration `float[0] a` must be a positive integer in brackets"
        );
        assert_eq!(
            parse("float[x] a"),
            "the array length in the declaration `float[x] a` must be a positive integer in brackets"
        );
        assert_eq!(parse("float"), "the declaration `float` has no parameter name");
        assert_eq!(parse("float a b"), "the declaration `float a b` has unexpected words at the end");
        assert!(parse_declaration("float a", false).is_err());
        assert!(parse_declaration("uniform color", false).is_ok());
    }

    #[test]
    fn standard_tokens_are_all_valid() {
        let d = Dictionary::default();
        assert_eq!(d.map.len(), STANDARD_TOKENS.len());
        let p = d.get("P").unwrap();
        assert_eq!(
            (p.class, p.ty, p.source),
            (Some(VarClass::Vertex), DeclType::Point, DeclSource::Standard)
        );
        assert_eq!(d.get("st").unwrap().array, Some(2));
        assert_eq!(d.get("st").unwrap().item_count(), 2);
    }
}
