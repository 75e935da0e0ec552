//! Posed vertex sets and distances between them, for tests that compare how two files pose
//! (std, glam, kinema-scene and kinema-anim only, so test crates include it with `#[path]`).
#![allow(dead_code)]

use glam::Vec3;
use kinema_anim::{deform, evaluate, AnimationSet, ClipSelection, Deformed, MotionPlan, Pose, Space};
use kinema_scene::Scene;

/// The pose of clip `clip` at time `t` (seconds) and the deformed geometry of every instance
/// that deforms.
pub fn posed(scene: &Scene, clip: usize, t: f32) -> (Pose, Deformed) {
    let anims = AnimationSet::new(scene).expect("clips");
    let sel = ClipSelection::One(clip);
    let plan = MotionPlan::new(scene, &anims, sel);
    let mut pose = Pose::rest(scene);
    let mut out = Deformed::new(scene, &plan);
    evaluate(scene, &anims, sel, t, &mut pose);
    deform(scene, &pose, &plan, &mut out);
    (pose, out)
}

/// World-space positions of every vertex of every mesh instance of the chosen scene, posed by
/// clip `clip` at time `t` (seconds; a clip index out of range gives the rest pose): deformed
/// meshes as deformed, rigid ones under their node's world transform.
pub fn world_vertices(scene: &Scene, clip: usize, t: f32) -> Vec<Vec3> {
    let (pose, out) = posed(scene, clip, t);
    let mut v = Vec::new();
    for (k, inst) in scene.mesh_instances().iter().enumerate() {
        let world = pose.world[inst.node];
        match &out.meshes[k] {
            Some(m) => {
                let place = |p: &Vec3| if m.space == Space::World { *p } else { world.transform_point3(*p) };
                v.extend(m.primitives.iter().flat_map(|p| p.positions.iter().map(place)));
            }
            None => {
                let prims = &scene.meshes[inst.mesh].primitives;
                v.extend(prims.iter().flat_map(|p| p.positions.iter().map(|x| world.transform_point3(*x))));
            }
        }
    }
    v
}

/// The largest distance from a point of `a` to its nearest point of `b` (brute force), and the
/// index of that point of `a` and of its nearest point in `b`.
pub fn directed_hausdorff(a: &[Vec3], b: &[Vec3]) -> (f32, usize, usize) {
    let mut worst = (0.0f32, 0, 0);
    for (i, p) in a.iter().enumerate() {
        let (d, j) = b.iter().enumerate().map(|(j, q)| (p.distance_squared(*q), j)).fold((f32::MAX, 0), |m, x| {
            if x.0 < m.0 {
                x
            } else {
                m
            }
        });
        if d > worst.0 {
            worst = (d, i, j);
        }
    }
    (worst.0.sqrt(), worst.1, worst.2)
}

/// The length of the bounding box diagonal of `points`.
pub fn diagonal(points: &[Vec3]) -> f32 {
    let (lo, hi) = points.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    (hi - lo).length()
}
