//! The shading grid: every global variable of RSL for a rectangle of
//! `nu × nv` points, stored as planes of floats (all x, then all y, then all
//! z) so that the interpreter's loops run over contiguous memory.

use sheen_math::{Color, Vec3};

/// The global variables a grid carries. Their order is their slot in
/// [`Grid`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(non_camel_case_types)]
pub enum Global {
    P,
    N,
    Ng,
    dPdu,
    dPdv,
    I,
    Cs,
    Os,
    Ci,
    Oi,
    u,
    v,
    du,
    dv,
    s,
    t,
}

impl Global {
    pub const ALL: [Global; 16] = [
        Global::P,
        Global::N,
        Global::Ng,
        Global::dPdu,
        Global::dPdv,
        Global::I,
        Global::Cs,
        Global::Os,
        Global::Ci,
        Global::Oi,
        Global::u,
        Global::v,
        Global::du,
        Global::dv,
        Global::s,
        Global::t,
    ];

    /// Floats per point: 3 for points, vectors, normals and colours, else 1.
    pub fn components(self) -> usize {
        match self {
            Global::u | Global::v | Global::du | Global::dv | Global::s | Global::t => 1,
            _ => 3,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Global::P => "P",
            Global::N => "N",
            Global::Ng => "Ng",
            Global::dPdu => "dPdu",
            Global::dPdv => "dPdv",
            Global::I => "I",
            Global::Cs => "Cs",
            Global::Os => "Os",
            Global::Ci => "Ci",
            Global::Oi => "Oi",
            Global::u => "u",
            Global::v => "v",
            Global::du => "du",
            Global::dv => "dv",
            Global::s => "s",
            Global::t => "t",
        }
    }

    pub fn from_name(name: &str) -> Option<Global> {
        Global::ALL.iter().copied().find(|g| g.name() == name)
    }
}

/// A primitive variable carried to the shader parameter of the same name:
/// `components` floats per point (or per grid when `varying` is false).
#[derive(Clone, Debug, PartialEq)]
pub struct PrimVarPlane {
    pub name: String,
    pub components: usize,
    pub varying: bool,
    /// Planar like the globals: component c of point i at `c * n + i`
    /// (varying) or at `c` (uniform). Strings are not carried here.
    pub data: Vec<f32>,
}

/// A grid of shading points in "current" (camera) space. Point (i, j) —
/// i along u, j along v — is index `j * nu + i`. A grid of ray hits is
/// `blocks` such rectangles one after another (point (i, j) of block b at
/// `b·nu·nv + j·nu + i`), each a hit and its neighbours a footprint away
/// along u and v, whose differences are the hit's derivatives.
#[derive(Clone, Debug, Default)]
pub struct Grid {
    pub nu: usize,
    pub nv: usize,
    /// Rectangles of `nu × nv` points (1 for a diced grid).
    pub blocks: usize,
    /// One plane set per [`Global`], each `components × n` floats.
    pub(crate) globals: Vec<Vec<f32>>,
    /// User variables bound by name to shader parameters.
    pub primvars: Vec<PrimVarPlane>,
    /// Moved to its micropolygons' centres ([`Grid::move_to_centres`]):
    /// its last row and column of points lie beyond the surface.
    pub centred: bool,
}

impl Grid {
    /// A grid of `nu × nv` points with every global zero except `Oi` = 1
    /// and `Cs` = `Os` = 1 (the RenderMan defaults).
    pub fn new(nu: usize, nv: usize) -> Grid {
        let mut g = Grid::default();
        g.reset(nu, nv);
        g
    }

    /// Reuses this grid's memory for a new size, resetting every value.
    pub fn reset(&mut self, nu: usize, nv: usize) {
        self.reset_blocks(nu, nv, 1);
    }

    /// Reuses this grid's memory for `blocks` rectangles of `nu × nv`
    /// points (see [`Grid`]), resetting every value.
    pub fn reset_blocks(&mut self, nu: usize, nv: usize, blocks: usize) {
        self.nu = nu;
        self.nv = nv;
        self.blocks = blocks;
        self.centred = false;
        let n = nu * nv * blocks;
        self.globals.resize_with(Global::ALL.len(), Vec::new);
        for g in Global::ALL {
            let plane = &mut self.globals[g as usize];
            plane.clear();
            let fill = matches!(g, Global::Cs | Global::Os | Global::Oi) as u8 as f32;
            plane.resize(g.components() * n, fill);
        }
        self.primvars.clear();
    }

