//! Ordered 8-wide traversal shared by BLAS and TLAS: closest hit and any hit.

use crate::kernel::KernelIsa;
use crate::prep::RayPrep;
use crate::ray::StatsSink;
use crate::slab::{Kernel, Portable};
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
    /// Tests item `i` with the kernels of `I`; updates `hit` under the closest-hit order and
    /// returns true if it did. `tmax` bounds the accepted `t` (it is at most `hit.t`).
    ///
    /// # Safety
    /// The CPU must support `I`.
    unsafe fn closest<S: StatsSink, I: Kernel>(
        &self,
        i: usize,
        r: &RayPrep,
        tmax: f32,
        hit: &mut Hit,
        s: &mut S,
    ) -> bool;
    /// True when item `i` has a hit with `t` in `[tmin, tmax]`.
    ///
    /// # Safety
    /// The CPU must support `I`.
    unsafe fn any<S: StatsSink, I: Kernel>(&self, i: usize, r: &RayPrep, tmax: f32, s: &mut S) -> bool;
}

/// Closest hit within `[r.tmin, min(tmax, hit.t)]`; returns true when `hit` changed. Runs on
/// the calling thread's kernel path ([`KernelIsa::current`]); a TLAS's BLAS queries run
/// inside the same path's function.
#[inline(always)]
pub(crate) fn closest<L: Leaves, S: StatsSink>(
    nodes: &[WNode],
    leaves: &L,
    r: &RayPrep,
    tmax: f32,
    hit: &mut Hit,
    s: &mut S,
) -> bool {
    // SAFETY: `current` only returns paths the CPU supports (checked when chosen).
    unsafe {
        match KernelIsa::current() {
            #[cfg(target_arch = "x86_64")]
            KernelIsa::Avx512 => x86::closest_avx512(nodes, leaves, r, tmax, hit, s),
            #[cfg(target_arch = "x86_64")]
            KernelIsa::Avx2 => x86::closest_avx2(nodes, leaves, r, tmax, hit, s),
            #[cfg(target_arch = "x86_64")]
            KernelIsa::Sse2 => closest_out_of_line::<L, S, crate::slab::Sse>(nodes, leaves, r, tmax, hit, s),
            _ => closest_out_of_line::<L, S, Portable>(nodes, leaves, r, tmax, hit, s),
        }
    }
}

/// True when anything is hit within `[r.tmin, tmax]` (early exit), on the thread's path.
#[inline(always)]
pub(crate) fn any<L: Leaves, S: StatsSink>(nodes: &[WNode], leaves: &L, r: &RayPrep, tmax: f32, s: &mut S) -> bool {
    // SAFETY: `current` only returns paths the CPU supports.
    unsafe {
        match KernelIsa::current() {
            #[cfg(target_arch = "x86_64")]
            KernelIsa::Avx512 => x86::any_avx512(nodes, leaves, r, tmax, s),
            #[cfg(target_arch = "x86_64")]
            KernelIsa::Avx2 => x86::any_avx2(nodes, leaves, r, tmax, s),
            #[cfg(target_arch = "x86_64")]
            KernelIsa::Sse2 => any_out_of_line::<L, S, crate::slab::Sse>(nodes, leaves, r, tmax, s),
            _ => any_out_of_line::<L, S, Portable>(nodes, leaves, r, tmax, s),
        }
    }
}

/// [`closest_isa`] as one function of its own (not inlined into every caller: each caller
/// holds only the dispatch, whatever the path).
///
/// # Safety
/// The CPU must support `I`.
#[inline(never)]
unsafe fn closest_out_of_line<L: Leaves, S: StatsSink, I: Kernel>(
    nodes: &[WNode],
    leaves: &L,
    r: &RayPrep,
    tmax: f32,
    hit: &mut Hit,
    s: &mut S,
) -> bool {
    // SAFETY (caller): the CPU supports `I`.
    unsafe { closest_isa::<L, S, I>(nodes, leaves, r, tmax, hit, s) }
}

/// [`any_isa`] as one function of its own.
///
/// # Safety
/// The CPU must support `I`.
#[inline(never)]
unsafe fn any_out_of_line<L: Leaves, S: StatsSink, I: Kernel>(
    nodes: &[WNode],
    leaves: &L,
    r: &RayPrep,
    tmax: f32,
    s: &mut S,
) -> bool {
    // SAFETY (caller): the CPU supports `I`.
    unsafe { any_isa::<L, S, I>(nodes, leaves, r, tmax, s) }
}

