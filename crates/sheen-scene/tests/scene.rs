//! The state machine, request by request: what each does to the frame the
//! renderer receives.

mod common;

use common::{frame, run, run_with, TestLoader};
use sheen_math::{Color, Matrix, Vec3};
use sheen_rsl::{ParamOverride, ParamValue, ValueType};
use sheen_scene::*;
use std::sync::Arc;

fn close(a: Vec3, b: Vec3) -> bool {
    (a.x - b.x).abs() < 1e-5 && (a.y - b.y).abs() < 1e-5 && (a.z - b.z).abs() < 1e-5
}

fn assert_maps(m: &Matrix, from: [f32; 3], to: [f32; 3]) {
    let got = m.transform_point(Vec3::from_array(from));
    assert!(close(got, Vec3::from_array(to)), "{from:?} went to {got:?}, not {to:?}");
}

#[test]
fn an_empty_world_has_the_rib_defaults() {
    let f = frame("WorldBegin WorldEnd");
    let o = &f.options;
    assert_eq!((o.xres, o.yres, o.pixel_aspect), (640, 480, 1.0));
    assert_eq!((o.frame_aspect, o.screen_window), (None, None));
    assert_eq!(o.pixel_samples, (2, 2));
    assert_eq!(o.filter, PixelFilter { kind: FilterKind::Gaussian, xwidth: 2.0, ywidth: 2.0 });
    assert_eq!(o.search_paths.get("shader"), ".:@"); // the current directory first, as Aqsis
    assert_eq!(f.camera.projection, Projection::Orthographic);
    assert_eq!(f.camera.world_to_camera, Matrix::IDENTITY);
    assert_eq!(f.number, None);
    assert!(f.lights.is_empty() && f.primitives.is_empty());
}

#[test]
fn camera_options_are_recorded() {
    let f = frame(
        "Format 201 101 2 FrameAspectRatio 1.5 ScreenWindow -1.1 1.1 -1 1 CropWindow -1 0.5 0.25 2\n\
         Clipping 0.5 100 PixelSamples 3.6 0.2 PixelFilter \"catmull-rom\" 4 3 Exposure 1.5 2.2\n\
         Quantize \"rgb\" 1023 0 1023 0 Hider \"hidden\" \"jitter\" [0]\n\
         Option \"limits\" \"gridsize\" [64] \"bucketsize\" [32 8] \"eyesplits\" 4\n\
         Format 0 -1 0\nWorldBegin WorldEnd",
    );
    let o = &f.options;
    // Format values ≤ 0 keep what was there.
    assert_eq!((o.xres, o.yres, o.pixel_aspect), (201, 101, 2.0));
    assert_eq!(o.frame_aspect, Some(1.5));
    assert_eq!(o.screen_window, Some([-1.1, 1.1, -1.0, 1.0]));
    assert_eq!(o.crop_window, [0.0, 0.5, 0.25, 1.0]);
    assert_eq!(o.clipping, (0.5, 100.0));
    assert_eq!(o.pixel_samples, (4, 1));
    assert_eq!(o.filter, PixelFilter { kind: FilterKind::CatmullRom, xwidth: 4.0, ywidth: 3.0 });
    assert_eq!(o.exposure, (1.5, 2.2));
    assert_eq!(o.quantize, Quantize { one: 1023.0, min: 0.0, max: 1023.0, dither: 0.0 });
    assert!(!o.jitter);
    assert_eq!((o.grid_size, o.bucket_size, o.eye_splits), (64, (32, 8), 4));
}

#[test]
fn unknown_pixel_filter_warns_and_uses_gaussian() {
    let (frames, diags) = run("PixelFilter \"bxo\" 3 3 WorldBegin WorldEnd");
    assert_eq!(
        frames[0].options.filter,
        PixelFilter { kind: FilterKind::Gaussian, xwidth: 3.0, ywidth: 3.0 }
    );
    assert_eq!(
        diags,
        "warning: unknown pixel filter `bxo`; using \"gaussian\"\n  --> t.rib:1:13\n  |\n1 | PixelFilter \"bxo\" 3 3 WorldBegin WorldEnd\n  |             ^^^^^\n  |\n  = did you mean `box`?\n\n"
    );
}

