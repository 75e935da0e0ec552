//! The render loop: tiles in parallel (rayon), per-pixel-sample RNG, accumulation into a
//! [`Film`], ray counts and timings.

use crate::camera::{Camera, CameraRays};
use crate::env::Environment;
use crate::film::Film;
use crate::integrator::{Integrator, Tracer};
use crate::sampling::{Rng, SampleSeeds};
use crate::tiles::{Tile, TileLayout};
use crate::world::World;
use glam::{Vec2, Vec3};
use kinema_bvh::{Ray, TraversalStats};
use rayon::prelude::*;
use std::fmt;
use std::str::FromStr;
use std::time::Instant;

/// Which picture to make.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum RenderMode {
    /// Direct light with shadow rays, mirror reflection, refraction: fast, noise-free.
    #[default]
    Whitted,
    /// Progressive path tracing: global illumination, soft shadows, noise that averages out.
    Path,
    /// Shading normals as colours.
    Normals,
    /// Distance from the camera, near bright.
    Depth,
    /// Hit barycentrics as colours.
    Barycentrics,
    /// A colour per instance (and per sphere, per plane).
    Instances,
    /// BVH cost of the primary ray: nodes visited plus primitives tested, as a heat ramp.
    Heatmap,
}

impl RenderMode {
    /// Every mode, in menu order.
    pub const ALL: [RenderMode; 7] = [
        RenderMode::Whitted,
        RenderMode::Path,
        RenderMode::Normals,
        RenderMode::Depth,
        RenderMode::Barycentrics,
        RenderMode::Instances,
        RenderMode::Heatmap,
    ];

    /// The lower-case name (as parsed).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            RenderMode::Whitted => "whitted",
            RenderMode::Path => "path",
            RenderMode::Normals => "normals",
            RenderMode::Depth => "depth",
            RenderMode::Barycentrics => "barycentrics",
            RenderMode::Instances => "instances",
            RenderMode::Heatmap => "heatmap",
        }
    }

    /// True for the debug views, whose values are display values (use `ToneMap::Raw`).
    #[must_use]
    pub fn is_debug(self) -> bool {
        !matches!(self, RenderMode::Whitted | RenderMode::Path)
    }
}

impl FromStr for RenderMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let t = s.trim().to_ascii_lowercase();
        RenderMode::ALL.into_iter().find(|m| m.name() == t).ok_or_else(|| {
            let names: Vec<_> = RenderMode::ALL.iter().map(|m| m.name()).collect();
            format!("unknown render mode {s:?} (expected {})", names.join(", "))
        })
    }
}

impl fmt::Display for RenderMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The deepest bounce [`render`] traces, whatever [`RenderSettings::max_depth`] asks for.
pub const MAX_DEPTH: u32 = 64;

/// Everything about one render call except the world, camera and film.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// The integrator or debug view.
    pub mode: RenderMode,
    /// Samples per pixel added by this call (at least 1 is traced).
    pub spp: u32,
    /// Longest path / deepest recursion, in bounces (0: primary hits only); [`render`] clamps
    /// it to [`MAX_DEPTH`], so a hall of perfect mirrors can neither hang nor overflow the
    /// stack of the recursive Whitted integrator.
    pub max_depth: u32,
    /// Image seed: with the same seed, world, camera and sample count the image is
    /// bit-identical on any number of threads.
    pub seed: u64,
    /// Radiance of rays that escape.
    pub environment: Environment,
    /// Path tracing with an environment map: how next-event estimation samples it.
    pub env_sampling: EnvSampling,
    /// Whitted only: scale of the unoccluded environment ambient term (0 disables it).
    pub ambient: f32,
    /// Jitter sample positions inside the pixel (anti-aliasing); off samples pixel centres.
    pub jitter: bool,
    /// Count BVH nodes and primitives per ray (slower); reported in [`RenderStats::traversal`].
    pub count_traversal: bool,
    /// Heatmap: the cost (nodes + primitives) shown as the hottest colour.
    pub heatmap_scale: f32,
    /// Tile edge in pixels (work unit for the threads; clamped to at least 4).
    pub tile: u32,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            mode: RenderMode::Whitted,
            spp: 1,
            max_depth: 6,
            seed: 0,
            environment: Environment::Sky,
            env_sampling: EnvSampling::Importance,
            ambient: 0.5,
            jitter: true,
            count_traversal: false,
            heatmap_scale: 64.0,
            tile: 16,
        }
    }
}

