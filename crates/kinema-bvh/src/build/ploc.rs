//! PLOC, parallel locally-ordered clustering (Meister and Bittner 2018). The primitives are
//! sorted by the Morton code of their centres. Then, until one cluster is left, each cluster
//! finds its nearest neighbour among the `radius` clusters on either side of it in that order
//! (nearest: the union box of least surface area), and mutual nearest neighbours merge into
//! a node that takes the lower one's place. The tree grows bottom-up, so its SAH cost is
//! close to a top-down SAH build's at a cost near the LBVH's. The search runs on rayon over
//! chunks of the cluster list for large inputs; the tree does not depend on the thread count.

use super::lbvh::morton_sort;
use super::{Ctx, Node2, PrimRef};
use crate::Aabb;
use rayon::prelude::*;

/// Largest search radius (the builder clamps to `1..=MAX_RADIUS`).
pub(crate) const MAX_RADIUS: usize = 64;

/// Binary depth past which the tree is refused (the caller builds another way): the
/// traversal's stack holds a depth of 96, which the top-down builders guarantee.
const DEPTH_LIMIT: usize = 90;

/// Clusters below this many are searched on one thread.
const PAR_CLUSTERS: usize = 4096;

/// Clusters in Morton order: their boxes as structure-of-arrays rows (so one cluster's
/// distances to its neighbours vectorise) and the tree node each one is.
#[derive(Default)]
struct Clusters {
    lo: [Vec<f32>; 3],
    hi: [Vec<f32>; 3],
    node: Vec<u32>,
}

impl Clusters {
    fn len(&self) -> usize {
        self.node.len()
    }

    fn clear(&mut self) {
        self.lo.iter_mut().chain(self.hi.iter_mut()).for_each(Vec::clear);
        self.node.clear();
    }

    fn push(&mut self, b: Aabb, node: u32) {
        for a in 0..3 {
            self.lo[a].push(b.min[a]);
            self.hi[a].push(b.max[a]);
        }
        self.node.push(node);
    }

    fn bounds(&self, i: usize) -> Aabb {
        let g = |rows: &[Vec<f32>; 3]| glam::Vec3::new(rows[0][i], rows[1][i], rows[2][i]);
        Aabb::new(g(&self.lo), g(&self.hi))
    }
}

/// Each cluster's nearest neighbour so far: the distance and the neighbour's index
/// (`u32::MAX` for none), over a window of the cluster list starting at `start`.
struct Nearest {
    start: usize,
    dist: Vec<f32>,
    index: Vec<u32>,
}

impl Nearest {
    fn reset(&mut self, start: usize, len: usize) {
        self.start = start;
        self.dist.clear();
        self.dist.resize(len, f32::INFINITY);
        self.index.clear();
        self.index.resize(len, u32::MAX);
    }

    /// Keeps the smaller of the held `(dist, index)` and `(d, j)` at `i`, comparing distances
    /// and then indices, so any split of the search into windows gives the same answer.
    fn offer(&mut self, i: usize, d: f32, j: u32) {
        let k = i - self.start;
        if d < self.dist[k] || (d == self.dist[k] && j < self.index[k]) {
            (self.dist[k], self.index[k]) = (d, j);
        }
    }
}

