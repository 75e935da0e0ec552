//! Meshes with more than four joints per vertex (JOINTS_1/WEIGHTS_1, ...): a four-influence
//! mesh split into two sets poses exactly as the original, and eight genuine influences match
//! the f64 reference.

mod common;

use kinema_anim::{deform, evaluate, AnimationSet, ClipSelection, Deformed, MotionPlan, Pose};
use kinema_scene::{export::write_glb, import_slice, ImportOptions, Influences, Scene};

/// The scene written by Kinema's glTF writer and read back (so influence sets go through the
/// exporter and the importer's JOINTS_n reader and normalisation).
fn round_trip(scene: &Scene) -> Scene {
    import_slice(&write_glb(scene), &scene.name, None, &ImportOptions::default()).expect("round trip imports")
}

/// Every skinned primitive's four influences as two sets: the first two, then the last two.
fn split_in_two(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    for p in s.meshes.iter_mut().flat_map(|m| &mut m.primitives).filter(|p| !p.joints.is_empty()) {
        let (j, w) = (p.joints.clone(), p.weights.clone());
        p.joints = j.iter().map(|j| [j[0], j[1], 0, 0]).collect();
        p.weights = w.iter().map(|w| [w[0], w[1], 0.0, 0.0]).collect();
        let second = Influences {
            joints: j.iter().map(|j| [j[2], j[3], 0, 0]).collect(),
            weights: w.iter().map(|w| [w[2], w[3], 0.0, 0.0]).collect(),
        };
        p.extra_influences = vec![second];
    }
    s
}

/// Deformed positions and normals of every instance at `t` (clip 0).
fn posed(scene: &Scene, t: f32) -> Vec<(Vec<glam::Vec3>, Vec<glam::Vec3>)> {
    let anims = AnimationSet::new(scene).expect("clips");
    let plan = MotionPlan::new(scene, &anims, ClipSelection::One(0));
    let mut pose = Pose::rest(scene);
    let mut out = Deformed::new(scene, &plan);
    evaluate(scene, &anims, ClipSelection::One(0), t, &mut pose);
    deform(scene, &pose, &plan, &mut out);
    out.meshes.iter().flatten().flat_map(|m| &m.primitives).map(|p| (p.positions.clone(), p.normals.clone())).collect()
}

#[test]
fn a_mesh_split_into_two_influence_sets_poses_exactly_as_the_original() {
    for asset in ["CesiumMan/CesiumMan.glb", "Fox/Fox.glb", "RiggedFigure/RiggedFigure.glb"] {
        let original = round_trip(&common::load(asset));
        let split = round_trip(&split_in_two(&original));
        let sets: usize = split.meshes.iter().flat_map(|m| &m.primitives).map(|p| p.extra_influences.len()).sum();
        assert!(sets > 0, "{asset}: JOINTS_1/WEIGHTS_1 did not survive the round trip");
        let d = original.clips[0].duration;
        for t in [0.0, 0.31 * d, 0.77 * d, d] {
            let (a, b) = (posed(&original, t), posed(&split, t));
            assert_eq!(a.len(), b.len());
            assert!(!a.is_empty(), "{asset}: nothing deformed");
            for (k, (x, y)) in a.iter().zip(&b).enumerate() {
                assert!(x.0 == y.0, "{asset} t {t}: positions of primitive {k} differ");
                assert!(x.1 == y.1, "{asset} t {t}: normals of primitive {k} differ");
            }
        }
    }
}

/// CesiumMan with eight influences per vertex: its own four at 70 % and four other joints
/// (the next ones in the skin) at 30 %.
fn eight_influences(scene: &Scene) -> Scene {
    let joints = scene.skins[0].joints.len() as u16;
    let mut s = scene.clone();
    for p in s.meshes.iter_mut().flat_map(|m| &mut m.primitives).filter(|p| !p.joints.is_empty()) {
        let next = |j: u16, k: u16| (j + 1 + k) % joints;
        let second = Influences {
            joints: p.joints.iter().map(|j| [next(j[0], 0), next(j[1], 1), next(j[2], 2), next(j[3], 3)]).collect(),
            weights: p.weights.iter().map(|w| w.map(|x| 0.3 * x)).collect(),
        };
        p.weights.iter_mut().for_each(|w| *w = w.map(|x| 0.7 * x));
        p.extra_influences = vec![second];
    }
    s
}

#[test]
fn eight_influences_match_the_f64_reference() {
    let scene = round_trip(&eight_influences(&common::load("CesiumMan/CesiumMan.glb")));
    let anims = AnimationSet::new(&scene).expect("clips");
    let plan = MotionPlan::new(&scene, &anims, ClipSelection::One(0));
    let inst = plan.instances.iter().position(|i| i.skinned).expect("a skinned instance");
    let mut pose = Pose::rest(&scene);
    let mut out = Deformed::new(&scene, &plan);
    for t in [0.0f32, 0.4, 1.3] {
        evaluate(&scene, &anims, ClipSelection::One(0), t, &mut pose);
        deform(&scene, &pose, &plan, &mut out);
        let reference = common::skinned_positions(&scene, plan.instances[inst].node, &[0], f64::from(t));
        let all: Vec<[f64; 3]> = reference.iter().flatten().copied().collect();
        let size = common::diagonal(&all);
        let got = out.meshes[inst].as_ref().expect("buffers");
        let mut worst = 0.0f64;
        for (r, g) in reference.iter().flatten().zip(got.primitives.iter().flat_map(|p| &p.positions)) {
            let d = (0..3).map(|a| (r[a] - f64::from(g[a])).powi(2)).sum::<f64>().sqrt();
            worst = worst.max(d / size);
        }
        assert!(worst < 2e-6, "t {t}: relative error {worst:e}");
        // The second set matters: dropping it poses differently.
        let four_only: Vec<_> = common::skinned_positions(
            &common::load("CesiumMan/CesiumMan.glb"),
            plan.instances[inst].node,
            &[0],
            f64::from(t),
        );
        let moved = reference
            .iter()
            .flatten()
            .zip(four_only.iter().flatten())
            .any(|(a, b)| (0..3).any(|k| (a[k] - b[k]).abs() > 1e-3 * size));
        assert!(moved, "t {t}: the second influence set changed nothing");
    }
}
