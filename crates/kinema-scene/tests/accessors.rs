//! Accessor decoding: sparse substitution, normalised integers, strides,
//! triangle strips and fans.

use base64::Engine;
use kinema_scene::{import_slice, ImportOptions};
use serde_json::json;

fn uri(bytes: &[u8]) -> String {
    format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(bytes))
}

fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

#[test]
fn sparse_strided_and_normalised_accessors() {
    // Positions interleaved with padding (stride 16), 4 vertices.
    let mut buf = Vec::new();
    for p in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]] {
        buf.extend(f32s(&p));
        buf.extend(f32s(&[9.0]));
    }
    // Sparse: replace vertex 2 with (0, 2, 0): u8 index at 64, value at 68.
    buf.extend([2u8, 0, 0, 0]);
    buf.extend(f32s(&[0.0, 2.0, 0.0]));
    // UVs as normalised u16 at 80: 4 x 2 x 2 bytes.
    for uv in [[0u16, 0], [65535, 0], [0, 65535], [32768, 32768]] {
        buf.extend(uv.iter().flat_map(|x| x.to_le_bytes()));
    }
    let doc = json!({
        "asset": {"version": "2.0"},
        "nodes": [{"mesh": 0}, {"mesh": 1}],
        "meshes": [
            {"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "mode": 5}]},
            {"primitives": [{"attributes": {"POSITION": 0}, "mode": 6}]}
        ],
        "buffers": [{"byteLength": buf.len(), "uri": uri(&buf)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 64, "byteStride": 16},
            {"buffer": 0, "byteOffset": 64, "byteLength": 4},
            {"buffer": 0, "byteOffset": 68, "byteLength": 12},
            {"buffer": 0, "byteOffset": 80, "byteLength": 16}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [1.0, 2.0, 0.0],
             "sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5121}, "values": {"bufferView": 2}}},
            {"bufferView": 3, "componentType": 5123, "normalized": true, "count": 4, "type": "VEC2"}
        ]
    });
    let bytes = serde_json::to_vec(&doc).expect("json");
    let scene = import_slice(&bytes, "sparse.gltf", None, &ImportOptions::default()).expect("imports");
    let strip = &scene.meshes[0].primitives[0];
    assert_eq!(strip.positions[2], glam::Vec3::new(0.0, 2.0, 0.0), "sparse value substituted");
    assert_eq!(strip.positions[3], glam::Vec3::new(1.0, 1.0, 0.0), "stride respected");
    assert_eq!(strip.uvs[1], glam::Vec2::new(1.0, 0.0));
    assert!((strip.uvs[3].x - 32768.0 / 65535.0).abs() < 1e-7);
    // Strip 0 1 2 3 -> (0 1 2), (2 1 3): winding kept consistent.
    assert_eq!(strip.indices, vec![[0, 1, 2], [2, 1, 3]]);
    let fan = &scene.meshes[1].primitives[0];
    assert_eq!(fan.indices, vec![[0, 1, 2], [0, 2, 3]]);
}
