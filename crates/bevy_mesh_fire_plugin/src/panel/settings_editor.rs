//! The panel's editors of [`crate::FireSettings`] and [`crate::Wind`]: each edits a copy and
//! writes the resource back only when a value changed (the flame renderer and the wind
//! grid react to changes, so an idle panel must not make any).

use bevy::prelude::*;
use bevy_egui::egui;

use super::FirePanel;
use crate::settings::FireSettings;

/// The live settings (spread, flames, ignition) and those new or reset surfaces take.
pub(crate) fn fire_settings_ui(ui: &mut egui::Ui, panel: &mut FirePanel) {
    let mut s = panel.settings.clone();
    ui.label("Spread (live; a Flammable's own values win)");
    ui.add(egui::Slider::new(&mut s.fronts.speed, 0.0..=3.0).text("base speed"));
    ui.add(egui::Slider::new(&mut s.fronts.k_wind, 0.0..=3.0).text("wind coupling"));
    ui.add(egui::Slider::new(&mut s.fronts.k_slope, 0.0..=3.0).text("slope coupling"));
    ui.separator();
    ui.label("Flames (live)");
    let f = &mut s.flames;
    ui.add(egui::Slider::new(&mut f.emission_rate, 0.0..=40.0).text("emission per vertex"));
    ui.add(egui::Slider::new(&mut f.buoyancy, 0.0..=10.0).text("buoyancy"));
    ui.add(egui::Slider::new(&mut f.cooling, 0.0..=5.0).text("cooling"));
    ui.add(egui::Slider::new(&mut f.fading, 0.0..=5.0).text("fading"));
    ui.add(egui::Slider::new(&mut f.drag, 0.0..=10.0).text("drag"));
    ui.add(egui::Slider::new(&mut f.diffusion, 0.0..=0.5).text("diffusion"));
    ui.add(egui::Slider::new(&mut f.initial_size, 0.005..=0.5).text("size"));
    ui.add(egui::Slider::new(&mut f.growth, 0.0..=1.0).text("growth"));
    ui.separator();
    ui.label("Ignition (live)");
    ui.checkbox(&mut s.remote_ignition, "flames light what they touch");
    ui.add(
        egui::Slider::new(&mut s.flames.ignition_temperature, 0.0..=1.0)
            .text("ignition temperature"),
    );
    ui.add(egui::Slider::new(&mut s.wet_time, 0.0..=60.0).text("wet time (s)"));
    ui.separator();
    ui.label("New or reset surfaces");
    ui.add(egui::Slider::new(&mut s.fronts.burn_time, 0.1..=30.0).text("burn time (s)"));
    ui.add(egui::Slider::new(&mut s.fronts.h_max_edges, 0.25..=3.0).text("sample spacing (edges)"));
    if ui.button("Defaults").clicked() {
        s = FireSettings::default();
    }
    panel.settings.set_if_neq(s);
}

/// The uniform wind (heading, strength, rise), its turbulence and the gust emitters.
pub(crate) fn wind_ui(ui: &mut egui::Ui, panel: &mut FirePanel) {
    let velocity = panel.wind.velocity;
    let horizontal = Vec2::new(velocity.x, velocity.z);
    let mut strength = horizontal.length();
    let mut heading = horizontal.y.atan2(horizontal.x).to_degrees();
    let mut rise = velocity.y;
    ui.add(egui::Slider::new(&mut heading, -180.0..=180.0).text("heading (° from +X toward +Z)"));
    ui.add(egui::Slider::new(&mut strength, 0.0..=5.0).text("strength"));
    ui.add(egui::Slider::new(&mut rise, -2.0..=2.0).text("rise"));
    let (sin, cos) = heading.to_radians().sin_cos();
    let edited = Vec3::new(strength * cos, rise, strength * sin);
    // (The polar round trip moves a vector by rounding: write only what the user moved.)
    if edited.distance(velocity) > 1e-5 {
        panel.wind.velocity = edited;
    }
    turbulence_ui(ui, panel);
    let mut gusts: Vec<_> = panel.gusts.iter_mut().collect();
    gusts.sort_by_key(|(entity, _)| *entity);
    for (entity, mut gust) in gusts {
        ui.collapsing(format!("gust {entity}"), |ui| {
            let mut g = *gust;
            ui.add(egui::Slider::new(&mut g.speed, 0.0..=10.0).text("peak speed"));
            ui.add(egui::Slider::new(&mut g.period, 0.1..=30.0).text("period (s)"));
            ui.add(egui::Slider::new(&mut g.duty, 0.0..=1.0).text("duty"));
            gust.set_if_neq(g);
        });
    }
}

/// Turbulence on or off, its strength and scales. Changing it rebuilds the 4-D grid, so a
/// slider writes when it is let go, not on every frame of a drag.
fn turbulence_ui(ui: &mut egui::Ui, panel: &mut FirePanel) {
    let current = panel.wind.turbulence;
    let mut on = current.is_some();
    ui.checkbox(&mut on, "turbulence (Stam–Fiume)");
    if !on {
        panel.state.turbulence_draft = None;
        if current.is_some() {
            panel.wind.turbulence = None;
        }
        return;
    }
    let mut draft = panel.state.turbulence_draft.or(current).unwrap_or_default();
    let mut settled = current.is_none();
    for (value, range, text) in [
        (&mut draft.amplitude, 0.0..=5.0, "amplitude"),
        (&mut draft.period, 0.5..=32.0, "spatial period"),
        (&mut draft.time_period, 0.5..=60.0, "time period (s)"),
    ] {
        let response = ui.add(egui::Slider::new(value, range).text(text));
        settled |= response.drag_stopped() || (response.changed() && !response.dragged());
    }
    panel.state.turbulence_draft = Some(draft);
    if settled && current != Some(draft) {
        panel.wind.turbulence = Some(draft);
    }
    if panel.wind.turbulence == Some(draft) {
        panel.state.turbulence_draft = None;
    }
}
