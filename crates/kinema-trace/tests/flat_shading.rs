//! A primitive without normals (a glTF file without NORMAL) is shaded flat: the shading normal
//! of every hit is its triangle's geometric normal, even where welded vertices are shared by
//! faces at an angle (glTF 2.0 §3.7.2.1). With normals, they are interpolated.

use glam::{Quat, Vec3};
use kinema_scene::procedural::SceneBuilder;
use kinema_scene::{Material, Primitive};
use kinema_trace::{ClipSelection, Ray, World, WorldConfig};

/// A roof: two triangles meeting at the ridge y = 1 (z = 0), sharing the ridge's vertices,
/// sloping down to y = 0 at z = -1 and z = +1.
fn roof(normals: bool) -> Primitive {
    let positions =
        vec![Vec3::new(-1.0, 1.0, 0.0), Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, -1.0)];
    let indices = vec![[0, 2, 1], [0, 1, 3]];
    let normals = if normals { kinema_scene::import::compute_normals(&positions, &indices) } else { Vec::new() };
    Primitive { positions, indices, normals, ..Default::default() }
}

/// The shading and geometric normals where a ray down the y axis at (x, z) meets the roof.
fn normals_at(prim: Primitive, x: f32, z: f32) -> (Vec3, Vec3) {
    let mut b = SceneBuilder::new("roof");
    let m = b.material(Material::diffuse("grey", Vec3::splat(0.5)));
    let mesh = b.mesh("roof", prim, Some(m));
    b.instance("roof", None, mesh, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    let config = WorldConfig { default_light: false, ..Default::default() };
    let w = World::posed(&b.finish(), ClipSelection::One(0), 0.0, &config).expect("world");
    let ray = Ray::new(Vec3::new(x, 5.0, z), Vec3::NEG_Y);
    let hit = w.intersect(&ray).expect("the roof");
    let s = w.surface(&ray, &hit);
    (s.ns, s.ng)
}

#[test]
fn without_normals_each_face_is_flat_up_to_the_shared_edge() {
    let face = Vec3::new(0.0, 1.0, 1.0).normalize();
    for z in [0.9, 0.5, 0.01] {
        let (ns, ng) = normals_at(roof(false), 0.0, z);
        let ng = if ng.dot(Vec3::Y) < 0.0 { -ng } else { ng };
        let ns = if ns.dot(Vec3::Y) < 0.0 { -ns } else { ns };
        assert!((ng - face).length() < 1e-5, "geometric normal {ng} at z = {z}");
        assert!((ns - ng).length() < 1e-5, "flat: shading normal {ns} is the face's {ng} at z = {z}");
    }
}

#[test]
fn with_normals_they_are_interpolated() {
    // Near the ridge the shared vertices' averaged normals (straight up there) dominate.
    let (ns, ng) = normals_at(roof(true), 0.0, 0.01);
    let ns = if ns.dot(Vec3::Y) < 0.0 { -ns } else { ns };
    let ng = if ng.dot(Vec3::Y) < 0.0 { -ng } else { ng };
    assert!((ns - ng).length() > 0.3, "smooth: {ns} differs from the face's {ng}");
}
