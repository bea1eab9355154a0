//! The plugin as a game meets it, headless (`MinimalPlugins` + assets, meshes, transforms):
//! the plugin's one test binary (`cargo test -p bevy_mesh_fire_plugin`).

use std::time::Duration;

use bevy::asset::RenderAssetUsages;
use bevy::camera::NormalizedRenderTarget;
use bevy::ecs::system::SystemState;
use bevy::mesh::{Indices, PrimitiveTopology, VertexAttributeValues};
use bevy::picking::backend::HitData;
use bevy::picking::events::{Click, Pointer};
use bevy::picking::pointer::{Location, PointerButton, PointerId};
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_mesh_fire_plugin::mesh_fire::{Surface, TraceStop, shapes};
use bevy_mesh_fire_plugin::prelude::*;
use bevy_mesh_fire_plugin::{ColorChannel, FireSaveError, FireSimulations, to_bevy_mesh};

/// Every outgoing event, in order.
#[derive(Resource, Default, Debug)]
struct Log(Vec<(&'static str, Entity)>);

impl Log {
    fn count(&self, kind: &str, entity: Entity) -> usize {
        self.0
            .iter()
            .filter(|(k, e)| *k == kind && *e == entity)
            .count()
    }
}

/// A compute pool of two threads whatever the machine, so that `MoveFlames` runs beside
/// the fronts (and they split the threads) in every test. (The pools are global: every test
/// app asks for the same.)
fn two_compute_threads() -> bevy::app::TaskPoolPlugin {
    let compute = bevy::app::TaskPoolThreadAssignmentPolicy {
        min_threads: 2,
        ..bevy::app::TaskPoolOptions::default().compute
    };
    bevy::app::TaskPoolPlugin {
        task_pool_options: bevy::app::TaskPoolOptions {
            compute,
            ..default()
        },
    }
}

fn app(settings: FireSettings) -> App {
    app_in(FixedUpdate, 64.0, settings)
}

/// The test app with the fire in `schedule` and the game's fixed clock at `hz`: headless,
/// every update exactly one fixed tick (after the first, which only starts the clock), and
/// every outgoing event logged.
fn app_in(
    schedule: impl bevy::ecs::schedule::ScheduleLabel,
    hz: f64,
    settings: FireSettings,
) -> App {
    app_in_pools(schedule, hz, settings, two_compute_threads())
}

/// [`app_in`] with these task pools.
fn app_in_pools(
    schedule: impl bevy::ecs::schedule::ScheduleLabel,
    hz: f64,
    settings: FireSettings,
    pools: bevy::app::TaskPoolPlugin,
) -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins.set(pools),
        AssetPlugin::default(),
        bevy::mesh::MeshPlugin,
        TransformPlugin,
        MeshFirePlugin::new(schedule).with_settings(settings),
    ))
    .insert_resource(Time::<Fixed>::from_hz(hz))
    .insert_resource(TimeUpdateStrategy::FixedTimesteps(1))
    .init_resource::<Log>()
    .add_observer(|e: On<FireStarted>, mut log: ResMut<Log>| log.0.push(("started", e.entity)))
    .add_observer(|e: On<FireJumped>, mut log: ResMut<Log>| log.0.push(("jumped", e.to)))
    .add_observer(|e: On<FullyBurnt>, mut log: ResMut<Log>| log.0.push(("burnt", e.entity)))
    .add_observer(|e: On<FireOut>, mut log: ResMut<Log>| log.0.push(("out", e.entity)));
    app.update();
    app
}

/// Default settings with `edit` applied (the core's fronts and flames settings sit nested
/// in them).
fn settings(edit: impl FnOnce(&mut FireSettings)) -> FireSettings {
    edited(FireSettings::default(), edit)
}

/// `settings` with `edit` applied.
fn edited(mut settings: FireSettings, edit: impl FnOnce(&mut FireSettings)) -> FireSettings {
    edit(&mut settings);
    settings
}

fn half_speed() -> FireSettings {
    settings(|s| {
        s.fronts.speed = 0.5;
        s.flames.threads = 2;
    })
}

fn quick() -> FireSettings {
    settings(|s| {
        s.fronts.speed = 2.0;
        s.flames.threads = 2;
    })
}

fn add_mesh(app: &mut App, mesh: Mesh) -> Handle<Mesh> {
    app.world_mut().resource_mut::<Assets<Mesh>>().add(mesh)
}

fn sphere(app: &mut App, subdivisions: u32) -> Handle<Mesh> {
    add_mesh(app, to_bevy_mesh(&shapes::icosphere(subdivisions)))
}

/// Spawns a flammable entity with `mesh`, lets its surface build (one update), lights it.
fn spawn_lit(app: &mut App, mesh: Handle<Mesh>, at: IgnitionPoint) -> Entity {
    let e = app
        .world_mut()
        .spawn((Mesh3d(mesh), Flammable::default()))
        .id();
    app.update();
    app.world_mut().trigger(Ignite { entity: e, at });
    e
}

fn state(app: &App, e: Entity) -> FireState {
    app.world().get::<FireState>(e).cloned().expect("FireState")
}

fn samples_world(app: &mut App, e: Entity) -> Vec<Vec3> {
    let mut param: SystemState<FireSimulations> = SystemState::new(app.world_mut());
    let mut fires = param.get_mut(app.world_mut()).unwrap();
    fires.sample_world_positions(e).unwrap_or_default()
}

fn ready(app: &mut App, e: Entity) {
    for _ in 0..600 {
        if *state(app, e).status() == SurfaceStatus::Ready {
            return;
        }
        app.update();
        std::thread::sleep(Duration::from_millis(1));
    }
    panic!("surface never built: {:?}", state(app, e).status());
}

#[test]
fn a_lit_sphere_burns_out_with_each_event_once() {
    let mut app = app(FireSettings {
        remote_ignition: false,
        ..quick()
    });
    let mesh = sphere(&mut app, 2);
    let e = app
        .world_mut()
        .spawn((
            Mesh3d(mesh),
            Flammable {
                burn_time: Some(0.3),
                ..default()
            },
        ))
        .id();
    app.update();
    assert!(app.world().get::<Burning>(e).is_none());
    app.world_mut().trigger(Ignite {
        entity: e,
        at: IgnitionPoint::World(Vec3::new(0.0, 1.5, 0.0)),
    });
    let mut last = 0.0;
    let mut saw_burning = false;
    for _ in 0..3000 {
        app.update();
        let s = state(&app, e);
        assert!(s.burnt_fraction() >= last, "burnt fraction went down");
        last = s.burnt_fraction();
        saw_burning |= app.world().get::<Burning>(e).is_some();
        if app.world().resource::<Log>().count("out", e) > 0 {
            break;
        }
    }
    let log = app.world().resource::<Log>();
    assert!(saw_burning);
    assert_eq!(log.count("started", e), 1, "{log:?}");
    assert_eq!(log.count("burnt", e), 1, "{log:?}");
    assert_eq!(log.count("out", e), 1, "{log:?}");
    let order: Vec<_> = log.0.iter().map(|(k, _)| *k).collect();
    assert_eq!(order, ["started", "burnt", "out"]);
    assert!(last > 0.999, "burnt {last}");
    assert!(app.world().get::<Burning>(e).is_none());
    // Nothing more happens afterwards.
    for _ in 0..30 {
        app.update();
    }
    assert_eq!(app.world().resource::<Log>().0.len(), 3);
    // The entity's own mesh copy shows the char.
    let shown = app.world().get::<Mesh3d>(e).unwrap().0.clone();
    let meshes = app.world().resource::<Assets<Mesh>>();
    let Some(VertexAttributeValues::Float32x4(colours)) =
        meshes.get(&shown).unwrap().attribute(Mesh::ATTRIBUTE_COLOR)
    else {
        panic!("no colours");
    };
    assert!(colours.iter().all(|c| c[0] < 0.2), "not charred");
}

#[test]
fn surface_and_world_ignition_agree_and_bad_ignitions_are_no_ops() {
    let mut app = app(edited(quick(), |s| {
        s.flames.emission_rate = 0.0;
    }));
    let core = shapes::icosphere(2);
    let mesh = add_mesh(&mut app, to_bevy_mesh(&core));
    let at = Transform::from_xyz(3.0, 1.0, -2.0)
        .with_rotation(Quat::from_rotation_z(0.7))
        .with_scale(Vec3::splat(2.0));
    let a = app
        .world_mut()
        .spawn((Mesh3d(mesh.clone()), at, Flammable::default()))
        .id();
    let b = app
        .world_mut()
        .spawn((Mesh3d(mesh), at, Flammable::default()))
        .id();
    app.update();
    app.update();
    // A picked point: triangle 37, weights of its corners in index order.
    let (t, w) = (37usize, Vec3::new(0.2, 0.3, 0.5));
    let corner = |k: usize| core.positions[core.indices[3 * t + k] as usize];
    let local = corner(0) * w.x + corner(1) * w.y + corner(2) * w.z;
    let world = at.transform_point(local);
    app.world_mut().trigger(Ignite {
        entity: a,
        at: IgnitionPoint::Surface {
            triangle: t,
            barycentric: w,
        },
    });
    app.world_mut().trigger(Ignite {
        entity: b,
        at: IgnitionPoint::World(world),
    });
    let (pa, pb) = (samples_world(&mut app, a), samples_world(&mut app, b));
    assert_eq!(pa.len(), 8);
    assert_eq!(pa.len(), pb.len());
    for (p, q) in pa.iter().zip(&pb) {
        assert!(p.distance(*q) < 1e-4, "{p} vs {q}");
        assert!(p.distance(world) < 1e-4, "samples start at the point");
    }
    // Not flammable, out of range, off the number line: logged no-ops.
    let plain = app.world_mut().spawn(Transform::default()).id();
    for (entity, at) in [
        (plain, IgnitionPoint::World(Vec3::ZERO)),
        (a, IgnitionPoint::Vertex(1_000_000)),
        (
            a,
            IgnitionPoint::Surface {
                triangle: 99_999,
                barycentric: Vec3::ONE,
            },
        ),
        (
            a,
            IgnitionPoint::Surface {
                triangle: 0,
                barycentric: Vec3::NAN,
            },
        ),
        (a, IgnitionPoint::World(Vec3::INFINITY)),
    ] {
        app.world_mut().trigger(Ignite { entity, at });
    }
    app.update();
    let log = app.world().resource::<Log>();
    assert_eq!(log.count("started", a), 1);
    assert_eq!(log.count("started", plain), 0);
    assert!(app.world().get::<FireState>(plain).is_none());
    // A vertex ignition spreads from that vertex.
    let mesh = add_mesh(&mut app, to_bevy_mesh(&core));
    let c = spawn_lit(&mut app, mesh, IgnitionPoint::Vertex(5));
    let pc = samples_world(&mut app, c);
    assert!(!pc.is_empty());
    assert!(pc.iter().all(|p| p.distance(core.positions[5]) < 1e-4));
}

/// Two boxes, the second `gap` beyond the first along +x, wind blowing across.
fn jump(gap: f32) -> (bool, Log) {
    let (jumped, log, _) = jump_in(app(jump_settings()), gap, false);
    (jumped, log)
}

fn jump_settings() -> FireSettings {
    edited(quick(), |s| {
        s.fronts.speed = 1.0;
        s.grid_resolution = 32;
    })
}

