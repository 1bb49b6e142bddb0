//! C token–value lists to typed parameter lists.
//!
//! A C value is a bare pointer, so each one's length is worked out before it
//! is read: the token's declaration (inline, `RiDeclare`d, the shader's own
//! for a shader parameter, the ones Sheen knows for options and attributes,
//! or standard) gives numbers per item, and the class gives items — one
//! for shader, option and attribute parameters, the primitive's count per
//! class (rib.md §8.1) for primitive variables.

use crate::state::{Context, Problem, State, RIE_BADTOKEN, RIE_MISSINGDATA, RIE_RANGE};
use sheen_diag::{FileId, Span};
use sheen_rib::{
    parse_declaration, standard_declaration, Decl, DeclSource, DeclType, Param, ParamList, Values, VarClass,
};
use sheen_rsl::ValueType;
use sheen_scene::ClassCounts;
use std::ffi::{c_char, c_void, CStr};

/// Whose parameters these are.
#[derive(Clone, Copy, Debug)]
pub enum Owner<'a> {
    /// A shader's (`RiSurface`, `RiLightSource`, …): undeclared names take
    /// the shader's own parameter types.
    Shader(&'a str),
    /// `RiOption`, `RiAttribute` (by name), `RiDisplay`, `RiHider`, … : the
    /// parameters Sheen knows there are typed.
    Request(&'a str),
    /// A primitive's variables.
    Primitive(ClassCounts),
}

/// Option, attribute and request parameters Sheen knows, with their types
/// (a C program need not declare these).
const KNOWN: &[(&str, &str, &str)] = &[
    ("searchpath", "shader", "string"),
    ("searchpath", "texture", "string"),
    ("searchpath", "archive", "string"),
    ("searchpath", "procedural", "string"),
    ("searchpath", "display", "string"),
    ("searchpath", "resource", "string"),
    ("limits", "bucketsize", "integer[2]"),
    ("limits", "gridsize", "integer"),
    ("limits", "eyesplits", "integer"),
    ("limits", "texturememory", "integer"),
    ("limits", "loopiterations", "integer"),
    ("limits", "othreshold", "color"),
    ("limits", "zthreshold", "color"),
    ("statistics", "endofframe", "integer"),
    ("statistics", "filename", "string"),
    ("trace", "maxdepth", "integer"),
    ("trace", "bias", "float"),
    ("trace", "maxdiffusedepth", "integer"),
    ("trace", "maxspeculardepth", "integer"),
    ("trace", "displacements", "integer"),
    ("trace", "samplemotion", "integer"),
    ("identifier", "name", "string"),
    ("displacementbound", "sphere", "float"),
    ("displacementbound", "coordinatesystem", "string"),
    ("visibility", "camera", "integer"),
    ("visibility", "trace", "integer"),
    ("visibility", "transmission", "integer"),
    ("visibility", "diffuse", "integer"),
    ("visibility", "specular", "integer"),
    ("visibility", "photon", "integer"),
    ("dice", "binary", "integer"),
    ("dice", "rasterorient", "integer"),
    ("cull", "backfacing", "integer"),
    ("cull", "hidden", "integer"),
    ("light", "shadows", "string"),
    ("shadow", "bias", "float"),
    ("shadow", "bias0", "float"),
    ("shadow", "bias1", "float"),
    ("display", "quantize", "float[4]"),
    ("display", "dither", "float"),
    ("display", "compression", "string"),
    ("hider", "jitter", "integer"),
    ("hider", "depthfilter", "string"),
    ("hider", "samplemotion", "integer"),
    ("texture", "compression", "string"),
    ("texture", "resize", "string"),
    ("texture", "fov", "float"),
];

/// A C string, `None` for NULL. Bytes that are not UTF-8 are replaced.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string.
pub unsafe fn text(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        Some(CStr::from_ptr(p).to_string_lossy().into_owned())
    }
}

/// `n` values from `p`, or the problem with them.
///
/// # Safety
/// `p` is NULL or points to at least `n` values.
pub unsafe fn slice<'a, T>(request: &str, what: &str, p: *const T, n: i64) -> Result<&'a [T], Problem> {
    if n < 0 {
        return Err(Problem::error(
            RIE_RANGE,
            format!("{request}: {what} cannot be {n} long; the call is ignored"),
        ));
    }
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(Problem::error(
            RIE_MISSINGDATA,
            format!(
                "{request}: {what} is NULL where {} needed; the call is ignored",
                if n == 1 { "1 value is".to_string() } else { format!("{n} values are") }
            ),
        ));
    }
    Ok(std::slice::from_raw_parts(p, n as usize))
}

/// `n` C strings from `p`.
///
/// # Safety
/// As [`slice`], each element NULL or a C string.
pub unsafe fn strings(
    request: &str,
    what: &str,
    p: *const *const c_char,
    n: i64,
) -> Result<Vec<String>, Problem> {
    let list = slice(request, what, p, n)?;
    list.iter()
        .map(|&s| {
            text(s).ok_or_else(|| {
                Problem::error(
                    RIE_MISSINGDATA,
                    format!("{request}: a string of {what} is NULL; the call is ignored"),
                )
            })
        })
        .collect()
}

fn decl_of(ty: ValueType, array: Option<u32>) -> Decl {
    let ty = match ty {
        ValueType::Float => DeclType::Float,
        ValueType::String => DeclType::String,
        ValueType::Color => DeclType::Color,
        ValueType::Point => DeclType::Point,
        ValueType::Vector => DeclType::Vector,
        ValueType::Normal => DeclType::Normal,
        ValueType::Matrix => DeclType::Matrix,
    };
    Decl { class: None, ty, array, source: DeclSource::Standard }
}

