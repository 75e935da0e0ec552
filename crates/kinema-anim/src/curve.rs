//! Typed keyframe curves: one generic [`Curve`] for every animated property.
//!
//! A curve holds key times (seconds) and, per key, `width` values of one
//! [`Animatable`] type: `Vec3` for translation and scale, `Quat` for
//! rotation, `f32` (width = number of morph targets) for weights.
//! CUBICSPLINE curves store `[in-tangents, values, out-tangents]` per key,
//! each `width` long, exactly as glTF lays out a sampler's output.

use glam::{Quat, Vec3};
use kinema_scene::Interpolation;

/// Why a curve was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CurveError {
    /// No key times.
    #[error("curve has no keys")]
    NoKeys,
    /// Zero values per key.
    #[error("curve has width 0")]
    ZeroWidth,
    /// A key time that is NaN or infinite.
    #[error("key time {index} is not finite")]
    NonFiniteTime {
        /// The key's index.
        index: usize,
    },
    /// A key time before the previous one (equal times are accepted here; import refuses them).
    #[error("key {index} at {time} s comes before the previous key")]
    Decreasing {
        /// The key's index.
        index: usize,
        /// Its time, seconds.
        time: f32,
    },
    /// Not as many values as the keys, width and interpolation need.
    #[error("{values} values for {keys} keys of width {width} ({interpolation}) need {expected}")]
    ValueCount {
        /// Key times.
        keys: usize,
        /// Values per key.
        width: usize,
        /// Values given.
        values: usize,
        /// Values needed: `keys * width`, times 3 for CUBICSPLINE.
        expected: usize,
        /// The interpolation's glTF name.
        interpolation: &'static str,
    },
    /// A value with a NaN or infinite component.
    #[error("value {index} is not finite")]
    NonFiniteValue {
        /// Index into the values.
        index: usize,
    },
}

/// A value type a curve can interpolate.
pub trait Animatable: Copy + Send + Sync + 'static {
    /// Interpolates from `a` (s = 0) to `b` (s = 1). Rotations use the
    /// shortest-path slerp and return a unit quaternion.
    #[must_use]
    fn interpolate(a: Self, b: Self, s: f32) -> Self;
    /// `a * wa + b * wb + c * wc + d * wd`, then (for rotations) normalised:
    /// the Hermite blend of glTF's CUBICSPLINE.
    #[must_use]
    fn combine(terms: [(Self, f32); 4]) -> Self;
    /// True when every component is finite.
    #[must_use]
    fn finite(self) -> bool;
    /// A key value as the curve stores it: rotations are normalised (a
    /// zero quaternion becomes the identity); other types are unchanged.
    /// Tangents of CUBICSPLINE curves are stored as given.
    #[inline]
    #[must_use]
    fn key(self) -> Self {
        self
    }
}

impl Animatable for f32 {
    #[inline]
    fn interpolate(a: f32, b: f32, s: f32) -> f32 {
        a + (b - a) * s
    }
    #[inline]
    fn combine(terms: [(f32, f32); 4]) -> f32 {
        terms.iter().map(|&(v, w)| v * w).sum()
    }
    #[inline]
    fn finite(self) -> bool {
        self.is_finite()
    }
}

impl Animatable for Vec3 {
    #[inline]
    fn interpolate(a: Vec3, b: Vec3, s: f32) -> Vec3 {
        a + (b - a) * s
    }
    #[inline]
    fn combine(terms: [(Vec3, f32); 4]) -> Vec3 {
        terms.iter().fold(Vec3::ZERO, |acc, &(v, w)| acc + v * w)
    }
    #[inline]
    fn finite(self) -> bool {
        self.is_finite()
    }
}

impl Animatable for Quat {
    #[inline]
    fn interpolate(a: Quat, b: Quat, s: f32) -> Quat {
        slerp_shortest(a, b, s)
    }
    #[inline]
    fn key(self) -> Quat {
        // Keep the bits of keys that are unit to f32 rounding already.
        if (self.length_squared() - 1.0).abs() <= 2e-6 {
            self
        } else {
            normalize_or_identity(self)
        }
    }
    #[inline]
    fn combine(terms: [(Quat, f32); 4]) -> Quat {
        let v = terms.iter().fold(glam::Vec4::ZERO, |acc, &(q, w)| acc + glam::Vec4::from(q) * w);
        normalize_or_identity(Quat::from_vec4(v))
    }
    #[inline]
    fn finite(self) -> bool {
        self.is_finite()
    }
}

