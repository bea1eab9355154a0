//! Remote ignition ([`crate::FireStepSystems::RemoteIgnition`], paper §3.7): hot particles
//! that touched a flammable surface (found through its closest-point grid) start fronts
//! there, and [`crate::FireJumped`] says from which entity to which.

use bevy::prelude::*;
use mesh_fire::{FlameContact, Ignition, IgnitionSite};

use crate::Fire;
use crate::background::LitBy;
use crate::components::Burning;
use crate::events::announce;
use crate::events::{FireJumped, FireStarted};
use crate::flames::FireFlames;
use crate::fronts;
use crate::fronts::announce_lit;
use crate::settings::FireSettings;
use crate::surfaces::{BodyIndex, FireBody, FlameGrid};

/// `RemoteIgnition`: hot particles light the ground they touched (a body whose front step
/// is away has them lit when it lands: [`crate::background`]); then [`Burning`] and
/// [`FireOut`] bookkeeping.
#[allow(clippy::too_many_arguments)] // Bevy system parameters
pub(crate) fn remote_ignition(
    mut commands: Commands,
    settings: Res<FireSettings>,
    fire_time: Res<Time<Fire>>,
    index: Res<BodyIndex>,
    mut flames: ResMut<FireFlames>,
    mut bodies: Query<&mut FireBody>,
    burning: Query<Entity, (With<Burning>, With<FireBody>)>,
    grids: Query<&FlameGrid>,
    mut contacts: Local<Vec<FlameContact>>,
) {
    let now = fire_time.elapsed_secs_f64();
    let mut started = 0;
    // Fronts lit when a background step landed.
    for entity in &burning {
        let Ok(mut body) = bodies.get_mut(entity) else {
            continue;
        };
        if body.sim.lit.is_empty() {
            continue;
        }
        for lit in std::mem::take(&mut body.sim.lit) {
            match lit.by {
                LitBy::Flame(origin) => {
                    let (front, at) = (lit.front, lit.at);
                    light_remote(
                        &mut commands,
                        &index,
                        entity,
                        &mut body,
                        front,
                        origin,
                        at,
                        now,
                    );
                    started += 1;
                }
                LitBy::Gameplay(igniter) => {
                    announce_lit(&mut commands, entity, lit.front, lit.at, igniter);
                }
            }
        }
    }
    if settings.remote_ignition && !flames.particles().position.is_empty() {
        flames.flames.take_contacts(&mut contacts);
    }
    if !contacts.is_empty() {
        // The motion's grids, in id order (`placed_grids`).
        let mut ids: Vec<u32> = grids.iter().map(|g| g.id).collect();
        ids.sort_unstable();
        for contact in contacts.drain(..) {
            let Some(&to) = ids
                .get(contact.target)
                .and_then(|id| index.entities.get(id))
            else {
                continue;
            };
            let Ok(mut body) = bodies.get_mut(to) else {
                continue;
            };
            if body.sim.landing() {
                body.sim.defer_contact(contact.origin, contact.point);
                continue;
            }
            // An idle target, caught up: the particle lights it now.
            body.catch_up(now);
            let sim = body.sim.get();
            if let Ok(Ignition::Started(front)) = sim.ignite(IgnitionSite::Surface(contact.point)) {
                let at = sim.time();
                light_remote(
                    &mut commands,
                    &index,
                    to,
                    &mut body,
                    front,
                    contact.origin,
                    at,
                    now,
                );
                started += 1;
            }
        }
    }
    flames.flames.count_ignitions(started);
}

/// A particle from body `origin` lit `front` on `to` (at its fire time `at`): wakes it and
/// announces it.
#[allow(clippy::too_many_arguments)]
fn light_remote(
    commands: &mut Commands,
    index: &BodyIndex,
    to: Entity,
    body: &mut FireBody,
    front: mesh_fire::FrontId,
    origin: u32,
    at: f32,
    now: f64,
) {
    if !body.burning {
        body.wake(now);
        body.burning = true;
        body.touch();
        commands.entity(to).insert(Burning);
    }
    let entity = fronts::spawn_front(commands, to, front, true, at);
    announce(
        commands,
        FireStarted {
            entity: to,
            front_id: front,
            front: entity,
            remote: true,
            igniter: None,
        },
    );
    if let Some(&from) = index.entities.get(&origin)
        && from != to
    {
        announce(commands, FireJumped { from, to });
    }
}
