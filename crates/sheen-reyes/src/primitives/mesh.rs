//! Polygon meshes as the renderer holds them: camera-space vertices shared
//! by every face, primitive variables per mesh, face, vertex and face
//! corner, and the faces gathered into lattices of bilinear quads. Convex
//! quads that meet edge to edge in a regular pattern (the usual exported
//! quad mesh) form lattices of many faces, each diced as one grid with the
//! same whole number of micropolygons across every face, so that grid lines
//! run along the faces' edges; every other face is a lattice of one quad —
//! a triangle being a quad whose last two corners coincide — fanned from a
//! convex polygon or cut from a concave one by `triangulate`.
//!
//! All lattices of a mesh live in a few shared arrays; the render-time
//! pieces are ranges of lattices (split in halves until one is left) and
//! then ranges of one lattice's faces, so no face costs an allocation.
//! Quads have straight edges, so neighbouring grids never crack whatever
//! their rates.

use crate::dice::surface::{Dicing, Measure, Place, Seams, Surface, TestPoints, UvRange, View, TEST_SIDE};
use crate::dice::vars::{write_var, Class, Var, Vars};
use crate::primitives::triangulate::{newell, triangulate};
use sheen_math::{Bound3, Vec3};
use sheen_shade::{Global, Grid};
use std::sync::Arc;

/// Most faces along either side of a lattice.
const MAX_LATTICE_SIDE: usize = 32;

/// The faces of a polygon mesh: face f has `loops_per_face[f]` loops
/// (outline first, then holes), their vertex counts in `loop_sizes` in
/// order, and their corners' vertex indices in `verts` in order. The
/// corner's position in `verts` is its facevarying index.
pub(crate) struct Faces<'a> {
    pub loops_per_face: Option<&'a [u32]>,
    pub loop_sizes: &'a [u32],
    pub verts: &'a [u32],
}

/// A mesh's vertices, variables and lattices.
pub(crate) struct Mesh {
    /// Camera-space vertices.
    points: Vec<Vec3>,
    vars: Vars,
    lattices: Vec<Lattice>,
    /// Each lattice's camera-space bound.
    bounds: Vec<Bound3>,
    /// Every lattice's vertex indices, row by row.
    verts: Vec<u32>,
    /// Per lattice face (row by row): its corners' facevarying indices in
    /// the order (0,0), (1,0), (0,1), (1,1), and its face number. Each is
    /// kept only when a variable needs it (facevarying ones the corners,
    /// uniform ones the face numbers): empty otherwise, as they are for
    /// most meshes, which then hold 20 bytes a face less.
    corners: Vec<[u32; 4]>,
    faces: Vec<u32>,
    /// Whether `corners` and `faces` are kept.
    keep_corners: bool,
    keep_faces: bool,
    /// The lattice faces so far.
    face_count: u32,
}

/// `a × b` faces whose (a+1)(b+1) vertices start at `verts` and whose
/// faces start at `faces` in the mesh's arrays.
#[derive(Clone, Copy, Debug)]
struct Lattice {
    a: u32,
    b: u32,
    verts: u32,
    faces: u32,
}

/// What went wrong with some faces, for one warning each.
#[derive(Debug, Default, PartialEq)]
pub(crate) struct FaceProblems {
    pub bad_index: usize,
    pub not_finite: usize,
    pub not_simple: usize,
}

impl FaceProblems {
    pub(crate) fn report(&self, problems: &mut Vec<String>) {
        let mut say = |n: usize, what: [&str; 2], then: [&str; 2]| {
            let one = n == 1;
            let faces = if one { "1 face".to_string() } else { format!("{n} faces") };
            if n > 0 {
                problems.push(format!("has {faces} {}; {}", what[!one as usize], then[!one as usize]));
            }
        };
        let skipped = ["it is skipped", "they are skipped"];
        say(self.bad_index, ["with vertex indices out of range"; 2], skipped);
        say(self.not_finite, ["with vertices that are not finite numbers"; 2], skipped);
        say(
            self.not_simple,
            ["that is not a simple polygon", "that are not simple polygons"],
            ["it is triangulated as well as it can be", "they are triangulated as well as they can be"],
        );
    }
}

