//! rsl.md §12.4: message passing between the shaders of a grid, and the
//! renderer's information.

use super::*;
use sheen_math::{Color, Vec3};

/// A light with parameters of several kinds, one output computed per point.
const LIGHT: &str = r#"
light probelight(
    float intensity = 1;
    string tag = "fill";
    point from = point(0, 0, -10);
    float weights[3] = {1, 2, 3};
    output varying float height = 0;
) {
    illuminate(from) {
        Cl = intensity;
        height = 10 * ycomp(Ps) + 1;
    }
}
"#;

fn grid4() -> Grid {
    let mut g = row(4);
    for i in 0..4 {
        g.set3(Global::P, i, Vec3::new(i as f32, 0.5 * i as f32, 0.0));
        g.set3(Global::N, i, Vec3::new(0.0, 0.0, -1.0));
    }
    g
}

fn ci(g: &Grid, i: usize) -> [f32; 3] {
    let c = g.color(Global::Ci, i);
    [c.r, c.g, c.b]
}

fn oi(g: &Grid, i: usize) -> [f32; 3] {
    let c = g.color(Global::Oi, i);
    [c.r, c.g, c.b]
}

fn floats(p: &ShaderProgram, name: &str, v: &[f32]) -> ParamOverride {
    ParamOverride { index: p.param(name).unwrap().0, value: ParamValue::Floats(v.to_vec()) }
}

fn strings(p: &ShaderProgram, name: &str, v: &str) -> ParamOverride {
    ParamOverride { index: p.param(name).unwrap().0, value: ParamValue::Strings(vec![v.to_string()]) }
}

#[test]
fn lightsource_reads_the_light_being_visited() {
    let light = shader(LIGHT);
    let surf = shader(
        r#"surface probe() {
            float sum = 0, keys = 0, found = 0, wrong = 0, h = 0, hsum = 0;
            float w[3]; float pair[2] = {-1, -1};
            illuminance (P) {
                float i = -1;
                string tag = "";
                point from = 0;
                color c = color(7, 7, 7);
                found += lightsource("intensity", i) + lightsource("weights", w);
                sum += i * w[2];
                if (lightsource("tag", tag) == 1 && tag == "key") keys += 1;
                // Wrong type, wrong length, no such parameter: 0, unchanged.
                wrong += lightsource("intensity", c) + lightsource("weights", pair) + lightsource("nothing", i);
                wrong += (c == color(7, 7, 7) && pair[0] == -1) ? 0 : 100;
                lightsource("from", from);
                hsum += lightsource("height", h) * h + xcomp(from);
            }
            Ci = color(sum, keys, found);
            Oi = color(wrong, hsum, 0);
        }"#,
    );
    let key = [
        floats(&light, "intensity", &[2.0]),
        strings(&light, "tag", "key"),
        floats(&light, "from", &[5.0, 0.0, 0.0]),
    ];
    let fill = [floats(&light, "intensity", &[0.25]), floats(&light, "weights", &[0.0, 0.0, 10.0])];
    let mut g = grid4();
    let lights = [binding(&light, &key), binding(&light, &fill)];
    let w = shade(&mut g, binding(&surf, &[]), &lights);
    assert!(w.is_empty(), "{w:?}");
    for i in 0..4 {
        // intensity × weights[2] summed over the lights: 2·3 + 0.25·10.
        assert_eq!(ci(&g, i), [8.5, 1.0, 4.0], "point {i}");
        // The output the light computed at this point (10·y + 1) from each
        // light, plus each light's position.
        let y = 0.5 * i as f32;
        assert_eq!(oi(&g, i), [0.0, 2.0 * (10.0 * y + 1.0) + 5.0, 0.0], "point {i}");
    }
}

#[test]
fn lightsource_outside_an_illuminance_loop_warns() {
    let surf = shader("surface probe() { float i = 3; Ci = lightsource(\"intensity\", i) + i; }");
    let light = shader(LIGHT);
    let mut g = grid4();
    let w = shade(&mut g, binding(&surf, &[]), &[binding(&light, &[])]);
    assert_eq!(
        w,
        [warning("lightsource() is called outside an illuminance loop, where no light is being visited; it returns 0")]
    );
    assert_eq!(ci(&g, 0), [3.0; 3]);
}

const SURFACE: &str = r#"
surface probe(float Kd = 0.5; color tint = color(1, 0.5, 0.25); point center = point(0, 0, 0);
              string label = "plain"; float computed = sqrt(4); float arr[2] = {3, 4}) {
    Ci = 0;
    illuminance (P) { Ci += Cl; }
    Oi = 1;
}
"#;

