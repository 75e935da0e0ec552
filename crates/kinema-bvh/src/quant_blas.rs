//! A triangle BLAS's 16-bit copy ([`crate::VertexPrecision::Grid16`]): made at build, moved
//! with the `f32` packets at every refit (one fused pass), rewritten after a partial rebuild,
//! checked by [`Blas::validate`].

use crate::blas::{Blas, Prims};
use crate::quant::{GridLanes, QuantTris, Snapped, Tri4Q, VertexGrid};
use crate::tri4::{Tri4, NO_PRIM};
use crate::{Aabb, ValidateError};
use glam::{Vec3, Vec3A};
use rayon::prelude::*;

/// Packets per parallel work item of a refit.
const CHUNK: usize = 256;

/// Lane `l`'s grid vertices (`idx[l]` into `vertex_q`), or `None` for a padding lane.
#[inline(always)]
fn lane_coords(id: u32, idx: Option<&[u32; 3]>, vertex_q: &[[u16; 3]]) -> Option<[[u16; 3]; 3]> {
    let ix = idx.filter(|_| id != NO_PRIM)?;
    Some(ix.map(|i| vertex_q.get(i as usize).copied().unwrap_or([0; 3])))
}

/// One packet's grid coordinates from its vertices' (padding lanes 0).
fn quantize_packet(p: &Tri4, idx: &[[u32; 3]], vertex_q: &[[u16; 3]]) -> Tri4Q {
    let mut out = Tri4Q { ids: p.ids, ..Tri4Q::EMPTY };
    for lane in 0..4 {
        if let Some(t) = lane_coords(p.ids[lane], idx.get(lane), vertex_q) {
            out.set(lane, t, p.ids[lane]);
        }
    }
    out
}

/// Moves one packet (both copies) to its lanes' grid vertices and returns its box: the
/// `f32` packet gets the snapped positions (zeros in padding lanes), as [`Tri4::move_to`]
/// gives exact ones.
#[inline(always)]
fn move_packet(p: &mut Tri4, qp: &mut Tri4Q, idx: &[[u32; 3]], vertex_q: &[[u16; 3]], g: &VertexGrid) -> Aabb {
    let (mut lo, mut hi) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
    *qp = Tri4Q { ids: p.ids, ..Tri4Q::EMPTY };
    for lane in 0..4 {
        let id = p.ids[lane];
        match lane_coords(id, idx.get(lane), vertex_q) {
            Some(q) => {
                let t = q.map(|v| g.point(v));
                for v in t {
                    (lo, hi) = (lo.min(v.into()), hi.max(v.into()));
                }
                p.set(lane, t, id);
                qp.set(lane, q, id);
            }
            None => p.set(lane, [Vec3::ZERO; 3], id),
        }
    }
    if lo.x > hi.x {
        return Aabb::EMPTY;
    }
    Aabb::new(lo.into(), hi.into())
}

impl QuantTris {
    fn new(grid: VertexGrid, vertex_q: Vec<[u16; 3]>) -> Self {
        QuantTris { grid, vertex_q, packets: Vec::new() }
    }
}

impl Blas {
    /// Installs (or, for `None`, drops) the reduced-precision copy of a new build and fills
    /// its packets.
    pub(crate) fn set_quant(&mut self, snapped: Option<Snapped>) {
        let Prims::Triangles { quant, .. } = &mut self.prims else { return };
        *quant = snapped.map(|s| Box::new(QuantTris::new(s.grid, s.vertex_q)));
        self.requantize();
    }

    /// Rewrites the traversal's reduced-precision packets from the `f32` packets' slots and
    /// the vertices' grid coordinates (after a build, and after a partial rebuild moved
    /// packets; a no-op for exact storage). Parallel for large meshes.
    pub(crate) fn requantize(&mut self) {
        let par = self.config.parallel_threshold > 0 && self.count >= self.config.parallel_threshold;
        let Prims::Triangles { packets, slot_indices, quant: Some(quant), .. } = &mut self.prims else { return };
        let QuantTris { vertex_q, packets: out, .. } = &mut **quant;
        out.resize(packets.len(), Tri4Q::EMPTY);
        let vertex_q = &vertex_q[..];
        if par {
            out.par_iter_mut()
                .zip(packets.par_iter())
                .zip(slot_indices.par_chunks(4))
                .for_each(|((o, p), idx)| *o = quantize_packet(p, idx, vertex_q));
        } else {
            for ((o, p), idx) in out.iter_mut().zip(packets.iter()).zip(slot_indices.chunks(4)) {
                *o = quantize_packet(p, idx, vertex_q);
            }
        }
    }

