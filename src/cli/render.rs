//! `kinema render [FILE] --out PATH ...`: PNGs of a scene at a time or over a frame range,
//! with the frame-time breakdown printed at the end.

use super::{load_scene, parse_size};
use anyhow::{bail, Context};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use kinema_trace::{
    ClipSelection, Display, Film, FrameStats, Pipeline, Preset, RenderMode, RenderSettings, StatsSummary, ToneMap,
    UpdatePolicy, WorldConfig,
};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// A .gltf or .glb file; the embedded default scene when omitted.
    pub file: Option<PathBuf>,
    /// Output PNG. A frame range writes OUT_0000.png, OUT_0001.png, ... (numbered by frame).
    #[arg(long, short)]
    pub out: PathBuf,
    /// Clip time of a single frame, seconds.
    #[arg(long, conflicts_with = "frames", default_value_t = 0.0)]
    pub time: f32,
    /// Frame range `A..B` (B excluded) or `A..=B`; frame i is at time i / fps.
    #[arg(long)]
    pub frames: Option<String>,
    /// Frames per second for --frames.
    #[arg(long, default_value_t = 24.0)]
    pub fps: f32,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "640x360")]
    pub size: String,
    /// Samples per pixel (default: 1 for whitted and the debug views, 64 for path).
    #[arg(long)]
    pub spp: Option<u32>,
    /// whitted, path, normals, depth, barycentrics, instances or heatmap.
    #[arg(long, default_value = "whitted")]
    pub mode: RenderMode,
    /// BLAS update policy: refit, rebuild, every:N, sah:R or auto.
    #[arg(long, default_value = "auto")]
    pub policy: UpdatePolicy,
    /// BLAS builder preset: fast, balanced or high.
    #[arg(long, default_value = "balanced")]
    pub builder: Preset,
    /// Image seed (same seed, same image, on any number of threads).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Clip name or index, or `all`; the first clip when omitted.
    #[arg(long)]
    pub clip: Option<String>,
    /// glTF camera index; the scene's first camera, or a framing camera, when omitted.
    #[arg(long)]
    pub camera: Option<usize>,
    /// Maximum bounces.
    #[arg(long, default_value_t = 6)]
    pub max_depth: u32,
    /// Exposure in stops.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub exposure: f32,
    /// Count BVH nodes and primitives per ray and print them (slower).
    #[arg(long)]
    pub stats: bool,
}

/// Refuses values no render can use: non-finite time or exposure, zero samples, a depth over
/// the tracer's cap.
fn check_numbers(args: &RenderArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.time.is_finite(), "--time must be a finite number of seconds, not {}", args.time);
    anyhow::ensure!(args.exposure.is_finite(), "--exposure must be a finite number of stops, not {}", args.exposure);
    anyhow::ensure!(args.spp != Some(0), "--spp must be at least 1");
    anyhow::ensure!(
        args.max_depth <= kinema_trace::MAX_DEPTH,
        "--max-depth {} is over the cap of {}",
        args.max_depth,
        kinema_trace::MAX_DEPTH
    );
    Ok(())
}

/// The most frames one `--frames` range may hold (the frame list is built up front).
const MAX_FRAMES: u32 = 1_000_000;

/// Parses `A..B` (B excluded) or `A..=B` into the frame numbers, at most [`MAX_FRAMES`].
fn parse_frames(s: &str) -> anyhow::Result<std::ops::Range<u32>> {
    let bad = || format!("frame range {s:?} is not A..B or A..=B");
    let (a, b, inclusive) = match s.split_once("..=") {
        Some((a, b)) => (a, b, true),
        None => s.split_once("..").map(|(a, b)| (a, b, false)).with_context(bad)?,
    };
    let a: u32 = a.trim().parse().with_context(bad)?;
    let b: u32 = b.trim().parse().with_context(bad)?;
    let end = if inclusive { b.saturating_add(1) } else { b };
    if end <= a {
        bail!("frame range {s:?} is empty");
    }
    if end - a > MAX_FRAMES {
        bail!("frame range {s:?} has {} frames, over the cap of {MAX_FRAMES}", end - a);
    }
    Ok(a..end)
}

/// `out` for frame `frame` of a sequence: `dir/stem_0007.ext`.
fn numbered(out: &Path, frame: u32) -> PathBuf {
    let stem = out.file_stem().map_or("frame".into(), |s| s.to_string_lossy().into_owned());
    let ext = out.extension().map_or("png".into(), |e| e.to_string_lossy().into_owned());
    out.with_file_name(format!("{stem}_{frame:04}.{ext}"))
}

