//! What the app keeps of one frame's trace for the next update's policy: the trace time and,
//! for `auto`, each BLAS's share of it measured on a sparse grid of primary rays.

use crate::{Animator, Camera, FrameRecord, Ray, TraceCost, UpdatePolicy, World};
use glam::Vec2;
use std::time::Instant;

/// Every `SHARE_STRIDE`-th pixel in each direction is sampled for the BLAS shares (1 in 64
/// pixels: about 900 rays at 320x180, 8,100 at 960x540).
pub const SHARE_STRIDE: u32 = 8;

/// The last trace, as the next [`World::update_traced`] is told it. Owned by the app's loop and
/// passed on explicitly ([`update_world_traced`]); empty before the first render.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LastTrace {
    /// Trace time of the whole frame (all its passes), ms.
    ms: Option<f64>,
    /// Each BLAS's share of the traversal work on the sampled rays (empty when not measured).
    shares: Vec<f64>,
    /// Time the sampling took, ms (0 when not measured): extra work beside the trace.
    pub sample_ms: f64,
}

impl LastTrace {
    /// Records a frame of `world` traced through `camera` at `size` in `trace_ms` (every
    /// pass). Under [`UpdatePolicy::Auto`] it also traces a sparse grid of primary rays
    /// ([`SHARE_STRIDE`]) to measure each BLAS's share of the work; other policies do not use
    /// shares, so nothing more is traced for them.
    pub fn record(&mut self, world: &World, camera: &Camera, size: (u32, u32), trace_ms: f64, policy: &UpdatePolicy) {
        self.ms = Some(trace_ms);
        self.shares.clear();
        self.sample_ms = 0.0;
        if *policy == UpdatePolicy::Auto {
            let start = Instant::now();
            self.shares = world.trace_shares(&sample_rays(camera, size, SHARE_STRIDE));
            self.sample_ms = crate::ms_since(start);
        }
    }

    /// What the next update is told: `None` before any record.
    #[must_use]
    pub fn cost(&self) -> Option<TraceCost<'_>> {
        let shares = (!self.shares.is_empty()).then_some(&self.shares[..]);
        self.ms.map(|ms| TraceCost { ms, blas_shares: shares })
    }

    /// The BLAS shares last measured (empty when not).
    #[must_use]
    pub fn shares(&self) -> &[f64] {
        &self.shares
    }

    /// Forgets everything (a new world or clip: the old trace says nothing about it).
    pub fn clear(&mut self) {
        *self = LastTrace::default();
    }
}

/// Pinhole rays through the centre of every `stride`-th pixel of a `w x h` image, row by row
/// (lens centre; an empty image gives none).
#[must_use]
pub fn sample_rays(camera: &Camera, (w, h): (u32, u32), stride: u32) -> Vec<Ray> {
    let gen = camera.rays(w as f32 / h.max(1) as f32);
    let stride = stride.max(1) as usize;
    let mut out = Vec::with_capacity((w as usize).div_ceil(stride) * (h as usize).div_ceil(stride));
    for y in (0..h).step_by(stride) {
        for x in (0..w).step_by(stride) {
            let ndc = Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            out.push(gen.ray(ndc, Vec2::splat(0.5)));
        }
    }
    out
}

/// [`crate::update_world`] told the last trace as a [`LastTrace`] records it (time and, for
/// `auto`, measured BLAS shares).
pub fn update_world_traced(
    animator: &mut Animator,
    world: &mut World,
    t: f32,
    policy: &UpdatePolicy,
    last: &LastTrace,
) -> FrameRecord {
    let pose = animator.pose_at(t);
    let update = world.update_traced(animator.deformed_groups(), animator.poses(), policy, last.cost());
    FrameRecord::posed(t, pose, update)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn sample_rays_cover_the_image_sparsely() {
        let cam = Camera::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 0.8);
        let rays = sample_rays(&cam, (17, 9), 8);
        assert_eq!(rays.len(), 3 * 2, "columns 0, 8, 16 of rows 0, 8");
        assert!(sample_rays(&cam, (0, 9), 8).is_empty());
        let full = sample_rays(&cam, (4, 4), 1);
        assert_eq!(full.len(), 16);
        assert!(full.iter().all(|r| (r.dir.length() - 1.0).abs() < 1e-5 && r.origin == cam.position));
    }
}
