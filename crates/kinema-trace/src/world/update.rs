//! Moving the world to a new pose: deforming BLASes refit or rebuilt, instances placed, TLAS
//! rebuilt, lights posed.

use super::background::{poll, Background, Pending, Polled, Starter};
use super::{affine, BlasKind, BlasMeta, MeshGeom, PolicyState, World};
use super::{BlasAction, PartialBudget, Reason, UpdatePolicy};
use crate::frame::ms_since;
use glam::Affine3A;
use kinema_anim::{Deformed, Pose};
use kinema_bvh::{Aabb, Blas, BuildConfig};
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// What the trace since the previous update cost, for the `Auto` cost model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceCost<'a> {
    /// Trace time of the whole frame (all its passes), ms.
    pub ms: f64,
    /// Each BLAS's share of that time (fractions in [`World::blases`] order, summing to at
    /// most 1), measured on sampled rays by [`World::trace_shares`]; `None` (or a slice of
    /// another length) for the area-times-SAH estimate.
    pub blas_shares: Option<&'a [f64]>,
}

/// What one update did to one BLAS, with its quality.
#[derive(Clone, Debug, PartialEq)]
pub struct BlasRecord {
    /// Mesh name (with `#i`, the motion-plan instance, for a deforming instance's own BLAS,
    /// and `gK`, the crowd group, in a crowd). Shared, so a record costs no allocation.
    pub name: Arc<str>,
    /// Triangles (or spheres).
    pub primitives: usize,
    /// True for a BLAS that follows deformed vertices.
    pub deforming: bool,
    /// What happened this update.
    pub action: BlasAction,
    /// Why: the decision and the numbers it was made on.
    pub reason: Reason,
    /// Time of the refit or rebuild, ms (0 when kept).
    pub ms: f64,
    /// SAH cost now (see `kinema_bvh::Blas::sah_cost`).
    pub sah: f32,
    /// SAH cost right after the last rebuild.
    pub sah_at_rebuild: f32,
    /// Refits since the last rebuild.
    pub refits_since: u32,
    /// Tree rotations this update made (`rotate`; 0 otherwise).
    pub rotations: u32,
    /// The `Auto` policy's estimate of trace time lost to degradation since the last rebuild, ms.
    pub lost_ms: f64,
    /// The BLAS's box after this update (object space; world space for skinned meshes),
    /// read while the tree was in cache; the TLAS update places instances by it.
    pub bounds: Aabb,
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
    /// BLASes refitted (with or without rotations).
    pub refits: u32,
    /// BLASes rebuilt.
    pub rebuilds: u32,
    /// The TLAS was rebuilt (false: refitted, see [`crate::TLAS_REFIT_LIMIT`]).
    pub tlas_rebuilt: bool,
    /// TLAS SAH cost now over its cost right after its last build (1 after a rebuild; 0 for
    /// an empty TLAS).
    pub tlas_sah_ratio: f32,
}

impl UpdateStats {
    /// The largest SAH ratio over deforming BLASes (1 without any).
    #[must_use]
    pub fn worst_sah_ratio(&self) -> f32 {
        self.blas.iter().filter(|b| b.deforming).map(BlasRecord::sah_ratio).fold(1.0, f32::max)
    }
}

