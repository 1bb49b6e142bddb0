//! The reader end to end: RIB text in, requests (written back as clean RIB
//! by `RibWriter`) and rendered diagnostics out.

mod common;

use common::Recorder;
use sheen_diag::{render, CollectingReporter, SourceMap};
use sheen_rib::{read_bytes, Decl, DeclSource, DeclType, ParamList, Reader, RibWriter, Values, VarClass};
use std::io::Write;

/// The requests read from `bytes` as RIB text, and the diagnostics.
fn read_named(name: &str, bytes: &[u8]) -> (String, String) {
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut w = RibWriter::default();
    read_bytes(name, bytes, &map, &mut w, &rep);
    let diags = rep.take().iter().map(|d| render(&map, d)).collect();
    (w.text, diags)
}

fn read(text: &str) -> (String, String) {
    read_named("t.rib", text.as_bytes())
}

fn clean(text: &str) -> String {
    let (out, diags) = read(text);
    assert_eq!(diags, "", "unexpected diagnostics for {text:?}");
    out
}

#[test]
fn requests_come_out_typed_and_in_order() {
    let out = clean(
        "version 3.03\n\
         Option \"searchpath\" \"shader\" [\"shaders:&\"]\n\
         Format 201 201 1 FrameAspectRatio 1.5\n\
         ScreenWindow -1.1 1.1 -1.1 1.1\nCropWindow [0 .5 0 1]\n\
         Projection \"perspective\" \"fov\" 45\nClipping .1 1e4\n\
         PixelSamples 4 4 PixelFilter \"box\" 1 1 Exposure 1 2.2\n\
         Quantize \"rgba\" 255 0 255 0.5\nDisplay \"+out.tif\" \"tiff\" \"rgba\"\nHider \"hidden\" \"jitter\" [0]\n\
         FrameBegin 1 WorldBegin AttributeBegin TransformBegin\n\
         Identity Transform [1 0 0 0 0 1 0 0 0 0 1 0 1 2 3 1] ConcatTransform [2 0 0 0 0 2 0 0 0 0 2 0 0 0 0 1]\n\
         Translate 0 0 5 Rotate 45 0 1 0 Scale 1 2 3 CoordinateSystem \"cam\"\n\
         Color [1 .5 .25] Opacity 1 1 1 TextureCoordinates 0 0 1 0 0 1 1 1\n\
         Surface \"plastic\" \"Kd\" .6 Displacement \"bumpy\" Atmosphere \"fog\"\n\
         LightSource \"distantlight\" 1 \"from\" [1 0 0] \"to\" [0 0 0]\nIlluminate 1 0\n\
         ShadingRate 0.5 ShadingInterpolation \"smooth\" Matte 1 Sides 1\n\
         Orientation \"inside\" ReverseOrientation Attribute \"identifier\" \"name\" \"ball\"\n\
         Sphere 1 -1 1 360 Polygon \"P\" [0 0 0 1 0 0 1 1 0]\n\
         TransformEnd AttributeEnd WorldEnd FrameEnd\n",
    );
    assert_eq!(
        out,
        "version 3.03\n\
         Option \"searchpath\" \"shader\" [\"shaders:&\"]\n\
         Format 201 201 1\nFrameAspectRatio 1.5\n\
         ScreenWindow -1.1 1.1 -1.1 1.1\nCropWindow 0 0.5 0 1\n\
         Projection \"perspective\" \"fov\" [45]\nClipping 0.1 10000\n\
         PixelSamples 4 4\nPixelFilter \"box\" 1 1\nExposure 1 2.2\n\
         Quantize \"rgba\" 255 0 255 0.5\nDisplay \"+out.tif\" \"tiff\" \"rgba\"\nHider \"hidden\" \"jitter\" [0]\n\
         FrameBegin 1\nWorldBegin\nAttributeBegin\nTransformBegin\n\
         Identity\nTransform [1 0 0 0 0 1 0 0 0 0 1 0 1 2 3 1]\nConcatTransform [2 0 0 0 0 2 0 0 0 0 2 0 0 0 0 1]\n\
         Translate 0 0 5\nRotate 45 0 1 0\nScale 1 2 3\nCoordinateSystem \"cam\"\n\
         Color [1 0.5 0.25]\nOpacity [1 1 1]\nTextureCoordinates [0 0 1 0 0 1 1 1]\n\
         Surface \"plastic\" \"Kd\" [0.6]\nDisplacement \"bumpy\"\nAtmosphere \"fog\"\n\
         LightSource \"distantlight\" 1 \"from\" [1 0 0] \"to\" [0 0 0]\nIlluminate 1 0\n\
         ShadingRate 0.5\nShadingInterpolation \"smooth\"\nMatte 1\nSides 1\n\
         Orientation \"inside\"\nReverseOrientation\nAttribute \"identifier\" \"name\" [\"ball\"]\n\
         Sphere 1 -1 1 360\nPolygon \"P\" [0 0 0 1 0 0 1 1 0]\n\
         TransformEnd\nAttributeEnd\nWorldEnd\nFrameEnd\n"
    );
}

