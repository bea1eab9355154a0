//! The per-entity fire state behind [`crate::Flammable`] ([`FireBody`]), the closest-point
//! grid the flames read ([`FlameGrid`]), and the surface an entity shares with every other
//! on its mesh ([`SharedSurface`]).

use std::sync::Arc;

use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use mesh_fire::{ClosestPointGrid, Surface};

use crate::background::SimSlot;
use crate::events::IgnitionPoint;

/// The fire of one flammable entity (private: games read [`FireState`]).
#[derive(Component)]
pub(crate) struct FireBody {
    /// Stable id, carried by the flame particles this entity emits.
    pub id: u32,
    /// The mesh asset the surface was built from (the game's).
    pub source: Handle<Mesh>,
    /// The entity's own copy of it, whose vertex colours show the burn (in `Mesh3d`): made
    /// when the entity first burns, so props that never burn share the game's mesh.
    pub burn_mesh: Option<Handle<Mesh>>,
    /// The surface and closest-point grid, shared with every entity on the same mesh (held
    /// here: [`SharedSurfaces`] keeps only weak references, so it dies with its last user).
    #[allow(dead_code)]
    pub shared: Arc<SharedSurface>,
    /// The simulation, here or away on a background front step ([`crate::background`]).
    pub sim: SimSlot,
    /// Vertex colours of the source mesh (white when it has none), input order; read when
    /// the burn mesh is made and when burn colours are painted.
    pub base_colors: Arc<Vec<[f32; 4]>>,
    /// Whether the entity is fully burnt ([`crate::FullyBurnt`] sent or about to be).
    pub fully_burnt: bool,
    /// [`crate::FullyBurnt`] is due at the end of this tick.
    pub announce_fully_burnt: bool,
    /// Front count at the last full-burn scan (scan again only after new fronts).
    pub scanned_fronts: usize,
    /// Whether the entity counted as burning after the last tick.
    pub burning: bool,
    /// Fixed steps already shown on the mesh's colours.
    pub shown_steps: u64,
    /// Colours need one more write (the fire just went out, or was relit).
    pub colors_dirty: bool,
    /// Runs of the fire schedule since the fronts last stepped (see
    /// [`FireSettings::max_front_step`]), and the fire seconds they add up to (runs may
    /// differ in length).
    pub front_ticks: u32,
    pub front_secs: f64,
    /// Whether the fronts step this tick in the front stages (decided in `SampleWind`).
    pub steps_now: bool,
    /// Whether the fronts step this tick in the background: launched at the end of the run.
    pub launch: bool,
    /// Runs the step launched gathered (the runs it may take to land).
    pub launch_runs: u32,
    /// Whether the fire's state moved this tick (stepped in the stages, or a background
    /// step landed).
    pub advanced: bool,
    /// The fire clock ([`Time<Fire>`](crate::Fire), seconds) when the body went idle (not
    /// [`Burning`]: the fire systems leave it alone); `None` while it burns. Its simulation's
    /// clock is caught up from here when something wakes it or reads it.
    pub idle_since: Option<f64>,
}

impl FireBody {
    /// Catches an idle body's simulation clock up with the fire clock `now` (nothing else
    /// changes on an idle fire), so that wet ground dries and burnt ground burns out on
    /// time; a burning body's is its own.
    pub(crate) fn catch_up(&mut self, now: f64) {
        if let Some(since) = self.idle_since
            && self.sim.get().fast_forward(now - since)
        {
            self.idle_since = Some(now);
        }
    }

    /// Wakes the body (something may light it): caught up, and counted as burning from the
    /// next run on until [`FireBody::sleep`].
    pub(crate) fn wake(&mut self, now: f64) {
        // (A burning body gathers on: its fronts' next step must not lose time.)
        if self.idle_since.is_some() {
            self.catch_up(now);
            self.idle_since = None;
            (self.front_ticks, self.front_secs) = (0, 0.0);
        }
    }

    /// Puts a body that is not burning back to sleep at fire clock `now`.
    pub(crate) fn sleep(&mut self, now: f64) {
        if !self.burning && self.idle_since.is_none() {
            self.idle_since = Some(now);
        }
    }
}

/// A body's closest-point grid and id: what flame particles read of it. Kept apart from
/// [`FireBody`] so that moving the particles ([`crate::FireStepSystems::MoveFlames`]) can run
/// while the front stages change the fire.
#[derive(Component)]
pub(crate) struct FlameGrid {
    /// The body's [`FireBody::id`].
    pub id: u32,
    pub grid: Arc<ClosestPointGrid>,
}

/// A surface and closest-point grid: what every entity using one mesh asset shares.
pub(crate) struct SharedSurface {
    pub surface: Arc<Surface>,
    pub grid: Arc<ClosestPointGrid>,
}

/// Ignitions that arrived before the surface was ready; applied once it is.
#[derive(Component, Default)]
pub(crate) struct PendingIgnitions(pub Vec<IgnitionPoint>);

/// Body ids ↔ entities, and the next id.
#[derive(Resource, Default)]
pub(crate) struct BodyIndex {
    pub entities: HashMap<u32, Entity>,
    next: u32,
}

impl BodyIndex {
    pub(crate) fn allocate(&mut self, entity: Entity) -> u32 {
        let id = self.next;
        self.next = self.next.wrapping_add(1);
        self.entities.insert(id, entity);
        id
    }
}
