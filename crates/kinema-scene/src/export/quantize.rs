//! `KHR_mesh_quantization` for [`super::write_glb_with`]: positions as normalized 16-bit
//! integers over the mesh's box, normals as normalized 8-bit integers, texture coordinates in
//! [0, 1] as normalized 16-bit integers. The box's centre and half extent (the dequantisation)
//! go into a child node that holds the mesh, so the parent keeps its own transform, its
//! animation and its children.

use crate::model::{Mesh, Node, Scene};
use glam::{Vec2, Vec3};

/// glTF component types.
pub(super) const BYTE: u32 = 5120;
pub(super) const SHORT: u32 = 5122;

/// How one mesh's positions are stored: `position = centre + half * q / 32767`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Dequant {
    pub centre: Vec3,
    /// Half the box's extent per axis; 1 on an axis of no extent (the values are 0 there), so
    /// the node's scale is never singular.
    pub half: Vec3,
}

impl Dequant {
    /// The dequantisation of `mesh`'s positions (over all its primitives).
    pub(super) fn of(mesh: &Mesh) -> Dequant {
        let (lo, hi) = mesh
            .primitives
            .iter()
            .flat_map(|p| &p.positions)
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        if lo.cmpgt(hi).any() {
            return Dequant { centre: Vec3::ZERO, half: Vec3::ONE };
        }
        let half = (hi - lo) * 0.5;
        Dequant { centre: (lo + hi) * 0.5, half: Vec3::select(half.cmpgt(Vec3::ZERO), half, Vec3::ONE) }
    }

    /// `p` as three normalized shorts, rounded to nearest (and clamped, for rounding at the
    /// box's faces).
    pub(super) fn quantize(&self, p: Vec3) -> [i16; 3] {
        let q = ((p - self.centre) / self.half * 32767.0).round().clamp(Vec3::splat(-32767.0), Vec3::splat(32767.0));
        [q.x as i16, q.y as i16, q.z as i16]
    }
}

/// Which meshes are written quantized: those with no morph targets, referenced only by nodes
/// that are not skinned and not GPU-instanced (a skin ignores its node's transform, and an
/// instanced node's transforms would have to move with the mesh). `None` for the rest.
pub(super) fn plan(scene: &Scene) -> Vec<Option<Dequant>> {
    let mut ok: Vec<bool> = scene.meshes.iter().map(|m| m.primitives.iter().all(|p| p.targets.is_empty())).collect();
    for n in &scene.nodes {
        if let (Some(m), true) = (n.mesh, n.skin.is_some() || !n.gpu_instances.is_empty()) {
            if let Some(k) = ok.get_mut(m) {
                *k = false;
            }
        }
    }
    scene.meshes.iter().zip(ok).map(|(m, ok)| ok.then(|| Dequant::of(m))).collect()
}

/// The child node that holds `node`'s quantized mesh: its dequantisation as a translation and
/// scale, named after the parent.
pub(super) fn mesh_holder(node: &Node, mesh: usize, d: &Dequant) -> serde_json::Value {
    let mut v = serde_json::json!({
        "mesh": mesh,
        "translation": d.centre.to_array(),
        "scale": d.half.to_array(),
    });
    if let Some(name) = &node.name {
        v["name"] = serde_json::json!(format!("{name} (dequantization)"));
    }
    v
}

/// Unit normals as normalized bytes, padded to 4 bytes per vertex (the stride glTF needs), in
/// the quantized space: a normal moves by the inverse transpose of the holder's scale, so it is
/// stored as `normalize(n * half)` to come out as `n`.
pub(super) fn normal_bytes(normals: &[Vec3], d: &Dequant) -> Vec<u8> {
    let q = |x: f32| ((x.clamp(-1.0, 1.0) * 127.0).round() as i8).to_le_bytes()[0];
    normals.iter().map(|&n| (n * d.half).normalize_or(n)).flat_map(|n| [q(n.x), q(n.y), q(n.z), 0]).collect()
}

/// Tangents in the quantized space: a tangent moves by the holder's scale, so its direction is
/// stored as `normalize(t / half)`; the handedness `w` is kept.
pub(super) fn tangents(tangents: &[glam::Vec4], d: &Dequant) -> Vec<f32> {
    tangents
        .iter()
        .flat_map(|t| {
            let v = (t.truncate() / d.half).normalize_or(t.truncate());
            [v.x, v.y, v.z, t.w]
        })
        .collect()
}

/// Positions as normalized shorts, padded to 8 bytes per vertex.
pub(super) fn position_bytes(positions: &[Vec3], d: &Dequant) -> (Vec<u8>, [i16; 3], [i16; 3]) {
    let mut lo = [i16::MAX; 3];
    let mut hi = [i16::MIN; 3];
    let mut out = Vec::with_capacity(positions.len() * 8);
    for &p in positions {
        let q = d.quantize(p);
        for k in 0..3 {
            (lo[k], hi[k]) = (lo[k].min(q[k]), hi[k].max(q[k]));
            out.extend_from_slice(&q[k].to_le_bytes());
        }
        out.extend_from_slice(&[0, 0]);
    }
    (out, lo, hi)
}

/// Texture coordinates as normalized unsigned shorts when every one lies in [0, 1] (others
/// stay float: a repeat pattern needs them).
pub(super) fn uv_bytes(uvs: &[Vec2]) -> Option<Vec<u8>> {
    if !uvs.iter().all(|t| (0.0..=1.0).contains(&t.x) && (0.0..=1.0).contains(&t.y)) {
        return None;
    }
    let q = |x: f32| ((x * 65535.0).round() as u16).to_le_bytes();
    Some(uvs.iter().flat_map(|t| [q(t.x), q(t.y)]).flatten().collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_round_trip_within_half_a_step() {
        let d = Dequant { centre: Vec3::new(1.0, -2.0, 0.5), half: Vec3::new(3.0, 0.25, 1.0) };
        for p in [Vec3::new(-2.0, -2.25, -0.5), Vec3::new(4.0, -1.75, 1.5), Vec3::new(1.3, -2.1, 0.0)] {
            let q = d.quantize(p);
            let back = d.centre + d.half * Vec3::new(q[0] as f32, q[1] as f32, q[2] as f32) / 32767.0;
            assert!(((back - p) / d.half).abs().max_element() <= 0.5 / 32767.0 + 1e-7, "{p} -> {back}");
        }
    }

    #[test]
    fn a_flat_mesh_gets_a_unit_scale_on_its_flat_axis() {
        let prim = crate::model::Primitive {
            positions: vec![Vec3::new(0.0, 1.0, 0.0), Vec3::new(2.0, 1.0, 4.0)],
            ..Default::default()
        };
        let mesh = Mesh { primitives: vec![prim], ..Default::default() };
        let d = Dequant::of(&mesh);
        assert_eq!((d.centre, d.half), (Vec3::new(1.0, 1.0, 2.0), Vec3::new(1.0, 1.0, 2.0)));
        assert_eq!(d.quantize(Vec3::new(0.0, 1.0, 0.0)), [-32767, 0, -32767]);
    }
}
