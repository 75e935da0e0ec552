//! The material showcase asset (`assets/materials.glb`): every glTF material feature the
//! tracer reads, in one small animated scene. Its textures are computed here (no image
//! files): fixed arithmetic, so the bytes are reproducible like the other generated assets.

use super::SceneBuilder;
use crate::{
    AlphaMode, Interpolation, Keyframes, LightKind, Material, Primitive, Scene, Sphere, Texture, TextureRef,
    UvTransform, Wrap,
};
use glam::{Quat, Vec2, Vec3, Vec4};
use std::f32::consts::TAU;

/// Texels per side of the generated textures.
const TEX: u32 = 64;

/// A floor of bevelled tiles (base colour + normal texture, repeated 4x4 by
/// KHR_texture_transform), a turning leaf cut out by an alpha `MASK`, a tinted pane that is
/// alpha `BLEND`ed, a mirror sphere to see them in, a point light, a sun and a camera. One
/// 4 s clip turns the leaf (rigid animation only).
#[must_use]
pub fn material_showcase() -> Scene {
    let mut b = SceneBuilder::new("material showcase");
    let tiles_color = texture(&mut b, tile_color);
    let tiles_normal = texture(&mut b, tile_normal);
    let leaf_color = texture(&mut b, leaf);
    let repeat = Some(UvTransform { offset: Vec2::ZERO, rotation: 0.0, scale: Vec2::splat(4.0) });
    let tiles = b.material(Material {
        base_color_texture: Some(TextureRef { transform: repeat, ..TextureRef::new(tiles_color) }),
        normal_texture: Some(TextureRef { transform: repeat, ..TextureRef::new(tiles_normal) }),
        roughness: 0.6,
        ..Material::diffuse("bevelled tiles", Vec3::ONE)
    });
    let leaf_mat = b.material(Material {
        base_color_texture: Some(TextureRef::new(leaf_color)),
        alpha_mode: AlphaMode::Mask,
        alpha_cutoff: 0.5,
        double_sided: true,
        ..Material::diffuse("leaf", Vec3::ONE)
    });
    let pane_mat = b.material(Material {
        base_color: Vec4::new(0.3, 0.55, 0.9, 0.35),
        alpha_mode: AlphaMode::Blend,
        roughness: 0.2,
        double_sided: true,
        ..Material::diffuse("tinted pane", Vec3::ONE)
    });
    let mirror = b.material(Material::mirror("mirror", Vec3::splat(0.9)));
    let floor = b.mesh("floor", quad(Vec3::new(8.0, 0.0, 0.0), Vec3::new(0.0, 0.0, -8.0)), Some(tiles));
    b.instance("floor", None, floor, Vec3::new(0.0, 0.0, 0.0), Quat::IDENTITY, Vec3::ONE);
    let leaf_mesh = b.mesh("leaf", quad(Vec3::new(1.6, 0.0, 0.0), Vec3::new(0.0, 1.6, 0.0)), Some(leaf_mat));
    let leaf_node = b.instance("leaf", None, leaf_mesh, Vec3::new(-1.2, 1.1, 0.3), Quat::IDENTITY, Vec3::ONE);
    let pane = b.mesh("pane", quad(Vec3::new(1.8, 0.0, 0.0), Vec3::new(0.0, 1.4, 0.0)), Some(pane_mat));
    b.instance("pane", None, pane, Vec3::new(1.3, 0.8, 1.0), Quat::from_rotation_y(-0.5), Vec3::ONE);
    b.scene.spheres.push(Sphere { center: Vec3::new(0.4, 0.7, -1.6), radius: 0.7, material: Some(mirror) });
    let times: Vec<f32> = (0..=8).map(|k| k as f32 * 0.5).collect();
    let turns = times.iter().map(|&t| Quat::from_rotation_y(TAU * t / 4.0)).collect();
    b.clip("turn", vec![(leaf_node, Interpolation::Linear, times, Keyframes::Rotation(turns))]);
    b.light("lamp", LightKind::Point, Vec3::new(1.0, 0.92, 0.8), 30.0, Vec3::new(2.0, 4.0, 3.0), Vec3::ZERO);
    b.light("sun", LightKind::Directional, Vec3::new(1.0, 0.97, 0.9), 1.2, Vec3::new(-3.0, 5.0, 4.0), Vec3::ZERO);
    b.camera("camera", 45f32.to_radians(), Vec3::new(0.0, 2.4, 6.0), Vec3::new(0.0, 0.8, 0.0));
    b.finish()
}

