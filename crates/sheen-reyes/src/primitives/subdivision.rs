//! `SubdivisionMesh "catmull-clark"` (rib.md §8.7): the control mesh is
//! subdivided a number of times (Catmull–Clark, with semi-sharp creases,
//! corners, holes and the interpolated boundary of the tags), every vertex
//! is then moved to its limit position, and the quads that result are
//! rendered as a polygon mesh (`mesh.rs`) with smooth normals. The steps
//! (one to six) are as many as make the quads about eight micropolygons
//! across where the mesh comes nearest the eye: their corners lie on the
//! limit surface and their flat faces within a small fraction of a
//! micropolygon of it. Vertex variables are subdivided like "P", varying
//! and facevarying ones linearly, uniform ones are their face's.
//!
//! Without "interpolateboundary" the limit surface does not reach the
//! control mesh's boundary: faces with a vertex on it are not rendered
//! (they still shape their neighbours), as for a B-spline patch mesh.

use crate::dice::scale::Scale;
use crate::dice::surface::Surface;
use crate::dice::vars::{Class, Counts, Spaces, Target, Vars};
use crate::primitives::mesh::{FaceProblems, Faces, Mesh, MeshPiece};
use sheen_math::Vec3;
use sheen_scene::{PrimVars, SubdivisionTag};
use sheen_shade::Global;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Maps keyed by vertex indices and pairs of them. Their keys are small
/// integers the mesh itself numbers, so a multiplicative hash does (the
/// default SipHash was most of the time spent finding a level's edges).
type IndexMap<K, V> = HashMap<K, V, BuildHasherDefault<IndexHasher>>;

#[derive(Default)]
struct IndexHasher(u64);

impl Hasher for IndexHasher {
    fn finish(&self) -> u64 {
        // The table indexes by the low bits: fold the high ones in.
        self.0 ^ (self.0 >> 29)
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }

    fn write_u32(&mut self, v: u32) {
        self.write_u64(v as u64);
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(26) ^ v).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
}

/// Subdivision steps before the limit projection, at least and at most.
const STEPS: (usize, usize) = (1, 6);
/// The wanted side of a subdivided quad, in micropolygon sides on screen.
const QUAD_SIDE: f32 = 8.0;
/// Most faces after subdivision; bigger meshes take fewer steps.
const MAX_FACES: usize = 2_000_000;
/// A sharpness at least this is infinitely sharp.
const INFINITELY_SHARP: f32 = 10.0;

/// One level of the mesh being subdivided.
#[derive(Clone, Debug, Default)]
struct Level {
    /// Faces as runs of `verts` (`start[f] .. start[f + 1]`).
    start: Vec<usize>,
    verts: Vec<u32>,
    /// Per face: the control face it came from, and whether it renders.
    origin: Vec<u32>,
    shown: Vec<bool>,
    /// Per vertex: its position and vertex-class values (`stride` floats
    /// each, P first), its varying values (`varying_stride`).
    data: Vec<f32>,
    varying: Vec<f32>,
    /// Per face corner (as `verts`): the facevarying values.
    facevarying: Vec<f32>,
    /// Edge sharpness by vertex pair, and vertex (corner) sharpness.
    creases: IndexMap<(u32, u32), f32>,
    corners: IndexMap<u32, f32>,
}

/// Floats per vertex of each kind of data.
#[derive(Clone, Copy, Debug)]
struct Strides {
    vertex: usize,
    varying: usize,
    facevarying: usize,
}

/// An edge of a level: its ends, its faces and its sharpness.
#[derive(Clone, Debug)]
struct Edge {
    a: u32,
    b: u32,
    faces: Vec<u32>,
    sharpness: f32,
}

fn key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// What a `SubdivisionMesh` request asks for.
pub(crate) struct Request<'a> {
    pub scheme: &'a str,
    /// Vertices per face, then every face's vertex indices.
    pub nverts: &'a [u32],
    pub verts: &'a [u32],
    pub tags: &'a [SubdivisionTag],
    pub vars: &'a PrimVars,
}

