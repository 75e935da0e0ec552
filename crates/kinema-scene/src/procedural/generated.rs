//! Project-made animated test scenes, written to `assets/*.glb`.
//!
//! Regenerate them with `cargo run -p kinema-scene --example gen_assets`
//! (writes into `assets/` at the repository root); a test checks that the
//! committed files equal what the generators produce, byte for byte. Every
//! value comes from fixed arithmetic (f32 sin/cos of fixed angles), so the
//! bytes are the same on every run on a given platform's libm.
//!
//! Validate them with the Khronos glTF-Validator (`npm install -g
//! gltf-validator`): `NODE_PATH=$(npm root -g) node
//! crates/kinema-scene/tools/validate.mjs assets/*.glb` (0 errors required).

use super::{box_mesh, default_scene, tube, SceneBuilder};
use crate::{Interpolation, Keyframes, LightKind, Material, MorphTarget, Primitive, Scene};
use glam::{Mat4, Quat, Vec3, Vec4};
use std::f32::consts::TAU;
use std::path::{Path, PathBuf};

/// Key times of the generated clips: 0, 1, 2, 3, 4 s.
const TIMES: [f32; 5] = [0.0, 1.0, 2.0, 3.0, 4.0];

/// Every generated asset as `(file name, scene)`, in a fixed order.
#[must_use]
pub fn assets() -> Vec<(&'static str, Scene)> {
    vec![
        ("interpolation.glb", interpolation_showcase()),
        ("deep_hierarchy.glb", deep_hierarchy(72)),
        ("many_joints.glb", skinned_tube(128, 256, 12)),
        ("default_scene.glb", default_scene()),
        ("materials.glb", super::showcase::material_showcase()),
        ("stress_explode.glb", super::stress::stress_scene(super::stress::StressKind::Explode, 2000)),
        ("stress_crumple.glb", super::stress::stress_scene(super::stress::StressKind::Crumple, 2000)),
        ("stress_fold.glb", super::stress::stress_scene(super::stress::StressKind::Fold, 2000)),
    ]
}

/// Writes every asset of [`assets`] into `dir` (created if missing) and
/// returns the paths and sizes written.
///
/// # Errors
/// Any I/O error creating the folder or writing a file.
pub fn write_assets(dir: &Path) -> std::io::Result<Vec<(PathBuf, usize)>> {
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    for (name, scene) in assets() {
        let bytes = crate::export::write_glb(&scene);
        let path = dir.join(name);
        std::fs::write(&path, &bytes)?;
        written.push((path, bytes.len()));
    }
    Ok(written)
}

type ChannelSpec = (usize, Interpolation, Vec<f32>, Keyframes);

/// Twelve boxes: one row per interpolation (STEP, LINEAR, CUBICSPLINE),
/// one column per property (translation, rotation, scale, morph weights).
/// Clip `i` animates row `i`; each has keys at 0..4 s.
#[must_use]
pub fn interpolation_showcase() -> Scene {
    let mut b = SceneBuilder::new("interpolation showcase");
    let mat = b.material(Material { roughness: 0.5, ..Material::diffuse("clay", Vec3::new(0.8, 0.5, 0.3)) });
    let cube = b.mesh("box", box_mesh(Vec3::splat(0.3)), Some(mat));
    let morph = b.mesh("morph box", morph_box(), Some(mat));
    b.scene.meshes[morph].weights = vec![0.0, 0.0];
    let modes = [Interpolation::Step, Interpolation::Linear, Interpolation::CubicSpline];
    let mut clips = Vec::new();
    for (row, &mode) in modes.iter().enumerate() {
        let y = 0.5 + row as f32 * 1.2;
        let mut channels: Vec<ChannelSpec> = Vec::new();
        for col in 0..4 {
            let base = Vec3::new(col as f32 * 1.2 - 1.8, y, 0.0);
            let mesh = if col == 3 { morph } else { cube };
            let n = b.instance(
                &format!("{} {}", mode.name(), ["T", "R", "S", "W"][col]),
                None,
                mesh,
                base,
                Quat::IDENTITY,
                Vec3::ONE,
            );
            channels.push((n, mode, TIMES.to_vec(), showcase_keys(col, base, mode)));
        }
        clips.push((mode.name(), channels));
    }
    for (name, channels) in clips {
        b.clip(name, channels);
    }
    b.light("sun", LightKind::Directional, Vec3::ONE, 2.0, Vec3::new(2.0, 5.0, 4.0), Vec3::ZERO);
    b.camera("camera", 50f32.to_radians(), Vec3::new(0.0, 2.0, 7.0), Vec3::new(0.0, 1.7, 0.0));
    b.finish()
}

