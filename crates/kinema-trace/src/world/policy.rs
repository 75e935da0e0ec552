//! How a deforming BLAS follows its mesh each frame: refit, rebuild, or decide.

use std::fmt;
use std::str::FromStr;

/// The per-frame update policy for deforming BLASes (static and rigid meshes are never
/// touched). Parsed from `refit`, `rotate`, `tsah[:K]`, `async`, `partial[:B]`, `rebuild`,
/// `every:N`, `sah:R`, `auto`, `stale:N`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum UpdatePolicy {
    /// Rebuild every deforming BLAS every frame: best trees, highest update cost.
    Rebuild,
    /// Refit every frame, never rebuild: cheapest update, the tree degrades as the mesh moves.
    Refit,
    /// Refit with tree rotations every frame, never rebuild (Kopta et al. 2012; see
    /// `kinema_bvh::Blas::refit_rotate`): the topology follows the mesh a little each frame,
    /// so the tree degrades far less than a plain refit's, for the cost of a refit plus one
    /// collapse to the traced layout.
    Rotate,
    /// A clip-aware topology (Bittner and Meister 2015, T-SAH): each deforming BLAS is built
    /// once over `K` poses sampled evenly over the clip, both ends included, with the SAH
    /// summed over them ([`crate::World::prepare_clip_topology`], which the caller runs when
    /// the clip is chosen, with poses from [`crate::clip_pose_samples`]), then only refitted.
    /// Without that preparation it is a plain refit.
    TemporalSah(u32),
    /// Asynchronous rebuilds (Ize, Wald and Parker 2007): every frame refits; a rebuild of
    /// each deforming BLAS runs on a background thread from one frame's vertices, and the
    /// first update after it finishes refits the new tree to its pose and swaps it in, then
    /// starts the next. A frame never waits for a rebuild. At most one rebuild per core
    /// beyond the first runs at once (one on a 2-core machine).
    Async,
    /// Partial rebuilds (selective restructuring, Yoon et al. 2007): every update refits, then
    /// rebuilds from scratch the subtrees whose SAH grew most since they were last built,
    /// within the budget, and the nodes above them (see `kinema_bvh::Blas::refit_partial`).
    /// Never a full rebuild after the first.
    Partial(PartialBudget),
    /// Refit, and rebuild every `n`th update since the last rebuild (`n = 0` or `1`: rebuild
    /// every frame).
    RefitRebuildEvery(u32),
    /// Refit, and rebuild when the SAH cost measured after the previous update exceeds
    /// `ratio` times the cost right after the last rebuild (decided one frame late, so no
    /// refit is wasted). A ratio below 1 rebuilds every frame.
    SahThreshold(f32),
    /// Rebuild a mesh when the trace time it has lost to its degraded tree since the last
    /// rebuild exceeds what a rebuild costs over a refit; see [`crate::World::update`] for the
    /// cost model.
    #[default]
    Auto,
    /// Lossy: a deforming BLAS (and the geometry shaded with it) follows its mesh only every
    /// `n`th update, by a refit, and stays at the pose it had in between, so rays see a stale
    /// shape (`n = 0` or `1`: every frame, as `Refit`). The one policy whose hits differ from a
    /// rebuild's: `kinema bench --trade` measures its image error; `kinema verify` does not
    /// check it.
    Stale(u32),
}

/// How much of a BLAS one `partial` update may rebuild.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PartialBudget {
    /// This fraction of the BLAS's triangles (0 to 1), e.g. `partial:0.1`.
    Fraction(f32),
    /// Subtree rebuilds of about this many milliseconds, e.g. `partial:2ms`: converted to
    /// triangles at the time per triangle of the BLAS's last full rebuild (measured).
    Ms(f32),
}

