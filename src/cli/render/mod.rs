//! `kinema render [FILE] --out PATH ...`: PNGs of a scene at a time or over a frame range,
//! with the frame-time breakdown printed at the end. A range can be split into shards for a
//! scheduler (`--shard`), resumed (`--resume`), and written as one animated file.

mod animated;
mod output;
mod picture;
mod sequence;
pub mod shard;

pub use output::{read_sidecar, Job, Sidecar};

use super::{load_scene, parse_size};
use animated::OutputKind;
use anyhow::{bail, Context};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use kinema_trace::{
    render, update_world, Animator, Camera, ClipSelection, Display, Film, FrameRecord, FrameTotals, Preset, RenderMode,
    RenderSettings, ToneMap, UpdatePolicy, VertexPrecision, World, WorldConfig,
};
use shard::{Shard, ShardOrder};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// A .gltf or .glb file; the embedded default scene when omitted.
    pub file: Option<PathBuf>,
    /// Output file. A PNG frame range writes OUT_0000.png, OUT_0001.png, ... (numbered by
    /// frame) with a stats sidecar OUT_0000.json each; OUT.gif, OUT.apng or OUT.mp4 (also
    /// .mkv, .webm, .mov; needs ffmpeg) write the range as one animated file.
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
    /// BLAS update policy: refit, rotate, tsah[:K], async, partial[:B] (B a fraction of each
    /// BLAS or milliseconds, e.g. 0.1 or 2ms), rebuild, every:N, sah:R, auto or stale:N (lossy).
    #[arg(long, default_value = "auto")]
    pub policy: UpdatePolicy,
    /// BLAS builder preset: fast, balanced or high.
    #[arg(long, default_value = "balanced")]
    pub builder: Preset,
    #[command(flatten)]
    pub vertices: crate::cli::VertexArgs,
    /// Image seed (same seed, same image, on any number of threads).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Clip name or index, `all`, or several clips mixed as `A,B,...` (names or indices);
    /// the first clip when omitted.
    #[arg(long)]
    pub clip: Option<String>,
    /// Sample clip CLIP (name or index) at the frame's time plus SECONDS: each mixed clip at
    /// its own time cursor. Repeat for several clips.
    #[arg(long, value_name = "CLIP=SECONDS", allow_hyphen_values = true)]
    pub clip_offset: Vec<String>,
    /// Which of the file's scenes to read (default: the file's `scene`, else the first).
    #[arg(long, value_name = "N")]
    pub scene: Option<usize>,
    /// glTF camera index; the scene's first camera, or a framing camera, when omitted.
    #[arg(long)]
    pub camera: Option<usize>,
    /// Maximum bounces.
    #[arg(long, default_value_t = 6)]
    pub max_depth: u32,
    /// Exposure in stops.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub exposure: f32,
    /// Draw over the image: `bvh[:DEPTH|leaves]` (TLAS and BLAS node boxes coloured by growth
    /// since their build; `tlas:`/`blas:` for one kind), `rebuilt:blend|side` (a fresh
    /// rebuild's boxes over them, or side by side in two half-width panels), `only:N` (BLAS
    /// N alone), `skeleton`, `nolegend`; comma-separated. Lines behind surfaces are dimmed.
    #[arg(long, default_value = "none")]
    pub overlay: kinema_trace::overlay::OverlaySpec,
    /// Count BVH nodes and primitives per ray and print them (slower).
    #[arg(long)]
    pub stats: bool,
    /// Render only shard I of N of --frames (`I/N`, 0-based), or `auto`: from a Slurm job
    /// array (SLURM_ARRAY_TASK_ID with SLURM_ARRAY_TASK_COUNT or _MIN/_MAX) or a Kubernetes
    /// Indexed Job (JOB_COMPLETION_INDEX with --shard-count).
    #[arg(long, requires = "frames")]
    pub shard: Option<String>,
    /// The number of shards, for `--shard auto` under Kubernetes (the Job's completions).
    #[arg(long, requires = "shard")]
    pub shard_count: Option<u32>,
    /// How --shard splits the range: contiguous blocks, or strided (frame A+i, A+i+N, ...).
    #[arg(long, value_enum, default_value_t = ShardOrder::Contiguous)]
    pub shard_order: ShardOrder,
    /// Skip frames whose PNG and sidecar already exist and are complete (same settings, PNG
    /// matching its sidecar); render the rest.
    #[arg(long, requires = "frames")]
    pub resume: bool,
    #[command(flatten)]
    pub crowd: crate::cli::crowd::CrowdArgs,
    #[command(flatten)]
    pub env: crate::cli::EnvArgs,
    #[command(flatten)]
    pub morph: crate::cli::MorphArgs,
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

