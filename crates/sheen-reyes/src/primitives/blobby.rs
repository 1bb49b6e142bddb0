//! `Blobby` (rib.md §8.11): the level set 0.5 of a field built from
//! ellipsoids, segment blobs and constants combined by the code's
//! operators, polygonized in object space.
//!
//! In: one `Blobby`'s code, floats and primitive variables, and how large
//! it looks (which sets the lattice's resolution). Out: one polygon mesh
//! (`mesh.rs`) whose vertices carry the field's outward gradient as their
//! normal, and varying and vertex values blended by each leaf's share of
//! the field there. Repelling planes (1003, which need depth maps) and
//! plugins (1004, and Aqsis's 9000) are not supported (warned, field 0).
//!
//! Polygonizing: the field is sampled on a lattice over the primitive's
//! bound, each lattice cube is cut into six tetrahedra along its main
//! diagonal (so that neighbouring cubes cut their shared faces alike and
//! the surface has no holes), and each tetrahedron the level set crosses
//! gives one or two triangles, wound so that their normals point out of
//! the blob. The lattice's cubes are about four micropolygons across where
//! the blob comes nearest the eye (within 8 to 128 along its longest
//! side). Vertices shared by neighbouring tetrahedra are shared by their
//! triangles.
//!
//! Cost: an ellipsoid's or segment's field is 0 outside its bound, so the
//! lattice is cut into bins of `BIN_CUBES`³ cubes (larger when leaves are
//! so large that filing them would take much memory), each leaf is filed in
//! the bins its bound reaches, and each bin gets its own program
//! (`Program`): the results that can be non-zero somewhere in the bin, in
//! code order — its leaves, the results that can be non-zero anywhere
//! (constants and operators over them), and the operators over any of
//! those. A point then costs the leaves that reach its bin, not all of
//! them. A sum leaves out the operands that are not there (each adds
//! exactly 0, and the others keep their order); every other operator
//! reads them as 0, as the whole code would, so products, minima and
//! the rest keep their meaning. The values are the whole code's, bit for
//! bit, but for the sign of a zero. A vertex's leaf shares (of only the
//! leaves whose field there is positive) blend its varying values as it
//! is reached and are not kept.

use crate::dice::scale::Scale;
use crate::dice::surface::Surface;
use crate::dice::vars::{Class, Counts, Spaces, Target, Var, Vars};
use crate::primitives::mesh::{FaceProblems, Faces, Mesh, MeshPiece};
use sheen_math::{Bound3, Matrix, Vec3};
use sheen_scene::PrimVars;
use sheen_shade::Global;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::ops::Range;

/// The field value of the surface.
const THRESHOLD: f32 = 0.5;
/// Lattice cubes along the bound's longest side, at least and at most.
const CELLS: (usize, usize) = (8, 128);
/// The lattice cube's side, in micropolygon sides on screen.
const CELL_SIDE: f32 = 4.0;
/// A bin's side, in lattice cubes: small enough that a bin's program
/// holds few more leaves than reach any one of its points, large enough
/// that making the program costs little beside running it on the bin's
/// points.
const BIN_CUBES: usize = 4;
/// Most times leaves are filed in bins, all told (4 bytes each): leaves
/// so large that they would be filed more often in bins of `BIN_CUBES`
/// are filed in larger bins (they reach most points of a bin anyway).
const MOST_FILINGS: usize = 1 << 23;
/// How far past its own cubes a bin's program holds, in lattice cubes:
/// the normal's differences look a quarter cube away from a vertex, and a
/// vertex's bin is found from its rounded position.
const BIN_REACH: f32 = 0.5;
/// Marks a result queued for the program being made (see `ProgramMaker`).
const QUEUED: u32 = u32::MAX;

/// One instruction's result: a leaf's field, or an operator over earlier
/// results.
#[derive(Clone, Debug)]
enum Node {
    Constant(f32),
    /// The unit sphere carried by `to_object`; `to_unit` its inverse.
    Ellipsoid {
        to_unit: Matrix,
        bound: Bound3,
    },
    /// A segment from `a` to `b` of `radius`, then carried by a matrix.
    Segment {
        a: Vec3,
        b: Vec3,
        radius: f32,
        to_unit: Matrix,
        bound: Bound3,
    },
    Zero,
    Add(Vec<usize>),
    Mul(Vec<usize>),
    Max(Vec<usize>),
    Min(Vec<usize>),
    /// First minus second.
    Sub([usize; 2]),
    /// First over second (0 where the second is 0).
    Div([usize; 2]),
    Neg([usize; 1]),
    Identity([usize; 1]),
}

impl Node {
    fn is_leaf(&self) -> bool {
        matches!(self, Node::Constant(_) | Node::Ellipsoid { .. } | Node::Segment { .. } | Node::Zero)
    }

    /// The earlier results this one reads, in order.
    fn operands(&self) -> &[usize] {
        match self {
            Node::Add(s) | Node::Mul(s) | Node::Max(s) | Node::Min(s) => s,
            Node::Sub(s) | Node::Div(s) => s,
            Node::Neg(s) | Node::Identity(s) => s,
            Node::Constant(_) | Node::Ellipsoid { .. } | Node::Segment { .. } | Node::Zero => &[],
        }
    }

    /// The box outside which a leaf's field is 0; `None` for constants and
    /// operators.
    fn leaf_bound(&self) -> Option<&Bound3> {
        match self {
            Node::Ellipsoid { bound, .. } | Node::Segment { bound, .. } => Some(bound),
            _ => None,
        }
    }
}

/// The program of a `Blobby`: its results in code order, which of them
/// are leaves, and what bins need to know to leave results out.
struct Field {
    nodes: Vec<Node>,
    /// The leaves' results, in code order.
    leaves: Vec<usize>,
    /// Per result, its number among the leaves (`u32::MAX` for operators).
    leaf_number: Vec<u32>,
    /// The results that can be non-zero however far from every leaf: the
    /// constants, empty products, maxima and minima, and operators over
    /// any of those. Every bin's program holds them.
    everywhere: Vec<u32>,
    /// Per result, the operators that read it: (operator, the operand's
    /// place among the operator's operands), an operand read twice
    /// listed twice.
    readers: Vec<Vec<(u32, u32)>>,
}

