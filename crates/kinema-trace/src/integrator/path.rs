//! Progressive path tracing: the layered BSDF (Lambert + GGX metallic-roughness + smooth or
//! rough dielectric), next-event estimation for punctual lights (soft shadows for lights with
//! a radius), emissive triangles chosen by power and an environment map sampled by
//! importance (both MIS with BSDF sampling, power heuristic), through rough transmission
//! too, Beer absorption inside dielectrics, Russian roulette after three bounces.
//!
//! Not modelled: Beer absorption along a shadow ray that runs inside a volume (a light inside
//! glass lit through its wall); the camera-side segment's absorption is applied as usual.

use super::Tracer;
use crate::bsdf::Bsdf;
use crate::material::{beer, shade};
use crate::sampling::Rng;
use crate::world::{Surface, Target, WorldHit};
use glam::Vec3;
use kinema_bvh::Ray;

/// Bounces before Russian roulette may end a path.
const RR_DEPTH: u32 = 3;

/// Radiance along camera ray `ray` (one path sample).
pub(crate) fn radiance(tr: &mut Tracer, ray: &Ray, rng: &mut Rng) -> Vec3 {
    let mut l = Vec3::ZERO;
    let mut beta = Vec3::ONE;
    let mut ray = *ray;
    let mut prev_pdf = 0.0f32;
    for depth in 0..=tr.settings.max_depth {
        let Some(hit) = tr.closest(&ray, depth == 0) else {
            l += beta * tr.env_radiance(ray.dir) * env_weight(tr, ray.dir, prev_pdf);
            break;
        };
        let s = tr.world.surface(&ray, &hit);
        let sh = shade(tr.world, &s);
        if !s.front && sh.transmission > 0.0 && !sh.thin {
            beta *= beer(sh.sigma_a, hit.t);
        }
        if sh.emission != Vec3::ZERO {
            l += beta * sh.emission * emission_weight(tr, &ray, &hit, &s, prev_pdf);
        }
        if depth == tr.settings.max_depth {
            break;
        }
        let wo = -ray.dir;
        let bsdf = Bsdf::new(&sh, s.facing_ns(), wo, s.front);
        if !bsdf.is_delta() {
            l += beta * direct(tr, &s, &bsdf, wo, rng);
        }
        let Some(bs) = bsdf.sample(wo, rng) else { break };
        beta *= bs.weight;
        prev_pdf = bs.pdf;
        ray = Ray::new(s.spawn(bs.wi), bs.wi);
        if depth >= RR_DEPTH {
            let q = beta.max_element().min(0.95);
            if q.is_nan() || rng.next_f32() >= q {
                break;
            }
            beta /= q;
        }
    }
    l
}

/// MIS weight of emission found by BSDF sampling (1 for camera rays, delta bounces and
/// emitters that next-event estimation never picks). The light pdf is that of the triangle
/// hit: its power-proportional area density converted to solid angle, `pdf_A * t² / cos_l`.
fn emission_weight(tr: &Tracer, ray: &Ray, hit: &WorldHit, s: &Surface, prev_pdf: f32) -> f32 {
    let Target::Triangle { inst, prim } = hit.target else { return 1.0 };
    if prev_pdf <= 0.0 {
        return 1.0;
    }
    let pdf_area = tr.world.lights.emissive_pdf_area(inst, prim);
    let cos_l = s.ng.dot(ray.dir).abs();
    if pdf_area.is_nan() || pdf_area <= 0.0 || cos_l <= 0.0 {
        return 1.0;
    }
    let light_pdf = pdf_area * hit.t * hit.t / cos_l;
    power(prev_pdf, light_pdf)
}

/// MIS weight of the environment found by BSDF sampling when next-event estimation samples
/// the map too (1 for camera rays, delta bounces and environments it does not sample).
fn env_weight(tr: &Tracer, dir: Vec3, prev_pdf: f32) -> f32 {
    match tr.sampled_env() {
        Some(env) if prev_pdf > 0.0 => power(prev_pdf, env.pdf(dir)),
        _ => 1.0,
    }
}

fn power(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 > 0.0 {
        a2 / (a2 + b2)
    } else {
        0.0
    }
}

