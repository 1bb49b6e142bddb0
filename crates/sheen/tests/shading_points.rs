//! Where a micropolygon is shaded (docs/shading-interpolation.md): under
//! constant shading at its centre, so a colour ramp comes out where it is
//! and not half a micropolygon off; and a surface shader that moves P (as
//! old shaders displace) moves the surface under either interpolation,
//! within its `displacementbound`.

use sheen_tex::read_image;
use std::path::PathBuf;
use std::process::Command;

const SIZE: u32 = 40;

/// Renders `world` with the shader `src` (named `name`) under an
/// orthographic camera over [−2, 2]², one sample a pixel at its centre,
/// and returns the red and blue of every pixel.
fn render(name: &str, src: &str, interpolation: &str, world: &str) -> Vec<[f32; 2]> {
    let dir: PathBuf =
        std::env::temp_dir().join(format!("sheen-shading-points-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(format!("{name}.sl")), src).unwrap();
    let rib = format!(
        "Option \"searchpath\" \"shader\" [\".:@\"]\nFormat {SIZE} {SIZE} 1\n\
         ScreenWindow -2 2 -2 2\nProjection \"orthographic\"\nPixelSamples 1 1\n\
         Hider \"hidden\" \"jitter\" [0]\nPixelFilter \"box\" 1 1\nQuantize \"rgba\" 0 0 0 0\n\
         Display \"out.tif\" \"file\" \"rgb\"\nWorldBegin\nShadingInterpolation \"{interpolation}\"\n\
         Surface \"{name}\"\n{world}\nWorldEnd\n"
    );
    std::fs::write(dir.join("s.rib"), rib).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_sheen"))
        .args(["render", "s.rib"])
        .current_dir(&dir)
        .env_remove("SHEEN_SHADERS")
        .env("SHEEN_SHADER_CACHE", "off")
        .output()
        .unwrap();
    assert!(out.status.success() && out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
    let image = read_image(&dir.join("out.tif")).unwrap();
    let pixels = image.data.chunks(3).map(|p| [p[0], p[2]]).collect();
    let _ = std::fs::remove_dir_all(&dir);
    pixels
}

#[test]
fn a_constant_micropolygon_shows_the_value_at_its_centre() {
    // Blue rises from 0 at the left edge to 1 at the right across a square
    // diced into micropolygons 4 pixels wide: each shows the ramp's value at
    // its centre, so along a row the pixels are right on average (a
    // corner's value would be 2 pixels, 0.05, short everywhere).
    let ramp = "surface ramp() { Ci = color(0, 0, (xcomp(P) + 2) / 4); Oi = 1; }";
    let square = "ShadingRate 16\nPolygon \"P\" [-2 -2 5  -2 2 5  2 2 5  2 -2 5]";
    let pixels = render("ramp", ramp, "constant", square);
    let row = (SIZE / 2 * SIZE) as usize;
    let bias: f32 =
        (0..SIZE as usize).map(|x| pixels[row + x][1] - (x as f32 + 0.5) / SIZE as f32).sum::<f32>()
            / SIZE as f32;
    let steps = (1..SIZE as usize).filter(|&x| pixels[row + x][1] != pixels[row + x - 1][1]).count();
    assert!(steps < 20, "constant micropolygons are flat: {steps} changes along the row");
    assert!(bias.abs() < 0.01, "the ramp is off by {bias} on average");
}

#[test]
fn a_surface_shader_that_moves_p_moves_the_surface() {
    // P pushed out by 0.3 along N: the unit sphere covers a disc of radius
    // 1.3, under either interpolation, and its displacement bound holds
    // for the surface shader as for a displacement shader (no warning: its
    // micropolygons reach buckets its undisplaced bound does not).
    let grow = "surface grow() { P += normalize(N) * 0.3; Ci = 1; Oi = 1; }";
    for interpolation in ["constant", "smooth"] {
        let pixels = render(
            &format!("grow-{interpolation}"),
            grow,
            interpolation,
            "Attribute \"displacementbound\" \"sphere\" [0.4]\nTranslate 0 0 5\nSphere 1 -1 1 360",
        );
        let covered = pixels.iter().filter(|p| p[0] > 0.5).count() as f32;
        let pixel_area = (4.0 / SIZE as f32).powi(2);
        let want = std::f32::consts::PI * 1.3 * 1.3 / pixel_area;
        assert!((covered / want - 1.0).abs() < 0.05, "{interpolation}: {covered} pixels, want {want}");
    }
}
