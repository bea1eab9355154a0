//! [`MeshFireEguiPlugin`]: the panel's window, its state, and the systems that keep it.

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPlugin, EguiPrimaryContextPass, egui};

use super::{bodies, settings_editor, stats, time_controls};
use crate::clock::{Fire, FireTime};
use crate::components::Flammable;
use crate::flames::FireFlames;
use crate::settings::FireSettings;
use crate::surfaces::FireBody;
use crate::wind::{Wind, WindGust, WindTurbulence};
use crate::{FireSchedule, FireSystems};

/// The authoring panel: a "Fire" window with the fire's settings, wind, time controls, a
/// table of what burns, brushes, statistics and quick saves (see [the module](super)).
///
/// Add it after `MeshFirePlugin`, beside bevy_egui's `EguiPlugin` (which the game adds, once):
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_egui::EguiPlugin;
/// use bevy_mesh_fire_plugin::prelude::*;
///
/// App::new()
///     .add_plugins((DefaultPlugins, EguiPlugin::default()))
///     .add_plugins((MeshFirePlugin::default(), MeshFireEguiPlugin::default()))
///     .run();
/// ```
#[derive(Clone, Debug)]
pub struct MeshFireEguiPlugin {
    /// Whether the window starts open (toggle it with [`FirePanelState::open`]).
    pub open: bool,
}

impl Default for MeshFireEguiPlugin {
    fn default() -> Self {
        Self { open: true }
    }
}

impl Plugin for MeshFireEguiPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(FirePanelState {
            open: self.open,
            ..default()
        })
        .add_systems(
            PostUpdate,
            stats::record_history.after(FireSystems::Writeback),
        );
        #[cfg(feature = "picking")]
        app.add_observer(super::brush::on_brush_click);
        // (For the stage timings; the game may add it as well, before or after.)
        app.add_plugins(crate::diagnostics::FireDiagnosticsPlugin);
    }

    fn finish(&self, app: &mut App) {
        let Some(FireSchedule(schedule)) = app.world().get_resource::<FireSchedule>().copied()
        else {
            warn!(
                "bevy_mesh_fire: MeshFireEguiPlugin needs MeshFirePlugin (add it first); \
                 the fire panel is off"
            );
            return;
        };
        app.add_systems(
            schedule,
            time_controls::end_single_step.after(FireSystems::Step),
        );
        // (Checked in `finish`: the game may add bevy_egui's plugin after this one.)
        if app.is_plugin_added::<EguiPlugin>() {
            app.add_systems(EguiPrimaryContextPass, show_panel);
        } else {
            warn!(
                "bevy_mesh_fire: the fire panel needs bevy_egui's plugin: add \
                 `bevy_egui::EguiPlugin::default()` to the app; the panel is not shown"
            );
        }
    }
}

/// What the panel remembers between frames (its controls' state, not the fire's).
#[derive(Resource, Default)]
pub struct FirePanelState {
    /// Whether the window is shown.
    pub open: bool,
    /// What a click on a flammable mesh does (with the `picking` feature).
    pub brush: Brush,
    /// The fire clock runs for one run of the fire schedule, then pauses again.
    pub(crate) single_step: bool,
    /// Turbulence being edited (written to the wind when a slider is let go).
    pub(crate) turbulence_draft: Option<WindTurbulence>,
    /// Mean burnt fraction of the built surfaces over fire time.
    pub(crate) history: stats::History,
    /// The quick save, when one was taken.
    #[cfg(feature = "serialize")]
    pub(crate) quick_save: Option<crate::FireSave>,
    /// What the last quick save or load said.
    #[cfg(feature = "serialize")]
    pub(crate) quick_save_message: String,
}

impl FirePanelState {
    /// The plot's points, recorded while the panel is open: `(fire seconds, mean burnt
    /// fraction of the built surfaces)`, in time order, a quarter second of fire time apart
    /// at first (every other point goes when there are 512, so a long burn keeps its whole
    /// course).
    pub fn burnt_history(&self) -> &[(f64, f32)] {
        &self.history.points
    }
}

/// What a click on a flammable mesh does while the panel is open.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Brush {
    /// Nothing (the game's own clicks, such as `IgniteOnClick`, still work).
    #[default]
    Off,
    /// Lights a fire where the mesh is clicked.
    Ignite,
    /// Puts out fire within this radius (world units) of the clicked point.
    Extinguish(f32),
    /// Sets the fuel within `radius` (world units) of the clicked point to `fuel`
    /// ([`crate::PaintFuel`]: 0 is a firebreak, 1 the default).
    Fuel {
        /// The fuel painted.
        fuel: f32,
        /// World units.
        radius: f32,
    },
}

