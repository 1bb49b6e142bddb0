//! Whether the surfaces of a "primitive" solid enclose a volume (RI 3.2
//! §5.9 asks that they do, and leaves it unchecked). The hider finds a
//! solid's inside by counting crossings along each ray, so through a gap
//! in its surfaces the inside comes out wrong; a gap is worth a warning
//! that names the surface whose edge is open.
//!
//! The check is geometric, in world space: points along every edge of
//! every surface must lie on another surface of the same solid (a
//! cylinder's rims on its two disks, a cube's face edges on the faces
//! beside them). Closed on their own: spheres and tori swept all the way
//! round, blobbies, and polygon and subdivision meshes whose every edge
//! joins two faces. The edges of quadrics (surfaces of revolution) and of
//! polygons are placed exactly; patches and NURBS are not examined — they
//! are taken to close what meets them — and curves and points never
//! enclose anything.

use crate::frame::{Geometry, Primitive};
use crate::scene::Scene;
use sheen_diag::{Diagnostic, Reporter};
use sheen_math::{Matrix, Vec3};
use std::collections::HashMap;

/// Profile segments of curved surfaces of revolution, and edge samples.
const PROFILE_STEPS: usize = 128;
const RIM_POINTS: usize = 32;
/// Most (edge point, surface) pairs one solid's check measures.
const MOST_WORK: usize = 4_000_000;

/// One surface of a solid as far as the check sees it.
enum Piece {
    /// A surface of revolution about object z: its profile (ρ, z) and the
    /// angle it sweeps (radians, from 0, negative the other way).
    Revolution { to_world: Matrix, from_world: Matrix, profile: Vec<[f32; 2]>, sweep: f32 },
    /// A planar polygon (loops, the first the outline), in world space.
    Polygon { loops: Vec<Vec<Vec3>> },
    /// A surface not examined, by its world-space box.
    Unexamined { lo: Vec3, hi: Vec3 },
}

/// A primitive's surfaces and the points along its open edges.
struct Surfaces {
    pieces: Vec<Piece>,
    /// Per point, the piece (of `pieces`) whose edge it is on.
    edges: Vec<(Vec3, usize)>,
    /// Open on its own, with no way to tell whether anything closes it.
    open: bool,
}

impl Scene<'_> {
    /// Warns when the surfaces of primitive solid `index` leave a gap,
    /// naming the first surface with an open edge.
    pub(crate) fn check_closed(&mut self, index: u32) {
        let Some(world) = &self.world else { return };
        let primitives: Vec<&Primitive> = world.solids[index as usize]
            .primitives
            .iter()
            .filter_map(|&i| world.frame.primitives.get(i))
            .collect();
        let begin = world.frame.solids[index as usize].source;
        let all: Vec<Surfaces> = primitives.iter().map(|p| surfaces(p)).collect();
        let pieces: Vec<(usize, &Piece)> =
            all.iter().enumerate().flat_map(|(k, s)| s.pieces.iter().map(move |p| (k, p))).collect();
        let edge_points: usize = all.iter().map(|s| s.edges.len()).sum();
        if edge_points * pieces.len() > MOST_WORK {
            return;
        }
        // Distances are measured against the size of the solid.
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for (p, _) in all.iter().flat_map(|s| &s.edges) {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let tolerance = if lo.x <= hi.x { 2e-3 * (hi - lo).length().max(1e-6) } else { 0.0 };
        // Where each primitive's pieces start in `pieces`.
        let starts: Vec<usize> = all
            .iter()
            .scan(0, |at, s| {
                *at += s.pieces.len();
                Some(*at - s.pieces.len())
            })
            .collect();
        let open: Vec<usize> = (0..all.len())
            .filter(|&k| {
                let s = &all[k];
                s.open
                    || s.edges.iter().any(|&(point, own)| {
                        // On some piece but the one whose edge it is.
                        !pieces
                            .iter()
                            .enumerate()
                            .any(|(n, &(_, piece))| n != starts[k] + own && piece.holds(point, tolerance))
                    })
            })
            .collect();
        let Some(&first) = open.first() else { return };
        let p = primitives[first];
        let name = p.geometry.request_name();
        let message = if all[first].open {
            format!("this `{name}` does not enclose a volume, and its primitive solid has no inside")
        } else {
            format!(
                "this `{name}` leaves its primitive solid open: an edge of it meets no other surface of the solid"
            )
        };
        let mut d = Diagnostic::warning(message).with_note(
            "inside and outside are counted along each ray, and through a gap they come out wrong; \
             closed on their own are full spheres and tori, blobbies and meshes whose every edge joins two faces, \
             and other surfaces close a solid together when their edges meet (a cylinder and two disks)",
        );
        if let Some(span) = p.source {
            d = d.at(span);
        }
        if let Some(span) = begin {
            d = d.with_secondary(span, "the primitive solid begins here");
        }
        if open.len() > 1 {
            d = d.with_note(format!("{} more of its surfaces are open too", open.len() - 1));
        }
        self.reporter.report(d);
    }
}

