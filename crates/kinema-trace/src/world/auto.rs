//! `auto`'s choice among the exact strategies, per BLAS, from measured costs.
//!
//! Between rebuilds a deforming BLAS is carried from frame to frame by one of three exact
//! updates: a plain refit, a refit with rotations (`rotate`) or a refit with the worst
//! subtrees rebuilt (`partial`). When the clip was prepared ([`crate::prepare_policy`]), a
//! fourth is a clip-aware tree (T-SAH) kept aside and refitted, never rebuilt. `auto`
//! measures each update it runs, on that BLAS: its time `u` (ms) and how fast it lets the
//! tree's SAH grow, `g` (the mean per-update change of `ln SAH`). With `R` the measured cost of
//! a rebuild and `V` the trace time spent in that BLAS per frame (ms), a strategy rebuilt
//! every `L` frames (one rebuild, nothing lost that frame, then `L - 1` updates) costs per
//! frame
//!
//! `A(L) = (R + sum over t = 1..L-1 of (u + V (1 - e^(-g t)))) / L`
//!
//! (a tree `e^(g t)` times its fresh cost wastes that fraction of its trace time), and its
//! rate is the least `A(L)`. The T-SAH tree is made for the whole clip, so it is not rebuilt on
//! a schedule: its rate is `u + V (1 - 1/q)`, with `q` its SAH over a fresh build's, measured
//! over the sampled poses when it was made. `auto` runs the strategy of lowest rate; one it
//! has not measured twice, or not for [`AUTO_REPROBE`] updates, is run once to measure it,
//! unless even its least possible cost could not beat the best rate known. A prepared BLAS
//! starts on the clip tree (no first build). When to rebuild stays the lost-time rule of
//! [`crate::World::update`], on every tree.

use super::PARTIAL_FRACTION;
use kinema_bvh::Blas;
use std::fmt;

/// The ways `auto` carries a tree from one frame to the next.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum AutoKeep {
    /// A plain refit.
    #[default]
    Refit,
    /// A refit with tree rotations.
    Rotate,
    /// A refit with the worst subtrees rebuilt (`partial`, default budget).
    Partial,
    /// The clip-aware (T-SAH) tree, refitted.
    ClipTree,
}

impl AutoKeep {
    /// Every strategy, in the order of [`AutoRates`].
    pub const ALL: [AutoKeep; 4] = [AutoKeep::Refit, AutoKeep::Rotate, AutoKeep::Partial, AutoKeep::ClipTree];

    /// The policy name the strategy is known by on the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            AutoKeep::Refit => "refit",
            AutoKeep::Rotate => "rotate",
            AutoKeep::Partial => "partial",
            AutoKeep::ClipTree => "tsah",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// Each strategy's cost rate, ms per frame, in [`AutoKeep::ALL`] order (NaN: not measured
/// yet, or no clip tree).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AutoRates(pub [f32; 4]);

impl fmt::Display for AutoRates {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, (k, r)) in AutoKeep::ALL.iter().zip(self.0).enumerate() {
            let sep = if i == 0 { "" } else { ", " };
            if r.is_finite() {
                write!(f, "{sep}{} {r:.3}", k.name())?;
            } else if *k != AutoKeep::ClipTree {
                write!(f, "{sep}{} ?", k.name())?;
            }
        }
        Ok(())
    }
}

/// Updates after which a strategy's measurement is taken again.
pub const AUTO_REPROBE: u32 = 64;

/// Weight of a new measurement in the running means.
const ALPHA: f64 = 0.3;

/// Runs a strategy must have before its rate is trusted.
const MIN_SAMPLES: u32 = 2;

/// A strategy leaves the one in use only when its rate is lower by this factor.
const HYSTERESIS: f64 = 0.95;

/// The least a rotating refit costs, in plain refits.
const ROTATE_FLOOR: f64 = 1.5;

/// Longest rebuild interval the rate considers, updates.
const MAX_INTERVAL: u32 = 4096;

