//! Leaf packets of four triangles (SoA) and the 4-wide watertight test.
//!
//! Every triangle test in the crate, scalar or not, runs this same lane-wise arithmetic, so a
//! triangle's `t, u, v` do not depend on which packet or lane it sits in: refitted and rebuilt
//! trees, and brute force, agree bit for bit.

use crate::prep::RayPrep;
use crate::Aabb;
use glam::{Vec3, Vec4};

/// Lane id of an unused lane.
pub(crate) const NO_PRIM: u32 = u32::MAX;

/// Four triangles: `v[vertex][axis]` holds that coordinate of each lane's vertex, `ids` the
/// caller's triangle index per lane ([`NO_PRIM`] for padding).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub(crate) struct Tri4 {
    pub v: [[Vec4; 3]; 3],
    pub ids: [u32; 4],
}

const _: () = assert!(std::mem::size_of::<Tri4>() == 160);

impl Tri4 {
    /// A packet of padding lanes.
    pub fn empty() -> Self {
        Self { v: [[Vec4::ZERO; 3]; 3], ids: [NO_PRIM; 4] }
    }

    /// Stores triangle `id` with vertices `t` in `lane`.
    #[inline]
    pub fn set(&mut self, lane: usize, t: [Vec3; 3], id: u32) {
        for (vert, p) in t.iter().enumerate() {
            for axis in 0..3 {
                self.v[vert][axis][lane] = p[axis];
            }
        }
        self.ids[lane] = id;
    }

    /// The vertices of `lane`.
    #[inline]
    pub fn get(&self, lane: usize) -> [Vec3; 3] {
        std::array::from_fn(|k| Vec3::new(self.v[k][0][lane], self.v[k][1][lane], self.v[k][2][lane]))
    }

    /// Bit `i` set when lane `i` holds a triangle.
    #[inline(always)]
    pub fn valid(&self) -> u32 {
        (self.ids[0] != NO_PRIM) as u32
            | ((self.ids[1] != NO_PRIM) as u32) << 1
            | ((self.ids[2] != NO_PRIM) as u32) << 2
            | ((self.ids[3] != NO_PRIM) as u32) << 3
    }

    /// Box of the used lanes: per axis the lane-wise minimum and maximum over the three
    /// vertices, padding lanes masked out (exact: the same box as growing by each vertex).
    #[inline]
    pub fn bounds(&self) -> Aabb {
        let valid = glam::BVec4A::new(
            self.ids[0] != NO_PRIM,
            self.ids[1] != NO_PRIM,
            self.ids[2] != NO_PRIM,
            self.ids[3] != NO_PRIM,
        );
        if !valid.any() {
            return Aabb::EMPTY;
        }
        let (inf, ninf) = (Vec4::INFINITY, Vec4::NEG_INFINITY);
        let axis = |a: usize| {
            let (mut lo, mut hi) = (inf, ninf);
            for k in 0..3 {
                lo = lo.min(Vec4::select(valid, self.v[k][a], inf));
                hi = hi.max(Vec4::select(valid, self.v[k][a], ninf));
            }
            (lo.min_element(), hi.max_element())
        };
        let ((x0, x1), (y0, y1), (z0, z1)) = (axis(0), axis(1), axis(2));
        Aabb::new(Vec3::new(x0, y0, z0), Vec3::new(x1, y1, z1))
    }

    /// Moves every lane's triangle to its vertices in `positions` (`idx[lane]`, the lane's
    /// vertex indices) and returns the packet's box: the same box [`Tri4::bounds`] gives
    /// afterwards, made from the gathered vertices instead of a second pass. Padding lanes
    /// (and lanes past `idx`) get zeros and stay out of the box; an index past `positions`
    /// reads as the origin.
    #[inline(always)]
    pub fn move_to(&mut self, positions: &[Vec3], idx: &[[u32; 3]]) -> Aabb {
        let (mut lo, mut hi) = (glam::Vec3A::INFINITY, glam::Vec3A::NEG_INFINITY);
        for lane in 0..4 {
            let id = self.ids[lane];
            let t = match idx.get(lane).filter(|_| id != NO_PRIM) {
                Some(ix) => ix.map(|i| positions.get(i as usize).copied().unwrap_or(Vec3::ZERO)),
                None => [Vec3::ZERO; 3],
            };
            if id != NO_PRIM && lane < idx.len() {
                for v in t {
                    (lo, hi) = (lo.min(v.into()), hi.max(v.into()));
                }
            }
            self.set(lane, t, id);
        }
        if lo.x > hi.x {
            return Aabb::EMPTY;
        }
        Aabb::new(lo.into(), hi.into())
    }
}

/// Result of a packet test: lanes hit (bit mask) and their `t, u, v`.
pub(crate) struct Hit4 {
    pub mask: u32,
    pub t: [f32; 4],
    pub u: [f32; 4],
    pub v: [f32; 4],
}

impl Hit4 {
    /// No lane hit.
    pub const MISS: Hit4 = Hit4 { mask: 0, t: [0.0; 4], u: [0.0; 4], v: [0.0; 4] };
}

/// Sheared 2D position of one vertex per lane, and its scaled z.
#[inline(always)]
fn shear(r: &RayPrep, v: &[Vec4; 3]) -> (Vec4, Vec4, Vec4) {
    let [kx, ky, kz] = r.k;
    let x = v[kx] - r.org4[0];
    let y = v[ky] - r.org4[1];
    let z = v[kz] - r.org4[2];
    (x - r.shear4[0] * z, y - r.shear4[1] * z, r.shear4[2] * z)
}

