//! The per-entity fire state behind [`crate::Flammable`] ([`FireBody`]), the closest-point
//! grid the flames read ([`FlameGrid`]), and the surface an entity shares with every other
//! on its mesh ([`SharedSurface`]).

use std::sync::Arc;

use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use mesh_fire::{ClosestPointGrid, Surface};

use crate::background::SimSlot;
use crate::events::IgnitionPoint;

/// The fire of one flammable entity and where it is in its life (private: games read
/// [`crate::FireState`]). Beside it, each concern keeps its own component: the burn's look
/// ([`crate::visuals::BurnColors`]), when the fronts step ([`crate::fronts::FrontCadence`])
/// and what the flames read ([`FlameGrid`]).
#[derive(Component)]
pub(crate) struct FireBody {
    /// Stable id, carried by the flame particles this entity emits.
    pub id: u32,
    /// The mesh asset the surface was built from (the game's).
    pub source: Handle<Mesh>,
    /// The surface and closest-point grid, shared with every entity on the same mesh (held
    /// here: [`SharedSurfaces`] keeps only weak references, so it dies with its last user).
    #[allow(dead_code)]
    pub shared: Arc<SharedSurface>,
    /// The simulation, here or away on a background front step ([`crate::background`]).
    pub sim: SimSlot,
    /// Whether the entity is fully burnt ([`crate::FullyBurnt`] sent or about to be).
    pub fully_burnt: bool,
    /// [`crate::FullyBurnt`] is due at the end of this tick.
    pub announce_fully_burnt: bool,
    /// Front count at the last full-burn scan (scan again only after new fronts).
    pub scanned_fronts: usize,
    /// Whether the entity counted as burning after the last tick.
    pub burning: bool,
    /// Bumped when the burn's look changes outside a front step (lit, relit, gone out,
    /// restored): the visuals ([`crate::visuals::BurnColors`]) repaint once more.
    pub revision: u32,
    /// Times the body woke from idle: its fronts' cadence ([`crate::fronts::FrontCadence`])
    /// gathers afresh after each.
    pub wakes: u32,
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
            self.wakes = self.wakes.wrapping_add(1);
        }
    }

    /// Marks the burn's look changed outside a step (see [`FireBody::revision`]).
    pub(crate) fn touch(&mut self) {
        self.revision = self.revision.wrapping_add(1);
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
