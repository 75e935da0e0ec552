//! Bottom-level BVH over one mesh (triangles) or one set of spheres: build, refit, rebuild.

use crate::build::Node2;
use crate::build::{build_binary, PrimRef};
use crate::quant::{snap_for, QuantTris};
use crate::refit::refit;
use crate::tri4::Tri4;
use crate::wide::{collapse, Wide, MAX_PRIMS};
use crate::{Aabb, BuildConfig, BvhError};
use glam::{Vec3, Vec4};
use rayon::prelude::*;

/// The primitives of a BLAS, in BVH order.
#[derive(Clone, Debug)]
pub(crate) enum Prims {
    /// Triangle packets in BVH order, and the caller's index buffer in the same slot order
    /// (`slot_indices[4 * packet + lane]`, zeros for padding lanes): a refit reads it in one
    /// sequential pass. [`Blas::caller_indices`] gives it back in the caller's order.
    /// `slots[prim]` is the slot of the caller's triangle `prim` (the inverse of `prim_ids`).
    /// `quant` is the traversal's 16-bit copy under [`crate::VertexPrecision::Grid16`] (the
    /// packets then hold the snapped positions).
    Triangles {
        packets: Vec<Tri4>,
        slot_indices: Vec<[u32; 3]>,
        slots: Vec<u32>,
        vertex_count: usize,
        quant: Option<Box<QuantTris>>,
    },
    /// Spheres as `(centre, radius)`.
    Spheres(Vec<Vec4>),
}

/// A bottom-level BVH: a 8-wide tree over its own copy of the geometry in BVH order, plus the
/// map from BVH order to the caller's primitive order. It keeps no reference to caller data.
#[derive(Clone, Debug)]
pub struct Blas {
    pub(crate) wide: Wide,
    pub(crate) prims: Prims,
    /// `prim_ids[slot]` = the caller's index of the primitive stored at `slot` (for triangles
    /// slot = 4 * packet + lane, `u32::MAX` for padding lanes).
    pub(crate) prim_ids: Vec<u32>,
    /// Number of primitives.
    pub(crate) count: usize,
    pub(crate) config: BuildConfig,
    /// The binary tree the rotations of [`Blas::refit_rotate`] work on (leaves address packet
    /// ranges), kept between its calls; `None` until the first (a refit keeps
    /// its topology, so it stays valid; a rebuild drops it).
    pub(crate) bin: Option<Vec<Node2>>,
    /// What [`Blas::refit_partial`] keeps per node of `bin` (its reference costs and free
    /// list); `None` until its first call, dropped by a rebuild or a rotation.
    pub(crate) partial: Option<Box<crate::partial::PartialState>>,
    /// Each triangle packet's box at the last [`Blas::move_vertices`] (the refit sweep's
    /// leaf input); empty until the first move, then reused, so a refit allocates nothing.
    pub(crate) packet_boxes: Vec<Aabb>,
}

pub(crate) fn check_finite(positions: &[Vec3]) -> Result<(), BvhError> {
    // Largest magnitude bits over every coordinate, without branches (so it vectorises): an
    // exponent of all ones is an infinity or NaN. Only then is the first one looked for.
    const MAGNITUDE: u32 = 0x7fff_ffff;
    let bits = |x: f32| x.to_bits() & MAGNITUDE;
    let flat: &[f32] = bytemuck::cast_slice(positions);
    let widest = flat.iter().fold(0, |m: u32, &x| m.max(bits(x)));
    if widest < f32::INFINITY.to_bits() {
        return Ok(());
    }
    match positions.iter().position(|p| !p.is_finite()) {
        Some(index) => Err(BvhError::NonFinite { index }),
        None => Ok(()),
    }
}

pub(crate) fn check_count(count: usize) -> Result<(), BvhError> {
    if count > MAX_PRIMS {
        return Err(BvhError::TooManyPrimitives { count, limit: MAX_PRIMS });
    }
    Ok(())
}

