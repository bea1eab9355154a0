//! [`FireSim`]: fire fronts spreading over one surface (paper §2.2, §3.2, §3.3, §3.5, §3.7).
//!
//! Each fixed step runs five stages, each rule in a file of its own (and each stage callable
//! on its own, so a host can schedule them: [`FireSim::step`] runs them in order):
//! 1. **Advance** ([`crate::front::advance`]): every live sample moves `v·dt` along its straightest geodesic at the
//!    speed law of [`crate::front::speed`]. Starting on a vertex, a sample leaves strictly
//!    inside the corner that holds its direction (see [`crate::geodesic`]).
//! 2. **Burn** (found by the advance, committed by [`crate::burn::commit`]): the vertices of every face a sample crossed are tested against the sample's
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
//! 3. **Merge** ([`crate::front::advance`]): a face is burnt when its three vertices are. A live sample in a burnt face
//!    dies when a vertex ahead of it was burnt by another front, or by an arm of its own
//!    front heading the other way, or when its own front burnt the whole face
//!    [`SELF_MERGE_STEPS`] steps earlier: that is how fronts merge with each other and with
//!    themselves, and why no ground burns twice.
//! 4. **Resample** each front: remove swallow-tail samples ([`crate::front::swallow_tail`]) (neighbours whose directions
//!    converge and differ by more than the threshold angle; folds found by a local crossing
//!    scan), delete samples closer than `h_min` to their predecessor (never below the initial
//!    sample count), insert samples ([`crate::front::resample`]) where neighbours are farther than `h_max` apart (on the
//!    arc their directions define, projected onto the surface), reconnect
//!    ([`crate::front::chain_ends`]) two chain ends
//!    separated by dead samples when the ground between them is still unburnt, and grow chain
//!    ends sideways into unburnt shadow (behind holes, along boundaries, and between an
//!    open front's end and the boundary it was lit on).
//! 5. **Untangle** ([`crate::front::untangle`]): live segments anywhere that cross another live segment (arms of fronts
//!    that ran into each other) kill their endpoints, so every front stays a simple curve.
//!
//! Small unburnt pockets enclosed by burnt ground (where samples died, or that the front
//! passed around) are filled from their neighbours' arrival times ([`crate::burn::pockets`]).
//!
//! This module holds the simulation's state and its stage order; [`ignite`] lights fronts,
//! [`settings`] validates what a simulation is made with, and [`snapshot`] saves and
//! restores it.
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
//! but they could burn it early — a sample grown to the side of a chain end starts at the
//! end's time, so in an obstacle's shadow, where the wave is a circle about the obstacle's
//! corner, it is moved back onto that circle (and one round the corner, out of the end's
//! sight, is not grown); and lines claim only ground they swept, so an arm coming the other
//! way never claims ground "passed" before it got there.
//!
//! Measured against exact geodesic distance on thirteen mesh families with fixed and random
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

use std::sync::Arc;

use glam::Vec3;

use crate::burn::BurnState;
use crate::burn::relax::ArrivalRelaxation;
use crate::front::advance::{AdvanceScratch, MAX_THREADS};
use crate::front::speed::SpeedLaw;
use crate::front::swallow_tail::SwallowTailScratch;
use crate::front::untangle::SegmentGrid;
use crate::front::{Front, FrontId, FrontSamples, FrontView, NO_FRONT};
use crate::parallel::{HostPool, JobPool};
use crate::surface::{Surface, SurfacePoint};
use crate::wind::{UniformWind, WindSource};

pub mod ignite;
pub mod settings;
pub mod snapshot;
#[cfg(test)]
pub(crate) mod testing;

pub use crate::front::advance::{MAX_ADVANCE_SPACINGS, MAX_STEP_CROSSINGS, SELF_MERGE_STEPS};
pub use ignite::{Ignition, IgnitionSite};
pub use settings::{FireError, FireSimSettings};
pub(crate) use settings::{check_dt, check_settings};

