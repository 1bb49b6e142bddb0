//! The request table: for every RIB request (rib.md §12), its positional
//! arguments, whether a parameter list follows, and the [`Ri`] method it
//! becomes. Adding a request is one entry here (plus a method on `Ri` if it
//! deserves a typed one; otherwise it reaches [`Ri::other`]). The requests
//! that steer the stream (declarations, conditionals, recorded blocks,
//! archives) are marked [`Action::Stream`]: the reader takes part in them.

use crate::params::{ParamList, Values};
use crate::ri::{
    Arg, BasisArg, BlobbyArgs, GenericRequest, Handle, Loc, Make, NuPatchArgs, Ri, SubdivisionArgs,
    TrimCurveArgs,
};

/// The shape of one positional argument (names are for messages).
#[derive(Clone, Copy, Debug)]
pub(crate) enum ArgSpec {
    Int(&'static str),
    Float(&'static str),
    Str(&'static str),
    /// An integer or a string.
    Handle(&'static str),
    /// A fixed number of numbers, bare or in one array; one name each,
    /// separated by spaces.
    Floats(&'static str),
    /// Any number of numbers (even none), bare or in one array.
    Numbers(&'static str),
    /// Nothing, or the fixed group of numbers `Floats` would read.
    OptionalFloats(&'static str),
    /// 16 numbers, bare or in one array.
    Matrix(&'static str),
    FloatArray(&'static str),
    IntArray(&'static str),
    StrArray(&'static str),
    /// A basis name or a 16-number array.
    Basis(&'static str),
    /// An array that may be left out at the end of the positional
    /// arguments: empty when the request ends there or its parameter list
    /// starts there (a bare string), as Aqsis and PRMan read
    /// `SubdivisionMesh "catmull-clark" [3 3] [0 1 2 2 1 3] "P" [...]`.
    TrailingStrArray(&'static str),
    TrailingIntArray(&'static str),
    TrailingFloatArray(&'static str),
    /// Everything up to the next request, unparsed (renderer-specific
    /// requests whose shape varies between renderers).
    Rest,
}

impl ArgSpec {
    pub fn name(&self) -> &'static str {
        match *self {
            ArgSpec::Int(n)
            | ArgSpec::Float(n)
            | ArgSpec::Str(n)
            | ArgSpec::Handle(n)
            | ArgSpec::Floats(n)
            | ArgSpec::Numbers(n)
            | ArgSpec::OptionalFloats(n)
            | ArgSpec::Matrix(n)
            | ArgSpec::FloatArray(n)
            | ArgSpec::IntArray(n)
            | ArgSpec::StrArray(n)
            | ArgSpec::TrailingStrArray(n)
            | ArgSpec::TrailingIntArray(n)
            | ArgSpec::TrailingFloatArray(n)
            | ArgSpec::Basis(n) => n,
            ArgSpec::Rest => "…",
        }
    }
}

pub(crate) type Dispatch = fn(&mut dyn Ri, &Call);

/// Requests the reader takes part in, beyond passing them on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum StreamRequest {
    Declare,
    ObjectBegin,
    ObjectEnd,
    ObjectInstance,
    ArchiveBegin,
    ArchiveEnd,
    ReadArchive,
    Procedural,
    Procedural2,
    IfBegin,
    ElseIf,
    Else,
    IfEnd,
    ErrorHandler,
}

#[derive(Clone, Copy)]
pub(crate) enum Action {
    Call(Dispatch),
    Stream(StreamRequest),
}

pub(crate) struct RequestDef {
    pub name: &'static str,
    pub args: &'static [ArgSpec],
    pub params: bool,
    pub action: Action,
}

impl std::fmt::Debug for RequestDef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)
    }
}

impl RequestDef {
    /// `Sphere radius zmin zmax thetamax …parameters`, for messages.
    pub fn usage(&self) -> String {
        let mut s = self.name.to_string();
        for a in self.args {
            s.push(' ');
            s.push_str(a.name());
        }
        if self.params {
            s.push_str(" …parameters");
        }
        s
    }
}

/// A parsed request on its way to its [`Ri`] method. The arguments match
/// the definition's shapes (the parser guarantees it), so the accessors'
/// fallbacks are never taken.
pub(crate) struct Call<'a> {
    pub name: &'a str,
    pub args: &'a [Arg],
    pub params: &'a ParamList,
    pub loc: Loc<'a>,
}

impl Call<'_> {
    pub fn int(&self, i: usize) -> i32 {
        match self.args.get(i) {
            Some(Arg::Int(v)) => *v,
            _ => 0,
        }
    }

    pub fn float(&self, i: usize) -> f32 {
        match self.args.get(i) {
            Some(Arg::Float(v)) => *v,
            _ => 0.0,
        }
    }

    pub fn str(&self, i: usize) -> &str {
        match self.args.get(i) {
            Some(Arg::Str(s)) => s,
            _ => "",
        }
    }

    pub fn handle(&self, i: usize) -> Handle<'_> {
        match self.args.get(i) {
            Some(Arg::Int(v)) => Handle::Number(*v),
            Some(Arg::Str(s)) => Handle::Name(s),
            _ => Handle::Number(0),
        }
    }

    pub fn numbers(&self, i: usize) -> &[f32] {
        match self.args.get(i) {
            Some(Arg::Array(Values::Floats(v))) => v,
            _ => &[],
        }
    }

    pub fn ints(&self, i: usize) -> &[i32] {
        match self.args.get(i) {
            Some(Arg::Array(Values::Ints(v))) => v,
            _ => &[],
        }
    }

    pub fn strings(&self, i: usize) -> &[String] {
        match self.args.get(i) {
            Some(Arg::Array(Values::Strings(v))) => v,
            _ => &[],
        }
    }

    pub fn floats<const N: usize>(&self, i: usize) -> [f32; N] {
        let mut out = [0.0; N];
        for (o, v) in out.iter_mut().zip(self.numbers(i)) {
            *o = *v;
        }
        out
    }

    fn basis(&self, i: usize) -> BasisArg<'_> {
        match self.args.get(i) {
            Some(Arg::Array(Values::Floats(v))) => match <&[f32; 16]>::try_from(v.as_slice()) {
                Ok(m) => BasisArg::Matrix(m),
                Err(_) => BasisArg::Name(""),
            },
            _ => BasisArg::Name(self.str(i)),
        }
    }
}

fn other(ri: &mut dyn Ri, c: &Call) {
    ri.other(&GenericRequest { name: c.name, known: true, args: c.args, params: c.params, loc: c.loc });
}

use ArgSpec::*;

const fn def(name: &'static str, args: &'static [ArgSpec], params: bool, call: Dispatch) -> RequestDef {
    RequestDef { name, args, params, action: Action::Call(call) }
}

const fn stream(name: &'static str, args: &'static [ArgSpec], params: bool, s: StreamRequest) -> RequestDef {
    RequestDef { name, args, params, action: Action::Stream(s) }
}

const SHADER: &[ArgSpec] = &[Str("name")];
const TEXTURE: &[ArgSpec] = &[
    Str("picturename"),
    Str("texturename"),
    Str("swrap"),
    Str("twrap"),
    Str("filter"),
    Float("swidth"),
    Float("twidth"),
];

fn make_texture(ri: &mut dyn Ri, c: &Call, bump: bool) {
    let request = Make::Texture {
        bump,
        picture: c.str(0),
        texture: c.str(1),
        swrap: c.str(2),
        twrap: c.str(3),
        filter: c.str(4),
        swidth: c.float(5),
        twidth: c.float(6),
    };
    ri.make(&request, c.params, c.loc);
}

pub(crate) static REQUESTS: &[RequestDef] = &[
    // Blocks and the stream.
    def("version", &[Float("version")], false, |ri, c| ri.version(c.float(0), c.loc)),
    stream("Declare", &[Str("name"), Str("declaration")], false, StreamRequest::Declare),
    def("FrameBegin", &[Int("frame")], false, |ri, c| ri.frame_begin(c.int(0), c.loc)),
    def("FrameEnd", &[], false, |ri, c| ri.frame_end(c.loc)),
    def("WorldBegin", &[], false, |ri, c| ri.world_begin(c.loc)),
    def("WorldEnd", &[], false, |ri, c| ri.world_end(c.loc)),
    def("AttributeBegin", &[], false, |ri, c| ri.attribute_begin(c.loc)),
    def("AttributeEnd", &[], false, |ri, c| ri.attribute_end(c.loc)),
    def("TransformBegin", &[], false, |ri, c| ri.transform_begin(c.loc)),
    def("TransformEnd", &[], false, |ri, c| ri.transform_end(c.loc)),
    def("SolidBegin", &[Str("operation")], false, |ri, c| ri.solid_begin(c.str(0), c.loc)),
    def("SolidEnd", &[], false, |ri, c| ri.solid_end(c.loc)),
    stream("ObjectBegin", &[Handle("handle")], false, StreamRequest::ObjectBegin),
    stream("ObjectEnd", &[], false, StreamRequest::ObjectEnd),
    stream("ObjectInstance", &[Handle("handle")], false, StreamRequest::ObjectInstance),
    def("MotionBegin", &[Numbers("times")], false, |ri, c| ri.motion_begin(c.numbers(0), c.loc)),
    def("MotionEnd", &[], false, |ri, c| ri.motion_end(c.loc)),
    stream("ArchiveBegin", &[Str("name")], true, StreamRequest::ArchiveBegin),
    stream("ArchiveEnd", &[], false, StreamRequest::ArchiveEnd),
    stream("IfBegin", &[Str("condition")], false, StreamRequest::IfBegin),
    stream("ElseIf", &[Str("condition")], false, StreamRequest::ElseIf),
    stream("Else", &[], false, StreamRequest::Else),
    stream("IfEnd", &[], false, StreamRequest::IfEnd),
    def("ResourceBegin", &[], false, other),
    def("ResourceEnd", &[], false, other),
    def("Resource", &[Str("handle"), Str("type")], true, other),
    stream("ErrorHandler", &[Str("handler")], false, StreamRequest::ErrorHandler),
    stream("ReadArchive", &[Str("filename")], true, StreamRequest::ReadArchive),
    // Options.
    def("Option", &[Str("name")], true, |ri, c| ri.option(c.str(0), c.params, c.loc)),
    def("Format", &[Int("xres"), Int("yres"), Float("pixelaspect")], false, |ri, c| {
        ri.format(c.int(0), c.int(1), c.float(2), c.loc)
    }),
    def("FrameAspectRatio", &[Float("aspect")], false, |ri, c| ri.frame_aspect_ratio(c.float(0), c.loc)),
    def("ScreenWindow", &[Floats("left right bottom top")], false, |ri, c| {
        ri.screen_window(c.floats(0), c.loc)
    }),
    def("CropWindow", &[Floats("xmin xmax ymin ymax")], false, |ri, c| ri.crop_window(c.floats(0), c.loc)),
    def("Projection", &[Str("name")], true, |ri, c| ri.projection(c.str(0), c.params, c.loc)),
    def("Clipping", &[Float("near"), Float("far")], false, |ri, c| {
        ri.clipping(c.float(0), c.float(1), c.loc)
    }),
    def("ClippingPlane", &[Floats("x y z nx ny nz")], false, |ri, c| ri.clipping_plane(c.floats(0), c.loc)),
    def("DepthOfField", &[OptionalFloats("fstop focallength focaldistance")], false, |ri, c| {
        let dof = (!c.numbers(0).is_empty()).then(|| c.floats(0));
        ri.depth_of_field(dof, c.loc)
    }),
    def("Shutter", &[Float("open"), Float("close")], false, |ri, c| {
        ri.shutter(c.float(0), c.float(1), c.loc)
    }),
    def("PixelVariance", &[Float("variation")], false, |ri, c| ri.pixel_variance(c.float(0), c.loc)),
    def("PixelSamples", &[Float("xsamples"), Float("ysamples")], false, |ri, c| {
        ri.pixel_samples(c.float(0), c.float(1), c.loc)
    }),
    def("PixelFilter", &[Str("filter"), Float("xwidth"), Float("ywidth")], false, |ri, c| {
        ri.pixel_filter(c.str(0), c.float(1), c.float(2), c.loc)
    }),
    def("Exposure", &[Float("gain"), Float("gamma")], false, |ri, c| {
        ri.exposure(c.float(0), c.float(1), c.loc)
    }),
    def("Imager", SHADER, true, |ri, c| ri.imager(c.str(0), c.params, c.loc)),
    def("Quantize", &[Str("type"), Int("one"), Int("min"), Int("max"), Float("dither")], false, |ri, c| {
        ri.quantize(c.str(0), c.int(1), c.int(2), c.int(3), c.float(4), c.loc)
    }),
    def("Display", &[Str("name"), Str("type"), Str("mode")], true, |ri, c| {
        ri.display(c.str(0), c.str(1), c.str(2), c.params, c.loc)
    }),
    def("Hider", &[Str("type")], true, |ri, c| ri.hider(c.str(0), c.params, c.loc)),
    def("ColorSamples", &[FloatArray("nRGB"), FloatArray("RGBn")], false, |ri, c| {
        ri.color_samples(c.numbers(0), c.numbers(1), c.loc)
    }),
    def("RelativeDetail", &[Float("relativedetail")], false, |ri, c| ri.relative_detail(c.float(0), c.loc)),
    // Attributes.
    def("Attribute", &[Str("name")], true, |ri, c| ri.attribute(c.str(0), c.params, c.loc)),
    def("Color", &[Numbers("color")], false, |ri, c| ri.color(c.numbers(0), c.loc)),
    def("Opacity", &[Numbers("opacity")], false, |ri, c| ri.opacity(c.numbers(0), c.loc)),
    def("TextureCoordinates", &[Floats("s1 t1 s2 t2 s3 t3 s4 t4")], false, |ri, c| {
        ri.texture_coordinates(c.floats(0), c.loc)
    }),
    def("LightSource", &[Str("name"), Handle("handle")], true, |ri, c| {
        ri.light_source(c.str(0), c.handle(1), c.params, c.loc)
    }),
    def("AreaLightSource", &[Str("name"), Handle("handle")], true, |ri, c| {
        ri.area_light_source(c.str(0), c.handle(1), c.params, c.loc)
    }),
    def("Illuminate", &[Handle("light"), Int("onoff")], false, |ri, c| {
        ri.illuminate(c.handle(0), c.int(1) != 0, c.loc)
    }),
    def("Surface", SHADER, true, |ri, c| ri.surface(c.str(0), c.params, c.loc)),
    def("Displacement", SHADER, true, |ri, c| ri.displacement(c.str(0), c.params, c.loc)),
    def("Atmosphere", SHADER, true, |ri, c| ri.atmosphere(c.str(0), c.params, c.loc)),
    def("Interior", SHADER, true, |ri, c| ri.interior(c.str(0), c.params, c.loc)),
    // RI 3.2's transformation shaders (obsolete; no renderer of today has them).
    def("Deformation", SHADER, true, other),
    def("Exterior", SHADER, true, |ri, c| ri.exterior(c.str(0), c.params, c.loc)),
    def("ShaderLayer", &[Str("type"), Str("name"), Str("layername")], true, other),
    def("Shader", &[Str("name"), Str("handle")], true, other),
    def(
        "ConnectShaderLayers",
        &[Str("type"), Str("layer1"), Str("variable1"), Str("layer2"), Str("variable2")],
        false,
        other,
    ),
    def("ShadingRate", &[Float("size")], false, |ri, c| ri.shading_rate(c.float(0), c.loc)),
    def("ShadingInterpolation", &[Str("type")], false, |ri, c| ri.shading_interpolation(c.str(0), c.loc)),
    def("Matte", &[Int("onoff")], false, |ri, c| ri.matte(c.int(0) != 0, c.loc)),
    def("Bound", &[Floats("xmin xmax ymin ymax zmin zmax")], false, |ri, c| ri.bound(c.floats(0), c.loc)),
    def("Detail", &[Floats("xmin xmax ymin ymax zmin zmax")], false, |ri, c| ri.detail(c.floats(0), c.loc)),
    def("DetailRange", &[Floats("minvisible lowertransition uppertransition maxvisible")], false, |ri, c| {
        ri.detail_range(c.floats(0), c.loc)
    }),
    def("GeometricApproximation", &[Str("type"), Float("value")], false, |ri, c| {
        ri.geometric_approximation(c.str(0), c.float(1), c.loc)
    }),
    def("Orientation", &[Str("orientation")], false, |ri, c| ri.orientation(c.str(0), c.loc)),
    def("ReverseOrientation", &[], false, |ri, c| ri.reverse_orientation(c.loc)),
    def("Sides", &[Int("sides")], false, |ri, c| ri.sides(c.int(0), c.loc)),
    def("Basis", &[Basis("ubasis"), Int("ustep"), Basis("vbasis"), Int("vstep")], false, |ri, c| {
        ri.basis(c.basis(0), c.int(1), c.basis(2), c.int(3), c.loc)
    }),
    def(
        "TrimCurve",
        &[
            IntArray("ncurves"),
            IntArray("order"),
            FloatArray("knot"),
            FloatArray("min"),
            FloatArray("max"),
            IntArray("n"),
            FloatArray("u"),
            FloatArray("v"),
            FloatArray("w"),
        ],
        false,
        |ri, c| {
            let curves = TrimCurveArgs {
                ncurves: c.ints(0),
                order: c.ints(1),
                knot: c.numbers(2),
                min: c.numbers(3),
                max: c.numbers(4),
                n: c.ints(5),
                u: c.numbers(6),
                v: c.numbers(7),
                w: c.numbers(8),
            };
            ri.trim_curve(&curves, c.loc)
        },
    ),
    // Transformations.
    def("Identity", &[], false, |ri, c| ri.identity(c.loc)),
    def("Transform", &[Matrix("transform")], false, |ri, c| ri.transform(&c.floats(0), c.loc)),
    def("ConcatTransform", &[Matrix("transform")], false, |ri, c| ri.concat_transform(&c.floats(0), c.loc)),
    def("Perspective", &[Float("fov")], false, |ri, c| ri.perspective(c.float(0), c.loc)),
    def("Translate", &[Floats("dx dy dz")], false, |ri, c| ri.translate(c.floats(0), c.loc)),
    def("Rotate", &[Floats("angle dx dy dz")], false, |ri, c| {
        let [a, x, y, z] = c.floats(0);
        ri.rotate(a, [x, y, z], c.loc)
    }),
    def("Scale", &[Floats("sx sy sz")], false, |ri, c| ri.scale(c.floats(0), c.loc)),
    def("Skew", &[Floats("angle dx1 dy1 dz1 dx2 dy2 dz2")], false, |ri, c| {
        let [a, x1, y1, z1, x2, y2, z2] = c.floats(0);
        ri.skew(a, [x1, y1, z1], [x2, y2, z2], c.loc)
    }),
    def("CoordinateSystem", &[Str("space")], false, |ri, c| ri.coordinate_system(c.str(0), c.loc)),
    def("ScopedCoordinateSystem", &[Str("space")], false, |ri, c| {
        ri.scoped_coordinate_system(c.str(0), c.loc)
    }),
    def("CoordSysTransform", &[Str("space")], false, |ri, c| ri.coord_sys_transform(c.str(0), c.loc)),
    // Geometry.
    def("Polygon", &[], true, |ri, c| ri.polygon(c.params, c.loc)),
    def("GeneralPolygon", &[IntArray("nvertices")], true, |ri, c| {
        ri.general_polygon(c.ints(0), c.params, c.loc)
    }),
    def("PointsPolygons", &[IntArray("nvertices"), IntArray("vertices")], true, |ri, c| {
        ri.points_polygons(c.ints(0), c.ints(1), c.params, c.loc)
    }),
    def(
        "PointsGeneralPolygons",
        &[IntArray("nloops"), IntArray("nvertices"), IntArray("vertices")],
        true,
        |ri, c| ri.points_general_polygons(c.ints(0), c.ints(1), c.ints(2), c.params, c.loc),
    ),
    def("Patch", &[Str("type")], true, |ri, c| ri.patch(c.str(0), c.params, c.loc)),
    def("PatchMesh", &[Str("type"), Int("nu"), Str("uwrap"), Int("nv"), Str("vwrap")], true, |ri, c| {
        ri.patch_mesh(c.str(0), c.int(1), c.str(2), c.int(3), c.str(4), c.params, c.loc)
    }),
    def(
        "NuPatch",
        &[
            Int("nu"),
            Int("uorder"),
            FloatArray("uknot"),
            Float("umin"),
            Float("umax"),
            Int("nv"),
            Int("vorder"),
            FloatArray("vknot"),
            Float("vmin"),
            Float("vmax"),
        ],
        true,
        |ri, c| {
            let patch = NuPatchArgs {
                nu: c.int(0),
                uorder: c.int(1),
                uknot: c.numbers(2),
                umin: c.float(3),
                umax: c.float(4),
                nv: c.int(5),
                vorder: c.int(6),
                vknot: c.numbers(7),
                vmin: c.float(8),
                vmax: c.float(9),
            };
            ri.nu_patch(&patch, c.params, c.loc)
        },
    ),
    def(
        "SubdivisionMesh",
        &[
            Str("scheme"),
            IntArray("nvertices"),
            IntArray("vertices"),
            TrailingStrArray("tags"),
            TrailingIntArray("nargs"),
            TrailingIntArray("intargs"),
            TrailingFloatArray("floatargs"),
        ],
        true,
        |ri, c| {
            let mesh = SubdivisionArgs {
                scheme: c.str(0),
                nvertices: c.ints(1),
                vertices: c.ints(2),
                tags: c.strings(3),
                nargs: c.ints(4),
                intargs: c.ints(5),
                floatargs: c.numbers(6),
            };
            ri.subdivision_mesh(&mesh, c.params, c.loc)
        },
    ),
    def("Sphere", &[Floats("radius zmin zmax thetamax")], true, |ri, c| {
        let [r, zmin, zmax, tmax] = c.floats(0);
        ri.sphere(r, zmin, zmax, tmax, c.params, c.loc)
    }),
    def("Cone", &[Floats("height radius thetamax")], true, |ri, c| {
        let [h, r, tmax] = c.floats(0);
        ri.cone(h, r, tmax, c.params, c.loc)
    }),
    def("Cylinder", &[Floats("radius zmin zmax thetamax")], true, |ri, c| {
        let [r, zmin, zmax, tmax] = c.floats(0);
        ri.cylinder(r, zmin, zmax, tmax, c.params, c.loc)
    }),
    def("Hyperboloid", &[Floats("x1 y1 z1 x2 y2 z2 thetamax")], true, |ri, c| {
        let [x1, y1, z1, x2, y2, z2, tmax] = c.floats(0);
        ri.hyperboloid([x1, y1, z1], [x2, y2, z2], tmax, c.params, c.loc)
    }),
    def("Paraboloid", &[Floats("rmax zmin zmax thetamax")], true, |ri, c| {
        let [r, zmin, zmax, tmax] = c.floats(0);
        ri.paraboloid(r, zmin, zmax, tmax, c.params, c.loc)
    }),
    def("Disk", &[Floats("height radius thetamax")], true, |ri, c| {
        let [h, r, tmax] = c.floats(0);
        ri.disk(h, r, tmax, c.params, c.loc)
    }),
    def("Torus", &[Floats("majorradius minorradius phimin phimax thetamax")], true, |ri, c| {
        ri.torus(c.floats(0), c.params, c.loc)
    }),
    def("Points", &[], true, |ri, c| ri.points(c.params, c.loc)),
    def("Curves", &[Str("type"), IntArray("nvertices"), Str("wrap")], true, |ri, c| {
        ri.curves(c.str(0), c.ints(1), c.str(2), c.params, c.loc)
    }),
    def(
        "Blobby",
        &[Int("nleaf"), IntArray("code"), FloatArray("floats"), StrArray("strings")],
        true,
        |ri, c| {
            let blobby =
                BlobbyArgs { nleaf: c.int(0), code: c.ints(1), floats: c.numbers(2), strings: c.strings(3) };
            ri.blobby(&blobby, c.params, c.loc)
        },
    ),
    stream(
        "Procedural",
        &[Str("type"), StrArray("args"), Floats("xmin xmax ymin ymax zmin zmax")],
        false,
        StreamRequest::Procedural,
    ),
    // PRMan 19+: `Procedural2 "DelayedReadArchive2" "SimpleBound"
    // "string filename" [...] "float[6] bound" [...]` (RenderMan for Maya).
    stream("Procedural2", &[Str("generator"), Str("bounder")], true, StreamRequest::Procedural2),
    def("Geometry", &[Str("type")], true, |ri, c| ri.geometry(c.str(0), c.params, c.loc)),
    // Resources.
    def("MakeTexture", TEXTURE, true, |ri, c| make_texture(ri, c, false)),
    def("MakeBump", TEXTURE, true, |ri, c| make_texture(ri, c, true)),
    def(
        "MakeLatLongEnvironment",
        &[Str("picturename"), Str("texturename"), Str("filter"), Float("swidth"), Float("twidth")],
        true,
        |ri, c| {
            let request = Make::LatLongEnvironment {
                picture: c.str(0),
                texture: c.str(1),
                filter: c.str(2),
                swidth: c.float(3),
                twidth: c.float(4),
            };
            ri.make(&request, c.params, c.loc)
        },
    ),
    def(
        "MakeCubeFaceEnvironment",
        &[
            Str("px"),
            Str("nx"),
            Str("py"),
            Str("ny"),
            Str("pz"),
            Str("nz"),
            Str("texturename"),
            Float("fov"),
            Str("filter"),
            Float("swidth"),
            Float("twidth"),
        ],
        true,
        |ri, c| {
            let request = Make::CubeFaceEnvironment {
                faces: [c.str(0), c.str(1), c.str(2), c.str(3), c.str(4), c.str(5)],
                texture: c.str(6),
                fov: c.float(7),
                filter: c.str(8),
                swidth: c.float(9),
                twidth: c.float(10),
            };
            ri.make(&request, c.params, c.loc)
        },
    ),
    def("MakeShadow", &[Str("picturename"), Str("texturename")], true, |ri, c| {
        ri.make(&Make::Shadow { picture: c.str(0), texture: c.str(1) }, c.params, c.loc)
    }),
    def("MakeOcclusion", &[StrArray("picturenames"), Str("texturename")], true, |ri, c| {
        ri.make(&Make::Occlusion { pictures: c.strings(0), texture: c.str(1) }, c.params, c.loc)
    }),
    // Renderer-specific requests seen in exported files (usage.md).
    def("Bxdf", &[Rest], false, other),
    def("Pattern", &[Rest], false, other),
    def("Integrator", &[Rest], false, other),
    def("DisplayChannel", &[Rest], false, other),
    def("DisplayFilter", &[Rest], false, other),
    def("SampleFilter", &[Rest], false, other),
    def("Camera", &[Rest], false, other),
    def("Light", &[Rest], false, other),
    def("HierarchicalSubdivisionMesh", &[Rest], false, other),
    def("GeometricRepresentation", &[Rest], false, other),
    def("System", &[Rest], false, other),
];
