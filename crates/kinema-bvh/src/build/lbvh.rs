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
    let codes = morton_sort(refs, refs.len() >= ctx.par);
    let mut out = Vec::with_capacity(2 * refs.len());
    rec(refs, &codes, 0, ctx, &mut out);
    out
}

/// Sorts `refs` by the 30-bit Morton code of their centres (ties keep the input order; on
/// rayon when `parallel`) and returns the codes in the new order.
pub(crate) fn morton_sort(refs: &mut [PrimRef], parallel: bool) -> Vec<u32> {
    // One scale for all three axes (the cube around the centres): stretching a flat set of
    // centres (a crowd on a floor) to fill the thin axis would make that axis's low bits,
    // noise, decide the curve's order at every level.
    let cb = centers_of(refs);
    let ext = (cb.max - cb.min).max_element();
    let scale = glam::Vec3::splat(if ext > 0.0 { 1023.99 / ext } else { 0.0 });
    // Code in the high half, input position in the low half: sorting plain u64 keys is much
    // cheaper than moving 32-byte references, and ties keep the input order.
    let key = |(i, r): (usize, &PrimRef)| {
        let q = ((r.center2() - cb.min) * scale).as_uvec3();
        let code = spread(q.x) << 2 | spread(q.y) << 1 | spread(q.z);
        u64::from(code) << 32 | i as u64
    };
    let mut keys: Vec<u64> = refs.iter().enumerate().map(key).collect();
    if parallel {
        keys.par_sort_unstable();
    } else {
        keys.sort_unstable();
    }
    let orig = refs.to_vec();
    for (dst, k) in refs.iter_mut().zip(&keys) {
        *dst = orig[(k & 0xffff_ffff) as usize];
    }
    keys.iter().map(|k| (k >> 32) as u32).collect()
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
