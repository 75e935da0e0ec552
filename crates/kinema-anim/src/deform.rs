//! Per-frame deformation: morph targets, then linear blend skinning, of
//! positions and normals, into caller-owned buffers.
//!
//! **Spaces.** Positions and normals of a *skinned* instance
//! ([`crate::Space::World`]) are in world space: the skin's joint matrices
//! place them and the mesh node's own transform is ignored, as glTF
//! requires; draw them with an identity instance transform. Those of a
//! *morphed-only* instance ([`crate::Space::Object`]) are in the mesh's
//! object space; their instance transform is `pose.world[node]`.
//!
//! **Normals** are transformed by the cofactor matrix of the blended 3x3
//! part, which is the inverse transpose times the determinant; the sign
//! of the determinant is applied and the result renormalised, so this
//! equals the inverse-transpose rule without a division. A degenerate
//! blend (zero determinant or zero-length result) keeps the morphed,
//! unskinned normal.

use crate::motion::{InstanceMotion, MotionPlan, Space};
use crate::pose::Pose;
use glam::{Mat4, Vec3, Vec3A, Vec4};
use kinema_scene::{Primitive, Scene};
use rayon::prelude::*;

/// Vertices per work item; primitives with at least [`PARALLEL_MIN`] vertices
/// are split into chunks of this size across rayon's pool.
const CHUNK: usize = 4096;
/// Primitives with at least this many vertices are deformed in parallel.
pub const PARALLEL_MIN: usize = 16_384;

/// Posed positions and normals of one primitive (vertex order kept).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DeformedPrimitive {
    /// Posed positions, metres (world or object space as [`DeformedMesh::space`] says).
    pub positions: Vec<Vec3>,
    /// Unit normals; empty when the primitive has no NORMAL (it is shaded flat, from the
    /// posed triangles), and then none are computed.
    pub normals: Vec<Vec3>,
}

/// Posed geometry of one mesh instance, primitive by primitive.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DeformedMesh {
    /// One per primitive of the mesh, in the mesh's order.
    pub primitives: Vec<DeformedPrimitive>,
    /// World space for skinned meshes, object space otherwise.
    pub space: Space,
}

/// Deformation output for every instance of a [`MotionPlan`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Deformed {
    /// Indexed like `plan.instances`; `Some` for instances that deform
    /// (rewritten by every [`deform`]) or are posed once (written by the
    /// first [`deform`] only), `None` where the stored mesh is the geometry.
    pub meshes: Vec<Option<DeformedMesh>>,
    /// Per instance: posed at least once.
    posed: Vec<bool>,
}

impl Deformed {
    /// Buffers for every instance that needs posed geometry, initialised to
    /// the stored (bind) positions and normals. This is the only allocation.
    ///
    /// Never panics: with a plan made for another scene, an instance whose mesh index is past
    /// `scene.meshes` gets empty buffers (no primitives), which [`deform`] leaves alone.
    #[must_use]
    pub fn new(scene: &Scene, plan: &MotionPlan) -> Self {
        let meshes = plan
            .instances
            .iter()
            .map(|inst| {
                (inst.has_posed_geometry()).then(|| DeformedMesh {
                    primitives: scene
                        .meshes
                        .get(inst.mesh)
                        .map_or_else(Vec::new, |m| m.primitives.iter().map(buffers_for).collect()),
                    space: inst.space(),
                })
            })
            .collect();
        Deformed { meshes, posed: vec![false; plan.instances.len()] }
    }

    /// Vertices held over all instances.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.meshes.iter().flatten().flat_map(|m| &m.primitives).map(|p| p.positions.len()).sum()
    }
}

fn buffers_for(p: &Primitive) -> DeformedPrimitive {
    let n = p.positions.len();
    let normals = if p.normals.len() == n { p.normals.clone() } else { Vec::new() };
    DeformedPrimitive { positions: p.positions.clone(), normals }
}

