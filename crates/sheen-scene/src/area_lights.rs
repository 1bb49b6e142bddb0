//! `AreaLightSource` (RI 3.2 §5.2, raytrace.md §5): a light made, turned on
//! and made the current area light of its attribute block, so that every
//! primitive after it in the block is its geometry (and is rendered too, as
//! RenderMan renders it). The light's samples per shading point come from
//! `"samples"` (or `"nsamples"`) in its parameter list, else
//! `Attribute "light" "nsamples"` (BMRT; `"samples"` too), else 16, and are
//! kept within 1 ..= 256 with a warning. An area light that gets no
//! geometry is a warning naming it; it then lights as a point light at the
//! origin of its shader space, as in renderers without area lights.

use crate::scene::Scene;
use sheen_diag::Span;
use sheen_rib::{Handle, Loc, ParamList};
use sheen_rsl::ParamValue;
use std::sync::Arc;

/// Samples a point when nothing says (as in `sheen-shade`).
const DEFAULT_SAMPLES: u32 = 16;
/// The most samples a point (as in `sheen-shade`: memory and time grow
/// with it).
const MAX_SAMPLES: u32 = 256;

/// An area light of the world block whose geometry is being collected.
#[derive(Clone, Debug)]
pub(crate) struct PendingAreaLight {
    /// Its index in the frame's lights.
    pub index: u32,
    /// The `AreaLightSource` request, for the warning.
    pub source: Span,
    /// The shader's name and the handle, as written.
    pub name: String,
    pub handle: String,
    /// `Attribute "light" "shadows"` when it was declared, if given.
    pub shadows: Option<bool>,
    /// A primitive was declared with it current.
    pub has_geometry: bool,
    /// Its attribute block has ended (it was checked).
    pub closed: bool,
}

impl Scene<'_> {
    /// Carries out `AreaLightSource name handle params`.
    pub(crate) fn add_area_light(&mut self, name: &str, handle: Handle, params: &ParamList, at: Loc) {
        // "samples" is the light's, not necessarily its shader's: taken
        // out of the list unless the shader declares it too.
        let asked = params
            .iter()
            .find(|p| matches!(p.name.as_str(), "samples" | "nsamples"))
            .map(|p| (p.name.clone(), p.values.float(0), p.value_span));
        let passed: ParamList = match &asked {
            Some((key, ..)) => {
                ParamList { list: params.iter().filter(|p| p.name != *key).cloned().collect() }
            }
            None => params.clone(),
        };
        let shadows = self.shadows_attribute();
        let Some(index) = self.add_light("AreaLightSource", name, handle, &passed, at) else { return };
        let attribute = {
            let a = &self.state.attributes;
            a.user("light:nsamples").or(a.user("light:samples")).cloned()
        };
        let samples = match (&asked, attribute) {
            (Some((key, value, span)), _) => self.sample_count(*value, &format!("`\"{key}\"`"), *span),
            (None, Some(ParamValue::Floats(v))) => {
                self.sample_count(v.first().copied(), "`Attribute \"light\" \"nsamples\"`", at.request)
            }
            (None, _) => DEFAULT_SAMPLES,
        };
        // A shader that declares "samples" gets the value as well.
        if let Some((key, ..)) = &asked {
            let program = self.light_mut(index).map(|l| l.shader.program.clone());
            let own = params.iter().find(|p| p.name == *key).cloned();
            if let (Some(program), Some(p)) = (program.filter(|pr| pr.param(key).is_some()), own) {
                let extra = crate::shaders::bind(&program, &ParamList { list: vec![p] }, &self.reporter);
                if let Some(light) = self.light_mut(index) {
                    let mut shader = (*light.shader).clone();
                    shader.overrides.extend(extra);
                    light.shader = Arc::new(shader);
                }
            }
        }
        let Some(light) = self.light_mut(index) else { return };
        light.area_samples = Some(samples);
        light.shadows = shadows.unwrap_or(true);
        let handle = light.handle.clone();
        let pending = PendingAreaLight {
            index,
            source: at.request,
            name: name.to_string(),
            handle,
            shadows,
            has_geometry: false,
            closed: false,
        };
        if self.world.is_some() {
            // The area light current before in this block is done.
            if let Some(previous) = self.state.attributes.area_light {
                self.close_area_light(previous);
            }
            if let Some(w) = &mut self.world {
                w.area_lights.push(pending);
            }
            self.attrs().area_light = Some(index);
        } else {
            // Outside the world block no geometry can follow.
            self.no_geometry(&pending);
            if let Some(l) = self.outer_lights.get_mut(index as usize) {
                l.area_samples = None;
                l.shadows = shadows.unwrap_or(false);
            }
        }
    }

    /// The frame's light `index` (in a world block).
    fn light_mut(&mut self, index: u32) -> Option<&mut crate::frame::LightInstance> {
        match &mut self.world {
            Some(w) => w.frame.lights.get_mut(index as usize),
            None => self.outer_lights.get_mut(index as usize),
        }
    }

    /// A sample count as asked (`what` names where), made sane.
    fn sample_count(&self, asked: Option<f32>, what: &str, span: Span) -> u32 {
        let shown = |v: f32| if v.abs() >= 1e6 { format!("{v:e}") } else { format!("{v}") };
        match asked {
            Some(v) if v.is_finite() && (1.0..=MAX_SAMPLES as f32).contains(&v.floor()) => v.floor() as u32,
            Some(v) if v.is_finite() && v > MAX_SAMPLES as f32 => {
                self.warn(
                    format!("{what} asks for {} samples a point; an area light takes at most {MAX_SAMPLES}, so {MAX_SAMPLES} are used", shown(v)),
                    span,
                );
                MAX_SAMPLES
            }
            Some(v) => {
                self.warn(
                    format!(
                        "{what} asks for {v} samples a point; an area light takes at least 1, so 1 is used"
                    ),
                    span,
                );
                1
            }
            None => {
                self.warn(
                    format!("{what} is not a number; {DEFAULT_SAMPLES} samples a point are used"),
                    span,
                );
                DEFAULT_SAMPLES
            }
        }
    }

    /// A primitive is being added: it is the geometry of the current area
    /// light, if there is one.
    pub(crate) fn note_area_geometry(&mut self) {
        let Some(index) = self.state.attributes.area_light else { return };
        if let Some(w) = &mut self.world {
            if let Some(p) = w.area_lights.iter_mut().rev().find(|p| p.index == index) {
                p.has_geometry = true;
            }
        }
    }

    /// The attribute state is about to become `next`: an area light
    /// current now but not then has had all its geometry.
    pub(crate) fn leave_area_light(&mut self, next: Option<u32>) {
        if let Some(index) = self.state.attributes.area_light.filter(|&i| Some(i) != next) {
            self.close_area_light(index);
        }
    }

    fn close_area_light(&mut self, index: u32) {
        let Some(w) = &mut self.world else { return };
        let Some(p) = w.area_lights.iter_mut().rev().find(|p| p.index == index && !p.closed) else { return };
        p.closed = true;
        if p.has_geometry {
            return;
        }
        let p = p.clone();
        self.no_geometry(&p);
        if let Some(light) = self.world.as_mut().and_then(|w| w.frame.lights.get_mut(index as usize)) {
            light.area_samples = None;
            light.shadows = p.shadows.unwrap_or(false);
        }
    }

    fn no_geometry(&self, p: &PendingAreaLight) {
        self.warn(
            format!(
                "area light `{}` (handle {}) has no geometry after it in its attribute block; it lights as a point light at the origin of its shader space",
                p.name, p.handle
            ),
            p.source,
        );
    }
}
