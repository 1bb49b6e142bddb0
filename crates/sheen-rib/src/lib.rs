//! The RIB reader: RenderMan Interface Bytestream in, typed calls on an
//! [`Ri`] out.
//!
//! In: the bytes of a RIB file or stream — ASCII (rib.md §1), the binary
//! encoding (§1.1) mixed freely with it, and either gzip-compressed
//! (detected by its magic bytes and inflated). Out: one
//! [`Ri`] method call per request, in stream order, with positional
//! arguments checked against the request's shape (rib.md §12) and the
//! parameter list typed by inline declarations, `Declare` and the standard
//! tokens ([`ParamList`]). Every token keeps its [`Span`](sheen_diag::Span)
//! into the text registered in the [`SourceMap`].
//! The reader also steers the stream as its consumer asks: it records
//! `ObjectBegin`/`ArchiveBegin` blocks ([`Recording`]), holds back the
//! requests of conditional branches not taken, reads archives, recordings
//! and generated RIB in place through an [`Include`] (a cycle or runaway
//! nesting is reported and stopped), and applies `ErrorHandler`
//! ([`ErrorFilter`]).
//!
//! Guarantees: no input panics, hangs, or makes the reader allocate more
//! than the input holds. A mistake is one diagnostic (file:line:col, the
//! line, a caret, one sentence): a malformed request is reported once and
//! dropped, an unknown request is a warning, and reading goes on at the next
//! request keyword.

mod decl;
mod filter;
mod lexer;
mod params;
mod reader;
mod requests;
mod ri;
mod suggest;
mod writer;

pub use decl::{parse_declaration, standard_declaration, Decl, DeclSource, DeclType, Dictionary, VarClass};
pub use filter::ErrorFilter;
pub use params::{Param, ParamList, Values};
pub use reader::{CommentListener, Reader};
pub use ri::{
    Arg, BasisArg, BlobbyArgs, ErrorHandler, GenericRequest, Handle, Include, Loc, Make, NuPatchArgs,
    Recording, Ri, SubdivisionArgs, TrimCurveArgs,
};
pub use suggest::closest_name;
pub use writer::RibWriter;

use sheen_diag::{FileId, Reporter, SourceMap};
use std::path::Path;

/// Whether `word` names a RIB request (`WorldBegin`, `Sphere`, …).
pub fn is_request(word: &str) -> bool {
    requests::REQUESTS.iter().any(|d| d.name == word)
}

/// Reads one RIB file with a fresh [`Reader`]; `None` if it could not be
/// read (reported).
pub fn read_file(path: &Path, map: &SourceMap, ri: &mut dyn Ri, reporter: &dyn Reporter) -> Option<FileId> {
    Reader::new().read_file(path, map, ri, reporter)
}

/// Reads RIB from memory with a fresh [`Reader`] (standard input: the
/// caller reads it and passes the name `<stdin>`).
pub fn read_bytes(
    name: &str,
    bytes: &[u8],
    map: &SourceMap,
    ri: &mut dyn Ri,
    reporter: &dyn Reporter,
) -> FileId {
    Reader::new().read_bytes(name, bytes, map, ri, reporter)
}