/// Everything the panel reads and edits, as one system parameter: draw its contents into
/// any egui `Ui` with [`FirePanel::ui`] (a game's own debug window, say).
///
/// ```
/// use bevy::prelude::*;
/// use bevy_egui::{EguiContexts, egui};
/// use bevy_mesh_fire_plugin::panel::FirePanel;
///
/// fn my_debug_window(mut contexts: EguiContexts, mut fire: FirePanel) -> Result {
///     egui::Window::new("My debug window").show(contexts.ctx_mut()?, |ui| {
///         ui.label("The game's own tools…");
///         fire.ui(ui);
///     });
///     Ok(())
/// }
/// # let _ = my_debug_window;
/// ```
#[derive(SystemParam)]
pub struct FirePanel<'w, 's> {
    pub(crate) state: ResMut<'w, FirePanelState>,
    pub(crate) settings: ResMut<'w, FireSettings>,
    pub(crate) wind: ResMut<'w, Wind>,
    pub(crate) time: ResMut<'w, Time<Fire>>,
    pub(crate) flames: Res<'w, FireFlames>,
    pub(crate) bodies: Query<'w, 's, bodies::Row, With<Flammable>>,
    pub(crate) built: Query<'w, 's, (&'static FireBody, &'static GlobalTransform)>,
    pub(crate) gusts: Query<'w, 's, (Entity, &'static mut WindGust)>,
    #[cfg_attr(not(feature = "debug"), allow(dead_code))]
    pub(crate) view: ViewSettings<'w>,
    pub(crate) diagnostics: Option<Res<'w, bevy::diagnostic::DiagnosticsStore>>,
    pub(crate) commands: Commands<'w, 's>,
}

impl FirePanel<'_, '_> {
    /// Draws the panel's sections into `ui`.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        time_controls::ui(ui, self);
        egui::CollapsingHeader::new("Fire settings")
            .default_open(false)
            .show(ui, |ui| settings_editor::fire_settings_ui(ui, self));
        egui::CollapsingHeader::new("Wind")
            .default_open(false)
            .show(ui, |ui| settings_editor::wind_ui(ui, self));
        egui::CollapsingHeader::new("What burns")
            .default_open(true)
            .show(ui, |ui| bodies::ui(ui, self));
        #[cfg(feature = "picking")]
        super::brush::ui(ui, self);
        egui::CollapsingHeader::new("Statistics")
            .default_open(true)
            .show(ui, |ui| stats::ui(ui, self));
        #[cfg(feature = "debug")]
        view_ui(ui, self);
        #[cfg(feature = "serialize")]
        super::quick_save::ui(ui, self);
    }

    /// Whether the fire clock is paused.
    pub(crate) fn paused(&self) -> bool {
        self.time.is_paused()
    }

    /// The burning entities, for the header.
    pub(crate) fn burning_count(&self) -> usize {
        self.bodies.iter().filter(|row| row.burning).count()
    }
}

/// The debug view's settings, where the `debug` feature draws the fronts.
#[cfg(feature = "debug")]
#[derive(SystemParam)]
pub(crate) struct ViewSettings<'w> {
    gizmos: Option<ResMut<'w, GizmoConfigStore>>,
}

/// (No debug view without the `debug` feature.)
#[cfg(not(feature = "debug"))]
#[derive(SystemParam)]
pub(crate) struct ViewSettings<'w> {
    _none: std::marker::PhantomData<&'w ()>,
}

/// The front gizmos' toggle (when Bevy's gizmos are in the app).
#[cfg(feature = "debug")]
fn view_ui(ui: &mut egui::Ui, panel: &mut FirePanel) {
    let Some(store) = panel.view.gizmos.as_mut() else {
        return;
    };
    let Some((_, fire)) = store
        .bypass_change_detection()
        .get_config_mut::<crate::FireGizmos>()
    else {
        return;
    };
    let mut shown = [fire.draw_fronts, fire.draw_wind, fire.draw_distance_slices];
    ui.horizontal(|ui| {
        ui.label("show:");
        ui.checkbox(&mut shown[0], "fronts");
        ui.checkbox(&mut shown[1], "wind");
        ui.checkbox(&mut shown[2], "distance slices")
            .on_hover_text("A slice through each surface's closest-point grid");
    });
    if shown != [fire.draw_fronts, fire.draw_wind, fire.draw_distance_slices] {
        [fire.draw_fronts, fire.draw_wind, fire.draw_distance_slices] = shown;
        store.set_changed();
    }
}

/// Draws the window.
fn show_panel(mut contexts: EguiContexts, mut panel: FirePanel) -> Result {
    if !panel.state.open {
        return Ok(());
    }
    let ctx = contexts.ctx_mut()?;
    let mut open = true;
    let title = format!(
        "Fire — {} burning{}",
        panel.burning_count(),
        if panel.paused() { ", paused" } else { "" }
    );
    // (Top right at first, where it hides less of a scene centred in view.)
    let corner = ctx.content_rect().right_top() + egui::vec2(-8.0, 8.0);
    egui::Window::new(title)
        .id(egui::Id::new("bevy_mesh_fire panel"))
        .open(&mut open)
        .pivot(egui::Align2::RIGHT_TOP)
        .default_pos(corner)
        .default_width(340.0)
        .vscroll(true)
        .show(ctx, |ui| panel.ui(ui));
    if !open {
        panel.state.open = false;
    }
    Ok(())
}
