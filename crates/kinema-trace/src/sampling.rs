//! Random numbers and warps from the unit square: deterministic per (seed, pixel, sample).

use glam::{Vec2, Vec3};
use std::f32::consts::{PI, TAU};

/// A small PCG32 generator (O'Neill 2014). Seeded per pixel sample, so images do not depend
/// on the number of threads or the order tiles are traced in.
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
    inc: u64,
}

/// SplitMix64 finaliser: a strong 64-bit mix used to derive seeds.
#[inline]
#[must_use]
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The per-image part of [`Rng::for_sample`], computed once per render: the mixed seed and
/// the stream increment. `SampleSeeds::new(seed).rng(p, k)` equals `Rng::for_sample(seed, p, k)`.
#[derive(Clone, Copy, Debug)]
pub struct SampleSeeds {
    key: u64,
    inc: u64,
}

impl SampleSeeds {
    /// The seeds of image seed `seed`.
    #[inline]
    #[must_use]
    pub fn new(seed: u64) -> Self {
        SampleSeeds { key: mix64(seed), inc: (mix64(seed ^ 0xA076_1D64_78BD_642F) << 1) | 1 }
    }

    /// The generator for sample `sample` of pixel `pixel` (see [`Rng::for_sample`]).
    #[inline]
    #[must_use]
    pub fn rng(&self, pixel: u64, sample: u64) -> Rng {
        let key = pixel ^ sample.rotate_left(40);
        let mut r = Rng { state: mix64(key ^ self.key), inc: self.inc };
        r.next_u32();
        r
    }
}

impl Rng {
    /// The generator for sample `sample` of pixel `pixel` under image seed `seed`. Distinct
    /// `(pixel, sample)` pairs (pixel below 2^40, sample below 2^24) get distinct states: the
    /// pair is packed into one word and passed through a bijective mix with the seed.
    /// (Per pixel in a render loop, hoist the seed's part with [`SampleSeeds`].)
    #[inline]
    #[must_use]
    pub fn for_sample(seed: u64, pixel: u64, sample: u64) -> Self {
        SampleSeeds::new(seed).rng(pixel, sample)
    }

    /// The next 32 random bits.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in `[0, 1)`.
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// Two uniforms in `[0, 1)`.
    #[inline]
    pub fn next_vec2(&mut self) -> Vec2 {
        Vec2::new(self.next_f32(), self.next_f32())
    }
}

/// An orthonormal basis `(t, b)` around unit `n` (Duff et al. 2017); `n` must be unit length.
#[inline]
#[must_use]
pub fn basis(n: Vec3) -> (Vec3, Vec3) {
    let s = 1f32.copysign(n.z);
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    (Vec3::new(1.0 + s * n.x * n.x * a, s * b, -s * n.x), Vec3::new(b, s + n.y * n.y * a, -n.y))
}

/// `local` (z up) expressed in the frame around unit `n`.
#[inline]
#[must_use]
pub fn to_world(n: Vec3, local: Vec3) -> Vec3 {
    let (t, b) = basis(n);
    t * local.x + b * local.y + n * local.z
}

/// Concentric map of the unit square onto the unit disk (Shirley-Chiu).
#[inline]
#[must_use]
pub fn concentric_disk(u: Vec2) -> Vec2 {
    let o = u * 2.0 - Vec2::ONE;
    if o.x == 0.0 && o.y == 0.0 {
        return Vec2::ZERO;
    }
    let (r, theta) =
        if o.x.abs() > o.y.abs() { (o.x, PI / 4.0 * (o.y / o.x)) } else { (o.y, PI / 2.0 - PI / 4.0 * (o.x / o.y)) };
    Vec2::new(r * theta.cos(), r * theta.sin())
}

/// Cosine-weighted direction about +z; pdf = cos(theta) / pi.
#[inline]
#[must_use]
pub fn cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = concentric_disk(u);
    Vec3::new(d.x, d.y, (1.0 - d.length_squared()).max(0.0).sqrt())
}

/// Uniform direction in the cone about +z with half-angle whose cosine is `cos_max`;
/// pdf = 1 / (2 pi (1 - cos_max)).
#[inline]
#[must_use]
pub fn uniform_cone(u: Vec2, cos_max: f32) -> Vec3 {
    let cos_t = 1.0 - u.x * (1.0 - cos_max);
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = TAU * u.y;
    Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t)
}

/// Uniform barycentrics `(b1, b2)` over a triangle (Heitz 2019's low-distortion map).
#[inline]
#[must_use]
pub fn uniform_triangle(u: Vec2) -> Vec2 {
    if u.y > u.x {
        let b0 = u.x / 2.0;
        Vec2::new(b0, u.y - b0)
    } else {
        let b1 = u.y / 2.0;
        Vec2::new(u.x - b1, b1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rng_is_deterministic_and_uniform() {
        let mut a = Rng::for_sample(7, 11, 3);
        let mut b = Rng::for_sample(7, 11, 3);
        let mut c = Rng::for_sample(7, 11, 4);
        assert_eq!(a.next_u32(), b.next_u32());
        assert_ne!(a.next_u32(), c.next_u32());
        let mean = (0..10_000).map(|_| a.next_f32()).sum::<f32>() / 10_000.0;
        assert!((mean - 0.5).abs() < 0.02, "{mean}");
    }

    /// The streams are pinned (values from an independent SplitMix64 + PCG32 XSH-RR script):
    /// changing them would change every image a seed names.
    #[test]
    fn streams_are_pinned_and_seeds_hoist_exactly() {
        let want: [((u64, u64, u64), [u32; 3]); 3] = [
            ((7, 11, 3), [3_885_588_713, 532_545_835, 1_599_953_481]),
            ((0, 0, 0), [757_331_769, 2_817_404_533, 3_750_016_997]),
            ((7, 1 << 39, 5), [3_641_875_289, 2_196_109_930, 3_105_689_279]),
        ];
        for ((seed, p, k), values) in want {
            let (mut a, mut b) = (SampleSeeds::new(seed).rng(p, k), Rng::for_sample(seed, p, k));
            for v in values {
                assert_eq!((a.next_u32(), b.next_u32()), (v, v), "seed {seed} pixel {p} sample {k}");
            }
        }
    }

    #[test]
    fn basis_is_orthonormal() {
        for n in [Vec3::Z, Vec3::NEG_Z, Vec3::X, Vec3::new(0.3, -0.5, 0.8).normalize()] {
            let (t, b) = basis(n);
            assert!(t.dot(n).abs() < 1e-5 && b.dot(n).abs() < 1e-5 && t.dot(b).abs() < 1e-5);
            assert!((t.length() - 1.0).abs() < 1e-5 && (b.length() - 1.0).abs() < 1e-5);
        }
    }
}
