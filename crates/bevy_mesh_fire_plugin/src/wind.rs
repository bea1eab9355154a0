//! Wind: the global [`Wind`] resource (large-scale wind and turbulence) and positioned
//! emitters ([`WindVortex`], [`WindSource`], [`WindGust`]) placed by their `Transform`.
//! Each run of the fire schedule the plugin gathers them into one world-space wind field
//! (the paper's two-scale model), sampled at the fire clock's time, that pushes fronts and
//! flame particles.

use std::sync::Arc;

use bevy::prelude::*;
use mesh_fire::{Turbulence, TurbulenceSettings, WindField, WindPrimitive};

use crate::Fire;

/// The world's large-scale wind and its small-scale turbulence (a resource).
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::{Wind, WindTurbulence};
///
/// let mut app = App::new();
/// app.insert_resource(Wind { velocity: Vec3::X, turbulence: Some(WindTurbulence::default()) });
/// ```
#[derive(Resource, Reflect, Clone, Debug, Default, PartialEq)]
#[reflect(Resource, Default, Clone, Debug)]
pub struct Wind {
    /// Uniform wind velocity, world frame (in units of the base front speed: `k_wind · d·w`).
    pub velocity: Vec3,
    /// Stam–Fiume turbulence on a periodic 4-D grid; `None` for none. Changing it rebuilds
    /// the grid (tens of milliseconds at the default resolution).
    pub turbulence: Option<WindTurbulence>,
}

/// Turbulence settings for [`Wind::turbulence`] (see `mesh_fire::TurbulenceSettings`).
///
/// ```
/// use bevy_mesh_fire_plugin::WindTurbulence;
///
/// let gusty = WindTurbulence { amplitude: 2.0, ..Default::default() };
/// assert_eq!(gusty.resolution, 32);
/// ```
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Clone, Debug, Default, PartialEq)]
pub struct WindTurbulence {
    /// RMS speed of the turbulent velocity.
    pub amplitude: f32,
    /// Spatial period of the grid (world units).
    pub period: f32,
    /// Temporal period (seconds).
    pub time_period: f32,
    /// Spatial cells per period.
    pub resolution: u32,
    /// Time slices per period.
    pub time_resolution: u32,
    /// Seed of the random spectrum.
    pub seed: u64,
}

impl Default for WindTurbulence {
    fn default() -> Self {
        let d = TurbulenceSettings::default();
        Self {
            amplitude: d.amplitude,
            period: d.period,
            time_period: d.time_period,
            resolution: d.resolution,
            time_resolution: d.time_resolution,
            seed: d.seed,
        }
    }
}

impl WindTurbulence {
    fn core(self) -> TurbulenceSettings {
        TurbulenceSettings {
            amplitude: self.amplitude,
            period: self.period,
            time_period: self.time_period,
            resolution: self.resolution,
            time_resolution: self.time_resolution,
            seed: self.seed,
            ..TurbulenceSettings::default()
        }
    }
}

/// A vortex around the entity's local Y axis, at its position.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::WindVortex;
///
/// fn spawn(mut commands: Commands) {
///     commands.spawn((WindVortex { circulation: 2.0, core_radius: 0.5 }, Transform::default()));
/// }
/// # let _ = spawn;
/// ```
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Clone, Debug)]
#[require(Transform)]
pub struct WindVortex {
    /// Circulation (speed · 2π · radius outside the core); positive turns counter-clockwise
    /// seen from +Y.
    pub circulation: f32,
    /// Radius of the solid-body core (no singularity at the axis).
    pub core_radius: f32,
}

impl Default for WindVortex {
    fn default() -> Self {
        Self {
            circulation: 1.0,
            core_radius: 0.5,
        }
    }
}

/// A point source (positive `flux`) or sink (negative) of wind at the entity's position.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::WindSource;
///
/// let sink = WindSource { flux: -1.0, ..default() };
/// assert!(sink.flux < 0.0);
/// ```
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Clone, Debug)]
#[require(Transform)]
pub struct WindSource {
    /// Volume flux; speed at distance r is `flux / (4π r²)` outside the core.
    pub flux: f32,
    /// Core radius.
    pub core_radius: f32,
}

impl Default for WindSource {
    fn default() -> Self {
        Self {
            flux: 1.0,
            core_radius: 0.5,
        }
    }
}

/// A periodic gust blowing along the entity's forward direction (`-Z` of its transform).
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::WindGust;
///
/// fn spawn(mut commands: Commands) {
///     // Blows towards +X for 1 s every 4 s.
///     commands.spawn((WindGust { speed: 2.0, period: 4.0, duty: 0.25, phase: 0.0 },
///                     Transform::default().looking_to(Vec3::X, Vec3::Y)));
/// }
/// # let _ = spawn;
/// ```
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Clone, Debug)]
#[require(Transform)]
pub struct WindGust {
    /// Peak speed.
    pub speed: f32,
    /// Seconds between gust starts.
    pub period: f32,
    /// Fraction of the period the gust blows.
    pub duty: f32,
    /// Phase offset in seconds.
    pub phase: f32,
}

impl Default for WindGust {
    fn default() -> Self {
        Self {
            speed: 1.0,
            period: 4.0,
            duty: 0.25,
            phase: 0.0,
        }
    }
}

/// The wind field of this tick, gathered from [`Wind`] and the emitters.
#[derive(Resource, Default)]
pub(crate) struct WorldWind {
    pub field: WindField,
    built_turbulence: Option<WindTurbulence>,
    /// The fire clock ([`Time<Fire>`](crate::Fire)) as the field samples it.
    pub time: f32,
}

/// Gathers [`Wind`] and every emitter into [`WorldWind`] (no allocation once grown).
pub(crate) fn gather_wind(
    wind: Res<Wind>,
    fire_time: Res<Time<Fire>>,
    mut world_wind: ResMut<WorldWind>,
    vortices: Query<(&WindVortex, &GlobalTransform)>,
    sources: Query<(&WindSource, &GlobalTransform)>,
    gusts: Query<(&WindGust, &GlobalTransform)>,
) {
    let world_wind = &mut *world_wind;
    world_wind.time = fire_time.elapsed_secs_f64() as f32;
    if world_wind.built_turbulence != wind.turbulence {
        match wind.turbulence {
            Some(t) => {
                world_wind
                    .field
                    .set_shared_turbulence(Arc::new(Turbulence::new(t.core())));
            }
            None => {
                world_wind.field.clear_turbulence();
            }
        }
        world_wind.built_turbulence = wind.turbulence;
    }
    let primitives = &mut world_wind.field.primitives;
    primitives.clear();
    if wind.velocity != Vec3::ZERO && wind.velocity.is_finite() {
        primitives.push(WindPrimitive::Uniform {
            velocity: wind.velocity,
        });
    }
    for (v, at) in &vortices {
        primitives.push(WindPrimitive::Vortex {
            center: at.translation(),
            axis: at.up().as_vec3(),
            circulation: v.circulation,
            core_radius: v.core_radius,
        });
    }
    for (s, at) in &sources {
        primitives.push(WindPrimitive::Source {
            center: at.translation(),
            flux: s.flux,
            core_radius: s.core_radius,
        });
    }
    for (g, at) in &gusts {
        primitives.push(WindPrimitive::Gust {
            direction: at.forward().as_vec3(),
            speed: g.speed,
            period: g.period,
            duty: g.duty,
            phase: g.phase,
        });
    }
}
