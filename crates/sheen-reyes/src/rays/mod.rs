//! Ray tracing for shaders (ARCHITECTURE.md decision 6): the frame's
//! [`RayTracer`]. REYES still makes the camera's picture; rays answer what
//! shaders ask about the rest of the scene. The geometry every ray can
//! see is diced up front by the same code as the camera's grids
//! ([`build`]) into one acceleration structure (`sheen-trace`); each
//! query's rays are traced together, their hits grouped by the object
//! they landed on and shaded as grids by its own shaders ([`hits`]), and
//! semi-transparent hits are looked through front to back (raytrace.md
//! §4.2). Answers depend only on the rays, never on threads.

mod area;
mod build;
mod hits;

pub(crate) use area::area_lights;

use crate::dice::bounds::Reach;
use crate::pipeline::Movement;
use crate::primitives::object::Object;
use crate::setup::FrameSetup;
use crate::visibility::{Blocking, Shading, SEEN_BY_DIFFUSE, SEEN_BY_SPECULAR, SEEN_BY_TRANSMISSION};
use build::RayGrid;
use hits::{HitValues, Placed};
use sheen_math::Vec3;
use sheen_rsl::ir::{GlobalVar, Inst};
use sheen_rsl::ShaderProgram;
use sheen_scene::Frame;
use sheen_shade::{
    Global, Grid, GridShaders, HitMode, HitOutput, HitSides, NestedShading, Ray, RayAnswers, RayContext,
    RayKind, RayQuery, RayTracer, ShadingContext, ShadingEnv, Want,
};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Most hits shaded as one grid (a grid of hits is as big as the
/// camera's largest, so its memory stays bounded however many rays hit).
const MAX_HITS_SHADED: usize = 1024;

/// How many times a ray is continued through semi-transparent surfaces.
const MAX_LAYERS: usize = 64;

/// How much of a ray an object stops without being shaded.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Stop {
    /// All of it.
    Opaque,
    /// This much per channel (its Os).
    Partly(Vec3),
    /// As its surface shader's Oi says.
    Shaded,
}

/// Counts and times of a frame's rays, for `--stats`.
#[derive(Debug, Default)]
pub(crate) struct RayCounters {
    /// Rays traced, by kind (specular, diffuse, transmission).
    pub rays: [AtomicU64; 3],
    /// Hit points shaded.
    pub shaded: AtomicU64,
    /// CPU time in queries, hit shading included (nanoseconds).
    pub cpu: AtomicU64,
}

/// What the acceleration structure cost, for `--stats`.
#[derive(Clone, Debug, Default)]
pub(crate) struct RayBuild {
    pub dice_time: Duration,
    pub build_time: Duration,
    pub memory_bytes: usize,
    pub grids: usize,
    pub quads: usize,
}

fn kind_index(kind: RayKind) -> usize {
    match kind {
        RayKind::Specular => 0,
        RayKind::Diffuse => 1,
        RayKind::Transmission => 2,
    }
}

fn kind_mask(kind: RayKind) -> u32 {
    match kind {
        RayKind::Specular => SEEN_BY_SPECULAR,
        RayKind::Diffuse => SEEN_BY_DIFFUSE,
        RayKind::Transmission => SEEN_BY_TRANSMISSION,
    }
}

/// The frame's ray tracer.
pub(crate) struct SceneTracer<'f> {
    scene: Option<sheen_trace::Scene>,
    /// Per mesh of the structure, its grids' values.
    meshes: Vec<Vec<RayGrid>>,
    /// Per instance of the structure (its id).
    placements: Vec<Placing>,
    objects: &'f [Object<'f>],
    /// Per object and kind of ray, what a hit stops unshaded.
    stops: Vec<[Stop; 3]>,
    /// Per kind: some object it sees is not plainly opaque.
    partial: [bool; 3],
    /// Per kind: some object it sees must be shaded for its opacity.
    shaded_stop: [bool; 3],
    /// Per object: its shaders take derivatives at hits.
    derivatives: Vec<bool>,
    /// Some object is one-sided or in a trace group (filters are needed).
    one_sided: Vec<bool>,
    extent: f32,
    pub counters: RayCounters,
    pub build: RayBuild,
}

