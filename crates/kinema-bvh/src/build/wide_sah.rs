//! The binned SAH built straight into the 8-wide layout with one primitive per leaf slot:
//! the TLAS's builder. It makes the wide nodes that [`crate::wide::collapse`] makes of the
//! binary binned build (each node opens its largest-area child until it has eight, with the
//! same splits, so the tree has the same SAH cost), but it never splits a range of eight
//! or fewer primitives that becomes a node of leaves, where the binary build would split it
//! down to single primitives for the collapse to throw away, and it writes no binary tree.
//!
//! Nodes are made a breadth-first level at a time, which is the traced order; the nodes of a
//! level own disjoint ranges of the references, so a level is made on rayon when it is large.
//! A node over at least [`AHEAD_MIN`] primitives makes its top splits ahead, two at a time on
//! rayon, before choosing which to open: splits of disjoint ranges commute. The tree does
//! not depend on the thread count. It can differ from the collapsed binary build's tree
//! only where no plane separates a range (all centres equal) or past [`MEDIAN_DEPTH`]: both
//! builds then halve the range in whatever order its references have, which can differ.

use super::binned::Binned;
use super::topdown::{Split, MEDIAN_DEPTH};
use super::{bounds_and_centers, Ctx, PrimRef};
use crate::wide::{leaf_ref, WNode, Wide, W};
use crate::Aabb;
use rayon::prelude::*;

/// A range of references that becomes a wide node (or, for one primitive, a leaf slot).
#[derive(Clone, Copy, Debug)]
struct Range {
    first: u32,
    count: u32,
    bounds: Aabb,
    /// The box of the doubled centres.
    centers: Aabb,
    /// Binary depth (splits from the root): past [`MEDIAN_DEPTH`] ranges are halved.
    depth: u32,
}

impl Range {
    fn of(refs: &[PrimRef], first: u32, depth: u32) -> Range {
        let (bounds, centers) = bounds_and_centers(refs);
        Range { first, count: refs.len() as u32, bounds, centers, depth }
    }
}

/// Builds over `refs` (reordered in place) into `out`, reusing its buffers; `bins` per axis
/// as [`super::binned::Binned`] takes them. Levels with at least `ctx.par` primitives are
/// made on rayon. Leaves hold one primitive (`refs[first]`).
pub(crate) fn build(refs: &mut [PrimRef], bins: usize, ctx: &Ctx, out: &mut Wide) {
    out.nodes.clear();
    out.levels.clear();
    out.built = None;
    if refs.is_empty() {
        return;
    }
    let split = Binned { bins: bins.clamp(2, 256) };
    let mut level = vec![Range::of(refs, 0, 0)];
    let (mut next, mut opened): (Vec<Range>, Vec<Slots>) = (Vec::new(), Vec::new());
    while !level.is_empty() {
        out.levels.push(out.nodes.len() as u32);
        open_level(&split, refs, &level, ctx, &mut opened);
        // Children are numbered after this level, in node then slot order: breadth-first.
        let mut child = out.nodes.len() + level.len();
        let mut opened = opened.iter();
        next.clear();
        for r in &level {
            let mut node = WNode::empty();
            if r.count as usize <= W {
                // A node of leaves: how the binary build would split it does not matter.
                let part = &refs[r.first as usize..(r.first + r.count) as usize];
                for (i, p) in part.iter().enumerate() {
                    node.set_slot_box(i, p.bounds());
                    node.child[i] = leaf_ref(r.first + i as u32, 1);
                }
            } else if let Some(o) = opened.next() {
                for (i, s) in o.ranges[..o.len].iter().enumerate() {
                    node.set_slot_box(i, s.bounds);
                    node.child[i] = if s.count == 1 {
                        leaf_ref(s.first, 1)
                    } else {
                        next.push(*s);
                        child += 1;
                        child as u32 - 1
                    };
                }
            }
            out.nodes.push(node);
        }
        std::mem::swap(&mut level, &mut next);
    }
    out.levels.push(out.nodes.len() as u32);
}

/// The slots of a node: the ranges its binary split and openings left (absolute `first`).
#[derive(Clone, Copy)]
struct Slots {
    len: usize,
    ranges: [Range; W],
}