impl Mesh {
    /// The mesh of `faces` over camera-space `points`, or `None` when no
    /// face covers any area.
    pub(crate) fn build(
        points: Vec<Vec3>,
        vars: Vars,
        faces: &Faces,
        bad: &mut FaceProblems,
    ) -> Option<Mesh> {
        let needs = |class: Class| vars.list.iter().any(|v| v.class == class);
        let (keep_corners, keep_faces) = (needs(Class::FaceVarying), needs(Class::Uniform));
        let mut mesh = Mesh {
            points,
            vars,
            lattices: vec![],
            bounds: vec![],
            verts: vec![],
            corners: vec![],
            faces: vec![],
            keep_corners,
            keep_faces,
            face_count: 0,
        };
        let npoints = mesh.points.len();
        let nfaces = faces.loops_per_face.map_or(faces.loop_sizes.len(), |l| l.len());
        // Quads for lattices: (face, first corner).
        let mut quads: Vec<(u32, u32)> = Vec::with_capacity(nfaces);
        let (mut first_loop, mut first_corner) = (0usize, 0usize);
        for f in 0..nfaces {
            let nloops = faces.loops_per_face.map_or(1, |l| l[f] as usize);
            let sizes = faces.loop_sizes.get(first_loop..first_loop + nloops).unwrap_or(&[]);
            let count: usize = sizes.iter().map(|&s| s as usize).sum();
            let (start, end) = (first_corner, first_corner + count);
            first_loop += nloops;
            first_corner = end;
            let Some(corner_verts) = faces.verts.get(start..end) else {
                bad.bad_index += 1;
                continue;
            };
            if corner_verts.iter().any(|&v| v as usize >= npoints) {
                bad.bad_index += 1;
                continue;
            }
            if corner_verts.iter().any(|&v| !mesh.points[v as usize].is_finite()) {
                bad.not_finite += 1;
                continue;
            }
            let f = f as u32;
            if nloops == 1 && count == 4 && mesh.convex(corner_verts) {
                quads.push((f, start as u32));
            } else if nloops == 1 && mesh.convex(corner_verts) {
                mesh.add_fan(f, start as u32, corner_verts);
            } else if count >= 3 {
                mesh.add_triangulated(f, start as u32, sizes, corner_verts, bad);
            }
        }
        mesh.add_lattices(&quads, faces.verts);
        (!mesh.lattices.is_empty()).then_some(mesh)
    }

    /// Whether a polygon turns the same way at every corner (in the plane
    /// of its Newell normal); collinear corners are allowed.
    fn convex(&self, ids: &[u32]) -> bool {
        let n = newell(&self.points, ids);
        let scale = n.length();
        let at = |k: usize| self.points[ids[k % ids.len()] as usize];
        (0..ids.len()).all(|k| {
            let (a, b, c) = (at(k), at(k + 1), at(k + 2));
            (b - a).cross(c - b).dot(n) >= -1e-6 * scale * (b - a).length().max((c - b).length())
        })
    }

    /// Adds a lattice of one quad with these vertices and corners (in the
    /// order (0,0), (1,0), (0,1), (1,1)), unless it has no area.
    fn add_quad(&mut self, face: u32, verts: [u32; 4], corners: [u32; 4]) {
        let p = verts.map(|v| self.points[v as usize]);
        if area_is_zero(&[p[0], p[1], p[3], p[2]]) {
            return;
        }
        self.push_lattice(1, 1, &verts, &[corners], &[face]);
    }

    fn push_lattice(&mut self, a: u32, b: u32, verts: &[u32], corners: &[[u32; 4]], faces: &[u32]) {
        self.lattices.push(Lattice { a, b, verts: self.verts.len() as u32, faces: self.face_count });
        self.bounds.push(Bound3::from_points(verts.iter().map(|&v| self.points[v as usize])));
        self.verts.extend_from_slice(verts);
        self.face_count += faces.len() as u32;
        if self.keep_corners {
            self.corners.extend_from_slice(corners);
        }
        if self.keep_faces {
            self.faces.extend_from_slice(faces);
        }
    }

    /// A convex polygon as quads (0, k, k+1, k+2) fanned from its first
    /// corner, and a last triangle when the count is odd.
    fn add_fan(&mut self, face: u32, start: u32, verts: &[u32]) {
        let n = verts.len();
        let quad = |c: [usize; 4]| (c.map(|k| verts[k]), c.map(|k| start + k as u32));
        let mut k = 1;
        while k + 2 < n {
            let (v, c) = quad([0, k, k + 2, k + 1]);
            self.add_quad(face, v, c);
            k += 2;
        }
        if k + 1 < n {
            let (v, c) = quad([0, k, k + 1, k + 1]);
            self.add_quad(face, v, c);
        }
    }

    /// A concave polygon or one with holes, as triangles.
    fn add_triangulated(
        &mut self,
        face: u32,
        start: u32,
        sizes: &[u32],
        verts: &[u32],
        bad: &mut FaceProblems,
    ) {
        // Loops over corner numbers, so that each triangle knows its
        // corners' facevarying indices.
        let corner_points: Vec<Vec3> = verts.iter().map(|&v| self.points[v as usize]).collect();
        let mut loops = vec![];
        let mut at = 0u32;
        for &s in sizes {
            loops.push((at..at + s).collect::<Vec<u32>>());
            at += s;
        }
        let t = triangulate(&corner_points, &loops);
        if !t.clean {
            bad.not_simple += 1;
        }
        for [a, b, c] in t.triangles {
            let v = [a, b, c, c].map(|k| verts[k as usize]);
            self.add_quad(face, v, [a, b, c, c].map(|k| start + k));
        }
    }

