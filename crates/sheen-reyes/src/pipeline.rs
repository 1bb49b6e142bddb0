//! The stages of one render (reyes.md §2). Primitives are split into dice
//! jobs up front (in parallel, gathered in object order) and each job is
//! filed under the first row of buckets its bound reaches. Rows are then
//! streamed top to bottom: while the buckets of one row are sampled,
//! filtered and quantized in parallel, the jobs first needed by the next
//! row are diced, displaced, culled, shaded and busted in parallel, each
//! exactly once. A grid is freed as soon as the last row it reaches is
//! done, so memory holds about two rows of grids, not the frame's.
//!
//! A shaded grid contributes to its own row and the rows below. Where
//! displacement carried its micropolygons above its first row — beyond the
//! primitive's `displacementbound` — those are dropped, with one warning
//! per primitive. Every choice depends only on the frame (rows, bounds,
//! grid numbers), never on timing, so the image does not depend on the
//! number of threads.

use crate::camera::PixelRect;
use crate::dice::bounds::{key_plane, largest_stretch, Deforming, Expanded, Reach};
use crate::dice::split::{DiceJob, Splitter};
use crate::dice::surface::Surface;
use crate::hider::filter::{Reconstruction, Samples};
use crate::hider::grid::{facing_away, Bust, ShadedGrid};
use crate::hider::sampler::{BucketSampler, DepthFilter, SampleOutputs};
use crate::output::{Channel, Outputs};
use crate::primitives::object::Object;
use crate::rays::SceneTracer;
use crate::setup::{self, FrameSetup};
use crate::{PixelData, RenderSettings, RenderStats};
use rayon::prelude::*;
use sheen_diag::{Diagnostic, Reporter};
use sheen_math::{Matrix, Vec3};
use sheen_scene::{matrix_at_time, Frame, Primitive};
use sheen_shade::{
    Global, Grid, NonFiniteTally, RayContext, RayDepth, ShaderBinding, ShadingContext, ShadingEnv,
};
use std::collections::HashSet;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Renders every output's pixels over the crop window, quantized as its
/// imaging says, row by row with the output's channels interleaved.
pub(crate) fn render_outputs(
    frame: &Frame,
    setup: &FrameSetup,
    outputs: &Outputs,
    settings: &RenderSettings,
    reporter: &dyn Reporter,
    stats: &mut RenderStats,
) -> Vec<PixelData> {
    let start = Instant::now();
    let objects = objects(frame, setup, reporter);
    let motion: Vec<Movement> = objects.iter().map(|o| movement(o, frame)).collect();
    let reaches: Vec<Arc<Reach>> =
        objects.iter().zip(&motion).map(|(o, m)| Arc::new(reach(o, m, frame, setup, reporter))).collect();
    let jobs = split(frame, &objects, &motion, &reaches, setup, reporter);
    stats.split_time = start.elapsed();
    stats.primitives = objects.len();

    let start = Instant::now();
    let layout = Layout::new(setup);
    let mut stream = Stream::new(&layout, jobs, setup);
    let camera = &setup.camera;
    let options = frame.options.queryable();
    let textures = sheen_tex::TextureCache::new(sheen_tex::CacheOptions {
        memory: frame.options.texture_memory as usize * 1024,
        search_path: frame.options.search_paths.get("texture").to_string(),
        shadow_bias: frame.options.shadow_bias,
    });
    let max_ray_depth = setup::max_ray_depth(&frame.options, reporter);
    let nonfinite = NonFiniteTally::new();
    let unlit = ShadingEnv {
        world_to_camera: frame.camera.world_to_camera,
        camera_to_screen: camera.camera_to_screen,
        screen_to_ndc: camera.screen_to_ndc,
        ndc_to_raster: camera.ndc_to_raster,
        coordinate_systems: &frame.coordinate_systems,
        orthographic: camera.orthographic,
        clipping: (camera.near, camera.far),
        options: &options,
        textures: Some(&textures),
        max_ray_depth,
        shutter: setup.shutter,
        loop_budget: frame.options.loop_iterations,
        nonfinite: Some(&nonfinite),
        ..ShadingEnv::new(reporter)
    };
    let t0 = Instant::now();
    let tracer = SceneTracer::new(frame, &objects, &motion, &reaches, setup, &unlit);
    let env = ShadingEnv { tracer: Some(&tracer), ..unlit };
    let trace_setup = t0.elapsed();
    let shader =
        Shader { contexts: Pool::default(), objects: &objects, motion: &motion, env: &env, setup, outputs };
    let sample_outputs = SampleOutputs {
        shutter: setup.samples.motion.then_some(setup.shutter),
        depth: outputs.needs_depth,
        aov_floats: outputs.aov_floats,
    };
    let mut images: Vec<PixelData> = outputs
        .list
        .iter()
        .map(|o| {
            let n = layout.crop.width() as usize * layout.crop.height() as usize * o.channels.len();
            let one = o.imaging.quantize.one;
            if one == 0.0 || one > 65535.0 {
                PixelData::F32(vec![0.0; n])
            } else if one <= 255.0 {
                PixelData::U8(vec![0; n])
            } else {
                PixelData::U16(vec![0; n])
            }
        })
        .collect();
    let timers = Timers::default();
    let imager = frame.options.imager.as_deref().map(|i| ShaderBinding {
        program: &i.program,
        overrides: &i.overrides,
        shader_to_world: i.shader_to_world,
    });
    let hiding = Hiding {
        layout: &layout,
        setup,
        outputs,
        samples: sample_outputs,
        timers: &timers,
        works: Pool::default(),
        imager: imager.map(|b| (b, &env)),
    };
    let mut warned = HashSet::new();
    let first = stream.take_row(0);
    let shaded = shader.shade_all(first, &timers);
    stream.insert(0, shaded, &objects, &mut warned, reporter, stats);
    for row in 0..layout.rows {
        stream.sort_row(row);
        let next = if row + 1 < layout.rows { stream.take_row(row + 1) } else { vec![] };
        let (buckets, shaded) =
            rayon::join(|| stream.sample_row(row, &hiding), || shader.shade_all(next, &timers));
        for (column, bucket) in buckets.into_iter().enumerate() {
            write_bucket(&mut images, outputs, &layout, layout.rect(column as i32, row), &bucket);
        }
        stream.finish_row(row);
        if row + 1 < layout.rows {
            stream.insert(row + 1, shaded, &objects, &mut warned, reporter, stats);
        }
        if let Some(progress) = &settings.progress {
            progress.report((row as usize + 1) * layout.columns as usize, layout.count());
        }
    }
    nonfinite.report(reporter);
    stats.render_time = start.elapsed();
    stats.buckets = layout.count();
    stats.peak_grids = stream.peak;
    let mut rays = tracer.stats();
    rays.dice_time = trace_setup.saturating_sub(rays.build_time);
    stats.rays = Some(rays);
    stats.shade_cpu = Duration::from_nanos(timers.shade.into_inner());
    stats.sample_cpu = Duration::from_nanos(timers.sample.into_inner());
    stats.filter_cpu = Duration::from_nanos(timers.filter.into_inner());
    images
}

