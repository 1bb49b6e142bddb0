//! `spline` (rsl.md §9.1): a uniform cubic spline through control values
//! (floats or triples, given one by one or as an array), with the basis
//! matrices and steps of RIB `Basis` and the "linear" basis.
//!
//! With `count` values and step `s` there are (count − 4)/s + 1 segments
//! (values past the last whole segment are unused); v (clamped to [0, 1])
//! picks segment seg = min(⌊v·nsegs⌋, nsegs − 1) at f = v·nsegs − seg, and
//! the result is [f³ f² f 1]·B·[c(seg·s) … c(seg·s + 3)].

use super::BuiltinFn;
use crate::exec::Exec;
use crate::regs::RegFile;
use sheen_rsl::ir::Reg;

pub(super) fn lookup(imp: &str) -> Option<BuiltinFn> {
    let f: BuiltinFn = match imp {
        "spline" => |ex, rf, a, d| spline(ex, rf, None, a[0], Controls::Args(&a[1..]), d),
        "spline_basis" => |ex, rf, a, d| spline(ex, rf, Some(a[0]), a[1], Controls::Args(&a[2..]), d),
        "spline_array" => |ex, rf, a, d| spline(ex, rf, None, a[0], Controls::Array(a[1]), d),
        "spline_basis_array" => |ex, rf, a, d| spline(ex, rf, Some(a[0]), a[1], Controls::Array(a[2]), d),
        _ => return None,
    };
    Some(f)
}

/// A basis matrix (row 0 multiplies f³) and the step between segments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Basis {
    pub m: [[f32; 4]; 4],
    pub step: usize,
}

impl Basis {
    pub(crate) const CATMULL_ROM: Basis = Basis {
        m: [[-0.5, 1.5, -1.5, 0.5], [1.0, -2.5, 2.0, -0.5], [-0.5, 0.0, 0.5, 0.0], [0.0, 1.0, 0.0, 0.0]],
        step: 1,
    };

    pub(crate) fn named(name: &str) -> Option<Basis> {
        const SIXTH: f32 = 1.0 / 6.0;
        Some(match name {
            "catmull-rom" => Basis::CATMULL_ROM,
            "bezier" => Basis {
                m: [
                    [-1.0, 3.0, -3.0, 1.0],
                    [3.0, -6.0, 3.0, 0.0],
                    [-3.0, 3.0, 0.0, 0.0],
                    [1.0, 0.0, 0.0, 0.0],
                ],
                step: 3,
            },
            "bspline" | "b-spline" => Basis {
                m: [
                    [-SIXTH, 0.5, -0.5, SIXTH],
                    [0.5, -1.0, 0.5, 0.0],
                    [-0.5, 0.0, 0.5, 0.0],
                    [SIXTH, 4.0 * SIXTH, SIXTH, 0.0],
                ],
                step: 1,
            },
            "hermite" => Basis {
                m: [
                    [2.0, 1.0, -2.0, 1.0],
                    [-3.0, -2.0, 3.0, -1.0],
                    [0.0, 1.0, 0.0, 0.0],
                    [1.0, 0.0, 0.0, 0.0],
                ],
                step: 2,
            },
            "power" => Basis {
                m: [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]],
                step: 4,
            },
            // Linear interpolation between the second and the next-to-last
            // values, the end values shaping nothing (as for catmull-rom).
            "linear" => {
                Basis { m: [[0.0; 4], [0.0; 4], [0.0, -1.0, 1.0, 0.0], [0.0, 1.0, 0.0, 0.0]], step: 1 }
            }
            _ => return None,
        })
    }

    /// The first control value's index and the four weights at v for
    /// `count` values (count ≥ 4).
    pub(crate) fn weights(&self, count: usize, v: f32) -> (usize, [f32; 4]) {
        let nsegs = (count - 4) / self.step + 1;
        let t = v.clamp(0.0, 1.0) * nsegs as f32;
        let seg = (t.floor() as usize).min(nsegs - 1);
        let f = t - seg as f32;
        let powers = [f * f * f, f * f, f, 1.0];
        let mut w = [0.0f32; 4];
        for (j, wj) in w.iter_mut().enumerate() {
            *wj = (0..4).map(|r| powers[r] * self.m[r][j]).sum();
        }
        (seg * self.step, w)
    }
}

/// Where the control values are: one register each, or one array register.
#[derive(Clone, Copy)]
enum Controls<'a> {
    Args(&'a [Reg]),
    Array(Reg),
}

impl Controls<'_> {
    fn count(&self, ex: &Exec, rf: &RegFile) -> usize {
        match self {
            Controls::Args(a) => a.len(),
            Controls::Array(r) => rf.elements(&ex.program.code, *r),
        }
    }

    /// Component `c` of control value `k` at point `i`, with `comps`
    /// components per value.
    #[inline]
    fn get(&self, rf: &RegFile, comps: usize, k: usize, c: usize, i: usize) -> f32 {
        let (r, plane) = match self {
            Controls::Args(a) => (a[k], c),
            Controls::Array(r) => (*r, k * comps + c),
        };
        let lanes = rf.lanes(r);
        rf.f[r as usize][plane * lanes + if lanes > 1 { i } else { 0 }]
    }
}

fn spline(ex: &mut Exec, rf: &mut RegFile, basis: Option<Reg>, v: Reg, ctl: Controls, dst: Option<Reg>) {
    let Some(dst) = dst else { return };
    let count = ctl.count(ex, rf);
    let lanes = rf.lanes(dst);
    let mut d = rf.take(dst);
    let comps = d.len() / lanes.max(1);
    let varying_basis = basis.is_some_and(|b| rf.s[b as usize].len() > 1);
    // The basis of the previous point, looked up again only when the name
    // changes (a varying basis name is rare).
    let mut current: Option<(usize, Basis)> = None;
    for i in 0..lanes {
        let at = if varying_basis { i } else { 0 };
        let b = match current {
            Some((k, b)) if k == at || basis.is_some_and(|r| rf.string(r, k) == rf.string(r, at)) => b,
            _ => {
                let b = choose_basis(ex, basis.map(|r| rf.string(r, at)), count);
                current = Some((at, b));
                b
            }
        };
        if count < 4 {
            for c in 0..comps {
                d[c * lanes + i] = 0.0;
            }
            continue;
        }
        let x = rf.float(v).at(i);
        let (first, w) = b.weights(count, if x.is_nan() { 0.0 } else { x });
        for c in 0..comps {
            d[c * lanes + i] = (0..4).map(|j| w[j] * ctl.get(rf, comps, first + j, c, i)).sum();
        }
    }
    rf.put(dst, d);
}

/// The named basis (catmull-rom by default), with warnings for an unknown
/// name and for a count of values the basis cannot use whole.
fn choose_basis(ex: &mut Exec, name: Option<&str>, count: usize) -> Basis {
    let b = match name {
        None => Basis::CATMULL_ROM,
        Some(n) => Basis::named(n).unwrap_or_else(|| {
            ex.warn(format!(
                "spline(): there is no basis \"{n}\" (use \"catmull-rom\", \"bezier\", \"bspline\", \"hermite\", \"power\" or \"linear\"); catmull-rom is used"
            ));
            Basis::CATMULL_ROM
        }),
    };
    if count < 4 {
        ex.warn(format!("spline() needs at least 4 control values but has {count}; the result is 0"));
        return b;
    }
    let unused = (count - 4) % b.step;
    if unused > 0 {
        ex.warn(format!(
            "spline(): with this basis the number of control values should be 4 plus a multiple of {}; the last {unused} are unused",
            b.step
        ));
    }
    b
}
