//! [`FireFrontsPlugin`]: the front stages, igniters, front entities and the gameplay
//! observers that light and put out fronts.

use bevy::ecs::intern::Interned;
use bevy::ecs::schedule::ScheduleLabel;
use bevy::prelude::*;

use super::{entities, igniters, lighting, stages};
use crate::{FireStepSystems, background, wind};

/// Fronts in the fire schedule: [`FireStepSystems::Igniters`] to
/// [`FireStepSystems::Resample`], the turns of background front steps beside the flames'
/// simulation, then, at the end of the run, front entities and the launch of background
/// front steps. Added by `MeshFirePlugin`, which orders the sets.
pub(crate) struct FireFrontsPlugin {
    /// The fire schedule.
    pub schedule: Interned<dyn ScheduleLabel>,
}

impl Plugin for FireFrontsPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<stages::FrontsClock>()
            .init_resource::<stages::FrontsStepping>()
            .add_systems(
                self.schedule,
                (
                    igniters::apply_igniters
                        .in_set(FireStepSystems::Igniters)
                        .run_if(igniters::fire_clock_moved),
                    (wind::gather_wind, stages::sample_wind)
                        .chain()
                        .in_set(FireStepSystems::SampleWind),
                    stages::advance_fronts.in_set(FireStepSystems::AdvanceFronts),
                    stages::mark_burnt.in_set(FireStepSystems::MarkBurnt),
                    stages::prune_swallow_tails.in_set(FireStepSystems::PruneSwallowTails),
                    stages::resample.in_set(FireStepSystems::Resample),
                    // (Beside the flames' own system: see `background`.)
                    background::lend_turns.in_set(FireStepSystems::SimulateFlames),
                    // The end of the run (after remote ignition and the burning bookkeeping:
                    // `MeshFirePlugin` orders them).
                    (entities::sync_fronts, stages::launch_front_steps)
                        .chain()
                        .in_set(FireStepSystems::RemoteIgnition),
                ),
            )
            .add_observer(lighting::on_ignite)
            .add_observer(entities::on_body_replaced);
    }
}
