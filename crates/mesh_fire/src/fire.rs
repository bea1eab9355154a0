//! [`FireSim`]: fire fronts spreading over one surface (paper §2.2, §3.2, §3.3, §3.5, §3.7).
//!
//! Each fixed step:
//! 1. **Advance**: every live sample moves `v·dt` along its straightest geodesic at the
//!    speed law of [`crate::front::speed`]. Starting on a vertex, a sample leaves strictly
//!    inside the corner that holds its direction (see [`crate::geodesic`]).
//! 2. **Burn**: the vertices of every face a sample crossed are tested against the sample's
//!    front line: a vertex `x` behind the line through `p` (direction `d`, speed `v`) and
//!    within the sample's lateral span (3/4 of the gap to its neighbours, at most 1.5
//!    spacings) burnt at `t + (x−p)·d / v` — exact for a straight front on flat ground,
//!    interpolated within the step. A line claims only what it swept in the last two steps
//!    and since its front was lit. Candidates are gathered over the whole step and the
//!    earliest wins, so the result does not depend on sample order. Then the **arrival
//!    relaxation** ([`crate::burn::relax`]) runs: a sample's time later than the
//!    neighbours' estimate by more than a quarter spacing is replaced by the estimate, and
//!    every vertex whose estimate is a spacing's travel overdue burns from it. A vertex's
//!    arrival time and front id never change once set.
//! 3. **Merge**: a face is burnt when its three vertices are. A live sample in a burnt face
//!    dies when a vertex ahead of it was burnt by another front, or by an arm of its own
//!    front heading the other way, or when its own front burnt the whole face
//!    [`SELF_MERGE_STEPS`] steps earlier: that is how fronts merge with each other and with
//!    themselves, and why no ground burns twice.
//! 4. **Resample** each front: remove swallow-tail samples (neighbours whose directions
//!    converge and differ by more than the threshold angle; folds found by a local crossing
//!    scan), delete samples closer than `h_min` to their predecessor (never below the initial
//!    sample count), insert samples where neighbours are farther than `h_max` apart (on the
//!    arc their directions define, projected onto the surface), reconnect two chain ends
//!    separated by dead samples when the ground between them is still unburnt, and grow chain
//!    ends sideways into unburnt shadow (behind holes, along boundaries).
//! 5. **Untangle**: live segments anywhere that cross another live segment (arms of fronts
//!    that ran into each other) kill their endpoints, so every front stays a simple curve.
//!
//! Small unburnt pockets enclosed by burnt ground (where samples died, or that the front
//! passed around) are filled from their neighbours' arrival times.
//!
//! # Why no reachable ground is lost
//! Every rule above that kills, joins or thins samples may leave ground no sample will
//! cross: death on a boundary (a sample reaching an open rim, the bottom of a log), death on
//! burnt ground and the crossing pass (fronts merging, a front pinching off round a handle
//! or a thin ear), swallow-tail pruning (a fold cut out), the ignition loop's seam (a loop
//! lit on a vertex), a non-manifold edge (samples stop there; the other sheets are only
//! reached through its vertices), and thinning. None of them has to be right for the burn
//! to be: **every vertex that burns offers each neighbour still unburnt an arrival time**,
//! a spacing's travel after it burnt (the relaxation's invariant), so the burnt region's
//! boundary always comes to carry finite estimates, and an estimate burns its vertex a
//! spacing's travel after it is due if no sample did. By
//! induction over the vertices of any path through flammable ground from a burnt vertex,
//! every reachable vertex burns; unreachable ones (no flammable path, wet, no fuel) never
//! get an estimate. The fronts stay the fire line wherever they are right, since they burn
//! each vertex first there; where they are not, the burn state is, and the flames rise from
//! it. Growing chain ends and inserting samples only add samples: they cannot lose ground,
//! but they can burn it early — a sample grown a spacing to the side of a chain end starts
//! at the end's time, up to 3/4 of a spacing ahead of the true front in an obstacle's
//! shadow (a measured gap, `tests/accuracy`); and lines claim only ground they swept, so
//! an arm coming the other way never claims ground "passed" before it got there.
//!
//! Measured against exact geodesic distance on fourteen mesh families with fixed and random
//! sources: `tests/accuracy`.
//! ```
//! use std::sync::Arc;
//! use mesh_fire::{shapes, FireSim, FireSimSettings, IgnitionSite, Surface};
//!
//! let sphere = Arc::new(Surface::from_mesh(&shapes::icosphere(3))?);
//! let mut fire = FireSim::new(sphere, FireSimSettings::default())?;
//! fire.ignite(IgnitionSite::Vertex(0))?;
//! while !fire.is_finished() {
//!     fire.step();
//! }
//! assert!(fire.burnt_fraction() > 0.999);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::f32::consts::FRAC_PI_2;
use std::sync::Arc;

use glam::Vec3;
use thiserror::Error;

use crate::burn::BurnState;
use crate::burn::relax::{ArrivalRelaxation, GRACE_SPACINGS, LATE_SPACINGS, RelaxContext};
use crate::front::speed::SpeedLaw;
use crate::front::{Front, FrontId, FrontSamples, FrontView, NO_FRONT, SampleState};
use crate::geodesic::{SurfaceTangent, TraceStop};
use crate::parallel::{HostPool, JobPool};
use crate::snapshot::{
    Candidate, FireSnapshot, RestoreError, SNAPSHOT_FORMAT, SurfaceKey, check, check_columns,
    check_finite,
};
use crate::surface::{QueryError, Surface, SurfacePoint, prefetch};
use crate::wind::{UniformWind, WindSource};

/// A sample in a face its own front burnt dies when all three vertices burnt at least this
/// many steps (plus the time the sample needs to cross one spacing) before now; ground
/// ahead burnt by another front kills it at once. The delay keeps curvature and
/// lateral-span differences between neighbouring samples of one front (a slow upwind
/// sample beside fast ones) from killing a sample that is merely behind its neighbours.
pub const SELF_MERGE_STEPS: f32 = 4.0;
/// Added to cell coordinates so that truncation floors them (positions within a million
/// cells of the origin; farther ones saturate, which only merges buckets).
const CELL_OFFSET: f32 = 1_048_576.0;
/// Farthest a sample moves in one step, in units of `h_max` (faster fronts are clamped, so
/// that no step can trace millions of edge crossings).
pub const MAX_ADVANCE_SPACINGS: f32 = 16.0;
/// Most edge and vertex crossings a sample may make in one step (on a sane mesh a sample
/// makes a handful): a pathological mesh (tiny faces next to huge ones) cannot make a step
/// take seconds. A sample that reaches it stops there and dies, like at a boundary.
pub const MAX_STEP_CROSSINGS: u32 = 4096;
/// Steps between prunings of the burning-vertex list.
const BURNING_PRUNE_STEPS: u64 = 8;
/// How many segments ahead a front segment is tested for crossings.
const LOCAL_CROSSING_SPAN: usize = 16;
/// Most live segments in one chunk of the global crossing pass ([`FireSim::untangle`]).
const UNTANGLE_CHUNK: usize = 8;
/// Largest cluster of unburnt vertices, enclosed by burnt ones, that is filled in.
const ENCLOSED_CLUSTER: usize = 12;
/// Largest unburnt pocket filled where samples died (at boundaries and merges, where
/// fronts leave pockets behind most often).
const POCKET_CLUSTER: usize = 64;
/// Interpolated fuel below which a sample dies (the ground is not flammable).
const MIN_FUEL: f32 = 1e-3;
/// Steps back a sample's front line claims the vertices it passed (module docs, step 2).
const CLAIM_STEPS: f32 = 2.0;
/// Widest lateral span of a sample's front line, in units of `h_max` (gaps wider than two
/// spacings are the relaxation's to fill).
const MAX_SPAN_SPACINGS: f32 = 1.5;
/// Darkening of a vertex just ahead of the front (before it burns), at zero distance.
const SCORCH: f32 = 0.6;

/// Settings of a [`FireSim`]. Lengths are in mesh units, times in seconds.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FireSimSettings {
    /// Base front speed (mesh units per second).
    pub speed: f32,
    /// How strongly wind along the front direction speeds it up (paper eq. 3).
    pub k_wind: f32,
    /// How strongly slope speeds up climbing fronts (paper eq. 4).
    pub k_slope: f32,
    /// Gravity in the surface's local frame (only its direction and size matter for slope).
    pub gravity: Vec3,
    /// Fixed time step; `None` picks `0.5 · h_max / (speed · (1 + k_slope·|g|))`, so a sample
    /// moves at most about half a sample spacing per step.
    pub dt: Option<f32>,
    /// Largest spacing between neighbouring samples; `None` picks
    /// `min(0.75 · mean edge length, bounding-box diagonal / 20)`.
    pub h_max: Option<f32>,
    /// Smallest spacing, as a fraction of `h_max` (below one half, to avoid oscillation).
    pub h_min_fraction: f32,
    /// Swallow-tail threshold: neighbouring directions differing by more than this angle
    /// (radians) remove both samples.
    pub swallow_tail_angle: f32,
    /// Samples of a new front (spread evenly by angle around the ignition point); also the
    /// fewest a front keeps while deleting close samples.
    pub initial_samples: u32,
    /// Seconds a vertex burns per unit of fuel before it burns out.
    pub burn_time: f32,
    /// Seed for the simulation's random choices (flames); fronts themselves are
    /// deterministic.
    pub seed: u64,
}

impl Default for FireSimSettings {
    fn default() -> Self {
        Self {
            speed: 1.0,
            k_wind: 0.5,
            k_slope: 0.0,
            gravity: Vec3::NEG_Y,
            dt: None,
            h_max: None,
            h_min_fraction: 0.4,
            swallow_tail_angle: std::f32::consts::FRAC_PI_2,
            initial_samples: 8,
            burn_time: 5.0,
            seed: 0,
        }
    }
}

/// Why a fire simulation call was rejected.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FireError {
    /// A point, vertex or face was invalid.
    #[error(transparent)]
    Query(#[from] QueryError),
    /// A settings value is out of range.
    #[error("invalid setting {name}: {value}")]
    InvalidSetting {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f32,
    },
    /// A fuel list of the wrong length.
    #[error("fuel has {got} values, the surface has {expected} vertices")]
    FuelLength {
        /// Vertices expected.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A negative or non-finite fuel value.
    #[error("fuel of vertex {vertex} is {value} (need finite and >= 0)")]
    InvalidFuel {
        /// The vertex.
        vertex: usize,
        /// Its value.
        value: f32,
    },
}

/// Where to light a fire.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IgnitionSite {
    /// A welded vertex; samples spread over the vertex's total angle.
    Vertex(u32),
    /// A point on the surface.
    Surface(SurfacePoint),
    /// Any 3-D point (surface-local frame), projected to the closest surface point.
    Point(Vec3),
}

/// What an ignition did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ignition {
    /// A new front started, with this id.
    Started(FrontId),
    /// The ground there has already burnt: nothing happened.
    AlreadyBurnt,
    /// The ground there has no fuel or is wet: nothing happened.
    NotFlammable,
}

/// What one [`FireSim::step`] did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// Simulated time after the step.
    pub time: f32,
    /// Live samples after the step.
    pub live_samples: u32,
    /// Vertices that burnt during the step.
    pub newly_burnt: u32,
    /// Fastest sample speed during the step (0 when every front stalled).
    pub max_speed: f32,
}

/// Fire spreading over one surface: fronts, burn state, and the step that advances them.
pub struct FireSim {
    surface: Arc<Surface>,
    settings: FireSimSettings,
    h_max: f32,
    h_min: f32,
    dt: f32,
    time: f64,
    steps: u64,
    fronts: Vec<Front>,
    samples: FrontSamples,
    next: FrontSamples,
    next_front_id: FrontId,
    next_sample_id: u32,
    burn: BurnState,
    wind: Box<dyn WindSource>,
    vertex_pos: Vec<Vec3>,
    /// Angle-weighted unit normals (flames leave the surface along them).
    vertex_normal: Vec<Vec3>,
    /// In f64: areas of huge faces (coordinates near 1e20 and beyond) overflow f32.
    face_area: Vec<f64>,
    total_area: f64,
    burnt_area: f64,
    reachable: Vec<bool>,
    burning: Vec<u32>,
    /// No vertex of `burning` burns out before this (a lower bound), so pruning the list
    /// before then would remove nothing.
    burning_until: f32,
    /// `Some(f)` while every vertex has fuel `f` (no per-sample interpolation needed).
    uniform_fuel: Option<f32>,
    /// The latest time any vertex stays wet (no wetness lookups before or after).
    wet_until: f32,
    unburnt_reachable: usize,
    max_samples: usize,
    /// Threads [`FireSim::advance_fronts`] may use (results do not depend on it).
    threads: usize,
    /// Where the parallel chunks run.
    pool: HostPool,
    // Scratch, reused every step.
    /// Per chunk of samples advanced together (one per thread).
    advance_scratch: Vec<AdvanceScratch>,
    span: Vec<f32>,
    pending_time: Vec<f32>,
    pending_front: Vec<FrontId>,
    pending_dir: Vec<Vec3>,
    pending_wind: Vec<Vec3>,
    /// Arrival times from burnt neighbours (see [`crate::burn::relax`]).
    relax: ArrivalRelaxation,
    /// Vertices burnt in the commit under way, to offer their neighbours estimates.
    newly: Vec<u32>,
    touched: Vec<u32>,
    later: Vec<u32>,
    enclosed: Vec<u32>,
    checked: Vec<u64>,
    /// Per vertex: how many of the other corners of its faces are unburnt (twice its face
    /// count, less one for each burnt one): the pocket test's unburnt-neighbour count,
    /// without a walk around the vertex.
    unburnt_corners: Vec<u32>,
    /// Flood-fill membership stamps for [`FireSim::collect_enclosed`].
    in_flood: Vec<u32>,
    death_seeds: Vec<u32>,
    flood_id: u32,
    /// Samples a front keeps while resampling, each with its distance to the one before
    /// (NaN where not measured).
    keep: Vec<(u32, f32)>,
    /// Swallow-tail flags per sample, from [`FireSim::prune_swallow_tails`], valid while
    /// `flags_epoch == layout_epoch`.
    flagged: Vec<bool>,
    flags_epoch: u64,
    /// Wind per sample, from [`FireSim::sample_wind`], valid while `wind_epoch == layout_epoch`.
    wind_at: Vec<Vec3>,
    wind_epoch: u64,
    /// Face normal per sample, from the latest advance (a cache for the swallow-tail
    /// test, which would otherwise look faces up all over the mesh), valid while
    /// `normal_epoch == layout_epoch` for the samples it covers.
    normal_at: Vec<Vec3>,
    normal_epoch: u64,
    /// Bumped whenever samples are added, removed or reordered.
    layout_epoch: u64,
    turn: Vec<f32>,
    /// Prefix sums of the front polyline's bends (swallow-tail scratch).
    bend: Vec<f32>,
    /// Per front sample: dead samples before it (swallow-tail scratch).
    dead_before: Vec<u32>,
    doomed: Vec<usize>,
    /// Bucketed live segments for [`FireSim::untangle`].
    grid: SegmentGrid,
    stack: Vec<u32>,
}

