//! The panel's playback section: play/pause, step, speed, loop mode,
//! timeline scrubber and clip selector.

use super::{Action, Session};
use kinema_anim::{ClipSelection, Repeat};

/// Playback controls for `session.player`.
pub fn show(ui: &mut egui::Ui, session: &mut Session, actions: &mut Vec<Action>) {
    clip_selector(ui, session, actions);
    let duration = session.duration();
    ui.horizontal(|ui| {
        if ui.button("⏮").on_hover_text("Step back one frame (Left arrow)").clicked() {
            actions.push(Action::Step(-1.0));
        }
        let label = if session.player.playing { "⏸ Pause" } else { "▶ Play" };
        if ui.button(label).on_hover_text("Space").clicked() {
            session.player.playing = !session.player.playing;
        }
        if ui.button("⏭").on_hover_text("Step one frame (Right arrow)").clicked() {
            actions.push(Action::Step(1.0));
        }
        egui::ComboBox::from_id_salt("repeat").selected_text(repeat_label(session.player.repeat)).show_ui(ui, |ui| {
            for r in [Repeat::Loop, Repeat::Clamp, Repeat::PingPong] {
                ui.selectable_value(&mut session.player.repeat, r, repeat_label(r));
            }
        });
    });
    ui.add(egui::Slider::new(&mut session.player.speed, -2.0..=4.0).text("speed").step_by(0.05));
    let mut t = session.player.local_time(duration);
    let slider = egui::Slider::new(&mut t, 0.0..=duration.max(1e-3)).text("time (s)");
    if ui.add_enabled(duration > 0.0, slider).changed() {
        session.player.scrub(t);
    }
}

fn clip_selector(ui: &mut egui::Ui, session: &Session, actions: &mut Vec<Action>) {
    let clips = session.clips();
    if clips.is_empty() {
        ui.label("No animation clips: a still scene.");
        return;
    }
    let current = session.player.clip;
    let name = |c: ClipSelection| match c {
        ClipSelection::One(i) => clips.get(i).map_or_else(|| format!("clip {i}"), |c| clip_name(&c.0, i)),
        ClipSelection::All => "all clips together".to_owned(),
    };
    egui::ComboBox::from_label("clip").selected_text(name(current)).show_ui(ui, |ui| {
        let options = (0..clips.len()).map(ClipSelection::One).chain((clips.len() > 1).then_some(ClipSelection::All));
        for option in options {
            if ui.selectable_label(option == current, name(option)).clicked() && option != current {
                actions.push(Action::SetClip(option));
            }
        }
    });
}

fn clip_name(name: &str, index: usize) -> String {
    if name.is_empty() {
        format!("clip {index}")
    } else {
        format!("{index}: {name}")
    }
}

fn repeat_label(r: Repeat) -> &'static str {
    match r {
        Repeat::Loop => "Loop",
        Repeat::Clamp => "Once (clamp)",
        Repeat::PingPong => "Ping-pong",
    }
}
