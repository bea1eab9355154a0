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

/// A world-space ball (`center`, `radius`: an extinguish, a fuel brush) in the frame of a
/// body placed by `to_world`, or `None` when it misses the body's bounds: surfaces out of
/// reach are left alone (a spray near one prop lands no other's step). A scaled body
/// takes the radius at its smallest scale, so the ball covers at least what it covers in
/// the world.
pub(crate) fn ball_in_reach(
    body: &FireBody,
    to_world: bevy::math::Affine3A,
    center: Vec3,
    radius: f32,
) -> Option<(Vec3, f32)> {
    let (scale, _, _) = to_world.to_scale_rotation_translation();
    let local = to_world.inverse().transform_point3(center);
    let local_radius = radius / scale.min_element().max(f32::MIN_POSITIVE);
    let [lo, hi] = body.shared.surface.bounds();
    (local.clamp(lo, hi).distance(local) <= local_radius).then_some((local, local_radius))
}
