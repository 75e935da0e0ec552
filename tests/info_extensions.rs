//! `kinema info` lists every extension a file uses and what Kinema does with it.

mod support;

use serde_json::json;
use support::*;

#[test]
fn info_lists_every_used_extension_with_what_kinema_does() {
    let dir = scratch("info_extensions");
    let mut doc = triangle_gltf();
    doc["extensionsUsed"] =
        json!(["KHR_texture_transform", "KHR_materials_clearcoat", "KHR_animation_pointer", "VENDOR_made_up"]);
    let path = write_doc(&dir, "uses.gltf", &doc);
    let info = info_json(&path);
    let ext = info["extensions"].as_array().expect("extensions array");
    let row = |name: &str| ext.iter().find(|e| e["name"] == name).unwrap_or_else(|| panic!("{name} listed: {ext:?}"));
    assert_eq!(ext.len(), 4, "{ext:?}");
    assert_eq!(row("KHR_texture_transform")["use"], "read");
    assert!(row("KHR_texture_transform").get("why").is_none());
    assert_eq!(row("KHR_materials_clearcoat")["use"], "ignored");
    assert_eq!(row("KHR_materials_clearcoat")["why"], "lobe not modelled; the metallic-roughness base is used");
    assert_eq!(row("KHR_animation_pointer")["use"], "read");
    assert!(row("KHR_animation_pointer").get("why").is_none());
    assert_eq!(row("VENDOR_made_up")["why"], "unknown to Kinema");
    // The text report has one line per extension, in file order.
    let out = kinema(&["info", path.to_str().expect("utf-8")]);
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = text.lines().filter(|l| l.contains(" read") || l.contains(" ignored: ")).collect();
    assert_eq!(lines.len(), 4, "{text}");
    assert!(lines[0].starts_with("extensions KHR_texture_transform read"), "{text}");
    assert!(lines[3].trim_start().starts_with("VENDOR_made_up ignored: unknown to Kinema"), "{text}");
}

#[test]
fn a_quantised_file_reads_its_extensions_and_a_plain_one_has_none() {
    let info = info_json(&repo_root().join("tests/data/optimised/Fox.gltfpack.glb"));
    let names: Vec<(&str, &str)> = info["extensions"]
        .as_array()
        .expect("extensions")
        .iter()
        .map(|e| (e["name"].as_str().unwrap_or_default(), e["use"].as_str().unwrap_or_default()))
        .collect();
    assert_eq!(names, [("KHR_mesh_quantization", "read"), ("KHR_texture_transform", "read")]);
    let plain = info_json(&gltf_sample("Fox/Fox.glb"));
    assert_eq!(plain["extensions"], json!([]));
}

#[test]
fn info_names_the_scenes_and_reads_the_one_asked_for() {
    let dir = scratch("info_scenes");
    let mut doc = triangle_gltf();
    doc["nodes"].as_array_mut().expect("nodes").push(json!({"mesh": 0, "translation": [5.0, 0.0, 0.0]}));
    doc["scenes"] = json!([{"nodes": [0, 1]}, {"name": "second", "nodes": [2]}]);
    let path = write_doc(&dir, "two.gltf", &doc);
    let p = path.to_str().expect("utf-8");
    let out = kinema(&["info", p, "--scene", "1"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && text.contains("scenes     2 (reading 1; --scene N for another): 0: scene 0, 1: second"),
        "{text}"
    );
    let json_out = kinema(&["info", p, "--json", "--scene", "1"]);
    let info: serde_json::Value = serde_json::from_slice(&json_out.stdout).expect("json");
    assert_eq!((info["scene_index"].clone(), info["instances"].as_array().map(Vec::len)), (json!(1), Some(1)));
    for (args, want) in [
        (vec!["info", p, "--scene", "7"], "scenes: no scene 7 (the file has 2)"),
        (vec!["render", "--scene", "1", "-o", "x.png"], "the embedded default scene has one scene"),
    ] {
        let out = kinema(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(want) && err.lines().count() == 1, "{args:?}: {err}");
    }
}
