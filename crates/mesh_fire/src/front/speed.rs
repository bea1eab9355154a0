//! The speed law (paper eq. 4, plus fuel): how fast the fire spreads in a direction.
//!
//! `v = max(0, 1 + k_wind d·w − k_slope d·g) · speed · fuel`, with `d` the unit direction
//! of spread, `w` the wind there and `g` gravity, all in the surface's frame. Front samples
//! move at it ([`crate::FireSim::advance_fronts`]) and the arrival relaxation
//! ([`crate::burn`]) estimates arrival times with it, so both see one law; as the wind goes
//! to zero a windy fire tends to the calm one.

use glam::Vec3;

use crate::sim::FireError;

/// The coefficients of the speed law ([`crate::FireSim::speed_law`] gives the one in force).
///
/// ```
/// use glam::Vec3;
/// use mesh_fire::SpeedLaw;
///
/// let law = SpeedLaw { speed: 2.0, k_wind: 0.5, k_slope: 0.0, gravity: Vec3::NEG_Y };
/// let wind = Vec3::new(1.0, 0.0, 0.0);
/// assert_eq!(law.at(Vec3::X, wind, 1.0), 3.0); // downwind: 1 + 0.5
/// assert_eq!(law.at(-Vec3::X, wind, 1.0), 1.0); // upwind: 1 - 0.5
/// assert_eq!(law.at(Vec3::Z, wind, 0.5), 1.0); // across, on half fuel
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedLaw {
    /// Base speed (mesh units per second).
    pub speed: f32,
    /// Wind coupling.
    pub k_wind: f32,
    /// Slope coupling.
    pub k_slope: f32,
    /// Gravity in the surface's frame.
    pub gravity: Vec3,
}

impl SpeedLaw {
    /// Speed of spread along unit direction `d`, in wind `w`, on ground of fuel `fuel`.
    #[inline(always)]
    pub fn at(&self, d: Vec3, w: Vec3, fuel: f32) -> f32 {
        (1.0 + self.k_wind * d.dot(w) - self.k_slope * d.dot(self.gravity)).max(0.0)
            * self.speed
            * fuel
    }

    /// The fixed step at which a sample at base speed moves half of the largest spacing
    /// `h_max` (less on slopes, where climbing fronts are faster): `0.5 · h_max / (speed ·
    /// (1 + |k_slope| · |gravity|))`. A sample then crosses about half a spacing a step, the
    /// step the accuracy tests hold at ([`crate::FireSimSettings::dt`]` = None` picks it).
    ///
    /// ```
    /// # use glam::Vec3;
    /// # use mesh_fire::SpeedLaw;
    /// let law = SpeedLaw { speed: 2.0, k_wind: 0.5, k_slope: 0.0, gravity: Vec3::NEG_Y };
    /// assert_eq!(law.spacing_dt(0.1), 0.025);
    /// ```
    #[inline]
    pub fn spacing_dt(&self, h_max: f32) -> f32 {
        0.5 * h_max / (self.speed * (1.0 + self.k_slope.abs() * self.gravity.length()))
    }

    /// Rejects a law fronts cannot run with: a base speed that is not finite and positive,
    /// or a non-finite coupling or gravity.
    pub fn validate(&self) -> Result<(), FireError> {
        for (name, value, ok) in [
            ("speed", self.speed, self.speed > 0.0),
            ("k_wind", self.k_wind, true),
            ("k_slope", self.k_slope, true),
            ("gravity", self.gravity.length(), true),
        ] {
            if !(ok && value.is_finite()) {
                return Err(FireError::InvalidSetting { name, value });
            }
        }
        Ok(())
    }

    /// Whether the speed depends on the direction at all (no wind coupling, no slope): then
    /// [`SpeedLaw::at`] is `speed · fuel` everywhere.
    #[inline]
    pub fn is_isotropic(&self) -> bool {
        self.k_slope == 0.0 && self.k_wind == 0.0
    }
}
