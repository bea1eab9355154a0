//! The flame stages: [`crate::FireStepSystems::MoveFlames`], `EmitFlames` and
//! `SimulateFlames`, each a thin call into [`mesh_fire::Flames`]. Particles are world space;
//! each body's closest-point grid is placed by its transform.

use bevy::prelude::*;
use mesh_fire::{EmberSource, Emission, FlameSettings, Flames, PlacedGrid};

use crate::Fire;
use crate::components::Burning;
use crate::flames::{FireFlames, FlameEmitter, flame_settings};
use crate::frames::to_world;
use crate::fronts::{FrontCadence, FrontsClock, FrontsStepping};
use crate::pools::side_by_side_threads;
use crate::settings::FireSettings;
use crate::surfaces::{FireBody, FlameGrid};
use crate::wind::WorldWind;

/// Every body's grid where it is, in id order.
fn placed_grids<'a>(
    grids: impl Iterator<Item = (&'a FlameGrid, &'a GlobalTransform)>,
) -> Vec<PlacedGrid<'a>> {
    let mut placed: Vec<PlacedGrid<'a>> = grids
        .map(|(grid, at)| PlacedGrid {
            grid: &grid.grid,
            transform: to_world(at),
            id: grid.id,
        })
        .collect();
    placed.sort_by_key(|p| p.id);
    placed
}

/// [`placed_grids`] while particles fly (none to collide otherwise: a world of idle props
/// costs nothing per run).
fn grids_if_particles<'a>(
    flames: &FireFlames,
    grids: impl Iterator<Item = (&'a FlameGrid, &'a GlobalTransform)>,
) -> Vec<PlacedGrid<'a>> {
    if flames.particles().position.is_empty() {
        Vec::new()
    } else {
        placed_grids(grids)
    }
}

/// `MoveFlames`: live flame settings, then the particles alive at the start of the tick
/// move (their dead stay in the pool until `SimulateFlames`). Reads only the bodies' grids
/// and placement, so it runs beside the front stages.
pub(crate) fn move_flames(
    settings: Res<FireSettings>,
    fire_time: Res<Time<Fire>>,
    wind: Res<WorldWind>,
    stepping: Res<FrontsStepping>,
    mut flames: ResMut<FireFlames>,
    grids: Query<(&FlameGrid, &GlobalTransform)>,
) {
    let mut wanted = flame_settings(&settings);
    if let Some((_, threads)) = side_by_side_threads(&settings) {
        wanted.threads = threads;
    }
    apply_flame_settings(&mut flames.flames, wanted);
    let placed = grids_if_particles(&flames, grids.iter());
    let flames = &mut *flames;
    let started = bevy::platform::time::Instant::now();
    flames.flames.move_first_particles(
        &placed,
        &wind.field,
        wind.time,
        fire_time.delta_secs(),
        // Nothing to move beside when no fronts step: `SimulateFlames` moves them all, on
        // every flame thread.
        if stepping.0 {
            flames.balance.next.unwrap_or(usize::MAX)
        } else {
            0
        },
    );
    flames.balance.moved(
        flames.flames.moved_particles(),
        started.elapsed().as_secs_f64(),
    );
}

/// Puts `wanted` in force unless it already is (the seed stays the flames' own).
fn apply_flame_settings(flames: &mut Flames, wanted: FlameSettings) {
    let current = *flames.settings();
    if current
        != (FlameSettings {
            seed: current.seed,
            ..wanted
        })
    {
        flames.set_settings(wanted);
    }
}

/// `EmitFlames`: from each burning body's [`mesh_fire::EmberSites`], captured now (or when
/// its front step left for the background).
#[allow(clippy::type_complexity)] // Bevy queries
pub(crate) fn emit_flames(
    fire_time: Res<Time<Fire>>,
    clock: Res<FrontsClock>,
    stepping: Res<FrontsStepping>,
    mut flames: ResMut<FireFlames>,
    mut bodies: Query<
        (
            &mut FireBody,
            &FrontCadence,
            &FlameGrid,
            &GlobalTransform,
            Option<&FlameEmitter>,
        ),
        With<Burning>,
    >,
) {
    // (Only a tick whose fronts stepped says how long they take.)
    if let (true, Some(a), Some(b)) = (stepping.0, clock.started, clock.ended) {
        flames.balance.fronts_took((b - a).as_secs_f64());
    }
    for (mut body, cadence, ..) in &mut bodies {
        let landed_now = cadence.advanced && !cadence.steps_now;
        body.sim.capture_sites(landed_now);
    }
    let flames = &mut *flames;
    let defaults = *flames.flames.settings();
    let mut emitting: Vec<(EmberSource<'_>, Option<&FlameEmitter>)> = bodies
        .iter()
        .map(|(body, _, grid, at, emitter)| {
            let source = EmberSource {
                sites: &body.sim.sites,
                transform: to_world(at),
                id: grid.id,
                emission: Emission::of(&defaults),
            };
            (source, emitter)
        })
        .collect();
    // (Id order: deterministic whatever the query order; styles are handed out in it.)
    emitting.sort_by_key(|(s, _)| s.id);
    flames.styles.begin();
    let mut sources = Vec::with_capacity(emitting.len());
    for (mut source, emitter) in emitting {
        if let Some(emitter) = emitter {
            let (emission, style) = emitter.resolve(&defaults);
            let style = flames.styles.id_for(&mut flames.flames, style);
            source.emission = Emission { style, ..emission };
        }
        sources.push(source);
    }
    flames
        .flames
        .emit_from_sites(&sources, fire_time.delta_secs());
}

/// `SimulateFlames`: moves the particles emitted (or spawned) since `MoveFlames`, drops the
/// dead and counts the living per emitting entity.
pub(crate) fn simulate_flames(
    settings: Res<FireSettings>,
    fire_time: Res<Time<Fire>>,
    wind: Res<WorldWind>,
    mut flames: ResMut<FireFlames>,
    grids: Query<(&FlameGrid, &GlobalTransform)>,
) {
    // After the fronts: every flame thread (the rest of the settings took effect in
    // `MoveFlames`, for the whole motion step).
    let threads = settings.flames.threads.max(1);
    if flames.flames.settings().threads != threads {
        let all = FlameSettings {
            threads,
            ..*flames.flames.settings()
        };
        flames.flames.set_settings(all);
    }
    let placed = grids_if_particles(&flames, grids.iter());
    let flames = &mut *flames;
    flames
        .flames
        .finish_motion(&placed, &wind.field, wind.time, fire_time.delta_secs());
    flames.count_origins();
}
