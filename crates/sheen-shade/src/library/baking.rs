//! Baking and point clouds (rsl2.md §§8–9): `bake3d` writes a grid's
//! points (position, normal, a radius from the micropolygon's size, the
//! named channels) to a point cloud, `texture3d` reads channels back,
//! `bake` writes 2-D (s, t, value) records, and `occlusion` and
//! `indirectdiffuse` given a point cloud (`"pointbased" 1` with a
//! `"filename"`, or, as in Aqsis, a `"filename"` alone) gather its discs
//! instead of tracing rays.
//!
//! What a frame bakes goes to the frame's [`sheen_tex::bake::BakeStore`]
//! and is written when the frame ends. Only grids the camera sees bake: a
//! grid of ray hits is a scatter of points with no micropolygon size.
//! Under constant shading a grid is shaded at its micropolygons' centres,
//! so each micropolygon gives exactly one point (its last row and column
//! of points lie beyond the surface and are left out), with the radius
//! that reaches its corners; `"interpolate" 1` on a grid shaded at its
//! corners averages each micropolygon's four corners, as Aqsis does.

use super::{optional_pairs, BuiltinFn};
use crate::exec::Exec;
use crate::regs::RegFile;
use sheen_math::{Matrix, Vec3};
use sheen_rsl::ir::Reg;
use sheen_rsl::ValueType;
use sheen_tex::pointbased::{Gather, MicroBuffer, Sides};
use sheen_tex::points::ChannelType;
use std::f32::consts::PI;

pub(super) fn lookup(imp: &str) -> Option<BuiltinFn> {
    let f: BuiltinFn = match imp {
        "bake3d" => bake3d,
        "texture3d" => texture3d,
        "bake" => bake,
        _ => return None,
    };
    Some(f)
}

/// The channel type of a register holding one value, if it can be baked.
fn channel_type(ex: &Exec, r: Reg) -> Option<ChannelType> {
    let info = ex.program.code.regs.get(r as usize)?;
    if info.len() != 1 {
        return None;
    }
    Some(match info.ty {
        ValueType::Float => ChannelType::Float,
        ValueType::Color => ChannelType::Color,
        ValueType::Point => ChannelType::Point,
        ValueType::Vector => ChannelType::Vector,
        ValueType::Normal => ChannelType::Normal,
        ValueType::Matrix => ChannelType::Matrix,
        _ => return None,
    })
}

/// Component `c` of register `r` at point `i`.
#[inline]
fn at(rf: &RegFile, r: Reg, c: usize, i: usize) -> f32 {
    let lanes = rf.lanes(r).max(1);
    let v = &rf.f[r as usize];
    v.get(c * lanes + if lanes > 1 { i } else { 0 }).copied().unwrap_or(0.0)
}

/// The matrix from "current" to the space `name`, or `None` (with a
/// warning) when there is no such space.
fn current_to(ex: &mut Exec, name: &str, what: &str) -> Option<Matrix> {
    let m = ex.space_to_current(name).and_then(|m| m.inverse());
    if m.is_none() {
        ex.warn(format!("`{what}` names the unknown coordinate system \"{name}\"; nothing is done"));
    }
    m
}

/// The points of the grid that stand for a micropolygon (or, on a grid
/// shaded at its corners without interpolation, every point).
fn kept_point(ex: &Exec, i: usize, interpolate: bool) -> bool {
    let (nu, nv) = (ex.nu.max(1), ex.nv.max(1));
    if !(ex.centred || interpolate) || nu < 2 || nv < 2 {
        return true;
    }
    let k = i % (nu * nv);
    k % nu != nu - 1 && k / nu != nv - 1
}

