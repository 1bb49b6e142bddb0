//! `ShaderLayer` and `ConnectShaderLayers` (Aqsis's layered shaders,
//! rsl2.md §6, docs/shader-layers.md): the first `ShaderLayer` of a kind
//! after anything else set that kind's shader starts a group of layers
//! that becomes the current shader; later ones append to it. Each request
//! links the group again (`sheen_rsl::link_layers`) into one ordinary
//! shader instance, so a primitive keeps the layers and connections made
//! before it and nothing after the scene knows layers exist.
//!
//! A layered light is a light source like one `LightSource` makes, whose
//! handle is its first layer's name. Each layer or connection added to it
//! makes the linked light anew and puts it in the old one's place in the
//! current attributes (and under the handle), so a primitive is lit by the
//! layers declared before it.

use crate::frame::ShaderInstance;
use crate::scene::Scene;
use sheen_diag::{Diagnostic, Reporter, Span};
use sheen_rib::{closest_name, Arg, GenericRequest, Loc, ParamList};
use sheen_rsl::ast::ShaderKind;
use sheen_rsl::ir::GlobalVar;
use sheen_rsl::{connection_mismatch, link_layers, Connection, LayerVarInfo, Mismatch, ParamOverride};
use std::sync::Arc;

/// The layers of the current layered surface, displacement or light shader.
#[derive(Clone, Debug)]
pub(crate) struct LayerGroup {
    layers: Vec<Layer>,
    /// The first layer's name, the handle of a layered light.
    first_name: String,
    /// For a layered light, its place in the frame's lights, once made.
    light: Option<u32>,
    /// Names of layers whose shader could not be had (already reported):
    /// connections naming them are left out without a word.
    failed: Vec<String>,
    connections: Vec<Connection>,
}

#[derive(Clone, Debug)]
struct Layer {
    name: String,
    instance: Arc<ShaderInstance>,
    /// The layer's name in its `ShaderLayer` request.
    span: Span,
}

/// The kinds of shader that can be layered, by the name RIB gives them.
fn layer_kind(name: &str) -> Option<ShaderKind> {
    match name.to_ascii_lowercase().as_str() {
        "surface" => Some(ShaderKind::Surface),
        "displacement" => Some(ShaderKind::Displacement),
        "light" => Some(ShaderKind::Light),
        _ => None,
    }
}

fn string_arg<'r>(r: &'r GenericRequest, i: usize) -> &'r str {
    match r.args.get(i) {
        Some(Arg::Str(s)) => s,
        _ => "",
    }
}

