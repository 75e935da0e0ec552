//! Instances: a BLAS placed in the world by an affine transform.

use glam::Affine3A;

/// One placement of BLAS number `blas` (an index into the slice handed to the TLAS).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instance {
    /// Index of the BLAS in the slice given to [`crate::Tlas::build`] and the queries.
    pub blas: u32,
    /// Object to world transform.
    pub world_from_object: Affine3A,
    /// Its inverse (rays move to object space with it).
    pub object_from_world: Affine3A,
    /// Visibility mask: a query with mask `m` sees the instance only if `mask & m != 0`.
    pub mask: u32,
}

impl Instance {
    /// An instance with `object_from_world = world_from_object.inverse()` and `mask = !0`.
    /// A singular transform gives a non-finite inverse; [`crate::Tlas::build`] then skips the
    /// instance with a warning.
    #[must_use]
    pub fn new(blas: u32, world_from_object: Affine3A) -> Self {
        Self { blas, world_from_object, object_from_world: world_from_object.inverse(), mask: !0 }
    }

    /// This instance with another mask.
    #[must_use]
    pub fn with_mask(mut self, mask: u32) -> Self {
        self.mask = mask;
        self
    }
}