/// `bake3d(file, displaychannels, P, N, "name", value, …)`: writes each
/// active point, giving 1 where it was written.
fn bake3d(ex: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    if let Some(d) = dst {
        rf.f[d as usize].fill(0.0);
    }
    if args.len() < 4 {
        return;
    }
    let file = rf.string(args[0], 0).to_string();
    let display = rf.string(args[1], 0).to_string();
    let (preg, nreg) = (args[2], args[3]);
    let (mut interpolate, mut radius, mut scale, mut space) = (false, None, None, "world".to_string());
    let mut channels: Vec<(String, ChannelType, Reg)> = vec![];
    for (name, v) in optional_pairs(ex, rf, &args[4..], "bake3d") {
        match name.as_str() {
            "interpolate" => interpolate = at(rf, v, 0, 0) != 0.0,
            "radius" => radius = Some(v),
            "radiusscale" => scale = Some(v),
            "coordsystem" => space = rf.s[v as usize].first().map_or(space, |s| s.to_string()),
            _ => match channel_type(ex, v) {
                Some(ty) => channels.push((name, ty, v)),
                None => ex.warn(format!(
                    "`bake3d` cannot bake \"{name}\" (only a float, colour, point, vector, normal or matrix); \
                     it is not written"
                )),
            },
        }
    }
    // PRMan writes only the channels listed; Aqsis all of them. A list
    // that names none of the channels given is taken as Aqsis takes it.
    let listed: Vec<&str> = display.split(',').map(str::trim).filter(|s| !s.is_empty()).collect();
    if channels.iter().any(|c| listed.contains(&c.0.as_str())) {
        channels.retain(|c| listed.contains(&c.0.as_str()));
    }
    if file.is_empty() {
        ex.warn_once_per_shader("bake3d no file", "`bake3d` is given no file name; nothing is written");
        return;
    }
    if ex.ray.kind.is_some() {
        return;
    }
    let Some(store) = ex.env.bakes else {
        ex.warn_once_per_shader("bake3d no store", "points cannot be baked here: `bake3d` writes nothing");
        return;
    };
    let Some(to) = current_to(ex, &space, "bake3d") else { return };
    let normal_m = to.normal_matrix();
    let lanes = rf.lanes(preg).max(rf.lanes(nreg)).max(dst.map_or(1, |d| rf.lanes(d)));
    let (nu, nv) = (ex.nu.max(1), ex.nv.max(1));
    let pos =
        |i: usize| to.transform_point(Vec3::new(at(rf, preg, 0, i), at(rf, preg, 1, i), at(rf, preg, 2, i)));
    let stride = 7 + channels.iter().map(|c| c.1.count()).sum::<usize>();
    let mut records = Vec::with_capacity(lanes * stride);
    let mut written = vec![];
    let mut values: Vec<f32> = Vec::with_capacity(stride - 7);
    let grid = lanes > 1 && nu * nv > 1 && lanes.is_multiple_of(nu * nv);
    for i in 0..lanes {
        if !(lanes == 1 || ex.masks.active(i)) || !kept_point(ex, i, interpolate && grid) {
            continue;
        }
        // The micropolygon's points: this one and its neighbours along u
        // and v (backwards at the grid's far edges).
        let (iu, iv) = (i % nu, (i / nu) % nv);
        let step = |forward: bool, along_u: bool| -> Option<usize> {
            if !grid {
                return None;
            }
            let (n, k, d) = if along_u { (nu, iu, 1) } else { (nv, iv, nu) };
            if n < 2 {
                None
            } else if forward && k + 1 < n {
                Some(i + d)
            } else if forward {
                Some(i - d)
            } else {
                Some(i)
            }
        };
        let p = pos(i);
        let mut p_out = p;
        let mut n = Vec3::new(at(rf, nreg, 0, i), at(rf, nreg, 1, i), at(rf, nreg, 2, i));
        values.clear();
        for (_, ty, r) in &channels {
            for c in 0..ty.count() {
                values.push(at(rf, *r, c, i));
            }
        }
        let eu = step(true, true).map_or(Vec3::ZERO, |j| pos(j) - p);
        let ev = step(true, false).map_or(Vec3::ZERO, |j| pos(j) - p);
        let mut r = 0.5 * (eu + ev).length().max((eu - ev).length());
        if interpolate && grid && !ex.centred && nu > 1 && nv > 1 {
            // One point at the micropolygon's centre, its values the mean
            // of its four corners.
            let corners = [i, i + 1, i + nu, i + nu + 1];
            let mut sum_p = Vec3::ZERO;
            n = Vec3::ZERO;
            values.iter_mut().for_each(|v| *v = 0.0);
            for &j in &corners {
                sum_p += pos(j);
                n += Vec3::new(at(rf, nreg, 0, j), at(rf, nreg, 1, j), at(rf, nreg, 2, j));
                let mut k = 0;
                for (_, ty, reg) in &channels {
                    for c in 0..ty.count() {
                        values[k] += 0.25 * at(rf, *reg, c, j);
                        k += 1;
                    }
                }
            }
            p_out = sum_p * 0.25;
            n *= 0.25;
            r = corners.iter().map(|&j| (pos(j) - p_out).length()).fold(0.0, f32::max);
        }
        if let Some(rr) = radius {
            r = at(rf, rr, 0, i);
        }
        if let Some(s) = scale {
            r *= at(rf, s, 0, i);
        }
        let n = normal_m.transform_vector(n);
        if !(p_out.is_finite() && n.is_finite() && r.is_finite() && values.iter().all(|v| v.is_finite())) {
            continue;
        }
        records.extend_from_slice(&p_out.to_array());
        records.extend_from_slice(&n.to_array());
        records.push(r.max(0.0));
        records.extend_from_slice(&values);
        written.push(i);
    }
    let spec: Vec<(&str, ChannelType)> = channels.iter().map(|c| (c.0.as_str(), c.1)).collect();
    for problem in store.add_points(&file, &spec, &records) {
        ex.warn(format!("`bake3d`: {problem}"));
    }
    if let Some(d) = dst {
        let dl = rf.lanes(d);
        let out = &mut rf.f[d as usize];
        for &i in &written {
            out[if dl > 1 { i } else { 0 }] = 1.0;
        }
    }
}

