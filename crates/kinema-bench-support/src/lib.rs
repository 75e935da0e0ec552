//! # kinema-bench-support
//!
//! What Kinema's benchmarks and the `kinema raybench` command share, kept out of the library
//! crates' API:
//!
//! - [`standard_rays`]: the standard benchmark camera, rays and checksums of
//!   `shared/bench/MANIFEST.md` (a copy lives in `tests/data/bench/MANIFEST.md`), so every
//!   BVH library traces the same rays;
//! - [`median`], [`median_of`] and [`time_ms`]: the one median of timed runs every bench
//!   reports, and the timer they use;
//! - [`glb_triangles`]: the triangles of a benchmark mesh file.
//!
//! ```
//! use kinema_bench_support::median;
//!
//! let mut ms = [3.0, 1.0, 2.0];
//! assert_eq!(median(&mut ms), 2.0);
//! assert_eq!(ms, [1.0, 2.0, 3.0]); // sorted in place: ms[0] is the minimum
//! ```

#![warn(missing_docs)]

mod mesh;
pub mod standard_rays;
mod stats;

pub use mesh::glb_triangles;
pub use stats::{median, median_of, time_ms};