impl Field {
    /// Reads the code; `Err` says what is wrong with it.
    fn new(code: &[i32], floats: &[f32], problems: &mut Vec<String>) -> Result<Field, String> {
        let mut nodes = vec![];
        let mut leaves = vec![];
        let mut k = 0;
        let bad = || "has a code that does not read as instructions; it is skipped".to_string();
        let take = |k: &mut usize| -> Result<i32, String> {
            let v = *code.get(*k).ok_or_else(bad)?;
            *k += 1;
            Ok(v)
        };
        let float_run = |at: i32, n: usize| -> Result<&[f32], String> {
            let at = usize::try_from(at).map_err(|_| bad())?;
            floats.get(at..at + n).ok_or_else(|| {
                "has a code that reads floats past the end of its float list; it is skipped".to_string()
            })
        };
        let mut unsupported = false;
        while k < code.len() {
            let op = take(&mut k)?;
            let slot = |k: &mut usize, nodes: &Vec<Node>| -> Result<usize, String> {
                let s = usize::try_from(take(k)?).map_err(|_| bad())?;
                if s < nodes.len() {
                    Ok(s)
                } else {
                    Err("has a code whose operator refers to a later result; it is skipped".to_string())
                }
            };
            let node = match op {
                1000 => Node::Constant(float_run(take(&mut k)?, 1)?[0]),
                1001 => {
                    let m = Matrix::from_row_major(float_run(take(&mut k)?, 16)?.try_into().unwrap());
                    let to_unit = m
                        .inverse()
                        .ok_or("has an ellipsoid whose matrix cannot be inverted; it is skipped")?;
                    Node::Ellipsoid {
                        to_unit,
                        bound: Bound3::new(Vec3::splat(-1.0), Vec3::splat(1.0)).transformed(&m),
                    }
                }
                1002 => {
                    let f = float_run(take(&mut k)?, 23)?;
                    let (a, b, radius) = (Vec3::new(f[0], f[1], f[2]), Vec3::new(f[3], f[4], f[5]), f[6]);
                    let m = Matrix::from_row_major(f[7..23].try_into().unwrap());
                    let to_unit = m
                        .inverse()
                        .ok_or("has a segment blob whose matrix cannot be inverted; it is skipped")?;
                    let r = radius.abs();
                    let around = Bound3::new(a.min(b) - Vec3::splat(r), a.max(b) + Vec3::splat(r));
                    Node::Segment { a, b, radius, to_unit, bound: around.transformed(&m) }
                }
                1003 => {
                    take(&mut k)?;
                    take(&mut k)?;
                    unsupported = true;
                    Node::Zero
                }
                1004 => {
                    for _ in 0..5 {
                        take(&mut k)?;
                    }
                    unsupported = true;
                    Node::Zero
                }
                // Aqsis's plugin leaf: a count, then that many operands.
                9000 => {
                    let n = usize::try_from(take(&mut k)?).map_err(|_| bad())?;
                    for _ in 0..n {
                        take(&mut k)?;
                    }
                    unsupported = true;
                    Node::Zero
                }
                0..=3 => {
                    let count = usize::try_from(take(&mut k)?).map_err(|_| bad())?;
                    let slots = (0..count.min(code.len()))
                        .map(|_| slot(&mut k, &nodes))
                        .collect::<Result<Vec<_>, _>>()?;
                    match op {
                        0 => Node::Add(slots),
                        1 => Node::Mul(slots),
                        2 => Node::Max(slots),
                        _ => Node::Min(slots),
                    }
                }
                4 | 5 => {
                    let (a, b) = (slot(&mut k, &nodes)?, slot(&mut k, &nodes)?);
                    if op == 4 {
                        Node::Sub([a, b])
                    } else {
                        Node::Div([a, b])
                    }
                }
                6 => Node::Neg([slot(&mut k, &nodes)?]),
                7 => Node::Identity([slot(&mut k, &nodes)?]),
                other => {
                    return Err(format!("has the unknown instruction {other} in its code; it is skipped"))
                }
            };
            if node.is_leaf() {
                leaves.push(nodes.len());
            }
            nodes.push(node);
        }
        if unsupported {
            problems.push(
                "has repelling planes or plugin fields, which are not supported; they add nothing".into(),
            );
        }
        if nodes.is_empty() {
            return Err("has no instructions; it is skipped".into());
        }
        // Without an operator the leaves are summed.
        if nodes.len() == leaves.len() && leaves.len() > 1 {
            nodes.push(Node::Add(leaves.clone()));
        }
        Ok(Field::from_nodes(nodes, leaves))
    }

    /// The field of `nodes`, with what bins need worked out.
    fn from_nodes(nodes: Vec<Node>, leaves: Vec<usize>) -> Field {
        let mut leaf_number = vec![u32::MAX; nodes.len()];
        for (number, &l) in leaves.iter().enumerate() {
            leaf_number[l] = number as u32;
        }
        let mut is_everywhere = vec![false; nodes.len()];
        let mut readers = vec![vec![]; nodes.len()];
        for (n, node) in nodes.iter().enumerate() {
            is_everywhere[n] = match node {
                Node::Constant(_) => true,
                Node::Zero | Node::Ellipsoid { .. } | Node::Segment { .. } => false,
                // Empty, they are 1, −∞ and +∞.
                Node::Mul(s) | Node::Max(s) | Node::Min(s) if s.is_empty() => true,
                // A quotient is 0 wherever its divisor is.
                Node::Div([_, b]) => is_everywhere[*b],
                // An empty sum is 0; the others are 0 where all their
                // operands are.
                other => other.operands().iter().any(|&o| is_everywhere[o]),
            };
            for (place, &o) in node.operands().iter().enumerate() {
                readers[o].push((n as u32, place as u32));
            }
        }
        let everywhere = (0..nodes.len() as u32).filter(|&n| is_everywhere[n as usize]).collect();
        Field { nodes, leaves, leaf_number, everywhere, readers }
    }

    /// The object-space box outside which every leaf's field is 0.
    fn bound(&self) -> Bound3 {
        self.nodes.iter().filter_map(Node::leaf_bound).fold(Bound3::EMPTY, |b, leaf| b.union(leaf))
    }

