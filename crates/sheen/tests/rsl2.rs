//! RSL 2.0 as a user writes it — a shader class, a struct passed through a
//! function, a resizable array — rendered on a square whose `s` and `t`
//! are known at every pixel. Each shader computes a colour that is
//! constant over each of 4 × 4 cells of the square, so every pixel away
//! from a cell's edge must hold exactly the value worked out here.

mod common;

use common::{render_unit_screen, scratch};
use std::process::Command;

const SIDE: usize = 32;
/// Cells along each side of the square.
const CELLS: usize = 4;

/// A class surface: `begin` computes a uniform and a varying member from
/// the parameters, a private method scales one by the other, and
/// `surface` uses it.
const CLASS_SL: &str = "class tinted(float Kd = 0.5; color tint = color(1, 0.5, 0.25))
{
    varying color m_base = 0;
    uniform float m_scale = 0;

    public void begin() {
        m_scale = 2 * Kd;
        m_base = tint * floor(s * 4) / 4;
    }
    private color scaled(color c) { return c * m_scale; }
    public void surface(output color Ci, Oi) {
        Oi = 1;
        Ci = scaled(m_base) + color(0, 0, floor(t * 4) / 8);
    }
}
";

/// A class without `surface`: the renderer runs `prelighting`, `lighting`
/// and `postlighting` in that order, each seeing what the last one left.
const STAGES_SL: &str = "class staged()
{
    varying float m_cell = -1;
    public void postlighting(output color Ci, Oi) { Ci = Ci * 0.5 + color(0, 0, m_cell / 8); }
    public void prelighting(output color Ci, Oi) { m_cell = floor(s * 4); Ci = 1; Oi = 1; }
    public void lighting(output color Ci, Oi) { Ci = color(m_cell / 4, Ci[1] / 2, 0); }
}
";

/// A struct with defaults, passed to a function that reads one and
/// writes an `output` one.
const STRUCT_SL: &str = "struct Mat {
    float Kd = 0.5;
    varying color tint = color(1, 0.5, 0.25);
};

float weigh(Mat m; output Mat o) {
    o->Kd = m->Kd * 2;
    return m->Kd;
}

surface structs(float gain = 1)
{
    Mat a;
    Mat b;
    a->tint = color(floor(s * 4) / 4, floor(t * 4) / 4, 0);
    float k = weigh(a, b);
    Ci = a->tint * k * b->Kd * gain + b->tint * 0.25;
    Oi = 1;
}
";

/// A resizable array grown with `push`, summed, and shrunk with `pop`.
const DYN_SL: &str = "surface grow()
{
    float a[];
    uniform float i;
    float c = floor(s * 4) + 4 * floor(t * 4);
    for (i = 0; i < 4; i += 1)
        push(a, c + i);
    float sum = 0;
    for (i = 0; i < arraylength(a); i += 1)
        sum += a[i];
    float last = pop(a);
    Ci = color(sum / 128, last / 32, arraylength(a) / 4);
    Oi = 1;
}
";

/// Renders `surface` (a `Surface` request) on the square at SIDE × SIDE
/// in floats (orthographic, the screen [0, 1]², no filtering across
/// pixels) and returns RGB per pixel.
fn render(name: &str, surface: &str) -> Vec<[f32; 3]> {
    let dir = scratch(name);
    for (file, text) in
        [("tinted.sl", CLASS_SL), ("staged.sl", STAGES_SL), ("structs.sl", STRUCT_SL), ("grow.sl", DYN_SL)]
    {
        std::fs::write(dir.join(file), text).unwrap();
    }
    let pixels = render_unit_screen(&dir, SIDE, &format!("{surface}\n{SQUARE}"));
    let _ = std::fs::remove_dir_all(&dir);
    pixels
}

/// The square [0, 1]² at z = 1 with s across and t down the image, as
/// raster x / SIDE and raster y / SIDE.
const SQUARE: &str = "Patch \"bilinear\" \"P\" [0 1 1  1 1 1  0 0 1  1 0 1]\n";

fn assert_cells(pixels: &[[f32; 3]], want: impl Fn(f32, f32) -> [f32; 3]) {
    common::assert_cells(pixels, SIDE, CELLS, want)
}

