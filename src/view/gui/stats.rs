//! The panel's stats section: frame and ray rates, the stacked frame-time plot of the traced
//! frames, the last frame's stages and, in statistics mode, nodes and primitives per ray.

use super::plot::{self, STAGE_COLORS};
use super::Session;
use kinema_trace::FrameRecord;

/// Frames averaged for the rate readouts.
const RATE_WINDOW: usize = 30;

/// Rates, the last frame's breakdown and the history plot.
pub fn show(ui: &mut egui::Ui, session: &mut Session) {
    let r = session.history.rates(RATE_WINDOW);
    ui.label(
        egui::RichText::new(format!(
            "{:.1} traced fps · {:.0} display fps · {:.2} Mrays/s",
            r.traced_fps, r.display_fps, r.mrays_per_s
        ))
        .strong(),
    );
    if session.tracing() {
        ui.small("tracing… (the window keeps drawing; the image updates when the frame is done)");
    }
    let columns: Vec<[f32; 6]> = session.history.iter().map(|s| s.record.stages().map(|ms| ms as f32)).collect();
    let top = plot::stacked(ui, "stage_plot", &columns, &FrameRecord::STAGES, 90.0);
    let last = session.history.last().map(|s| s.record.clone()).unwrap_or_default();
    ui.small(format!(
        "last {} traced frames · top edge {top:.1} ms · this frame {:.1} ms",
        columns.len(),
        last.total_ms()
    ));
    egui::Grid::new("stage_legend").num_columns(4).spacing([6.0, 2.0]).show(ui, |ui| {
        for (k, ((name, color), ms)) in FrameRecord::STAGES.iter().zip(STAGE_COLORS).zip(last.stages()).enumerate() {
            ui.horizontal(|ui| plot::legend_entry(ui, color, name));
            ui.label(format!("{ms:.2} ms"));
            if k % 2 == 1 {
                ui.end_row();
            }
        }
    });
    ui.checkbox(&mut session.render.count_traversal, "statistics: count nodes and primitives per ray (slower)");
    if last.render.traversal.rays > 0 {
        ui.label(format!(
            "{:.1} nodes/ray · {:.1} primitives/ray ({} rays counted)",
            last.nodes_per_ray(),
            last.prims_per_ray(),
            last.render.traversal.rays
        ));
    }
}
