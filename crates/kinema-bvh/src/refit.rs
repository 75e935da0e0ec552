//! Refit of the traced 8-wide layout: one sweep from the deepest level to the root, each
//! level in parallel when it is large, on the calling thread's kernel path.

use crate::kernel::KernelIsa;
use crate::tri4::Tri4;
use crate::wide::{is_leaf, leaf_range, WNode, Wide, EMPTY, W};
use crate::Aabb;
use glam::Vec3;
use rayon::prelude::*;

/// Nodes per level from which a level is refitted with rayon.
const PAR_LEVEL: usize = 512;

/// Recomputes every slot box of `w` from the primitive boxes `prim_box(slot)` (slots in BVH
/// order). With `parallel`, large levels run on the rayon pool. The path is the calling
/// thread's ([`KernelIsa::current`]), also for the pool's share of the work; every path
/// computes the same boxes bit for bit (unions are exact).
pub(crate) fn refit<F: Fn(usize) -> Aabb + Sync>(w: &mut Wide, prim_box: F, parallel: bool) {
    let isa = KernelIsa::current();
    // Taken out and put back (not cloned): a refit allocates nothing after the first.
    let levels = std::mem::take(&mut w.levels);
    let mut bounds = std::mem::take(&mut w.node_bounds);
    bounds.resize(w.nodes.len(), Aabb::EMPTY);
    for d in (0..levels.len().saturating_sub(1)).rev() {
        let (start, end) = (levels[d] as usize, levels[d + 1] as usize);
        let cur = &mut w.nodes[start..end];
        let (upper, lower) = bounds.split_at_mut(end);
        let (cur_bounds, lower) = (&mut upper[start..], &*lower);
        if parallel && cur.len() >= PAR_LEVEL {
            let work = cur.par_chunks_mut(64).zip(cur_bounds.par_chunks_mut(64));
            work.for_each(|(c, b)| fix_nodes(isa, c, b, lower, end, &prim_box));
        } else {
            fix_nodes(isa, cur, cur_bounds, lower, end, &prim_box);
        }
    }
    w.levels = levels;
    w.node_bounds = bounds;
}

/// Refits `nodes` and stores each one's box in `out`; the box of interior child `c` is
/// `lower[c - end]` (the level below, refitted just before).
#[inline(always)]
fn fix_nodes<F: Fn(usize) -> Aabb>(
    isa: KernelIsa,
    nodes: &mut [WNode],
    out: &mut [Aabb],
    lower: &[Aabb],
    end: usize,
    prim_box: &F,
) {
    match isa {
        // SAFETY: `isa` came from `KernelIsa::current`, which only returns supported paths.
        #[cfg(target_arch = "x86_64")]
        KernelIsa::Avx2 | KernelIsa::Avx512 => unsafe { fix_nodes_avx2(nodes, out, lower, end, prim_box) },
        _ => fix_nodes_body(nodes, out, lower, end, prim_box),
    }
}

/// [`fix_nodes_body`] compiled for AVX2.
///
/// # Safety
/// The CPU must support AVX2, FMA, BMI1/2 and LZCNT.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt")]
unsafe fn fix_nodes_avx2<F: Fn(usize) -> Aabb>(
    nodes: &mut [WNode],
    out: &mut [Aabb],
    lower: &[Aabb],
    end: usize,
    prim_box: &F,
) {
    fix_nodes_body(nodes, out, lower, end, prim_box);
}

#[inline(always)]
fn fix_nodes_body<F: Fn(usize) -> Aabb>(
    nodes: &mut [WNode],
    out: &mut [Aabb],
    lower: &[Aabb],
    end: usize,
    prim_box: &F,
) {
    for (n, o) in nodes.iter_mut().zip(out) {
        let mut all = Aabb::EMPTY;
        for i in 0..W {
            let c = n.child[i];
            if c == EMPTY {
                continue;
            }
            let b = if is_leaf(c) {
                let (first, count) = leaf_range(c);
                (first..first + count).fold(Aabb::EMPTY, |b, p| b.union(prim_box(p)))
            } else {
                lower[c as usize - end]
            };
            n.set_slot_box(i, b);
            all = all.union(b);
        }
        *o = all;
    }
}

/// Moves each packet's lanes to their vertices in `positions` (`slot_indices`: four index
/// triples per packet) and stores the packet's new box, on path `isa` ([`Tri4::move_to`]).
#[inline]
pub(crate) fn move_packets(
    isa: KernelIsa,
    packets: &mut [Tri4],
    slot_indices: &[[u32; 3]],
    boxes: &mut [Aabb],
    positions: &[Vec3],
) {
    match isa {
        // SAFETY: `isa` came from `KernelIsa::current`, which only returns supported paths.
        #[cfg(target_arch = "x86_64")]
        KernelIsa::Avx2 | KernelIsa::Avx512 => unsafe { move_packets_avx2(packets, slot_indices, boxes, positions) },
        _ => move_packets_body(packets, slot_indices, boxes, positions),
    }
}

/// [`move_packets_body`] compiled for AVX2.
///
/// # Safety
/// The CPU must support AVX2, FMA, BMI1/2 and LZCNT.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt")]
unsafe fn move_packets_avx2(packets: &mut [Tri4], slot_indices: &[[u32; 3]], boxes: &mut [Aabb], positions: &[Vec3]) {
    move_packets_body(packets, slot_indices, boxes, positions);
}

#[inline(always)]
fn move_packets_body(packets: &mut [Tri4], slot_indices: &[[u32; 3]], boxes: &mut [Aabb], positions: &[Vec3]) {
    for ((p, idx), b) in packets.iter_mut().zip(slot_indices.chunks(4)).zip(boxes.iter_mut()) {
        *b = p.move_to(positions, idx);
    }
}
