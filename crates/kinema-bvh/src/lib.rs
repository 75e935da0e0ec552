//! # kinema-bvh
//!
//! Bounding volume hierarchies for Kinema: bottom-level trees ([`Blas`]) over triangles or
//! spheres and a top-level tree ([`Tlas`]) over instances, with
//!
//! - builders: binned SAH, full-sweep SAH and LBVH ([`Builder`], presets in [`BuildConfig`]),
//!   each a function over primitive boxes producing a binary tree, collapsed to an 8-wide
//!   layout of flat 256-byte nodes;
//! - SIMD traversal (AVX-512, AVX2 or SSE on x86-64, chosen at run time: [`KernelIsa`]; portable
//!   elsewhere) of that 8-wide layout with robust,
//!   conservative slab tests and the watertight ray/triangle test by default;
//! - refit of the traced layout itself in one bottom-up sweep;
//! - deterministic closest hits (smallest `t`, exact ties to the smaller `(inst, prim)`), so a
//!   refitted and a rebuilt BLAS return bit-identical [`Hit`]s;
//! - quality measures: [`Blas::sah_cost`], [`Blas::validate`] and [`TraversalStats`].
//!
//! ```
//! use kinema_bvh::{Blas, BuildConfig, Hit, Ray, TriangleTest};
//! use glam::Vec3;
//!
//! let positions = [Vec3::ZERO, Vec3::X, Vec3::Y];
//! let blas = Blas::build(&positions, &[[0, 1, 2]], &BuildConfig::balanced()).unwrap();
//! let mut hit = Hit::NONE;
//! let ray = Ray::new(Vec3::new(0.25, 0.25, 1.0), Vec3::NEG_Z);
//! assert!(blas.intersect(&ray, &mut hit, TriangleTest::Watertight));
//! assert_eq!((hit.t, hit.u, hit.v, hit.prim), (1.0, 0.25, 0.25, 0));
//! ```

#![warn(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used, clippy::panic))]

mod aabb;
mod blas;
mod blas_query;
mod blas_temporal;
mod build;
mod config;
mod error;
mod instance;
mod kernel;
mod leaves;
mod moller4;
mod nodes;
mod partial;
mod partial_rebuild;
mod partial_top;
mod prep;
mod quality;
mod quant;
mod quant_blas;
mod ray;
mod refit;
mod rotate;
mod slab;
#[cfg(target_arch = "x86_64")]
mod slab_x86;
mod sphere;
mod tlas;
mod tlas_build;
mod traverse;
mod tri;
mod tri4;
mod wide;

pub use aabb::Aabb;
pub use blas::Blas;
pub use blas_temporal::MAX_POSES;
pub use config::{BuildConfig, Builder, Preset, VertexPrecision};
pub use error::{BvhError, InstanceProblem, ValidateError};
pub use instance::Instance;
pub use kernel::{kernel_isa, set_kernel_isa, with_kernel_isa, KernelIsa};
pub use nodes::{NodeBox, NodeLevel};
pub use partial::{PartialReport, MIN_SUBTREE};
pub use ray::{Hit, Ray, TraversalStats};
pub use sphere::intersect_sphere;
pub use tlas::Tlas;
pub use tri::{intersect_triangle, triangle_normal, TriangleTest};

/// Node layout facts for documentation and benches.
pub mod layout {
    /// Bytes per traced 8-wide node.
    pub const NODE_BYTES: usize = std::mem::size_of::<crate::wide::WNode>();
    /// Children per node.
    pub const WIDTH: usize = crate::wide::W;
    /// Largest primitive count per leaf.
    pub const MAX_LEAF: usize = crate::wide::MAX_LEAF;
}
