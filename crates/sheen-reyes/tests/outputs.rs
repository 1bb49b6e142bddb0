//! Output variables, depth and displacement against known values: an "N"
//! display of the closed-form sphere holds its analytic normal, a "z"
//! display its analytic depth, a shader's output parameter its value; the
//! depth filters pick the surfaces they name; displacement bounds keep
//! displaced micropolygons; one-sided grids facing away are culled before
//! their surface shader runs.

use sheen_diag::{CollectingReporter, Diagnostic, SourceMap};
use sheen_math::{Color, Matrix, Vec3};
use sheen_reyes::testing::{pixel_centre, polygon, primitive, sphere_frame, var};
use sheen_reyes::{render, RenderOutput, RenderSettings, RenderedImage};
use sheen_rsl::{CompileOptions, ParamOverride, ParamValue, ValueType};
use sheen_scene::{Attributes, Display, Frame, Quantize, ShaderInstance, ShadingInterpolation, VarClass};
use std::sync::Arc;

fn shader(source: &str) -> Arc<ShaderInstance> {
    let map = SourceMap::new();
    let file = map.add("test.sl", source);
    let (program, diags) = sheen_rsl::compile(&map, file, &CompileOptions::default());
    let program =
        program.unwrap_or_else(|| panic!("{:?}", diags.list.iter().map(|d| &d.message).collect::<Vec<_>>()));
    Arc::new(ShaderInstance { program, overrides: vec![], shader_to_world: Matrix::IDENTITY, source: None })
}

fn display(name: &str, mode: &str) -> Display {
    Display { name: name.into(), driver: "file".into(), mode: mode.into(), ..Default::default() }
}

fn run(frame: &Frame) -> (RenderOutput, Vec<Diagnostic>) {
    let reporter = CollectingReporter::default();
    let out = render(frame, &RenderSettings::default(), &reporter);
    (out, reporter.take())
}

fn messages(d: &[Diagnostic]) -> Vec<String> {
    d.iter().map(|d| format!("{}: {}", d.severity, d.message)).collect()
}

/// The mean over pixels within radius 0.88 of the closed-form sphere of
/// |image channel − expected(x, y, N)| for each channel.
fn closed_form_error(image: &RenderedImage, expected: impl Fn(f32, f32, Vec3) -> Vec<f32>) -> Vec<f32> {
    let mut sum = vec![0.0f64; image.channels as usize];
    let mut count = 0;
    for py in 0..image.height {
        for px in 0..image.width {
            let (x, y) = pixel_centre(px, py, image.width);
            if x * x + y * y > 0.88 * 0.88 {
                continue;
            }
            let n = Vec3::new(x, y, -(1.0 - x * x - y * y).sqrt());
            for (c, want) in expected(x, y, n).into_iter().enumerate() {
                sum[c] += (image.value(px, py, c as u32) - want).abs() as f64;
            }
            count += 1;
        }
    }
    sum.into_iter().map(|s| (s / count as f64) as f32).collect()
}

