//! World structure and update policies on the default scene and a shared skinned asset.

use kinema_anim::{AnimationSet, MotionPlan};
use kinema_scene::{import_file, procedural::default_scene, ImportOptions, Scene};
use kinema_trace::{
    update_world, Animator, BlasAction, Camera, ClipSelection, PartialBudget, Ray, Reason, Target, TraceCost,
    TraceError, UpdatePolicy, UpdateStats, World, WorldConfig,
};
use std::path::Path;
use std::sync::Arc;

fn cesium() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/gltf/CesiumMan/CesiumMan.glb");
    import_file(&path, &ImportOptions::default()).unwrap()
}

/// An animator and a world for `scene`'s first clip.
fn start(scene: Scene) -> (Animator, World) {
    let a = Animator::new(Arc::new(scene), ClipSelection::One(0)).unwrap();
    let w = World::new(a.scene(), a.plan(), &WorldConfig::default()).unwrap();
    (a, w)
}

#[test]
fn default_scene_shares_rigid_meshes_and_owns_deforming_ones() {
    let (mut a, mut w) = start(default_scene());
    // tentacle (own), box (shared by 4), torus, spheres.
    assert_eq!(w.blas_count(), 4);
    assert_eq!(w.instance_count(), 7);
    let s = update_world(&mut a, &mut w, 0.3, &UpdatePolicy::Refit, None);
    let actions: Vec<_> = s.update.blas.iter().map(|b| (&*b.name, b.action, b.deforming)).collect();
    assert_eq!(actions[0], ("tentacle #0", BlasAction::Rebuild, true));
    assert!(actions[1..].iter().all(|a| a.1 == BlasAction::Kept && !a.2), "{actions:?}");
    let s = update_world(&mut a, &mut w, 0.4, &UpdatePolicy::Refit, None);
    assert_eq!((s.refits(), s.rebuilds()), (1, 0));
    assert_eq!(s.update.blas[0].refits_since, 1);
    assert_eq!(s.total_ms(), s.animate_ms + s.deform_ms + s.blas_ms() + s.tlas_ms(), "nothing traced yet");
    let down = Ray::new(glam::Vec3::new(5.0, 3.0, 5.0), glam::Vec3::NEG_Y);
    assert!(matches!(w.intersect(&down).map(|h| h.target), Some(Target::Plane(0))));
    assert_eq!(w.lights().len(), 2);
}

/// Rebuilds over `frames` updates after the first, with `trace_ms` given to every update.
fn rebuilds(policy: UpdatePolicy, frames: u32, trace_ms: Option<f64>) -> u32 {
    let (mut a, mut w) = start(cesium());
    let _ = update_world(&mut a, &mut w, 0.0, &policy, None);
    (1..=frames).map(|i| update_world(&mut a, &mut w, i as f32 * 0.05, &policy, trace_ms).rebuilds()).sum()
}

#[test]
fn policies_decide_as_documented() {
    assert_eq!(rebuilds(UpdatePolicy::Rebuild, 8, None), 8);
    assert_eq!(rebuilds(UpdatePolicy::Refit, 8, None), 0);
    assert_eq!(rebuilds(UpdatePolicy::RefitRebuildEvery(4), 8, None), 2);
    assert_eq!(rebuilds(UpdatePolicy::SahThreshold(0.5), 8, None), 8, "a ratio below 1 rebuilds every frame");
    // Without trace times Auto is the documented SAH fallback, decision for decision.
    let fallback = UpdatePolicy::SahThreshold(kinema_trace::AUTO_FALLBACK);
    assert_eq!(rebuilds(UpdatePolicy::Auto, 30, None), rebuilds(fallback, 30, None));
    // Free tracing loses nothing to a degraded tree: Auto never rebuilds.
    assert_eq!(rebuilds(UpdatePolicy::Auto, 30, Some(0.0)), 0);
}

/// An animator and a world for `scene`'s first clip whose rebuilds are all made in the frame
/// (none in the background, so what the cost model decides shows at once).
fn start_in_frame(scene: Scene) -> (Animator, World) {
    let a = Animator::new(Arc::new(scene), ClipSelection::One(0)).unwrap();
    let config = WorldConfig { background_rebuilds: false, ..WorldConfig::default() };
    let w = World::new(a.scene(), a.plan(), &config).unwrap();
    (a, w)
}

