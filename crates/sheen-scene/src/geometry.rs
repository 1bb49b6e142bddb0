//! Geometric primitives (rib.md §8): each request's positional arguments
//! checked (counts that must agree, indices in range, knots, basis steps),
//! its primitive variables counted per class for that primitive (§8.1),
//! and the result a [`Geometry`] record. A mistake in the arguments or in a
//! position drops the primitive; a mistake in another variable drops the
//! variable. Either is one error.

use crate::frame::*;
use crate::primvars::ClassCounts;
use crate::scene::Scene;
use crate::teapot::TEAPOT;
use sheen_rib::{BlobbyArgs, Loc, NuPatchArgs, ParamList, SubdivisionArgs};
use sheen_rsl::{ParamValue, ValueType};

/// A positional argument that is wrong (its index) and why; the index
/// `REQUEST` points at the request itself.
type Checked<T> = Result<T, (usize, String)>;

const REQUEST: usize = usize::MAX;

impl Scene<'_> {
    /// Reports a failed check at its argument.
    fn checked<T>(&self, r: Checked<T>, at: Loc) -> Option<T> {
        r.map_err(|(arg, message)| {
            let span = if arg == REQUEST { at.request } else { at.arg(arg) };
            self.error(message, span)
        })
        .ok()
    }

    /// A wrap mode (positional argument `arg`): "periodic" (true) or
    /// "nonperiodic"; "nowrap", which some exporters write and the peers
    /// read as "nonperiodic", is taken so with a warning.
    fn wrap_mode(&self, request: &str, arg: usize, mode: &str, at: Loc) -> Option<bool> {
        if mode == "nowrap" {
            self.warn(
                format!("`{request}` wrap `nowrap` is not RenderMan's; read as \"nonperiodic\""),
                at.arg(arg),
            );
            return Some(false);
        }
        self.checked(wrap(request, arg, mode), at)
    }

    pub(crate) fn make_quadric(
        &mut self,
        request: &'static str,
        params: &ParamList,
        at: Loc,
        make: impl FnOnce(PrimVars) -> Geometry,
    ) {
        let Some(slot) = self.primitive_slot(request, at) else { return };
        let g = self.vars(request, params, ClassCounts::QUADRIC).map(make);
        self.add_primitive(slot, g, at);
    }

    pub(crate) fn make_polygon(&mut self, params: &ParamList, at: Loc) {
        let Some(slot) = self.primitive_slot("Polygon", at) else { return };
        let g = self.polygon_geometry(params, at);
        self.add_primitive(slot, g, at);
    }

    fn polygon_geometry(&self, params: &ParamList, at: Loc) -> Option<Geometry> {
        let n = self.checked(point_count("Polygon", params), at)?;
        if n < 3 {
            let p = params.get("P").or_else(|| params.get("Pw"))?;
            self.error(
                format!(
                    "\"{}\" of this `Polygon` has {}; a polygon needs at least 3 vertices",
                    p.name,
                    p.values.describe()
                ),
                p.value_span,
            );
            return None;
        }
        let vars = self.polygon_vars("Polygon", params, ClassCounts::polygon(n))?;
        Some(Geometry::Polygon { vars })
    }

    pub(crate) fn make_general_polygon(&mut self, nvertices: &[i32], params: &ParamList, at: Loc) {
        let Some(slot) = self.primitive_slot("GeneralPolygon", at) else { return };
        let g = self.general_polygon_geometry(nvertices, params, at);
        self.add_primitive(slot, g, at);
    }

    fn general_polygon_geometry(&self, nvertices: &[i32], params: &ParamList, at: Loc) -> Option<Geometry> {
        const R: &str = "GeneralPolygon";
        let loops = self.checked(sizes(R, 0, nvertices, 3, "loop", "vertices"), at)?;
        if loops.is_empty() {
            self.error("`GeneralPolygon` needs at least one loop", at.arg(0));
            return None;
        }
        let total = sum(&loops);
        let n = self.checked(point_count(R, params), at)?;
        if n != total {
            self.error(
                format!("\"P\" of this `GeneralPolygon` has {n} points, but its loops have {total} vertices"),
                params.get("P").or_else(|| params.get("Pw")).map_or(at.request, |p| p.value_span),
            );
            return None;
        }
        let vars = self.polygon_vars(R, params, ClassCounts::polygon(total))?;
        Some(Geometry::GeneralPolygon { loops, vars })
    }

    pub(crate) fn make_points_polygons(
        &mut self,
        nvertices: &[i32],
        vertices: &[i32],
        params: &ParamList,
        at: Loc,
    ) {
        let Some(slot) = self.primitive_slot("PointsPolygons", at) else { return };
        let g = self.points_polygons_geometry(nvertices, vertices, params, at);
        self.add_primitive(slot, g, at);
    }

    fn points_polygons_geometry(
        &self,
        nvertices: &[i32],
        vertices: &[i32],
        params: &ParamList,
        at: Loc,
    ) -> Option<Geometry> {
        const R: &str = "PointsPolygons";
        let nverts = self.checked(sizes(R, 0, nvertices, 3, "polygon", "vertices"), at)?;
        let verts = self.checked(indices(R, (1, "vertices"), vertices, ("nvertices", sum(&nverts))), at)?;
        let points = self.checked(points_referenced(R, 1, &verts, params), at)?;
        let counts = ClassCounts::mesh(nverts.len() as u64, points, verts.len() as u64);
        let vars = self.polygon_vars(R, params, counts)?;
        Some(Geometry::PointsPolygons { nverts, verts, vars })
    }

    pub(crate) fn make_points_general_polygons(
        &mut self,
        nloops: &[i32],
        nvertices: &[i32],
        vertices: &[i32],
        params: &ParamList,
        at: Loc,
    ) {
        let Some(slot) = self.primitive_slot("PointsGeneralPolygons", at) else { return };
        let g = self.points_general_polygons_geometry(nloops, nvertices, vertices, params, at);
        self.add_primitive(slot, g, at);
    }

    fn points_general_polygons_geometry(
        &self,
        nloops: &[i32],
        nvertices: &[i32],
        vertices: &[i32],
        params: &ParamList,
        at: Loc,
    ) -> Option<Geometry> {
        const R: &str = "PointsGeneralPolygons";
        let nloops = self.checked(sizes(R, 0, nloops, 1, "polygon", "loops"), at)?;
        let loops = sum(&nloops);
        if nvertices.len() as u64 != loops {
            let message = format!(
                "`nvertices` of this `{R}` has {} loops, but `nloops` adds up to {loops}",
                nvertices.len()
            );
            self.error(message, at.arg(1));
            return None;
        }
        let nverts = self.checked(sizes(R, 1, nvertices, 3, "loop", "vertices"), at)?;
        let verts = self.checked(indices(R, (2, "vertices"), vertices, ("nvertices", sum(&nverts))), at)?;
        let points = self.checked(points_referenced(R, 2, &verts, params), at)?;
        let counts = ClassCounts::mesh(nloops.len() as u64, points, verts.len() as u64);
        let vars = self.polygon_vars(R, params, counts)?;
        Some(Geometry::PointsGeneralPolygons { nloops, nverts, verts, vars })
    }

    /// The variables of a polygon primitive, which must have "P" (or "Pw",
    /// turned into "P": polygons are not rational).
    fn polygon_vars(&self, request: &str, params: &ParamList, counts: ClassCounts) -> Option<PrimVars> {
        let mut vars = self.vars(request, params, counts)?;
        if vars.get("P").is_none() {
            // "P" or "Pw" was there (checked before), and was not dropped.
            let pw = vars.list.iter().position(|v| v.name == "Pw")?;
            let pw = vars.list.remove(pw);
            let ParamValue::Floats(h) = &pw.data else { return None };
            if h.chunks(4).any(|c| c[3] == 0.0) {
                let span = params.get("Pw").map(|p| p.value_span)?;
                self.error(format!("\"Pw\" of this `{request}` has a vertex with weight 0"), span);
                return None;
            }
            let points = h.chunks(4).flat_map(|c| [c[0] / c[3], c[1] / c[3], c[2] / c[3]]).collect();
            vars.list.insert(
                0,
                PrimVar {
                    name: "P".into(),
                    class: VarClass::Vertex,
                    ty: ValueType::Point,
                    array: None,
                    data: ParamValue::Floats(points),
                },
            );
        }
        Some(vars)
    }

    pub(crate) fn make_patch(&mut self, kind: &str, params: &ParamList, at: Loc) {
        let Some(slot) = self.primitive_slot("Patch", at) else { return };
        let g = self.patch_geometry(kind, params, at);
        self.add_primitive(slot, g, at);
    }

    fn patch_geometry(&self, kind: &str, params: &ParamList, at: Loc) -> Option<Geometry> {
        let kind = self.checked(patch_kind("Patch", kind), at)?;
        let vertices = match kind {
            PatchKind::Bilinear => 4,
            PatchKind::Bicubic => 16,
        };
        let vars = self.positioned_vars(
            "Patch",
            params,
            ClassCounts::patches(1, 4, vertices),
            &["P", "Pw", "Pz"],
            at,
        )?;
        Some(Geometry::Patch { kind, vars })
    }

    /// `Geometry "teapot"`: the Utah teapot (see [`TEAPOT`]) in the current
    /// space, its meshes Bézier whatever the current `Basis`; the
    /// parameter list is not used. Not in a motion block, whose samples
    /// are one primitive each.
    pub(crate) fn make_teapot(&mut self, at: Loc) {
        if self.motion.is_some() {
            self.error("`Geometry \"teapot\"` cannot be a sample of a motion block; ignoring it", at.request);
            return;
        }
        let saved = self.state.attributes.clone();
        let bezier = (CubicBasis::BEZIER, CubicBasis::BEZIER);
        if saved.basis != bezier {
            std::sync::Arc::make_mut(&mut self.state.attributes).basis = bezier;
        }
        for (nu, nv, points) in TEAPOT {
            let Some(slot) = self.primitive_slot("Geometry", at) else { break };
            let p = PrimVar {
                name: "P".into(),
                class: VarClass::Vertex,
                ty: ValueType::Point,
                array: None,
                data: ParamValue::Floats(points.to_vec()),
            };
            let g = Geometry::PatchMesh {
                kind: PatchKind::Bicubic,
                nu,
                uperiodic: false,
                nv,
                vperiodic: false,
                vars: PrimVars { list: vec![p] },
            };
            self.add_primitive(slot, Some(g), at);
        }
        self.state.attributes = saved;
    }

    pub(crate) fn make_patch_mesh(
        &mut self,
        kind: &str,
        u: (i32, &str),
        v: (i32, &str),
        params: &ParamList,
        at: Loc,
    ) {
        let Some(slot) = self.primitive_slot("PatchMesh", at) else { return };
        let g = self.patch_mesh_geometry(kind, u, v, params, at);
        self.add_primitive(slot, g, at);
    }

    fn patch_mesh_geometry(
        &self,
        kind: &str,
        (nu, uwrap): (i32, &str),
        (nv, vwrap): (i32, &str),
        params: &ParamList,
        at: Loc,
    ) -> Option<Geometry> {
        const R: &str = "PatchMesh";
        let kind = self.checked(patch_kind(R, kind), at)?;
        let uperiodic = self.wrap_mode(R, 2, uwrap, at)?;
        let vperiodic = self.wrap_mode(R, 4, vwrap, at)?;
        let (ub, vb) = self.state.attributes.basis;
        let (nupatch, nuvary) = self.checked(mesh_patches(kind, "u", (1, nu), uperiodic, ub.step), at)?;
        let (nvpatch, nvvary) = self.checked(mesh_patches(kind, "v", (3, nv), vperiodic, vb.step), at)?;
        let counts = ClassCounts::patches(nupatch * nvpatch, nuvary * nvvary, nu as u64 * nv as u64);
        let vars = self.positioned_vars(R, params, counts, &["P", "Pw", "Pz"], at)?;
        Some(Geometry::PatchMesh { kind, nu: nu as u32, uperiodic, nv: nv as u32, vperiodic, vars })
    }

    pub(crate) fn make_nu_patch(&mut self, patch: &NuPatchArgs, params: &ParamList, at: Loc) {
        let Some(slot) = self.primitive_slot("NuPatch", at) else { return };
        let g = self.nu_patch_geometry(patch, params, at);
        self.add_primitive(slot, g, at);
    }

    fn nu_patch_geometry(&self, p: &NuPatchArgs, params: &ParamList, at: Loc) -> Option<Geometry> {
        let u = self
            .checked(nurbs_direction("u", (0, p.nu), (1, p.uorder), (2, p.uknot), (3, p.umin, p.umax)), at)?;
        let v = self
            .checked(nurbs_direction("v", (5, p.nv), (6, p.vorder), (7, p.vknot), (8, p.vmin, p.vmax)), at)?;
        for (dir, d, arg) in [("u", &u, 0), ("v", &v, 5)] {
            if let Some(given) = d.reduced_from {
                self.warn(
                    format!(
                        "this `NuPatch` has {n} vertices in {dir}, fewer than its {dir} order {given}; \
                         its {dir} order is reduced to {n}",
                        n = d.n
                    ),
                    at.arg(arg),
                );
            }
        }
        let (nu, uorder, nv, vorder) = (u.n, u.order, v.n, v.order);
        let counts = ClassCounts::patches(
            (1 + nu - uorder) * (1 + nv - vorder),
            (2 + nu - uorder) * (2 + nv - vorder),
            nu * nv,
        );
        let vars = self.positioned_vars("NuPatch", params, counts, &["P", "Pw"], at)?;
        Some(Geometry::NuPatch {
            nu: nu as u32,
            uorder: uorder as u32,
            uknot: u.knots,
            umin: p.umin,
            umax: p.umax,
            nv: nv as u32,
            vorder: vorder as u32,
            vknot: v.knots,
            vmin: p.vmin,
            vmax: p.vmax,
            vars,
        })
    }

    pub(crate) fn make_subdivision_mesh(&mut self, mesh: &SubdivisionArgs, params: &ParamList, at: Loc) {
        let Some(slot) = self.primitive_slot("SubdivisionMesh", at) else { return };
        let g = self.subdivision_geometry(mesh, params, at);
        self.add_primitive(slot, g, at);
    }

    fn subdivision_geometry(&self, m: &SubdivisionArgs, params: &ParamList, at: Loc) -> Option<Geometry> {
        const R: &str = "SubdivisionMesh";
        let scheme = match m.scheme {
            s @ ("catmull-clark" | "loop" | "bilinear") => s,
            other => {
                self.warn(
                    format!("unknown subdivision scheme `{other}`; expected \"catmull-clark\", \"loop\" or \"bilinear\"; using \"catmull-clark\""),
                    at.arg(0),
                );
                "catmull-clark"
            }
        };
        let nverts = self.checked(sizes(R, 1, m.nvertices, 3, "face", "vertices"), at)?;
        if scheme == "loop" {
            if let Some(i) = nverts.iter().position(|&n| n != 3) {
                self.error(
                    format!("face {i} of this `SubdivisionMesh` has {} vertices; the \"loop\" scheme needs triangles", nverts[i]),
                    at.arg(1),
                );
                return None;
            }
        }
        let verts = self.checked(indices(R, (2, "vertices"), m.vertices, ("nvertices", sum(&nverts))), at)?;
        let points = self.checked(points_referenced(R, 2, &verts, params), at)?;
        let tags = self.checked(subdivision_tags(m, nverts.len(), points), at)?;
        let tags = tags
            .into_iter()
            .filter_map(|t| match t {
                Ok((tag, warning)) => {
                    if let Some(message) = warning {
                        self.warn(message, at.arg(3));
                    }
                    tag
                }
                Err((arg, message)) => {
                    self.error(message, at.arg(arg));
                    None
                }
            })
            .collect();
        let counts = ClassCounts::mesh(nverts.len() as u64, points, verts.len() as u64);
        let vars = self.positioned_vars(R, params, counts, &["P"], at)?;
        Some(Geometry::SubdivisionMesh { scheme: scheme.to_string(), nverts, verts, tags, vars })
    }

    pub(crate) fn make_points(&mut self, params: &ParamList, at: Loc) {
        let Some(slot) = self.primitive_slot("Points", at) else { return };
        let g = self.checked(point_count("Points", params), at).and_then(|n| {
            let vars = self.positioned_vars("Points", params, ClassCounts::points(n), &["P"], at)?;
            Some(Geometry::Points { vars })
        });
        self.add_primitive(slot, g, at);
    }

    pub(crate) fn make_curves(
        &mut self,
        kind: &str,
        nvertices: &[i32],
        wrap: &str,
        params: &ParamList,
        at: Loc,
    ) {
        let Some(slot) = self.primitive_slot("Curves", at) else { return };
        let g = self.curves_geometry(kind, nvertices, wrap, params, at);
        self.add_primitive(slot, g, at);
    }

    fn curves_geometry(
        &self,
        kind: &str,
        nvertices: &[i32],
        wrap: &str,
        params: &ParamList,
        at: Loc,
    ) -> Option<Geometry> {
        const R: &str = "Curves";
        let cubic = match kind {
            "linear" => false,
            "cubic" => true,
            other => {
                self.error(
                    format!("unknown curve type `{other}`; expected \"linear\" or \"cubic\""),
                    at.arg(0),
                );
                return None;
            }
        };
        let periodic = self.wrap_mode(R, 2, wrap, at)?;
        let step = self.state.attributes.basis.1.step;
        let nverts = self.checked(curve_sizes(nvertices, cubic, periodic, step), at)?;
        let segments: u64 = nverts.iter().map(|&n| curve_segments(n as u64, cubic, periodic, step)).sum();
        let varying = if periodic { segments } else { segments + nverts.len() as u64 };
        let counts = ClassCounts::curves(nverts.len() as u64, varying, sum(&nverts));
        let vars = self.positioned_vars(R, params, counts, &["P"], at)?;
        Some(Geometry::Curves { cubic, nverts, periodic, vars })
    }

    pub(crate) fn make_blobby(&mut self, b: &BlobbyArgs, params: &ParamList, at: Loc) {
        let Some(slot) = self.primitive_slot("Blobby", at) else { return };
        let g = self.checked(blobby_code(b), at).and_then(|(nleaf, miscount)| {
            if let Some(message) = miscount {
                self.warn(message, at.arg(0));
            }
            let vars = self.vars("Blobby", params, ClassCounts::points(nleaf as u64))?;
            Some(Geometry::Blobby {
                nleaf,
                code: b.code.to_vec(),
                floats: b.floats.to_vec(),
                strings: b.strings.to_vec(),
                vars,
            })
        });
        self.add_primitive(slot, g, at);
    }

    /// The variables of a primitive that must have one of `positions`.
    fn positioned_vars(
        &self,
        request: &str,
        params: &ParamList,
        counts: ClassCounts,
        positions: &[&str],
        at: Loc,
    ) -> Option<PrimVars> {
        if !positions.iter().any(|p| params.get(p).is_some()) {
            let names: Vec<String> = positions.iter().map(|p| format!("\"{p}\"")).collect();
            let names = match names.as_slice() {
                [one] => one.clone(),
                [rest @ .., last] => format!("{} or {last}", rest.join(", ")),
                [] => String::new(),
            };
            self.error(format!("`{request}` has no {names} (vertex positions)"), at.request);
            return None;
        }
        self.vars(request, params, counts)
    }
}

