//! Transforms, named spaces, attributes and options (rib.md §3, §6, §7):
//! what each request leaves in the frame.

mod common;

use common::{frame, run};
use sheen_math::{Color, Matrix, Vec3};
use sheen_rsl::ParamValue;
use sheen_scene::*;

fn assert_maps(m: &Matrix, from: [f32; 3], to: [f32; 3]) {
    let got = m.transform_point(Vec3::from_array(from)).to_array();
    assert!(got.iter().zip(to).all(|(a, b)| (a - b).abs() < 1e-5), "{from:?} went to {got:?}, not {to:?}");
}

/// The object→world matrix of the one sphere after `transforms`.
fn placed(transforms: &str) -> Matrix {
    frame(&format!("WorldBegin {transforms} Sphere 1 -1 1 360 WorldEnd")).primitives[0].object_to_world
}

fn attributes(body: &str) -> std::sync::Arc<Attributes> {
    frame(&format!("WorldBegin {body} Sphere 1 -1 1 360 WorldEnd")).primitives[0].attributes.clone()
}

fn options(before_world: &str) -> Options {
    frame(&format!("{before_world} WorldBegin WorldEnd")).options
}

/// The first line of the diagnostics of `text`.
fn first_diagnostic(text: &str) -> String {
    run(text).1.lines().next().unwrap_or_default().to_string()
}

#[test]
fn perspective_is_the_prman_matrix() {
    // t = tan(45°) = 1: (x, y, z) → (x, y, z·t) / (z·t) in homogeneous form.
    let m = placed("Perspective 90");
    assert_maps(&m, [2.0, 4.0, 2.0], [1.0, 2.0, 1.0 - 1.0 / 2.0]);
    let t = (30f32).to_radians().tan();
    let m = placed("Perspective 60");
    let p = m.transform_point(Vec3::new(1.0, 1.0, 4.0));
    assert!((p.x - 1.0 / (4.0 * t)).abs() < 1e-5 && (p.z - (1.0 - 1.0 / 4.0)).abs() < 1e-5, "{p:?}");
    assert_eq!(
        first_diagnostic("WorldBegin Perspective 180 WorldEnd"),
        "error: `Perspective` needs a field of view between 0 and 180 degrees, not 180"
    );
}

#[test]
fn skew_shears_towards_the_second_direction() {
    let m = placed("Skew 45 0 1 0 1 0 0");
    assert_maps(&m, [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]);
    assert_maps(&m, [0.0, 0.0, 3.0], [0.0, 0.0, 3.0]);
    let (frames, diags) = run("WorldBegin Skew 100 0 1 0 1 0 0 Sphere 1 -1 1 360 WorldEnd");
    assert_eq!(frames[0].primitives[0].object_to_world, Matrix::IDENTITY);
    assert!(diags.starts_with("error: `Skew` by 100° would turn the first direction past the second (it must be between -90.0000° and 90.0000°)\n"), "{diags}");
}

#[test]
fn coordinate_systems_scoped_and_placed() {
    let f = frame(
        "Translate 0 0 5 CoordinateSystem \"lens\" WorldBegin Translate 1 0 0 CoordinateSystem \"a\"\n\
         AttributeBegin Translate 0 1 0 ScopedCoordinateSystem \"b\" Identity CoordSysTransform \"b\" Sphere 1 -1 1 360 AttributeEnd\n\
         Identity CoordSysTransform \"a\" Sphere 1 -1 1 360\n\
         CoordSysTransform \"camera\" Sphere 1 -1 1 360 CoordSysTransform \"lens\" Sphere 1 -1 1 360\n\
         CoordSysTransform \"world\" Sphere 1 -1 1 360 WorldEnd",
    );
    let at: Vec<Vec3> = f.primitives.iter().map(|p| p.object_to_world.transform_point(Vec3::ZERO)).collect();
    assert_eq!(
        at,
        [
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 0.0, -5.0),
            Vec3::ZERO,
            Vec3::ZERO
        ]
    );
    let names: Vec<&str> = f.coordinate_systems.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["lens", "a", "b"]);
    // The scoped space ends with its attribute block.
    let (_, diags) = run("WorldBegin AttributeBegin ScopedCoordinateSystem \"b\" AttributeEnd CoordSysTransform \"c\" WorldEnd");
    assert_eq!(diags.lines().next().unwrap(), "error: there is no coordinate system called `c`");
    assert!(diags.contains("= did you mean `b`?"), "{diags}");
    assert_eq!(
        first_diagnostic("CoordSysTransform \"world\""),
        "error: the \"world\" space does not exist before `WorldBegin`"
    );
    assert_eq!(
        first_diagnostic("WorldBegin CoordSysTransform \"raster\" WorldEnd"),
        "error: `CoordSysTransform` cannot place objects in \"raster\" space"
    );
}

