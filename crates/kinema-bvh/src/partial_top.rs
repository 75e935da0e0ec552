//! The top of a partial update: the nodes above a cut of the binary tree rebuilt over the
//! cut's subtrees each update (cheap: the cut is small), kept only when it lowers their cost.
//! Subtree rebuilds within a budget cannot reach the top levels, whose boxes grow most when a
//! whole mesh deforms; this does.

use crate::build::{build_binary, Node2, PrimRef};
use crate::partial::{PartialState, Scan, MAX_DEPTH};
use crate::BuildConfig;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Subtrees under the rebuilt top (the cut's size).
pub(crate) const TOP_CUT: usize = 256;

/// An interior node waiting to be opened, largest area first (ties by index).
#[derive(PartialEq)]
struct Open(f32, u32);

impl Eq for Open {}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0).then(other.1.cmp(&self.1))
    }
}

/// Rebuilds the nodes of `bin` above a cut of up to [`TOP_CUT`] subtrees (made by opening the
/// largest interior node first) with the SAH builder of `config`, each subtree one primitive.
/// Keeps the new top only when its traversal cost (`Ct` times the sum of its interior nodes'
/// areas) is lower and the tree stays within the depth bound. `rebuilt` lists the subtrees
/// rebuilt this update since the scan, with their new heights. Returns the SAH it won,
/// unnormalised (0 when the old top was kept).
pub(crate) fn rebuild_top(
    bin: &mut [Node2],
    state: &mut PartialState,
    config: &BuildConfig,
    rebuilt: &[(u32, u16)],
) -> f32 {
    let Some(first) = bin.first().copied() else { return 0.0 };
    if first.is_leaf() {
        return 0.0;
    }
    let ct = config.traversal_cost;
    // Open the largest interior nodes until the cut is full.
    let (mut opened, mut cut) = (Vec::new(), Vec::new());
    // A subtree rebuilt this update is not opened: the scan knows nothing of its new nodes.
    let mut fresh: Vec<u32> = rebuilt.iter().map(|&(r, _)| r).collect();
    fresh.sort_unstable();
    let mut heap = BinaryHeap::from([Open(first.bounds.half_area(), 0)]);
    while let Some(Open(_, i)) = heap.pop() {
        if heap.len() + 1 + cut.len() >= TOP_CUT || fresh.binary_search(&i).is_ok() {
            cut.push(i);
            continue;
        }
        opened.push(i);
        let n = bin[i as usize];
        for c in [n.left, n.right] {
            let child = &bin[c as usize];
            if child.is_leaf() {
                cut.push(c);
            } else {
                heap.push(Open(child.bounds.half_area(), c));
            }
        }
    }
    if cut.len() < 3 {
        return 0.0;
    }
    let old_cost: f32 = opened.iter().map(|&i| ct * bin[i as usize].bounds.half_area()).sum();
    let mut refs: Vec<PrimRef> = cut.iter().map(|&c| PrimRef::new(bin[c as usize].bounds, c)).collect();
    let one = BuildConfig { max_leaf_size: 1, ..*config };
    let top = build_binary(&mut refs, &one, 1);
    let new_cost: f32 = top.iter().filter(|n| !n.is_leaf()).map(|n| ct * n.bounds.half_area()).sum();
    let height = |c: u32| height_now(&state.scan, rebuilt, c as usize);
    if new_cost >= old_cost * (1.0 - 1e-4) || too_deep(&top, &refs, height) {
        return 0.0;
    }
    // New interior nodes take the opened ones' indices (the root keeps 0); leaves are the cut.
    let mut slots = opened.clone();
    slots.sort_unstable();
    let mut next = slots.into_iter();
    let at: Vec<u32> = top
        .iter()
        .enumerate()
        .map(|(k, n)| match (k, n.is_leaf()) {
            (_, true) => refs[n.first as usize].id,
            (0, false) => 0,
            _ => next.find(|&i| i != 0).unwrap_or(0),
        })
        .collect();
    state.free.extend(next.filter(|&i| i != 0));
    for (k, n) in top.iter().enumerate().filter(|(_, n)| !n.is_leaf()) {
        let (l, r) = (at[n.left as usize], at[n.right as usize]);
        bin[at[k] as usize] = Node2 { bounds: n.bounds, left: l, right: r, first: 0, count: 0 };
    }
    old_cost - new_cost
}

/// The height of subtree `i` now: the scan's, or deeper where a subtree rebuilt under it since
/// (`rebuilt`: root and new height) reaches further down.
fn height_now(scan: &Scan, rebuilt: &[(u32, u16)], i: usize) -> usize {
    if let Some(&(_, h)) = rebuilt.iter().find(|&&(r, _)| r as usize == i) {
        return usize::from(h);
    }
    let (s, e) = (scan.pre[i], scan.pre[i] + scan.size[i]);
    let below = rebuilt.iter().filter(|&&(r, _)| (s..e).contains(&scan.pre[r as usize]));
    below.fold(usize::from(scan.height[i]), |h, &(r, hr)| {
        let d = usize::from(scan.depth[r as usize] - scan.depth[i]);
        h.max(d + usize::from(hr))
    })
}

/// True when some cut subtree would end up deeper than [`MAX_DEPTH`] under the new top.
fn too_deep(top: &[Node2], refs: &[PrimRef], height: impl Fn(u32) -> usize) -> bool {
    let mut stack = vec![(0usize, 0usize)];
    while let Some((k, d)) = stack.pop() {
        let n = top[k];
        if n.is_leaf() {
            if d + height(refs[n.first as usize].id) > MAX_DEPTH {
                return true;
            }
        } else {
            stack.push((n.left as usize, d + 1));
            stack.push((n.right as usize, d + 1));
        }
    }
    false
}
