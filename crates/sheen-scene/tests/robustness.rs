//! Thousands of damaged versions of a scene go through the reader and the
//! state machine: nothing panics, nothing hangs, every diagnostic renders.

mod common;

use common::TestLoader;
use sheen_diag::{render, CollectingReporter, SourceMap};
use sheen_scene::{Frame, Scene};
use std::io::Write;
use std::time::{Duration, Instant};

const SAMPLE: &str = r#"##RenderMan RIB
version 3.03
Declare "amp" "uniform float"
Option "searchpath" "shader" ["shaders:&"]
Format 64 48 1
Projection "perspective" "fov" [40]
ScreenWindow -1.33 1.33 -1 1
PixelSamples 2 2
PixelFilter "gaussian" 2 2
Display "+out.tif" "tiff" "rgba"
Translate 0 0 5
FrameBegin 1
WorldBegin
  LightSource "ambientlight" 1 "intensity" [0.2]
  LightSource "distantlight" "sun" "from" [0 0 0] "to" [1 -1 1]
  AttributeBegin
    Color [1 0.5 0.25] Opacity 1 1 1
    Surface "plastic" "Kd" 0.6 "uniform float Ks" [0.4] "specularcolor" [1 1 1]
    Translate 0 0 1 Rotate 30 0 1 0 Scale 1 2 1
    Sphere 1 -1 1 360 "Cs" [1 0 0 0 1 0 0 0 1 1 1 1]
    Illuminate "sun" 0
    TransformBegin
      ConcatTransform [1 0 0 0 0 1 0 0 0 0 1 0 0 1 0 1]
      Polygon "P" [0 0 0 1 0 0 1 1 0 0 1 0] "varying float temp" [1 2 3 4] "st" [0 0 1 0 1 1 0 1]
    TransformEnd
  AttributeEnd
  Orientation "inside" Sides 1 ShadingRate 0.5
  Cylinder 1 0 1 360
  Surface "matte" "amp" 1 "Ka" "x"
  CoordinateSystem "here"
  Polygon "Pw" [0 0 0 1 1 0 0 1 1 1 0 1]
WorldEnd
FrameEnd
"#;

/// The requests added since the skeleton: every primitive, motion,
/// objects, archives, conditionals, solids and the rest.
const SAMPLE2: &str = r#"Option "user" "string pass" "beauty" "float level" 2
Option "searchpath" "archive" ["${SHEEN_NO_SUCH_VARIABLE}/rib:&"] Shutter 0 1 DepthOfField 8 0.1 5
Hider "hidden" "depthfilter" "min" Quantize "z" 0 0 0 0 ColorSamples [1 0 0 0 1 0 0 0 1] [1 0 0 0 1 0 0 0 1]
ObjectBegin 1 Translate 1 0 0 Sphere 1 -1 1 360 ObjectEnd
ArchiveBegin "lamp" Color 1 0 0 Disk 0 1 360 ArchiveEnd
WorldBegin
IfBegin "$user:pass == 'beauty' && $Option:user:level > 1" ObjectInstance 1 ElseIf "defined(x)" Cone 1 1 360 Else Torus 1 .25 0 360 360 IfEnd
MotionBegin [0 1] Translate 0 0 0 Translate 1 0 0 MotionEnd
MotionBegin [0 1] Sphere 1 -1 1 360 Sphere 2 -2 2 360 MotionEnd
ReadArchive "lamp" ReadArchive "missing.rib"
Procedural "DelayedReadArchive" ["missing.rib"] [-1 1 -1 1 -1 1]
SolidBegin "union" Cylinder 1 0 1 360 SolidEnd
Attribute "displacementbound" "sphere" [0.5] Attribute "user" "float q" [1]
Basis "b-spline" 1 "catmull-rom" 1 Perspective 60 Skew 30 0 1 0 1 0 0
CoordinateSystem "c" ScopedCoordinateSystem "s" CoordSysTransform "c"
GeneralPolygon [4 3] "P" [0 0 0 1 0 0 1 1 0 0 1 0 .2 .2 0 .5 .2 0 .5 .5 0]
PointsGeneralPolygons [1] [3] [0 1 2] "P" [0 0 0 1 0 0 1 1 0]
Patch "bicubic" "P" [0 0 0 1 0 0 2 0 0 3 0 0 0 1 0 1 1 0 2 1 0 3 1 0 0 2 0 1 2 0 2 2 0 3 2 0 0 3 0 1 3 0 2 3 0 3 3 0]
PatchMesh "bilinear" 2 "nonperiodic" 2 "periodic" "Pz" [0 1 2 3]
TrimCurve [1] [2] [0 0 1 1] [0] [1] [2] [0 1] [0 1] [1 1]
NuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "Pw" [0 0 0 1 1 0 0 1 0 1 0 1 1 1 0 1]
SubdivisionMesh "catmull-clark" [4] [0 1 2 3] ["crease" "interpolateboundary"] [2 1 0 0] [0 1] [2] "P" [0 0 0 1 0 0 1 1 0 0 1 0]
Points "P" [0 0 0 1 1 1] "width" [1 2]
Curves "cubic" [4] "nonperiodic" "P" [0 0 0 1 0 0 2 0 0 3 0 0] "constantwidth" 0.1
Blobby 2 [1000 0 1000 0 0 2 0 1] [1] []
Hyperboloid [1 0 0] [0 1 1] 360 Paraboloid 1 0 1 360
WorldEnd
"#;