#[test]
fn arguments_may_be_bare_or_in_one_array() {
    assert_eq!(clean("Sphere [1 -1 1 360]"), clean("Sphere 1 -1 1 360"));
    assert_eq!(clean("ScreenWindow [-1 1 -1 1]"), clean("ScreenWindow -1 1 -1 1"));
    assert_eq!(clean("Color 1 0 0"), clean("Color [1 0 0]"));
    assert_eq!(clean("Translate [1 2 3]"), "Translate 1 2 3\n");
    // A scalar argument written as a one-element array, and an integral
    // real where an integer is expected.
    assert_eq!(
        clean("ShadingRate [2] Sides 2.0 Surface [\"matte\"]"),
        "ShadingRate 2\nSides 2\nSurface \"matte\"\n"
    );
    // Light handles are numbers or strings.
    assert_eq!(
        clean("LightSource \"pointlight\" \"key\" Illuminate \"key\" 1"),
        "LightSource \"pointlight\" \"key\"\nIlluminate \"key\" 1\n"
    );
    // Requests with no space between them.
    assert_eq!(
        clean("Color[1 0 0]Surface\"s\"\"Kd\"[1]Sides 2"),
        "Color [1 0 0]\nSurface \"s\" \"Kd\" [1]\nSides 2\n"
    );
}

#[test]
fn crlf_and_comments_read_like_lf() {
    let lf = "##RenderMan RIB\nFormat 10 10 1 # size\n# a comment line\nSphere 1 -1 1 360\n";
    let crlf = lf.replace('\n', "\r\n");
    assert_eq!(clean(&crlf), clean(lf));
    assert_eq!(clean(lf), "Format 10 10 1\nSphere 1 -1 1 360\n");
}

#[test]
fn gzip_input_reads_like_its_ascii_twin() {
    let text =
        "Format 10 10 1\nWorldBegin\nSurface \"plastic\" \"Kd\" [0.5]\nSphre 1\nSphere 1 -1\nWorldEnd\n";
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(text.as_bytes()).unwrap();
    let gz = gz.finish().unwrap();
    assert_eq!(&gz[..2], &[0x1f, 0x8b]);
    let ascii = read(text);
    assert_eq!(read_named("t.rib", &gz), ascii);
    assert!(ascii.1.contains("t.rib:5:1"), "{}", ascii.1);
}

#[test]
fn damaged_gzip_is_one_error_and_the_inflated_part_is_read() {
    let text = "Format 10 10 1\n".repeat(2000);
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(text.as_bytes()).unwrap();
    let gz = gz.finish().unwrap();
    let (out, diags) = read_named("t.rib.gz", &gz[..gz.len() / 2]);
    assert_eq!(diags.matches("error").count(), 1, "{diags}");
    assert!(diags.starts_with("error: the gzip-compressed data of this file is damaged ("), "{diags}");
    assert!(diags.contains("only the lines before it are read"), "{diags}");
    assert!(out.starts_with("Format 10 10 1\n"));
}