/// The subdivision mesh as a polygon mesh; `Err` says why it cannot be
/// rendered.
pub(crate) fn build(
    Request { scheme, nverts, verts, tags, vars }: Request,
    orientation: f32,
    scale: Scale,
    shading_rate: f32,
    spaces: &Spaces,
    problems: &mut Vec<String>,
) -> Result<Vec<Box<dyn Surface>>, String> {
    let p = vars.floats("P").unwrap_or(&[]);
    if p.len() % 3 != 0 || p.is_empty() {
        return Err(format!("has {} values in \"P\"; it needs three per vertex; it is skipped", p.len()));
    }
    let n = p.len() / 3;
    let corners: u64 = nverts.iter().map(|&c| c as u64).sum();
    if corners != verts.len() as u64 {
        return Err(format!(
            "has {} vertex indices where its faces need {corners}; it is skipped",
            verts.len()
        ));
    }
    if nverts.iter().any(|&c| c < 3) {
        return Err("has a face with fewer than three vertices; it is skipped".into());
    }
    if verts.iter().any(|&v| v as usize >= n) {
        return Err("has vertex indices out of range; it is skipped".into());
    }
    let smooth = match scheme {
        "catmull-clark" => true,
        "bilinear" => false,
        other => {
            problems.push(format!(
                "uses the scheme \"{other}\", which is not supported; it is rendered as Catmull–Clark"
            ));
            true
        }
    };
    let counts = Counts { uniform: nverts.len(), varying: n, vertex: n, facevarying: verts.len() };
    let vars = Vars::new(vars, counts, spaces, problems);
    let m = &spaces.object_to_camera;
    let camera: Vec<Vec3> =
        p.chunks_exact(3).map(|c| m.transform_point(Vec3::new(c[0], c[1], c[2]))).collect();
    if !camera.iter().all(|q| q.is_finite()) {
        return Err("has a vertex that is not a finite number; it is skipped".into());
    }
    let of = |class: Class| vars.list.iter().filter(move |v| v.class == class);
    let strides = Strides {
        vertex: 3 + of(Class::Vertex).map(|v| v.components).sum::<usize>(),
        varying: of(Class::Varying).map(|v| v.components).sum(),
        facevarying: of(Class::FaceVarying).map(|v| v.components).sum(),
    };
    let interleave = |class: Class, items: usize, first: Option<&[Vec3]>| -> Vec<f32> {
        let mut out = Vec::new();
        for k in 0..items {
            if let Some(p) = first {
                out.extend_from_slice(&p[k].to_array());
            }
            for v in of(class) {
                out.extend_from_slice(v.item(k));
            }
        }
        out
    };
    let mut start = vec![0];
    for &c in nverts {
        start.push(start.last().unwrap() + c as usize);
    }
    let mut level = Level {
        start,
        verts: verts.to_vec(),
        origin: (0..nverts.len() as u32).collect(),
        shown: vec![true; nverts.len()],
        data: interleave(Class::Vertex, n, Some(&camera)),
        varying: interleave(Class::Varying, n, None),
        facevarying: interleave(Class::FaceVarying, verts.len(), None),
        creases: IndexMap::default(),
        corners: IndexMap::default(),
    };
    let boundary = apply_tags(&mut level, tags, problems);
    // Open edges (on one face, or on more than two) are creases, so that
    // every rule has what it needs.
    let open: Vec<Edge> = edges_of(&level).into_iter().filter(|e| e.faces.len() != 2).collect();
    for e in &open {
        level.creases.insert(key(e.a, e.b), INFINITELY_SHARP);
    }
    match boundary {
        Boundary::None => {
            let mut on_boundary = vec![false; n];
            for e in &open {
                on_boundary[e.a as usize] = true;
                on_boundary[e.b as usize] = true;
            }
            for f in 0..level.origin.len() {
                if level.verts[level.start[f]..level.start[f + 1]].iter().any(|&v| on_boundary[v as usize]) {
                    level.shown[f] = false;
                }
            }
        }
        Boundary::EdgesAndCorners => {
            // A boundary vertex on only one face is a corner of the mesh.
            let mut faces_at = vec![0u32; n];
            for &v in &level.verts {
                faces_at[v as usize] += 1;
            }
            for e in &open {
                for v in [e.a, e.b] {
                    if faces_at[v as usize] == 1 {
                        level.corners.insert(v, INFINITELY_SHARP);
                    }
                }
            }
        }
        Boundary::Edges => {}
    }
    // As many steps as make the quads about QUAD_SIDE micropolygons across
    // where the mesh is nearest (each step halves them), while the faces
    // fit in MAX_FACES.
    let camera = &camera;
    let longest = (0..level.origin.len())
        .flat_map(|f| {
            let vs = &level.verts[level.start[f]..level.start[f + 1]];
            (0..vs.len())
                .map(move |k| (camera[vs[k] as usize] - camera[vs[(k + 1) % vs.len()] as usize]).length())
        })
        .fold(0.0f32, f32::max);
    let nearest = camera.iter().map(|p| p.z).fold(f32::INFINITY, f32::min);
    let pixels = longest * scale.at(nearest) / (QUAD_SIDE * shading_rate.sqrt());
    let mut steps = if smooth { (pixels.max(1.0).log2().ceil() as usize).clamp(STEPS.0, STEPS.1) } else { 0 };
    while steps > 0 && level.origin.len() * 4usize.pow(steps as u32) > MAX_FACES {
        steps -= 1;
    }
    for _ in 0..steps {
        level = subdivide(&level, strides);
    }
    if steps > 0 {
        level.data = limit(&level, strides);
    }
    // The quads that render, and the mesh of them.
    let (mut sizes, mut corner_verts, mut corner_index, mut faces) = (vec![], vec![], vec![], vec![]);
    for f in 0..level.origin.len() {
        if !level.shown[f] {
            continue;
        }
        let (s, t) = (level.start[f], level.start[f + 1]);
        sizes.push((t - s) as u32);
        corner_verts.extend_from_slice(&level.verts[s..t]);
        corner_index.extend(s..t);
        faces.push(level.origin[f]);
    }
    if sizes.is_empty() {
        return Ok(vec![]);
    }
    let points: Vec<Vec3> =
        level.data.chunks_exact(strides.vertex).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
    let mut out = Vars::default();
    let (mut at_vertex, mut at_varying, mut at_fv) = (3, 0, 0);
    for v in &vars.list {
        let (values, class) = match v.class {
            Class::Vertex => {
                let values = gather(&level.data, strides.vertex, at_vertex, v.components, points.len());
                at_vertex += v.components;
                (values, Class::Vertex)
            }
            Class::Varying => {
                let values = gather(&level.varying, strides.varying, at_varying, v.components, points.len());
                at_varying += v.components;
                (values, Class::Vertex)
            }
            Class::FaceVarying => {
                let all =
                    gather(&level.facevarying, strides.facevarying, at_fv, v.components, level.verts.len());
                at_fv += v.components;
                let shown = corner_index
                    .iter()
                    .flat_map(|&c| all[c * v.components..(c + 1) * v.components].to_vec())
                    .collect();
                (shown, Class::FaceVarying)
            }
            Class::Uniform => {
                (faces.iter().flat_map(|&f| v.item(f as usize).to_vec()).collect(), Class::Uniform)
            }
            Class::Constant => (v.values.clone(), Class::Constant),
        };
        out.push(v.target.clone(), v.components, class, values);
    }
    if !out.has(Global::N) {
        out.push(Target::Global(Global::N), 3, Class::Vertex, vertex_normals(&points, &level, orientation));
    }
    let mut bad = FaceProblems::default();
    let faces = Faces { loops_per_face: None, loop_sizes: &sizes, verts: &corner_verts };
    let mesh = Mesh::build(points, out, &faces, &mut bad);
    bad.report(problems);
    Ok(mesh.map(MeshPiece::whole).into_iter().collect())
}

