//! The graphics state (rib.md §2, §3, §6, §7) driven by [`Ri`] calls: the
//! scene, its blocks and the [`Ri`] implementation. The requests of each
//! family are carried out in their own module (options, attributes,
//! transforms, geometry, motion, includes, conditionals).

use crate::cond::Branch;
use crate::frame::*;
use crate::include::Program;
use crate::layers::LayerGroup;
use crate::motion::Motion;
use crate::primvars::{prim_vars, ClassCounts};
use crate::shaders::{bind, prman_background_params, LoadError, ShaderLoader};
use crate::solids::SolidBook;
use sheen_diag::{Diagnostic, Reporter, Severity, SourceMap, Span};
use sheen_math::Matrix;
use sheen_rib::{
    closest_name, BasisArg, BlobbyArgs, Decl, ErrorFilter, ErrorHandler, GenericRequest, Handle, Include,
    Loc, Make, NuPatchArgs, ParamList, Recording, Ri, SubdivisionArgs, TrimCurveArgs,
};
use sheen_rsl::ast::ShaderKind;
use std::collections::{HashMap, HashSet};
use std::sync::Arc;

/// Where finished frames go: the renderer, or a list in tests.
pub trait FrameSink {
    /// Called at each `WorldEnd` with everything the frame needs.
    fn frame(&mut self, frame: Frame);
}

impl FrameSink for Vec<Frame> {
    fn frame(&mut self, frame: Frame) {
        self.push(frame);
    }
}

/// The texture stage, as the scene hands it the `MakeTexture` family of
/// requests. Without one, each of those requests is a warning that it is
/// not supported yet.
pub trait Resources {
    /// Builds what `request` asks for; problems go to `reporter`.
    fn make(&mut self, request: &Make, params: &ParamList, at: Loc, reporter: &dyn Reporter);
}

/// The option state, saved by `FrameBegin` and frozen by `WorldBegin`.
#[derive(Clone, Debug)]
pub(crate) struct OptionState {
    pub options: Options,
    pub projection: Projection,
    pub pre_projection: Matrix,
    /// `Hider "null"`: the frame is computed but not rendered.
    pub null_hider: bool,
}

/// What `AttributeBegin` saves: the attributes, the CTM and the orientation.
#[derive(Clone, Debug)]
pub(crate) struct GraphicsState {
    /// Shared with the primitives made under it; changed copy-on-write.
    pub attributes: Arc<Attributes>,
    /// Current → camera before `WorldBegin`, current (object) → world after.
    /// Shaders made outside a world block also keep shader → camera until
    /// `WorldBegin` knows where the camera is.
    pub ctm: Matrix,
    /// A moving CTM (motion blur): its matrix at each time, the first of
    /// them equal to `ctm`; empty when the CTM does not move.
    pub ctm_keys: Vec<(f32, Matrix)>,
    /// The current orientation is opposite to the handedness of the current
    /// space. Transforms flip both together (rib.md §7.8), so only
    /// `Orientation` and `ReverseOrientation` change this.
    pub reversed: bool,
    /// `ScopedCoordinateSystem` spaces, innermost last, with the same
    /// matrices as [`Frame::coordinate_systems`].
    pub scoped_spaces: Vec<(String, Matrix)>,
    /// The layers of the current surface and displacement shaders when
    /// `ShaderLayer` made them (`None` once `Surface`/`Displacement` replaced them).
    pub surface_layers: Option<Arc<LayerGroup>>,
    pub displacement_layers: Option<Arc<LayerGroup>>,
    /// The current layered light (`None` once a `LightSource` follows).
    pub light_layers: Option<Arc<LayerGroup>>,
    /// The innermost solid (`SolidBegin` block) open, as an index into
    /// the frame's solids.
    pub solid: Option<u32>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BlockKind {
    Frame,
    World,
    Attribute,
    Transform,
    Solid,
    /// The attribute block around an object instance or a procedural's
    /// RIB: no request inside may close it.
    Barrier,
}

impl BlockKind {
    fn begin(self) -> &'static str {
        match self {
            BlockKind::Frame => "FrameBegin",
            BlockKind::World => "WorldBegin",
            BlockKind::Attribute | BlockKind::Barrier => "AttributeBegin",
            BlockKind::Transform => "TransformBegin",
            BlockKind::Solid => "SolidBegin",
        }
    }

    fn end(self) -> &'static str {
        match self {
            BlockKind::Frame => "FrameEnd",
            BlockKind::World => "WorldEnd",
            BlockKind::Attribute | BlockKind::Barrier => "AttributeEnd",
            BlockKind::Transform => "TransformEnd",
            BlockKind::Solid => "SolidEnd",
        }
    }
}

/// An open block and what its end restores.
pub(crate) struct Block {
    pub kind: BlockKind,
    pub begin: Span,
    state: GraphicsState,
    /// Frame blocks only: the options and frame number to restore.
    options: Option<(OptionState, Option<i32>)>,
}

/// The frame being built inside a world block.
pub(crate) struct World {
    pub frame: Frame,
    pub camera_to_world: Matrix,
    /// World space is left-handed (as camera space is) — the handedness
    /// every CTM is measured against.
    pub world_lh: bool,
    /// Handles of the lights made in this world block.
    pub handles: HashMap<String, u32>,
    /// Objects and inline archives defined in this world block.
    pub objects: HashMap<String, Recording>,
    pub archives: HashMap<String, Recording>,
    /// The area lights declared in this world block.
    pub area_lights: Vec<crate::area_lights::PendingAreaLight>,
    /// Beside each of the frame's solids, what is kept of it while the
    /// world is read.
    pub solids: Vec<SolidBook>,
}

