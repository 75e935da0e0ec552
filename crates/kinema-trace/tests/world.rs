//! World structure and update policies on the default scene and a shared skinned asset.

use kinema_anim::{AnimationSet, MotionPlan};
use kinema_scene::{import_file, procedural::default_scene, ImportOptions, Scene};
use kinema_trace::{
    BlasAction, Camera, ClipSelection, Pipeline, Ray, Target, TraceError, UpdatePolicy, World, WorldConfig,
};
use std::path::Path;

fn cesium() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets/gltf/CesiumMan/CesiumMan.glb");
    import_file(&path, &ImportOptions::default()).unwrap()
}

#[test]
fn default_scene_shares_rigid_meshes_and_owns_deforming_ones() {
    let mut p = Pipeline::new(default_scene(), ClipSelection::One(0), &WorldConfig::default()).unwrap();
    // tentacle (own), box (shared by 4), torus, spheres.
    assert_eq!(p.world.blas_count(), 4);
    assert_eq!(p.world.instance_count(), 7);
    let s = p.update(0.3, &UpdatePolicy::Refit);
    let actions: Vec<_> = s.update.blas.iter().map(|b| (b.name.as_str(), b.action, b.deforming)).collect();
    assert_eq!(actions[0], ("tentacle #0", BlasAction::Rebuild, true));
    assert!(actions[1..].iter().all(|a| a.1 == BlasAction::Kept && !a.2), "{actions:?}");
    let s = p.update(0.4, &UpdatePolicy::Refit);
    assert_eq!((s.refits, s.rebuilds), (1, 0));
    assert!(s.total_ms() >= 0.0 && s.tlas_ms >= 0.0);
    let down = Ray::new(glam::Vec3::new(5.0, 3.0, 5.0), glam::Vec3::NEG_Y);
    assert!(matches!(p.world.intersect(&down).map(|h| h.target), Some(Target::Plane(0))));
    assert_eq!(p.world.lights().len(), 2);
}

#[test]
fn policies_decide_as_documented() {
    let run = |policy: UpdatePolicy, frames: u32| {
        let mut p = Pipeline::new(cesium(), ClipSelection::One(0), &WorldConfig::default()).unwrap();
        let _ = p.update(0.0, &policy);
        (1..=frames).map(|i| p.update(i as f32 * 0.05, &policy).rebuilds).sum::<u32>()
    };
    assert_eq!(run(UpdatePolicy::Rebuild, 8), 8);
    assert_eq!(run(UpdatePolicy::Refit, 8), 0);
    assert_eq!(run(UpdatePolicy::RefitRebuildEvery(4), 8), 2);
    assert_eq!(run(UpdatePolicy::SahThreshold(0.5), 8), 8, "a ratio below 1 rebuilds every frame");
    assert!(run(UpdatePolicy::Auto, 8) <= 8);
}

#[test]
fn auto_rebuilds_once_lost_time_exceeds_the_rebuild_cost() {
    let mut p = Pipeline::new(cesium(), ClipSelection::One(0), &WorldConfig::default()).unwrap();
    let _ = p.update(0.0, &UpdatePolicy::Auto);
    let mut rebuilt_at = None;
    for i in 1..40 {
        // Pretend tracing is very expensive: degradation costs a lot, so Auto rebuilds soon.
        p.world.record_trace_ms(1e4);
        let s = p.update(i as f32 * 0.05, &UpdatePolicy::Auto);
        if s.rebuilds > 0 {
            rebuilt_at = Some(i);
            break;
        }
        assert!(s.update.blas[0].lost_ms >= 0.0);
    }
    assert!(rebuilt_at.is_some(), "auto never rebuilt under a huge trace time");
}

#[test]
fn a_plan_for_another_scene_is_an_error() {
    let other = cesium();
    let anims = AnimationSet::new(&other).unwrap();
    let plan = MotionPlan::new(&other, &anims, ClipSelection::One(0));
    let err = World::new(&default_scene(), &plan, &WorldConfig::default()).unwrap_err();
    assert!(matches!(err, TraceError::PlanMismatch(_)), "{err}");
}

#[test]
fn scene_camera_follows_its_node() {
    let mut p = Pipeline::new(default_scene(), ClipSelection::One(0), &WorldConfig::default()).unwrap();
    let _ = p.update(0.0, &UpdatePolicy::Refit);
    let cam = p.scene_camera(0).unwrap();
    assert!((cam.position - glam::Vec3::new(0.0, 2.6, 7.5)).length() < 1e-4);
    let to_target = (cam.target - cam.position).normalize();
    let want = (glam::Vec3::new(0.0, 1.0, 0.0) - cam.position).normalize();
    assert!(to_target.dot(want) > 0.9999, "{to_target} vs {want}");
    assert!(p.scene_camera(5).is_none());
    let framed = Camera::frame(p.world.bounds(), 0.7, 1.0);
    assert!(framed.position.is_finite());
}
