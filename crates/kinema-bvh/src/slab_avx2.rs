//! The 8-wide slab test in one AVX2 pass (x86_64 with AVX2, detected at run time), same
//! operation order and NaN handling as the SSE halves in [`crate::slab`], so both give
//! identical masks and distances.

use crate::prep::RayPrep;
use crate::slab::NodeIsa;
use crate::wide::{WNode, W};
use std::arch::x86_64::*;

/// The AVX2 node test. Only instantiated inside `#[target_feature(enable = "avx2")]`
/// functions reached after `is_x86_feature_detected!("avx2")`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Avx2;

/// A ray splatted to eight lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SlabRay8 {
    org: [__m256; 3],
    inv: [__m256; 3],
    inv_far: [__m256; 3],
    near: [usize; 3],
    far: [usize; 3],
    tmin: __m256,
}

impl NodeIsa for Avx2 {
    type Ray = SlabRay8;

    #[inline(always)]
    unsafe fn prep(r: &RayPrep) -> SlabRay8 {
        let near = [r.neg[0], 2 + r.neg[1], 4 + r.neg[2]];
        // SAFETY (caller): AVX is available.
        unsafe {
            let s = _mm256_set1_ps;
            SlabRay8 {
                org: [s(r.org.x), s(r.org.y), s(r.org.z)],
                inv: [s(r.inv.x), s(r.inv.y), s(r.inv.z)],
                inv_far: [s(r.inv_far.x), s(r.inv_far.y), s(r.inv_far.z)],
                near,
                far: [near[0] ^ 1, near[1] ^ 1, near[2] ^ 1],
                tmin: s(r.tmin),
            }
        }
    }

    #[inline(always)]
    unsafe fn test(n: &WNode, r: &SlabRay8, tmax: f32) -> (u32, [f32; W]) {
        // SAFETY (caller): AVX is available. Each row of `n.b` is 8 contiguous f32 (two Vec4),
        // read unaligned.
        unsafe {
            let row = |i: usize| _mm256_loadu_ps(n.b[i].as_ptr().cast::<f32>());
            let near = |a: usize| _mm256_mul_ps(_mm256_sub_ps(row(r.near[a]), r.org[a]), r.inv[a]);
            let far = |a: usize| _mm256_mul_ps(_mm256_sub_ps(row(r.far[a]), r.org[a]), r.inv_far[a]);
            let tn = _mm256_max_ps(_mm256_max_ps(near(0), near(1)), _mm256_max_ps(near(2), r.tmin));
            let tf = _mm256_min_ps(_mm256_min_ps(far(0), far(1)), _mm256_min_ps(far(2), _mm256_set1_ps(tmax)));
            let mask = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(tn, tf)) as u32;
            let mut out = [0.0f32; W];
            _mm256_storeu_ps(out.as_mut_ptr(), tn);
            (mask, out)
        }
    }
}

/// True when the CPU has AVX2 (cached by std after the first query).
#[inline(always)]
pub(crate) fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}