/// One instance of the structure: its mesh, where a copy of an object is
/// carried (for points and vectors, and for normals; `None` where the mesh
/// is seen as it is), and the copy's objects by their place in the object.
struct Placing {
    mesh: usize,
    transform: Option<(sheen_math::Matrix, sheen_math::Matrix)>,
    objects: Vec<u32>,
}

/// Where a ray crossed a surface: a ray through an edge or vertex that
/// quads of a grid share meets each of them there, but crosses the surface
/// once, and must be shaded or dimmed once.
#[derive(Clone, Copy)]
struct Crossing {
    instance: u32,
    grid: u32,
    quad: u32,
    t: f32,
}

impl Crossing {
    fn of(hit: &sheen_trace::Hit) -> Crossing {
        Crossing { instance: hit.instance, grid: hit.grid, quad: hit.quad, t: hit.t }
    }

    /// Whether `hit` is this crossing again: the same quad, or another
    /// quad of the same grid at the same distance (to well beyond the
    /// rounding of the two intersections).
    fn is(&self, hit: &sheen_trace::Hit) -> bool {
        const SAME: f32 = 1e-4;
        self.instance == hit.instance
            && self.grid == hit.grid
            && (self.quad == hit.quad || (hit.t - self.t).abs() <= SAME * self.t.abs().max(hit.t.abs()))
    }
}

/// Per-thread memory of the tracer, kept in the nested shading of each
/// ray level.
#[derive(Default)]
struct Scratch {
    rays: Vec<sheen_trace::Ray>,
    /// Per ray: still going, where to start next, the crossing just left.
    active: Vec<bool>,
    last: Vec<Option<Crossing>>,
    /// This layer's hits needing colour: (ray, hit).
    pending: Vec<(u32, sheen_trace::Hit)>,
    /// Their values.
    values: HitValues,
    grid: Grid,
    kept: Vec<(String, usize)>,
}

