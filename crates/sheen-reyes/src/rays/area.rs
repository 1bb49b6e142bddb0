//! The surfaces of area lights (raytrace.md §5.3): every primitive after an
//! `AreaLightSource` in its attribute block is diced — by the same surfaces
//! and dicing as the camera's grids, so any primitive Sheen renders can be
//! a light — into the triangles `sheen_shade::AreaLight` draws sample
//! points from. The dicing is measured against the light's own size, not
//! the screen: a light off screen or seen edge-on is as finely made as one
//! in view (about 64 micropolygons across the light's extent; flat faces
//! as they are; at most 2²⁰ micropolygons a light), so its area, and so its shading, does not depend on the
//! camera. The grids are in camera space at shutter open.

use crate::dice::surface::{Surface, View};
use crate::primitives::object::Object;
use crate::setup::FrameSetup;
use sheen_diag::{Diagnostic, Reporter};
use sheen_scene::Frame;
use sheen_shade::{AreaLight, Grid};
use std::sync::Arc;

/// Micropolygons across the extent of a light's geometry.
const LIGHT_DIVISIONS: f32 = 64.0;
/// Most micropolygons in one grid of a light's surface.
const LIGHT_GRID: usize = 4096;
/// Most micropolygons of one light (about 80 MB): the geometry beyond is
/// left out, with a warning.
const LIGHT_QUADS: usize = 1 << 20;
/// Most splits of one light's pieces, and of one lineage.
const LIGHT_SPLITS: u32 = 1 << 16;
const LIGHT_SPLIT_DEPTH: u32 = 40;

/// Per light of the frame, its sampleable surface when it is an area light
/// whose geometry has some area; `None` otherwise (a point light).
pub(crate) fn area_lights(
    frame: &Frame,
    objects: &[Object],
    setup: &FrameSetup,
    reporter: &dyn Reporter,
) -> Vec<Option<Arc<AreaLight>>> {
    frame
        .lights
        .iter()
        .enumerate()
        .map(|(k, light)| {
            let samples = light.area_samples?;
            let mut surfaces: Vec<(Box<dyn Surface>, f32)> = vec![];
            for o in objects.iter().filter(|o| o.attributes().area_light == Some(k as u32)) {
                if let Ok(list) = o.surfaces(&mut vec![]) {
                    surfaces.extend(list.into_iter().map(|s| (s, o.orientation)));
                }
            }
            let mut lo = sheen_math::Vec3::splat(f32::INFINITY);
            let mut hi = -lo;
            for (s, _) in &surfaces {
                let b = s.bound();
                if b.min.is_finite() && b.max.is_finite() {
                    lo = lo.min(b.min);
                    hi = hi.max(b.max);
                }
            }
            let extent = (hi - lo).length();
            if !(extent.is_finite() && extent > 0.0) {
                return None;
            }
            let view = View {
                camera: &setup.camera,
                behind_eye: true,
                sqrt_rate: extent / LIGHT_DIVISIONS,
                grid_size: LIGHT_GRID,
            };
            let mut area = AreaLight::new(samples);
            let mut grid = Grid::default();
            let mut budget = LIGHT_SPLITS;
            let mut quads_left = LIGHT_QUADS;
            let mut stack: Vec<(Box<dyn Surface>, f32, u32)> =
                surfaces.into_iter().rev().map(|(s, orientation)| (s, orientation, 0)).collect();
            while let Some((piece, orientation, depth)) = stack.pop() {
                let b = piece.bound();
                if !(b.min.is_finite() && b.max.is_finite()) {
                    continue;
                }
                let (nu, nv, fits, split_u) = match piece.ray_lattice() {
                    Some((nu, nv)) => (nu, nv, nu * nv <= LIGHT_GRID, nu >= nv),
                    None => match piece.dicing(&view) {
                        Some(d) => (d.nu, d.nv, d.fits, d.split_u),
                        None => continue,
                    },
                };
                if fits || depth >= LIGHT_SPLIT_DEPTH || budget == 0 {
                    let (nu, nv) = (nu.clamp(1, LIGHT_GRID), nv.clamp(1, (LIGHT_GRID / nu.max(1)).max(1)));
                    if nu * nv > quads_left {
                        if quads_left > 0 {
                            quads_left = 0;
                            let d = Diagnostic::warning(format!(
                                "the geometry of area light `{}` (handle {}) has more than {LIGHT_QUADS} micropolygons; it shines from the first of them only",
                                light.shader.program.name, light.handle
                            ));
                            reporter.report(match light.shader.source {
                                Some(span) => d.at(span),
                                None => d,
                            });
                        }
                        continue;
                    }
                    quads_left -= nu * nv;
                    grid.reset(nu + 1, nv + 1);
                    piece.dice(nu, nv, orientation, &mut grid);
                    piece.finish(&mut grid);
                    area.add_grid(&grid);
                    continue;
                }
                budget -= 1;
                let [a, b] = piece.split(split_u);
                stack.push((b, orientation, depth + 1));
                stack.push((a, orientation, depth + 1));
            }
            (!area.is_empty()).then(|| Arc::new(area))
        })
        .collect()
}
