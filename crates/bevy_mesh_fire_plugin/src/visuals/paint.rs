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

/// What a front step paints when it is done: the vertex colours that show the burn, or
/// (for an entity whose material shows the burn itself) the burn records that material
/// reads ([`burn_records`]).
#[derive(Clone)]
pub(crate) enum BurnPaint {
    Colors(BurnPalette),
    Records,
}

impl BurnPaint {
    /// Paints `sim`'s burn into `out`.
    pub(crate) fn paint(&self, sim: &FireSim, out: &mut Vec<[f32; 4]>) {
        match self {
            Self::Colors(palette) => paint_burn(sim, palette, out),
            Self::Records => burn_records(sim, out),
        }
    }
}

/// One record per input vertex of `sim`'s burn, into `out`: arrival time, burn-out time,
/// darkening, 0 (what the renderer's burn material reads). Times not reached (never, or
/// not yet) are `f32::MAX`: a GPU may not compare infinities.
pub(crate) fn burn_records(sim: &FireSim, out: &mut Vec<[f32; 4]>) {
    let burn = sim.burn();
    let finite = |t: f32| if t.is_finite() { t } else { f32::MAX };
    out.clear();
    out.extend(sim.surface().input_vertex_map().iter().map(|&w| {
        let w = w as usize;
        [
            finite(burn.arrival[w]),
            finite(burn.burn_out[w]),
            burn.level[w],
            0.0,
        ]
    }));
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