impl World {
    /// Moves the world to a new pose: each deforming BLAS takes its vertices from its crowd
    /// group's entry of `deformed` (entry 0 without a crowd) and is refitted or rebuilt as
    /// `policy` says (static and rigid BLASes are untouched; the first update after
    /// [`World::new`] always rebuilds deforming ones), then instances are placed by their
    /// group's `poses` entry (and their crowd placement), the TLAS rebuilt and the lights
    /// posed by `poses[0]`. BLASes update in parallel on rayon's pool.
    ///
    /// `deformed` and `poses` must come from the scene and plan the world was made with
    /// ([`kinema_anim::Animator::deformed_groups`] and [`kinema_anim::Animator::poses`]); a
    /// deformed mesh whose sizes do not match, or a group past the slices, is skipped (its
    /// record says so), never a panic.
    ///
    /// **The `Auto` cost model.** `last_trace_ms` is the trace time `T` of the frame traced
    /// since the previous update (all its passes), measured by the caller; `None` when
    /// nothing was traced (negative or non-finite values count as `None`). The share of `T`
    /// spent in BLAS `i` is estimated as `A_i * S_i / sum_j(A_j * S_j)` over all instances,
    /// where `A` is the half area of the instance's world box (how likely a ray enters it) and
    /// `S` its BLAS's SAH cost (what a ray costs once inside); [`World::update_traced`] takes
    /// measured shares instead. A degraded tree costs `S / S_rebuilt` times a fresh one, so
    /// the time lost this frame is `T * share_i * (1 - S_rebuilt / S)`. Lost time accumulates
    /// since the last rebuild; BLAS `i` is rebuilt once it exceeds the measured cost of its
    /// last rebuild minus that of its last refit. Until an update is given a trace time `Auto`
    /// acts as `SahThreshold(AUTO_FALLBACK)`.
    pub fn update(
        &mut self,
        deformed: &[Deformed],
        poses: &[Pose],
        policy: &UpdatePolicy,
        last_trace_ms: Option<f64>,
    ) -> UpdateStats {
        let trace = last_trace_ms.map(|ms| TraceCost { ms, blas_shares: None });
        self.update_traced(deformed, poses, policy, trace)
    }

    /// [`World::update`] told what the last trace cost: its time and, when measured, each
    /// BLAS's share of it ([`TraceCost`], shares from [`World::trace_shares`]), which `Auto`
    /// then uses instead of its area-times-SAH estimate.
    pub fn update_traced(
        &mut self,
        deformed: &[Deformed],
        poses: &[Pose],
        policy: &UpdatePolicy,
        last_trace: Option<TraceCost<'_>>,
    ) -> UpdateStats {
        let t0 = Instant::now();
        if let Some(pose) = poses.first() {
            // Animated materials and lights need no BVH work: their values are copied in.
            pose.properties.apply_to_materials(&mut self.materials);
            self.lights.apply_properties(&pose.properties);
        }
        if let Some(trace) = last_trace.filter(|t| t.ms.is_finite() && t.ms >= 0.0) {
            self.calibrated = true;
            self.account_lost_time(trace);
        }
        let (meshes, count) = (self.geoms.len(), self.blases.len());
        if self.background.pending.len() != meshes {
            self.background = Background::new(meshes);
        }
        let starter = self.background.starter();
        let job = BlasJob {
            deformed,
            policy,
            calibrated: self.calibrated,
            build: &self.config.build,
            starter,
            background: self.config.background_rebuilds,
        };
        let (mesh_blases, rest) = self.blases.split_at_mut(meshes);
        let (mesh_meta, rest_meta) = self.meta.split_at_mut(meshes);
        let work = mesh_blases
            .par_iter_mut()
            .zip(mesh_meta.par_iter_mut())
            .zip(self.geoms.par_iter_mut())
            .zip(self.background.pending.par_iter_mut());
        // Sized once for every record (the one allocation of an update).
        let mut blas: Vec<BlasRecord> = Vec::with_capacity(count);
        blas.par_extend(work.map(|(((b, m), g), p)| job.run(b, m, g, p)));
        blas.extend(rest.iter().zip(rest_meta.iter()).map(|(b, m)| record(b, m, BlasAction::Kept, 0.0)));
        let mut stats = UpdateStats { blas, ..Default::default() };
        for rec in &stats.blas {
            stats.refits += u32::from(matches!(
                rec.action,
                BlasAction::Refit | BlasAction::Rotate | BlasAction::Partial | BlasAction::Swap
            ));
            stats.rebuilds += u32::from(rec.action == BlasAction::Rebuild);
        }
        stats.blas_ms = ms_since(t0);
        let t1 = Instant::now();
        // Every BLAS's box from its record (read while its tree was in cache), for placing
        // the instances and refitting the TLAS without a second visit to each root.
        self.blas_boxes.clear();
        self.blas_boxes.extend(stats.blas.iter().map(|r| r.bounds));
        self.place_instances(poses);
        (stats.tlas_rebuilt, stats.tlas_sah_ratio) = self.update_tlas();
        stats.tlas_ms = ms_since(t1);
        if let Some(pose) = poses.first() {
            self.pose_lights(&pose.world, &pose.visible);
        }
        stats
    }

