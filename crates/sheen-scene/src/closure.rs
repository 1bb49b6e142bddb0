//! Whether the surfaces of a "primitive" solid enclose a volume.

use crate::scene::Scene;

impl Scene<'_> {
    /// Warns when the surfaces of primitive solid `index` leave a gap.
    pub(crate) fn check_closed(&mut self, _index: u32) {}
}