    /// The field at `p` by `program`, with every step's result in
    /// `values` (slot 0 first, see `Program`).
    fn eval(&self, program: &Program, p: Vec3, values: &mut Vec<f32>) -> f32 {
        values.clear();
        values.push(0.0);
        let falloff = |r2: f32| if r2 < 1.0 { (1.0 - r2).powi(3) } else { 0.0 };
        for step in &program.steps {
            let slots = &program.operands[step.operands.start as usize..step.operands.end as usize];
            let operand = |k: usize| values[slots[k] as usize];
            let all = slots.iter().map(|&s| values[s as usize]);
            let v = match &self.nodes[step.node as usize] {
                Node::Constant(c) => *c,
                Node::Zero => 0.0,
                Node::Ellipsoid { to_unit, .. } => falloff(to_unit.transform_point(p).length_squared()),
                Node::Segment { a, b, radius, to_unit, .. } => {
                    let q = to_unit.transform_point(p);
                    let d = *b - *a;
                    let t = if d.length_squared() > 0.0 {
                        ((q - *a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    falloff(((q - (*a + d * t)) * (1.0 / radius)).length_squared())
                }
                Node::Add(_) => all.sum(),
                Node::Mul(_) => all.product(),
                Node::Max(_) => all.fold(f32::NEG_INFINITY, f32::max),
                Node::Min(_) => all.fold(f32::INFINITY, f32::min),
                Node::Sub(_) => operand(0) - operand(1),
                Node::Div(_) => {
                    if operand(1) != 0.0 {
                        operand(0) / operand(1)
                    } else {
                        0.0
                    }
                }
                Node::Neg(_) => -operand(0),
                Node::Identity(_) => operand(0),
            };
            values.push(v);
        }
        values[program.result as usize]
    }
}

/// Where the field is sampled: the points `origin + (i, j, k)·cell` for
/// i, j, k from 0 to `cubes` along x, y and z.
struct Lattice {
    origin: Vec3,
    cell: f32,
    cubes: [usize; 3],
}

impl Lattice {
    /// `cells` cubes along the longest side of `bound` (not empty), enough
    /// along the others to cover it.
    fn new(bound: &Bound3, cells: usize) -> Lattice {
        let size = bound.max - bound.min;
        let cell = size.x.max(size.y).max(size.z) / cells as f32;
        let cubes = [size.x, size.y, size.z].map(|s| ((s / cell).ceil() as usize).max(1));
        Lattice { origin: bound.min, cell, cubes }
    }

    /// Points along x, y and z.
    fn points(&self) -> [usize; 3] {
        self.cubes.map(|n| n + 1)
    }

    fn at(&self, i: usize, j: usize, k: usize) -> Vec3 {
        self.origin + Vec3::new(i as f32, j as f32, k as f32) * self.cell
    }

    /// The number of point (i, j, k), x fastest.
    fn index(&self, i: usize, j: usize, k: usize) -> usize {
        let [nx, ny, _] = self.points();
        (k * ny + j) * nx + i
    }

    /// The point numbered `g`.
    fn position(&self, g: usize) -> Vec3 {
        let [nx, ny, _] = self.points();
        self.at(g % nx, g / nx % ny, g / (nx * ny))
    }

    /// Where `p` is along each axis, in cubes from the origin.
    fn cubes_from_origin(&self, p: Vec3) -> [f32; 3] {
        ((p - self.origin) * (1.0 / self.cell)).to_array()
    }
}

/// The lattice cut into bins of `side`³ points (fewer at the far ends),
/// with the leaves whose bound comes within `BIN_REACH` cubes of each
/// bin's cubes.
struct Bins {
    /// A bin's side, in lattice cubes.
    side: usize,
    /// Bins along x, y and z.
    counts: [usize; 3],
    /// The leaves of bin b are `leaves[starts[b]..starts[b + 1]]` (their
    /// results, in code order); bins are numbered x fastest.
    starts: Vec<u32>,
    leaves: Vec<u32>,
}

impl Bins {
    fn new(field: &Field, lattice: &Lattice) -> Bins {
        Bins::filing_at_most(field, lattice, MOST_FILINGS)
    }

    /// Bins of `BIN_CUBES` cubes, or twice, four times … that, the least
    /// for which the leaves are filed no more than `most` times in all
    /// (or a single bin).
    fn filing_at_most(field: &Field, lattice: &Lattice, most: usize) -> Bins {
        let leaf_bounds = || field.leaves.iter().filter_map(|&l| Some((l, field.nodes[l].leaf_bound()?)));
        let points = lattice.points();
        let mut side = BIN_CUBES;
        while side < points.into_iter().max().unwrap() {
            let filings: usize = leaf_bounds()
                .map(|(_, b)| Bins::reached(lattice, side, b).iter().map(Range::len).product::<usize>())
                .sum();
            if filings <= most {
                break;
            }
            side *= 2;
        }
        let counts = points.map(|n| n.div_ceil(side));
        let bin = |x: usize, y: usize, z: usize| (z * counts[1] + y) * counts[0] + x;
        let each_bin = |bound: &Bound3, f: &mut dyn FnMut(usize)| {
            let [xs, ys, zs] = Bins::reached(lattice, side, bound);
            for z in zs {
                for y in ys.clone() {
                    for x in xs.clone() {
                        f(bin(x, y, z));
                    }
                }
            }
        };
        // Count, then file: each bin's leaves stay in code order.
        let mut starts = vec![0u32; counts.iter().product::<usize>() + 1];
        for (_, bound) in leaf_bounds() {
            each_bin(bound, &mut |b| starts[b + 1] += 1);
        }
        for b in 1..starts.len() {
            starts[b] += starts[b - 1];
        }
        let mut filled = starts.clone();
        let mut leaves = vec![0u32; *starts.last().unwrap() as usize];
        for (l, bound) in leaf_bounds() {
            each_bin(bound, &mut |b| {
                leaves[filled[b] as usize] = l as u32;
                filled[b] += 1;
            });
        }
        Bins { side, counts, starts, leaves }
    }

    /// The bins of `side` cubes along each axis that `bound` reaches: bin
    /// b holds from b·side − BIN_REACH to (b + 1)·side + BIN_REACH cubes
    /// from the origin (a hundredth of a cube more absorbs rounding).
    fn reached(lattice: &Lattice, side: usize, bound: &Bound3) -> [Range<usize>; 3] {
        let (reach, side_f) = (BIN_REACH + 0.01, side as f32);
        let (lo, hi) = (lattice.cubes_from_origin(bound.min), lattice.cubes_from_origin(bound.max));
        let points = lattice.points();
        std::array::from_fn(|a| {
            let count = points[a].div_ceil(side);
            let first = ((lo[a] - reach) / side_f - 1.0).ceil().max(0.0) as usize;
            let end = (((hi[a] + reach) / side_f).floor() + 1.0).max(0.0) as usize;
            first.min(count)..end.min(count)
        })
    }

    fn count(&self) -> usize {
        self.starts.len() - 1
    }

    /// The number of the bin (x, y, z).
    fn number(&self, [x, y, z]: [usize; 3]) -> usize {
        (z * self.counts[1] + y) * self.counts[0] + x
    }

    /// The bin (x, y, z) numbered `b`.
    fn place(&self, b: usize) -> [usize; 3] {
        [b % self.counts[0], b / self.counts[0] % self.counts[1], b / (self.counts[0] * self.counts[1])]
    }

    /// The bin holding a point within the lattice (the nearest bin for
    /// one just outside).
    fn holding(&self, lattice: &Lattice, p: Vec3) -> usize {
        let c = lattice.cubes_from_origin(p);
        self.number(std::array::from_fn(|a| {
            ((c[a] / self.side as f32).floor().max(0.0) as usize).min(self.counts[a] - 1)
        }))
    }

    /// The leaves filed in bin `b`.
    fn leaves(&self, b: usize) -> &[u32] {
        &self.leaves[self.starts[b] as usize..self.starts[b + 1] as usize]
    }

    /// The lattice points of bin `b` along x, y and z.
    fn points(&self, lattice: &Lattice, b: usize) -> [Range<usize>; 3] {
        let (place, points) = (self.place(b), lattice.points());
        std::array::from_fn(|a| place[a] * self.side..((place[a] + 1) * self.side).min(points[a]))
    }
}

/// The part of the field's code that one bin needs: its results that can
/// be non-zero there, in code order, reading their operands from the
/// slots of `values` in `Field::eval`. Slot 0 holds 0, for operands left
/// out; step n writes slot n + 1.
#[derive(Default)]
struct Program {
    steps: Vec<Step>,
    /// Every step's operand slots, each step's a run.
    operands: Vec<u32>,
    /// The leaves among the steps, in code order: (leaf number, slot).
    leaves: Vec<(u32, u32)>,
    /// The slot of the code's last result, the field (0 when it is 0
    /// throughout the bin).
    result: u32,
}

/// A result of the code, and where its operands' slots are in
/// `Program::operands`.
#[derive(Clone, Debug)]
struct Step {
    node: u32,
    operands: Range<u32>,
}

impl Program {
    fn clear(&mut self) {
        self.steps.clear();
        self.operands.clear();
        self.leaves.clear();
        self.result = 0;
    }
}

/// Makes bins' programs, keeping its scratch from one to the next.
struct ProgramMaker<'a> {
    field: &'a Field,
    bins: &'a Bins,
    /// Per result: its slot in the program being made, `QUEUED` while it
    /// waits to be made, 0 when it is not in it.
    slot_of: Vec<u32>,
    /// The results waiting, least first.
    queue: BinaryHeap<Reverse<u32>>,
    /// Per sum: its operands made so far, as (place among its operands,
    /// slot).
    terms: Vec<Vec<(u32, u32)>>,
}

impl<'a> ProgramMaker<'a> {
    fn new(field: &'a Field, bins: &'a Bins) -> ProgramMaker<'a> {
        let n = field.nodes.len();
        ProgramMaker { field, bins, slot_of: vec![0; n], queue: BinaryHeap::new(), terms: vec![vec![]; n] }
    }

    /// Bin `b`'s program, in `program`. Its results are the bin's leaves
    /// and the results that can be non-zero anywhere, then every operator
    /// reading a result already in: any other is 0 throughout the bin,
    /// its operands all being 0 there. The cost is that of the program
    /// made, not of the whole code, except that an operator other than a
    /// sum takes all its operands.
    fn make(&mut self, b: usize, program: &mut Program) {
        let (field, bins) = (self.field, self.bins);
        program.clear();
        for &n in field.everywhere.iter().chain(bins.leaves(b)) {
            self.enqueue(n);
        }
        while let Some(Reverse(n)) = self.queue.pop() {
            let node = &field.nodes[n as usize];
            let first = program.operands.len() as u32;
            if let Node::Add(_) = node {
                // Only the operands in the program, in their order.
                let terms = &mut self.terms[n as usize];
                terms.sort_unstable();
                program.operands.extend(terms.iter().map(|&(_, slot)| slot));
                terms.clear();
            } else {
                // Every operand is earlier, so made or left out (0).
                program.operands.extend(node.operands().iter().map(|&o| self.slot_of[o]));
            }
            program.steps.push(Step { node: n, operands: first..program.operands.len() as u32 });
            let slot = program.steps.len() as u32;
            self.slot_of[n as usize] = slot;
            if node.is_leaf() {
                program.leaves.push((field.leaf_number[n as usize], slot));
            }
            for &(reader, place) in &field.readers[n as usize] {
                if let Node::Add(_) = field.nodes[reader as usize] {
                    self.terms[reader as usize].push((place, slot));
                }
                self.enqueue(reader);
            }
        }
        program.result = self.slot_of[field.nodes.len() - 1];
        for step in &program.steps {
            self.slot_of[step.node as usize] = 0;
        }
    }

    fn enqueue(&mut self, n: u32) {
        if self.slot_of[n as usize] == 0 {
            self.slot_of[n as usize] = QUEUED;
            self.queue.push(Reverse(n));
        }
    }
}

/// How much work sampling the lattice took (which the tests check).
#[derive(Debug, Default)]
#[cfg_attr(not(test), allow(dead_code))]
struct Cost {
    /// Lattice points.
    points: usize,
    /// Leaves evaluated, summed over the points.
    leaf_evaluations: usize,
}

/// The field at every lattice point, numbered as `Lattice::index`.
fn sample(field: &Field, lattice: &Lattice, bins: &Bins) -> (Vec<f32>, Cost) {
    let points = lattice.points();
    let mut cost = Cost { points: points.iter().product(), leaf_evaluations: 0 };
    let mut value = vec![0.0f32; cost.points];
    let mut maker = ProgramMaker::new(field, bins);
    let (mut program, mut scratch) = (Program::default(), vec![]);
    for b in 0..bins.count() {
        maker.make(b, &mut program);
        if program.steps.is_empty() {
            continue;
        }
        let [xs, ys, zs] = bins.points(lattice, b);
        cost.leaf_evaluations += program.leaves.len() * xs.len() * ys.len() * zs.len();
        for k in zs {
            for j in ys.clone() {
                for i in xs.clone() {
                    value[lattice.index(i, j, k)] = field.eval(&program, lattice.at(i, j, k), &mut scratch);
                }
            }
        }
    }
    (value, cost)
}

/// A lattice cube's corners, and its six tetrahedra around its diagonal
/// from corner 0 to corner 6.
const CORNERS: [[usize; 3]; 8] =
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]];
const TETRAHEDRA: [[usize; 4]; 6] =
    [[0, 5, 1, 6], [0, 1, 2, 6], [0, 2, 3, 6], [0, 3, 7, 6], [0, 7, 4, 6], [0, 4, 5, 6]];

