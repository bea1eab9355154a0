//! The front stages ([`crate::FireStepSystems::SampleWind`] to `Resample`), each a thin call
//! into one stage of [`mesh_fire::FireSim`] on every burning body, in parallel on the
//! compute pool; and the launch of front steps that run in the background.
//!
//! Fronts live in each mesh's local frame (so moving entities carry their fire); wind and
//! gravity are world space and mapped per entity.

use std::sync::Arc;

use bevy::prelude::*;
use mesh_fire::LocalWind;

use super::cadence::FrontCadence;
use crate::Fire;
use crate::background::{self};
use crate::components::{Burning, FireState, Flammable};
use crate::frames::to_world;
use crate::pools::side_by_side_threads;
use crate::settings::FireSettings;
use crate::surfaces::FireBody;
use crate::visuals::{BurnColors, BurnPaint, BurnPalette};
use crate::wind::WorldWind;

/// Whether any entity's fronts step this tick (set in `SampleWind`; apart from
/// [`FrontsClock`], which `Resample` writes, so that `MoveFlames` can read it beside the
/// front stages).
#[derive(Resource, Default)]
pub(crate) struct FrontsStepping(pub bool);

/// When the front stages of this tick started and ended (for [`MotionBalance`]).
#[derive(Resource, Default)]
pub(crate) struct FrontsClock {
    pub(crate) started: Option<bevy::platform::time::Instant>,
    pub(crate) ended: Option<bevy::platform::time::Instant>,
}

/// `SampleWind`: live settings, local gravity, and the world wind at every sample. A run
/// longer than a body's spacing allows steps its fronts in substeps: all but the last here,
/// the last through the front stages.
pub(crate) fn sample_wind(
    settings: Res<FireSettings>,
    fire_time: Res<Time<Fire>>,
    wind: Res<WorldWind>,
    mut clock: ResMut<FrontsClock>,
    mut stepping: ResMut<FrontsStepping>,
    mut bodies: Query<
        (
            &mut FireBody,
            &mut FrontCadence,
            &Flammable,
            &GlobalTransform,
        ),
        With<Burning>,
    >,
) {
    let tick = fire_time.delta_secs_f64();
    let front_threads =
        side_by_side_threads(&settings).map_or(settings.front_threads, |(fronts, _)| fronts);
    bodies
        .par_iter_mut()
        .for_each(|(mut body, mut cadence, flammable, at)| {
            let (body, cadence) = (&mut *body, &mut *cadence);
            cadence.follow_wakes(body.wakes);
            (cadence.steps_now, cadence.advanced) = (false, false);
            if body.sim.landing() {
                // A step away keeps the cadence it left with, and lands when the next is due.
                let gathered = cadence.front_secs + tick;
                if settings
                    .front_substeps(gathered, tick, body.sim.spacing_dt())
                    .is_none()
                {
                    cadence.front_ticks = cadence.front_ticks.saturating_add(1);
                    cadence.front_secs = gathered;
                    return;
                }
                cadence.advanced = body.sim.land().1;
            }
            let sim = body.sim.get();
            let (_, rotation, _) = at.to_scale_rotation_translation();
            sim.set_gravity(rotation.inverse() * settings.gravity);
            let (speed, k_wind, k_slope) = flammable.spread(&settings);
            if sim.settings().speed != speed
                || sim.settings().k_wind != k_wind
                || sim.settings().k_slope != k_slope
            {
                // Rejected values keep the old ones; the flammable's docs say which are valid.
                let _ = sim.set_spread(speed, k_wind, k_slope);
            }
            // Fronts step once enough runs have gathered, by exactly the time gathered.
            cadence.front_ticks = cadence.front_ticks.saturating_add(1);
            cadence.front_secs += tick;
            let substeps = settings.front_substeps(cadence.front_secs, tick, sim.spacing_dt());
            let Some(substeps) = substeps else {
                return;
            };
            let dt = (cadence.front_secs / f64::from(substeps)) as f32;
            cadence.launch_runs = cadence.front_ticks;
            (cadence.front_ticks, cadence.front_secs) = (0, 0.0);
            if sim.dt() != dt {
                let _ = sim.set_dt(dt);
            }
            if background::steps_in_background(&settings, sim, substeps) {
                // (Its wind is sampled at launch, after this run's ignitions.)
                cadence.launch = true;
                return;
            }
            (cadence.steps_now, cadence.advanced) = (true, true);
            sim.set_threads(front_threads);
            let local = LocalWind::new(&wind.field, to_world(at), wind.time);
            for _ in 1..substeps {
                if sim.live_samples() > 0 {
                    sim.sample_wind_from(&local, wind.time);
                }
                sim.advance_fronts();
                sim.mark_burnt();
                sim.prune_swallow_tails();
                sim.resample();
            }
            if sim.live_samples() > 0 {
                sim.sample_wind_from(&local, wind.time);
            }
        });
    stepping.0 = bodies.iter().any(|(_, cadence, ..)| cadence.steps_now);
    clock.started = Some(bevy::platform::time::Instant::now());
    clock.ended = None;
}

