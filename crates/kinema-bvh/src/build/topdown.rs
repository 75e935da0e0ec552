//! The top-down recursion shared by the SAH builders, parallel (rayon) above a size threshold.

use super::{bounds_and_centers, Ctx, Node2, PrimRef};
use crate::Aabb;

/// Chooses how to split a node's primitives.
pub(crate) trait Split: Sync {
    /// Reorders `refs` and returns the split point (`1..len`), or `None` for a leaf. `bounds` is
    /// the union of the boxes, `centers` the box of the doubled centres. Should return a split
    /// when `refs.len() > ctx.max_leaf` (the caller halves the node otherwise).
    fn split(&self, refs: &mut [PrimRef], bounds: &Aabb, centers: &Aabb, ctx: &Ctx) -> Option<usize>;
}

/// Builds the tree for `refs`; root at index 0.
pub(crate) fn build<S: Split>(s: &S, refs: &mut [PrimRef], ctx: &Ctx) -> Vec<Node2> {
    let mut out = Vec::with_capacity(2 * refs.len() / ctx.max_leaf.max(1) + 1);
    rec(s, refs, 0, 0, ctx, &mut out);
    out
}

/// Below this binary depth the SAH may split as it likes; deeper, nodes are halved, which
/// bounds the depth by `MEDIAN_DEPTH + log2(MAX_PRIMS)` (what the traversal stack assumes).
pub(crate) const MEDIAN_DEPTH: u32 = 64;

fn rec<S: Split>(s: &S, refs: &mut [PrimRef], first: u32, depth: u32, ctx: &Ctx, out: &mut Vec<Node2>) -> u32 {
    let idx = out.len();
    let (bounds, centers) = bounds_and_centers(refs);
    out.push(Node2::leaf(bounds, first, refs.len() as u32));
    let n = refs.len();
    let choice = if depth < MEDIAN_DEPTH { s.split(refs, &bounds, &centers, ctx) } else { None };
    let mid = match choice {
        Some(m) if m > 0 && m < n => m,
        _ if n > ctx.max_leaf => n / 2,
        _ => return idx as u32,
    };
    let (l, r) = refs.split_at_mut(mid);
    let (left, right) = if n >= ctx.par {
        let (lv, rv) =
            rayon::join(|| sub(s, l, first, depth + 1, ctx), || sub(s, r, first + mid as u32, depth + 1, ctx));
        (append(out, lv), append(out, rv))
    } else {
        let left = rec(s, l, first, depth + 1, ctx, out);
        let right = rec(s, r, first + mid as u32, depth + 1, ctx, out);
        (left, right)
    };
    out[idx] = Node2 { bounds, left, right, first: 0, count: 0 };
    idx as u32
}

fn sub<S: Split>(s: &S, refs: &mut [PrimRef], first: u32, depth: u32, ctx: &Ctx) -> Vec<Node2> {
    let mut v = Vec::with_capacity(2 * refs.len() / ctx.max_leaf.max(1) + 1);
    rec(s, refs, first, depth, ctx, &mut v);
    v
}

/// Appends a subtree built with root 0, shifting its child indices; returns the new root index.
pub(crate) fn append(out: &mut Vec<Node2>, sub: Vec<Node2>) -> u32 {
    let off = out.len() as u32;
    out.extend(sub.into_iter().map(|mut n| {
        if !n.is_leaf() {
            n.left += off;
            n.right += off;
        }
        n
    }));
    off
}
