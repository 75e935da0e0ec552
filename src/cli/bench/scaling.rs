//! `kinema bench --crowd N --crowd-scaling`: the crowd benchmark at sizes 10, 30, 100, 300,
//! ... up to N, with the per-frame stage medians against the crowd size as a table, as JSON
//! (`--json`) and as a log-log plot (`--plot`) beside the linear growth from the smallest size.

use super::report::{BenchReport, PolicySummary};
use crate::cli::chart::{plot_error, write_png, FONT, INK, PALETTE};
use plotters::prelude::*;
use serde::Serialize;
use std::path::Path;

/// Schema of the `--crowd-scaling` JSON (docs/bench-schema.md).
pub const SCALING_SCHEMA: u32 = 1;

/// The crowd sizes of a scaling run up to `n`: 10, 30, 100, 300, ... below `n`, then `n`.
#[must_use]
pub fn sizes(n: usize) -> Vec<usize> {
    let mut out: Vec<usize> =
        (1..10u32).flat_map(|e| [10usize.pow(e), 3 * 10usize.pow(e)]).take_while(|&s| s < n).collect();
    out.push(n);
    out
}

/// The medians of one crowd size (the first policy and builder; the first frame, which
/// builds every BLAS, left out).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ScalingRow {
    /// Crowd members.
    pub members: usize,
    /// Distinct (clip, phase) groups.
    pub groups: usize,
    /// Median per-frame time posing the clip, ms.
    pub animate_ms: f64,
    /// Median per-frame skinning and morphing, ms.
    pub deform_ms: f64,
    /// Median per-frame BLAS refits and rebuilds, ms.
    pub blas_ms: f64,
    /// Median per-frame instance placing and TLAS refit or rebuild, ms.
    pub tlas_ms: f64,
    /// Median of the per-frame sum of the four stages, ms.
    pub update_ms: f64,
    /// `update_ms / members` over the same at the smallest size: 1 is linear growth, more is
    /// worse than linear.
    pub growth_vs_linear: f64,
    /// Heap bytes per deforming triangle (0 when nothing deforms).
    pub bytes_per_deforming_triangle: f64,
}

/// The whole `--crowd-scaling` report: the rows, and every size's full bench report.
#[derive(Debug, Serialize)]
pub struct ScalingReport {
    /// [`SCALING_SCHEMA`].
    pub schema: u32,
    /// The file benchmarked, or `embedded default`.
    pub scene: String,
    /// The policy the rows are of.
    pub policy: String,
    /// The BLAS builder preset the rows are of.
    pub builder: String,
    /// One row per crowd size, smallest first.
    pub rows: Vec<ScalingRow>,
    /// Every size's full bench report, smallest first.
    pub reports: Vec<BenchReport>,
}

impl ScalingReport {
    /// The rows of `reports` (one per crowd size, smallest first).
    #[must_use]
    pub fn new(reports: Vec<BenchReport>) -> Self {
        let first = reports.first().and_then(|r| r.policies.first());
        let (policy, builder) = first.map_or_else(Default::default, |p| (p.policy.clone(), p.builder.clone()));
        let mut rows: Vec<ScalingRow> = reports.iter().filter_map(row).collect();
        let base = rows.first().map(|r| r.update_ms / r.members.max(1) as f64);
        for r in &mut rows {
            r.growth_vs_linear = base.filter(|&b| b > 0.0).map_or(1.0, |b| r.update_ms / r.members.max(1) as f64 / b);
        }
        let scene = reports.first().map_or_else(String::new, |r| r.scene.clone());
        ScalingReport { schema: SCALING_SCHEMA, scene, policy, builder, rows, reports }
    }

    /// The rows as a Markdown table.
    #[must_use]
    pub fn table(&self) -> String {
        let mut s =
            format!("{}: crowd scaling, policy {} ({}), medians per frame\n\n", self.scene, self.policy, self.builder);
        s += "| members | groups | animate ms | deform ms | BLAS ms | TLAS ms | update ms | per member vs smallest | B per deforming tri |\n";
        s += "|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
        for r in &self.rows {
            s += &format!(
                "| {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2}x | {:.0} |\n",
                r.members,
                r.groups,
                r.animate_ms,
                r.deform_ms,
                r.blas_ms,
                r.tlas_ms,
                r.update_ms,
                r.growth_vs_linear,
                r.bytes_per_deforming_triangle
            );
        }
        s
    }
}