#[test]
fn parameter_lists_are_typed() {
    struct Params(Vec<(String, Option<Decl>, Values)>);
    impl Params {
        fn take(&mut self, p: &ParamList) {
            self.0.extend(p.iter().map(|p| (p.name.clone(), p.decl, p.values.clone())));
        }
    }
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut rec = Recorder::default();
    let text = "Declare \"amp\" \"uniform float\"\nDeclare \"uv\" \"varying float[2]\"\n\
                Surface \"s\" \"amp\" 1 \"Kd\" .5 \"varying color Cs\" [1 0 0] \"float[2] st\" [0 1] \
                \"constant string texname\" \"a.tex\" \"undeclared\" [1 2] \"uv\" [1 2] \"P\" [0 0 0]\n\
                Surface \"s\" \"amp\" [\"x\" \"y\"]";
    Reader::new().read_bytes("t.rib", text.as_bytes(), &map, &mut rec, &rep);
    let mut got = Params(vec![]);
    for p in &rec.params {
        got.take(p);
    }
    let decl = |class, ty, array, source| Some(Decl { class, ty, array, source });
    let declared_at = |line: usize| {
        let f = map.get(sheen_diag::FileId(0)).unwrap();
        let start = text.lines().take(line - 1).map(|l| l.len() + 1).sum::<usize>();
        assert_eq!(f.line_col(start).0, line);
        DeclSource::Declared(sheen_diag::Span::new(sheen_diag::FileId(0), start, start + 7))
    };
    use DeclType::{Color, Float, Point};
    assert_eq!(
        got.0,
        vec![
            ("amp".into(), decl(Some(VarClass::Uniform), Float, None, declared_at(1)), Values::Ints(vec![1])),
            (
                "Kd".into(),
                decl(Some(VarClass::Uniform), Float, None, DeclSource::Standard),
                Values::Floats(vec![0.5])
            ),
            (
                "Cs".into(),
                decl(Some(VarClass::Varying), Color, None, DeclSource::Inline),
                Values::Ints(vec![1, 0, 0])
            ),
            ("st".into(), decl(None, Float, Some(2), DeclSource::Inline), Values::Ints(vec![0, 1])),
            (
                "texname".into(),
                decl(Some(VarClass::Constant), DeclType::String, None, DeclSource::Inline),
                Values::Strings(vec!["a.tex".into()])
            ),
            ("undeclared".into(), None, Values::Ints(vec![1, 2])),
            (
                "uv".into(),
                decl(Some(VarClass::Varying), Float, Some(2), declared_at(2)),
                Values::Ints(vec![1, 2])
            ),
            (
                "P".into(),
                decl(Some(VarClass::Vertex), Point, None, DeclSource::Standard),
                Values::Ints(vec![0, 0, 0])
            ),
        ]
    );
    // The second Surface had a string for a declared float: one error, and
    // the request is dropped.
    assert_eq!(rec.params.len(), 1);
    let diags = rep.take();
    assert_eq!(diags.len(), 1);
    assert_eq!(
        render(&map, &diags[0]),
        "error: parameter `amp` is declared `uniform float` but is given strings\n  \
         --> t.rib:4:19\n  |\n1 | Declare \"amp\" \"uniform float\"\n  | ------- declared here\n  .\n\
         4 | Surface \"s\" \"amp\" [\"x\" \"y\"]\n  |                   ^^^^^^^^^ wrong kind of value\n\n"
    );
    // Declare was passed on, after the dictionary took it.
    assert_eq!(
        rec.declared,
        vec![("amp".to_string(), "uniform float".to_string()), ("uv".into(), "varying float[2]".into())]
    );
}

#[test]
fn declarations_last_for_the_stream_but_inline_ones_do_not() {
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut reader = Reader::new();
    let mut w = RibWriter::default();
    reader.read_bytes("a.rib", b"Declare \"k\" \"color\" Surface \"s\" \"float q\" 1", &map, &mut w, &rep);
    reader.read_bytes("b.rib", b"Surface \"s\" \"k\" [1 2 3] \"q\" 1", &map, &mut w, &rep);
    assert!(rep.take().is_empty());
    assert_eq!(reader.dictionary().get("k").map(|d| d.ty), Some(DeclType::Color));
    assert!(reader.dictionary().get("q").is_none());
    assert_eq!(
        w.text,
        "Declare \"k\" \"color\"\nSurface \"s\" \"float q\" [1]\nSurface \"s\" \"color k\" [1 2 3] \"q\" [1]\n"
    );
}

