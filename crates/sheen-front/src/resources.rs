//! The `MakeTexture` family of RIB requests, carried out with `sheen_tex`
//! as the scene meets them (so a shadow pass rendered earlier in the same
//! file can be made into the shadow map a later frame reads). Files are
//! named relative to the current directory.

use sheen_diag::{Diagnostic, Reporter, Span};
use sheen_rib::{Loc, Make, ParamList};
use sheen_scene::Resources;
use sheen_tex::make::{make_cube_face, make_latlong, make_shadow, make_texture, TextureSettings};
use sheen_tex::{ResampleFilter, Resize, Wrap};
use std::path::Path;

/// Makes texture files for the scene.
pub struct TextureMaker;

impl Resources for TextureMaker {
    fn make(&mut self, request: &Make, params: &ParamList, at: Loc, reporter: &dyn Reporter) {
        let error = |span: Span, msg: String| reporter.report(Diagnostic::error(msg).at(span));
        let filter = |name: &str, sw: f32, tw: f32, arg: usize| {
            ResampleFilter::parse(name, sw, tw).map_err(|e| error(at.arg(arg), e)).ok()
        };
        let resize = match params.get("resize") {
            None => Resize::None,
            Some(p) => match p.values.string(0).and_then(Resize::parse) {
                Some(r) => r,
                None => {
                    error(
                        p.value_span,
                        "\"resize\" is one of \"up\", \"down\", \"round\" or \"none\"".into(),
                    );
                    return;
                }
            },
        };
        let result = match *request {
            Make::Texture { bump: true, .. } => {
                reporter.report(
                    Diagnostic::warning(
                        "`MakeBump` is obsolete and not supported; `bump()` reads a texture made by `MakeTexture`",
                    )
                    .at(at.request),
                );
                return;
            }
            Make::Texture { picture, texture, swrap, twrap, filter: name, swidth, twidth, .. } => {
                let wrap = |w: &str, arg: usize| {
                    Wrap::parse(w).ok_or_else(|| {
                        error(
                            at.arg(arg),
                            format!(
                                "there is no wrap mode \"{w}\"; use \"black\", \"periodic\" or \"clamp\""
                            ),
                        )
                    })
                };
                let (Ok(s), Ok(t), Some(filter)) =
                    (wrap(swrap, 2), wrap(twrap, 3), filter(name, swidth, twidth, 4))
                else {
                    return;
                };
                let settings = TextureSettings { wrap: [s, t], filter, resize, sample: None };
                make_texture(Path::new(picture), Path::new(texture), &settings).map(|_| ())
            }
            Make::LatLongEnvironment { picture, texture, filter: name, swidth, twidth } => {
                let Some(filter) = filter(name, swidth, twidth, 2) else { return };
                let settings = TextureSettings { filter, resize, ..TextureSettings::default() };
                make_latlong(Path::new(picture), Path::new(texture), &settings).map(|_| ())
            }
            Make::CubeFaceEnvironment { faces, texture, fov, filter: name, swidth, twidth } => {
                let Some(filter) = filter(name, swidth, twidth, 8) else { return };
                let settings = TextureSettings { filter, resize, ..TextureSettings::default() };
                make_cube_face(faces.map(Path::new), Path::new(texture), fov, &settings).map(|_| ())
            }
            Make::Shadow { picture, texture } => {
                make_shadow(Path::new(picture), Path::new(texture)).map(|_| ())
            }
            Make::Occlusion { .. } => {
                reporter.report(
                    Diagnostic::warning("`MakeOcclusion` is not supported; ignoring it").at(at.request),
                );
                return;
            }
        };
        if let Err(e) = result {
            error(at.request, format!("`{}` failed: {e}", request.request_name()));
        }
    }
}
