//! Skinned vertex positions of the shared assets against the f64 reference.

mod common;

use kinema_anim::{bake, deform, evaluate, AnimationSet, ClipSelection, Deformed, Motion, MotionPlan, Pose};
use kinema_scene::Scene;

/// The largest distance between crate and reference positions, relative to
/// the reference's bounding-box diagonal, for each skinned instance.
fn worst_error(scene: &Scene, clip: usize, t: f32) -> f64 {
    let anims = AnimationSet::new(scene).expect("clips convert");
    let sel = ClipSelection::One(clip);
    let plan = MotionPlan::new(scene, &anims, sel);
    let mut pose = Pose::rest(scene);
    let mut out = Deformed::new(scene, &plan);
    // Evaluate another time first: buffers are reused, not stale.
    evaluate(scene, &anims, sel, t + 0.37, &mut pose);
    deform(scene, &pose, &plan, &mut out);
    evaluate(scene, &anims, sel, t, &mut pose);
    deform(scene, &pose, &plan, &mut out);
    let mut worst = 0.0f64;
    let mut checked = 0;
    for (i, inst) in plan.instances.iter().enumerate() {
        if !inst.skinned {
            continue;
        }
        let reference = common::skinned_positions(scene, inst.node, &[clip], f64::from(t));
        let all: Vec<[f64; 3]> = reference.iter().flatten().copied().collect();
        let size = common::diagonal(&all).max(1e-9);
        let got = out.meshes[i].as_ref().expect("skinned instances have buffers");
        for (rp, gp) in reference.iter().zip(&got.primitives) {
            assert_eq!(rp.len(), gp.positions.len());
            for (r, g) in rp.iter().zip(&gp.positions) {
                let d = (0..3).map(|a| (r[a] - f64::from(g[a])).powi(2)).sum::<f64>().sqrt();
                worst = worst.max(d / size);
            }
        }
        let normals = common::skinned_normals(scene, inst.node, &[clip], f64::from(t));
        for (rn, gp) in normals.iter().zip(&got.primitives) {
            for (v, (r, g)) in rn.iter().zip(&gp.normals).enumerate() {
                let d = (0..3).map(|a| (r[a] - f64::from(g[a])).powi(2)).sum::<f64>().sqrt();
                assert!(d < 1e-4, "{} t {t}: normal {v} {r:?} vs {g}", scene.name);
            }
        }
        checked += 1;
    }
    assert!(checked > 0, "{}: no skinned instance", scene.name);
    worst
}

fn check_asset(rel: &str, times: &[f32]) {
    let scene = common::load(rel);
    for clip in 0..scene.clips.len() {
        let d = scene.clips[clip].duration;
        for &t in times.iter().chain(&[d * 0.5, d, d + 1.0]) {
            let e = worst_error(&scene, clip, t);
            assert!(e < 2e-6, "{rel} clip {clip} t {t}: relative error {e:e}");
        }
    }
}

#[test]
fn simple_skin() {
    check_asset("SimpleSkin/SimpleSkin.gltf", &[0.0, 0.5, 1.25, 3.3]);
}

#[test]
fn rigged_simple() {
    check_asset("RiggedSimple/RiggedSimple.glb", &[0.0, 0.4, 1.0]);
}

#[test]
fn cesium_man() {
    check_asset("CesiumMan/CesiumMan.glb", &[0.0, 0.3, 1.1, 1.9]);
}

#[test]
fn fox_all_clips() {
    check_asset("Fox/Fox.glb", &[0.0, 0.2, 0.55]);
}

/// The largest distance between baked and reference positions relative to
/// the posed scene's size.
fn bake_error(rel: &str, clip: usize, t: f32) -> f64 {
    let scene = common::load(rel);
    let anims = AnimationSet::new(&scene).unwrap();
    let baked = bake(&scene, &anims, ClipSelection::One(clip), t);
    // What `kinema bake` writes reads back to the same positions.
    let bytes = kinema_scene::export::write_glb(&baked);
    let back = kinema_scene::import_slice(&bytes, "baked.glb", None, &Default::default()).expect("baked GLB imports");
    for (a, b) in baked.meshes.iter().zip(&back.meshes) {
        for (pa, pb) in a.primitives.iter().zip(&b.primitives) {
            assert_eq!(pa.positions, pb.positions);
        }
    }
    let instances = scene.mesh_instances();
    // A primitive without NORMAL is baked without (still shaded flat); one with keeps them.
    let source = instances.iter().flat_map(|i| &scene.meshes[i.mesh].primitives);
    for (s, b) in source.zip(baked.meshes.iter().flat_map(|m| &m.primitives)) {
        assert_eq!(b.normals.len(), if s.normals.is_empty() { 0 } else { b.positions.len() }, "{rel}");
    }
    assert_eq!(baked.meshes.len(), instances.len());
    let locals = common::locals(&scene, &[clip], f64::from(t));
    let mut reference: Vec<Vec<[f64; 3]>> = Vec::new();
    for inst in &instances {
        if inst.skin.is_some() {
            reference.extend(common::skinned_positions(&scene, inst.node, &[clip], f64::from(t)));
        } else {
            let w = common::world(&scene, &locals, inst.node);
            for p in &scene.meshes[inst.mesh].primitives {
                reference.push(p.positions.iter().map(|v| common::point(&w, v.to_array().map(f64::from))).collect());
            }
        }
    }
    let all: Vec<[f64; 3]> = reference.iter().flatten().copied().collect();
    let size = common::diagonal(&all).max(1e-9);
    let got: Vec<_> = baked.meshes.iter().flat_map(|m| &m.primitives).collect();
    assert_eq!(got.len(), reference.len());
    let mut worst = 0.0f64;
    for (r, g) in reference.iter().zip(got) {
        assert!(g.joints.is_empty() && g.targets.is_empty());
        for (r, g) in r.iter().zip(&g.positions) {
            let d = (0..3).map(|a| (r[a] - f64::from(g[a])).powi(2)).sum::<f64>().sqrt();
            worst = worst.max(d / size);
        }
    }
    worst
}

#[test]
fn bake_matches_the_reference_for_shared_skinned_assets() {
    for (rel, t) in [
        ("SimpleSkin/SimpleSkin.gltf", 1.7),
        ("RiggedSimple/RiggedSimple.glb", 0.9),
        ("RiggedFigure/RiggedFigure.glb", 0.6),
        ("CesiumMan/CesiumMan.glb", 1.3),
        ("Fox/Fox.glb", 2.1),
        ("greenman/greenman.glb", 0.4),
        ("BoxAnimated/BoxAnimated.gltf", 1.0),
    ] {
        let e = bake_error(rel, 0, t);
        assert!(e < 1e-4, "{rel}: bake off by {e:e} of the scene size");
    }
}

#[test]
fn skinned_instances_are_classified_skinned() {
    for rel in ["SimpleSkin/SimpleSkin.gltf", "RiggedSimple/RiggedSimple.glb", "CesiumMan/CesiumMan.glb", "Fox/Fox.glb"]
    {
        let scene = common::load(rel);
        let anims = AnimationSet::new(&scene).unwrap();
        let plan = MotionPlan::new(&scene, &anims, ClipSelection::One(0));
        assert!(plan.instances.iter().any(|i| i.motion == Motion::Skinned), "{rel}");
    }
}
