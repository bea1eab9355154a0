//! Front steps off the fire schedule: a large fire's front step runs as a task on Bevy's
//! async compute pool, so that the one run in eight whose fronts step costs no more than
//! the others.
//!
//! A fire of at least [`FireSettings::background_step_samples`] live samples, due to step
//! in a run of the fire schedule (one substep), is **launched** at the end of that run:
//! its wind is sampled, its simulation moves into the task, and the task advances, burns,
//! prunes and resamples it, then paints its burn colours. The step **lands** in the next
//! run in which its fronts are due again (or earlier, when the fire is saved or restored),
//! waiting for the task only if it is not done by then. So a large fire shows each step
//! one front step later than a small one does, and the work of a step is spread over the
//! runs between two steps, on a thread of its own.
//!
//! The task **paces** itself ([`PacedJobs`]): its units of work (the advance in chunks of
//! about a thousand samples, then each later stage) wait for their share of the runs until
//! the step lands, so that each run carries about the same part of it instead of the first
//! few runs carrying all of it while the step's thread competes with the flames' for the
//! cores. Whoever waits for the step hurries it; a unit never waits longer than 50 ms (the
//! schedule may stop running).
//!
//! While a step is out, the rest of the plugin keeps using the state it left from: flames
//! rise from the vertices that were burning when it left ([`mesh_fire::EmberSites`]), the
//! entity counts as [`crate::Burning`], its [`crate::FireState`] and front entities stay as
//! they were, and what touches it waits for the landing, in order: hot particles,
//! [`crate::Ignite`], [`crate::Extinguish`] and [`crate::Igniter`]s (their
//! [`crate::FireStarted`] comes then, at most a front step later). So gameplay never waits
//! for a step either. Saving lands the step first (waiting for it); reading the simulation
//! (`FireSimulations`, the debug view) waits for the task without landing the step, so
//! what a game reads never changes what the fire does.
//!
//! **Determinism:** a step lands at a run fixed by the fire's own cadence (or by a save),
//! never by when its thread finishes, and the task computes exactly what the front stages
//! would; what waited for it is applied in the order it came. Results depend on neither the thread count nor the machine's speed.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use bevy::prelude::*;
use bevy::tasks::{AsyncComputeTaskPool, Task, block_on};
use mesh_fire::{EmberSites, FireSim, FrontId, Ignition, IgnitionSite, SurfacePoint};

use crate::settings::FireSettings;
use crate::visuals::{BurnPalette, paint_burn};

/// A fire's simulation: here, or away on a background step.
pub(crate) struct SimSlot {
    here: Option<FireSim>,
    away: Option<Task<Landed>>,
    /// The pacing of the step away (to hurry it when waited for).
    pacing: Option<Arc<PacedJobs>>,
    /// The state here came back from a step that has not landed yet (a reader waited for
    /// it): the plugin goes on as if it were still away.
    unpublished: bool,
    /// The fire's `spacing_dt` when it left (the cadence while it is away).
    spacing_dt: f32,
    /// Burn colours the step away (or back, unpublished) painted, with its step count.
    arriving_colors: Option<(u64, Vec<[f32; 4]>)>,
    /// Sites of the state the step away (or back, unpublished) computed.
    arriving_sites: EmberSites,
    /// Burn colours of the landed step, for the entity's mesh (`SyncVisuals`).
    pub landed_colors: Option<(u64, Vec<[f32; 4]>)>,
    /// The mesh's previous colour buffer, for the next step to paint into.
    pub spare_colors: Vec<[f32; 4]>,
    /// What happened to this fire while a step was out, in order: applied when it lands.
    deferred: Vec<Deferred>,
    /// Fronts those started, for `RemoteIgnition` to announce.
    pub lit: Vec<LitLater>,
    /// Where flames leave the surface while the state is away (captured when it left), or
    /// now (captured every run otherwise).
    pub sites: EmberSites,
}

