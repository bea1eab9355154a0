//! The per-entity simulation state behind [`Flammable`] and its lifecycle: reading the
//! mesh, building the surface, closest-point grid and fire (at once or on the async compute
//! pool), rebuilding when the mesh changes, cleaning up when `Flammable` goes away.

use std::sync::Arc;

use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, PrimitiveTopology, VertexAttributeValues};
use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy::tasks::{AsyncComputeTaskPool, Task, futures::check_ready};
use mesh_fire::{ClosestPointGrid, CptSettings, FireSim, FireSimSettings, Surface};

use crate::background::SimSlot;
use crate::components::{Burning, FireState, Flammable, Fuel, SurfaceStatus};
use crate::events::IgnitionPoint;
use crate::settings::FireSettings;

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

/// A surface being prepared: waiting for the mesh asset (or for another entity's build of
/// the same mesh), or built on a task.
#[derive(Component)]
pub(crate) struct SurfaceBuild {
    pub source: Handle<Mesh>,
    pub task: Option<Task<Result<Built, BuildError>>>,
    /// The shared surface this build makes for every entity on its mesh (its task builds
    /// it), if it does.
    pub builds_shared: Option<SurfaceKey>,
}

impl SurfaceBuild {
    pub(crate) fn of(source: Handle<Mesh>) -> Self {
        Self {
            source,
            task: None,
            builds_shared: None,
        }
    }
}

/// A surface and closest-point grid: what every entity using one mesh asset shares.
pub(crate) struct SharedSurface {
    pub surface: Arc<Surface>,
    pub grid: Arc<ClosestPointGrid>,
}

/// What a shared surface is built from: the mesh asset and the grid's resolution cap.
pub(crate) type SurfaceKey = (AssetId<Mesh>, u32);

/// The shared surfaces by mesh asset (looked up, never iterated: no order to depend on).
/// Entities hold them; an entry dies with its last user.
#[derive(Resource, Default)]
pub(crate) struct SharedSurfaces {
    entries: HashMap<SurfaceKey, SharedEntry>,
}

enum SharedEntry {
    /// An entity's task is building it: others on the same mesh wait.
    Building,
    Ready(std::sync::Weak<SharedSurface>),
    /// The mesh cannot burn, and why (until the asset changes).
    Failed(String),
}

impl SharedSurfaces {
    /// Forgets what was built from `mesh` (its asset changed).
    pub(crate) fn forget(&mut self, mesh: AssetId<Mesh>) {
        self.entries.retain(|k, _| k.0 != mesh);
    }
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
    fn allocate(&mut self, entity: Entity) -> u32 {
        let id = self.next;
        self.next = self.next.wrapping_add(1);
        self.entities.insert(id, entity);
        id
    }
}

/// A built surface and fire, ready to install.
pub(crate) struct Built {
    sim: FireSim,
    shared: Arc<SharedSurface>,
}

/// Everything a build needs, copied out of the ECS so it can run on another thread.
struct BuildInput {
    /// The shared surface, or the triangles to build it from.
    surface: Result<Arc<SharedSurface>, (Vec<Vec3>, Vec<u32>)>,
    /// Per input vertex; `None` for uniform fuel 1.
    fuel: Option<Vec<f32>>,
    sim: FireSimSettings,
    spacing: f32,
    grid: CptSettings,
}

/// Reads positions and the triangle list out of a Bevy mesh.
pub(crate) fn read_triangles(mesh: &Mesh) -> Result<(Vec<Vec3>, Vec<u32>), String> {
    if mesh.primitive_topology() != PrimitiveTopology::TriangleList {
        return Err(format!(
            "the mesh is a {:?}, not a triangle list",
            mesh.primitive_topology()
        ));
    }
    if !mesh.asset_usage.contains(RenderAssetUsages::MAIN_WORLD) {
        return Err(
            "the mesh's data lives in the render world only (RenderAssetUsages::MAIN_WORLD is off)"
                .into(),
        );
    }
    let positions: Vec<Vec3> = match mesh.try_attribute(Mesh::ATTRIBUTE_POSITION) {
        Ok(VertexAttributeValues::Float32x3(p)) => {
            p.iter().copied().map(Vec3::from_array).collect()
        }
        Ok(_) => return Err("the mesh's positions are not Float32x3".into()),
        Err(e) => return Err(format!("the mesh has no positions: {e}")),
    };
    let indices: Vec<u32> = match mesh.try_indices() {
        Ok(Indices::U16(v)) => v.iter().map(|&i| u32::from(i)).collect(),
        Ok(Indices::U32(v)) => v.clone(),
        // Unindexed: every three vertices are a triangle.
        Err(_) => (0..positions.len() as u32).collect(),
    };
    Ok((positions, indices))
}

