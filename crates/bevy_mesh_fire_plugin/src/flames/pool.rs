//! The world-wide flame particle pool, [`FireFlames`]: one structure of arrays for every
//! entity's flames (not an entity per particle: a fire has tens of thousands, moved each
//! tick by the core in place), each particle carrying its emitter's id and style.

use bevy::prelude::*;
use mesh_fire::{FlameSettings, Flames, NO_ORIGIN};

use crate::pools::ComputePoolJobs;
use crate::settings::FireSettings;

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
    pub(crate) styles: crate::flames::StyleTable,
}

/// Splits each tick's particle motion between `MoveFlames`, beside the front stages, and
/// `SimulateFlames` after them, so that `MoveFlames` takes about as long as the fronts
/// (what it does not move, `SimulateFlames` moves on every flame thread once the fronts are
/// done). Measured, smoothed timings; the split never changes a result.
#[derive(Clone, Debug, Default)]
pub(crate) struct MotionBalance {
    /// Seconds the front stages took (smoothed).
    pub(crate) fronts_secs: f64,
    /// Seconds per particle `MoveFlames` took (smoothed).
    pub(crate) secs_per_particle: f64,
    /// Particles `MoveFlames` moves next tick (`None`: all, until measured).
    pub(crate) next: Option<usize>,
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
    pub(crate) fn moved(&mut self, moved: usize, secs: f64) {
        if moved >= 1000 && secs > 0.0 {
            self.secs_per_particle = Self::smooth(self.secs_per_particle, secs / moved as f64);
        }
    }

    /// The front stages took `secs`; sets the next tick's share.
    pub(crate) fn fronts_took(&mut self, secs: f64) {
        if secs > 0.0 {
            self.fronts_secs = Self::smooth(self.fronts_secs, secs);
        }
        if self.secs_per_particle > 0.0 && self.fronts_secs > 0.0 {
            self.next = Some((self.fronts_secs / self.secs_per_particle) as usize);
        }
    }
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
        emission_rate: s.flames.emission_rate.max(0.0),
        up: (-s.gravity).normalize_or(Vec3::Y),
        threads: s.flames.threads.max(1),
        ..s.flames
    }
}
