//! The panel's BVH section: update policy and parameters, builder preset,
//! the per-BLAS table and the SAH ratio plot.

use super::plot;
use super::Session;
use crate::view::settings::{preset_label, PolicyKind};
use kinema_trace::VertexPrecision;
use kinema_trace::{PartialBudget, Preset, UpdatePolicy};

/// Rows shown in the per-BLAS table before "… and n more".
const MAX_ROWS: usize = 24;

/// BVH controls for `session.bvh`, and what the BLASes did last frame.
pub fn show(ui: &mut egui::Ui, session: &mut Session) {
    let b = &mut session.bvh;
    egui::ComboBox::from_label("update policy").selected_text(b.policy.label()).show_ui(ui, |ui| {
        for p in PolicyKind::ALL {
            ui.selectable_value(&mut b.policy, p, p.label());
        }
    });
    match b.policy {
        PolicyKind::RefitRebuildEvery => {
            ui.add(egui::Slider::new(&mut b.rebuild_every, 1..=120).text("rebuild every n frames"));
        }
        PolicyKind::SahThreshold => {
            ui.add(egui::Slider::new(&mut b.sah_ratio, 1.01..=4.0).text("rebuild at SAH ratio"));
        }
        PolicyKind::TemporalSah => {
            ui.add(egui::Slider::new(&mut b.tsah_poses, 1..=32).text("poses sampled over the clip"));
            if let Some((p, t)) = &session.topology {
                ui.small(format!(
                    "{p}: {} BLAS built over {} poses in {:.1} ms (+{:.1} ms sampling), then refitted",
                    t.blases, t.poses, t.ms, t.sample_ms
                ));
            }
        }
        PolicyKind::Partial => partial_budget(ui, &mut b.partial_budget),
        PolicyKind::Auto => {
            ui.small("per BLAS, the cheapest of refit, rotate, partial and the clip-aware tree, rebuilt when the trace lost pays for it (reasons below)");
            if let Some((p, t)) = session.topology.as_ref().filter(|(p, _)| *p == UpdatePolicy::Auto) {
                ui.small(format!(
                    "{p}: clip-aware trees for {} BLAS, over {} poses, in {:.1} ms (+{:.1} ms sampling)",
                    t.blases, t.poses, t.ms, t.sample_ms
                ));
            }
        }
        PolicyKind::Stale => {
            ui.add(egui::Slider::new(&mut b.stale_every, 1..=30).text("update every n frames"));
            ui.small("lossy: deforming meshes keep an old shape in between (bench --trade measures the error)");
        }
        _ => {}
    }
    ui.horizontal(|ui| {
        ui.label("builder preset");
        for p in [Preset::Fast, Preset::Balanced, Preset::High] {
            ui.selectable_value(&mut b.preset, p, preset_label(p));
        }
    });
    ui.horizontal(|ui| {
        ui.label("vertices");
        ui.selectable_value(&mut b.vertices, VertexPrecision::Exact, "f32");
        ui.selectable_value(&mut b.vertices, VertexPrecision::Grid16, "u16 (lossy)");
    });
    if b.vertices == VertexPrecision::Grid16 {
        ui.small("snapped to a 16-bit grid per mesh; measured slower than f32 (docs/accuracy.md)");
    }
    table(ui, session);
    let ratios: Vec<f32> = session.history.iter().map(|s| s.sah_ratio).collect();
    ui.label("worst SAH ratio (now / after last rebuild)");
    let (lo, hi) = plot::line(ui, "worst SAH ratio", &ratios, 1.0, 0.25, 60.0);
    ui.small(format!("range {lo:.2} – {hi:.2}; dashed line = 1.0"));
}

/// The `partial` budget: a fraction of each BLAS, or milliseconds of subtree rebuilds.
fn partial_budget(ui: &mut egui::Ui, budget: &mut PartialBudget) {
    let mut in_ms = matches!(budget, PartialBudget::Ms(_));
    ui.horizontal(|ui| {
        ui.label("budget per update");
        ui.selectable_value(&mut in_ms, false, "fraction of the BLAS");
        ui.selectable_value(&mut in_ms, true, "milliseconds");
    });
    *budget = match (*budget, in_ms) {
        (PartialBudget::Fraction(mut f), false) => {
            ui.add(egui::Slider::new(&mut f, 0.0..=1.0).text("of the triangles rebuilt"));
            PartialBudget::Fraction(f)
        }
        (PartialBudget::Ms(mut ms), true) => {
            ui.add(egui::Slider::new(&mut ms, 0.0..=50.0).text("ms of subtree rebuilds"));
            PartialBudget::Ms(ms)
        }
        (_, false) => PartialBudget::Fraction(kinema_trace::PARTIAL_FRACTION),
        (_, true) => PartialBudget::Ms(1.0),
    };
    ui.small("each update refits, then rebuilds the subtrees whose SAH grew most, within the budget");
}

fn table(ui: &mut egui::Ui, session: &Session) {
    let rows = &session.last_update.blas;
    if rows.is_empty() {
        ui.label("No BLAS yet.");
        return;
    }
    let (refits, rebuilds) = (session.last_update.refits, session.last_update.rebuilds);
    ui.label(format!("{} BLAS · last update: {refits} refits, {rebuilds} rebuilds", rows.len()));
    let s = &session.sharing;
    ui.label(format!("{} instances · {} shared BLAS, {} own, {} deforming", s.instances, s.shared, s.own, s.deforming));
    if let Some((members, groups)) = session.crowd {
        ui.label(format!(
            "crowd: {members} members in {groups} phase groups · {:.0} B per deforming triangle",
            s.bytes_per_deforming_triangle()
        ));
    }
    if let Some(r) = rows.iter().find(|r| r.deforming) {
        ui.small(format!("{}: {} — {} (hover \"did\" for each BLAS)", r.name, r.action.name(), r.reason));
    }
    let grid = egui::Grid::new("blas_table").striped(true).num_columns(7).spacing([6.0, 2.0]);
    egui::ScrollArea::horizontal().id_salt("blas_scroll").show(ui, |ui| {
        grid.show(ui, |ui| {
            for h in ["BLAS", "tris", "did", "ms", "SAH", "ratio", "refits"] {
                ui.strong(h);
            }
            ui.end_row();
            for r in rows.iter().take(MAX_ROWS) {
                ui.label(&*r.name);
                ui.label(r.primitives.to_string());
                ui.label(r.action.name()).on_hover_text(format!("why: {}", r.reason));
                ui.label(format!("{:.2}", r.ms));
                ui.label(format!("{:.1}", r.sah)).on_hover_text(format!("after last rebuild: {:.2}", r.sah_at_rebuild));
                ui.label(format!("{:.2}×", r.sah_ratio()));
                ui.label(r.refits_since.to_string());
                ui.end_row();
            }
        })
    });
    if rows.len() > MAX_ROWS {
        ui.small(format!("… and {} more", rows.len() - MAX_ROWS));
    }
}