impl Piece {
    /// Whether world point `p` lies on the piece (within `tolerance`).
    fn holds(&self, p: Vec3, tolerance: f32) -> bool {
        match self {
            Piece::Revolution { to_world, from_world, profile, sweep } => {
                let q = from_world.transform_point(p);
                let mut theta = q.y.atan2(q.x);
                let tau = std::f32::consts::TAU;
                if *sweep < tau && *sweep > -tau {
                    // The angle within the sweep, or the nearer end of it.
                    let (a, b) = if *sweep >= 0.0 { (0.0, *sweep) } else { (*sweep, 0.0) };
                    let t = if *sweep >= 0.0 { theta.rem_euclid(tau) } else { theta.rem_euclid(tau) - tau };
                    theta = if t < a || t > b {
                        if angle_apart(t, a) < angle_apart(t, b) {
                            a
                        } else {
                            b
                        }
                    } else {
                        t
                    };
                }
                let rho = q.x.hypot(q.y);
                let [r, z] = nearest_on_profile(profile, [rho, q.z]);
                let on = to_world.transform_point(Vec3::new(r * theta.cos(), r * theta.sin(), z));
                (on - p).length() <= tolerance
            }
            Piece::Polygon { loops } => polygon_distance(loops, p) <= tolerance,
            Piece::Unexamined { lo, hi } => {
                let t = Vec3::splat(tolerance);
                let (lo, hi) = (*lo - t, *hi + t);
                p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x <= hi.x && p.y <= hi.y && p.z <= hi.z
            }
        }
    }
}

/// How far apart two angles are, round the circle.
fn angle_apart(a: f32, b: f32) -> f32 {
    let d = (a - b).rem_euclid(std::f32::consts::TAU);
    d.min(std::f32::consts::TAU - d)
}

