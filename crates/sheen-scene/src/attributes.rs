//! Attributes (rib.md §7): lights, shading and geometry settings, `Basis`,
//! `TrimCurve` and the named attributes of `Attribute`, recorded in the
//! attribute state the following primitives share.

use crate::frame::*;
use crate::options::set_user;
use crate::scene::Scene;
use crate::shaders::user_value;
use sheen_diag::Reporter;
use sheen_math::Color;
use sheen_rib::{BasisArg, Handle, Loc, ParamList, TrimCurveArgs};
use sheen_rsl::ast::ShaderKind;
use sheen_rsl::ParamValue;
use std::sync::Arc;

impl Scene<'_> {
    pub(crate) fn set_attribute(&mut self, name: &str, params: &ParamList) {
        for p in params {
            let one_string = p.values.string(0).filter(|_| p.values.len() == 1);
            let one_number = p.values.float(0).filter(|_| p.values.len() == 1);
            let problem = match (name, p.name.as_str()) {
                ("identifier", "name") => match one_string {
                    Some(s) => {
                        self.attrs().identifier = Some(s.to_string());
                        None
                    }
                    None => Some("one string"),
                },
                // `"bound" "displacement"` is the PRMan 3 spelling (the
                // RenderMan Companion's): the same radius, in the space
                // `"displacementbound"` has (object by default).
                ("displacementbound", "sphere") | ("bound", "displacement") => match one_number {
                    // A bound is a distance. Scenes of the old spelling
                    // give negative ones, which the peers take without a
                    // word: Sheen takes the size and says so.
                    Some(r) if r < 0.0 && r.is_finite() && name == "bound" => {
                        self.warn(
                            format!("a displacement bound is a distance; read as {}", -r),
                            p.value_span,
                        );
                        let a = self.attrs();
                        let space =
                            a.displacement_bound.take().map_or_else(|| "object".to_string(), |(_, s)| s);
                        a.displacement_bound = Some((-r, space));
                        None
                    }
                    Some(r) if r >= 0.0 => {
                        let a = self.attrs();
                        let space =
                            a.displacement_bound.take().map_or_else(|| "object".to_string(), |(_, s)| s);
                        a.displacement_bound = Some((r, space));
                        None
                    }
                    _ => Some("one number, not negative"),
                },
                ("displacementbound", "coordinatesystem") => match one_string {
                    Some(s) => {
                        let a = self.attrs();
                        let r = a.displacement_bound.as_ref().map_or(0.0, |(r, _)| *r);
                        a.displacement_bound = Some((r, s.to_string()));
                        None
                    }
                    None => Some("one string"),
                },
                ("trimcurve", "sense") => match one_string {
                    Some(sense @ ("inside" | "outside")) => {
                        let a = self.attrs();
                        let mut trim = a.trim_curves.as_deref().cloned().unwrap_or_default();
                        trim.sense_outside = sense == "outside";
                        a.trim_curves = Some(Arc::new(trim));
                        None
                    }
                    _ => Some("\"inside\" or \"outside\""),
                },
                _ => match user_value(p) {
                    Ok(value) => {
                        set_user(&mut self.attrs().user, format!("{name}:{}", p.name), value);
                        None
                    }
                    Err(message) => {
                        self.error(message, p.value_span);
                        None
                    }
                },
            };
            if let Some(needs) = problem {
                self.error(format!("`{name}` `{}` needs {needs}", p.name), p.value_span);
            }
        }
    }

    /// `Color`/`Opacity` values: one number per colour component.
    pub(crate) fn color_value(&self, request: &str, c: &[f32], at: Loc) -> Option<Color> {
        match c {
            [r, g, b] => Some(Color::new(*r, *g, *b)),
            _ => {
                self.error(
                    format!("`{request}` needs 3 numbers, one per colour component, not {}", c.len()),
                    at.arg(0),
                );
                None
            }
        }
    }

    /// `Bound` and `Detail` boxes: each minimum at most its maximum.
    pub(crate) fn box_value(&self, request: &str, b: [f32; 6], at: Loc) -> bool {
        let ok = b[0] <= b[1] && b[2] <= b[3] && b[4] <= b[5];
        if !ok {
            self.error(
                format!("`{request}` needs xmin xmax ymin ymax zmin zmax, each minimum at most its maximum"),
                at.arg(0),
            );
        }
        ok
    }

    /// `Attribute "light" "shadows"`, when given: "on" (or a non-zero
    /// number) or not.
    pub(crate) fn shadows_attribute(&mut self) -> Option<bool> {
        match self.attrs().user("light:shadows") {
            Some(ParamValue::Strings(v)) => Some(v.first().is_some_and(|s| s == "on")),
            Some(ParamValue::Floats(v)) => Some(v.first().is_some_and(|&f| f != 0.0)),
            None => None,
        }
    }

    /// `LightSource` and `AreaLightSource`: the light is made and turned
    /// on. Its index in the frame's (or the outer) lights, unless its
    /// shader could not be had.
    pub(crate) fn add_light(
        &mut self,
        request: &str,
        name: &str,
        handle: Handle,
        params: &ParamList,
        at: Loc,
    ) -> Option<u32> {
        let handle = handle.to_string();
        let Some(shader) = self.shader(request, ShaderKind::Light, name, params, at) else {
            self.failed_handles.insert(handle);
            return None;
        };
        Some(self.make_light(handle, shader, true))
    }

    /// Adds a light to the frame's (or, outside a world, the options')
    /// lights under `handle`, on in the current attributes when `on`, and
    /// returns its index.
    pub(crate) fn make_light(&mut self, handle: String, shader: Arc<ShaderInstance>, on: bool) -> u32 {
        self.failed_handles.remove(&handle);
        let shadows = self.shadows_attribute().unwrap_or(false);
        let light = LightInstance { handle: handle.clone(), shader, shadows, area_samples: None };
        let index = match &mut self.world {
            Some(w) => {
                w.frame.lights.push(light);
                let index = w.frame.lights.len() as u32 - 1;
                w.handles.insert(handle, index);
                index
            }
            None => {
                self.outer_lights.push(light);
                let index = self.outer_lights.len() as u32 - 1;
                self.outer_handles.insert(handle, index);
                index
            }
        };
        if on {
            self.set_light(index, true);
        }
        index
    }

    pub(crate) fn switch_light(&mut self, handle: Handle, on: bool, at: Loc) {
        let handle = handle.to_string();
        let world = self.world.as_ref().and_then(|w| w.handles.get(&handle));
        match world.or_else(|| self.outer_handles.get(&handle)).copied() {
            Some(index) => self.set_light(index, on),
            None if self.failed_handles.contains(&handle) => {}
            None => self.unknown_handle("light", &handle, at.arg(0)),
        }
    }

    pub(crate) fn set_light(&mut self, index: u32, on: bool) {
        let lights = &mut self.attrs().lights;
        match (lights.binary_search(&index), on) {
            (Err(i), true) => lights.insert(i, index),
            (Ok(i), false) => {
                lights.remove(i);
            }
            _ => {}
        }
    }

    pub(crate) fn set_shading_interpolation(&mut self, kind: &str, at: Loc) {
        let interpolation = match kind {
            "constant" => ShadingInterpolation::Constant,
            "smooth" => ShadingInterpolation::Smooth,
            other => {
                self.warn(
                    format!("unknown shading interpolation `{other}`; expected \"constant\" or \"smooth\""),
                    at.arg(0),
                );
                return;
            }
        };
        self.attrs().shading_interpolation = interpolation;
    }

    pub(crate) fn set_detail_range(&mut self, r: [f32; 4], at: Loc) {
        if r[0] <= r[1] && r[1] <= r[2] && r[2] <= r[3] {
            self.attrs().detail_range = r;
        } else {
            self.error(
                "`DetailRange` needs minvisible ≤ lowertransition ≤ uppertransition ≤ maxvisible",
                at.arg(0),
            );
        }
    }

    pub(crate) fn set_geometric_approximation(&mut self, kind: &str, value: f32, at: Loc) {
        if value < 0.0 {
            self.error(
                format!("`GeometricApproximation` value must not be negative, not {value}"),
                at.arg(1),
            );
            return;
        }
        let a = self.attrs();
        match kind {
            "flatness" => a.flatness = value,
            "motionfactor" => a.motion_factor = value,
            // Shading-rate hints Sheen has no use for yet, kept for attribute().
            "focusfactor" => set_user(&mut a.user, format!("geometricapproximation:{kind}"), sheen_rsl::ParamValue::Floats(vec![value])),
            other => self.warn(
                format!("unknown geometric approximation `{other}`; expected \"flatness\", \"motionfactor\" or \"focusfactor\""),
                at.arg(0),
            ),
        }
    }

    pub(crate) fn set_orientation(&mut self, which: &str, at: Loc) {
        let lh = self.space_is_left_handed();
        self.state.reversed = match which {
            "outside" => false,
            "inside" => true,
            "lh" => !lh,
            "rh" => lh,
            other => {
                self.error(
                    format!(
                        "unknown orientation `{other}`; expected \"outside\", \"inside\", \"lh\" or \"rh\""
                    ),
                    at.arg(0),
                );
                return;
            }
        };
    }

    /// A direction whose basis or step is wrong keeps its current basis.
    pub(crate) fn set_basis(&mut self, u: BasisArg, ustep: i32, v: BasisArg, vstep: i32, at: Loc) {
        let (mut bu, mut bv) = self.state.attributes.basis;
        for (basis, arg, step, (arg_at, step_at)) in
            [(&mut bu, u, ustep, (at.arg(0), at.arg(1))), (&mut bv, v, vstep, (at.arg(2), at.arg(3)))]
        {
            let matrix = match arg {
                BasisArg::Matrix(m) => *m,
                BasisArg::Name(name) => match CubicBasis::named(name) {
                    Some(b) => b.matrix,
                    None => {
                        let mut d = sheen_diag::Diagnostic::error(format!(
                            "unknown basis `{name}`; expected \"bezier\", \"b-spline\", \"catmull-rom\", \"hermite\", \"power\" or 16 numbers"
                        ))
                        .at(arg_at);
                        let names = ["bezier", "b-spline", "catmull-rom", "hermite", "power"];
                        if let Some(s) = sheen_rib::closest_name(name, names) {
                            d = d.with_note(format!("did you mean `{s}`?"));
                        }
                        self.reporter.report(d);
                        continue;
                    }
                },
            };
            if step < 1 {
                self.error(format!("a basis step must be a positive integer, not {step}"), step_at);
                continue;
            }
            *basis = CubicBasis { matrix, step: step as u32 };
        }
        self.attrs().basis = (bu, bv);
    }

    /// Checks the loops' counts against each other (rib.md §8.6); a
    /// `TrimCurve` with no loops clears the trim set.
    pub(crate) fn set_trim_curve(&mut self, t: &TrimCurveArgs, at: Loc) {
        let sense_outside = self.state.attributes.trim_curves.as_ref().is_some_and(|c| c.sense_outside);
        match trim_curves(t) {
            Ok(mut curves) => {
                curves.sense_outside = sense_outside;
                self.attrs().trim_curves = Some(Arc::new(curves));
            }
            Err((arg, message)) => self.error(message, at.arg(arg)),
        }
    }
}

