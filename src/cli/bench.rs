//! `kinema bench [FILE]`: refit vs rebuild vs the other update policies, frame by frame.
//!
//! Each (builder, policy) pair plays the clip in a world of its own, all of them frame by
//! frame side by side; every frame is updated by the policy and rendered, and the frame's stage times, SAH ratio, nodes and primitives
//! per ray and ray rate are recorded. The summary gives each policy's total and mean frame
//! time, its rebuilds and its ratio to the best fixed policy. `--json`, `--csv` and `--plot`
//! write the same figures to files; `--trade` measures every speed/accuracy knob instead.

pub mod args;
mod decisions;
mod edges;
mod measure;
pub(crate) mod plot;
pub mod rays;
mod report;
pub mod scaling;
mod trade;

use anyhow::{bail, Context};
use args::{frame_times, parse_size};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use kinema_anim::{ClipSelection, CrowdSpec};
use kinema_trace::{Animator, Preset, RenderMode, RenderSettings, UpdatePolicy, VertexPrecision, World, WorldConfig};
use measure::{run_interleaved, RunSpec};
use report::{fill_ratios, BenchReport, PolicySummary};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

/// `kinema bench` arguments.
#[derive(Args, Clone, Debug)]
pub struct BenchArgs {
    /// A .gltf or .glb file; the embedded default scene when omitted.
    pub file: Option<PathBuf>,
    /// Instead of a file: a generated skinned tube of about this many triangles.
    #[arg(long, conflicts_with = "file")]
    pub tube: Option<u32>,
    /// Instead of a file: a generated clip that stresses BVH updates, KIND[:TRIANGLES] with
    /// KIND explode (flying triangles), crumple (a sheet) or fold (a tube twisting and
    /// folding onto itself); 20000 triangles by default.
    #[arg(long, conflicts_with_all = ["file", "tube"], value_name = "KIND[:TRIANGLES]")]
    pub stress: Option<super::bench::args::StressSpec>,
    /// Frames spread evenly over the clip, both ends included.
    #[arg(long, default_value_t = 48)]
    pub frames: u32,
    /// Update policies, comma-separated: refit, rotate, tsah[:K], async, partial[:B], rebuild,
    /// every:N, sah:R, auto, stale:N (lossy). Runs play side by side, so `async`'s background
    /// rebuilds also run during the other policies' frames: time it alone for its own cost.
    #[arg(long, value_delimiter = ',', default_value = "refit,rotate,tsah,async,partial,rebuild,every:8,sah:1.5,auto")]
    pub policies: Vec<UpdatePolicy>,
    /// BLAS builder presets, comma-separated: fast, balanced, high.
    #[arg(long, value_delimiter = ',', default_value = "balanced")]
    pub builders: Vec<Preset>,
    #[command(flatten)]
    pub vertices: super::VertexArgs,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "320x180")]
    pub size: String,
    /// Samples per pixel.
    #[arg(long, default_value_t = 1)]
    pub spp: u32,
    /// Render mode (whitted, path, or a debug view).
    #[arg(long, default_value = "whitted")]
    pub mode: RenderMode,
    /// Maximum bounces.
    #[arg(long, default_value_t = 6)]
    pub max_depth: u32,
    /// Clip name or index, or `all`; the first clip when omitted.
    #[arg(long)]
    pub clip: Option<String>,
    /// Which of the file's scenes to read (default: the file's `scene`, else the first).
    #[arg(long, value_name = "N")]
    pub scene: Option<usize>,
    /// Renders per frame and policy; the fastest counts (noise on a busy machine only adds).
    /// With --trade: renders of the whole clip per row; the fastest counts.
    #[arg(long, default_value_t = 1)]
    pub repeat: u32,
    /// Write the report as JSON (schema: docs/bench-schema.md).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write every frame of every policy as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Draw frame time and SAH ratio over the clip per policy into a PNG.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Measure every speed/accuracy knob against a high-quality reference instead (uses
    /// --frames, --size, --clip and --repeat; the knobs are its own).
    #[arg(long)]
    pub trade: bool,
    /// Seed of the crowd's phases, clips and turns.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// With --crowd N: run the crowd at 10, 30, 100, 300, ... members up to N instead (the
    /// first policy and builder), and print the stage medians against the size; --json and
    /// --plot then write those (the plot log-log, beside linear growth and a 20 ms line).
    #[arg(long, requires = "crowd", conflicts_with = "trade")]
    pub crowd_scaling: bool,
    #[command(flatten)]
    pub crowd: crate::cli::crowd::CrowdArgs,
}

