//! Axis-aligned bounding boxes.

use glam::Vec3;

/// An axis-aligned box in the caller's units. The empty box has `min = +inf`, `max = -inf`, so
/// growing it by any point gives that point's box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Default for Aabb {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Aabb {
    /// The empty box (contains nothing; `is_empty()` is true; its area is 0).
    pub const EMPTY: Aabb = Aabb { min: Vec3::INFINITY, max: Vec3::NEG_INFINITY };

    /// A box from two corners (no reordering is done).
    #[inline]
    #[must_use]
    pub fn new(min: Vec3, max: Vec3) -> Self {
        Self { min, max }
    }

    /// The box of a single point (zero volume).
    #[inline]
    #[must_use]
    pub fn from_point(p: Vec3) -> Self {
        Self { min: p, max: p }
    }

    /// The box of a set of points; empty for no points.
    #[inline]
    #[must_use]
    pub fn from_points(points: &[Vec3]) -> Self {
        points.iter().fold(Self::EMPTY, |b, &p| b.grow(p))
    }

    /// This box grown to include `p`.
    #[inline]
    #[must_use]
    pub fn grow(self, p: Vec3) -> Self {
        Self { min: self.min.min(p), max: self.max.max(p) }
    }

    /// The smallest box containing both boxes.
    #[inline]
    #[must_use]
    pub fn union(self, o: Aabb) -> Self {
        Self { min: self.min.min(o.min), max: self.max.max(o.max) }
    }

    /// True when `min > max` on some axis (the empty box).
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }

    /// `max - min`, or zero for the empty box.
    #[inline]
    #[must_use]
    pub fn extent(&self) -> Vec3 {
        if self.is_empty() {
            Vec3::ZERO
        } else {
            self.max - self.min
        }
    }

    /// The centre point (`(min + max) / 2`); NaN for the empty box.
    #[inline]
    #[must_use]
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Half the surface area (`xy + yz + zx`), 0 for the empty box; the SAH only needs ratios.
    #[inline]
    #[must_use]
    pub fn half_area(&self) -> f32 {
        let e = self.extent();
        e.x * e.y + e.y * e.z + e.z * e.x
    }

    /// True when `o` lies inside this box (boundaries included). The empty box is inside any box.
    #[inline]
    #[must_use]
    pub fn contains(&self, o: &Aabb) -> bool {
        o.is_empty() || (self.min.cmple(o.min).all() && self.max.cmpge(o.max).all())
    }

    /// The index (0, 1, 2) of the longest axis.
    #[inline]
    #[must_use]
    pub fn largest_axis(&self) -> usize {
        let e = self.extent();
        if e.x >= e.y && e.x >= e.z {
            0
        } else if e.y >= e.z {
            1
        } else {
            2
        }
    }

    /// The 8 corners, bit i of the index picking max over min on axis i.
    #[inline]
    #[must_use]
    pub fn corners(&self) -> [Vec3; 8] {
        let (a, b) = (self.min, self.max);
        std::array::from_fn(|i| {
            Vec3::new(
                if i & 1 == 0 { a.x } else { b.x },
                if i & 2 == 0 { a.y } else { b.y },
                if i & 4 == 0 { a.z } else { b.z },
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_box_rules() {
        let e = Aabb::EMPTY;
        assert!(e.is_empty());
        assert_eq!(e.half_area(), 0.0);
        let p = Aabb::from_point(Vec3::ONE);
        assert_eq!(e.union(p), p);
        assert!(p.contains(&e));
        assert!(!p.is_empty());
        assert_eq!(p.half_area(), 0.0);
    }

    #[test]
    fn area_and_axis() {
        let b = Aabb::new(Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(b.half_area(), 2.0 + 6.0 + 3.0);
        assert_eq!(b.largest_axis(), 2);
        assert_eq!(b.corners()[7], b.max);
        assert_eq!(b.corners()[0], b.min);
    }
}
