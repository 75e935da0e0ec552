//! The generated assets: committed bytes equal a fresh generation, each re-exports to the
//! same bytes, and the scenes have the size they promise. (What they animate is checked by
//! kinema-anim's `tests/assets.rs`.)

use kinema_scene::export::{read_kinema_extras, write_glb};
use kinema_scene::procedural::generated::{assets, deep_hierarchy, skinned_tube};
use kinema_scene::{import_slice, ImportOptions, Scene};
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
        let on_disk = std::fs::read(&path).unwrap_or_else(|e| {
            panic!("{}: {e}; run `cargo run -p kinema-scene --example gen_assets`", path.display())
        });
        assert!(on_disk == fresh, "{name} is stale; run `cargo run -p kinema-scene --example gen_assets`");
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

#[test]
fn deep_hierarchy_is_at_least_64_levels() {
    let scene = import(&write_glb(&deep_hierarchy(72)));
    let deepest = (0..scene.nodes.len()).map(|n| depth(&scene, n)).max().unwrap();
    assert!(deepest >= 64, "{deepest}");
}

#[test]
fn many_joints_skin_has_over_100_joints() {
    let scene = import(&write_glb(&skinned_tube(128, 256, 12)));
    assert!(scene.skins[0].joints.len() >= 100);
    let p = &scene.meshes[0].primitives[0];
    let used: BTreeSet<u16> =
        p.joints.iter().zip(&p.weights).flat_map(|(j, w)| (0..4).filter(|&k| w[k] > 0.0).map(|k| j[k])).collect();
    assert!(used.len() >= 100, "{} joints carry weight", used.len());
}

#[test]
fn benchmark_tube_has_100k_vertices() {
    let scene = skinned_tube(128, 1249, 80);
    assert_eq!(scene.vertex_count(), 100_002);
}
