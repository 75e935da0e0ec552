//! The whole per-frame loop in one place: clip -> pose -> deformed meshes -> world update ->
//! render, with each stage timed. The CLI, the viewer and the benches all drive this.

use crate::camera::Camera;
use crate::film::Film;
use crate::render::{render, RenderSettings, RenderStats};
use crate::stats::FrameStats;
use crate::world::{UpdatePolicy, World, WorldConfig};
use crate::TraceError;
use kinema_anim::{deform, evaluate, AnimationSet, ClipSelection, Deformed, MotionPlan, Pose};
use kinema_scene::Scene;
use std::time::Instant;

/// A scene with its animation state and world: everything one frame needs.
#[derive(Clone, Debug)]
pub struct Pipeline {
    /// The scene (immutable).
    pub scene: Scene,
    /// The scene's clips as typed curves.
    pub anims: AnimationSet,
    /// The clip(s) playing.
    pub clip: ClipSelection,
    /// What moves and how, for `clip`.
    pub plan: MotionPlan,
    /// The current pose.
    pub pose: Pose,
    /// The current deformed vertices.
    pub deformed: Deformed,
    /// The traced world at the current pose.
    pub world: World,
}

impl Pipeline {
    /// Prepares `scene` to play `clip` (a clip index past the end plays nothing) with a world
    /// built by `config`, posed at time 0 (the first [`Pipeline::update`] poses it anew).
    ///
    /// # Errors
    /// Invalid clips ([`TraceError::Anim`]) or meshes a BVH cannot hold ([`TraceError::Bvh`]);
    /// a panic below (a bug) is caught and returned as [`TraceError::Internal`].
    pub fn new(scene: Scene, clip: ClipSelection, config: &WorldConfig) -> Result<Self, TraceError> {
        let (anims, plan, world, deformed) = kinema_scene::guard::catch_panic(|| -> Result<_, TraceError> {
            let anims = AnimationSet::new(&scene)?;
            let plan = MotionPlan::new(&scene, &anims, clip);
            let world = World::new(&scene, &plan, config)?;
            let deformed = Deformed::new(&scene, &plan);
            Ok((anims, plan, world, deformed))
        })
        .unwrap_or_else(|m| Err(TraceError::Internal(m)))?;
        let pose = Pose::rest(&scene);
        Ok(Pipeline { scene, anims, clip, plan, pose, deformed, world })
    }

    /// Seconds of the playing clip (0 without animation).
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.anims.duration(self.clip)
    }

    /// Switches to another clip: new motion plan and world (same configuration).
    ///
    /// # Errors
    /// As [`Pipeline::new`]; on error nothing changes.
    pub fn set_clip(&mut self, clip: ClipSelection) -> Result<(), TraceError> {
        let (plan, world, deformed) = kinema_scene::guard::catch_panic(|| -> Result<_, TraceError> {
            let plan = MotionPlan::new(&self.scene, &self.anims, clip);
            let world = World::new(&self.scene, &plan, self.world.config())?;
            let deformed = Deformed::new(&self.scene, &plan);
            Ok((plan, world, deformed))
        })
        .unwrap_or_else(|m| Err(TraceError::Internal(m)))?;
        (self.clip, self.plan, self.world, self.deformed) = (clip, plan, world, deformed);
        Ok(())
    }

    /// Rebuilds the world with another configuration (builder preset, triangle test).
    ///
    /// # Errors
    /// As [`Pipeline::new`]; on error nothing changes.
    pub fn set_config(&mut self, config: &WorldConfig) -> Result<(), TraceError> {
        self.world = World::new(&self.scene, &self.plan, config)?;
        self.deformed = Deformed::new(&self.scene, &self.plan);
        Ok(())
    }

    /// Poses the scene at clip time `t` (seconds; the clip's own clamping applies), deforms,
    /// and updates the world under `policy`. The returned stats have no trace figures yet.
    pub fn update(&mut self, t: f32, policy: &UpdatePolicy) -> FrameStats {
        let t0 = Instant::now();
        evaluate(&self.scene, &self.anims, self.clip, t, &mut self.pose);
        let t1 = Instant::now();
        deform(&self.scene, &self.pose, &self.plan, &mut self.deformed);
        let t2 = Instant::now();
        let update = self.world.update(&self.deformed, &self.pose, policy);
        FrameStats {
            t,
            animate_ms: (t1 - t0).as_secs_f64() * 1e3,
            deform_ms: (t2 - t1).as_secs_f64() * 1e3,
            blas_ms: update.blas_ms,
            refits: update.refits,
            rebuilds: update.rebuilds,
            tlas_ms: update.tlas_ms,
            update,
            ..Default::default()
        }
    }

    /// Renders into `film` (adding `settings.spp` samples), records the trace time for the
    /// `Auto` policy, and fills `frame`'s trace figures.
    pub fn render(
        &mut self,
        camera: &Camera,
        settings: &RenderSettings,
        film: &mut Film,
        frame: &mut FrameStats,
    ) -> RenderStats {
        let r = render(&self.world, camera, settings, film);
        self.world.record_trace_ms(r.ms);
        frame.set_render(&r);
        r
    }

    /// glTF camera `index` at the current pose, if the scene has it.
    #[must_use]
    pub fn scene_camera(&self, index: usize) -> Option<Camera> {
        Camera::from_scene(&self.scene, index, &self.pose.world)
    }

    /// The scene's first camera at the current pose, or one framing the world's bounds.
    #[must_use]
    pub fn default_camera(&self, aspect: f32) -> Camera {
        self.scene_camera(0).unwrap_or_else(|| Camera::frame(self.world.bounds(), 40f32.to_radians(), aspect))
    }
}
