//! The panel's overlay section: node boxes (which trees, which depth or the leaves, a fresh
//! rebuild blended in or side by side, one BLAS alone), skeletons and the legend, and what
//! the overlay of the shown frame drew.

use super::Session;
use kinema_bvh::NodeLevel;
use kinema_trace::overlay::{BoxOverlay, Compare, Trees, RED_GROWTH};

/// Deepest level the slider offers (deeper trees: use the leaves).
const MAX_SLIDER_DEPTH: u32 = 12;

/// Overlay controls for `session.overlay`.
pub fn show(ui: &mut egui::Ui, session: &mut Session) {
    let names: Vec<String> = session.last_update.blas.iter().map(|b| b.name.to_string()).collect();
    let o = &mut session.overlay;
    let mut on = o.boxes.is_some();
    ui.checkbox(&mut on, "node boxes (coloured by growth since their build)");
    o.boxes = match (on, o.boxes) {
        (true, None) => Some(BoxOverlay::default()),
        (true, b) => b,
        (false, _) => None,
    };
    if let Some(b) = &mut o.boxes {
        boxes(ui, b, &names);
    }
    ui.checkbox(&mut o.skeleton, "skeletons (joints and bones of every skin)");
    ui.checkbox(&mut o.legend, "legend");
    if let Some(s) = &session.overlay_stats {
        let mut line = format!("{} boxes", s.boxes);
        if let (Some(m), Some(x)) = (s.median_growth(), s.max_growth()) {
            line += &format!(" · growth median {m:.2}×, max {x:.2}×");
        }
        if s.without_reference > 0 {
            line += &format!(" · {} rotated (no reference)", s.without_reference);
        }
        if s.truncated {
            line += " · stopped at the box cap";
        }
        if s.joints > 0 {
            line += &format!(" · {} joints", s.joints);
        }
        ui.small(line);
        ui.small(format!("green 1× → yellow → red {RED_GROWTH}×+ · dimmed behind surfaces"));
    }
}

fn boxes(ui: &mut egui::Ui, b: &mut BoxOverlay, names: &[String]) {
    ui.horizontal(|ui| {
        for (t, label) in [(Trees::Both, "TLAS + BLAS"), (Trees::Tlas, "TLAS"), (Trees::Blas, "BLAS")] {
            ui.selectable_value(&mut b.trees, t, label);
        }
    });
    let mut leaves = b.level == NodeLevel::Leaves;
    ui.horizontal(|ui| {
        ui.checkbox(&mut leaves, "leaves");
        let mut depth = match b.level {
            NodeLevel::Depth(d) => d,
            NodeLevel::Leaves => kinema_trace::overlay::DEFAULT_DEPTH,
        };
        let slider = ui.add_enabled(!leaves, egui::Slider::new(&mut depth, 0..=MAX_SLIDER_DEPTH).text("depth"));
        b.level = if leaves { NodeLevel::Leaves } else { NodeLevel::Depth(depth) };
        slider.on_hover_text("depth in the traced 8-wide tree: 0 is the root's box");
    });
    egui::ComboBox::from_label("fresh rebuild").selected_text(compare_label(b.compare)).show_ui(ui, |ui| {
        for c in [Compare::Off, Compare::Blend, Compare::Side] {
            ui.selectable_value(&mut b.compare, c, compare_label(c));
        }
    });
    let selected = b.blas.and_then(|i| names.get(i as usize)).map_or("every BLAS", String::as_str);
    egui::ComboBox::from_label("boxes of").selected_text(selected).show_ui(ui, |ui| {
        ui.selectable_value(&mut b.blas, None, "every BLAS");
        for (i, n) in names.iter().enumerate() {
            ui.selectable_value(&mut b.blas, Some(i as u32), n);
        }
    });
}

fn compare_label(c: Compare) -> &'static str {
    match c {
        Compare::Off => "not shown",
        Compare::Blend => "blended in (cyan)",
        Compare::Side => "side by side",
    }
}