/// The level set of the sampled field: its object-space vertices, each on
/// a lattice edge and shared by the triangles around it, and triangles
/// wound so that their normals point out of the blob.
fn polygonize(lattice: &Lattice, value: &[f32]) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    // Vertices on lattice edges (by their ends), and triangles.
    let mut vertices: HashMap<(usize, usize), u32> = HashMap::new();
    let mut points: Vec<Vec3> = vec![];
    let mut triangles: Vec<[u32; 3]> = vec![];
    let mut vertex = |a: usize, b: usize, points: &mut Vec<Vec3>| -> u32 {
        *vertices.entry((a.min(b), a.max(b))).or_insert_with(|| {
            let (fa, fb) = (value[a], value[b]);
            let t = ((THRESHOLD - fa) / (fb - fa)).clamp(0.0, 1.0);
            points.push(lattice.position(a).lerp(lattice.position(b), t));
            points.len() as u32 - 1
        })
    };
    let [cx, cy, cz] = lattice.cubes;
    for k in 0..cz {
        for j in 0..cy {
            for i in 0..cx {
                let g = CORNERS.map(|c| lattice.index(i + c[0], j + c[1], k + c[2]));
                // A cube wholly in or wholly out cuts nothing. (A point
                // whose value is not a number is neither.)
                let inside = g.iter().filter(|&&q| value[q] > THRESHOLD).count();
                let outside = g.iter().filter(|&&q| value[q] <= THRESHOLD).count();
                if inside == 8 || outside == 8 {
                    continue;
                }
                for tet in TETRAHEDRA {
                    let (mut inside, mut outside) = ([0usize; 4], [0usize; 4]);
                    let (mut ins, mut outs) = (0, 0);
                    for q in tet.map(|c| g[c]) {
                        if value[q] > THRESHOLD {
                            inside[ins] = q;
                            ins += 1;
                        } else if value[q] <= THRESHOLD {
                            outside[outs] = q;
                            outs += 1;
                        }
                    }
                    let mut cut = [[0u32; 3]; 2];
                    let cuts = match (ins, outs) {
                        (1, 3) => {
                            cut[0] = [
                                vertex(inside[0], outside[0], &mut points),
                                vertex(inside[0], outside[1], &mut points),
                                vertex(inside[0], outside[2], &mut points),
                            ];
                            1
                        }
                        (3, 1) => {
                            cut[0] = [
                                vertex(outside[0], inside[0], &mut points),
                                vertex(outside[0], inside[1], &mut points),
                                vertex(outside[0], inside[2], &mut points),
                            ];
                            1
                        }
                        (2, 2) => {
                            let q = [
                                (inside[0], outside[0]),
                                (inside[0], outside[1]),
                                (inside[1], outside[1]),
                                (inside[1], outside[0]),
                            ]
                            .map(|(a, b)| vertex(a, b, &mut points));
                            cut = [[q[0], q[1], q[2]], [q[0], q[2], q[3]]];
                            2
                        }
                        _ => 0,
                    };
                    if cuts == 0 {
                        continue;
                    }
                    // Wound so that the normal points from inside out.
                    let mean = |qs: &[usize]| {
                        qs.iter().map(|&q| lattice.position(q)).fold(Vec3::ZERO, |s, p| s + p)
                            * (1.0 / qs.len() as f32)
                    };
                    let out = mean(&outside[..outs]) - mean(&inside[..ins]);
                    for &[a, b, c] in &cut[..cuts] {
                        let (pa, pb, pc) = (points[a as usize], points[b as usize], points[c as usize]);
                        triangles.push(if (pb - pa).cross(pc - pa).dot(out) >= 0.0 {
                            [a, b, c]
                        } else {
                            [a, c, b]
                        });
                    }
                }
            }
        }
    }
    (points, triangles)
}

