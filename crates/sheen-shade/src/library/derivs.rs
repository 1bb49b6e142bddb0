//! Derivatives over the grid (rsl.md §13, reyes.md §6): centred differences
//! inside, second-order one-sided differences on the edges, first-order with
//! two points, zero with one point or a uniform argument.

use super::{write_t, BuiltinFn};
use crate::exec::{safe_div, Exec};
use crate::grid::{Global, Grid};
use crate::regs::RegFile;
use crate::{ObjectInfo, ShadingEnv};
use sheen_math::Vec3;
use sheen_rsl::ir::Reg;

pub(super) fn lookup(imp: &str) -> Option<BuiltinFn> {
    let f: BuiltinFn = match imp {
        "Du" => |ex, rf, a, d| derivative(ex, rf, a[0], d, Dir::U),
        "Dv" => |ex, rf, a, d| derivative(ex, rf, a[0], d, Dir::V),
        "Deriv" => deriv,
        "calculatenormal" => calculatenormal,
        "area" => area,
        _ => return None,
    };
    Some(f)
}

#[derive(Clone, Copy, PartialEq)]
pub(super) enum Dir {
    U,
    V,
}

/// The derivative of one plane of `n = nu·nv` values along u or v, divided
/// by the parametric step, into `out`.
pub(super) fn diff_plane(f: &[f32], out: &mut [f32], nu: usize, nv: usize, dir: Dir, step: f32) {
    let (count, stride, lines, line_stride) = match dir {
        Dir::U => (nu, 1, nv, nu),
        Dir::V => (nv, nu, nu, 1),
    };
    if count < 2 || step == 0.0 {
        out.fill(0.0);
        return;
    }
    let inv = 1.0 / step;
    for line in 0..lines {
        let at = |k: usize| line * line_stride + k * stride;
        if count == 2 {
            let d = (f[at(1)] - f[at(0)]) * inv;
            out[at(0)] = d;
            out[at(1)] = d;
            continue;
        }
        let half = 0.5 * inv;
        // −3f0 + 4f1 − f2 written as differences, so a constant gives 0.
        let (f0, f1, f2) = (f[at(0)], f[at(1)], f[at(2)]);
        out[at(0)] = (4.0 * (f1 - f0) - (f2 - f0)) * half;
        for k in 1..count - 1 {
            out[at(k)] = (f[at(k + 1)] - f[at(k - 1)]) * half;
        }
        let l = count - 1;
        let (f0, f1, f2) = (f[at(l)], f[at(l - 1)], f[at(l - 2)]);
        out[at(l)] = (4.0 * (f0 - f1) - (f0 - f2)) * half;
    }
}

/// The lines of a diced grid whose points all coincide — the rows at a
/// sphere's or paraboloid's pole, the column at a cone's apex, a collapsed
/// patch edge — where differences along the line are 0 though the surface
/// is well defined there.
#[derive(Clone, Debug, Default)]
pub(crate) struct Degenerate {
    /// Per row (along u) and per column (along v): collapsed.
    rows: Vec<bool>,
    columns: Vec<bool>,
    any: bool,
}

impl Degenerate {
    /// Finds the collapsed lines of a (single-block) grid from its points.
    pub(crate) fn find(&mut self, grid: &Grid) {
        let (nu, nv) = (grid.nu, grid.nv);
        self.any = false;
        self.rows.clear();
        self.columns.clear();
        if grid.blocks != 1 || nu < 2 || nv < 2 {
            return;
        }
        let p = grid.plane(Global::P);
        let n = nu * nv;
        if p.len() < 3 * n {
            return;
        }
        let at = |k: usize| Vec3::new(p[k], p[n + k], p[2 * n + k]);
        let tiny = (largest_magnitude(&p[..3 * n]) * 1e-6).max(f32::MIN_POSITIVE);
        // A line is collapsed when all its `count` points, the k-th at
        // index `index(k)`, lie within `tiny` of the first.
        let collapsed = |count: usize, index: &dyn Fn(usize) -> usize| {
            let first = at(index(0));
            (1..count).all(|k| (at(index(k)) - first).length() <= tiny)
        };
        self.rows.extend((0..nv).map(|j| collapsed(nu, &|i| j * nu + i)));
        self.columns.extend((0..nu).map(|i| collapsed(nv, &|j| j * nu + i)));
        // A grid collapsed everywhere has no proper line to borrow from.
        self.any = (self.rows.contains(&true) && self.rows.contains(&false))
            || (self.columns.contains(&true) && self.columns.contains(&false));
    }

