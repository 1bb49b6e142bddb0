//! `sheen txmake`: texture files from pictures, with txmake's options.
//!
//! ```text
//! sheen txmake [options] IN OUT                  a mip-mapped texture
//! sheen txmake -envlatl [options] IN OUT         a lat-long environment map
//! sheen txmake -envcube PX NX PY NY PZ NZ OUT    a cube-face environment map
//! sheen txmake -shadow IN OUT                    a shadow map from a depth map
//! sheen txmake [-bake RES] IN.bake OUT           a texture of a 2-D bake file
//!                                     (`bake()`; RES texels square, 128)
//! options: -mode|-smode|-tmode black|periodic|clamp   (default black)
//!          -filter box|triangle|gaussian|catmull-rom|mitchell|sinc
//!                                     (mitchell 2.5 wide; a named one 1)
//!          -filterwidth W, -sfilterwidth W, -tfilterwidth W
//!          -resize up|down|round|none              (none)
//!          -fov DEGREES (cube faces, 90)   -byte|-short|-float (keep)
//! ```

use sheen_diag::{Diagnostic, Reporter};
use sheen_tex::make::{make_baked, make_cube_face, make_latlong, make_shadow, make_texture, TextureSettings};
use sheen_tex::{ResampleFilter, Resize, SampleType, TextureMeta, Wrap};
use std::path::Path;

/// What kind of file to make.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Texture,
    LatLong,
    Cube,
    Shadow,
}

/// Runs `sheen txmake ARGS`; problems go to `reporter`, a summary of the
/// file made to standard output.
pub fn run(reporter: &dyn Reporter, args: &[String]) {
    match parse_and_make(args) {
        Ok(summary) => println!("{summary}"),
        Err(e) => reporter.report(Diagnostic::error(format!("txmake: {e}"))),
    }
}

fn parse_and_make(args: &[String]) -> Result<String, String> {
    let mut kind = Kind::Texture;
    let mut wrap = [Wrap::Black; 2];
    // Without -filter, ResampleFilter::MIPMAP; a filter named without
    // widths is one texel wide.
    let mipmap = sheen_tex::ResampleFilter::MIPMAP;
    let (mut filter, mut swidth, mut twidth) = ("mitchell".to_string(), mipmap.swidth, mipmap.twidth);
    let mut width_given = false;
    let mut resize = Resize::None;
    let mut sample = None;
    let mut fov = 90.0f32;
    let mut bake_res = None;
    let mut files: Vec<&str> = vec![];
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value =
            |what: &str| it.next().map(String::as_str).ok_or(format!("`{a}` needs {what} after it"));
        let number = |v: &str| v.parse::<f32>().map_err(|_| format!("`{a}` needs a number, not `{v}`"));
        let wrap_mode = |v: &str| {
            Wrap::parse(v).ok_or(format!("there is no wrap mode `{v}`; use black, periodic or clamp"))
        };
        match a.as_str() {
            "-mode" | "-wrap" => wrap = [wrap_mode(value("a wrap mode")?)?; 2],
            "-smode" | "-swrap" => wrap[0] = wrap_mode(value("a wrap mode")?)?,
            "-tmode" | "-twrap" => wrap[1] = wrap_mode(value("a wrap mode")?)?,
            "-filter" => {
                filter = value("a filter name")?.to_string();
                if !width_given {
                    (swidth, twidth) = (1.0, 1.0);
                }
            }
            "-filterwidth" => {
                swidth = number(value("a width")?)?;
                twidth = swidth;
                width_given = true;
            }
            "-sfilterwidth" => {
                swidth = number(value("a width")?)?;
                width_given = true;
            }
            "-tfilterwidth" => {
                twidth = number(value("a width")?)?;
                width_given = true;
            }
            "-resize" => {
                let v = value("up, down, round or none")?;
                resize =
                    Resize::parse(v).ok_or(format!("`-resize` takes up, down, round or none, not `{v}`"))?;
            }
            "-fov" => fov = number(value("an angle in degrees")?)?,
            "-bake" => {
                let v = value("a size in texels")?;
                bake_res = Some(bake_size(v)?);
            }
            bake if bake.starts_with("-bake=") => bake_res = Some(bake_size(&bake[6..])?),
            "-byte" => sample = Some(SampleType::U8),
            "-short" => sample = Some(SampleType::U16),
            "-float" => sample = Some(SampleType::F32),
            "-envlatl" => kind = Kind::LatLong,
            "-envcube" => kind = Kind::Cube,
            "-shadow" => kind = Kind::Shadow,
            other if other.starts_with('-') && other.len() > 1 => {
                return Err(format!("there is no option `{other}` (see `sheen txmake --help`)"));
            }
            file => files.push(file),
        }
    }
    let filter = ResampleFilter::parse(&filter, swidth, twidth)?;
    let settings = TextureSettings { wrap, filter, resize, sample };
    let wanted = if kind == Kind::Cube { 7 } else { 2 };
    if files.len() != wanted {
        let what = if kind == Kind::Cube {
            "six face pictures (+x −x +y −y +z −z) and"
        } else {
            "a picture and"
        };
        return Err(format!("give {what} the file to make ({} names given)", files.len()));
    }
    let out = Path::new(files[wanted - 1]);
    let meta = match kind {
        Kind::Texture => match bake_res {
            Some(res) => make_baked(Path::new(files[0]), out, res, &settings),
            None => make_texture(Path::new(files[0]), out, &settings),
        },
        Kind::LatLong => make_latlong(Path::new(files[0]), out, &settings),
        Kind::Cube => {
            let faces = [0, 1, 2, 3, 4, 5].map(|k| Path::new(files[k]));
            make_cube_face(faces, out, fov, &settings)
        }
        Kind::Shadow => {
            let map = make_shadow(Path::new(files[0]), out).map_err(|e| e.to_string())?;
            return Ok(format!("{}: a {}×{} shadow map", out.display(), map.width, map.height));
        }
    }
    .map_err(|e| e.to_string())?;
    Ok(summary(out, &meta))
}

/// `-bake`'s size: 2 to 8192 texels (teqser takes 2 to 2048).
fn bake_size(v: &str) -> Result<u32, String> {
    v.parse::<u32>()
        .ok()
        .filter(|r| (2..=8192).contains(r))
        .ok_or(format!("`-bake` takes a size from 2 to 8192 texels, not `{v}`"))
}

fn summary(out: &Path, m: &TextureMeta) -> String {
    let bits = match m.sample {
        SampleType::U8 => "8-bit",
        SampleType::U16 => "16-bit",
        SampleType::F32 => "float",
    };
    format!(
        "{}: {} {}×{}, {} channel{} {bits}, {} mip levels, wrap {},{}",
        out.display(),
        m.kind.tag(),
        m.width(),
        m.height(),
        m.channels,
        if m.channels == 1 { "" } else { "s" },
        m.levels.len(),
        m.wrap[0].name(),
        m.wrap[1].name()
    )
}
