//! glTF alpha modes in ray queries: `MASK` cuts by the cutoff (camera and shadow rays alike),
//! `BLEND` covers a fraction alpha of the rays that reach it (deterministically), `OPAQUE`
//! ignores alpha.

mod common;

use common::quad_z;
use glam::{Quat, Vec3, Vec4};
use kinema_scene::procedural::SceneBuilder;
use kinema_scene::{AlphaMode, Material, Plane, Texture, TextureRef, Wrap};
use kinema_trace::{ClipSelection, Ray, Target, World, WorldConfig};

/// The quad with `material` in front of a floor-like backstop plane at z = -2.
fn world_with(material: Material, texture: Option<Texture>) -> World {
    let mut b = SceneBuilder::new("alpha");
    b.scene.textures.extend(texture);
    let m = b.material(material);
    let back = b.material(Material::diffuse("back", Vec3::ONE));
    let mesh = b.mesh("quad", quad_z(false), Some(m));
    b.instance("quad", None, mesh, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    b.scene.planes.push(Plane { normal: Vec3::Z, offset: -2.0, material: Some(back) });
    let config = WorldConfig { default_light: false, ..Default::default() };
    World::posed(&b.finish(), ClipSelection::One(0), 0.0, &config).unwrap()
}

/// Alpha 0 on the left half of the image (u < 0.5), 1 on the right, nearest-texel sharp
/// except between the two texel centres.
fn half_alpha() -> Texture {
    Texture {
        name: None,
        width: 2,
        height: 1,
        rgba8: vec![255, 255, 255, 0, 255, 255, 255, 255].into(),
        wrap_s: Wrap::ClampToEdge,
        wrap_t: Wrap::ClampToEdge,
    }
}

fn down_z(x: f32, y: f32) -> Ray {
    Ray::new(Vec3::new(x, y, 5.0), Vec3::NEG_Z)
}

fn hits_quad(p: &World, ray: &Ray) -> bool {
    matches!(p.intersect(ray).map(|h| h.target), Some(Target::Triangle { .. }))
}

#[test]
fn mask_cuts_camera_and_shadow_rays_at_the_cutoff() {
    let mat = Material {
        alpha_mode: AlphaMode::Mask,
        alpha_cutoff: 0.5,
        base_color_texture: Some(TextureRef::new(0)),
        ..Material::diffuse("leaf", Vec3::ONE)
    };
    let p = world_with(mat, Some(half_alpha()));
    for y in [-0.9, 0.0, 0.7] {
        // u < 0.25 reads alpha 0, u > 0.75 alpha 1; the cutoff 0.5 falls at u = 0.5.
        assert!(!hits_quad(&p, &down_z(-0.8, y)), "transparent part at y {y}");
        assert!(!hits_quad(&p, &down_z(-0.1, y)), "just left of the cut at y {y}");
        assert!(hits_quad(&p, &down_z(0.1, y)), "just right of the cut at y {y}");
        assert!(hits_quad(&p, &down_z(0.8, y)), "opaque part at y {y}");
        let through = p.intersect(&down_z(-0.8, y)).unwrap();
        assert_eq!(through.target, Target::Plane(0));
        assert!((through.t - 7.0).abs() < 1e-4);
    }
    // Shadow rays from the backstop towards a light in front of the quad.
    let shadow = |x: f32| Ray::with_range(Vec3::new(x, 0.3, -1.99), Vec3::Z, 0.0, 6.0);
    assert!(!p.occluded(&shadow(-0.8)), "light passes the cut-out part");
    assert!(p.occluded(&shadow(0.8)), "the opaque part casts a shadow");
}

#[test]
fn blend_covers_a_fraction_alpha_of_the_rays_deterministically() {
    let mat = Material {
        alpha_mode: AlphaMode::Blend,
        base_color: Vec4::new(1.0, 1.0, 1.0, 0.25),
        ..Material::diffuse("veil", Vec3::ONE)
    };
    let p = world_with(mat, None);
    let n = 40_000;
    let rays: Vec<Ray> = (0..n)
        .map(|i| {
            let (x, y) = ((i % 200) as f32 / 100.0 - 0.995, (i / 200) as f32 / 100.0 - 0.995);
            down_z(x, y)
        })
        .collect();
    let covered = rays.iter().filter(|r| hits_quad(&p, r)).count();
    let shadowed = rays.iter().filter(|r| p.occluded(&Ray { tmax: 6.0, ..**r })).count();
    let f = covered as f64 / n as f64;
    assert!((f - 0.25).abs() < 0.01, "covered fraction {f}");
    assert_eq!(covered, shadowed, "shadow and camera rays see the same surface");
    let again = rays.iter().filter(|r| hits_quad(&p, r)).count();
    assert_eq!(covered, again, "the same ray makes the same decision");
}

#[test]
fn opaque_ignores_alpha_and_blend_at_one_is_solid() {
    let transparent_but_opaque = Material {
        base_color: Vec4::new(1.0, 1.0, 1.0, 0.0),
        base_color_texture: Some(TextureRef::new(0)),
        ..Material::diffuse("opaque", Vec3::ONE)
    };
    let p = world_with(transparent_but_opaque, Some(half_alpha()));
    assert!(hits_quad(&p, &down_z(-0.8, 0.0)) && hits_quad(&p, &down_z(0.8, 0.0)));
    let solid_blend = Material { alpha_mode: AlphaMode::Blend, ..Material::diffuse("solid", Vec3::ONE) };
    let p = world_with(solid_blend, None);
    assert!((0..100).all(|i| hits_quad(&p, &down_z(i as f32 / 60.0 - 0.8, 0.1))));
}

#[test]
fn a_stack_of_cut_out_layers_is_looked_through_up_to_the_cap() {
    let mut b = SceneBuilder::new("stack");
    let m = b.material(Material {
        alpha_mode: AlphaMode::Mask,
        base_color: Vec4::new(1.0, 1.0, 1.0, 0.0),
        ..Material::diffuse("clear", Vec3::ONE)
    });
    let mesh = b.mesh("quad", quad_z(false), Some(m));
    for i in 0..300 {
        b.instance("layer", None, mesh, Vec3::new(0.0, 0.0, -0.01 * i as f32), Quat::IDENTITY, Vec3::ONE);
    }
    let config = WorldConfig { default_light: false, ..Default::default() };
    let p = World::posed(&b.finish(), ClipSelection::One(0), 0.0, &config).unwrap();
    // 256 layers are looked through; the 257th (z = -2.56) counts as opaque.
    let hit = p.intersect(&down_z(0.2, 0.3)).expect("the layer past the cap");
    assert!((hit.t - 7.56).abs() < 1e-3, "t {}", hit.t);
    // A shorter stack is seen through entirely.
    let short = Ray::with_range(Vec3::new(0.2, 0.3, 5.0), Vec3::NEG_Z, 0.0, 6.0);
    assert!(p.intersect(&short).is_none());
}
