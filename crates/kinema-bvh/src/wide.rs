//! The traced layout: an 8-wide BVH of flat 256-byte nodes in breadth-first order, collapsed
//! from a binary tree. Children always follow their parent, so refit is one reverse sweep.
//! Each node's eight boxes are tested as two independent 4-lane SSE halves.

use crate::build::Node2;
use crate::Aabb;
use glam::{Vec3, Vec4};

/// Largest leaf (primitives per child slot) the child encoding holds.
pub(crate) const MAX_LEAF: usize = 16;
/// Largest primitive count the child encoding addresses.
pub(crate) const MAX_PRIMS: usize = (1 << 27) - MAX_LEAF;
/// Child slot flag: the slot is a leaf.
pub(crate) const LEAF_BIT: u32 = 1 << 31;
/// An unused child slot (its box is empty, so no ray ever enters it).
pub(crate) const EMPTY: u32 = u32::MAX;

/// Children per node.
pub(crate) const W: usize = 8;

/// Eight child boxes as SoA rows `[min x, max x, min y, max y, min z, max z]`, each row two
/// 4-lane halves, and eight child references: an interior child is a node index; a leaf is
/// `LEAF_BIT | (count-1) << 27 | first`; an unused slot is [`EMPTY`] with an empty box.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub(crate) struct WNode {
    pub b: [[Vec4; 2]; 6],
    pub child: [u32; W],
    pad: [u32; W],
}

const _: () = assert!(std::mem::size_of::<WNode>() == 256);
const _: () = assert!(std::mem::align_of::<WNode>() == 64);

/// Encodes a leaf child reference.
#[inline]
pub(crate) fn leaf_ref(first: u32, count: u32) -> u32 {
    debug_assert!(count >= 1 && count as usize <= MAX_LEAF && (first as usize) < MAX_PRIMS);
    LEAF_BIT | (count - 1) << 27 | first
}

/// Decodes a leaf reference into `(first, count)`.
#[inline(always)]
pub(crate) fn leaf_range(r: u32) -> (usize, usize) {
    ((r & ((1 << 27) - 1)) as usize, ((r >> 27) & 15) as usize + 1)
}

#[inline(always)]
pub(crate) fn is_leaf(r: u32) -> bool {
    r & LEAF_BIT != 0
}

impl WNode {
    /// A node with only empty slots.
    pub fn empty() -> Self {
        let inf = [Vec4::splat(f32::INFINITY); 2];
        let ninf = [Vec4::splat(f32::NEG_INFINITY); 2];
        Self { b: [inf, ninf, inf, ninf, inf, ninf], child: [EMPTY; W], pad: [0; W] }
    }

    /// The box of slot `i`.
    #[inline]
    pub fn slot_box(&self, i: usize) -> Aabb {
        let (h, l) = (i / 4, i % 4);
        let g = |row: usize| self.b[row][h][l];
        Aabb::new(Vec3::new(g(0), g(2), g(4)), Vec3::new(g(1), g(3), g(5)))
    }

    /// Sets the box of slot `i`.
    #[inline(always)]
    pub fn set_slot_box(&mut self, i: usize, a: Aabb) {
        let (h, l) = (i / 4, i % 4);
        let v = [a.min.x, a.max.x, a.min.y, a.max.y, a.min.z, a.max.z];
        for (row, x) in v.into_iter().enumerate() {
            self.b[row][h][l] = x;
        }
    }

    /// Half the area of each slot's box, bit for bit `slot_box(i).half_area()` (0 for an
    /// empty slot), four slots at a time.
    #[inline(always)]
    pub fn slot_half_areas(&self) -> [f32; W] {
        let mut out = [0.0; W];
        for (h, four) in out.chunks_exact_mut(4).enumerate() {
            let b = |row: usize| self.b[row][h];
            let (ex, ey, ez) = (b(1) - b(0), b(3) - b(2), b(5) - b(4));
            let empty = ex.cmplt(Vec4::ZERO) | ey.cmplt(Vec4::ZERO) | ez.cmplt(Vec4::ZERO);
            four.copy_from_slice(&Vec4::select(empty, Vec4::ZERO, ex * ey + ey * ez + ez * ex).to_array());
        }
        out
    }

    /// Union of the slot boxes.
    #[inline(always)]
    pub fn bounds(&self) -> Aabb {
        let lo = |row: usize| self.b[row][0].min(self.b[row][1]).min_element();
        let hi = |row: usize| self.b[row][0].max(self.b[row][1]).max_element();
        Aabb::new(Vec3::new(lo(0), lo(2), lo(4)), Vec3::new(hi(1), hi(3), hi(5)))
    }
}