#[test]
fn the_prman_and_aqsis_pixel_filters_are_known() {
    // An Aqsis regression scene asks for "mitchell"; each of these names was
    // once refused with "unknown pixel filter" and rendered with a gaussian.
    for (name, kind) in [
        ("mitchell", FilterKind::Mitchell),
        ("disk", FilterKind::Disk),
        ("bessel", FilterKind::Bessel),
        ("separable-catmull-rom", FilterKind::SeparableCatmullRom),
        ("blackman-harris", FilterKind::BlackmanHarris),
        ("lanczos", FilterKind::Lanczos),
    ] {
        let (frames, diags) = run(&format!("PixelFilter \"{name}\" 4 3 WorldBegin WorldEnd"));
        assert_eq!(diags, "", "{name}");
        assert_eq!(frames[0].options.filter, PixelFilter { kind, xwidth: 4.0, ywidth: 3.0 }, "{name}");
    }
}

#[test]
fn display_with_plus_adds_and_without_replaces() {
    let f = frame(
        "Display \"a.tif\" \"tiff\" \"rgb\" Display \"+b.png\" \"png\" \"rgba\" \"quantize\" [0 255 0 255]\n\
         Display \"+z.tif\" \"zfile\" \"z\" WorldBegin WorldEnd",
    );
    let names: Vec<_> = f.options.displays.iter().map(|d| (&*d.name, &*d.driver, &*d.mode)).collect();
    assert_eq!(names, [("a.tif", "tiff", "rgb"), ("b.png", "png", "rgba"), ("z.tif", "zfile", "z")]);
    let f =
        frame("Display \"a.tif\" \"tiff\" \"rgb\" Display \"c.tif\" \"file\" \"rgba\" WorldBegin WorldEnd");
    let names: Vec<_> = f.options.displays.iter().map(|d| &*d.name).collect();
    assert_eq!(names, ["c.tif"]);
}

#[test]
fn projection_folds_the_ctm_and_world_begin_places_the_camera() {
    let f =
        frame("Translate 1 0 0 Projection \"perspective\" \"fov\" [45] Translate 0 0 5 WorldBegin WorldEnd");
    assert_eq!(f.camera.projection, Projection::Perspective { fov: 45.0 });
    assert_eq!(f.camera.pre_projection, Matrix::translate(Vec3::new(1.0, 0.0, 0.0)));
    // The CTM was reset by Projection, so the camera sees only the second translation.
    assert_eq!(f.camera.world_to_camera, Matrix::translate(Vec3::new(0.0, 0.0, 5.0)));
    let f = frame("Projection \"perspective\" WorldBegin WorldEnd");
    assert_eq!(f.camera.projection, Projection::Perspective { fov: 90.0 });
    let f = frame("Projection \"\" WorldBegin WorldEnd");
    assert_eq!(f.camera.projection, Projection::None);
}

#[test]
fn transforms_premultiply_so_the_last_applies_first() {
    let f = frame("WorldBegin Translate 0 0 5 Rotate 90 0 0 1 Scale 2 2 2 Sphere 1 -1 1 360 WorldEnd");
    let m = &f.primitives[0].object_to_world;
    // Scaled, then rotated (+x to +y), then translated.
    assert_maps(m, [1.0, 0.0, 0.0], [0.0, 2.0, 5.0]);
    assert_maps(m, [0.0, 0.0, 1.0], [0.0, 0.0, 7.0]);
    let f = frame(
        "WorldBegin ConcatTransform [1 0 0 0 0 1 0 0 0 0 1 0 1 2 3 1] Scale 2 1 1 Sphere 1 -1 1 360 WorldEnd",
    );
    assert_maps(&f.primitives[0].object_to_world, [1.0, 0.0, 0.0], [3.0, 2.0, 3.0]);
}

#[test]
fn transform_and_identity_inside_the_world() {
    // The camera is 5 units back: world→camera = translate(0, 0, 5).
    let f = frame(
        "Translate 0 0 5 WorldBegin\n\
         Translate 7 7 7 Transform [1 0 0 0 0 1 0 0 0 0 1 0 1 2 3 1] Sphere 1 -1 1 360\n\
         Translate 7 7 7 Identity Sphere 1 -1 1 360\nWorldEnd",
    );
    // Transform gave object→world directly (not object→camera: Liquid,
    // K-3D and RenderMan for Maya write world matrices with it, and Aqsis
    // takes them so), whatever the camera.
    assert_eq!(f.camera.world_to_camera, Matrix::translate(Vec3::new(0.0, 0.0, 5.0)));
    assert_maps(&f.primitives[0].object_to_world, [0.0, 0.0, 0.0], [1.0, 2.0, 3.0]);
    assert_maps(&f.primitives[0].object_to_world, [1.0, 0.0, 0.0], [2.0, 2.0, 3.0]);
    // Identity made object space the world.
    assert_eq!(f.primitives[1].object_to_world, Matrix::IDENTITY);
}

