//! Save and restore: snapshots of fires and flames continue bit-identically through the
//! binary (postcard) and JSON formats, between steps and between stages; other meshes,
//! other formats and damaged files are refused without a panic.

use std::sync::Arc;

use glam::Vec3;
use mesh_fire::{
    ClosestPointGrid, CptSettings, FireSim, FireSimSettings, FireSnapshot, FlameSettings, Flames,
    FlamesSnapshot, IgnitionSite, RestoreError, Surface, Turbulence, TurbulenceSettings, WindField,
    WindPrimitive, shapes,
};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// A hilly heightfield over a slab `gap` above it: fronts, flames and remote ignition.
fn terrain_and_slab() -> Surface {
    let mut mesh = shapes::terrain(40, 4.0, 0.3);
    let slab = shapes::grid(16, 16, 1.5);
    let base = mesh.positions.len() as u32;
    mesh.positions
        .extend(slab.positions.iter().map(|p| *p + Vec3::new(0.5, 0.7, 0.2)));
    mesh.indices.extend(slab.indices.iter().map(|i| i + base));
    Surface::from_mesh(&mesh).unwrap()
}

fn wind() -> WindField {
    let mut wind = WindField::new();
    wind.add(WindPrimitive::Uniform {
        velocity: Vec3::new(0.6, 0.0, 0.2),
    });
    wind.set_turbulence(Turbulence::new(TurbulenceSettings {
        amplitude: 0.4,
        resolution: 8,
        time_resolution: 4,
        seed: 7,
        ..Default::default()
    }));
    wind
}

struct World {
    fire: FireSim,
    flames: Flames,
    grid: Arc<ClosestPointGrid>,
    wind: WindField,
}

impl World {
    fn new(surface: &Arc<Surface>, grid: &Arc<ClosestPointGrid>) -> Self {
        let mut fire = FireSim::new(
            Arc::clone(surface),
            FireSimSettings {
                k_slope: 0.5,
                seed: 3,
                ..FireSimSettings::default()
            },
        )
        .unwrap();
        fire.set_wind(wind());
        let fuel: Vec<f32> = (0..surface.vertex_count() as u32)
            .map(|v| {
                let p = surface.vertex_position(v).unwrap();
                0.6 + 0.4 * (3.0f32 * p.x).sin().abs()
            })
            .collect();
        fire.set_fuel(&fuel).unwrap();
        let flames = Flames::new(FlameSettings {
            emission_rate: 6.0,
            capacity: 20_000,
            seed: 11,
            threads: 2,
            cooling: 0.6,
            ..FlameSettings::default()
        });
        Self {
            fire,
            flames,
            grid: Arc::clone(grid),
            wind: wind(),
        }
    }

    fn step(&mut self) {
        self.fire.step();
        let dt = self.fire.dt();
        self.flames.step(&mut self.fire, &self.grid, &self.wind, dt);
    }

    /// A scripted game: lights, an extinguish, fuel repainted (burnt ground too: the
    /// relaxation's pending offers are re-timed), a relight.
    fn play(&mut self, from: u32, to: u32) {
        for k in from..to {
            match k {
                0 => {
                    self.fire
                        .ignite(IgnitionSite::Point(Vec3::new(-1.0, 0.0, -1.0)))
                        .unwrap();
                    // Under the slab: its flames light the slab.
                    self.fire
                        .ignite(IgnitionSite::Point(Vec3::new(0.5, -1.0, 0.2)))
                        .unwrap();
                }
                40 => {
                    self.fire.extinguish(Vec3::new(-0.8, 0.0, -0.8), 0.4, 2.0);
                    self.flames.extinguish(Vec3::new(-0.8, 0.3, -0.8), 0.4);
                }
                54 => {
                    let fuel: Vec<f32> = (0..self.fire.surface().vertex_count() as u32)
                        .map(|v| 0.5 + 0.1 * (v % 7) as f32)
                        .collect();
                    self.fire.set_fuel(&fuel).unwrap();
                }
                70 => {
                    self.fire
                        .ignite(IgnitionSite::Point(Vec3::new(1.5, 0.0, 1.5)))
                        .unwrap();
                }
                _ => {}
            }
            self.step();
        }
    }

