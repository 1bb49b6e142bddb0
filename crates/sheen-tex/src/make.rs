//! Making Sheen's texture files from pictures: what `MakeTexture`,
//! `MakeLatLongEnvironment`, `MakeCubeFaceEnvironment`, `MakeShadow` and
//! `sheen txmake` do. Each reads its pictures whole, mip-maps them with the
//! filter asked for, and writes the file under a temporary name, renamed
//! when complete. Errors name the file they concern.

use crate::depth::DepthMap;
use crate::file::{level_sizes, write_texture, TextureMeta};
use crate::image::read_image;
use crate::mipmap::{pyramid, resample};
use crate::{Image, ResampleFilter, Resize, SampleType, TexError, TextureKind, Wrap, TILE};
use std::path::Path;

/// How a plain texture is made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureSettings {
    /// s and t.
    pub wrap: [Wrap; 2],
    /// Resizes and makes the mip levels ([`ResampleFilter::MIPMAP`] by
    /// default).
    pub filter: ResampleFilter,
    pub resize: Resize,
    /// Stored precision; `None` keeps the picture's.
    pub sample: Option<SampleType>,
}

impl Default for TextureSettings {
    fn default() -> TextureSettings {
        TextureSettings {
            wrap: [Wrap::Black; 2],
            filter: ResampleFilter::MIPMAP,
            resize: Resize::None,
            sample: None,
        }
    }
}

fn read(path: &Path) -> Result<Image, TexError> {
    read_image(path).map_err(|e| TexError::new(format!("cannot read `{}`: {e}", path.display())))
}

fn write(path: &Path, meta: &TextureMeta, faces: &[Vec<Image>]) -> Result<(), TexError> {
    write_texture(path, meta, faces)
        .map_err(|e| TexError::new(format!("cannot write `{}`: {e}", path.display())))
}

fn meta(
    kind: TextureKind,
    image: &Image,
    levels: usize,
    faces: u32,
    wrap: [Wrap; 2],
    sample: SampleType,
) -> TextureMeta {
    TextureMeta {
        kind,
        channels: image.channels,
        sample,
        levels: level_sizes(image.width, image.height)[..levels].to_vec(),
        faces,
        wrap,
        fov_cot: 1.0,
        world_to_camera: image.tags.world_to_camera,
        world_to_ndc: image.tags.world_to_ndc,
        tile_log2: TILE.trailing_zeros(),
    }
}

fn resized(image: Image, s: &TextureSettings) -> Image {
    let (w, h) = (s.resize.size(image.width), s.resize.size(image.height));
    if (w, h) == (image.width, image.height) {
        image
    } else {
        resample(&image, w, h, &s.filter, s.wrap)
    }
}

/// `MakeTexture` / `sheen txmake`: a mip-mapped texture of `input` (a
/// picture, or a 2-D bake file, made [`DEFAULT_BAKE_RES`] texels square).
pub fn make_texture(input: &Path, output: &Path, s: &TextureSettings) -> Result<TextureMeta, TexError> {
    if is_bake_file(input) {
        return make_baked(input, output, DEFAULT_BAKE_RES, s);
    }
    make_2d(TextureKind::Plain, input, output, s)
}

/// The size of a texture made from a bake file when none is asked for
/// (as `teqser -bake`).
pub const DEFAULT_BAKE_RES: u32 = 128;

/// Whether `path` is a 2-D bake file (by its first line).
pub fn is_bake_file(path: &Path) -> bool {
    let mut head = [0u8; 15];
    std::fs::File::open(path)
        .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut head))
        .is_ok_and(|_| head == *crate::bake::BAKE_MAGIC.as_bytes())
}

/// A `res`×`res` mip-mapped texture of the records of the 2-D bake file
/// `input` (`bake()` in a shader; [`crate::bake::bake_image`]).
pub fn make_baked(
    input: &Path,
    output: &Path,
    res: u32,
    s: &TextureSettings,
) -> Result<TextureMeta, TexError> {
    let (elements, records) = crate::bake::read_bake(input)
        .map_err(|e| TexError::new(format!("cannot read `{}`: {e}", input.display())))?;
    texture_from_image(TextureKind::Plain, crate::bake::bake_image(elements, &records, res), output, s)
}