/// Reusable per-task memory: rayon makes a new task state for every piece
/// of work it splits off, so each takes one from here and gives it back
/// when dropped, instead of allocating afresh for every row.
struct Pool<T> {
    free: std::sync::Mutex<Vec<T>>,
}

impl<T> Default for Pool<T> {
    fn default() -> Pool<T> {
        Pool { free: std::sync::Mutex::new(vec![]) }
    }
}

impl<T: Default> Pool<T> {
    fn take(&self) -> Pooled<'_, T> {
        self.take_or(T::default)
    }

    fn take_or(&self, make: impl FnOnce() -> T) -> Pooled<'_, T> {
        let item = self.free.lock().ok().and_then(|mut f| f.pop()).unwrap_or_else(make);
        Pooled { pool: self, item }
    }
}

/// An item taken from a [`Pool`], returned to it when dropped.
struct Pooled<'a, T: Default> {
    pool: &'a Pool<T>,
    item: T,
}

impl<T: Default> std::ops::Deref for Pooled<'_, T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.item
    }
}

impl<T: Default> std::ops::DerefMut for Pooled<'_, T> {
    fn deref_mut(&mut self) -> &mut T {
        &mut self.item
    }
}

impl<T: Default> Drop for Pooled<'_, T> {
    fn drop(&mut self) {
        if let Ok(mut free) = self.pool.free.lock() {
            free.push(std::mem::take(&mut self.item));
        }
    }
}

/// CPU time summed over threads, in nanoseconds.
#[derive(Default)]
struct Timers {
    shade: AtomicU64,
    sample: AtomicU64,
    filter: AtomicU64,
}

fn add_time(counter: &AtomicU64, since: Instant) {
    counter.fetch_add(since.elapsed().as_nanos() as u64, Ordering::Relaxed);
}

/// The frame's primitives with their shading rates checked; a bad rate is
/// reported once per attribute set.
fn objects<'f>(frame: &'f Frame, setup: &FrameSetup, reporter: &dyn Reporter) -> Vec<Object<'f>> {
    let mut warned = HashSet::new();
    let mut warned_rays = HashSet::new();
    frame
        .primitives
        .iter()
        .filter_map(|p| {
            // Level of detail: a representation out of its range is not
            // part of the frame at all (nor of what rays see).
            let dissolve = match crate::detail::level(p, frame, &setup.camera) {
                Some(None) => return None,
                Some(dissolve) => dissolve,
                None => None,
            };
            let rate = match setup::shading_rate(p.attributes.shading_rate) {
                Ok(rate) => rate,
                Err((rate, message)) => {
                    if warned.insert(Arc::as_ptr(&p.attributes)) {
                        let d = Diagnostic::warning(message);
                        reporter.report(match p.source {
                            Some(span) => d.at(span),
                            None => d,
                        });
                    }
                    rate
                }
            };
            let mut object = Object::new(p, frame, rate);
            object.dissolve = dissolve;
            if !object.ray_problems.is_empty() && warned_rays.insert(Arc::as_ptr(&p.attributes)) {
                for problem in &object.ray_problems {
                    reporter.report(object.warning(problem));
                }
            }
            Some(object)
        })
        .collect()
}

