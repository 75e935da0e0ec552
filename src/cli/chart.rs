//! What the PNG plots share (`bench --plot`, `farm-report`): a `plotters` bitmap drawn in
//! memory and written with `image`, text in DejaVu Sans built into the binary
//! (`assets/fonts`), so no system font is needed, and the plots' colours.

use anyhow::Context;
use image::RgbImage;
use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, IntoDrawingArea, RGBColor, WHITE};
use plotters::style::{register_font, FontStyle};
use std::path::Path;
use std::sync::Once;

/// The drawing area the plots draw on.
pub(crate) type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Line and bar colours, in order (matplotlib's "tab10").
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
];
/// Text and axes.
pub(crate) const INK: RGBColor = RGBColor(30, 30, 30);
/// The font family every text is drawn in (the embedded DejaVu Sans).
pub(crate) const FONT: &str = "sans-serif";

static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-Latin1.ttf");

/// Draws a `width x height` plot on white with `draw` and writes it to `path` as a PNG.
///
/// # Errors
/// `draw` fails, or the file cannot be written.
pub(crate) fn write_png(
    path: &Path,
    (width, height): (u32, u32),
    draw: impl FnOnce(&Area) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    static FONT_ONCE: Once = Once::new();
    FONT_ONCE.call_once(|| {
        // The font is ours and valid; a failure here would show as missing text, not a crash.
        let _ = register_font(FONT, FontStyle::Normal, DEJAVU_SANS);
    });
    let mut buf = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        draw(&root)?;
        root.present().map_err(plot_error)?;
    }
    let img = RgbImage::from_raw(width, height, buf).context("plot buffer size")?;
    img.save(path).with_context(|| format!("cannot write {}", path.display()))
}

/// A `plotters` drawing error as an `anyhow` one (its error type borrows the backend's).
pub(crate) fn plot_error(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("cannot draw the plot: {e}")
}
