//! Geodesic trace throughput, in edge + vertex crossings per second (single thread).
//!
//! `cargo bench -p mesh_fire --bench geodesic`; criterion reports `elem/s` = crossings/s.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use mesh_fire::{Surface, SurfaceTangent, shapes};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// Random starts (point + tangent) spread over the surface.
fn starts(surface: &Surface, count: usize, seed: u64) -> Vec<SurfaceTangent> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let [lo, hi] = surface.bounds();
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let q = Vec3::new(
            rng.random_range(lo.x..=hi.x),
            rng.random_range(lo.y..=hi.y),
            rng.random_range(lo.z..=hi.z),
        );
        let p = surface.closest_point(q).unwrap().point;
        let a = rng.random_range(0.0..std::f32::consts::TAU);
        let d = Vec3::new(a.cos(), rng.random_range(-1.0..1.0), a.sin());
        if let Ok(t) = surface.tangent_at(p, d) {
            out.push(t);
        }
    }
    out
}

fn bench_mesh(c: &mut Criterion, name: &str, mesh: shapes::TriangleMesh, length: f32) {
    let surface = Surface::from_mesh(&mesh).unwrap();
    let starts = starts(&surface, 2000, 11);
    // Count the crossings once so criterion can report crossings per second.
    let crossings: u64 = starts
        .iter()
        .map(|t| surface.advance(&mut t.clone(), length, None).crossings() as u64)
        .sum();
    let mut group = c.benchmark_group("trace");
    group.throughput(Throughput::Elements(crossings));
    group.sample_size(20);
    group.bench_function(format!("{name} ({} faces)", surface.face_count()), |b| {
        b.iter(|| {
            for t in &starts {
                let mut t = *t;
                black_box(surface.advance(&mut t, length, None));
            }
        })
    });
    group.finish();
}

fn trace_throughput(c: &mut Criterion) {
    // icosphere(7): 327,680 faces, edges ~0.0086; length 1.5 crosses ~250 edges a trace.
    bench_mesh(c, "icosphere", shapes::icosphere(7), 1.5);
    // 320×320 quads, 204,800 faces on a 4×4 square with bumps.
    bench_mesh(c, "terrain", shapes::terrain(320, 4.0, 0.4), 1.5);
}

criterion_group!(benches, trace_throughput);
criterion_main!(benches);
