//! Flame particles: remote ignition of overhangs, no self-ignition, burn-out, extinguish,
//! push-out, determinism.

mod common;

use std::sync::Arc;

use common::Backwards;
use glam::Vec3;
use mesh_fire::{
    ClosestPointGrid, CptSettings, FireSim, FireSimSettings, FlameSettings, Flames, IgnitionSite,
    Surface, TriangleMesh, UniformWind, WindSource, shapes,
};

/// Two horizontal unit plates, the upper one `gap` above the lower.
fn plates(gap: f32) -> TriangleMesh {
    let lower = shapes::grid(20, 20, 1.0);
    let mut mesh = lower.clone();
    let base = mesh.positions.len() as u32;
    mesh.positions
        .extend(lower.positions.iter().map(|p| *p + Vec3::Y * gap));
    mesh.indices.extend(lower.indices.iter().map(|i| i + base));
    mesh
}

struct Scene {
    fire: FireSim,
    grid: ClosestPointGrid,
    flames: Flames,
}

fn scene(mesh: &TriangleMesh, fire_settings: FireSimSettings, flames: FlameSettings) -> Scene {
    let surface = Arc::new(Surface::from_mesh(mesh).unwrap());
    let grid = ClosestPointGrid::build(
        &surface,
        CptSettings {
            resolution: 48,
            ..Default::default()
        },
    );
    Scene {
        fire: FireSim::new(surface, fire_settings).unwrap(),
        grid,
        flames: Flames::new(flames),
    }
}

fn run(scene: &mut Scene, wind: &dyn WindSource, seconds: f32) {
    let dt = scene.fire.dt();
    while scene.fire.time() < seconds {
        scene.fire.step();
        scene.flames.step(&mut scene.fire, &scene.grid, wind, dt);
    }
}

#[test]
fn flames_light_an_overhang_but_not_a_distant_one() {
    let wind = UniformWind(Vec3::Y * 1.0);
    for (gap, expect) in [(0.5f32, true), (3.0, false)] {
        let mesh = plates(gap);
        let mut s = scene(&mesh, FireSimSettings::default(), FlameSettings::default());
        s.fire
            .ignite(IgnitionSite::Point(Vec3::new(0.05, 0.0, -0.02)))
            .unwrap();
        run(&mut s, &wind, 2.0);
        let upper_front = (1..s.fire.front_count() as u32).find(|&id| {
            // The first vertex this front burnt lies on the upper plate.
            let surface = s.fire.surface();
            (0..surface.vertex_count() as u32)
                .filter(|&v| s.fire.front_of(v) == Some(id))
                .min_by(|&a, &b| {
                    s.fire
                        .arrival_time(a)
                        .unwrap()
                        .total_cmp(&s.fire.arrival_time(b).unwrap())
                })
                .is_some_and(|v| surface.vertex_position(v).unwrap().y > gap - 1e-4)
        });
        assert_eq!(
            upper_front.is_some(),
            expect,
            "gap {gap}: {:?}",
            s.flames.stats()
        );
        assert!(s.flames.stats().emitted > 0);
        if !expect {
            assert_eq!(s.fire.front_count(), 1, "nothing else ignites");
        }
    }
}

#[test]
fn a_single_fire_on_a_sphere_never_lights_itself() {
    let sphere = shapes::icosphere(3);
    let mut s = scene(
        &sphere,
        FireSimSettings {
            burn_time: 1.0,
            ..Default::default()
        },
        FlameSettings::default(),
    );
    s.fire.ignite(IgnitionSite::Vertex(7)).unwrap();
    let calm = UniformWind(Vec3::ZERO);
    let dt = s.fire.dt();
    let mut max_particles = 0;
    while s.fire.time() < 8.0 {
        s.fire.step();
        s.flames.step(&mut s.fire, &s.grid, &calm, dt);
        max_particles = max_particles.max(s.flames.particles().len());
        // Pushed-out particles never sit inside.
        for &p in &s.flames.particles().position {
            if let Some(sample) = s.grid.sample(p) {
                assert!(
                    sample.distance >= 0.0,
                    "particle inside at {p}: {}",
                    sample.distance
                );
            }
        }
    }
    assert!(max_particles > 100);
    assert_eq!(s.fire.front_count(), 1, "{:?}", s.flames.stats());
    assert_eq!(s.flames.stats().ignitions, 0);
}

