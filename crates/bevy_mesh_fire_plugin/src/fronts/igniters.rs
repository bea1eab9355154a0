//! Igniters: things that start fronts — a torch, a lava pool, a burning projectile, a spell
//! area. (Not to be confused with flame emitters: an igniter lights surfaces, flames rise
//! from burning ground.)
//!
//! Every run of the fire schedule ([`crate::FireStepSystems::Igniters`], while the fire clock
//! moves), each active [`Igniter`] lights every flammable surface within its radius at the
//! surface point closest to it (read from the surface's closest-point grid), once per
//! region: not again within [`Igniter::spacing`] of a point it lit on that surface before.
//! So a torch held still lights one front, and a torch dragged along a log lights a trail
//! of them.

use bevy::prelude::*;

use crate::Fire;
use crate::events::IgnitionPoint;
use crate::frames::{Placed, placement};
use crate::fronts::{Lit, light};
use crate::surfaces::FlameGrid;

/// Lights flammable surfaces within `radius` of the entity's position (module docs).
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::prelude::*;
///
/// fn spawn_torch(mut commands: Commands) {
///     commands.spawn((Igniter::new(0.2), Transform::from_xyz(0.0, 1.0, 0.0)));
/// }
/// # App::new().add_systems(Startup, spawn_torch);
/// ```
#[derive(Component, Reflect, Clone, Debug)]
#[reflect(Component, Clone, Debug)]
#[require(Transform)]
pub struct Igniter {
    /// How close to a surface it lights it, world units.
    pub radius: f32,
    /// The least distance between two points it lights on one surface, world units.
    pub spacing: f32,
    /// Whether it lights anything now (a torch put out, a spell that ended).
    pub active: bool,
    /// Points it lit, per surface entity, in that surface's frame.
    #[reflect(ignore)]
    lit: Vec<(Entity, Vec3)>,
}

impl Igniter {
    /// An active igniter of `radius`, lighting a new front every `radius` along its path.
    pub fn new(radius: f32) -> Self {
        Self {
            radius,
            spacing: radius,
            active: true,
            lit: Vec::new(),
        }
    }

    /// Forgets where it has lit (it may light those places again).
    pub fn forget(&mut self) {
        self.lit.clear();
    }
}

impl Default for Igniter {
    fn default() -> Self {
        Self::new(0.25)
    }
}

/// Run condition: the fire clock moved this run (igniters light even when nothing burns).
pub(crate) fn fire_clock_moved(fire: Res<Time<Fire>>) -> bool {
    !fire.delta().is_zero()
}

/// `Igniters`: lights what each active igniter touches.
pub(crate) fn apply_igniters(
    mut commands: Commands,
    fire_time: Res<Time<Fire>>,
    mut igniters: Query<(Entity, &mut Igniter, &GlobalTransform)>,
    mut bodies: Query<(Entity, &FlameGrid, Placed)>,
) {
    let now = fire_time.elapsed_secs_f64();
    for (igniter_entity, mut igniter, at) in &mut igniters {
        let (radius, spacing) = (igniter.radius, igniter.spacing.max(0.0));
        if !igniter.active || !radius.is_finite() || radius <= 0.0 {
            continue;
        }
        let p = at.translation();
        for (entity, grid, (mut body, transform, global, parent)) in &mut bodies {
            let to_world = placement(transform, global, parent);
            let local = to_world.inverse().transform_point3(p);
            let Some(sample) = grid.grid.sample(local) else {
                continue;
            };
            let Ok(closest) = body.shared.surface.position(sample.closest) else {
                continue;
            };
            let world = to_world.transform_point3(closest);
            if world.distance(p) > radius {
                continue;
            }
            let near_earlier = igniter.lit.iter().any(|&(e, q)| {
                e == entity && to_world.transform_point3(q).distance(world) < spacing
            });
            // (A fire whose front step is away is not looked at: its state is in the step.
            // Lighting burnt ground there is a no-op when the step lands.)
            let burnt = || match body.sim.here() {
                Some(sim) if !body.sim.landing() => {
                    matches!(sim.is_burnt(sample.closest), Ok(true))
                }
                _ => false,
            };
            if near_earlier || burnt() {
                continue;
            }
            let point = IgnitionPoint::Surface {
                triangle: sample.closest.face as usize,
                barycentric: Vec3::from_array(sample.closest.bary),
            };
            match light(
                &mut commands,
                entity,
                &mut body,
                point,
                to_world,
                now,
                Some(igniter_entity),
            ) {
                Ok(Lit::Now | Lit::Later) => igniter.lit.push((entity, closest)),
                Ok(Lit::Nothing) => {}
                Err(e) => debug!("bevy_mesh_fire: igniter {igniter_entity} on {entity}: {e}"),
            }
        }
    }
}
