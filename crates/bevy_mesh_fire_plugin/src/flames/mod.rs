//! Flames: particles rising from burning ground (paper §3.6) and lighting what they touch
//! (§3.7). [`pool`] is the world-wide particle pool ([`FireFlames`]), [`emitter`] each
//! entity's look ([`FlameEmitter`]), [`stages`] moves and emits them, [`remote_ignition`]
//! lights surfaces they touch, and [`plugin`] schedules them.

pub(crate) mod emitter;
pub(crate) mod plugin;
pub(crate) mod pool;
pub(crate) mod remote_ignition;
pub(crate) mod stages;

pub use emitter::FlameEmitter;
pub(crate) use emitter::StyleTable;
pub(crate) use plugin::FireFlamesPlugin;
pub use pool::FireFlames;
pub(crate) use pool::flame_settings;
