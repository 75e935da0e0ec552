//! Why an update did what it did to one BLAS: the decision's inputs, for the viewer's BVH
//! panel and `kinema bench`.

use super::auto::{AutoKeep, AutoRates};
use super::policy::{PolicyState, UpdatePolicy, AUTO_FALLBACK};
use std::fmt;

/// The reason behind one BLAS's action in one update (plain numbers: no allocation).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Reason {
    /// Static or rigid geometry, or posed once at load: never touched.
    #[default]
    NotDeforming,
    /// The first update of a world: its posed vertices go in by a build.
    FirstPose,
    /// The first update of a world under `auto` with a clip-aware tree: the posed vertices
    /// go in by refitting a copy of that tree (no build).
    ClipTreeFirst,
    /// The policy rebuilds every frame (`rebuild`, `every:1`).
    Always,
    /// The policy never rebuilds (`refit`, `rotate`, `tsah:K`, `partial`).
    Never,
    /// `partial`: subtrees rebuilt this update, their triangles and the budget, and whether
    /// the nodes above them were rebuilt too.
    Partial {
        /// Subtrees rebuilt.
        subtrees: u32,
        /// Triangles in them.
        triangles: u32,
        /// The budget, triangles.
        budget: u32,
        /// The estimated SAH won, in units of the tree's SAH cost.
        gain: f32,
        /// The nodes above a cut of subtrees were rebuilt.
        top: bool,
    },
    /// `every:N`: refits since the last rebuild, and N.
    Every {
        /// Refits since the last rebuild (before this update).
        since: u32,
        /// The policy's N.
        n: u32,
    },
    /// `sah:R`, or `auto` before any trace time is known: the SAH ratio against the limit.
    SahRatio {
        /// SAH now over SAH after the last rebuild (measured after the previous update).
        ratio: f32,
        /// The ratio above which it rebuilds.
        limit: f32,
    },
    /// `auto`'s cost model: trace time lost to the degraded tree since the last rebuild,
    /// against what a rebuild costs over a refit (both ms, measured).
    LostTime {
        /// Estimated trace time lost since the last rebuild, ms.
        lost_ms: f64,
        /// Last rebuild minus last refit, ms.
        threshold_ms: f64,
    },
    /// `auto` kept the tree by the strategy of lowest measured cost per frame (or measured
    /// one it had not, `probe`), from the rates of all of them (see `world/auto.rs`).
    Auto {
        /// The strategy run.
        keep: AutoKeep,
        /// Run to measure it, not because it was cheapest.
        probe: bool,
        /// Every strategy's cost per frame, ms.
        rates: AutoRates,
    },
    /// `auto` left the clip-aware tree for a rebuild: refits with rebuilds measured cheaper.
    LeftClipTree {
        /// Every strategy's cost per frame, ms.
        rates: AutoRates,
    },
    /// `stale:N`: updates left at the old pose, and N.
    Stale {
        /// Updates at the old pose so far (this one included).
        held: u32,
        /// The policy's N.
        n: u32,
    },
    /// The deformed mesh did not fit the BLAS (or the update failed).
    Mismatch,
    /// `async`: refitted; a background rebuild has been running this many updates.
    Background {
        /// Updates since it started.
        frames: u32,
    },
    /// `async`: refitted, and a background rebuild was started from this frame's vertices
    /// (false: as many as may run at once already are, so it waits).
    BackgroundStart {
        /// Whether one was started.
        started: bool,
    },
    /// `async`: a background rebuild finished after this many updates and replaced the tree.
    Swapped {
        /// Updates from its start to the swap.
        frames: u32,
    },
}

