//! Ray/sphere test (the numerically careful form of Haines et al., Ray Tracing Gems ch. 7).

use crate::prep::RayPrep;
use glam::{Vec3, Vec4};
use std::f32::consts::PI;

/// Nearest `t` in `[tmin, tmax]` where the ray meets the sphere `(centre xyz, radius w)`, with
/// spherical `u, v` (see [`crate::Hit`]).
#[inline(always)]
pub(crate) fn sphere_hit(r: &RayPrep, s: Vec4, tmax: f32) -> Option<(f32, f32, f32)> {
    let t = sphere_t(r, s, tmax)?;
    let (u, v) = sphere_uv(r, s, t);
    Some((t, u, v))
}

/// [`sphere_hit`]'s `t` alone: what occlusion queries need, and what a closest-hit query
/// compares before it pays for [`sphere_uv`].
#[inline(always)]
pub(crate) fn sphere_t(r: &RayPrep, s: Vec4, tmax: f32) -> Option<f32> {
    let c = s.truncate();
    let rad = s.w;
    let f = r.org - c;
    let a = r.dir.length_squared();
    let bh = f.dot(r.dir);
    let l = f - (bh / a) * r.dir;
    let disc = a * (rad * rad - l.length_squared());
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let cc = f.length_squared() - rad * rad;
    let q = -bh - bh.signum() * disc.sqrt();
    let (mut t0, mut t1) = (cc / q, q / a);
    if t0 > t1 {
        std::mem::swap(&mut t0, &mut t1);
    }
    let t = if t0 >= r.tmin && t0 <= tmax {
        t0
    } else if t1 >= r.tmin && t1 <= tmax {
        t1
    } else {
        return None;
    };
    Some(t)
}

/// Spherical `u, v` of the point at `t` on the ray, about sphere `s`.
#[inline(always)]
pub(crate) fn sphere_uv(r: &RayPrep, s: Vec4, t: f32) -> (f32, f32) {
    spherical_uv(r.org + r.dir * t - s.truncate(), s.w)
}

/// Intersects `ray` with a sphere exactly as a BLAS does: `(t, u, v)` of the nearest hit in
/// `[ray.tmin, ray.tmax]` (`u, v` as in [`crate::Hit`]).
#[must_use]
pub fn intersect_sphere(ray: &crate::Ray, center: Vec3, radius: f32) -> Option<(f32, f32, f32)> {
    sphere_hit(&RayPrep::new(ray), center.extend(radius), ray.tmax)
}

#[inline(always)]
fn spherical_uv(p: Vec3, rad: f32) -> (f32, f32) {
    let mut u = p.y.atan2(p.x) / (2.0 * PI);
    if u < 0.0 {
        u += 1.0;
    }
    let z = if rad > 0.0 { (p.z / rad).clamp(-1.0, 1.0) } else { 0.0 };
    (u.min(1.0), z.acos() / PI)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Ray;

    #[test]
    fn hits_front_and_inside() {
        let s = Vec4::new(0.0, 0.0, 0.0, 1.0);
        let r = RayPrep::new(&Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 0.0, -2.0)));
        let (t, _, v) = sphere_hit(&r, s, f32::INFINITY).unwrap();
        assert!((t - 2.0).abs() < 1e-6);
        assert!(v.abs() < 1e-3, "north pole: v = 0, got {v}");
        let inside = RayPrep::new(&Ray::new(Vec3::ZERO, Vec3::X));
        let (t, _, _) = sphere_hit(&inside, s, f32::INFINITY).unwrap();
        assert!((t - 1.0).abs() < 1e-6);
        let miss = RayPrep::new(&Ray::new(Vec3::new(0.0, 2.0, 5.0), Vec3::NEG_Z));
        assert!(sphere_hit(&miss, s, f32::INFINITY).is_none());
    }

    #[test]
    fn far_sphere_stays_precise() {
        let s = Vec4::new(0.0, 0.0, -1.0e4, 1.0);
        let r = RayPrep::new(&Ray::new(Vec3::ZERO, Vec3::NEG_Z));
        let (t, _, _) = sphere_hit(&r, s, f32::INFINITY).unwrap();
        assert!((t - 9999.0).abs() < 1e-2);
    }
}
