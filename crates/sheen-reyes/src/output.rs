//! What each `Display` asks for: its channels (colour, alpha, depth, or an
//! arbitrary output variable — a global such as "N" or "s", or a shader's
//! output parameter such as "float myvar"), and how its values are exposed
//! and quantized.
//!
//! Conventions chosen here (the reference leaves them open):
//! * Arbitrary output variables are composited front to back like colour,
//!   each hit weighted by its mean opacity, and filtered with the pixel
//!   filter like colour: they are premultiplied by coverage, so a pixel half
//!   covered by a surface holds half its value (PRMan's default is
//!   unpremultiplied). "Ci" names the colour channels themselves, which are
//!   already premultiplied. Spatial globals are in camera ("current") space.
//! * Depth ("z") is not pixel-filtered: a pixel's depth combines the depths
//!   of its own samples by the depth filter (see `hider`).
//! * Colour and alpha use the frame's `Exposure` and `Quantize`; depth and
//!   output variables are written as floats. A display's own "quantize",
//!   "dither" and "exposure" replace those, except on depth, which is never
//!   quantized; a display holding depth is written as floats throughout.

use crate::imaging::Imaging;
use sheen_diag::{Diagnostic, Reporter};
use sheen_rsl::ValueType;
use sheen_scene::{Display, Frame, Quantize};
use sheen_shade::Global;

/// Where one channel of a display comes from, per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Channel {
    /// Filtered colour r, g, b (0..3) or alpha (3).
    Rgba(usize),
    Depth,
    /// Float `component` of the frame's output variable `slot`.
    Aov {
        slot: usize,
        component: usize,
    },
}

/// Where an output variable's values come from on a shaded grid.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum AovSource {
    Global(Global),
    /// A shader output parameter, by its index in the kept outputs.
    Output(usize),
}

/// One output variable that some display needs, shaded per grid vertex.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Aov {
    pub name: String,
    pub source: AovSource,
    pub components: usize,
    /// Its first float in the per-vertex block of all output variables.
    pub offset: usize,
}

/// A display resolved into channels.
#[derive(Clone, Debug)]
pub(crate) struct Output {
    pub display: Display,
    pub channels: Vec<Channel>,
    pub names: Vec<String>,
    pub imaging: Imaging,
}

/// Every display of a frame and the output variables they share.
#[derive(Clone, Debug, Default)]
pub(crate) struct Outputs {
    pub list: Vec<Output>,
    pub aovs: Vec<Aov>,
    /// Floats per vertex (and per sample) of all output variables.
    pub aov_floats: usize,
    /// Shader output parameters to keep (name, floats), by kept index.
    pub kept: Vec<(String, usize)>,
    pub needs_depth: bool,
}

impl Outputs {
    /// Resolves `displays`; a display asking for a variable nothing in the
    /// frame provides is left out with a warning.
    pub(crate) fn new(
        frame: &Frame,
        displays: &[Display],
        colour: Imaging,
        reporter: &dyn Reporter,
    ) -> Outputs {
        let mut out = Outputs::default();
        for d in displays {
            let channels = match d.mode.as_str() {
                "rgb" => rgba("rgb"),
                "rgba" => rgba("rgba"),
                "a" => rgba("a"),
                "z" => vec![(Channel::Depth, "Z".to_string())],
                "rgbz" | "rgbaz" => {
                    let mut c = rgba(&d.mode[..d.mode.len() - 1]);
                    c.push((Channel::Depth, "Z".to_string()));
                    c
                }
                mode => match out.variable(frame, mode) {
                    Some(c) => c,
                    None => {
                        let msg = format!(
                            "the display \"{}\" asks for \"{mode}\", which is neither a mode, a global variable \
                             nor an output parameter of a shader in the frame; it is not written",
                            d.name
                        );
                        reporter.report(at(Diagnostic::warning(msg), d));
                        continue;
                    }
                },
            };
            let has_depth = channels.iter().any(|(c, _)| *c == Channel::Depth);
            let is_colour = channels.iter().all(|(c, _)| matches!(c, Channel::Rgba(_)));
            out.needs_depth |= has_depth;
            let mut imaging = display_imaging(d, colour, is_colour, has_depth, reporter);
            // `Quantize "name"` for the variable, when the display gives none.
            let variable = d.mode.split_whitespace().last().unwrap_or("");
            if let Some((_, q)) = frame.options.aov_quantize.iter().find(|(n, _)| n == variable) {
                if !is_colour && !has_depth && d.quantize.is_none() {
                    let dither = if d.dither.is_some() { imaging.quantize.dither } else { q.dither };
                    imaging.quantize = Quantize { dither, ..*q };
                }
            }
            let (channels, names) = channels.into_iter().unzip();
            out.list.push(Output { display: d.clone(), channels, names, imaging });
        }
        out
    }

