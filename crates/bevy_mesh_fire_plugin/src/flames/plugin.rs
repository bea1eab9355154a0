//! [`FireFlamesPlugin`]: the flame particle pool and its stages.

use bevy::ecs::intern::Interned;
use bevy::ecs::schedule::ScheduleLabel;
use bevy::prelude::*;

use super::{pool::FireFlames, remote_ignition, stages};
use crate::FireStepSystems;
use crate::settings::FireSettings;

/// Flames in the fire schedule: [`FireStepSystems::MoveFlames`], `EmitFlames`,
/// `SimulateFlames` and the particles' part of `RemoteIgnition`. Added by `MeshFirePlugin`,
/// which orders the sets.
pub(crate) struct FireFlamesPlugin {
    /// The fire schedule.
    pub schedule: Interned<dyn ScheduleLabel>,
}

impl Plugin for FireFlamesPlugin {
    fn build(&self, app: &mut App) {
        let flames = FireFlames::new(app.world().resource::<FireSettings>());
        app.insert_resource(flames).add_systems(
            self.schedule,
            (
                stages::move_flames.in_set(FireStepSystems::MoveFlames),
                stages::emit_flames.in_set(FireStepSystems::EmitFlames),
                stages::simulate_flames.in_set(FireStepSystems::SimulateFlames),
                remote_ignition::remote_ignition.in_set(FireStepSystems::RemoteIgnition),
            ),
        );
    }
}
