//! Shader layers as a user writes them: three layers of a surface chained
//! by `ConnectShaderLayers` on a square whose `s` and `t` are known at
//! every pixel, so the colour the chain must compute is known in closed
//! form there — and is what the image holds, camera rays and traced rays
//! alike.

mod common;

use common::{render_unit_screen, scratch};

const SIDE: usize = 64;
/// Cells along each side of the square.
const CELLS: usize = 4;

/// Layer `a` numbers the cell each point is in (the cell count is a
/// parameter, given on its `ShaderLayer`), and writes a `Ci` a later
/// layer must replace.
const CELLS_SL: &str = "surface cells(uniform float cells = 2; output varying float cell = 0;) {
    cell = floor(s * cells) + cells * floor(t * cells);
    Ci = color(1, 0, 1);
    Oi = 1;
}
";

/// Layer `b` turns a cell number into a colour, and a uniform gain.
const RAMP_SL: &str = "surface ramp(varying float index = 99; uniform float scale = 1;
        output varying color Cout = 0; output uniform float gain = 0;) {
    Cout = color(mod(index, 4) / 4, floor(index / 4) / 4, scale);
    gain = 2 * scale;
}
";

/// Layer `c` scales that colour and adds a bias (fed from a uniform
/// parameter of the first layer into a varying one).
const MIX_SL: &str =
    "surface mix(varying color Cin = color(1, 1, 1); uniform float g = 0; varying float bias = 0;) {
    Ci = Cin * g + bias * color(0.01, 0.02, 0.03);
    Oi = Os;
}
";

/// A mirror: the colour seen along the reflected ray.
const MIRROR_SL: &str =
    "surface tmirror() { vector R = reflect(normalize(I), normalize(N)); Ci = trace(P, R); Oi = 1; }";

/// A layer that returns early on the left half, and one after it.
const EARLY_SL: &str =
    "surface early() { Ci = color(1, 0, 0); Oi = 1; if (s < 0.5) return; Ci = color(0, 1, 0); }";
const LATE_SL: &str = "surface late() { Ci += color(0, 0, 1); }";

/// An atmosphere that shows two parameters of the surface it follows.
const READER_SL: &str = "volume reader() { float scale = -1, cells = -1; surface(\"scale\", scale); surface(\"cells\", cells); Ci = color(scale, cells / 8, 0); }";

/// Displacement layers: the first picks a height per column of cells, the
/// second moves each point that far toward the camera; the surface shows
/// the depth it is left at.
const LIFT_SL: &str = "displacement lift(uniform float steps = 2; output varying float height = 0;) { height = floor(s * steps) / 8; }";
const PUSH_SL: &str =
    "displacement push(varying float amount = 1;) { P += vector(0, 0, -amount); N = calculatenormal(P); }";
const DEPTH_SL: &str = "surface showdepth() { Ci = color(zcomp(P), 0, 0); Oi = 1; }";

/// Two layers with a parameter of one name.
const TINT_A_SL: &str = "surface tinta(varying float k = 0;) { Ci = color(k, 0, 0); Oi = 1; }";
const TINT_B_SL: &str = "surface tintb(varying float k = 0;) { Ci += color(0, k, 0); }";

/// Light layers: the first makes a colour from the lit point (it casts no
/// light itself), the second shines it along +z, scaled.
const GOBO_SL: &str = "light gobo(output varying color Cout = 0;) { Cout = color(xcomp(Ps), ycomp(Ps), 1); }";
const TINTED_SL: &str = "light tinted(varying color tint = 1; uniform float intensity = 1;) {
    solar(vector(0, 0, 1), 0) { Cl = intensity * tint; }
}
";
/// A surface showing the light it receives, whatever its direction.
const LIT_SL: &str = "surface lit() { Ci = 0; illuminance(P) { Ci += Cl; } Oi = 1; }";

const LAYERS: &str = r#"ShaderLayer "surface" "cells" "a" "uniform float cells" [4]
ShaderLayer "surface" "ramp" "b" "float scale" [0.25]
ShaderLayer "surface" "mix" "c"
ConnectShaderLayers "surface" "a" "cell" "b" "index"
ConnectShaderLayers "surface" "b" "Cout" "c" "Cin"
ConnectShaderLayers "surface" "b" "gain" "c" "g"
ConnectShaderLayers "surface" "a" "cells" "c" "bias"
"#;

