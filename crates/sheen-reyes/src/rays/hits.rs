//! Ray hits as grids of shading points (ARCHITECTURE.md decision 6): the hits
//! of one batch on one object are laid out as one grid — a block per hit,
//! its values interpolated from the diced grid it landed on — and shaded
//! by that object's own shaders with its own lights. When a shader of the
//! object takes derivatives (texture filtering, `Du`, `area`, a
//! displacement's new normals), each block is the hit and three points a
//! ray footprint away along u and v, so derivatives at a hit widen with
//! distance and cone as the ray's differentials say (raytrace.md §4.5).

use super::build::RayGrid;
use sheen_math::{Matrix, Vec3};
use sheen_shade::{Global, Grid, HitOutput, PrimVarPlane, Ray};
use sheen_trace::Hit;

/// Where a hit's values come from: the grid it landed on, the object
/// that grid stands for there (a copy of an `ObjectInstance`d object is
/// traced through the first copy's grids), and for such a copy the
/// transformation into its place (for points and vectors, and for
/// normals) and its own Cs and Os.
#[derive(Clone, Copy)]
pub(crate) struct Placed<'a> {
    pub grid: &'a RayGrid,
    pub object: usize,
    pub transform: Option<&'a (Matrix, Matrix)>,
    pub colour: Option<(Vec3, Vec3)>,
}

impl Placed<'_> {
    /// A global's value carried into the copy's place.
    fn place(&self, global: Global, v: [f32; 3]) -> [f32; 3] {
        let Some((m, normals)) = self.transform else { return v };
        let v3 = Vec3::from_array(v);
        match global {
            Global::N | Global::Ng => normals.transform_vector(v3).to_array(),
            Global::dPdu | Global::dPdv => m.transform_vector(v3).to_array(),
            Global::P => m.transform_point(v3).to_array(),
            Global::Cs => self.colour.map_or(v, |(cs, _)| cs.to_array()),
            Global::Os => self.colour.map_or(v, |(_, os)| os.to_array()),
            _ => v,
        }
    }
}

/// The values a batch's hits gave, one entry per hit of the group.
#[derive(Default)]
pub(crate) struct HitValues {
    pub ci: Vec<Vec3>,
    pub oi: Vec<Vec3>,
    /// Per wanted output, `components × hits` planar floats, and whether
    /// each hit had it.
    pub outputs: Vec<Vec<f32>>,
    pub found: Vec<Vec<bool>>,
}

impl HitValues {
    pub(crate) fn reset(&mut self, hits: usize, outputs: &[HitOutput]) {
        self.ci.clear();
        self.ci.resize(hits, Vec3::ZERO);
        self.oi.clear();
        self.oi.resize(hits, Vec3::ZERO);
        self.outputs.resize_with(outputs.len(), Vec::new);
        self.found.resize_with(outputs.len(), Vec::new);
        for (k, o) in outputs.iter().enumerate() {
            self.outputs[k].clear();
            self.outputs[k].resize(o.components * hits, 0.0);
            self.found[k].clear();
            self.found[k].resize(hits, false);
        }
    }
}

/// The diced values that are interpolated to a hit.
const INTERPOLATED: [Global; 11] = [
    Global::N,
    Global::Ng,
    Global::dPdu,
    Global::dPdv,
    Global::u,
    Global::v,
    Global::s,
    Global::t,
    Global::Cs,
    Global::Os,
    Global::P,
];

/// Bilinear interpolation of `comps` planar components of a grid's
/// vertex values at grid coordinates (x, y) (vertex (i, j) at (i, j);
/// outside the grid, the nearest quad's plane continued).
#[inline]
fn bilinear(g: &RayGrid, plane: &[f32], comps: usize, x: f32, y: f32) -> [f32; 3] {
    let (nu, nv) = (g.nu, g.nv);
    let n = (nu + 1) * (nv + 1);
    let i = (x.floor().max(0.0) as usize).min(nu.saturating_sub(1));
    let j = (y.floor().max(0.0) as usize).min(nv.saturating_sub(1));
    let (fx, fy) = (x - i as f32, y - j as f32);
    let w = nu + 1;
    let v00 = j * w + i;
    let (v10, v01, v11) = (v00 + 1, v00 + w, v00 + w + 1);
    let mut out = [0.0f32; 3];
    if plane.len() < comps * n {
        return out;
    }
    for (c, o) in out.iter_mut().enumerate().take(comps) {
        let p = &plane[c * n..(c + 1) * n];
        *o = (p[v00] * (1.0 - fx) + p[v10] * fx) * (1.0 - fy) + (p[v01] * (1.0 - fx) + p[v11] * fx) * fy;
    }
    out
}

/// Grid coordinates of a hit: quad (i, j) at (a, b).
#[inline]
fn coords(g: &RayGrid, hit: &Hit) -> (f32, f32) {
    let q = hit.quad as usize;
    let nu = g.nu.max(1);
    ((q % nu) as f32 + hit.a, (q / nu) as f32 + hit.b)
}

