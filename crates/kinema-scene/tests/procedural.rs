//! Procedural scenes are well-formed and have the documented contents.

use kinema_scene::procedural::{default_scene, icosphere, instance_field, sphere_flake, torus, tube};
use kinema_scene::{Keyframes, LightKind, Primitive, Scene};

fn check_primitive(p: &Primitive) {
    let n = p.positions.len();
    assert!(p.indices.iter().flatten().all(|&i| (i as usize) < n), "index out of range");
    assert_eq!(p.normals.len(), n);
    assert!(p.normals.iter().all(|v| (v.length() - 1.0).abs() < 1e-4), "normals unit");
    assert!(p.uvs.is_empty() || p.uvs.len() == n);
    if !p.weights.is_empty() {
        assert_eq!(p.joints.len(), n);
        for w in &p.weights {
            assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5, "weights sum to 1: {w:?}");
        }
    }
}

fn check_scene(s: &Scene) {
    for m in &s.meshes {
        m.primitives.iter().for_each(check_primitive);
    }
    for (i, node) in s.nodes.iter().enumerate() {
        for &c in &node.children {
            assert_eq!(s.nodes[c].parent, Some(i));
        }
    }
    for clip in &s.clips {
        for ch in &clip.channels {
            assert!(ch.sampler.times.windows(2).all(|w| w[1] > w[0]));
            assert_eq!(ch.sampler.values.len(), ch.sampler.times.len());
        }
    }
    assert_eq!(s.nodes_parents_first().len(), s.nodes.len(), "every node reachable once");
}

#[test]
fn default_scene_has_every_kind_of_content() {
    let s = default_scene();
    check_scene(&s);
    assert_eq!(s.planes.len(), 1);
    assert_eq!(s.spheres.len(), 2);
    let glass = s.spheres.iter().filter_map(|sp| sp.material).any(|m| s.materials[m].transmission == 1.0);
    let mirror = s
        .spheres
        .iter()
        .filter_map(|sp| sp.material)
        .any(|m| s.materials[m].roughness == 0.0 && s.materials[m].metallic == 1.0);
    assert!(glass && mirror);
    assert_eq!(s.skins.len(), 1);
    assert_eq!(s.skins[0].joints.len(), 8);
    let instances = s.mesh_instances();
    let box_mesh = s.meshes.iter().position(|m| m.name.as_deref() == Some("box")).expect("box mesh");
    assert!(instances.iter().filter(|i| i.mesh == box_mesh).count() >= 3, "several instances of one mesh");
    assert!(instances.iter().any(|i| i.skin.is_some()));
    assert_eq!(s.clips.len(), 1);
    assert!((s.clips[0].duration - 4.0).abs() < 1e-6);
    let kinds: Vec<LightKind> = s.lights.iter().map(|l| l.kind).collect();
    assert!(kinds.contains(&LightKind::Point) && kinds.contains(&LightKind::Directional));
    assert_eq!(s.cameras.len(), 1);
    // The clip loops seamlessly: first and last rotation keys agree.
    for ch in &s.clips[0].channels {
        if let Keyframes::Rotation(q) = &ch.sampler.values {
            let (a, b) = (q[0], q[q.len() - 1]);
            assert!(a.dot(b).abs() > 0.9999, "loop seam at nodes[{}]", ch.node);
        }
    }
    let b = s.rest_bounds();
    assert!(!b.is_empty() && b.min.y >= -1e-6);
}

#[test]
fn sphere_flake_counts() {
    for (depth, count) in [(0, 1), (1, 10), (2, 91), (3, 820)] {
        let s = sphere_flake(depth);
        assert_eq!(s.spheres.len(), count, "depth {depth}");
        assert!(s.spheres.iter().all(|sp| sp.radius > 0.0 && sp.center.is_finite()));
    }
}

#[test]
fn instance_field_shares_one_mesh() {
    let s = instance_field(1000);
    check_scene(&s);
    assert_eq!(s.meshes.len(), 1);
    assert_eq!(s.mesh_instances().len(), 1000);
    assert_eq!(s.clips[0].channels.len(), 2000);
}

#[test]
fn shapes_are_closed() {
    // Every edge of a closed mesh is shared by exactly two triangles.
    for p in [icosphere(1.0, 2), torus(1.0, 0.3, 12, 8), tube(2.0, 0.3, 0.5, 6, 8)] {
        check_primitive(&p);
        let mut edges = std::collections::HashMap::new();
        for t in &p.indices {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        assert!(edges.values().all(|&c| c == 2), "open or non-manifold edge");
    }
    assert_eq!(icosphere(1.0, 2).indices.len(), 320);
}

#[test]
fn analytic_primitives_survive_export_and_import() {
    let s = default_scene();
    let bytes = kinema_scene::export::write_glb(&s);
    let back = kinema_scene::import_slice(&bytes, "default.glb", None, &kinema_scene::ImportOptions::default())
        .expect("own export imports");
    assert_eq!(back.spheres, s.spheres);
    assert_eq!(back.planes, s.planes);
}