/// `MakeLatLongEnvironment`: a latitude-longitude environment map
/// (periodic in s, clamped in t).
pub fn make_latlong(input: &Path, output: &Path, s: &TextureSettings) -> Result<TextureMeta, TexError> {
    make_2d(TextureKind::LatLong, input, output, s)
}

fn make_2d(
    kind: TextureKind,
    input: &Path,
    output: &Path,
    s: &TextureSettings,
) -> Result<TextureMeta, TexError> {
    texture_from_image(kind, read(input)?, output, s)
}

/// A texture of `kind` (plain or lat-long: periodic in s, clamped in t)
/// made from a picture in memory.
pub fn texture_from_image(
    kind: TextureKind,
    image: Image,
    output: &Path,
    s: &TextureSettings,
) -> Result<TextureMeta, TexError> {
    let s = &match kind {
        TextureKind::LatLong => TextureSettings { wrap: [Wrap::Periodic, Wrap::Clamp], ..*s },
        _ => *s,
    };
    let image = resized(image, s);
    let sample = s.sample.unwrap_or(image.sample);
    let levels = pyramid(image, &s.filter, s.wrap);
    let m = meta(kind, &levels[0], levels.len(), 1, s.wrap, sample);
    write(output, &m, &[levels])?;
    Ok(m)
}

/// `MakeCubeFaceEnvironment`: six square views from one point, in the
/// order +x −x +y −y +z −z, each rendered with field of view `fov` degrees
/// by a camera at the origin looking along the axis (up +y for the x and z
/// faces, −z for +y, +z for −y; [`crate::cube_face_camera`]).
pub fn make_cube_face(
    faces: [&Path; 6],
    output: &Path,
    fov: f32,
    s: &TextureSettings,
) -> Result<TextureMeta, TexError> {
    if !(fov.is_finite() && fov > 0.0 && fov < 180.0) {
        return Err(TexError::new(format!(
            "the cube faces' field of view {fov} is not between 0 and 180 degrees"
        )));
    }
    let images =
        faces.iter().map(|p| read(p).map(|i| resized(i, s))).collect::<Result<Vec<Image>, TexError>>()?;
    let first = &images[0];
    for (p, i) in faces.iter().zip(&images) {
        if (i.width, i.height, i.channels) != (first.width, first.height, first.channels) {
            return Err(TexError::new(format!(
                "the cube faces differ: `{}` is {}×{} with {} channels, `{}` {}×{} with {}",
                faces[0].display(),
                first.width,
                first.height,
                first.channels,
                p.display(),
                i.width,
                i.height,
                i.channels
            )));
        }
    }
    let sample =
        s.sample.unwrap_or(images.iter().map(|i| i.sample).max_by_key(|t| t.bytes()).unwrap_or(first.sample));
    let wrap = [Wrap::Clamp; 2];
    let mut m =
        meta(TextureKind::CubeFace, first, level_sizes(first.width, first.height).len(), 6, wrap, sample);
    m.fov_cot = 1.0 / (0.5 * fov.to_radians()).tan();
    let levels: Vec<Vec<Image>> = images.into_iter().map(|i| pyramid(i, &s.filter, wrap)).collect();
    write(output, &m, &levels)?;
    Ok(m)
}

/// `MakeShadow`: a shadow map from a depth map a shadow pass rendered
/// (`Display "zfile"` or `"shadow"`).
pub fn make_shadow(input: &Path, output: &Path) -> Result<DepthMap, TexError> {
    let map = DepthMap::read(input)
        .map_err(|e| TexError::new(format!("cannot read `{}`: {e}", input.display())))?;
    map.write(output).map_err(|e| TexError::new(format!("cannot write `{}`: {e}", output.display())))?;
    Ok(map)
}
