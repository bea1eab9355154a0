//! Fire-front costs on a 327,680-face icosphere, single thread.
//!
//! - `front step per sample`: one step (advance + burn marking + merge test + resampling
//!   and swallow-tail pruning) divided by the live samples it moved; target ≤ 200 ns.
//! - `full burn`: lighting one vertex with default settings and stepping until every
//!   front is dead; the peak sample count is printed once.
//!
//! `cargo bench -p mesh_fire --bench fire`

use std::sync::Arc;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use mesh_fire::{FireSim, FireSimSettings, FrontSamples, IgnitionSite, Surface, shapes};

fn lit(surface: &Arc<Surface>) -> FireSim {
    let mut fire = FireSim::new(Arc::clone(surface), FireSimSettings::default()).unwrap();
    fire.ignite(IgnitionSite::Vertex(0)).unwrap();
    fire
}

fn fire_benches(c: &mut Criterion) {
    let surface = Arc::new(Surface::from_mesh(&shapes::icosphere(7)).unwrap());
    println!(
        "{} faces; {} bytes of pool storage per front sample",
        surface.face_count(),
        FrontSamples::BYTES_PER_SAMPLE
    );
    let mut group = c.benchmark_group("fire");
    group.sample_size(20);
    // Steps taken from a front between 20% and 80% of its way around the sphere, where it
    // holds thousands of samples; one criterion iteration = one sample moved one step.
    let warm = |surface: &Arc<Surface>| {
        let mut fire = lit(surface);
        while fire.time() < 0.2 * std::f32::consts::PI {
            fire.step();
        }
        fire
    };
    let mut fire = warm(&surface);
    group.bench_function("front step per sample", |b| {
        b.iter_custom(|iters| {
            let (mut done, mut elapsed) = (0u64, Duration::ZERO);
            while done < iters {
                if fire.time() > 0.8 * std::f32::consts::PI {
                    fire = warm(&surface);
                }
                let live = fire.live_samples() as u64;
                let clock = Instant::now();
                fire.step();
                elapsed += clock.elapsed();
                done += live.max(1);
            }
            elapsed.mul_f64(iters as f64 / done as f64)
        })
    });
    let mut peak = 0;
    group.sample_size(10);
    group.bench_function("full burn from one vertex", |b| {
        b.iter(|| {
            let mut fire = lit(&surface);
            while !fire.is_finished() {
                fire.step();
            }
            peak = fire.max_samples();
            fire.burnt_fraction()
        })
    });
    group.finish();
    println!("full burn: peak {peak} samples");
}

criterion_group!(benches, fire_benches);
criterion_main!(benches);