/// Per-input-vertex fuel of `flammable` on this mesh (`None` for the default, uniform 1).
fn read_fuel(mesh: &Mesh, positions: &[Vec3], fuel: &Fuel) -> Result<Option<Vec<f32>>, String> {
    let values: Vec<f32> = match fuel {
        Fuel::Uniform(f) if *f == 1.0 => return Ok(None),
        Fuel::Uniform(f) => vec![*f; positions.len()],
        Fuel::Attribute(name) => {
            let found = mesh
                .attributes()
                .find(|(attribute, _)| attribute.name == name.as_str())
                .map(|(_, values)| values);
            match found {
                Some(VertexAttributeValues::Float32(v)) => v.clone(),
                Some(_) => return Err(format!("fuel attribute {name:?} is not Float32")),
                None => return Err(format!("the mesh has no fuel attribute {name:?}")),
            }
        }
        Fuel::VertexColor(channel) => match mesh.try_attribute(Mesh::ATTRIBUTE_COLOR) {
            Ok(VertexAttributeValues::Float32x4(c)) => {
                c.iter().map(|c| c[channel.index()]).collect()
            }
            _ => {
                return Err(
                    "fuel from vertex colours, but the mesh has no Float32x4 colours".into(),
                );
            }
        },
        Fuel::Function(f) => positions.iter().map(|&p| f.eval(p)).collect(),
    };
    if values.len() != positions.len() {
        return Err(format!(
            "fuel has {} values for {} vertices",
            values.len(),
            positions.len()
        ));
    }
    if let Some((v, x)) = values
        .iter()
        .enumerate()
        .find(|(_, x)| !x.is_finite() || **x < 0.0)
    {
        return Err(format!("fuel of vertex {v} is {x} (need finite and >= 0)"));
    }
    Ok(Some(values))
}

/// Why a build failed: the mesh's surface (every entity on it fails alike) or this entity's
/// fire (its settings or fuel).
pub(crate) enum BuildError {
    Surface(String),
    Fire(String),
}

impl BuildError {
    fn reason(self) -> String {
        match self {
            Self::Surface(e) | Self::Fire(e) => e,
        }
    }
}

/// Closest-point grid cells along a surface's mean edge (up to
/// [`FireSettings::grid_resolution`] along its longest side).
const GRID_CELLS_PER_EDGE: f32 = 8.0;

fn build_fire(input: BuildInput) -> Result<Built, BuildError> {
    let shared = match input.surface {
        Ok(shared) => shared,
        Err((positions, indices)) => {
            let surface = Surface::new(&positions, &indices)
                .map_err(|e| BuildError::Surface(e.to_string()))?;
            let surface = Arc::new(surface);
            // (The resolution follows the mesh: `grid.resolution` is the cap.)
            let grid = CptSettings {
                resolution: ClosestPointGrid::resolution_for(
                    &surface,
                    GRID_CELLS_PER_EDGE,
                    input.grid.resolution,
                ),
                ..input.grid
            };
            let grid = Arc::new(ClosestPointGrid::build(&surface, grid));
            Arc::new(SharedSurface { surface, grid })
        }
    };
    let surface = &shared.surface;
    let h_max = FireSimSettings::spacing_for(surface, input.spacing);
    let mut sim = FireSim::new(
        Arc::clone(surface),
        FireSimSettings {
            h_max: (h_max > 0.0).then_some(h_max),
            ..input.sim
        },
    )
    .map_err(|e| BuildError::Fire(e.to_string()))?;
    if let Some(fuel) = input.fuel {
        // Welded vertices take the largest fuel of the input vertices they merge.
        let mut welded = vec![0.0f32; surface.vertex_count()];
        for (i, &w) in surface.input_vertex_map().iter().enumerate() {
            if let (Some(slot), Some(&f)) = (welded.get_mut(w as usize), fuel.get(i)) {
                *slot = slot.max(f);
            }
        }
        sim.set_fuel(&welded)
            .map_err(|e| BuildError::Fire(e.to_string()))?;
    }
    Ok(Built { sim, shared })
}

