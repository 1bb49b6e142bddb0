//! Primitive variables: a geometric request's parameter list checked against
//! the primitive's value counts per class (rib.md §8.1) and typed by its
//! declarations (rib.md §8.2), or by the shaders that will read them.

use crate::frame::{PrimVar, PrimVars, ShaderInstance, VarClass};
use crate::shaders::{count, param_value, value_type, were};
use sheen_diag::{Diagnostic, Reporter, Span};
use sheen_rib::{standard_declaration, Decl, DeclSource, DeclType, Param};
use std::sync::Arc;

/// How many values each class needs on one primitive (rib.md §8.1): what
/// the scene checks a RIB parameter list against, and what the C interface
/// reads a bare C array by.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClassCounts {
    pub uniform: u64,
    pub varying: u64,
    pub vertex: u64,
    /// `None` where face-varying values mean nothing (points, curves,
    /// blobs).
    pub facevarying: Option<u64>,
}

impl ClassCounts {
    /// Spheres and the other quadrics: one patch with four corners.
    pub const QUADRIC: ClassCounts = ClassCounts { uniform: 1, varying: 4, vertex: 4, facevarying: Some(4) };

    /// One polygon with `n` vertices (a general polygon: all its loops').
    pub fn polygon(n: u64) -> ClassCounts {
        ClassCounts { uniform: 1, varying: n, vertex: n, facevarying: Some(n) }
    }

    /// Faces sharing `points` vertices, with `corners` face corners in all.
    pub fn mesh(faces: u64, points: u64, corners: u64) -> ClassCounts {
        ClassCounts { uniform: faces, varying: points, vertex: points, facevarying: Some(corners) }
    }

    /// Patches: face-varying values sit where the varying ones do.
    pub fn patches(uniform: u64, varying: u64, vertex: u64) -> ClassCounts {
        ClassCounts { uniform, varying, vertex, facevarying: Some(varying) }
    }

    pub fn curves(ncurves: u64, varying: u64, vertex: u64) -> ClassCounts {
        ClassCounts { uniform: ncurves, varying, vertex, facevarying: None }
    }

    /// `Points` (one value per point) and `Blobby` (one per leaf).
    pub fn points(n: u64) -> ClassCounts {
        ClassCounts { uniform: 1, varying: n, vertex: n, facevarying: None }
    }

    /// The values a variable of `class` needs (`None`: the class means
    /// nothing on this primitive).
    pub fn of(&self, class: VarClass) -> Option<u64> {
        match class {
            VarClass::Constant => Some(1),
            VarClass::Uniform => Some(self.uniform),
            VarClass::Varying => Some(self.varying),
            VarClass::Vertex => Some(self.vertex),
            VarClass::FaceVarying | VarClass::FaceVertex => self.facevarying,
        }
    }
}

/// The variables that place a primitive: when one is wrong, the primitive
/// is dropped rather than the variable.
pub(crate) const POSITIONS: [&str; 3] = ["P", "Pw", "Pz"];

/// Checks and converts the parameter list of the primitive `request`.
/// `shaders` type the undeclared names. Returns `None` when a position
/// ("P", "Pw", "Pz") was wrong, which drops the whole primitive (reported).
pub(crate) fn prim_vars<'p>(
    request: &str,
    params: impl Iterator<Item = &'p Param>,
    counts: ClassCounts,
    shaders: &[&Arc<ShaderInstance>],
    reporter: &dyn Reporter,
) -> Option<PrimVars> {
    let mut vars = PrimVars::default();
    for p in params {
        match prim_var(request, p, counts, shaders, reporter) {
            Some(v) => match vars.list.iter_mut().find(|q| q.name == v.name) {
                Some(q) => *q = v,
                None => vars.list.push(v),
            },
            None if POSITIONS.contains(&p.name.as_str()) => return None,
            None => {}
        }
    }
    Some(vars)
}