/// The keyframes of one showcase column, with Catmull-Rom tangents for
/// CUBICSPLINE (zero at the ends).
fn showcase_keys(col: usize, base: Vec3, mode: Interpolation) -> Keyframes {
    let bob = [0.0, 0.5, 0.0, -0.5, 0.0];
    let cubic = mode == Interpolation::CubicSpline;
    match col {
        0 => Keyframes::Translation(with_tangents(cubic, &bob.map(|d| base + Vec3::new(0.0, d, 0.0)))),
        1 => {
            let q: Vec<Quat> = (0..5).map(|k| Quat::from_rotation_y(k as f32 * TAU / 4.0)).collect();
            let v: Vec<Vec4> = with_tangents(cubic, &q.iter().map(|&q| Vec4::from(q)).collect::<Vec<_>>());
            Keyframes::Rotation(v.into_iter().map(Quat::from_vec4).collect())
        }
        2 => Keyframes::Scale(with_tangents(cubic, &[1.0, 1.6, 1.0, 0.5, 1.0].map(|s| Vec3::new(s, 1.0 / s, 1.0)))),
        _ => {
            let w: [[f32; 2]; 5] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0]];
            let a: Vec<f32> = with_tangents(cubic, &w.map(|x| x[0]));
            let bb: Vec<f32> = with_tangents(cubic, &w.map(|x| x[1]));
            Keyframes::Weights { count: 2, values: a.iter().zip(&bb).flat_map(|(&x, &y)| [x, y]).collect() }
        }
    }
}

/// Values as they are (STEP, LINEAR), or `[in, value, out]` per key with
/// Catmull-Rom tangents per second (CUBICSPLINE).
fn with_tangents<T>(cubic: bool, v: &[T]) -> Vec<T>
where
    T: Copy + std::ops::Sub<Output = T> + std::ops::Mul<f32, Output = T> + Default,
{
    if !cubic {
        return v.to_vec();
    }
    let n = v.len();
    let mut out = Vec::with_capacity(3 * n);
    for k in 0..n {
        let m = if k == 0 || k + 1 == n { T::default() } else { (v[k + 1] - v[k - 1]) * 0.5 };
        out.extend([m, v[k], m]);
    }
    out
}

/// A box whose targets raise the top face (target 0) and widen it in X
/// (target 1).
fn morph_box() -> Primitive {
    let mut p = box_mesh(Vec3::splat(0.3));
    let up = p.positions.iter().map(|q| if q.y > 0.0 { Vec3::new(0.0, 0.4, 0.0) } else { Vec3::ZERO }).collect();
    let wide = p.positions.iter().map(|q| Vec3::new(q.x * 0.8, 0.0, 0.0)).collect();
    p.targets =
        vec![MorphTarget { positions: up, normals: Vec::new() }, MorphTarget { positions: wide, normals: Vec::new() }];
    p
}

/// A chain of `levels` nodes, each 0.05 m above its parent and swaying by
/// a LINEAR rotation track; a small box rides every 8th level and the tip.
/// Every mesh instance is Rigid.
#[must_use]
pub fn deep_hierarchy(levels: usize) -> Scene {
    let mut b = SceneBuilder::new(&format!("hierarchy {levels} deep"));
    let mat = b.material(Material::diffuse("chain", Vec3::new(0.3, 0.7, 0.4)));
    let cube = b.mesh("link", box_mesh(Vec3::splat(0.03)), Some(mat));
    let mut parent = None;
    let mut channels: Vec<ChannelSpec> = Vec::new();
    for level in 0..levels.max(1) {
        let t = if level == 0 { Vec3::ZERO } else { Vec3::new(0.0, 0.05, 0.0) };
        let name = format!("level {level}");
        let n = if level % 8 == 7 || level + 1 == levels {
            b.instance(&name, parent, cube, t, Quat::IDENTITY, Vec3::ONE)
        } else {
            b.node(&name, parent, t, Quat::IDENTITY, Vec3::ONE)
        };
        let phase = level as f32 * 0.3;
        let rot = TIMES.iter().map(|&s| Quat::from_rotation_z(0.05 * (TAU * s / 4.0 + phase).sin())).collect();
        channels.push((n, Interpolation::Linear, TIMES.to_vec(), Keyframes::Rotation(rot)));
        parent = Some(n);
    }
    b.clip("sway", channels);
    b.camera("camera", 50f32.to_radians(), Vec3::new(0.0, 1.8, 6.0), Vec3::new(0.0, 1.8, 0.0));
    b.finish()
}