#[test]
fn emitters_stop_when_the_ground_burns_out_and_particles_die() {
    let plane = shapes::grid(16, 16, 1.0);
    let mut s = scene(
        &plane,
        FireSimSettings {
            burn_time: 0.3,
            ..Default::default()
        },
        FlameSettings::default(),
    );
    s.fire.ignite(IgnitionSite::Point(Vec3::ZERO)).unwrap();
    let calm = UniformWind(Vec3::ZERO);
    run(&mut s, &calm, 1.0);
    assert!(!s.flames.particles().is_empty());
    run(&mut s, &calm, 6.0);
    assert!(s.fire.burning_vertices().is_empty(), "all ground burnt out");
    assert!(s.flames.particles().is_empty(), "every particle died");
}

#[test]
fn extinguishing_stops_emission_there() {
    let plane = shapes::grid(16, 16, 1.0);
    let mut s = scene(
        &plane,
        FireSimSettings {
            burn_time: 100.0,
            ..Default::default()
        },
        FlameSettings::default(),
    );
    s.fire.ignite(IgnitionSite::Point(Vec3::ZERO)).unwrap();
    let calm = UniformWind(Vec3::ZERO);
    run(&mut s, &calm, 0.5);
    assert!(!s.fire.burning_vertices().is_empty());
    s.fire.extinguish(Vec3::ZERO, 10.0, 100.0);
    s.fire.step();
    let now = s.fire.time();
    assert!(
        s.fire
            .burning_vertices()
            .iter()
            .all(|&v| !s.fire.burn().is_burning(v, now)),
        "nothing burns on wet ground"
    );
    let emitted = s.flames.stats().emitted;
    let dt = s.fire.dt();
    s.flames.step(&mut s.fire, &s.grid, &calm, dt);
    assert_eq!(
        s.flames.stats().emitted,
        emitted,
        "no emission from wet ground"
    );
}

#[test]
fn same_seed_same_flames() {
    let sim = || {
        let mut s = scene(
            &plates(0.5),
            FireSimSettings::default(),
            FlameSettings {
                seed: 4,
                ..Default::default()
            },
        );
        s.fire.ignite(IgnitionSite::Point(Vec3::ZERO)).unwrap();
        run(&mut s, &UniformWind(Vec3::new(0.2, 1.0, 0.0)), 1.0);
        let p = s.flames.particles();
        (
            p.position.clone(),
            p.temperature.clone(),
            s.fire.front_count(),
        )
    };
    assert_eq!(sim(), sim());
}

/// An unlit unit cube (6 subdivisions) and its closest-point grid.
fn unit_cube_fire() -> (FireSim, ClosestPointGrid) {
    let surface = Arc::new(Surface::from_mesh(&shapes::cube(6)).unwrap());
    let grid = ClosestPointGrid::build(
        &surface,
        CptSettings {
            resolution: 32,
            ..Default::default()
        },
    );
    (
        FireSim::new(surface, FireSimSettings::default()).unwrap(),
        grid,
    )
}