#[test]
fn attribute_blocks_restore_color_ctm_and_lights() {
    let f = frame(
        "WorldBegin LightSource \"ambientlight\" 1 Color [1 0 0] Translate 1 0 0\n\
         AttributeBegin Color 0 1 0 Translate 0 1 0 Illuminate 1 0 LightSource \"pointlight\" \"key\" Sphere 1 -1 1 360 AttributeEnd\n\
         Sphere 1 -1 1 360\n\
         TransformBegin Translate 0 0 1 Color 0 0 1 TransformEnd Sphere 1 -1 1 360\nWorldEnd",
    );
    let [inner, after, after_transform] = &f.primitives[..] else { panic!("3 primitives") };
    assert_eq!(f.lights.iter().map(|l| &*l.handle).collect::<Vec<_>>(), ["1", "key"]);
    assert_eq!(inner.attributes.color, Color::new(0.0, 1.0, 0.0));
    assert_eq!(inner.attributes.lights, [1]);
    assert_maps(&inner.object_to_world, [0.0; 3], [1.0, 1.0, 0.0]);
    assert_eq!(after.attributes.color, Color::new(1.0, 0.0, 0.0));
    assert_eq!(after.attributes.lights, [0]);
    assert_maps(&after.object_to_world, [0.0; 3], [1.0, 0.0, 0.0]);
    // TransformEnd restores the CTM only.
    assert_eq!(after_transform.attributes.color, Color::new(0.0, 0.0, 1.0));
    assert_maps(&after_transform.object_to_world, [0.0; 3], [1.0, 0.0, 0.0]);
}

#[test]
fn consecutive_primitives_share_their_attributes() {
    let f = frame("WorldBegin Sphere 1 -1 1 360 Translate 1 0 0 Sphere 1 -1 1 360 Color 1 0 0 Sphere 1 -1 1 360 WorldEnd");
    let p = &f.primitives;
    assert!(Arc::ptr_eq(&p[0].attributes, &p[1].attributes));
    assert!(!Arc::ptr_eq(&p[1].attributes, &p[2].attributes));
    assert_eq!(p[0].attributes.color, Color::WHITE);
}

#[test]
fn attributes_are_recorded() {
    let f = frame(
        "WorldBegin Opacity .5 .5 .5 ShadingRate 0.25 ShadingInterpolation \"smooth\" Sides 1 Matte 1\n\
         TextureCoordinates 0 0 2 0 0 2 2 2 Attribute \"identifier\" \"name\" [\"ball\"] Sphere 1 -1 1 360 WorldEnd",
    );
    let a = &f.primitives[0].attributes;
    assert_eq!(a.opacity, Color::grey(0.5));
    assert_eq!(a.shading_rate, 0.25);
    assert_eq!(a.shading_interpolation, ShadingInterpolation::Smooth);
    assert_eq!((a.sides, a.matte), (1, true));
    assert_eq!(a.texture_coordinates, [0.0, 0.0, 2.0, 0.0, 0.0, 2.0, 2.0, 2.0]);
    assert_eq!(a.identifier.as_deref(), Some("ball"));
}

#[test]
fn orientation_follows_handedness() {
    let flips = |body: &str| -> Vec<bool> {
        frame(&format!("WorldBegin {body} WorldEnd")).primitives.iter().map(|p| p.flip_normals).collect()
    };
    let s = "Sphere 1 -1 1 360";
    assert_eq!(flips(s), [false]);
    // A mirroring transform flips orientation and handedness together.
    assert_eq!(flips(&format!("Scale -1 1 1 {s}")), [false]);
    assert_eq!(flips(&format!("ReverseOrientation {s} ReverseOrientation {s}")), [true, false]);
    assert_eq!(flips(&format!("Orientation \"inside\" {s} Orientation \"outside\" {s}")), [true, false]);
    // Camera (and so world) space is left-handed.
    assert_eq!(flips(&format!("Orientation \"rh\" {s} Orientation \"lh\" {s}")), [true, false]);
    assert_eq!(flips(&format!("Scale 1 1 -1 Orientation \"rh\" {s} Orientation \"lh\" {s}")), [false, true]);
    assert_eq!(flips(&format!("AttributeBegin ReverseOrientation AttributeEnd {s}")), [false]);
    // Measured against the world's handedness when the camera mirrors.
    let f = frame("Scale 1 1 -1 WorldBegin Orientation \"lh\" Sphere 1 -1 1 360 Scale 1 1 -1 Orientation \"lh\" Sphere 1 -1 1 360 WorldEnd");
    assert_eq!(f.primitives.iter().map(|p| p.flip_normals).collect::<Vec<_>>(), [true, false]);
}

