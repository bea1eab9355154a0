//! Read access to the simulations behind flammable entities ([`FireSimulations`]) and a
//! conversion from core meshes to Bevy meshes ([`to_bevy_mesh`]).

use bevy::asset::RenderAssetUsages;
use bevy::ecs::system::SystemParam;
use bevy::math::Affine3A;
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::prelude::*;
use mesh_fire::{FireSim, TriangleMesh};

use crate::body::FireBody;

/// Read-only access to every flammable entity's fire simulation (fronts, burn state) and
/// where it is in the world — for debug views, renderers and gameplay queries.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::FireSimulations;
///
/// // World positions of every live front sample of every burning entity.
/// fn front_points(fires: FireSimulations) -> Vec<Vec3> {
///     let mut out = Vec::new();
///     for (entity, sim, _) in fires.iter() {
///         out.extend(fires.sample_world_positions(entity).into_iter().flatten());
///         let _ = sim.burnt_fraction();
///     }
///     out
/// }
/// # let _ = front_points;
/// ```
#[derive(SystemParam)]
pub struct FireSimulations<'w, 's> {
    bodies: Query<'w, 's, (Entity, &'static FireBody, &'static GlobalTransform)>,
}

impl FireSimulations<'_, '_> {
    /// The simulation on `entity` (built and flammable) and its local → world transform.
    pub fn get(&self, entity: Entity) -> Option<(&FireSim, Affine3A)> {
        self.bodies
            .get(entity)
            .ok()
            .map(|(_, body, at)| (&body.sim, at.affine()))
    }

    /// Every simulation, with its entity and local → world transform.
    pub fn iter(&self) -> impl Iterator<Item = (Entity, &FireSim, Affine3A)> {
        self.bodies
            .iter()
            .map(|(entity, body, at)| (entity, &body.sim, at.affine()))
    }

    /// World positions of the live front samples on `entity`, front by front.
    pub fn sample_world_positions(&self, entity: Entity) -> Option<Vec<Vec3>> {
        let (sim, to_world) = self.get(entity)?;
        Some(
            sim.fronts()
                .flat_map(|f| {
                    f.positions
                        .iter()
                        .zip(f.alive)
                        .filter(|(_, alive)| **alive)
                        .map(|(p, _)| to_world.transform_point3(*p))
                        .collect::<Vec<_>>()
                })
                .collect(),
        )
    }
}

/// A Bevy mesh (triangle list, positions, smooth normals, main and render world) from a
/// core [`TriangleMesh`], such as the procedural shapes in `mesh_fire::shapes`.
///
/// ```
/// use bevy_mesh_fire_plugin::to_bevy_mesh;
///
/// let mesh = to_bevy_mesh(&mesh_fire::shapes::cube(4));
/// assert_eq!(mesh.indices().unwrap().len(), 6 * 4 * 4 * 6);
/// ```
pub fn to_bevy_mesh(mesh: &TriangleMesh) -> Mesh {
    let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
    let mut normals = vec![Vec3::ZERO; mesh.positions.len()];
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| i as usize);
        if let (Some(&pa), Some(&pb), Some(&pc)) = (
            mesh.positions.get(a),
            mesh.positions.get(b),
            mesh.positions.get(c),
        ) {
            // Area-weighted face normal.
            let n = (pb - pa).cross(pc - pa);
            for i in [a, b, c] {
                normals[i] += n;
            }
        }
    }
    let normals: Vec<[f32; 3]> = normals
        .iter()
        .map(|n| n.normalize_or(Vec3::Y).to_array())
        .collect();
    Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
    .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, normals)
    .with_inserted_indices(Indices::U32(mesh.indices.clone()))
}