impl<'f> SceneTracer<'f> {
    /// Dices and builds what rays can see. `env` shades displacement for
    /// rays that see it (it traces nothing).
    pub(crate) fn new(
        frame: &Frame,
        objects: &'f [Object<'f>],
        motion: &[Movement],
        reaches: &[Arc<Reach>],
        setup: &FrameSetup,
        env: &ShadingEnv,
    ) -> SceneTracer<'f> {
        let stops: Vec<[Stop; 3]> = objects.iter().map(stops_of).collect();
        let mut partial = [false; 3];
        let mut shaded_stop = [false; 3];
        for (o, s) in objects.iter().zip(&stops) {
            for kind in [RayKind::Specular, RayKind::Diffuse, RayKind::Transmission] {
                if o.rays.mask & kind_mask(kind) != 0 {
                    let k = kind_index(kind);
                    partial[k] |= s[k] != Stop::Opaque;
                    shaded_stop[k] |= s[k] == Stop::Shaded;
                }
            }
        }
        let derivatives = objects
            .iter()
            .map(|o| {
                let s = o.shaders();
                [s.surface, s.displacement]
                    .into_iter()
                    .flatten()
                    .chain(s.lights.iter().copied())
                    .any(|b| sheen_shade::needs_derivatives(b.program))
            })
            .collect();
        let one_sided = objects.iter().map(|o| o.attributes().sides == 1).collect();
        let mut tracer = SceneTracer {
            scene: None,
            meshes: vec![],
            placements: vec![],
            objects,
            stops,
            partial,
            shaded_stop,
            derivatives,
            one_sided,
            extent: 1.0,
            counters: RayCounters::default(),
            build: RayBuild::default(),
        };
        if !objects.iter().any(|o| o.rays.traced()) {
            return tracer;
        }
        let t0 = Instant::now();
        let geometry = build::ray_geometry(frame, objects, motion, reaches, setup, env);
        tracer.build.dice_time = t0.elapsed();
        let t1 = Instant::now();
        let mut meshes = vec![];
        for m in geometry.meshes {
            tracer.build.grids += m.meshes.len();
            meshes.push(Arc::new(sheen_trace::Mesh::new(m.meshes)));
            tracer.meshes.push(m.grids);
        }
        let instances = geometry
            .placements
            .iter()
            .enumerate()
            .map(|(id, p)| sheen_trace::Instance {
                mesh: meshes[p.mesh].clone(),
                transform: p.transform,
                id: id as u32,
            })
            .collect();
        let scene = sheen_trace::Scene::new(instances);
        tracer.build.build_time = t1.elapsed();
        let stats = scene.stats();
        tracer.build.memory_bytes = stats.memory_bytes + stats.geometry_bytes;
        tracer.build.quads = meshes.iter().map(|m| m.quad_count()).sum();
        let mut far = 0.0f32;
        for p in &geometry.placements {
            let Some((lo, hi)) = meshes[p.mesh].bounds() else { continue };
            for k in 0..8 {
                let c = Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                );
                far = far.max(p.transform.transform_point(c).length());
            }
        }
        tracer.extent = if far.is_finite() && far > 0.0 { 4.0 * far } else { 1e6 };
        tracer.placements = geometry
            .placements
            .into_iter()
            .map(|p| Placing {
                mesh: p.mesh,
                transform: (p.transform != sheen_math::Matrix::IDENTITY)
                    .then(|| (p.transform, p.transform.normal_matrix())),
                objects: p.objects,
            })
            .collect();
        tracer.scene = Some(scene);
        tracer
    }

    /// Whether a candidate hit counts for `q`: its object is in the
    /// query's trace group, and a one-sided object is hit on a side the
    /// query allows.
    fn accepts(&self, q: &RayQuery, ray: &sheen_trace::Ray, hit: &sheen_trace::Hit) -> bool {
        let Some(at) = self.placed(hit) else { return false };
        let o = at.object;
        if !q.subset.is_empty() && !self.objects[o].rays.groups.iter().any(|m| m == q.subset) {
            return false;
        }
        if q.hitsides != HitSides::Both && self.one_sided[o] {
            let Some(c) = self.scene.as_ref().and_then(|s| s.quad_corners(hit, ray.time)) else {
                return true;
            };
            let ng = (c[1] - c[0]).cross(c[3] - c[0]) * self.objects[o].orientation;
            let front = ng.dot(ray.dir) < 0.0;
            return front == (q.hitsides == HitSides::Front);
        }
        true
    }

    /// The object a hit landed on.
    fn object_of(&self, hit: &sheen_trace::Hit) -> usize {
        self.placed(hit).map_or(0, |p| p.object)
    }

    /// Where a hit's values come from (see [`Placed`]).
    fn placed(&self, hit: &sheen_trace::Hit) -> Option<Placed<'_>> {
        let p = self.placements.get(hit.instance_id as usize)?;
        let grid = self.meshes.get(p.mesh)?.get(hit.grid as usize)?;
        let object =
            if p.mesh == 0 { grid.object as usize } else { *p.objects.get(grid.index as usize)? as usize };
        let colour = (object != grid.object as usize).then(|| {
            let a = self.objects[object].attributes();
            (Vec3::from_array(a.color.to_array()), Vec3::from_array(a.opacity.to_array()))
        });
        Some(Placed { grid, object, transform: p.transform.as_ref(), colour })
    }

    /// How a hit on object `o` is coloured for `q`.
    fn shading_for(&self, q: &RayQuery, o: usize) -> Shading {
        match q.hitmode {
            HitMode::Primitive => return Shading::Primitive,
            HitMode::Shader => return Shading::Shader,
            HitMode::Default => {}
        }
        let r = &self.objects[o].rays;
        match q.kind {
            RayKind::Specular => r.specular,
            RayKind::Diffuse => r.diffuse,
            RayKind::Transmission => match r.blocking {
                Blocking::Shader => Shading::Shader,
                _ => Shading::Primitive,
            },
        }
    }

    /// `Want::Opacity` when nothing seen needs shading: any-hit queries,
    /// semi-transparent surfaces multiplied in as they are met (the order
    /// does not matter for a product).
    fn opacity_unshaded(
        &self,
        q: &RayQuery,
        scene: &sheen_trace::Scene,
        rays: &[sheen_trace::Ray],
        a: &mut RayAnswers,
    ) {
        let k = kind_index(q.kind);
        let plain = !self.partial[k] && q.subset.is_empty() && q.hitsides == HitSides::Both;
        for (j, ray) in rays.iter().enumerate() {
            if plain {
                if scene.occluded(ray) {
                    a.hit[j] = true;
                    a.opacity[j] = Vec3::splat(1.0);
                }
                continue;
            }
            let mut through = Vec3::splat(1.0);
            // The crossings multiplied in so far (hits come in no order).
            let mut counted = [None::<Crossing>; 8];
            let mut n_counted = 0;
            let blocked = scene.occluded_filtered(ray, |h| {
                if !self.accepts(q, ray, h) {
                    return false;
                }
                match self.stops[self.object_of(h)][k] {
                    Stop::Opaque | Stop::Shaded => true,
                    Stop::Partly(os) => {
                        if counted[..n_counted].iter().flatten().any(|c| c.is(h)) {
                            return false;
                        }
                        if n_counted < counted.len() {
                            counted[n_counted] = Some(Crossing::of(h));
                            n_counted += 1;
                        }
                        through = mul(through, Vec3::splat(1.0) - os);
                        through.x <= 0.0 && through.y <= 0.0 && through.z <= 0.0
                    }
                }
            });
            let op = if blocked { Vec3::splat(1.0) } else { Vec3::splat(1.0) - through };
            a.hit[j] = op != Vec3::ZERO;
            a.opacity[j] = op;
        }
    }

    /// The general case: nearest hits layer by layer, each layer's hits
    /// coloured in batches (per object), composited front to back.
    fn layers(
        &self,
        q: &RayQuery,
        scene: &sheen_trace::Scene,
        context: &mut ShadingContext,
        s: &mut Scratch,
        a: &mut RayAnswers,
    ) {
        let n = s.rays.len();
        let (outputs, composite): (&[HitOutput], bool) = match q.want {
            Want::Nearest { outputs, composite } => (outputs, composite),
            Want::Opacity => (&[], false),
        };
        let opacity_only = q.want == Want::Opacity;
        // Nothing to colour: the nearest hit's distance is the answer.
        let colour = composite || !outputs.is_empty() || opacity_only;
        s.active.clear();
        s.active.resize(n, true);
        s.last.clear();
        s.last.resize(n, None);
        let k = kind_index(q.kind);
        for _layer in 0..MAX_LAYERS {
            s.pending.clear();
            for j in 0..n {
                if !s.active[j] {
                    continue;
                }
                let ray = s.rays[j];
                let last = s.last[j];
                let hit = scene
                    .intersect_filtered(&ray, |h| !last.is_some_and(|c| c.is(h)) && self.accepts(q, &ray, h));
                let Some(hit) = hit else {
                    s.active[j] = false;
                    continue;
                };
                if !a.hit[j] {
                    a.hit[j] = true;
                    a.distance[j] = hit.t;
                }
                if !colour {
                    s.active[j] = false;
                    continue;
                }
                if opacity_only {
                    match self.stops[self.object_of(&hit)][k] {
                        Stop::Opaque => {
                            a.opacity[j] = Vec3::splat(1.0);
                            s.active[j] = false;
                            continue;
                        }
                        Stop::Partly(os) => {
                            let acc = a.opacity[j];
                            a.opacity[j] = acc + mul(Vec3::splat(1.0) - acc, os);
                            self.continue_after(s, j, &hit, a.opacity[j]);
                            continue;
                        }
                        Stop::Shaded => {}
                    }
                }
                s.pending.push((j as u32, hit));
            }
            if s.pending.is_empty() {
                if s.active.iter().any(|&a| a) {
                    // Only unshaded layers this time: look further.
                    continue;
                }
                break;
            }
            // Values asked only as they are on the primitive need no shader.
            let unshaded =
                !composite && !opacity_only && outputs.iter().all(|o| o.name.starts_with("primitive:"));
            self.colour_pending(q, context, s, outputs, opacity_only, unshaded);
            let pending = std::mem::take(&mut s.pending);
            for (h, (j, hit)) in pending.iter().enumerate() {
                let j = *j as usize;
                let (ci, oi) = (s.values.ci[h], s.values.oi[h]);
                let acc = a.opacity[j];
                let left = Vec3::splat(1.0) - acc;
                if composite || opacity_only {
                    a.color[j] += mul(left, ci);
                    a.opacity[j] = acc + mul(left, oi);
                } else {
                    a.color[j] = ci;
                    a.opacity[j] = oi;
                }
                for (o, _) in outputs.iter().enumerate() {
                    if !s.values.found[o][h] {
                        continue;
                    }
                    let c = outputs[o].components;
                    for comp in 0..c {
                        a.outputs[o][comp * n + j] = s.values.outputs[o][comp * pending.len() + h];
                    }
                    a.found[o][j] = true;
                }
                if composite || opacity_only {
                    self.continue_after(s, j, hit, a.opacity[j]);
                } else {
                    s.active[j] = false;
                }
            }
            s.pending = pending;
        }
    }

    /// Continues ray j beyond `hit` unless what it met is opaque by now.
    fn continue_after(&self, s: &mut Scratch, j: usize, hit: &sheen_trace::Hit, opacity: Vec3) {
        const OPAQUE: f32 = 0.9999;
        if opacity.x >= OPAQUE && opacity.y >= OPAQUE && opacity.z >= OPAQUE {
            s.active[j] = false;
        } else {
            s.rays[j].tmin = hit.t;
            s.last[j] = Some(Crossing::of(hit));
        }
    }

    /// Colours the pending hits of a layer: grouped by object (in ray
    /// order, so the result does not depend on threads), each group
    /// interpolated ("primitive") or shaded as one grid.
    fn colour_pending(
        &self,
        q: &RayQuery,
        context: &mut ShadingContext,
        s: &mut Scratch,
        outputs: &[HitOutput],
        opacity_only: bool,
        unshaded: bool,
    ) {
        let count = s.pending.len();
        s.values.reset(count, outputs);
        let mut order: Vec<usize> = (0..count).collect();
        order.sort_by_key(|&h| (self.object_of(&s.pending[h].1), h));
        let mut start = 0;
        while start < order.len() {
            let o = self.object_of(&s.pending[order[start]].1);
            let end =
                start + order[start..].iter().take_while(|&&h| self.object_of(&s.pending[h].1) == o).count();
            let group = &order[start..end];
            start = end;
            match if unshaded { Shading::Primitive } else { self.shading_for(q, o) } {
                Shading::Primitive => {
                    for &h in group {
                        let (j, hit) = s.pending[h];
                        let Some(g) = self.placed(&hit) else { continue };
                        let (ci, oi) = hits::primitive_colour(&g, &hit);
                        s.values.ci[h] = ci;
                        s.values.oi[h] = oi;
                        let ray = q.rays[j as usize];
                        for (k, out) in outputs.iter().enumerate() {
                            let mut v = [0.0f32; 3];
                            let name = out.name.strip_prefix("primitive:").unwrap_or(&out.name);
                            let found = match name {
                                "Ci" => {
                                    v = ci.to_array();
                                    true
                                }
                                "Oi" => {
                                    v = oi.to_array();
                                    true
                                }
                                _ => hits::interpolated(&g, &hit, &ray, name, &mut v[..out.components]),
                            };
                            if found {
                                for c in 0..out.components {
                                    s.values.outputs[k][c * count + h] = v[c];
                                }
                                s.values.found[k][h] = true;
                            }
                        }
                    }
                }
                Shading::Shader => {
                    for part in group.chunks(MAX_HITS_SHADED) {
                        self.shade_group(q, o, part, context, s, outputs, opacity_only);
                    }
                }
            }
        }
    }

    /// Shades the hits `group` (indices into `s.pending`) on object `o`
    /// as one grid with its shaders and lights (only its surface shader,
    /// unlit, when only the opacity matters).
    #[allow(clippy::too_many_arguments)]
    fn shade_group(
        &self,
        q: &RayQuery,
        o: usize,
        group: &[usize],
        context: &mut ShadingContext,
        s: &mut Scratch,
        outputs: &[HitOutput],
        opacity_only: bool,
    ) {
        let object = &self.objects[o];
        let side = if self.derivatives[o] && !opacity_only { 2 } else { 1 };
        let (mut hits, mut shaded): (Vec<(Ray, sheen_trace::Hit, Placed)>, Vec<usize>) = (vec![], vec![]);
        for &h in group {
            let (j, hit) = s.pending[h];
            if let Some(at) = self.placed(&hit) {
                hits.push((q.rays[j as usize], hit, at));
                shaded.push(h);
            }
        }
        hits::fill_grid(&mut s.grid, side, &hits);
        let time = hits.first().map_or(q.from.time, |h| h.0.time);
        let trace = object.rays.trace;
        let depth = q.from.depth.below(q.kind, (trace.max_diffuse_depth, trace.max_specular_depth));
        context.set_ray_context(RayContext { kind: Some(q.kind), depth, label: q.label.to_string(), time });
        // Output parameters of the shaders are kept; globals are read from
        // the grid.
        let kept: Vec<(String, usize)> = outputs
            .iter()
            .filter(|out| Global::from_name(&out.name).is_none() && !out.name.starts_with("primitive:"))
            .map(|out| (out.name.clone(), out.components))
            .collect();
        if kept != s.kept {
            context.keep_outputs(&kept);
            s.kept = kept;
        }
        let full = object.shaders();
        let shaders =
            if opacity_only { GridShaders { surface: full.surface, ..Default::default() } } else { full };
        context.shade(q.env, &object.info, &mut s.grid, &shaders);
        self.counters.shaded.fetch_add(s.grid.len() as u64, Ordering::Relaxed);
        let m = side * side;
        let count = s.pending.len();
        for (b, &h) in shaded.iter().enumerate() {
            let i = b * m;
            s.values.ci[h] = s.grid.get3(Global::Ci, i);
            s.values.oi[h] = s.grid.get3(Global::Oi, i);
            let n = s.grid.len();
            for (k, out) in outputs.iter().enumerate() {
                let c = out.components;
                let (j, hit) = s.pending[h];
                let mut v = [0.0f32; 3];
                let found = if let Some(name) = out.name.strip_prefix("primitive:") {
                    let ray = q.rays[j as usize];
                    self.placed(&hit).is_some_and(|at| hits::interpolated(&at, &hit, &ray, name, &mut v[..c]))
                } else if let Some(g) = Global::from_name(&out.name).filter(|g| g.components() == c) {
                    let plane = s.grid.plane(g);
                    for (comp, x) in v.iter_mut().enumerate().take(c) {
                        *x = plane[comp * n + i];
                    }
                    true
                } else {
                    match s
                        .kept
                        .iter()
                        .position(|(name, _)| *name == out.name)
                        .and_then(|p| context.kept_output(p))
                    {
                        Some(values) => {
                            for (comp, x) in v.iter_mut().enumerate().take(c) {
                                *x = values[comp * n + i];
                            }
                            true
                        }
                        None => false,
                    }
                };
                if found {
                    for comp in 0..c {
                        s.values.outputs[k][comp * count + h] = v[comp];
                    }
                    s.values.found[k][h] = true;
                }
            }
        }
    }
}