/// The RenderMan Interface state machine. Feed it requests through [`Ri`]
/// (usually from `sheen_rib::Reader`), then call [`Scene::finish`]; every
/// `WorldEnd` hands a [`Frame`] to the sink. Problems go to the reporter;
/// the scene never stops on them (unless `ErrorHandler "abort"` says so).
pub struct Scene<'a> {
    pub(crate) map: &'a SourceMap,
    pub(crate) reporter: ErrorFilter<'a>,
    loader: &'a mut dyn ShaderLoader,
    sink: &'a mut dyn FrameSink,
    pub(crate) resources: Option<&'a mut dyn Resources>,
    /// `sheen check`: files that cannot be found are warnings, not errors.
    pub(crate) checking: bool,
    /// In check mode, the files the scene itself would write (displays and
    /// made textures), which later requests may read.
    pub(crate) produced: HashSet<String>,
    pub(crate) options: OptionState,
    pub(crate) frame_number: Option<i32>,
    pub(crate) state: GraphicsState,
    pub(crate) blocks: Vec<Block>,
    pub(crate) world: Option<World>,
    /// Lights and coordinate systems made outside any world block: they
    /// outlive frames, with their matrices to camera space.
    pub(crate) outer_lights: Vec<LightInstance>,
    pub(crate) outer_handles: HashMap<String, u32>,
    pub(crate) outer_spaces: Vec<(String, Matrix)>,
    /// Objects and inline archives defined outside any world block.
    pub(crate) outer_objects: HashMap<String, Recording>,
    pub(crate) outer_archives: HashMap<String, Recording>,
    /// The `ObjectBegin` handle or `ArchiveBegin` name whose block the
    /// reader is recording, with where it began.
    pub(crate) defining: Option<(String, Span)>,
    /// Handles of lights whose shader failed (reported): `Illuminate` on
    /// them says nothing more.
    pub(crate) failed_handles: HashSet<String>,
    /// In a check, why handles not declared here may be declared elsewhere
    /// (the file is a fragment, or an archive could not be found): unknown
    /// light and object handles are then warnings with this note.
    pub(crate) handles_elsewhere: Option<String>,
    pub(crate) motion: Option<Motion>,
    /// Open `IfBegin` blocks, innermost last.
    pub(crate) branches: Vec<Branch>,
    /// `Procedural "RunProgram"` helpers, kept running for later requests.
    pub(crate) programs: HashMap<String, Program>,
    /// `Procedural "DynamicLoad"` plug-ins by the name the RIB gave, loaded
    /// on first use (`None`: it failed, and that was reported).
    pub(crate) plugins: HashMap<String, Option<std::rc::Rc<crate::plugins::Plugin>>>,
    /// Messages that are given once per render (missing shaders, requests
    /// not supported yet).
    pub(crate) said: HashSet<String>,
    /// Geometry outside a world block was reported (once, until the next
    /// `WorldBegin`): a `WorldBegin` is probably missing.
    pub(crate) outside_world: bool,
    /// The outermost `ObjectInstance` being read, and the next primitive's
    /// place in it.
    pub(crate) instancing: Option<InstanceOf>,
    /// `ObjectInstance` requests so far.
    pub(crate) copies: u32,
    /// Filter functions of a C program, by the names `PixelFilter` gives
    /// them ([`Scene::define_program_filter`]).
    pub(crate) program_filters: HashMap<String, ProgramFilter>,
}

