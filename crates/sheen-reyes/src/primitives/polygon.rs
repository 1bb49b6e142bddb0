//! The polygon requests of rib.md §8.3 — `Polygon`, `GeneralPolygon`,
//! `PointsPolygons`, `PointsGeneralPolygons` — checked and handed to
//! `mesh.rs` as faces over shared vertices. A polygon's s, t default to
//! its vertices' object-space x, y (rib.md §7.2).

use crate::dice::surface::Surface;
use crate::dice::vars::{Class, Counts, Spaces, Target, Vars};
use crate::primitives::mesh::{area_is_zero, FaceProblems, Faces, Mesh, MeshPiece};
use sheen_math::Vec3;
use sheen_scene::PrimVars;
use sheen_shade::Global;

/// A `Polygon` (convex, one loop): `Err` says why it cannot be rendered.
pub(crate) fn polygon(
    vars: &PrimVars,
    spaces: &Spaces,
    problems: &mut Vec<String>,
) -> Result<Vec<Box<dyn Surface>>, String> {
    let n = vertex_count(vars, 3)?;
    let faces =
        Faces { loops_per_face: None, loop_sizes: &[n as u32], verts: &(0..n as u32).collect::<Vec<_>>() };
    single(vars, n, &faces, spaces, problems)
}

/// A `GeneralPolygon` with `loops` vertices per loop (outline first).
pub(crate) fn general_polygon(
    loops: &[u32],
    vars: &PrimVars,
    spaces: &Spaces,
    problems: &mut Vec<String>,
) -> Result<Vec<Box<dyn Surface>>, String> {
    let n = vertex_count(vars, 3)?;
    let total: u64 = loops.iter().map(|&l| l as u64).sum();
    if total != n as u64 {
        return Err(format!("has {n} vertices in \"P\" but its loops list {total}; it is skipped"));
    }
    let faces = Faces {
        loops_per_face: Some(&[loops.len() as u32]),
        loop_sizes: loops,
        verts: &(0..n as u32).collect::<Vec<_>>(),
    };
    single(vars, n, &faces, spaces, problems)
}

/// `PointsPolygons`: `nverts` vertices per polygon, indexing "P" by `verts`.
pub(crate) fn points_polygons(
    nverts: &[u32],
    verts: &[u32],
    vars: &PrimVars,
    spaces: &Spaces,
    problems: &mut Vec<String>,
) -> Result<Vec<Box<dyn Surface>>, String> {
    let faces = Faces { loops_per_face: None, loop_sizes: nverts, verts };
    points_mesh(nverts.len(), &faces, vars, spaces, problems)
}

/// `PointsGeneralPolygons`: `nloops` loops per polygon, `nverts` vertices
/// per loop, indexing "P" by `verts`.
pub(crate) fn points_general_polygons(
    nloops: &[u32],
    nverts: &[u32],
    verts: &[u32],
    vars: &PrimVars,
    spaces: &Spaces,
    problems: &mut Vec<String>,
) -> Result<Vec<Box<dyn Surface>>, String> {
    let loops: u64 = nloops.iter().map(|&l| l as u64).sum();
    if loops != nverts.len() as u64 {
        return Err(format!(
            "has {} loops in its loop counts but {} loop sizes; it is skipped",
            loops,
            nverts.len()
        ));
    }
    let faces = Faces { loops_per_face: Some(nloops), loop_sizes: nverts, verts };
    points_mesh(nloops.len(), &faces, vars, spaces, problems)
}

/// The number of vertices in "P", at least `least`.
fn vertex_count(vars: &PrimVars, least: usize) -> Result<usize, String> {
    let p = vars.floats("P").unwrap_or(&[]);
    if p.len() % 3 != 0 || p.len() < 3 * least {
        return Err(format!(
            "has {} values in \"P\"; it needs three per vertex and at least {least} vertices",
            p.len()
        ));
    }
    Ok(p.len() / 3)
}

/// One polygon, refused whole when a vertex is not finite or it has no
/// area (the corners then being one polygon's, these are plain faults).
fn single(
    vars: &PrimVars,
    n: usize,
    faces: &Faces,
    spaces: &Spaces,
    problems: &mut Vec<String>,
) -> Result<Vec<Box<dyn Surface>>, String> {
    let (object, camera) = points(vars, spaces);
    if !object.iter().all(|q| q.is_finite()) {
        return Err("has a vertex that is not a finite number; it is skipped".into());
    }
    if !camera.iter().all(|q| q.is_finite()) {
        return Err("has a vertex that is not a finite number in camera space; it is skipped".into());
    }
    let outline = faces.loop_sizes.first().map_or(0, |&s| s as usize).min(n);
    if area_is_zero(&camera[..outline]) {
        return Err("has zero area; it is skipped".into());
    }
    let counts = Counts { uniform: 1, varying: n, vertex: n, facevarying: n };
    build(object, camera, counts, faces, vars, spaces, problems)
}

