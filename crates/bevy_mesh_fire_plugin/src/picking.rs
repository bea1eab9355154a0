//! Lighting a mesh where it is clicked (feature `picking`): [`IgniteOnClick`].

use bevy::prelude::*;

use crate::components::Flammable;
use crate::events::{Ignite, IgnitionPoint};

/// Lights [`IgniteOnClick`] entities where they are clicked. Added by `MeshFirePlugin` with
/// the `picking` feature; the game adds a picking backend (Bevy's `MeshPickingPlugin`).
pub struct FirePickingPlugin;

impl Plugin for FirePickingPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<IgniteOnClick>().add_observer(on_click);
    }
}

/// Lights the clicked point of this entity (needs a picking backend such as Bevy's
/// `MeshPickingPlugin`, which the game adds). Requires [`Flammable`].
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::IgniteOnClick;
///
/// fn spawn(mut commands: Commands, mesh: Handle<Mesh>) {
///     commands.spawn((Mesh3d(mesh), IgniteOnClick::default()));
/// }
/// # let _ = spawn;
/// ```
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq, Eq)]
#[reflect(Component, Default, Clone, Debug)]
#[require(Flammable)]
pub struct IgniteOnClick {
    /// Which button lights it.
    pub button: PointerButton,
}

impl Default for IgniteOnClick {
    fn default() -> Self {
        Self {
            button: PointerButton::Primary,
        }
    }
}

/// Lights clicked points of [`IgniteOnClick`] entities.
fn on_click(
    mut click: On<Pointer<Click>>,
    clickable: Query<&IgniteOnClick>,
    mut commands: Commands,
) {
    let entity = click.entity;
    let (Ok(on_click), Some(position)) = (clickable.get(entity), click.hit.position) else {
        return;
    };
    if click.button != on_click.button {
        return;
    }
    // Mesh picking reports world positions; lighting there projects onto the surface.
    commands.trigger(Ignite {
        entity,
        at: IgnitionPoint::World(position),
    });
    click.propagate(false);
}
