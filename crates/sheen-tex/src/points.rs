//! Point clouds (rsl2.md §8.2): the points `bake3d` writes and `texture3d`
//! and point-based `occlusion`/`indirectdiffuse` read, each a position, a
//! normal, a radius and named channels, and their file.
//!
//! The file is PRMan's `.ptc` as Partio (and so Aqsis 1.8's `bake3d`)
//! writes and reads it, little-endian: the magic `pptc`, version 0, the
//! point count as a double, the bounding box, two 4×4 matrices (world →
//! eye, eye → screen), the image size, the channel count and floats per
//! point, one line `"type name\n"` per channel, then per point its
//! position (3 floats), its normal packed in two 16-bit integers (the
//! angle about z and z itself; both 65535 for no normal), its radius and
//! its channels' floats. Versions 1 and 2 (PRMan's later headers) are read
//! too, and a gzip-compressed file is read as Partio reads one.
//!
//! Reading never trusts the header: the points it claims must be in the
//! file before any memory is set aside for them, and every count, name
//! and length is checked, so a truncated or foreign file is an error
//! naming what is wrong, not a crash or a huge allocation. A file is
//! written under a temporary name in its directory and renamed when
//! complete.

use crate::TexError;
use sheen_math::{Matrix, Vec3};
use std::io::{Read, Write};
use std::path::Path;

/// The type of a channel, as a shader variable and in the file's header.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChannelType {
    Float,
    Color,
    Point,
    Vector,
    Normal,
    Matrix,
}

impl ChannelType {
    /// Floats per point.
    pub fn count(self) -> usize {
        match self {
            ChannelType::Float => 1,
            ChannelType::Matrix => 16,
            _ => 3,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ChannelType::Float => "float",
            ChannelType::Color => "color",
            ChannelType::Point => "point",
            ChannelType::Vector => "vector",
            ChannelType::Normal => "normal",
            ChannelType::Matrix => "matrix",
        }
    }

    pub fn parse(name: &str) -> Option<ChannelType> {
        Some(match name {
            "float" => ChannelType::Float,
            "color" => ChannelType::Color,
            "point" => ChannelType::Point,
            "vector" => ChannelType::Vector,
            "normal" => ChannelType::Normal,
            "matrix" => ChannelType::Matrix,
            _ => return None,
        })
    }
}

/// One named channel and where its floats start in a point's record.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    pub name: String,
    pub ty: ChannelType,
    pub offset: usize,
}

/// Points with their normals, radii and channels, in memory.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointCloud {
    pub positions: Vec<Vec3>,
    /// Unit normals, or zero for points without one (volume points).
    pub normals: Vec<Vec3>,
    pub radii: Vec<f32>,
    pub channels: Vec<Channel>,
    /// Floats per point in `data` (the channels' counts summed).
    pub stride: usize,
    /// The channels of point i at `data[i * stride..]`.
    pub data: Vec<f32>,
    /// World → eye and eye → screen of the camera it was baked from.
    pub world_to_eye: Matrix,
    pub eye_to_screen: Matrix,
    /// Image width, height and depth of that camera.
    pub image: [f32; 3],
}

/// Most channels a file may declare, and the longest header line: more
/// than any baker writes, little enough to read before trusting the file.
const MAX_CHANNELS: usize = 1024;
const MAX_LINE: usize = 1024;
const MAGIC: &[u8; 4] = b"pptc";
/// Most bytes a gzip-compressed cloud may inflate to (4 GB).
const MAX_INFLATED: u64 = 4 << 30;

