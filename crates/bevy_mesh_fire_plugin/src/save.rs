//! Save games: all fire state in a `World` ([`FireSave`]) — every flammable entity's fronts
//! and burn state, the flame particles, the flame RNG and the fire clock the wind runs on —
//! captured, encoded (compact binary or JSON) and restored so that the fire continues
//! bit-identically to one that never stopped.

use bevy::prelude::*;
use mesh_fire::snapshot::{FireSnapshot, FlamesSnapshot, RestoreError};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::Fire;
use crate::components::{Burning, FireState, SurfaceStatus};
use crate::flames::FireFlames;
use crate::fronts::FrontCadence;
use crate::surfaces::FireBody;
use crate::visuals::BurnColors;
use crate::wind::WorldWind;

/// Layout version of [`FireSave`]; saves of another version are refused. (5: the wind's
/// turbulence is computed with scalar FFTs, so an older save would continue in another
/// wind. 6: flame particles carry their emitter's style. 7: the fronts' settings carry
/// their spacing in edge lengths.)
pub const FIRE_SAVE_FORMAT: u32 = 7;

/// All fire state of a `World`, for save games.
///
/// [`FireSave::capture`] takes it from every flammable entity whose surface is built;
/// [`FireSave::restore`] puts it back onto the same entities (a quick-load in the same
/// world), [`FireSave::restore_mapped`] onto the entities a loaded level spawned in their
/// place. Entities are matched to saved fires by the caller; each entity's mesh must be the
/// one the fire was saved on (else [`FireSaveError::Restore`] with
/// [`RestoreError::DifferentSurface`]), and its surface must be built
/// ([`SurfaceStatus::Ready`]; a large mesh builds over a few frames after spawning).
/// Restoring is all or nothing: every part is checked before anything changes. Flammable
/// entities the save does not mention keep their fire.
///
/// The wind *settings* ([`crate::Wind`], emitters) are the game's, like its other
/// components; the save holds the fire clock they are sampled on. Take and restore saves
/// between frames (from an exclusive system or with `&mut World`), not between the fire
/// systems of one run of the fire schedule.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::{FireSave, MeshFirePlugin};
///
/// let mut app = App::new();
/// app.add_plugins((MinimalPlugins, AssetPlugin::default(), bevy::mesh::MeshPlugin,
///                  TransformPlugin, MeshFirePlugin::default()));
/// app.update();
/// // Save…
/// let bytes = FireSave::capture(app.world_mut()).to_bytes()?;
/// // …and load.
/// FireSave::from_bytes(&bytes)?.restore(app.world_mut())?;
/// # Ok::<(), bevy_mesh_fire_plugin::FireSaveError>(())
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FireSave {
    format: u32,
    /// The fire clock ([`Time<Fire>`](crate::Fire)'s elapsed time) the wind is sampled on.
    clock: std::time::Duration,
    flames: FlamesSnapshot,
    bodies: Vec<SavedBody>,
}

/// One entity's fire and the plugin's bookkeeping for it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct SavedBody {
    /// `Entity::to_bits`.
    entity: u64,
    /// The body id its flame particles carry.
    id: u32,
    fully_burnt: bool,
    scanned_fronts: u64,
    burning: bool,
    burnt_fraction: f32,
    /// Runs since its fronts last stepped, and their fire seconds.
    front_ticks: u32,
    front_secs: f64,
    /// The fire clock when it went idle (its fire's clock lags by the time since).
    idle_since: Option<f64>,
    /// Its [`FireState::time`] (an idle entity's lags its caught-up fire).
    shown_time: f32,
    fire: FireSnapshot,
}

/// Why a [`FireSave`] could not be encoded, decoded or restored. A failed restore changed
/// nothing.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FireSaveError {
    /// The save has another layout version.
    #[error("fire save format {0} is not supported (this build reads {FIRE_SAVE_FORMAT})")]
    Format(u32),
    /// A saved entity has no built fire here.
    #[error(
        "entity {0} is not a flammable entity with a built surface (spawn it with its mesh and \
         wait for SurfaceStatus::Ready)"
    )]
    NotReady(Entity),
    /// A saved fire does not fit its entity (another mesh) or is damaged.
    #[error("fire of entity {entity}: {error}")]
    Restore {
        /// The entity it was to be restored onto.
        entity: Entity,
        /// Why.
        error: RestoreError,
    },
    /// The saved flame particles are damaged.
    #[error("flame particles: {0}")]
    Flames(RestoreError),
    /// The bytes or text are not a fire save.
    #[error("not a fire save: {0}")]
    Decode(String),
    /// Encoding failed.
    #[error("cannot encode the fire save: {0}")]
    Encode(String),
}

