//! The Bevy plugin of `bevy_mesh_fire`: fire that spreads over the surface of triangle
//! meshes (*Meshes on Fire*, Lee et al. 2001), as ECS components, fixed-step systems and
//! gameplay events. The simulation itself is the engine-agnostic `mesh_fire` crate.
//!
//! Add [`MeshFirePlugin`], mark mesh entities [`Flammable`], light them with [`Ignite`]:
//!
//! ```
//! use bevy::prelude::*;
//! use bevy_mesh_fire_plugin::prelude::*;
//!
//! let mut app = App::new();
//! app.add_plugins((
//!     MinimalPlugins,
//!     AssetPlugin::default(),
//!     bevy::mesh::MeshPlugin,
//!     TransformPlugin,
//!     MeshFirePlugin::default(),
//! ))
//! // Headless: every update runs exactly one fixed tick.
//! .insert_resource(bevy::time::TimeUpdateStrategy::FixedTimesteps(1))
//! .add_observer(|burnt: On<FullyBurnt>| info!("{} is ash", burnt.entity));
//! let mesh = app.world_mut().resource_mut::<Assets<Mesh>>().add(Sphere::new(1.0).mesh().ico(2).unwrap());
//! let ball = app.world_mut().spawn((Mesh3d(mesh), Flammable::default())).id();
//! app.update();
//! app.world_mut().trigger(Ignite { entity: ball, at: IgnitionPoint::World(Vec3::Y) });
//! app.update();
//! app.update();
//! assert!(app.world().get::<Burning>(ball).is_some());
//! ```
//!
//! # Schedule and clock
//! In `PreUpdate`, [`FireSystems::Prepare`] builds surfaces for new flammable
//! entities and rebuilds changed ones. In the fire schedule (`FixedUpdate` unless the game
//! picks another with [`MeshFirePlugin::new`]), once per run, at the rate the game set:
//! [`FireStepSystems::AdvanceClock`] advances the fire's own clock [`Time<Fire>`] (which the
//! game can pause or speed up, see [`FireTime`]; the plugin never changes `Time<Fixed>`),
//! then one system per stage, chained in this order: [`FireStepSystems::SampleWind`], [`FireStepSystems::AdvanceFronts`],
//! [`FireStepSystems::MarkBurnt`], [`FireStepSystems::PruneSwallowTails`],
//! [`FireStepSystems::Resample`], [`FireStepSystems::EmitFlames`], [`FireStepSystems::SimulateFlames`],
//! [`FireStepSystems::RemoteIgnition`]. The burn is committed before the fronts are resampled
//! (resampling reads what has burnt), and swallow tails are found before resampling
//! removes them. In `PostUpdate`, [`FireSystems::Writeback`] writes the burn into vertex
//! colours and draws the debug fronts. Front stages run over all entities in parallel on
//! the compute task pool.
//!
//! Flames move every run; an entity's fronts step once every few runs, as many as its
//! sample spacing allows within [`FireSettings::max_front_step`] (on the other runs the
//! front stages skip it), and each step advances exactly the fire time it gathered; a run
//! longer than the spacing allows substeps the fronts. While [`Time<Fire>`] is paused the
//! fire stages do not run at all.
//!
//! # Frames
//! Fronts live in each mesh's local frame, so moving, rotating (and scaling) a burning
//! entity carries its fire. Wind, gravity and flame particles are world space; particles
//! from one entity can light another ([`FireJumped`]).
//!
//! # Determinism
//! Same build, same inputs (spawn order, events, fixed ticks) and seed give the same fire
//! when it runs in a fixed schedule (the default): the steps are fixed, the core is
//! deterministic, flame targets are processed in a stable order, and no step iterates a
//! hash map. In `Update` the fire follows the frame times.
//!
//! # Save games
//! [`FireSave`] captures all fire state of a `World` (fronts, burn state, flame particles
//! and their RNG, the fire clock the wind runs on), encodes it as compact binary or JSON,
//! and restores it onto the same or newly spawned entities; the restored fire continues
//! bit-identically. Restoring onto an entity with another mesh is an error.

// Library code returns errors instead of panicking on values user input can reach.
#![deny(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

mod access;
mod background;
mod clock;
mod components;
#[cfg(feature = "debug")]
mod debug;
pub mod diagnostics;
mod events;
mod flames;
mod frames;
mod fronts;
mod fuel;
mod lifecycle;
#[cfg(feature = "egui")]
pub mod panel;
#[cfg(feature = "picking")]
mod picking;
mod pools;
#[cfg(feature = "render")]
pub mod render;
#[cfg(feature = "serialize")]
mod save;
mod settings;
mod surfaces;
mod visuals;
mod wind;

