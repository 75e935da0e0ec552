//! Crowd worlds: a crowd of one is the scene itself, members of one phase share one BLAS, and
//! every member is its group's pose moved by its placement.

use glam::Vec3;
use kinema_anim::{CrowdClip, CrowdSpec};
use kinema_scene::{import_file, procedural::default_scene, ImportOptions, Scene};
use kinema_trace::{update_world, Animator, Camera, ClipSelection, Ray, Target, UpdatePolicy, World, WorldConfig};
use std::path::Path;
use std::sync::Arc;

fn fox() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/gltf/Fox/Fox.glb");
    import_file(&path, &ImportOptions::default()).unwrap()
}

fn crowd(scene: Scene, count: usize, phases: Option<u32>) -> (Animator, World) {
    let spec = CrowdSpec { count, clip: CrowdClip::One(0), phases, seed: 11 };
    let a = Animator::with_crowd(Arc::new(scene), spec).unwrap();
    let w = World::new(a.scene(), a.plan(), &WorldConfig::default()).unwrap();
    (a, w)
}

#[test]
fn a_crowd_of_one_traces_exactly_as_the_scene() {
    let scene = default_scene();
    let mut lone_a = Animator::new(Arc::new(scene.clone()), ClipSelection::One(0)).unwrap();
    let mut lone = World::new(lone_a.scene(), lone_a.plan(), &WorldConfig::default()).unwrap();
    let (mut one_a, mut one) = crowd(scene, 1, None);
    assert_eq!((one.blas_count(), one.instance_count()), (lone.blas_count(), lone.instance_count()));
    for t in [0.2, 1.1] {
        update_world(&mut lone_a, &mut lone, t, &UpdatePolicy::Refit, None);
        update_world(&mut one_a, &mut one, t, &UpdatePolicy::Refit, None);
        let rays = Camera::frame(lone.bounds(), 0.7, 1.5).rays(1.5);
        let mut hits = 0;
        for y in 0..30 {
            for x in 0..45 {
                let ray = rays.ray(glam::Vec2::new((x as f32 + 0.5) / 45.0, (y as f32 + 0.5) / 30.0), glam::Vec2::ZERO);
                let (a, b) = (lone.intersect(&ray), one.intersect(&ray));
                assert_eq!(a, b, "pixel {x},{y} at {t}");
                hits += usize::from(a.is_some());
            }
        }
        assert!(hits > 500, "the camera sees the scene ({hits} hits)");
    }
}

#[test]
fn members_of_one_phase_share_one_blas() {
    let (mut a, mut w) = crowd(fox(), 40, Some(4));
    let groups = a.plan().crowd.as_ref().unwrap().groups.len();
    let s = w.blas_sharing();
    assert_eq!((s.instances, s.deforming, s.deforming_instances), (40, groups, 40));
    assert_eq!(s.shared, groups, "every group has several members");
    let f = update_world(&mut a, &mut w, 0.5, &UpdatePolicy::Refit, None);
    assert_eq!(f.update.blas.len(), groups, "one deformation and one BLAS per group");
    let (_, own) = crowd(fox(), 40, None);
    let s = own.blas_sharing();
    assert_eq!((s.deforming, s.own, s.shared), (40, 40, 0), "distinct phases: a BLAS each");
    assert!(s.bytes_per_deforming_triangle() > 100.0 && s.bytes_per_deforming_triangle() < 1000.0);
}

#[test]
fn every_member_is_its_group_pose_moved_by_its_placement() {
    let scene = fox();
    let (mut a, mut w) = crowd(scene.clone(), 9, None);
    let t = 0.8;
    update_world(&mut a, &mut w, t, &UpdatePolicy::Rebuild, None);
    let layout = a.plan().crowd.clone().unwrap();
    let mut checked = 0;
    for (m, member) in layout.members.iter().enumerate() {
        let g = layout.groups[member.group];
        let mut lone_a = Animator::new(Arc::new(scene.clone()), ClipSelection::One(g.clip)).unwrap();
        let mut lone = World::new(lone_a.scene(), lone_a.plan(), &WorldConfig::default()).unwrap();
        update_world(&mut lone_a, &mut lone, g.time(a.anims(), t), &UpdatePolicy::Rebuild, None);
        let b = lone.bounds();
        // Rays straight down onto the lone fox, and the same rays moved onto the member.
        for i in 0..12 {
            for k in 0..12 {
                let x = b.min.x + (i as f32 + 0.5) / 12.0 * (b.max.x - b.min.x);
                let z = b.min.z + (k as f32 + 0.5) / 12.0 * (b.max.z - b.min.z);
                let ray = Ray::new(Vec3::new(x, b.max.y + 10.0, z), Vec3::NEG_Y);
                let Some(want) = lone.intersect(&ray) else { continue };
                let moved = Ray::new(
                    member.placement.transform_point3(ray.origin),
                    member.placement.transform_vector3(ray.dir),
                );
                let got = w.intersect(&moved).expect("the member is where its placement puts it");
                assert!(
                    (got.t - want.t).abs() <= 1e-4 * want.t.abs().max(1.0),
                    "member {m}: t {} vs {}",
                    got.t,
                    want.t
                );
                let (Target::Triangle { prim: p, inst }, Target::Triangle { prim: q, .. }) = (got.target, want.target)
                else {
                    panic!("member {m}: {:?} vs {:?}", got.target, want.target)
                };
                assert_eq!(inst as usize, m, "hit member {m}'s own instance");
                assert_eq!(p, q, "member {m}: the same triangle");
                checked += 1;
            }
        }
    }
    assert!(checked > 9 * 20, "{checked} rays checked");
    // The floor the crowd stands on (Fox has none of its own).
    let down = Ray::new(Vec3::new(1e4, 500.0, 1e4), Vec3::NEG_Y);
    assert!(matches!(w.intersect(&down).map(|h| h.target), Some(Target::Plane(0))));
}

#[test]
fn the_tlas_refits_while_its_cost_holds_and_rebuilds_past_the_limit() {
    let (mut a, mut w) = crowd(fox(), 30, None);
    let first = update_world(&mut a, &mut w, 0.0, &UpdatePolicy::Refit, None);
    let mut refits = 0;
    for f in 1..20 {
        let r = update_world(&mut a, &mut w, f as f32 * 0.05, &UpdatePolicy::Refit, None);
        assert!(r.update.tlas_sah_ratio <= kinema_trace::TLAS_REFIT_LIMIT || r.update.tlas_rebuilt);
        refits += usize::from(!r.update.tlas_rebuilt);
        w.tlas().validate(w.blases(), w.instances()).unwrap();
    }
    assert!(first.update.tlas_sah_ratio > 0.0);
    assert!(refits > 10, "foxes playing in place keep the TLAS refittable ({refits} refits)");
}