/// Morphs then skins every deforming instance of `plan` (and, on the first
/// call, every posed-once instance) from `pose` into `out`. Allocates
/// nothing. With two or more instances to pose and at least
/// [`PARALLEL_MIN`] vertices among them, instances run in parallel; a
/// primitive of at least [`PARALLEL_MIN`] vertices is itself split into
/// chunks. Both use rayon's current pool.
///
/// `out` must come from [`Deformed::new`] for the same scene and plan;
/// instances whose buffers do not match the mesh, or whose mesh is not in `scene`, are
/// skipped. Never panics.
pub fn deform(scene: &Scene, pose: &Pose, plan: &MotionPlan, out: &mut Deformed) {
    let mut busy = 0;
    let mut vertices = 0;
    for ((dm, posed), inst) in out.meshes.iter().zip(&out.posed).zip(&plan.instances) {
        if let Some(dm) = dm {
            if inst.motion.is_deforming() || !posed {
                busy += 1;
                vertices += dm.primitives.iter().map(|p| p.positions.len()).sum::<usize>();
            }
        }
    }
    let work = out.meshes.iter_mut().zip(out.posed.iter_mut()).zip(&plan.instances);
    if busy >= 2 && vertices >= PARALLEL_MIN {
        let work = out.meshes.par_iter_mut().zip(out.posed.par_iter_mut()).zip(plan.instances.par_iter());
        work.for_each(|((dm, posed), inst)| deform_instance(scene, pose, inst, dm.as_mut(), posed));
    } else {
        work.for_each(|((dm, posed), inst)| deform_instance(scene, pose, inst, dm.as_mut(), posed));
    }
}

/// Poses one instance's buffers, if it has any and needs it this frame.
fn deform_instance(scene: &Scene, pose: &Pose, inst: &InstanceMotion, dm: Option<&mut DeformedMesh>, posed: &mut bool) {
    let (Some(dm), Some(mesh)) = (dm, scene.meshes.get(inst.mesh)) else { return };
    if !inst.motion.is_deforming() && *posed {
        return;
    }
    let weights = pose.morph_weights.get(inst.node).map_or(&[][..], Vec::as_slice);
    let joints = if inst.skinned { inst.skin.and_then(|s| pose.joint_matrices.get(s)) } else { None };
    for (prim, dp) in mesh.primitives.iter().zip(&mut dm.primitives) {
        deform_primitive(prim, weights, joints.map(Vec::as_slice), dp);
    }
    *posed = true;
}

/// Inputs of one primitive's deformation.
struct Job<'a> {
    prim: &'a Primitive,
    weights: &'a [f32],
    /// Joint matrices when the primitive is skinned.
    joints: Option<&'a [Mat4]>,
}

/// Deforms one primitive into `out`: `positions + sum(weights[k] *
/// target k)` (likewise normals), then, when `joints` is given and the
/// primitive has JOINTS_0/WEIGHTS_0 (and any further influence sets), linear blend skinning
/// by those joint matrices (world_from_bind, so the result is in world space; a vertex whose
/// weights are all 0 keeps its unskinned position and normal). Weights
/// beyond `weights.len()` count as 0; with no joints the result stays in
/// object space. Vertex order is kept. With `out.normals` empty only positions are posed
/// (for a primitive without NORMAL, or a caller that needs none). Never panics: when `out`
/// is not sized like the primitive it is left untouched. Runs in parallel chunks
/// for at least [`PARALLEL_MIN`] vertices; allocates nothing.
pub fn deform_primitive(prim: &Primitive, weights: &[f32], joints: Option<&[Mat4]>, out: &mut DeformedPrimitive) {
    let n = prim.positions.len();
    if out.positions.len() != n || !(out.normals.len() == n || out.normals.is_empty()) {
        return;
    }
    let skinned = !prim.joints.is_empty() && prim.influence_sets().all(|(j, w)| j.len() == n && w.len() == n);
    let job = Job { prim, weights, joints: joints.filter(|_| skinned) };
    let (pos, nrm) = (&mut out.positions[..], &mut out.normals[..]);
    // Without normals every chunk gets an empty normal slice.
    if n >= PARALLEL_MIN {
        if nrm.is_empty() {
            pos.par_chunks_mut(CHUNK).enumerate().for_each(|(c, p)| job.run(c * CHUNK, p, &mut []));
        } else {
            pos.par_chunks_mut(CHUNK)
                .zip(nrm.par_chunks_mut(CHUNK))
                .enumerate()
                .for_each(|(c, (p, nm))| job.run(c * CHUNK, p, nm));
        }
    } else if nrm.is_empty() {
        for (c, p) in pos.chunks_mut(CHUNK).enumerate() {
            job.run(c * CHUNK, p, &mut []);
        }
    } else {
        for (c, (p, nm)) in pos.chunks_mut(CHUNK).zip(nrm.chunks_mut(CHUNK)).enumerate() {
            job.run(c * CHUNK, p, nm);
        }
    }
}

