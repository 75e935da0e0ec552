//! glTF alpha modes in ray queries. `MASK` surfaces exist where alpha reaches the cutoff;
//! `BLEND` surfaces stochastically, a hit with alpha `a` counting with probability `a`
//! (stochastic transparency, as pbrt-v4 does for alpha): the decision is a hash of the ray
//! and the primitive, so it is deterministic (the same image on any thread count, refit or
//! rebuilt), and partial coverage averages out over pixels, samples and frames. `OPAQUE`
//! ignores alpha. Only worlds with a `MASK` or `BLEND` material pay for any of this.

use super::query::{Target, WorldHit};
use super::World;
use crate::sampling::mix64;
use crate::texture::sample;
use glam::Vec2;
use kinema_bvh::Ray;
use kinema_scene::{AlphaMode, Material};

/// The most transparent surfaces one query looks through; past them the next hit counts as
/// opaque (a bound on the work of hostile files, not a limit real scenes reach).
pub(crate) const MAX_LAYERS: u32 = 256;

/// True when `m`'s alpha mode can make any of its surface transparent.
pub(crate) fn needs_alpha_test(m: &Material) -> bool {
    m.alpha_mode != AlphaMode::Opaque
}

impl World {
    /// The closest hit of `ray` that is covered (see the module notes), given the closest hit
    /// `first` of a query, and that query `again` for a shorter range.
    pub(crate) fn first_covered(
        &self,
        ray: &Ray,
        first: Option<WorldHit>,
        mut again: impl FnMut(&Ray) -> Option<WorldHit>,
    ) -> Option<WorldHit> {
        let mut hit = first;
        let mut r = *ray;
        for _ in 0..MAX_LAYERS {
            let h = hit?;
            if self.covers(ray, &h) {
                return Some(h);
            }
            r.tmin = h.t.next_up();
            if r.tmin.is_nan() || r.tmin > r.tmax {
                return None;
            }
            hit = again(&r);
        }
        hit
    }

    /// True when the surface at `hit` (a hit of `ray`) is there under its material's alpha.
    pub(crate) fn covers(&self, ray: &Ray, hit: &WorldHit) -> bool {
        let (material, uvs, vertex_alpha) = self.material_and_uv(ray, hit);
        let m = self.material(material);
        let alpha = || {
            let tex = m.base_color_texture.and_then(|t| self.textures.get(t.texture).map(|x| (t, x)));
            let at = |t: kinema_scene::TextureRef| if t.tex_coord == 1 { uvs[1] } else { uvs[0] };
            let a = m.base_color.w * vertex_alpha * tex.map_or(1.0, |(t, x)| sample(x, t.uv(at(t)), true).w);
            if a.is_nan() {
                1.0
            } else {
                a
            }
        };
        match m.alpha_mode {
            AlphaMode::Opaque => true,
            AlphaMode::Mask => alpha() >= m.alpha_cutoff,
            AlphaMode::Blend => {
                let a = alpha();
                a >= 1.0 || (a > 0.0 && coverage_hash(ray, hit) < a)
            }
        }
    }

    /// Material, texture coordinates of sets 0 and 1, and the vertex colour's alpha at `hit`,
    /// without the rest of the surface record.
    fn material_and_uv(&self, ray: &Ray, hit: &WorldHit) -> (u32, [Vec2; 2], f32) {
        let fallback = (super::DEFAULT_MATERIAL, [Vec2::ZERO; 2], 1.0);
        match hit.target {
            Target::Triangle { inst, prim } => {
                let Some(g) = self.slots.get(inst as usize).and_then(|s| s.geom).and_then(|g| self.geoms.get(g)) else {
                    return fallback;
                };
                let Some(&material) = g.tri_material.get(prim as usize) else { return fallback };
                let (uvs, color) = g.attributes(prim as usize, Vec2::new(hit.u, hit.v));
                (material, uvs, color.w)
            }
            Target::Sphere(i) => {
                let m = self.spheres.get(i as usize).and_then(|s| s.material);
                (self.checked_material(m), [Vec2::new(hit.u, hit.v); 2], 1.0)
            }
            Target::Plane(i) => {
                let p = ray.at(hit.t);
                let m = self.planes.get(i as usize).and_then(|pl| pl.material);
                (self.checked_material(m), [Vec2::new(p.x, p.z); 2], 1.0)
            }
        }
    }

    fn checked_material(&self, m: Option<usize>) -> u32 {
        m.filter(|&m| m < self.materials.len()).map_or(super::DEFAULT_MATERIAL, |m| m as u32)
    }
}

/// A uniform number in `[0, 1)` fixed by the ray and the primitive it hit.
fn coverage_hash(ray: &Ray, hit: &WorldHit) -> f32 {
    let (o, d) = (ray.origin, ray.dir);
    let mut h = mix64(u64::from(o.x.to_bits()) | u64::from(o.y.to_bits()) << 32);
    h = mix64(h ^ (u64::from(o.z.to_bits()) | u64::from(d.x.to_bits()) << 32));
    h = mix64(h ^ (u64::from(d.y.to_bits()) | u64::from(d.z.to_bits()) << 32));
    let id = match hit.target {
        Target::Triangle { inst, prim } => u64::from(inst) << 32 | u64::from(prim),
        Target::Sphere(i) => 1 << 62 | u64::from(i),
        Target::Plane(i) => 2 << 62 | u64::from(i),
    };
    (mix64(h ^ id) >> 40) as f32 * (1.0 / 16_777_216.0)
}
