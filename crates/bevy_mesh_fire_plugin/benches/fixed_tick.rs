//! One fixed tick of the fire systems in a headless app: a 327,680-triangle flammable
//! sphere (radius 10) burning with ≥ 10,000 live front samples and a full pool of
//! ≥ 100,000 flame particles. Target: ≤ 4 ms per tick on the 2-core reference machine.
//! Criterion's figure is the mean tick (each of its samples times a run of ticks). After
//! it, the whole ticks' mean, median, 99th percentile and extremes are printed, and the
//! split across the `FireStepSystems` stages (medians), apart for the ticks whose fronts
//! stepped (every few ticks: `FireSettings::max_front_step`; `FIXED_TICK_FRONT_STEP=0`
//! steps them every tick) and the others. `MoveFlames` runs beside the front stages, so it is listed apart
//! (whatever of it outlasts them shows as waiting before `EmitFlames`).
//!
//! The load is held steady: after warming up to the load, the fire is saved
//! ([`FireSave`]) and every measured round of ticks starts from that save (restored, plus
//! one untimed tick that refills the flames' lookup cache), so every measured tick burns
//! about the same fire however long criterion runs.
//!
//! The app gives Bevy's compute pool two threads (see [`compute_threads`]).
//!
//! Then a village of 1,000 idle props and one large mesh: how long until every surface is
//! `Ready`, and what a fixed tick costs with nothing burning, against the same app without
//! the plugin (`idle_village_1000_props_tick` vs `village_without_the_plugin_tick`).
//!
//! `FIXED_TICK_SLOW=1` lists every tick over twice the median, with its place in its round
//! and its stages. `FIXED_TICK_VILLAGE_SINGLE_THREADED=1` runs the idle village's schedules
//! (and the plain app's) on single-threaded executors, so the difference is the fire's own
//! work rather than the multi-threaded executor's handing of its systems to threads.
//!
//! `cargo bench -p bevy_mesh_fire_plugin --bench fixed_tick`

use std::time::{Duration, Instant};

use bevy::ecs::schedule::{Schedules, SingleThreadedExecutor};
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_mesh_fire_plugin::mesh_fire::shapes;
use bevy_mesh_fire_plugin::prelude::*;
use bevy_mesh_fire_plugin::to_bevy_mesh;
use criterion::{Criterion, criterion_group, criterion_main};

const MIN_SAMPLES: u32 = 10_000;
const MIN_PARTICLES: usize = 100_000;

/// Instants at the stage boundaries of the latest tick.
#[derive(Resource, Default)]
struct Marks {
    /// Stage boundaries, then (last) the end of `MoveFlames`.
    at: [Option<Instant>; 10],
    /// Per stage, every measured tick; last, `MoveFlames` (from the end of `SampleWind`,
    /// beside the front stages).
    stages: Vec<[Duration; 9]>,
    /// Per measured tick: the whole fire tick, and whether the fronts stepped in it.
    ticks: Vec<(Duration, bool)>,
    /// The sphere's fire time after the latest tick (it moves when the fronts step).
    fire_time: f32,
    measuring: bool,
}

const STAGES: [FireStepSystems; 8] = [
    FireStepSystems::SampleWind,
    FireStepSystems::AdvanceFronts,
    FireStepSystems::MarkBurnt,
    FireStepSystems::PruneSwallowTails,
    FireStepSystems::Resample,
    FireStepSystems::EmitFlames,
    FireStepSystems::SimulateFlames,
    FireStepSystems::RemoteIgnition,
];

fn mark<const K: usize>(mut marks: ResMut<Marks>, states: Query<&FireState>) {
    marks.at[K] = Some(Instant::now());
    if K == 8 {
        let time = states.iter().next().map_or(0.0, FireState::time);
        let stepped = time != marks.fire_time;
        marks.fire_time = time;
        if let (true, Some(a), Some(b)) = (marks.measuring, marks.at[0], marks.at[8]) {
            marks.ticks.push((b - a, stepped));
        }
    }
    if K == 8 && marks.measuring {
        let mut d = [Duration::ZERO; 9];
        for (k, slot) in d.iter_mut().enumerate().take(8) {
            if let (Some(a), Some(b)) = (marks.at[k], marks.at[k + 1]) {
                *slot = b - a;
            }
        }
        if let (Some(a), Some(b)) = (marks.at[1], marks.at[9]) {
            d[8] = b - a;
        }
        marks.stages.push(d);
    }
}

