//! What every ray call shares: reading its optional "name", value pairs,
//! the sample patterns (stratified, seeded from each shading point's
//! identity so images do not depend on threads), ray footprints, and
//! handing a batch of rays to the frame's [`RayTracer`](crate::RayTracer).

use super::texture::triple_steps;
use crate::exec::Exec;
use crate::regs::{RegFile, F};
use crate::{HitMode, HitOutput, HitSides, NestedShading, Ray, RayAnswers, RayKind, RayQuery, Want};
use sheen_math::Vec3;
use sheen_rsl::ir::Reg;
use std::f32::consts::PI;

/// Most rays one call fires per point: a bigger "samples" is cut to this
/// with a warning (10⁹ rays a point would never finish).
pub(super) const MAX_SAMPLES: u32 = 4096;

/// "Infinitely far": a miss's distance in `trace()` and `"ray:length"`.
pub(super) const FAR: f32 = 1e30;

/// The optional arguments of a ray call, read once per call. Values that
/// may vary keep their register; the rest are read from the first point.
pub(super) struct RayOptions<'a> {
    pub samples: Option<f32>,
    /// The cone's half-angle: the widest of the names given.
    pub cone: Option<Cone<'a>>,
    pub bias: Option<F<'a>>,
    pub maxdist: Option<F<'a>>,
    pub label: String,
    pub subset: String,
    pub hitmode: HitMode,
    pub hitsides: HitSides,
    pub uniform: bool,
    pub envmap: Option<String>,
    pub envspace: String,
    pub falloff: f32,
    pub falloffmode: f32,
    /// "pointbased" 1: the call asks for point-cloud occlusion.
    pub point_based: bool,
    /// Output arguments: (name, the variable's register).
    pub outputs: Vec<(&'static str, Reg)>,
}

/// A cone's half-angle as a call gives it, under up to four names
/// ("samplecone", "coneangle", "blur", "angle"): the widest counts.
#[derive(Clone, Copy, Default)]
pub(super) struct Cone<'a>([Option<F<'a>>; 4]);

impl Cone<'_> {
    #[inline]
    pub fn at(&self, i: usize) -> f32 {
        self.0.iter().flatten().map(|f| f.at(i)).fold(0.0f32, f32::max)
    }
}

/// Options every ray call takes, besides those of [`RayOptions`] that a
/// call reads itself.
const COMMON: &[&str] = &["samples", "bias", "maxdist", "label", "subset", "hitmode", "hitsides"];

/// Options the peers take to tune irradiance caches, adaptive sampling or
/// point-based approximations: accepted and not needed, since every point
/// is computed in full.
const TUNING: &[&str] = &[
    "adaptive",
    "minsamples",
    "maxvariation",
    "maxerror",
    "maxpixeldist",
    "samplebase",
    "handle",
    "filemode",
    "coordsystem",
    "pointbased",
    "filename",
    "maxsolidangle",
    "microbufres",
    "clamp",
    "sortbleeding",
    "colorhitsides",
    "maxBrightness",
    "maxbrightness",
    "brightness",
    "distribution",
    "hitmode",
];