#[test]
fn surface_from_a_light_reads_the_instance_values_and_defaults() {
    let light = shader(
        r#"light probelight() {
            float kd = -1, n = -1, miss = 9, arr[2] = {0, 0};
            color tint = 0; point center = 0; string label = "";
            float found = surface("Kd", kd) + surface("tint", tint) + surface("center", center)
                + surface("label", label) + surface("arr", arr);
            float lost = surface("computed", n) + surface("missing", miss) + surface("Kd", tint);
            illuminate (point(0, 0, -10)) {
                Cl = color(kd * 100 + found, comp(tint, 2) + xcomp(center) + ycomp(center) * 10,
                           (label == "shiny" ? 1 : 0) + lost * 10 + n + miss * 100 + arr[1] * 1000);
            }
        }"#,
    );
    let surf = shader(SURFACE);
    let over = [
        floats(&surf, "Kd", &[0.25]),
        floats(&surf, "center", &[1.0, 2.0, 3.0]),
        strings(&surf, "label", "shiny"),
    ];
    let mut g = grid4();
    // The surface's shader space is 10 units along x from world (= camera).
    let surface = ShaderBinding {
        program: &surf,
        overrides: &over,
        shader_to_world: Matrix::translate(Vec3::new(10.0, 0.0, 0.0)),
    };
    let w = shade(&mut g, surface, &[binding(&light, &[])]);
    assert_eq!(
        w,
        ["in shader `probelight`: surface(\"computed\"): the default of `computed` in shader `probe` is computed when that shader runs, so it cannot be read here; the call returns 0"]
    );
    // Kd from the instance (0.25), found 5 times; the tint's default blue
    // 0.25; the centre (1, 2, 3) carried from shader to current space
    // (11, 2, 3); "shiny"; `computed` and `missing` not found and `Kd` not a
    // colour (lost 0), their outputs unchanged (n = −1, miss = 9); arr[1] = 4.
    assert_eq!(ci(&g, 0), [25.0 + 5.0, 0.25 + 11.0 + 20.0, 1.0 - 1.0 + 900.0 + 4000.0]);
}

#[test]
fn displacement_and_atmosphere_of_the_same_grid() {
    let disp = shader("displacement bumps(float Km = 0.3; string map = \"bumps.tx\") { P += 0; }");
    let atmo = shader("volume fog(float distance = 7) { Ci = Ci; }");
    let surf = shader(
        r#"surface probe() {
            float km = 0, d = 0; string map = "";
            float found = displacement("Km", km) + displacement("map", map) + atmosphere("distance", d);
            Ci = color(km, d, found);
            Oi = color(map == "rock.tx" ? 1 : 0, shadername("displacement") == "bumps" ? 1 : 0,
                       (shadername("atmosphere") == "fog" && shadername() == "probe" && shadername("surface") == "probe") ? 1 : 0);
        }"#,
    );
    let dover = [strings(&disp, "map", "rock.tx")];
    let shaders = GridShaders {
        displacement: Some(binding(&disp, &dover)),
        surface: Some(binding(&surf, &[])),
        atmosphere: Some(binding(&atmo, &[])),
        lights: &[],
        shadowed_lights: &[],
        area_lights: &[],
        ..Default::default()
    };
    let mut g = grid4();
    assert!(shade_with(&mut g, &shaders).is_empty());
    assert_eq!(ci(&g, 1), [0.3, 7.0, 3.0]);
    assert_eq!(oi(&g, 1), [1.0, 1.0, 1.0]);
    // Without them: not found, and empty names.
    let alone = shader(
        r#"surface probe() { float km = 5; Ci = color(displacement("Km", km), km, shadername("atmosphere") == "" ? 1 : 0); }"#,
    );
    let mut g = grid4();
    assert!(shade(&mut g, binding(&alone, &[]), &[]).is_empty());
    assert_eq!(ci(&g, 0), [0.0, 5.0, 1.0]);
}

#[test]
fn shadername_of_an_unknown_type_warns() {
    let p = shader(r#"surface probe() { Ci = shadername("imager") == "" ? 1 : 0; }"#);
    let mut g = grid4();
    let w = shade(&mut g, binding(&p, &[]), &[]);
    assert_eq!(
        w,
        [warning("shadername(\"imager\"): the shader type must be \"surface\", \"displacement\" or \"atmosphere\"; the result is \"\"")]
    );
    assert_eq!(g.color(Global::Ci, 0), Color::WHITE);
}

#[test]
fn rendererinfo_names_the_renderer_and_its_version() {
    let p = shader(
        r#"surface probe() {
            string name = "", vs = "";
            uniform float v[4] = {9, 9, 9, 9};
            float v3[3] = {9, 9, 9};
            float wrong = 5;
            float found = rendererinfo("renderer", name) + rendererinfo("version", v) + rendererinfo("versionstring", vs);
            float lost = rendererinfo("version", v3) + rendererinfo("renderer", wrong) + rendererinfo("colour", wrong);
            Ci = color(found, lost, wrong);
            Oi = color(name == "Sheen" ? 1 : 0, v[0] * 100 + v[1] * 10 + v[2] + v[3] * 1000, vs == concat(format("%d", v[0]), ".", format("%d", v[1]), ".", format("%d", v[2])) ? 1 : 0);
        }"#,
    );
    let mut g = grid4();
    assert!(shade(&mut g, binding(&p, &[]), &[]).is_empty());
    assert_eq!(ci(&g, 0), [3.0, 0.0, 5.0]);
    let version: Vec<f32> = env!("CARGO_PKG_VERSION").split('.').map(|x| x.parse().unwrap()).collect();
    assert_eq!(oi(&g, 0), [1.0, version[0] * 100.0 + version[1] * 10.0 + version[2], 1.0]);
}
