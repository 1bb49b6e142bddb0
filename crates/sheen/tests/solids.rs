//! Constructive solid geometry against its closed form: two and three
//! overlapping spheres in flat colours (the `constant` surface, one colour
//! each), seen orthographically, combined by each operation and nested.
//! Every pixel must show the colour of the first boundary of the combined
//! solid along its ray, which the test finds from the ray's intervals
//! through the spheres and the set operations. Only pixels within half a
//! pixel of a silhouette or of an intersection curve (where the colour
//! the closed form gives changes inside the pixel, grown by half a pixel
//! for the facets of the diced spheres) may differ; every other pixel must
//! be within 2/255 of the closed form in every channel.

mod common;

use common::*;
use std::process::Command;

/// The spheres: centre (world, the camera at the origin looking down +z)
/// and radius, and the colour of each.
const SPHERES: [([f64; 3], f64); 3] =
    [([-0.3, 0.0, 10.0], 0.6), ([0.3, 0.1, 10.2], 0.55), ([0.0, -0.35, 9.9], 0.5)];
const COLOURS: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// A combination of the spheres, as the RIB writes it and as the test
/// evaluates it.
enum Solid {
    Sphere(usize),
    Union(Vec<Solid>),
    Intersection(Vec<Solid>),
    Difference(Vec<Solid>),
}

use Solid::*;

impl Solid {
    fn rib(&self, out: &mut String) {
        let (op, children) = match self {
            Sphere(i) => {
                let ([x, y, z], r) = SPHERES[*i];
                let [cr, cg, cb] = COLOURS[*i];
                out.push_str(&format!(
                    "SolidBegin \"primitive\" AttributeBegin Color {cr} {cg} {cb} Translate {x} {y} {z} Sphere {r} -{r} {r} 360 AttributeEnd SolidEnd\n"
                ));
                return;
            }
            Union(c) => ("union", c),
            Intersection(c) => ("intersection", c),
            Difference(c) => ("difference", c),
        };
        out.push_str(&format!("SolidBegin \"{op}\"\n"));
        for c in children {
            c.rib(out);
        }
        out.push_str("SolidEnd\n");
    }

    /// Whether depth z along the ray through (x, y) is inside, the
    /// spheres placed at `at`.
    fn contains(&self, at: &Places, x: f64, y: f64, z: f64) -> bool {
        match self {
            Sphere(i) => interval(at, *i, x, y).is_some_and(|(a, b)| a < z && z < b),
            Union(c) => c.iter().any(|s| s.contains(at, x, y, z)),
            Intersection(c) => c.iter().all(|s| s.contains(at, x, y, z)),
            Difference(c) => c[0].contains(at, x, y, z) && !c[1..].iter().any(|s| s.contains(at, x, y, z)),
        }
    }

    fn spheres(&self, out: &mut Vec<usize>) {
        match self {
            Sphere(i) => out.push(*i),
            Union(c) | Intersection(c) | Difference(c) => c.iter().for_each(|s| s.spheres(out)),
        }
    }
}

/// Where the spheres are.
type Places = [([f64; 3], f64); 3];

/// The depths where the ray through (x, y) enters and leaves sphere `i`.
fn interval(at: &Places, i: usize, x: f64, y: f64) -> Option<(f64, f64)> {
    let ([cx, cy, cz], r) = at[i];
    let d2 = (x - cx).powi(2) + (y - cy).powi(2);
    (d2 < r * r).then(|| {
        let h = (r * r - d2).sqrt();
        (cz - h, cz + h)
    })
}

/// The colour the ray through (x, y) sees: the sphere of the first
/// boundary of `solid` beyond depth `near` (where inside changes), plus
/// the plain spheres `plain`, which bound nothing; black where nothing is.
fn first_boundary(solid: &Solid, plain: &[usize], near: f64, x: f64, y: f64) -> [f64; 3] {
    first_boundary_at(&SPHERES, solid, plain, near, x, y)
}

