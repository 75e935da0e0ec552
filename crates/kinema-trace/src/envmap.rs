//! An equirectangular environment map for image-based lighting: radiance by direction
//! (bilinear), importance sampling by a piecewise-constant 2D distribution over the texels
//! (luminance times the row's solid angle, as in pbrt's infinite area light), its pdf for
//! MIS, and the cosine-weighted ambient term from a 9-coefficient spherical-harmonic fit
//! (Ramamoorthi and Hanrahan 2001) for Whitted.
//!
//! Direction convention: `u = 0.5 + atan2(x, -z) / 2π` (the image's centre column looks
//! along -Z, +X a quarter to the right), `v = acos(y) / π` (top row up). A rotation `r`
//! (radians, about +Y) turns the map so that what was at azimuth `φ` is seen at `φ + r`.

use glam::{Vec2, Vec3};
use kinema_scene::environment::EquirectImage;
use std::f32::consts::{PI, TAU};

/// A loaded environment map with its sampling tables.
#[derive(Clone)]
pub struct EnvMap {
    width: usize,
    height: usize,
    texels: Vec<Vec3>,
    /// `row_cdf[y]`: cumulative row weights (`height + 1` entries, last = 1).
    row_cdf: Vec<f32>,
    /// Per row `width + 1` cumulative column weights (last of a row = 1).
    col_cdf: Vec<f32>,
    /// Per texel: its weight over the mean weight (the pdf over `[0,1]²`).
    density: Vec<f32>,
    /// Radiance SH coefficients (bands 0-2) in map space.
    sh: [Vec3; 9],
    /// The largest texel value (for reports).
    peak: f32,
}

impl std::fmt::Debug for EnvMap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "EnvMap({}x{}, peak {})", self.width, self.height, self.peak)
    }
}

/// One importance sample of the map.
#[derive(Clone, Copy, Debug)]
pub struct EnvSample {
    /// Unit direction towards the map (world space, rotation applied).
    pub wi: Vec3,
    /// Radiance from `wi` (before the intensity scale).
    pub radiance: Vec3,
    /// Solid-angle pdf of `wi`.
    pub pdf: f32,
}

fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

impl EnvMap {
    /// The map of `image` (texels already linear, finite and non-negative).
    #[must_use]
    pub fn new(image: &EquirectImage) -> EnvMap {
        let (width, height) = (image.width.max(1) as usize, image.height.max(1) as usize);
        let mut texels: Vec<Vec3> = image.texels.iter().map(|&t| Vec3::from(t)).collect();
        texels.resize(width * height, Vec3::ZERO);
        let mut weight = vec![0f32; width * height];
        let mut row_cdf = vec![0f32; height + 1];
        let mut col_cdf = vec![0f32; height * (width + 1)];
        for y in 0..height {
            let sin = (PI * (y as f32 + 0.5) / height as f32).sin();
            let cdf = &mut col_cdf[y * (width + 1)..(y + 1) * (width + 1)];
            for x in 0..width {
                let w = luminance(texels[y * width + x]) * sin;
                weight[y * width + x] = w;
                cdf[x + 1] = cdf[x] + w;
            }
            row_cdf[y + 1] = row_cdf[y] + cdf[width];
            normalise(cdf);
        }
        let total = row_cdf[height];
        normalise(&mut row_cdf);
        let mean = total / (width * height) as f32;
        let density = weight.iter().map(|w| if mean > 0.0 { w / mean } else { 0.0 }).collect();
        let peak = texels.iter().map(|t| t.max_element()).fold(0.0, f32::max);
        let mut map = EnvMap { width, height, texels, row_cdf, col_cdf, density, sh: [Vec3::ZERO; 9], peak };
        map.sh = map.project_sh();
        map
    }

    /// Width and height in texels.
    #[must_use]
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// The brightest channel of any texel.
    #[must_use]
    pub fn peak(&self) -> f32 {
        self.peak
    }

    /// Map-space `(u, v)` of world direction `d` under `rotation`.
    fn uv(d: Vec3, rotation: f32) -> Vec2 {
        let u = 0.5 + (d.x.atan2(-d.z) - rotation) / TAU;
        Vec2::new(u - u.floor(), d.y.clamp(-1.0, 1.0).acos() / PI)
    }

    /// World direction of map point `(u, v)` under `rotation`.
    fn dir(uv: Vec2, rotation: f32) -> Vec3 {
        let (phi, theta) = (TAU * (uv.x - 0.5) + rotation, PI * uv.y);
        let s = theta.sin();
        Vec3::new(s * phi.sin(), theta.cos(), -s * phi.cos())
    }

    fn texel(&self, x: isize, y: isize) -> Vec3 {
        let x = x.rem_euclid(self.width as isize) as usize;
        let y = y.clamp(0, self.height as isize - 1) as usize;
        self.texels[y * self.width + x]
    }

