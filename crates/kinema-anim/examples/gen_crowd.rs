//! Writes `assets/crowd.glb`: 16 copies of the embedded default scene's animated content (the
//! tentacle and its boxes), each from its own phase, as `kinema --crowd 16` lays them out;
//! byte for byte what the test in `tests/crowd.rs` regenerates.
//!
//! `cargo run -p kinema-anim --example gen_crowd [PATH]`

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args_os()
        .nth(1)
        .map_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/crowd.glb"), PathBuf::from);
    let scene = kinema_anim::crowd_asset(&kinema_scene::procedural::default_scene(), 16, 1)?;
    let bytes = kinema_scene::export::write_glb(&scene);
    std::fs::write(&path, &bytes)?;
    println!("{:>9} bytes  {}", bytes.len(), path.display());
    Ok(())
}