/// What the chain computes in cell (i, j), in the shaders' f32 arithmetic.
fn chain(i: usize, j: usize) -> [f32; 3] {
    let (cells, scale) = (CELLS as f32, 0.25f32);
    let index = i as f32 + cells * j as f32;
    let cout = [(index % 4.0) / 4.0, (index / 4.0).floor() / 4.0, scale];
    let gain = 2.0 * scale;
    let bias = [0.01f32, 0.02, 0.03];
    std::array::from_fn(|c| cout[c] * gain + cells * bias[c])
}

/// Renders `world` at SIDE × SIDE in floats (orthographic, the screen
/// [0, 1]², no filtering across pixels) and returns RGB per pixel.
fn render(name: &str, world: &str) -> Vec<[f32; 3]> {
    let dir = scratch(name);
    for (file, text) in [
        ("cells.sl", CELLS_SL),
        ("ramp.sl", RAMP_SL),
        ("mix.sl", MIX_SL),
        ("tmirror.sl", MIRROR_SL),
        ("early.sl", EARLY_SL),
        ("late.sl", LATE_SL),
        ("reader.sl", READER_SL),
        ("lift.sl", LIFT_SL),
        ("push.sl", PUSH_SL),
        ("showdepth.sl", DEPTH_SL),
        ("tinta.sl", TINT_A_SL),
        ("tintb.sl", TINT_B_SL),
        ("gobo.sl", GOBO_SL),
        ("tinted.sl", TINTED_SL),
        ("lit.sl", LIT_SL),
    ] {
        std::fs::write(dir.join(file), text).unwrap();
    }
    let pixels = render_unit_screen(&dir, SIDE, world);
    let _ = std::fs::remove_dir_all(&dir);
    pixels
}

/// The square [0, 1]² at z = 1 with s across and t down the image, as
/// raster x / SIDE and raster y / SIDE.
const SQUARE: &str = "Patch \"bilinear\" \"P\" [0 1 1  1 1 1  0 0 1  1 0 1]\n";

/// Every pixel at least three pixels inside its cell (away from the
/// micropolygons that straddle a cell's edge) against the chain.
fn assert_chain(pixels: &[[f32; 3]], x0: usize, width: usize) {
    let cell = SIDE / CELLS;
    for y in 0..SIDE {
        for x in x0..x0 + width {
            let (fx, fy) = ((x - x0) * CELLS * cell / width % cell, y % cell);
            if !(3..cell - 3).contains(&fx) || !(3..cell - 3).contains(&fy) {
                continue;
            }
            let (i, j) = ((x - x0) * CELLS / width, y / cell);
            let (got, want) = (pixels[y * SIDE + x], chain(i, j));
            for c in 0..3 {
                assert!(
                    (got[c] - want[c]).abs() < 1e-6,
                    "pixel ({x}, {y}) in cell ({i}, {j}): {got:?}, want {want:?}"
                );
            }
        }
    }
}

#[test]
fn three_chained_layers_give_the_colour_the_chain_computes() {
    let pixels = render("layers-chain", &format!("{LAYERS}{SQUARE}"));
    assert_chain(&pixels, 0, SIDE);
}

/// Seen in a mirror facing the camera one unit behind it, the layered
/// square (hidden from the camera) shows each point where the camera
/// would see it directly: the hits are shaded with all three layers.
#[test]
fn traced_rays_see_the_layered_shader_too() {
    let world = format!(
        "AttributeBegin\nAttribute \"visibility\" \"camera\" [0] \"specular\" [1]\n{LAYERS}{SQUARE}AttributeEnd\n\
         Surface \"tmirror\"\nPolygon \"P\" [0 1 2  1 1 2  1 0 2  0 0 2]\n"
    );
    let pixels = render("layers-traced", &world);
    assert_chain(&pixels, 0, SIDE);
}

/// A `return` ends its own layer only: the next layer still runs on every
/// point and sees the `Ci` each point was left with.
#[test]
fn a_layer_that_returns_ends_only_itself() {
    let layers = "ShaderLayer \"surface\" \"early\" \"a\"\nShaderLayer \"surface\" \"late\" \"b\"\n";
    let pixels = render("layers-return", &format!("{layers}{SQUARE}"));
    for y in 0..SIDE {
        for x in (0..SIDE / 2 - 2).chain(SIDE / 2 + 2..SIDE) {
            let want = if x < SIDE / 2 { [1.0, 0.0, 1.0] } else { [0.0, 1.0, 1.0] };
            assert_eq!(pixels[y * SIDE + x], want, "pixel ({x}, {y})");
        }
    }
}

