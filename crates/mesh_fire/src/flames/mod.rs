//! Flame particles (paper §3.4, §3.6): emitted where the ground burns, carried by the wind and
//! their own buoyancy, cooling and fading; hot ones that touch unburnt ground light new fronts.
//!
//! Particles live in a structure-of-arrays [`FlameParticles`] pool (a renderer reads the
//! columns directly; [`flame_colour`] turns a temperature into a colour). Each step of
//! [`Flames::step`]:
//! 1. **Emit** from every burning vertex ([`FireSim::burning_vertices`]): `emission_rate ·
//!    dt` particles per vertex on average (the fraction drawn from the seeded RNG), just off
//!    the surface along the vertex normal. When the pool is full, new particles are dropped
//!    and counted ([`FlameStats::dropped`]) — the flames already alive are never cut short.
//! 2. **Move**: velocity relaxes toward the wind (`drag`) plus buoyancy along `up` scaled by
//!    temperature; position adds a random walk (`diffusion · √dt`); temperature and mass decay
//!    exponentially; size grows; particles colder than `death_temperature` die.
//! 3. **Touch**: a particle whose interpolated distance to the surface (closest-point grid) is
//!    below `contact_distance` is pushed back out (flames lick surfaces). If it had left its
//!    birth region (been farther than `birth_clearance` from the surface that emitted it at
//!    some point; from every surface for a spark spawned by the host), is
//!    at least `ignition_temperature` hot, and the ground it touches is unburnt and
//!    flammable, a new front starts at the closest surface point.
//!
//! The step is deterministic for a given seed whatever the thread count: emission draws from
//! one PCG stream in order, the random walk from a counter-based hash of (seed, step,
//! particle), particles move in parallel chunks ([`FlameSettings::threads`]) while ignitions
//! are only recorded and then applied in particle order, and the slots of dead particles
//! are filled from the end of the pool (deterministically; only as many particles move as
//! died). Nothing is allocated once the pool has grown.

use glam::{Affine3A, Vec3};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use crate::cpt::ClosestPointGrid;
use crate::front::FrontId;
use crate::parallel::{HostPool, JobPool};
use crate::sim::{FireSim, Ignition, IgnitionSite};
use crate::snapshot::{
    FlamesSnapshot, MotionSnapshot, RestoreError, SNAPSHOT_FORMAT, check, check_columns,
    check_finite,
};
use crate::wind::WindSource;

mod broad_phase;
mod style;
use broad_phase::{BroadPhase, Candidates};
pub(crate) use style::StyleMotion;
pub use style::{Emission, FlameRamp, FlameStyle, FlameStyleError, FlameStyleId, MAX_FLAME_STYLES};

/// Settings of the flame particles. Lengths in mesh units, times in seconds. Non-finite
/// numbers fall back to the defaults ([`FlameSettings::or_defaults`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FlameSettings {
    /// Particles per burning vertex per second.
    pub emission_rate: f32,
    /// Most particles alive at once.
    pub capacity: usize,
    /// Temperature of a new particle (1 = hottest colour).
    pub initial_temperature: f32,
    /// Exponential cooling rate (per second).
    pub cooling: f32,
    /// Exponential mass (opacity) loss rate (per second).
    pub fading: f32,
    /// Upward acceleration per unit temperature.
    pub buoyancy: f32,
    /// Up (opposite to gravity), in the surface's frame.
    pub up: Vec3,
    /// Rate at which a particle's velocity relaxes to the wind (per second).
    pub drag: f32,
    /// Random-walk strength (mesh units per √second).
    pub diffusion: f32,
    /// Size of a new particle.
    pub initial_size: f32,
    /// Size growth per second.
    pub growth: f32,
    /// Particles below this temperature die.
    pub death_temperature: f32,
    /// Particles at least this hot light the unburnt ground they touch.
    pub ignition_temperature: f32,
    /// Distance to the surface below which a particle touches it.
    pub contact_distance: f32,
    /// A particle may light fires only after it has been this far from the surface that
    /// emitted it (another surface close by does not hold it back).
    pub birth_clearance: f32,
    /// Seed of the emission and diffusion randomness.
    pub seed: u64,
    /// Threads for the particle step (results do not depend on it).
    pub threads: usize,
}

impl FlameSettings {
    /// These settings with every non-finite number replaced by its default (and a zero or
    /// non-finite `up` by +Y): what [`Flames::new`] and [`Flames::set_settings`] use, so a NaN
    /// never reaches the particles or a save.
    ///
    /// ```
    /// use mesh_fire::FlameSettings;
    /// let s = FlameSettings { drag: f32::NAN, buoyancy: f32::INFINITY, ..Default::default() };
    /// let d = FlameSettings::default();
    /// assert_eq!((s.or_defaults().drag, s.or_defaults().buoyancy), (d.drag, d.buoyancy));
    /// ```
    pub fn or_defaults(self) -> Self {
        let d = Self::default();
        let pick = |x: f32, default: f32| if x.is_finite() { x } else { default };
        Self {
            emission_rate: pick(self.emission_rate, d.emission_rate),
            initial_temperature: pick(self.initial_temperature, d.initial_temperature),
            cooling: pick(self.cooling, d.cooling),
            fading: pick(self.fading, d.fading),
            buoyancy: pick(self.buoyancy, d.buoyancy),
            up: if self.up.is_finite() && self.up != Vec3::ZERO {
                self.up
            } else {
                d.up
            },
            drag: pick(self.drag, d.drag),
            diffusion: pick(self.diffusion, d.diffusion),
            initial_size: pick(self.initial_size, d.initial_size),
            growth: pick(self.growth, d.growth),
            death_temperature: pick(self.death_temperature, d.death_temperature),
            ignition_temperature: pick(self.ignition_temperature, d.ignition_temperature),
            contact_distance: pick(self.contact_distance, d.contact_distance),
            birth_clearance: pick(self.birth_clearance, d.birth_clearance),
            ..self
        }
    }
}

impl Default for FlameSettings {
    fn default() -> Self {
        Self {
            emission_rate: 4.0,
            capacity: 100_000,
            initial_temperature: 1.0,
            cooling: 1.2,
            fading: 0.8,
            buoyancy: 2.0,
            up: Vec3::Y,
            drag: 3.0,
            diffusion: 0.05,
            initial_size: 0.05,
            growth: 0.1,
            death_temperature: 0.05,
            ignition_temperature: 0.45,
            contact_distance: 0.02,
            birth_clearance: 0.2,
            seed: 0,
            threads: 1,
        }
    }
}

/// Structure-of-arrays pool of live flame particles.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FlameParticles {
    /// Positions (surface frame).
    pub position: Vec<Vec3>,
    /// Velocities.
    pub velocity: Vec<Vec3>,
    /// Temperatures (1 hottest).
    pub temperature: Vec<f32>,
    /// Masses (opacity), from 1 down.
    pub mass: Vec<f32>,
    /// Billboard sizes.
    pub size: Vec<f32>,
    /// Ages in seconds.
    pub age: Vec<f32>,
    /// Whether the particle has left its birth region (may light fires).
    pub free: Vec<bool>,
    /// The [`FlameTarget::id`] of the surface that emitted it ([`NO_ORIGIN`] for
    /// [`Flames::spawn`]ed ones).
    pub origin: Vec<u32>,
    /// Its style ([`Flames::style`]): how it moves and looks.
    pub style: Vec<FlameStyleId>,
}

/// [`FlameParticles::origin`] of a particle no surface emitted.
pub const NO_ORIGIN: u32 = u32::MAX;

impl FlameParticles {
    /// Bytes of pool storage per particle.
    pub const BYTES_PER_PARTICLE: usize = 3 * 4 + 3 * 4 + 4 + 4 + 4 + 4 + 1 + 4 + 2;

