//! The node boxes of a BVH as an overlay draws them: the boxes at one depth of the traced
//! 8-wide tree, or its leaves, each with how much it has grown since the tree was built.
//!
//! Growth is a box's surface area against the area the same node had right after its build
//! ([`BuiltAreas`], recorded when a build collapses its tree). A refit keeps the topology, so
//! node `i` slot `s` is the same subtree frame after frame and the ratio is refit's bloat. A
//! tree whose topology changed after its build (rotations) has no reference: growth is `None`.

use crate::wide::{is_leaf, WNode, Wide, EMPTY, W};
use crate::{Aabb, Blas, BvhError, Tlas};

/// Which boxes of a tree to list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeLevel {
    /// The boxes `d` levels below the root of the traced 8-wide tree: 0 is the root's box,
    /// 1 its (up to eight) children, and so on. Leaves that end above depth `d` are not
    /// listed; a depth past the tree's lists nothing.
    Depth(u32),
    /// Every leaf box (each holds up to the builder's leaf size of primitives).
    Leaves,
}

/// One node box of a tree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeBox {
    /// The box, in the tree's space (object space for a BLAS, world space for a TLAS).
    pub bounds: Aabb,
    /// Depth in the 8-wide tree (root 0).
    pub depth: u32,
    /// The box is a leaf's.
    pub leaf: bool,
    /// Surface area now over the area right after the build (1 for a fresh tree). `None`
    /// when the tree's topology changed since its build (rotations) or the built box had zero
    /// area (a point); [`f32::INFINITY`] is never returned: a built area of zero with a
    /// non-zero area now gives `None` too.
    pub growth: Option<f32>,
}

/// Half surface areas of every slot of a wide tree right after its build, and of the root.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct BuiltAreas {
    root: f32,
    slots: Vec<[f32; W]>,
}

impl BuiltAreas {
    /// The areas of `w` as it is now.
    pub(crate) fn of(w: &Wide) -> BuiltAreas {
        let mut a = BuiltAreas::default();
        a.refill(w);
        a
    }

    /// [`BuiltAreas::of`] into `self`, reusing its buffer (a TLAS rebuilt in place).
    pub(crate) fn refill(&mut self, w: &Wide) {
        self.slots.clear();
        self.slots.extend(w.nodes.iter().map(WNode::slot_half_areas));
        self.root = w.nodes.first().map_or(0.0, |n| n.bounds().half_area());
    }

    /// Bytes held.
    pub(crate) fn bytes(&self) -> usize {
        std::mem::size_of_val(&self.slots[..])
    }
}

/// `now / built`, or `None` without a usable reference.
fn growth(now: f32, built: Option<f32>) -> Option<f32> {
    let built = built?;
    if built > 0.0 && built.is_finite() && now.is_finite() {
        Some(now / built)
    } else if built == 0.0 && now == 0.0 {
        Some(1.0)
    } else {
        None
    }
}

/// The boxes of `w` at `level`, in breadth-first order.
pub(crate) fn node_boxes(w: &Wide, level: NodeLevel) -> Vec<NodeBox> {
    let Some(root) = w.nodes.first() else { return Vec::new() };
    let built = w.built.as_ref();
    let slot = |node: usize, s: usize, depth: u32| {
        let b = w.nodes[node].slot_box(s);
        let reference = built.and_then(|a| a.slots.get(node)).map(|r| r[s]);
        NodeBox { bounds: b, depth, leaf: is_leaf(w.nodes[node].child[s]), growth: growth(b.half_area(), reference) }
    };
    let used = |node: usize| (0..W).filter(move |&s| w.nodes[node].child[s] != EMPTY);
    match level {
        NodeLevel::Depth(0) => {
            let b = root.bounds();
            vec![NodeBox { bounds: b, depth: 0, leaf: false, growth: growth(b.half_area(), built.map(|a| a.root)) }]
        }
        NodeLevel::Depth(d) => {
            let parents = d as usize - 1;
            let Some(range) = w.levels.get(parents..=parents + 1) else { return Vec::new() };
            (range[0] as usize..range[1] as usize).flat_map(|n| used(n).map(move |s| slot(n, s, d))).collect()
        }
        NodeLevel::Leaves => {
            let mut out = Vec::new();
            for (depth, pair) in w.levels.windows(2).enumerate() {
                for n in pair[0] as usize..pair[1] as usize {
                    let leaves = used(n).filter(|&s| is_leaf(w.nodes[n].child[s]));
                    out.extend(leaves.map(|s| slot(n, s, depth as u32 + 1)));
                }
            }
            out
        }
    }
}

impl Blas {
    /// The node boxes at `level` (object space), each with its growth since the last build
    /// (see [`NodeBox::growth`]; `None` for every box once [`Blas::refit_rotate`] has
    /// restructured the tree). Empty for an empty BLAS.
    #[must_use]
    pub fn node_boxes(&self, level: NodeLevel) -> Vec<NodeBox> {
        node_boxes(&self.wide, level)
    }

    /// The BLAS a rebuild over its current primitives would make, with this one's build
    /// settings: the same tree as [`Blas::rebuild`] over the positions last given, without
    /// needing them (they are read back from the BLAS's own copy). For comparing a refitted
    /// tree with a fresh one.
    ///
    /// # Errors
    /// None in practice (the primitives were checked when they were given); a build error is
    /// passed on.
    pub fn fresh_rebuild(&self) -> Result<Blas, BvhError> {
        match &self.prims {
            crate::blas::Prims::Triangles { packets, vertex_count, quant, .. } => {
                let mut soup = vec![glam::Vec3::ZERO; self.count * 3];
                for p in packets {
                    for (lane, &id) in p.ids.iter().enumerate() {
                        if let Some(t) = soup.get_mut(id as usize * 3..id as usize * 3 + 3) {
                            t.copy_from_slice(&p.get(lane));
                        }
                    }
                }
                let soup_indices: Vec<[u32; 3]> =
                    (0..self.count as u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
                // The soup holds the vertices as stored (snapped, under a grid): built exactly,
                // then given this BLAS's grid, so it traces the same triangles.
                let exact = crate::BuildConfig { vertices: crate::VertexPrecision::Exact, ..self.config };
                let mut fresh = Blas::build(&soup, &soup_indices, &exact)?;
                fresh.config = self.config;
                let caller = self.caller_indices();
                if let crate::blas::Prims::Triangles { slot_indices, vertex_count: v, quant: q, .. } = &mut fresh.prims
                {
                    *slot_indices = crate::blas::slot_order(&caller, &fresh.prim_ids);
                    *v = *vertex_count;
                    q.clone_from(quant);
                }
                fresh.requantize();
                Ok(fresh)
            }
            crate::blas::Prims::Spheres(sorted) => {
                let mut spheres = vec![(glam::Vec3::ZERO, 0.0); self.count];
                for (s, &id) in sorted.iter().zip(&self.prim_ids) {
                    if let Some(d) = spheres.get_mut(id as usize) {
                        *d = (s.truncate(), s.w);
                    }
                }
                Blas::build_spheres(&spheres, &self.config)
            }
        }
    }
}

impl Tlas {
    /// The node boxes at `level` (world space; a leaf box is one instance's world box), each
    /// with its growth since the last build ([`Tlas::refit`] keeps the reference). Empty for a
    /// TLAS without instances.
    #[must_use]
    pub fn node_boxes(&self, level: NodeLevel) -> Vec<NodeBox> {
        node_boxes(self.wide(), level)
    }
}
