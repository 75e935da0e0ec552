//! A tiny valid one-triangle glTF (skinned, animated) that tests break in one way each, and
//! helpers to write such documents (serde_json and base64 only, so every test crate of the
//! workspace can include this file with `#[path]`).
#![allow(dead_code)]

use base64::Engine;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// A fresh scratch folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

/// Little-endian bytes of f32s.
pub fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// The binary buffer of [`triangle_gltf`]: positions (36 B at 0), u16
/// indices (6 B at 36, padded to 44), key times (8 B at 44), rotation keys
/// (32 B at 52), joints u16x4 x3 (24 B at 84), weights f32x4 x3 (48 B at 108).
pub fn triangle_buffer() -> Vec<u8> {
    let mut b = f32_bytes(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    b.extend([0u16, 1, 2].iter().flat_map(|i| i.to_le_bytes()));
    b.extend([0u8; 2]);
    b.extend(f32_bytes(&[0.0, 1.0]));
    b.extend(f32_bytes(&[
        0.0,
        0.0,
        0.0,
        1.0,
        0.0,
        std::f32::consts::FRAC_1_SQRT_2,
        0.0,
        std::f32::consts::FRAC_1_SQRT_2,
    ]));
    b.extend([0u16, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0].iter().flat_map(|i| i.to_le_bytes()));
    b.extend(f32_bytes(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]));
    b
}

/// A data URI holding `bytes`.
pub fn data_uri(bytes: &[u8]) -> String {
    format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(bytes))
}

/// A valid one-triangle glTF with a skin, a rotation clip and normals
/// missing (so one warning is expected), as JSON that tests edit.
pub fn triangle_gltf() -> Value {
    let buf = triangle_buffer();
    json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0, "skin": 0}, {"name": "joint", "rotation": [0.0, 0.0, 0.0, 1.0]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 4, "WEIGHTS_0": 5}, "indices": 1}]}],
        "skins": [{"joints": [1]}],
        "animations": [{"channels": [{"sampler": 0, "target": {"node": 1, "path": "rotation"}}],
                        "samplers": [{"input": 2, "output": 3, "interpolation": "LINEAR"}]}],
        "buffers": [{"byteLength": buf.len(), "uri": data_uri(&buf)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6},
            {"buffer": 0, "byteOffset": 44, "byteLength": 8},
            {"buffer": 0, "byteOffset": 52, "byteLength": 32},
            {"buffer": 0, "byteOffset": 84, "byteLength": 24},
            {"buffer": 0, "byteOffset": 108, "byteLength": 48}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0.0], "max": [1.0]},
            {"bufferView": 3, "componentType": 5126, "count": 2, "type": "VEC4"},
            {"bufferView": 4, "componentType": 5123, "count": 3, "type": "VEC4"},
            {"bufferView": 5, "componentType": 5126, "count": 3, "type": "VEC4"}
        ]
    })
}

/// Replaces the buffer of a [`triangle_gltf`] document.
pub fn set_buffer(doc: &mut Value, bytes: &[u8]) {
    doc["buffers"][0] = json!({"byteLength": bytes.len(), "uri": data_uri(bytes)});
}

/// Writes `doc` as `name` in a scratch folder and returns the path.
pub fn write_doc(dir: &Path, name: &str, doc: &Value) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_vec_pretty(doc).expect("serialise")).expect("write test file");
    path
}
