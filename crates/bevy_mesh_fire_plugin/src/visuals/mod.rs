//! Burn visuals (`PostUpdate`, [`crate::FireSystems::Writeback`]): burnt ground in the
//! meshes' vertex colours. [`paint`] computes the colours (also on background step
//! tasks), [`plugin`] writes them into the meshes.

pub(crate) mod colors;
pub(crate) mod paint;
pub(crate) mod plugin;

pub(crate) use colors::BurnColors;
pub(crate) use paint::{BurnPalette, paint_burn};
pub(crate) use plugin::FireVisualsPlugin;
