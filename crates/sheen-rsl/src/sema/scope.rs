//! Lexical scopes as an append-only tree, so that a function body inlined at
//! a call site sees exactly the names that were visible where the function
//! was defined (and not ones declared later or at the call site).

use super::types::Ty;
use crate::ast;
use crate::ir::Reg;
use sheen_diag::Span;

pub(crate) type VarId = usize;
pub(crate) type FuncId = usize;
pub(crate) type ScopeId = usize;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum VarKind {
    Local,
    /// A shader parameter (read-only unless `output`) — or, for one that
    /// is not `output` but that the body assigns to (`copy`), the shader's
    /// private copy of it.
    Param {
        output: bool,
        copy: bool,
    },
    /// A function parameter bound to the caller's argument — or, for a
    /// parameter that is not `output` but that the body assigns to
    /// (`copy`), to a private copy of it.
    FuncParam {
        output: bool,
        copy: bool,
    },
    /// The declaration `extern T name;` — an alias of an outer variable.
    Extern,
    /// A global variable (`P`, `Ci`, …).
    Global(crate::ir::GlobalVar),
}

#[derive(Clone, Debug)]
pub(crate) struct VarInfo {
    pub name: String,
    pub ty: Ty,
    pub varying: bool,
    pub reg: Reg,
    pub kind: VarKind,
    pub span: Span,
    /// How many varying conditions enclosed the declaration.
    pub varying_depth: u32,
    pub used: bool,
    /// For an `extern` declaration or a by-reference parameter: the
    /// variable it stands for.
    pub alias_of: Option<VarId>,
    /// Declared as `= normalize(name)`: the call's span and `name` (for the
    /// "did you mean normalize(L)" hint).
    pub normalized: Option<(Span, String)>,
}

#[derive(Clone, Debug)]
pub(crate) enum Binding {
    Var(VarId),
    Func(FuncId),
}

/// Where a scope's parent chain continues, and how many of the parent's
/// names are visible from here.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Link {
    pub scope: ScopeId,
    pub visible: usize,
    /// The link crosses into an enclosing function or shader: names found
    /// beyond it are visible to `extern` declarations only.
    pub function_boundary: bool,
}

#[derive(Clone, Debug, Default)]
pub(crate) struct ScopeNode {
    pub parent: Option<Link>,
    pub names: Vec<(String, Binding)>,
}

/// A user function and the scope it was defined in.
#[derive(Clone, Debug)]
pub(crate) struct FuncInfo<'a> {
    pub def: &'a ast::FunctionDef,
    pub defined_in: Link,
}

/// The result of a name lookup.
pub(crate) struct Found {
    pub binding: Binding,
    /// The name belongs to an enclosing function or shader.
    pub beyond_function: bool,
}

#[derive(Default)]
pub(crate) struct Scopes {
    pub nodes: Vec<ScopeNode>,
}

impl Scopes {
    pub(crate) fn new_scope(&mut self, parent: Option<Link>) -> ScopeId {
        self.nodes.push(ScopeNode { parent, names: vec![] });
        self.nodes.len() - 1
    }

    /// A link to `scope` as it is now (its names so far visible).
    pub(crate) fn link_to(&self, scope: ScopeId, function_boundary: bool) -> Link {
        Link { scope, visible: self.nodes[scope].names.len(), function_boundary }
    }

    pub(crate) fn declare(&mut self, scope: ScopeId, name: &str, b: Binding) {
        self.nodes[scope].names.push((name.to_string(), b));
    }

    /// The binding declared in `scope` itself (not its parents).
    pub(crate) fn local(&self, scope: ScopeId, name: &str) -> Option<&Binding> {
        self.nodes[scope].names.iter().rev().find(|(n, _)| n == name).map(|(_, b)| b)
    }

    /// Innermost binding of `name` visible from `scope`, optionally only
    /// functions.
    pub(crate) fn lookup(&self, scope: ScopeId, name: &str, funcs_only: bool) -> Option<Found> {
        let mut node = scope;
        let mut visible = self.nodes[scope].names.len();
        let mut beyond = false;
        loop {
            let n = &self.nodes[node];
            for (nm, b) in n.names[..visible.min(n.names.len())].iter().rev() {
                if nm == name && (!funcs_only || matches!(b, Binding::Func(_))) {
                    return Some(Found { binding: b.clone(), beyond_function: beyond });
                }
            }
            let link = n.parent?;
            beyond |= link.function_boundary;
            node = link.scope;
            visible = link.visible;
        }
    }