/// The first pose goes in by the clip tree (no build) only when its SAH is within this
/// factor of a fresh build's at every sampled pose: the clip's start (where play starts) is
/// one of them, and a clip that starts far from where it spends its time (an explosion: 43x
/// at the compact first pose, 1.4x mid-flight) would trace its first frames through a poor
/// tree.
pub(crate) const CLIP_FIRST_WORST: f64 = 1.5;

/// What `auto` has measured of one strategy on one BLAS.
#[derive(Clone, Copy, Debug, Default)]
struct Trial {
    /// Running mean of the update time, ms.
    ms: f64,
    /// Running mean of the per-update change of `ln SAH`.
    growth: f64,
    /// Times measured.
    samples: u32,
    /// The update it was last measured at.
    at: u32,
}

/// The clip-aware tree `auto` may switch to.
#[derive(Clone, Debug)]
pub(crate) struct ClipTree {
    /// The tree as built over the sampled poses; `None` while it is the BLAS's own tree (moved
    /// in, no copy), until `auto` leaves it ([`AutoState::stash_clip_tree`]).
    pub blas: Option<Box<Blas>>,
    /// Its mean SAH over a fresh build's at the sampled poses.
    pub quality: f64,
    /// Its largest SAH over a fresh build's at one sampled pose.
    pub worst: f64,
    /// The mean time of those fresh builds, ms: the rebuild cost until one is measured.
    pub build_ms: f64,
}

/// `auto`'s state for one BLAS (kept across rebuilds).
#[derive(Clone, Debug, Default)]
pub(crate) struct AutoState {
    trials: [Trial; 4],
    /// Updates run under `auto`.
    updates: u32,
    /// The strategy in use.
    pub current: AutoKeep,
    /// Trace time spent in this BLAS per frame, ms (running mean).
    pub trace_ms: f64,
    /// The clip-aware tree, when the clip was prepared.
    pub clip: Option<ClipTree>,
}

/// What `auto` runs this update, and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct AutoPlan {
    pub keep: AutoKeep,
    pub probe: bool,
    pub rates: AutoRates,
}

/// The least per-frame cost of a strategy of update time `u`, SAH growth `g` per update and
/// rebuild cost `r`, with `v` ms of trace per frame in the BLAS (all ms), over rebuild
/// intervals of 1 to [`MAX_INTERVAL`] updates: a cycle of `L` frames is one rebuild (a fresh
/// tree, nothing lost) and `L - 1` updates, the `t`-th losing `v (1 - e^(-g t))`. `L = 1` is
/// a rebuild every frame, `r`.
#[must_use]
pub(crate) fn cost_rate(u: f64, g: f64, r: f64, v: f64) -> f64 {
    let (r, v, g) = (r.max(0.0), v.max(0.0), g.max(0.0));
    let q = (-g).exp();
    let at = |l: f64| {
        let k = (l.round().clamp(1.0, f64::from(MAX_INTERVAL))) - 1.0;
        // sum of e^(-g t) for t = 1..L-1 (k terms)
        let s = if q < 1.0 { q * (1.0 - q.powf(k)) / (1.0 - q) } else { k };
        (r + k * u + v * (k - s)) / (k + 1.0)
    };
    // The short intervals, the longest, and around the optimum of the small-growth form
    // u + (r - u) / L + v g (L - 1) / 2, L* = sqrt(2 (r - u) / (v g)); every case is checked
    // against all intervals in the tests.
    let star = if v * g > 0.0 { (2.0 * (r - u).max(0.0) / (v * g)).sqrt() } else { f64::from(MAX_INTERVAL) };
    let near = [0.5, 0.7, 0.85, 1.0, 1.2, 1.4, 2.0].map(|f| at(star * f));
    [1.0, 2.0, 3.0, 4.0, f64::from(MAX_INTERVAL)].map(at).into_iter().chain(near).fold(f64::INFINITY, f64::min)
}

