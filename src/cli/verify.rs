//! `kinema verify [FILE]`: proof that a refitted BVH returns the same hits as a rebuilt one.
//!
//! For every builder preset, worlds follow the clip frame by frame: one rebuilds its
//! deforming BLASes, and one per checked exact policy (`refit`, `rotate`, `tsah` and `async`
//! by default; `tsah` builds its clip topology first; `async` swaps in background rebuilds
//! whenever they finish) updates them as that policy says. Each frame the same primary, shadow and secondary rays
//! (built from the rebuilt world's hits) go through both, and every hit is compared bit for
//! bit (`t`, `u`, `v`, primitive, instance; the occlusion answer of shadow rays too). The
//! refitted trees are also checked with `validate`. The last line printed is
//! `frames: N rays: M mismatches: K`; the exit status is 1 when K > 0.

use super::bench::args::{frame_times, load, parse_size};
use super::bench::rays::{ray_set, trace, Outcome, TaggedRay};
use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use kinema_trace::{Animator, Camera, Preset, UpdatePolicy, World, WorldConfig};
use rayon::prelude::*;
use std::path::PathBuf;
use std::process::ExitCode;

/// `kinema verify` arguments.
#[derive(Args, Debug)]
pub struct VerifyArgs {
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
    #[arg(long, default_value_t = 16)]
    pub frames: u32,
    /// Image size of the primary ray grid, WIDTHxHEIGHT.
    #[arg(long, default_value = "160x90")]
    pub size: String,
    /// Clip name or index, or `all`; the first clip when omitted.
    #[arg(long)]
    pub clip: Option<String>,
    /// Which of the file's scenes to read (default: the file's `scene`, else the first).
    #[arg(long, value_name = "N")]
    pub scene: Option<usize>,
    /// Exact update policies to compare with a rebuild, comma-separated (refit, rotate,
    /// tsah[:K], async, partial[:B], every:N, sah:R, auto; `stale:N` is lossy and refused).
    #[arg(long, value_delimiter = ',', default_value = "refit,rotate,tsah,async,partial,auto")]
    pub policies: Vec<UpdatePolicy>,
    /// Builder presets to check, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "fast,balanced,high")]
    pub builders: Vec<Preset>,
    /// Seed of the crowd's phases, clips and turns.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub crowd: super::crowd::CrowdArgs,
}

/// The first ray whose hits differ.
#[derive(Clone, Debug)]
struct Mismatch {
    preset: Preset,
    policy: UpdatePolicy,
    frame: usize,
    t: f32,
    ray: TaggedRay,
    refit: Outcome,
    rebuild: Outcome,
}

/// Totals of one preset's run.
#[derive(Clone, Debug, Default)]
struct Tally {
    rays: u64,
    /// Rays by kind: primary, shadow, secondary.
    by_kind: [u64; 3],
    mismatches: u64,
    invalid_trees: u64,
    worst_sah_ratio: f32,
    first: Option<Mismatch>,
}