fn sum(v: &[u32]) -> u64 {
    v.iter().map(|&n| n as u64).sum()
}

/// The number of points "P" (or "Pw") holds: it must be there and whole.
fn point_count(request: &str, params: &ParamList) -> Checked<u64> {
    let Some(p) = params.get("P").or_else(|| params.get("Pw")) else {
        return Err((REQUEST, format!("`{request}` has no \"P\" (vertex positions)")));
    };
    let per = p.decl.map_or(3, |d| d.item_count()).max(1);
    let n = p.values.len() as u64;
    if p.values.is_strings() || n % per != 0 {
        // Reported by the variable's own check, at its value.
        return Ok(n / per + 1);
    }
    Ok(n / per)
}

/// Sizes that must each be at least `least`: "polygon 2 of this
/// `PointsPolygons` has 2 vertices; a polygon needs at least 3".
fn sizes(request: &str, arg: usize, v: &[i32], least: i32, item: &str, unit: &str) -> Checked<Vec<u32>> {
    match v.iter().position(|&n| n < least) {
        Some(i) => Err((
            arg,
            format!("{item} {i} of this `{request}` has {} {unit}; a {item} needs at least {least}", v[i]),
        )),
        None => Ok(v.iter().map(|&n| n as u32).collect()),
    }
}