impl FireSave {
    /// Captures the fire state of every flammable entity with a built surface, the flame
    /// particles and the fire clock.
    pub fn capture(world: &mut World) -> Self {
        let clock = world
            .get_resource::<Time<Fire>>()
            .map_or(std::time::Duration::ZERO, Time::elapsed);
        let mut query = world.query::<(Entity, &mut FireBody, &FrontCadence, &FireState)>();
        let mut bodies: Vec<SavedBody> = query
            .iter_mut(world)
            .map(|(entity, mut body, cadence, state)| {
                // A front step away lands first: a save holds no work in flight.
                body.sim.land();
                let gathered = cadence.gathered(body.wakes);
                (entity, body, gathered, state)
            })
            .map(
                |(entity, mut body, (front_ticks, front_secs), state)| SavedBody {
                    entity: entity.to_bits(),
                    id: body.id,
                    fully_burnt: body.fully_burnt,
                    scanned_fronts: body.scanned_fronts as u64,
                    burning: body.burning,
                    burnt_fraction: state.burnt_fraction,
                    front_ticks,
                    front_secs,
                    idle_since: body.idle_since,
                    shown_time: state.time(),
                    fire: body.sim.get().snapshot(),
                },
            )
            .collect();
        // Query order is not a save format.
        bodies.sort_by_key(|b| b.id);
        let flames = world
            .get_resource::<FireFlames>()
            .map(|f| f.flames.snapshot())
            .unwrap_or_else(|| mesh_fire::Flames::new(Default::default()).snapshot());
        Self {
            format: FIRE_SAVE_FORMAT,
            clock,
            flames,
            bodies,
        }
    }