/// At least this many spacings across the bounding-box diagonal (coarse meshes), whatever
/// [`FireSimSettings::h_max_edges`] asks.
const DEFAULT_SPACINGS_ACROSS: f32 = 20.0;
/// Interpolated fuel below which a sample dies (the ground is not flammable).
pub(crate) const MIN_FUEL: f32 = 1e-3;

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
    pub(crate) surface: Arc<Surface>,
    pub(crate) settings: FireSimSettings,
    pub(crate) h_max: f32,
    pub(crate) h_min: f32,
    pub(crate) dt: f32,
    pub(crate) time: f64,
    pub(crate) steps: u64,
    pub(crate) fronts: Vec<Front>,
    pub(crate) samples: FrontSamples,
    pub(crate) next: FrontSamples,
    pub(crate) next_front_id: FrontId,
    pub(crate) next_sample_id: u32,
    pub(crate) burn: BurnState,
    pub(crate) wind: Box<dyn WindSource>,
    pub(crate) vertex_pos: Vec<Vec3>,
    /// Angle-weighted unit normals (flames leave the surface along them).
    pub(crate) vertex_normal: Vec<Vec3>,
    /// In f64: areas of huge faces (coordinates near 1e20 and beyond) overflow f32.
    pub(crate) face_area: Vec<f64>,
    pub(crate) total_area: f64,
    pub(crate) burnt_area: f64,
    pub(crate) reachable: Vec<bool>,
    pub(crate) burning: Vec<u32>,
    /// No vertex of `burning` burns out before this (a lower bound), so pruning the list
    /// before then would remove nothing.
    pub(crate) burning_until: f32,
    /// `Some(f)` while every vertex has fuel `f` (no per-sample interpolation needed).
    pub(crate) uniform_fuel: Option<f32>,
    /// The latest time any vertex stays wet (no wetness lookups before or after).
    pub(crate) wet_until: f32,
    pub(crate) unburnt_reachable: usize,
    pub(crate) max_samples: usize,
    /// Threads [`FireSim::advance_fronts`] may use (results do not depend on it).
    pub(crate) threads: usize,
    /// Where the parallel chunks run.
    pub(crate) pool: HostPool,
    // Scratch, reused every step.
    /// Per chunk of samples advanced together (one per thread).
    pub(crate) advance_scratch: Vec<AdvanceScratch>,
    pub(crate) span: Vec<f32>,
    pub(crate) pending_time: Vec<f32>,
    pub(crate) pending_front: Vec<FrontId>,
    pub(crate) pending_dir: Vec<Vec3>,
    pub(crate) pending_wind: Vec<Vec3>,
    /// Arrival times from burnt neighbours (see [`crate::burn::relax`]).
    pub(crate) relax: ArrivalRelaxation,
    /// The surface's reflex boundary corners (`burn::corners`).
    pub(crate) reflex_corners: crate::burn::corners::ReflexCorners,
    /// Vertices burnt in the commit under way, to offer their neighbours estimates.
    pub(crate) newly: Vec<u32>,
    pub(crate) touched: Vec<u32>,
    pub(crate) later: Vec<u32>,
    pub(crate) enclosed: Vec<u32>,
    pub(crate) checked: Vec<u64>,
    /// Per vertex: how many of the other corners of its faces are unburnt (twice its face
    /// count, less one for each burnt one): the pocket test's unburnt-neighbour count,
    /// without a walk around the vertex.
    pub(crate) unburnt_corners: Vec<u32>,
    /// Flood-fill membership stamps for [`FireSim::collect_enclosed`].
    pub(crate) in_flood: Vec<u32>,
    pub(crate) death_seeds: Vec<u32>,
    pub(crate) flood_id: u32,
    /// Samples a front keeps while resampling, each with its distance to the one before
    /// (NaN where not measured).
    pub(crate) keep: Vec<(u32, f32)>,
    /// Swallow-tail flags per sample, from [`FireSim::prune_swallow_tails`], valid while
    /// `flags_epoch == layout_epoch`.
    pub(crate) flagged: Vec<bool>,
    pub(crate) flags_epoch: u64,
    /// Wind per sample, from [`FireSim::sample_wind`], valid while `wind_epoch == layout_epoch`.
    pub(crate) wind_at: Vec<Vec3>,
    pub(crate) wind_epoch: u64,
    /// Face normal per sample, from the latest advance (a cache for the swallow-tail
    /// test, which would otherwise look faces up all over the mesh), valid while
    /// `normal_epoch == layout_epoch` for the samples it covers.
    pub(crate) normal_at: Vec<Vec3>,
    pub(crate) normal_epoch: u64,
    /// Bumped whenever samples are added, removed or reordered.
    pub(crate) layout_epoch: u64,
    /// The swallow-tail rule's scratch ([`crate::front::swallow_tail`]).
    pub(crate) swallow_tails: SwallowTailScratch,
    /// Bucketed live segments for [`FireSim::untangle`].
    pub(crate) grid: SegmentGrid,
    pub(crate) stack: Vec<u32>,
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

