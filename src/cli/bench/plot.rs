//! `--plot PATH.png`: frame time and SAH ratio over the clip, one line per policy, drawn
//! straight into an RGB image (no plotting or font dependency).

use super::font::{draw_text, text_width};
use super::report::BenchReport;
use anyhow::Context;
use image::{Rgb, RgbImage};
use std::path::Path;

const WIDTH: u32 = 1000;
const PANEL_H: u32 = 330;
const LEFT: i32 = 80;
const RIGHT: i32 = 24;
const TOP: i32 = 34;
const BOTTOM: i32 = 42;
const PALETTE: [[u8; 3]; 8] = [
    [31, 119, 180],
    [214, 39, 40],
    [44, 160, 44],
    [255, 127, 14],
    [148, 103, 189],
    [23, 190, 207],
    [140, 86, 75],
    [227, 119, 194],
];
const INK: Rgb<u8> = Rgb([30, 30, 30]);
const GRID: Rgb<u8> = Rgb([225, 225, 225]);

/// One line: its label and points.
struct Series {
    label: String,
    colour: Rgb<u8>,
    points: Vec<(f64, f64)>,
}

/// Draws the report's frame times (top) and SAH ratios (bottom) into a PNG at `path`.
///
/// # Errors
/// The file cannot be written.
pub fn write_plot(r: &BenchReport, path: &Path) -> anyhow::Result<()> {
    let legend_h = 22 * r.policies.len().div_ceil(4) as u32 + 10;
    let mut img = RgbImage::from_pixel(WIDTH, legend_h + 2 * PANEL_H, Rgb([255, 255, 255]));
    let many_builders = r.policies.iter().any(|p| p.builder != r.policies[0].builder);
    let timed = r.policies.iter().flat_map(|p| &p.per_frame).any(|f| f.t > 0.0);
    let series = |value: &dyn Fn(&crate::cli::frame_row::FrameRow) -> f64| -> Vec<Series> {
        r.policies
            .iter()
            .enumerate()
            .map(|(i, p)| Series {
                label: if many_builders { format!("{} {}", p.policy, p.builder) } else { p.policy.clone() },
                colour: Rgb(PALETTE[i % PALETTE.len()]),
                points: p
                    .per_frame
                    .iter()
                    .enumerate()
                    .map(|(k, f)| (if timed { f64::from(f.t) } else { k as f64 }, value(f)))
                    .collect(),
            })
            .collect()
    };
    let times = series(&|f| f.total_ms);
    legend(&mut img, &times);
    let xlabel = if timed { "clip time (s)" } else { "frame" };
    let file = Path::new(&r.scene).file_name().map_or(r.scene.clone(), |f| f.to_string_lossy().into_owned());
    let title = format!("{file}: frame time (ms), {} triangles, {}x{}", r.triangles, r.size[0], r.size[1]);
    panel(&mut img, legend_h as i32, &title, xlabel, &times, true);
    let sah = series(&|f| f64::from(f.sah_ratio));
    let title = "sah cost of the deforming blas / right after its last rebuild (worst blas)";
    panel(&mut img, (legend_h + PANEL_H) as i32, title, xlabel, &sah, false);
    img.save(path).with_context(|| format!("cannot write {}", path.display()))
}

fn legend(img: &mut RgbImage, series: &[Series]) {
    for (i, s) in series.iter().enumerate() {
        let (x, y) = (LEFT + (i % 4) as i32 * 220, 8 + (i / 4) as i32 * 22);
        fill(img, x, y + 3, 24, 8, s.colour);
        text(img, &s.label, x + 32, y, 2, INK);
    }
}

/// One panel at `y0`: frame, grid with tick labels, title, and the lines.
fn panel(img: &mut RgbImage, y0: i32, title: &str, xlabel: &str, series: &[Series], from_zero: bool) {
    let (x1, y1) = (WIDTH as i32 - RIGHT, y0 + PANEL_H as i32 - BOTTOM);
    let top = y0 + TOP;
    let pts = || series.iter().flat_map(|s| s.points.iter());
    let (xmin, xmax) = bounds(pts().map(|p| p.0), false);
    let (ymin, ymax) = bounds(pts().map(|p| p.1), from_zero);
    let map = |(x, y): (f64, f64)| {
        let px = LEFT as f64 + (x - xmin) / (xmax - xmin) * f64::from(x1 - LEFT);
        let py = y1 as f64 - (y - ymin) / (ymax - ymin) * f64::from(y1 - top);
        (px.round() as i32, py.round() as i32)
    };
    for v in ticks(ymin, ymax) {
        let (_, py) = map((xmin, v));
        hline(img, LEFT, x1, py, GRID);
        let label = tick_label(v, ymax - ymin);
        text(img, &label, LEFT - 8 - text_width(&label, 1) as i32, py - 3, 1, INK);
    }
    for v in ticks(xmin, xmax) {
        let (px, _) = map((v, ymin));
        vline(img, px, top, y1, GRID);
        let label = tick_label(v, xmax - xmin);
        text(img, &label, px - text_width(&label, 1) as i32 / 2, y1 + 6, 1, INK);
    }
    // Earlier series are drawn wider, so lines that coincide show as nested stripes.
    for (i, s) in series.iter().enumerate() {
        let width = 2 + (series.len() - 1 - i).min(4) as i32;
        for w in s.points.windows(2) {
            line(img, map(w[0]), map(w[1]), width, s.colour);
        }
    }
    hline(img, LEFT, x1, y1, INK);
    vline(img, LEFT, top, y1, INK);
    text(img, title, LEFT, y0 + 10, 2, INK);
    text(img, xlabel, (LEFT + x1) / 2 - text_width(xlabel, 1) as i32 / 2, y1 + 22, 1, INK);
}

