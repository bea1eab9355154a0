//! The fire's own clock, [`Time<Fire>`]: what the fronts, the flames and the wind run on.
//!
//! The fire systems run once per run of the schedule the game picked
//! ([`MeshFirePlugin::new`](crate::MeshFirePlugin::new), `FixedUpdate` by default), at
//! whatever rate the game set for it; the plugin never touches `Time<Fixed>`. Each run, the
//! fire clock advances by that schedule's own `Time` delta (the fixed timestep in
//! `FixedUpdate`, the frame's virtual delta in `Update`) times its relative speed, or not at
//! all while paused: pausing freezes fronts, flames and wind gusts; a speed of 2 burns twice
//! as fast. Saves ([`crate::FireSave`]) hold the clock, so a loaded game feels the same gusts.
//!
//! Fronts advance in steps of whole runs, as many as keep a step within the core's accuracy
//! rule (a sample moves at most half a spacing) and
//! [`FireSettings::max_front_step`](crate::FireSettings::max_front_step); when one run is
//! longer than the rule allows (a slow frame in `Update`, a fast time scale), the fronts
//! substep inside it ([`FireSettings::front_substeps`](crate::FireSettings::front_substeps)).
//! In a fixed schedule the fire is deterministic; in `Update` it follows the frame times.

use std::time::Duration;

use bevy::prelude::*;

/// The context of [`Time<Fire>`]: whether the fire clock is paused and how fast it runs
/// relative to the schedule the fire runs in.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::{Fire, FireTime};
///
/// fn slow_motion(mut fire: ResMut<Time<Fire>>, keys: Res<ButtonInput<KeyCode>>) {
///     if keys.just_pressed(KeyCode::KeyP) {
///         if fire.is_paused() { fire.unpause() } else { fire.pause() }
///     }
///     if keys.just_pressed(KeyCode::KeyS) {
///         fire.set_relative_speed(0.25);
///     }
/// }
/// # let _ = slow_motion;
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Clone, Debug, Default)]
pub struct Fire {
    paused: bool,
    relative_speed: f64,
}

impl Default for Fire {
    fn default() -> Self {
        Self {
            paused: false,
            relative_speed: 1.0,
        }
    }
}

/// Controls of [`Time<Fire>`] (pause, relative speed), as avian's `PhysicsTime` is for its
/// clock.
pub trait FireTime {
    /// Stops the fire clock: fronts, flames and wind stand still until [`FireTime::unpause`].
    fn pause(&mut self);
    /// Lets the fire clock run again.
    fn unpause(&mut self);
    /// Whether the fire clock is paused.
    fn is_paused(&self) -> bool;
    /// How many fire seconds pass per second of the schedule the fire runs in.
    fn relative_speed(&self) -> f64;
    /// Sets [`FireTime::relative_speed`] (2: twice as fast). A negative or non-finite
    /// value is ignored (a warning says so): the fire cannot run backwards.
    fn set_relative_speed(&mut self, ratio: f64);
}

impl FireTime for Time<Fire> {
    fn pause(&mut self) {
        self.context_mut().paused = true;
    }

    fn unpause(&mut self) {
        self.context_mut().paused = false;
    }

    fn is_paused(&self) -> bool {
        self.context().paused
    }

    fn relative_speed(&self) -> f64 {
        self.context().relative_speed
    }

    fn set_relative_speed(&mut self, ratio: f64) {
        if ratio.is_finite() && ratio >= 0.0 {
            self.context_mut().relative_speed = ratio;
        } else {
            warn!("bevy_mesh_fire: fire clock speed {ratio} ignored (need finite and >= 0)");
        }
    }
}

/// First system of the fire schedule: the fire clock advances by the schedule's delta
/// times its speed (nothing while paused).
pub(crate) fn advance_fire_clock(time: Res<Time>, mut fire: ResMut<Time<Fire>>) {
    let Fire {
        paused,
        relative_speed,
    } = *fire.context();
    let delta = if paused {
        Duration::ZERO
    } else {
        time.delta().mul_f64(relative_speed)
    };
    fire.advance_by(delta);
}

/// Whether the fire stages run this time: the fire clock moved (not paused), and something
/// burns or flames fly. A world of idle props costs the clock's advance and this test.
pub(crate) fn fire_runs(
    fire: Res<Time<Fire>>,
    burning: Query<(), With<crate::Burning>>,
    flames: Res<crate::FireFlames>,
) -> bool {
    !fire.delta().is_zero() && (!burning.is_empty() || !flames.particles().position.is_empty())
}

/// Puts the fire clock at `elapsed` (a loaded save), keeping its pause and speed.
#[cfg(feature = "serialize")]
pub(crate) fn set_fire_clock(fire: &mut Time<Fire>, elapsed: Duration) {
    let mut restored = Time::new_with(*fire.context());
    restored.advance_to(elapsed);
    *fire = restored;
}
