//! The panel's brush (feature `picking`): while the panel is open, a click on a flammable
//! mesh lights a fire, puts fire out or paints fuel where it lands.

use bevy::prelude::*;
use bevy_egui::egui;

use super::{Brush, FirePanel, FirePanelState};
use crate::components::Flammable;
use crate::events::{Extinguish, Ignite, IgnitionPoint, PaintFuel};
use crate::picking::IgniteOnClick;

/// The brush's mode and radius.
pub(crate) fn ui(ui: &mut egui::Ui, panel: &mut FirePanel) {
    let mut brush = panel.state.brush;
    ui.horizontal(|ui| {
        ui.label("click:");
        ui.selectable_value(&mut brush, Brush::Off, "nothing");
        ui.selectable_value(&mut brush, Brush::Ignite, "ignite");
        let radius = match brush {
            Brush::Extinguish(r) => r,
            _ => 0.5,
        };
        ui.selectable_value(&mut brush, Brush::Extinguish(radius), "put out");
        let (fuel, radius) = match brush {
            Brush::Fuel { fuel, radius } => (fuel, radius),
            _ => (0.0, 0.5),
        };
        ui.selectable_value(&mut brush, Brush::Fuel { fuel, radius }, "paint fuel");
    });
    match &mut brush {
        Brush::Extinguish(radius) => {
            ui.add(egui::Slider::new(radius, 0.05..=5.0).text("put-out radius"));
        }
        Brush::Fuel { fuel, radius } => {
            ui.add(egui::Slider::new(fuel, 0.0..=3.0).text("fuel (0: firebreak)"));
            ui.add(egui::Slider::new(radius, 0.05..=5.0).text("brush radius"));
        }
        _ => {}
    }
    if panel.state.brush != brush {
        panel.state.brush = brush;
    }
}

/// Carries out the brush on a clicked flammable mesh (primary button; needs a picking
/// backend such as Bevy's `MeshPickingPlugin`).
pub(crate) fn on_brush_click(
    click: On<Pointer<Click>>,
    panel: Res<FirePanelState>,
    flammable: Query<Has<IgniteOnClick>, With<Flammable>>,
    mut commands: Commands,
) {
    let (Ok(lights_itself), Some(position)) = (flammable.get(click.entity), click.hit.position)
    else {
        return;
    };
    if !panel.open || click.button != PointerButton::Primary {
        return;
    }
    match panel.brush {
        Brush::Off => {}
        // (An `IgniteOnClick` entity lights itself: a second front at the same point
        // would only double the work.)
        Brush::Ignite if lights_itself => {}
        Brush::Ignite => commands.trigger(Ignite {
            entity: click.entity,
            at: IgnitionPoint::World(position),
        }),
        Brush::Extinguish(radius) => commands.trigger(Extinguish {
            center: position,
            radius,
        }),
        Brush::Fuel { fuel, radius } => commands.trigger(PaintFuel {
            center: position,
            radius,
            fuel,
        }),
    }
}
