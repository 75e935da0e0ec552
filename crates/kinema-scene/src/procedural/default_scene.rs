//! The embedded default scene: every kind of motion in one small scene.

use super::builder::SceneBuilder;
use super::shapes::{box_mesh, torus, tube};
use crate::model::{Interpolation, Keyframes, LightKind, Material, Plane, Primitive, Scene, Sphere};
use glam::{Mat4, Quat, Vec3};
use std::f32::consts::TAU;

/// Joints in the tentacle's chain.
pub const TENTACLE_JOINTS: usize = 8;
/// Length of the default clip, seconds (it loops seamlessly).
pub const CLIP_SECONDS: f32 = 4.0;

/// The embedded default scene:
/// - a floor plane (y = 0), a glass sphere with green absorption and a
///   mirror sphere (analytic spheres);
/// - a skinned tentacle (a tapered tube over an 8-joint chain) that sways;
/// - four rigidly animated instances of one box mesh on a turning carousel;
/// - one static torus;
/// - a point light, a directional light, and a camera.
///
/// One looping 4 s clip, "default", drives everything that moves.
#[must_use]
pub fn default_scene() -> Scene {
    let mut b = SceneBuilder::new("default scene");
    let floor = b.material(Material::diffuse("floor", Vec3::new(0.55, 0.55, 0.5)));
    let glass = b.material(Material::glass("green glass", 1.5, Vec3::new(0.4, 0.9, 0.5), 1.5));
    let mirror = b.material(Material::mirror("mirror", Vec3::splat(0.92)));
    let skin_mat = b.material(Material { roughness: 0.5, ..Material::diffuse("tentacle", Vec3::new(0.9, 0.35, 0.15)) });
    let box_mat = b.material(Material { roughness: 0.35, ..Material::diffuse("box", Vec3::new(0.15, 0.35, 0.85)) });
    let torus_mat =
        b.material(Material { metallic: 1.0, roughness: 0.3, ..Material::diffuse("gold", Vec3::new(1.0, 0.76, 0.33)) });

    b.scene.planes.push(Plane { normal: Vec3::Y, offset: 0.0, material: Some(floor) });
    b.scene.spheres.push(Sphere { center: Vec3::new(-1.8, 0.8, 0.6), radius: 0.8, material: Some(glass) });
    b.scene.spheres.push(Sphere { center: Vec3::new(1.9, 1.0, -0.8), radius: 1.0, material: Some(mirror) });

    let mut channels = tentacle(&mut b, skin_mat);
    channels.extend(carousel(&mut b, box_mat));
    let torus_mesh = b.mesh("torus", torus(0.55, 0.18, 48, 16), Some(torus_mat));
    b.instance("static torus", None, torus_mesh, Vec3::new(-0.6, 0.18, 2.0), Quat::IDENTITY, Vec3::ONE);
    b.clip("default", channels);

    b.light("point light", LightKind::Point, Vec3::new(1.0, 0.95, 0.85), 40.0, Vec3::new(2.5, 4.5, 3.0), Vec3::ZERO);
    b.scene.lights[0].radius = 0.15;
    b.light("sun", LightKind::Directional, Vec3::new(1.0, 0.97, 0.9), 1.5, Vec3::new(-3.0, 6.0, 2.0), Vec3::ZERO);
    b.camera("camera", 45f32.to_radians(), Vec3::new(0.0, 2.6, 7.5), Vec3::new(0.0, 1.0, 0.0));
    b.finish()
}

type ChannelSpec = (usize, Interpolation, Vec<f32>, Keyframes);

fn key_times(n: usize) -> Vec<f32> {
    (0..=n).map(|k| k as f32 * CLIP_SECONDS / n as f32).collect()
}

