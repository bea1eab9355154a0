//! The examples burn the user's own model too: `cargo run --release --example NAME --
//! path/to/model.glb` (or `.gltf`, `.obj`, `.ply`). The file is read by the `mesh-fire`
//! tool's loader (a glTF's default scene is flattened into one mesh, node transforms
//! applied: `docs/cli.md`), scaled to the size the example gives it and stood on the
//! ground at the example's spot, flammable.

// (Each example uses the part it needs.)
#![allow(dead_code)]

use anyhow::Context;
use bevy::prelude::*;
use bevy_mesh_fire::mesh_fire::TriangleMesh;
use bevy_mesh_fire::prelude::*;
use bevy_mesh_fire::to_bevy_mesh;

/// The model named by the first command-line argument, if there is one: loaded, scaled so
/// its largest side is `size`, its base centred on the origin. A file that cannot be read
/// is an error (the example stops with it rather than quietly burning something else).
pub fn from_args(size: f32) -> anyhow::Result<Option<TriangleMesh>> {
    let Some(arg) = std::env::args().nth(1) else {
        return Ok(None);
    };
    let mut mesh = mesh_fire_cli::load::load_mesh(arg.as_ref())
        .with_context(|| format!("cannot burn the model {arg}"))?;
    let lo = mesh
        .positions
        .iter()
        .fold(Vec3::splat(f32::MAX), |a, &p| a.min(p));
    let hi = mesh
        .positions
        .iter()
        .fold(Vec3::splat(f32::MIN), |a, &p| a.max(p));
    let extent = (hi - lo).max_element();
    anyhow::ensure!(
        extent.is_finite() && extent > 0.0,
        "the model {arg} has no extent"
    );
    let base = Vec3::new(0.5 * (lo.x + hi.x), lo.y, 0.5 * (lo.z + hi.z));
    for p in &mut mesh.positions {
        *p = (*p - base) * (size / extent);
    }
    Ok(Some(mesh))
}

/// Spawns `model` at `at` (where its base stands), flammable.
pub fn spawn(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    material: Handle<StandardMaterial>,
    model: &TriangleMesh,
    at: Vec3,
) -> Entity {
    commands
        .spawn((
            Name::new("model"),
            Mesh3d(meshes.add(to_bevy_mesh(model))),
            MeshMaterial3d(material),
            Transform::from_translation(at),
            Flammable::default(),
        ))
        .id()
}

/// The model from the command line as a resource the example's set-up reads (loaded in
/// `main`, so that a bad file stops the example before a window opens).
#[derive(Resource, Clone, Default)]
pub struct UserModel(pub Option<TriangleMesh>);

impl UserModel {
    /// [`from_args`] with the example's `size`.
    pub fn load(size: f32) -> anyhow::Result<Self> {
        Ok(Self(from_args(size)?))
    }
}
