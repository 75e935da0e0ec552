//! Exact SAH split of a handful of primitives (the bottom levels of every SAH build): sorts
//! indices per axis with insertion sort over cached centres and sweeps cached boxes.

use super::{Ctx, PrimRef};
use crate::Aabb;
use glam::Vec3A;

/// Largest node handled here.
pub(crate) const SMALL: usize = 4;

#[inline(always)]
fn half_area(lo: Vec3A, hi: Vec3A) -> f32 {
    let e = (hi - lo).max(Vec3A::ZERO);
    e.x * e.y + e.y * e.z + e.z * e.x
}

/// Same contract as [`super::topdown::Split::split`] for `2 <= refs.len() <= SMALL`; ties in
/// the sort go to the smaller id, so the result does not depend on the input order.
#[allow(clippy::needless_range_loop)] // `a` indexes vector components, not a slice
pub(crate) fn split_small(refs: &mut [PrimRef], bounds: &Aabb, ctx: &Ctx) -> Option<usize> {
    let n = refs.len();
    debug_assert!((2..=SMALL).contains(&n));
    if n == 2 {
        // One possible split: no sorting needed.
        let cost = refs[0].bounds().half_area() + refs[1].bounds().half_area();
        let split_cost = ctx.ct + ctx.ci * ctx.blocks(1) * cost / bounds.half_area().max(f32::MIN_POSITIVE);
        return (ctx.max_leaf < 2 || split_cost < ctx.ci * ctx.blocks(2)).then_some(1);
    }
    let mut lo = [Vec3A::ZERO; SMALL];
    let mut hi = [Vec3A::ZERO; SMALL];
    let mut c = [Vec3A::ZERO; SMALL];
    for (i, r) in refs.iter().enumerate() {
        (lo[i], hi[i]) = (r.min.into(), r.max.into());
        c[i] = lo[i] + hi[i];
    }
    let mut best: Option<(f32, [u8; SMALL], usize)> = None;
    let mut right = [0.0f32; SMALL];
    for a in 0..3 {
        let mut ord = [0u8; SMALL];
        for i in 0..n {
            // Insertion by (centre, id).
            let key = (c[i][a], refs[i].id);
            let mut j = i;
            while j > 0 {
                let o = ord[j - 1] as usize;
                if (c[o][a], refs[o].id) <= key {
                    break;
                }
                ord[j] = ord[j - 1];
                j -= 1;
            }
            ord[j] = i as u8;
        }
        let (mut l, mut h) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
        for k in (1..n).rev() {
            let o = ord[k] as usize;
            (l, h) = (l.min(lo[o]), h.max(hi[o]));
            right[k] = half_area(l, h) * ctx.blocks(n - k);
        }
        let (mut l, mut h) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
        for k in 1..n {
            let o = ord[k - 1] as usize;
            (l, h) = (l.min(lo[o]), h.max(hi[o]));
            let cost = half_area(l, h) * ctx.blocks(k) + right[k];
            if best.as_ref().is_none_or(|b| cost < b.0) {
                best = Some((cost, ord, k));
            }
        }
    }
    let (cost, ord, mid) = best?;
    let leaf_cost = ctx.ci * ctx.blocks(n);
    let split_cost = ctx.ct + ctx.ci * cost / bounds.half_area().max(f32::MIN_POSITIVE);
    if n <= ctx.max_leaf && leaf_cost <= split_cost {
        return None;
    }
    let mut tmp = [refs[0]; SMALL];
    tmp[..n].copy_from_slice(refs);
    for (dst, &o) in refs.iter_mut().zip(&ord[..n]) {
        *dst = tmp[o as usize];
    }
    Some(mid)
}
