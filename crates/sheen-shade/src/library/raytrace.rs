//! Ray tracing and renderer extensions (rsl.md §12.2). Sheen has no ray
//! tracer yet: each function gives the value a renderer without one gives —
//! `trace` and `indirectdiffuse` black, `transmission` fully unoccluded,
//! `occlusion` unoccluded, `photonmap`, `caustic`, `bake3d` and `texture3d` nothing —
//! with one warning per shader. `rayinfo` answers for camera rays, and
//! `shadingnormal` is the normal facing the viewer.

use super::{write_t, BuiltinFn};
use crate::exec::Exec;
use crate::regs::RegFile;
use sheen_rsl::ir::Reg;
use std::sync::Arc;

pub(super) fn lookup(imp: &str) -> Option<BuiltinFn> {
    let f: BuiltinFn = match imp {
        "trace" => |ex, rf, a, d| neutral(ex, rf, a, d, "trace", "black", 0.0),
        "transmission" => |ex, rf, a, d| neutral(ex, rf, a, d, "transmission", "full transmission (1)", 1.0),
        "visibility" => |ex, rf, a, d| neutral(ex, rf, a, d, "visibility", "full visibility (1)", 1.0),
        "occlusion" => |ex, rf, a, d| neutral(ex, rf, a, d, "occlusion", "no occlusion (0)", 0.0),
        "indirectdiffuse" => |ex, rf, a, d| neutral(ex, rf, a, d, "indirectdiffuse", "black", 0.0),
        "photonmap" => |ex, rf, a, d| neutral(ex, rf, a, d, "photonmap", "black", 0.0),
        "caustic" => |ex, rf, a, d| neutral(ex, rf, a, d, "caustic", "black", 0.0),
        "bake3d" => |ex, rf, a, d| neutral(ex, rf, a, d, "bake3d", "0 (nothing baked)", 0.0),
        "texture3d" => |ex, rf, a, d| neutral(ex, rf, a, d, "texture3d", "0 (nothing found)", 0.0),
        "bake" => |ex, _, _, _| {
            ex.warn_once_per_shader(
                "bake",
                "`bake()` (2-D texture baking) is not supported yet: nothing is written",
            )
        },
        "rayinfo" => rayinfo,
        // BMRT's raylevel() and isshadowray(): a camera ray, depth 0.
        "raylevel" | "isshadowray" => |_, rf, _, d| {
            if let Some(d) = d {
                rf.f[d as usize].fill(0.0);
            }
        },
        "shadingnormal" => shadingnormal,
        "no_volume" => |_, rf, _, d| {
            if let Some(d) = d {
                rf.f[d as usize].fill(0.0);
            }
        },
        _ => return None,
    };
    Some(f)
}

fn neutral(
    ex: &mut Exec,
    rf: &mut RegFile,
    _: &[Reg],
    dst: Option<Reg>,
    what: &str,
    gives: &str,
    value: f32,
) {
    ex.warn_once_per_shader(what, format!("ray tracing is not supported yet: `{what}()` gives {gives}"));
    if let Some(d) = dst {
        rf.f[d as usize].fill(value);
    }
}

/// `rayinfo(name, output v)`: every point is seen by a camera ray, at depth 0.
fn rayinfo(_: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    let Some(dst) = dst else { return };
    let name = rf.string(args[0], 0).to_string();
    let out = args[1] as usize;
    let is_string = !rf.s[out].is_empty();
    let found = match (name.as_str(), is_string) {
        ("depth" | "diffusedepth" | "speculardepth", false) => {
            rf.f[out].fill(0.0);
            true
        }
        ("type", true) => {
            rf.s[out].fill(Arc::from("camera"));
            true
        }
        _ => false,
    };
    rf.f[dst as usize].fill(found as u8 as f32);
}

/// `shadingnormal(N)`: N turned, if need be, to face the eye (against I).
fn shadingnormal(_: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    let Some(dst) = dst else { return };
    let mut d = rf.take(dst);
    let (n, i) = (rf.triple(args[0]), rf.triple(args[1]));
    write_t(&mut d, |k| if i.at(k).dot(n.at(k)) > 0.0 { -n.at(k) } else { n.at(k) });
    rf.put(dst, d);
}
