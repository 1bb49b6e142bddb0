//! The texture family (rsl.md §12.3): `texture`, `environment`, `shadow`,
//! `bump` and `textureinfo`, through the frame's texture cache
//! ([`sheen_tex`]).
//!
//! Arguments as the compiler lays them out: the map name, the first channel,
//! the coordinates, the optional "name", value pairs, and for `texture` and
//! `bump` the point's s and t.
//!
//! The region a one-point form filters is centred on the point, one grid
//! step across along u and along v (reyes.md §6): under constant shading,
//! where each micropolygon is shaded at its centre, that is the
//! micropolygon itself, so a grid one texel a step reads each texel
//! exactly; under smooth shading it is the cell around the vertex, which
//! interpolation then blends without shifting the picture. A step is taken
//! between the point's active neighbours (centred when both are active,
//! one-sided when one is, none when neither is): values at points a
//! varying condition skipped are never read. The four-corner forms give
//! the region themselves.
//!
//! A map that cannot be opened gives one warning and the "fill" value (0
//! unless the call passes one), an unshadowed 0, or the normal unchanged.

use super::{write_t, BuiltinFn};
use crate::exec::Exec;
use crate::regs::{set_matrix, RegFile, F};
use sheen_diag::Diagnostic;
use sheen_math::{Matrix, Vec3};
use sheen_rsl::ir::Reg;
use sheen_rsl::{ParamValue, ValueType};
use sheen_tex::{Filter, Footprint, LookupOptions, Opened, Report, Sampler, TextureCache, TextureKind};
use std::sync::Arc;

pub(super) fn lookup(imp: &str) -> Option<BuiltinFn> {
    let f: BuiltinFn = match imp {
        "texture" => texture,
        "environment" => environment,
        "shadow" => shadow,
        "bump" => bump,
        "textureinfo" => textureinfo,
        _ => return None,
    };
    Some(f)
}

/// A call split into its coordinates and its optional parameters.
struct Call<'a> {
    coords: &'a [Reg],
    /// The s and t the compiler appended (texture, bump).
    implicit: &'a [Reg],
    params: Params<'a>,
}

/// The optional "name", value pairs, read once per call.
#[derive(Default)]
struct Params<'a> {
    sblur: Option<F<'a>>,
    tblur: Option<F<'a>>,
    blur: Option<F<'a>>,
    swidth: Option<f32>,
    twidth: Option<f32>,
    width: Option<f32>,
    filter: Option<String>,
    fill: Option<f32>,
    samples: Option<f32>,
    lerp: Option<f32>,
    bias: Option<F<'a>>,
}

impl Params<'_> {
    /// The options at point i.
    fn at(&self, i: usize, filter: Filter) -> LookupOptions {
        let d = LookupOptions::default();
        let blur = self.blur.map(|b| b.at(i));
        let pick = |own: &Option<F>| own.map(|b| b.at(i)).or(blur).unwrap_or(0.0).max(0.0);
        LookupOptions {
            sblur: pick(&self.sblur),
            tblur: pick(&self.tblur),
            swidth: self.swidth.or(self.width).unwrap_or(d.swidth),
            twidth: self.twidth.or(self.width).unwrap_or(d.twidth),
            filter,
            fill: self.fill.unwrap_or(d.fill),
            samples: self.samples.unwrap_or(d.samples),
            lerp: self.lerp.map(|v| v != 0.0).unwrap_or(d.lerp),
            bias: self.bias.map(|b| b.at(i)),
        }
    }
}

fn split<'a>(rf: &'a RegFile, args: &'a [Reg], implicit: usize) -> Call<'a> {
    let end = args.len().saturating_sub(implicit).max(2.min(args.len()));
    let body = &args[2.min(end)..end];
    let first = body.iter().position(|&r| !rf.s[r as usize].is_empty()).unwrap_or(body.len());
    let mut params = Params::default();
    for pair in body[first..].chunks_exact(2) {
        let (name, v) = (rf.string(pair[0], 0), pair[1]);
        let value = || rf.float(v);
        let uniform = || rf.f[v as usize].first().copied();
        match name {
            "blur" => params.blur = Some(value()),
            "sblur" => params.sblur = Some(value()),
            "tblur" => params.tblur = Some(value()),
            "width" => params.width = uniform(),
            "swidth" => params.swidth = uniform(),
            "twidth" => params.twidth = uniform(),
            "filter" => params.filter = rf.s[v as usize].first().map(|s| s.to_string()),
            "fill" => params.fill = uniform(),
            "samples" => params.samples = uniform(),
            "lerp" => params.lerp = uniform(),
            "bias" => params.bias = Some(value()),
            _ => {}
        }
    }
    Call { coords: &body[..first], implicit: &args[end..], params }
}

