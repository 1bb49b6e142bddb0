//! Motion blur and depth of field (reyes.md §7.2, §8.2–8.3) as busting and
//! sampling both need them: the motion keys around a time, and the thin
//! lens that shifts a point by its circle of confusion.

/// The thin lens of depth of field: a point at depth z seen through lens
/// point (lx, ly) of the unit disc lands `(lx, ly) · scale · R·(1/zf − 1/z)`
/// raster pixels from where a pinhole puts it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Lens {
    pub radius: f32,
    pub focal_distance: f32,
    /// Raster pixels per unit of x/z and of y/z.
    pub scale: [f32; 2],
}

impl Lens {
    /// R·(1/zf − 1/z): the shift per unit of lens offset and raster scale.
    #[inline]
    pub(crate) fn factor(&self, z: f32) -> f32 {
        self.radius * (1.0 / self.focal_distance - 1.0 / z)
    }

    /// The raster radii (x, y) of the largest circle of confusion over
    /// depths [z0, z1], z0 > 0.
    pub(crate) fn coc_range(&self, z0: f32, z1: f32) -> [f32; 2] {
        self.coc_of([self.factor(z0), self.factor(z1)])
    }

    /// [`Lens::coc_range`] given the factors at the two depths.
    #[inline]
    pub(crate) fn coc_of(&self, factors: [f32; 2]) -> [f32; 2] {
        let f = factors[0].abs().max(factors[1].abs());
        [f * self.scale[0].abs(), f * self.scale[1].abs()]
    }

    /// A raster point at depth z seen through lens point `l`.
    #[inline]
    pub(crate) fn shift(&self, p: [f32; 3], l: [f32; 2]) -> [f32; 3] {
        let f = self.factor(p[2]);
        [p[0] + l[0] * self.scale[0] * f, p[1] + l[1] * self.scale[1] * f, p[2]]
    }
}

/// The keys around time `t` and the fraction of the way from the first to
/// the second (clamped to the first and last key).
#[inline]
pub(crate) fn bracket(times: &[f32], t: f32) -> (usize, usize, f32) {
    let last = times.len() - 1;
    if t <= times[0] {
        return (0, 0, 0.0);
    }
    if t >= times[last] {
        return (last, last, 0.0);
    }
    let k = times.iter().position(|&kt| kt > t).unwrap_or(last);
    let (t0, t1) = (times[k - 1], times[k]);
    (k - 1, k, (t - t0) / (t1 - t0))
}
