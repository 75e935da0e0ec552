//! Ray queries on a BLAS.

use crate::leaves::{QuantTriLeaves, SphereLeaves, TriLeaves};
use crate::prep::RayPrep;
use crate::quant::GridLanes;
use crate::ray::{NoStats, StatsSink};
use crate::slab::Kernel;
use crate::traverse::{any, any_isa, closest, closest_isa};
use crate::{blas::Prims, Blas, Hit, Ray, TraversalStats, TriangleTest};

/// Runs `$body` with `$nodes` bound to the BLAS's traced nodes and `$leaves` to its leaf
/// tests (triangles under `$test`, exact or 16-bit, or spheres) reporting instance `$inst`: one
/// body, five leaf types, each its own monomorphised traversal.
macro_rules! on_leaves {
    ($blas:expr, $inst:expr, $test:expr, |$nodes:ident, $leaves:ident| $body:expr) => {{
        let blas: &Blas = $blas;
        let (inst, $nodes) = ($inst, &blas.wide.nodes[..]);
        match (&blas.prims, $test) {
            (Prims::Triangles { quant: Some(q), .. }, TriangleTest::Watertight) => {
                let $leaves = &QuantTriLeaves::<true> { packets: &q.packets, grid: GridLanes::from(&q.grid), inst };
                $body
            }
            (Prims::Triangles { quant: Some(q), .. }, TriangleTest::MollerTrumbore) => {
                let $leaves = &QuantTriLeaves::<false> { packets: &q.packets, grid: GridLanes::from(&q.grid), inst };
                $body
            }
            (Prims::Triangles { packets, .. }, TriangleTest::Watertight) => {
                let $leaves = &TriLeaves::<true> { packets, inst };
                $body
            }
            (Prims::Triangles { packets, .. }, TriangleTest::MollerTrumbore) => {
                let $leaves = &TriLeaves::<false> { packets, inst };
                $body
            }
            (Prims::Spheres(spheres), _) => {
                let $leaves = &SphereLeaves { spheres, ids: &blas.prim_ids, inst };
                $body
            }
        }
    }};
}

impl Blas {
    /// Closest hit of `ray` within `[ray.tmin, min(ray.tmax, hit.t)]`; updates `hit` (with
    /// `inst = 0` and `prim` in the caller's order) and returns true when it found a closer
    /// one. Ties in `t` go to the smaller primitive index. An empty BLAS never hits.
    #[inline]
    pub fn intersect(&self, ray: &Ray, hit: &mut Hit, test: TriangleTest) -> bool {
        self.closest_prep(&RayPrep::new(ray), ray.tmax, 0, hit, test, &mut NoStats)
    }

    /// [`Blas::intersect`] that also counts nodes visited and primitives tested into `stats`
    /// (and one ray).
    pub fn intersect_counted(&self, ray: &Ray, hit: &mut Hit, test: TriangleTest, stats: &mut TraversalStats) -> bool {
        stats.rays += 1;
        self.closest_prep(&RayPrep::new(ray), ray.tmax, 0, hit, test, stats)
    }

    /// True when anything is hit within `[ray.tmin, ray.tmax]` (stops at the first hit).
    #[inline]
    pub fn occluded(&self, ray: &Ray, test: TriangleTest) -> bool {
        self.any_prep(&RayPrep::new(ray), ray.tmax, test, &mut NoStats)
    }

    /// [`Blas::occluded`] with counters.
    pub fn occluded_counted(&self, ray: &Ray, test: TriangleTest, stats: &mut TraversalStats) -> bool {
        stats.rays += 1;
        self.any_prep(&RayPrep::new(ray), ray.tmax, test, stats)
    }

    #[inline(always)]
    pub(crate) fn closest_prep<S: StatsSink>(
        &self,
        r: &RayPrep,
        tmax: f32,
        inst: u32,
        hit: &mut Hit,
        test: TriangleTest,
        s: &mut S,
    ) -> bool {
        on_leaves!(self, inst, test, |nodes, leaves| closest(nodes, leaves, r, tmax, hit, s))
    }

    #[inline(always)]
    pub(crate) fn any_prep<S: StatsSink>(&self, r: &RayPrep, tmax: f32, test: TriangleTest, s: &mut S) -> bool {
        on_leaves!(self, 0, test, |nodes, leaves| any(nodes, leaves, r, tmax, s))
    }

    /// [`Blas::closest_prep`] on kernel path `I` (a TLAS leaf, already inside `I`'s function).
    ///
    /// # Safety
    /// The CPU must support `I`.
    #[inline(always)]
    pub(crate) unsafe fn closest_on<S: StatsSink, I: Kernel>(
        &self,
        r: &RayPrep,
        tmax: f32,
        inst: u32,
        hit: &mut Hit,
        test: TriangleTest,
        s: &mut S,
    ) -> bool {
        // SAFETY (caller): the CPU supports `I`.
        on_leaves!(self, inst, test, |nodes, leaves| unsafe { closest_isa::<_, S, I>(nodes, leaves, r, tmax, hit, s) })
    }

    /// [`Blas::any_prep`] on kernel path `I`.
    ///
    /// # Safety
    /// The CPU must support `I`.
    #[inline(always)]
    pub(crate) unsafe fn any_on<S: StatsSink, I: Kernel>(
        &self,
        r: &RayPrep,
        tmax: f32,
        test: TriangleTest,
        s: &mut S,
    ) -> bool {
        // SAFETY (caller): the CPU supports `I`.
        on_leaves!(self, 0, test, |nodes, leaves| unsafe { any_isa::<_, S, I>(nodes, leaves, r, tmax, s) })
    }
}