/// The trim curves of `TrimCurve`, or the positional argument that is
/// wrong and why.
fn trim_curves(t: &TrimCurveArgs) -> Result<TrimCurves, (usize, String)> {
    let counts = |arg: usize, name: &str, v: &[i32], least: i32| -> Result<Vec<u32>, (usize, String)> {
        match v.iter().find(|&&n| n < least) {
            Some(n) => {
                Err((arg, format!("`{name}` of this `TrimCurve` holds {n}; each must be at least {least}")))
            }
            None => Ok(v.iter().map(|&n| n as u32).collect()),
        }
    };
    let ncurves = counts(0, "ncurves", t.ncurves, 1)?;
    let total: u64 = ncurves.iter().map(|&n| n as u64).sum();
    let lengths =
        [(1, "order", t.order.len()), (3, "min", t.min.len()), (4, "max", t.max.len()), (5, "n", t.n.len())];
    for (arg, name, len) in lengths {
        if len as u64 != total {
            return Err((
                arg,
                format!("`{name}` of this `TrimCurve` has {len} values, but the loops hold {total} curves"),
            ));
        }
    }
    let order = counts(1, "order", t.order, 1)?;
    let n = counts(5, "n", t.n, 1)?;
    if let Some(j) = (0..n.len()).find(|&j| n[j] < order[j]) {
        return Err((
            5,
            format!(
                "curve {j} of this `TrimCurve` has {} control points, fewer than its order {}",
                n[j], order[j]
            ),
        ));
    }
    let knots: u64 = n.iter().zip(&order).map(|(&n, &o)| (n + o) as u64).sum();
    if t.knot.len() as u64 != knots {
        return Err((
            2,
            format!(
                "`knot` of this `TrimCurve` has {} values; its curves need n + order each, {knots} in all",
                t.knot.len()
            ),
        ));
    }
    let points: u64 = n.iter().map(|&n| n as u64).sum();
    for (arg, name, len) in [(6, "u", t.u.len()), (7, "v", t.v.len()), (8, "w", t.w.len())] {
        if len as u64 != points {
            return Err((arg, format!("`{name}` of this `TrimCurve` has {len} values, but its curves have {points} control points")));
        }
    }
    let mut start = 0;
    for (j, (&n, &o)) in n.iter().zip(&order).enumerate() {
        let k = &t.knot[start..start + (n + o) as usize];
        if k.windows(2).any(|w| w[1] < w[0]) {
            return Err((2, format!("the knots of curve {j} of this `TrimCurve` decrease")));
        }
        start += k.len();
    }
    Ok(TrimCurves {
        ncurves,
        order,
        knot: t.knot.to_vec(),
        min: t.min.to_vec(),
        max: t.max.to_vec(),
        n,
        u: t.u.to_vec(),
        v: t.v.to_vec(),
        w: t.w.to_vec(),
        sense_outside: false,
    })
}
