//! Per-ray constants computed once before traversal (slab reciprocals, shear for the
//! watertight triangle test).

use crate::Ray;
use glam::{Vec3, Vec3A, Vec4};

/// `1 + 2 * gamma(3)` with `gamma(n) = n*eps / (1 - n*eps)`, `eps = 2^-24`: scaling the far
/// slab distance by this makes the box test conservative (Ize 2013; pbrt-v4 `Bounds3::IntersectP`).
const FAR_SCALE: f32 = 1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

/// A ray ready for traversal.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RayPrep {
    pub org: Vec3,
    pub dir: Vec3,
    /// `1 / dir` (±inf for zero components, sign kept from `-0.0`).
    pub inv: Vec3,
    /// `inv * FAR_SCALE`: for the far slab distance.
    pub inv_far: Vec3,
    /// Per axis 1 when the direction is negative (the near plane is then the box max).
    pub neg: [usize; 3],
    pub tmin: f32,
    /// Axis permutation of the watertight test: `kz` is the largest direction component,
    /// `[kx, ky, kz]` keeps the winding (Woop et al. 2013).
    pub k: [usize; 3],
    /// Shear constants `[Sx, Sy, Sz] = [d[kx] / d[kz], d[ky] / d[kz], 1 / d[kz]]`, splatted to
    /// the four lanes of a triangle packet.
    pub shear4: [Vec4; 3],
    /// The origin permuted, `[o[kx], o[ky], o[kz]]`, splatted.
    pub org4: [Vec4; 3],
}

impl RayPrep {
    /// False for rays that can hit nothing meaningfully: a non-finite origin or direction, a
    /// zero direction, or a NaN or empty `[tmin, tmax]`. Traversal returns "no hit" for them
    /// without touching a node (a NaN ray would otherwise defeat the slab tests' rejection of
    /// empty child slots: found by fuzzing).
    #[inline(always)]
    pub fn traceable(&self, tmax: f32) -> bool {
        self.org.is_finite() && self.dir.is_finite() && self.dir != Vec3::ZERO && self.tmin <= tmax
    }

    #[inline(always)]
    pub fn new(ray: &Ray) -> Self {
        let d = ray.dir;
        // One 4-lane division each (the same correctly rounded quotients as three scalar ones).
        let inv = Vec3::from(Vec3A::ONE / Vec3A::from(d));
        let neg = [d.x.is_sign_negative() as usize, d.y.is_sign_negative() as usize, d.z.is_sign_negative() as usize];
        let a = d.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let o = ray.origin;
        let shear = (Vec3A::new(d[kx], d[ky], 1.0) / Vec3A::splat(d[kz])).to_array();
        let org_k = [o[kx], o[ky], o[kz]];
        Self {
            org: o,
            dir: d,
            inv,
            inv_far: inv * FAR_SCALE,
            neg,
            tmin: ray.tmin,
            k: [kx, ky, kz],
            shear4: shear.map(Vec4::splat),
            org4: org_k.map(Vec4::splat),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn far_scale_rounds_up() {
        const { assert!(FAR_SCALE > 1.0 && FAR_SCALE < 1.000001) };
    }

    #[test]
    fn shear_matches_definition() {
        let r = Ray::new(Vec3::ZERO, Vec3::new(0.3, -2.0, 0.5));
        let p = RayPrep::new(&r);
        // kz = y (largest); d.y < 0 so kx and ky swap: kx = x, ky = z.
        assert_eq!(p.k, [0, 2, 1]);
        assert_eq!(p.shear4.map(|v| v.x), [-0.15, -0.25, -0.5]);
    }
}