    /// Places every node-driven instance by its group's `world` matrices (then its GPU
    /// instance transform, if any), after its crowd placement (skinned ones by the placement
    /// alone); an instance whose node its group's pose hides (KHR_node_visibility) gets a zero
    /// transform, which the TLAS skips.
    fn place_instances(&mut self, poses: &[Pose]) {
        for (slot, inst) in self.slots.iter().zip(&mut self.instances) {
            let pose = poses.get(slot.group as usize);
            if slot.node.is_some_and(|n| pose.and_then(|p| p.visible.get(n)) == Some(&false)) {
                *inst = kinema_bvh::Instance::new(inst.blas, Affine3A::ZERO);
                continue;
            }
            // World-space geometry (skinned meshes, spheres) is re-placed at the identity, undoing
            // a zero transform given by the world limit.
            let m = match slot.node.filter(|_| !slot.world_space) {
                None => Affine3A::IDENTITY,
                Some(node) => match poses.get(slot.group as usize).and_then(|p| p.world.get(node)) {
                    Some(m) => affine(m),
                    None => continue,
                },
            };
            let m = match slot.local.and_then(|k| self.locals.get(k as usize)) {
                Some(local) => m * *local,
                None => m,
            };
            let placement = slot.member.and_then(|m| self.placements.get(m as usize)).copied();
            *inst = kinema_bvh::Instance::new(inst.blas, placement.map_or(m, |p| p * m));
        }
    }

    /// Adds the trace time lost to degradation during a trace of `trace.ms` to each deforming
    /// BLAS (the `Auto` model), by the measured shares when given (one per BLAS), else by the
    /// area-times-SAH estimate.
    fn account_lost_time(&mut self, trace: TraceCost<'_>) {
        let mut share = std::mem::take(&mut self.lost_weight);
        share.clear();
        share.resize(self.blases.len(), 0.0);
        match trace.blas_shares.filter(|s| s.len() == self.blases.len()) {
            // Fractions of the whole trace: the rest is the TLAS, planes and shading, which no
            // BLAS update changes.
            Some(measured) => {
                for (w, &m) in share.iter_mut().zip(measured) {
                    *w = if m.is_finite() { m.max(0.0) } else { 0.0 };
                }
            }
            None => self.estimate_shares(&mut share),
        }
        for (m, w) in self.meta.iter_mut().zip(&share) {
            m.auto.traced(trace.ms * w);
            let ratio = f64::from(m.policy.ratio());
            if ratio > 1.0 {
                m.policy.lost_ms += trace.ms * w * (1.0 - 1.0 / ratio);
            }
        }
        self.lost_weight = share;
    }

    /// Each BLAS's estimated share of the trace into `share` (zeros in, one per BLAS): its
    /// instances' world-box half areas times its SAH cost, over the sum for all instances
    /// (all zeros when that sum is 0).
    fn estimate_shares(&self, share: &mut [f64]) {
        for inst in &self.instances {
            let Some(&b) = self.blas_boxes.get(inst.blas as usize) else { continue };
            if b.is_empty() {
                continue;
            }
            let wb = b.corners().iter().fold(Aabb::EMPTY, |a, &c| a.grow(inst.world_from_object.transform_point3(c)));
            let sah = self.meta[inst.blas as usize].policy.sah.max(0.0);
            share[inst.blas as usize] += f64::from(wb.half_area()) * f64::from(sah);
        }
        let total: f64 = share.iter().sum();
        for w in share.iter_mut() {
            *w = if total > 0.0 { *w / total } else { 0.0 };
        }
    }
}