    /// The entities whose fires this save holds (as they were when it was captured).
    pub fn entities(&self) -> impl Iterator<Item = Entity> + '_ {
        self.bodies
            .iter()
            .filter_map(|b| Entity::try_from_bits(b.entity))
    }

    /// Restores onto the entities the fires were captured from (a quick-load in the same
    /// world). See [`FireSave::restore_mapped`].
    pub fn restore(&self, world: &mut World) -> Result<(), FireSaveError> {
        self.restore_mapped(world, Some)
    }

    /// Restores each saved fire onto `map(saved entity)`; fires mapped to `None` are left
    /// out (and their flame particles no longer count as any entity's). Every part is
    /// checked before anything changes.
    pub fn restore_mapped(
        &self,
        world: &mut World,
        map: impl Fn(Entity) -> Option<Entity>,
    ) -> Result<(), FireSaveError> {
        if self.format != FIRE_SAVE_FORMAT {
            return Err(FireSaveError::Format(self.format));
        }
        // Check everything first.
        let mut targets: Vec<(Entity, &SavedBody)> = Vec::with_capacity(self.bodies.len());
        for saved in &self.bodies {
            let Some(entity) = Entity::try_from_bits(saved.entity).and_then(&map) else {
                continue;
            };
            let mut body = world
                .get_mut::<FireBody>(entity)
                .ok_or(FireSaveError::NotReady(entity))?;
            body.sim
                .get()
                .check_restore(&saved.fire)
                .map_err(|error| FireSaveError::Restore { entity, error })?;
            targets.push((entity, saved));
        }
        let mut flames = self.flames.clone();
        if let Some(current) = world.get_resource::<FireFlames>() {
            current
                .flames
                .check_restore(&flames)
                .map_err(FireSaveError::Flames)?;
        }
        // Saved body ids → the ids of the entities restored onto.
        let mut ids: Vec<(u32, u32)> = Vec::with_capacity(targets.len());
        for &(entity, saved) in &targets {
            let Some(mut body) = world.get_mut::<FireBody>(entity) else {
                continue;
            };
            // Checked above: cannot fail.
            // (A step away lands first, so nothing of it outlives the restore.)
            body.sim.land();
            body.sim.lit.clear();
            if body.sim.get().restore(&saved.fire).is_err() {
                continue;
            }
            ids.push((saved.id, body.id));
            body.fully_burnt = saved.fully_burnt;
            body.scanned_fronts = saved.scanned_fronts as usize;
            body.burning = saved.burning;
            body.idle_since = saved.idle_since;
            // Repaint the burn colours from the restored state (an entity with nothing
            // burnt or scorched keeps showing the game's mesh).
            let has_copy = world
                .get::<BurnColors>(entity)
                .is_some_and(|c| c.burn_mesh.is_some());
            let Some(mut body) = world.get_mut::<FireBody>(entity) else {
                continue;
            };
            let dirty =
                has_copy || saved.burning || body.sim.get().burn().level.iter().any(|&l| l > 0.0);
            if dirty {
                body.touch();
            }
            body.sim.landed_colors = None;
            let sim = body.sim.get();
            let state = FireState {
                status: SurfaceStatus::Ready,
                burnt_fraction: saved.burnt_fraction,
                live_samples: sim.live_samples() as u32,
                live_particles: 0,
                front_count: sim.front_count() as u32,
                time: saved.shown_time,
            };
            let (burning, wakes) = (saved.burning, body.wakes);
            let mut e = world.entity_mut(entity);
            e.insert(state);
            if burning {
                e.insert(Burning);
            } else {
                e.remove::<Burning>();
            }
            if let Some(mut cadence) = e.get_mut::<FrontCadence>() {
                (cadence.front_ticks, cadence.front_secs) = (saved.front_ticks, saved.front_secs);
                cadence.wakes_seen = wakes;
            }
            // Whatever was on screen is not the restored burn.
            if let Some(mut colors) = e.get_mut::<BurnColors>() {
                colors.shown_steps = u64::MAX;
            }
        }
        // (Sorted for a lookup per particle.)
        ids.sort_unstable();
        flames.remap_origins(|old| {
            ids.binary_search_by_key(&old, |&(o, _)| o)
                .ok()
                .map(|k| ids[k].1)
        });
        if let Some(mut current) = world.get_resource_mut::<FireFlames>() {
            // Checked above: cannot fail.
            let _ = current.flames.restore(&flames);
            current.count_origins();
        }
        if let Some(mut fire_time) = world.get_resource_mut::<Time<Fire>>() {
            crate::clock::set_fire_clock(&mut fire_time, self.clock);
        }
        if let Some(mut wind) = world.get_resource_mut::<WorldWind>() {
            wind.time = self.clock.as_secs_f64() as f32;
        }
        // Live particles per entity, as the next tick's bookkeeping will count them.
        let counts: Vec<(Entity, u32)> = {
            let flames = world.get_resource::<FireFlames>();
            targets
                .iter()
                .filter_map(|&(entity, _)| {
                    let id = world.get::<FireBody>(entity)?.id;
                    Some((entity, flames.map_or(0, |f| f.live_on(id))))
                })
                .collect()
        };
        for (entity, n) in counts {
            if let Some(mut state) = world.get_mut::<FireState>(entity) {
                state.live_particles = n;
            }
        }
        Ok(())
    }

    /// Encodes the save compactly ([postcard](https://docs.rs/postcard)).
    pub fn to_bytes(&self) -> Result<Vec<u8>, FireSaveError> {
        postcard::to_allocvec(self).map_err(|e| FireSaveError::Encode(e.to_string()))
    }

    /// Decodes [`FireSave::to_bytes`]' output.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, FireSaveError> {
        postcard::from_bytes(bytes).map_err(|e| FireSaveError::Decode(e.to_string()))
    }

    /// Encodes the save as JSON (every float reads back bit for bit).
    pub fn to_json(&self) -> Result<String, FireSaveError> {
        serde_json::to_string(self).map_err(|e| FireSaveError::Encode(e.to_string()))
    }

    /// Decodes [`FireSave::to_json`]'s output.
    pub fn from_json(json: &str) -> Result<Self, FireSaveError> {
        serde_json::from_str(json).map_err(|e| FireSaveError::Decode(e.to_string()))
    }
}
