//! The panel's morph section: pick a mesh node with morph targets and set its weights by
//! hand, replacing what the clip gives (a static mesh then deforms, and is refitted).

use super::Session;
use crate::view::morph::MAX_WEIGHT;

/// Morph weight sliders for `session.morph`.
pub fn show(ui: &mut egui::Ui, session: &mut Session) {
    if session.morph_nodes.is_empty() {
        ui.small("no mesh in this scene has morph targets");
        return;
    }
    let nodes = &session.morph_nodes;
    let m = &mut session.morph;
    let selected = m.selected.and_then(|n| nodes.iter().find(|x| x.node == n)).unwrap_or(&nodes[0]);
    let mut node = selected.node;
    egui::ComboBox::from_label("mesh node").selected_text(&selected.name).show_ui(ui, |ui| {
        for n in nodes {
            ui.selectable_value(&mut node, n.node, format!("{} ({} targets)", n.name, n.defaults.len()));
        }
    });
    m.selected = Some(node);
    let Some(info) = nodes.iter().find(|x| x.node == node) else { return };
    let mut on = m.overrides.contains_key(&node);
    ui.checkbox(&mut on, "set the weights by hand (replaces the clip)");
    match (on, m.overrides.contains_key(&node)) {
        (true, false) => {
            m.overrides.insert(node, info.defaults.clone());
        }
        (false, true) => {
            m.overrides.remove(&node);
        }
        _ => {}
    }
    if let Some(weights) = m.overrides.get_mut(&node) {
        for (k, w) in weights.iter_mut().enumerate() {
            ui.add(egui::Slider::new(w, -MAX_WEIGHT..=MAX_WEIGHT).text(format!("target {k}")));
        }
        if ui.button("file's weights").clicked() {
            weights.clone_from(&info.defaults);
        }
    }
    if !m.overrides.is_empty() {
        ui.small(format!("{} node(s) set by hand", m.overrides.len()));
    }
}
