//! Baking (rsl2.md §8): what `bake3d` and `bake` write during a frame,
//! gathered from every thread and written when the frame ends, and the
//! 2-D bake files made into textures.
//!
//! A frame's points for one file are kept in memory and written, whole, by
//! [`BakeStore::finish`], so a later frame reading the file finds it
//! complete. Points come from grids shaded on any thread in any order, so
//! before writing they are put in one order that depends on nothing but
//! their values (each record's floats compared in turn): the file is the
//! same bytes whatever the number of threads.
//!
//! The 2-D bake file is Aqsis's (`teqser -bake` reads it): the line
//! `Aqsis bake file`, the number of floats of each value, then one line of
//! `s t value…` per point.

use crate::image::Image;
use crate::points::{write_atomically, Channel, ChannelType, PointCloud};
use crate::{SampleType, TexError};
use sheen_math::{Matrix, Vec3};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Mutex;

/// The first line of a 2-D bake file.
pub const BAKE_MAGIC: &str = "Aqsis bake file";

/// Everything baked in one frame, by file name.
pub struct BakeStore {
    files: Mutex<BTreeMap<String, Pending>>,
    world_to_eye: Matrix,
    eye_to_screen: Matrix,
    image: [f32; 3],
}

enum Pending {
    Cloud(CloudBake),
    Flat { elements: usize, records: Vec<f32> },
}

/// A point cloud being baked, a column per channel (zeros where a point
/// was baked without that channel).
#[derive(Default)]
struct CloudBake {
    points: usize,
    /// Position, normal and radius: 7 floats a point.
    geometry: Vec<f32>,
    columns: Vec<(String, ChannelType, Vec<f32>)>,
}

impl BakeStore {
    /// A store for a frame seen by a camera with these matrices and image
    /// size (recorded in point-cloud headers).
    pub fn new(world_to_eye: Matrix, eye_to_screen: Matrix, image: [f32; 3]) -> BakeStore {
        BakeStore { files: Mutex::new(BTreeMap::new()), world_to_eye, eye_to_screen, image }
    }

    /// Whether nothing was baked.
    pub fn is_empty(&self) -> bool {
        self.files.lock().map(|f| f.is_empty()).unwrap_or(true)
    }

    /// Adds points to the cloud `file`: each record is the position, the
    /// normal, the radius and then the floats of `channels` in order.
    /// Returns a sentence for each channel not written (it was baked
    /// into the file before with another type).
    pub fn add_points(&self, file: &str, channels: &[(&str, ChannelType)], records: &[f32]) -> Vec<String> {
        let stride = 7 + channels.iter().map(|c| c.1.count()).sum::<usize>();
        let n = records.len() / stride;
        let mut problems = vec![];
        let Ok(mut files) = self.files.lock() else { return problems };
        let pending = files.entry(file.to_string()).or_insert_with(|| Pending::Cloud(CloudBake::default()));
        let Pending::Cloud(cloud) = pending else {
            problems
                .push(format!("`{file}` is baked by `bake()` too; the points of `bake3d()` are not written"));
            return problems;
        };
        // Where each channel goes: its column, or nowhere.
        let mut at = vec![];
        for &(name, ty) in channels {
            match cloud.columns.iter().position(|c| c.0 == name) {
                Some(k) if cloud.columns[k].1.count() == ty.count() => at.push(Some(k)),
                Some(k) => {
                    problems.push(format!(
                        "the channel \"{name}\" of `{file}` was baked as a {} before; this {} is not written",
                        cloud.columns[k].1.name(),
                        ty.name()
                    ));
                    at.push(None);
                }
                None => {
                    cloud.columns.push((name.to_string(), ty, vec![0.0; cloud.points * ty.count()]));
                    at.push(Some(cloud.columns.len() - 1));
                }
            }
        }
        for rec in records.chunks_exact(stride).take(n) {
            cloud.geometry.extend_from_slice(&rec[..7]);
            let mut written = vec![false; cloud.columns.len()];
            let mut off = 7;
            for (&(_, ty), &to) in channels.iter().zip(&at) {
                if let Some(k) = to {
                    cloud.columns[k].2.extend_from_slice(&rec[off..off + ty.count()]);
                    written[k] = true;
                }
                off += ty.count();
            }
            for (k, col) in cloud.columns.iter_mut().enumerate() {
                if !written[k] {
                    col.2.extend(std::iter::repeat_n(0.0, col.1.count()));
                }
            }
            cloud.points += 1;
        }
        problems
    }