/// What every BLAS's update this frame shares.
pub(super) struct BlasJob<'a> {
    pub deformed: &'a [Deformed],
    pub policy: &'a UpdatePolicy,
    pub calibrated: bool,
    pub build: &'a BuildConfig,
    pub starter: Starter,
    /// `auto` may rebuild in the background ([`super::WorldConfig::background_rebuilds`]).
    pub background: bool,
}

impl BlasJob<'_> {
    /// Updates one mesh BLAS from its group's deformed vertices, as the policy says.
    fn run(
        &self,
        blas: &mut Blas,
        meta: &mut BlasMeta,
        geom: &mut MeshGeom,
        pending: &mut Option<Pending>,
    ) -> BlasRecord {
        let (deform, animated, group) = match meta.kind {
            BlasKind::Mesh { deform: Some(d), animated, group, .. } => (d, animated, group),
            _ => return record(blas, meta, BlasAction::Kept, 0.0),
        };
        if !animated && !meta.policy.fresh {
            return record(blas, meta, BlasAction::Kept, 0.0);
        }
        if meta.policy.stays_stale(self.policy) {
            meta.policy.stale_for += 1;
            let (held, n) = (
                meta.policy.stale_for,
                match self.policy {
                    UpdatePolicy::Stale(n) => *n,
                    _ => 0,
                },
            );
            return BlasRecord { reason: Reason::Stale { held, n }, ..record(blas, meta, BlasAction::Stale, 0.0) };
        }
        meta.policy.stale_for = 0;
        let dm = self.deformed.get(group).and_then(|d| d.meshes.get(deform)).and_then(Option::as_ref);
        let Some(dm) = dm.filter(|dm| geom.set_deformed(dm)) else {
            return BlasRecord { reason: Reason::Mismatch, ..record(blas, meta, BlasAction::Skipped, 0.0) };
        };
        let positions = geom.posed_positions(dm);
        let clip_first = meta.auto.clip.as_ref().is_some_and(super::auto::ClipTree::fits_the_first_pose);
        if *self.policy == UpdatePolicy::Auto && meta.policy.fresh && clip_first {
            // The first pose goes in by the clip tree: no build.
            return BlasRecord { reason: Reason::ClipTreeFirst, ..self.swap_clip_tree(blas, meta, positions) };
        }
        if *self.policy == UpdatePolicy::Auto && self.calibrated {
            return self.run_auto(blas, meta, (positions, &geom.indices), pending);
        }
        let (rebuild, reason) = meta.policy.decide(self.policy, self.calibrated);
        if !rebuild && *self.policy == UpdatePolicy::Async {
            return self.run_async(blas, meta, (positions, &geom.indices), pending);
        }
        if let (false, UpdatePolicy::Partial(budget)) = (rebuild, self.policy) {
            return run_partial(blas, meta, positions, *budget);
        }
        let op = match (rebuild, *self.policy == UpdatePolicy::Rotate) {
            (true, _) => BlasAction::Rebuild,
            (false, true) => BlasAction::Rotate,
            (false, false) => BlasAction::Refit,
        };
        BlasRecord { reason, ..self.apply(blas, meta, positions, op) }
    }

    /// Rebuilds (`op` = `Rebuild`), refits with rotations (`Rotate`) or refits (anything
    /// else) the BLAS to `positions`, and keeps its policy state; the record's reason is left
    /// for the caller.
    pub(super) fn apply(
        &self,
        blas: &mut Blas,
        meta: &mut BlasMeta,
        positions: &[glam::Vec3],
        op: BlasAction,
    ) -> BlasRecord {
        let start = Instant::now();
        let (ok, rotations) = match op {
            BlasAction::Rebuild => (blas.rebuild(positions, self.build).is_ok(), 0),
            BlasAction::Rotate => blas.refit_rotate(positions).map_or((false, 0), |n| (true, n)),
            _ => (blas.refit(positions).is_ok(), 0),
        };
        let ms = ms_since(start);
        if !ok {
            return BlasRecord { reason: Reason::Mismatch, ..record(blas, meta, BlasAction::Skipped, ms) };
        }
        let sah = blas.sah_cost();
        let p = &mut meta.policy;
        p.sah = sah;
        if op == BlasAction::Rebuild {
            *p = PolicyState { sah, sah_at_rebuild: sah, rebuild_ms: ms, refit_ms: p.refit_ms, ..Default::default() };
        } else {
            p.refits_since += 1;
            p.refit_ms = ms;
        }
        let op = match op {
            BlasAction::Rebuild | BlasAction::Rotate => op,
            _ => BlasAction::Refit,
        };
        BlasRecord { rotations: u32::try_from(rotations).unwrap_or(u32::MAX), ..record(blas, meta, op, ms) }
    }
}

