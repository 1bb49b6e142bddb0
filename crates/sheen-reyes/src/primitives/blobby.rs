//! `Blobby` (rib.md §8.11): the level set 0.5 of a field built from
//! ellipsoids, segment blobs and constants combined by the code's
//! operators, polygonized in object space: the field is sampled on a lattice
//! over the primitive's bound, each lattice cube is cut into six
//! tetrahedra along its main diagonal (so that neighbouring cubes cut
//! their shared faces alike and the surface has no holes), and each
//! tetrahedron the level set crosses gives one or two triangles, wound so
//! that their normals point out of the blob. The lattice's cubes are about
//! four micropolygons across where the blob comes nearest the eye (within
//! 8 to 128 along its longest side). Vertices shared by
//! neighbouring tetrahedra are shared by their triangles; each gets the
//! field's outward gradient as its normal, and varying and vertex values
//! blended by each leaf's share of the field there. The triangles are
//! rendered as a polygon mesh (`mesh.rs`). Repelling planes (1003, which
//! need depth maps) and plugins (1004, and Aqsis's 9000) are not supported
//! (warned, field 0).

use crate::dice::scale::Scale;
use crate::dice::surface::Surface;
use crate::dice::vars::{Class, Counts, Spaces, Target, Vars};
use crate::primitives::mesh::{FaceProblems, Faces, Mesh, MeshPiece};
use sheen_math::{Bound3, Matrix, Vec3};
use sheen_scene::PrimVars;
use sheen_shade::Global;
use std::collections::HashMap;

/// The field value of the surface.
const THRESHOLD: f32 = 0.5;
/// Lattice cubes along the bound's longest side, at least and at most.
const CELLS: (usize, usize) = (8, 128);
/// The lattice cube's side, in micropolygon sides on screen.
const CELL_SIDE: f32 = 4.0;

/// One instruction's result: a leaf's field, or an operator over earlier
/// results.
#[derive(Clone, Debug)]
enum Node {
    Constant(f32),
    /// The unit sphere carried by `to_object`; `to_unit` its inverse.
    Ellipsoid {
        to_unit: Matrix,
        bound: Bound3,
    },
    /// A segment from `a` to `b` of `radius`, then carried by a matrix.
    Segment {
        a: Vec3,
        b: Vec3,
        radius: f32,
        to_unit: Matrix,
        bound: Bound3,
    },
    Zero,
    Add(Vec<usize>),
    Mul(Vec<usize>),
    Max(Vec<usize>),
    Min(Vec<usize>),
    Sub(usize, usize),
    Div(usize, usize),
    Neg(usize),
    Identity(usize),
}

/// The program of a `Blobby`, and which of its results are leaves.
struct Field {
    nodes: Vec<Node>,
    leaves: Vec<usize>,
}