impl<'a> Scene<'a> {
    pub fn new(
        map: &'a SourceMap,
        reporter: &'a dyn Reporter,
        loader: &'a mut dyn ShaderLoader,
        sink: &'a mut dyn FrameSink,
    ) -> Scene<'a> {
        Scene {
            map,
            reporter: ErrorFilter::new(reporter, ErrorHandler::Print),
            loader,
            sink,
            resources: None,
            checking: false,
            options: OptionState {
                options: Options::default(),
                projection: Projection::Orthographic,
                pre_projection: Matrix::IDENTITY,
                null_hider: false,
            },
            frame_number: None,
            state: GraphicsState {
                attributes: Arc::new(Attributes::default()),
                ctm: Matrix::IDENTITY,
                ctm_keys: Vec::new(),
                reversed: false,
                scoped_spaces: Vec::new(),
                surface_layers: None,
                displacement_layers: None,
                light_layers: None,
                solid: None,
            },
            blocks: Vec::new(),
            world: None,
            outer_lights: Vec::new(),
            outer_handles: HashMap::new(),
            outer_spaces: Vec::new(),
            outer_objects: HashMap::new(),
            outer_archives: HashMap::new(),
            defining: None,
            failed_handles: HashSet::new(),
            handles_elsewhere: None,
            motion: None,
            branches: Vec::new(),
            programs: HashMap::new(),
            program_filters: HashMap::new(),
            plugins: HashMap::new(),
            said: HashSet::new(),
            outside_world: false,
            produced: HashSet::new(),
            instancing: None,
            copies: 0,
        }
    }

    /// `sheen check`: shaders and archives that cannot be found are
    /// warnings (a render makes them errors).
    pub fn checking(mut self) -> Scene<'a> {
        self.checking = true;
        self
    }

    /// `sheen check` of a file with no world block (a fragment read by
    /// another file): the lights and objects it names may be declared by
    /// that file, so unknown handles are warnings.
    pub fn fragment(mut self) -> Scene<'a> {
        self.handles_elsewhere =
            Some("this file has no world block: the file that reads it may declare it".to_string());
        self
    }

    /// A light or object handle that nothing declared: an error, or in a
    /// check of a fragment or after a missing archive a warning (it may be
    /// declared where the check cannot see).
    pub(crate) fn unknown_handle(&self, what: &str, handle: &str, span: Span) {
        let message = format!("there is no {what} with handle `{handle}`");
        match &self.handles_elsewhere {
            Some(why) if self.checking => self.reporter.report(
                Diagnostic::warning(format!("{message}; ignoring it")).at(span).with_note(why.clone()),
            ),
            _ => self.error(message, span),
        }
    }

    /// Hands the `MakeTexture` family of requests to `resources`.
    pub fn with_resources(mut self, resources: &'a mut dyn Resources) -> Scene<'a> {
        self.resources = Some(resources);
        self
    }

    /// Ends the stream: a world block still open is an error, and its frame
    /// is still handed on; other unclosed blocks are a warning.
    pub fn finish(&mut self) {
        self.stop_programs();
        if self.reporter.failed() {
            // `ErrorHandler "abort"`: nothing more is said or rendered.
            self.blocks.clear();
            self.world = None;
            return;
        }
        self.finish_motion_at_end();
        self.finish_branches();
        if let Some(b) = self.blocks.iter().find(|b| b.kind == BlockKind::World) {
            for solid in self.blocks.iter().filter(|b| b.kind == BlockKind::Solid) {
                self.reporter.report(
                    Diagnostic::warning(
                        "this `SolidBegin` is never closed by a `SolidEnd`: the solid ends with the file",
                    )
                    .at(solid.begin),
                );
            }
            self.reporter.report(
                Diagnostic::error(
                    "this world block is not closed: `WorldEnd` is missing at the end of the file",
                )
                .at_labelled(b.begin, "opened here")
                .with_note("the frame is rendered with what was read"),
            );
        } else if let Some(b) = self.blocks.first() {
            self.reporter.report(
                Diagnostic::warning(format!(
                    "this `{}` is never closed by a `{}`",
                    b.kind.begin(),
                    b.kind.end()
                ))
                .at(b.begin),
            );
        }
        while let Some(b) = self.blocks.pop() {
            self.restore(b);
        }
    }

    pub(crate) fn error(&self, message: impl Into<String>, span: Span) {
        self.reporter.report(Diagnostic::error(message).at(span));
    }

    pub(crate) fn warn(&self, message: impl Into<String>, span: Span) {
        self.reporter.report(Diagnostic::warning(message).at(span));
    }

    /// How a file (shader, archive, texture) that cannot be found is
    /// reported: a warning in `sheen check`, an error in a render.
    pub(crate) fn missing(&self) -> Severity {
        if self.checking {
            Severity::Warning
        } else {
            Severity::Error
        }
    }

    /// A warning given once per render under `key`, with a note saying so.
    pub(crate) fn warn_once(&mut self, key: String, message: String, span: Span, note: String) {
        if self.said.insert(key) {
            self.reporter.report(Diagnostic::warning(message).at(span).with_note(note));
        }
    }

    /// `request` is not supported yet: one warning per request name.
    pub(crate) fn unsupported(&mut self, request: &str, span: Span) {
        self.warn_once(
            format!("unsupported {request}"),
            format!("`{request}` is not supported yet; ignoring it"),
            span,
            format!("later `{request}` requests are ignored without a warning"),
        );
    }

    /// Names a C program's filter function for `PixelFilter` requests
    /// (the C library sends `RiPixelFilter(myfilter, …)` as `PixelFilter
    /// "<name>" …`).
    pub fn define_program_filter(&mut self, name: &str, f: ProgramFilter) {
        self.program_filters.insert(name.to_string(), f);
    }

    pub(crate) fn attrs(&mut self) -> &mut Attributes {
        Arc::make_mut(&mut self.state.attributes)
    }

    /// Options may only change outside a world block (rib.md §2).
    pub(crate) fn option_allowed(&self, request: &str, at: Loc) -> bool {
        let Some(b) = self.blocks.iter().find(|b| b.kind == BlockKind::World) else {
            return true;
        };
        self.reporter.report(
            Diagnostic::error(format!(
                "`{request}` is an option and cannot change inside a world block; ignoring it"
            ))
            .at(at.request)
            .with_secondary(b.begin, "the world block begins here"),
        );
        false
    }

    /// Geometry is only legal inside a world block.
    /// Reported once until the next world block: one lost `WorldBegin` is
    /// one error, not one for every primitive and its `WorldEnd`.
    pub(crate) fn world_for(&mut self, request: &str, at: Loc) -> bool {
        if self.world.is_none() && !self.outside_world {
            self.outside_world = true;
            self.reporter.report(
                Diagnostic::error(format!("`{request}` outside a world block is ignored"))
                    .at(at.request)
                    .with_note(
                    "is a `WorldBegin` missing? Geometry up to the next one is ignored without more messages",
                ),
            );
        }
        self.world.is_some()
    }

    /// Whether the current space is left-handed (object → camera has a
    /// positive determinant, camera space being left-handed).
    pub(crate) fn space_is_left_handed(&self) -> bool {
        let base_lh = self.world.as_ref().is_none_or(|w| w.world_lh);
        (self.state.ctm.determinant() > 0.0) == base_lh
    }

    pub(crate) fn begin(&mut self, kind: BlockKind, at: Span) {
        let options = (kind == BlockKind::Frame).then(|| (self.options.clone(), self.frame_number));
        self.blocks.push(Block { kind, begin: at, state: self.state.clone(), options });
    }

    /// Closes the innermost open block of `kind`, and any inside it left
    /// open (one error for them). A barrier is never closed this way.
    pub(crate) fn end(&mut self, kind: BlockKind, at: Loc) {
        let found = self
            .blocks
            .iter()
            .rev()
            .take_while(|b| b.kind != BlockKind::Barrier)
            .position(|b| b.kind == kind);
        let Some(from_top) = found else {
            // The `WorldBegin` was already missed by the geometry before.
            if kind == BlockKind::World && std::mem::take(&mut self.outside_world) {
                return;
            }
            self.error(
                format!("`{}` without a matching `{}`; ignoring it", kind.end(), kind.begin()),
                at.request,
            );
            return;
        };
        let pos = self.blocks.len() - 1 - from_top;
        if let Some(inner) = self.blocks.get(pos + 1) {
            self.reporter.report(
                Diagnostic::error(format!(
                    "`{}` while the `{}` inside it is still open; closing both",
                    kind.end(),
                    inner.kind.begin()
                ))
                .at(at.request)
                .with_secondary(inner.begin, "not closed"),
            );
        }
        while self.blocks.len() > pos {
            let Some(b) = self.blocks.pop() else { break };
            self.restore(b);
        }
    }

    /// Closes the innermost barrier and the blocks left open inside it
    /// (reported: `what` names what the barrier held).
    pub(crate) fn end_barrier(&mut self, what: &str) {
        let Some(pos) = self.blocks.iter().rposition(|b| b.kind == BlockKind::Barrier) else { return };
        if let Some(inner) = self.blocks.get(pos + 1) {
            self.reporter.report(
                Diagnostic::error(format!(
                    "this `{}` in {what} is never closed by a `{}`",
                    inner.kind.begin(),
                    inner.kind.end()
                ))
                .at(inner.begin),
            );
        }
        while self.blocks.len() > pos {
            let Some(b) = self.blocks.pop() else { break };
            self.restore(b);
        }
    }

    fn restore(&mut self, b: Block) {
        match b.kind {
            BlockKind::Transform => {
                self.state.ctm = b.state.ctm;
                self.state.ctm_keys = b.state.ctm_keys;
            }
            BlockKind::Solid => {
                let closed = self.state.solid.filter(|&s| Some(s) != b.state.solid);
                if let Some(solid) = closed {
                    self.solid_closed(solid);
                }
                self.leave_area_light(b.state.attributes.area_light);
                self.state = b.state;
            }
            BlockKind::Attribute | BlockKind::Barrier => {
                self.leave_area_light(b.state.attributes.area_light);
                self.state = b.state;
            }
            BlockKind::World => {
                self.leave_area_light(None);
                if let Some(world) = self.world.take() {
                    if !self.options.null_hider {
                        self.sink.frame(world.frame);
                    }
                }
                self.state = b.state;
            }
            BlockKind::Frame => {
                self.state = b.state;
                if let Some((options, number)) = b.options {
                    self.options = options;
                    self.frame_number = number;
                }
            }
        }
    }

    /// Finds, compiles and binds a shader for `request`; `None` means no
    /// shader (asked for with "" or "null", or reported as unusable).
    pub(crate) fn shader(
        &mut self,
        request: &str,
        kind: ShaderKind,
        name: &str,
        params: &ParamList,
        at: Loc,
    ) -> Option<Arc<ShaderInstance>> {
        if name.is_empty() || name == "null" {
            return None;
        }
        let search_path = self.options.options.search_paths.get("shader").to_string();
        let fallback = match kind {
            _ if request == "ShaderLayer" => "the layer is left out",
            _ if request == "Shader" => "the co-shader is left out",
            ShaderKind::Surface => "the object gets the default surface",
            ShaderKind::Light => "the light is left out",
            _ => "the object gets none",
        };
        let program = match self.loader.load(name, &search_path, self.map, &self.reporter) {
            Ok(p) => p,
            Err(LoadError::NotFound { searched, available }) => {
                if self.said.insert(format!("missing shader {name}")) {
                    let mut d = Diagnostic::new(
                        self.missing(),
                        format!(
                            "no shader called `{name}` on the shader search path (searched: {}); {fallback}",
                            searched
                                .iter()
                                .map(|d| match d.as_str() {
                                    "@" => "@ (built in)",
                                    "." => ". (the current directory)",
                                    d => d,
                                })
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    )
                    .at(at.arg(0));
                    if let Some(s) = closest_name(name, available.iter().map(String::as_str)) {
                        d = d.with_note(format!("did you mean `{s}`?"));
                    }
                    self.reporter.report(d);
                }
                return None;
            }
            Err(LoadError::Failed { path }) => {
                if self.said.insert(format!("broken shader {path}")) {
                    self.error(format!("shader `{name}` from `{path}` has errors; {fallback}"), at.arg(0));
                }
                return None;
            }
        };
        if program.kind != kind && request != "Shader" {
            self.error(
                format!(
                    "`{name}` is a {} shader, but `{request}` needs a {} shader; {fallback}",
                    program.kind.name(),
                    kind.name()
                ),
                at.arg(0),
            );
            return None;
        }
        let renamed = prman_background_params(&program, params);
        let params = renamed.as_ref().unwrap_or(params);
        let overrides = bind(&program, params, &self.reporter);
        if self.checking {
            self.check_texture_params(&program, params);
        }
        Some(Arc::new(ShaderInstance {
            program,
            overrides,
            shader_to_world: self.state.ctm,
            source: Some(at.request),
        }))
    }

    /// The primitive variables of `params`, checked against `counts`;
    /// `None` if a position was wrong (reported), which drops the primitive.
    pub(crate) fn vars(&self, request: &str, params: &ParamList, counts: ClassCounts) -> Option<PrimVars> {
        let a = &self.state.attributes;
        let shaders: Vec<&Arc<ShaderInstance>> = a.surface.iter().chain(&a.displacement).collect();
        prim_vars(request, params.iter(), counts, &shaders, &self.reporter)
    }
}

impl Ri for Scene<'_> {
    fn version(&mut self, _: f32, _: Loc) {}

    fn declare(&mut self, _: &str, _: &Decl, _: Loc) {}

    fn frame_begin(&mut self, number: i32, at: Loc) {
        if self.refused_in_motion("FrameBegin", at) {
            return;
        }
        if let Some(b) = self.blocks.iter().find(|b| matches!(b.kind, BlockKind::Frame | BlockKind::World)) {
            self.reporter.report(
                Diagnostic::error(format!(
                    "`FrameBegin` inside a {}; ignoring it",
                    if b.kind == BlockKind::World { "world block" } else { "frame" }
                ))
                .at(at.request)
                .with_secondary(b.begin, "this block is still open"),
            );
            return;
        }
        self.begin(BlockKind::Frame, at.request);
        self.frame_number = Some(number);
    }

    fn frame_end(&mut self, at: Loc) {
        self.close_motion_before("FrameEnd", at);
        self.end(BlockKind::Frame, at);
    }

    fn world_begin(&mut self, at: Loc) {
        if !self.refused_in_motion("WorldBegin", at) {
            self.begin_world(at);
        }
    }

    fn world_end(&mut self, at: Loc) {
        self.close_motion_before("WorldEnd", at);
        self.end(BlockKind::World, at);
    }

    fn attribute_begin(&mut self, at: Loc) {
        if !self.refused_in_motion("AttributeBegin", at) {
            self.begin(BlockKind::Attribute, at.request);
        }
    }

    fn attribute_end(&mut self, at: Loc) {
        self.close_motion_before("AttributeEnd", at);
        self.end(BlockKind::Attribute, at);
    }

    fn transform_begin(&mut self, at: Loc) {
        if !self.refused_in_motion("TransformBegin", at) {
            self.begin(BlockKind::Transform, at.request);
        }
    }

    fn transform_end(&mut self, at: Loc) {
        self.close_motion_before("TransformEnd", at);
        self.end(BlockKind::Transform, at);
    }

    fn solid_begin(&mut self, operation: &str, at: Loc) {
        if !self.refused_in_motion("SolidBegin", at) {
            self.begin_solid(operation, at);
        }
    }

    fn solid_end(&mut self, at: Loc) {
        if !self.refused_in_motion("SolidEnd", at) {
            self.end(BlockKind::Solid, at);
        }
    }

    fn object_begin(&mut self, handle: Handle, at: Loc) -> bool {
        self.begin_definition("ObjectBegin", handle.to_string(), at)
    }

    fn object_end(&mut self, body: Option<Recording>, at: Loc) {
        self.end_definition("ObjectEnd", "ObjectBegin", body, at, true);
    }

    fn object_instance(&mut self, handle: Handle, at: Loc, include: &mut dyn Include) {
        self.instance(&handle.to_string(), at, include);
    }

    fn motion_begin(&mut self, times: &[f32], at: Loc) {
        self.begin_motion(times, at);
    }

    fn motion_end(&mut self, at: Loc) {
        self.end_motion(at);
    }

    fn archive_begin(&mut self, name: &str, _: &ParamList, at: Loc) -> bool {
        self.begin_definition("ArchiveBegin", name.to_string(), at)
    }

    fn archive_end(&mut self, body: Option<Recording>, at: Loc) {
        self.end_definition("ArchiveEnd", "ArchiveBegin", body, at, false);
    }

    fn read_archive(&mut self, name: &str, _: &ParamList, at: Loc, include: &mut dyn Include) {
        if !self.refused_in_motion("ReadArchive", at) {
            self.read_archive_named(name, at, include);
        }
    }

    fn if_begin(&mut self, condition: &str, at: Loc) -> bool {
        self.begin_branch(condition, at)
    }

    fn else_if(&mut self, condition: &str, at: Loc) -> bool {
        self.else_branch(Some(condition), at)
    }

    fn else_begin(&mut self, at: Loc) -> bool {
        self.else_branch(None, at)
    }

    fn if_end(&mut self, at: Loc) -> bool {
        self.end_branch(at)
    }

    fn error_handler(&mut self, handler: ErrorHandler, _: Loc) {
        self.reporter.set(handler);
    }

    fn aborted(&self) -> bool {
        self.reporter.failed()
    }

    fn option(&mut self, name: &str, params: &ParamList, at: Loc) {
        if self.option_allowed("Option", at) && !self.refused_in_motion("Option", at) {
            self.set_option(name, params);
        }
    }

    fn format(&mut self, xres: i32, yres: i32, pixel_aspect: f32, at: Loc) {
        self.set_format(xres, yres, pixel_aspect, at);
    }

    fn frame_aspect_ratio(&mut self, aspect: f32, at: Loc) {
        self.set_frame_aspect_ratio(aspect, at);
    }

    fn screen_window(&mut self, w: [f32; 4], at: Loc) {
        self.set_screen_window(w, at);
    }

    fn crop_window(&mut self, w: [f32; 4], at: Loc) {
        self.set_crop_window(w, at);
    }

    fn projection(&mut self, name: &str, params: &ParamList, at: Loc) {
        self.set_projection(name, params, at);
    }

    fn clipping(&mut self, near: f32, far: f32, at: Loc) {
        self.set_clipping(near, far, at);
    }

    fn clipping_plane(&mut self, plane: [f32; 6], at: Loc) {
        self.add_clipping_plane(plane, at);
    }

    fn depth_of_field(&mut self, dof: Option<[f32; 3]>, at: Loc) {
        self.set_depth_of_field(dof, at);
    }

    fn shutter(&mut self, open: f32, close: f32, at: Loc) {
        self.set_shutter(open, close, at);
    }

    /// An adaptive-sampling hint: Sheen samples every pixel alike.
    fn pixel_variance(&mut self, _: f32, at: Loc) {
        self.option_allowed("PixelVariance", at);
    }

    fn pixel_samples(&mut self, x: f32, y: f32, at: Loc) {
        self.set_pixel_samples(x, y, at);
    }

    fn pixel_filter(&mut self, name: &str, xwidth: f32, ywidth: f32, at: Loc) {
        self.set_pixel_filter(name, xwidth, ywidth, at);
    }

    fn exposure(&mut self, gain: f32, gamma: f32, at: Loc) {
        self.set_exposure(gain, gamma, at);
    }

    fn imager(&mut self, name: &str, params: &ParamList, at: Loc) {
        if self.refused_in_motion("Imager", at) {
            return;
        }
        // An option, so it belongs before `WorldBegin`; but scenes written
        // for Aqsis (its own examples among them) set it inside the world,
        // where Aqsis applies it to the frame. So does Sheen, with a
        // warning.
        if let Some(b) = self.blocks.iter().find(|b| b.kind == BlockKind::World) {
            let begin = b.begin;
            self.reporter.report(
                Diagnostic::warning(
                    "`Imager` is an option and belongs before `WorldBegin`; it applies to this frame all the same",
                )
                .at(at.request)
                .with_secondary(begin, "the world block begins here"),
            );
            let imager = self.shader("Imager", ShaderKind::Imager, name, params, at);
            if let Some(w) = &mut self.world {
                w.frame.options.imager = imager;
            }
            return;
        }
        self.options.options.imager = self.shader("Imager", ShaderKind::Imager, name, params, at);
    }

    fn quantize(&mut self, kind: &str, one: i32, min: i32, max: i32, dither: f32, at: Loc) {
        self.set_quantize(kind, [one, min, max], dither, at);
    }

    fn display(&mut self, name: &str, driver: &str, mode: &str, params: &ParamList, at: Loc) {
        self.add_display(name, driver, mode, params, at);
    }

    fn hider(&mut self, name: &str, params: &ParamList, at: Loc) {
        self.set_hider(name, params, at);
    }

    fn color_samples(&mut self, n_to_rgb: &[f32], rgb_to_n: &[f32], at: Loc) {
        self.set_color_samples(n_to_rgb, rgb_to_n, at);
    }

    fn relative_detail(&mut self, detail: f32, at: Loc) {
        self.set_relative_detail(detail, at);
    }

    fn attribute(&mut self, name: &str, params: &ParamList, at: Loc) {
        if self.attribute_sample("Attribute", at) {
            self.set_attribute(name, params);
        }
    }

    fn color(&mut self, c: &[f32], at: Loc) {
        if self.attribute_sample("Color", at) {
            if let Some(c) = self.color_value("Color", c, at) {
                self.attrs().color = c;
            }
        }
    }

    fn opacity(&mut self, c: &[f32], at: Loc) {
        if self.attribute_sample("Opacity", at) {
            if let Some(c) = self.color_value("Opacity", c, at) {
                self.attrs().opacity = c;
            }
        }
    }

    fn texture_coordinates(&mut self, st: [f32; 8], at: Loc) {
        if self.attribute_sample("TextureCoordinates", at) {
            self.attrs().texture_coordinates = st;
        }
    }

    fn surface(&mut self, name: &str, params: &ParamList, at: Loc) {
        if self.attribute_sample("Surface", at) {
            let s = self.shader("Surface", ShaderKind::Surface, name, params, at);
            self.attrs().surface = s;
            self.state.surface_layers = None;
        }
    }

    fn displacement(&mut self, name: &str, params: &ParamList, at: Loc) {
        if self.attribute_sample("Displacement", at) {
            let s = self.shader("Displacement", ShaderKind::Displacement, name, params, at);
            self.attrs().displacement = s;
            self.state.displacement_layers = None;
        }
    }

    fn atmosphere(&mut self, name: &str, params: &ParamList, at: Loc) {
        if self.attribute_sample("Atmosphere", at) {
            let s = self.shader("Atmosphere", ShaderKind::Volume, name, params, at);
            self.attrs().atmosphere = s;
        }
    }

    fn interior(&mut self, name: &str, params: &ParamList, at: Loc) {
        if self.attribute_sample("Interior", at) {
            let s = self.shader("Interior", ShaderKind::Volume, name, params, at);
            self.attrs().interior = s;
        }
    }

    fn exterior(&mut self, name: &str, params: &ParamList, at: Loc) {
        if self.attribute_sample("Exterior", at) {
            let s = self.shader("Exterior", ShaderKind::Volume, name, params, at);
            self.attrs().exterior = s;
        }
    }

    fn light_source(&mut self, name: &str, handle: Handle, params: &ParamList, at: Loc) {
        if self.attribute_sample("LightSource", at) {
            self.add_light("LightSource", name, handle, params, at);
            self.state.light_layers = None;
        }
    }

    /// A light whose geometry is the primitives after it in its attribute
    /// block (`area_lights.rs`).
    fn area_light_source(&mut self, name: &str, handle: Handle, params: &ParamList, at: Loc) {
        if self.attribute_sample("AreaLightSource", at) {
            self.add_area_light(name, handle, params, at);
            self.state.light_layers = None;
        }
    }

    fn illuminate(&mut self, handle: Handle, on: bool, at: Loc) {
        if self.attribute_sample("Illuminate", at) {
            self.switch_light(handle, on, at);
        }
    }

    fn shading_rate(&mut self, rate: f32, at: Loc) {
        if !self.attribute_sample("ShadingRate", at) {
            return;
        }
        if rate > 0.0 && rate < MIN_SHADING_RATE {
            self.warn(
                format!("ShadingRate {rate} is finer than {MIN_SHADING_RATE}; using {MIN_SHADING_RATE}"),
                at.arg(0),
            );
            self.attrs().shading_rate = MIN_SHADING_RATE;
        } else if rate > 0.0 {
            self.attrs().shading_rate = rate;
        } else {
            self.error(format!("`ShadingRate` must be positive, not {rate}"), at.arg(0));
        }
    }

    fn shading_interpolation(&mut self, kind: &str, at: Loc) {
        if self.attribute_sample("ShadingInterpolation", at) {
            self.set_shading_interpolation(kind, at);
        }
    }

    fn matte(&mut self, on: bool, at: Loc) {
        if self.attribute_sample("Matte", at) {
            self.attrs().matte = on;
        }
    }

    fn bound(&mut self, bound: [f32; 6], at: Loc) {
        if self.attribute_sample("Bound", at) && self.box_value("Bound", bound, at) {
            self.attrs().bound = Some(bound);
        }
    }

    fn detail(&mut self, bound: [f32; 6], at: Loc) {
        if self.attribute_sample("Detail", at) && self.box_value("Detail", bound, at) {
            let ctm = self.state.ctm;
            let a = self.attrs();
            a.detail = Some(bound);
            a.detail_to_world = ctm;
        }
    }

    fn detail_range(&mut self, range: [f32; 4], at: Loc) {
        if self.attribute_sample("DetailRange", at) {
            self.set_detail_range(range, at);
        }
    }

    fn geometric_approximation(&mut self, kind: &str, value: f32, at: Loc) {
        if self.attribute_sample("GeometricApproximation", at) {
            self.set_geometric_approximation(kind, value, at);
        }
    }

    fn sides(&mut self, sides: i32, at: Loc) {
        if !self.attribute_sample("Sides", at) {
            return;
        }
        if sides == 1 || sides == 2 {
            self.attrs().sides = sides as u32;
        } else {
            self.error(format!("`Sides` must be 1 or 2, not {sides}"), at.arg(0));
        }
    }

    fn orientation(&mut self, which: &str, at: Loc) {
        if self.attribute_sample("Orientation", at) {
            self.set_orientation(which, at);
        }
    }

    fn reverse_orientation(&mut self, at: Loc) {
        if self.attribute_sample("ReverseOrientation", at) {
            self.state.reversed = !self.state.reversed;
        }
    }

    fn basis(&mut self, u: BasisArg, ustep: i32, v: BasisArg, vstep: i32, at: Loc) {
        if self.attribute_sample("Basis", at) {
            self.set_basis(u, ustep, v, vstep, at);
        }
    }

    fn trim_curve(&mut self, curves: &TrimCurveArgs, at: Loc) {
        if self.attribute_sample("TrimCurve", at) {
            self.set_trim_curve(curves, at);
        }
    }

    fn identity(&mut self, at: Loc) {
        if !self.refused_in_motion("Identity", at) {
            self.set_ctm(Matrix::IDENTITY, "Identity", at);
        }
    }

    fn transform(&mut self, m: &[f32; 16], at: Loc) {
        self.transform_to(m, at);
    }

    fn concat_transform(&mut self, m: &[f32; 16], at: Loc) {
        self.moving_concat(Matrix::from_row_major(m), "ConcatTransform", at);
    }

    fn perspective(&mut self, fov: f32, at: Loc) {
        self.concat_perspective(fov, at);
    }

    fn translate(&mut self, d: [f32; 3], at: Loc) {
        self.moving_concat(Matrix::translate(sheen_math::Vec3::from_array(d)), "Translate", at);
    }

    fn rotate(&mut self, angle: f32, axis: [f32; 3], at: Loc) {
        self.concat_rotate(angle, axis, at);
    }

    fn scale(&mut self, s: [f32; 3], at: Loc) {
        self.moving_concat(Matrix::scale(sheen_math::Vec3::from_array(s)), "Scale", at);
    }

    fn skew(&mut self, angle: f32, d1: [f32; 3], d2: [f32; 3], at: Loc) {
        self.concat_skew(angle, d1, d2, at);
    }

    fn coordinate_system(&mut self, name: &str, at: Loc) {
        if !self.refused_in_motion("CoordinateSystem", at) {
            self.define_space(name, false);
        }
    }

    fn scoped_coordinate_system(&mut self, name: &str, at: Loc) {
        if !self.refused_in_motion("ScopedCoordinateSystem", at) {
            self.define_space(name, true);
        }
    }

    fn coord_sys_transform(&mut self, name: &str, at: Loc) {
        if !self.refused_in_motion("CoordSysTransform", at) {
            self.place_in_space(name, at);
        }
    }

    fn polygon(&mut self, params: &ParamList, at: Loc) {
        self.make_polygon(params, at);
    }

    fn general_polygon(&mut self, nvertices: &[i32], params: &ParamList, at: Loc) {
        self.make_general_polygon(nvertices, params, at);
    }

    fn points_polygons(&mut self, nvertices: &[i32], vertices: &[i32], params: &ParamList, at: Loc) {
        self.make_points_polygons(nvertices, vertices, params, at);
    }

    fn points_general_polygons(
        &mut self,
        nloops: &[i32],
        nvertices: &[i32],
        vertices: &[i32],
        params: &ParamList,
        at: Loc,
    ) {
        self.make_points_general_polygons(nloops, nvertices, vertices, params, at);
    }

    fn patch(&mut self, kind: &str, params: &ParamList, at: Loc) {
        self.make_patch(kind, params, at);
    }

    fn patch_mesh(
        &mut self,
        kind: &str,
        nu: i32,
        uwrap: &str,
        nv: i32,
        vwrap: &str,
        params: &ParamList,
        at: Loc,
    ) {
        self.make_patch_mesh(kind, (nu, uwrap), (nv, vwrap), params, at);
    }

    fn nu_patch(&mut self, patch: &NuPatchArgs, params: &ParamList, at: Loc) {
        self.make_nu_patch(patch, params, at);
    }

    fn subdivision_mesh(&mut self, mesh: &SubdivisionArgs, params: &ParamList, at: Loc) {
        self.make_subdivision_mesh(mesh, params, at);
    }

    fn sphere(&mut self, radius: f32, zmin: f32, zmax: f32, thetamax: f32, params: &ParamList, at: Loc) {
        self.make_quadric("Sphere", params, at, |vars| Geometry::Sphere {
            radius,
            zmin,
            zmax,
            thetamax,
            vars,
        });
    }

    fn cone(&mut self, height: f32, radius: f32, thetamax: f32, params: &ParamList, at: Loc) {
        self.make_quadric("Cone", params, at, |vars| Geometry::Cone { height, radius, thetamax, vars });
    }

    fn cylinder(&mut self, radius: f32, zmin: f32, zmax: f32, thetamax: f32, params: &ParamList, at: Loc) {
        self.make_quadric("Cylinder", params, at, |vars| Geometry::Cylinder {
            radius,
            zmin,
            zmax,
            thetamax,
            vars,
        });
    }

    fn hyperboloid(
        &mut self,
        point1: [f32; 3],
        point2: [f32; 3],
        thetamax: f32,
        params: &ParamList,
        at: Loc,
    ) {
        self.make_quadric("Hyperboloid", params, at, |vars| Geometry::Hyperboloid {
            point1,
            point2,
            thetamax,
            vars,
        });
    }

    fn paraboloid(&mut self, rmax: f32, zmin: f32, zmax: f32, thetamax: f32, params: &ParamList, at: Loc) {
        self.make_quadric("Paraboloid", params, at, |vars| Geometry::Paraboloid {
            rmax,
            zmin,
            zmax,
            thetamax,
            vars,
        });
    }

    fn disk(&mut self, height: f32, radius: f32, thetamax: f32, params: &ParamList, at: Loc) {
        self.make_quadric("Disk", params, at, |vars| Geometry::Disk { height, radius, thetamax, vars });
    }

    fn torus(&mut self, t: [f32; 5], params: &ParamList, at: Loc) {
        let [major_radius, minor_radius, phimin, phimax, thetamax] = t;
        self.make_quadric("Torus", params, at, |vars| Geometry::Torus {
            major_radius,
            minor_radius,
            phimin,
            phimax,
            thetamax,
            vars,
        });
    }

    fn points(&mut self, params: &ParamList, at: Loc) {
        self.make_points(params, at);
    }

    fn curves(&mut self, kind: &str, nvertices: &[i32], wrap: &str, params: &ParamList, at: Loc) {
        self.make_curves(kind, nvertices, wrap, params, at);
    }

    fn blobby(&mut self, blobby: &BlobbyArgs, params: &ParamList, at: Loc) {
        self.make_blobby(blobby, params, at);
    }

    fn procedural(
        &mut self,
        kind: &str,
        args: &[String],
        bound: [f32; 6],
        at: Loc,
        include: &mut dyn Include,
    ) {
        if !self.refused_in_motion("Procedural", at) && self.world_for("Procedural", at) {
            self.run_procedural(kind, args, bound, at, include);
        }
    }

    fn geometry(&mut self, kind: &str, _: &ParamList, at: Loc) {
        if kind == "teapot" {
            self.make_teapot(at);
        } else if self.world_for("Geometry", at) {
            self.warn_once(
                format!("geometry {kind}"),
                format!("`Geometry \"{kind}\"` is not supported; ignoring it"),
                at.arg(0),
                format!("later `Geometry \"{kind}\"` requests are ignored without a warning"),
            );
        }
    }

    fn make(&mut self, request: &Make, params: &ParamList, at: Loc) {
        let name = request.request_name();
        if !self.option_allowed(name, at) || self.refused_in_motion(name, at) {
            return;
        }
        match self.resources.as_deref_mut() {
            Some(r) => r.make(request, params, at, &self.reporter),
            // `sheen check` makes nothing, but says which pictures are missing.
            None if self.checking => {
                self.check_pictures(request, at);
                self.produced.insert(crate::include::made_file(request).to_string());
            }
            None => self.unsupported(name, at.request),
        }
    }

    fn other(&mut self, r: &GenericRequest) {
        // RI 3.2's transformation shaders: not in Sheen's shading language
        // (nor in PRMan's or Aqsis's of today); said once, the request ignored.
        if r.name == "Deformation" {
            return self.warn_once(
                "unsupported Deformation".to_string(),
                "`Deformation` is ignored: Sheen has no transformation (deformation) shaders; deform the geometry itself, or displace it with a `Displacement` shader".to_string(),
                r.loc.request,
                "later `Deformation` requests are ignored without a warning".to_string(),
            );
        }
        // Unknown requests were warned about by the reader.
        if r.known && r.name == "Shader" {
            self.shader_request(r);
        } else if r.known && !self.layer_request(r) {
            self.unsupported(r.name, r.loc.request);
        }
        // PRMan 19's `Light "shader" "handle"` declares a light as
        // `LightSource` does; it is left out, so `Illuminate` of its handle
        // is as quiet as for a light whose shader was not found.
        if r.name == "Light" {
            let handle = match r.args.get(1) {
                Some(sheen_rib::Arg::Str(h)) => Some(h.clone()),
                Some(sheen_rib::Arg::Int(h)) => Some(h.to_string()),
                _ => None,
            };
            self.failed_handles.extend(handle);
        }
    }
}
