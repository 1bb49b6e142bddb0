//! `SolidBegin` / `SolidEnd` (RI 3.2 §5.9, rib.md §8.13): the tree of
//! solids the frame hands on ([`Frame::solids`]), which "primitive" solid
//! each surface bounds, and the checks a RenderMan user needs told: an
//! unknown operation, a solid inside a "primitive" one, a surface directly
//! in a "union", "intersection" or "difference" (which holds solids, not
//! surfaces), a difference with nothing to subtract, and a primitive solid
//! whose surfaces do not enclose a volume (`closure.rs`).
//!
//! The operands after the first of a "difference" are subtracted, and the
//! specification reverses their orientation: their surfaces bound the
//! result from the other side. Each surface's normals are flipped once for
//! every such subtraction it is under (twice is none), as if a
//! `ReverseOrientation` had been given; the hider decides inside and
//! outside by counting crossings, never by the normals, so this changes
//! only what the shaders see.

use crate::frame::{Geometry, Solid, SolidOperation};
use crate::scene::{BlockKind, Scene};
use sheen_diag::{Diagnostic, Reporter, Span};
use sheen_rib::Loc;

/// What the scene keeps of each solid while the world is read, beside its
/// [`Solid`] in the frame.
#[derive(Default)]
pub(crate) struct SolidBook {
    /// Solids begun directly inside it so far.
    children: u32,
    /// Its surfaces bound the result from the other side (an odd number of
    /// subtractions above it).
    reversed: bool,
    /// A surface directly in it (not in a "primitive" solid) was reported.
    loose_reported: bool,
    /// Its surfaces: indices into the frame's primitives.
    pub primitives: Vec<usize>,
}

impl Scene<'_> {
    /// `SolidBegin operation`.
    pub(crate) fn begin_solid(&mut self, operation: &str, at: Loc) {
        let op = match SolidOperation::named(operation) {
            Some(op) => op,
            None => {
                self.error(
                    format!(
                        "unknown solid operation `{operation}`; expected \"primitive\", \"union\", \"intersection\" or \"difference\" (it is taken as \"union\")"
                    ),
                    at.arg(0),
                );
                SolidOperation::Union
            }
        };
        self.begin(BlockKind::Solid, at.request);
        let parent = self.state.solid;
        let Some(world) = &mut self.world else { return };
        if let Some(p) = parent {
            let outer = &world.frame.solids[p as usize];
            if outer.operation == SolidOperation::Primitive {
                let mut d = Diagnostic::warning(
                    "`SolidBegin` inside a \"primitive\" solid, which holds surfaces only: the surfaces in this block are taken as surfaces of that primitive solid",
                )
                .at(at.request);
                if let Some(span) = outer.source {
                    d = d.with_secondary(span, "the primitive solid begins here");
                }
                self.reporter.report(d);
                return;
            }
        }
        let reversed = parent.is_some_and(|p| {
            let (outer, book) = (&world.frame.solids[p as usize], &mut world.solids[p as usize]);
            book.children += 1;
            book.reversed ^ (outer.operation == SolidOperation::Difference && book.children > 1)
        });
        let index = world.frame.solids.len() as u32;
        world.frame.solids.push(Solid { operation: op, parent, source: Some(at.request) });
        world.solids.push(SolidBook { reversed, ..SolidBook::default() });
        self.state.solid = Some(index);
    }

    /// A solid block is closed (by its `SolidEnd` or by a block around it):
    /// what can be said of it only once it is whole.
    pub(crate) fn solid_closed(&mut self, index: u32) {
        let Some(world) = &self.world else { return };
        let (solid, book) = (&world.frame.solids[index as usize], &world.solids[index as usize]);
        let Some(span) = solid.source else { return };
        let name = solid.operation.name();
        match solid.operation {
            SolidOperation::Primitive => self.check_closed(index),
            SolidOperation::Difference if book.children == 1 => self.warn(
                "this \"difference\" has one solid and nothing to subtract from it: it is that solid",
                span,
            ),
            _ if book.children == 0 && !book.loose_reported => {
                self.warn(format!("this \"{name}\" solid holds no solids, so it is empty"), span)
            }
            _ => {}
        }
    }

    /// The "primitive" solid a primitive about to be added bounds, and
    /// whether its orientation is reversed by a subtraction; a surface
    /// directly in another kind of solid is reported (once per solid) and
    /// bounds nothing.
    pub(crate) fn solid_of_new_primitive(
        &mut self,
        geometry: &Geometry,
        source: Span,
    ) -> (Option<u32>, bool) {
        let Some(index) = self.state.solid else { return (None, false) };
        let Some(world) = &mut self.world else { return (None, false) };
        let (solid, book) = (&world.frame.solids[index as usize], &mut world.solids[index as usize]);
        if solid.operation == SolidOperation::Primitive {
            book.primitives.push(world.frame.primitives.len());
            return (Some(index), book.reversed);
        }
        if std::mem::replace(&mut book.loose_reported, true) {
            return (None, false);
        }
        let name = solid.operation.name();
        let mut d = Diagnostic::warning(format!(
            "`{}` directly in a \"{name}\" solid is not part of it: a \"{name}\" combines solids, and surfaces belong in a \"primitive\" solid; it renders as a plain surface",
            geometry.request_name()
        ))
        .at(source)
        .with_note("later surfaces directly in this solid are treated the same without a warning");
        if let Some(span) = solid.source {
            d = d.with_secondary(span, format!("the \"{name}\" solid begins here"));
        }
        self.reporter.report(d);
        (None, false)
    }
}
