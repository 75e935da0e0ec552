//! Partial rebuilds (selective restructuring, Yoon, Curtis and Manocha 2007; incremental
//! optimisation in the sense of Bittner et al. 2013): each update refits the whole tree, then
//! rebuilds from scratch only the subtrees whose SAH cost grew most since they were last
//! built, within a per-update budget of primitives, and collapses the binary tree to the
//! traced 8-wide layout again.
//!
//! The binary tree is the one [`Blas::refit_rotate`] keeps (leaves address packet ranges),
//! made from the 8-wide tree on the first call. Beside it the BLAS keeps, per binary node, the
//! node's SAH cost over its own area right after that node was last built: the *reference*.
//! A node's *gain* is its cost now minus the reference times its area now, an estimate of the
//! SAH a rebuild of that subtree would win back (a rebuilt subtree's cost scales with its
//! area, so the reference predicts it).

use crate::build::Node2;
use crate::partial_rebuild::{apply, prepare, TooDeep};
use crate::rotate::binary_from_wide;
use crate::tri4::{Tri4, NO_PRIM};
use crate::wide::collapse_into;
use crate::{Blas, BvhError};
use glam::Vec3;
use rayon::prelude::*;

/// What one [`Blas::refit_partial`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PartialReport {
    /// Subtrees rebuilt from scratch.
    pub subtrees: usize,
    /// Triangles in them (at most the budget).
    pub primitives: usize,
    /// Subtrees that qualified (an estimated gain of at least 1 % of their cost, within the
    /// budget, at least [`MIN_SUBTREE`] triangles) before any was chosen.
    pub candidates: usize,
    /// The estimated SAH gain of the rebuilt subtrees, in units of the whole tree's SAH cost
    /// (the cost of [`Blas::sah_cost`]'s binary analogue, normalised by the root's area).
    pub gain: f32,
    /// True when the nodes above the cut of up to 256 subtrees were rebuilt (and lowered the
    /// cost); their gain is in `gain`.
    pub top: bool,
    /// Subtrees chosen but left as they were because the rebuilt subtree would have made the
    /// tree deeper than the traversal allows (see `MAX_DEPTH`); 0 on any sane mesh.
    pub too_deep: usize,
}

/// The smallest subtree (in triangles) worth a rebuild of its own: below it a rebuild wins
/// next to nothing and its bookkeeping costs more than the build.
pub const MIN_SUBTREE: usize = 16;

/// The deepest a binary node may sit after a partial rebuild (the traversal's stack holds 96
/// wide levels; a binary tree is never shallower than its collapse).
pub(crate) const MAX_DEPTH: usize = 90;

/// The least gain worth a rebuild, as a fraction of the subtree's cost now (so rounding in a
/// refit of an unchanged or rigidly moved mesh never triggers one).
const MIN_GROWTH: f32 = 0.01;

/// Candidates kept for the greedy choice (the best by gain per triangle), so choosing costs
/// O(nodes) and not a sort of every node.
const MAX_CANDIDATES: usize = 4096;

/// Per-binary-node state kept between partial updates (all indexed by binary node).
#[derive(Clone, Debug, Default)]
pub(crate) struct PartialState {
    /// The reference: SAH cost over area right after the node was last built.
    pub reference: Vec<f32>,
    /// Binary node indices no longer reachable (freed by a rebuilt subtree), reused first.
    pub free: Vec<u32>,
    /// Packet slots no leaf references (all padding), reused before the packet arrays grow.
    pub spare: Vec<u32>,
    /// Scratch of the scan, reused every update.
    pub scan: Scan,
}

impl PartialState {
    pub fn bytes(&self) -> usize {
        use std::mem::size_of_val;
        size_of_val(&self.reference[..])
            + size_of_val(&self.free[..])
            + size_of_val(&self.spare[..])
            + self.scan.bytes()
    }
}

/// What one bottom-up pass learns of every reachable binary node.
#[derive(Clone, Debug, Default)]
pub(crate) struct Scan {
    /// SAH cost of the subtree, unnormalised: `Ct * sum A(interior) + Ci * sum A(leaf) * packets`.
    pub cost: Vec<f32>,
    /// Triangles in the subtree.
    pub tris: Vec<u32>,
    /// Depth (root 0).
    pub depth: Vec<u16>,
    /// Height of the subtree (0 for a leaf).
    pub height: Vec<u16>,
    /// Pre-order number and the number of nodes in the subtree: subtree `i` is the pre-order
    /// interval `pre[i] .. pre[i] + size[i]`.
    pub pre: Vec<u32>,
    pub size: Vec<u32>,
    /// The traversal stack, kept so an update allocates nothing here.
    stack: Vec<(usize, bool)>,
}

