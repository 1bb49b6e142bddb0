//! RIB's `Shader "name" "handle" params…` (PRMan 13.5+, rsl2.md §4.1): a
//! co-shader instance with no pipeline role of its own, bound to the
//! current attribute state (so `AttributeEnd` takes it away again), its
//! "shader" space the CTM at the request. Surfaces, lights and other
//! co-shaders of the primitives declared after it find it by its handle
//! (`getshader("handle")`) or among all of them (`getshaders()`), in the
//! order they were declared; a later `Shader` with a handle already in
//! scope replaces that co-shader in its place.

use crate::scene::Scene;
use sheen_rib::{Arg, GenericRequest};
use sheen_rsl::ast::ShaderKind;

impl Scene<'_> {
    pub(crate) fn shader_request(&mut self, r: &GenericRequest) {
        if !self.attribute_sample("Shader", r.loc) {
            return;
        }
        let name = match r.args.first() {
            Some(Arg::Str(s)) => s.as_str(),
            _ => "",
        };
        let handle = match r.args.get(1) {
            Some(Arg::Str(s)) => s.clone(),
            Some(Arg::Int(i)) => i.to_string(),
            _ => String::new(),
        };
        if name.is_empty() {
            self.error("`Shader` needs the name of the co-shader to instantiate; ignoring it", r.loc.arg(0));
            return;
        }
        if handle.is_empty() {
            self.error(
                "`Shader` needs a handle, the name shaders find the co-shader by (`getshader(\"handle\")`); \
                 ignoring it",
                r.loc.arg(1),
            );
            return;
        }
        // Any kind of shader can serve as a co-shader.
        let Some(instance) = self.shader("Shader", ShaderKind::Surface, name, r.params, r.loc) else {
            return;
        };
        let list = &mut self.attrs().coshaders;
        match list.iter_mut().find(|(h, _)| *h == handle) {
            Some(slot) => slot.1 = instance,
            None => list.push((handle, instance)),
        }
    }
}