#[test]
fn shaders_bind_their_parameters_in_shader_space() {
    let f = frame(
        "WorldBegin Translate 0 1 0 Surface \"plastic\" \"Kd\" .6 \"specularcolor\" [1 0 0] \"uniform float Ks\" [0.4] \"Kd\" 0.7\n\
         Displacement \"bumpy\" \"Km\" 2 Atmosphere \"fog\" Sphere 1 -1 1 360 Surface \"null\" Sphere 1 -1 1 360 WorldEnd",
    );
    let a = &f.primitives[0].attributes;
    let s = a.surface.as_ref().unwrap();
    assert_eq!(s.program.name, "plastic");
    assert_eq!(
        s.overrides,
        [
            ParamOverride { index: 1, value: ParamValue::Floats(vec![0.7]) },
            ParamOverride { index: 4, value: ParamValue::Floats(vec![1.0, 0.0, 0.0]) },
            ParamOverride { index: 2, value: ParamValue::Floats(vec![0.4]) },
        ]
    );
    assert_maps(&s.shader_to_world, [0.0; 3], [0.0, 1.0, 0.0]);
    assert_eq!(
        a.displacement.as_ref().unwrap().overrides,
        [ParamOverride { index: 0, value: ParamValue::Floats(vec![2.0]) }]
    );
    assert_eq!(a.atmosphere.as_ref().unwrap().program.name, "fog");
    assert!(f.primitives[1].attributes.surface.is_none());
}

#[test]
fn shaders_and_lights_made_before_the_world_get_world_matrices() {
    // Light and surface at camera (1, 0, 0); the camera puts world (0, 0, 5) there.
    let f = frame(
        "Translate 1 0 0 LightSource \"pointlight\" 1 Surface \"matte\" CoordinateSystem \"lamp\" Translate 0 0 5\n\
         WorldBegin Sphere 1 -1 1 360 WorldEnd",
    );
    assert_maps(&f.camera.world_to_camera, [0.0; 3], [1.0, 0.0, 5.0]);
    assert_maps(&f.lights[0].shader.shader_to_world, [0.0; 3], [0.0, 0.0, -5.0]);
    let surface = f.primitives[0].attributes.surface.as_ref().unwrap();
    assert_maps(&surface.shader_to_world, [0.0; 3], [0.0, 0.0, -5.0]);
    assert_eq!(f.primitives[0].attributes.lights, [0]);
    let (name, m) = &f.coordinate_systems[0];
    assert_eq!(name, "lamp");
    assert_maps(m, [0.0; 3], [0.0, 0.0, -5.0]);
}

#[test]
fn coordinate_systems_in_the_world_are_space_to_world() {
    let f = frame(
        "WorldBegin Translate 1 2 3 CoordinateSystem \"a\" Translate 1 0 0 CoordinateSystem \"a\" WorldEnd",
    );
    assert_eq!(f.coordinate_systems.len(), 1);
    assert_maps(&f.coordinate_systems[0].1, [0.0; 3], [2.0, 2.0, 3.0]);
}

#[test]
fn lights_made_in_a_world_end_with_it_but_outer_lights_stay() {
    let (frames, diags) =
        run("LightSource \"ambientlight\" 1 WorldBegin LightSource \"pointlight\" 2 WorldEnd\n\
         WorldBegin Illuminate 2 1 Sphere 1 -1 1 360 WorldEnd");
    assert_eq!(frames.len(), 2);
    assert_eq!(frames[0].lights.len(), 2);
    assert_eq!(frames[1].lights.len(), 1);
    assert_eq!(frames[1].primitives[0].attributes.lights, [0]);
    assert_eq!(
        diags,
        "error: there is no light with handle `2`\n  --> t.rib:2:23\n  |\n2 | WorldBegin Illuminate 2 1 Sphere 1 -1 1 360 WorldEnd\n  |                       ^\n\n"
    );
}

#[test]
fn frame_blocks_save_options_and_number_frames() {
    let (frames, diags) = run("Format 10 10 1 FrameBegin 1 Format 20 20 1 WorldBegin WorldEnd FrameEnd\n\
         FrameBegin 2 WorldBegin WorldEnd FrameEnd");
    assert_eq!(diags, "");
    assert_eq!(
        frames.iter().map(|f| (f.number, f.options.xres)).collect::<Vec<_>>(),
        [(Some(1), 20), (Some(2), 10)]
    );
}

