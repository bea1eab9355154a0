//! `mesh-fire burn`: a headless fire simulation on a mesh file.

use std::sync::Arc;
use std::time::Instant;

use anyhow::{Result, bail};
use glam::Vec3;
use mesh_fire::{
    ClosestPointGrid, CptSettings, FireSim, FireSimSettings, FlameSettings, Flames, Ignition,
    IgnitionSite, Surface, Turbulence, TurbulenceSettings, WindField, WindPrimitive,
};
use serde::{Deserialize, Serialize};

use crate::spec::{PointSpec, Start};

/// Options of a burn (the contract's defaults in [`Default`]).
#[derive(Clone, Debug, PartialEq)]
pub struct BurnOptions {
    /// Ignition sites, in order (the k-th starts front k-1).
    pub ignite: Vec<PointSpec>,
    /// Base front speed.
    pub speed: f32,
    /// Uniform large-scale wind.
    pub wind: Vec3,
    /// Small-scale turbulence amplitude.
    pub turbulence: f32,
    /// Seed of the turbulence.
    pub wind_seed: u64,
    /// Wind coefficient.
    pub k_wind: f32,
    /// Slope coefficient.
    pub k_slope: f32,
    /// Gravity.
    pub gravity: Vec3,
    /// Fixed step (None: automatic from the mesh size).
    pub dt: Option<f32>,
    /// Stop at this simulated time.
    pub until: Option<f32>,
    /// Simulation seed.
    pub seed: u64,
    /// Flame particles and remote ignition.
    pub flames: bool,
    /// Threads (results are the same for any count).
    pub threads: usize,
    /// Report the simulation's wall-clock seconds (otherwise the output is deterministic).
    pub timings: bool,
}

impl Default for BurnOptions {
    fn default() -> Self {
        Self {
            ignite: Vec::new(),
            speed: 1.0,
            wind: Vec3::ZERO,
            turbulence: 0.0,
            wind_seed: 0,
            k_wind: 0.5,
            k_slope: 0.0,
            gravity: Vec3::NEG_Y,
            dt: None,
            until: None,
            seed: 0,
            flames: false,
            threads: 1,
            timings: false,
        }
    }
}

/// Run statistics.
#[derive(Debug, Serialize, Deserialize, PartialEq)]
pub struct BurnStats {
    /// Steps taken.
    pub steps: u64,
    /// Most front samples held at once.
    pub max_samples: usize,
    /// Simulated seconds.
    pub sim_seconds: f32,
    /// Wall-clock seconds of the simulation loop (only with `--timings`).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub wall_seconds: Option<f64>,
}

/// Output of a burn.
#[derive(Debug, Serialize, Deserialize)]
pub struct BurnJson {
    /// Per input vertex: arrival time, or null.
    pub arrival_time: Vec<Option<f32>>,
    /// Per input vertex: the front that burnt it, or null.
    pub front_id: Vec<Option<u32>>,
    /// Fronts created.
    pub fronts: usize,
    /// Run statistics.
    pub stats: BurnStats,
}

/// How far a burn has come, after each step (for a progress line).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BurnProgress {
    /// Simulated seconds.
    pub time: f32,
    /// Burnt area over total area.
    pub burnt_fraction: f32,
    /// Live front samples.
    pub live_samples: usize,
    /// Live flame particles.
    pub particles: usize,
}

/// Runs a burn on `surface` until every reachable vertex has burnt, every front is dead,
/// nothing can change any more, or `until`.
pub fn burn(surface: Arc<Surface>, options: &BurnOptions) -> Result<BurnJson> {
    burn_reporting(surface, options, |_| {})
}

