//! The RenderMan Shading Language compiler.
//!
//! In: `.sl` source text registered in a [`SourceMap`], plus include
//! directories and predefined macros. Out: a [`ShaderProgram`] — the shader's
//! name, kind and parameters, and its flat, typed [`ir::Code`] for the
//! interpreter in `sheen-shade` — or diagnostics that point at the exact
//! place in the original file (through `#include` and macros). The compiler
//! never panics on bad input and reports one mistake once.

pub mod ast;
pub mod builtins;
mod cache;
mod headers;
pub mod ir;
mod layers;
mod program;
mod sema;
mod syntax;

pub use cache::ShaderCache;
pub use headers::{standard_header, STANDARD_HEADERS};
pub use layers::{connection_mismatch, link_layers, Connection, LayerVar, LayerVarInfo, Mismatch};
pub use program::{ParamInfo, ParamOverride, ParamValue, ShaderProgram, Type, ValueType};
pub use sheen_diag::{Diagnostic, Diagnostics, FileId, SourceMap, Span};

use std::path::PathBuf;
use std::sync::Arc;

/// What the preprocessor and compiler need besides the file itself.
#[derive(Clone, Debug, Default)]
pub struct CompileOptions {
    /// `-I` directories, searched after the including file's directory.
    pub include_dirs: Vec<PathBuf>,
    /// `-D` macros: name and replacement text ("1" when none was given).
    pub defines: Vec<(String, String)>,
}

/// Parses one file (preprocessing it first) into a syntax tree.
///
/// Never fails: a broken file gives a tree with `Error` nodes and one
/// diagnostic per mistake. Included files are read from disk and registered
/// in `map`; the macro `SHEEN` is predefined as `1`.
pub fn parse(map: &SourceMap, file: FileId, opts: &CompileOptions) -> (ast::File, Diagnostics) {
    syntax::parse_file(map, file, opts)
}

/// Compiles the shader defined in `file`. `None` when there were errors
/// (or no shader: a file of functions only). See [`ShaderCache`] to keep
/// compiled programs between compilations.
pub fn compile(
    map: &SourceMap,
    file: FileId,
    opts: &CompileOptions,
) -> (Option<Arc<ShaderProgram>>, Diagnostics) {
    let mut diags = Diagnostics::new();
    let pp = syntax::preprocess(map, file, opts, &mut diags);
    compile_preprocessed(map, file, &pp, diags)
}

/// Checks a file that need not define a shader — a header, or a library
/// of functions an editor has open: every problem [`compile`] reports but
/// that one.
pub fn check_functions(map: &SourceMap, file: FileId, opts: &CompileOptions) -> Diagnostics {
    let mut diags = Diagnostics::new();
    let pp = syntax::preprocess(map, file, opts, &mut diags);
    checked(map, &pp, diags).1
}

/// Parses and checks the preprocessed tokens of `file` (`diags` holds the
/// preprocessor's diagnostics).
pub(crate) fn compile_preprocessed(
    map: &SourceMap,
    file: FileId,
    pp: &syntax::Preprocessed,
    diags: Diagnostics,
) -> (Option<Arc<ShaderProgram>>, Diagnostics) {
    let (program, mut diags) = checked(map, pp, diags);
    if diags.has_errors() {
        return (None, diags);
    }
    if program.is_none() {
        // Else a renderer asked for it could only say "has errors".
        diags.push(
            Diagnostic::error(
                "this file defines no shader: no `surface`, `displacement`, `light`, `volume`, `imager` \
                 or `transformation` definition is left after preprocessing",
            )
            .at(Span::new(file, 0, 0)),
        );
    }
    (program.map(Arc::new), diags)
}

/// Parses and checks the preprocessed tokens: the shader the file defines,
/// if any, and every diagnostic in reading order.
fn checked(
    map: &SourceMap,
    pp: &syntax::Preprocessed,
    mut diags: Diagnostics,
) -> (Option<ShaderProgram>, Diagnostics) {
    // What a missing header declares would be reported at every use (one
    // forgotten `-I` gave 14 errors); like a C compiler, stop here.
    if pp.missing_include {
        syntax::add_include_notes(map, pp, &mut diags.list);
        return (None, diags);
    }
    let ast = syntax::parse_preprocessed(map, pp, &mut diags);
    let (program, mut checked) =
        sema::compile_file(map, &ast, pp.included_from.keys().copied().collect(), pp.macro_names.clone());
    syntax::add_include_notes(map, pp, &mut checked.list);
    diags.extend(checked);
    // In reading order: parse and type errors interleaved by position.
    diags
        .list
        .sort_by_key(|d| d.primary.as_ref().map(|(s, _)| (s.file, s.start)).unwrap_or((FileId(u32::MAX), 0)));
    (program, diags)
}
