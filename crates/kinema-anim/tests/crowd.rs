//! Crowds: the layout is deterministic and spaced, quantised phases share groups, and every
//! group is posed exactly as a lone scene playing its clip at its own time.

mod common;

use glam::Vec3;
use kinema_anim::{AnimError, AnimationSet, MotionPlan};
use kinema_anim::{Animator, ClipSelection, Crowd, CrowdClip, CrowdError, CrowdSpec, MAX_CROWD};
use std::sync::Arc;

fn fox() -> kinema_scene::Scene {
    common::load("Fox/Fox.glb")
}

fn spec(count: usize, phases: Option<u32>, seed: u64) -> CrowdSpec {
    CrowdSpec { count, clip: CrowdClip::One(0), phases, seed }
}

fn crowd_of(scene: &kinema_scene::Scene, spec: CrowdSpec) -> Result<Crowd, CrowdError> {
    let anims = AnimationSet::new(scene).unwrap();
    let sel = match spec.clip {
        CrowdClip::One(c) => ClipSelection::One(c),
        CrowdClip::Each => ClipSelection::All,
    };
    Crowd::new(scene, &anims, &MotionPlan::new(scene, &anims, sel), spec)
}

#[test]
fn layout_is_deterministic_spaced_and_starts_in_place() {
    let scene = fox();
    let a = crowd_of(&scene, spec(50, None, 3)).unwrap();
    assert_eq!(a, crowd_of(&scene, spec(50, None, 3)).unwrap(), "same seed, same crowd");
    let b = crowd_of(&scene, spec(50, None, 4)).unwrap();
    assert_ne!(a.groups, b.groups, "another seed, other phases");
    assert_eq!((a.members.len(), a.groups.len()), (50, 50), "a phase of its own each");
    assert_eq!(a.members[0].placement, glam::Mat4::IDENTITY);
    assert_eq!(a.groups[a.members[0].group].phase, 0.0);
    let duration = AnimationSet::new(&scene).unwrap().duration(ClipSelection::One(0));
    assert!(a.groups.iter().all(|g| g.clip == 0 && (0.0..duration).contains(&g.phase)));
    // Cells are a spacing apart (the pivot goes to its cell; turning does not move it).
    let cells: Vec<Vec3> = a.members.iter().map(|m| m.placement.transform_point3(a.pivot)).collect();
    for (i, p) in cells.iter().enumerate() {
        assert!((p.y - a.pivot.y).abs() < 1e-3, "on the floor plane");
        for q in &cells[..i] {
            assert!(p.distance(*q) >= a.spacing * 0.999, "members {i}: {p} too close to {q}");
        }
    }
    // The spacing covers the content's footprint over the clip (Fox is about 140 units long).
    assert!(a.spacing > 100.0 && a.spacing < 1000.0, "{}", a.spacing);
    assert!(a.copied.iter().all(|&c| c), "everything in Fox moves");
}

#[test]
fn quantised_phases_share_groups() {
    let scene = fox();
    let c = crowd_of(&scene, spec(1000, Some(8), 9)).unwrap();
    assert!(c.groups.len() <= 8 && c.groups.len() >= 6, "{} groups", c.groups.len());
    let duration = AnimationSet::new(&scene).unwrap().duration(ClipSelection::One(0));
    for g in &c.groups {
        let step = g.phase / duration * 8.0;
        assert!((step - step.round()).abs() < 1e-4, "phase {} is on a step of 1/8", g.phase);
    }
    assert_eq!(c.sharing_members(), 1000);
    assert_eq!(crowd_of(&scene, spec(10, Some(1), 9)).unwrap().groups.len(), 1, "one phase, one group");
}

#[test]
fn bad_crowds_are_refused_with_the_reason() {
    let scene = fox();
    assert_eq!(crowd_of(&scene, spec(0, None, 0)), Err(CrowdError::Count(0)));
    assert_eq!(crowd_of(&scene, spec(MAX_CROWD + 1, None, 0)), Err(CrowdError::Count(MAX_CROWD + 1)));
    assert_eq!(crowd_of(&scene, spec(5, Some(0), 0)), Err(CrowdError::Phases));
    let bad_clip = CrowdSpec { clip: CrowdClip::One(99), ..spec(5, None, 0) };
    assert_eq!(crowd_of(&scene, bad_clip), Err(CrowdError::NoClip(99, 3)));
    let mut still = fox();
    still.clips.clear();
    assert_eq!(crowd_of(&still, spec(5, None, 0)), Err(CrowdError::NothingMoves));
    let e = Animator::with_crowd(Arc::new(still), spec(5, None, 0)).unwrap_err();
    assert!(matches!(e, AnimError::Crowd(CrowdError::NothingMoves)));
    assert!(e.to_string().contains("no animated content"), "{e}");
}

