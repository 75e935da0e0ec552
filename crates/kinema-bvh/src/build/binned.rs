//! Binned SAH split (Wald 2007): centroids binned on all three axes, best plane by SAH.
//!
//! Small nodes use fewer bins (at most one per primitive) or, below [`SMALL_SWEEP`], the
//! exact sweep; the bin array is per-thread scratch, so the many small nodes near the leaves
//! cost little.

use super::topdown::Split;
use super::{Ctx, PrimRef};
use crate::Aabb;
use glam::{Vec3, Vec3A};
use rayon::prelude::*;
use std::cell::RefCell;

/// Nodes this small are split by the exact sweep.
const SMALL_SWEEP: usize = super::small::SMALL;

pub(crate) struct Binned {
    pub bins: usize,
}

/// Most bins per axis (the configured count is clamped to it).
const MAX_BINS: usize = 256;

/// Per-axis bin boxes and counts in fixed arrays (indices are masked, so no bounds checks).
struct Bins {
    lo: [[Vec3A; MAX_BINS]; 3],
    hi: [[Vec3A; MAX_BINS]; 3],
    n: [[u32; MAX_BINS]; 3],
    len: usize,
}

impl Bins {
    fn boxed(len: usize) -> Box<Bins> {
        let mut b = Box::new(Bins {
            lo: [[Vec3A::INFINITY; MAX_BINS]; 3],
            hi: [[Vec3A::NEG_INFINITY; MAX_BINS]; 3],
            n: [[0; MAX_BINS]; 3],
            len,
        });
        b.reset(len);
        b
    }

    /// Empties the first `len` bins of every axis and uses only those.
    fn reset(&mut self, len: usize) {
        self.len = len.min(MAX_BINS);
        for a in 0..3 {
            self.lo[a][..self.len].fill(Vec3A::INFINITY);
            self.hi[a][..self.len].fill(Vec3A::NEG_INFINITY);
            self.n[a][..self.len].fill(0);
        }
    }

    fn merge(mut self: Box<Bins>, o: Box<Bins>) -> Box<Bins> {
        for a in 0..3 {
            for i in 0..self.len {
                self.lo[a][i] = self.lo[a][i].min(o.lo[a][i]);
                self.hi[a][i] = self.hi[a][i].max(o.hi[a][i]);
                self.n[a][i] += o.n[a][i];
            }
        }
        self
    }

    #[inline(always)]
    fn fill(&mut self, refs: &[PrimRef], m: &Mapper) {
        for r in refs {
            let (lo, hi) = (Vec3A::from(r.min), Vec3A::from(r.max));
            let k = m.bin(lo + hi);
            for (a, &ka) in k.iter().enumerate() {
                let ka = ka & (MAX_BINS - 1);
                self.lo[a][ka] = self.lo[a][ka].min(lo);
                self.hi[a][ka] = self.hi[a][ka].max(hi);
                self.n[a][ka] += 1;
            }
        }
    }
}

#[inline(always)]
fn half_area(lo: Vec3A, hi: Vec3A) -> f32 {
    let e = (hi - lo).max(Vec3A::ZERO);
    e.x * e.y + e.y * e.z + e.z * e.x
}

thread_local! {
    static SCRATCH: RefCell<(Option<Box<Bins>>, Vec<f32>)> = const { RefCell::new((None, Vec::new())) };
}

/// Maps a doubled centre to a bin per axis.
#[derive(Clone, Copy)]
struct Mapper {
    min: Vec3A,
    scale: Vec3A,
    last: f32,
}

impl Mapper {
    #[inline(always)]
    fn bin(&self, c: Vec3A) -> [usize; 3] {
        // Clamped in float first, so a truncating conversion is exact.
        let f = ((c - self.min) * self.scale).clamp(Vec3A::ZERO, Vec3A::splat(self.last));
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{__m128, __m128i, _mm_cvttps_epi32};
            // SAFETY: SSE2 is part of the x86_64 baseline; no memory is touched.
            let i: __m128i = unsafe { _mm_cvttps_epi32(__m128::from(f)) };
            // SAFETY: __m128i and [i32; 4] have the same size and any bit pattern is valid.
            let a: [i32; 4] = unsafe { std::mem::transmute::<__m128i, [i32; 4]>(i) };
            [a[0] as usize, a[1] as usize, a[2] as usize]
        }
        #[cfg(not(target_arch = "x86_64"))]
        [f.x as usize, f.y as usize, f.z as usize]
    }
}

