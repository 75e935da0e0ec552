//! glTF/GLB import from arbitrary bytes: must return Ok or an ImportError,
//! never panic, hang or allocate past the (small) caps.
#![no_main]

use kinema_scene::{import_slice, ImportOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let options = ImportOptions { max_bytes: 64 << 20, max_keys: 1 << 20, max_nodes: 1 << 16, max_texels: 1 << 22 };
    if let Ok(scene) = import_slice(data, "fuzz.glb", None, &options) {
        // Whatever imports must be usable by the scene queries.
        let _ = scene.rest_bounds();
        let _ = scene.mesh_instances();
    }
});
