//! The render area: shows the traced image over the whole space left of
//! the panel and turns mouse and keys there into camera moves.

use super::Session;
use egui::{Color32, Key, PointerButton, Pos2, Rect, Sense, TextureId, Vec2};
use glam::Vec3;

/// Orbit rate, radians per point dragged.
const ORBIT_RATE: f32 = 0.006;
/// Look rate, radians per point dragged.
const LOOK_RATE: f32 = 0.003;
/// Points of smooth scroll per dolly notch.
const POINTS_PER_NOTCH: f32 = 50.0;

/// Paints `texture` over the available space, applies camera input, and
/// returns the area used (in points).
pub fn show(ui: &mut egui::Ui, session: &mut Session, texture: TextureId) -> Rect {
    let rect = ui.max_rect();
    let response = ui.allocate_rect(rect, Sense::click_and_drag());
    let uv = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
    ui.painter().image(texture, rect, uv, Color32::WHITE);
    mouse(ui, &response, session, rect.height());
    keys(ui, session);
    rect
}

fn mouse(ui: &egui::Ui, response: &egui::Response, session: &mut Session, height: f32) {
    let delta = response.drag_delta();
    let shift = ui.input(|i| i.modifiers.shift);
    let cam = &mut session.camera;
    let mut moved = delta != Vec2::ZERO;
    if response.dragged_by(PointerButton::Middle) || (shift && response.dragged_by(PointerButton::Primary)) {
        cam.pan(delta.x, delta.y, height);
    } else if response.dragged_by(PointerButton::Primary) {
        cam.orbit(delta.x, delta.y, ORBIT_RATE);
    } else if response.dragged_by(PointerButton::Secondary) {
        cam.look(delta.x, delta.y, LOOK_RATE);
    } else {
        moved = false;
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            cam.dolly(scroll / POINTS_PER_NOTCH);
            moved = true;
        }
    }
    if moved {
        session.gltf_camera = None;
    }
}

/// WASD/QE fly at half the orbit distance per second (Shift: 4x faster).
fn keys(ui: &egui::Ui, session: &mut Session) {
    if ui.ctx().egui_wants_keyboard_input() {
        return;
    }
    let (dir, dt, fast) = ui.input(|i| {
        let axis = |plus: Key, minus: Key| f32::from(i.key_down(plus)) - f32::from(i.key_down(minus));
        let dir = Vec3::new(axis(Key::D, Key::A), axis(Key::E, Key::Q), axis(Key::W, Key::S));
        (dir, i.stable_dt.min(0.1), i.modifiers.shift)
    });
    if dir != Vec3::ZERO {
        let speed = session.camera.distance.max(0.1) * 0.5 * if fast { 4.0 } else { 1.0 };
        session.camera.fly(dir.normalize() * speed * dt);
        session.gltf_camera = None;
    }
}