/// Normalises `q`; a (near) zero quaternion becomes the identity.
#[inline]
#[must_use]
pub fn normalize_or_identity(q: Quat) -> Quat {
    let len = q.length();
    if len > 1e-20 && len.is_finite() {
        q / len
    } else {
        Quat::IDENTITY
    }
}

/// Spherical interpolation along the shorter arc (`b` is negated when
/// `dot(a, b) < 0`), normalised. Antipodal inputs (`b = -a`, the same
/// rotation) give `a`. Nearly parallel inputs fall back to a normalised lerp.
#[inline]
#[must_use]
pub fn slerp_shortest(a: Quat, b: Quat, s: f32) -> Quat {
    let mut cos = a.dot(b);
    let b = if cos < 0.0 {
        cos = -cos;
        -b
    } else {
        b
    };
    if cos > 0.9995 {
        return normalize_or_identity(Quat::from_vec4(glam::Vec4::from(a).lerp(glam::Vec4::from(b), s)));
    }
    let theta = cos.min(1.0).acos();
    let sin = theta.sin();
    let wa = ((1.0 - s) * theta).sin() / sin;
    let wb = (s * theta).sin() / sin;
    normalize_or_identity(Quat::from_vec4(glam::Vec4::from(a) * wa + glam::Vec4::from(b) * wb))
}

/// Keyframes of one property, validated at construction.
///
/// Sampling holds the first value before the first key and the last value
/// after the last key. Key times may repeat (a jump): at exactly a repeated
/// time the *last* key with that time wins, so the curve is right-continuous.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve<T> {
    interpolation: Interpolation,
    times: Vec<f32>,
    values: Vec<T>,
    width: usize,
}

impl<T: Animatable> Curve<T> {
    /// Builds a curve from key times (seconds, non-decreasing, finite) and
    /// values (`times.len() * width`, times 3 for CUBICSPLINE). Key values
    /// pass through [`Animatable::key`] (rotations are normalised).
    ///
    /// # Errors
    /// [`CurveError`] for no keys, zero width, non-finite or decreasing
    /// times, a wrong value count, or non-finite values.
    pub fn new(
        interpolation: Interpolation,
        times: Vec<f32>,
        values: Vec<T>,
        width: usize,
    ) -> Result<Self, CurveError> {
        if times.is_empty() {
            return Err(CurveError::NoKeys);
        }
        if width == 0 {
            return Err(CurveError::ZeroWidth);
        }
        if let Some(index) = times.iter().position(|t| !t.is_finite()) {
            return Err(CurveError::NonFiniteTime { index });
        }
        if let Some(i) = times.windows(2).position(|w| w[1] < w[0]) {
            return Err(CurveError::Decreasing { index: i + 1, time: times[i + 1] });
        }
        let per_key = if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
        let expected = times.len() * width * per_key;
        if values.len() != expected {
            return Err(CurveError::ValueCount {
                keys: times.len(),
                width,
                values: values.len(),
                expected,
                interpolation: interpolation.name(),
            });
        }
        if let Some(index) = values.iter().position(|v| !v.finite()) {
            return Err(CurveError::NonFiniteValue { index });
        }
        let mut values = values;
        for (i, v) in values.iter_mut().enumerate() {
            // CUBICSPLINE: only the middle third of each key is a value.
            if per_key == 1 || (i / width) % 3 == 1 {
                *v = v.key();
            }
        }
        Ok(Curve { interpolation, times, values, width })
    }

    /// The interpolation mode.
    #[must_use]
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// Key times in seconds.
    #[must_use]
    pub fn times(&self) -> &[f32] {
        &self.times
    }

    /// Values per key (1 except for weights).
    #[must_use]
    pub fn width(&self) -> usize {
        self.width
    }

    /// The time of the last key, seconds.
    #[must_use]
    pub fn end_time(&self) -> f32 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// The `width` values of key `k` (not the tangents).
    ///
    /// # Panics
    /// When `k` is not below the number of keys (`times().len()`).
    #[must_use]
    pub fn key_values(&self, k: usize) -> &[T] {
        let w = self.width;
        let start = if self.interpolation == Interpolation::CubicSpline { (3 * k + 1) * w } else { k * w };
        &self.values[start..start + w]
    }