impl Scan {
    fn bytes(&self) -> usize {
        use std::mem::size_of_val;
        size_of_val(&self.cost[..])
            + size_of_val(&self.tris[..])
            + size_of_val(&self.depth[..])
            + size_of_val(&self.height[..])
            + size_of_val(&self.pre[..])
            + size_of_val(&self.size[..])
    }

    /// Refits every reachable node of `bin` bottom-up from the packet boxes `boxes` and records
    /// its cost, triangle count, depth, height and pre-order interval. `lane_ids` holds four
    /// ids per packet (the BLAS's order map; `NO_PRIM` for padding), so triangles are counted
    /// without reading the packets.
    pub fn run(&mut self, bin: &mut [Node2], lane_ids: &[u32], boxes: &[crate::Aabb], ct: f32, ci: f32) {
        let n = bin.len();
        self.cost.clear();
        self.cost.resize(n, 0.0);
        for v in [&mut self.tris, &mut self.pre, &mut self.size] {
            v.clear();
            v.resize(n, 0);
        }
        for v in [&mut self.depth, &mut self.height] {
            v.clear();
            v.resize(n, 0);
        }
        if n == 0 {
            return;
        }
        let mut order = 0u32;
        // Iterative pre/post-order: (node, children done).
        let mut stack = std::mem::take(&mut self.stack);
        stack.clear();
        stack.push((0usize, false));
        while let Some((i, done)) = stack.pop() {
            let node = bin[i];
            if !done {
                self.pre[i] = order;
                order += 1;
            }
            if node.is_leaf() {
                let (first, count) = (node.first as usize, node.count as usize);
                let (mut b, mut t) = (crate::Aabb::EMPTY, 0u32);
                for p in first..first + count {
                    b = b.union(boxes.get(p).copied().unwrap_or(crate::Aabb::EMPTY));
                    let lanes = lane_ids.get(4 * p..4 * p + 4).unwrap_or(&[]);
                    t += lanes.iter().filter(|&&id| id != NO_PRIM).count() as u32;
                }
                bin[i].bounds = b;
                self.cost[i] = ci * b.half_area() * count as f32;
                self.tris[i] = t;
                self.size[i] = 1;
            } else if !done {
                stack.push((i, true));
                let d = self.depth[i].saturating_add(1);
                for c in [node.right as usize, node.left as usize] {
                    self.depth[c] = d;
                    stack.push((c, false));
                }
            } else {
                let (l, r) = (node.left as usize, node.right as usize);
                let b = bin[l].bounds.union(bin[r].bounds);
                bin[i].bounds = b;
                self.cost[i] = ct * b.half_area() + self.cost[l] + self.cost[r];
                self.tris[i] = self.tris[l] + self.tris[r];
                self.size[i] = 1 + self.size[l] + self.size[r];
                self.height[i] = 1 + self.height[l].max(self.height[r]);
            }
        }
        self.stack = stack;
    }

    /// The estimated SAH a rebuild of subtree `i` would win back (unnormalised).
    fn gain(&self, bin: &[Node2], reference: &[f32], i: usize) -> f32 {
        let r = reference.get(i).copied().unwrap_or(f32::INFINITY);
        self.cost[i] - r * bin[i].bounds.half_area()
    }

    /// Chooses disjoint subtrees to rebuild within `budget` triangles: among interior nodes of
    /// at least [`MIN_SUBTREE`] triangles with a positive gain, greedily by gain per triangle.
    /// Returns the chosen roots and the number of candidates.
    fn choose(&self, bin: &[Node2], reference: &[f32], budget: usize) -> (Vec<u32>, usize) {
        let reachable = |i: usize| i == 0 || self.pre[i] != 0;
        let mut cands: Vec<(f32, u32)> = (0..bin.len())
            .filter(|&i| reachable(i) && !bin[i].is_leaf())
            .filter(|&i| (MIN_SUBTREE..=budget).contains(&(self.tris[i] as usize)))
            .filter_map(|i| {
                let g = self.gain(bin, reference, i);
                (g > MIN_GROWTH * self.cost[i] && g.is_finite()).then(|| (g / self.tris[i] as f32, i as u32))
            })
            .collect();
        let found = cands.len();
        let by_density = |a: &(f32, u32), b: &(f32, u32)| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1));
        if cands.len() > MAX_CANDIDATES {
            cands.select_nth_unstable_by(MAX_CANDIDATES, by_density);
            cands.truncate(MAX_CANDIDATES);
        }
        cands.sort_unstable_by(by_density);
        // Chosen pre-order intervals, kept sorted by start: a candidate overlaps one exactly
        // when it lies inside it or holds it.
        let mut taken: Vec<(u32, u32)> = Vec::new();
        let (mut left, mut chosen) = (budget, Vec::new());
        for &(_, i) in &cands {
            let t = self.tris[i as usize] as usize;
            if t > left {
                continue;
            }
            let (s, e) = (self.pre[i as usize], self.pre[i as usize] + self.size[i as usize]);
            let at = taken.partition_point(|&(ts, _)| ts < s);
            let inside_previous = at > 0 && taken[at - 1].1 > s;
            let holds_next = taken.get(at).is_some_and(|&(ts, _)| ts < e);
            if inside_previous || holds_next {
                continue;
            }
            taken.insert(at, (s, e));
            chosen.push(i);
            left -= t;
        }
        (chosen, found)
    }
}

