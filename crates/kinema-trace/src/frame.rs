//! One frame, top to bottom, and its one record.
//!
//! ```text
//!  clip time t ──► Animator::pose_at ──► pose, deformed vertices        (kinema-anim)
//!                                            │  (read by every world)
//!  trace time of the previous frame ──► World::update ──► UpdateStats   (BLAS, TLAS)
//!                                            │
//!  camera, settings ──────────────────► render ──► RenderStats, film    (one or more passes)
//!                                            │
//!  the app ────────────────────────────► present ──► present_ms         (viewer only)
//! ```
//!
//! Every stage takes its inputs as arguments and returns what it measured by value; the
//! caller carries the trace time of one frame into the next [`World::update`] (the `Auto`
//! policy's cost model) and nothing else flows back. [`update_world`] runs the first two
//! stages for one world; `verify` and `bench` pose once and update several worlds from the
//! same [`Animator`].

use crate::render::RenderStats;
use crate::world::{UpdatePolicy, UpdateStats, World, WorldConfig};
use crate::TraceError;
pub use kinema_anim::ms_since;
use kinema_anim::{deform, evaluate, AnimationSet, Animator, ClipSelection, Deformed, MotionPlan, Pose, PoseTimes};
use kinema_scene::Scene;
use std::fmt;

/// Everything one frame measured, returned by value. Times are wall-clock milliseconds.
///
/// Derived figures (stage sums, rates, per-ray counts) are methods, so no figure is
/// computed in two places.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameRecord {
    /// Clip time of the frame, seconds.
    pub t: f32,
    /// Evaluating the clip into a pose, ms.
    pub animate_ms: f64,
    /// Skinning and morphing, ms.
    pub deform_ms: f64,
    /// The world update: BLAS and TLAS times, per-BLAS records (empty when the frame did not
    /// update the world, e.g. a still image being refined).
    pub update: UpdateStats,
    /// The render of this frame, all passes together (zero before a render). Its
    /// `traversal` counts are non-zero only when counting was on (statistics mode).
    pub render: RenderStats,
    /// Showing the frame (viewer: UI pass, upload, present), ms; 0 elsewhere.
    pub present_ms: f64,
}

impl FrameRecord {
    /// The record of a frame posed at `t` in `pose` and updated with `update`.
    #[must_use]
    pub fn posed(t: f32, pose: PoseTimes, update: UpdateStats) -> Self {
        FrameRecord { t, animate_ms: pose.animate_ms, deform_ms: pose.deform_ms, update, ..Default::default() }
    }

    /// Adds one render pass (time, samples, rays, counters).
    pub fn add_render(&mut self, pass: &RenderStats) {
        self.render.accumulate(pass);
    }

    /// BLAS refits and rebuilds, ms.
    #[must_use]
    pub fn blas_ms(&self) -> f64 {
        self.update.blas_ms
    }

    /// Placing instances and rebuilding the TLAS, ms.
    #[must_use]
    pub fn tlas_ms(&self) -> f64 {
        self.update.tlas_ms
    }

    /// Tracing the image (all passes), ms.
    #[must_use]
    pub fn trace_ms(&self) -> f64 {
        self.render.ms
    }

    /// Everything before the trace: animate, deform, BLAS, TLAS, ms.
    #[must_use]
    pub fn update_ms(&self) -> f64 {
        self.animate_ms + self.deform_ms + self.blas_ms() + self.tlas_ms()
    }

    /// Sum of every stage (present included), ms.
    #[must_use]
    pub fn total_ms(&self) -> f64 {
        self.update_ms() + self.trace_ms() + self.present_ms
    }

    /// BLASes refitted.
    #[must_use]
    pub fn refits(&self) -> u32 {
        self.update.refits
    }

    /// BLASes rebuilt.
    #[must_use]
    pub fn rebuilds(&self) -> u32 {
        self.update.rebuilds
    }

    /// Rays traced (all kinds).
    #[must_use]
    pub fn rays(&self) -> u64 {
        self.render.rays()
    }

    /// Millions of rays per second of trace time (0 before a render).
    #[must_use]
    pub fn mrays_per_s(&self) -> f64 {
        self.render.mrays_per_s()
    }

