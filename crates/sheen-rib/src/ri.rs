//! The `Ri` trait: one method per RenderMan Interface request, called by the
//! reader in stream order with the request's source location.
//!
//! Arguments arrive checked against the request's shape (counts and types of
//! the positional arguments); what they mean — defaults, ranges, block
//! validity — is the implementor's business. Requests without a method of
//! their own (renderer-specific ones, and unknown requests, already warned
//! about) go to [`Ri::other`].
//!
//! A few requests steer the stream itself, and their methods say how:
//! `IfBegin` and its kin return whether the requests after them are
//! executed; `ObjectBegin` and `ArchiveBegin` return whether the reader
//! should record the block's requests (handed over at the block's end as a
//! [`Recording`]) instead of passing them on; and `ReadArchive`,
//! `ObjectInstance` and `Procedural` receive an [`Include`] through which
//! the implementor has more RIB read at that point. A consumer that only
//! passes requests on (the RIB writer) says no to all of it, and sees the
//! stream exactly as written.

use crate::decl::Decl;
use crate::params::{ParamList, Values};
use crate::reader::Recorded;
use sheen_diag::Span;
use std::fmt;
use std::path::Path;
use std::sync::Arc;

/// Where a request and each of its positional arguments were written.
#[derive(Clone, Copy, Debug)]
pub struct Loc<'a> {
    /// The request keyword.
    pub request: Span,
    /// One span per positional argument, in order.
    pub args: &'a [Span],
}

impl Loc<'_> {
    /// The span of positional argument `i` (the request's, if there is none).
    pub fn arg(&self, i: usize) -> Span {
        self.args.get(i).copied().unwrap_or(self.request)
    }
}

/// A light or object handle: RIB writes a sequence number or (PRMan 3.2+,
/// Aqsis) a string.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Handle<'a> {
    Number(i32),
    Name(&'a str),
}

impl fmt::Display for Handle<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Handle::Number(n) => write!(f, "{n}"),
            Handle::Name(s) => f.write_str(s),
        }
    }
}

/// One positional argument of a request given to [`Ri::other`].
#[derive(Clone, Debug, PartialEq)]
pub enum Arg {
    Int(i32),
    Float(f32),
    Str(String),
    Array(Values),
}

/// A cubic basis as `Basis` names it: a standard name or 16 numbers
/// (row-major, row 0 multiplies t³).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BasisArg<'a> {
    Name(&'a str),
    Matrix(&'a [f32; 16]),
}

/// `ErrorHandler`: what happens to problems from here on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorHandler {
    /// Report every problem (the default).
    Print,
    /// Report the first error, then read no further.
    Abort,
    /// Report errors but not warnings.
    Ignore,
    /// Report each distinct problem once (PRMan's "printonce"): a message
    /// already reported is not repeated.
    PrintOnce,
}

impl ErrorHandler {
    pub fn name(self) -> &'static str {
        match self {
            ErrorHandler::Print => "print",
            ErrorHandler::Abort => "abort",
            ErrorHandler::Ignore => "ignore",
            ErrorHandler::PrintOnce => "printonce",
        }
    }
}

/// `NuPatch nu uorder [uknot] umin umax nv vorder [vknot] vmin vmax`.
#[derive(Clone, Copy, Debug)]
pub struct NuPatchArgs<'a> {
    pub nu: i32,
    pub uorder: i32,
    pub uknot: &'a [f32],
    pub umin: f32,
    pub umax: f32,
    pub nv: i32,
    pub vorder: i32,
    pub vknot: &'a [f32],
    pub vmin: f32,
    pub vmax: f32,
}

/// `SubdivisionMesh scheme [nvertices] [vertices] [tags] [nargs] [intargs]
/// [floatargs]`.
#[derive(Clone, Copy, Debug)]
pub struct SubdivisionArgs<'a> {
    pub scheme: &'a str,
    pub nvertices: &'a [i32],
    pub vertices: &'a [i32],
    pub tags: &'a [String],
    /// Two numbers per tag: its count of integers, then of floats.
    pub nargs: &'a [i32],
    pub intargs: &'a [i32],
    pub floatargs: &'a [f32],
}

/// `TrimCurve [ncurves] [order] [knot] [min] [max] [n] [u] [v] [w]`.
#[derive(Clone, Copy, Debug)]
pub struct TrimCurveArgs<'a> {
    /// Curves per loop.
    pub ncurves: &'a [i32],
    pub order: &'a [i32],
    pub knot: &'a [f32],
    pub min: &'a [f32],
    pub max: &'a [f32],
    /// Control points per curve.
    pub n: &'a [i32],
    pub u: &'a [f32],
    pub v: &'a [f32],
    pub w: &'a [f32],
}

