//! Flame styles: how the particles of one emitter move and look. A torch's flames are
//! small, short-lived and yellow; a haystack's tall, slow to cool and smoky.
//!
//! Every particle carries the index of its style ([`FlameParticles::style`](super::FlameParticles::style)),
//! into a small table the [`Flames`](super::Flames) system keeps (at most
//! [`MAX_FLAME_STYLES`]; style 0 is the one [`FlameSettings`] describe). Motion reads the
//! per-step constants of each style from a table computed once per step, so a style costs
//! one index per particle, not a copy of its parameters. How often and how large a source
//! emits ([`Emission`]) is per source and needs no table: it matters only at birth.

use super::FlameSettings;

/// Index of a [`FlameStyle`] in a [`Flames`](super::Flames) system's table.
pub type FlameStyleId = u16;

/// Most styles one [`Flames`](super::Flames) system holds (the renderer keeps a table of
/// this many looks).
pub const MAX_FLAME_STYLES: usize = 64;

/// The colours a flame goes through as it cools: linear RGB at temperatures 0, ¼, ½, ¾ and
/// 1 (cold smoke to the hottest core), linearly interpolated between.
///
/// ```
/// use mesh_fire::FlameRamp;
/// let hot = FlameRamp::FIRE.colour(1.0);
/// assert_eq!(hot, [1.0, 0.95, 0.7]);
/// let half = FlameRamp::FIRE.colour(0.375); // between dark red and orange-red
/// assert!((half[0] - 0.7).abs() < 1e-6);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FlameRamp(pub [[f32; 3]; 5]);

impl FlameRamp {
    /// Wood fire: smoke, dark red, orange-red, orange, white-yellow.
    pub const FIRE: Self = Self([
        [0.08, 0.07, 0.07],
        [0.45, 0.05, 0.02],
        [0.95, 0.25, 0.03],
        [1.0, 0.6, 0.1],
        [1.0, 0.95, 0.7],
    ]);

    /// The colour at temperature `t` (clamped to [0, 1]; a non-finite one is cold).
    pub fn colour(&self, t: f32) -> [f32; 3] {
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let x = t * 4.0;
        let k = (x as usize).min(3);
        let (c0, c1, f) = (self.0[k], self.0[k + 1], x - k as f32);
        std::array::from_fn(|i| c0[i] + (c1[i] - c0[i]) * f)
    }

    /// Whether every colour is finite.
    pub fn is_finite(&self) -> bool {
        self.0.iter().flatten().all(|c| c.is_finite())
    }
}

impl Default for FlameRamp {
    fn default() -> Self {
        Self::FIRE
    }
}

/// How the particles of one style move and look (see the module docs). Style 0 of a
/// [`Flames`](super::Flames) system is always [`FlameStyle::of`] its settings.
///
/// ```
/// use mesh_fire::{FlameSettings, FlameStyle};
/// let settings = FlameSettings::default();
/// // A torch: flames that die in half a second.
/// let torch = FlameStyle { cooling: settings.cooling_for_lifetime(0.5), ..FlameStyle::of(&settings) };
/// assert!((settings.lifetime(torch.cooling) - 0.5).abs() < 1e-6);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FlameStyle {
    /// Exponential cooling rate (per second): how long the flames live
    /// ([`FlameSettings::cooling_for_lifetime`]).
    pub cooling: f32,
    /// Upward acceleration per unit temperature.
    pub buoyancy: f32,
    /// How much smoke its cooled particles make, relative to the renderer's smoke opacity
    /// (0: none; not part of the motion).
    pub smoke: f32,
    /// The colours its particles take as they cool (for renderers; not part of the motion).
    pub ramp: FlameRamp,
    /// Whether its hot particles light the unburnt ground they touch.
    pub lights_fires: bool,
}

impl FlameStyle {
    /// The style `settings` describe (style 0).
    pub fn of(settings: &FlameSettings) -> Self {
        Self {
            cooling: settings.cooling,
            buoyancy: settings.buoyancy,
            smoke: 1.0,
            ramp: FlameRamp::FIRE,
            lights_fires: true,
        }
    }

    /// Whether every number is finite (what a style table accepts).
    pub fn is_finite(&self) -> bool {
        self.cooling.is_finite()
            && self.buoyancy.is_finite()
            && self.smoke.is_finite()
            && self.ramp.is_finite()
    }
}

impl Default for FlameStyle {
    fn default() -> Self {
        Self::of(&FlameSettings::default())
    }
}

/// How one source emits: particles per burning vertex per second, their first size, and
/// their style.
///
/// ```
/// use mesh_fire::{Emission, FlameSettings};
/// let settings = FlameSettings::default();
/// let haystack = Emission { rate: 3.0 * settings.emission_rate, ..Emission::of(&settings) };
/// assert_eq!(haystack.style, 0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Emission {
    /// Particles per burning vertex per second.
    pub rate: f32,
    /// Size of a new particle.
    pub size: f32,
    /// The style its particles move and look in.
    pub style: FlameStyleId,
}

impl Emission {
    /// What `settings` describe: their rate and size, style 0.
    pub fn of(settings: &FlameSettings) -> Self {
        Self {
            rate: settings.emission_rate,
            size: settings.initial_size,
            style: 0,
        }
    }
}

impl FlameSettings {
    /// The cooling rate with which a new particle lives `seconds` (cools from
    /// `initial_temperature` to `death_temperature`); the default cooling for a zero,
    /// negative or non-finite lifetime.
    pub fn cooling_for_lifetime(&self, seconds: f32) -> f32 {
        let span = (self.initial_temperature / self.death_temperature).ln();
        let cooling = span / seconds;
        if seconds > 0.0 && cooling.is_finite() && cooling > 0.0 {
            cooling
        } else {
            FlameSettings::default().cooling
        }
    }

    /// How long a new particle lives at `cooling` (seconds; infinite without cooling).
    pub fn lifetime(&self, cooling: f32) -> f32 {
        (self.initial_temperature / self.death_temperature).ln() / cooling
    }
}

/// A style's motion constants for one step of `dt`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct StyleMotion {
    /// Temperature factor per step.
    #[cfg_attr(feature = "serde", serde(with = "crate::snapshot::nonfinite::scalar"))]
    pub(crate) cool: f32,
    /// Upward acceleration per unit temperature.
    #[cfg_attr(feature = "serde", serde(with = "crate::snapshot::nonfinite::scalar"))]
    pub(crate) buoyancy: f32,
    pub(crate) lights_fires: bool,
}

impl StyleMotion {
    pub(crate) fn new(style: &FlameStyle, dt: f32) -> Self {
        Self {
            cool: (-style.cooling * dt).exp(),
            buoyancy: style.buoyancy,
            lights_fires: style.lights_fires,
        }
    }
}

/// Errors of [`Flames::set_style`](super::Flames::set_style).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FlameStyleError {
    /// Style 0 follows the settings ([`Flames::set_settings`](super::Flames::set_settings)).
    #[error("flame style 0 is the settings' own; change the settings instead")]
    Reserved,
    /// Past [`MAX_FLAME_STYLES`].
    #[error("flame style {0} is past the last one ({MAX_FLAME_STYLES} styles)")]
    OutOfRange(FlameStyleId),
    /// A number is NaN or infinite.
    #[error("flame style has a non-finite value")]
    NonFinite,
}