#[test]
fn globals_depth_and_shader_outputs_hold_their_closed_form_values() {
    let probe = shader(
        "surface probe(output varying float height = 0; output varying color tint = 0) {
             height = ycomp(P);
             tint = color(0.25, 0.5, 0.75);
             Ci = Cs * Os; Oi = Os;
         }",
    );
    let attributes = Attributes {
        surface: Some(probe),
        shading_interpolation: ShadingInterpolation::Smooth,
        ..Attributes::default()
    };
    let mut f = sphere_frame(attributes, vec![]);
    f.options.displays = vec![
        display("n.tif", "normal N"),
        display("z.tif", "z"),
        display("h.tif", "float height"),
        display("t.tif", "tint"),
        display("c.tif", "rgba"),
    ];
    let (out, diags) = run(&f);
    assert!(diags.is_empty(), "{:?}", messages(&diags));
    let [n, z, h, t, c] = &out.images[..] else { panic!("{} images", out.images.len()) };
    assert_eq!(n.channel_names, ["N.x", "N.y", "N.z"]);
    assert_eq!(
        (z.channel_names.as_slice(), h.channel_names.as_slice()),
        (&["Z".to_string()][..], &["height".to_string()][..])
    );
    assert_eq!(t.channels, 3, "the output's type comes from the shader");
    let err = closed_form_error(n, |_, _, n| n.to_array().to_vec());
    eprintln!("N error per channel {err:?}");
    assert!(err.iter().all(|&e| e < 0.005), "{err:?}");
    let err = closed_form_error(z, |_, _, n| vec![1000.0 + n.z]);
    eprintln!("z error {err:?}");
    // Depth is the nearest of the pixel's 16 samples, not the depth at its
    // centre: nearer by up to half a pixel times the slope (1.9 at the
    // rim of the region, 0 at the middle).
    assert!(err[0] < 0.008, "{err:?}");
    assert!((z.value(100, 100, 0) - 999.0).abs() < 1e-3, "{}", z.value(100, 100, 0));
    let err = closed_form_error(h, |_, y, _| vec![y]);
    assert!(err[0] < 0.002, "{err:?}");
    let err = closed_form_error(t, |_, _, _| vec![0.25, 0.5, 0.75]);
    assert!(err.iter().all(|&e| e < 1e-4), "{err:?}");
    // Outside the sphere: no surface, the far clipping plane; and output
    // variables are premultiplied by coverage like colour.
    assert_eq!(z.value(0, 0, 0), 1e38);
    assert_eq!(t.value(0, 0, 0), 0.0);
    let (edge_alpha, edge_tint) = (c.value(100, 9, 3) / 255.0, t.value(100, 9, 1));
    assert!(edge_alpha > 0.05 && edge_alpha < 0.95, "pixel (100, 9) is on the rim: {edge_alpha}");
    assert!((edge_tint - 0.5 * edge_alpha).abs() < 0.01, "{edge_tint} vs {edge_alpha}");
}

/// 40 × 40 pixels over [-2, 2]² orthographic, float output, box 1 1,
/// with these squares (corners ±1) at these depths and opacities.
fn stacked(squares: &[(f32, f32)], depth_filter: &str, z_threshold: f32) -> RenderedImage {
    let prims = squares
        .iter()
        .map(|&(z, o)| {
            let square = polygon(&[[-1.0, -1.0, z], [-1.0, 1.0, z], [1.0, 1.0, z], [1.0, -1.0, z]], vec![]);
            let a = Attributes { opacity: Color::grey(o), ..Attributes::default() };
            primitive(square, a, Matrix::IDENTITY)
        })
        .collect();
    let mut options = sheen_reyes::testing::closed_form_options(40);
    options.screen_window = Some([-2.0, 2.0, -2.0, 2.0]);
    options.quantize = Quantize { one: 0.0, min: 0.0, max: 0.0, dither: 0.0 };
    options.depth_filter = depth_filter.into();
    options.z_threshold = Color::grey(z_threshold);
    options.displays = vec![display("z.tif", "z")];
    let f = sheen_reyes::testing::frame(options, sheen_scene::Projection::Orthographic, prims, vec![]);
    let (mut out, diags) = run(&f);
    assert!(diags.is_empty(), "{:?}", messages(&diags));
    out.images.remove(0)
}

#[test]
fn depth_filters_pick_the_surfaces_they_name() {
    let squares = [(7.0, 1.0), (5.0, 1.0), (9.0, 1.0), (3.0, 0.5)];
    for (filter, threshold, want) in [
        ("min", 1.0, 5.0),
        ("max", 1.0, 9.0),
        ("average", 1.0, 7.0),
        ("midpoint", 1.0, 6.0),
        // The half-transparent square in front counts from zthreshold 0.5.
        ("min", 0.5, 3.0),
        ("midpoint", 0.5, 4.0),
    ] {
        let z = stacked(&squares, filter, threshold);
        for (x, y) in [(12, 12), (20, 20), (27, 27)] {
            assert_eq!(z.value(x, y, 0), want, "{filter} {threshold} at ({x}, {y})");
        }
        assert_eq!(z.value(2, 2, 0), 1e38, "{filter}: nothing there");
    }
    // One surface alone: nothing to be midway to, so the depth of nothing
    // (a midpoint shadow map never shadows a lone surface).
    assert_eq!(stacked(&[(4.0, 1.0)], "midpoint", 1.0).value(20, 20, 0), 1e38);
}