/// Core settings of a new fire on `flammable`.
pub(crate) fn sim_settings(
    settings: &FireSettings,
    flammable: &Flammable,
    to_local: Quat,
) -> FireSimSettings {
    let (speed, k_wind, k_slope) = flammable.spread(settings);
    FireSimSettings {
        speed,
        k_wind,
        k_slope,
        gravity: to_local * settings.gravity,
        // (Set before every front step, from the fire time the step covers.)
        dt: None,
        h_max: None,
        h_min_fraction: settings.min_spacing_fraction,
        swallow_tail_angle: settings.swallow_tail_angle,
        initial_samples: settings.initial_samples,
        burn_time: flammable.burn_time,
        seed: settings.seed,
    }
}

/// Surfaces for flammable entities (`PreUpdate`, [`crate::FireSystems::Prepare`]): builds,
/// rebuilds, sharing between entities on one mesh, and clean-up when an entity stops being
/// flammable. Added by `MeshFirePlugin`.
pub(crate) struct FireSurfacesPlugin;

impl Plugin for FireSurfacesPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<BodyIndex>()
            .init_resource::<SharedSurfaces>()
            .add_systems(
                PreUpdate,
                (queue_surface_builds, prepare_surfaces)
                    .chain()
                    .in_set(crate::FireSystems::Prepare),
            )
            .add_observer(on_flammable_removed)
            .add_observer(on_body_removed)
            .add_observer(on_build_removed);
    }
}

/// Queues builds for new flammable entities (and failed ones whose mesh changed) and
/// rebuilds for ones whose mesh was swapped or whose source asset changed (the fire
/// restarts on the new geometry). Only entities whose `Flammable` or `Mesh3d` changed are
/// looked at, unless a mesh asset changed: a world of idle props costs nothing here.
#[allow(clippy::type_complexity)] // Bevy queries
pub(crate) fn queue_surface_builds(
    mut commands: Commands,
    mut mesh_events: MessageReader<AssetEvent<Mesh>>,
    mut shared: ResMut<SharedSurfaces>,
    new: Query<
        (Entity, Ref<Mesh3d>, Ref<Flammable>),
        (With<Flammable>, Without<FireBody>, Without<SurfaceBuild>),
    >,
    mut bodies: Query<(Entity, &FireBody, Ref<Mesh3d>, &mut FireState)>,
) {
    let modified: Vec<AssetId<Mesh>> = mesh_events
        .read()
        .filter_map(|e| match e {
            AssetEvent::Modified { id } => Some(*id),
            _ => None,
        })
        .collect();
    for &id in &modified {
        shared.forget(id);
    }
    for (entity, mesh, flammable) in &new {
        // (A failed entity is tried again when its mesh or its asset changes.)
        if flammable.is_added() || mesh.is_changed() || modified.contains(&mesh.0.id()) {
            commands
                .entity(entity)
                .insert(SurfaceBuild::of(mesh.0.clone()));
        }
    }
    for (entity, body, mesh, mut state) in &mut bodies {
        if !mesh.is_changed() && !modified.contains(&body.source.id()) {
            continue;
        }
        let shown = body.burn_mesh.as_ref().unwrap_or(&body.source);
        let swapped = mesh.0.id() != shown.id();
        if swapped || modified.contains(&body.source.id()) {
            let source = if swapped {
                mesh.0.clone()
            } else {
                body.source.clone()
            };
            *state = FireState::default();
            // (The game's mesh shows again: the fire starts over, its copy is dropped.)
            commands
                .entity(entity)
                .remove::<(FireBody, FlameGrid, Burning)>()
                .insert((SurfaceBuild::of(source.clone()), Mesh3d(source)));
        }
    }
}

