//! The animation half of a frame: a scene's clips, the motion plan of the clip playing, and
//! the pose and deformed vertices at the last posed time, advanced one frame at a time.
//!
//! An [`Animator`] is what every consumer of a pose shares: the viewer, `kinema render` and
//! `kinema bench`/`verify` pose once per frame and hand [`Animator::pose`] and
//! [`Animator::deformed`] to as many worlds as they trace. It stores nothing for anyone
//! else: its outputs are read through `&self` after [`Animator::pose_at`].

use crate::pose::evaluate_shifted;
use crate::{deform, evaluate, AnimError, AnimationSet, ClipSelection, Crowd, CrowdClip, CrowdSpec, Deformed};
use crate::{MotionPlan, Pose};
use kinema_scene::Scene;
use rayon::prelude::*;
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
/// with its deformed vertices; for a crowd ([`Animator::with_crowd`]) one pose and one
/// deformation per [`crate::CrowdGroup`].
///
/// The scene is shared ([`Arc`]), never copied; the pose and deformation buffers are
/// allocated when the clip is chosen and reused by every frame.
#[derive(Clone, Debug)]
pub struct Animator {
    scene: Arc<Scene>,
    anims: AnimationSet,
    clip: ClipSelection,
    crowd: Option<CrowdSpec>,
    plan: MotionPlan,
    /// One per group (one for a lone scene).
    poses: Vec<Pose>,
    /// One per group, like `poses`.
    deformed: Vec<Deformed>,
    time: f32,
    /// Morph weights set by hand per node, replacing the clip's (sorted by node).
    morph_overrides: Vec<(usize, Vec<f32>)>,
    /// Per clip: seconds added to the playback time when it is sampled (empty: none).
    clip_offsets: Vec<f32>,
}

/// The plan, crowd layout and per-group buffers for one clip choice.
type Prepared = (MotionPlan, Vec<Pose>, Vec<Deformed>);

fn prepare(
    scene: &Scene,
    anims: &AnimationSet,
    clip: ClipSelection,
    crowd: Option<CrowdSpec>,
    overridden: &[(usize, Vec<f32>)],
) -> Result<Prepared, AnimError> {
    kinema_scene::guard::catch_panic(|| {
        let mut plan = MotionPlan::new(scene, anims, clip);
        for (node, _) in overridden {
            plan.mark_morph_override(scene, *node);
        }
        if let Some(spec) = crowd {
            plan.crowd = Some(Crowd::new(scene, anims, &plan, spec)?);
        }
        let groups = plan.crowd.as_ref().map_or(1, |c| c.groups.len());
        let deformed = vec![Deformed::new(scene, &plan); groups];
        Ok((plan, vec![Pose::rest(scene); groups], deformed))
    })
    .map_err(AnimError::Internal)?
}

