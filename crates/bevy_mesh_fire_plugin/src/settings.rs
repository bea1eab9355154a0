//! [`FireSettings`]: the plugin-wide knobs, changeable at run time.

use std::time::Duration;

use bevy::prelude::*;
use bevy::reflect::reflect_remote;
use mesh_fire::{FireSimSettings, FlameSettings};

/// Plugin-wide fire settings (a resource). Lengths are in world units, times in seconds.
///
/// The fronts and the flames are the core's own settings types, `fronts`
/// ([`FireSimSettings`]) and `flames` ([`FlameSettings`]), with the core's defaults and
/// rules (the plugin's changes: a front speed of 0.5 world units per second, and flames
/// moving on up to 8 of the machine's cores); around them, what only a game engine needs:
/// the clock, threads, gravity in the world's frame, grids and builds. All of it is
/// reflected, the core's fields too (`settings.path_mut::<f32>("fronts.speed")`), so
/// inspectors and editors reach every knob.
///
/// Fields marked *live* take effect on the next run of the fire schedule; the others apply
/// when a flammable surface is (re)built (spawn, mesh change).
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::FireSettings;
/// use bevy_mesh_fire_plugin::mesh_fire::FireSimSettings;
///
/// let mut app = App::new();
/// app.insert_resource(FireSettings {
///     fronts: FireSimSettings { speed: 0.2, ..FireSettings::default().fronts },
///     ..default()
/// });
/// assert_eq!(app.world().resource::<FireSettings>().fronts.speed, 0.2);
/// ```
#[derive(Resource, Reflect, Clone, Debug, PartialEq)]
#[reflect(Resource, Default, Clone, Debug)]
pub struct FireSettings {
    /// The fronts, as the core simulates them:
    /// - `speed`, `k_wind`, `k_slope` (*live*) and `burn_time` are the defaults of the
    ///   [`crate::Flammable`]s that set none (speeds in world units per second);
    /// - `h_max_edges`, `h_min_fraction`, `initial_samples`, `swallow_tail_angle` and
    ///   `seed` apply when a surface is built;
    /// - the plugin sets `gravity` (from [`FireSettings::gravity`], in each entity's frame)
    ///   and `dt` (from the fire clock), and leaves `h_max` to the core, which derives it
    ///   per mesh from `h_max_edges`: values given there are not used.
    #[reflect(remote = ReflectedFireSimSettings)]
    pub fronts: FireSimSettings,
    /// The flame particles, *live* (the renderer sizes its buffer from `capacity` once, at
    /// start): emission rate per burning vertex, size, cooling, buoyancy and the rest, as
    /// [`FlameSettings`] documents them; `threads` are the threads the particles move on,
    /// in [`FireStepSystems::MoveFlames`](crate::FireStepSystems::MoveFlames) (beside the
    /// fronts; with a compute pool of two threads or more, at most half of it) and
    /// [`FireStepSystems::SimulateFlames`](crate::FireStepSystems::SimulateFlames) (the
    /// result does not depend on them). The plugin sets `up` (against
    /// [`FireSettings::gravity`]).
    #[reflect(remote = ReflectedFlameSettings)]
    pub flames: FlameSettings,
    /// *Live.* Longest front step. Each entity's fronts advance once every few runs of the
    /// fire schedule, by exactly the fire time those runs gathered, as many runs as keep a
    /// step within both this and the sample spacing (a sample at base speed moves at most
    /// half a spacing per step, the core's accuracy rule: see
    /// `mesh_fire::FireSim::spacing_dt`). A slow fire on a fine mesh then costs a fraction
    /// of a front step per run instead of a whole one; burn colours change once per step.
    /// [`Duration::ZERO`] steps fronts every run. Flames move every run.
    pub max_front_step: Duration,
    /// *Live.* Fires of at least this many live front samples step their fronts in units
    /// spread over the runs between two steps, instead of inside the one run they are due
    /// in (the README's *Schedule and clock*): no run pays for a large fire's whole step,
    /// and such a fire shows each step one front step later. `None`: every fire steps
    /// inside the fire schedule. The result never depends on which run carried which unit.
    pub background_step_samples: Option<u32>,
    /// *Live.* Gravity, world frame (its direction gives "uphill" and the flames' "up").
    pub gravity: Vec3,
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
    /// *Live.* Threads a large fire's samples move on in
    /// [`FireStepSystems::AdvanceFronts`](crate::FireStepSystems::AdvanceFronts), on top of the
    /// entities moving in parallel (only fires of thousands of samples use more than one;
    /// the result does not depend on it). See `mesh_fire::FireSim::set_threads`. With a
    /// compute pool of two threads or more, at most what the pool has left beside
    /// `MoveFlames`.
    pub front_threads: usize,
}

impl Default for FireSettings {
    fn default() -> Self {
        Self {
            fronts: FireSimSettings {
                speed: 0.5,
                ..FireSimSettings::default()
            },
            flames: FlameSettings {
                threads: default_threads(),
                ..FlameSettings::default()
            },
            max_front_step: Duration::from_secs_f64(1.0 / 8.0),
            background_step_samples: Some(2_000),
            gravity: Vec3::NEG_Y,
            remote_ignition: true,
            wet_time: 10.0,
            grid_resolution: 64,
            async_build_triangles: 20_000,
            front_threads: default_threads(),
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
    /// let mut settings = FireSettings { front_threads: 4, ..Default::default() };
    /// settings.flames.threads = 4;
    /// assert_eq!(settings.threads_side_by_side(1), None);
    /// assert_eq!(settings.threads_side_by_side(2), Some((1, 1)));
    /// assert_eq!(settings.threads_side_by_side(6), Some((3, 3)));
    /// assert_eq!(settings.threads_side_by_side(16), Some((4, 4)));
    /// ```
    pub fn threads_side_by_side(&self, compute_threads: usize) -> Option<(usize, usize)> {
        if compute_threads < 2 {
            return None;
        }
        let flames = self.flames.threads.clamp(1, compute_threads / 2);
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

/// [`FireSimSettings`] seen through Bevy's reflection (the core does not depend on Bevy):
/// the same fields, checked against the core's at compile time, so inspectors and editors
/// see and edit [`FireSettings::fronts`].
#[reflect_remote(FireSimSettings)]
#[derive(Clone, Debug, PartialEq)]
pub struct ReflectedFireSimSettings {
    pub speed: f32,
    pub k_wind: f32,
    pub k_slope: f32,
    pub gravity: Vec3,
    pub dt: Option<f32>,
    pub h_max: Option<f32>,
    pub h_max_edges: f32,
    pub h_min_fraction: f32,
    pub swallow_tail_angle: f32,
    pub initial_samples: u32,
    pub burn_time: f32,
    pub seed: u64,
}

/// [`FlameSettings`] seen through Bevy's reflection, as [`ReflectedFireSimSettings`] is
/// for the fronts: [`FireSettings::flames`] in inspectors and editors.
#[reflect_remote(FlameSettings)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReflectedFlameSettings {
    pub emission_rate: f32,
    pub capacity: usize,
    pub initial_temperature: f32,
    pub cooling: f32,
    pub fading: f32,
    pub buoyancy: f32,
    pub up: Vec3,
    pub drag: f32,
    pub diffusion: f32,
    pub initial_size: f32,
    pub growth: f32,
    pub death_temperature: f32,
    pub ignition_temperature: f32,
    pub contact_distance: f32,
    pub birth_clearance: f32,
    pub seed: u64,
    pub threads: usize,
}