/// True when next-event estimation may light `wi`: above the surface (viewer's side), or
/// below it for a BSDF that transmits diffusely; the geometric and shading normals must agree
/// on the side, so shadow rays leave from the side the BSDF scatters to.
fn lightable(bsdf: &Bsdf, ng: Vec3, wi: Vec3) -> bool {
    let (g, n) = (wi.dot(ng), wi.dot(bsdf.normal()));
    (g > 0.0 && n > 0.0) || (g < 0.0 && n < 0.0 && bsdf.transmits())
}

/// Next-event estimation: every punctual light, plus one emissive-triangle sample.
fn direct(tr: &mut Tracer, s: &Surface, bsdf: &Bsdf, wo: Vec3, rng: &mut Rng) -> Vec3 {
    let ng = if s.front { s.ng } else { -s.ng };
    let mut l = Vec3::ZERO;
    for i in 0..tr.world.lights.punctual.len() {
        let light = tr.world.lights.punctual[i];
        let u = rng.next_vec2();
        let Some(ls) = light.sample(s.p, Some(u)) else { continue };
        if !lightable(bsdf, ng, ls.wi) {
            continue;
        }
        let (f, _) = bsdf.eval(wo, ls.wi);
        if f.max_element() > 0.0 && visible(tr, s, ls.wi, ls.dist) {
            l += f * ls.irradiance;
        }
    }
    l + emissive(tr, s, bsdf, wo, ng, rng) + environment(tr, s, bsdf, wo, ng, rng)
}

/// One importance sample of the environment map, MIS-weighted against BSDF sampling; zero
/// without a sampled map.
fn environment(tr: &mut Tracer, s: &Surface, bsdf: &Bsdf, wo: Vec3, ng: Vec3, rng: &mut Rng) -> Vec3 {
    let Some(env) = tr.sampled_env() else { return Vec3::ZERO };
    let u = rng.next_vec2();
    let Some((wi, radiance, pdf)) = env.sample(u) else { return Vec3::ZERO };
    if pdf <= 0.0 || !lightable(bsdf, ng, wi) {
        return Vec3::ZERO;
    }
    let (f, pdf_b) = bsdf.eval(wo, wi);
    if f.max_element() <= 0.0 || radiance.max_element() <= 0.0 {
        return Vec3::ZERO;
    }
    let shadow = Ray::new(s.spawn(wi), wi);
    if tr.occluded(&shadow) {
        return Vec3::ZERO;
    }
    f * radiance * (power(pdf, pdf_b) / pdf)
}

fn visible(tr: &mut Tracer, s: &Surface, wi: Vec3, dist: f32) -> bool {
    let ray = Ray::with_range(s.spawn(wi), wi, 0.0, dist * (1.0 - 1e-3));
    !tr.occluded(&ray)
}

/// One sample of the emissive triangles (chosen by power, then uniform by area),
/// MIS-weighted against BSDF sampling.
fn emissive(tr: &mut Tracer, s: &Surface, bsdf: &Bsdf, wo: Vec3, ng: Vec3, rng: &mut Rng) -> Vec3 {
    let (u_sel, u) = (rng.next_f32(), rng.next_vec2());
    let Some(es) = tr.world.lights.sample_emissive(u_sel, u) else { return Vec3::ZERO };
    let to = es.p - s.p;
    let d2 = to.length_squared();
    if d2.is_nan() || d2 <= 0.0 {
        return Vec3::ZERO;
    }
    let dist = d2.sqrt();
    let wi = to / dist;
    let cos_l = es.n.dot(wi).abs();
    if cos_l.is_nan() || cos_l <= 0.0 || !lightable(bsdf, ng, wi) {
        return Vec3::ZERO;
    }
    let (f, pdf_b) = bsdf.eval(wo, wi);
    if f.max_element() <= 0.0 {
        return Vec3::ZERO;
    }
    let light_pdf = es.pdf_area * d2 / cos_l;
    let hit =
        WorldHit { t: dist, u: es.bary.x, v: es.bary.y, target: Target::Triangle { inst: es.inst, prim: es.prim } };
    let probe = Ray::new(s.p, wi);
    let le = shade(tr.world, &tr.world.surface(&probe, &hit)).emission;
    if le == Vec3::ZERO || !visible(tr, s, wi, dist) {
        return Vec3::ZERO;
    }
    f * le * power(light_pdf, pdf_b) / light_pdf
}
