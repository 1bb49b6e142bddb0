//! The `sheen` command line's library face: what the front ends share
//! (display drivers, the texture maker, render settings, [`RenderSink`])
//! lives in `sheen-front`, a crate of its own so that the C library
//! (`sheen-ri`) can use it and this binary can link that library in (to
//! export the RI's C symbols to `Procedural "DynamicLoad"` plug-ins); it is
//! re-exported here under its old paths. The live look-dev server of
//! `sheen serve` (`serve`) lives here.

pub mod serve;

pub use sheen_front::*;
