//! What each policy decided for each deforming BLAS over a bench run, and why (the
//! `policies[].blas` entries of the report).

use kinema_trace::{AutoKeep, BlasAction, Reason, UpdateStats};
use serde::{Deserialize, Serialize};

/// One deforming BLAS under one policy, over the whole run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BlasDecisions {
    /// The BLAS's name (mesh, `#i` instance, `gK` crowd group).
    pub name: String,
    /// Rebuilds, the first frame's build included.
    pub rebuilds: u32,
    /// Refits (with or without rotations).
    pub refits: u32,
    /// Updates left at an old pose (`stale:N`).
    pub stale: u32,
    /// `async`: the updates each background rebuild took from its start to its swap, in
    /// order (empty for other policies).
    pub background_rebuild_frames: Vec<u32>,
    /// Why the last rebuild after the first frame happened; `null` when there was none.
    pub last_rebuild_reason: Option<String>,
    /// Why the last frame did what it did.
    pub last_reason: String,
    /// `auto`: the updates it kept the tree by each strategy (zeros for other policies).
    #[serde(default)]
    pub auto_kept: AutoKept,
}

/// How many updates `auto` kept one BLAS's tree by each exact strategy, and how many of those
/// were run to measure the strategy rather than because it was cheapest.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct AutoKept {
    /// Plain refits.
    pub refit: u32,
    /// Refits with rotations.
    pub rotate: u32,
    /// Partial rebuilds.
    pub partial: u32,
    /// Refits of the clip-aware (T-SAH) tree, its swaps included.
    pub tsah: u32,
    /// Of all of these, the ones run to measure a strategy.
    pub probes: u32,
}

impl AutoKept {
    /// True when `auto` kept nothing (another policy, or rebuilds only).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.refit + self.rotate + self.partial + self.tsah == 0
    }

    fn add(&mut self, keep: AutoKeep, probe: bool) {
        *match keep {
            AutoKeep::Refit => &mut self.refit,
            AutoKeep::Rotate => &mut self.rotate,
            AutoKeep::Partial => &mut self.partial,
            AutoKeep::ClipTree => &mut self.tsah,
        } += 1;
        self.probes += u32::from(probe);
    }
}

/// Adds one update's records of deforming BLASes to `acc` (in record order; a BLAS is
/// matched by its position among the deforming records).
pub fn tally(acc: &mut Vec<BlasDecisions>, update: &UpdateStats) {
    for (i, r) in update.blas.iter().filter(|r| r.deforming).enumerate() {
        if acc.len() <= i {
            acc.push(BlasDecisions {
                name: r.name.to_string(),
                rebuilds: 0,
                refits: 0,
                stale: 0,
                background_rebuild_frames: Vec::new(),
                last_rebuild_reason: None,
                last_reason: String::new(),
                auto_kept: AutoKept::default(),
            });
        }
        let d = &mut acc[i];
        match r.action {
            BlasAction::Rebuild => {
                d.rebuilds += 1;
                // (`auto` with a clip-aware tree makes its first build later, if ever.)
                if r.reason != Reason::FirstPose {
                    d.last_rebuild_reason = Some(r.reason.to_string());
                }
            }
            BlasAction::Refit | BlasAction::Rotate | BlasAction::Partial => d.refits += 1,
            BlasAction::Swap => {
                d.refits += 1;
                if let Reason::Swapped { frames } = r.reason {
                    d.background_rebuild_frames.push(frames);
                }
            }
            BlasAction::Stale => d.stale += 1,
            BlasAction::Kept | BlasAction::Skipped => {}
        }
        if let Reason::Auto { keep, probe, .. } = r.reason {
            d.auto_kept.add(keep, probe);
        }
        d.last_reason = r.reason.to_string();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinema_trace::BlasRecord;

    fn rec(action: BlasAction, reason: Reason) -> BlasRecord {
        BlasRecord {
            name: "m #0".into(),
            primitives: 10,
            deforming: true,
            action,
            reason,
            ms: 0.1,
            sah: 1.0,
            sah_at_rebuild: 1.0,
            refits_since: 0,
            rotations: 0,
            lost_ms: 0.0,
            bounds: kinema_bvh::Aabb::EMPTY,
        }
    }

    #[test]
    fn counts_actions_and_keeps_the_last_reasons() {
        let mut acc = Vec::new();
        let frames = [
            (BlasAction::Rebuild, Reason::FirstPose),
            (BlasAction::Refit, Reason::SahRatio { ratio: 1.2, limit: 1.5 }),
            (BlasAction::Rebuild, Reason::SahRatio { ratio: 1.6, limit: 1.5 }),
            (BlasAction::Refit, Reason::SahRatio { ratio: 1.1, limit: 1.5 }),
            (BlasAction::Swap, Reason::Swapped { frames: 3 }),
        ];
        let rates = kinema_trace::AutoRates([0.5, 0.4, 1.0, f32::NAN]);
        let auto = [
            (BlasAction::Rotate, Reason::Auto { keep: AutoKeep::Rotate, probe: true, rates }),
            (BlasAction::Refit, Reason::Auto { keep: AutoKeep::Refit, probe: false, rates }),
            (BlasAction::Swap, Reason::Auto { keep: AutoKeep::ClipTree, probe: false, rates }),
        ];
        for (a, r) in frames {
            tally(&mut acc, &UpdateStats { blas: vec![rec(a, r)], ..Default::default() });
        }
        assert_eq!(acc.len(), 1);
        assert_eq!((acc[0].rebuilds, acc[0].refits, acc[0].stale), (2, 3, 0));
        assert_eq!(acc[0].last_rebuild_reason.as_deref(), Some("SAH ratio 1.600 > limit 1.5"));
        assert_eq!(acc[0].background_rebuild_frames, [3]);
        assert_eq!(acc[0].last_reason, "background rebuild swapped in after 3 updates");
        assert!(acc[0].auto_kept.is_empty());
        for (a, r) in auto {
            tally(&mut acc, &UpdateStats { blas: vec![rec(a, r)], ..Default::default() });
        }
        let kept = AutoKept { refit: 1, rotate: 1, partial: 0, tsah: 1, probes: 1 };
        assert_eq!((acc[0].auto_kept, acc[0].refits), (kept, 6));
        assert_eq!(
            acc[0].last_reason,
            "clip-aware tree, cheapest per frame (refit 0.500, rotate 0.400, partial 1.000 ms)"
        );
    }
}
