//! The components games put on entities ([`Flammable`]) and the ones the
//! plugin maintains ([`FireState`], [`Burning`]).

use std::sync::Arc;

use bevy::prelude::*;

/// Marks a mesh entity as able to burn. Needs a [`Mesh3d`] with a triangle-list mesh whose
/// data stays in the main world (`RenderAssetUsages::MAIN_WORLD`, the default for
/// primitives and glTF).
///
/// When it is added, the plugin builds the entity's surface and closest-point grid (off the
/// main thread for large meshes, see [`crate::FireSettings::async_build_triangles`]) and
/// gives the entity its own copy of the mesh, whose vertex colours darken as it burns (so
/// two entities sharing one mesh asset char independently). Changing the entity's
/// `Mesh3d`, or the mesh asset it was built from, rebuilds it (the fire restarts).
///
/// `None` fields take the [`crate::FireSettings`] defaults. Changes to `speed`, `k_wind`,
/// `k_slope` apply live; `fuel` and `burn_time` apply when the surface is (re)built.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::{Flammable, Fuel};
///
/// // Burns twice as fast as the default; only where the vertex colour's red channel is.
/// let wood = Flammable {
///     speed: Some(1.0),
///     fuel: Fuel::VertexColor(bevy_mesh_fire_plugin::ColorChannel::Red),
///     ..default()
/// };
/// assert_eq!(wood.k_wind, None);
/// ```
#[derive(Component, Reflect, Clone, Debug)]
#[reflect(Component, Default, Clone, Debug)]
#[require(FireState, Transform, crate::FlameEmitter)]
pub struct Flammable {
    /// Base front speed (world units per second); `None`: the settings'
    /// ([`crate::FireSettings::fronts`]).
    pub speed: Option<f32>,
    /// Wind coupling; `None`: the settings'.
    pub k_wind: Option<f32>,
    /// Slope coupling; `None`: the settings'.
    pub k_slope: Option<f32>,
    /// Where the fuel is (1 = default density, 0 = does not burn); scales speed and how
    /// long the ground burns.
    pub fuel: Fuel,
    /// Seconds a vertex burns per unit of fuel before it burns out (flames stop there);
    /// `None`: the settings'.
    pub burn_time: Option<f32>,
    /// Colour burnt ground turns to (multiplies the mesh's own vertex colours).
    pub charred_color: Color,
    /// Tint of ground that is burning right now.
    pub ember_color: Color,
}

impl Flammable {
    /// Its base speed, wind coupling and slope coupling: its own where it sets them,
    /// otherwise the `settings`' (the one place the overrides are resolved).
    pub fn spread(&self, settings: &crate::FireSettings) -> (f32, f32, f32) {
        (
            self.speed.unwrap_or(settings.fronts.speed),
            self.k_wind.unwrap_or(settings.fronts.k_wind),
            self.k_slope.unwrap_or(settings.fronts.k_slope),
        )
    }

    /// Its burn time: its own where it sets one, otherwise the `settings`'.
    pub fn burn_time_in(&self, settings: &crate::FireSettings) -> f32 {
        self.burn_time.unwrap_or(settings.fronts.burn_time)
    }
}

impl Default for Flammable {
    fn default() -> Self {
        Self {
            speed: None,
            k_wind: None,
            k_slope: None,
            fuel: Fuel::Uniform(1.0),
            burn_time: None,
            charred_color: Color::srgb(0.08, 0.07, 0.06),
            ember_color: Color::srgb(1.0, 0.45, 0.1),
        }
    }
}

/// Where a [`Flammable`]'s fuel is, per vertex.
///
/// ```
/// use bevy_mesh_fire_plugin::{Fuel, FuelFn};
///
/// // Only the upper half burns.
/// let fuel = Fuel::Function(FuelFn::new(|p| if p.y > 0.0 { 1.0 } else { 0.0 }));
/// # let _ = fuel;
/// ```
#[derive(Reflect, Clone, Debug)]
#[reflect(Clone, Debug)]
pub enum Fuel {
    /// The same density everywhere.
    Uniform(f32),
    /// A `Float32` vertex attribute of the mesh, by name (`MeshVertexAttribute::name`).
    Attribute(String),
    /// One channel of the mesh's `Mesh::ATTRIBUTE_COLOR` (linear values).
    VertexColor(ColorChannel),
    /// A function of the vertex position (mesh-local frame).
    Function(FuelFn),
}

impl Default for Fuel {
    fn default() -> Self {
        Self::Uniform(1.0)
    }
}

