//! Loading a scene from a file, or the embedded default.

use kinema_scene::{import_file, procedural, ImportOptions, Scene};
use std::path::Path;

/// Loads `file`, or the embedded default scene when `None`.
///
/// # Errors
/// The import error, naming the file, the glTF element and the problem.
pub fn load_scene(file: Option<&Path>) -> anyhow::Result<Scene> {
    match file {
        None => Ok(procedural::default_scene()),
        Some(path) => Ok(import_file(path, &ImportOptions::default())?),
    }
}