/// Vertex indices: as many as the sizes add up to, none negative.
fn indices(
    request: &str,
    (arg, name): (usize, &str),
    v: &[i32],
    (sizes, expected): (&str, u64),
) -> Checked<Vec<u32>> {
    if v.len() as u64 != expected {
        return Err((
            arg,
            format!(
                "`{name}` of this `{request}` has {} indices, but `{sizes}` adds up to {expected}",
                v.len()
            ),
        ));
    }
    match v.iter().find(|&&i| i < 0) {
        Some(i) => {
            Err((arg, format!("`{name}` of this `{request}` holds the index {i}; indices start at 0")))
        }
        None => Ok(v.iter().map(|&i| i as u32).collect()),
    }
}

/// The points a mesh's indices refer to (the largest index + 1), which "P"
/// must have.
fn points_referenced(request: &str, arg: usize, verts: &[u32], params: &ParamList) -> Checked<u64> {
    let points = verts.iter().max().map_or(0, |&m| m as u64 + 1);
    let given = point_count(request, params)?;
    if given < points {
        let name = if params.get("P").is_some() { "P" } else { "Pw" };
        return Err((
            arg,
            format!(
                "`vertices` of this `{request}` refers to point {}, but \"{name}\" has {given} points",
                points - 1
            ),
        ));
    }
    Ok(points)
}