/// `texture3d(file, P, N, "name", output value, …)`: the baked channels
/// filtered at each active point; 1 where something was found.
fn texture3d(ex: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    if let Some(d) = dst {
        rf.f[d as usize].fill(0.0);
    }
    if args.len() < 3 {
        return;
    }
    let file = rf.string(args[0], 0).to_string();
    let (preg, nreg) = (args[1], args[2]);
    let mut space = "world".to_string();
    let mut wanted: Vec<(String, Reg)> = vec![];
    for (name, v) in optional_pairs(ex, rf, &args[3..], "texture3d") {
        match name.as_str() {
            "coordsystem" => space = rf.s[v as usize].first().map_or(space, |s| s.to_string()),
            // Brick-map and blur settings: every lookup here filters the
            // four nearest points.
            "filterradius" | "filterscale" | "maxdepth" | "radius" | "radiusscale" | "interpolate" => {}
            _ => wanted.push((name, v)),
        }
    }
    let Some(cache) = ex.env.textures else {
        ex.warn_once_per_shader(
            "texture3d no cache",
            "no point clouds can be read here: `texture3d` gives 0",
        );
        return;
    };
    let opened = cache.point_cloud(&file);
    if let Some(e) = opened.take_error() {
        ex.warn_once_per_shader(
            &format!("cloud {file}"),
            format!("cannot read the point cloud `{file}`: {e}; `texture3d` gives 0 and leaves its variables unchanged"),
        );
    }
    let Ok(loaded) = &opened.result else { return };
    let cloud = &loaded.cloud;
    let mut chosen = vec![];
    for (name, v) in &wanted {
        let Some(ch) = cloud.channel(name) else {
            ex.warn_once_per_shader(
                &format!("cloud {file} channel {name}"),
                format!(
                    "the point cloud `{file}` has no channel \"{name}\"; that variable is left unchanged"
                ),
            );
            continue;
        };
        let floats = ex.program.code.regs.get(*v as usize).map_or(0, |info| {
            if info.ty == ValueType::String || info.len() != 1 {
                0
            } else {
                info.ty.components()
            }
        });
        if floats != ch.ty.count() {
            ex.warn_once_per_shader(
                &format!("cloud {file} channel {name} type"),
                format!(
                    "the channel \"{name}\" of `{file}` is a {} ({} floats), which does not fit this variable; \
                     it is left unchanged",
                    ch.ty.name(),
                    ch.ty.count()
                ),
            );
            continue;
        }
        chosen.push((ch, *v));
    }
    if chosen.is_empty() {
        return;
    }
    let Some(to) = current_to(ex, &space, "texture3d") else { return };
    let normal_m = to.normal_matrix();
    let lanes = rf.lanes(preg).max(rf.lanes(nreg)).max(dst.map_or(1, |d| rf.lanes(d)));
    let channels: Vec<_> = chosen.iter().map(|c| c.0).collect();
    let floats: usize = channels.iter().map(|c| c.ty.count()).sum();
    let mut out = vec![0.0f32; floats];
    let mut found = Vec::with_capacity(sheen_tex::FILTER_POINTS);
    let lookup = loaded.lookup();
    let mut warned_few = false;
    for i in 0..lanes {
        if !(lanes == 1 || ex.masks.active(i)) {
            continue;
        }
        let p = to.transform_point(Vec3::new(at(rf, preg, 0, i), at(rf, preg, 1, i), at(rf, preg, 2, i)));
        let n = normal_m
            .transform_vector(Vec3::new(at(rf, nreg, 0, i), at(rf, nreg, 1, i), at(rf, nreg, 2, i)))
            .normalize();
        if !lookup.filter(p, n, &channels, &mut out, &mut found) {
            warned_few = true;
            continue;
        }
        let mut k = 0;
        for (ch, v) in &chosen {
            let vl = rf.lanes(*v).max(1);
            let lane = if vl > 1 { i } else { 0 };
            for c in 0..ch.ty.count() {
                if let Some(slot) = rf.f[*v as usize].get_mut(c * vl + lane) {
                    *slot = out[k];
                }
                k += 1;
            }
        }
        if let Some(d) = dst {
            let dl = rf.lanes(d);
            rf.f[d as usize][if dl > 1 { i } else { 0 }] = 1.0;
        }
    }
    if warned_few {
        ex.warn_once_per_shader(
            &format!("cloud {file} few"),
            format!(
                "the point cloud `{file}` has {} points, fewer than the {} a lookup filters; `texture3d` gives 0",
                cloud.len(),
                sheen_tex::FILTER_POINTS
            ),
        );
    }
}

