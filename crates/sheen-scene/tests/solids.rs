//! `SolidBegin` / `SolidEnd` (RI 3.2 §5.9, rib.md §8.13): the tree of
//! solids the frame carries, which primitive solid each surface bounds,
//! the orientation of subtracted surfaces, the check that a primitive
//! solid's surfaces enclose a volume, and every mistake in the blocks, each
//! one located message.

mod common;

use common::{frame, run};
use sheen_scene::*;

/// The warnings and errors alone, one line each.
fn messages(text: &str) -> Vec<String> {
    run(text)
        .1
        .lines()
        .filter(|l| l.starts_with("error") || l.starts_with("warning"))
        .map(String::from)
        .collect()
}

const SPHERE: &str = "Sphere 1 -1 1 360";
/// A cylinder closed by a disk at each end (the lower one facing down).
const CAN: &str = "Cylinder 1 -1 1 360 Disk -1 1 -360 Disk 1 1 360";
/// The six faces of a cube from -1 to 1.
const CUBE: &str = "Polygon \"P\" [-1 -1 -1  -1 1 -1  1 1 -1  1 -1 -1]
Polygon \"P\" [-1 -1 1  1 -1 1  1 1 1  -1 1 1]
Polygon \"P\" [-1 -1 -1  -1 -1 1  -1 1 1  -1 1 -1]
Polygon \"P\" [1 -1 -1  1 1 -1  1 1 1  1 -1 1]
Polygon \"P\" [-1 1 -1  -1 1 1  1 1 1  1 1 -1]
Polygon \"P\" [-1 -1 -1  1 -1 -1  1 -1 1  -1 -1 1]";

#[test]
fn nested_solids_make_a_tree_that_each_surface_names_its_place_in() {
    let f = frame(&format!(
        "WorldBegin Sphere 2 -2 2 360
SolidBegin \"difference\"
  SolidBegin \"primitive\" {SPHERE} SolidEnd
  SolidBegin \"union\"
    SolidBegin \"primitive\" Translate 1 0 0 {SPHERE} SolidEnd
    SolidBegin \"intersection\"
      SolidBegin \"primitive\" {SPHERE} SolidEnd
      SolidBegin \"difference\"
        SolidBegin \"primitive\" {SPHERE} SolidEnd
        SolidBegin \"primitive\" {CAN} SolidEnd
      SolidEnd
    SolidEnd
  SolidEnd
SolidEnd
{SPHERE} WorldEnd"
    ));
    use SolidOperation::*;
    let tree: Vec<(SolidOperation, Option<u32>)> = f.solids.iter().map(|s| (s.operation, s.parent)).collect();
    assert_eq!(
        tree,
        [
            (Difference, None),
            (Primitive, Some(0)),
            (Union, Some(0)),
            (Primitive, Some(2)),
            (Intersection, Some(2)),
            (Primitive, Some(4)),
            (Difference, Some(4)),
            (Primitive, Some(6)),
            (Primitive, Some(6)),
        ]
    );
    let solid: Vec<Option<u32>> = f.primitives.iter().map(|p| p.solid).collect();
    assert_eq!(solid, [None, Some(1), Some(3), Some(5), Some(7), Some(8), Some(8), Some(8), None]);
    // Subtracted surfaces have their orientation reversed; subtracted
    // twice (the can, in the union subtracted, subtracted again) they
    // have it back.
    let flipped: Vec<bool> = f.primitives.iter().map(|p| p.flip_normals).collect();
    assert_eq!(flipped, [false, false, true, true, true, false, false, false, false]);
    // SolidEnd restores the transformation and the attributes.
    assert_eq!(f.primitives[4].object_to_world, f.primitives[8].object_to_world);
}

