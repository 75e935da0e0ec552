//! EXT_mesh_gpu_instancing in the world: one BLAS, one TLAS instance per transform, moving
//! with its node; the hits are those of the same scene written as one node per instance.

use glam::{Quat, Vec3};
use kinema_scene::procedural::{box_mesh, SceneBuilder};
use kinema_scene::{Interpolation, Keyframes, Material, Scene};
use kinema_trace::{update_world, Animator, ClipSelection, Ray, Target, UpdatePolicy, World, WorldConfig};
use std::sync::Arc;

/// 24 boxes around a node that slides along x over 2 s: as GPU instances of that node
/// (`instanced`), or as 24 child nodes (not).
fn boxes(instanced: bool) -> Scene {
    let mut b = SceneBuilder::new("instanced boxes");
    let mat = b.material(Material::diffuse("clay", Vec3::new(0.8, 0.5, 0.3)));
    let mesh = b.mesh("box", box_mesh(Vec3::new(0.3, 0.2, 0.1)), Some(mat));
    let holder = b.node("holder", None, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    let places: Vec<(Vec3, Quat, Vec3)> = (0..24)
        .map(|i| {
            let a = i as f32 * 0.7;
            (
                Vec3::new(a.cos() * 3.0, (i % 4) as f32 * 0.6, a.sin() * 3.0),
                Quat::from_rotation_y(a),
                Vec3::splat(1.0 + 0.05 * i as f32),
            )
        })
        .collect();
    if instanced {
        b.scene.nodes[holder].mesh = Some(mesh);
        b.scene.nodes[holder].gpu_instances =
            places.iter().map(|&(t, r, s)| glam::Mat4::from_scale_rotation_translation(s, r, t)).collect();
    } else {
        for (i, &(t, r, s)) in places.iter().enumerate() {
            b.instance(&format!("box {i}"), Some(holder), mesh, t, r, s);
        }
    }
    let keys = Keyframes::Translation(vec![Vec3::ZERO, Vec3::new(2.0, 0.0, 0.5)]);
    b.clip("slide", vec![(holder, Interpolation::Linear, vec![0.0, 2.0], keys)]);
    b.finish()
}

fn world(scene: Scene) -> (Animator, World) {
    let a = Animator::new(Arc::new(scene), ClipSelection::One(0)).unwrap();
    let w = World::new(a.scene(), a.plan(), &WorldConfig::default()).unwrap();
    (a, w)
}

#[test]
fn gpu_instances_trace_as_separate_nodes_and_share_one_blas() {
    // Through the writer and the reader, as a file would come.
    let written = kinema_scene::export::write_glb(&boxes(true));
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gpu-instancing");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("boxes.glb");
    std::fs::write(&path, &written).unwrap();
    let file = kinema_scene::import_file(&path, &kinema_scene::ImportOptions::default()).unwrap();
    assert_eq!(file.nodes.iter().map(|n| n.gpu_instances.len()).sum::<usize>(), 24);
    let (mut ia, mut inst) = world(file);
    let (mut na, mut nodes) = world(boxes(false));
    let s = inst.blas_sharing();
    assert_eq!((s.instances, s.blases, s.shared), (24, 1, 1), "one BLAS, 24 TLAS instances");
    let mut hits = 0;
    for t in [0.0, 0.7, 1.9] {
        update_world(&mut ia, &mut inst, t, &UpdatePolicy::Refit, None);
        update_world(&mut na, &mut nodes, t, &UpdatePolicy::Refit, None);
        for i in 0..60 {
            for k in 0..60 {
                let o = Vec3::new(-5.0 + i as f32 * 0.2, 10.0, -5.0 + k as f32 * 0.2);
                let ray = Ray::new(o, Vec3::new(0.05, -1.0, 0.03));
                match (inst.intersect(&ray), nodes.intersect(&ray)) {
                    (None, None) => {}
                    (Some(a), Some(b)) => {
                        assert!((a.t - b.t).abs() <= 1e-4 * b.t, "at {t}: t {} vs {}", a.t, b.t);
                        let (Target::Triangle { inst: x, prim: p }, Target::Triangle { inst: y, prim: q }) =
                            (a.target, b.target)
                        else {
                            panic!("{a:?} vs {b:?}")
                        };
                        assert_eq!((x, p), (y, q), "instance k is node k's box, the same triangle");
                        hits += 1;
                    }
                    (a, b) => panic!("at {t}: {a:?} vs {b:?}"),
                }
            }
        }
    }
    assert!(hits > 300, "{hits} hits compared");
}

/// What gltfpack writes with `-mi` (tests/data/optimised/README.md): 30 boxes as one node's
/// instances trace as the 30 nodes of the source file, at the same distances.
#[test]
fn gltfpack_instancing_traces_as_its_source() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/optimised");
    let load =
        |name: &str| kinema_scene::import_file(&dir.join(name), &kinema_scene::ImportOptions::default()).unwrap();
    let packed = load("boxes.gltfpack-mi.glb");
    assert!(packed.extensions_used.iter().any(|e| e == "EXT_mesh_gpu_instancing"));
    assert_eq!(packed.nodes.iter().map(|n| n.gpu_instances.len()).sum::<usize>(), 30);
    // Baking writes each instance as a mesh of its own, where the instance is.
    let anims = kinema_anim::AnimationSet::new(&packed).unwrap();
    let baked = kinema_anim::bake(&packed, &anims, ClipSelection::All, 0.0);
    assert_eq!(baked.meshes.len(), 30);
    let (b, p) = (baked.rest_bounds(), packed.rest_bounds());
    assert!(b.min.abs_diff_eq(p.min, 1e-4) && b.max.abs_diff_eq(p.max, 1e-4), "{b:?} vs {p:?}");
    let (mut pa, mut pw) = world(packed);
    let (mut sa, mut sw) = world(load("boxes.gltf"));
    update_world(&mut pa, &mut pw, 0.0, &UpdatePolicy::Refit, None);
    update_world(&mut sa, &mut sw, 0.0, &UpdatePolicy::Refit, None);
    assert_eq!(pw.instance_count(), sw.instance_count());
    let (mut same, mut hits) = (0, 0);
    for i in 0..100 {
        for k in 0..100 {
            let o = Vec3::new(-5.0 + i as f32 * 0.1, 10.0, -5.0 + k as f32 * 0.1);
            let ray = Ray::new(o, Vec3::new(0.02, -1.0, 0.05));
            match (pw.intersect(&ray), sw.intersect(&ray)) {
                (None, None) => {}
                (Some(a), Some(b)) => {
                    hits += 1;
                    same += usize::from((a.t - b.t).abs() <= 1e-4 * b.t);
                }
                // gltfpack re-derives each transform in floats: a ray grazing an edge may miss
                // one and hit the other; counted below.
                _ => hits += 1,
            }
        }
    }
    assert!(hits > 500 && same * 1000 >= hits * 995, "{same} of {hits} hits at the same distance");
}