pub(crate) fn check_indices(indices: &[[u32; 3]], vertex_count: usize) -> Result<(), BvhError> {
    for (triangle, t) in indices.iter().enumerate() {
        if let Some(&index) = t.iter().find(|&&i| i as usize >= vertex_count) {
            return Err(BvhError::IndexOutOfRange { triangle, index, vertex_count });
        }
    }
    Ok(())
}

pub(crate) fn gather(positions: &[Vec3], idx: &[u32; 3]) -> [Vec3; 3] {
    idx.map(|i| positions[i as usize])
}

/// The caller's triangles `indices` in BVH slot order (`prim_ids[slot]`; zeros for padding).
pub(crate) fn slot_order(indices: &[[u32; 3]], prim_ids: &[u32]) -> Vec<[u32; 3]> {
    prim_ids.iter().map(|&id| indices.get(id as usize).copied().unwrap_or([0; 3])).collect()
}

/// The slot of each of `count` caller primitives: the inverse of `prim_ids` (padding skipped).
pub(crate) fn slots_of(prim_ids: &[u32], count: usize) -> Vec<u32> {
    let mut slots = vec![u32::MAX; count];
    for (slot, &id) in prim_ids.iter().enumerate() {
        if let Some(s) = slots.get_mut(id as usize) {
            *s = slot as u32;
        }
    }
    slots
}

impl Blas {
    /// Builds a BLAS over triangles `indices` into `positions` (any units).
    ///
    /// Triangles keep the vertex order of `indices`; zero-area triangles are kept and never
    /// hit. No triangles gives an empty BLAS that no ray hits.
    ///
    /// # Errors
    /// [`BvhError::NonFinite`] for a NaN/infinite position (checked before building),
    /// [`BvhError::IndexOutOfRange`], [`BvhError::TooManyPrimitives`] past 2^27 - 16.
    pub fn build(positions: &[Vec3], indices: &[[u32; 3]], config: &BuildConfig) -> Result<Blas, BvhError> {
        check_count(indices.len())?;
        check_finite(positions)?;
        check_indices(indices, positions.len())?;
        let par = config.parallel_threshold > 0 && indices.len() >= config.parallel_threshold;
        let snapped = snap_for(config, positions, par);
        let positions = snapped.as_ref().map_or(positions, |s| &s.positions[..]);
        let boxes = indices.iter().map(|t| Aabb::from_points(&gather(positions, t))).collect();
        let mut refs = prim_refs(boxes);
        let mut bin = build_binary(&mut refs, config, 4);
        let packets = packetize(&mut bin, &refs, |id| gather(positions, &indices[id as usize]));
        let mut blas = Blas::from_packets(&bin, packets, indices, positions.len(), config);
        blas.set_quant(snapped);
        Ok(blas)
    }

    /// A triangle BLAS from its binary tree and leaf packets (in BVH order) over the caller's
    /// `indices` into `vertex_count` vertices: the 8-wide tree, the order map and its inverse,
    /// and the index buffer in slot order.
    pub(crate) fn from_packets(
        bin: &[Node2],
        packets: Vec<Tri4>,
        indices: &[[u32; 3]],
        vertex_count: usize,
        config: &BuildConfig,
    ) -> Blas {
        let prim_ids: Vec<u32> = packets.iter().flat_map(|p| p.ids).collect();
        let slot_indices = slot_order(indices, &prim_ids);
        let slots = slots_of(&prim_ids, indices.len());
        let prims = Prims::Triangles { packets, slot_indices, slots, vertex_count, quant: None };
        let wide = collapse(bin);
        Blas {
            wide,
            prims,
            prim_ids,
            count: indices.len(),
            config: *config,
            bin: None,
            partial: None,
            packet_boxes: Vec::new(),
        }
    }

