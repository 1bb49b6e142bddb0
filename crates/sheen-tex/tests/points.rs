//! Point clouds: the file round trip, damaged files, `texture3d`'s filter
//! on closed-form fields, and point-based occlusion and colour bleeding
//! against the form factors of analytic scenes.

use sheen_math::Vec3;
use sheen_tex::bake::BakeStore;
use sheen_tex::pointbased::{Gather, MicroBuffer, Octree, Sides};
use sheen_tex::points::{pack_normal, unpack_normal, Channel, ChannelType, PointCloud};
use sheen_tex::{KdTree, Lookup3d};
use std::f32::consts::PI;
use std::path::PathBuf;

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sheen-points-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A square of side `side` in the plane z = `z` of `k`×`k` discs facing
/// `normal`, each just reaching its cell's corners (as `bake3d` sizes
/// them), with a colour channel.
fn square(side: f32, k: usize, z: f32, normal: Vec3, colour: [f32; 3]) -> PointCloud {
    let h = side / k as f32;
    let mut c = PointCloud {
        channels: vec![Channel { name: "_radiosity".into(), ty: ChannelType::Color, offset: 0 }],
        stride: 3,
        ..PointCloud::default()
    };
    for j in 0..k {
        for i in 0..k {
            let x = -0.5 * side + (i as f32 + 0.5) * h;
            let y = -0.5 * side + (j as f32 + 0.5) * h;
            c.positions.push(Vec3::new(x, y, z));
            c.normals.push(normal);
            c.radii.push(h * std::f32::consts::FRAC_1_SQRT_2);
            c.data.extend_from_slice(&colour);
        }
    }
    c
}

