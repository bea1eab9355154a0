//! [`FlameEmitter`]: the emission and look of one entity's flames (a torch and a haystack
//! burn differently), and how emitters map onto the core's flame styles.
//!
//! Particles stay in the one world-wide structure-of-arrays pool of
//! [`FireFlames`](crate::FireFlames) (tens of thousands live and die every tick: an entity
//! each would cost the ECS more than the whole simulation). Each particle carries its emitter's id (`origin`) and the index of its
//! style ([`mesh_fire::FlameStyle`]); emitters with equal settings share a style, and a
//! style no particle uses any more is reused for the next new look.

use bevy::prelude::*;
use mesh_fire::{
    Emission, FlameRamp, FlameSettings, FlameStyle, FlameStyleId, Flames, MAX_FLAME_STYLES,
};

/// The flames of one flammable entity: how many, how long they live, how large, how fast
/// they rise, their colours, their smoke, and whether they light other things. Required by
/// [`Flammable`](crate::Flammable) (every flammable entity has one); `None` fields take the
/// [`FireSettings`](crate::FireSettings) defaults. A change applies to the particles
/// emitted from then on; those alive keep the look they were born with.
///
/// This emits *flames*; what starts *fronts* on a surface is an [`Igniter`](crate::Igniter).
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::{FlameEmitter, Flammable};
///
/// // A haystack: dense, tall, smoky flames that live long.
/// let haystack = (Flammable::default(), FlameEmitter {
///     density: Some(12.0),
///     lifetime: Some(4.0),
///     smoke: 2.0,
///     ..default()
/// });
/// // A torch that sets nothing alight.
/// let torch = FlameEmitter { lights_fires: false, ..FlameEmitter::torch() };
/// # let _ = (haystack, torch);
/// ```
#[derive(Component, Reflect, Clone, Debug, PartialEq)]
#[reflect(Component, Default, Clone, Debug, PartialEq)]
pub struct FlameEmitter {
    /// Particles per burning vertex per second; `None`: the settings' `emission_rate`
    /// ([`FireSettings::flames`](crate::FireSettings::flames)).
    pub density: Option<f32>,
    /// Seconds a particle lives (cools from its first temperature to death); `None`: the
    /// lifetime the settings' `cooling` gives.
    pub lifetime: Option<f32>,
    /// Size of a new particle (world units); `None`: the settings' `initial_size`.
    pub size: Option<f32>,
    /// Upward acceleration of the hottest particles; `None`: the settings' `buoyancy`.
    pub buoyancy: Option<f32>,
    /// The colours a particle goes through as it cools, at temperatures 0, ¼, ½, ¾ and 1
    /// (cold smoke to the hottest core); `None`: wood fire ([`FlameRamp::FIRE`]).
    pub colors: Option<[Color; 5]>,
    /// Smoke its cooled particles make, relative to the renderer's smoke opacity (0: none).
    pub smoke: f32,
    /// Whether its hot particles light the flammable ground they touch (with
    /// [`FireSettings::remote_ignition`](crate::FireSettings::remote_ignition)).
    pub lights_fires: bool,
}

impl Default for FlameEmitter {
    fn default() -> Self {
        Self {
            density: None,
            lifetime: None,
            size: None,
            buoyancy: None,
            colors: None,
            smoke: 1.0,
            lights_fires: true,
        }
    }
}

impl FlameEmitter {
    /// A torch's flames: small, short-lived, bright yellow, little smoke.
    pub fn torch() -> Self {
        Self {
            density: Some(6.0),
            lifetime: Some(0.8),
            size: Some(0.03),
            buoyancy: Some(3.0),
            colors: Some([
                Color::linear_rgb(0.06, 0.05, 0.05),
                Color::linear_rgb(0.6, 0.12, 0.02),
                Color::linear_rgb(1.0, 0.45, 0.05),
                Color::linear_rgb(1.0, 0.8, 0.2),
                Color::linear_rgb(1.0, 1.0, 0.85),
            ]),
            smoke: 0.3,
            lights_fires: true,
        }
    }