/// The value of a global or primitive variable named `name` interpolated
/// to a hit, without shading: `"primitive:NAME"` outputs and the
/// primitive hit mode.
pub(crate) fn interpolated(at: &Placed, hit: &Hit, ray: &Ray, name: &str, out: &mut [f32]) -> bool {
    let g = at.grid;
    let (x, y) = coords(g, hit);
    if name == "P" {
        let p = ray.origin + ray.dir * hit.t;
        out.copy_from_slice(&p.to_array()[..out.len().min(3)]);
        return true;
    }
    if name == "I" {
        let i = ray.dir * hit.t;
        out.copy_from_slice(&i.to_array()[..out.len().min(3)]);
        return true;
    }
    if let Some(global) = Global::from_name(name) {
        if global.components() != out.len() {
            return false;
        }
        let v = at.place(global, bilinear(g, g.data.plane(global), out.len(), x, y));
        out.copy_from_slice(&v[..out.len()]);
        return true;
    }
    let Some(pv) = g.data.primvars.iter().find(|p| p.name == name && p.components == out.len()) else {
        return false;
    };
    if pv.varying {
        let v = bilinear(g, &pv.data, out.len(), x, y);
        out.copy_from_slice(&v[..out.len()]);
    } else {
        out.copy_from_slice(&pv.data[..out.len()]);
    }
    true
}

/// The colour and opacity of a hit under the "primitive" hit mode:
/// Ci = Cs·Os, Oi = Os.
pub(crate) fn primitive_colour(at: &Placed, hit: &Hit) -> (Vec3, Vec3) {
    let g = at.grid;
    let (x, y) = coords(g, hit);
    let cs = Vec3::from_array(at.place(Global::Cs, bilinear(g, g.data.plane(Global::Cs), 3, x, y)));
    let os = Vec3::from_array(at.place(Global::Os, bilinear(g, g.data.plane(Global::Os), 3, x, y)));
    (Vec3::new(cs.x * os.x, cs.y * os.y, cs.z * os.z), os)
}

/// Fills `grid` with one block per hit (`side`² points: 1, or 2 for the
/// hit and its neighbours along u and v), ready for the object's shaders.
/// `hits` are (ray, hit, grid) for one object.
pub(crate) fn fill_grid(grid: &mut Grid, side: usize, hits: &[(Ray, Hit, Placed)]) {
    grid.reset_blocks(side, side, hits.len());
    let m = side * side;
    let first = hits.first().map(|h| h.2.grid);
    // Primitive variables: those of the first hit's grid (all grids of one
    // object carry the same ones).
    if let Some(g) = first {
        for pv in &g.data.primvars {
            let data = if pv.varying { vec![0.0; pv.components * grid.len()] } else { pv.data.clone() };
            grid.primvars.push(PrimVarPlane {
                name: pv.name.clone(),
                components: pv.components,
                varying: pv.varying,
                data,
            });
        }
    }
    let n = grid.len();
    for (b, (ray, hit, at)) in hits.iter().enumerate() {
        let g = at.grid;
        let (x, y) = coords(g, hit);
        let base = b * m;
        // The footprint a micropolygon step away: the steps along u and v
        // (in grid steps) that span the ray's footprint at the hit.
        let (mut dx, mut dy) = (1.0f32, 1.0f32);
        if side == 2 {
            let width = (ray.width + ray.spread * hit.t).max(0.0);
            let p = |x: f32, y: f32| Vec3::from_array(bilinear(g, g.data.plane(Global::P), 3, x, y));
            let p0 = p(x, y);
            let eu = (p(x + 1.0, y) - p0).length();
            let ev = (p(x, y + 1.0) - p0).length();
            dx = step(width, eu);
            dy = step(width, ev);
            // Step inward near the far edges, so both points lie on the grid.
            if x + dx > g.nu as f32 {
                dx = -dx;
            }
            if y + dy > g.nv as f32 {
                dy = -dy;
            }
        }
        let hit_p = ray.origin + ray.dir * hit.t;
        let base_p = Vec3::from_array(bilinear(g, g.data.plane(Global::P), 3, x, y));
        for k in 0..m {
            let (ox, oy) = ((k % side) as f32 * dx, (k / side) as f32 * dy);
            let (px, py) = (x + ox, y + oy);
            let i = base + k;
            for global in INTERPOLATED {
                let comps = global.components();
                let v = at.place(global, bilinear(g, g.data.plane(global), comps, px, py));
                let plane = grid.plane_mut(global);
                for (c, value) in v.iter().enumerate().take(comps) {
                    plane[c * n + i] = *value;
                }
            }
            // The hit itself where the ray found it; its neighbours beside
            // it as the grid's surface runs.
            let step = Vec3::from_array(bilinear(g, g.data.plane(Global::P), 3, px, py)) - base_p;
            let p = hit_p + at.transform.map_or(step, |(m, _)| m.transform_vector(step));
            grid.set3(Global::P, i, p);
            grid.set3(Global::I, i, p - ray.origin);
            let ng = grid.get3(Global::Ng, i).normalize();
            grid.set3(Global::Ng, i, ng);
            for (pv, src) in grid.primvars.iter_mut().zip(&g.data.primvars) {
                if pv.varying && src.varying && src.components == pv.components {
                    let v = bilinear(g, &src.data, pv.components, px, py);
                    for (c, value) in v.iter().enumerate().take(pv.components) {
                        pv.data[c * n + i] = *value;
                    }
                }
            }
        }
        // The block's parametric steps, the same for its points.
        let (u0, v0) = (grid.get1(Global::u, base), grid.get1(Global::v, base));
        let (du, dv) = if side == 2 {
            (grid.get1(Global::u, base + 1) - u0, grid.get1(Global::v, base + 2) - v0)
        } else {
            (g.data.get1(Global::du, 0), g.data.get1(Global::dv, 0))
        };
        for k in 0..m {
            grid.set1(Global::du, base + k, du);
            grid.set1(Global::dv, base + k, dv);
        }
    }
}

/// Grid steps spanning `width` where one step is `edge` long: at least a
/// thousandth of a step, at most four.
#[inline]
fn step(width: f32, edge: f32) -> f32 {
    if edge > 0.0 && width.is_finite() {
        (width / edge).clamp(1e-3, 4.0)
    } else {
        1.0
    }
}