fn patch_kind(request: &str, kind: &str) -> Checked<PatchKind> {
    match kind {
        "bilinear" => Ok(PatchKind::Bilinear),
        "bicubic" => Ok(PatchKind::Bicubic),
        other => {
            Err((0, format!("unknown `{request}` type `{other}`; expected \"bilinear\" or \"bicubic\"")))
        }
    }
}

/// "periodic" (true) or "nonperiodic".
fn wrap(request: &str, arg: usize, wrap: &str) -> Checked<bool> {
    match wrap {
        "periodic" => Ok(true),
        "nonperiodic" => Ok(false),
        other => Err((
            arg,
            format!("unknown `{request}` wrap `{other}`; expected \"periodic\" or \"nonperiodic\""),
        )),
    }
}

/// A patch mesh's patches and varying values in one direction (rib.md
/// §8.1) from its vertex count `n` (positional argument `arg`).
fn mesh_patches(
    kind: PatchKind,
    dir: &str,
    (arg, n): (usize, i32),
    periodic: bool,
    step: u32,
) -> Checked<(u64, u64)> {
    let n64 = n.max(0) as u64;
    let step = step as u64;
    let patches = match (kind, periodic) {
        (PatchKind::Bilinear, false) if n >= 2 => n64 - 1,
        (PatchKind::Bilinear, true) if n >= 2 => n64,
        (PatchKind::Bilinear, _) => {
            return Err((arg, format!("a bilinear `PatchMesh` needs at least 2 vertices in {dir}, not {n}")))
        }
        (PatchKind::Bicubic, false) if n >= 4 && (n64 - 4) % step == 0 => (n64 - 4) / step + 1,
        (PatchKind::Bicubic, true) if n >= 1 && n64 % step == 0 => n64 / step,
        (PatchKind::Bicubic, false) => {
            return Err((arg, format!(
                "a nonperiodic bicubic `PatchMesh` with {dir} step {step} needs 4, {}, {}, … vertices in {dir}, not {n}",
                4 + step,
                4 + 2 * step
            )))
        }
        (PatchKind::Bicubic, true) => {
            return Err((arg, format!(
                "a periodic bicubic `PatchMesh` with {dir} step {step} needs a multiple of {step} vertices in {dir}, not {n}"
            )))
        }
    };
    Ok((patches, if periodic { patches } else { patches + 1 }))
}