/// Floats `at .. at + width` of every `stride`-float item.
fn gather(data: &[f32], stride: usize, at: usize, width: usize, items: usize) -> Vec<f32> {
    (0..items).flat_map(|k| data[k * stride + at..k * stride + at + width].iter().copied()).collect()
}

/// How the mesh's boundary is treated ("interpolateboundary").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Boundary {
    None,
    EdgesAndCorners,
    Edges,
}

/// Reads the tags into holes, creases and corners.
fn apply_tags(level: &mut Level, tags: &[SubdivisionTag], problems: &mut Vec<String>) -> Boundary {
    let mut boundary = Boundary::None;
    for tag in tags {
        match tag.name.as_str() {
            "hole" => {
                for &f in &tag.ints {
                    if let Some(shown) = usize::try_from(f).ok().and_then(|f| level.shown.get_mut(f)) {
                        *shown = false;
                    }
                }
            }
            "crease" => {
                let s = tag.floats.first().copied().unwrap_or(INFINITELY_SHARP);
                for w in tag.ints.windows(2) {
                    if let (Ok(a), Ok(b)) = (u32::try_from(w[0]), u32::try_from(w[1])) {
                        level.creases.insert(key(a, b), s.max(0.0));
                    }
                }
            }
            "corner" => {
                for (k, &v) in tag.ints.iter().enumerate() {
                    let s = tag.floats.get(k).or(tag.floats.first()).copied().unwrap_or(INFINITELY_SHARP);
                    if let Ok(v) = u32::try_from(v) {
                        level.corners.insert(v, s.max(0.0));
                    }
                }
            }
            "interpolateboundary" => {
                boundary = match tag.ints.first() {
                    Some(0) => Boundary::None,
                    Some(2) => Boundary::Edges,
                    _ => Boundary::EdgesAndCorners,
                };
            }
            other => problems.push(format!("has the tag \"{other}\", which is not supported; it is ignored")),
        }
    }
    boundary
}