/// Starts surface builds (at once for small meshes, on the async compute pool for large
/// ones), polls running ones and installs the results. Entities on a mesh whose shared
/// surface is built (or being built by another entity) only make their own fire on it.
#[allow(clippy::type_complexity)] // Bevy queries
pub(crate) fn prepare_surfaces(
    mut commands: Commands,
    settings: Res<FireSettings>,
    fire_time: Res<Time<crate::Fire>>,
    meshes: Res<Assets<Mesh>>,
    mut index: ResMut<BodyIndex>,
    mut cache: ResMut<SharedSurfaces>,
    mut builds: Query<(
        Entity,
        &mut SurfaceBuild,
        &Flammable,
        &GlobalTransform,
        &mut FireState,
        Option<&mut PendingIgnitions>,
    )>,
) {
    for (entity, mut build, flammable, at, mut state, pending) in &mut builds {
        let key = (build.source.id(), settings.grid_resolution);
        let result = if let Some(task) = build.task.as_mut() {
            let Some(result) = check_ready(task) else {
                continue;
            };
            build.task = None;
            if build.builds_shared.take().is_some() {
                settle_shared(&mut cache, key, &result);
            }
            result.map_err(BuildError::reason)
        } else {
            let Some(mesh) = meshes.get(&build.source) else {
                state.status = SurfaceStatus::WaitingForMesh;
                continue;
            };
            let surface = match cache.entries.get(&key) {
                Some(SharedEntry::Ready(weak)) => weak.upgrade(),
                Some(SharedEntry::Building) => {
                    state.status = SurfaceStatus::Building;
                    continue;
                }
                Some(SharedEntry::Failed(reason)) => {
                    let reason = reason.clone();
                    fail(&mut commands, entity, &mut state, reason);
                    continue;
                }
                None => None,
            };
            let input = match surface {
                Some(shared) => {
                    let triangles = shared.surface.face_count();
                    // (Uniform fuel, the common case, reads nothing of the mesh.)
                    let fuel = match &flammable.fuel {
                        Fuel::Uniform(f) if *f == 1.0 => Ok(None),
                        fuel => read_triangles(mesh)
                            .and_then(|(positions, _)| read_fuel(mesh, &positions, fuel)),
                    };
                    fuel.map(|fuel| (Ok(shared), fuel, triangles))
                }
                None => match read_triangles(mesh) {
                    // Broken geometry fails every entity on the mesh alike.
                    Err(e) => {
                        cache.entries.insert(key, SharedEntry::Failed(e.clone()));
                        Err(e)
                    }
                    Ok((positions, indices)) => {
                        read_fuel(mesh, &positions, &flammable.fuel).map(|fuel| {
                            let triangles = indices.len() / 3;
                            (Err((positions, indices)), fuel, triangles)
                        })
                    }
                },
            }
            .map(|(surface, fuel, triangles)| {
                let input = BuildInput {
                    surface,
                    fuel,
                    sim: sim_settings(&settings, flammable, at.rotation().inverse()),
                    spacing: settings.spacing,
                    grid: CptSettings {
                        resolution: settings.grid_resolution,
                        ..CptSettings::default()
                    },
                };
                (input, triangles)
            });
            match input {
                // (Broken fuel is this entity's own.)
                Err(e) => Err(e),
                Ok((input, triangles)) if triangles > settings.async_build_triangles => {
                    state.status = SurfaceStatus::Building;
                    if input.surface.is_err() {
                        cache.entries.insert(key, SharedEntry::Building);
                        build.builds_shared = Some(key);
                    }
                    build.task =
                        Some(AsyncComputeTaskPool::get().spawn(async move { build_fire(input) }));
                    continue;
                }
                // Small: at once, on this thread.
                Ok((input, _)) => {
                    let builds_shared = input.surface.is_err();
                    let result = build_fire(BuildInput {
                        grid: CptSettings {
                            threads: 1,
                            ..input.grid
                        },
                        ..input
                    });
                    if builds_shared {
                        settle_shared(&mut cache, key, &result);
                    }
                    result.map_err(BuildError::reason)
                }
            }
        };
        match result {
            Ok(built) => {
                let source = build.source.clone();
                install(
                    fire_time.elapsed_secs_f64(),
                    &mut commands,
                    &meshes,
                    &mut index,
                    entity,
                    source,
                    built,
                    &mut state,
                    pending,
                );
            }
            Err(e) => fail(&mut commands, entity, &mut state, e),
        }
    }
}

