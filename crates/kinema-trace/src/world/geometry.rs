//! One mesh's triangles as the renderer shades them: every primitive concatenated into one
//! vertex and index list, with a material per triangle.

use glam::{Vec2, Vec3, Vec4};
use kinema_anim::DeformedMesh;
use kinema_scene::Mesh;
use std::sync::Arc;

/// Marks a triangle that uses the default material.
pub(crate) const DEFAULT_MATERIAL: u32 = u32::MAX;

/// Concatenated primitives of one mesh (object space, or world space for skinned meshes).
#[derive(Clone, Debug, Default)]
pub(crate) struct MeshGeom {
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, or empty when some primitive has none (shading then falls back to
    /// the geometric normal).
    pub normals: Vec<Vec3>,
    /// Texture coordinates (zero where a primitive has none).
    pub uvs: Vec<Vec2>,
    /// TEXCOORD_1 when some primitive has it (others repeat their set 0); empty otherwise.
    pub uvs1: Vec<Vec2>,
    /// COLOR_0 when some primitive has it (others white); empty otherwise.
    pub colors: Vec<Vec4>,
    /// The file's TANGENTs (object space, `w` the handedness) when every primitive has them;
    /// empty otherwise, and for posed meshes (their tangents would need deforming too).
    pub tangents: Vec<Vec4>,
    /// Triangles, indices into the concatenated vertices; the BLAS's primitive order. Shared
    /// (never changed after the world is made) so a background rebuild takes them uncopied.
    pub indices: Arc<[[u32; 3]]>,
    /// Material index per triangle, or [`DEFAULT_MATERIAL`].
    pub tri_material: Vec<u32>,
    /// First vertex of each primitive in the concatenated list.
    pub prim_vertex_start: Vec<usize>,
    /// True once `positions` no longer follows the pose: a deforming mesh of one primitive
    /// fits its BLAS straight from the deformed buffer ([`MeshGeom::set_deformed`]), and its
    /// posed triangles are read back from that BLAS (`kinema_bvh::Blas::triangle`).
    pub posed_in_blas: bool,
}

impl MeshGeom {
    /// Concatenates `mesh`'s primitives; material indices past `material_count` fall back to
    /// the default material.
    pub fn from_mesh(mesh: &Mesh, material_count: usize) -> Self {
        let mut g = MeshGeom::default();
        let mut indices: Vec<[u32; 3]> = Vec::new();
        let all_normals = mesh.primitives.iter().all(|p| p.normals.len() == p.positions.len());
        let all_tangents = mesh.primitives.iter().all(|p| p.tangents.len() == p.positions.len());
        let any_uvs1 = mesh.primitives.iter().any(|p| !p.uvs1.is_empty());
        let any_colors = mesh.primitives.iter().any(|p| !p.colors.is_empty());
        for p in &mesh.primitives {
            let base = g.positions.len();
            g.prim_vertex_start.push(base);
            g.positions.extend_from_slice(&p.positions);
            if all_normals {
                g.normals.extend_from_slice(&p.normals);
            }
            if all_tangents {
                g.tangents.extend_from_slice(&p.tangents);
            }
            if p.uvs.len() == p.positions.len() {
                g.uvs.extend_from_slice(&p.uvs);
            } else {
                g.uvs.resize(g.positions.len(), Vec2::ZERO);
            }
            if any_uvs1 {
                let own = p.uvs1.len() == p.positions.len();
                g.uvs1.extend_from_slice(if own { &p.uvs1 } else { &g.uvs[base..] });
            }
            if any_colors {
                if p.colors.len() == p.positions.len() {
                    g.colors.extend_from_slice(&p.colors);
                } else {
                    g.colors.resize(g.positions.len(), Vec4::ONE);
                }
            }
            let material = p.material.filter(|&m| m < material_count).map_or(DEFAULT_MATERIAL, |m| m as u32);
            let base = base as u32;
            // Saturating: an index past the end stays out of range, and the BVH build rejects it.
            indices.extend(p.indices.iter().map(|t| t.map(|i| i.saturating_add(base))));
            g.tri_material.resize(indices.len(), material);
        }
        g.indices = indices.into();
        g
    }

    /// Takes a deformed pose in: copies its normals (where this mesh has them) and, for a mesh
    /// of several primitives, its positions (concatenated). One primitive's positions are not
    /// copied: the BLAS is fitted straight from the deformed buffer
    /// ([`MeshGeom::posed_positions`]) and [`MeshGeom::posed_in_blas`] is set. Returns false
    /// (and changes nothing) when the deformed mesh's primitive or vertex counts differ from
    /// this mesh's.
    pub fn set_deformed(&mut self, dm: &DeformedMesh) -> bool {
        if dm.primitives.len() != self.prim_vertex_start.len() {
            return false;
        }
        let with_normals = self.normals.len() == self.positions.len();
        let fits = dm.primitives.iter().enumerate().all(|(i, p)| {
            let start = self.prim_vertex_start[i];
            let end = self.prim_vertex_start.get(i + 1).copied().unwrap_or(self.positions.len());
            let normals_fit = p.normals.len() == p.positions.len() || (!with_normals && p.normals.is_empty());
            p.positions.len() == end - start && normals_fit
        });
        if !fits {
            return false;
        }
        let single = dm.primitives.len() == 1;
        for (i, p) in dm.primitives.iter().enumerate() {
            let start = self.prim_vertex_start[i];
            if !single {
                self.positions[start..start + p.positions.len()].copy_from_slice(&p.positions);
            }
            if with_normals {
                self.normals[start..start + p.normals.len()].copy_from_slice(&p.normals);
            }
        }
        self.posed_in_blas = single;
        true
    }

    /// The posed positions after [`MeshGeom::set_deformed`] took `dm` in: `dm`'s own buffer
    /// for one primitive, else the concatenation in `positions`.
    pub fn posed_positions<'a>(&'a self, dm: &'a DeformedMesh) -> &'a [Vec3] {
        match dm.primitives.first() {
            Some(p) if self.posed_in_blas && dm.primitives.len() == 1 => &p.positions,
            _ => &self.positions,
        }
    }

    /// Texture coordinates of sets 0 and 1 and the vertex colour at barycentrics `b` of
    /// triangle `prim` (set 1 is set 0 and the colour white where the mesh has none).
    #[inline]
    pub fn attributes(&self, prim: usize, b: Vec2) -> ([Vec2; 2], Vec4) {
        let Some(idx) = self.indices.get(prim).map(|t| t.map(|i| i as usize)) else {
            return ([Vec2::ZERO; 2], Vec4::ONE);
        };
        let w = 1.0 - b.x - b.y;
        let lerp2 = |a: &[Vec2]| a[idx[0]] * w + a[idx[1]] * b.x + a[idx[2]] * b.y;
        let uv = lerp2(&self.uvs);
        let uv1 = if self.uvs1.is_empty() { uv } else { lerp2(&self.uvs1) };
        let c = &self.colors;
        let color = if c.is_empty() { Vec4::ONE } else { c[idx[0]] * w + c[idx[1]] * b.x + c[idx[2]] * b.y };
        ([uv, uv1], color)
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// The three vertices of triangle `prim` as this geometry holds them (the bind pose once
    /// [`MeshGeom::posed_in_blas`]: ask the BLAS then), `None` out of range.
    #[inline]
    pub fn triangle(&self, prim: usize) -> Option<[Vec3; 3]> {
        let idx = self.indices.get(prim)?;
        let p = |i: u32| self.positions.get(i as usize).copied();
        Some([p(idx[0])?, p(idx[1])?, p(idx[2])?])
    }
}
