//! # kinema-trace
//!
//! Turns a moving scene into pictures and says where each frame's time went.
//!
//! - [`World`]: one BLAS per mesh (shared by static and rigid instances, one per deforming
//!   instance), a sphere BLAS, infinite planes beside a TLAS; [`World::update`] refits or
//!   rebuilds deforming BLASes by an [`UpdatePolicy`] and reports per-BLAS [`BlasRecord`]s.
//! - [`Camera`]: thin-lens perspective; from glTF cameras (animated) or framed from bounds.
//! - [`render`]: Whitted, path tracing and debug views ([`RenderMode`]) over tiles in
//!   parallel into a [`Film`] (f32 sums, exposure, tone mapping, sRGB RGBA8 out).
//! - [`Pipeline`]: clip -> pose -> deform -> world update -> render with [`FrameStats`].
//!
//! ```
//! use kinema_trace::{Display, Film, Pipeline, RenderSettings, UpdatePolicy, WorldConfig};
//! use kinema_anim::ClipSelection;
//!
//! let scene = kinema_scene::procedural::default_scene();
//! let mut p = Pipeline::new(scene, ClipSelection::One(0), &WorldConfig::default()).unwrap();
//! let mut frame = p.update(0.5, &UpdatePolicy::Refit);
//! let camera = p.default_camera(32.0 / 18.0);
//! let mut film = Film::new(32, 18);
//! p.render(&camera, &RenderSettings::default(), &mut film, &mut frame);
//! let rgba = film.to_rgba8(&Display::default());
//! assert_eq!(rgba.len(), 32 * 18 * 4);
//! assert!(frame.rays > 0);
//! ```

#![warn(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used, clippy::panic))]

pub mod bsdf;
mod camera;
mod env;
mod error;
mod film;
mod integrator;
mod lights;
pub mod material;
mod pipeline;
mod render;
pub mod sampling;
mod stats;
pub mod texture;
mod tiles;
mod world;

pub use camera::{Camera, CameraProjection, CameraRays};
pub use env::Environment;
pub use error::TraceError;
pub use film::{Display, Film, ToneMap};
pub use lights::{LightSample, PunctualLight};
pub use pipeline::Pipeline;
pub use render::{render, RenderMode, RenderSettings, RenderStats, MAX_DEPTH};
pub use stats::{FrameStats, StatsSummary};
pub use world::{
    BlasAction, BlasRecord, PolicyParseError, Surface, Target, UpdatePolicy, UpdateStats, World, WorldConfig, WorldHit,
    AUTO_FALLBACK, WORLD_LIMIT,
};

pub use kinema_anim::ClipSelection;
pub use kinema_bvh::{Preset, Ray, TraversalStats, TriangleTest};