/// The whole traversal (nodes, leaves and, under a TLAS, every BLAS) compiled for AVX2 and
/// for AVX-512: one function per path, so no call inside it changes instruction set.
#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{any_isa, closest_isa, Leaves};
    use crate::prep::RayPrep;
    use crate::ray::StatsSink;
    use crate::slab_x86::{Avx2, Avx512};
    use crate::wide::WNode;
    use crate::Hit;

    /// # Safety
    /// The CPU must support AVX2, FMA, BMI1/2 and LZCNT.
    #[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt")]
    pub(super) unsafe fn closest_avx2<L: Leaves, S: StatsSink>(
        nodes: &[WNode],
        leaves: &L,
        r: &RayPrep,
        tmax: f32,
        hit: &mut Hit,
        s: &mut S,
    ) -> bool {
        // SAFETY (caller): the features above are available.
        unsafe { closest_isa::<L, S, Avx2>(nodes, leaves, r, tmax, hit, s) }
    }

    /// # Safety
    /// As [`closest_avx2`].
    #[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt")]
    pub(super) unsafe fn any_avx2<L: Leaves, S: StatsSink>(
        nodes: &[WNode],
        leaves: &L,
        r: &RayPrep,
        tmax: f32,
        s: &mut S,
    ) -> bool {
        // SAFETY (caller): the features above are available.
        unsafe { any_isa::<L, S, Avx2>(nodes, leaves, r, tmax, s) }
    }

    /// # Safety
    /// The CPU must support [`closest_avx2`]'s features and AVX-512 F, VL, BW and DQ.
    #[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,avx512f,avx512vl,avx512bw,avx512dq")]
    pub(super) unsafe fn closest_avx512<L: Leaves, S: StatsSink>(
        nodes: &[WNode],
        leaves: &L,
        r: &RayPrep,
        tmax: f32,
        hit: &mut Hit,
        s: &mut S,
    ) -> bool {
        // SAFETY (caller): the features above are available.
        unsafe { closest_isa::<L, S, Avx512>(nodes, leaves, r, tmax, hit, s) }
    }

    /// # Safety
    /// As [`closest_avx512`].
    #[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,avx512f,avx512vl,avx512bw,avx512dq")]
    pub(super) unsafe fn any_avx512<L: Leaves, S: StatsSink>(
        nodes: &[WNode],
        leaves: &L,
        r: &RayPrep,
        tmax: f32,
        s: &mut S,
    ) -> bool {
        // SAFETY (caller): the features above are available.
        unsafe { any_isa::<L, S, Avx512>(nodes, leaves, r, tmax, s) }
    }
}

/// # Safety
/// The CPU must support `I`.
#[inline(always)]
pub(crate) unsafe fn closest_isa<L: Leaves, S: StatsSink, I: Kernel>(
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
    let mut tcull = widen(tmax);
    let mut stack = Stack::<(u32, f32)>::new();
    let mut cur = 0u32;
    let mut found = false;
    loop {
        if is_leaf(cur) {
            let (first, count) = leaf_range(cur);
            for i in first..first + count {
                // SAFETY (caller): the CPU supports `I`.
                if unsafe { leaves.closest::<S, I>(i, r, tmax, hit, s) } {
                    found = true;
                    tmax = tmax.min(hit.t);
                    tcull = widen(tmax);
                }
            }
        } else {
            s.node();
            let node = &nodes[cur as usize];
            // SAFETY (caller): the CPU supports `I`.
            let (mask, tn) = unsafe { I::test(node, &sr, tcull) };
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
            if d <= tcull {
                cur = c;
                break;
            }
        }
    }
}

/// Relative slack of the box culling distance over the closest hit so far.
///
/// A box's entry distance and a triangle's `t` round differently (each within a few ulps of
/// the exact value), so a box holding a triangle that *ties* the hit so far (the same `t` at a
/// shared vertex or edge, where the smaller primitive index wins) could compute an entry
/// distance just past that `t` and be culled: then which tied triangle is reported would
/// depend on the tree's shape, and a refitted tree would disagree with a rebuilt one (found
/// by the kernel-path tests' rays along edges). Culling at `t + |t| * 2^-16` keeps every such
/// box; the leaves still accept hits against the exact `t`.
const CULL_SLACK: f32 = 1.0 / 65536.0;

/// The culling distance for boxes when hits are accepted up to `t`.
#[inline(always)]
pub(crate) fn widen(t: f32) -> f32 {
    t + t.abs() * CULL_SLACK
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
pub(crate) unsafe fn any_isa<L: Leaves, S: StatsSink, I: Kernel>(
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
    let tcull = widen(tmax);
    let mut stack = Stack::<u32>::new();
    let mut cur = 0u32;
    loop {
        if is_leaf(cur) {
            let (first, count) = leaf_range(cur);
            for i in first..first + count {
                // SAFETY (caller): the CPU supports `I`.
                if unsafe { leaves.any::<S, I>(i, r, tmax, s) } {
                    return true;
                }
            }
        } else {
            s.node();
            let node = &nodes[cur as usize];
            // SAFETY (caller): the CPU supports `I`.
            let (mask, _) = unsafe { I::test(node, &sr, tcull) };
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
