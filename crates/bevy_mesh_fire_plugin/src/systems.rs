//! The fire systems, one per [`crate::FireSystems`] stage, and the gameplay
//! observers ([`Ignite`], [`Extinguish`], clicks).
//!
//! Fronts live in each mesh's local frame (so moving entities carry their fire); wind,
//! gravity and flame particles live in world space and are mapped per entity.

use std::sync::Arc;

use bevy::prelude::*;
use mesh_fire::{
    EmberSource, Emission, FlameContact, FlameSettings, Flames, Ignition, IgnitionSite, LocalWind,
    NO_ORIGIN, PlacedGrid, SurfacePoint,
};

use crate::Fire;
use crate::background::{self, LitBy};
use crate::body::{BodyIndex, FireBody, FlameGrid, PendingIgnitions};
use crate::components::{Burning, FireState, Flammable};
use crate::events::{
    Extinguish, FireJumped, FireOut, FireStarted, FullyBurnt, Ignite, IgnitionPoint,
};
use crate::flame_emitter::FlameEmitter;
use crate::fronts;
use crate::paint::BurnPalette;
use crate::pools::ComputePoolJobs;
use crate::settings::FireSettings;
use crate::wind::WorldWind;

/// The world-wide pool of flame particles (world space), for renderers and gameplay.
///
/// Particles are a structure of arrays ([`mesh_fire::FlameParticles`]): a renderer reads the
/// columns in place, without copies.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::FireFlames;
///
/// fn hottest(flames: Res<FireFlames>) -> f32 {
///     flames.particles().temperature.iter().copied().fold(0.0, f32::max)
/// }
/// # let _ = hottest;
/// ```
#[derive(Resource, Reflect, Clone)]
#[reflect(opaque)]
#[reflect(Resource)]
pub struct FireFlames {
    pub(crate) flames: Flames,
    /// Live particles per body id (index), after the latest simulation stage.
    pub(crate) per_origin: Vec<u32>,
    /// How much of the motion runs beside the fronts (timing only: results never depend on
    /// it).
    pub(crate) balance: MotionBalance,
    /// Which core style each [`crate::FlameEmitter`] look has.
    pub(crate) styles: crate::flame_emitter::StyleTable,
}

/// Splits each tick's particle motion between `MoveFlames`, beside the front stages, and
/// `SimulateFlames` after them, so that `MoveFlames` takes about as long as the fronts
/// (what it does not move, `SimulateFlames` moves on every flame thread once the fronts are
/// done). Measured, smoothed timings; the split never changes a result.
#[derive(Clone, Debug, Default)]
pub(crate) struct MotionBalance {
    /// Seconds the front stages took (smoothed).
    fronts_secs: f64,
    /// Seconds per particle `MoveFlames` took (smoothed).
    secs_per_particle: f64,
    /// Particles `MoveFlames` moves next tick (`None`: all, until measured).
    next: Option<usize>,
}

impl MotionBalance {
    const SMOOTHING: f64 = 0.2;

    fn smooth(old: f64, new: f64) -> f64 {
        if old > 0.0 {
            old + (new - old) * Self::SMOOTHING
        } else {
            new
        }
    }

    /// `MoveFlames` moved `moved` particles in `secs`.
    fn moved(&mut self, moved: usize, secs: f64) {
        if moved >= 1000 && secs > 0.0 {
            self.secs_per_particle = Self::smooth(self.secs_per_particle, secs / moved as f64);
        }
    }

    /// The front stages took `secs`; sets the next tick's share.
    fn fronts_took(&mut self, secs: f64) {
        if secs > 0.0 {
            self.fronts_secs = Self::smooth(self.fronts_secs, secs);
        }
        if self.secs_per_particle > 0.0 && self.fronts_secs > 0.0 {
            self.next = Some((self.fronts_secs / self.secs_per_particle) as usize);
        }
    }
}