impl PartialBudget {
    /// The budget in triangles for a BLAS of `prims` triangles whose last full rebuild took
    /// `rebuild_ms` (0 or unknown: the fraction 0.1 is used for an `Ms` budget).
    #[must_use]
    pub fn triangles(self, prims: usize, rebuild_ms: f64) -> usize {
        let n = prims as f64;
        let t = match self {
            PartialBudget::Fraction(f) => n * f64::from(f),
            PartialBudget::Ms(ms) if rebuild_ms > 0.0 => n * f64::from(ms) / rebuild_ms,
            PartialBudget::Ms(_) => n * f64::from(PARTIAL_FRACTION),
        };
        t.clamp(0.0, n) as usize
    }
}

impl fmt::Display for PartialBudget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PartialBudget::Fraction(x) => write!(f, "{x}"),
            PartialBudget::Ms(ms) => write!(f, "{ms}ms"),
        }
    }
}

/// Parses `0.1` (a fraction, 0 to 1) or `2ms` (milliseconds, finite and not negative).
fn parse_budget(b: &str) -> Option<PartialBudget> {
    let b = b.trim();
    if let Some(ms) = b.strip_suffix("ms") {
        let ms: f32 = ms.trim().parse().ok()?;
        return (ms.is_finite() && ms >= 0.0).then_some(PartialBudget::Ms(ms));
    }
    let f: f32 = b.parse().ok()?;
    (0.0..=1.0).contains(&f).then_some(PartialBudget::Fraction(f))
}

/// A policy string that does not parse.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown update policy {0:?} (expected refit, rotate, tsah[:K] with K 1 to 64, async, partial[:B] with B a fraction 0 to 1 or milliseconds like 2ms, rebuild, every:N, sah:R, auto or stale:N)")]
pub struct PolicyParseError(pub String);

impl FromStr for UpdatePolicy {
    type Err = PolicyParseError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim().to_ascii_lowercase();
        let err = || PolicyParseError(s.to_string());
        match t.as_str() {
            "refit" => return Ok(UpdatePolicy::Refit),
            "rotate" => return Ok(UpdatePolicy::Rotate),
            "async" => return Ok(UpdatePolicy::Async),
            "tsah" => return Ok(UpdatePolicy::TemporalSah(TSAH_POSES)),
            "rebuild" => return Ok(UpdatePolicy::Rebuild),
            "auto" => return Ok(UpdatePolicy::Auto),
            "partial" => return Ok(UpdatePolicy::Partial(PartialBudget::Fraction(PARTIAL_FRACTION))),
            _ => {}
        }
        if let Some(b) = t.strip_prefix("partial:") {
            return parse_budget(b).map(UpdatePolicy::Partial).ok_or_else(err);
        }
        if let Some(n) = t.strip_prefix("every:") {
            return n.trim().parse::<u32>().map(UpdatePolicy::RefitRebuildEvery).map_err(|_| err());
        }
        if let Some(k) = t.strip_prefix("tsah:") {
            let k = k.trim().parse::<u32>().map_err(|_| err())?;
            return if (1..=kinema_bvh::MAX_POSES as u32).contains(&k) {
                Ok(UpdatePolicy::TemporalSah(k))
            } else {
                Err(err())
            };
        }
        if let Some(n) = t.strip_prefix("stale:") {
            return n.trim().parse::<u32>().map(UpdatePolicy::Stale).map_err(|_| err());
        }
        if let Some(r) = t.strip_prefix("sah:") {
            let r: f32 = r.trim().parse().map_err(|_| err())?;
            return if r.is_finite() && r > 0.0 { Ok(UpdatePolicy::SahThreshold(r)) } else { Err(err()) };
        }
        Err(err())
    }
}

impl fmt::Display for UpdatePolicy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UpdatePolicy::Rebuild => f.write_str("rebuild"),
            UpdatePolicy::Refit => f.write_str("refit"),
            UpdatePolicy::Rotate => f.write_str("rotate"),
            UpdatePolicy::Async => f.write_str("async"),
            UpdatePolicy::TemporalSah(k) => write!(f, "tsah:{k}"),
            UpdatePolicy::Partial(b) => write!(f, "partial:{b}"),
            UpdatePolicy::RefitRebuildEvery(n) => write!(f, "every:{n}"),
            UpdatePolicy::SahThreshold(r) => write!(f, "sah:{r}"),
            UpdatePolicy::Auto => f.write_str("auto"),
            UpdatePolicy::Stale(n) => write!(f, "stale:{n}"),
        }
    }
}

