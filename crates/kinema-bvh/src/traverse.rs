//! Ordered 8-wide traversal shared by BLAS and TLAS: closest hit and any hit.

use crate::prep::RayPrep;
use crate::ray::StatsSink;
use crate::slab::{Base, NodeIsa};
use crate::wide::{is_leaf, leaf_range, WNode, W};
use crate::Hit;
use std::mem::MaybeUninit;

/// Stack entries: the builders bound the binary depth by 96, so the wide depth is at most 96
/// and at most `W - 1` entries are pushed per level.
const STACK: usize = (W - 1) * 96 + 8;

/// A fixed-capacity traversal stack that is not initialised per ray (zeroing 2 KiB for every
/// ray costs more than traversing a miss).
struct Stack<T: Copy> {
    buf: [MaybeUninit<T>; STACK],
    len: usize,
}

impl<T: Copy> Stack<T> {
    #[inline(always)]
    fn new() -> Self {
        Self { buf: [const { MaybeUninit::uninit() }; STACK], len: 0 }
    }

    #[inline(always)]
    fn push(&mut self, v: T) {
        // Indexing panics (never silently corrupts) if the depth bound were ever broken.
        self.buf[self.len] = MaybeUninit::new(v);
        self.len += 1;
    }

    #[inline(always)]
    fn pop(&mut self) -> Option<T> {
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        // SAFETY: every slot below `len` was written by `push` before `len` passed it.
        Some(unsafe { self.buf[self.len].assume_init() })
    }
}

/// What a leaf slot holds: primitives (BLAS) or instances (TLAS).
pub(crate) trait Leaves {
    /// Tests slot `i`; updates `hit` under the closest-hit order and returns true if it did.
    /// `tmax` bounds the accepted `t` (it is at most `hit.t`).
    fn closest<S: StatsSink>(&self, i: usize, r: &RayPrep, tmax: f32, hit: &mut Hit, s: &mut S) -> bool;
    /// True when slot `i` has any hit with `t` in `[tmin, tmax]`.
    fn any<S: StatsSink>(&self, i: usize, r: &RayPrep, tmax: f32, s: &mut S) -> bool;
}

/// Closest hit within `[r.tmin, min(tmax, hit.t)]`; returns true when `hit` changed.
///
/// (The traversal is generic over the node-test instruction set; an AVX2 variant dispatched
/// with `is_x86_feature_detected!` measured slower than the two SSE halves on this machine,
/// so only the baseline is instantiated.)
#[inline(always)]
pub(crate) fn closest<L: Leaves, S: StatsSink>(
    nodes: &[WNode],
    leaves: &L,
    r: &RayPrep,
    tmax: f32,
    hit: &mut Hit,
    s: &mut S,
) -> bool {
    // SAFETY: the baseline needs nothing beyond the compilation target.
    unsafe { closest_isa::<L, S, Base>(nodes, leaves, r, tmax, hit, s) }
}

/// True when anything is hit within `[r.tmin, tmax]` (early exit).
#[inline(always)]
pub(crate) fn any<L: Leaves, S: StatsSink>(nodes: &[WNode], leaves: &L, r: &RayPrep, tmax: f32, s: &mut S) -> bool {
    // SAFETY: the baseline needs nothing beyond the compilation target.
    unsafe { any_isa::<L, S, Base>(nodes, leaves, r, tmax, s) }
}

/// # Safety
/// The CPU must support `I`.
#[inline(always)]
unsafe fn closest_isa<L: Leaves, S: StatsSink, I: NodeIsa>(
    nodes: &[WNode],
    leaves: &L,
    r: &RayPrep,
    tmax: f32,
    hit: &mut Hit,
    s: &mut S,
) -> bool {
    if nodes.is_empty() || !r.traceable(tmax) {
        return false;
    }
    // SAFETY (caller): the CPU supports `I`.
    let sr = unsafe { I::prep(r) };
    let mut tmax = tmax.min(hit.t);
    let mut stack = Stack::<(u32, f32)>::new();
    let mut cur = 0u32;
    let mut found = false;
    loop {
        if is_leaf(cur) {
            let (first, count) = leaf_range(cur);
            for i in first..first + count {
                if leaves.closest(i, r, tmax, hit, s) {
                    found = true;
                    tmax = tmax.min(hit.t);
                }
            }
        } else {
            s.node();
            let node = &nodes[cur as usize];
            // SAFETY (caller): the CPU supports `I`.
            let (mask, tn) = unsafe { I::test(node, &sr, tmax) };
            if mask != 0 {
                if mask & (mask - 1) == 0 {
                    cur = node.child[mask.trailing_zeros() as usize];
                    continue;
                }
                cur = push_sorted(node, mask, &tn, &mut stack);
                continue;
            }
        }
        loop {
            let Some((c, d)) = stack.pop() else { return found };
            if d <= tmax {
                cur = c;
                break;
            }
        }
    }
}

/// Pushes the hit children far-to-near and returns the nearest (not pushed).
#[inline(always)]
fn push_sorted(node: &WNode, mut mask: u32, tn: &[f32; W], stack: &mut Stack<(u32, f32)>) -> u32 {
    let mut c = [(0u32, 0.0f32); W];
    let mut n = 0;
    while mask != 0 {
        let i = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        // Insertion keeping `c` sorted by descending distance.
        let mut j = n;
        while j > 0 && c[j - 1].1 < tn[i] {
            c[j] = c[j - 1];
            j -= 1;
        }
        c[j] = (node.child[i], tn[i]);
        n += 1;
    }
    for e in &c[..n - 1] {
        stack.push(*e);
    }
    c[n - 1].0
}

/// # Safety
/// The CPU must support `I`.
#[inline(always)]
unsafe fn any_isa<L: Leaves, S: StatsSink, I: NodeIsa>(
    nodes: &[WNode],
    leaves: &L,
    r: &RayPrep,
    tmax: f32,
    s: &mut S,
) -> bool {
    if nodes.is_empty() || !r.traceable(tmax) {
        return false;
    }
    // SAFETY (caller): the CPU supports `I`.
    let sr = unsafe { I::prep(r) };
    let mut stack = Stack::<u32>::new();
    let mut cur = 0u32;
    loop {
        if is_leaf(cur) {
            let (first, count) = leaf_range(cur);
            for i in first..first + count {
                if leaves.any(i, r, tmax, s) {
                    return true;
                }
            }
        } else {
            s.node();
            let node = &nodes[cur as usize];
            // SAFETY (caller): the CPU supports `I`.
            let (mask, _) = unsafe { I::test(node, &sr, tmax) };
            if mask != 0 {
                if mask & (mask - 1) == 0 {
                    cur = node.child[mask.trailing_zeros() as usize];
                    continue;
                }
                // Any hit will do: slot order, no sorting (measured faster than near-first).
                let mut m = mask;
                cur = node.child[m.trailing_zeros() as usize];
                m &= m - 1;
                while m != 0 {
                    stack.push(node.child[m.trailing_zeros() as usize]);
                    m &= m - 1;
                }
                continue;
            }
        }
        match stack.pop() {
            Some(c) => cur = c,
            None => return false,
        }
    }
}
