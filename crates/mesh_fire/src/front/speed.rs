//! The speed law (paper eq. 4, plus fuel): how fast the fire spreads in a direction.
//!
//! `v = max(0, 1 + k_wind d·w − k_slope d·g) · speed · fuel`, with `d` the unit direction
//! of spread, `w` the wind there and `g` gravity, all in the surface's frame. Front samples
//! move at it ([`crate::FireSim::advance_fronts`]) and the arrival relaxation
//! ([`crate::burn`]) estimates arrival times with it, so both see one law; as the wind goes
//! to zero a windy fire tends to the calm one.

use glam::Vec3;

/// The coefficients of the speed law, copied out of the settings for the hot loops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SpeedLaw {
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

    /// Whether the speed depends on the direction at all (no wind coupling, no slope): then
    /// [`SpeedLaw::at`] is `speed · fuel` everywhere.
    #[inline]
    pub fn is_isotropic(&self) -> bool {
        self.k_slope == 0.0 && self.k_wind == 0.0
    }
}
