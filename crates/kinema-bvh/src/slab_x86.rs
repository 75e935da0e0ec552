//! The 8-lane slab tests: all eight child boxes of a node in one AVX register.
//!
//! The arithmetic per lane is that of [`crate::slab::test4`] (subtract, multiply, then the
//! same pairwise max/min tree with the same operand order, so NaNs drop the same bounds), so
//! masks and entry distances are bit-identical to the SSE and portable paths. No FMA: a fused
//! multiply-add rounds once where the others round twice.

use crate::prep::RayPrep;
use crate::slab::Kernel;
use crate::wide::{WNode, W};
use std::arch::x86_64::*;

/// A ray splatted to eight lanes, with each axis's near and far row offsets (in floats) into
/// a node's box rows.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SlabRay8 {
    org: [__m256; 3],
    inv: [__m256; 3],
    inv_far: [__m256; 3],
    near: [usize; 3],
    far: [usize; 3],
    tmin: __m256,
}

/// # Safety
/// The CPU must support AVX.
#[inline(always)]
unsafe fn prep8(r: &RayPrep) -> SlabRay8 {
    let near = [r.neg[0], 2 + r.neg[1], 4 + r.neg[2]];
    // SAFETY (caller): AVX is available; the intrinsics touch no memory.
    unsafe {
        let s = |v: f32| _mm256_set1_ps(v);
        SlabRay8 {
            org: [s(r.org.x), s(r.org.y), s(r.org.z)],
            inv: [s(r.inv.x), s(r.inv.y), s(r.inv.z)],
            inv_far: [s(r.inv_far.x), s(r.inv_far.y), s(r.inv_far.z)],
            near: near.map(|row| row * W),
            far: near.map(|row| (row ^ 1) * W),
            tmin: s(r.tmin),
        }
    }
}

/// Entry and exit distances of the eight slots.
///
/// # Safety
/// The CPU must support AVX.
#[inline(always)]
unsafe fn slabs8(n: &WNode, r: &SlabRay8, tmax: f32) -> (__m256, __m256) {
    // `WNode` is `repr(C, align(64))` and starts with its six rows of eight floats.
    let rows = n.b.as_ptr().cast::<f32>();
    // SAFETY (caller): AVX is available. Every offset is a row start (`row * 8`, row < 6):
    // 32-byte aligned and inside the node's 48 box floats.
    unsafe {
        let row = |off: usize| _mm256_load_ps(rows.add(off));
        let near = |a: usize| _mm256_mul_ps(_mm256_sub_ps(row(r.near[a]), r.org[a]), r.inv[a]);
        let far = |a: usize| _mm256_mul_ps(_mm256_sub_ps(row(r.far[a]), r.org[a]), r.inv_far[a]);
        let tn = _mm256_max_ps(_mm256_max_ps(near(0), near(1)), _mm256_max_ps(near(2), r.tmin));
        let tf = _mm256_min_ps(_mm256_min_ps(far(0), far(1)), _mm256_min_ps(far(2), _mm256_set1_ps(tmax)));
        (tn, tf)
    }
}

/// The eight entry distances as an array.
///
/// # Safety
/// The CPU must support AVX.
#[inline(always)]
unsafe fn distances(tn: __m256) -> [f32; W] {
    let mut out = [0.0f32; W];
    // SAFETY (caller): AVX is available; the store writes the local array.
    unsafe { _mm256_storeu_ps(out.as_mut_ptr(), tn) };
    out
}

/// AVX2: the eight slots in one register, the hit mask by `movemask`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Avx2;

impl Kernel for Avx2 {
    type Ray = SlabRay8;

    #[inline(always)]
    unsafe fn prep(r: &RayPrep) -> SlabRay8 {
        // SAFETY (caller): AVX2 implies AVX.
        unsafe { prep8(r) }
    }

    #[inline(always)]
    unsafe fn test(n: &WNode, r: &SlabRay8, tmax: f32) -> (u32, [f32; W]) {
        // SAFETY (caller): AVX2 is available.
        unsafe {
            let (tn, tf) = slabs8(n, r, tmax);
            (_mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(tn, tf)) as u32, distances(tn))
        }
    }
}

/// AVX-512 (VL): the same lanes, compared straight into a mask register.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Avx512;

impl Kernel for Avx512 {
    type Ray = SlabRay8;

    #[inline(always)]
    unsafe fn prep(r: &RayPrep) -> SlabRay8 {
        // SAFETY (caller): AVX-512 implies AVX.
        unsafe { prep8(r) }
    }

    #[inline(always)]
    unsafe fn test(n: &WNode, r: &SlabRay8, tmax: f32) -> (u32, [f32; W]) {
        // SAFETY (caller): AVX-512 F and VL are available.
        unsafe {
            let (tn, tf) = slabs8(n, r, tmax);
            (u32::from(_mm256_cmp_ps_mask::<_CMP_LE_OQ>(tn, tf)), distances(tn))
        }
    }
}