#[test]
fn fire_jumps_between_two_boxes_when_close_and_not_when_far() {
    use glam::Affine3A;
    use mesh_fire::FlameTarget;
    for (gap, expect) in [(0.3f32, true), (4.0, false)] {
        let ((mut fire_a, grid_a), (mut fire_b, grid_b)) = (unit_cube_fire(), unit_cube_fire());
        // B sits `gap` beyond A along +x, turned a quarter about y (transforms are rigid).
        let place_a = Affine3A::IDENTITY;
        let place_b = Affine3A::from_rotation_translation(
            glam::Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
            Vec3::new(1.0 + gap, 0.0, 0.0),
        );
        fire_a
            .ignite(IgnitionSite::Point(Vec3::new(0.0, 0.5, 0.0)))
            .unwrap();
        let mut flames = Flames::new(FlameSettings::default());
        let mut jumps = Vec::new();
        let wind = UniformWind(Vec3::new(1.5, 0.3, 0.0));
        let dt = fire_a.dt();
        while fire_a.time() < 3.0 {
            fire_a.step();
            fire_b.step();
            let time = fire_a.time();
            let mut targets = [
                FlameTarget {
                    fire: &mut fire_a,
                    grid: &grid_a,
                    transform: place_a,
                    id: 10,
                },
                FlameTarget {
                    fire: &mut fire_b,
                    grid: &grid_b,
                    transform: place_b,
                    id: 11,
                },
            ];
            flames.step_world(&mut targets, &wind, time, dt);
            jumps.extend(flames.ignited_fronts().iter().map(|i| (i.target, i.origin)));
        }
        let jumped = fire_b.front_count() > 0;
        assert_eq!(jumped, expect, "gap {gap}: {:?}", flames.stats());
        if jumped {
            // B was lit by a flame from A.
            assert!(jumps.contains(&(1, 10)), "{jumps:?}");
            // B's first burnt vertex faces A (world x below B's centre).
            let s = fire_b.surface();
            let first = (0..s.vertex_count() as u32)
                .filter(|&v| fire_b.arrival_time(v).is_some())
                .min_by(|&a, &b| {
                    fire_b
                        .arrival_time(a)
                        .unwrap()
                        .total_cmp(&fire_b.arrival_time(b).unwrap())
                })
                .unwrap();
            let world = place_b.transform_point3(s.vertex_position(first).unwrap());
            assert!(world.x < 1.0 + gap + 0.1, "first burnt at {world}");
        }
    }
}

#[test]
fn thread_count_does_not_change_the_flames() {
    let sim = |threads: usize, pool: Option<Arc<Backwards>>| {
        let mut s = scene(
            &plates(0.5),
            FireSimSettings::default(),
            FlameSettings {
                seed: 9,
                threads,
                ..Default::default()
            },
        );
        if let Some(pool) = pool {
            s.flames.set_job_pool(Some(pool));
        }
        s.fire.ignite(IgnitionSite::Point(Vec3::ZERO)).unwrap();
        run(&mut s, &UniformWind(Vec3::new(0.3, 1.0, 0.0)), 1.5);
        let p = s.flames.particles();
        (
            p.position.clone(),
            p.free.clone(),
            s.fire.front_count(),
            s.flames.stats(),
        )
    };
    let one = sim(1, None);
    assert!(!one.0.is_empty());
    assert_eq!(one, sim(2, None));
    assert_eq!(one, sim(3, None));
    // Nor does a host's pool, whatever order it runs the chunks in.
    let pool = Arc::new(Backwards::default());
    assert_eq!(one, sim(3, Some(Arc::clone(&pool))));
    assert!(pool.jobs() > 0, "the pool ran them");
}

/// Fuzzing found it (fire_step): an emission probability below f64's resolution made the
/// geometric skip infinite and indexed an empty list. Extreme rates now emit nothing, or
/// at most the pool's capacity.
#[test]
fn extreme_emission_rates_neither_panic_nor_overflow_the_pool() {
    let surface = Arc::new(Surface::from_mesh(&shapes::icosphere(2)).unwrap());
    let grid = ClosestPointGrid::build(&surface, CptSettings::default());
    for (rate, expect_some) in [(1e-30f32, false), (1e-12, false), (f32::MAX, true)] {
        for lit in [false, true] {
            let mut fire = FireSim::new(Arc::clone(&surface), FireSimSettings::default()).unwrap();
            if lit {
                fire.ignite(IgnitionSite::Vertex(0)).unwrap();
            }
            let mut flames = Flames::new(FlameSettings {
                emission_rate: rate,
                capacity: 300,
                ..FlameSettings::default()
            });
            for _ in 0..5 {
                fire.step();
                let dt = fire.dt();
                flames.step(&mut fire, &grid, &UniformWind(Vec3::ZERO), dt);
            }
            assert!(flames.particles().len() <= 300);
            assert_eq!(
                !flames.particles().is_empty(),
                expect_some && lit,
                "rate {rate}, lit {lit}"
            );
        }
    }
}