    /// Gathers quads that meet edge to edge with the same winding into
    /// lattices: from each quad not yet taken, a row is grown across its
    /// second edge, then rows are added across the first row's third
    /// edges for as long as they fit together.
    fn add_lattices(&mut self, quads: &[(u32, u32)], verts: &[u32]) {
        const NONE: u32 = u32::MAX;
        let corner = |q: usize, k: usize| verts[quads[q].1 as usize + k % 4];
        let across = edges_across(quads, verts, self.points.len());
        // Every quad joins exactly one lattice.
        if self.keep_corners {
            self.corners.reserve(quads.len());
        }
        if self.keep_faces {
            self.faces.reserve(quads.len());
        }
        let mut taken = vec![false; quads.len()];
        // A quad of a lattice: its number and which of its corners is the
        // lattice's (0,0) corner for it.
        type Placed = (usize, usize);
        // The quad across local edge `k` of a placed quad, placed so that
        // its local edge `to` is the shared one.
        let next = |(q, r): Placed, k: usize, to: usize| -> Option<Placed> {
            let e = across[q * 4 + (k + r) % 4];
            (e != NONE).then(|| (e as usize / 4, (e as usize % 4 + 4 - to) % 4))
        };
        let vertex = |(q, r): Placed, k: usize| corner(q, k + r);
        for seed in 0..quads.len() {
            if taken[seed] {
                continue;
            }
            taken[seed] = true;
            let mut rows: Vec<Vec<Placed>> = vec![vec![(seed, 0)]];
            while rows[0].len() < MAX_LATTICE_SIDE {
                match next(*rows[0].last().unwrap(), 1, 3) {
                    Some(p) if !taken[p.0] => {
                        taken[p.0] = true;
                        rows[0].push(p);
                    }
                    _ => break,
                }
            }
            while rows.len() < MAX_LATTICE_SIDE {
                let last = rows.last().unwrap();
                let row: Option<Vec<Placed>> = last.iter().map(|&p| next(p, 2, 0)).collect();
                let Some(row) = row else { break };
                let mut distinct = row.iter().map(|p| p.0).collect::<Vec<_>>();
                distinct.sort_unstable();
                distinct.dedup();
                let fits = distinct.len() == row.len()
                    && row.iter().all(|p| !taken[p.0])
                    && row.windows(2).all(|w| vertex(w[0], 2) == vertex(w[1], 3));
                if !fits {
                    break;
                }
                for p in &row {
                    taken[p.0] = true;
                }
                rows.push(row);
            }
            let (a, b) = (rows[0].len(), rows.len());
            let mut lattice_verts = Vec::with_capacity((a + 1) * (b + 1));
            for j in 0..=b {
                for i in 0..=a {
                    let (face, k) = match (i == a, j == b) {
                        (false, false) => (rows[j][i], 0),
                        (true, false) => (rows[j][a - 1], 1),
                        (false, true) => (rows[b - 1][i], 3),
                        (true, true) => (rows[b - 1][a - 1], 2),
                    };
                    lattice_verts.push(vertex(face, k));
                }
            }
            let placed = rows.iter().flatten();
            let corners: Vec<[u32; 4]> = match self.keep_corners {
                true => placed
                    .clone()
                    .map(|&(q, r)| [0, 1, 3, 2].map(|k| quads[q].1 + ((k + r) % 4) as u32))
                    .collect(),
                false => vec![],
            };
            let faces: Vec<u32> = placed.map(|&(q, _)| quads[q].0).collect();
            self.push_lattice(a as u32, b as u32, &lattice_verts, &corners, &faces);
        }
    }

    /// The lattices' number.
    fn len(&self) -> usize {
        self.lattices.len()
    }
}