#[test]
fn a_standard_declaration_the_values_contradict_is_dropped() {
    // `texturename` is a standard string token; a shader may still have a
    // numeric parameter of that name, so the value is kept untyped.
    assert_eq!(clean("Surface \"s\" \"texturename\" 1"), "Surface \"s\" \"texturename\" [1]\n");
}

#[test]
fn written_rib_reads_back_the_same() {
    let text = "Declare \"k\" \"varying color\"\nFormat 2 2 1 Display \"a b.tif\" \"file\" \"rgb\" \"origin\" [1 2]\n\
                WorldBegin Surface \"s\" \"k\" [1 2 3] \"string t\" \"q\\\"uote\\\\\" \"float f\" [1e-10 1e20 -0.5]\n\
                Cylinder [1 0 1 360] \"Kd\" 1 PointsPolygons [3] [0 1 2] \"P\" [0 0 0 1 0 0 0 1 0]\nWorldEnd\n";
    let once = clean(text);
    assert_eq!(clean(&once), once);
    assert!(once.contains("\"string t\" [\"q\\\"uote\\\\\"]"), "{once}");
    assert!(once.contains("\"float f\" [1e-10 1e20 -0.5]"), "{once}");
}

#[test]
fn unknown_request_is_a_warning_and_the_rest_is_read() {
    let (out, diags) = read("Format 10 10 1\nSphre 1 -1 1 360\nFrobnicate [1 2] \"x\"\nSphre 2\nSides 1\n");
    assert_eq!(out, "Format 10 10 1\nSides 1\n");
    assert_eq!(
        diags,
        "warning: unknown request `Sphre`; skipping it\n  --> t.rib:2:1\n  |\n2 | Sphre 1 -1 1 360\n  | ^^^^^\n  |\n  \
         = did you mean `Sphere`?\n\n\
         warning: unknown request `Frobnicate`; skipping it\n  --> t.rib:3:1\n  |\n3 | Frobnicate [1 2] \"x\"\n  | ^^^^^^^^^^\n\n"
    );
}

#[test]
fn wrong_argument_count_and_type() {
    let (out, diags) = read("Sphere 1 -1\nFormat \"a\" 2 3\nTranslate 1 2 3 4\nSides 1\n");
    assert_eq!(out, "Sides 1\n");
    assert_eq!(
        diags,
        "error: `Sphere` is missing zmax and thetamax\n  --> t.rib:1:1\n  |\n1 | Sphere 1 -1\n  | ^^^^^^\n  |\n  \
         = usage: Sphere radius zmin zmax thetamax …parameters\n\n\
         error: `Format` expects an integer for xres, not a string\n  --> t.rib:2:8\n  |\n2 | Format \"a\" 2 3\n  |        ^^^\n  |\n  \
         = usage: Format xres yres pixelaspect\n\n\
         error: `Translate` has more arguments than it takes\n  --> t.rib:3:17\n  |\n3 | Translate 1 2 3 4\n  |                 ^\n  |\n  \
         = usage: Translate dx dy dz\n\n"
    );
    let (out, diags) =
        read("Translate\nTransform\nTranslate 1\nConcatTransform 1 2 3 4 5 \"x\"\nTransform 1 2\nSides 1");
    assert_eq!(out, "Sides 1\n");
    let firsts: Vec<&str> = diags.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(
        firsts,
        [
            "error: `Translate` is missing dx, dy and dz",
            "error: `Transform` is missing transform",
            "error: `Translate` is missing dy and dz",
            "error: `ConcatTransform` expects a number for transform, not a string",
            "error: `Transform` is missing transform",
        ]
    );
    let (_, diags) = read("ScreenWindow [1 2 3]\nSphere 1 -1 \"a\" 1\nColor \"red\"\nPolygon 1 \"P\" [0 0 0]\nSurface \"s\" \"Kd\"");
    let firsts: Vec<&str> = diags.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(
        firsts,
        [
            "error: `ScreenWindow` expects 4 numbers (left right bottom top), but this array has 3 numbers",
            "error: `Sphere` expects a number for zmax, not a string",
            "error: `Color` expects numbers for color, not a string",
            "error: `Polygon` expects a parameter name (a string) here, not a number",
            "error: parameter `Kd` has no value",
        ]
    );
}

