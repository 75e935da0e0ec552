//! The film: f32 accumulation of samples, exposure, tone mapping, sRGB RGBA8 out.

use crate::texture::linear_to_srgb;
use crate::tiles::TileLayout;
use glam::Vec3;
use rayon::prelude::*;

/// How linear radiance becomes a display value in `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ToneMap {
    /// Narkowicz's fit of the ACES filmic curve, then sRGB encoding.
    #[default]
    Aces,
    /// `x / (1 + x)`, then sRGB encoding.
    Reinhard,
    /// Clamp to `[0, 1]`, then sRGB encoding.
    Clamp,
    /// Clamp to `[0, 1]` with no encoding and no exposure: for the debug views, whose values
    /// are already display values.
    Raw,
}

/// Exposure and tone mapping for output.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Display {
    /// Exposure in stops: radiance is scaled by `2^exposure` before tone mapping.
    pub exposure: f32,
    /// The curve.
    pub tone_map: ToneMap,
}

impl Display {
    /// The display value in `[0, 1]` of linear radiance `c` (NaN reads as 0).
    #[inline]
    #[must_use]
    pub fn map(&self, c: Vec3) -> Vec3 {
        let c = Vec3::select(c.cmpeq(c), c, Vec3::ZERO).max(Vec3::ZERO);
        if self.tone_map == ToneMap::Raw {
            return c.min(Vec3::ONE);
        }
        let c = c * self.exposure.exp2();
        let m = match self.tone_map {
            ToneMap::Aces => (c * (c * 2.51 + 0.03)) / (c * (c * 2.43 + 0.59) + 0.14),
            ToneMap::Reinhard => c / (c + Vec3::ONE),
            ToneMap::Clamp | ToneMap::Raw => c,
        };
        let m = m.clamp(Vec3::ZERO, Vec3::ONE);
        Vec3::new(linear_to_srgb(m.x), linear_to_srgb(m.y), linear_to_srgb(m.z))
    }
}

/// Accumulated samples of a `width x height` image. Every pixel holds the sum of the same
/// number of samples, [`Film::samples`]; progressive rendering adds more to the sums.
#[derive(Clone, Debug, Default)]
pub struct Film {
    width: u32,
    height: u32,
    sum: Vec<Vec3>,
    samples: u32,
    /// Tile results of the render in progress, kept between renders so that a frame does
    /// not allocate (and page-fault) a fresh image's worth of memory.
    scratch: Vec<Vec3>,
}

impl Film {
    /// An empty (black, zero samples) film; a zero size gives an empty image.
    #[must_use]
    pub fn new(width: u32, height: u32) -> Self {
        let sum = vec![Vec3::ZERO; width as usize * height as usize];
        Film { width, height, sum, samples: 0, scratch: Vec::new() }
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Samples accumulated per pixel.
    #[must_use]
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// Forgets all samples (restart accumulation, for example after the camera moved).
    pub fn clear(&mut self) {
        self.sum.iter_mut().for_each(|s| *s = Vec3::ZERO);
        self.samples = 0;
    }

    /// Changes the size; clears when it differs.
    pub fn resize(&mut self, width: u32, height: u32) {
        if (width, height) != (self.width, self.height) {
            *self = Film::new(width, height);
        }
    }

    /// Mean linear radiance of pixel `(x, y)` (black before any sample or out of range).
    #[must_use]
    pub fn pixel(&self, x: u32, y: u32) -> Vec3 {
        if x >= self.width || y >= self.height || self.samples == 0 {
            return Vec3::ZERO;
        }
        self.sum[(y * self.width + x) as usize] / self.samples as f32
    }

    /// The scratch buffer for one render's tiles, `len` values (contents unspecified); give
    /// it back with [`Film::add_tiles`].
    pub(crate) fn take_scratch(&mut self, len: usize) -> Vec<Vec3> {
        let mut s = std::mem::take(&mut self.scratch);
        s.resize(len, Vec3::ZERO);
        s
    }

    /// Adds the tiles in `scratch` (laid out by `layout`, which must match this film's size)
    /// to the sums, rows in parallel, and keeps `scratch` for the next render.
    /// Takes back scratch that was not added (an interrupted render).
    pub(crate) fn return_scratch(&mut self, scratch: Vec<Vec3>) {
        self.scratch = scratch;
    }

    pub(crate) fn add_tiles(&mut self, layout: &TileLayout, scratch: Vec<Vec3>) {
        let w = (self.width as usize).max(1);
        self.sum.par_chunks_mut(w).enumerate().for_each(|(y, row)| layout.add_row(y as u32, &scratch, row));
        self.scratch = scratch;
    }

    pub(crate) fn add_samples(&mut self, n: u32) {
        self.samples += n;
    }

    /// The image as RGBA8 rows, top first, alpha 255.
    #[must_use]
    pub fn to_rgba8(&self, display: &Display) -> Vec<u8> {
        let mut out = vec![0; self.sum.len() * 4];
        self.write_rgba8(display, &mut out);
        out
    }

    /// Writes the image as RGBA8 into `out` (for a window's frame buffer), in parallel. Writes
    /// `min(out.len() / 4, width * height)` pixels.
    pub fn write_rgba8(&self, display: &Display, out: &mut [u8]) {
        let inv = if self.samples > 0 { 1.0 / self.samples as f32 } else { 0.0 };
        out.par_chunks_mut(4 * 1024).zip(self.sum.par_chunks(1024)).for_each(|(o, s)| {
            for (px, v) in o.chunks_exact_mut(4).zip(s) {
                let c = display.map(*v * inv) * 255.0 + Vec3::splat(0.5);
                px.copy_from_slice(&[c.x as u8, c.y as u8, c.z as u8, 255]);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accumulation_and_output() {
        let mut f = Film::new(2, 1);
        let layout = TileLayout::new(2, 1, 4);
        for px in [[Vec3::splat(0.5), Vec3::splat(2.0)], [Vec3::splat(0.5), Vec3::splat(f32::NAN)]] {
            let mut s = f.take_scratch(layout.chunk());
            s[..2].copy_from_slice(&px);
            f.add_tiles(&layout, s);
        }
        f.add_samples(2);
        assert_eq!(f.pixel(0, 0), Vec3::splat(0.5));
        let raw = f.to_rgba8(&Display { exposure: 0.0, tone_map: ToneMap::Raw });
        assert_eq!(&raw[..4], &[128, 128, 128, 255]);
        assert_eq!(&raw[4..8], &[0, 0, 0, 255]);
        let srgb = f.to_rgba8(&Display { exposure: 0.0, tone_map: ToneMap::Clamp });
        assert_eq!(srgb[0], 188);
        f.clear();
        assert_eq!(f.samples(), 0);
    }
}