    /// Live particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when no particle is alive.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Drops the particles flagged in `dead`, filling each slot from the front with the
    /// last living particle (so only as many particles move as died, not the whole pool);
    /// `extra` is a column kept alongside (compacted when it has one entry per particle).
    fn retain_alive(&mut self, dead: &[bool], extra: &mut Vec<f32>) {
        let n = self.len();
        // (`dead` is built per particle; anything else is not a mask of these.)
        if dead.len() != n {
            return;
        }
        let with_extra = extra.len() == n;
        // Two fingers: `hole` walks up through the dead, `last` down through the living.
        let mut last = n;
        let mut hole = find_flag(dead, 0, true);
        while hole < last {
            // The last living particle above the hole, if any.
            while last > hole && dead[last - 1] {
                last -= 1;
            }
            if last == hole {
                break;
            }
            last -= 1;
            self.position[hole] = self.position[last];
            self.velocity[hole] = self.velocity[last];
            self.temperature[hole] = self.temperature[last];
            self.mass[hole] = self.mass[last];
            self.size[hole] = self.size[last];
            self.age[hole] = self.age[last];
            self.free[hole] = self.free[last];
            self.origin[hole] = self.origin[last];
            self.style[hole] = self.style[last];
            if with_extra {
                extra[hole] = extra[last];
            }
            hole = find_flag(dead, hole + 1, true);
        }
        let kept = last;
        self.position.truncate(kept);
        self.velocity.truncate(kept);
        self.temperature.truncate(kept);
        self.mass.truncate(kept);
        self.size.truncate(kept);
        self.age.truncate(kept);
        self.free.truncate(kept);
        self.origin.truncate(kept);
        self.style.truncate(kept);
        if with_extra {
            extra.truncate(kept);
        } else {
            extra.clear();
        }
    }
}

/// The first index from `from` on where `mask` is `want` (`mask.len()` if none): sixteen
/// flags at a time (a vectorised compare) through long runs.
fn find_flag(mask: &[bool], from: usize, want: bool) -> usize {
    let mut i = from;
    while let Some(chunk) = mask.get(i..i + 16) {
        if chunk.iter().fold(false, |any, &b| any | (b == want)) {
            break;
        }
        i += 16;
    }
    mask.get(i..)
        .and_then(|rest| rest.iter().position(|&b| b == want))
        .map_or(mask.len(), |k| i + k)
}

// A design budget: a particle fits in 48 bytes.
const _: () = assert!(FlameParticles::BYTES_PER_PARTICLE <= 48);

/// One flammable surface as flames see it: its fire, its closest-point grid, and where it
/// is (a rigid local → world transform).
pub struct FlameTarget<'a> {
    /// The fire burning on the surface (particles may light new fronts in it).
    pub fire: &'a mut FireSim,
    /// The surface's closest-point grid (in its local frame).
    pub grid: &'a ClosestPointGrid,
    /// Local → world; rigid (rotation and translation).
    pub transform: Affine3A,
    /// The caller's name for this surface, stable across steps: particles it emits carry it
    /// ([`FlameParticles::origin`]) and ignitions report it ([`FlameIgnition::origin`]).
    pub id: u32,
}

/// A surface's closest-point grid where it is: all that particle motion reads of a
/// surface ([`Flames::move_particles`]).
#[derive(Clone, Copy, Debug)]
pub struct PlacedGrid<'a> {
    /// The surface's closest-point grid (in its local frame).
    pub grid: &'a ClosestPointGrid,
    /// Local → world; rigid (rotation and translation).
    pub transform: Affine3A,
    /// The surface's [`FlameTarget::id`].
    pub id: u32,
}

impl FlameTarget<'_> {
    /// The target's grid and placement.
    pub fn placed(&self) -> PlacedGrid<'_> {
        PlacedGrid {
            grid: self.grid,
            transform: self.transform,
            id: self.id,
        }
    }
}

/// What motion reads of a surface: a [`FlameTarget`] or a [`PlacedGrid`].
trait Placed: Sync {
    fn as_placed(&self) -> PlacedGrid<'_>;
}

impl Placed for FlameTarget<'_> {
    fn as_placed(&self) -> PlacedGrid<'_> {
        self.placed()
    }
}

impl Placed for PlacedGrid<'_> {
    fn as_placed(&self) -> PlacedGrid<'_> {
        *self
    }
}

/// Where a fire's flames leave its surface at one moment: the positions and normals
/// (surface frame) of the vertices burning at the fire's time. All that emission reads of a
/// fire, so a host can keep emitting from it while the fire itself is busy elsewhere (a
/// front step on another thread) and get the same particles as [`Flames::emit`] would.
///
/// ```
/// use std::sync::Arc;
/// use glam::Affine3A;
/// use mesh_fire::*;
/// let surface = Arc::new(Surface::from_mesh(&shapes::icosphere(3)).unwrap());
/// let mut fire = FireSim::new(surface, FireSimSettings::default()).unwrap();
/// fire.ignite(IgnitionSite::Vertex(0)).unwrap();
/// for _ in 0..5 {
///     fire.step();
/// }
/// let mut sites = EmberSites::default();
/// sites.capture(&fire);
/// assert!(!sites.is_empty());
/// let mut flames = Flames::new(FlameSettings::default());
/// let emission = Emission::of(&FlameSettings::default());
/// let source = EmberSource { sites: &sites, transform: Affine3A::IDENTITY, id: 0, emission };
/// flames.emit_from_sites(&[source], 0.5);
/// assert!(flames.particles().len() > 0);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EmberSites {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
}

impl EmberSites {
    /// Replaces the sites with `fire`'s burning vertices now (reusing the buffers).
    pub fn capture(&mut self, fire: &FireSim) {
        self.positions.clear();
        self.normals.clear();
        let now = fire.time();
        for &v in fire.burning_vertices() {
            if !fire.burn().is_burning(v, now) {
                continue;
            }
            if let (Some(p), Some(n)) = (fire.surface().vertex_position(v), fire.vertex_normal(v)) {
                self.positions.push(p);
                self.normals.push(n);
            }
        }
    }

    /// Burning vertices held.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether nothing burns.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }
}

/// One surface's [`EmberSites`] where it is, for [`Flames::emit_from_sites`].
#[derive(Clone, Copy, Debug)]
pub struct EmberSource<'a> {
    /// The sites (surface frame).
    pub sites: &'a EmberSites,
    /// Local → world; rigid (rotation and translation).
    pub transform: Affine3A,
    /// The caller's name for the surface ([`FlameTarget::id`]).
    pub id: u32,
    /// How it emits (rate, size, style).
    pub emission: Emission,
}

/// A hot particle that touched unburnt ground in the latest motion step, for hosts that
/// light the fronts themselves ([`Flames::take_contacts`]) instead of through
/// [`Flames::ignite_touched`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlameContact {
    /// Index of the touched surface in the motion step's grids.
    pub target: usize,
    /// Where it touched (that surface's frame).
    pub point: crate::SurfacePoint,
    /// [`FlameTarget::id`] of the surface whose flame it was ([`NO_ORIGIN`] for a spawned one).
    pub origin: u32,
}

/// A front that a flame particle started, in [`Flames::ignited_fronts`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FlameIgnition {
    /// Index of the lit surface in the step's targets.
    pub target: usize,
    /// The new front's id in that surface's fire.
    pub front: FrontId,
    /// [`FlameTarget::id`] of the surface whose flame it was ([`NO_ORIGIN`] for a spawned one).
    pub origin: u32,
}

/// Counters of a [`Flames`] system.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FlameStats {
    /// Particles emitted so far.
    pub emitted: u64,
    /// Emissions dropped because the pool was full.
    pub dropped: u64,
    /// Fronts started by particles.
    pub ignitions: u64,
}

/// Most chunks a motion pass splits into (the thread count is clamped to it).
const MAX_CHUNKS: usize = 64;

/// Chunks per thread of a parallel motion pass.
const CHUNKS_PER_THREAD: usize = 4;