/// A change to a fire that waits for its step to land.
enum Deferred {
    /// A flame particle from body `origin` touched the surface at `point`.
    Contact { origin: u32, point: SurfacePoint },
    /// Gameplay lit the surface at `site` ([`crate::Ignite`], or the [`crate::Igniter`]
    /// named).
    Ignite {
        site: IgnitionSite,
        igniter: Option<Entity>,
    },
    /// [`crate::Extinguish`] reached the surface (its frame).
    Extinguish {
        center: Vec3,
        radius: f32,
        wet_time: f32,
    },
    /// [`crate::PaintFuel`] reached the surface (its frame).
    PaintFuel {
        center: Vec3,
        radius: f32,
        fuel: f32,
    },
}

/// A front started when a step landed, to announce.
pub(crate) struct LitLater {
    pub front: FrontId,
    /// The fire time it started at.
    pub at: f32,
    /// What lit it.
    pub by: LitBy,
}

/// What lit a front that started when a step landed.
pub(crate) enum LitBy {
    /// A flame from body `.0`.
    Flame(u32),
    /// Gameplay: an [`crate::Ignite`], or the [`crate::Igniter`] named.
    Gameplay(Option<Entity>),
}

/// What a background step hands back.
struct Landed {
    sim: FireSim,
    colors: Option<(u64, Vec<[f32; 4]>)>,
    /// Where flames leave the stepped state.
    sites: EmberSites,
}

impl SimSlot {
    pub(crate) fn new(sim: FireSim) -> Self {
        Self {
            spacing_dt: sim.spacing_dt(),
            here: Some(sim),
            away: None,
            pacing: None,
            unpublished: false,
            arriving_colors: None,
            arriving_sites: EmberSites::default(),
            landed_colors: None,
            spare_colors: Vec::new(),
            deferred: Vec::new(),
            lit: Vec::new(),
            sites: EmberSites::default(),
        }
    }

    /// The simulation, waiting for a step that is away (without landing it).
    pub(crate) fn get(&mut self) -> &mut FireSim {
        if let Some(task) = self.away.take() {
            if let Some(pacing) = self.pacing.take() {
                pacing.hurry();
            }
            let landed = block_on(task);
            self.here = Some(landed.sim);
            self.arriving_colors = landed.colors;
            self.arriving_sites = landed.sites;
            self.unpublished = true;
        }
        // Here or away, never neither: `launch` moves it only into a task, and the task
        // always hands it back (a panic in the core's step would have surfaced above).
        #[allow(clippy::expect_used)]
        self.here
            .as_mut()
            .expect("a fire's simulation is here or in its step task")
    }

    /// The simulation if it is here (it may be unpublished: see [`SimSlot::landing`]).
    pub(crate) fn here(&self) -> Option<&FireSim> {
        self.here.as_ref()
    }

    /// Whether a step is out (or back but not landed): the plugin uses the state it left
    /// from.
    pub(crate) fn landing(&self) -> bool {
        self.away.is_some() || self.unpublished
    }

    /// Lands the step that is out, if one is: waits for it, lights the contacts deferred
    /// meanwhile and hands over its colours. Returns the simulation and whether a step
    /// landed.
    pub(crate) fn land(&mut self) -> (&mut FireSim, bool) {
        let landing = self.landing();
        self.get();
        let Self {
            here: Some(sim),
            unpublished,
            deferred,
            lit,
            arriving_colors,
            arriving_sites,
            landed_colors,
            sites,
            ..
        } = self
        else {
            unreachable!("`get` brought the simulation here");
        };
        if landing {
            *unpublished = false;
            if let Some(colors) = arriving_colors.take() {
                *landed_colors = Some(colors);
            }
            // (The old sites' buffers go back with the next step.)
            std::mem::swap(sites, arriving_sites);
            for change in deferred.drain(..) {
                let (site, by) = match change {
                    Deferred::Contact { origin, point } => {
                        (IgnitionSite::Surface(point), LitBy::Flame(origin))
                    }
                    Deferred::Ignite { site, igniter } => (site, LitBy::Gameplay(igniter)),
                    Deferred::Extinguish {
                        center,
                        radius,
                        wet_time,
                    } => {
                        sim.extinguish(center, radius, wet_time);
                        continue;
                    }
                    Deferred::PaintFuel {
                        center,
                        radius,
                        fuel,
                    } => {
                        // (Checked when the event came: the brush is valid.)
                        let _ = sim.paint_fuel(center, radius, fuel);
                        continue;
                    }
                };
                if let Ok(Ignition::Started(front)) = sim.ignite(site) {
                    lit.push(LitLater {
                        front,
                        at: sim.time(),
                        by,
                    });
                }
            }
        }
        (sim, landing)
    }

