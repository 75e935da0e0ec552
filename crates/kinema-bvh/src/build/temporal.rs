//! T-SAH (Bittner and Meister 2015, "T-SAH: Animation Optimized Bounding Volume
//! Hierarchies"): one topology for K poses of the same primitives, chosen top-down by a binned
//! SAH whose cost is summed over the poses, so the tree stays good wherever the clip goes and
//! the frames in between only refit it.
//!
//! Split planes are binned on the primitives' mean centres and on their centres at a few
//! poses; every bin keeps one box per pose. Node boxes of the result are those of pose 0.
//! Both halves of a large node are built in parallel (rayon), as in the other builders.

use super::topdown::append;
use super::{partition, Ctx, Node2, PrimRef};
use crate::Aabb;
use glam::Vec3;

/// Bins per axis (fewer for small nodes: at most one per primitive).
const BINS: usize = 16;

/// Below this binary depth the SAH may split as it likes; deeper, nodes are halved (as in the
/// other builders, so the traversal stack's bound holds).
const MEDIAN_DEPTH: u32 = 64;

/// Most single poses whose centres propose split planes (besides the mean centres).
const CENTRE_POSES: usize = 4;

/// Which centre of a primitive a split is binned on.
#[derive(Clone, Copy, Debug)]
enum Centre {
    /// The mean over the poses.
    Mean,
    /// The centre at one pose.
    Pose(usize),
}

impl Centre {
    fn of(self, r: &TRef, p: &PoseBoxes<'_>) -> Vec3 {
        match self {
            Centre::Mean => r.c,
            Centre::Pose(i) => {
                let b = p.of(r.id)[i];
                (b.min + b.max) * 0.5
            }
        }
    }
}

/// The mean, then up to [`CENTRE_POSES`] poses evenly spread over `0..k` (none for one pose,
/// whose centre is the mean).
fn centre_sets(k: usize) -> impl Iterator<Item = Centre> {
    let m = if k > 1 { CENTRE_POSES.min(k) } else { 0 };
    let poses = (0..m).map(move |i| Centre::Pose(if m > 1 { i * (k - 1) / (m - 1) } else { 0 }));
    std::iter::once(Centre::Mean).chain(poses)
}

/// Maps a centre to its bin on each axis of a centre box.
struct BinMap {
    min: Vec3,
    scale: Vec3,
    nb: usize,
}

impl BinMap {
    fn new(cb: &Aabb, nb: usize) -> Self {
        let ext = cb.max - cb.min;
        let scale = Vec3::select(ext.cmpgt(Vec3::ZERO), Vec3::splat(nb as f32 * (1.0 - 1e-6)) / ext, Vec3::ZERO);
        BinMap { min: cb.min, scale, nb }
    }

    #[inline]
    fn bin(&self, c: Vec3, a: usize) -> usize {
        (((c[a] - self.min[a]) * self.scale[a]).max(0.0) as usize).min(self.nb - 1)
    }
}

/// Primitive boxes over `k` poses, prim-major: `boxes[i * k + p]` is primitive `i` in pose `p`.
pub(crate) struct PoseBoxes<'a> {
    pub boxes: &'a [Aabb],
    pub k: usize,
}

impl PoseBoxes<'_> {
    fn of(&self, id: u32) -> &[Aabb] {
        let i = id as usize * self.k;
        &self.boxes[i..i + self.k]
    }
}

/// What every node of one build shares.
struct Job<'a> {
    p: &'a PoseBoxes<'a>,
    ctx: &'a Ctx,
}

/// A primitive while building: its mean centre over the poses and its id.
#[derive(Clone, Copy)]
struct TRef {
    c: Vec3,
    id: u32,
}

/// Builds the binary tree (root 0) over `n = boxes.len() / k` primitives; returns it and the
/// primitive references in leaf order (pose-0 boxes), as the other builders leave `refs`.
pub(crate) fn build(p: &PoseBoxes<'_>, ctx: &Ctx) -> (Vec<Node2>, Vec<PrimRef>) {
    let n = p.boxes.len() / p.k.max(1);
    let mut refs: Vec<TRef> = (0..n as u32)
        .map(|id| {
            let c = p.of(id).iter().map(|b| b.min + b.max).sum::<Vec3>() / (2 * p.k) as f32;
            TRef { c, id }
        })
        .collect();
    if n == 0 {
        return (Vec::new(), Vec::new());
    }
    let nodes = par_build(&mut refs, 0, 0, &Job { p, ctx });
    let out = refs.iter().map(|r| PrimRef::new(p.of(r.id)[0], r.id)).collect();
    (nodes, out)
}