/// Ticks measured from each restore of the warmed-up save.
const ROUND: u32 = 24;

/// Threads for flames and fronts (`FIXED_TICK_THREADS`, 2 by default).
fn threads() -> usize {
    std::env::var("FIXED_TICK_THREADS")
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or(2)
}

/// Longest front step (`FIXED_TICK_FRONT_STEP`, seconds; the plugin's default when unset,
/// `0` for a front step every tick).
fn max_front_step() -> Duration {
    std::env::var("FIXED_TICK_FRONT_STEP")
        .ok()
        .and_then(|t| t.parse().ok())
        .map_or(
            FireSettings::default().max_front_step,
            Duration::from_secs_f64,
        )
}

/// Front steps in the background from this many live samples (`FIXED_TICK_BACKGROUND`;
/// the plugin's default when unset, `off` for every step inside the fire schedule).
fn background_step_samples() -> Option<u32> {
    match std::env::var("FIXED_TICK_BACKGROUND") {
        Ok(v) if v == "off" => None,
        Ok(v) => v.parse().ok(),
        Err(_) => FireSettings::default().background_step_samples,
    }
}

/// Threads of Bevy's compute pool (`FIXED_TICK_COMPUTE`, 2 by default). On 2 cores Bevy's
/// default gives it one (the other threads go to the I/O and async pools, and the main
/// thread only drives the schedule), so no two systems ever run at once; with two,
/// `MoveFlames` runs beside the front stages. `FIXED_TICK_COMPUTE=1` measures the default.
fn compute_threads() -> usize {
    std::env::var("FIXED_TICK_COMPUTE")
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or(2)
}

struct Scene {
    app: App,
    sphere: Entity,
    rng: u64,
    /// The warmed-up fire, and ticks run since it was last restored.
    save: Option<FireSave>,
    since_restore: u32,
}

impl Scene {
    fn new() -> Self {
        let mut app = App::new();
        let compute = bevy::app::TaskPoolThreadAssignmentPolicy {
            min_threads: compute_threads(),
            max_threads: usize::MAX,
            percent: 1.0,
            on_thread_spawn: None,
            on_thread_destroy: None,
        };
        app.add_plugins((
            MinimalPlugins.set(bevy::app::TaskPoolPlugin {
                task_pool_options: bevy::app::TaskPoolOptions {
                    compute,
                    ..default()
                },
            }),
            AssetPlugin::default(),
            bevy::mesh::MeshPlugin,
            TransformPlugin,
            MeshFirePlugin {
                settings: FireSettings {
                    fronts: mesh_fire::FireSimSettings {
                        speed: 0.05,
                        ..FireSettings::default().fronts
                    },
                    flames: mesh_fire::FlameSettings {
                        emission_rate: 6.0,
                        capacity: 110_000,
                        threads: threads(),
                        ..FireSettings::default().flames
                    },
                    front_threads: threads(),
                    max_front_step: max_front_step(),
                    background_step_samples: background_step_samples(),
                    async_build_triangles: usize::MAX,
                    ..default()
                },
                ..default()
            },
        ))
        .insert_resource(TimeUpdateStrategy::FixedTimesteps(1))
        .insert_resource(Wind {
            velocity: Vec3::new(0.3, 0.0, 0.1),
            turbulence: None,
        })
        .init_resource::<Marks>();
        app.add_systems(FixedUpdate, mark::<0>.before(STAGES[0]));
        app.add_systems(FixedUpdate, mark::<1>.after(STAGES[0]).before(STAGES[1]));
        app.add_systems(FixedUpdate, mark::<2>.after(STAGES[1]).before(STAGES[2]));
        app.add_systems(FixedUpdate, mark::<3>.after(STAGES[2]).before(STAGES[3]));
        app.add_systems(FixedUpdate, mark::<4>.after(STAGES[3]).before(STAGES[4]));
        app.add_systems(FixedUpdate, mark::<5>.after(STAGES[4]).before(STAGES[5]));
        app.add_systems(FixedUpdate, mark::<6>.after(STAGES[5]).before(STAGES[6]));
        app.add_systems(FixedUpdate, mark::<7>.after(STAGES[6]).before(STAGES[7]));
        app.add_systems(FixedUpdate, mark::<8>.after(STAGES[7]));
        app.add_systems(
            FixedUpdate,
            mark::<9>
                .after(FireStepSystems::MoveFlames)
                .before(STAGES[5]),
        );
        let mut mesh = shapes::icosphere(7);
        mesh.positions.iter_mut().for_each(|p| *p *= 10.0);
        let mesh = app
            .world_mut()
            .resource_mut::<Assets<Mesh>>()
            .add(to_bevy_mesh(&mesh));
        let sphere = app
            .world_mut()
            .spawn((
                Mesh3d(mesh),
                Flammable {
                    burn_time: Some(6.0),
                    ..default()
                },
            ))
            .id();
        app.update();
        app.update();
        let mut scene = Self {
            app,
            sphere,
            rng: 0x9E37_79B9_7F4A_7C15,
            save: None,
            since_restore: 0,
        };
        // Warm up: enough fronts and a full particle pool.
        for _ in 0..20_000 {
            scene.tick();
            let (samples, particles) = scene.load();
            if samples >= MIN_SAMPLES + 500 && particles >= MIN_PARTICLES {
                break;
            }
            if std::env::var_os("FIXED_TICK_TRACE").is_some() {
                eprintln!("warm-up: {samples} samples, {particles} particles");
            }
        }
        let (samples, particles) = scene.load();
        assert!(
            samples >= MIN_SAMPLES && particles >= MIN_PARTICLES,
            "warm-up reached only {samples} samples, {particles} particles"
        );
        scene.save = Some(FireSave::capture(scene.app.world_mut()));
        scene
    }

