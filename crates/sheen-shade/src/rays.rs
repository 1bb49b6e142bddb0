//! What shading asks of a ray tracer and what it gets back (ARCHITECTURE.md
//! decision 6): a shader's ray calls (`trace`, `transmission`,
//! `occlusion`, `indirectdiffuse`, `gather`, `environment("raytrace")`,
//! `shadow("raytrace")`, traced light shadows) make one [`RayQuery`] for
//! all the rays of a grid; the [`RayTracer`] the renderer supplies finds
//! the hits, shades them (grouped by the shader they hit, as grids) and
//! answers for every ray at once. This crate knows nothing about how rays
//! are traced.

use crate::ShadingContext;

use sheen_math::Vec3;
use std::any::Any;

/// The kinds of rays a shader fires (raytrace.md §2.1); camera rays are
/// the REYES hider's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RayKind {
    /// `trace`, `environment("raytrace")`, narrow `gather` cones.
    Specular,
    /// `occlusion`, `indirectdiffuse`, wide `gather` cones.
    Diffuse,
    /// `transmission`, `shadow("raytrace")`, traced light shadows.
    Transmission,
}

impl RayKind {
    /// The name `rayinfo("type")` gives.
    pub fn name(self) -> &'static str {
        match self {
            RayKind::Specular => "specular",
            RayKind::Diffuse => "diffuse",
            RayKind::Transmission => "transmission",
        }
    }
}

/// One ray, in "current" space.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    /// Unit length.
    pub dir: Vec3,
    /// Hits nearer than this do not count (the bias).
    pub tmin: f32,
    /// Nor do hits beyond this ("maxdist", or the distance to a light).
    pub tmax: f32,
    /// The time in the shutter the ray sees moving geometry at.
    pub time: f32,
    /// The ray's footprint: its width at the origin, and how much the
    /// width grows per unit of distance (a ray differential, for filtering
    /// textures at the hit).
    pub width: f32,
    pub spread: f32,
}

/// How a hit is coloured (raytrace.md §2.3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum HitMode {
    /// The hit object's own attribute for this kind of ray.
    #[default]
    Default,
    /// No shader runs: Ci = Cs·Os, Oi = Os.
    Primitive,
    /// The hit object's shaders run.
    Shader,
}

/// Which sides of one-sided surfaces a ray can hit ("hitsides").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum HitSides {
    #[default]
    Both,
    Front,
    Back,
}

/// How deep in the tree of rays a shading is: 0 for the camera's grids.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RayDepth {
    pub diffuse: u32,
    pub specular: u32,
    pub transmission: u32,
    /// The most diffuse and specular bounces allowed below this shading
    /// (`Attribute "trace" "maxdiffusedepth"`, `"maxspeculardepth"`,
    /// narrowed by every object on the way).
    pub max_diffuse: u32,
    pub max_specular: u32,
}

impl Default for RayDepth {
    fn default() -> RayDepth {
        RayDepth { diffuse: 0, specular: 0, transmission: 0, max_diffuse: 1, max_specular: 2 }
    }
}

impl RayDepth {
    pub fn total(&self) -> u32 {
        self.diffuse + self.specular + self.transmission
    }

    /// Whether a ray of `kind` may be fired from here, under the frame's
    /// `Option "trace" "maxdepth"`.
    pub fn allows(&self, kind: RayKind, max_depth: u32) -> bool {
        self.total() < max_depth
            && match kind {
                RayKind::Diffuse => self.diffuse < self.max_diffuse,
                RayKind::Specular => self.specular < self.max_specular,
                RayKind::Transmission => true,
            }
    }

    /// The depth of the shading at the hits of a ray of `kind` fired from
    /// here, on an object allowing `object_max` (diffuse, specular) bounces
    /// below it (raytrace.md §2.4: a limit only ever narrows).
    pub fn below(&self, kind: RayKind, object_max: (u32, u32)) -> RayDepth {
        let mut d = RayDepth {
            max_diffuse: self.max_diffuse.min(self.diffuse.saturating_add(object_max.0)),
            max_specular: self.max_specular.min(self.specular.saturating_add(object_max.1)),
            ..*self
        };
        match kind {
            RayKind::Diffuse => d.diffuse += 1,
            RayKind::Specular => d.specular += 1,
            RayKind::Transmission => d.transmission += 1,
        }
        d
    }
}

/// What the rays of one shading came from, for `rayinfo()` and for the
/// rays fired from there.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RayContext {
    /// `None` for the camera's grids.
    pub kind: Option<RayKind>,
    pub depth: RayDepth,
    /// The "label" the ray was fired with.
    pub label: String,
    /// The shutter time the rays see (the camera's grids: shutter open).
    pub time: f32,
}