/// A small deterministic generator (xorshift), so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Reads `bytes` through the whole front end, rendering the diagnostics if
/// asked; returns the time it took.
fn feed(bytes: &[u8], render_all: bool) -> Duration {
    let start = Instant::now();
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut loader = TestLoader::default();
    let mut frames: Vec<Frame> = Vec::new();
    {
        let mut scene = Scene::new(&map, &rep, &mut loader, &mut frames);
        sheen_rib::read_bytes("m.rib", bytes, &map, &mut scene, &rep);
        scene.finish();
    }
    for d in rep.take().iter().filter(|_| render_all) {
        assert!(!render(&map, d).is_empty());
    }
    start.elapsed()
}

fn mutate(rng: &mut Rng, base: &[u8]) -> Vec<u8> {
    const JUNK: &[&[u8]] = &[
        b"[",
        b"]",
        b"\"",
        b"#",
        b"\\",
        b"\n",
        b"\r",
        b" ",
        b"AttributeEnd",
        b"WorldBegin",
        b"WorldEnd",
        b"FrameEnd",
        b"TransformEnd",
        b"1e39",
        b"-",
        b".",
        b"NaN",
        b"'",
        b"$(x)",
        b"\x80",
        b"\xff",
        b"\x00",
        b"\"uniform flaot x\"",
        b"\"P\"",
        b"99999999999",
        b"Sphere",
        b"Polygon",
        b"Illuminate 7 1",
        b"Declare \"a\" \"b\"",
        b"[1 \"a\"]",
        b"MotionBegin [0 1]",
        b"MotionEnd",
        b"ObjectBegin 1",
        b"ObjectEnd",
        b"ObjectInstance 1",
        b"ArchiveBegin \"lamp\"",
        b"ArchiveEnd",
        b"ReadArchive \"lamp\"",
        b"IfBegin \"$user:pass\"",
        b"Else",
        b"IfEnd",
        b"ErrorHandler \"abort\"",
        b"SolidEnd",
        b"Basis \"hermite\" 2 \"power\" 4",
    ];
    let mut v = base.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(v.len() + 1);
        match rng.below(4) {
            0 => {
                let j = JUNK[rng.below(JUNK.len())];
                v.splice(at..at, j.iter().copied());
            }
            1 => {
                let end = (at + 1 + rng.below(40)).min(v.len());
                v.drain(at..end);
            }
            2 => {
                if at < v.len() {
                    v[at] = rng.next() as u8;
                }
            }
            _ => {
                let end = (at + rng.below(80)).min(v.len());
                let copy = v[at..end].to_vec();
                let to = rng.below(v.len() + 1);
                v.splice(to..to, copy);
            }
        }
    }
    v
}

