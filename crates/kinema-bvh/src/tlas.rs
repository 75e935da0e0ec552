//! Top-level BVH over instances of BLASes, rebuilt each frame.

use crate::blas::build_tree;
use crate::prep::RayPrep;
use crate::ray::{NoStats, StatsSink};
use crate::traverse::{any, closest, Leaves};
use crate::wide::Wide;
use crate::{Aabb, Blas, BuildConfig, Builder, Hit, Instance, Ray, TraversalStats, TriangleTest};
use glam::Affine3A;

/// What a TLAS leaf needs of an instance, in TLAS order.
#[derive(Clone, Copy, Debug)]
struct Item {
    object_from_world: Affine3A,
    blas: u32,
    mask: u32,
    inst: u32,
}

/// A top-level BVH: a 8-wide tree over the world boxes of instances. It stores copies of the
/// instances' transforms and BLAS indices, not the BLASes; queries take the BLAS slice.
#[derive(Clone, Debug, Default)]
pub struct Tlas {
    wide: Wide,
    items: Vec<Item>,
    warnings: Vec<String>,
}

/// The TLAS builder settings: binned SAH, one instance per leaf.
fn tlas_config() -> BuildConfig {
    BuildConfig {
        builder: Builder::BinnedSah { bins: 16 },
        max_leaf_size: 1,
        traversal_cost: 1.0,
        intersection_cost: 1.0,
        parallel_threshold: 4096,
    }
}

/// The world box of `inst` (8 transformed corners of its BLAS root), or why it is skipped.
fn world_box(inst: &Instance, blases: &[Blas]) -> Result<Option<Aabb>, String> {
    let Some(blas) = blases.get(inst.blas as usize) else {
        return Err(format!("references BLAS {} of {}", inst.blas, blases.len()));
    };
    let m = inst.world_from_object;
    let det = m.matrix3.determinant();
    if !m.is_finite() || !inst.object_from_world.is_finite() || !det.is_normal() {
        return Err(format!("has a singular or non-finite transform (det = {det})"));
    }
    let b = blas.bounds();
    if b.is_empty() {
        return Ok(None);
    }
    let wb = b.corners().iter().fold(Aabb::EMPTY, |a, &c| a.grow(m.transform_point3(c)));
    if !(wb.min.is_finite() && wb.max.is_finite()) {
        return Err("has a world box that overflows f32".into());
    }
    Ok(Some(wb))
}

impl Tlas {
    /// Builds over `instances` (binned SAH over their world boxes). Instances whose BLAS index
    /// is out of range, or whose transform is singular or non-finite, are skipped and listed in
    /// [`Tlas::warnings`]; instances of empty BLASes are skipped silently. Never panics.
    #[must_use]
    pub fn build(instances: &[Instance], blases: &[Blas]) -> Tlas {
        let mut warnings = Vec::new();
        let mut boxes = Vec::with_capacity(instances.len());
        let mut kept = Vec::with_capacity(instances.len());
        for (i, inst) in instances.iter().enumerate() {
            match world_box(inst, blases) {
                Ok(Some(b)) => {
                    boxes.push(b);
                    kept.push(Item {
                        object_from_world: inst.object_from_world,
                        blas: inst.blas,
                        mask: inst.mask,
                        inst: i as u32,
                    });
                }
                Ok(None) => {}
                Err(why) => warnings.push(format!("instance {i} skipped: {why}")),
            }
        }
        let (wide, order) = build_tree(boxes, &tlas_config());
        let items = order.iter().map(|&k| kept[k as usize]).collect();
        Tlas { wide, items, warnings }
    }

    /// Why instances were skipped at build, one line each.
    #[must_use]
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Number of instances in the tree (after skipping).
    #[must_use]
    pub fn instance_count(&self) -> usize {
        self.items.len()
    }