/// Flame particles over one fire.
#[derive(Clone, Debug)]
pub struct Flames {
    settings: FlameSettings,
    /// The style table; style 0 is the settings' ([`FlameStyle::of`]).
    styles: Vec<FlameStyle>,
    /// Per style, this motion step's constants (from `styles` at its start).
    style_motion: Vec<StyleMotion>,
    particles: FlameParticles,
    rng: Pcg64,
    stats: FlameStats,
    ignited: Vec<FlameIgnition>,
    /// Reused by [`Flames::emit`] (not part of the state).
    sites: EmberSites,
    boxes: Vec<GridBounds>,
    /// The boxes binned for particle queries (rebuilt every motion pass).
    broad: BroadPhase,
    /// Per chunk: (origin of the particle, target index, touched point).
    contacts: Vec<Vec<(u32, usize, crate::SurfacePoint)>>,
    /// Lists of `contacts` used by this step's motion passes.
    contact_lists: usize,
    /// Per particle moved in this motion step: whether it died.
    dead: Vec<bool>,
    /// This step's motion constants, between [`Flames::move_particles`] and
    /// [`Flames::finish_motion`].
    motion: Option<Motion>,
    /// Particles (from the first) this motion step has moved.
    moved: usize,
    steps: u64,
    /// Per particle: how far (world units) it may move before it could touch a surface or
    /// enter another grid — a cache that lets far particles skip the grid lookups (see
    /// [`Flames::simulate`]); 0 means "look". Not part of the state: outcomes never depend
    /// on it, and it is rebuilt after a restore.
    clearance: Vec<f32>,
    /// The targets (id, transform bits, grid address) the clearances were measured against.
    clearance_keys: Vec<(u32, [u32; 12], usize)>,
    /// Whether far particles may skip lookups (always on but in tests).
    skip_lookups: bool,
    /// Whether the broad phase bins the boxes (always but in tests).
    bin_boxes: bool,
    pool: HostPool,
}

impl Flames {
    /// An empty system.
    pub fn new(settings: FlameSettings) -> Self {
        let settings = settings.or_defaults();
        Self {
            rng: Pcg64::seed_from_u64(settings.seed),
            settings,
            styles: vec![FlameStyle::of(&settings)],
            style_motion: Vec::new(),
            particles: FlameParticles::default(),
            stats: FlameStats::default(),
            ignited: Vec::new(),
            sites: EmberSites::default(),
            boxes: Vec::new(),
            broad: BroadPhase::default(),
            contacts: Vec::new(),
            contact_lists: 0,
            dead: Vec::new(),
            motion: None,
            moved: 0,
            steps: 0,
            clearance: Vec::new(),
            clearance_keys: Vec::new(),
            skip_lookups: true,
            bin_boxes: true,
            pool: HostPool::default(),
        }
    }

    /// Runs the particle motion's parallel chunks ([`FlameSettings::threads`]) on `pool`
    /// from now on (`None`: scoped threads of its own). Results never depend on it.
    pub fn set_job_pool(&mut self, pool: Option<std::sync::Arc<dyn JobPool>>) {
        self.pool = HostPool(pool);
    }

    /// Turns off the lookup skipping of far particles, for tests that check it never
    /// changes a result.
    #[doc(hidden)]
    pub fn set_lookup_skipping(&mut self, on: bool) {
        self.skip_lookups = on;
        self.clearance.clear();
    }

    /// Turns off the broad phase's binning (every particle tests every surface's box), for
    /// tests that check it never changes a result.
    #[doc(hidden)]
    pub fn set_box_binning(&mut self, on: bool) {
        self.bin_boxes = on;
    }

    /// The same system with the live particles of `other` copied in (for benchmarks and
    /// tests that start from a prepared cloud).
    pub fn with_particles_of(mut self, other: &Flames) -> Self {
        self.particles = other.particles.clone();
        self.styles.clone_from(&other.styles);
        self.clearance.clear();
        self
    }

    /// The live particles.
    pub fn particles(&self) -> &FlameParticles {
        &self.particles
    }

    /// Counters.
    pub fn stats(&self) -> FlameStats {
        self.stats
    }

    /// Fronts started by particles during the latest step, in particle order.
    pub fn ignited_fronts(&self) -> &[FlameIgnition] {
        &self.ignited
    }

    /// The whole state of this system, to save and [`Flames::restore`] later (see
    /// [`crate::snapshot`]).
    pub fn snapshot(&self) -> FlamesSnapshot {
        FlamesSnapshot {
            format: SNAPSHOT_FORMAT,
            settings: self.settings,
            styles: self.styles.clone(),
            particles: self.particles.clone(),
            rng: self.rng.clone(),
            stats: self.stats,
            steps: self.steps,
            ignited: self.ignited.clone(),
            contacts: self
                .contacts
                .iter()
                .flatten()
                .map(|&(origin, target, point)| (origin, target as u64, point))
                .collect(),
            motion: self.motion.map(|motion| MotionSnapshot {
                motion,
                styles: self.style_motion.clone(),
                moved: self.moved as u64,
                dead: self.dead[..self.moved.min(self.dead.len())].to_vec(),
            }),
        }
    }

    /// A system in the state `snapshot` holds.
    pub fn from_snapshot(snapshot: &FlamesSnapshot) -> Result<Self, RestoreError> {
        let mut flames = Self::new(snapshot.settings);
        flames.restore(snapshot)?;
        Ok(flames)
    }

    /// Puts this system in the state `snapshot` holds (settings and seed included); it
    /// continues bit-identically to the one the snapshot was taken of. A damaged snapshot
    /// changes nothing and says why.
    pub fn restore(&mut self, snapshot: &FlamesSnapshot) -> Result<(), RestoreError> {
        self.check_restore(snapshot)?;
        let s = snapshot;
        self.settings = s.settings;
        self.styles.clone_from(&s.styles);
        self.particles.clone_from(&s.particles);
        self.clearance.clear();
        self.rng = s.rng.clone();
        self.stats = s.stats;
        self.steps = s.steps;
        self.ignited.clone_from(&s.ignited);
        self.contacts.clear();
        self.contacts.push(
            s.contacts
                .iter()
                .map(|&(origin, target, point)| (origin, target as usize, point))
                .collect(),
        );
        // A motion step in progress goes on after the restored contacts' list.
        self.contact_lists = 1;
        self.motion = s.motion.as_ref().map(|m| m.motion);
        self.dead.clear();
        self.moved = 0;
        if let Some(m) = &s.motion {
            self.dead.extend_from_slice(&m.dead);
            self.moved = m.dead.len();
            self.style_motion.clone_from(&m.styles);
        }
        Ok(())
    }

    /// Whether [`Flames::restore`] would accept `snapshot`, without changing anything.
    pub fn check_restore(&self, snapshot: &FlamesSnapshot) -> Result<(), RestoreError> {
        let s = snapshot;
        if s.format != SNAPSHOT_FORMAT {
            return Err(RestoreError::Format { found: s.format });
        }
        check(s.settings == s.settings.or_defaults(), || {
            "the flame settings have a non-finite value".into()
        })?;
        let p = &s.particles;
        check_columns(
            "particles",
            p.len(),
            &[
                p.velocity.len(),
                p.temperature.len(),
                p.mass.len(),
                p.size.len(),
                p.age.len(),
                p.free.len(),
                p.origin.len(),
                p.style.len(),
            ],
        )?;
        check(
            !s.styles.is_empty()
                && s.styles.len() <= MAX_FLAME_STYLES
                && s.styles.iter().all(FlameStyle::is_finite)
                && s.styles[0] == FlameStyle::of(&s.settings),
            || {
                format!(
                    "{} flame styles, or one not finite, or style 0 not the settings'",
                    s.styles.len()
                )
            },
        )?;
        check(
            p.style.iter().all(|&k| usize::from(k) < s.styles.len()),
            || "a particle has a style past the table".into(),
        )?;
        check(
            p.position.iter().all(|v| v.is_finite()) && p.velocity.iter().all(|v| v.is_finite()),
            || "a particle has a non-finite position or velocity".into(),
        )?;
        check_finite(
            "particles",
            p.temperature
                .iter()
                .chain(&p.mass)
                .chain(&p.size)
                .chain(&p.age),
        )?;
        if let Some(m) = &s.motion {
            check(
                m.moved == m.dead.len() as u64 && m.dead.len() <= p.len(),
                || {
                    format!(
                        "a motion step moved {} of {} particles with {} death flags",
                        m.moved,
                        p.len(),
                        m.dead.len()
                    )
                },
            )?;
            // The step's constants are what the settings and time made of them (any
            // value moves particles without a panic); only the time step was checked.
            check(m.motion.dt > 0.0 && m.motion.dt.is_finite(), || {
                format!("a motion step has time step {}", m.motion.dt)
            })?;
            check(m.styles.len() == s.styles.len(), || {
                format!(
                    "a motion step has constants of {} styles for {}",
                    m.styles.len(),
                    s.styles.len()
                )
            })?;
        }
        Ok(())
    }

