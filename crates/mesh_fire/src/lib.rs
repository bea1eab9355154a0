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
//! - [`front`]: fire fronts (ordered samples) and the rules that move and reshape them, a
//!   file each: the speed law ([`front::speed`]), the advance ([`front::advance`]),
//!   swallow tails ([`front::swallow_tail`]), resampling ([`front::resample`]), chain ends
//!   ([`front::chain_ends`]) and the crossing pass ([`front::untangle`]);
//! - [`burn`]: the burn state fronts leave, the commit that writes it ([`burn::commit`]),
//!   pocket filling ([`burn::pockets`]) and the arrival relaxation that keeps it right on
//!   any mesh ([`burn::relax`]);
//! - [`sim`]: [`FireSim`], which owns one surface's fronts and burn state, lights them
//!   ([`IgnitionSite`]), runs the stages in order, and saves and restores them; [`wind`]
//!   drives them;
//! - [`cpt`]: the closest-point-transform grid flame particles test surfaces with;
//! - [`flames`]: flame particles, emitted where the ground burns, lighting new fronts where
//!   they touch unburnt ground;
//! - [`snapshot`]: the whole state of a fire and its flames, to save mid-fire and restore
//!   into a simulation that continues bit-identically (serde with the `serde` feature).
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
//! # Determinism
//! The same build on the same platform, given the same inputs (mesh, settings, seed, calls in
//! the same order), produces bit-identical state: steps are fixed, random draws come from
//! seeded PCG streams (flame emission) or counter-based hashes (the particles' random walk),
//! nothing iterates a hash map, and parallel work (flame particles, grid builds) is split so
//! that results do not depend on the thread count (tested in `tests/flames.rs`,
//! `tests/cpt.rs`, and the plugin's tests). Across compilers, targets or CPU features (FMA,
//! libm differences) results may differ in the last bits.
//!
//! # Bad input: what happens
//! Nothing here panics or loops forever on bad input; each case gets a typed error or a
//! documented fallback (tested in `tests/surface.rs`, `tests/geodesic.rs`, `tests/fire.rs`,
//! `tests/cpt.rs`, `tests/flames.rs`, the property tests, and the `fuzz/` targets).
//!
//! | input | outcome |
//! |---|---|
//! | empty mesh, no triangles | [`SurfaceError::Empty`] |
//! | NaN / infinite coordinate | [`SurfaceError::NonFinitePosition`] |
//! | index out of range | [`SurfaceError::IndexOutOfRange`] |
//! | index count not a multiple of 3 | [`SurfaceError::IndexCount`] |
//! | every face degenerate | [`SurfaceError::AllFacesDegenerate`] |
//! | more faces than `u32` ids allow | [`SurfaceError::TooManyFaces`] |
//! | some zero-area faces, repeated corners | kept, skipped by tracing, fronts and the BVH ([`surface`] docs) |
//! | duplicated vertices / unreferenced vertices | welded / reported in [`SurfaceDiagnostics`] |
//! | non-manifold edges and vertices, inconsistent winding | reported; such edges stop geodesics like a boundary; winding flips are unfolded |
//! | huge coordinates (1e20) | supported: geometry in `f64`; grids near the `f32` limit are coarse but valid |
//! | millions of faces | supported: a 5,242,880-face sphere builds in about 11 s (release, 2 cores) and burns, saves and restores in about 3.4 GB (`tests/soak.rs`) |
//! | one triangle | a surface with a boundary: traces stop there, fires burn it |
//! | query off the surface (bad face, NaN barycentrics or direction) | [`QueryError`] |
//! | ignition off the mesh ([`IgnitionSite::Point`] anywhere) | lit at the closest surface point |
//! | ignition on burnt, wet or fuel-less ground | `Ok(`[`Ignition::AlreadyBurnt`] / [`Ignition::NotFlammable`]`)` |
//! | invalid settings (speed ≤ 0, NaN, `h_min_fraction` outside (0, ½), …) | [`FireError::InvalidSetting`] |
//! | fuel of the wrong length, negative or NaN | [`FireError::FuelLength`] / [`FireError::InvalidFuel`] |
//! | a wind source returning NaN | that sample feels no wind |
//! | absurd lengths (1e30) | a trace stops after [`geodesic::MAX_CROSSINGS`] crossings ([`TraceStop::CrossingLimit`]) |
//! | a damaged, foreign-format or hand-edited snapshot | [`RestoreError::Corrupt`] / [`RestoreError::Format`]; nothing changes |
//! | a snapshot restored onto another mesh | [`RestoreError::DifferentSurface`] |
//! | flame emission rates from 1e-30 to `f32::MAX` | none, or up to the pool's capacity (drops counted) |
//!
//! [bevy_mesh_fire]: https://github.com/bevy-mesh-fire/bevy_mesh_fire
#![warn(missing_docs)]
// Library code returns errors instead of panicking on values user input can reach.
#![deny(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod burn;
pub mod cpt;
pub mod flame_view;
pub mod flames;
pub mod front;
pub mod geodesic;
pub mod mesh;
pub mod parallel;
pub mod shapes;
pub mod sim;
pub mod snapshot;
mod spatial;
pub mod surface;
pub mod wind;

pub use burn::BurnState;
pub use cpt::{ClosestPointGrid, CptSample, CptSettings};
pub use flames::{
    EmberSites, EmberSource, Emission, FlameContact, FlameIgnition, FlameParticles, FlameRamp,
    FlameSettings, FlameStats, FlameStyle, FlameStyleError, FlameStyleId, FlameTarget, Flames,
    MAX_FLAME_STYLES, NO_ORIGIN, PlacedGrid, flame_colour,
};
pub use front::advance::AdvanceInChunks;
pub use front::speed::SpeedLaw;
pub use front::{Front, FrontId, FrontSamples, FrontView, NO_FRONT};
pub use geodesic::{
    Advance, MAX_CROSSINGS, SurfaceTangent, Trace, TracePath, TraceStop, VERTEX_TOLERANCE,
};
pub use mesh::TriangleMesh;
pub use parallel::{JobPool, ScopedThreads};
pub use sim::{
    FireError, FireSim, FireSimSettings, Ignition, IgnitionSite, SELF_MERGE_STEPS, StepReport,
};
pub use snapshot::{FireSnapshot, FlamesSnapshot, RestoreError, SNAPSHOT_FORMAT, SurfaceKey};
pub use surface::{
    ClosestPoint, QueryError, Surface, SurfaceDiagnostics, SurfaceError, SurfacePoint, VertexKind,
};
pub use wind::{
    LocalWind, Turbulence, TurbulenceSettings, UniformWind, WindField, WindPrimitive, WindSource,
};