impl Job<'_> {
    fn morphing(&self) -> bool {
        self.prim.targets.iter().zip(self.weights).any(|(_, &w)| w != 0.0)
    }

    /// Deforms vertices `start..start + pos.len()`.
    fn run(&self, start: usize, pos: &mut [Vec3], nrm: &mut [Vec3]) {
        let r = start..start + pos.len();
        let prim = self.prim;
        let src_n = prim.normals.get(r.clone());
        let four = prim.extra_influences.is_empty();
        let normals = !nrm.is_empty();
        match (self.joints, self.morphing(), src_n) {
            // The hot paths: at most four influences, skinned straight from the stored attributes.
            (Some(m), false, Some(sn)) if four && normals => {
                skin(m, (&prim.positions[r.clone()], sn), (&prim.joints[r.clone()], &prim.weights[r]), pos, nrm)
            }
            (Some(m), false, _) if four && !normals => {
                skin_points(m, &prim.positions[r.clone()], (&prim.joints[r.clone()], &prim.weights[r]), pos)
            }
            (Some(m), morph, _) if four => {
                self.base(start, pos, nrm, morph);
                skin_in_place(m, &prim.joints[r.clone()], &prim.weights[r], pos, nrm);
            }
            (Some(m), morph, _) => {
                self.base(start, pos, nrm, morph);
                skin_sets_in_place(m, prim, start, pos, nrm);
            }
            (None, morph, _) => {
                self.base(start, pos, nrm, morph);
                if morph {
                    nrm.iter_mut().for_each(|n| *n = n.try_normalize().unwrap_or(*n));
                }
            }
        }
    }

    /// The stored positions and normals (+Y where the primitive has none),
    /// plus weighted target displacements when `morph`.
    fn base(&self, start: usize, pos: &mut [Vec3], nrm: &mut [Vec3], morph: bool) {
        let end = start + pos.len();
        pos.copy_from_slice(&self.prim.positions[start..end]);
        if !nrm.is_empty() {
            match self.prim.normals.get(start..end) {
                Some(src) => nrm.copy_from_slice(src),
                None => nrm.fill(Vec3::Y),
            }
        }
        if !morph {
            return;
        }
        for (t, &w) in self.prim.targets.iter().zip(self.weights) {
            if w == 0.0 {
                continue;
            }
            if let Some(d) = t.positions.get(start..end) {
                pos.iter_mut().zip(d).for_each(|(p, &d)| *p += d * w);
            }
            if let Some(d) = t.normals.get(start..end) {
                nrm.iter_mut().zip(d).for_each(|(n, &d)| *n += d * w);
            }
        }
    }
}

/// The weighted sum of four joint matrices (3x4 part), as columns.
#[inline(always)]
fn blend(mats: &[Mat4], j: [u16; 4], w: [f32; 4]) -> [Vec4; 4] {
    let mut cols = [Vec4::ZERO; 4];
    blend_into(&mut cols, mats, j, w);
    cols
}

/// Adds four weighted joint matrices to `cols`, in order (so sets blended one after another
/// sum in the same order as one set holding them all).
#[inline(always)]
fn blend_into(cols: &mut [Vec4; 4], mats: &[Mat4], j: [u16; 4], w: [f32; 4]) {
    for k in 0..4 {
        let wk = w[k];
        // A zero weight adds nothing (for finite matrices; skipping it is what a file means).
        if wk == 0.0 {
            continue;
        }
        // Import refuses out-of-range joints; here they contribute nothing.
        let Some(m) = mats.get(j[k] as usize) else { continue };
        cols[0] += m.x_axis * wk;
        cols[1] += m.y_axis * wk;
        cols[2] += m.z_axis * wk;
        cols[3] += m.w_axis * wk;
    }
}

