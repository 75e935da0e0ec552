//! The panel's plots, drawn with `egui_plot`: a stacked bar history of frame stages and a
//! line with a dashed reference.

use egui::{Color32, Sense, Stroke, Vec2};
use egui_plot::{Bar, BarChart, HLine, Line, LineStyle, Plot, PlotPoints};

/// Colours of the stacked stages, bottom to top.
pub const STAGE_COLORS: [Color32; 6] = [
    Color32::from_rgb(0x4e, 0x79, 0xa7),
    Color32::from_rgb(0x59, 0xa1, 0x4f),
    Color32::from_rgb(0xe1, 0x57, 0x59),
    Color32::from_rgb(0xf2, 0x8e, 0x2b),
    Color32::from_rgb(0xed, 0xc9, 0x48),
    Color32::from_rgb(0xb0, 0x7a, 0xa1),
];

/// Fewest samples a plot is wide, so that a short history is not stretched across it.
const MIN_WINDOW: usize = 30;

/// A small read-only plot of `samples` samples on an x axis of frames ago (the newest at 0,
/// on the right), at least [`MIN_WINDOW`] wide.
fn frame(id: &str, samples: usize, height: f32) -> Plot<'static> {
    Plot::new(id.to_owned())
        .height(height)
        .allow_zoom(false)
        .allow_drag(false)
        .allow_scroll(false)
        .allow_boxed_zoom(false)
        .show_x(false)
        .x_axis_label("frames ago")
        .x_axis_formatter(|mark, _| format!("{}", -mark.value.round() as i64))
        .include_x(-(samples.max(MIN_WINDOW) as f64) + 0.5)
        .include_x(0.5)
        .include_y(0.0)
        .y_axis_min_width(40.0)
}

/// The x coordinate of sample `i` of `len` (oldest first): minus its age in frames.
fn age_x(i: usize, len: usize) -> f64 {
    i as f64 - (len as f64 - 1.0)
}

/// Draws one stacked column per frame of `columns` (oldest first; the stages of each frame,
/// in [`STAGE_COLORS`] order, ms; `names` label them on hover). The scale fits the 95th
/// percentile of the column totals: rarer spikes are clipped at the top edge, which is
/// returned (ms).
pub fn stacked(ui: &mut egui::Ui, id: &str, columns: &[[f32; 6]], names: &[&str; 6], height: f32) -> f32 {
    let top = percentile(columns.iter().map(|c| c.iter().sum::<f32>()).collect(), 0.95).max(1.0) * 1.25;
    let mut charts: Vec<BarChart> = Vec::with_capacity(6);
    for (k, (name, color)) in names.iter().zip(STAGE_COLORS).enumerate() {
        let bars = columns
            .iter()
            .enumerate()
            .map(|(i, col)| {
                // Clip the stack at the top edge: what lies below this stage, then this stage.
                let below: f32 = col[..k].iter().map(|v| v.max(0.0)).sum::<f32>().min(top);
                let h = col[k].max(0.0).min(top - below);
                Bar::new(age_x(i, columns.len()), f64::from(h)).fill(color).stroke(Stroke::NONE)
            })
            .collect();
        let chart = BarChart::new(*name, bars).width(1.0).color(color);
        let below: Vec<&BarChart> = charts.iter().collect();
        let chart = chart.stack_on(&below);
        charts.push(chart);
    }
    frame(id, columns.len(), height).include_y(f64::from(top)).y_axis_label("ms").show(ui, |p| {
        for c in charts {
            p.bar_chart(c);
        }
    });
    top
}

/// Draws `values` (oldest first) as a line named `name` (also the plot's id) with a dashed
/// reference at `reference`; the y range covers both and spans at least `min_span`. Returns
/// the y range.
pub fn line(ui: &mut egui::Ui, name: &str, values: &[f32], reference: f32, min_span: f32, height: f32) -> (f32, f32) {
    let finite = || values.iter().copied().filter(|v| v.is_finite());
    let lo = finite().fold(reference, f32::min);
    let hi = finite().fold(reference, f32::max).max(lo + min_span.max(1e-3));
    let points: PlotPoints =
        values.iter().enumerate().map(|(i, &v)| [age_x(i, values.len()), f64::from(v)]).collect::<Vec<_>>().into();
    frame(name, values.len(), height).include_y(f64::from(lo)).include_y(f64::from(hi)).show(ui, |p| {
        p.hline(HLine::new("reference", f64::from(reference)).color(Color32::GRAY).style(LineStyle::dashed_loose()));
        p.line(Line::new(name.to_owned(), points).color(Color32::from_rgb(0xe1, 0x57, 0x59)).width(1.5));
    });
    (lo, hi)
}

/// A colour swatch followed by `text`, on one line.
pub fn legend_entry(ui: &mut egui::Ui, color: Color32, text: &str) {
    let (rect, _) = ui.allocate_exact_size(Vec2::splat(10.0), Sense::hover());
    ui.painter().rect_filled(rect, 2.0, color);
    ui.label(text);
}

/// The `q` quantile (0–1) of `values`; 0 when empty. NaNs sort last.
fn percentile(mut values: Vec<f32>, q: f32) -> f32 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f32::total_cmp);
    let k = ((values.len() - 1) as f32 * q.clamp(0.0, 1.0)).round() as usize;
    values[k]
}

#[cfg(test)]
mod tests {
    use super::{age_x, percentile};

    #[test]
    fn the_newest_sample_is_at_zero() {
        assert_eq!(age_x(4, 5), 0.0);
        assert_eq!(age_x(0, 5), -4.0);
        assert_eq!(age_x(0, 1), 0.0);
    }

    #[test]
    fn percentiles() {
        assert_eq!(percentile(vec![], 0.5), 0.0);
        assert_eq!(percentile(vec![3.0, 1.0, 2.0], 0.5), 2.0);
        let mut v: Vec<f32> = (0..100).map(|i| i as f32).collect();
        v.push(1e6);
        assert!(percentile(v, 0.95) < 100.0);
    }
}
