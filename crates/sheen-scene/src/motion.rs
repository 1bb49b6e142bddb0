//! Motion blocks (rib.md §10): `MotionBegin [times]` … `MotionEnd` holds one
//! request per time, all the same request. Transforms become the CTM's time
//! keys (combined with the transforms before and after the block); a
//! primitive becomes one primitive with a shape per time; shading and
//! attribute requests take their first sample. A block that is wrong in any
//! way (reported once) takes its first sample and does not move.

use crate::frame::*;
use crate::scene::Scene;
use sheen_diag::{Diagnostic, Reporter, Span};
use sheen_math::Matrix;
use sheen_rib::Loc;

/// An open motion block.
pub(crate) struct Motion {
    times: Vec<f32>,
    begin: Span,
    /// The request every sample must be, once the first is seen.
    request: Option<&'static str>,
    /// Samples seen so far.
    count: usize,
    /// Transform samples, and whether they replace the CTM (`Transform`)
    /// rather than concatenate onto it.
    transforms: Vec<Matrix>,
    absolute: bool,
    /// Primitive samples; `None` for one that was wrong (reported).
    shapes: Vec<Option<Geometry>>,
    /// Where the first sample was requested.
    first: Span,
    /// Nothing is wrong with the block so far.
    ok: bool,
}

/// Where a request that may move stands.
pub(crate) enum Sample {
    /// Not in a motion block.
    Outside,
    /// One time sample of the open block.
    Inside,
    /// In a motion block where it does not belong (reported).
    Refused,
}