/// What a build that made (or tried to make) the shared surface of `key` leaves in the
/// cache: the surface, the reason the mesh cannot burn, or nothing (this entity's own fire
/// failed: the next entity on the mesh builds the surface itself).
fn settle_shared(cache: &mut SharedSurfaces, key: SurfaceKey, result: &Result<Built, BuildError>) {
    match result {
        Ok(built) => {
            cache
                .entries
                .insert(key, SharedEntry::Ready(Arc::downgrade(&built.shared)));
        }
        Err(BuildError::Surface(e)) => {
            cache.entries.insert(key, SharedEntry::Failed(e.clone()));
        }
        Err(BuildError::Fire(_)) => {
            cache.entries.remove(&key);
        }
    }
}

/// A build that was making a shared surface went away unfinished (its entity despawned or
/// stopped being flammable): others on the mesh build it themselves.
pub(crate) fn on_build_removed(
    remove: On<Remove, SurfaceBuild>,
    builds: Query<&SurfaceBuild>,
    mut cache: ResMut<SharedSurfaces>,
) {
    if let Ok(SurfaceBuild {
        builds_shared: Some(key),
        ..
    }) = builds.get(remove.entity)
        && matches!(cache.entries.get(key), Some(SharedEntry::Building))
    {
        cache.entries.remove(key);
    }
}

fn fail(commands: &mut Commands, entity: Entity, state: &mut FireState, reason: String) {
    warn!("bevy_mesh_fire: entity {entity} cannot burn: {reason}");
    *state = FireState {
        status: SurfaceStatus::Failed(reason),
        ..FireState::default()
    };
    commands.entity(entity).remove::<SurfaceBuild>();
}

#[allow(clippy::too_many_arguments)]
fn install(
    now: f64,
    commands: &mut Commands,
    meshes: &Assets<Mesh>,
    index: &mut BodyIndex,
    entity: Entity,
    source: Handle<Mesh>,
    built: Built,
    state: &mut FireState,
    pending: Option<Mut<PendingIgnitions>>,
) {
    let Some(mesh) = meshes.get(&source) else {
        // The asset went away while building; try again when it is back.
        commands.entity(entity).insert(SurfaceBuild::of(source));
        return;
    };
    let vertices = built.sim.surface().input_vertex_map().len();
    let base_colors = match mesh.try_attribute(Mesh::ATTRIBUTE_COLOR) {
        Ok(VertexAttributeValues::Float32x4(c)) if c.len() == vertices => c.clone(),
        _ => vec![[1.0; 4]; vertices],
    };
    let base_colors = Arc::new(base_colors);
    let id = index.allocate(entity);
    *state = FireState {
        status: SurfaceStatus::Ready,
        ..FireState::default()
    };
    let mut sim = built.sim;
    sim.set_job_pool(Some(Arc::new(crate::pools::ComputePoolJobs)));
    let grid = Arc::clone(&built.shared.grid);
    let body = FireBody {
        id,
        source,
        burn_mesh: None,
        shared: built.shared,
        sim: SimSlot::new(sim),
        base_colors,
        fully_burnt: false,
        announce_fully_burnt: false,
        scanned_fronts: 0,
        burning: false,
        shown_steps: 0,
        colors_dirty: false,
        front_ticks: 0,
        front_secs: 0.0,
        steps_now: false,
        launch: false,
        launch_runs: 0,
        advanced: false,
        idle_since: Some(now),
    };
    let pending = pending
        .map(|mut p| std::mem::take(&mut p.0))
        .unwrap_or_default();
    commands
        .entity(entity)
        .remove::<(SurfaceBuild, PendingIgnitions)>()
        .insert((body, FlameGrid { id, grid }));
    for at in pending {
        commands.trigger(crate::events::Ignite { entity, at });
    }
}

/// `Flammable` removed (or the entity despawned): drop the fire state with it.
pub(crate) fn on_flammable_removed(remove: On<Remove, Flammable>, mut commands: Commands) {
    commands.entity(remove.entity).try_remove::<(
        FireBody,
        FlameGrid,
        SurfaceBuild,
        PendingIgnitions,
        Burning,
        FireState,
    )>();
}

/// A body went away: forget its id.
pub(crate) fn on_body_removed(
    remove: On<Remove, FireBody>,
    bodies: Query<&FireBody>,
    mut index: ResMut<BodyIndex>,
) {
    if let Ok(body) = bodies.get(remove.entity) {
        index.entities.remove(&body.id);
    }
}
