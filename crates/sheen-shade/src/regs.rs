//! The register file of one shader execution over a grid, and views into it
//! for the built-in library.
//!
//! A register of `c` components holds `c` planes of `L` floats, `L` being 1
//! for a uniform register and the grid's point count for a varying one;
//! arrays stack one such block per element. Strings live in their own table.

use crate::lanes::{self, Plane};
use sheen_math::{Matrix, Vec3};
use sheen_rsl::ir::{Code, Reg, RegKind};
use std::collections::HashSet;
use std::sync::Arc;

#[derive(Default)]
pub(crate) struct RegFile {
    /// Points in the grid.
    pub n: usize,
    pub f: Vec<Vec<f32>>,
    pub s: Vec<Vec<Arc<str>>>,
    /// Lanes per register: 1 (uniform) or n (varying).
    pub lanes: Vec<usize>,
    /// The capacity `reserve` asked for, per resizable array register.
    pub reserved: Vec<usize>,
    /// The empty string, shared by every string register it starts.
    empty: Option<Arc<str>>,
    /// Constant and parameter strings, made once and shared from then on.
    interned: HashSet<Arc<str>>,
}

impl RegFile {
    /// Sizes every register of `code` for a grid of `n` points, reusing the
    /// memory of earlier runs. Variables and parameters start at zero,
    /// except the variables that `set_first` says the code sets whole before
    /// reading; temporaries are written before they are read, constants and
    /// globals are set by the caller, so what a previous grid left in them
    /// stays.
    pub fn prepare(&mut self, code: &Code, n: usize, set_first: &[bool]) {
        self.n = n;
        let count = code.regs.len();
        self.f.resize_with(count.max(self.f.len()), Vec::new);
        self.s.resize_with(count.max(self.s.len()), Vec::new);
        let empty = self.empty.get_or_insert_with(|| Arc::from(""));
        self.lanes.clear();
        self.reserved.clear();
        self.reserved.resize(count, 0);
        for (i, r) in code.regs.iter().enumerate() {
            let lanes = if r.varying { n } else { 1 };
            self.lanes.push(lanes);
            let (f, s) = (&mut self.f[i], &mut self.s[i]);
            let fresh = matches!(r.kind, RegKind::Var | RegKind::Param)
                && !(r.ty != sheen_rsl::ValueType::String && set_first.get(i).copied().unwrap_or(false));
            if r.ty == sheen_rsl::ValueType::String {
                f.clear();
                let len = lanes * r.len();
                if fresh || s.len() != len {
                    s.clear();
                    s.resize(len, empty.clone());
                }
            } else {
                s.clear();
                let len = lanes * r.len() * r.ty.components();
                if fresh {
                    f.clear();
                }
                f.resize(len, 0.0);
            }
        }
    }

    /// The elements of array register `r` now: its declared length, or
    /// for a resizable array the length it has been given on this grid.
    pub fn elements(&self, code: &Code, r: Reg) -> usize {
        let info = &code.regs[r as usize];
        if !info.resizable {
            return info.len();
        }
        let lanes = self.lanes(r).max(1);
        if info.ty == sheen_rsl::ValueType::String {
            self.s[r as usize].len() / lanes
        } else {
            self.f[r as usize].len() / (lanes * info.ty.components())
        }
    }

    /// Gives resizable array register `r` `n` elements: those kept stay,
    /// new ones are 0 (or empty strings).
    pub fn set_elements(&mut self, code: &Code, r: Reg, n: usize) {
        let info = &code.regs[r as usize];
        let lanes = self.lanes(r).max(1);
        if info.ty == sheen_rsl::ValueType::String {
            let empty = self.empty.get_or_insert_with(|| Arc::from("")).clone();
            self.s[r as usize].resize(n * lanes, empty);
        } else {
            self.f[r as usize].resize(n * lanes * info.ty.components(), 0.0);
        }
    }

    #[inline]
    pub fn lanes(&self, r: Reg) -> usize {
        self.lanes[r as usize]
    }