/// `ax * by - ay * bx` per lane.
#[inline(always)]
fn edge(ax: Vec4, ay: Vec4, bx: Vec4, by: Vec4) -> Vec4 {
    ax * by - ay * bx
}

/// [`edge`] with lanes that rounded to exactly 0 redone in f64 (exact sign).
#[cold]
#[inline(never)]
fn edge_exact(e: Vec4, ax: Vec4, ay: Vec4, bx: Vec4, by: Vec4) -> Vec4 {
    {
        let mut out = e.to_array();
        for (l, o) in out.iter_mut().enumerate() {
            if *o == 0.0 {
                let p = f64::from(ax[l]) * f64::from(by[l]) - f64::from(ay[l]) * f64::from(bx[l]);
                *o = p as f32;
            }
        }
        Vec4::from_array(out)
    }
}

/// Watertight test (Woop, Benthin, Wald 2013) of the ray against the packet's used lanes;
/// hits have a finite `t` in `[r.tmin, tmax]`.
#[inline(always)]
pub(crate) fn watertight4(r: &RayPrep, p: &Tri4, tmax: f32) -> Hit4 {
    let (ax, ay, az) = shear(r, &p.v[0]);
    let (bx, by, bz) = shear(r, &p.v[1]);
    let (cx, cy, cz) = shear(r, &p.v[2]);
    let valid = p.valid();
    let (mut u, mut v, mut w) = (edge(cx, cy, bx, by), edge(ax, ay, cx, cy), edge(bx, by, ax, ay));
    // Padding lanes are all-zero triangles (edges exactly 0): only used lanes take the slow path.
    let z = Vec4::ZERO;
    if (u.cmpeq(z) | v.cmpeq(z) | w.cmpeq(z)).bitmask() & valid != 0 {
        u = edge_exact(u, cx, cy, bx, by);
        v = edge_exact(v, ax, ay, cx, cy);
        w = edge_exact(w, bx, by, ax, ay);
    }
    let neg = u.cmplt(z) | v.cmplt(z) | w.cmplt(z);
    let pos = u.cmpgt(z) | v.cmpgt(z) | w.cmpgt(z);
    let det = u + v + w;
    let mut mask = !(neg & pos).bitmask() & !det.cmpeq(z).bitmask() & valid;
    if mask == 0 {
        return Hit4::MISS;
    }
    let tt = u * az + v * bz + w * cz;
    let rcp = Vec4::ONE / det;
    let t = tt * rcp;
    // A finite `t` only: with coordinates near f32::MAX the products overflow, and a ray whose
    // tmin is -inf would otherwise take a hit at t = -inf (found by the bvh fuzzer).
    mask &= (t.cmpge(Vec4::splat(r.tmin)) & t.cmple(Vec4::splat(tmax)) & t.is_finite_mask()).bitmask();
    Hit4 { mask, t: t.to_array(), u: (v * rcp).to_array(), v: (w * rcp).to_array() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Ray;

    #[test]
    fn lanes_are_independent_of_position() {
        let t = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.1, 0.0), Vec3::new(0.2, 1.0, 0.3)];
        let r = RayPrep::new(&Ray::new(Vec3::new(0.3, 0.3, 2.0), Vec3::new(0.01, -0.02, -1.0)));
        let mut first = None;
        for lane in 0..4 {
            let mut p = Tri4::empty();
            p.set(lane, t, 7);
            let h = watertight4(&r, &p, f32::INFINITY);
            assert_eq!(h.mask, 1 << lane);
            let got = (h.t[lane].to_bits(), h.u[lane].to_bits(), h.v[lane].to_bits());
            assert_eq!(*first.get_or_insert(got), got);
        }
    }

    #[test]
    fn padding_lanes_never_hit_and_bounds_skip_them() {
        let p = Tri4::empty();
        let r = RayPrep::new(&Ray::new(Vec3::new(0.0, 0.0, 1.0), Vec3::NEG_Z));
        assert_eq!(watertight4(&r, &p, f32::INFINITY).mask, 0);
        assert!(p.bounds().is_empty());
        let mut q = Tri4::empty();
        q.set(2, [Vec3::ZERO, Vec3::X, Vec3::Y], 0);
        assert_eq!(q.bounds(), Aabb::new(Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0)));
        assert_eq!(q.valid(), 0b100);
        assert_eq!(q.get(2)[1], Vec3::X);
    }

    /// `move_to` stores every lane's gathered triangle and returns the box `bounds` gives
    /// afterwards, with padding lanes left out.
    #[test]
    fn move_to_returns_the_packets_bounds() {
        let positions: Vec<Vec3> =
            (0..12).map(|i| Vec3::new(i as f32 - 4.0, (i * i) as f32 * 0.1, -(i as f32))).collect();
        let mut p = Tri4::empty();
        p.ids = [5, NO_PRIM, 2, 1];
        let idx = [[0, 1, 2], [3, 4, 5], [8, 7, 6], [9, 10, 11]];
        let b = p.move_to(&positions, &idx);
        assert_eq!(b, p.bounds());
        assert_eq!(p.get(0), [positions[0], positions[1], positions[2]]);
        assert_eq!(p.get(1), [Vec3::ZERO; 3], "padding lane");
        assert_eq!(p.get(2), [positions[8], positions[7], positions[6]]);
        let want = [0, 1, 2, 6, 7, 8, 9, 10, 11].iter().fold(Aabb::EMPTY, |a, &i| a.grow(positions[i]));
        assert_eq!(b, want);
        assert!(Tri4::empty().move_to(&positions, &idx).is_empty());
    }
}