    fn bytes(&self) -> (Vec<u8>, Vec<u8>) {
        (
            postcard::to_allocvec(&self.fire.snapshot()).unwrap(),
            postcard::to_allocvec(&self.flames.snapshot()).unwrap(),
        )
    }
}

fn setup() -> (Arc<Surface>, Arc<ClosestPointGrid>) {
    let surface = Arc::new(terrain_and_slab());
    let grid = Arc::new(ClosestPointGrid::build(
        &surface,
        CptSettings {
            resolution: 40,
            ..CptSettings::default()
        },
    ));
    (surface, grid)
}

/// Rebuilds a world from encoded snapshots, the way a loaded game does: a new simulation on
/// a freshly built surface, given the same wind.
fn restored(
    surface: &Arc<Surface>,
    grid: &Arc<ClosestPointGrid>,
    fire: FireSnapshot,
    flames: FlamesSnapshot,
) -> World {
    let rebuilt = Arc::new(Surface::clone(surface));
    let mut fire = FireSim::from_snapshot(rebuilt, &fire).unwrap();
    fire.set_wind(wind());
    World {
        fire,
        flames: Flames::from_snapshot(&flames).unwrap(),
        grid: Arc::clone(grid),
        wind: wind(),
    }
}

#[test]
fn a_restored_fire_continues_bit_identically_through_binary_and_json() {
    let (surface, grid) = setup();
    let mut original = World::new(&surface, &grid);
    original.play(0, 55);
    assert!(original.fire.live_samples() > 0 && !original.flames.particles().is_empty());

    let (fire_bin, flames_bin) = original.bytes();
    let fire_json = serde_json::to_string(&original.fire.snapshot()).unwrap();
    let flames_json = serde_json::to_string(&original.flames.snapshot()).unwrap();
    // Unburnt vertices' infinite arrival times survive JSON as strings.
    assert!(fire_json.contains("\"inf\""));

    let mut from_bin = restored(
        &surface,
        &grid,
        postcard::from_bytes(&fire_bin).unwrap(),
        postcard::from_bytes(&flames_bin).unwrap(),
    );
    let mut from_json = restored(
        &surface,
        &grid,
        serde_json::from_str(&fire_json).unwrap(),
        serde_json::from_str(&flames_json).unwrap(),
    );
    assert_eq!(from_bin.bytes(), original.bytes());
    assert_eq!(from_json.bytes(), original.bytes());

    original.play(55, 140);
    from_bin.play(55, 140);
    from_json.play(55, 140);
    let expected = original.bytes();
    assert_eq!(from_bin.bytes(), expected, "binary restore diverged");
    assert_eq!(from_json.bytes(), expected, "JSON restore diverged");
    assert!(
        original.flames.stats().ignitions > 0,
        "no remote ignition tested: {:?} at t = {}",
        original.flames.stats(),
        original.fire.time()
    );
    assert!(original.fire.burnt_fraction() > 0.2);
}

#[test]
fn a_snapshot_between_stages_continues_bit_identically() {
    let (surface, grid) = setup();
    let mut original = World::new(&surface, &grid);
    original.play(0, 30);
    let wind = wind();
    // Stop after each stage in turn, save, restore, finish the step and go on.
    for stage in 0..4 {
        let time = original.fire.time();
        let mut copy = restored(
            &surface,
            &grid,
            original.fire.snapshot(),
            original.flames.snapshot(),
        );
        let stages = |w: &mut World, from: usize, to: usize| {
            for s in from..to {
                match s {
                    0 => w.fire.sample_wind_from(&wind, time),
                    1 => {
                        w.fire.advance_fronts();
                    }
                    2 => {
                        w.fire.mark_burnt();
                    }
                    3 => {
                        w.fire.prune_swallow_tails();
                    }
                    _ => w.fire.resample(),
                }
            }
        };
        stages(&mut original, 0, stage + 1);
        stages(&mut copy, 0, stage + 1);
        let mut resumed = restored(
            &surface,
            &grid,
            serde_json::from_str(&serde_json::to_string(&copy.fire.snapshot()).unwrap()).unwrap(),
            copy.flames.snapshot(),
        );
        stages(&mut original, stage + 1, 5);
        stages(&mut resumed, stage + 1, 5);
        assert_eq!(
            resumed.bytes(),
            original.bytes(),
            "diverged after stage {stage}"
        );
        original.play(30, 33);
        resumed.play(30, 33);
        assert_eq!(
            resumed.bytes(),
            original.bytes(),
            "diverged after stage {stage}"
        );
    }
}

