//! Front steps spread over runs: a large fire's front step is cut into units of work that
//! the runs of the fire schedule between two steps carry in equal shares of its time, so
//! that the one run in eight whose fronts step costs no more than the others.
//!
//! A fire of at least [`FireSettings::background_step_samples`] live samples, due to step
//! in a run of the fire schedule (one substep), is **launched** at the end of that run:
//! its wind is sampled and its simulation moves into a [`StepAway`]. Its units are the
//! advance in chunks of about a thousand samples ([`mesh_fire::AdvanceInChunks`]), then the
//! burn, the swallow tails, the resampling, the burn colours and the flames' sites, one
//! each. Each later run lends it a turn in `SimulateFlames` ([`lend_turns`], beside the
//! flames' own system), and runs the units that bring it to that run's share of the step's
//! time, by what each kind of unit cost before ([`UnitCosts`]). They run there, on that
//! system's compute thread, while the flames' chunks go to the other threads, and once
//! they are done that thread takes flame chunks too. So the step never competes with the
//! flames for the cores on a thread of its own (which left a core idle while the step's
//! thread and a flame thread shared the other), and each run carries about the same part
//! of it.
//!
//! The step **lands** in the next run in which its fronts are due again (or earlier, when
//! the fire is saved or restored, or read), running what is left of it then. So a large
//! fire shows each step one front step later than a small one does.
//!
//! While a step is out, the rest of the plugin keeps using the state it left from: flames
//! rise from the vertices that were burning when it left ([`mesh_fire::EmberSites`]), the
//! entity counts as [`crate::Burning`], its [`crate::FireState`] and front entities stay as
//! they were, and what touches it waits for the landing, in order: hot particles,
//! [`crate::Ignite`], [`crate::Extinguish`] and [`crate::Igniter`]s (their
//! [`crate::FireStarted`] comes then, at most a front step later). So gameplay never waits
//! for a step either. Saving lands the step first (finishing it); reading the simulation
//! (`FireSimulations`, the debug view) runs what is left of the step in place without
//! landing it, so what a game reads never changes what the fire does.
//!
//! **Determinism:** a step lands at a run fixed by the fire's own cadence (or by a save),
//! and its units compute exactly what the front stages would (the advance's chunks never
//! change a result); what waited for it is applied in the order it came. Which run carries
//! which unit follows measured times and changes nothing: no one reads the state until the
//! step lands or a reader finishes it. Results depend on neither the thread count nor the
//! machine's speed.

use bevy::platform::time::Instant;
use bevy::prelude::*;
use mesh_fire::{
    AdvanceInChunks, EmberSites, FireSim, FrontId, Ignition, IgnitionSite, SurfacePoint,
};

use crate::components::Burning;
use crate::settings::FireSettings;
use crate::surfaces::FireBody;
use crate::visuals::BurnPaint;
#[cfg(test)]
use crate::visuals::BurnPalette;

/// A fire's simulation: here, or away on a background step.
pub(crate) struct SimSlot {
    here: Option<FireSim>,
    away: Option<Box<StepAway>>,
    /// The state here came back from a step that has not landed yet (a reader finished
    /// it): the plugin goes on as if it were still away.
    unpublished: bool,
    /// The fire's `spacing_dt` when it left (the cadence while it is away).
    spacing_dt: f32,
    /// Burn colours the step away (or back, unpublished) painted, with its step count.
    arriving_colors: Option<(u64, Vec<[f32; 4]>)>,
    /// Sites of the state the step away (or back, unpublished) computed.
    arriving_sites: EmberSites,
    /// Burn colours of the landed step, for the entity's mesh (`SyncVisuals`), or the
    /// burn records for its burn material ([`BurnPaint`]), with its step count.
    pub landed_colors: Option<(u64, Vec<[f32; 4]>)>,
    /// The fire time of the state the latest step landed with.
    #[cfg_attr(not(feature = "render"), allow(dead_code))]
    pub landed_time: f32,
    /// The mesh's previous colour buffer, for the next step to paint into.
    pub spare_colors: Vec<[f32; 4]>,
    /// What happened to this fire while a step was out, in order: applied when it lands.
    deferred: Vec<Deferred>,
    /// Fronts those started, for `RemoteIgnition` to announce.
    pub lit: Vec<LitLater>,
    /// Where flames leave the surface while the state is away (captured when it left), or
    /// now (captured every run otherwise).
    pub sites: EmberSites,
    /// What this fire's units cost in the steps before, to share the next one out by.
    costs: UnitCosts,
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

impl SimSlot {
    pub(crate) fn new(sim: FireSim) -> Self {
        Self {
            spacing_dt: sim.spacing_dt(),
            here: Some(sim),
            away: None,
            unpublished: false,
            arriving_colors: None,
            arriving_sites: EmberSites::default(),
            landed_colors: None,
            landed_time: 0.0,
            spare_colors: Vec::new(),
            deferred: Vec::new(),
            lit: Vec::new(),
            sites: EmberSites::default(),
            costs: UnitCosts::default(),
        }
    }