/// The closed-form sphere pushed out along its normal by 0.5, with or
/// without a displacement bound.
fn displaced(bound: Option<f32>) -> Frame {
    let push = shader(
        "displacement push(float amount = 0.5) { P += amount * normalize(N); N = calculatenormal(P); }",
    );
    let attributes = Attributes {
        displacement: Some(push),
        displacement_bound: bound.map(|r| (r, "object".to_string())),
        ..Attributes::default()
    };
    let mut f = sphere_frame(attributes, vec![]);
    // 1.5 units wide, so that the displaced sphere fits in the frame.
    f.options.screen_window = Some([-2.0, 2.0, -2.0, 2.0]);
    f.options.quantize = Quantize { one: 0.0, min: 0.0, max: 0.0, dither: 0.0 };
    f.options.bucket_size = (16, 16);
    f
}

fn alpha_sum(image: &RenderedImage) -> f64 {
    (0..image.height)
        .flat_map(|y| (0..image.width).map(move |x| (x, y)))
        .map(|(x, y)| image.value(x, y, 3) as f64)
        .sum()
}

#[test]
fn displacement_bounds_keep_displaced_micropolygons() {
    // 201 pixels over 4 units: radius 1.5 covers π (1.5 · 50.25)² pixels.
    let expect = std::f64::consts::PI * (1.5f64 * 201.0 / 4.0).powi(2);
    let (out, diags) = run(&displaced(Some(0.5)));
    assert!(diags.is_empty(), "{:?}", messages(&diags));
    let covered = alpha_sum(&out.images[0]);
    eprintln!("bounded: {covered:.0} px² vs {expect:.0}");
    assert!((covered - expect).abs() / expect < 0.01, "{covered}");
    // Without a bound the top of the sphere is lost, with one warning.
    let (out, diags) = run(&displaced(None));
    assert_eq!(
        messages(&diags),
        ["warning: Sphere is displaced beyond its displacement bound; the micropolygons outside it may be \
          missing (raise its \"displacementbound\")"]
    );
    let covered = alpha_sum(&out.images[0]);
    assert!(covered < 0.98 * expect, "{covered}");
}

/// A square facing away from the camera (its vertices clockwise as seen
/// from +z), one-sided, with the surface shader `surface` and, if given,
/// a vertex normal for all its points.
fn away_square(normal: Option<[f32; 3]>, surface: Option<Arc<ShaderInstance>>) -> Frame {
    let vars = normal.map(|n| vec![var("N", VarClass::Vertex, ValueType::Normal, &[n, n, n, n].concat())]);
    let square = polygon(
        &[[-1.0, -1.0, 5.0], [1.0, -1.0, 5.0], [1.0, 1.0, 5.0], [-1.0, 1.0, 5.0]],
        vars.unwrap_or_default(),
    );
    let a = Attributes { sides: 1, surface, ..Attributes::default() };
    let mut options = sheen_reyes::testing::closed_form_options(40);
    options.screen_window = Some([-2.0, 2.0, -2.0, 2.0]);
    options.quantize = Quantize { one: 0.0, min: 0.0, max: 0.0, dither: 0.0 };
    sheen_reyes::testing::frame(
        options,
        sheen_scene::Projection::Orthographic,
        vec![primitive(square, a, Matrix::IDENTITY)],
        vec![],
    )
}

#[test]
fn one_sided_grids_facing_away_are_culled_before_shading() {
    // A surface shader that would warn if it ran.
    let loud = shader("surface loud() { Ci = 1 / (s - s); Oi = Os; }");
    let (out, diags) = run(&away_square(None, Some(loud.clone())));
    assert!(diags.is_empty(), "the surface shader ran: {:?}", messages(&diags));
    assert_eq!(alpha_sum(&out.images[0]), 0.0);
    assert!(out.stats.culled_grids > 0 && out.stats.grids == 0, "{:?}", out.stats);
    // Normals supplied against the winding are honoured: the square faces
    // the camera by its N.
    let (out, _) = run(&away_square(Some([0.0, 0.0, -1.0]), None));
    assert!((alpha_sum(&out.images[0]) - 400.0).abs() < 1e-3);
    let (out, _) = run(&away_square(Some([0.0, 0.0, 1.0]), None));
    assert_eq!(alpha_sum(&out.images[0]), 0.0);
}