/// Reads the pairs `args` for the call `what`, whose own options are
/// `own` (besides [`COMMON`]); other names get one warning each.
pub(super) fn options<'a>(
    ex: &mut Exec,
    rf: &'a RegFile,
    args: &[Reg],
    what: &str,
    own: &[&'static str],
) -> RayOptions<'a> {
    let mut o = RayOptions {
        samples: None,
        cone: None,
        bias: None,
        maxdist: None,
        label: String::new(),
        subset: String::new(),
        hitmode: HitMode::Default,
        hitsides: HitSides::Both,
        uniform: false,
        envmap: None,
        envspace: "world".into(),
        falloff: 0.0,
        falloffmode: 0.0,
        point_based: false,
        outputs: vec![],
    };
    for (name, v) in super::optional_pairs(ex, rf, args, what) {
        let string = || rf.s[v as usize].first().map(|s| s.to_string());
        let number = || rf.f[v as usize].first().copied();
        let known = COMMON.contains(&name.as_str()) || own.contains(&name.as_str());
        match name.as_str() {
            "pointbased" => o.point_based = number().is_some_and(|v| v != 0.0),
            _ if !known && TUNING.contains(&name.as_str()) => {}
            _ if !known => ex.warn_once_per_shader(
                &format!("{what} option {name}"),
                format!("`{what}` has no optional argument \"{name}\"; it is ignored"),
            ),
            "samples" => o.samples = number(),
            "samplecone" | "coneangle" | "blur" | "angle" => {
                let c = o.cone.get_or_insert_with(Cone::default);
                if let Some(slot) = c.0.iter_mut().find(|s| s.is_none()) {
                    *slot = Some(rf.float(v));
                }
            }
            "bias" => o.bias = Some(rf.float(v)),
            "maxdist" => o.maxdist = Some(rf.float(v)),
            "label" => o.label = string().unwrap_or_default(),
            "subset" => o.subset = string().unwrap_or_default(),
            "hitmode" => {
                o.hitmode = match string().as_deref() {
                    Some("primitive") => HitMode::Primitive,
                    Some("shader") => HitMode::Shader,
                    _ => HitMode::Default,
                }
            }
            "hitsides" => {
                o.hitsides = match string().as_deref() {
                    Some("front") => HitSides::Front,
                    Some("back") => HitSides::Back,
                    _ => HitSides::Both,
                }
            }
            "distribution" => o.uniform = string().as_deref() == Some("uniform"),
            "environmentmap" => o.envmap = string().filter(|s| !s.is_empty()),
            "environmentspace" => o.envspace = string().unwrap_or_else(|| "world".into()),
            "falloff" => o.falloff = number().unwrap_or(0.0),
            "falloffmode" => o.falloffmode = number().unwrap_or(0.0),
            "environmentcolor" | "environmentdir" | "occlusion" | "illuminationdir" => {
                let which = ["environmentcolor", "environmentdir", "occlusion", "illuminationdir"]
                    .into_iter()
                    .find(|n| *n == name)
                    .unwrap_or("occlusion");
                o.outputs.push((which, v));
            }
            _ => {}
        }
    }
    o
}

/// The sample count a call asks for, made sane: at least 1, at most
/// [`MAX_SAMPLES`], with one warning at the call when cut.
pub(super) fn sample_count(ex: &mut Exec, asked: f32, what: &str) -> u32 {
    if asked.is_finite() && (1.0..=MAX_SAMPLES as f32).contains(&asked.floor()) {
        return asked.floor() as u32;
    }
    let used = if asked.is_finite() && asked > MAX_SAMPLES as f32 { MAX_SAMPLES } else { 1 };
    ex.warn(format!("`{what}` asks for {asked} samples a point; {used} are used"));
    used
}

/// A hash of one shading point's identity — its position, the call and
/// how often the call has run — that seeds its sample pattern.
#[inline]
pub(crate) fn point_seed(p: Vec3, call: u32) -> u32 {
    let mut h = 0x9e37_79b9u32 ^ call.wrapping_mul(0x85eb_ca6b);
    for v in [p.x, p.y, p.z] {
        h = mix(h ^ v.to_bits());
    }
    h
}

#[inline]
fn mix(mut h: u32) -> u32 {
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^ (h >> 16)
}

/// Sample `k` of a point's pattern in [0, 1)²: the 2-D Sobol' sequence (a
/// (0, 2)-sequence: any power-of-two run of samples is stratified), its
/// digits scrambled by the point's seed so neighbours do not alias.
#[inline]
pub(crate) fn sample2(k: u32, seed: u32) -> (f32, f32) {
    let x = k.reverse_bits();
    let (mut y, mut v, mut i) = (0u32, 1u32 << 31, k);
    while i != 0 {
        if i & 1 != 0 {
            y ^= v;
        }
        i >>= 1;
        v ^= v >> 1;
    }
    let (sx, sy) = (seed, mix(seed ^ 0x68e3_1da4));
    let unit = |b: u32| (b >> 8) as f32 * (1.0 / 16_777_216.0);
    (unit(x ^ sx), unit(y ^ sy))
}

