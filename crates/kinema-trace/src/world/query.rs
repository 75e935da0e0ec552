//! Ray queries over the whole world: the TLAS, then the infinite planes beside it.

use super::World;
use kinema_bvh::{Hit, Ray, TraversalStats};

/// What a ray hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Target {
    /// Triangle `prim` (the mesh's concatenated triangle index) of TLAS instance `inst`.
    Triangle {
        /// TLAS instance index.
        inst: u32,
        /// Triangle index within the instance's mesh.
        prim: u32,
    },
    /// The scene's analytic sphere of this index.
    Sphere(u32),
    /// The scene's infinite plane of this index.
    Plane(u32),
}

/// The closest hit of a ray: parameter, hit coordinates, and what was hit.
///
/// For triangles `u, v` are barycentrics; for spheres spherical coordinates; for planes 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldHit {
    /// Ray parameter, in units of `|ray.dir|`.
    pub t: f32,
    /// First hit coordinate.
    pub u: f32,
    /// Second hit coordinate.
    pub v: f32,
    /// What was hit.
    pub target: Target,
}

impl World {
    /// Closest hit in `[ray.tmin, ray.tmax]`, or `None`. Ties between a plane and an instance
    /// go to the instance. Surfaces whose material's alpha leaves them out at the hit (glTF
    /// `MASK` below the cutoff; `BLEND` stochastically, see `world/alpha.rs`) are passed. Deterministic: the same world pose gives bit-identical hits
    /// whether its BLASes were refitted or rebuilt.
    #[inline]
    #[must_use]
    pub fn intersect(&self, ray: &Ray) -> Option<WorldHit> {
        let first = self.intersect_all(ray);
        if !self.alpha_tested {
            return first;
        }
        self.first_covered(ray, first, |r| self.intersect_all(r))
    }

    /// The closest hit of any surface, covered by its alpha or not.
    #[inline]
    fn intersect_all(&self, ray: &Ray) -> Option<WorldHit> {
        let mut hit = Hit::NONE;
        self.tlas.intersect(&self.blases, ray, !0, self.config.triangle_test, &mut hit);
        self.finish(ray, &hit)
    }

    /// [`World::intersect`], counting TLAS and BLAS nodes and primitives into `stats` (planes
    /// are not counted).
    #[must_use]
    pub fn intersect_counted(&self, ray: &Ray, stats: &mut TraversalStats) -> Option<WorldHit> {
        let mut query = |r: &Ray| {
            let mut hit = Hit::NONE;
            self.tlas.intersect_counted(&self.blases, r, !0, self.config.triangle_test, &mut hit, stats);
            self.finish(r, &hit)
        };
        let first = query(ray);
        if !self.alpha_tested {
            return first;
        }
        self.first_covered(ray, first, query)
    }

    /// Each BLAS's share of the traversal work of tracing `rays` (closest hits, alpha not
    /// tested), in [`World::blases`] order: its nodes visited plus its packets tested (a
    /// packet of four triangles counted as one node) over the same sum for the whole TLAS,
    /// its own nodes included. All zeros for no rays or an empty world. The `Auto` cost model
    /// charges each BLAS this share of the frame's trace time ([`World::update_traced`]); a
    /// sparse sample of the frame's primary rays is enough (shading, shadow and secondary
    /// rays are not sampled).
    #[must_use]
    pub fn trace_shares(&self, rays: &[Ray]) -> Vec<f64> {
        use rayon::prelude::*;
        let n = self.blases.len();
        let count = |mut acc: Vec<TraversalStats>, r: &Ray| {
            let mut hit = Hit::NONE;
            self.tlas.intersect_per_blas(&self.blases, r, !0, self.config.triangle_test, &mut hit, &mut acc);
            acc
        };
        let add = |mut a: Vec<TraversalStats>, b: Vec<TraversalStats>| {
            for (x, y) in a.iter_mut().zip(b) {
                x.nodes_visited += y.nodes_visited;
                x.prims_tested += y.prims_tested;
                x.rays += y.rays;
            }
            a
        };
        let zero = || vec![TraversalStats::default(); n + 1];
        let stats = rays.par_iter().fold(zero, count).reduce(zero, add);
        let work = |s: &TraversalStats| s.nodes_visited as f64 + s.prims_tested as f64 / 4.0;
        let total: f64 = stats.iter().map(work).sum();
        stats[..n].iter().map(|s| if total > 0.0 { work(s) / total } else { 0.0 }).collect()
    }

    /// True when anything lies in `[ray.tmin, ray.tmax]` (for shadow rays: set `tmax` just
    /// short of the light). Surfaces made transparent by their alpha (`MASK`, `BLEND`) let
    /// the ray through, as in [`World::intersect`].
    #[inline]
    #[must_use]
    pub fn occluded(&self, ray: &Ray) -> bool {
        if self.alpha_tested {
            return self.intersect(ray).is_some();
        }
        self.planes.iter().any(|p| plane_blocks(p, ray))
            || self.tlas.occluded(&self.blases, ray, !0, self.config.triangle_test)
    }

    fn finish(&self, ray: &Ray, hit: &Hit) -> Option<WorldHit> {
        let mut best = if hit.is_hit() { Some(self.target_of(hit)) } else { None };
        let mut best_t = hit.t;
        for (i, p) in self.planes.iter().enumerate() {
            let r = Ray { tmax: ray.tmax.min(best_t), ..*ray };
            // The division-free test first: most rays do not reach a plane before their hit.
            if !plane_blocks(p, &r) {
                continue;
            }
            if let Some(t) = plane_t(p, &r) {
                if t < best_t {
                    best_t = t;
                    best = Some(WorldHit { t, u: 0.0, v: 0.0, target: Target::Plane(i as u32) });
                }
            }
        }
        best
    }

    fn target_of(&self, hit: &Hit) -> WorldHit {
        let slot = self.slots.get(hit.inst as usize);
        let target = match slot.and_then(|s| s.geom) {
            Some(_) => Target::Triangle { inst: hit.inst, prim: hit.prim },
            None => Target::Sphere(hit.prim),
        };
        WorldHit { t: hit.t, u: hit.u, v: hit.v, target }
    }
}

/// True when `ray` meets `plane` within `[tmin, tmax]`: [`plane_t`] without the division
/// (`t = num / denom` is in range exactly when `num` lies between `tmin * denom` and
/// `tmax * denom`, ordered by the sign of `denom`).
#[inline]
fn plane_blocks(plane: &kinema_scene::Plane, ray: &Ray) -> bool {
    let denom = plane.normal.dot(ray.dir);
    let num = plane.offset - plane.normal.dot(ray.origin);
    if denom > 0.0 {
        num >= ray.tmin * denom && num <= ray.tmax * denom
    } else if denom < 0.0 {
        num <= ray.tmin * denom && num >= ray.tmax * denom
    } else {
        false
    }
}

/// Ray parameter of the hit with `plane` in `[tmin, tmax]`; none for a parallel ray.
#[inline]
fn plane_t(plane: &kinema_scene::Plane, ray: &Ray) -> Option<f32> {
    let denom = plane.normal.dot(ray.dir);
    if denom == 0.0 {
        return None;
    }
    let t = (plane.offset - plane.normal.dot(ray.origin)) / denom;
    (t >= ray.tmin && t <= ray.tmax && t.is_finite()).then_some(t)
}
