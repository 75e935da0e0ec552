//! Structure-aware glTF import: the fuzzer's bytes build a glTF document
//! model (`structured::model::Doc`, via `arbitrary`) whose references are
//! mostly in range and whose buffer views hold data of the right kind, so
//! most inputs get past validation into the importer proper. Each document
//! is imported twice, as a .gltf with a base64 data: URI buffer and as a
//! .glb; both must give Ok or a non-internal ImportError.
//!
//! With `KINEMA_FUZZ_DUMP=DIR` set, each input's two files are written to
//! DIR/structured.gltf and DIR/structured.glb before importing (how run.sh
//! turns a crash artifact into files tests/fuzz_regressions.rs replays).
#![no_main]

mod common;
mod structured;

use kinema_scene::import_slice;
use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;

fn dump_dir() -> Option<&'static PathBuf> {
    static DIR: OnceLock<Option<PathBuf>> = OnceLock::new();
    DIR.get_or_init(|| std::env::var_os("KINEMA_FUZZ_DUMP").map(PathBuf::from)).as_ref()
}

fuzz_target!(|doc: structured::model::Doc| {
    let emitted = structured::emit::emit(&doc);
    let gltf = structured::to_gltf(&emitted);
    let glb = structured::to_glb(&emitted);
    if let Some(dir) = dump_dir() {
        let _ = std::fs::create_dir_all(dir);
        let _ = std::fs::write(dir.join("structured.gltf"), &gltf);
        let _ = std::fs::write(dir.join("structured.glb"), &glb);
    }
    common::check(import_slice(&gltf, "fuzz.gltf", None, &common::options()));
    common::check(import_slice(&glb, "fuzz.glb", None, &common::options()));
});
