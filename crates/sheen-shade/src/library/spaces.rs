//! Coordinate-space built-ins: `transform`, `vtransform`, `ntransform` and
//! the space-qualified constructors (`point "world" (…)`, `matrix "shader" 1`).

use super::{write_t, BuiltinFn};
use crate::exec::Exec;
use crate::lanes;
use crate::regs::{set_matrix, RegFile};
use sheen_math::{Matrix, Vec3};
use sheen_rsl::ir::Reg;

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Point,
    Vector,
    Normal,
}

pub(super) fn lookup(imp: &str) -> Option<BuiltinFn> {
    use Kind::*;
    let f: BuiltinFn = match imp {
        "transform_to" => |ex, rf, a, d| between(ex, rf, None, Some(a[0]), a[1], d, Point),
        "transform" => |ex, rf, a, d| between(ex, rf, Some(a[0]), Some(a[1]), a[2], d, Point),
        "transform_from" => |ex, rf, a, d| between(ex, rf, Some(a[0]), None, a[1], d, Point),
        "vtransform_to" => |ex, rf, a, d| between(ex, rf, None, Some(a[0]), a[1], d, Vector),
        "vtransform" => |ex, rf, a, d| between(ex, rf, Some(a[0]), Some(a[1]), a[2], d, Vector),
        "vtransform_from" => |ex, rf, a, d| between(ex, rf, Some(a[0]), None, a[1], d, Vector),
        "ntransform_to" => |ex, rf, a, d| between(ex, rf, None, Some(a[0]), a[1], d, Normal),
        "ntransform" => |ex, rf, a, d| between(ex, rf, Some(a[0]), Some(a[1]), a[2], d, Normal),
        "ntransform_from" => |ex, rf, a, d| between(ex, rf, Some(a[0]), None, a[1], d, Normal),
        "transform_matrix" => |_, rf, a, d| by_matrix(rf, a, d, Point),
        "vtransform_matrix" => |_, rf, a, d| by_matrix(rf, a, d, Vector),
        "ntransform_matrix" => |_, rf, a, d| by_matrix(rf, a, d, Normal),
        "transform_from_matrix" => |ex, rf, a, d| from_then_matrix(ex, rf, a, d, Point),
        "vtransform_from_matrix" => |ex, rf, a, d| from_then_matrix(ex, rf, a, d, Vector),
        "ntransform_from_matrix" => |ex, rf, a, d| from_then_matrix(ex, rf, a, d, Normal),
        "matrix_from" => matrix_from,
        _ => return None,
    };
    Some(f)
}

/// The matrix carrying `kind` values by `m` (normals by its inverse transpose).
fn for_kind(m: Matrix, kind: Kind) -> Matrix {
    match kind {
        Kind::Normal => m.normal_matrix(),
        _ => m,
    }
}

#[inline]
fn apply(m: &Matrix, v: Vec3, kind: Kind) -> Vec3 {
    match kind {
        Kind::Point => m.transform_point(v),
        Kind::Vector | Kind::Normal => m.transform_vector(v),
    }
}

/// The matrix from "current" to the named space, or identity with a warning.
fn current_to(ex: &mut Exec, name: &str) -> Matrix {
    match ex.space_to_current(name).and_then(|m| m.inverse()) {
        Some(m) => m,
        None => {
            ex.warn(format!("unknown coordinate system \"{name}\"; the value is left unchanged"));
            Matrix::IDENTITY
        }
    }
}

fn to_current(ex: &mut Exec, name: &str) -> Matrix {
    match ex.space_to_current(name) {
        Some(m) => m,
        None => {
            ex.warn(format!("unknown coordinate system \"{name}\"; the value is left unchanged"));
            Matrix::IDENTITY
        }
    }
}

/// From space `from` (default "current") to space `to` (default "current").
fn between(
    ex: &mut Exec,
    rf: &mut RegFile,
    from: Option<Reg>,
    to: Option<Reg>,
    v: Reg,
    dst: Option<Reg>,
    kind: Kind,
) {
    let Some(dst) = dst else { return };
    let lanes = rf.lanes(dst);
    let names = [from, to];
    let matrix = |ex: &mut Exec, rf: &RegFile, i: usize| {
        let a = from.map(|r| to_current(ex, rf.string(r, i))).unwrap_or(Matrix::IDENTITY);
        let b = to.map(|r| current_to(ex, rf.string(r, i))).unwrap_or(Matrix::IDENTITY);
        for_kind(a * b, kind)
    };
    let mut d = rf.take(dst);
    if names.iter().flatten().all(|&r| rf.s[r as usize].len() <= 1) {
        // One pair of spaces for the grid: one matrix, a lane loop.
        let m = matrix(ex, rf, 0);
        lanes::map(rf.planes::<3>(v), lanes::split::<3>(&mut d), |[x, y, z]| {
            apply(&m, Vec3::new(x, y, z), kind).to_array()
        });
    } else {
        // The lane whose names gave the matrix in hand.
        let mut cached: Option<(usize, Matrix)> = None;
        for i in 0..lanes {
            let m = match cached {
                Some((j, m)) if names.iter().flatten().all(|&r| rf.string(r, i) == rf.string(r, j)) => m,
                _ => {
                    let m = matrix(ex, rf, i);
                    cached = Some((i, m));
                    m
                }
            };
            let x = rf.triple(v).at(i);
            crate::regs::set3(&mut d, lanes, i, apply(&m, x, kind));
        }
    }
    rf.put(dst, d);
}

/// `transform(m, p)`: p · m (with the homogeneous divide for points).
fn by_matrix(rf: &mut RegFile, args: &[Reg], dst: Option<Reg>, kind: Kind) {
    let Some(dst) = dst else { return };
    let mut d = rf.take(dst);
    let (m, v) = (rf.matrix(args[0]), rf.triple(args[1]));
    write_t(&mut d, |i| apply(&for_kind(m.at(i), kind), v.at(i), kind));
    rf.put(dst, d);
}

/// `transform(fromspace, m, p)`: p taken from `fromspace` to "current",
/// then by m (Pixie's and PRMan's meaning), in two steps so that each
/// point transform makes its own homogeneous divide.
fn from_then_matrix(ex: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>, kind: Kind) {
    let Some(dst) = dst else { return };
    let lanes = rf.lanes(dst);
    let mut cached: Option<(usize, Matrix)> = None;
    let mut d = rf.take(dst);
    let (m, v) = (rf.matrix(args[1]), rf.triple(args[2]));
    for i in 0..lanes {
        let from = match cached {
            Some((j, f)) if rf.string(args[0], i) == rf.string(args[0], j) => f,
            _ => {
                let f = for_kind(to_current(ex, rf.string(args[0], i)), kind);
                cached = Some((i, f));
                f
            }
        };
        let current = apply(&from, v.at(i), kind);
        crate::regs::set3(&mut d, lanes, i, apply(&for_kind(m.at(i), kind), current, kind));
    }
    rf.put(dst, d);
}

/// `matrix "space" m`: m expressed relative to a space, i.e.
/// (current→space)·m (rsl.md §3).
fn matrix_from(ex: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    let Some(dst) = dst else { return };
    let lanes = rf.lanes(dst);
    let name = rf.string(args[0], 0).to_string();
    let c = current_to(ex, &name);
    let mut d = rf.take(dst);
    let m = rf.matrix(args[1]);
    for i in 0..lanes {
        set_matrix(&mut d, lanes, i, &(c * m.at(i)));
    }
    rf.put(dst, d);
}