/// For each quad edge e (edge e % 4 of quad e / 4, running from its
/// corner e % 4 to the next; a quad is (face, first corner in `verts`)),
/// the quad edge across it when exactly two quad edges join the same two
/// of the `npoints` vertices, in opposite directions, in two quads;
/// `u32::MAX` otherwise. An edge shared that way runs forward (to a vertex
/// not below the one it leaves) in one quad and backward in the other, so
/// only the forward edges are filed, under the vertex they leave, by a
/// counting sort; each backward edge looks up the forward ones it
/// reverses. That takes 4 bytes a vertex and 8 a quad beside the answer's
/// 16 (sorting every edge by its vertex pair took 32 bytes a quad, a
/// tenth of a gigabyte for a mesh of 3.2 million quads).
fn edges_across(quads: &[(u32, u32)], verts: &[u32], npoints: usize) -> Vec<u32> {
    const NONE: u32 = u32::MAX;
    // Across a forward edge: more than one backward edge.
    const MANY: u32 = u32::MAX - 1;
    let corner = |q: usize, k: usize| verts[quads[q].1 as usize + k % 4];
    // Where an edge runs from and to.
    let ends = |e: u32| {
        let (q, k) = (e as usize / 4, e as usize % 4);
        (corner(q, k), corner(q, k + 1))
    };
    let forward = |e: u32| {
        let (a, b) = ends(e);
        a <= b
    };
    let edges = quads.len() as u32 * 4;
    // The forward edges leaving vertex v are `filed[start[v]..start[v + 1]]`,
    // in the order of the vertex they reach, then in edge order.
    let mut start = vec![0u32; npoints + 2];
    for e in (0..edges).filter(|&e| forward(e)) {
        start[ends(e).0 as usize + 2] += 1;
    }
    for v in 2..start.len() {
        start[v] += start[v - 1];
    }
    let mut filed = vec![0u32; start[npoints + 1] as usize];
    for e in (0..edges).filter(|&e| forward(e)) {
        let slot = &mut start[ends(e).0 as usize + 1];
        filed[*slot as usize] = e;
        *slot += 1;
    }
    let bucket = |v: u32| start[v as usize] as usize..start[v as usize + 1] as usize;
    for v in 0..npoints as u32 {
        filed[bucket(v)].sort_unstable_by_key(|&e| (ends(e).1, e));
    }
    let mut across = vec![NONE; edges as usize];
    // Each backward edge from a to b marks the forward edge from b to a,
    // when it is the only one.
    for e in (0..edges).filter(|&e| !forward(e)) {
        let (a, b) = ends(e);
        let leaving = &filed[bucket(b)];
        let lo = leaving.partition_point(|&f| ends(f).1 < a);
        let reaching = leaving[lo..].iter().take(2).filter(|&&f| ends(f).1 == a).count();
        if reaching == 1 {
            let f = leaving[lo] as usize;
            across[f] = if across[f] == NONE { e } else { MANY };
        }
    }
    let quad = |e: u32| e / 4;
    for v in 0..npoints as u32 {
        for group in filed[bucket(v)].chunk_by(|&x, &y| ends(x).1 == ends(y).1) {
            match *group {
                // Two edges that do not move are opposite ways of each other.
                [e, f] if ends(e).1 == v && quad(e) != quad(f) => {
                    across[e as usize] = f;
                    across[f as usize] = e;
                }
                [f] => match across[f as usize] {
                    NONE => {}
                    e if e != MANY && quad(e) != quad(f) => across[e as usize] = f,
                    _ => across[f as usize] = NONE,
                },
                _ => {}
            }
        }
    }
    across
}

/// Whether the polygon through `points` (in order around it) encloses no
/// area compared with its size: Newell's normal, whose length is twice the
/// area, against the squared longest edge.
pub(crate) fn area_is_zero(points: &[Vec3]) -> bool {
    let mut normal = Vec3::ZERO;
    let mut longest = 0.0f32;
    for (k, &a) in points.iter().enumerate() {
        let b = points[(k + 1) % points.len()];
        normal += a.cross(b);
        longest = longest.max((b - a).length_squared());
    }
    let twice_area = normal.length();
    twice_area <= 1e-6 * longest || twice_area.is_nan()
}

/// A piece of a mesh: several whole lattices, or a range of the faces of
/// one (in face units: face (i, j) spans [i, i+1] × [j, j+1]).
pub(crate) struct MeshPiece {
    mesh: Arc<Mesh>,
    first: u32,
    last: u32,
    range: UvRange,
}

/// Where a point of a lattice lies: its face (i, j) and the fractions
/// across it.
#[derive(Clone, Copy)]
struct FacePoint {
    i: usize,
    j: usize,
    fu: f32,
    fv: f32,
}

impl MeshPiece {
    /// The whole mesh as one piece.
    pub(crate) fn whole(mesh: Mesh) -> Box<dyn Surface> {
        let last = mesh.len() as u32;
        let mut piece = MeshPiece { mesh: Arc::new(mesh), first: 0, last, range: UvRange::UNIT };
        if last == 1 {
            piece.range = piece.whole_lattice(0);
        }
        Box::new(piece)
    }

    fn lattice(&self) -> &Lattice {
        &self.mesh.lattices[self.first as usize]
    }