/// The filter a call names; an unknown name is a warning and the box.
fn filter(ex: &mut Exec, p: &Params) -> Filter {
    let Some(name) = &p.filter else { return Filter::Box };
    Filter::parse(name).unwrap_or_else(|| {
        ex.warn(format!("there is no texture filter \"{name}\"; using \"box\" (or use \"gaussian\")"));
        Filter::Box
    })
}

/// Change of a value over one grid step along u and along v at point i
/// (see the module comment); 0 for a uniform value. Steps stay inside
/// the point's block of a grid of ray hits.
pub(super) fn grid_step(ex: &Exec, plane: &[f32], i: usize) -> (f32, f32) {
    let (n, nu, nv) = (ex.n, ex.nu, ex.nv);
    let block = nu * nv;
    if plane.len() != n || block == 0 || n % block != 0 {
        return (0.0, 0.0);
    }
    let step = |back: Option<usize>, ahead: Option<usize>| {
        let on = |k: Option<usize>| k.filter(|&k| ex.masks.active(k));
        match (on(back), on(ahead)) {
            (Some(b), Some(a)) => 0.5 * (plane[a] - plane[b]),
            (None, Some(a)) => plane[a] - plane[i],
            (Some(b), None) => plane[i] - plane[b],
            (None, None) => 0.0,
        }
    };
    let local = i % block;
    let (u, v) = (local % nu, local / nu);
    let du = step((u > 0).then(|| i - 1), (u + 1 < nu).then(|| i + 1));
    let dv = step((v > 0).then(|| i - nu), (v + 1 < nv).then(|| i + nu));
    (du, dv)
}

/// A triple operand's value at i and its steps along u and v.
pub(super) fn triple_steps(ex: &Exec, rf: &RegFile, r: Reg, i: usize) -> (Vec3, Vec3, Vec3) {
    let t = rf.triple(r);
    let (x, y, z) = (grid_step(ex, t.x, i), grid_step(ex, t.y, i), grid_step(ex, t.z, i));
    (t.at(i), Vec3::new(x.0, y.0, z.0), Vec3::new(x.1, y.1, z.1))
}

/// The four corners of the micropolygon centred on a point.
fn corners(p: Vec3, du: Vec3, dv: Vec3) -> [Vec3; 4] {
    let (a, b) = (0.5 * du, 0.5 * dv);
    [p - a - b, p + a - b, p - a + b, p + a + b]
}

/// Opens the map called `name` and reports, once, what there is to say.
pub(super) fn open(
    ex: &mut Exec,
    cache: Option<&TextureCache>,
    name: &str,
    what: &str,
    gives: &str,
) -> Option<Arc<Opened>> {
    let Some(cache) = cache else {
        ex.warn_once_per_shader(
            "no texture cache",
            format!("no texture maps can be read here: `{what}(\"{name}\")` gives {gives}"),
        );
        return None;
    };
    let opened = cache.open(name);
    match opened.take_report() {
        Some(Report::Failed(e)) => ex.warn_once_per_shader(
            &format!("map {name}"),
            format!("cannot open the map `{name}`: {e}; `{what}` gives {gives}"),
        ),
        Some(Report::Note(note)) => ex.env.reporter.report(Diagnostic::note_only(note)),
        None => {}
    }
    opened.texture().is_ok().then_some(opened)
}

/// After lookups: one warning if some of the map's tiles could not be read.
fn report_damage(ex: &mut Exec, sampler: &Sampler, name: &str) {
    if let Some(e) = sampler.map().take_damage() {
        ex.warn_once_per_shader(
            &format!("damaged {name}"),
            format!("part of the map `{name}` cannot be read ({e}); those texels read as 0"),
        );
    }
}

