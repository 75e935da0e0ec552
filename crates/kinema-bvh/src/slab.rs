//! The ray/box slab test for 8-wide nodes as two 4-lane halves: SSE (std::arch, baseline on
//! x86_64) and the portable fallback; the 8-lane AVX2 and AVX-512 tests are in `slab_x86`.
//!
//! Robustness: near/far planes are picked per axis by the direction's sign bit, so `-0.0`
//! behaves like a negative direction and empty boxes (`min = +inf`, `max = -inf`) never hit.
//! A zero direction component gives `±inf` reciprocals; an origin exactly on a slab plane then
//! gives `0 * inf = NaN`, which the min/max order below drops (that axis, and at worst one
//! other bound, then does not clip: the ray counts as touching the box).
//! The far distance uses a reciprocal scaled by `1 + 2*gamma(3)` (Ize 2013), so rounding never
//! culls a box the exact ray touches.

use crate::prep::RayPrep;
use crate::wide::{WNode, W};
use glam::Vec4;

/// A ray splatted for four-box tests.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SlabRay {
    org: [Vec4; 3],
    inv: [Vec4; 3],
    inv_far: [Vec4; 3],
    near: [usize; 3],
    far: [usize; 3],
    tmin: Vec4,
}

impl SlabRay {
    #[inline(always)]
    pub fn new(r: &RayPrep) -> Self {
        let near = [r.neg[0], 2 + r.neg[1], 4 + r.neg[2]];
        Self {
            org: [Vec4::splat(r.org.x), Vec4::splat(r.org.y), Vec4::splat(r.org.z)],
            inv: [Vec4::splat(r.inv.x), Vec4::splat(r.inv.y), Vec4::splat(r.inv.z)],
            inv_far: [Vec4::splat(r.inv_far.x), Vec4::splat(r.inv_far.y), Vec4::splat(r.inv_far.z)],
            near,
            far: [near[0] ^ 1, near[1] ^ 1, near[2] ^ 1],
            tmin: Vec4::splat(r.tmin),
        }
    }
}

/// A kernel path's node test: the traversal is generic over it and dispatched once per query
/// ([`crate::traverse`]), so each path (node tests, leaf tests and the loop) is one function
/// compiled for its instructions.
pub(crate) trait Kernel: Copy {
    /// The ray in the form the test wants.
    type Ray: Copy;
    /// # Safety
    /// The CPU must support the instruction set.
    unsafe fn prep(r: &RayPrep) -> Self::Ray;
    /// [`test_node`]'s contract.
    ///
    /// # Safety
    /// The CPU must support the instruction set.
    unsafe fn test(n: &WNode, r: &Self::Ray, tmax: f32) -> (u32, [f32; W]);
}

/// The portable path: [`test4_scalar`] for both halves.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Portable;

impl Kernel for Portable {
    type Ray = SlabRay;

    #[inline(always)]
    unsafe fn prep(r: &RayPrep) -> SlabRay {
        SlabRay::new(r)
    }

    #[inline(always)]
    unsafe fn test(n: &WNode, r: &SlabRay, tmax: f32) -> (u32, [f32; W]) {
        let (m0, t0) = test4_scalar(&n.b, 0, r, tmax);
        let (m1, t1) = test4_scalar(&n.b, 1, r, tmax);
        let mut tn = [0.0; W];
        tn[..4].copy_from_slice(&t0.to_array());
        tn[4..].copy_from_slice(&t1.to_array());
        (m0 | m1 << 4, tn)
    }
}

/// The x86-64 baseline: two SSE halves.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sse;

#[cfg(target_arch = "x86_64")]
impl Kernel for Sse {
    type Ray = SlabRay;

    #[inline(always)]
    unsafe fn prep(r: &RayPrep) -> SlabRay {
        SlabRay::new(r)
    }

    #[inline(always)]
    unsafe fn test(n: &WNode, r: &SlabRay, tmax: f32) -> (u32, [f32; W]) {
        test_node(n, r, tmax)
    }
}

/// Tests the eight child boxes of `n` against `[tmin, tmax]`: bit i of the mask is set when
/// slot i is hit, and entry i of the array is its entry distance. The two halves are
/// independent, so they overlap in the pipeline.
#[inline(always)]
pub(crate) fn test_node(n: &WNode, r: &SlabRay, tmax: f32) -> (u32, [f32; W]) {
    let (m0, t0) = test4(&n.b, 0, r, tmax);
    let (m1, t1) = test4(&n.b, 1, r, tmax);
    let mut tn = [0.0; W];
    tn[..4].copy_from_slice(&t0.to_array());
    tn[4..].copy_from_slice(&t1.to_array());
    (m0 | m1 << 4, tn)
}

