//! Lights as the integrators see them: punctual lights posed by their nodes (or a default
//! sun), and the emissive triangles for next-event estimation.

use crate::world::World;
use glam::{Mat4, Vec2, Vec3};
use kinema_scene::{Light, LightKind, Scene};

/// Direction the default sun's light travels (normalised at use).
const DEFAULT_SUN_DIR: Vec3 = Vec3::new(-0.35, -1.0, -0.55);

/// A punctual light placed in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PunctualLight {
    /// Point, spot (cone angles in radians) or directional.
    pub kind: LightKind,
    /// World position (unused for directional lights).
    pub position: Vec3,
    /// Unit direction the light travels (the node's -Z), for spot and directional lights.
    pub direction: Vec3,
    /// Colour times intensity: candela for point and spot lights, lux for directional.
    pub intensity: Vec3,
    /// glTF range, metres; `None` is infinite.
    pub range: Option<f32>,
    /// Emitter radius (metres) or, for directional lights, angular radius (radians).
    pub radius: f32,
}

/// A light's contribution towards a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the point towards the light.
    pub wi: Vec3,
    /// Distance to the light (`INFINITY` for directional lights).
    pub dist: f32,
    /// Irradiance at normal incidence (multiply by the BSDF and the cosine).
    pub irradiance: Vec3,
}

impl PunctualLight {
    /// The light as seen from `p`; `u` jitters the emitter over its radius (soft shadows),
    /// `None` uses its centre. `None` when the point gets no light (outside a spot cone or
    /// the range, or at the light's own position).
    #[must_use]
    pub fn sample(&self, p: Vec3, u: Option<Vec2>) -> Option<LightSample> {
        match self.kind {
            LightKind::Directional => {
                let mut wi = -self.direction;
                if let (Some(u), true) = (u, self.radius > 0.0) {
                    let local = crate::sampling::uniform_cone(u, self.radius.min(1.5).cos());
                    wi = crate::sampling::to_world(wi, local).normalize();
                }
                Some(LightSample { wi, dist: f32::INFINITY, irradiance: self.intensity })
            }
            LightKind::Point | LightKind::Spot { .. } => self.sample_local(p, u),
        }
    }

    fn sample_local(&self, p: Vec3, u: Option<Vec2>) -> Option<LightSample> {
        let mut target = self.position;
        if let (Some(u), true) = (u, self.radius > 0.0) {
            let axis = (self.position - p).normalize_or_zero();
            let d = crate::sampling::concentric_disk(u) * self.radius;
            let (t, b) = crate::sampling::basis(if axis == Vec3::ZERO { Vec3::Z } else { axis });
            target += t * d.x + b * d.y;
        }
        let to = target - p;
        let d2 = to.length_squared();
        if d2.is_nan() || d2 <= 0.0 {
            return None;
        }
        let dist = d2.sqrt();
        let inv = dist.recip();
        let wi = to * inv;
        let mut scale = inv * inv;
        if let Some(r) = self.range.filter(|r| *r > 0.0) {
            scale *= (1.0 - (dist / r).powi(4)).clamp(0.0, 1.0).powi(2);
        }
        if let LightKind::Spot { inner_cone, outer_cone } = self.kind {
            scale *= spot_falloff(self.direction.dot(-wi), inner_cone, outer_cone);
        }
        (scale > 0.0).then(|| LightSample { wi, dist, irradiance: self.intensity * scale })
    }
}

/// glTF's recommended smooth spot falloff between the cone angles (radians).
fn spot_falloff(cos_angle: f32, inner: f32, outer: f32) -> f32 {
    let (ci, co) = (inner.cos(), outer.cos());
    let scale = 1.0 / (ci - co).max(1e-3);
    ((cos_angle - co) * scale).clamp(0.0, 1.0).powi(2)
}

/// An emissive triangle in world space.
#[derive(Clone, Copy, Debug)]
pub(crate) struct EmissiveTri {
    pub inst: u32,
    pub prim: u32,
    pub v: [Vec3; 3],
}