/// [`jump`] in `app`; also returns what the game saw each tick, reading every fire through
/// [`FireSimulations`] after each tick when `read`.
fn jump_in(mut app: App, gap: f32, read: bool) -> (bool, Log, Vec<(FireState, FireState, usize)>) {
    app.insert_resource(Wind {
        velocity: Vec3::new(1.5, 0.3, 0.0),
        turbulence: None,
    });
    let cube = to_bevy_mesh(&shapes::cube(6));
    let mesh = add_mesh(&mut app, cube);
    let a = app
        .world_mut()
        .spawn((Mesh3d(mesh.clone()), Flammable::default()))
        .id();
    let b = app
        .world_mut()
        .spawn((
            Mesh3d(mesh),
            Transform::from_xyz(1.0 + gap, 0.0, 0.0)
                .with_rotation(Quat::from_rotation_y(std::f32::consts::FRAC_PI_2)),
            Flammable::default(),
        ))
        .id();
    app.update();
    app.update();
    app.world_mut().trigger(Ignite {
        entity: a,
        at: IgnitionPoint::World(Vec3::new(0.0, 0.5, 0.0)),
    });
    let mut seen = Vec::new();
    for _ in 0..(3 * 64) {
        app.update();
        if read {
            let mut param: SystemState<FireSimulations> = SystemState::new(app.world_mut());
            let mut fires = param.get_mut(app.world_mut()).unwrap();
            assert_eq!(fires.iter().count(), 2);
        }
        let particles = app.world().resource::<FireFlames>().particles().len();
        // After every run, the target's state counts each front flames lit on it (in the
        // run they started, not the next).
        let started = app.world().resource::<Log>().count("started", b);
        assert_eq!(state(&app, b).front_count() as usize, started);
        seen.push((state(&app, a), state(&app, b), particles));
    }
    let log = std::mem::take(&mut *app.world_mut().resource_mut::<Log>());
    let jumped = log.count("jumped", b) > 0;
    assert_eq!(jumped, log.count("started", b) > 0, "{log:?}");
    (jumped, log, seen)
}

#[test]
fn fire_jumps_to_a_close_box_and_not_a_far_one() {
    let (near, log) = jump(0.3);
    assert!(near, "no jump at 0.3: {log:?}");
    let (far, log) = jump(4.0);
    assert!(!far, "jumped 4 units: {log:?}");
}

#[test]
fn fronts_follow_a_moving_entity() {
    let mut app = app(quick());
    // The debug view draws through gizmos when they are there.
    app.add_plugins(bevy::gizmos::GizmoPlugin);
    // (What `App::run` does once every plugin is in: the fire's gizmo group joins there.)
    app.finish();
    app.cleanup();
    let mut store = app.world_mut().resource_mut::<GizmoConfigStore>();
    store.config_mut::<FireGizmos>().1.draw_fronts = true;
    let mesh = sphere(&mut app, 3);
    let e = spawn_lit(&mut app, mesh, IgnitionPoint::World(Vec3::Y));
    for _ in 0..20 {
        app.update();
    }
    let centre = Vec3::new(5.0, -1.0, 2.0);
    *app.world_mut().get_mut::<Transform>(e).unwrap() =
        Transform::from_translation(centre).with_rotation(Quat::from_rotation_x(1.0));
    for _ in 0..20 {
        app.update();
    }
    let samples = samples_world(&mut app, e);
    assert!(samples.len() >= 8);
    for p in samples {
        assert!(
            (p.distance(centre) - 1.0).abs() < 0.03,
            "{p} is off the moved sphere"
        );
    }
}

#[test]
fn despawn_remove_and_mesh_changes_mid_burn() {
    let mut app = app(quick());
    let spawn = |app: &mut App| {
        let mesh = sphere(app, 2);
        let e = app
            .world_mut()
            .spawn((Mesh3d(mesh.clone()), Flammable::default()))
            .id();
        app.update();
        app.world_mut().trigger(Ignite {
            entity: e,
            at: IgnitionPoint::Vertex(0),
        });
        for _ in 0..15 {
            app.update();
        }
        assert!(app.world().get::<Burning>(e).is_some());
        (e, mesh)
    };
    // Despawned while burning: its particles fly on, nothing breaks.
    let (gone, _) = spawn(&mut app);
    app.world_mut().despawn(gone);
    for _ in 0..30 {
        app.update();
    }
    // Flammable removed: the fire state goes with it.
    let (plain, _) = spawn(&mut app);
    app.world_mut().entity_mut(plain).remove::<Flammable>();
    app.update();
    assert!(app.world().get::<Burning>(plain).is_none());
    assert!(app.world().get::<FireState>(plain).is_none());
    assert!(samples_world(&mut app, plain).is_empty());
    // Flammable again, on a mesh unchanged for many frames (so only the `On<Add, Flammable>`
    // observer sees it): a new surface, and it lights again.
    app.world_mut()
        .entity_mut(plain)
        .insert(Flammable::default());
    ready(&mut app, plain);
    app.world_mut().trigger(Ignite {
        entity: plain,
        at: IgnitionPoint::Vertex(0),
    });
    app.update();
    assert!(app.world().get::<Burning>(plain).is_some());
    app.world_mut().despawn(plain);
    // The source asset changed: rebuilt from it, the fire starts over.
    let (edited, source) = spawn(&mut app);
    if let Some(VertexAttributeValues::Float32x3(p)) = app
        .world_mut()
        .resource_mut::<Assets<Mesh>>()
        .get_mut(&source)
        .unwrap()
        .attribute_mut(Mesh::ATTRIBUTE_POSITION)
    {
        p.iter_mut()
            .for_each(|v| *v = (Vec3::from_array(*v) * 2.0).to_array());
    }
    app.update();
    app.update();
    ready(&mut app, edited);
    // Its charred copy is dropped: the edited mesh shows, until it burns again.
    assert_eq!(app.world().get::<Mesh3d>(edited).unwrap().0, source);
    let s = state(&app, edited);
    assert_eq!(*s.status(), SurfaceStatus::Ready);
    assert_eq!(s.burnt_fraction(), 0.0);
    let mut param: SystemState<FireSimulations> = SystemState::new(app.world_mut());
    let radius = {
        let mut fires = param.get_mut(app.world_mut()).unwrap();
        let (sim, _) = fires.get(edited).unwrap();
        assert!(sim.time() < 0.2, "not rebuilt: {}", sim.time());
        sim.surface().bounds()[1].x
    };
    assert!((radius - 2.0).abs() < 1e-3, "{radius}");
    // Another mesh swapped in: rebuilt from that one.
    let (swapped, _) = spawn(&mut app);
    let cube = add_mesh(&mut app, to_bevy_mesh(&shapes::cube(3)));
    app.world_mut()
        .entity_mut(swapped)
        .insert(Mesh3d(cube.clone()));
    app.update();
    ready(&mut app, swapped);
    let faces = {
        let mut fires = param.get_mut(app.world_mut()).unwrap();
        fires.get(swapped).unwrap().0.surface().face_count()
    };
    assert_eq!(faces, 6 * 3 * 3 * 2);
    // The game's mesh until it burns; its own copy (charring) from then on.
    assert_eq!(app.world().get::<Mesh3d>(swapped).unwrap().0, cube);
    app.world_mut().trigger(Ignite {
        entity: swapped,
        at: IgnitionPoint::Vertex(0),
    });
    for _ in 0..30 {
        app.update();
    }
    assert_ne!(
        app.world().get::<Mesh3d>(swapped).unwrap().0,
        cube,
        "own copy"
    );
}

#[derive(Resource, Default)]
struct Seen {
    before: Vec<f32>,
    after: Vec<f32>,
}

#[test]
fn systems_after_mark_burnt_see_this_ticks_burn() {
    let mut app = app(quick());
    app.init_resource::<Seen>().add_systems(
        FixedUpdate,
        (
            (|q: Query<&FireState>, mut seen: ResMut<Seen>| {
                seen.before.extend(q.iter().map(FireState::burnt_fraction));
            })
            .after(FireStepSystems::AdvanceFronts)
            .before(FireStepSystems::MarkBurnt),
            (|q: Query<&FireState>, mut seen: ResMut<Seen>| {
                seen.after.extend(q.iter().map(FireState::burnt_fraction));
            })
            .after(FireStepSystems::MarkBurnt),
        ),
    );
    let mesh = sphere(&mut app, 4);
    let e = spawn_lit(&mut app, mesh, IgnitionPoint::Vertex(3));
    let mut grew = 0;
    for _ in 0..40 {
        app.update();
        let now = state(&app, e).burnt_fraction();
        let seen = app.world().resource::<Seen>();
        assert_eq!(*seen.after.last().unwrap(), now);
        grew += usize::from(*seen.before.last().unwrap() < now);
    }
    assert!(grew > 10, "the burn grew in only {grew} ticks");
}

#[derive(Resource, Default)]
struct MotionSeen {
    /// Between `MoveFlames` and `EmitFlames`: (in motion, particles moved, particles).
    between: Vec<(bool, usize, usize)>,
    /// After `SimulateFlames`: in motion.
    after: Vec<bool>,
    /// The flames' thread count between `MoveFlames` and `EmitFlames`, and after
    /// `SimulateFlames`.
    threads: Vec<usize>,
    threads_after: Vec<usize>,
}

#[test]
fn flame_motion_starts_in_move_flames_and_ends_in_simulate_flames() {
    let mut app = app(quick());
    app.init_resource::<MotionSeen>().add_systems(
        FixedUpdate,
        (
            (|mut flames: ResMut<FireFlames>, mut seen: ResMut<MotionSeen>| {
                let f = flames.flames_mut();
                let entry = (f.is_moving(), f.moved_particles(), f.particles().len());
                seen.between.push(entry);
                // (Ticks with nothing burning skip the fire stages: no settings applied.)
                if !f.particles().is_empty() {
                    seen.threads.push(f.settings().threads);
                }
            })
            .after(FireStepSystems::MoveFlames)
            .before(FireStepSystems::EmitFlames),
            (|mut flames: ResMut<FireFlames>, mut seen: ResMut<MotionSeen>| {
                let moving = flames.flames_mut().is_moving();
                seen.after.push(moving);
                if !flames.particles().is_empty() {
                    seen.threads_after
                        .push(flames.flames_mut().settings().threads);
                }
            })
            .after(FireStepSystems::SimulateFlames),
        ),
    );
    let mesh = sphere(&mut app, 4);
    spawn_lit(&mut app, mesh, IgnitionPoint::Vertex(3));
    for _ in 0..60 {
        app.update();
    }
    let seen = app.world().resource::<MotionSeen>();
    let with_particles: Vec<_> = seen.between.iter().filter(|s| s.2 > 0).collect();
    assert!(with_particles.len() > 30, "{:?}", seen.between);
    // The old particles are in motion between the stages (some or all of them moved)…
    assert!(
        with_particles
            .iter()
            .all(|&&(moving, moved, n)| moving && moved <= n),
        "{:?}",
        seen.between
    );
    // …and the step is over after SimulateFlames.
    assert!(seen.after.iter().all(|&moving| !moving));
    // Beside the fronts, on a pool of two, the flames take one thread (the fronts the
    // other); after them, both flame threads again.
    assert!(seen.threads.iter().all(|&t| t == 1), "{:?}", seen.threads);
    assert!(
        seen.threads_after.iter().all(|&t| t == 2),
        "{:?}",
        seen.threads_after
    );
}

/// A flammable unit sphere at the origin and a flammable `cells`-cube box `x` along +x.
fn sphere_and_box(app: &mut App, cells: u32, x: f32) -> (Entity, Entity) {
    let a = sphere(app, 2);
    let b = add_mesh(app, to_bevy_mesh(&shapes::cube(cells)));
    let ea = app
        .world_mut()
        .spawn((Mesh3d(a), Flammable::default()))
        .id();
    let eb = app
        .world_mut()
        .spawn((
            Mesh3d(b),
            Transform::from_xyz(x, 0.0, 0.0),
            Flammable::default(),
        ))
        .id();
    (ea, eb)
}