#[test]
fn syntax_error_points_at_the_culprit() {
    let (out, diags) = read("WorldBegin\nTranslate 1 2 3]\nPolygon \"P\" [0 0 0 1 \"a\" 0]\nWorldEnd\n");
    assert_eq!(out, "WorldBegin\nWorldEnd\n");
    assert_eq!(
        diags,
        "error: this `]` has no matching `[`\n  --> t.rib:2:16\n  |\n2 | Translate 1 2 3]\n  |                ^ unmatched\n\n\
         error: an array holds numbers or strings, not both\n  --> t.rib:3:22\n  |\n3 | Polygon \"P\" [0 0 0 1 \"a\" 0]\n  |                      ^^^ does not match the first element\n\n"
    );
}

#[test]
fn one_mistake_one_error() {
    // A missing `]` is reported once, and the next request is still read.
    let (out, diags) =
        read("Polygon \"P\" [0 0 0 1 0 0 1 1 0\nSphere 1 -1 1 360 \"Cs\" [1 0 0 \"Kd\" 0.5\nSides 2");
    assert_eq!(out, "Sides 2\n");
    assert_eq!(diags.matches("error:").count(), 2, "{diags}");
    assert!(
        diags.starts_with("error: this array is not closed before `Sphere`\n  --> t.rib:1:13\n"),
        "{diags}"
    );
    // Junk between requests is one error until the next request.
    let (out, diags) = read("Sides 1\n} } 1 2 \"x\" [\nSides 2\n");
    assert_eq!(out, "Sides 2\n");
    assert_eq!(diags.matches("error:").count(), 1, "{diags}");
    // Numbers RenderMan cannot use.
    let (out, diags) = read("Rotate NaN 0 1 0\nSides 2");
    assert_eq!(out, "Sides 2\n");
    assert_eq!(
        diags,
        "error: `NaN` is not a number RenderMan can use\n  --> t.rib:1:8\n  |\n1 | Rotate NaN 0 1 0\n  |        ^^^ not finite\n\n"
    );
}

#[test]
fn a_request_of_no_arguments_is_carried_out_despite_extra_ones() {
    // `Translate` lost before its numbers: one error, and the block still
    // begins (it used to be skipped, so its `AttributeEnd` was a second).
    let (out, diags) = read("AttributeBegin\n  -1.4 0 0\n  Sides 1\nAttributeEnd\n");
    assert_eq!(out, "AttributeBegin\nSides 1\nAttributeEnd\n");
    assert_eq!(diags.matches("error:").count(), 1, "{diags}");
    assert!(
        diags.starts_with("error: `AttributeBegin` has more arguments than it takes\n  --> t.rib:2:3\n"),
        "{diags}"
    );
    // A request with arguments of its own is still refused with extras.
    let (out, _) = read("Sides 1 2\n");
    assert_eq!(out, "");
}

#[test]
fn a_stray_word_inside_an_array_is_one_error() {
    // `e0` for `0`: the array goes on to its `]` (it used to end the array
    // there, and `e0` became an unknown request and `]` an unmatched one).
    let (out, diags) = read("Sides 1\nPoints \"P\" [0 0 0 e0 1 0] \"constantwidth\" [0.1]\nSides 2\n");
    assert_eq!(out, "Sides 1\nSides 2\n");
    assert_eq!(
        diags,
        "error: `e0` is not a number or a string\n  --> t.rib:2:19\n  |\n2 | Points \"P\" [0 0 0 e0 1 0] \"constantwidth\" [0.1]\n  |                   ^^ in this array\n\n"
    );
    // A request, or a word at the start of a line, is where `]` was lost.
    let (out, diags) = read("Points \"P\" [0 0 0 1 0 0\nTrnslate 1 0 0\nSides 2 Points \"P\" [0 0 0 Sides 1");
    assert_eq!(out, "Sides 2\nSides 1\n");
    assert!(diags.starts_with("error: this array is not closed before `Trnslate`\n"), "{diags}");
    assert!(diags.contains("error: this array is not closed before `Sides`\n"), "{diags}");
}