    /// Adds 2-D records (s, t, then `elements` floats each) to `file`.
    /// Returns a sentence when they are not written.
    pub fn add_flat(&self, file: &str, elements: usize, records: &[f32]) -> Option<String> {
        let Ok(mut files) = self.files.lock() else { return None };
        let pending =
            files.entry(file.to_string()).or_insert_with(|| Pending::Flat { elements, records: vec![] });
        match pending {
            Pending::Flat { elements: e, records: r } if *e == elements => {
                r.extend_from_slice(records);
                None
            }
            Pending::Flat { elements: e, .. } => Some(format!(
                "`{file}` is baked with {e} floats a value; these values of {elements} are not written"
            )),
            Pending::Cloud(_) => Some(format!(
                "`{file}` is a point cloud of `bake3d()`; the values of `bake()` are not written"
            )),
        }
    }

    /// Writes every file baked (each under a temporary name, then renamed)
    /// and says, per file in name order, how many points it got or why it
    /// could not be written.
    pub fn finish(self) -> Vec<(String, Result<usize, TexError>)> {
        let files = self.files.into_inner().unwrap_or_default();
        let mut done = vec![];
        for (name, pending) in files {
            let result = match pending {
                Pending::Cloud(bake) => {
                    let cloud = bake.into_cloud(self.world_to_eye, self.eye_to_screen, self.image);
                    cloud.write(Path::new(&name)).map(|_| cloud.len())
                }
                Pending::Flat { elements, records } => {
                    let n = records.len() / (2 + elements);
                    write_atomically(Path::new(&name), flat_text(elements, records).as_bytes()).map(|_| n)
                }
            };
            done.push((name, result.map_err(|e| TexError::new(format!("cannot write it: {e}")))));
        }
        done
    }
}

/// Compares records float by float (total order: the same every run).
fn by_values(a: &[f32], b: &[f32]) -> std::cmp::Ordering {
    a.iter().zip(b).map(|(x, y)| x.total_cmp(y)).find(|o| o.is_ne()).unwrap_or(std::cmp::Ordering::Equal)
}

impl CloudBake {
    fn into_cloud(self, world_to_eye: Matrix, eye_to_screen: Matrix, image: [f32; 3]) -> PointCloud {
        let stride: usize = self.columns.iter().map(|c| c.1.count()).sum();
        let n = self.points;
        // Each point's whole record, to sort by.
        let full = 7 + stride;
        let mut rows = Vec::with_capacity(n * full);
        for i in 0..n {
            rows.extend_from_slice(&self.geometry[i * 7..i * 7 + 7]);
            for (_, ty, col) in &self.columns {
                let c = ty.count();
                rows.extend_from_slice(&col[i * c..i * c + c]);
            }
        }
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| by_values(&rows[a * full..(a + 1) * full], &rows[b * full..(b + 1) * full]));
        let mut channels = vec![];
        let mut offset = 0;
        for (name, ty, _) in &self.columns {
            channels.push(Channel { name: name.clone(), ty: *ty, offset });
            offset += ty.count();
        }
        let mut cloud =
            PointCloud { channels, stride, world_to_eye, eye_to_screen, image, ..PointCloud::default() };
        for i in order {
            let r = &rows[i * full..(i + 1) * full];
            cloud.positions.push(Vec3::new(r[0], r[1], r[2]));
            cloud.normals.push(Vec3::new(r[3], r[4], r[5]).normalize());
            cloud.radii.push(r[6]);
            cloud.data.extend_from_slice(&r[7..]);
        }
        cloud
    }
}

/// A 2-D bake file's text, its records in one order.
fn flat_text(elements: usize, mut records: Vec<f32>) -> String {
    let width = 2 + elements;
    let mut rows: Vec<&mut [f32]> = records.chunks_exact_mut(width).collect();
    rows.sort_by(|a, b| by_values(a, b));
    let mut out = format!("{BAKE_MAGIC}\n{elements}\n");
    for row in rows {
        let line: Vec<String> = row.iter().map(|v| format!("{v}")).collect();
        out.push_str(&line.join(" "));
        out.push('\n');
    }
    out
}