/// A point sampled on the emissive triangles, uniformly by area.
#[derive(Clone, Copy, Debug)]
pub(crate) struct EmissiveSample {
    pub p: Vec3,
    /// Unit normal of the triangle's front face (counter-clockwise).
    pub n: Vec3,
    pub inst: u32,
    pub prim: u32,
    pub bary: Vec2,
}

/// Every light of the world.
#[derive(Clone, Debug, Default)]
pub(crate) struct Lights {
    pub punctual: Vec<PunctualLight>,
    /// `(node, light)` for each light-carrying node of the scene.
    sources: Vec<(usize, Light)>,
    default_sun: bool,
    /// `(instance, triangle)` of every triangle whose material emits; found at first pose.
    candidates: Option<Vec<(u32, u32)>>,
    pub emissive: Vec<EmissiveTri>,
    /// Cumulative areas of `emissive`.
    cdf: Vec<f32>,
}

impl Lights {
    /// The lights of `scene`; with `default_light`, a sun when the scene has none.
    pub fn new(scene: &Scene, default_light: bool) -> Self {
        let sources: Vec<(usize, Light)> = scene
            .nodes
            .iter()
            .enumerate()
            .filter_map(|(n, node)| node.light.and_then(|l| scene.lights.get(l)).map(|l| (n, l.clone())))
            .collect();
        Lights { default_sun: default_light && sources.is_empty(), sources, ..Default::default() }
    }

    /// Places the lights by `world_from_node` and the emissive triangles by `world`'s instances.
    pub fn pose(&mut self, world_from_node: &[Mat4], world: &World) {
        self.punctual = self.sources.iter().map(|(n, l)| place(l, world_from_node.get(*n))).collect();
        if self.default_sun {
            self.punctual.push(PunctualLight {
                kind: LightKind::Directional,
                position: Vec3::ZERO,
                direction: DEFAULT_SUN_DIR.normalize(),
                intensity: Vec3::splat(2.5),
                range: None,
                radius: 0.01,
            });
        }
        let candidates = self.candidates.get_or_insert_with(|| world.emissive_triangles());
        self.emissive = candidates
            .iter()
            .map(|&(inst, prim)| EmissiveTri { inst, prim, v: world.world_triangle(inst as usize, prim as usize) })
            .collect();
        self.cdf = self.cdf_from_emissive();
    }

    fn cdf_from_emissive(&self) -> Vec<f32> {
        let mut acc = 0.0;
        self.emissive
            .iter()
            .map(|t| {
                acc += area(&t.v);
                acc
            })
            .collect()
    }

    /// Total emissive area, m² (0 without emitters).
    pub fn emissive_area(&self) -> f32 {
        self.cdf.last().copied().unwrap_or(0.0)
    }

    /// A point uniform over the emissive area (pdf `1 / emissive_area()` per m²).
    pub fn sample_emissive(&self, u_select: f32, u: Vec2) -> Option<EmissiveSample> {
        let total = self.emissive_area();
        if total.is_nan() || total <= 0.0 {
            return None;
        }
        let x = u_select * total;
        let i = self.cdf.partition_point(|&c| c <= x).min(self.emissive.len() - 1);
        let t = &self.emissive[i];
        let b = crate::sampling::uniform_triangle(u);
        let p = t.v[0] * (1.0 - b.x - b.y) + t.v[1] * b.x + t.v[2] * b.y;
        let n = (t.v[1] - t.v[0]).cross(t.v[2] - t.v[0]).normalize_or_zero();
        Some(EmissiveSample { p, n, inst: t.inst, prim: t.prim, bary: b })
    }
}

fn area(v: &[Vec3; 3]) -> f32 {
    0.5 * (v[1] - v[0]).cross(v[2] - v[0]).length()
}

fn place(l: &Light, m: Option<&Mat4>) -> PunctualLight {
    let m = m.copied().unwrap_or(Mat4::IDENTITY);
    let direction = m.transform_vector3(Vec3::NEG_Z).normalize_or(Vec3::NEG_Y);
    let intensity = l.color * l.intensity.max(0.0);
    let radius = if l.radius.is_finite() { l.radius.max(0.0) } else { 0.0 };
    PunctualLight {
        kind: l.kind,
        position: m.transform_point3(Vec3::ZERO),
        direction,
        intensity,
        range: l.range,
        radius,
    }
}