/// A tapered tube skinned to a chain of `joints` joints (at least 4) along
/// +Y, four influences per vertex, with `(segments + 1) * sides + 2`
/// vertices; one LINEAR clip sways every joint. `skinned_tube(128, 1249,
/// 80)` has 100,002 vertices (the benchmark mesh).
#[must_use]
pub fn skinned_tube(joints: usize, segments: u32, sides: u32) -> Scene {
    let joints = joints.max(4);
    let height = 4.0f32;
    let seg = height / (joints - 1) as f32;
    let mut b = SceneBuilder::new(&format!("skinned tube, {joints} joints"));
    let mat = b.material(Material { roughness: 0.4, ..Material::diffuse("tube", Vec3::new(0.7, 0.3, 0.6)) });
    let mut prim = tube(height, 0.3, 0.3, segments, sides);
    skin_four(&mut prim, seg, joints);
    let mesh = b.mesh("tube", prim, Some(mat));
    let root = b.node("skeleton", None, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    let mut chain = Vec::with_capacity(joints);
    let mut parent = root;
    let mut channels: Vec<ChannelSpec> = Vec::new();
    for j in 0..joints {
        let t = if j == 0 { Vec3::ZERO } else { Vec3::new(0.0, seg, 0.0) };
        parent = b.node(&format!("joint {j}"), Some(parent), t, Quat::IDENTITY, Vec3::ONE);
        chain.push(parent);
        let phase = j as f32 * 0.2;
        let amp = 1.5 / joints as f32;
        let rot = TIMES
            .iter()
            .map(|&s| Quat::from_rotation_z(amp * (TAU * s / 4.0 - phase).sin()) * Quat::from_rotation_x(amp * 0.5))
            .collect();
        channels.push((parent, Interpolation::Linear, TIMES.to_vec(), Keyframes::Rotation(rot)));
    }
    let ibm = (0..joints).map(|j| Mat4::from_translation(Vec3::new(0.0, -seg * j as f32, 0.0))).collect();
    let skin = b.skin("chain", chain, ibm);
    let node = b.instance("tube", None, mesh, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    b.scene.nodes[node].skin = Some(skin);
    b.clip("sway", channels);
    b.camera("camera", 50f32.to_radians(), Vec3::new(0.0, 2.0, 9.0), Vec3::new(0.0, 2.0, 0.0));
    b.finish()
}

/// Four distinct consecutive joints per vertex, weighted by a tent of
/// radius 1.5 joint spacings around the vertex height; weights sum to 1.
pub(super) fn skin_four(prim: &mut Primitive, seg: f32, joints: usize) {
    for p in &prim.positions {
        let x = (p.y / seg).clamp(0.0, (joints - 1) as f32);
        let start = (x.floor() as usize).saturating_sub(1).min(joints - 4);
        let raw: [f32; 4] = std::array::from_fn(|k| (1.0 - (x - (start + k) as f32).abs() / 1.5).max(0.0).powi(2));
        let sum: f32 = raw.iter().sum();
        let mut w = raw.map(|r| r / sum);
        // The largest weight takes up the rounding, so the sum is 1 and no
        // weight goes negative.
        let big = (0..4).fold(0, |m, k| if w[k] > w[m] { k } else { m });
        w[big] = 1.0 - (0..4).filter(|&k| k != big).map(|k| w[k]).sum::<f32>();
        // Unused slots name joint 0, as the glTF validator prefers.
        prim.joints.push(std::array::from_fn(|k| if w[k] > 0.0 { (start + k) as u16 } else { 0 }));
        prim.weights.push(w);
    }
}