#[test]
fn restoring_onto_another_surface_or_format_is_refused() {
    let (surface, grid) = setup();
    let mut world = World::new(&surface, &grid);
    world.play(0, 10);
    let saved = world.fire.snapshot();

    let other = Arc::new(Surface::from_mesh(&shapes::terrain(40, 4.0, 0.31)).unwrap());
    let err = FireSim::from_snapshot(other, &saved).unwrap_err();
    assert!(
        matches!(err, RestoreError::DifferentSurface { .. }),
        "{err}"
    );
    // Refused into a running simulation too, leaving it as it was.
    let mut running = FireSim::new(
        Arc::new(Surface::from_mesh(&shapes::icosphere(2)).unwrap()),
        FireSimSettings::default(),
    )
    .unwrap();
    running.ignite(IgnitionSite::Vertex(0)).unwrap();
    running.step();
    let before = running.snapshot();
    assert!(running.restore(&saved).is_err());
    assert_eq!(running.snapshot(), before);

    let mut json: serde_json::Value = serde_json::to_value(&saved).unwrap();
    json["format"] = 99.into();
    let future: FireSnapshot = serde_json::from_value(json).unwrap();
    assert_eq!(
        FireSim::from_snapshot(Arc::clone(&surface), &future).unwrap_err(),
        RestoreError::Format { found: 99 }
    );
}

/// One damage done to a snapshot's JSON.
type Edit = Box<dyn Fn(&mut serde_json::Value)>;

/// Edits one field of a snapshot's JSON.
fn edited(saved: &FireSnapshot, edit: impl Fn(&mut serde_json::Value)) -> FireSnapshot {
    let mut json = serde_json::to_value(saved).unwrap();
    edit(&mut json);
    serde_json::from_value(json).unwrap()
}

#[test]
fn inconsistent_snapshots_are_refused_with_a_reason() {
    let (surface, grid) = setup();
    let mut world = World::new(&surface, &grid);
    world.play(0, 20);
    let saved = world.fire.snapshot();
    let edits: Vec<(&str, Edit)> = vec![
        (
            "sample face",
            Box::new(|j| j["samples"]["face"][0] = 1_000_000_000.into()),
        ),
        (
            "short column",
            Box::new(|j| {
                j["samples"]["speed"].as_array_mut().unwrap().pop();
            }),
        ),
        (
            "burn column",
            Box::new(|j| {
                j["burn"]["level"].as_array_mut().unwrap().pop();
            }),
        ),
        (
            "NaN arrival",
            Box::new(|j| j["burn"]["arrival"][0] = "nan".into()),
        ),
        (
            "front range",
            Box::new(|j| j["fronts"][0]["len"] = 1_000_000.into()),
        ),
        (
            "live count",
            Box::new(|j| j["fronts"][0]["live"] = 12345.into()),
        ),
        (
            "burning vertex",
            Box::new(|j| j["burning"][0] = 4_000_000_000u32.into()),
        ),
        ("front id", Box::new(|j| j["burn"]["front"][0] = 77.into())),
        (
            "negative fuel",
            Box::new(|j| j["burn"]["fuel"][3] = (-1.0).into()),
        ),
        (
            "bad setting",
            Box::new(|j| j["settings"]["speed"] = 0.0.into()),
        ),
        ("bad dt", Box::new(|j| j["dt"] = (-0.1).into())),
        ("bad spacing", Box::new(|j| j["h_min"] = 5.0.into())),
        // Found by fuzzing: a count that disagrees with its flags underflowed later.
        (
            "reachable count",
            Box::new(|j| {
                j["unburnt_reachable"] = (j["unburnt_reachable"].as_u64().unwrap() + 1).into()
            }),
        ),
    ];
    for (what, edit) in edits {
        let bad = edited(&saved, edit);
        let result = FireSim::from_snapshot(Arc::clone(&surface), &bad);
        assert!(result.is_err(), "{what}: accepted");
    }
    // (The RNG state is a u128, beyond serde_json::Value: edit the text.)
    let flames = serde_json::to_string(&world.flames.snapshot())
        .unwrap()
        .replacen("\"mass\":[", "\"mass\":[0.5,", 1);
    let flames: FlamesSnapshot = serde_json::from_str(&flames).unwrap();
    assert!(matches!(
        Flames::from_snapshot(&flames),
        Err(RestoreError::Corrupt(_))
    ));
}