/// [`burn`], calling `report` after every step.
pub fn burn_reporting(
    surface: Arc<Surface>,
    options: &BurnOptions,
    mut report: impl FnMut(&BurnProgress),
) -> Result<BurnJson> {
    if options.ignite.is_empty() {
        bail!("at least one --ignite is needed");
    }
    if options.threads == 0 {
        bail!("--threads must be at least 1");
    }
    if !options.turbulence.is_finite() || options.turbulence < 0.0 {
        bail!(
            "--turbulence {} must be finite and >= 0",
            options.turbulence
        );
    }
    if let Some(t) = options.until
        && (!t.is_finite() || t < 0.0)
    {
        bail!("--until {t} must be finite and >= 0");
    }
    let settings = FireSimSettings {
        speed: options.speed,
        k_wind: options.k_wind,
        k_slope: options.k_slope,
        gravity: options.gravity,
        dt: options.dt,
        seed: options.seed,
        ..Default::default()
    };
    let mut fire = FireSim::new(Arc::clone(&surface), settings.clone())?;
    // An automatic step longer than the whole run would take no step at all: shorten it.
    if let (None, Some(until)) = (options.dt, options.until)
        && until > 0.0
        && fire.dt() > until
    {
        fire = FireSim::new(
            Arc::clone(&surface),
            FireSimSettings {
                dt: Some(until),
                ..settings
            },
        )?;
    }
    let [lo, hi] = surface.bounds();
    let mut wind = WindField::new();
    wind.add(WindPrimitive::Uniform {
        velocity: options.wind,
    });
    if options.turbulence > 0.0 {
        // One tile of turbulence spans the mesh's largest extent; eddies from that size
        // down to an eighth of it; the pattern repeats every 8 seconds.
        wind.set_turbulence(Turbulence::new(TurbulenceSettings {
            amplitude: options.turbulence,
            period: (hi - lo).max_element().max(1e-6),
            time_period: 8.0,
            seed: options.wind_seed,
            ..Default::default()
        }));
    }
    // Fronts and flames share one wind field.
    let wind = Arc::new(wind);
    fire.set_wind(Arc::clone(&wind));
    // Flames: a closest-point grid of the mesh, particles scaled to it, gravity-up buoyancy.
    let mut flames = options.flames.then(|| {
        let grid = ClosestPointGrid::build(&surface, CptSettings::default());
        let scale = (hi - lo).max_element().max(1e-6);
        // The core's defaults suit a unit-sized scene; lengths scale with the mesh. Contact
        // spans two grid cells so a particle cannot step through a thin open sheet unseen.
        let d = FlameSettings::default();
        let settings = FlameSettings {
            up: -options.gravity.normalize_or(Vec3::NEG_Y),
            contact_distance: (2.0 * grid.cell_size()).max(d.contact_distance * scale),
            birth_clearance: d.birth_clearance * scale,
            diffusion: d.diffusion * scale,
            initial_size: d.initial_size * scale,
            growth: d.growth * scale,
            buoyancy: d.buoyancy * scale,
            seed: options.seed,
            threads: options.threads,
            ..d
        };
        (Flames::new(settings), grid)
    });
    for (k, spec) in options.ignite.iter().enumerate() {
        let site = match spec.resolve(&surface)? {
            Start::Vertex(v) => IgnitionSite::Vertex(v),
            Start::Point(p) => IgnitionSite::Surface(p),
        };
        match fire.ignite(site)? {
            Ignition::Started(_) => {}
            Ignition::AlreadyBurnt => bail!(
                "--ignite #{} ({spec:?}): that ground has already burnt",
                k + 1
            ),
            Ignition::NotFlammable => bail!(
                "--ignite #{} ({spec:?}): that ground is not flammable",
                k + 1
            ),
        }
    }
    // A stall guard: with nothing burning for long enough to cross the mesh four times,
    // nothing ever will (every front stalled, e.g. against a strong headwind).
    let quiet_limit = (4.0 * (hi - lo).length() / (options.speed * fire.dt()))
        .ceil()
        .max(100.0) as u64;
    let mut quiet = 0u64;
    let clock = Instant::now();
    loop {
        let flames_alive = flames
            .as_ref()
            .is_some_and(|(f, _)| !f.particles().is_empty());
        // Without flames nothing beyond the reachable ground can burn; with them, live
        // particles may still light other parts of the mesh.
        let done = if flames.is_some() {
            fire.is_finished() && !flames_alive
        } else {
            fire.is_finished() || fire.unburnt_reachable() == 0
        };
        if done {
            break;
        }
        if let Some(until) = options.until
            && fire.time() + 0.5 * fire.dt() >= until
        {
            break;
        }
        let stepped = fire.step();
        if let Some((particles, grid)) = flames.as_mut() {
            let dt = fire.dt();
            particles.step(&mut fire, grid, wind.as_ref(), dt);
        }
        report(&BurnProgress {
            time: fire.time(),
            burnt_fraction: fire.burnt_fraction(),
            live_samples: fire.live_samples(),
            particles: flames.as_ref().map_or(0, |(f, _)| f.particles().len()),
        });
        let report = stepped;
        quiet = if report.newly_burnt > 0 { 0 } else { quiet + 1 };
        // Every live sample stalled (speed 0) and nothing burnt: nothing ever will. (With no
        // live sample, `is_finished` decides: vertices may still be waiting to burn.)
        let stalled = report.live_samples > 0 && report.max_speed == 0.0 && report.newly_burnt == 0;
        if stalled || quiet > quiet_limit {
            break;
        }
    }
    let wall_seconds = clock.elapsed().as_secs_f64();
    let finite = |t: Option<f32>| t.filter(|t| t.is_finite());
    Ok(BurnJson {
        arrival_time: fire.arrival_times_input().map(finite).collect(),
        front_id: fire.front_ids_input().collect(),
        fronts: fire.front_count(),
        stats: BurnStats {
            steps: fire.steps(),
            max_samples: fire.max_samples(),
            sim_seconds: fire.time(),
            wall_seconds: options.timings.then_some(wall_seconds),
        },
    })
}