impl std::fmt::Debug for FireSim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FireSim")
            .field("time", &self.time)
            .field("steps", &self.steps)
            .field("fronts", &self.fronts.len())
            .field("samples", &self.samples.len())
            .finish_non_exhaustive()
    }
}

impl FireSim {
    /// A fire simulation on `surface`; nothing burns until [`FireSim::ignite`].
    pub fn new(surface: Arc<Surface>, settings: FireSimSettings) -> Result<Self, FireError> {
        check_settings(&settings)?;
        let [lo, hi] = surface.bounds();
        let diagonal = (hi - lo).length();
        let h_max = match settings.h_max {
            Some(h) => h,
            None => (0.75 * surface.mean_edge_length()).min(diagonal / 20.0),
        };
        let dt = match settings.dt {
            Some(dt) => dt,
            None => {
                0.5 * h_max
                    / (settings.speed * (1.0 + settings.k_slope.abs() * settings.gravity.length()))
            }
        };
        let vertices = surface.vertex_count();
        let faces = surface.face_count();
        let vertex_pos: Vec<Vec3> = (0..vertices as u32)
            .map(|v| surface.vertex_position(v).unwrap_or(Vec3::ZERO))
            .collect();
        let vertex_normal: Vec<Vec3> = (0..vertices as u32)
            .map(|v| surface.vertex_normal(v).as_vec3())
            .collect();
        let face_area: Vec<f64> = (0..faces as u32)
            .map(|f| match (surface.is_degenerate(f), surface.face(f)) {
                (false, Some([a, b, c])) => {
                    let (a, b, c) = (
                        vertex_pos[a as usize].as_dvec3(),
                        vertex_pos[b as usize].as_dvec3(),
                        vertex_pos[c as usize].as_dvec3(),
                    );
                    0.5 * (b - a).cross(c - a).length()
                }
                _ => 0.0,
            })
            .collect();
        let total_area: f64 = face_area.iter().sum();
        let mut sim = Self {
            h_min: h_max * settings.h_min_fraction,
            h_max,
            dt,
            settings,
            time: 0.0,
            steps: 0,
            fronts: Vec::new(),
            samples: FrontSamples::default(),
            next: FrontSamples::default(),
            next_front_id: 0,
            next_sample_id: 0,
            burn: BurnState::new(vertices, faces),
            wind: Box::new(UniformWind(Vec3::ZERO)),
            vertex_pos,
            vertex_normal,
            face_area,
            total_area,
            burnt_area: 0.0,
            reachable: vec![false; vertices],
            burning: Vec::new(),
            burning_until: f32::INFINITY,
            uniform_fuel: Some(1.0),
            wet_until: f32::NEG_INFINITY,
            unburnt_reachable: 0,
            max_samples: 0,
            threads: 1,
            pool: HostPool::default(),
            advance_scratch: vec![AdvanceScratch::default()],
            span: Vec::new(),
            pending_time: vec![f32::INFINITY; vertices],
            pending_front: vec![NO_FRONT; vertices],
            pending_dir: vec![Vec3::ZERO; vertices],
            pending_wind: vec![Vec3::ZERO; vertices],
            relax: ArrivalRelaxation::new(vertices),
            newly: Vec::new(),
            touched: Vec::new(),
            later: Vec::new(),
            enclosed: Vec::new(),
            checked: vec![u64::MAX; vertices],
            unburnt_corners: Vec::new(),
            in_flood: vec![0; vertices],
            death_seeds: Vec::new(),
            flood_id: 0,
            keep: Vec::new(),
            flagged: Vec::new(),
            flags_epoch: u64::MAX,
            wind_at: Vec::new(),
            wind_epoch: u64::MAX,
            normal_at: Vec::new(),
            normal_epoch: u64::MAX,
            layout_epoch: 0,
            turn: Vec::new(),
            bend: Vec::new(),
            dead_before: Vec::new(),
            doomed: Vec::new(),
            grid: SegmentGrid::default(),
            stack: Vec::new(),
            surface,
        };
        sim.count_unburnt_corners();
        Ok(sim)
    }

    /// The surface burning.
    pub fn surface(&self) -> &Arc<Surface> {
        &self.surface
    }

    /// The settings in force.
    pub fn settings(&self) -> &FireSimSettings {
        &self.settings
    }

    /// The fixed time step.
    pub fn dt(&self) -> f32 {
        self.dt
    }

    /// Largest and smallest sample spacing in force.
    pub fn spacing(&self) -> (f32, f32) {
        (self.h_min, self.h_max)
    }

    /// Simulated time.
    pub fn time(&self) -> f32 {
        self.time as f32
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Threads [`FireSim::advance_fronts`] spreads the samples over (1 by default: the
    /// core runs on the caller's thread). Large fires (thousands of live samples) move in
    /// chunks on scoped threads; the result is bit-identical whatever the count.
    ///
    /// ```
    /// # use std::sync::Arc;
    /// # use mesh_fire::{FireSim, FireSimSettings, Surface, shapes};
    /// let surface = Arc::new(Surface::from_mesh(&shapes::icosphere(3)).unwrap());
    /// let mut fire = FireSim::new(surface, FireSimSettings::default()).unwrap();
    /// fire.set_threads(4);
    /// assert_eq!(fire.threads(), 4);
    /// fire.set_threads(0); // at least one
    /// assert_eq!(fire.threads(), 1);
    /// ```
    pub fn set_threads(&mut self, threads: usize) {
        self.threads = threads.clamp(1, MAX_THREADS);
    }

    /// Threads [`FireSim::advance_fronts`] may use ([`FireSim::set_threads`]).
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Runs the advance's parallel chunks ([`FireSim::set_threads`]) on `pool` from now on
    /// (`None`: scoped threads of its own). Results never depend on it.
    pub fn set_job_pool(&mut self, pool: Option<std::sync::Arc<dyn JobPool>>) {
        self.pool = HostPool(pool);
    }

    /// The step at which a sample at base speed moves half the largest spacing (less on
    /// slopes): `0.5 · h_max / (speed · (1 + |k_slope| · |gravity|))`, what
    /// [`FireSimSettings::dt`]` = None` picks, for the current spread settings. A host on a
    /// fixed tick of its own can step fronts every `spacing_dt / tick` ticks without losing
    /// accuracy (the tests' error bounds hold at this step).
    ///
    /// ```
    /// use std::sync::Arc;
    /// use mesh_fire::{shapes, FireSim, FireSimSettings, Surface};
    /// let surface = Arc::new(Surface::from_mesh(&shapes::icosphere(3)).unwrap());
    /// let mut fire = FireSim::new(surface, FireSimSettings::default()).unwrap();
    /// assert_eq!(fire.spacing_dt(), fire.dt()); // the default step
    /// let before = fire.spacing_dt();
    /// fire.set_spread(2.0, 0.5, 0.0).unwrap();
    /// assert!((fire.spacing_dt() - before / 2.0).abs() < 1e-6 * before);
    /// ```
    pub fn spacing_dt(&self) -> f32 {
        let s = &self.settings;
        0.5 * self.h_max / (s.speed * (1.0 + s.k_slope.abs() * s.gravity.length()))
    }

    /// Changes the fixed time step (a host whose clock changed rate). Rejects a step that is
    /// not finite and positive.
    pub fn set_dt(&mut self, dt: f32) -> Result<(), FireError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(FireError::InvalidSetting {
                name: "dt",
                value: dt,
            });
        }
        self.dt = dt;
        self.settings.dt = Some(dt);
        Ok(())
    }

    /// Changes how fast fronts spread from the next step on: base `speed` (> 0), `k_wind` and
    /// `k_slope` (paper eq. 4). Rejects non-finite values and leaves the old ones.
    pub fn set_spread(&mut self, speed: f32, k_wind: f32, k_slope: f32) -> Result<(), FireError> {
        for (name, value, ok) in [
            ("speed", speed, speed > 0.0),
            ("k_wind", k_wind, true),
            ("k_slope", k_slope, true),
        ] {
            if !(ok && value.is_finite()) {
                return Err(FireError::InvalidSetting { name, value });
            }
        }
        self.settings.speed = speed;
        self.settings.k_wind = k_wind;
        self.settings.k_slope = k_slope;
        Ok(())
    }

    /// Changes gravity (surface-local frame) for the slope term from the next step on: a
    /// host whose surface rotates passes the world's gravity in the surface's frame. A
    /// non-finite vector is ignored.
    pub fn set_gravity(&mut self, gravity: Vec3) {
        if gravity.is_finite() {
            self.settings.gravity = gravity;
        }
    }

    /// Replaces the wind driving the fronts (surface-local frame).
    pub fn set_wind(&mut self, wind: impl WindSource + 'static) {
        self.wind = Box::new(wind);
    }

    /// Sets per-vertex fuel (welded vertex order): 1 is the default, 0 not flammable.
    pub fn set_fuel(&mut self, fuel: &[f32]) -> Result<(), FireError> {
        if fuel.len() != self.burn.fuel.len() {
            return Err(FireError::FuelLength {
                expected: self.burn.fuel.len(),
                got: fuel.len(),
            });
        }
        if let Some((vertex, &value)) = fuel
            .iter()
            .enumerate()
            .find(|(_, f)| !f.is_finite() || **f < 0.0)
        {
            return Err(FireError::InvalidFuel { vertex, value });
        }
        self.burn.fuel.copy_from_slice(fuel);
        self.uniform_fuel = fuel
            .first()
            .copied()
            .filter(|&f0| fuel.iter().all(|&f| f == f0));
        Ok(())
    }

    /// Vertices that caught fire and may still be burning, in the order they caught fire:
    /// the flame emitters. Burnt-out and extinguished ones are dropped every few steps, so
    /// check [`BurnState::is_burning`] for the present moment.
    pub fn burning_vertices(&self) -> &[u32] {
        &self.burning
    }

    /// The burn state (per-vertex arrival times, front ids, levels, fuel; per-face flags).
    pub fn burn(&self) -> &BurnState {
        &self.burn
    }

    /// The sample pool of every front.
    pub fn samples(&self) -> &FrontSamples {
        &self.samples
    }