#[test]
fn truncated_files_are_one_error() {
    let (out, diags) = read("Sides 1\nPolygon \"P\" [0 0 0 1 0");
    assert_eq!(out, "Sides 1\n");
    assert_eq!(
        diags,
        "error: this array is not closed before the end of the file\n  --> t.rib:2:13\n  |\n2 | Polygon \"P\" [0 0 0 1 0\n  |             ^ array starts here\n\n"
    );
    let (out, diags) = read("Sides 1\nSurface \"plas");
    assert_eq!(out, "Sides 1\n");
    assert_eq!(
        diags,
        "error: this string is not closed before the end of the file\n  --> t.rib:2:9\n  |\n2 | Surface \"plas\n  |         ^ string starts here\n\n"
    );
}

#[test]
fn bad_declare_is_reported_at_the_declaration() {
    let (out, diags) = read("Declare \"k\" \"varying colour\"\nSurface \"s\" \"k\" 1");
    assert_eq!(out, "Surface \"s\" \"k\" [1]\n");
    assert_eq!(
        diags,
        "error: `colour` is not a type, in the declaration `varying colour`\n  --> t.rib:1:13\n  |\n1 | Declare \"k\" \"varying colour\"\n  |             ^^^^^^^^^^^^^^^^\n\n"
    );
}

#[test]
fn missing_file_is_reported() {
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut w = RibWriter::default();
    let r = sheen_rib::read_file(std::path::Path::new("/nonexistent/scene.rib"), &map, &mut w, &rep);
    assert!(r.is_none());
    let d = rep.take();
    assert_eq!(d.len(), 1);
    assert!(d[0].message.starts_with("cannot read `/nonexistent/scene.rib`: "), "{}", d[0].message);
}

#[test]
fn argument_spans_are_passed_on() {
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut rec = Recorder::default();
    read_bytes("t.rib", b"Format 64 48 1\nSphere [1 -1 1 360]", &map, &mut rec, &rep);
    let locs: Vec<Vec<String>> =
        rec.locs.iter().map(|spans| spans.iter().map(|s| map.location(*s)).collect()).collect();
    assert_eq!(
        locs,
        [vec!["t.rib:1:1", "t.rib:1:8", "t.rib:1:11", "t.rib:1:14"], vec!["t.rib:2:1", "t.rib:2:8"]]
    );
}

#[test]
fn positions_stay_exact_after_bytes_that_are_not_utf8() {
    let (_, diags) = read_named("t.rib", b"# caf\xe9 \xff\xfe\nSphere 1 -1\n");
    assert_eq!(
        diags,
        "error: `Sphere` is missing zmax and thetamax\n  --> t.rib:2:1\n  |\n2 | Sphere 1 -1\n  | ^^^^^^\n  |\n  \
         = usage: Sphere radius zmin zmax thetamax \u{2026}parameters\n\n"
    );
    let (_, diags) = read_named("t.rib", b"Surface \"a\xe9\" 1 Sides 7 8");
    assert!(diags.contains("--> t.rib:1:14\n") && diags.contains("--> t.rib:1:24\n"), "{diags}");
}