    /// The channels of an output variable "[type] name", adding it to the
    /// frame's list once.
    fn variable(&mut self, frame: &Frame, mode: &str) -> Option<Vec<(Channel, String)>> {
        let words: Vec<&str> = mode.split_whitespace().collect();
        let (declared, name) = match words.as_slice() {
            [name] => (None, *name),
            [ty, name] => (Some(type_named(ty)?), *name),
            _ => return None,
        };
        if name == "Ci" {
            return Some(rgba("rgb"));
        }
        let slot = match self.aovs.iter().position(|a| a.name == name) {
            Some(slot) => slot,
            None => {
                let (source, components) = match Global::from_name(name) {
                    Some(g) => (AovSource::Global(g), g.components()),
                    None => {
                        let components = match declared {
                            Some(t) => t.components(),
                            None => shader_output_type(frame, name)?.components(),
                        };
                        self.kept.push((name.to_string(), components));
                        (AovSource::Output(self.kept.len() - 1), components)
                    }
                };
                self.aovs.push(Aov { name: name.to_string(), source, components, offset: self.aov_floats });
                self.aov_floats += components;
                self.aovs.len() - 1
            }
        };
        let components = self.aovs[slot].components;
        let suffix = ["x", "y", "z"];
        Some(
            (0..components)
                .map(|c| {
                    let label =
                        if components == 1 { name.to_string() } else { format!("{name}.{}", suffix[c]) };
                    (Channel::Aov { slot, component: c }, label)
                })
                .collect(),
        )
    }
}

/// A float-based type keyword of a declaration.
fn type_named(word: &str) -> Option<ValueType> {
    [ValueType::Float, ValueType::Color, ValueType::Point, ValueType::Vector, ValueType::Normal]
        .into_iter()
        .find(|t| t.name() == word)
}

fn rgba(which: &str) -> Vec<(Channel, String)> {
    let all = [(0, "R"), (1, "G"), (2, "B"), (3, "A")];
    let pick: &[usize] = match which {
        "rgb" => &[0, 1, 2],
        "a" => &[3],
        _ => &[0, 1, 2, 3],
    };
    pick.iter().map(|&i| (Channel::Rgba(all[i].0), all[i].1.to_string())).collect()
}

/// The type of the first output parameter called `name` among the frame's
/// surface, displacement and atmosphere shaders.
fn shader_output_type(frame: &Frame, name: &str) -> Option<ValueType> {
    frame.primitives.iter().find_map(|p| {
        let a = &p.attributes;
        [&a.surface, &a.displacement, &a.atmosphere].into_iter().flatten().find_map(|s| {
            let (_, info) = s.program.param(name)?;
            (info.output && info.ty.base != ValueType::String && info.ty.array.is_none())
                .then_some(info.ty.base)
        })
    })
}

fn at(d: Diagnostic, display: &Display) -> Diagnostic {
    match display.source {
        Some(span) => d.at(span),
        None => d,
    }
}

/// The exposure and quantization of one display (see the module notes).
fn display_imaging(
    d: &Display,
    colour: Imaging,
    is_colour: bool,
    has_depth: bool,
    reporter: &dyn Reporter,
) -> Imaging {
    let float = Quantize { one: 0.0, min: 0.0, max: 0.0, dither: 0.0 };
    let mut im =
        if is_colour { colour } else { Imaging { gain: 1.0, gamma: 1.0, zero: 0.0, quantize: float } };
    if let Some((gain, gamma)) = d.exposure {
        if gain.is_finite() && gamma > 0.0 && gamma.is_finite() {
            (im.gain, im.gamma) = (gain, gamma);
        } else {
            reporter.report(at(
                Diagnostic::warning(format!("the display exposure {gain} {gamma} is invalid; it is ignored")),
                d,
            ));
        }
    }
    if let Some([zero, one, min, max]) = d.quantize {
        if [zero, one, min, max].iter().all(|v| v.is_finite()) && min <= max && one >= zero {
            let dither = if one == 0.0 { 0.0 } else { im.quantize.dither };
            im.zero = zero;
            im.quantize = Quantize { one, min, max, dither };
        } else {
            let msg = format!("the display quantize {zero} {one} {min} {max} is invalid; it is ignored");
            reporter.report(at(Diagnostic::warning(msg), d));
        }
    }
    if let Some(dither) = d.dither {
        if dither >= 0.0 && dither.is_finite() {
            im.quantize.dither = dither;
        }
    }
    if has_depth {
        im.zero = 0.0;
        im.quantize = float;
    }
    im
}
