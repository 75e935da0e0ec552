//! Moving the world to a new pose: deforming BLASes refit or rebuilt, instances placed, TLAS
//! rebuilt, lights posed.

use super::{affine, BlasKind, PolicyState, World};
use super::{BlasAction, UpdatePolicy};
use crate::frame::ms_since;
use glam::Affine3A;
use kinema_anim::{Deformed, Pose};
use kinema_bvh::Aabb;
use std::time::Instant;

/// What one update did to one BLAS, with its quality.
#[derive(Clone, Debug, PartialEq)]
pub struct BlasRecord {
    /// Mesh name (with `#i`, the motion-plan instance, for a deforming instance's own BLAS).
    pub name: String,
    /// Triangles (or spheres).
    pub primitives: usize,
    /// True for a BLAS that follows deformed vertices.
    pub deforming: bool,
    /// What happened this update.
    pub action: BlasAction,
    /// Time of the refit or rebuild, ms (0 when kept).
    pub ms: f64,
    /// SAH cost now (see `kinema_bvh::Blas::sah_cost`).
    pub sah: f32,
    /// SAH cost right after the last rebuild.
    pub sah_at_rebuild: f32,
    /// Refits since the last rebuild.
    pub refits_since: u32,
    /// The `Auto` policy's estimate of trace time lost to degradation since the last rebuild, ms.
    pub lost_ms: f64,
}

impl BlasRecord {
    /// `sah / sah_at_rebuild` (1 when unknown).
    #[must_use]
    pub fn sah_ratio(&self) -> f32 {
        if self.sah_at_rebuild > 0.0 {
            self.sah / self.sah_at_rebuild
        } else {
            1.0
        }
    }
}

/// Timings and per-BLAS records of one [`World::update`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UpdateStats {
    /// One record per BLAS, in [`World::blases`] order.
    pub blas: Vec<BlasRecord>,
    /// All BLAS work (refits, rebuilds, quality measures), ms.
    pub blas_ms: f64,
    /// Placing instances and rebuilding the TLAS, ms.
    pub tlas_ms: f64,
    /// BLASes refitted.
    pub refits: u32,
    /// BLASes rebuilt.
    pub rebuilds: u32,
}

impl UpdateStats {
    /// The largest SAH ratio over deforming BLASes (1 without any).
    #[must_use]
    pub fn worst_sah_ratio(&self) -> f32 {
        self.blas.iter().filter(|b| b.deforming).map(BlasRecord::sah_ratio).fold(1.0, f32::max)
    }
}

impl World {
    /// Moves the world to `pose`: each deforming BLAS takes its vertices from `deformed` and
    /// is refitted or rebuilt as `policy` says (static and rigid BLASes are untouched; the
    /// first update after [`World::new`] always rebuilds deforming ones), then instances are
    /// placed by `pose.world`, the TLAS rebuilt and the lights posed.
    ///
    /// `deformed` and `pose` must come from the scene and plan the world was made with; a
    /// deformed mesh whose sizes do not match is skipped (its record says so), never a panic.
    ///
    /// **The `Auto` cost model.** `last_trace_ms` is the trace time `T` of the frame traced
    /// since the previous update (all its passes), measured by the caller; `None` when
    /// nothing was traced (negative or non-finite values count as `None`). The share of `T` spent in BLAS `i` is estimated as
    /// `A_i * S_i / sum_j(A_j * S_j)` over all instances, where `A` is the half area of the
    /// instance's world box (how likely a ray enters it) and `S` its BLAS's SAH cost (what a
    /// ray costs once inside). A degraded tree costs `S / S_rebuilt` times a fresh one, so the
    /// time lost this frame is `T * share_i * (1 - S_rebuilt / S)`. Lost time accumulates
    /// since the last rebuild; BLAS `i` is rebuilt once it exceeds the measured cost of its
    /// last rebuild minus that of its last refit. Until an update is given a trace time
    /// `Auto` acts as `SahThreshold(AUTO_FALLBACK)`.
    pub fn update(
        &mut self,
        deformed: &Deformed,
        pose: &Pose,
        policy: &UpdatePolicy,
        last_trace_ms: Option<f64>,
    ) -> UpdateStats {
        let t0 = Instant::now();
        if let Some(ms) = last_trace_ms.filter(|ms| ms.is_finite() && *ms >= 0.0) {
            self.calibrated = true;
            self.account_lost_time(ms);
        }
        let mut stats = UpdateStats::default();
        for b in 0..self.blases.len() {
            let rec = self.update_blas(b, deformed, policy);
            stats.refits += u32::from(rec.action == BlasAction::Refit);
            stats.rebuilds += u32::from(rec.action == BlasAction::Rebuild);
            stats.blas.push(rec);
        }
        stats.blas_ms = ms_since(t0);
        let t1 = Instant::now();
        self.place_instances(pose);
        self.rebuild_tlas();
        stats.tlas_ms = ms_since(t1);
        self.pose_lights(&pose.world);
        stats
    }