    /// Captures where flames leave the surface now, unless a step is away (its sites are
    /// the state it left from) or the state is the one a step just landed (the task
    /// captured its sites).
    pub(crate) fn capture_sites(&mut self, landed_now: bool) {
        if let (Some(sim), false) = (&self.here, self.landing() || landed_now) {
            self.sites.capture(sim);
        }
    }

    /// Lights `point` (a flame from body `origin` touched it) when the step that is out
    /// lands.
    pub(crate) fn defer_contact(&mut self, origin: u32, point: SurfacePoint) {
        self.deferred.push(Deferred::Contact { origin, point });
    }

    /// Lights `site` (gameplay) when the step that is out lands.
    pub(crate) fn defer_ignite(&mut self, site: IgnitionSite, igniter: Option<Entity>) {
        self.deferred.push(Deferred::Ignite { site, igniter });
    }

    /// Extinguishes (the surface's frame) when the step that is out lands.
    pub(crate) fn defer_extinguish(&mut self, center: Vec3, radius: f32, wet_time: f32) {
        self.deferred.push(Deferred::Extinguish {
            center,
            radius,
            wet_time,
        });
    }

    /// Paints fuel (the surface's frame) when the step that is out lands.
    pub(crate) fn defer_paint_fuel(&mut self, center: Vec3, radius: f32, fuel: f32) {
        self.deferred.push(Deferred::PaintFuel {
            center,
            radius,
            fuel,
        });
    }

    /// `spacing_dt` of the fire (as it left, while away).
    pub(crate) fn spacing_dt(&self) -> f32 {
        match &self.here {
            Some(sim) if !self.unpublished => sim.spacing_dt(),
            _ => self.spacing_dt,
        }
    }

    /// Sends the fire's next front step (its `dt` and wind set) to the async compute pool,
    /// painting `palette`'s colours when it is done, its work paced over `runs` runs of the
    /// fire schedule.
    pub(crate) fn launch(&mut self, palette: BurnPalette, pace: &Arc<RunPace>, runs: u32) {
        let Some(mut sim) = self.here.take() else {
            return;
        };
        self.spacing_dt = sim.spacing_dt();
        // The advance in chunks (one thread: they run one by one, paced), then the other
        // stages: a unit each.
        let chunks = (sim.live_samples() / PACED_CHUNK_SAMPLES).clamp(1, PACED_CHUNKS);
        sim.set_threads(chunks);
        let pacing = Arc::new(PacedJobs::new(pace, runs, chunks + 3));
        sim.set_job_pool(Some(Arc::clone(&pacing) as Arc<dyn mesh_fire::JobPool>));
        self.pacing = Some(Arc::clone(&pacing));
        let mut out = std::mem::take(&mut self.spare_colors);
        let mut sites = std::mem::take(&mut self.arriving_sites);
        self.away = Some(AsyncComputeTaskPool::get().spawn(async move {
            sim.advance_fronts();
            pacing.wait_turn();
            sim.mark_burnt();
            pacing.wait_turn();
            sim.prune_swallow_tails();
            pacing.wait_turn();
            sim.resample();
            sim.set_job_pool(Some(Arc::new(crate::pools::ComputePoolJobs)));
            paint_burn(&sim, &palette, &mut out);
            let colors = Some((sim.steps(), out));
            sites.capture(&sim);
            Landed { sim, colors, sites }
        }));
    }
}

