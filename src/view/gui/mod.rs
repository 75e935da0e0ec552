//! The viewer's UI: a side panel of controls and readouts, and the render
//! area, which takes the rest of the window. [`Gui`] holds UI state only;
//! the controls edit the [`Session`]'s plain settings, and discrete
//! requests come back as [`Action`]s.

mod bvh;
mod camera;
mod morph;
mod overlay;
mod playback;
mod plot;
mod render;
mod scene;
mod stats;
mod viewport;

use super::session::Session;
use egui::{Rect, TextureId};
use kinema_anim::ClipSelection;
use std::path::PathBuf;

/// Default width of the side panel, in points.
const PANEL_WIDTH: f32 = 360.0;

/// A request from the UI that the app carries out after the egui pass.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Open a scene file (the current one stays if it fails).
    Open(PathBuf),
    /// Reload the embedded default scene.
    OpenDefault,
    /// Write a PNG of the traced image.
    Screenshot,
    FrameScene,
    GltfCamera(usize),
    /// Step playback by this many frames (negative: backwards).
    Step(f32),
    SetClip(ClipSelection),
    /// Save the current view as a bookmark beside the scene file.
    SaveView,
    /// Reopen the current file on another of its scenes.
    OpenScene(usize),
}

/// What one egui pass produced besides the drawing.
#[derive(Clone, Debug, Default)]
pub struct GuiOutput {
    /// The render area, in egui points.
    pub render_rect: Option<Rect>,
    /// The panel, in egui points (`None` while hidden).
    pub panel_rect: Option<Rect>,
    pub actions: Vec<Action>,
}

/// UI-only state.
#[derive(Debug)]
pub struct Gui {
    pub show_panel: bool,
    /// The last error (a file that failed to open, a failed screenshot).
    pub error: Option<String>,
    /// The last informational message (where a screenshot went).
    pub notice: Option<String>,
    /// Text of the "open file" field.
    pub path_field: String,
}

impl Default for Gui {
    fn default() -> Self {
        Gui { show_panel: true, error: None, notice: None, path_field: String::new() }
    }
}

impl Gui {
    /// Draws one frame of UI: panel (when shown), then the render area
    /// showing `texture`. Keyboard and mouse controls of the render area
    /// edit `session.camera` and `session.player` directly.
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &mut Session, texture: TextureId) -> GuiOutput {
        let mut out = GuiOutput::default();
        self.shortcuts(ui, session, &mut out.actions);
        if self.show_panel {
            let panel =
                egui::Panel::left("kinema_panel").resizable(true).default_size(PANEL_WIDTH).size_range(220.0..=640.0);
            let response = panel.show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.panel(ui, session, &mut out.actions));
            });
            out.panel_rect = Some(response.response.rect);
        }
        let central = egui::CentralPanel::no_frame().show(ui, |ui| viewport::show(ui, session, texture));
        out.render_rect = Some(central.inner);
        out
    }

    fn panel(&mut self, ui: &mut egui::Ui, session: &mut Session, actions: &mut Vec<Action>) {
        ui.heading("Kinema");
        scene::show(ui, self, session, actions);
        egui::CollapsingHeader::new("Stats").default_open(true).show(ui, |ui| stats::show(ui, session));
        egui::CollapsingHeader::new("Playback").default_open(true).show(ui, |ui| playback::show(ui, session, actions));
        egui::CollapsingHeader::new("Camera").default_open(true).show(ui, |ui| camera::show(ui, session, actions));
        egui::CollapsingHeader::new("Render").default_open(true).show(ui, |ui| render::show(ui, session));
        egui::CollapsingHeader::new("BVH").default_open(true).show(ui, |ui| bvh::show(ui, session));
        egui::CollapsingHeader::new("Overlay").default_open(true).show(ui, |ui| overlay::show(ui, session));
        egui::CollapsingHeader::new("Morph weights").default_open(false).show(ui, |ui| morph::show(ui, session));
        ui.separator();
        ui.small(
            "H: hide panel · Space: play/pause · Enter: next clip · C: next camera · F: frame · P: screenshot · \
             B: bookmark view · 1-9: bookmarks · Left/Right: step",
        );
    }

    /// Keys that work anywhere unless a text field has the keyboard. They
    /// are consumed, so a focused button does not also see Space.
    fn shortcuts(&mut self, ui: &egui::Ui, session: &mut Session, actions: &mut Vec<Action>) {
        if ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        let none = egui::Modifiers::NONE;
        ui.input_mut(|i| {
            if i.consume_key(none, egui::Key::Space) {
                session.player.playing = !session.player.playing;
            }
            if i.consume_key(none, egui::Key::H) {
                self.show_panel = !self.show_panel;
            }
            if i.consume_key(none, egui::Key::C) {
                session.next_camera();
            }
            if i.consume_key(none, egui::Key::Enter) {
                actions.push(Action::SetClip(session.next_clip()));
            }
            // 1-9: the bookmarks in the order saved.
            let digits = [
                egui::Key::Num1,
                egui::Key::Num2,
                egui::Key::Num3,
                egui::Key::Num4,
                egui::Key::Num5,
                egui::Key::Num6,
                egui::Key::Num7,
                egui::Key::Num8,
                egui::Key::Num9,
            ];
            for (k, key) in digits.into_iter().enumerate() {
                if i.consume_key(none, key) {
                    if let Some(view) = session.bookmarks.get(k).map(|b| b.camera()) {
                        session.use_view(view);
                    }
                }
            }
            let keyed = [
                (egui::Key::F, Action::FrameScene),
                (egui::Key::P, Action::Screenshot),
                (egui::Key::B, Action::SaveView),
                (egui::Key::ArrowRight, Action::Step(1.0)),
                (egui::Key::ArrowLeft, Action::Step(-1.0)),
            ];
            for (key, action) in keyed {
                if i.consume_key(none, key) {
                    actions.push(action);
                }
            }
        });
    }
}
