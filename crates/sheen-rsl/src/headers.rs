//! The standard headers built into the compiler, found by `#include` after
//! the including file's directory and the `-I` directories (so a user's
//! own file of the same name wins). One entry per header in shaders/.

/// (name, text) of every standard header.
pub const STANDARD_HEADERS: &[(&str, &str)] = &[
    ("displace.h", include_str!("../../../shaders/displace.h")),
    ("filterwidth.h", include_str!("../../../shaders/filterwidth.h")),
    ("illumination.h", include_str!("../../../shaders/illumination.h")),
    ("locillum.h", include_str!("../../../shaders/locillum.h")),
    ("material.h", include_str!("../../../shaders/material.h")),
    ("normals.h", include_str!("../../../shaders/normals.h")),
    ("noises.h", include_str!("../../../shaders/noises.h")),
    ("patterns.h", include_str!("../../../shaders/patterns.h")),
    ("project.h", include_str!("../../../shaders/project.h")),
    ("pshad.h", include_str!("../../../shaders/pshad.h")),
    ("rayserver.h", include_str!("../../../shaders/rayserver.h")),
    ("raysphere.h", include_str!("../../../shaders/raysphere.h")),
    ("reflections.h", include_str!("../../../shaders/reflections.h")),
    ("rmannotes.h", include_str!("../../../shaders/rmannotes.h")),
    // RManNotes was distributed as a .sl file to be included.
    ("rmannotes.sl", include_str!("../../../shaders/rmannotes.h")),
];

/// The text of the standard header called `name`, if there is one.
pub fn standard_header(name: &str) -> Option<&'static str> {
    STANDARD_HEADERS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}