    /// The simulation, finishing a step that is away (without landing it).
    pub(crate) fn get(&mut self) -> &mut FireSim {
        if let Some(mut step) = self.away.take() {
            while step.stage.kind().is_some() {
                step.run_unit();
            }
            let StepAway {
                sim,
                colors,
                sites,
                costs,
                ..
            } = *step;
            self.costs = costs;
            self.here = Some(sim);
            self.arriving_colors = Some((self.here.as_ref().map_or(0, FireSim::steps), colors));
            self.arriving_sites = sites;
            self.unpublished = true;
        }
        // Here or away, never neither: `launch` moves it only into a `StepAway`, which
        // hands it back above.
        #[allow(clippy::expect_used)]
        self.here
            .as_mut()
            .expect("a fire's simulation is here or in its step away")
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

    /// Lands the step that is out, if one is: finishes it, lights the contacts deferred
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
            landed_time,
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
                *landed_time = sim.time();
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
    /// the state it left from) or the state is the one a step just landed (the
    /// step captured its sites).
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

    /// Starts the fire's next front step (its `dt` and wind set) away from the front
    /// stages, painting `paint` (burn colours or records) when it is done, its units lent by
    /// the `runs` runs of the fire schedule until it lands ([`lend_turns`]).
    pub(crate) fn launch(&mut self, paint: BurnPaint, runs: u32) {
        let Some(mut sim) = self.here.take() else {
            return;
        };
        self.spacing_dt = sim.spacing_dt();
        let chunks = (sim.live_samples() / PACED_CHUNK_SAMPLES).clamp(1, PACED_CHUNKS);
        sim.set_threads(chunks);
        self.away = Some(Box::new(StepAway {
            sim,
            stage: Stage::Begin,
            total: self.costs.step(chunks),
            done: 0.0,
            plan: self.costs,
            costs: self.costs,
            lends: 0,
            // (Launched at the end of a run, it lands at the start of run `runs` after it:
            // the runs between carry its units.)
            span: runs.saturating_sub(1) as usize,
            paint,
            colors: std::mem::take(&mut self.spare_colors),
            sites: std::mem::take(&mut self.arriving_sites),
        }));
    }

    /// The step that is out, if one is.
    pub(crate) fn away(&mut self) -> Option<&mut StepAway> {
        self.away.as_deref_mut()
    }
}

/// Samples per chunk of an advance away (about half a millisecond of work).
const PACED_CHUNK_SAMPLES: usize = 1024;
/// Most chunks of one advance away.
const PACED_CHUNKS: usize = 16;

/// What each kind of unit ([`Stage`]) cost the last time it ran, in seconds (a moving
/// average): a run's share of a step is a share of the time the step should take, so a
/// costly unit (the resampling) is not paired with others in one run. Timing decides only
/// in which run a unit runs, never what it computes.
#[derive(Clone, Copy, Debug)]
struct UnitCosts([f32; 6]);

impl Default for UnitCosts {
    /// Costs measured on a 10,000-sample fire on a 327,680-triangle sphere (relative
    /// figures are what count), until this fire's own have been measured.
    fn default() -> Self {
        Self([0.5e-3, 1.4e-3, 1.0e-3, 2.6e-3, 1.0e-3, 0.85e-3])
    }
}

impl UnitCosts {
    /// The whole step with `chunks` chunks of advance.
    fn step(&self, chunks: usize) -> f32 {
        self.0[0] * chunks as f32 + self.0[1..].iter().sum::<f32>()
    }

