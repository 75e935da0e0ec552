//! Binned SAH split (Wald 2007): centroids binned on all three axes, best plane by SAH.
//!
//! Small nodes use fewer bins (at most one per primitive) or, below [`SMALL_SWEEP`], the
//! exact sweep; the bin array is per-thread scratch, so the many small nodes near the leaves
//! cost little.

use super::topdown::Split;
use super::{partition, Ctx, PrimRef};
use crate::Aabb;
use glam::{Vec3, Vec3A};
use rayon::prelude::*;
use std::cell::RefCell;

/// Nodes this small are split by the exact sweep.
const SMALL_SWEEP: usize = super::small::SMALL;

pub(crate) struct Binned {
    pub bins: usize,
}

/// One bin: a box and a count per axis.
#[derive(Clone, Copy)]
struct Bin {
    lo: [Vec3A; 3],
    hi: [Vec3A; 3],
    n: [u32; 3],
}

const EMPTY_BIN: Bin = Bin { lo: [Vec3A::INFINITY; 3], hi: [Vec3A::NEG_INFINITY; 3], n: [0; 3] };

fn reset(bins: &mut Vec<Bin>, n: usize) {
    bins.clear();
    bins.resize(n, EMPTY_BIN);
}

fn merge(mut a: Vec<Bin>, b: Vec<Bin>) -> Vec<Bin> {
    for (x, y) in a.iter_mut().zip(&b) {
        for k in 0..3 {
            x.lo[k] = x.lo[k].min(y.lo[k]);
            x.hi[k] = x.hi[k].max(y.hi[k]);
            x.n[k] += y.n[k];
        }
    }
    a
}

fn fill(bins: &mut [Bin], refs: &[PrimRef], m: &Mapper) {
    for r in refs {
        let (lo, hi) = (Vec3A::from(r.min), Vec3A::from(r.max));
        let k = m.bin(r.center2());
        for (a, &ka) in k.iter().enumerate() {
            if let Some(b) = bins.get_mut(ka) {
                b.lo[a] = b.lo[a].min(lo);
                b.hi[a] = b.hi[a].max(hi);
                b.n[a] += 1;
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
    static SCRATCH: RefCell<(Vec<Bin>, Vec<f32>)> = const { RefCell::new((Vec::new(), Vec::new())) };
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
    fn bin(&self, c: Vec3) -> [usize; 3] {
        // Clamped in float first, so the conversions cannot saturate.
        let f = ((Vec3A::from(c) - self.min) * self.scale).clamp(Vec3A::ZERO, Vec3A::splat(self.last));
        [f.x as usize, f.y as usize, f.z as usize]
    }

    #[inline(always)]
    fn bin_axis(&self, c: Vec3, a: usize) -> usize {
        ((c[a] - self.min[a]) * self.scale[a]).clamp(0.0, self.last) as usize
    }
}

impl Split for Binned {
    fn split(&self, refs: &mut [PrimRef], bounds: &Aabb, ctx: &Ctx) -> Option<usize> {
        let n = refs.len();
        if n <= 1 {
            return None;
        }
        if n <= SMALL_SWEEP {
            // Exact and cheaper than binning for a handful of primitives.
            return super::small::split_small(refs, bounds, ctx);
        }
        let (cmin, cmax) = refs.iter().fold((Vec3A::INFINITY, Vec3A::NEG_INFINITY), |(lo, hi), r| {
            let c = Vec3A::from(r.center2());
            (lo.min(c), hi.max(c))
        });
        let ext = cmax - cmin;
        let nb = self.bins.min(n).max(2);
        let scale = Vec3A::select(ext.cmpgt(Vec3A::ZERO), Vec3A::splat(nb as f32 * (1.0 - 1e-6)) / ext, Vec3A::ZERO);
        let m = Mapper { min: cmin, scale, last: (nb - 1) as f32 };
        let best = if n >= ctx.par.saturating_mul(4) {
            let bins = refs
                .par_chunks(8192)
                .map(|c| {
                    let mut b = vec![EMPTY_BIN; nb];
                    fill(&mut b, c, &m);
                    b
                })
                .reduce(|| vec![EMPTY_BIN; nb], merge);
            best_plane(&bins, &mut Vec::new(), ext.into(), ctx)
        } else {
            SCRATCH.with_borrow_mut(|(bins, areas)| {
                reset(bins, nb);
                fill(bins, refs, &m);
                best_plane(bins, areas, ext.into(), ctx)
            })
        };
        let (axis, plane, cost) = best?;
        let leaf_cost = ctx.ci * ctx.blocks(n);
        let split_cost = ctx.ct + ctx.ci * cost / bounds.half_area().max(f32::MIN_POSITIVE);
        if n <= ctx.max_leaf && leaf_cost <= split_cost {
            return None;
        }
        Some(partition(refs, |r| m.bin_axis(r.center2(), axis) < plane))
    }
}

/// Best (axis, first bin of the right side, sum of area * blocks) over all planes.
fn best_plane(bins: &[Bin], right: &mut Vec<f32>, ext: Vec3, ctx: &Ctx) -> Option<(usize, usize, f32)> {
    let nb = bins.len();
    let mut best: Option<(usize, usize, f32)> = None;
    right.clear();
    right.resize(nb, 0.0);
    for a in 0..3 {
        if ext[a] <= 0.0 {
            continue;
        }
        let (mut lo, mut hi, mut rc) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY, 0u32);
        for (b, r) in bins.iter().zip(right.iter_mut()).skip(1).rev() {
            lo = lo.min(b.lo[a]);
            hi = hi.max(b.hi[a]);
            rc += b.n[a];
            *r = half_area(lo, hi) * ctx.blocks(rc as usize);
        }
        let total = rc + bins[0].n[a];
        let (mut lo, mut hi, mut lc) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY, 0u32);
        for (i, (b, &ra)) in bins.iter().zip(right.iter().skip(1)).enumerate() {
            lo = lo.min(b.lo[a]);
            hi = hi.max(b.hi[a]);
            lc += b.n[a];
            if lc == 0 || lc == total {
                continue;
            }
            let cost = half_area(lo, hi) * ctx.blocks(lc as usize) + ra;
            if best.is_none_or(|(_, _, c)| cost < c) {
                best = Some((a, i + 1, cost));
            }
        }
    }
    best
}
