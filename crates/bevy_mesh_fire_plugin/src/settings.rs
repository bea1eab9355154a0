//! [`FireSettings`]: the plugin-wide knobs, changeable at run time.

use std::time::Duration;

use bevy::prelude::*;

/// Plugin-wide fire settings (a resource). Lengths are in world units, times in seconds.
///
/// Fields marked *live* take effect on the next run of the fire schedule; the others apply when a
/// flammable surface is (re)built (spawn, mesh change).
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::FireSettings;
///
/// let mut app = App::new();
/// app.insert_resource(FireSettings { speed: 0.5, ..default() });
/// assert_eq!(app.world().resource::<FireSettings>().speed, 0.5);
/// ```
#[derive(Resource, Reflect, Clone, Debug, PartialEq)]
#[reflect(Resource, Default, Clone, Debug)]
pub struct FireSettings {
    /// *Live.* Longest front step. Each entity's fronts advance once every few runs of the
    /// fire schedule, by exactly the fire time those runs gathered, as many runs as keep a
    /// step within both this and the sample spacing (a sample at base speed moves at most
    /// half a spacing per step, the core's accuracy rule: see
    /// `mesh_fire::FireSim::spacing_dt`). A slow fire on a fine mesh then costs a fraction
    /// of a front step per run instead of a whole one; burn colours change once per step.
    /// [`Duration::ZERO`] steps fronts every run. Flames move every run.
    pub max_front_step: Duration,
    /// *Live.* Fires of at least this many live front samples step their fronts on Bevy's
    /// async compute pool, spread over the runs between two steps, instead of inside the
    /// one run they are due in (see the `background` module docs in the README's *Schedule
    /// and clock*): no run pays for a large fire's whole step, and such a fire shows each
    /// step one front step later. `None`: every fire steps inside the fire schedule. The
    /// result never depends on when the background thread finishes.
    pub background_step_samples: Option<u32>,
    /// *Live.* Default base front speed (world units per second) for [`crate::Flammable`]s
    /// that do not set their own.
    pub speed: f32,
    /// *Live.* Default wind coupling `k_wind` (paper eq. 4).
    pub k_wind: f32,
    /// *Live.* Default slope coupling `k_slope` (paper eq. 4).
    pub k_slope: f32,
    /// *Live.* Gravity, world frame (its direction gives "uphill" and the flames' "up").
    pub gravity: Vec3,
    /// Largest sample spacing, as a fraction of the mesh's mean edge length.
    pub spacing: f32,
    /// Smallest sample spacing, as a fraction of the largest (below one half).
    pub min_spacing_fraction: f32,
    /// Samples of a new front.
    pub initial_samples: u32,
    /// Swallow-tail threshold angle (radians).
    pub swallow_tail_angle: f32,
    /// *Live.* Flame particles emitted per burning vertex per second (0 disables flames).
    pub flame_density: f32,
    /// Most flame particles alive at once, over all entities (the pool is world-wide).
    pub particle_capacity: usize,
    /// *Live.* Size of a new flame particle (world units).
    pub flame_size: f32,
    /// *Live.* Upward acceleration of the hottest particles.
    pub flame_buoyancy: f32,
    /// *Live.* Exponential cooling rate of particles (per second).
    pub flame_cooling: f32,
    /// *Live.* Whether hot particles touching unburnt ground light new fronts there
    /// (remote ignition, also from one entity to another).
    pub remote_ignition: bool,
    /// *Live.* Seconds extinguished ground stays wet (cannot burn).
    pub wet_time: f32,
    /// Most cells of the closest-point grid along the longest side of a mesh's bounding box;
    /// a coarse mesh gets fewer (8 along its mean edge: a 432-triangle crate 48, not 64), so
    /// a prop's grid is small. One grid serves every entity on the same mesh.
    pub grid_resolution: u32,
    /// Meshes with more triangles than this are built on the async compute pool (off the
    /// main thread); smaller ones at once.
    pub async_build_triangles: usize,
    /// Threads the flame particles move on, in
    /// [`FireStepSystems::MoveFlames`](crate::FireStepSystems::MoveFlames) (beside the fronts) and
    /// [`FireStepSystems::SimulateFlames`](crate::FireStepSystems::SimulateFlames) (the result does
    /// not depend on it). While `MoveFlames` runs beside the fronts (a compute pool of two
    /// threads or more), it takes at most half the pool's threads.
    pub flame_threads: usize,
    /// *Live.* Threads a large fire's samples move on in
    /// [`FireStepSystems::AdvanceFronts`](crate::FireStepSystems::AdvanceFronts), on top of the
    /// entities moving in parallel (only fires of thousands of samples use more than one;
    /// the result does not depend on it). See `mesh_fire::FireSim::set_threads`. With a
    /// compute pool of two threads or more, at most what the pool has left beside
    /// `MoveFlames`.
    pub front_threads: usize,
    /// Seed of the flames' random draws (emission, random walk).
    pub seed: u64,
}