/// Runs `each(sampler, i, out)` for every active point of every map the
/// call names (usually one name for the whole grid); points whose map is
/// missing get `missing` in every channel. `out` has the destination's
/// channels.
#[allow(clippy::too_many_arguments)]
fn for_each_point(
    ex: &mut Exec,
    rf: &RegFile,
    args: &[Reg],
    d: &mut [f32],
    lanes: usize,
    what: &str,
    missing: f32,
    mut each: impl FnMut(&mut Exec, &mut Sampler, usize, &mut [f32]),
) {
    let map = args[0];
    let channels = d.len() / lanes.max(1);
    d.fill(missing);
    let mut out = [0.0f32; 16];
    let out = &mut out[..channels.min(16)];
    let mut names: Vec<Arc<str>> = vec![];
    for i in 0..lanes {
        let s = &rf.s[map as usize];
        let name = if s.len() == 1 { &s[0] } else { &s[i] };
        if !names.contains(name) {
            names.push(name.clone());
        }
    }
    let cache = ex.env.textures;
    let gives = if missing == 0.0 { "0".to_string() } else { format!("the fill value {missing}") };
    for name in names {
        let Some(opened) = open(ex, cache, &name, what, &gives) else { continue };
        let (Some(cache), Ok(tex)) = (cache, opened.texture()) else { continue };
        let mut sampler = cache.sampler(tex);
        for i in 0..lanes {
            if !(ex.masks.active(i) || lanes == 1) || *rf.string(map, i) != *name {
                continue;
            }
            each(ex, &mut sampler, i, out);
            for (c, v) in out.iter().enumerate() {
                d[c * lanes + i] = *v;
            }
        }
        report_damage(ex, &sampler, &name);
    }
}

fn first_channel(rf: &RegFile, args: &[Reg], i: usize) -> usize {
    let c = rf.float(args[1]).at(i);
    if c.is_finite() && c > 0.0 {
        c.min(1e6) as usize
    } else {
        0
    }
}

/// `texture(map[ch] [, s, t | s1, t1, …, s4, t4] [, params])`.
fn texture(ex: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    let Some(dst) = dst else { return };
    let mut d = rf.take(dst);
    let lanes = rf.lanes(dst);
    {
        let call = split(rf, args, 2);
        let f = filter(ex, &call.params);
        let fill = call.params.fill.unwrap_or(0.0);
        let coords = call.coords;
        let st = match (coords.len(), call.implicit) {
            (2 | 8, _) => [coords[0], coords[1]],
            (0, &[s, t]) => [s, t],
            _ => {
                rf.put(dst, d);
                return;
            }
        };
        for_each_point(ex, rf, args, &mut d, lanes, "texture", fill, |ex, sampler, i, out| {
            let fp = if coords.len() == 8 {
                let c = |k: usize| (rf.float(coords[2 * k]).at(i), rf.float(coords[2 * k + 1]).at(i));
                Footprint::quad([c(0), c(1), c(2), c(3)])
            } else {
                let (s, t) = (&rf.f[st[0] as usize], &rf.f[st[1] as usize]);
                let (su, sv) = grid_step(ex, s, i);
                let (tu, tv) = grid_step(ex, t, i);
                Footprint::centred((F::new(s).at(i), F::new(t).at(i)), (su, tu), (sv, tv))
            };
            sampler.texture(&fp, &call.params.at(i, f), first_channel(rf, args, i), out);
        });
    }
    rf.put(dst, d);
}

/// Whether the map a call names (for its first point) is one of `names`,
/// which mean rays rather than a file.
fn traced(rf: &RegFile, map: Reg, names: &[&str]) -> bool {
    rf.s.get(map as usize).and_then(|s| s.first()).is_some_and(|s| names.contains(&&**s))
}

