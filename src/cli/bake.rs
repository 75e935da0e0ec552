//! `kinema bake FILE --time T --out posed.glb [--clip C]`: the scene posed
//! at one time, written as a static glTF (one mesh per instance, world space).

use super::{load_scene, select_clip};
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
    /// Clip name or index, or `all`; the first clip when omitted.
    #[arg(long)]
    pub clip: Option<String>,
    /// Which of the file's scenes to read (default: the file's `scene`, else the first).
    #[arg(long, value_name = "N")]
    pub scene: Option<usize>,
    /// Write vertex data quantized (KHR_mesh_quantization): positions as 16-bit integers
    /// over each mesh's box, normals as bytes, texture coordinates in [0, 1] as 16-bit
    /// integers; about half the vertex bytes, positions within 1/65534 of the box.
    #[arg(long)]
    pub quantize: bool,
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
    let scene = load_scene(args.file.as_deref(), args.scene)?;
    let anims = AnimationSet::new(&scene).with_context(|| format!("{}: animations", scene.name))?;
    let clip = select_clip(&scene, args.clip.as_deref(), ClipSelection::One(0))?;
    let posed = bake(&scene, &anims, clip, args.time);
    if let Some(i) = non_finite_mesh(&posed) {
        anyhow::bail!(
            "{}: posed at t = {} s, mesh {i} has coordinates beyond the f32 range; nothing written",
            scene.name,
            args.time
        );
    }
    let options = kinema_scene::export::ExportOptions { quantize: args.quantize };
    let bytes = kinema_scene::export::write_glb_with(&posed, &options);
    std::fs::write(&args.out, &bytes).with_context(|| format!("cannot write {}", args.out.display()))?;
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
