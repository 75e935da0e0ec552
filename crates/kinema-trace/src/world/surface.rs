//! The full surface record at a hit, built only for the closest hit.

use super::query::{Target, WorldHit};
use super::{World, DEFAULT_MATERIAL};
use crate::texture::sample;
use glam::{Vec2, Vec3, Vec4};
use kinema_bvh::Ray;
use kinema_scene::TextureRef;

/// Relative size of the secondary-ray offset: origins move `OFFSET_REL * max(1, |p|_inf)`
/// along the geometric normal, so the offset grows with the hit point's magnitude (float
/// spacing grows with it too).
pub const OFFSET_REL: f32 = 1.0 / 16384.0;

/// Shading data at a hit point, in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// The hit point.
    pub p: Vec3,
    /// Unit geometric normal, turned to agree with the shading normal (the "outside").
    pub ng: Vec3,
    /// Unit shading normal: interpolated (deformed) vertex normals, bent by the material's
    /// normal texture if it has one (never to below the geometric surface), or `ng` where the
    /// mesh has none or they degenerate.
    pub ns: Vec3,
    /// Texture coordinates (TEXCOORD_0; spherical for spheres; world x, z for planes).
    pub uv: Vec2,
    /// TEXCOORD_1 where the mesh has it, else `uv`.
    pub uv1: Vec2,
    /// Interpolated COLOR_0 (linear RGBA), white where the mesh has none.
    pub color: Vec4,
    /// Hit coordinates as in [`WorldHit`].
    pub bary: Vec2,
    /// Material index, or `u32::MAX` for the default material.
    pub material: u32,
    /// True when the ray arrived from the side `ng` points to.
    pub front: bool,
    /// What was hit.
    pub target: Target,
}

impl Surface {
    /// An origin for a ray leaving the surface in direction `dir`: `p` moved off the surface
    /// to `dir`'s side by the magnitude-scaled offset ([`OFFSET_REL`]).
    #[inline]
    #[must_use]
    pub fn spawn(&self, dir: Vec3) -> Vec3 {
        let eps = OFFSET_REL * self.p.abs().max_element().max(1.0);
        if dir.dot(self.ng) >= 0.0 {
            self.p + self.ng * eps
        } else {
            self.p - self.ng * eps
        }
    }

    /// The shading normal on the side the ray came from.
    #[inline]
    #[must_use]
    pub fn facing_ns(&self) -> Vec3 {
        if self.front {
            self.ns
        } else {
            -self.ns
        }
    }
}

impl World {
    /// The surface record of `hit`, which must come from [`World::intersect`] on this world
    /// with `ray`. Degenerate triangles get a normal facing the ray.
    #[must_use]
    pub fn surface(&self, ray: &Ray, hit: &WorldHit) -> Surface {
        let bary = Vec2::new(hit.u, hit.v);
        let Local { p, ng, ns, uv, uv1, color, material } = match hit.target {
            Target::Triangle { inst, prim } => self.triangle_surface(inst as usize, prim as usize, bary),
            Target::Sphere(i) => self.sphere_surface(i as usize, ray, hit.t, bary),
            Target::Plane(i) => self.plane_surface(i as usize, ray, hit.t),
        };
        let ng = if ng.is_finite() && ng != Vec3::ZERO { ng } else { -ray.dir.normalize_or(Vec3::Z) };
        let ns = if ns.is_finite() && ns != Vec3::ZERO { ns } else { ng };
        let ng = if ng.dot(ns) < 0.0 { -ng } else { ng };
        let ns = match self.material(material).normal_texture {
            Some(t) => {
                let at = if t.tex_coord == 1 { uv1 } else { uv };
                self.normal_mapped(&t, hit, p, at, ns).filter(|m| m.dot(ng) > 0.0).unwrap_or(ns)
            }
            None => ns,
        };
        let front = ray.dir.dot(ng) < 0.0;
        Surface { p, ng, ns, uv, uv1, color, bary, material, front, target: hit.target }
    }

    /// `ns` bent by normal texture `t` at `uv`, in the frame `T` (along increasing `u`) made
    /// orthogonal to `ns`, `B = ±ns × T` (the sign that agrees with the frame's bitangent,
    /// glTF's "up in the image", i.e. towards decreasing `v`). The frame comes from the file's
    /// TANGENTs (bitangent `w * n × t`, moved to world space by the instance, mirroring
    /// included) where the mesh has them and is never posed; otherwise from the hit face's UV
    /// derivatives, which follow skinning and morphing without extra data. `None` where
    /// neither gives a frame (degenerate UVs, a sphere's poles).
    fn normal_mapped(&self, t: &TextureRef, hit: &WorldHit, p: Vec3, uv: Vec2, ns: Vec3) -> Option<Vec3> {
        let (t_hint, b_hint) = match hit.target {
            Target::Triangle { inst, prim } => self.triangle_frame(inst as usize, prim as usize, hit, t.tex_coord)?,
            Target::Sphere(i) => {
                let (dpdu, dpdv) = sphere_uv_derivatives(p - self.spheres.get(i as usize)?.center);
                (dpdu, -dpdv)
            }
            Target::Plane(_) => (Vec3::X, Vec3::NEG_Z),
        };
        let tangent = (t_hint - ns * ns.dot(t_hint)).try_normalize()?;
        let b = ns.cross(tangent);
        let b = if b.dot(b_hint) < 0.0 { -b } else { b };
        let tex = self.textures.get(t.texture)?;
        let c = sample(tex, t.uv(uv), false);
        let m = Vec3::new((2.0 * c.x - 1.0) * t.scale, (2.0 * c.y - 1.0) * t.scale, 2.0 * c.z - 1.0);
        (tangent * m.x + b * m.y + ns * m.z).try_normalize()
    }