#[test]
fn shading_and_geometry_attributes() {
    let a = attributes(
        "Matte 1 Bound [-1 1 -2 2 -3 3] Detail [0 1 0 1 0 1] DetailRange 0 1 10 20\n\
         GeometricApproximation \"flatness\" 0.25 GeometricApproximation \"motionfactor\" 2 GeometricApproximation \"focusfactor\" 3\n\
         ShadingInterpolation \"smooth\" Displacement \"bumpy\" Atmosphere \"fog\" Interior \"fog\" \"distance\" 2 Exterior \"fog\"",
    );
    assert!(a.matte);
    assert_eq!(a.bound, Some([-1.0, 1.0, -2.0, 2.0, -3.0, 3.0]));
    assert_eq!((a.detail, a.detail_range), (Some([0.0, 1.0, 0.0, 1.0, 0.0, 1.0]), [0.0, 1.0, 10.0, 20.0]));
    assert_eq!((a.flatness, a.motion_factor), (0.25, 2.0));
    assert_eq!(a.user, [("geometricapproximation:focusfactor".to_string(), ParamValue::Floats(vec![3.0]))]);
    assert_eq!(a.shading_interpolation, ShadingInterpolation::Smooth);
    let names = [&a.displacement, &a.atmosphere, &a.interior, &a.exterior]
        .map(|s| s.as_ref().unwrap().program.name.clone());
    assert_eq!(names, ["bumpy", "fog", "fog", "fog"]);
    assert_eq!(a.interior.as_ref().unwrap().overrides.len(), 1);
    for (body, message) in [
        ("Bound [1 -1 0 1 0 1]", "error: `Bound` needs xmin xmax ymin ymax zmin zmax, each minimum at most its maximum"),
        ("DetailRange 0 10 1 20", "error: `DetailRange` needs minvisible ≤ lowertransition ≤ uppertransition ≤ maxvisible"),
        ("GeometricApproximation \"flatness\" -1", "error: `GeometricApproximation` value must not be negative, not -1"),
        ("GeometricApproximation \"smoothness\" 1", "warning: unknown geometric approximation `smoothness`; expected \"flatness\", \"motionfactor\" or \"focusfactor\""),
        ("Interior \"plastic\"", "error: `plastic` is a surface shader, but `Interior` needs a volume shader; the object gets none"),
    ] {
        assert_eq!(first_diagnostic(&format!("WorldBegin {body} WorldEnd")), message, "{body}");
    }
}

#[test]
fn area_lights_are_lights() {
    let f = frame(
        "WorldBegin AreaLightSource \"pointlight\" \"panel\" \"intensity\" 3 Sphere 1 -1 1 360\n\
         Illuminate \"panel\" 0 Sphere 1 -1 1 360 WorldEnd",
    );
    assert_eq!(f.lights[0].handle, "panel");
    assert_eq!(
        (f.primitives[0].attributes.lights.clone(), f.primitives[1].attributes.lights.clone()),
        (vec![0], vec![])
    );
}

