//! RSL 2.0 co-shaders as a user writes them (docs/rsl2.md): co-shader
//! instances from RIB's `Shader "name" "handle"`, found by `getshaders()`
//! and `getshader()` and called with `s->method(args)`; lights as shader
//! objects from `getlights()`. Rendered on a square whose `s` and `t` are
//! known at every pixel, each shader's colour is constant over each of
//! 4 × 4 cells, so every pixel away from a cell's edge must hold exactly
//! the value worked out here. Then the mistakes, by their exact messages.

mod common;

use common::{render_unit_screen, scratch, sheen};
use std::path::Path;

const SIDE: usize = 32;
/// Cells along each side of the square.
const CELLS: usize = 4;

/// A co-shader class: `begin` sets a member from a parameter, which the
/// public methods use; `addto` writes an `output` and has an optional
/// formal that callers pass by name.
const TINT_SL: &str = "class tint(color c = 1; float gain = 1)
{
    uniform float m_scale = 0;
    public void begin() { m_scale = gain; }
    public color contribution(float w) { return c * m_scale * w; }
    public void addto(output color acc; float k = 1) { acc += c * k; }
}
";

/// Sums `contribution` over every co-shader in scope, with a varying
/// argument, and asks one by its handle.
const SUM_SL: &str = "surface sumco()
{
    shader list[] = getshaders();
    color total = 0;
    uniform float i;
    float w = floor(s * 4) / 4;
    for (i = 0; i < arraylength(list); i += 1)
        total += list[i]->contribution(w);
    color extra = 0;
    shader red = getshader(\"red\");
    if (red != null)
        red->addto(extra, \"k\", floor(t * 4) / 8);
    shader none = getshader(\"nosuch\");
    float missing = 0;
    if (none == null)
        missing = 0.125;
    Ci = total + extra + color(0, missing, 0);
    Oi = 1;
}
";

/// A class light with a method of its own besides `light`.
const KEYLIGHT_SL: &str =
    "class keylight(float intensity = 1; color lightcolor = 1; string __category = \"key\")
{
    public void light(output vector L; output color Cl) {
        illuminate(point \"shader\" (0, 0, 0)) { Cl = intensity * lightcolor; }
    }
    public color tint(float k) { return intensity * lightcolor * k; }
}
";

/// Loops over the lights calling their `tint`, reads a parameter of each
/// with `getvar`, counts the lights of one category and finds one light
/// by its handle.
const LOOP_SL: &str = "surface looplights()
{
    shader lights[] = getlights();
    shader keys[] = getlights(\"category\", \"key\");
    color sum = 0;
    float total = 0;
    uniform float i;
    for (i = 0; i < arraylength(lights); i += 1) {
        float k = 0;
        if (getvar(lights[i], \"intensity\", k) == 1)
            total += k;
        sum += lights[i]->tint(floor(s * 4) / 4);
    }
    shader fill = getlight(\"fill\");
    float found = 0;
    if (fill != null)
        found = 1;
    Ci = sum + color(0, arraylength(keys) / 8 + total / 4, found / 2);
    Oi = 1;
}
";

/// The square [0, 1]² at z = 1 with s across and t down the image.
const SQUARE: &str = "Patch \"bilinear\" \"P\" [0 1 1  1 1 1  0 0 1  1 0 1]\n";

fn write_shaders(dir: &Path) {
    for (file, text) in
        [("tint.sl", TINT_SL), ("sumco.sl", SUM_SL), ("keylight.sl", KEYLIGHT_SL), ("looplights.sl", LOOP_SL)]
    {
        std::fs::write(dir.join(file), text).unwrap();
    }
}

/// Renders `world` then the square at SIDE × SIDE in floats
/// (orthographic, the screen [0, 1]², no filtering across pixels) and
/// returns RGB per pixel.
fn render(name: &str, world: &str) -> Vec<[f32; 3]> {
    let dir = scratch(name);
    write_shaders(&dir);
    let pixels = render_unit_screen(&dir, SIDE, &format!("{world}\n{SQUARE}"));
    let _ = std::fs::remove_dir_all(&dir);
    pixels
}

fn assert_cells(pixels: &[[f32; 3]], want: impl Fn(f32, f32) -> [f32; 3]) {
    common::assert_cells(pixels, SIDE, CELLS, want)
}

#[test]
fn getshaders_sums_the_contributions_of_the_coshaders_in_scope() {
    let pixels = render(
        "coshaders-sum",
        "AttributeBegin\nShader \"tint\" \"green\" \"color c\" [0 1 0]\nAttributeEnd\n\
         Shader \"tint\" \"red\" \"color c\" [0.5 0 0] \"float gain\" [1]\n\
         Shader \"tint\" \"blue\" \"color c\" [0 0 0.25] \"float gain\" [2]\n\
         Surface \"sumco\"",
    );
    // "green" ended with its attribute block. w = i/4: red gives
    // (0.5, 0, 0)·1·w, blue (0, 0, 0.25)·2·w; red's addto adds
    // (0.5, 0, 0)·j/8; "nosuch" is null, which adds 0.125 green.
    assert_cells(&pixels, |i, j| {
        let w = i / 4.0;
        [0.5 * w + 0.5 * j / 8.0, 0.125, 0.5 * w]
    });
}

#[test]
fn a_coshader_declared_again_under_its_handle_replaces_the_first() {
    let pixels = render(
        "coshaders-replace",
        "Shader \"tint\" \"red\" \"color c\" [1 1 1]\n\
         Shader \"tint\" \"red\" \"color c\" [0.5 0 0]\n\
         Surface \"sumco\"",
    );
    assert_cells(&pixels, |i, j| [0.5 * i / 4.0 + 0.5 * j / 8.0, 0.125, 0.0]);
}

#[test]
fn a_surface_loops_over_getlights_calling_a_light_method() {
    let pixels = render(
        "coshaders-lights",
        "LightSource \"keylight\" 1 \"float intensity\" [0.25] \"color lightcolor\" [1 0 0]\n\
         LightSource \"keylight\" \"fill\" \"float intensity\" [0.5] \"color lightcolor\" [0 1 1] \
         \"string __category\" [\"fill\"]\n\
         Surface \"looplights\"",
    );
    // tint(i/4) of each: (0.25, 0, 0)·i/4 + (0, 0.5, 0.5)·i/4; one light
    // of category "key"; intensities 0.25 + 0.5; "fill" found.
    assert_cells(&pixels, |i, _| {
        let k = i / 4.0;
        [0.25 * k, 0.5 * k + 1.0 / 8.0 + 0.75 / 4.0, 0.5 * k + 0.5]
    });
}

/// The mistakes a render can only find on its grids — a method the
/// co-shader lacks, the wrong number or type of arguments, a null handle
/// — each one located message at the call, given once; and in RIB, a
/// co-shader that does not exist or has no handle, at the request.
#[test]
fn coshader_mistakes_are_located_messages() {
    let dir = scratch("coshaders-mistakes");
    write_shaders(&dir);
    let shader = "surface badcalls()
{
    shader red = getshader(\"red\");
    color c = red->colour(1);
    color d = red->contribution(1, 2);
    color e = red->contribution(\"one\");
    float f = red->contribution(1);
    shader none = getshader(\"nosuch\");
    none->addto(c);
    Ci = c + d + e + f;
    Oi = 1;
}
";
    std::fs::write(dir.join("badcalls.sl"), shader).unwrap();
    let rib =
        "Option \"searchpath\" \"shader\" [\".:@\"]\nFormat 8 8 1\nDisplay \"bad.tif\" \"file\" \"rgb\"\n\
               Projection \"orthographic\"\nWorldBegin\n\
               Shader \"nosuchshader\" \"x\"\n\
               Shader \"tint\" \"\"\n\
               Shader \"tint\" \"red\"\n\
               Surface \"badcalls\"\nPatch \"bilinear\" \"P\" [-1 1 1  1 1 1  -1 -1 1  1 -1 1]\nWorldEnd\n";
    std::fs::write(dir.join("bad.rib"), rib).unwrap();
    let out = sheen(&dir, &["render", "bad.rib"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(dir.join("bad.tif").exists(), "the image is still written");
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(stderr, MISTAKES);
}

/// What `sheen render` prints.
const MISTAKES: &str = "\
error: no shader called `nosuchshader` on the shader search path (searched: . (the current directory), @ (built in)); the co-shader is left out
  --> bad.rib:6:8
  |
6 | Shader \"nosuchshader\" \"x\"
  |        ^^^^^^^^^^^^^^

error: `Shader` needs a handle, the name shaders find the co-shader by (`getshader(\"handle\")`); ignoring it
  --> bad.rib:7:15
  |
7 | Shader \"tint\" \"\"
  |               ^^

warning: in shader `badcalls`: the co-shader `tint` (handle \"red\") has no public method `colour` (its public methods are `begin`, `contribution`, `addto`); the call does nothing
  --> ./badcalls.sl:4:15
  |
4 |     color c = red->colour(1);
  |               ^^^^^^^^^^^^^^

error: in shader `badcalls`: `contribution` of the co-shader `tint` (handle \"red\") takes 1 argument, but this call gives 2; the call does nothing
  --> ./badcalls.sl:5:15
  |
5 |     color d = red->contribution(1, 2);
  |               ^^^^^^^^^^^^^^^^^^^^^^^

error: in shader `badcalls`: `contribution` of the co-shader `tint` (handle \"red\") takes `w` as a varying float, but this argument is a uniform string; the call does nothing
  --> ./badcalls.sl:6:15
  |
6 |     color e = red->contribution(\"one\");
  |               ^^^^^^^^^^^^^^^^^^^^^^^^

error: in shader `badcalls`: `contribution` of the co-shader `tint` (handle \"red\") returns a color, but the call uses its result as a float; the call does nothing
  --> ./badcalls.sl:7:15
  |
7 |     float f = red->contribution(1);
  |               ^^^^^^^^^^^^^^^^^^^^

warning: in shader `badcalls`: `->addto()` on a null shader handle does nothing (test the handle with `!= null` first)
  --> ./badcalls.sl:9:5
  |
9 |     none->addto(c);
  |     ^^^^^^^^^^^^^^

5 errors, 2 warnings
";