fn prim_var(
    request: &str,
    p: &Param,
    counts: ClassCounts,
    shaders: &[&Arc<ShaderInstance>],
    reporter: &dyn Reporter,
) -> Option<PrimVar> {
    // The reader drops a standard declaration the values contradict; a
    // shader's parameter may explain them, else the standard one stands.
    let decl = p.decl.or_else(|| shader_declaration(&p.name, shaders, p.span));
    let Some(decl) = decl.or_else(|| standard_declaration(&p.name)) else {
        reporter.report(
            Diagnostic::warning(format!(
                "`{}` on this `{request}` is not declared, and none of its shaders has a parameter of that name; ignoring it",
                p.name
            ))
            .at(p.span)
            .with_note(format!("declare it inline, for example \"varying float {}\"", p.name)),
        );
        return None;
    };
    // An explicit class wins; otherwise the standard token's class, else uniform.
    let class = decl
        .class
        .or_else(|| standard_declaration(&p.name).and_then(|d| d.class))
        .unwrap_or(VarClass::Uniform);
    // PRMan's `mpoint` (a blobby element's reference transformation) has
    // no meaning here yet: the primitive renders without the variable.
    if decl.ty == DeclType::MPoint {
        reporter.report(
            Diagnostic::warning(format!(
                "`{} {}` on this `{request}`: `mpoint` variables (PRMan's per-element reference transformations) are not supported; ignoring it",
                Decl { class: Some(class), ..decl },
                p.name
            ))
            .at(p.span),
        );
        return None;
    }
    // RSL has no hpoint: one is kept as float[4] (x·w y·w z·w w).
    let (ty, array) = match value_type(decl.ty) {
        Some(ty) => (ty, decl.array),
        None => (sheen_rsl::ValueType::Float, Some(4 * decl.array.unwrap_or(1))),
    };
    let strings = decl.ty == DeclType::String;
    let spelled = format!("`{} {}`", Decl { class: Some(class), ..decl }, p.name);
    if p.values.is_strings() != strings && !p.values.is_empty() {
        let (takes, not) = if strings { ("strings", "numbers") } else { ("numbers", "strings") };
        reporter.report(
            Diagnostic::error(format!("{spelled} on this `{request}` takes {takes}, not {not}"))
                .at(p.value_span),
        );
        return None;
    }
    let per_item = decl.item_count();
    let Some(items) = counts.of(class) else {
        reporter.report(
            Diagnostic::error(format!("{spelled}: `{request}` has no face-varying values; ignoring it"))
                .at(p.span),
        );
        return None;
    };
    let expected = items.saturating_mul(per_item);
    let given = p.values.len() as u64;
    // PRMan's blobby examples give one `Cs` for all the leaves; Aqsis uses
    // it for each of them.
    let per_leaf = matches!(class, VarClass::Varying | VarClass::Vertex);
    if request == "Blobby" && per_leaf && items > 1 && given == per_item && !strings {
        reporter.report(
            Diagnostic::warning(format!(
                "{spelled} on this `{request}` needs {} ({items} × {per_item}), but {} given: the one value is used for every leaf, as Aqsis uses it",
                count(expected, strings),
                were(given)
            ))
            .at_labelled(p.value_span, count(given, strings)),
        );
        return Some(PrimVar {
            name: p.name.clone(),
            class: VarClass::Constant,
            ty,
            array,
            data: param_value(&p.values),
        });
    }
    if given != expected {
        let why = if per_item == 1 { String::new() } else { format!(" ({items} × {per_item})") };
        reporter.report(
            Diagnostic::error(format!(
                "{spelled} on this `{request}` needs {}{why}, but {} given",
                count(expected, strings),
                were(given)
            ))
            .at_labelled(p.value_span, count(given, strings)),
        );
        return None;
    }
    Some(PrimVar { name: p.name.clone(), class, ty, array, data: param_value(&p.values) })
}

/// The type an undeclared variable gets from the first shader that has a
/// parameter of its name, as if declared there without a class.
fn shader_declaration(name: &str, shaders: &[&Arc<ShaderInstance>], at: Span) -> Option<Decl> {
    let (_, info) = shaders.iter().find_map(|s| s.program.param(name))?;
    use sheen_rsl::ValueType as V;
    let ty = match info.ty.base {
        V::Float => DeclType::Float,
        V::String => DeclType::String,
        V::Color => DeclType::Color,
        V::Point => DeclType::Point,
        V::Vector => DeclType::Vector,
        V::Normal => DeclType::Normal,
        V::Matrix => DeclType::Matrix,
    };
    Some(Decl { class: None, ty, array: info.ty.array, source: DeclSource::Declared(at) })
}