/// One of every request of rib.md §12 (and the renderer-specific ones).
const EVERY_REQUEST: &str = r#"version 3.03
Declare "k" "uniform color"
ErrorHandler "print"
Option "searchpath" "archive" ["a:&"]
Format 64 48 1 FrameAspectRatio 1.333 ScreenWindow -1 1 -0.75 0.75 CropWindow 0 1 0 1
Projection "perspective" "fov" [40] Clipping 0.1 1000 ClippingPlane 0 0 1 0 0 -1
DepthOfField 8 0.05 5 DepthOfField Shutter 0 1 PixelVariance 0.01 PixelSamples 2 2
PixelFilter "gaussian" 2 2 Exposure 1 2.2 Imager "background" "background" [1 1 1]
Quantize "rgba" 255 0 255 0.5 Quantize "z" 0 0 0 0 Display "out.tif" "file" "rgba" "quantize" [0 255 0 255]
Hider "hidden" "jitter" [1] "depthfilter" "min" ColorSamples [1 0 0 0 1 0 0 0 1] [1 0 0 0 1 0 0 0 1]
RelativeDetail 1 MakeTexture "a.tif" "a.tex" "periodic" "clamp" "gaussian" 2 2 "float fov" [90]
MakeBump "b.tif" "b.tex" "black" "black" "box" 1 1
MakeLatLongEnvironment "l.tif" "l.env" "gaussian" 2 2
MakeCubeFaceEnvironment "px" "nx" "py" "ny" "pz" "nz" "c.env" 95 "gaussian" 2 2
MakeShadow "z.zfile" "z.shd" MakeOcclusion ["o1.z" "o2.z"] "o.occ"
FrameBegin 1
WorldBegin
IfBegin "$user:pass == 'beauty'" ElseIf "$Frame > 1" Else IfEnd
ResourceBegin Resource "r" "attributes" "string operation" ["save"] ResourceEnd
AttributeBegin TransformBegin SolidBegin "union" SolidEnd TransformEnd AttributeEnd
ObjectBegin 1 Sphere 1 -1 1 360 ObjectEnd ObjectInstance 1 ObjectBegin "named" ObjectEnd ObjectInstance "named"
MotionBegin [0 0.5 1] Translate 0 0 0 Translate 1 0 0 Translate 2 0 0 MotionEnd
ArchiveBegin "arch" "string note" ["x"] ArchiveEnd ReadArchive "arch"
Attribute "identifier" "name" ["x"] Color [1 0 0] Opacity [1 1 1] TextureCoordinates 0 0 1 0 0 1 1 1
LightSource "pointlight" 1 "from" [0 0 0] AreaLightSource "arealight" "lamp" Illuminate 1 1 Illuminate "lamp" 0
Surface "plastic" "k" [1 0 0] Displacement "bumpy" Atmosphere "fog" Interior "water" Exterior "air"
ShaderLayer "surface" "plastic" "base" ConnectShaderLayers "surface" "a" "Ci" "b" "Cin"
ShadingRate 1 ShadingInterpolation "smooth" Matte 0 Bound [-1 1 -1 1 -1 1] Detail [-1 1 -1 1 -1 1]
DetailRange 0 0 10 20 GeometricApproximation "flatness" 0.5 Orientation "rh" ReverseOrientation Sides 1
Basis "catmull-rom" 1 [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] 4
TrimCurve [1] [2] [0 0 1 1] [0] [1] [2] [0 1] [0 1] [1 1]
Identity Transform [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] ConcatTransform [1 0 0 0 0 1 0 0 0 0 1 0 1 2 3 1]
Perspective 60 Translate 1 2 3 Rotate 30 0 1 0 Scale 1 2 3 Skew 30 0 1 0 1 0 0
CoordinateSystem "c" ScopedCoordinateSystem "s" CoordSysTransform "c"
Polygon "P" [0 0 0 1 0 0 1 1 0] GeneralPolygon [3] "P" [0 0 0 1 0 0 1 1 0]
PointsPolygons [3] [0 1 2] "P" [0 0 0 1 0 0 1 1 0] PointsGeneralPolygons [1] [3] [0 1 2] "P" [0 0 0 1 0 0 1 1 0]
Patch "bilinear" "P" [0 0 0 1 0 0 0 1 0 1 1 0] PatchMesh "bilinear" 2 "nonperiodic" 2 "nonperiodic" "Pz" [0 0 0 0]
NuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "Pw" [0 0 0 1 1 0 0 1 0 1 0 1 1 1 0 1]
SubdivisionMesh "catmull-clark" [3] [0 1 2] ["interpolateboundary"] [0 0] [] [] "P" [0 0 0 1 0 0 1 1 0]
Sphere 1 -1 1 360 Cone 1 1 360 Cylinder 1 0 1 360 Hyperboloid 1 0 0 1 1 1 360 Paraboloid 1 0 1 360
Disk 0 1 360 Torus 1 0.25 0 360 360 Points "P" [0 0 0] "constantwidth" [0.1]
Curves "cubic" [4] "nonperiodic" "P" [0 0 0 1 0 0 2 0 0 3 0 0]
Blobby 1 [1000 0] [1] [] Procedural "DelayedReadArchive" ["x.rib"] [-1 1 -1 1 -1 1] Geometry "teapot"
Bxdf "PxrDiffuse" "d" "color diffuseColor" [1 0 0] DisplayChannel "color Ci"
WorldEnd
FrameEnd
"#;

