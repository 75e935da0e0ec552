//! Morph weights and morphed vertices of SimpleMorph and AnimatedMorphCube.

mod common;

use kinema_anim::{deform, evaluate, AnimationSet, ClipSelection, Deformed, Motion, MotionPlan, Pose, Space};

fn weights_at(rel: &str, clip: ClipSelection, t: f32) -> Vec<f32> {
    let scene = common::load(rel);
    let anims = AnimationSet::new(&scene).unwrap();
    let mut pose = Pose::rest(&scene);
    evaluate(&scene, &anims, clip, t, &mut pose);
    pose.morph_weights[0].clone()
}

fn close(a: &[f32], b: &[f32]) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() < 1e-6, "{a:?} vs {b:?}");
    }
}

#[test]
fn simple_morph_weights_by_hand() {
    // Keys (from the file): 0 s (0, 0), 1 s (0, 1), 2 s (1, 1), 3 s (1, 0), 4 s (0, 0).
    let rel = "SimpleMorph/SimpleMorph.gltf";
    let one = ClipSelection::One(0);
    close(&weights_at(rel, one, 0.5), &[0.0, 0.5]);
    close(&weights_at(rel, one, 1.0), &[0.0, 1.0]);
    close(&weights_at(rel, one, 1.5), &[0.5, 1.0]);
    close(&weights_at(rel, one, 2.5), &[1.0, 0.5]);
    close(&weights_at(rel, one, 3.75), &[0.25, 0.0]);
    close(&weights_at(rel, one, 9.0), &[0.0, 0.0]);
    // No clip: the mesh's default weights (0.5, 0.5).
    close(&weights_at(rel, ClipSelection::One(7), 1.5), &[0.5, 0.5]);
}

#[test]
fn animated_morph_cube_weights_follow_the_sampler() {
    let rel = "AnimatedMorphCube/AnimatedMorphCube.gltf";
    let scene = common::load(rel);
    let sampler = &scene.clips[0].channels[0].sampler;
    for t in [0.0f32, 0.5, 0.51, 1.234, 2.0, 3.9, 4.19999, 5.0] {
        let reference: Vec<f32> = common::sample(sampler, f64::from(t)).iter().map(|&x| x as f32).collect();
        close(&weights_at(rel, ClipSelection::One(0), t), &reference);
    }
    // Rest: the mesh weights are (0, 0).
    close(&weights_at(rel, ClipSelection::One(3), 1.0), &[0.0, 0.0]);
}

/// Morphed positions and normals against base + sum w * delta in f64 (normals where the
/// file has them).
fn check_morphed_vertices(rel: &str, times: &[f32]) {
    let scene = common::load(rel);
    let anims = AnimationSet::new(&scene).unwrap();
    let plan = MotionPlan::new(&scene, &anims, ClipSelection::One(0));
    assert_eq!(plan.instances[0].motion, Motion::Morphed);
    assert_eq!(plan.instances[0].space(), Space::Object);
    let mut pose = Pose::rest(&scene);
    let mut out = Deformed::new(&scene, &plan);
    for &t in times {
        evaluate(&scene, &anims, ClipSelection::One(0), t, &mut pose);
        deform(&scene, &pose, &plan, &mut out);
        let w: Vec<f64> = common::sample(&scene.clips[0].channels[0].sampler, f64::from(t));
        let dm = out.meshes[0].as_ref().unwrap();
        for (p, got) in scene.meshes[0].primitives.iter().zip(&dm.primitives) {
            for v in 0..p.positions.len() {
                let mut pos = p.positions[v].to_array().map(f64::from);
                // A file without NORMAL is shaded flat (no vertex normals to morph).
                let mut nrm = p.normals.get(v).map_or([0.0; 3], |n| n.to_array().map(f64::from));
                for (k, target) in p.targets.iter().enumerate() {
                    for a in 0..3 {
                        if let Some(d) = target.positions.get(v) {
                            pos[a] += w[k] * f64::from(d[a]);
                        }
                        if let Some(d) = target.normals.get(v) {
                            nrm[a] += w[k] * f64::from(d[a]);
                        }
                    }
                }
                let len = nrm.iter().map(|x| x * x).sum::<f64>().sqrt();
                for a in 0..3 {
                    assert!((pos[a] - f64::from(got.positions[v][a])).abs() < 1e-5, "{rel} t {t} vertex {v}");
                    if len > 1e-6 {
                        assert!((nrm[a] / len - f64::from(got.normals[v][a])).abs() < 1e-4, "{rel} t {t} normal {v}");
                    }
                }
            }
        }
    }
}