/// `environment(map[ch], D | D1, D2, D3, D4 [, params])`: D as given (the
/// shader chooses its space).
fn environment(ex: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    let Some(dst) = dst else { return };
    if traced(rf, args[0], &["raytrace", "reflection"]) {
        return super::raytrace::environment_traced(ex, rf, args, dst);
    }
    let mut d = rf.take(dst);
    let lanes = rf.lanes(dst);
    {
        let call = split(rf, args, 1);
        let f = filter(ex, &call.params);
        let fill = call.params.fill.unwrap_or(0.0);
        let coords = call.coords;
        if coords.len() == 1 || coords.len() == 4 {
            for_each_point(ex, rf, args, &mut d, lanes, "environment", fill, |ex, sampler, i, out| {
                let kind = sampler.map().meta.kind;
                if !matches!(kind, TextureKind::LatLong | TextureKind::CubeFace) {
                    ex.warn_once_per_shader(
                        "environment of a plain map",
                        format!(
                            "a {} map is not an environment map; `environment` reads it as a latitude-longitude map",
                            kind.info_type()
                        ),
                    );
                }
                let dirs = if coords.len() == 4 {
                    [0, 1, 2, 3].map(|k| rf.triple(coords[k]).at(i))
                } else {
                    let (p, du, dv) = triple_steps(ex, rf, coords[0], i);
                    corners(p, du, dv)
                };
                sampler.environment(&dirs, &call.params.at(i, f), first_channel(rf, args, i), out);
            });
        }
    }
    rf.put(dst, d);
}

/// `shadow(map[ch], P | P1, P2, P3, P4 [, params])`: the fraction of the
/// region in shadow; P in "current" space.
fn shadow(ex: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    let Some(dst) = dst else { return };
    if traced(rf, args[0], &["raytrace", "shadow"]) {
        return super::raytrace::shadow_traced(ex, rf, args, dst);
    }
    let mut d = rf.take(dst);
    let lanes = rf.lanes(dst);
    let to_world = ex.env.world_to_camera.inverse().unwrap_or(Matrix::IDENTITY);
    // Without "bias", the primitive's `Attribute "shadow" "bias"`, else
    // the map's lookup takes `Option "shadow" "bias"`.
    let attribute_bias: Option<[f32; 1]> =
        ex.object_attributes.iter().find(|(name, _)| name == "shadow:bias").and_then(|(_, v)| match v {
            ParamValue::Floats(f) => f.first().map(|&b| [b]),
            _ => None,
        });
    {
        let mut call = split(rf, args, 0);
        if call.params.bias.is_none() {
            call.params.bias = attribute_bias.as_ref().map(|b| F::new(b));
        }
        let f = filter(ex, &call.params);
        let coords = call.coords;
        if coords.len() == 1 || coords.len() == 4 {
            let seed = ex.random_seed;
            for_each_point(ex, rf, args, &mut d, lanes, "shadow", 0.0, |ex, sampler, i, out| {
                let meta = &sampler.map().meta;
                if meta.world_to_ndc.is_none() || meta.world_to_camera.is_none() {
                    ex.warn_once_per_shader(
                        "shadow of a plain map",
                        "this map is not a shadow map (it has no camera matrices); `shadow` gives 0",
                    );
                    out.fill(0.0);
                    return;
                }
                let pts = if coords.len() == 4 {
                    [0, 1, 2, 3].map(|k| rf.triple(coords[k]).at(i))
                } else {
                    let (p, du, dv) = triple_steps(ex, rf, coords[0], i);
                    corners(p, du, dv)
                };
                let world = pts.map(|p| to_world.transform_point(p));
                let hash = seed ^ (i as u32).wrapping_mul(0x2545_F491);
                let v = sampler.shadow(&world, &call.params.at(i, f), hash);
                out.fill(v);
            });
        }
    }
    rf.put(dst, d);
}