/// How a primitive moves (rib.md §10). One with both deformation and
/// transformation keys deforms: each deformation key's shape is placed by
/// the transformation at that key's time.
pub(crate) enum Movement {
    Still,
    /// Per transformation key (ascending) its time and the matrix taking a
    /// camera-space point at the first key there (the identity first).
    Transform(Vec<(f32, Matrix)>),
    /// The times of its deformation keys (ascending), whose shapes its
    /// pieces carry ([`Deforming`]).
    Deform(Vec<f32>),
}

fn movement(object: &Object, frame: &Frame) -> Movement {
    let p = object.primitive;
    if p.deformation_keys.len() >= 2 {
        let times: Vec<f32> = p.deformation_keys.iter().map(|(t, _)| *t).collect();
        if times.windows(2).all(|w| w[0] < w[1]) {
            return Movement::Deform(times);
        }
        return Movement::Still;
    }
    let keys = &p.transform_keys;
    let camera = &frame.camera.motion;
    if keys.len() < 2 && camera.len() < 2 {
        return Movement::Still;
    }
    // Object→camera at each key of either the object's motion or the
    // camera's (each between its own keys linearly, beyond them its end
    // keys), taken from where it is diced: at the first of those times.
    let mut times: Vec<f32> = keys.iter().chain(camera).map(|(t, _)| *t).collect();
    times.sort_by(f32::total_cmp);
    times.dedup();
    // A key's own matrix at its time (not one interpolated to it).
    let key_at = |keys: &[(f32, Matrix)], t: f32, still: Matrix| {
        keys.iter().find(|k| k.0 == t).map_or_else(|| matrix_at_time(keys, t).unwrap_or(still), |k| k.1)
    };
    let at = |t: f32| key_at(keys, t, p.object_to_world) * key_at(camera, t, frame.camera.world_to_camera);
    let Some(from_first) = at(times[0]).inverse() else { return Movement::Still };
    let mut out: Vec<(f32, Matrix)> = times.iter().map(|&t| (t, from_first * at(t))).collect();
    out[0].1 = Matrix::IDENTITY;
    if out.iter().any(|(t, m)| !(t.is_finite() && m.is_finite())) {
        return Movement::Still;
    }
    Movement::Transform(out)
}

/// How far an object's points may get from where they are diced.
fn reach(
    object: &Object,
    motion: &Movement,
    frame: &Frame,
    setup: &FrameSetup,
    reporter: &dyn Reporter,
) -> Reach {
    let a = object.attributes();
    let w = frame.camera.world_to_camera;
    let displacement = match (&a.displacement, &a.displacement_bound) {
        (Some(shader), Some((radius, space))) if *radius > 0.0 && radius.is_finite() => {
            let to_camera = match space.as_str() {
                "object" | "" => Some(object.primitive.object_to_world * w),
                "world" => Some(w),
                "camera" | "current" | "eye" => Some(Matrix::IDENTITY),
                "shader" => Some(shader.shader_to_world * w),
                name => frame.coordinate_systems.iter().find(|(n, _)| n == name).map(|(_, m)| *m * w),
            };
            match to_camera {
                Some(m) => radius * largest_stretch(&m),
                None => {
                    let msg = format!(
                        "has a displacement bound in the unknown space \"{space}\"; it is taken in object space"
                    );
                    reporter.report(object.warning(&msg));
                    radius * largest_stretch(&(object.primitive.object_to_world * w))
                }
            }
        }
        _ => 0.0,
    };
    Reach {
        displacement,
        motion: match motion {
            Movement::Transform(keys) => keys.iter().skip(1).map(|(_, m)| *m).collect(),
            _ => Arc::from(vec![]),
        },
        lens: setup.samples.lens.map(|l| (l.radius, l.focal_distance)),
    }
}

