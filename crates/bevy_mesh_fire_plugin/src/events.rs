//! Gameplay events: what lights, puts out and resets fires ([`Ignite`], [`Extinguish`], [`ResetFire`]) and what the
//! plugin reports ([`FireStarted`], [`FireJumped`], [`FullyBurnt`], [`FireOut`]).
//!
//! All are observer events: trigger them with `commands.trigger(..)`, watch them with
//! `app.add_observer(|e: On<FullyBurnt>| ..)` or `entity.observe(..)`. The four the plugin
//! reports are also messages, for systems that would rather read them in their own time:
//! `fn ash(mut burnt: MessageReader<FullyBurnt>) { for e in burnt.read() { .. } }`.

use bevy::prelude::*;

/// Where on a [`crate::Flammable`] entity to light a fire.
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Clone, Debug, PartialEq)]
pub enum IgnitionPoint {
    /// A world-space point, projected to the closest point of the entity's surface.
    World(Vec3),
    /// A point of mesh triangle `triangle` (index into the mesh's index list / 3) with
    /// `barycentric` weights of its three corners in index order — exactly what Bevy's
    /// mesh picking reports (`RayMeshHit::triangle_index`, `barycentric_coords`).
    Surface {
        /// Triangle index.
        triangle: usize,
        /// Weights of the triangle's corners (normalised if they do not sum to 1).
        barycentric: Vec3,
    },
    /// A mesh vertex (index into the mesh's vertex attributes); samples spread over its fan.
    Vertex(u32),
}

/// Lights a fire on `entity` (an entity event). Ignored with a warning when the entity is
/// not flammable or the point is off its mesh; queued until the surface is built when it
/// is not yet.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::{Ignite, IgnitionPoint};
///
/// fn fireball_hit(mut commands: Commands, target: Entity, at: Vec3) {
///     commands.trigger(Ignite { entity: target, at: IgnitionPoint::World(at) });
/// }
/// # let _ = fireball_hit;
/// ```
#[derive(EntityEvent, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Clone, Debug)]
pub struct Ignite {
    /// The flammable entity.
    pub entity: Entity,
    /// Where.
    pub at: IgnitionPoint,
}

/// Puts out fire within `radius` (world units) of `center` on every flammable entity: fronts
/// and flame particles there die, and the ground stays wet for
/// [`crate::FireSettings::wet_time`] seconds.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::Extinguish;
///
/// fn hose(mut commands: Commands) {
///     commands.trigger(Extinguish { center: Vec3::ZERO, radius: 2.0 });
/// }
/// # let _ = hose;
/// ```
#[derive(Event, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Clone, Debug)]
pub struct Extinguish {
    /// Centre, world space.
    pub center: Vec3,
    /// Radius, world units.
    pub radius: f32,
}

/// Sets the fuel of the ground within `radius` (world units) of `center` on every flammable
/// entity to `fuel`: 0 makes a firebreak, 1 is the default, more burns longer and brighter.
/// Ground already burning keeps its burn; fronts read the new fuel from their next step.
/// The authoring panel's fuel brush sends it; saves keep the painted fuel. Resetting an
/// entity's fire ([`ResetFire`]) or rebuilding its surface goes back to the fuel its
/// [`crate::Flammable`] gives.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::PaintFuel;
///
/// fn dig_firebreak(mut commands: Commands) {
///     commands.trigger(PaintFuel { center: Vec3::ZERO, radius: 1.0, fuel: 0.0 });
/// }
/// # let _ = dig_firebreak;
/// ```
#[derive(Event, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Clone, Debug)]
pub struct PaintFuel {
    /// Centre, world space.
    pub center: Vec3,
    /// Radius, world units.
    pub radius: f32,
    /// The fuel the ground gets (finite, at least 0).
    pub fuel: f32,
}

/// Starts the fire on `entity` over (an entity event): its ground unburnt, its fronts gone,
/// its burn colours cleared, as when its surface was first built (flame particles already
/// in the air fly on). For restarting a level or an authoring session. Entities whose
/// surface is not built yet are left as they are.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::ResetFire;
///
/// fn restart_level(mut commands: Commands, props: Query<Entity, With<bevy_mesh_fire_plugin::Flammable>>) {
///     for entity in &props {
///         commands.trigger(ResetFire { entity });
///     }
/// }
/// # let _ = restart_level;
/// ```
#[derive(EntityEvent, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Clone, Debug)]
pub struct ResetFire {
    /// The flammable entity.
    pub entity: Entity,
}

/// A front started on `entity`: by an [`Ignite`] (`remote: false`) or by a flame particle
/// (`remote: true`). `front` is its entity (a child of `entity` with a
/// [`crate::FireFront`]), despawned when the front dies.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::FireStarted;
///
/// App::new().add_observer(|e: On<FireStarted>| info!("front {} on {}", e.front_id, e.entity));
/// ```
#[derive(EntityEvent, Message, Reflect, Clone, Copy, Debug, PartialEq, Eq)]
#[reflect(Clone, Debug)]
pub struct FireStarted {
    /// The entity now burning there.
    pub entity: Entity,
    /// The front's id in the entity's fire (unique per entity).
    pub front_id: u32,
    /// The front's own entity.
    pub front: Entity,
    /// Whether a flame particle lit it.
    pub remote: bool,
    /// The [`crate::Igniter`] that lit it, if one did.
    pub igniter: Option<Entity>,
}

/// A flame from `from` lit `to` (two different entities); targets `to`.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::FireJumped;
///
/// App::new().add_observer(|e: On<FireJumped>| info!("{} lit {}", e.from, e.to));
/// ```
#[derive(EntityEvent, Message, Reflect, Clone, Copy, Debug, PartialEq, Eq)]
#[reflect(Clone, Debug)]
pub struct FireJumped {
    /// The entity whose flame it was.
    pub from: Entity,
    /// The entity it lit.
    #[event_target]
    pub to: Entity,
}

/// Every flammable vertex of `entity` has burnt (once per surface build).
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::FullyBurnt;
///
/// App::new().add_observer(|burnt: On<FullyBurnt>| info!("{} is ash", burnt.entity));
/// ```
#[derive(EntityEvent, Message, Reflect, Clone, Copy, Debug, PartialEq, Eq)]
#[reflect(Clone, Debug)]
pub struct FullyBurnt {
    /// The entity.
    pub entity: Entity,
}

/// The fire on `entity` went out: no live fronts, burning ground or flames of its own are
/// left ([`crate::Burning`] was just removed). Fires once per burning episode.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::FireOut;
///
/// App::new().add_observer(|out: On<FireOut>| info!("{} stopped burning", out.entity));
/// ```
#[derive(EntityEvent, Message, Reflect, Clone, Copy, Debug, PartialEq, Eq)]
#[reflect(Clone, Debug)]
pub struct FireOut {
    /// The entity.
    pub entity: Entity,
}

/// Sends an event the plugin reports both ways: to observers (`On<E>`) and as a message
/// (`MessageReader<E>`).
pub(crate) fn announce<E>(commands: &mut Commands, event: E)
where
    E: Message + Copy + for<'a> Event<Trigger<'a> = bevy::ecs::event::EntityTrigger>,
{
    commands.write_message(event);
    commands.trigger(event);
}
