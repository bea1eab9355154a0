//! The panel's table of flammable entities: surface status (and why it failed), burnt
//! fraction, fronts, samples and particles, with buttons that ignite, put out or reset one.

use bevy::ecs::query::QueryData;
use bevy::prelude::*;
use bevy_egui::egui;

use super::FirePanel;
use crate::components::{Burning, FireState, SurfaceStatus};
use crate::events::{Extinguish, Ignite, IgnitionPoint, ResetFire};

/// Most rows drawn (burning entities first); a village of a thousand props stays readable.
const MAX_ROWS: usize = 40;

/// What a row shows of one flammable entity.
#[derive(QueryData)]
pub(crate) struct Row {
    pub(crate) entity: Entity,
    pub(crate) name: Option<&'static Name>,
    pub(crate) state: &'static FireState,
    pub(crate) burning: Has<Burning>,
    pub(crate) at: Option<&'static GlobalTransform>,
}

/// What a row's button asked for.
enum Action {
    /// (Carries the entity's origin, for a surface still being built.)
    Ignite(Vec3),
    PutOut,
    Reset,
}

/// The table.
pub(crate) fn ui(ui: &mut egui::Ui, panel: &mut FirePanel) {
    let mut rows: Vec<RowItem> = panel.bodies.iter().collect();
    if rows.is_empty() {
        ui.label("No entity is Flammable yet.");
        return;
    }
    // Burning first, then by entity: a stable order (query order is the archetypes').
    rows.sort_by_key(|row| (!row.burning, row.entity));
    let mut actions = Vec::new();
    egui::Grid::new("bevy_mesh_fire bodies")
        .striped(true)
        .num_columns(5)
        .show(ui, |ui| {
            ui.strong("entity");
            ui.strong("surface");
            ui.strong("burnt");
            ui.strong("fronts / samples / particles");
            ui.end_row();
            for row in rows.iter().take(MAX_ROWS) {
                let name = match row.name {
                    Some(name) => name.as_str().to_owned(),
                    None => format!("{}", row.entity),
                };
                ui.label(if row.burning {
                    format!("🔥 {name}")
                } else {
                    name
                });
                status_ui(ui, row.state.status());
                ui.add(
                    egui::ProgressBar::new(row.state.burnt_fraction())
                        .desired_width(80.0)
                        .show_percentage(),
                );
                ui.label(format!(
                    "{} / {} / {}",
                    row.state.front_count(),
                    row.state.live_samples(),
                    row.state.live_particles()
                ));
                ui.horizontal(|ui| {
                    if ui.small_button("Ignite").clicked() {
                        let origin = row.at.map_or(Vec3::ZERO, GlobalTransform::translation);
                        actions.push((row.entity, Action::Ignite(origin)));
                    }
                    if ui
                        .small_button("Put out")
                        .on_hover_text("Puts out fire within its bounds (neighbours there too)")
                        .clicked()
                    {
                        actions.push((row.entity, Action::PutOut));
                    }
                    if ui.small_button("Reset").clicked() {
                        actions.push((row.entity, Action::Reset));
                    }
                });
                ui.end_row();
            }
        });
    if rows.len() > MAX_ROWS {
        ui.label(format!("… and {} more", rows.len() - MAX_ROWS));
    }
    for (entity, action) in actions {
        act(panel, entity, action);
    }
}

/// A surface's status, and the reason when it failed.
fn status_ui(ui: &mut egui::Ui, status: &SurfaceStatus) {
    match status {
        SurfaceStatus::WaitingForMesh => ui.label("waiting for mesh"),
        SurfaceStatus::Building => ui.label("building"),
        SurfaceStatus::Ready => ui.label("ready"),
        SurfaceStatus::Failed(reason) => ui
            .colored_label(egui::Color32::LIGHT_RED, format!("failed: {reason}"))
            .on_hover_text(reason),
    };
}

/// Carries out a row's button through the events a game uses.
fn act(panel: &mut FirePanel, entity: Entity, action: Action) {
    // World bounds of a built surface: its centre, its half diagonal, its top.
    let bounds = panel.built.get(entity).ok().map(|(body, at)| {
        let [lo, hi] = body.shared.surface.bounds();
        let center = at.transform_point((lo + hi) * 0.5);
        let top = at.transform_point(Vec3::new((lo.x + hi.x) * 0.5, hi.y, (lo.z + hi.z) * 0.5));
        let scale = at.to_scale_rotation_translation().0.max_element();
        (center, (hi - lo).length() * 0.5 * scale, top)
    });
    match action {
        Action::Ignite(origin) => {
            // (A world point lights the closest point of the surface: its top, or the
            // entity's origin while the surface is still being built.)
            let at = bounds.map_or(origin, |(_, _, top)| top);
            panel.commands.trigger(Ignite {
                entity,
                at: IgnitionPoint::World(at),
            });
        }
        Action::PutOut => {
            if let Some((center, radius, _)) = bounds {
                panel.commands.trigger(Extinguish {
                    center,
                    radius: radius * 1.01,
                });
            }
        }
        Action::Reset => panel.commands.trigger(ResetFire { entity }),
    }
}