pub fn run(args: &RenderArgs) -> anyhow::Result<ExitCode> {
    let (w, h) = parse_size(&args.size)?;
    check_numbers(args)?;
    let kind = OutputKind::of(&args.out);
    let range = args.frames.as_deref().map(parse_frames).transpose()?;
    if range.is_some() && !(args.fps.is_finite() && args.fps > 0.0) {
        bail!("--fps must be positive");
    }
    check_output(args, kind, range.is_some())?;
    let env = |name: &str| std::env::var(name).ok();
    let shard = match &args.shard {
        Some(s) => shard::parse(s, args.shard_count, &env)?,
        None => Shard::ALL,
    };
    let scene = load_scene(args.file.as_deref(), args.scene)?;
    let clip = super::select_clip(&scene, args.clip.as_deref(), ClipSelection::One(0))?;
    // Shifts apply to mixed clips: one clip with a shift is a mix of one.
    let clip = match clip {
        ClipSelection::One(k) if !args.clip_offset.is_empty() => ClipSelection::mix([k]),
        c => c,
    };
    let name = scene.name.clone();
    let mut config = WorldConfig::with_preset(args.builder);
    config.build.vertices = args.vertices.vertices;
    let prepare = || -> anyhow::Result<(Animator, World)> {
        let mut animator = args.crowd.animator(scene, clip, args.seed)?;
        for (node, weights) in args.morph.resolve(animator.scene())? {
            animator.set_morph_weights(node, Some(weights))?;
        }
        for (clip, seconds) in crate::cli::parse_clip_offsets(animator.scene(), &args.clip_offset)? {
            animator.set_clip_offset(clip, seconds);
        }
        let mut world = World::new(animator.scene(), animator.plan(), &config)?;
        // `tsah:K` builds its clip topology once, before the first frame (every shard alike).
        kinema_trace::prepare_policy(&mut world, &mut animator, &args.policy);
        Ok((animator, world))
    };
    let (animator, mut world) = prepare().with_context(|| format!("{name}: cannot prepare the scene"))?;
    let env = args.env.load()?;
    world.set_environment_map(env.as_ref().map(|e| std::sync::Arc::clone(&e.0)));
    let mut r = Renderer::new(args, animator, world, (w, h));
    if let Some((_, environment)) = env {
        r.settings.environment = environment;
    }
    r.settings.env_sampling = args.env.env_sampling.into();
    let Some(range) = range else {
        r.start_progress(1);
        let (stats, picture) = r.frame(args.time)?;
        let bytes = output::encode_png(picture.width, picture.height, picture.rgba)?;
        output::write_atomic(&args.out, &bytes)?;
        r.summary.add(&stats);
        r.bar.finish_and_clear();
        print_report(&r, args, &stats, 1);
        return Ok(ExitCode::SUCCESS);
    };
    let job = job_of(args, (w, h), r.spp, &range)?;
    if kind.is_animated() {
        sequence::render_animated(args, &mut r, kind, &range)
    } else {
        sequence::render_frames(args, &mut r, &job, shard, &range)
    }
}

/// Refuses flag combinations no render can honour, before the scene is loaded.
fn check_output(args: &RenderArgs, kind: OutputKind, sequence: bool) -> anyhow::Result<()> {
    if kind.is_animated() {
        anyhow::ensure!(sequence, "an animated --out ({}) needs --frames A..B", args.out.display());
        anyhow::ensure!(
            args.shard.is_none() && !args.resume,
            "an animated --out is one file from one machine: render PNG shards with --shard and join them \
             (for example with ffmpeg), or drop --shard/--resume"
        );
        if kind == OutputKind::Video {
            animated::check_ffmpeg()?;
        }
    }
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        anyhow::ensure!(
            dir.is_dir(),
            "cannot write {}: its folder {} does not exist",
            args.out.display(),
            dir.display()
        );
    }
    Ok(())
}

