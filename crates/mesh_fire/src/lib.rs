//! # mesh_fire
//!
//! The engine-agnostic core of [bevy_mesh_fire]: fire that spreads over the surface of any
//! triangle mesh, after *Meshes on Fire* (Lee, Kim, Meyer & Desbrun, 2001). It depends on
//! `glam` only (no Bevy), so other engines and the `mesh-fire` CLI reuse it and its tests
//! run in seconds.
//!
//! Modules follow the data flow:
//! - [`mesh`]: [`TriangleMesh`], the triangle soup a file, a Bevy mesh or [`shapes`] gives;
//! - [`surface`]: welded topology, diagnostics, per-face frames and unfolding maps,
//!   [`SurfacePoint`] — the one way to name a place on the surface;
//! - `spatial`: the BVH behind [`Surface::closest_point`];
//! - [`geodesic`]: discrete straightest geodesics (Polthier & Schmies), the paths front
//!   samples follow;
//! - [`front`], [`burn`], [`fire`]: fire fronts, the burn state they leave, and
//!   [`FireSim`], which lights and advances them; [`wind`] drives them;
//! - [`cpt`]: the closest-point-transform grid flame particles test surfaces with;
//! - [`flames`]: flame particles, emitted where the ground burns, lighting new fronts where
//!   they touch unburnt ground.
//!
//! ```
//! use glam::Vec3;
//! use mesh_fire::{shapes, Surface};
//!
//! let mesh = shapes::icosphere(4);
//! let sphere = Surface::new(&mesh.positions, &mesh.indices)?;
//! let start = sphere.closest_point(Vec3::new(1.0, 0.0, 0.0))?.point;
//! // Half a great circle from (1,0,0) heading +y ends near (-1,0,0).
//! let trace = sphere.trace(start, Vec3::Y, std::f32::consts::PI, None)?;
//! let end = sphere.position(trace.end)?;
//! assert!(end.distance(Vec3::NEG_X) < 0.02);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! [bevy_mesh_fire]: https://github.com/bevy-mesh-fire/bevy_mesh_fire
#![warn(missing_docs)]

pub mod burn;
pub mod cpt;
pub mod fire;
pub mod flames;
pub mod front;
pub mod geodesic;
pub mod mesh;
pub mod shapes;
mod spatial;
pub mod surface;
pub mod wind;

pub use burn::BurnState;
pub use cpt::{ClosestPointGrid, CptSample, CptSettings};
pub use fire::{
    FireError, FireSim, FireSimSettings, Ignition, IgnitionSite, SELF_MERGE_STEPS, StepReport,
};
pub use flames::{
    FlameIgnition, FlameParticles, FlameSettings, FlameStats, FlameTarget, Flames, NO_ORIGIN,
    flame_colour,
};
pub use front::{Front, FrontId, FrontSamples, FrontView, NO_FRONT};
pub use geodesic::{
    Advance, MAX_CROSSINGS, SurfaceTangent, Trace, TracePath, TraceStop, VERTEX_TOLERANCE,
};
pub use mesh::TriangleMesh;
pub use surface::{
    ClosestPoint, QueryError, Surface, SurfaceDiagnostics, SurfaceError, SurfacePoint, VertexKind,
};
pub use wind::{
    LocalWind, Turbulence, TurbulenceSettings, UniformWind, WindField, WindPrimitive, WindSource,
};