    /// Forgets the lines found: for a shader that takes no derivatives,
    /// which need not pay for finding them.
    pub(crate) fn clear(&mut self) {
        self.any = false;
        self.rows.clear();
        self.columns.clear();
    }

    /// The nearest line (row along `Dir::U`, column along `Dir::V`) to
    /// `line` that is not collapsed.
    fn nearest_proper(&self, line: usize, dir: Dir) -> Option<usize> {
        let collapsed = match dir {
            Dir::U => &self.rows,
            Dir::V => &self.columns,
        };
        let lines = collapsed.len();
        (1..lines).find_map(|d| {
            [line.checked_sub(d), Some(line + d)].into_iter().flatten().find(|&k| k < lines && !collapsed[k])
        })
    }

    /// The collapsed lines along `dir` with the proper line each borrows from.
    fn borrowings(&self, dir: Dir) -> impl Iterator<Item = (usize, usize)> + '_ {
        let collapsed = match dir {
            Dir::U => &self.rows,
            Dir::V => &self.columns,
        };
        let lines = if self.any { collapsed.len() } else { 0 };
        (0..lines).filter(|&l| collapsed[l]).filter_map(move |l| Some((l, self.nearest_proper(l, dir)?)))
    }

    /// Gives each collapsed line of `out` (derivatives of one plane along
    /// `dir`) the values of its nearest line that is not collapsed.
    fn patch(&self, out: &mut [f32], nu: usize, nv: usize, dir: Dir) {
        if !self.any || out.len() != nu * nv || self.rows.len() != nv || self.columns.len() != nu {
            return;
        }
        for (line, from) in self.borrowings(dir) {
            match dir {
                Dir::U => out.copy_within(from * nu..(from + 1) * nu, line * nu),
                Dir::V => {
                    for j in 0..nv {
                        out[j * nu + line] = out[j * nu + from];
                    }
                }
            }
        }
    }

    /// Gives every point of a collapsed line of `normals` (planar, 3 × n,
    /// of points `p`) one normal: that of the plane through its nearest
    /// proper line — at a pole or an apex, the ring of points around it,
    /// whose plane is square to the axis however much of the revolution
    /// the grid spans — or, where that line is straight (a collapsed patch
    /// edge), the mean of its normals. Facing and length are those of the
    /// mean.
    fn pool_normals(&self, normals: &mut [f32], p: &[f32], nu: usize, nv: usize) {
        let n = nu * nv;
        if !self.any
            || normals.len() != 3 * n
            || p.len() != 3 * n
            || self.rows.len() != nv
            || self.columns.len() != nu
        {
            return;
        }
        for dir in [Dir::U, Dir::V] {
            let (length, index): (usize, fn(usize, usize, usize) -> usize) = match dir {
                Dir::U => (nu, |line, k, nu| line * nu + k),
                Dir::V => (nv, |line, k, nu| k * nu + line),
            };
            for (line, from) in self.borrowings(dir) {
                let mean = (0..length).fold(Vec3::ZERO, |m, k| m + at(normals, n, index(from, k, nu)))
                    / length as f32;
                let ring = |k: usize| at(p, n, index(from, k, nu));
                let (a, b) = (ring(length / 3) - ring(0), ring(2 * length / 3) - ring(0));
                let across = a.cross(b);
                // Not straight: the sine of the angle at ring(0) above 1e-3.
                let normal = if length >= 3 && across.length() > 1e-3 * a.length() * b.length() {
                    let facing = if across.dot(mean) < 0.0 { -1.0 } else { 1.0 };
                    across.normalize() * (facing * mean.length())
                } else {
                    mean
                };
                for k in 0..length {
                    for (c, v) in [normal.x, normal.y, normal.z].into_iter().enumerate() {
                        normals[c * n + index(line, k, nu)] = v;
                    }
                }
            }
        }
    }
}

/// The largest |v| of `values` (0 for none), in independent lanes so that
/// it vectorises; the maximum of the same numbers in any order, NaNs
/// ignored as `f32::max` ignores them.
fn largest_magnitude(values: &[f32]) -> f32 {
    const LANES: usize = 16;
    let mut lanes = [0.0f32; LANES];
    let mut chunks = values.chunks_exact(LANES);
    for chunk in &mut chunks {
        for (m, v) in lanes.iter_mut().zip(chunk) {
            *m = m.max(v.abs());
        }
    }
    let rest = chunks.remainder().iter().fold(0.0f32, |m, v| m.max(v.abs()));
    lanes.iter().fold(rest, |m, &v| m.max(v))
}