/// The job a sequence's sidecars describe.
fn job_of(args: &RenderArgs, (w, h): (u32, u32), spp: u32, range: &std::ops::Range<u32>) -> anyhow::Result<Job> {
    let (scene, scene_crc32) = match &args.file {
        None => ("default".to_string(), 0),
        Some(f) => {
            let bytes = std::fs::read(f).with_context(|| format!("cannot read {}", f.display()))?;
            (f.display().to_string(), crc32fast::hash(&bytes))
        }
    };
    Ok(Job {
        scene,
        scene_crc32,
        size: [w, h],
        mode: args.mode.to_string(),
        spp,
        seed: args.seed,
        max_depth: args.max_depth,
        exposure: args.exposure,
        clip: args.clip.clone().unwrap_or_else(|| "first".into()),
        camera: args.camera,
        fps: args.fps,
        range: [range.start, range.end],
        policy: args.policy.to_string(),
        builder: args.builder.to_string(),
        overlay: (!args.overlay.is_empty()).then(|| args.overlay.to_string()),
        vertices: (args.vertices.vertices != VertexPrecision::Exact).then(|| args.vertices.vertices.to_string()),
        env: args.env.describe()?,
        morph: (!args.morph.morph.is_empty()).then(|| args.morph.morph.join(" ")),
        clip_offset: (!args.clip_offset.is_empty()).then(|| args.clip_offset.join(" ")),
        crowd: args.crowd.crowd.map(|n| {
            let clip = args.crowd.crowd_clip.as_deref().unwrap_or("-");
            format!("{n} clip={clip} phases={}", args.crowd.crowd_phases.map_or("-".into(), |k| k.to_string()))
        }),
    })
}

/// The scene's animator and world with what every frame of a render shares: settings, camera
/// choice, progress bar, the running summary, and the trace time the next update is told.
pub(crate) struct Renderer {
    animator: Animator,
    world: World,
    /// The last frame's trace (all passes, and the BLAS shares sampled under `auto`), told to
    /// the next update; empty before one.
    last: kinema_trace::LastTrace,
    size: (u32, u32),
    spp: u32,
    settings: RenderSettings,
    display: Display,
    policy: UpdatePolicy,
    camera: Option<usize>,
    framed: Option<Camera>,
    bar: ProgressBar,
    summary: FrameTotals,
    overlay: kinema_trace::overlay::OverlaySpec,
    /// What the last frame's overlay drew.
    overlay_stats: Option<kinema_trace::overlay::OverlayStats>,
}

impl Renderer {
    fn new(args: &RenderArgs, animator: Animator, world: World, size: (u32, u32)) -> Renderer {
        let spp = args.spp.unwrap_or(if args.mode == RenderMode::Path { 64 } else { 1 }).max(1);
        let settings = RenderSettings {
            mode: args.mode,
            max_depth: args.max_depth,
            seed: args.seed,
            count_traversal: args.stats,
            ..Default::default()
        };
        let tone_map = if args.mode.is_debug() { ToneMap::Raw } else { ToneMap::Aces };
        Renderer {
            animator,
            world,
            last: kinema_trace::LastTrace::default(),
            size,
            spp,
            settings,
            display: Display { exposure: args.exposure, tone_map },
            policy: args.policy,
            camera: args.camera,
            framed: None,
            bar: ProgressBar::hidden(),
            summary: FrameTotals::default(),
            overlay: args.overlay,
            overlay_stats: None,
        }
    }

    /// Shows progress over `frames` frames (hidden for one pass).
    fn start_progress(&mut self, frames: usize) {
        self.bar = progress(frames as u64 * u64::from(self.spp.div_ceil(pass_spp(self.spp))));
    }