/// One vertex through the blended matrix: the point, and the normal by the
/// sign-corrected cofactor (inverse-transpose) rule, renormalised.
#[inline(always)]
fn skin_vertex(cols: &[Vec4; 4], p: Vec3, n: Vec3) -> (Vec3, Vec3) {
    let (pos, nn) = skin_unnormalised(cols, p, n);
    let len2 = nn.length_squared();
    (pos, finish_normal(nn, len2, len2.sqrt().recip(), n))
}

/// The point through the blended matrix.
#[inline(always)]
fn skin_point(cols: &[Vec4; 4], p: Vec3) -> Vec3 {
    let (x, y, z) = (Vec3A::from_vec4(cols[0]), Vec3A::from_vec4(cols[1]), Vec3A::from_vec4(cols[2]));
    Vec3::from(x * p.x + y * p.y + z * p.z + Vec3A::from_vec4(cols[3]))
}

/// The skinned point and the skinned normal before renormalisation.
#[inline(always)]
fn skin_unnormalised(cols: &[Vec4; 4], p: Vec3, n: Vec3) -> (Vec3, Vec3A) {
    let (x, y, z) = (Vec3A::from_vec4(cols[0]), Vec3A::from_vec4(cols[1]), Vec3A::from_vec4(cols[2]));
    let (yz, zx, xy) = (y.cross(z), z.cross(x), x.cross(y));
    let det = x.dot(yz);
    let nn = (yz * n.x + zx * n.y + xy * n.z) * det.signum();
    (skin_point(cols, p), nn)
}

/// `nn` scaled by `inv_len` (`1 / sqrt(len2)`), or the unskinned normal `n` when its length
/// is zero or not finite.
#[inline(always)]
fn finish_normal(nn: Vec3A, len2: f32, inv_len: f32, n: Vec3) -> Vec3 {
    if len2 > 1e-30 && len2.is_finite() {
        Vec3::from(nn * inv_len)
    } else {
        n
    }
}

/// Skins from the stored attributes into `pos`/`nrm` (an unweighted vertex is copied). Four
/// vertices at a time share one vector square root and division for their normals (the same
/// correctly rounded operations as one at a time, so the same bits), which hides their
/// latency; the last few go one by one.
fn skin(mats: &[Mat4], src: (&[Vec3], &[Vec3]), attrs: (&[[u16; 4]], &[[f32; 4]]), pos: &mut [Vec3], nrm: &mut [Vec3]) {
    let n = pos.len().min(src.0.len()).min(src.1.len()).min(attrs.0.len()).min(attrs.1.len());
    let quads = n / 4 * 4;
    for q in (0..quads).step_by(4) {
        let mut nn = [Vec3A::ZERO; 4];
        let mut len2 = [0.0f32; 4];
        for k in 0..4 {
            let v = q + k;
            let w = attrs.1[v];
            if w == [0.0; 4] {
                continue;
            }
            let cols = blend(mats, attrs.0[v], w);
            let (p, m) = skin_unnormalised(&cols, src.0[v], src.1[v]);
            pos[v] = p;
            nn[k] = m;
            len2[k] = m.length_squared();
        }
        let inv = (Vec4::ONE / Vec4::from_array(len2).sqrt()).to_array();
        for k in 0..4 {
            let v = q + k;
            if attrs.1[v] == [0.0; 4] {
                (pos[v], nrm[v]) = (src.0[v], src.1[v]);
            } else {
                nrm[v] = finish_normal(nn[k], len2[k], inv[k], src.1[v]);
            }
        }
    }
    for v in quads..n {
        let w = attrs.1[v];
        (pos[v], nrm[v]) = if w == [0.0; 4] {
            (src.0[v], src.1[v])
        } else {
            skin_vertex(&blend(mats, attrs.0[v], w), src.0[v], src.1[v])
        };
    }
}