/// The clip selection a crowd's plan is made for: the one clip, or all for [`CrowdClip::Each`].
fn crowd_selection(spec: &CrowdSpec) -> ClipSelection {
    match spec.clip {
        CrowdClip::One(c) => ClipSelection::One(c),
        CrowdClip::Each => ClipSelection::All,
    }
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
        Self::start(scene, anims, clip, None)
    }

    /// Prepares `scene` to play as the crowd `spec` (see [`Crowd::new`]): the plan carries the
    /// layout (`plan().crowd`), and every frame poses and deforms each group once.
    ///
    /// # Errors
    /// [`AnimError::Crowd`] when the crowd cannot be made, else as [`Animator::new`].
    pub fn with_crowd(scene: Arc<Scene>, spec: CrowdSpec) -> Result<Self, AnimError> {
        let anims = AnimationSet::new(&scene)?;
        let clip = crowd_selection(&spec);
        Self::start(scene, anims, clip, Some(spec))
    }

    /// The animator of a new scene: plan and buffers for `clip` (and `crowd`), at rest, with
    /// nothing set by hand.
    fn start(
        scene: Arc<Scene>,
        anims: AnimationSet,
        clip: ClipSelection,
        crowd: Option<CrowdSpec>,
    ) -> Result<Self, AnimError> {
        let (plan, poses, deformed) = prepare(&scene, &anims, clip, crowd, &[])?;
        let (morph_overrides, clip_offsets) = (Vec::new(), Vec::new());
        Ok(Animator { scene, anims, clip, crowd, plan, poses, deformed, time: 0.0, morph_overrides, clip_offsets })
    }

    /// [`Animator::with_crowd`] when `crowd` is given, else [`Animator::new`] for `clip`.
    ///
    /// # Errors
    /// As those two.
    pub fn playing(scene: Arc<Scene>, clip: ClipSelection, crowd: Option<CrowdSpec>) -> Result<Self, AnimError> {
        match crowd {
            Some(spec) => Self::with_crowd(scene, spec),
            None => Self::new(scene, clip),
        }
    }

    /// Switches to another clip: a new motion plan and new deformation buffers, posed at the
    /// rest pose until the next [`Animator::pose_at`]. Worlds made for the old plan must be
    /// made again ([`Animator::plan`] changed). A crowd keeps its count, phases and seed and
    /// plays `clip` (`All`: each member one clip).
    ///
    /// # Errors
    /// [`AnimError::Internal`] for a panic below (a bug); then nothing changes.
    pub fn set_clip(&mut self, clip: ClipSelection) -> Result<(), AnimError> {
        let crowd = self.crowd.map(|spec| CrowdSpec {
            clip: match clip {
                ClipSelection::One(c) => CrowdClip::One(c),
                ClipSelection::All | ClipSelection::Mix(_) => CrowdClip::Each,
            },
            ..spec
        });
        let (plan, poses, deformed) = prepare(&self.scene, &self.anims, clip, crowd, &self.morph_overrides)?;
        (self.clip, self.crowd, self.plan, self.poses, self.deformed) = (clip, crowd, plan, poses, deformed);
        self.time = 0.0;
        Ok(())
    }

    /// Sets the morph weights of `node`'s mesh by hand (one per target; missing ones are 0,
    /// extra ones ignored), replacing what the clip gives from the next
    /// [`Animator::pose_at`] on; `None` hands them back to the clip. Returns true when the
    /// motion plan changed (the node's mesh starts or stops deforming): worlds made for the
    /// old plan must be made again. Non-finite weights are read as 0.
    ///
    /// # Errors
    /// [`AnimError::Internal`] for a panic below (a bug); then nothing changes.
    pub fn set_morph_weights(&mut self, node: usize, weights: Option<Vec<f32>>) -> Result<bool, AnimError> {
        let mut overrides = self.morph_overrides.clone();
        let had = overrides.iter().position(|(n, _)| *n == node);
        let replan = match (had, weights) {
            (Some(i), Some(w)) => {
                overrides[i].1 = w;
                false
            }
            (None, Some(w)) => {
                overrides.push((node, w));
                overrides.sort_by_key(|(n, _)| *n);
                true
            }
            (Some(i), None) => {
                overrides.remove(i);
                true
            }
            (None, None) => false,
        };
        for (_, w) in &mut overrides {
            w.iter_mut().filter(|x| !x.is_finite()).for_each(|x| *x = 0.0);
        }
        if replan {
            let (plan, poses, deformed) = prepare(&self.scene, &self.anims, self.clip, self.crowd, &overrides)?;
            // Only a change of class makes worlds stale (the reasons mention the override).
            let class = |p: &MotionPlan| p.instances.iter().map(|i| (i.motion, i.posed_once)).collect::<Vec<_>>();
            let changed = class(&plan) != class(&self.plan) || plan.crowd != self.plan.crowd;
            (self.plan, self.poses, self.deformed) = (plan, poses, deformed);
            self.morph_overrides = overrides;
            return Ok(changed);
        }
        self.morph_overrides = overrides;
        Ok(false)
    }

    /// Shifts clip `clip` in time while it plays in a [`ClipSelection::Mix`]: it is sampled at
    /// the playback time plus `seconds` (its own time cursor). Takes effect at the next
    /// [`Animator::pose_at`]; `One` and `All` ignore it (it is kept for the next mix), and a
    /// crowd's groups keep their own phases. A non-finite shift is read as 0. The plan does
    /// not change.
    pub fn set_clip_offset(&mut self, clip: usize, seconds: f32) {
        if clip >= self.anims.clips.len() {
            return;
        }
        if self.clip_offsets.len() <= clip {
            self.clip_offsets.resize(clip + 1, 0.0);
        }
        self.clip_offsets[clip] = if seconds.is_finite() { seconds } else { 0.0 };
    }

    /// The shift of clip `clip`, seconds (0 unless set).
    #[must_use]
    pub fn clip_offset(&self, clip: usize) -> f32 {
        self.clip_offsets.get(clip).copied().unwrap_or(0.0)
    }

    /// The morph weights set by hand for `node`, if any.
    #[must_use]
    pub fn morph_weights_set(&self, node: usize) -> Option<&[f32]> {
        self.morph_overrides.iter().find(|(n, _)| *n == node).map(|(_, w)| w.as_slice())
    }

    /// Poses the scene at clip time `t` (seconds; each clip clamps it to its own range) and
    /// deforms every mesh that moves, reusing the buffers (no allocation). A crowd poses each
    /// group at its own time ([`crate::CrowdGroup::time`]), groups in parallel.
    pub fn pose_at(&mut self, t: f32) -> PoseTimes {
        let t0 = Instant::now();
        let (scene, anims, plan) = (&*self.scene, &self.anims, &self.plan);
        match plan.crowd.as_ref() {
            None => {
                evaluate_shifted(scene, anims, self.clip, t, &self.clip_offsets, &mut self.poses[0]);
            }
            Some(crowd) => {
                self.poses.par_iter_mut().zip(&crowd.groups).for_each(|(pose, g)| {
                    evaluate(scene, anims, ClipSelection::One(g.clip), g.time(anims, t), pose);
                });
            }
        }
        for pose in &mut self.poses {
            for (node, w) in &self.morph_overrides {
                if let Some(dst) = pose.morph_weights.get_mut(*node) {
                    for (i, d) in dst.iter_mut().enumerate() {
                        *d = w.get(i).copied().unwrap_or(0.0);
                    }
                }
            }
        }
        let t1 = Instant::now();
        if self.deformed.len() == 1 {
            deform(scene, &self.poses[0], plan, &mut self.deformed[0]);
        } else {
            self.deformed.par_iter_mut().zip(&self.poses).for_each(|(d, pose)| deform(scene, pose, plan, d));
        }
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

    /// The crowd asked for, if any (its layout is `plan().crowd`).
    #[must_use]
    pub fn crowd_spec(&self) -> Option<CrowdSpec> {
        self.crowd
    }

    /// What moves and how, for [`Animator::clip`].
    #[must_use]
    pub fn plan(&self) -> &MotionPlan {
        &self.plan
    }

    /// The pose at the last [`Animator::pose_at`] (the rest pose before the first); for a
    /// crowd, group 0's (member 0, in place).
    #[must_use]
    pub fn pose(&self) -> &Pose {
        &self.poses[0]
    }

    /// Every group's pose ([`Animator::pose`] alone for a lone scene).
    #[must_use]
    pub fn poses(&self) -> &[Pose] {
        &self.poses
    }

    /// The deformed vertices at the last [`Animator::pose_at`] (bind positions before); for a
    /// crowd, group 0's.
    #[must_use]
    pub fn deformed(&self) -> &Deformed {
        &self.deformed[0]
    }

    /// Every group's deformed vertices, in the order of [`Animator::poses`].
    #[must_use]
    pub fn deformed_groups(&self) -> &[Deformed] {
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
