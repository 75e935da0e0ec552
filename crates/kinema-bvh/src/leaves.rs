//! Leaf tests of a BLAS: triangles (two tests, exact or 16-bit vertices) and spheres.

use crate::moller4::moller4;
use crate::prep::RayPrep;
use crate::quant::{GridLanes, Tri4Q};
use crate::ray::StatsSink;
use crate::slab::Kernel;
use crate::sphere::{sphere_t, sphere_uv};
use crate::traverse::Leaves;
use crate::tri4::{watertight4, Hit4, Tri4};
use crate::Hit;
use glam::Vec4;

/// Triangle packets in BVH order; `WT` picks the watertight test over Möller–Trumbore.
pub(crate) struct TriLeaves<'a, const WT: bool> {
    pub packets: &'a [Tri4],
    pub inst: u32,
}

/// Triangle packets at 16-bit precision in BVH order, on the grid `grid`; each packet is
/// dequantized and then tested as [`TriLeaves`] tests an exact one.
pub(crate) struct QuantTriLeaves<'a, const WT: bool> {
    pub packets: &'a [Tri4Q],
    pub grid: GridLanes,
    pub inst: u32,
}

/// Spheres `(centre, radius)` in BVH order.
pub(crate) struct SphereLeaves<'a> {
    pub spheres: &'a [Vec4],
    pub ids: &'a [u32],
    pub inst: u32,
}

#[inline(always)]
fn record(t: (f32, f32, f32), prim: u32, inst: u32, hit: &mut Hit) -> bool {
    if Hit::closer_than(t.0, inst, prim, hit) {
        *hit = Hit { t: t.0, u: t.1, v: t.2, prim, inst };
        true
    } else {
        false
    }
}

/// The lanes of packet `p` hit within `[tmin, tmax]`, by the watertight test when `WT`.
#[inline(always)]
fn test_packet<const WT: bool>(p: &Tri4, r: &RayPrep, tmax: f32) -> Hit4 {
    if WT {
        watertight4(r, p, tmax)
    } else {
        moller4(r, p, tmax)
    }
}

/// Records the closest of packet `p`'s hits `h` into `hit`; true when it changed.
#[inline(always)]
fn record_closest(h: &Hit4, p: &Tri4, inst: u32, hit: &mut Hit) -> bool {
    let mut found = false;
    let mut m = h.mask;
    while m != 0 {
        let l = m.trailing_zeros() as usize;
        m &= m - 1;
        found |= record((h.t[l], h.u[l], h.v[l]), p.ids[l], inst, hit);
    }
    found
}

impl<const WT: bool> Leaves for QuantTriLeaves<'_, WT> {
    #[inline(always)]
    unsafe fn closest<S: StatsSink, I: Kernel>(
        &self,
        i: usize,
        r: &RayPrep,
        tmax: f32,
        hit: &mut Hit,
        s: &mut S,
    ) -> bool {
        let p = self.packets[i].dequantize(&self.grid);
        s.prims(p.valid().count_ones());
        record_closest(&test_packet::<WT>(&p, r, tmax), &p, self.inst, hit)
    }

    #[inline(always)]
    unsafe fn any<S: StatsSink, I: Kernel>(&self, i: usize, r: &RayPrep, tmax: f32, s: &mut S) -> bool {
        let p = self.packets[i].dequantize(&self.grid);
        s.prims(p.valid().count_ones());
        test_packet::<WT>(&p, r, tmax).mask != 0
    }
}

impl<const WT: bool> Leaves for TriLeaves<'_, WT> {
    #[inline(always)]
    unsafe fn closest<S: StatsSink, I: Kernel>(
        &self,
        i: usize,
        r: &RayPrep,
        tmax: f32,
        hit: &mut Hit,
        s: &mut S,
    ) -> bool {
        let p = &self.packets[i];
        s.prims(p.valid().count_ones());
        record_closest(&test_packet::<WT>(p, r, tmax), p, self.inst, hit)
    }

    #[inline(always)]
    unsafe fn any<S: StatsSink, I: Kernel>(&self, i: usize, r: &RayPrep, tmax: f32, s: &mut S) -> bool {
        let p = &self.packets[i];
        s.prims(p.valid().count_ones());
        test_packet::<WT>(p, r, tmax).mask != 0
    }
}

impl Leaves for SphereLeaves<'_> {
    #[inline(always)]
    unsafe fn closest<S: StatsSink, I: Kernel>(
        &self,
        i: usize,
        r: &RayPrep,
        tmax: f32,
        hit: &mut Hit,
        s: &mut S,
    ) -> bool {
        s.prims(1);
        let Some(t) = sphere_t(r, self.spheres[i], tmax) else { return false };
        let prim = self.ids[i];
        if !Hit::closer_than(t, self.inst, prim, hit) {
            return false;
        }
        let (u, v) = sphere_uv(r, self.spheres[i], t);
        *hit = Hit { t, u, v, prim, inst: self.inst };
        true
    }

    #[inline(always)]
    unsafe fn any<S: StatsSink, I: Kernel>(&self, i: usize, r: &RayPrep, tmax: f32, s: &mut S) -> bool {
        s.prims(1);
        sphere_t(r, self.spheres[i], tmax).is_some()
    }
}