/// The point of the polyline `profile` nearest `q`.
fn nearest_on_profile(profile: &[[f32; 2]], q: [f32; 2]) -> [f32; 2] {
    let mut best = (f32::INFINITY, profile[0]);
    for w in profile.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        let t = if len2 > 0.0 {
            (((q[0] - a[0]) * d[0] + (q[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let c = [a[0] + d[0] * t, a[1] + d[1] * t];
        let dist = (c[0] - q[0]).powi(2) + (c[1] - q[1]).powi(2);
        if dist < best.0 {
            best = (dist, c);
        }
    }
    best.1
}

/// The distance from `p` to a planar polygon with holes (even-odd).
fn polygon_distance(loops: &[Vec<Vec3>], p: Vec3) -> f32 {
    let edges = || loops.iter().flat_map(|l| (0..l.len()).map(move |i| (l[i], l[(i + 1) % l.len()])));
    let to_edges = edges().map(|(a, b)| segment_distance(a, b, p)).fold(f32::INFINITY, f32::min);
    // Newell's normal of the outline.
    let outline = &loops[0];
    let mut n = Vec3::splat(0.0);
    for i in 0..outline.len() {
        let (a, b) = (outline[i], outline[(i + 1) % outline.len()]);
        n += Vec3::new((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
    }
    let len = n.length();
    // A polygon of no area (or NaN) has only its edges.
    if len.is_nan() || len <= 0.0 {
        return to_edges;
    }
    let n = n * (1.0 / len);
    let height = (p - outline[0]).dot(n);
    // Inside the outline and outside the holes, seen along the normal's
    // largest axis.
    let axis = if n.x.abs() >= n.y.abs() && n.x.abs() >= n.z.abs() {
        0
    } else if n.y.abs() >= n.z.abs() {
        1
    } else {
        2
    };
    let flat = |v: Vec3| match axis {
        0 => [v.y, v.z],
        1 => [v.z, v.x],
        _ => [v.x, v.y],
    };
    let q = flat(p);
    let mut inside = false;
    for (a, b) in edges() {
        let (a, b) = (flat(a), flat(b));
        if (a[1] > q[1]) != (b[1] > q[1]) && q[0] < a[0] + (q[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]) {
            inside = !inside;
        }
    }
    if inside {
        height.abs().min(to_edges)
    } else {
        to_edges
    }
}

fn segment_distance(a: Vec3, b: Vec3, p: Vec3) -> f32 {
    let d = b - a;
    let len2 = d.dot(d);
    let t = if len2 > 0.0 { ((p - a).dot(d) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (a + d * t - p).length()
}

/// A primitive's pieces and open edges, in world space.
fn surfaces(p: &Primitive) -> Surfaces {
    let m = p.object_to_world;
    let mut s = Surfaces { pieces: vec![], edges: vec![], open: false };
    let points = |g: &Geometry| -> Vec<Vec3> {
        g.vars()
            .floats("P")
            .map(|f| f.chunks_exact(3).map(|c| m.transform_point(Vec3::new(c[0], c[1], c[2]))).collect())
            .unwrap_or_default()
    };
    let revolve = |s: &mut Surfaces, profile: Vec<[f32; 2]>, thetamax: f32| {
        let Some(from_world) = m.inverse() else { return };
        revolution(s, m, from_world, profile, thetamax.to_radians());
    };
    match &p.geometry {
        Geometry::Sphere { radius, zmin, zmax, thetamax, .. } => {
            let r = radius.abs();
            let (a, b) = (
                (zmin.min(*zmax) / r).clamp(-1.0, 1.0).asin(),
                (zmax.max(*zmin) / r).clamp(-1.0, 1.0).asin(),
            );
            let profile = (0..=PROFILE_STEPS)
                .map(|i| {
                    let phi = a + (b - a) * i as f32 / PROFILE_STEPS as f32;
                    [r * phi.cos(), r * phi.sin()]
                })
                .collect();
            revolve(&mut s, profile, *thetamax);
        }
        Geometry::Cylinder { radius, zmin, zmax, thetamax, .. } => {
            revolve(&mut s, vec![[radius.abs(), *zmin], [radius.abs(), *zmax]], *thetamax)
        }
        Geometry::Cone { height, radius, thetamax, .. } => {
            revolve(&mut s, vec![[radius.abs(), 0.0], [0.0, *height]], *thetamax)
        }
        Geometry::Disk { height, radius, thetamax, .. } => {
            revolve(&mut s, vec![[radius.abs(), *height], [0.0, *height]], *thetamax)
        }
        Geometry::Paraboloid { rmax, zmin, zmax, thetamax, .. } => {
            let profile = (0..=PROFILE_STEPS)
                .map(|i| {
                    let z = zmin + (zmax - zmin) * i as f32 / PROFILE_STEPS as f32;
                    [rmax.abs() * (z / zmax).max(0.0).sqrt(), z]
                })
                .collect();
            revolve(&mut s, profile, *thetamax);
        }
        Geometry::Hyperboloid { point1, point2, thetamax, .. } => {
            let profile = (0..=PROFILE_STEPS)
                .map(|i| {
                    let t = i as f32 / PROFILE_STEPS as f32;
                    let q: [f32; 3] = std::array::from_fn(|c| point1[c] + (point2[c] - point1[c]) * t);
                    [q[0].hypot(q[1]), q[2]]
                })
                .collect();
            revolve(&mut s, profile, *thetamax);
        }
        Geometry::Torus { major_radius, minor_radius, phimin, phimax, thetamax, .. } => {
            let (a, b) = (phimin.to_radians(), phimax.to_radians());
            let profile = (0..=PROFILE_STEPS)
                .map(|i| {
                    let phi = a + (b - a) * i as f32 / PROFILE_STEPS as f32;
                    [major_radius + minor_radius * phi.cos(), minor_radius * phi.sin()]
                })
                .collect();
            revolve(&mut s, profile, *thetamax);
        }
        Geometry::Polygon { .. } => {
            let pts = points(&p.geometry);
            let n = pts.len() as u32;
            faces(&mut s, &pts, &[vec![(0..n).collect()]], false);
        }
        Geometry::GeneralPolygon { loops, .. } => {
            let pts = points(&p.geometry);
            let mut at = 0;
            let face: Vec<Vec<u32>> = loops
                .iter()
                .map(|&n| {
                    at += n;
                    (at - n..at).collect()
                })
                .collect();
            faces(&mut s, &pts, &[face], false);
        }
        Geometry::PointsPolygons { nverts, verts, .. } => {
            let pts = points(&p.geometry);
            let mut at = 0usize;
            let list: Vec<Vec<Vec<u32>>> = nverts
                .iter()
                .map(|&n| {
                    let face = verts.get(at..at + n as usize).unwrap_or_default().to_vec();
                    at += n as usize;
                    vec![face]
                })
                .collect();
            faces(&mut s, &pts, &list, true);
        }
        Geometry::PointsGeneralPolygons { nloops, nverts, verts, .. } => {
            let pts = points(&p.geometry);
            let (mut loop_at, mut at) = (0usize, 0usize);
            let list: Vec<Vec<Vec<u32>>> = nloops
                .iter()
                .map(|&nl| {
                    let counts = nverts.get(loop_at..loop_at + nl as usize).unwrap_or_default();
                    loop_at += nl as usize;
                    counts
                        .iter()
                        .map(|&n| {
                            let l = verts.get(at..at + n as usize).unwrap_or_default().to_vec();
                            at += n as usize;
                            l
                        })
                        .collect()
                })
                .collect();
            faces(&mut s, &pts, &list, true);
        }
        Geometry::SubdivisionMesh { nverts, verts, tags, .. } => {
            let mut at = 0usize;
            let mut uses: HashMap<(u32, u32), u32> = HashMap::new();
            for &n in nverts {
                let face = verts.get(at..at + n as usize).unwrap_or_default();
                at += n as usize;
                for i in 0..face.len() {
                    let (a, b) = (face[i], face[(i + 1) % face.len()]);
                    *uses.entry((a.min(b), a.max(b))).or_default() += 1;
                }
            }
            s.open = uses.values().any(|&n| n != 2) || tags.iter().any(|t| t.name == "hole");
        }
        Geometry::Blobby { .. } => {}
        Geometry::Curves { .. } | Geometry::Points { .. } => s.open = true,
        Geometry::Patch { .. } | Geometry::PatchMesh { .. } | Geometry::NuPatch { .. } => {
            let pts = points(&p.geometry);
            let pw: Vec<Vec3> = p
                .geometry
                .vars()
                .floats("Pw")
                .map(|f| {
                    f.chunks_exact(4)
                        .filter(|c| c[3] != 0.0)
                        .map(|c| m.transform_point(Vec3::new(c[0] / c[3], c[1] / c[3], c[2] / c[3])))
                        .collect()
                })
                .unwrap_or_default();
            let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
            for q in pts.iter().chain(&pw) {
                lo = lo.min(*q);
                hi = hi.max(*q);
            }
            // Control points bound the surface (the hull of a spline).
            if lo.x <= hi.x {
                s.pieces.push(Piece::Unexamined { lo, hi });
            } else {
                s.pieces.push(Piece::Unexamined {
                    lo: Vec3::splat(f32::NEG_INFINITY),
                    hi: Vec3::splat(f32::INFINITY),
                });
            }
        }
    }
    s
}

/// A surface of revolution: one piece, and its open edges — the circles
/// (arcs) its profile's ends sweep off the axis, unless the profile closes
/// on itself, and the profile at both ends of a sweep short of a turn.
fn revolution(s: &mut Surfaces, to_world: Matrix, from_world: Matrix, profile: Vec<[f32; 2]>, sweep: f32) {
    let tau = std::f32::consts::TAU;
    let size = profile.iter().fold(0.0f32, |m, q| m.max(q[0].abs()).max(q[1].abs())).max(1e-6);
    let (first, last) = (profile[0], profile[profile.len() - 1]);
    let closed = (first[0] - last[0]).hypot(first[1] - last[1]) < 1e-4 * size;
    let full = sweep.abs() >= tau * (1.0 - 1e-5);
    let sweep = sweep.clamp(-tau, tau);
    let at = |rho: f32, z: f32, theta: f32| {
        to_world.transform_point(Vec3::new(rho * theta.cos(), rho * theta.sin(), z))
    };
    if !closed {
        for end in [first, last] {
            if end[0].abs() > 1e-4 * size {
                for i in 0..RIM_POINTS {
                    let theta = sweep * (i as f32 + 0.5) / RIM_POINTS as f32;
                    s.edges.push((at(end[0], end[1], theta), 0));
                }
            }
        }
    }
    if !full {
        let step = (profile.len() / 16).max(1);
        for theta in [0.0, sweep] {
            for q in profile.iter().step_by(step).skip(1) {
                s.edges.push((at(q[0], q[1], theta), 0));
            }
        }
    }
    s.pieces.push(Piece::Revolution { to_world, from_world, profile, sweep });
}

/// Polygon faces (each a list of loops of indices into `points`): one
/// piece each, and points along their open edges — every edge of a lone
/// polygon, the edges only one face uses in a mesh (`shared`).
fn faces(s: &mut Surfaces, points: &[Vec3], faces: &[Vec<Vec<u32>>], shared: bool) {
    let mut uses: HashMap<(u32, u32), u32> = HashMap::new();
    if shared {
        for l in faces.iter().flatten() {
            for i in 0..l.len() {
                let (a, b) = (l[i], l[(i + 1) % l.len()]);
                *uses.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
    }
    for face in faces {
        let loops: Vec<Vec<Vec3>> = face
            .iter()
            .map(|l| l.iter().filter_map(|&i| points.get(i as usize).copied()).collect::<Vec<Vec3>>())
            .filter(|l| l.len() >= 3)
            .collect();
        if loops.is_empty() {
            continue;
        }
        let piece = s.pieces.len();
        for l in face {
            for i in 0..l.len() {
                let (a, b) = (l[i], l[(i + 1) % l.len()]);
                if shared && uses.get(&(a.min(b), a.max(b))) == Some(&2) {
                    continue;
                }
                let (Some(&pa), Some(&pb)) = (points.get(a as usize), points.get(b as usize)) else {
                    continue;
                };
                for t in [0.25, 0.5, 0.75] {
                    s.edges.push((pa + (pb - pa) * t, piece));
                }
            }
        }
        s.pieces.push(Piece::Polygon { loops });
    }
}