    /// Starts a new round from the save when the current one is over (untimed).
    fn round(&mut self) {
        if self.since_restore < ROUND {
            return;
        }
        if let Some(save) = &self.save {
            let measuring = self.app.world().resource::<Marks>().measuring;
            save.restore(self.app.world_mut())
                .expect("the warmed-up save restores");
            self.app.world_mut().resource_mut::<Marks>().measuring = false;
            self.tick();
            self.app.world_mut().resource_mut::<Marks>().measuring = measuring;
        }
        self.since_restore = 0;
    }

    fn load(&self) -> (u32, usize) {
        let world = self.app.world();
        let samples = world
            .get::<FireState>(self.sphere)
            .map_or(0, FireState::live_samples);
        (samples, world.resource::<FireFlames>().particles().len())
    }

    /// One fixed tick; lights a new fire somewhere when the fronts thin out.
    fn tick(&mut self) {
        let (samples, _) = self.load();
        if samples < MIN_SAMPLES + 500 {
            {
                // A pseudo-random direction (xorshift), deterministic.
                let mut next = || {
                    self.rng ^= self.rng << 13;
                    self.rng ^= self.rng >> 7;
                    self.rng ^= self.rng << 17;
                    (self.rng >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
                };
                let d = Vec3::new(next(), next(), next()).normalize_or(Vec3::Y);
                self.app.world_mut().trigger(Ignite {
                    entity: self.sphere,
                    at: IgnitionPoint::World(d * 10.0),
                });
            }
        }
        self.app.update();
    }
}

fn fixed_tick(c: &mut Criterion) {
    // (`FIXED_TICK_VILLAGE_ONLY=1`: the village benchmarks and figures only.)
    if std::env::var_os("FIXED_TICK_VILLAGE_ONLY").is_some() {
        return;
    }
    let mut scene = Scene::new();
    let mut group = c.benchmark_group("plugin");
    group.sample_size(20);
    // (At least 2,000 measured ticks on the reference machine.)
    group.measurement_time(Duration::from_secs(12));
    let mut lowest = (u32::MAX, usize::MAX);
    let mut loads: Vec<u32> = Vec::new();
    // Each measured tick's place in its round (ticks since the restore).
    let mut places: Vec<u32> = Vec::new();
    group.bench_function("fixed_tick_327k_faces_10k_samples_100k_particles", |b| {
        b.iter_custom(|iters| {
            scene.app.world_mut().resource_mut::<Marks>().measuring = true;
            let mut fire = Duration::ZERO;
            for _ in 0..iters {
                scene.round();
                scene.tick();
                places.push(scene.since_restore);
                scene.since_restore += 1;
                let (s, p) = scene.load();
                lowest = (lowest.0.min(s), lowest.1.min(p));
                loads.push(s);
                let marks = scene.app.world().resource::<Marks>();
                if let (Some(a), Some(b)) = (marks.at[0], marks.at[8]) {
                    fire += b - a;
                }
            }
            // Only the fire systems count (not the headless app's own update overhead).
            fire
        });
    });
    group.finish();
    let marks = scene.app.world().resource::<Marks>();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    loads.sort_unstable();
    let mut whole: Vec<Duration> = marks.ticks.iter().map(|t| t.0).collect();
    whole.sort();
    if let (true, Some(median)) = (
        std::env::var_os("FIXED_TICK_SLOW").is_some(),
        whole.get(whole.len() / 2),
    ) {
        // (`FIXED_TICK_SLOW=1`: every tick over twice the median, with its place.)
        for (((tick, stepped), place), stages) in marks.ticks.iter().zip(&places).zip(&marks.stages)
        {
            if *tick > 2 * *median {
                let stages: Vec<String> = stages.iter().map(|d| format!("{:.2}", ms(*d))).collect();
                println!(
                    "  slow tick: {:.3} ms, {place} ticks into its round, front step: {stepped}, stages (ms) {}",
                    ms(*tick),
                    stages.join(" ")
                );
            }
        }
    }
    println!(
        "fire systems per fixed tick over {} measured ticks (lowest load: {} samples, {} particles; median {} samples), max front step {:?}, background steps from {:?} samples:",
        whole.len(),
        lowest.0,
        lowest.1,
        loads.get(loads.len() / 2).copied().unwrap_or(0),
        max_front_step(),
        background_step_samples()
    );
    if let (Some(first), Some(last)) = (whole.first(), whole.last()) {
        let mean = whole.iter().sum::<Duration>() / whole.len() as u32;
        let p99 = whole[(whole.len() * 99 / 100).min(whole.len() - 1)];
        println!(
            "  whole tick: mean {:.3} ms, median {:.3} ms, p99 {:.3} ms, fastest {:.3} ms, slowest {:.3} ms",
            ms(mean),
            ms(whole[whole.len() / 2]),
            ms(p99),
            ms(*first),
            ms(*last)
        );
    }
    // Stage medians apart for the ticks whose fronts stepped and the others, and for the
    // slowest 1% of ticks (what the 99th percentile is made of).
    let p99 = whole
        .get((whole.len() * 99 / 100).min(whole.len().saturating_sub(1)))
        .copied()
        .unwrap_or_default();
    for (label, kind) in [
        ("with a front step", 0),
        ("without", 1),
        ("at or over the 99th percentile", 2),
    ] {
        let rows: Vec<&[Duration; 9]> = marks
            .stages
            .iter()
            .zip(&marks.ticks)
            .filter(|(_, t)| match kind {
                0 => t.1,
                1 => !t.1,
                _ => t.0 >= p99,
            })
            .map(|(s, _)| s)
            .collect();
        if rows.is_empty() {
            continue;
        }
        let median = |k: usize| {
            let mut v: Vec<Duration> = rows.iter().map(|s| s[k]).collect();
            v.sort();
            v[v.len() / 2]
        };
        let n = rows.len();
        let mut group: Vec<Duration> = marks
            .ticks
            .iter()
            .filter(|t| match kind {
                0 => t.1,
                1 => !t.1,
                _ => t.0 >= p99,
            })
            .map(|t| t.0)
            .collect();
        group.sort();
        println!(
            "  ticks {label} ({n}): median {:.3} ms, p99 {:.3} ms, slowest {:.3} ms; stage medians:",
            ms(group[group.len() / 2]),
            ms(group[(group.len() * 99 / 100).min(group.len() - 1)]),
            ms(group[group.len() - 1])
        );
        let mut total = Duration::ZERO;
        for (k, stage) in STAGES.iter().enumerate() {
            println!("    {:<18} {:>8.3} ms", format!("{stage:?}"), ms(median(k)));
            total += median(k);
        }
        println!("    {:<18} {:>8.3} ms", "sum of medians", ms(total));
        println!(
            "    {:<18} {:>8.3} ms (beside the front stages, from the end of SampleWind)",
            "MoveFlames",
            ms(median(8))
        );
    }
}

/// A village: 1,000 small flammable props on a grid (980 crates of one 432-triangle mesh,
/// 20 balls of four 320-triangle meshes) and one 81,920-triangle sphere, nothing burning.
/// `with_fire: false` spawns the same entities without the plugin (the app's own cost).
fn village(with_fire: bool) -> App {
    village_and_crate(with_fire).0
}

/// [`village`], and the crates' shared mesh.
fn village_and_crate(with_fire: bool) -> (App, Handle<Mesh>) {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin::default(),
        bevy::mesh::MeshPlugin,
        TransformPlugin,
    ))
    .insert_resource(TimeUpdateStrategy::FixedTimesteps(1));
    if with_fire {
        app.add_plugins(MeshFirePlugin::default());
    }
    let mut add = |mesh: bevy_mesh_fire_plugin::mesh_fire::TriangleMesh| {
        app.world_mut()
            .resource_mut::<Assets<Mesh>>()
            .add(to_bevy_mesh(&mesh))
    };
    let crate_mesh = add(shapes::cube(6));
    let balls: Vec<Handle<Mesh>> = (0..4)
        .map(|k| {
            let mut ball = shapes::icosphere(2);
            ball.positions
                .iter_mut()
                .for_each(|p| *p *= 0.4 + 0.05 * k as f32);
            add(ball)
        })
        .collect();
    let large = add(shapes::icosphere(6));
    for k in 0..1000 {
        let mesh = if k % 50 < 49 {
            crate_mesh.clone()
        } else {
            balls[(k / 50) % 4].clone()
        };
        let at = Vec3::new(1.5 * (k % 32) as f32, 0.0, 1.5 * (k / 32) as f32);
        let mut e = app
            .world_mut()
            .spawn((Mesh3d(mesh), Transform::from_translation(at)));
        if with_fire {
            e.insert(Flammable::default());
        }
    }
    let mut e = app
        .world_mut()
        .spawn((Mesh3d(large), Transform::from_xyz(-20.0, 0.0, 0.0)));
    if with_fire {
        e.insert(Flammable::default());
    }
    (app, crate_mesh)
}

