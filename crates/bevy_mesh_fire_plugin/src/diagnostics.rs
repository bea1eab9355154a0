//! [`FireDiagnosticsPlugin`]: milliseconds per fire stage, as Bevy diagnostics.
//!
//! A lap system sits between each two stages of the [`FireStepSystems`] chain and notes the
//! time since the previous one in [`StageTimes`]; one system after [`FireSystems::Step`]
//! hands the laps to Bevy's [`Diagnostics`]. (The laps write a plain resource, not
//! `Diagnostics`, whose deferred buffer would put a sync point between the stages and
//! stall the flame motion running beside them.)

use std::time::Instant;

use bevy::diagnostic::{Diagnostic, DiagnosticPath, Diagnostics, RegisterDiagnostic};
use bevy::prelude::*;

use crate::{FireSchedule, FireStepSystems, FireSystems};

/// Stages timed.
const STAGES: usize = 9;

/// The stages timed, in their order, with their diagnostics' paths. `EmitFlames` includes
/// waiting for [`FireStepSystems::MoveFlames`] when that runs longer than the front
/// stages beside it.
pub const FIRE_STAGE_DIAGNOSTICS: [(FireStepSystems, DiagnosticPath); STAGES] = [
    (
        FireStepSystems::Igniters,
        DiagnosticPath::const_new("fire/igniters"),
    ),
    (
        FireStepSystems::SampleWind,
        DiagnosticPath::const_new("fire/sample_wind"),
    ),
    (
        FireStepSystems::AdvanceFronts,
        DiagnosticPath::const_new("fire/advance_fronts"),
    ),
    (
        FireStepSystems::MarkBurnt,
        DiagnosticPath::const_new("fire/mark_burnt"),
    ),
    (
        FireStepSystems::PruneSwallowTails,
        DiagnosticPath::const_new("fire/prune_swallow_tails"),
    ),
    (
        FireStepSystems::Resample,
        DiagnosticPath::const_new("fire/resample"),
    ),
    (
        FireStepSystems::EmitFlames,
        DiagnosticPath::const_new("fire/emit_flames"),
    ),
    (
        FireStepSystems::SimulateFlames,
        DiagnosticPath::const_new("fire/simulate_flames"),
    ),
    (
        FireStepSystems::RemoteIgnition,
        DiagnosticPath::const_new("fire/remote_ignition"),
    ),
];

/// The whole fire step (the sum of the stages), in milliseconds per run of the fire
/// schedule.
pub const FIRE_STEP_DIAGNOSTIC: DiagnosticPath = DiagnosticPath::const_new("fire/step");

/// Times each stage of the fire schedule (milliseconds per run) into Bevy's diagnostics:
/// [`FIRE_STEP_DIAGNOSTIC`] and the paths in [`FIRE_STAGE_DIAGNOSTICS`]. Add it after
/// `MeshFirePlugin`; Bevy's `LogDiagnosticsPlugin` prints them, the authoring panel (feature
/// `egui`) shows them.
///
/// ```
/// use bevy::diagnostic::DiagnosticsStore;
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::diagnostics::{FIRE_STEP_DIAGNOSTIC, FireDiagnosticsPlugin};
/// use bevy_mesh_fire_plugin::MeshFirePlugin;
///
/// fn show(store: Res<DiagnosticsStore>) {
///     if let Some(ms) = store.get(&FIRE_STEP_DIAGNOSTIC).and_then(|d| d.smoothed()) {
///         info!("fire step {ms:.2} ms");
///     }
/// }
/// App::new()
///     .add_plugins((MeshFirePlugin::default(), FireDiagnosticsPlugin))
///     .add_systems(Update, show);
/// ```
pub struct FireDiagnosticsPlugin;

impl Plugin for FireDiagnosticsPlugin {
    /// (Not unique: the authoring panel adds it too, and a game may add it before or after
    /// the panel; the first one in does the work.)
    fn is_unique(&self) -> bool {
        false
    }

    fn build(&self, app: &mut App) {
        if app.world().contains_resource::<StageTimes>() {
            return;
        }
        app.init_resource::<StageTimes>()
            .register_diagnostic(Diagnostic::new(FIRE_STEP_DIAGNOSTIC).with_suffix(" ms"));
        for (_, path) in FIRE_STAGE_DIAGNOSTICS {
            app.register_diagnostic(Diagnostic::new(path).with_suffix(" ms"));
        }
    }

    fn finish(&self, app: &mut App) {
        if app.world().contains_resource::<LapsAdded>() {
            return;
        }
        app.insert_resource(LapsAdded);
        let Some(FireSchedule(schedule)) = app.world().get_resource::<FireSchedule>().copied()
        else {
            warn!("bevy_mesh_fire: FireDiagnosticsPlugin needs MeshFirePlugin; nothing is timed");
            return;
        };
        let stages = FIRE_STAGE_DIAGNOSTICS.map(|(set, _)| set);
        app.add_systems(
            schedule,
            start_laps
                .after(FireStepSystems::AdvanceClock)
                .before(stages[0]),
        );
        for (k, set) in stages.into_iter().enumerate() {
            let lap = move |mut times: ResMut<StageTimes>| times.lap(k);
            match stages.get(k + 1) {
                Some(&next) => app.add_systems(schedule, lap.after(set).before(next)),
                None => app.add_systems(schedule, lap.after(set)),
            };
        }
        app.add_systems(schedule, publish.after(FireSystems::Step));
    }
}

/// The lap systems are in the fire schedule (one plugin instance adds them).
#[derive(Resource)]
struct LapsAdded;

/// This run's laps (milliseconds per stage), as the lap systems note them.
#[derive(Resource, Default, Debug, Clone)]
pub struct StageTimes {
    last: Option<Instant>,
    /// Milliseconds of each stage of [`FIRE_STAGE_DIAGNOSTICS`] in the latest run.
    pub ms: [f64; STAGES],
}

impl StageTimes {
    /// Stage `k` ended now.
    fn lap(&mut self, k: usize) {
        let now = Instant::now();
        if let (Some(last), Some(ms)) = (self.last, self.ms.get_mut(k)) {
            *ms = (now - last).as_secs_f64() * 1e3;
        }
        self.last = Some(now);
    }
}

fn start_laps(mut times: ResMut<StageTimes>) {
    times.ms = [0.0; STAGES];
    times.last = Some(Instant::now());
}

fn publish(times: Res<StageTimes>, mut diagnostics: Diagnostics) {
    for ((_, path), ms) in FIRE_STAGE_DIAGNOSTICS.iter().zip(times.ms) {
        diagnostics.add_measurement(path, || ms);
    }
    diagnostics.add_measurement(&FIRE_STEP_DIAGNOSTIC, || times.ms.iter().sum());
}