/// `bake(file, s, t, value)`: one (s, t, value) record per active point.
fn bake(ex: &mut Exec, rf: &mut RegFile, args: &[Reg], _: Option<Reg>) {
    if args.len() < 4 || ex.ray.kind.is_some() {
        return;
    }
    let file = rf.string(args[0], 0).to_string();
    if file.is_empty() {
        ex.warn_once_per_shader("bake no file", "`bake` is given no file name; nothing is written");
        return;
    }
    let Some(store) = ex.env.bakes else {
        ex.warn_once_per_shader("bake no store", "values cannot be baked here: `bake` writes nothing");
        return;
    };
    let (s, t, v) = (args[1], args[2], args[3]);
    let elements = channel_type(ex, v).map_or(1, |c| c.count());
    let lanes = rf.lanes(s).max(rf.lanes(t)).max(rf.lanes(v));
    let mut records = Vec::with_capacity(lanes * (2 + elements));
    for i in 0..lanes {
        if !(lanes == 1 || ex.masks.active(i)) || !kept_point(ex, i, false) {
            continue;
        }
        let start = records.len();
        records.push(at(rf, s, 0, i));
        records.push(at(rf, t, 0, i));
        for c in 0..elements {
            records.push(at(rf, v, c, i));
        }
        if !records[start..].iter().all(|x| x.is_finite()) {
            records.truncate(start);
        }
    }
    if let Some(problem) = store.add_flat(&file, elements, &records) {
        ex.warn_once_per_shader(&format!("bake {file}"), format!("`bake`: {problem}"));
    }
}

/// What a point-based call reads of its optional arguments.
pub(super) struct PointBasedCall {
    pub file: String,
    pub gather: Gather,
    pub res: usize,
    pub bias: f32,
    pub space: String,
    /// The variable an `indirectdiffuse` call's "occlusion" goes to.
    pub occlusion: Option<Reg>,
}

