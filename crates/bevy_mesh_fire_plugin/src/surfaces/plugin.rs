//! [`FireSurfacesPlugin`]: surfaces for flammable entities, at once or on the async compute
//! pool, rebuilt when the mesh changes, cleaned up when `Flammable` goes away.

use std::sync::Arc;

use bevy::mesh::VertexAttributeValues;
use bevy::prelude::*;
use bevy::tasks::{AsyncComputeTaskPool, futures::check_ready};
use mesh_fire::CptSettings;

use super::body::*;
use super::build::*;
use crate::background::SimSlot;
use crate::components::{Burning, FireState, Flammable, Fuel, SurfaceStatus};
use crate::fronts::FrontCadence;
use crate::settings::FireSettings;
use crate::visuals::BurnColors;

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
            .add_observer(on_flammable_added)
            .add_observer(on_reset_fire)
            .add_observer(on_flammable_removed)
            .add_observer(on_body_removed)
            .add_observer(on_build_removed);
    }
}

/// Queues builds for flammable entities whose mesh came after `Flammable` (and failed ones
/// whose mesh changed) and rebuilds for ones whose mesh was swapped or whose source asset
/// changed (the fire restarts on the new geometry). New flammable entities with a mesh are
/// queued by [`on_flammable_added`]. Only entities whose `Mesh3d` changed are acted on,
/// unless a mesh asset changed: a world of idle props costs nothing here.
#[allow(clippy::type_complexity)] // Bevy queries
pub(crate) fn queue_surface_builds(
    mut commands: Commands,
    mut mesh_events: MessageReader<AssetEvent<Mesh>>,
    mut shared: ResMut<SharedSurfaces>,
    new: Query<(Entity, Ref<Mesh3d>), (With<Flammable>, Without<FireBody>, Without<SurfaceBuild>)>,
    mut bodies: Query<(Entity, &FireBody, &BurnColors, Ref<Mesh3d>, &mut FireState)>,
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
    for (entity, mesh) in &new {
        // (A failed entity is tried again when its mesh or its asset changes.)
        if mesh.is_changed() || modified.contains(&mesh.0.id()) {
            commands
                .entity(entity)
                .insert(SurfaceBuild::of(mesh.0.clone()));
        }
    }
    for (entity, body, colors, mesh, mut state) in &mut bodies {
        if !mesh.is_changed() && !modified.contains(&body.source.id()) {
            continue;
        }
        let shown = colors.burn_mesh.as_ref().unwrap_or(&body.source);
        let swapped = mesh.0.id() != shown.id();
        if swapped || modified.contains(&body.source.id()) {
            let source = if swapped {
                mesh.0.clone()
            } else {
                body.source.clone()
            };
            restart(&mut commands, entity, SurfaceBuild::of(source), &mut state);
        }
    }
}

/// The fire on `entity` starts over from `build`: the game's mesh shows again (the burn
/// colours' copy is dropped), and every fire component goes until the build lands.
fn restart(commands: &mut Commands, entity: Entity, build: SurfaceBuild, state: &mut FireState) {
    *state = FireState::default();
    let source = build.source.clone();
    commands
        .entity(entity)
        .remove::<(FireBody, BurnColors, FrontCadence, FlameGrid, Burning)>()
        .insert((build, Mesh3d(source)));
}

/// [`crate::ResetFire`] observer: the same restart as a changed mesh, on the surface the
/// entity has (kept alive for the build, so nothing but its own fire is made again).
pub(crate) fn on_reset_fire(
    reset: On<crate::ResetFire>,
    mut commands: Commands,
    mut bodies: Query<(&FireBody, &mut FireState)>,
) {
    let Ok((body, mut state)) = bodies.get_mut(reset.entity) else {
        return;
    };
    let build = SurfaceBuild {
        keep_alive: Some(body.shared.clone()),
        ..SurfaceBuild::of(body.source.clone())
    };
    restart(&mut commands, reset.entity, build, &mut state);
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
        shared: built.shared,
        sim: SimSlot::new(sim),
        fully_burnt: false,
        announce_fully_burnt: false,
        scanned_fronts: 0,
        burning: false,
        revision: 0,
        wakes: 0,
        idle_since: Some(now),
    };
    let pending = pending
        .map(|mut p| std::mem::take(&mut p.0))
        .unwrap_or_default();
    commands
        .entity(entity)
        .remove::<(SurfaceBuild, PendingIgnitions)>()
        .insert((
            body,
            BurnColors::new(base_colors),
            FrontCadence::default(),
            FlameGrid { id, grid },
        ));
    for at in pending {
        commands.trigger(crate::events::Ignite { entity, at });
    }
}

/// `Flammable` added to an entity with a mesh: its surface build is queued (the mirror of
/// [`on_flammable_removed`]). Without a mesh yet, [`queue_surface_builds`] queues it when
/// its `Mesh3d` arrives.
#[allow(clippy::type_complexity)] // Bevy queries
pub(crate) fn on_flammable_added(
    add: On<Add, Flammable>,
    mut commands: Commands,
    meshes: Query<&Mesh3d, (Without<FireBody>, Without<SurfaceBuild>)>,
) {
    if let Ok(mesh) = meshes.get(add.entity) {
        commands
            .entity(add.entity)
            .insert(SurfaceBuild::of(mesh.0.clone()));
    }
}

/// `Flammable` removed (or the entity despawned): drop the fire state with it.
pub(crate) fn on_flammable_removed(remove: On<Remove, Flammable>, mut commands: Commands) {
    commands.entity(remove.entity).try_remove::<(
        FireBody,
        BurnColors,
        FrontCadence,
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