    /// Fixes the framing camera (used when the scene has no camera and none was chosen) at
    /// clip time `t`, so every frame of a range, whichever shard renders it, sees the same.
    fn frame_camera_at(&mut self, t: f32) {
        if self.camera.is_none() && self.default_camera().is_none() {
            update_world(&mut self.animator, &mut self.world, t, &self.policy, None);
            let (w, h) = self.size;
            self.framed = Some(Camera::for_animator(&self.animator, self.world.bounds(), w as f32 / h as f32));
        }
    }

    /// glTF camera `index` at the current pose.
    fn scene_camera(&self, index: usize) -> Option<Camera> {
        Camera::from_pose(self.animator.scene(), index, self.animator.pose())
    }

    /// The scene's first camera, unless a crowd plays (then the overview frames them all).
    fn default_camera(&self) -> Option<Camera> {
        self.animator.plan().crowd.is_none().then(|| self.scene_camera(0)).flatten()
    }

    /// The size of the images written (`--size`, but an even width for a side-by-side
    /// overlay).
    fn output_size(&self) -> (u32, u32) {
        self.overlay.output_size(self.size)
    }

    /// Poses, updates and traces the frame at clip time `t`, and draws the overlay over it.
    ///
    /// # Errors
    /// `--camera` names a camera the scene does not have.
    fn frame(&mut self, t: f32) -> anyhow::Result<(FrameRecord, picture::Picture)> {
        let mut record =
            kinema_trace::update_world_traced(&mut self.animator, &mut self.world, t, &self.policy, &self.last);
        let (w, h) = self.size;
        let camera = match self.camera {
            Some(i) => self.scene_camera(i).with_context(|| format!("the scene has no camera {i}"))?,
            // A glTF camera follows its node; a framing camera is fixed (see frame_camera_at).
            None => match self.default_camera() {
                Some(c) => c,
                None => *self.framed.get_or_insert_with(|| {
                    Camera::for_animator(&self.animator, self.world.bounds(), w as f32 / h as f32)
                }),
            },
        };
        let (tw, th) = self.overlay.traced_size((w, h));
        let mut film = Film::new(tw, th);
        let mut left = self.spp;
        while left > 0 {
            let n = pass_spp(self.spp).min(left);
            record.add_render(&render(&self.world, &camera, &RenderSettings { spp: n, ..self.settings }, &mut film));
            left -= n;
            self.bar.inc(1);
        }
        // Every pass of this frame is what the next update's policy is told.
        self.last.record(&self.world, &camera, (tw, th), record.trace_ms(), &self.policy);
        let (image, stats) =
            picture::compose(&film, &self.display, &self.overlay, (&self.animator, &self.world, &camera));
        self.overlay_stats = stats;
        Ok((record, image))
    }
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

/// BLASes listed one per line in the report; the rest are summed on one line.
const BLAS_LINES: usize = 16;

fn print_report(r: &Renderer, args: &RenderArgs, last: &FrameRecord, frames: usize) {
    let summary = &r.summary;
    println!("{} frame(s), {} {}, policy {}, builder {}", frames, args.size, args.mode, args.policy, args.builder);
    if frames == 1 {
        println!("{last}");
    }
    println!("{summary}");
    println!("BLAS (last frame): name, primitives, action, ms, SAH now / after rebuild, refits since");
    for b in last.update.blas.iter().take(BLAS_LINES) {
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
    if let Some(rest) = last.update.blas.get(BLAS_LINES..).filter(|r| !r.is_empty()) {
        let ms: f64 = rest.iter().map(|b| b.ms).sum();
        let worst = rest.iter().map(kinema_trace::BlasRecord::sah_ratio).fold(1.0, f32::max);
        println!("  ... and {} more BLASes: {ms:.3} ms in all, worst SAH ratio {worst:.3}", rest.len());
    }
    if let Some(s) = &r.overlay_stats {
        println!("{} (last frame)", picture::describe(&args.overlay, s));
    }
    if args.stats {
        println!(
            "traversal (last frame): {:.1} nodes/ray, {:.1} primitives/ray",
            last.nodes_per_ray(),
            last.prims_per_ray()
        );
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
    }
}