/// Tests half `h` (slots `4h..4h+4`) of the boxes `b`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn test4(b: &[[Vec4; 2]; 6], h: usize, r: &SlabRay, tmax: f32) -> (u32, Vec4) {
    use std::arch::x86_64::*;
    let m = |v: Vec4| -> __m128 { v.into() };
    // SAFETY: SSE and SSE2 are part of the x86_64 baseline, so these intrinsics are always
    // available; none of them touches memory.
    unsafe {
        let near = |a: usize| _mm_mul_ps(_mm_sub_ps(m(b[r.near[a]][h]), m(r.org[a])), m(r.inv[a]));
        let far = |a: usize| _mm_mul_ps(_mm_sub_ps(m(b[r.far[a]][h]), m(r.org[a])), m(r.inv_far[a]));
        // _mm_max_ps(a, b) / _mm_min_ps(a, b) return b when either is NaN. A pairwise tree
        // (two steps instead of three on the critical path): the ray-range operand is never
        // NaN, so a NaN axis can only make the other operand win or drop one more bound. Dropping
        // a bound only widens [tn, tf], so the test stays conservative.
        let tn = _mm_max_ps(_mm_max_ps(near(0), near(1)), _mm_max_ps(near(2), m(r.tmin)));
        let tf = _mm_min_ps(_mm_min_ps(far(0), far(1)), _mm_min_ps(far(2), _mm_set1_ps(tmax)));
        let mask = _mm_movemask_ps(_mm_cmple_ps(tn, tf)) as u32;
        (mask, Vec4::from(tn))
    }
}

/// `_mm_max_ps` for one lane: `b` unless `a > b` (so `b` when either is NaN).
#[inline(always)]
fn maxps(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

/// `_mm_min_ps` for one lane: `b` unless `a < b`.
#[inline(always)]
fn minps(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// Portable version of [`test4`] with the same operation order (also the reference the SSE
/// version is tested against).
#[inline(always)]
pub(crate) fn test4_scalar(b: &[[Vec4; 2]; 6], h: usize, r: &SlabRay, tmax: f32) -> (u32, Vec4) {
    let mut mask = 0;
    let mut out = [0.0f32; 4];
    for (i, o) in out.iter_mut().enumerate() {
        let near = |a: usize| (b[r.near[a]][h][i] - r.org[a].x) * r.inv[a].x;
        let far = |a: usize| (b[r.far[a]][h][i] - r.org[a].x) * r.inv_far[a].x;
        let tn = maxps(maxps(near(0), near(1)), maxps(near(2), r.tmin.x));
        let tf = minps(minps(far(0), far(1)), minps(far(2), tmax));
        *o = tn;
        if tn <= tf {
            mask |= 1 << i;
        }
    }
    (mask, Vec4::from_array(out))
}

#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
pub(crate) fn test4(b: &[[Vec4; 2]; 6], h: usize, r: &SlabRay, tmax: f32) -> (u32, Vec4) {
    test4_scalar(b, h, r, tmax)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Aabb, Ray};
    use glam::Vec3;

    fn node() -> WNode {
        let mut n = WNode::empty();
        n.set_slot_box(0, Aabb::new(Vec3::ZERO, Vec3::ONE));
        n.set_slot_box(1, Aabb::new(Vec3::new(2.0, 0.0, 0.0), Vec3::new(3.0, 1.0, 1.0)));
        // Flat box (zero thickness in z).
        n.set_slot_box(2, Aabb::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(1.0, 1.0, 5.0)));
        n
    }

    fn both(ray: Ray) -> u32 {
        let s = SlabRay::new(&RayPrep::new(&ray));
        let n = node();
        let (m, tn) = test4(&n.b, 0, &s, ray.tmax);
        let (m2, tn2) = test4_scalar(&n.b, 0, &s, ray.tmax);
        assert_eq!(m, m2, "sse and scalar masks differ for {ray:?}");
        let (m8, tn8) = test_node(&n, &s, ray.tmax);
        assert_eq!(m8, m, "upper half is empty");
        assert_eq!(tn8[..4], tn.to_array());
        for i in 0..4 {
            if m & (1 << i) != 0 {
                assert_eq!(tn[i], tn2[i]);
            }
        }
        m
    }

    #[test]
    fn axis_parallel_and_on_plane_rays() {
        // Along +x at y = z = 0.5: hits slots 0 and 1, never the empty slot 3.
        assert_eq!(both(Ray::new(Vec3::new(-1.0, 0.5, 0.5), Vec3::X)), 0b011);
        // Along -x (negative zero components elsewhere).
        assert_eq!(both(Ray::new(Vec3::new(9.0, 0.5, 0.5), Vec3::new(-1.0, -0.0, 0.0))), 0b011);
        // Origin exactly on the y = 0 slab plane, zero y direction: counts as touching.
        assert_eq!(both(Ray::new(Vec3::new(-1.0, 0.0, 0.5), Vec3::X)), 0b011);
        // Outside in y with zero y direction: misses everything.
        assert_eq!(both(Ray::new(Vec3::new(-1.0, 1.5, 0.5), Vec3::X)), 0);
        // Down the z axis through the flat box and the unit box.
        assert_eq!(both(Ray::new(Vec3::new(0.5, 0.5, 9.0), Vec3::NEG_Z)), 0b101);
        // tmax before the boxes.
        let mut r = Ray::new(Vec3::new(-1.0, 0.5, 0.5), Vec3::X);
        r.tmax = 0.5;
        assert_eq!(both(r), 0);
        r.tmax = 1.0; // exactly touching the near face of slot 0
        assert_eq!(both(r), 0b001);
    }

    #[test]
    fn origin_inside_box_hits() {
        assert_eq!(both(Ray::new(Vec3::splat(0.5), Vec3::new(0.3, -0.2, 0.1))) & 1, 1);
    }
}
