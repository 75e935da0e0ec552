//! Frame history for the stats plots: the last traced frames' records (a fixed-size ring)
//! and the display frames' times.

use kinema_trace::{FrameRecord, UpdateStats};
use std::collections::VecDeque;

/// Frames kept for the plots.
pub const HISTORY_LEN: usize = 300;

/// One traced frame as the plots need it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sample {
    /// The frame's record; `present_ms` is the UI frame that showed it, and the per-BLAS
    /// rows are dropped (the panel's table shows the last update's).
    pub record: FrameRecord,
    /// [`FrameRecord::worst_sah_ratio`] of the frame, kept from before the rows were dropped.
    pub sah_ratio: f32,
}

/// The last [`HISTORY_LEN`] traced frames, oldest first, and as many display frames.
#[derive(Clone, Debug, Default)]
pub struct History {
    samples: VecDeque<Sample>,
    /// Milliseconds of each display frame (UI pass, upload, present), oldest first.
    ui_ms: VecDeque<f64>,
}

impl History {
    /// Appends a traced frame shown by a display frame of `present_ms`, dropping the oldest
    /// beyond [`HISTORY_LEN`]. A frame that did not re-pose the world (a still image being
    /// refined) has no update times.
    pub fn push(&mut self, record: &FrameRecord, present_ms: f64) {
        if self.samples.len() == HISTORY_LEN {
            self.samples.pop_front();
        }
        let u = &record.update;
        let update = UpdateStats {
            blas: Vec::new(),
            blas_ms: u.blas_ms,
            tlas_ms: u.tlas_ms,
            refits: u.refits,
            rebuilds: u.rebuilds,
            tlas_rebuilt: u.tlas_rebuilt,
            tlas_sah_ratio: u.tlas_sah_ratio,
        };
        let sah_ratio = record.worst_sah_ratio();
        let record = FrameRecord { update, present_ms, ..record.clone() };
        self.samples.push_back(Sample { record, sah_ratio });
    }

    /// Records one display frame of `ms`.
    pub fn push_ui(&mut self, ms: f64) {
        if self.ui_ms.len() == HISTORY_LEN {
            self.ui_ms.pop_front();
        }
        self.ui_ms.push_back(ms);
    }

    /// Traced frames, oldest first.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = &Sample> + DoubleEndedIterator {
        self.samples.iter()
    }

    /// The newest traced frame, if any.
    #[must_use]
    pub fn last(&self) -> Option<&Sample> {
        self.samples.back()
    }

    /// Over the last `window` frames: traced frames per second (over their stage totals),
    /// display frames per second, and million rays per second of trace time; 0 where there
    /// are no frames or no time.
    #[must_use]
    pub fn rates(&self, window: usize) -> Rates {
        let recent = self.samples.iter().rev().take(window.max(1));
        let (n, total, trace, rays) = recent.fold((0usize, 0f64, 0f64, 0u64), |(n, total, trace, r), s| {
            (n + 1, total + s.record.total_ms(), trace + s.record.trace_ms(), r + s.record.rays())
        });
        let ui: Vec<f64> = self.ui_ms.iter().rev().take(window.max(1)).copied().collect();
        let ui_total: f64 = ui.iter().sum();
        let per_s = |count: usize, ms: f64| if ms > 0.0 { count as f64 * 1000.0 / ms } else { 0.0 };
        Rates {
            traced_fps: per_s(n, total),
            display_fps: per_s(ui.len(), ui_total),
            mrays_per_s: if trace > 0.0 { rays as f64 / (trace * 1e3) } else { 0.0 },
        }
    }
}

/// Frame and ray rates over a window of the history.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rates {
    /// Traced frames per second.
    pub traced_fps: f64,
    /// Display frames per second.
    pub display_fps: f64,
    /// Million rays per second of trace time.
    pub mrays_per_s: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinema_trace::RenderStats;

    #[test]
    fn ring_keeps_last_and_rates() {
        let mut h = History::default();
        for i in 0..(HISTORY_LEN + 5) {
            let render = RenderStats { ms: 10.0, primary_rays: 1_000_000, ..Default::default() };
            let r = FrameRecord { t: i as f32, render, ..Default::default() };
            h.push(&r, 0.0);
            h.push_ui(5.0);
        }
        assert_eq!(h.iter().len(), HISTORY_LEN);
        assert_eq!(h.iter().next().map(|s| s.record.t), Some(5.0));
        let r = h.rates(10);
        assert!((r.traced_fps - 100.0).abs() < 1e-9);
        assert!((r.display_fps - 200.0).abs() < 1e-9);
        assert!((r.mrays_per_s - 100.0).abs() < 1e-9);
    }
}