/// Runs `kinema verify`.
///
/// # Errors
/// A bad argument, an unreadable scene, or a scene no BVH can hold.
pub fn run(args: &VerifyArgs) -> anyhow::Result<ExitCode> {
    let (w, h) = parse_size(&args.size)?;
    let (scene, name) = load(super::bench::args::Source {
        file: args.file.as_ref(),
        scene: args.scene,
        tube: args.tube,
        stress: args.stress,
    })?;
    let clip = crate::cli::select_clip(&scene, args.clip.as_deref(), kinema_anim::ClipSelection::One(0))?;
    if let Some(p) = args.policies.iter().find(|p| matches!(p, UpdatePolicy::Stale(_))) {
        anyhow::bail!(
            "--policies: {p} is lossy (it traces an old shape on purpose); verify checks exact policies only"
        );
    }
    if args.policies.is_empty() {
        anyhow::bail!("--policies: name at least one policy");
    }
    let bar = progress(args.builders.len() as u64 * u64::from(args.frames));
    let mut animator = args.crowd.animator(scene, clip, args.seed)?;
    let mut total = Tally::default();
    for &preset in &args.builders {
        let tallies = verify_preset(&mut animator, preset, &args.policies, args.frames, (w, h), &bar)?;
        for (policy, tally) in args.policies.iter().zip(tallies) {
            bar.suspend(|| {
                println!(
                    "{name}: builder {preset}: policy {policy}: {} frames, {} rays ({} primary, {} shadow, {} secondary), \
                     {} mismatches, worst SAH ratio {:.3}",
                    args.frames,
                    tally.rays,
                    tally.by_kind[0],
                    tally.by_kind[1],
                    tally.by_kind[2],
                    tally.mismatches,
                    tally.worst_sah_ratio
                );
            });
            total.rays += tally.rays;
            total.mismatches += tally.mismatches;
            total.invalid_trees += tally.invalid_trees;
            total.first = total.first.or(tally.first);
        }
    }
    bar.finish_and_clear();
    if let Some(m) = &total.first {
        print_mismatch(m);
    }
    if total.invalid_trees > 0 {
        println!("invalid updated trees: {}", total.invalid_trees);
    }
    println!("frames: {} rays: {} mismatches: {}", args.frames, total.rays, total.mismatches);
    Ok(if total.mismatches > 0 || total.invalid_trees > 0 { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

/// One preset over the clip: a rebuilding world and one world per policy, all updated from
/// one pose per frame, each compared with the rebuilding one frame by frame. One tally per
/// policy, in order.
fn verify_preset(
    animator: &mut Animator,
    preset: Preset,
    policies: &[UpdatePolicy],
    frames: u32,
    (w, h): (u32, u32),
    bar: &ProgressBar,
) -> anyhow::Result<Vec<Tally>> {
    let config = WorldConfig::with_preset(preset);
    let world = || World::new(animator.scene(), animator.plan(), &config).context("cannot prepare the scene");
    let mut rebuild = world()?;
    let mut worlds = policies.iter().map(|_| world()).collect::<anyhow::Result<Vec<World>>>()?;
    for (w, policy) in worlds.iter_mut().zip(policies) {
        kinema_trace::prepare_policy(w, animator, policy);
    }
    let mut tallies = vec![Tally { worst_sah_ratio: 1.0, ..Default::default() }; policies.len()];
    // Each world's last comparison time stands for its trace time: what `auto` decides on.
    let mut traced: Vec<Option<f64>> = vec![None; policies.len()];
    for (frame, t) in frame_times(frames, animator.duration()).into_iter().enumerate() {
        animator.pose_at(t);
        let (deformed, poses) = (animator.deformed_groups(), animator.poses());
        rebuild.update(deformed, poses, &UpdatePolicy::Rebuild, None);
        let camera = Camera::for_animator(animator, rebuild.bounds(), w as f32 / h as f32);
        let rays = ray_set(&rebuild, &camera, w, h);
        for (((world, tally), policy), trace_ms) in worlds.iter_mut().zip(&mut tallies).zip(policies).zip(&mut traced) {
            let stats = world.update(deformed, poses, policy, *trace_ms);
            tally.worst_sah_ratio = tally.worst_sah_ratio.max(stats.worst_sah_ratio());
            tally.invalid_trees += count_invalid(world, policy);
            let start = std::time::Instant::now();
            let (n, first) = compare(world, &rebuild, &rays);
            *trace_ms = Some(kinema_trace::ms_since(start));
            tally.rays += rays.len() as u64;
            for r in &rays {
                tally.by_kind[r.kind.index()] += 1;
            }
            tally.mismatches += n;
            if tally.first.is_none() {
                tally.first = first.map(|(ray, refit, rebuild)| Mismatch {
                    preset,
                    policy: *policy,
                    frame,
                    t,
                    ray,
                    refit,
                    rebuild,
                });
            }
        }
        bar.inc(1);
    }
    Ok(tallies)
}

/// Traces `rays` through both worlds: the number of rays whose outcomes differ, and the
/// first such ray with both outcomes.
fn compare(a: &World, b: &World, rays: &[TaggedRay]) -> (u64, Option<(TaggedRay, Outcome, Outcome)>) {
    let diffs: Vec<(usize, Outcome, Outcome)> = rays
        .par_iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let (x, y) = (trace(a, r), trace(b, r));
            (!x.same(&y)).then_some((i, x, y))
        })
        .collect();
    let first = diffs.iter().min_by_key(|d| d.0).map(|&(i, x, y)| (rays[i], x, y));
    (diffs.len() as u64, first)
}

/// BLASes and TLAS of `w` that fail their structural checks (each printed).
fn count_invalid(w: &World, policy: &UpdatePolicy) -> u64 {
    let mut bad = 0;
    for (i, b) in w.blases().iter().enumerate() {
        if let Err(e) = b.validate() {
            eprintln!("BLAS {i} updated by {policy} is invalid: {e}");
            bad += 1;
        }
    }
    if let Err(e) = w.tlas().validate(w.blases(), w.instances()) {
        eprintln!("TLAS is invalid: {e}");
        bad += 1;
    }
    bad
}

fn print_mismatch(m: &Mismatch) {
    let r = &m.ray;
    println!(
        "first mismatch: builder {}, policy {}, frame {} (t {:.4} s), pixel ({}, {}), {} ray from {} along {}",
        m.preset,
        m.policy,
        m.frame,
        m.t,
        r.pixel.0,
        r.pixel.1,
        r.kind.name(),
        r.ray.origin,
        r.ray.dir
    );
    println!("  {:8} {:?}", format!("{}:", m.policy), m.refit);
    println!("  rebuild: {:?}", m.rebuild);
}

fn progress(len: u64) -> ProgressBar {
    let bar = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template("verify {bar:40} {pos}/{len} frames, {elapsed} elapsed") {
        bar.set_style(style);
    }
    bar
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinema_trace::{ClipSelection, TriangleTest};

    #[test]
    fn a_different_triangle_test_is_caught() {
        let scene = kinema_scene::procedural::default_scene();
        let mt = WorldConfig { triangle_test: TriangleTest::MollerTrumbore, ..WorldConfig::default() };
        let a = World::posed(&scene, ClipSelection::One(0), 0.3, &WorldConfig::default()).unwrap();
        let b = World::posed(&scene, ClipSelection::One(0), 0.3, &mt).unwrap();
        let camera = Camera::first_or_framing(&scene, &scene.rest_world_matrices(), a.bounds(), 2.0);
        let rays = ray_set(&a, &camera, 32, 16);
        let (n, first) = compare(&a, &b, &rays);
        assert!(n > 0 && first.is_some(), "Möller–Trumbore hits differ in their low bits");
        let (n, first) = compare(&a, &a, &rays);
        assert!(n == 0 && first.is_none());
    }
}