    /// Every front created so far (finished ones included), in id order.
    pub fn fronts(&self) -> impl Iterator<Item = FrontView<'_>> {
        self.fronts.iter().map(|front| {
            let r = front.range();
            FrontView {
                front,
                positions: &self.samples.position[r.clone()],
                directions: &self.samples.direction[r.clone()],
                alive: &self.samples.alive[r.clone()],
                ids: &self.samples.id[r],
            }
        })
    }

    /// Number of fronts created.
    pub fn front_count(&self) -> usize {
        self.fronts.len()
    }

    /// Live samples over all fronts.
    pub fn live_samples(&self) -> usize {
        self.fronts.iter().map(|f| f.live as usize).sum()
    }

    /// The most samples (live and dead) the pool has held.
    pub fn max_samples(&self) -> usize {
        self.max_samples
    }

    /// True when no front has a live sample and no vertex is waiting to burn: nothing will
    /// change any more.
    pub fn is_finished(&self) -> bool {
        self.live_samples() == 0
            && self.touched.is_empty()
            && self.enclosed.is_empty()
            && !self.relax.has_pending()
    }

    /// Vertices that a front could still reach from the ignitions so far (connected through
    /// flammable vertices) but that have not burnt yet.
    pub fn unburnt_reachable(&self) -> usize {
        self.unburnt_reachable
    }

    /// Burnt area over total area.
    pub fn burnt_fraction(&self) -> f32 {
        if self.total_area > 0.0 {
            (self.burnt_area / self.total_area) as f32
        } else {
            0.0
        }
    }

    /// Arrival time of a welded vertex (`None` while unburnt).
    pub fn arrival_time(&self, vertex: u32) -> Option<f32> {
        self.burn
            .arrival
            .get(vertex as usize)
            .copied()
            .filter(|t| t.is_finite())
    }

    /// Angle-weighted unit normal of a welded vertex (zero where it has no faces), cached.
    pub fn vertex_normal(&self, vertex: u32) -> Option<Vec3> {
        self.vertex_normal.get(vertex as usize).copied()
    }

    /// Burn level of a welded vertex in `[0, 1]`.
    pub fn burn_level(&self, vertex: u32) -> Option<f32> {
        self.burn.level.get(vertex as usize).copied()
    }

    /// The front that burnt a welded vertex.
    pub fn front_of(&self, vertex: u32) -> Option<FrontId> {
        self.burn
            .front
            .get(vertex as usize)
            .copied()
            .filter(|&f| f != NO_FRONT)
    }

    /// Arrival time of each *input* vertex (the order the surface was built from).
    pub fn arrival_times_input(&self) -> impl Iterator<Item = Option<f32>> + '_ {
        self.surface
            .input_vertex_map()
            .iter()
            .map(|&v| self.arrival_time(v))
    }

    /// Burning front id of each *input* vertex.
    pub fn front_ids_input(&self) -> impl Iterator<Item = Option<FrontId>> + '_ {
        self.surface
            .input_vertex_map()
            .iter()
            .map(|&v| self.front_of(v))
    }

    /// How the burn state was completed since this simulation was made or restored:
    /// vertices no sample burnt that the arrival relaxation burnt from their neighbours, and
    /// sample times replaced by an earlier estimate (see [`crate::burn::relax`]). Both stay
    /// near zero where the fronts alone are right.
    pub fn relaxed_vertices(&self) -> (usize, usize) {
        (self.relax.filled, self.relax.corrected)
    }

    /// Whether a surface point is burnt: its face is burnt, or the corners that are burnt
    /// carry at least half of its barycentric weight.
    pub fn is_burnt(&self, point: SurfacePoint) -> Result<bool, FireError> {
        let p = self.surface.validate_point(point)?;
        if self.burn.face_burnt[p.face as usize] {
            return Ok(true);
        }
        Ok(self.corner_weight(p, |v| self.burn.is_burnt(v)) >= 0.5)
    }

    fn corner_weight(&self, p: SurfacePoint, pred: impl Fn(u32) -> bool) -> f32 {
        corner_weight(&self.surface, p, pred)
    }

    fn interpolate(&self, face: u32, bary: [f32; 3], values: &[f32]) -> f32 {
        interpolate(&self.surface, face, bary, values)
    }

    /// Lights a fire. Igniting burnt, fuel-less or wet ground does nothing and says so.
    pub fn ignite(&mut self, site: IgnitionSite) -> Result<Ignition, FireError> {
        let time = self.time as f32;
        let n = self.settings.initial_samples;
        let mut tangents = Vec::with_capacity(n as usize);
        // A surface point at a corner is that vertex: its samples spread over the fan.
        let site = match site {
            IgnitionSite::Surface(p) => {
                let p = self.surface.validate_point(p)?;
                match p
                    .bary
                    .iter()
                    .position(|&b| f64::from(b) >= 1.0 - crate::VERTEX_TOLERANCE)
                {
                    Some(c) => IgnitionSite::Vertex(self.surface.face(p.face).map_or(0, |f| f[c])),
                    None => IgnitionSite::Surface(p),
                }
            }
            other => other,
        };
        let mut closed = true;
        let seed_vertices: Vec<u32> = match site {
            IgnitionSite::Vertex(v) => {
                let kind = self.surface.check_vertex(v)?;
                if self.burn.is_burnt(v) {
                    return Ok(Ignition::AlreadyBurnt);
                }
                if !self.burn.can_burn(v, time) {
                    return Ok(Ignition::NotFlammable);
                }
                // Spread evenly over the vertex's total angle; at a boundary vertex from one
                // boundary edge to the other, as an open chain.
                closed = kind == crate::VertexKind::Interior;
                let steps = if closed { n } else { n - 1 };
                for k in 0..n {
                    if let Ok(t) = self
                        .surface
                        .tangent_at_vertex_fan(v, k as f32 / steps as f32)
                    {
                        tangents.push(t);
                    }
                }
                vec![v]
            }
            IgnitionSite::Surface(_) | IgnitionSite::Point(_) => {
                let point = match site {
                    IgnitionSite::Surface(p) => self.surface.validate_point(p)?,
                    IgnitionSite::Point(q) => self.surface.closest_point(q)?.point,
                    IgnitionSite::Vertex(_) => unreachable!("handled above"),
                };
                if self.is_burnt(point)? {
                    return Ok(Ignition::AlreadyBurnt);
                }
                let wet = self.corner_weight(point, |v| self.burn.wet_until[v as usize] > time);
                if self.interpolate(point.face, point.bary, &self.burn.fuel) < MIN_FUEL
                    || wet >= 0.5
                {
                    return Ok(Ignition::NotFlammable);
                }
                let [ex, ey, _] = self
                    .surface
                    .face_axes(point.face as usize)
                    .map(|a| a.as_vec3());
                for k in 0..n {
                    let a = std::f32::consts::TAU * k as f32 / n as f32;
                    if let Ok(t) = self.surface.tangent_at(point, ex * a.cos() + ey * a.sin()) {
                        tangents.push(t);
                    }
                }
                self.surface
                    .face(point.face)
                    .map(Vec::from)
                    .unwrap_or_default()
            }
        };
        let id = self.next_front_id;
        self.next_front_id += 1;
        let start = self.samples.len() as u32;
        for t in &tangents {
            let s = self.sample_from(t, self.settings.speed);
            self.samples.push(s);
        }
        self.fronts.push(Front {
            id,
            ignited_at: time,
            closed,
            start,
            len: tangents.len() as u32,
            live: tangents.len() as u32,
        });
        if let IgnitionSite::Vertex(v) = site {
            self.pending_time[v as usize] = time;
            self.pending_front[v as usize] = id;
            self.touched.push(v);
            self.commit();
        }
        self.mark_reachable(&seed_vertices);
        self.max_samples = self.max_samples.max(self.samples.len());
        Ok(Ignition::Started(id))
    }

    /// Kills the samples within `radius` of `center` and wets the vertices there for
    /// `duration` seconds (they cannot burn, and burning ones stop). Returns the samples
    /// killed.
    pub fn extinguish(&mut self, center: Vec3, radius: f32, duration: f32) -> usize {
        let time = self.time as f32;
        let r2 = radius * radius;
        let until = time + duration.max(0.0);
        for (v, p) in self.vertex_pos.iter().enumerate() {
            if p.distance_squared(center) <= r2 {
                self.burn.wet_until[v] = self.burn.wet_until[v].max(until);
                self.wet_until = self.wet_until.max(until);
                self.burn.burn_out[v] = self.burn.burn_out[v].min(time);
                self.burning_until = self.burning_until.min(time);
            }
        }
        let mut killed = 0;
        for front in &mut self.fronts {
            for i in front.range() {
                if self.samples.alive[i] && self.samples.position[i].distance_squared(center) <= r2
                {
                    self.samples.alive[i] = false;
                    front.live -= 1;
                    killed += 1;
                }
            }
        }
        killed
    }

    fn sample_from(&mut self, t: &SurfaceTangent, speed: f32) -> SampleState {
        let id = self.next_sample_id;
        self.next_sample_id += 1;
        SampleState {
            face: t.point.face,
            bary: t.point.bary,
            dir: t.dir,
            position: self.point_position(t.point),
            direction: self.surface.tangent_direction_3d(t),
            speed,
            id,
            alive: true,
        }
    }

    #[inline]
    fn point_position(&self, p: SurfacePoint) -> Vec3 {
        point_position(&self.surface, &self.vertex_pos, p)
    }

    /// Flood-fills reachability from newly lit vertices through flammable vertices.
    fn mark_reachable(&mut self, seeds: &[u32]) {
        self.stack.clear();
        for &v in seeds {
            if !self.reachable[v as usize] && self.burn.fuel[v as usize] > 0.0 {
                self.reachable[v as usize] = true;
                self.unburnt_reachable += usize::from(!self.burn.is_burnt(v));
                self.stack.push(v);
            }
        }
        while let Some(v) = self.stack.pop() {
            for &(f, _) in self.surface.vertex_faces(v) {
                for w in self.surface.face(f).unwrap_or([v; 3]) {
                    if !self.reachable[w as usize] && self.burn.fuel[w as usize] > 0.0 {
                        self.reachable[w as usize] = true;
                        self.unburnt_reachable += usize::from(!self.burn.is_burnt(w));
                        self.stack.push(w);
                    }
                }
            }
        }
    }

    /// Advances the fire by one fixed step: the stages [`FireSim::sample_wind`],
    /// [`FireSim::advance_fronts`], [`FireSim::mark_burnt`],
    /// [`FireSim::prune_swallow_tails`] and [`FireSim::resample`], in that order.
    pub fn step(&mut self) -> StepReport {
        self.sample_wind();
        let max_speed = self.advance_fronts();
        let newly_burnt = self.mark_burnt();
        self.prune_swallow_tails();
        self.resample();
        StepReport {
            time: self.time as f32,
            live_samples: self.live_samples() as u32,
            newly_burnt,
            max_speed,
        }
    }

    /// Stage 1: samples this simulation's own wind ([`FireSim::set_wind`]) at every live
    /// sample, at the current time.
    pub fn sample_wind(&mut self) {
        let wind = std::mem::replace(&mut self.wind, Box::new(UniformWind(Vec3::ZERO)));
        self.sample_wind_from(wind.as_ref(), self.time as f32);
        self.wind = wind;
    }

    /// Stage 1, from another source: samples `wind` at every live sample's position (in
    /// the surface's frame) at `time`. A host placing the surface in a larger world passes
    /// a source that maps positions to world space and wind back (see
    /// [`crate::wind::LocalWind`]). The wind holds for the next
    /// [`FireSim::advance_fronts`], which samples its own wind when none is held.
    pub fn sample_wind_from(&mut self, wind: &dyn WindSource, time: f32) {
        self.wind_at.clear();
        self.wind_at.resize(self.samples.len(), Vec3::ZERO);
        let uniform = wind.uniform(time);
        for (i, w) in self.wind_at.iter_mut().enumerate() {
            if self.samples.alive[i] {
                let v = uniform.unwrap_or_else(|| wind.sample(self.samples.position[i], time));
                // A broken source must not poison the fronts.
                *w = if v.is_finite() { v } else { Vec3::ZERO };
            }
        }
        self.wind_epoch = self.layout_epoch;
    }

    /// Stage 2: advances time by one step and moves every live sample along its straightest
    /// geodesic, gathering burn candidates (module docs, steps 1–2). Returns the fastest
    /// sample speed.
    pub fn advance_fronts(&mut self) -> f32 {
        if self.wind_epoch != self.layout_epoch {
            self.sample_wind();
        }
        // Samples lit since the wind was sampled feel none for their first step.
        self.wind_at.resize(self.samples.len(), Vec3::ZERO);
        let dt = self.dt;
        let t0 = self.time as f32;
        self.time += f64::from(dt);
        self.steps += 1;
        let t1 = self.time as f32;
        self.fill_enclosed();
        self.compute_spans();
        let max_speed = self.advance_samples(t0, t1, dt);
        self.normal_epoch = self.layout_epoch;
        // The wind was for the positions before this advance.
        self.wind_epoch = u64::MAX;
        max_speed
    }

    /// Stage 3: commits the step's burn candidates (arrival times, burnt faces, enclosed
    /// pockets) and prunes the burning-vertex list. Returns the vertices that burnt.
    pub fn mark_burnt(&mut self) -> u32 {
        let newly_burnt = self.commit();
        // Emitters stop when their ground burns out (or was extinguished); the list is pruned
        // every few steps so its upkeep stays small next to the fronts.
        let now = self.time as f32;
        if self.steps.is_multiple_of(BURNING_PRUNE_STEPS) && self.burning_until <= now {
            let burn_out = &self.burn.burn_out;
            self.burning.retain(|&v| burn_out[v as usize] > now);
            self.burning_until = earliest_burn_out(&self.burning, burn_out);
        }
        newly_burnt
    }

    /// Stage 4: finds swallow tails (module docs, step 4): samples in a fold die at once;
    /// samples whose directions converge too sharply are flagged, and
    /// [`FireSim::resample`] removes them. Returns the samples that died or were flagged.
    pub fn prune_swallow_tails(&mut self) -> u32 {
        let mut flagged = std::mem::take(&mut self.flagged);
        let mut turn = std::mem::take(&mut self.turn);
        let mut bend = std::mem::take(&mut self.bend);
        let mut dead_before = std::mem::take(&mut self.dead_before);
        let mut doomed = std::mem::take(&mut self.doomed);
        flagged.clear();
        flagged.resize(self.samples.len(), false);
        let mut pruned = 0;
        for fi in 0..self.fronts.len() {
            let front = self.fronts[fi];
            let r = front.range();
            let flags = &mut flagged[r.clone()];
            if front.live > 3 {
                doomed.clear();
                self.flag_swallow_tails(
                    &front,
                    flags,
                    (&mut turn, &mut bend),
                    &mut dead_before,
                    &mut doomed,
                );
                for &k in &doomed {
                    let i = r.start + k;
                    if self.samples.alive[i] {
                        self.samples.alive[i] = false;
                        self.fronts[fi].live -= 1;
                        flags[k] = false;
                        pruned += 1;
                    }
                }
            }
            // Never prune a front below its initial samples: a young, small front is
            // coarse, not folded.
            let removed = flags.iter().filter(|&&f| f).count() as u32;
            if self.fronts[fi].live.saturating_sub(removed) < self.settings.initial_samples {
                flags.fill(false);
            } else {
                pruned += removed;
            }
        }
        self.flagged = flagged;
        self.turn = turn;
        self.bend = bend;
        self.dead_before = dead_before;
        self.doomed = doomed;
        self.flags_epoch = self.layout_epoch;
        pruned
    }

    /// Stage 5: resamples every front (module docs, step 4: flagged swallow tails removed,
    /// close samples merged, gaps filled, chain ends reconnected or grown), then the global
    /// crossing pass (step 5) keeps every front a simple curve.
    pub fn resample(&mut self) {
        if self.flags_epoch != self.layout_epoch {
            self.flagged.clear();
        }
        // Samples lit since the flags were computed are not flagged.
        self.flagged.resize(self.samples.len(), false);
        self.resample_fronts();
        self.layout_epoch += 1;
        self.untangle();
        self.max_samples = self.max_samples.max(self.samples.len());
    }

    /// The whole state of this fire, to save and [`FireSim::restore`] later (see
    /// [`crate::snapshot`]). Taken between steps or between stages alike.
    pub fn snapshot(&self) -> FireSnapshot {
        FireSnapshot {
            format: SNAPSHOT_FORMAT,
            surface: SurfaceKey::of(&self.surface),
            settings: self.settings.clone(),
            h_max: self.h_max,
            h_min: self.h_min,
            dt: self.dt,
            time: self.time,
            steps: self.steps,
            fronts: self.fronts.clone(),
            samples: self.samples.clone(),
            next_front_id: self.next_front_id,
            next_sample_id: self.next_sample_id,
            burn: self.burn.clone(),
            burnt_area: self.burnt_area,
            reachable: self.reachable.clone(),
            unburnt_reachable: self.unburnt_reachable as u64,
            burning: self.burning.clone(),
            wet_until: self.wet_until,
            max_samples: self.max_samples as u64,
            candidates: self
                .touched
                .iter()
                .map(|&v| Candidate {
                    vertex: v,
                    time: self.pending_time[v as usize],
                    front: self.pending_front[v as usize],
                    direction: self.pending_dir[v as usize],
                    wind: self.pending_wind[v as usize],
                })
                .collect(),
            enclosed: self.enclosed.clone(),
            relaxed_until: self.relax.until,
            death_seeds: self.death_seeds.clone(),
            wind_at: (self.wind_epoch == self.layout_epoch).then(|| self.wind_at.clone()),
            flagged: (self.flags_epoch == self.layout_epoch).then(|| self.flagged.clone()),
        }
    }

    /// A simulation on `surface` in the state `snapshot` holds (see [`crate::snapshot`]);
    /// its wind is none until [`FireSim::set_wind`].
    pub fn from_snapshot(
        surface: Arc<Surface>,
        snapshot: &FireSnapshot,
    ) -> Result<Self, RestoreError> {
        let mut sim = Self::new(surface, snapshot.settings.clone())?;
        sim.restore(snapshot)?;
        Ok(sim)
    }

    /// Puts this simulation in the state `snapshot` holds; it continues bit-identically to
    /// the one the snapshot was taken of. The surface must be the one the snapshot was
    /// taken on, and the snapshot consistent; otherwise nothing changes and the error says
    /// why. The wind source set here stays.
    pub fn restore(&mut self, snapshot: &FireSnapshot) -> Result<(), RestoreError> {
        self.check_restore(snapshot)?;
        let s = snapshot;
        self.settings = s.settings.clone();
        self.h_max = s.h_max;
        self.h_min = s.h_min;
        self.dt = s.dt;
        self.time = s.time;
        self.steps = s.steps;
        self.fronts.clone_from(&s.fronts);
        self.samples.clone_from(&s.samples);
        // Every sample's 3-D direction is the one its face and face-frame direction give
        // (the advance keeps it for a sample that stays in its face): so too for a
        // snapshot's.
        for i in 0..self.samples.len() {
            let t = SurfaceTangent {
                point: SurfacePoint::new(self.samples.face[i], self.samples.bary[i]),
                dir: self.samples.dir[i],
            };
            self.samples.direction[i] = self.surface.tangent_direction_3d(&t);
        }
        self.next.clear();
        self.next_front_id = s.next_front_id;
        self.next_sample_id = s.next_sample_id;
        self.burn.clone_from(&s.burn);
        self.burnt_area = s.burnt_area;
        self.reachable.clone_from(&s.reachable);
        self.unburnt_reachable = s.unburnt_reachable as usize;
        self.burning.clone_from(&s.burning);
        self.burning_until = earliest_burn_out(&self.burning, &self.burn.burn_out);
        self.wet_until = s.wet_until;
        self.max_samples = s.max_samples as usize;
        let fuel = &self.burn.fuel;
        self.uniform_fuel = fuel
            .first()
            .copied()
            .filter(|&f0| fuel.iter().all(|&f| f == f0));
        self.pending_time.fill(f32::INFINITY);
        self.pending_front.fill(NO_FRONT);
        self.pending_dir.fill(Vec3::ZERO);
        self.pending_wind.fill(Vec3::ZERO);
        self.touched.clear();
        for c in &s.candidates {
            let v = c.vertex as usize;
            self.pending_time[v] = c.time;
            self.pending_front[v] = c.front;
            self.pending_dir[v] = c.direction;
            self.pending_wind[v] = c.wind;
            self.touched.push(c.vertex);
        }
        self.enclosed.clone_from(&s.enclosed);
        self.death_seeds.clone_from(&s.death_seeds);
        // Per-step stamps: reset, so no stale stamp can match a coming step.
        self.checked.fill(u64::MAX);
        self.count_unburnt_corners();
        let mut relax = std::mem::take(&mut self.relax);
        relax.rebuild(&self.relax_context(), s.relaxed_until);
        self.relax = relax;
        self.in_flood.fill(0);
        self.flood_id = 0;
        self.layout_epoch = 0;
        match &s.wind_at {
            Some(w) => {
                self.wind_at.clone_from(w);
                self.wind_epoch = self.layout_epoch;
            }
            None => self.wind_epoch = u64::MAX,
        }
        match &s.flagged {
            Some(f) => {
                self.flagged.clone_from(f);
                self.flags_epoch = self.layout_epoch;
            }
            None => self.flags_epoch = u64::MAX,
        }
        Ok(())
    }

    /// Whether [`FireSim::restore`] would accept `snapshot` (same surface, supported format,
    /// consistent contents), without changing anything: hosts restoring several fires at
    /// once check them all first.
    pub fn check_restore(&self, s: &FireSnapshot) -> Result<(), RestoreError> {
        if s.format != SNAPSHOT_FORMAT {
            return Err(RestoreError::Format { found: s.format });
        }
        let current = SurfaceKey::of(&self.surface);
        if s.surface != current {
            return Err(RestoreError::DifferentSurface {
                saved: s.surface,
                current,
            });
        }
        check_settings(&s.settings)?;
        let (vertices, faces) = (self.vertex_pos.len(), self.face_area.len());
        check(
            s.h_max.is_finite() && s.h_max > 0.0 && s.h_min > 0.0 && s.h_min < s.h_max,
            || format!("spacing h_min {} h_max {}", s.h_min, s.h_max),
        )?;
        check(s.dt.is_finite() && s.dt > 0.0, || format!("dt {}", s.dt))?;
        check(s.time.is_finite() && s.time >= 0.0, || {
            format!("time {}", s.time)
        })?;
        let b = &s.burn;
        check_columns(
            "burn state",
            vertices,
            &[
                b.arrival.len(),
                b.front.len(),
                b.direction.len(),
                b.spread_wind.len(),
                b.level.len(),
                b.burn_out.len(),
                b.wet_until.len(),
                b.fuel.len(),
                s.reachable.len(),
            ],
        )?;
        check(b.face_burnt.len() == faces, || {
            format!("{} face flags for {faces} faces", b.face_burnt.len())
        })?;
        check(
            b.fuel.iter().all(|f| f.is_finite() && *f >= 0.0)
                && b.level.iter().all(|l| (0.0..=1.0).contains(l))
                && b.direction.iter().all(|d| d.is_finite())
                && b.spread_wind.iter().all(|w| w.is_finite())
                && b.arrival.iter().all(|t| !t.is_nan())
                && b.burn_out.iter().all(|t| !t.is_nan())
                && b.wet_until.iter().all(|t| !t.is_nan()),
            || "burn state has an invalid value".into(),
        )?;
        let front_ok = |f: FrontId| f == NO_FRONT || f < s.next_front_id;
        check(b.front.iter().all(|&f| front_ok(f)), || {
            "a vertex burnt by a front that does not exist".into()
        })?;
        let sm = &s.samples;
        let n = sm.len();
        check_columns(
            "samples",
            n,
            &[
                sm.bary.len(),
                sm.dir.len(),
                sm.position.len(),
                sm.direction.len(),
                sm.speed.len(),
                sm.id.len(),
                sm.alive.len(),
            ],
        )?;
        check(sm.face.iter().all(|&f| (f as usize) < faces), || {
            "a sample on a face that does not exist".into()
        })?;
        check_finite("sample barycentrics", sm.bary.iter().flatten())?;
        check_finite("sample speeds", &sm.speed)?;
        check(
            sm.dir.iter().all(|d| d.is_finite())
                && sm.position.iter().all(|p| p.is_finite())
                && sm.direction.iter().all(|d| d.is_finite()),
            || "a sample has a non-finite position or direction".into(),
        )?;
        check(sm.id.iter().all(|&id| id < s.next_sample_id), || {
            "a sample id at or above the next id".into()
        })?;
        check(s.fronts.len() == s.next_front_id as usize, || {
            format!("{} fronts, next id {}", s.fronts.len(), s.next_front_id)
        })?;
        let mut start = 0usize;
        for (k, f) in s.fronts.iter().enumerate() {
            let r = f.range();
            check(f.id as usize == k && r.start == start && r.end <= n, || {
                format!("front {k} is out of place")
            })?;
            let live = sm.alive[r.clone()].iter().filter(|&&a| a).count();
            check(live == f.live as usize, || {
                format!("front {k} counts {} live samples, has {live}", f.live)
            })?;
            start = r.end;
        }
        check(start == n, || {
            format!("fronts cover {start} of {n} samples")
        })?;
        let vertex_ok = |v: &u32| (*v as usize) < vertices;
        check(
            s.burning.iter().all(vertex_ok)
                && s.enclosed.iter().all(vertex_ok)
                && s.death_seeds.iter().all(vertex_ok)
                && s.candidates.iter().all(|c| vertex_ok(&c.vertex)),
            || "a vertex index out of range".into(),
        )?;
        check(
            s.candidates.iter().all(|c| {
                front_ok(c.front)
                    && !c.time.is_nan()
                    && c.direction.is_finite()
                    && c.wind.is_finite()
            }),
            || "an invalid burn candidate".into(),
        )?;
        let unburnt_reachable = (0..vertices)
            .filter(|&v| s.reachable[v] && b.front[v] == NO_FRONT)
            .count();
        check(unburnt_reachable as u64 == s.unburnt_reachable, || {
            format!(
                "{} unburnt reachable vertices counted, {unburnt_reachable} flagged",
                s.unburnt_reachable
            )
        })?;
        check(
            s.burnt_area.is_finite()
                && s.burnt_area >= 0.0
                && !s.wet_until.is_nan()
                && !s.relaxed_until.is_nan(),
            || "invalid counters".into(),
        )?;
        if let Some(w) = &s.wind_at {
            check(w.len() == n && w.iter().all(|v| v.is_finite()), || {
                "sampled wind does not match the samples".into()
            })?;
        }
        if let Some(f) = &s.flagged {
            check(f.len() == n, || "flags do not match the samples".into())?;
        }
        Ok(())
    }

    /// Vertices found enclosed by burnt ones last step become candidates now (samples may
    /// still give them a better time this step): each takes the earliest time a neighbour
    /// burnt (or will burn, within the enclosed cluster) plus the edge length over its speed.
    fn fill_enclosed(&mut self) {
        let mut enclosed = std::mem::take(&mut self.enclosed);
        // A few relaxation rounds carry times into clusters of several enclosed vertices.
        for _ in 0..POCKET_CLUSTER {
            let mut progress = false;
            for &y in &enclosed {
                let yi = y as usize;
                if self.burn.is_burnt(y) || self.pending_front[yi] != NO_FRONT {
                    continue;
                }
                let fuel = self.burn.fuel[yi].max(MIN_FUEL);
                let mut best = (f32::INFINITY, NO_FRONT, Vec3::ZERO, Vec3::ZERO);
                for &(f, _) in self.surface.vertex_faces(y) {
                    for n in self.surface.face(f).unwrap_or([y; 3]) {
                        let ni = n as usize;
                        let (time, front) = if self.burn.front[ni] != NO_FRONT {
                            (self.burn.arrival[ni], self.burn.front[ni])
                        } else {
                            (self.pending_time[ni], self.pending_front[ni])
                        };
                        if n == y || front == NO_FRONT {
                            continue;
                        }
                        let t = time
                            + self.vertex_pos[yi].distance(self.vertex_pos[ni])
                                / (self.settings.speed * fuel);
                        if t < best.0 || (t == best.0 && front < best.1) {
                            // The front's own heading there, not the edge's: a pocket filled
                            // from its far side must not look like an arm coming back.
                            let (dir, wind) = if self.burn.front[ni] != NO_FRONT {
                                (self.burn.direction[ni], self.burn.spread_wind[ni])
                            } else {
                                (self.pending_dir[ni], self.pending_wind[ni])
                            };
                            best = (t, front, dir, wind);
                        }
                    }
                }
                if best.1 != NO_FRONT {
                    self.offer(y, best.0, best.1, best.2, best.3);
                    progress = true;
                }
            }
            if !progress {
                break;
            }
        }
        enclosed.clear();
        self.enclosed = enclosed;
    }

    /// [`BurnState::can_burn`], without the per-vertex fuel and wetness lookups while every
    /// vertex has the same positive fuel and none is wet at `time`.
    #[inline]
    fn can_burn(&self, v: u32, time: f32) -> bool {
        self.burnable_everywhere(time) || self.burn.can_burn(v, time)
    }

    /// Whether every vertex can burn at `time`: the same positive fuel everywhere, nothing
    /// wet.
    #[inline]
    fn burnable_everywhere(&self, time: f32) -> bool {
        self.wet_until <= time && self.uniform_fuel.is_some_and(|f| f > 0.0)
    }

    /// Vertex `x` has just burnt: one unburnt corner less for its faces' other corners.
    fn remove_unburnt_corner(&mut self, x: u32) {
        for &(f, c) in self.surface.vertex_faces(x) {
            // (Read soon after, if the face has burnt.)
            prefetch::<_, true>(&self.face_area, f as usize);
            let v = self.surface.face(f).unwrap_or([x; 3]);
            // (The other two corners, without a division.)
            let (c1, c2) = OTHER_CORNERS[usize::from(c.min(2))];
            for n in [v[c1], v[c2]] {
                let k = &mut self.unburnt_corners[n as usize];
                *k = k.saturating_sub(1);
            }
        }
    }

    /// Whether `y` has at most two unburnt neighbours (each interior edge counted from both
    /// of its faces, at most four): the pocket flood's cheap first test.
    #[inline]
    fn few_unburnt_neighbours(&self, y: u32) -> bool {
        self.unburnt_corners[y as usize] <= 4
    }

    /// Recounts [`FireSim::unburnt_corners`] from the burn state (new, or restored).
    fn count_unburnt_corners(&mut self) {
        let surface = Arc::clone(&self.surface);
        self.unburnt_corners.clear();
        self.unburnt_corners.extend(
            (0..surface.vertex_count() as u32)
                .map(|v| u32::try_from(2 * surface.vertex_faces(v).len()).unwrap_or(u32::MAX)),
        );
        for x in 0..self.burn.front.len() as u32 {
            if self.burn.is_burnt(x) {
                self.remove_unburnt_corner(x);
            }
        }
    }

    /// Collects the unburnt cluster around `y` into `enclosed` when it is small (at most
    /// [`ENCLOSED_CLUSTER`] vertices) and surrounded by burnt (or unflammable) vertices:
    /// ground the front passed around but no sample crossed.
    fn collect_enclosed(&mut self, y: u32, limit: usize) {
        let time = self.time as f32;
        // Cheap test first: a vertex on the front line has several unburnt neighbours
        // ahead; only one with at most two (each interior edge counted from both of its
        // faces) is worth a small flood.
        if limit <= ENCLOSED_CLUSTER && !self.few_unburnt_neighbours(y) {
            return;
        }
        let mut cluster = std::mem::take(&mut self.stack);
        cluster.clear();
        cluster.push(y);
        self.flood_id = self.flood_id.wrapping_add(1);
        if self.flood_id == 0 {
            self.in_flood.fill(0);
            self.flood_id = 1;
        }
        let flood = self.flood_id;
        self.in_flood[y as usize] = flood;
        let mut k = 0;
        let mut closed = true;
        'flood: while k < cluster.len() {
            let v = cluster[k];
            k += 1;
            for &(f, _) in self.surface.vertex_faces(v) {
                for n in self.surface.face(f).unwrap_or([v; 3]) {
                    if self.in_flood[n as usize] == flood
                        || self.burn.is_burnt(n)
                        || !self.can_burn(n, time)
                    {
                        continue;
                    }
                    if cluster.len() == limit {
                        closed = false;
                        break 'flood;
                    }
                    self.in_flood[n as usize] = flood;
                    cluster.push(n);
                }
            }
        }
        if closed {
            for &v in &cluster {
                if !self.enclosed.contains(&v) {
                    self.enclosed.push(v);
                }
            }
        }
        self.stack = cluster;
    }

    /// Lateral span of every live sample: how far sideways its front line decides
    /// arrival times (3/4 of the larger gap to its live neighbours, at least h_max / 2).
    fn compute_spans(&mut self) {
        self.span.clear();
        self.span.resize(self.samples.len(), 0.0);
        let base = 0.5 * self.h_max;
        // A front line is straight: far to the side of its sample the front has curved away
        // (an arm torn open, a gap a swallow tail left), and the line would burn ground early.
        let cap = MAX_SPAN_SPACINGS * self.h_max;
        for front in &self.fronts {
            let r = front.range();
            let len = r.len();
            let (alive, pos) = (
                &self.samples.alive[r.clone()],
                &self.samples.position[r.clone()],
            );
            let span = &mut self.span[r];
            // 3/4 of the gap between samples a and b, or nothing (0) unless both live; each
            // gap is measured once and serves both of its samples.
            let gap = |a: usize, b: usize| {
                if alive[a] && alive[b] {
                    0.75 * pos[a].distance(pos[b])
                } else {
                    0.0
                }
            };
            let closed = front.closed && len > 1;
            let mut before = if closed { gap(len - 1, 0) } else { 0.0 };
            for k in 0..len {
                let after = if k + 1 < len {
                    gap(k, k + 1)
                } else if closed {
                    gap(k, 0)
                } else {
                    0.0
                };
                if alive[k] {
                    span[k] = base.max(before).max(after).min(cap);
                }
                before = after;
            }
        }
    }

    /// Moves every live sample, gathers burn candidates, kills samples on dead ground.
    ///
    /// Samples move in contiguous chunks (one per thread, see [`FireSim::set_threads`])
    /// that only read the burn state; what they find (burn proposals, scorch, deaths) is
    /// applied afterwards in chunk order, which is sample order, so every thread count
    /// gives the result one thread gives.
    fn advance_samples(&mut self, t0: f32, t1: f32, dt: f32) -> f32 {
        let ctx = AdvanceContext {
            surface: &self.surface,
            burn: &self.burn,
            vertex_pos: &self.vertex_pos,
            wind_at: &self.wind_at,
            span: &self.span,
            fronts: &self.fronts,
            law: self.speed_law(),
            uniform_fuel: self.uniform_fuel,
            wet: self.wet_until > t0,
            burnable_everywhere: self.burnable_everywhere(t0),
            t0,
            t1,
            h_max: self.h_max,
            self_merge_before: t1 - SELF_MERGE_STEPS * dt,
            grown_after: SELF_MERGE_STEPS * dt + 2.0 * self.h_max / self.settings.speed,
            reach_limit: MAX_ADVANCE_SPACINGS * self.h_max,
            dt,
        };
        let n = self.samples.len();
        let live: usize = self.fronts.iter().map(|f| f.live as usize).sum();
        let chunks = self
            .threads
            .min(live / PARALLEL_MIN_SAMPLES)
            .clamp(1, MAX_THREADS);
        if self.advance_scratch.len() < chunks {
            self.advance_scratch
                .resize_with(chunks, AdvanceScratch::default);
        }
        let scratch = &mut self.advance_scratch[..chunks];
        self.normal_at.resize(n, Vec3::Y);
        let mut columns = SampleColumns {
            base: 0,
            face: &mut self.samples.face,
            bary: &mut self.samples.bary,
            dir: &mut self.samples.dir,
            position: &mut self.samples.position,
            direction: &mut self.samples.direction,
            speed: &mut self.samples.speed,
            alive: &mut self.samples.alive,
            normal: &mut self.normal_at,
        };
        if chunks == 1 {
            advance_chunk(&ctx, columns, &mut scratch[0]);
        } else {
            let ctx = &ctx;
            let work = |cols, out| move || advance_chunk(ctx, cols, out);
            let mut works = [const { None }; MAX_THREADS];
            let (first, rest) = scratch.split_at_mut(1);
            for (k, out) in rest.iter_mut().enumerate().rev() {
                // Chunk k + 1, split off the end of what is left.
                let (head, tail) = columns.split_at((k + 1) * n / chunks);
                columns = head;
                works[k + 1] = Some(work(tail, out));
            }
            works[0] = Some(work(columns, &mut first[0]));
            self.pool.run_each(works);
        }
        // Apply in chunk (sample) order.
        let mut max_speed = 0.0f32;
        let mut scratch = std::mem::take(&mut self.advance_scratch);
        for out in &scratch[..chunks] {
            max_speed = max_speed.max(out.max_speed);
            for &(x, tau, front, dir, wind) in &out.offers {
                self.offer(x, tau, front, dir, wind);
            }
            for &(x, level) in &out.scorch {
                let l = &mut self.burn.level[x as usize];
                *l = l.max(level);
            }
            self.death_seeds.extend_from_slice(&out.deaths);
            for &(fi, died) in &out.died {
                if let Some(f) = self.fronts.get_mut(fi as usize) {
                    f.live = f.live.saturating_sub(died);
                }
            }
        }
        for out in &mut scratch {
            out.clear();
        }
        self.advance_scratch = scratch;
        max_speed
    }

    /// Proposes that vertex `x` burnt at `tau`, by `front` heading `dir`; the earliest
    /// proposal of the step wins (ties go to the lower front id).
    #[inline]
    fn offer(&mut self, x: u32, tau: f32, front: FrontId, dir: Vec3, wind: Vec3) {
        let xi = x as usize;
        let pending = self.pending_time[xi];
        if pending.is_infinite() {
            self.touched.push(x);
        }
        if tau < pending || (tau == pending && front < self.pending_front[xi]) {
            self.pending_time[xi] = tau;
            self.pending_front[xi] = front;
            self.pending_dir[xi] = dir;
            self.pending_wind[xi] = wind;
        }
    }

    /// Commits this step's candidates: arrival times, front ids, burnt faces.
    fn commit(&mut self) -> u32 {
        let mut touched = std::mem::take(&mut self.touched);
        let now = self.time as f32;
        let mut count = 0;
        // Candidates whose time has not come yet (a boundary vertex ahead of a dying sample,
        // an enclosed vertex estimated from its neighbours) wait for a later step.
        let mut later = std::mem::take(&mut self.later);
        later.clear();
        touched.retain(|&x| {
            let xi = x as usize;
            let (t, f) = (self.pending_time[xi], self.pending_front[xi]);
            if f != NO_FRONT && self.burn.front[xi] == NO_FRONT && t > now {
                later.push(x);
                false
            } else {
                true
            }
        });
        // The vertices burning now were last read steps ago, if ever: ask for all of their
        // rows at once, rather than wait on each in turn below.
        for &x in &touched {
            let xi = x as usize;
            prefetch::<_, true>(self.surface.vertex_faces(x), 0);
            prefetch::<_, true>(&self.burn.direction, xi);
            prefetch::<_, true>(&self.burn.burn_out, xi);
            prefetch::<_, true>(&self.burn.arrival, xi);
            prefetch::<_, true>(&self.reachable, xi);
        }
        let late = LATE_SPACINGS * self.h_max;
        // (With wind or slope the estimates only fill: see `burn::relax`.)
        let isotropic = self.speed_law().is_isotropic();
        let mut newly = std::mem::take(&mut self.newly);
        newly.clear();
        for &x in &touched {
            let xi = x as usize;
            let (mut t, mut f) = (self.pending_time[xi], self.pending_front[xi]);
            let (mut dir, mut wind) = (self.pending_dir[xi], self.pending_wind[xi]);
            self.pending_time[xi] = f32::INFINITY;
            self.pending_front[xi] = NO_FRONT;
            // Ground wetted since the candidate was offered does not burn.
            if f == NO_FRONT || self.burn.front[xi] != NO_FRONT || !self.can_burn(x, now) {
                continue;
            }
            // A sample that comes back late (its front went round) does not leave a late
            // time: the neighbours' estimate stands (see `burn::relax`).
            let fuel = self.uniform_fuel.unwrap_or_else(|| self.burn.fuel[xi]);
            if isotropic
                && t > self.relax.estimate_time(x) + late / (self.settings.speed * fuel)
                && let Some(e) = self.relax.estimate(x)
            {
                (t, f, dir, wind) = (e.time, e.front, e.direction, e.wind);
                self.relax.corrected += 1;
            }
            count += 1;
            self.burn_vertex(x, t, f, dir, wind);
            newly.push(x);
        }
        // Faces and enclosed neighbours, once every vertex of the step is in.
        let surface = Arc::clone(&self.surface);
        for &x in &touched {
            for &(face, _) in surface.vertex_faces(x) {
                let fi = face as usize;
                if self.burn.face_burnt[fi] {
                    continue;
                }
                let verts = self.surface.face(face).unwrap_or([x; 3]);
                self.burn_face_if_done(fi, verts);
                for y in verts {
                    // A vertex some sample is about to burn is no pocket. (The tests read
                    // nothing that changes here, so their order is free: the cheapest first.)
                    if self.burn.is_burnt(y)
                        || !self.few_unburnt_neighbours(y)
                        || self.pending_front[y as usize] != NO_FRONT
                        || !self.can_burn(y, self.time as f32)
                    {
                        continue;
                    }
                    // Each candidate is flooded once a step.
                    let stamp = &mut self.checked[y as usize];
                    if *stamp == self.steps {
                        continue;
                    }
                    *stamp = self.steps;
                    self.collect_enclosed(y, ENCLOSED_CLUSTER);
                }
            }
        }
        let seeds = std::mem::take(&mut self.death_seeds);
        for &y in &seeds {
            if !self.burn.is_burnt(y)
                && self.pending_front[y as usize] == NO_FRONT
                && self.can_burn(y, now)
            {
                self.collect_enclosed(y, POCKET_CLUSTER);
            }
        }
        self.death_seeds = seeds;
        self.death_seeds.clear();
        count += self.relax_arrivals(&mut newly);
        self.newly = newly;
        touched.clear();
        touched.extend_from_slice(&later);
        self.touched = touched;
        self.later = later;
        count
    }

    /// Burns vertex `x` at time `t`, by front `f` heading `dir` in wind `wind`.
    fn burn_vertex(&mut self, x: u32, t: f32, f: FrontId, dir: Vec3, wind: Vec3) {
        let xi = x as usize;
        self.burn.arrival[xi] = t;
        self.burn.front[xi] = f;
        self.burn.direction[xi] = dir;
        self.burn.spread_wind[xi] = wind;
        self.burn.level[xi] = 1.0;
        let fuel = self.uniform_fuel.unwrap_or_else(|| self.burn.fuel[xi]);
        self.burn.burn_out[xi] = t + self.settings.burn_time * fuel;
        self.burning_until = self.burning_until.min(self.burn.burn_out[xi]);
        self.burning.push(x);
        self.remove_unburnt_corner(x);
        if self.reachable[xi] {
            self.unburnt_reachable = self.unburnt_reachable.saturating_sub(1);
        }
    }

    /// Marks the faces around `x` whose three corners have burnt.
    fn mark_faces_around(&mut self, x: u32) {
        let surface = Arc::clone(&self.surface);
        for &(face, _) in surface.vertex_faces(x) {
            let fi = face as usize;
            if !self.burn.face_burnt[fi]
                && let Some(verts) = surface.face(face)
            {
                self.burn_face_if_done(fi, verts);
            }
        }
    }

    /// Marks face `fi` (corners `verts`) burnt once all three corners are.
    #[inline]
    fn burn_face_if_done(&mut self, fi: usize, verts: [u32; 3]) {
        if verts.iter().all(|&v| self.burn.is_burnt(v)) {
            self.burn.face_burnt[fi] = true;
            self.burnt_area += self.face_area[fi];
        }
    }

    fn relax_context(&self) -> RelaxContext<'_> {
        RelaxContext {
            surface: &self.surface,
            vertex_pos: &self.vertex_pos,
            burn: &self.burn,
            law: self.speed_law(),
            uniform_fuel: self.uniform_fuel,
            grace: GRACE_SPACINGS * self.h_max,
            unburnt_corners: &self.unburnt_corners,
        }
    }

    /// The speed law in force (from the settings and [`FireSim::set_spread`]).
    pub fn speed_law(&self) -> SpeedLaw {
        SpeedLaw {
            speed: self.settings.speed,
            k_wind: self.settings.k_wind,
            k_slope: self.settings.k_slope,
            gravity: self.settings.gravity,
        }
    }

    /// Offers the neighbours of the vertices in `newly` their estimates, then burns every
    /// vertex whose estimate is due and that no sample burnt, in order of due time, each
    /// offering its own neighbours in turn (see [`crate::burn::relax`]). Returns how many.
    fn relax_arrivals(&mut self, newly: &mut Vec<u32>) -> u32 {
        let mut relax = std::mem::take(&mut self.relax);
        let now = self.time as f32;
        relax.wait(newly);
        relax.offer_waiting(&self.relax_context(), now);
        let mut count = 0;
        while let Some((y, e)) = relax.pop_due(&self.burn, now) {
            self.burn_vertex(y, e.time, e.front, e.direction, e.wind);
            self.mark_faces_around(y);
            relax.filled += 1;
            count += 1;
            let ctx = self.relax_context();
            relax.offer_neighbours(&ctx, y);
        }
        relax.drop_stale(&self.burn);
        newly.clear();
        self.relax = relax;
        count
    }

    /// Rebuilds every front into the spare pool: swallow tails, h_min deletion, h_max
    /// insertion, reconnection across dead samples.
    fn resample_fronts(&mut self) {
        let mut next = std::mem::take(&mut self.next);
        next.clear();
        let mut keep = std::mem::take(&mut self.keep);
        let flagged = std::mem::take(&mut self.flagged);
        let min_live = self.settings.initial_samples;
        for fi in 0..self.fronts.len() {
            let front = self.fronts[fi];
            let r = front.range();
            // Closed loops with dead samples start after a dead one, so dead runs never wrap.
            let len = r.len();
            let rotation = if front.closed {
                (0..len)
                    .find(|&k| {
                        !self.samples.alive[r.start + k]
                            && self.samples.alive[r.start + if k + 1 == len { 0 } else { k + 1 }]
                    })
                    .map_or(0, |k| (k + 1) % len)
            } else {
                0
            };
            let mut live = front.live;
            keep.clear();
            for k in 0..len {
                // (k + rotation) mod len, without a division per sample.
                let i = r.start
                    + if k + rotation >= len {
                        k + rotation - len
                    } else {
                        k + rotation
                    };
                if self.samples.alive[i] && flagged[i] {
                    live -= 1;
                    continue;
                }
                let Some(&(last, _)) = keep.last() else {
                    keep.push((i as u32, f32::NAN));
                    continue;
                };
                let last = last as usize;
                let p = self.samples.position[i];
                if !self.samples.alive[i] {
                    // Dead: thin the contour, but keep one dead sample after each live run
                    // so the chain break survives.
                    if self.samples.alive[last]
                        || self.samples.position[last].distance(p) >= self.h_min
                    {
                        keep.push((i as u32, f32::NAN));
                    }
                    continue;
                }
                let mut last = last;
                if !self.samples.alive[last] {
                    // A live sample after a dead run: reconnect to the previous chain end when
                    // they are close and the ground between them has not burnt.
                    let end = keep
                        .iter()
                        .rposition(|&(j, _)| self.samples.alive[j as usize]);
                    match end {
                        Some(pos) if self.reconnects(keep[pos].0 as usize, i) => {
                            keep.truncate(pos + 1);
                            last = keep[pos].0 as usize;
                        }
                        _ => {
                            keep.push((i as u32, f32::NAN));
                            continue;
                        }
                    }
                }
                let gap = p.distance(self.samples.position[last]);
                if gap < self.h_min && live > min_live {
                    live -= 1;
                    continue;
                }
                // (The gap to the sample before, for the write-out's insertion test.)
                keep.push((i as u32, gap));
            }
            // Wrap-around: the closing pair of a loop (and a trailing dead run).
            let mut wrap = false;
            if front.closed && keep.len() > 1 {
                let first = keep[0].0 as usize;
                if let (true, Some(pos)) = (
                    self.samples.alive[first],
                    keep.iter()
                        .rposition(|&(j, _)| self.samples.alive[j as usize]),
                ) {
                    let a = keep[pos].0 as usize;
                    let trailing_dead = pos + 1 < keep.len();
                    if !trailing_dead || self.reconnects(a, first) {
                        keep.truncate(pos + 1);
                        wrap = true;
                        if a != first
                            && self.samples.position[a].distance(self.samples.position[first])
                                < self.h_min
                            && live > min_live
                            && keep.len() > 1
                        {
                            keep.pop();
                            live -= 1;
                        }
                    }
                }
            }
            // Write out, inserting samples into gaps wider than h_max.
            let start = next.len() as u32;
            // Kept samples are copied in runs of consecutive indices (column by column), cut
            // where samples are inserted.
            let mut run = 0..0;
            for k in 0..keep.len() {
                let a = keep[k].0 as usize;
                if run.end == a {
                    run.end += 1;
                } else {
                    next.extend_from_range(&self.samples, run);
                    run = a..a + 1;
                }
                let (b, gap) = if k + 1 < keep.len() {
                    (keep[k + 1].0 as usize, keep[k + 1].1)
                } else if wrap && keep.len() > 2 {
                    (keep[0].0 as usize, f32::NAN)
                } else {
                    continue;
                };
                // The gap was measured above, unless the pair was not consecutive there.
                let wide = || {
                    let gap = if gap.is_nan() {
                        self.samples.position[a].distance(self.samples.position[b])
                    } else {
                        gap
                    };
                    gap > self.h_max
                };
                match (self.samples.alive[a], self.samples.alive[b]) {
                    // (Closer than h_max: nothing to insert, the run goes on.)
                    (true, true) if wide() => {
                        next.extend_from_range(&self.samples, std::mem::replace(&mut run, 0..0));
                        live += self.insert_between(a, b, &mut next);
                    }
                    (true, true) | (false, false) => {}
                    (true, false) => {
                        next.extend_from_range(&self.samples, std::mem::replace(&mut run, 0..0));
                        live += self.grow_chain_end(a, b, &mut next);
                    }
                    (false, true) => {
                        next.extend_from_range(&self.samples, std::mem::replace(&mut run, 0..0));
                        live += self.grow_chain_end(b, a, &mut next);
                    }
                }
            }
            next.extend_from_range(&self.samples, run);
            let f = &mut self.fronts[fi];
            f.start = start;
            f.len = next.len() as u32 - start;
            f.live = live;
        }
        std::mem::swap(&mut self.samples, &mut next);
        self.next = next;
        self.keep = keep;
        self.flagged = flagged;
    }

    /// Global crossing pass: live segments anywhere (two arms of one front, or of two
    /// fronts, that have run into each other; folds longer than the local scan) that cross
    /// another live segment kill their four endpoints — the arms have met and stop there.
    ///
    /// Broad phase over *chunks*: runs of up to [`UNTANGLE_CHUNK`] consecutive live segments
    /// of one front, each with its bounding box (padded by `h_max / 4`, so float noise on a
    /// flat surface cannot hide a crossing). Chunks are bucketed in a uniform grid of cells
    /// `UNTANGLE_CHUNK · h_max` wide through a fixed hash table of chained buckets (stamped,
    /// so never cleared); two chunks are compared once, in the first cell they share, when
    /// their boxes overlap and they are far enough apart along their front for the local
    /// scan not to cover them; then their segments are tested pairwise. A front's chunks
    /// overlap only their neighbours until arms meet, so the pass costs little more than one
    /// read of the live samples. Deterministic (a fixed hash, insertion order), no
    /// allocation in steady state.
    fn untangle(&mut self) {
        let mut grid = std::mem::take(&mut self.grid);
        grid.entries.clear();
        grid.chunks.clear();
        grid.chunk_fronts.clear();
        let pad = Vec3::splat(0.25 * self.h_max);
        grid.segments.clear();
        for front in &self.fronts {
            let r = front.range();
            let n = r.len();
            if n < 4 {
                continue;
            }
            let segments = if front.closed { n } else { n - 1 };
            let mut open: Option<usize> = None;
            for k in 0..segments {
                let b = if k + 1 == n { r.start } else { r.start + k + 1 };
                let a = r.start + k;
                if !self.samples.alive[a] || !self.samples.alive[b] {
                    open = None;
                    continue;
                }
                let (pa, pb) = (self.samples.position[a], self.samples.position[b]);
                // (Unpadded here; padded once per chunk below: the same boxes to the bit,
                // since rounding keeps the order of what it rounds.)
                let (lo, hi) = (pa.min(pb), pa.max(pb));
                grid.segments.push((a as u32, b as u32));
                let s = grid.segments.len() as u32 - 1;
                match open {
                    Some(c) if grid.chunks[c].1 - grid.chunks[c].0 < UNTANGLE_CHUNK as u32 => {
                        let chunk = &mut grid.chunks[c];
                        chunk.1 = s + 1;
                        chunk.2 = chunk.2.min(lo);
                        chunk.3 = chunk.3.max(hi);
                    }
                    _ => {
                        grid.chunks.push((s, s + 1, lo, hi));
                        let cyclic = if front.closed { n as u32 } else { 0 };
                        grid.chunk_fronts.push((r.start as u32, cyclic));
                        open = Some(grid.chunks.len() - 1);
                    }
                }
            }
        }
        for chunk in &mut grid.chunks {
            chunk.2 -= pad;
            chunk.3 += pad;
        }
        let slots = (4 * grid.chunks.len()).next_power_of_two().max(64);
        if grid.heads.len() < slots {
            grid.heads = vec![(0, 0); slots];
        }
        let mask = grid.heads.len() - 1;
        grid.stamp = grid.stamp.wrapping_add(1);
        if grid.stamp == 0 {
            grid.heads.fill((0, 0));
            grid.stamp = 1;
        }
        let stamp = grid.stamp;
        let inv = 1.0 / (UNTANGLE_CHUNK as f32 * self.h_max);
        // Cell coordinates by truncation of offset values: a float floor is a libm call here
        // (no SSE4.1 in the baseline target).
        let cell_of = |q: Vec3| {
            let v = q * inv + Vec3::splat(CELL_OFFSET);
            glam::IVec3::new(v.x as i32, v.y as i32, v.z as i32)
        };
        let hash = |c: glam::IVec3| {
            let h = (c.x as u32).wrapping_mul(0x9E37_79B1)
                ^ (c.y as u32).wrapping_mul(0x85EB_CA77)
                ^ (c.z as u32).wrapping_mul(0xC2B2_AE3D);
            (h ^ (h >> 15)) as usize & mask
        };
        for (ci, chunk) in grid.chunks.iter().enumerate() {
            let (lo, hi) = (cell_of(chunk.2), cell_of(chunk.3));
            for x in lo.x..=hi.x {
                for y in lo.y..=hi.y {
                    for z in lo.z..=hi.z {
                        let cell = glam::IVec3::new(x, y, z);
                        let slot = hash(cell);
                        let (head_stamp, head) = grid.heads[slot];
                        let next = if head_stamp == stamp { head } else { u32::MAX };
                        grid.heads[slot] = (stamp, grid.entries.len() as u32);
                        grid.entries.push((ci as u32, cell, next));
                    }
                }
            }
        }
        let mut kill = std::mem::take(&mut self.doomed);
        kill.clear();
        let h2 = 4.0 * self.h_max * self.h_max;
        for e in 0..grid.entries.len() {
            let (ci, cell, mut next) = grid.entries[e];
            let p = grid.chunks[ci as usize];
            while next != u32::MAX {
                let (cj, other_cell, after) = grid.entries[next as usize];
                next = after;
                let q = grid.chunks[cj as usize];
                // Another cell in the same slot, or boxes apart: nothing to compare.
                if other_cell != cell || cj == ci || !(p.2.cmple(q.3).all() && q.2.cmple(p.3).all())
                {
                    continue;
                }
                // Compare each pair once: in the first cell both boxes share.
                if cell_of(p.2).max(cell_of(q.2)) != cell {
                    continue;
                }
                // Every pair of segments this close along the pool is the local scan's; on
                // one closed front, distances wrap around the loop (so a small loop's last
                // chunk is next to its first, and a loop of at most twice the span has no
                // pair far enough apart at all).
                let (fp, fq) = (
                    grid.chunk_fronts[ci as usize],
                    grid.chunk_fronts[cj as usize],
                );
                let loop_len = if fp == fq { fp.1 as usize } else { 0 };
                if loop_len > 0 && loop_len <= 2 * LOCAL_CROSSING_SPAN + 1 {
                    continue;
                }
                let (p0, p1) = (
                    grid.segments[p.0 as usize].0,
                    grid.segments[p.1 as usize - 1].0,
                );
                let (q0, q1) = (
                    grid.segments[q.0 as usize].0,
                    grid.segments[q.1 as usize - 1].0,
                );
                if p1.abs_diff(q0).max(q1.abs_diff(p0)) as usize <= LOCAL_CROSSING_SPAN {
                    continue;
                }
                // Along the loop between samples `a` and `c` of one closed front.
                let along = |a: usize, c: usize| {
                    let d = a.abs_diff(c);
                    if loop_len > 0 { d.min(loop_len - d) } else { d }
                };
                // A segment's padded box (what its chunk's box is the union of).
                let boxed = |s: u32| {
                    let (a, b) = grid.segments[s as usize];
                    let (pa, pb) = (
                        self.samples.position[a as usize],
                        self.samples.position[b as usize],
                    );
                    (a as usize, b as usize, pa.min(pb) - pad, pa.max(pb) + pad)
                };
                for s in p.0..p.1 {
                    let (a, b, alo, ahi) = boxed(s);
                    for t in q.0..q.1 {
                        let (c, d, clo, chi) = boxed(t);
                        // Neighbouring segments share an endpoint, and segments a few samples
                        // apart along one front are the local scan's (swallow tails).
                        if c == a
                            || c == b
                            || d == a
                            || d == b
                            || along(a, c) <= LOCAL_CROSSING_SPAN
                            || !(alo.cmple(chi).all() && clo.cmple(ahi).all())
                            || self.samples.position[c].distance_squared(self.samples.position[a])
                                > h2
                        {
                            continue;
                        }
                        // (a, b) is the later chunk's: the tangent plane is taken there.
                        if self.segments_cross_on_surface(a, b, c, d) {
                            kill.extend([a, b, c, d]);
                        }
                    }
                }
            }
        }
        for &i in &kill {
            if self.samples.alive[i] {
                self.samples.alive[i] = false;
                if let Some(front) = self.fronts.iter_mut().find(|f| f.range().contains(&i)) {
                    front.live -= 1;
                }
            }
        }
        self.doomed = kill;
        self.grid = grid;
    }

    /// Whether segment `ab` crosses segment `cd`, in the tangent plane at `a`.
    fn segments_cross_on_surface(&self, a: usize, b: usize, c: usize, d: usize) -> bool {
        let pos = &self.samples.position;
        let pa = pos[a];
        let normal = self
            .surface
            .face_normal(self.samples.face[a])
            .unwrap_or(Vec3::Y);
        let (u, w) = normal.any_orthonormal_pair();
        let flat = |q: Vec3| glam::Vec2::new((q - pa).dot(u), (q - pa).dot(w));
        segments_cross(glam::Vec2::ZERO, flat(pos[b]), flat(pos[c]), flat(pos[d]))
    }

    /// Flags swallow-tail samples for removal: both samples of a neighbouring pair whose
    /// directions differ by more than the threshold angle and converge (the paper's rule;
    /// diverging pairs are a convex front, not a fold), and, for folds
    /// spread over several samples that the angle test misses, the loop between a segment
    /// and one of the next few segments it crosses (in the tangent plane of the first).
    ///
    /// Crossing tests are skipped where the front turns by less than 90° over the whole
    /// window: there every direction is within 90° of the first, the curve is monotone
    /// along its first tangent, and it cannot cross itself.
    fn flag_swallow_tails(
        &self,
        front: &Front,
        flagged: &mut [bool],
        (turn, bend): (&mut Vec<f32>, &mut Vec<f32>),
        dead_before: &mut Vec<u32>,
        doomed: &mut Vec<usize>,
    ) {
        let r = front.range();
        let len = r.len();
        let pos = &self.samples.position[r.clone()];
        let dirs = &self.samples.direction[r.clone()];
        let alive = &self.samples.alive[r.clone()];
        let cos_limit = self.settings.swallow_tail_angle.cos();
        // Local index k + m wrapped into the front (m < len), without a division.
        let wrap = |k: usize| if k >= len { k - len } else { k };
        let segments = if front.closed {
            len
        } else {
            len.saturating_sub(1)
        };
        // Prefix sums of an upper bound of each segment's turning angle (π/2 · chord of the
        // two unit directions bounds the angle between them).
        turn.clear();
        turn.push(0.0);
        let mut total = 0.0;
        // Dead samples split a front into chains; monotonicity says nothing across them.
        dead_before.clear();
        let any_dead = alive.iter().any(|&a| !a);
        if any_dead {
            dead_before.push(0u32);
            let mut dead = 0;
            for &a in alive {
                dead += u32::from(!a);
                dead_before.push(dead);
            }
        }
        let dead_before = &dead_before[..];
        let dead_in = |k: usize, m: usize| {
            if !any_dead {
                return false;
            }
            let end = k + m + 1;
            if end <= len {
                dead_before[end] > dead_before[k]
            } else {
                dead_before[len] > dead_before[k] || dead_before[end - len] > 0
            }
        };
        for k in 0..segments {
            let k1 = wrap(k + 1);
            if alive[k] && alive[k1] {
                // A tail is where neighbours' directions converge (the front folds over
                // itself); a large but diverging jump is only a coarse convex front (a short
                // upwind arc), which insertion refines.
                let converging = (dirs[k1] - dirs[k]).dot(pos[k1] - pos[k]) < 0.0;
                if converging && dirs[k].dot(dirs[k1]) < cos_limit {
                    flagged[k] = true;
                    flagged[k1] = true;
                }
                total += std::f32::consts::FRAC_PI_2 * (dirs[k1] - dirs[k]).length();
            }
            turn.push(total);
        }
        let window = LOCAL_CROSSING_SPAN + 1;
        let turning = |k: usize| {
            if k + window <= segments {
                turn[k + window] - turn[k]
            } else if front.closed {
                (total - turn[k]) + turn[(k + window - segments).min(segments)]
            } else {
                total - turn[k]
            }
        };
        // Prefix sums of the polyline's own bends (an upper bound of the angle between
        // consecutive live segments, at joint k between segments k and k + 1): a chain
        // whose tangent turns by less than π in all cannot cross itself (its segments all
        // advance along one direction), so only sharply bent stretches need the scan below.
        bend.clear();
        bend.push(0.0);
        let mut bent = 0.0;
        let joints = if front.closed {
            len
        } else {
            len.saturating_sub(2)
        };
        // Only a segment whose directions turn by a right angle or more over the window
        // asks for the bend (below); a large, gently curved front never does.
        let needs_bend = (0..segments)
            .any(|k| alive[k] && alive[wrap(k + 1)] && !flagged[k] && turning(k) >= FRAC_PI_2);
        let bent_joints = if needs_bend { joints } else { 0 };
        for k in 0..bent_joints {
            let (k1, k2) = (wrap(k + 1), wrap(k + 2));
            if alive[k] && alive[k1] && alive[k2] {
                let (a, b) = (pos[k1] - pos[k], pos[k2] - pos[k1]);
                let ab = (a.length_squared() * b.length_squared()).sqrt();
                bent += if ab > 0.0 {
                    // The chord c of the two unit tangents: the angle is 2·asin(c/2), at most
                    // c·(1 + c²/18) up to a right angle and π/2·c beyond.
                    let c2 = (2.0 - 2.0 * a.dot(b) / ab).max(0.0);
                    let c = c2.sqrt();
                    if c2 <= 2.0 {
                        c * (1.0 + c2 / 18.0)
                    } else {
                        std::f32::consts::FRAC_PI_2 * c
                    }
                } else {
                    std::f32::consts::PI
                };
            }
            bend.push(bent);
        }
        let bending = |k: usize, window: usize| {
            if !needs_bend {
                // (Never asked; as if sharply bent, which only costs a scan.)
                std::f32::consts::PI
            } else if k + window <= joints {
                bend[k + window] - bend[k]
            } else if front.closed {
                (bent - bend[k]) + bend[(k + window - joints).min(joints)]
            } else {
                bent - bend[k]
            }
        };
        // Nothing below would scan: no segment turns by a right angle over the window, and no
        // dead samples split the front.
        if !needs_bend && !any_dead {
            return;
        }
        let reach2 = 4.0 * self.h_max * self.h_max;
        let window = LOCAL_CROSSING_SPAN.min(len / 3);
        for k in 0..segments {
            let k1 = wrap(k + 1);
            // (Three quarters of π: a margin for the projection onto k's tangent plane.)
            if !alive[k]
                || !alive[k1]
                || flagged[k]
                || ((turning(k) < FRAC_PI_2 || bending(k, window) < 0.75 * std::f32::consts::PI)
                    && !dead_in(k, window))
            {
                continue;
            }
            let p = pos[k];
            let mut basis = None;
            // A loop spanning a third of the front or more is the front itself, not a tail.
            for m in 2..=window {
                if !front.closed && k + m + 1 >= len {
                    break;
                }
                let (j, j1) = (wrap(k + m), wrap(k + m + 1));
                if !alive[j] || !alive[j1] {
                    continue;
                }
                // Segments farther apart than two spacings cannot cross: skip the projection.
                if pos[j].distance_squared(p) > reach2 {
                    continue;
                }
                let (u, w) = *basis.get_or_insert_with(|| {
                    let i = r.start + k;
                    let n = match self.normal_at.get(i) {
                        Some(&n) if self.normal_epoch == self.layout_epoch => n,
                        _ => self
                            .surface
                            .face_normal(self.samples.face[i])
                            .unwrap_or(Vec3::Y),
                    };
                    n.any_orthonormal_pair()
                });
                let flat = |q: Vec3| glam::Vec2::new((q - p).dot(u), (q - p).dot(w));
                if segments_cross(glam::Vec2::ZERO, flat(pos[k1]), flat(pos[j]), flat(pos[j1])) {
                    if dead_in(k, m) {
                        // Two chains of one front overlapping (arms meeting): the samples
                        // that have run into each other's ground die there.
                        doomed.extend([k1, j]);
                    } else {
                        // A fold within one chain: cut the loop.
                        for l in 1..=m {
                            flagged[wrap(k + l)] = true;
                        }
                    }
                    break;
                }
            }
        }
    }

    /// Whether chain ends `a` and `b` (separated by dead samples) should rejoin.
    fn reconnects(&self, a: usize, b: usize) -> bool {
        let (pa, pb) = (self.samples.position[a], self.samples.position[b]);
        if pa.distance(pb) > 2.0 * self.h_max {
            return false;
        }
        let mid = self.project_between(a, b, 0.5);
        matches!(self.is_burnt(mid), Ok(false))
    }

    /// The surface point at fraction `f` along the front from sample `a` to sample `b`.
    ///
    /// The front between two samples is taken as the circular arc their directions define
    /// (the chord pushed out by its sagitta along the mean direction), so refining a
    /// round front does not shrink it; then it is projected onto the surface: onto the
    /// samples' own faces when close, through the BVH otherwise.
    fn project_between(&self, a: usize, b: usize, f: f32) -> SurfacePoint {
        let (pa, pb) = (self.samples.position[a], self.samples.position[b]);
        let (da, db) = (self.samples.direction[a], self.samples.direction[b]);
        let chord = pb - pa;
        let gap = chord.length();
        let mean = (da + db).normalize_or_zero();
        // Angle between the directions; positive when they diverge (a convex front).
        let turn = da.angle_between(db).min(std::f32::consts::FRAC_PI_2);
        let sign = if (db - da).dot(chord) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        let sagitta = 0.5 * gap * (0.25 * turn).tan() * sign;
        let q = pa.lerp(pb, f) + mean * (sagitta * 4.0 * f * (1.0 - f));
        self.project_near(q, a, b, gap)
    }

    /// Projects `q` onto the surface: onto the faces of samples `a` and `b` when it lands
    /// there (within 5% of their gap), through the BVH otherwise.
    fn project_near(&self, q: Vec3, a: usize, b: usize, gap: f32) -> SurfacePoint {
        let (fa, fb) = (self.samples.face[a], self.samples.face[b]);
        match self.surface.closest_point_among(q, &[fa, fb]) {
            Some(hit) if hit.distance <= 0.05 * gap => hit.point,
            _ => self
                .surface
                .closest_point(q)
                .map(|h| h.point)
                .unwrap_or(SurfacePoint::new(fa, self.samples.bary[a])),
        }
    }

    /// Huygens at a chain end: when live sample `end` has moved more than h_max from its
    /// dead neighbour `dead` and the ground beside it on that open side has not burnt (the
    /// shadow behind an obstacle or a hole, a strip along a boundary, a gap between two
    /// fronts), a new sample starts there, 3/4 h_max to the side, heading 45° toward the
    /// open side. Fronts so wrap around obstacles instead of leaving their shadow unburnt.
    fn grow_chain_end(&mut self, end: usize, dead: usize, out: &mut FrontSamples) -> u32 {
        let (pe, pd) = (self.samples.position[end], self.samples.position[dead]);
        let gap = pe.distance(pd);
        if gap <= self.h_max || !gap.is_finite() {
            return 0;
        }
        let d = self.samples.direction[end];
        let side = pd - pe;
        let side = (side - d * side.dot(d)).normalize_or_zero();
        let q = pe + side * (0.75 * self.h_max);
        let point = self.project_near(q, end, end, self.h_max);
        // Off the surface (over a hole or past a boundary), or already burnt: nothing to do.
        let on_surface = self
            .surface
            .position(point)
            .is_ok_and(|p| p.distance(q) < 0.25 * self.h_max);
        if !on_surface || !matches!(self.is_burnt(point), Ok(false)) {
            return 0;
        }
        let Ok(t) = self.surface.tangent_at(point, d + side) else {
            return 0;
        };
        let s = self.sample_from(&t, self.samples.speed[end]);
        out.push(s);
        1
    }

    /// Inserts samples between live neighbours `a` and `b` farther apart than h_max.
    fn insert_between(&mut self, a: usize, b: usize, out: &mut FrontSamples) -> u32 {
        let gap = self.samples.position[a].distance(self.samples.position[b]);
        if gap <= self.h_max || !gap.is_finite() {
            return 0;
        }
        // Enough pieces for each to be at most h_max; bounded for safety.
        let pieces = ((gap / self.h_max).ceil() as u32).clamp(2, 1024);
        let mut inserted = 0;
        for k in 1..pieces {
            let f = k as f32 / pieces as f32;
            let point = self.project_between(a, b, f);
            let dir = self.samples.direction[a].lerp(self.samples.direction[b], f);
            if dir.length_squared() < 1e-12 {
                continue;
            }
            let Ok(t) = self.surface.tangent_at(point, dir) else {
                continue;
            };
            let speed = self.samples.speed[a] + (self.samples.speed[b] - self.samples.speed[a]) * f;
            let s = self.sample_from(&t, speed);
            out.push(s);
            inserted += 1;
        }
        inserted
    }
}

