//! Rays, hit records and traversal counters.

use glam::Vec3;

/// A ray `origin + t * dir` for `t` in `[tmin, tmax]`. `dir` need not be normalised; `t` is
/// then in units of `|dir|`. Zero direction components are allowed (axis-parallel rays).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start point.
    pub origin: Vec3,
    /// Direction (any non-zero length).
    pub dir: Vec3,
    /// Smallest accepted `t` (inclusive).
    pub tmin: f32,
    /// Largest accepted `t` (inclusive); may be `f32::INFINITY`.
    pub tmax: f32,
}

impl Ray {
    /// A ray with `tmin = 0` and `tmax = INFINITY`.
    #[inline]
    #[must_use]
    pub fn new(origin: Vec3, dir: Vec3) -> Self {
        Self { origin, dir, tmin: 0.0, tmax: f32::INFINITY }
    }

    /// A ray over `[tmin, tmax]`.
    #[inline]
    #[must_use]
    pub fn with_range(origin: Vec3, dir: Vec3, tmin: f32, tmax: f32) -> Self {
        Self { origin, dir, tmin, tmax }
    }

    /// The point at parameter `t`.
    #[inline]
    #[must_use]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }
}

/// The closest hit found so far: 20 bytes, no shading data.
///
/// For triangles `u`, `v` are barycentrics: `point = (1-u-v)*v0 + u*v1 + v*v2`, with the
/// vertices in the order of the caller's index buffer. For spheres `u` is the azimuth
/// `atan2(y, x) / 2pi` in `[0, 1)` and `v` the polar angle `acos(z / r) / pi` in `[0, 1]`, both
/// about the sphere's centre in object space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit; `INFINITY` for no hit.
    pub t: f32,
    /// First barycentric / spherical coordinate.
    pub u: f32,
    /// Second barycentric / spherical coordinate.
    pub v: f32,
    /// Primitive index in the caller's original order; `u32::MAX` for no hit.
    pub prim: u32,
    /// Instance index (0 for a BLAS traced directly); `u32::MAX` for no hit.
    pub inst: u32,
}

impl Default for Hit {
    fn default() -> Self {
        Self::NONE
    }
}

impl Hit {
    /// No hit: `t = INFINITY`, `prim = inst = u32::MAX`.
    pub const NONE: Hit = Hit { t: f32::INFINITY, u: 0.0, v: 0.0, prim: u32::MAX, inst: u32::MAX };

    /// True when this records a hit.
    #[inline]
    #[must_use]
    pub fn is_hit(&self) -> bool {
        self.prim != u32::MAX
    }

    /// The deterministic closest-hit order: smaller `t` wins; an exact tie goes to the smaller
    /// `(inst, prim)`.
    #[inline]
    #[must_use]
    pub fn closer_than(t: f32, inst: u32, prim: u32, other: &Hit) -> bool {
        t < other.t || (t == other.t && (inst, prim) < (other.inst, other.prim))
    }
}

/// Per-ray work counters, summed over the rays traced with the `_counted` queries.
#[derive(Default, Clone, Copy, Debug, PartialEq, Eq)]
pub struct TraversalStats {
    /// Wide nodes whose child boxes were tested.
    pub nodes_visited: u64,
    /// Primitive intersection tests.
    pub prims_tested: u64,
    /// Rays traced.
    pub rays: u64,
}

impl TraversalStats {
    /// Mean nodes visited per ray (0 without rays).
    #[must_use]
    pub fn nodes_per_ray(&self) -> f64 {
        self.nodes_visited as f64 / self.rays.max(1) as f64
    }

    /// Mean primitive tests per ray (0 without rays).
    #[must_use]
    pub fn prims_per_ray(&self) -> f64 {
        self.prims_tested as f64 / self.rays.max(1) as f64
    }
}

/// Where traversal counts its work: a no-op for the plain queries, so counting costs nothing
/// when off.
pub(crate) trait StatsSink {
    fn node(&mut self);
    fn prims(&mut self, n: u32);
    /// The traversal enters BLAS `blas` under a TLAS leaf (counts go to it until `leave`).
    #[inline(always)]
    fn enter(&mut self, _blas: u32) {}
    /// The traversal is back in the TLAS.
    #[inline(always)]
    fn leave(&mut self) {}
}

/// Counts per BLAS: `stats[b]` for the work inside BLAS `b`, `stats[len - 1]` (one past the
/// BLASes) for the TLAS's own nodes. A BLAS index past the slice counts as TLAS work.
pub(crate) struct PerBlas<'a> {
    pub stats: &'a mut [TraversalStats],
    pub current: usize,
}

impl PerBlas<'_> {
    #[inline(always)]
    fn slot(&mut self) -> Option<&mut TraversalStats> {
        let last = self.stats.len().checked_sub(1)?;
        self.stats.get_mut(self.current.min(last))
    }
}

impl StatsSink for PerBlas<'_> {
    #[inline(always)]
    fn node(&mut self) {
        if let Some(s) = self.slot() {
            s.nodes_visited += 1;
        }
    }
    #[inline(always)]
    fn prims(&mut self, n: u32) {
        if let Some(s) = self.slot() {
            s.prims_tested += u64::from(n);
        }
    }
    #[inline(always)]
    fn enter(&mut self, blas: u32) {
        self.current = blas as usize;
    }
    #[inline(always)]
    fn leave(&mut self) {
        self.current = usize::MAX;
    }
}

/// The counter that counts nothing.
pub(crate) struct NoStats;

impl StatsSink for NoStats {
    #[inline(always)]
    fn node(&mut self) {}
    #[inline(always)]
    fn prims(&mut self, _n: u32) {}
}

impl StatsSink for TraversalStats {
    #[inline(always)]
    fn node(&mut self) {
        self.nodes_visited += 1;
    }
    #[inline(always)]
    fn prims(&mut self, n: u32) {
        self.prims_tested += u64::from(n);
    }
}
