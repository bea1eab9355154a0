//! Building one entity's fire: reading the mesh (positions, indices, fuel colours), the
//! surface and its closest-point grid (built once per mesh and shared: [`SharedSurfaces`]),
//! and the core simulation's settings; [`SurfaceBuild`] is a build in flight.

use std::sync::Arc;

use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, PrimitiveTopology, VertexAttributeValues};
use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy::tasks::Task;
use mesh_fire::{ClosestPointGrid, CptSettings, FireSim, FireSimSettings, Surface};

use super::body::*;
use crate::components::{Flammable, Fuel};
use crate::settings::FireSettings;

/// A surface being prepared: waiting for the mesh asset (or for another entity's build of
/// the same mesh), or built on a task.
#[derive(Component)]
pub(crate) struct SurfaceBuild {
    pub source: Handle<Mesh>,
    pub task: Option<Task<Result<Built, BuildError>>>,
    /// The shared surface this build makes for every entity on its mesh (its task builds
    /// it), if it does.
    pub builds_shared: Option<SurfaceKey>,
    /// The surface a restarted fire had, held so the build finds it in [`SharedSurfaces`]
    /// instead of building it again (held, never read).
    #[allow(dead_code)]
    pub keep_alive: Option<Arc<SharedSurface>>,
}

impl SurfaceBuild {
    pub(crate) fn of(source: Handle<Mesh>) -> Self {
        Self {
            source,
            task: None,
            builds_shared: None,
            keep_alive: None,
        }
    }
}

/// What a shared surface is built from: the mesh asset and the grid's resolution cap.
pub(crate) type SurfaceKey = (AssetId<Mesh>, u32);

/// The shared surfaces by mesh asset (looked up, never iterated: no order to depend on).
/// Entities hold them; an entry dies with its last user.
#[derive(Resource, Default)]
pub(crate) struct SharedSurfaces {
    pub(crate) entries: HashMap<SurfaceKey, SharedEntry>,
}

pub(crate) enum SharedEntry {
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

/// A built surface and fire, ready to install.
pub(crate) struct Built {
    pub(crate) sim: FireSim,
    pub(crate) shared: Arc<SharedSurface>,
}

/// Everything a build needs, copied out of the ECS so it can run on another thread.
pub(crate) struct BuildInput {
    /// The shared surface, or the triangles to build it from.
    pub(crate) surface: Result<Arc<SharedSurface>, (Vec<Vec3>, Vec<u32>)>,
    /// Per input vertex; `None` for uniform fuel 1.
    pub(crate) fuel: Option<Vec<f32>>,
    pub(crate) sim: FireSimSettings,
    pub(crate) grid: CptSettings,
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
pub(crate) fn read_fuel(
    mesh: &Mesh,
    positions: &[Vec3],
    fuel: &Fuel,
) -> Result<Option<Vec<f32>>, String> {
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
    pub(crate) fn reason(self) -> String {
        match self {
            Self::Surface(e) | Self::Fire(e) => e,
        }
    }
}

/// Closest-point grid cells along a surface's mean edge (up to
/// [`FireSettings::grid_resolution`] along its longest side).
pub(crate) const GRID_CELLS_PER_EDGE: f32 = 8.0;

pub(crate) fn build_fire(input: BuildInput) -> Result<Built, BuildError> {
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
    // (The core derives the spacing from the mesh: `h_max_edges`.)
    let mut sim = FireSim::new(Arc::clone(surface), input.sim)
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
        burn_time: flammable.burn_time_in(settings),
        gravity: to_local * settings.gravity,
        // (Set before every front step, from the fire time the step covers.)
        dt: None,
        // (Derived per mesh by the core, from `h_max_edges`.)
        h_max: None,
        ..settings.fronts.clone()
    }
}