/// The earliest burn-out time of `burning` (infinite when empty).
fn earliest_burn_out(burning: &[u32], burn_out: &[f32]) -> f32 {
    burning
        .iter()
        .map(|&v| burn_out[v as usize])
        .fold(f32::INFINITY, f32::min)
}

/// The weight (sum of barycentrics) of `p`'s corners for which `pred` holds.
fn corner_weight(surface: &Surface, p: SurfacePoint, pred: impl Fn(u32) -> bool) -> f32 {
    let verts = surface.face(p.face).unwrap_or([0; 3]);
    (0..3).filter(|&c| pred(verts[c])).map(|c| p.bary[c]).sum()
}

/// A per-vertex value interpolated at `bary` in `face`.
fn interpolate(surface: &Surface, face: u32, bary: [f32; 3], values: &[f32]) -> f32 {
    let v = surface.face(face).unwrap_or([0; 3]);
    bary[0] * values[v[0] as usize]
        + bary[1] * values[v[1] as usize]
        + bary[2] * values[v[2] as usize]
}

/// The 3-D position of `p` from the welded vertex positions.
#[inline]
fn point_position(surface: &Surface, vertex_pos: &[Vec3], p: SurfacePoint) -> Vec3 {
    let v = surface.face(p.face).unwrap_or([0; 3]);
    vertex_pos[v[0] as usize] * p.bary[0]
        + vertex_pos[v[1] as usize] * p.bary[1]
        + vertex_pos[v[2] as usize] * p.bary[2]
}