/// One direction of a `NuPatch`, checked: its vertex count, order and
/// knots.
struct NurbsDirection {
    n: u64,
    order: u64,
    knots: Vec<f32>,
    /// The order given, when it exceeded the vertex count and was reduced.
    reduced_from: Option<u64>,
}

/// One direction of a `NuPatch` from the arguments (index, value) for n,
/// order, knots and the range. With fewer vertices than its order, the
/// order is reduced to the vertex count (rib.md §8.5) and the knot vector,
/// which was written for the order given, loses the knots it no longer
/// needs equally from both ends (the end one more when their number is odd),
/// so a clamped vector stays clamped.
fn nurbs_direction(
    dir: &str,
    (n_arg, n): (usize, i32),
    (order_arg, order): (usize, i32),
    (knot_arg, knots): (usize, &[f32]),
    (range_arg, min, max): (usize, f32, f32),
) -> Checked<NurbsDirection> {
    if order < 1 {
        return Err((order_arg, format!("`{dir}order` of this `NuPatch` must be at least 1, not {order}")));
    }
    if n < 1 {
        return Err((n_arg, format!("this `NuPatch` needs at least 1 vertex in {dir}, not {n}")));
    }
    let (n, order) = (n as u64, order as u64);
    if knots.len() as u64 != n + order {
        return Err((
            knot_arg,
            format!(
                "`{dir}knot` of this `NuPatch` has {} knots; n{dir} + {dir}order = {}",
                knots.len(),
                n + order
            ),
        ));
    }
    if let Some(i) = knots.windows(2).position(|w| w[1] < w[0]) {
        return Err((
            knot_arg,
            format!(
                "`{dir}knot` of this `NuPatch` decreases: knot {} is {} after {}",
                i + 1,
                knots[i + 1],
                knots[i]
            ),
        ));
    }
    let (order, knots, reduced_from) = if n < order {
        let extra = (order - n) as usize;
        let front = extra / 2;
        (n, knots[front..knots.len() - (extra - front)].to_vec(), Some(order))
    } else {
        (order, knots.to_vec(), None)
    };
    let (lo, hi) = (knots[order as usize - 1], knots[n as usize]);
    if !(min < max && min >= lo && max <= hi) {
        return Err((range_arg, format!(
            "the {dir} range {min} to {max} of this `NuPatch` must be increasing and within its knots' range {lo} to {hi}"
        )));
    }
    Ok(NurbsDirection { n, order, knots, reduced_from })
}