impl FireSimSettings {
    /// The largest sample spacing on `surface` for `edges` mean edge lengths, but at least
    /// 20 spacings across its bounding-box diagonal (a coarse mesh still gets a front of
    /// several samples): what `h_max: None` gives with ¾ of an edge.
    ///
    /// ```
    /// use mesh_fire::{FireSimSettings, Surface, shapes};
    /// let surface = Surface::from_mesh(&shapes::icosphere(3)).unwrap();
    /// let h = FireSimSettings::spacing_for(&surface, 0.75);
    /// assert!((h - 0.75 * surface.mean_edge_length()).abs() < 1e-6);
    /// ```
    pub fn spacing_for(surface: &Surface, edges: f32) -> f32 {
        let [lo, hi] = surface.bounds();
        (edges * surface.mean_edge_length()).min((hi - lo).length() / DEFAULT_SPACINGS_ACROSS)
    }
}

impl FireSim {
    /// A fire simulation on `surface`; nothing burns until [`FireSim::ignite`].
    pub fn new(surface: Arc<Surface>, settings: FireSimSettings) -> Result<Self, FireError> {
        check_settings(&settings)?;
        let h_max = match settings.h_max {
            Some(h) => h,
            None => FireSimSettings::spacing_for(&surface, settings.h_max_edges),
        };
        let dt = match settings.dt {
            Some(dt) => dt,
            None => settings.speed_law().spacing_dt(h_max),
        };
        let vertices = surface.vertex_count();
        let faces = surface.face_count();
        let vertex_pos: Vec<Vec3> = (0..vertices as u32)
            .map(|v| surface.vertex_position(v).unwrap_or(Vec3::ZERO))
            .collect();
        let reflex_corners = crate::burn::corners::ReflexCorners::of(&surface, &vertex_pos);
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
            reflex_corners,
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
            swallow_tails: SwallowTailScratch::default(),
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

    /// Smallest and largest sample spacing in force (`h_min`, `h_max`).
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
        self.speed_law().spacing_dt(self.h_max)
    }

    /// Changes the fixed time step (a host whose clock changed rate). Rejects a step that is
    /// not finite and positive.
    pub fn set_dt(&mut self, dt: f32) -> Result<(), FireError> {
        check_dt(dt)?;
        self.dt = dt;
        self.settings.dt = Some(dt);
        Ok(())
    }

    /// Changes how fast fronts spread from the next step on: base `speed` (> 0), `k_wind` and
    /// `k_slope` (paper eq. 4). Rejects non-finite values and leaves the old ones.
    pub fn set_spread(&mut self, speed: f32, k_wind: f32, k_slope: f32) -> Result<(), FireError> {
        SpeedLaw {
            speed,
            k_wind,
            k_slope,
            gravity: self.settings.gravity,
        }
        .validate()?;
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
        // The relaxation's estimates and offer times depend on the fuel: recompute them from
        // the burn state, as a restore does, so that a saved game continues bit-identically.
        let mut relax = std::mem::take(&mut self.relax);
        relax.rebuild(&self.relax_context(), relax.until);
        self.relax = relax;
        Ok(())
    }

    /// Sets the fuel of every vertex within `radius` of `center` (surface-local) to `fuel`
    /// (a brush: 0 makes ground that does not burn, 1 is the default, more burns longer),
    /// and returns how many vertices it painted. Ground already burning keeps the burn-out
    /// time it caught fire with; fronts read the new fuel from their next step.
    ///
    /// ```
    /// use std::sync::Arc;
    /// use glam::Vec3;
    /// use mesh_fire::{shapes, FireSim, FireSimSettings, Surface};
    ///
    /// let plane = Arc::new(Surface::from_mesh(&shapes::grid(10, 10, 1.0))?);
    /// let mut fire = FireSim::new(plane, FireSimSettings::default())?;
    /// let painted = fire.paint_fuel(Vec3::ZERO, 0.2, 0.0)?;
    /// assert!(painted > 0);
    /// assert_eq!(fire.burn().fuel[0], 1.0); // a corner, out of reach
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn paint_fuel(&mut self, center: Vec3, radius: f32, fuel: f32) -> Result<usize, FireError> {
        Self::check_fuel_brush(center, radius, fuel)?;
        let r2 = radius * radius;
        let mut values = self.burn.fuel.clone();
        let mut painted = 0;
        for (value, p) in values.iter_mut().zip(&self.vertex_pos) {
            if p.distance_squared(center) <= r2 {
                *value = fuel;
                painted += 1;
            }
        }
        if painted > 0 {
            self.set_fuel(&values)?;
        }
        Ok(painted)
    }

