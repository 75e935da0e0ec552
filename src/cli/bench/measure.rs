//! Running update policies with builders over the clip and recording each frame.

use super::rays::{primary_rays, traversal_cost};
use anyhow::Context;
use kinema_scene::Scene;
use kinema_trace::{
    render, Camera, ClipSelection, Film, FrameStats, Pipeline, Preset, RenderSettings, RenderStats, TraversalStats,
    UpdatePolicy, WorldConfig,
};
use serde::{Deserialize, Serialize};

/// One frame of one policy's run. Times are wall-clock milliseconds.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FrameRecord {
    /// Clip time, seconds.
    pub t: f32,
    /// Evaluating the clip into a pose.
    pub animate_ms: f64,
    /// Skinning and morphing.
    pub deform_ms: f64,
    /// BLAS refits and rebuilds (the policy's work).
    pub update_ms: f64,
    /// Placing instances and rebuilding the TLAS.
    pub tlas_ms: f64,
    /// Rendering the image.
    pub trace_ms: f64,
    /// Sum of the five stages.
    pub total_ms: f64,
    /// BLASes refitted this frame.
    pub refits: u32,
    /// BLASes rebuilt this frame.
    pub rebuilds: u32,
    /// Worst SAH cost over deforming BLASes relative to right after their last rebuild.
    pub sah_ratio: f32,
    /// BVH nodes visited per primary ray (TLAS and BLAS).
    pub nodes_per_ray: f64,
    /// Primitives tested per primary ray.
    pub prims_per_ray: f64,
    /// Rays the render traced (primary, secondary, shadow).
    pub rays: u64,
    /// Millions of rays per second of trace time.
    pub mrays_per_s: f64,
}

/// What every run of a bench shares.
#[derive(Clone, Debug)]
pub struct RunSpec<'a> {
    /// The scene (cloned into each run's pipeline).
    pub scene: &'a Scene,
    /// The clip played.
    pub clip: ClipSelection,
    /// Clip time of each frame, seconds.
    pub times: &'a [f32],
    /// Image size.
    pub size: (u32, u32),
    /// Render settings (mode, spp, depth, seed).
    pub settings: RenderSettings,
    /// Primary rays through every `stride`-th pixel are counted for nodes/primitives per ray.
    pub count_stride: u32,
}

/// One run in progress: its policy and pipeline, and the frames recorded so far.
struct Run {
    policy: UpdatePolicy,
    pipe: Pipeline,
    frames: Vec<FrameRecord>,
}

/// Runs every `(builder, policy)` of `pairs` over `spec.times` side by side: each frame, every
/// run is updated by its policy, then all are rendered in turn `repeat` times (the fastest
/// render of each counts), so a slow spell of a busy machine hits every policy alike. `tick`
/// is called after each frame of each run.
///
/// # Errors
/// A scene no BVH can hold.
pub fn run_interleaved(
    spec: &RunSpec,
    pairs: &[(Preset, UpdatePolicy)],
    repeat: u32,
    mut tick: impl FnMut(),
) -> anyhow::Result<Vec<Vec<FrameRecord>>> {
    let mut runs = Vec::with_capacity(pairs.len());
    for &(b, policy) in pairs {
        let pipe = Pipeline::new(spec.scene.clone(), spec.clip, &WorldConfig::with_preset(b))
            .context("cannot prepare the scene")?;
        runs.push(Run { policy, pipe, frames: Vec::with_capacity(spec.times.len()) });
    }
    let (w, h) = spec.size;
    for (i, &t) in spec.times.iter().enumerate() {
        // Rotate the order each frame: no policy always runs first (or right after another).
        let order: Vec<usize> = (0..runs.len()).map(|k| (i + k) % runs.len()).collect();
        let mut frames: Vec<(FrameStats, Camera, Option<RenderStats>)> = Vec::with_capacity(runs.len());
        for &k in &order {
            let run = &mut runs[k];
            let stats = run.pipe.update(t, &run.policy);
            frames.push((stats, run.pipe.default_camera(w as f32 / h as f32), None));
        }
        for _ in 0..repeat.max(1) {
            for (&k, (_, camera, best)) in order.iter().zip(&mut frames) {
                let r = render(&runs[k].pipe.world, camera, &spec.settings, &mut Film::new(w, h));
                if best.is_none_or(|b| r.ms < b.ms) {
                    *best = Some(r);
                }
            }
        }
        for (&k, (mut stats, camera, best)) in order.iter().zip(frames) {
            let run = &mut runs[k];
            let r = best.unwrap_or_default();
            run.pipe.world.record_trace_ms(r.ms);
            stats.set_render(&r);
            let cost = traversal_cost(&run.pipe.world, &primary_rays(&camera, w, h, spec.count_stride));
            run.frames.push(record(t, &stats, &cost));
            tick();
        }
    }
    Ok(runs.into_iter().map(|r| r.frames).collect())
}

/// The record of one frame from its stats (render included) and traversal counts.
fn record(t: f32, stats: &FrameStats, cost: &TraversalStats) -> FrameRecord {
    FrameRecord {
        t,
        animate_ms: stats.animate_ms,
        deform_ms: stats.deform_ms,
        update_ms: stats.blas_ms,
        tlas_ms: stats.tlas_ms,
        trace_ms: stats.trace_ms,
        total_ms: stats.total_ms(),
        refits: stats.refits,
        rebuilds: stats.rebuilds,
        sah_ratio: stats.update.worst_sah_ratio(),
        nodes_per_ray: cost.nodes_per_ray(),
        prims_per_ray: cost.prims_per_ray(),
        rays: stats.rays,
        mrays_per_s: stats.mrays_per_s(),
    }
}