use bevy::prelude::*;

/// The engine-agnostic core (surfaces, geodesics, fronts, wind, flames).
pub use mesh_fire;

/// The bevy_egui the authoring panel is built with (feature `egui`): its `EguiPlugin` is the
/// one to add, whatever else the game depends on.
#[cfg(feature = "egui")]
pub use bevy_egui;

pub use access::{FireSimulations, to_bevy_mesh};
pub use clock::{Fire, FireTime};
pub use components::{Burning, ColorChannel, FireState, Flammable, Fuel, FuelFn, SurfaceStatus};
#[cfg(feature = "debug")]
pub use debug::{FireDebugPlugin, FireGizmos};
pub use events::{
    Extinguish, FireJumped, FireOut, FireStarted, FullyBurnt, Ignite, IgnitionPoint, PaintFuel,
    ResetFire,
};
pub use flames::{FireFlames, FlameEmitter};
pub use fronts::{FireFront, Igniter};
#[cfg(feature = "picking")]
pub use picking::{FirePickingPlugin, IgniteOnClick};
#[cfg(feature = "serialize")]
pub use save::{FIRE_SAVE_FORMAT, FireSave, FireSaveError};
pub use settings::FireSettings;
pub use wind::{Wind, WindGust, WindSource, WindTurbulence, WindVortex};

/// Everything a game needs: `use bevy_mesh_fire_plugin::prelude::*;`.
pub mod prelude {
    #[cfg(feature = "debug")]
    pub use crate::FireGizmos;
    #[cfg(feature = "picking")]
    pub use crate::IgniteOnClick;
    #[cfg(feature = "egui")]
    pub use crate::panel::MeshFireEguiPlugin;
    #[cfg(feature = "render")]
    pub use crate::render::{BurnMaterial, FlameRenderSettings, burn_material};
    pub use crate::{
        Burning, Extinguish, Fire, FireFlames, FireFront, FireJumped, FireOut, FireSettings,
        FireSimulations, FireStarted, FireState, FireStepSystems, FireSystems, FireTime,
        FlameEmitter, Flammable, Fuel, FullyBurnt, Ignite, Igniter, IgnitionPoint, MeshFirePlugin,
        PaintFuel, ResetFire, SurfaceStatus, Wind, WindGust, WindSource, WindTurbulence,
        WindVortex,
    };
    #[cfg(feature = "serialize")]
    pub use crate::{FireSave, FireSaveError};
}

/// The fire's three phases, as system sets games order against (as avian's
/// `PhysicsSystems`): [`Prepare`](Self::Prepare) builds surfaces, [`Step`](Self::Step)
/// runs the simulation, [`Writeback`](Self::Writeback) shows it. The stages inside `Step`
/// are [`FireStepSystems`].
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::prelude::*;
///
/// fn after_the_fire(states: Query<&FireState>) {
///     for s in &states {
///         let _ = s.burnt_fraction(); // this run's burn, every stage done
///     }
/// }
/// App::new().add_systems(FixedUpdate, after_the_fire.after(FireSystems::Step));
/// // (In the schedule the plugin was given: `FixedUpdate` by default.)
/// ```
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash, Reflect)]
pub enum FireSystems {
    /// `PreUpdate`: build surfaces of new flammable entities, rebuild changed ones.
    Prepare,
    /// The fire schedule (`FixedUpdate` unless [`MeshFirePlugin::new`] names another): the
    /// fire clock, igniters, fronts, flames and remote ignition, once per run
    /// ([`FireStepSystems`], in order).
    Step,
    /// `PostUpdate`: burn colours on the meshes, debug gizmos, the flames packed for the
    /// renderer.
    Writeback,
}