    /// A float register (or one component plane of a triple) as a view.
    #[inline]
    pub fn float(&self, r: Reg) -> F<'_> {
        F::new(&self.f[r as usize])
    }

    #[inline]
    pub fn triple(&self, r: Reg) -> T<'_> {
        T::new(&self.f[r as usize], self.lanes(r))
    }

    /// The first `K` planes of a register as operands of a lane loop.
    #[inline]
    pub fn planes<const K: usize>(&self, r: Reg) -> [Plane<'_>; K] {
        lanes::planes(&self.f[r as usize], self.lanes(r), 0)
    }

    #[inline]
    pub fn matrix(&self, r: Reg) -> M<'_> {
        M { v: &self.f[r as usize], lanes: self.lanes(r) }
    }

    #[inline]
    pub fn string(&self, r: Reg, i: usize) -> &str {
        let s = &self.s[r as usize];
        if s.len() == 1 {
            &s[0]
        } else {
            &s[i]
        }
    }

    /// Element i of a string register (the one element if uniform).
    #[inline]
    pub fn string_arc(&self, r: Reg, i: usize) -> Arc<str> {
        let s = &self.s[r as usize];
        s[if s.len() == 1 { 0 } else { i }].clone()
    }

    /// `s` as a shared string, allocated the first time only.
    pub fn intern(&mut self, s: &str) -> Arc<str> {
        if let Some(a) = self.interned.get(s) {
            return a.clone();
        }
        let a: Arc<str> = Arc::from(s);
        self.interned.insert(a.clone());
        a
    }

    /// Takes a register's floats out (to write them while reading others);
    /// give them back with [`RegFile::put`].
    #[inline]
    pub fn take(&mut self, r: Reg) -> Vec<f32> {
        std::mem::take(&mut self.f[r as usize])
    }

    #[inline]
    pub fn put(&mut self, r: Reg, v: Vec<f32>) {
        self.f[r as usize] = v;
    }
}

/// A float operand: `at(i)` is point i's value (the one value if uniform).
#[derive(Clone, Copy)]
pub(crate) struct F<'a> {
    pub v: &'a [f32],
    step: usize,
}

impl<'a> F<'a> {
    #[inline]
    pub fn new(v: &'a [f32]) -> F<'a> {
        F { v, step: (v.len() > 1) as usize }
    }

    #[inline]
    pub fn at(&self, i: usize) -> f32 {
        self.v[i * self.step]
    }

    #[inline]
    pub fn is_uniform(&self) -> bool {
        self.step == 0
    }
}

/// A triple operand (point, vector, normal or colour), planar.
#[derive(Clone, Copy)]
pub(crate) struct T<'a> {
    pub x: &'a [f32],
    pub y: &'a [f32],
    pub z: &'a [f32],
    step: usize,
}

impl<'a> T<'a> {
    #[inline]
    pub fn new(v: &'a [f32], lanes: usize) -> T<'a> {
        let l = lanes.min(v.len() / 3).max(1);
        T { x: &v[..l], y: &v[l..2 * l], z: &v[2 * l..3 * l], step: (l > 1) as usize }
    }

    #[inline]
    pub fn at(&self, i: usize) -> Vec3 {
        let j = i * self.step;
        Vec3::new(self.x[j], self.y[j], self.z[j])
    }
}

/// A matrix operand: 16 planes, row-major.
#[derive(Clone, Copy)]
pub(crate) struct M<'a> {
    v: &'a [f32],
    lanes: usize,
}

impl<'a> M<'a> {
    #[inline]
    pub fn at(&self, i: usize) -> Matrix {
        let l = self.lanes;
        let j = if l > 1 { i } else { 0 };
        let mut m = [[0.0; 4]; 4];
        for (k, e) in m.iter_mut().flatten().enumerate() {
            *e = self.v[k * l + j];
        }
        Matrix { m }
    }
}

/// Writes triples into planar storage of `lanes` points.
#[inline]
pub(crate) fn set3(v: &mut [f32], lanes: usize, i: usize, t: Vec3) {
    v[i] = t.x;
    v[lanes + i] = t.y;
    v[2 * lanes + i] = t.z;
}

#[inline]
pub(crate) fn set_matrix(v: &mut [f32], lanes: usize, i: usize, m: &Matrix) {
    for (k, e) in m.m.iter().flatten().enumerate() {
        v[k * lanes + i] = *e;
    }
}