/// The corners after corner `c` of a face, in order.
const OTHER_CORNERS: [(usize, usize); 3] = [(1, 2), (2, 0), (0, 1)];
/// Most threads [`FireSim::set_threads`] takes.
const MAX_THREADS: usize = 64;
/// Fewest live samples per thread worth a thread of its own.
const PARALLEL_MIN_SAMPLES: usize = 1024;

/// What a chunk of samples found while advancing, applied afterwards in chunk order.
struct AdvanceScratch {
    /// The faces the sample being moved swept.
    path: Vec<u32>,
    /// Burn proposals `(vertex, time, front, direction, wind)`, in sample order.
    offers: Vec<(u32, f32, FrontId, Vec3, Vec3)>,
    /// Scorch levels `(vertex, level)` (applied as a maximum).
    scorch: Vec<(u32, f32)>,
    /// Vertices around samples that died (pocket seeds), in sample order.
    deaths: Vec<u32>,
    /// `(front index, samples that died)`.
    died: Vec<(u32, u32)>,
    max_speed: f32,
}

impl Default for AdvanceScratch {
    fn default() -> Self {
        Self {
            path: Vec::new(),
            offers: Vec::new(),
            scorch: Vec::new(),
            deaths: Vec::new(),
            died: Vec::new(),
            max_speed: 0.0,
        }
    }
}