#[test]
fn a_written_cloud_reads_back_its_values() {
    let mut cloud = square(2.0, 5, 1.0, Vec3::new(0.0, 0.0, -1.0), [0.25, 0.5, 0.75]);
    cloud.channels.push(Channel { name: "_area".into(), ty: ChannelType::Float, offset: 3 });
    cloud.stride = 4;
    let old = std::mem::take(&mut cloud.data);
    for (i, rgb) in old.chunks(3).enumerate() {
        cloud.data.extend_from_slice(rgb);
        cloud.data.push(i as f32 * 0.125);
    }
    let path = temp("round.ptc");
    cloud.write(&path).unwrap();
    let back = PointCloud::read(&path).unwrap();
    assert_eq!(back.positions, cloud.positions);
    assert_eq!(back.radii, cloud.radii);
    assert_eq!(back.data, cloud.data);
    assert_eq!(back.channels, cloud.channels);
    for n in back.normals {
        assert!((n - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-4, "{n:?}");
    }
    // No temporary file is left beside it.
    let left: Vec<_> = std::fs::read_dir(path.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(left.is_empty());
}

#[test]
fn normals_pack_to_within_their_16_bits() {
    for (x, y, z) in
        [(1.0, 0.0, 0.0), (0.3, -0.4, 0.866), (-0.6, 0.0, -0.8), (0.0, 0.0, 1.0), (0.0, -1.0, 0.0)]
    {
        let n = Vec3::new(x, y, z).normalize();
        let (phi, zq) = pack_normal(n);
        let back = unpack_normal(phi, zq);
        assert!((back - n).length() < 0.02, "{n:?} → {back:?}");
    }
    assert_eq!(pack_normal(Vec3::ZERO), (65535, 65535));
    assert_eq!(unpack_normal(65535, 65535), Vec3::ZERO);
}

#[test]
fn damaged_files_are_errors_not_crashes() {
    let good = square(1.0, 3, 0.0, Vec3::new(0.0, 0.0, 1.0), [1.0; 3]).to_bytes();
    let err = |b: &[u8]| PointCloud::parse(b).unwrap_err().0;
    assert_eq!(err(b"P6 640 480 255\n"), "it is not a point cloud (no `pptc` magic number at its start)");
    assert_eq!(err(&good[..good.len() - 10]), "it is truncated: its header gives 9 points, the file holds 8");
    assert_eq!(err(&good[..40]), "it is truncated: it ends inside its header");
    // A header claiming a billion points, with none behind it: refused
    // before anything is set aside for them.
    let mut huge = good.clone();
    huge[8..16].copy_from_slice(&1e9f64.to_le_bytes());
    assert_eq!(err(&huge), "it is truncated: its header gives 1000000000 points, the file holds 9");
    let mut nan = good.clone();
    nan[8..16].copy_from_slice(&f64::NAN.to_le_bytes());
    assert_eq!(err(&nan), "its header gives a point count of NaN");
    let spec = good.windows(17).position(|w| w == b"color _radiosity\n").unwrap();
    let mut bad_type = good.clone();
    bad_type[spec..spec + 5].copy_from_slice(b"colr ");
    assert_eq!(err(&bad_type), "channel 1 has the unknown type `colr`");
    let mut version = good.clone();
    version[4..8].copy_from_slice(&7i32.to_le_bytes());
    assert_eq!(err(&version), "it is a point cloud of version 7; versions 0 to 2 are read");
    let missing = PointCloud::read(&temp("nowhere.ptc")).unwrap_err().0;
    assert_eq!(missing, "no such file");
}

/// `texture3d`'s filter: at the centre of a lattice cell the four nearest
/// points are the cell's corners, equally far, so any field linear in
/// position reads back exactly; normals facing away give nothing.
#[test]
fn texture3d_filters_a_linear_field_exactly_at_cell_centres() {
    let mut cloud = square(4.0, 8, 0.0, Vec3::new(0.0, 0.0, 1.0), [0.0; 3]);
    let field = |p: Vec3| [1.0 + 2.0 * p.x - 0.5 * p.y, p.x * 0.25, 3.0];
    cloud.data = cloud.positions.iter().flat_map(|&p| field(p)).collect();
    let tree = KdTree::new(&cloud.positions);
    let look = Lookup3d { cloud: &cloud, tree: &tree };
    let ch = cloud.channel("_radiosity").unwrap().clone();
    let mut out = [0.0; 3];
    let mut found = vec![];
    for (cx, cy) in [(0.0, 0.0), (-1.0, 0.5), (1.5, -1.5), (0.5, 1.0)] {
        let p = Vec3::new(cx, cy, 0.0);
        assert!(look.filter(p, Vec3::new(0.0, 0.0, 1.0), &[&ch], &mut out, &mut found));
        let want = field(p);
        for k in 0..3 {
            assert!((out[k] - want[k]).abs() < 1e-5, "at {p:?}: {out:?} vs {want:?}");
        }
        // A tilted normal scales every weight alike.
        assert!(look.filter(p, Vec3::new(0.6, 0.0, 0.8), &[&ch], &mut out, &mut found));
        assert!((out[0] - want[0]).abs() < 1e-5);
        assert!(look.filter(p, Vec3::new(0.0, 0.0, -1.0), &[&ch], &mut out, &mut found));
        assert_eq!(out, [0.0; 3]);
    }
    // At a baked point of a constant field the value comes back exactly;
    // with the weights the reference gives, a linear field comes back as
    // the weighted mean of the four nearest: itself (weight 1) and three
    // neighbours one spacing h away, each exp(−1.3·h²/r²) with r = h/√2.
    let p = cloud.positions[3 * 8 + 3];
    assert!(look.filter(p, Vec3::new(0.0, 0.0, 1.0), &[&ch], &mut out, &mut found));
    assert!((out[2] - 3.0).abs() < 1e-6);
    let w = (-1.3f32 * 2.0).exp();
    let neighbours: f32 = found[1..].iter().map(|&(_, i)| field(cloud.positions[i as usize])[1]).sum();
    let want = (field(p)[1] + w * neighbours) / (1.0 + 3.0 * w);
    assert!((out[1] - want).abs() < 1e-6, "{} vs {want}", out[1]);
    // Fewer than four points: nothing.
    let few = square(1.0, 1, 0.0, Vec3::new(0.0, 0.0, 1.0), [1.0; 3]);
    let tree = KdTree::new(&few.positions);
    let ch = few.channel("_radiosity").unwrap().clone();
    assert!(!Lookup3d { cloud: &few, tree: &tree }.filter(
        Vec3::ZERO,
        Vec3::new(0.0, 0.0, 1.0),
        &[&ch],
        &mut out,
        &mut found
    ));
}

/// A point on the axis of a disc of radius R at height h, facing it, sees
/// it with form factor R²/(R² + h²): the disc here is a square of small
/// discs trimmed to a circle.
fn disc_cloud(radius: f32, h: f32, k: usize, colour: [f32; 3]) -> PointCloud {
    let mut c = square(2.0 * radius, k, h, Vec3::new(0.0, 0.0, -1.0), colour);
    let keep: Vec<bool> = c.positions.iter().map(|p| p.x * p.x + p.y * p.y <= radius * radius).collect();
    let mut out = PointCloud { channels: c.channels.clone(), stride: 3, ..PointCloud::default() };
    for (i, &k) in keep.iter().enumerate() {
        if k {
            out.positions.push(c.positions[i]);
            out.normals.push(c.normals[i]);
            out.radii.push(c.radii[i]);
            out.data.extend_from_slice(&c.data[3 * i..3 * i + 3]);
        }
    }
    c = out;
    c
}

#[test]
fn point_based_occlusion_under_a_disc_is_its_form_factor() {
    for (r, h) in [(1.0f32, 1.0f32), (1.0, 0.5), (2.0, 1.0), (0.5, 1.0), (1.0, 0.2)] {
        let cloud = disc_cloud(r, h, 160, [0.5, 0.25, 1.0]);
        let tree = Octree::new(&cloud);
        let want = r * r / (r * r + h * h);
        for res in [10, 30] {
            let mut buf = MicroBuffer::new(res);
            let (occ, col) =
                tree.gather(&cloud, Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0), &Gather::default(), &mut buf);
            eprintln!("r {r} h {h} res {res}: {occ} vs {want}; colour {col:?}");
            let tol = if res == 10 { 0.03 } else { 0.015 };
            assert!((occ - want).abs() < tol, "r {r} h {h} res {res}: {occ} vs {want}");
            assert!((col[0] - 0.5 * occ).abs() < 0.01 && (col[2] - occ).abs() < 0.01, "{col:?}");
            // Seen from behind (its back faces the point) it hides nothing
            // but with "hitsides" "both".
            let (back, _) = tree.gather(
                &cloud,
                Vec3::new(0.0, 0.0, 2.0 * h),
                Vec3::new(0.0, 0.0, -1.0),
                &Gather::default(),
                &mut buf,
            );
            assert_eq!(back, 0.0);
            let both = Gather { sides: Sides::Both, ..Gather::default() };
            let (seen, _) =
                tree.gather(&cloud, Vec3::new(0.0, 0.0, 2.0 * h), Vec3::new(0.0, 0.0, -1.0), &both, &mut buf);
            assert!((seen - want).abs() < tol, "{seen} vs {want}");
        }
    }
}

/// The form factor from a point at the origin facing `n` to the square
/// `square(side, _, h, …)` (facing the point), by a fine quadrature.
fn square_form_factor(side: f32, h: f32, n: Vec3, at_x: f32) -> f32 {
    let k = 600;
    let cell = side / k as f32;
    let mut sum = 0.0f64;
    for j in 0..k {
        for i in 0..k {
            let q = Vec3::new(
                -0.5 * side + (i as f32 + 0.5) * cell - at_x,
                -0.5 * side + (j as f32 + 0.5) * cell,
                h,
            );
            let s2 = q.length_squared();
            let cos_point = q.dot(n) / s2.sqrt();
            if cos_point > 0.0 {
                let cos_square = h / s2.sqrt();
                sum += (cos_point * cos_square / (PI * s2)) as f64 * (cell * cell) as f64;
            }
        }
    }
    sum as f32
}

#[test]
fn a_ceiling_seen_sideways_occludes_smoothly_as_the_point_moves() {
    // A point below a ceiling of discs, facing along it (a wall under a
    // ceiling, the Cornell box's case), moved in small steps across one
    // disc spacing: a disc whose centre passes through the plane of a face
    // of the microbuffer's cube must not cover that whole face. (It did:
    // the back wall of the Cornell box came out in vertical streaks.)
    let (side, h, k) = (2.0f32, 0.2f32, 80);
    let cloud = square(side, k, h, Vec3::new(0.0, 0.0, -1.0), [1.0; 3]);
    let tree = Octree::new(&cloud);
    let n = Vec3::new(0.0, -1.0, 0.0);
    let mut buf = MicroBuffer::new(20);
    let spacing = side / k as f32;
    let mut seen = vec![];
    for step in 0..=20 {
        let x = spacing * (0.5 + step as f32 / 20.0);
        let (occ, _) = tree.gather(&cloud, Vec3::new(x, 0.0, 0.0), n, &Gather::default(), &mut buf);
        seen.push(occ);
    }
    let want = square_form_factor(side, h, n, spacing);
    let (lo, hi) = seen.iter().fold((f32::MAX, f32::MIN), |(l, h), &o| (l.min(o), h.max(o)));
    assert!(hi - lo < 0.01, "occlusion {lo}..{hi} across one disc spacing: {seen:?}");
    assert!((seen[10] - want).abs() < 0.03, "{} vs the form factor {want}", seen[10]);
}

#[test]
fn a_point_inside_a_closed_emitter_receives_its_radiosity() {
    // A cube of six squares facing in, radiosity 1: occlusion 1 and
    // colour 1 whichever way the point faces.
    let mut cloud = PointCloud {
        channels: vec![Channel { name: "_radiosity".into(), ty: ChannelType::Color, offset: 0 }],
        stride: 3,
        ..PointCloud::default()
    };
    let face = square(2.0, 40, 0.0, Vec3::ZERO, [1.0; 3]);
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            for p in &face.positions {
                let mut q = [0.0; 3];
                q[axis] = sign;
                q[(axis + 1) % 3] = p.x;
                q[(axis + 2) % 3] = p.y;
                let mut n = [0.0; 3];
                n[axis] = -sign;
                cloud.positions.push(Vec3::from_array(q));
                cloud.normals.push(Vec3::from_array(n));
                cloud.radii.push(face.radii[0]);
                cloud.data.extend_from_slice(&[1.0, 1.0, 1.0]);
            }
        }
    }
    let tree = Octree::new(&cloud);
    let mut buf = MicroBuffer::new(10);
    for n in [Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.3, -0.5, 0.8).normalize()] {
        for p in [Vec3::ZERO, Vec3::new(0.3, 0.2, -0.4)] {
            let (occ, col) = tree.gather(&cloud, p, n, &Gather::default(), &mut buf);
            assert!((occ - 1.0).abs() < 0.01 && (col[1] - 1.0).abs() < 0.01, "{p:?} {n:?}: {occ} {col:?}");
        }
    }
    // And nothing at all out in the open.
    let (occ, _) =
        tree.gather(&cloud, Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 0.0, 1.0), &Gather::default(), &mut buf);
    assert_eq!(occ, 0.0);
}