/// Whether any entity's fronts step this tick (set in `SampleWind`; apart from
/// [`FrontsClock`], which `Resample` writes, so that `MoveFlames` can read it beside the
/// front stages).
#[derive(Resource, Default)]
pub(crate) struct FrontsStepping(pub bool);

/// When the front stages of this tick started and ended (for [`MotionBalance`]).
#[derive(Resource, Default)]
pub(crate) struct FrontsClock {
    started: Option<bevy::platform::time::Instant>,
    ended: Option<bevy::platform::time::Instant>,
}

impl FireFlames {
    pub(crate) fn new(settings: &FireSettings) -> Self {
        let mut flames = Flames::new(flame_settings(settings));
        flames.set_job_pool(Some(std::sync::Arc::new(ComputePoolJobs)));
        Self {
            flames,
            per_origin: Vec::new(),
            balance: MotionBalance::default(),
            styles: Default::default(),
        }
    }

    /// The live particles (world space).
    pub fn particles(&self) -> &mesh_fire::FlameParticles {
        self.flames.particles()
    }

    /// Emission, drop and ignition counters.
    pub fn stats(&self) -> mesh_fire::FlameStats {
        self.flames.stats()
    }

    /// Recounts [`FireFlames::per_origin`] from the particles' origins.
    pub(crate) fn count_origins(&mut self) {
        self.per_origin.iter_mut().for_each(|n| *n = 0);
        // Neighbouring particles mostly share an origin (emitted together): count runs, so
        // that a long run is one add instead of a chain of increments of one counter.
        let mut add = |origin: u32, n: u32| {
            if origin == NO_ORIGIN || n == 0 {
                return;
            }
            let k = origin as usize;
            if k >= self.per_origin.len() {
                self.per_origin.resize(k + 1, 0);
            }
            self.per_origin[k] += n;
        };
        let (mut run, mut n) = (NO_ORIGIN, 0u32);
        for &origin in &self.flames.particles().origin {
            if origin == run {
                n += 1;
            } else {
                add(run, n);
                (run, n) = (origin, 1);
            }
        }
        add(run, n);
    }

    /// Live particles emitted by body `id` (after the latest count).
    pub(crate) fn live_on(&self, id: u32) -> u32 {
        self.per_origin.get(id as usize).copied().unwrap_or(0)
    }

    /// The colour of particle `i` (its temperature through its emitter's colours), as a
    /// renderer of its own would draw it.
    pub fn particle_color(&self, i: usize) -> Option<Color> {
        let [r, g, b] = self.flames.particle_colour(i)?;
        Some(Color::linear_rgb(r, g, b))
    }

    /// The core flame system, read-only (its style table, settings).
    pub fn flames(&self) -> &Flames {
        &self.flames
    }

    /// The core flame system, for gameplay sparks ([`Flames::spawn`]).
    pub fn flames_mut(&mut self) -> &mut Flames {
        &mut self.flames
    }
}

pub(crate) fn flame_settings(s: &FireSettings) -> FlameSettings {
    FlameSettings {
        emission_rate: s.flame_density.max(0.0),
        capacity: s.particle_capacity,
        initial_size: s.flame_size,
        buoyancy: s.flame_buoyancy,
        cooling: s.flame_cooling,
        up: (-s.gravity).normalize_or(Vec3::Y),
        seed: s.seed,
        threads: s.flame_threads.max(1),
        ..FlameSettings::default()
    }
}

/// [`FireSettings::threads_side_by_side`] for Bevy's compute pool (which runs systems).
fn side_by_side_threads(settings: &FireSettings) -> Option<(usize, usize)> {
    settings.threads_side_by_side(bevy::tasks::ComputeTaskPool::try_get()?.thread_num())
}

