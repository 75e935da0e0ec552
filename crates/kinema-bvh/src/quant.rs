//! BLAS vertices at reduced precision ([`VertexPrecision::Grid16`]): every vertex snapped to a
//! 16-bit grid over the box of the positions given, and the traversal's leaves stored as
//! 16-bit grid coordinates.
//!
//! The `f32` packets keep the snapped positions (every update strategy works on them as on
//! exact ones); [`QuantTris::packets`] is the traversal's copy, rewritten after each build or
//! update from the per-vertex grid coordinates. A grid coordinate `q` stands for
//! `q * step + origin`, one `f32` multiply and one add (never fused), the same operations in
//! the snapping and in the leaf test, so the traced triangles are the snapped ones bit for bit.

use crate::tri4::{Tri4, NO_PRIM};
use crate::{Aabb, BuildConfig, VertexPrecision};
use glam::{Vec3, Vec4};
use rayon::prelude::*;

/// The largest grid coordinate: a grid has `GRID_MAX + 1` points per axis.
const GRID_MAX: f32 = 65535.0;

/// A 16-bit grid: point `q` (per axis 0..=65535) is at `q * step + origin`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct VertexGrid {
    /// The box's minimum corner, object units.
    pub origin: Vec3,
    /// The distance between grid points per axis (the box's extent / 65535; 0 on a flat axis).
    pub step: Vec3,
    /// `1 / step` per axis (0 on a flat axis).
    pub inv_step: Vec3,
}

impl VertexGrid {
    /// The grid over the box of `positions`; `None` for no positions or a box whose extent
    /// (or last grid point) overflows `f32`. The positions must be finite.
    #[must_use]
    pub fn over(positions: &[Vec3]) -> Option<VertexGrid> {
        let Aabb { min: lo, max: hi } = Aabb::from_points(positions);
        let step = (hi - lo) / GRID_MAX;
        let inv_step = Vec3::select(step.cmpgt(Vec3::ZERO), step.recip(), Vec3::ZERO);
        let grid = VertexGrid { origin: lo, step, inv_step };
        let last = grid.point([u16::MAX; 3]);
        (lo.cmple(hi).all() && step.is_finite() && last.is_finite()).then_some(grid)
    }

    /// The grid coordinates of the point nearest `p` (clamped to the grid).
    #[inline]
    #[must_use]
    pub fn coords(&self, p: Vec3) -> [u16; 3] {
        // Rounded half up by the cast, which also clamps to 0..=65535 (and turns NaN into 0).
        let s = (p - self.origin) * self.inv_step + Vec3::splat(0.5);
        [s.x as u16, s.y as u16, s.z as u16]
    }

    /// The position of grid point `q`.
    #[inline]
    #[must_use]
    pub fn point(&self, q: [u16; 3]) -> Vec3 {
        Vec3::new(f32::from(q[0]), f32::from(q[1]), f32::from(q[2])) * self.step + self.origin
    }
}

/// Four triangles as 16-bit grid coordinates: `q[vertex * 3 + axis][lane]` (the layout of
/// [`Tri4::v`]), and the caller's triangle index per lane ([`NO_PRIM`] for padding, whose
/// coordinates are 0).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub(crate) struct Tri4Q {
    pub q: [[u16; 4]; ROWS],
    pub ids: [u32; 4],
}

impl Tri4Q {
    /// A packet of padding lanes.
    pub const EMPTY: Tri4Q = Tri4Q { q: [[0; 4]; ROWS], ids: [NO_PRIM; 4] };

    /// Stores grid vertices `t` of triangle `id` in `lane`.
    #[inline(always)]
    pub fn set(&mut self, lane: usize, t: [[u16; 3]; 3], id: u32) {
        for (v, q) in t.iter().enumerate() {
            for (a, &c) in q.iter().enumerate() {
                self.q[v * 3 + a][lane] = c;
            }
        }
        self.ids[lane] = id;
    }
}

/// Four 16-bit lanes as `f32` (exact: every `u16` is an `f32`).
#[inline(always)]
fn lanes_f32(q: &[u16; 4]) -> Vec4 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_cvtepi32_ps, _mm_loadl_epi64, _mm_setzero_si128, _mm_unpacklo_epi16};
        // SAFETY: SSE2 is part of x86-64; the load reads the 8 bytes of `q`.
        unsafe {
            let v = _mm_loadl_epi64(q.as_ptr().cast());
            Vec4::from(_mm_cvtepi32_ps(_mm_unpacklo_epi16(v, _mm_setzero_si128())))
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    Vec4::new(f32::from(q[0]), f32::from(q[1]), f32::from(q[2]), f32::from(q[3]))
}

const _: () = assert!(std::mem::size_of::<Tri4Q>() == 88);

/// Rows of four lanes per packet: 3 vertices x 3 axes.
const ROWS: usize = 9;

impl Tri4Q {
    /// The packet in `f32`: lane-wise `q * step + origin`, row by row. Padding lanes become
    /// the grid's origin (an exact packet has zeros there); no test reads them.
    #[inline(always)]
    pub fn dequantize(&self, g: &GridLanes) -> Tri4 {
        let row = |v: usize, a: usize| lanes_f32(&self.q[v * 3 + a]) * g.step[a] + g.origin[a];
        Tri4 { v: std::array::from_fn(|v| std::array::from_fn(|a| row(v, a))), ids: self.ids }
    }

