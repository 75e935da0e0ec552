//! Running the `kinema` binary from the CLI tests: a fresh scratch folder and one call.

use std::path::{Path, PathBuf};
use std::process::Command;

/// An empty folder `name` under the test target's temporary folder (emptied first).
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `kinema ARGS...` and returns what it did.
pub fn kinema(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_kinema")).args(args).output().expect("run kinema")
}
