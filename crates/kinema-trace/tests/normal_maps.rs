//! Normal textures: the tangent-space normal of the texture, scaled by `normalTexture.scale`,
//! comes out in world space along `dp/du`, "up in the image" and the surface normal, for
//! plain and mirrored UVs, through an instance transform; KHR_texture_transform moves the
//! lookup.

mod common;

use common::quad_z;
use glam::{Quat, Vec2, Vec3, Vec4};
use kinema_scene::procedural::SceneBuilder;
use kinema_scene::{Material, Primitive, Texture, TextureRef, UvTransform, Wrap};
use kinema_trace::{ClipSelection, Ray, World, WorldConfig};

/// One texel encoding tangent-space normal `n` (the usual `(n + 1) / 2` bytes), then a
/// second, flat texel (for the transform test).
fn normal_texture(n: Vec3) -> Texture {
    let b = |x: f32| ((x + 1.0) * 0.5 * 255.0).round() as u8;
    Texture {
        name: None,
        width: 2,
        height: 1,
        rgba8: vec![b(n.x), b(n.y), b(n.z), 255, 128, 128, 255, 255].into(),
        wrap_s: Wrap::ClampToEdge,
        wrap_t: Wrap::ClampToEdge,
    }
}

/// The shading normal where the ray along -z through (x, y) meets the quad, the quad
/// turned by `rotation` about its centre.
fn shading_normal(n: Vec3, tex: TextureRef, mirrored: bool, rotation: Quat, at: Vec2) -> Vec3 {
    shading_normal_of(quad_z(mirrored), n, tex, rotation, at)
}

fn shading_normal_of(prim: Primitive, n: Vec3, tex: TextureRef, rotation: Quat, at: Vec2) -> Vec3 {
    let mut b = SceneBuilder::new("normal map");
    b.scene.textures.push(normal_texture(n));
    let m = b.material(Material { normal_texture: Some(tex), ..Material::diffuse("bumpy", Vec3::ONE) });
    let mesh = b.mesh("quad", prim, Some(m));
    b.instance("quad", None, mesh, Vec3::ZERO, rotation, Vec3::ONE);
    let config = WorldConfig { default_light: false, ..Default::default() };
    let p = World::posed(&b.finish(), ClipSelection::One(0), 0.0, &config).unwrap();
    let origin = rotation * Vec3::new(at.x, at.y, 5.0);
    let ray = Ray::new(origin, rotation * Vec3::NEG_Z);
    let hit = p.intersect(&ray).expect("the quad");
    p.surface(&ray, &hit).ns
}

/// Reads texel 0 only (u < 0.25 everywhere) unless a transform says otherwise.
fn first_texel() -> TextureRef {
    TextureRef {
        transform: Some(UvTransform { offset: Vec2::ZERO, rotation: 0.0, scale: Vec2::splat(0.2) }),
        ..TextureRef::new(0)
    }
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).length() < 0.02
}

#[test]
fn tangent_frame_follows_u_and_image_up() {
    let at = Vec2::new(0.3, -0.4);
    let tilt = |v: Vec3| v.normalize();
    let right = shading_normal(tilt(Vec3::new(0.6, 0.0, 0.8)), first_texel(), false, Quat::IDENTITY, at);
    assert!(close(right, Vec3::new(0.6, 0.0, 0.8)), "+x of the map is +u: {right}");
    let up = shading_normal(tilt(Vec3::new(0.0, 0.6, 0.8)), first_texel(), false, Quat::IDENTITY, at);
    assert!(close(up, Vec3::new(0.0, 0.6, 0.8)), "+y of the map is up in the image: {up}");
    let flat = shading_normal(Vec3::Z, first_texel(), false, Quat::IDENTITY, at);
    assert!(close(flat, Vec3::Z), "a flat map leaves the normal: {flat}");
}

#[test]
fn mirrored_uvs_keep_up_up_and_flip_u() {
    let at = Vec2::new(-0.2, 0.5);
    let right = shading_normal(Vec3::new(0.6, 0.0, 0.8), first_texel(), true, Quat::IDENTITY, at);
    assert!(close(right, Vec3::new(-0.6, 0.0, 0.8)), "+u now runs to -x: {right}");
    let up = shading_normal(Vec3::new(0.0, 0.6, 0.8), first_texel(), true, Quat::IDENTITY, at);
    assert!(close(up, Vec3::new(0.0, 0.6, 0.8)), "image up is still +y: {up}");
}

#[test]
fn scale_and_instance_rotation_apply() {
    let at = Vec2::new(0.1, 0.1);
    let half = TextureRef { scale: 0.5, ..first_texel() };
    let n = shading_normal(Vec3::new(0.6, 0.0, 0.8), half, false, Quat::IDENTITY, at);
    assert!(close(n, Vec3::new(0.3, 0.0, 0.8).normalize()), "scale halves x and y: {n}");
    let q = Quat::from_rotation_y(0.9) * Quat::from_rotation_x(-0.4);
    let n = shading_normal(Vec3::new(0.6, 0.0, 0.8), first_texel(), false, q, at);
    assert!(close(n, q * Vec3::new(0.6, 0.0, 0.8)), "the frame turns with the instance: {n}");
}

#[test]
fn texture_transform_moves_the_lookup() {
    let at = Vec2::new(0.0, 0.0);
    // Offset 0.8 in u: every lookup lands on the flat second texel.
    let moved = TextureRef {
        transform: Some(UvTransform { offset: Vec2::new(0.8, 0.0), rotation: 0.0, scale: Vec2::splat(0.2) }),
        ..TextureRef::new(0)
    };
    let n = shading_normal(Vec3::new(0.6, 0.0, 0.8), moved, false, Quat::IDENTITY, at);
    assert!(close(n, Vec3::Z), "the flat texel: {n}");
}

#[test]
fn the_files_tangents_win_over_the_uv_frame() {
    // Tangents along +y (the UVs say +x): the map's +x comes out along +y, and its +y along
    // w * n x t = -x.
    let with = |w: f32| Primitive { tangents: vec![Vec4::new(0.0, 1.0, 0.0, w); 4], ..quad_z(false) };
    let at = Vec2::new(0.25, 0.1);
    let x = shading_normal_of(with(1.0), Vec3::new(0.6, 0.0, 0.8), first_texel(), Quat::IDENTITY, at);
    assert!(close(x, Vec3::new(0.0, 0.6, 0.8)), "{x}");
    let y = shading_normal_of(with(1.0), Vec3::new(0.0, 0.6, 0.8), first_texel(), Quat::IDENTITY, at);
    assert!(close(y, Vec3::new(-0.6, 0.0, 0.8)), "{y}");
    let flipped = shading_normal_of(with(-1.0), Vec3::new(0.0, 0.6, 0.8), first_texel(), Quat::IDENTITY, at);
    assert!(close(flipped, Vec3::new(0.6, 0.0, 0.8)), "w = -1 flips the bitangent: {flipped}");
}
