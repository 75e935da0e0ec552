//! The overlay's colours and its legend: growth from 1x (green) through 2.8x (yellow) to 8x
//! and more (red) on a log scale, grey for boxes without a reference, cyan for a fresh
//! rebuild's boxes, magenta for bones. The legend is drawn with 8x8 bitmap glyphs.

use super::raster::Canvas;

/// A fresh rebuild's boxes.
pub(crate) const REBUILT_COLOUR: [u8; 3] = [40, 200, 255];
/// Boxes whose tree has no build reference (rotated).
pub(crate) const NO_REFERENCE_COLOUR: [u8; 3] = [190, 190, 200];
/// Growth at which the ramp is fully red.
pub const RED_GROWTH: f32 = 8.0;

const GREEN: [f32; 3] = [60.0, 220.0, 90.0];
const YELLOW: [f32; 3] = [250.0, 220.0, 40.0];
const RED: [f32; 3] = [240.0, 50.0, 40.0];

/// The colour of a box that grew by `growth` (area now / area after its build).
#[must_use]
pub fn growth_colour(growth: Option<f32>) -> [u8; 3] {
    let Some(g) = growth.filter(|g| g.is_finite()) else { return NO_REFERENCE_COLOUR };
    ramp((g.max(1.0).log2() / RED_GROWTH.log2()).clamp(0.0, 1.0))
}

/// The ramp at `t` in `[0, 1]`.
fn ramp(t: f32) -> [u8; 3] {
    let (a, b, s) = if t < 0.5 { (GREEN, YELLOW, t * 2.0) } else { (YELLOW, RED, t * 2.0 - 1.0) };
    std::array::from_fn(|i| (a[i] + (b[i] - a[i]) * s).round() as u8)
}

/// Smallest panel the legend is drawn on, pixels.
pub const LEGEND_MIN_SIZE: (u32, u32) = (240, 120);

/// What the legend lists besides the ramp.
pub(crate) struct LegendItems {
    pub boxes: bool,
    pub no_reference: bool,
    pub rebuilt: bool,
    pub bones: bool,
    /// The panel's title (side by side: which tree it shows).
    pub title: Option<&'static str>,
}

/// Draws the legend in the panel's bottom-left corner (nothing on a panel smaller than
/// [`LEGEND_MIN_SIZE`]).
pub(crate) fn draw_legend(c: &mut Canvas, items: &LegendItems) {
    if c.width < LEGEND_MIN_SIZE.0 || c.height < LEGEND_MIN_SIZE.1 {
        return;
    }
    let mut rows: Vec<(Option<[u8; 3]>, String)> = Vec::new();
    if let Some(t) = items.title {
        rows.push((None, t.to_string()));
    }
    if items.boxes {
        rows.push((None, "box growth since build".into()));
    }
    if items.no_reference {
        rows.push((Some(NO_REFERENCE_COLOUR), "no reference (rotated)".into()));
    }
    if items.rebuilt {
        rows.push((Some(REBUILT_COLOUR), "rebuilt at this pose".into()));
    }
    if items.bones {
        rows.push((Some(super::gather::BONE_COLOUR), "bones / joints".into()));
    }
    let ramp_rows = if items.boxes { 2 } else { 0 };
    let height = (rows.len() + ramp_rows) as i64 * 11 + 6;
    let (x0, y0) = (6i64, i64::from(c.height) - height - 6);
    for y in y0..y0 + height {
        for x in x0..x0 + 196 {
            c.blend(x, y, [0, 0, 0], 0.6);
        }
    }
    let mut y = y0 + 4;
    for (swatch, text) in &rows {
        let tx = if let Some(col) = swatch {
            fill(c, x0 + 4, y, 14, 8, *col);
            x0 + 24
        } else {
            x0 + 4
        };
        text_at(c, tx, y, text);
        y += 11;
    }
    if items.boxes {
        for i in 0..180 {
            fill(c, x0 + 4 + i, y, 1, 8, ramp(i as f32 / 179.0));
        }
        y += 11;
        for (k, label) in ["1x", "2x", "4x", "8x+"].iter().enumerate() {
            text_at(c, x0 + 4 + k as i64 * 60 - if k == 3 { 14 } else { 0 }, y, label);
        }
    }
}

fn fill(c: &mut Canvas, x: i64, y: i64, w: i64, h: i64, colour: [u8; 3]) {
    for yy in y..y + h {
        for xx in x..x + w {
            c.blend(xx, yy, colour, 1.0);
        }
    }
}

/// Writes ASCII `text` in white 8x8 glyphs from `(x, y)` (top-left); other characters are
/// skipped as spaces.
fn text_at(c: &mut Canvas, x: i64, y: i64, text: &str) {
    for (k, ch) in text.chars().enumerate() {
        let Some(glyph) = font8x8::legacy::BASIC_LEGACY.get(ch as usize) else { continue };
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                if bits & (1 << col) != 0 {
                    c.blend(x + k as i64 * 8 + col, y + row as i64, [255, 255, 255], 1.0);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ramp_runs_green_to_red_and_clamps() {
        assert_eq!(growth_colour(Some(1.0)), ramp(0.0));
        assert_eq!(growth_colour(Some(0.5)), ramp(0.0), "a shrunken box is not bloated");
        assert_eq!(growth_colour(Some(RED_GROWTH)), [240, 50, 40]);
        assert_eq!(growth_colour(Some(1e9)), [240, 50, 40]);
        assert_eq!(growth_colour(None), NO_REFERENCE_COLOUR);
        assert_eq!(growth_colour(Some(f32::NAN)), NO_REFERENCE_COLOUR);
        let mid = growth_colour(Some(RED_GROWTH.sqrt()));
        assert_eq!(mid, [250, 220, 40]);
        // Redness (red minus green) never falls as growth rises.
        let red = |g: f32| {
            let c = growth_colour(Some(g));
            i32::from(c[0]) - i32::from(c[1])
        };
        assert!((1..40).all(|i| red(1.0 + i as f32 * 0.25) >= red(1.0 + (i - 1) as f32 * 0.25)));
    }
}