/// A value wanted from each hit: a global ("Ci", "Oi", "P", "N", "Cs",
/// "s", …) or an output parameter of the hit's surface shader, with its
/// floats per point (1 or 3).
#[derive(Clone, Debug, PartialEq)]
pub struct HitOutput {
    pub name: String,
    pub components: usize,
}

/// What a query wants to know about its rays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Want<'a> {
    /// The opacity of everything along each ray, per channel, composited
    /// front to back and stopping once opaque (transmission = 1 − it).
    Opacity,
    /// The nearest hit: its distance, and the values `outputs` from it.
    /// With `composite`, Ci and Oi are composited front to back through
    /// semi-transparent hits (raytrace.md §4.2) into the answers' `color`
    /// and `opacity`.
    Nearest { outputs: &'a [HitOutput], composite: bool },
}

/// One batch of rays from one call.
#[derive(Clone, Copy)]
pub struct RayQuery<'a> {
    pub kind: RayKind,
    pub rays: &'a [Ray],
    pub want: Want<'a>,
    pub label: &'a str,
    /// Only members of this trace group can be hit ("" for every object).
    pub subset: &'a str,
    pub hitmode: HitMode,
    pub hitsides: HitSides,
    /// Where the rays come from.
    pub from: &'a RayContext,
    /// The frame's shading environment, for shading the hits.
    pub env: &'a crate::ShadingEnv<'a>,
}

/// The tracer's answers, one entry per ray of the query (the vectors keep
/// their memory from query to query).
#[derive(Clone, Debug, Default)]
pub struct RayAnswers {
    pub hit: Vec<bool>,
    /// Distance to the nearest hit (`f32::INFINITY` for a miss).
    pub distance: Vec<f32>,
    /// Composited colour (`Want::Nearest` with `composite`).
    pub color: Vec<Vec3>,
    /// Composited or accumulated opacity.
    pub opacity: Vec<Vec3>,
    /// Per wanted output, `components × rays` planar floats.
    pub outputs: Vec<Vec<f32>>,
    /// Per wanted output and ray: the hit had it.
    pub found: Vec<Vec<bool>>,
}

impl RayAnswers {
    /// Sizes every answer for `n` rays and `outputs`, as misses.
    pub fn reset(&mut self, n: usize, outputs: &[HitOutput]) {
        self.hit.clear();
        self.hit.resize(n, false);
        self.distance.clear();
        self.distance.resize(n, f32::INFINITY);
        self.color.clear();
        self.color.resize(n, Vec3::ZERO);
        self.opacity.clear();
        self.opacity.resize(n, Vec3::ZERO);
        self.outputs.resize_with(outputs.len(), Vec::new);
        self.found.resize_with(outputs.len(), Vec::new);
        for (k, o) in outputs.iter().enumerate() {
            self.outputs[k].clear();
            self.outputs[k].resize(o.components * n, 0.0);
            self.found[k].clear();
            self.found[k].resize(n, false);
        }
    }
}

/// Traces the rays shaders ask for. Implemented by the renderer, which
/// owns the geometry; called from every shading thread at once.
pub trait RayTracer: Sync {
    /// Answers every ray of `query`. Hits that must be shaded are shaded
    /// with `nested.context` (a context one ray deeper than the caller's),
    /// and `nested.scratch` holds the tracer's own per-thread memory.
    fn trace(&self, query: &RayQuery, nested: &mut NestedShading, answers: &mut RayAnswers);

    /// A distance longer than any within the scene: how far a shadow ray
    /// toward a distant (`solar`) light goes.
    fn scene_extent(&self) -> f32;
}

/// Memory for what a ray call needs one level down: the context that
/// shades its hits, the tracer's scratch, and the call's own buffers.
#[derive(Default)]
pub struct NestedShading {
    pub context: ShadingContext,
    pub scratch: Option<Box<dyn Any + Send>>,
    pub(crate) rays: Vec<Ray>,
    pub(crate) answers: RayAnswers,
    /// For each ray, the point (and sample) it was fired for.
    pub(crate) owners: Vec<u32>,
}

/// The settings of a primitive's rays (`Attribute "trace"`), read by the
/// ray calls of its shaders.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceSettings {
    /// `"bias"`: how far from its origin a ray starts seeing hits.
    pub bias: f32,
    /// `"maxdiffusedepth"` and `"maxspeculardepth"`.
    pub max_diffuse_depth: u32,
    pub max_specular_depth: u32,
    /// `"samplemotion"`: each ray gets its own time in the shutter.
    pub sample_motion: bool,
}

impl Default for TraceSettings {
    fn default() -> TraceSettings {
        TraceSettings { bias: 0.01, max_diffuse_depth: 1, max_specular_depth: 2, sample_motion: false }
    }
}
