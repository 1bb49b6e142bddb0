//! The display drivers as files: OpenEXR channels and precision, the depth
//! file's layout and matrices, several displays of one frame, and
//! `--stats`.

use std::path::PathBuf;
use std::process::Command;

const SCENE: &str = "Format 32 24 1
PixelSamples 2 2
Display \"out.exr\" \"openexr\" \"rgba\"
Display \"+depth.z\" \"zfile\" \"z\"
Display \"+float.exr\" \"openexr\" \"rgb\" \"quantize\" [0 0 0 0]
Projection \"perspective\" \"fov\" [60]
WorldBegin
Translate 0 0 3
Sphere 1 -1 1 360
WorldEnd
";

fn render(name: &str) -> (PathBuf, String) {
    let dir = std::env::temp_dir().join(format!("sheen-outputs-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("s.rib"), SCENE).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sheen"))
        .args(["render", "--stats", "s.rib"])
        .current_dir(&dir)
        .env_remove("SHEEN_SHADERS")
        .env("SHEEN_SHADER_CACHE", dir.join("shader-cache"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    (dir, String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn openexr_holds_half_or_float_channels_by_quantize() {
    use exr::prelude::*;
    let (dir, _) = render("exr");
    for (file, names, half) in
        [("out.exr", &["A", "B", "G", "R"][..], true), ("float.exr", &["B", "G", "R"][..], false)]
    {
        let image = read_all_flat_layers_from_file(dir.join(file)).unwrap();
        let layer = &image.layer_data[0];
        assert_eq!((layer.size.width(), layer.size.height()), (32, 24));
        let channels = &layer.channel_data.list;
        let got: Vec<String> = channels.iter().map(|c| c.name.to_string()).collect();
        assert_eq!(got, names, "{file}");
        for c in channels {
            assert_eq!(matches!(c.sample_data, FlatSamples::F16(_)), half, "{file} {}", c.name);
        }
        // The middle of the sphere is covered; a corner is empty.
        let at =
            |c: usize, x: usize, y: usize| channels[c].sample_data.value_by_flat_index(y * 32 + x).to_f32();
        let red = names.iter().position(|n| *n == "R").unwrap();
        assert!(at(red, 16, 12) > 0.5 && at(red, 0, 0) == 0.0, "{file}");
        if half {
            assert_eq!((at(0, 16, 12), at(0, 0, 0)), (1.0, 0.0), "alpha");
        }
    }
}

#[test]
fn the_depth_file_holds_depths_and_the_camera_matrices() {
    let (dir, _) = render("depth");
    let bytes = std::fs::read(dir.join("depth.z")).unwrap();
    let u32_at = |k: usize| u32::from_le_bytes(bytes[k..k + 4].try_into().unwrap());
    let f32_at = |k: usize| f32::from_le_bytes(bytes[k..k + 4].try_into().unwrap());
    assert_eq!((u32_at(0), u32_at(4), u32_at(8)), (0x2f08_67ab, 32, 24));
    assert_eq!(bytes.len(), 12 + 2 * 64 + 32 * 24 * 4);
    let matrix = |start: usize| -> [[f32; 4]; 4] {
        std::array::from_fn(|r| std::array::from_fn(|c| f32_at(start + 4 * (4 * r + c))))
    };
    let (to_ndc, to_camera) = (matrix(12), matrix(76));
    // The world is camera space here.
    for (r, row) in to_camera.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            assert_eq!(*v, if r == c { 1.0 } else { 0.0 });
        }
    }
    // A point on the axis lands in the middle of NDC, one at the top-left
    // corner of the screen window (x = −(4/3)·tan 30°·z, y = tan 30°·z) at
    // NDC (0, 0).
    let ndc = |p: [f32; 3]| {
        let v: Vec<f32> = (0..4)
            .map(|c| p[0] * to_ndc[0][c] + p[1] * to_ndc[1][c] + p[2] * to_ndc[2][c] + to_ndc[3][c])
            .collect();
        (v[0] / v[3], v[1] / v[3])
    };
    let (x, y) = ndc([0.0, 0.0, 5.0]);
    assert!((x - 0.5).abs() < 1e-5 && (y - 0.5).abs() < 1e-5, "{x} {y}");
    let t = 30f32.to_radians().tan();
    let (x, y) = ndc([-4.0 / 3.0 * t * 2.0, t * 2.0, 2.0]);
    assert!(x.abs() < 1e-5 && y.abs() < 1e-5, "{x} {y}");
    // Depths: the sphere's nearest point is at z = 2; nothing in the corner.
    let depth = |x: usize, y: usize| f32_at(140 + 4 * (y * 32 + x));
    assert!((depth(16, 12) - 2.0).abs() < 0.01, "{}", depth(16, 12));
    assert_eq!(depth(0, 0), 1e38);
}

#[test]
fn stats_count_the_work_of_each_render() {
    let (_, stderr) = render("stats");
    for line in ["primitives 1\n", "buckets 1\n"] {
        assert!(stderr.contains(line), "{stderr}");
    }
    assert!(stderr.contains("micropolygons ") && stderr.contains(" cpu\n"), "{stderr}");
}
