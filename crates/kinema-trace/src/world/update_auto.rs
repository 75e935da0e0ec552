//! `auto`'s update of one BLAS: a rebuild when it pays (in the background when a core is
//! free), else the strategy of lowest measured cost per frame (see `auto.rs`).

use super::background::{poll, Pending, Polled};
use super::update::{record, run_partial, BlasJob, BlasRecord};
use super::{AutoKeep, BlasAction, BlasMeta, PartialBudget, Reason, PARTIAL_FRACTION};
use crate::frame::ms_since;
use kinema_bvh::Blas;
use std::sync::Arc;
use std::time::Instant;

impl BlasJob<'_> {
    /// `auto` once a trace time is known: the lost-time rule decides a rebuild, else the tree
    /// is kept by the strategy of lowest measured cost per frame, or by one being measured (see
    /// `world/auto.rs`).
    pub(super) fn run_auto(
        &self,
        blas: &mut Blas,
        meta: &mut BlasMeta,
        mesh: (&[glam::Vec3], &Arc<[[u32; 3]]>),
        pending: &mut Option<Pending>,
    ) -> BlasRecord {
        let (positions, indices) = mesh;
        let in_flight = match poll(pending) {
            Polled::Done(built, frames) => {
                let rec = self.swap_background(blas, meta, positions, *built, frames);
                // A tree that degrades fast is rebuilt again at once, as `async` does.
                if meta.auto.degrades_past(rec.ms) {
                    *pending = self.starter.start(positions, indices, self.build);
                }
                return rec;
            }
            Polled::Running(_) => true,
            Polled::Idle => false,
        };
        let plan = meta.auto.plan(meta.policy.rebuild_ms);
        let (mut rebuild, mut reason) = meta.policy.decide(self.policy, true);
        if let Some(leave) = meta.auto.leaves_clip_tree(&plan, meta.policy.rebuild_ms) {
            (rebuild, reason) = (leave, Reason::LeftClipTree { rates: plan.rates });
        }
        // A rebuild that pays runs on a free core (the frame goes on with its strategy and the
        // tree is swapped in when done), else here; none while one is in flight. Off the frame,
        // a rebuild costs the frames only its swap, a refit: it pays once the trace has lost
        // that much.
        let offload = self.background && !in_flight && meta.policy.rebuild_ms >= BACKGROUND_MIN_MS;
        let pays_off_frame = meta.auto.current != AutoKeep::ClipTree && meta.policy.lost_ms > meta.policy.refit_ms;
        let background = offload && (rebuild || pays_off_frame) && {
            *pending = self.starter.start(positions, indices, self.build);
            pending.is_some()
        };
        if rebuild && !in_flight && !background {
            meta.auto.stash_clip_tree(blas);
            meta.auto.rebuilt();
            return BlasRecord { reason, ..self.apply(blas, meta, positions, BlasAction::Rebuild) };
        }
        let before = meta.policy.sah;
        let swap = plan.keep == AutoKeep::ClipTree && meta.auto.current != AutoKeep::ClipTree;
        if matches!(plan.keep, AutoKeep::Partial | AutoKeep::Rotate) {
            meta.auto.stash_clip_tree(blas);
        }
        let mut rec = match plan.keep {
            AutoKeep::Partial => run_partial(blas, meta, positions, PartialBudget::Fraction(PARTIAL_FRACTION)),
            AutoKeep::Rotate => self.apply(blas, meta, positions, BlasAction::Rotate),
            AutoKeep::ClipTree if swap => self.swap_clip_tree(blas, meta, positions),
            AutoKeep::Refit | AutoKeep::ClipTree => self.apply(blas, meta, positions, BlasAction::Refit),
        };
        if rec.action != BlasAction::Skipped {
            if !swap {
                meta.auto.record(plan.keep, rec.ms, before, rec.sah);
            }
            rec.reason = Reason::Auto { keep: plan.keep, probe: plan.probe, rates: plan.rates };
        }
        rec
    }

    /// `auto` switching to the clip-aware tree: the stored tree, moved in (no copy) and
    /// refitted to `positions`, whose SAH over its measured quality stands for a fresh build's
    /// at this pose. Without a stored tree the tree in place is refitted.
    pub(super) fn swap_clip_tree(&self, blas: &mut Blas, meta: &mut BlasMeta, positions: &[glam::Vec3]) -> BlasRecord {
        let start = Instant::now();
        let Some(clip) = meta.auto.clip.as_mut() else {
            return self.apply(blas, meta, positions, BlasAction::Refit);
        };
        let Some(mut tree) = clip.blas.take() else {
            return self.apply(blas, meta, positions, BlasAction::Refit);
        };
        if tree.refit(positions).is_err() {
            clip.blas = Some(tree);
            return BlasRecord { reason: Reason::Mismatch, ..record(blas, meta, BlasAction::Skipped, ms_since(start)) };
        }
        *blas = *tree;
        let ms = ms_since(start);
        let sah = blas.sah_cost();
        let reference = (f64::from(sah) / clip.quality.max(1.0)) as f32;
        let p = &mut meta.policy;
        p.restart(sah, reference, ms);
        // Until a rebuild is measured, the fresh builds made beside the clip tree price one.
        if p.rebuild_ms <= 0.0 {
            p.rebuild_ms = clip.build_ms;
        }
        meta.auto.current = AutoKeep::ClipTree;
        record(blas, meta, BlasAction::Swap, ms)
    }

    /// `auto`: a background rebuild finished; it is refitted to this pose and replaces the
    /// tree, as a rebuild would (its measured rebuild cost is kept).
    fn swap_background(
        &self,
        blas: &mut Blas,
        meta: &mut BlasMeta,
        positions: &[glam::Vec3],
        mut built: Blas,
        frames: u32,
    ) -> BlasRecord {
        let start = Instant::now();
        if built.refit(positions).is_err() {
            return self.apply(blas, meta, positions, BlasAction::Refit);
        }
        // The tree in place goes into the clip-tree stash if that wants it (moved, not copied).
        drop(meta.auto.stash_replaced(std::mem::replace(blas, built)));
        let ms = ms_since(start);
        let sah = blas.sah_cost();
        meta.policy.restart(sah, sah, ms);
        meta.auto.rebuilt();
        BlasRecord { reason: Reason::Swapped { frames }, ..record(blas, meta, BlasAction::Swap, ms) }
    }
}

/// Rebuilds measured shorter than this (ms) are made in the frame: a thread costs about as
/// much, and the tree would come a frame late.
const BACKGROUND_MIN_MS: f64 = 0.5;