#[test]
fn auto_accumulates_lost_time_and_rebuilds_once_it_exceeds_the_rebuild_cost() {
    let (mut a, mut w) = start_in_frame(cesium());
    let _ = update_world(&mut a, &mut w, 0.0, &UpdatePolicy::Auto, None);
    let trace = 1e4;
    let mut last = UpdateStats::default();
    for i in 1..40 {
        // Very expensive tracing: degradation costs a lot, so Auto rebuilds soon.
        let s = update_world(&mut a, &mut w, i as f32 * 0.05, &UpdatePolicy::Auto, Some(trace));
        let b = &s.update.blas[0];
        if s.rebuilds() > 0 {
            assert!(i > 1, "the first refit has no lost time to justify a rebuild");
            // A degraded tree was traced (there was time to lose), and the fresh tree starts
            // with nothing lost.
            assert!(last.blas[0].sah_ratio() > 1.0, "{:?}", last.blas[0]);
            assert!(b.action == BlasAction::Rebuild && b.lost_ms == 0.0 && b.refits_since == 0, "{b:?}");
            return;
        }
        // The loss added per frame is at most the whole trace time, times (1 - 1/ratio) of the
        // tree that was traced (none for a tree at or below its rebuilt cost).
        let before = last.blas.first().map_or(0.0, |r| r.lost_ms);
        let ratio = f64::from(last.blas.first().map_or(1.0, |r| r.sah_ratio()));
        let bound = trace * (1.0 - 1.0 / ratio).max(0.0);
        assert!(b.lost_ms >= before && b.lost_ms - before <= bound + 1e-9, "{} -> {}", before, b.lost_ms);
        last = s.update;
    }
    panic!("auto never rebuilt under a huge trace time");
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
    let (mut a, mut w) = start(default_scene());
    let _ = update_world(&mut a, &mut w, 0.0, &UpdatePolicy::Refit, None);
    let cam = Camera::from_scene(a.scene(), 0, &a.pose().world).unwrap();
    assert!((cam.position - glam::Vec3::new(0.0, 2.6, 7.5)).length() < 1e-4);
    let to_target = (cam.target - cam.position).normalize();
    let want = (glam::Vec3::new(0.0, 1.0, 0.0) - cam.position).normalize();
    assert!(to_target.dot(want) > 0.9999, "{to_target} vs {want}");
    assert!(Camera::from_scene(a.scene(), 5, &a.pose().world).is_none());
    assert_eq!(Camera::first_or_framing(a.scene(), &a.pose().world, w.bounds(), 1.0), cam);
    let framed = Camera::frame(w.bounds(), 0.7, 1.0);
    let b = w.bounds();
    assert!(framed.position.is_finite() && !b.is_empty());
    assert!((framed.target - b.center()).length() < 1e-4, "a framing camera looks at the box's centre");
}

/// `stale:3`: the tentacle's BLAS follows its mesh on every third update only, and between
/// those it is exactly the BLAS a refitting world had at the last update that took the pose.
#[test]
fn stale_policy_keeps_the_old_shape_between_refits() {
    let (mut sa, mut stale) = start(default_scene());
    let (mut ra, mut fresh) = start(default_scene());
    let mut actions = Vec::new();
    for f in 0..7 {
        let t = 0.2 + f as f32 * 0.15;
        let s = update_world(&mut sa, &mut stale, t, &UpdatePolicy::Stale(3), None);
        actions.push(s.update.blas[0].action);
        if s.update.blas[0].action != BlasAction::Stale {
            update_world(&mut ra, &mut fresh, t, &UpdatePolicy::Refit, None);
        }
        assert_eq!(stale.blases()[0].bounds(), fresh.blases()[0].bounds(), "frame {f}: the shape of the last refit");
        stale.blases()[0].validate().unwrap();
    }
    use BlasAction::{Rebuild, Refit, Stale};
    assert_eq!(actions, [Rebuild, Stale, Stale, Refit, Stale, Stale, Refit]);
    let moved = update_world(&mut ra, &mut fresh, 1.5, &UpdatePolicy::Refit, None);
    assert_eq!(moved.refits(), 1);
    assert_ne!(stale.blases()[0].bounds(), fresh.blases()[0].bounds(), "a refitting world has moved on");
}