impl Field {
    /// Reads the code; `Err` says what is wrong with it.
    fn new(code: &[i32], floats: &[f32], problems: &mut Vec<String>) -> Result<Field, String> {
        let mut nodes = vec![];
        let mut leaves = vec![];
        let mut k = 0;
        let bad = || "has a code that does not read as instructions; it is skipped".to_string();
        let take = |k: &mut usize| -> Result<i32, String> {
            let v = *code.get(*k).ok_or_else(bad)?;
            *k += 1;
            Ok(v)
        };
        let float_run = |at: i32, n: usize| -> Result<&[f32], String> {
            let at = usize::try_from(at).map_err(|_| bad())?;
            floats.get(at..at + n).ok_or_else(|| {
                "has a code that reads floats past the end of its float list; it is skipped".to_string()
            })
        };
        let mut unsupported = false;
        while k < code.len() {
            let op = take(&mut k)?;
            let slot = |k: &mut usize, nodes: &Vec<Node>| -> Result<usize, String> {
                let s = usize::try_from(take(k)?).map_err(|_| bad())?;
                if s < nodes.len() {
                    Ok(s)
                } else {
                    Err("has a code whose operator refers to a later result; it is skipped".to_string())
                }
            };
            let node = match op {
                1000 => Node::Constant(float_run(take(&mut k)?, 1)?[0]),
                1001 => {
                    let m = Matrix::from_row_major(float_run(take(&mut k)?, 16)?.try_into().unwrap());
                    let to_unit = m
                        .inverse()
                        .ok_or("has an ellipsoid whose matrix cannot be inverted; it is skipped")?;
                    Node::Ellipsoid {
                        to_unit,
                        bound: Bound3::new(Vec3::splat(-1.0), Vec3::splat(1.0)).transformed(&m),
                    }
                }
                1002 => {
                    let f = float_run(take(&mut k)?, 23)?;
                    let (a, b, radius) = (Vec3::new(f[0], f[1], f[2]), Vec3::new(f[3], f[4], f[5]), f[6]);
                    let m = Matrix::from_row_major(f[7..23].try_into().unwrap());
                    let to_unit = m
                        .inverse()
                        .ok_or("has a segment blob whose matrix cannot be inverted; it is skipped")?;
                    let r = radius.abs();
                    let around = Bound3::new(a.min(b) - Vec3::splat(r), a.max(b) + Vec3::splat(r));
                    Node::Segment { a, b, radius, to_unit, bound: around.transformed(&m) }
                }
                1003 => {
                    take(&mut k)?;
                    take(&mut k)?;
                    unsupported = true;
                    Node::Zero
                }
                1004 => {
                    for _ in 0..5 {
                        take(&mut k)?;
                    }
                    unsupported = true;
                    Node::Zero
                }
                // Aqsis's plugin leaf: a count, then that many operands.
                9000 => {
                    let n = usize::try_from(take(&mut k)?).map_err(|_| bad())?;
                    for _ in 0..n {
                        take(&mut k)?;
                    }
                    unsupported = true;
                    Node::Zero
                }
                0..=3 => {
                    let count = usize::try_from(take(&mut k)?).map_err(|_| bad())?;
                    let slots = (0..count.min(code.len()))
                        .map(|_| slot(&mut k, &nodes))
                        .collect::<Result<Vec<_>, _>>()?;
                    match op {
                        0 => Node::Add(slots),
                        1 => Node::Mul(slots),
                        2 => Node::Max(slots),
                        _ => Node::Min(slots),
                    }
                }
                4 | 5 => {
                    let (a, b) = (slot(&mut k, &nodes)?, slot(&mut k, &nodes)?);
                    if op == 4 {
                        Node::Sub(a, b)
                    } else {
                        Node::Div(a, b)
                    }
                }
                6 => Node::Neg(slot(&mut k, &nodes)?),
                7 => Node::Identity(slot(&mut k, &nodes)?),
                other => {
                    return Err(format!("has the unknown instruction {other} in its code; it is skipped"))
                }
            };
            if matches!(node, Node::Constant(_) | Node::Ellipsoid { .. } | Node::Segment { .. } | Node::Zero)
            {
                leaves.push(nodes.len());
            }
            nodes.push(node);
        }
        if unsupported {
            problems.push(
                "has repelling planes or plugin fields, which are not supported; they add nothing".into(),
            );
        }
        if nodes.is_empty() {
            return Err("has no instructions; it is skipped".into());
        }
        // Without an operator the leaves are summed.
        if nodes.len() == leaves.len() && leaves.len() > 1 {
            nodes.push(Node::Add(leaves.clone()));
        }
        Ok(Field { nodes, leaves })
    }

    /// The object-space box outside which every leaf's field is 0.
    fn bound(&self) -> Bound3 {
        self.nodes.iter().fold(Bound3::EMPTY, |b, n| match n {
            Node::Ellipsoid { bound, .. } | Node::Segment { bound, .. } => b.union(bound),
            _ => b,
        })
    }

