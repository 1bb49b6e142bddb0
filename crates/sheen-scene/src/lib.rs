//! The RenderMan Interface state machine.
//!
//! In: RenderMan Interface requests, as calls on [`sheen_rib::Ri`] (the RIB
//! reader makes them). Out: one [`Frame`] per `WorldEnd`, handed to a
//! [`FrameSink`] — the options frozen at `WorldBegin`, the camera, the
//! lights, and every primitive of rib.md §8 as a [`Geometry`] record with
//! its shared [`Attributes`], object→world matrix (with its time keys when
//! it moves) and orientation. Shaders are found by name along the shader
//! search path (the standard ones are built in, [`stdlib`]) and compiled
//! once each through a [`ShaderLoader`]; their parameter lists are checked
//! against the compiled parameters. Objects, inline archives, archive files
//! and procedurals are read in place through the reader's
//! [`sheen_rib::Include`]; the `MakeTexture` family goes to a
//! [`Resources`].
//!
//! Guarantees: the graphics state follows rib.md §2–§10 (block saves and
//! restores, transforms premultiplied onto the CTM, orientation tracking
//! handedness, motion keys combined with the transforms around them);
//! every misuse — unbalanced blocks, options in the world, missing files,
//! wrong value counts, arguments that disagree — is one diagnostic with the
//! request's location, and the scene carries on as RenderMan would. Nothing
//! here prints, panics or renders.

mod area_lights;
mod attributes;
mod closure;
mod cond;
mod coshaders;
pub mod frame;
mod geometry;
mod include;
mod layers;
mod motion;
mod options;
pub mod plugins;
mod primvars;
mod scene;
mod shaders;
mod solids;
pub mod stdlib;
mod teapot;
mod transforms;

pub use frame::*;
pub use primvars::ClassCounts;
pub use scene::{FrameSink, Resources, Scene};
pub use shaders::{
    expand_search_path, expand_search_path_with, expand_variables, split_search_path, FileShaderLoader,
    LoadError, ShaderLoader, ShaderSource,
};
pub use transforms::SpacesNow;
