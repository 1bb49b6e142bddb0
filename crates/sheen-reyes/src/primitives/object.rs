//! A frame's primitive as the renderer holds it: its attributes and shaders
//! bound for shading, the orientation of its normals in camera space, the
//! surfaces it starts as, and the trim curves that cut them (a NURBS
//! surface's, found with its surfaces).

use crate::detail::Dissolve;
use crate::dice::scale::Scale;
use crate::dice::surface::Surface;
use crate::dice::vars::Spaces;
use crate::primitives::trim::TrimRegion;
use crate::primitives::{
    blobby, cone, curves, cylinder, disk, hyperboloid, nupatch, paraboloid, patch, points, polygon, sphere,
    subdivision, torus,
};
use crate::visibility::RayVisibility;
use sheen_diag::Diagnostic;
use sheen_scene::{Attributes, Frame, Geometry, Primitive, ShaderInstance};
use sheen_shade::{CoShaderBinding, GridShaders, ObjectInfo, ShaderBinding};
use std::sync::{Arc, OnceLock};

pub(crate) struct Object<'f> {
    pub primitive: &'f Primitive,
    pub info: ObjectInfo,
    pub spaces: Spaces,
    /// ±1: the sign that turns camera-space dPdu × dPdv into the oriented
    /// Ng. A mirroring object→camera transform reverses the algebraic cross
    /// product; an orientation opposite to the handedness of object space
    /// turns the surface inside out (rib.md §7.8).
    pub orientation: f32,
    /// The primitive's shading rate, made sane.
    pub shading_rate: f32,
    /// The camera looks along +z everywhere (not from a point).
    orthographic: bool,
    scale: Scale,
    lights: Vec<ShaderBinding<'f>>,
    /// The RIB handle of each of `lights`, for `getlight`.
    light_handles: Vec<&'f str>,
    /// The co-shaders in scope for the primitive.
    coshaders: Vec<CoShaderBinding<'f>>,
    /// Per light of `lights`, whether its shadows are traced.
    shadowed: Vec<bool>,
    /// Per light of `lights`, its surface when it is an area light (set by
    /// [`Object::set_area_lights`]).
    area: Vec<Option<Arc<sheen_shade::AreaLight>>>,
    /// What rays see of the primitive.
    pub rays: RayVisibility,
    /// What could not be understood of its ray attributes.
    pub ray_problems: Vec<String>,
    /// Set by [`Object::surfaces`].
    trim: OnceLock<Option<Arc<TrimRegion>>>,
    /// A level-of-detail representation in its transition: the samples
    /// that show it.
    pub dissolve: Option<Dissolve>,
}

fn binding(instance: &ShaderInstance) -> ShaderBinding<'_> {
    ShaderBinding {
        program: &instance.program,
        overrides: &instance.overrides,
        shader_to_world: instance.shader_to_world,
    }
}

