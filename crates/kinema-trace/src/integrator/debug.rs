//! Debug views: normals, depth, barycentrics, instance ids, and the BVH cost heatmap.

use super::Tracer;
use crate::camera::Camera;
use crate::render::RenderMode;
use crate::sampling::mix64;
use crate::world::{Target, World};
use glam::Vec3;
use kinema_bvh::{Ray, TraversalStats};

/// One debug view with what it needs precomputed.
pub(crate) struct DebugView {
    mode: RenderMode,
    /// Depth mapped to black, metres.
    far: f32,
}

impl DebugView {
    pub fn new(mode: RenderMode, world: &World, camera: &Camera) -> Self {
        let b = world.bounds();
        let far = if b.is_empty() { 10.0 } else { (b.center() - camera.position).length() + b.extent().length() * 0.5 };
        DebugView { mode, far: far.max(1e-3) }
    }

    /// The display colour of camera ray `ray`.
    pub fn color(&self, tr: &mut Tracer, ray: &Ray) -> Vec3 {
        if self.mode == RenderMode::Heatmap {
            let mut cost = TraversalStats::default();
            tr.closest_costed(ray, &mut cost);
            let c = (cost.nodes_visited + cost.prims_tested) as f32;
            return heat(c / tr.settings.heatmap_scale.max(1.0));
        }
        let Some(hit) = tr.closest(ray, true) else { return Vec3::ZERO };
        match self.mode {
            RenderMode::Depth => Vec3::splat((1.0 - hit.t / self.far).clamp(0.0, 1.0)),
            RenderMode::Barycentrics => match hit.target {
                Target::Plane(_) => {
                    let s = tr.world.surface(ray, &hit);
                    let check = ((s.p.x.floor() + s.p.z.floor()) as i64).rem_euclid(2) as f32;
                    Vec3::splat(0.3 + 0.4 * check)
                }
                _ => Vec3::new(1.0 - hit.u - hit.v, hit.u, hit.v),
            },
            RenderMode::Instances => id_color(&hit.target),
            _ => tr.world.surface(ray, &hit).ns * 0.5 + Vec3::splat(0.5),
        }
    }
}

/// A stable bright colour for a hit target's instance (spheres and planes by their index).
fn id_color(t: &Target) -> Vec3 {
    let key = match *t {
        Target::Triangle { inst, .. } => u64::from(inst),
        Target::Sphere(i) => (1 << 40) | u64::from(i),
        Target::Plane(i) => (2 << 40) | u64::from(i),
    };
    let h = mix64(key ^ 0x5bd1_e995);
    let c = |s: u32| 0.25 + 0.75 * ((h >> s) & 0xff) as f32 / 255.0;
    Vec3::new(c(0), c(8), c(16))
}

/// A blue-green-yellow-red ramp for `x` in `[0, 1]` (white above 1).
fn heat(x: f32) -> Vec3 {
    if x > 1.0 {
        return Vec3::ONE;
    }
    let stops = [
        Vec3::new(0.0, 0.0, 0.2),
        Vec3::new(0.0, 0.3, 1.0),
        Vec3::new(0.0, 0.9, 0.4),
        Vec3::new(1.0, 0.9, 0.0),
        Vec3::new(1.0, 0.1, 0.0),
    ];
    let f = x.max(0.0) * (stops.len() - 1) as f32;
    let i = (f as usize).min(stops.len() - 2);
    stops[i].lerp(stops[i + 1], f - i as f32)
}
