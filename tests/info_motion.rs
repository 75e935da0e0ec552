//! `kinema info --json` reports motion classes per mesh instance.

mod support;

use support::*;

fn motion(path: &std::path::Path) -> [u64; 4] {
    let info = info_json(path);
    ["static", "rigid", "skinned", "morphed"].map(|k| info["motion"][k].as_u64().expect("motion count"))
}

#[test]
fn motion_counts_of_shared_assets() {
    let g = repo_root().join("tests/data/gltf");
    // [static, rigid, skinned, morphed]
    // BoxAnimated moves rigidly only: its inner box (nodes[2], under the
    // animated nodes[0]) is rigid; its outer box (nodes[3]) is never animated.
    assert_eq!(motion(&g.join("BoxAnimated/BoxAnimated.gltf")), [1, 1, 0, 0], "BoxAnimated: rigid, nothing deforms");
    assert_eq!(motion(&g.join("CesiumMan/CesiumMan.glb")), [0, 0, 1, 0], "CesiumMan: one skinned");
    assert_eq!(motion(&g.join("AnimatedMorphCube/AnimatedMorphCube.gltf")), [0, 0, 0, 1], "one morphed");
    assert_eq!(motion(&g.join("Fox/Fox.glb")), [0, 0, 1, 0]);
    if let Some(suzanne) = shared_bench("suzanne.glb") {
        assert_eq!(motion(&suzanne), [1, 0, 0, 0], "static only");
    }
}

#[test]
fn default_scene_motion_and_reasons() {
    let out = kinema(&["info", "--json"]);
    assert!(out.status.success());
    let info: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let m = &info["motion"];
    assert_eq!((m["static"].as_u64(), m["rigid"].as_u64(), m["skinned"].as_u64()), (Some(1), Some(4), Some(1)));
    let instances = info["instances"].as_array().expect("instances");
    assert!(instances.iter().all(|i| !i["reason"].as_str().unwrap_or("").is_empty()), "every class has a reason");
    let text = String::from_utf8_lossy(&kinema(&["info"]).stdout).into_owned();
    assert!(text.contains("motion     1 static, 4 rigid, 1 skinned, 0 morphed"), "{text}");
}

#[test]
fn material_features_of_the_showcase_and_the_default() {
    let showcase = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/materials.glb");
    let f = info_json(&showcase)["features"].clone();
    let n = |k: &str| f[k].as_u64().unwrap_or_else(|| panic!("features.{k}"));
    assert_eq!((n("normal_maps"), n("alpha_mask"), n("alpha_blend")), (1, 1, 1));
    assert_eq!((n("texture_transforms"), n("tangents"), n("vertex_colors")), (2, 3, 0));
    let text = String::from_utf8_lossy(&kinema(&["info", showcase.to_str().unwrap()]).stdout).into_owned();
    assert!(
        text.contains("features   normal maps 1, alpha MASK 1, alpha BLEND 1, texture transforms 2, tangents 3"),
        "{text}"
    );
    let default = String::from_utf8_lossy(&kinema(&["info"]).stdout).into_owned();
    assert!(default.contains("features   transmission 1\n"), "{default}");
}
