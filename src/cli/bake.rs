//! `kinema bake FILE --time T --out posed.glb [--clip C]`: the scene posed
//! at one time, written as a static glTF (one mesh per instance, world space).

use super::load_scene;
use anyhow::Context;
use clap::Args;
use kinema_anim::{bake, AnimationSet, ClipSelection};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct BakeArgs {
    /// A .gltf or .glb file; the embedded default scene when omitted.
    pub file: Option<PathBuf>,
    /// Time in seconds into the clip (clamped to the clip's range).
    #[arg(long, default_value_t = 0.0)]
    pub time: f32,
    /// Output .glb path.
    #[arg(long)]
    pub out: PathBuf,
    /// Clip name or index; all clips together when omitted.
    #[arg(long)]
    pub clip: Option<String>,
}

/// Selects a clip by name or index, or all clips when `None`.
///
/// # Errors
/// When no clip has that name or index.
pub fn select_clip(scene: &kinema_scene::Scene, clip: Option<&str>) -> anyhow::Result<ClipSelection> {
    match clip {
        None => Ok(ClipSelection::All),
        Some(c) => {
            let names: Vec<&str> = scene.clips.iter().map(|c| c.name.as_str()).collect();
            let i = scene.find_clip(c).with_context(|| format!("{}: no clip {c:?} (clips: {names:?})", scene.name))?;
            Ok(ClipSelection::One(i))
        }
    }
}

/// The first mesh of `posed` with a non-finite position (a pose past f32's range), which no
/// importer would read back.
fn non_finite_mesh(posed: &kinema_scene::Scene) -> Option<usize> {
    posed.meshes.iter().position(|m| m.primitives.iter().any(|p| p.positions.iter().any(|v| !v.is_finite())))
}

/// Runs `kinema bake`.
///
/// # Errors
/// When the scene cannot be loaded, the pose overflows f32, or the output cannot be written.
pub fn run(args: &BakeArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(args.time.is_finite(), "--time must be a finite number of seconds");
    let scene = load_scene(args.file.as_deref())?;
    let anims = AnimationSet::new(&scene).with_context(|| format!("{}: animations", scene.name))?;
    let clip = select_clip(&scene, args.clip.as_deref())?;
    let posed = bake(&scene, &anims, clip, args.time);
    if let Some(i) = non_finite_mesh(&posed) {
        anyhow::bail!(
            "{}: posed at t = {} s, mesh {i} has coordinates beyond the f32 range; nothing written",
            scene.name,
            args.time
        );
    }
    let bytes = kinema_scene::export::write_glb(&posed);
    std::fs::write(&args.out, &bytes).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", args.out.display()))?;
    println!(
        "{}: {} meshes, {} triangles at t = {} s -> {} ({} bytes)",
        scene.name,
        posed.meshes.len(),
        posed.triangle_count(),
        args.time,
        args.out.display(),
        bytes.len()
    );
    Ok(ExitCode::SUCCESS)
}
