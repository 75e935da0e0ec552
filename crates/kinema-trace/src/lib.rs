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
//! - [`FrameRecord`]: one frame's stage times and counts, returned by value; [`update_world`]
//!   poses an [`Animator`] and updates a world from it (see the `frame` module's diagram).
//!
//! ```
//! use kinema_trace::{update_world, Animator, Camera, Display, Film, RenderSettings, UpdatePolicy, World};
//! use kinema_anim::ClipSelection;
//! use std::sync::Arc;
//!
//! let scene = Arc::new(kinema_scene::procedural::default_scene());
//! let mut animator = Animator::new(scene, ClipSelection::One(0)).unwrap();
//! let mut world = World::new(animator.scene(), animator.plan(), &Default::default()).unwrap();
//! let mut frame = update_world(&mut animator, &mut world, 0.5, &UpdatePolicy::Refit, None);
//! let camera = Camera::first_or_framing(animator.scene(), &animator.pose().world, world.bounds(), 32.0 / 18.0);
//! let mut film = Film::new(32, 18);
//! frame.add_render(&kinema_trace::render(&world, &camera, &RenderSettings::default(), &mut film));
//! let rgba = film.to_rgba8(&Display::default());
//! assert_eq!(rgba.len(), 32 * 18 * 4);
//! assert!(frame.rays() > 0);
//! // The next frame's update is told this frame's trace time (the `Auto` policy's input).
//! let next = update_world(&mut animator, &mut world, 0.6, &UpdatePolicy::Auto, Some(frame.trace_ms()));
//! assert_eq!(next.update.blas.len(), world.blas_count());
//! ```

#![warn(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used, clippy::panic))]

pub mod bsdf;
mod camera;
mod env;
pub mod envmap;
mod error;
mod film;
mod frame;
mod integrator;
mod last_trace;
mod lights;
pub mod material;
pub mod overlay;
mod render;
pub mod sampling;
pub mod texture;
mod tiles;
mod world;

pub use camera::{Camera, CameraProjection, CameraRays};
pub use env::Environment;
pub use error::TraceError;
pub use film::{Display, Film, ToneMap};
pub use frame::{ms_since, update_world, FrameRecord, FrameTotals};
pub use last_trace::{sample_rays, update_world_traced, LastTrace, SHARE_STRIDE};
pub use lights::{LightSample, PunctualLight};
pub use render::{render, render_interruptible, EnvSampling, RenderMode, RenderSettings, RenderStats, MAX_DEPTH};
pub use world::{
    clip_pose_samples, prepare_policy, AutoKeep, AutoRates, BlasAction, BlasRecord, BlasSharing, PartialBudget,
    PolicyParseError, Reason, Surface, Target, TopologyStats, TraceCost, UpdatePolicy, UpdateStats, World, WorldConfig,
    WorldHit, AUTO_FALLBACK, AUTO_REPROBE, PARTIAL_FRACTION, TLAS_REFIT_LIMIT, TSAH_POSES, WORLD_LIMIT,
};

pub use kinema_anim::{Animator, ClipSelection, CrowdSpec, PoseTimes};
pub use kinema_bvh::{Preset, Ray, TraversalStats, TriangleTest, VertexPrecision};