    /// In- (`which = 0`) or out-tangents (`which = 2`) of key `k` of a
    /// CUBICSPLINE curve.
    fn tangents(&self, k: usize, which: usize) -> &[T] {
        let start = (3 * k + which) * self.width;
        &self.values[start..start + self.width]
    }

    /// Samples the curve at `t` seconds into `out` (`out.len()` should be
    /// `width`; extra entries are left alone, missing ones skipped).
    /// A NaN `t` samples the first key.
    pub fn sample_into(&self, t: f32, out: &mut [T]) {
        let n = self.times.len();
        // Index of the last key with time <= t (0 when t is before every key).
        let after = self.times.partition_point(|&k| k <= t);
        if after == 0 || t.is_nan() {
            copy(self.key_values(0), out);
            return;
        }
        let k = after - 1;
        if k + 1 >= n {
            copy(self.key_values(n - 1), out);
            return;
        }
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        // t0 <= t < t1, so the interval is never zero here.
        let dt = t1 - t0;
        let s = ((t - t0) / dt).clamp(0.0, 1.0);
        match self.interpolation {
            Interpolation::Step => copy(self.key_values(k), out),
            Interpolation::Linear => {
                let (a, b) = (self.key_values(k), self.key_values(k + 1));
                for ((o, &a), &b) in out.iter_mut().zip(a).zip(b) {
                    *o = T::interpolate(a, b, s);
                }
            }
            Interpolation::CubicSpline => self.hermite(k, s, dt, out),
        }
    }

    /// glTF's CUBICSPLINE between keys `k` and `k + 1`: tangents are scaled
    /// by the key interval `dt`.
    fn hermite(&self, k: usize, s: f32, dt: f32, out: &mut [T]) {
        let (s2, s3) = (s * s, s * s * s);
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = (s3 - 2.0 * s2 + s) * dt;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = (s3 - s2) * dt;
        let v0 = self.key_values(k);
        let b0 = self.tangents(k, 2);
        let v1 = self.key_values(k + 1);
        let a1 = self.tangents(k + 1, 0);
        for (i, o) in out.iter_mut().enumerate().take(self.width) {
            *o = T::combine([(v0[i], h00), (b0[i], h10), (v1[i], h01), (a1[i], h11)]);
        }
    }

    /// Samples a width-1 curve at `t` seconds (the first of `width` values
    /// otherwise).
    #[must_use]
    pub fn sample(&self, t: f32) -> T {
        let mut out = [self.key_values(0)[0]];
        self.sample_into(t, &mut out);
        out[0]
    }
}

fn copy<T: Copy>(src: &[T], out: &mut [T]) {
    for (o, &v) in out.iter_mut().zip(src) {
        *o = v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_keys_are_normalised_but_tangents_kept() {
        let two = Quat::from_xyzw(0.0, 0.0, 0.0, 2.0);
        let c = Curve::new(Interpolation::Step, vec![0.0], vec![two], 1).unwrap();
        assert_eq!(c.sample(0.0), Quat::IDENTITY);
        let c = Curve::new(Interpolation::CubicSpline, vec![0.0], vec![two, two, two], 1).unwrap();
        assert_eq!(c.values, vec![two, Quat::IDENTITY, two]);
    }

    #[test]
    fn wrong_value_count_is_refused() {
        let e = Curve::<f32>::new(Interpolation::CubicSpline, vec![0.0, 1.0], vec![0.0; 2], 1);
        assert!(matches!(e, Err(CurveError::ValueCount { expected: 6, .. })));
        assert_eq!(Curve::<f32>::new(Interpolation::Linear, vec![], vec![], 1), Err(CurveError::NoKeys));
        assert!(Curve::<f32>::new(Interpolation::Linear, vec![1.0, 0.0], vec![0.0; 2], 1).is_err());
        assert!(Curve::<f32>::new(Interpolation::Linear, vec![0.0, f32::NAN], vec![0.0; 2], 1).is_err());
        assert!(Curve::<f32>::new(Interpolation::Linear, vec![0.0], vec![f32::INFINITY], 1).is_err());
    }
}