impl Scene<'_> {
    /// `ShaderLayer` and `ConnectShaderLayers`, which the RIB reader hands
    /// on as generic requests (an Aqsis extension); false for any other.
    pub(crate) fn layer_request(&mut self, r: &GenericRequest) -> bool {
        match r.name {
            "ShaderLayer" => {
                if self.attribute_sample("ShaderLayer", r.loc) {
                    let (ty, shader, layer) = (string_arg(r, 0), string_arg(r, 1), string_arg(r, 2));
                    self.shader_layer(ty, shader, layer, r.params, r.loc);
                }
                true
            }
            "ConnectShaderLayers" => {
                if self.attribute_sample("ConnectShaderLayers", r.loc) {
                    let names: [&str; 5] = std::array::from_fn(|i| string_arg(r, i));
                    self.connect_shader_layers(names, r.loc);
                }
                true
            }
            _ => false,
        }
    }

    /// The kind a layer request names, or `None` (reported).
    fn requested_kind(&mut self, request: &str, name: &str, at: Loc) -> Option<ShaderKind> {
        if let Some(kind) = layer_kind(name) {
            return Some(kind);
        }
        let lower = name.to_ascii_lowercase();
        if matches!(lower.as_str(), "imager" | "atmosphere" | "interior" | "exterior") {
            self.warn_once(
                format!("layers of {lower}"),
                format!(
                    "Sheen layers surface, displacement and light shaders, not {lower} shaders; ignoring this `{request}`"
                ),
                at.arg(0),
                format!("later {lower} layers are ignored without a warning"),
            );
            return None;
        }
        let mut d = Diagnostic::error(format!(
            "`{request}` layers \"surface\", \"displacement\" or \"light\" shaders, not \"{name}\"; ignoring it"
        ))
        .at(at.arg(0));
        if let Some(s) = closest_name(name, ["surface", "displacement", "light"]) {
            d = d.with_note(format!("did you mean \"{s}\"?"));
        }
        self.reporter.report(d);
        None
    }

    fn layer_group(&mut self, kind: ShaderKind) -> &mut Option<Arc<LayerGroup>> {
        match kind {
            ShaderKind::Displacement => &mut self.state.displacement_layers,
            ShaderKind::Light => &mut self.state.light_layers,
            _ => &mut self.state.surface_layers,
        }
    }

    /// `ShaderLayer type shader layername params`.
    fn shader_layer(&mut self, ty: &str, shader: &str, name: &str, params: &ParamList, at: Loc) {
        let Some(kind) = self.requested_kind("ShaderLayer", ty, at) else { return };
        let mut group = self.layer_group(kind).as_deref().cloned().unwrap_or(LayerGroup {
            layers: Vec::new(),
            first_name: name.to_string(),
            light: None,
            failed: Vec::new(),
            connections: Vec::new(),
        });
        if let Some(first) = group.layers.iter().find(|l| l.name == name) {
            self.reporter.report(
                Diagnostic::error(format!(
                    "there is already a {} layer called `{name}` here; ignoring this one",
                    kind.name()
                ))
                .at(at.arg(2))
                .with_secondary(first.span, "declared here"),
            );
            return;
        }
        match self.shader("ShaderLayer", kind, shader, params, at) {
            Some(instance) => {
                if let Some(first) = group.layers.first() {
                    if first.instance.shader_to_world != instance.shader_to_world {
                        self.reporter.report(
                            Diagnostic::warning(format!(
                                "layer `{name}` is declared in another coordinate system than layer `{}`; all the layers of a shader share the first one's \"shader\" space",
                                first.name
                            ))
                            .at(at.arg(2))
                            .with_secondary(first.span, "the first layer"),
                        );
                    }
                }
                group.layers.push(Layer { name: name.to_string(), instance, span: at.arg(2) });
            }
            None => group.failed.push(name.to_string()),
        }
        self.install_layers(kind, group);
    }

    /// `ConnectShaderLayers type layer1 variable1 layer2 variable2`.
    fn connect_shader_layers(&mut self, [ty, from_layer, from_var, to_layer, to_var]: [&str; 5], at: Loc) {
        let Some(kind) = self.requested_kind("ConnectShaderLayers", ty, at) else { return };
        let Some(mut group) = self.layer_group(kind).as_deref().cloned() else {
            self.error(
                format!(
                    "there are no {0} layers here to connect: `ShaderLayer \"{0}\" …` declares them first; ignoring this connection",
                    kind.name()
                ),
                at.request,
            );
            return;
        };
        let Some(from) = self.find_layer(&group, kind, from_layer, at.arg(1)) else { return };
        let Some(to) = self.find_layer(&group, kind, to_layer, at.arg(3)) else { return };
        let Some(source) = self.layer_var(&group, from, from_var, at.arg(2)) else { return };
        let Some(target) = self.layer_var(&group, to, to_var, at.arg(4)) else { return };
        let (a, b) = (&group.layers[from], &group.layers[to]);
        match connection_mismatch(&source, &target) {
            Some(Mismatch::Type) => {
                self.reporter.report(
                    Diagnostic::error(format!(
                        "`{from_var}` of layer `{}` is a {}, but `{to_var}` of layer `{}` is a {}: a connection needs the same type (or a float into a triple); ignoring it",
                        a.name, describe(&source), b.name, describe(&target)
                    ))
                    .at(at.arg(4))
                    .with_secondary(at.arg(2), describe(&source)),
                );
                return;
            }
            Some(Mismatch::Storage) => {
                let mut d = Diagnostic::error(format!(
                    "`{from_var}` of layer `{}` is varying, but `{to_var}` of layer `{}` is uniform and holds one value for the whole grid; ignoring this connection",
                    a.name, b.name
                ))
                .at(at.arg(4));
                if matches!(target.var, sheen_rsl::LayerVar::Param(_)) {
                    d = d.with_note(format!(
                        "declare `{to_var}` varying in shader `{}` to take a value per point",
                        b.instance.program.name
                    ));
                }
                self.reporter.report(d);
                return;
            }
            None => {}
        }
        if from >= to {
            let message = match cycle_path(&group, to, from) {
                _ if from == to => format!(
                    "layer `{}` cannot feed itself: its `{from_var}` is known only once it has run; ignoring this connection",
                    a.name
                ),
                Some(path) => format!(
                    "this connection closes a cycle of layers ({} → {}): layers run in the order they are declared, so `{}` has run before `{}` and cannot take its output; ignoring it",
                    path.iter().map(|&k| format!("`{}`", group.layers[k].name)).collect::<Vec<_>>().join(" → "),
                    format_args!("`{}`", b.name),
                    b.name,
                    a.name
                ),
                None => format!(
                    "layer `{}` runs before layer `{}` (layers run in the order they are declared), so it cannot take its output; ignoring this connection",
                    b.name, a.name
                ),
            };
            self.reporter
                .report(Diagnostic::error(message).at(at.arg(3)).with_secondary(b.span, "declared here"));
            return;
        }
        group.connections.push(Connection {
            from_layer: from,
            from: source.var,
            to_layer: to,
            to: target.var,
            span: at.request,
        });
        self.install_layers(kind, group);
    }

    /// The position of layer `name` in `group`; `None` when it is not there
    /// (reported, unless its shader failed and was reported already).
    fn find_layer(&self, group: &LayerGroup, kind: ShaderKind, name: &str, at: Span) -> Option<usize> {
        if let Some(k) = group.layers.iter().position(|l| l.name == name) {
            return Some(k);
        }
        if group.failed.iter().any(|f| f == name) {
            return None;
        }
        let mut d = Diagnostic::error(format!(
            "there is no {} layer called `{name}` here; ignoring this connection",
            kind.name()
        ))
        .at(at);
        match closest_name(name, group.layers.iter().map(|l| l.name.as_str())) {
            Some(s) => d = d.with_note(format!("did you mean `{s}`?")),
            None if !group.layers.is_empty() => {
                let names: Vec<String> = group.layers.iter().map(|l| format!("`{}`", l.name)).collect();
                d = d.with_note(format!("the layers here are {}", names.join(", ")));
            }
            None => {}
        }
        self.reporter.report(d);
        None
    }

    /// What `name` is on layer `k`: a parameter or a global; `None` when
    /// it is neither (reported).
    fn layer_var(&self, group: &LayerGroup, k: usize, name: &str, at: Span) -> Option<LayerVarInfo> {
        let program = &group.layers[k].instance.program;
        if let Some(v) = program.layer_var(name) {
            return Some(v);
        }
        let mut d = Diagnostic::error(format!(
            "layer `{}` (shader `{}`) has no parameter `{name}`, and no global variable has that name; ignoring this connection",
            group.layers[k].name, program.name
        ))
        .at(at);
        let candidates =
            program.params.iter().map(|p| p.name.as_str()).chain(GlobalVar::ALL.iter().map(|g| g.name()));
        if let Some(s) = closest_name(name, candidates) {
            d = d.with_note(format!("did you mean `{s}`?"));
        }
        self.reporter.report(d);
        None
    }

    /// Links `group` and makes it the current shader of its kind (for
    /// lights: the light in its place, on where that one was on).
    fn install_layers(&mut self, kind: ShaderKind, mut group: LayerGroup) {
        let linked = link(&group);
        match kind {
            ShaderKind::Displacement => self.attrs().displacement = linked,
            ShaderKind::Light => {
                let was_on = group.light.is_none_or(|old| self.attrs().lights.contains(&old));
                if let Some(old) = group.light {
                    self.set_light(old, false);
                }
                group.light = match linked {
                    Some(shader) => Some(self.make_light(group.first_name.clone(), shader, was_on)),
                    None => {
                        self.failed_handles.insert(group.first_name.clone());
                        None
                    }
                };
            }
            _ => self.attrs().surface = linked,
        }
        *self.layer_group(kind) = Some(Arc::new(group));
    }
}