/// Far particles skip their grid lookups (their clearance says they cannot have reached a
/// surface); that must never change a result: with moving, scaled and resting targets,
/// extinguishes and spawned sparks, the run is bit-identical to one that looks up every
/// particle every step (the benchmarks show the time saved).
#[test]
fn skipping_far_particles_lookups_never_changes_the_flames() {
    use glam::Affine3A;
    use mesh_fire::FlameTarget;
    let run = |skip: bool| {
        let cube = Arc::new(Surface::from_mesh(&shapes::cube(6)).unwrap());
        let grid = ClosestPointGrid::build(&cube, CptSettings::default());
        let mut a = FireSim::new(Arc::clone(&cube), FireSimSettings::default()).unwrap();
        let mut b = FireSim::new(Arc::clone(&cube), FireSimSettings::default()).unwrap();
        a.ignite(IgnitionSite::Point(Vec3::new(0.0, 0.5, 0.0)))
            .unwrap();
        let mut flames = Flames::new(FlameSettings {
            emission_rate: 30.0,
            seed: 4,
            threads: 2,
            ..FlameSettings::default()
        });
        flames.set_lookup_skipping(skip);
        let wind = UniformWind(Vec3::new(1.2, 0.4, 0.0));
        let dt = a.dt();
        let mut trace = Vec::new();
        for step in 0..900u32 {
            a.step();
            b.step();
            // B rests, then slides towards A, then rests again (scaled by 1.5).
            let x = 2.8 - 0.002 * step.clamp(300, 600).saturating_sub(300) as f32;
            let place_b = Affine3A::from_scale_rotation_translation(
                Vec3::splat(1.5),
                glam::Quat::from_rotation_y(0.3),
                Vec3::new(x, 0.2, 0.0),
            );
            let time = a.time();
            let mut targets = [
                FlameTarget {
                    fire: &mut a,
                    grid: &grid,
                    transform: Affine3A::IDENTITY,
                    id: 1,
                },
                FlameTarget {
                    fire: &mut b,
                    grid: &grid,
                    transform: place_b,
                    id: 2,
                },
            ];
            flames.step_world(&mut targets, &wind, time, dt);
            if step % 200 == 100 {
                flames.extinguish(Vec3::new(0.5, 1.0, 0.0), 0.4);
                flames.spawn(Vec3::new(1.0, 0.6, 0.0), Vec3::X);
            }
            let p = flames.particles();
            trace.push((
                bits(&p.position),
                bits(&p.velocity),
                p.free.clone(),
                flames.stats(),
                b.front_count(),
            ));
        }
        trace
    };
    let looked = run(false);
    let skipped = run(true);
    let most = looked.iter().map(|t| t.0.len()).max().unwrap();
    assert!(most > 1000, "a real cloud: {most}");
    assert!(looked.last().unwrap().4 > 0, "the moving cube caught fire");
    assert_eq!(looked.len(), skipped.len());
    for (k, (l, s)) in looked.iter().zip(&skipped).enumerate() {
        assert_eq!(l, s, "step {k}");
    }
}