fn scripted_run(threads: usize) -> Vec<(FireState, usize)> {
    let mut app = app(edited(quick(), |s| {
        s.fronts.speed = 1.0;
        s.flames.threads = threads;
        s.front_threads = threads;
    }));
    app.insert_resource(Wind {
        velocity: Vec3::new(0.5, 0.0, 0.2),
        turbulence: Some(WindTurbulence {
            resolution: 8,
            time_resolution: 4,
            ..default()
        }),
    });
    let (ea, eb) = sphere_and_box(&mut app, 5, 1.6);
    app.world_mut()
        .spawn((WindVortex::default(), Transform::from_xyz(0.5, 0.0, 0.0)));
    app.update();
    app.world_mut().trigger(Ignite {
        entity: ea,
        at: IgnitionPoint::World(Vec3::new(1.0, 0.2, 0.0)),
    });
    let mut out = Vec::new();
    for k in 0..150 {
        if k == 100 {
            app.world_mut().trigger(Extinguish {
                center: Vec3::new(1.0, 0.0, 0.0),
                radius: 0.3,
            });
        }
        app.update();
        let particles = app.world().resource::<FireFlames>().particles().len();
        out.push((state(&app, ea), particles));
        out.push((state(&app, eb), particles));
    }
    out
}

/// Ticks a lit sphere with fronts stepping at most every `max_front_step`; returns the fire
/// time and burnt fraction after each tick.
fn stepped_burn(max_front_step: Duration, ticks: usize) -> Vec<(f32, f32)> {
    let mut app = app(edited(quick(), |s| {
        s.fronts.speed = 0.25;
        s.flames.emission_rate = 0.0;
        s.max_front_step = max_front_step;
        s.remote_ignition = false;
    }));
    let mesh = sphere(&mut app, 3);
    let e = spawn_lit(&mut app, mesh, IgnitionPoint::World(Vec3::Y));
    (0..ticks)
        .map(|_| {
            app.update();
            let s = state(&app, e);
            (s.time(), s.burnt_fraction())
        })
        .collect()
}

#[test]
fn slow_fronts_step_every_few_ticks_by_exactly_the_ticks_gathered() {
    let tick = 1.0 / 64.0;
    // Speed 0.25 on this sphere allows steps of about 0.2 s: capped at 1/8 s.
    let eighths = stepped_burn(Duration::from_secs_f64(1.0 / 8.0), 192);
    let every = stepped_burn(Duration::ZERO, 192);
    let changes: Vec<usize> = (1..eighths.len())
        .filter(|&k| eighths[k].0 != eighths[k - 1].0)
        .collect();
    assert!(changes.len() >= 18, "{changes:?}");
    for pair in changes.windows(2) {
        assert_eq!(
            pair[1] - pair[0],
            8,
            "a front step every 8 ticks: {changes:?}"
        );
        let (before, after) = (eighths[pair[1] - 1].0, eighths[pair[1]].0);
        assert_eq!(after - before, 8.0 * tick, "by exactly 8 ticks");
    }
    // Stepping every tick: the clock moves every tick, and both fires keep the same time.
    assert!((1..every.len()).all(|k| every[k].0 - every[k - 1].0 == tick));
    let last = changes[changes.len() - 1];
    assert_eq!(eighths[last].0, every[last].0, "both fires keep in time");
    // The coarser steps burn the same ground (the core's accuracy rule holds at them).
    let (coarse, fine) = (eighths[last].1, every[last].1);
    assert!(fine > 0.05, "it spread: {fine}");
    assert!((coarse - fine).abs() <= 0.05 * fine, "{coarse} vs {fine}");
}

#[test]
fn the_same_run_twice_gives_the_same_fire() {
    let (first, second) = (scripted_run(2), scripted_run(2));
    assert!(first.last().unwrap().1 > 0, "flames flew");
    assert_eq!(first, second);
    // The flames' and fronts' thread counts do not change the result either.
    assert_eq!(first, scripted_run(1));
}

#[test]
fn a_large_mesh_builds_off_thread_and_queued_ignitions_apply() {
    let mut app = app(FireSettings {
        async_build_triangles: 1000,
        ..quick()
    });
    let mesh = sphere(&mut app, 4); // 5,120 triangles
    let e = app
        .world_mut()
        .spawn((Mesh3d(mesh), Flammable::default()))
        .id();
    // Lit before the surface exists: queued.
    app.world_mut().trigger(Ignite {
        entity: e,
        at: IgnitionPoint::World(Vec3::Y),
    });
    app.update();
    assert_eq!(*state(&app, e).status(), SurfaceStatus::Building);
    ready(&mut app, e);
    app.update();
    app.update();
    assert_eq!(app.world().resource::<Log>().count("started", e), 1);
    assert!(app.world().get::<Burning>(e).is_some());
}

#[test]
fn an_entity_spawned_and_lit_in_one_frame_lights_where_it_is() {
    let mut app = app(quick());
    let mesh = sphere(&mut app, 3);
    let centre = Vec3::new(4.0, 2.0, -3.0);
    let e = app
        .world_mut()
        .spawn((
            Mesh3d(mesh),
            Transform::from_translation(centre),
            Flammable::default(),
        ))
        .id();
    // Before any update: no GlobalTransform has been computed yet.
    let hit = centre + Vec3::Y;
    app.world_mut().trigger(Ignite {
        entity: e,
        at: IgnitionPoint::World(hit),
    });
    app.update();
    let samples = samples_world(&mut app, e);
    assert!(!samples.is_empty());
    for p in samples {
        assert!(p.distance(hit) < 0.1, "{p} is not near {hit}");
    }
}

#[test]
fn meshes_that_cannot_burn_fail_with_a_reason() {
    let mut app = app(quick());
    let mut nan = to_bevy_mesh(&shapes::icosphere(1));
    if let Some(VertexAttributeValues::Float32x3(p)) = nan.attribute_mut(Mesh::ATTRIBUTE_POSITION) {
        p[3] = [f32::NAN, 0.0, 0.0];
    }
    let lines = Mesh::new(PrimitiveTopology::LineList, RenderAssetUsages::default())
        .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, vec![[0.0f32; 3], [1.0, 0.0, 0.0]]);
    let mut render_only = to_bevy_mesh(&shapes::icosphere(1));
    render_only.asset_usage = RenderAssetUsages::RENDER_WORLD;
    let bad_indices =
        to_bevy_mesh(&shapes::icosphere(1)).with_inserted_indices(Indices::U32(vec![0, 1, 9999]));
    let mut entities = Vec::new();
    for mesh in [nan, lines, render_only, bad_indices] {
        let h = add_mesh(&mut app, mesh);
        entities.push(
            app.world_mut()
                .spawn((Mesh3d(h), Flammable::default()))
                .id(),
        );
    }
    app.update();
    for &e in &entities {
        let s = state(&app, e);
        let SurfaceStatus::Failed(reason) = s.status() else {
            panic!("{e}: {:?}", s.status());
        };
        assert!(!reason.is_empty());
        app.world_mut().trigger(Ignite {
            entity: e,
            at: IgnitionPoint::World(Vec3::ZERO),
        });
    }
    app.update();
    assert!(app.world().resource::<Log>().0.is_empty());
}

