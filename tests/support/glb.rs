//! Splitting a GLB into its JSON and binary chunk and joining them again, for tests that edit
//! files (std, serde_json and kinema-scene only, so test crates include it with `#[path]`).
#![allow(dead_code)]

use serde_json::Value;

/// A GLB's JSON and binary chunk (panics on a malformed GLB: test data only).
pub fn split(glb: &[u8]) -> (Value, Vec<u8>) {
    let u = |at: usize| u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
    let json_len = u(12);
    let json = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    let bin_at = 20 + json_len;
    let bin = glb[bin_at + 8..bin_at + 8 + u(bin_at)].to_vec();
    (json, bin)
}

/// A GLB of `json` and the binary chunk `bin` (padded to 4 bytes), written by the exporter's
/// container writer.
pub fn join(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut b = bin.to_vec();
    b.resize(b.len().next_multiple_of(4), 0);
    kinema_scene::export::glb(json, &b)
}