/// The edges of a level, each with its faces and sharpness.
fn edges_of(level: &Level) -> Vec<Edge> {
    let mut index: IndexMap<(u32, u32), usize> = IndexMap::default();
    let mut edges: Vec<Edge> = vec![];
    for f in 0..level.origin.len() {
        let vs = &level.verts[level.start[f]..level.start[f + 1]];
        for k in 0..vs.len() {
            let (a, b) = (vs[k], vs[(k + 1) % vs.len()]);
            let e = *index.entry(key(a, b)).or_insert_with(|| {
                let sharpness = level.creases.get(&key(a, b)).copied().unwrap_or(0.0);
                edges.push(Edge { a, b, faces: vec![], sharpness });
                edges.len() - 1
            });
            edges[e].faces.push(f as u32);
        }
    }
    edges
}

/// A new vertex as a weighted sum of old ones.
type Stencil = Vec<(u32, f32)>;

fn add(stencil: &mut Stencil, v: u32, w: f32) {
    match stencil.iter_mut().find(|(u, _)| *u == v) {
        Some(s) => s.1 += w,
        None => stencil.push((v, w)),
    }
}

/// One Catmull–Clark step: every n-sided face becomes n quads, its new
/// vertices numbered vertex points first, then edge points, then face
/// points.
fn subdivide(level: &Level, strides: Strides) -> Level {
    let nv = level.data.len() / strides.vertex;
    let nf = level.origin.len();
    let edges = edges_of(level);
    let face_verts = |f: usize| &level.verts[level.start[f]..level.start[f + 1]];
    // Per vertex: its edges and faces.
    let mut vertex_edges: Vec<Vec<usize>> = vec![vec![]; nv];
    let mut vertex_faces: Vec<Vec<usize>> = vec![vec![]; nv];
    for (e, edge) in edges.iter().enumerate() {
        vertex_edges[edge.a as usize].push(e);
        vertex_edges[edge.b as usize].push(e);
    }
    for f in 0..nf {
        for &v in face_verts(f) {
            vertex_faces[v as usize].push(f);
        }
    }
    let face_point = |f: usize, s: &mut Stencil, w: f32| {
        let vs = face_verts(f);
        for &v in vs {
            add(s, v, w / vs.len() as f32);
        }
    };
    // Smooth and sharp rules, blended by sharpness below 1.
    let mut smooth_stencils: Vec<Stencil> = Vec::with_capacity(nv + edges.len() + nf);
    let mut linear: Vec<Stencil> = Vec::with_capacity(nv + edges.len() + nf);
    for v in 0..nv {
        let (es, fs) = (&vertex_edges[v], &vertex_faces[v]);
        let sharp: Vec<&Edge> = es.iter().map(|&e| &edges[e]).filter(|e| e.sharpness > 0.0).collect();
        let corner = level.corners.get(&(v as u32)).copied().unwrap_or(0.0);
        let n = es.len() as f32;
        let mut smooth = Stencil::new();
        if es.is_empty() || fs.is_empty() {
            add(&mut smooth, v as u32, 1.0);
        } else {
            // (F + 2R + (n − 3)·v) / n with F, R the means of the face
            // points and edge midpoints.
            add(&mut smooth, v as u32, (n - 3.0) / n);
            for &f in fs {
                face_point(f, &mut smooth, 1.0 / (n * fs.len() as f32));
            }
            for &e in es {
                add(&mut smooth, edges[e].a, 1.0 / (n * n));
                add(&mut smooth, edges[e].b, 1.0 / (n * n));
            }
        }
        let other = |e: &Edge| if e.a == v as u32 { e.b } else { e.a };
        let (rule, s): (Stencil, f32) = if corner > 0.0 || sharp.len() > 2 {
            (vec![(v as u32, 1.0)], if corner > 0.0 { corner } else { mean(&sharp) })
        } else if sharp.len() == 2 {
            (vec![(v as u32, 0.75), (other(sharp[0]), 0.125), (other(sharp[1]), 0.125)], mean(&sharp))
        } else {
            (vec![], 0.0)
        };
        smooth_stencils.push(blend(smooth, rule, s));
        linear.push(vec![(v as u32, 1.0)]);
    }
    for e in &edges {
        let mut smooth = Stencil::new();
        let mid = vec![(e.a, 0.5), (e.b, 0.5)];
        if e.faces.len() == 2 {
            add(&mut smooth, e.a, 0.25);
            add(&mut smooth, e.b, 0.25);
            for &f in &e.faces {
                face_point(f as usize, &mut smooth, 0.25);
            }
        } else {
            smooth = mid.clone();
        }
        smooth_stencils.push(blend(smooth, mid.clone(), e.sharpness));
        linear.push(mid);
    }
    for f in 0..nf {
        let mut s = Stencil::new();
        face_point(f, &mut s, 1.0);
        smooth_stencils.push(s.clone());
        linear.push(s);
    }
    let apply = |stencils: &[Stencil], data: &[f32], stride: usize| -> Vec<f32> {
        let mut out = vec![0.0; stencils.len() * stride];
        for (k, s) in stencils.iter().enumerate() {
            for &(v, w) in s {
                for c in 0..stride {
                    out[k * stride + c] += w * data[v as usize * stride + c];
                }
            }
        }
        out
    };
    let edge_of: IndexMap<(u32, u32), usize> =
        edges.iter().enumerate().map(|(k, e)| (key(e.a, e.b), k)).collect();
    let mut next = Level {
        data: apply(&smooth_stencils, &level.data, strides.vertex),
        varying: apply(&linear, &level.varying, strides.varying),
        start: vec![0],
        ..Level::default()
    };
    let (ev, fv) = (nv as u32, (nv + edges.len()) as u32);
    let fvs = strides.facevarying;
    for f in 0..nf {
        let vs = face_verts(f);
        let base = level.start[f];
        let n = vs.len();
        let mean_fv: Vec<f32> = (0..fvs)
            .map(|c| (0..n).map(|k| level.facevarying[(base + k) * fvs + c]).sum::<f32>() / n as f32)
            .collect();
        for k in 0..n {
            let (prev, here, after) = (vs[(k + n - 1) % n], vs[k], vs[(k + 1) % n]);
            let e_after = ev + edge_of[&key(here, after)] as u32;
            let e_before = ev + edge_of[&key(prev, here)] as u32;
            next.verts.extend_from_slice(&[here, e_after, fv + f as u32, e_before]);
            next.start.push(next.verts.len());
            next.origin.push(level.origin[f]);
            next.shown.push(level.shown[f]);
            let at = |j: usize, c: usize| level.facevarying[(base + j % n) * fvs + c];
            for c in 0..fvs {
                next.facevarying.push(at(k, c));
            }
            for c in 0..fvs {
                next.facevarying.push(0.5 * (at(k, c) + at(k + 1, c)));
            }
            next.facevarying.extend_from_slice(&mean_fv);
            for c in 0..fvs {
                next.facevarying.push(0.5 * (at(k + n - 1, c) + at(k, c)));
            }
        }
    }
    // Creases halve onto the edge's two halves, one level softer.
    for (k, e) in edges.iter().enumerate() {
        if e.sharpness > 0.0 {
            let s = if e.sharpness >= INFINITELY_SHARP { e.sharpness } else { e.sharpness - 1.0 };
            if s > 0.0 {
                next.creases.insert(key(e.a, ev + k as u32), s);
                next.creases.insert(key(e.b, ev + k as u32), s);
            }
        }
    }
    for (&v, &s) in &level.corners {
        let s = if s >= INFINITELY_SHARP { s } else { s - 1.0 };
        if s > 0.0 {
            next.corners.insert(v, s);
        }
    }
    next
}

