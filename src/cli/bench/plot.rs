//! `--plot PATH.png`: frame time and SAH cost against a fresh build over the clip, one line per policy, drawn with
//! `plotters` (see `cli::chart`).

use super::report::BenchReport;
use crate::cli::chart::{plot_error, write_png, Area, FONT, INK, PALETTE};
use crate::cli::frame_row::FrameRow;
use plotters::prelude::*;
use std::path::Path;

const WIDTH: u32 = 1000;
const PANEL_H: u32 = 340;
/// Legend entries a row.
const LEGEND_COLUMNS: usize = 4;
const LEGEND_ROW_H: u32 = 24;

/// One line: its label and points.
struct Series {
    label: String,
    colour: RGBColor,
    points: Vec<(f64, f64)>,
}

/// Draws the report's frame times (top) and SAH costs against a fresh build (bottom) into a PNG at `path`.
///
/// # Errors
/// The file cannot be written.
pub fn write_plot(r: &BenchReport, path: &Path) -> anyhow::Result<()> {
    let legend_h = LEGEND_ROW_H * r.policies.len().div_ceil(LEGEND_COLUMNS) as u32 + 12;
    let many_builders = r.policies.iter().any(|p| p.builder != r.policies[0].builder);
    let timed = r.policies.iter().flat_map(|p| &p.per_frame).any(|f| f.t > 0.0);
    let series = |value: &dyn Fn(&FrameRow) -> f64| -> Vec<Series> {
        r.policies
            .iter()
            .enumerate()
            .map(|(i, p)| Series {
                label: if many_builders { format!("{} {}", p.policy, p.builder) } else { p.policy.clone() },
                colour: PALETTE[i % PALETTE.len()],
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
    let sah = series(&|f| f64::from(f.sah_vs_fresh));
    let xlabel = if timed { "clip time (s)" } else { "frame" };
    let file = Path::new(&r.scene).file_name().map_or(r.scene.clone(), |f| f.to_string_lossy().into_owned());
    let title = format!("{file}: frame time, {} triangles, {}x{}", r.triangles, r.size[0], r.size[1]);
    write_png(path, (WIDTH, legend_h + 2 * PANEL_H), |root| {
        let (top, rest) = root.split_vertically(legend_h);
        legend(&top, &times)?;
        let (upper, lower) = rest.split_vertically(PANEL_H);
        panel(&upper, &title, xlabel, "frame time (ms)", &times, true)?;
        let title = "SAH cost of the deforming BLAS / a fresh build at the same pose (worst BLAS)";
        panel(&lower, title, xlabel, "SAH vs fresh", &sah, false)
    })
}

/// The series' colours and labels, `LEGEND_COLUMNS` a row.
fn legend(area: &Area, series: &[Series]) -> anyhow::Result<()> {
    let style = (FONT, 18).into_font().color(&INK);
    for (i, s) in series.iter().enumerate() {
        let (x, y) = (80 + (i % LEGEND_COLUMNS) as i32 * 220, 10 + (i / LEGEND_COLUMNS) as i32 * LEGEND_ROW_H as i32);
        area.draw(&Rectangle::new([(x, y + 6), (x + 24, y + 14)], s.colour.filled())).map_err(plot_error)?;
        area.draw(&Text::new(s.label.clone(), (x + 32, y), style.clone())).map_err(plot_error)?;
    }
    Ok(())
}

/// One panel: title, axes with a grid and tick labels, and the lines.
fn panel(
    area: &Area,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[Series],
    from_zero: bool,
) -> anyhow::Result<()> {
    let pts = || series.iter().flat_map(|s| s.points.iter());
    let (xmin, xmax) = bounds(pts().map(|p| p.0), false);
    let (ymin, ymax) = bounds(pts().map(|p| p.1), from_zero);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 20).into_font().color(&INK))
        .margin_left(10)
        .margin_right(24)
        .margin_top(6)
        .margin_bottom(6)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(xmin..xmax, ymin..ymax)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc(ylabel)
        .axis_desc_style((FONT, 16).into_font().color(&INK))
        .label_style((FONT, 14).into_font().color(&INK))
        .axis_style(INK)
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(TRANSPARENT)
        .x_labels(8)
        .y_labels(6)
        .draw()
        .map_err(plot_error)?;
    // Earlier series are drawn wider, so lines that coincide show as nested stripes.
    for (i, s) in series.iter().enumerate() {
        let width = 2 + (series.len() - 1 - i).min(4) as u32;
        chart
            .draw_series(LineSeries::new(s.points.iter().copied(), s.colour.stroke_width(width)))
            .map_err(plot_error)?;
    }
    Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_are_padded_and_never_empty() {
        let (lo, hi) = bounds([2.0, 2.0].into_iter(), false);
        assert!(lo < 2.0 && hi > 2.0, "{lo} {hi}");
        assert_eq!(bounds([3.0, 5.0].into_iter(), true).0, 0.0);
        assert_eq!(bounds(std::iter::empty(), false), (-0.05, 1.05));
        assert!(bounds([f64::NAN, 1.0, 4.0].into_iter(), false).1 > 4.0);
    }
}