impl Scene<'_> {
    pub(crate) fn begin_motion(&mut self, times: &[f32], at: Loc) {
        if let Some(m) = &self.motion {
            self.reporter.report(
                Diagnostic::error("`MotionBegin` inside a motion block; ignoring it")
                    .at(at.request)
                    .with_secondary(m.begin, "the motion block begins here"),
            );
            return;
        }
        let mut ok = true;
        if times.is_empty() {
            self.error("`MotionBegin` needs at least one time", at.arg(0));
            ok = false;
        } else if let Some(w) = times.windows(2).find(|w| w[1] <= w[0]) {
            self.error(
                format!("the times of `MotionBegin` must increase, but {} follows {}", w[1], w[0]),
                at.arg(0),
            );
            ok = false;
        }
        self.motion = Some(Motion {
            times: times.to_vec(),
            begin: at.request,
            request: None,
            count: 0,
            transforms: Vec::new(),
            absolute: false,
            shapes: Vec::new(),
            first: at.request,
            ok,
        });
    }

    /// Takes `request` as the next sample of the open motion block, if any.
    fn sample(&mut self, request: &'static str, at: Loc) -> Sample {
        let Some(m) = &mut self.motion else { return Sample::Outside };
        match m.request {
            None => {
                m.request = Some(request);
                m.first = at.request;
            }
            Some(first) if first != request => {
                let d = Diagnostic::error(format!(
                    "`{request}` in a motion block of `{first}` requests: every sample must be the same request; ignoring it"
                ))
                .at(at.request)
                .with_secondary(m.first, "the first sample");
                m.ok = false;
                self.reporter.report(d);
                return Sample::Refused;
            }
            Some(_) => {}
        }
        m.count += 1;
        if m.count > m.times.len() && m.ok {
            let d = Diagnostic::error(format!(
                "this motion block has more samples than its {} times; ignoring this one",
                m.times.len()
            ))
            .at(at.request)
            .with_secondary(m.begin, "the times are given here");
            m.ok = false;
            self.reporter.report(d);
            return Sample::Refused;
        }
        if m.count > m.times.len() {
            return Sample::Refused;
        }
        Sample::Inside
    }

    pub(crate) fn transform_sample(&mut self, request: &'static str, at: Loc) -> Sample {
        self.sample(request, at)
    }

    pub(crate) fn add_transform_sample(&mut self, t: Matrix, absolute: bool) {
        if let Some(m) = &mut self.motion {
            m.transforms.push(t);
            m.absolute = absolute;
        }
    }

    /// Whether a shading or attribute request is carried out: outside a
    /// motion block always, inside only its first sample (the others are
    /// one warning per request name).
    pub(crate) fn attribute_sample(&mut self, request: &'static str, at: Loc) -> bool {
        match self.sample(request, at) {
            Sample::Outside => true,
            Sample::Refused => false,
            Sample::Inside => {
                if self.motion.as_ref().is_some_and(|m| m.count == 1) {
                    return true;
                }
                self.warn_once(
                    format!("moving {request}"),
                    format!("`{request}` cannot change during the shutter: only its first sample in a motion block is used"),
                    at.request,
                    format!("later `{request}` samples are ignored without a warning"),
                );
                false
            }
        }
    }

    /// Requests that may not be inside a motion block: reported and
    /// ignored there.
    pub(crate) fn refused_in_motion(&mut self, request: &str, at: Loc) -> bool {
        let Some(m) = &mut self.motion else { return false };
        m.ok = false;
        let begin = m.begin;
        self.reporter.report(
            Diagnostic::error(format!("`{request}` cannot be inside a motion block; ignoring it"))
                .at(at.request)
                .with_secondary(begin, "the motion block begins here"),
        );
        true
    }

    /// Claims the place of a primitive request: `None` if it cannot be
    /// made here (reported). The primitive then goes to
    /// [`Scene::add_primitive`], made or not.
    pub(crate) fn primitive_slot(&mut self, request: &'static str, at: Loc) -> Option<Sample> {
        if !self.world_for(request, at) {
            return None;
        }
        match self.sample(request, at) {
            Sample::Refused => None,
            s => Some(s),
        }
    }

    /// A primitive for the frame, or one sample of a deforming one.
    /// `None` is a primitive that was wrong (reported).
    pub(crate) fn add_primitive(&mut self, slot: Sample, geometry: Option<Geometry>, at: Loc) {
        match slot {
            Sample::Outside => {
                if let Some(g) = geometry {
                    self.push_primitive(g, Vec::new(), at.request);
                }
            }
            Sample::Inside => {
                if let Some(m) = &mut self.motion {
                    m.shapes.push(geometry);
                }
            }
            Sample::Refused => {}
        }
    }

    fn push_primitive(&mut self, geometry: Geometry, deformation_keys: Vec<(f32, Geometry)>, source: Span) {
        if self.world.is_none() {
            return;
        }
        self.note_area_geometry();
        let (solid, reversed) = self.solid_of_new_primitive(&geometry, source);
        let primitive = Primitive {
            geometry,
            attributes: self.state.attributes.clone(),
            object_to_world: self.state.ctm,
            flip_normals: self.state.reversed != reversed,
            source: Some(source),
            transform_keys: self.state.ctm_keys.clone(),
            deformation_keys,
            instance: self.instancing.as_mut().map(|i| {
                i.index += 1;
                InstanceOf { index: i.index - 1, ..*i }
            }),
            solid,
        };
        if let Some(w) = &mut self.world {
            w.frame.primitives.push(primitive);
        }
    }

    pub(crate) fn end_motion(&mut self, at: Loc) {
        let Some(mut m) = self.motion.take() else {
            self.error("`MotionEnd` without a matching `MotionBegin`; ignoring it", at.request);
            return;
        };
        if m.ok && m.count != m.times.len() {
            self.reporter.report(
                Diagnostic::error(format!(
                    "this motion block has {} for its {} times",
                    match m.count {
                        1 => "1 sample".to_string(),
                        n => format!("{n} samples"),
                    },
                    m.times.len()
                ))
                .at(at.request)
                .with_secondary(m.begin, "the times are given here"),
            );
            m.ok = false;
        }
        if m.shapes.iter().any(Option::is_none) {
            m.ok = false;
        }
        self.apply_transform_samples(&m);
        self.add_shape_samples(m, at);
    }

    /// `request` ends a block while a motion block is open inside it: the
    /// `MotionEnd` was forgotten. One error; the motion block is closed
    /// there (its first samples are used, as at the end of the stream) and
    /// the request then does its work, so the blocks around it close as
    /// written.
    pub(crate) fn close_motion_before(&mut self, request: &str, at: Loc) {
        let Some(m) = &mut self.motion else { return };
        m.ok = false;
        let begin = m.begin;
        self.reporter.report(
            Diagnostic::error(format!(
                "`{request}` inside a motion block: its `MotionEnd` is missing, so the motion block ends here"
            ))
            .at(at.request)
            .with_secondary(begin, "the motion block begins here"),
        );
        self.end_motion(Loc { request: at.request, args: &[] });
    }

    /// At the end of the stream: an open motion block is closed.
    pub(crate) fn finish_motion_at_end(&mut self) {
        if let Some(m) = &self.motion {
            let begin = m.begin;
            self.reporter
                .report(Diagnostic::error("this `MotionBegin` is never closed by a `MotionEnd`").at(begin));
            if let Some(m) = &mut self.motion {
                m.ok = false;
            }
            self.end_motion(Loc { request: begin, args: &[] });
        }
    }

    fn apply_transform_samples(&mut self, m: &Motion) {
        let Some(&first) = m.transforms.first() else { return };
        if !m.ok || m.times.len() < 2 {
            let at = Loc { request: m.first, args: &[] };
            let request = m.request.unwrap_or("MotionEnd");
            return if m.absolute {
                self.set_ctm(first, request, at)
            } else {
                self.concat(first, request, at)
            };
        }
        let keys: Vec<(f32, Matrix)> = m
            .times
            .iter()
            .zip(&m.transforms)
            .map(|(&t, &x)| (t, if m.absolute { x } else { x * self.ctm_at(t) }))
            .collect();
        if keys.iter().any(|(_, k)| !k.is_finite()) {
            self.error("this motion block makes the current transformation infinite; ignoring it", m.first);
            return;
        }
        self.state.ctm = keys[0].1;
        self.state.ctm_keys = keys;
    }

    /// The CTM at time `t`: between its keys linearly, beyond them the end
    /// keys.
    fn ctm_at(&self, t: f32) -> Matrix {
        matrix_at_time(&self.state.ctm_keys, t).unwrap_or(self.state.ctm)
    }

    fn add_shape_samples(&mut self, m: Motion, at: Loc) {
        let mut shapes = m.shapes.into_iter().flatten();
        let Some(first) = shapes.next() else { return };
        if !m.ok || m.times.len() < 2 {
            return self.push_primitive(first, Vec::new(), m.first);
        }
        let rest: Vec<Geometry> = shapes.collect();
        for (i, g) in rest.iter().enumerate() {
            if let Some(why) = shape_difference(&first, g) {
                self.reporter.report(
                    Diagnostic::error(format!(
                        "sample {} of this motion block is not the same shape as the first: {why}; the first is used",
                        i + 2
                    ))
                    .at(at.request)
                    .with_secondary(m.first, "the first sample"),
                );
                return self.push_primitive(first, Vec::new(), m.first);
            }
        }
        let keys = m.times.iter().copied().zip(std::iter::once(first.clone()).chain(rest)).collect();
        self.push_primitive(first, keys, m.first);
    }
}

