//! Every input that once crashed a fuzz target, replayed: each must import
//! (or fail) without a panic. Files live in tests/fuzz-regressions/TARGET/.

use kinema_scene::{import_slice, ImportOptions, Problem};
use std::path::Path;

#[path = "fuzz_support/bvh.rs"]
mod fuzz_support;

fn inputs(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz-regressions").join(target);
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .map(|d| d.filter_map(Result::ok).map(|e| e.path()).collect::<Vec<_>>())
        .unwrap_or_default()
        .into_iter()
        .filter_map(|p| Some((p.file_name()?.to_string_lossy().into_owned(), std::fs::read(&p).ok()?)))
        .collect();
    out.sort();
    out
}

#[test]
fn import_crashers_no_longer_panic() {
    let cases = inputs("import_gltf");
    assert!(!cases.is_empty(), "regression inputs missing");
    for (name, bytes) in cases {
        let result =
            std::panic::catch_unwind(|| import_slice(&bytes, &name, None, &ImportOptions::default()).map(|_| ()));
        // The importer catches panics itself (Problem::Internal): that net must not be reached.
        match result {
            Err(_) => panic!("{name} panics the importer"),
            Ok(Err(e)) if matches!(e.problem, Problem::Internal(_)) => panic!("{name} reaches the panic net: {e}"),
            Ok(_) => {}
        }
    }
}

#[test]
fn bvh_crashers_no_longer_panic() {
    let cases = inputs("bvh");
    assert!(!cases.is_empty(), "regression inputs missing");
    for (name, bytes) in cases {
        assert!(std::panic::catch_unwind(|| fuzz_support::exercise(&bytes)).is_ok(), "{name} panics the BVH");
    }
}
