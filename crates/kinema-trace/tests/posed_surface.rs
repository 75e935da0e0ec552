//! Shading follows the pose: a deforming mesh of one primitive is fitted straight from the
//! deformed buffer and its triangles are read back from the BLAS, one of several primitives is
//! copied into the world's geometry. Either way every hit's surface point lies on the ray at
//! the hit's distance, frame after frame, and splitting a mesh into two primitives changes no
//! surface.

use glam::Vec3;
use kinema_scene::procedural::default_scene;
use kinema_scene::procedural::generated::skinned_tube;
use kinema_scene::{Primitive, Scene};
use kinema_trace::{update_world, Animator, ClipSelection, Ray, Target, UpdatePolicy, UpdateStats, World, WorldConfig};
use std::sync::Arc;

fn start(scene: Scene) -> (Animator, World) {
    let a = Animator::new(Arc::new(scene), ClipSelection::One(0)).expect("animator");
    let w =
        World::new(a.scene(), a.plan(), &WorldConfig { default_light: false, ..Default::default() }).expect("world");
    (a, w)
}

/// Rays from outside `blas`'s box (deforming BLASes are in world space) through a grid of
/// points inside it.
fn rays_through(world: &World, blas: usize) -> Vec<Ray> {
    let b = world.blases()[blas].bounds();
    let (c, e) = ((b.min + b.max) * 0.5, (b.max - b.min) * 0.5);
    let eye = c + Vec3::new(0.3, 0.4, 1.0).normalize() * e.length() * 3.0;
    let mut rays = Vec::new();
    for i in 0..24 {
        for j in 0..24 {
            let f = |k: u32| (k as f32 + 0.5) / 24.0 * 1.6 - 0.8;
            let target = c + Vec3::new(e.x * f(i), e.y * f(j), e.z * f((i * 7 + j) % 24));
            rays.push(Ray::new(eye, target - eye));
        }
    }
    rays
}

/// Surface points of every triangle hit of `rays` (in order; `None` for misses or other hits).
fn surfaces(world: &World, rays: &[Ray]) -> Vec<Option<[u32; 6]>> {
    rays.iter()
        .map(|ray| {
            let hit = world.intersect(ray)?;
            let Target::Triangle { .. } = hit.target else { return None };
            let s = world.surface(ray, &hit);
            let at = ray.at(hit.t);
            let size = at.abs().max_element().max(1.0);
            assert!((s.p - at).length() <= 1e-4 * size, "surface {} off the ray's hit {at}", s.p);
            Some([s.p.x, s.p.y, s.p.z, s.ng.x, s.ng.y, s.ng.z].map(f32::to_bits))
        })
        .collect()
}

/// The first deforming BLAS of an update (records are in BLAS order).
fn deforming_blas(u: &UpdateStats) -> Option<usize> {
    u.blas.iter().position(|r| r.deforming)
}

#[test]
fn surfaces_lie_on_the_ray_after_every_update() {
    for scene in [default_scene(), skinned_tube(4, 24, 12)] {
        let name = scene.name.clone();
        let (mut a, mut w) = start(scene);
        let mut hits = 0;
        for f in 0..6 {
            let stats = update_world(&mut a, &mut w, 0.1 + f as f32 * 0.37, &UpdatePolicy::Refit, None);
            let deforming = deforming_blas(&stats.update).unwrap_or_else(|| panic!("{name}: no deforming BLAS"));
            hits += surfaces(&w, &rays_through(&w, deforming)).iter().flatten().count();
        }
        assert!(hits > 200, "{name}: only {hits} triangle hits");
    }
}

/// The tube's one primitive split into two (same vertices and triangles, the second half of
/// the triangles in a second primitive): the same surfaces, bit for bit, through the
/// concatenating path.
#[test]
fn two_primitives_shade_like_one() {
    let one = skinned_tube(4, 24, 12);
    let mut two = one.clone();
    let mesh = two.meshes.iter_mut().find(|m| !m.primitives[0].joints.is_empty()).expect("the skinned tube");
    let p: Primitive = mesh.primitives.remove(0);
    let half = p.indices.len() / 2;
    let (first, second) = (
        Primitive { indices: p.indices[..half].to_vec(), ..p.clone() },
        Primitive { indices: p.indices[half..].to_vec(), ..p },
    );
    mesh.primitives = vec![first, second];
    let (mut a1, mut w1) = start(one);
    let (mut a2, mut w2) = start(two);
    for f in 0..4 {
        let t = 0.2 + f as f32 * 0.45;
        let stats = update_world(&mut a1, &mut w1, t, &UpdatePolicy::Refit, None);
        update_world(&mut a2, &mut w2, t, &UpdatePolicy::Refit, None);
        let rays = rays_through(&w1, deforming_blas(&stats.update).expect("the tube deforms"));
        let (s1, s2) = (surfaces(&w1, &rays), surfaces(&w2, &rays));
        assert!(s1.iter().flatten().count() > 50, "frame {f}: the rays miss the tube");
        assert_eq!(s1, s2, "frame {f}");
    }
}
