//! Full-sweep SAH split: sort centroids on each axis and evaluate every plane.

use super::topdown::Split;
use super::{Ctx, PrimRef};
use crate::Aabb;

pub(crate) struct Sweep;

/// Nodes up to this size sweep with stack scratch (the binned builder uses the sweep for them).
pub(crate) const SMALL: usize = 16;

fn sort_axis(refs: &mut [PrimRef], a: usize) {
    refs.sort_unstable_by(|x, y| x.center2()[a].total_cmp(&y.center2()[a]).then(x.id.cmp(&y.id)));
}

impl Split for Sweep {
    fn split(&self, refs: &mut [PrimRef], bounds: &Aabb, _centers: &Aabb, ctx: &Ctx) -> Option<usize> {
        let n = refs.len();
        if n <= 1 {
            return None;
        }
        if n <= super::small::SMALL {
            return super::small::split_small(refs, bounds, ctx);
        }
        let mut small = [0.0f32; SMALL];
        let mut big = Vec::new();
        let right: &mut [f32] = if n <= SMALL {
            &mut small[..n]
        } else {
            big.resize(n, 0.0);
            &mut big
        };
        let mut best: Option<(usize, usize, f32)> = None;
        for a in 0..3 {
            sort_axis(refs, a);
            let mut rb = Aabb::EMPTY;
            for i in (1..n).rev() {
                rb = rb.union(refs[i].bounds());
                right[i] = rb.half_area() * ctx.blocks(n - i);
            }
            let mut lb = Aabb::EMPTY;
            for i in 1..n {
                lb = lb.union(refs[i - 1].bounds());
                let cost = lb.half_area() * ctx.blocks(i) + right[i];
                if best.is_none_or(|(_, _, c)| cost < c) {
                    best = Some((a, i, cost));
                }
            }
        }
        let (axis, mid, cost) = best?;
        let leaf_cost = ctx.ci * ctx.blocks(n);
        let split_cost = ctx.ct + ctx.ci * cost / bounds.half_area().max(f32::MIN_POSITIVE);
        if n <= ctx.max_leaf && leaf_cost <= split_cost {
            return None;
        }
        if axis != 2 {
            sort_axis(refs, axis);
        }
        Some(mid)
    }
}
