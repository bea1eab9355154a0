//! Fuel edits while the game runs: [`crate::PaintFuel`] (firebreaks, oil spills, the
//! authoring panel's fuel brush).

use bevy::prelude::*;
use mesh_fire::FireSim;

use crate::Fire;
use crate::events::PaintFuel;
use crate::frames::{Placed, ball_in_reach, placement};

/// [`PaintFuel`] observer: every surface the brush reaches gets the fuel in its frame (after
/// the front step in flight lands, when one is away, in order with the other edits waiting
/// for it).
pub(crate) fn on_paint_fuel(
    paint: On<PaintFuel>,
    fire_time: Res<Time<Fire>>,
    mut bodies: Query<Placed>,
) {
    let PaintFuel {
        center,
        radius,
        fuel,
    } = *paint;
    // (Checked once here: a brush deferred to a landing must not fail there.)
    if let Err(e) = FireSim::check_fuel_brush(center, radius, fuel) {
        warn!("bevy_mesh_fire: PaintFuel ignored: {e}");
        return;
    }
    for (mut body, transform, global, parent) in &mut bodies {
        let to_world = placement(transform, global, parent);
        let Some((local, local_radius)) = ball_in_reach(&body, to_world, center, radius) else {
            continue;
        };
        body.touch();
        if body.sim.landing() {
            body.sim.defer_paint_fuel(local, local_radius, fuel);
            continue;
        }
        body.catch_up(fire_time.elapsed_secs_f64());
        // (The brush was checked above: it cannot fail.)
        let _ = body.sim.get().paint_fuel(local, local_radius, fuel);
    }
}