#[test]
fn closed_primitive_solids_say_nothing() {
    let hemisphere = "Sphere 1 0 1 360 Disk 0 1 -360";
    let mesh = "PointsPolygons [4 4 4 4 4 4] [0 1 3 2  4 6 7 5  0 4 5 1  2 3 7 6  0 2 6 4  1 5 7 3]
        \"P\" [-1 -1 -1  1 -1 -1  -1 1 -1  1 1 -1  -1 -1 1  1 -1 1  -1 1 1  1 1 1]";
    // A quarter of the can: its cut faces close it.
    let wedge = "Cylinder 1 -1 1 90 Disk 1 1 90 Disk -1 1 90
        Polygon \"P\" [0 0 -1  1 0 -1  1 0 1  0 0 1] Polygon \"P\" [0 0 -1  0 0 1  0 1 1  0 1 -1]";
    for body in [SPHERE, CAN, CUBE, hemisphere, mesh, "Torus 1 0.25 0 360 360", wedge] {
        let text = format!(
            "WorldBegin SolidBegin \"union\" SolidBegin \"primitive\" {body} SolidEnd SolidEnd WorldEnd"
        );
        assert_eq!(messages(&text), Vec::<String>::new(), "{body}");
    }
}

#[test]
fn a_primitive_solid_with_a_gap_is_named() {
    let (_, diags) = run("WorldBegin
SolidBegin \"intersection\"
  SolidBegin \"primitive\"
    Cylinder 1 -1 1 360
    Disk 1 1 360
  SolidEnd
  SolidBegin \"primitive\" Sphere 1 -1 1 360 SolidEnd
SolidEnd
WorldEnd
");
    assert_eq!(
        diags,
        r#"warning: this `Cylinder` leaves its primitive solid open: an edge of it meets no other surface of the solid
  --> t.rib:4:5
  |
3 |   SolidBegin "primitive"
  |   ---------- the primitive solid begins here
4 |     Cylinder 1 -1 1 360
  |     ^^^^^^^^
  |
  = inside and outside are counted along each ray, and through a gap they come out wrong; closed on their own are full spheres and tori, blobbies and meshes whose every edge joins two faces, and other surfaces close a solid together when their edges meet (a cylinder and two disks)

"#
    );
    // A cube missing a face: the four faces around the hole are open.
    let five = CUBE.lines().take(5).collect::<Vec<_>>().join("\n");
    let text =
        format!("WorldBegin SolidBegin \"union\" SolidBegin \"primitive\" {five} SolidEnd SolidEnd WorldEnd");
    let (_, diags) = run(&text);
    assert!(diags.starts_with("warning: this `Polygon` leaves its primitive solid open"), "{diags}");
    assert!(diags.contains("= 3 more of its surfaces are open too"), "{diags}");
    // Curves enclose nothing.
    assert_eq!(
        messages(
            "WorldBegin SolidBegin \"union\" SolidBegin \"primitive\" Curves \"linear\" [2] \"nonperiodic\" \"P\" [0 0 0 1 1 1] \"constantwidth\" [0.1] SolidEnd SolidEnd WorldEnd"
        ),
        ["warning: this `Curves` does not enclose a volume, and its primitive solid has no inside"]
    );
}

#[test]
fn mistakes_in_solid_blocks_are_located() {
    let (frames, diags) = run(r#"WorldBegin
SolidEnd
SolidBegin "xor"
  SolidBegin "primitive" Sphere 1 -1 1 360 SolidEnd
SolidEnd
SolidBegin "union"
  Sphere 1 -1 1 360
  Sphere 1 -1 1 360
  SolidBegin "primitive"
    Sphere 1 0 1 360
    SolidBegin "primitive" Disk 0 1 -360 SolidEnd
  SolidEnd
SolidEnd
SolidBegin "difference"
  SolidBegin "primitive" Sphere 1 -1 1 360 SolidEnd
SolidEnd
SolidBegin "intersection"
WorldEnd
"#);
    assert_eq!(
        diags,
        r#"error: `SolidEnd` without a matching `SolidBegin`; ignoring it
  --> t.rib:2:1
  |
2 | SolidEnd
  | ^^^^^^^^

error: unknown solid operation `xor`; expected "primitive", "union", "intersection" or "difference" (it is taken as "union")
  --> t.rib:3:12
  |
3 | SolidBegin "xor"
  |            ^^^^^

warning: `Sphere` directly in a "union" solid is not part of it: a "union" combines solids, and surfaces belong in a "primitive" solid; it renders as a plain surface
  --> t.rib:7:3
  |
6 | SolidBegin "union"
  | ---------- the "union" solid begins here
7 |   Sphere 1 -1 1 360
  |   ^^^^^^
  |
  = later surfaces directly in this solid are treated the same without a warning

warning: `SolidBegin` inside a "primitive" solid, which holds surfaces only: the surfaces in this block are taken as surfaces of that primitive solid
   --> t.rib:11:5
   |
 9 |   SolidBegin "primitive"
   |   ---------- the primitive solid begins here
10 |     Sphere 1 0 1 360
11 |     SolidBegin "primitive" Disk 0 1 -360 SolidEnd
   |     ^^^^^^^^^^

warning: this "difference" has one solid and nothing to subtract from it: it is that solid
   --> t.rib:14:1
   |
14 | SolidBegin "difference"
   | ^^^^^^^^^^

error: `WorldEnd` while the `SolidBegin` inside it is still open; closing both
   --> t.rib:18:1
   |
17 | SolidBegin "intersection"
   | ---------- not closed
18 | WorldEnd
   | ^^^^^^^^

warning: this "intersection" solid holds no solids, so it is empty
   --> t.rib:17:1
   |
17 | SolidBegin "intersection"
   | ^^^^^^^^^^

"#
    );
    // The frame is still rendered: the loose spheres as plain surfaces,
    // the hemisphere and its disk as one primitive solid.
    let p = &frames[0].primitives;
    let solid: Vec<Option<u32>> = p.iter().map(|p| p.solid).collect();
    assert_eq!(solid, [Some(1), None, None, Some(3), Some(3), Some(5)]);
    assert_eq!(frames[0].solids[0].operation, SolidOperation::Union);
}

#[test]
fn a_solid_left_open_at_the_end_of_the_file_is_reported() {
    let (frames, diags) =
        run("WorldBegin\nSolidBegin \"union\"\nSolidBegin \"primitive\" Sphere 1 -1 1 360\n");
    assert_eq!(
        diags
            .lines()
            .filter(|l| l.starts_with("error") || l.starts_with("warning") || l.starts_with("  -->"))
            .collect::<Vec<_>>(),
        [
            "warning: this `SolidBegin` is never closed by a `SolidEnd`: the solid ends with the file",
            "  --> t.rib:2:1",
            "warning: this `SolidBegin` is never closed by a `SolidEnd`: the solid ends with the file",
            "  --> t.rib:3:1",
            "error: this world block is not closed: `WorldEnd` is missing at the end of the file",
            "  --> t.rib:1:1",
        ]
    );
    assert_eq!(frames[0].primitives[0].solid, Some(1));
}

/// Solids inside an object are made anew at each instance; an instance
/// inside a primitive solid adds its surfaces to it.
#[test]
fn solids_and_object_instances() {
    let f = frame(&format!(
        "ObjectBegin 1 SolidBegin \"primitive\" {SPHERE} SolidEnd ObjectEnd
ObjectBegin 2 {SPHERE} ObjectEnd
WorldBegin
SolidBegin \"union\" ObjectInstance 1 ObjectInstance 1 SolidEnd
SolidBegin \"union\" SolidBegin \"primitive\" ObjectInstance 2 SolidEnd SolidEnd
WorldEnd"
    ));
    let solid: Vec<Option<u32>> = f.primitives.iter().map(|p| p.solid).collect();
    assert_eq!(solid, [Some(1), Some(2), Some(4)]);
    assert_eq!(
        f.solids.iter().map(|s| s.parent).collect::<Vec<_>>(),
        [None, Some(0), Some(0), None, Some(3)]
    );
}