#[inline(always)]
fn fmax(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

#[inline(always)]
fn fmin(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// Row `i` of the search: the union areas of cluster `i` with the next `radius` clusters,
/// offered to both ends of each pair. Candidates reach every cluster in increasing index
/// order and replace the held one only when strictly nearer, so ties keep the lowest index.
#[inline(always)]
fn row(c: &Clusters, i: usize, radius: usize, near: &mut Nearest) {
    let end = (i + 1 + radius).min(c.len());
    let m = end - (i + 1);
    let mut d = [f32::INFINITY; MAX_RADIUS];
    let (lx, ly, lz) = (c.lo[0][i], c.lo[1][i], c.lo[2][i]);
    let (hx, hy, hz) = (c.hi[0][i], c.hi[1][i], c.hi[2][i]);
    let r = i + 1..end;
    let rows = c.lo[0][r.clone()].iter().zip(&c.lo[1][r.clone()]).zip(&c.lo[2][r.clone()]);
    let rows = rows.zip(c.hi[0][r.clone()].iter().zip(&c.hi[1][r.clone()]).zip(&c.hi[2][r]));
    for (dk, (((ax, ay), az), ((bx, by), bz))) in d[..m].iter_mut().zip(rows) {
        let ex = fmax(hx, *bx) - fmin(lx, *ax);
        let ey = fmax(hy, *by) - fmin(ly, *ay);
        let ez = fmax(hz, *bz) - fmin(lz, *az);
        *dk = ex * ey + ey * ez + ez * ex;
    }
    let s = near.start;
    let (nd, ni) = (&mut near.dist[i + 1 - s..end - s], &mut near.index[i + 1 - s..end - s]);
    // Branch-free, so it vectorises: a blend per lane.
    for ((&dk, bd), bi) in d[..m].iter().zip(nd).zip(ni) {
        let take = dk < *bd;
        *bd = if take { dk } else { *bd };
        *bi = if take { i as u32 } else { *bi };
    }
    let (mut bd, mut bi) = (near.dist[i - s], near.index[i - s]);
    for (k, &dk) in d[..m].iter().enumerate() {
        if dk < bd {
            (bd, bi) = (dk, (i + 1 + k) as u32);
        }
    }
    (near.dist[i - s], near.index[i - s]) = (bd, bi);
}

/// The search over rows `rows` into `near` (whose window must cover `rows.start ..
/// rows.end + radius`, clipped to the list).
fn search_rows(c: &Clusters, rows: std::ops::Range<usize>, radius: usize, near: &mut Nearest) {
    #[cfg(target_arch = "x86_64")]
    if matches!(crate::KernelIsa::current(), crate::KernelIsa::Avx2 | crate::KernelIsa::Avx512) {
        // SAFETY: `KernelIsa::current` only returns paths this CPU supports.
        unsafe { search_rows_avx2(c, rows, radius, near) };
        return;
    }
    for i in rows {
        row(c, i, radius, near);
    }
}

/// [`search_rows`] compiled for AVX2 (eight distances at a time). Rust forms no fused
/// operations by itself, so the distances are the same bits as the portable path's.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn search_rows_avx2(c: &Clusters, rows: std::ops::Range<usize>, radius: usize, near: &mut Nearest) {
    for i in rows {
        row(c, i, radius, near);
    }
}

/// Every cluster's nearest neighbour within `radius`, into `near` (window from 0).
fn search(c: &Clusters, radius: usize, near: &mut Nearest, parallel: bool) {
    let n = c.len();
    near.reset(0, n);
    if !parallel || n < PAR_CLUSTERS {
        search_rows(c, 0..n, radius, near);
        return;
    }
    let chunks = (rayon::current_num_threads() * 2).clamp(2, 64);
    let size = n.div_ceil(chunks).max(radius);
    let parts: Vec<Nearest> = (0..n.div_ceil(size))
        .into_par_iter()
        .map(|k| {
            let rows = k * size..((k + 1) * size).min(n);
            let mut part = Nearest { start: 0, dist: Vec::new(), index: Vec::new() };
            part.reset(rows.start, (rows.end + radius).min(n) - rows.start);
            search_rows(c, rows, radius, &mut part);
            part
        })
        .collect();
    for part in parts {
        for (k, (&d, &j)) in part.dist.iter().zip(&part.index).enumerate() {
            near.offer(part.start + k, d, j);
        }
    }
}

/// One round: mutual nearest neighbours merge into new nodes of `tree` (in the lower one's
/// place), the rest carry over; `next` gets the new list. Returns how many merged.
fn merge(c: &Clusters, near: &Nearest, tree: &mut Vec<Node2>, next: &mut Clusters) -> usize {
    next.clear();
    let n = c.len();
    let mut merged = 0;
    for i in 0..n {
        let j = near.index[i] as usize;
        let mutual = j < n && near.index[j] as usize == i;
        if !mutual {
            next.push(c.bounds(i), c.node[i]);
        } else if i < j {
            let bounds = c.bounds(i).union(c.bounds(j));
            tree.push(Node2 { bounds, left: c.node[i], right: c.node[j], first: 0, count: 0 });
            next.push(bounds, tree.len() as u32 - 1);
            merged += 1;
        }
    }
    merged
}

/// When a round merges nothing (only distances that do not compare, such as NaN, can do
/// that), neighbours in Morton order merge pairwise instead, so the build always ends.
fn merge_pairs(c: &Clusters, tree: &mut Vec<Node2>, next: &mut Clusters) {
    next.clear();
    for i in (0..c.len()).step_by(2) {
        if i + 1 == c.len() {
            next.push(c.bounds(i), c.node[i]);
            continue;
        }
        let bounds = c.bounds(i).union(c.bounds(i + 1));
        tree.push(Node2 { bounds, left: c.node[i], right: c.node[i + 1], first: 0, count: 0 });
        next.push(bounds, tree.len() as u32 - 1);
    }
}

/// Builds over `refs` (reordered in place) with search radius `radius` (clamped to
/// `1..=MAX_RADIUS`); root at index 0, leaves of up to `ctx.max_leaf` primitives chosen by
/// the SAH. `None` (with `refs` reordered) when the tree would be deeper than the traversal
/// allows, which needs a pathological input; the caller then builds another way.
pub(crate) fn build(refs: &mut [PrimRef], radius: usize, ctx: &Ctx) -> Option<Vec<Node2>> {
    let radius = radius.clamp(1, MAX_RADIUS);
    let parallel = refs.len() >= ctx.par;
    morton_sort(refs, parallel);
    let n = refs.len();
    // Nodes `0..n` are the leaves in Morton order; merges append, after both children.
    let mut tree: Vec<Node2> = Vec::with_capacity(2 * n);
    let mut c = Clusters::default();
    for (k, r) in refs.iter().enumerate() {
        tree.push(Node2::leaf(r.bounds(), k as u32, 1));
        c.push(r.bounds(), k as u32);
    }
    let mut next = Clusters::default();
    let mut near = Nearest { start: 0, dist: Vec::new(), index: Vec::new() };
    while c.len() > 1 {
        search(&c, radius, &mut near, parallel);
        if merge(&c, &near, &mut tree, &mut next) == 0 {
            merge_pairs(&c, &mut tree, &mut next);
        }
        std::mem::swap(&mut c, &mut next);
    }
    let root = tree.len() - 1;
    emit(&tree, root, refs, ctx)
}

/// The SAH's choice of leaves: `true` for each tree node that becomes one leaf (its whole
/// subtree). Children precede their parents in `tree`, so one forward pass sees both.
fn leaf_choice(tree: &[Node2], ctx: &Ctx) -> Vec<bool> {
    let mut count = vec![0u32; tree.len()];
    let mut cost = vec![0f32; tree.len()];
    let mut leaf = vec![false; tree.len()];
    for (k, node) in tree.iter().enumerate() {
        let area = node.bounds.half_area();
        if node.is_leaf() {
            (count[k], cost[k], leaf[k]) = (node.count, ctx.ci * area * ctx.blocks(node.count as usize), true);
            continue;
        }
        let (l, r) = (node.left as usize, node.right as usize);
        count[k] = count[l] + count[r];
        let split = ctx.ct * area + cost[l] + cost[r];
        let whole = ctx.ci * area * ctx.blocks(count[k] as usize);
        leaf[k] = count[k] as usize <= ctx.max_leaf && whole <= split;
        cost[k] = if leaf[k] { whole } else { split };
    }
    leaf
}

/// Writes `tree` from `root` as the builders' node list (root 0) with `refs` in leaf order.
fn emit(tree: &[Node2], root: usize, refs: &mut [PrimRef], ctx: &Ctx) -> Option<Vec<Node2>> {
    let leaf = if ctx.max_leaf > 1 { leaf_choice(tree, ctx) } else { tree.iter().map(Node2::is_leaf).collect() };
    let mut out = Vec::with_capacity(tree.len());
    let mut order: Vec<PrimRef> = Vec::with_capacity(refs.len());
    out.push(Node2::leaf(Aabb::EMPTY, 0, 0));
    // (tree node, output slot, depth); the right child is pushed first, so leaves come out
    // left to right and every subtree's primitives are contiguous.
    let mut stack = vec![(root, 0usize, 0usize)];
    let mut below: Vec<usize> = Vec::new();
    while let Some((t, o, depth)) = stack.pop() {
        if depth >= DEPTH_LIMIT {
            return None;
        }
        let node = tree[t];
        if leaf[t] {
            let first = order.len();
            below.push(t);
            while let Some(s) = below.pop() {
                let sn = &tree[s];
                if sn.is_leaf() {
                    order.push(refs[sn.first as usize]);
                } else {
                    below.extend([sn.right as usize, sn.left as usize]);
                }
            }
            out[o] = Node2::leaf(node.bounds, first as u32, (order.len() - first) as u32);
            continue;
        }
        let l = out.len();
        out.extend([Node2::leaf(Aabb::EMPTY, 0, 0); 2]);
        out[o] = Node2 { bounds: node.bounds, left: l as u32, right: l as u32 + 1, first: 0, count: 0 };
        stack.extend([(node.right as usize, l + 1, depth + 1), (node.left as usize, l, depth + 1)]);
    }
    refs.copy_from_slice(&order);
    Some(out)
}
