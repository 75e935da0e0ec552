//! What a world holds per instance: which BLASes several TLAS instances share, which are one
//! instance's own, and the memory a deforming BLAS costs with its buffers.

use super::{BlasKind, MeshGeom, World};
use std::mem::size_of_val;

/// How a [`World`]'s BLASes are used, and what the deforming ones cost in memory.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BlasSharing {
    /// TLAS instances.
    pub instances: usize,
    /// BLASes.
    pub blases: usize,
    /// BLASes placed by two or more instances (static and rigid meshes, and in a crowd the
    /// deformation a phase group shares).
    pub shared: usize,
    /// BLASes placed by exactly one instance.
    pub own: usize,
    /// BLASes that follow deformed vertices each frame.
    pub deforming: usize,
    /// TLAS instances whose BLAS deforms.
    pub deforming_instances: usize,
    /// Triangles over the deforming BLASes.
    pub deforming_triangles: usize,
    /// Heap bytes of the deforming BLASes (`kinema_bvh::Blas::memory_bytes`), with the
    /// clip-aware trees `auto` keeps beside them (`prepare_policy`; none while a BLAS uses its
    /// own).
    pub deforming_blas_bytes: usize,
    /// Heap bytes of the deforming BLASes' shading buffers (positions, normals, texture
    /// coordinates, colours, indices, materials).
    pub deforming_buffer_bytes: usize,
}

impl BlasSharing {
    /// Bytes per triangle of a deforming BLAS with its buffers (0 without any).
    #[must_use]
    pub fn bytes_per_deforming_triangle(&self) -> f64 {
        let bytes = (self.deforming_blas_bytes + self.deforming_buffer_bytes) as f64;
        if self.deforming_triangles == 0 {
            0.0
        } else {
            bytes / self.deforming_triangles as f64
        }
    }

    /// Bytes of one deforming BLAS with its buffers, on average (0 without any).
    #[must_use]
    pub fn bytes_per_deforming_blas(&self) -> f64 {
        let bytes = (self.deforming_blas_bytes + self.deforming_buffer_bytes) as f64;
        if self.deforming == 0 {
            0.0
        } else {
            bytes / self.deforming as f64
        }
    }
}

/// Heap bytes of one geometry's buffers (lengths, not capacities).
fn geom_bytes(g: &MeshGeom) -> usize {
    size_of_val(&g.positions[..])
        + size_of_val(&g.normals[..])
        + size_of_val(&g.uvs[..])
        + size_of_val(&g.uvs1[..])
        + size_of_val(&g.colors[..])
        + size_of_val(&g.tangents[..])
        + size_of_val(&g.indices[..])
        + size_of_val(&g.tri_material[..])
        + size_of_val(&g.prim_vertex_start[..])
}

impl World {
    /// Which BLASes are shared and which are one instance's own, and what the deforming ones
    /// hold in memory.
    #[must_use]
    pub fn blas_sharing(&self) -> BlasSharing {
        let mut users = vec![0usize; self.blases.len()];
        for inst in &self.instances {
            if let Some(u) = users.get_mut(inst.blas as usize) {
                *u += 1;
            }
        }
        let mut s = BlasSharing { instances: self.instances.len(), blases: self.blases.len(), ..Default::default() };
        for (b, (&n, meta)) in users.iter().zip(&self.meta).enumerate() {
            s.shared += usize::from(n >= 2);
            s.own += usize::from(n == 1);
            if matches!(meta.kind, BlasKind::Mesh { deform: Some(_), animated: true, .. }) {
                s.deforming += 1;
                s.deforming_instances += n;
                s.deforming_triangles += self.blases[b].prim_count();
                s.deforming_blas_bytes += self.blases[b].memory_bytes();
                let stored = meta.auto.clip.as_ref().and_then(|c| c.blas.as_ref());
                s.deforming_blas_bytes += stored.map_or(0, |b| b.memory_bytes());
                s.deforming_buffer_bytes += self.geoms.get(b).map_or(0, geom_bytes);
            }
        }
        s
    }
}
