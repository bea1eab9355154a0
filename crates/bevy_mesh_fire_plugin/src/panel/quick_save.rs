//! The panel's quick save (feature `serialize`): one [`FireSave`] kept in memory, restored
//! onto the same entities.

use bevy::prelude::*;
use bevy_egui::egui;

use super::{FirePanel, FirePanelState};
use crate::clock::Fire;
use crate::save::FireSave;

/// Quick save / Quick load, and what the last one said.
pub(crate) fn ui(ui: &mut egui::Ui, panel: &mut FirePanel) {
    ui.horizontal(|ui| {
        if ui.button("Quick save").clicked() {
            panel.commands.queue(quick_save);
        }
        if ui
            .add_enabled(
                panel.state.quick_save.is_some(),
                egui::Button::new("Quick load"),
            )
            .clicked()
        {
            panel.commands.queue(quick_load);
        }
        ui.label(&panel.state.quick_save_message);
    });
}

/// Captures every fire into the panel's slot.
fn quick_save(world: &mut World) {
    let save = FireSave::capture(world);
    let fires = save.entities().count();
    let at = world
        .get_resource::<Time<Fire>>()
        .map_or(0.0, Time::elapsed_secs_f64);
    let mut panel = world.resource_mut::<FirePanelState>();
    panel.quick_save_message = format!("saved {fires} fires at {at:.2} s");
    panel.quick_save = Some(save);
}

/// Restores the panel's slot (it stays there, to load again).
fn quick_load(world: &mut World) {
    let Some(save) = world.resource_mut::<FirePanelState>().quick_save.take() else {
        return;
    };
    let result = save.restore(world);
    let mut panel = world.resource_mut::<FirePanelState>();
    panel.quick_save_message = match result {
        Ok(()) => "loaded".to_owned(),
        Err(e) => format!("not loaded: {e}"),
    };
    panel.quick_save = Some(save);
}