/// `Blobby nleaf [code] [floats] [strings]`.
#[derive(Clone, Copy, Debug)]
pub struct BlobbyArgs<'a> {
    pub nleaf: i32,
    pub code: &'a [i32],
    pub floats: &'a [f32],
    pub strings: &'a [String],
}

/// The texture-making requests (rib.md §11.2) with their positional
/// arguments; the parameter list comes separately.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Make<'a> {
    /// `MakeTexture` (and the obsolete `MakeBump`, with `bump` set).
    Texture {
        bump: bool,
        picture: &'a str,
        texture: &'a str,
        swrap: &'a str,
        twrap: &'a str,
        filter: &'a str,
        swidth: f32,
        twidth: f32,
    },
    LatLongEnvironment {
        picture: &'a str,
        texture: &'a str,
        filter: &'a str,
        swidth: f32,
        twidth: f32,
    },
    /// Faces in the order +x −x +y −y +z −z.
    CubeFaceEnvironment {
        faces: [&'a str; 6],
        texture: &'a str,
        fov: f32,
        filter: &'a str,
        swidth: f32,
        twidth: f32,
    },
    Shadow {
        picture: &'a str,
        texture: &'a str,
    },
    Occlusion {
        pictures: &'a [String],
        texture: &'a str,
    },
}

impl Make<'_> {
    /// The RIB request.
    pub fn request_name(&self) -> &'static str {
        match self {
            Make::Texture { bump: false, .. } => "MakeTexture",
            Make::Texture { bump: true, .. } => "MakeBump",
            Make::LatLongEnvironment { .. } => "MakeLatLongEnvironment",
            Make::CubeFaceEnvironment { .. } => "MakeCubeFaceEnvironment",
            Make::Shadow { .. } => "MakeShadow",
            Make::Occlusion { .. } => "MakeOcclusion",
        }
    }
}

/// The requests of an `ObjectBegin` or `ArchiveBegin` block, parsed and
/// typed when they were read, to be read again with [`Include::replay`].
/// Cloning shares them.
#[derive(Clone, Debug)]
pub struct Recording {
    /// "object 3", "archive `lamp`": for messages.
    pub(crate) label: String,
    pub(crate) requests: Arc<[Recorded]>,
}

impl Recording {
    /// "object 3", "archive `lamp`".
    pub fn label(&self) -> &str {
        &self.label
    }

    /// A number that tells this block from every other one alive (its
    /// copies share it).
    pub fn id(&self) -> usize {
        Arc::as_ptr(&self.requests) as *const () as usize
    }

    /// How many requests the block held.
    pub fn len(&self) -> usize {
        self.requests.len()
    }

    pub fn is_empty(&self) -> bool {
        self.requests.is_empty()
    }
}

/// The reader, offered to a request that brings in more RIB: whatever is
/// read through it goes to the [`Ri`] given, at this point of the stream,
/// with the same token dictionary. A file or recording already being read
/// (a cycle) and nesting too deep are reported at `at` and read no further.
pub trait Include {
    /// Reads `recording`'s requests again. False if it was not read.
    fn replay(&mut self, recording: &Recording, at: Span, ri: &mut dyn Ri) -> bool;
    /// Reads the RIB file at `path` (ASCII, binary or gzip); its problems
    /// are reported in its own name. False if it was not read (reported).
    fn read_file(&mut self, path: &Path, at: Span, ri: &mut dyn Ri) -> bool;
    /// Reads RIB from memory (a program's output), registered under `name`.
    fn read_bytes(&mut self, name: &str, bytes: &[u8], at: Span, ri: &mut dyn Ri) -> bool;
}

/// A request without a method of its own.
#[derive(Clone, Copy, Debug)]
pub struct GenericRequest<'a> {
    pub name: &'a str,
    /// False for a request the reader does not know (it has warned); its
    /// arguments are then everything up to the next request, unparsed.
    pub known: bool,
    pub args: &'a [Arg],
    pub params: &'a ParamList,
    pub loc: Loc<'a>,
}