    fn update_blas(&mut self, b: usize, deformed: &Deformed, policy: &UpdatePolicy) -> BlasRecord {
        let (geom, deform, animated) = match self.meta[b].kind {
            BlasKind::Mesh { geom, deform: Some(d), animated } => (geom, d, animated),
            _ => return self.record(b, BlasAction::Kept, 0.0),
        };
        if !animated && !self.meta[b].policy.fresh {
            return self.record(b, BlasAction::Kept, 0.0);
        }
        let Some(dm) = deformed.meshes.get(deform).and_then(Option::as_ref) else {
            return self.record(b, BlasAction::Skipped, 0.0);
        };
        if !self.geoms[geom].set_deformed(dm) {
            return self.record(b, BlasAction::Skipped, 0.0);
        }
        let rebuild = self.meta[b].policy.wants_rebuild(policy, self.calibrated);
        let positions = &self.geoms[geom].positions;
        let start = Instant::now();
        let ok = if rebuild {
            self.blases[b].rebuild(positions, &self.config.build).is_ok()
        } else {
            self.blases[b].refit(positions).is_ok()
        };
        let ms = ms_since(start);
        if !ok {
            return self.record(b, BlasAction::Skipped, ms);
        }
        let sah = self.blases[b].sah_cost();
        let p = &mut self.meta[b].policy;
        p.sah = sah;
        if rebuild {
            *p = PolicyState { sah, sah_at_rebuild: sah, rebuild_ms: ms, refit_ms: p.refit_ms, ..Default::default() };
        } else {
            p.refits_since += 1;
            p.refit_ms = ms;
        }
        self.record(b, if rebuild { BlasAction::Rebuild } else { BlasAction::Refit }, ms)
    }

    fn record(&self, b: usize, action: BlasAction, ms: f64) -> BlasRecord {
        let m = &self.meta[b];
        BlasRecord {
            name: m.name.clone(),
            primitives: self.blases[b].prim_count(),
            deforming: matches!(m.kind, BlasKind::Mesh { deform: Some(_), animated: true, .. }),
            action,
            ms,
            sah: m.policy.sah,
            sah_at_rebuild: m.policy.sah_at_rebuild,
            refits_since: m.policy.refits_since,
            lost_ms: m.policy.lost_ms,
        }
    }

    /// Places every node-driven instance by `pose.world` (skinned ones stay at identity).
    fn place_instances(&mut self, pose: &Pose) {
        for (slot, inst) in self.slots.iter().zip(&mut self.instances) {
            // World-space geometry (skinned meshes, spheres) is re-placed at the identity, undoing
            // a zero transform given by the world limit.
            let m = match slot.node.filter(|_| !slot.world_space) {
                None => Affine3A::IDENTITY,
                Some(node) => match pose.world.get(node) {
                    Some(m) => affine(m),
                    None => continue,
                },
            };
            *inst = kinema_bvh::Instance::new(inst.blas, m);
        }
    }

    /// Adds the estimated trace time lost to degradation during a trace of `trace_ms` to each
    /// deforming BLAS (the `Auto` model).
    fn account_lost_time(&mut self, trace_ms: f64) {
        let mut weight = vec![0.0f64; self.blases.len()];
        for inst in &self.instances {
            let Some(blas) = self.blases.get(inst.blas as usize) else { continue };
            let b = blas.bounds();
            if b.is_empty() {
                continue;
            }
            let wb = b.corners().iter().fold(Aabb::EMPTY, |a, &c| a.grow(inst.world_from_object.transform_point3(c)));
            let sah = self.meta[inst.blas as usize].policy.sah.max(0.0);
            weight[inst.blas as usize] += f64::from(wb.half_area()) * f64::from(sah);
        }
        let total: f64 = weight.iter().sum();
        if total.is_nan() || total <= 0.0 {
            return;
        }
        for (m, w) in self.meta.iter_mut().zip(&weight) {
            let ratio = f64::from(m.policy.ratio());
            if ratio > 1.0 {
                m.policy.lost_ms += trace_ms * (w / total) * (1.0 - 1.0 / ratio);
            }
        }
    }
}