    /// Changes the settings from the next step on. The random streams keep going (the seed
    /// given at [`Flames::new`] stays); a smaller capacity only stops new emissions until
    /// enough particles die.
    pub fn set_settings(&mut self, settings: FlameSettings) {
        let seed = self.settings.seed;
        self.settings = FlameSettings { seed, ..settings }.or_defaults();
        self.styles[0] = FlameStyle::of(&self.settings);
    }

    /// Puts `style` in the table at `id` (1 to [`MAX_FLAME_STYLES`] − 1; the table grows to
    /// it, gaps taking style 0). Particles of that style move and look by it from the next
    /// motion step on, those alive included.
    ///
    /// ```
    /// use mesh_fire::*;
    /// let mut flames = Flames::new(FlameSettings::default());
    /// let blue = FlameStyle { ramp: FlameRamp([[0.0, 0.0, 0.1]; 5]), ..Default::default() };
    /// flames.set_style(3, blue).unwrap();
    /// assert_eq!(flames.styles().len(), 4);
    /// assert_eq!(flames.style(3), Some(&blue));
    /// assert_eq!(flames.set_style(0, blue), Err(FlameStyleError::Reserved));
    /// ```
    pub fn set_style(
        &mut self,
        id: FlameStyleId,
        style: FlameStyle,
    ) -> Result<(), FlameStyleError> {
        let k = usize::from(id);
        if k == 0 {
            return Err(FlameStyleError::Reserved);
        }
        if k >= MAX_FLAME_STYLES {
            return Err(FlameStyleError::OutOfRange(id));
        }
        if !style.is_finite() {
            return Err(FlameStyleError::NonFinite);
        }
        if self.styles.len() <= k {
            self.styles.resize(k + 1, self.styles[0]);
        }
        self.styles[k] = style;
        Ok(())
    }

    /// The style at `id`, if the table has one.
    pub fn style(&self, id: FlameStyleId) -> Option<&FlameStyle> {
        self.styles.get(usize::from(id))
    }

    /// The style table (style 0 first: the settings').
    pub fn styles(&self) -> &[FlameStyle] {
        &self.styles
    }

    /// The colour of particle `i` (linear RGB): its temperature through its style's ramp.
    pub fn particle_colour(&self, i: usize) -> Option<[f32; 3]> {
        let p = &self.particles;
        let style = self.style(*p.style.get(i)?)?;
        Some(style.ramp.colour(p.temperature[i]))
    }

    /// The settings in force.
    pub fn settings(&self) -> &FlameSettings {
        &self.settings
    }

    /// Advances the particles by `dt` over `fire` (its surface's `grid`), in `wind`. The
    /// surface's frame is the particles' frame.
    pub fn step(
        &mut self,
        fire: &mut FireSim,
        grid: &ClosestPointGrid,
        wind: &dyn WindSource,
        dt: f32,
    ) {
        let time = fire.time();
        let mut targets = [FlameTarget {
            fire,
            grid,
            transform: Affine3A::IDENTITY,
            id: 0,
        }];
        self.step_world(&mut targets, wind, time, dt);
    }