    /// [`Blas::move_vertices`] under `Grid16`, after its checks: snaps `positions` (finite, one
    /// per vertex) to a grid over them and moves both copies of every packet in one pass,
    /// recording the boxes. Returns false when the box is too wide for a grid (the copy is
    /// then dropped and nothing moved: the caller moves the exact positions).
    pub(crate) fn move_to_grid(&mut self, positions: &[Vec3], par: bool) -> bool {
        let Some(grid) = VertexGrid::over(positions) else {
            if let Prims::Triangles { quant, .. } = &mut self.prims {
                *quant = None;
            }
            return false;
        };
        let Prims::Triangles { packets, slot_indices, quant, .. } = &mut self.prims else { return false };
        let q = quant.get_or_insert_with(|| Box::new(QuantTris::new(grid, Vec::new())));
        q.grid = grid;
        q.vertex_q.resize(positions.len(), [0; 3]);
        q.packets.resize(packets.len(), Tri4Q::EMPTY);
        let boxes = &mut self.packet_boxes;
        boxes.resize(packets.len(), Aabb::EMPTY);
        let QuantTris { vertex_q, packets: qpackets, .. } = &mut **q;
        if par {
            vertex_q.par_iter_mut().zip(positions.par_iter()).for_each(|(o, &p)| *o = grid.coords(p));
            let vq = &vertex_q[..];
            packets
                .par_chunks_mut(CHUNK)
                .zip(qpackets.par_chunks_mut(CHUNK))
                .zip(slot_indices.par_chunks(4 * CHUNK))
                .zip(boxes.par_chunks_mut(CHUNK))
                .for_each(|(((packets, qpackets), slot_indices), boxes)| {
                    move_packets(Run { packets, qpackets, slot_indices, boxes }, vq, &grid);
                });
        } else {
            for (o, &p) in vertex_q.iter_mut().zip(positions) {
                *o = grid.coords(p);
            }
            move_packets(Run { packets, qpackets, slot_indices, boxes }, vertex_q, &grid);
        }
        true
    }

    /// The grid the vertices are snapped to (origin and step, object units); `None` for exact
    /// storage (asked for, or the fallback for a box too wide).
    #[must_use]
    pub fn vertex_grid(&self) -> Option<(Vec3, Vec3)> {
        match &self.prims {
            Prims::Triangles { quant: Some(q), .. } => Some((q.grid.origin, q.grid.step)),
            _ => None,
        }
    }

    /// Checks that each reduced-precision packet stands for its `f32` packet exactly.
    pub(crate) fn validate_quant(&self) -> Result<(), ValidateError> {
        let Prims::Triangles { packets, quant: Some(q), .. } = &self.prims else { return Ok(()) };
        if q.packets.len() != packets.len() {
            return Err(ValidateError::QuantMismatch { packet: q.packets.len().min(packets.len()) });
        }
        let lanes = GridLanes::from(&q.grid);
        match packets.iter().zip(&q.packets).position(|(p, qp)| !qp.stands_for(p, &lanes)) {
            Some(packet) => Err(ValidateError::QuantMismatch { packet }),
            None => Ok(()),
        }
    }
}

/// A run of packets being moved: both copies, their slots' index triples, their boxes.
struct Run<'a> {
    packets: &'a mut [Tri4],
    qpackets: &'a mut [Tri4Q],
    slot_indices: &'a [[u32; 3]],
    boxes: &'a mut [Aabb],
}

/// [`move_packet`] over `run`, from the grid coordinates `vertex_q` on `g`, on the thread's
/// kernel path (AVX2 code where it runs; the same operations, so the same bits, either way).
fn move_packets(run: Run, vertex_q: &[[u16; 3]], g: &VertexGrid) {
    match crate::KernelIsa::current() {
        // SAFETY: `current` only returns paths the CPU supports.
        #[cfg(target_arch = "x86_64")]
        crate::KernelIsa::Avx2 | crate::KernelIsa::Avx512 => unsafe { move_packets_avx2(run, vertex_q, g) },
        _ => move_packets_body(run, vertex_q, g),
    }
}

/// [`move_packets_body`] compiled for AVX2.
///
/// # Safety
/// The CPU must support AVX2, FMA, BMI1/2 and LZCNT.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt")]
unsafe fn move_packets_avx2(run: Run, vertex_q: &[[u16; 3]], g: &VertexGrid) {
    move_packets_body(run, vertex_q, g);
}

#[inline(always)]
fn move_packets_body(run: Run, vertex_q: &[[u16; 3]], g: &VertexGrid) {
    let Run { packets, qpackets, slot_indices, boxes } = run;
    let work = packets.iter_mut().zip(qpackets.iter_mut()).zip(slot_indices.chunks(4)).zip(boxes.iter_mut());
    for (((p, qp), idx), b) in work {
        *b = move_packet(p, qp, idx, vertex_q, g);
    }
}
