//! Limits: deep hierarchies, huge clips and skins work in bounded time or
//! are refused with a message; nothing overflows the stack.

use glam::{Quat, Vec3};
use kinema_anim::{deform, evaluate, AnimationSet, ClipSelection, Deformed, MotionPlan, Pose};
use kinema_scene::procedural::{generated, SceneBuilder};
use kinema_scene::{export::write_glb, import_slice, ImportOptions, Interpolation, Keyframes, Problem, Scene};
use std::time::{Duration, Instant};

fn round_trip(scene: &Scene, options: &ImportOptions) -> Result<Scene, kinema_scene::ImportError> {
    import_slice(&write_glb(scene), &scene.name, None, options)
}

/// Evaluates and deforms every frame of a second at 30 fps.
fn play(scene: &Scene) -> Pose {
    let anims = AnimationSet::new(scene).expect("valid curves");
    let plan = MotionPlan::new(scene, &anims, ClipSelection::All);
    let mut pose = Pose::rest(scene);
    let mut deformed = Deformed::new(scene, &plan);
    for f in 0..30 {
        evaluate(scene, &anims, ClipSelection::All, f as f32 / 30.0, &mut pose);
        deform(scene, &pose, &plan, &mut deformed);
    }
    pose
}

#[test]
fn a_hierarchy_100k_levels_deep_does_not_overflow_the_stack() {
    let scene = round_trip(&generated::deep_hierarchy(100_000), &ImportOptions::default()).expect("imports");
    assert_eq!(scene.nodes_parents_first().len(), scene.nodes.len());
    let world = scene.rest_world_matrices();
    assert!(world.iter().all(|m| m.is_finite()));
    let pose = play(&scene);
    assert!(pose.world.iter().all(|m| m.is_finite()));
}

#[test]
fn node_count_over_the_cap_is_refused() {
    let scene = generated::deep_hierarchy(2000);
    let err = round_trip(&scene, &ImportOptions { max_nodes: 1000, ..Default::default() }).expect_err("over the cap");
    assert!(matches!(err.problem, Problem::TooLarge(_)), "{err}");
    assert_eq!(err.element, "nodes");
}

fn long_clip(keys: usize) -> Scene {
    let mut b = SceneBuilder::new("long clip");
    let n = b.node("mover", None, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    let times: Vec<f32> = (0..keys).map(|k| k as f32 * 1e-4).collect();
    let values: Vec<Vec3> = times.iter().map(|&t| Vec3::new(t.sin(), t, 0.0)).collect();
    b.clip("long", vec![(n, Interpolation::Linear, times, Keyframes::Translation(values))]);
    b.finish()
}

#[test]
fn a_clip_with_two_million_keys_plays_in_bounded_time() {
    let start = Instant::now();
    let scene = round_trip(&long_clip(2_000_000), &ImportOptions::default()).expect("imports");
    let pose = play(&scene);
    assert!(pose.world[0].is_finite());
    assert!(start.elapsed() < Duration::from_secs(60), "took {:?}", start.elapsed());
}

#[test]
fn a_clip_over_the_key_cap_is_refused() {
    let err = round_trip(&long_clip(5000), &ImportOptions { max_keys: 4096, ..Default::default() }).expect_err("cap");
    assert!(matches!(err.problem, Problem::TooLarge(ref m) if m.contains("5000 keys")), "{err}");
}

#[test]
fn a_skin_with_five_thousand_joints_works() {
    let scene = round_trip(&generated::skinned_tube(5000, 200, 8), &ImportOptions::default()).expect("imports");
    assert_eq!(scene.skins[0].joints.len(), 5000);
    let pose = play(&scene);
    assert!(pose.joint_matrices[0].iter().all(|m| m.is_finite()));
}

/// A node chain `depth` deep as glTF JSON (no meshes, no clips): the shape of the issue's
/// 2.8 MB, 100,000-deep file.
fn chain_json(depth: usize) -> Vec<u8> {
    let nodes: Vec<serde_json::Value> = (0..depth)
        .map(|i| if i + 1 < depth { serde_json::json!({ "children": [i + 1] }) } else { serde_json::json!({}) })
        .collect();
    serde_json::to_vec(&serde_json::json!({
        "asset": { "version": "2.0" }, "scene": 0, "scenes": [{ "nodes": [0] }], "nodes": nodes
    }))
    .expect("json")
}

/// Import and the motion plan (what `kinema info` and every other command do first), seconds:
/// the best of three runs.
fn import_and_plan_s(json: &[u8]) -> f64 {
    (0..3)
        .map(|_| {
            let t = Instant::now();
            let scene = import_slice(json, "chain.gltf", None, &ImportOptions::default()).expect("imports");
            let anims = AnimationSet::new(&scene).expect("no clips");
            let plan = MotionPlan::new(&scene, &anims, ClipSelection::All);
            assert_eq!(plan.moving_nodes.len(), scene.nodes.len());
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn import_time_grows_linearly_with_the_depth_of_a_node_chain() {
    // A ratio, not a wall-clock limit: ten times the depth must cost about ten times the time.
    // The motion plan walked every node's ancestors (quadratic: 100x here, 60 s at 100k).
    let small = import_and_plan_s(&chain_json(10_000));
    let large = import_and_plan_s(&chain_json(100_000));
    let ratio = large / small;
    assert!(ratio < 30.0, "10k deep: {small:.3} s, 100k deep: {large:.3} s, ratio {ratio:.1} (linear is ~10)");
}