/// Adds the skinned tentacle and returns its animation channels.
fn tentacle(b: &mut SceneBuilder, material: usize) -> Vec<ChannelSpec> {
    let height = 2.4f32;
    let seg = height / TENTACLE_JOINTS as f32;
    let mut prim = tube(height, 0.22, 0.25, 48, 16);
    skin_along_y(&mut prim, seg, TENTACLE_JOINTS);
    let mesh = b.mesh("tentacle", prim, Some(material));
    let root = b.node("tentacle root", None, Vec3::new(0.2, 0.0, 0.3), Quat::IDENTITY, Vec3::ONE);
    let mut joints = Vec::new();
    let mut parent = root;
    for j in 0..TENTACLE_JOINTS {
        let t = if j == 0 { Vec3::ZERO } else { Vec3::new(0.0, seg, 0.0) };
        parent = b.node(&format!("joint {j}"), Some(parent), t, Quat::IDENTITY, Vec3::ONE);
        joints.push(parent);
    }
    let inverse_bind =
        (0..TENTACLE_JOINTS).map(|j| Mat4::from_translation(Vec3::new(0.0, -seg * j as f32, 0.0))).collect();
    let skin = b.skin("tentacle skin", joints.clone(), inverse_bind);
    let node = b.instance("tentacle", None, mesh, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    b.scene.nodes[node].skin = Some(skin);
    let times = key_times(32);
    joints
        .iter()
        .enumerate()
        .skip(1)
        .map(|(j, &joint)| {
            let phase = j as f32 * 0.55;
            let rot = times
                .iter()
                .map(|&t| {
                    let w = TAU * t / CLIP_SECONDS;
                    Quat::from_rotation_z(0.32 * (w - phase).sin())
                        * Quat::from_rotation_x(0.22 * (w * 2.0 - phase).cos())
                })
                .collect();
            (joint, Interpolation::Linear, times.clone(), Keyframes::Rotation(rot))
        })
        .collect()
}

/// Weights each vertex to the two nearest joints of a chain along +Y with
/// joints every `seg` metres, blending smoothly between them.
fn skin_along_y(prim: &mut Primitive, seg: f32, joints: usize) {
    let last = (joints - 1) as f32;
    for p in &prim.positions {
        let x = (p.y / seg).clamp(0.0, last);
        let j0 = (x.floor() as usize).min(joints - 1);
        let j1 = (j0 + 1).min(joints - 1);
        let f = x - j0 as f32;
        let f = f * f * (3.0 - 2.0 * f);
        // Slots with zero weight name joint 0, as the glTF validator prefers.
        if j0 == j1 || f <= 0.0 {
            prim.joints.push([j0 as u16, 0, 0, 0]);
            prim.weights.push([1.0, 0.0, 0.0, 0.0]);
        } else {
            prim.joints.push([j0 as u16, j1 as u16, 0, 0]);
            prim.weights.push([1.0 - f, f, 0.0, 0.0]);
        }
    }
}

/// Adds four boxes on a turning carousel (rigid motion only) and returns
/// their channels.
fn carousel(b: &mut SceneBuilder, material: usize) -> Vec<ChannelSpec> {
    let mesh = b.mesh("box", box_mesh(Vec3::splat(0.25)), Some(material));
    let hub = b.node("carousel", None, Vec3::new(0.0, 0.0, -2.6), Quat::IDENTITY, Vec3::ONE);
    let times = key_times(16);
    let spin: Vec<Quat> = times.iter().map(|&t| Quat::from_rotation_y(TAU * t / CLIP_SECONDS)).collect();
    let mut channels = vec![(hub, Interpolation::Linear, times.clone(), Keyframes::Rotation(spin))];
    for i in 0..4 {
        let a = i as f32 * TAU / 4.0;
        let base = Vec3::new(1.6 * a.cos(), 0.6, 1.6 * a.sin());
        let n = b.instance(&format!("box {i}"), Some(hub), mesh, base, Quat::IDENTITY, Vec3::ONE);
        let bob = times.iter().map(|&t| base + Vec3::Y * 0.35 * (TAU * t / CLIP_SECONDS * 2.0 + a).sin()).collect();
        let tumble = times.iter().map(|&t| Quat::from_rotation_x(TAU * t / CLIP_SECONDS + a)).collect();
        channels.push((n, Interpolation::Linear, times.clone(), Keyframes::Translation(bob)));
        channels.push((n, Interpolation::Linear, times.clone(), Keyframes::Rotation(tumble)));
    }
    channels
}