#[test]
fn named_attributes() {
    let a = attributes(
        "Attribute \"identifier\" \"name\" \"ball\" \"shadinggroup\" \"g\"\n\
         Attribute \"displacementbound\" \"sphere\" [0.5] \"coordinatesystem\" \"shader\"\n\
         Attribute \"user\" \"float level\" [2] \"string pass\" \"beauty\"\n\
         Attribute \"visibility\" \"integer camera\" [0] Attribute \"user\" \"level\" 3",
    );
    assert_eq!(a.identifier.as_deref(), Some("ball"));
    assert_eq!(a.displacement_bound, Some((0.5, "shader".to_string())));
    let user: Vec<(&str, &ParamValue)> = a.user.iter().map(|(k, v)| (k.as_str(), v)).collect();
    assert_eq!(
        user,
        [
            ("identifier:shadinggroup", &ParamValue::Strings(vec!["g".into()])),
            ("user:level", &ParamValue::Floats(vec![3.0])),
            ("user:pass", &ParamValue::Strings(vec!["beauty".into()])),
            ("visibility:camera", &ParamValue::Floats(vec![0.0])),
        ]
    );
    // The radius alone keeps the default space.
    assert_eq!(
        attributes("Attribute \"displacementbound\" \"sphere\" 2").displacement_bound,
        Some((2.0, "object".into()))
    );
    // PRMan 3's spelling, as the RenderMan Companion's scenes write it.
    assert_eq!(
        attributes("Attribute \"bound\" \"displacement\" 0.1").displacement_bound,
        Some((0.1, "object".into()))
    );
    for (body, message) in [
        ("Attribute \"identifier\" \"name\" 3", "error: `identifier` `name` needs one string"),
        (
            "Attribute \"displacementbound\" \"sphere\" [-1]",
            "error: `displacementbound` `sphere` needs one number, not negative",
        ),
        (
            "Attribute \"trimcurve\" \"sense\" \"left\"",
            "error: `trimcurve` `sense` needs \"inside\" or \"outside\"",
        ),
        ("Attribute \"user\" \"float level\" [1 2]", "error: `float level` needs 1 number, but 2 were given"),
        (
            "Attribute \"user\" \"color tint\" \"red\"",
            "error: parameter `tint` is declared `color` but is given strings",
        ),
    ] {
        assert_eq!(first_diagnostic(&format!("WorldBegin {body} WorldEnd")), message, "{body}");
    }
}

#[test]
fn named_options() {
    let o = options(
        "Option \"limits\" \"texturememory\" [8192] \"zthreshold\" [0.5 0.5 0.5] \"othermemory\" 3\n\
         Option \"shadow\" \"bias\" 0.25 Option \"user\" \"string pass\" \"shadow\" Option \"statistics\" \"endofframe\" 1",
    );
    assert_eq!((o.texture_memory, o.z_threshold, o.shadow_bias), (8192, Color::grey(0.5), 0.25));
    let user: Vec<&str> = o.user.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(user, ["limits:othermemory", "user:pass", "statistics:endofframe"]);
    for (text, message) in [
        (
            "Option \"limits\" \"texturememory\" [0]",
            "error: `limits` `texturememory` needs a positive integer (kilobytes)",
        ),
        (
            "Option \"limits\" \"zthreshold\" [2 0 0]",
            "error: `limits` `zthreshold` needs a colour with components from 0 to 1",
        ),
        ("Option \"shadow\" \"bias\" \"x\"", "error: `shadow` `bias` needs one number"),
        (
            "WorldBegin Option \"user\" \"x\" 1 WorldEnd",
            "error: `Option` is an option and cannot change inside a world block; ignoring it",
        ),
    ] {
        assert_eq!(first_diagnostic(text), message, "{text}");
    }
}

#[test]
fn quantize_names_an_output_variable_too() {
    // Aqsis's AOV example quantizes its "Cs" display so.
    let (frames, diags) =
        run("Quantize \"Cs\" 255 0 255 0 Quantize \"float myval\" 1023 0 1023 0.5 WorldBegin WorldEnd");
    assert_eq!(diags, "");
    let q = |one: f32, dither: f32| Quantize { one, min: 0.0, max: one, dither };
    assert_eq!(
        frames[0].options.aov_quantize,
        [("Cs".to_string(), q(255.0, 0.0)), ("myval".to_string(), q(1023.0, 0.5))]
    );
    assert_eq!(
        first_diagnostic("Quantize \"no such\" 255 0 255 0"),
        "warning: unknown quantizer `no such`; expected \"rgba\", \"z\" or an output variable's name"
    );
}

#[test]
fn search_path_variables_are_user_options_first() {
    // RenderMan for Maya sets `Option "user" "string RMSPROJ"` and then
    // writes `${RMSPROJ}` into its search paths.
    let o = options(
        "Option \"user\" \"string PROJ\" [\"/jobs/a/\"] \"float N\" [2]\n\
         Option \"searchpath\" \"string shader\" [\"${PROJ}shaders:$PROJ/more:${N}x:${SHEEN_UNSET_VARIABLE_2718}y:@\"]",
    );
    // A user value that is not one string, or a name nobody set, is the
    // environment's (here: nothing).
    assert_eq!(o.search_paths.get("shader"), "/jobs/a/shaders:/jobs/a//more:x:y:@");
}

