//! One subtree of a partial update rebuilt from scratch, in place: its triangles are built
//! again at their current vertices, packed four to a packet into the packet slots the
//! subtree held, and the new binary subtree takes the old one's node indices.

use crate::blas::Prims;
use crate::build::{build_binary, Node2, PrimRef};
use crate::partial::{depth_room, PartialState};
use crate::tri4::{Tri4, NO_PRIM};
use crate::{Aabb, Blas, BuildConfig};

/// A rebuilt subtree would have been deeper than the traversal allows; nothing was changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct TooDeep;

/// One triangle of the subtree: the caller's id, its vertices and its index triple.
struct Tri {
    id: u32,
    v: [glam::Vec3; 3],
    idx: [u32; 3],
}

/// A subtree's rebuild made but not yet written: what it held and what replaces it.
pub(crate) struct Prepared {
    root: usize,
    /// The old subtree's nodes (its root excluded) and packet slots.
    nodes: Vec<u32>,
    packet_slots: Vec<u32>,
    tris: Vec<Tri>,
    packed: Packed,
}

/// Gathers the triangles under binary node `root` of `bin` at their current vertices and
/// builds their new subtree (reads only: the chosen subtrees are prepared in parallel).
pub(crate) fn prepare(blas: &Blas, bin: &[Node2], root: usize) -> Option<Prepared> {
    let Prims::Triangles { packets, slot_indices, .. } = &blas.prims else { return None };
    let (nodes, packet_slots) = subtree_parts(bin, root);
    let tris: Vec<Tri> = packet_slots
        .iter()
        .flat_map(|&s| {
            let p = &packets[s as usize];
            (0..4).filter(move |&l| p.ids[l] != NO_PRIM).map(move |l| (s as usize, l, p))
        })
        .map(|(s, l, p)| Tri { id: p.ids[l], v: p.get(l), idx: slot_indices[4 * s + l] })
        .collect();
    let packed = leaf_packets(&tris, &blas.config);
    Some(Prepared { root, nodes, packet_slots, tris, packed })
}

impl Prepared {
    /// The subtree's root.
    pub(crate) fn root(&self) -> usize {
        self.root
    }
}

/// Writes a prepared subtree (at `depth`) into the BLAS and `bin`, the BLAS's binary tree:
/// returns the number of triangles rebuilt and the new subtree's height. On `TooDeep` nothing
/// changed.
pub(crate) fn apply(
    blas: &mut Blas,
    bin: &mut Vec<Node2>,
    state: &mut PartialState,
    prepared: Prepared,
    depth: usize,
) -> Result<(usize, u16), TooDeep> {
    let Prims::Triangles { packets, slot_indices, slots: slot_of, .. } = &mut blas.prims else { return Ok((0, 0)) };
    let Prepared { root, nodes, packet_slots, tris, packed } = prepared;
    let Packed { sub, prefs, packets: new_packets, lane_tri } = packed;
    // The subtree's own slots, then spare ones, then new ones at the end of the arrays.
    let mut free_slots = packet_slots.clone();
    let short = new_packets.len().saturating_sub(free_slots.len());
    let from_spare = short.min(state.spare.len());
    free_slots.extend(state.spare.drain(state.spare.len() - from_spare..));
    let appended = short - from_spare;
    free_slots.extend((0..appended).map(|k| (packets.len() + k) as u32));
    free_slots.sort_unstable();
    let mut placed = Placed { prefs: &prefs, slots: &free_slots, next: 0, nodes: Vec::new(), at: Vec::new() };
    if !sub.is_empty() {
        placed.emit(&sub, 0);
    }
    let height = depth_of(&placed.nodes);
    if height > depth_room(depth) {
        let old_count = packets.len() as u32;
        state.spare.extend(free_slots.iter().filter(|&&s| s < old_count && !packet_slots.contains(&s)));
        return Err(TooDeep);
    }
    packets.resize(packets.len() + appended, Tri4::empty());
    blas.packet_boxes.resize(packets.len(), Aabb::EMPTY);
    blas.prim_ids.resize(4 * packets.len(), NO_PRIM);
    slot_indices.resize(4 * packets.len(), [0; 3]);
    // Packet k of the new subtree goes to slot `at[k]`; the slots left over get padding and
    // become spare.
    let mut slot_packet: Vec<Option<usize>> = vec![None; free_slots.len()];
    for &(slot_pos, k) in &placed.at {
        slot_packet[slot_pos] = Some(k);
    }
    state.spare.extend(free_slots.iter().zip(&slot_packet).filter(|(_, k)| k.is_none()).map(|(&s, _)| s));
    for (&s, k) in free_slots.iter().zip(slot_packet) {
        let s = s as usize;
        let p = k.map_or_else(Tri4::empty, |k| new_packets[k]);
        for lane in 0..4 {
            let slot = 4 * s + lane;
            blas.prim_ids[slot] = p.ids[lane];
            slot_indices[slot] = match k {
                Some(k) if p.ids[lane] != NO_PRIM => tris[lane_tri[4 * k + lane] as usize].idx,
                _ => [0; 3],
            };
            if let Some(o) = slot_of.get_mut(p.ids[lane] as usize) {
                *o = slot as u32;
            }
        }
        blas.packet_boxes[s] = p.bounds();
        packets[s] = p;
    }
    let (ct, ci) = (blas.config.traversal_cost, blas.config.intersection_cost);
    splice(bin, state, root, &placed.nodes, nodes, (ct, ci));
    Ok((tris.len(), u16::try_from(height).unwrap_or(u16::MAX)))
}