/// The RenderMan Interface, as a RIB stream drives it.
#[allow(clippy::too_many_arguments)]
pub trait Ri {
    // Blocks and the stream.
    fn version(&mut self, version: f32, at: Loc);
    /// `Declare`: the reader has already entered it in its dictionary.
    fn declare(&mut self, name: &str, decl: &Decl, at: Loc);
    fn frame_begin(&mut self, number: i32, at: Loc);
    fn frame_end(&mut self, at: Loc);
    fn world_begin(&mut self, at: Loc);
    fn world_end(&mut self, at: Loc);
    fn attribute_begin(&mut self, at: Loc);
    fn attribute_end(&mut self, at: Loc);
    fn transform_begin(&mut self, at: Loc);
    fn transform_end(&mut self, at: Loc);
    fn solid_begin(&mut self, operation: &str, at: Loc);
    fn solid_end(&mut self, at: Loc);
    /// True to have the block recorded: its requests are not passed on but
    /// handed to [`Ri::object_end`].
    fn object_begin(&mut self, handle: Handle, at: Loc) -> bool;
    /// `body` is the recording if `object_begin` asked for one.
    fn object_end(&mut self, body: Option<Recording>, at: Loc);
    fn object_instance(&mut self, handle: Handle, at: Loc, include: &mut dyn Include);
    fn motion_begin(&mut self, times: &[f32], at: Loc);
    fn motion_end(&mut self, at: Loc);
    /// As [`Ri::object_begin`], for an inline archive.
    fn archive_begin(&mut self, name: &str, params: &ParamList, at: Loc) -> bool;
    fn archive_end(&mut self, body: Option<Recording>, at: Loc);
    fn read_archive(&mut self, name: &str, params: &ParamList, at: Loc, include: &mut dyn Include);
    /// `IfBegin`, `ElseIf`, `Else` and `IfEnd` return whether the requests
    /// that follow are executed; the reader passes on no other request
    /// while the answer is false (the conditionals themselves it always
    /// passes on, so that the implementor can follow their nesting).
    fn if_begin(&mut self, condition: &str, at: Loc) -> bool;
    fn else_if(&mut self, condition: &str, at: Loc) -> bool;
    fn else_begin(&mut self, at: Loc) -> bool;
    fn if_end(&mut self, at: Loc) -> bool;
    /// The reader applies it to its own reports; the implementor to its own.
    fn error_handler(&mut self, handler: ErrorHandler, at: Loc);
    /// Whether reading should stop: the implementor has reported an error
    /// under `ErrorHandler "abort"`.
    fn aborted(&self) -> bool {
        false
    }

    // Options.
    fn option(&mut self, name: &str, params: &ParamList, at: Loc);
    fn format(&mut self, xres: i32, yres: i32, pixel_aspect: f32, at: Loc);
    fn frame_aspect_ratio(&mut self, aspect: f32, at: Loc);
    /// left right bottom top
    fn screen_window(&mut self, window: [f32; 4], at: Loc);
    /// xmin xmax ymin ymax
    fn crop_window(&mut self, window: [f32; 4], at: Loc);
    fn projection(&mut self, name: &str, params: &ParamList, at: Loc);
    fn clipping(&mut self, near: f32, far: f32, at: Loc);
    /// A point on the plane, then its normal.
    fn clipping_plane(&mut self, plane: [f32; 6], at: Loc);
    /// fstop focallength focaldistance; `None` (no arguments) turns it off.
    fn depth_of_field(&mut self, dof: Option<[f32; 3]>, at: Loc);
    fn shutter(&mut self, open: f32, close: f32, at: Loc);
    fn pixel_variance(&mut self, variance: f32, at: Loc);
    fn pixel_samples(&mut self, x: f32, y: f32, at: Loc);
    fn pixel_filter(&mut self, name: &str, xwidth: f32, ywidth: f32, at: Loc);
    fn exposure(&mut self, gain: f32, gamma: f32, at: Loc);
    fn imager(&mut self, name: &str, params: &ParamList, at: Loc);
    fn quantize(&mut self, kind: &str, one: i32, min: i32, max: i32, dither: f32, at: Loc);
    fn display(&mut self, name: &str, driver: &str, mode: &str, params: &ParamList, at: Loc);
    fn hider(&mut self, name: &str, params: &ParamList, at: Loc);
    /// The n×3 and 3×n conversion matrices, as written.
    fn color_samples(&mut self, n_to_rgb: &[f32], rgb_to_n: &[f32], at: Loc);
    fn relative_detail(&mut self, detail: f32, at: Loc);