    fn whole_lattice(&self, k: u32) -> UvRange {
        let l = &self.mesh.lattices[k as usize];
        UvRange { u0: 0.0, u1: l.a as f32, v0: 0.0, v1: l.b as f32 }
    }

    #[inline]
    fn locate(&self, u: f32, v: f32) -> FacePoint {
        // A parameter a rounding error from a face's edge is on it, so
        // every face sharing a vertex finds it exactly.
        let snap = |x: f32| if (x - x.round()).abs() <= 1e-6 * x.abs().max(1.0) { x.round() } else { x };
        let (u, v) = (snap(u), snap(v));
        let l = self.lattice();
        let i = (u.floor().max(0.0) as usize).min(l.a as usize - 1);
        let j = (v.floor().max(0.0) as usize).min(l.b as usize - 1);
        FacePoint { i, j, fu: u - i as f32, fv: v - j as f32 }
    }

    /// The lattice vertices of a face: (0,0), (1,0), (0,1), (1,1).
    #[inline]
    fn face_verts(&self, f: FacePoint) -> [usize; 4] {
        let l = self.lattice();
        let w = l.a as usize + 1;
        let at = |i: usize, j: usize| self.mesh.verts[l.verts as usize + j * w + i] as usize;
        [at(f.i, f.j), at(f.i + 1, f.j), at(f.i, f.j + 1), at(f.i + 1, f.j + 1)]
    }

    #[inline]
    fn face_index(&self, f: FacePoint) -> usize {
        let l = self.lattice();
        l.faces as usize + f.j * l.a as usize + f.i
    }

    /// P, dPdu, dPdv at a point of the lattice.
    #[inline]
    fn eval(&self, f: FacePoint) -> [Vec3; 3] {
        let [p00, p10, p01, p11] = self.face_verts(f).map(|k| self.mesh.points[k]);
        // Exact at both corners (a + (b − a)·1 need not be b) and along an
        // edge of equal coordinates.
        let mix = |a: Vec3, b: Vec3, t: f32| if t == 1.0 { b } else { a.lerp(b, t) };
        let bottom = mix(p00, p10, f.fu);
        let top = mix(p01, p11, f.fu);
        let dpdu = (p10 - p00).lerp(p11 - p01, f.fv);
        let dpdv = (p01 - p00).lerp(p11 - p10, f.fu);
        [mix(bottom, top, f.fv), dpdu, dpdv]
    }

    /// The micropolygons along a range of `faces` faces (a whole number
    /// when the range covers more than one) whose length is `length`.
    fn rate(view: &View, length: f32, chord: f32, faces: f32) -> usize {
        let want = view.rate(length, chord);
        if faces > 1.0 {
            faces as usize * ((want / faces as f64).round().max(1.0) as usize)
        } else {
            want.ceil() as usize
        }
    }
}

impl Surface for MeshPiece {
    fn bound(&self) -> Bound3 {
        if self.last - self.first > 1 {
            return self.mesh.bounds[self.first as usize..self.last as usize]
                .iter()
                .fold(Bound3::EMPTY, |b, c| b.union(c));
        }
        let r = &self.range;
        if r == &self.whole_lattice(self.first) {
            return self.mesh.bounds[self.first as usize];
        }
        let (i0, i1) = (r.u0.floor() as usize, r.u1.ceil() as usize);
        let (j0, j1) = (r.v0.floor() as usize, r.v1.ceil() as usize);
        if i1 - i0 == 1 && j1 - j0 == 1 {
            // Within one face: the part is a bilinear patch itself.
            let corners = [(r.u0, r.v0), (r.u1, r.v0), (r.u0, r.v1), (r.u1, r.v1)];
            return Bound3::from_points(corners.map(|(u, v)| self.eval(self.locate(u, v))[0]));
        }
        let l = self.lattice();
        let w = l.a as usize + 1;
        let mut b = Bound3::EMPTY;
        for j in j0..=j1 {
            for i in i0..=i1 {
                b.add_point(self.mesh.points[self.mesh.verts[l.verts as usize + j * w + i] as usize]);
            }
        }
        b
    }

    fn dicing(&self, view: &View) -> Option<Dicing> {
        if self.last - self.first > 1 {
            return Some(Dicing { nu: 1, nv: 1, fits: false, split_u: true });
        }
        let r = &self.range;
        let n = TEST_SIDE - 1;
        let mut points: TestPoints = [Vec3::ZERO; TEST_SIDE * TEST_SIDE];
        for j in 0..=n {
            for i in 0..=n {
                let f = self.locate(r.u_at(i, n), r.v_at(j, n));
                points[j * TEST_SIDE + i] = view.place(self.eval(f)[0]);
            }
        }
        let m = Measure::of(&points)?;
        let nu = Self::rate(view, m.lu, m.cu, r.u1 - r.u0);
        let nv = Self::rate(view, m.lv, m.cv, r.v1 - r.v0);
        Some(Dicing { nu, nv, fits: nu * nv <= view.grid_size, split_u: m.lu > m.lv })
    }

