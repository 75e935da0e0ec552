//! Refit with tree rotations (Kopta, Ize, Spjut, Brunvand, Davis and Kensler 2012, "Fast,
//! Effective BVH Updates for Animated Scenes"): a bottom-up refit of a binary tree that, at
//! each node, swaps a child with a grandchild (or two grandchildren) when that lowers the
//! node's SAH cost, then collapses the binary tree to the traced 8-wide layout.
//!
//! The binary tree is kept beside the traced layout between frames (it is where the
//! rotations accumulate); it is made from the 8-wide tree the first time, by pairing each
//! wide node's children greedily by smallest union area.

use crate::build::Node2;
use crate::wide::{collapse_into, is_leaf, leaf_range, Wide, EMPTY, W};
use crate::{Aabb, Blas, BvhError};
use glam::Vec3;

impl Blas {
    /// Moves the vertices to `positions` (as [`Blas::refit`]) and refits with tree rotations:
    /// one bottom-up pass over a binary form of the tree that, at every node, applies the
    /// child/grandchild swap lowering SAH most (Kopta et al. 2012), then collapses it to the
    /// traced 8-wide layout again. Hits are those of a rebuild (the tree changes, the
    /// triangles do not); the tree's SAH stays lower than a plain refit's on meshes whose
    /// parts move relative to each other. Returns the number of swaps made.
    ///
    /// The binary tree is made from the traced one on the first call and kept (see
    /// [`Blas::memory_bytes`]); a rebuild drops it. Costs O(nodes) more than [`Blas::refit`]
    /// (the collapse and one allocation of the new layout), on one thread.
    ///
    /// # Errors
    /// As [`Blas::refit`]; on error the BLAS is unchanged.
    pub fn refit_rotate(&mut self, positions: &[Vec3]) -> Result<usize, BvhError> {
        self.move_vertices(positions)?;
        let mut bin = self.bin.take().unwrap_or_else(|| binary_from_wide(&self.wide));
        // Rotations move subtrees: the partial update's per-node references no longer apply.
        self.partial = None;
        let boxes = &self.packet_boxes;
        let swaps = refit_rotate(&mut bin, |i| boxes[i]);
        collapse_into(&bin, &mut self.wide);
        self.bin = Some(bin);
        Ok(swaps)
    }
}

/// A swap that lowers SAH must lower it by more than this fraction of the node's area, so
/// rounding never makes two boxes trade places back and forth.
const MIN_GAIN: f32 = 1e-6;

/// Rebuilds a binary tree (root at index 0) equivalent to `w`: the same leaves (packet
/// ranges) under the same wide nodes, each wide node's children paired greedily. Empty for
/// an empty tree.
pub(crate) fn binary_from_wide(w: &Wide) -> Vec<Node2> {
    let mut bin = Vec::with_capacity(w.nodes.len() * W);
    if w.nodes.is_empty() {
        return bin;
    }
    bin.push(Node2::leaf(Aabb::EMPTY, 0, 0));
    // Each wide node's slots become binary items, paired into one subtree whose root is
    // written to the index its parent reserved for it (`dest`).
    let mut stack = vec![(0usize, 0usize)];
    while let Some((wi, dest)) = stack.pop() {
        let node = &w.nodes[wi];
        let used: Vec<u32> = node.child.iter().copied().filter(|&c| c != EMPTY).collect();
        if let [c] = used[..] {
            if !is_leaf(c) {
                // A lone interior slot: its node takes the reserved index itself.
                stack.push((c as usize, dest));
                continue;
            }
        }
        let mut items: Vec<(usize, Aabb)> = Vec::with_capacity(W);
        for i in 0..W {
            let c = node.child[i];
            if c == EMPTY {
                continue;
            }
            let b = node.slot_box(i);
            bin.push(if is_leaf(c) {
                let (first, count) = leaf_range(c);
                Node2::leaf(b, first as u32, count as u32)
            } else {
                Node2::leaf(b, 0, 0)
            });
            let at = bin.len() - 1;
            if !is_leaf(c) {
                stack.push((c as usize, at));
            }
            items.push((at, b));
        }
        pair_into(&mut bin, items, dest);
    }
    bin
}

