//! Whitted ray tracing: direct light from punctual lights with shadow rays, an unoccluded
//! environment ambient term, mirror reflection weighted by Fresnel, refraction through
//! dielectrics with exact Fresnel and Beer absorption, up to `max_depth` bounces.

use super::Tracer;
use crate::bsdf::{fresnel_dielectric, fresnel_schlick, reflect, refract};
use crate::material::{beer, shade, Shading};
use crate::world::Surface;
use glam::Vec3;
use kinema_bvh::Ray;

/// Branches whose weight falls below this are not traced.
const CUTOFF: f32 = 0.01;

/// Punctual lights sampled together before their shadow rays are traced.
const LIGHT_BATCH: usize = 8;

/// Radiance along camera ray `ray`.
pub(crate) fn radiance(tr: &mut Tracer, ray: &Ray) -> Vec3 {
    trace(tr, ray, 0, Vec3::ONE)
}

/// Radiance arriving at `ray.origin` along `ray`; `weight` is what the caller multiplies it
/// by (for the cut-off).
fn trace(tr: &mut Tracer, ray: &Ray, depth: u32, weight: Vec3) -> Vec3 {
    let Some(hit) = tr.closest(ray, depth == 0) else {
        return tr.env_radiance(ray.dir);
    };
    let s = tr.world.surface(ray, &hit);
    let sh = shade(tr.world, &s);
    let wo = -ray.dir;
    let p_trans = sh.transmission * (1.0 - sh.metallic);
    let mut l = sh.emission;
    if p_trans > 0.0 {
        l += p_trans * dielectric(tr, &s, &sh, wo, depth, weight * p_trans);
    }
    if p_trans < 1.0 {
        l += opaque(tr, &s, &sh, wo, depth, weight);
    }
    if !s.front && p_trans > 0.0 && !sh.thin {
        l *= beer(sh.sigma_a, hit.t);
    }
    l
}

/// Reflection and refraction at a smooth dielectric (thin-walled: straight through).
fn dielectric(tr: &mut Tracer, s: &Surface, sh: &Shading, wo: Vec3, depth: u32, weight: Vec3) -> Vec3 {
    if depth >= tr.settings.max_depth {
        return Vec3::ZERO;
    }
    let n = s.facing_ns();
    let eta = if sh.thin {
        1.0
    } else if s.front {
        sh.ior
    } else {
        1.0 / sh.ior
    };
    let cos = wo.dot(n).max(0.0);
    let refr = if sh.thin { Some(-wo) } else { refract(wo, n, eta) };
    let f = if refr.is_some() { fresnel_dielectric(cos, eta) } else { 1.0 };
    let mut l = Vec3::ZERO;
    if (weight * f).max_element() > CUTOFF {
        l += f * secondary(tr, s, reflect(wo, n), depth, weight * f);
    }
    if let Some(t) = refr {
        let w = weight * (1.0 - f) * sh.base;
        if w.max_element() > CUTOFF {
            l += (1.0 - f) * sh.base * secondary(tr, s, t, depth, w);
        }
    }
    l
}