pub fn run(args: &RenderArgs) -> anyhow::Result<ExitCode> {
    let (w, h) = parse_size(&args.size)?;
    check_numbers(args)?;
    let scene = load_scene(args.file.as_deref())?;
    let clip = super::select_clip(&scene, args.clip.as_deref(), ClipSelection::One(0))?;
    let name = scene.name.clone();
    let config = WorldConfig::with_preset(args.builder);
    let mut pipe =
        Pipeline::new(scene, clip, &config).map_err(|e| anyhow::anyhow!("{}: cannot prepare the scene: {e}", name))?;
    let frames: Vec<(u32, f32)> = match &args.frames {
        None => vec![(0, args.time)],
        Some(r) => {
            if !(args.fps.is_finite() && args.fps > 0.0) {
                bail!("--fps must be positive");
            }
            parse_frames(r)?.map(|f| (f, f as f32 / args.fps)).collect()
        }
    };
    let spp = args.spp.unwrap_or(if args.mode == RenderMode::Path { 64 } else { 1 }).max(1);
    let settings = RenderSettings {
        mode: args.mode,
        max_depth: args.max_depth,
        seed: args.seed,
        count_traversal: args.stats,
        ..Default::default()
    };
    let display =
        Display { exposure: args.exposure, tone_map: if args.mode.is_debug() { ToneMap::Raw } else { ToneMap::Aces } };
    let passes = spp.div_ceil(pass_spp(spp));
    let bar = progress(frames.len() as u64 * u64::from(passes));
    let mut summary = StatsSummary::default();
    let mut last = FrameStats::default();
    let mut framed = None;
    for &(frame, t) in &frames {
        let mut stats = pipe.update(t, &args.policy);
        let camera = match args.camera {
            Some(i) => pipe.scene_camera(i).with_context(|| format!("the scene has no camera {i}"))?,
            // A glTF camera follows its node; a framing camera is fixed at the first frame so
            // a sequence does not shake as the bounds change.
            None => match pipe.scene_camera(0) {
                Some(c) => c,
                None => *framed.get_or_insert_with(|| pipe.default_camera(w as f32 / h as f32)),
            },
        };
        let mut film = Film::new(w, h);
        let mut trace = kinema_trace::RenderStats::default();
        let mut left = spp;
        while left > 0 {
            let n = pass_spp(spp).min(left);
            let r = pipe.render(&camera, &RenderSettings { spp: n, ..settings }, &mut film, &mut stats);
            trace.accumulate(&r);
            left -= n;
            bar.inc(1);
        }
        stats.set_render(&trace);
        let path = if args.frames.is_some() { numbered(&args.out, frame) } else { args.out.clone() };
        save_png(&film, &display, &path)?;
        summary.add(&stats);
        last = stats;
    }
    bar.finish_and_clear();
    print_report(args, &summary, &last, frames.len());
    Ok(ExitCode::SUCCESS)
}

/// Samples per render call: small passes for long path-traced renders (progress updates).
fn pass_spp(spp: u32) -> u32 {
    if spp > 16 {
        8
    } else {
        spp
    }
}

fn progress(len: u64) -> ProgressBar {
    if len <= 1 {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} passes, {elapsed} elapsed, eta {eta}") {
        bar.set_style(style);
    }
    bar
}

fn save_png(film: &Film, display: &Display, path: &Path) -> anyhow::Result<()> {
    let rgba = film.to_rgba8(display);
    let img = image::RgbaImage::from_raw(film.width(), film.height(), rgba).context("image buffer size")?;
    img.save(path).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))
}

fn print_report(args: &RenderArgs, summary: &StatsSummary, last: &FrameStats, frames: usize) {
    println!("{} frame(s), {} {}, policy {}, builder {}", frames, args.size, args.mode, args.policy, args.builder);
    if frames == 1 {
        println!("{last}");
    }
    println!("{summary}");
    println!("BLAS (last frame): name, primitives, action, ms, SAH now / after rebuild, refits since");
    for b in &last.update.blas {
        println!(
            "  {:<24} {:>8} {:<8} {:>8.3} {:>8.2} / {:<8.2} ({:.3}x) {:>4}",
            b.name,
            b.primitives,
            b.action.name(),
            b.ms,
            b.sah,
            b.sah_at_rebuild,
            b.sah_ratio(),
            b.refits_since
        );
    }
    if args.stats {
        let t = &last.render.traversal;
        println!("traversal (last frame): {:.1} nodes/ray, {:.1} primitives/ray", t.nodes_per_ray(), t.prims_per_ray());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_sizes_and_ranges() {
        assert_eq!(parse_size("64x36").unwrap(), (64, 36));
        assert!(parse_size("0x10").is_err() && parse_size("64").is_err() && parse_size("axb").is_err());
        assert_eq!(parse_size("8192x8192").unwrap(), (8192, 8192));
        assert!(parse_size("8193x8192").is_err() && parse_size("100000x100000").is_err());
        assert_eq!(parse_frames("2..5").unwrap(), 2..5);
        assert_eq!(parse_frames("2..=5").unwrap(), 2..6);
        assert!(parse_frames("5..5").is_err() && parse_frames("a..b").is_err());
        assert!(parse_frames("0..=999999").is_ok() && parse_frames("0..4000000000").is_err());
        assert_eq!(numbered(Path::new("out/x.png"), 7), PathBuf::from("out/x_0007.png"));
    }
}
