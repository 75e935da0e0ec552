//! Shared by the material tests: a unit quad with known UVs.

use glam::{Vec2, Vec3};
use kinema_scene::Primitive;

/// The quad z = 0 over x, y in [-1, 1] facing +z: `u = (x + 1) / 2` (or `(1 - x) / 2` when
/// `mirrored`), `v = (1 - y) / 2` (v down the image, as glTF).
pub fn quad_z(mirrored: bool) -> Primitive {
    let positions = vec![
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(-1.0, 1.0, 0.0),
    ];
    let s = if mirrored { -1.0 } else { 1.0 };
    let uvs = positions.iter().map(|p| Vec2::new((s * p.x + 1.0) * 0.5, (1.0 - p.y) * 0.5)).collect();
    Primitive { normals: vec![Vec3::Z; 4], positions, uvs, indices: vec![[0, 1, 2], [0, 2, 3]], ..Default::default() }
}