/// Runs `kinema bench`.
///
/// # Errors
/// A bad argument, an unreadable scene, a scene no BVH can hold, or an unwritable output.
pub fn run(a: &BenchArgs) -> anyhow::Result<ExitCode> {
    if a.frames == 0 || a.repeat == 0 {
        bail!("--frames and --repeat must be at least 1");
    }
    let (scene, name) =
        args::load(args::Source { file: a.file.as_ref(), scene: a.scene, tube: a.tube, stress: a.stress })?;
    let clip = crate::cli::select_clip(&scene, a.clip.as_deref(), kinema_anim::ClipSelection::One(0))?;
    let crowd = a.crowd.spec(&scene, clip, a.seed)?;
    let scene = Arc::new(scene);
    if a.crowd_scaling {
        return run_scaling(a, &scene, &name, clip, crowd);
    }
    if a.trade {
        let (_, spec_parts) = prepare(a, &scene, &name, clip, crowd)?;
        let spec = spec_parts.spec(&scene, clip, crowd);
        return run_trade(&name, &spec, a.repeat);
    }
    let report = bench_report(a, &scene, &name, clip, crowd, a.policies.len())?;
    print!("{}", report::table(&report));
    if let Some(p) = &a.json {
        report::write_json(&report, p)?;
    }
    if let Some(p) = &a.csv {
        report::write_csv(&report, p)?;
    }
    if let Some(p) = &a.plot {
        plot::write_plot(&report, p)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// What a run needs besides the scene: frame times, image size and render settings.
struct SpecParts {
    times: Vec<f32>,
    size: (u32, u32),
    settings: RenderSettings,
    vertices: VertexPrecision,
}

impl SpecParts {
    fn spec<'a>(
        &'a self,
        scene: &'a Arc<kinema_scene::Scene>,
        clip: ClipSelection,
        crowd: Option<CrowdSpec>,
    ) -> RunSpec<'a> {
        let (times, size, settings, vertices) = (&self.times, self.size, self.settings, self.vertices);
        RunSpec { scene, clip, crowd, times, size, settings, vertices, count_stride: 2 }
    }
}

/// The probe animator and world for `crowd`, and the run's frame times and settings.
fn prepare(
    a: &BenchArgs,
    scene: &Arc<kinema_scene::Scene>,
    name: &str,
    clip: ClipSelection,
    crowd: Option<CrowdSpec>,
) -> anyhow::Result<((Animator, World), SpecParts)> {
    let probe = Animator::playing(Arc::clone(scene), clip, crowd)
        .with_context(|| format!("{name}: cannot prepare the clips"))?;
    let probe_world = World::new(scene, probe.plan(), &WorldConfig::default())?;
    let times = frame_times(a.frames, probe.duration());
    let settings =
        RenderSettings { mode: a.mode, spp: a.spp.max(1), max_depth: a.max_depth, ..RenderSettings::default() };
    let size = parse_size(&a.size)?;
    Ok(((probe, probe_world), SpecParts { times, size, settings, vertices: a.vertices.vertices }))
}

/// The bench report of the first `policies` policies (with every builder) for `crowd`.
fn bench_report(
    a: &BenchArgs,
    scene: &Arc<kinema_scene::Scene>,
    name: &str,
    clip: ClipSelection,
    crowd: Option<CrowdSpec>,
    policies: usize,
) -> anyhow::Result<BenchReport> {
    let ((probe, probe_world), parts) = prepare(a, scene, name, clip, crowd)?;
    let spec = parts.spec(scene, clip, crowd);
    Ok(BenchReport {
        schema: report::SCHEMA,
        scene: name.to_string(),
        triangles: probe_world.triangle_count() as u64,
        frames: a.frames,
        size: [spec.size.0, spec.size.1],
        spp: parts.settings.spp,
        mode: a.mode.to_string(),
        threads: rayon::current_num_threads(),
        repeat: a.repeat,
        vertices: a.vertices.vertices.to_string(),
        crowd: report::CrowdReport::new(&probe, &probe_world),
        policies: measure_all(a, &spec, policies)?,
    })
}

