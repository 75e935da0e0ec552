//! The integrators, a closed set: Whitted, path tracing, and the debug views. Each has its
//! own file; the shared ray-casting context [`Tracer`] lives here.

mod debug;
mod path;
mod whitted;

use crate::camera::Camera;
use crate::render::{RenderMode, RenderSettings, RenderStats};
use crate::sampling::Rng;
use crate::world::{World, WorldHit};
use debug::DebugView;
use glam::Vec3;
use kinema_bvh::{Ray, TraversalStats};

/// One thread's view of the world while tracing: counts rays as it casts them.
pub(crate) struct Tracer<'a> {
    pub world: &'a World,
    pub settings: &'a RenderSettings,
    stats: RenderStats,
}

impl<'a> Tracer<'a> {
    pub fn new(world: &'a World, settings: &'a RenderSettings) -> Self {
        Tracer { world, settings, stats: RenderStats::default() }
    }

    /// Closest hit of a camera ray (`primary`) or a secondary ray.
    #[inline]
    pub fn closest(&mut self, ray: &Ray, primary: bool) -> Option<WorldHit> {
        if primary {
            self.stats.primary_rays += 1;
        } else {
            self.stats.secondary_rays += 1;
        }
        if self.settings.count_traversal {
            self.world.intersect_counted(ray, &mut self.stats.traversal)
        } else {
            self.world.intersect(ray)
        }
    }

    /// Closest hit of a camera ray, counting its traversal cost into `cost` as well.
    pub fn closest_costed(&mut self, ray: &Ray, cost: &mut TraversalStats) -> Option<WorldHit> {
        self.stats.primary_rays += 1;
        let hit = self.world.intersect_counted(ray, cost);
        self.stats.traversal.nodes_visited += cost.nodes_visited;
        self.stats.traversal.prims_tested += cost.prims_tested;
        self.stats.traversal.rays += cost.rays;
        hit
    }

    /// Radiance from the environment along unit direction `dir`.
    #[inline]
    pub fn env_radiance(&self, dir: Vec3) -> Vec3 {
        self.settings.environment.radiance_with(self.world.environment_map(), dir)
    }

    /// The environment's unoccluded ambient term for unit normal `n` (irradiance / π).
    #[inline]
    pub fn env_ambient(&self, n: Vec3) -> Vec3 {
        self.settings.environment.ambient_with(self.world.environment_map(), n)
    }

    /// The environment map the path tracer samples by importance, with its rotation and
    /// intensity (`None`: no map, or importance sampling is off).
    #[inline]
    pub fn sampled_env(&self) -> Option<(&'a crate::envmap::EnvMap, f32, f32)> {
        let crate::Environment::Map { rotation, intensity } = self.settings.environment else { return None };
        let world: &'a World = self.world;
        (self.settings.env_importance).then_some(())?;
        world.environment_map().map(|m| (m, rotation, intensity))
    }

    /// True when `ray` is blocked within its range.
    #[inline]
    pub fn occluded(&mut self, ray: &Ray) -> bool {
        self.stats.shadow_rays += 1;
        self.world.occluded(ray)
    }

    pub fn stats(&self) -> RenderStats {
        self.stats
    }
}

/// An integrator, chosen from [`RenderMode`].
pub(crate) enum Integrator {
    Whitted,
    Path,
    Debug(DebugView),
}

impl Integrator {
    pub fn new(settings: &RenderSettings, world: &World, camera: &Camera) -> Self {
        match settings.mode {
            RenderMode::Whitted => Integrator::Whitted,
            RenderMode::Path => Integrator::Path,
            mode => Integrator::Debug(DebugView::new(mode, world, camera)),
        }
    }

    /// Radiance (or debug colour) arriving along camera ray `ray`.
    #[inline]
    pub fn radiance(&self, tr: &mut Tracer, ray: &Ray, rng: &mut Rng) -> Vec3 {
        match self {
            Integrator::Whitted => whitted::radiance(tr, ray),
            Integrator::Path => path::radiance(tr, ray, rng),
            Integrator::Debug(view) => view.color(tr, ray),
        }
    }
}
