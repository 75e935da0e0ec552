//! The rays `verify` compares and `bench` counts: one primary ray through each pixel centre,
//! and from each primary hit a shadow ray per light, a mirror reflection and a cosine-weighted
//! diffuse bounce. Rays are built once from a reference world, then traced through others.

use glam::Vec3;
use kinema_trace::sampling::{cosine_hemisphere, to_world, Rng};
use kinema_trace::{Camera, Ray, TraversalStats, World, WorldHit};
use rayon::prelude::*;

/// What a ray is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayKind {
    /// Through a pixel centre from the camera.
    Primary,
    /// From a primary hit towards a light, ending just short of it.
    Shadow,
    /// From a primary hit: mirror reflection or diffuse bounce.
    Secondary,
}

impl RayKind {
    /// 0, 1, 2 for primary, shadow, secondary (for per-kind counts).
    #[must_use]
    pub fn index(self) -> usize {
        match self {
            RayKind::Primary => 0,
            RayKind::Shadow => 1,
            RayKind::Secondary => 2,
        }
    }

    /// Lower-case name for reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            RayKind::Primary => "primary",
            RayKind::Shadow => "shadow",
            RayKind::Secondary => "secondary",
        }
    }
}

/// One ray with the pixel it belongs to.
#[derive(Clone, Copy, Debug)]
pub struct TaggedRay {
    /// The ray.
    pub ray: Ray,
    /// Pixel `(x, y)` of the primary ray it comes from.
    pub pixel: (u32, u32),
    /// Its role.
    pub kind: RayKind,
}

/// What a ray returned: the closest hit, and for shadow rays the occlusion answer too.
#[derive(Clone, Copy, Debug)]
pub struct Outcome {
    /// Closest hit in the ray's range.
    pub hit: Option<WorldHit>,
    /// `World::occluded` (shadow rays only).
    pub occluded: Option<bool>,
}

impl Outcome {
    /// True when both outcomes are bit-identical (`t`, `u`, `v` compared as bits).
    #[must_use]
    pub fn same(&self, o: &Outcome) -> bool {
        let hit_bits = |h: &WorldHit| (h.t.to_bits(), h.u.to_bits(), h.v.to_bits(), h.target);
        self.occluded == o.occluded && self.hit.map(|h| hit_bits(&h)) == o.hit.map(|h| hit_bits(&h))
    }

    /// True when both hit the same primitive (or both miss), whatever the coordinates.
    #[must_use]
    pub fn same_target(&self, o: &Outcome) -> bool {
        self.occluded == o.occluded && self.hit.map(|h| h.target) == o.hit.map(|h| h.target)
    }
}

/// Traces `r` through `world`.
#[must_use]
pub fn trace(world: &World, r: &TaggedRay) -> Outcome {
    let occluded = (r.kind == RayKind::Shadow).then(|| world.occluded(&r.ray));
    Outcome { hit: world.intersect(&r.ray), occluded }
}

/// Primary rays through the centres of every `stride`-th pixel (both axes) of a `w x h`
/// image, pinhole (the lens is sampled at its centre), row by row.
#[must_use]
pub fn primary_rays(camera: &Camera, w: u32, h: u32, stride: u32) -> Vec<TaggedRay> {
    let step = stride.max(1) as usize;
    let pixels = (0..h).step_by(step).flat_map(|y| (0..w).step_by(step).map(move |x| (x, y)));
    let rays = kinema_trace::sample_rays(camera, (w, h), stride);
    rays.into_iter().zip(pixels).map(|(ray, pixel)| TaggedRay { ray, pixel, kind: RayKind::Primary }).collect()
}

/// The full ray set of a `w x h` image: primary rays first, then the shadow and secondary
/// rays spawned from their hits in `world` (in pixel order).
#[must_use]
pub fn ray_set(world: &World, camera: &Camera, w: u32, h: u32) -> Vec<TaggedRay> {
    let primary = primary_rays(camera, w, h, 1);
    let follow: Vec<Vec<TaggedRay>> = primary.par_iter().map(|p| follow_ups(world, p, w)).collect();
    let mut all = primary;
    all.extend(follow.into_iter().flatten());
    all
}

/// Shadow rays to every light, a mirror reflection and a diffuse bounce from `p`'s hit.
fn follow_ups(world: &World, p: &TaggedRay, width: u32) -> Vec<TaggedRay> {
    let Some(hit) = world.intersect(&p.ray) else { return Vec::new() };
    let s = world.surface(&p.ray, &hit);
    let tag = |ray: Ray, kind: RayKind| TaggedRay { ray, pixel: p.pixel, kind };
    let mut out = Vec::with_capacity(world.lights().len() + 2);
    for light in world.lights() {
        let Some(ls) = light.sample(s.p, None) else { continue };
        let origin = s.spawn(ls.wi);
        let tmax = if ls.dist.is_finite() { (light.position - origin).length() * (1.0 - 1e-4) } else { f32::INFINITY };
        out.push(tag(Ray::with_range(origin, ls.wi, 0.0, tmax), RayKind::Shadow));
    }
    let d = p.ray.dir.normalize_or(Vec3::NEG_Z);
    let n = s.facing_ns();
    let mirror = d - n * (2.0 * d.dot(n));
    out.push(tag(Ray::new(s.spawn(mirror), mirror), RayKind::Secondary));
    let pixel = u64::from(p.pixel.1) * u64::from(width) + u64::from(p.pixel.0);
    let mut rng = Rng::for_sample(0x05ee_db0b, pixel, 0);
    let ng = if s.front { s.ng } else { -s.ng };
    let diffuse = to_world(ng, cosine_hemisphere(rng.next_vec2())).normalize_or(ng);
    out.push(tag(Ray::new(s.spawn(diffuse), diffuse), RayKind::Secondary));
    out
}

/// Nodes and primitives per ray over the closest-hit queries of `rays` (in parallel).
#[must_use]
pub fn traversal_cost(world: &World, rays: &[TaggedRay]) -> TraversalStats {
    rays.par_chunks(256)
        .map(|chunk| {
            let mut s = TraversalStats::default();
            for r in chunk {
                let _ = world.intersect_counted(&r.ray, &mut s);
            }
            s
        })
        .reduce(TraversalStats::default, |mut a, b| {
            a.nodes_visited += b.nodes_visited;
            a.prims_tested += b.prims_tested;
            a.rays += b.rays;
            a
        })
}
