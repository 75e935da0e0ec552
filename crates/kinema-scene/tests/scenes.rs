//! A file with several scenes: the file's `scene` is read (else scene 0), `ImportOptions::scene`
//! picks another, and an index the file does not have is refused naming `scenes`.

#[path = "../../../tests/support/gltf_doc.rs"]
mod support;

use kinema_scene::{import_file, ImportOptions, Problem};
use serde_json::json;
use support::*;

/// The one-triangle file with a second scene holding another node with the mesh, unskinned,
/// 5 m along x; `default` is the file's `scene`. `tag` names the scratch folder, one per
/// call site: tests run in parallel, and a shared folder would be emptied under another test.
fn two_scenes(default: Option<usize>, tag: &str) -> std::path::PathBuf {
    let mut doc = triangle_gltf();
    doc["nodes"].as_array_mut().unwrap().push(json!({"mesh": 0, "translation": [5.0, 0.0, 0.0]}));
    doc["scenes"] = json!([{"nodes": [0, 1]}, {"name": "second", "nodes": [2]}]);
    match default {
        Some(d) => doc["scene"] = json!(d),
        None => {
            doc.as_object_mut().unwrap().remove("scene");
        }
    }
    let dir = scratch(&format!("scenes-{default:?}-{tag}"));
    write_doc(&dir, "two.gltf", &doc)
}

fn open(default: Option<usize>, pick: Option<usize>) -> Result<kinema_scene::Scene, kinema_scene::ImportError> {
    let file = two_scenes(default, &format!("{pick:?}"));
    import_file(&file, &ImportOptions { scene: pick, ..ImportOptions::default() })
}

#[test]
fn the_default_scene_is_read_unless_another_is_asked_for() {
    let s = open(None, None).unwrap();
    assert_eq!((s.roots.clone(), s.scene_index), (vec![0, 1], Some(0)), "no `scene`: the first");
    assert_eq!(s.scene_names, ["scene 0", "second"]);
    let s = open(Some(1), None).unwrap();
    assert_eq!((s.roots.clone(), s.scene_index), (vec![2], Some(1)), "the file's `scene`");
    assert_eq!(s.mesh_instances().len(), 1);
    assert!((s.rest_bounds().min.x - 5.0).abs() < 1e-6, "only the second scene's node");
    let s = open(Some(1), Some(0)).unwrap();
    assert_eq!((s.roots.clone(), s.scene_index), (vec![0, 1], Some(0)), "--scene overrides the file");
}

#[test]
fn a_missing_scene_is_refused_naming_scenes() {
    let err = open(None, Some(5)).unwrap_err();
    assert_eq!(err.element, "scenes");
    assert!(matches!(&err.problem, Problem::Invalid(m) if m == "no scene 5 (the file has 2)"), "{err}");
    assert_eq!(err.to_string().lines().count(), 1);
}
