//! The generated assets (`kinema_scene::procedural::generated`) animate as they promise:
//! motion classes, interpolation modes, STEP holds. (Their bytes and sizes are checked by
//! kinema-scene's `tests/assets.rs`.)

use kinema_anim::{bake, AnimationSet, ClipSelection, MotionCounts, MotionPlan};
use kinema_scene::export::write_glb;
use kinema_scene::procedural::generated::{deep_hierarchy, interpolation_showcase, skinned_tube};
use kinema_scene::{import_slice, ImportOptions, Interpolation, Keyframes, Scene};
use std::collections::BTreeSet;

fn import(bytes: &[u8]) -> Scene {
    import_slice(bytes, "generated.glb", None, &ImportOptions::default()).expect("generated asset imports")
}

fn counts(scene: &Scene, clip: ClipSelection) -> MotionCounts {
    let anims = AnimationSet::new(scene).unwrap();
    MotionPlan::new(scene, &anims, clip).counts()
}

#[test]
fn interpolation_asset_covers_every_mode_and_property() {
    let scene = import(&write_glb(&interpolation_showcase()));
    let mut seen = BTreeSet::new();
    for c in &scene.clips {
        for ch in &c.channels {
            seen.insert((ch.sampler.interpolation.name(), ch.sampler.values.path()));
        }
    }
    for mode in [Interpolation::Step, Interpolation::Linear, Interpolation::CubicSpline] {
        for path in ["translation", "rotation", "scale", "weights"] {
            assert!(seen.contains(&(mode.name(), path)), "missing {} {path}", mode.name());
        }
    }
    for clip in 0..3 {
        assert_eq!(
            counts(&scene, ClipSelection::One(clip)),
            MotionCounts { r#static: 8, rigid: 3, skinned: 0, morphed: 1 }
        );
    }
    // STEP holds: at 1.5 s the STEP translation is the 1 s key.
    let anims = AnimationSet::new(&scene).unwrap();
    let baked = bake(&scene, &anims, ClipSelection::One(0), 1.5);
    let at_key = bake(&scene, &anims, ClipSelection::One(0), 1.0);
    assert_eq!(baked.meshes[0].primitives[0].positions, at_key.meshes[0].primitives[0].positions);
    let cubic = scene.clips[2].channels.iter().find(|c| matches!(c.sampler.values, Keyframes::Rotation(_))).unwrap();
    assert_eq!(cubic.sampler.values.len(), 3 * cubic.sampler.times.len());
}

#[test]
fn deep_hierarchy_moves_every_instance_rigidly() {
    let scene = import(&write_glb(&deep_hierarchy(72)));
    let c = counts(&scene, ClipSelection::One(0));
    assert_eq!((c.r#static, c.skinned, c.morphed), (0, 0, 0));
    assert_eq!(c.rigid, scene.mesh_instances().len());
}

#[test]
fn many_joints_tube_is_one_skinned_instance() {
    let scene = import(&write_glb(&skinned_tube(128, 256, 12)));
    assert_eq!(counts(&scene, ClipSelection::One(0)), MotionCounts { r#static: 0, rigid: 0, skinned: 1, morphed: 0 });
}