#[test]
fn a_class_member_set_in_begin_is_seen_by_surface() {
    let pixels = render("rsl2-class", "Surface \"tinted\" \"Kd\" [0.75]");
    // m_scale = 2 · 0.75; m_base = tint · i/4.
    assert_cells(&pixels, |i, j| {
        let (scale, cell) = (2.0 * 0.75f32, i / 4.0);
        [1.0 * cell * scale, 0.5 * cell * scale, 0.25 * cell * scale + j / 8.0]
    });
}

#[test]
fn a_class_without_surface_runs_prelighting_lighting_postlighting_in_order() {
    let pixels = render("rsl2-stages", "Surface \"staged\"");
    // prelighting: Ci = 1; lighting: (i/4, 1/2, 0); postlighting: half, plus i/8 in blue.
    assert_cells(&pixels, |i, _| [i / 4.0 * 0.5, 0.25, i / 8.0]);
}

#[test]
fn a_struct_goes_through_a_function_by_reference() {
    let pixels = render("rsl2-struct", "Surface \"structs\" \"gain\" [2]");
    // k = a.Kd = 0.5; b.Kd = 1; b.tint stays at its default.
    assert_cells(&pixels, |i, j| {
        let tint = [i / 4.0, j / 4.0, 0.0];
        let default = [1.0f32, 0.5, 0.25];
        std::array::from_fn(|c| tint[c] * 0.5 * 1.0 * 2.0 + default[c] * 0.25)
    });
}

#[test]
fn a_resizable_array_grows_with_push_and_sums() {
    let pixels = render("rsl2-dynamic", "Surface \"grow\"");
    // c = i + 4j; pushed c, c+1, c+2, c+3: sum 4c + 6, popped c + 3, 3 left.
    assert_cells(&pixels, |i, j| {
        let c = i + 4.0 * j;
        [(4.0 * c + 6.0) / 128.0, (c + 3.0) / 32.0, 3.0 / 4.0]
    });
}

/// Lengths a resizable array cannot have: one located error each at run
/// time (the length stops at 0, or at the most the array may hold on the
/// grid, so no input makes memory run away), and a warning for a `pop` of
/// an empty array; the render fails (exit status 1) but finishes.
#[test]
fn impossible_array_lengths_are_located_errors() {
    let dir = scratch("rsl2-lengths");
    let shader = "surface badsize(float n = -1)
{
    float a[];
    resize(a, n);
    color big[];
    resize(big, 1e9);
    float x = pop(a);
    Ci = x + arraylength(big) * 0;
    Oi = 1;
}
";
    std::fs::write(dir.join("badsize.sl"), shader).unwrap();
    let rib = "Format 8 8 1\nDisplay \"bad.tif\" \"file\" \"rgb\"\nProjection \"orthographic\"\nWorldBegin\n\
               Surface \"badsize\"\nPatch \"bilinear\" \"P\" [-1 1 1  1 1 1  -1 -1 1  1 -1 1]\nWorldEnd\n";
    std::fs::write(dir.join("bad.rib"), rib).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_sheen"))
        .current_dir(&dir)
        .args(["render", "bad.rib"])
        .env("SHEEN_SHADERS", ".")
        .env("SHEEN_SHADER_CACHE", "off")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(dir.join("bad.tif").exists(), "the image is still written");
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(stderr, LENGTH_ERRORS);
}

/// What `sheen render` prints: 69042 colours × 81 points × 3 floats is the
/// most under the 2²⁴-float limit.
const LENGTH_ERRORS: &str = "\
error: in shader `badsize`: `resize` of a resizable array to -1 elements: a length cannot be negative; it is 0
  --> ./badsize.sl:4:5
  |
4 |     resize(a, n);
  |     ^^^^^^^^^^^^

error: in shader `badsize`: `resize` of a resizable array to 1000000000 elements is past the 69042 this array \
may hold on a grid of 81 points; it stops there
  --> ./badsize.sl:6:5
  |
6 |     resize(big, 1e9);
  |     ^^^^^^^^^^^^^^^^

warning: in shader `badsize`: `pop` of an empty resizable array gives 0
  --> ./badsize.sl:7:15
  |
7 |     float x = pop(a);
  |               ^^^^^^

2 errors, 1 warning
";