/// [`first_boundary`] with the spheres placed at `at`.
fn first_boundary_at(at: &Places, solid: &Solid, plain: &[usize], near: f64, x: f64, y: f64) -> [f64; 3] {
    let mut used = vec![];
    solid.spheres(&mut used);
    let mut ends: Vec<(f64, usize)> = used
        .iter()
        .filter_map(|&i| interval(at, i, x, y).map(|(a, b)| [(a, i), (b, i)]))
        .flatten()
        .filter(|&(z, _)| z > near)
        .collect();
    ends.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut seen = ends
        .iter()
        .find(|&&(z, _)| solid.contains(at, x, y, z - 1e-9) != solid.contains(at, x, y, z + 1e-9))
        .copied();
    for &i in plain {
        if let Some((a, _)) = interval(at, i, x, y).filter(|&(a, _)| a > near) {
            if seen.is_none_or(|(z, _)| a < z) {
                seen = Some((a, i));
            }
        }
    }
    seen.map_or([0.0; 3], |(_, i)| COLOURS[i])
}

/// One frame: the combination, plain spheres beside it, the near
/// clipping plane.
struct Case {
    name: &'static str,
    solid: Solid,
    plain: Vec<usize>,
    near: f64,
}

fn case(name: &'static str, solid: Solid) -> Case {
    Case { name, solid, plain: vec![], near: 0.1 }
}

/// Raster (i, j) to screen (x, y).
fn screen(i: f64, j: f64) -> (f64, f64) {
    let step = 2.0 * HALF_WIDTH / SIZE as f64;
    (-HALF_WIDTH + i * step, HALF_WIDTH - j * step)
}