    /// Makes this grid a copy of `from`, reusing its own memory (a grid
    /// kept from an earlier render is copied in to be shaded again).
    pub fn assign(&mut self, from: &Grid) {
        self.nu = from.nu;
        self.nv = from.nv;
        self.blocks = from.blocks;
        self.centred = from.centred;
        self.globals.clone_from(&from.globals);
        self.primvars.clone_from(&from.primvars);
    }

    /// Bytes its values take (planes and primitive variables).
    pub fn memory_bytes(&self) -> usize {
        let floats: usize = self.globals.iter().map(Vec::len).sum::<usize>()
            + self.primvars.iter().map(|p| p.data.len()).sum::<usize>();
        floats * std::mem::size_of::<f32>()
            + self.primvars.iter().map(|p| p.name.len() + std::mem::size_of::<PrimVarPlane>()).sum::<usize>()
    }

    #[inline]
    pub fn len(&self) -> usize {
        self.nu * self.nv * self.blocks
    }

    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Moves every point's values to the centre of the micropolygon it
    /// starts (the one with it as corner (i, j)): each global and varying
    /// primitive variable becomes the mean of that micropolygon's four
    /// corners, the bilinear value at its centre. Points of the last row
    /// and column, which start none, move to the centres of the
    /// micropolygons one step beyond the grid (the edge's midpoint
    /// reflected through the centre beside it), so that steps between
    /// neighbours, and so derivatives and texture footprints, stay whole
    /// at the edge. For a diced grid (one block).
    pub fn move_to_centres(&mut self) {
        let (nu, nv) = (self.nu, self.nv);
        if self.blocks != 1 || nu < 2 || nv < 2 {
            return;
        }
        self.centred = true;
        let n = nu * nv;
        // Each plane is rewritten into `out`, which then takes its place.
        let mut out = Vec::new();
        let mut centre = |plane: &mut Vec<f32>, components: usize| {
            // A plane the same everywhere (as Cs and Os mostly are) stays.
            if plane.chunks_exact(n).all(|p| p.iter().all(|&x| x == p[0])) {
                return;
            }
            out.clear();
            out.resize(plane.len(), 0.0);
            for c in 0..components {
                let (src, dst) = (&plane[c * n..(c + 1) * n], &mut out[c * n..(c + 1) * n]);
                if nu == 2 {
                    // One micropolygon across (as curves are): both
                    // columns at once.
                    let rows = dst.chunks_exact_mut(2).zip(src.chunks_exact(2).zip(src[2..].chunks_exact(2)));
                    for (out, (this, next)) in rows {
                        let centre = 0.25 * (this[0] + this[1] + next[0] + next[1]);
                        out[0] = centre;
                        out[1] = (this[1] + next[1]) - centre;
                    }
                } else {
                    // Every point with a point beyond it along u and v;
                    // those of the last column come out wrong and are
                    // redone below.
                    let m = n - nu - 1;
                    let (a, b, e, f) = (&src[..m], &src[1..=m], &src[nu..nu + m], &src[nu + 1..]);
                    for (o, (((a, b), e), f)) in dst[..m].iter_mut().zip(a.iter().zip(b).zip(e).zip(f)) {
                        *o = 0.25 * (a + b + e + f);
                    }
                    // The last column: its edge's midpoint, reflected.
                    let rows =
                        dst.chunks_exact_mut(nu).zip(src.chunks_exact(nu).zip(src[nu..].chunks_exact(nu)));
                    for (out, (this, next)) in rows {
                        out[nu - 1] = (this[nu - 1] + next[nu - 1]) - out[nu - 2];
                    }
                }
                let last = (nv - 1) * nu;
                for k in last..last + nu - 1 {
                    dst[k] = (src[k] + src[k + 1]) - dst[k - nu];
                }
                // The last corner: the parallelogram of its three neighbours.
                let k = n - 1;
                dst[k] = dst[k - 1] + dst[k - nu] - dst[k - nu - 1];
            }
            std::mem::swap(plane, &mut out);
        };
        // Ci and Oi are what shading makes, not what it reads; du and dv
        // are the steps, the same at the centres.
        let moved = |g: &Global| !matches!(g, Global::Ci | Global::Oi | Global::du | Global::dv);
        for g in Global::ALL.into_iter().filter(moved) {
            centre(&mut self.globals[g as usize], g.components());
        }
        for pv in self.primvars.iter_mut().filter(|pv| pv.varying && pv.data.len() == pv.components * n) {
            centre(&mut pv.data, pv.components);
        }
    }

