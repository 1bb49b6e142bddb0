//! Bounds that hold what happens to a piece after it is diced (reyes.md
//! §3.1): displacement moves its points by up to the `displacementbound`
//! radius, motion carries them along the primitive's transformation keys,
//! and the lens spreads them over a circle of confusion. A piece whose bound
//! must grow is wrapped in an [`Expanded`] surface, so the splitter culls
//! and the buckets receive it by the grown bound while dicing is unchanged.
//! A deforming primitive's pieces are [`Deforming`]: the same piece of its
//! shape at every deformation key, split alike.

use crate::dice::surface::{Dicing, Place, Seams, Surface, View};
use sheen_math::{Bound3, Matrix, Vec3};
use sheen_shade::{Global, Grid, PrimVarPlane};
use std::sync::Arc;

/// How far a primitive's points may get from where they are diced.
#[derive(Clone, Debug, Default)]
pub(crate) struct Reach {
    /// The displacement radius in camera space.
    pub displacement: f32,
    /// Camera-space position at each later motion key relative to the
    /// first (p_k = p_0 · m).
    pub motion: Arc<[Matrix]>,
    /// The thin lens: its radius and focal distance (camera units).
    pub lens: Option<(f32, f32)>,
}

impl Reach {
    pub(crate) fn is_none(&self) -> bool {
        self.displacement == 0.0 && self.motion.is_empty() && self.lens.is_none()
    }

    /// `b` grown by the displacement, united over the motion keys, and
    /// widened for the lens: a point at depth z seen from the rim of a lens
    /// of radius R focused at zf projects like a point R·|z/zf − 1| aside.
    pub(crate) fn grow(&self, b: Bound3) -> Bound3 {
        let b = if self.displacement > 0.0 { b.padded(self.displacement) } else { b };
        let b = self.motion.iter().fold(b, |all, m| all.union(&b.transformed(m)));
        match self.lens {
            Some((radius, focal)) => {
                let spread = |z: f32| radius * (z / focal - 1.0).abs();
                let r = spread(b.min.z.max(0.0)).max(spread(b.max.z));
                Bound3::new(b.min - Vec3::new(r, r, 0.0), b.max + Vec3::new(r, r, 0.0))
            }
            None => b,
        }
    }
}

/// A piece whose bound is grown by a [`Reach`].
pub(crate) struct Expanded {
    pub inner: Box<dyn Surface>,
    pub reach: Arc<Reach>,
}

impl Expanded {
    /// `surface` wrapped when `reach` grows anything.
    pub(crate) fn wrap(surface: Box<dyn Surface>, reach: &Arc<Reach>) -> Box<dyn Surface> {
        if reach.is_none() {
            surface
        } else {
            Box::new(Expanded { inner: surface, reach: reach.clone() })
        }
    }
}

impl Surface for Expanded {
    fn bound(&self) -> Bound3 {
        self.reach.grow(self.inner.bound())
    }

    fn dicing(&self, view: &View) -> Option<Dicing> {
        self.inner.dicing(view)
    }

    fn split(&self, along_u: bool) -> [Box<dyn Surface>; 2] {
        self.inner
            .split(along_u)
            .map(|half| Box::new(Expanded { inner: half, reach: self.reach.clone() }) as Box<dyn Surface>)
    }

    fn dice(&self, nu: usize, nv: usize, orientation: f32, grid: &mut Grid) {
        self.inner.dice(nu, nv, orientation, grid)
    }

    fn place(&self) -> Option<Place> {
        self.inner.place()
    }

    fn stitch(&mut self, seams: Seams) {
        self.inner.stitch(seams)
    }

    fn close_seams(&self, grid: &mut Grid) {
        self.inner.close_seams(grid)
    }

    fn finish(&self, grid: &mut Grid) {
        self.inner.finish(grid)
    }

    fn shades_at_centres(&self) -> bool {
        self.inner.shades_at_centres()
    }

    fn ray_lattice(&self) -> Option<(usize, usize)> {
        self.inner.ray_lattice()
    }
}

/// A piece of a deforming primitive at each of its deformation keys (the
/// first is the one shaded). It is planned and split by the first; dicing
/// dices every key at the same rate and leaves the others' points in the
/// grid as planes named by [`key_plane`].
pub(crate) struct Deforming {
    pub keys: Vec<Box<dyn Surface>>,
}

/// The name of the grid plane that holds deformation key k's points (not
/// a name a shader parameter can have).
pub(crate) fn key_plane(k: usize) -> String {
    format!("deformation key {k}")
}

thread_local! {
    /// A grid to dice the later keys into.
    static SCRATCH: std::cell::RefCell<Grid> = std::cell::RefCell::new(Grid::default());
}