/// Every object's dice jobs, in object order; problems are reported in
/// object order too.
fn split(
    frame: &Frame,
    objects: &[Object],
    motion: &[Movement],
    reaches: &[Arc<Reach>],
    setup: &FrameSetup,
    reporter: &dyn Reporter,
) -> Vec<DiceJob> {
    let (px, py) = setup.filter.padding();
    let splitter =
        Splitter::new(&setup.camera, setup.camera.crop.padded(px, py), setup.grid_size, setup.eye_splits);
    let per_object: Vec<(Vec<DiceJob>, Vec<String>)> = objects
        .par_iter()
        .enumerate()
        .map(|(index, object)| {
            let (mut jobs, mut problems) = (vec![], vec![]);
            if !object.rays.camera {
                // Hidden from the camera (rays may still see it).
                return (jobs, problems);
            }
            let surfaces = match motion[index] {
                Movement::Deform(_) => deforming_surfaces(frame, object, &mut problems),
                _ => object.surfaces(&mut problems),
            };
            match surfaces {
                Ok(surfaces) => {
                    let surfaces = surfaces.into_iter().map(|s| Expanded::wrap(s, &reaches[index])).collect();
                    splitter.run(index, object.shading_rate, surfaces, &mut jobs, &mut problems)
                }
                Err(problem) => problems.push(problem),
            }
            (jobs, problems)
        })
        .collect();
    let mut all = vec![];
    for (object, (jobs, problems)) in objects.iter().zip(per_object) {
        for p in problems {
            reporter.report(object.warning(&p));
        }
        all.extend(jobs);
    }
    all
}

/// A deforming primitive's surfaces: each one the same surface of its
/// shape at every deformation key, placed by the transformation at that
/// key's time (a moving transform's path between those times is taken
/// as straight). When the keys do not break into the same surfaces, the
/// first key alone (with a warning).
pub(crate) fn deforming_surfaces(
    frame: &Frame,
    object: &Object,
    problems: &mut Vec<String>,
) -> Result<Vec<Box<dyn Surface>>, String> {
    let first = object.surfaces(problems)?;
    let p = object.primitive;
    let mut keys: Vec<Vec<Box<dyn Surface>>> = vec![];
    // A moving camera: each key's shape where the camera sees it then (as
    // if the world moved the other way).
    let camera = &frame.camera.motion;
    let world_still = frame.camera.world_to_camera.inverse().filter(|_| camera.len() >= 2);
    for (time, geometry) in &p.deformation_keys[1..] {
        let mut object_to_world = p.object_to_world_at(*time);
        if let (Some(still), Some(w)) = (world_still, matrix_at_time(camera, *time)) {
            object_to_world = object_to_world * w * still;
        }
        let at_key = Primitive {
            geometry: geometry.clone(),
            object_to_world,
            transform_keys: vec![],
            deformation_keys: vec![],
            ..p.clone()
        };
        let key = Object::new(&at_key, frame, object.shading_rate).surfaces(&mut vec![]);
        match key {
            Ok(key) if key.len() == first.len() => keys.push(key),
            _ => {
                problems.push("changes shape between its deformation keys; it is rendered unblurred".into());
                return Ok(first);
            }
        }
    }
    let mut keys: Vec<std::vec::IntoIter<Box<dyn Surface>>> =
        keys.into_iter().map(|k| k.into_iter()).collect();
    Ok(first
        .into_iter()
        .map(|s| {
            let rest = keys.iter_mut().filter_map(|k| k.next());
            Box::new(Deforming { keys: std::iter::once(s).chain(rest).collect() }) as Box<dyn Surface>
        })
        .collect())
}

/// The buckets over the crop window./// The buckets over the crop window.
#[derive(Clone, Copy)]
struct Layout {
    crop: PixelRect,
    size: (i32, i32),
    columns: i32,
    rows: i32,
    /// Pixels of samples beyond a bucket that its pixels' filters reach.
    pad: (i32, i32),
}

impl Layout {
    fn new(setup: &FrameSetup) -> Layout {
        let crop = setup.camera.crop;
        let (bw, bh) = (setup.bucket_size.0 as i32, setup.bucket_size.1 as i32);
        Layout {
            crop,
            size: (bw, bh),
            columns: (crop.width() as i32 + bw - 1) / bw,
            rows: (crop.height() as i32 + bh - 1) / bh,
            pad: setup.filter.padding(),
        }
    }

    fn count(&self) -> usize {
        (self.columns * self.rows) as usize
    }

    fn rect(&self, column: i32, row: i32) -> PixelRect {
        let (x, y) = (self.crop.x0 + column * self.size.0, self.crop.y0 + row * self.size.1);
        PixelRect {
            x0: x,
            y0: y,
            x1: (x + self.size.0).min(self.crop.x1),
            y1: (y + self.size.1).min(self.crop.y1),
        }
    }