/// The normal at every vertex (camera space, three floats a vertex): the
/// field's gradient by central differences a quarter cube across,
/// pointing out of the blob. `with_shares` is given each vertex's number
/// and its leaves' shares of the field there: the leaves whose field is
/// positive, in leaf order, with their fields over the sum of those (none
/// where no leaf is positive). Only one vertex's shares are held at a
/// time.
fn shade_vertices(
    field: &Field,
    lattice: &Lattice,
    bins: &Bins,
    points: &[Vec3],
    spaces: &Spaces,
    mut with_shares: impl FnMut(usize, &[(u32, f32)]),
) -> Vec<f32> {
    let h = 0.25 * lattice.cell;
    let flip = if spaces.flip_normals { 1.0 } else { -1.0 };
    // Vertices bin by bin, so that each bin's program is made once.
    let bin_of: Vec<u32> = points.iter().map(|&p| bins.holding(lattice, p) as u32).collect();
    let mut order: Vec<u32> = (0..points.len() as u32).collect();
    order.sort_unstable_by_key(|&q| (bin_of[q as usize], q));
    let mut normals = vec![0.0f32; points.len() * 3];
    let mut maker = ProgramMaker::new(field, bins);
    let (mut program, mut scratch, mut shares) = (Program::default(), vec![], vec![]);
    let mut made = None;
    for q in order.into_iter().map(|q| q as usize) {
        if made != Some(bin_of[q]) {
            maker.make(bin_of[q] as usize, &mut program);
            made = Some(bin_of[q]);
        }
        let p = points[q];
        field.eval(&program, p, &mut scratch);
        shares.clear();
        for &(leaf, slot) in &program.leaves {
            let v = scratch[slot as usize].max(0.0);
            if v > 0.0 {
                shares.push((leaf, v));
            }
        }
        let total: f32 = shares.iter().map(|&(_, v)| v).sum();
        if total > 0.0 {
            for (_, v) in &mut shares {
                *v /= total;
            }
        } else {
            shares.clear();
        }
        with_shares(q, &shares);
        let mut d = |axis: Vec3| {
            field.eval(&program, p + axis * h, &mut scratch)
                - field.eval(&program, p - axis * h, &mut scratch)
        };
        let gradient =
            Vec3::new(d(Vec3::new(1.0, 0.0, 0.0)), d(Vec3::new(0.0, 1.0, 0.0)), d(Vec3::new(0.0, 0.0, 1.0)));
        let normal = spaces.normal_to_camera.transform_vector(gradient).normalize() * flip;
        normals[3 * q..3 * q + 3].copy_from_slice(&normal.to_array());
    }
    normals
}

