//! Timing and the median of timed runs.

use std::time::Instant;

/// Milliseconds `f` took (wall clock), and its result (passed through [`std::hint::black_box`]
/// so the work is not optimised away).
pub fn time_ms<R>(f: impl FnOnce() -> R) -> (f64, R) {
    let start = Instant::now();
    let r = std::hint::black_box(f());
    (start.elapsed().as_secs_f64() * 1e3, r)
}

/// The median of `samples`, sorting them in place (so `samples[0]` is the minimum afterwards):
/// the middle sample for an odd count, the upper of the two middle ones for an even count
/// (a sample that was measured, never an average), NaN when there are none. NaNs sort last
/// ([`f64::total_cmp`]).
#[must_use]
pub fn median(samples: &mut [f64]) -> f64 {
    samples.sort_by(f64::total_cmp);
    samples.get(samples.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The [`median`] of `runs` samples of `sample` (at least one).
pub fn median_of(runs: usize, mut sample: impl FnMut() -> f64) -> f64 {
    let mut v: Vec<f64> = (0..runs.max(1)).map(|_| sample()).collect();
    median(&mut v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn odd_count_is_the_middle_sample() {
        let mut v = [5.0, 1.0, 4.0, 2.0, 3.0];
        assert_eq!(median(&mut v), 3.0);
        assert_eq!(v, [1.0, 2.0, 3.0, 4.0, 5.0]);
    }

    #[test]
    fn even_count_is_the_upper_middle_sample() {
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 3.0);
        assert_eq!(median(&mut [7.0]), 7.0);
    }

    #[test]
    fn no_samples_is_nan_and_nan_sorts_last() {
        assert!(median(&mut []).is_nan());
        assert_eq!(median(&mut [f64::NAN, 1.0, 2.0]), 2.0);
    }

    #[test]
    fn median_of_takes_at_least_one_sample() {
        let mut calls = 0;
        assert_eq!(
            median_of(0, || {
                calls += 1;
                9.0
            }),
            9.0
        );
        assert_eq!(calls, 1);
        let mut k = 0.0;
        let m = median_of(5, || {
            k += 1.0;
            k
        });
        assert_eq!(m, 3.0);
    }
}