#[test]
fn the_background_imager_fills_what_the_image_does_not_cover() {
    let mut f = sphere_frame(Attributes::default(), vec![]);
    f.options.quantize = Quantize { one: 0.0, min: 0.0, max: 0.0, dither: 0.0 };
    let (plain, _) = run(&f);
    f.options.imager = Some(shader(include_str!("../../../shaders/background.sl")));
    let (imaged, diags) = run(&f);
    assert!(diags.is_empty(), "{:?}", messages(&diags));
    let (plain, imaged) = (&plain.images[0], &imaged.images[0]);
    let mut rim = 0;
    for y in 0..plain.height {
        for x in 0..plain.width {
            let a = plain.value(x, y, 3);
            rim += (a > 0.0 && a < 1.0) as usize;
            // Ci += (1 − alpha)·background with background 1; alpha = 1.
            for c in 0..3 {
                let want = plain.value(x, y, c) + (1.0 - a);
                assert!((imaged.value(x, y, c) - want).abs() < 1e-6, "({x}, {y}) channel {c}");
            }
            assert_eq!(imaged.value(x, y, 3), 1.0);
        }
    }
    assert!(rim > 100, "the rim has partly covered pixels: {rim}");
}

#[test]
fn the_background_imager_lays_the_image_over_a_partly_covering_background() {
    let mut f = sphere_frame(Attributes::default(), vec![]);
    f.options.quantize = Quantize { one: 0.0, min: 0.0, max: 0.0, dither: 0.0 };
    let (plain, _) = run(&f);
    let mut background = (*shader(include_str!("../../../shaders/background.sl"))).clone();
    let index = |name: &str| background.program.params.iter().position(|p| p.name == name).unwrap();
    let (colour, coverage) = (index("background"), index("bgalpha"));
    for bgalpha in [0.0f32, 0.5] {
        background.overrides = vec![
            ParamOverride { index: colour, value: ParamValue::Floats(vec![0.25, 0.5, 1.0]) },
            ParamOverride { index: coverage, value: ParamValue::Floats(vec![bgalpha]) },
        ];
        f.options.imager = Some(Arc::new(background.clone()));
        let (imaged, diags) = run(&f);
        assert!(diags.is_empty(), "{:?}", messages(&diags));
        let (plain, imaged) = (&plain.images[0], &imaged.images[0]);
        for y in 0..plain.height {
            for x in 0..plain.width {
                // The image over a background of colour C and coverage b:
                // Ci += (1 − alpha)·b·C, alpha += (1 − alpha)·b.
                let a = plain.value(x, y, 3);
                for (c, bg) in [(0, 0.25), (1, 0.5), (2, 1.0)] {
                    let want = plain.value(x, y, c) + (1.0 - a) * bgalpha * bg;
                    assert!((imaged.value(x, y, c) - want).abs() < 1e-6, "{bgalpha}: ({x}, {y}) channel {c}");
                }
                let want = a + (1.0 - a) * bgalpha;
                assert!((imaged.value(x, y, 3) - want).abs() < 1e-6, "{bgalpha}: ({x}, {y}) alpha");
            }
        }
    }
}

#[test]
fn quantize_for_an_output_variable_quantizes_its_displays() {
    // Aqsis's AOV example: `Quantize "Cs" 255 0 255 0` makes the "Cs"
    // display 8-bit; a display with its own "quantize" keeps that, and
    // other variables stay floats.
    let mut f =
        sphere_frame(Attributes { color: Color::new(0.2, 0.4, 0.8), ..Attributes::default() }, vec![]);
    f.options.aov_quantize = vec![("Cs".into(), Quantize { one: 255.0, min: 0.0, max: 255.0, dither: 0.0 })];
    f.options.displays = vec![
        display("cs.tif", "Cs"),
        Display { quantize: Some([0.0, 1000.0, 0.0, 1000.0]), ..display("own.tif", "color Cs") },
        display("n.tif", "N"),
    ];
    let (out, diags) = run(&f);
    assert!(diags.is_empty(), "{:?}", messages(&diags));
    let ones: Vec<f32> = out.images.iter().map(|i| i.quantize_one).collect();
    assert_eq!(ones, [255.0, 1000.0, 0.0]);
    // The centre of the sphere, fully covered: Cs rounded to 255ths.
    let centre = &out.images[0];
    let got: Vec<f32> = (0..3).map(|c| centre.value(centre.width / 2, centre.height / 2, c)).collect();
    assert_eq!(got, [51.0, 102.0, 204.0]);
}
