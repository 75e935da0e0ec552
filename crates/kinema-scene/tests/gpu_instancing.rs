//! EXT_mesh_gpu_instancing: instance transforms read from TRANSLATION, ROTATION and SCALE
//! accessors (any subset), written back by the exporter, and bad data refused naming the node.

#[path = "../../../tests/support/gltf_doc.rs"]
mod support;

use glam::{Mat4, Quat, Vec3};
use kinema_scene::{import_file, ImportOptions, Problem};
use serde_json::{json, Value};
use support::*;

const EXT: &str = "EXT_mesh_gpu_instancing";
const ELEMENT: &str = "nodes[0].extensions.EXT_mesh_gpu_instancing";

/// The one-triangle file, unskinned, its mesh drawn at three instances: translations,
/// rotations (the second a quarter turn about Y) and scales in accessors 6, 7 and 8.
fn instanced(edit: impl FnOnce(&mut Value, &mut Vec<u8>)) -> std::path::PathBuf {
    let mut doc = triangle_gltf();
    let mut buf = triangle_buffer();
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let parts: [(&[f32], &str); 3] = [
        (&[0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0, -3.0], "VEC3"),
        (&[0.0, 0.0, 0.0, 1.0, 0.0, h, 0.0, h, 0.0, 0.0, 0.0, 1.0], "VEC4"),
        (&[1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 1.0, 0.5, 1.0], "VEC3"),
    ];
    for (k, (values, ty)) in parts.iter().enumerate() {
        let offset = buf.len();
        buf.extend(f32_bytes(values));
        doc["bufferViews"]
            .as_array_mut()
            .unwrap()
            .push(json!({"buffer": 0, "byteOffset": offset, "byteLength": values.len() * 4}));
        doc["accessors"]
            .as_array_mut()
            .unwrap()
            .push(json!({"bufferView": 6 + k, "componentType": 5126, "count": 3, "type": ty}));
    }
    doc["nodes"][0] =
        json!({"mesh": 0, "extensions": {EXT: {"attributes": {"TRANSLATION": 6, "ROTATION": 7, "SCALE": 8}}}});
    doc["extensionsUsed"] = json!([EXT]);
    doc["extensionsRequired"] = json!([EXT]);
    edit(&mut doc, &mut buf);
    set_buffer(&mut doc, &buf);
    let dir = scratch(&format!("gpu-{}", std::process::id() ^ rand_name(&doc)));
    write_doc(&dir, "instanced.gltf", &doc)
}

/// A folder name per document, so parallel tests do not share files.
fn rand_name(doc: &Value) -> u32 {
    crc(doc.to_string().as_bytes())
}

fn crc(b: &[u8]) -> u32 {
    b.iter().fold(2_166_136_261u32, |h, &x| (h ^ u32::from(x)).wrapping_mul(16_777_619))
}

#[test]
fn instances_are_read_required_and_round_trip_through_the_writer() {
    let path = instanced(|_, _| {});
    let scene = import_file(&path, &ImportOptions::default()).expect("a required, supported extension");
    let got = &scene.nodes[0].gpu_instances;
    let want = [
        Mat4::IDENTITY,
        Mat4::from_scale_rotation_translation(
            Vec3::splat(2.0),
            Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
            Vec3::X * 5.0,
        ),
        Mat4::from_scale_rotation_translation(Vec3::new(1.0, 0.5, 1.0), Quat::IDENTITY, Vec3::Z * -3.0),
    ];
    assert_eq!(got.len(), 3);
    for (g, w) in got.iter().zip(&want) {
        assert!(g.abs_diff_eq(*w, 1e-6), "{g} vs {w}");
    }
    // Bounds cover every instance: the second (doubled, turned, at x = 5) reaches y = 2 and
    // z = -2 at x = 5, the third z = -3.
    let b = scene.rest_bounds();
    let want = kinema_scene::Bounds { min: Vec3::new(0.0, 0.0, -3.0), max: Vec3::new(5.0, 2.0, 0.0) };
    assert!(b.min.abs_diff_eq(want.min, 1e-5) && b.max.abs_diff_eq(want.max, 1e-5), "{b:?}");
    // The writer keeps them (as the extension) and the reader reads them back.
    let dir = scratch("gpu-roundtrip");
    let glb = dir.join("again.glb");
    std::fs::write(&glb, kinema_scene::export::write_glb(&scene)).unwrap();
    let again = import_file(&glb, &ImportOptions::default()).unwrap();
    assert!(again.extensions_used.iter().any(|e| e == EXT));
    for (g, w) in again.nodes[0].gpu_instances.iter().zip(got) {
        assert!(g.abs_diff_eq(*w, 1e-6), "{g} vs {w}");
    }
}

