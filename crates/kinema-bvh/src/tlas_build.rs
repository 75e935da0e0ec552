//! Building a [`Tlas`]: the instances' world boxes, then the tree over them (the binned SAH
//! straight into the traced 8-wide layout, other builders as a binary tree collapsed to it).
//! [`Tlas::rebuild`] does it in place, reusing the tree's buffers.

use crate::build::{build_binary, PrimRef};
use crate::tlas::{Item, Tlas};
use crate::wide::collapse_into;
use crate::{Aabb, Blas, BuildConfig, Builder, Instance, InstanceProblem};
use glam::{Affine3A, Vec3A};
use rayon::prelude::*;

/// Instances from which item boxes are computed on rayon's pool.
pub(crate) const PAR_INSTANCES: usize = 4096;

/// The TLAS builder settings: `builder`, one instance per leaf.
fn tlas_config(builder: Builder) -> BuildConfig {
    BuildConfig {
        builder,
        max_leaf_size: 1,
        traversal_cost: 1.0,
        intersection_cost: 1.0,
        parallel_threshold: 4096,
        vertices: crate::VertexPrecision::Exact,
    }
}

/// The world box of `inst` (its BLAS's box, `blas_boxes[inst.blas]`, through the transform),
/// or why it is skipped.
pub(crate) fn world_box(inst: &Instance, blas_boxes: &[Aabb]) -> Result<Option<Aabb>, InstanceProblem> {
    let Some(&b) = blas_boxes.get(inst.blas as usize) else {
        return Err(InstanceProblem::MissingBlas { blas: inst.blas, count: blas_boxes.len() });
    };
    let m = inst.world_from_object;
    let det = m.matrix3.determinant();
    if !m.is_finite() || !inst.object_from_world.is_finite() || !det.is_normal() {
        return Err(InstanceProblem::Singular { det });
    }
    if b.is_empty() {
        return Ok(None);
    }
    let wb = transform_box(&m, b);
    if !(wb.min.is_finite() && wb.max.is_finite()) {
        return Err(InstanceProblem::Overflow);
    }
    Ok(Some(wb))
}

/// Every BLAS's box, read once per build or refit rather than once per instance.
pub(crate) fn blas_boxes(blases: &[Blas]) -> Vec<Aabb> {
    blases.iter().map(Blas::bounds).collect()
}

/// World box of the object box `b` under `m`: per axis the smaller and larger of each column's
/// contribution, summed in the order `transform_point3` sums (Arvo 1990). Float addition is
/// monotonic, so the box contains every transformed corner as `transform_point3` rounds it; a
/// relative pad of 2^-20 then covers the rounding of the ray's move to object space.
fn transform_box(m: &Affine3A, b: Aabb) -> Aabb {
    let (lo, hi) = (Vec3A::from(b.min), Vec3A::from(b.max));
    let cols = [m.matrix3.x_axis, m.matrix3.y_axis, m.matrix3.z_axis];
    let (mut wlo, mut whi) = (Vec3A::ZERO, Vec3A::ZERO);
    for (i, col) in cols.iter().enumerate() {
        let (a, c) = (*col * lo[i], *col * hi[i]);
        if i == 0 {
            (wlo, whi) = (a.min(c), a.max(c));
        } else {
            (wlo, whi) = (wlo + a.min(c), whi + a.max(c));
        }
    }
    let (wlo, whi) = (wlo + m.translation, whi + m.translation);
    let pad = wlo.abs().max(whi.abs()) * (1.0 / 1_048_576.0);
    Aabb::new((wlo - pad).into(), (whi + pad).into())
}

/// Every instance's reference (its world box and index), with an empty box for one the TLAS
/// skips, into `out` (on rayon's pool for many instances). Returns how many are skipped.
fn place_all(instances: &[Instance], blas_boxes: &[Aabb], out: &mut Vec<PrimRef>) -> usize {
    let place = |i: usize, inst: &Instance| {
        PrimRef::new(world_box(inst, blas_boxes).ok().flatten().unwrap_or(Aabb::EMPTY), i as u32)
    };
    fill_from(out, instances, PrimRef::new(Aabb::EMPTY, 0), place);
    out.iter().filter(|r| r.bounds().is_empty()).count()
}

/// Instances per task of [`fill_from`].
const FILL_CHUNK: usize = 2048;

/// Sets `out` to `f(i, &src[i])` for every `i`, written in place (its buffer reused; on
/// rayon's pool from [`PAR_INSTANCES`] items, in chunks of [`FILL_CHUNK`]). `blank` only
/// pads the buffer before it is overwritten.
pub(crate) fn fill_from<S: Sync, T: Copy + Send>(
    out: &mut Vec<T>,
    src: &[S],
    blank: T,
    f: impl Fn(usize, &S) -> T + Sync,
) {
    out.truncate(src.len());
    out.resize(src.len(), blank);
    let chunk = |(c, (dst, from)): (usize, (&mut [T], &[S]))| {
        for (k, (d, s)) in dst.iter_mut().zip(from).enumerate() {
            *d = f(c * FILL_CHUNK + k, s);
        }
    };
    if src.len() >= PAR_INSTANCES {
        out.par_chunks_mut(FILL_CHUNK).zip(src.par_chunks(FILL_CHUNK)).enumerate().for_each(chunk);
    } else {
        out.chunks_mut(FILL_CHUNK).zip(src.chunks(FILL_CHUNK)).enumerate().for_each(chunk);
    }
}