/// Curves' vertex counts for their type and wrap (rib.md §8.10).
fn curve_sizes(v: &[i32], cubic: bool, periodic: bool, step: u32) -> Checked<Vec<u32>> {
    if v.is_empty() {
        return Err((1, "`Curves` needs at least one curve".to_string()));
    }
    let s = step as i32;
    for (i, &n) in v.iter().enumerate() {
        let (ok, needs) = match (cubic, periodic) {
            (false, _) => (n >= 2, "at least 2".to_string()),
            (true, false) => (n >= 4 && (n - 4) % s == 0, format!("4, {}, {}, …", 4 + s, 4 + 2 * s)),
            (true, true) => (n >= s && n % s == 0, format!("a multiple of {s}")),
        };
        if !ok {
            let what = match (cubic, periodic) {
                (false, _) => "a linear curve".to_string(),
                (true, false) => format!("a nonperiodic cubic curve with v step {s}"),
                (true, true) => format!("a periodic cubic curve with v step {s}"),
            };
            return Err((1, format!("curve {i} of this `Curves` has {n} vertices; {what} needs {needs}")));
        }
    }
    Ok(v.iter().map(|&n| n as u32).collect())
}

fn curve_segments(n: u64, cubic: bool, periodic: bool, step: u32) -> u64 {
    match (cubic, periodic) {
        (false, false) => n - 1,
        (false, true) => n,
        (true, false) => (n - 4) / step as u64 + 1,
        (true, true) => n / step as u64,
    }
}