#[test]
fn every_kind_of_broken_bevy_mesh_fails_cleanly() {
    let mut app = app(quick());
    let base = || to_bevy_mesh(&shapes::icosphere(1));
    let tri = |positions: Vec<[f32; 3]>| {
        Mesh::new(
            PrimitiveTopology::TriangleList,
            RenderAssetUsages::default(),
        )
        .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
    };
    let meshes: Vec<(&str, Mesh)> = vec![
        (
            "no positions",
            Mesh::new(
                PrimitiveTopology::TriangleList,
                RenderAssetUsages::default(),
            ),
        ),
        ("empty", tri(Vec::new())),
        (
            "two vertices, unindexed",
            tri(vec![[0.0; 3], [1.0, 0.0, 0.0]]),
        ),
        (
            "index count not a multiple of 3",
            base().with_inserted_indices(Indices::U32(vec![0, 1, 2, 3])),
        ),
        (
            "u16 index out of range",
            base().with_inserted_indices(Indices::U16(vec![0, 1, 60_000])),
        ),
        ("all degenerate", tri(vec![[1.0, 2.0, 3.0]; 6])),
        (
            "infinite coordinate",
            tri(vec![[0.0; 3], [f32::INFINITY, 0.0, 0.0], [0.0, 1.0, 0.0]]),
        ),
        (
            "triangle strip",
            Mesh::new(
                PrimitiveTopology::TriangleStrip,
                RenderAssetUsages::default(),
            )
            .with_inserted_attribute(
                Mesh::ATTRIBUTE_POSITION,
                vec![[0.0f32; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            ),
        ),
    ];
    let mut entities = Vec::new();
    for (name, mesh) in meshes {
        let h = add_mesh(&mut app, mesh);
        entities.push((
            name,
            app.world_mut()
                .spawn((Mesh3d(h), Flammable::default()))
                .id(),
        ));
    }
    // Fuel that the mesh cannot supply fails too (no such attribute, no colours).
    for fuel in [
        Fuel::Attribute("Vertex_Fuel".into()),
        Fuel::VertexColor(ColorChannel::Green),
    ] {
        let h = add_mesh(&mut app, base());
        let e = app
            .world_mut()
            .spawn((Mesh3d(h), Flammable { fuel, ..default() }))
            .id();
        entities.push(("missing fuel source", e));
    }
    // Negative fuel from a function.
    let h = add_mesh(&mut app, base());
    let e = app
        .world_mut()
        .spawn((
            Mesh3d(h),
            Flammable {
                fuel: Fuel::Function(bevy_mesh_fire_plugin::FuelFn::new(|_| -1.0)),
                ..default()
            },
        ))
        .id();
    entities.push(("negative fuel", e));
    app.update();
    for (name, e) in entities {
        let s = state(&app, e);
        assert!(
            matches!(s.status(), SurfaceStatus::Failed(_)),
            "{name}: {:?}",
            s.status()
        );
    }
    // The app goes on.
    for _ in 0..5 {
        app.update();
    }
}

#[test]
fn fuel_from_vertex_colours_limits_the_burn() {
    let mut app = app(edited(quick(), |s| {
        s.flames.emission_rate = 0.0;
    }));
    let core = shapes::icosphere(3);
    let colours: Vec<[f32; 4]> = core
        .positions
        .iter()
        .map(|p| {
            if p.y > 0.0 {
                [1.0; 4]
            } else {
                [0.0, 1.0, 1.0, 1.0]
            }
        })
        .collect();
    let mesh = to_bevy_mesh(&core).with_inserted_attribute(Mesh::ATTRIBUTE_COLOR, colours);
    let mesh = add_mesh(&mut app, mesh);
    let e = app
        .world_mut()
        .spawn((
            Mesh3d(mesh),
            Flammable {
                fuel: Fuel::VertexColor(ColorChannel::Red),
                ..default()
            },
        ))
        .id();
    app.update();
    app.world_mut().trigger(Ignite {
        entity: e,
        at: IgnitionPoint::World(Vec3::Y),
    });
    for _ in 0..400 {
        app.update();
    }
    let s = state(&app, e);
    assert_eq!(s.live_samples(), 0);
    assert!(
        s.burnt_fraction() > 0.4 && s.burnt_fraction() < 0.6,
        "{}",
        s.burnt_fraction()
    );
    // Every vertex with fuel burnt: that is all of it.
    assert_eq!(app.world().resource::<Log>().count("burnt", e), 1);
}

#[test]
fn clicking_an_ignite_on_click_entity_lights_it_and_extinguish_puts_it_out() {
    let mut app = app(quick());
    let mesh = sphere(&mut app, 2);
    let e = app
        .world_mut()
        .spawn((Mesh3d(mesh), IgniteOnClick::default()))
        .id();
    app.update();
    assert!(app.world().get::<Flammable>(e).is_some(), "required");
    let location = Location {
        target: NormalizedRenderTarget::None {
            width: 1,
            height: 1,
        },
        position: Vec2::ZERO,
    };
    let click = |button| Click {
        button,
        hit: HitData::new(
            Entity::PLACEHOLDER,
            1.0,
            Some(Vec3::new(0.0, 0.0, 1.0)),
            None,
        ),
        duration: Duration::from_millis(50),
        count: 1,
    };
    app.world_mut().trigger(Pointer::new(
        PointerId::Mouse,
        location.clone(),
        click(PointerButton::Secondary),
        e,
    ));
    app.world_mut().flush();
    assert_eq!(app.world().resource::<Log>().count("started", e), 0);
    app.world_mut().trigger(Pointer::new(
        PointerId::Mouse,
        location,
        click(PointerButton::Primary),
        e,
    ));
    // The observer lights it through commands, applied at the next flush.
    app.world_mut().flush();
    assert_eq!(app.world().resource::<Log>().count("started", e), 1);
    let start = samples_world(&mut app, e);
    assert!(start.iter().all(|p| p.distance(Vec3::Z) < 0.1));
    for _ in 0..20 {
        app.update();
    }
    assert!(app.world().get::<Burning>(e).is_some());
    app.world_mut().trigger(Extinguish {
        center: Vec3::ZERO,
        radius: 5.0,
    });
    for _ in 0..400 {
        app.update();
        if app.world().resource::<Log>().count("out", e) > 0 {
            break;
        }
    }
    assert_eq!(app.world().resource::<Log>().count("out", e), 1);
    assert!(state(&app, e).burnt_fraction() < 0.9);
}

/// Centroid x of the burnt ground after a second of fire lit at the centre of a flat grid.
fn burnt_centroid_x(wind: Wind, emitter: Option<(WindSource, Transform)>) -> f32 {
    let mut app = app(edited(quick(), |s| {
        s.fronts.speed = 0.5;
        s.fronts.k_wind = 0.5;
        s.flames.emission_rate = 0.0;
    }));
    app.insert_resource(wind);
    if let Some(emitter) = emitter {
        app.world_mut().spawn(emitter);
    }
    let mesh = add_mesh(&mut app, to_bevy_mesh(&shapes::grid(40, 40, 4.0)));
    let e = spawn_lit(&mut app, mesh, IgnitionPoint::World(Vec3::ZERO));
    for _ in 0..64 {
        app.update();
    }
    let mut param: SystemState<FireSimulations> = SystemState::new(app.world_mut());
    let mut fires = param.get_mut(app.world_mut()).unwrap();
    let (sim, _) = fires.get(e).unwrap();
    let s = sim.surface();
    let burnt: Vec<Vec3> = (0..s.vertex_count() as u32)
        .filter(|&v| sim.arrival_time(v).is_some())
        .filter_map(|v| s.vertex_position(v))
        .collect();
    assert!(burnt.len() > 20, "only {} burnt", burnt.len());
    burnt.iter().map(|p| p.x).sum::<f32>() / burnt.len() as f32
}

#[test]
fn the_wind_resource_and_emitters_push_the_fire_downwind() {
    let calm = burnt_centroid_x(Wind::default(), None);
    assert!(calm.abs() < 0.02, "calm fire drifted to {calm}");
    let breeze = burnt_centroid_x(
        Wind {
            velocity: Vec3::new(2.0, 0.0, 0.0),
            turbulence: None,
        },
        None,
    );
    assert!(breeze > 0.05, "a +x breeze left the centroid at {breeze}");
    // A source to the west blows east over the grid.
    let source = burnt_centroid_x(
        Wind::default(),
        Some((
            WindSource {
                flux: 200.0,
                core_radius: 0.5,
            },
            Transform::from_xyz(-3.0, 0.0, 0.0),
        )),
    );
    assert!(
        source > 0.05,
        "a source to the west left the centroid at {source}"
    );
}

#[test]
/// Every public type is in the type registry although the tests build Bevy without
/// `reflect_auto_register`: the plugin registers its types, so games need not turn it on.
fn public_types_are_registered_for_reflection() {
    let app = app(quick());
    let registry = app.world().resource::<AppTypeRegistry>().read();
    use std::any::TypeId;
    for (name, id) in [
        ("Flammable", TypeId::of::<Flammable>()),
        ("FireState", TypeId::of::<FireState>()),
        ("Burning", TypeId::of::<Burning>()),
        ("FireSettings", TypeId::of::<FireSettings>()),
        ("Wind", TypeId::of::<Wind>()),
        ("WindVortex", TypeId::of::<WindVortex>()),
        ("WindGust", TypeId::of::<WindGust>()),
        ("WindSource", TypeId::of::<WindSource>()),
        ("WindTurbulence", TypeId::of::<WindTurbulence>()),
        ("IgniteOnClick", TypeId::of::<IgniteOnClick>()),
        ("Ignite", TypeId::of::<Ignite>()),
        ("Extinguish", TypeId::of::<Extinguish>()),
        ("FireStarted", TypeId::of::<FireStarted>()),
        ("FireJumped", TypeId::of::<FireJumped>()),
        ("FullyBurnt", TypeId::of::<FullyBurnt>()),
        ("FireOut", TypeId::of::<FireOut>()),
        ("FireFlames", TypeId::of::<FireFlames>()),
        ("FireFront", TypeId::of::<FireFront>()),
        ("FlameEmitter", TypeId::of::<FlameEmitter>()),
        ("Igniter", TypeId::of::<Igniter>()),
        ("FireGizmos", TypeId::of::<FireGizmos>()),
        ("Time<Fire>", TypeId::of::<Time<Fire>>()),
        // Field types come along with the types that hold them.
        ("Fuel", TypeId::of::<Fuel>()),
        ("ColorChannel", TypeId::of::<ColorChannel>()),
        ("SurfaceStatus", TypeId::of::<SurfaceStatus>()),
        ("IgnitionPoint", TypeId::of::<IgnitionPoint>()),
    ] {
        assert!(registry.get(id).is_some(), "{name} is not registered");
    }
}

#[test]
/// The core's settings inside `FireSettings` are reflected field by field, so an inspector
/// or an editor can read and change them by path.
fn nested_core_settings_are_reflected() {
    use bevy::reflect::GetPath;
    let mut settings = FireSettings::default();
    assert_eq!(settings.path::<f32>("fronts.speed").copied(), Ok(0.5));
    *settings.path_mut::<f32>("fronts.speed").unwrap() = 0.25;
    *settings.path_mut::<f32>("flames.emission_rate").unwrap() = 9.0;
    assert_eq!(settings.fronts.speed, 0.25);
    assert_eq!(settings.flames.emission_rate, 9.0);
    // A reflected copy carries them too.
    let copy = settings.reflect_clone().unwrap();
    assert!(
        copy.reflect_ref()
            .as_struct()
            .unwrap()
            .field("fronts")
            .is_some()
    );
    let copy = copy.take::<FireSettings>().unwrap();
    assert_eq!(copy, settings);
}

#[test]
fn facade_reexports_the_core() {
    let torus = shapes::torus(48, 24, 1.0, 0.3);
    let surface = Surface::from_mesh(&torus).unwrap();
    assert!(surface.diagnostics().is_closed());
    // Around the outer equator of a torus: a geodesic by symmetry, back after one turn.
    let start = surface.closest_point(Vec3::new(1.3, 0.0, 0.0)).unwrap();
    let ring = 48.0 * 2.0 * 1.3 * (std::f32::consts::PI / 48.0).sin();
    let trace = surface.trace(start.point, Vec3::Z, ring, None).unwrap();
    assert_eq!(trace.stop, TraceStop::Length);
    let end = surface.position(trace.end).unwrap();
    assert!(
        end.distance(start.position) < 1e-3,
        "{end} vs {}",
        start.position
    );
}

/// A level for save games: a sphere and a box beside it (fire jumps across) in turbulent
/// wind with a vortex. `box_cells` picks the box's mesh.
/// A sphere and a box in gusty, turbulent wind; `background` is
/// [`FireSettings::background_step_samples`].
fn save_level(box_cells: u32, background: Option<u32>) -> (App, Entity, Entity) {
    let mut app = app(edited(quick(), |s| {
        s.fronts.speed = 1.0;
        s.background_step_samples = background;
    }));
    app.insert_resource(Wind {
        velocity: Vec3::new(0.8, 0.0, 0.2),
        turbulence: Some(WindTurbulence {
            resolution: 8,
            time_resolution: 4,
            ..default()
        }),
    });
    let (ea, eb) = sphere_and_box(&mut app, box_cells, 1.5);
    app.world_mut().spawn((
        WindGust {
            speed: 0.7,
            period: 1.3,
            ..default()
        },
        Transform::default().looking_to(Vec3::X, Vec3::Y),
    ));
    app.update();
    (app, ea, eb)
}

/// What the game sees of the fire this tick.
fn observed(app: &App, es: [Entity; 2]) -> (FireState, FireState, usize, bool, bool) {
    (
        state(app, es[0]),
        state(app, es[1]),
        app.world().resource::<FireFlames>().particles().len(),
        app.world().get::<Burning>(es[0]).is_some(),
        app.world().get::<Burning>(es[1]).is_some(),
    )
}

fn burn_colors(app: &App, e: Entity) -> Vec<[f32; 4]> {
    let handle = &app.world().get::<Mesh3d>(e).unwrap().0;
    let mesh = app.world().resource::<Assets<Mesh>>().get(handle).unwrap();
    match mesh.attribute(Mesh::ATTRIBUTE_COLOR) {
        Some(VertexAttributeValues::Float32x4(c)) => c.clone(),
        // (The game's own mesh, shown until the entity has a burn to show.)
        _ => Vec::new(),
    }
}

/// The save level lit on the sphere and run `ticks`, and a save of it.
fn burning_level(ticks: u32, background: Option<u32>) -> (App, Entity, Entity, FireSave) {
    let (mut app, ea, eb) = save_level(5, background);
    app.world_mut().trigger(Ignite {
        entity: ea,
        at: IgnitionPoint::World(Vec3::new(1.0, 0.2, 0.0)),
    });
    for _ in 0..ticks {
        app.update();
    }
    let save = FireSave::capture(app.world_mut());
    (app, ea, eb, save)
}

/// The kinds of event the log holds, in order.
fn event_kinds(app: &App) -> Vec<&'static str> {
    app.world()
        .resource::<Log>()
        .0
        .iter()
        .map(|(k, _)| *k)
        .collect()
}

#[test]
fn a_saved_world_restores_into_a_new_app_and_continues_bit_identically() {
    saves_restore_and_continue_bit_identically(None);
}

/// The same with every front step in the background, saved while one is away.
#[test]
fn a_save_taken_while_a_front_step_is_away_continues_bit_identically() {
    saves_restore_and_continue_bit_identically(Some(1));
}

fn saves_restore_and_continue_bit_identically(background: Option<u32>) {
    let (mut original, ea, eb, save) = burning_level(70, background);
    assert_eq!(save.entities().count(), 2);
    let bytes = save.to_bytes().unwrap();
    let json = save.to_json().unwrap();
    original.world_mut().resource_mut::<Log>().0.clear();

    // Loaded games: the level spawned again (other entity ids are fine), then the save.
    let mut loaded = Vec::new();
    for encoded in [Ok(bytes), Err(json)] {
        let (mut app, la, lb) = save_level(5, background);
        let save = match &encoded {
            Ok(bytes) => FireSave::from_bytes(bytes).unwrap(),
            Err(json) => FireSave::from_json(json).unwrap(),
        };
        save.restore_mapped(app.world_mut(), |e| {
            (e == ea).then_some(la).or((e == eb).then_some(lb))
        })
        .unwrap();
        assert_eq!(
            observed(&app, [la, lb]),
            observed(&original, [ea, eb]),
            "restored state"
        );
        loaded.push((app, la, lb));
    }
    for tick in 0..150 {
        original.update();
        let expected = observed(&original, [ea, eb]);
        for (app, la, lb) in &mut loaded {
            app.update();
            assert_eq!(observed(app, [*la, *lb]), expected, "tick {tick}");
        }
        if tick == 0 {
            // Burn colours were repainted from the restored state.
            for (app, la, lb) in &loaded {
                assert_eq!(burn_colors(app, *la), burn_colors(&original, ea));
                assert_eq!(burn_colors(app, *lb), burn_colors(&original, eb));
            }
        }
    }
    let end = FireSave::capture(original.world_mut()).to_bytes().unwrap();
    let expected_log = event_kinds(&original);
    assert!(expected_log.contains(&"jumped"), "{expected_log:?}");
    for (app, _, _) in &mut loaded {
        // The same bits (the level spawned the same way gives the same entity ids).
        assert_eq!(FireSave::capture(app.world_mut()).to_bytes().unwrap(), end);
        assert_eq!(
            event_kinds(app),
            expected_log,
            "the same events after loading"
        );
    }
}

#[test]
fn restoring_onto_another_mesh_or_an_unbuilt_entity_is_an_error_that_changes_nothing() {
    let (_original, ea, eb, save) = burning_level(20, None);

    // The box has a finer mesh in this "level".
    let (mut other, oa, ob) = save_level(6, None);
    other.world_mut().trigger(Ignite {
        entity: ob,
        at: IgnitionPoint::World(Vec3::new(2.0, 0.0, 0.0)),
    });
    other.update();
    let before = FireSave::capture(other.world_mut());
    let err = save
        .restore_mapped(other.world_mut(), |e| {
            (e == ea).then_some(oa).or((e == eb).then_some(ob))
        })
        .unwrap_err();
    assert!(
        matches!(
            err,
            FireSaveError::Restore {
                entity,
                error: bevy_mesh_fire_plugin::mesh_fire::RestoreError::DifferentSurface { .. }
            } if entity == ob
        ),
        "{err}"
    );
    assert_eq!(
        FireSave::capture(other.world_mut()),
        before,
        "nothing changed"
    );

    // An entity that is not flammable (or not built yet).
    let plain = other.world_mut().spawn(Transform::default()).id();
    let err = save
        .restore_mapped(other.world_mut(), |e| (e == ea).then_some(plain))
        .unwrap_err();
    assert_eq!(err, FireSaveError::NotReady(plain));
    assert!(FireSave::from_bytes(b"not a save").is_err());
    assert!(FireSave::from_json("{}").is_err());
}

/// Everything a long game can grow: meshes, particles, per-entity counters.
fn footprint(app: &mut App) -> (usize, usize, usize) {
    let meshes = app.world().resource::<Assets<Mesh>>().len();
    let particles = app.world().resource::<FireFlames>().particles().len();
    let save = FireSave::capture(app.world_mut());
    (meshes, particles, save.entities().count())
}

#[test]
fn a_long_game_stays_bounded_and_finite() {
    let mut app = app(edited(quick(), |s| {
        s.flames.capacity = 4000;
    }));
    app.insert_resource(Wind {
        velocity: Vec3::new(0.6, 0.1, 0.0),
        turbulence: Some(WindTurbulence {
            resolution: 8,
            time_resolution: 4,
            ..default()
        }),
    });
    let ball = sphere(&mut app, 2);
    let crate_mesh = add_mesh(&mut app, to_bevy_mesh(&shapes::cube(4)));
    let spawn = |app: &mut App, mesh: &Handle<Mesh>, x: f32| {
        app.world_mut()
            .spawn((
                Mesh3d(mesh.clone()),
                Transform::from_xyz(x, 0.0, 0.0),
                Flammable {
                    burn_time: Some(0.5),
                    ..default()
                },
            ))
            .id()
    };
    let mut entities = vec![
        spawn(&mut app, &ball, 0.0),
        spawn(&mut app, &crate_mesh, 1.4),
        spawn(&mut app, &ball, -1.4),
    ];
    app.update();
    let mut peak = (0, 0, 0);
    let mut settled = None;
    for tick in 0..3000u32 {
        match tick % 250 {
            // Relight everything (burnt ground stays burnt: rebuild one entity's mesh so
            // there is always fresh fuel).
            0 => {
                let k = (tick / 250) as usize % entities.len();
                let mesh = if k == 1 { &crate_mesh } else { &ball };
                app.world_mut()
                    .entity_mut(entities[k])
                    .insert(Mesh3d(mesh.clone()));
                for &e in &entities {
                    app.world_mut().trigger(Ignite {
                        entity: e,
                        at: IgnitionPoint::Vertex(tick % 7),
                    });
                }
            }
            60 => app.world_mut().trigger(Extinguish {
                center: Vec3::new(0.3, 0.5, 0.0),
                radius: 0.6,
            }),
            // Despawn a burning entity and spawn a new one in its place.
            120 => {
                let k = (tick / 250) as usize % entities.len();
                app.world_mut().despawn(entities[k]);
                let (mesh, x) = if k == 1 {
                    (&crate_mesh, 1.4)
                } else {
                    (&ball, -1.4 + 1.4 * k as f32)
                };
                entities[k] = spawn(&mut app, mesh, x);
            }
            // Quick-save and quick-load mid-fire.
            180 => {
                let bytes = FireSave::capture(app.world_mut()).to_bytes().unwrap();
                FireSave::from_bytes(&bytes)
                    .unwrap()
                    .restore(app.world_mut())
                    .unwrap();
            }
            _ => {}
        }
        // Move one entity around.
        let t = tick as f32 * 0.01;
        if let Some(mut at) = app.world_mut().get_mut::<Transform>(entities[0]) {
            at.translation = Vec3::new(0.2 * t.sin(), 0.0, 0.2 * t.cos());
            at.rotation = Quat::from_rotation_y(t);
        }
        app.update();
        let flames = app.world().resource::<FireFlames>().particles();
        assert!(
            flames.position.iter().all(|p| p.is_finite()) && flames.len() <= 4000,
            "tick {tick}"
        );
        for &e in &entities {
            if let Some(s) = app.world().get::<FireState>(e) {
                assert!(s.burnt_fraction().is_finite() && s.time().is_finite());
            }
        }
        let now = footprint(&mut app);
        if tick == 1500 {
            settled = Some(peak);
        }
        peak = (peak.0.max(now.0), peak.1.max(now.1), peak.2.max(now.2));
    }
    // Nothing grows in the second half of the game: meshes are freed with their bodies.
    assert_eq!(settled, Some(peak), "footprint kept growing");
    assert!(peak.2 <= entities.len(), "{peak:?}");
    assert!(peak.1 > 100, "flames flew: {peak:?}");
    let started = app
        .world()
        .resource::<Log>()
        .0
        .iter()
        .filter(|(k, _)| *k == "started")
        .count();
    assert!(started >= 12, "fires lit: {started}");
    let index_bodies = FireSave::capture(app.world_mut()).entities().count();
    assert_eq!(index_bodies, entities.len());
}

/// Every vertex's arrival time on `e` (`None` while unburnt).
fn arrivals(app: &mut App, e: Entity) -> Vec<Option<f32>> {
    let mut param: SystemState<FireSimulations> = SystemState::new(app.world_mut());
    let mut fires = param.get_mut(app.world_mut()).unwrap();
    let (sim, _) = fires.get(e).unwrap();
    (0..sim.surface().vertex_count() as u32)
        .map(|v| sim.arrival_time(v))
        .collect()
}

fn fire_clock(app: &App) -> Duration {
    app.world().resource::<Time<Fire>>().elapsed()
}

/// The plugin leaves the game's fixed rate alone (a physics engine at 50 Hz or 120 Hz
/// keeps it), runs in the schedule it is given, and the burn after 3 s of game time is the
/// same at both rates within the accuracy rule (a few percent of the distance, at most an
/// edge).
#[test]
fn the_fire_runs_at_the_games_rate_and_burns_alike_at_50_and_120_hz() {
    let settings = half_speed();
    let mut runs = Vec::new();
    for (hz, in_post_update) in [(50.0, false), (120.0, true)] {
        let mut app = if in_post_update {
            app_in(FixedPostUpdate, hz, settings.clone())
        } else {
            app_in(FixedUpdate, hz, settings.clone())
        };
        let mesh = sphere(&mut app, 3);
        let e = spawn_lit(&mut app, mesh, IgnitionPoint::Vertex(0));
        let clock = fire_clock(&app);
        for _ in 0..(3.0 * hz) as usize {
            app.update();
        }
        let timestep = app.world().resource::<Time<Fixed>>().timestep();
        assert_eq!(
            timestep,
            Duration::from_secs_f64(1.0 / hz),
            "the game's rate"
        );
        let ran = (fire_clock(&app) - clock).as_secs_f64();
        assert!(
            (ran - 3.0).abs() < 1e-6,
            "{hz} Hz: the fire clock ran {ran} s"
        );
        runs.push((arrivals(&mut app, e), state(&app, e).burnt_fraction()));
    }
    assert!(
        runs[0].1 > 0.3 && runs[0].1 < 0.9,
        "partly burnt after 3 s: {}",
        runs[0].1
    );
    assert_burns_alike(&runs[0], &runs[1], "at 50 Hz and at 120 Hz");
}

/// Two burns of the same sphere (arrival times, burnt fraction) agree within the accuracy
/// rule: burnt fractions within 3%, arrival times within an edge's travel (icosphere(3):
/// edges about 0.15 long, 0.3 s at speed 0.5).
fn assert_burns_alike(a: &(Vec<Option<f32>>, f32), b: &(Vec<Option<f32>>, f32), what: &str) {
    assert!((a.1 - b.1).abs() < 0.03, "burnt {} and {} {what}", a.1, b.1);
    let worst =
        a.0.iter()
            .zip(&b.0)
            .filter_map(|(a, b)| Some((a.as_ref()? - b.as_ref()?).abs()))
            .fold(0.0f32, f32::max);
    assert!(
        worst < 0.3,
        "arrival times differ by up to {worst} s {what}"
    );
}

/// Pausing the fire clock freezes fronts and flames (and the fire clock); unpausing lets
/// them go on. The game's own clocks run on meanwhile.
#[test]
fn pausing_the_fire_clock_freezes_fronts_and_flames() {
    pausing_freezes(quick(), false);
}

/// The same with the front steps in the background, reading the fire while it is paused
/// (a step away is waited for, not landed, and does not wait for runs that do not come).
#[test]
fn pausing_the_fire_clock_freezes_background_front_steps() {
    pausing_freezes(
        FireSettings {
            background_step_samples: Some(1),
            ..quick()
        },
        true,
    );
}

fn pausing_freezes(settings: FireSettings, read: bool) {
    let mut app = app(settings);
    let mesh = sphere(&mut app, 3);
    let e = spawn_lit(&mut app, mesh, IgnitionPoint::Vertex(0));
    for _ in 0..20 {
        app.update();
    }
    let particles = |app: &App| {
        app.world()
            .resource::<FireFlames>()
            .particles()
            .position
            .clone()
    };
    assert!(!particles(&app).is_empty(), "flames rise");
    app.world_mut().resource_mut::<Time<Fire>>().pause();
    app.update();
    let (before, flames, clock) = (state(&app, e), particles(&app), fire_clock(&app));
    let fixed = app.world().resource::<Time<Fixed>>().elapsed();
    for _ in 0..30 {
        app.update();
        if read {
            let mut param: SystemState<FireSimulations> = SystemState::new(app.world_mut());
            let mut fires = param.get_mut(app.world_mut()).unwrap();
            assert!(fires.get(e).unwrap().0.live_samples() > 0);
        }
    }
    assert_eq!(state(&app, e), before);
    assert_eq!(particles(&app), flames);
    assert_eq!(fire_clock(&app), clock);
    assert!(app.world().resource::<Time<Fixed>>().elapsed() > fixed);
    app.world_mut().resource_mut::<Time<Fire>>().unpause();
    for _ in 0..10 {
        app.update();
    }
    assert!(fire_clock(&app) > clock);
    assert!(state(&app, e).burnt_fraction() > before.burnt_fraction());
    assert_ne!(particles(&app), flames);
}

/// A fire clock at twice the speed burns in half the game time what one at normal speed
/// burns; negative and NaN speeds are ignored.
#[test]
fn a_fire_clock_at_twice_the_speed_burns_twice_as_fast() {
    let settings = half_speed();
    let mut burnt = Vec::new();
    for (speed, updates) in [(1.0, 160), (2.0, 80)] {
        let mut app = app(settings.clone());
        {
            let mut fire = app.world_mut().resource_mut::<Time<Fire>>();
            fire.set_relative_speed(speed);
            fire.set_relative_speed(-1.0);
            fire.set_relative_speed(f64::NAN);
            assert_eq!(fire.relative_speed(), speed);
        }
        let mesh = sphere(&mut app, 3);
        let e = spawn_lit(&mut app, mesh, IgnitionPoint::Vertex(0));
        let clock = fire_clock(&app);
        for _ in 0..updates {
            app.update();
        }
        // 160 ticks of 1/64 s: 2.5 s of fire time either way.
        assert_eq!(fire_clock(&app) - clock, Duration::from_secs_f64(2.5));
        burnt.push(state(&app, e).burnt_fraction());
    }
    assert!(burnt[0] > 0.2, "{burnt:?}");
    assert!((burnt[0] - burnt[1]).abs() < 0.03, "{burnt:?}");
}

/// A fire in `Update` follows the frame times, and a frame longer than the fronts' spacing
/// allows is split into substeps: the burn matches one in `FixedUpdate`.
#[test]
fn a_fire_in_update_substeps_long_frames() {
    let settings = half_speed();
    let mut runs = Vec::new();
    for long_frames in [false, true] {
        let mut app = if long_frames {
            let mut app = app_in(Update, 64.0, settings.clone());
            // Frames of 0.25 s: longer than the fronts' step on this sphere allows.
            app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
                250,
            )));
            app.world_mut()
                .resource_mut::<Time<Virtual>>()
                .set_max_delta(Duration::from_secs(1));
            app
        } else {
            app_in(FixedUpdate, 64.0, settings.clone())
        };
        let mesh = sphere(&mut app, 3);
        let e = spawn_lit(&mut app, mesh, IgnitionPoint::Vertex(0));
        let clock = fire_clock(&app);
        while (fire_clock(&app) - clock).as_secs_f64() < 2.5 - 1e-9 {
            app.update();
            // Every front step within the core's accuracy rule, however long the frame.
            let mut param: SystemState<FireSimulations> = SystemState::new(app.world_mut());
            let mut fires = param.get_mut(app.world_mut()).unwrap();
            let (sim, _) = fires.get(e).unwrap();
            assert!(
                sim.dt() <= sim.spacing_dt() * (1.0 + 1e-6),
                "{} > {}",
                sim.dt(),
                sim.spacing_dt()
            );
        }
        runs.push((arrivals(&mut app, e), state(&app, e).burnt_fraction()));
    }
    assert_burns_alike(&runs[0], &runs[1], "in fixed ticks and in long frames");
}

