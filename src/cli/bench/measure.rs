//! Running update policies with builders over the clip and recording each frame.

use super::decisions::BlasDecisions;
use super::rays::{primary_rays, traversal_cost};
use crate::cli::frame_row::FrameRow;
use anyhow::Context;
use kinema_scene::Scene;
use kinema_trace::{
    prepare_policy, render, Animator, Camera, ClipSelection, CrowdSpec, Film, FrameRecord, LastTrace, Preset,
    RenderSettings, RenderStats, UpdatePolicy, VertexPrecision, World, WorldConfig,
};
use std::sync::Arc;

/// What every run of a bench shares.
#[derive(Clone, Debug)]
pub struct RunSpec<'a> {
    /// The scene, shared by every run's world (posed once per frame for all of them).
    pub scene: &'a Arc<Scene>,
    /// The clip played.
    pub clip: ClipSelection,
    /// The crowd played, if any.
    pub crowd: Option<CrowdSpec>,
    /// Clip time of each frame, seconds.
    pub times: &'a [f32],
    /// Image size.
    pub size: (u32, u32),
    /// Render settings (mode, spp, depth, seed).
    pub settings: RenderSettings,
    /// How the BLASes store their vertices.
    pub vertices: VertexPrecision,
    /// Primary rays through every `stride`-th pixel are counted for nodes/primitives per ray.
    pub count_stride: u32,
}

/// One run in progress: its policy and world, the trace time its next update is told, and
/// the frames recorded so far.
struct Run {
    policy: UpdatePolicy,
    builder: Preset,
    world: World,
    /// The last frame's trace, as the next update is told it.
    last: LastTrace,
    frames: Vec<FrameRow>,
    /// One-off preparation for the clip (`tsah:K`: sampling and building), ms.
    prepare_ms: f64,
    decisions: Vec<BlasDecisions>,
}

/// One run's frames, its one-off preparation time (ms; 0 for most policies) and what it
/// decided per deforming BLAS.
pub type RunFrames = (Vec<FrameRow>, f64, Vec<BlasDecisions>);

/// Runs every `(builder, policy)` of `pairs` over `spec.times` side by side: each frame the
/// scene is posed once, every run's world is updated from that pose by its policy, then all
/// are rendered in turn `repeat` times (the fastest render of each counts), so a slow spell
/// of a busy machine hits every policy alike. Each frame's record carries the shared pose's
/// animate and deform times. `tick` is called after each frame of each run.
///
/// # Errors
/// Invalid clips, or a scene no BVH can hold.
pub fn run_interleaved(
    spec: &RunSpec,
    pairs: &[(Preset, UpdatePolicy)],
    repeat: u32,
    mut tick: impl FnMut(),
) -> anyhow::Result<Vec<RunFrames>> {
    let mut animator =
        Animator::playing(Arc::clone(spec.scene), spec.clip, spec.crowd).context("cannot prepare the clips")?;
    let mut runs = Vec::with_capacity(pairs.len());
    for &(b, policy) in pairs {
        let mut config = WorldConfig::with_preset(b);
        config.build.vertices = spec.vertices;
        let mut world = World::new(animator.scene(), animator.plan(), &config).context("cannot prepare the scene")?;
        let prepare_ms = prepare_policy(&mut world, &mut animator, &policy).map_or(0.0, |s| s.ms + s.sample_ms);
        let frames = Vec::with_capacity(spec.times.len());
        runs.push(Run {
            policy,
            builder: b,
            world,
            last: LastTrace::default(),
            frames,
            prepare_ms,
            decisions: Vec::new(),
        });
    }
    let (w, h) = spec.size;
    for (i, &t) in spec.times.iter().enumerate() {
        let posed = animator.pose_at(t);
        // Rotate the order each frame: no policy always runs first (or right after another).
        let order: Vec<usize> = (0..runs.len()).map(|k| (i + k) % runs.len()).collect();
        let mut frames: Vec<(FrameRecord, Camera, Option<RenderStats>)> = Vec::with_capacity(runs.len());
        let mut fresh = FreshSah::default();
        for &k in &order {
            let run = &mut runs[k];
            let update =
                run.world.update_traced(animator.deformed_groups(), animator.poses(), &run.policy, run.last.cost());
            super::decisions::tally(&mut run.decisions, &update);
            let camera = Camera::for_animator(&animator, run.world.bounds(), w as f32 / h as f32);
            frames.push((FrameRecord::posed(t, posed, update), camera, None));
        }
        for _ in 0..repeat.max(1) {
            for (&k, (_, camera, best)) in order.iter().zip(&mut frames) {
                let r = render(&runs[k].world, camera, &spec.settings, &mut Film::new(w, h));
                if best.is_none_or(|b| r.ms < b.ms) {
                    *best = Some(r);
                }
            }
        }
        for (&k, (mut record, camera, best)) in order.iter().zip(frames) {
            let run = &mut runs[k];
            record.add_render(&best.unwrap_or_default());
            // Outside the timed render, as the viewer and `kinema render` do after theirs.
            run.last.record(&run.world, &camera, (w, h), record.trace_ms(), &run.policy);
            // Nodes and primitives per primary ray, counted apart from the timed renders.
            record.render.traversal = traversal_cost(&run.world, &primary_rays(&camera, w, h, spec.count_stride));
            let mut row = FrameRow::from(&record);
            row.sah_vs_fresh = fresh.worst_ratio(run, &record.update);
            run.frames.push(row);
            tick();
        }
    }
    Ok(runs.into_iter().map(|r| (r.frames, r.prepare_ms, r.decisions)).collect())
}

/// The SAH cost of a fresh build of each deforming BLAS at this frame's pose, made once per
/// builder and shared by every exact policy (their BLASes hold the same triangles); a lossy
/// run (`stale:N`) holds an older shape and gets its own.
#[derive(Default)]
struct FreshSah {
    /// `(builder, BLAS index)` to the fresh SAH cost.
    costs: std::collections::HashMap<(Preset, usize), f32>,
}

impl FreshSah {
    /// The worst SAH cost now over a fresh build's, over the run's deforming BLASes (1
    /// without any).
    fn worst_ratio(&mut self, run: &Run, update: &kinema_trace::UpdateStats) -> f32 {
        let lossy = matches!(run.policy, UpdatePolicy::Stale(_));
        let blases = run.world.blases();
        let mut worst = 1.0f32;
        for (i, rec) in update.blas.iter().enumerate().filter(|(_, r)| r.deforming) {
            let Some(blas) = blases.get(i) else { continue };
            let fresh_of = || blas.fresh_rebuild().map_or(0.0, |b| b.sah_cost());
            let fresh = if lossy { fresh_of() } else { *self.costs.entry((run.builder, i)).or_insert_with(fresh_of) };
            if fresh > 0.0 {
                worst = worst.max(rec.sah / fresh);
            }
        }
        worst
    }
}
