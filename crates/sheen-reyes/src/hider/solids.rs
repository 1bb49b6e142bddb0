//! Constructive solid geometry in the hider (RI 3.2 §5.9, rsl2.md §7): the
//! tree of the frame's solids, and which of a sample's crossings of their
//! surfaces bound the combined solid.
//!
//! A sample keeps every crossing of a solid's surface along its ray
//! (nothing hides them while sampling: whether a crossing is seen depends
//! on the ones before it). At the end of the bucket they are sorted front
//! to back and walked: each crossing toggles its "primitive" solid between
//! outside and inside, and it is kept — it becomes an ordinary visible
//! point — exactly when it changes whether the sample is inside its whole
//! tree of solids. So the visible surface is the first boundary of the
//! combined solid, shaded by the surface that bounds it there (the wall of
//! a hole is the surface of the solid subtracted).
//!
//! Inside and outside are counted, never read from the normals: every
//! crossing toggles (as Aqsis does), which keeps a solid right whatever the
//! orientation its surfaces were given. Where the eye starts is also
//! counted: a solid crossed an odd number of times along the sample's ray
//! holds the eye (a closed surface is crossed an even number of times from
//! outside), as when the camera or the near clipping plane is inside it.

use sheen_scene::{Solid, SolidOperation};

/// The frame's solids as a tree, in the frame's order: a solid's
/// descendants follow it without a gap.
pub(crate) struct SolidTree {
    nodes: Vec<Node>,
}

struct Node {
    operation: SolidOperation,
    /// The outermost solid it is in (itself at the top).
    root: u32,
    /// One past its last descendant.
    end: u32,
    /// The solids directly inside it, in order (the first is what a
    /// difference subtracts from).
    children: Vec<u32>,
}

/// Memory for resolving samples, reused from sample to sample.
#[derive(Default)]
pub(crate) struct SolidWork {
    /// Per solid: inside (primitive solids), and the value of each solid
    /// during an evaluation.
    inside: Vec<bool>,
    value: Vec<bool>,
    /// Per solid at the top: whether the sample is inside it now.
    root_inside: Vec<bool>,
}

impl SolidTree {
    /// The tree of `solids` (parents before children, as the scene lists
    /// them); `None` when there are none.
    pub(crate) fn new(solids: &[Solid]) -> Option<SolidTree> {
        if solids.is_empty() {
            return None;
        }
        let n = solids.len();
        let mut nodes: Vec<Node> = solids
            .iter()
            .enumerate()
            .map(|(i, s)| Node {
                operation: s.operation,
                root: i as u32,
                end: i as u32 + 1,
                children: vec![],
            })
            .collect();
        for (i, s) in solids.iter().enumerate() {
            // The scene only ever names an earlier solid as a parent.
            if let Some(p) = s.parent.filter(|&p| (p as usize) < i) {
                nodes[p as usize].children.push(i as u32);
                nodes[i].root = nodes[p as usize].root;
            }
        }
        // Each solid's end is past its last child's end; children come
        // after their parents, so one pass from the back settles them.
        for i in (0..n).rev() {
            if let Some(&last) = nodes[i].children.last() {
                nodes[i].end = nodes[last as usize].end;
            }
        }
        Some(SolidTree { nodes })
    }

    /// The solid whose crossings a surface of primitive solid `solid`
    /// makes, or `None` when it is not combined with anything (a
    /// "primitive" solid at the top is its surfaces alone, which the hider
    /// draws as plain surfaces).
    pub(crate) fn member(&self, solid: Option<u32>) -> Option<u32> {
        let s = solid?;
        let node = self.nodes.get(s as usize)?;
        (node.operation == SolidOperation::Primitive && node.root != s).then_some(s)
    }

