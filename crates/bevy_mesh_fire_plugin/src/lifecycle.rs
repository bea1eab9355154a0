//! The end of each fire run: [`crate::FullyBurnt`], [`crate::Burning`] on and off and
//! [`crate::FireOut`], from both the fronts and the flames; and [`crate::Extinguish`], which puts out both.

use bevy::prelude::*;

use crate::Fire;
use crate::components::{Burning, FireState};
use crate::events::Extinguish;
use crate::events::announce;
use crate::events::{FireOut, FullyBurnt};
use crate::flames::FireFlames;
use crate::frames::{Placed, ball_in_reach, placement};
use crate::settings::FireSettings;
use crate::surfaces::FireBody;

/// End of the tick: [`FullyBurnt`], [`FireState::live_particles`], [`Burning`] on and off,
/// [`FireOut`].
pub(crate) fn update_burning(
    mut commands: Commands,
    flames: Res<FireFlames>,
    fire_time: Res<Time<Fire>>,
    mut bodies: Query<(Entity, &mut FireBody, &mut FireState), With<Burning>>,
) {
    for (entity, mut body, mut state) in &mut bodies {
        if std::mem::take(&mut body.announce_fully_burnt) {
            announce(&mut commands, FullyBurnt { entity });
        }
        let particles = flames.live_on(body.id);
        state.live_particles = particles;
        // (A step away is work in flight: burning.)
        if body.sim.landing() {
            continue;
        }
        let Some(sim) = body.sim.here() else {
            continue;
        };
        // (Fronts flames lit this run, after `MarkBurnt` counted them.)
        state.front_count = sim.front_count() as u32;
        let now = sim.time();
        // (Work in flight counts as burning: an idle fire must have nothing left to do.)
        let burning = sim.live_samples() > 0
            || particles > 0
            || !sim.is_finished()
            || sim
                .burning_vertices()
                .iter()
                .any(|&v| sim.burn().is_burning(v, now));
        if burning != body.burning {
            body.burning = burning;
            body.touch();
            if burning {
                commands.entity(entity).insert(Burning);
            } else {
                commands.entity(entity).remove::<Burning>();
                announce(&mut commands, FireOut { entity });
                body.sleep(fire_time.elapsed_secs_f64());
            }
        }
    }
}

/// [`Extinguish`] observer.
pub(crate) fn on_extinguish(
    extinguish: On<Extinguish>,
    settings: Res<FireSettings>,
    fire_time: Res<Time<Fire>>,
    mut flames: ResMut<FireFlames>,
    mut bodies: Query<Placed>,
) {
    let (center, radius) = (extinguish.center, extinguish.radius);
    if !(center.is_finite() && radius.is_finite() && radius >= 0.0) {
        warn!("bevy_mesh_fire: Extinguish at {center} radius {radius} ignored (not finite)");
        return;
    }
    for (mut body, transform, global, parent) in &mut bodies {
        let to_world = placement(transform, global, parent);
        let Some((local, local_radius)) = ball_in_reach(&body, to_world, center, radius) else {
            continue;
        };
        body.touch();
        if body.sim.landing() {
            // (Applied when the step away lands, in order with what else waits for it.)
            body.sim
                .defer_extinguish(local, local_radius, settings.wet_time);
            continue;
        }
        body.catch_up(fire_time.elapsed_secs_f64());
        body.sim
            .get()
            .extinguish(local, local_radius, settings.wet_time);
    }
    flames.flames.extinguish(center, radius);
}