impl ClipTree {
    /// True when the first pose may go in by this tree ([`CLIP_FIRST_WORST`]).
    pub fn fits_the_first_pose(&self) -> bool {
        self.worst <= CLIP_FIRST_WORST
    }
}

impl AutoState {
    /// The rates of every strategy, given the last rebuild's cost `rebuild_ms`.
    fn rates(&self, rebuild_ms: f64) -> AutoRates {
        let mut out = [f32::NAN; 4];
        for k in AutoKeep::ALL {
            let t = &self.trials[k.index()];
            out[k.index()] = match k {
                AutoKeep::ClipTree => match &self.clip {
                    Some(c) => {
                        // Before its first run, the clip tree refits as fast as a plain refit.
                        let u = if t.samples > 0 { Some(t.ms) } else { self.refit_ms() };
                        let loss = (1.0 - 1.0 / c.quality.max(1.0)) * self.trace_ms;
                        u.map(|u| (u + loss) as f32)
                    }
                    None => None,
                },
                _ => (t.samples >= MIN_SAMPLES).then(|| cost_rate(t.ms, t.growth, rebuild_ms, self.trace_ms) as f32),
            }
            .unwrap_or(f32::NAN);
        }
        AutoRates(out)
    }

    /// The strategy for this update: one not yet measured (or not for [`AUTO_REPROBE`]
    /// updates) is measured, unless even its least possible cost (see [`AutoState::floor`])
    /// is no lower than the best rate known; else the lowest rate, leaving the current one
    /// only for a clearly lower. The clip tree needs no measuring to be rated.
    pub fn plan(&self, rebuild_ms: f64) -> AutoPlan {
        let rates = self.rates(rebuild_ms);
        let best = rates.0.iter().copied().filter(|r| r.is_finite()).fold(f32::INFINITY, f32::min);
        let probe_of = |k: AutoKeep| {
            let t = &self.trials[k.index()];
            let due = t.samples < MIN_SAMPLES || self.updates.saturating_sub(t.at) >= AUTO_REPROBE;
            due && self.floor(k, rebuild_ms).is_some_and(|f| f < f64::from(best))
        };
        // On the clip tree a plain refit is the clip tree's own update: neither an alternative
        // nor something to measure (that takes a rebuild, which the lost-time rule decides).
        let on_clip = self.current == AutoKeep::ClipTree;
        let due = AutoKeep::ALL[..3].iter().copied().filter(|&k| !(on_clip && k == AutoKeep::Refit) && probe_of(k));
        if let Some(k) = due.min_by_key(|&k| (self.trials[k.index()].samples, self.trials[k.index()].at)) {
            return AutoPlan { keep: k, probe: true, rates };
        }
        let rate = |k: AutoKeep| f64::from(rates.0[k.index()]);
        let mut keep = self.current;
        for k in AutoKeep::ALL.into_iter().filter(|&k| !(on_clip && k == AutoKeep::Refit)) {
            let (now, new) = (rate(keep), rate(k));
            if new.is_finite() && (!now.is_finite() || new < now * HYSTERESIS) {
                keep = k;
            }
        }
        AutoPlan { keep, probe: false, rates }
    }

    /// On the clip tree, with `plan` keeping it: whether to leave it for a rebuild, because
    /// refits with rebuilds are measured cheaper, by enough to pay for that rebuild
    /// (`rebuild_ms`) within [`AUTO_REPROBE`] updates (a refit there is the clip tree's own
    /// update, so the plan does not weigh it); `None` until the refits are measured, when the
    /// lost-time rule decides (and a rebuild lets them be measured).
    pub fn leaves_clip_tree(&self, plan: &AutoPlan, rebuild_ms: f64) -> Option<bool> {
        if self.current != AutoKeep::ClipTree || plan.keep != AutoKeep::ClipTree {
            return None;
        }
        let [refit, .., clip] = plan.rates.0.map(f64::from);
        let pays = (clip - refit) * f64::from(AUTO_REPROBE) > rebuild_ms;
        refit.is_finite().then_some(refit < clip * HYSTERESIS && pays)
    }

