//! Skin influences on import: every JOINTS_n/WEIGHTS_n set is read, weights are normalised
//! per vertex over all sets (warned about only when clearly off), unweighted vertices stay at
//! their bind position, and unpaired sets are reported.

mod support;

use kinema_scene::{import_slice, ImportOptions, Scene};
use serde_json::{json, Value};
use support::*;

/// The test triangle (3 vertices, skin of one joint: index 0) with WEIGHTS_0 replaced by
/// `w0` and, when given, a second set JOINTS_1 = 0 / WEIGHTS_1 = `w1`.
fn triangle_with_weights(w0: [[f32; 4]; 3], w1: Option<[[f32; 4]; 3]>) -> Value {
    let mut b = triangle_buffer();
    b.truncate(108);
    b.extend(f32_bytes(&w0.concat()));
    let mut doc = triangle_gltf();
    if let Some(w1) = w1 {
        let at = b.len();
        b.extend([0u8; 24]);
        b.extend(f32_bytes(&w1.concat()));
        let views = doc["bufferViews"].as_array_mut().expect("views");
        views.push(json!({"buffer": 0, "byteOffset": at, "byteLength": 24}));
        views.push(json!({"buffer": 0, "byteOffset": at + 24, "byteLength": 48}));
        let accessors = doc["accessors"].as_array_mut().expect("accessors");
        accessors.push(json!({"bufferView": 6, "componentType": 5123, "count": 3, "type": "VEC4"}));
        accessors.push(json!({"bufferView": 7, "componentType": 5126, "count": 3, "type": "VEC4"}));
        let attrs = &mut doc["meshes"][0]["primitives"][0]["attributes"];
        attrs["JOINTS_1"] = json!(6);
        attrs["WEIGHTS_1"] = json!(7);
    }
    set_buffer(&mut doc, &b);
    doc
}

fn import(doc: &Value) -> Scene {
    let bytes = serde_json::to_vec(doc).expect("json");
    import_slice(&bytes, "skin.gltf", None, &ImportOptions::default()).expect("imports")
}

fn skin_warnings(s: &Scene) -> Vec<&String> {
    s.warnings.iter().filter(|w| w.contains("skin weight") || w.contains("ignored")).collect()
}

#[test]
fn weights_are_normalised_every_time_but_warned_about_only_past_the_tolerance() {
    let near = [[0.9995, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.5, 0.5004, 0.0, 0.0]];
    let s = import(&triangle_with_weights(near, None));
    let w = &s.meshes[0].primitives[0].weights;
    for v in w {
        assert!((v.iter().sum::<f32>() - 1.0).abs() < 1e-6, "{v:?} not normalised");
    }
    assert!(skin_warnings(&s).is_empty(), "no warning within 2e-3: {:?}", s.warnings);
    let off = [[0.9, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.6, -0.1, 0.0, 0.0]];
    let s = import(&triangle_with_weights(off, None));
    let warned = skin_warnings(&s);
    assert!(warned.iter().any(|w| w.contains("2 vertices had skin weights not summing to 1")), "{warned:?}");
    assert!(warned.iter().any(|w| w.contains("negative skin weights")), "{warned:?}");
    assert_eq!(s.meshes[0].primitives[0].weights[2], [1.0, 0.0, 0.0, 0.0]);
}

#[test]
fn eight_influences_are_read_and_normalised_together() {
    let w0 = [[0.25, 0.25, 0.0, 0.0], [0.5, 0.0, 0.0, 0.0], [0.1, 0.1, 0.1, 0.1]];
    let w1 = [[0.25, 0.25, 0.0, 0.0], [0.25, 0.25, 0.0, 0.0], [0.2, 0.2, 0.1, 0.1]];
    let s = import(&triangle_with_weights(w0, Some(w1)));
    let p = &s.meshes[0].primitives[0];
    assert_eq!(p.extra_influences.len(), 1, "JOINTS_1/WEIGHTS_1 read");
    for v in 0..3 {
        let sum: f32 = p.influence_sets().map(|(_, w)| w[v].iter().sum::<f32>()).sum();
        assert!((sum - 1.0).abs() < 1e-6, "vertex {v}: {sum}");
    }
    // Each set alone sums to 0.5 (vertex 0): not a warning, the sets together sum to 1.
    assert!(skin_warnings(&s).is_empty(), "{:?}", s.warnings);
    assert_eq!(p.weights[0], [0.25, 0.25, 0.0, 0.0]);
}

#[test]
fn an_unweighted_vertex_keeps_zero_weights_and_is_reported() {
    let w0 = [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]];
    let s = import(&triangle_with_weights(w0, None));
    assert_eq!(s.meshes[0].primitives[0].weights[1], [0.0; 4]);
    let warned = skin_warnings(&s);
    assert!(
        warned.iter().any(|w| w.contains("1 vertices have no skin weight; they stay at their bind position")),
        "{warned:?}"
    );
}

#[test]
fn an_unpaired_influence_set_is_ignored_with_a_warning() {
    let w0 = [[1.0, 0.0, 0.0, 0.0]; 3];
    let mut doc = triangle_with_weights(w0, Some([[0.0; 4]; 3]));
    doc["meshes"][0]["primitives"][0]["attributes"].as_object_mut().expect("attrs").remove("WEIGHTS_1");
    let s = import(&doc);
    assert!(s.meshes[0].primitives[0].extra_influences.is_empty());
    assert!(skin_warnings(&s).iter().any(|w| w.contains("JOINTS_1 ignored")), "{:?}", s.warnings);
}
