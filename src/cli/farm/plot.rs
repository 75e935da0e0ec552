//! The farm report's plot: each frame's wall time as a bar, coloured by the host that
//! rendered it (by shard when one host did everything), one panel per job; missing frames
//! are marked in red under the axis.

use super::JobReport;
use crate::cli::bench::font::text_width;
use crate::cli::bench::plot::{fill, text as bench_text};
use anyhow::Context;
use image::{Rgb, RgbImage};
use std::path::Path;

const WIDTH: u32 = 1000;
const PANEL_H: u32 = 300;
const LEFT: i32 = 80;
const RIGHT: i32 = 24;
const TOP: i32 = 48;
const BOTTOM: i32 = 50;
const PALETTE: [[u8; 3]; 6] =
    [[31, 119, 180], [44, 160, 44], [255, 127, 14], [148, 103, 189], [23, 190, 207], [140, 86, 75]];
const INK: Rgb<u8> = Rgb([30, 30, 30]);
const MISSING: Rgb<u8> = Rgb([214, 39, 40]);

/// Draws one panel per job into a PNG at `path`.
///
/// # Errors
/// The file cannot be written.
pub fn write(reports: &[JobReport], path: &Path) -> anyhow::Result<()> {
    let mut img = RgbImage::from_pixel(WIDTH, PANEL_H * reports.len().max(1) as u32, Rgb([255, 255, 255]));
    for (i, r) in reports.iter().enumerate() {
        panel(&mut img, i as i32 * PANEL_H as i32, r);
    }
    img.save(path).with_context(|| format!("cannot write {}", path.display()))
}

/// Text at the plot's one size.
fn text(img: &mut RgbImage, s: &str, x: i32, y: i32, c: Rgb<u8>) {
    bench_text(img, s, x, y, 2, c);
}

fn panel(img: &mut RgbImage, y0: i32, r: &JobReport) {
    text(img, &r.job, LEFT, y0 + 4, INK);
    let by_host = r.hosts.len() > 1;
    let what = if by_host { "host" } else { "shard" };
    let title = format!("frame wall time (ms) by {what}, {} of {} frames complete", r.complete, r.expected);
    text(img, &title, LEFT, y0 + 22, INK);
    let (x0, x1) = (LEFT, WIDTH as i32 - RIGHT);
    let (top, bottom) = (y0 + TOP, y0 + PANEL_H as i32 - BOTTOM);
    fill(img, x0, top, 1, bottom - top, INK);
    fill(img, x0, bottom, x1 - x0, 1, INK);
    let max = r.frames.iter().map(|f| f.wall_ms).fold(0.0f64, f64::max).max(1e-9);
    text(img, &format!("{max:.0}"), x0 - 8 - text_width(&format!("{max:.0}"), 2) as i32, top, INK);
    text(img, "0", x0 - 20, bottom - 14, INK);
    let first = r.range[0];
    let n = r.expected.max(1) as f64;
    let bar_w = (((x1 - x0) as f64 / n).floor() as i32).max(1);
    let key = |f: &super::FrameLine| if by_host { f.host.clone() } else { f.shard.clone() };
    let mut groups: Vec<String> = r.frames.iter().map(key).collect();
    groups.sort();
    groups.dedup();
    let colour = |g: &str| Rgb(PALETTE[groups.iter().position(|k| k == g).unwrap_or(0) % PALETTE.len()]);
    for f in &r.frames {
        let x = x0 + 1 + (((f.frame - first) as f64) / n * (x1 - x0) as f64) as i32;
        let h = ((f.wall_ms / max) * (bottom - top) as f64) as i32;
        fill(img, x, bottom - h, (bar_w - 1).max(1), h, colour(&key(f)));
    }
    let last = first + r.expected.max(1) as u32 - 1;
    text(img, &first.to_string(), x0, bottom + 8, INK);
    let lw = text_width(&last.to_string(), 2) as i32;
    text(img, &last.to_string(), x1 - lw, bottom + 8, INK);
    for m in &r.missing {
        let (a, b) = m.split_once('-').unwrap_or((m, m));
        let (Ok(a), Ok(b)) = (a.parse::<u32>(), b.parse::<u32>()) else { continue };
        let xa = x0 + 1 + ((a.saturating_sub(first)) as f64 / n * (x1 - x0) as f64) as i32;
        let xb = x0 + 1 + ((b + 1).saturating_sub(first) as f64 / n * (x1 - x0) as f64) as i32;
        fill(img, xa, bottom + 2, (xb - xa).max(2), 4, MISSING);
    }
    let mut lx = LEFT;
    for g in &groups {
        fill(img, lx, bottom + 28, 20, 8, colour(g));
        text(img, g, lx + 26, bottom + 25, INK);
        lx += 40 + text_width(g, 2) as i32;
    }
    if !r.missing.is_empty() {
        fill(img, lx, bottom + 28, 20, 8, MISSING);
        text(img, "missing", lx + 26, bottom + 25, INK);
    }
}