/// The system allocator, counting the bytes allocated and not yet freed (for the memory
/// per prop).
struct Counting;

static LIVE_BYTES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

// SAFETY: every call goes to the system allocator unchanged; only a counter is added.
unsafe impl std::alloc::GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        LIVE_BYTES.fetch_add(layout.size(), std::sync::atomic::Ordering::Relaxed);
        // SAFETY: the caller's layout, passed on.
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        LIVE_BYTES.fetch_sub(layout.size(), std::sync::atomic::Ordering::Relaxed);
        // SAFETY: the caller's pointer and layout, passed on.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Bytes allocated and not freed.
fn live_bytes() -> u64 {
    LIVE_BYTES.load(std::sync::atomic::Ordering::Relaxed) as u64
}

/// Updates `app` until `n` fire states are `Ready`.
fn until_ready(app: &mut App, n: usize) -> u32 {
    let mut updates = 0;
    loop {
        app.update();
        updates += 1;
        let world = app.world_mut();
        let mut states = world.query::<&FireState>();
        let ready = states
            .iter(world)
            .filter(|s| *s.status() == SurfaceStatus::Ready)
            .count();
        if ready >= n {
            return updates;
        }
        assert!(updates < 100_000, "only {ready} of {n} surfaces built");
        std::thread::sleep(Duration::from_micros(200));
    }
}

