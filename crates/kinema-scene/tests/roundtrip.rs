//! Import -> export -> import gives back exactly the same scene, and the
//! writer is deterministic.

use kinema_scene::export::{read_kinema_extras, write_glb};
use kinema_scene::{import_file, import_slice, ImportOptions, Scene};
use std::path::PathBuf;

const ASSETS: &[&str] = &[
    "gltf/AnimatedTriangle/AnimatedTriangle.gltf",
    "gltf/SimpleSkin/SimpleSkin.gltf",
    "gltf/RiggedSimple/RiggedSimple.glb",
    "gltf/BoxAnimated/BoxAnimated.gltf",
    "gltf/SimpleMorph/SimpleMorph.gltf",
    "gltf/AnimatedMorphCube/AnimatedMorphCube.gltf",
    "gltf/RiggedFigure/RiggedFigure.glb",
    "gltf/MorphPrimitivesTest/MorphPrimitivesTest.gltf",
    "gltf/Fox/Fox.glb",
    "gltf/greenman/greenman.glb",
    "gltf/CesiumMan/CesiumMan.glb",
    "../bench/suzanne.glb",
];

fn shared(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets").join(rel)
}

/// Every field but the label and the import warnings, bit-exact: Debug
/// prints each f32 as the shortest decimal that reads back to its bits.
fn content(s: &Scene) -> String {
    let mut s = s.clone();
    s.name.clear();
    s.warnings.clear();
    format!("{s:?}")
}

fn reimport(scene: &Scene) -> Scene {
    let bytes = write_glb(scene);
    let mut back = import_slice(&bytes, "roundtrip.glb", None, &ImportOptions::default()).expect("exported GLB imports");
    // Spheres and planes travel in scene extras.
    let json = glb_json(&bytes);
    let extras = json["scenes"][0]["extras"].clone();
    let (spheres, planes) = read_kinema_extras(&extras);
    back.spheres = spheres;
    back.planes = planes;
    back
}

fn glb_json(bytes: &[u8]) -> serde_json::Value {
    let len = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
    serde_json::from_slice(&bytes[20..20 + len]).expect("JSON chunk")
}

fn first_difference(a: &str, b: &str) -> String {
    let i = a.bytes().zip(b.bytes()).position(|(x, y)| x != y).unwrap_or(a.len().min(b.len()));
    let lo = i.saturating_sub(200);
    format!("...{}\n  vs\n...{}", &a[lo..(i + 200).min(a.len())], &b[lo..(i + 200).min(b.len())])
}

#[test]
fn shared_assets_round_trip_exactly() {
    for rel in ASSETS {
        let scene = import_file(&shared(rel), &ImportOptions::default()).expect("shared asset imports");
        let back = reimport(&scene);
        let (a, b) = (content(&scene), content(&back));
        assert!(a == b, "{rel} changed in the round trip:\n{}", first_difference(&a, &b));
        assert_eq!(write_glb(&scene), write_glb(&back), "{rel}: second export differs");
    }
}

#[test]
fn default_scene_round_trips_exactly() {
    let scene = kinema_scene::procedural::default_scene();
    let once = reimport(&scene);
    let twice = reimport(&once);
    let (a, b) = (content(&once), content(&twice));
    assert!(a == b, "default scene changed:\n{}", first_difference(&a, &b));
    assert_eq!(once.spheres, scene.spheres);
    assert_eq!(once.planes, scene.planes);
    assert_eq!(once.materials, scene.materials);
    assert_eq!(once.lights, scene.lights);
    assert_eq!(once.cameras, scene.cameras);
}

#[test]
fn export_is_deterministic_and_well_formed() {
    let scene = kinema_scene::procedural::default_scene();
    let a = write_glb(&scene);
    assert_eq!(a, write_glb(&scene.clone()));
    assert_eq!(&a[0..4], b"glTF");
    assert_eq!(u32::from_le_bytes([a[8], a[9], a[10], a[11]]) as usize, a.len());
    assert_eq!(a.len() % 4, 0);
    let json = glb_json(&a);
    assert_eq!(json["asset"]["version"], "2.0");
}