    // Attributes.
    fn attribute(&mut self, name: &str, params: &ParamList, at: Loc);
    /// As many components as were written (the implementor checks ncomps).
    fn color(&mut self, color: &[f32], at: Loc);
    fn opacity(&mut self, opacity: &[f32], at: Loc);
    fn texture_coordinates(&mut self, st: [f32; 8], at: Loc);
    fn surface(&mut self, name: &str, params: &ParamList, at: Loc);
    fn displacement(&mut self, name: &str, params: &ParamList, at: Loc);
    fn atmosphere(&mut self, name: &str, params: &ParamList, at: Loc);
    fn interior(&mut self, name: &str, params: &ParamList, at: Loc);
    fn exterior(&mut self, name: &str, params: &ParamList, at: Loc);
    fn light_source(&mut self, name: &str, handle: Handle, params: &ParamList, at: Loc);
    fn area_light_source(&mut self, name: &str, handle: Handle, params: &ParamList, at: Loc);
    fn illuminate(&mut self, handle: Handle, on: bool, at: Loc);
    fn shading_rate(&mut self, rate: f32, at: Loc);
    fn shading_interpolation(&mut self, kind: &str, at: Loc);
    fn matte(&mut self, on: bool, at: Loc);
    /// xmin xmax ymin ymax zmin zmax
    fn bound(&mut self, bound: [f32; 6], at: Loc);
    fn detail(&mut self, bound: [f32; 6], at: Loc);
    /// minvisible lowertransition uppertransition maxvisible
    fn detail_range(&mut self, range: [f32; 4], at: Loc);
    fn geometric_approximation(&mut self, kind: &str, value: f32, at: Loc);
    fn sides(&mut self, sides: i32, at: Loc);
    fn orientation(&mut self, which: &str, at: Loc);
    fn reverse_orientation(&mut self, at: Loc);
    fn basis(&mut self, u: BasisArg, ustep: i32, v: BasisArg, vstep: i32, at: Loc);
    fn trim_curve(&mut self, curves: &TrimCurveArgs, at: Loc);

    // Transformations (matrices in RIB's row-major order).
    fn identity(&mut self, at: Loc);
    fn transform(&mut self, m: &[f32; 16], at: Loc);
    fn concat_transform(&mut self, m: &[f32; 16], at: Loc);
    fn perspective(&mut self, fov: f32, at: Loc);
    fn translate(&mut self, d: [f32; 3], at: Loc);
    /// Angle in degrees about an axis.
    fn rotate(&mut self, angle: f32, axis: [f32; 3], at: Loc);
    fn scale(&mut self, s: [f32; 3], at: Loc);
    /// Angle in degrees, then the two directions.
    fn skew(&mut self, angle: f32, d1: [f32; 3], d2: [f32; 3], at: Loc);
    fn coordinate_system(&mut self, name: &str, at: Loc);
    fn scoped_coordinate_system(&mut self, name: &str, at: Loc);
    fn coord_sys_transform(&mut self, name: &str, at: Loc);

    // Geometry.
    fn polygon(&mut self, params: &ParamList, at: Loc);
    fn general_polygon(&mut self, nvertices: &[i32], params: &ParamList, at: Loc);
    fn points_polygons(&mut self, nvertices: &[i32], vertices: &[i32], params: &ParamList, at: Loc);
    fn points_general_polygons(
        &mut self,
        nloops: &[i32],
        nvertices: &[i32],
        vertices: &[i32],
        params: &ParamList,
        at: Loc,
    );
    fn patch(&mut self, kind: &str, params: &ParamList, at: Loc);
    fn patch_mesh(
        &mut self,
        kind: &str,
        nu: i32,
        uwrap: &str,
        nv: i32,
        vwrap: &str,
        params: &ParamList,
        at: Loc,
    );
    fn nu_patch(&mut self, patch: &NuPatchArgs, params: &ParamList, at: Loc);
    fn subdivision_mesh(&mut self, mesh: &SubdivisionArgs, params: &ParamList, at: Loc);
    fn sphere(&mut self, radius: f32, zmin: f32, zmax: f32, thetamax: f32, params: &ParamList, at: Loc);
    fn cone(&mut self, height: f32, radius: f32, thetamax: f32, params: &ParamList, at: Loc);
    fn cylinder(&mut self, radius: f32, zmin: f32, zmax: f32, thetamax: f32, params: &ParamList, at: Loc);
    fn hyperboloid(&mut self, point1: [f32; 3], point2: [f32; 3], thetamax: f32, params: &ParamList, at: Loc);
    fn paraboloid(&mut self, rmax: f32, zmin: f32, zmax: f32, thetamax: f32, params: &ParamList, at: Loc);
    fn disk(&mut self, height: f32, radius: f32, thetamax: f32, params: &ParamList, at: Loc);
    /// majorradius minorradius phimin phimax thetamax
    fn torus(&mut self, torus: [f32; 5], params: &ParamList, at: Loc);
    fn points(&mut self, params: &ParamList, at: Loc);
    fn curves(&mut self, kind: &str, nvertices: &[i32], wrap: &str, params: &ParamList, at: Loc);
    fn blobby(&mut self, blobby: &BlobbyArgs, params: &ParamList, at: Loc);
    /// `args` are the procedural's strings; `bound` xmin xmax ymin ymax
    /// zmin zmax.
    fn procedural(
        &mut self,
        kind: &str,
        args: &[String],
        bound: [f32; 6],
        at: Loc,
        include: &mut dyn Include,
    );
    fn geometry(&mut self, kind: &str, params: &ParamList, at: Loc);

    // Resources.
    fn make(&mut self, request: &Make, params: &ParamList, at: Loc);

    /// Every other request, known or not.
    fn other(&mut self, request: &GenericRequest);
}
