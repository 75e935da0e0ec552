//! COLOR_0 multiplies the base colour and its alpha; textures on UV set 1 read TEXCOORD_1.

mod common;

use common::quad_z;
use glam::{Quat, Vec2, Vec3, Vec4};
use kinema_scene::procedural::SceneBuilder;
use kinema_scene::{AlphaMode, Material, Primitive, Texture, TextureRef, Wrap};
use kinema_trace::material::shade;
use kinema_trace::{ClipSelection, Ray, Target, World, WorldConfig};

fn pipeline(prim: Primitive, material: Material, textures: Vec<Texture>) -> World {
    let mut b = SceneBuilder::new("attributes");
    b.scene.textures = textures;
    let m = b.material(material);
    let mesh = b.mesh("quad", prim, Some(m));
    b.instance("quad", None, mesh, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    let config = WorldConfig { default_light: false, ..Default::default() };
    World::posed(&b.finish(), ClipSelection::One(0), 0.0, &config).unwrap()
}

fn down(x: f32, y: f32) -> Ray {
    Ray::new(Vec3::new(x, y, 5.0), Vec3::NEG_Z)
}

fn base_at(p: &World, x: f32, y: f32) -> Vec3 {
    let ray = down(x, y);
    let hit = p.intersect(&ray).expect("the quad");
    shade(p, &p.surface(&ray, &hit)).base
}

#[test]
fn vertex_colours_multiply_the_base_colour_and_alpha() {
    // Red on the left edge, blue on the right; alpha 0 on the left, 1 on the right.
    let colors = vec![
        Vec4::new(1.0, 0.0, 0.0, 0.0),
        Vec4::new(0.0, 0.0, 1.0, 1.0),
        Vec4::new(0.0, 0.0, 1.0, 1.0),
        Vec4::new(1.0, 0.0, 0.0, 0.0),
    ];
    let prim = Primitive { colors, ..quad_z(false) };
    let grey = Material::diffuse("grey", Vec3::splat(0.5));
    let p = pipeline(prim.clone(), grey.clone(), Vec::new());
    assert!((base_at(&p, -1.0 + 1e-3, 0.3) - Vec3::new(0.5, 0.0, 0.0)).length() < 1e-3);
    assert!((base_at(&p, 0.0, -0.6) - Vec3::new(0.25, 0.0, 0.25)).length() < 1e-3);
    assert!((base_at(&p, 1.0 - 1e-3, 0.9) - Vec3::new(0.0, 0.0, 0.5)).length() < 1e-3);
    let masked = Material { alpha_mode: AlphaMode::Mask, alpha_cutoff: 0.5, ..grey };
    let p = pipeline(prim, masked, Vec::new());
    let hits = |x: f32| matches!(p.intersect(&down(x, 0.2)).map(|h| h.target), Some(Target::Triangle { .. }));
    assert!(!hits(-0.5) && hits(0.5), "the vertex alpha cuts at x = 0");
}

#[test]
fn textures_on_set_one_read_texcoord_1() {
    // A 2x1 texture: black on the left half, white on the right.
    let tex = Texture {
        name: None,
        width: 2,
        height: 1,
        rgba8: vec![0, 0, 0, 255, 255, 255, 255, 255].into(),
        wrap_s: Wrap::ClampToEdge,
        wrap_t: Wrap::ClampToEdge,
    };
    // Set 1 is set 0 mirrored in u.
    let uvs1 = quad_z(false).uvs.iter().map(|t| Vec2::new(1.0 - t.x, t.y)).collect();
    let prim = Primitive { uvs1, ..quad_z(false) };
    let on = |set: u32| Material {
        base_color_texture: Some(TextureRef { tex_coord: set, ..TextureRef::new(0) }),
        ..Material::diffuse("textured", Vec3::ONE)
    };
    let p0 = pipeline(prim.clone(), on(0), vec![tex.clone()]);
    let p1 = pipeline(prim, on(1), vec![tex]);
    assert!(base_at(&p0, -0.9, 0.0).x < 1e-3 && base_at(&p0, 0.9, 0.0).x > 0.999);
    assert!(base_at(&p1, -0.9, 0.0).x > 0.999 && base_at(&p1, 0.9, 0.0).x < 1e-3);
}