/// What an update did to one BLAS.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BlasAction {
    /// Static or rigid geometry: untouched.
    Kept,
    /// Boxes recomputed over the moved vertices.
    Refit,
    /// Boxes recomputed with tree rotations (`rotate`).
    Rotate,
    /// Boxes recomputed and the worst subtrees rebuilt (`partial`).
    Partial,
    /// A tree rebuilt in the background (`async`) was refitted to this pose and swapped in.
    Swap,
    /// Built again from scratch.
    Rebuild,
    /// The deformed mesh did not match (vertex counts changed): left as it was.
    Skipped,
    /// Left at an earlier pose on purpose (`stale:N`).
    Stale,
}

impl BlasAction {
    /// A short lower-case name for tables.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            BlasAction::Kept => "kept",
            BlasAction::Refit => "refit",
            BlasAction::Rotate => "rotate",
            BlasAction::Partial => "partial",
            BlasAction::Swap => "swap",
            BlasAction::Rebuild => "rebuild",
            BlasAction::Skipped => "skipped",
            BlasAction::Stale => "stale",
        }
    }
}

/// Policy state kept per deforming BLAS between updates.
#[derive(Clone, Debug, Default)]
pub(crate) struct PolicyState {
    /// SAH cost now (after the last update).
    pub sah: f32,
    /// SAH cost right after the last rebuild.
    pub sah_at_rebuild: f32,
    /// Refits since the last rebuild.
    pub refits_since: u32,
    /// Measured cost of the last rebuild, ms.
    pub rebuild_ms: f64,
    /// Measured cost of the last refit, ms (0 before the first).
    pub refit_ms: f64,
    /// Estimated trace time lost to degradation since the last rebuild, ms.
    pub lost_ms: f64,
    /// True until the first update has put the posed geometry in (always rebuilds then).
    pub fresh: bool,
    /// Updates left at the old pose since the last refit or rebuild (`stale:N`).
    pub stale_for: u32,
}

impl PolicyState {
    /// SAH now over SAH after the last rebuild (1 when unknown).
    pub fn ratio(&self) -> f32 {
        if self.sah_at_rebuild > 0.0 && self.sah.is_finite() {
            self.sah / self.sah_at_rebuild
        } else {
            1.0
        }
    }

    /// A new tree went in at SAH cost `sah` by a refit of `refit_ms` (a background rebuild
    /// swapped in, or `auto`'s clip tree): its degradation is measured from `reference` (the
    /// SAH a fresh build would have here), nothing is lost yet, and the measured rebuild cost
    /// is kept.
    pub fn restart(&mut self, sah: f32, reference: f32, refit_ms: f64) {
        *self =
            PolicyState { sah, sah_at_rebuild: reference, rebuild_ms: self.rebuild_ms, refit_ms, ..Default::default() };
    }

    /// True when `policy` leaves the BLAS at its old pose this update (`stale:N` between its
    /// refits; never before the first pose is in).
    pub fn stays_stale(&self, policy: &UpdatePolicy) -> bool {
        match *policy {
            UpdatePolicy::Stale(n) => !self.fresh && self.stale_for + 1 < n.max(1),
            _ => false,
        }
    }
}

/// The fraction of a BLAS `partial` rebuilds per update when no budget is given.
pub const PARTIAL_FRACTION: f32 = 0.1;

/// Poses `tsah` samples when no `K` is given.
pub const TSAH_POSES: u32 = 8;

