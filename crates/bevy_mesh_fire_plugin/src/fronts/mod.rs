//! Fronts: the fire lines spreading over each surface. [`stages`] runs the core's front
//! stages on every burning body, [`lighting`] starts and puts out fronts from gameplay,
//! [`igniters`] are the things that start them, [`entities`] mirrors each live front as a
//! child entity ([`FireFront`]), and [`plugin`] schedules them.

pub(crate) mod cadence;
pub(crate) mod entities;
pub(crate) mod igniters;
pub(crate) mod lighting;
pub(crate) mod plugin;
pub(crate) mod stages;

pub(crate) use cadence::FrontCadence;
pub use entities::FireFront;
pub(crate) use entities::spawn_front;
pub use igniters::Igniter;
pub(crate) use lighting::{Lit, announce_lit, light};
pub(crate) use plugin::FireFrontsPlugin;
pub(crate) use stages::{FrontsClock, FrontsStepping};