/// A village of props: entities on one mesh share one surface and closest-point grid and
/// show the game's mesh (no copy) until they burn; the fire systems leave idle ones alone
/// (their fire clocks stand), and an idle prop woken later is on time: ground wetted while
/// it was idle dries when its time comes.
#[test]
fn props_share_surfaces_and_idle_ones_are_left_alone() {
    let mut app = app(FireSettings {
        wet_time: 0.5,
        ..quick()
    });
    let crate_mesh = add_mesh(&mut app, to_bevy_mesh(&shapes::cube(3)));
    let ball = sphere(&mut app, 2);
    let props: Vec<Entity> = (0..120)
        .map(|k| {
            let mesh = if k % 10 == 9 {
                ball.clone()
            } else {
                crate_mesh.clone()
            };
            let at = Vec3::new(3.0 * (k % 12) as f32, 0.0, 3.0 * (k / 12) as f32);
            app.world_mut()
                .spawn((
                    Mesh3d(mesh),
                    Transform::from_translation(at),
                    Flammable::default(),
                ))
                .id()
        })
        .collect();
    app.update();
    for &e in &props {
        assert_eq!(*state(&app, e).status(), SurfaceStatus::Ready);
    }
    let meshes_before = app.world().resource::<Assets<Mesh>>().len();
    let surface_of = |app: &mut App, e: Entity| {
        let mut param: SystemState<FireSimulations> = SystemState::new(app.world_mut());
        let mut fires = param.get_mut(app.world_mut()).unwrap();
        std::sync::Arc::clone(fires.get(e).unwrap().0.surface())
    };
    let (a, b, c) = (
        surface_of(&mut app, props[0]),
        surface_of(&mut app, props[1]),
        surface_of(&mut app, props[9]),
    );
    assert!(std::sync::Arc::ptr_eq(&a, &b), "one surface per mesh");
    assert!(!std::sync::Arc::ptr_eq(&a, &c));
    // One prop burns; the others stay idle: untouched, sharing the game's meshes.
    let (lit, idle, wet, soaked) = (props[0], props[50], props[51], props[52]);
    app.world_mut().trigger(Ignite {
        entity: lit,
        at: IgnitionPoint::Vertex(0),
    });
    app.world_mut().trigger(Extinguish {
        center: Vec3::new(9.0, 0.0, 12.0),
        radius: 1.5,
    });
    for _ in 0..64 {
        app.update();
    }
    assert!(state(&app, lit).burnt_fraction() > 0.0);
    {
        let mut param: SystemState<FireSimulations> = SystemState::new(app.world_mut());
        let mut fires = param.get_mut(app.world_mut()).unwrap();
        assert_eq!(
            fires.get(idle).unwrap().0.steps(),
            0,
            "an idle prop is not stepped"
        );
    }
    assert_eq!(app.world().get::<Mesh3d>(idle).unwrap().0, crate_mesh);
    assert_eq!(
        app.world().resource::<Assets<Mesh>>().len(),
        meshes_before + 1,
        "one copy: the lit prop's"
    );
    // `wet` (at x = 9, z = 12) was wetted for 0.5 s, a second ago: it lights. `soaked` is
    // wetted now for 0.5 s: it does not.
    assert_eq!(
        app.world().get::<Transform>(wet).unwrap().translation,
        Vec3::new(9.0, 0.0, 12.0)
    );
    let soaked_at = app.world().get::<Transform>(soaked).unwrap().translation;
    app.world_mut().trigger(Extinguish {
        center: soaked_at,
        radius: 1.5,
    });
    app.world_mut().resource_mut::<Log>().0.clear();
    for e in [wet, soaked] {
        app.world_mut().trigger(Ignite {
            entity: e,
            at: IgnitionPoint::Vertex(0),
        });
    }
    app.update();
    let log = app.world().resource::<Log>();
    assert_eq!(log.count("started", wet), 1, "{log:?}");
    assert_eq!(log.count("started", soaked), 0, "{log:?}");
}