    /// The least per-frame cost `keep` could have on this BLAS, before it is measured: 0 for
    /// the refit; for the others what they cost at the least, from the refit's measured time
    /// (rotate: 1.5 times it, for its collapse, measured at 1.8x-3x on every bench scene;
    /// partial: that plus half of rebuilding its budget's share of the BLAS).
    /// `None` (not worth measuring yet) until the refit has been measured once, and for the
    /// clip tree.
    fn floor(&self, keep: AutoKeep, rebuild_ms: f64) -> Option<f64> {
        let refit = self.refit_ms();
        match keep {
            AutoKeep::Refit => Some(0.0),
            AutoKeep::Rotate => refit.map(|u| ROTATE_FLOOR * u),
            AutoKeep::Partial => refit.map(|u| u + 0.5 * f64::from(PARTIAL_FRACTION) * rebuild_ms.max(0.0)),
            AutoKeep::ClipTree => None,
        }
    }

    /// The measured time of a plain refit of this BLAS, of whichever tree (`None` before one).
    fn refit_ms(&self) -> Option<f64> {
        [AutoKeep::Refit, AutoKeep::ClipTree]
            .iter()
            .map(|k| &self.trials[k.index()])
            .find(|t| t.samples > 0)
            .map(|t| t.ms)
    }

    /// True when, by the growth measured for the strategy in use, the next update's tree will
    /// already lose more trace time than `cost_ms` (what starting a background rebuild then
    /// costs the frames): the next rebuild should start at once.
    pub fn degrades_past(&self, cost_ms: f64) -> bool {
        let g = self.trials[self.current.index()].growth.max(0.0);
        self.trace_ms * (1.0 - (-g).exp()) > cost_ms
    }

    /// Before the tree in place changes other than by a refit (a rebuild, a background
    /// rebuild's swap, rotations, partial rebuilds): when it is the clip tree, a copy of it is
    /// kept for a later swap back. Refits change no topology, so the copy taken now is the
    /// clip tree (its boxes are recomputed at the swap).
    pub fn stash_clip_tree(&mut self, in_place: &Blas) {
        if let Some(stash) = self.empty_stash() {
            *stash = Some(Box::new(in_place.clone()));
        }
    }

    /// [`AutoState::stash_clip_tree`] of a tree that is being replaced: moved into the stash
    /// when it wants one (no copy), else given back.
    pub fn stash_replaced(&mut self, old: Blas) -> Option<Blas> {
        match self.empty_stash() {
            Some(stash) => {
                *stash = Some(Box::new(old));
                None
            }
            None => Some(old),
        }
    }

    /// The clip tree's empty stash while the clip tree is the tree in place, else `None`.
    fn empty_stash(&mut self) -> Option<&mut Option<Box<Blas>>> {
        if self.current != AutoKeep::ClipTree {
            return None;
        }
        self.clip.as_mut().map(|c| &mut c.blas).filter(|b| b.is_none())
    }

    /// Records one run of `keep`: its time and the SAH before and after.
    pub fn record(&mut self, keep: AutoKeep, ms: f64, sah_before: f32, sah_after: f32) {
        let growth = if sah_before > 0.0 && sah_after > 0.0 && sah_before.is_finite() && sah_after.is_finite() {
            f64::from(sah_after / sah_before).ln()
        } else {
            0.0
        };
        let t = &mut self.trials[keep.index()];
        let a = if t.samples == 0 { 1.0 } else { ALPHA };
        t.ms += a * (ms - t.ms);
        t.growth += a * (growth - t.growth);
        t.samples += 1;
        t.at = self.updates;
        self.updates += 1;
        self.current = keep;
    }

    /// Records a rebuild (the update counts; no strategy is measured by it).
    pub fn rebuilt(&mut self) {
        self.updates += 1;
        if self.current == AutoKeep::ClipTree {
            self.current = AutoKeep::Refit;
        }
    }

