//! Scattering: Fresnel terms, the GGX microfacet lobe, and the layered glTF-style BSDF the
//! path tracer samples (Lambert + GGX metallic-roughness + a dielectric that is smooth below
//! [`SMOOTH_ROUGHNESS`](crate::material::SMOOTH_ROUGHNESS) and a GGX microfacet BRDF + BTDF
//! above it, Walter et al. 2007).
//!
//! Conventions: directions are unit vectors pointing away from the surface (`wo` towards the
//! viewer, `wi` towards where light comes from); values are `f * |cos(n, wi)|` (sr⁻¹) and pdfs
//! are per steradian of `wi`.

mod dielectric;
#[cfg(test)]
mod tests;

use crate::material::Shading;
use crate::sampling::{basis, cosine_hemisphere, Rng};
use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, PI};

/// `|eta - 1|` below which a dielectric counts as index-matched: it cannot bend light at any
/// roughness, so its transmission is a straight-through delta lobe.
const INDEX_MATCHED: f32 = 1e-3;

/// Schlick's approximation with normal-incidence reflectance `f0`.
#[inline]
#[must_use]
pub fn fresnel_schlick(f0: Vec3, cos: f32) -> Vec3 {
    let m = (1.0 - cos.clamp(0.0, 1.0)).powi(5);
    f0 + (Vec3::ONE - f0) * m
}

/// Exact unpolarised Fresnel reflectance of a dielectric interface for incidence cosine
/// `cos_i` (> 0, on the incident side) and relative index `eta = n_transmitted / n_incident`.
/// 1 under total internal reflection; 0 for `eta == 1`.
#[inline]
#[must_use]
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    if eta == 1.0 {
        return 0.0;
    }
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// Mirror of `wo` (pointing away from the surface) about `n`.
#[inline]
#[must_use]
pub fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    2.0 * wo.dot(n) * n - wo
}

/// Refraction of `wo` (pointing away from the surface, on `n`'s side) into the other side,
/// with `eta = n_transmitted / n_incident`; `None` under total internal reflection.
#[inline]
#[must_use]
pub fn refract(wo: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = wo.dot(n);
    let sin2_t = (1.0 - cos_i * cos_i).max(0.0) / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((-wo / eta + n * (cos_i / eta - cos_t)).normalize())
}

/// GGX normal distribution for `cos_h = n·h` and `alpha = roughness²`.
#[inline]
fn ggx_d(cos_h: f32, a2: f32) -> f32 {
    let d = cos_h * cos_h * (a2 - 1.0) + 1.0;
    a2 / (PI * d * d)
}

/// Smith masking for one direction with cosine `c`.
#[inline]
fn smith_g1(c: f32, a2: f32) -> f32 {
    2.0 * c / (c + (a2 + (1.0 - a2) * c * c).sqrt())
}