/// A padded `[min, max]` of `v` (from 0 when `from_zero`), never empty.
fn bounds(v: impl Iterator<Item = f64>, from_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = v.filter(|x| x.is_finite()).fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
    if lo > hi {
        (lo, hi) = (0.0, 1.0);
    }
    if from_zero {
        lo = lo.min(0.0);
    }
    if hi - lo < 1e-9 {
        hi = lo + if lo.abs() > 0.0 { lo.abs() * 0.1 } else { 1.0 };
    }
    let pad = if from_zero { 0.0 } else { (hi - lo) * 0.05 };
    (lo - pad, hi + (hi - lo) * 0.05)
}

/// Round tick values (steps of 1, 2 or 5 times a power of ten) inside `[lo, hi]`.
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let raw = (hi - lo) / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag);
    let mut v = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while v <= hi + step * 1e-9 && out.len() < 20 {
        out.push(v);
        v += step;
    }
    out
}

/// `v` with as many decimals as the tick step of a `range`-wide axis needs.
fn tick_label(v: f64, range: f64) -> String {
    let step = ticks(0.0, range).get(1).copied().unwrap_or(range);
    let decimals = (-step.log10().floor()).clamp(0.0, 4.0) as usize;
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    format!("{v:.decimals$}")
}

fn put(img: &mut RgbImage, x: i32, y: i32, c: Rgb<u8>) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, c);
    }
}

/// Fills a `w x h` rectangle at `(x, y)`, clipped to the image.
pub(crate) fn fill(img: &mut RgbImage, x: i32, y: i32, w: i32, h: i32, c: Rgb<u8>) {
    for yy in y..y + h {
        for xx in x..x + w {
            put(img, xx, yy, c);
        }
    }
}

fn hline(img: &mut RgbImage, x0: i32, x1: i32, y: i32, c: Rgb<u8>) {
    fill(img, x0, y, x1 - x0 + 1, 1, c);
}

fn vline(img: &mut RgbImage, x: i32, y0: i32, y1: i32, c: Rgb<u8>) {
    fill(img, x, y0, 1, y1 - y0 + 1, c);
}

/// Draws `s` with its top-left corner at `(x, y)`, clipped to the image.
pub(crate) fn text(img: &mut RgbImage, s: &str, x: i32, y: i32, scale: u32, c: Rgb<u8>) {
    draw_text(s, x, y, scale, |px, py| put(img, px, py, c));
}

/// A line `width` pixels wide (Bresenham, a square pen).
fn line(img: &mut RgbImage, (mut x0, mut y0): (i32, i32), (x1, y1): (i32, i32), width: i32, c: Rgb<u8>) {
    let (dx, dy) = ((x1 - x0).abs(), -(y1 - y0).abs());
    let (sx, sy) = (if x0 < x1 { 1 } else { -1 }, if y0 < y1 { 1 } else { -1 });
    let mut err = dx + dy;
    loop {
        fill(img, x0 - width / 2, y0 - width / 2, width, width, c);
        if x0 == x1 && y0 == y1 {
            break;
        }
        let e2 = 2 * err;
        if e2 >= dy {
            err += dy;
            x0 += sx;
        }
        if e2 <= dx {
            err += dx;
            y0 += sy;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside() {
        assert_eq!(ticks(0.0, 10.0), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        let t = ticks(1.0, 1.37);
        assert!(t.len() >= 3 && t.iter().all(|v| (1.0..=1.37).contains(v)), "{t:?}");
        assert!(bounds([2.0, 2.0].into_iter(), false).0 < 2.0);
        assert_eq!(tick_label(0.4, 1.0), "0.4");
        assert_eq!(tick_label(-1e-12, 10.0), "0");
        assert_eq!(tick_label(1.25, 0.3), "1.25");
    }
}