impl fmt::Display for Reason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Reason::NotDeforming => f.write_str("static or rigid: never updated"),
            Reason::FirstPose => f.write_str("first pose: built"),
            Reason::ClipTreeFirst => f.write_str("first pose: the clip-aware tree, refitted to it"),
            Reason::Always => f.write_str("the policy rebuilds every frame"),
            Reason::Never => f.write_str("the policy never rebuilds"),
            Reason::Partial { subtrees, triangles, budget, gain, top } => write!(
                f,
                "{subtrees} subtrees rebuilt ({triangles} of {budget} triangles){}, SAH gain {gain:.3}",
                if top { " and the top" } else { "" }
            ),
            Reason::Every { since, n } => write!(f, "{} of {n} updates since the last rebuild", since + 1),
            Reason::SahRatio { ratio, limit } => {
                write!(f, "SAH ratio {ratio:.3} {} limit {limit}", if ratio > limit { ">" } else { "<=" })
            }
            Reason::LostTime { lost_ms, threshold_ms } => write!(
                f,
                "trace time lost {lost_ms:.3} ms {} rebuild - refit {threshold_ms:.3} ms",
                if lost_ms > threshold_ms { ">" } else { "<=" }
            ),
            Reason::Auto { keep, probe: true, rates } => {
                write!(f, "{} to measure it (per frame: {rates} ms)", keep.name())
            }
            Reason::Auto { keep: AutoKeep::ClipTree, rates, .. } => {
                write!(f, "clip-aware tree, cheapest per frame ({rates} ms)")
            }
            Reason::Auto { keep, rates, .. } => write!(f, "{}, cheapest per frame ({rates} ms)", keep.name()),
            Reason::LeftClipTree { rates } => {
                write!(f, "rebuilt: refits with rebuilds cost less per frame than the clip-aware tree ({rates} ms)")
            }
            Reason::Stale { held, n } => write!(f, "stale {held} of {} updates", n.max(1) - 1),
            Reason::Mismatch => f.write_str("the deformed mesh does not fit the BLAS: left as it was"),
            Reason::Background { frames } => write!(f, "refitted; background rebuild running for {frames} updates"),
            Reason::BackgroundStart { started: true } => f.write_str("refitted; background rebuild started"),
            Reason::BackgroundStart { started: false } => {
                f.write_str("refitted; no background rebuild free (one per core beyond the first)")
            }
            Reason::Swapped { frames } => write!(f, "background rebuild swapped in after {frames} updates"),
        }
    }
}

impl PolicyState {
    /// Whether `policy` rebuilds this update, and why. `trace_known` says whether a trace
    /// time has been recorded: without one `Auto` behaves as `SahThreshold(AUTO_FALLBACK)`.
    pub fn decide(&self, policy: &UpdatePolicy, trace_known: bool) -> (bool, Reason) {
        if self.fresh {
            return (true, Reason::FirstPose);
        }
        let sah = |limit: f32| (self.ratio() > limit, Reason::SahRatio { ratio: self.ratio(), limit });
        match *policy {
            UpdatePolicy::Rebuild | UpdatePolicy::RefitRebuildEvery(0 | 1) => (true, Reason::Always),
            UpdatePolicy::Refit
            | UpdatePolicy::Rotate
            | UpdatePolicy::TemporalSah(_)
            | UpdatePolicy::Partial(_)
            | UpdatePolicy::Stale(_)
            | UpdatePolicy::Async => (false, Reason::Never),
            UpdatePolicy::RefitRebuildEvery(n) => {
                (self.refits_since + 1 >= n, Reason::Every { since: self.refits_since, n })
            }
            UpdatePolicy::SahThreshold(r) => sah(r),
            UpdatePolicy::Auto if !trace_known => sah(AUTO_FALLBACK),
            UpdatePolicy::Auto => {
                let threshold_ms = (self.rebuild_ms - self.refit_ms).max(0.0);
                (self.lost_ms > threshold_ms, Reason::LostTime { lost_ms: self.lost_ms, threshold_ms })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reasons_state_the_numbers_they_decided_on() {
        let s = PolicyState {
            sah: 3.0,
            sah_at_rebuild: 2.0,
            refits_since: 3,
            lost_ms: 1.6,
            rebuild_ms: 2.0,
            refit_ms: 0.5,
            ..Default::default()
        };
        assert_eq!(
            s.decide(&UpdatePolicy::SahThreshold(1.4), true),
            (true, Reason::SahRatio { ratio: 1.5, limit: 1.4 })
        );
        assert_eq!(s.decide(&UpdatePolicy::RefitRebuildEvery(5), true), (false, Reason::Every { since: 3, n: 5 }));
        let (yes, why) = s.decide(&UpdatePolicy::Auto, true);
        assert!(yes && why.to_string() == "trace time lost 1.600 ms > rebuild - refit 1.500 ms", "{why}");
        assert_eq!(s.decide(&UpdatePolicy::Auto, false).1.to_string(), "SAH ratio 1.500 <= limit 1.5");
        assert_eq!(s.decide(&UpdatePolicy::Rotate, true), (false, Reason::Never));
        assert_eq!(PolicyState { fresh: true, ..s }.decide(&UpdatePolicy::Refit, true), (true, Reason::FirstPose));
        assert_eq!(Reason::Stale { held: 2, n: 4 }.to_string(), "stale 2 of 3 updates");
        let why = Reason::Partial { subtrees: 3, triangles: 900, budget: 1000, gain: 0.25, top: true };
        assert_eq!(why.to_string(), "3 subtrees rebuilt (900 of 1000 triangles) and the top, SAH gain 0.250");
    }
}