/// Direct light, ambient and mirror reflection of the opaque part of a material.
fn opaque(tr: &mut Tracer, s: &Surface, sh: &Shading, wo: Vec3, depth: u32, weight: Vec3) -> Vec3 {
    let n = s.facing_ns();
    let ng = if s.front { s.ng } else { -s.ng };
    let opaque = 1.0 - sh.transmission * (1.0 - sh.metallic);
    let lobe = Lobe::new(sh, n, wo, opaque);
    let mut l = Vec3::ZERO;
    // Light samples and BRDF values first, a batch at a time, then the shadow rays: the
    // square roots and divisions of several lights overlap instead of each waiting for the
    // previous light's shadow ray.
    for lights in tr.world.lights.punctual.chunks(LIGHT_BATCH) {
        let mut lit = [(Vec3::ZERO, Vec3::ZERO, 0.0f32); LIGHT_BATCH];
        let mut n_lit = 0;
        for light in lights {
            let Some(ls) = light.sample(s.p, None) else { continue };
            let nl = ls.wi.dot(n);
            if ls.wi.dot(ng) <= 0.0 || nl <= 0.0 {
                continue;
            }
            let f = lobe.eval_cos(wo, ls.wi, nl);
            if f.max_element() <= 0.0 {
                continue;
            }
            lit[n_lit] = (f * ls.irradiance, ls.wi, ls.dist);
            n_lit += 1;
        }
        for &(contribution, wi, dist) in &lit[..n_lit] {
            let shadow = Ray::with_range(s.spawn(wi), wi, 0.0, dist * (1.0 - 1e-4));
            if !tr.occluded(&shadow) {
                l += contribution;
            }
        }
    }
    let diffuse = sh.base * (1.0 - sh.metallic) * opaque;
    l += diffuse * tr.env_ambient(n) * tr.settings.ambient;
    // Schlick with glTF's F0 (the base colour blended in by metalness); no reflection at all
    // for an index-matched dielectric (ior 1, metallic 0), whose F0 is exactly 0.
    let f0 = lobe.f0;
    let spec = if f0 == Vec3::ZERO { Vec3::ZERO } else { fresnel_schlick(f0, wo.dot(n)) * opaque };
    let gloss = (1.0 - sh.roughness).powi(2);
    let r = reflect(wo, n);
    let w = spec * gloss;
    let traced = depth < tr.settings.max_depth && (weight * w).max_element() > CUTOFF && r.dot(ng) > 0.0;
    if traced {
        l += w * secondary(tr, s, r, depth, weight * w);
    }
    let unresolved = if traced { spec * (1.0 - gloss) } else { spec };
    l + unresolved * tr.env_ambient(r) * tr.settings.ambient
}

/// Traces the secondary ray leaving `s` in unit direction `dir`.
fn secondary(tr: &mut Tracer, s: &Surface, dir: Vec3, depth: u32, weight: Vec3) -> Vec3 {
    let ray = Ray::new(s.spawn(dir), dir);
    trace(tr, &ray, depth + 1, weight)
}

/// The opaque lobes for direct light, precomputed once per hit: Lambert plus GGX with
/// Schlick Fresnel and the Schlick-GGX masking approximation (cheaper than the path
/// tracer's exact terms; Whitted needs no pdf).
struct Lobe {
    n: Vec3,
    diffuse: Vec3,
    /// Normal-incidence reflectance (not scaled by the opaque fraction).
    f0: Vec3,
    /// The opaque fraction of the material (1 - transmission of its dielectric part).
    opaque: f32,
    a2: f32,
    k: f32,
    /// `G1(v) / (4 n·v)`, the view-dependent factor of the specular term.
    view: f32,
    smooth: bool,
}

impl Lobe {
    fn new(sh: &Shading, n: Vec3, wo: Vec3, opaque: f32) -> Self {
        let alpha = sh.roughness * sh.roughness;
        let k = alpha * 0.5;
        let nv = n.dot(wo).max(1e-4);
        Lobe {
            n,
            diffuse: sh.base * ((1.0 - sh.metallic) * opaque * std::f32::consts::FRAC_1_PI),
            f0: sh.f0(),
            opaque,
            a2: (alpha * alpha).max(1e-7),
            k,
            view: 1.0 / (4.0 * (nv * (1.0 - k) + k)),
            smooth: sh.is_smooth(),
        }
    }

    /// `f * cos` for light from `wi` with `nl = n·wi > 0`: one square root, one division.
    #[inline]
    fn eval_cos(&self, wo: Vec3, wi: Vec3, nl: f32) -> Vec3 {
        let diffuse = self.diffuse * nl;
        if self.smooth {
            return diffuse;
        }
        let sum = wo + wi;
        let inv_len = sum.length_squared().max(1e-12).sqrt().recip();
        let nh = (self.n.dot(sum) * inv_len).max(0.0);
        let vh = (wo.dot(sum) * inv_len).clamp(0.0, 1.0);
        let d = nh * nh * (self.a2 - 1.0) + 1.0;
        // D * G1(l) * G1(v) / (4 nv nl) * nl with Schlick-GGX G1(x) = x / (x (1 - k) + k).
        let spec =
            self.opaque * self.a2 * nl * self.view / (std::f32::consts::PI * d * d * (nl * (1.0 - self.k) + self.k));
        let m = (1.0 - vh).powi(5);
        diffuse + (self.f0 + (Vec3::ONE - self.f0) * m) * spec
    }
}