    /// Advances world-space particles by `dt` over several flammable surfaces, each placed
    /// by its rigid `transform` (local → world; it may change between steps). Every surface
    /// emits from its burning vertices; every particle is tested against each surface whose
    /// grid box it is in (the broad phase), in that surface's frame — so a fire on one
    /// surface can light another. `wind` is sampled in world space at `time`.
    ///
    /// This is the three stages [`Flames::emit`], [`Flames::simulate`] and
    /// [`Flames::ignite_touched`] in order.
    pub fn step_world(
        &mut self,
        targets: &mut [FlameTarget<'_>],
        wind: &dyn WindSource,
        time: f32,
        dt: f32,
    ) {
        self.emit(targets, dt);
        self.simulate(targets, wind, time, dt);
        self.ignite_touched(targets);
    }

    /// Stage 1: every target emits `emission_rate · dt` particles per burning vertex (on
    /// average; the fraction is drawn from the seeded RNG), in style 0 (sources of their own
    /// rate, size and style: [`Flames::emit_from_sites`]).
    pub fn emit(&mut self, targets: &[FlameTarget<'_>], dt: f32) {
        if dt.is_nan() || dt <= 0.0 || !dt.is_finite() {
            return;
        }
        let mut sites = std::mem::take(&mut self.sites);
        let emission = Emission::of(&self.settings);
        for t in targets {
            sites.capture(t.fire);
            self.emit_sites(&sites, t.transform, t.id, emission, dt);
        }
        self.sites = sites;
    }

    /// [`Flames::emit`] from sites captured earlier ([`EmberSites::capture`]): the same
    /// particles as emitting from the fires they were captured from.
    pub fn emit_from_sites(&mut self, sources: &[EmberSource<'_>], dt: f32) {
        if dt.is_nan() || dt <= 0.0 || !dt.is_finite() {
            return;
        }
        for s in sources {
            self.emit_sites(s.sites, s.transform, s.id, s.emission, dt);
        }
    }

    /// Stage 2: moves, cools and fades every particle, pushes those that touch a surface
    /// back out and records the hot, free ones that touched unburnt ground (lit by
    /// [`Flames::ignite_touched`]); the dead are dropped (their slots filled from the end of
    /// the pool).
    ///
    /// The same as [`Flames::move_particles`] then [`Flames::finish_motion`] (which a host
    /// may split to overlap the motion of the older particles with other work).
    pub fn simulate(
        &mut self,
        targets: &[FlameTarget<'_>],
        wind: &dyn WindSource,
        time: f32,
        dt: f32,
    ) {
        self.complete_motion(targets, wind, time, dt);
    }

    /// Stage 2, first part: starts this step's motion and moves the particles alive now,
    /// exactly as [`Flames::simulate`] would (same random walk, same touches), but keeps the
    /// dead until [`Flames::finish_motion`]. Particles emitted or spawned after it are moved
    /// by `finish_motion`. Motion reads only the grids, their placement and the wind, never
    /// a fire, so a host can run it while the fronts advance (the plugin does) and emit
    /// afterwards: the result is bit-identical to emitting first and simulating.
    ///
    /// Called again before `finish_motion`, it moves the particles added since.
    ///
    /// ```
    /// use std::sync::Arc;
    /// use glam::{Affine3A, Vec3};
    /// use mesh_fire::*;
    /// let surface = Arc::new(Surface::from_mesh(&shapes::icosphere(3)).unwrap());
    /// let grid = ClosestPointGrid::build(&surface, CptSettings::default());
    /// let mut fire = FireSim::new(surface, FireSimSettings::default()).unwrap();
    /// fire.ignite(IgnitionSite::Vertex(0)).unwrap();
    /// let mut flames = Flames::new(FlameSettings::default());
    /// let wind = UniformWind(Vec3::ZERO);
    /// let placed = [PlacedGrid { grid: &grid, transform: Affine3A::IDENTITY, id: 0 }];
    /// for _ in 0..30 {
    ///     let time = fire.time();
    ///     flames.move_particles(&placed, &wind, time, fire.dt()); // (could overlap the fronts)
    ///     fire.step();
    ///     let targets = [FlameTarget { fire: &mut fire, grid: &grid, transform: Affine3A::IDENTITY, id: 0 }];
    ///     flames.emit(&targets, 1.0 / 60.0);
    ///     flames.finish_motion(&placed, &wind, time, 1.0 / 60.0);
    /// }
    /// assert!(flames.particles().len() > 0);
    /// ```
    pub fn move_particles(
        &mut self,
        grids: &[PlacedGrid<'_>],
        wind: &dyn WindSource,
        time: f32,
        dt: f32,
    ) {
        self.move_first_particles(grids, wind, time, dt, usize::MAX);
    }

    /// [`Flames::move_particles`] for no more than the first `count` particles (those
    /// already moved in this step count too); the rest move in a later call or in
    /// [`Flames::finish_motion`]. The result is the same however the motion is split, so a
    /// host can balance the part that overlaps other work against the part that does not.
    ///
    /// ```
    /// # use std::sync::Arc;
    /// # use glam::{Affine3A, Vec3};
    /// # use mesh_fire::*;
    /// # let surface = Arc::new(Surface::from_mesh(&shapes::icosphere(2)).unwrap());
    /// # let grid = ClosestPointGrid::build(&surface, CptSettings::default());
    /// let mut flames = Flames::new(FlameSettings::default());
    /// for k in 0..100 {
    ///     flames.spawn(Vec3::new(0.0, 1.5 + k as f32 * 0.01, 0.0), Vec3::ZERO);
    /// }
    /// let mut whole = flames.clone();
    /// let placed = [PlacedGrid { grid: &grid, transform: Affine3A::IDENTITY, id: 0 }];
    /// let wind = UniformWind(Vec3::X);
    /// flames.move_first_particles(&placed, &wind, 0.0, 0.02, 30);
    /// flames.finish_motion(&placed, &wind, 0.0, 0.02);
    /// whole.finish_motion(&placed, &wind, 0.0, 0.02);
    /// assert_eq!(flames.particles(), whole.particles());
    /// ```
    pub fn move_first_particles(
        &mut self,
        grids: &[PlacedGrid<'_>],
        wind: &dyn WindSource,
        time: f32,
        dt: f32,
        count: usize,
    ) {
        if self.begin_motion(grids, wind, time, dt) {
            self.motion_pass(grids, wind, count);
        }
    }

    /// Particles moved so far in this motion step (0 when none is in progress).
    pub fn moved_particles(&self) -> usize {
        if self.motion.is_some() { self.moved } else { 0 }
    }

    /// Stage 2, last part: moves the particles added since [`Flames::move_particles`]
    /// (with that step's time and `dt`; `grids` must be placed as they were there) and drops
    /// the dead. Without a `move_particles` before it, it is [`Flames::simulate`].
    pub fn finish_motion(
        &mut self,
        grids: &[PlacedGrid<'_>],
        wind: &dyn WindSource,
        time: f32,
        dt: f32,
    ) {
        self.complete_motion(grids, wind, time, dt);
    }

    /// Starts the step's motion unless it has started, moves every particle not yet moved
    /// and drops the dead.
    fn complete_motion<P: Placed>(
        &mut self,
        targets: &[P],
        wind: &dyn WindSource,
        time: f32,
        dt: f32,
    ) {
        if self.begin_motion(targets, wind, time, dt) {
            self.motion_pass(targets, wind, usize::MAX);
            self.end_motion();
        }
    }

    /// Whether a motion step is between [`Flames::move_particles`] and
    /// [`Flames::finish_motion`] (its dead are still in the pool).
    pub fn is_moving(&self) -> bool {
        self.motion.is_some()
    }

    /// Starts a motion step unless one is in progress; false when there is nothing to do
    /// (a bad `dt`).
    fn begin_motion<P: Placed>(
        &mut self,
        targets: &[P],
        wind: &dyn WindSource,
        time: f32,
        dt: f32,
    ) -> bool {
        if self.motion.is_some() {
            return true;
        }
        for found in &mut self.contacts {
            found.clear();
        }
        self.contact_lists = 0;
        self.moved = 0;
        self.dead.clear();
        if dt.is_nan() || dt <= 0.0 || !dt.is_finite() {
            return false;
        }
        // Clearances hold while every target stays where it was.
        let keys = targets.iter().map(|t| {
            let t = t.as_placed();
            let m = t.transform.to_cols_array().map(f32::to_bits);
            (t.id, m, std::ptr::from_ref(t.grid) as usize)
        });
        let unmoved = self.skip_lookups && keys.clone().eq(self.clearance_keys.iter().copied());
        if !unmoved {
            self.clearance_keys.clear();
            self.clearance_keys.extend(keys);
            self.clearance.clear();
        }
        let s = self.settings;
        self.style_motion.clear();
        self.style_motion
            .extend(self.styles.iter().map(|style| StyleMotion::new(style, dt)));
        self.motion = Some(Motion {
            up: s.up.normalize_or(Vec3::Y),
            relax: 1.0 - (-s.drag * dt).exp(),
            fade: (-s.fading * dt).exp(),
            jitter: s.diffusion * dt.sqrt(),
            dt,
            time,
            wind: wind.uniform(time).filter(|w| w.is_finite()),
            // A counter-based stream: the same walk whatever the thread count.
            stream: self.settings.seed ^ self.steps.wrapping_mul(0x9E37_79B9_7F4A_7C15),
        });
        self.steps += 1;
        true
    }

    /// Moves the particles not yet moved in this motion step, in parallel chunks; deaths
    /// and touches are only recorded.
    fn motion_pass<P: Placed>(&mut self, targets: &[P], wind: &dyn WindSource, end: usize) {
        let Some(consts) = self.motion else {
            return;
        };
        let len = self.particles.len();
        let n = end.min(len).max(self.moved.min(len));
        let from = self.moved.min(n);
        self.moved = n;
        // New particles (emitted or spawned since) have no clearance; the dead mask grows.
        self.clearance.resize(len, 0.0);
        self.dead.resize(n, false);
        if from == n {
            return;
        }
        // Broad phase: each grid's box in world space, and the inverse transforms.
        let mut boxes = std::mem::take(&mut self.boxes);
        boxes.clear();
        boxes.extend(targets.iter().map(|t| {
            let PlacedGrid {
                grid, transform, ..
            } = t.as_placed();
            let (lo, hi) = grid_box(grid);
            let corners = (0..8).map(|k| {
                Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                )
            });
            let (mut wlo, mut whi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
            for c in corners {
                let w = transform.transform_point3(c);
                wlo = wlo.min(w);
                whi = whi.max(w);
            }
            GridBounds {
                world: (wlo, whi),
                local: (lo, hi),
                to_local: transform.inverse(),
                scale: smallest_scale(transform),
            }
        }));
        let s = self.settings;
        // (Padded by what a push-out may move a particle: see `advance_particle`.)
        let broad = &mut self.broad;
        if self.bin_boxes {
            broad.rebuild(boxes.iter().map(|b| b.world), 2.0 * s.contact_distance);
        } else {
            broad.rebuild(std::iter::empty::<(Vec3, Vec3)>(), 0.0);
            broad.sweep_all(boxes.len());
        }
        let broad = &self.broad;
        // In parallel chunks: move, decay, touch. Ignitions are only recorded, each chunk in
        // its own list, after the lists of earlier passes (so they stay in particle order).
        // (More chunks than threads when parallel: a thread the OS preempts for other work
        // leaves its chunks to the others instead of holding up the pass.)
        let threads = match s.threads {
            0 | 1 => 1,
            t => t * CHUNKS_PER_THREAD,
        }
        .clamp(1, MAX_CHUNKS)
        .min(n - from);
        let chunk = (n - from).div_ceil(threads).max(1);
        let first_list = self.contact_lists;
        self.contact_lists += threads;
        if self.contacts.len() < self.contact_lists {
            self.contacts.resize_with(self.contact_lists, Vec::new);
        }
        {
            let p = &mut self.particles;
            let columns = p.position[from..n]
                .chunks_mut(chunk)
                .zip(p.velocity[from..n].chunks_mut(chunk))
                .zip(p.temperature[from..n].chunks_mut(chunk))
                .zip(p.mass[from..n].chunks_mut(chunk))
                .zip(p.size[from..n].chunks_mut(chunk))
                .zip(p.age[from..n].chunks_mut(chunk))
                .zip(p.free[from..n].chunks_mut(chunk))
                .zip(self.clearance[from..n].chunks_mut(chunk))
                .zip(self.dead[from..n].chunks_mut(chunk))
                .zip(self.contacts[first_list..].iter_mut())
                .enumerate();
            let (boxes, shared, origins): (&[_], &[P], &[u32]) = (&boxes, targets, &p.origin);
            let styles = (&self.style_motion[..], &p.style[..]);
            let boxes = (boxes, broad);
            let consts = &consts;
            let mut works = [const { None }; MAX_CHUNKS];
            for (c, (((((((((pos, vel), temp), mass), size), age), free), clear), dead), found)) in
                columns
            {
                let work = move || {
                    let start = from + c * chunk;
                    move_chunk(
                        (pos, vel, temp, mass, size, age, free, clear),
                        dead,
                        found,
                        start,
                        (&s, consts, boxes, shared, wind, origins, styles),
                    );
                };
                works[c] = Some(work);
            }
            self.pool.run_each(works);
        }
        self.boxes = boxes;
    }

    /// Ends the motion step: drops the dead.
    fn end_motion(&mut self) {
        self.motion = None;
        self.moved = 0;
        let dead = std::mem::take(&mut self.dead);
        if dead.contains(&true) {
            self.particles.retain_alive(&dead, &mut self.clearance);
        }
        self.dead = dead;
        self.dead.clear();
    }

    /// Stage 3: lights a front where each particle recorded by the latest
    /// [`Flames::simulate`] touched unburnt ground, in particle order (so the result does not
    /// depend on the thread count). `targets` must be the ones given to `simulate`. Returns
    /// the fronts started, also kept in [`Flames::ignited_fronts`] until the next call.
    pub fn ignite_touched(&mut self, targets: &mut [FlameTarget<'_>]) -> &[FlameIgnition] {
        self.ignited.clear();
        for found in &mut self.contacts {
            for (origin, k, point) in found.drain(..) {
                let Some(target) = targets.get_mut(k) else {
                    continue;
                };
                if let Ok(Ignition::Started(front)) =
                    target.fire.ignite(IgnitionSite::Surface(point))
                {
                    self.ignited.push(FlameIgnition {
                        target: k,
                        front,
                        origin,
                    });
                    self.stats.ignitions += 1;
                }
            }
        }
        &self.ignited
    }

    /// Stage 3 for hosts that light fronts themselves: the contacts recorded by the latest
    /// motion step, in particle order (as [`Flames::ignite_touched`] would light them),
    /// moved into `out` (cleared first). Count the fronts they start with
    /// [`Flames::count_ignitions`].
    pub fn take_contacts(&mut self, out: &mut Vec<FlameContact>) {
        out.clear();
        self.ignited.clear();
        for found in &mut self.contacts {
            out.extend(found.drain(..).map(|(origin, target, point)| FlameContact {
                target,
                point,
                origin,
            }));
        }
    }

    /// Counts `n` fronts started from [`Flames::take_contacts`] in [`FlameStats::ignitions`].
    pub fn count_ignitions(&mut self, n: u64) {
        self.stats.ignitions += n;
    }

    /// Removes the particles within `radius` of `center` (an extinguisher's spray). Returns
    /// how many.
    pub fn extinguish(&mut self, center: Vec3, radius: f32) -> usize {
        let r2 = radius * radius;
        let n = self.particles.len();
        // Between the motion stages `dead` flags this step's deaths among the particles
        // moved so far; otherwise it is empty.
        let mut dead = std::mem::take(&mut self.dead);
        let flagged = dead.len().min(n);
        dead.resize(n, false);
        let mut killed = 0;
        for (d, p) in dead.iter_mut().zip(&self.particles.position) {
            if !*d && p.distance_squared(center) <= r2 {
                *d = true;
                killed += 1;
            }
        }
        if killed > 0 {
            let moved = self.moved.min(n);
            self.moved = dead[..moved].iter().filter(|&&d| !d).count();
            // (The survivors' clearances still hold: they move along.)
            self.particles.retain_alive(&dead, &mut self.clearance);
            dead.clear();
            dead.resize(self.moved, false);
        } else {
            dead.truncate(flagged);
        }
        self.dead = dead;
        killed
    }

    /// Adds one particle (a spark from gameplay, say) at `position` with `velocity`, at the
    /// initial temperature. Returns false (and counts a drop) when the pool is full.
    pub fn spawn(&mut self, position: Vec3, velocity: Vec3) -> bool {
        let size = self.settings.initial_size;
        self.push_particle(position, velocity, size, NO_ORIGIN, 0)
    }

    /// Appends a particle at the initial temperature and full mass, and counts it; false
    /// (and a drop counted) when the pool is full or a value is not finite.
    fn push_particle(
        &mut self,
        position: Vec3,
        velocity: Vec3,
        size: f32,
        origin: u32,
        style: FlameStyleId,
    ) -> bool {
        if self.particles.len() >= self.settings.capacity
            || !position.is_finite()
            || !velocity.is_finite()
        {
            self.stats.dropped += 1;
            return false;
        }
        self.stats.emitted += 1;
        let p = &mut self.particles;
        p.position.push(position);
        p.velocity.push(velocity);
        p.temperature.push(self.settings.initial_temperature);
        p.mass.push(1.0);
        p.size.push(size);
        p.age.push(0.0);
        p.free.push(false);
        p.origin.push(origin);
        // (A style past the table moves and looks as style 0.)
        p.style.push(if usize::from(style) < self.styles.len() {
            style
        } else {
            0
        });
        true
    }

    fn emit_sites(
        &mut self,
        sites: &EmberSites,
        transform: Affine3A,
        origin: u32,
        emission: Emission,
        dt: f32,
    ) {
        let expected = emission.rate * dt;
        if !(expected > 0.0 && expected.is_finite()) {
            return;
        }
        let emission = Emission {
            size: if emission.size.is_finite() {
                emission.size
            } else {
                self.settings.initial_size
            },
            ..emission
        };
        let count = sites.len();
        let whole = expected as u32; // positive: truncation is floor
        let frac = f64::from(expected - whole as f32);
        if whole > 0 {
            for k in 0..count {
                self.emit_at(sites, k, whole, transform, (origin, emission));
            }
        }
        // One more particle with probability `frac` per burning vertex: the vertices that
        // get one are found by geometric skipping through the list (one draw per extra
        // particle instead of one per vertex; same distribution).
        if frac > 0.0 && count > 0 {
            let log_q = (1.0 - frac).ln();
            let mut k = 0usize;
            loop {
                let u: f64 = self.rng.random_range(f64::MIN_POSITIVE..1.0);
                let gap = u.ln() / log_q;
                let remaining = (count - k.min(count)) as f64;
                // A probability too small for f64 gives ln(1) = 0 and an infinite gap.
                if gap.is_nan() || gap < 0.0 || gap >= remaining {
                    break;
                }
                k += gap as usize;
                self.emit_at(sites, k, 1, transform, (origin, emission));
                k += 1;
            }
        }
    }

    /// Emits `n` particles just off burning site `k`.
    fn emit_at(
        &mut self,
        sites: &EmberSites,
        k: usize,
        n: u32,
        transform: Affine3A,
        (origin, emission): (u32, Emission),
    ) {
        let (Some(&base), Some(&normal)) = (sites.positions.get(k), sites.normals.get(k)) else {
            return;
        };
        let s = self.settings;
        let base = transform.transform_point3(base);
        let normal = transform.transform_vector3(normal);
        for i in 0..n {
            if self.particles.len() >= s.capacity {
                // Full: count the rest as dropped without drawing their offsets.
                self.stats.dropped += u64::from(n - i);
                break;
            }
            let offset = Vec3::new(
                self.rng.random_range(-1.0..1.0),
                self.rng.random_range(-1.0..1.0),
                self.rng.random_range(-1.0..1.0),
            ) * (0.5 * s.contact_distance);
            let position = base + normal * (2.0 * s.contact_distance) + offset;
            let (size, style) = (emission.size, emission.style);
            self.push_particle(position, normal * 0.1, size, origin, style);
        }
    }
}

/// Per-step constants of particle motion.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct Motion {
    up: Vec3,
    // (Whatever the settings make of these, NaN included, is what the step uses: saved as is.)
    #[cfg_attr(feature = "serde", serde(with = "crate::snapshot::nonfinite::scalar"))]
    relax: f32,
    #[cfg_attr(feature = "serde", serde(with = "crate::snapshot::nonfinite::scalar"))]
    fade: f32,
    #[cfg_attr(feature = "serde", serde(with = "crate::snapshot::nonfinite::scalar"))]
    jitter: f32,
    pub(crate) dt: f32,
    #[cfg_attr(feature = "serde", serde(with = "crate::snapshot::nonfinite::scalar"))]
    time: f32,
    /// The wind when it is the same everywhere ([`WindSource::uniform`]) and finite (a
    /// non-finite one is sampled per particle, which gives the same values).
    wind: Option<Vec3>,
    stream: u64,
}

/// One particle's columns, borrowed.
struct Particle<'a> {
    pos: &'a mut Vec3,
    vel: &'a mut Vec3,
    temp: &'a mut f32,
    mass: &'a mut f32,
    size: &'a mut f32,
    age: &'a mut f32,
    free: &'a mut bool,
    clearance: &'a mut f32,
}

/// A chunk's particle columns: position, velocity, temperature, mass, size, age, free,
/// clearance.
type ChunkColumns<'a> = (
    &'a mut [Vec3],
    &'a mut [Vec3],
    &'a mut [f32],
    &'a mut [f32],
    &'a mut [f32],
    &'a mut [f32],
    &'a mut [bool],
    &'a mut [f32],
);

/// What every chunk of a pass reads: settings, motion constants, target bounds, targets,
/// wind, particle origins, and the style constants with the particles' styles.
type ChunkShared<'a, P> = (
    &'a FlameSettings,
    &'a Motion,
    (&'a [GridBounds], &'a BroadPhase),
    &'a [P],
    &'a dyn WindSource,
    &'a [u32],
    (&'a [StyleMotion], &'a [FlameStyleId]),
);

/// Moves the particles of one chunk (pool index `start` on), marking the dead and recording
/// ignitions in order. A function of its own, not a closure body: its slices are separate
/// arguments, which lets the compiler keep them apart (it reloads less in the loop).
#[inline(never)]
fn move_chunk<P: Placed>(
    columns: ChunkColumns<'_>,
    dead: &mut [bool],
    found: &mut Vec<(u32, usize, crate::SurfacePoint)>,
    start: usize,
    (s, consts, boxes, targets, wind, origins, (styles, style_of)): ChunkShared<'_, P>,
) {
    let shared = (s, consts, boxes, targets, wind, origins);
    // (One style, the usual case, is read once rather than per particle.)
    match styles {
        [] => {}
        [only] => move_styled(columns, dead, found, start, shared, |_| only),
        [first, ..] => move_styled(columns, dead, found, start, shared, |index| {
            style_of
                .get(index)
                .and_then(|&k| styles.get(usize::from(k)))
                .unwrap_or(first)
        }),
    }
}

/// [`move_chunk`]'s loop, with `style_at` giving a particle's style constants by pool index.
#[inline(always)]
#[allow(clippy::type_complexity)]
fn move_styled<'s, P: Placed>(
    (pos, vel, temp, mass, size, age, free, clear): ChunkColumns<'_>,
    dead: &mut [bool],
    found: &mut Vec<(u32, usize, crate::SurfacePoint)>,
    start: usize,
    (s, consts, boxes, targets, wind, origins): (
        &FlameSettings,
        &Motion,
        (&[GridBounds], &BroadPhase),
        &[P],
        &dyn WindSource,
        &[u32],
    ),
    style_at: impl Fn(usize) -> &'s StyleMotion,
) {
    for k in 0..pos.len() {
        let particle = Particle {
            pos: &mut pos[k],
            vel: &mut vel[k],
            temp: &mut temp[k],
            mass: &mut mass[k],
            size: &mut size[k],
            age: &mut age[k],
            free: &mut free[k],
            clearance: &mut clear[k],
        };
        let index = start + k;
        match advance_particle(
            particle,
            index,
            origins[index],
            s,
            (consts, style_at(index)),
            boxes,
            targets,
            wind,
        ) {
            Fate::Dies => dead[k] = true,
            Fate::Lives => {}
            Fate::Ignites(target, point) => found.push((origins[index], target, point)),
        }
    }
}

/// What became of a particle this step.
enum Fate {
    Lives,
    Dies,
    /// It touched unburnt-looking ground of target `.0` at `.1`, hot and free.
    Ignites(usize, crate::SurfacePoint),
}

/// A target's grid box, in world space (the broad phase) and its own, with the world →
/// local transform and the transform's smallest length scale (see [`smallest_scale`]).
#[derive(Clone, Copy, Debug)]
struct GridBounds {
    world: (Vec3, Vec3),
    local: (Vec3, Vec3),
    to_local: Affine3A,
    scale: f32,
}

/// Moves, cools and tests one particle against the surfaces (`boxes`: each target's
/// bounds).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn advance_particle<P: Placed>(
    p: Particle<'_>,
    index: usize,
    origin: u32,
    s: &FlameSettings,
    (m, style): (&Motion, &StyleMotion),
    (boxes, broad): (&[GridBounds], &BroadPhase),
    targets: &[P],
    wind: &dyn WindSource,
) -> Fate {
    let w = m.wind.unwrap_or_else(|| wind.sample(*p.pos, m.time));
    let mut v = *p.vel;
    v += (w - v) * m.relax + m.up * (style.buoyancy * *p.temp * m.dt);
    let walk = unit_cube(mix(
        m.stream ^ (index as u64).wrapping_mul(0xD1B5_4A32_D192_ED03)
    )) * m.jitter;
    let mut pos = *p.pos + v * m.dt + walk;
    *p.temp *= style.cool;
    *p.mass *= m.fade;
    *p.size += s.growth * m.dt;
    *p.age += m.dt;
    if *p.temp < s.death_temperature || !pos.is_finite() {
        return Fate::Dies;
    }
    // A particle that cannot have reached any surface (nor, still in its birth region, left
    // it) since its clearance was measured skips the lookups: they could only have found it
    // out of contact and its birth state unchanged (the outcome is the same either way).
    // The L1 length bounds the travel from above without a square root.
    let step = (pos - *p.pos).abs();
    let left = *p.clearance - (step.x + step.y + step.z);
    if left > 0.0 {
        *p.clearance = left;
        *p.pos = pos;
        *p.vel = v;
        return Fate::Lives;
    }
    // Nearest distance to its own surface, where the particle is in that surface's grid (for
    // the birth rule: a flame born on one prop may light the prop beside it, however close),
    // and how far it may go before it could touch a surface or enter another grid.
    let mut nearest = f32::INFINITY;
    let mut clearance = f32::INFINITY;
    // How far it may go and surely stay in its birth region: within birth clearance of the
    // surface of one grid, inside that grid.
    let mut unborn = 0.0f32;
    let mut fate = Fate::Lives;
    // The boxes the particle may be in, in box order; the others are at least `beyond`
    // away. While a push-out keeps it in its broad-phase cell the list holds; once one
    // moves it out, every later box is tested (as if there were no broad phase).
    let (candidates, cell, beyond) = broad.near(pos);
    clearance = clearance.min(beyond);
    let mut order = match candidates {
        Candidates::All(n) => BoxOrder::Sweep { next: 0, count: n },
        Candidates::Listed(run) => BoxOrder::Listed { run, cursor: 0 },
    };
    loop {
        let k = match &mut order {
            BoxOrder::Listed { run, cursor } => {
                let Some(&k) = run.get(*cursor) else { break };
                *cursor += 1;
                k as usize
            }
            BoxOrder::Sweep { next, count } => {
                if *next >= *count {
                    break;
                }
                *next += 1;
                *next - 1
            }
        };
        let (Some(bounds), Some(target)) = (boxes.get(k), targets.get(k)) else {
            break;
        };
        let ((lo, hi), (glo, ghi)) = (bounds.world, bounds.local);
        let (to_local, scale) = (bounds.to_local, bounds.scale);
        let PlacedGrid {
            grid,
            transform: to_world,
            id,
        } = target.as_placed();
        // (A spark from gameplay has no surface of its own: every surface is its birth's.)
        let own = origin == NO_ORIGIN || id == origin;
        if pos.cmplt(lo).any() || pos.cmpgt(hi).any() {
            clearance = clearance.min(box_distance(pos, lo, hi));
            continue;
        }
        let local = to_local.transform_point3(pos);
        let Some(distance) = grid.distance(local) else {
            clearance = clearance.min(box_distance(local, glo, ghi) * scale);
            continue;
        };
        if own {
            nearest = nearest.min(distance);
        }
        if own && !*p.free && distance <= s.birth_clearance {
            let inside = (local - glo).min(ghi - local).min_element();
            unborn =
                unborn.max(((s.birth_clearance - distance) / GRID_LIPSCHITZ).min(inside) * scale);
        }
        if distance >= s.contact_distance {
            clearance = clearance.min((distance - s.contact_distance) / GRID_LIPSCHITZ * scale);
            continue;
        }
        clearance = 0.0;
        // Only a free, hot particle can light the ground: look up where only then.
        let touched = if *p.free
            && style.lights_fires
            && *p.temp >= s.ignition_temperature
            && matches!(fate, Fate::Lives)
        {
            grid.sample(local).map(|c| c.closest)
        } else {
            None
        };
        let (out, outward) = grid.push_out_along_gradient(local, s.contact_distance);
        pos = to_world.transform_point3(out);
        // Slide along the surface: drop the velocity into it.
        if let Some(g) = outward {
            let n = to_world.transform_vector3(g).normalize_or_zero();
            v -= n * v.dot(n).min(0.0);
        }
        if let (BoxOrder::Listed { .. }, Some(c)) = (&order, cell)
            && !broad.in_cell(pos, c)
        {
            order = BoxOrder::Sweep {
                next: k + 1,
                count: boxes.len().min(targets.len()),
            };
        }
        if let Some(point) = touched {
            fate = Fate::Ignites(k, point);
        }
    }
    if nearest > s.birth_clearance {
        *p.free = true;
    }
    if !*p.free {
        clearance = clearance.min(unborn);
    }
    // (Rounding margin.)
    *p.clearance = if clearance.is_finite() {
        clearance * 0.99
    } else {
        0.0
    };
    *p.pos = pos;
    *p.vel = v;
    fate
}

/// Which boxes a particle is tested against, in box order: those its broad-phase cell
/// lists, or every box from `next` on.
enum BoxOrder<'a> {
    Listed { run: &'a [u32], cursor: usize },
    Sweep { next: usize, count: usize },
}

/// A bound on how fast a closest-point grid's interpolated distance changes along a path,
/// per unit of the path's L1 length (which is how particle travel is measured): each partial
/// derivative of a trilinear interpolation is a blend of neighbouring nodes' differences
/// along that axis, at most one cell per cell for a distance field, so the change is at most
/// |Δx| + |Δy| + |Δz|. The margin covers nodes whose closest point the grid's propagation
/// found only approximately.
const GRID_LIPSCHITZ: f32 = 1.25;

/// Distance from `p` to the box `[lo, hi]` (0 inside).
#[inline]
fn box_distance(p: Vec3, lo: Vec3, hi: Vec3) -> f32 {
    (lo - p).max(p - hi).max(Vec3::ZERO).length()
}

/// A grid's box in its local frame.
fn grid_box(grid: &ClosestPointGrid) -> (Vec3, Vec3) {
    let lo = grid.origin();
    (lo, lo + (grid.dims().as_vec3() - 1.0) * grid.cell_size())
}

/// The smallest factor by which `transform` scales lengths, when it is a similarity
/// (rotation, translation, per-axis scale along its own axes); 0 otherwise (sheared
/// transforms get no lookup skipping near their surface).
fn smallest_scale(transform: Affine3A) -> f32 {
    let m = transform.matrix3;
    let (x, y, z) = (
        Vec3::from(m.x_axis),
        Vec3::from(m.y_axis),
        Vec3::from(m.z_axis),
    );
    let orthogonal = |a: Vec3, b: Vec3| a.dot(b).abs() <= 1e-4 * a.length() * b.length();
    if orthogonal(x, y) && orthogonal(y, z) && orthogonal(x, z) {
        let scale = x.length().min(y.length()).min(z.length());
        if scale.is_finite() { scale } else { 0.0 }
    } else {
        0.0
    }
}

/// SplitMix64's finaliser: a well-mixed 64-bit value from a counter.
#[inline]
fn mix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Three uniform values in `[-1, 1)` from one 64-bit draw (21 bits each): one RNG call per
/// particle per step instead of three.
#[inline]
fn unit_cube(bits: u64) -> Vec3 {
    // (21 bits fit an i32, whose conversion is one instruction; a u64's is several.)
    let unit = |shift: u32| ((bits >> shift) & 0x1F_FFFF) as i32 as f32 * (2.0 / 2_097_152.0) - 1.0;
    Vec3::new(unit(0), unit(21), unit(42))
}

/// Colour of a flame particle of the default style at temperature `t` (linear RGB):
/// white-yellow when hottest, through orange and red, to dark smoke as it cools
/// ([`FlameRamp::FIRE`]).
///
/// ```
/// let hot = mesh_fire::flame_colour(1.0);
/// let smoke = mesh_fire::flame_colour(0.0);
/// assert!(hot[0] > 0.9 && hot[1] > 0.8);
/// assert!(smoke.iter().all(|&c| c < 0.2));
/// ```
pub fn flame_colour(t: f32) -> [f32; 3] {
    FlameRamp::FIRE.colour(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Compaction keeps exactly the living (each once, with all its columns), whatever the
    /// pattern of deaths: none, all, a prefix, a suffix, scattered, alternating.
    #[test]
    fn compaction_keeps_exactly_the_living() {
        let mut rng = Pcg64::seed_from_u64(7);
        for n in [0usize, 1, 2, 3, 15, 16, 17, 40, 333] {
            let patterns: Vec<Vec<bool>> = vec![
                vec![false; n],
                vec![true; n],
                (0..n).map(|i| i < n / 2).collect(),
                (0..n).map(|i| i >= n / 3).collect(),
                (0..n).map(|i| i % 2 == 0).collect(),
                (0..n).map(|_| rng.random_range(0.0..1.0) < 0.2).collect(),
                (0..n).map(|_| rng.random_range(0.0..1.0) < 0.9).collect(),
            ];
            for dead in patterns {
                let mut pool = FlameParticles::default();
                for i in 0..n {
                    let x = i as f32;
                    pool.position.push(Vec3::splat(x));
                    pool.velocity.push(Vec3::splat(-x));
                    pool.temperature.push(x + 0.5);
                    pool.mass.push(x + 0.25);
                    pool.size.push(x + 0.125);
                    pool.age.push(x + 0.0625);
                    pool.free.push(i % 3 == 0);
                    pool.origin.push(i as u32);
                    pool.style.push((i % 5) as FlameStyleId);
                }
                let mut extra: Vec<f32> = (0..n).map(|i| i as f32 * 10.0).collect();
                pool.retain_alive(&dead, &mut extra);
                let mut kept: Vec<u32> = pool.origin.clone();
                kept.sort_unstable();
                let expected: Vec<u32> = (0..n as u32).filter(|&i| !dead[i as usize]).collect();
                assert_eq!(kept, expected, "n {n}, dead {dead:?}");
                assert_eq!(pool.len(), expected.len());
                for (k, &i) in pool.origin.iter().enumerate() {
                    let x = i as f32;
                    assert_eq!(pool.position[k], Vec3::splat(x));
                    assert_eq!(pool.velocity[k], Vec3::splat(-x));
                    assert_eq!(pool.temperature[k], x + 0.5);
                    assert_eq!(pool.mass[k], x + 0.25);
                    assert_eq!(pool.size[k], x + 0.125);
                    assert_eq!(pool.age[k], x + 0.0625);
                    assert_eq!(pool.style[k], (i % 5) as FlameStyleId);
                    assert_eq!(pool.free[k], i % 3 == 0);
                    assert_eq!(extra[k], x * 10.0);
                }
            }
        }
    }
}
