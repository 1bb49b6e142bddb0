//! Mathematical built-ins (rsl.md §9). What each gives at the edges of its
//! domain — and what Aqsis and Pixie give there — is in
//! docs/rsl-edge-cases.md; no built-in here returns NaN or an infinity.

use super::{any_active, componentwise, finite, map_f1, map_f2, BuiltinFn};
use crate::exec::{rsl_div, Exec};
use crate::regs::RegFile;
use sheen_rsl::ir::Reg;

pub(super) fn lookup(imp: &str) -> Option<BuiltinFn> {
    Some(match imp {
        "radians" => |_, rf, a, d| map_f1(rf, a, d, f32::to_radians),
        "degrees" => |_, rf, a, d| map_f1(rf, a, d, f32::to_degrees),
        "sin" => |_, rf, a, d| map_f1(rf, a, d, f32::sin),
        "cos" => |_, rf, a, d| map_f1(rf, a, d, f32::cos),
        "tan" => |_, rf, a, d| map_f1(rf, a, d, f32::tan),
        "asin" => |_, rf, a, d| map_f1(rf, a, d, |x| x.clamp(-1.0, 1.0).asin()),
        "acos" => |_, rf, a, d| map_f1(rf, a, d, |x| x.clamp(-1.0, 1.0).acos()),
        "atan" => |_, rf, a, d| map_f1(rf, a, d, f32::atan),
        "atan2" => |_, rf, a, d| map_f2(rf, a, d, f32::atan2),
        "pow" => |_, rf, a, d| map_f2(rf, a, d, pow),
        "pow_componentwise" => |_, rf, a, d| componentwise(rf, a, d, |v| pow(v[0], v[1])),
        "exp" => |_, rf, a, d| map_f1(rf, a, d, |x| finite(x.exp())),
        "sqrt" => sqrt,
        "inversesqrt" => |_, rf, a, d| map_f1(rf, a, d, |x| if x > 0.0 { 1.0 / x.sqrt() } else { 0.0 }),
        "log" => |_, rf, a, d| map_f1(rf, a, d, log),
        "log_base" => |_, rf, a, d| map_f2(rf, a, d, log_base),
        "mod" => |_, rf, a, d| map_f2(rf, a, d, modulo),
        "abs" => |_, rf, a, d| map_f1(rf, a, d, f32::abs),
        "sign" => |_, rf, a, d| map_f1(rf, a, d, sign),
        "floor" => |_, rf, a, d| map_f1(rf, a, d, f32::floor),
        "ceil" => |_, rf, a, d| map_f1(rf, a, d, f32::ceil),
        "round" => |_, rf, a, d| map_f1(rf, a, d, round),
        "step" => |_, rf, a, d| map_f2(rf, a, d, |edge, x| if x < edge { 0.0 } else { 1.0 }),
        "smoothstep" => |_, rf, a, d| componentwise(rf, a, d, |v| smoothstep(v[0], v[1], v[2])),
        "min" => |_, rf, a, d| componentwise(rf, a, d, |v| v.iter().copied().fold(f32::INFINITY, f32::min)),
        "max" => {
            |_, rf, a, d| componentwise(rf, a, d, |v| v.iter().copied().fold(f32::NEG_INFINITY, f32::max))
        }
        "clamp" => |_, rf, a, d| componentwise(rf, a, d, |v| clamp(v[0], v[1], v[2])),
        "mix" => |_, rf, a, d| componentwise(rf, a, d, |v| v[0] * (1.0 - v[2]) + v[1] * v[2]),
        "erf" => |_, rf, a, d| map_f1(rf, a, d, |x| erf(x as f64) as f32),
        "erfc" => |_, rf, a, d| map_f1(rf, a, d, |x| erfc(x as f64) as f32),
        "arraylength" => arraylength,
        _ => return None,
    })
}

fn sqrt(ex: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    if any_active(ex, rf, args[0], |x| x < 0.0) {
        ex.warn("sqrt() of a negative number; the result is 0");
    }
    map_f1(rf, args, dst, |x| if x > 0.0 { x.sqrt() } else { 0.0 });
}

/// `arraylength(a)`: the number of elements of the array argument.
fn arraylength(ex: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    let len = rf.elements(&ex.program.code, args[0]);
    if let Some(d) = dst {
        rf.f[d as usize].fill(len as f32);
    }
}

/// Below this |x| the Taylor series of erf converges without losing more
/// than a few digits of f64; above it the continued fraction of erfc does.
const ERF_SERIES_LIMIT: f64 = 2.5;

/// erf by its Taylor series 2/√π · Σ (−1)ⁿ x²ⁿ⁺¹ / (n!(2n+1)), for small |x|.
fn erf_series(x: f64) -> f64 {
    let x2 = x * x;
    let (mut term, mut sum) = (x, x);
    for n in 1..200 {
        term *= -x2 / n as f64;
        let add = term / (2 * n + 1) as f64;
        sum += add;
        if add.abs() < 1e-17 * sum.abs() {
            break;
        }
    }
    sum * std::f64::consts::FRAC_2_SQRT_PI
}

/// erfc for x ≥ ERF_SERIES_LIMIT by the continued fraction
/// e^(−x²)/√π · 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + …)))), evaluated
/// from the tail.
fn erfc_fraction(x: f64) -> f64 {
    let mut tail = x;
    for k in (1..=60).rev() {
        tail = x + (k as f64 / 2.0) / tail;
    }
    (-x * x).exp() / (std::f64::consts::PI.sqrt() * tail)
}

