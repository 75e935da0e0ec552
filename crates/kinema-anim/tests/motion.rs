//! Motion classification of the shared assets and of built scenes.

mod common;

use kinema_anim::{AnimationSet, ClipSelection, Deformed, Motion, MotionCounts, MotionPlan};
use kinema_scene::Scene;

fn counts(scene: &Scene) -> MotionCounts {
    let anims = AnimationSet::new(scene).unwrap();
    MotionPlan::new(scene, &anims, ClipSelection::One(0)).counts()
}

#[test]
fn box_animated_is_rigid_only() {
    let c = counts(&common::load("BoxAnimated/BoxAnimated.gltf"));
    assert_eq!((c.skinned, c.morphed), (0, 0), "{c:?}");
    assert!(c.rigid >= 1, "{c:?}");
    let scene = common::load("BoxAnimated/BoxAnimated.gltf");
    let anims = AnimationSet::new(&scene).unwrap();
    let plan = MotionPlan::new(&scene, &anims, ClipSelection::All);
    assert!(Deformed::new(&scene, &plan).meshes.iter().all(Option::is_none));
}

#[test]
fn cesium_man_is_one_skinned() {
    let c = counts(&common::load("CesiumMan/CesiumMan.glb"));
    assert_eq!(c, MotionCounts { r#static: 0, rigid: 0, skinned: 1, morphed: 0 });
}

#[test]
fn animated_morph_cube_is_one_morphed() {
    let c = counts(&common::load("AnimatedMorphCube/AnimatedMorphCube.gltf"));
    assert_eq!(c, MotionCounts { r#static: 0, rigid: 0, skinned: 0, morphed: 1 });
}

#[test]
fn static_bench_mesh_is_static_only() {
    let Some(path) = common::shared_bench("suzanne.glb") else { return };
    let scene = kinema_scene::import_file(&path, &Default::default()).unwrap();
    let c = counts(&scene);
    assert_eq!((c.rigid, c.skinned, c.morphed), (0, 0, 0), "{c:?}");
    assert!(c.r#static >= 1);
    let anims = AnimationSet::new(&scene).unwrap();
    let plan = MotionPlan::new(&scene, &anims, ClipSelection::All);
    assert!(plan.instances.iter().all(|i| !i.posed_once && i.reason.contains("nothing animates")));
}

#[test]
fn every_shared_asset_classifies() {
    for rel in [
        "AnimatedTriangle/AnimatedTriangle.gltf",
        "SimpleSkin/SimpleSkin.gltf",
        "RiggedSimple/RiggedSimple.glb",
        "BoxAnimated/BoxAnimated.gltf",
        "SimpleMorph/SimpleMorph.gltf",
        "AnimatedMorphCube/AnimatedMorphCube.gltf",
        "RiggedFigure/RiggedFigure.glb",
        "MorphPrimitivesTest/MorphPrimitivesTest.gltf",
        "Fox/Fox.glb",
        "greenman/greenman.glb",
        "CesiumMan/CesiumMan.glb",
    ] {
        let scene = common::load(rel);
        let anims = AnimationSet::new(&scene).unwrap();
        let plan = MotionPlan::new(&scene, &anims, ClipSelection::All);
        assert_eq!(plan.instances.len(), scene.mesh_instances().len());
        for i in &plan.instances {
            assert!(!i.reason.is_empty());
            assert_eq!(plan.is_deforming(plan.instances.iter().position(|x| x == i).unwrap()), i.motion.is_deforming());
        }
        let c = plan.counts();
        let both = plan.instances.iter().filter(|i| i.motion == Motion::SkinnedMorphed).count();
        assert_eq!(c.r#static + c.rigid + c.skinned + c.morphed - both, plan.instances.len(), "{rel}");
    }
    let tri = common::load("AnimatedTriangle/AnimatedTriangle.gltf");
    assert_eq!(counts(&tri).rigid, 1);
}

#[test]
fn clips_by_name_index_and_all() {
    let scene = common::load("Fox/Fox.glb");
    let anims = AnimationSet::new(&scene).unwrap();
    assert_eq!(anims.find("Walk"), Some(1));
    assert_eq!(anims.find("2"), Some(2));
    assert_eq!(anims.find("Nope"), None);
    assert!((anims.duration(ClipSelection::One(1)) - 0.708).abs() < 1e-3);
    let longest = anims.clips.iter().map(|c| c.duration).fold(0.0, f32::max);
    assert_eq!(anims.duration(ClipSelection::All), longest);
    assert_eq!(anims.duration(ClipSelection::One(9)), 0.0);
    // All clips at once: the last clip driving a property wins.
    let mut all = kinema_anim::Pose::rest(&scene);
    let mut last = kinema_anim::Pose::rest(&scene);
    kinema_anim::evaluate(&scene, &anims, ClipSelection::All, 0.3, &mut all);
    kinema_anim::evaluate(&scene, &anims, ClipSelection::One(2), 0.3, &mut last);
    for t in &anims.clips[2].tracks {
        assert_eq!(all.local[t.node], last.local[t.node]);
    }
}

#[test]
fn skinned_mesh_with_still_joints_is_static_and_posed_once() {
    let scene = common::load("SimpleSkin/SimpleSkin.gltf");
    let anims = AnimationSet::new(&scene).unwrap();
    let none = ClipSelection::One(99);
    let plan = MotionPlan::new(&scene, &anims, none);
    let inst = &plan.instances[0];
    assert_eq!(inst.motion, Motion::Static);
    assert!(inst.posed_once && inst.skinned && inst.reason.contains("posed once"), "{inst:?}");
    assert_eq!(inst.space(), kinema_anim::Space::World);
    let mut pose = kinema_anim::Pose::rest(&scene);
    kinema_anim::evaluate(&scene, &anims, none, 0.0, &mut pose);
    let mut out = Deformed::new(&scene, &plan);
    kinema_anim::deform(&scene, &pose, &plan, &mut out);
    let reference = common::skinned_positions(&scene, inst.node, &[], 0.0);
    let got = &out.meshes[0].as_ref().unwrap().primitives[0].positions;
    for (r, g) in reference[0].iter().zip(got) {
        assert!((0..3).all(|a| (r[a] - f64::from(g[a])).abs() < 1e-5));
    }
}