#[test]
fn every_group_poses_as_a_lone_scene_at_its_own_time() {
    let scene = Arc::new(fox());
    for clip in [CrowdClip::One(1), CrowdClip::Each] {
        let mut crowd = Animator::with_crowd(Arc::clone(&scene), CrowdSpec { clip, ..spec(7, None, 5) }).unwrap();
        let layout = crowd.plan().crowd.clone().unwrap();
        assert_eq!(crowd.poses().len(), layout.groups.len());
        if clip == CrowdClip::Each {
            assert!(layout.groups.iter().any(|g| g.clip != layout.groups[0].clip), "members play other clips");
        }
        for t in [0.0, 0.37, 1.9] {
            crowd.pose_at(t);
            for (g, group) in layout.groups.iter().enumerate() {
                let mut lone = Animator::new(Arc::clone(&scene), ClipSelection::One(group.clip)).unwrap();
                lone.pose_at(group.time(crowd.anims(), t));
                assert_eq!(&crowd.poses()[g].world, &lone.pose().world, "{clip:?} group {g} at {t}");
                assert_eq!(&crowd.deformed_groups()[g], lone.deformed(), "{clip:?} group {g} at {t}");
            }
        }
    }
}

#[test]
fn a_group_time_wraps_into_its_clip() {
    let scene = fox();
    let anims = AnimationSet::new(&scene).unwrap();
    let d = anims.duration(ClipSelection::One(0));
    let g = kinema_anim::CrowdGroup { clip: 0, phase: 0.75 * d };
    assert!((g.time(&anims, 0.5 * d) - 0.25 * d).abs() < 1e-5);
    assert_eq!(kinema_anim::CrowdGroup { clip: 0, phase: 0.0 }.time(&anims, d), d, "phase 0 is the lone scene");
}

/// assets/crowd.glb is what `gen_crowd` makes today, byte for byte, and plays each member as
/// `--crowd 16 --seed 1` does (within the resampling of shifted phases at 30 keys a second).
#[test]
fn the_crowd_asset_is_current_and_plays_as_the_crowd() {
    let default = kinema_scene::procedural::default_scene();
    let made = kinema_anim::crowd_asset(&default, 16, 1).unwrap();
    let bytes = kinema_scene::export::write_glb(&made);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/crowd.glb");
    let committed = std::fs::read(&path).expect("assets/crowd.glb");
    assert!(bytes == committed, "assets/crowd.glb is stale: cargo run -p kinema-anim --example gen_crowd");
    let asset = kinema_scene::import_file(&path, &kinema_scene::ImportOptions::default()).unwrap();
    let mut played = Animator::new(Arc::new(asset), ClipSelection::One(0)).unwrap();
    let spec = CrowdSpec { count: 16, clip: CrowdClip::One(0), phases: None, seed: 1 };
    let mut crowd = Animator::with_crowd(Arc::new(default), spec).unwrap();
    let layout = crowd.plan().crowd.clone().unwrap();
    let skinned = crowd.plan().instances.iter().position(|i| i.skinned).expect("the tentacle");
    for t in [0.3, 1.7, 3.1] {
        played.pose_at(t);
        crowd.pose_at(t);
        // The asset's skinned instances, in node order, are the members in order.
        let mut members: Vec<(usize, Vec<Vec3>)> = played
            .plan()
            .instances
            .iter()
            .zip(&played.deformed().meshes)
            .filter(|(i, _)| i.skinned)
            .map(|(i, d)| (i.node, d.as_ref().unwrap().primitives.iter().flat_map(|p| p.positions.clone()).collect()))
            .collect();
        members.sort_by_key(|m| m.0);
        assert_eq!(members.len(), 16);
        for (m, (member, (_, got))) in layout.members.iter().zip(&members).enumerate() {
            let want = crowd.deformed_groups()[member.group].meshes[skinned].as_ref().unwrap();
            let want: Vec<Vec3> = want
                .primitives
                .iter()
                .flat_map(|p| &p.positions)
                .map(|&p| member.placement.transform_point3(p))
                .collect();
            let (lo, hi) = want.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(a, b), &p| (a.min(p), b.max(p)));
            let size = (hi - lo).max_element();
            let err = got.iter().zip(&want).map(|(a, b)| a.distance(*b)).fold(0.0, f32::max);
            let tol = if layout.groups[member.group].phase == 0.0 { 1e-4 } else { 0.02 };
            assert!(err <= tol * size, "member {m} at {t}: off by {err} of {size}");
        }
    }
}
