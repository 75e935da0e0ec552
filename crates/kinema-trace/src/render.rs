//! The render loop: tiles in parallel (rayon), per-pixel-sample RNG, accumulation into a
//! [`Film`], ray counts and timings.

use crate::camera::{Camera, CameraRays};
use crate::env::Environment;
use crate::film::Film;
use crate::integrator::{Integrator, Tracer};
use crate::sampling::Rng;
use crate::world::World;
use glam::{Vec2, Vec3};
use kinema_bvh::TraversalStats;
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

#[derive(Clone, Copy)]
struct Tile {
    x0: u32,
    y0: u32,
    w: u32,
    h: u32,
}

fn tiles(width: u32, height: u32, size: u32) -> Vec<Tile> {
    let size = size.max(4);
    let mut out = Vec::new();
    for y0 in (0..height).step_by(size as usize) {
        for x0 in (0..width).step_by(size as usize) {
            out.push(Tile { x0, y0, w: size.min(width - x0), h: size.min(height - y0) });
        }
    }
    out
}

/// Adds `settings.spp` samples per pixel of `world` seen by `camera` to `film`. Sample `k`
/// of pixel `p` uses an RNG seeded from `(seed, p, film.samples() + k)`, so successive calls
/// continue the same sequence (progressive rendering) and the result does not depend on the
/// thread count. Runs on the current rayon pool. A film of zero size returns at once.
pub fn render(world: &World, camera: &Camera, settings: &RenderSettings, film: &mut Film) -> RenderStats {
    let start = Instant::now();
    let (w, h) = (film.width(), film.height());
    let settings = &RenderSettings { max_depth: settings.max_depth.min(MAX_DEPTH), ..*settings };
    let spp = settings.spp.max(1);
    let mut stats = RenderStats { samples: spp, ..Default::default() };
    if w == 0 || h == 0 {
        return stats;
    }
    let rays = camera.rays(w as f32 / h as f32);
    let integrator = Integrator::new(settings, world, camera);
    let first = film.samples();
    let job = TileJob { world, settings, rays: &rays, integrator: &integrator, width: w, height: h, first, spp };
    let results: Vec<(Tile, Vec<Vec3>, RenderStats)> = tiles(w, h, settings.tile)
        .into_par_iter()
        .map(|t| {
            let (px, s) = job.run(t);
            (t, px, s)
        })
        .collect();
    for (t, px, s) in &results {
        film.add_tile(t.x0, t.y0, t.w, px);
        stats.merge(s);
    }
    film.add_samples(spp);
    stats.ms = start.elapsed().as_secs_f64() * 1e3;
    stats
}

struct TileJob<'a> {
    world: &'a World,
    settings: &'a RenderSettings,
    rays: &'a CameraRays,
    integrator: &'a Integrator,
    width: u32,
    height: u32,
    first: u32,
    spp: u32,
}

impl TileJob<'_> {
    fn run(&self, t: Tile) -> (Vec<Vec3>, RenderStats) {
        let mut tracer = Tracer::new(self.world, self.settings);
        let mut out = Vec::with_capacity((t.w * t.h) as usize);
        let (inv_w, inv_h) = (1.0 / self.width as f32, 1.0 / self.height as f32);
        for y in t.y0..t.y0 + t.h {
            for x in t.x0..t.x0 + t.w {
                let pixel = u64::from(y) * u64::from(self.width) + u64::from(x);
                let mut sum = Vec3::ZERO;
                for k in 0..self.spp {
                    let mut rng = Rng::for_sample(self.settings.seed, pixel, u64::from(self.first + k));
                    let j = if self.settings.jitter { rng.next_vec2() } else { Vec2::splat(0.5) };
                    let ndc = Vec2::new((x as f32 + j.x) * inv_w, (y as f32 + j.y) * inv_h);
                    let lens = if self.rays.has_lens() { rng.next_vec2() } else { Vec2::ZERO };
                    let ray = self.rays.ray(ndc, lens);
                    let c = self.integrator.radiance(&mut tracer, &ray, &mut rng);
                    sum += if c.is_finite() { c } else { Vec3::ZERO };
                }
                out.push(sum);
            }
        }
        (out, tracer.stats())
    }
}