/// `tsah:K`: the clip topology is built once over K poses, the first update refits it (no
/// rebuild, ever), every tree stays valid, and rays hit what a rebuilding world hits.
#[test]
fn clip_topology_is_built_once_then_refitted() {
    let (mut ta, mut tsah) = start(default_scene());
    let (mut ra, mut rebuilt) = start(default_scene());
    let policy = UpdatePolicy::TemporalSah(6);
    let stats = kinema_trace::prepare_policy(&mut tsah, &mut ta, &policy).expect("tsah prepares");
    assert_eq!((stats.blases, stats.poses), (1, 6), "the tentacle, over six poses");
    assert!(stats.ms > 0.0 && stats.sample_ms > 0.0);
    assert!(kinema_trace::prepare_policy(&mut tsah, &mut ta, &UpdatePolicy::Refit).is_none(), "nothing for refit");
    let rays: Vec<Ray> = (0..400)
        .map(|i| {
            let x = (i % 20) as f32 * 0.2 - 2.0;
            let y = (i / 20) as f32 * 0.15;
            Ray::new(glam::Vec3::new(x, y, 6.0), glam::Vec3::NEG_Z)
        })
        .collect();
    for f in 0..6 {
        let t = f as f32 * 0.37;
        let s = update_world(&mut ta, &mut tsah, t, &policy, None);
        assert_eq!(s.update.blas[0].action, BlasAction::Refit, "frame {f}: never a rebuild");
        update_world(&mut ra, &mut rebuilt, t, &UpdatePolicy::Rebuild, None);
        tsah.blases()[0].validate().unwrap();
        for r in &rays {
            let (a, b) = (tsah.intersect(r), rebuilt.intersect(r));
            assert_eq!(a.map(|h| (h.t.to_bits(), h.target)), b.map(|h| (h.t.to_bits(), h.target)), "frame {f}");
        }
    }
}

/// `partial:B`: after the first pose every update refits and rebuilds subtrees within the
/// budget (never the whole tree), its reason names what it rebuilt, the tree stays valid and
/// rays hit what a rebuilding world hits; with the whole BLAS as budget it does rebuild
/// subtrees on the moving tentacle.
#[test]
fn partial_rebuilds_stay_within_budget_and_change_no_hit() {
    let policy = UpdatePolicy::Partial(PartialBudget::Fraction(0.5));
    let (mut pa, mut partial) = start(default_scene());
    let (mut ra, mut rebuilt) = start(default_scene());
    let rays: Vec<Ray> = (0..400)
        .map(|i| Ray::new(glam::Vec3::new((i % 20) as f32 * 0.2 - 2.0, (i / 20) as f32 * 0.15, 6.0), glam::Vec3::NEG_Z))
        .collect();
    let mut rebuilt_subtrees = 0;
    for f in 0..12 {
        let t = f as f32 * 0.2;
        let s = update_world(&mut pa, &mut partial, t, &policy, None);
        let rec = &s.update.blas[0];
        if f == 0 {
            assert_eq!(rec.action, BlasAction::Rebuild, "the first pose is built");
        } else {
            assert_eq!(rec.action, BlasAction::Partial, "frame {f}");
            let Reason::Partial { subtrees, triangles, budget, .. } = rec.reason else { panic!("{:?}", rec.reason) };
            assert_eq!(budget as usize, rec.primitives / 2, "half the tentacle");
            assert!(triangles <= budget, "frame {f}: {:?}", rec.reason);
            rebuilt_subtrees += subtrees;
        }
        update_world(&mut ra, &mut rebuilt, t, &UpdatePolicy::Rebuild, None);
        partial.blases()[0].validate().unwrap();
        for r in &rays {
            let (a, b) = (partial.intersect(r), rebuilt.intersect(r));
            assert_eq!(a.map(|h| (h.t.to_bits(), h.target)), b.map(|h| (h.t.to_bits(), h.target)), "frame {f}");
        }
    }
    assert!(rebuilt_subtrees > 0, "the bending tentacle's subtrees grow and get rebuilt");
}