/// The product of two colours, channel by channel.
#[inline]
fn mul(a: Vec3, b: Vec3) -> Vec3 {
    Vec3::new(a.x * b.x, a.y * b.y, a.z * b.z)
}

impl RayTracer for SceneTracer<'_> {
    fn trace(&self, q: &RayQuery, nested: &mut NestedShading, a: &mut RayAnswers) {
        let t0 = Instant::now();
        self.counters.rays[kind_index(q.kind)].fetch_add(q.rays.len() as u64, Ordering::Relaxed);
        let Some(scene) = &self.scene else { return };
        let NestedShading { context, scratch, .. } = nested;
        if !scratch.as_ref().is_some_and(|s| s.is::<Scratch>()) {
            *scratch = Some(Box::new(Scratch::default()));
        }
        let Some(s) = scratch.as_mut().and_then(|s| s.downcast_mut::<Scratch>()) else { return };
        let mask = kind_mask(q.kind);
        s.rays.clear();
        s.rays.extend(q.rays.iter().map(|r| sheen_trace::Ray {
            origin: r.origin,
            dir: r.dir,
            tmin: r.tmin,
            tmax: r.tmax,
            time: r.time,
            mask,
        }));
        if q.want == Want::Opacity && !self.shaded_stop[kind_index(q.kind)] {
            let rays = std::mem::take(&mut s.rays);
            self.opacity_unshaded(q, scene, &rays, a);
            s.rays = rays;
        } else {
            self.layers(q, scene, context, s, a);
        }
        self.counters.cpu.fetch_add(t0.elapsed().as_nanos() as u64, Ordering::Relaxed);
    }

    fn scene_extent(&self) -> f32 {
        self.extent
    }
}

