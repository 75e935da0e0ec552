//! Top-level BVH over instances of BLASes, rebuilt each frame.

use crate::prep::RayPrep;
use crate::ray::{NoStats, StatsSink};
use crate::slab::Kernel;
use crate::tlas_build::{blas_boxes, world_box, PAR_INSTANCES};
use crate::traverse::{any, closest, Leaves};
use crate::wide::Wide;
use crate::{Aabb, Blas, Hit, Instance, Ray, TraversalStats, TriangleTest, ValidateError};
use glam::Affine3A;

/// What a TLAS leaf needs of an instance, in TLAS order.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Item {
    object_from_world: Affine3A,
    blas: u32,
    mask: u32,
    inst: u32,
}

impl Item {
    /// The leaf of `inst`, instance number `index` of the build's list.
    pub(crate) fn of(inst: &Instance, index: u32) -> Self {
        Item { object_from_world: inst.object_from_world, blas: inst.blas, mask: inst.mask, inst: index }
    }
}

/// A top-level BVH: a 8-wide tree over the world boxes of instances. It stores copies of the
/// instances' transforms and BLAS indices, not the BLASes; queries take the BLAS slice.
#[derive(Clone, Debug, Default)]
pub struct Tlas {
    pub(crate) wide: Wide,
    pub(crate) items: Vec<Item>,
    pub(crate) warnings: Vec<String>,
    /// Instances given to the build (kept or not).
    pub(crate) source_len: usize,
    /// Instances the build skipped (bad or empty), by index.
    pub(crate) skipped: Vec<u32>,
    /// World box per item, in TLAS order (reused by [`Tlas::refit`]).
    pub(crate) boxes: Vec<Aabb>,
    /// [`Tlas::sah_cost`] right after the build.
    pub(crate) built_sah: f32,
    /// Buffers a refit fills before it commits (kept between refits: no allocation).
    pub(crate) spare_items: Vec<Item>,
    pub(crate) spare_boxes: Vec<Aabb>,
    /// A rebuild's primitive references (scratch).
    pub(crate) spare_refs: Vec<crate::build::PrimRef>,
    /// Every BLAS's box during a refit (kept between refits: no allocation).
    spare_blas_boxes: Vec<Aabb>,
}

impl Tlas {
    /// Moves the tree to `instances` (the same list the tree was built from, with new
    /// transforms or BLAS boxes) without rebuilding: every kept instance's world box is
    /// recomputed and the node boxes refitted bottom-up; the topology stays, so
    /// [`Tlas::sah_cost`] can grow against [`Tlas::built_sah_cost`]. Never panics.
    ///
    /// Returns `false` and leaves the tree unchanged when `instances` no longer fit the build:
    /// another count, a kept instance that is now singular, non-finite or empty, or one the
    /// build skipped that is now valid. Rebuild then.
    pub fn refit(&mut self, instances: &[Instance], blases: &[Blas]) -> bool {
        if instances.len() != self.source_len {
            return false;
        }
        let mut blas_boxes = std::mem::take(&mut self.spare_blas_boxes);
        blas_boxes.clear();
        blas_boxes.extend(blases.iter().map(Blas::bounds));
        let ok = self.refit_with_boxes(instances, &blas_boxes);
        self.spare_blas_boxes = blas_boxes;
        ok
    }

    /// [`Tlas::refit`] with every BLAS's box given (`blas_boxes[b]` = `blases[b].bounds()`,
    /// which a caller that has just updated the BLASes may hold already): the same result,
    /// without reading each BLAS's root again. A box list of another length than the BLAS
    /// slice the queries get makes instances past it fail like a missing BLAS.
    pub fn refit_with_boxes(&mut self, instances: &[Instance], blas_boxes: &[Aabb]) -> bool {
        let still_skipped =
            |&i: &u32| instances.get(i as usize).is_none_or(|inst| !matches!(world_box(inst, blas_boxes), Ok(Some(_))));
        if !self.skipped.iter().all(still_skipped) {
            return false;
        }
        // Into the spare buffers first, so a refused refit leaves the tree as it was. Every
        // field of every spare item is written, so they are only sized, not copied.
        let (mut items, mut boxes) = (std::mem::take(&mut self.spare_items), std::mem::take(&mut self.spare_boxes));
        items.resize(self.items.len(), Item { object_from_world: Affine3A::IDENTITY, blas: 0, mask: 0, inst: 0 });
        boxes.resize(self.items.len(), Aabb::EMPTY);
        let place = |((old, it), b): ((&Item, &mut Item), &mut Aabb)| -> bool {
            let Some(inst) = instances.get(old.inst as usize) else { return false };
            let Ok(Some(wb)) = world_box(inst, blas_boxes) else { return false };
            *it = Item::of(inst, old.inst);
            *b = wb;
            true
        };
        let ok = if items.len() >= PAR_INSTANCES {
            use rayon::prelude::*;
            let work = self.items.par_iter().zip(items.par_iter_mut()).zip(boxes.par_iter_mut());
            work.with_min_len(1024).map(place).all(|ok| ok)
        } else {
            self.items.iter().zip(items.iter_mut()).zip(boxes.iter_mut()).all(place)
        };
        if !ok {
            (self.spare_items, self.spare_boxes) = (items, boxes);
            return false;
        }
        std::mem::swap(&mut self.items, &mut items);
        std::mem::swap(&mut self.boxes, &mut boxes);
        (self.spare_items, self.spare_boxes) = (items, boxes);
        let boxes = &self.boxes;
        crate::refit::refit(&mut self.wide, |slot| boxes[slot], boxes.len() >= PAR_INSTANCES);
        true
    }

