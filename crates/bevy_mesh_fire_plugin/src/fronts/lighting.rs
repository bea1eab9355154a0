//! Starting and stopping fronts from gameplay: the [`crate::Ignite`] and
//! [`crate::Extinguish`] observers, and [`light`], which igniters, clicks and remote
//! ignition share.

use bevy::prelude::*;
use mesh_fire::{Ignition, IgnitionSite, SurfacePoint};

use crate::Fire;
use crate::components::{Burning, Flammable};
use crate::events::announce;
use crate::events::{FireStarted, Ignite, IgnitionPoint};
use crate::frames::{Placed, placement};
use crate::fronts;
use crate::surfaces::{FireBody, PendingIgnitions};

/// Where `at` (placed by `to_world`) is on a body's surface.
fn ignition_site(
    body: &FireBody,
    at: IgnitionPoint,
    to_world: bevy::math::Affine3A,
) -> Result<IgnitionSite, String> {
    Ok(match at {
        IgnitionPoint::World(p) => {
            if !p.is_finite() {
                return Err(format!("ignition point {p} is not finite"));
            }
            IgnitionSite::Point(to_world.inverse().transform_point3(p))
        }
        IgnitionPoint::Surface {
            triangle,
            barycentric,
        } => {
            let sum = barycentric.x + barycentric.y + barycentric.z;
            if !(sum.is_finite() && sum > 0.0) || barycentric.min_element() < 0.0 {
                return Err(format!(
                    "barycentric {barycentric} is not a point of a triangle"
                ));
            }
            let face = u32::try_from(triangle)
                .map_err(|_| format!("triangle {triangle} is out of range"))?;
            IgnitionSite::Surface(SurfacePoint::new(face, (barycentric / sum).to_array()))
        }
        IgnitionPoint::Vertex(v) => {
            let w = body
                .shared
                .surface
                .input_vertex_to_vertex(v)
                .ok_or_else(|| format!("vertex {v} is out of range"))?;
            IgnitionSite::Vertex(w)
        }
    })
}

/// [`Ignite`] observer.
pub(crate) fn on_ignite(
    ignite: On<Ignite>,
    mut commands: Commands,
    fire_time: Res<Time<Fire>>,
    mut bodies: Query<Placed>,
    flammable: Query<(), With<Flammable>>,
    mut pending: Query<&mut PendingIgnitions>,
) {
    let entity = ignite.entity;
    let Ok((mut body, transform, global, parent)) = bodies.get_mut(entity) else {
        if flammable.contains(entity) {
            // Not built yet: light it once it is.
            match pending.get_mut(entity) {
                Ok(mut p) => p.0.push(ignite.at),
                Err(_) => {
                    commands
                        .entity(entity)
                        .insert(PendingIgnitions(vec![ignite.at]));
                }
            }
        } else {
            warn!("bevy_mesh_fire: Ignite on {entity}, which is not Flammable: ignored");
        }
        return;
    };
    let to_world = placement(transform, global, parent);
    let now = fire_time.elapsed_secs_f64();
    match light(
        &mut commands,
        entity,
        &mut body,
        ignite.at,
        to_world,
        now,
        None,
    ) {
        Ok(Lit::Now | Lit::Later) => {}
        Ok(Lit::Nothing) => debug!(
            "bevy_mesh_fire: Ignite on {entity} at {:?}: nothing left to burn there",
            ignite.at
        ),
        Err(e) => warn!("bevy_mesh_fire: Ignite on {entity} ignored: {e}"),
    }
}

/// What [`light`] did.
pub(crate) enum Lit {
    /// A front started ([`FireStarted`] sent).
    Now,
    /// The body's front step is away: the ignition applies when it lands
    /// ([`crate::background`]), and [`FireStarted`] comes then.
    Later,
    /// The ground there cannot burn (already burnt, no fuel).
    Nothing,
}

/// Lights a built body at `at` (placed by `to_world`) on the fire clock `now`: wakes it,
/// marks it [`Burning`], spawns the front's entity and sends [`FireStarted`] (naming
/// `igniter` when an [`crate::Igniter`] lit it).
pub(crate) fn light(
    commands: &mut Commands,
    entity: Entity,
    body: &mut FireBody,
    at: IgnitionPoint,
    to_world: bevy::math::Affine3A,
    now: f64,
    igniter: Option<Entity>,
) -> Result<Lit, String> {
    let site = ignition_site(body, at, to_world)?;
    if body.sim.landing() {
        body.sim.defer_ignite(site, igniter);
        body.touch();
        return Ok(Lit::Later);
    }
    body.wake(now);
    let lit = body.sim.get().ignite(site).map_err(|e| e.to_string());
    if !matches!(lit, Ok(Ignition::Started(_))) {
        body.sleep(now);
    }
    let Ignition::Started(front_id) = lit? else {
        return Ok(Lit::Nothing);
    };
    body.touch();
    if !body.burning {
        body.burning = true;
        commands.entity(entity).insert(Burning);
    }
    let started_at = body.sim.get().time();
    announce_lit(commands, entity, front_id, started_at, igniter);
    Ok(Lit::Now)
}

/// Spawns the entity of a front gameplay lit on `entity` (at fire time `at`) and sends
/// [`FireStarted`].
pub(crate) fn announce_lit(
    commands: &mut Commands,
    entity: Entity,
    front_id: mesh_fire::FrontId,
    at: f32,
    igniter: Option<Entity>,
) {
    let front = fronts::spawn_front(commands, entity, front_id, false, at);
    announce(
        commands,
        FireStarted {
            entity,
            front_id,
            front,
            remote: false,
            igniter,
        },
    );
}