/// The SAH ratio at which `Auto` rebuilds while no trace time is known.
pub const AUTO_FALLBACK: f32 = 1.5;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_and_print_round_trip() {
        for s in [
            "refit",
            "rotate",
            "tsah:8",
            "tsah:1",
            "async",
            "partial:0.1",
            "partial:1",
            "partial:2.5ms",
            "rebuild",
            "every:8",
            "sah:1.5",
            "auto",
            "stale:3",
        ] {
            let p: UpdatePolicy = s.parse().unwrap();
            assert_eq!(p.to_string(), s);
        }
        assert_eq!(" Every:3 ".parse::<UpdatePolicy>(), Ok(UpdatePolicy::RefitRebuildEvery(3)));
        assert_eq!("tsah".parse::<UpdatePolicy>(), Ok(UpdatePolicy::TemporalSah(TSAH_POSES)));
        assert_eq!("partial".parse::<UpdatePolicy>(), Ok(UpdatePolicy::Partial(PartialBudget::Fraction(0.1))));
        assert_eq!("partial: 3 ms".parse::<UpdatePolicy>(), Ok(UpdatePolicy::Partial(PartialBudget::Ms(3.0))));
        for bad in [
            "",
            "every:",
            "every:-1",
            "sah:x",
            "sah:-2",
            "sah:nan",
            "fast",
            "stale:",
            "stale:x",
            "tsah:0",
            "tsah:65",
            "tsah:x",
            "partial:",
            "partial:1.5",
            "partial:-0.1",
            "partial:nan",
            "partial:-2ms",
            "partial:infms",
            "partial:x",
        ] {
            assert!(bad.parse::<UpdatePolicy>().is_err(), "{bad}");
        }
    }

    #[test]
    fn decisions_follow_the_policy() {
        let mut s = PolicyState { sah: 3.0, sah_at_rebuild: 2.0, refits_since: 3, ..Default::default() };
        assert!(UpdatePolicy::Rebuild.eq(&UpdatePolicy::Rebuild) && s.decide(&UpdatePolicy::Rebuild, true).0);
        assert!(!s.decide(&UpdatePolicy::Refit, true).0 && !s.decide(&UpdatePolicy::Rotate, true).0);
        assert!(s.decide(&UpdatePolicy::RefitRebuildEvery(4), true).0);
        assert!(!s.decide(&UpdatePolicy::RefitRebuildEvery(5), true).0);
        assert!(s.decide(&UpdatePolicy::SahThreshold(1.4), true).0);
        assert!(!s.decide(&UpdatePolicy::SahThreshold(1.6), true).0);
        s.rebuild_ms = 2.0;
        s.refit_ms = 0.5;
        s.lost_ms = 1.0;
        assert!(!s.decide(&UpdatePolicy::Auto, true).0);
        s.lost_ms = 1.6;
        assert!(s.decide(&UpdatePolicy::Auto, true).0);
        s.fresh = true;
        assert!(s.decide(&UpdatePolicy::Refit, true).0);
        assert!(!s.stays_stale(&UpdatePolicy::Stale(4)), "the first pose always goes in");
        s.fresh = false;
        assert!(!s.decide(&UpdatePolicy::Stale(4), true).0, "stale refits");
        let stale: Vec<bool> =
            (0..4).map(|k| PolicyState { stale_for: k, ..s.clone() }.stays_stale(&UpdatePolicy::Stale(4))).collect();
        assert_eq!(stale, [true, true, true, false], "three updates stale, the fourth refits");
        assert!(!s.stays_stale(&UpdatePolicy::Stale(1)) && !s.stays_stale(&UpdatePolicy::Refit));
        assert!(!s.decide(&UpdatePolicy::Partial(PartialBudget::Fraction(1.0)), true).0, "partial never rebuilds");
    }

    #[test]
    fn partial_budgets_become_triangles() {
        assert_eq!(PartialBudget::Fraction(0.25).triangles(1000, 4.0), 250);
        assert_eq!(PartialBudget::Ms(1.0).triangles(1000, 4.0), 250, "a quarter of a 4 ms rebuild");
        assert_eq!(PartialBudget::Ms(10.0).triangles(1000, 4.0), 1000, "never more than the BLAS");
        assert_eq!(PartialBudget::Ms(1.0).triangles(1000, 0.0), 100, "no rebuild measured: the default fraction");
        assert_eq!(PartialBudget::Fraction(0.0).triangles(1000, 4.0), 0);
    }
}
