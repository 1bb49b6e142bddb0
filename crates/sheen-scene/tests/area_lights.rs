//! `AreaLightSource`: the primitives after it in its attribute block are
//! its geometry, its sample count is read and kept sane, and a light with
//! no geometry is one warning naming it.

mod common;

use common::{frame, run};

#[test]
fn the_geometry_after_an_area_light_in_its_block_is_its_own() {
    let f = frame(
        "WorldBegin\nAttributeBegin\nAreaLightSource \"pointlight\" \"panel\" \"intensity\" 3\n\
         Disk 0 1 360\nAttributeBegin\nSphere 1 -1 1 360\nAttributeEnd\nAttributeEnd\n\
         Illuminate \"panel\" 1\nSphere 1 -1 1 360\nWorldEnd",
    );
    let light = &f.lights[0];
    assert_eq!((light.handle.as_str(), light.area_samples, light.shadows), ("panel", Some(16), true));
    let area: Vec<Option<u32>> = f.primitives.iter().map(|p| p.attributes.area_light).collect();
    assert_eq!(area, [Some(0), Some(0), None]);
    // The light is on for its geometry and, once turned on, for the rest.
    assert!(f.primitives.iter().all(|p| p.attributes.lights == [0]));
    // "samples" in the list is the light's (the shader has no such
    // parameter, and is not told of it); the attribute is BMRT's.
    let f = frame(
        "WorldBegin\nAttributeBegin\nAttribute \"light\" \"shadows\" \"off\"\n\
         AreaLightSource \"pointlight\" 1 \"samples\" 9\nDisk 0 1 360\nAttributeEnd\n\
         AttributeBegin\nAttribute \"light\" \"nsamples\" 32\nAreaLightSource \"pointlight\" 2\nPolygon \"P\" [0 0 0 1 0 0 1 1 0]\nAttributeEnd\nWorldEnd",
    );
    let lights: Vec<(Option<u32>, bool)> = f.lights.iter().map(|l| (l.area_samples, l.shadows)).collect();
    assert_eq!(lights, [(Some(9), false), (Some(32), true)]);
    assert!(f.lights[0].shader.overrides.is_empty());
    assert_eq!(f.primitives[1].attributes.area_light, Some(1));
}

#[test]
fn an_area_light_without_geometry_is_a_warning_naming_it() {
    let (frames, diags) =
        run("WorldBegin\nAttributeBegin\nAreaLightSource \"pointlight\" \"lamp\"\nAttributeEnd\n\
         AreaLightSource \"pointlight\" 2\nAreaLightSource \"pointlight\" 3\nSphere 1 -1 1 360\nWorldEnd");
    assert_eq!(
        diags,
        "warning: area light `pointlight` (handle lamp) has no geometry after it in its attribute block; it lights as a point light at the origin of its shader space\n  --> t.rib:3:1\n  |\n3 | AreaLightSource \"pointlight\" \"lamp\"\n  | ^^^^^^^^^^^^^^^\n\n\
         warning: area light `pointlight` (handle 2) has no geometry after it in its attribute block; it lights as a point light at the origin of its shader space\n  --> t.rib:5:1\n  |\n5 | AreaLightSource \"pointlight\" 2\n  | ^^^^^^^^^^^^^^^\n\n"
    );
    let lights: Vec<(Option<u32>, bool)> =
        frames[0].lights.iter().map(|l| (l.area_samples, l.shadows)).collect();
    assert_eq!(lights, [(None, false), (None, false), (Some(16), true)]);
}

#[test]
fn absurd_sample_counts_are_kept_sane_with_a_warning() {
    let (frames, diags) = run("WorldBegin\nAreaLightSource \"pointlight\" 1 \"samples\" 0\nDisk 0 1 360\n\
         AreaLightSource \"pointlight\" 2 \"samples\" -5\nDisk 0 1 360\n\
         AreaLightSource \"pointlight\" 3 \"nsamples\" 1e9\nDisk 0 1 360\n\
         Attribute \"light\" \"nsamples\" 1e30\nAreaLightSource \"pointlight\" 4\nDisk 0 1 360\nWorldEnd");
    assert_eq!(
        diags,
        "warning: `\"samples\"` asks for 0 samples a point; an area light takes at least 1, so 1 is used\n  --> t.rib:2:42\n  |\n2 | AreaLightSource \"pointlight\" 1 \"samples\" 0\n  |                                          ^\n\n\
         warning: `\"samples\"` asks for -5 samples a point; an area light takes at least 1, so 1 is used\n  --> t.rib:4:42\n  |\n4 | AreaLightSource \"pointlight\" 2 \"samples\" -5\n  |                                          ^^\n\n\
         warning: `\"nsamples\"` asks for 1e9 samples a point; an area light takes at most 256, so 256 are used\n  --> t.rib:6:43\n  |\n6 | AreaLightSource \"pointlight\" 3 \"nsamples\" 1e9\n  |                                           ^^^\n\n\
         warning: `Attribute \"light\" \"nsamples\"` asks for 1e30 samples a point; an area light takes at most 256, so 256 are used\n  --> t.rib:9:1\n  |\n9 | AreaLightSource \"pointlight\" 4\n  | ^^^^^^^^^^^^^^^\n\n"
    );
    let samples: Vec<Option<u32>> = frames[0].lights.iter().map(|l| l.area_samples).collect();
    assert_eq!(samples, [Some(1), Some(1), Some(256), Some(256)]);
}