impl Blas {
    /// Moves the vertices to `positions` (as [`Blas::refit`]), refits, and rebuilds from
    /// scratch the subtrees whose SAH grew most since they were last built, up to `budget`
    /// triangles in all, then collapses to the traced layout (selective restructuring). The
    /// triangles do not change, so hits are a rebuild's; only the tree does.
    ///
    /// A subtree's growth is measured against its state right after its last rebuild here, or,
    /// for subtrees never rebuilt here, against the tree as the first call found it (before
    /// that call moved the vertices: call it first on a freshly built or rebuilt tree).
    /// Subtrees are rebuilt with the BLAS's build configuration and its own leaves, packed
    /// into the packet slots the subtree held, then spare slots, then slots appended to the
    /// packet arrays (so a BLAS can grow by the packets its rebuilt leaves need beyond the
    /// old ones; an emptied slot holds an unused all-padding packet, kept as spare). The
    /// chosen subtrees are built in parallel on rayon's pool. With `budget = 0` only the
    /// nodes above the cut may be rebuilt; when nothing changes shape the traced tree is
    /// refitted as by [`Blas::refit`]. Costs O(nodes) beyond a refit (one pass over the
    /// binary tree and, when the shape changed, a collapse, both on one thread) plus the
    /// rebuilds.
    ///
    /// # Errors
    /// As [`Blas::refit`]; on error the BLAS is unchanged.
    pub fn refit_partial(&mut self, positions: &[Vec3], budget: usize) -> Result<PartialReport, BvhError> {
        let had = (self.bin.is_some(), self.partial.is_some());
        let mut bin = self.bin.take().unwrap_or_else(|| binary_from_wide(&self.wide));
        let mut state = self.partial.take().map_or_else(PartialState::default, |b| *b);
        let (ct, ci) = (self.config.traversal_cost, self.config.intersection_cost);
        let first = state.reference.len() != bin.len();
        if first {
            // First call: the references are the tree as it stands, before this move.
            if let crate::blas::Prims::Triangles { packets, .. } = &self.prims {
                let boxes: Vec<crate::Aabb> = packets.iter().map(Tri4::bounds).collect();
                state.scan.run(&mut bin, &self.prim_ids, &boxes, ct, ci);
                state.reference = reference_of(&state.scan, &bin);
            }
        }
        let par = match self.move_vertices(positions) {
            Ok(par) => par,
            Err(e) => {
                // Unchanged: what was kept is kept, what was made for this call is dropped.
                self.bin = had.0.then_some(bin);
                self.partial = had.1.then(|| Box::new(state));
                return Err(e);
            }
        };
        state.scan.run(&mut bin, &self.prim_ids, &self.packet_boxes, ct, ci);
        let (chosen, candidates) = state.scan.choose(&bin, &state.reference, budget);
        let root_area = bin.first().map_or(0.0, |r| r.bounds.half_area());
        let norm = if root_area > 0.0 { 1.0 / root_area } else { 0.0 };
        let mut report = PartialReport { candidates, ..Default::default() };
        let mut rebuilt = Vec::with_capacity(chosen.len());
        // The builds in parallel (the subtrees are disjoint), then written one by one.
        let this = &*self;
        let prepared: Vec<_> = chosen.par_iter().filter_map(|&r| prepare(this, &bin, r as usize)).collect();
        for p in prepared {
            let root = p.root();
            let gain = state.scan.gain(&bin, &state.reference, root);
            let depth = usize::from(state.scan.depth[root]);
            match apply(self, &mut bin, &mut state, p, depth) {
                Ok((tris, height)) => {
                    report.subtrees += 1;
                    report.primitives += tris;
                    report.gain += gain * norm;
                    rebuilt.push((root as u32, height));
                }
                Err(TooDeep) => report.too_deep += 1,
            }
        }
        let top = crate::partial_top::rebuild_top(&mut bin, &mut state, &self.config, &rebuilt);
        report.top = top > 0.0;
        report.gain += top * norm;
        if report.subtrees == 0 && !report.top && !first {
            // Nothing changed shape: the traced layout only needs its boxes, as after a refit.
            let boxes = &self.packet_boxes;
            crate::refit::refit(&mut self.wide, |i| boxes[i], par);
        } else {
            collapse_into(&bin, &mut self.wide);
        }
        self.bin = Some(bin);
        self.partial = Some(Box::new(state));
        // A rebuilt subtree moved packets to other slots.
        if report.subtrees > 0 || report.top {
            self.requantize();
        }
        Ok(report)
    }
}