#[test]
fn simple_morph_vertices() {
    check_morphed_vertices("SimpleMorph/SimpleMorph.gltf", &[0.0, 0.5, 1.5, 2.5, 3.75]);
}

#[test]
fn animated_morph_cube_vertices() {
    check_morphed_vertices("AnimatedMorphCube/AnimatedMorphCube.gltf", &[0.0, 0.8, 1.6, 2.9, 4.1]);
}

#[test]
fn static_nonzero_weights_are_posed_once() {
    // MorphPrimitivesTest: targets with constant mesh weights, no clip.
    let scene = common::load("MorphPrimitivesTest/MorphPrimitivesTest.gltf");
    let anims = AnimationSet::new(&scene).unwrap();
    let plan = MotionPlan::new(&scene, &anims, ClipSelection::One(0));
    let inst = plan.instances.iter().find(|i| scene.meshes[i.mesh].morph_target_count() > 0).unwrap();
    assert_eq!(inst.motion, Motion::Static);
    assert!(inst.posed_once && !plan.any_deforming(), "{inst:?}");
    let mut pose = Pose::rest(&scene);
    let mut out = Deformed::new(&scene, &plan);
    evaluate(&scene, &anims, ClipSelection::One(0), 0.0, &mut pose);
    deform(&scene, &pose, &plan, &mut out);
    let first = out.clone();
    // A later call leaves posed-once geometry untouched.
    pose.morph_weights.iter_mut().flatten().for_each(|w| *w = 0.0);
    deform(&scene, &pose, &plan, &mut out);
    assert_eq!(first, out);
}

/// Positions of instance `i`'s first primitive after posing: base + Σ w_k · target_k.
fn expected_positions(scene: &kinema_scene::Scene, mesh: usize, w: &[f32]) -> Vec<glam::Vec3> {
    let p = &scene.meshes[mesh].primitives[0];
    (0..p.positions.len())
        .map(|v| {
            p.targets
                .iter()
                .zip(w)
                .fold(p.positions[v], |acc, (t, &wk)| acc + t.positions.get(v).copied().unwrap_or_default() * wk)
        })
        .collect()
}

#[test]
fn weights_set_by_hand_replace_the_clip_and_make_a_static_mesh_deform() {
    use kinema_anim::Animator;
    let scene = std::sync::Arc::new(common::load("MorphPrimitivesTest/MorphPrimitivesTest.gltf"));
    let mut a = Animator::new(std::sync::Arc::clone(&scene), ClipSelection::One(0)).unwrap();
    let i = a.plan().instances.iter().position(|i| scene.meshes[i.mesh].morph_target_count() > 0).unwrap();
    let (node, mesh) = (a.plan().instances[i].node, a.plan().instances[i].mesh);
    let targets = scene.meshes[mesh].morph_target_count();
    assert!(!a.plan().is_deforming(i));
    // Setting weights makes the static mesh deform: the plan changes (worlds are remade).
    assert!(a.set_morph_weights(node, Some(vec![1.0; targets])).unwrap());
    assert_eq!(a.plan().instances[i].motion, Motion::Morphed);
    for w in [1.0, 0.25] {
        if w != 1.0 {
            assert!(!a.set_morph_weights(node, Some(vec![w; targets])).unwrap(), "new values keep the plan");
        }
        a.pose_at(0.0);
        let got = &a.deformed().meshes[i].as_ref().unwrap().primitives[0].positions;
        let want = expected_positions(&scene, mesh, &vec![w; targets]);
        assert!(got.iter().zip(&want).all(|(g, e)| (*g - *e).length() < 1e-5), "weight {w}");
        assert_eq!(a.morph_weights_set(node), Some(&vec![w; targets][..]));
    }
    // Handing them back restores the file's static classification.
    assert!(a.set_morph_weights(node, None).unwrap());
    assert_eq!(a.plan().instances[i].motion, Motion::Static);
    assert!(a.morph_weights_set(node).is_none());
    // On an animated morph the plan stays and the hand-set weights win over the clip.
    let simple = std::sync::Arc::new(common::load("SimpleMorph/SimpleMorph.gltf"));
    let mut b = Animator::new(std::sync::Arc::clone(&simple), ClipSelection::One(0)).unwrap();
    let node = b.plan().instances[0].node;
    assert!(!b.set_morph_weights(node, Some(vec![0.7, f32::NAN])).unwrap());
    b.pose_at(1.5);
    close(&b.pose().morph_weights[node], &[0.7, 0.0]);
}
