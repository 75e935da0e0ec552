//! A clip-aware topology for the deforming BLASes (`tsah:K`): each is built once over poses
//! sampled over the clip (T-SAH), then only refitted.

use super::auto::ClipTree;
use super::{BlasKind, MeshGeom, PolicyState, UpdatePolicy, World, TSAH_POSES};
use crate::frame::ms_since;
use kinema_anim::{Animator, Deformed};
use kinema_bvh::{Blas, BuildConfig};
use rayon::prelude::*;
use std::time::Instant;

/// What [`World::prepare_clip_topology`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TopologyStats {
    /// Deforming BLASes built over the poses.
    pub blases: usize,
    /// Poses each was built over.
    pub poses: usize,
    /// Wall time of the builds (all BLASes, in parallel), ms.
    pub ms: f64,
    /// Wall time of sampling the poses (animate + deform at every sampled time), ms; 0 when
    /// the caller sampled them ([`World::prepare_clip_topology`]).
    pub sample_ms: f64,
}

/// What `policy` needs done once the clip is chosen: for `tsah:K`, samples `K` poses of
/// `animator`'s clip ([`clip_pose_samples`]) and prepares `world` over them; `None` (and
/// nothing done) for every other policy. Call it after [`World::new`] or whenever the clip
/// or policy changes; the animator is left posed at a sampled time, so pose it again.
///
/// For `auto`, samples [`TSAH_POSES`] poses and makes each deforming BLAS's clip-aware tree
/// one of the strategies `auto` chooses among ([`World::prepare_auto_clip`]).
pub fn prepare_policy(world: &mut World, animator: &mut Animator, policy: &UpdatePolicy) -> Option<TopologyStats> {
    let k = match *policy {
        UpdatePolicy::TemporalSah(k) => k,
        UpdatePolicy::Auto => TSAH_POSES,
        _ => return None,
    };
    let (samples, sample_ms) = clip_pose_samples(animator, k);
    let stats = match policy {
        UpdatePolicy::Auto => world.prepare_auto_clip(&samples),
        _ => world.prepare_clip_topology(&samples),
    };
    Some(TopologyStats { sample_ms, ..stats })
}

/// Poses `animator`'s clip at `k` times spread evenly over it, both ends included (one time,
/// 0, for `k = 1` or a clip of zero length), and returns each time's deformed geometry of
/// every crowd group (the input of [`World::prepare_clip_topology`]) and the time taken, ms.
/// The animator is left at the last sampled time: pose it again before the next frame.
pub fn clip_pose_samples(animator: &mut Animator, k: u32) -> (Vec<Vec<Deformed>>, f64) {
    let start = Instant::now();
    let d = animator.duration();
    let d = if d.is_finite() { d.max(0.0) } else { 0.0 };
    let times: Vec<f32> = match k {
        0 | 1 => vec![0.0],
        _ => (0..k).map(|i| d * i as f32 / (k - 1) as f32).collect(),
    };
    let samples = times
        .into_iter()
        .map(|t| {
            animator.pose_at(t);
            animator.deformed_groups().to_vec()
        })
        .collect();
    (samples, ms_since(start))
}

impl World {
    /// Rebuilds every animated deforming BLAS over the poses in `samples` (one entry per
    /// sampled time, each the deformed geometry of every crowd group, as
    /// [`clip_pose_samples`] returns) with the SAH summed over them
    /// (`kinema_bvh::Blas::build_over_poses`), ready for `tsah:K` to refit each frame. The
    /// next update refits instead of building (even the first after [`World::new`]); its SAH
    /// ratio is measured against a plain build at the first sample's pose, as other policies
    /// measure against their own rebuild. A BLAS whose samples do not fit its mesh (or that
    /// no sample covers) is left as it was; static, rigid and sphere BLASes are untouched.
    pub fn prepare_clip_topology(&mut self, samples: &[Vec<Deformed>]) -> TopologyStats {
        let start = Instant::now();
        let build = self.config.build;
        let meshes = self.geoms.len();
        let work = self.blases[..meshes].par_iter_mut().zip(self.meta[..meshes].par_iter_mut()).zip(&self.geoms);
        let blases = work
            .filter_map(|((blas, meta), geom)| {
                let BlasKind::Mesh { deform: Some(deform), animated: true, group } = meta.kind else { return None };
                let poses = sampled_positions(samples, geom, deform, group)?;
                let refs: Vec<&[glam::Vec3]> = poses.iter().map(Vec::as_slice).collect();
                let built = Blas::build_over_poses(&refs, &geom.indices, &build).ok()?;
                let reference = Blas::build(refs.first()?, &geom.indices, &build).ok()?.sah_cost();
                let sah = built.sah_cost();
                *blas = built;
                meta.policy = PolicyState { sah, sah_at_rebuild: reference, fresh: false, ..Default::default() };
                Some(())
            })
            .count();
        TopologyStats { blases, poses: samples.len(), ms: ms_since(start), sample_ms: 0.0 }
    }