/// The pose-0 box of `refs` and where to split them (reordered), or `None` for a leaf.
fn split_point(refs: &mut [TRef], depth: u32, job: &Job<'_>, scratch: &mut Scratch) -> (Aabb, Option<usize>) {
    let (p, ctx) = (job.p, job.ctx);
    let node_area = scratch.node(refs, p);
    let bounds = scratch.pose_bounds[0];
    let split = if depth < MEDIAN_DEPTH { scratch.split(refs, p, node_area, ctx) } else { None };
    let mid = match split {
        Some(m) if m > 0 && m < refs.len() => Some(m),
        _ if refs.len() > ctx.max_leaf => Some(refs.len() / 2),
        _ => None,
    };
    (bounds, mid)
}

/// The subtree over `refs` (the first of which is at `first` in the whole order), root at
/// index 0; both halves of a node of `ctx.par` primitives or more are built in parallel.
fn par_build(refs: &mut [TRef], first: u32, depth: u32, job: &Job<'_>) -> Vec<Node2> {
    if refs.len() < job.ctx.par {
        return grow(refs, first, depth, job);
    }
    let (bounds, mid) = split_point(refs, depth, job, &mut Scratch::new(job.p.k));
    let Some(mid) = mid else { return vec![Node2::leaf(bounds, first, refs.len() as u32)] };
    let (l, r) = refs.split_at_mut(mid);
    let (lv, rv) =
        rayon::join(|| par_build(l, first, depth + 1, job), || par_build(r, first + mid as u32, depth + 1, job));
    let mut out = Vec::with_capacity(1 + lv.len() + rv.len());
    out.push(Node2::leaf(Aabb::EMPTY, 0, 0));
    let left = append(&mut out, lv);
    let right = append(&mut out, rv);
    out[0] = Node2 { bounds, left, right, first: 0, count: 0 };
    out
}

/// The subtree over `refs` on this thread, with an explicit stack (root at index 0).
fn grow(refs: &mut [TRef], first: u32, depth: u32, job: &Job<'_>) -> Vec<Node2> {
    let mut nodes = Vec::with_capacity(2 * refs.len() / job.ctx.max_leaf.max(1) + 1);
    let mut scratch = Scratch::new(job.p.k);
    nodes.push(Node2::leaf(Aabb::EMPTY, 0, 0));
    let mut stack = vec![(0usize, refs.len(), 0usize, depth)];
    while let Some((s, e, at, depth)) = stack.pop() {
        let (bounds, mid) = split_point(&mut refs[s..e], depth, job, &mut scratch);
        let Some(mid) = mid else {
            nodes[at] = Node2::leaf(bounds, first + s as u32, (e - s) as u32);
            continue;
        };
        let (l, r) = (nodes.len(), nodes.len() + 1);
        nodes.push(Node2::leaf(Aabb::EMPTY, 0, 0));
        nodes.push(Node2::leaf(Aabb::EMPTY, 0, 0));
        nodes[at] = Node2 { bounds, left: l as u32, right: r as u32, first: 0, count: 0 };
        stack.push((s, s + mid, l, depth + 1));
        stack.push((s + mid, e, r, depth + 1));
    }
    nodes
}

/// The summed area of `boxes` over the poses. Absolute areas, not each over its pose's root
/// area: under a fixed view, rays enter a box in proportion to its area, so the poses where
/// the mesh is spread wide, where tracing costs most, weigh most (measured on the exploding
/// clip: 19.6 nodes per ray against 41.0 with every pose weighed alike).
#[inline]
fn summed_area(boxes: &[Aabb]) -> f32 {
    boxes.iter().map(Aabb::half_area).sum()
}

/// Per-node work buffers: bins of `k` boxes per axis, prefix and suffix boxes of a sweep.
struct Scratch {
    k: usize,
    pose_bounds: Vec<Aabb>,
    /// `bins[(axis * BINS + bin) * k + pose]`.
    bins: Vec<Aabb>,
    counts: [[u32; BINS]; 3],
    acc: Vec<Aabb>,
    /// Summed area of bins `b..` (one entry per bin) on the current axis.
    right_area: [f32; BINS],
}

impl Scratch {
    fn new(k: usize) -> Self {
        Scratch {
            k,
            pose_bounds: vec![Aabb::EMPTY; k],
            bins: vec![Aabb::EMPTY; 3 * BINS * k],
            counts: [[0; BINS]; 3],
            acc: vec![Aabb::EMPTY; k],
            right_area: [0.0; BINS],
        }
    }

