//! Burn visuals (`FireSystems::SyncVisuals`, in `PostUpdate`).
//!
//! Burnt ground darkens through **vertex colours** of each flammable entity's own mesh copy
//! (made when it first burns; props that never burn keep sharing the game's mesh):
//! `StandardMaterial` (and most materials) multiply their base colour by
//! `Mesh::ATTRIBUTE_COLOR`, so charring works with the game's own materials, needs no
//! shader and no render-side code, and can be tested headless. The price: the mesh is
//! re-uploaded while it burns, and colour resolution is per vertex (a coarse mesh chars
//! coarsely). A material extension reading a burn buffer is the GPU renderer's job.
//!
//! The debug view ([`crate::FireSettings::debug_fronts`]) draws every live front as a gizmo
//! line strip in world space.

use bevy::gizmos::config::GizmoConfigStore;
use bevy::mesh::VertexAttributeValues;
use bevy::prelude::*;

use crate::body::FireBody;
use crate::components::Flammable;
use crate::settings::FireSettings;

/// Writes the burn into each burning entity's vertex colours (only when it changed). An
/// entity's own copy of its mesh is made the first time it has a burn to show: until then
/// it draws the game's mesh, shared with every prop that uses it.
pub(crate) fn sync_burn_colors(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut bodies: Query<(Entity, &mut FireBody, &Flammable)>,
) {
    for (entity, mut body, flammable) in &mut bodies {
        // (Read first: idle props are neither written nor marked changed.)
        let steps = body.sim.steps();
        if steps == body.shown_steps || !(body.burning || body.colors_dirty) {
            continue;
        }
        let body = &mut *body;
        let handle = match &body.burn_mesh {
            Some(handle) => handle.clone(),
            None => {
                let Some(source) = meshes.get(&body.source) else {
                    continue;
                };
                let mut copy = source.clone();
                copy.insert_attribute(Mesh::ATTRIBUTE_COLOR, body.base_colors.clone());
                let handle = meshes.add(copy);
                commands.entity(entity).insert(Mesh3d(handle.clone()));
                body.burn_mesh = Some(handle.clone());
                handle
            }
        };
        let Some(mut mesh) = meshes.get_mut(&handle) else {
            continue;
        };
        let Ok(VertexAttributeValues::Float32x4(colors)) =
            mesh.try_attribute_mut(Mesh::ATTRIBUTE_COLOR)
        else {
            continue;
        };
        let charred = flammable.charred_color.to_linear().to_f32_array();
        let ember = flammable.ember_color.to_linear().to_f32_array();
        let sim = &body.sim;
        let burn = sim.burn();
        let now = sim.time();
        let map = sim.surface().input_vertex_map();
        for ((out, base), &w) in colors.iter_mut().zip(&body.base_colors).zip(map) {
            let w = w as usize;
            let level = burn.level.get(w).copied().unwrap_or(0.0);
            let mut c = [0.0; 4];
            for k in 0..3 {
                c[k] = base[k] * (1.0 + (charred[k] - 1.0) * level);
            }
            c[3] = base[3];
            // Ground burning right now glows, fading as its fuel is spent.
            let (arrival, out_at) = (burn.arrival[w], burn.burn_out[w]);
            if arrival <= now && now < out_at {
                let glow = (1.0 - (now - arrival) / (out_at - arrival).max(1e-6)).clamp(0.0, 1.0);
                for k in 0..3 {
                    c[k] += (ember[k] - c[k]) * glow * 0.8;
                }
            }
            *out = c;
        }
        body.shown_steps = steps;
        body.colors_dirty = false;
    }
}

/// Draws live fronts as line strips (debug view).
pub(crate) fn draw_fronts(
    settings: Res<FireSettings>,
    mut gizmos: Gizmos,
    bodies: Query<(&FireBody, &GlobalTransform)>,
) {
    if !settings.debug_fronts {
        return;
    }
    let colour = Color::srgb(1.0, 0.8, 0.1);
    for (body, at) in &bodies {
        for front in body.sim.fronts() {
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

/// Run condition: gizmos are available (`GizmoPlugin` added).
pub(crate) fn gizmos_available(store: Option<Res<GizmoConfigStore>>) -> bool {
    store.is_some()
}
