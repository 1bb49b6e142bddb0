//! The RenderMan Interface 3.2 for C programs: `ri.h` and `libsheen_ri`.
//!
//! In: calls of the C procedures `ri.h` declares (`RiBegin`, `RiSphere`,
//! `RiSphereV`, …), from a C program linked against this crate's `cdylib`
//! or `staticlib`. Out: with `RiBegin(RI_NULL)`, rendered images, written
//! by the same reader, scene, renderer and display drivers `sheen render`
//! uses; with `RiBegin("file.rib")`, that RIB file, written by Sheen's RIB
//! writer (what `sheen rib --format` reads back unchanged).
//!
//! How a call travels: each procedure turns its C arguments into typed
//! values (`params.rs` computes every parameter's value count from the
//! token's declaration and the primitive's class counts before reading the
//! C array), the RIB writer writes the request as one line of RIB, and that
//! line is either appended to the output file or read, as a source of its
//! own named `<Ri call N>`, by one `sheen_rib::Reader` into one
//! `sheen_scene::Scene` (`state.rs`). Problems therefore carry a location
//! and show the call as RIB. The variadic forms (`RiSphere(…, RI_NULL)`)
//! are C functions in `include/ri.h` itself, compiled into the calling
//! program: they collect the pairs and call the `V` form here. (A Rust
//! `cdylib` exports only the symbols Rust defines, so C compiled into the
//! library could not be called through the shared library.)
//!
//! Calls from a compiled procedural that a scene is running (a `Procedural
//! "DynamicLoad"` plug-in's `Subdivide`, in `sheen render` or in a program
//! using this library) go to that scene instead, read in place
//! (`sheen_scene::plugins`), their problems reported at its `Procedural`.
//!
//! Guarantees: no call panics across the C boundary (each is run under
//! `catch_unwind`) or exits the process; a call before `RiBegin`, an
//! unknown token, a NULL where a value is needed, a negative count, each is
//! one message through the error handler (`RiErrorHandler`: `RiErrorPrint`
//! prints to standard error, `RiErrorAbort` prints and ignores the rest of
//! the context, `RiErrorIgnore` says nothing, a program's own handler gets
//! code, severity and message), and the call is skipped or its bad
//! parameter dropped. What C cannot tell — a parameter list without its
//! `RI_NULL`, an array shorter than its declaration says — is undefined
//! behaviour, as with every RenderMan library. A context belongs to the
//! thread that began it.

mod api;
mod params;
mod spaces;
mod state;
mod tokens;

pub use api::*;
/// The interface's contexts for Rust callers (the Python module): RIB
/// requests sent as text to a rendering context or a RIB file.
pub use state::{Context, Memory, Problem, RIE_ERROR, RIE_INFO, RIE_SEVERE, RIE_WARNING};
pub use tokens::*;