/// A subdivision mesh's tags, each with its arguments (rib.md §8.7). The
/// counts of all of them must agree with `nargs` (else the mesh is
/// dropped); a tag whose own arguments are wrong, or that Sheen does not
/// know, is dropped alone.
fn subdivision_tags(m: &SubdivisionArgs, faces: usize, points: u64) -> Checked<Vec<Checked<CheckedTag>>> {
    const R: &str = "SubdivisionMesh";
    if m.nargs.len() != 2 * m.tags.len() {
        return Err((
            4,
            format!(
                "`nargs` of this `{R}` has {} numbers; it needs 2 per tag, {}",
                m.nargs.len(),
                2 * m.tags.len()
            ),
        ));
    }
    if let Some(n) = m.nargs.iter().find(|&&n| n < 0) {
        return Err((4, format!("`nargs` of this `{R}` holds {n}; counts cannot be negative")));
    }
    let ints: u64 = m.nargs.iter().step_by(2).map(|&n| n as u64).sum();
    let floats: u64 = m.nargs.iter().skip(1).step_by(2).map(|&n| n as u64).sum();
    if ints != m.intargs.len() as u64 {
        return Err((
            5,
            format!("`intargs` of this `{R}` has {} integers, but `nargs` asks for {ints}", m.intargs.len()),
        ));
    }
    if floats != m.floatargs.len() as u64 {
        return Err((
            6,
            format!(
                "`floatargs` of this `{R}` has {} numbers, but `nargs` asks for {floats}",
                m.floatargs.len()
            ),
        ));
    }
    let (mut i, mut f) = (0, 0);
    let mut tags = Vec::with_capacity(m.tags.len());
    for (t, name) in m.tags.iter().enumerate() {
        let (ni, nf) = (m.nargs[2 * t] as usize, m.nargs[2 * t + 1] as usize);
        let tag = SubdivisionTag {
            name: name.clone(),
            ints: m.intargs[i..i + ni].to_vec(),
            floats: m.floatargs[f..f + nf].to_vec(),
        };
        i += ni;
        f += nf;
        tags.push(check_tag(tag, faces, points));
    }
    Ok(tags)
}

/// A tag as checked: kept or dropped (None), with the warning that says
/// so when the tag was read leniently.
type CheckedTag = (Option<SubdivisionTag>, Option<String>);

/// PRMan's tags beyond RI 3.2 that Sheen does not apply: dropped with a
/// warning (a tag of no renderer stays an error).
const PRMAN_TAGS: &[&str] = &[
    "smoothtriangles",
    "facevaryingpropagatecorners",
    "creasemethod",
    "vertexedit",
    "edgeedit",
    "faceedit",
    "stitch",
];

/// One tag's arguments against what its name needs: the faces and
/// vertices it names must be the mesh's. Floats given to `hole` or
/// `interpolateboundary`, which take none, are dropped with a warning, as
/// exporters written for PRMan give one.
fn check_tag(mut tag: SubdivisionTag, faces: usize, points: u64) -> Checked<CheckedTag> {
    let (ni, nf) = (tag.ints.len(), tag.floats.len());
    let name = tag.name.as_str();
    let names = |(one, many): (&str, &str), i: i32, count: u64| {
        let what = if count == 1 { one } else { many };
        format!("the `{name}` tag of this `SubdivisionMesh` names {one} {i}, but the mesh has {count} {what}; ignoring it")
    };
    let mut warning = None;
    if matches!(name, "hole" | "interpolateboundary") && nf != 0 && (name == "hole" || ni <= 1) {
        warning = Some(format!(
            "the `{name}` tag of this `SubdivisionMesh` takes no floats; ignoring its {nf} float{}",
            if nf == 1 { "" } else { "s" }
        ));
        tag.floats.clear();
    }
    let nf = tag.floats.len();
    let needs = |needs: &str| {
        format!("the `{name}` tag of this `SubdivisionMesh` needs {needs}, not {ni} integers and {nf} floats; ignoring it")
    };
    let problem = match name {
        "hole" => tag
            .ints
            .iter()
            .find(|&&i| i < 0 || i as usize >= faces)
            .map(|&i| names(("face", "faces"), i, faces as u64)),
        "crease" if ni < 2 || nf != 1 => Some(needs("at least 2 vertex indices and 1 sharpness")),
        "corner" if ni < 1 || (nf != 1 && nf != ni) => {
            Some(needs("vertex indices and 1 sharpness (or one per vertex)"))
        }
        "crease" | "corner" => tag
            .ints
            .iter()
            .find(|&&i| i < 0 || i as u64 >= points)
            .map(|&i| names(("vertex", "vertices"), i, points)),
        "interpolateboundary" if ni > 1 || nf != 0 => Some(needs("at most 1 integer and no floats")),
        "facevaryinginterpolateboundary" if ni != 1 || nf != 0 => Some(needs("1 integer and no floats")),
        "interpolateboundary" | "facevaryinginterpolateboundary" => None,
        other if PRMAN_TAGS.contains(&other) => {
            return Ok((
                None,
                Some(format!("PRMan's subdivision tag `{other}` is not supported; ignoring it")),
            ))
        }
        other => return Err((3, format!("unknown subdivision tag `{other}`; ignoring it"))),
    };
    match problem {
        Some(message) => Err((3, message)),
        None => Ok((Some(tag), warning)),
    }
}