/// Opens every range of `level` with more than eight primitives into `opened`, in level
/// order (a range of at most eight becomes a node of leaves and is not opened).
fn open_level(split: &Binned, refs: &mut [PrimRef], level: &[Range], ctx: &Ctx, opened: &mut Vec<Slots>) {
    // Each large range with its place in the level, then carved out of the slice in order
    // of `first` (a level's ranges are disjoint; breadth-first they are in that order only
    // within one parent).
    let mut big: Vec<(usize, &Range)> = level.iter().filter(|r| r.count as usize > W).enumerate().collect();
    big.sort_unstable_by_key(|(_, r)| r.first);
    let total: usize = big.iter().map(|(_, r)| r.count as usize).sum();
    let mut parts: Vec<(usize, &mut [PrimRef], &Range)> = Vec::with_capacity(big.len());
    let (mut rest, mut at) = (refs, 0usize);
    for (k, r) in big {
        let (_, tail) = std::mem::take(&mut rest).split_at_mut(r.first as usize - at);
        let (mine, tail) = tail.split_at_mut(r.count as usize);
        parts.push((k, mine, r));
        (rest, at) = (tail, (r.first + r.count) as usize);
    }
    let open = |(k, part, r): (usize, &mut [PrimRef], &Range)| (k, open_node(split, part, r, ctx));
    let mut made: Vec<(usize, Slots)> = if parts.len() > 1 && total >= ctx.par {
        parts.into_par_iter().map(open).collect()
    } else {
        parts.into_iter().map(open).collect()
    };
    made.sort_unstable_by_key(|m| m.0);
    opened.clear();
    opened.extend(made.iter().map(|m| m.1));
}

/// The slots of the node over `range` (references `refs`, more than eight): its binary
/// split, then the largest-area child opened (the last of equal ones) until eight slots or
/// none can open, as [`crate::wide::collapse`] opens the binary tree.
fn open_node(split: &Binned, refs: &mut [PrimRef], range: &Range, ctx: &Ctx) -> Slots {
    // Slot ranges are local to `refs` here. A large node's top splits are made ahead, in
    // parallel: splits of disjoint ranges commute, so the order they are made in is free.
    let mut slots = [Range { first: 0, ..*range }; W];
    let mut ahead: [Ahead; W] = Default::default();
    if range.count >= AHEAD_MIN {
        ahead[0] = split_ahead(split, refs, &slots[0], AHEAD_LEVELS, ctx);
    }
    let mut n = 1;
    while n < W {
        let area = |s: &Range| if s.count > 1 { s.bounds.half_area() } else { -1.0 };
        let pick = slots[..n].iter().map(area).enumerate().max_by(|x, y| x.1.total_cmp(&y.1));
        let Some((i, a)) = pick else { break };
        if a < 0.0 {
            break;
        }
        let ((left, la), (right, ra)) = match std::mem::take(&mut ahead[i]) {
            Ahead::Split(halves) => *halves,
            Ahead::Not => {
                let s = &slots[i];
                let part = &mut refs[s.first as usize..(s.first + s.count) as usize];
                let (l, r) = split_range(split, part, s, ctx);
                ((l, Ahead::Not), (r, Ahead::Not))
            }
        };
        (slots[i], slots[n], ahead[i], ahead[n]) = (left, right, la, ra);
        n += 1;
    }
    for s in &mut slots[..n] {
        s.first += range.first;
    }
    Slots { len: n, ranges: slots }
}

/// Ranges from this many primitives have their top splits made ahead, on rayon.
const AHEAD_MIN: u32 = 4096;
/// Binary levels made ahead (a node opens about three).
const AHEAD_LEVELS: u32 = 3;

/// Splits made ahead of a node's opening order: a range's two halves and theirs.
#[derive(Default)]
enum Ahead {
    #[default]
    Not,
    Split(Box<((Range, Ahead), (Range, Ahead))>),
}

/// [`split_range`] of `s` (whose references are `part`) and of its halves, `levels` deep,
/// the halves on rayon; ranges under [`AHEAD_MIN`] are left for the node to split.
fn split_ahead(split: &Binned, part: &mut [PrimRef], s: &Range, levels: u32, ctx: &Ctx) -> Ahead {
    if levels == 0 || s.count < AHEAD_MIN {
        return Ahead::Not;
    }
    let (l, r) = split_range(split, part, s, ctx);
    let (pl, pr) = part.split_at_mut(l.count as usize);
    let (la, ra) =
        rayon::join(|| split_ahead(split, pl, &l, levels - 1, ctx), || split_ahead(split, pr, &r, levels - 1, ctx));
    Ahead::Split(Box::new(((l, la), (r, ra))))
}

/// The binned builder's split of `s` (at least two primitives, whose references are
/// `part`), as the binary top-down build makes it: the SAH's plane, or halves when it finds
/// none or past [`MEDIAN_DEPTH`].
fn split_range(split: &Binned, part: &mut [PrimRef], s: &Range, ctx: &Ctx) -> (Range, Range) {
    let n = part.len();
    let choice = if s.depth < MEDIAN_DEPTH { split.split(part, &s.bounds, &s.centers, ctx) } else { None };
    let mid = match choice {
        Some(m) if m > 0 && m < n => m,
        _ => n / 2,
    };
    let (l, r) = part.split_at(mid);
    (Range::of(l, s.first, s.depth + 1), Range::of(r, s.first + mid as u32, s.depth + 1))
}
