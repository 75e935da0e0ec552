//! The standard benchmark rays of `shared/bench/MANIFEST.md`: camera, primary small batch,
//! shadow and diffuse rays, and their checksums, so every library traces the same rays.
//!
//! Generation is separate from tracing: build the ray lists first, then time only the
//! closures that trace them.

use glam::Vec3;
use kinema_bvh::{Aabb, Ray};

/// Screen width in pixels.
pub const WIDTH: u32 = 480;
/// Screen height in pixels.
pub const HEIGHT: u32 = 320;
/// Rays in the small batch (samples 0 and 8 of every pixel).
pub const SMALL_BATCH: usize = (WIDTH * HEIGHT * 2) as usize;
/// `tmax` of primary and diffuse rays.
pub const FAR: f32 = 1e30;

/// Checksum of one ray kind: rays traced, hits (occluded rays for shadow rays), sum of hit `t`
/// (0 for occlusion rays) accumulated in f64.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Checksum {
    /// Rays traced.
    pub rays: u64,
    /// Rays that hit (for occlusion rays: occluded).
    pub hits: u64,
    /// Sum of `t` over hits.
    pub sum_t: f64,
}

/// A primary ray that hit: its index in the batch, `t`, and the geometric normal of the hit
/// primitive (any orientation and length; it is normalised and flipped here).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimaryHit {
    /// Index of the ray in the primary batch.
    pub ray: u32,
    /// Hit distance along the (unit) primary direction.
    pub t: f32,
    /// Geometric normal at the hit.
    pub normal: Vec3,
}

/// The 32-bit PCG hash of the manifest (wrapping u32 arithmetic).
#[inline]
#[must_use]
pub fn pcg_hash(x: u32) -> u32 {
    let state = x.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// The camera and light derived from a scene box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StandardView {
    /// Box centre `c`.
    pub center: Vec3,
    /// Largest box extent `E`.
    pub extent: f32,
    /// Camera position.
    pub eye: Vec3,
    /// Top-left, top-right and bottom-left screen corners.
    pub p1: Vec3,
    /// Top-right corner.
    pub p2: Vec3,
    /// Bottom-left corner.
    pub p3: Vec3,
    /// Point light `c + E * (0.3, 1.0, 0.4)`.
    pub light: Vec3,
    /// Surface offset `1e-4 * E`.
    pub eps: f32,
}

impl StandardView {
    /// The standard view of `bounds` (a non-empty box; an empty box gives NaN rays).
    #[must_use]
    pub fn new(bounds: Aabb) -> Self {
        let c = bounds.center();
        let e = bounds.extent().max_element();
        let eye = c + e * Vec3::new(-0.9, 0.55, 1.25);
        let view = (c - eye).normalize();
        let right = Vec3::Y.cross(view).normalize();
        let up = 0.8 * view.cross(right);
        let cc = eye + 2.0 * view;
        Self {
            center: c,
            extent: e,
            eye,
            p1: cc - right + up,
            p2: cc + right + up,
            p3: cc - right - up,
            light: c + e * Vec3::new(0.3, 1.0, 0.4),
            eps: 1e-4 * e,
        }
    }

    /// The view of a triangle soup's (or any point set's) bounds.
    #[must_use]
    pub fn of_points(positions: &[Vec3]) -> Self {
        Self::new(Aabb::from_points(positions))
    }

    /// Primary ray through pixel `(px, py)` for sample `s` in `0..16`.
    #[must_use]
    pub fn primary(&self, px: u32, py: u32, s: u32) -> Ray {
        let u = (px * 4 + (s & 3)) as f32 / 1920.0;
        let v = (py * 4 + (s >> 2)) as f32 / 1280.0;
        let target = self.p1 + u * (self.p2 - self.p1) + v * (self.p3 - self.p1);
        Ray::with_range(self.eye, (target - self.eye).normalize(), 0.0, FAR)
    }

    /// Rays for the given samples of every pixel: 4x4 tiles row-major, pixels row-major in a
    /// tile, samples in the order given.
    #[must_use]
    pub fn batch(&self, samples: &[u32]) -> Vec<Ray> {
        let mut out = Vec::with_capacity((WIDTH * HEIGHT) as usize * samples.len());
        for ty in 0..HEIGHT / 4 {
            for tx in 0..WIDTH / 4 {
                for y in 0..4 {
                    for x in 0..4 {
                        for &s in samples {
                            out.push(self.primary(tx * 4 + x, ty * 4 + y, s));
                        }
                    }
                }
            }
        }
        out
    }

    /// The small batch: samples 0 and 8 of every pixel ([`SMALL_BATCH`] rays).
    #[must_use]
    pub fn small_batch(&self) -> Vec<Ray> {
        self.batch(&[0, 8])
    }

    /// Shadow ray from the hit at `t` on `primary` towards the light.
    #[must_use]
    pub fn shadow_ray(&self, primary: &Ray, t: f32) -> Ray {
        let i = primary.origin + t * primary.dir;
        let to_light = self.light - i;
        let d = to_light.normalize();
        Ray::with_range(i + self.eps * d, d, 0.0, to_light.length() - 2.0 * self.eps)
    }