/// The group as one shader instance (`None` when no layer's shader could
/// be had: the default, as for a `Surface` that failed).
fn link(group: &LayerGroup) -> Option<Arc<ShaderInstance>> {
    let first = group.layers.first()?;
    let programs: Vec<_> = group.layers.iter().map(|l| (&*l.instance.program, l.span)).collect();
    let name = group.layers.iter().map(|l| l.instance.program.name.as_str()).collect::<Vec<_>>().join("+");
    let program = link_layers(&name, &programs, &group.connections);
    let mut overrides = Vec::new();
    let mut base = 0;
    for l in &group.layers {
        let o = l.instance.overrides.iter();
        overrides.extend(o.map(|o| ParamOverride { index: o.index + base, value: o.value.clone() }));
        base += l.instance.program.params.len();
    }
    Some(Arc::new(ShaderInstance {
        program: Arc::new(program),
        overrides,
        shader_to_world: first.instance.shader_to_world,
        source: first.instance.source,
    }))
}

/// "uniform float", "varying color[2]" …
fn describe(v: &LayerVarInfo) -> String {
    format!("{} {}", if v.varying { "varying" } else { "uniform" }, v.ty)
}

/// The layers on a path of connections from layer `start` to layer `end`
/// (both included), if there is one.
fn cycle_path(group: &LayerGroup, start: usize, end: usize) -> Option<Vec<usize>> {
    let mut seen = vec![false; group.layers.len()];
    path_from(group, start, end, &mut seen)
}

/// A depth-first walk that visits each layer once (connections run
/// forward only, so it ends).
fn path_from(group: &LayerGroup, at: usize, end: usize, seen: &mut [bool]) -> Option<Vec<usize>> {
    if at == end {
        return Some(vec![end]);
    }
    if std::mem::replace(seen.get_mut(at)?, true) {
        return None;
    }
    for c in group.connections.iter().filter(|c| c.from_layer == at) {
        if let Some(mut rest) = path_from(group, c.to_layer, end, seen) {
            rest.insert(0, at);
            return Some(rest);
        }
    }
    None
}
