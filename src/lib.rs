//! # bevy_mesh_fire
//!
//! Fire that spreads over the surface of any triangle mesh, for the Bevy game engine, after
//! *Meshes on Fire* (Lee, Kim, Meyer & Desbrun, 2001).
//!
//! This facade crate re-exports the engine-agnostic core, [`mesh_fire`]; the Bevy plugin
//! (`MeshFirePlugin`, `Flammable`, `Ignite`, …) will join it here.
//!
//! ```
//! use bevy_mesh_fire::{shapes, Surface};
//! let cube = shapes::cube(2);
//! let surface = Surface::from_mesh(&cube).unwrap();
//! assert!(surface.diagnostics().is_closed());
//! ```

pub use mesh_fire::*;
