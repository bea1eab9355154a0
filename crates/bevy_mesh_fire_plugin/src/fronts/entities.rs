//! Fronts as entities: each live fire front is a child entity of its flammable entity with
//! a read-only [`FireFront`], spawned when the front starts ([`crate::FireStarted`] names
//! it) and despawned when it dies, so a game can hang a sound, a light or gameplay on a
//! front with an ordinary query. Its `Transform` sits at the front's centroid in the
//! parent's frame, so spatial audio and lights follow the fire line.
//!
//! Synced at the end of every run of the fire schedule ([`crate::FireStepSystems::RemoteIgnition`]):
//! the statistics once per front step, deaths every run (fronts are few; the samples stay
//! in the core's pool).

use bevy::prelude::*;
use mesh_fire::FrontView;

use super::cadence::FrontCadence;
use crate::surfaces::FireBody;

/// One live fire front on a flammable entity (a child entity of it): what it is and where.
/// The plugin writes it; games read it.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::prelude::*;
///
/// /// A crackle on every front, despawned with it.
/// #[derive(Component)]
/// struct Crackle;
///
/// fn crackle(new_fronts: Query<(Entity, &FireFront), Added<FireFront>>, mut commands: Commands) {
///     for (front, info) in &new_fronts {
///         info!("front {} started at {:?}", info.front_id(), info.centroid());
///         commands.entity(front).insert(Crackle);
///     }
/// }
/// # App::new().add_systems(Update, crackle);
/// ```
#[derive(Component, Reflect, Clone, Debug, PartialEq)]
#[reflect(Component, Clone, Debug, PartialEq)]
pub struct FireFront {
    pub(crate) front_id: u32,
    pub(crate) remote: bool,
    pub(crate) live_samples: u32,
    pub(crate) length: f32,
    pub(crate) centroid: Vec3,
    pub(crate) bounds: (Vec3, Vec3),
    pub(crate) started_at: f32,
}

impl FireFront {
    /// The front's id in its entity's fire ([`crate::FireStarted::front_id`]).
    pub fn front_id(&self) -> u32 {
        self.front_id
    }

    /// Whether a flame particle lit it (rather than an [`crate::Ignite`]). Fronts restored
    /// from a save count as not remote.
    pub fn remote(&self) -> bool {
        self.remote
    }

    /// Its live samples.
    pub fn live_samples(&self) -> u32 {
        self.live_samples
    }

    /// The length of its fire line, world units (the live stretches of it).
    pub fn length(&self) -> f32 {
        self.length
    }

    /// The mean position of its live samples, world space.
    pub fn centroid(&self) -> Vec3 {
        self.centroid
    }

    /// The smallest and largest corner of the box around its live samples, world space.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.bounds
    }

    /// When it was lit, on its entity's fire clock ([`crate::FireState::time`]).
    pub fn started_at(&self) -> f32 {
        self.started_at
    }
}

/// The front entity of each front id of a body's fire (`None`: not spawned yet, or dead).
#[derive(Component, Default)]
pub(crate) struct FrontEntities(Vec<Option<Entity>>);

/// Spawns the entity of a front that just started on `parent` and remembers it.
pub(crate) fn spawn_front(
    commands: &mut Commands,
    parent: Entity,
    front_id: u32,
    remote: bool,
    started_at: f32,
) -> Entity {
    let front = commands
        .spawn((
            Name::new(format!("Fire front {front_id}")),
            FireFront {
                front_id,
                remote,
                live_samples: 0,
                length: 0.0,
                centroid: Vec3::ZERO,
                bounds: (Vec3::ZERO, Vec3::ZERO),
                started_at,
            },
            Transform::default(),
            ChildOf(parent),
        ))
        .id();
    let id = front_id as usize;
    commands
        .entity(parent)
        .queue(move |mut at: EntityWorldMut| {
            if !at.contains::<FrontEntities>() {
                at.insert(FrontEntities::default());
            }
            if let Some(mut known) = at.get_mut::<FrontEntities>() {
                if known.0.len() <= id {
                    known.0.resize(id + 1, None);
                }
                known.0[id] = Some(front);
            }
        });
    front
}

/// Updates every front entity from its front (after each front step, and once when it
/// starts) and despawns those whose front died; spawns entities for live fronts that have
/// none (restored from a save).
pub(crate) fn sync_fronts(
    mut commands: Commands,
    mut bodies: Query<(
        Entity,
        &FireBody,
        &FrontCadence,
        &GlobalTransform,
        Option<&mut FrontEntities>,
    )>,
    mut fronts: Query<(&mut FireFront, &mut Transform)>,
) {
    for (parent, body, cadence, at, known) in &mut bodies {
        // (A step away: its fronts stay as they were until it lands.)
        let (Some(sim), false) = (body.sim.here(), body.sim.landing()) else {
            continue;
        };
        let count = sim.front_count();
        let Some(mut known) = known else {
            if sim.live_samples() > 0 {
                commands
                    .entity(parent)
                    .insert(FrontEntities(vec![None; count]));
            }
            continue;
        };
        if known.0.len() < count {
            known.0.resize(count, None);
        }
        for (view, slot) in sim.fronts().zip(known.0.iter_mut()) {
            let live = view.front.live;
            match *slot {
                Some(front) if live == 0 => {
                    commands.entity(front).try_despawn();
                    *slot = None;
                }
                Some(front) => {
                    if let Ok((mut info, mut local)) = fronts.get_mut(front)
                        && (cadence.advanced || info.live_samples == 0)
                    {
                        local.translation = describe(&view, at, &mut info);
                    }
                }
                None if live > 0 => {
                    let (id, at) = (view.front.id, view.front.ignited_at);
                    *slot = Some(spawn_front(&mut commands, parent, id, false, at));
                }
                None => {}
            }
        }
    }
}

/// Writes a front's statistics (world space) into `info`; returns its centroid in the
/// body's frame.
fn describe(view: &FrontView<'_>, at: &GlobalTransform, info: &mut FireFront) -> Vec3 {
    let (mut n, mut local_sum, mut world_sum, mut length) = (0u32, Vec3::ZERO, Vec3::ZERO, 0.0);
    let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
    let (mut previous, mut first) = (None, None);
    for (k, (&p, &alive)) in view.positions.iter().zip(view.alive).enumerate() {
        if !alive {
            previous = None;
            continue;
        }
        let w = at.transform_point(p);
        if let Some(q) = previous {
            length += w.distance(q);
        }
        if k == 0 {
            first = Some(w);
        }
        previous = Some(w);
        n += 1;
        local_sum += p;
        world_sum += w;
        lo = lo.min(w);
        hi = hi.max(w);
    }
    // A closed loop's last sample joins its first.
    if view.front.closed
        && view.positions.len() > 2
        && let (Some(a), Some(b)) = (first, previous)
    {
        length += a.distance(b);
    }
    info.live_samples = n;
    info.length = length;
    if n == 0 {
        return Vec3::ZERO;
    }
    info.centroid = world_sum / n as f32;
    info.bounds = (lo, hi);
    local_sum / n as f32
}

/// A body was replaced (its mesh rebuilt) or removed: its fronts are gone.
pub(crate) fn on_body_replaced(
    replaced: On<Discard, FireBody>,
    mut commands: Commands,
    mut known: Query<&mut FrontEntities>,
) {
    if let Ok(mut known) = known.get_mut(replaced.entity) {
        for front in known.0.drain(..).flatten() {
            commands.entity(front).try_despawn();
        }
    }
}