/// The derivative along u or v of one plane of a grid's values, block by
/// block (a grid of ray hits is many small blocks, each with its own
/// steps); on the collapsed lines of a diced grid, that of the nearest
/// proper line.
pub(super) fn diff_grid(ex: &Exec, f: &[f32], out: &mut [f32], dir: Dir) {
    diff_blocks(f, out, ex.nu, ex.nv, ex.steps, dir);
    ex.degenerate.patch(out, ex.nu, ex.nv, dir);
}

fn diff_blocks(f: &[f32], out: &mut [f32], nu: usize, nv: usize, steps: &[(f32, f32)], dir: Dir) {
    let block = nu * nv;
    if block == 0 || f.len() != block * steps.len() || out.len() != f.len() {
        out.fill(0.0);
        return;
    }
    for ((f, out), &(du, dv)) in f.chunks(block).zip(out.chunks_mut(block)).zip(steps) {
        diff_plane(f, out, nu, nv, dir, if dir == Dir::U { du } else { dv });
    }
}

fn derivative(ex: &mut Exec, rf: &mut RegFile, a: Reg, dst: Option<Reg>, dir: Dir) {
    let Some(dst) = dst else { return };
    let mut d = rf.take(dst);
    let src = &rf.f[a as usize];
    if rf.lanes(a) != ex.n || rf.lanes(dst) != ex.n {
        d.fill(0.0);
    } else {
        let n = ex.n;
        for (o, s) in d.chunks_mut(n).zip(src.chunks(n)) {
            diff_grid(ex, s, o, dir);
        }
    }
    rf.put(dst, d);
}

/// `Deriv(num, den)`: Du(num)/Du(den) + Dv(num)/Dv(den) per component, a
/// term whose Du(den) or Dv(den) is 0 counting 0.
fn deriv(ex: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    let Some(dst) = dst else { return };
    let mut d = rf.take(dst);
    let n = ex.n;
    let (num, den) = (args[0], args[1]);
    if rf.lanes(num) != n || rf.lanes(den) != n || rf.lanes(dst) != n {
        d.fill(0.0);
        rf.put(dst, d);
        return;
    }
    let mut den_u = vec![0.0; n];
    let mut den_v = vec![0.0; n];
    diff_grid(ex, &rf.f[den as usize], &mut den_u, Dir::U);
    diff_grid(ex, &rf.f[den as usize], &mut den_v, Dir::V);
    let mut num_v = vec![0.0; n];
    for (o, s) in d.chunks_mut(n).zip(rf.f[num as usize].chunks(n)) {
        diff_grid(ex, s, o, Dir::U);
        diff_grid(ex, s, &mut num_v, Dir::V);
        for i in 0..n {
            o[i] = safe_div(o[i], den_u[i]) + safe_div(num_v[i], den_v[i]);
        }
    }
    rf.put(dst, d);
}

/// Du(P) and Dv(P) of a planar triple of the grid's points (those of the
/// nearest proper line on collapsed ones).
fn tangents(
    p: &[f32],
    nu: usize,
    nv: usize,
    steps: &[(f32, f32)],
    degenerate: &Degenerate,
) -> (Vec<f32>, Vec<f32>) {
    let n = p.len() / 3;
    let mut pu = vec![0.0; 3 * n];
    let mut pv = vec![0.0; 3 * n];
    for c in 0..3 {
        let (u, v) = (&mut pu[c * n..(c + 1) * n], &mut pv[c * n..(c + 1) * n]);
        diff_blocks(&p[c * n..(c + 1) * n], u, nu, nv, steps, Dir::U);
        diff_blocks(&p[c * n..(c + 1) * n], v, nu, nv, steps, Dir::V);
        degenerate.patch(u, nu, nv, Dir::U);
        degenerate.patch(v, nu, nv, Dir::V);
    }
    (pu, pv)
}

#[inline]
fn at(v: &[f32], n: usize, i: usize) -> Vec3 {
    Vec3::new(v[i], v[n + i], v[2 * n + i])
}