/// Rigid local → world of an entity (scale is kept: fronts are in mesh units).
fn to_world(at: &GlobalTransform) -> bevy::math::Affine3A {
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

/// `SampleWind`: live settings, local gravity, and the world wind at every sample. A run
/// longer than a body's spacing allows steps its fronts in substeps: all but the last here,
/// the last through the front stages.
pub(crate) fn sample_wind(
    settings: Res<FireSettings>,
    fire_time: Res<Time<Fire>>,
    wind: Res<WorldWind>,
    mut clock: ResMut<FrontsClock>,
    mut stepping: ResMut<FrontsStepping>,
    mut bodies: Query<(&mut FireBody, &Flammable, &GlobalTransform), With<Burning>>,
) {
    let tick = fire_time.delta_secs_f64();
    let front_threads =
        side_by_side_threads(&settings).map_or(settings.front_threads, |(fronts, _)| fronts);
    bodies.par_iter_mut().for_each(|(mut body, flammable, at)| {
        let body = &mut *body;
        (body.steps_now, body.advanced) = (false, false);
        if body.sim.landing() {
            // A step away keeps the cadence it left with, and lands when the next is due.
            let gathered = body.front_secs + tick;
            if settings
                .front_substeps(gathered, tick, body.sim.spacing_dt())
                .is_none()
            {
                body.front_ticks = body.front_ticks.saturating_add(1);
                body.front_secs = gathered;
                return;
            }
            body.advanced = body.sim.land().1;
        }
        let sim = body.sim.get();
        let (_, rotation, _) = at.to_scale_rotation_translation();
        sim.set_gravity(rotation.inverse() * settings.gravity);
        let (speed, k_wind, k_slope) = flammable.spread(&settings);
        if sim.settings().speed != speed
            || sim.settings().k_wind != k_wind
            || sim.settings().k_slope != k_slope
        {
            // Rejected values keep the old ones; the flammable's docs say which are valid.
            let _ = sim.set_spread(speed, k_wind, k_slope);
        }
        // Fronts step once enough runs have gathered, by exactly the time gathered.
        body.front_ticks = body.front_ticks.saturating_add(1);
        body.front_secs += tick;
        let substeps = settings.front_substeps(body.front_secs, tick, sim.spacing_dt());
        let Some(substeps) = substeps else {
            return;
        };
        let dt = (body.front_secs / f64::from(substeps)) as f32;
        body.launch_runs = body.front_ticks;
        (body.front_ticks, body.front_secs) = (0, 0.0);
        if sim.dt() != dt {
            let _ = sim.set_dt(dt);
        }
        if background::steps_in_background(&settings, sim, substeps) {
            // (Its wind is sampled at launch, after this run's ignitions.)
            body.launch = true;
            return;
        }
        (body.steps_now, body.advanced) = (true, true);
        sim.set_threads(front_threads);
        let local = LocalWind::new(&wind.field, to_world(at), wind.time);
        for _ in 1..substeps {
            if sim.live_samples() > 0 {
                sim.sample_wind_from(&local, wind.time);
            }
            sim.advance_fronts();
            sim.mark_burnt();
            sim.prune_swallow_tails();
            sim.resample();
        }
        if sim.live_samples() > 0 {
            sim.sample_wind_from(&local, wind.time);
        }
    });
    stepping.0 = bodies.iter().any(|(body, ..)| body.steps_now);
    clock.started = Some(bevy::platform::time::Instant::now());
    clock.ended = None;
}

/// Bodies the front stages step: burning ones (idle ones cost nothing per run).
type Stepped<'w, 's> = Query<'w, 's, &'static mut FireBody, With<Burning>>;

/// `AdvanceFronts`.
pub(crate) fn advance_fronts(mut bodies: Stepped) {
    bodies.par_iter_mut().for_each(|mut body| {
        if body.steps_now {
            body.sim.get().advance_fronts();
        }
    });
}

/// `MarkBurnt`: commits the burn, then updates [`FireState`]; a fully burnt entity's
/// [`FullyBurnt`] is sent at the end of the tick ([`update_burning`]). (No commands here: a
/// sync point after this stage would stall the flame motion running beside the fronts.)
pub(crate) fn mark_burnt(mut bodies: Query<(&mut FireBody, &mut FireState), With<Burning>>) {
    bodies.par_iter_mut().for_each(|(mut body, _)| {
        if body.steps_now {
            body.sim.get().mark_burnt();
        }
    });
    for (mut body, mut state) in &mut bodies {
        // (A step away: the state it left from stands.)
        if body.sim.landing() {
            continue;
        }
        let body = &mut *body;
        let Some(sim) = body.sim.here() else {
            continue;
        };
        state.burnt_fraction = state.burnt_fraction.max(sim.burnt_fraction());
        state.live_samples = sim.live_samples() as u32;
        state.front_count = sim.front_count() as u32;
        state.time = sim.time();
        // Scan for unburnt flammable ground only when the fronts can reach no more of it,
        // and once per new front after that.
        if !body.fully_burnt
            && sim.front_count() > body.scanned_fronts
            && sim.unburnt_reachable() == 0
            && sim.live_samples() == 0
        {
            let burn = sim.burn();
            let left = (0..burn.fuel.len() as u32)
                .any(|v| burn.fuel[v as usize] > 0.0 && !burn.is_burnt(v));
            body.scanned_fronts = sim.front_count();
            if !left {
                body.fully_burnt = true;
                body.announce_fully_burnt = true;
            }
        }
    }
}

/// `PruneSwallowTails`.
pub(crate) fn prune_swallow_tails(mut bodies: Stepped) {
    bodies.par_iter_mut().for_each(|mut body| {
        if body.steps_now {
            body.sim.get().prune_swallow_tails();
        }
    });
}

/// `Resample`.
pub(crate) fn resample(mut bodies: Stepped, mut clock: ResMut<FrontsClock>) {
    bodies.par_iter_mut().for_each(|mut body| {
        if body.steps_now {
            body.sim.get().resample();
        }
    });
    clock.ended = Some(bevy::platform::time::Instant::now());
}

/// Every body's grid where it is, in id order.
fn placed_grids<'a>(
    grids: impl Iterator<Item = (&'a FlameGrid, &'a GlobalTransform)>,
) -> Vec<PlacedGrid<'a>> {
    let mut placed: Vec<PlacedGrid<'a>> = grids
        .map(|(grid, at)| PlacedGrid {
            grid: &grid.grid,
            transform: to_world(at),
            id: grid.id,
        })
        .collect();
    placed.sort_by_key(|p| p.id);
    placed
}