    /// The traced tree.
    pub(crate) fn wide(&self) -> &Wide {
        &self.wide
    }

    /// [`Tlas::sah_cost`] right after the last build (0 for an empty tree).
    #[must_use]
    pub fn built_sah_cost(&self) -> f32 {
        self.built_sah
    }

    /// SAH cost of the tree over the instance boxes (traversal and intersection cost 1, one
    /// instance per leaf), relative to the root's area: the quality measure of a TLAS build.
    #[must_use]
    pub fn sah_cost(&self) -> f32 {
        crate::quality::sah(&self.wide, 1.0, 1.0)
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

    /// [`Tlas::intersect`], counting the work per BLAS: `stats[b]` gets the nodes and
    /// primitives visited inside BLAS `b` (for every instance of it), and the last entry the
    /// TLAS's own nodes, so `stats` should hold `blases.len() + 1` entries (work of a BLAS
    /// past the slice goes to the last entry; an empty slice counts nothing). Every entry's
    /// `rays` is left alone but the last one's, which counts this ray. For attributing trace
    /// time to BLASes (sampled rays).
    pub fn intersect_per_blas(
        &self,
        blases: &[Blas],
        ray: &Ray,
        mask: u32,
        test: TriangleTest,
        hit: &mut Hit,
        stats: &mut [TraversalStats],
    ) -> bool {
        if let Some(last) = stats.last_mut() {
            last.rays += 1;
        }
        let l = InstLeaves { items: &self.items, blases, mask, test };
        let mut sink = crate::ray::PerBlas { stats, current: usize::MAX };
        closest(&self.wide.nodes, &l, &RayPrep::new(ray), ray.tmax, hit, &mut sink)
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
    /// The first broken invariant, naming the node and slot or the instance.
    pub fn validate(&self, blases: &[Blas], instances: &[Instance]) -> Result<(), ValidateError> {
        let mut boxes = Vec::with_capacity(self.items.len());
        for (leaf, it) in self.items.iter().enumerate() {
            let instance = it.inst;
            let inst = instances.get(instance as usize).ok_or(ValidateError::InstanceOutOfRange {
                leaf,
                instance,
                count: instances.len(),
            })?;
            let b = world_box(inst, &blas_boxes(blases))
                .map_err(|problem| ValidateError::BadInstance { instance, problem })?;
            boxes.push(b.ok_or(ValidateError::EmptyInstance { instance })?);
        }
        crate::quality::validate_wide(&self.wide, &boxes, &[])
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
    unsafe fn closest<S: StatsSink, I: Kernel>(
        &self,
        i: usize,
        r: &RayPrep,
        tmax: f32,
        hit: &mut Hit,
        s: &mut S,
    ) -> bool {
        match self.object_ray(i, r, tmax) {
            Some((blas, or, inst)) => {
                s.enter(self.items[i].blas);
                // SAFETY (caller): the CPU supports `I`.
                let found = unsafe { blas.closest_on::<S, I>(&or, tmax, inst, hit, self.test, s) };
                s.leave();
                found
            }
            None => false,
        }
    }

    #[inline(always)]
    unsafe fn any<S: StatsSink, I: Kernel>(&self, i: usize, r: &RayPrep, tmax: f32, s: &mut S) -> bool {
        match self.object_ray(i, r, tmax) {
            Some((blas, or, _)) => {
                s.enter(self.items[i].blas);
                // SAFETY (caller): the CPU supports `I`.
                let found = unsafe { blas.any_on::<S, I>(&or, tmax, self.test, s) };
                s.leave();
                found
            }
            None => false,
        }
    }
}