/// Visible-normal sample (Heitz 2018) for `wo` in the local frame (z = normal).
fn sample_vndf(wo: Vec3, alpha: f32, u: Vec2) -> Vec3 {
    let vh = Vec3::new(alpha * wo.x, alpha * wo.y, wo.z).normalize();
    let lensq = vh.x * vh.x + vh.y * vh.y;
    let t1 = if lensq > 0.0 { Vec3::new(-vh.y, vh.x, 0.0) / lensq.sqrt() } else { Vec3::X };
    let t2 = vh.cross(t1);
    let r = u.x.sqrt();
    let phi = 2.0 * PI * u.y;
    let p1 = r * phi.cos();
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * r * phi.sin();
    let nh = t1 * p1 + t2 * p2 + vh * (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
    Vec3::new(alpha * nh.x, alpha * nh.y, nh.z.max(1e-6)).normalize()
}

fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

/// A sampled direction with its weight `f * cos / pdf`.
#[derive(Clone, Copy, Debug)]
pub struct BsdfSample {
    /// Unit direction the light arrives from (the new ray's direction).
    pub wi: Vec3,
    /// `f * |cos| / pdf`.
    pub weight: Vec3,
    /// Solid-angle pdf (sr⁻¹) of the whole BSDF for `wi`, as [`Bsdf::eval`] gives it; 0 for
    /// a delta choice (mirror, smooth or index-matched dielectric, thin-walled transmission).
    pub pdf: f32,
    /// The ray passed into the other side of the surface.
    pub transmitted: bool,
}

/// The BSDF at one shading point: `n` is the shading normal on the viewer's side.
#[derive(Clone, Copy, Debug)]
pub struct Bsdf {
    n: Vec3,
    sh: Shading,
    a2: f32,
    /// Probability of the dielectric (transmission) branch.
    p_trans: f32,
    /// Probability of the specular lobe within the opaque branch.
    p_spec: f32,
    /// Relative index `n_other / n_viewer` of the dielectric branch (`ior` from outside or for
    /// thin walls, `1 / ior` from inside).
    eta: f32,
}

impl Bsdf {
    /// The BSDF of `sh` at a point with viewer-side shading normal `n` seen from `wo`.
    /// `outside` says whether the viewer is on the surface's outer side.
    #[must_use]
    pub fn new(sh: &Shading, n: Vec3, wo: Vec3, outside: bool) -> Self {
        let alpha = sh.roughness * sh.roughness;
        let p_trans = sh.transmission * (1.0 - sh.metallic);
        let c = n.dot(wo).max(0.0);
        let fs = luminance(fresnel_dielectric(c, sh.ior).lerp_vec(fresnel_schlick(sh.base, c), sh.metallic));
        let fd = luminance(sh.base) * (1.0 - sh.metallic);
        let p_spec = if fs + fd > 0.0 { (fs / (fs + fd)).clamp(0.0, 1.0) } else { 0.5 };
        // A floor keeps the specular lobe sampled where it matters; a lobe with (almost) no
        // Fresnel weight is never sampled, so a pure Lambert material has zero variance.
        let p_spec = if fs > 1e-4 { p_spec.max(0.05) } else { 0.0 };
        let eta = if outside || sh.thin { sh.ior } else { 1.0 / sh.ior };
        Bsdf { n, sh: *sh, a2: (alpha * alpha).max(1e-7), p_trans, p_spec, eta }
    }

    /// The viewer-side shading normal the BSDF was made with.
    #[must_use]
    pub fn normal(&self) -> Vec3 {
        self.n
    }

    /// True when no lobe can be evaluated for light sampling: a perfect mirror, or a fully
    /// transmissive dielectric that is smooth or index-matched (`ior` ≈ 1). A rough
    /// dielectric (thin-walled included: its reflection lobe is rough) is not delta.
    #[must_use]
    pub fn is_delta(&self) -> bool {
        (self.p_trans >= 1.0 && self.dielectric_is_delta()) || (self.sh.is_smooth() && self.sh.metallic >= 1.0)
    }

    /// True when [`Bsdf::eval`] can be non-zero for `wi` on the far side of the surface (a
    /// rough, non-thin dielectric with some transmission).
    #[must_use]
    pub fn transmits(&self) -> bool {
        self.p_trans > 0.0 && !self.sh.thin && !self.dielectric_is_delta()
    }

    /// The dielectric branch is a pair of delta lobes (smooth, or index-matched).
    fn dielectric_is_delta(&self) -> bool {
        self.sh.is_smooth() || (self.eta - 1.0).abs() < INDEX_MATCHED
    }

    fn fresnel(&self, cos: f32) -> Vec3 {
        Vec3::splat(fresnel_dielectric(cos, self.sh.ior)).lerp(fresnel_schlick(self.sh.base, cos), self.sh.metallic)
    }

    /// `f * |cos(n, wi)|` (sr⁻¹, per channel) and the solid-angle pdf (sr⁻¹) that
    /// [`Bsdf::sample`] gives `wi`, for the non-delta lobes only: the opaque lobes above the
    /// surface, and the rough dielectric's reflection above and transmission below it. Zero
    /// (value and pdf) when `wo` is not above the shading normal, at grazing or NaN input, and
    /// for every delta lobe.
    #[must_use]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        let (nv, nl) = (self.n.dot(wo), self.n.dot(wi));
        if nv.is_nan() || nl.is_nan() || nv <= 0.0 || nl == 0.0 {
            return (Vec3::ZERO, 0.0);
        }
        let (mut value, mut pdf) = (Vec3::ZERO, 0.0);
        if self.p_trans > 0.0 && !self.dielectric_is_delta() {
            let (v, p) = self.eval_dielectric(wo, wi, nv, nl);
            value += v * self.p_trans;
            pdf += p * self.p_trans;
        }
        let opaque = 1.0 - self.p_trans;
        if nl < 0.0 || opaque <= 0.0 {
            return (value, pdf);
        }
        let h = (wo + wi).normalize();
        let vh = wo.dot(h).max(0.0);
        let f = self.fresnel(vh);
        let fd = Vec3::ONE - Vec3::splat(fresnel_dielectric(vh, self.sh.ior));
        let diffuse = self.sh.base * (1.0 - self.sh.metallic) * fd * FRAC_1_PI;
        let mut o_value = diffuse * nl;
        let mut o_pdf = (1.0 - self.p_spec) * nl * FRAC_1_PI;
        if !self.sh.is_smooth() {
            let nh = self.n.dot(h).max(0.0);
            let d = ggx_d(nh, self.a2);
            let g1v = smith_g1(nv, self.a2);
            o_value += f * (d * g1v * smith_g1(nl, self.a2) / (4.0 * nv));
            o_pdf += self.p_spec * g1v * d / (4.0 * nv);
        }
        (value + o_value * opaque, pdf + o_pdf * opaque)
    }

    /// Samples an incident direction for outgoing `wo`; `None` when the sample is absorbed
    /// (below the surface, or lost by a microfacet that sends it to the wrong side) or the
    /// input degenerates (`wo` not above the shading normal for a rough dielectric, NaN).
    pub fn sample(&self, wo: Vec3, rng: &mut Rng) -> Option<BsdfSample> {
        if !wo.is_finite() {
            return None;
        }
        if self.p_trans > 0.0 && rng.next_f32() < self.p_trans {
            if self.dielectric_is_delta() {
                return Some(self.sample_dielectric(wo, rng));
            }
            return self.sample_rough_dielectric(wo, rng);
        }
        let u = rng.next_vec2();
        let (t, b) = basis(self.n);
        let to_local = |v: Vec3| Vec3::new(v.dot(t), v.dot(b), v.dot(self.n));
        let wi = if rng.next_f32() < self.p_spec {
            if self.sh.is_smooth() {
                let wi = reflect(wo, self.n);
                let weight = self.fresnel(wo.dot(self.n).max(0.0)) / self.p_spec;
                return (wi.dot(self.n) > 0.0).then_some(BsdfSample { wi, weight, pdf: 0.0, transmitted: false });
            }
            let h = sample_vndf(to_local(wo), self.a2.sqrt(), u);
            let h = t * h.x + b * h.y + self.n * h.z;
            reflect(wo, h)
        } else {
            let l = cosine_hemisphere(u);
            t * l.x + b * l.y + self.n * l.z
        };
        // An opaque lobe's direction below the surface is absorbed: `eval` counts only the
        // mass above, so weighting it against the transmission lobe would bias the estimate.
        if wi.dot(self.n) <= 0.0 {
            return None;
        }
        self.weighted(wo, wi)
    }

    /// The sample of `wi` weighted by the whole BSDF's `f * |cos| / pdf` (one-sample MIS
    /// over the lobes); `None` for a zero or non-finite pdf or weight.
    fn weighted(&self, wo: Vec3, wi: Vec3) -> Option<BsdfSample> {
        let (f, pdf) = self.eval(wo, wi);
        if pdf.is_nan() || pdf <= 0.0 || !pdf.is_finite() {
            return None;
        }
        let weight = f / pdf;
        weight.is_finite().then_some(BsdfSample { wi, weight, pdf, transmitted: wi.dot(self.n) < 0.0 })
    }

    /// The smooth (or index-matched) dielectric: Fresnel-chosen mirror reflection or
    /// refraction (straight through for thin walls and `eta == 1`).
    fn sample_dielectric(&self, wo: Vec3, rng: &mut Rng) -> BsdfSample {
        let cos = wo.dot(self.n).max(0.0);
        let fr = fresnel_dielectric(cos, self.eta);
        if rng.next_f32() < fr {
            return BsdfSample { wi: reflect(wo, self.n), weight: Vec3::ONE, pdf: 0.0, transmitted: false };
        }
        let wi = if self.sh.thin { -wo } else { refract(wo, self.n, self.eta).unwrap_or(-wo) };
        BsdfSample { wi, weight: self.sh.base, pdf: 0.0, transmitted: true }
    }
}

trait LerpVec {
    fn lerp_vec(self, other: Vec3, t: f32) -> Vec3;
}

impl LerpVec for f32 {
    fn lerp_vec(self, other: Vec3, t: f32) -> Vec3 {
        Vec3::splat(self).lerp(other, t)
    }
}
