//! Flame particles: one step of 100,000 live particles (advance + decay + contact test +
//! remote-ignition check), single thread.
//!
//! `cargo bench -p mesh_fire --bench flames`

use std::sync::Arc;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use mesh_fire::{
    ClosestPointGrid, CptSettings, FireSim, FireSimSettings, FlameParticles, FlameSettings, Flames,
    Surface, UniformWind, shapes,
};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

fn flame_benches(c: &mut Criterion) {
    // Particles over a bumpy terrain (some touching its peaks), in a breeze.
    let surface = Arc::new(Surface::from_mesh(&shapes::terrain(64, 4.0, 0.4)).unwrap());
    let grid = ClosestPointGrid::build(&surface, CptSettings::default());
    let fire = FireSim::new(Arc::clone(&surface), FireSimSettings::default()).unwrap();
    let mut template = Flames::new(FlameSettings {
        capacity: 200_000,
        ..Default::default()
    });
    let mut rng = Pcg64::seed_from_u64(2);
    for _ in 0..100_000 {
        // Mostly above the ground, some licking its peaks (heights up to 0.4).
        let p = Vec3::new(
            rng.random_range(-1.9..1.9),
            rng.random_range(0.2..1.5),
            rng.random_range(-1.9..1.9),
        );
        template.spawn(p, Vec3::new(0.0, 0.5, 0.0));
    }
    println!("{} bytes per particle", FlameParticles::BYTES_PER_PARTICLE);
    let wind = UniformWind(Vec3::new(0.6, 0.0, 0.2));
    let dt = 1.0 / 60.0;
    let mut group = c.benchmark_group("flames");
    group.throughput(Throughput::Elements(100_000));
    for threads in [1, 2] {
        let mut flames = template.clone();
        flames = Flames::new(FlameSettings {
            threads,
            ..*flames.settings()
        })
        .with_particles_of(&flames);
        group.bench_function(format!("step 100k particles, {threads} thread(s)"), |b| {
            b.iter_batched(
                || {
                    (
                        flames.clone(),
                        FireSim::new(Arc::clone(&surface), FireSimSettings::default()).unwrap(),
                    )
                },
                |(mut flames, mut fire)| {
                    flames.step(&mut fire, &grid, &wind, dt);
                    flames
                },
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
    drop(fire);
}

criterion_group!(benches, flame_benches);
criterion_main!(benches);