/// One size's row from its report's first policy.
fn row(r: &BenchReport) -> Option<ScalingRow> {
    let p: &PolicySummary = r.policies.first()?;
    let frames = if p.per_frame.len() > 1 { &p.per_frame[1..] } else { &p.per_frame[..] };
    // The bench's own median (a measured sample, never an average of two); `frames` is never
    // empty, since a run has at least one frame.
    let m = |f: &dyn Fn(&crate::cli::frame_row::FrameRow) -> f64| {
        kinema_bench_support::median(&mut frames.iter().map(f).collect::<Vec<_>>())
    };
    let crowd = r.crowd.as_ref();
    Some(ScalingRow {
        members: crowd.map_or(1, |c| c.members),
        groups: crowd.map_or(1, |c| c.groups),
        animate_ms: m(&|f| f.animate_ms),
        deform_ms: m(&|f| f.deform_ms),
        blas_ms: m(&|f| f.blas_ms),
        tlas_ms: m(&|f| f.tlas_ms),
        update_ms: m(&|f| f.animate_ms + f.deform_ms + f.blas_ms + f.tlas_ms),
        growth_vs_linear: 1.0,
        bytes_per_deforming_triangle: crowd.map_or(0.0, |c| c.bytes_per_deforming_triangle),
    })
}

/// Draws the stage medians against the crowd size, log-log, with the update's linear growth
/// from the smallest size (dashed) and `target_ms` (grey, when given), into a PNG.
///
/// # Errors
/// The file cannot be written.
pub fn write_plot(r: &ScalingReport, target_ms: Option<f64>, path: &Path) -> anyhow::Result<()> {
    type Stage = (&'static str, fn(&ScalingRow) -> f64);
    let stages: [Stage; 5] = [
        ("update (sum)", |r| r.update_ms),
        ("animate", |r| r.animate_ms),
        ("deform", |r| r.deform_ms),
        ("BLAS", |r| r.blas_ms),
        ("TLAS", |r| r.tlas_ms),
    ];
    let pts = |f: fn(&ScalingRow) -> f64| -> Vec<(f64, f64)> {
        r.rows.iter().map(|row| (row.members as f64, f(row).max(1e-4))).collect()
    };
    let all = stages.iter().flat_map(|(_, f)| pts(*f)).chain(target_ms.map(|t| (1.0, t)));
    let (ymin, ymax) = all.fold((f64::MAX, f64::MIN), |(a, b), (_, y)| (a.min(y), b.max(y)));
    let (xmin, xmax) =
        r.rows.iter().fold((f64::MAX, f64::MIN), |(a, b), row| (a.min(row.members as f64), b.max(row.members as f64)));
    let (xmin, xmax) = if xmin < xmax { (xmin * 0.8, xmax * 1.25) } else { (1.0, 10.0) };
    let (ymin, ymax) = if ymin < ymax { (ymin * 0.5, ymax * 2.0) } else { (1e-3, 10.0) };
    let title = format!("{}: per-frame update against crowd size ({})", short(&r.scene), r.policy);
    write_png(path, (1000, 620), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 20).into_font().color(&INK))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d((xmin..xmax).log_scale(), (ymin..ymax).log_scale())
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc("crowd members")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_desc("median ms per frame")
            .axis_desc_style((FONT, 16).into_font().color(&INK))
            .label_style((FONT, 14).into_font().color(&INK))
            .bold_line_style(RGBColor(225, 225, 225))
            .light_line_style(TRANSPARENT)
            .draw()
            .map_err(plot_error)?;
        for (i, (name, f)) in stages.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let width = if i == 0 { 4 } else { 2 };
            chart
                .draw_series(LineSeries::new(pts(*f), colour.stroke_width(width)).point_size(4))
                .map_err(plot_error)?
                .label(*name)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3)));
        }
        if let Some(first) = r.rows.first() {
            let per = first.update_ms / first.members.max(1) as f64;
            let line: Vec<(f64, f64)> =
                r.rows.iter().map(|row| (row.members as f64, per * row.members as f64)).collect();
            chart
                .draw_series(DashedLineSeries::new(line, 8, 6, INK.stroke_width(1)))
                .map_err(plot_error)?
                .label("linear from the smallest")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], INK.stroke_width(1)));
        }
        if let Some(t) = target_ms {
            let grey = RGBColor(150, 150, 150);
            chart
                .draw_series(LineSeries::new([(xmin, t), (xmax, t)], grey.stroke_width(2)))
                .map_err(plot_error)?
                .label(format!("target {t} ms"))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], grey.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font((FONT, 15).into_font().color(&INK))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(200, 200, 200))
            .draw()
            .map_err(plot_error)
    })
}

/// A scene path's file name.
fn short(scene: &str) -> String {
    Path::new(scene).file_name().map_or_else(|| scene.to_string(), |f| f.to_string_lossy().into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_step_one_three_ten_up_to_n() {
        assert_eq!(sizes(1000), [10, 30, 100, 300, 1000]);
        assert_eq!(sizes(500), [10, 30, 100, 300, 500]);
        assert_eq!(sizes(10), [10]);
        assert_eq!(sizes(4), [4]);
    }
}