impl AdvanceScratch {
    fn clear(&mut self) {
        self.offers.clear();
        self.scorch.clear();
        self.deaths.clear();
        self.died.clear();
        self.max_speed = 0.0;
    }
}

/// What advancing samples reads (nothing of it changes while they move).
struct AdvanceContext<'a> {
    surface: &'a Surface,
    burn: &'a BurnState,
    vertex_pos: &'a [Vec3],
    wind_at: &'a [Vec3],
    span: &'a [f32],
    fronts: &'a [Front],
    law: SpeedLaw,
    uniform_fuel: Option<f32>,
    /// Whether any ground is wet at the start of the step.
    wet: bool,
    /// Whether every vertex can burn this step (uniform positive fuel, nothing wet): no
    /// per-vertex fuel or wetness lookups.
    burnable_everywhere: bool,
    t0: f32,
    t1: f32,
    h_max: f32,
    /// Own-front ground burnt before this is "long burnt" (see `merges`).
    self_merge_before: f32,
    /// Age after which a front's arms may meet.
    grown_after: f32,
    /// Longest advance in one step.
    reach_limit: f32,
    dt: f32,
}

/// The columns a chunk of samples moves: samples `base..base + len`.
struct SampleColumns<'a> {
    base: usize,
    face: &'a mut [u32],
    bary: &'a mut [[f32; 3]],
    dir: &'a mut [glam::Vec2],
    position: &'a mut [Vec3],
    direction: &'a mut [Vec3],
    speed: &'a mut [f32],
    alive: &'a mut [bool],
    /// The face normal where each moved sample ends (`FireSim::normal_at`).
    normal: &'a mut [Vec3],
}

