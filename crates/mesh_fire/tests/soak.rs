//! Long-run invariants (ignored by default; CI runs it in release):
//! `cargo test --release -p mesh_fire --test soak -- --ignored`
//!
//! 100,000 steps of a slow fire over an 81,920-face sphere with turbulent wind and flame
//! particles, relit and extinguished over and over: no NaN anywhere, sample spacing within
//! bounds, pools bounded, every step finishing.

mod common;

use std::sync::Arc;
use std::time::{Duration, Instant};

use glam::Vec3;
use mesh_fire::{
    ClosestPointGrid, CptSettings, FireSim, FireSimSettings, FlameSettings, Flames, IgnitionSite,
    Surface, Turbulence, TurbulenceSettings, WindField, WindPrimitive, shapes,
};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

const STEPS: u64 = 100_000;

#[test]
#[ignore = "long: run in release with --ignored"]
fn a_hundred_thousand_steps_of_relit_and_extinguished_fire() {
    let surface = Arc::new(Surface::from_mesh(&shapes::icosphere(6)).unwrap());
    let grid = ClosestPointGrid::build(
        &surface,
        CptSettings {
            resolution: 48,
            ..CptSettings::default()
        },
    );
    let mut wind = WindField::new();
    wind.add(WindPrimitive::Uniform {
        velocity: Vec3::new(0.4, 0.0, 0.1),
    })
    .add(WindPrimitive::Vortex {
        center: Vec3::ZERO,
        axis: Vec3::Y,
        circulation: 2.0,
        core_radius: 0.3,
    })
    .set_turbulence(Turbulence::new(TurbulenceSettings {
        resolution: 16,
        time_resolution: 8,
        amplitude: 0.5,
        ..TurbulenceSettings::default()
    }));
    let wind = Arc::new(wind);
    // A small step: one crossing of the sphere takes thousands of steps, so the fire is
    // alive for most of the run.
    let mut fire = FireSim::new(
        Arc::clone(&surface),
        FireSimSettings {
            dt: Some(2e-3),
            speed: 0.01,
            k_wind: 0.5,
            k_slope: 0.3,
            burn_time: 20.0,
            ..FireSimSettings::default()
        },
    )
    .unwrap();
    fire.set_wind(Arc::clone(&wind));
    let mut flames = Flames::new(FlameSettings {
        capacity: 4_000,
        emission_rate: 2.0,
        ..FlameSettings::default()
    });
    let mut rng = Pcg64::seed_from_u64(99);
    let mut slowest = Duration::ZERO;
    let (mut peak_samples, mut peak_half) = (0usize, 0usize);
    let mut lit = 0;
    let mut live_steps = 0u64;
    for step in 0..STEPS {
        if step % 2_500 == 0 {
            let p = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if fire.ignite(IgnitionSite::Point(p)).is_ok() {
                lit += 1;
            }
        }
        if step % 4_000 == 1_000 {
            let c = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            fire.extinguish(c, 0.3, 1.0);
            flames.extinguish(c, 0.3);
        }
        let t = Instant::now();
        fire.step();
        let dt = fire.dt();
        flames.step(&mut fire, &grid, wind.as_ref(), dt);
        slowest = slowest.max(t.elapsed());
        live_steps += u64::from(fire.live_samples() > 0);
        peak_samples = peak_samples.max(fire.samples().len());
        if step == STEPS / 2 {
            peak_half = peak_samples;
        }
        if step % 1_000 == 0 {
            assert!(
                fire.samples().position.iter().all(|p| p.is_finite()),
                "NaN sample at {step}"
            );
            assert!(fire.samples().direction.iter().all(|d| d.is_finite()));
            let p = flames.particles();
            assert!(
                p.position.iter().chain(&p.velocity).all(|v| v.is_finite()),
                "NaN particle at {step}"
            );
            assert!(p.len() <= 4_000);
            assert!(fire.burnt_fraction().is_finite());
            common::check_front_invariants(&fire, false);
        }
    }
    println!(
        "{STEPS} steps ({live_steps} with live fronts), {lit} ignitions, {:.1}% burnt, peak {peak_samples} samples \
         (half-way {peak_half}), slowest step {slowest:?}, flame stats {:?}",
        100.0 * fire.burnt_fraction(),
        flames.stats()
    );
    assert!(lit >= 10, "only {lit} ignitions took");
    // Live fronts for most of the run: it exercised the fronts, not an idle simulation.
    assert!(
        live_steps > STEPS / 2,
        "fronts alive in only {live_steps} steps"
    );
    // Bounded: one front wrapping the sphere at the finest spacing is a few thousand
    // samples; many fronts merge rather than add up.
    assert!(peak_samples < 40_000, "pool grew to {peak_samples}");
    assert!(
        slowest < Duration::from_millis(500),
        "a step took {slowest:?}"
    );
    assert!(fire.time() > 190.0);
}

/// Millions of faces: a 5,242,880-face sphere builds, lights, steps, snapshots and grids
/// within a bounded time (the bad-input table's "millions of faces" row).
#[test]
#[ignore = "long: run in release with --ignored"]
fn a_five_million_face_mesh_builds_burns_and_saves() {
    let clock = Instant::now();
    let mesh = shapes::icosphere(9);
    assert!(mesh.triangle_count() > 5_000_000);
    let surface = Arc::new(Surface::from_mesh(&mesh).unwrap());
    drop(mesh);
    let built = clock.elapsed();
    let mut fire = FireSim::new(Arc::clone(&surface), FireSimSettings::default()).unwrap();
    fire.ignite(IgnitionSite::Point(Vec3::new(0.3, 1.0, 0.2)))
        .unwrap();
    for _ in 0..200 {
        fire.step();
    }
    assert!(fire.live_samples() > 100 && fire.burnt_fraction() > 0.0);
    common::check_front_invariants(&fire, true);
    let saved = fire.snapshot();
    let mut restored = FireSim::from_snapshot(Arc::clone(&surface), &saved).unwrap();
    fire.step();
    restored.step();
    assert_eq!(fire.snapshot(), restored.snapshot());
    let grid = ClosestPointGrid::build(&surface, CptSettings::default());
    let d = grid.distance(Vec3::new(0.0, 1.05, 0.0));
    assert!(d.is_some_and(|d| (d - 0.05).abs() < 0.02), "{d:?}");
    let total = clock.elapsed();
    println!(
        "{} faces: surface built in {built:?}, all of it in {total:?}",
        surface.face_count()
    );
    assert!(total < Duration::from_secs(240), "{total:?}");
}
