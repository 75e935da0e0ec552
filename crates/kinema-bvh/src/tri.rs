//! Ray/triangle tests. Both compute `t, u, v` from the vertices in the caller's index order,
//! so the result never depends on the BVH layout.

use crate::moller4::moller4;
use crate::prep::RayPrep;
use crate::tri4::{watertight4, Tri4};
use glam::Vec3;

/// Which ray/triangle test to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TriangleTest {
    /// Woop, Benthin and Wald (2013), "Watertight Ray/Triangle Intersection": no ray through a
    /// shared edge or vertex of a closed mesh slips between the triangles. Default.
    #[default]
    Watertight,
    /// Möller–Trumbore (1997): not watertight (rays can miss at edges); 4-wide like the
    /// watertight test and measured within 5 % of its speed (docs/benchmarks.md).
    MollerTrumbore,
}

#[inline(always)]
pub(crate) fn watertight1(r: &RayPrep, v: [Vec3; 3], tmax: f32) -> Option<(f32, f32, f32)> {
    let mut p = Tri4::empty();
    p.set(0, v, 0);
    let h = watertight4(r, &p, tmax);
    (h.mask & 1 != 0).then_some((h.t[0], h.u[0], h.v[0]))
}

/// Möller–Trumbore on one triangle: lane 0 of [`moller4`], as [`watertight1`] is of the
/// watertight test. `Some((t, u, v))` for a finite `t` in `[tmin, tmax]`.
#[inline(always)]
pub(crate) fn moller1(r: &RayPrep, v: [Vec3; 3], tmax: f32) -> Option<(f32, f32, f32)> {
    let mut p = Tri4::empty();
    p.set(0, v, 0);
    let h = moller4(r, &p, tmax);
    (h.mask & 1 != 0).then_some((h.t[0], h.u[0], h.v[0]))
}

/// Intersects `ray` with the triangle `(v0, v1, v2)` by `test`, exactly as a BLAS does (same
/// arithmetic, so brute force over a mesh reproduces BVH hits bit for bit). Returns
/// `(t, u, v)` for `t` in `[ray.tmin, ray.tmax]`; `None` for a miss or a degenerate triangle.
#[must_use]
pub fn intersect_triangle(ray: &crate::Ray, v: [Vec3; 3], test: TriangleTest) -> Option<(f32, f32, f32)> {
    let r = RayPrep::new(ray);
    match test {
        TriangleTest::Watertight => watertight1(&r, v, ray.tmax),
        TriangleTest::MollerTrumbore => moller1(&r, v, ray.tmax),
    }
}

/// The unit geometric normal `normalize((v1 - v0) x (v2 - v0))`; zero for a degenerate
/// triangle.
#[inline]
#[must_use]
pub fn triangle_normal(v0: Vec3, v1: Vec3, v2: Vec3) -> Vec3 {
    (v1 - v0).cross(v2 - v0).normalize_or_zero()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Ray;

    fn tri() -> [Vec3; 3] {
        [Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0)]
    }

    #[test]
    fn both_tests_agree_on_a_plain_hit() {
        let r = RayPrep::new(&Ray::new(Vec3::new(0.25, 0.5, 2.0), Vec3::new(0.0, 0.0, -1.0)));
        let (t, u, v) = watertight1(&r, tri(), f32::INFINITY).unwrap();
        assert_eq!((t, u, v), (2.0, 0.25, 0.5));
        let (t2, u2, v2) = moller1(&r, tri(), f32::INFINITY).unwrap();
        assert!((t - t2).abs() < 1e-6 && (u - u2).abs() < 1e-6 && (v - v2).abs() < 1e-6);
    }

    #[test]
    fn misses_outside_behind_and_past_tmax() {
        let out = RayPrep::new(&Ray::new(Vec3::new(0.8, 0.8, 2.0), Vec3::NEG_Z));
        assert!(watertight1(&out, tri(), f32::INFINITY).is_none());
        assert!(moller1(&out, tri(), f32::INFINITY).is_none());
        let behind = RayPrep::new(&Ray::new(Vec3::new(0.2, 0.2, 2.0), Vec3::Z));
        assert!(watertight1(&behind, tri(), f32::INFINITY).is_none());
        assert!(moller1(&behind, tri(), f32::INFINITY).is_none());
        let near = RayPrep::new(&Ray::new(Vec3::new(0.2, 0.2, 2.0), Vec3::NEG_Z));
        assert!(watertight1(&near, tri(), 1.5).is_none());
        assert!(watertight1(&near, tri(), 2.0).is_some(), "tmax is inclusive");
    }

    #[test]
    fn degenerate_triangle_never_hits() {
        let p = Vec3::new(0.2, 0.2, 0.0);
        let d = [p, p, p];
        let r = RayPrep::new(&Ray::new(Vec3::new(0.2, 0.2, 1.0), Vec3::NEG_Z));
        assert!(watertight1(&r, d, f32::INFINITY).is_none());
        assert!(moller1(&r, d, f32::INFINITY).is_none());
    }

    #[test]
    fn shared_edge_is_hit_by_one_side_at_least() {
        // Two triangles sharing the diagonal (1,0)-(0,1); ray exactly through its midpoint.
        let a = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let b = [Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        let r = RayPrep::new(&Ray::new(Vec3::new(0.5, 0.5, 1.0), Vec3::new(0.0, 0.0, -1.0)));
        assert!(watertight1(&r, a, f32::INFINITY).is_some() || watertight1(&r, b, f32::INFINITY).is_some());
    }
}
