//! `kinema view`: command-line arguments of the interactive viewer.

use anyhow::bail;
use kinema_trace::RenderMode;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `kinema view`.
#[derive(clap::Args, Debug, Default)]
pub struct ViewArgs {
    /// glTF / GLB file to open (default: the embedded demo scene).
    pub file: Option<PathBuf>,
    /// Write a PNG of the whole window (panel and render) after --frames
    /// frames, then exit.
    #[arg(long, value_name = "PATH")]
    pub screenshot: Option<PathBuf>,
    /// Frames to play before exiting (default with --screenshot: 30).
    #[arg(long, value_name = "N")]
    pub frames: Option<u32>,
    /// Initial window size in logical pixels.
    #[arg(long, value_name = "WxH", default_value = "1280x800")]
    pub size: String,
    /// Initial render mode: whitted, path, normals, depth, barycentrics,
    /// instances or heatmap.
    #[arg(long, value_name = "MODE", value_parser = parse_mode)]
    pub mode: Option<RenderMode>,
    /// Samples per pixel per traced frame (default 1, at most 4096; the panel's slider covers
    /// the same range).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=i64::from(crate::view::MAX_SPP)))]
    pub spp: Option<u32>,
    /// Initial BVH update policy (refit, rotate, tsah[:K], async, partial[:B], rebuild, every:N,
    /// sah:R, auto, stale:N); the panel's menu changes it.
    #[arg(long)]
    pub policy: Option<kinema_trace::UpdatePolicy>,
    // The initial vertex storage; the panel's BVH section changes it.
    #[command(flatten)]
    pub vertices: crate::cli::VertexArgs,
    /// Initial overlay (as `kinema render --overlay`: bvh[:DEPTH|leaves], tlas:/blas:,
    /// rebuilt:blend|side, only:N, skeleton, nolegend); the panel's BVH section changes it.
    #[arg(long)]
    pub overlay: Option<kinema_trace::overlay::OverlaySpec>,
    #[command(flatten)]
    pub env: crate::cli::EnvArgs,
    #[command(flatten)]
    pub morph: crate::cli::MorphArgs,
    /// Clip to open on: a name or index, `all`, or several mixed as `A,B,...` (the panel's
    /// clip menu and mixer change it).
    #[arg(long)]
    pub clip: Option<String>,
    /// Shift clip CLIP by SECONDS against the playback time (its time cursor in a mix).
    #[arg(long, value_name = "CLIP=SECONDS", allow_hyphen_values = true)]
    pub clip_offset: Vec<String>,
    /// For tests: open PATH after half of --frames, as if dropped on the window.
    #[arg(long, value_name = "PATH", hide = true)]
    pub drop: Option<PathBuf>,
    /// Open on the first camera of a bookmarks file (saved by the viewer beside a scene as
    /// FILE.kinema.json).
    #[arg(long, value_name = "FILE.kinema.json")]
    pub camera_from: Option<PathBuf>,
    /// Which of the file's scenes to read (default: the file's `scene`, else the first; the
    /// panel switches between them).
    #[arg(long, value_name = "N")]
    pub scene: Option<usize>,
    /// Seed of the crowd's phases, clips and turns.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub crowd: crate::cli::crowd::CrowdArgs,
}

/// Runs the viewer.
///
/// # Errors
/// A malformed --size, no display, no GPU, a scene that fails to load.
pub fn run(args: &ViewArgs) -> anyhow::Result<ExitCode> {
    let size = if args.size.is_empty() { (1280, 800) } else { parse_size(&args.size)? };
    let frames = args.frames.or(args.screenshot.as_ref().map(|_| 30));
    let opts = crate::view::ViewOptions {
        file: args.file.clone(),
        screenshot: args.screenshot.clone(),
        frames,
        size,
        drop: args.drop.clone(),
        mode: args.mode,
        spp: args.spp,
        policy: args.policy,
        vertices: args.vertices.vertices,
        overlay: args.overlay,
        env: args.env.env.clone(),
        env_rotation: args.env.env_rotation,
        env_intensity: args.env.env_intensity,
        env_sampling: args.env.env_sampling.into(),
        morph: args.morph.clone(),
        clip: args.clip.clone(),
        clip_offset: args.clip_offset.clone(),
        open: crate::view::OpenWith { crowd: args.crowd.clone(), seed: args.seed, scene: args.scene },
        camera_from: args.camera_from.clone(),
    };
    crate::view::run(opts)?;
    Ok(ExitCode::SUCCESS)
}

fn parse_mode(s: &str) -> Result<RenderMode, String> {
    s.parse()
}

fn parse_size(s: &str) -> anyhow::Result<(u32, u32)> {
    let parsed = s.split_once(['x', 'X']).and_then(|(w, h)| Some((w.trim().parse().ok()?, h.trim().parse().ok()?)));
    match parsed {
        Some((w, h)) if (200..=8192).contains(&w) && (200..=8192).contains(&h) => Ok((w, h)),
        _ => bail!("--size must be WIDTHxHEIGHT with both in 200..=8192, got {s:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::parse_size;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("1280x800").ok(), Some((1280, 800)));
        assert!(parse_size("12x8").is_err());
        assert!(parse_size("wide").is_err());
    }
}
