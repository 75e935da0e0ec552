//! The panel's stats section: fps, Mrays/s and the stacked frame-time plot.

use super::plot::{self, STAGE_COLORS};
use super::Session;
use crate::view::history::{HISTORY_LEN, STAGES};

/// Frames averaged for the fps and Mrays/s readouts.
const RATE_WINDOW: usize = 30;

/// Rates, the last frame's breakdown and the history plot.
pub fn show(ui: &mut egui::Ui, session: &Session) {
    let (fps, mrays) = session.history.rates(RATE_WINDOW);
    ui.label(egui::RichText::new(format!("{fps:.1} fps · {mrays:.2} Mrays/s")).strong());
    let columns: Vec<[f32; 6]> = session.history.iter().map(|s| s.times.stages()).collect();
    let top = plot::stacked(ui, &columns, HISTORY_LEN, 90.0);
    let frame_ms = session.history.last().map_or(0.0, |s| s.times.total());
    ui.small(format!("last {} frames · top edge {top:.1} ms · this frame {frame_ms:.1} ms", columns.len()));
    let last = session.history.last().map(|s| s.times.stages()).unwrap_or_default();
    egui::Grid::new("stage_legend").num_columns(4).spacing([6.0, 2.0]).show(ui, |ui| {
        for (k, ((name, color), ms)) in STAGES.iter().zip(STAGE_COLORS).zip(last).enumerate() {
            ui.horizontal(|ui| plot::legend_entry(ui, color, name));
            ui.label(format!("{ms:.2} ms"));
            if k % 2 == 1 {
                ui.end_row();
            }
        }
    });
}