#[test]
fn declarations_type_primitive_variables() {
    let f = frame(
        "Declare \"temp\" \"varying float\" WorldBegin Surface \"paintedplastic\"\n\
         Polygon \"P\" [0 0 0 1 0 0 1 1 0 0 1 0] \"Cs\" [1 0 0 0 1 0 0 0 1 1 1 1] \"temp\" [1 2 3 4]\n\
         \"uniform color Cs\" [1 0 0] \"constant float[2] st\" [0 1] \"bumpiness\" 0.5 \"texturename\" \"t.tex\"\nWorldEnd",
    );
    let Geometry::Polygon { vars } = &f.primitives[0].geometry else { panic!("a polygon") };
    let summary: Vec<_> = vars.list.iter().map(|v| (&*v.name, v.class, v.ty, v.array)).collect();
    assert_eq!(
        summary,
        [
            ("P", VarClass::Vertex, ValueType::Point, None),
            // The inline declaration replaced the earlier varying Cs.
            ("Cs", VarClass::Uniform, ValueType::Color, None),
            ("temp", VarClass::Varying, ValueType::Float, None),
            ("st", VarClass::Constant, ValueType::Float, Some(2)),
            // Undeclared, typed by the surface shader's parameter.
            ("bumpiness", VarClass::Uniform, ValueType::Float, None),
            ("texturename", VarClass::Uniform, ValueType::String, None),
        ]
    );
    assert_eq!(vars.floats("temp"), Some(&[1.0, 2.0, 3.0, 4.0][..]));
    assert_eq!(vars.floats("Cs"), Some(&[1.0, 0.0, 0.0][..]));
}

#[test]
fn homogeneous_polygon_points_are_divided() {
    let f = frame("WorldBegin Polygon \"Pw\" [0 0 0 1 2 0 0 2 2 2 0 2] WorldEnd");
    let Geometry::Polygon { vars } = &f.primitives[0].geometry else { panic!("a polygon") };
    assert_eq!(vars.list.len(), 1);
    assert_eq!(vars.floats("P"), Some(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0][..]));
}

#[test]
fn sphere_arguments_and_counts() {
    let f = frame("WorldBegin Sphere [2 -1 1.5 270] \"Cs\" [1 0 0 0 1 0 0 0 1 1 1 1] WorldEnd");
    let Geometry::Sphere { radius, zmin, zmax, thetamax, vars } = &f.primitives[0].geometry else { panic!() };
    assert_eq!((*radius, *zmin, *zmax, *thetamax), (2.0, -1.0, 1.5, 270.0));
    assert_eq!(vars.get("Cs").map(|v| v.class), Some(VarClass::Varying));
    let (frames, diags) = run("WorldBegin Sphere 1 -1 1 360 \"Cs\" [1 0 0] WorldEnd");
    assert!(frames[0].primitives.len() == 1, "the sphere stays, the variable goes");
    assert_eq!(
        diags,
        "error: `varying color Cs` on this `Sphere` needs 12 numbers (4 × 3), but 3 were given\n  --> t.rib:1:35\n  |\n1 | WorldBegin Sphere 1 -1 1 360 \"Cs\" [1 0 0] WorldEnd\n  |                                   ^^^^^^^ 3 numbers\n\n"
    );
}

#[test]
fn polygon_count_mismatch_drops_the_variable_or_the_polygon() {
    let (frames, diags) = run(
        "WorldBegin\nPolygon \"P\" [0 0 0 1 0 0 1 1 0 0 1 0] \"Cs\" [1 0 0 1 0 0 1 0 0]\n\
         Polygon \"P\" [0 0 0 1 0 0 1 1 0] \"vertex point P\" [0 0 0 1 0 0]\nPolygon \"Cs\" [1 0 0]\nWorldEnd",
    );
    assert_eq!(frames[0].primitives.len(), 1);
    let Geometry::Polygon { vars } = &frames[0].primitives[0].geometry else { panic!() };
    assert!(vars.get("Cs").is_none());
    assert_eq!(
        diags,
        "error: `varying color Cs` on this `Polygon` needs 12 numbers (4 × 3), but 9 were given\n  --> t.rib:2:44\n  |\n2 | Polygon \"P\" [0 0 0 1 0 0 1 1 0 0 1 0] \"Cs\" [1 0 0 1 0 0 1 0 0]\n  |                                            ^^^^^^^^^^^^^^^^^^^ 9 numbers\n\n\
         error: `vertex point P` on this `Polygon` needs 9 numbers (3 × 3), but 6 were given\n  --> t.rib:3:50\n  |\n3 | Polygon \"P\" [0 0 0 1 0 0 1 1 0] \"vertex point P\" [0 0 0 1 0 0]\n  |                                                  ^^^^^^^^^^^^^ 6 numbers\n\n\
         error: `Polygon` has no \"P\" (vertex positions)\n  --> t.rib:4:1\n  |\n4 | Polygon \"Cs\" [1 0 0]\n  | ^^^^^^^\n\n"
    );
}

