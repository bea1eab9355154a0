//! Burn visuals (`FireSystems::Writeback`, in `PostUpdate`).
//!
//! Burnt ground darkens through **vertex colours** of each flammable entity's own mesh copy
//! (made when it first burns; props that never burn keep sharing the game's mesh):
//! `StandardMaterial` (and most materials) multiply their base colour by
//! `Mesh::ATTRIBUTE_COLOR`, so charring works with the game's own materials, needs no
//! shader and no render-side code, and can be tested headless. The price: the mesh is
//! re-uploaded while it burns, and colour resolution is per vertex (a coarse mesh chars
//! coarsely). The renderer's `BurnMaterial` (feature `render`) shows the burn without
//! either: entities drawn with it are skipped here ([`super::ShadedBurn`]). Fires
//! stepping in the background ([`crate::background`]) have their colours painted by the step
//! away; only the buffer swap happens here.

use std::sync::Arc;

use bevy::mesh::VertexAttributeValues;
use bevy::prelude::*;

use super::colors::BurnColors;
use super::paint::{BurnPalette, paint_burn};
use crate::components::Flammable;
use crate::surfaces::FireBody;

/// Burn colours on the meshes (`PostUpdate`, [`crate::FireSystems::Writeback`]). Added by
/// `MeshFirePlugin`.
pub(crate) struct FireVisualsPlugin;

impl Plugin for FireVisualsPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(
            PostUpdate,
            sync_burn_colors.in_set(crate::FireSystems::Writeback),
        );
    }
}

/// Writes the burn into each burning entity's vertex colours (only when it changed): the
/// colours a background step painted when it lands ([`crate::background`]), otherwise
/// painted here from the simulation. An entity's own copy of its mesh is made the first
/// time it has a burn to show: until then it draws the game's mesh, shared with every prop
/// that uses it.
#[allow(clippy::type_complexity)] // Bevy queries
pub(crate) fn sync_burn_colors(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    // (Bodies that burn, or changed since: idle props are not looked at.)
    mut bodies: Query<
        (Entity, &mut FireBody, &mut BurnColors, &Flammable),
        (
            Or<(With<crate::components::Burning>, Changed<FireBody>)>,
            Without<super::ShadedBurn>,
        ),
    >,
) {
    for (entity, mut body, mut shown, flammable) in &mut bodies {
        // (Read first: bodies with nothing to show are neither written nor marked changed.)
        let landed = body.sim.landed_colors.is_some();
        let steps = match body.sim.here() {
            Some(sim) if !body.sim.landing() => sim.steps(),
            _ if landed => 0,
            _ => continue,
        };
        let dirty = body.revision != shown.shown_revision;
        if !landed && (steps == shown.shown_steps || !(body.burning || dirty)) {
            continue;
        }
        let (body, shown) = (&mut *body, &mut *shown);
        let handle = match &shown.burn_mesh {
            Some(handle) => handle.clone(),
            None => {
                let Some(source) = meshes.get(&body.source) else {
                    continue;
                };
                let mut copy = source.clone();
                copy.insert_attribute(Mesh::ATTRIBUTE_COLOR, (*shown.base_colors).clone());
                let handle = meshes.add(copy);
                commands.entity(entity).insert(Mesh3d(handle.clone()));
                shown.burn_mesh = Some(handle.clone());
                handle
            }
        };
        let Some(mut mesh) = meshes.get_mut(&handle) else {
            continue;
        };
        if let Some((painted, colors)) = body.sim.landed_colors.take() {
            // (The old buffer is the next step's to paint into.)
            if let Some(VertexAttributeValues::Float32x4(old)) =
                mesh.remove_attribute(Mesh::ATTRIBUTE_COLOR)
            {
                body.sim.spare_colors = old;
            }
            mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, colors);
            shown.shown_steps = painted;
            continue;
        }
        let Ok(VertexAttributeValues::Float32x4(colors)) =
            mesh.try_attribute_mut(Mesh::ATTRIBUTE_COLOR)
        else {
            continue;
        };
        let Some(sim) = body.sim.here() else {
            continue;
        };
        let mut painted = std::mem::take(colors);
        paint_burn(
            sim,
            &BurnPalette::new(flammable, Arc::clone(&shown.base_colors)),
            &mut painted,
        );
        *colors = painted;
        shown.shown_steps = steps;
        shown.shown_revision = body.revision;
    }
}