/// Pairs `items` (node index, box) by smallest union area until one is left, and moves that
/// one to `dest` (a reserved slot). An interior item's own node is filled in later by the
/// caller's stack, so a single item is moved by marking `dest` as its stand-in.
fn pair_into(bin: &mut Vec<Node2>, mut items: Vec<(usize, Aabb)>, dest: usize) {
    while items.len() > 2 {
        let mut best = (f32::INFINITY, 0, 1);
        for a in 0..items.len() {
            for b in a + 1..items.len() {
                let area = items[a].1.union(items[b].1).half_area();
                if area < best.0 {
                    best = (area, a, b);
                }
            }
        }
        let (_, a, b) = best;
        let bounds = items[a].1.union(items[b].1);
        bin.push(Node2 { bounds, left: items[a].0 as u32, right: items[b].0 as u32, first: 0, count: 0 });
        items[a] = (bin.len() - 1, bounds);
        items.swap_remove(b);
    }
    // At most two are left: a pair, or a lone leaf (the root of a tiny mesh) standing at
    // `dest` itself.
    bin[dest] = match (items.first(), items.get(1)) {
        (Some(&(l, lb)), Some(&(r, rb))) => {
            Node2 { bounds: lb.union(rb), left: l as u32, right: r as u32, first: 0, count: 0 }
        }
        (Some(&(only, _)), None) => bin[only],
        _ => Node2::leaf(Aabb::EMPTY, 0, 0),
    };
}

/// Recomputes every box of `bin` bottom-up from the packet boxes `prim_box(slot)`, trying
/// the six child/grandchild swaps at each interior node and applying the one that lowers
/// the SAH most. Returns the number of swaps made.
pub(crate) fn refit_rotate(bin: &mut [Node2], prim_box: impl Fn(usize) -> Aabb) -> usize {
    if bin.is_empty() {
        return 0;
    }
    let mut swaps = 0;
    // Iterative post-order: (node, children done).
    let mut stack = vec![(0usize, false)];
    while let Some((i, done)) = stack.pop() {
        let n = bin[i];
        if n.is_leaf() {
            let (first, count) = (n.first as usize, n.count as usize);
            bin[i].bounds = (first..first + count).fold(Aabb::EMPTY, |b, p| b.union(prim_box(p)));
        } else if !done {
            stack.push((i, true));
            stack.push((n.left as usize, false));
            stack.push((n.right as usize, false));
        } else {
            swaps += usize::from(rotate(bin, i));
            let n = bin[i];
            bin[i].bounds = bin[n.left as usize].bounds.union(bin[n.right as usize].bounds);
        }
    }
    swaps
}

/// Interior node `i` whose children and grandchildren have their boxes: applies the best
/// SAH-lowering swap, if any. True when it swapped.
fn rotate(bin: &mut [Node2], i: usize) -> bool {
    let (l, r) = (bin[i].left as usize, bin[i].right as usize);
    let area = |k: usize| bin[k].bounds.half_area();
    let kids = |k: usize| (!bin[k].is_leaf()).then(|| (bin[k].left as usize, bin[k].right as usize));
    let box_of = |k: usize| bin[k].bounds;
    let both = |a: usize, b: usize| box_of(a).union(box_of(b)).half_area();
    let limit = -MIN_GAIN * box_of(l).union(box_of(r)).half_area();
    // (gain, swap): a swap is (node under `i`'s child, its slot), exchanged with another.
    let mut best: (f32, Option<Swap>) = (limit, None);
    let mut consider = |gain: f32, s: Swap| {
        if gain < best.0 {
            best = (gain, Some(s));
        }
    };
    if let Some((rl, rr)) = kids(r) {
        consider(both(l, rr) - area(r), Swap::Child { child_left: true, grand_left: true });
        consider(both(l, rl) - area(r), Swap::Child { child_left: true, grand_left: false });
    }
    if let Some((ll, lr)) = kids(l) {
        consider(both(r, lr) - area(l), Swap::Child { child_left: false, grand_left: true });
        consider(both(r, ll) - area(l), Swap::Child { child_left: false, grand_left: false });
    }
    if let (Some((ll, lr)), Some((rl, rr))) = (kids(l), kids(r)) {
        let now = area(l) + area(r);
        consider(both(rl, lr) + both(ll, rr) - now, Swap::Grand { left_of_l: true, right_of_r: false });
        consider(both(rr, lr) + both(rl, ll) - now, Swap::Grand { left_of_l: true, right_of_r: true });
    }
    let Some(s) = best.1 else { return false };
    apply(bin, i, s);
    true
}

