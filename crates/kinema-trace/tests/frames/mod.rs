//! One animator and one world played frame by frame, for tests that drive the frame stages
//! the way `kinema render` does: the trace time of each frame goes to the next update.

#![allow(dead_code)]

use kinema_scene::Scene;
use kinema_trace::{
    render, update_world, Animator, Camera, ClipSelection, Film, FrameRecord, RenderSettings, RenderStats, TraceError,
    UpdatePolicy, World, WorldConfig,
};
use std::sync::Arc;

/// A scene's animator and world, and the trace time the next update is told.
pub struct Frames {
    pub animator: Animator,
    pub world: World,
    last_trace_ms: Option<f64>,
}

impl Frames {
    /// `scene` playing `clip`, its world built by `config`.
    pub fn new(scene: Scene, clip: ClipSelection, config: &WorldConfig) -> Result<Frames, TraceError> {
        let animator = Animator::new(Arc::new(scene), clip)?;
        let world = World::new(animator.scene(), animator.plan(), config)?;
        Ok(Frames { animator, world, last_trace_ms: None })
    }

    /// Poses at clip time `t` and updates the world under `policy`.
    pub fn update(&mut self, t: f32, policy: &UpdatePolicy) -> FrameRecord {
        update_world(&mut self.animator, &mut self.world, t, policy, self.last_trace_ms.take())
    }

    /// The scene's first camera at the pose, or one framing the world.
    pub fn camera(&self, aspect: f32) -> Camera {
        Camera::first_or_framing(self.animator.scene(), &self.animator.pose().world, self.world.bounds(), aspect)
    }

    /// Renders into `film`, adds the pass to `frame` and keeps its time for the next update.
    pub fn render(
        &mut self,
        camera: &Camera,
        settings: &RenderSettings,
        film: &mut Film,
        frame: &mut FrameRecord,
    ) -> RenderStats {
        let r = render(&self.world, camera, settings, film);
        frame.add_render(&r);
        self.last_trace_ms = Some(frame.trace_ms());
        r
    }

    /// Seconds of the clip.
    pub fn duration(&self) -> f32 {
        self.animator.duration()
    }
}
