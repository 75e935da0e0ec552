//! glTF/GLB import from arbitrary bytes: must return Ok or an ImportError
//! that is not an internal error (a caught panic), never panic, hang or
//! allocate past the (small) caps. Run with `-dict=dict/gltf.dict`.
#![no_main]

mod common;

use kinema_scene::import_slice;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    common::check(import_slice(data, "fuzz.glb", None, &common::options()));
});
