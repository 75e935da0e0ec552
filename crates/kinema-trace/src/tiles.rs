//! How an image is cut into tiles for the threads, and where each tile's pixels wait in a
//! scratch buffer (tile-major, so every tile owns one contiguous chunk) until they are added
//! to the film.

/// One tile: `w x h` pixels with top-left corner `(x0, y0)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Tile {
    pub x0: u32,
    pub y0: u32,
    pub w: u32,
    pub h: u32,
}

/// Square tiles of edge `size` over a `width x height` image, row by row; the last column and
/// row are cut to fit. Tile `i` keeps its pixels row-major (row stride `w`) in chunk `i` of a
/// scratch buffer whose chunks are [`TileLayout::chunk`] long.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct TileLayout {
    width: u32,
    height: u32,
    size: u32,
    cols: u32,
    rows: u32,
}

impl TileLayout {
    /// The layout for tile edge `size` (clamped to at least 4).
    pub fn new(width: u32, height: u32, size: u32) -> Self {
        let size = size.max(4);
        TileLayout { width, height, size, cols: width.div_ceil(size), rows: height.div_ceil(size) }
    }

    /// Number of tiles.
    pub fn count(&self) -> usize {
        self.cols as usize * self.rows as usize
    }

    /// Scratch values per tile (`size²`; edge tiles use a prefix).
    pub fn chunk(&self) -> usize {
        self.size as usize * self.size as usize
    }

    /// Tile `i` (row-major over the tile grid).
    pub fn tile(&self, i: usize) -> Tile {
        let (tx, ty) = (i as u32 % self.cols.max(1), i as u32 / self.cols.max(1));
        let (x0, y0) = (tx * self.size, ty * self.size);
        Tile { x0, y0, w: self.size.min(self.width - x0), h: self.size.min(self.height - y0) }
    }

    /// Adds the scratch pixels of image row `y` to `row` (`width` values).
    pub fn add_row(&self, y: u32, scratch: &[glam::Vec3], row: &mut [glam::Vec3]) {
        let ty = y / self.size;
        let dy = (y % self.size) as usize;
        for tx in 0..self.cols {
            let i = (ty * self.cols + tx) as usize;
            let t = self.tile(i);
            let start = i * self.chunk() + dy * t.w as usize;
            let (src, dst) = (&scratch[start..start + t.w as usize], &mut row[t.x0 as usize..(t.x0 + t.w) as usize]);
            for (d, s) in dst.iter_mut().zip(src) {
                *d += *s;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn tiles_cover_the_image_once() {
        for (w, h, size) in [(37, 23, 8), (16, 16, 16), (5, 70, 4), (1, 1, 1)] {
            let l = TileLayout::new(w, h, size);
            let mut seen = vec![0u32; (w * h) as usize];
            for i in 0..l.count() {
                let t = l.tile(i);
                assert!(t.w >= 1 && t.h >= 1 && (t.w * t.h) as usize <= l.chunk());
                for y in t.y0..t.y0 + t.h {
                    for x in t.x0..t.x0 + t.w {
                        seen[(y * w + x) as usize] += 1;
                    }
                }
            }
            assert!(seen.iter().all(|&n| n == 1), "{w}x{h} tile {size}");
        }
    }

    #[test]
    fn rows_gather_each_pixel_from_its_tile() {
        let (w, h) = (13u32, 9u32);
        let l = TileLayout::new(w, h, 4);
        let mut scratch = vec![Vec3::ZERO; l.count() * l.chunk()];
        for i in 0..l.count() {
            let t = l.tile(i);
            for (k, v) in scratch[i * l.chunk()..][..(t.w * t.h) as usize].iter_mut().enumerate() {
                let (x, y) = (t.x0 + k as u32 % t.w, t.y0 + k as u32 / t.w);
                *v = Vec3::new(x as f32, y as f32, 1.0);
            }
        }
        for y in 0..h {
            let mut row = vec![Vec3::ONE; w as usize];
            l.add_row(y, &scratch, &mut row);
            for (x, v) in row.iter().enumerate() {
                assert_eq!(*v, Vec3::new(x as f32 + 1.0, y as f32 + 1.0, 2.0));
            }
        }
    }
}
