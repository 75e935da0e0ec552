//! The panel's render section: mode, resolution, samples, depth, exposure
//! and the ray/triangle test.

use super::Session;
use crate::view::settings::{mode_label, test_label, MAX_SPP};
use kinema_trace::{RenderMode, TriangleTest};

/// Render controls for `session.render`, and what the last frame used.
pub fn show(ui: &mut egui::Ui, session: &mut Session) {
    let r = &mut session.render;
    egui::ComboBox::from_label("mode").selected_text(mode_label(r.mode)).show_ui(ui, |ui| {
        for mode in RenderMode::ALL {
            ui.selectable_value(&mut r.mode, mode, mode_label(mode));
        }
    });
    ui.add(egui::Slider::new(&mut r.scale, 0.1..=1.0).text("resolution scale"));
    ui.checkbox(&mut r.adaptive, "adaptive (lower it while frames are slow)");
    ui.add(egui::Slider::new(&mut r.spp, 1..=MAX_SPP).logarithmic(true).text("samples / pixel / frame"));
    ui.add(egui::Slider::new(&mut r.max_depth, 0..=32).text("max depth"));
    if r.mode == RenderMode::Heatmap {
        ui.add(egui::Slider::new(&mut r.heatmap_scale, 8.0..=512.0).logarithmic(true).text("heat map: hottest cost"));
    } else if !r.mode.is_debug() {
        ui.add(egui::Slider::new(&mut r.exposure, -6.0..=6.0).text("exposure (stops)"));
    }
    egui::ComboBox::from_label("triangle test").selected_text(test_label(r.triangle_test)).show_ui(ui, |ui| {
        for t in [TriangleTest::Watertight, TriangleTest::MollerTrumbore] {
            ui.selectable_value(&mut r.triangle_test, t, test_label(t));
        }
    });
    environment(ui, session);
    let shown = session.shown();
    let cap = shown.render.map_or(1, |r| r.sample_cap());
    let state = if session.tracing() {
        "tracing"
    } else if shown.samples >= cap {
        "converged"
    } else {
        "refining"
    };
    ui.label(format!("shown: {}×{} · {} spp ({state})", shown.width, shown.height, shown.samples));
}

/// The environment map: load one (.hdr, .exr; or drop it on the window), switch it on and
/// off, turn it and scale it.
fn environment(ui: &mut egui::Ui, session: &mut Session) {
    ui.horizontal(|ui| {
        ui.add(egui::TextEdit::singleline(&mut session.env_input).hint_text("sky.hdr / .exr").desired_width(150.0));
        if ui.button("Load env").clicked() && !session.env_input.trim().is_empty() {
            let path = std::path::PathBuf::from(session.env_input.trim());
            if let Err(e) = session.load_environment(&path) {
                session.warning = Some(crate::cli::error_chain(&e));
            }
        }
    });
    let Some((name, map)) = &session.env else {
        ui.small("no environment map: the default sky lights the scene");
        return;
    };
    let (w, h) = map.size();
    let label = format!("environment map {name} ({w}×{h})");
    let r = &mut session.render;
    ui.checkbox(&mut r.environment, label);
    if r.environment {
        ui.add(egui::Slider::new(&mut r.env_rotation_deg, -180.0..=180.0).text("map rotation (°)"));
        ui.add(egui::Slider::new(&mut r.env_intensity, 0.01..=100.0).logarithmic(true).text("map intensity"));
        ui.horizontal(|ui| {
            ui.label("path tracer samples it");
            for (s, label) in [
                (kinema_trace::EnvSampling::Importance, "by importance"),
                (kinema_trace::EnvSampling::Uniform, "uniformly"),
                (kinema_trace::EnvSampling::Bsdf, "not (BSDF only)"),
            ] {
                ui.selectable_value(&mut r.env_sampling, s, label);
            }
        });
    }
}