/// [`placed_grids`] while particles fly (none to collide otherwise: a world of idle props
/// costs nothing per run).
fn grids_if_particles<'a>(
    flames: &FireFlames,
    grids: impl Iterator<Item = (&'a FlameGrid, &'a GlobalTransform)>,
) -> Vec<PlacedGrid<'a>> {
    if flames.particles().position.is_empty() {
        Vec::new()
    } else {
        placed_grids(grids)
    }
}

/// `MoveFlames`: live flame settings, then the particles alive at the start of the tick
/// move (their dead stay in the pool until `SimulateFlames`). Reads only the bodies' grids
/// and placement, so it runs beside the front stages.
pub(crate) fn move_flames(
    settings: Res<FireSettings>,
    fire_time: Res<Time<Fire>>,
    wind: Res<WorldWind>,
    stepping: Res<FrontsStepping>,
    mut flames: ResMut<FireFlames>,
    grids: Query<(&FlameGrid, &GlobalTransform)>,
) {
    let mut wanted = flame_settings(&settings);
    if let Some((_, threads)) = side_by_side_threads(&settings) {
        wanted.threads = threads;
    }
    apply_flame_settings(&mut flames.flames, wanted);
    let placed = grids_if_particles(&flames, grids.iter());
    let flames = &mut *flames;
    let started = bevy::platform::time::Instant::now();
    flames.flames.move_first_particles(
        &placed,
        &wind.field,
        wind.time,
        fire_time.delta_secs(),
        // Nothing to move beside when no fronts step: `SimulateFlames` moves them all, on
        // every flame thread.
        if stepping.0 {
            flames.balance.next.unwrap_or(usize::MAX)
        } else {
            0
        },
    );
    flames.balance.moved(
        flames.flames.moved_particles(),
        started.elapsed().as_secs_f64(),
    );
}