/// Message passing finds each layer's parameters as its `ShaderLayer`
/// gave them (`scale` of the second layer, `cells` of the first), as it
/// reads any shader's instance values.
#[test]
fn message_passing_reads_the_layers_parameters() {
    let pixels = render("layers-messages", &format!("Atmosphere \"reader\"\n{LAYERS}{SQUARE}"));
    assert!(pixels.iter().all(|p| *p == [0.25, 0.5, 0.0]), "{:?}", &pixels[..4]);
}

/// Displacement layers chain as surface ones do: the image shows each
/// column of cells at the depth the two layers put it.
#[test]
fn displacement_layers_move_the_points_as_the_chain_says() {
    let world = "Attribute \"displacementbound\" \"sphere\" [0.5]\nSurface \"showdepth\"\n\
                 ShaderLayer \"displacement\" \"lift\" \"a\" \"steps\" [4]\nShaderLayer \"displacement\" \"push\" \"b\"\n\
                 ConnectShaderLayers \"displacement\" \"a\" \"height\" \"b\" \"amount\"\n";
    let pixels = render("layers-displacement", &format!("{world}{SQUARE}"));
    let cell = SIDE / CELLS;
    for y in 0..SIDE {
        for x in (0..SIDE).filter(|x| (3..cell - 3).contains(&(x % cell))) {
            let want = 1.0 - (x / cell) as f32 / 8.0;
            let got = pixels[y * SIDE + x];
            assert!(
                (got[0] - want).abs() < 1e-6 && got[1] == 0.0,
                "pixel ({x}, {y}): {got:?}, want depth {want}"
            );
        }
    }
}

/// A primitive variable reaches every layer with a parameter of its name.
#[test]
fn a_primitive_variable_reaches_every_layer_that_has_it() {
    let world = "ShaderLayer \"surface\" \"tinta\" \"a\"\nShaderLayer \"surface\" \"tintb\" \"b\"\n\
                 Patch \"bilinear\" \"P\" [0 1 1  1 1 1  0 0 1  1 0 1] \"varying float k\" [0.5 0.5 0.5 0.5]\n";
    let pixels = render("layers-primvar", world);
    assert!(pixels.iter().all(|p| *p == [0.5, 0.5, 0.0]), "{:?}", &pixels[..4]);
}

/// A layered light is one light, its handle its first layer's name: the
/// right half, declared when only the first layer (which casts no light)
/// was, is black; the top left, declared after the second layer and the
/// connection, shows the chain's colour at each lit point; the bottom left,
/// after `Illuminate "g" 0`, is black again.
#[test]
fn light_layers_chain_and_answer_to_the_first_layers_name() {
    let world = "Surface \"lit\"\nShaderLayer \"light\" \"gobo\" \"g\"\n\
                 Patch \"bilinear\" \"P\" [0.5 1 1  1 1 1  0.5 0 1  1 0 1]\n\
                 ShaderLayer \"light\" \"tinted\" \"t\" \"float intensity\" [0.5]\n\
                 ConnectShaderLayers \"light\" \"g\" \"Cout\" \"t\" \"tint\"\n\
                 Patch \"bilinear\" \"P\" [0 1 1  0.5 1 1  0 0.5 1  0.5 0.5 1]\n\
                 Illuminate \"g\" 0\n\
                 Patch \"bilinear\" \"P\" [0 0.5 1  0.5 0.5 1  0 0 1  0.5 0 1]\n";
    let pixels = render("layers-light", world);
    // Constant shading: a pixel shows a shading point within a
    // micropolygon (about a pixel) of its centre.
    let step = 1.0 / SIDE as f32;
    for y in 1..SIDE - 1 {
        for x in (1..SIDE / 2 - 1).chain(SIDE / 2 + 1..SIDE - 1) {
            let got = pixels[y * SIDE + x];
            let (wx, wy) = ((x as f32 + 0.5) * step, 1.0 - (y as f32 + 0.5) * step);
            let lit = x < SIDE / 2 && y < SIDE / 2 - 1;
            let dark = x > SIDE / 2 || y > SIDE / 2;
            if lit {
                let want = [0.5 * wx, 0.5 * wy, 0.5];
                assert!(
                    (0..3).all(|c| (got[c] - want[c]).abs() <= step),
                    "pixel ({x}, {y}): {got:?}, want {want:?}"
                );
            } else if dark {
                assert_eq!(got, [0.0; 3], "pixel ({x}, {y})");
            }
        }
    }
}
