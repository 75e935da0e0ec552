//! Procedural scenes: no file needed.
//!
//! - [`default_scene`]: the embedded default, exercising every kind of motion
//!   (a skinned tentacle, rigidly animated instances of one mesh, a static
//!   mesh, analytic spheres, a floor plane, two lights, a camera).
//! - [`sphere_flake`]: Haines' sphere flake of a given depth, for scaling.
//! - [`instance_field`]: N rigidly moving instances of one mesh, for TLAS scaling.
//! - [`generated`]: the project's animated test assets (`assets/*.glb`) and the scenes they
//!   hold (interpolation showcase, deep hierarchy, skinned tube); [`showcase`]: the material
//!   showcase among them.
//! - [`stress`]: clips that stress BVH updates (explode, crumple, fold) at any size.

mod builder;
mod default_scene;
pub mod generated;
mod shapes;
pub mod showcase;
pub mod stress;

pub use builder::SceneBuilder;
pub use default_scene::default_scene;
pub use shapes::{box_mesh, icosphere, torus, tube};

use crate::model::{Interpolation, Keyframes, LightKind, Material, Plane, Scene, Sphere};
use glam::{Quat, Vec3};
use std::f32::consts::TAU;

/// Haines' sphere flake: a sphere with nine children of a third its radius
/// on its surface, recursively, to `depth` levels (depth 0 is one sphere).
/// The count is `(9^(depth+1) - 1) / 8`: 820 at depth 3, 7381 at depth 4.
/// Depth is clamped to 6 (597,871 spheres).
#[must_use]
pub fn sphere_flake(depth: u32) -> Scene {
    let mut b = SceneBuilder::new(&format!("sphereflake depth {depth}"));
    let chrome = b.material(Material { roughness: 0.15, ..Material::mirror("chrome", Vec3::new(0.9, 0.85, 0.8)) });
    let floor = b.material(Material::diffuse("floor", Vec3::splat(0.6)));
    let mut spheres = Vec::new();
    flake(&mut spheres, Vec3::new(0.0, 1.0, 0.0), 1.0, Vec3::Y, depth.min(6), Some(chrome));
    b.scene.spheres = spheres;
    b.scene.planes.push(Plane { normal: Vec3::Y, offset: 0.0, material: Some(floor) });
    b.light("sun", LightKind::Directional, Vec3::ONE, 2.0, Vec3::new(3.0, 6.0, 4.0), Vec3::ZERO);
    b.camera("camera", 40f32.to_radians(), Vec3::new(3.5, 3.0, 4.5), Vec3::new(0.0, 1.0, 0.0));
    b.finish()
}

fn flake(out: &mut Vec<Sphere>, center: Vec3, radius: f32, up: Vec3, depth: u32, material: Option<usize>) {
    out.push(Sphere { center, radius, material });
    if depth == 0 {
        return;
    }
    let frame = Quat::from_rotation_arc(Vec3::Y, up);
    let child_r = radius / 3.0;
    for i in 0..9 {
        // Six around the equator, three on the upper cap, as in Haines' SPD.
        let (elev, azim) =
            if i < 6 { (0.0f32, i as f32 * TAU / 6.0) } else { (1.0f32, (i - 6) as f32 * TAU / 3.0 + TAU / 12.0) };
        let dir = frame * Vec3::new(elev.cos() * azim.cos(), elev.sin(), elev.cos() * azim.sin());
        flake(out, center + dir * (radius + child_r), child_r, dir, depth - 1, material);
    }
}

/// `count` instances of one small mesh on a square grid, each rigidly
/// animated (bobbing and spinning, phase-shifted) over a 4 s looping clip.
/// Every instance shares the mesh, so the scene has one BLAS and `count`
/// TLAS instances.
#[must_use]
pub fn instance_field(count: usize) -> Scene {
    let mut b = SceneBuilder::new(&format!("instance field {count}"));
    let mat = b.material(Material::diffuse("tile", Vec3::new(0.8, 0.5, 0.2)));
    let floor = b.material(Material::diffuse("floor", Vec3::splat(0.5)));
    let mesh = b.mesh("gem", icosphere(0.35, 1), Some(mat));
    let side = (count as f32).sqrt().ceil().max(1.0) as usize;
    let spacing = 1.0;
    let half = (side as f32 - 1.0) * spacing * 0.5;
    let times: Vec<f32> = (0..=8).map(|k| k as f32 * 0.5).collect();
    let mut clip = Vec::new();
    for i in 0..count {
        let (gx, gz) = ((i % side) as f32, (i / side) as f32);
        let base = Vec3::new(gx * spacing - half, 0.5, gz * spacing - half);
        let node = b.node(&format!("gem {i}"), None, base, Quat::IDENTITY, Vec3::ONE);
        b.scene.nodes[node].mesh = Some(mesh);
        let phase = (gx * 0.37 + gz * 0.61) % 1.0;
        let bob: Vec<Vec3> = times.iter().map(|&t| base + Vec3::Y * 0.25 * (TAU * (t / 4.0 + phase)).sin()).collect();
        let spin: Vec<Quat> = times.iter().map(|&t| Quat::from_rotation_y(TAU * t / 4.0 + phase * TAU)).collect();
        clip.push((node, Interpolation::Linear, times.clone(), Keyframes::Translation(bob)));
        clip.push((node, Interpolation::Linear, times.clone(), Keyframes::Rotation(spin)));
    }
    b.clip("field", clip);
    b.scene.planes.push(Plane { normal: Vec3::Y, offset: 0.0, material: Some(floor) });
    b.light("sun", LightKind::Directional, Vec3::ONE, 2.5, Vec3::new(2.0, 5.0, 3.0), Vec3::ZERO);
    let d = half.max(2.0) * 2.2;
    b.camera("camera", 45f32.to_radians(), Vec3::new(0.0, d * 0.8, d), Vec3::ZERO);
    b.finish()
}