/// Lighting a burning entity again and again (a spell every tick) does not hold its fronts
/// back: they step on time, by the fire time gathered.
#[test]
fn relighting_every_tick_keeps_the_fronts_on_time() {
    // Slow: its fronts step every 8 ticks (1/8 s).
    let mut app = app(edited(quick(), |s| {
        s.fronts.speed = 0.1;
    }));
    let mesh = sphere(&mut app, 3);
    let e = spawn_lit(&mut app, mesh, IgnitionPoint::Vertex(0));
    let start = fire_clock(&app);
    for k in 0..64u32 {
        app.world_mut().trigger(Ignite {
            entity: e,
            at: IgnitionPoint::Vertex(10 * k + 5),
        });
        app.update();
    }
    let ran = (fire_clock(&app) - start).as_secs_f32();
    let time = state(&app, e).time();
    let step = FireSettings::default().max_front_step.as_secs_f32();
    assert!(
        time > ran - step - 0.05,
        "fronts at {time} s after {ran} s of fire time"
    );
}

/// One entity's own broken settings fail it alone: another entity on the same mesh builds
/// (the mesh's shared surface is not marked broken), while a broken mesh fails them all.
#[test]
fn a_broken_entity_does_not_fail_its_mesh() {
    let mut app = app(quick());
    let mesh = sphere(&mut app, 2);
    let broken = app
        .world_mut()
        .spawn((
            Mesh3d(mesh.clone()),
            Flammable {
                speed: Some(0.0),
                ..default()
            },
        ))
        .id();
    app.update();
    assert!(matches!(
        state(&app, broken).status(),
        SurfaceStatus::Failed(_)
    ));
    let fine = app
        .world_mut()
        .spawn((Mesh3d(mesh), Flammable::default()))
        .id();
    app.update();
    assert_eq!(*state(&app, fine).status(), SurfaceStatus::Ready);
    // A line list cannot burn: every entity on it says so.
    let lines = add_mesh(
        &mut app,
        Mesh::new(PrimitiveTopology::LineList, RenderAssetUsages::default())
            .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, vec![[0.0f32; 3]; 4]),
    );
    let both: Vec<Entity> = (0..2)
        .map(|_| {
            app.world_mut()
                .spawn((Mesh3d(lines.clone()), Flammable::default()))
                .id()
        })
        .collect();
    app.update();
    for e in both {
        assert!(matches!(state(&app, e).status(), SurfaceStatus::Failed(_)));
    }
}

/// A game's marker on every front (the fronts-as-entities test).
#[derive(Component)]
struct Crackle;

#[derive(Resource, Default)]
struct StartedFronts(Vec<Entity>);

