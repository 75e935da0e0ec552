//! The panel's playback section: play/pause, step, speed, loop mode,
//! timeline scrubber, clip selector, and the clip mixer (several clips at once, each with
//! its own time cursor).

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
    if session.clips().len() > 1 {
        egui::CollapsingHeader::new("mix clips")
            .default_open(matches!(session.player.clip, ClipSelection::Mix(_)))
            .show(ui, |ui| mixer(ui, session, actions, t));
    }
}

/// One toggle per clip (the ticked ones play together) and, for each ticked clip, a time
/// cursor: where in that clip it is now (the playback time plus the clip's own shift).
fn mixer(ui: &mut egui::Ui, session: &mut Session, actions: &mut Vec<Action>, t: f32) {
    let n = session.clips().len();
    let current = session.player.clip;
    let mixing = matches!(current, ClipSelection::Mix(_));
    let mut ticked: Vec<bool> = (0..n).map(|k| mixing && current.includes(k, n)).collect();
    let before = ticked.clone();
    let clips: Vec<(String, f32)> = session.clips().iter().take(kinema_anim::MAX_MIX_CLIPS).cloned().collect();
    for (k, ((name, dur), tick)) in clips.into_iter().zip(ticked.iter_mut()).enumerate() {
        ui.horizontal(|ui| {
            ui.checkbox(tick, clip_name(&name, k));
            if *tick && mixing {
                let offset = session.clip_offset(k);
                // Mixed clips loop over their own durations.
                let mut local = if dur > 0.0 { (t + offset).rem_euclid(dur) } else { 0.0 };
                let slider = egui::Slider::new(&mut local, 0.0..=dur.max(1e-3)).text("s").show_value(true);
                if ui.add_enabled(dur > 0.0, slider).on_hover_text("this clip's own time cursor").changed() {
                    session.set_clip_offset(k, local - t);
                }
            }
        });
    }
    if ticked != before {
        // Even one ticked clip stays a mix: it keeps its time cursor and loops on its own.
        let picked = (0..n).filter(|&k| ticked[k]);
        actions.push(Action::SetClip(ClipSelection::mix(picked)));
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
        sel @ ClipSelection::Mix(_) => {
            let names: Vec<String> =
                (0..clips.len()).filter(|&k| sel.includes(k, clips.len())).map(|k| k.to_string()).collect();
            if names.is_empty() {
                "no clip (mix)".to_owned()
            } else {
                format!("mix of clips {}", names.join(" + "))
            }
        }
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