impl<'f> Object<'f> {
    pub(crate) fn new(primitive: &'f Primitive, frame: &'f Frame, shading_rate: f32) -> Object<'f> {
        let object_to_camera = primitive.object_to_world * frame.camera.world_to_camera;
        let mirrored = object_to_camera.determinant() < 0.0;
        let a = &primitive.attributes;
        let mut ray_problems = vec![];
        let rays = RayVisibility::of(a, &mut ray_problems);
        let lights: Vec<&sheen_scene::LightInstance> =
            a.lights.iter().filter_map(|&i| frame.lights.get(i as usize)).collect();
        Object {
            primitive,
            info: ObjectInfo {
                object_to_world: primitive.object_to_world,
                flip_normals: primitive.flip_normals,
                name: a.identifier.clone().unwrap_or_else(|| kind(&primitive.geometry).to_string()),
                attributes: a.queryable(&primitive.object_to_world).into(),
                trace: rays.trace,
            },
            spaces: Spaces {
                object_to_camera,
                normal_to_camera: object_to_camera.normal_matrix(),
                flip_normals: primitive.flip_normals,
            },
            orientation: if mirrored != primitive.flip_normals { -1.0 } else { 1.0 },
            shading_rate,
            orthographic: !matches!(frame.camera.projection, sheen_scene::Projection::Perspective { .. }),
            scale: Scale::of(frame),
            shadowed: lights.iter().map(|light| light.shadows).collect(),
            area: vec![],
            lights: lights.iter().map(|light| binding(&light.shader)).collect(),
            light_handles: lights.iter().map(|light| light.handle.as_str()).collect(),
            coshaders: a
                .coshaders
                .iter()
                .map(|(handle, instance)| CoShaderBinding { handle, binding: binding(instance) })
                .collect(),
            rays,
            ray_problems,
            trim: OnceLock::new(),
            dissolve: None,
        }
    }

    /// The trim curves that cut the primitive's grids (once its surfaces
    /// have been made); their (u, v) are the grids' u, v.
    pub(crate) fn trim(&self) -> Option<&Arc<TrimRegion>> {
        self.trim.get().and_then(Option::as_ref)
    }

    /// Gives the object the trim curves its surfaces were made with, when
    /// they are not made again (its split kept from the last render).
    pub(crate) fn set_trim(&self, trim: Option<Arc<TrimRegion>>) {
        let _ = self.trim.set(trim);
    }

    pub(crate) fn attributes(&self) -> &'f Attributes {
        &self.primitive.attributes
    }

    /// The shaders that run on this primitive's grids.
    pub(crate) fn shaders(&self) -> GridShaders<'_> {
        let a = self.attributes();
        GridShaders {
            displacement: a.displacement.as_deref().map(binding),
            surface: a.surface.as_deref().map(binding),
            atmosphere: a.atmosphere.as_deref().map(binding),
            lights: &self.lights,
            light_handles: &self.light_handles,
            coshaders: &self.coshaders,
            shadowed_lights: &self.shadowed,
            area_lights: &self.area,
        }
    }

    /// Gives the object's lights their surfaces: `frame_lights` holds,
    /// per light of the frame, the surface of an area light.
    pub(crate) fn set_area_lights(&mut self, frame_lights: &[Option<Arc<sheen_shade::AreaLight>>]) {
        let a = &self.primitive.attributes;
        // The same lights as `lights`: those the frame has.
        self.area = a
            .lights
            .iter()
            .filter(|&&i| (i as usize) < frame_lights.len())
            .map(|&i| frame_lights[i as usize].clone())
            .collect();
    }

    /// The surfaces the primitive starts as; `Err` when it cannot be
    /// rendered at all. Lesser problems (ignored variables) go to
    /// `problems`.
    pub(crate) fn surfaces(&self, problems: &mut Vec<String>) -> Result<Vec<Box<dyn Surface>>, String> {
        if !self.spaces.object_to_camera.is_finite() {
            return Err("has a transformation that is not finite; it is skipped".into());
        }
        let a = self.attributes();
        let (spaces, tc) = (&self.spaces, &a.texture_coordinates);
        let one = |s: Option<Box<dyn Surface>>| s.into_iter().collect::<Vec<_>>();
        match &self.primitive.geometry {
            Geometry::Sphere { radius, zmin, zmax, thetamax, vars } => {
                Ok(one(sphere::build([*radius, *zmin, *zmax, *thetamax], vars, tc, spaces, problems)?))
            }
            Geometry::Cylinder { radius, zmin, zmax, thetamax, vars } => {
                Ok(one(cylinder::build([*radius, *zmin, *zmax, *thetamax], vars, tc, spaces, problems)?))
            }
            Geometry::Cone { height, radius, thetamax, vars } => {
                Ok(one(cone::build([*height, *radius, *thetamax], vars, tc, spaces, problems)?))
            }
            Geometry::Disk { height, radius, thetamax, vars } => {
                Ok(one(disk::build([*height, *radius, *thetamax], vars, tc, spaces, problems)?))
            }
            Geometry::Paraboloid { rmax, zmin, zmax, thetamax, vars } => {
                Ok(one(paraboloid::build([*rmax, *zmin, *zmax, *thetamax], vars, tc, spaces, problems)?))
            }
            Geometry::Hyperboloid { point1, point2, thetamax, vars } => {
                Ok(one(hyperboloid::build([*point1, *point2], *thetamax, vars, tc, spaces, problems)?))
            }
            Geometry::Torus { major_radius, minor_radius, phimin, phimax, thetamax, vars } => {
                let params = [*major_radius, *minor_radius, *phimin, *phimax, *thetamax];
                Ok(one(torus::build(params, vars, tc, spaces, problems)?))
            }
            Geometry::Polygon { vars } => polygon::polygon(vars, spaces, problems),
            Geometry::GeneralPolygon { loops, vars } => {
                polygon::general_polygon(loops, vars, spaces, problems)
            }
            Geometry::PointsPolygons { nverts, verts, vars } => {
                polygon::points_polygons(nverts, verts, vars, spaces, problems)
            }
            Geometry::PointsGeneralPolygons { nloops, nverts, verts, vars } => {
                polygon::points_general_polygons(nloops, nverts, verts, vars, spaces, problems)
            }
            Geometry::Patch { kind, vars } => {
                Ok(one(patch::patch(*kind, vars, &a.basis, tc, spaces, problems)?))
            }
            Geometry::PatchMesh { kind, nu, uperiodic, nv, vperiodic, vars } => {
                let (u, v) = ((*nu, *uperiodic), (*nv, *vperiodic));
                Ok(one(patch::mesh(*kind, u, v, vars, &a.basis, tc, spaces, problems)?))
            }
            Geometry::NuPatch { nu, uorder, uknot, umin, umax, nv, vorder, vknot, vmin, vmax, vars } => {
                let u =
                    nupatch::Direction { count: *nu, order: *uorder, knots: uknot, range: (*umin, *umax) };
                let v =
                    nupatch::Direction { count: *nv, order: *vorder, knots: vknot, range: (*vmin, *vmax) };
                if let Some(curves) = &a.trim_curves {
                    match TrimRegion::new(curves) {
                        Ok(region) => _ = self.trim.set(region.map(Arc::new)),
                        Err(problem) => problems.push(problem),
                    }
                }
                Ok(one(nupatch::build([u, v], vars, tc, spaces, problems)?))
            }
            Geometry::Curves { cubic, nverts, periodic, vars } => {
                let request = curves::Request { cubic: *cubic, nverts, periodic: *periodic, vars };
                curves::build(request, &a.basis.1, tc, self.orthographic, spaces, problems)
            }
            Geometry::Points { vars } => Ok(one(points::build(vars, self.orthographic, spaces, problems)?)),
            Geometry::SubdivisionMesh { scheme, nverts, verts, tags, vars } => {
                let mesh = subdivision::Request { scheme, nverts, verts, tags, vars };
                subdivision::build(mesh, self.orientation, self.scale, self.shading_rate, spaces, problems)
            }
            Geometry::Blobby { nleaf, code, floats, strings: _, vars } => {
                blobby::build(*nleaf, code, floats, vars, self.scale, self.shading_rate, spaces, problems)
            }
        }
    }

    /// A warning about this primitive: "`Sphere "ball"` has …", pointing at
    /// the request.
    pub(crate) fn warning(&self, problem: &str) -> Diagnostic {
        let what = match &self.attributes().identifier {
            Some(name) => format!("{} \"{}\"", kind(&self.primitive.geometry), name),
            None => kind(&self.primitive.geometry).to_string(),
        };
        let d = Diagnostic::warning(format!("{what} {problem}"));
        match self.primitive.source {
            Some(span) => d.at(span),
            None => d,
        }
    }
}

/// The request that makes a geometry.
fn kind(g: &Geometry) -> &'static str {
    g.request_name()
}
