//! What every import target checks: Ok, or an error that is not
//! [`Problem::Internal`] (a panic the importer caught: a bug).

use kinema_scene::{ImportError, ImportOptions, Problem, Scene};

/// Small caps, so that a hostile size is refused quickly instead of allocated.
pub fn options() -> ImportOptions {
    ImportOptions { max_bytes: 64 << 20, max_keys: 1 << 20, max_nodes: 1 << 16, max_texels: 1 << 22, scene: None }
}

/// Panics on an internal error; on success runs the scene queries that every importer result must support.
/// With `KINEMA_FUZZ_VERBOSE` set, each result is printed (how far inputs get).
pub fn check(result: Result<Scene, ImportError>) {
    static VERBOSE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    if *VERBOSE.get_or_init(|| std::env::var_os("KINEMA_FUZZ_VERBOSE").is_some()) {
        match &result {
            Ok(s) => {
                eprintln!("import: ok, {} nodes, {} meshes, {} clips", s.nodes.len(), s.meshes.len(), s.clips.len())
            }
            Err(e) => eprintln!("import: {e}"),
        }
    }
    match result {
        Ok(scene) => {
            let _ = scene.rest_bounds();
            let _ = scene.mesh_instances();
        }
        Err(e) if matches!(e.problem, Problem::Internal(_)) => panic!("importer caught a panic: {e}"),
        Err(_) => {}
    }
}