    /// Folds this frame's trace time spent in the BLAS (ms) into the running mean.
    pub fn traced(&mut self, ms: f64) {
        if ms.is_finite() && ms >= 0.0 {
            self.trace_ms += ALPHA * (ms - self.trace_ms);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rate_weighs_rebuilds_against_the_trace_lost() {
        // No growth: the rebuild is spread over the longest interval.
        let n = f64::from(MAX_INTERVAL);
        assert!((cost_rate(1.0, 0.0, 100.0, 50.0) - (100.0 + (n - 1.0)) / n).abs() < 1e-9);
        // Fast growth and a heavy trace: rebuilding every frame is the best interval.
        assert_eq!(cost_rate(1.0, 5.0, 2.0, 1000.0), 2.0);
        // Against every interval summed term by term: the sampled intervals come within 1 %.
        // A spread of cases (a fixed pseudo-random sweep: u, g, r and v over decades) ...
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = |lo: f64, hi: f64| {
            x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            lo * (hi / lo).powf((x >> 11) as f64 / (1u64 << 53) as f64)
        };
        let sweep: Vec<(f64, f64, f64, f64)> =
            (0..60).map(|_| (next(0.01, 10.0), next(1e-5, 3.0), next(0.1, 500.0), next(0.01, 100.0))).collect();
        // ... and some by hand.
        let cases = [
            (1.0, 1.0, 30.0, 20.0),
            (0.3, 0.002, 40.0, 10.0),
            (0.5, 0.05, 3.0, 8.0),
            (0.2, 2.5, 50.0, 5.0),
            (0.1, 1e-5, 300.0, 4.0),
            (2.0, 0.02, 1.0, 30.0),
            (0.05, 0.3, 0.4, 1.0),
            (7.0, 0.0005, 290.0, 3.2),
        ];
        for (u, g, r, v) in cases.into_iter().chain(sweep) {
            // Every interval L, its lost time summed term by term (a running sum over t).
            let (mut lost, mut brute) = (0.0, r);
            for l in 2..=MAX_INTERVAL {
                lost += v * (1.0 - (-g * f64::from(l - 1)).exp());
                brute = f64::min(brute, (r + f64::from(l - 1) * u + lost) / f64::from(l));
            }
            let a = cost_rate(u, g, r, v);
            assert!(a >= brute - 1e-9 && a <= brute * 1.01, "{a} against {brute}");
        }
        // The rate never exceeds rebuilding every frame, nor is it below the cheaper update.
        for (u, g, r, v) in [(0.5, 0.01, 10.0, 20.0), (2.0, 0.1, 5.0, 3.0), (0.1, 0.001, 50.0, 100.0)] {
            let a = cost_rate(u, g, r, v);
            assert!(a >= u.min(r) && a <= r, "{a}");
        }
        // Faster growth costs more.
        assert!(cost_rate(1.0, 0.05, 10.0, 20.0) > cost_rate(1.0, 0.01, 10.0, 20.0));
    }

    fn measured(state: &mut AutoState, keep: AutoKeep, ms: f64, growth: f32, times: u32) {
        for _ in 0..times {
            state.record(keep, ms, 1.0, growth.exp());
        }
    }

    #[test]
    fn every_strategy_is_measured_before_the_cheapest_is_chosen() {
        let mut s = AutoState { trace_ms: 20.0, ..Default::default() };
        let mut seen = Vec::new();
        while let AutoPlan { keep, probe: true, .. } = s.plan(10.0) {
            seen.push(keep);
            let (ms, g) = match keep {
                AutoKeep::Refit => (0.5, 0.05),
                AutoKeep::Rotate => (0.7, 0.001),
                _ => (3.0, 0.0),
            };
            measured(&mut s, keep, ms, g, 1);
        }
        assert_eq!(seen.len(), 6, "{seen:?}");
        for k in &AutoKeep::ALL[..3] {
            assert_eq!(seen.iter().filter(|s| *s == k).count(), 2, "{seen:?}");
        }
        // Rotate keeps the tree near fresh for 0.2 ms more than a refit: cheapest here.
        let plan = s.plan(10.0);
        assert_eq!((plan.keep, plan.probe), (AutoKeep::Rotate, false), "{}", plan.rates);
        assert!(plan.rates.to_string().starts_with("refit "), "{}", plan.rates);
        // With no trace in the BLAS, degradation is free: the plain refit wins.
        s.trace_ms = 0.0;
        assert_eq!(s.plan(10.0).keep, AutoKeep::Refit);
        // After AUTO_REPROBE updates of the refit, the others are measured again, when they
        // could win ...
        measured(&mut s, AutoKeep::Refit, 0.5, 0.05, AUTO_REPROBE);
        assert!(!s.plan(10.0).probe, "degradation is free: nothing beats the refit");
        s.trace_ms = 20.0;
        let plan = s.plan(10.0);
        assert_eq!((plan.keep, plan.probe), (AutoKeep::Rotate, true), "{plan:?}");
        // ... and partial, whose floor (0.5 + 0.05 * 10 ms) is below the refit's rate, too.
        measured(&mut s, AutoKeep::Rotate, 0.7, 0.001, 1);
        assert_eq!(s.plan(10.0).keep, AutoKeep::Partial);
    }

    #[test]
    fn the_clip_tree_wins_when_its_quality_beats_what_refits_lose() {
        let blas = Box::new(
            Blas::build(&[glam::Vec3::ZERO, glam::Vec3::X, glam::Vec3::Y], &[[0, 1, 2]], &Default::default())
                .expect("one triangle builds"),
        );
        let mut s = AutoState {
            trace_ms: 50.0,
            clip: Some(ClipTree { blas: Some(blas), quality: 1.02, worst: 1.05, build_ms: 1.0 }),
            ..Default::default()
        };
        for k in &AutoKeep::ALL[..3] {
            measured(&mut s, *k, 1.0, 0.05, 2);
        }
        let plan = s.plan(40.0);
        assert_eq!(plan.keep, AutoKeep::ClipTree, "{}", plan.rates);
        assert!(plan.rates.to_string().contains("tsah "), "{}", plan.rates);
        // A clip tree that costs no more than a refit's time: rotate and partial, which cost
        // at least that, are not worth measuring.
        let mut fresh = AutoState { trace_ms: 50.0, clip: s.clip.clone(), ..Default::default() };
        if let Some(c) = fresh.clip.as_mut() {
            c.quality = 1.0;
        }
        assert_eq!(fresh.plan(40.0).keep, AutoKeep::Refit, "the refit is measured first");
        measured(&mut fresh, AutoKeep::Refit, 1.0, 0.05, 2);
        let plan = fresh.plan(40.0);
        assert_eq!((plan.keep, plan.probe), (AutoKeep::ClipTree, false), "{}", plan.rates);
        assert_eq!(plan.rates.to_string(), "refit 13.214, rotate ?, partial ?, tsah 1.000");
        // On the clip tree, refits are weighed only to leave it for a rebuild: unmeasured, the
        // lost-time rule decides (None); measured dearer, it stays; measured cheaper, it goes.
        fresh.current = AutoKeep::ClipTree;
        let on =
            |refit: f32| AutoPlan { keep: AutoKeep::ClipTree, probe: false, rates: AutoRates([refit, 9.0, 9.0, 1.0]) };
        assert_eq!(fresh.leaves_clip_tree(&on(f32::NAN), 1.0), None);
        assert_eq!(fresh.leaves_clip_tree(&on(0.99), 0.0), Some(false), "not clearly cheaper");
        assert_eq!(fresh.leaves_clip_tree(&on(0.5), 1.0), Some(true));
        // 0.5 ms per frame over 64 updates does not pay for a 40 ms rebuild.
        assert_eq!(fresh.leaves_clip_tree(&on(0.5), 40.0), Some(false));
        let rotating = AutoPlan { keep: AutoKeep::Rotate, ..on(0.5) };
        assert_eq!(fresh.leaves_clip_tree(&rotating, 1.0), None, "rotating");
        // Growth 0.05 per update under 50 ms of trace loses 2.4 ms the next frame.
        let mut decaying = AutoState { trace_ms: 50.0, ..Default::default() };
        measured(&mut decaying, AutoKeep::Refit, 1.0, 0.05, 2);
        assert!(decaying.degrades_past(2.0) && !decaying.degrades_past(2.5));
        // A poor clip tree (3x a fresh build's SAH) loses to refits with rebuilds.
        if let Some(c) = s.clip.as_mut() {
            c.quality = 3.0;
        }
        assert_ne!(s.plan(40.0).keep, AutoKeep::ClipTree);
    }

    /// The world's side: `auto` starts on the clip tree (no first build), runs partial and
    /// then switches back to the clip tree when their rates are lowest (forced here by the
    /// measurements), and every tree on the way is valid and hits what a rebuilding world hits.
    #[test]
    fn a_world_under_auto_swaps_in_the_clip_tree_and_keeps_a_rebuilds_hits() {
        use crate::{prepare_policy, update_world, BlasAction, Reason, UpdatePolicy, World, WorldConfig};
        use kinema_anim::{Animator, ClipSelection};
        let scene = std::sync::Arc::new(kinema_scene::procedural::default_scene());
        let start = || {
            let a = Animator::new(std::sync::Arc::clone(&scene), ClipSelection::One(0)).expect("the default clip");
            let w = World::new(a.scene(), a.plan(), &WorldConfig::default()).expect("the default world");
            (a, w)
        };
        let ((mut a, mut w), (mut ra, mut rebuilt)) = (start(), start());
        let stats = prepare_policy(&mut w, &mut a, &UpdatePolicy::Auto).expect("auto prepares");
        assert_eq!((stats.blases, stats.poses), (1, crate::TSAH_POSES as usize), "the tentacle");
        let q = w.meta[0].auto.clip.as_ref().map(|c| c.quality).expect("a clip tree");
        assert!(q.is_finite() && q > 0.5, "{q}");
        let rays: Vec<crate::Ray> = (0..400)
            .map(|i| {
                let (x, y) = ((i % 20) as f32 * 0.2 - 2.0, (i / 20) as f32 * 0.15);
                crate::Ray::new(glam::Vec3::new(x, y, 6.0), glam::Vec3::NEG_Z)
            })
            .collect();
        let mut seen = Vec::new();
        for f in 0..20 {
            if f == 5 {
                // A partial update that repairs the tree for little, and a poor clip tree.
                let auto = &mut w.meta[0].auto;
                let updates = auto.updates;
                for t in &mut auto.trials[..3] {
                    *t = Trial { growth: 0.5, samples: 2, at: updates, ..*t };
                }
                auto.trials[AutoKeep::Partial.index()] = Trial { ms: 1e-6, growth: -0.1, samples: 2, at: updates };
                auto.trace_ms = 1e4;
                if let Some(c) = auto.clip.as_mut() {
                    c.quality = 3.0;
                }
            }
            if f == 10 {
                // Refits that degrade fast under a heavy trace, and a clip tree as good as fresh.
                let auto = &mut w.meta[0].auto;
                let updates = auto.updates;
                for t in &mut auto.trials[..3] {
                    // The refit keeps its measured time (which the clip tree's stands on).
                    *t = Trial { growth: 0.5, samples: 2, at: updates, ..*t };
                }
                auto.trials[AutoKeep::Partial.index()].ms = 1.0;
                auto.trace_ms = 1e4;
                if let Some(c) = auto.clip.as_mut() {
                    c.quality = 1.0;
                }
            }
            let t = f as f32 * 0.17;
            // A trace time too small to lose anything: no rebuild, in the frame or the
            // background, however fast this machine rebuilds (the rates come from the state
            // forced above).
            let trace = (f > 0).then_some(1e-6);
            let s = update_world(&mut a, &mut w, t, &UpdatePolicy::Auto, trace);
            update_world(&mut ra, &mut rebuilt, t, &UpdatePolicy::Rebuild, None);
            let b = &s.update.blas[0];
            if f == 0 {
                assert_eq!((b.action, b.reason), (BlasAction::Swap, Reason::ClipTreeFirst), "no first build");
            }
            // The clip tree is moved in (no copy) while in use, and copied out when left.
            let stored = w.meta[0].auto.clip.as_ref().is_some_and(|c| c.blas.is_some());
            assert_eq!(stored, (5..10).contains(&f), "frame {f}: a copy kept only while partial is used");
            if let Reason::Auto { keep, probe, .. } = b.reason {
                seen.push((f, keep, probe, b.action));
            }
            w.blases()[0].validate().expect("a valid tree");
            for r in &rays {
                let (x, y) = (w.intersect(r), rebuilt.intersect(r));
                assert_eq!(x.map(|h| (h.t.to_bits(), h.target)), y.map(|h| (h.t.to_bits(), h.target)), "frame {f}");
            }
        }
        assert_eq!(seen.first().map(|s| (s.0, s.1)), Some((1, AutoKeep::ClipTree)), "{seen:?}");
        let mut partial = seen.iter().filter(|s| (5..10).contains(&s.0));
        assert!(partial.clone().count() == 5 && partial.all(|s| s.1 == AutoKeep::Partial), "{seen:?}");
        let swap = seen.iter().position(|s| s.0 == 10).expect("frame 10 kept by auto");
        assert_eq!((seen[swap].1, seen[swap].3), (AutoKeep::ClipTree, BlasAction::Swap), "{seen:?}");
        // From then on it keeps the clip tree, by refits.
        assert!(seen[swap + 1..].iter().all(|s| (s.1, s.3) == (AutoKeep::ClipTree, BlasAction::Refit)), "{seen:?}");
        assert_eq!(seen.len(), 19, "every frame after the first kept by a strategy: {seen:?}");
    }

    /// A clip tree much worse than a fresh build at one sampled pose (an explosion's compact
    /// start) is not how the first pose goes in: that pose is built, the clip tree is kept for
    /// later, and the world hits what a rebuilding one hits.
    #[test]
    fn a_clip_tree_poor_at_some_pose_does_not_take_the_first_pose() {
        use crate::{prepare_policy, update_world, Reason, UpdatePolicy, World, WorldConfig};
        use kinema_anim::{Animator, ClipSelection};
        let scene = std::sync::Arc::new(kinema_scene::procedural::default_scene());
        let mut a = Animator::new(std::sync::Arc::clone(&scene), ClipSelection::One(0)).expect("the default clip");
        let mut w = World::new(a.scene(), a.plan(), &WorldConfig::default()).expect("the default world");
        prepare_policy(&mut w, &mut a, &UpdatePolicy::Auto).expect("auto prepares");
        let clip = w.meta[0].auto.clip.as_mut().expect("a clip tree");
        assert!(clip.fits_the_first_pose(), "the tentacle's clip tree fits every pose ({})", clip.worst);
        clip.worst = 43.0;
        assert!(!clip.fits_the_first_pose());
        let s = update_world(&mut a, &mut w, 0.0, &UpdatePolicy::Auto, None);
        assert_ne!(s.update.blas[0].reason, Reason::ClipTreeFirst, "{:?}", s.update.blas[0]);
        assert!(w.meta[0].auto.clip.as_ref().is_some_and(|c| c.blas.is_some()), "the clip tree is kept");
        w.blases()[0].validate().expect("a valid tree");
        let fresh = w.blases()[0].fresh_rebuild().expect("a rebuild");
        assert!(w.blases()[0].sah_cost() <= fresh.sah_cost() * 1.0001, "a build of the first pose");
    }
}
