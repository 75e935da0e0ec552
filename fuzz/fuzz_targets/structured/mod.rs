//! A structure-aware glTF generator for the `import_structured` fuzz target:
//! [`model::Doc`] is built by `arbitrary` from the fuzzer's bytes,
//! [`emit::emit`] turns it into JSON and one binary buffer, and [`to_gltf`]
//! and [`to_glb`] write the two file forms the importer reads.

pub mod emit;
pub mod layout;
pub mod model;
pub mod parts;

use emit::Emitted;

/// A .gltf: the buffer embedded as a base64 `data:` URI.
pub fn to_gltf(e: &Emitted) -> Vec<u8> {
    let mut json = e.json.clone();
    if let Some(buffer) = json.get_mut("buffers").and_then(|b| b.get_mut(0)) {
        buffer["uri"] = parts::data_uri("application/octet-stream", &e.bin).into();
    }
    serde_json::to_vec(&json).unwrap_or_default()
}

/// A .glb: 12-byte header, JSON chunk padded with spaces, BIN chunk (when there is a buffer).
pub fn to_glb(e: &Emitted) -> Vec<u8> {
    let mut json = serde_json::to_vec(&e.json).unwrap_or_default();
    json.resize(json.len().next_multiple_of(4), b' ');
    let has_bin = e.json.get("buffers").is_some();
    let bin_len = if has_bin { 8 + e.bin.len().next_multiple_of(4) } else { 0 };
    let total = 12 + 8 + json.len() + bin_len;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    if has_bin {
        let padded = e.bin.len().next_multiple_of(4);
        out.extend_from_slice(&(padded as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&e.bin);
        out.resize(total, 0);
    }
    out
}
