//! Closest-point-transform grid: build time at 64³ for a 327,680-face mesh, and queries.
//!
//! `cargo bench -p mesh_fire --bench cpt`

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use mesh_fire::{ClosestPointGrid, CptSettings, Surface, shapes};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

fn cpt_benches(c: &mut Criterion) {
    let sphere = Surface::from_mesh(&shapes::icosphere(7)).unwrap();
    let mut group = c.benchmark_group("cpt");
    group.sample_size(10);
    for threads in [1, 2] {
        group.bench_function(
            format!(
                "build 64³, {} faces, {threads} thread(s)",
                sphere.face_count()
            ),
            |b| {
                b.iter(|| {
                    black_box(ClosestPointGrid::build(
                        &sphere,
                        CptSettings {
                            resolution: 64,
                            margin_cells: 3,
                            threads,
                        },
                    ))
                })
            },
        );
    }
    let grid = ClosestPointGrid::build(&sphere, CptSettings::default());
    let mut rng = Pcg64::seed_from_u64(1);
    let points: Vec<Vec3> = (0..100_000)
        .map(|_| {
            Vec3::new(
                rng.random_range(-1.1..1.1),
                rng.random_range(-1.1..1.1),
                rng.random_range(-1.1..1.1),
            )
        })
        .collect();
    group.sample_size(30);
    group.throughput(Throughput::Elements(points.len() as u64));
    group.bench_function("sample (distance + closest point)", |b| {
        b.iter(|| {
            points
                .iter()
                .filter_map(|&p| grid.sample(p))
                .map(|s| s.distance)
                .sum::<f32>()
        })
    });
    group.finish();
}

criterion_group!(benches, cpt_benches);
criterion_main!(benches);