/// The stages of [`FireSystems::Step`], chained in this order (`MoveFlames` beside the
/// front stages), for systems that must sit between two of them.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::prelude::*;
///
/// fn react_to_burn(states: Query<&FireState>) {
///     for s in &states {
///         let _ = s.burnt_fraction(); // this tick's burn
///     }
/// }
/// App::new().add_systems(FixedUpdate, react_to_burn.after(FireStepSystems::MarkBurnt));
/// ```
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash, Reflect)]
pub enum FireStepSystems {
    /// First in the fire schedule: [`Time<Fire>`] advances by the schedule's delta times its
    /// speed. The stages after it run only when it moved (not while paused) and something
    /// burns or flames fly.
    AdvanceClock,
    /// Active [`Igniter`]s light the surfaces they touch (while the fire clock moves, even
    /// when nothing burns yet).
    Igniters,
    /// Gather the world wind and sample it at every front sample.
    SampleWind,
    /// Move every front sample along its straightest geodesic.
    AdvanceFronts,
    /// Commit this tick's burn: arrival times, burnt faces, [`FireState`] ([`FullyBurnt`]
    /// follows at the end of the tick).
    MarkBurnt,
    /// Find and remove swallow tails.
    PruneSwallowTails,
    /// Resample fronts (merge, split, reconnect) and untangle crossings.
    Resample,
    /// Move, cool and fade the flame particles alive at the start of the tick: as many as it
    /// can while the front stages run (from measured timings; `SimulateFlames` moves the
    /// rest). After `SampleWind` and before `EmitFlames`, but not ordered against the front
    /// stages in between: it reads only the surfaces' closest-point grids and placement, so
    /// Bevy runs it beside them when its compute pool has two threads or more (Bevy's default
    /// on 4 cores and up; on 2 cores give the compute pool both, see the README). The result
    /// is the same as moving every particle after emission, however the work is split. A
    /// system that reads [`FireFlames`] between `SampleWind` and `EmitFlames` should order
    /// itself against this set.
    MoveFlames,
    /// Emit flame particles from burning ground.
    EmitFlames,
    /// Move the particles `MoveFlames` left and those emitted (or spawned) since; drop the
    /// dead.
    SimulateFlames,
    /// Hot particles light the ground they touch; [`Burning`] and [`FireOut`] bookkeeping;
    /// front entities; large fires' front steps leave for the background (see
    /// [`FireSettings::background_step_samples`]).
    RemoteIgnition,
}

/// The schedule the fire runs in (what [`MeshFirePlugin::new`] was given), for plugins that
/// add systems beside the fire's own.
#[derive(Resource, Clone, Copy, Debug)]
pub struct FireSchedule(pub bevy::ecs::intern::Interned<dyn bevy::ecs::schedule::ScheduleLabel>);

/// Fire spreading over flammable meshes.
///
/// Needs `Assets<Mesh>` (`AssetPlugin` + `bevy::mesh::MeshPlugin`, both in
/// `DefaultPlugins`) and transforms (`TransformPlugin`). The [`FireSettings`] given here are
/// inserted unless the app already has one. The fire runs in `FixedUpdate` at the game's
/// fixed rate unless [`MeshFirePlugin::new`] names another schedule; it keeps its own clock,
/// [`Time<Fire>`], and leaves the game's clocks alone.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::{FireSettings, MeshFirePlugin};
///
/// // A game whose physics runs at 50 Hz: the fire runs beside it, after it.
/// let mut app = App::new();
/// app.insert_resource(Time::<Fixed>::from_hz(50.0));
/// app.add_plugins(
///     MeshFirePlugin::new(FixedPostUpdate).with_settings({
///         let mut settings = FireSettings::default();
///         settings.fronts.speed = 0.2;
///         settings
///     }),
/// );
/// ```
///
/// Bevy runs systems on its compute pool only; on 2 cores it gives that pool one thread, so
/// [`FireStepSystems::MoveFlames`] cannot run beside the front stages. A game that targets 2
/// cores can give the pool both (here with `MinimalPlugins`; `DefaultPlugins.set(pools)`
/// likewise):
///
/// ```
/// use bevy::app::{TaskPoolOptions, TaskPoolPlugin, TaskPoolThreadAssignmentPolicy};
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::MeshFirePlugin;
///
/// let pools = TaskPoolPlugin {
///     task_pool_options: TaskPoolOptions {
///         compute: TaskPoolThreadAssignmentPolicy {
///             min_threads: 2,
///             ..TaskPoolOptions::default().compute
///         },
///         ..default()
///     },
/// };
/// App::new().add_plugins((
///     MinimalPlugins.set(pools),
///     AssetPlugin::default(),
///     bevy::mesh::MeshPlugin,
///     TransformPlugin,
///     MeshFirePlugin::default(),
/// ));
/// ```
#[derive(Clone, Debug)]
pub struct MeshFirePlugin {
    /// The initial settings.
    pub settings: FireSettings,
    /// The schedule the fire runs in, once per run (`FixedUpdate` by default).
    pub schedule: bevy::ecs::intern::Interned<dyn bevy::ecs::schedule::ScheduleLabel>,
}

impl Default for MeshFirePlugin {
    fn default() -> Self {
        Self::new(FixedUpdate)
    }
}

impl MeshFirePlugin {
    /// The plugin running the fire in `schedule` (`FixedUpdate`, `FixedPostUpdate`,
    /// `Update` or a schedule of the game's own), with default settings.
    pub fn new(schedule: impl bevy::ecs::schedule::ScheduleLabel) -> Self {
        Self {
            settings: FireSettings::default(),
            schedule: schedule.intern(),
        }
    }