/// Particles still in their birth region skip lookups too (bounded by how far they are from
/// leaving it): a fire under a sphere keeps a cloud slowly leaving the birth band, and
/// every step (positions, birth state) matches a run that looks up every particle.
#[test]
fn skipping_lookups_in_the_birth_region_keeps_every_birth() {
    let sphere = Arc::new(Surface::from_mesh(&shapes::icosphere(4)).unwrap());
    let grid = ClosestPointGrid::build(&sphere, CptSettings::default());
    let run = |skip: bool| {
        let mut fire = FireSim::new(Arc::clone(&sphere), FireSimSettings::default()).unwrap();
        fire.ignite(IgnitionSite::Point(Vec3::new(0.3, -1.0, 0.1)))
            .unwrap();
        let mut flames = Flames::new(FlameSettings {
            emission_rate: 20.0,
            buoyancy: 0.6,
            diffusion: 0.02,
            seed: 9,
            ..FlameSettings::default()
        });
        flames.set_lookup_skipping(skip);
        let wind = UniformWind(Vec3::new(0.15, 0.0, 0.05));
        let mut trace = Vec::new();
        let (mut most_free, mut most_unborn) = (0, 0);
        let dt = fire.dt();
        for _ in 0..300 {
            fire.step();
            flames.step(&mut fire, &grid, &wind, dt);
            let p = flames.particles();
            let free = p.free.iter().filter(|&&f| f).count();
            most_free = most_free.max(free);
            most_unborn = most_unborn.max(p.len() - free);
            trace.push((bits(&p.position), p.free.clone()));
        }
        (trace, most_free, most_unborn)
    };
    let (looked, free, unborn) = run(false);
    let (skipped, ..) = run(true);
    assert!(
        free > 300 && unborn > 300,
        "both kinds: {free} free, {unborn} unborn"
    );
    assert_eq!(looked.len(), skipped.len());
    for (k, (l, s)) in looked.iter().zip(&skipped).enumerate() {
        assert_eq!(l, s, "step {k}");
    }
}

/// Two cubes 0.3 apart (the second turned), fire on the first: the state a split motion
/// step is checked on. `split`: move the old particles before the fronts step, emit, then
/// finish; otherwise emit and simulate. `save_at`: a step at which the flames are saved
/// between the two motion parts and the run goes on with a system restored from the save.
fn two_cube_flames(split: bool, threads: usize, save_at: Option<u32>) -> (Flames, [FireSim; 2]) {
    use glam::{Affine3A, Quat};
    use mesh_fire::{FlameTarget, PlacedGrid};
    let ((mut fire_a, grid_a), (mut fire_b, grid_b)) = (unit_cube_fire(), unit_cube_fire());
    let place = [
        Affine3A::IDENTITY,
        Affine3A::from_rotation_translation(
            Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
            Vec3::new(1.3, 0.0, 0.0),
        ),
    ];
    fire_a
        .ignite(IgnitionSite::Point(Vec3::new(0.0, 0.5, 0.0)))
        .unwrap();
    let mut flames = Flames::new(FlameSettings {
        threads,
        seed: 5,
        ..Default::default()
    });
    let wind = UniformWind(Vec3::new(1.5, 0.3, 0.0));
    let dt = fire_a.dt();
    let mut step = 0u32;
    while fire_a.time() < 2.5 {
        step += 1;
        let time = fire_a.time() + dt;
        let placed = [
            PlacedGrid {
                grid: &grid_a,
                transform: place[0],
                id: 10,
            },
            PlacedGrid {
                grid: &grid_b,
                transform: place[1],
                id: 11,
            },
        ];
        if split {
            if threads == 3 {
                // In two parts, the rest left to `finish_motion`.
                let n = flames.particles().len();
                flames.move_first_particles(&placed, &wind, time, dt, n / 3);
                assert!(flames.moved_particles() <= n / 3);
                flames.move_first_particles(&placed, &wind, time, dt, n * 3 / 5);
            } else {
                flames.move_particles(&placed, &wind, time, dt);
            }
            assert!(flames.is_moving());
            if save_at == Some(step) {
                let saved = flames.snapshot();
                flames = Flames::from_snapshot(&saved).unwrap();
                assert_eq!(flames.snapshot(), saved);
            }
        }
        fire_a.step();
        fire_b.step();
        // A gameplay spark now and then, between the motion parts.
        if step.is_multiple_of(7) {
            flames.spawn(Vec3::new(0.6, 0.2, 0.1), Vec3::new(1.0, 0.5, 0.0));
        }
        let mut targets = [
            FlameTarget {
                fire: &mut fire_a,
                grid: &grid_a,
                transform: place[0],
                id: 10,
            },
            FlameTarget {
                fire: &mut fire_b,
                grid: &grid_b,
                transform: place[1],
                id: 11,
            },
        ];
        flames.emit(&targets, dt);
        if split {
            let placed = [targets[0].placed(), targets[1].placed()];
            flames.finish_motion(&placed, &wind, time, dt);
        } else {
            flames.simulate(&targets, &wind, time, dt);
        }
        assert!(!flames.is_moving());
        flames.ignite_touched(&mut targets);
    }
    (flames, [fire_a, fire_b])
}