/// `async`: frames refit while a rebuild runs in the background; once it is done the next
/// update swaps it in (refitted to that pose), and every frame hits what a rebuild hits.
#[test]
fn background_rebuilds_are_swapped_in_and_change_no_hit() {
    let (mut aa, mut world) = start(default_scene());
    let (mut ra, mut rebuilt) = start(default_scene());
    let rays: Vec<Ray> = (0..300)
        .map(|i| Ray::new(glam::Vec3::new((i % 20) as f32 * 0.2 - 2.0, (i / 20) as f32 * 0.2, 6.0), glam::Vec3::NEG_Z))
        .collect();
    let mut actions = Vec::new();
    for f in 0..40 {
        let t = f as f32 * 0.05;
        let s = update_world(&mut aa, &mut world, t, &UpdatePolicy::Async, None);
        actions.push((s.update.blas[0].action, s.update.blas[0].reason));
        update_world(&mut ra, &mut rebuilt, t, &UpdatePolicy::Rebuild, None);
        world.blases()[0].validate().unwrap();
        for r in &rays {
            let (a, b) = (world.intersect(r), rebuilt.intersect(r));
            assert_eq!(a.map(|h| (h.t.to_bits(), h.target)), b.map(|h| (h.t.to_bits(), h.target)), "frame {f}");
        }
        if actions.iter().any(|a| a.0 == BlasAction::Swap) {
            break;
        }
        // Give the background thread time (a frame's trace would).
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert_eq!(actions[0].0, BlasAction::Rebuild, "the first pose is built: {actions:?}");
    assert!(matches!(actions[1].1, kinema_trace::Reason::BackgroundStart { started: true }), "{actions:?}");
    let swap = actions.iter().find(|a| a.0 == BlasAction::Swap).expect("a background rebuild was swapped in");
    assert!(matches!(swap.1, kinema_trace::Reason::Swapped { frames } if frames >= 1), "{actions:?}");
    assert!(actions.iter().all(|a| a.0 != BlasAction::Rebuild || a.1 == kinema_trace::Reason::FirstPose));
    // Built on one thread, the swapped-in tree refits (and rebuilds) in parallel as the
    // world's configuration says, like the tree it replaced.
    let threshold = world.config().build.parallel_threshold;
    assert_eq!(world.blases()[0].config().parallel_threshold, threshold);
    assert!(threshold > 0);
    // A clone has no rebuild in flight: it refits and starts its own.
    let mut copy = world.clone();
    let s = update_world(&mut aa, &mut copy, 1.0, &UpdatePolicy::Async, None);
    assert!(matches!(s.update.blas[0].reason, kinema_trace::Reason::BackgroundStart { .. }), "{:?}", s.update.blas[0]);
}

/// `World::trace_shares`: one fraction per BLAS, none negative, summing to at most 1 (the
/// TLAS keeps the rest); rays that meet nothing give zeros.
#[test]
fn trace_shares_attribute_traversal_work_to_blases() {
    let (mut a, mut w) = start(default_scene());
    let _ = update_world(&mut a, &mut w, 0.3, &UpdatePolicy::Refit, None);
    let camera = Camera::for_animator(&a, w.bounds(), 16.0 / 9.0);
    let shares = w.trace_shares(&kinema_trace::sample_rays(&camera, (160, 90), 4));
    assert_eq!(shares.len(), w.blas_count());
    assert!(shares.iter().all(|s| (0.0..=1.0).contains(s)), "{shares:?}");
    let sum: f64 = shares.iter().sum();
    // Small BLASes under a TLAS of seven instances: the TLAS's own nodes are much of the work
    // (measured: the four BLASes 0.37 of it).
    assert!(sum > 0.1 && sum <= 1.0 + 1e-9, "{shares:?}");
    assert!(shares[0] > 0.0, "the tentacle is in view: {shares:?}");
    let sky = vec![Ray::new(glam::Vec3::new(0.0, 50.0, 0.0), glam::Vec3::Y); 10];
    assert!(w.trace_shares(&sky).iter().all(|&s| s == 0.0));
    assert!(w.trace_shares(&[]).iter().all(|&s| s == 0.0));
}

/// `auto` charges each BLAS its measured share of the trace: a share of 0 loses nothing (no
/// rebuild ever, however long the trace), the whole trace on the tentacle rebuilds it.
#[test]
fn auto_rebuilds_by_the_measured_shares() {
    let rebuilds_with = |share: f64| {
        let (mut a, mut w) = start_in_frame(default_scene());
        let shares: Vec<f64> = (0..w.blas_count()).map(|i| if i == 0 { share } else { 0.0 }).collect();
        let trace = Some(TraceCost { ms: 1000.0, blas_shares: Some(&shares) });
        let mut n = 0;
        for f in 0..30 {
            let _ = a.pose_at(f as f32 * 0.1);
            let s =
                w.update_traced(a.deformed_groups(), a.poses(), &UpdatePolicy::Auto, if f == 0 { None } else { trace });
            n += u32::from(f > 0 && s.blas[0].action == BlasAction::Rebuild);
        }
        n
    };
    assert_eq!(rebuilds_with(0.0), 0);
    assert!(rebuilds_with(1.0) > 0);
}

/// `auto` on a mesh that flies apart, under a heavy trace: it rebuilds, on a background
/// thread when a rebuild takes long enough (and a core is free) or in the frame otherwise,
/// and every frame's tree is valid and hits what a rebuilding world hits.
#[test]
fn auto_rebuilds_a_flying_mesh_and_changes_no_hit() {
    use kinema_scene::procedural::stress::{stress_scene, StressKind};
    let scene = || stress_scene(StressKind::Explode, 20_000);
    let ((mut aa, mut world), (mut ra, mut rebuilt)) = (start(scene()), start(scene()));
    let prepared = kinema_trace::prepare_policy(&mut world, &mut aa, &UpdatePolicy::Auto).expect("auto prepares");
    assert_eq!(prepared.blases, 1);
    let rays: Vec<Ray> = (0..400)
        .map(|i| {
            let (x, y) = ((i % 20) as f32 * 0.4 - 4.0, (i / 20) as f32 * 0.4 - 4.0);
            Ray::new(glam::Vec3::new(x, y, 20.0), glam::Vec3::NEG_Z)
        })
        .collect();
    let (mut rebuilds, mut swapped) = (0, 0);
    // 40 frames, then more (at most 300) until a background rebuild has been swapped in: on a
    // loaded machine the background thread, at the lowest priority, may wait long.
    let mut f = 0;
    while f < 300 && (f < 40 || swapped == 0) {
        let t = f as f32 * 0.05;
        let s = update_world(&mut aa, &mut world, t, &UpdatePolicy::Auto, (f > 0).then_some(1e4));
        let b = &s.update.blas[0];
        rebuilds += u32::from(b.action == BlasAction::Rebuild);
        swapped += u32::from(matches!(b.reason, Reason::Swapped { .. }));
        update_world(&mut ra, &mut rebuilt, t, &UpdatePolicy::Rebuild, None);
        world.blases()[0].validate().unwrap();
        for r in &rays {
            let (x, y) = (world.intersect(r), rebuilt.intersect(r));
            assert_eq!(x.map(|h| (h.t.to_bits(), h.target)), y.map(|h| (h.t.to_bits(), h.target)), "frame {f}");
        }
        // Give a background rebuild time (a frame's trace would).
        std::thread::sleep(std::time::Duration::from_millis(if f < 40 { 10 } else { 30 }));
        f += 1;
    }
    assert!(rebuilds + swapped >= 2, "flying triangles need fresh trees: {rebuilds} + {swapped} swapped");
    // A 20k-triangle build takes milliseconds: past BACKGROUND_MIN_MS, so off the frame.
    assert!(swapped >= 1, "{rebuilds} rebuilt in the frame, none in the background");
    // Without background rebuilds the same clip rebuilds in the frame, and never swaps.
    let (mut aa, mut world) = start_in_frame(scene());
    kinema_trace::prepare_policy(&mut world, &mut aa, &UpdatePolicy::Auto).expect("auto prepares");
    let actions: Vec<(BlasAction, Reason)> = (0..12)
        .map(|f| {
            let s = update_world(&mut aa, &mut world, f as f32 * 0.05, &UpdatePolicy::Auto, (f > 0).then_some(1e4));
            (s.update.blas[0].action, s.update.blas[0].reason)
        })
        .collect();
    assert!(actions.iter().any(|a| a.0 == BlasAction::Rebuild), "{actions:?}");
    assert!(!actions.iter().any(|a| matches!(a.1, Reason::Swapped { .. })), "{actions:?}");
}