    /// The columns and rows of the buckets whose samples a raster box
    /// reaches (inclusive, clipped), or `None` when it reaches none.
    fn buckets(&self, [x0, y0, x1, y1]: [f32; 4]) -> Option<(i32, i32, i32, i32)> {
        let range = |lo: f32, hi: f32, pad: i32, origin: i32, size: i32, count: i32| -> (i32, i32) {
            let cell = |v: f32, d: i64| {
                (v.floor().clamp(-1e9, 1e9) as i64 + d - origin as i64).div_euclid(size as i64)
            };
            (cell(lo, -(pad as i64)).max(0) as i32, cell(hi, pad as i64).min(count as i64 - 1) as i32)
        };
        if !(x0 <= x1 && y0 <= y1) {
            return None;
        }
        let (c0, c1) = range(x0, x1, self.pad.0, self.crop.x0, self.size.0, self.columns);
        let (r0, r1) = range(y0, y1, self.pad.1, self.crop.y0, self.size.1, self.rows);
        (c0 <= c1 && r0 <= r1).then_some((c0, r0, c1, r1))
    }
}

/// The grids in flight: jobs waiting for their first row, shaded grids,
/// and which buckets each reaches.
struct Stream {
    /// Per row: the jobs first needed there (number, job), in job order.
    waiting: Vec<Vec<(u32, DiceJob)>>,
    /// Per job, its grid while live: boxed, so that the slots of the
    /// frame's every job (tens of thousands at high resolutions) cost a
    /// pointer each, not a whole grid header.
    grids: Vec<Option<Box<ShadedGrid>>>,
    /// Per bucket (row by row): the grids reaching it.
    lists: Vec<Vec<u32>>,
    /// Per row: the grids whose last row it is.
    expiring: Vec<Vec<u32>>,
    layout: Layout,
    columns: i32,
    live: usize,
    peak: usize,
}

impl Stream {
    fn new(layout: &Layout, jobs: Vec<DiceJob>, setup: &FrameSetup) -> Stream {
        let mut waiting: Vec<Vec<(u32, DiceJob)>> = (0..layout.rows).map(|_| vec![]).collect();
        let count = jobs.len();
        for (id, job) in jobs.into_iter().enumerate() {
            if let Some((_, r0, _, _)) = layout.buckets(raster_bound(&job, setup)) {
                waiting[r0 as usize].push((id as u32, job));
            }
        }
        Stream {
            waiting,
            grids: (0..count).map(|_| None).collect(),
            lists: vec![vec![]; layout.count()],
            expiring: vec![vec![]; layout.rows as usize],
            layout: *layout,
            columns: layout.columns,
            live: 0,
            peak: 0,
        }
    }

    fn take_row(&mut self, row: i32) -> Vec<(u32, DiceJob)> {
        std::mem::take(&mut self.waiting[row as usize])
    }

    /// Files freshly shaded grids (first needed in `row`) under the
    /// buckets they reach in that row and below.
    fn insert(
        &mut self,
        row: i32,
        shaded: Vec<(u32, usize, Shaded)>,
        objects: &[Object],
        warned: &mut HashSet<usize>,
        reporter: &dyn Reporter,
        stats: &mut RenderStats,
    ) {
        for (id, object, result) in shaded {
            stats.shaded_points += result.points;
            stats.culled_grids += result.culled as usize;
            let Some(grid) = result.grid else { continue };
            let Some((c0, r0, c1, r1)) = self.layout.buckets(grid.bound) else { continue };
            if r0 < row && warned.insert(object) {
                reporter.report(objects[object].warning(
                    "is displaced beyond its displacement bound; the micropolygons outside it may be \
                     missing (raise its \"displacementbound\")",
                ));
            }
            let first = r0.max(row);
            if first > r1 {
                continue;
            }
            for r in first..=r1 {
                for c in c0..=c1 {
                    self.lists[(r * self.columns + c) as usize].push(id);
                }
            }
            stats.grids += 1;
            stats.micropolygons += grid.micropolygons();
            self.expiring[r1 as usize].push(id);
            self.grids[id as usize] = Some(Box::new(grid));
            self.live += 1;
            self.peak = self.peak.max(self.live);
        }
    }

    /// Orders each bucket of `row` front to back (by nearest depth, then
    /// grid number), which makes occlusion culling effective.
    fn sort_row(&mut self, row: i32) {
        let grids = &self.grids;
        let depth = |g: u32| grids[g as usize].as_ref().map_or(f32::INFINITY, |g| g.zmin);
        for c in 0..self.columns {
            self.lists[(row * self.columns + c) as usize]
                .sort_by(|&a, &b| depth(a).total_cmp(&depth(b)).then(a.cmp(&b)));
        }
    }

    /// Samples, filters and quantizes the buckets of `row`, in parallel.
    fn sample_row(&self, row: i32, h: &Hiding) -> Vec<BucketPixels> {
        let layout = h.layout;
        (0..layout.columns)
            .into_par_iter()
            .map_init(
                || h.works.take(),
                |work, column| {
                    let work = &mut **work;
                    let rect = layout.rect(column, row);
                    let t0 = Instant::now();
                    work.sampler.begin(rect.padded(layout.pad.0, layout.pad.1), &h.setup.samples, &h.samples);
                    for &g in &self.lists[(row * layout.columns + column) as usize] {
                        if let Some(grid) = &self.grids[g as usize] {
                            work.sampler.add_grid(grid);
                        }
                    }
                    work.sampler.resolve();
                    add_time(&h.timers.sample, t0);
                    let t1 = Instant::now();
                    let pixels = work.finish(rect, h);
                    add_time(&h.timers.filter, t1);
                    pixels
                },
            )
            .collect()
    }