    fn split(&self, along_u: bool) -> [Box<dyn Surface>; 2] {
        let piece = |first: u32, last: u32, range: UvRange| -> Box<dyn Surface> {
            Box::new(MeshPiece { mesh: self.mesh.clone(), first, last, range })
        };
        if self.last - self.first > 1 {
            let mid = self.first + (self.last - self.first) / 2;
            let whole = |k: u32, last: u32| if last - k == 1 { self.whole_lattice(k) } else { UvRange::UNIT };
            return [
                piece(self.first, mid, whole(self.first, mid)),
                piece(mid, self.last, whole(mid, self.last)),
            ];
        }
        self.range.halves(along_u).map(|range| piece(self.first, self.last, range))
    }

    fn parts(&self) -> u64 {
        u64::from(self.last - self.first)
    }

    fn ray_lattice(&self) -> Option<(usize, usize)> {
        let r = &self.range;
        let whole = |a: f32, b: f32| a.fract() == 0.0 && b.fract() == 0.0 && b > a;
        (self.last - self.first == 1 && whole(r.u0, r.u1) && whole(r.v0, r.v1))
            .then(|| ((r.u1 - r.u0) as usize, (r.v1 - r.v0) as usize))
    }

    fn dice(&self, nu: usize, nv: usize, orientation: f32, grid: &mut Grid) {
        let r = &self.range;
        let at = |k: usize| self.locate(r.u_at(k % (nu + 1), nu), r.v_at(k / (nu + 1), nv));
        for k in 0..(nu + 1) * (nv + 1) {
            let f = at(k);
            let [p, dpdu, dpdv] = self.eval(f);
            let mut n = dpdu.cross(dpdv);
            if n.length_squared() <= 1e-12 * (dpdu.length_squared() + dpdv.length_squared()).powi(2) {
                // A triangle's collapsed corner: the face's own normal.
                let [a, b, c, d] = self.face_verts(f).map(|k| self.mesh.points[k]);
                n = (b - a).cross(d - a) + (d - a).cross(c - a);
            }
            let ng = n.normalize() * orientation;
            grid.set3(Global::P, k, p);
            grid.set3(Global::dPdu, k, dpdu);
            grid.set3(Global::dPdv, k, dpdv);
            grid.set3(Global::Ng, k, ng);
            grid.set3(Global::N, k, ng);
            grid.set1(Global::u, k, f.fu);
            grid.set1(Global::v, k, f.fv);
        }
        grid.fill1(Global::du, (r.u1 - r.u0) / nu as f32);
        grid.fill1(Global::dv, (r.v1 - r.v0) / nv as f32);
        let one_face = r.u1.ceil() - r.u0.floor() <= 1.0 && r.v1.ceil() - r.v0.floor() <= 1.0;
        for var in &self.mesh.vars.list {
            let bilinear = |f: FacePoint, items: [usize; 4], var: &Var, out: &mut [f32]| {
                let w = [(1.0 - f.fu) * (1.0 - f.fv), f.fu * (1.0 - f.fv), (1.0 - f.fu) * f.fv, f.fu * f.fv];
                out.fill(0.0);
                for (w, item) in w.into_iter().zip(items) {
                    for (o, x) in out.iter_mut().zip(var.item(item)) {
                        *o += w * x;
                    }
                }
            };
            let (target, comps) = (&var.target, var.components);
            match var.class {
                Class::Constant => {
                    write_var(grid, target, comps, false, |_, out| out.copy_from_slice(var.item(0)))
                }
                Class::Uniform => write_var(grid, target, comps, !one_face, |k, out| {
                    let face = self.mesh.faces[self.face_index(at(k))] as usize;
                    out.copy_from_slice(var.item(face))
                }),
                Class::Varying | Class::Vertex => write_var(grid, target, comps, true, |k, out| {
                    let f = at(k);
                    bilinear(f, self.face_verts(f), var, out)
                }),
                Class::FaceVarying => write_var(grid, target, comps, true, |k, out| {
                    let f = at(k);
                    let corners = self.mesh.corners[self.face_index(f)].map(|c| c as usize);
                    bilinear(f, corners, var, out)
                }),
            }
        }
    }

    fn place(&self) -> Option<Place> {
        None
    }

    fn stitch(&mut self, _: Seams) {}

    fn close_seams(&self, _: &mut Grid) {}

    fn finish(&self, _: &mut Grid) {}
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dice::vars::Target;

