//! Sheen's geometric vocabulary: 3-vectors (for points, vectors and normals),
//! RGB colours, 4×4 matrices and axis-aligned bounds.
//!
//! In: plain `f32` numbers. Out: values with RenderMan's conventions built in —
//! points are row vectors, `p' = p · M`, so `a * b` applies `a` first and then
//! `b`; camera space is left-handed with +z into the screen. Nothing here
//! allocates or panics on bad numbers: degenerate inputs (zero vectors,
//! singular matrices) give documented fallbacks instead.

mod bound;
#[doc(hidden)]
pub mod clock;
mod color;
mod matrix;
mod vec3;

pub use bound::Bound3;
pub use color::Color;
pub use matrix::Matrix;
pub use vec3::Vec3;

/// Linear interpolation `a·(1−t) + b·t`.
#[inline]
pub fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}
