//! Shared helpers for the root package's integration tests: the test data, the broken-file
//! builder of `gltf_doc.rs`, and runners for the `kinema` binary.
#![allow(dead_code)]

use serde_json::Value;
use std::path::Path;
use std::process::Output;

pub mod data;
pub mod gltf_doc;
#[allow(unused_imports)]
pub use data::*;
#[allow(unused_imports)]
pub use gltf_doc::*;

/// Runs the `kinema` binary with `args`.
pub fn kinema(args: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_kinema")).args(args).output().expect("run kinema")
}

/// Runs `kinema info --json FILE` and parses the JSON (panics on failure).
pub fn info_json(path: &Path) -> Value {
    let out = kinema(&["info", "--json", path.to_str().expect("utf-8 path")]);
    assert!(out.status.success(), "kinema info {} failed: {}", path.display(), String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("info JSON")
}