    /// Fills `pose_bounds` for the primitives of `refs`; returns their summed area.
    fn node(&mut self, refs: &[TRef], p: &PoseBoxes<'_>) -> f32 {
        self.pose_bounds.fill(Aabb::EMPTY);
        for r in refs {
            for (b, pb) in self.pose_bounds.iter_mut().zip(p.of(r.id)) {
                *b = b.union(*pb);
            }
        }
        summed_area(&self.pose_bounds)
    }

    /// The best binned split of `refs` by summed SAH (reordered, split point returned), or
    /// `None` when a leaf is cheaper (only for `refs.len() <= ctx.max_leaf`) or nothing
    /// separates the centres. Candidate planes are binned on the mean centres and on the
    /// centres of up to [`CENTRE_POSES`] poses spread over the clip, three axes each: a
    /// group that is tight only at some poses is found at those poses.
    fn split(&mut self, refs: &mut [TRef], p: &PoseBoxes<'_>, node_area: f32, ctx: &Ctx) -> Option<usize> {
        let n = refs.len();
        if n < 2 {
            return None;
        }
        let nb = BINS.min(n);
        let mut best: Option<(Centre, usize, usize, f32)> = None;
        for set in centre_sets(p.k) {
            let centre = |r: &TRef| set.of(r, p);
            let cb = refs.iter().fold(Aabb::EMPTY, |b, r| b.grow(centre(r)));
            let map = BinMap::new(&cb, nb);
            self.fill(refs, p, nb, |r, a| map.bin(centre(r), a));
            for a in (0..3).filter(|&a| map.scale[a] > 0.0) {
                if let Some((plane, cost)) = self.sweep(a, nb, ctx) {
                    if best.is_none_or(|(_, _, _, c)| cost < c) {
                        best = Some((set, a, plane, cost));
                    }
                }
            }
        }
        let (set, axis, plane, cost) = best?;
        let leaf_cost = ctx.ci * ctx.blocks(n);
        let split_cost = ctx.ct + ctx.ci * cost / node_area.max(f32::MIN_POSITIVE);
        if n <= ctx.max_leaf && leaf_cost <= split_cost {
            return None;
        }
        let cb = refs.iter().fold(Aabb::EMPTY, |b, r| b.grow(set.of(r, p)));
        let map = BinMap::new(&cb, nb);
        Some(partition(refs, |r| map.bin(set.of(r, p), axis) < plane))
    }

    fn fill(&mut self, refs: &[TRef], p: &PoseBoxes<'_>, nb: usize, bin_of: impl Fn(&TRef, usize) -> usize) {
        let k = self.k;
        for a in 0..3 {
            self.bins[a * BINS * k..(a * BINS + nb) * k].fill(Aabb::EMPTY);
            self.counts[a][..nb].fill(0);
        }
        for r in refs {
            let boxes = p.of(r.id);
            for a in 0..3 {
                let b = bin_of(r, a);
                self.counts[a][b] += 1;
                let row = &mut self.bins[(a * BINS + b) * k..(a * BINS + b + 1) * k];
                for (dst, src) in row.iter_mut().zip(boxes) {
                    *dst = dst.union(*src);
                }
            }
        }
    }

    /// The best plane on axis `a` (bins `..plane` go left) and its summed SAH cost.
    fn sweep(&mut self, a: usize, nb: usize, ctx: &Ctx) -> Option<(usize, f32)> {
        let k = self.k;
        let row = |b: usize| (a * BINS + b) * k;
        self.acc.fill(Aabb::EMPTY);
        let mut count = 0usize;
        for b in (1..nb).rev() {
            let at = row(b);
            for i in 0..k {
                self.acc[i] = self.acc[i].union(self.bins[at + i]);
            }
            count += self.counts[a][b] as usize;
            let area = summed_area(&self.acc);
            self.right_area[b] = area * ctx.blocks(count);
        }
        self.acc.fill(Aabb::EMPTY);
        let (mut count, mut best) = (0usize, None::<(usize, f32)>);
        let total: usize = self.counts[a][..nb].iter().map(|&c| c as usize).sum();
        for plane in 1..nb {
            let at = row(plane - 1);
            for i in 0..k {
                self.acc[i] = self.acc[i].union(self.bins[at + i]);
            }
            count += self.counts[a][plane - 1] as usize;
            if count == 0 || count == total {
                continue;
            }
            let area = summed_area(&self.acc);
            let cost = area * ctx.blocks(count) + self.right_area[plane];
            if best.is_none_or(|(_, c)| cost < c) {
                best = Some((plane, cost));
            }
        }
        best
    }
}
