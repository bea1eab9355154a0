//! Surfaces (`PreUpdate`, [`crate::FireSystems::Prepare`]): what a flammable entity's fire
//! stands on. [`body`] is the per-entity state, [`build`] reads a mesh into a surface and
//! its closest-point grid, [`plugin`] finds new and changed entities and installs their fire.

pub(crate) mod body;
pub(crate) mod build;
pub(crate) mod plugin;

pub(crate) use body::*;
pub(crate) use plugin::FireSurfacesPlugin;