    /// The same plugin with these initial settings.
    pub fn with_settings(mut self, settings: FireSettings) -> Self {
        self.settings = settings;
        self
    }
}

impl Plugin for MeshFirePlugin {
    fn build(&self, app: &mut App) {
        if !app.world().contains_resource::<FireSettings>() {
            app.insert_resource(self.settings.clone());
        }
        let schedule = self.schedule;
        app.insert_resource(FireSchedule(schedule))
            .init_resource::<Time<Fire>>()
            .init_resource::<Wind>()
            .init_resource::<wind::WorldWind>()
            .register_type::<FireSettings>()
            .register_type::<settings::ReflectedFireSimSettings>()
            .register_type::<settings::ReflectedFlameSettings>()
            .register_type::<Time<Fire>>()
            .register_type::<Wind>()
            .register_type::<FireFlames>()
            .register_type::<Flammable>()
            .register_type::<FlameEmitter>()
            .register_type::<FireState>()
            .register_type::<Burning>()
            .register_type::<WindVortex>()
            .register_type::<WindSource>()
            .register_type::<WindGust>()
            .register_type::<Ignite>()
            .register_type::<Extinguish>()
            .register_type::<ResetFire>()
            .register_type::<PaintFuel>()
            .register_type::<FireStarted>()
            .register_type::<FireFront>()
            .register_type::<Igniter>()
            .register_type::<FireJumped>()
            .register_type::<FullyBurnt>()
            .register_type::<FireOut>()
            .add_message::<FireStarted>()
            .add_message::<FireJumped>()
            .add_message::<FullyBurnt>()
            .add_message::<FireOut>()
            .configure_sets(
                schedule,
                (
                    FireStepSystems::AdvanceClock,
                    FireStepSystems::Igniters,
                    FireStepSystems::SampleWind,
                    FireStepSystems::AdvanceFronts,
                    FireStepSystems::MarkBurnt,
                    FireStepSystems::PruneSwallowTails,
                    FireStepSystems::Resample,
                    FireStepSystems::EmitFlames,
                    FireStepSystems::SimulateFlames,
                    FireStepSystems::RemoteIgnition,
                )
                    .chain()
                    .in_set(FireSystems::Step),
            )
            .configure_sets(
                schedule,
                FireStepSystems::MoveFlames.in_set(FireSystems::Step),
            )
            .configure_sets(
                schedule,
                (
                    FireStepSystems::SampleWind,
                    FireStepSystems::AdvanceFronts,
                    FireStepSystems::MarkBurnt,
                    FireStepSystems::PruneSwallowTails,
                    FireStepSystems::Resample,
                    FireStepSystems::MoveFlames,
                    FireStepSystems::EmitFlames,
                    FireStepSystems::SimulateFlames,
                    FireStepSystems::RemoteIgnition,
                )
                    .distributive_run_if(clock::fire_runs),
            )
            .configure_sets(
                schedule,
                FireStepSystems::MoveFlames
                    .after(FireStepSystems::SampleWind)
                    .before(FireStepSystems::EmitFlames),
            )
            .add_systems(
                schedule,
                (
                    clock::advance_fire_clock.in_set(FireStepSystems::AdvanceClock),
                    // Within `RemoteIgnition`: particles light fronts, then the burning
                    // bookkeeping, then front entities and background launches.
                    lifecycle::update_burning
                        .after(flames::remote_ignition::remote_ignition)
                        .before(fronts::entities::sync_fronts)
                        .in_set(FireStepSystems::RemoteIgnition),
                ),
            )
            .add_observer(lifecycle::on_extinguish)
            .add_observer(fuel::on_paint_fuel)
            .add_plugins((
                surfaces::FireSurfacesPlugin,
                fronts::FireFrontsPlugin { schedule },
                flames::FireFlamesPlugin { schedule },
                visuals::FireVisualsPlugin,
            ));
        #[cfg(feature = "picking")]
        app.add_plugins(picking::FirePickingPlugin);
        #[cfg(feature = "debug")]
        app.add_plugins(debug::FireDebugPlugin);
        #[cfg(feature = "render")]
        app.add_plugins(render::FlameRenderPlugin {
            fixed_schedule: {
                use bevy::ecs::schedule::ScheduleLabel;
                [
                    FixedPreUpdate.intern(),
                    FixedUpdate.intern(),
                    FixedPostUpdate.intern(),
                ]
                .contains(&schedule)
            },
        });
    }
}