impl Default for FireSettings {
    fn default() -> Self {
        Self {
            max_front_step: Duration::from_secs_f64(1.0 / 8.0),
            background_step_samples: Some(2_000),
            speed: 0.5,
            k_wind: 0.5,
            k_slope: 0.0,
            gravity: Vec3::new(0.0, -9.81, 0.0) / 9.81,
            spacing: 0.75,
            min_spacing_fraction: 0.4,
            initial_samples: 8,
            swallow_tail_angle: std::f32::consts::FRAC_PI_2,
            flame_density: 4.0,
            particle_capacity: 100_000,
            flame_size: 0.05,
            flame_buoyancy: 2.0,
            flame_cooling: 1.2,
            remote_ignition: true,
            wet_time: 10.0,
            grid_resolution: 64,
            async_build_triangles: 20_000,
            flame_threads: default_threads(),
            front_threads: default_threads(),
            seed: 0,
        }
    }
}

impl FireSettings {
    /// Threads `(fronts, flames)` while the front stages and
    /// [`FireStepSystems::MoveFlames`](crate::FireStepSystems::MoveFlames) run side by side on a
    /// compute pool of `compute_threads` (Bevy's systems run on that pool): the flames take at
    /// most half of it, the fronts at most the rest, each at least one, so neither
    /// oversubscribes the cores the other is using. `None` for a pool of one thread: there
    /// systems run one at a time, and each uses the threads set here.
    ///
    /// ```
    /// use bevy_mesh_fire_plugin::FireSettings;
    /// let settings = FireSettings { front_threads: 4, flame_threads: 4, ..Default::default() };
    /// assert_eq!(settings.threads_side_by_side(1), None);
    /// assert_eq!(settings.threads_side_by_side(2), Some((1, 1)));
    /// assert_eq!(settings.threads_side_by_side(6), Some((3, 3)));
    /// assert_eq!(settings.threads_side_by_side(16), Some((4, 4)));
    /// ```
    pub fn threads_side_by_side(&self, compute_threads: usize) -> Option<(usize, usize)> {
        if compute_threads < 2 {
            return None;
        }
        let flames = self.flame_threads.clamp(1, compute_threads / 2);
        let fronts = self.front_threads.clamp(1, compute_threads - flames);
        Some((fronts, flames))
    }

    /// Whether a fire whose fronts have gathered `gathered` seconds of fire time since they
    /// last stepped steps now, after a run of `tick` seconds (included in `gathered`), and
    /// in how many equal substeps: `None` while one more run like this one still fits in a
    /// step of at most [`max_front_step`](Self::max_front_step) and `spacing_dt`
    /// (`mesh_fire::FireSim::spacing_dt`); otherwise the fewest substeps of at most
    /// `spacing_dt` each (one, unless a single run was longer than that).
    ///
    /// ```
    /// use std::time::Duration;
    /// use bevy_mesh_fire_plugin::FireSettings;
    /// let settings = FireSettings {
    ///     max_front_step: Duration::from_secs_f64(1.0 / 8.0),
    ///     ..Default::default()
    /// };
    /// let tick = 1.0 / 64.0;
    /// // Slow fire: steps after 8 runs of 1/64 s (capped at 1/8 s).
    /// assert_eq!(settings.front_substeps(7.0 * tick, tick, 0.7), None);
    /// assert_eq!(settings.front_substeps(8.0 * tick, tick, 0.7), Some(1));
    /// // Faster: 3/64 s ≤ 0.05 s.
    /// assert_eq!(settings.front_substeps(3.0 * tick, tick, 0.05), Some(1));
    /// // One run of 0.1 s on a fire whose spacing allows 0.03 s: four substeps.
    /// assert_eq!(settings.front_substeps(0.1, 0.1, 0.03), Some(4));
    /// let every_run = FireSettings { max_front_step: Duration::ZERO, ..settings };
    /// assert_eq!(every_run.front_substeps(tick, tick, 0.7), Some(1));
    /// ```
    pub fn front_substeps(&self, gathered: f64, tick: f64, spacing_dt: f32) -> Option<u32> {
        let spacing = f64::from(spacing_dt);
        let longest = self.max_front_step.as_secs_f64().min(spacing);
        // (A hair of slack: 1/8 s is exactly 8 runs of 1/64 s, whatever the rounding.)
        let slack = 1.0 + 1e-9;
        if longest.is_finite() && tick > 0.0 && gathered + tick <= longest * slack {
            return None;
        }
        if !(spacing.is_finite() && spacing > 0.0 && gathered.is_finite()) {
            return Some(1);
        }
        Some(((gathered / (spacing * slack)).ceil() as u32).clamp(1, MAX_SUBSTEPS))
    }
}

/// At most this many front substeps in one run (a run seconds long on a fast fire is
/// under-resolved rather than frozen for seconds).
const MAX_SUBSTEPS: u32 = 64;

/// The machine's cores, at most 8: the default for the flame and front thread counts.
fn default_threads() -> usize {
    std::thread::available_parallelism()
        .map_or(1, usize::from)
        .min(8)
}
