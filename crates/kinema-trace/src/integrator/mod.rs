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

/// An environment map as next-event estimation samples it.
#[derive(Clone, Copy)]
pub(crate) struct SampledEnv<'a> {
    pub map: &'a crate::envmap::EnvMap,
    pub rotation: f32,
    pub intensity: f32,
    /// Directions uniform over the sphere instead of by the map's distribution.
    pub uniform: bool,
}

impl SampledEnv<'_> {
    /// The solid-angle pdf of sampling unit direction `d`.
    pub fn pdf(&self, d: Vec3) -> f32 {
        if self.uniform {
            0.25 * std::f32::consts::FRAC_1_PI
        } else {
            self.map.pdf(d, self.rotation)
        }
    }

    /// A direction, its radiance (intensity applied) and pdf; `None` for a black map.
    pub fn sample(&self, u: glam::Vec2) -> Option<(Vec3, Vec3, f32)> {
        if self.uniform {
            let z = 1.0 - 2.0 * u.x;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = std::f32::consts::TAU * u.y;
            let d = Vec3::new(r * phi.cos(), z, r * phi.sin());
            return Some((d, self.map.radiance(d, self.rotation) * self.intensity, self.pdf(d)));
        }
        let s = self.map.sample(u, self.rotation)?;
        Some((s.wi, s.radiance * self.intensity, s.pdf))
    }
}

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

    /// The environment map next-event estimation samples, how, with its rotation and
    /// intensity (`None`: no map, or [`crate::EnvSampling::Bsdf`]).
    #[inline]
    pub fn sampled_env(&self) -> Option<SampledEnv<'a>> {
        let crate::Environment::Map { rotation, intensity } = self.settings.environment else { return None };
        let world: &'a World = self.world;
        let uniform = match self.settings.env_sampling {
            crate::EnvSampling::Importance => false,
            crate::EnvSampling::Uniform => true,
            crate::EnvSampling::Bsdf => return None,
        };
        world.environment_map().map(|map| SampledEnv { map, rotation, intensity, uniform })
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