/// Aqsis's own examples set the `Imager` inside the world block, where
/// Aqsis applies it to the frame: so does Sheen, with a warning (it was an
/// error, and the image had no background).
#[test]
fn an_imager_inside_the_world_applies_to_its_frame_with_a_warning() {
    let (frames, diags) = run("WorldBegin\nImager \"background\" \"color background\" [1 1 1]\nWorldEnd\n");
    assert_eq!(
        diags,
        "warning: `Imager` is an option and belongs before `WorldBegin`; it applies to this frame all the same
  --> t.rib:2:1
  |
1 | WorldBegin
  | ---------- the world block begins here
2 | Imager \"background\" \"color background\" [1 1 1]
  | ^^^^^^

"
    );
    assert_eq!(frames[0].options.imager.as_ref().map(|i| i.program.name.as_str()), Some("background"));
}

/// The same for `Display`: peers give the frame a display set inside the
/// world; so does Sheen, with a warning (it was an error, and the frame
/// kept its earlier display).
#[test]
fn a_display_inside_the_world_applies_to_its_frame_with_a_warning() {
    let (frames, diags) = run(
        "Display \"a.tif\" \"file\" \"rgba\"\nWorldBegin\nDisplay \"b.tif\" \"file\" \"rgb\"\nWorldEnd\n",
    );
    assert_eq!(
        diags,
        "warning: `Display` is an option and belongs before `WorldBegin`; it applies to this frame all the same
  --> t.rib:3:1
  |
2 | WorldBegin
  | ---------- the world block begins here
3 | Display \"b.tif\" \"file\" \"rgb\"
  | ^^^^^^^

"
    );
    let names: Vec<(&str, &str)> =
        frames[0].options.displays.iter().map(|d| (d.name.as_str(), d.mode.as_str())).collect();
    assert_eq!(names, [("b.tif", "rgb")]);
    // `+` adds to the frame's displays instead.
    let (frames, _) =
        run("Display \"a.tif\" \"file\" \"rgba\" WorldBegin Display \"+b.tif\" \"file\" \"rgb\" WorldEnd");
    let names: Vec<&str> = frames[0].options.displays.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(names, ["a.tif", "b.tif"]);
}

/// C's spelling of an array declaration, which the peers read, is read
/// the same with a warning.
#[test]
fn an_array_length_after_the_name_is_read_with_a_warning() {
    let (frames, diags) =
        run("WorldBegin\nAttribute \"user\" \"float filterwidth[2]\" [1 2]\nSphere 1 -1 1 360\nWorldEnd\n");
    assert_eq!(
        diags,
        "warning: `float filterwidth[2]` puts the array length after the name; read as `float[2] filterwidth`
  --> t.rib:2:18
  |
2 | Attribute \"user\" \"float filterwidth[2]\" [1 2]
  |                  ^^^^^^^^^^^^^^^^^^^^^^

"
    );
    let user = &frames[0].primitives[0].attributes.user;
    let value = user.iter().find(|(n, _)| n == "user:filterwidth").map(|(_, v)| format!("{v:?}"));
    assert_eq!(value, Some(format!("{:?}", ParamValue::Floats(vec![1.0, 2.0]))));
}

#[test]
fn the_background_imager_takes_prmans_color_and_alpha() {
    // RenderMan for Maya writes PRMan's parameter names; RSL cannot call a
    // parameter `color`, so they bind to `background` and `bgalpha`.
    let (frames, diags) =
        run("Imager \"background\" \"color color\" [0.25 0.5 1] \"float alpha\" [0] WorldBegin WorldEnd");
    assert_eq!(diags, "");
    let imager = frames[0].options.imager.clone().unwrap();
    let bound: Vec<(&str, &ParamValue)> =
        imager.overrides.iter().map(|o| (imager.program.params[o.index].name.as_str(), &o.value)).collect();
    assert_eq!(
        bound,
        [
            ("background", &ParamValue::Floats(vec![0.25, 0.5, 1.0])),
            ("bgalpha", &ParamValue::Floats(vec![0.0]))
        ]
    );
}

#[test]
fn the_background_imager_takes_aqsis_bgcolor() {
    // Aqsis's `background` imager names its colour `bgcolor`; scenes
    // exported for Aqsis (ShortWave's blobby examples) set it so.
    let (frames, diags) =
        run("Imager \"background\" \"color bgcolor\" [0.627451 0.627451 0.627451] WorldBegin WorldEnd");
    assert_eq!(diags, "");
    let imager = frames[0].options.imager.clone().unwrap();
    let bound: Vec<(&str, &ParamValue)> =
        imager.overrides.iter().map(|o| (imager.program.params[o.index].name.as_str(), &o.value)).collect();
    assert_eq!(bound, [("background", &ParamValue::Floats(vec![0.627451, 0.627451, 0.627451]))]);
}