    /// Builds a BLAS over spheres `(centre, radius)`; a zero radius is allowed (never hit
    /// except exactly through the centre).
    ///
    /// # Errors
    /// [`BvhError::NonFinite`], [`BvhError::NegativeRadius`], [`BvhError::TooManyPrimitives`].
    pub fn build_spheres(spheres: &[(Vec3, f32)], config: &BuildConfig) -> Result<Blas, BvhError> {
        let s = check_spheres(spheres)?;
        let (wide, prim_ids) = build_tree(s.iter().map(|&s| sphere_box(s)).collect(), config);
        let sorted = prim_ids.iter().map(|&i| s[i as usize]).collect();
        Ok(Blas {
            wide,
            prims: Prims::Spheres(sorted),
            prim_ids,
            count: s.len(),
            config: *config,
            bin: None,
            partial: None,
            packet_boxes: Vec::new(),
        })
    }

    /// Moves the vertices to `positions` (same length and index buffer as at build) and
    /// recomputes every box of the traced 8-wide tree in one bottom-up sweep; the topology is
    /// kept, so quality can degrade (see [`Blas::sah_cost`]). Parallel for large meshes.
    /// Under [`crate::VertexPrecision::Grid16`] the positions are first snapped to a new grid
    /// over their box.
    ///
    /// # Errors
    /// [`BvhError::CountMismatch`] for a different vertex count, [`BvhError::NonFinite`],
    /// [`BvhError::WrongPrimitiveKind`] on a sphere BLAS. On error the BLAS is unchanged.
    pub fn refit(&mut self, positions: &[Vec3]) -> Result<(), BvhError> {
        let par = self.move_vertices(positions)?;
        let boxes = &self.packet_boxes;
        refit(&mut self.wide, |i| boxes[i], par);
        Ok(())
    }

    /// Copies `positions` into the triangle packets (same length as at build) and records each
    /// packet's new box in `packet_boxes`, in the same pass; returns whether the mesh is large
    /// enough to be worked on in parallel. Under [`crate::VertexPrecision::Grid16`] the
    /// positions are snapped to a new grid over them and both copies of the packets moved
    /// ([`Blas::move_to_grid`]). On error nothing changed.
    pub(crate) fn move_vertices(&mut self, positions: &[Vec3]) -> Result<bool, BvhError> {
        let par = self.prim_count() >= self.config.parallel_threshold.max(1) && self.config.parallel_threshold > 0;
        let Prims::Triangles { vertex_count, .. } = &self.prims else {
            return Err(BvhError::WrongPrimitiveKind { requested: "triangles", actual: "spheres" });
        };
        if positions.len() != *vertex_count {
            return Err(BvhError::CountMismatch { expected: *vertex_count, got: positions.len() });
        }
        check_finite(positions)?;
        if self.config.vertices == crate::VertexPrecision::Grid16 && self.move_to_grid(positions, par) {
            return Ok(par);
        }
        let Prims::Triangles { packets, slot_indices, .. } = &mut self.prims else {
            return Err(BvhError::WrongPrimitiveKind { requested: "triangles", actual: "spheres" });
        };
        let boxes = &mut self.packet_boxes;
        boxes.resize(packets.len(), Aabb::EMPTY);
        let isa = crate::KernelIsa::current();
        if par {
            const CHUNK: usize = 256;
            let work =
                packets.par_chunks_mut(CHUNK).zip(slot_indices.par_chunks(4 * CHUNK)).zip(boxes.par_chunks_mut(CHUNK));
            work.for_each(|((p, idx), b)| crate::refit::move_packets(isa, p, idx, b, positions));
        } else {
            crate::refit::move_packets(isa, packets, slot_indices, boxes, positions);
        }
        Ok(par)
    }

