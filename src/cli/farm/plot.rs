//! The farm report's plot: each frame's wall time as a bar, coloured by the host that
//! rendered it (by shard when one host did everything), one panel per job; missing frames
//! are shaded and marked in red along the axis. Drawn with `plotters` (see `cli::chart`).

use super::{FrameLine, JobReport};
use crate::cli::chart::{plot_error, write_png, Area, FONT, INK, PALETTE};
use plotters::prelude::*;
use std::path::Path;

const WIDTH: u32 = 1000;
const PANEL_H: u32 = 320;
/// The strip under each panel's chart that holds its legend.
const LEGEND_H: u32 = 30;
/// Missing frames: the strip along the axis, and the shading above it.
const MISSING: RGBColor = RGBColor(214, 39, 40);
const MISSING_SHADE: RGBColor = RGBColor(250, 222, 222);
/// Palette without the red that marks missing frames.
const HOST_COLOURS: [RGBColor; 8] =
    [PALETTE[0], PALETTE[2], PALETTE[3], PALETTE[4], PALETTE[5], PALETTE[6], PALETTE[8], PALETTE[9]];

/// Draws one panel per job into a PNG at `path`.
///
/// # Errors
/// The file cannot be written.
pub fn write(reports: &[JobReport], path: &Path) -> anyhow::Result<()> {
    write_png(path, (WIDTH, PANEL_H * reports.len().max(1) as u32), |root| {
        let panels = root.split_evenly((reports.len().max(1), 1));
        for (area, r) in panels.iter().zip(reports) {
            panel(area, r)?;
        }
        Ok(())
    })
}

fn panel(area: &Area, r: &JobReport) -> anyhow::Result<()> {
    let by_host = r.hosts.len() > 1;
    let what = if by_host { "host" } else { "shard" };
    let key = |f: &FrameLine| if by_host { f.host.clone() } else { f.shard.clone() };
    let mut groups: Vec<String> = r.frames.iter().map(key).collect();
    groups.sort();
    groups.dedup();
    let colour = |g: &str| HOST_COLOURS[groups.iter().position(|k| k == g).unwrap_or(0) % HOST_COLOURS.len()];

    let (head, rest) = area.split_vertically(26);
    let (body, foot) = rest.split_vertically(PANEL_H - 26 - LEGEND_H);
    head.draw(&Text::new(r.job.clone(), (80, 6), (FONT, 18).into_font().color(&INK))).map_err(plot_error)?;

    let first = f64::from(r.range[0]);
    let end = first + r.expected.max(1) as f64;
    let max = r.frames.iter().map(|f| f.wall_ms).fold(0.0f64, f64::max).max(1e-9) * 1.05;
    let title = format!("frame wall time by {what}, {} of {} frames complete", r.complete, r.expected);
    let mut chart = ChartBuilder::on(&body)
        .caption(title, (FONT, 20).into_font().color(&INK))
        .margin_left(10)
        .margin_right(24)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(first..end, 0.0..max)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_desc("frame")
        .y_desc("wall time (ms)")
        .axis_desc_style((FONT, 16).into_font().color(&INK))
        .label_style((FONT, 14).into_font().color(&INK))
        .axis_style(INK)
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(TRANSPARENT)
        .x_labels(10)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_labels(6)
        .draw()
        .map_err(plot_error)?;
    let missing = r.missing.iter().filter_map(|m| {
        let (a, b) = m.split_once('-').unwrap_or((m, m));
        Some((a.parse::<u32>().ok()?, b.parse::<u32>().ok()?))
    });
    for (a, b) in missing.chain(r.incomplete.iter().map(|&f| (f, f))) {
        let (a, b) = (f64::from(a), f64::from(b) + 1.0);
        chart.draw_series([Rectangle::new([(a, 0.0), (b, max)], MISSING_SHADE.filled())]).map_err(plot_error)?;
        chart.draw_series([Rectangle::new([(a, 0.0), (b, max * 0.03)], MISSING.filled())]).map_err(plot_error)?;
    }
    // Bars fill 80% of a frame's width; one-frame-wide when there are too many frames to gap.
    let gap = if r.expected > 200 { 0.0 } else { 0.1 };
    chart
        .draw_series(r.frames.iter().map(|f| {
            let x = f64::from(f.frame);
            Rectangle::new([(x + gap, 0.0), (x + 1.0 - gap, f.wall_ms)], colour(&key(f)).filled())
        }))
        .map_err(plot_error)?;

    let mut entries: Vec<(String, RGBColor)> = groups.iter().map(|g| (g.clone(), colour(g))).collect();
    if !r.missing.is_empty() || !r.incomplete.is_empty() {
        entries.push(("missing or incomplete".to_owned(), MISSING));
    }
    let style = (FONT, 16).into_font().color(&INK);
    let mut x = 80;
    for (label, c) in entries {
        foot.draw(&Rectangle::new([(x, 10), (x + 20, 18)], c.filled())).map_err(plot_error)?;
        foot.draw(&Text::new(label.clone(), (x + 26, 5), style.clone())).map_err(plot_error)?;
        let (w, _) = foot.estimate_text_size(&label, &style).map_err(plot_error)?;
        x += 26 + w as i32 + 24;
    }
    Ok(())
}