impl Tlas {
    /// The builder of [`Tlas::build`]: binned SAH with 16 bins.
    pub const DEFAULT_BUILDER: Builder = Builder::BinnedSah { bins: 16 };

    /// Builds over `instances` (binned SAH over their world boxes). Instances whose BLAS index
    /// is out of range, or whose transform is singular or non-finite, are skipped and listed in
    /// [`Tlas::warnings`]; instances of empty BLASes are skipped silently. Never panics.
    #[must_use]
    pub fn build(instances: &[Instance], blases: &[Blas]) -> Tlas {
        Self::build_with(instances, blases, Self::DEFAULT_BUILDER)
    }

    /// [`Tlas::build`] with another builder over the instance boxes (one instance per leaf).
    /// The binned SAH is built straight into the 8-wide layout (`build::wide_sah`); the other
    /// builders build a binary tree and collapse it. Measured over 16k instances
    /// (docs/benchmarks.md), `Builder::Lbvh` takes about the binned build's time at a 2-5 %
    /// higher SAH cost.
    #[must_use]
    pub fn build_with(instances: &[Instance], blases: &[Blas], builder: Builder) -> Tlas {
        let mut t = Tlas::default();
        t.rebuild(instances, &blas_boxes(blases), builder);
        t
    }

    /// Rebuilds the tree over `instances` in place, as [`Tlas::build_with`] builds a new one
    /// (the same tree, warnings and skipped instances), reusing this tree's buffers: the
    /// references, nodes, leaf records, boxes and built areas, so a rebuild touches no new
    /// memory for them once they have grown (the builders' short per-level lists are still
    /// allocated; a fresh tree costs 3-4 ms more over 16k instances, docs/benchmarks.md).
    /// `blas_boxes[b]` must be `blases[b].bounds()` for the BLAS slice the queries get; an
    /// instance past its end is skipped like a missing BLAS. Never panics.
    pub fn rebuild(&mut self, instances: &[Instance], blas_boxes: &[Aabb], builder: Builder) {
        let mut refs = std::mem::take(&mut self.spare_refs);
        let skipped = place_all(instances, blas_boxes, &mut refs);
        self.warnings.clear();
        self.skipped.clear();
        if skipped > 0 {
            for r in refs.iter().filter(|r| r.bounds().is_empty()) {
                let i = r.id as usize;
                self.skipped.push(r.id);
                if let Err(why) = world_box(&instances[i], blas_boxes) {
                    self.warnings.push(format!("instance {i} skipped: {why}"));
                }
            }
            refs.retain(|r| !r.bounds().is_empty());
        }
        let mut areas = self.wide.built.take().unwrap_or_default();
        let config = tlas_config(builder);
        if let Builder::BinnedSah { bins } = builder {
            crate::build::wide_sah::build(
                &mut refs,
                bins as usize,
                &crate::build::Ctx::new(&config, 1),
                &mut self.wide,
            );
        } else {
            collapse_into(&build_binary(&mut refs, &config, 1), &mut self.wide);
        }
        areas.refill(&self.wide);
        self.wide.built = Some(areas);
        if let Some(first) = instances.first() {
            let item = |_, r: &PrimRef| Item::of(&instances[r.id as usize], r.id);
            fill_from(&mut self.items, &refs, Item::of(first, 0), item);
        } else {
            self.items.clear();
        }
        fill_from(&mut self.boxes, &refs, Aabb::EMPTY, |_, r| r.bounds());
        self.source_len = instances.len();
        self.built_sah = self.sah_cost();
        self.spare_refs = refs;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};

    #[test]
    fn transformed_box_contains_every_transformed_corner() {
        let b = Aabb::new(Vec3::new(-1.0, 2.0, -3.0), Vec3::new(4.0, 5.0, 6.0));
        for k in 0..50 {
            let q = Quat::from_euler(glam::EulerRot::XYZ, k as f32 * 0.7, k as f32 * 1.3, k as f32 * 0.3);
            let m = Affine3A::from_scale_rotation_translation(Vec3::new(1.0, 2.0, 0.5), q, Vec3::splat(1e5));
            let wb = transform_box(&m, b);
            for c in b.corners() {
                let p = m.transform_point3(c);
                assert!(wb.contains(&Aabb::from_point(p)), "{p} outside {wb:?}");
            }
            let tight = b.corners().iter().fold(Aabb::EMPTY, |a, &c| a.grow(m.transform_point3(c)));
            assert!(wb.extent().max_element() <= tight.extent().max_element() * 1.001 + 1.0);
        }
    }
}