impl PointBasedCall {
    /// Reads the pairs of an `occlusion` or `indirectdiffuse` call; `None`
    /// when it names no point cloud (then rays are traced).
    pub fn read(rf: &RegFile, pairs: &[Reg]) -> Option<PointBasedCall> {
        let mut call = PointBasedCall {
            file: String::new(),
            gather: Gather::default(),
            res: 10,
            bias: 0.0,
            space: "world".into(),
            occlusion: None,
        };
        for pair in pairs.chunks_exact(2) {
            let (name, v) = (pair[0], pair[1]);
            if rf.s[name as usize].is_empty() {
                break;
            }
            let number = || rf.f[v as usize].first().copied();
            let string = || rf.s[v as usize].first().map(|s| s.to_string());
            match rf.string(name, 0) {
                "filename" => call.file = string().unwrap_or_default(),
                "maxsolidangle" => call.gather.max_solid_angle = number().unwrap_or(0.03).max(1e-6),
                "coneangle" => call.gather.cone_angle = number().unwrap_or(PI / 2.0).clamp(0.0, PI),
                "microbufres" => call.res = number().map_or(10, |r| r.clamp(1.0, 128.0) as usize),
                "bias" => call.bias = number().unwrap_or(0.0),
                "maxdist" => call.gather.max_dist = number().filter(|d| *d > 0.0).unwrap_or(f32::INFINITY),
                "coordsystem" => call.space = string().unwrap_or_else(|| "world".into()),
                "occlusion" => call.occlusion = Some(v),
                "hitsides" => {
                    call.gather.sides = match string().as_deref() {
                        Some("both") => Sides::Both,
                        Some("back") => Sides::Back,
                        _ => Sides::Front,
                    }
                }
                _ => {}
            }
        }
        (!call.file.is_empty()).then_some(call)
    }
}

/// Point-based `occlusion` (float `dst`) or `indirectdiffuse` (colour
/// `dst`, and the occlusion into `occlusion_out` if asked): gathers the
/// cloud's discs at each active point.
pub(super) fn point_based(
    ex: &mut Exec,
    rf: &mut RegFile,
    (preg, nreg): (Reg, Reg),
    call: &PointBasedCall,
    dst: Reg,
    what: &str,
) {
    let occlusion_out = call.occlusion;
    let colour = what == "indirectdiffuse";
    rf.f[dst as usize].fill(0.0);
    let Some(cache) = ex.env.textures else { return };
    let opened = cache.point_cloud(&call.file);
    if let Some(e) = opened.take_error() {
        let file = &call.file;
        ex.warn_once_per_shader(
            &format!("cloud {file}"),
            format!("cannot read the point cloud `{file}`: {e}; point-based `{what}` gives 0"),
        );
    }
    let Ok(loaded) = &opened.result else { return };
    if colour && loaded.cloud.channel("_radiosity").is_none_or(|c| c.ty.count() != 3) {
        ex.warn_once_per_shader(
            &format!("cloud {} radiosity", call.file),
            format!(
                "the point cloud `{}` has no colour channel \"_radiosity\": it bleeds no colour, only occludes",
                call.file
            ),
        );
    }
    let Some(to) = current_to(ex, &call.space, what) else { return };
    let normal_m = to.normal_matrix();
    let octree = loaded.octree();
    let mut buf = MicroBuffer::new(call.res);
    let lanes = rf.lanes(dst);
    let d_comps = if colour { 3 } else { 1 };
    for i in 0..lanes {
        if !(lanes == 1 || ex.masks.active(i)) {
            continue;
        }
        let p = to.transform_point(Vec3::new(at(rf, preg, 0, i), at(rf, preg, 1, i), at(rf, preg, 2, i)));
        let n = normal_m
            .transform_vector(Vec3::new(at(rf, nreg, 0, i), at(rf, nreg, 1, i), at(rf, nreg, 2, i)))
            .normalize();
        if !(p.is_finite() && n.length_squared() > 0.0) {
            continue;
        }
        let (occ, col) = octree.gather(&loaded.cloud, p + n * call.bias, n, &call.gather, &mut buf);
        let d = &mut rf.f[dst as usize];
        if colour {
            for c in 0..d_comps {
                d[c * lanes + i] = col[c];
            }
        } else {
            d[i] = occ;
        }
        if let Some(o) = occlusion_out {
            let ol = rf.lanes(o).max(1);
            let lane = if ol > 1 { i } else { 0 };
            let comps = rf.f[o as usize].len() / ol;
            for c in 0..comps {
                rf.f[o as usize][c * ol + lane] = occ;
            }
        }
    }
}