fn mean(edges: &[&Edge]) -> f32 {
    edges.iter().map(|e| e.sharpness).sum::<f32>() / edges.len().max(1) as f32
}

/// The smooth rule, the sharp one at sharpness ≥ 1, and a mix between.
fn blend(smooth: Stencil, sharp: Stencil, s: f32) -> Stencil {
    if s <= 0.0 || sharp.is_empty() {
        return smooth;
    }
    if s >= 1.0 {
        return sharp;
    }
    let mut out = Stencil::new();
    for (v, w) in smooth {
        add(&mut out, v, w * (1.0 - s));
    }
    for (v, w) in sharp {
        add(&mut out, v, w * s);
    }
    out
}

/// Every vertex moved to its limit position: for a smooth vertex of
/// valence n, (n²·v + 4·Σ edge neighbours + Σ diagonal neighbours) /
/// (n(n + 5)); on a crease (e₀ + 4v + e₁)/6; a corner stays.
fn limit(level: &Level, strides: Strides) -> Vec<f32> {
    let nv = level.data.len() / strides.vertex;
    let edges = edges_of(level);
    let mut vertex_edges: Vec<Vec<usize>> = vec![vec![]; nv];
    for (e, edge) in edges.iter().enumerate() {
        vertex_edges[edge.a as usize].push(e);
        vertex_edges[edge.b as usize].push(e);
    }
    let mut diagonal: Vec<Vec<u32>> = vec![vec![]; nv];
    for f in 0..level.origin.len() {
        let vs = &level.verts[level.start[f]..level.start[f + 1]];
        if vs.len() == 4 {
            for k in 0..4 {
                diagonal[vs[k] as usize].push(vs[(k + 2) % 4]);
            }
        }
    }
    let mut out = level.data.clone();
    let s = strides.vertex;
    for v in 0..nv {
        let es = &vertex_edges[v];
        let other = |e: &Edge| if e.a == v as u32 { e.b } else { e.a };
        let sharp: Vec<&Edge> = es.iter().map(|&e| &edges[e]).filter(|e| e.sharpness >= 1.0).collect();
        let corner = level.corners.get(&(v as u32)).is_some_and(|&c| c >= 1.0);
        let stencil: Stencil = if corner || sharp.len() > 2 || es.is_empty() {
            continue;
        } else if sharp.len() == 2 {
            vec![(v as u32, 4.0 / 6.0), (other(sharp[0]), 1.0 / 6.0), (other(sharp[1]), 1.0 / 6.0)]
        } else if diagonal[v].len() == es.len() {
            let n = es.len() as f32;
            let d = n * (n + 5.0);
            let mut st = vec![(v as u32, n * n / d)];
            st.extend(es.iter().map(|&e| (other(&edges[e]), 4.0 / d)));
            st.extend(diagonal[v].iter().map(|&u| (u, 1.0 / d)));
            st
        } else {
            continue;
        };
        for c in 0..s {
            out[v * s + c] = stencil.iter().map(|&(u, w)| w * level.data[u as usize * s + c]).sum();
        }
    }
    out
}

