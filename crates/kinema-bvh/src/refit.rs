//! Refit of the traced 8-wide layout: one sweep from the deepest level to the root, each
//! level in parallel when it is large.

use crate::wide::{is_leaf, leaf_range, Wide, EMPTY, W};
use crate::Aabb;
use rayon::prelude::*;

/// Nodes per level from which a level is refitted with rayon.
const PAR_LEVEL: usize = 512;

/// Recomputes every slot box of `w` from the primitive boxes `prim_box(slot)` (slots in BVH
/// order). With `parallel`, large levels run on the rayon pool.
pub(crate) fn refit<F: Fn(usize) -> Aabb + Sync>(w: &mut Wide, prim_box: F, parallel: bool) {
    // Taken out and put back (not cloned): a refit allocates nothing.
    let levels = std::mem::take(&mut w.levels);
    for d in (0..levels.len().saturating_sub(1)).rev() {
        let (start, end) = (levels[d] as usize, levels[d + 1] as usize);
        let (upper, lower) = w.nodes.split_at_mut(end);
        let cur = &mut upper[start..];
        let lower = &*lower;
        let fix = |n: &mut crate::wide::WNode| {
            for i in 0..W {
                let c = n.child[i];
                if c == EMPTY {
                    continue;
                }
                let b = if is_leaf(c) {
                    let (first, count) = leaf_range(c);
                    (first..first + count).fold(Aabb::EMPTY, |b, p| b.union(prim_box(p)))
                } else {
                    lower[c as usize - end].bounds()
                };
                n.set_slot_box(i, b);
            }
        };
        if parallel && cur.len() >= PAR_LEVEL {
            cur.par_iter_mut().with_min_len(64).for_each(fix);
        } else {
            cur.iter_mut().for_each(fix);
        }
    }
    w.levels = levels;
}
