//! [`FrontCadence`]: when an entity's fronts step, the front stages' own state.

use bevy::prelude::*;

/// When one flammable entity's fronts step (beside its `FireBody`; only the front stages
/// write it). Flames move every run of the fire schedule; fronts step once enough runs
/// have gathered for their sample spacing ([`crate::FireSettings::max_front_step`]), by
/// exactly the fire time those runs add up to (runs may differ in length).
#[derive(Component, Default)]
pub(crate) struct FrontCadence {
    /// Runs gathered since the fronts last stepped.
    pub front_ticks: u32,
    /// The fire seconds they add up to.
    pub front_secs: f64,
    /// Whether the fronts step this run in the front stages (decided in `SampleWind`).
    pub steps_now: bool,
    /// Whether the fronts step this run in the background: launched at the end of the run.
    pub launch: bool,
    /// Runs the step launched gathered (the runs it may take to land).
    pub launch_runs: u32,
    /// Whether the fire's state moved this run (stepped in the stages, or a background
    /// step landed).
    pub advanced: bool,
    /// `FireBody::wakes` when the runs above were gathered: a body that slept since
    /// gathers afresh (the time it slept is not the fronts' to step).
    pub wakes_seen: u32,
}

impl FrontCadence {
    /// Runs and fire seconds gathered toward the next front step of a body woken `wakes`
    /// times: none when it woke since they were gathered.
    pub(crate) fn gathered(&self, wakes: u32) -> (u32, f64) {
        if self.wakes_seen == wakes {
            (self.front_ticks, self.front_secs)
        } else {
            (0, 0.0)
        }
    }

    /// Drops what was gathered before the body last woke (see [`FrontCadence::gathered`]).
    pub(crate) fn follow_wakes(&mut self, wakes: u32) {
        (self.front_ticks, self.front_secs) = self.gathered(wakes);
        self.wakes_seen = wakes;
    }
}