impl PointCloud {
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    pub fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name)
    }

    /// The floats of `channel` at point `i`.
    pub fn value(&self, channel: &Channel, i: usize) -> &[f32] {
        let at = i * self.stride + channel.offset;
        &self.data[at..at + channel.ty.count()]
    }

    /// Reads a point-cloud file.
    pub fn read(path: &Path) -> Result<PointCloud, TexError> {
        let bytes = std::fs::read(path).map_err(|e| TexError::io(&e))?;
        let bytes = if bytes.starts_with(&[0x1f, 0x8b]) {
            let mut out = vec![];
            flate2::read::GzDecoder::new(&bytes[..])
                .take(MAX_INFLATED)
                .read_to_end(&mut out)
                .map_err(|e| TexError::new(format!("its gzip compression is damaged ({e})")))?;
            out
        } else {
            bytes
        };
        PointCloud::parse(&bytes)
    }

    /// A point cloud from the bytes of its file.
    pub fn parse(bytes: &[u8]) -> Result<PointCloud, TexError> {
        let mut r = Bytes { b: bytes, at: 0 };
        if r.take(4).ok() != Some(&MAGIC[..]) {
            return Err(TexError::new("it is not a point cloud (no `pptc` magic number at its start)"));
        }
        let version = r.i32()?;
        if !(0..=2).contains(&version) {
            return Err(TexError::new(format!(
                "it is a point cloud of version {version}; versions 0 to 2 are read"
            )));
        }
        let count = r.f64()?;
        if !(count >= 0.0 && count.fract() == 0.0 && count < 1e15) {
            return Err(TexError::new(format!("its header gives a point count of {count}")));
        }
        r.take(6 * 4)?; // the bounding box, recomputed from the points
        if version >= 1 {
            r.take(4 * 4)?;
        }
        if version >= 2 {
            r.take(33 * 4)?;
        }
        let world_to_eye = r.matrix()?;
        let eye_to_screen = r.matrix()?;
        let image = [r.f32()?, r.f32()?, r.f32()?];
        let (nvars, stride) = (r.i32()?, r.i32()?);
        if !(0..=MAX_CHANNELS as i32).contains(&nvars) {
            return Err(TexError::new(format!("its header gives {nvars} channels")));
        }
        let mut channels = vec![];
        let mut offset = 0;
        for k in 0..nvars {
            let line = r.line()?;
            let (ty, name) = line.split_once(' ').unwrap_or((line, ""));
            let name = name.trim();
            let Some(ty) = ChannelType::parse(ty) else {
                return Err(TexError::new(format!("channel {} has the unknown type `{ty}`", k + 1)));
            };
            if name.is_empty() {
                return Err(TexError::new(format!("channel {} has no name", k + 1)));
            }
            channels.push(Channel { name: name.to_string(), ty, offset });
            offset += ty.count();
        }
        if stride != offset as i32 {
            return Err(TexError::new(format!(
                "its header gives {stride} floats a point, but its channels add up to {offset}"
            )));
        }
        if version >= 1 {
            r.take(2 * 4)?;
        }
        let record = 3 * 4 + 4 + 4 + 4 * offset;
        let held = (bytes.len() - r.at) / record;
        let count = count as usize;
        if held < count {
            return Err(TexError::new(format!(
                "it is truncated: its header gives {count} points, the file holds {held}"
            )));
        }
        let mut cloud = PointCloud {
            positions: Vec::with_capacity(count),
            normals: Vec::with_capacity(count),
            radii: Vec::with_capacity(count),
            channels,
            stride: offset,
            data: Vec::with_capacity(count * offset),
            world_to_eye,
            eye_to_screen,
            image,
        };
        for _ in 0..count {
            cloud.positions.push(Vec3::new(r.f32()?, r.f32()?, r.f32()?));
            let (phi, z) = (r.u16()?, r.u16()?);
            cloud.normals.push(unpack_normal(phi, z));
            cloud.radii.push(r.f32()?);
            for _ in 0..offset {
                cloud.data.push(r.f32()?);
            }
        }
        Ok(cloud)
    }

    /// The file's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(256 + self.len() * (20 + 4 * self.stride));
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&0i32.to_le_bytes());
        out.extend_from_slice(&(self.len() as f64).to_le_bytes());
        let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(-f32::MAX));
        for &p in &self.positions {
            (lo, hi) = (lo.min(p), hi.max(p));
        }
        if self.is_empty() {
            (lo, hi) = (Vec3::ZERO, Vec3::ZERO);
        }
        let f = |out: &mut Vec<u8>, v: f32| out.extend_from_slice(&v.to_le_bytes());
        for v in lo.to_array().into_iter().chain(hi.to_array()) {
            f(&mut out, v);
        }
        for m in [&self.world_to_eye, &self.eye_to_screen] {
            for row in m.m {
                for v in row {
                    f(&mut out, v);
                }
            }
        }
        for v in self.image {
            f(&mut out, v);
        }
        out.extend_from_slice(&(self.channels.len() as i32).to_le_bytes());
        out.extend_from_slice(&(self.stride as i32).to_le_bytes());
        for c in &self.channels {
            out.extend_from_slice(format!("{} {}\n", c.ty.name(), c.name).as_bytes());
        }
        for i in 0..self.len() {
            for v in self.positions[i].to_array() {
                f(&mut out, v);
            }
            let (phi, z) = pack_normal(self.normals[i]);
            out.extend_from_slice(&phi.to_le_bytes());
            out.extend_from_slice(&z.to_le_bytes());
            f(&mut out, self.radii[i]);
            for &v in &self.data[i * self.stride..(i + 1) * self.stride] {
                f(&mut out, v);
            }
        }
        out
    }

    /// Writes the file: under a temporary name beside `path`, renamed to it
    /// when complete.
    pub fn write(&self, path: &Path) -> Result<(), TexError> {
        write_atomically(path, &self.to_bytes())
    }
}