impl BlasJob<'_> {
    /// `async`, past the first pose: swaps in a finished background rebuild (refitted to
    /// this pose), else refits, and starts the next rebuild when none is in flight. `mesh` is
    /// the posed positions and the mesh's triangles.
    fn run_async(
        &self,
        blas: &mut Blas,
        meta: &mut BlasMeta,
        mesh: (&[glam::Vec3], &Arc<[[u32; 3]]>),
        pending: &mut Option<Pending>,
    ) -> BlasRecord {
        let (positions, indices) = mesh;
        let start = Instant::now();
        let (action, reason) = match poll(pending) {
            Polled::Done(built, frames) => {
                *blas = *built;
                (BlasAction::Swap, Reason::Swapped { frames })
            }
            Polled::Running(frames) => (BlasAction::Refit, Reason::Background { frames }),
            Polled::Idle => {
                *pending = self.starter.start(positions, indices, self.build);
                (BlasAction::Refit, Reason::BackgroundStart { started: pending.is_some() })
            }
        };
        if blas.refit(positions).is_err() {
            return BlasRecord { reason: Reason::Mismatch, ..record(blas, meta, BlasAction::Skipped, ms_since(start)) };
        }
        let ms = ms_since(start);
        let sah = blas.sah_cost();
        let p = &mut meta.policy;
        p.sah = sah;
        if action == BlasAction::Swap {
            // The new tree, fitted to this pose, is the reference its degradation is measured from.
            p.restart(sah, sah, ms);
        } else {
            p.refits_since += 1;
            p.refit_ms = ms;
        }
        BlasRecord { reason, ..record(blas, meta, action, ms) }
    }
}

/// `partial`, past the first pose: refits and rebuilds the worst subtrees within the budget.
pub(super) fn run_partial(
    blas: &mut Blas,
    meta: &mut BlasMeta,
    positions: &[glam::Vec3],
    budget: PartialBudget,
) -> BlasRecord {
    let triangles = budget.triangles(blas.prim_count(), meta.policy.rebuild_ms);
    let start = Instant::now();
    let Ok(report) = blas.refit_partial(positions, triangles) else {
        return BlasRecord { reason: Reason::Mismatch, ..record(blas, meta, BlasAction::Skipped, ms_since(start)) };
    };
    let ms = ms_since(start);
    let sat = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
    let reason = Reason::Partial {
        subtrees: sat(report.subtrees),
        triangles: sat(report.primitives),
        budget: sat(triangles),
        gain: report.gain,
        top: report.top,
    };
    let p = &mut meta.policy;
    p.sah = blas.sah_cost();
    p.refits_since += 1;
    p.refit_ms = ms;
    BlasRecord { reason, ..record(blas, meta, BlasAction::Partial, ms) }
}

/// The record of one BLAS after `action` took `ms`.
pub(super) fn record(blas: &Blas, m: &BlasMeta, action: BlasAction, ms: f64) -> BlasRecord {
    BlasRecord {
        name: Arc::clone(&m.name),
        primitives: blas.prim_count(),
        deforming: matches!(m.kind, BlasKind::Mesh { deform: Some(_), animated: true, .. }),
        action,
        reason: Reason::NotDeforming,
        ms,
        sah: m.policy.sah,
        sah_at_rebuild: m.policy.sah_at_rebuild,
        refits_since: m.policy.refits_since,
        rotations: 0,
        lost_ms: m.policy.lost_ms,
        bounds: blas.bounds(),
    }
}