impl Drop for SimSlot {
    fn drop(&mut self) {
        // (A step away must not wait for runs that will never come.)
        if let Some(pacing) = &self.pacing {
            pacing.hurry();
        }
    }
}

/// Samples per paced chunk of a background advance (about a millisecond of work).
const PACED_CHUNK_SAMPLES: usize = 1024;
/// Most paced chunks of one advance.
const PACED_CHUNKS: usize = 16;
/// Longest a background step waits for its turn before going on unpaced (the fire schedule
/// may stop running: a paused clock, an app closing).
const LONGEST_WAIT: Duration = Duration::from_millis(50);

/// Runs of the fire schedule so far, for background steps to pace their work by.
#[derive(Default)]
pub(crate) struct RunPace {
    runs: Mutex<u64>,
    next_run: Condvar,
}

impl RunPace {
    fn now(&self) -> u64 {
        *self.runs.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// One more run.
    fn tick(&self) {
        *self.runs.lock().unwrap_or_else(|e| e.into_inner()) += 1;
        self.next_run.notify_all();
    }
}

/// The pace of background steps ([`RunPace`]), a resource.
#[derive(Resource, Default)]
pub(crate) struct StepPace(pub Arc<RunPace>);

/// `SampleWind` (first): one more run for the background steps' pacing.
pub(crate) fn count_run(pace: Res<StepPace>) {
    pace.0.tick();
}

/// A background step's job pool: its units of work (the advance's chunks, one by one, and
/// the later stages) spread evenly over the runs until it lands, so that each run's share
/// of the step is about the same. Chunks never change a result (the core's guarantee for
/// any thread count), so neither does the pacing.
pub(crate) struct PacedJobs {
    pace: Arc<RunPace>,
    /// The run it left in, and the runs it may spread over.
    start: u64,
    span: u64,
    units: usize,
    next: AtomicUsize,
    hurry: AtomicBool,
}

impl PacedJobs {
    fn new(pace: &Arc<RunPace>, runs: u32, units: usize) -> Self {
        Self {
            pace: Arc::clone(pace),
            start: pace.now(),
            // (It lands at the start of run `start + runs`: done one run before.)
            span: u64::from(runs.saturating_sub(1)),
            units: units.max(1),
            next: AtomicUsize::new(0),
            hurry: AtomicBool::new(false),
        }
    }

    /// Waits until the next unit's run has come (or it is hurried).
    fn wait_turn(&self) {
        let unit = self.next.fetch_add(1, Ordering::Relaxed) as u64;
        let due = self.start + unit * self.span / self.units as u64;
        let deadline = Instant::now() + LONGEST_WAIT;
        let mut runs = self.pace.runs.lock().unwrap_or_else(|e| e.into_inner());
        while *runs < due && !self.hurry.load(Ordering::Acquire) {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                break;
            }
            runs = match self.pace.next_run.wait_timeout(runs, left) {
                Ok((runs, _)) => runs,
                Err(e) => e.into_inner().0,
            };
        }
    }

    /// Stops waiting: someone waits for the step.
    fn hurry(&self) {
        self.hurry.store(true, Ordering::Release);
        // (Under the lock, so a waiter between its check and its wait hears it.)
        let _runs = self.pace.runs.lock().unwrap_or_else(|e| e.into_inner());
        self.pace.next_run.notify_all();
    }
}

impl mesh_fire::JobPool for PacedJobs {
    fn run(&self, count: usize, job: &(dyn Fn(usize) + Sync)) {
        for c in 0..count {
            self.wait_turn();
            job(c);
        }
    }
}

/// Whether a fire due to step now (in one substep) steps in the background.
pub(crate) fn steps_in_background(settings: &FireSettings, sim: &FireSim, substeps: u32) -> bool {
    substeps == 1
        && settings
            .background_step_samples
            .is_some_and(|least| sim.live_samples() >= least as usize)
        && AsyncComputeTaskPool::try_get().is_some()
}