    /// Moves sphere `i` to `spheres[i]` and refits, as [`Blas::refit`] does for triangles.
    ///
    /// # Errors
    /// [`BvhError::CountMismatch`], [`BvhError::NonFinite`], [`BvhError::NegativeRadius`],
    /// [`BvhError::WrongPrimitiveKind`] on a triangle BLAS.
    pub fn refit_spheres(&mut self, spheres: &[(Vec3, f32)]) -> Result<(), BvhError> {
        let n = self.prim_count();
        let Prims::Spheres(dst) = &mut self.prims else {
            return Err(BvhError::WrongPrimitiveKind { requested: "spheres", actual: "triangles" });
        };
        if spheres.len() != n {
            return Err(BvhError::CountMismatch { expected: n, got: spheres.len() });
        }
        let s = check_spheres(spheres)?;
        for (d, &id) in dst.iter_mut().zip(&self.prim_ids) {
            *d = s[id as usize];
        }
        let dst = &*dst;
        refit(&mut self.wide, |i| sphere_box(dst[i]), false);
        Ok(())
    }

    /// Rebuilds from scratch over `positions` with the index buffer given at build.
    ///
    /// # Errors
    /// As [`Blas::refit`]; on error the BLAS is unchanged.
    pub fn rebuild(&mut self, positions: &[Vec3], config: &BuildConfig) -> Result<(), BvhError> {
        let Prims::Triangles { vertex_count, .. } = &self.prims else {
            return Err(BvhError::WrongPrimitiveKind { requested: "triangles", actual: "spheres" });
        };
        if positions.len() != *vertex_count {
            return Err(BvhError::CountMismatch { expected: *vertex_count, got: positions.len() });
        }
        *self = Blas::build(positions, &self.caller_indices(), config)?;
        Ok(())
    }

    /// The vertices of the caller's triangle `prim` as the BLAS holds them now (given at the
    /// last build, refit or rebuild), bit for bit (under [`crate::VertexPrecision::Grid16`]
    /// the snapped vertices, the ones the rays hit); `None` for a sphere BLAS or `prim` out of
    /// range. Shading can read a deforming mesh's posed triangle here instead of keeping its
    /// own copy of the vertices.
    #[must_use]
    pub fn triangle(&self, prim: usize) -> Option<[Vec3; 3]> {
        let Prims::Triangles { packets, slots, .. } = &self.prims else { return None };
        let slot = *slots.get(prim)? as usize;
        Some(packets.get(slot / 4)?.get(slot % 4))
    }

    /// The index buffer given at build, in the caller's triangle order (empty for spheres).
    #[must_use]
    pub fn caller_indices(&self) -> Vec<[u32; 3]> {
        let Prims::Triangles { slot_indices, .. } = &self.prims else { return Vec::new() };
        let mut out = vec![[0; 3]; self.count];
        for (&id, &t) in self.prim_ids.iter().zip(slot_indices) {
            if let Some(o) = out.get_mut(id as usize) {
                *o = t;
            }
        }
        out
    }