    /// Makes, for every animated deforming BLAS, the clip-aware tree `auto` may switch to: a
    /// T-SAH build over the poses in `samples` (as [`World::prepare_clip_topology`]), kept
    /// beside the BLAS with its quality, its mean (and worst) SAH over a plain build's at each
    /// sampled pose (the cost of one plain build per pose, in parallel). The BLASes themselves are
    /// untouched; a BLAS whose samples do not fit its mesh gets no clip tree.
    pub fn prepare_auto_clip(&mut self, samples: &[Vec<Deformed>]) -> TopologyStats {
        let start = Instant::now();
        let build = self.config.build;
        let meshes = self.geoms.len();
        let work = self.meta[..meshes].par_iter_mut().zip(&self.geoms);
        let blases = work
            .filter_map(|(meta, geom)| {
                meta.auto.clip = None;
                let BlasKind::Mesh { deform: Some(deform), animated: true, group } = meta.kind else { return None };
                let poses = sampled_positions(samples, geom, deform, group)?;
                meta.auto.clip = Some(clip_tree(&poses, &geom.indices, &build)?);
                Some(())
            })
            .count();
        TopologyStats { blases, poses: samples.len(), ms: ms_since(start), sample_ms: 0.0 }
    }
}

/// One BLAS's vertices at every sampled pose (`None` when a sample does not fit its mesh).
fn sampled_positions(
    samples: &[Vec<Deformed>],
    geom: &MeshGeom,
    deform: usize,
    group: usize,
) -> Option<Vec<Vec<glam::Vec3>>> {
    let mut scratch = geom.clone();
    let mut poses = Vec::with_capacity(samples.len());
    for s in samples {
        let dm = s.get(group)?.meshes.get(deform)?.as_ref()?;
        if !scratch.set_deformed(dm) {
            return None;
        }
        poses.push(scratch.posed_positions(dm).to_vec());
    }
    Some(poses)
}

/// The T-SAH tree over `poses` and its mean and largest SAH over a plain build's at them.
fn clip_tree(poses: &[Vec<glam::Vec3>], indices: &[[u32; 3]], build: &BuildConfig) -> Option<ClipTree> {
    let refs: Vec<&[glam::Vec3]> = poses.iter().map(Vec::as_slice).collect();
    let tree = Blas::build_over_poses(&refs, indices, build).ok()?;
    // (ratio of SAHs, build ms) at each pose
    let measured: Vec<(f64, f64)> = refs
        .par_iter()
        .filter_map(|p| {
            let start = Instant::now();
            let fresh = Blas::build(p, indices, build).ok()?.sah_cost();
            let ms = ms_since(start);
            let mut fitted = tree.clone();
            fitted.refit(p).ok()?;
            (fresh > 0.0).then(|| (f64::from(fitted.sah_cost() / fresh), ms))
        })
        .collect();
    if measured.is_empty() {
        return None;
    }
    let n = measured.len() as f64;
    let quality = measured.iter().map(|m| m.0).sum::<f64>() / n;
    let worst = measured.iter().map(|m| m.0).fold(1.0, f64::max);
    let build_ms = measured.iter().map(|m| m.1).sum::<f64>() / n;
    Some(ClipTree { blas: Some(Box::new(tree)), quality, worst, build_ms })
}
