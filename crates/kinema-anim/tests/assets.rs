//! The generated assets: committed bytes equal a fresh generation, and each
//! file has what it promises.

use kinema_anim::generated::assets;
use kinema_anim::{bake, AnimationSet, ClipSelection, MotionCounts, MotionPlan};
use kinema_scene::export::{read_kinema_extras, write_glb};
use kinema_scene::{import_slice, ImportOptions, Interpolation, Keyframes, Scene};
use std::collections::BTreeSet;
use std::path::PathBuf;

fn committed(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets").join(name)
}

fn import(bytes: &[u8]) -> Scene {
    import_slice(bytes, "generated.glb", None, &ImportOptions::default()).expect("generated asset imports")
}

#[test]
fn committed_assets_equal_a_fresh_generation() {
    for (name, scene) in assets() {
        let fresh = write_glb(&scene);
        let path = committed(name);
        let on_disk = std::fs::read(&path)
            .unwrap_or_else(|e| panic!("{}: {e}; run `cargo run -p kinema-anim --example gen_assets`", path.display()));
        assert!(on_disk == fresh, "{name} is stale; run `cargo run -p kinema-anim --example gen_assets`");
    }
}

#[test]
fn generated_assets_re_export_to_the_same_bytes() {
    for (name, scene) in assets() {
        let bytes = write_glb(&scene);
        let mut back = import(&bytes);
        let len = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
        let json: serde_json::Value = serde_json::from_slice(&bytes[20..20 + len]).unwrap();
        (back.spheres, back.planes) = read_kinema_extras(&json["scenes"][0]["extras"]);
        assert!(write_glb(&back) == bytes, "{name}: import -> export changed the bytes");
    }
}

fn depth(scene: &Scene, mut n: usize) -> usize {
    let mut d = 1;
    while let Some(p) = scene.nodes[n].parent {
        d += 1;
        n = p;
    }
    d
}

fn counts(scene: &Scene, clip: ClipSelection) -> MotionCounts {
    let anims = AnimationSet::new(scene).unwrap();
    MotionPlan::new(scene, &anims, clip).counts()
}

#[test]
fn interpolation_asset_covers_every_mode_and_property() {
    let scene = import(&write_glb(&kinema_anim::generated::interpolation_showcase()));
    let mut seen = BTreeSet::new();
    for c in &scene.clips {
        for ch in &c.channels {
            seen.insert((ch.sampler.interpolation.name(), ch.sampler.values.path()));
        }
    }
    for mode in [Interpolation::Step, Interpolation::Linear, Interpolation::CubicSpline] {
        for path in ["translation", "rotation", "scale", "weights"] {
            assert!(seen.contains(&(mode.name(), path)), "missing {} {path}", mode.name());
        }
    }
    for clip in 0..3 {
        assert_eq!(
            counts(&scene, ClipSelection::One(clip)),
            MotionCounts { r#static: 8, rigid: 3, skinned: 0, morphed: 1 }
        );
    }
    // STEP holds: at 1.5 s the STEP translation is the 1 s key.
    let anims = AnimationSet::new(&scene).unwrap();
    let baked = bake(&scene, &anims, ClipSelection::One(0), 1.5);
    let at_key = bake(&scene, &anims, ClipSelection::One(0), 1.0);
    assert_eq!(baked.meshes[0].primitives[0].positions, at_key.meshes[0].primitives[0].positions);
    let cubic = scene.clips[2].channels.iter().find(|c| matches!(c.sampler.values, Keyframes::Rotation(_))).unwrap();
    assert_eq!(cubic.sampler.values.len(), 3 * cubic.sampler.times.len());
}

#[test]
fn deep_hierarchy_is_at_least_64_levels() {
    let scene = import(&write_glb(&kinema_anim::generated::deep_hierarchy(72)));
    let deepest = (0..scene.nodes.len()).map(|n| depth(&scene, n)).max().unwrap();
    assert!(deepest >= 64, "{deepest}");
    let c = counts(&scene, ClipSelection::One(0));
    assert_eq!((c.r#static, c.skinned, c.morphed), (0, 0, 0));
    assert_eq!(c.rigid, scene.mesh_instances().len());
}

#[test]
fn many_joints_skin_has_over_100_joints() {
    let scene = import(&write_glb(&kinema_anim::generated::skinned_tube(128, 256, 12)));
    assert!(scene.skins[0].joints.len() >= 100);
    assert_eq!(counts(&scene, ClipSelection::One(0)), MotionCounts { r#static: 0, rigid: 0, skinned: 1, morphed: 0 });
    let p = &scene.meshes[0].primitives[0];
    let used: BTreeSet<u16> =
        p.joints.iter().zip(&p.weights).flat_map(|(j, w)| (0..4).filter(|&k| w[k] > 0.0).map(|k| j[k])).collect();
    assert!(used.len() >= 100, "{} joints carry weight", used.len());
}

#[test]
fn benchmark_tube_has_100k_vertices() {
    let scene = kinema_anim::generated::skinned_tube(128, 1249, 80);
    assert_eq!(scene.vertex_count(), 100_002);
}