    /// The box of everything in the BLAS (object space); [`Aabb::EMPTY`] when empty.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.wide.nodes.first().map_or(Aabb::EMPTY, |n| n.bounds())
    }

    /// Number of 8-wide nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.wide.nodes.len()
    }

    /// Number of primitives (triangles or spheres).
    #[must_use]
    pub fn prim_count(&self) -> usize {
        self.count
    }

    /// Depth of the 8-wide tree (0 when empty, 1 for a root only).
    #[must_use]
    pub fn depth(&self) -> usize {
        self.wide.levels.len().saturating_sub(1)
    }

    /// The caller's primitive index for each BVH storage slot (the build's order map). For
    /// triangles slot `4 * packet + lane` of the 4-triangle leaf packets, `u32::MAX` for
    /// padding lanes; for spheres one slot per sphere.
    #[must_use]
    pub fn primitive_order(&self) -> &[u32] {
        &self.prim_ids
    }

    /// Bytes the BLAS holds on the heap: nodes, level table, primitive packets or spheres, the
    /// copy of the index buffer, the order map and its inverse, the refit's packet and node boxes, and
    /// the binary tree kept for rotations once [`Blas::refit_rotate`] or [`Blas::refit_partial`]
    /// has run, with the latter's per-node state, and under [`crate::VertexPrecision::Grid16`]
    /// the 16-bit packets and grid coordinates (capacity not counted).
    #[must_use]
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of_val;
        let prims = match &self.prims {
            Prims::Triangles { packets, slot_indices, quant, .. } => {
                size_of_val(&packets[..]) + size_of_val(&slot_indices[..]) + quant.as_ref().map_or(0, |q| q.bytes())
            }
            Prims::Spheres(s) => size_of_val(&s[..]),
        };
        let bin = self.bin.as_deref().map_or(0, size_of_val) + self.partial.as_ref().map_or(0, |p| p.bytes());
        size_of_val(&self.wide.nodes[..])
            + size_of_val(&self.wide.levels[..])
            + self.wide.built.as_ref().map_or(0, crate::nodes::BuiltAreas::bytes)
            + prims
            + size_of_val(&self.prim_ids[..])
            + size_of_val(&self.packet_boxes[..])
            + size_of_val(&self.wide.node_bounds[..])
            + bin
    }

    /// True for a sphere BLAS.
    #[must_use]
    pub fn is_spheres(&self) -> bool {
        matches!(self.prims, Prims::Spheres(_))
    }

    /// The configuration of the last build.
    #[must_use]
    pub fn config(&self) -> &BuildConfig {
        &self.config
    }

    /// Sets the size from which this BLAS's refits and rebuilds run on rayon
    /// ([`BuildConfig::parallel_threshold`]; 0 = never) without rebuilding it: a tree built
    /// on one thread (a background rebuild) then refits in parallel like the one it replaces.
    pub fn set_parallel_threshold(&mut self, primitives: usize) {
        self.config.parallel_threshold = primitives;
    }
}

fn sphere_box(s: Vec4) -> Aabb {
    let c = s.truncate();
    Aabb::new(c - Vec3::splat(s.w), c + Vec3::splat(s.w))
}

fn check_spheres(spheres: &[(Vec3, f32)]) -> Result<Vec<Vec4>, BvhError> {
    check_count(spheres.len())?;
    spheres
        .iter()
        .enumerate()
        .map(|(index, &(c, r))| {
            if !c.is_finite() || !r.is_finite() {
                Err(BvhError::NonFinite { index })
            } else if r < 0.0 {
                Err(BvhError::NegativeRadius { index })
            } else {
                Ok(c.extend(r))
            }
        })
        .collect()
}

fn prim_refs(boxes: Vec<Aabb>) -> Vec<PrimRef> {
    boxes.iter().enumerate().map(|(i, b)| PrimRef::new(*b, i as u32)).collect()
}

/// Builds the binary tree over `boxes` (one primitive per leaf slot) and collapses it;
/// returns the tree and the order map.
pub(crate) fn build_tree(boxes: Vec<Aabb>, config: &BuildConfig) -> (Wide, Vec<u32>) {
    let mut refs = prim_refs(boxes);
    let bin = build_binary(&mut refs, config, 1);
    (collapse(&bin), refs.iter().map(|r| r.id).collect())
}

/// Packs each binary leaf's triangles into packets of four (in leaf order) and points the
/// leaf at its packet range instead of its reference range.
pub(crate) fn packetize(bin: &mut [Node2], refs: &[PrimRef], tri: impl Fn(u32) -> [Vec3; 3]) -> Vec<Tri4> {
    let mut leaves: Vec<usize> = (0..bin.len()).filter(|&i| bin[i].is_leaf()).collect();
    leaves.sort_unstable_by_key(|&i| bin[i].first);
    let mut packets = Vec::with_capacity(refs.len() / 2 + 1);
    for i in leaves {
        let (first, count) = (bin[i].first as usize, bin[i].count as usize);
        let start = packets.len();
        for chunk in refs[first..first + count].chunks(4) {
            let mut p = Tri4::empty();
            for (lane, r) in chunk.iter().enumerate() {
                p.set(lane, tri(r.id), r.id);
            }
            packets.push(p);
        }
        bin[i].first = start as u32;
        bin[i].count = (packets.len() - start) as u32;
    }
    packets
}
