//! The hider, after shading: a shaded grid busted into micropolygons
//! (`grid.rs`, which also has the back-facing cull of diced grids), the
//! stratified samples of a bucket with their times and lens points
//! (`samples.rs`), motion blur and depth of field (`blur.rs`: the motion
//! keys around a time, the thin lens), the bucket sampler that tests
//! micropolygons at samples and composites the visible points of each
//! (`sampler.rs`), and the pixel filters that reconstruct pixels from the
//! resolved samples (`filter.rs`). Constructive solid geometry
//! (`solids.rs`: the tree of solids, and which crossings of their surfaces
//! bound the combined solid) is resolved per sample at the end of a
//! bucket.
//!
//! Imports go down to `camera`, `output` (which output variables to
//! carry), `rng` and the primitives' trim curves, never to the pipeline;
//! within the folder, `grid` uses `blur`, `filter` uses `samples`, and
//! `sampler` uses `blur`, `samples`, `grid` and `solids`; `blur`, `samples`
//! and `solids` use nothing of the hider's.

pub(crate) mod blur;
pub(crate) mod filter;
pub(crate) mod grid;
pub(crate) mod sampler;
pub(crate) mod samples;
pub(crate) mod solids;
