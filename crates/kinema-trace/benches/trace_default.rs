//! The embedded default scene at 640x360, Whitted, 1 spp, animated: each frame evaluates
//! the clip, deforms the tentacle, updates the BLASes (refit, `auto` policy) and TLAS, and
//! traces. Prints frames/s and the per-stage breakdown.
//!
//! `cargo bench -p kinema-trace --bench trace_default [-- FRAMES [WIDTHxHEIGHT [POLICY [MODE]]]]`

use clap::Parser;
use kinema_trace::{
    render, update_world, Animator, Camera, ClipSelection, Film, FrameTotals, RenderMode, RenderSettings, UpdatePolicy,
    World, WorldConfig,
};
use std::sync::Arc;
use std::time::Instant;

/// `trace_default` arguments, all positional and optional (`cargo bench` adds `--bench`).
#[derive(Parser, Debug)]
struct Args {
    /// Frames to time (after 10 untimed warm-up frames).
    #[arg(default_value_t = 240)]
    frames: u32,
    /// Image size, WIDTHxHEIGHT.
    #[arg(default_value = "640x360", value_parser = parse_size)]
    size: (u32, u32),
    /// BLAS update policy: refit, rebuild, every:N, sah:R or auto.
    #[arg(default_value = "auto")]
    policy: UpdatePolicy,
    /// Render mode: whitted, path or a debug view.
    #[arg(default_value = "whitted")]
    mode: RenderMode,
    /// Passed by `cargo bench` to every bench; ignored.
    #[arg(long, hide = true)]
    bench: bool,
}

/// `WxH` with both sides above zero.
fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("expected WIDTHxHEIGHT, not {s:?}");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    match (w.parse(), h.parse()) {
        (Ok(w), Ok(h)) if w > 0 && h > 0 => Ok((w, h)),
        _ => Err(bad()),
    }
}

fn main() {
    let Args { frames, size: (w, h), policy, mode, .. } = Args::parse();
    let scene = Arc::new(kinema_scene::procedural::default_scene());
    let mut animator = Animator::new(scene, ClipSelection::One(0)).expect("default scene");
    let mut world = World::new(animator.scene(), animator.plan(), &WorldConfig::default()).expect("default scene");
    // What the policy needs once the clip is chosen (`tsah:K`'s and `auto`'s clip-aware trees).
    // (It leaves the animator at a sampled time: posed again at 0 for the camera.)
    if kinema_trace::prepare_policy(&mut world, &mut animator, &policy).is_some() {
        animator.pose_at(0.0);
    }
    let settings = RenderSettings { mode, ..Default::default() };
    let mut film = Film::new(w, h);
    let camera =
        Camera::first_or_framing(animator.scene(), &animator.pose().world, world.bounds(), w as f32 / h as f32);
    let mut trace_ms = None;
    let mut frame = |i: u32, film: &mut Film| {
        let mut f = update_world(&mut animator, &mut world, i as f32 / 30.0, &policy, trace_ms);
        film.clear();
        f.add_render(&render(&world, &camera, &settings, film));
        trace_ms = Some(f.trace_ms());
        f
    };
    // Warm up: first update (rebuilds), caches, thread pool.
    for i in 0..10 {
        frame(i, &mut film);
    }
    let mut summary = FrameTotals::default();
    let mut last = kinema_trace::RenderStats::default();
    let cpu0 = process_cpu_s();
    let start = Instant::now();
    for i in 0..frames {
        let f = frame(i, &mut film);
        summary.add(&f);
        last = f.render;
    }
    let wall = start.elapsed().as_secs_f64();
    let cpu = process_cpu_s().zip(cpu0).map(|(b, a)| b - a);
    println!(
        "default scene {w}x{h} {mode} 1 spp, policy {policy}, {} threads, {frames} frames",
        rayon::current_num_threads()
    );
    println!("{summary}");
    println!(
        "rays (last frame): {} primary, {} secondary, {} shadow",
        last.primary_rays, last.secondary_rays, last.shadow_rays
    );
    println!("wall clock: {:.1} frames/s ({:.3} ms/frame)", f64::from(frames) / wall, wall * 1e3 / f64::from(frames));
    if let Some(cpu) = cpu {
        let threads = rayon::current_num_threads() as f64;
        println!(
            "CPU time: {:.3} ms/frame over all threads; {:.1} frames/s if {threads} cores were this process's alone",
            cpu * 1e3 / f64::from(frames),
            f64::from(frames) / (cpu / threads)
        );
    }
}

/// User + system CPU seconds of this process (Linux `/proc/self/stat`; `None` elsewhere).
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    // USER_HZ is 100 on every Linux this runs on.
    Some(ticks / 100.0)
}