    /// True when every used lane of this packet stands for the same triangle as `p`'s, bit
    /// for bit, and both have the same ids.
    pub fn stands_for(&self, p: &Tri4, g: &GridLanes) -> bool {
        let d = self.dequantize(g);
        d.ids == p.ids
            && (0..4).filter(|&l| p.ids[l] != NO_PRIM).all(|l| {
                let (a, b) = (d.get(l), p.get(l));
                (0..3).all(|k| a[k].to_array().map(f32::to_bits) == b[k].to_array().map(f32::to_bits))
            })
    }
}

/// A grid's origin and step per axis, each splatted over four lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct GridLanes {
    pub origin: [Vec4; 3],
    pub step: [Vec4; 3],
}

impl From<&VertexGrid> for GridLanes {
    fn from(g: &VertexGrid) -> Self {
        let splat = |v: Vec3| [Vec4::splat(v.x), Vec4::splat(v.y), Vec4::splat(v.z)];
        GridLanes { origin: splat(g.origin), step: splat(g.step) }
    }
}

/// The reduced-precision copy of a triangle BLAS: the grid, each caller vertex's grid
/// coordinates, and the packets the traversal reads (in the same slots as the `f32` ones).
#[derive(Clone, Debug)]
pub(crate) struct QuantTris {
    pub grid: VertexGrid,
    pub vertex_q: Vec<[u16; 3]>,
    pub packets: Vec<Tri4Q>,
}

impl QuantTris {
    /// Heap bytes (capacity not counted).
    pub fn bytes(&self) -> usize {
        std::mem::size_of_val(&self.vertex_q[..]) + std::mem::size_of_val(&self.packets[..])
    }
}

/// Positions snapped to a grid over them, with their grid coordinates.
pub(crate) struct Snapped {
    pub grid: VertexGrid,
    pub vertex_q: Vec<[u16; 3]>,
    pub positions: Vec<Vec3>,
}

/// `positions` (finite) snapped to the grid over them when `config` asks for
/// [`VertexPrecision::Grid16`]; `None` for exact storage (asked for, or the fallback).
pub(crate) fn snap_for(config: &BuildConfig, positions: &[Vec3], par: bool) -> Option<Snapped> {
    if config.vertices != VertexPrecision::Grid16 {
        return None;
    }
    let grid = VertexGrid::over(positions)?;
    let vertex_q: Vec<[u16; 3]> = if par {
        positions.par_iter().map(|&p| grid.coords(p)).collect()
    } else {
        positions.iter().map(|&p| grid.coords(p)).collect()
    };
    let positions = if par {
        vertex_q.par_iter().map(|&q| grid.point(q)).collect()
    } else {
        vertex_q.iter().map(|&q| grid.point(q)).collect()
    };
    Some(Snapped { grid, vertex_q, positions })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_points_round_trip_and_stay_within_half_a_step() {
        let pts = [Vec3::new(-1.0, 2.0, 5.0), Vec3::new(3.0, 2.0, 5.5), Vec3::new(0.123, 2.0, 5.25)];
        let g = VertexGrid::over(&pts).unwrap();
        assert_eq!(g.step.y, 0.0);
        for p in pts {
            let q = g.coords(p);
            let s = g.point(q);
            assert!((s - p).abs().cmple(g.step * 0.5 + Vec3::splat(1e-6)).all(), "{p} -> {s}");
            assert_eq!(g.coords(s), q);
        }
        assert_eq!(g.point(g.coords(pts[0])), pts[0]);
    }

    #[test]
    fn grid_refuses_boxes_that_overflow() {
        assert!(VertexGrid::over(&[]).is_none());
        assert!(VertexGrid::over(&[Vec3::splat(-3e38), Vec3::splat(3e38)]).is_none());
        assert!(VertexGrid::over(&[Vec3::splat(-1e38), Vec3::splat(1e38)]).is_some());
    }

    #[test]
    fn dequantized_packet_matches_the_snapped_vertices() {
        let pts = [Vec3::ZERO, Vec3::new(1.0, 0.5, 0.25), Vec3::new(0.3, 1.0, -2.0), Vec3::new(7.0, -1.0, 0.0)];
        let g = VertexGrid::over(&pts).unwrap();
        let vq: Vec<[u16; 3]> = pts.iter().map(|&p| g.coords(p)).collect();
        let idx = [[0usize, 1, 2], [1, 3, 2], [3, 0, 1]];
        let (mut p, mut q) = (Tri4::empty(), Tri4Q::EMPTY);
        for (lane, t) in idx.iter().enumerate() {
            p.set(lane, t.map(|i| g.point(vq[i])), lane as u32);
            q.set(lane, t.map(|i| vq[i]), lane as u32);
        }
        let lanes = GridLanes::from(&g);
        assert!(q.stands_for(&p, &lanes));
        for lane in 0..3 {
            assert_eq!(q.dequantize(&lanes).get(lane), p.get(lane));
        }
        q.q[5][1] ^= 1;
        assert!(!q.stands_for(&p, &lanes));
    }
}
