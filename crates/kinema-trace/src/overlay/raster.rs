//! Lines and dots drawn over a finished RGBA8 image, depth-tested against the traced hits:
//! a line point in front of (or on) the surface seen through its pixel is drawn solid, one
//! behind it dimmed.

use crate::camera::CameraRays;
use crate::World;
use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// Opacity of a line point hidden behind the surface its pixel shows.
pub(crate) const HIDDEN_ALPHA: f32 = 0.3;
/// A line point counts as in front when its distance is at most the hit's times this: box
/// edges lie on or outside the surface they bound, and round to either side of it.
const DEPTH_SLACK: f32 = 1.0 + 2e-3;

/// Per pixel of a `width x height` image where `wanted` is set: the distance to the first hit
/// of the pinhole ray through the pixel's centre, [`f32::INFINITY`] where it leaves the scene
/// (and where no line needs it). Row-major; rows in parallel.
pub(crate) fn depth_map(world: &World, rays: &CameraRays, (width, height): (u32, u32), wanted: &[bool]) -> Vec<f32> {
    let inv = Vec2::new(1.0 / width as f32, 1.0 / height as f32);
    let w = width.max(1) as usize;
    let mut depth = vec![f32::INFINITY; w * height as usize];
    depth.par_chunks_mut(w).zip(wanted.par_chunks(w)).enumerate().for_each(|(y, (row, want))| {
        for (x, (d, _)) in row.iter_mut().zip(want).enumerate().filter(|(_, (_, &w))| w) {
            let ndc = (Vec2::new(x as f32, y as f32) + 0.5) * inv;
            *d = world.intersect(&rays.pinhole_ray(ndc)).map_or(f32::INFINITY, |h| h.t);
        }
    });
    depth
}

/// The depth-map pixel under panel pixel `(x, y)` of a `panel` sized panel over a `depth`
/// sized trace.
pub(crate) fn depth_index(x: i64, y: i64, panel: (u32, u32), depth: (u32, u32)) -> usize {
    let dx = (x.max(0) as u64 * u64::from(depth.0) / u64::from(panel.0.max(1))) as usize;
    let dy = (y.max(0) as u64 * u64::from(depth.1) / u64::from(panel.1.max(1))) as usize;
    dy * depth.0 as usize + dx
}

/// Calls `f(x, y, p)` for every pixel of a `size` panel the segment `a`-`b` (world space)
/// covers, one per step along its longer screen axis, with the world point `p` drawn there;
/// clipped to the near plane and the panel.
pub(crate) fn walk_line(rays: &CameraRays, size: (u32, u32), a: Vec3, b: Vec3, mut f: impl FnMut(i64, i64, Vec3)) {
    let Some((a, b)) = clip_near(rays, a, b) else { return };
    let fsize = Vec2::new(size.0 as f32, size.1 as f32);
    let (Some((na, za)), Some((nb, zb))) = (rays.project(a, 0.0), rays.project(b, 0.0)) else { return };
    let (pa, pb) = (na * fsize, nb * fsize);
    let Some((s0, s1)) = clip_to_rect(pa, pb, fsize) else { return };
    let steps = ((pb - pa) * (s1 - s0)).abs().max_element().ceil().clamp(1.0, 1e5) as u32;
    let perspective = !rays.is_orthographic();
    for i in 0..=steps {
        let s = s0 + (s1 - s0) * i as f32 / steps as f32;
        let px = pa.lerp(pb, s);
        let (x, y) = (px.x.floor() as i64, px.y.floor() as i64);
        if x < 0 || y < 0 || x >= i64::from(size.0) || y >= i64::from(size.1) {
            continue;
        }
        // Screen-space `s` to the world point: 1/depth is linear on the screen.
        let p = if perspective {
            let w = (1.0 - s) / za + s / zb;
            (a * ((1.0 - s) / za) + b * (s / zb)) / w
        } else {
            a.lerp(b, s)
        };
        f(x, y, p);
    }
}

/// The panel pixel a joint dot of world point `p` is centred on, if it is in view.
pub(crate) fn dot_centre(rays: &CameraRays, size: (u32, u32), p: Vec3) -> Option<(i64, i64)> {
    let (ndc, _) = rays.project(p, near_of(rays, p))?;
    let c = ndc * Vec2::new(size.0 as f32, size.1 as f32);
    let (cx, cy) = (c.x.floor() as i64, c.y.floor() as i64);
    (cx >= 0 && cy >= 0 && cx < i64::from(size.0) && cy < i64::from(size.1)).then_some((cx, cy))
}

/// One panel of an image to draw on: `width x height` pixels starting at column `x0` of an
/// RGBA8 image `stride` pixels wide, with the depth map of the panel's picture
/// (`depth_size`, which may be coarser than the panel: the trace was upscaled).
pub(crate) struct Canvas<'a> {
    pub rgba: &'a mut [u8],
    pub stride: u32,
    pub x0: u32,
    pub width: u32,
    pub height: u32,
    pub depth: &'a [f32],
    pub depth_size: (u32, u32),
    pub rays: &'a CameraRays,
    /// Pixels written, solid and dimmed.
    pub drawn: usize,
}