#[test]
fn shader_not_found_suggests_a_name_once() {
    let (frames, diags) = run(
        "Option \"searchpath\" \"shader\" [\"shaders:&\"]\nWorldBegin\nSurface \"plastc\" \"Kd\" 1\nSphere 1 -1 1 360\nSurface \"plastc\"\nWorldEnd",
    );
    assert!(frames[0].primitives[0].attributes.surface.is_none());
    assert_eq!(
        diags,
        "error: no shader called `plastc` on the shader search path (searched: shaders, . (the current directory), @ (built in)); the object gets the default surface\n  \
         --> t.rib:3:9\n  |\n3 | Surface \"plastc\" \"Kd\" 1\n  |         ^^^^^^^^\n  |\n  = did you mean `plastic`?\n\n"
    );
}

#[test]
fn shader_parameter_mistakes() {
    let (frames, diags) = run(
        "WorldBegin\nSurface \"plastic\" \"specularcolor\" [1 0] \"Kdd\" 1\nSurface \"plastic\" \"Ks\" \"x\" \"color Kd\" [1 0 0] \"Ka\" .5\nSphere 1 -1 1 360\nWorldEnd",
    );
    // The good parameter is kept.
    let s = frames[0].primitives[0].attributes.surface.as_ref().unwrap();
    assert_eq!(s.overrides, [ParamOverride { index: 0, value: ParamValue::Floats(vec![0.5]) }]);
    assert_eq!(
        diags,
        "error: `color specularcolor` of shader `plastic` needs 3 numbers, but 2 were given\n  --> t.rib:2:35\n  |\n\
         2 | Surface \"plastic\" \"specularcolor\" [1 0] \"Kdd\" 1\n  |                                   ^^^^^ 2 numbers\n\n\
         warning: shader `plastic` has no parameter `Kdd`; ignoring it\n  --> t.rib:2:41\n  |\n\
         2 | Surface \"plastic\" \"specularcolor\" [1 0] \"Kdd\" 1\n  |                                         ^^^^^\n  |\n  = did you mean `Kd`?\n\n\
         error: `float Ks` of shader `plastic` takes numbers, not strings\n  --> t.rib:3:24\n  |\n\
         3 | Surface \"plastic\" \"Ks\" \"x\" \"color Kd\" [1 0 0] \"Ka\" .5\n  |                        ^^^ strings given\n\n\
         error: `Kd` is declared `color`, but shader `plastic` has `float Kd`\n  --> t.rib:3:28\n  |\n\
         3 | Surface \"plastic\" \"Ks\" \"x\" \"color Kd\" [1 0 0] \"Ka\" .5\n  |                            ^^^^^^^^^^\n\n"
    );
}

#[test]
fn a_declare_the_shader_contradicts_points_at_the_declare() {
    let (_, diags) = run("Declare \"Kd\" \"color\"\nWorldBegin Surface \"matte\" \"Kd\" [1 1 1] WorldEnd");
    assert_eq!(
        diags,
        "error: `Kd` is declared `color`, but shader `matte` has `float Kd`\n  --> t.rib:2:28\n  |\n\
         1 | Declare \"Kd\" \"color\"\n  | ------- declared here\n\
         2 | WorldBegin Surface \"matte\" \"Kd\" [1 1 1] WorldEnd\n  |                            ^^^^\n\n"
    );
}

#[test]
fn wrong_kind_and_broken_shaders_fall_back() {
    let (frames, diags) =
        run("WorldBegin Surface \"pointlight\" Sphere 1 -1 1 360 LightSource \"matte\" 1 Illuminate 1 1\n\
         Surface \"broken\" Surface \"broken\" LightSource \"broken\" 2 Illuminate 2 0 WorldEnd");
    assert!(frames[0].primitives[0].attributes.surface.is_none());
    assert!(frames[0].lights.is_empty());
    let errors: Vec<&str> = diags.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(
        errors,
        [
            "error: `pointlight` is a light shader, but `Surface` needs a surface shader; the object gets the default surface",
            "error: `matte` is a surface shader, but `LightSource` needs a light shader; the light is left out",
            "error: shader `broken` from `shaders/broken.sl` has errors; the object gets the default surface",
        ]
    );
}