/// Skins positions only, from `src` into `pos` (an unweighted vertex is copied).
fn skin_points(mats: &[Mat4], src: &[Vec3], attrs: (&[[u16; 4]], &[[f32; 4]]), pos: &mut [Vec3]) {
    for (((p, &s), &j), &w) in pos.iter_mut().zip(src).zip(attrs.0).zip(attrs.1) {
        *p = if w == [0.0; 4] { s } else { skin_point(&blend(mats, j, w), s) };
    }
}

/// Skins the (morphed) values already in `pos`/`nrm` in place (an unweighted vertex is kept);
/// positions only when `nrm` is empty.
fn skin_in_place(mats: &[Mat4], joints: &[[u16; 4]], weights: &[[f32; 4]], pos: &mut [Vec3], nrm: &mut [Vec3]) {
    for (i, ((p, &j), &w)) in pos.iter_mut().zip(joints).zip(weights).enumerate() {
        if w == [0.0; 4] {
            continue;
        }
        skin_one(&blend(mats, j, w), p, nrm.get_mut(i));
    }
}

/// One vertex through the blended matrix in place: the point, and the normal when given.
#[inline(always)]
fn skin_one(cols: &[Vec4; 4], p: &mut Vec3, n: Option<&mut Vec3>) {
    match n {
        Some(n) => (*p, *n) = skin_vertex(cols, *p, *n),
        None => *p = skin_point(cols, *p),
    }
}