    /// Radiance from unit direction `d` (bilinear between texel centres, wrapping in
    /// longitude).
    #[must_use]
    pub fn radiance(&self, d: Vec3, rotation: f32) -> Vec3 {
        let uv = Self::uv(d, rotation);
        let p = uv * Vec2::new(self.width as f32, self.height as f32) - 0.5;
        let (x0, y0) = (p.x.floor(), p.y.floor());
        let (fx, fy) = (p.x - x0, p.y - y0);
        let (x0, y0) = (x0 as isize, y0 as isize);
        let top = self.texel(x0, y0).lerp(self.texel(x0 + 1, y0), fx);
        let bottom = self.texel(x0, y0 + 1).lerp(self.texel(x0 + 1, y0 + 1), fx);
        top.lerp(bottom, fy)
    }

    /// Samples a direction with probability proportional to the texels' luminance times their
    /// solid angle. `None` for a black map.
    #[must_use]
    pub fn sample(&self, u: Vec2, rotation: f32) -> Option<EnvSample> {
        if self.row_cdf[self.height] <= 0.0 {
            return None;
        }
        let (y, dy) = pick(&self.row_cdf, u.y)?;
        let row = &self.col_cdf[y * (self.width + 1)..(y + 1) * (self.width + 1)];
        let (x, dx) = pick(row, u.x)?;
        let uv = Vec2::new((x as f32 + dx) / self.width as f32, (y as f32 + dy) / self.height as f32);
        let sin = (PI * uv.y).sin();
        let density = self.density[y * self.width + x];
        if sin <= 0.0 || density <= 0.0 {
            return None;
        }
        let wi = Self::dir(uv, rotation);
        Some(EnvSample { wi, radiance: self.radiance(wi, rotation), pdf: density / (2.0 * PI * PI * sin) })
    }

    /// The solid-angle pdf with which [`EnvMap::sample`] picks unit direction `d`.
    #[must_use]
    pub fn pdf(&self, d: Vec3, rotation: f32) -> f32 {
        let uv = Self::uv(d, rotation);
        let x = ((uv.x * self.width as f32) as usize).min(self.width - 1);
        let y = ((uv.y * self.height as f32) as usize).min(self.height - 1);
        let sin = (PI * uv.y).sin();
        if sin <= 0.0 {
            return 0.0;
        }
        self.density[y * self.width + x] / (2.0 * PI * PI * sin)
    }

    /// Irradiance / π at a surface with unit normal `n` from the whole map, unoccluded (the
    /// SH fit of bands 0-2: exact for maps that vary no faster than that, within about 10%
    /// of the true cosine convolution for typical skies).
    #[must_use]
    pub fn ambient(&self, n: Vec3, rotation: f32) -> Vec3 {
        let m = Self::dir(Self::uv(n, rotation), 0.0);
        let y = sh_basis(m);
        // Cosine-lobe convolution per band (A0 = π, A1 = 2π/3, A2 = π/4), then / π.
        let a = [1.0, 2.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0, 0.25, 0.25, 0.25, 0.25, 0.25];
        let e: Vec3 = (0..9).map(|i| self.sh[i] * (a[i] * y[i])).sum();
        e.max(Vec3::ZERO)
    }

    /// Radiance SH coefficients by summing every texel times its solid angle.
    fn project_sh(&self) -> [Vec3; 9] {
        let mut sh = [Vec3::ZERO; 9];
        let d_phi = TAU / self.width as f32;
        for y in 0..self.height {
            let v = (y as f32 + 0.5) / self.height as f32;
            let d_omega = d_phi * (PI / self.height as f32) * (PI * v).sin();
            for x in 0..self.width {
                let d = Self::dir(Vec2::new((x as f32 + 0.5) / self.width as f32, v), 0.0);
                let basis = sh_basis(d);
                let l = self.texels[y * self.width + x] * d_omega;
                for (c, b) in sh.iter_mut().zip(basis) {
                    *c += l * b;
                }
            }
        }
        sh
    }
}

/// Real SH basis of bands 0-2 at unit `d`.
fn sh_basis(d: Vec3) -> [f32; 9] {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        0.282_095,
        0.488_603 * y,
        0.488_603 * z,
        0.488_603 * x,
        1.092_548 * x * y,
        1.092_548 * y * z,
        0.315_392 * (3.0 * z * z - 1.0),
        1.092_548 * x * z,
        0.546_274 * (x * x - y * y),
    ]
}

/// Scales a cumulative table so its last entry is 1 (an all-zero table stays zero).
fn normalise(cdf: &mut [f32]) {
    let total = cdf.last().copied().unwrap_or(0.0);
    if total > 0.0 {
        cdf.iter_mut().for_each(|c| *c /= total);
    }
}