    /// The field at p, with every result in `values`.
    fn eval(&self, p: Vec3, values: &mut Vec<f32>) -> f32 {
        values.clear();
        let falloff = |r2: f32| if r2 < 1.0 { (1.0 - r2).powi(3) } else { 0.0 };
        for n in &self.nodes {
            let v = match n {
                Node::Constant(c) => *c,
                Node::Zero => 0.0,
                Node::Ellipsoid { to_unit, .. } => falloff(to_unit.transform_point(p).length_squared()),
                Node::Segment { a, b, radius, to_unit, .. } => {
                    let q = to_unit.transform_point(p);
                    let d = *b - *a;
                    let t = if d.length_squared() > 0.0 {
                        ((q - *a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    falloff(((q - (*a + d * t)) * (1.0 / radius)).length_squared())
                }
                Node::Add(s) => s.iter().map(|&i| values[i]).sum(),
                Node::Mul(s) => s.iter().map(|&i| values[i]).product(),
                Node::Max(s) => s.iter().map(|&i| values[i]).fold(f32::NEG_INFINITY, f32::max),
                Node::Min(s) => s.iter().map(|&i| values[i]).fold(f32::INFINITY, f32::min),
                Node::Sub(a, b) => values[*a] - values[*b],
                Node::Div(a, b) => {
                    if values[*b] != 0.0 {
                        values[*a] / values[*b]
                    } else {
                        0.0
                    }
                }
                Node::Neg(a) => -values[*a],
                Node::Identity(a) => values[*a],
            };
            values.push(v);
        }
        *values.last().unwrap()
    }
}

/// A lattice cube's corners, and its six tetrahedra around its diagonal
/// from corner 0 to corner 6.
const CORNERS: [[usize; 3]; 8] =
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]];
const TETRAHEDRA: [[usize; 4]; 6] =
    [[0, 5, 1, 6], [0, 1, 2, 6], [0, 2, 3, 6], [0, 3, 7, 6], [0, 7, 4, 6], [0, 4, 5, 6]];

/// The blob as a polygon mesh; `Err` says why it cannot be rendered.
#[allow(clippy::too_many_arguments)]
pub(crate) fn build(
    nleaf: u32,
    code: &[i32],
    floats: &[f32],
    vars: &PrimVars,
    scale: Scale,
    shading_rate: f32,
    spaces: &Spaces,
    problems: &mut Vec<String>,
) -> Result<Vec<Box<dyn Surface>>, String> {
    let field = Field::new(code, floats, problems)?;
    let b = field.bound();
    if b.is_empty() || !(b.min.is_finite() && b.max.is_finite()) {
        return Ok(vec![]);
    }
    let size = b.max - b.min;
    let longest = size.x.max(size.y).max(size.z);
    // Cubes a few micropolygons across where the blob comes nearest.
    let camera_bound = b.transformed(&spaces.object_to_camera);
    let stretch = (camera_bound.max - camera_bound.min).length() / (size.length().max(f32::MIN_POSITIVE));
    let pixels = longest * stretch * scale.at(camera_bound.min.z);
    let cells = ((pixels / (CELL_SIDE * shading_rate.sqrt())).ceil() as usize).clamp(CELLS.0, CELLS.1);
    let cell = longest / cells as f32;
    let counts = [size.x, size.y, size.z].map(|s| ((s / cell).ceil() as usize).max(1));
    let origin = b.min;
    let (nx, ny, nz) = (counts[0] + 1, counts[1] + 1, counts[2] + 1);
    let at = |i: usize, j: usize, k: usize| origin + Vec3::new(i as f32, j as f32, k as f32) * cell;
    let mut scratch = vec![];
    let mut value = vec![0.0f32; nx * ny * nz];
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                value[(k * ny + j) * nx + i] = field.eval(at(i, j, k), &mut scratch);
            }
        }
    }
    let index = |i: usize, j: usize, k: usize| (k * ny + j) * nx + i;
    let position = |g: usize| at(g % nx, g / nx % ny, g / (nx * ny));
    // Vertices on lattice edges (by their ends), and triangles.
    let mut vertices: HashMap<(usize, usize), u32> = HashMap::new();
    let mut points: Vec<Vec3> = vec![];
    let mut triangles: Vec<[u32; 3]> = vec![];
    let mut vertex = |a: usize, b: usize, points: &mut Vec<Vec3>| -> u32 {
        *vertices.entry((a.min(b), a.max(b))).or_insert_with(|| {
            let (fa, fb) = (value[a], value[b]);
            let t = ((THRESHOLD - fa) / (fb - fa)).clamp(0.0, 1.0);
            points.push(position(a).lerp(position(b), t));
            points.len() as u32 - 1
        })
    };
    for k in 0..counts[2] {
        for j in 0..counts[1] {
            for i in 0..counts[0] {
                let g = CORNERS.map(|c| index(i + c[0], j + c[1], k + c[2]));
                for tet in TETRAHEDRA {
                    let t = tet.map(|c| g[c]);
                    let inside: Vec<usize> = t.iter().copied().filter(|&q| value[q] > THRESHOLD).collect();
                    let outside: Vec<usize> = t.iter().copied().filter(|&q| value[q] <= THRESHOLD).collect();
                    let cut = match (inside.len(), outside.len()) {
                        (1, 3) => vec![[
                            vertex(inside[0], outside[0], &mut points),
                            vertex(inside[0], outside[1], &mut points),
                            vertex(inside[0], outside[2], &mut points),
                        ]],
                        (3, 1) => vec![[
                            vertex(outside[0], inside[0], &mut points),
                            vertex(outside[0], inside[1], &mut points),
                            vertex(outside[0], inside[2], &mut points),
                        ]],
                        (2, 2) => {
                            let q = [
                                (inside[0], outside[0]),
                                (inside[0], outside[1]),
                                (inside[1], outside[1]),
                                (inside[1], outside[0]),
                            ]
                            .map(|(a, b)| vertex(a, b, &mut points));
                            vec![[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
                        }
                        _ => vec![],
                    };
                    // Wound so that the normal points from inside out.
                    let out = outside.iter().map(|&q| position(q)).fold(Vec3::ZERO, |s, p| s + p)
                        * (1.0 / outside.len().max(1) as f32)
                        - inside.iter().map(|&q| position(q)).fold(Vec3::ZERO, |s, p| s + p)
                            * (1.0 / inside.len().max(1) as f32);
                    for [a, b, c] in cut {
                        let (pa, pb, pc) = (points[a as usize], points[b as usize], points[c as usize]);
                        triangles.push(if (pb - pa).cross(pc - pa).dot(out) >= 0.0 {
                            [a, b, c]
                        } else {
                            [a, c, b]
                        });
                    }
                }
            }
        }
    }
    if triangles.is_empty() {
        return Ok(vec![]);
    }
    // Each leaf's share of the field at every vertex, for the varying and
    // vertex values; the outward normal from the field's gradient.
    let h = 0.25 * cell;
    let mut shares = Vec::with_capacity(points.len() * field.leaves.len());
    let mut normals = Vec::with_capacity(points.len() * 3);
    for &p in &points {
        field.eval(p, &mut scratch);
        let total: f32 = field.leaves.iter().map(|&l| scratch[l].max(0.0)).sum();
        shares.extend(
            field.leaves.iter().map(|&l| if total > 0.0 { scratch[l].max(0.0) / total } else { 0.0 }),
        );
        let mut d =
            |axis: Vec3| field.eval(p + axis * h, &mut scratch) - field.eval(p - axis * h, &mut scratch);
        let gradient =
            Vec3::new(d(Vec3::new(1.0, 0.0, 0.0)), d(Vec3::new(0.0, 1.0, 0.0)), d(Vec3::new(0.0, 0.0, 1.0)));
        let flip = if spaces.flip_normals { 1.0 } else { -1.0 };
        normals.extend((spaces.normal_to_camera.transform_vector(gradient).normalize() * flip).to_array());
    }
    let leaves = field.leaves.len();
    let nleaf = nleaf as usize;
    let counts = Counts { uniform: 1, varying: nleaf, vertex: nleaf, facevarying: nleaf };
    let given = Vars::new(vars, counts, spaces, problems);
    let mut out = Vars::default();
    for v in &given.list {
        match v.class {
            Class::Varying | Class::Vertex | Class::FaceVarying if nleaf == leaves => {
                let values = (0..points.len())
                    .flat_map(|q| {
                        let s = &shares[q * leaves..(q + 1) * leaves];
                        (0..v.components).map(move |c| (0..leaves).map(|l| s[l] * v.item(l)[c]).sum::<f32>())
                    })
                    .collect();
                out.push(v.target.clone(), v.components, Class::Vertex, values);
            }
            Class::Constant | Class::Uniform => {
                out.push(v.target.clone(), v.components, Class::Constant, v.item(0).to_vec())
            }
            _ => problems.push(format!(
                "has {nleaf} leaves where its code has {leaves}; its varying variables are ignored"
            )),
        }
    }
    if !out.has(Global::N) {
        out.push(Target::Global(Global::N), 3, Class::Vertex, normals);
    }
    let camera: Vec<Vec3> = points.iter().map(|&p| spaces.object_to_camera.transform_point(p)).collect();
    let sizes = vec![3u32; triangles.len()];
    let corner_verts: Vec<u32> = triangles.into_iter().flatten().collect();
    let mut bad = FaceProblems::default();
    let faces = Faces { loops_per_face: None, loop_sizes: &sizes, verts: &corner_verts };
    let mesh = Mesh::build(camera, out, &faces, &mut bad);
    bad.report(problems);
    Ok(mesh.map(MeshPiece::whole).into_iter().collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere_matrix(c: Vec3, r: f32) -> Vec<f32> {
        (Matrix::scale(Vec3::splat(r)) * Matrix::translate(c)).to_row_major().to_vec()
    }

    #[test]
    fn one_ellipsoid_is_a_sphere_where_the_field_is_a_half() {
        // (1 − r²)³ = ½ at r² = 1 − ½^⅓.
        let floats = sphere_matrix(Vec3::ZERO, 2.0);
        let field = Field::new(&[1001, 0], &floats, &mut vec![]).unwrap();
        let r = 2.0 * (1.0 - 0.5f32.cbrt()).sqrt();
        let mut s = vec![];
        assert!((field.eval(Vec3::new(r, 0.0, 0.0), &mut s) - 0.5).abs() < 1e-5);
        assert!((field.eval(Vec3::ZERO, &mut s) - 1.0).abs() < 1e-6);
        assert_eq!(field.eval(Vec3::new(2.1, 0.0, 0.0), &mut s), 0.0);
    }

    #[test]
    fn operators_combine_earlier_results_and_bad_codes_are_refused() {
        let mut floats = sphere_matrix(Vec3::ZERO, 1.0);
        floats.push(0.25);
        // slot 0 ellipsoid, slot 1 constant 0.25, slot 2 = 0 − 1, slot 3 = −2.
        let f = Field::new(&[1001, 0, 1000, 16, 4, 0, 1, 6, 2], &floats, &mut vec![]).unwrap();
        let mut s = vec![];
        assert!((f.eval(Vec3::ZERO, &mut s) + 0.75).abs() < 1e-6);
        assert_eq!(
            Field::new(&[0, 2, 0, 1], &floats, &mut vec![]).err().unwrap(),
            "has a code whose operator refers to a later result; it is skipped"
        );
        assert!(Field::new(&[1001, 5], &floats, &mut vec![]).is_err());
        assert!(Field::new(&[1001], &floats, &mut vec![]).is_err());
        assert_eq!(
            Field::new(&[42], &floats, &mut vec![]).err().unwrap(),
            "has the unknown instruction 42 in its code; it is skipped"
        );
        let mut problems = vec![];
        Field::new(&[1001, 0, 1003, 0, 0, 9000, 2, 0, 16], &floats, &mut problems).unwrap();
        assert_eq!(
            problems,
            ["has repelling planes or plugin fields, which are not supported; they add nothing"]
        );
    }
}