/// One of the six rotations at a node with children L and R.
#[derive(Clone, Copy, Debug)]
enum Swap {
    /// A child (L when `child_left`) trades places with a grandchild under the other child
    /// (its left one when `grand_left`).
    Child { child_left: bool, grand_left: bool },
    /// L's left (`left_of_l`, else right) grandchild trades places with R's right
    /// (`right_of_r`, else left) grandchild.
    Grand { left_of_l: bool, right_of_r: bool },
}

fn apply(bin: &mut [Node2], i: usize, s: Swap) {
    let (l, r) = (bin[i].left as usize, bin[i].right as usize);
    match s {
        Swap::Child { child_left, grand_left } => {
            let (moved, other) = if child_left { (l, r) } else { (r, l) };
            let slot = if grand_left { &mut bin[other].left } else { &mut bin[other].right };
            let grand = std::mem::replace(slot, moved as u32);
            if child_left {
                bin[i].left = grand;
            } else {
                bin[i].right = grand;
            }
            fix(bin, other);
        }
        Swap::Grand { left_of_l, right_of_r } => {
            let a = if left_of_l { bin[l].left } else { bin[l].right };
            let b = if right_of_r { bin[r].right } else { bin[r].left };
            if left_of_l {
                bin[l].left = b;
            } else {
                bin[l].right = b;
            }
            if right_of_r {
                bin[r].right = a;
            } else {
                bin[r].left = a;
            }
            fix(bin, l);
            fix(bin, r);
        }
    }
}

/// Recomputes interior node `k`'s box from its children's.
fn fix(bin: &mut [Node2], k: usize) {
    let (a, b) = (bin[k].left as usize, bin[k].right as usize);
    bin[k].bounds = bin[a].bounds.union(bin[b].bounds);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wide::collapse;

    fn leaf(x: f32, first: u32) -> Node2 {
        Node2::leaf(Aabb::new(Vec3::new(x, 0.0, 0.0), Vec3::new(x + 1.0, 1.0, 1.0)), first, 1)
    }

    /// Root over (A, (B, C)) where A and C sit together and B is far away: the rotation
    /// that puts A beside C must happen, and the leaves must survive it.
    #[test]
    fn a_far_sibling_is_rotated_out() {
        let boxes = [0.0f32, 100.0, 1.0];
        let mut bin = vec![
            Node2 { bounds: Aabb::EMPTY, left: 1, right: 2, first: 0, count: 0 },
            leaf(boxes[0], 0),
            Node2 { bounds: Aabb::EMPTY, left: 3, right: 4, first: 0, count: 0 },
            leaf(boxes[1], 1),
            leaf(boxes[2], 2),
        ];
        let prim = |p: usize| Aabb::new(Vec3::new(boxes[p], 0.0, 0.0), Vec3::new(boxes[p] + 1.0, 1.0, 1.0));
        assert_eq!(refit_rotate(&mut bin, prim), 1);
        let (l, r) = (bin[0].left as usize, bin[0].right as usize);
        let near = if bin[l].is_leaf() { r } else { l };
        assert_eq!(bin[near].bounds.half_area(), Aabb::new(Vec3::ZERO, Vec3::new(2.0, 1.0, 1.0)).half_area());
        // A second pass finds nothing more to do.
        assert_eq!(refit_rotate(&mut bin, prim), 0);
        let w = collapse(&bin);
        let mut firsts: Vec<usize> =
            w.nodes[0].child.iter().filter(|&&c| c != EMPTY && is_leaf(c)).map(|&c| leaf_range(c).0).collect();
        firsts.sort_unstable();
        assert_eq!(firsts, [0, 1, 2]);
    }
}
