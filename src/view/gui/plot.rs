//! Small plots drawn with egui's painter: a stacked bar history and a line.

use egui::{Color32, Pos2, Rect, Sense, Shape, Stroke, Vec2};

/// Colours of the stacked stages, bottom to top.
pub const STAGE_COLORS: [Color32; 6] = [
    Color32::from_rgb(0x4e, 0x79, 0xa7),
    Color32::from_rgb(0x59, 0xa1, 0x4f),
    Color32::from_rgb(0xe1, 0x57, 0x59),
    Color32::from_rgb(0xf2, 0x8e, 0x2b),
    Color32::from_rgb(0xed, 0xc9, 0x48),
    Color32::from_rgb(0xb0, 0x7a, 0xa1),
];

/// Draws one column per frame of `columns` (each a stack of values, in
/// [`STAGE_COLORS`] order). The scale fits the 95th percentile of the
/// column totals (rarer spikes are clipped at the top); returns the value
/// at the top edge. `capacity` columns fill the width, newest at right.
pub fn stacked(ui: &mut egui::Ui, columns: &[[f32; 6]], capacity: usize, height: f32) -> f32 {
    let (rect, painter) = frame(ui, height);
    let top = percentile(columns.iter().map(|c| c.iter().sum::<f32>()).collect(), 0.95).max(1.0) * 1.25;
    let dx = rect.width() / capacity.max(1) as f32;
    let start = rect.right() - dx * columns.len() as f32;
    for (k, col) in columns.iter().enumerate() {
        let x0 = start + dx * k as f32;
        let mut y = rect.bottom();
        for (v, color) in col.iter().zip(STAGE_COLORS) {
            let h = (v.max(0.0) / top * rect.height()).min(y - rect.top());
            if h > 0.0 {
                let r = Rect::from_min_max(Pos2::new(x0, y - h), Pos2::new(x0 + dx.max(1.0), y));
                painter.rect_filled(r, 0.0, color);
            }
            y -= h;
        }
    }
    top
}

/// Draws `values` as a line with a dashed reference at `reference`; the
/// y range covers both and spans at least `min_span`. `capacity` points
/// fill the width, newest at right. Returns the y range.
pub fn line(
    ui: &mut egui::Ui,
    values: &[f32],
    reference: f32,
    min_span: f32,
    capacity: usize,
    height: f32,
) -> (f32, f32) {
    let (rect, painter) = frame(ui, height);
    let finite = || values.iter().copied().filter(|v| v.is_finite());
    let lo = finite().fold(reference, f32::min);
    let hi = finite().fold(reference, f32::max).max(lo + min_span.max(1e-3));
    let to_y = |v: f32| rect.bottom() - (v - lo) / (hi - lo) * rect.height() * 0.9 - rect.height() * 0.05;
    let dx = rect.width() / capacity.max(2) as f32;
    let start = rect.right() - dx * values.len().saturating_sub(1) as f32;
    let y_ref = to_y(reference);
    let dashes = Shape::dashed_line(
        &[Pos2::new(rect.left(), y_ref), Pos2::new(rect.right(), y_ref)],
        Stroke::new(1.0, Color32::GRAY),
        4.0,
        4.0,
    );
    painter.extend(dashes);
    let points: Vec<Pos2> =
        values.iter().enumerate().map(|(k, &v)| Pos2::new(start + dx * k as f32, to_y(v))).collect();
    painter.add(Shape::line(points, Stroke::new(1.5, Color32::from_rgb(0xe1, 0x57, 0x59))));
    (lo, hi)
}

/// A colour swatch followed by `text`, on one line.
pub fn legend_entry(ui: &mut egui::Ui, color: Color32, text: &str) {
    let (rect, _) = ui.allocate_exact_size(Vec2::splat(10.0), Sense::hover());
    ui.painter().rect_filled(rect, 2.0, color);
    ui.label(text);
}

fn frame(ui: &mut egui::Ui, height: f32) -> (Rect, egui::Painter) {
    let width = ui.available_width().max(50.0);
    let (rect, _) = ui.allocate_exact_size(Vec2::new(width, height), Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, ui.visuals().extreme_bg_color);
    (rect, painter)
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
    use super::percentile;

    #[test]
    fn percentiles() {
        assert_eq!(percentile(vec![], 0.5), 0.0);
        assert_eq!(percentile(vec![3.0, 1.0, 2.0], 0.5), 2.0);
        let mut v: Vec<f32> = (0..100).map(|i| i as f32).collect();
        v.push(1e6);
        assert!(percentile(v, 0.95) < 100.0);
    }
}
