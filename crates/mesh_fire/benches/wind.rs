//! Wind sampling throughput (large + small scale, single thread) and turbulence generation.
//!
//! `cargo bench -p mesh_fire --bench wind`; `elem/s` = wind samples per second.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use mesh_fire::{Turbulence, TurbulenceSettings, WindField, WindPrimitive, WindSource};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// A typical scene wind: a breeze with periodic gusts over small-scale turbulence.
fn breeze() -> WindField {
    let mut wind = WindField::new();
    wind.add(WindPrimitive::Uniform {
        velocity: Vec3::new(0.5, 0.0, 0.2),
    })
    .add(WindPrimitive::Gust {
        direction: Vec3::X,
        speed: 1.0,
        period: 3.0,
        duty: 0.3,
        phase: 0.0,
    })
    .set_turbulence(Turbulence::new(TurbulenceSettings::default()));
    wind
}

/// Every primitive kind at once, over turbulence.
fn everything() -> WindField {
    let mut wind = breeze();
    wind.add(WindPrimitive::Vortex {
        center: Vec3::ZERO,
        axis: Vec3::Y,
        circulation: 2.0,
        core_radius: 0.3,
    })
    .add(WindPrimitive::Source {
        center: Vec3::new(1.0, 0.0, 1.0),
        flux: 1.0,
        core_radius: 0.2,
    });
    wind
}

fn wind_benches(c: &mut Criterion) {
    let mut rng = Pcg64::seed_from_u64(5);
    // Particle-like queries: 100 clouds of 1,000 nearby points (what flames and fronts ask).
    let mut coherent = Vec::with_capacity(100_000);
    for _ in 0..100 {
        let centre = Vec3::new(
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
        );
        for _ in 0..1000 {
            coherent.push(
                centre
                    + Vec3::new(
                        rng.random_range(-0.1..0.1),
                        rng.random_range(-0.1..0.1),
                        rng.random_range(-0.1..0.1),
                    ),
            );
        }
    }
    // Uniformly random queries over the whole tile (the worst case for caches).
    let random: Vec<Vec3> = (0..100_000)
        .map(|_| {
            Vec3::new(
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
            )
        })
        .collect();
    let mut group = c.benchmark_group("wind");
    for (name, wind, points) in [
        (
            "breeze + gusts + turbulence, particle clouds",
            breeze(),
            &coherent,
        ),
        (
            "breeze + gusts + turbulence, random points",
            breeze(),
            &random,
        ),
        (
            "all primitive kinds + turbulence, particle clouds",
            everything(),
            &coherent,
        ),
    ] {
        group.throughput(Throughput::Elements(points.len() as u64));
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut acc = Vec3::ZERO;
                for &p in points.iter() {
                    acc += wind.sample(p, 1.25);
                }
                black_box(acc)
            })
        });
    }
    group.throughput(Throughput::Elements(1));
    group.sample_size(10);
    group.bench_function("turbulence generation 32³×16", |b| {
        b.iter(|| black_box(Turbulence::new(TurbulenceSettings::default())))
    });
    group.finish();
}

criterion_group!(benches, wind_benches);
criterion_main!(benches);