#[test]
fn damaged_scenes_never_panic_or_hang() {
    let limit = Duration::from_secs(2);
    let base = SAMPLE.as_bytes();
    // Every truncation.
    for end in 0..=base.len() {
        assert!(feed(&base[..end], end % 8 == 0) < limit, "truncated at {end}");
    }
    // Random damage.
    let mut rng = Rng(0x5eed_1234_abcd_ef01);
    for case in 0..3000 {
        let bytes = mutate(&mut rng, base);
        assert!(feed(&bytes, case % 8 == 0) < limit, "case {case}");
    }
}

#[test]
fn damaged_scenes_with_every_request_never_panic_or_hang() {
    let limit = Duration::from_secs(2);
    let base = SAMPLE2.as_bytes();
    for end in (0..=base.len()).step_by(3) {
        assert!(feed(&base[..end], end % 24 == 0) < limit, "truncated at {end}");
    }
    let mut rng = Rng(0xfeed_5678_1234_abcd);
    for case in 0..2000 {
        let bytes = mutate(&mut rng, base);
        assert!(feed(&bytes, case % 8 == 0) < limit, "case {case}");
    }
}

#[test]
fn the_second_sample_reads_as_expected() {
    let (frames, diags) = common::run(SAMPLE2);
    let lines: Vec<&str> =
        diags.lines().filter(|l| l.starts_with("error") || l.starts_with("warning")).collect();
    assert_eq!(
        lines,
        [
            // The unset variable expands to nothing.
            "error: there is no archive file `missing.rib` (searched: /rib, .)",
            "error: there is no archive file `missing.rib` (searched: /rib, .)",
            "warning: `Cylinder` directly in a \"union\" solid is not part of it: a \"union\" combines solids, and surfaces belong in a \"primitive\" solid; it renders as a plain surface",
        ]
    );
    assert_eq!(frames.len(), 1);
    let kinds: Vec<&str> = frames[0].primitives.iter().map(|p| p.geometry.request_name()).collect();
    assert_eq!(
        kinds,
        [
            "Sphere",
            "Sphere",
            "Disk",
            "Cylinder",
            "GeneralPolygon",
            "PointsGeneralPolygons",
            "Patch",
            "PatchMesh",
            "NuPatch",
            "SubdivisionMesh",
            "Points",
            "Curves",
            "Blobby",
            "Hyperboloid",
            "Paraboloid",
        ]
    );
}

/// The first lines of the errors and warnings `text` gives, and the number
/// of primitives its frame keeps.
fn problems(text: &[u8]) -> (Vec<String>, usize) {
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut loader = TestLoader::default();
    let mut frames: Vec<Frame> = Vec::new();
    {
        let mut scene = Scene::new(&map, &rep, &mut loader, &mut frames);
        sheen_rib::read_bytes("m.rib", text, &map, &mut scene, &rep);
        scene.finish();
    }
    let lines =
        rep.take().iter().map(|d| render(&map, d).lines().take(2).collect::<Vec<_>>().join(" ")).collect();
    (lines, frames.iter().map(|f| f.primitives.len()).sum())
}