#[test]
fn camera_and_display_options() {
    let o = options(
        "Shutter 0.25 0.75 DepthOfField 8 0.1 5 RelativeDetail 0.5 Quantize \"z\" 65535 0 65535 0\n\
         ClippingPlane 0 0 1 0 0 -1 Hider \"hidden\" \"depthfilter\" \"midpoint\" \"jitter\" [0] Imager \"background\" \"background\" [1 0 0]",
    );
    assert_eq!((o.shutter, o.depth_of_field, o.relative_detail), ((0.25, 0.75), Some((8.0, 0.1, 5.0)), 0.5));
    assert_eq!(o.depth_quantize, Quantize { one: 65535.0, min: 0.0, max: 65535.0, dither: 0.0 });
    assert_eq!(o.quantize, Options::default().quantize);
    assert_eq!(o.clipping_planes, [(Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, -1.0))]);
    assert_eq!((o.depth_filter.as_str(), o.jitter), ("midpoint", false));
    assert_eq!(o.imager.as_ref().unwrap().program.name, "background");
    // A clipping plane is given in the current space.
    assert_eq!(
        options("Translate 0 0 2 ClippingPlane 0 0 1 0 0 -1").clipping_planes[0].0,
        Vec3::new(0.0, 0.0, 3.0)
    );
    // DepthOfField without arguments turns it off.
    assert_eq!(options("DepthOfField 8 0.1 5 DepthOfField").depth_of_field, None);
    let o = options(
        "Display \"a.tif\" \"tiff\" \"rgba\" \"quantize\" [0 255 0 255] \"dither\" 0.5 \"exposure\" [1 2.2]",
    );
    let d = &o.displays[0];
    assert_eq!(
        (d.quantize, d.dither, d.exposure),
        (Some([0.0, 255.0, 0.0, 255.0]), Some(0.5), Some((1.0, 2.2)))
    );
    for (text, message) in [
        ("Shutter 1 0", "error: `Shutter` closes (0) before it opens (1)"),
        (
            "DepthOfField 0 1 1",
            "error: `DepthOfField` fstop, focal length and focal distance must all be positive",
        ),
        ("DepthOfField 1 2", "error: `DepthOfField` is missing focaldistance"),
        ("RelativeDetail -1", "error: `RelativeDetail` must not be negative, not -1"),
        (
            "Hider \"hidden\" \"depthfilter\" \"closest\"",
            "error: `depthfilter` needs one of \"min\", \"max\", \"average\" or \"midpoint\"",
        ),
        ("Hider \"paint\"", "warning: hider `paint` is not supported; using \"hidden\""),
        (
            "ColorSamples [1 0 0 0 1 0] [1 0 0 1 0 0]",
            "warning: `ColorSamples` with 2 samples is not supported; colours keep 3 components (RGB)",
        ),
        (
            "ColorSamples [1 0 0] [1 0]",
            "error: `ColorSamples` needs two matrices of n × 3 numbers each, not 3 and 2",
        ),
        ("ClippingPlane 0 0 0 0 0 0", "error: `ClippingPlane` has a zero normal"),
        (
            "Display \"a.tif\" \"tiff\" \"rgb\" \"quantize\" [0 255]",
            "error: `Display` `quantize` needs 4 numbers (zero one min max)",
        ),
    ] {
        assert_eq!(first_diagnostic(text), message, "{text}");
    }
}

#[test]
fn the_null_hider_makes_no_frame() {
    let (frames, diags) = run("Hider \"null\" WorldBegin Sphere 1 -1 1 360 WorldEnd FrameBegin 2 Hider \"hidden\" WorldBegin WorldEnd FrameEnd");
    assert_eq!(diags, "");
    assert_eq!(frames.iter().map(|f| f.number).collect::<Vec<_>>(), [Some(2)]);
}

#[test]
fn resources_and_renderer_specific_requests_are_one_warning_each() {
    let (_, diags) = run(
        "MakeTexture \"a.tif\" \"a.tex\" \"periodic\" \"periodic\" \"box\" 1 1 MakeTexture \"b.tif\" \"b.tex\" \"periodic\" \"periodic\" \"box\" 1 1\n\
         MakeShadow \"z.z\" \"z.shd\" ResourceBegin ResourceEnd WorldBegin Bxdf \"PxrDiffuse\" \"d\" Bxdf \"PxrDiffuse\" \"e\" WorldEnd",
    );
    let warnings: Vec<&str> = diags.lines().filter(|l| l.starts_with("warning")).collect();
    assert_eq!(
        warnings,
        [
            "warning: `MakeTexture` is not supported yet; ignoring it",
            "warning: `MakeShadow` is not supported yet; ignoring it",
            "warning: `ResourceBegin` is not supported yet; ignoring it",
            "warning: `ResourceEnd` is not supported yet; ignoring it",
            "warning: `Bxdf` is not supported yet; ignoring it",
        ]
    );
}