/// The sign that makes Du(P)×Dv(P) agree with the primitive's Ng: negative
/// when object space is mirrored relative to camera space, flipped again when
/// the orientation is reversed.
fn orientation_sign(object_to_current: &sheen_math::Matrix, flip: bool) -> f32 {
    let mirrored = object_to_current.determinant() < 0.0;
    if mirrored != flip {
        -1.0
    } else {
        1.0
    }
}

fn calculatenormal(ex: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    let Some(dst) = dst else { return };
    let mut d = rf.take(dst);
    let n = ex.n;
    if rf.lanes(args[0]) != n {
        d.fill(0.0);
    } else {
        let (pu, pv) = tangents(&rf.f[args[0] as usize], ex.nu, ex.nv, ex.steps, ex.degenerate);
        let sign = orientation_sign(&ex.object_to_current, ex.flip_normals);
        write_t(&mut d, |i| at(&pu, n, i).cross(at(&pv, n, i)) * sign);
        ex.degenerate.pool_normals(&mut d, &rf.f[args[0] as usize], ex.nu, ex.nv);
    }
    rf.put(dst, d);
}

/// `area(P)`: |Du(P)·du × Dv(P)·dv|, the micropolygon's area.
fn area(ex: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    let Some(dst) = dst else { return };
    let mut d = rf.take(dst);
    let n = ex.n;
    if rf.lanes(args[0]) != n {
        d.fill(0.0);
    } else {
        let (pu, pv) = tangents(&rf.f[args[0] as usize], ex.nu, ex.nv, ex.steps, ex.degenerate);
        let block = (ex.nu * ex.nv).max(1);
        for (i, o) in d.iter_mut().enumerate() {
            let (du, dv) = ex.steps.get(i / block).copied().unwrap_or((ex.du, ex.dv));
            *o = (at(&pu, n, i) * du).cross(at(&pv, n, i) * dv).length();
        }
    }
    rf.put(dst, d);
}

/// After displacement: Ng, dPdu and dPdv from the displaced points.
pub(crate) fn recompute_ng(grid: &mut Grid, env: &ShadingEnv, object: &ObjectInfo) {
    let (nu, nv, n) = (grid.nu, grid.nv, grid.len());
    if nu < 2 || nv < 2 {
        return;
    }
    let block = nu * nv;
    let steps: Vec<(f32, f32)> =
        (0..n).step_by(block).map(|k| (grid.plane(Global::du)[k], grid.plane(Global::dv)[k])).collect();
    let mut degenerate = Degenerate::default();
    degenerate.find(grid);
    let (pu, pv) = tangents(grid.plane(Global::P), nu, nv, &steps, &degenerate);
    let sign = orientation_sign(&(object.object_to_world * env.world_to_camera), object.flip_normals);
    let mut normals = vec![0.0; 3 * n];
    for i in 0..n {
        let ng = at(&pu, n, i).cross(at(&pv, n, i)) * sign;
        for (c, v) in [ng.x, ng.y, ng.z].into_iter().enumerate() {
            normals[c * n + i] = v;
        }
    }
    degenerate.pool_normals(&mut normals, grid.plane(Global::P), nu, nv);
    for i in 0..n {
        let ng = at(&normals, n, i).normalize();
        if ng != Vec3::ZERO {
            grid.set3(Global::Ng, i, ng);
        }
    }
    grid.plane_mut(Global::dPdu).copy_from_slice(&pu);
    grid.plane_mut(Global::dPdv).copy_from_slice(&pv);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_are_exact_for_quadratics() {
        // f(u) = u² on u = 0, 0.1, …: Du = 2u everywhere, edges included.
        let (nu, nv, du) = (6, 2, 0.1f32);
        let f: Vec<f32> = (0..nu * nv).map(|k| ((k % nu) as f32 * du).powi(2)).collect();
        let mut out = vec![0.0; f.len()];
        diff_plane(&f, &mut out, nu, nv, Dir::U, du);
        for (k, o) in out.iter().enumerate() {
            let u = (k % nu) as f32 * du;
            assert!((o - 2.0 * u).abs() < 1e-4, "at {k}: {o} vs {}", 2.0 * u);
        }
        let mut dv = vec![0.0; f.len()];
        diff_plane(&f, &mut dv, nu, nv, Dir::V, 0.5);
        assert!(dv.iter().all(|&x| x == 0.0));
    }
}
