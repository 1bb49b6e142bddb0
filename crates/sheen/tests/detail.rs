//! Level of detail as a user writes it: one model, three representations
//! (red, green, blue spheres) under one `Detail` box, seen through a
//! perspective camera at several distances. The detail is the raster area
//! of the box's projection, here known in closed form, so each distance
//! names the representation that must show.

mod common;

use common::{render_rib, scratch, SIZE};

/// With `fov` 90 on a square image the screen spans [-1, 1], so the box
/// [-1, 1]³ centred `z` ahead projects (its near face, at z − 1, being the
/// widest) to a square of SIZE / (z − 1) pixels a side.
fn detail_at(z: f64) -> f64 {
    (SIZE as f64 / (z - 1.0)).powi(2)
}

/// The representations: blue up to a detail of 1000 (giving way to green
/// by 1500), green to 5000 (giving way to red by 8000), red beyond.
const MODEL: &str = r#"AttributeBegin
  Detail [-1 1 -1 1 -1 1]
  AttributeBegin
    DetailRange [0 0 1000 1500]
    Color [0 0 1]
    Sphere 1 -1 1 360
  AttributeEnd
  AttributeBegin
    DetailRange [1000 1500 5000 8000]
    Color [0 1 0]
    Sphere 1 -1 1 360
  AttributeEnd
  AttributeBegin
    DetailRange [5000 8000 1e30 1e30]
    Color [1 0 0]
    Sphere 1 -1 1 360
  AttributeEnd
AttributeEnd"#;

/// The mean colour of the 7×7 pixels at the middle of the image of the
/// model `z` units ahead.
fn middle_colour(name: &str, z: f64) -> [f64; 3] {
    let dir = scratch(name);
    let image = dir.join("out.png");
    let rib = format!(
        "Format {SIZE} {SIZE} 1\nProjection \"perspective\" \"fov\" 90\nPixelSamples 4 4\n\
         PixelFilter \"box\" 1 1\nQuantize \"rgba\" 255 0 255 0\nDisplay \"{}\" \"png\" \"rgb\"\n\
         WorldBegin\nSurface \"constant\"\nTranslate 0 0 {z}\n{MODEL}\nWorldEnd\n",
        image.display()
    );
    let pixels = render_rib(&dir, &rib, &image);
    let mid = (SIZE / 2) as usize;
    let mut sum = [0.0; 3];
    for y in mid - 3..=mid + 3 {
        for x in mid - 3..=mid + 3 {
            let p = pixels[y * SIZE as usize + x];
            (0..3).for_each(|c| sum[c] += p[c] / 49.0);
        }
    }
    sum
}

#[test]
fn near_the_model_shows_its_finest_representation_and_far_away_its_coarsest() {
    for (z, name, want) in
        [(3.0, "near", [1.0, 0.0, 0.0]), (5.0, "middle", [0.0, 1.0, 0.0]), (9.0, "far", [0.0, 0.0, 1.0])]
    {
        let got = middle_colour(&format!("detail-{name}"), z);
        assert!(
            (0..3).all(|c| (got[c] - want[c]).abs() < 1e-9),
            "{name} (z {z}, detail {:.0}): {got:?}, want {want:?}",
            detail_at(z)
        );
    }
}

/// Between two ranges the representations dissolve: at a detail of 6500,
/// halfway through green's hand-over to red, half the samples show each,
/// and every sample shows one of them.
#[test]
fn in_a_transition_two_representations_share_the_samples() {
    let z = 1.0 + SIZE as f64 / 6500f64.sqrt();
    assert!((detail_at(z) - 6500.0).abs() < 1e-6);
    let [r, g, b] = middle_colour("detail-dissolve", z);
    assert_eq!(b, 0.0);
    assert!((r - 0.5).abs() < 0.06 && (g - 0.5).abs() < 0.06, "{r} {g}");
    assert!((r + g - 1.0).abs() < 0.02, "{r} {g}");
}