    /// Frees the grids no later row needs.
    fn finish_row(&mut self, row: i32) {
        for id in std::mem::take(&mut self.expiring[row as usize]) {
            self.grids[id as usize] = None;
            self.live -= 1;
        }
        for c in 0..self.columns {
            self.lists[(row * self.columns + c) as usize] = vec![];
        }
    }
}

/// The raster box a dice job's bound (grown for displacement, motion and
/// the lens) projects to: the splitter only dices pieces in front of the
/// eye plane, so every corner projects.
fn raster_bound(job: &DiceJob, setup: &FrameSetup) -> [f32; 4] {
    let mut b = [f32::INFINITY, f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY];
    let bound = job.surface.bound();
    let camera = &setup.camera;
    for c in bound.corners() {
        // Corners before the near plane still bound the part beyond it.
        let c = Vec3::new(c.x, c.y, c.z.max(camera.near.max(1e-5)));
        match camera.project(c) {
            Some((x, y)) => b = [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)],
            None => return [-1e9, -1e9, 1e9, 1e9],
        }
    }
    b
}

/// A deforming grid's later keys (taken out of its primitive variables)
/// and its points before displacement; nothing for other grids.
pub(crate) fn deformation(movement: &Movement, grid: &mut Grid) -> (Vec<Vec<f32>>, Vec<f32>) {
    match movement {
        Movement::Deform(times) => {
            let planes: Vec<Vec<f32>> = (1..times.len())
                .filter_map(|k| {
                    let at = grid.primvars.iter().position(|p| p.name == key_plane(k))?;
                    Some(grid.primvars.remove(at).data)
                })
                .collect();
            (planes, grid.plane(Global::P).to_vec())
        }
        _ => (vec![], vec![]),
    }
}

/// Camera-space positions of a (displaced) grid's points at each motion
/// key, in ascending time; empty when it does not move. A deforming
/// grid's keys are each moved by the displacement its first key got.
pub(crate) fn motion_keys(
    movement: &Movement,
    grid: &Grid,
    deformed: &[Vec<f32>],
    undisplaced: &[f32],
) -> Vec<(f32, Vec<Vec3>)> {
    let n = grid.len();
    let p = |k: usize| grid.get3(Global::P, k);
    match movement {
        Movement::Still => vec![],
        Movement::Transform(keys) => {
            keys.iter().map(|(t, m)| (*t, (0..n).map(|k| m.transform_point(p(k))).collect())).collect()
        }
        Movement::Deform(times) if deformed.len() + 1 == times.len() => {
            let at = |plane: &[f32], k: usize| Vec3::new(plane[k], plane[n + k], plane[2 * n + k]);
            std::iter::once((times[0], (0..n).map(p).collect()))
                .chain(deformed.iter().zip(&times[1..]).map(|(plane, &t)| {
                    (t, (0..n).map(|k| at(plane, k) + (p(k) - at(undisplaced, k))).collect())
                }))
                .collect()
        }
        Movement::Deform(_) => vec![],
    }
}

/// What shading one job gave.
struct Shaded {
    grid: Option<ShadedGrid>,
    /// Points diced and run through the shaders.
    points: usize,
    /// Every micropolygon faced away: the surface shader did not run.
    culled: bool,
}

/// Dices, shades and busts jobs.
struct Shader<'a> {
    /// Shading memory, reused across rows.
    contexts: Pool<(ShadingContext, Grid)>,
    objects: &'a [Object<'a>],
    motion: &'a [Movement],
    env: &'a ShadingEnv<'a>,
    setup: &'a FrameSetup,
    outputs: &'a Outputs,
}