/// A collapsed tree: nodes in BFS order and the start index of each depth level.
#[derive(Clone, Debug, Default)]
pub(crate) struct Wide {
    pub nodes: Vec<WNode>,
    /// `levels[d]..levels[d + 1]` are the nodes at depth `d`; the last entry is `nodes.len()`.
    pub levels: Vec<u32>,
    /// Slot areas right after the build ([`collapse`]); `None` once the topology changed
    /// since (a collapse of a rotated tree). Refits keep it: growth is measured against it.
    pub built: Option<crate::nodes::BuiltAreas>,
    /// Each node's box as the last refit computed it (refit scratch: a parent reads its child's
    /// 24 bytes here, not the child's 256-byte node, which a large tree has evicted by then).
    pub node_bounds: Vec<Aabb>,
}

/// Collapses a binary tree (root 0) to 8-wide: each wide node takes its binary node's children
/// and repeatedly opens the interior child of largest area until it has eight.
pub(crate) fn collapse(bin: &[Node2]) -> Wide {
    let mut w = Wide::default();
    collapse_into(bin, &mut w);
    w.built = Some(crate::nodes::BuiltAreas::of(&w));
    w
}

/// [`collapse`] into `w`, reusing its buffers (a refit with rotations collapses every frame).
pub(crate) fn collapse_into(bin: &[Node2], w: &mut Wide) {
    w.nodes.clear();
    w.levels.clear();
    w.built = None;
    if bin.is_empty() {
        return;
    }
    // `src[k]` is the binary node wide node `k` is made from; breadth-first, so the queue is
    // the output order itself and a level ends where the previous level's children end.
    let mut src: Vec<u32> = Vec::with_capacity(w.nodes.capacity().max(1));
    src.push(0);
    let (mut k, mut level_end) = (0usize, 0usize);
    while k < src.len() {
        if k == level_end {
            w.levels.push(k as u32);
            level_end = src.len();
        }
        let (kids, count) = gather(bin, src[k] as usize);
        let mut node = WNode::empty();
        for (i, &c) in kids[..count].iter().enumerate() {
            let n = &bin[c];
            node.set_slot_box(i, n.bounds);
            node.child[i] = if n.is_leaf() {
                leaf_ref(n.first, n.count)
            } else {
                src.push(c as u32);
                src.len() as u32 - 1
            };
        }
        w.nodes.push(node);
        k += 1;
    }
    w.levels.push(w.nodes.len() as u32);
}

/// Up to `W` binary nodes that become the children of the wide node made from `b`.
fn gather(bin: &[Node2], b: usize) -> ([usize; W], usize) {
    let mut kids = [b; W];
    if bin[b].is_leaf() {
        return (kids, 1);
    }
    // Child index and its area (negative for leaves, which cannot be opened).
    let area = |k: usize| if bin[k].is_leaf() { -1.0 } else { bin[k].bounds.half_area() };
    let mut a = [0.0f32; W];
    (kids[0], kids[1]) = (bin[b].left as usize, bin[b].right as usize);
    (a[0], a[1]) = (area(kids[0]), area(kids[1]));
    let mut n = 2;
    while n < W {
        let (i, &ai) = a[..n].iter().enumerate().max_by(|x, y| x.1.total_cmp(y.1)).unwrap_or((0, &-1.0));
        if ai < 0.0 {
            break;
        }
        let k = kids[i];
        (kids[i], kids[n]) = (bin[k].left as usize, bin[k].right as usize);
        (a[i], a[n]) = (area(kids[i]), area(kids[n]));
        n += 1;
    }
    (kids, n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leaf_encoding_round_trips() {
        for (f, c) in [(0, 1), (5, 16), (MAX_PRIMS as u32 - 1, 3)] {
            let r = leaf_ref(f, c);
            assert!(is_leaf(r) && r != EMPTY);
            assert_eq!(leaf_range(r), (f as usize, c as usize));
        }
        assert!(!is_leaf(12345));
    }

    #[test]
    fn slot_boxes_round_trip() {
        let mut n = WNode::empty();
        let a = Aabb::new(Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 5.0, 6.0));
        n.set_slot_box(6, a);
        assert_eq!(n.slot_box(6), a);
        assert!(n.slot_box(5).is_empty());
        assert_eq!(n.bounds(), a);
        let flat = Aabb::new(Vec3::new(1.0, 2.0, 3.0), Vec3::new(1.0, 5.0, 7.0));
        n.set_slot_box(1, flat);
        let areas = n.slot_half_areas();
        for (i, &got) in areas.iter().enumerate() {
            assert_eq!(got.to_bits(), n.slot_box(i).half_area().to_bits(), "slot {i}");
        }
        assert_eq!((areas[6], areas[1], areas[0]), (9.0 + 9.0 + 9.0, 12.0, 0.0));
    }

    #[test]
    fn empty_node_has_empty_slots() {
        let n = WNode::empty();
        for i in 0..W {
            assert!(n.slot_box(i).is_empty());
        }
    }
}
