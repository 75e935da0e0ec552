//! Binary BVH builders: stateless functions from primitive boxes to a plain binary tree.
//!
//! Every builder reorders a slice of [`PrimRef`] (box + original id) and returns [`Node2`]s
//! whose leaves address contiguous ranges of that slice. The binary tree is then collapsed to
//! the traced 8-wide layout by [`crate::wide`].

mod binned;
mod lbvh;
mod small;
mod temporal;
pub(crate) use temporal::{build as build_temporal, PoseBoxes};
mod sweep;
mod topdown;
pub(crate) mod wide_sah;

use crate::{Aabb, BuildConfig, Builder};
use glam::Vec3;

/// One primitive's box and its index in the caller's order (32 bytes).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub(crate) struct PrimRef {
    pub min: Vec3,
    pub id: u32,
    pub max: Vec3,
    pad: u32,
}

const _: () = assert!(std::mem::size_of::<PrimRef>() == 32);

impl PrimRef {
    #[inline]
    pub fn new(b: Aabb, id: u32) -> Self {
        Self { min: b.min, id, max: b.max, pad: 0 }
    }

    #[inline(always)]
    pub fn bounds(&self) -> Aabb {
        Aabb::new(self.min, self.max)
    }

    /// Twice the centre (the factor does not matter to any builder).
    #[inline(always)]
    pub fn center2(&self) -> Vec3 {
        self.min + self.max
    }
}

/// A binary node: interior when `count == 0` (children `left`, `right`), else a leaf over
/// `refs[first .. first + count]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Node2 {
    pub bounds: Aabb,
    pub left: u32,
    pub right: u32,
    pub first: u32,
    pub count: u32,
}

impl Node2 {
    pub fn leaf(bounds: Aabb, first: u32, count: u32) -> Self {
        Self { bounds, left: 0, right: 0, first, count }
    }
    pub fn is_leaf(&self) -> bool {
        self.count > 0
    }
}

/// Shared knobs for one build, with clamped values.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ctx {
    pub max_leaf: usize,
    pub ct: f32,
    pub ci: f32,
    pub par: usize,
    /// log2 of the primitives tested together in a leaf (2 for 4-triangle packets): the SAH
    /// counts blocks.
    pub block_shift: u32,
}

impl Ctx {
    pub fn new(cfg: &BuildConfig, block: usize) -> Self {
        Self {
            max_leaf: cfg.leaf_size(),
            ct: cfg.traversal_cost.max(0.0),
            ci: cfg.intersection_cost.max(1e-6),
            par: if cfg.parallel_threshold == 0 { usize::MAX } else { cfg.parallel_threshold },
            block_shift: block.max(1).next_power_of_two().trailing_zeros(),
        }
    }

    /// SAH weight of `n` primitives: the number of blocks they fill.
    #[inline(always)]
    pub fn blocks(&self, n: usize) -> f32 {
        ((n + (1 << self.block_shift) - 1) >> self.block_shift) as f32
    }
}

/// Builds a binary tree over `refs` (reordered in place). Root is node 0; empty for no refs.
/// `block` primitives are tested together in a leaf (the SAH counts blocks).
pub(crate) fn build_binary(refs: &mut [PrimRef], cfg: &BuildConfig, block: usize) -> Vec<Node2> {
    if refs.is_empty() {
        return Vec::new();
    }
    let ctx = Ctx::new(cfg, block);
    match cfg.builder {
        Builder::BinnedSah { bins } => {
            let split = binned::Binned { bins: bins.clamp(2, 256) as usize };
            topdown::build(&split, refs, &ctx)
        }
        Builder::SweepSah => topdown::build(&sweep::Sweep, refs, &ctx),
        Builder::Lbvh => lbvh::build(refs, &ctx),
    }
}

/// The union of the boxes of `refs`.
pub(crate) fn bounds_of(refs: &[PrimRef]) -> Aabb {
    let (lo, hi) = refs.iter().fold((glam::Vec3A::INFINITY, glam::Vec3A::NEG_INFINITY), |(lo, hi), r| {
        (lo.min(r.min.into()), hi.max(r.max.into()))
    });
    Aabb::new(lo.into(), hi.into())
}

/// The union of the boxes of `refs` and the box of their (doubled) centres, in one pass.
pub(crate) fn bounds_and_centers(refs: &[PrimRef]) -> (Aabb, Aabb) {
    let inf = (glam::Vec3A::INFINITY, glam::Vec3A::NEG_INFINITY);
    let ((lo, hi), (clo, chi)) = refs.iter().fold((inf, inf), |((lo, hi), (clo, chi)), r| {
        let (a, b) = (glam::Vec3A::from(r.min), glam::Vec3A::from(r.max));
        let c = a + b;
        ((lo.min(a), hi.max(b)), (clo.min(c), chi.max(c)))
    });
    (Aabb::new(lo.into(), hi.into()), Aabb::new(clo.into(), chi.into()))
}

/// The box of the (doubled) centres of `refs`.
pub(crate) fn centers_of(refs: &[PrimRef]) -> Aabb {
    refs.iter().fold(Aabb::EMPTY, |b, r| b.grow(r.center2()))
}

/// In-place (unstable, deterministic) partition; returns the count for which `pred` holds
/// (moved to the front).
pub(crate) fn partition<T, F: FnMut(&T) -> bool>(v: &mut [T], mut pred: F) -> usize {
    // Hoare's scheme: each misplaced pair costs one swap.
    let (mut i, mut j) = (0, v.len());
    loop {
        while i < j && pred(&v[i]) {
            i += 1;
        }
        while i < j && !pred(&v[j - 1]) {
            j -= 1;
        }
        if i >= j {
            return i;
        }
        v.swap(i, j - 1);
        i += 1;
        j -= 1;
    }
}

#[cfg(test)]
mod tests;
