//! The debug view (feature `debug`): every live front drawn as a gizmo line strip in world
//! space, in the [`FireGizmos`] config group.

use bevy::gizmos::config::GizmoConfigGroup;
use bevy::prelude::*;

use crate::FireSystems;
use crate::surfaces::FireBody;

/// Draws the fronts when [`FireGizmos::draw_fronts`] is on. Added by `MeshFirePlugin` with
/// the `debug` feature; it draws in apps with Bevy's `GizmoPlugin` (part of
/// `DefaultPlugins`) and does nothing in the others.
pub struct FireDebugPlugin;

impl Plugin for FireDebugPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<FireGizmos>();
    }

    fn finish(&self, app: &mut App) {
        // (A gizmo group needs Bevy's `GizmoPlugin`, which a game may add after this one:
        // every plugin is in by `finish`.)
        if app.is_plugin_added::<bevy::gizmos::GizmoPlugin>() {
            app.init_gizmo_group::<FireGizmos>()
                .add_systems(PostUpdate, draw_fronts.in_set(FireSystems::Writeback));
        }
    }
}

/// The fire's gizmo config group: what the debug view draws, and in which colour (line
/// width, depth bias and the like are the group's `GizmoConfig`).
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::FireGizmos;
///
/// fn show_fronts(mut store: ResMut<GizmoConfigStore>) {
///     let (config, fire) = store.config_mut::<FireGizmos>();
///     fire.draw_fronts = true;
///     config.line.width = 3.0;
/// }
/// # let _ = show_fronts;
/// ```
#[derive(Clone, Debug, Reflect, GizmoConfigGroup)]
#[reflect(Clone, Default)]
pub struct FireGizmos {
    /// Draw every live front as a line strip (off by default).
    pub draw_fronts: bool,
    /// The fronts' colour.
    pub front_color: Color,
}

impl Default for FireGizmos {
    fn default() -> Self {
        Self {
            draw_fronts: false,
            front_color: Color::srgb(1.0, 0.8, 0.1),
        }
    }
}

/// Draws live fronts as line strips (debug view).
fn draw_fronts(
    mut gizmos: Gizmos<FireGizmos>,
    mut bodies: Query<(&mut FireBody, &GlobalTransform)>,
) {
    if !gizmos.config_ext.draw_fronts {
        return;
    }
    let colour = gizmos.config_ext.front_color;
    // (A step away is waited for, not landed: the debug view never changes the fire.)
    for (mut body, at) in &mut bodies {
        for front in body.sim.get().fronts() {
            // Break the strip at dead samples; close loops.
            let mut strip: Vec<Vec3> = Vec::new();
            let n = front.positions.len();
            for k in 0..n {
                if front.alive[k] {
                    strip.push(at.transform_point(front.positions[k]));
                } else if !strip.is_empty() {
                    gizmos.linestrip(strip.drain(..), colour);
                }
            }
            if front.front.closed && n > 2 && front.alive[0] && front.alive[n - 1] {
                strip.push(at.transform_point(front.positions[0]));
            }
            if strip.len() > 1 {
                gizmos.linestrip(strip, colour);
            }
        }
    }
}