#[test]
fn fronts_are_child_entities_that_games_can_tag_and_that_despawn_with_their_front() {
    let mut app = app(edited(quick(), |s| {
        s.flames.emission_rate = 0.0;
        s.remote_ignition = false;
    }));
    app.init_resource::<StartedFronts>()
        .add_observer(|e: On<FireStarted>, mut fronts: ResMut<StartedFronts>| {
            fronts.0.push(e.front);
        })
        .add_systems(
            Update,
            |new: Query<Entity, Added<FireFront>>, mut commands: Commands| {
                for front in &new {
                    commands.entity(front).insert(Crackle);
                }
            },
        );
    let plane = add_mesh(
        &mut app,
        to_bevy_mesh(&shapes::heightfield(40, 40, 4.0, |_, _| 0.0)),
    );
    let ground = app
        .world_mut()
        .spawn((
            Mesh3d(plane),
            Flammable::default(),
            Transform::from_xyz(10.0, 0.0, 0.0),
        ))
        .id();
    app.update();
    for x in [-1.0, 1.0] {
        app.world_mut().trigger(Ignite {
            entity: ground,
            at: IgnitionPoint::World(Vec3::new(10.0 + x, 0.0, 0.0)),
        });
    }
    for _ in 0..8 {
        app.update();
    }
    let started = app.world().resource::<StartedFronts>().0.clone();
    assert_eq!(started.len(), 2);
    for (&front, x) in started.iter().zip([-1.0, 1.0]) {
        let world = app.world();
        let info = world
            .get::<FireFront>(front)
            .expect("a live front's entity");
        assert!(world.get::<Crackle>(front).is_some(), "the game's tag");
        assert_eq!(
            world.get::<ChildOf>(front).map(ChildOf::parent),
            Some(ground)
        );
        assert!(!info.remote() && info.live_samples() > 0, "{info:?}");
        // A circle around its ignition point, in world space (the plane sits at x = 10).
        let c = info.centroid();
        assert!(c.distance(Vec3::new(10.0 + x, 0.0, 0.0)) < 0.05, "{info:?}");
        let (lo, hi) = info.bounds();
        let r = 0.5 * (hi.x - lo.x);
        assert!(
            r > 0.05 && (info.length() - std::f32::consts::TAU * r).abs() < 0.1 * info.length(),
            "{info:?}"
        );
        // Its transform is at the centroid.
        let at = world.get::<GlobalTransform>(front).unwrap().translation();
        assert!(at.distance(c) < 1e-3, "{at} vs {c}");
    }
    // The two fronts merge and run off the plane's edges: both die, and so do their entities.
    for _ in 0..2000 {
        app.update();
        if started.iter().all(|&f| app.world().get_entity(f).is_err()) {
            break;
        }
    }
    for &front in &started {
        assert!(
            app.world().get_entity(front).is_err(),
            "a dead front's entity lives on"
        );
    }
    let mut fronts = app.world_mut().query::<&FireFront>();
    assert_eq!(fronts.iter(app.world()).count(), 0);
    assert!(state(&app, ground).burnt_fraction() > 0.99);
}

#[derive(Resource, Default)]
struct IgnitedBy(Vec<(Option<Entity>, Vec3)>);

/// Burnt vertices of `e`, world space.
fn burnt_world(app: &mut App, e: Entity) -> Vec<Vec3> {
    let mut param: SystemState<FireSimulations> = SystemState::new(app.world_mut());
    let mut fires = param.get_mut(app.world_mut()).unwrap();
    let (sim, to_world) = fires.get(e).unwrap();
    (0..sim.surface().vertex_count() as u32)
        .filter(|&v| sim.arrival_time(v).is_some())
        .map(|v| to_world.transform_point3(sim.surface().vertex_position(v).unwrap()))
        .collect()
}

#[test]
fn a_torch_dragged_along_a_log_lights_fronts_along_its_path_and_nowhere_else() {
    let mut app = app(edited(quick(), |s| {
        s.fronts.speed = 0.05;
        s.flames.emission_rate = 0.0;
        s.remote_ignition = false;
    }));
    let log = add_mesh(&mut app, to_bevy_mesh(&shapes::cylinder(48, 24, 0.35, 3.0)));
    let log = app
        .world_mut()
        .spawn((
            Mesh3d(log),
            Flammable::default(),
            // Its axis along x, from -1.5 to 1.5 (the mesh runs up y from 0 to 3); its top
            // at y = 0.35.
            Transform::from_xyz(1.5, 0.0, 0.0)
                .with_rotation(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2)),
        ))
        .id();
    app.update();
    ready(&mut app, log);
    app.init_resource::<IgnitedBy>().add_observer(
        |e: On<FireStarted>, torches: Query<&GlobalTransform>, mut by: ResMut<IgnitedBy>| {
            let at = e
                .igniter
                .and_then(|t| torches.get(t).ok())
                .map(|g| g.translation());
            by.0.push((e.igniter, at.unwrap_or(Vec3::NAN)));
        },
    );
    let torch = app
        .world_mut()
        .spawn((Igniter::new(0.15), Transform::from_xyz(-1.0, 0.45, 0.0)))
        .id();
    // Held still: one front.
    for _ in 0..10 {
        app.update();
    }
    assert_eq!(app.world().resource::<IgnitedBy>().0.len(), 1);
    // Dragged to x = 1 over two seconds.
    let ticks = 128;
    for k in 1..=ticks {
        let x = -1.0 + 2.0 * k as f32 / ticks as f32;
        app.world_mut()
            .get_mut::<Transform>(torch)
            .unwrap()
            .translation
            .x = x;
        app.update();
    }
    let by = app.world().resource::<IgnitedBy>().0.clone();
    assert!(by.iter().all(|(i, _)| *i == Some(torch)), "{by:?}");
    // A front every spacing (0.15) along the 2 m path.
    assert!((10..=16).contains(&by.len()), "{} fronts: {by:?}", by.len());
    for w in by.windows(2) {
        assert!(w[1].1.x > w[0].1.x + 0.1, "{by:?}");
    }
    // Nothing burns farther from the path than the fire could spread since (0.05 m/s for
    // ~2.2 s) plus the torch's reach and a spacing.
    let reach = 0.05 * 2.3 + 0.15 + 0.15;
    for p in burnt_world(&mut app, log) {
        let on_path = Vec3::new(p.x.clamp(-1.0, 1.0), 0.35, 0.0);
        assert!(
            p.distance(on_path) < reach,
            "{p} burnt, {} from the path",
            p.distance(on_path)
        );
    }
    // Put out, it lights nothing more.
    app.world_mut().get_mut::<Igniter>(torch).unwrap().active = false;
    app.world_mut()
        .get_mut::<Transform>(torch)
        .unwrap()
        .translation
        .x = -1.3;
    for _ in 0..10 {
        app.update();
    }
    assert_eq!(app.world().resource::<IgnitedBy>().0.len(), by.len());
}

/// Props of one shared mesh light each other: a burning ball lights its neighbour 5 cm
/// away in still air (and so on down the row), with default settings.
#[test]
fn a_burning_prop_lights_its_neighbour_five_centimetres_away() {
    let mut app = app(settings(|s| {
        s.flames.threads = 2;
    }));
    let ball = add_mesh(&mut app, Sphere::new(0.25).mesh().ico(2).unwrap());
    let props: Vec<Entity> = (0..3)
        .map(|k| {
            app.world_mut()
                .spawn((
                    Mesh3d(ball.clone()),
                    Transform::from_xyz(0.55 * k as f32, 0.25, 0.0),
                    Flammable::default(),
                ))
                .id()
        })
        .collect();
    app.update();
    app.world_mut().trigger(Ignite {
        entity: props[0],
        at: IgnitionPoint::World(Vec3::new(-0.25, 0.25, 0.0)),
    });
    let mut caught = [None; 3];
    for tick in 0..(40 * 64) {
        app.update();
        for (k, &p) in props.iter().enumerate() {
            if caught[k].is_none() && app.world().get::<Burning>(p).is_some() {
                caught[k] = Some(tick);
            }
        }
        if caught.iter().all(Option::is_some) {
            break;
        }
    }
    let log = app.world().resource::<Log>();
    assert!(caught[1].is_some(), "the neighbour never caught: {log:?}");
    assert!(log.count("jumped", props[1]) > 0, "{log:?}");
    assert!(caught[2].is_some(), "the third never caught: {caught:?}");
    assert!(caught[1] < caught[2], "{caught:?}");
}

#[derive(Resource, Default)]
struct Messages(Vec<&'static str>);

/// The events the plugin reports reach `MessageReader`s too, once each, in the same order as
/// observers see them.
#[test]
fn reported_events_are_messages_too() {
    let mut app = app(FireSettings {
        remote_ignition: false,
        ..quick()
    });
    app.init_resource::<Messages>().add_systems(
        Update,
        |mut started: MessageReader<FireStarted>,
         mut burnt: MessageReader<FullyBurnt>,
         mut out: MessageReader<FireOut>,
         mut seen: ResMut<Messages>| {
            seen.0.extend(started.read().map(|_| "started"));
            seen.0.extend(burnt.read().map(|_| "burnt"));
            seen.0.extend(out.read().map(|_| "out"));
        },
    );
    let mesh = sphere(&mut app, 2);
    let e = spawn_lit(&mut app, mesh, IgnitionPoint::World(Vec3::Y * 1.5));
    for _ in 0..3000 {
        app.update();
        if app.world().resource::<Log>().count("out", e) > 0 {
            break;
        }
    }
    app.update();
    let observed: Vec<&str> = app
        .world()
        .resource::<Log>()
        .0
        .iter()
        .map(|(k, _)| *k)
        .collect();
    assert_eq!(observed, ["started", "burnt", "out"]);
    assert_eq!(app.world().resource::<Messages>().0, observed);
}

/// [`app`] whose async compute pool (where large surfaces build) has `threads`.
fn app_with_async_threads(settings: FireSettings, threads: usize) -> App {
    let mut pools = two_compute_threads();
    pools.task_pool_options.async_compute = bevy::app::TaskPoolThreadAssignmentPolicy {
        min_threads: threads,
        max_threads: threads,
        ..pools.task_pool_options.async_compute
    };
    app_in_pools(FixedUpdate, 64.0, settings, pools)
}

/// Front steps in the background give the same game whatever the threads they run on,
/// and whether or not the game reads the fires (which finishes steps away) every tick;
/// flames still jump from one box to the other.
#[test]
fn background_front_steps_do_not_depend_on_threads_or_on_reading_them() {
    let settings = |threads| {
        edited(jump_settings(), |s| {
            s.flames.threads = threads;
            s.front_threads = threads;
            s.background_step_samples = Some(1);
        })
    };
    let (jumped, log, first) = jump_in(app_with_async_threads(settings(2), 1), 0.3, false);
    assert!(jumped, "no jump: {log:?}");
    let (_, other_log, second) = jump_in(app_with_async_threads(settings(1), 3), 0.3, true);
    assert_eq!(first, second);
    assert_eq!(log.0, other_log.0);
    // Not the inline game: the background shows each step a step later.
    let (_, _, inline) = jump_in(app(jump_settings()), 0.3, false);
    assert_ne!(first, inline);
}

/// A fire whose front steps run in the background computes exactly what the front stages
/// compute — through an ignition and an extinguisher that wait for a step away — and shows
/// each step one front step later.
#[test]
fn a_background_front_step_computes_what_the_stages_do_and_lands_a_step_later() {
    let run = |background: Option<u32>| {
        let mut app = app(edited(half_speed(), |s| {
            // (Fronts only: emission would differ by the step's delay.)
            s.flames.emission_rate = 0.0;
            s.background_step_samples = background;
        }));
        let mesh = sphere(&mut app, 3);
        let e = spawn_lit(&mut app, mesh, IgnitionPoint::Vertex(0));
        let mut shown = Vec::new();
        let mut states = Vec::new();
        for tick in 0..150 {
            if tick == 60 {
                app.world_mut().trigger(Ignite {
                    entity: e,
                    at: IgnitionPoint::World(Vec3::NEG_Y),
                });
            }
            if tick == 100 {
                app.world_mut().trigger(Extinguish {
                    center: Vec3::new(0.0, -1.0, 0.0),
                    radius: 0.4,
                });
            }
            app.update();
            shown.push(state(&app, e).time());
            let mut param: SystemState<FireSimulations> = SystemState::new(app.world_mut());
            let mut fires = param.get_mut(app.world_mut()).unwrap();
            let (sim, _) = fires.get(e).unwrap();
            let arrivals: Vec<Option<f32>> = (0..sim.surface().vertex_count() as u32)
                .map(|v| sim.arrival_time(v))
                .collect();
            states.push((sim.time(), sim.front_count(), arrivals));
        }
        let started = app.world().resource::<Log>().count("started", e);
        (shown, states, started)
    };
    let (inline_shown, inline, inline_started) = run(None);
    let (background_shown, background, background_started) = run(Some(1));
    assert_eq!(inline_started, 2);
    assert_eq!(background_started, 2, "the ignition while a step was away");
    // Every state the stages reached, the background reached too, bit for bit. (Not the
    // state just after the ignition: in the background it waits for the step away, lands
    // with it and leaves with the next at once, so no reader sees it; the front count
    // tells the two apart. Every state after it is compared.)
    let mut matched = 0;
    for state in &inline {
        if background.iter().any(|b| (b.0, b.1) == (state.0, state.1)) {
            assert!(background.contains(state), "at fire time {}", state.0);
            matched += 1;
        }
    }
    assert!(matched >= 100, "{matched} states in common");
    let after =
        |states: &[(f32, usize, Vec<Option<f32>>)]| states.iter().filter(|s| s.0 > 1.6).count();
    assert!(
        after(&inline) > 0 && after(&background) > 0,
        "compared past the extinguisher"
    );
    // Shown: the background's fire time is the stages' of one step earlier.
    let steps: Vec<f32> = {
        let mut t = inline_shown.clone();
        t.dedup();
        t
    };
    let last = *background_shown.last().unwrap();
    let k = steps
        .iter()
        .position(|&t| t == last)
        .expect("a time the stages showed");
    assert_eq!(
        steps[k + 1],
        *inline_shown.last().unwrap(),
        "one step behind"
    );
}

/// A surface that failed to build is tried again when the game fixes it: when its mesh
/// asset changes, or when the entity gets another mesh (and not every frame in between).
#[test]
fn a_failed_surface_builds_once_its_mesh_is_fixed_or_swapped() {
    let mut app = app(quick());
    let broken = || {
        Mesh::new(PrimitiveTopology::LineList, RenderAssetUsages::default())
            .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, vec![[0.0f32; 3]; 2])
    };
    let (fixed_in_place, swapped) = (add_mesh(&mut app, broken()), add_mesh(&mut app, broken()));
    let a = app
        .world_mut()
        .spawn((Mesh3d(fixed_in_place.clone()), Flammable::default()))
        .id();
    let b = app
        .world_mut()
        .spawn((Mesh3d(swapped), Flammable::default()))
        .id();
    for _ in 0..3 {
        app.update();
    }
    for e in [a, b] {
        assert!(matches!(state(&app, e).status(), SurfaceStatus::Failed(_)));
    }
    // The game repairs one asset and gives the other entity a good mesh.
    *app.world_mut()
        .resource_mut::<Assets<Mesh>>()
        .get_mut(&fixed_in_place)
        .unwrap() = to_bevy_mesh(&shapes::icosphere(2));
    let good = sphere(&mut app, 2);
    app.world_mut().entity_mut(b).insert(Mesh3d(good));
    ready(&mut app, a);
    ready(&mut app, b);
}

