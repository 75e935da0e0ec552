//! The panel's camera section: glTF camera selector, framing and lens.

use super::{Action, Session};
use crate::view::camera::OrbitCamera;

/// Camera controls for `session.camera`.
pub fn show(ui: &mut egui::Ui, session: &mut Session, actions: &mut Vec<Action>) {
    ui.horizontal(|ui| {
        let cameras = &session.scene().cameras;
        let selected = session.gltf_camera.and_then(|i| cameras.get(i).map(|c| camera_name(c.name.as_deref(), i)));
        egui::ComboBox::from_id_salt("gltf_camera")
            .selected_text(selected.unwrap_or_else(|| "free camera".to_owned()))
            .show_ui(ui, |ui| {
                for (i, cam) in cameras.iter().enumerate() {
                    let name = camera_name(cam.name.as_deref(), i);
                    if ui.selectable_label(session.gltf_camera == Some(i), name).clicked() {
                        actions.push(Action::GltfCamera(i));
                    }
                }
            });
        if ui.button("Frame (F)").clicked() {
            actions.push(Action::FrameScene);
        }
    });
    bookmarks(ui, session, actions);
    lens(ui, &mut session.camera);
    ui.small("Left drag: orbit · Middle/Shift+left: pan · Wheel: dolly · Right drag: look · WASD/QE: fly");
}

/// The saved views of the scene file (`FILE.kinema.json`) and the button that adds one.
fn bookmarks(ui: &mut egui::Ui, session: &mut Session, actions: &mut Vec<Action>) {
    ui.horizontal_wrapped(|ui| {
        let save = ui.add_enabled(session.source.is_some(), egui::Button::new("Bookmark view (B)"));
        if save.on_disabled_hover_text("the embedded default scene has no file to keep bookmarks beside").clicked() {
            actions.push(Action::SaveView);
        }
        let mut chosen = None;
        for (k, b) in session.bookmarks.iter().enumerate() {
            let label = if k < 9 { format!("{} ({})", b.name, k + 1) } else { b.name.clone() };
            if ui.button(label).clicked() {
                chosen = Some(b.camera());
            }
        }
        if let Some(view) = chosen {
            session.use_view(view);
        }
    });
}

/// Projection, FOV or view height, aperture and focus.
fn lens(ui: &mut egui::Ui, cam: &mut OrbitCamera) {
    let mut ortho = cam.ortho_half_height.is_some();
    if ui.checkbox(&mut ortho, "orthographic").changed() {
        cam.set_orthographic(ortho);
    }
    if let Some(h) = &mut cam.ortho_half_height {
        let mut height = *h * 2.0;
        let big = (height * 10.0).max(100.0);
        if ui.add(egui::Slider::new(&mut height, 1e-3..=big).text("view height (m)").logarithmic(true)).changed() {
            *h = height * 0.5;
        }
        return;
    }
    let mut fov = cam.fov_y.to_degrees();
    if ui.add(egui::Slider::new(&mut fov, 5.0..=120.0).text("FOV (°)")).changed() {
        cam.fov_y = fov.to_radians();
    }
    let wide = (cam.distance * 0.1).max(0.5);
    ui.add(egui::Slider::new(&mut cam.aperture, 0.0..=wide).text("aperture (m)").logarithmic(true));
    let far = (cam.distance * 4.0).max(100.0);
    ui.add(egui::Slider::new(&mut cam.focus, 0.01..=far).text("focus (m)").logarithmic(true));
}

fn camera_name(name: Option<&str>, index: usize) -> String {
    match name {
        Some(n) if !n.is_empty() => format!("{index}: {n}"),
        _ => format!("camera {index}"),
    }
}
