//! Frame-time history for the stats plots: a fixed-size ring of samples.

use std::collections::VecDeque;

/// Frames kept for the plots.
pub const HISTORY_LEN: usize = 300;

/// Stage names of [`FrameTimes::stages`], bottom to top in the plot.
pub const STAGES: [&str; 6] = ["animate", "deform", "BLAS", "TLAS", "trace", "UI+present"];

/// Milliseconds spent in each stage of one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameTimes {
    pub animate: f32,
    pub deform: f32,
    pub blas: f32,
    pub tlas: f32,
    pub trace: f32,
    pub ui_present: f32,
}

impl FrameTimes {
    /// The stages in [`STAGES`] order.
    #[must_use]
    pub fn stages(&self) -> [f32; 6] {
        [self.animate, self.deform, self.blas, self.tlas, self.trace, self.ui_present]
    }

    /// Sum of all stages.
    #[must_use]
    pub fn total(&self) -> f32 {
        self.stages().iter().sum()
    }
}

/// One frame's record.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    pub times: FrameTimes,
    /// Rays traced this frame (primary and secondary).
    pub rays: u64,
    /// Largest SAH ratio (now / after last rebuild) over deformed BLASes; 1 when none.
    pub sah_ratio: f32,
}

/// The last [`HISTORY_LEN`] samples, oldest first.
#[derive(Clone, Debug, Default)]
pub struct History {
    samples: VecDeque<Sample>,
}

impl History {
    /// Appends a sample, dropping the oldest beyond [`HISTORY_LEN`].
    pub fn push(&mut self, s: Sample) {
        if self.samples.len() == HISTORY_LEN {
            self.samples.pop_front();
        }
        self.samples.push_back(s);
    }

    /// Samples, oldest first.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = &Sample> + DoubleEndedIterator {
        self.samples.iter()
    }

    /// The newest sample, if any.
    #[must_use]
    pub fn last(&self) -> Option<&Sample> {
        self.samples.back()
    }

    /// Frames per second (over whole frames) and million rays per second
    /// of tracing (rays over trace time) for the last `window` frames;
    /// 0 where there are no samples or no time.
    #[must_use]
    pub fn rates(&self, window: usize) -> (f32, f32) {
        let recent = self.samples.iter().rev().take(window.max(1));
        let (n, total, trace, rays) = recent.fold((0usize, 0f32, 0f32, 0u64), |(n, total, trace, r), s| {
            (n + 1, total + s.times.total(), trace + s.times.trace, r + s.rays)
        });
        let fps = if total > 0.0 { n as f32 * 1000.0 / total } else { 0.0 };
        let mrays = if trace > 0.0 { rays as f32 / (trace / 1000.0) / 1e6 } else { 0.0 };
        (fps, mrays)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_keeps_last_and_rates() {
        let mut h = History::default();
        for i in 0..(HISTORY_LEN + 5) {
            let times = FrameTimes { trace: 10.0, ..FrameTimes::default() };
            h.push(Sample { times, rays: 1_000_000, sah_ratio: i as f32 });
        }
        assert_eq!(h.iter().len(), HISTORY_LEN);
        assert_eq!(h.iter().next().map(|s| s.sah_ratio), Some(5.0));
        let (fps, mrays) = h.rates(10);
        assert!((fps - 100.0).abs() < 1e-3);
        assert!((mrays - 100.0).abs() < 1e-2);
    }
}