/// Every node's cost over its area now (0 for a node of zero area).
fn reference_of(scan: &Scan, bin: &[Node2]) -> Vec<f32> {
    bin.iter()
        .zip(&scan.cost)
        .map(|(n, &c)| {
            let a = n.bounds.half_area();
            if a > 0.0 {
                c / a
            } else {
                0.0
            }
        })
        .collect()
}

/// The limit on depth a rebuilt subtree at `depth` may add.
pub(crate) fn depth_room(depth: usize) -> usize {
    MAX_DEPTH.saturating_sub(depth)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Aabb;

    /// A leaf over four full packets (16 triangles) at `x .. x + 1`.
    fn leaf(x: f32, first: u32) -> Node2 {
        Node2::leaf(Aabb::new(Vec3::new(x, 0.0, 0.0), Vec3::new(x + 1.0, 1.0, 1.0)), first, 4)
    }

    /// A root over two interior nodes over two leaves each: choosing takes the densest gain
    /// first, never a subtree and its ancestor, and keeps to the budget.
    #[test]
    fn choices_are_disjoint_dense_first_and_within_the_budget() {
        let inner = |l, r| Node2 { bounds: Aabb::EMPTY, left: l, right: r, first: 0, count: 0 };
        let xs = [0.0f32, 1.0, 9.0, 2.0];
        let mut bin = vec![
            inner(1, 2),
            inner(3, 4),
            inner(5, 6),
            leaf(xs[0], 0),
            leaf(xs[1], 4),
            leaf(xs[2], 8),
            leaf(xs[3], 12),
        ];
        let boxes: Vec<Aabb> =
            xs.iter().flat_map(|&x| [Aabb::new(Vec3::new(x, 0.0, 0.0), Vec3::new(x + 1.0, 1.0, 1.0)); 4]).collect();
        let mut full = Tri4::empty();
        for lane in 0..4 {
            full.set(lane, [Vec3::ZERO; 3], lane as u32);
        }
        let ids: Vec<u32> = vec![full; 16].iter().flat_map(|p| p.ids).collect();
        let mut scan = Scan::default();
        scan.run(&mut bin, &ids, &boxes, 1.0, 1.0);
        assert_eq!(scan.tris[..3], [64, 32, 32]);
        assert_eq!((scan.pre[0], scan.size[0], scan.size[1], scan.height[0]), (0, 7, 3, 2));
        assert_eq!(bin[2].bounds.max.x, 10.0, "refitted from the packet boxes");
        // A reference of zero: every interior node gains its whole cost. Per triangle the root
        // gains 91/64, node 2 (the wide one) 41/32 and node 1 29/32 (half areas 21, 17, 5;
        // leaves 3 each, four packets): the root is taken and its children then overlap it.
        let reference = vec![0.0; bin.len()];
        assert_eq!(scan.cost[..3], [91.0, 29.0, 41.0]);
        assert_eq!(scan.choose(&bin, &reference, 64), (vec![0], 3));
        assert_eq!(scan.choose(&bin, &reference, 40), (vec![2], 2), "node 1 no longer fits");
        assert_eq!(scan.choose(&bin, &reference, 31), (vec![], 0));
        // References equal to the costs now: nothing grew, nothing qualifies.
        let now: Vec<f32> = (0..bin.len()).map(|i| scan.cost[i] / bin[i].bounds.half_area()).collect();
        assert_eq!(scan.choose(&bin, &now, 64), (vec![], 0));
    }
}