/// What 1,000 more crates on the village's shared crate mesh add to the heap, with
/// the plugin (`Flammable`, surfaces ready) and without: the difference is the fire's data
/// per idle prop.
fn memory_per_prop() {
    let mut added = [0.0f64; 2];
    for (slot, with_fire) in [(0, true), (1, false)] {
        let (mut app, crate_mesh) = village_and_crate(with_fire);
        if with_fire {
            until_ready(&mut app, 1001);
        } else {
            app.update();
        }
        let before = live_bytes();
        for k in 0..1000 {
            let at = Vec3::new(1.5 * (k % 32) as f32, 3.0, 1.5 * (k / 32) as f32);
            let mut e = app
                .world_mut()
                .spawn((Mesh3d(crate_mesh.clone()), Transform::from_translation(at)));
            if with_fire {
                e.insert(Flammable::default());
            }
        }
        if with_fire {
            until_ready(&mut app, 2001);
        } else {
            app.update();
        }
        for _ in 0..10 {
            app.update();
        }
        added[slot] = live_bytes().saturating_sub(before) as f64 / 1000.0;
    }
    println!(
        "memory per idle prop on a shared mesh: {:.1} KB with the plugin, {:.1} KB without: the fire's {:.1} KB",
        added[0] / 1024.0,
        added[1] / 1024.0,
        (added[0] - added[1]) / 1024.0
    );
}