/// [`skin_in_place`] over every influence set of `prim` (vertices `start..`): the blended
/// matrix sums the sets in order, so a set split in two blends exactly as the original.
/// Positions only when `nrm` is empty.
fn skin_sets_in_place(mats: &[Mat4], prim: &Primitive, start: usize, pos: &mut [Vec3], nrm: &mut [Vec3]) {
    for (i, p) in pos.iter_mut().enumerate() {
        let v = start + i;
        let mut cols = [Vec4::ZERO; 4];
        let mut weighted = false;
        for (j, w) in prim.influence_sets() {
            let (j, w) = (j[v], w[v]);
            if w == [0.0; 4] {
                continue;
            }
            weighted = true;
            blend_into(&mut cols, mats, j, w);
        }
        if weighted {
            skin_one(&cols, p, nrm.get_mut(i));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    /// The four-at-a-time hot path gives the bits of one vertex at a time, with unweighted,
    /// degenerate (zero matrix) and ordinary vertices mixed, and a tail of fewer than four.
    #[test]
    fn quads_skin_exactly_as_single_vertices() {
        let h = |i: u32| ((i.wrapping_mul(2_654_435_761) >> 8) as f32 / (1 << 24) as f32) - 0.5;
        let mats: Vec<Mat4> = (0..6)
            .map(|j| {
                let q = Quat::from_euler(glam::EulerRot::XYZ, h(j * 7), h(j * 7 + 1), h(j * 7 + 2)).normalize();
                let s = Vec3::new(1.0 + h(j * 7 + 3), 1.0, 1.0 - h(j * 7 + 4));
                Mat4::from_scale_rotation_translation(s, q, Vec3::splat(h(j * 7 + 5)))
            })
            .chain([Mat4::ZERO])
            .collect();
        let n = 23u32;
        let p: Vec<Vec3> = (0..n).map(|i| Vec3::new(h(i * 3), h(i * 3 + 1), h(i * 3 + 2)) * 4.0).collect();
        let nr: Vec<Vec3> = (0..n).map(|i| Vec3::new(h(i * 5), h(i * 5 + 1), 0.3).normalize()).collect();
        let j: Vec<[u16; 4]> = (0..n).map(|i| [(i % 7) as u16, ((i + 2) % 6) as u16, 3, (i % 5) as u16]).collect();
        let w: Vec<[f32; 4]> = (0..n)
            .map(|i| match i % 5 {
                0 => [0.0; 4],
                1 => [1.0, 0.0, 0.0, 0.0],
                _ => [0.4, 0.3, 0.2 + h(i) * 0.1, 0.1],
            })
            .collect();
        let (mut pos, mut nrm) = (vec![Vec3::ZERO; n as usize], vec![Vec3::ZERO; n as usize]);
        skin(&mats, (&p, &nr), (&j, &w), &mut pos, &mut nrm);
        for v in 0..n as usize {
            let want =
                if w[v] == [0.0; 4] { (p[v], nr[v]) } else { skin_vertex(&blend(&mats, j[v], w[v]), p[v], nr[v]) };
            assert_eq!(pos[v].to_array().map(f32::to_bits), want.0.to_array().map(f32::to_bits), "position {v}");
            assert_eq!(nrm[v].to_array().map(f32::to_bits), want.1.to_array().map(f32::to_bits), "normal {v}");
        }
        assert!(j.iter().zip(&w).any(|(j, w)| j[0] == 6 && w[0] == 1.0), "a vertex on the zero matrix");
    }

    /// Deforming with an empty normal buffer (a primitive without NORMAL) poses every vertex
    /// exactly where the normal-carrying paths put it: four influences straight from the
    /// attributes, morphed then skinned, two influence sets, and morph only. The normals stay
    /// empty.
    #[test]
    fn positions_only_match_the_paths_with_normals() {
        use kinema_scene::{Influences, MorphTarget, Primitive};
        let h = |i: u32| ((i.wrapping_mul(2_654_435_761) >> 8) as f32 / (1 << 24) as f32) - 0.5;
        let mats: Vec<Mat4> = (0..5)
            .map(|j| {
                let q = Quat::from_euler(glam::EulerRot::XYZ, h(j * 3), h(j * 3 + 1), h(j * 3 + 2));
                Mat4::from_scale_rotation_translation(Vec3::splat(1.0 + h(j)), q.normalize(), Vec3::splat(h(j + 9)))
            })
            .collect();
        let n = PARALLEL_MIN as u32 + 7; // parallel chunks, and a tail past the four-at-a-time quads
        let positions: Vec<Vec3> = (0..n).map(|i| Vec3::new(h(i * 3), h(i * 3 + 1), h(i * 3 + 2)) * 3.0).collect();
        let normals: Vec<Vec3> = (0..n).map(|i| Vec3::new(h(i * 7), 0.5, h(i * 7 + 1)).normalize()).collect();
        let joints: Vec<[u16; 4]> = (0..n).map(|i| [(i % 5) as u16, ((i + 1) % 5) as u16, 2, 3]).collect();
        let weights: Vec<[f32; 4]> =
            (0..n).map(|i| if i % 9 == 0 { [0.0; 4] } else { [0.5, 0.25 + h(i) * 0.1, 0.15, 0.1] }).collect();
        let target = MorphTarget {
            positions: positions.iter().map(|p| Vec3::new(p.y, p.z, p.x) * 0.1).collect(),
            normals: Vec::new(),
        };
        let four = Primitive { positions, normals, joints, weights, ..Default::default() };
        let mut split = four.clone();
        split.weights.iter_mut().for_each(|w| w[2..].fill(0.0));
        split.extra_influences = vec![Influences {
            joints: four.joints.clone(),
            weights: four.weights.iter().map(|w| [0.0, 0.0, w[2], w[3]]).collect(),
        }];
        let mut morphed = four.clone();
        morphed.targets = vec![target];
        let cases = [
            (&four, &[][..], true),
            (&morphed, &[0.7][..], true),
            (&split, &[][..], true),
            (&morphed, &[0.7][..], false),
        ];
        for (k, (prim, w, skinned)) in cases.into_iter().enumerate() {
            let joints = skinned.then_some(&mats[..]);
            let mut full =
                DeformedPrimitive { positions: vec![Vec3::ZERO; n as usize], normals: vec![Vec3::ZERO; n as usize] };
            let mut bare = DeformedPrimitive { positions: vec![Vec3::ZERO; n as usize], normals: Vec::new() };
            deform_primitive(prim, w, joints, &mut full);
            deform_primitive(prim, w, joints, &mut bare);
            assert!(bare.normals.is_empty());
            let bits = |v: &[Vec3]| v.iter().flat_map(|p| p.to_array().map(f32::to_bits)).collect::<Vec<_>>();
            assert_eq!(bits(&bare.positions), bits(&full.positions), "case {k}");
            assert_ne!(bits(&bare.positions), bits(&prim.positions), "case {k} moved nothing");
        }
        let flat = Primitive { normals: Vec::new(), ..four };
        assert!(buffers_for(&flat).normals.is_empty());
    }
}