#[test]
fn overlapping_spheres_show_the_first_boundary_of_each_combination() {
    let s = Sphere;
    let cases = vec![
        case("union-2", Union(vec![s(0), s(1)])),
        case("intersection-2", Intersection(vec![s(0), s(1)])),
        case("difference-2", Difference(vec![s(0), s(1)])),
        case("difference-2-reversed", Difference(vec![s(1), s(0)])),
        case("union-3", Union(vec![s(0), s(1), s(2)])),
        case("intersection-3", Intersection(vec![s(0), s(1), s(2)])),
        case("difference-3", Difference(vec![s(0), s(1), s(2)])),
        case("union-minus-one", Difference(vec![Union(vec![s(0), s(1)]), s(2)])),
        case("one-minus-intersection", Difference(vec![s(0), Intersection(vec![s(1), s(2)])])),
        case("nested-three-deep", Intersection(vec![Union(vec![s(0), Difference(vec![s(1), s(2)])]), s(1)])),
        // The near plane cuts all three: the eye starts inside some.
        Case { near: 10.0, ..case("union-minus-one-cut", Difference(vec![Union(vec![s(0), s(1)]), s(2)])) },
        // A plain surface among solids bounds nothing and hides as usual.
        Case { plain: vec![2], ..case("plain-beside-difference", Difference(vec![s(0), s(1)])) },
    ];
    let dir = scratch("solids");
    let mut rib = format!(
        "Format {SIZE} {SIZE} 1\nScreenWindow -{HALF_WIDTH} {HALF_WIDTH} -{HALF_WIDTH} {HALF_WIDTH}\n\
         Projection \"orthographic\"\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nQuantize \"rgba\" 255 0 255 0\n"
    );
    for (k, c) in cases.iter().enumerate() {
        rib.push_str(&format!(
            "FrameBegin {k}\nClipping {} 1000\nDisplay \"{}\" \"png\" \"rgb\"\nWorldBegin\nSurface \"constant\"\n",
            c.near,
            dir.join(format!("{}.png", c.name)).display()
        ));
        c.solid.rib(&mut rib);
        for &i in &c.plain {
            let ([x, y, z], r) = SPHERES[i];
            let [cr, cg, cb] = COLOURS[i];
            rib.push_str(&format!(
                "AttributeBegin Color {cr} {cg} {cb} Translate {x} {y} {z} Sphere {r} -{r} {r} 360 AttributeEnd\n"
            ));
        }
        rib.push_str("WorldEnd\nFrameEnd\n");
    }
    let rib_path = dir.join("solids.rib");
    std::fs::write(&rib_path, &rib).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_sheen"))
        .arg("render")
        .arg(&rib_path)
        .env("SHEEN_SHADER_CACHE", "off")
        .output()
        .unwrap();
    assert!(out.status.success(), "sheen failed:\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty(), "unexpected messages:\n{}", String::from_utf8_lossy(&out.stderr));
    let mut failures = vec![];
    for c in &cases {
        let pixels = read_png(&dir.join(format!("{}.png", c.name)));
        let expect = |x: f64, y: f64| first_boundary(&c.solid, &c.plain, c.near, x, y);
        // The spheres drawn as plain surfaces (what Sheen did before it
        // had solids): the scenes must tell that apart.
        let mut all = vec![];
        c.solid.spheres(&mut all);
        let plain = Union(all.iter().map(|&i| Sphere(i)).collect());
        let plain_colour = |x: f64, y: f64| first_boundary(&plain, &c.plain, c.near, x, y);
        let (mut checked, mut edge, mut wrong, mut coloured, mut unlike_plain) = (0, 0, 0, 0, 0);
        for j in 0..SIZE {
            for i in 0..SIZE {
                let (x, y) = screen(i as f64 + 0.5, j as f64 + 0.5);
                let want = expect(x, y);
                // The closed form over the pixel grown by half a pixel.
                let steady = (0..=8).all(|a| {
                    (0..=8).all(|b| {
                        let (x, y) =
                            screen(i as f64 - 0.5 + a as f64 * 0.25, j as f64 - 0.5 + b as f64 * 0.25);
                        expect(x, y) == want
                    })
                });
                if !steady {
                    edge += 1;
                    continue;
                }
                checked += 1;
                coloured += (want != [0.0; 3]) as usize;
                unlike_plain += (plain_colour(x, y) != want) as usize;
                let got = pixels[(j * SIZE + i) as usize];
                if (0..3).any(|ch| (got[ch] - want[ch]).abs() > 2.0 / 255.0) {
                    wrong += 1;
                    if wrong <= 3 {
                        failures.push(format!(
                            "{}: pixel ({i}, {j}) is {got:?}, the closed form {want:?}",
                            c.name
                        ));
                    }
                }
            }
        }
        eprintln!(
            "{}: {checked} pixels checked ({coloured} of the solid, {unlike_plain} unlike plain spheres), {edge} at edges, {wrong} wrong",
            c.name
        );
        assert!(coloured > 500, "{}: the solid covers only {coloured} pixels", c.name);
        let union_alone = matches!(c.solid, Union(_)) && c.near < 1.0;
        assert!(
            union_alone || unlike_plain > 300,
            "{}: only {unlike_plain} pixels tell it from plain spheres",
            c.name
        );
        if wrong > 0 {
            failures.push(format!("{}: {wrong} of {checked} pixels wrong", c.name));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A subtracted sphere moving across the shutter: each pixel is the
/// closed form averaged over its area and the shutter (the box filter and
/// 4×4 samples a pixel, each at its own time), within what sixteen
/// stratified samples can resolve.
#[test]
fn a_moving_solid_blurs_as_its_closed_form_does() {
    let dir = scratch("solids-moving");
    let image = dir.join("moving.png");
    let ([x, y, z], r) = SPHERES[1];
    let shift = 0.5;
    let rib = format!(
        "Format {SIZE} {SIZE} 1\nScreenWindow -{HALF_WIDTH} {HALF_WIDTH} -{HALF_WIDTH} {HALF_WIDTH}\n\
         Projection \"orthographic\"\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nQuantize \"rgba\" 255 0 255 0\n\
         Shutter 0 1\nDisplay \"{}\" \"png\" \"rgb\"\nWorldBegin\nSurface \"constant\"\n\
         SolidBegin \"difference\"\n{}\
         SolidBegin \"primitive\" AttributeBegin Color 0 1 0 MotionBegin [0 1] Translate {x} {y} {z} Translate {} {y} {z} MotionEnd\n\
         Sphere {r} -{r} {r} 360 AttributeEnd SolidEnd\nSolidEnd\nWorldEnd\n",
        image.display(),
        {
            let mut a = String::new();
            Sphere(0).rib(&mut a);
            a
        },
        x + shift
    );
    let pixels = render_rib(&dir, &rib, &image);
    let solid = Difference(vec![Sphere(0), Sphere(1)]);
    let (mut sum, mut worst, mut moving, mut sum_moving) = (0.0, 0.0f64, 0, 0.0);
    for j in 0..SIZE {
        for i in 0..SIZE {
            let mut want = [0.0; 3];
            let steps = 8;
            for k in 0..steps * steps {
                let t = (k as f64 + 0.5) / (steps * steps) as f64;
                let mut at = SPHERES;
                at[1].0[0] += shift * t;
                let (px, py) = screen(
                    i as f64 + ((k % steps) as f64 + 0.5) / steps as f64,
                    j as f64 + ((k / steps) as f64 + 0.5) / steps as f64,
                );
                let c = first_boundary_at(&at, &solid, &[], 0.1, px, py);
                for ch in 0..3 {
                    want[ch] += c[ch] / (steps * steps) as f64;
                }
            }
            let got = pixels[(j * SIZE + i) as usize];
            let e = (0..3).map(|ch| (got[ch] - want[ch]).abs()).fold(0.0, f64::max);
            sum += e;
            worst = worst.max(e);
            if want.iter().any(|&c| c > 0.05 && c < 0.95) {
                moving += 1;
                sum_moving += e;
            }
        }
    }
    let mean = sum / (SIZE * SIZE) as f64;
    let mean_moving = sum_moving / moving.max(1) as f64;
    eprintln!("moving: mean error {mean:.4} ({mean_moving:.4} over the {moving} blurred pixels), worst pixel {worst:.3}");
    assert!(moving > 400, "only {moving} pixels are blurred");
    assert!(mean < 0.005 && mean_moving < 0.05, "mean error {mean}, {mean_moving} where blurred");
    // Sixteen samples a pixel resolve a blur to about a sixteenth.
    assert!(worst < 0.35, "a pixel is off by {worst}");
}

/// The example scene (examples/solids/solids.rib), smaller, renders
/// without a message (its solids are all closed, its operations known),
/// and to the same bytes on one thread as on two.
#[test]
fn the_example_scene_renders_without_a_word() {
    let dir = scratch("solids-example");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/solids/solids.rib");
    let text = std::fs::read_to_string(root).unwrap();
    assert!(text.contains("Format 640 400 1") && text.contains("SolidBegin \"difference\""));
    let image = dir.join("solids.png");
    let text = text
        .replace("Format 640 400 1", "Format 160 100 1")
        .replace("PixelSamples 4 4", "PixelSamples 2 2")
        .replace("\"solids.png\"", &format!("\"{}\"", image.display()));
    let rib = dir.join("solids.rib");
    std::fs::write(&rib, text).unwrap();
    let mut images = vec![];
    for threads in ["1", "2"] {
        let out = Command::new(env!("CARGO_BIN_EXE_sheen"))
            .args(["render", "--threads", threads])
            .arg(&rib)
            .env("SHEEN_SHADER_CACHE", "off")
            .output()
            .unwrap();
        assert!(out.status.success(), "sheen failed:\n{}", String::from_utf8_lossy(&out.stderr));
        assert!(out.stderr.is_empty(), "unexpected messages:\n{}", String::from_utf8_lossy(&out.stderr));
        images.push(std::fs::read(&image).unwrap());
    }
    assert!(images[0] == images[1], "the image depends on the number of threads");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Partly transparent solids: every boundary of the combined solid along
/// the ray is seen, front to back, each through those before it (with
/// opacity ½ each, the k-th from the front adds ½ᵏ of its colour), and
/// the crossings inside the result or outside it are not seen at all.
#[test]
fn partly_transparent_solids_show_each_boundary_of_the_result() {
    let cases = [
        ("difference", Difference(vec![Sphere(0), Sphere(1)])),
        ("intersection", Intersection(vec![Sphere(0), Sphere(1), Sphere(2)])),
    ];
    let dir = scratch("solids-transparent");
    let mut rib = format!(
        "Format {SIZE} {SIZE} 1\nScreenWindow -{HALF_WIDTH} {HALF_WIDTH} -{HALF_WIDTH} {HALF_WIDTH}\n\
         Projection \"orthographic\"\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nQuantize \"rgba\" 255 0 255 0\n"
    );
    for (k, (name, solid)) in cases.iter().enumerate() {
        rib.push_str(&format!(
            "FrameBegin {k}\nDisplay \"{}\" \"png\" \"rgb\"\nWorldBegin\nSurface \"constant\"\nOpacity 0.5 0.5 0.5\n",
            dir.join(format!("{name}.png")).display()
        ));
        solid.rib(&mut rib);
        rib.push_str("WorldEnd\nFrameEnd\n");
    }
    let rib_path = dir.join("transparent.rib");
    std::fs::write(&rib_path, &rib).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_sheen")).arg("render").arg(&rib_path).output().unwrap();
    assert!(out.status.success() && out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
    // Every boundary of `solid` along the ray through (x, y), composited.
    let expect = |solid: &Solid, x: f64, y: f64| -> [f64; 3] {
        let mut used = vec![];
        solid.spheres(&mut used);
        let mut ends: Vec<(f64, usize)> = used
            .iter()
            .filter_map(|&i| interval(&SPHERES, i, x, y).map(|(a, b)| [(a, i), (b, i)]))
            .flatten()
            .collect();
        ends.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (mut c, mut through) = ([0.0; 3], 1.0);
        for (z, i) in ends {
            if solid.contains(&SPHERES, x, y, z - 1e-9) != solid.contains(&SPHERES, x, y, z + 1e-9) {
                through *= 0.5;
                for ch in 0..3 {
                    c[ch] += through * COLOURS[i][ch];
                }
            }
        }
        c
    };
    for (name, solid) in &cases {
        let pixels = read_png(&dir.join(format!("{name}.png")));
        let (mut checked, mut wrong, mut layered) = (0, 0, 0);
        for j in 0..SIZE {
            for i in 0..SIZE {
                let (x, y) = screen(i as f64 + 0.5, j as f64 + 0.5);
                let want = expect(solid, x, y);
                let steady = (0..=8).all(|a| {
                    (0..=8).all(|b| {
                        let (x, y) =
                            screen(i as f64 - 0.5 + a as f64 * 0.25, j as f64 - 0.5 + b as f64 * 0.25);
                        expect(solid, x, y) == want
                    })
                });
                if !steady {
                    continue;
                }
                checked += 1;
                // Seen through one boundary to another of another colour.
                layered += (want.iter().filter(|&&v| v > 0.0).count() > 1) as usize;
                let got = pixels[(j * SIZE + i) as usize];
                wrong += (0..3).any(|ch| (got[ch] - want[ch]).abs() > 2.0 / 255.0) as usize;
            }
        }
        eprintln!("{name}: {checked} pixels checked, {layered} through two colours, {wrong} wrong");
        assert!(layered > 300, "{name}: only {layered} pixels see two colours");
        assert_eq!(wrong, 0, "{name}: {wrong} of {checked} pixels wrong");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