#[test]
fn every_request_reads_cleanly_and_round_trips() {
    let once = clean(EVERY_REQUEST);
    assert_eq!(clean(&once), once);
    let lines: Vec<&str> = once.lines().collect();
    let requests = EVERY_REQUEST
        .split_whitespace()
        .filter(|w| w.chars().next().is_some_and(|c| c.is_ascii_uppercase()) && !w.contains('"'))
        .count();
    // One line per request, version included.
    assert_eq!(lines.len(), requests + 1, "{once}");
    for line in [
        "DepthOfField 8 0.05 5",
        "DepthOfField",
        "MotionBegin [0 0.5 1]",
        "Basis \"catmull-rom\" 1 [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] 4",
        "Skew 30 0 1 0 1 0 0",
        "Hyperboloid 1 0 0 1 1 1 360",
        "MakeCubeFaceEnvironment \"px\" \"nx\" \"py\" \"ny\" \"pz\" \"nz\" \"c.env\" 95 \"gaussian\" 2 2",
        "MakeOcclusion [\"o1.z\" \"o2.z\"] \"o.occ\"",
        "ObjectInstance \"named\"",
        "Procedural \"DelayedReadArchive\" [\"x.rib\"] [-1 1 -1 1 -1 1]",
        "Bxdf \"PxrDiffuse\" \"d\" \"color diffuseColor\" [1 0 0]",
        "IfBegin \"$user:pass == 'beauty'\"",
        "Surface \"plastic\" \"uniform color k\" [1 0 0]",
    ] {
        assert!(lines.contains(&line), "missing {line:?} in\n{once}");
    }
}

#[test]
fn procedural2_delayed_archives_read_as_delayed_archives() {
    // RenderMan for Maya 20 writes its geometry so.
    let (out, diags) = read(
        "Procedural2 \"DelayedReadArchive2\" \"SimpleBound\" \"string filename\" [\"a.rib\"] \
         \"float[6] bound\" [-1 1 -2 2 -3 3]\n\
         Procedural2 \"DelayedReadArchive2\" \"SimpleBound\" \"string filename\" [\"b.rib\"]\n\
         Procedural2 \"DynamicLoad\" \"SimpleBound\" \"string dsoname\" [\"x.so\"]\n\
         Procedural2 \"DynamicLoad\" \"SimpleBound\" \"string dsoname\" [\"y.so\"]\n",
    );
    assert_eq!(
        out.lines().filter(|l| l.starts_with("Procedural")).collect::<Vec<_>>(),
        [
            "Procedural \"DelayedReadArchive\" [\"a.rib\"] [-1 1 -2 2 -3 3]",
            "Procedural \"DelayedReadArchive\" [\"b.rib\"] [-1e30 1e30 -1e30 1e30 -1e30 1e30]",
        ]
    );
    // Other generators are ignored, with one warning.
    assert_eq!(
        diags,
        "warning: `Procedural2` generator `DynamicLoad` is not supported (only \"DelayedReadArchive2\"); \
         ignoring it\n  --> t.rib:3:13\n  |\n3 | Procedural2 \"DynamicLoad\" \"SimpleBound\" \"string dsoname\" \
         [\"x.so\"]\n  |             ^^^^^^^^^^^^^\n\n"
    );
}