impl Shader<'_> {
    /// Shades `jobs` in parallel; results in job order, each with its
    /// number and object.
    fn shade_all(&self, jobs: Vec<(u32, DiceJob)>, timers: &Timers) -> Vec<(u32, usize, Shaded)> {
        jobs.into_par_iter()
            .map_init(
                || {
                    self.contexts.take_or(|| {
                        let mut context = ShadingContext::new();
                        context.keep_outputs(&self.outputs.kept);
                        (context, Grid::default())
                    })
                },
                |work, (id, job)| {
                    let (context, grid) = &mut **work;
                    let t0 = Instant::now();
                    let shaded = self.shade(id, &job, context, grid);
                    add_time(&timers.shade, t0);
                    (id, job.object, shaded)
                },
            )
            .collect()
    }

    fn shade(&self, id: u32, job: &DiceJob, context: &mut ShadingContext, grid: &mut Grid) -> Shaded {
        let object = &self.objects[job.object];
        let a = object.attributes();
        let camera = &self.setup.camera;
        grid.reset(job.nu + 1, job.nv + 1);
        grid.fill3(Global::Cs, Vec3::from_array(a.color.to_array()));
        grid.fill3(Global::Os, Vec3::from_array(a.opacity.to_array()));
        job.surface.dice(job.nu, job.nv, object.orientation, grid);
        let movement = &self.motion[job.object];
        let (deformed, undisplaced) = deformation(movement, grid);
        let shaders = object.shaders();
        let trace = object.info.trace;
        context.set_ray_context(RayContext {
            kind: None,
            depth: RayDepth {
                max_diffuse: trace.max_diffuse_depth,
                max_specular: trace.max_specular_depth,
                ..RayDepth::default()
            },
            label: String::new(),
            time: self.setup.shutter.0,
        });
        context.displace(self.env, &object.info, grid, &shaders);
        job.surface.close_seams(grid);
        let points = grid.len();
        let away = if a.sides == 1 {
            let user_normals = object.primitive.geometry.vars().get("N").is_some();
            match facing_away(grid, camera.orthographic, user_normals) {
                Some(away) => Some(away),
                None => return Shaded { grid: None, points, culled: true },
            }
        } else {
            None
        };
        context.shade_surface(self.env, &object.info, grid, &shaders);
        job.surface.finish(grid);
        let motion = motion_keys(movement, grid, &deformed, &undisplaced);
        let bust = Bust {
            camera,
            motion: &motion,
            shutter: self.setup.shutter,
            lens: self.setup.samples.lens,
            aovs: &self.outputs.aovs,
            aov_floats: self.outputs.aov_floats,
            keep_transparent: self.setup.samples.z_threshold == [0.0; 3],
            trim: object.trim(),
            dissolve: object.dissolve,
        };
        let grid = ShadedGrid::bust(grid, context, &bust, a, away.as_deref(), id);
        Shaded { grid, points, culled: false }
    }
}

/// What every bucket of a frame is sampled, filtered and quantized with.
struct Hiding<'a> {
    layout: &'a Layout,
    setup: &'a FrameSetup,
    outputs: &'a Outputs,
    samples: SampleOutputs,
    timers: &'a Timers,
    works: Pool<BucketWork>,
    /// The `Imager` shader, run on the exposed colour before quantizing.
    imager: Option<(ShaderBinding<'a>, &'a ShadingEnv<'a>)>,
}

/// One thread's memory for rendering buckets.
#[derive(Default)]
struct BucketWork {
    sampler: BucketSampler,
    reconstruction: Reconstruction,
    filtered: Vec<[f32; 4]>,
    filtered_aov: Vec<f32>,
    imager: (ShadingContext, Grid),
    order: Vec<usize>,
}

/// A finished bucket: per output, its pixels' channels after imaging.
struct BucketPixels {
    outputs: Vec<Vec<f32>>,
}

impl BucketWork {
    /// Filters the resolved samples into the pixels of `rect` and makes
    /// every output's channels of them, exposed and quantized.
    fn finish(&mut self, rect: PixelRect, h: &Hiding) -> BucketPixels {
        let (setup, outputs) = (h.setup, h.outputs);
        let samples = Samples {
            region: &self.sampler.region,
            rgba: &self.sampler.resolved,
            extra: &self.sampler.resolved_aov,
            stride: outputs.aov_floats,
        };
        self.reconstruction.run(&setup.filter, rect, &samples, &mut self.filtered, &mut self.filtered_aov);
        let imaged = match h.imager {
            Some((binding, env)) => {
                self.image(rect, &binding, env, &setup.imaging);
                true
            }
            None => false,
        };
        let sampler = &self.sampler;
        let w = rect.width() as usize;
        let depth = |px: i32, py: i32| -> f32 {
            let z = sampler.region.pixel_samples(px, py).map(|i| sampler.resolved_depth[i]);
            let far = setup.camera.far;
            let (mut lo, mut hi, mut sum, mut n) = (f32::INFINITY, f32::NEG_INFINITY, 0.0f32, 0u32);
            for z in z.filter(|z| z.is_finite()) {
                lo = lo.min(z);
                hi = hi.max(z);
                sum += z;
                n += 1;
            }
            if n == 0 {
                return far;
            }
            match setup.samples.depth_filter {
                DepthFilter::Min => lo,
                DepthFilter::Max => hi,
                DepthFilter::Average | DepthFilter::Midpoint => sum / n as f32,
            }
        };
        let a = outputs.aov_floats;
        let mut result = BucketPixels { outputs: Vec::with_capacity(outputs.list.len()) };
        for o in &outputs.list {
            let im = &o.imaging;
            let mut values = Vec::with_capacity(self.filtered.len() * o.channels.len());
            let dithered = im.quantize.one != 0.0;
            for (k, p) in self.filtered.iter().enumerate() {
                let (x, y) = (rect.x0 + (k % w) as i32, rect.y0 + (k / w) as i32);
                // The dither's hash of (x, y), once for all the channels.
                let pixel = if dithered { crate::imaging::Imaging::dither_pixel(x, y) } else { 0 };
                for (ch, channel) in o.channels.iter().enumerate() {
                    let v = match *channel {
                        Channel::Rgba(c) if c < 3 && imaged => p[c],
                        Channel::Rgba(c) if c < 3 => im.expose(p[c]),
                        Channel::Rgba(_) => p[3],
                        Channel::Depth => {
                            values.push(depth(x, y));
                            continue;
                        }
                        Channel::Aov { slot, component } => {
                            im.expose(self.filtered_aov[k * a + outputs.aovs[slot].offset + component])
                        }
                    };
                    values.push(im.quantize_at(v, pixel, ch as u32));
                }
            }
            result.outputs.push(values);
        }
        result
    }
}