/// How a token is typed, and whether the written RIB names its type.
enum Typed {
    /// Written into the token, or `RiDeclare`d: the RIB says so inline.
    Declared(Decl, String),
    /// Standard, known, or the shader's own: the RIB writes the bare name.
    Implied(Decl, String),
}

fn type_token(
    ctx: &mut Context,
    st: &State,
    request: &str,
    owner: Owner,
    token: &str,
) -> Result<Typed, Problem> {
    let is_inline = token.contains(|c: char| c.is_whitespace() || c == '[');
    if is_inline {
        return match parse_declaration(token, true) {
            Ok((d, Some(name))) => Ok(Typed::Declared(d, name)),
            Ok((_, None)) => unreachable!("an inline declaration has a name"),
            Err(e) => Err(Problem::error(RIE_BADTOKEN, format!("{request}: {e}; the parameter is ignored"))),
        };
    }
    if let Some(d) = st.declared(token) {
        return Ok(Typed::Declared(d, token.to_string()));
    }
    match owner {
        Owner::Shader(name) => {
            if let Some(program) = ctx.shader(name) {
                if let Some((_, info)) = program.param(token) {
                    return Ok(Typed::Implied(decl_of(info.ty.base, info.ty.array), token.to_string()));
                }
            }
        }
        Owner::Request(name) => {
            if let Some((_, _, text)) = KNOWN.iter().find(|(r, t, _)| *r == name && *t == token) {
                if let Ok((d, _)) = parse_declaration(text, false) {
                    return Ok(Typed::Implied(d, token.to_string()));
                }
            }
        }
        Owner::Primitive(_) => {}
    }
    if let Some(d) = standard_declaration(token) {
        return Ok(Typed::Implied(d, token.to_string()));
    }
    Err(Problem::error(
        RIE_BADTOKEN,
        format!(
            "{request}: unknown token `{token}`: declare it with RiDeclare(\"{token}\", \"uniform float\") or inline \
             (\"uniform float {token}\"); the parameter is ignored"
        ),
    ))
}

/// The parameter list of a C call. Bad parameters are reported and left out.
///
/// # Safety
/// `tokens` and `parms` are NULL or hold `n` pointers each; each value
/// points to at least as many values as its declaration says.
pub unsafe fn param_list(
    ctx: &mut Context,
    st: &mut State,
    request: &str,
    owner: Owner,
    n: i32,
    tokens: *const *const c_char,
    parms: *const *const c_void,
) -> ParamList {
    let mut list = ParamList::default();
    if n <= 0 {
        return list;
    }
    let (tokens, parms) = match (
        slice(request, "the token array", tokens, n as i64),
        slice(request, "the value array", parms, n as i64),
    ) {
        (Ok(t), Ok(p)) => (t, p),
        (Err(e), _) | (_, Err(e)) => {
            st.problems.push(e);
            return list;
        }
    };
    let span = Span::new(FileId(u32::MAX), 0, 0);
    for (&t, &v) in tokens.iter().zip(parms) {
        let Some(token) = text(t) else {
            st.problems.push(Problem::error(
                RIE_MISSINGDATA,
                format!("{request}: a token is NULL; the parameter is ignored"),
            ));
            continue;
        };
        let (decl, name, inline) = match type_token(ctx, st, request, owner, &token) {
            Ok(Typed::Declared(d, name)) => (d, name, true),
            Ok(Typed::Implied(d, name)) => (d, name, false),
            Err(p) => {
                st.problems.push(p);
                continue;
            }
        };
        let items = match owner {
            Owner::Primitive(counts) => {
                let class = decl.class.unwrap_or(VarClass::Uniform);
                match counts.of(class) {
                    Some(n) => n,
                    None => {
                        st.problems.push(Problem::error(
                            RIE_BADTOKEN,
                            format!("{request}: `{name}` is {}, which this primitive has no values for; the parameter is ignored", class.name()),
                        ));
                        continue;
                    }
                }
            }
            _ => 1,
        };
        let count = items.saturating_mul(decl.item_count());
        if count > i32::MAX as u64 {
            st.problems.push(Problem::error(
                RIE_RANGE,
                format!("{request}: `{name}` would need {count} values; the parameter is ignored"),
            ));
            continue;
        }
        let what = format!("the value of `{name}`");
        let values = match decl.ty {
            DeclType::String => {
                strings(request, &what, v as *const *const c_char, count as i64).map(Values::Strings)
            }
            DeclType::Integer => {
                slice(request, &what, v as *const i32, count as i64).map(|s| Values::Ints(s.to_vec()))
            }
            _ => slice(request, &what, v as *const f32, count as i64).map(|s| Values::Floats(s.to_vec())),
        };
        let values = match values {
            Ok(v) => v,
            Err(mut p) => {
                p.message = p.message.replace("the call is ignored", "the parameter is ignored");
                st.problems.push(p);
                continue;
            }
        };
        let decl = if inline {
            Some(Decl {
                source: if decl.source == DeclSource::Inline {
                    DeclSource::Inline
                } else {
                    DeclSource::Declared(span)
                },
                ..decl
            })
        } else {
            None
        };
        list.list.push(Param { name, decl, values, span, value_span: span });
    }
    list
}