/// `bump(map[ch], N, dPds, dPdt [, params])`: N tilted as if the surface
/// were displaced along N by the map's value (first channel) at (s, t):
/// N' = N + k·(h_s·(N̂ × dPdt) + h_t·(dPds × N̂)), k = N·(dPds×dPdt)/|dPds×dPdt|²,
/// the slopes h_s, h_t taken one texel apart.
fn bump(ex: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    let Some(dst) = dst else { return };
    let mut d = rf.take(dst);
    let lanes = rf.lanes(dst);
    {
        let call = split(rf, args, 2);
        let f = filter(ex, &call.params);
        let (nr, pu, pv) = (args[2], args[3], args[4]);
        let (n, dpds, dpdt) = (rf.triple(nr), rf.triple(pu), rf.triple(pv));
        write_t(&mut d, |i| n.at(i));
        if call.coords.len() == 3 && call.implicit.len() == 2 {
            let (sr, tr) = (call.implicit[0], call.implicit[1]);
            let mut slopes = vec![(0.0f32, 0.0f32); lanes];
            let mut found = vec![false; lanes];
            let mut scratch = vec![0.0f32; lanes];
            for_each_point(ex, rf, args, &mut scratch, lanes, "bump", 0.0, |ex, sampler, i, _| {
                let (s, t) = (&rf.f[sr as usize], &rf.f[tr as usize]);
                let (su, sv) = grid_step(ex, s, i);
                let (tu, tv) = grid_step(ex, t, i);
                let (s, t) = (F::new(s).at(i), F::new(t).at(i));
                let (w, h) = sampler.map().meta.levels[0];
                let (ds, dt) = (1.0 / w as f32, 1.0 / h as f32);
                let o = call.params.at(i, f);
                let ch = first_channel(rf, args, i);
                let mut height = |s: f32, t: f32| {
                    let mut v = [0.0f32];
                    let fp = Footprint::centred((s, t), (su, tu), (sv, tv));
                    sampler.texture(&fp, &o, ch, &mut v);
                    v[0]
                };
                let hs = (height(s + ds, t) - height(s - ds, t)) / (2.0 * ds);
                let ht = (height(s, t + dt) - height(s, t - dt)) / (2.0 * dt);
                slopes[i] = (hs, ht);
                found[i] = true;
            });
            write_t(&mut d, |i| {
                let (nn, ps, pt) = (n.at(i), dpds.at(i), dpdt.at(i));
                let geo = ps.cross(pt);
                let g2 = geo.length_squared();
                if !found[i] || g2 == 0.0 || nn == Vec3::ZERO {
                    return nn;
                }
                let (hs, ht) = slopes[i];
                let unit = nn.normalize();
                let tilt = unit.cross(pt) * hs + ps.cross(unit) * ht;
                nn + tilt * (nn.dot(geo) / g2)
            });
        }
    }
    rf.put(dst, d);
}

/// `textureinfo(name, dataname, output v)`: 1 and v written when the map
/// opens and v has the type the datum needs, else 0 with v unchanged
/// ("exists" answers 1 or 0 in v whenever v is a float). Never warns: a
/// shader may ask about maps that need not be there.
fn textureinfo(ex: &mut Exec, rf: &mut RegFile, args: &[Reg], dst: Option<Reg>) {
    let (name, data, out) = (rf.string(args[0], 0).to_string(), rf.string(args[1], 0).to_string(), args[2]);
    let opened = ex.env.textures.map(|c| c.open(&name));
    let tex = opened.as_ref().and_then(|o| o.texture().ok());
    let info = &ex.program.code.regs[out as usize];
    let ty = info.ty;
    let lanes = rf.lanes(out);
    let floats = |rf: &mut RegFile, v: &[f32]| {
        let o = &mut rf.f[out as usize];
        for (k, &x) in v.iter().enumerate() {
            o[k * lanes..(k + 1) * lanes].fill(x);
        }
    };
    let ok = match (data.as_str(), ty, info.array) {
        ("exists", ValueType::Float, None) => {
            floats(rf, &[tex.is_some() as u8 as f32]);
            true
        }
        (_, _, _) if tex.is_none() => false,
        ("resolution", ValueType::Float, Some(2)) => {
            let m = &tex.expect("opened").meta;
            floats(rf, &[m.width() as f32, m.height() as f32]);
            true
        }
        ("channels", ValueType::Float, None) => {
            floats(rf, &[tex.expect("opened").meta.channels as f32]);
            true
        }
        ("type", ValueType::String, None) => {
            let kind: Arc<str> = Arc::from(tex.expect("opened").meta.kind.info_type());
            rf.s[out as usize].fill(kind);
            true
        }
        ("viewingmatrix" | "projectionmatrix", ValueType::Matrix, None) => {
            let m = &tex.expect("opened").meta;
            let matrix = if data == "viewingmatrix" { m.world_to_camera } else { m.world_to_ndc };
            match matrix {
                Some(mx) => {
                    let o = &mut rf.f[out as usize];
                    for i in 0..lanes {
                        set_matrix(o, lanes, i, &mx);
                    }
                    true
                }
                None => false,
            }
        }
        _ => false,
    };
    if let Some(dst) = dst {
        rf.f[dst as usize].fill(ok as u8 as f32);
    }
}