/// Walks a `Blobby` program (rib.md §8.11): every operand in range and
/// every combining operation referring to results made before it. Returns
/// the number of leaves, which must be `nleaf` — or, with a warning, that
/// number without the plug-in leaves (9000), which add nothing here: Aqsis
/// never counts the code's leaves, and exporters for it leave its plug-in
/// leaves out of `nleaf`.
fn blobby_code(b: &BlobbyArgs) -> Checked<(u32, Option<String>)> {
    const R: &str = "Blobby";
    let code = b.code;
    let (mut pc, mut slots, mut leaves, mut plugins) = (0usize, 0usize, 0u32, 0u32);
    let operand = |pc: usize, k: usize| -> Checked<i32> {
        code.get(pc + k)
            .copied()
            .ok_or((1, format!("the `{R}` code ends in the middle of the instruction at {pc}")))
    };
    let float_range = |pc: usize, start: i32, n: usize| -> Checked<()> {
        let end = start as i64 + n as i64;
        if start < 0 || end > b.floats.len() as i64 {
            return Err((
                2,
                format!(
                    "the `{R}` instruction at {pc} reads floats {start} to {} of {}",
                    end - 1,
                    b.floats.len()
                ),
            ));
        }
        Ok(())
    };
    while pc < code.len() {
        let op = code[pc];
        let len = match op {
            1000..=1002 => {
                let start = operand(pc, 1)?;
                float_range(pc, start, [1, 16, 23][(op - 1000) as usize])?;
                leaves += 1;
                2
            }
            1003 => {
                let (s, start) = (operand(pc, 1)?, operand(pc, 2)?);
                if s < 0 || s as usize >= b.strings.len() {
                    return Err((
                        3,
                        format!("the `{R}` instruction at {pc} reads string {s} of {}", b.strings.len()),
                    ));
                }
                float_range(pc, start, 0)?;
                leaves += 1;
                3
            }
            1004 => {
                let (s, nf, f, ns, s2) =
                    (operand(pc, 1)?, operand(pc, 2)?, operand(pc, 3)?, operand(pc, 4)?, operand(pc, 5)?);
                float_range(pc, f, nf.max(0) as usize)?;
                let strings_end = s2 as i64 + ns as i64;
                if s < 0
                    || s as usize >= b.strings.len()
                    || s2 < 0
                    || ns < 0
                    || strings_end > b.strings.len() as i64
                {
                    return Err((
                        3,
                        format!(
                            "the `{R}` instruction at {pc} reads strings beyond the {} given",
                            b.strings.len()
                        ),
                    ));
                }
                leaves += 1;
                6
            }
            // Aqsis's plugin leaf: its operand count, then that many
            // operands (name, transformation, float and string runs).
            9000 => {
                let n = operand(pc, 1)?;
                if n < 0 || pc + 2 + n as usize > code.len() {
                    return Err((
                        1,
                        format!("the `{R}` instruction at {pc} has {n} operands beyond the code"),
                    ));
                }
                leaves += 1;
                plugins += 1;
                2 + n as usize
            }
            0..=3 => {
                let n = operand(pc, 1)?;
                if n < 0 {
                    return Err((1, format!("the `{R}` instruction at {pc} combines {n} results")));
                }
                for k in 0..n as usize {
                    check_slot(pc, operand(pc, 2 + k)?, slots)?;
                }
                2 + n as usize
            }
            4 | 5 => {
                check_slot(pc, operand(pc, 1)?, slots)?;
                check_slot(pc, operand(pc, 2)?, slots)?;
                3
            }
            6 | 7 => {
                check_slot(pc, operand(pc, 1)?, slots)?;
                2
            }
            other => return Err((1, format!("`{other}` at {pc} is not a `{R}` operation"))),
        };
        slots += 1;
        pc += len;
    }
    let nleaf = b.nleaf;
    if plugins > 0 && nleaf >= 0 && nleaf as u32 == leaves - plugins {
        let message = format!(
            "this `{R}` says it has {nleaf} leaves and its code makes {leaves}: its plug-in leaves are left \
             out of the count, as Aqsis leaves them"
        );
        return Ok((nleaf as u32, Some(message)));
    }
    if nleaf < 0 || leaves != nleaf as u32 {
        return Err((0, format!("this `{R}` says it has {nleaf} leaves, but its code makes {leaves}")));
    }
    Ok((leaves, None))
}

/// A combining operation may only use results made before it.
fn check_slot(pc: usize, slot: i32, made: usize) -> Checked<()> {
    if slot < 0 || slot as usize >= made {
        return Err((
            1,
            format!(
                "the `Blobby` instruction at {pc} uses result {slot}, but only {made} are made before it"
            ),
        ));
    }
    Ok(())
}