/// What stops each kind of ray at object `o` without shading it.
fn stops_of(o: &Object) -> [Stop; 3] {
    let a = o.attributes();
    let os = Vec3::from_array(a.opacity.to_array());
    let varying_os = o.primitive.geometry.vars().get("Os").is_some();
    let by_os = || {
        if varying_os {
            Stop::Shaded
        } else if os.x >= 1.0 && os.y >= 1.0 && os.z >= 1.0 {
            Stop::Opaque
        } else {
            Stop::Partly(os)
        }
    };
    // A surface shader whose Oi is plainly Os (or never set: 1) stops rays
    // as Os does, without running it.
    let surface = a.surface.as_deref().map(|s| &*s.program);
    let by_shader = || match surface.map(opacity_of) {
        None | Some(ShaderOpacity::Os) => by_os(),
        Some(ShaderOpacity::Opaque) => Stop::Opaque,
        Some(ShaderOpacity::Computed) => Stop::Shaded,
    };
    let r = &o.rays;
    let mode = |m: Shading| if m == Shading::Primitive { by_os() } else { by_shader() };
    let transmission = match r.blocking {
        Blocking::Opaque => Stop::Opaque,
        Blocking::Os => by_os(),
        Blocking::Shader => by_shader(),
    };
    [mode(r.specular), mode(r.diffuse), transmission]
}