impl<'a> SampleColumns<'a> {
    /// Samples before index `at` (absolute) and from it on.
    fn split_at(self, at: usize) -> (Self, Self) {
        let k = at.saturating_sub(self.base).min(self.face.len());
        let (face, face2) = self.face.split_at_mut(k);
        let (bary, bary2) = self.bary.split_at_mut(k);
        let (dir, dir2) = self.dir.split_at_mut(k);
        let (position, position2) = self.position.split_at_mut(k);
        let (direction, direction2) = self.direction.split_at_mut(k);
        let (speed, speed2) = self.speed.split_at_mut(k);
        let (alive, alive2) = self.alive.split_at_mut(k);
        let (normal, normal2) = self.normal.split_at_mut(k);
        (
            Self {
                base: self.base,
                face,
                bary,
                dir,
                position,
                direction,
                speed,
                alive,
                normal,
            },
            Self {
                base: self.base + k,
                face: face2,
                bary: bary2,
                dir: dir2,
                position: position2,
                direction: direction2,
                speed: speed2,
                alive: alive2,
                normal: normal2,
            },
        )
    }
}

impl AdvanceContext<'_> {
    #[inline]
    fn point_position(&self, p: SurfacePoint) -> Vec3 {
        point_position(self.surface, self.vertex_pos, p)
    }

    /// Whether a live sample at `p` heading `d` with speed `v`, of front `front`, in face
    /// `face`, has run into burnt ground and dies (see the module docs, step 3).
    fn merges(&self, face: usize, p: Vec3, d: Vec3, v: f32, front: &Front) -> bool {
        if !self.burn.face_burnt[face] {
            return false;
        }
        // A young front (still within a few spacings of its ignition point) has all its
        // directions in the same faces: its arms cannot meet yet.
        let grown = self.t1 - front.ignited_at > self.grown_after;
        let verts = self.surface.face(face as u32).unwrap_or([0; 3]);
        // Ground ahead burnt by another front, or by another arm of our own front coming
        // the other way: merge at once.
        let head_on = verts.iter().any(|&x| {
            let x = x as usize;
            (self.vertex_pos[x] - p).dot(d) > 1e-6 * self.h_max
                && (self.burn.front[x] != front.id
                    || (grown && self.burn.direction[x].dot(d) < 0.0))
        });
        // Our own front's ground, burnt well before we could have got here (a slow sample
        // gets the time it needs to cross a spacing).
        let own_before = self.self_merge_before
            - if v > 0.0 {
                self.h_max / v
            } else {
                f32::INFINITY
            };
        head_on
            || verts
                .iter()
                .all(|&x| self.burn.arrival[x as usize] < own_before)
    }

    /// Offers vertex `x` to a sample's front line: behind the line (and within its lateral
    /// span) it burnt `(x−p)·d / v` ago; ahead of it, it is only scorched — unless the sample
    /// is dying on the boundary (`boundary_end`), whose line still sweeps the boundary
    /// vertices ahead of it: those burn when the line reaches them.
    #[inline(always)]
    fn consider(&self, out: &mut AdvanceScratch, x: u32, line: &FrontLine, boundary_end: bool) {
        let xi = x as usize;
        if self.burn.front[xi] != NO_FRONT
            || !(self.burnable_everywhere || self.burn.can_burn(x, line.t1))
        {
            return;
        }
        let r = self.vertex_pos[xi] - line.p;
        let ahead = r.dot(line.d);
        if beyond(r - line.d * ahead, line.span) {
            return;
        }
        if ahead > 0.0 {
            if boundary_end && line.v > 0.0 {
                out.offers
                    .push((x, line.t1 + ahead / line.v, line.front, line.d, line.w));
                return;
            }
            // Not reached yet: scorch it a little (display only, monotone).
            let reach = 2.0 * self.h_max;
            if ahead < reach {
                let s = SCORCH * (1.0 - ahead / reach).powi(2);
                if s > self.burn.level[xi] {
                    out.scorch.push((x, s));
                }
            }
            return;
        }
        let tau = if line.v > 0.0 {
            line.t1 + ahead / line.v
        } else {
            line.t1
        };
        // A line only claims ground it swept lately (within CLAIM_STEPS steps) and since its
        // front was lit: a vertex farther behind it was passed, if at all, by the line of a
        // sample that was elsewhere then — another arm of the front coming the other way, or
        // the far side of the ignition point — and is another sample's or the relaxation's
        // to burn, never "burnt before this sample got near".
        if tau < line.claim_from {
            return;
        }
        out.offers.push((x, tau, line.front, line.d, line.w));
    }
}