/// A rebuilt subtree before its packets have slots: the binary tree (root 0) whose leaves
/// address runs of `prefs` (packet boxes, `id` = packet index), the packets, and for each
/// packet lane `4 * k + lane` the index of its triangle in the gathered list.
struct Packed {
    sub: Vec<Node2>,
    prefs: Vec<PrimRef>,
    packets: Vec<Tri4>,
    lane_tri: Vec<u32>,
}

impl Packed {
    fn push_packet(&mut self, tris: &[Tri], refs: &[PrimRef]) {
        let mut p = Tri4::empty();
        for (lane, r) in refs.iter().enumerate() {
            let t = &tris[r.id as usize];
            p.set(lane, t.v, t.id);
        }
        self.lane_tri.extend((0..4).map(|lane| refs.get(lane).map_or(u32::MAX, |r| r.id)));
        self.prefs.push(PrimRef::new(p.bounds(), self.packets.len() as u32));
        self.packets.push(p);
    }
}

/// The build's own tree over the triangles, each leaf packed into its own packets (as
/// [`Blas::build`] does).
fn leaf_packets(tris: &[Tri], config: &BuildConfig) -> Packed {
    let mut refs: Vec<PrimRef> =
        tris.iter().enumerate().map(|(k, t)| PrimRef::new(Aabb::from_points(&t.v), k as u32)).collect();
    let mut sub = build_binary(&mut refs, config, 4);
    let need: usize = sub.iter().filter(|n| n.is_leaf()).map(|n| (n.count as usize).div_ceil(4)).sum();
    let mut out =
        Packed { sub: Vec::new(), prefs: Vec::new(), packets: Vec::with_capacity(need), lane_tri: Vec::new() };
    let mut leaves: Vec<usize> = (0..sub.len()).filter(|&i| sub[i].is_leaf()).collect();
    leaves.sort_unstable_by_key(|&i| sub[i].first);
    for i in leaves {
        let (first, count) = (sub[i].first as usize, sub[i].count as usize);
        let start = out.packets.len();
        for chunk in refs[first..first + count].chunks(4) {
            out.push_packet(tris, chunk);
        }
        sub[i].first = start as u32;
        sub[i].count = (out.packets.len() - start) as u32;
    }
    out.sub = sub;
    out
}

/// The new subtree with its packets placed in slots: `nodes` (root 0, children after their
/// parent, leaves over slot ranges) and, per placement, `(position in slots, packet)`.
struct Placed<'a> {
    prefs: &'a [PrimRef],
    slots: &'a [u32],
    next: usize,
    nodes: Vec<Node2>,
    at: Vec<(usize, usize)>,
}