/// The bin of `u` in cumulative table `cdf` (`n + 1` entries) and the offset within it,
/// skipping empty bins. `None` for an all-zero table.
fn pick(cdf: &[f32], u: f32) -> Option<(usize, f32)> {
    let n = cdf.len().checked_sub(1)?;
    if cdf[n] <= 0.0 {
        return None;
    }
    let u = u.clamp(0.0, 1.0 - f32::EPSILON);
    // The last index with cdf[i] <= u, then past any empty bins.
    let mut i = cdf.partition_point(|&c| c <= u).saturating_sub(1).min(n - 1);
    while i + 1 < n && cdf[i + 1] <= cdf[i] {
        i += 1;
    }
    let width = cdf[i + 1] - cdf[i];
    let d = if width > 0.0 { ((u - cdf[i]) / width).clamp(0.0, 1.0 - f32::EPSILON) } else { 0.5 };
    Some((i, d))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(w: u32, h: u32, f: impl Fn(u32, u32) -> [f32; 3]) -> EnvMap {
        let texels = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| f(x, y)).collect();
        EnvMap::new(&EquirectImage { width: w, height: h, texels, replaced: 0 })
    }

    fn halton(i: u32, base: u32) -> f32 {
        let (mut f, mut r, mut i) = (1.0, 0.0, i);
        while i > 0 {
            f /= base as f32;
            r += f * (i % base) as f32;
            i /= base;
        }
        r
    }

    #[test]
    fn directions_round_trip_and_the_centre_looks_down_minus_z() {
        for rot in [0.0, 0.7, -2.0] {
            for uv in [Vec2::new(0.1, 0.3), Vec2::new(0.5, 0.5), Vec2::new(0.93, 0.77)] {
                let back = EnvMap::uv(EnvMap::dir(uv, rot), rot);
                assert!((back - uv).length() < 1e-4, "{uv} -> {back}");
            }
        }
        assert!((EnvMap::dir(Vec2::new(0.5, 0.5), 0.0) - Vec3::NEG_Z).length() < 1e-6);
        assert!((EnvMap::dir(Vec2::new(0.75, 0.5), 0.0) - Vec3::X).length() < 1e-6);
        assert!((EnvMap::dir(Vec2::new(0.3, 0.0), 0.0) - Vec3::Y).length() < 1e-6);
    }

    #[test]
    fn samples_match_the_pdf_and_it_integrates_to_one() {
        // A dim sky with a bright sun texel and a black band.
        let m = map(32, 16, |x, y| match (x, y) {
            (20, 4) => [500.0, 450.0, 400.0],
            (_, 10..=11) => [0.0; 3],
            _ => [0.5, 0.6, 0.9],
        });
        for rot in [0.0, 1.3] {
            let mut seen_sun = 0;
            for i in 0..4000 {
                let u = Vec2::new(halton(i + 1, 2), halton(i + 1, 3));
                let s = m.sample(u, rot).unwrap();
                assert!((s.wi.length() - 1.0).abs() < 1e-4);
                let pdf = m.pdf(s.wi, rot);
                assert!((pdf - s.pdf).abs() <= 1e-3 * s.pdf.max(1.0), "sample pdf {} vs pdf() {pdf}", s.pdf);
                seen_sun += usize::from(s.radiance.x > 100.0);
            }
            assert!(seen_sun > 1000, "the sun is picked by importance: {seen_sun} of 4000");
            // ∫ pdf dω over the sphere = 1 (uniform sphere directions, 64k of them).
            let n = 65536;
            let integral: f32 = (0..n)
                .map(|i| {
                    let (a, b) = (halton(i + 1, 2), halton(i + 1, 3));
                    let z = 1.0 - 2.0 * a;
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    let d = Vec3::new(r * (TAU * b).cos(), z, r * (TAU * b).sin());
                    m.pdf(d, rot) * 4.0 * PI
                })
                .sum::<f32>()
                / n as f32;
            assert!((integral - 1.0).abs() < 0.03, "∫pdf = {integral}");
        }
        assert!(map(4, 2, |_, _| [0.0; 3]).sample(Vec2::splat(0.5), 0.0).is_none(), "a black map has no samples");
    }

    #[test]
    fn ambient_of_a_constant_map_is_its_radiance_and_a_rotation_turns_the_map() {
        let c = map(64, 32, |_, _| [0.25, 0.5, 1.0]);
        for n in [Vec3::X, Vec3::Y, Vec3::new(0.3, -0.8, 0.52).normalize()] {
            assert!((c.ambient(n, 0.4) - Vec3::new(0.25, 0.5, 1.0)).length() < 5e-3, "{}", c.ambient(n, 0.4));
        }
        // Bright upper hemisphere: a normal pointing up sees more than one pointing down.
        let sky = map(64, 32, |_, y| if y < 16 { [1.0; 3] } else { [0.0; 3] });
        assert!(sky.ambient(Vec3::Y, 0.0).x > 0.85 && sky.ambient(Vec3::NEG_Y, 0.0).x < 0.15);
        let half = map(64, 32, |x, _| if x < 32 { [1.0; 3] } else { [0.0; 3] });
        // Rotated by π, what was seen along -X (u < 0.5) is seen along +X.
        assert!(half.radiance(Vec3::NEG_X, 0.0).x > 0.99 && half.radiance(Vec3::X, PI).x > 0.99);
        assert!(half.radiance(Vec3::X, 0.0).x < 0.01);
    }
}