/// What one render call did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderStats {
    /// Wall time, ms.
    pub ms: f64,
    /// Samples per pixel added.
    pub samples: u32,
    /// Camera rays.
    pub primary_rays: u64,
    /// Reflection, refraction and path continuation rays.
    pub secondary_rays: u64,
    /// Shadow (occlusion) rays.
    pub shadow_rays: u64,
    /// Nodes and primitives per closest-hit ray; zero unless counting was on (or heatmap).
    pub traversal: TraversalStats,
}

impl RenderStats {
    /// All rays traced.
    #[must_use]
    pub fn rays(&self) -> u64 {
        self.primary_rays + self.secondary_rays + self.shadow_rays
    }

    /// Adds a whole render `o` (time, samples, rays and counters), for totals over frames.
    pub fn accumulate(&mut self, o: &RenderStats) {
        self.ms += o.ms;
        self.samples += o.samples;
        self.merge(o);
    }

    /// Millions of rays per second of wall time (0 for a zero time).
    #[must_use]
    pub fn mrays_per_s(&self) -> f64 {
        if self.ms > 0.0 {
            self.rays() as f64 / (self.ms * 1e3)
        } else {
            0.0
        }
    }

    /// Adds `o`'s ray counts and traversal counters (not its time or samples: tiles of one
    /// render share those).
    pub fn merge(&mut self, o: &RenderStats) {
        self.primary_rays += o.primary_rays;
        self.secondary_rays += o.secondary_rays;
        self.shadow_rays += o.shadow_rays;
        self.traversal.nodes_visited += o.traversal.nodes_visited;
        self.traversal.prims_tested += o.traversal.prims_tested;
        self.traversal.rays += o.traversal.rays;
    }
}

/// How the path tracer's next-event estimation samples an environment map (MIS with the
/// BSDF in both sampled modes). All three converge to the same image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EnvSampling {
    /// By the map's 2D distribution (luminance times solid angle): the default.
    #[default]
    Importance,
    /// Directions uniform over the sphere (pdf 1 / 4π): the unbiased baseline importance
    /// sampling is measured against.
    Uniform,
    /// None: rays find the map by BSDF sampling alone.
    Bsdf,
}

/// Camera samples generated ahead of tracing, per run of pixels along a tile row: the
/// square roots and divisions of many rays then overlap instead of each stalling its ray.
const BATCH: usize = 16;

/// Adds `settings.spp` samples per pixel of `world` seen by `camera` to `film`. Sample `k`
/// of pixel `p` uses an RNG seeded from `(seed, p, film.samples() + k)`, so successive calls
/// continue the same sequence (progressive rendering) and the result does not depend on the
/// thread count. Runs on the current rayon pool. A film of zero size returns at once.
pub fn render(world: &World, camera: &Camera, settings: &RenderSettings, film: &mut Film) -> RenderStats {
    // Never interrupted, so always `Some`.
    render_interruptible(world, camera, settings, film, &|| false).unwrap_or_default()
}

