//! The panel's scene section: what is loaded, opening another file, and
//! the last error or notice.

use super::{Action, Gui, Session};
use std::path::PathBuf;

/// Scene name and counts, the open-file row, then messages.
pub fn show(ui: &mut egui::Ui, gui: &mut Gui, session: &Session, actions: &mut Vec<Action>) {
    let s = session.scene();
    ui.label(egui::RichText::new(session.name()).strong());
    ui.label(format!(
        "{} nodes · {} meshes · {} tris · {} clips · {} cameras",
        s.nodes.len(),
        s.meshes.len(),
        s.triangle_count(),
        s.clips.len(),
        s.cameras.len()
    ));
    if s.scene_names.len() > 1 {
        let current = s.scene_index.and_then(|i| s.scene_names.get(i)).cloned().unwrap_or_default();
        egui::ComboBox::from_label("scene").selected_text(current).show_ui(ui, |ui| {
            for (k, name) in s.scene_names.iter().enumerate() {
                if ui.selectable_label(s.scene_index == Some(k), format!("{k}: {name}")).clicked() {
                    actions.push(Action::OpenScene(k));
                }
            }
        });
    }
    ui.horizontal(|ui| {
        let field = egui::TextEdit::singleline(&mut gui.path_field).hint_text("path/to/scene.glb").desired_width(170.0);
        let response = ui.add(field);
        let enter = response.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if (ui.button("Open").clicked() || enter) && !gui.path_field.trim().is_empty() {
            actions.push(Action::Open(PathBuf::from(gui.path_field.trim())));
        }
        if ui.button("Default").on_hover_text("Load the embedded default scene").clicked() {
            actions.push(Action::OpenDefault);
        }
    });
    ui.small("…or drop a .gltf / .glb file on the window.");
    if let Some(err) = &gui.error {
        ui.horizontal_wrapped(|ui| {
            ui.colored_label(ui.visuals().error_fg_color, format!("⚠ {err}"));
        });
        if ui.small_button("Dismiss").clicked() {
            gui.error = None;
        }
    }
    if let Some(notice) = &gui.notice {
        ui.horizontal_wrapped(|ui| ui.label(notice));
    }
    ui.separator();
}