/// A colour channel, for [`Fuel::VertexColor`].
#[derive(Reflect, Clone, Copy, Debug, Default, PartialEq, Eq)]
#[reflect(Clone, Debug, Default, PartialEq)]
pub enum ColorChannel {
    /// Red.
    #[default]
    Red,
    /// Green.
    Green,
    /// Blue.
    Blue,
    /// Alpha.
    Alpha,
}

impl ColorChannel {
    pub(crate) fn index(self) -> usize {
        match self {
            Self::Red => 0,
            Self::Green => 1,
            Self::Blue => 2,
            Self::Alpha => 3,
        }
    }
}

/// A fuel density as a function of the mesh-local vertex position, for [`Fuel::Function`].
///
/// ```
/// use bevy::math::Vec3;
/// use bevy_mesh_fire_plugin::FuelFn;
///
/// let f = FuelFn::new(|p: Vec3| p.x.max(0.0));
/// assert_eq!(f.eval(Vec3::X), 1.0);
/// ```
#[derive(Clone, Reflect)]
#[reflect(opaque)]
#[reflect(Clone, Debug)]
pub struct FuelFn(Arc<dyn Fn(Vec3) -> f32 + Send + Sync>);

impl FuelFn {
    /// Wraps a function.
    pub fn new(f: impl Fn(Vec3) -> f32 + Send + Sync + 'static) -> Self {
        Self(Arc::new(f))
    }

    /// Evaluates it at `position`.
    pub fn eval(&self, position: Vec3) -> f32 {
        (self.0)(position)
    }
}

impl std::fmt::Debug for FuelFn {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FuelFn(..)")
    }
}

/// Where an entity's fire simulation stands, for [`FireState::status`].
#[derive(Reflect, Clone, Debug, Default, PartialEq)]
#[reflect(Clone, Debug, Default, PartialEq)]
pub enum SurfaceStatus {
    /// Waiting for the mesh asset to load.
    #[default]
    WaitingForMesh,
    /// The surface is being built off the main thread.
    Building,
    /// Ready: it can burn.
    Ready,
    /// The mesh cannot burn (not a triangle list, no positions, data moved to the render
    /// world, NaN coordinates, …); the message says why. The entity is left alone.
    Failed(String),
}

/// What the fire on an entity is doing; maintained by the plugin each run of the fire
/// schedule while the entity burns (read it, do not write it). Required by [`Flammable`].
///
/// ```
/// use bevy_mesh_fire_plugin::{FireState, SurfaceStatus};
///
/// let state = FireState::default();
/// assert_eq!(state.burnt_fraction(), 0.0);
/// assert_eq!(*state.status(), SurfaceStatus::WaitingForMesh);
/// ```
#[derive(Component, Reflect, Clone, Debug, Default, PartialEq)]
#[reflect(Component, Default, Clone, Debug, PartialEq)]
pub struct FireState {
    pub(crate) status: SurfaceStatus,
    pub(crate) burnt_fraction: f32,
    pub(crate) live_samples: u32,
    pub(crate) live_particles: u32,
    pub(crate) front_count: u32,
    pub(crate) time: f32,
}

impl FireState {
    /// Whether the surface is built, and why not.
    pub fn status(&self) -> &SurfaceStatus {
        &self.status
    }

    /// Burnt area over total area, in `[0, 1]`; never decreases while the mesh stays.
    pub fn burnt_fraction(&self) -> f32 {
        self.burnt_fraction
    }

    /// Live front samples.
    pub fn live_samples(&self) -> u32 {
        self.live_samples
    }

    /// Live flame particles this entity emitted.
    pub fn live_particles(&self) -> u32 {
        self.live_particles
    }

    /// Fronts started on this entity so far (ignitions, local or remote).
    pub fn front_count(&self) -> u32 {
        self.front_count
    }

    /// Simulated seconds of this entity's fire since its surface was built, as of its
    /// fronts' latest step: it moves while the entity burns, once per front step (every few
    /// runs, see `FireSettings::max_front_step`), by the fire time gathered. An entity that
    /// is not burning costs nothing per run, and its time stands until something wakes it
    /// (an ignition, a flame, an extinguish), when it catches up with the fire clock.
    pub fn time(&self) -> f32 {
        self.time
    }
}

/// Present exactly while an entity has live fronts, burning ground or flame particles of
/// its own; the plugin inserts and removes it. Query `With<Burning>` for what is on fire.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::Burning;
///
/// fn count_fires(burning: Query<(), With<Burning>>) -> usize {
///     burning.iter().count()
/// }
/// # let _ = count_fires;
/// ```
#[derive(Component, Reflect, Clone, Copy, Debug, Default, PartialEq, Eq)]
#[reflect(Component, Default, Clone, Debug)]
pub struct Burning;