/// [`render`] that gives up when `stop` returns true: it is asked before each tile, and a
/// render that was stopped returns `None` and leaves `film` exactly as it was (no partial
/// samples). A render that was not stopped is bit-identical to [`render`]'s. For a tracer
/// that must drop a frame made stale by a camera move; `stop` runs on the worker threads.
pub fn render_interruptible(
    world: &World,
    camera: &Camera,
    settings: &RenderSettings,
    film: &mut Film,
    stop: &(dyn Fn() -> bool + Sync),
) -> Option<RenderStats> {
    let start = Instant::now();
    let (w, h) = (film.width(), film.height());
    let settings = &RenderSettings { max_depth: settings.max_depth.min(MAX_DEPTH), ..*settings };
    let spp = settings.spp.max(1);
    let mut stats = RenderStats { samples: spp, ..Default::default() };
    if w == 0 || h == 0 {
        return Some(stats);
    }
    let rays = camera.rays(w as f32 / h as f32);
    let integrator = Integrator::new(settings, world, camera);
    let seeds = SampleSeeds::new(settings.seed);
    let first = film.samples();
    let job = TileJob {
        world,
        settings,
        rays: &rays,
        integrator: &integrator,
        seeds,
        width: w,
        inv_size: Vec2::new(1.0 / w as f32, 1.0 / h as f32),
        first,
        spp,
    };
    let layout = TileLayout::new(w, h, settings.tile);
    let mut scratch = film.take_scratch(layout.count() * layout.chunk());
    let traced = scratch
        .par_chunks_mut(layout.chunk())
        .enumerate()
        .map(|(i, px)| (!stop()).then(|| job.run(layout.tile(i), px)))
        .reduce(
            || Some(RenderStats::default()),
            |a, b| {
                let (mut a, b) = (a?, b?);
                a.merge(&b);
                Some(a)
            },
        );
    let Some(traced) = traced else {
        film.return_scratch(scratch);
        return None;
    };
    film.add_tiles(&layout, scratch);
    stats.merge(&traced);
    film.add_samples(spp);
    stats.ms = kinema_anim::ms_since(start);
    Some(stats)
}

struct TileJob<'a> {
    world: &'a World,
    settings: &'a RenderSettings,
    rays: &'a CameraRays,
    integrator: &'a Integrator,
    seeds: SampleSeeds,
    width: u32,
    /// `1 / width, 1 / height`.
    inv_size: Vec2,
    first: u32,
    spp: u32,
}

impl TileJob<'_> {
    /// Traces tile `t` into `out` (its scratch chunk: row-major, stride `t.w`), sample by
    /// sample; each pixel's samples are summed in sample order.
    fn run(&self, t: Tile, out: &mut [Vec3]) -> RenderStats {
        let mut tracer = Tracer::new(self.world, self.settings);
        let out = &mut out[..(t.w * t.h) as usize];
        out.fill(Vec3::ZERO);
        let mut batch: [(Ray, Rng); BATCH] =
            std::array::from_fn(|_| (Ray::new(Vec3::ZERO, Vec3::Z), self.seeds.rng(0, 0)));
        for k in 0..self.spp {
            let sample = u64::from(self.first + k);
            for (dy, row) in out.chunks_mut(t.w as usize).enumerate() {
                let y = t.y0 + dy as u32;
                for (run, px) in row.chunks_mut(BATCH).enumerate() {
                    let x0 = t.x0 + (run * BATCH) as u32;
                    for (i, b) in batch[..px.len()].iter_mut().enumerate() {
                        *b = self.camera_sample(x0 + i as u32, y, sample);
                    }
                    for (p, (ray, rng)) in px.iter_mut().zip(&mut batch) {
                        let c = self.integrator.radiance(&mut tracer, ray, rng);
                        *p += if c.is_finite() { c } else { Vec3::ZERO };
                    }
                }
            }
        }
        tracer.stats()
    }

    /// The camera ray of sample `sample` of pixel `(x, y)` and the RNG that continues it.
    #[inline]
    fn camera_sample(&self, x: u32, y: u32, sample: u64) -> (Ray, Rng) {
        let pixel = u64::from(y) * u64::from(self.width) + u64::from(x);
        let mut rng = self.seeds.rng(pixel, sample);
        let j = if self.settings.jitter { rng.next_vec2() } else { Vec2::splat(0.5) };
        let ndc = Vec2::new((x as f32 + j.x) * self.inv_size.x, (y as f32 + j.y) * self.inv_size.y);
        let lens = if self.rays.has_lens() { rng.next_vec2() } else { Vec2::ZERO };
        (self.rays.ray(ndc, lens), rng)
    }
}