    /// Number of 8-wide nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.wide.nodes.len()
    }

    /// World box of all instances; [`Aabb::EMPTY`] when none.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.wide.nodes.first().map_or(Aabb::EMPTY, |n| n.bounds())
    }

    /// Closest hit over all instances with `instance.mask & mask != 0`; `hit.inst` is the
    /// instance's index in the slice given to [`Tlas::build`], `hit.prim` the primitive index
    /// in its BLAS. `blases` must be the slice the TLAS was built with (an index past its end
    /// is skipped). Ties go to the smaller `(inst, prim)`.
    #[inline]
    pub fn intersect(&self, blases: &[Blas], ray: &Ray, mask: u32, test: TriangleTest, hit: &mut Hit) -> bool {
        let l = InstLeaves { items: &self.items, blases, mask, test };
        closest(&self.wide.nodes, &l, &RayPrep::new(ray), ray.tmax, hit, &mut NoStats)
    }

    /// [`Tlas::intersect`] with counters (nodes and primitives of both levels).
    pub fn intersect_counted(
        &self,
        blases: &[Blas],
        ray: &Ray,
        mask: u32,
        test: TriangleTest,
        hit: &mut Hit,
        stats: &mut TraversalStats,
    ) -> bool {
        stats.rays += 1;
        let l = InstLeaves { items: &self.items, blases, mask, test };
        closest(&self.wide.nodes, &l, &RayPrep::new(ray), ray.tmax, hit, stats)
    }

    /// True when any instance (passing `mask`) is hit within `[ray.tmin, ray.tmax]`.
    #[inline]
    pub fn occluded(&self, blases: &[Blas], ray: &Ray, mask: u32, test: TriangleTest) -> bool {
        let l = InstLeaves { items: &self.items, blases, mask, test };
        any(&self.wide.nodes, &l, &RayPrep::new(ray), ray.tmax, &mut NoStats)
    }

    /// Checks the tree invariants as [`Blas::validate`] does, against the instances' world
    /// boxes recomputed from `blases`.
    ///
    /// # Errors
    /// A description of the first broken invariant.
    pub fn validate(&self, blases: &[Blas], instances: &[Instance]) -> Result<(), String> {
        let mut boxes = Vec::with_capacity(self.items.len());
        for it in &self.items {
            let inst = instances.get(it.inst as usize).ok_or("instance index out of range")?;
            boxes.push(world_box(inst, blases)?.ok_or("empty instance in tree")?);
        }
        crate::quality::validate_wide(&self.wide, &boxes)
    }
}

struct InstLeaves<'a> {
    items: &'a [Item],
    blases: &'a [Blas],
    mask: u32,
    test: TriangleTest,
}

impl InstLeaves<'_> {
    #[inline(always)]
    fn object_ray(&self, i: usize, r: &RayPrep, tmax: f32) -> Option<(&Blas, RayPrep, u32)> {
        let it = &self.items[i];
        if it.mask & self.mask == 0 {
            return None;
        }
        let blas = self.blases.get(it.blas as usize)?;
        let m = &it.object_from_world;
        let ray = Ray::with_range(m.transform_point3(r.org), m.transform_vector3(r.dir), r.tmin, tmax);
        Some((blas, RayPrep::new(&ray), it.inst))
    }
}

impl Leaves for InstLeaves<'_> {
    #[inline(always)]
    fn closest<S: StatsSink>(&self, i: usize, r: &RayPrep, tmax: f32, hit: &mut Hit, s: &mut S) -> bool {
        match self.object_ray(i, r, tmax) {
            Some((blas, or, inst)) => blas.closest_prep(&or, tmax, inst, hit, self.test, s),
            None => false,
        }
    }

    #[inline(always)]
    fn any<S: StatsSink>(&self, i: usize, r: &RayPrep, tmax: f32, s: &mut S) -> bool {
        match self.object_ray(i, r, tmax) {
            Some((blas, or, _)) => blas.any_prep(&or, tmax, self.test, s),
            None => false,
        }
    }
}