impl Placed<'_> {
    /// Emits binary node `k` of `sub` and everything under it; returns its index in `nodes`.
    fn emit(&mut self, sub: &[Node2], k: usize) -> u32 {
        let n = sub[k];
        if n.is_leaf() {
            return self.emit_run(n.first as usize, n.count as usize);
        }
        let idx = self.nodes.len();
        self.nodes.push(n);
        let left = self.emit(sub, n.left as usize);
        let right = self.emit(sub, n.right as usize);
        self.nodes[idx] = Node2 { bounds: n.bounds, left, right, first: 0, count: 0 };
        idx as u32
    }

    /// Emits a leaf over packets `prefs[first .. first + count]` at the next slots if they are
    /// consecutive, else an interior node over the two halves of the run.
    fn emit_run(&mut self, first: usize, count: usize) -> u32 {
        let idx = self.nodes.len();
        let run = &self.slots[self.next..self.next + count];
        let bounds = self.prefs[first..first + count].iter().fold(Aabb::EMPTY, |b, r| b.union(r.bounds()));
        if count == 1 || run.windows(2).all(|w| w[1] == w[0] + 1) {
            for (j, r) in self.prefs[first..first + count].iter().enumerate() {
                self.at.push((self.next + j, r.id as usize));
            }
            self.nodes.push(Node2::leaf(bounds, run[0], count as u32));
            self.next += count;
            return idx as u32;
        }
        self.nodes.push(Node2::leaf(bounds, 0, 0));
        let half = count / 2;
        let left = self.emit_run(first, half);
        let right = self.emit_run(first + half, count - half);
        self.nodes[idx] = Node2 { bounds, left, right, first: 0, count: 0 };
        idx as u32
    }
}

/// The binary nodes under `root` (itself excluded) and the packet slots of its leaves, in
/// tree order.
fn subtree_parts(bin: &[Node2], root: usize) -> (Vec<u32>, Vec<u32>) {
    let (mut nodes, mut packet_slots) = (Vec::new(), Vec::new());
    let mut stack = vec![root];
    while let Some(i) = stack.pop() {
        if i != root {
            nodes.push(i as u32);
        }
        let n = bin[i];
        if n.is_leaf() {
            packet_slots.extend(n.first..n.first + n.count);
        } else {
            stack.push(n.right as usize);
            stack.push(n.left as usize);
        }
    }
    (nodes, packet_slots)
}

/// The depth of a binary tree with root 0 (0 for a lone leaf or an empty tree).
fn depth_of(sub: &[Node2]) -> usize {
    let mut deepest = 0;
    let mut stack = if sub.is_empty() { vec![] } else { vec![(0usize, 0usize)] };
    while let Some((i, d)) = stack.pop() {
        deepest = deepest.max(d);
        if !sub[i].is_leaf() {
            stack.push((sub[i].left as usize, d + 1));
            stack.push((sub[i].right as usize, d + 1));
        }
    }
    deepest
}

/// Writes the new subtree `sub` (root 0, children after their parent, leaves over slot
/// ranges) into `bin` at `root`, reusing the old subtree's `freed` node indices, then the
/// state's free list, then new ones; records the reference cost of every new node.
fn splice(
    bin: &mut Vec<Node2>,
    state: &mut PartialState,
    root: usize,
    sub: &[Node2],
    freed: Vec<u32>,
    (ct, ci): (f32, f32),
) {
    state.free.extend(freed);
    // Where each node of `sub` goes.
    let mut at = Vec::with_capacity(sub.len());
    for k in 0..sub.len() {
        at.push(if k == 0 {
            root as u32
        } else if let Some(i) = state.free.pop() {
            i
        } else {
            bin.push(Node2::leaf(Aabb::EMPTY, 0, 0));
            bin.len() as u32 - 1
        });
    }
    state.reference.resize(bin.len(), 0.0);
    // Costs bottom-up: `sub` has every child after its parent, so a reverse pass works.
    let mut cost = vec![0.0f32; sub.len()];
    for k in (0..sub.len()).rev() {
        let n = sub[k];
        let a = n.bounds.half_area();
        let node = if n.is_leaf() {
            cost[k] = ci * a * n.count as f32;
            n
        } else {
            let (l, r) = (n.left as usize, n.right as usize);
            cost[k] = ct * a + cost[l] + cost[r];
            Node2 { bounds: n.bounds, left: at[l], right: at[r], first: 0, count: 0 }
        };
        let i = at[k] as usize;
        bin[i] = node;
        state.reference[i] = if a > 0.0 { cost[k] / a } else { 0.0 };
    }
    // Unused freed nodes stay on the free list, unreachable.
}