impl Surface for Deforming {
    fn bound(&self) -> Bound3 {
        self.keys.iter().fold(Bound3::EMPTY, |b, k| b.union(&k.bound()))
    }

    fn dicing(&self, view: &View) -> Option<Dicing> {
        self.keys[0].dicing(view)
    }

    fn split(&self, along_u: bool) -> [Box<dyn Surface>; 2] {
        let (mut a, mut b) = (vec![], vec![]);
        for key in &self.keys {
            let [x, y] = key.split(along_u);
            a.push(x);
            b.push(y);
        }
        [Box::new(Deforming { keys: a }), Box::new(Deforming { keys: b })]
    }

    fn dice(&self, nu: usize, nv: usize, orientation: f32, grid: &mut Grid) {
        self.keys[0].dice(nu, nv, orientation, grid);
        SCRATCH.with(|scratch| {
            let mut scratch = scratch.borrow_mut();
            for (k, key) in self.keys.iter().enumerate().skip(1) {
                scratch.reset(nu + 1, nv + 1);
                key.dice(nu, nv, orientation, &mut scratch);
                grid.primvars.push(PrimVarPlane {
                    name: key_plane(k),
                    components: 3,
                    varying: true,
                    data: scratch.plane(Global::P).to_vec(),
                });
            }
        });
    }

    fn place(&self) -> Option<Place> {
        self.keys[0].place()
    }

    fn stitch(&mut self, seams: Seams) {
        for key in &mut self.keys {
            key.stitch(seams.clone());
        }
    }

    fn close_seams(&self, grid: &mut Grid) {
        self.keys[0].close_seams(grid)
    }

    fn finish(&self, grid: &mut Grid) {
        self.keys[0].finish(grid)
    }

    fn shades_at_centres(&self) -> bool {
        self.keys[0].shades_at_centres()
    }
}

/// The largest factor by which the linear part of `m` stretches a vector
/// (its largest singular value), by power iteration on MᵀM, slightly
/// rounded up: the camera-space length of a radius given in another space.
pub(crate) fn largest_stretch(m: &Matrix) -> f32 {
    let apply = |v: Vec3| m.transform_vector(v);
    let mut v = Vec3::new(0.577, 0.578, 0.576);
    let mut s = 0.0f32;
    for _ in 0..32 {
        let w = apply(v);
        s = w.length();
        // MᵀM v, normalised, without forming the transpose.
        let mt = |w: Vec3| {
            let r = &m.m;
            Vec3::new(
                r[0][0] * w.x + r[0][1] * w.y + r[0][2] * w.z,
                r[1][0] * w.x + r[1][1] * w.y + r[1][2] * w.z,
                r[2][0] * w.x + r[2][1] * w.y + r[2][2] * w.z,
            )
        };
        let next = mt(w);
        let len = next.length();
        if !(len > 0.0 && len.is_finite()) {
            break;
        }
        v = next * (1.0 / len);
    }
    s * 1.001
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stretch_of_rotations_and_scales() {
        let r = Matrix::rotate(0.7, Vec3::new(1.0, 2.0, 0.5));
        assert!((largest_stretch(&r) - 1.0).abs() < 2e-3);
        let s = Matrix::scale(Vec3::new(0.5, 3.0, 2.0)) * r;
        assert!((largest_stretch(&s) - 3.0).abs() < 6e-3);
        // Shear: [[1, 1], [0, 1]] stretches by the golden ratio.
        let mut shear = Matrix::IDENTITY;
        shear.m[1][0] = 1.0;
        assert!((largest_stretch(&shear) - 1.618034).abs() < 4e-3);
    }

    #[test]
    fn grown_bounds_hold_displacement_motion_and_the_lens() {
        let b = Bound3::new(Vec3::new(-1.0, -1.0, 9.0), Vec3::new(1.0, 1.0, 11.0));
        let reach = Reach {
            displacement: 0.5,
            motion: Arc::from(vec![Matrix::translate(Vec3::new(4.0, 0.0, 0.0))]),
            lens: None,
        };
        let g = reach.grow(b);
        assert_eq!((g.min, g.max), (Vec3::new(-1.5, -1.5, 8.5), Vec3::new(5.5, 1.5, 11.5)));
        // Lens radius 0.1 focused at 10: at z = 20 a point spreads by 0.1.
        let lens = Reach { lens: Some((0.1, 10.0)), ..Reach::default() };
        let far = Bound3::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 0.0, 20.0));
        let g = lens.grow(far);
        assert!((g.max.x - 0.1).abs() < 1e-6 && (g.min.y + 0.1).abs() < 1e-6);
    }
}