    /// Every function visible from `scope` with this name, innermost first.
    pub(crate) fn functions(&self, scope: ScopeId, name: &str) -> Vec<FuncId> {
        let mut out = vec![];
        let mut node = scope;
        let mut visible = self.nodes[scope].names.len();
        loop {
            let n = &self.nodes[node];
            for (nm, b) in n.names[..visible.min(n.names.len())].iter().rev() {
                if let (true, Binding::Func(f)) = (nm == name, b) {
                    out.push(*f);
                }
            }
            match n.parent {
                Some(link) => {
                    node = link.scope;
                    visible = link.visible;
                }
                None => return out,
            }
        }
    }

    /// Every variable name visible from `scope` (for "did you mean").
    pub(crate) fn visible_names(&self, scope: ScopeId) -> Vec<String> {
        self.visible(scope, |_| true)
    }

    /// The names of the functions visible from `scope`.
    pub(crate) fn visible_functions(&self, scope: ScopeId) -> Vec<String> {
        self.visible(scope, |b| matches!(b, Binding::Func(_)))
    }

    fn visible(&self, scope: ScopeId, keep: impl Fn(&Binding) -> bool) -> Vec<String> {
        let mut out = vec![];
        let mut node = scope;
        let mut visible = self.nodes[scope].names.len();
        loop {
            let n = &self.nodes[node];
            for (nm, b) in &n.names[..visible.min(n.names.len())] {
                if keep(b) {
                    out.push(nm.clone());
                }
            }
            match n.parent {
                Some(link) => {
                    node = link.scope;
                    visible = link.visible;
                }
                None => return out,
            }
        }
    }
}

/// Levenshtein distance, for "did you mean" suggestions.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for j in 0..b.len() {
            let cur = row[j + 1];
            row[j + 1] = if ca == b[j] { prev } else { 1 + prev.min(row[j]).min(row[j + 1]) };
            prev = cur;
        }
    }
    row[b.len()]
}

/// The candidates close enough to `name` to suggest, best first.
pub(crate) fn suggestions(name: &str, candidates: impl IntoIterator<Item = String>) -> Vec<String> {
    // Any one-letter name is one edit from every other: only a difference
    // of case (`p` for `P`) is a likely slip there.
    if name.chars().count() == 1 {
        let mut v: Vec<String> =
            candidates.into_iter().filter(|c| c != name && c.eq_ignore_ascii_case(name)).collect();
        v.sort();
        v.dedup();
        return v;
    }
    let limit = match name.chars().count() {
        0..=2 => 1,
        3..=5 => 2,
        _ => 3,
    };
    let mut v: Vec<(usize, String)> = candidates
        .into_iter()
        .filter(|c| c != name)
        .map(|c| (edit_distance(name, &c), c))
        .filter(|(d, _)| *d <= limit)
        .collect();
    v.sort();
    v.dedup_by(|a, b| a.1 == b.1);
    v.into_iter().map(|(_, c)| c).take(3).collect()
}

#[cfg(test)]
mod tests {
    use super::suggestions;

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn a_one_letter_name_is_only_matched_by_its_other_case() {
        let globals = names(&["P", "N", "I", "E", "s", "t", "Cs"]);
        assert_eq!(suggestions("y", globals.clone()), Vec::<String>::new());
        assert_eq!(suggestions("p", globals.clone()), ["P"]);
        assert_eq!(suggestions("S", globals), ["s"]);
    }

    #[test]
    fn longer_names_are_matched_by_edit_distance() {
        let known = names(&["normalize", "noise", "Kd", "Ks", "roughness"]);
        assert_eq!(suggestions("normalise", known.clone()), ["normalize"]);
        assert_eq!(suggestions("Kx", known.clone()), ["Kd", "Ks"]);
        assert_eq!(suggestions("ruffness", known), ["roughness"]);
    }
}