impl Split for Binned {
    fn split(&self, refs: &mut [PrimRef], bounds: &Aabb, centers: &Aabb, ctx: &Ctx) -> Option<usize> {
        let n = refs.len();
        if n <= 1 {
            return None;
        }
        if n <= SMALL_SWEEP {
            // Exact and cheaper than binning for a handful of primitives.
            return super::small::split_small(refs, bounds, ctx);
        }
        let (cmin, cmax) = (Vec3A::from(centers.min), Vec3A::from(centers.max));
        let ext = cmax - cmin;
        let nb = self.bins.min(n / 4).max(4);
        let scale = Vec3A::select(ext.cmpgt(Vec3A::ZERO), Vec3A::splat(nb as f32 * (1.0 - 1e-6)) / ext, Vec3A::ZERO);
        let m = Mapper { min: cmin, scale, last: (nb - 1) as f32 };
        let best = if n >= ctx.par.saturating_mul(4) {
            let bins = refs
                .par_chunks(8192)
                .map(|c| {
                    let mut b = Bins::boxed(nb);
                    b.fill(c, &m);
                    b
                })
                .reduce(|| Bins::boxed(nb), Bins::merge);
            best_plane(&bins, &mut Vec::new(), ext.into(), ctx)
        } else {
            SCRATCH.with_borrow_mut(|(bins, areas)| {
                let bins = bins.get_or_insert_with(|| Bins::boxed(nb));
                bins.reset(nb);
                bins.fill(refs, &m);
                best_plane(bins, areas, ext.into(), ctx)
            })
        };
        let (axis, plane, cost) = best?;
        let leaf_cost = ctx.ci * ctx.blocks(n);
        let split_cost = ctx.ct + ctx.ci * cost / bounds.half_area().max(f32::MIN_POSITIVE);
        if n <= ctx.max_leaf && leaf_cost <= split_cost {
            return None;
        }
        // `bin_axis(c) < plane` without the conversion: for an integer plane in 1..nb,
        // trunc(clamp(x, 0, nb - 1)) < plane exactly when x < plane.
        let (o, s, p) = (m.min[axis], m.scale[axis], plane as f32);
        Some(partition_refs(refs, |r| (r.min[axis] + r.max[axis] - o) * s < p))
    }
}

thread_local! {
    /// [`partition_refs`]'s buffer for ranges up to [`PARTITION_KEPT`] references (grown to
    /// that and kept: no per-node allocation where nodes are many).
    static PARTITION: RefCell<Vec<PrimRef>> = const { RefCell::new(Vec::new()) };
}

/// Largest range partitioned through the kept per-thread buffer (2 MiB of references);
/// larger ones, a few nodes near the root of a large mesh, get a buffer of their own for the
/// call, so no thread keeps a buffer the size of the largest mesh it ever built.
const PARTITION_KEPT: usize = 1 << 16;

/// Moves the references for which `left` holds to the front (in their order) and the rest
/// to the back (in reverse order); returns how many went to the front. Branch-free through
/// a per-thread buffer: each reference is written to both ends' next free places and one of
/// the two places advances, so random sides cost no mispredicted branches.
fn partition_refs(refs: &mut [PrimRef], left: impl Fn(&PrimRef) -> bool) -> usize {
    let n = refs.len();
    if n > PARTITION_KEPT {
        return partition_through(refs, &mut vec![PrimRef::new(Aabb::EMPTY, 0); n], left);
    }
    PARTITION.with_borrow_mut(|tmp| {
        if tmp.len() < n {
            tmp.resize(n, PrimRef::new(Aabb::EMPTY, 0));
        }
        partition_through(refs, &mut tmp[..n], left)
    })
}

/// [`partition_refs`] through `tmp` (as long as `refs`).
fn partition_through(refs: &mut [PrimRef], tmp: &mut [PrimRef], left: impl Fn(&PrimRef) -> bool) -> usize {
    let (mut l, mut r) = (0usize, refs.len());
    for x in refs.iter() {
        let go = left(x);
        // Both places are free: [l, r) holds no settled reference, and it is not empty.
        tmp[l] = *x;
        tmp[r - 1] = *x;
        l += usize::from(go);
        r -= usize::from(!go);
    }
    refs.copy_from_slice(tmp);
    l
}

/// Best (axis, first bin of the right side, sum of area * blocks) over all planes.
fn best_plane(b: &Bins, right: &mut Vec<f32>, ext: Vec3, ctx: &Ctx) -> Option<(usize, usize, f32)> {
    let nb = b.len;
    let mut best: Option<(usize, usize, f32)> = None;
    right.clear();
    right.resize(nb, 0.0);
    for a in 0..3 {
        if ext[a] <= 0.0 {
            continue;
        }
        let (lo_a, hi_a, n_a) = (&b.lo[a][..nb], &b.hi[a][..nb], &b.n[a][..nb]);
        let (mut lo, mut hi, mut rc) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY, 0u32);
        for i in (1..nb).rev() {
            lo = lo.min(lo_a[i]);
            hi = hi.max(hi_a[i]);
            rc += n_a[i];
            right[i] = half_area(lo, hi) * ctx.blocks(rc as usize);
        }
        let total = rc + n_a[0];
        let (mut lo, mut hi, mut lc) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY, 0u32);
        for i in 1..nb {
            lo = lo.min(lo_a[i - 1]);
            hi = hi.max(hi_a[i - 1]);
            lc += n_a[i - 1];
            if lc == 0 || lc == total {
                continue;
            }
            let cost = half_area(lo, hi) * ctx.blocks(lc as usize) + right[i];
            if best.is_none_or(|(_, _, c)| cost < c) {
                best = Some((a, i, cost));
            }
        }
    }
    best
}