#[test]
fn any_subset_of_attributes_will_do() {
    let path = instanced(|doc, _| {
        doc["nodes"][0]["extensions"][EXT]["attributes"] = json!({"SCALE": 8});
    });
    let scene = import_file(&path, &ImportOptions::default()).unwrap();
    let s: Vec<Vec3> = scene.nodes[0].gpu_instances.iter().map(|m| m.to_scale_rotation_translation().0).collect();
    assert_eq!(s.len(), 3);
    assert!(s[2].abs_diff_eq(Vec3::new(1.0, 0.5, 1.0), 1e-6));
}

fn expect_error(path: &std::path::Path, element: &str, check: impl Fn(&Problem) -> bool) {
    let err = import_file(path, &ImportOptions::default()).expect_err("import must fail");
    assert_eq!(err.element, element, "{err}");
    assert!(check(&err.problem), "{err}");
    assert_eq!(err.to_string().lines().count(), 1);
}

#[test]
fn bad_instance_data_is_refused_naming_the_node() {
    let counts = instanced(|doc, _| doc["accessors"][8]["count"] = json!(2));
    expect_error(&counts, ELEMENT, |p| matches!(p, Problem::Invalid(m) if m.contains("has 3 instances, SCALE has 2")));
    let none = instanced(|doc, _| doc["nodes"][0]["extensions"][EXT] = json!({}));
    expect_error(&none, ELEMENT, |p| matches!(p, Problem::Invalid(m) if m.contains("attributes")));
    let empty = instanced(|doc, _| doc["nodes"][0]["extensions"][EXT]["attributes"] = json!({}));
    expect_error(&empty, ELEMENT, |p| matches!(p, Problem::Invalid(m) if m.contains("none of")));
    let word = instanced(|doc, _| doc["nodes"][0]["extensions"][EXT]["attributes"]["SCALE"] = json!("eight"));
    expect_error(&word, ELEMENT, |p| matches!(p, Problem::Invalid(m) if m.contains("SCALE is not an accessor")));
    let missing = instanced(|doc, _| doc["nodes"][0]["extensions"][EXT]["attributes"]["SCALE"] = json!(99));
    assert!(import_file(&missing, &ImportOptions::default()).is_err(), "an accessor that is not there");
    let nan = instanced(|_, buf| {
        let at = buf.len() - 36 - 48 - 36 + 12; // the second translation's x
        buf[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    });
    expect_error(&nan, "accessors[6]", |p| matches!(p, Problem::NonFinite(_)));
    let zero = instanced(|_, buf| {
        let at = buf.len() - 36 - 48; // the first rotation
        buf[at..at + 16].copy_from_slice(&f32_bytes(&[0.0; 4]));
    });
    expect_error(
        &zero,
        ELEMENT,
        |p| matches!(p, Problem::Invalid(m) if m.contains("instance 0: rotation has zero length")),
    );
    let vec2 = instanced(|doc, _| doc["accessors"][6]["type"] = json!("VEC2"));
    expect_error(&vec2, "accessors[6]", |p| matches!(p, Problem::Invalid(m) if m.contains("3 components")));
}

#[test]
fn a_skinned_or_meshless_node_ignores_the_extension_with_a_warning() {
    let skinned = instanced(|doc, _| doc["nodes"][0]["skin"] = json!(0));
    let scene = import_file(&skinned, &ImportOptions::default()).unwrap();
    assert!(scene.nodes[0].gpu_instances.is_empty());
    assert!(scene.warnings.iter().any(|w| w.contains(ELEMENT) && w.contains("skinned")), "{:?}", scene.warnings);
    let meshless = instanced(|doc, _| {
        let ext = doc["nodes"][0]["extensions"].clone();
        doc["nodes"][1]["extensions"] = ext;
    });
    let scene = import_file(&meshless, &ImportOptions::default()).unwrap();
    assert!(scene.warnings.iter().any(|w| w.contains("nodes[1]") && w.contains("no mesh")), "{:?}", scene.warnings);
}