/// Writes `bytes` to a temporary file beside `path`, then renames it.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), TexError> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    let result = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|_| f.sync_all()))
        .and_then(|_| std::fs::rename(&tmp, path));
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(TexError::io(&e));
    }
    Ok(())
}

/// A unit normal as PRMan's two 16-bit integers: the angle about z and z
/// itself, each over its range; (65535, 65535) is no normal.
pub fn pack_normal(n: Vec3) -> (u16, u16) {
    let l = n.length();
    if l.is_nan() || l <= 0.0 || !n.is_finite() {
        return (65535, 65535);
    }
    let phi = ((n.x.atan2(n.y) / std::f32::consts::TAU + 0.5) * 65535.0 + 0.5) as i32;
    let z = (((n.z / l + 1.0) * 0.5 * 65535.0 + 0.5) as i32).min(65535);
    let phi = if phi == 65535 && z == 65535 { 0 } else { phi.clamp(0, 65535) };
    (phi as u16, z.max(0) as u16)
}

pub fn unpack_normal(phi: u16, z: u16) -> Vec3 {
    if phi == 65535 && z == 65535 {
        return Vec3::ZERO;
    }
    let nz = 2.0 * (z as f32 / 65535.0) - 1.0;
    let angle = std::f32::consts::TAU * (phi as f32 / 65535.0 - 0.5);
    let rxy = (1.0 - nz * nz).max(0.0).sqrt();
    Vec3::new(rxy * angle.sin(), rxy * angle.cos(), nz)
}

/// A cursor over a file's bytes whose reads fail, rather than panic, at
/// its end.
struct Bytes<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Bytes<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], TexError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.b.len());
        let Some(end) = end else {
            return Err(TexError::new("it is truncated: it ends inside its header"));
        };
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], TexError> {
        let mut a = [0; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }

    fn i32(&mut self) -> Result<i32, TexError> {
        Ok(i32::from_le_bytes(self.array()?))
    }

    fn u16(&mut self) -> Result<u16, TexError> {
        Ok(u16::from_le_bytes(self.array()?))
    }

    fn f32(&mut self) -> Result<f32, TexError> {
        Ok(f32::from_le_bytes(self.array()?))
    }

    fn f64(&mut self) -> Result<f64, TexError> {
        Ok(f64::from_le_bytes(self.array()?))
    }

    fn matrix(&mut self) -> Result<Matrix, TexError> {
        let mut m = [[0.0; 4]; 4];
        for row in &mut m {
            for v in row {
                *v = self.f32()?;
            }
        }
        Ok(Matrix { m })
    }

    /// A header line, without its newline.
    fn line(&mut self) -> Result<&'a str, TexError> {
        let rest = &self.b[self.at..];
        let Some(end) = rest.iter().take(MAX_LINE).position(|&c| c == b'\n') else {
            return Err(TexError::new("a channel line of its header is cut off or too long"));
        };
        self.at += end + 1;
        std::str::from_utf8(&rest[..end])
            .map_err(|_| TexError::new("a channel line of its header is not text"))
    }
}