impl Canvas<'_> {
    /// Blends `colour` (sRGB) at `alpha` into panel pixel `(x, y)`; outside the panel, nothing.
    pub fn blend(&mut self, x: i64, y: i64, colour: [u8; 3], alpha: f32) {
        if x < 0 || y < 0 || x >= i64::from(self.width) || y >= i64::from(self.height) {
            return;
        }
        let i = 4 * (y as usize * self.stride as usize + self.x0 as usize + x as usize);
        if let Some(px) = self.rgba.get_mut(i..i + 3) {
            for (p, &c) in px.iter_mut().zip(&colour) {
                *p = (f32::from(*p) * (1.0 - alpha) + f32::from(c) * alpha).round() as u8;
            }
            self.drawn += 1;
        }
    }

    /// The opacity of world point `p` drawn at pixel `(x, y)`: solid unless the surface seen
    /// through the pixel is in front of it.
    fn alpha_at(&self, x: i64, y: i64, p: Vec3) -> f32 {
        let i = depth_index(x, y, (self.width, self.height), self.depth_size);
        let hit = self.depth.get(i).copied().unwrap_or(f32::INFINITY);
        if self.rays.ray_distance(p) <= hit * DEPTH_SLACK {
            1.0
        } else {
            HIDDEN_ALPHA
        }
    }

    /// Draws the segment `a`-`b` (world space), one pixel wide, clipped to the view.
    pub fn line(&mut self, a: Vec3, b: Vec3, colour: [u8; 3]) {
        let (rays, size) = (self.rays, (self.width, self.height));
        walk_line(rays, size, a, b, |x, y, p| {
            let alpha = self.alpha_at(x, y, p);
            self.blend(x, y, colour, alpha);
        });
    }

    /// Draws a `size x size` pixel square centred on world point `p` with a dark rim.
    pub fn dot(&mut self, p: Vec3, size: i64, colour: [u8; 3]) {
        let Some((cx, cy)) = dot_centre(self.rays, (self.width, self.height), p) else { return };
        let alpha = self.alpha_at(cx, cy, p);
        let r = size / 2;
        for dy in -r - 1..=r + 1 {
            for dx in -r - 1..=r + 1 {
                let rim = dx.abs() > r || dy.abs() > r;
                self.blend(cx + dx, cy + dy, if rim { [20, 20, 20] } else { colour }, alpha);
            }
        }
    }
}

/// The nearest depth drawn around `p`: a small fraction of its own, so a point just in front
/// of the eye is not projected to infinity.
fn near_of(rays: &CameraRays, p: Vec3) -> f32 {
    if rays.is_orthographic() {
        0.0
    } else {
        (rays.ray_distance(p) * 1e-4).max(1e-7)
    }
}

/// The part of segment `a`-`b` in front of the near plane (perspective: a small fraction of
/// the segment's own depth; orthographic: the eye's plane). `None` when none of it is.
fn clip_near(rays: &CameraRays, a: Vec3, b: Vec3) -> Option<(Vec3, Vec3)> {
    if !(a.is_finite() && b.is_finite()) {
        return None;
    }
    let f = rays.forward();
    let origin = rays.eye();
    let (za, zb) = ((a - origin).dot(f), (b - origin).dot(f));
    let near = if rays.is_orthographic() { 0.0 } else { (za.abs().max(zb.abs()) * 1e-4).max(1e-7) };
    match (za >= near, zb >= near) {
        (true, true) => Some((a, b)),
        (false, false) => None,
        (true, false) => Some((a, a.lerp(b, (za - near) / (za - zb)))),
        (false, true) => Some((b.lerp(a, (zb - near) / (zb - za)), b)),
    }
}

/// Liang-Barsky: the parameter range `[s0, s1]` of `pa + (pb - pa) s` inside the image
/// rectangle `[0, size]` grown by one pixel; `None` when the segment misses it.
fn clip_to_rect(pa: Vec2, pb: Vec2, size: Vec2) -> Option<(f32, f32)> {
    let d = pb - pa;
    let (lo, hi) = (Vec2::splat(-1.0), size + 1.0);
    let (mut s0, mut s1) = (0.0f32, 1.0f32);
    for (p, q) in [(-d.x, pa.x - lo.x), (d.x, hi.x - pa.x), (-d.y, pa.y - lo.y), (d.y, hi.y - pa.y)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
            continue;
        }
        let r = q / p;
        if p < 0.0 {
            s0 = s0.max(r);
        } else {
            s1 = s1.min(r);
        }
    }
    (s0 <= s1 && s0.is_finite() && s1.is_finite()).then_some((s0, s1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_are_clipped_to_the_image() {
        let size = Vec2::new(100.0, 50.0);
        assert_eq!(clip_to_rect(Vec2::new(10.0, 10.0), Vec2::new(20.0, 20.0), size), Some((0.0, 1.0)));
        let (s0, s1) = clip_to_rect(Vec2::new(-101.0, 10.0), Vec2::new(201.0, 10.0), size).unwrap();
        assert!((s0 - 100.0 / 302.0).abs() < 1e-5 && (s1 - 202.0 / 302.0).abs() < 1e-5, "{s0} {s1}");
        assert_eq!(clip_to_rect(Vec2::new(-10.0, -10.0), Vec2::new(-5.0, 80.0), size), None);
        assert_eq!(clip_to_rect(Vec2::new(1e30, 0.0), Vec2::new(2e30, 0.0), size), None);
    }
}