/// How two samples of a deforming primitive differ in more than their
/// values, if they do.
fn shape_difference(a: &Geometry, b: &Geometry) -> Option<String> {
    use Geometry as G;
    let same_topology = match (a, b) {
        (G::GeneralPolygon { loops: x, .. }, G::GeneralPolygon { loops: y, .. }) => x == y,
        (
            G::PointsPolygons { nverts: n1, verts: v1, .. },
            G::PointsPolygons { nverts: n2, verts: v2, .. },
        ) => n1 == n2 && v1 == v2,
        (
            G::PointsGeneralPolygons { nloops: l1, nverts: n1, verts: v1, .. },
            G::PointsGeneralPolygons { nloops: l2, nverts: n2, verts: v2, .. },
        ) => l1 == l2 && n1 == n2 && v1 == v2,
        (G::Patch { kind: k1, .. }, G::Patch { kind: k2, .. }) => k1 == k2,
        (
            G::PatchMesh { kind: k1, nu: u1, uperiodic: p1, nv: v1, vperiodic: q1, .. },
            G::PatchMesh { kind: k2, nu: u2, uperiodic: p2, nv: v2, vperiodic: q2, .. },
        ) => (k1, u1, p1, v1, q1) == (k2, u2, p2, v2, q2),
        (
            G::NuPatch { nu: u1, uorder: uo1, nv: v1, vorder: vo1, .. },
            G::NuPatch { nu: u2, uorder: uo2, nv: v2, vorder: vo2, .. },
        ) => (u1, uo1, v1, vo1) == (u2, uo2, v2, vo2),
        (
            G::SubdivisionMesh { scheme: s1, nverts: n1, verts: v1, tags: t1, .. },
            G::SubdivisionMesh { scheme: s2, nverts: n2, verts: v2, tags: t2, .. },
        ) => s1 == s2 && n1 == n2 && v1 == v2 && t1 == t2,
        (
            G::Curves { cubic: c1, nverts: n1, periodic: p1, .. },
            G::Curves { cubic: c2, nverts: n2, periodic: p2, .. },
        ) => (c1, n1, p1) == (c2, n2, p2),
        (
            G::Blobby { nleaf: l1, code: c1, strings: s1, .. },
            G::Blobby { nleaf: l2, code: c2, strings: s2, .. },
        ) => (l1, c1, s1) == (l2, c2, s2),
        _ => a.request_name() == b.request_name(),
    };
    if !same_topology {
        return Some("its topology differs".to_string());
    }
    let (va, vb) = (a.vars(), b.vars());
    for x in &va.list {
        let Some(y) = vb.get(&x.name) else {
            return Some(format!("it has no \"{}\"", x.name));
        };
        let len = |v: &PrimVar| match &v.data {
            sheen_rsl::ParamValue::Floats(f) => f.len(),
            sheen_rsl::ParamValue::Strings(s) => s.len(),
        };
        if (x.class, x.ty, x.array, len(x)) != (y.class, y.ty, y.array, len(y)) {
            return Some(format!("its \"{}\" is declared or counted differently", x.name));
        }
    }
    vb.list
        .iter()
        .find(|y| va.get(&y.name).is_none())
        .map(|y| format!("it has \"{}\", which the first has not", y.name))
}
