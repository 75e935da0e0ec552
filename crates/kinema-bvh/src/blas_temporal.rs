//! A BLAS whose topology is chosen for a whole clip: built once over several poses (T-SAH),
//! then refitted frame by frame.

use crate::blas::{check_count, check_finite, check_indices, gather, packetize};
use crate::build::{build_temporal, Ctx, PoseBoxes};
use crate::{Aabb, Blas, BuildConfig, BvhError};
use glam::Vec3;

/// Most poses [`Blas::build_over_poses`] takes.
pub const MAX_POSES: usize = 64;

impl Blas {
    /// Builds a BLAS over triangles `indices` whose topology minimises the SAH cost summed over
    /// every pose in `poses` (Bittner and Meister 2015, "T-SAH"), placed at `poses[0]`. Refit
    /// it to any pose of the clip with [`Blas::refit`]: its quality then stays close to the
    /// sampled poses' everywhere between them, where a tree built for one pose degrades as the
    /// mesh leaves it. With one pose this is a binned-SAH build (16 bins) of that pose.
    ///
    /// Every pose is one position per vertex, all the same length. The builder is always
    /// this binned T-SAH (`config.builder` is not used; its costs and leaf size are).
    ///
    /// # Errors
    /// [`BvhError::NoPoses`] for an empty `poses` or more than [`MAX_POSES`],
    /// [`BvhError::CountMismatch`] when poses differ in length, [`BvhError::NonFinite`],
    /// [`BvhError::IndexOutOfRange`], [`BvhError::TooManyPrimitives`].
    pub fn build_over_poses(poses: &[&[Vec3]], indices: &[[u32; 3]], config: &BuildConfig) -> Result<Blas, BvhError> {
        let Some(first) = poses.first().filter(|_| poses.len() <= MAX_POSES) else {
            return Err(BvhError::NoPoses { count: poses.len(), limit: MAX_POSES });
        };
        check_count(indices.len())?;
        for p in poses {
            if p.len() != first.len() {
                return Err(BvhError::CountMismatch { expected: first.len(), got: p.len() });
            }
            check_finite(p)?;
        }
        check_indices(indices, first.len())?;
        // The tree is placed at the first pose, snapped to its grid under `Grid16`.
        let par = config.parallel_threshold > 0 && indices.len() >= config.parallel_threshold;
        let snapped = crate::quant::snap_for(config, first, par);
        let first = snapped.as_ref().map_or(*first, |s| &s.positions[..]);
        let k = poses.len();
        let mut boxes = Vec::with_capacity(indices.len() * k);
        for t in indices {
            boxes.push(Aabb::from_points(&gather(first, t)));
            boxes.extend(poses[1..].iter().map(|p| Aabb::from_points(&gather(p, t))));
        }
        let ctx = Ctx::new(config, 4);
        let (mut bin, refs) = build_temporal(&PoseBoxes { boxes: &boxes, k }, &ctx);
        let packets = packetize(&mut bin, &refs, |id| gather(first, &indices[id as usize]));
        let mut blas = Blas::from_packets(&bin, packets, indices, first.len(), config);
        blas.set_quant(snapped);
        Ok(blas)
    }
}