    /// All floats of one global, planar.
    #[inline]
    pub fn plane(&self, g: Global) -> &[f32] {
        &self.globals[g as usize]
    }

    #[inline]
    pub fn plane_mut(&mut self, g: Global) -> &mut [f32] {
        &mut self.globals[g as usize]
    }

    #[inline]
    pub fn get1(&self, g: Global, i: usize) -> f32 {
        self.globals[g as usize][i]
    }

    #[inline]
    pub fn set1(&mut self, g: Global, i: usize, v: f32) {
        self.globals[g as usize][i] = v;
    }

    #[inline]
    pub fn get3(&self, g: Global, i: usize) -> Vec3 {
        let n = self.len();
        let p = &self.globals[g as usize];
        Vec3::new(p[i], p[n + i], p[2 * n + i])
    }

    #[inline]
    pub fn set3(&mut self, g: Global, i: usize, v: Vec3) {
        let n = self.len();
        let p = &mut self.globals[g as usize];
        p[i] = v.x;
        p[n + i] = v.y;
        p[2 * n + i] = v.z;
    }

    #[inline]
    pub fn color(&self, g: Global, i: usize) -> Color {
        let v = self.get3(g, i);
        Color::new(v.x, v.y, v.z)
    }

    #[inline]
    pub fn set_color(&mut self, g: Global, i: usize, c: Color) {
        self.set3(g, i, Vec3::new(c.r, c.g, c.b));
    }

    /// Sets one global to the same value at every point.
    pub fn fill3(&mut self, g: Global, v: Vec3) {
        let n = self.len();
        let p = &mut self.globals[g as usize];
        p[..n].fill(v.x);
        p[n..2 * n].fill(v.y);
        p[2 * n..3 * n].fill(v.z);
    }

    pub fn fill1(&mut self, g: Global, v: f32) {
        self.globals[g as usize].fill(v);
    }

    /// Takes a global's storage out of the grid (the interpreter runs on it
    /// in place and gives it back with [`Grid::put_plane`]).
    pub(crate) fn take_plane(&mut self, g: Global) -> Vec<f32> {
        std::mem::take(&mut self.globals[g as usize])
    }

    pub(crate) fn put_plane(&mut self, g: Global, v: Vec<f32>) {
        self.globals[g as usize] = v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On an affine grid every point moves half a step along u and v: the
    /// centres of the micropolygons it starts, those of the last row and
    /// column one step beyond, and a varying primitive variable with them.
    #[test]
    fn points_move_to_the_centres_of_the_micropolygons_they_start() {
        // A grid of several micropolygons across, and one of one (a curve).
        for (nu, nv) in [(4, 3), (2, 5)] {
            centres_of(nu, nv);
        }
    }

    fn centres_of(nu: usize, nv: usize) {
        let mut g = Grid::new(nu, nv);
        let value = |i: f32, j: f32| Vec3::new(2.0 * i + 0.5 * j, 3.0 * j - i, 1.0);
        for j in 0..nv {
            for i in 0..nu {
                g.set3(Global::P, j * nu + i, value(i as f32, j as f32));
            }
        }
        let n = nu * nv;
        g.primvars.push(PrimVarPlane {
            name: "w".into(),
            components: 1,
            varying: true,
            data: (0..n).map(|k| (k % nu) as f32 * 4.0 + (k / nu) as f32).collect(),
        });
        g.move_to_centres();
        for j in 0..nv {
            for i in 0..nu {
                let k = j * nu + i;
                let (ci, cj) = (i as f32 + 0.5, j as f32 + 0.5);
                assert_eq!(g.get3(Global::P, k), value(ci, cj), "P at ({i}, {j})");
                assert_eq!(g.primvars[0].data[k], ci * 4.0 + cj, "w at ({i}, {j})");
            }
        }
    }
}