/// The blob as a polygon mesh; `Err` says why it cannot be rendered.
#[allow(clippy::too_many_arguments)]
pub(crate) fn build(
    nleaf: u32,
    code: &[i32],
    floats: &[f32],
    vars: &PrimVars,
    scale: Scale,
    shading_rate: f32,
    spaces: &Spaces,
    problems: &mut Vec<String>,
) -> Result<Vec<Box<dyn Surface>>, String> {
    let field = Field::new(code, floats, problems)?;
    let b = field.bound();
    if b.is_empty() || !(b.min.is_finite() && b.max.is_finite()) {
        return Ok(vec![]);
    }
    let size = b.max - b.min;
    let longest = size.x.max(size.y).max(size.z);
    // Cubes a few micropolygons across where the blob comes nearest.
    let camera_bound = b.transformed(&spaces.object_to_camera);
    let stretch = (camera_bound.max - camera_bound.min).length() / (size.length().max(f32::MIN_POSITIVE));
    let pixels = longest * stretch * scale.at(camera_bound.min.z);
    let cells = ((pixels / (CELL_SIDE * shading_rate.sqrt())).ceil() as usize).clamp(CELLS.0, CELLS.1);
    let lattice = Lattice::new(&b, cells);
    let bins = Bins::new(&field, &lattice);
    let (value, _) = sample(&field, &lattice, &bins);
    let (points, triangles) = polygonize(&lattice, &value);
    drop(value);
    if triangles.is_empty() {
        return Ok(vec![]);
    }
    let leaves = field.leaves.len();
    let nleaf = nleaf as usize;
    let counts = Counts { uniform: 1, varying: nleaf, vertex: nleaf, facevarying: nleaf };
    let given = Vars::new(vars, counts, spaces, problems);
    let per_leaf = |v: &Var| matches!(v.class, Class::Varying | Class::Vertex | Class::FaceVarying);
    // The varying and vertex values at the vertices, each blended from
    // the leaves' values by their shares, in leaf order.
    let mut blended: Vec<(&Var, Vec<f32>)> = given
        .list
        .iter()
        .filter(|v| per_leaf(v) && nleaf == leaves)
        .map(|v| (v, vec![0.0; points.len() * v.components]))
        .collect();
    let normals = shade_vertices(&field, &lattice, &bins, &points, spaces, |q, shares| {
        for (v, values) in &mut blended {
            for (c, value) in values[q * v.components..(q + 1) * v.components].iter_mut().enumerate() {
                *value = shares.iter().map(|&(l, share)| share * v.item(l as usize)[c]).sum::<f32>();
            }
        }
    });
    let mut blended = blended.into_iter().map(|(_, values)| values);
    let mut out = Vars::default();
    for v in &given.list {
        match v.class {
            _ if per_leaf(v) && nleaf == leaves => {
                out.push(v.target.clone(), v.components, Class::Vertex, blended.next().unwrap())
            }
            Class::Constant | Class::Uniform => {
                out.push(v.target.clone(), v.components, Class::Constant, v.item(0).to_vec())
            }
            _ => problems.push(format!(
                "has {nleaf} leaves where its code has {leaves}; its varying variables are ignored"
            )),
        }
    }
    if !out.has(Global::N) {
        out.push(Target::Global(Global::N), 3, Class::Vertex, normals);
    }
    let camera: Vec<Vec3> = points.iter().map(|&p| spaces.object_to_camera.transform_point(p)).collect();
    let sizes = vec![3u32; triangles.len()];
    let corner_verts: Vec<u32> = triangles.into_iter().flatten().collect();
    let mut bad = FaceProblems::default();
    let faces = Faces { loops_per_face: None, loop_sizes: &sizes, verts: &corner_verts };
    let mesh = Mesh::build(camera, out, &faces, &mut bad);
    bad.report(problems);
    Ok(mesh.map(MeshPiece::whole).into_iter().collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere_matrix(c: Vec3, r: f32) -> Vec<f32> {
        (Matrix::scale(Vec3::splat(r)) * Matrix::translate(c)).to_row_major().to_vec()
    }

    /// The whole code as one program: every result, every operand, as the
    /// field was evaluated before bins.
    fn whole(field: &Field) -> Program {
        let mut program = Program::default();
        for (n, node) in field.nodes.iter().enumerate() {
            let first = program.operands.len() as u32;
            program.operands.extend(node.operands().iter().map(|&o| o as u32 + 1));
            program.steps.push(Step { node: n as u32, operands: first..program.operands.len() as u32 });
            if node.is_leaf() {
                program.leaves.push((field.leaf_number[n], n as u32 + 1));
            }
        }
        program.result = field.nodes.len() as u32;
        program
    }

    /// The field at `p` by the program of the bin holding it.
    fn binned(field: &Field, lattice: &Lattice, bins: &Bins, p: Vec3) -> f32 {
        let mut program = Program::default();
        ProgramMaker::new(field, bins).make(bins.holding(lattice, p), &mut program);
        field.eval(&program, p, &mut vec![])
    }

    /// Equal, or both zeros (of either sign).
    fn same(a: f32, b: f32) -> bool {
        a.to_bits() == b.to_bits() || (a == 0.0 && b == 0.0)
    }

    #[test]
    fn one_ellipsoid_is_a_sphere_where_the_field_is_a_half() {
        // (1 − r²)³ = ½ at r² = 1 − ½^⅓.
        let floats = sphere_matrix(Vec3::ZERO, 2.0);
        let field = Field::new(&[1001, 0], &floats, &mut vec![]).unwrap();
        let r = 2.0 * (1.0 - 0.5f32.cbrt()).sqrt();
        let (program, mut s) = (whole(&field), vec![]);
        assert!((field.eval(&program, Vec3::new(r, 0.0, 0.0), &mut s) - 0.5).abs() < 1e-5);
        assert!((field.eval(&program, Vec3::ZERO, &mut s) - 1.0).abs() < 1e-6);
        assert_eq!(field.eval(&program, Vec3::new(2.1, 0.0, 0.0), &mut s), 0.0);
    }

    #[test]
    fn operators_combine_earlier_results_and_bad_codes_are_refused() {
        let mut floats = sphere_matrix(Vec3::ZERO, 1.0);
        floats.push(0.25);
        // slot 0 ellipsoid, slot 1 constant 0.25, slot 2 = 0 − 1, slot 3 = −2.
        let f = Field::new(&[1001, 0, 1000, 16, 4, 0, 1, 6, 2], &floats, &mut vec![]).unwrap();
        assert!((f.eval(&whole(&f), Vec3::ZERO, &mut vec![]) + 0.75).abs() < 1e-6);
        assert_eq!(
            Field::new(&[0, 2, 0, 1], &floats, &mut vec![]).err().unwrap(),
            "has a code whose operator refers to a later result; it is skipped"
        );
        assert!(Field::new(&[1001, 5], &floats, &mut vec![]).is_err());
        assert!(Field::new(&[1001], &floats, &mut vec![]).is_err());
        assert_eq!(
            Field::new(&[42], &floats, &mut vec![]).err().unwrap(),
            "has the unknown instruction 42 in its code; it is skipped"
        );
        let mut problems = vec![];
        Field::new(&[1001, 0, 1003, 0, 0, 9000, 2, 0, 16], &floats, &mut problems).unwrap();
        assert_eq!(
            problems,
            ["has repelling planes or plugin fields, which are not supported; they add nothing"]
        );
    }

    /// Leaves of radius `r` at the points of a `side`³ grid spaced 1
    /// apart, and the code's floats.
    fn grid_of_spheres(side: usize, r: f32) -> (Vec<Vec3>, Vec<f32>) {
        let centres: Vec<Vec3> = (0..side * side * side)
            .map(|n| Vec3::new((n % side) as f32, (n / side % side) as f32, (n / (side * side)) as f32))
            .collect();
        let floats = centres.iter().flat_map(|&c| sphere_matrix(c, r)).collect();
        (centres, floats)
    }

    #[test]
    fn a_point_costs_only_the_leaves_near_it() {
        // 3375 spheres of radius 0.3 a unit apart on a lattice of 128
        // cubes along the longest side: each reaches a few bins, so the
        // leaves evaluated are a few per point, not 3375.
        let (centres, floats) = grid_of_spheres(15, 0.3);
        let code: Vec<i32> = (0..centres.len()).flat_map(|l| [1001, 16 * l as i32]).collect();
        let field = Field::new(&code, &floats, &mut vec![]).unwrap();
        let lattice = Lattice::new(&field.bound(), 128);
        let bins = Bins::new(&field, &lattice);
        let (value, cost) = sample(&field, &lattice, &bins);
        assert_eq!(cost.points, 129 * 129 * 129);
        let every_leaf_everywhere = cost.points * centres.len();
        assert!(
            cost.leaf_evaluations * 1000 < every_leaf_everywhere,
            "{} leaf evaluations for {} points",
            cost.leaf_evaluations,
            cost.points
        );
        // Only the nearest sphere can reach a point: (1 − d²/r²)³ there.
        let mut reached = 0;
        for (g, &v) in value.iter().enumerate() {
            let p = lattice.position(g);
            let nearest = Vec3::new(p.x.round(), p.y.round(), p.z.round());
            let r2 = (p - nearest).length_squared() / (0.3 * 0.3);
            let expected = if r2 < 1.0 { (1.0 - r2).powi(3) } else { 0.0 };
            assert!((v - expected).abs() < 1e-4, "{v} at {p:?}, not {expected}");
            reached += (v > 0.0) as usize;
        }
        assert!(reached > 50 * centres.len(), "{reached}");
    }

    #[test]
    fn overlapping_leaves_add_up_wherever_they_reach() {
        // Spheres of radius 0.8 a unit apart overlap: a point's field is
        // the sum over those within 0.8 of it of (1 − d²/0.64)³.
        let (centres, floats) = grid_of_spheres(12, 0.8);
        let code: Vec<i32> = (0..centres.len()).flat_map(|l| [1001, 16 * l as i32]).collect();
        let field = Field::new(&code, &floats, &mut vec![]).unwrap();
        let lattice = Lattice::new(&field.bound(), 100);
        let bins = Bins::new(&field, &lattice);
        let (value, cost) = sample(&field, &lattice, &bins);
        assert!(cost.leaf_evaluations * 20 < cost.points * centres.len());
        let closed_form = |p: Vec3| -> f64 {
            centres
                .iter()
                .map(|&c| (p - c).length_squared() as f64 / 0.64)
                .filter(|&r2| r2 < 1.0)
                .map(|r2| (1.0 - r2).powi(3))
                .sum()
        };
        // Every 97th lattice point, and points between lattice points.
        for g in (0..value.len()).step_by(97) {
            let p = lattice.position(g);
            assert!((value[g] as f64 - closed_form(p)).abs() < 1e-4, "at {p:?}");
            let q = p + Vec3::new(0.37, 0.21, 0.13) * lattice.cell;
            assert!((binned(&field, &lattice, &bins, q) as f64 - closed_form(q)).abs() < 1e-4, "at {q:?}");
        }
    }

    #[test]
    fn leaves_too_large_for_small_bins_are_filed_in_larger_ones() {
        // 64 spheres of radius 3 a unit apart each reach most bins.
        let (centres, floats) = grid_of_spheres(4, 3.0);
        let code: Vec<i32> = (0..centres.len()).flat_map(|l| [1001, 16 * l as i32]).collect();
        let field = Field::new(&code, &floats, &mut vec![]).unwrap();
        let lattice = Lattice::new(&field.bound(), 64);
        let small = Bins::new(&field, &lattice);
        assert_eq!(small.side, BIN_CUBES);
        let most = small.leaves.len() / 10;
        let large = Bins::filing_at_most(&field, &lattice, most);
        assert!(
            large.side > BIN_CUBES && large.leaves.len() <= most,
            "{} {}",
            large.side,
            large.leaves.len()
        );
        let ((by_small, _), (by_large, _)) =
            (sample(&field, &lattice, &small), sample(&field, &lattice, &large));
        assert!(by_small.iter().zip(&by_large).all(|(&a, &b)| same(a, b)));
    }

    /// Codes mixing every operator over leaves that reach some bins and
    /// not others, and over constants, which reach everywhere.
    fn mixed_codes() -> Vec<(Vec<i32>, Vec<f32>)> {
        // Leaves 0–5: six spheres along x, some overlapping; then
        // constants 0.3 and 0 at floats 96 and 97.
        let mut floats: Vec<f32> = [0.0, 0.8, 1.9, 3.0, 5.0, 5.5]
            .iter()
            .enumerate()
            .flat_map(|(l, &x)| sphere_matrix(Vec3::new(x, 0.1 * l as f32, 0.0), 0.6 + 0.1 * l as f32))
            .collect();
        floats.extend([0.3, 0.0]);
        let leaves: Vec<i32> = (0..6).flat_map(|l| [1001, 16 * l]).chain([1000, 96, 1000, 97]).collect();
        // Results 0–5 spheres, 6 = 0.3, 7 = 0.
        let with = |ops: &[i32]| (leaves.iter().chain(ops).copied().collect(), floats.clone());
        vec![
            // No operator: all leaves added.
            with(&[]),
            // 8 = 5 + 3 + 1 + 0 + 2 + 4 + 0 (out of order, one twice),
            // 9 = 8 · 8, 10 = 9 − 0.3.
            with(&[0, 7, 5, 3, 1, 0, 2, 4, 0, 1, 2, 8, 8, 4, 9, 6]),
            // 8 = 1 · 2 (zero unless both reach), 9 = min(3, 4), 10 =
            // max(0, 5, 0.3), 11 = 8 + 9 + 10.
            with(&[1, 2, 1, 2, 3, 2, 3, 4, 2, 3, 0, 5, 6, 0, 3, 8, 9, 10]),
            // 8 = 1 + 0.3, 9 = 0 / 8, 10 = 2 / 3 (0 unless 3 reaches), 11
            // = 4 / 0 (0), 12 = −11, 13 = identity(5), 14 = 13 − 12, 15 =
            // 9 + 10 + 14.
            with(&[0, 2, 1, 6, 5, 0, 8, 5, 2, 3, 5, 4, 7, 6, 11, 7, 5, 4, 13, 12, 0, 3, 9, 10, 14]),
            // 8 = 0 · 1 · 0.3, 9 = max of all eight, 10, 11, 12 = the
            // empty product, max and min (1, −∞, +∞), 13 = min(12, 9,
            // 10), 14 = max(11, 8), 15 = 13 + 14.
            with(&[
                1, 3, 0, 1, 6, 2, 8, 0, 1, 2, 3, 4, 5, 6, 7, 1, 0, 2, 0, 3, 0, 3, 3, 12, 9, 10, 2, 2, 11, 8,
                0, 2, 13, 14,
            ]),
        ]
    }

    #[test]
    fn bins_give_the_whole_codes_values_for_every_operator() {
        for (code, floats) in mixed_codes() {
            let field = Field::new(&code, &floats, &mut vec![]).unwrap();
            let (program, mut scratch) = (whole(&field), vec![]);
            let lattice = Lattice::new(&field.bound(), 40);
            let bins = Bins::new(&field, &lattice);
            let (value, cost) = sample(&field, &lattice, &bins);
            for (g, &v) in value.iter().enumerate() {
                let p = lattice.position(g);
                let w = field.eval(&program, p, &mut scratch);
                assert!(same(v, w), "code {code:?}: {v} where the whole code gives {w} at {p:?}");
            }
            // Points off the lattice, as the normals' differences ask.
            for g in (0..value.len()).step_by(7) {
                let p = lattice.position(g) + Vec3::new(0.25, -0.25, 0.2) * lattice.cell;
                let (v, w) = (binned(&field, &lattice, &bins, p), field.eval(&program, p, &mut scratch));
                assert!(same(v, w), "code {code:?}: {v} where the whole code gives {w} at {p:?}");
            }
            assert!(cost.leaf_evaluations < cost.points * field.leaves.len(), "code {code:?}");
        }
    }

    #[test]
    fn vertices_keep_the_shares_of_the_leaves_that_reach_them() {
        for (code, floats) in mixed_codes() {
            let field = Field::new(&code, &floats, &mut vec![]).unwrap();
            let (program, mut scratch) = (whole(&field), vec![]);
            let lattice = Lattice::new(&field.bound(), 40);
            let bins = Bins::new(&field, &lattice);
            let (value, _) = sample(&field, &lattice, &bins);
            let (points, triangles) = polygonize(&lattice, &value);
            assert!(!triangles.is_empty(), "code {code:?}");
            let spaces = Spaces {
                object_to_camera: Matrix::IDENTITY,
                normal_to_camera: Matrix::IDENTITY,
                flip_normals: false,
            };
            let mut shares = vec![vec![]; points.len()];
            let normals =
                shade_vertices(&field, &lattice, &bins, &points, &spaces, |q, s| shares[q] = s.to_vec());
            for (q, &p) in points.iter().enumerate() {
                // Every leaf's share by the whole code, 0 where it is not
                // positive.
                field.eval(&program, p, &mut scratch);
                let fields: Vec<f32> = field.leaves.iter().map(|&l| scratch[l + 1].max(0.0)).collect();
                let total: f32 = fields.iter().sum();
                let mut kept = shares[q].iter();
                for (l, &f) in fields.iter().enumerate() {
                    if total > 0.0 && f > 0.0 {
                        assert_eq!(kept.next(), Some(&(l as u32, f / total)), "code {code:?}, vertex {q}");
                    }
                }
                assert_eq!(kept.next(), None, "code {code:?}, vertex {q}");
                // The normal as the whole code gives it.
                let h = 0.25 * lattice.cell;
                let mut d = |axis: Vec3| {
                    field.eval(&program, p + axis * h, &mut scratch)
                        - field.eval(&program, p - axis * h, &mut scratch)
                };
                let gradient = Vec3::new(
                    d(Vec3::new(1.0, 0.0, 0.0)),
                    d(Vec3::new(0.0, 1.0, 0.0)),
                    d(Vec3::new(0.0, 0.0, 1.0)),
                );
                let expected = (gradient.normalize() * -1.0).to_array();
                for (n, e) in normals[3 * q..3 * q + 3].iter().zip(expected) {
                    assert!(
                        same(*n, e),
                        "code {code:?}, vertex {q}: normal {n} where the whole code gives {e}"
                    );
                }
            }
        }
    }
}