    /// A grid of `w × h` unit quads in the plane z = 5, as PointsPolygons.
    fn sheet(w: u32, h: u32) -> (Vec<Vec3>, Vec<u32>, Vec<u32>) {
        let points = (0..=h).flat_map(|j| (0..=w).map(move |i| Vec3::new(i as f32, j as f32, 5.0))).collect();
        let mut verts = vec![];
        for j in 0..h {
            for i in 0..w {
                let at = |i: u32, j: u32| j * (w + 1) + i;
                verts.extend([at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        (points, vec![4; (w * h) as usize], verts)
    }

    fn mesh(points: Vec<Vec3>, sizes: &[u32], verts: &[u32]) -> (Mesh, FaceProblems) {
        mesh_with(points, sizes, verts, Vars::default())
    }

    fn mesh_with(points: Vec<Vec3>, sizes: &[u32], verts: &[u32], vars: Vars) -> (Mesh, FaceProblems) {
        let mut bad = FaceProblems::default();
        let faces = Faces { loops_per_face: None, loop_sizes: sizes, verts };
        (Mesh::build(points, vars, &faces, &mut bad).unwrap(), bad)
    }

    #[test]
    fn face_numbers_and_corners_kept_only_for_variables_that_need_them() {
        let (p, n, v) = sheet(4, 2);
        let (m, _) = mesh(p.clone(), &n, &v);
        assert_eq!((m.faces.len(), m.corners.len()), (0, 0));
        let mut vars = Vars::default();
        vars.push(Target::User("id".into()), 1, Class::Uniform, (0..8).map(|f| f as f32).collect());
        let (m, _) = mesh_with(p.clone(), &n, &v, vars);
        assert_eq!((m.faces.len(), m.corners.len()), (8, 0));
        let mut vars = Vars::default();
        vars.push(Target::User("uv".into()), 1, Class::FaceVarying, vec![0.0; 32]);
        let (m, _) = mesh_with(p, &n, &v, vars);
        assert_eq!((m.faces.len(), m.corners.len()), (0, 8));
        assert_eq!(m.corners[5], [20, 21, 23, 22]);
    }

    /// The pairing `edges_across` replaced: every edge keyed by its vertex
    /// pair, sorted, and the keys held by exactly two edges paired.
    fn across_by_sorting(quads: &[(u32, u32)], verts: &[u32]) -> Vec<u32> {
        let corner = |q: usize, k: usize| verts[quads[q].1 as usize + k % 4];
        let mut keyed: Vec<(u64, u32)> = vec![];
        for q in 0..quads.len() {
            for k in 0..4 {
                let (a, b) = (corner(q, k) as u64, corner(q, k + 1) as u64);
                keyed.push((a.min(b) << 32 | a.max(b), (q * 4 + k) as u32));
            }
        }
        keyed.sort_unstable();
        let mut across = vec![u32::MAX; quads.len() * 4];
        for pair in keyed.chunk_by(|x, y| x.0 == y.0) {
            if let [(_, e), (_, f)] = *pair {
                let (qe, ke, qf, kf) = (e as usize / 4, e as usize % 4, f as usize / 4, f as usize % 4);
                if corner(qe, ke) == corner(qf, kf + 1) && qe != qf {
                    across[e as usize] = f;
                    across[f as usize] = e;
                }
            }
        }
        across
    }

    #[test]
    fn edges_pair_as_sorting_them_did() {
        // A sheet with some quads rotated, some wound the other way, an
        // edge shared by three quads, a quad with a repeated vertex and a
        // quad listed twice.
        let (_, _, mut verts) = sheet(7, 5);
        let mut quads: Vec<(u32, u32)> = (0..35).map(|q| (q, q * 4)).collect();
        for q in [3usize, 10, 11, 20] {
            verts[q * 4..q * 4 + 4].rotate_left(q % 3 + 1);
        }
        for q in [5usize, 17] {
            verts[q * 4..q * 4 + 4].reverse();
        }
        let at = |i: u32, j: u32| j * 8 + i;
        let extra = [[at(2, 2), at(3, 2), 100, 101], [at(4, 4), at(4, 4), at(5, 5), at(4, 5)]];
        for (n, quad) in extra.iter().enumerate() {
            quads.push((35 + n as u32, verts.len() as u32));
            verts.extend(quad);
        }
        quads.push((37, 12 * 4));
        let across = edges_across(&quads, &verts, 102);
        assert_eq!(across, across_by_sorting(&quads, &verts));
        // Inner edges of unchanged neighbours are paired.
        assert_eq!(across[1], 4 + 3);
        assert!(across.iter().filter(|&&e| e != u32::MAX).count() > 80);
    }

    #[test]
    fn edges_pair_as_sorting_them_did_on_random_quads() {
        // Few vertices, so that edges are shared by one, two, three or more
        // quads, either way round, and some corners repeat.
        let mut seed = 12345u64;
        let mut next = |n: u32| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 33) % n as u64) as u32
        };
        let mut paired = 0;
        for _ in 0..200 {
            let npoints = 3 + next(10);
            let nquads = 1 + next(40);
            let verts: Vec<u32> = (0..nquads * 4).map(|_| next(npoints)).collect();
            let quads: Vec<(u32, u32)> = (0..nquads).map(|q| (q, q * 4)).collect();
            let across = edges_across(&quads, &verts, npoints as usize);
            assert_eq!(across, across_by_sorting(&quads, &verts));
            paired += across.iter().filter(|&&e| e != u32::MAX).count();
        }
        assert!(paired > 500, "{paired}");
    }

    #[test]
    fn quads_meeting_edge_to_edge_form_lattices() {
        let (p, n, v) = sheet(40, 3);
        let mut face_numbers = Vars::default();
        face_numbers.push(Target::User("id".into()), 1, Class::Uniform, (0..120).map(|f| f as f32).collect());
        let (m, bad) = mesh_with(p, &n, &v, face_numbers);
        assert_eq!(bad, FaceProblems::default());
        // Rows of at most 32 quads, three rows high.
        let sides: Vec<(u32, u32)> = m.lattices.iter().map(|l| (l.a, l.b)).collect();
        assert_eq!(sides, [(32, 3), (8, 3)]);
        // The lattice's vertices are the sheet's, in order.
        assert_eq!(&m.verts[..3], &[0, 1, 2]);
        assert_eq!(m.verts[33], 41);
        assert_eq!(m.faces[..3], [0, 1, 2]);
        assert_eq!(m.faces[32], 40);
    }

    #[test]
    fn rotated_and_flipped_quads() {
        // The second quad lists its corners starting elsewhere: still one
        // lattice. A third quad wound the other way joins none.
        let points = vec![
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(2.0, 0.0, 1.0),
            Vec3::new(0.0, 1.0, 1.0),
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(2.0, 1.0, 1.0),
            Vec3::new(3.0, 0.0, 1.0),
            Vec3::new(3.0, 1.0, 1.0),
        ];
        let verts = [0, 1, 4, 3, 5, 4, 1, 2, 2, 5, 7, 6];
        let (m, _) = mesh(points, &[4, 4, 4], &verts);
        let sides: Vec<(u32, u32)> = m.lattices.iter().map(|l| (l.a, l.b)).collect();
        assert_eq!(sides, [(2, 1), (1, 1)]);
        assert_eq!(&m.verts[..6], &[0, 1, 2, 3, 4, 5]);
    }

    #[test]
    fn bad_faces_are_counted_and_others_kept() {
        let mut points: Vec<Vec3> = (0..6).map(|k| Vec3::new(k as f32, (k % 2) as f32, 1.0)).collect();
        points.push(Vec3::new(f32::NAN, 0.0, 1.0));
        let verts = [0, 1, 9, 0, 6, 1, 0, 1, 3, 2, 1, 1, 1];
        let (m, bad) = mesh(points, &[3, 3, 4, 3], &verts);
        assert_eq!(bad, FaceProblems { bad_index: 1, not_finite: 1, not_simple: 0 });
        // The quad 0 1 3 2 is kept; the triangle 1 1 1 has no area.
        assert_eq!(m.lattices.len(), 1);
        let mut problems = vec![];
        bad.report(&mut problems);
        assert_eq!(
            problems,
            [
                "has 1 face with vertex indices out of range; it is skipped",
                "has 1 face with vertices that are not finite numbers; it is skipped",
            ]
        );
    }

    #[test]
    fn faces_count_whole_micropolygons_in_a_lattice() {
        let (p, n, v) = sheet(4, 2);
        let (m, _) = mesh(p, &n, &v);
        let piece = MeshPiece::whole(m);
        let camera = crate::testing::orthographic_camera(100, [0.0, 4.0, 0.0, 4.0]);
        // Each face is 25 pixels wide (4 units across 100 pixels).
        let view = View { camera: &camera, behind_eye: false, sqrt_rate: 10.0, grid_size: 256 };
        let d = piece.dicing(&view).unwrap();
        assert_eq!((d.nu, d.nv), (12, 6));
        let mut grid = Grid::new(13, 7);
        piece.dice(12, 6, 1.0, &mut grid);
        // Grid column 3 is the edge between faces 0 and 1.
        assert!((grid.get3(Global::P, 3).x - 1.0).abs() < 1e-6);
        assert_eq!(grid.get1(Global::u, 3), 0.0);
        assert_eq!(grid.get1(Global::u, 12), 1.0);
        assert!((grid.get1(Global::du, 0) - 1.0 / 3.0).abs() < 1e-6);
    }
}
