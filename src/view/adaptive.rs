//! Adaptive resolution: lowers the traced resolution when frames are slow
//! so the UI stays responsive, and raises it again when there is time.

/// Milliseconds of tracing aimed for per frame.
pub const TRACE_BUDGET_MS: f32 = 40.0;
/// Smallest factor applied on top of the user's scale.
const MIN_FACTOR: f32 = 0.1;
/// Relative change below which the factor is left alone (hysteresis, so
/// path tracing is not restarted by tiny adjustments).
const DEADBAND: f32 = 0.15;

/// The automatic factor (0.1–1) applied on top of the resolution scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    factor: f32,
}

impl Default for Adaptive {
    /// Starts at half resolution, so a heavy scene's first frames do not
    /// stall the window before the first measurement.
    fn default() -> Self {
        Adaptive { factor: 0.5 }
    }
}

impl Adaptive {
    /// The current factor.
    #[must_use]
    pub fn factor(&self) -> f32 {
        self.factor
    }

    /// Back to full resolution (adaptive switched off).
    pub fn reset(&mut self) {
        self.factor = 1.0;
    }

    /// Adjusts the factor after a frame that traced in `trace_ms`, assuming
    /// time grows with the pixel count (factor squared). Non-finite or
    /// non-positive times are ignored.
    pub fn observe(&mut self, trace_ms: f32) {
        if !(trace_ms.is_finite() && trace_ms > 0.0) {
            return;
        }
        let wanted = (self.factor * (TRACE_BUDGET_MS / trace_ms).sqrt()).clamp(MIN_FACTOR, 1.0);
        if (wanted - self.factor).abs() > DEADBAND * self.factor {
            // Step down at once, up halfway, to avoid oscillating.
            self.factor = if wanted < self.factor { wanted } else { 0.5 * (self.factor + wanted) };
        }
    }
}

/// Traced image size for a render area of `area` physical pixels at
/// resolution `scale` (0–1; clamped to [0.05, 1]); at least 8 x 8.
#[must_use]
pub fn trace_size(area: [f32; 2], scale: f32) -> (u32, u32) {
    let s = if scale.is_finite() { scale.clamp(0.05, 1.0) } else { 1.0 };
    let dim = |v: f32| (v.max(0.0) * s).round().max(8.0) as u32;
    (dim(area[0]), dim(area[1]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slow_frames_lower_the_factor_and_fast_raise_it() {
        let mut a = Adaptive::default();
        a.reset();
        a.observe(TRACE_BUDGET_MS * 4.0);
        assert!((a.factor() - 0.5).abs() < 1e-4);
        a.observe(TRACE_BUDGET_MS * 0.25 * 0.25);
        assert!(a.factor() > 0.5);
        a.observe(f32::NAN);
        assert!(a.factor() <= 1.0);
    }

    #[test]
    fn sizes_are_clamped() {
        assert_eq!(trace_size([1000.0, 500.0], 0.5), (500, 250));
        assert_eq!(trace_size([0.0, 0.0], 0.5), (8, 8));
        assert_eq!(trace_size([100.0, 100.0], f32::NAN), (100, 100));
    }
}
