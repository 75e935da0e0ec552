//! The rough dielectric branch of [`Bsdf`]: GGX microfacet reflection and transmission
//! (Walter et al. 2007, "Microfacet Models for Refraction through Rough Surfaces"), sampled
//! by visible normals (Heitz 2018) and a Fresnel choice per microfacet.
//!
//! - Relative index `eta = n_far / n_viewer` ([`Bsdf`]'s `eta`); `wo` must lie above the
//!   viewer-side shading normal. From inside, microfacets past the critical angle reflect
//!   everything (total internal reflection: `F = 1`, no transmission).
//! - Transmission omits the `1 / eta²` radiance compression, as the smooth lobe does: a path
//!   that enters and leaves a closed volume gets `eta²` and `1 / eta²`, which cancel, so the
//!   renderer carries throughput and smooth and rough glass agree. A sampled transmission
//!   thus weighs `base * G1(wi)`, a reflection `G1(wi)` (times the lobe mixture).
//! - Thin-walled surfaces: the GGX reflection lobe with `eta = ior`, and transmission kept a
//!   straight-through delta (`wi = -wo`, weight `base`, probability `1 - F(wo·h)` for the
//!   sampled microfacet, so `1 - E[F]` on average). The two rough interfaces of a thin wall
//!   would blur the transmitted image a little; that spread is neglected, which keeps thin
//!   sheets (leaves, windows) crisp and their transmission free of light-sampling noise.

use super::{fresnel_dielectric, ggx_d, reflect, refract, sample_vndf, smith_g1, Bsdf, BsdfSample};
use crate::sampling::{basis, Rng};
use glam::Vec3;

/// Squared generalised-half-vector denominators below this count as degenerate (the
/// refraction Jacobian would blow up); such directions get zero value and pdf.
const MIN_DENOM2: f32 = 1e-12;

impl Bsdf {
    /// The rough dielectric's `f * |cos(n, wi)|` and pdf (sr⁻¹) within its branch (not yet
    /// scaled by the branch probability), for `nv = n·wo > 0` and `nl = n·wi != 0`:
    /// reflection for `nl > 0`, transmission for `nl < 0` (zero for thin walls, whose
    /// transmission is a delta). Zero for back-facing microfacets, total internal reflection
    /// and degenerate half vectors.
    pub(super) fn eval_dielectric(&self, wo: Vec3, wi: Vec3, nv: f32, nl: f32) -> (Vec3, f32) {
        let zero = (Vec3::ZERO, 0.0);
        let (a2, eta) = (self.a2, self.eta);
        if nl > 0.0 {
            let h = (wo + wi).normalize_or_zero();
            let (oh, nh) = (wo.dot(h), self.n.dot(h));
            if oh <= 0.0 || nh <= 0.0 {
                return zero;
            }
            let fr = fresnel_dielectric(oh, eta);
            let dg1 = ggx_d(nh, a2) * smith_g1(nv, a2);
            let pdf = fr * dg1 / (4.0 * nv);
            let value = pdf * smith_g1(nl, a2);
            return if value.is_finite() && pdf.is_finite() { (Vec3::splat(value), pdf) } else { zero };
        }
        if self.sh.thin {
            return zero;
        }
        // Generalised half vector (Walter eq. 16), turned to the viewer's side.
        let h = (wo + wi * eta).normalize_or_zero();
        let h = if self.n.dot(h) < 0.0 { -h } else { h };
        let (oh, ih, nh) = (wo.dot(h), wi.dot(h), self.n.dot(h));
        if oh <= 0.0 || ih >= 0.0 || nh <= 0.0 {
            return zero;
        }
        let denom = oh + eta * ih;
        let denom2 = denom * denom;
        if denom2.is_nan() || denom2 < MIN_DENOM2 {
            return zero;
        }
        let fr = fresnel_dielectric(oh, eta);
        if fr >= 1.0 {
            return zero;
        }
        // dω_h / dω_i, the Jacobian of the refracted half vector (Walter eq. 17).
        let jacobian = eta * eta * -ih / denom2;
        let pdf = (1.0 - fr) * smith_g1(nv, a2) * oh * ggx_d(nh, a2) / nv * jacobian;
        let value = pdf * smith_g1(-nl, a2);
        if value.is_finite() && pdf.is_finite() {
            (self.sh.base * value, pdf)
        } else {
            zero
        }
    }

    /// Samples the rough dielectric branch: a visible microfacet normal, then reflection
    /// with probability `F(wo·h)`, else refraction through it (or straight through for thin
    /// walls). `None` when `wo` is not above the shading normal, when the scattered direction
    /// ends on the wrong side of the macro surface (energy GGX single scattering loses), or
    /// for NaN input.
    pub(super) fn sample_rough_dielectric(&self, wo: Vec3, rng: &mut Rng) -> Option<BsdfSample> {
        let nv = self.n.dot(wo);
        if nv.is_nan() || nv <= 1e-6 {
            return None;
        }
        let (t, b) = basis(self.n);
        let local = Vec3::new(wo.dot(t), wo.dot(b), nv);
        let hl = sample_vndf(local, self.a2.sqrt(), rng.next_vec2());
        let h = t * hl.x + b * hl.y + self.n * hl.z;
        let oh = wo.dot(h);
        if oh.is_nan() || oh <= 0.0 {
            return None;
        }
        let fr = fresnel_dielectric(oh, self.eta);
        let wi = if rng.next_f32() < fr {
            let wi = reflect(wo, h);
            if wi.dot(self.n) <= 0.0 {
                return None;
            }
            wi
        } else if self.sh.thin {
            return Some(BsdfSample { wi: -wo, weight: self.sh.base, pdf: 0.0, transmitted: true });
        } else {
            let wi = refract(wo, h, self.eta)?;
            if wi.dot(self.n) >= 0.0 {
                return None;
            }
            wi
        };
        self.weighted(wo, wi)
    }
}