/// Two balls 6 m apart, one with the default flames and one with gas flames (blue,
/// short-lived): every particle takes its own emitter's colours and lifetime.
/// Each particle's style is its emitter's; the default emitter's particles are style 0.
#[test]
fn two_flame_emitters_give_particles_of_their_own_colours_and_lifetimes() {
    let mut app = app(quick());
    let mesh = sphere(&mut app, 3);
    let blue = FlameEmitter {
        density: Some(8.0),
        ..FlameEmitter::gas()
    };
    let plain = app
        .world_mut()
        .spawn((
            Mesh3d(mesh.clone()),
            Transform::from_xyz(-3.0, 0.0, 0.0),
            Flammable::default(),
        ))
        .id();
    let torch = app
        .world_mut()
        .spawn((
            Mesh3d(mesh),
            Transform::from_xyz(3.0, 0.0, 0.0),
            Flammable::default(),
            blue,
        ))
        .id();
    // `Flammable` brings a default emitter along.
    assert_eq!(
        app.world().get::<FlameEmitter>(plain),
        Some(&FlameEmitter::default())
    );
    app.update();
    for e in [plain, torch] {
        app.world_mut().trigger(Ignite {
            entity: e,
            at: IgnitionPoint::Vertex(0),
        });
    }
    let (mut oldest, mut seen) = ([0.0f32; 2], [0usize; 2]);
    for _ in 0..150 {
        app.update();
        let flames = app.world().resource::<FireFlames>();
        let p = flames.particles();
        for i in 0..p.len() {
            let side = usize::from(p.position[i].x > 0.0);
            let [r, _, b, _] = flames.particle_color(i).unwrap().to_linear().to_f32_array();
            assert_eq!(
                b > r,
                side == 1,
                "particle {i} of side {side}: red {r}, blue {b}"
            );
            assert_eq!(
                p.style[i] != 0,
                side == 1,
                "particle {i}: style {}",
                p.style[i]
            );
            oldest[side] = oldest[side].max(p.age[i]);
            seen[side] += 1;
        }
    }
    assert!(seen[0] > 1000 && seen[1] > 1000, "{seen:?}");
    // Each particle knows its emitter.
    let origins = app
        .world()
        .resource::<FireFlames>()
        .particles()
        .origin
        .clone();
    let xs: Vec<f32> = app
        .world()
        .resource::<FireFlames>()
        .particles()
        .position
        .iter()
        .map(|p| p.x)
        .collect();
    let mut param: SystemState<FireSimulations> = SystemState::new(app.world_mut());
    let fires = param.get_mut(app.world_mut()).unwrap();
    for (origin, x) in origins.into_iter().zip(xs) {
        let want = if x > 0.0 { torch } else { plain };
        assert_eq!(fires.emitter_of(origin), Some(want));
    }
    assert!(
        oldest[1] <= 0.4 + 0.05,
        "the blue flames live 0.4 s: {oldest:?}"
    );
    assert!(oldest[0] > 1.5, "the default flames live 2.5 s: {oldest:?}");
    // A change to the emitter takes effect on the next particles.
    app.world_mut().get_mut::<FlameEmitter>(torch).unwrap().size = Some(0.1);
    for _ in 0..5 {
        app.update();
    }
    let flames = app.world().resource::<FireFlames>();
    let p = flames.particles();
    assert!((0..p.len()).any(|i| p.position[i].x > 0.0 && p.age[i] < 0.05 && p.size[i] >= 0.1));
}

/// A look that changes again and again (a torch flaring: a new lifetime every 12 ticks, more
/// looks over time than the style table holds) always gets a style of its own: the styles
/// whose particles have died are reused.
#[test]
fn a_flame_look_that_keeps_changing_reuses_the_styles_of_dead_flames() {
    let mut app = app(quick());
    let mesh = sphere(&mut app, 2);
    let e = app
        .world_mut()
        .spawn((
            Mesh3d(mesh),
            Flammable {
                burn_time: Some(60.0),
                ..default()
            },
        ))
        .id();
    app.update();
    app.world_mut().trigger(Ignite {
        entity: e,
        at: IgnitionPoint::Vertex(0),
    });
    let looks = bevy_mesh_fire_plugin::mesh_fire::MAX_FLAME_STYLES + 16;
    for k in 0..looks {
        let lifetime = 0.1 + 0.001 * k as f32;
        app.world_mut().get_mut::<FlameEmitter>(e).unwrap().lifetime = Some(lifetime);
        for _ in 0..12 {
            app.update();
        }
        let flames = app.world().resource::<FireFlames>();
        let core = flames.flames();
        let want = core.settings().cooling_for_lifetime(lifetime);
        let p = flames.particles();
        let young: Vec<usize> = (0..p.len()).filter(|&i| p.age[i] < 0.05).collect();
        assert!(!young.is_empty(), "look {k}: no new flames");
        for i in young {
            let style = core.style(p.style[i]).unwrap();
            assert_eq!(
                style.cooling, want,
                "look {k}: particle {i} in style {}",
                p.style[i]
            );
        }
        assert!(core.styles().len() <= bevy_mesh_fire_plugin::mesh_fire::MAX_FLAME_STYLES);
    }
}

#[test]
fn reset_fire_starts_an_entity_over_on_its_own_mesh() {
    let mut app = app(FireSettings {
        remote_ignition: false,
        ..quick()
    });
    let mesh = sphere(&mut app, 3);
    let e = spawn_lit(&mut app, mesh.clone(), IgnitionPoint::World(Vec3::Y));
    for _ in 0..40 {
        app.update();
    }
    assert!(state(&app, e).burnt_fraction() > 0.0);
    let mut fronts = app.world_mut().query::<&FireFront>();
    assert_eq!(fronts.iter(app.world()).count(), 1);
    // The burn shows on the entity's own copy of the mesh until the reset.
    assert_ne!(app.world().get::<Mesh3d>(e).unwrap().0, mesh);
    app.world_mut().trigger(ResetFire { entity: e });
    app.update();
    let reset = state(&app, e);
    assert_eq!(*reset.status(), SurfaceStatus::Ready);
    assert_eq!((reset.burnt_fraction(), reset.live_samples()), (0.0, 0));
    assert!(app.world().get::<Burning>(e).is_none());
    assert_eq!(app.world().get::<Mesh3d>(e).unwrap().0, mesh);
    assert_eq!(fronts.iter(app.world()).count(), 0);
    // It burns again, from the new point only.
    app.world_mut().trigger(Ignite {
        entity: e,
        at: IgnitionPoint::World(Vec3::NEG_Y),
    });
    for _ in 0..8 {
        app.update();
    }
    assert_eq!(state(&app, e).front_count(), 1);
    let lowest = samples_world(&mut app, e)
        .iter()
        .map(|p| p.y)
        .fold(f32::INFINITY, f32::min);
    let highest = samples_world(&mut app, e)
        .iter()
        .map(|p| p.y)
        .fold(f32::NEG_INFINITY, f32::max);
    assert!(lowest < -0.8 && highest < 0.0, "{lowest} {highest}");
    // An entity that is not built is left alone.
    let unbuilt = app.world_mut().spawn(Flammable::default()).id();
    app.world_mut().trigger(ResetFire { entity: unbuilt });
    app.update();
    assert_eq!(
        *state(&app, unbuilt).status(),
        SurfaceStatus::WaitingForMesh
    );
}

#[test]
fn fire_diagnostics_time_every_stage_of_a_burning_run() {
    use bevy::diagnostic::{DiagnosticsPlugin, DiagnosticsStore};
    use bevy_mesh_fire_plugin::diagnostics::{
        FIRE_STAGE_DIAGNOSTICS, FIRE_STEP_DIAGNOSTIC, FireDiagnosticsPlugin,
    };
    let mut app = app(quick());
    // (Added twice, as a game and the panel may: it times once.)
    app.add_plugins((
        DiagnosticsPlugin,
        FireDiagnosticsPlugin,
        FireDiagnosticsPlugin,
    ));
    app.finish();
    app.cleanup();
    let mesh = sphere(&mut app, 4);
    spawn_lit(&mut app, mesh, IgnitionPoint::World(Vec3::Y));
    for _ in 0..40 {
        app.update();
    }
    let store = app.world().resource::<DiagnosticsStore>();
    let step = store.get(&FIRE_STEP_DIAGNOSTIC).unwrap();
    // One measurement per run of the fire schedule (41 runs), not one per plugin added.
    assert!(
        (20..=41).contains(&step.history_len()),
        "{}",
        step.history_len()
    );
    let latest =
        |path: &bevy::diagnostic::DiagnosticPath| store.get(path).and_then(|d| d.value()).unwrap();
    let paths = FIRE_STAGE_DIAGNOSTICS;
    let stages: Vec<f64> = paths.iter().map(|(_, p)| latest(p)).collect();
    assert!(
        stages.iter().all(|ms| *ms >= 0.0 && ms.is_finite()),
        "{stages:?}"
    );
    let sum: f64 = stages.iter().sum();
    assert!((sum - latest(&FIRE_STEP_DIAGNOSTIC)).abs() < 1e-9);
    // A burning sphere's fronts advance: that stage took time in some run.
    let advance = store.get(&paths[2].1).unwrap();
    assert!(advance.values().any(|ms| *ms > 0.0));
}