pub(crate) fn erf(x: f64) -> f64 {
    if x.abs() < ERF_SERIES_LIMIT {
        erf_series(x)
    } else if x.is_nan() {
        0.0
    } else {
        (1.0 - erfc_fraction(x.abs())).copysign(x)
    }
}

pub(crate) fn erfc(x: f64) -> f64 {
    if x >= ERF_SERIES_LIMIT {
        erfc_fraction(x)
    } else if x <= -ERF_SERIES_LIMIT {
        2.0 - erfc_fraction(-x)
    } else if x.is_nan() {
        1.0
    } else {
        1.0 - erf_series(x)
    }
}

/// `lo` when x < lo, else `hi` when x > hi, else x: the order of the RI
/// specification's tests, which Aqsis and Pixie follow, so crossed bounds
/// (lo > hi) give lo below lo and hi from lo up. NaN gives lo.
pub(crate) fn clamp(x: f32, lo: f32, hi: f32) -> f32 {
    if x < lo || x.is_nan() {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// The remainder of a/b with a's sign (C's fmod, exact), plus b when it is
/// negative — what Aqsis and Pixie both compute. For b > 0 that is
/// a − b·floor(a/b), in [0, b); for b < 0 it is what the peers give (the
/// specification defines only b > 0). 0 when b is 0.
pub(crate) fn modulo(a: f32, b: f32) -> f32 {
    if b == 0.0 {
        return 0.0;
    }
    let r = a % b;
    if r.is_nan() {
        0.0
    } else if r < 0.0 {
        let r = r + b;
        // A remainder a hair below 0 plus b rounds to b itself; keep [0, b).
        if r == b && b > 0.0 {
            0.0
        } else {
            r
        }
    } else {
        r
    }
}

/// x^y as C's pow, made finite: a negative base with a fractional exponent
/// (NaN in C) gives 0, as in both peers; 0 to a negative power and overflows
/// (infinities) the largest float.
pub(crate) fn pow(x: f32, y: f32) -> f32 {
    finite(x.powf(y))
}

/// ln x; 0 for x ≤ 0 (Aqsis's answer; C gives −∞ or NaN).
pub(crate) fn log(x: f32) -> f32 {
    if x > 0.0 {
        x.ln()
    } else {
        0.0
    }
}

/// ln x / ln base; 0 when either is ≤ 0 (Aqsis), and base 1 divides by
/// zero as `/` does.
pub(crate) fn log_base(x: f32, base: f32) -> f32 {
    if x > 0.0 && base > 0.0 {
        rsl_div(x.ln(), base.ln())
    } else {
        0.0
    }
}

/// The nearest integer, halves upwards: floor(x + ½), as Aqsis (Pixie
/// truncates instead). Worked in f64, where x + ½ is exact.
pub(crate) fn round(x: f32) -> f32 {
    (x as f64 + 0.5).floor() as f32
}

pub(crate) fn sign(x: f32) -> f32 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// 0 below e0, 1 at or above e1, the cubic 3t² − 2t³ between, tested in
/// that order as Aqsis does: with equal or crossed edges (e0 ≥ e1) a step
/// at e0. (Pixie gives NaN, 0/0, at x = e0 = e1.)
pub(crate) fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    if x < e0 {
        0.0
    } else if x >= e1 {
        1.0
    } else {
        let t = (x - e0) / (e1 - e0);
        t * t * (3.0 - 2.0 * t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mod_of_negatives_is_in_range() {
        assert_eq!(modulo(-1.0, 3.0), 2.0);
        assert_eq!(modulo(7.5, 2.0), 1.5);
        assert_eq!(modulo(-7.5, 2.0), 0.5);
        assert_eq!(modulo(1.0, 0.0), 0.0);
        assert_eq!(modulo(-1e-7, 3.0), 0.0);
        assert_eq!((modulo(1.0, -3.0), modulo(-1.0, -3.0)), (1.0, -4.0));
    }

    #[test]
    fn clamp_tests_the_lower_bound_first() {
        assert_eq!(clamp(0.001, 0.005, 0.0), 0.005);
        assert_eq!(clamp(0.1, 0.3, 0.2), 0.3);
        assert_eq!(clamp(0.5, 0.3, 0.2), 0.2);
        assert_eq!(clamp(0.5, 0.0, 1.0), 0.5);
        assert_eq!(clamp(f32::NAN, 0.0, 1.0), 0.0);
    }

    #[test]
    fn round_takes_halves_upwards() {
        assert_eq!((round(2.5), round(-2.5), round(-0.5), round(-2.7)), (3.0, -2.0, 0.0, -3.0));
        assert_eq!(round(0.499_999_97), 0.0);
    }

    #[test]
    fn smoothstep_matches_the_cubic_and_handles_equal_edges() {
        assert_eq!(smoothstep(0.0, 1.0, -1.0), 0.0);
        assert_eq!(smoothstep(0.0, 1.0, 2.0), 1.0);
        assert!((smoothstep(0.0, 1.0, 0.25) - 0.15625).abs() < 1e-7);
        assert_eq!(smoothstep(0.5, 0.5, 0.4), 0.0);
        assert_eq!(smoothstep(0.5, 0.5, 0.5), 1.0);
    }

    #[test]
    fn sign_has_three_values() {
        assert_eq!((sign(-2.0), sign(0.0), sign(3.0)), (-1.0, 0.0, 1.0));
    }
}