/// A quad centred on the origin spanned by `u` and `v` (full edge vectors), facing `u x v`,
/// with UVs over [0, 1]² (v down the image, along -`v`) and tangents along `u` (handedness +1:
/// `n x u` points along `v`, up the image).
fn quad(u: Vec3, v: Vec3) -> Primitive {
    let (hu, hv) = (u * 0.5, v * 0.5);
    let positions = vec![-hu - hv, hu - hv, hu + hv, -hu + hv];
    let n = u.cross(v).normalize();
    let uvs = vec![Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 0.0)];
    let tangents = vec![u.normalize().extend(1.0); 4];
    Primitive {
        normals: vec![n; 4],
        positions,
        uvs,
        tangents,
        indices: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    }
}

/// Adds a `TEX x TEX` repeating texture whose texel at `(x, y)` (in [0, 1]², y down) is
/// `texel(x, y)` (RGBA in [0, 1]); returns its index.
fn texture(b: &mut SceneBuilder, texel: fn(f32, f32) -> Vec4) -> usize {
    let mut rgba8 = Vec::with_capacity((TEX * TEX * 4) as usize);
    for y in 0..TEX {
        for x in 0..TEX {
            let c = texel((x as f32 + 0.5) / TEX as f32, (y as f32 + 0.5) / TEX as f32);
            rgba8.extend(c.to_array().map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8));
        }
    }
    b.scene.textures.push(Texture {
        name: None,
        width: TEX,
        height: TEX,
        rgba8: rgba8.into(),
        wrap_s: Wrap::Repeat,
        wrap_t: Wrap::Repeat,
    });
    b.scene.textures.len() - 1
}

/// Height of a bevelled tile at `(x, y)`: 1 on the face, falling to 0 in the grout.
fn tile_height(x: f32, y: f32) -> f32 {
    let edge = x.min(1.0 - x).min(y).min(1.0 - y);
    let t = ((edge - 0.03) / 0.12).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Warm tiles (sRGB-encoded in the texture) with grey grout.
fn tile_color(x: f32, y: f32) -> Vec4 {
    let h = tile_height(x, y);
    Vec3::new(0.45, 0.45, 0.47).lerp(Vec3::new(0.86, 0.62, 0.42), h).extend(1.0)
}

/// The tangent-space normal of [`tile_height`]: `+x` along `u`, `+y` up the image (towards
/// decreasing `y`), encoded `(n + 1) / 2`.
fn tile_normal(x: f32, y: f32) -> Vec4 {
    let e = 0.5 / TEX as f32;
    let dx = (tile_height(x + e, y) - tile_height(x - e, y)) / (2.0 * e);
    let d_up = (tile_height(x, y - e) - tile_height(x, y + e)) / (2.0 * e);
    let n = Vec3::new(-0.08 * dx, -0.08 * d_up, 1.0).normalize();
    ((n + Vec3::ONE) * 0.5).extend(1.0)
}

/// A five-lobed leaf: opaque green inside, alpha 0 outside.
fn leaf(x: f32, y: f32) -> Vec4 {
    let (dx, dy) = (x - 0.5, 0.5 - y);
    let (r, a) = ((dx * dx + dy * dy).sqrt(), dy.atan2(dx));
    let edge = 0.46 * (0.75 + 0.25 * (5.0 * a).cos());
    let vein = (-(dx.abs() * 60.0)).exp().max((-((dx - dy).abs() * 40.0)).exp() * 0.6);
    let green = Vec3::new(0.18, 0.55, 0.12).lerp(Vec3::new(0.7, 0.85, 0.3), vein);
    green.extend(if r < edge { 1.0 } else { 0.0 })
}
