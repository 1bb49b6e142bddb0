//! `sheen serve` renders an edit from the geometry the last render kept:
//! after an edit of a surface shader's value or source, or of a light,
//! nothing is diced or displaced again; after an edit of a displacement
//! shader, only the objects it displaces are. Every image is the one a
//! fresh render of the scene with the edited values written in makes, for
//! any number of threads.
//!
//! The scene holds what a kept grid must carry for the surface shader
//! after it: a displacement that writes an output variable (shown by a
//! display of its own) which the surface reads with `displacement()`; a
//! displacement that reads its surface's `Kd` with `surface()` (so it is
//! kept only as diced, and displaced again when `Kd` changes); a moving
//! and a deforming sphere.

mod common;

use serde_json::json;
use sheen::serve::session::Session;
use sheen_reyes::{PixelData, Progress, RenderOutput};
use std::path::Path;
use std::sync::Arc;

#[derive(Debug)]
struct Quiet;

impl Progress for Quiet {
    fn report(&self, _: usize, _: usize) {}
}

const BUMPS: &str = "displacement bumps(float Km = 0.05; float freq = 4; output varying float disp = 0)
{
    disp = Km * noise(transform(\"object\", P) * freq);
    P += disp * normalize(N);
    N = calculatenormal(P);
}
";

/// Displaced by its surface's `Kd`: what a `Kd` edit changes.
const ASKING: &str = "displacement asking(float Km = 0.1)
{
    float kd = 0;
    surface(\"Kd\", kd);
    P += Km * kd * normalize(N);
    N = calculatenormal(P);
}
";

const SHOWDISP: &str = "surface showdisp(float Kd = 0.5)
{
    float d = 0;
    displacement(\"disp\", d);
    normal Nf = faceforward(normalize(N), I);
    Ci = Os * Cs * (0.1 + Kd * diffuse(Nf) + 4 * d);
    Oi = Os;
}
";

/// Values the edits change, written into the scene for a fresh render.
#[derive(Clone, Copy)]
struct Values {
    kd: f32,
    intensity: f32,
    km: f32,
    asking_kd: f32,
}

const START: Values = Values { kd: 0.5, intensity: 0.9, km: 0.05, asking_kd: 0.6 };

fn scene(dir: &Path, v: Values) -> String {
    let Values { kd, intensity, km, asking_kd } = v;
    let dir = dir.display();
    format!(
        r#"Option "searchpath" "shader" ["{dir}:&"]
Format 96 64 1
PixelSamples 3 3
Shutter 0 1
Display "image.tif" "file" "rgba"
Display "+disp.tif" "file" "float disp" "quantize" [0 0 0 0]
Projection "perspective" "fov" [40]
Translate 0 0 7
WorldBegin
LightSource "ambientlight" 1 "intensity" [0.1]
LightSource "distantlight" 2 "intensity" [{intensity}] "from" [-1 2 -2] "to" [0 0 0]
AttributeBegin
Translate -2 0.8 0
Attribute "displacementbound" "sphere" [0.2]
Displacement "bumps" "Km" [{km}]
Surface "showdisp" "Kd" [{kd}]
Sphere 1 -1 1 360
AttributeEnd
AttributeBegin
Translate 0.3 0.8 0
Attribute "displacementbound" "sphere" [0.2]
Displacement "asking"
Surface "plastic" "Kd" [{asking_kd}]
Sphere 1 -1 1 360
AttributeEnd
AttributeBegin
Color [0.9 0.5 0.3]
Surface "plastic"
MotionBegin [0 1]
Translate -1.5 -1.4 0
Translate -1.1 -1.3 0
MotionEnd
Sphere 0.6 -0.6 0.6 360
AttributeEnd
AttributeBegin
Translate 1.5 -1.3 0
Surface "plastic" "Kd" [0.8]
MotionBegin [0 1]
Sphere 0.6 -0.6 0.6 360
Sphere 0.8 -0.8 0.8 360
MotionEnd
AttributeEnd
WorldEnd
"#
    )
}

fn write_scene(dir: &Path, v: Values) {
    std::fs::write(dir.join("bumps.sl"), BUMPS).unwrap();
    std::fs::write(dir.join("asking.sl"), ASKING).unwrap();
    std::fs::write(dir.join("showdisp.sl"), SHOWDISP).unwrap();
    std::fs::write(dir.join("scene.rib"), scene(dir, v)).unwrap();
}

fn open(dir: &Path) -> Session {
    let session = Session::open(&dir.join("scene.rib")).unwrap();
    assert_eq!(session.to_json()["messages"], json!([]));
    session
}

fn render(session: &Session, threads: usize) -> RenderOutput {
    let (output, messages) = session.render(Arc::new(Quiet), Some(threads)).expect("a frame");
    assert!(messages.is_empty(), "{:?}", messages.iter().map(|m| &m.text).collect::<Vec<_>>());
    output
}

fn images(output: &RenderOutput) -> Vec<PixelData> {
    output.images.iter().map(|i| i.pixels.clone()).collect()
}

/// Asserts that two renders' images are the same, byte for byte, saying
/// how many values differ (not printing the images).
fn same(a: &[PixelData], b: &[PixelData], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: the displays");
    for (k, (a, b)) in a.iter().zip(b).enumerate() {
        let differ = match (a, b) {
            (PixelData::U8(a), PixelData::U8(b)) if a.len() == b.len() => {
                a.iter().zip(b).filter(|(x, y)| x != y).count()
            }
            (PixelData::F32(a), PixelData::F32(b)) if a.len() == b.len() => {
                a.iter().zip(b).filter(|(x, y)| x.to_bits() != y.to_bits()).count()
            }
            _ => usize::MAX,
        };
        assert_eq!(differ, 0, "{what}: display {k} differs in {differ} values");
    }
}

/// What a new server makes of the scene with `v` written in: its first
/// render, which has nothing kept.
fn fresh(name: &str, v: Values, threads: usize) -> Vec<PixelData> {
    let dir = common::scratch(name);
    write_scene(&dir, v);
    let output = render(&open(&dir), threads);
    assert_eq!(output.stats.reused_grids, 0);
    images(&output)
}

/// The instance id of shader `name` (the `nth` of them).
fn instance(session: &Session, name: &str, nth: usize) -> usize {
    let scene = session.to_json();
    let list = scene["instances"].as_array().unwrap();
    let found = list.iter().filter(|i| i["shader"] == name).nth(nth).expect("the instance");
    found["id"].as_u64().unwrap() as usize
}

#[test]
fn an_edit_dices_again_only_what_it_can_change() {
    let dir = common::scratch("reuse");
    write_scene(&dir, START);
    let mut session = open(&dir);
    let first = render(&session, 2);
    let s = &first.stats;
    assert_eq!((s.reused_grids, s.reused_splits), (0, 0));
    assert!(s.diced_grids > 20, "{s:?}");
    same(&images(&first), &fresh("reuse-fresh-0", START, 1), "the first render");
    let jobs = s.diced_grids;

    // A surface value: nothing is split, diced or displaced again, except
    // the grids whose displacement asks for the surface's values.
    let showdisp = instance(&session, "showdisp", 0);
    session.set_param(showdisp, "Kd", &json!([0.9])).unwrap();
    let edited = Values { kd: 0.9, ..START };
    let again = render(&session, 2);
    let s = &again.stats;
    assert_eq!((s.diced_grids, s.reused_grids, s.reused_splits), (0, jobs, 4), "{s:?}");
    assert!(s.displaced_grids > 0 && s.displaced_grids < jobs / 2, "only `asking` runs again: {s:?}");
    let asking_grids = s.displaced_grids;
    let expected = fresh("reuse-fresh-kd", edited, 1);
    assert_ne!(images(&again), images(&first), "the edit shows");
    same(&images(&again), &expected, "a surface edit");
    for threads in [1, 3] {
        same(&images(&render(&session, threads)), &expected, &format!("{threads} threads"));
    }

    // The surface the displacement asks: its grids are displaced again
    // (the edit moves them), and nothing is diced.
    let asked = instance(&session, "plastic", 0);
    session.set_param(asked, "Kd", &json!([1.0])).unwrap();
    let edited = Values { asking_kd: 1.0, ..edited };
    let again = render(&session, 2);
    assert_eq!((again.stats.diced_grids, again.stats.displaced_grids), (0, asking_grids));
    same(&images(&again), &fresh("reuse-fresh-asked", edited, 2), "the asked surface's edit");

    // A light.
    let light = instance(&session, "distantlight", 0);
    session.set_param(light, "intensity", &json!([0.5])).unwrap();
    let edited = Values { intensity: 0.5, ..edited };
    let again = render(&session, 2);
    assert_eq!(again.stats.diced_grids, 0);
    same(&images(&again), &fresh("reuse-fresh-light", edited, 2), "a light edit");

    // The displacement: its sphere alone is split and diced again.
    let bumps = instance(&session, "bumps", 0);
    session.set_param(bumps, "Km", &json!([0.15])).unwrap();
    let edited = Values { km: 0.15, ..edited };
    let again = render(&session, 2);
    let s = &again.stats;
    assert_eq!(s.reused_splits, 3, "{s:?}");
    assert!(s.diced_grids > 0 && s.reused_grids > 0, "{s:?}");
    let expected = fresh("reuse-fresh-km", edited, 2);
    same(&images(&again), &expected, "a displacement edit");
    same(&images(&render(&session, 1)), &expected, "a displacement edit, one thread");
    let settled = render(&session, 2);
    assert_eq!(settled.stats.diced_grids, 0);

    // A surface shader's source saved: the scene is read again and the
    // new shader compiled; the geometry stays.
    let source = SHOWDISP.replace("0.1 + Kd", "0.3 + Kd");
    let (messages, ok) = session.save_shader(&dir.join("showdisp.sl"), &source).unwrap();
    assert!(ok, "{:?}", messages.iter().map(|m| &m.text).collect::<Vec<_>>());
    session.reload(true);
    let again = render(&session, 2);
    assert_eq!(again.stats.diced_grids, 0, "{:?}", again.stats);
    let dir2 = common::scratch("reuse-fresh-source");
    write_scene(&dir2, edited);
    std::fs::write(dir2.join("showdisp.sl"), &source).unwrap();
    let output = render(&open(&dir2), 2);
    same(&images(&again), &images(&output), "a surface shader's source");

    // With no memory for grids, the splits are kept and every grid diced.
    session.set_geometry_budget(0);
    render(&session, 2);
    let again = render(&session, 2);
    assert_eq!((again.stats.reused_grids, again.stats.reused_splits), (0, 4));
    same(&images(&again), &images(&output), "with nothing kept");
    for d in [dir, dir2] {
        let _ = std::fs::remove_dir_all(d);
    }
}