    /// World-space tangent and bitangent directions of triangle `prim` of instance `inst` at
    /// `hit`: interpolated TANGENTs where the mesh has them, else `dp/du` and `-dp/dv` from
    /// its UV set `set`; `None` for a degenerate UV mapping.
    fn triangle_frame(&self, inst: usize, prim: usize, hit: &WorldHit, set: u32) -> Option<(Vec3, Vec3)> {
        let g = self.slots.get(inst).and_then(|s| s.geom).and_then(|g| self.geoms.get(g))?;
        let idx = g.indices.get(prim)?.map(|i| i as usize);
        let m = self.instances.get(inst)?.world_from_object.matrix3;
        let w = [1.0 - hit.u - hit.v, hit.u, hit.v];
        if !g.tangents.is_empty() && g.normals.len() == g.positions.len() {
            let t = idx.map(|i| g.tangents[i]);
            let tangent = (0..3).map(|k| t[k].truncate() * w[k]).sum::<Vec3>();
            let normal = (0..3).map(|k| g.normals[idx[k]] * w[k]).sum::<Vec3>();
            let bitangent = normal.cross(tangent) * t[0].w.signum();
            return Some((m.mul_vec3(tangent), m.mul_vec3(bitangent)));
        }
        let uvs = if set == 1 && !g.uvs1.is_empty() { &g.uvs1 } else { &g.uvs };
        let (p, uv) = (self.object_triangle(inst, prim)?, idx.map(|i| uvs[i]));
        let (e1, e2, d1, d2) = (p[1] - p[0], p[2] - p[0], uv[1] - uv[0], uv[2] - uv[0]);
        let det = d1.x * d2.y - d2.x * d1.y;
        if !det.is_normal() {
            return None;
        }
        let dpdu = (e1 * d2.y - e2 * d1.y) / det;
        let dpdv = (e2 * d1.x - e1 * d2.x) / det;
        Some((m.mul_vec3(dpdu), -m.mul_vec3(dpdv)))
    }

    fn triangle_surface(&self, inst: usize, prim: usize, b: Vec2) -> Local {
        let Some(g) = self.slots.get(inst).and_then(|s| s.geom).and_then(|g| self.geoms.get(g)) else {
            return Local::unknown(Vec3::ZERO, Vec2::ZERO);
        };
        let m = &self.instances[inst];
        let idx = g.indices[prim].map(|i| i as usize);
        let Some([v0, v1, v2]) = self.object_triangle(inst, prim) else {
            return Local::unknown(Vec3::ZERO, Vec2::ZERO);
        };
        let w = 1.0 - b.x - b.y;
        let p = m.world_from_object.transform_point3(v0 * w + v1 * b.x + v2 * b.y);
        let normal_m = m.object_from_world.matrix3.transpose();
        let ng = normal_m.mul_vec3((v1 - v0).cross(v2 - v0)).normalize_or_zero();
        let ns = if g.normals.len() == g.positions.len() {
            let n = g.normals[idx[0]] * w + g.normals[idx[1]] * b.x + g.normals[idx[2]] * b.y;
            normal_m.mul_vec3(n).normalize_or_zero()
        } else {
            ng
        };
        let ([uv, uv1], color) = g.attributes(prim, b);
        Local { p, ng, ns, uv, uv1, color, material: g.tri_material[prim] }
    }

    fn sphere_surface(&self, i: usize, ray: &Ray, t: f32, uv: Vec2) -> Local {
        let Some(s) = self.spheres.get(i) else { return Local::unknown(ray.at(t), uv) };
        let n = (ray.at(t) - s.center).normalize_or_zero();
        let material = s.material.filter(|&m| m < self.materials.len()).map_or(DEFAULT_MATERIAL, |m| m as u32);
        Local { p: s.center + n * s.radius, ng: n, ns: n, uv, uv1: uv, color: Vec4::ONE, material }
    }

    fn plane_surface(&self, i: usize, ray: &Ray, t: f32) -> Local {
        let pl = &self.planes[i];
        let p = ray.at(t);
        let p = p - pl.normal * (pl.normal.dot(p) - pl.offset);
        let material = pl.material.filter(|&m| m < self.materials.len()).map_or(DEFAULT_MATERIAL, |m| m as u32);
        let uv = Vec2::new(p.x, p.z);
        Local { p, ng: pl.normal, ns: pl.normal, uv, uv1: uv, color: Vec4::ONE, material }
    }
}

/// What each kind of primitive gives [`World::surface`] before the shared clean-up.
struct Local {
    p: Vec3,
    ng: Vec3,
    ns: Vec3,
    uv: Vec2,
    uv1: Vec2,
    color: Vec4,
    material: u32,
}

impl Local {
    /// A hit on data that is gone: zero normals (repaired by the caller), default material.
    fn unknown(p: Vec3, uv: Vec2) -> Self {
        Local { p, ng: Vec3::ZERO, ns: Vec3::ZERO, uv, uv1: uv, color: Vec4::ONE, material: DEFAULT_MATERIAL }
    }
}

/// Directions of increasing `u` (azimuth about +z) and `v` (polar angle from +z) on a sphere
/// at offset `d` from its centre, as [`kinema_bvh::Hit`] defines them (unnormalised).
fn sphere_uv_derivatives(d: Vec3) -> (Vec3, Vec3) {
    (Vec3::new(-d.y, d.x, 0.0), Vec3::new(d.x * d.z, d.y * d.z, -(d.x * d.x + d.y * d.y)))
}
