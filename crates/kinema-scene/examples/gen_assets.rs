//! Regenerates the project-made animated assets, byte for byte.
//!
//! `cargo run -p kinema-scene --example gen_assets [DIR]` (DIR defaults to
//! the repository's `assets/`).

use std::path::PathBuf;

fn main() -> std::io::Result<()> {
    let dir = std::env::args_os()
        .nth(1)
        .map_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets"), PathBuf::from);
    for (path, bytes) in kinema_scene::procedural::generated::write_assets(&dir)? {
        println!("{bytes:>9} bytes  {}", path.display());
    }
    Ok(())
}
