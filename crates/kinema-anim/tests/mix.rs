//! Several clips mixed, each at its own time cursor: a mix samples clip k at t + offset_k,
//! exactly as that clip alone at that time; clips left out of the mask leave their nodes at
//! rest; the motion plan follows the mask.

use glam::{Quat, Vec3};
use kinema_anim::{evaluate, evaluate_shifted, AnimationSet, Animator, ClipSelection, Motion, MotionPlan, Pose};
use kinema_scene::procedural::SceneBuilder;
use kinema_scene::{Interpolation, Keyframes, Scene};
use std::sync::Arc;

/// Node 0 slides along x under clip 0 (2 s), node 1 along y under clip 1 (4 s), node 2 along
/// z under clip 2 (1 s).
fn three_clips() -> Scene {
    let mut b = SceneBuilder::new("mix");
    for name in ["a", "b", "c"] {
        b.node(name, None, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    }
    for (k, (axis, dur)) in [(Vec3::X, 2.0), (Vec3::Y, 4.0), (Vec3::Z, 1.0)].into_iter().enumerate() {
        let keys = Keyframes::Translation(vec![Vec3::ZERO, axis * dur]);
        b.clip(&format!("clip {k}"), vec![(k, Interpolation::Linear, vec![0.0, dur], keys)]);
    }
    b.finish()
}

fn translation(pose: &Pose, node: usize) -> Vec3 {
    pose.world[node].w_axis.truncate()
}

#[test]
fn a_mix_samples_each_clip_at_its_own_cursor() {
    let scene = three_clips();
    let anims = AnimationSet::new(&scene).unwrap();
    let mut mixed = Pose::rest(&scene);
    let mix = ClipSelection::mix([0, 1]);
    assert!(mix.includes(0, 3) && mix.includes(1, 3) && !mix.includes(2, 3) && !mix.includes(5, 3));
    evaluate_shifted(&scene, &anims, mix, 0.5, &[0.25, 2.0], &mut mixed);
    for (node, clip, t) in [(0, 0, 0.75), (1, 1, 2.5)] {
        let mut alone = Pose::rest(&scene);
        evaluate(&scene, &anims, ClipSelection::One(clip), t, &mut alone);
        assert!((translation(&mixed, node) - translation(&alone, node)).length() < 1e-6, "node {node}");
    }
    assert_eq!(translation(&mixed, 2), Vec3::ZERO, "clip 2 is not in the mix");
    assert_eq!(anims.duration(mix), 4.0);
    let plan = MotionPlan::new(&scene, &anims, mix);
    assert_eq!(plan.moving_nodes, vec![true, true, false]);
    assert!(plan.instances.iter().all(|i| i.motion != Motion::Skinned));
    // Without offsets a mix of every clip is `All`.
    let (mut all, mut every) = (Pose::rest(&scene), Pose::rest(&scene));
    evaluate(&scene, &anims, ClipSelection::All, 0.6, &mut all);
    evaluate(&scene, &anims, ClipSelection::mix(0..3), 0.6, &mut every);
    assert_eq!(all.world, every.world);
}

#[test]
fn the_animator_shifts_a_clip_from_the_next_pose() {
    let scene = Arc::new(three_clips());
    let mut a = Animator::new(Arc::clone(&scene), ClipSelection::mix([1, 2])).unwrap();
    a.set_clip_offset(1, 1.5);
    a.set_clip_offset(7, 9.0); // no clip 7: ignored
    a.set_clip_offset(2, f32::NAN);
    assert_eq!((a.clip_offset(1), a.clip_offset(2), a.clip_offset(7)), (1.5, 0.0, 0.0));
    a.pose_at(1.0);
    assert!((translation(a.pose(), 1) - Vec3::Y * 2.5).length() < 1e-6);
    // Clip 2 lasts 1 s: in a mix it loops, so 1.0 s is its start again.
    assert!(translation(a.pose(), 2).length() < 1e-6, "{}", translation(a.pose(), 2));
    a.pose_at(1.25);
    assert!((translation(a.pose(), 2) - Vec3::Z * 0.25).length() < 1e-6);
    assert_eq!(translation(a.pose(), 0), Vec3::ZERO);
    // One clip alone ignores its shift, and a mix again takes it up.
    a.set_clip(ClipSelection::One(1)).unwrap();
    a.pose_at(0.5);
    assert!((translation(a.pose(), 1) - Vec3::Y * 0.5).length() < 1e-6);
    a.set_clip(ClipSelection::mix([1])).unwrap();
    a.pose_at(0.5);
    assert!((translation(a.pose(), 1) - Vec3::Y * 2.0).length() < 1e-6);
}