#[test]
fn baked_points_come_out_in_one_order_whatever_order_they_came_in() {
    let spec = [("_area", ChannelType::Float), ("Cs", ChannelType::Color)];
    let records: Vec<Vec<f32>> = (0..50)
        .map(|i| {
            let f = i as f32;
            vec![f.sin(), f.cos(), f * 0.1, 0.0, 0.0, 1.0, 0.1, f, 1.0, 0.5, 0.25]
        })
        .collect();
    let bake = |order: &[usize], path: &PathBuf| {
        let store = BakeStore::new(Default::default(), Default::default(), [1.0; 3]);
        // In pieces, as grids come from threads.
        for chunk in order.chunks(7) {
            let flat: Vec<f32> = chunk.iter().flat_map(|&i| records[i].clone()).collect();
            assert!(store.add_points(path.to_str().unwrap(), &spec, &flat).is_empty());
        }
        let done = store.finish();
        assert_eq!(done.len(), 1);
        assert_eq!(*done[0].1.as_ref().unwrap(), 50);
        std::fs::read(path).unwrap()
    };
    let forward: Vec<usize> = (0..50).collect();
    let mut shuffled = forward.clone();
    shuffled.reverse();
    shuffled.swap(3, 40);
    let (a, b) = (temp("order-a.ptc"), temp("order-b.ptc"));
    assert_eq!(bake(&forward, &a), bake(&shuffled, &b));
    let cloud = PointCloud::read(&a).unwrap();
    assert_eq!(cloud.len(), 50);
    let cs = cloud.channel("Cs").unwrap().clone();
    for i in 0..50 {
        assert_eq!(cloud.value(&cs, i), &[1.0, 0.5, 0.25]);
    }
    // A channel baked again with another type is refused, with a reason.
    let store = BakeStore::new(Default::default(), Default::default(), [1.0; 3]);
    let p = temp("types.ptc");
    let p = p.to_str().unwrap();
    assert!(store.add_points(p, &[("x", ChannelType::Float)], &[0.0; 8]).is_empty());
    assert_eq!(
        store.add_points(p, &[("x", ChannelType::Color)], &[0.0; 10]),
        vec![format!("the channel \"x\" of `{p}` was baked as a float before; this color is not written")]
    );
}

#[test]
fn a_bake_file_becomes_a_picture_of_its_values() {
    // A linear ramp in s baked at texel centres of an 8×8 texture.
    let n = 8;
    let mut records = vec![];
    for j in 0..n {
        for i in 0..n {
            let (s, t) = ((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
            records.extend_from_slice(&[s, t, s, 1.0 - t, 0.5]);
        }
    }
    let image = sheen_tex::bake::bake_image(3, &records, n as u32);
    for j in 0..n as u32 {
        for i in 0..n as u32 {
            let s = (i as f32 + 0.5) / n as f32;
            assert!((image.get(i, j, 0) - s).abs() < 1e-6);
        }
    }
    // Half the records missing: the holes take their neighbours' values.
    let half: Vec<f32> = records.chunks(5).step_by(2).flatten().copied().collect();
    let image = sheen_tex::bake::bake_image(3, &half, n as u32);
    assert!(image.data.iter().all(|v| v.is_finite() && *v >= 0.0 && *v <= 1.0));
    assert!(image.data.chunks(3).all(|px| px[2] == 0.5));
    let _ = PI;
}