    /// A gas flame's: blue, short-lived, smokeless.
    pub fn gas() -> Self {
        Self {
            lifetime: Some(0.4),
            colors: Some([
                Color::linear_rgb(0.02, 0.03, 0.08),
                Color::linear_rgb(0.03, 0.08, 0.5),
                Color::linear_rgb(0.05, 0.25, 1.0),
                Color::linear_rgb(0.3, 0.55, 1.0),
                Color::linear_rgb(0.7, 0.85, 1.0),
            ]),
            smoke: 0.0,
            ..default()
        }
    }

    /// How this emitter emits and the style of its particles, under the core flame settings
    /// the [`FireSettings`](crate::FireSettings) make.
    pub(crate) fn resolve(&self, flames: &FlameSettings) -> (Emission, FlameStyle) {
        let finite = |x: Option<f32>| x.filter(|v| v.is_finite());
        let emission = Emission {
            rate: finite(self.density).map_or(flames.emission_rate, |d| d.max(0.0)),
            size: finite(self.size).map_or(flames.initial_size, |s| s.max(0.0)),
            style: 0,
        };
        let default = FlameStyle::of(flames);
        let ramp = self.colors.map_or(default.ramp, |colors| {
            FlameRamp(colors.map(|c| c.to_linear().to_f32_array_no_alpha()))
        });
        let style = FlameStyle {
            cooling: finite(self.lifetime)
                .map_or(default.cooling, |l| flames.cooling_for_lifetime(l)),
            buoyancy: finite(self.buoyancy).unwrap_or(default.buoyancy),
            smoke: if self.smoke.is_finite() {
                self.smoke.max(0.0)
            } else {
                1.0
            },
            ramp: if ramp.is_finite() { ramp } else { default.ramp },
            lights_fires: self.lights_fires,
        };
        (emission, style)
    }
}

/// Which core style each look has, this tick.
#[derive(Clone, Debug, Default)]
pub(crate) struct StyleTable {
    /// Styles handed out since the table was last cleared of unused ones (by id).
    claimed: Vec<bool>,
    /// Whether the "table full" warning was given.
    warned: bool,
}

impl StyleTable {
    /// Starts a tick: no style is claimed yet.
    pub(crate) fn begin(&mut self) {
        self.claimed.iter_mut().for_each(|c| *c = false);
    }

    /// The id of a style equal to `style` in `flames`' table, put there if it is new (in a
    /// slot no living particle and no emitter this tick uses); style 0 when the table is full.
    pub(crate) fn id_for(&mut self, flames: &mut Flames, style: FlameStyle) -> FlameStyleId {
        let styles = flames.styles();
        if self.claimed.len() < styles.len() {
            self.claimed.resize(styles.len(), false);
        }
        if let Some(k) = styles.iter().position(|s| *s == style) {
            self.claimed[k] = true;
            return k as FlameStyleId;
        }
        // A new look: the first slot no particle wears and nobody claimed, or a new one.
        let mut worn = [false; MAX_FLAME_STYLES];
        for &k in &flames.particles().style {
            if let Some(w) = worn.get_mut(usize::from(k)) {
                *w = true;
            }
        }
        let free = (1..MAX_FLAME_STYLES)
            .find(|&k| !worn[k] && !self.claimed.get(k).copied().unwrap_or(false));
        let Some(k) = free else {
            if !self.warned {
                self.warned = true;
                warn!(
                    "bevy_mesh_fire: more than {MAX_FLAME_STYLES} different flame looks at once; \
                     the extra ones burn in the default look"
                );
            }
            return 0;
        };
        let id = k as FlameStyleId;
        if flames.set_style(id, style).is_err() {
            return 0;
        }
        if self.claimed.len() <= k {
            self.claimed.resize(k + 1, false);
        }
        self.claimed[k] = true;
        id
    }
}
