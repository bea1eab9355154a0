//! What the flame renderer reads each frame: the live particles packed as GPU records
//! (10k, 100k and 1M particles; target ≤ 1 ms at 100k with the upload), and the hottest
//! clusters for the fire lights.
//!
//! `cargo bench -p mesh_fire --bench flame_view`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use mesh_fire::flame_view::{ClusterScratch, hottest_clusters, pack_particles, pack_particles_on};
use mesh_fire::{FlameParticles, ScopedThreads};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

fn pool(n: usize) -> FlameParticles {
    let mut rng = Pcg64::seed_from_u64(5);
    let mut p = FlameParticles::default();
    for _ in 0..n {
        p.position.push(Vec3::new(
            rng.random_range(-20.0..20.0),
            rng.random_range(0.0..3.0),
            rng.random_range(-20.0..20.0),
        ));
        p.velocity
            .push(Vec3::new(0.1, rng.random_range(0.3..1.5), 0.0));
        p.temperature.push(rng.random_range(0.0..1.0));
        p.mass.push(rng.random_range(0.2..1.0));
        p.size.push(0.08);
        p.age.push(rng.random_range(0.0..2.0));
        p.free.push(false);
        p.origin.push(0);
        p.style.push(0);
    }
    p
}

fn flame_view_benches(c: &mut Criterion) {
    let mut group = c.benchmark_group("flame view");
    for n in [10_000, 100_000, 1_000_000] {
        let particles = pool(n);
        let mut out = Vec::new();
        group.throughput(Throughput::Elements(n as u64));
        group.bench_function(format!("pack {n} particles"), |b| {
            b.iter(|| pack_particles(&particles, 0.004, n, &mut out))
        });
        if n == 1_000_000 {
            group.bench_function(format!("pack {n} particles, 2 jobs"), |b| {
                b.iter(|| pack_particles_on(&particles, 0.004, n, &mut out, &ScopedThreads, 2))
            });
        }
    }
    let particles = pool(100_000);
    let (mut scratch, mut out) = (ClusterScratch::default(), Vec::new());
    group.throughput(Throughput::Elements(100_000));
    group.bench_function("8 light clusters of 100000 particles", |b| {
        b.iter(|| {
            hottest_clusters(&particles, &[], 1.5, 8, &mut scratch, &mut out);
            out.len()
        })
    });
    group.finish();
}

criterion_group!(benches, flame_view_benches);
criterion_main!(benches);