/// The records of a 2-D bake file: the floats of each value, and the
/// records (s, t, value…) one after the other.
pub fn read_bake(path: &Path) -> Result<(usize, Vec<f32>), TexError> {
    let text = std::fs::read(path).map_err(|e| TexError::io(&e))?;
    let text = String::from_utf8_lossy(&text);
    let mut lines = text.lines();
    if lines.next().map(str::trim) != Some(BAKE_MAGIC) {
        return Err(TexError::new(format!("it is not a bake file (its first line is not `{BAKE_MAGIC}`)")));
    }
    let elements = lines
        .next()
        .and_then(|l| l.trim().parse::<usize>().ok())
        .filter(|e| (1..=16).contains(e))
        .ok_or_else(|| TexError::new("its second line does not give the floats of a value (1 to 16)"))?;
    let mut records = vec![];
    for (k, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let values: Vec<f32> = line.split_whitespace().filter_map(|w| w.parse().ok()).collect();
        if values.len() < 2 + elements {
            return Err(TexError::new(format!(
                "line {} holds {} numbers; a record has {} (s, t and the value)",
                k + 3,
                values.len(),
                2 + elements
            )));
        }
        records.extend_from_slice(&values[..2 + elements]);
    }
    Ok((elements, records))
}

/// A `res`×`res` picture of baked records: each splatted bilinearly into
/// the four texels around its (s, t) (texel i covers [i/res, (i+1)/res)),
/// each texel the weighted mean of what fell on it; texels nothing fell on
/// take the mean of their filled neighbours, ring by ring, so lookups near
/// a seam find colour rather than black.
pub fn bake_image(elements: usize, records: &[f32], res: u32) -> Image {
    let res = res.clamp(2, 8192);
    let n = res as usize;
    let mut sum = vec![0.0f32; n * n * elements];
    let mut weight = vec![0.0f32; n * n];
    for r in records.chunks_exact(2 + elements) {
        if !r.iter().all(|v| v.is_finite()) {
            continue;
        }
        let x = r[0].clamp(0.0, 1.0) * res as f32 - 0.5;
        let y = r[1].clamp(0.0, 1.0) * res as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        for (dx, dy, w) in [
            (0, 0, (1.0 - fx) * (1.0 - fy)),
            (1, 0, fx * (1.0 - fy)),
            (0, 1, (1.0 - fx) * fy),
            (1, 1, fx * fy),
        ] {
            let (px, py) = (x0 as i64 + dx, y0 as i64 + dy);
            if w <= 0.0 || px < 0 || py < 0 || px >= n as i64 || py >= n as i64 {
                continue;
            }
            let k = py as usize * n + px as usize;
            weight[k] += w;
            for c in 0..elements {
                sum[k * elements + c] += w * r[2 + c];
            }
        }
    }
    let mut filled: Vec<bool> = weight.iter().map(|&w| w > 0.0).collect();
    for k in 0..n * n {
        if filled[k] {
            for c in 0..elements {
                sum[k * elements + c] /= weight[k];
            }
        }
    }
    // Fill the holes from their neighbours, one ring at a time.
    if filled.iter().any(|&f| f) {
        loop {
            let mut next = filled.clone();
            let mut changed = false;
            for y in 0..n {
                for x in 0..n {
                    let k = y * n + x;
                    if filled[k] {
                        continue;
                    }
                    let mut acc = [0.0f32; 16];
                    let mut count = 0;
                    for (dx, dy) in [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)] {
                        let (px, py) = (x as i64 + dx, y as i64 + dy);
                        if px < 0 || py < 0 || px >= n as i64 || py >= n as i64 {
                            continue;
                        }
                        let j = py as usize * n + px as usize;
                        if filled[j] {
                            for c in 0..elements {
                                acc[c] += sum[j * elements + c];
                            }
                            count += 1;
                        }
                    }
                    if count > 0 {
                        for c in 0..elements {
                            sum[k * elements + c] = acc[c] / count as f32;
                        }
                        next[k] = true;
                        changed = true;
                    }
                }
            }
            filled = next;
            if !changed {
                break;
            }
        }
    }
    let mut image = Image::new(res, res, elements, SampleType::F32);
    image.data = sum;
    image
}