/// `--crowd-scaling`: the first policy and builder at every size of [`scaling::sizes`].
fn run_scaling(
    a: &BenchArgs,
    scene: &Arc<kinema_scene::Scene>,
    name: &str,
    clip: ClipSelection,
    crowd: Option<CrowdSpec>,
) -> anyhow::Result<ExitCode> {
    let Some(crowd) = crowd else { bail!("--crowd-scaling needs --crowd N") };
    let one = BenchArgs { builders: a.builders[..a.builders.len().min(1)].to_vec(), ..a.clone() };
    let mut reports = Vec::new();
    for n in scaling::sizes(crowd.count) {
        eprintln!("crowd of {n}");
        reports.push(bench_report(&one, scene, name, clip, Some(CrowdSpec { count: n, ..crowd }), 1)?);
    }
    let r = scaling::ScalingReport::new(reports);
    print!("{}", r.table());
    if let Some(p) = &a.json {
        let text = serde_json::to_string_pretty(&r)?;
        std::fs::write(p, text).with_context(|| format!("cannot write {}", p.display()))?;
    }
    if let Some(p) = &a.plot {
        scaling::write_plot(&r, Some(CROWD_TARGET_MS), p)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The per-frame update the crowd issue aims at for 1000 characters on 2 cores, ms (drawn on
/// the scaling plot for reference).
const CROWD_TARGET_MS: f64 = 20.0;

/// `--trade`: the knob table as Markdown, with what it was measured against.
fn run_trade(name: &str, spec: &RunSpec, repeat: u32) -> anyhow::Result<ExitCode> {
    let t = trade::TradeSpec {
        scene: spec.scene,
        clip: spec.clip,
        crowd: spec.crowd,
        times: spec.times,
        size: spec.size,
        repeat,
    };
    let bar = ProgressBar::new_spinner();
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    let table = trade::trade_table(&t, |what| bar.set_message(what.to_string()))?;
    bar.finish_and_clear();
    println!(
        "{name}: {} frames at {}x{}, whitted, {} threads",
        spec.times.len(),
        spec.size.0,
        spec.size.1,
        rayon::current_num_threads()
    );
    println!("baseline: {:?}", trade::BASELINE);
    println!("reference: {:?}", trade::REFERENCE);
    println!();
    print!("{table}");
    Ok(ExitCode::SUCCESS)
}

/// Every (builder, policy) run of the first `policies` policies, interleaved frame by
/// frame, summarised.
fn measure_all(a: &BenchArgs, spec: &RunSpec, policies: usize) -> anyhow::Result<Vec<PolicySummary>> {
    let chosen = &a.policies[..policies.min(a.policies.len())];
    let pairs: Vec<_> = a.builders.iter().flat_map(|&b| chosen.iter().map(move |&p| (b, p))).collect();
    // Two untimed frames first: thread pool, page faults and caches warm up on them.
    let warm = RunSpec { times: &spec.times[..spec.times.len().min(2)], ..spec.clone() };
    run_interleaved(&warm, &pairs[..1], 1, || {})?;
    let bar = progress(pairs.len() as u64 * spec.times.len() as u64);
    let runs = run_interleaved(spec, &pairs, a.repeat, || bar.inc(1))?;
    bar.finish_and_clear();
    let mut out: Vec<PolicySummary> = pairs
        .iter()
        .zip(runs)
        .map(|(&(b, p), (r, prepare_ms, blas))| PolicySummary::new(&p, b, r, prepare_ms, blas))
        .collect();
    fill_ratios(&mut out);
    Ok(out)
}

fn progress(len: u64) -> ProgressBar {
    let bar = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template("bench {bar:40} {pos}/{len} frames, {elapsed} elapsed, eta {eta}") {
        bar.set_style(style);
    }
    bar
}
