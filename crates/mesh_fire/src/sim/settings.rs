//! What a [`FireSim`](super::FireSim) is made with, and why a call is rejected.

use glam::Vec3;
use thiserror::Error;

use crate::front::speed::SpeedLaw;
use crate::surface::QueryError;

/// Settings of a [`FireSim`](super::FireSim). Lengths are in mesh units, times in seconds.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FireSimSettings {
    /// Base front speed (mesh units per second).
    pub speed: f32,
    /// How strongly wind along the front direction speeds it up (paper eq. 3).
    pub k_wind: f32,
    /// How strongly slope speeds up climbing fronts (paper eq. 4).
    pub k_slope: f32,
    /// Gravity in the surface's local frame (only its direction and size matter for slope).
    pub gravity: Vec3,
    /// Fixed time step; `None` picks `0.5 · h_max / (speed · (1 + k_slope·|g|))`, so a sample
    /// moves at most about half a sample spacing per step.
    pub dt: Option<f32>,
    /// Largest spacing between neighbouring samples; `None` picks
    /// `min(h_max_edges · mean edge length, bounding-box diagonal / 20)`
    /// ([`FireSimSettings::spacing_for`](super::FireSimSettings::spacing_for)).
    pub h_max: Option<f32>,
    /// The largest spacing in mean edge lengths of the mesh, when `h_max` is `None`: a
    /// little under one, so every face a front crosses gets a sample's line near it.
    pub h_max_edges: f32,
    /// Smallest spacing, as a fraction of `h_max` (below one half, to avoid oscillation).
    pub h_min_fraction: f32,
    /// Swallow-tail threshold: neighbouring directions differing by more than this angle
    /// (radians) remove both samples.
    pub swallow_tail_angle: f32,
    /// Samples of a new front (spread evenly by angle around the ignition point); also the
    /// fewest a front keeps while deleting close samples.
    pub initial_samples: u32,
    /// Seconds a vertex burns per unit of fuel before it burns out.
    pub burn_time: f32,
    /// Seed for the simulation's random choices (flames); fronts themselves are
    /// deterministic.
    pub seed: u64,
}

impl FireSimSettings {
    /// The speed law these settings give (base speed, wind and slope couplings, gravity).
    pub fn speed_law(&self) -> SpeedLaw {
        SpeedLaw {
            speed: self.speed,
            k_wind: self.k_wind,
            k_slope: self.k_slope,
            gravity: self.gravity,
        }
    }
}

impl Default for FireSimSettings {
    fn default() -> Self {
        Self {
            speed: 1.0,
            k_wind: 0.5,
            k_slope: 0.0,
            gravity: Vec3::NEG_Y,
            dt: None,
            h_max: None,
            h_max_edges: 0.75,
            h_min_fraction: 0.4,
            swallow_tail_angle: std::f32::consts::FRAC_PI_2,
            initial_samples: 8,
            burn_time: 5.0,
            seed: 0,
        }
    }
}

/// Why a fire simulation call was rejected.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FireError {
    /// A point, vertex or face was invalid.
    #[error(transparent)]
    Query(#[from] QueryError),
    /// A settings value is out of range.
    #[error("invalid setting {name}: {value}")]
    InvalidSetting {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f32,
    },
    /// A fuel list of the wrong length.
    #[error("fuel has {got} values, the surface has {expected} vertices")]
    FuelLength {
        /// Vertices expected.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A fuel brush with a negative or non-finite fuel or radius, or a non-finite place.
    #[error(
        "fuel brush at {center} radius {radius} fuel {fuel} (need finite, radius and fuel >= 0)"
    )]
    InvalidFuelBrush {
        /// Its centre.
        center: Vec3,
        /// Its radius.
        radius: f32,
        /// The fuel it paints.
        fuel: f32,
    },
    /// A negative or non-finite fuel value.
    #[error("fuel of vertex {vertex} is {value} (need finite and >= 0)")]
    InvalidFuel {
        /// The vertex.
        vertex: usize,
        /// Its value.
        value: f32,
    },
}

/// Rejects settings [`FireSim::new`](super::FireSim::new) cannot run with.
pub(crate) fn check_settings(settings: &FireSimSettings) -> Result<(), FireError> {
    let check = |name: &'static str, value: f32, ok: bool| {
        if ok && value.is_finite() {
            Ok(())
        } else {
            Err(FireError::InvalidSetting { name, value })
        }
    };
    settings.speed_law().validate()?;
    check(
        "h_min_fraction",
        settings.h_min_fraction,
        settings.h_min_fraction > 0.0 && settings.h_min_fraction < 0.5,
    )?;
    check(
        "swallow_tail_angle",
        settings.swallow_tail_angle,
        settings.swallow_tail_angle > 0.0,
    )?;
    check("burn_time", settings.burn_time, settings.burn_time >= 0.0)?;
    check(
        "initial_samples",
        settings.initial_samples as f32,
        settings.initial_samples >= 3,
    )?;
    if let Some(h) = settings.h_max {
        check("h_max", h, h > 0.0)?;
    }
    check(
        "h_max_edges",
        settings.h_max_edges,
        settings.h_max_edges > 0.0,
    )?;
    if let Some(dt) = settings.dt {
        check_dt(dt)?;
    }
    Ok(())
}

/// Rejects a fixed step that is not finite and positive.
pub(crate) fn check_dt(dt: f32) -> Result<(), FireError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(FireError::InvalidSetting {
            name: "dt",
            value: dt,
        })
    }
}