enum ShaderOpacity {
    /// Oi is never written: it stays 1.
    Opaque,
    /// Oi is only ever set to Os.
    Os,
    Computed,
}

/// What a surface shader's Oi is, read from its code.
fn opacity_of(p: &ShaderProgram) -> ShaderOpacity {
    let code = &p.code;
    let Some(oi) = code.global(GlobalVar::Oi) else { return ShaderOpacity::Opaque };
    let os = code.global(GlobalVar::Os);
    let mut written = false;
    for inst in &code.insts {
        let (dst, plain) = match *inst {
            Inst::Copy { dst, src } => (Some(dst), Some(src) == os),
            Inst::FloatToTriple { dst, .. }
            | Inst::MakeTriple { dst, .. }
            | Inst::Unary { dst, .. }
            | Inst::Binary { dst, .. }
            | Inst::Select { dst, .. }
            | Inst::ArrayGet { dst, .. } => (Some(dst), false),
            Inst::Call { dst, .. } => (dst, false),
            _ => (None, false),
        };
        if dst == Some(oi) {
            if !plain {
                return ShaderOpacity::Computed;
            }
            written = true;
        }
    }
    if written {
        ShaderOpacity::Os
    } else {
        ShaderOpacity::Opaque
    }
}

impl SceneTracer<'_> {
    /// The `--stats` figures of the frame's rays.
    pub(crate) fn stats(&self) -> crate::RayStats {
        let load = |a: &AtomicU64| a.load(Ordering::Relaxed);
        crate::RayStats {
            specular: load(&self.counters.rays[0]),
            diffuse: load(&self.counters.rays[1]),
            transmission: load(&self.counters.rays[2]),
            shaded_hits: load(&self.counters.shaded),
            trace_cpu: Duration::from_nanos(load(&self.counters.cpu)),
            dice_time: self.build.dice_time,
            build_time: self.build.build_time,
            memory_bytes: self.build.memory_bytes,
            grids: self.build.grids,
            quads: self.build.quads,
        }
    }
}
