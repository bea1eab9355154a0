//! Read access to the simulations behind flammable entities ([`FireSimulations`]) and a
//! conversion from core meshes to Bevy meshes ([`to_bevy_mesh`]).

use bevy::asset::RenderAssetUsages;
use bevy::ecs::system::SystemParam;
use bevy::math::Affine3A;
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::prelude::*;
use mesh_fire::{FireSim, TriangleMesh};

use crate::surfaces::{BodyIndex, FireBody};

/// Read-only access to every flammable entity's fire simulation (fronts, burn state) and
/// where it is in the world — for debug views, renderers and gameplay queries.
///
/// A large fire's front step may be running in the background
/// ([`FireSettings::background_step_samples`](crate::FireSettings::background_step_samples)):
/// reading that fire waits for the step and shows its result, a step ahead of the
/// entity's [`FireState`](crate::FireState). Reading never changes what the fire does.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::FireSimulations;
///
/// // World positions of every live front sample of every burning entity.
/// fn front_points(mut fires: FireSimulations) -> Vec<Vec3> {
///     let entities: Vec<Entity> = fires.iter().map(|(entity, sim, _)| {
///         let _ = sim.burnt_fraction();
///         entity
///     }).collect();
///     let mut out = Vec::new();
///     for entity in entities {
///         out.extend(fires.sample_world_positions(entity).into_iter().flatten());
///     }
///     out
/// }
/// # let _ = front_points;
/// ```
#[derive(SystemParam)]
pub struct FireSimulations<'w, 's> {
    bodies: Query<'w, 's, (Entity, &'static mut FireBody, &'static GlobalTransform)>,
    index: Res<'w, BodyIndex>,
}

impl FireSimulations<'_, '_> {
    /// The simulation on `entity` (built and flammable) and its local → world transform.
    pub fn get(&mut self, entity: Entity) -> Option<(&FireSim, Affine3A)> {
        let (_, body, at) = self.bodies.get_mut(entity).ok()?;
        let affine = at.affine();
        Some((&*body.into_inner().sim.get(), affine))
    }

    /// Every simulation, with its entity and local → world transform.
    pub fn iter(&mut self) -> impl Iterator<Item = (Entity, &FireSim, Affine3A)> {
        for (_, mut body, _) in &mut self.bodies {
            body.sim.get();
        }
        self.bodies
            .iter()
            .filter_map(|(entity, body, at)| Some((entity, body.sim.here()?, at.affine())))
    }

    /// The flammable entity whose flames carry `origin` (a particle's
    /// [`FlameParticles::origin`](mesh_fire::FlameParticles::origin)): which entity emitted
    /// a particle of [`FireFlames`](crate::FireFlames). `None` for a spark spawned by
    /// gameplay and for entities that are gone.
    pub fn emitter_of(&self, origin: u32) -> Option<Entity> {
        self.index.entities.get(&origin).copied()
    }

    /// World positions of the live front samples on `entity`, front by front.
    pub fn sample_world_positions(&mut self, entity: Entity) -> Option<Vec<Vec3>> {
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