#[test]
fn the_search_path_option_reaches_the_loader() {
    let mut loader = TestLoader::default();
    let (_, diags) = run_with(
        "Option \"searchpath\" \"shader\" [\"a:&\"] \"texture\" [\"tex\"]\nOption \"searchpath\" \"shader\" \"b;&\"\n\
         WorldBegin Surface \"matte\" WorldEnd FrameBegin 1 Option \"searchpath\" \"shader\" \"c\" FrameEnd\n\
         WorldBegin Surface \"plastic\" WorldEnd",
        &mut loader,
    );
    assert_eq!(diags, "");
    assert_eq!(
        loader.loads,
        [("matte".to_string(), "b:a:.:@".to_string()), ("plastic".into(), "b:a:.:@".into())]
    );
}

#[test]
fn block_nesting_mistakes() {
    let (frames, diags) = run("AttributeEnd\nWorldBegin\nAttributeBegin\nTransformBegin\nAttributeEnd\nFormat 1 1 1\nWorldEnd\nSphere 1 -1 1 360\n");
    assert_eq!(frames.len(), 1);
    assert_eq!(
        diags,
        "error: `AttributeEnd` without a matching `AttributeBegin`; ignoring it\n  --> t.rib:1:1\n  |\n1 | AttributeEnd\n  | ^^^^^^^^^^^^\n\n\
         error: `AttributeEnd` while the `TransformBegin` inside it is still open; closing both\n  --> t.rib:5:1\n  |\n\
         4 | TransformBegin\n  | -------------- not closed\n5 | AttributeEnd\n  | ^^^^^^^^^^^^\n\n\
         error: `Format` is an option and cannot change inside a world block; ignoring it\n  --> t.rib:6:1\n  |\n\
         2 | WorldBegin\n  | ---------- the world block begins here\n  .\n6 | Format 1 1 1\n  | ^^^^^^\n\n\
         error: `Sphere` outside a world block is ignored\n  --> t.rib:8:1\n  |\n8 | Sphere 1 -1 1 360\n  | ^^^^^^\n  |\n  \
         = is a `WorldBegin` missing? Geometry up to the next one is ignored without more messages\n\n"
    );
}

#[test]
fn a_missing_world_begin_is_one_error() {
    // Not one for every primitive after it and one more for its `WorldEnd`.
    let (frames, diags) =
        run("Format 8 8 1\nSphere 1 -1 1 360\nDisk 0 1 360\nWorldEnd\nWorldBegin\nSphere 1 -1 1 360\nWorldEnd\nCone 1 1 360\n");
    assert_eq!(frames.len(), 1);
    assert_eq!(frames[0].primitives.len(), 1);
    let errors: Vec<&str> = diags.lines().filter(|l| l.starts_with("error")).collect();
    // Reported again after a world block has been and gone.
    assert_eq!(
        errors,
        [
            "error: `Sphere` outside a world block is ignored",
            "error: `Cone` outside a world block is ignored"
        ]
    );
}

#[test]
fn missing_world_end_is_an_error_and_the_frame_is_still_made() {
    let (frames, diags) = run("Format 8 8 1\nWorldBegin\nAttributeBegin\nSphere 1 -1 1 360\n");
    assert_eq!(frames.len(), 1);
    assert_eq!(frames[0].primitives.len(), 1);
    assert_eq!(
        diags,
        "error: this world block is not closed: `WorldEnd` is missing at the end of the file\n  --> t.rib:2:1\n  |\n\
         2 | WorldBegin\n  | ^^^^^^^^^^ opened here\n  |\n  = the frame is rendered with what was read\n\n"
    );
}

#[test]
fn unsupported_requests_warn_once() {
    let (frames, diags) = run(
        "WorldBegin\nResource \"a\" \"attributes\"\nResource \"b\" \"attributes\"\nSphere 1 -1 1 360\nWorldEnd",
    );
    assert_eq!(frames[0].primitives.len(), 1);
    assert_eq!(
        diags,
        "warning: `Resource` is not supported yet; ignoring it\n  --> t.rib:2:1\n  |\n2 | Resource \"a\" \"attributes\"\n  | ^^^^^^^^\n  |\n  \
         = later `Resource` requests are ignored without a warning\n\n"
    );
}

#[test]
fn a_shading_rate_finer_than_sheen_dices_is_clamped_where_it_is_set() {
    let (frames, diags) = run("WorldBegin ShadingRate 1e-6 Sphere 1 -1 1 360 WorldEnd");
    assert_eq!(frames[0].primitives[0].attributes.shading_rate, MIN_SHADING_RATE);
    assert_eq!(
        diags,
        "warning: ShadingRate 0.000001 is finer than 0.015625; using 0.015625\n  --> t.rib:1:24\n  |\n\
         1 | WorldBegin ShadingRate 1e-6 Sphere 1 -1 1 360 WorldEnd\n  |                        ^^^^\n\n"
    );
}

