//! Linear BVH (Lauterbach et al. 2009): sort by 30-bit Morton code of the centroid, split each
//! range at the highest differing code bit (at the middle when the codes are equal).

use super::{bounds_of, centers_of, Ctx, Node2, PrimRef};
use rayon::prelude::*;

/// Spreads the low 10 bits of `v` to every third bit.
#[inline]
fn spread(v: u32) -> u32 {
    let mut x = v & 0x3ff;
    x = (x | (x << 16)) & 0x0300_00ff;
    x = (x | (x << 8)) & 0x0300_f00f;
    x = (x | (x << 4)) & 0x030c_30c3;
    x = (x | (x << 2)) & 0x0924_9249;
    x
}

pub(crate) fn build(refs: &mut [PrimRef], ctx: &Ctx) -> Vec<Node2> {
    let cb = centers_of(refs);
    let ext = cb.max - cb.min;
    let scale = glam::Vec3::select(ext.cmpgt(glam::Vec3::ZERO), glam::Vec3::splat(1023.99) / ext, glam::Vec3::ZERO);
    let key = |r: &PrimRef| {
        let q = ((r.center2() - cb.min) * scale).as_uvec3();
        let code = spread(q.x) << 2 | spread(q.y) << 1 | spread(q.z);
        u64::from(code) << 32 | u64::from(r.id)
    };
    let mut keyed: Vec<(u64, PrimRef)> = refs.iter().map(|r| (key(r), *r)).collect();
    if keyed.len() >= ctx.par {
        keyed.par_sort_unstable_by_key(|k| k.0);
    } else {
        keyed.sort_unstable_by_key(|k| k.0);
    }
    let codes: Vec<u32> = keyed.iter().map(|k| (k.0 >> 32) as u32).collect();
    for (dst, (_, r)) in refs.iter_mut().zip(keyed) {
        *dst = r;
    }
    let mut out = Vec::with_capacity(2 * refs.len());
    rec(refs, &codes, 0, ctx, &mut out);
    out
}

fn rec(refs: &[PrimRef], codes: &[u32], first: usize, ctx: &Ctx, out: &mut Vec<Node2>) -> u32 {
    let idx = out.len();
    let n = refs.len();
    out.push(Node2::leaf(crate::Aabb::EMPTY, first as u32, n as u32));
    if n <= ctx.max_leaf.min(4) {
        out[idx].bounds = bounds_of(refs);
        return idx as u32;
    }
    let (a, b) = (codes[0], codes[n - 1]);
    let mid = if a == b {
        n / 2
    } else {
        let bit = 31 - (a ^ b).leading_zeros();
        codes.partition_point(|c| c & (1 << bit) == 0)
    };
    let left = rec(&refs[..mid], &codes[..mid], first, ctx, out);
    let right = rec(&refs[mid..], &codes[mid..], first + mid, ctx, out);
    let bounds = out[left as usize].bounds.union(out[right as usize].bounds);
    out[idx] = Node2 { bounds, left, right, first: 0, count: 0 };
    idx as u32
}
