//! The animation half of a frame: a scene's clips, the motion plan of the clip playing, and
//! the pose and deformed vertices at the last posed time, advanced one frame at a time.
//!
//! An [`Animator`] is what every consumer of a pose shares: the viewer, `kinema render` and
//! `kinema bench`/`verify` pose once per frame and hand [`Animator::pose`] and
//! [`Animator::deformed`] to as many worlds as they trace. It stores nothing for anyone
//! else: its outputs are read through `&self` after [`Animator::pose_at`].

use crate::{deform, evaluate, AnimError, AnimationSet, ClipSelection, Deformed, MotionPlan, Pose};
use kinema_scene::Scene;
use std::sync::Arc;
use std::time::Instant;

/// How long the two animation stages of one [`Animator::pose_at`] took, in milliseconds
/// of wall time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PoseTimes {
    /// Evaluating the clip(s) into node transforms, joint matrices and morph weights.
    pub animate_ms: f64,
    /// Skinning and morphing the deforming meshes.
    pub deform_ms: f64,
}

/// A scene playing a clip: clips as typed curves, what moves and how, and the current pose
/// with its deformed vertices.
///
/// The scene is shared ([`Arc`]), never copied; the pose and deformation buffers are
/// allocated when the clip is chosen and reused by every frame.
#[derive(Clone, Debug)]
pub struct Animator {
    scene: Arc<Scene>,
    anims: AnimationSet,
    clip: ClipSelection,
    plan: MotionPlan,
    pose: Pose,
    deformed: Deformed,
    time: f32,
}

impl Animator {
    /// Prepares `scene` to play `clip` (an index past the last clip plays nothing), posed at
    /// its rest pose until the first [`Animator::pose_at`].
    ///
    /// # Errors
    /// [`AnimError`] for a clip whose curves are invalid; a panic below (a bug) is caught and
    /// returned as [`AnimError::Internal`].
    pub fn new(scene: Arc<Scene>, clip: ClipSelection) -> Result<Self, AnimError> {
        let anims = AnimationSet::new(&scene)?;
        let (plan, deformed) = kinema_scene::guard::catch_panic(|| {
            let plan = MotionPlan::new(&scene, &anims, clip);
            let deformed = Deformed::new(&scene, &plan);
            (plan, deformed)
        })
        .map_err(AnimError::Internal)?;
        let pose = Pose::rest(&scene);
        Ok(Animator { scene, anims, clip, plan, pose, deformed, time: 0.0 })
    }

    /// Switches to another clip: a new motion plan and new deformation buffers, posed at the
    /// rest pose until the next [`Animator::pose_at`]. Worlds made for the old plan must be
    /// made again ([`Animator::plan`] changed).
    ///
    /// # Errors
    /// [`AnimError::Internal`] for a panic below (a bug); then nothing changes.
    pub fn set_clip(&mut self, clip: ClipSelection) -> Result<(), AnimError> {
        let scene = &self.scene;
        let anims = &self.anims;
        let (plan, deformed) = kinema_scene::guard::catch_panic(|| {
            let plan = MotionPlan::new(scene, anims, clip);
            let deformed = Deformed::new(scene, &plan);
            (plan, deformed)
        })
        .map_err(AnimError::Internal)?;
        (self.clip, self.plan, self.deformed) = (clip, plan, deformed);
        self.pose = Pose::rest(&self.scene);
        self.time = 0.0;
        Ok(())
    }

    /// Poses the scene at clip time `t` (seconds; each clip clamps it to its own range) and
    /// deforms every mesh that moves, reusing the buffers (no allocation).
    pub fn pose_at(&mut self, t: f32) -> PoseTimes {
        let t0 = Instant::now();
        evaluate(&self.scene, &self.anims, self.clip, t, &mut self.pose);
        let t1 = Instant::now();
        deform(&self.scene, &self.pose, &self.plan, &mut self.deformed);
        self.time = t;
        PoseTimes { animate_ms: (t1 - t0).as_secs_f64() * 1e3, deform_ms: ms_since(t1) }
    }

    /// The scene.
    #[must_use]
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The shared scene, for another animator or thread.
    #[must_use]
    pub fn shared_scene(&self) -> Arc<Scene> {
        Arc::clone(&self.scene)
    }

    /// The scene's clips as typed curves.
    #[must_use]
    pub fn anims(&self) -> &AnimationSet {
        &self.anims
    }

    /// The clip(s) playing.
    #[must_use]
    pub fn clip(&self) -> ClipSelection {
        self.clip
    }

    /// What moves and how, for [`Animator::clip`].
    #[must_use]
    pub fn plan(&self) -> &MotionPlan {
        &self.plan
    }

    /// The pose at the last [`Animator::pose_at`] (the rest pose before the first).
    #[must_use]
    pub fn pose(&self) -> &Pose {
        &self.pose
    }

    /// The deformed vertices at the last [`Animator::pose_at`] (bind positions before).
    #[must_use]
    pub fn deformed(&self) -> &Deformed {
        &self.deformed
    }

    /// Clip time of the last [`Animator::pose_at`], seconds (0 before the first).
    #[must_use]
    pub fn time(&self) -> f32 {
        self.time
    }

    /// Seconds of the clip playing (0 without animation).
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.anims.duration(self.clip)
    }
}

/// Milliseconds of wall time since `start`: the one timing helper every stage of the frame uses
/// (re-exported as `kinema_trace::ms_since`).
#[must_use]
pub fn ms_since(start: Instant) -> f64 {
    start.elapsed().as_secs_f64() * 1e3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn posing_twice_at_one_time_gives_one_pose() {
        let scene = Arc::new(kinema_scene::procedural::default_scene());
        let mut a = Animator::new(Arc::clone(&scene), ClipSelection::One(0)).expect("tube animates");
        assert!(a.duration() > 0.0);
        a.pose_at(0.4 * a.duration());
        let first = a.deformed().clone();
        a.pose_at(0.9 * a.duration());
        assert_ne!(a.deformed(), &first, "a later time moves the tube");
        a.pose_at(0.4 * a.duration());
        assert_eq!(a.deformed(), &first, "the same time gives the same vertices");
        assert_eq!(a.time(), 0.4 * a.duration());
    }
}