    /// Folds in a unit that took `seconds`.
    fn measured(&mut self, kind: usize, seconds: f32) {
        self.0[kind] = 0.5 * (self.0[kind] + seconds);
    }
}

/// A fire's front step away from the front stages: its simulation in the middle of the
/// step, and the units left (module docs).
pub(crate) struct StepAway {
    sim: FireSim,
    stage: Stage,
    /// The step's estimated time, and that of the units done (seconds), by `plan`.
    total: f32,
    done: f32,
    /// The costs as it left (what shares it out), and as measured since.
    plan: UnitCosts,
    costs: UnitCosts,
    /// Runs that lent it units, and the runs its units spread over.
    lends: usize,
    span: usize,
    /// What it paints when it is done (burn colours, or the burn material's records).
    paint: BurnPaint,
    /// The burn colours (or records) it paints (the previous buffer, reused).
    colors: Vec<[f32; 4]>,
    /// Where flames leave the stepped state.
    sites: EmberSites,
}

/// The next unit of a [`StepAway`].
enum Stage {
    /// The advance's start and its first chunk.
    Begin,
    /// A chunk of the advance (the last also applies what the chunks found).
    Advance(AdvanceInChunks),
    MarkBurnt,
    PruneSwallowTails,
    Resample,
    Paint,
    Sites,
    Done,
}

impl StepAway {
    /// Runs the next unit, if any, timing it.
    fn run_unit(&mut self) {
        let Some(kind) = self.stage.kind() else {
            return;
        };
        let started = Instant::now();
        self.run_stage();
        self.costs.measured(kind, started.elapsed().as_secs_f32());
        self.done += self.plan.0[kind];
    }

    /// Runs the next unit's work.
    fn run_stage(&mut self) {
        let sim = &mut self.sim;
        let stage = match std::mem::replace(&mut self.stage, Stage::Done) {
            Stage::Begin => Stage::Advance(sim.begin_advance()),
            stage => stage,
        };
        self.stage = match stage {
            Stage::Advance(mut advance) => {
                sim.advance_chunks(&mut advance, 1);
                if advance.chunks_left() > 0 {
                    Stage::Advance(advance)
                } else {
                    sim.finish_advance(advance);
                    Stage::MarkBurnt
                }
            }
            Stage::MarkBurnt => {
                sim.mark_burnt();
                Stage::PruneSwallowTails
            }
            Stage::PruneSwallowTails => {
                sim.prune_swallow_tails();
                Stage::Resample
            }
            Stage::Resample => {
                sim.resample();
                Stage::Paint
            }
            Stage::Paint => {
                self.paint.paint(sim, &mut self.colors);
                Stage::Sites
            }
            Stage::Sites => {
                self.sites.capture(sim);
                Stage::Done
            }
            // (`Begin` became `Advance` above.)
            Stage::Begin | Stage::Done => Stage::Done,
        };
    }

