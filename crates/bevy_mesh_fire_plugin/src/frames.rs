//! Local ↔ world: fronts live in each mesh's local frame, wind, gravity and particles in
//! world space.

use bevy::prelude::*;

use crate::surfaces::FireBody;

/// Rigid local → world of an entity (scale is kept: fronts are in mesh units).
pub(crate) fn to_world(at: &GlobalTransform) -> bevy::math::Affine3A {
    at.affine()
}

/// A body with what [`placement`] needs.
pub(crate) type Placed = (
    &'static mut FireBody,
    &'static Transform,
    &'static GlobalTransform,
    Option<&'static ChildOf>,
);

/// Local → world now, for gameplay events: a root entity's `Transform` is its placement
/// even before transform propagation has run (an entity spawned and lit in one frame);
/// children use their `GlobalTransform`.
pub(crate) fn placement(
    transform: &Transform,
    global: &GlobalTransform,
    parent: Option<&ChildOf>,
) -> bevy::math::Affine3A {
    match parent {
        None => transform.compute_affine(),
        Some(_) => global.affine(),
    }
}