#[test]
fn moving_old_particles_before_emission_changes_nothing() {
    let reference = two_cube_flames(false, 1, None);
    assert!(reference.1[1].front_count() > 0, "the fire must jump");
    assert!(reference.0.stats().ignitions > 0);
    for (threads, save_at) in [(1, None), (3, None), (2, Some(40)), (3, Some(41))] {
        let split = two_cube_flames(true, threads, save_at);
        let case = format!("{threads} threads, saved at {save_at:?}");
        // (Compared whole but reported briefly: the pools are large.)
        assert!(
            split.0.particles() == reference.0.particles(),
            "particles differ: {case}"
        );
        assert_eq!(split.0.stats(), reference.0.stats(), "{case}");
        for (a, b) in split.1.iter().zip(&reference.1) {
            assert!(a.snapshot() == b.snapshot(), "fires differ: {case}");
        }
    }
}

#[test]
fn extinguishing_between_the_motion_parts_removes_the_particles_there() {
    use glam::Affine3A;
    use mesh_fire::PlacedGrid;
    let mut s = scene(
        &plates(0.5),
        FireSimSettings::default(),
        FlameSettings::default(),
    );
    s.fire.ignite(IgnitionSite::Point(Vec3::ZERO)).unwrap();
    let wind = UniformWind(Vec3::ZERO);
    run(&mut s, &wind, 1.0);
    let dt = s.fire.dt();
    let placed = [PlacedGrid {
        grid: &s.grid,
        transform: Affine3A::IDENTITY,
        id: 0,
    }];
    let time = s.fire.time();
    s.flames.move_particles(&placed, &wind, time, dt);
    let before = s.flames.particles().len();
    assert!(before > 100);
    let (center, radius) = (Vec3::new(0.0, 0.1, 0.0), 0.3);
    let near = |f: &Flames| {
        f.particles()
            .position
            .iter()
            .filter(|p| p.distance(center) <= radius)
            .count()
    };
    let inside = near(&s.flames);
    assert!(inside > 0);
    assert_eq!(s.flames.extinguish(center, radius), inside);
    assert_eq!(near(&s.flames), 0);
    assert!(s.flames.is_moving());
    // A spark after it, then the motion ends: the pool is consistent and moves on.
    assert!(s.flames.spawn(Vec3::new(0.2, 0.3, 0.0), Vec3::ZERO));
    s.flames.finish_motion(&placed, &wind, time, dt);
    assert!(!s.flames.is_moving());
    let p = s.flames.particles();
    assert!(p.len() <= before - inside + 1);
    assert!(p.position.iter().all(|q| q.is_finite()));
    let saved = s.flames.snapshot();
    assert!(Flames::from_snapshot(&saved).is_ok());
    run(&mut s, &wind, 1.5);
    assert!(!s.flames.particles().is_empty());
}

