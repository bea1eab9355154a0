//! [`BurnColors`]: what an entity's burn looks like on its mesh, the visuals' own state.

use std::sync::Arc;

use bevy::prelude::*;

/// The burn colours of one flammable entity (beside its `FireBody`; only the visuals write
/// it): the mesh copy they are shown in, the colours they darken, and what is on screen.
#[derive(Component)]
pub(crate) struct BurnColors {
    /// The entity's own copy of its mesh, whose vertex colours show the burn (in `Mesh3d`):
    /// made when the entity first burns, so props that never burn share the game's mesh.
    pub burn_mesh: Option<Handle<Mesh>>,
    /// Vertex colours of the source mesh (white when it has none), input order; read when
    /// the burn mesh is made and when burn colours are painted (here or on a background
    /// step).
    pub base_colors: Arc<Vec<[f32; 4]>>,
    /// Fire steps already shown on the mesh's colours.
    pub shown_steps: u64,
    /// The `FireBody::revision` last shown: a newer one (lit, relit, gone out, restored)
    /// needs one more write even when no step moved the fire.
    pub shown_revision: u32,
}

/// The entity's material shows its burn (the renderer's `BurnMaterial`): its vertex
/// colours are left alone.
#[derive(Component)]
pub(crate) struct ShadedBurn;

impl BurnColors {
    /// Nothing shown yet, over these base colours.
    pub(crate) fn new(base_colors: Arc<Vec<[f32; 4]>>) -> Self {
        Self {
            burn_mesh: None,
            base_colors,
            shown_steps: 0,
            shown_revision: 0,
        }
    }
}