    /// The largest SAH ratio (now over right after the last rebuild) of the deforming
    /// BLASes; 1 without any.
    #[must_use]
    pub fn worst_sah_ratio(&self) -> f32 {
        self.update.worst_sah_ratio()
    }

    /// BVH nodes visited per counted ray (0 when nothing was counted).
    #[must_use]
    pub fn nodes_per_ray(&self) -> f64 {
        self.render.traversal.nodes_per_ray()
    }

    /// Primitives tested per counted ray (0 when nothing was counted).
    #[must_use]
    pub fn prims_per_ray(&self) -> f64 {
        self.render.traversal.prims_per_ray()
    }

    /// The stage times in [`FrameRecord::STAGES`] order, ms.
    #[must_use]
    pub fn stages(&self) -> [f64; 6] {
        [self.animate_ms, self.deform_ms, self.blas_ms(), self.tlas_ms(), self.trace_ms(), self.present_ms]
    }

    /// Names of [`FrameRecord::stages`].
    pub const STAGES: [&'static str; 6] = ["animate", "deform", "BLAS", "TLAS", "trace", "present"];
}

impl fmt::Display for FrameRecord {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "t {:.3}s: animate {:.2} ms, deform {:.2} ms, BLAS {:.2} ms ({} refits, {} rebuilds), TLAS {:.2} ms, \
             trace {:.2} ms ({} rays, {:.1} Mrays/s), total {:.2} ms",
            self.t,
            self.animate_ms,
            self.deform_ms,
            self.blas_ms(),
            self.refits(),
            self.rebuilds(),
            self.tlas_ms(),
            self.trace_ms(),
            self.rays(),
            self.mrays_per_s(),
            self.total_ms()
        )
    }
}

/// The first two stages of a frame for one world: poses `animator` at clip time `t`, then
/// updates `world` from that pose under `policy`, given the previous frame's trace time
/// (`None` before the first render; see [`World::update`]). The record has no render yet.
///
/// `world` must have been made for `animator`'s scene and plan ([`World::new`]); a world of
/// another plan skips the meshes that do not match (its records say so).
pub fn update_world(
    animator: &mut Animator,
    world: &mut World,
    t: f32,
    policy: &UpdatePolicy,
    last_trace_ms: Option<f64>,
) -> FrameRecord {
    let pose = animator.pose_at(t);
    let update = world.update(animator.deformed_groups(), animator.poses(), policy, last_trace_ms);
    FrameRecord::posed(t, pose, update)
}

impl World {
    /// The world of `scene` posed at clip time `t` of `clip` (seconds) with one update: a
    /// still image's world, in one call. Deforming meshes are built over the posed vertices.
    ///
    /// # Errors
    /// As [`World::new`], and [`TraceError::Anim`] for invalid clips.
    pub fn posed(scene: &Scene, clip: ClipSelection, t: f32, config: &WorldConfig) -> Result<World, TraceError> {
        let anims = AnimationSet::new(scene)?;
        let plan =
            kinema_scene::guard::catch_panic(|| MotionPlan::new(scene, &anims, clip)).map_err(TraceError::Internal)?;
        let mut world = World::new(scene, &plan, config)?;
        let mut pose = Pose::rest(scene);
        let mut deformed = Deformed::new(scene, &plan);
        evaluate(scene, &anims, clip, t, &mut pose);
        deform(scene, &pose, &plan, &mut deformed);
        world.update(std::slice::from_ref(&deformed), std::slice::from_ref(&pose), &UpdatePolicy::Rebuild, None);
        Ok(world)
    }
}

/// Sums over a run of frames.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameTotals {
    /// Frames added.
    pub frames: u32,
    /// Stage times, refit/rebuild counts and render totals summed over the frames (the
    /// per-BLAS records are not kept).
    pub sum: FrameRecord,
    /// Worst SAH ratio seen over all frames and deforming BLASes (1 without any).
    pub worst_sah_ratio: f32,
}

impl FrameTotals {
    /// Adds one frame.
    pub fn add(&mut self, r: &FrameRecord) {
        self.frames += 1;
        let s = &mut self.sum;
        s.animate_ms += r.animate_ms;
        s.deform_ms += r.deform_ms;
        s.update.blas_ms += r.update.blas_ms;
        s.update.tlas_ms += r.update.tlas_ms;
        s.update.refits += r.update.refits;
        s.update.rebuilds += r.update.rebuilds;
        s.render.accumulate(&r.render);
        s.present_ms += r.present_ms;
        self.worst_sah_ratio = self.worst_sah_ratio.max(r.worst_sah_ratio());
    }