impl BucketWork {
    /// Exposes the filtered colour and runs the imager shader over it (rib.md
    /// §5): P at each pixel's centre, Ci the colour, Oi and alpha its
    /// coverage. `alpha` is uniform in an imager, so pixels of equal alpha
    /// are shaded together.
    fn image(
        &mut self,
        rect: PixelRect,
        binding: &ShaderBinding,
        env: &ShadingEnv,
        frame: &crate::imaging::Imaging,
    ) {
        let w = rect.width() as usize;
        let pixels = &mut self.filtered;
        for p in pixels.iter_mut() {
            for c in &mut p[..3] {
                *c = frame.expose(*c);
            }
        }
        self.order.clear();
        self.order.extend(0..pixels.len());
        self.order.sort_by(|&a, &b| pixels[a][3].total_cmp(&pixels[b][3]).then(a.cmp(&b)));
        let (context, grid) = &mut self.imager;
        let mut start = 0;
        while start < self.order.len() {
            let alpha = pixels[self.order[start]][3];
            let count = self.order[start..].iter().take_while(|&&i| pixels[i][3] == alpha).count();
            let group = &self.order[start..start + count];
            start += count;
            grid.reset(group.len(), 1);
            for (k, &i) in group.iter().enumerate() {
                let (x, y) =
                    ((rect.x0 + (i % w) as i32) as f32 + 0.5, (rect.y0 + (i / w) as i32) as f32 + 0.5);
                grid.set3(Global::P, k, Vec3::new(x, y, 0.0));
                grid.set3(Global::Ci, k, Vec3::new(pixels[i][0], pixels[i][1], pixels[i][2]));
                grid.set3(Global::Oi, k, Vec3::splat(alpha));
            }
            let alpha = context.shade_imager(env, binding, grid, alpha);
            for (k, &i) in group.iter().enumerate() {
                let ci = grid.get3(Global::Ci, k);
                pixels[i] = [ci.x, ci.y, ci.z, alpha];
            }
        }
    }
}

/// Copies a finished bucket into the outputs' images.
fn write_bucket(
    images: &mut [PixelData],
    outputs: &Outputs,
    layout: &Layout,
    rect: PixelRect,
    bucket: &BucketPixels,
) {
    let width = layout.crop.width() as usize;
    let w = rect.width() as usize;
    for ((image, output), values) in images.iter_mut().zip(&outputs.list).zip(&bucket.outputs) {
        let n = output.channels.len();
        for (row, chunk) in values.chunks(w * n).enumerate() {
            let y = (rect.y0 - layout.crop.y0) as usize + row;
            let start = (y * width + (rect.x0 - layout.crop.x0) as usize) * n;
            match image {
                PixelData::U8(d) => {
                    for (d, v) in d[start..start + w * n].iter_mut().zip(chunk) {
                        *d = v.clamp(0.0, 255.0) as u8;
                    }
                }
                PixelData::U16(d) => {
                    for (d, v) in d[start..start + w * n].iter_mut().zip(chunk) {
                        *d = v.clamp(0.0, 65535.0) as u16;
                    }
                }
                // Shading results are finite already, but filtering huge
                // ones can overflow: no NaN or infinity reaches the file,
                // except the infinite depth of empty space.
                PixelData::F32(d) => {
                    let dst = &mut d[start..start + w * n];
                    for ((d, v), channel) in dst.iter_mut().zip(chunk).zip(output.channels.iter().cycle()) {
                        *d = if v.is_nan() {
                            0.0
                        } else if matches!(channel, Channel::Depth) {
                            *v
                        } else {
                            v.clamp(f32::MIN, f32::MAX)
                        };
                    }
                }
            }
        }
    }
}