#[test]
fn each_kind_of_bad_input_is_one_precise_error() {
    let not_closed =
        "error: this world block is not closed: `WorldEnd` is missing at the end of the file   --> m.rib:1:1";
    let mut binary = b"WorldBegin\nSphere 1 -1 1 360\nPolygon \"P\" ".to_vec();
    binary.extend([0o313, 0x7f, 0xff, 0xff, 0xff, 0, 0]);
    let cases: Vec<(Vec<u8>, Vec<&str>, usize)> = vec![
        (
            b"WorldBegin\nSphere 1 -1 1 360\nSurface \"plas".to_vec(),
            vec!["error: this string is not closed before the end of the file   --> m.rib:3:9", not_closed],
            1,
        ),
        (
            b"WorldBegin\nSphere 1 -1 1 360\nPolygon \"P\" [0 0 0 1".to_vec(),
            vec!["error: this array is not closed before the end of the file   --> m.rib:3:13", not_closed],
            1,
        ),
        (
            b"WorldBegin\nAttributeEnd\nSphere 1 -1 1 360\nWorldEnd\nTransformEnd\n".to_vec(),
            vec![
                "error: `AttributeEnd` without a matching `AttributeBegin`; ignoring it   --> m.rib:2:1",
                "error: `TransformEnd` without a matching `TransformBegin`; ignoring it   --> m.rib:5:1",
            ],
            1,
        ),
        (
            b"WorldBegin\nRotate NaN 0 1 0\nSphere 1 -1 1 360\nWorldEnd".to_vec(),
            vec!["error: `NaN` is not a number RenderMan can use   --> m.rib:2:8"],
            1,
        ),
        (
            b"WorldBegin\nSurface 'plastic'\nSphere 1 -1 1 360\nWorldEnd".to_vec(),
            vec!["error: strings in RIB are written in double quotes, not single quotes   --> m.rib:2:9"],
            1,
        ),
        (
            b"WorldBegin\nSphere $(radius) -1 1 360\nSphere 1 -1 1 360\nWorldEnd".to_vec(),
            vec!["error: `$(radius)` looks like a template placeholder that was never filled in   --> m.rib:2:8"],
            1,
        ),
        (
            b"ArchiveBegin \"a\"\nSphere 1 -1 1 360\nReadArchive \"a\"\nArchiveEnd\nWorldBegin\nReadArchive \"a\"\nSphere 1 -1 1 360\nWorldEnd".to_vec(),
            vec!["error: reading archive `a` here would read it inside itself (archive `a` → archive `a`); skipping it   --> m.rib:3:13"],
            2,
        ),
        (
            binary,
            vec!["error: this encoded array claims 2147483647 numbers, but the file ends 2 bytes later   --> m.rib:3:13", not_closed],
            1,
        ),
    ];
    for (text, expected, primitives) in cases {
        let (lines, kept) = problems(&text);
        assert_eq!(lines, expected, "{}", String::from_utf8_lossy(&text));
        assert_eq!(kept, primitives, "{}", String::from_utf8_lossy(&text));
    }
}

#[test]
fn damaged_gzip_never_panics() {
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(SAMPLE.as_bytes()).unwrap();
    let gz = gz.finish().unwrap();
    let mut rng = Rng(42);
    for _ in 0..300 {
        let mut bytes = gz.clone();
        let at = 2 + rng.below(bytes.len() - 2);
        bytes[at] ^= 1 << rng.below(8);
        if rng.below(3) == 0 {
            bytes.truncate(at);
        }
        feed(&bytes, true);
    }
}

#[test]
fn the_sample_itself_is_read_as_expected() {
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut loader = TestLoader::default();
    let mut frames: Vec<Frame> = Vec::new();
    {
        let mut scene = Scene::new(&map, &rep, &mut loader, &mut frames);
        sheen_rib::read_bytes("m.rib", SAMPLE.as_bytes(), &map, &mut scene, &rep);
        scene.finish();
    }
    let diags: Vec<String> = rep.take().iter().map(|d| d.message.clone()).collect();
    assert_eq!(
        diags,
        [
            "shader `matte` has no parameter `amp`; ignoring it",
            "`float Ka` of shader `matte` takes numbers, not strings",
        ]
    );
    assert_eq!(frames.len(), 1);
    assert_eq!(frames[0].primitives.len(), 4);
    assert_eq!(frames[0].lights.len(), 2);
}