/// Two unit vectors that make an orthonormal frame with the unit `n`.
#[inline]
pub(super) fn frame(n: Vec3) -> (Vec3, Vec3) {
    // Duff et al. 2017, "Building an orthonormal basis, revisited".
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x), Vec3::new(b, sign + n.y * n.y * a, -n.y))
}

/// A direction in the cone of half-angle `angle` about the unit `axis`
/// from the sample (ξ1, ξ2): cosine-weighted, or uniform over the cone's
/// solid angle. Also its cosine to the axis.
#[inline]
pub(super) fn cone_direction(axis: Vec3, angle: f32, (x1, x2): (f32, f32), uniform: bool) -> (Vec3, f32) {
    let angle = angle.clamp(0.0, PI / 2.0);
    let cos_t = if uniform {
        1.0 - x1 * (1.0 - angle.cos())
    } else {
        let s = angle.sin();
        (1.0 - x1 * s * s).max(0.0).sqrt()
    };
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = 2.0 * PI * x2;
    let (t, b) = frame(axis);
    let d = t * (sin_t * phi.cos()) + b * (sin_t * phi.sin()) + axis * cos_t;
    (d, cos_t)
}

/// The solid angle of a cone of half-angle `angle`.
#[inline]
pub(super) fn cone_solid_angle(angle: f32) -> f32 {
    2.0 * PI * (1.0 - angle.clamp(0.0, PI).cos())
}

/// A ray's footprint from point i of a grid: the width of its
/// micropolygon (from the steps of the origin register `origin`), and
/// how fast the footprint grows (from the steps of `dir` when given, and
/// the share of a cone each of `samples` rays stands for).
pub(super) fn footprint(
    ex: &Exec,
    rf: &RegFile,
    origin: Reg,
    dir: Option<Reg>,
    i: usize,
    cone: f32,
    samples: u32,
) -> (f32, f32) {
    let (_, du, dv) = triple_steps(ex, rf, origin, i);
    let width = 0.5 * (du.length() + dv.length());
    let mut spread = match dir {
        Some(d) => {
            let (v, du, dv) = triple_steps(ex, rf, d, i);
            let len = v.length();
            if len > 0.0 {
                0.5 * (du.length() + dv.length()) / len
            } else {
                0.0
            }
        }
        None => 0.0,
    };
    if cone > 0.0 {
        spread = spread.max((cone_solid_angle(cone) / samples.max(1) as f32).sqrt());
    }
    (if width.is_finite() { width } else { 0.0 }, if spread.is_finite() { spread } else { 0.0 })
}

/// A ray made safe: a position or direction that is not a finite number
/// (or a zero direction) gives a ray that hits nothing, with one warning.
pub(super) fn checked_ray(ex: &mut Exec, what: &str, mut ray: Ray) -> Ray {
    let finite = |v: Vec3| v.x.is_finite() && v.y.is_finite() && v.z.is_finite();
    let dir = ray.dir.normalize();
    let nothing = Ray { tmin: 1.0, tmax: 0.0, dir: Vec3::new(0.0, 0.0, 1.0), origin: Vec3::ZERO, ..ray };
    if !(finite(ray.origin) && finite(ray.dir) && finite(dir)) {
        ex.warn(format!(
            "`{what}` was given a position or direction that is not a number; those rays hit nothing"
        ));
        return nothing;
    }
    if dir == Vec3::ZERO {
        // No direction (`refract` past total internal reflection): no ray.
        return nothing;
    }
    ray.dir = dir;
    if ray.tmin.is_nan() || ray.tmin < 0.0 {
        ray.tmin = 0.0;
    }
    if ray.tmax.is_nan() {
        ray.tmax = f32::INFINITY;
    }
    // A bias as long as the ray leaves nothing of it (tmax below tmin):
    // it hits nothing.
    ray
}

/// The rays of one call and their answers: taken from the nested shading
/// memory at the start of a call and given back at its end, so calls
/// allocate nothing once warmed up.
pub(super) struct Batch {
    pub rays: Vec<Ray>,
    pub answers: RayAnswers,
    /// The point (times `samples`, plus the sample) each ray is for.
    pub owners: Vec<u32>,
}