#[test]
fn damaged_save_files_never_panic() {
    let (surface, grid) = setup();
    let mut world = World::new(&surface, &grid);
    world.play(0, 15);
    let (fire_bin, flames_bin) = world.bytes();
    let mut rng = Pcg64::seed_from_u64(5);
    let mut refused = 0;
    for trial in 0..3000 {
        let mut bytes = if trial % 2 == 0 {
            fire_bin.clone()
        } else {
            flames_bin.clone()
        };
        match trial % 3 {
            0 => bytes.truncate(rng.random_range(0..bytes.len())),
            _ => {
                for _ in 0..rng.random_range(1..8) {
                    let i = rng.random_range(0..bytes.len());
                    bytes[i] ^= 1 << rng.random_range(0..8);
                }
            }
        }
        let ok = if trial % 2 == 0 {
            postcard::from_bytes::<FireSnapshot>(&bytes)
                .ok()
                .and_then(|s| FireSim::from_snapshot(Arc::clone(&surface), &s).ok())
                .map(|mut fire| {
                    // Whatever passed the checks must also run.
                    for _ in 0..3 {
                        fire.step();
                    }
                })
                .is_some()
        } else {
            postcard::from_bytes::<FlamesSnapshot>(&bytes)
                .ok()
                .is_some_and(|s| Flames::from_snapshot(&s).is_ok())
        };
        refused += usize::from(!ok);
    }
    // Most damage is caught (flips in float payloads can be valid states).
    assert!(
        refused > 1500,
        "only {refused} of 3000 damaged files refused"
    );
}

/// Fuzzing found it: a motion step at an infinite time (a fire with a huge time step) saved
/// a state its own restore refused. Any time now saves and restores and continues alike, in
/// both encodings; NaN settings fall back to the defaults, so they never reach a save
/// (JSON could not hold them).
#[test]
fn a_mid_motion_save_restores_whatever_the_time_and_settings() {
    use glam::Affine3A;
    use mesh_fire::{PlacedGrid, UniformWind};
    let surface = Surface::from_mesh(&shapes::icosphere(2)).unwrap();
    let grid = ClosestPointGrid::build(&surface, CptSettings::default());
    let placed = [PlacedGrid {
        grid: &grid,
        transform: Affine3A::IDENTITY,
        id: 0,
    }];
    let wind = UniformWind(Vec3::X);
    for (drag, time) in [(3.0, f32::INFINITY), (f32::NAN, 1.0), (3.0, f32::NAN)] {
        let mut flames = Flames::new(FlameSettings {
            drag,
            ..Default::default()
        });
        for k in 0..60 {
            flames.spawn(Vec3::new(0.1, 1.2 + k as f32 * 0.01, 0.0), Vec3::Y);
        }
        flames.move_first_particles(&placed, &wind, time, 0.02, 25);
        assert!(flames.is_moving());
        let saved = flames.snapshot();
        let bytes = postcard::to_allocvec(&saved).unwrap();
        let mut from_bytes =
            Flames::from_snapshot(&postcard::from_bytes::<FlamesSnapshot>(&bytes).unwrap())
                .unwrap();
        assert_eq!(
            flames.settings().drag,
            if drag.is_nan() { 3.0 } else { drag }
        );
        let json = serde_json::to_string(&saved).unwrap();
        let mut from_json = Some(
            Flames::from_snapshot(&serde_json::from_str::<FlamesSnapshot>(&json).unwrap()).unwrap(),
        );
        for f in [Some(&mut flames), Some(&mut from_bytes), from_json.as_mut()]
            .into_iter()
            .flatten()
        {
            f.finish_motion(&placed, &wind, time, 0.02);
            assert!(!f.is_moving());
        }
        let key = |f: &Flames| postcard::to_allocvec(&f.snapshot()).unwrap();
        assert_eq!(key(&from_bytes), key(&flames), "drag {drag}, time {time}");
        if let Some(from_json) = &from_json {
            assert_eq!(key(from_json), key(&flames), "drag {drag}, time {time}");
        }
    }
}