    /// Mean total frame time, ms (0 without frames).
    #[must_use]
    pub fn mean_frame_ms(&self) -> f64 {
        self.sum.total_ms() / f64::from(self.frames.max(1))
    }

    /// Frames per second from the mean total (0 without frames).
    #[must_use]
    pub fn fps(&self) -> f64 {
        let ms = self.mean_frame_ms();
        if ms > 0.0 {
            1e3 / ms
        } else {
            0.0
        }
    }
}

impl fmt::Display for FrameTotals {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = f64::from(self.frames.max(1));
        let s = &self.sum;
        writeln!(f, "frames: {}", self.frames)?;
        writeln!(f, "  animate  {:8.3} ms/frame", s.animate_ms / n)?;
        writeln!(f, "  deform   {:8.3} ms/frame", s.deform_ms / n)?;
        writeln!(
            f,
            "  BLAS     {:8.3} ms/frame  ({} refits, {} rebuilds in all; worst SAH ratio {:.3})",
            s.blas_ms() / n,
            s.refits(),
            s.rebuilds(),
            self.worst_sah_ratio.max(1.0)
        )?;
        writeln!(f, "  TLAS     {:8.3} ms/frame", s.tlas_ms() / n)?;
        writeln!(
            f,
            "  trace    {:8.3} ms/frame  ({:.0} rays/frame, {:.1} Mrays/s)",
            s.trace_ms() / n,
            s.rays() as f64 / n,
            s.mrays_per_s()
        )?;
        write!(f, "  total    {:8.3} ms/frame  ({:.1} frames/s)", self.mean_frame_ms(), self.fps())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(trace: f64, blas: f64, sah: f32) -> FrameRecord {
        let rec = crate::BlasRecord {
            name: "m".into(),
            primitives: 1,
            deforming: true,
            action: crate::BlasAction::Refit,
            reason: crate::Reason::Never,
            ms: blas,
            sah,
            sah_at_rebuild: 1.0,
            refits_since: 1,
            rotations: 0,
            lost_ms: 0.0,
            bounds: kinema_bvh::Aabb::EMPTY,
        };
        let update =
            UpdateStats { blas: vec![rec], blas_ms: blas, tlas_ms: 0.5, refits: 1, rebuilds: 0, ..Default::default() };
        let mut r = FrameRecord::posed(0.5, PoseTimes { animate_ms: 0.25, deform_ms: 1.0 }, update);
        let pass = RenderStats { ms: trace, samples: 1, primary_rays: 1000, ..Default::default() };
        r.add_render(&pass);
        r.add_render(&pass);
        r
    }

    #[test]
    fn derived_figures_come_from_the_stages() {
        let r = frame(2.0, 3.0, 1.25);
        assert_eq!(r.trace_ms(), 4.0, "two passes add up");
        assert_eq!(r.rays(), 2000);
        assert_eq!(r.update_ms(), 0.25 + 1.0 + 3.0 + 0.5);
        assert_eq!(r.total_ms(), 4.75 + 4.0);
        assert_eq!(r.stages().iter().sum::<f64>(), r.total_ms());
        assert_eq!(r.mrays_per_s(), 0.5);
        assert_eq!(r.worst_sah_ratio(), 1.25);
    }

    #[test]
    fn totals_sum_frames_and_keep_the_worst_ratio() {
        let mut t = FrameTotals::default();
        t.add(&frame(2.0, 3.0, 1.5));
        t.add(&frame(6.0, 1.0, 1.25));
        assert_eq!(t.frames, 2);
        assert_eq!(t.sum.trace_ms(), 16.0);
        assert_eq!(t.sum.blas_ms(), 4.0);
        assert_eq!(t.sum.refits(), 2);
        assert_eq!(t.worst_sah_ratio, 1.5);
        assert_eq!(t.mean_frame_ms(), (16.0 + 4.0 + 2.0 * 1.75) / 2.0);
        assert!((t.fps() - 1e3 / t.mean_frame_ms()).abs() < 1e-9);
    }
}