pub(super) fn take_batch(ex: &mut Exec) -> Batch {
    let nested = ex.nested.get_or_insert_with(Default::default);
    let mut b = Batch {
        rays: std::mem::take(&mut nested.rays),
        answers: std::mem::take(&mut nested.answers),
        owners: std::mem::take(&mut nested.owners),
    };
    b.rays.clear();
    b.owners.clear();
    b
}

pub(super) fn put_batch(ex: &mut Exec, b: Batch) {
    let nested: &mut NestedShading = ex.nested.get_or_insert_with(Default::default);
    nested.rays = b.rays;
    nested.answers = b.answers;
    nested.owners = b.owners;
}

/// Traces the batch's rays: the answers hold one entry per ray (all
/// misses when rays of `kind` may not be fired from here — too deep — or
/// there is nothing to trace them with).
pub(super) fn trace_batch(ex: &mut Exec, batch: &mut Batch, kind: RayKind, want: Want, o: &RayOptions) {
    let outputs: &[HitOutput] = match want {
        Want::Nearest { outputs, .. } => outputs,
        Want::Opacity => &[],
    };
    batch.answers.reset(batch.rays.len(), outputs);
    if batch.rays.is_empty() {
        return;
    }
    let Some(tracer) = ex.env.tracer else { return };
    if !ex.ray.depth.allows(kind, ex.env.max_ray_depth) {
        return;
    }
    let query = RayQuery {
        kind,
        rays: &batch.rays,
        want,
        label: &o.label,
        subset: &o.subset,
        hitmode: o.hitmode,
        hitsides: o.hitsides,
        from: ex.ray,
        env: ex.env,
    };
    let nested = ex.nested.get_or_insert_with(Default::default);
    tracer.trace(&query, nested, &mut batch.answers);
}

/// The time a point's sample `k` of `n` sees the scene at: the shading's
/// own, or with `Attribute "trace" "samplemotion"` a stratified time in
/// the shutter.
#[inline]
pub(super) fn ray_time(ex: &Exec, k: u32, n: u32, jitter: f32) -> f32 {
    if !ex.trace.sample_motion {
        return ex.ray.time;
    }
    let (open, close) = ex.env.shutter;
    open + (close - open) * ((k as f32 + jitter) / n.max(1) as f32)
}

/// The bias of point i: the call's, else (and for a negative one, which
/// shaders pass to mean "the renderer's") the primitive's attribute.
#[inline]
pub(super) fn bias_at(ex: &Exec, o: &RayOptions, i: usize) -> f32 {
    match o.bias.map(|b| b.at(i)) {
        Some(b) if b >= 0.0 => b,
        _ => ex.trace.bias,
    }
}

/// The farthest hit point i counts ("maxdist"; negative means no limit).
#[inline]
pub(super) fn maxdist_at(o: &RayOptions, i: usize) -> f32 {
    match o.maxdist.map(|m| m.at(i)) {
        Some(m) if m >= 0.0 => m,
        _ => f32::INFINITY,
    }
}

/// Writes `value` into lane i of the output variable `reg` (a float or a
/// triple), if the point is active.
pub(super) fn write_output(ex: &Exec, rf: &mut RegFile, reg: Reg, i: usize, value: &[f32]) {
    let lanes = rf.lanes(reg);
    if lanes != ex.n || !ex.masks.active(i) {
        return;
    }
    let dst = &mut rf.f[reg as usize];
    let comps = dst.len() / lanes.max(1);
    for c in 0..comps.min(value.len()) {
        dst[c * lanes + i] = value[c];
    }
    if value.len() == 1 {
        for c in 1..comps {
            dst[c * lanes + i] = value[0];
        }
    }
}

/// The unit vector of `v`, or `fallback` when it has no direction; a
/// vector that is not a number stays so (its ray is refused, with a
/// warning, by [`checked_ray`]).
#[inline]
pub(super) fn unit_or(v: Vec3, fallback: Vec3) -> Vec3 {
    if !(v.x.is_finite() && v.y.is_finite() && v.z.is_finite()) {
        return Vec3::splat(f32::NAN);
    }
    let u = v.normalize();
    if u == Vec3::ZERO || !u.x.is_finite() {
        fallback
    } else {
        u
    }
}
