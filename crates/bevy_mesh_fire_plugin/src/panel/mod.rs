//! The authoring panel (feature `egui`): a window to design a fire at interactive rates.
//!
//! [`MeshFireEguiPlugin`] draws it with bevy_egui in `EguiPrimaryContextPass`; the game adds
//! `bevy_egui::EguiPlugin` itself (a warning says so when it is missing). Its sections, a
//! file each:
//! - **time** (`time_controls.rs`): pause, one step, the fire clock's speed;
//! - **settings** (`settings_editor.rs`): the live [`crate::FireSettings`] (spread, burn time,
//!   flames, remote ignition) and the [`crate::Wind`] (direction, strength, turbulence,
//!   gusts);
//! - **what burns** (`bodies.rs`): every flammable entity with its surface status (and why it
//!   failed), burnt fraction, fronts, samples and particles; ignite, put out or reset it;
//! - **brush** (`brush.rs`, with `picking`): clicks on flammable meshes ignite or put out
//!   fire there;
//! - **statistics** (`stats.rs`): the particle pool's use and drops, and the burnt fraction
//!   over fire time as a small plot;
//! - **quick save** (`quick_save.rs`, with `serialize`): one `FireSave` in memory;
//! - **view** (with `debug`): the debug view's fronts, wind arrows and distance slices.
//!
//! Every edit goes through the same resources, events and components a game uses, and a
//! resource is written only when a value really changed, so an open panel costs the fire
//! nothing. Games that have their own egui windows draw the panel's contents into one of
//! them with [`FirePanel::ui`].

mod bodies;
#[cfg(feature = "picking")]
mod brush;
mod plugin;
#[cfg(feature = "serialize")]
mod quick_save;
mod settings_editor;
mod stats;
mod time_controls;

pub use plugin::{Brush, FirePanel, FirePanelState, MeshFireEguiPlugin};