    /// Of the crossings of one sample, front to back, each of the
    /// primitive solid `leaves[k]`, sets `keep[k]` for those that bound the
    /// combined solid: where crossing it changes whether the sample is
    /// inside the tree of solids the crossing belongs to.
    pub(crate) fn visible(&self, leaves: &[u32], keep: &mut Vec<bool>, work: &mut SolidWork) {
        let n = self.nodes.len();
        if work.inside.len() != n {
            work.inside = vec![false; n];
            work.value = vec![false; n];
            work.root_inside = vec![false; n];
        }
        keep.clear();
        // Where the eye is: inside a solid crossed an odd number of times.
        for &leaf in leaves {
            work.inside[leaf as usize] ^= true;
        }
        for &leaf in leaves {
            let root = self.nodes[leaf as usize].root;
            work.root_inside[root as usize] = self.evaluate(root, work);
        }
        for &leaf in leaves {
            work.inside[leaf as usize] ^= true;
            let root = self.nodes[leaf as usize].root;
            let now = self.evaluate(root, work);
            keep.push(now != work.root_inside[root as usize]);
            work.root_inside[root as usize] = now;
        }
        // Crossed an even number of times more, each is back where it
        // started: clear them for the next sample.
        for &leaf in leaves {
            work.inside[leaf as usize] = false;
        }
    }

    /// Whether the sample is inside solid `root` (and all below it, from
    /// the bottom up) given where it is for each primitive solid.
    fn evaluate(&self, root: u32, work: &mut SolidWork) -> bool {
        let node = &self.nodes[root as usize];
        for i in (root..node.end).rev() {
            let node = &self.nodes[i as usize];
            let value = &work.value;
            let child = |c: &u32| value[*c as usize];
            let v = match node.operation {
                SolidOperation::Primitive => work.inside[i as usize],
                SolidOperation::Union => node.children.iter().any(child),
                SolidOperation::Intersection => !node.children.is_empty() && node.children.iter().all(child),
                SolidOperation::Difference => match node.children.split_first() {
                    Some((first, rest)) => child(first) && !rest.iter().any(child),
                    None => false,
                },
            };
            work.value[i as usize] = v;
        }
        work.value[root as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use SolidOperation::*;

    fn tree(list: &[(SolidOperation, Option<u32>)]) -> SolidTree {
        let solids: Vec<Solid> =
            list.iter().map(|&(operation, parent)| Solid { operation, parent, source: None }).collect();
        SolidTree::new(&solids).unwrap()
    }

    fn kept(t: &SolidTree, leaves: &[u32]) -> Vec<bool> {
        let (mut keep, mut work) = (vec![], SolidWork::default());
        t.visible(leaves, &mut keep, &mut work);
        keep
    }

    /// A ray through A then B, overlapping: A in, B in, A out, B out.
    #[test]
    fn each_operation_keeps_the_boundary_of_its_result() {
        let ray = [1, 2, 1, 2];
        let of = |op| tree(&[(op, None), (Primitive, Some(0)), (Primitive, Some(0))]);
        assert_eq!(kept(&of(Union), &ray), [true, false, false, true]);
        assert_eq!(kept(&of(Intersection), &ray), [false, true, true, false]);
        assert_eq!(kept(&of(Difference), &ray), [true, true, false, false]);
    }

    /// (A − B) ∪ C, nested, with the eye inside C (C crossed once).
    #[test]
    fn nested_solids_and_an_eye_inside_one() {
        let t = tree(&[
            (Union, None),
            (Difference, Some(0)),
            (Primitive, Some(1)),
            (Primitive, Some(1)),
            (Primitive, Some(0)),
        ]);
        // Leaving C first (the eye is in it), then A in, B in, B out, A out.
        assert_eq!(kept(&t, &[4, 2, 3, 3, 2]), [true, true, true, true, true]);
        // Without C: A in, B in, B out, A out: all four bound A − B.
        assert_eq!(kept(&t, &[2, 3, 3, 2]), [true, true, true, true]);
        // B around A: nothing of A − B.
        assert_eq!(kept(&t, &[3, 2, 2, 3]), [false, false, false, false]);
        // A primitive solid at the top bounds only itself.
        assert_eq!(t.member(Some(4)), Some(4));
        let single = tree(&[(Primitive, None)]);
        assert_eq!(single.member(Some(0)), None);
    }
}
