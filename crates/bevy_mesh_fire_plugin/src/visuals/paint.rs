//! Burn colours from a simulation: what [`crate::visuals`] writes into a burning entity's
//! vertex colours, and what a background front step ([`crate::background`]) paints on its
//! own thread. Pure functions of the fire and the palette, so either place paints the same.

use std::sync::Arc;

use bevy::prelude::*;
use mesh_fire::FireSim;

use crate::components::Flammable;

/// What burn colours are painted from: the charred and ember colours and the mesh's own
/// vertex colours (input order).
#[derive(Clone)]
pub(crate) struct BurnPalette {
    charred: [f32; 4],
    ember: [f32; 4],
    base: Arc<Vec<[f32; 4]>>,
}

impl BurnPalette {
    pub(crate) fn new(flammable: &Flammable, base: Arc<Vec<[f32; 4]>>) -> Self {
        Self {
            charred: flammable.charred_color.to_linear().to_f32_array(),
            ember: flammable.ember_color.to_linear().to_f32_array(),
            base,
        }
    }
}

/// The vertex colours (input order) that show `sim`'s burn, into `out`.
pub(crate) fn paint_burn(sim: &FireSim, palette: &BurnPalette, out: &mut Vec<[f32; 4]>) {
    let (charred, ember) = (palette.charred, palette.ember);
    let burn = sim.burn();
    let now = sim.time();
    let map = sim.surface().input_vertex_map();
    out.clear();
    out.extend(palette.base.iter().zip(map).map(|(base, &w)| {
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
        c
    }));
}
