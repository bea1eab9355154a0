//! # bevy_mesh_fire
//!
//! Fire that spreads over the surface of any triangle mesh, for the Bevy game engine, after
//! *Meshes on Fire* (Lee, Kim, Meyer & Desbrun, 2001).
//!
//! This facade re-exports the Bevy plugin ([`MeshFirePlugin`], [`Flammable`], [`Ignite`],
//! …; `use bevy_mesh_fire::prelude::*`) and, as [`mesh_fire`], the engine-agnostic core.
//!
//! ```
//! use bevy::prelude::*;
//! use bevy_mesh_fire::prelude::*;
//!
//! fn setup(mut commands: Commands, mut meshes: ResMut<Assets<Mesh>>) {
//!     let log = meshes.add(Cylinder::new(0.2, 2.0).mesh().resolution(32).segments(16).build());
//!     commands.spawn((Mesh3d(log), Transform::default(), Flammable::default(), IgniteOnClick::default()));
//! }
//! App::new()
//!     .add_plugins(MeshFirePlugin::default())
//!     .add_systems(Startup, setup)
//!     .add_observer(|burnt: On<FullyBurnt>| info!("{} is ash", burnt.entity));
//! ```
//!
//! The core alone, without Bevy:
//! ```
//! use bevy_mesh_fire::mesh_fire::{shapes, Surface};
//! let surface = Surface::from_mesh(&shapes::cube(2)).unwrap();
//! assert!(surface.diagnostics().is_closed());
//! ```

pub use bevy_mesh_fire_plugin::*;