/// A texture stage that keeps what it is asked for.
#[derive(Default)]
struct Made(Vec<String>);

impl Resources for Made {
    fn make(
        &mut self,
        request: &sheen_rib::Make,
        params: &sheen_rib::ParamList,
        _: sheen_rib::Loc,
        _: &dyn sheen_diag::Reporter,
    ) {
        self.0.push(format!("{} {}", request.request_name(), params.list.len()));
    }
}

#[test]
fn a_texture_stage_receives_the_make_requests() {
    let map = sheen_diag::SourceMap::new();
    let rep = sheen_diag::CollectingReporter::default();
    let (mut loader, mut frames, mut made) = (common::TestLoader::default(), Vec::new(), Made::default());
    {
        let mut scene = Scene::new(&map, &rep, &mut loader, &mut frames).with_resources(&mut made);
        let text = "MakeLatLongEnvironment \"sky.tif\" \"sky.env\" \"gaussian\" 2 2 \"string compression\" \"lzw\"\n\
                    WorldBegin MakeShadow \"z\" \"s\" WorldEnd";
        sheen_rib::read_bytes("t.rib", text.as_bytes(), &map, &mut scene, &rep);
        scene.finish();
    }
    assert_eq!(made.0, ["MakeLatLongEnvironment 1"]);
    let diags = rep.take();
    assert_eq!(diags.len(), 1);
    assert_eq!(
        diags[0].message,
        "`MakeShadow` is an option and cannot change inside a world block; ignoring it"
    );
}

/// PRMan 19's `Light "shader" "handle"` (its RIS lights) declares a light
/// Sheen leaves out, with one warning; `Illuminate` of that handle then
/// says nothing more, as for a light whose shader was not found.
#[test]
fn illuminate_of_a_prman_light_request_adds_no_error() {
    let (_, diags) = run("WorldBegin\nLight \"PxrRectLight\" \"key\" \"float intensity\" [1]\nIlluminate \"key\" 1\nIlluminate \"kye\" 1\nWorldEnd\n");
    assert_eq!(
        diags,
        "warning: `Light` is not supported yet; ignoring it
  --> t.rib:2:1
  |
2 | Light \"PxrRectLight\" \"key\" \"float intensity\" [1]
  | ^^^^^
  |
  = later `Light` requests are ignored without a warning

error: there is no light with handle `kye`
  --> t.rib:4:12
  |
4 | Illuminate \"kye\" 1
  |            ^^^^^

"
    );
}

/// What exporters write and the peers pass over: a negative displacement
/// bound (read as its size), `eyesplits` 0 (no eye splits, as in Aqsis),
/// and a declaration with no type (Liquid's `Declare "cubic" ""`).
#[test]
fn a_negative_bound_eyesplits_0_and_an_empty_declaration_are_read() {
    let (frames, diags) = run("Option \"limits\" \"eyesplits\" [0]\nDeclare \"cubic\" \"\"\nWorldBegin\nAttribute \"bound\" \"displacement\" [-2]\nSphere 1 -1 1 360\nWorldEnd\n");
    assert_eq!(
        diags,
        "warning: this declaration of `cubic` gives no type; ignoring it
  --> t.rib:2:17
  |
2 | Declare \"cubic\" \"\"
  |                 ^^

warning: a displacement bound is a distance; read as 2
  --> t.rib:4:34
  |
4 | Attribute \"bound\" \"displacement\" [-2]
  |                                  ^^^^

"
    );
    assert_eq!(frames[0].options.eye_splits, 0);
    let (r, _) = frames[0].primitives[0].attributes.displacement_bound.clone().expect("a bound");
    assert_eq!(r, 2.0);
    let (_, diags) = run("Option \"limits\" \"eyesplits\" [-1]\nWorldBegin\nWorldEnd\n");
    assert!(diags.starts_with("error: `limits` `eyesplits` needs a whole number, 0 or more\n"), "{diags}");
}