#[test]
fn bad_values_are_reported_and_ignored() {
    let (frames, diags) = run(
        "Format 100000 10 1 ScreenWindow 1 1 -1 1 CropWindow .5 .5 0 1 Clipping 10 1 Exposure 1 0\n\
         Quantize \"rgba\" 255 255 0 .5 FrameAspectRatio -1 PixelFilter \"box\" 0 1 Option \"limits\" \"gridsize\" [0]\n\
         WorldBegin ShadingRate 0 Sides 3 Color 1 0 Orientation \"up\" Scale 1e30 1 1 Scale 1e30 1 1 Rotate 10 0 0 0 WorldEnd",
    );
    let o = &frames[0].options;
    assert_eq!(
        (o.xres, o.screen_window, o.crop_window, o.exposure),
        (640, None, [0.0, 1.0, 0.0, 1.0], (1.0, 1.0))
    );
    let firsts: Vec<&str> =
        diags.lines().filter(|l| l.starts_with("error") || l.starts_with("warning")).collect();
    assert_eq!(
        firsts,
        [
            "error: `Format` 100000×10 is larger than Sheen renders (65536 pixels a side)",
            "error: `ScreenWindow` has no area: left equals right or bottom equals top",
            "error: `CropWindow` selects no part of the image",
            "error: `Clipping` far (1) must be beyond near (10)",
            "error: `Exposure` gamma must be positive, not 0",
            "error: `Quantize` min (255) is above max (0)",
            "error: `FrameAspectRatio` must be positive, not -1",
            "error: `PixelFilter` widths must be more than 0 and at most 32 pixels",
            "error: `limits` `gridsize` needs a positive integer",
            "error: `ShadingRate` must be positive, not 0",
            "error: `Sides` must be 1 or 2, not 3",
            "error: `Color` needs 3 numbers, one per colour component, not 2",
            "error: unknown orientation `up`; expected \"outside\", \"inside\", \"lh\" or \"rh\"",
            "error: this `Scale` makes the current transformation infinite; ignoring it",
            "warning: `Rotate` about a zero axis does nothing",
        ]
    );
}

#[test]
fn options_beyond_the_renderers_limits_are_cut_down_where_they_are_given() {
    // Each warned about once, at its place in the file; the renderer then
    // has nothing more to say (it used to warn again, with no place).
    let (frames, diags) =
        run("PixelSamples 1e5 2\nOption \"limits\" \"bucketsize\" [100000 16] \"eyesplits\" [1e9] \
         \"gridsize\" [4294967296]\nQuantize \"rgba\" -1 0 255 0.5\nWorldBegin WorldEnd");
    let o = &frames[0].options;
    assert_eq!(o.pixel_samples, (MAX_PIXEL_SAMPLES, 2));
    assert_eq!(
        (o.bucket_size, o.eye_splits, o.grid_size),
        ((MAX_BUCKET_SIZE, 16), MAX_EYE_SPLITS, MAX_GRID_SIZE)
    );
    assert_eq!(o.quantize.one, 255.0);
    assert_eq!(
        diags,
        "warning: `PixelSamples` is limited to 32 in each direction; using at most 32\n  --> t.rib:1:1\n  |\n\
         1 | PixelSamples 1e5 2\n  | ^^^^^^^^^^^^\n\n\
         warning: `limits` `bucketsize` is limited to 256; using 256\n  --> t.rib:2:30\n  |\n\
         2 | Option \"limits\" \"bucketsize\" [100000 16] \"eyesplits\" [1e9] \"gridsize\" [4294967296]\n  |                              ^^^^^^^^^^^\n\n\
         warning: `limits` `eyesplits` is limited to 32; using 32\n  --> t.rib:2:54\n  |\n\
         2 | Option \"limits\" \"bucketsize\" [100000 16] \"eyesplits\" [1e9] \"gridsize\" [4294967296]\n  |                                                      ^^^^^\n\n\
         warning: `limits` `gridsize` is limited to 16384; using 16384\n  --> t.rib:2:71\n  |\n\
         2 | Option \"limits\" \"bucketsize\" [100000 16] \"eyesplits\" [1e9] \"gridsize\" [4294967296]\n  |                                                                       ^^^^^^^^^^^^\n\n\
         error: `Quantize` one must not be negative, not -1\n  --> t.rib:3:17\n  |\n3 | Quantize \"rgba\" -1 0 255 0.5\n  |                 ^^\n\n"
    );
}