    /// Runs the units due by this run: an equal share of the step's time for each run until
    /// it lands (a unit runs in the run whose share reaches its middle), all that are left
    /// in the last.
    pub(crate) fn lend(&mut self) {
        self.lends += 1;
        let due = if self.lends >= self.span {
            f32::INFINITY
        } else {
            self.total * self.lends as f32 / self.span as f32
        };
        while let Some(kind) = self.stage.kind() {
            if self.done + 0.5 * self.plan.0[kind] > due {
                break;
            }
            self.run_unit();
        }
    }
}

impl Stage {
    /// The kind of unit this stage runs next ([`UnitCosts`]), if any.
    fn kind(&self) -> Option<usize> {
        Some(match self {
            Stage::Begin | Stage::Advance(_) => 0,
            Stage::MarkBurnt => 1,
            Stage::PruneSwallowTails => 2,
            Stage::Resample => 3,
            Stage::Paint => 4,
            Stage::Sites => 5,
            Stage::Done => return None,
        })
    }
}

/// `SimulateFlames` (beside the flames' own system): each step that is out runs its units
/// for this run here, on this system's compute thread, while the flames' chunks go to the
/// others ([`StepAway`]).
pub(crate) fn lend_turns(mut bodies: Query<&mut FireBody, With<Burning>>) {
    for mut body in &mut bodies {
        if let Some(step) = body.sim.away() {
            step.lend();
        }
    }
}

/// Whether a fire due to step now (in one substep) steps in the background.
pub(crate) fn steps_in_background(settings: &FireSettings, sim: &FireSim, substeps: u32) -> bool {
    substeps == 1
        && settings
            .background_step_samples
            .is_some_and(|least| sim.live_samples() >= least as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_fire::{FireSimSettings, Surface, shapes};

    /// A sphere's fire of 40 fronts with at least two chunks' worth of live samples (it
    /// peaks at about 2,300).
    fn burning_sphere() -> FireSim {
        let surface = std::sync::Arc::new(Surface::from_mesh(&shapes::icosphere(5)).unwrap());
        let n = surface.vertex_count() as u32;
        let mut sim = FireSim::new(surface, FireSimSettings::default()).unwrap();
        for k in 0..40 {
            sim.ignite(IgnitionSite::Vertex(k * (n / 40))).unwrap();
        }
        for _ in 0..20 {
            if sim.live_samples() >= 2 * PACED_CHUNK_SAMPLES {
                return sim;
            }
            sim.step();
        }
        panic!("only {} live samples", sim.live_samples());
    }

    fn palette(sim: &FireSim) -> BurnPalette {
        let base = std::sync::Arc::new(vec![[1.0; 4]; sim.surface().vertex_count()]);
        BurnPalette::new(&crate::Flammable::default(), base)
    }

    #[test]
    fn each_run_carries_an_equal_share_of_a_step_and_the_last_run_the_rest() {
        // (Deterministic: the same fire twice.)
        let mut whole = burning_sphere();
        let mut slot = SimSlot::new(burning_sphere());
        whole.set_threads(2);
        slot.launch(BurnPaint::Colors(palette(&whole)), 8);
        let step = slot.away().unwrap();
        let (total, largest) = (step.total, step.plan.0.iter().copied().fold(0.0, f32::max));
        assert!(step.sim.threads() >= 2, "{} chunks", step.sim.threads());
        for run in 1..=7 {
            step.lend();
            let share = total * run as f32 / 7.0;
            // Within half the largest unit of an equal share of the time, by the plan.
            assert!(
                (step.done - share).abs() <= 0.5 * largest + 1e-6,
                "run {run}: {} of {share}",
                step.done
            );
        }
        assert!(step.stage.kind().is_none(), "the last run finishes it");
        // What the stages would have computed.
        whole.advance_fronts();
        whole.mark_burnt();
        whole.prune_swallow_tails();
        whole.resample();
        let (landed, _) = slot.land();
        assert_eq!(landed.samples().position, whole.samples().position);
        assert_eq!(landed.burn().arrival, whole.burn().arrival);
    }

    #[test]
    fn a_step_read_before_it_lands_is_finished_then() {
        let sim = burning_sphere();
        let steps = sim.steps();
        let palette = palette(&sim);
        let mut slot = SimSlot::new(sim);
        slot.launch(BurnPaint::Colors(palette), 8);
        slot.away().unwrap().lend();
        assert!(slot.landing());
        assert_eq!(slot.get().steps(), steps + 1);
        // Read, not landed: the plugin goes on as if it were away until it lands.
        assert!(slot.landing());
        assert!(slot.land().1);
        assert!(!slot.landing());
    }
}