/// With dozens of surfaces the broad phase bins their boxes instead of testing every box
/// for every particle; that never changes a result: a row of 24 burning-and-catching cubes
/// (0.3 apart, in wind) gives bit-identical particles and fires with and without binning,
/// and flames jump along the row.
#[test]
fn binning_the_surfaces_boxes_never_changes_the_flames() {
    use glam::Affine3A;
    use mesh_fire::FlameTarget;
    let cube = Arc::new(Surface::from_mesh(&shapes::cube(4)).unwrap());
    let grid = ClosestPointGrid::build(&cube, CptSettings::default());
    let run = |binned: bool| {
        let mut fires: Vec<FireSim> = (0..24)
            .map(|_| FireSim::new(Arc::clone(&cube), FireSimSettings::default()).unwrap())
            .collect();
        fires[0]
            .ignite(IgnitionSite::Point(Vec3::new(0.5, 0.0, 0.0)))
            .unwrap();
        let mut flames = Flames::new(FlameSettings {
            emission_rate: 30.0,
            seed: 11,
            threads: 2,
            ..FlameSettings::default()
        });
        flames.set_box_binning(binned);
        let wind = UniformWind(Vec3::new(2.0, 0.3, 0.0));
        let dt = fires[0].dt();
        let mut trace = Vec::new();
        for _ in 0..600u32 {
            for fire in &mut fires {
                fire.step();
            }
            let time = fires[0].time();
            let mut targets: Vec<FlameTarget<'_>> = fires
                .iter_mut()
                .enumerate()
                .map(|(k, fire)| FlameTarget {
                    fire,
                    grid: &grid,
                    transform: Affine3A::from_translation(Vec3::new(1.3 * k as f32, 0.0, 0.0)),
                    id: k as u32,
                })
                .collect();
            flames.step_world(&mut targets, &wind, time, dt);
            let p = flames.particles();
            trace.push((
                bits(&p.position),
                flames.stats(),
                fires.iter().filter(|f| f.front_count() > 0).count(),
            ));
        }
        trace
    };
    let swept = run(false);
    let binned = run(true);
    let lit = swept.last().unwrap().2;
    assert!(lit >= 3, "flames jumped along the row: {lit} cubes lit");
    assert_eq!(swept.len(), binned.len());
    for (k, (a, b)) in swept.iter().zip(&binned).enumerate() {
        assert_eq!(a, b, "step {k}");
    }
}

/// A flame's birth region is its own surface's: a prop 5 cm from a burning one catches from
/// its flames whatever the resolution of the grids (a coarse grid reaches farther past its
/// surface, and when the birth rule counted every surface, the neighbour's grid held the
/// flames between the two "unborn" and nothing ever jumped at 48 cells or fewer).
#[test]
fn a_flame_born_on_one_prop_lights_the_prop_beside_it_at_any_grid_resolution() {
    use glam::Affine3A;
    use mesh_fire::FlameTarget;
    let mut ball = shapes::icosphere(2);
    ball.positions.iter_mut().for_each(|p| *p *= 0.25);
    let ball = Arc::new(Surface::from_mesh(&ball).unwrap());
    for resolution in [24, 32, 48, 64, 96] {
        let grid = ClosestPointGrid::build(
            &ball,
            CptSettings {
                resolution,
                ..CptSettings::default()
            },
        );
        let mut a = FireSim::new(Arc::clone(&ball), FireSimSettings::default()).unwrap();
        let mut b = FireSim::new(Arc::clone(&ball), FireSimSettings::default()).unwrap();
        a.ignite(IgnitionSite::Point(Vec3::new(-0.25, 0.0, 0.0)))
            .unwrap();
        let mut flames = Flames::new(FlameSettings {
            seed: 3,
            ..FlameSettings::default()
        });
        let still = UniformWind(Vec3::ZERO);
        let dt = a.dt();
        let mut caught = None;
        for step in 0..3000u32 {
            a.step();
            b.step();
            let time = a.time();
            let mut targets = [
                FlameTarget {
                    fire: &mut a,
                    grid: &grid,
                    transform: Affine3A::IDENTITY,
                    id: 0,
                },
                FlameTarget {
                    fire: &mut b,
                    grid: &grid,
                    transform: Affine3A::from_translation(Vec3::new(0.55, 0.0, 0.0)),
                    id: 1,
                },
            ];
            flames.step_world(&mut targets, &still, time, dt);
            if b.front_count() > 0 {
                caught = Some(step);
                break;
            }
        }
        assert!(
            caught.is_some(),
            "{resolution} cells: the neighbour never caught"
        );
    }
}

/// The exact bits of vectors (for bit-identity checks).
fn bits(v: &[Vec3]) -> Vec<[u32; 3]> {
    v.iter().map(|v| v.to_array().map(f32::to_bits)).collect()
}

