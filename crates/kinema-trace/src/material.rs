//! Materials evaluated at a hit: glTF metallic-roughness with textures, transmission, IOR and
//! volume absorption resolved to plain numbers.

use crate::texture::sample;
use crate::world::{Surface, World};
use glam::Vec3;
use kinema_scene::{Material, TextureRef};

/// The smallest GGX roughness (alpha = roughness²) treated as rough; below it the surface is
/// a perfect mirror or smooth dielectric.
pub const SMOOTH_ROUGHNESS: f32 = 0.03;

/// Material values at one surface point (linear units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shading {
    /// Base colour, linear RGB.
    pub base: Vec3,
    /// Metalness in `[0, 1]`.
    pub metallic: f32,
    /// Perceptual roughness in `[0, 1]`.
    pub roughness: f32,
    /// Emitted radiance, linear RGB (W·sr⁻¹·m⁻² in scene units).
    pub emission: Vec3,
    /// Transmission in `[0, 1]`.
    pub transmission: f32,
    /// Index of refraction (> 0).
    pub ior: f32,
    /// Thin-walled (no refraction or absorption inside).
    pub thin: bool,
    /// Absorption coefficient per metre inside the volume (zero: clear).
    pub sigma_a: Vec3,
}

impl Shading {
    /// Normal-incidence reflectance: `((ior - 1) / (ior + 1))²` for dielectrics, blended to
    /// the base colour by metalness (glTF's F0).
    #[must_use]
    pub fn f0(&self) -> Vec3 {
        let r = ((self.ior - 1.0) / (self.ior + 1.0)).powi(2);
        Vec3::splat(r).lerp(self.base, self.metallic)
    }

    /// True when the specular lobe is a perfect mirror.
    #[must_use]
    pub fn is_smooth(&self) -> bool {
        self.roughness < SMOOTH_ROUGHNESS
    }
}

/// Texture `r` at surface `s` (on the UV set it names: 1 is TEXCOORD_1, any other 0).
fn tex(world: &World, r: Option<TextureRef>, s: &Surface, srgb: bool) -> Option<glam::Vec4> {
    let r = r?;
    let uv = if r.tex_coord == 1 { s.uv1 } else { s.uv };
    world.textures.get(r.texture).map(|t| sample(t, r.uv(uv), srgb))
}

/// The absorption coefficient of KHR_materials_volume: `-ln(colour) / distance` per channel
/// (0 for an infinite distance or a white colour; a black channel absorbs strongly).
fn sigma_a(m: &Material) -> Vec3 {
    if !(m.attenuation_distance.is_finite() && m.attenuation_distance > 0.0) {
        return Vec3::ZERO;
    }
    let c = m.attenuation_color.clamp(Vec3::splat(1e-4), Vec3::ONE);
    Vec3::new(-c.x.ln(), -c.y.ln(), -c.z.ln()) / m.attenuation_distance
}

/// Evaluates material `s.material` at surface `s`: factors times textures (each on its UV
/// set and KHR_texture_transform) times the vertex colour for the base colour.
#[must_use]
pub fn shade(world: &World, s: &Surface) -> Shading {
    let m = world.material(s.material);
    let mut base = m.base_color.truncate() * s.color.truncate();
    if let Some(t) = tex(world, m.base_color_texture, s, true) {
        base *= t.truncate();
    }
    let (mut metallic, mut roughness) = (m.metallic, m.roughness);
    if let Some(t) = tex(world, m.metallic_roughness_texture, s, false) {
        roughness *= t.y;
        metallic *= t.z;
    }
    let mut emission = m.emissive * m.emissive_strength.max(0.0);
    if emission != Vec3::ZERO {
        if let Some(t) = tex(world, m.emissive_texture, s, true) {
            emission *= t.truncate();
        }
    }
    let ior = if m.ior.is_finite() && m.ior > 0.0 { m.ior } else { 1.5 };
    Shading {
        base: base.clamp(Vec3::ZERO, Vec3::ONE),
        metallic: metallic.clamp(0.0, 1.0),
        roughness: roughness.clamp(0.0, 1.0),
        emission: emission.max(Vec3::ZERO),
        transmission: m.transmission.clamp(0.0, 1.0),
        ior,
        thin: m.thickness <= 0.0,
        sigma_a: sigma_a(m),
    }
}

/// Beer-Lambert transmittance over `dist` metres through absorption `sigma_a`.
#[inline]
#[must_use]
pub fn beer(sigma_a: Vec3, dist: f32) -> Vec3 {
    if sigma_a == Vec3::ZERO {
        return Vec3::ONE;
    }
    Vec3::new((-sigma_a.x * dist).exp(), (-sigma_a.y * dist).exp(), (-sigma_a.z * dist).exp())
}
