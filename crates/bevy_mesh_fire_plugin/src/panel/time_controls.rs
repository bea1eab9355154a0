//! The panel's time controls: pause, one step, the fire clock's speed ([`Time<Fire>`]).

use bevy::prelude::*;
use bevy_egui::egui;

use super::{FirePanel, FirePanelState};
use crate::clock::{Fire, FireTime};

/// Pause / Run, Step (one run of the fire schedule, then paused) and the clock's speed.
pub(crate) fn ui(ui: &mut egui::Ui, panel: &mut FirePanel) {
    ui.horizontal(|ui| {
        let paused = panel.time.is_paused();
        if ui.button(if paused { "Run" } else { "Pause" }).clicked() {
            if paused {
                panel.time.unpause();
            } else {
                panel.time.pause();
            }
        }
        if ui
            .add_enabled(paused, egui::Button::new("Step"))
            .on_hover_text("One run of the fire schedule, then paused again")
            .clicked()
        {
            panel.state.single_step = true;
            panel.time.unpause();
        }
        let mut speed = panel.time.relative_speed() as f32;
        let slider = egui::Slider::new(&mut speed, 0.0..=4.0)
            .text("speed")
            .logarithmic(false);
        if ui.add(slider).changed() {
            panel.time.set_relative_speed(f64::from(speed));
        }
    });
    ui.label(format!("fire clock {:.2} s", panel.time.elapsed_secs_f64()));
}

/// After one run of the fire schedule that [`ui`]'s Step let through, the clock pauses again.
pub(crate) fn end_single_step(mut state: ResMut<FirePanelState>, mut time: ResMut<Time<Fire>>) {
    if state.single_step {
        state.single_step = false;
        time.pause();
    }
}
