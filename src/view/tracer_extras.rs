//! The render thread's work beyond tracing: the overlay drawn over each published image,
//! and morph weights set by hand (a new world when a mesh starts or stops deforming).

use super::{config_of, Worker};
use crate::view::settings::RenderControls;
use kinema_anim::Skeleton;
use kinema_trace::overlay::{draw_overlay, OverlayLines, OverlaySpec, OverlayStats};
use kinema_trace::{Camera, World};

impl Worker {
    /// Applies hand-set morph weights: a new pose, and a new world when the plan changed (a
    /// static mesh starts deforming, or stops). A failure is shown with the next frame.
    pub(super) fn set_morph(&mut self, node: usize, weights: Option<Vec<f32>>) {
        // New values for weights already set by hand keep the plan: no copy, no new world
        // (a slider drag sends many).
        if weights.is_some() && self.animator.morph_weights_set(node).is_some() {
            match self.animator.set_morph_weights(node, weights) {
                Ok(_) => self.posed = None,
                Err(e) => self.pending_warning = Some(format!("cannot set the morph weights: {e}")),
            }
            return;
        }
        // Otherwise the plan may change: on a copy, kept only with a world made for it.
        let mut animator = self.animator.clone();
        let replanned = match animator.set_morph_weights(node, weights) {
            Ok(r) => r,
            Err(e) => {
                self.pending_warning = Some(format!("cannot set the morph weights: {e}"));
                return;
            }
        };
        if replanned {
            let config = config_of(self.applied);
            match World::new(animator.scene(), animator.plan(), &config) {
                Ok(mut world) => {
                    world.set_environment_map(self.env_map.clone());
                    self.world = world;
                }
                Err(e) => {
                    self.pending_warning = Some(format!("cannot prepare the morphed mesh for tracing: {e}"));
                    return;
                }
            }
            self.animator = animator;
            self.reset();
        } else {
            self.animator = animator;
            self.posed = None;
        }
    }

    /// The film as display pixels with `spec` drawn over them: (RGBA8, width, what it drew).
    pub(super) fn image(
        &mut self,
        render: &RenderControls,
        spec: &OverlaySpec,
        camera: &Camera,
        display: (u32, u32),
    ) -> (Vec<u8>, (u32, u32), Option<OverlayStats>) {
        let rgba = self.film.to_rgba8(&render.display());
        let size = (self.film.width(), self.film.height());
        if spec.is_empty() {
            return (rgba, size, None);
        }
        let current = self.overlay_lines.as_ref().is_some_and(|(id, s, _)| *id == self.pose_id && s == spec);
        if !current {
            let skeleton = if spec.skeleton { Skeleton::of_animator(&self.animator) } else { Skeleton::default() };
            self.overlay_lines = Some((self.pose_id, *spec, OverlayLines::gather(&self.world, &skeleton, spec)));
        }
        let Some((_, _, lines)) = &self.overlay_lines else { return (rgba, size, None) };
        let (rgba, out, stats) = draw_overlay(lines, spec, &self.world, camera, rgba, size, spec.traced_size(display));
        (rgba, out, Some(stats))
    }
}