    /// Whether [`FireSim::paint_fuel`] takes this brush: finite values, radius and fuel at
    /// least 0 (for callers that queue a brush to paint later).
    pub fn check_fuel_brush(center: Vec3, radius: f32, fuel: f32) -> Result<(), FireError> {
        let valid = center.is_finite()
            && radius.is_finite()
            && radius >= 0.0
            && fuel.is_finite()
            && fuel >= 0.0;
        if valid {
            Ok(())
        } else {
            Err(FireError::InvalidFuelBrush {
                center,
                radius,
                fuel,
            })
        }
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

    /// Moves the clock of a fire with nothing in flight ([`FireSim::is_finished`]) on by
    /// `seconds` without stepping it: what stepping would do there, for the cost of an add.
    /// A host that leaves idle simulations alone (props that are not burning) keeps their
    /// clocks with this when it wakes them, so that wet ground dries and burnt ground burns
    /// out on time. Returns whether the clock moved (not while something is in flight, nor
    /// for a negative or non-finite `seconds`).
    ///
    /// ```
    /// # use std::sync::Arc;
    /// # use mesh_fire::{shapes, FireSim, FireSimSettings, Surface};
    /// let surface = Arc::new(Surface::from_mesh(&shapes::icosphere(2)).unwrap());
    /// let mut fire = FireSim::new(surface, FireSimSettings::default()).unwrap();
    /// assert!(fire.fast_forward(2.5));
    /// assert_eq!(fire.time(), 2.5);
    /// ```
    pub fn fast_forward(&mut self, seconds: f64) -> bool {
        let idle = self.is_finished() && self.death_seeds.is_empty();
        let ok = idle && seconds.is_finite() && seconds >= 0.0;
        if ok {
            self.time += seconds;
        }
        ok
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

    pub(crate) fn corner_weight(&self, p: SurfacePoint, pred: impl Fn(u32) -> bool) -> f32 {
        corner_weight(&self.surface, p, pred)
    }

    pub(crate) fn interpolate(&self, face: u32, bary: [f32; 3], values: &[f32]) -> f32 {
        interpolate(&self.surface, face, bary, values)
    }

    #[inline]
    pub(crate) fn point_position(&self, p: SurfacePoint) -> Vec3 {
        point_position(&self.surface, &self.vertex_pos, p)
    }

    /// The speed law in force (from the settings and [`FireSim::set_spread`]).
    pub fn speed_law(&self) -> SpeedLaw {
        self.settings.speed_law()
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
}

/// The weight (sum of barycentrics) of `p`'s corners for which `pred` holds.
pub(crate) fn corner_weight(surface: &Surface, p: SurfacePoint, pred: impl Fn(u32) -> bool) -> f32 {
    let verts = surface.face_verts(p.face);
    (0..3).filter(|&c| pred(verts[c])).map(|c| p.bary[c]).sum()
}

/// A per-vertex value interpolated at `bary` in `face`.
pub(crate) fn interpolate(surface: &Surface, face: u32, bary: [f32; 3], values: &[f32]) -> f32 {
    let v = surface.face_verts(face);
    bary[0] * values[v[0] as usize]
        + bary[1] * values[v[1] as usize]
        + bary[2] * values[v[2] as usize]
}

/// The 3-D position of `p` from the welded vertex positions.
#[inline]
pub(crate) fn point_position(surface: &Surface, vertex_pos: &[Vec3], p: SurfacePoint) -> Vec3 {
    let v = surface.face_verts(p.face);
    vertex_pos[v[0] as usize] * p.bary[0]
        + vertex_pos[v[1] as usize] * p.bary[1]
        + vertex_pos[v[2] as usize] * p.bary[2]
}

// A simulation moves between threads (Bevy's task pools) and is shared read-only.
const _: () = {
    const fn send_sync<T: Send + Sync>() {}
    send_sync::<FireSim>();
};
