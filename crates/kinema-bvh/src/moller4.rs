//! The 4-wide Möller–Trumbore test of a triangle packet.
//!
//! Each lane runs exactly the arithmetic of the textbook scalar form on glam's `Vec3` (its
//! `cross` and `dot` term for term, left to right, no fused multiply-add); the tests check
//! every lane against that scalar form bit for bit. [`crate::intersect_triangle`] runs lane 0
//! of this test, so brute force reproduces a BVH's `t, u, v`.

use crate::prep::RayPrep;
use crate::tri4::{Hit4, Tri4};
use glam::Vec4;

/// A 3-vector of lanes.
type V = [Vec4; 3];

#[inline(always)]
fn sub(a: &V, b: &V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// glam's `Vec3::cross`, per lane.
#[inline(always)]
fn cross(a: &V, b: &V) -> V {
    [a[1] * b[2] - b[1] * a[2], a[2] * b[0] - b[2] * a[0], a[0] * b[1] - b[0] * a[1]]
}

/// glam's `Vec3::dot`, per lane: `(x + y) + z`.
#[inline(always)]
fn dot(a: &V, b: &V) -> Vec4 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Möller–Trumbore of the ray against the packet's used lanes; hits have a finite `t` in
/// `[r.tmin, tmax]`. Degenerate (zero or non-finite determinant) and padding lanes miss.
#[inline(always)]
pub(crate) fn moller4(r: &RayPrep, p: &Tri4, tmax: f32) -> Hit4 {
    let d: V = [Vec4::splat(r.dir.x), Vec4::splat(r.dir.y), Vec4::splat(r.dir.z)];
    let o: V = [Vec4::splat(r.org.x), Vec4::splat(r.org.y), Vec4::splat(r.org.z)];
    let e1 = sub(&p.v[1], &p.v[0]);
    let e2 = sub(&p.v[2], &p.v[0]);
    let pv = cross(&d, &e2);
    let det = dot(&e1, &pv);
    let (zero, one) = (Vec4::ZERO, Vec4::ONE);
    let mut mask = !det.cmpeq(zero).bitmask() & det.is_finite_mask().bitmask() & p.valid();
    if mask == 0 {
        return Hit4::MISS;
    }
    let inv = one / det;
    let s = sub(&o, &p.v[0]);
    let u = dot(&s, &pv) * inv;
    mask &= (u.cmpge(zero) & u.cmple(one)).bitmask();
    if mask == 0 {
        return Hit4::MISS;
    }
    let q = cross(&s, &e1);
    let v = dot(&d, &q) * inv;
    // As the scalar test: reject `v < 0` and `u + v > 1` (a NaN `v` is not rejected here).
    mask &= !(v.cmplt(zero) | (u + v).cmpgt(one)).bitmask();
    let t = dot(&e2, &q) * inv;
    mask &= (t.is_finite_mask() & t.cmpge(Vec4::splat(r.tmin)) & t.cmple(Vec4::splat(tmax))).bitmask();
    Hit4 { mask, t: t.to_array(), u: u.to_array(), v: v.to_array() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Ray;
    use glam::Vec3;
    use proptest::prelude::*;

    /// Möller and Trumbore (1997) written out on one triangle with glam's `Vec3`: the
    /// reference each lane must reproduce bit for bit.
    fn scalar_reference(r: &RayPrep, tri: [Vec3; 3], tmax: f32) -> Option<(f32, f32, f32)> {
        let e1 = tri[1] - tri[0];
        let e2 = tri[2] - tri[0];
        let p = r.dir.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv = 1.0 / det;
        let s = r.org - tri[0];
        let u = s.dot(p) * inv;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(e1);
        let v = r.dir.dot(q) * inv;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = e2.dot(q) * inv;
        (t.is_finite() && t >= r.tmin && t <= tmax).then_some((t, u, v))
    }

    fn coord() -> impl Strategy<Value = f32> {
        prop_oneof![-4.0f32..4.0, Just(0.0), Just(1.0), Just(-1.0), Just(0.5)]
    }

    fn vec3() -> impl Strategy<Value = Vec3> {
        (coord(), coord(), coord()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    proptest! {
        /// Every lane gives exactly what the scalar form gives for its triangle, with
        /// the padding lane never hit (shared vertices and axis-aligned rays included).
        #[test]
        fn lanes_match_the_scalar_test_bit_for_bit(
            tris in prop::array::uniform3(prop::array::uniform3(vec3())),
            org in vec3(),
            dir in vec3(),
            tmax in prop_oneof![Just(f32::INFINITY), 0.5f32..10.0],
        ) {
            let r = RayPrep::new(&Ray::new(org, dir));
            let mut p = Tri4::empty();
            for (lane, t) in tris.iter().enumerate() {
                p.set(lane, *t, lane as u32);
            }
            let h = moller4(&r, &p, tmax);
            prop_assert_eq!(h.mask & 0b1000, 0);
            for (lane, t) in tris.iter().enumerate() {
                let want = scalar_reference(&r, *t, tmax).map(|(t, u, v)| (t.to_bits(), u.to_bits(), v.to_bits()));
                let got = (h.mask >> lane & 1 == 1)
                    .then(|| (h.t[lane].to_bits(), h.u[lane].to_bits(), h.v[lane].to_bits()));
                prop_assert_eq!(got, want, "lane {}", lane);
            }
        }
    }

    #[test]
    fn a_plain_hit_and_a_degenerate_lane() {
        let mut p = Tri4::empty();
        p.set(0, [Vec3::ZERO, Vec3::X, Vec3::Y], 3);
        p.set(1, [Vec3::ZERO, Vec3::X, Vec3::X * 2.0], 4);
        let r = RayPrep::new(&Ray::new(Vec3::new(0.25, 0.25, 1.0), Vec3::NEG_Z));
        let h = moller4(&r, &p, f32::INFINITY);
        assert_eq!(h.mask, 1);
        assert_eq!((h.t[0], h.u[0], h.v[0]), (1.0, 0.25, 0.25));
        assert_eq!(moller4(&r, &p, 0.5).mask, 0, "past tmax");
    }
}