/// Per vertex, the mean of its faces' normals (by the faces' winding),
/// turned by the primitive's orientation.
fn vertex_normals(points: &[Vec3], level: &Level, orientation: f32) -> Vec<f32> {
    let mut n = vec![Vec3::ZERO; points.len()];
    for f in 0..level.origin.len() {
        let vs = &level.verts[level.start[f]..level.start[f + 1]];
        let normal = crate::primitives::triangulate::newell(points, vs);
        for &v in vs {
            n[v as usize] += normal;
        }
    }
    n.iter().flat_map(|q| (q.normalize() * orientation).to_array()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::quadric::tests::spaces;
    use sheen_math::Matrix;
    use sheen_rsl::{ParamValue, ValueType};
    use sheen_scene::{PrimVar, VarClass};

    /// A cube of side 2 about the origin, faces wound outward.
    pub(crate) fn cube() -> (Vec<f32>, Vec<u32>, Vec<u32>) {
        let p: Vec<f32> = (0..8)
            .flat_map(|k| {
                [(k & 1) as f32 * 2.0 - 1.0, (k >> 1 & 1) as f32 * 2.0 - 1.0, (k >> 2) as f32 * 2.0 - 1.0]
            })
            .collect();
        let faces = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        (p, vec![4; 6], faces.iter().flatten().copied().collect())
    }

    fn level_of(p: &[f32], nverts: &[u32], verts: &[u32]) -> Level {
        let mut start = vec![0];
        for &c in nverts {
            start.push(start.last().unwrap() + c as usize);
        }
        Level {
            start,
            verts: verts.to_vec(),
            origin: (0..nverts.len() as u32).collect(),
            shown: vec![true; nverts.len()],
            data: p.to_vec(),
            ..Level::default()
        }
    }

    #[test]
    fn a_subdivided_cube_rounds_toward_its_limit() {
        let (p, n, v) = cube();
        let strides = Strides { vertex: 3, varying: 0, facevarying: 0 };
        let mut level = level_of(&p, &n, &v);
        for _ in 0..3 {
            level = subdivide(&level, strides);
        }
        assert_eq!(level.origin.len(), 6 * 64);
        let limit = limit(&level, strides);
        // The limit surface of a cube is a rounded box inside it: no point
        // reaches the faces (distance 1), none comes within 0.75 of the
        // centre.
        let radii: Vec<f32> =
            limit.chunks(3).map(|c| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()).collect();
        let (lo, hi) = radii.iter().fold((f32::INFINITY, 0.0f32), |(a, b), &r| (a.min(r), b.max(r)));
        assert!(lo > 0.75 && hi < 1.0, "{lo} {hi}");
        // The first corner's limit: valence 3, on the diagonal.
        let c = &limit[0..3];
        assert!((c[0] - c[1]).abs() < 1e-6 && (c[1] - c[2]).abs() < 1e-6);
    }

    #[test]
    fn creases_and_corners_keep_their_shape() {
        // A flat square of 2 × 2 quads with an infinitely sharp crease
        // along its middle row bent up: the crease stays a straight line
        // in the limit, and tagged corners stay put.
        let p: Vec<f32> = (0..9)
            .flat_map(|k| [(k % 3) as f32, (k / 3) as f32, if k / 3 == 1 { 1.0 } else { 0.0 }])
            .collect();
        let verts = [0, 1, 4, 3, 1, 2, 5, 4, 3, 4, 7, 6, 4, 5, 8, 7];
        let tags = vec![
            SubdivisionTag { name: "crease".into(), ints: vec![3, 4, 5], floats: vec![10.0] },
            SubdivisionTag { name: "interpolateboundary".into(), ints: vec![], floats: vec![] },
        ];
        let vars = PrimVars {
            list: vec![PrimVar {
                name: "P".into(),
                class: VarClass::Vertex,
                ty: ValueType::Point,
                array: None,
                data: ParamValue::Floats(p),
            }],
        };
        let mut problems = vec![];
        let request =
            Request { scheme: "catmull-clark", nverts: &[4; 4], verts: &verts, tags: &tags, vars: &vars };
        let s =
            build(request, 1.0, Scale::fixed(100.0), 1.0, &spaces(Matrix::IDENTITY), &mut problems).unwrap();
        assert!(problems.is_empty(), "{problems:?}");
        assert_eq!(s.len(), 1);
        let b = s[0].bound();
        // The boundary is interpolated: x and y reach 0 and 2; the crease
        // keeps z = 1 at its ends' limit (x = 0 and 2 at y = 1).
        assert!(b.min.x.abs() < 1e-5 && (b.max.x - 2.0).abs() < 1e-5, "{b:?}");
        assert!((b.max.z - 1.0).abs() < 1e-5, "{b:?}");
    }

    #[test]
    fn bad_meshes_are_refused_and_odd_tags_reported() {
        let (p, n, v) = cube();
        let vars = PrimVars {
            list: vec![PrimVar {
                name: "P".into(),
                class: VarClass::Vertex,
                ty: ValueType::Point,
                array: None,
                data: ParamValue::Floats(p),
            }],
        };
        let mut bad = v.clone();
        bad[3] = 99;
        let request = Request { scheme: "catmull-clark", nverts: &n, verts: &bad, tags: &[], vars: &vars };
        let e = build(request, 1.0, Scale::fixed(100.0), 1.0, &spaces(Matrix::IDENTITY), &mut vec![]);
        assert_eq!(e.err().unwrap(), "has vertex indices out of range; it is skipped");
        let mut problems = vec![];
        let tag = SubdivisionTag { name: "vertexedit".into(), ints: vec![], floats: vec![] };
        let hole =
            SubdivisionTag { name: "hole".into(), ints: vec![0, 1, 2, 3, 4, 5, -3, 70], floats: vec![] };
        let tags = [tag, hole];
        let request = Request { scheme: "loop", nverts: &n, verts: &v, tags: &tags, vars: &vars };
        let s =
            build(request, 1.0, Scale::fixed(100.0), 1.0, &spaces(Matrix::IDENTITY), &mut problems).unwrap();
        assert!(s.is_empty(), "every face is a hole");
        assert_eq!(
            problems,
            [
                "uses the scheme \"loop\", which is not supported; it is rendered as Catmull–Clark",
                "has the tag \"vertexedit\", which is not supported; it is ignored",
            ]
        );
    }
}