/// A mesh of `nfaces` polygons over the shared vertices of "P".
fn points_mesh(
    nfaces: usize,
    faces: &Faces,
    vars: &PrimVars,
    spaces: &Spaces,
    problems: &mut Vec<String>,
) -> Result<Vec<Box<dyn Surface>>, String> {
    let n = vertex_count(vars, 1)?;
    let corners: u64 = faces.loop_sizes.iter().map(|&s| s as u64).sum();
    if corners != faces.verts.len() as u64 {
        return Err(format!(
            "has {} vertex indices where its polygons need {corners}; it is skipped",
            faces.verts.len()
        ));
    }
    let (object, camera) = points(vars, spaces);
    let counts = Counts { uniform: nfaces, varying: n, vertex: n, facevarying: faces.verts.len() };
    build(object, camera, counts, faces, vars, spaces, problems)
}

/// "P" in object and in camera space.
fn points(vars: &PrimVars, spaces: &Spaces) -> (Vec<Vec3>, Vec<Vec3>) {
    let p = vars.floats("P").unwrap_or(&[]);
    let object: Vec<Vec3> = p.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
    let camera = object.iter().map(|&q| spaces.object_to_camera.transform_point(q)).collect();
    (object, camera)
}

fn build(
    object: Vec<Vec3>,
    camera: Vec<Vec3>,
    counts: Counts,
    faces: &Faces,
    vars: &PrimVars,
    spaces: &Spaces,
    problems: &mut Vec<String>,
) -> Result<Vec<Box<dyn Surface>>, String> {
    let mut vars = Vars::new(vars, counts, spaces, problems);
    // Without "s", "t" or "st", a polygon's s, t are its object-space x, y.
    for (g, pick) in [(Global::s, 0), (Global::t, 1)] {
        if !vars.has(g) {
            vars.push(Target::Global(g), 1, Class::Vertex, object.iter().map(|q| q[pick]).collect());
        }
    }
    // Object space is done with: not held while the mesh is built.
    drop(object);
    let mut bad = FaceProblems::default();
    let mesh = Mesh::build(camera, vars, faces, &mut bad);
    bad.report(problems);
    match mesh {
        Some(mesh) => Ok(vec![MeshPiece::whole(mesh)]),
        None if bad == FaceProblems::default() => Err("has no faces with any area; it is skipped".into()),
        None => Ok(vec![]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sheen_math::Matrix;
    use sheen_rsl::{ParamValue, ValueType};
    use sheen_scene::{PrimVar, VarClass};
    use sheen_shade::Grid;

    fn spaces() -> Spaces {
        Spaces { object_to_camera: Matrix::IDENTITY, normal_to_camera: Matrix::IDENTITY, flip_normals: false }
    }

    fn var(name: &str, class: VarClass, ty: ValueType, data: &[f32]) -> PrimVar {
        PrimVar { name: name.into(), class, ty, array: None, data: ParamValue::Floats(data.to_vec()) }
    }

    fn with_points(points: &[f32], extra: Vec<PrimVar>) -> PrimVars {
        let mut list = vec![var("P", VarClass::Vertex, ValueType::Point, points)];
        list.extend(extra);
        PrimVars { list }
    }

    /// The whole surface diced at 2 × 2 (a mesh of one lattice).
    fn dice(s: &dyn Surface) -> Grid {
        let mut grid = Grid::new(3, 3);
        s.dice(2, 2, 1.0, &mut grid);
        grid
    }

    #[test]
    fn degenerate_polygons_are_refused_with_a_reason() {
        let collinear = polygon(
            &with_points(&[0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 2.0, 2.0, 0.0], vec![]),
            &spaces(),
            &mut vec![],
        );
        assert_eq!(collinear.err().unwrap(), "has zero area; it is skipped");
        let nan = polygon(
            &with_points(&[0.0, 0.0, 0.0, 1.0, f32::NAN, 0.0, 2.0, 2.0, 0.0], vec![]),
            &spaces(),
            &mut vec![],
        );
        assert_eq!(nan.err().unwrap(), "has a vertex that is not a finite number; it is skipped");
        let short = polygon(&with_points(&[0.0, 0.0, 0.0, 1.0], vec![]), &spaces(), &mut vec![]);
        assert!(short.err().unwrap().starts_with("has 4 values in \"P\""));
        let loops = general_polygon(&[3, 3], &with_points(&[0.0; 9], vec![]), &spaces(), &mut vec![]);
        assert_eq!(loops.err().unwrap(), "has 3 vertices in \"P\" but its loops list 6; it is skipped");
        let indices = points_polygons(&[3], &[0, 1], &with_points(&[0.0; 9], vec![]), &spaces(), &mut vec![]);
        assert_eq!(indices.err().unwrap(), "has 2 vertex indices where its polygons need 3; it is skipped");
    }

    #[test]
    fn vertex_variables_are_interpolated_and_bad_counts_reported() {
        let square = [0.0, 0.0, 1.0, 2.0, 0.0, 1.0, 2.0, 2.0, 1.0, 0.0, 2.0, 1.0];
        let cs = var(
            "Cs",
            VarClass::Varying,
            ValueType::Color,
            &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0],
        );
        let bad = var("Kd", VarClass::Varying, ValueType::Float, &[1.0, 2.0]);
        let mut problems = vec![];
        let quads = polygon(&with_points(&square, vec![cs, bad]), &spaces(), &mut problems).unwrap();
        assert_eq!(
            problems,
            ["the primitive variable \"Kd\" has 2 values where 4 were expected; it is ignored"]
        );
        let grid = dice(quads[0].as_ref());
        // Corner (0,0) is vertex 0, (1,0) vertex 1, (1,1) vertex 2.
        assert_eq!(grid.get3(Global::P, 0), Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(grid.get3(Global::P, 2), Vec3::new(2.0, 0.0, 1.0));
        assert_eq!(grid.get3(Global::P, 8), Vec3::new(2.0, 2.0, 1.0));
        assert_eq!(grid.color(Global::Cs, 2), sheen_math::Color::new(0.0, 1.0, 0.0));
        let centre = grid.color(Global::Cs, 4);
        assert!(
            (centre.r - 0.5).abs() < 1e-6 && (centre.g - 0.5).abs() < 1e-6 && (centre.b - 0.5).abs() < 1e-6
        );
        // Default s, t = object x, y.
        assert_eq!((grid.get1(Global::s, 5), grid.get1(Global::t, 5)), (2.0, 1.0));
    }

    #[test]
    fn clockwise_vertices_face_the_camera() {
        // Seen from the eye (looking down +z, y up): up, right, down.
        let clockwise = [0.0, 0.0, 5.0, 0.0, 1.0, 5.0, 1.0, 1.0, 5.0];
        let tri = polygon(&with_points(&clockwise, vec![]), &spaces(), &mut vec![]).unwrap();
        let grid = dice(tri[0].as_ref());
        for k in 0..grid.len() {
            assert!((grid.get3(Global::Ng, k) - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-5, "{k}");
        }
    }

    #[test]
    fn every_class_of_variable_on_a_mesh() {
        // Two quads side by side: x 0..2, y 0..1, vertices 0 1 2 / 3 4 5.
        let p = [0., 0., 1., 1., 0., 1., 2., 0., 1., 0., 1., 1., 1., 1., 1., 2., 1., 1.];
        let extra = vec![
            var("a", VarClass::Uniform, ValueType::Float, &[10.0, 20.0]),
            var("b", VarClass::Vertex, ValueType::Float, &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0]),
            var("c", VarClass::FaceVarying, ValueType::Float, &[0.0, 0.0, 0.0, 0.0, 8.0, 8.0, 8.0, 8.0]),
            var("d", VarClass::Constant, ValueType::Float, &[7.0]),
        ];
        let mesh = points_polygons(
            &[4, 4],
            &[0, 1, 4, 3, 1, 2, 5, 4],
            &with_points(&p, extra),
            &spaces(),
            &mut vec![],
        )
        .unwrap();
        let mut grid = Grid::new(5, 2);
        mesh[0].dice(4, 1, 1.0, &mut grid);
        let plane = |name: &str| grid.primvars.iter().find(|v| v.name == name).unwrap().data.clone();
        // Columns at x = 0, 0.5, 1, 1.5, 2; the second face from x = 1 on.
        assert_eq!(plane("a"), [10.0, 10.0, 20.0, 20.0, 20.0, 10.0, 10.0, 20.0, 20.0, 20.0]);
        assert_eq!(plane("b"), [0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 3.5, 4.0, 4.5, 5.0]);
        assert_eq!(plane("c"), [0.0, 0.0, 8.0, 8.0, 8.0, 0.0, 0.0, 8.0, 8.0, 8.0]);
        assert_eq!(plane("d"), [7.0]);
    }
}