/// Bodies the front stages step: burning ones (idle ones cost nothing per run).
type Stepped<'w, 's> = Query<'w, 's, (&'static mut FireBody, &'static FrontCadence), With<Burning>>;

/// `AdvanceFronts`.
pub(crate) fn advance_fronts(mut bodies: Stepped) {
    bodies.par_iter_mut().for_each(|(mut body, cadence)| {
        if cadence.steps_now {
            body.sim.get().advance_fronts();
        }
    });
}

/// `MarkBurnt`: commits the burn, then updates [`FireState`]; a fully burnt entity's
/// [`FullyBurnt`] is sent at the end of the tick ([`update_burning`]). (No commands here: a
/// sync point after this stage would stall the flame motion running beside the fronts.)
#[allow(clippy::type_complexity)] // Bevy queries
pub(crate) fn mark_burnt(
    mut bodies: Query<(&mut FireBody, &FrontCadence, &mut FireState), With<Burning>>,
) {
    bodies.par_iter_mut().for_each(|(mut body, cadence, _)| {
        if cadence.steps_now {
            body.sim.get().mark_burnt();
        }
    });
    for (mut body, _, mut state) in &mut bodies {
        // (A step away: the state it left from stands.)
        if body.sim.landing() {
            continue;
        }
        let body = &mut *body;
        let Some(sim) = body.sim.here() else {
            continue;
        };
        state.burnt_fraction = state.burnt_fraction.max(sim.burnt_fraction());
        state.live_samples = sim.live_samples() as u32;
        // (`front_count` is taken at the end of the run, after remote ignition:
        // `update_burning`.)
        state.time = sim.time();
        // Scan for unburnt flammable ground only when the fronts can reach no more of it,
        // and once per new front after that.
        if !body.fully_burnt
            && sim.front_count() > body.scanned_fronts
            && sim.unburnt_reachable() == 0
            && sim.live_samples() == 0
        {
            let burn = sim.burn();
            let left = (0..burn.fuel.len() as u32)
                .any(|v| burn.fuel[v as usize] > 0.0 && !burn.is_burnt(v));
            body.scanned_fronts = sim.front_count();
            if !left {
                body.fully_burnt = true;
                body.announce_fully_burnt = true;
            }
        }
    }
}

/// `PruneSwallowTails`.
pub(crate) fn prune_swallow_tails(mut bodies: Stepped) {
    bodies.par_iter_mut().for_each(|(mut body, cadence)| {
        if cadence.steps_now {
            body.sim.get().prune_swallow_tails();
        }
    });
}

/// `Resample`.
pub(crate) fn resample(mut bodies: Stepped, mut clock: ResMut<FrontsClock>) {
    bodies.par_iter_mut().for_each(|(mut body, cadence)| {
        if cadence.steps_now {
            body.sim.get().resample();
        }
    });
    clock.ended = Some(bevy::platform::time::Instant::now());
}

/// End of the fire schedule's run: launches the front steps [`sample_wind`]
/// set aside for the background, with the wind of this run.
#[allow(clippy::type_complexity)] // Bevy queries
pub(crate) fn launch_front_steps(
    wind: Res<WorldWind>,
    mut bodies: Query<
        (
            &mut FireBody,
            &mut FrontCadence,
            &BurnColors,
            &Flammable,
            &GlobalTransform,
            Has<crate::visuals::ShadedBurn>,
        ),
        With<Burning>,
    >,
) {
    for (mut body, mut cadence, colors, flammable, at, shaded) in &mut bodies {
        if !std::mem::take(&mut cadence.launch) {
            continue;
        }
        let body = &mut *body;
        let sim = body.sim.get();
        if sim.live_samples() > 0 {
            let local = LocalWind::new(&wind.field, at.affine(), wind.time);
            sim.sample_wind_from(&local, wind.time);
        }
        // (A material that shows the burn itself reads records instead of colours.)
        let paint = if shaded {
            BurnPaint::Records
        } else {
            BurnPaint::Colors(BurnPalette::new(flammable, Arc::clone(&colors.base_colors)))
        };
        body.sim.launch(paint, cadence.launch_runs);
    }
}