/// One emitter's flames over the overhang scene (plates 0.5 apart, lit below): each step
/// emits from the fire's sites with `emission`, then moves and lights as `Flames::step`.
fn overhang_with_style(style: Option<mesh_fire::FlameStyle>, seconds: f32) -> Scene {
    use glam::Affine3A;
    use mesh_fire::{EmberSites, EmberSource, Emission, FlameTarget};
    let mut s = scene(
        &plates(0.5),
        FireSimSettings::default(),
        FlameSettings::default(),
    );
    let mut emission = Emission::of(s.flames.settings());
    if let Some(style) = style {
        s.flames.set_style(1, style).unwrap();
        emission.style = 1;
    }
    s.fire
        .ignite(IgnitionSite::Point(Vec3::new(0.05, 0.0, -0.02)))
        .unwrap();
    let wind = UniformWind(Vec3::Y);
    let dt = s.fire.dt();
    let mut sites = EmberSites::default();
    while s.fire.time() < seconds {
        s.fire.step();
        sites.capture(&s.fire);
        let source = EmberSource {
            sites: &sites,
            transform: Affine3A::IDENTITY,
            id: 0,
            emission,
        };
        s.flames.emit_from_sites(&[source], dt);
        let mut targets = [FlameTarget {
            fire: &mut s.fire,
            grid: &s.grid,
            transform: Affine3A::IDENTITY,
            id: 0,
        }];
        let time = targets[0].fire.time();
        s.flames.simulate(&targets, &wind, time, dt);
        s.flames.ignite_touched(&mut targets);
    }
    s
}

#[test]
fn a_style_sets_its_particles_lifetime_colour_and_whether_they_light_fires() {
    use mesh_fire::{FlameRamp, FlameStyle};
    let settings = FlameSettings::default();
    let default_life = settings.lifetime(settings.cooling);
    // Blue, short-lived flames that light nothing.
    let blue = FlameStyle {
        cooling: settings.cooling_for_lifetime(0.3),
        ramp: FlameRamp([
            [0.02, 0.04, 0.1],
            [0.05, 0.1, 0.6],
            [0.1, 0.3, 1.0],
            [0.4, 0.6, 1.0],
            [0.8, 0.9, 1.0],
        ]),
        lights_fires: false,
        ..FlameStyle::of(&settings)
    };
    let plain = overhang_with_style(None, 2.0);
    let styled = overhang_with_style(Some(blue), 2.0);
    // The default style lights the plate above; the blue one does not.
    assert!(plain.fire.front_count() > 1, "{:?}", plain.flames.stats());
    assert_eq!(styled.fire.front_count(), 1, "{:?}", styled.flames.stats());
    assert!(styled.flames.stats().emitted > 100);
    let oldest = |s: &Scene| {
        s.flames
            .particles()
            .age
            .iter()
            .copied()
            .fold(0.0f32, f32::max)
    };
    let dt = styled.fire.dt();
    assert!(oldest(&styled) <= 0.3 + 2.0 * dt, "{}", oldest(&styled));
    assert!(
        oldest(&plain) > 0.9 * default_life.min(1.5),
        "{}",
        oldest(&plain)
    );
    assert!(styled.flames.particles().style.iter().all(|&k| k == 1));
    assert!(plain.flames.particles().style.iter().all(|&k| k == 0));
    // Colours come from each particle's own ramp.
    for (s, bluish) in [(&plain, false), (&styled, true)] {
        for i in 0..s.flames.particles().len() {
            let [r, _, b] = s.flames.particle_colour(i).unwrap();
            assert_eq!(b > r, bluish, "particle {i}: {r} {b}");
        }
    }
    // A saved system keeps its styles and continues identically.
    let saved = styled.flames.snapshot();
    let restored = Flames::from_snapshot(&saved).unwrap();
    assert_eq!(restored.styles(), styled.flames.styles());
    assert_eq!(restored.snapshot(), saved);
}