/// Puts `wanted` in force unless it already is (the seed stays the flames' own).
fn apply_flame_settings(flames: &mut Flames, wanted: FlameSettings) {
    let current = *flames.settings();
    if current
        != (FlameSettings {
            seed: current.seed,
            ..wanted
        })
    {
        flames.set_settings(wanted);
    }
}

/// `EmitFlames`: from each burning body's [`mesh_fire::EmberSites`], captured now (or when
/// its front step left for the background).
pub(crate) fn emit_flames(
    fire_time: Res<Time<Fire>>,
    clock: Res<FrontsClock>,
    stepping: Res<FrontsStepping>,
    mut flames: ResMut<FireFlames>,
    mut bodies: Query<
        (
            &mut FireBody,
            &FlameGrid,
            &GlobalTransform,
            Option<&FlameEmitter>,
        ),
        With<Burning>,
    >,
) {
    // (Only a tick whose fronts stepped says how long they take.)
    if let (true, Some(a), Some(b)) = (stepping.0, clock.started, clock.ended) {
        flames.balance.fronts_took((b - a).as_secs_f64());
    }
    for (mut body, ..) in &mut bodies {
        let landed_now = body.advanced && !body.steps_now;
        body.sim.capture_sites(landed_now);
    }
    let flames = &mut *flames;
    let defaults = *flames.flames.settings();
    let mut emitting: Vec<(EmberSource<'_>, Option<&FlameEmitter>)> = bodies
        .iter()
        .map(|(body, grid, at, emitter)| {
            let source = EmberSource {
                sites: &body.sim.sites,
                transform: to_world(at),
                id: grid.id,
                emission: Emission::of(&defaults),
            };
            (source, emitter)
        })
        .collect();
    // (Id order: deterministic whatever the query order; styles are handed out in it.)
    emitting.sort_by_key(|(s, _)| s.id);
    flames.styles.begin();
    let mut sources = Vec::with_capacity(emitting.len());
    for (mut source, emitter) in emitting {
        if let Some(emitter) = emitter {
            let (emission, style) = emitter.resolve(&defaults);
            let style = flames.styles.id_for(&mut flames.flames, style);
            source.emission = Emission { style, ..emission };
        }
        sources.push(source);
    }
    flames
        .flames
        .emit_from_sites(&sources, fire_time.delta_secs());
}

/// `SimulateFlames`: moves the particles emitted (or spawned) since `MoveFlames`, drops the
/// dead and counts the living per emitting entity.
pub(crate) fn simulate_flames(
    settings: Res<FireSettings>,
    fire_time: Res<Time<Fire>>,
    wind: Res<WorldWind>,
    mut flames: ResMut<FireFlames>,
    grids: Query<(&FlameGrid, &GlobalTransform)>,
) {
    // After the fronts: every flame thread (the rest of the settings took effect in
    // `MoveFlames`, for the whole motion step).
    let threads = settings.flame_threads.max(1);
    if flames.flames.settings().threads != threads {
        let all = FlameSettings {
            threads,
            ..*flames.flames.settings()
        };
        flames.flames.set_settings(all);
    }
    let placed = grids_if_particles(&flames, grids.iter());
    let flames = &mut *flames;
    flames
        .flames
        .finish_motion(&placed, &wind.field, wind.time, fire_time.delta_secs());
    flames.count_origins();
}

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
        body.colors_dirty = true;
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

/// End of the tick: [`FullyBurnt`], [`FireState::live_particles`], [`Burning`] on and off,
/// [`FireOut`].
pub(crate) fn update_burning(
    mut commands: Commands,
    flames: Res<FireFlames>,
    fire_time: Res<Time<Fire>>,
    mut bodies: Query<(Entity, &mut FireBody, &mut FireState), With<Burning>>,
) {
    for (entity, mut body, mut state) in &mut bodies {
        if std::mem::take(&mut body.announce_fully_burnt) {
            announce(&mut commands, FullyBurnt { entity });
        }
        let particles = flames.live_on(body.id);
        state.live_particles = particles;
        // (A step away is work in flight: burning.)
        if body.sim.landing() {
            continue;
        }
        let Some(sim) = body.sim.here() else {
            continue;
        };
        let now = sim.time();
        // (Work in flight counts as burning: an idle fire must have nothing left to do.)
        let burning = sim.live_samples() > 0
            || particles > 0
            || !sim.is_finished()
            || sim
                .burning_vertices()
                .iter()
                .any(|&v| sim.burn().is_burning(v, now));
        if burning != body.burning {
            body.burning = burning;
            body.colors_dirty = true;
            if burning {
                commands.entity(entity).insert(Burning);
            } else {
                commands.entity(entity).remove::<Burning>();
                announce(&mut commands, FireOut { entity });
                body.sleep(fire_time.elapsed_secs_f64());
            }
        }
    }
}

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
        body.colors_dirty = true;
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
    body.colors_dirty = true;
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
fn announce_lit(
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

/// Sends an event the plugin reports both ways: to observers (`On<E>`) and as a message
/// (`MessageReader<E>`).
fn announce<E>(commands: &mut Commands, event: E)
where
    E: Message + Copy + for<'a> Event<Trigger<'a> = bevy::ecs::event::EntityTrigger>,
{
    commands.write_message(event);
    commands.trigger(event);
}

/// [`Extinguish`] observer.
pub(crate) fn on_extinguish(
    extinguish: On<Extinguish>,
    settings: Res<FireSettings>,
    fire_time: Res<Time<Fire>>,
    mut flames: ResMut<FireFlames>,
    mut bodies: Query<Placed>,
) {
    let (center, radius) = (extinguish.center, extinguish.radius);
    if !(center.is_finite() && radius.is_finite() && radius >= 0.0) {
        warn!("bevy_mesh_fire: Extinguish at {center} radius {radius} ignored (not finite)");
        return;
    }
    for (mut body, transform, global, parent) in &mut bodies {
        let to_world = placement(transform, global, parent);
        let (scale, _, _) = to_world.to_scale_rotation_translation();
        let local = to_world.inverse().transform_point3(center);
        let local_radius = radius / scale.min_element().max(f32::MIN_POSITIVE);
        // (Surfaces out of reach are left alone: a spray near one prop lands no other's step.)
        let [lo, hi] = body.shared.surface.bounds();
        if local.clamp(lo, hi).distance(local) > local_radius {
            continue;
        }
        body.colors_dirty = true;
        if body.sim.landing() {
            // (Applied when the step away lands, in order with what else waits for it.)
            body.sim
                .defer_extinguish(local, local_radius, settings.wet_time);
            continue;
        }
        body.catch_up(fire_time.elapsed_secs_f64());
        body.sim
            .get()
            .extinguish(local, local_radius, settings.wet_time);
    }
    flames.flames.extinguish(center, radius);
}

/// End of the fire schedule's run: launches the front steps [`sample_wind`]
/// set aside for the background, with the wind of this run.
pub(crate) fn launch_front_steps(
    wind: Res<WorldWind>,
    pace: Res<background::StepPace>,
    mut bodies: Query<(&mut FireBody, &Flammable, &GlobalTransform), With<Burning>>,
) {
    for (mut body, flammable, at) in &mut bodies {
        if !std::mem::take(&mut body.launch) {
            continue;
        }
        let body = &mut *body;
        let sim = body.sim.get();
        if sim.live_samples() > 0 {
            let local = LocalWind::new(&wind.field, at.affine(), wind.time);
            sim.sample_wind_from(&local, wind.time);
        }
        let palette = BurnPalette::new(flammable, Arc::clone(&body.base_colors));
        body.sim.launch(palette, &pace.0, body.launch_runs);
    }
}