    /// Diffuse ray number `index` (the primary ray's batch index) from the hit at `t` with
    /// geometric normal `normal` (flipped here to face the incoming ray).
    #[must_use]
    pub fn diffuse_ray(&self, index: u32, primary: &Ray, t: f32, normal: Vec3) -> Ray {
        let i = primary.origin + t * primary.dir;
        let mut n = normal.normalize_or_zero();
        if n.dot(primary.dir) > 0.0 {
            n = -n;
        }
        let u1 = pcg_hash(index.wrapping_mul(2)) as f32 / 4_294_967_296.0;
        let u2 = pcg_hash(index.wrapping_mul(2).wrapping_add(1)) as f32 / 4_294_967_296.0;
        let z = 1.0 - 2.0 * u1;
        let phi = 2.0 * std::f32::consts::PI * u2;
        let s = (1.0 - z * z).max(0.0).sqrt();
        let r = Vec3::new(s * phi.cos(), s * phi.sin(), z);
        Ray::with_range(i + self.eps * n, (n + r).normalize(), 0.0, FAR)
    }
}

/// Traces closest-hit rays: `closest` returns `(t, geometric normal)` of the closest hit.
pub fn trace_primary<F: FnMut(&Ray) -> Option<(f32, Vec3)>>(
    rays: &[Ray],
    mut closest: F,
) -> (Checksum, Vec<PrimaryHit>) {
    let mut sum = Checksum::default();
    let mut hits = Vec::new();
    for (i, r) in rays.iter().enumerate() {
        sum.rays += 1;
        if let Some((t, normal)) = closest(r) {
            sum.hits += 1;
            sum.sum_t += f64::from(t);
            hits.push(PrimaryHit { ray: i as u32, t, normal });
        }
    }
    (sum, hits)
}

/// Traces closest-hit rays, `closest` returning the hit `t`.
pub fn trace_closest<F: FnMut(&Ray) -> Option<f32>>(rays: &[Ray], mut closest: F) -> Checksum {
    let mut sum = Checksum { rays: rays.len() as u64, ..Checksum::default() };
    for r in rays {
        if let Some(t) = closest(r) {
            sum.hits += 1;
            sum.sum_t += f64::from(t);
        }
    }
    sum
}

/// The checksum of closest hits already traced (`(t, geometric normal)` per ray, `None` for a
/// miss), as [`trace_closest`] would sum them.
#[must_use]
pub fn closest_checksum(hits: &[Option<(f32, Vec3)>]) -> Checksum {
    let mut sum = Checksum { rays: hits.len() as u64, ..Checksum::default() };
    for (t, _) in hits.iter().flatten() {
        sum.hits += 1;
        sum.sum_t += f64::from(*t);
    }
    sum
}

/// Traces occlusion rays; `hits` counts occluded rays.
pub fn trace_occlusion<F: FnMut(&Ray) -> bool>(rays: &[Ray], mut occluded: F) -> Checksum {
    let hits = rays.iter().filter(|r| occluded(r)).count() as u64;
    Checksum { rays: rays.len() as u64, hits, sum_t: 0.0 }
}

/// One shadow ray per primary hit.
#[must_use]
pub fn shadow_rays(view: &StandardView, primary: &[Ray], hits: &[PrimaryHit]) -> Vec<Ray> {
    hits.iter().map(|h| view.shadow_ray(&primary[h.ray as usize], h.t)).collect()
}

/// One diffuse ray per primary hit.
#[must_use]
pub fn diffuse_rays(view: &StandardView, primary: &[Ray], hits: &[PrimaryHit]) -> Vec<Ray> {
    hits.iter().map(|h| view.diffuse_ray(h.ray, &primary[h.ray as usize], h.t, h.normal)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pcg_matches_reference_values() {
        // Reference: the PCG hash of Jarzynski & Olano (2020) as in the manifest.
        assert_eq!(pcg_hash(0), 129_708_002);
        assert_ne!(pcg_hash(1), pcg_hash(2));
    }

    #[test]
    fn camera_looks_at_centre() {
        let v = StandardView::new(Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0)));
        let rays = v.small_batch();
        assert_eq!(rays.len(), SMALL_BATCH);
        // Centre pixel ray points roughly at the box centre.
        let r = v.primary(240, 160, 0);
        let to_c = (v.center - v.eye).normalize();
        assert!(r.dir.dot(to_c) > 0.999);
        assert!(rays.iter().all(|r| (r.dir.length() - 1.0).abs() < 1e-5));
    }

    #[test]
    fn closest_checksum_sums_like_trace_closest() {
        let v = StandardView::new(Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0)));
        let rays = v.batch(&[0]);
        let hit = |r: &Ray| (r.dir.y > 0.0).then(|| (1.0 + r.dir.x.abs(), Vec3::Y));
        let traced: Vec<Option<(f32, Vec3)>> = rays.iter().map(hit).collect();
        let expected = trace_closest(&rays, |r| hit(r).map(|h| h.0));
        assert_eq!(closest_checksum(&traced), expected);
        assert!(expected.hits > 0 && expected.hits < expected.rays);
    }

    #[test]
    fn shadow_ray_stops_short_of_light() {
        let v = StandardView::new(Aabb::new(Vec3::ZERO, Vec3::splat(2.0)));
        let p = Ray::new(Vec3::ZERO, Vec3::X);
        let s = v.shadow_ray(&p, 1.0);
        assert!((s.at(s.tmax) - v.light).length() < 3.0 * v.eps);
    }
}
