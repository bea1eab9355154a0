//! Burn visuals (`PostUpdate`, [`crate::FireSystems::Writeback`]): burnt ground in the
//! meshes' vertex colours, or, for entities drawn with the renderer's `BurnMaterial`
//! ([`ShadedBurn`]), nothing here: the material shows the burn. [`paint`] computes the
//! colours or the material's records (also in background front steps), [`plugin`] writes
//! the colours into the meshes.

pub(crate) mod colors;
pub(crate) mod paint;
pub(crate) mod plugin;

pub(crate) use colors::{BurnColors, ShadedBurn};
#[cfg(feature = "render")]
pub(crate) use paint::burn_records;
pub(crate) use paint::{BurnPaint, BurnPalette};
pub(crate) use plugin::FireVisualsPlugin;
#[cfg(feature = "render")]
pub(crate) use plugin::sync_burn_colors;
