//! Tree quality: the SAH cost and structural validation of the traced layout.

use crate::blas::Prims;
use crate::wide::{is_leaf, leaf_range, Wide, EMPTY, W};
use crate::{Aabb, Blas, ValidateError};

impl Blas {
    /// SAH cost of the traced 8-wide tree:
    ///
    /// `( Ct * sum over nodes A(node) + Ci * sum over leaf slots A(slot) * count(slot) ) / A(root)`
    ///
    /// where `count` is the number of 4-triangle packets of a triangle leaf (tested together
    /// with SIMD) or of spheres in a sphere leaf,
    /// `A` is surface area, `Ct`, `Ci` are the build's `traversal_cost` and
    /// `intersection_cost`. Lower is better; compare a refitted tree with its rebuild to see how
    /// far it has degraded. 0 for an empty BLAS; a root of zero area (all primitives in one
    /// point) is normalised by 1 instead.
    #[must_use]
    pub fn sah_cost(&self) -> f32 {
        sah(&self.wide, self.config.traversal_cost, self.config.intersection_cost)
    }

    /// Checks the invariants of the traced tree: every child after its parent and referenced
    /// once, every slot box equal to the union of what it holds (tight, hence containing it),
    /// unused slots empty, every primitive slot referenced by exactly one leaf (an all-padding
    /// packet left by [`Blas::refit_partial`] by at most one), the order map a permutation,
    /// and under [`crate::VertexPrecision::Grid16`] each 16-bit packet standing for its `f32`
    /// packet bit for bit. Returns the first violation found. Costs O(nodes + primitives).
    ///
    /// # Errors
    /// The first broken invariant, naming the node and slot or the primitive.
    pub fn validate(&self) -> Result<(), ValidateError> {
        let n = self.prim_count();
        let (boxes, spare): (Vec<Aabb>, Vec<bool>) = match &self.prims {
            Prims::Triangles { packets, .. } => packets.iter().map(|p| (p.bounds(), p.valid() == 0)).unzip(),
            Prims::Spheres(s) => s.iter().map(|s| (Aabb::new(s.truncate() - s.w, s.truncate() + s.w), false)).unzip(),
        };
        validate_wide(&self.wide, &boxes, &spare)?;
        let mut seen = vec![false; n];
        for &id in self.prim_ids.iter().filter(|&&id| id != u32::MAX) {
            match seen.get_mut(id as usize) {
                Some(s) if !*s => *s = true,
                _ => return Err(ValidateError::OrderMap { index: id }),
            }
        }
        if let Some(missing) = seen.iter().position(|s| !s) {
            return Err(ValidateError::Unstored { primitive: missing });
        }
        self.validate_quant()
    }
}

pub(crate) fn sah(w: &Wide, ct: f32, ci: f32) -> f32 {
    let Some(root) = w.nodes.first() else { return 0.0 };
    let mut cost = 0.0f64;
    for n in &w.nodes {
        cost += f64::from(ct) * f64::from(n.bounds().half_area());
        for (&c, area) in n.child.iter().zip(n.slot_half_areas()) {
            if c != EMPTY && is_leaf(c) {
                let count = leaf_range(c).1 as f64;
                cost += f64::from(ci) * f64::from(area) * count;
            }
        }
    }
    let a = f64::from(root.bounds().half_area());
    (cost / if a > 0.0 { a } else { 1.0 }) as f32
}

/// Validates nodes and boxes against per-slot primitive boxes `boxes`. A slot marked in
/// `spare` (an all-padding packet a partial rebuild emptied) may be left unreferenced.
pub(crate) fn validate_wide(w: &Wide, boxes: &[Aabb], spare: &[bool]) -> Result<(), ValidateError> {
    if w.nodes.is_empty() {
        return if boxes.is_empty() { Ok(()) } else { Err(ValidateError::NoNodes { primitives: boxes.len() }) };
    }
    let mut parent_seen = vec![false; w.nodes.len()];
    let mut covered = vec![false; boxes.len()];
    parent_seen[0] = true;
    for (ni, n) in w.nodes.iter().enumerate() {
        for i in 0..W {
            let c = n.child[i];
            let sb = n.slot_box(i);
            let want = if c == EMPTY {
                if !sb.is_empty() {
                    return Err(ValidateError::UnusedSlotWithBox { node: ni, slot: i });
                }
                continue;
            } else if is_leaf(c) {
                let (first, count) = leaf_range(c);
                let mut b = Aabb::EMPTY;
                for p in first..first + count {
                    match (covered.get_mut(p), boxes.get(p)) {
                        (Some(s), Some(pb)) if !*s => {
                            *s = true;
                            b = b.union(*pb);
                        }
                        _ => return Err(ValidateError::LeafPrimitive { node: ni, slot: i, primitive: p }),
                    }
                }
                b
            } else {
                let ci = c as usize;
                if ci <= ni || ci >= w.nodes.len() || parent_seen[ci] {
                    return Err(ValidateError::BadChild { node: ni, slot: i, child: ci });
                }
                parent_seen[ci] = true;
                w.nodes[ci].bounds()
            };
            if sb != want {
                return Err(ValidateError::LooseBox { node: ni, slot: i, found: sb, tight: want });
            }
        }
    }
    if let Some(p) = covered.iter().enumerate().position(|(p, c)| !c && !spare.get(p).copied().unwrap_or(false)) {
        return Err(ValidateError::UncoveredPrimitive { slot: p });
    }
    if let Some(n) = parent_seen.iter().position(|c| !c) {
        return Err(ValidateError::Orphan { node: n });
    }
    let levels_ok = w.levels.first() == Some(&0)
        && w.levels.last() == Some(&(w.nodes.len() as u32))
        && w.levels.windows(2).all(|l| l[0] < l[1]);
    if !levels_ok {
        return Err(ValidateError::LevelTable { levels: w.levels.clone() });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::{Blas, BuildConfig, ValidateError};
    use glam::Vec3;

    #[test]
    fn broken_invariants_are_named() {
        let pos = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
        let mut blas = Blas::build(&pos, &[[0, 1, 2], [0, 2, 3]], &BuildConfig::balanced()).unwrap();
        assert_eq!(blas.validate(), Ok(()));
        let mut levels = blas.clone();
        levels.wide.levels.push(0);
        assert!(matches!(levels.validate(), Err(ValidateError::LevelTable { .. })));
        let slot = blas.prim_ids.iter().position(|&id| id == 1).unwrap();
        blas.prim_ids[slot] = 0;
        let e = blas.validate().unwrap_err();
        assert_eq!(e, ValidateError::OrderMap { index: 0 });
        assert_eq!(e.to_string(), "order map holds 0 twice or out of range");
    }
}