/// Whether `a` and `b` are the same vector to the bit.
#[inline(always)]
fn same_bits(a: glam::Vec2, b: glam::Vec2) -> bool {
    a.x.to_bits() == b.x.to_bits() && a.y.to_bits() == b.y.to_bits()
}

/// `v.length() > span`, to the bit, with the square root taken only in the thin shell
/// where squared lengths cannot decide (a square root is a long wait on the critical path).
#[inline(always)]
fn beyond(v: Vec3, span: f32) -> bool {
    /// Far wider than the rounding of `span²` and of the squared length.
    const SHELL: f32 = 1e-4;
    let (q, s2) = (v.length_squared(), span * span);
    if !s2.is_normal() {
        // (Rounded too coarsely, or overflowed, for the shell test.)
        v.length() > span
    } else if q > s2 * (1.0 + SHELL) {
        true
    } else if q < s2 * (1.0 - SHELL) {
        false
    } else {
        q.sqrt() > span
    }
}

/// Moves the live samples of one chunk (see `FireSim::advance_samples`).
fn advance_chunk(ctx: &AdvanceContext<'_>, cols: SampleColumns<'_>, out: &mut AdvanceScratch) {
    let surface = ctx.surface;
    let base = cols.base;
    let end = base + cols.face.len();
    let mut path = std::mem::take(&mut out.path);
    let first = ctx
        .fronts
        .partition_point(|f| (f.start + f.len) as usize <= base);
    for (fi, front) in ctx.fronts.iter().enumerate().skip(first) {
        let r = front.range();
        if r.start >= end {
            break;
        }
        let mut died = 0;
        for i in r.start.max(base)..r.end.min(end) {
            let k = i - base;
            if !cols.alive[k] {
                continue;
            }
            let (face, bary) = (cols.face[k], cols.bary[k]);
            // Uniform fuel and no wet ground (the common case) need no lookups.
            let fuel = ctx
                .uniform_fuel
                .unwrap_or_else(|| interpolate(surface, face, bary, &ctx.burn.fuel));
            let wet = ctx.wet
                && corner_weight(surface, SurfacePoint::new(face, bary), |v| {
                    ctx.burn.wet_until[v as usize] > ctx.t0
                }) >= 0.5;
            if fuel < MIN_FUEL || wet {
                cols.alive[k] = false;
                died += 1;
                continue;
            }
            let d = cols.direction[k];
            let w = ctx.wind_at[i];
            let v = ctx.law.at(d, w, fuel);
            out.max_speed = out.max_speed.max(v);
            let mut tangent = SurfaceTangent {
                point: SurfacePoint::new(face, bary),
                dir: cols.dir[k],
            };
            // At most MAX_ADVANCE_SPACINGS spacings per step: a step stays bounded whatever
            // the speed (a fire that fast is under-resolved anyway).
            let reach = (v * ctx.dt).min(ctx.reach_limit);
            let adv = surface.advance_into(&mut tangent, reach, &mut path, MAX_STEP_CROSSINGS);
            let p1 = ctx.point_position(tangent.point);
            // A third of the samples end in the face they started in, heading the same way
            // to the bit: their 3-D direction is the one they had (every sample's is
            // `tangent_direction_3d` of its face and direction), without the square root and
            // division that would hold up everything below.
            let d1 = if tangent.point.face == face && same_bits(tangent.dir, cols.dir[k]) {
                d
            } else {
                surface.tangent_direction_3d(&tangent)
            };
            // (The face's axes are in cache: `d1` just read them, or this sample last step.)
            cols.normal[k] = surface.face_normal(tangent.point.face).unwrap_or(Vec3::Y);
            cols.face[k] = tangent.point.face;
            cols.bary[k] = tangent.point.bary;
            cols.dir[k] = tangent.dir;
            cols.position[k] = p1;
            cols.direction[k] = d1;
            cols.speed[k] = v;
            // Burn candidates: the vertices of every face the sample swept.
            let line = FrontLine {
                p: p1,
                d: d1,
                v,
                w,
                span: ctx.span[i],
                t1: ctx.t1,
                front: front.id,
                claim_from: (ctx.t1 - CLAIM_STEPS * ctx.dt).max(front.ignited_at),
            };
            // Consecutive faces share an edge: its two vertices are considered once (a
            // second look would offer the same time and scorch the same level).
            let (mut last_face, mut last_verts) = (u32::MAX, [u32::MAX; 3]);
            for &f in &path {
                // A burnt face has nothing left to offer.
                if f == last_face || ctx.burn.face_burnt[f as usize] {
                    continue;
                }
                last_face = f;
                let verts = surface.face(f).unwrap_or([0; 3]);
                for x in verts {
                    if !last_verts.contains(&x) {
                        ctx.consider(out, x, &line, false);
                    }
                }
                last_verts = verts;
            }
            let stopped = adv.stop != TraceStop::Length;
            let end_verts = surface.face(tangent.point.face).unwrap_or([0; 3]);
            if stopped && v > 0.0 {
                // Dying on a boundary: the front line still sweeps the boundary vertices
                // of this face ahead of it; no later sample may pass them.
                for x in end_verts {
                    if surface.vertex_kind(x) != Some(crate::VertexKind::Interior) {
                        ctx.consider(out, x, &line, true);
                    }
                }
            }
            let merged = ctx.merges(tangent.point.face as usize, p1, d1, v, front);
            if stopped || merged {
                // Where a sample dies, a pocket may be left: look there after the commit.
                out.deaths.extend(end_verts);
                cols.alive[k] = false;
                died += 1;
            }
        }
        if died > 0 {
            out.died.push((fi as u32, died));
        }
    }
    out.path = path;
}

/// Rejects settings [`FireSim::new`] cannot run with.
fn check_settings(settings: &FireSimSettings) -> Result<(), FireError> {
    let check = |name: &'static str, value: f32, ok: bool| {
        if ok && value.is_finite() {
            Ok(())
        } else {
            Err(FireError::InvalidSetting { name, value })
        }
    };
    check("speed", settings.speed, settings.speed > 0.0)?;
    check("k_wind", settings.k_wind, true)?;
    check("k_slope", settings.k_slope, true)?;
    check("gravity", settings.gravity.length(), true)?;
    check(
        "h_min_fraction",
        settings.h_min_fraction,
        settings.h_min_fraction > 0.0 && settings.h_min_fraction < 0.5,
    )?;
    check(
        "swallow_tail_angle",
        settings.swallow_tail_angle,
        settings.swallow_tail_angle > 0.0,
    )?;
    check("burn_time", settings.burn_time, settings.burn_time >= 0.0)?;
    check(
        "initial_samples",
        settings.initial_samples as f32,
        settings.initial_samples >= 3,
    )?;
    if let Some(h) = settings.h_max {
        check("h_max", h, h > 0.0)?;
    }
    if let Some(dt) = settings.dt {
        check("dt", dt, dt > 0.0)?;
    }
    Ok(())
}

/// A hash table of chained buckets of front segments (see [`FireSim::untangle`]).
#[derive(Default)]
struct SegmentGrid {
    /// Per slot: the stamp of the step that wrote it and its first entry.
    heads: Vec<(u32, u32)>,
    /// Chunk, its cell, and the next entry of its bucket (`u32::MAX` ends it).
    entries: Vec<(u32, glam::IVec3, u32)>,
    /// Live segments `(a, b)`, chunk by chunk.
    segments: Vec<(u32, u32)>,
    /// Chunks: their segments (a range of `segments`) and the union of their boxes.
    chunks: Vec<(u32, u32, Vec3, Vec3)>,
    /// Per chunk: its front's first pool index and, for a closed front, its length (0 for
    /// an open one): distances along a loop wrap around.
    chunk_fronts: Vec<(u32, u32)>,
    stamp: u32,
}

/// A sample's front line at the end of a step: what burn candidates are measured against.
struct FrontLine {
    /// Where the sample is.
    p: Vec3,
    /// Its unit direction.
    d: Vec3,
    /// Its speed.
    v: f32,
    /// The wind it felt.
    w: Vec3,
    /// Its lateral span.
    span: f32,
    /// The time at the end of the step.
    t1: f32,
    /// Its front.
    front: FrontId,
    /// The earliest time it claims: `CLAIM_STEPS` steps back, and never before its front
    /// was lit (see `AdvanceContext::consider`).
    claim_from: f32,
}

/// True when segments `ab` and `cd` cross properly.
fn segments_cross(a: glam::Vec2, b: glam::Vec2, c: glam::Vec2, d: glam::Vec2) -> bool {
    let side = |p: glam::Vec2, q: glam::Vec2, r: glam::Vec2| (q - p).perp_dot(r - p);
    side(a, b, c) * side(a, b, d) < 0.0 && side(c, d, a) * side(c, d, b) < 0.0
}

// A simulation moves between threads (Bevy's task pools) and is shared read-only.
const _: () = {
    const fn send_sync<T: Send + Sync>() {}
    send_sync::<FireSim>();
};

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The unburnt-corner counts kept as vertices burn equal a recount from the burn
    /// state, step after step, through merging fronts and pockets.
    #[test]
    fn unburnt_corner_counts_stay_exact() {
        let surface = Arc::new(Surface::from_mesh(&crate::shapes::icosphere(3)).unwrap());
        let mut fire = FireSim::new(Arc::clone(&surface), FireSimSettings::default()).unwrap();
        for v in [0, 40, 300] {
            fire.ignite(IgnitionSite::Vertex(v)).unwrap();
        }
        let mut checked = 0;
        while !fire.is_finished() {
            fire.step();
            let kept = fire.unburnt_corners.clone();
            fire.count_unburnt_corners();
            assert_eq!(kept, fire.unburnt_corners, "after step {}", fire.steps());
            checked += 1;
        }
        assert!(checked > 10);
        // Burnt out: no vertex has an unburnt neighbour left.
        assert!(fire.unburnt_corners.iter().all(|&c| c == 0));
    }

    /// The shell test answers exactly what the square root would, near the boundary, far
    /// from it, and at extreme scales.
    #[test]
    fn beyond_is_length_greater_than_span_to_the_bit() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let mut near = 0;
        for _ in 0..200_000 {
            let scale = 10f32.powi(rng.random_range(-30..30));
            let v = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            ) * scale;
            // Spans at, just around and away from the length.
            let len = v.length();
            let span = match rng.random_range(0..4) {
                0 => len,
                1 => f32::from_bits(len.to_bits().wrapping_add(rng.random_range(0..8))),
                2 => f32::from_bits(len.to_bits().saturating_sub(rng.random_range(0..8))),
                _ => len * rng.random_range(0.5..2.0),
            };
            if !span.is_finite() {
                continue;
            }
            near += usize::from((len - span).abs() <= 1e-6 * span);
            assert_eq!(beyond(v, span), v.length() > span, "{v:?} vs {span}");
        }
        assert!(near > 50_000, "boundary cases tried: {near}");
        for (v, span) in [
            (Vec3::ZERO, 0.0),
            (Vec3::splat(f32::MAX), 1.0),
            (Vec3::X, f32::MAX),
            (Vec3::X * 1e-30, 1e-30),
            (Vec3::splat(f32::NAN), 1.0),
            (Vec3::X, f32::INFINITY),
        ] {
            assert_eq!(beyond(v, span), v.length() > span, "{v:?} vs {span}");
        }
    }
}