/// The village with 50 crates and the large sphere burning: every update's wall time
/// (mean, median, 99th percentile, slowest) while anything burns (at most 4,000 updates).
fn burning_village() {
    let mut app = village(true);
    until_ready(&mut app, 1001);
    let entities: Vec<Entity> = {
        let world = app.world_mut();
        let mut q = world.query_filtered::<Entity, With<Flammable>>();
        q.iter(world).collect()
    };
    // The large sphere is spawned last; 50 crates spread over the grid.
    let mut lit: Vec<Entity> = entities.iter().step_by(20).take(50).copied().collect();
    lit.extend(entities.last().copied());
    for &e in &lit {
        app.world_mut().trigger(Ignite {
            entity: e,
            at: IgnitionPoint::Vertex(0),
        });
    }
    for _ in 0..64 {
        app.update();
    }
    let burning = |app: &mut App| {
        let world = app.world_mut();
        let mut q = world.query_filtered::<(), With<Burning>>();
        q.iter(world).count()
    };
    let at_start = burning(&mut app);
    // (Only while something burns: the quiet village after is the idle tick above.)
    let mut ticks: Vec<Duration> = Vec::new();
    while ticks.len() < 4000 && burning(&mut app) > 0 {
        let t = Instant::now();
        app.update();
        ticks.push(t.elapsed());
    }
    if ticks.is_empty() {
        return;
    }
    let mean = ticks.iter().sum::<Duration>() / ticks.len() as u32;
    ticks.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!(
        "village with 50 crates and the large sphere lit ({at_start} burning after 1 s), {} updates while any burns: mean {:.3} ms, median {:.3} ms, p99 {:.3} ms, slowest {:.3} ms",
        ticks.len(),
        ms(mean),
        ms(ticks[ticks.len() / 2]),
        ms(ticks[ticks.len() * 99 / 100]),
        ms(ticks[ticks.len() - 1])
    );
}

/// Every surface of the village `Ready` (wall clock from the first update), then one
/// fixed tick with nothing burning, against the same app without the plugin.
fn idle_props(c: &mut Criterion) {
    let mut app = village(true);
    let started = Instant::now();
    let updates = until_ready(&mut app, 1001);
    println!(
        "village: 1,001 surfaces ready {:.3} s after spawning ({updates} updates)",
        started.elapsed().as_secs_f64()
    );
    let mut plain = village(false);
    // (Bevy's multi-threaded executors hand each system to a thread: on a virtual machine
    // that costs far more than idle systems do. Single-threaded, the difference between the
    // two apps is the fire's own work.)
    if std::env::var_os("FIXED_TICK_VILLAGE_SINGLE_THREADED").is_some() {
        for app in [&mut app, &mut plain] {
            let mut schedules = app.world_mut().resource_mut::<Schedules>();
            for (_, schedule) in schedules.iter_mut() {
                schedule.set_executor(SingleThreadedExecutor::new());
            }
        }
    }
    let mut group = c.benchmark_group("plugin");
    group.bench_function("idle_village_1000_props_tick", |b| b.iter(|| app.update()));
    group.bench_function("village_without_the_plugin_tick", |b| {
        b.iter(|| plain.update())
    });
    group.finish();
}

/// The fire's memory per idle prop and the village burning (printed, not criterion
/// benchmarks: they run whatever the filter).
fn village_figures(_: &mut Criterion) {
    memory_per_prop();
    burning_village();
}

criterion_group!(benches, fixed_tick, idle_props, village_figures);
criterion_main!(benches);
