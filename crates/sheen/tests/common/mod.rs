//! Helpers for the closed-form tests: the orthographic sphere layout of
//! ARCHITECTURE.md (Testing) rendered by the `sheen` binary, and the error against a model.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub const SIZE: u32 = 201;
pub const HALF_WIDTH: f64 = 1.1;

pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sheen-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Renders `world` (the lights and the sphere's attributes) in the
/// standard layout and returns the RGB values in 0..1.
pub fn render(name: &str, world: &str) -> Vec<[f64; 3]> {
    let dir = scratch(name);
    let image = dir.join("out.png");
    let rib = format!(
        r#"Format {SIZE} {SIZE} 1
ScreenWindow -{HALF_WIDTH} {HALF_WIDTH} -{HALF_WIDTH} {HALF_WIDTH}
Projection "orthographic"
PixelSamples 4 4
PixelFilter "box" 1 1
Quantize "rgba" 255 0 255 0
Display "{}" "png" "rgb"
WorldBegin
{world}
Translate 0 0 1000
Sphere 1 -1 1 360
WorldEnd
"#,
        image.display()
    );
    render_rib(&dir, &rib, &image)
}

/// Renders `rib` (whose display writes the RGB PNG `image`, SIZE × SIZE)
/// from `dir` with no messages, and returns the RGB values in 0..1; `dir`
/// is removed afterwards.
pub fn render_rib(dir: &Path, rib: &str, image: &Path) -> Vec<[f64; 3]> {
    let rib_path = dir.join("scene.rib");
    std::fs::write(&rib_path, rib).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_sheen"))
        .arg("render")
        .arg(&rib_path)
        .env("SHEEN_SHADER_CACHE", "off")
        .output()
        .unwrap();
    assert!(out.status.success(), "sheen failed:\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty(), "unexpected messages:\n{}", String::from_utf8_lossy(&out.stderr));
    let pixels = read_png(image);
    let _ = std::fs::remove_dir_all(dir);
    pixels
}

pub fn read_png(path: &Path) -> Vec<[f64; 3]> {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (SIZE, SIZE));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf[..info.buffer_size()]
        .chunks(3)
        .map(|p| [p[0] as f64 / 255.0, p[1] as f64 / 255.0, p[2] as f64 / 255.0])
        .collect()
}

/// Mean absolute error per channel over the pixels whose centre lies within
/// `radius` of the sphere's centre, against `model(normal)`.
pub fn mean_error(pixels: &[[f64; 3]], radius: f64, model: impl Fn([f64; 3]) -> [f64; 3]) -> [f64; 3] {
    mean_error_between(pixels, 0.0, radius, model)
}

/// The same over the ring of pixels between `inner` and `outer`.
pub fn mean_error_between(
    pixels: &[[f64; 3]],
    inner: f64,
    outer: f64,
    model: impl Fn([f64; 3]) -> [f64; 3],
) -> [f64; 3] {
    let mut sum = [0.0; 3];
    let mut count = 0.0;
    for py in 0..SIZE {
        for px in 0..SIZE {
            let x = -HALF_WIDTH + 2.0 * HALF_WIDTH * (px as f64 + 0.5) / SIZE as f64;
            let y = HALF_WIDTH - 2.0 * HALF_WIDTH * (py as f64 + 0.5) / SIZE as f64;
            let r2 = x * x + y * y;
            if r2 > outer * outer || r2 < inner * inner {
                continue;
            }
            let n = [x, y, -(1.0 - r2).sqrt()];
            let want = model(n);
            let got = pixels[(py * SIZE + px) as usize];
            for c in 0..3 {
                sum[c] += (got[c] - want[c].clamp(0.0, 1.0)).abs();
            }
            count += 1.0;
        }
    }
    sum.map(|s| s / count)
}

/// Per pixel whose centre lies within `radius` of the sphere's centre, the
/// largest channel's absolute error against `model` averaged over the
/// pixel (at 8×8 points of it, those off the sphere counting as black:
/// what the box filter of the standard layout makes of the model), sorted.
pub fn pixel_errors(pixels: &[[f64; 3]], radius: f64, model: impl Fn([f64; 3]) -> [f64; 3]) -> Vec<f64> {
    const SUB: usize = 8;
    let step = 2.0 * HALF_WIDTH / SIZE as f64;
    let mut errors = vec![];
    for py in 0..SIZE {
        for px in 0..SIZE {
            let x0 = -HALF_WIDTH + step * px as f64;
            let y0 = HALF_WIDTH - step * py as f64;
            let (cx, cy) = (x0 + 0.5 * step, y0 - 0.5 * step);
            if cx * cx + cy * cy > radius * radius {
                continue;
            }
            let mut want = [0.0; 3];
            for sy in 0..SUB {
                for sx in 0..SUB {
                    let x = x0 + step * (sx as f64 + 0.5) / SUB as f64;
                    let y = y0 - step * (sy as f64 + 0.5) / SUB as f64;
                    let r2 = x * x + y * y;
                    if r2 < 1.0 {
                        let m = model([x, y, -(1.0 - r2).sqrt()]);
                        for c in 0..3 {
                            want[c] += m[c].clamp(0.0, 1.0) / (SUB * SUB) as f64;
                        }
                    }
                }
            }
            let got = pixels[(py * SIZE + px) as usize];
            errors.push((0..3).map(|c| (got[c] - want[c]).abs()).fold(0.0, f64::max));
        }
    }
    errors.sort_by(f64::total_cmp);
    errors
}

pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn normalize(a: [f64; 3]) -> [f64; 3] {
    let l = dot(a, a).sqrt();
    a.map(|v| v / l)
}

/// Runs `sheen ARGS` in `dir` as a user would, with no `SHEEN_SHADERS` and
/// no shader cache.
pub fn sheen(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sheen"))
        .args(args)
        .current_dir(dir)
        .env_remove("SHEEN_SHADERS")
        .env("SHEEN_SHADER_CACHE", "off")
        .output()
        .unwrap()
}

/// Renders `world` (which ends with the geometry) into a `side` × `side`
/// float image in `dir`, orthographic over the screen [0, 1]² with no
/// filtering across pixels, shaders found in `dir` first; checks the
/// render printed nothing and returns RGB per pixel (rows from the top).
pub fn render_unit_screen(dir: &Path, side: usize, world: &str) -> Vec<[f32; 3]> {
    let rib = format!(
        "Option \"searchpath\" \"shader\" [\".:@\"]\nFormat {side} {side} 1\nProjection \"orthographic\"\n\
         ScreenWindow 0 1 0 1\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\nQuantize \"rgba\" 0 0 0 0\n\
         Display \"out.tif\" \"file\" \"rgb\"\nWorldBegin\n{world}WorldEnd\n"
    );
    std::fs::write(dir.join("scene.rib"), rib).unwrap();
    let out = sheen(dir, &["render", "scene.rib"]);
    assert!(out.status.success(), "sheen failed:\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty(), "unexpected messages:\n{}", String::from_utf8_lossy(&out.stderr));
    let mut dec = tiff::decoder::Decoder::new(std::fs::File::open(dir.join("out.tif")).unwrap()).unwrap();
    assert_eq!(dec.dimensions().unwrap(), (side as u32, side as u32));
    match dec.read_image().unwrap() {
        tiff::decoder::DecodingResult::F32(v) => v.chunks(3).map(|p| [p[0], p[1], p[2]]).collect(),
        _ => panic!("not a float image"),
    }
}

/// Every pixel of a `side`² image of `cells`² cells at least two pixels
/// inside its cell (away from the micropolygons that straddle a cell's
/// edge) against `want(i, j)` for cell column i (s) and row j (t).
pub fn assert_cells(pixels: &[[f32; 3]], side: usize, cells: usize, want: impl Fn(f32, f32) -> [f32; 3]) {
    let cell = side / cells;
    let mut checked = 0;
    for y in 0..side {
        for x in 0..side {
            if !(2..cell - 2).contains(&(x % cell)) || !(2..cell - 2).contains(&(y % cell)) {
                continue;
            }
            let (i, j) = ((x / cell) as f32, (y / cell) as f32);
            let (got, want) = (pixels[y * side + x], want(i, j));
            for c in 0..3 {
                assert!(
                    (got[c] - want[c]).abs() < 1e-6,
                    "pixel ({x}, {y}) in cell ({i}, {j}): {got:?}, want {want:?}"
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, (cells * (side / cells - 4)).pow(2));
}
