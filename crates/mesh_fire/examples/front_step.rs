//! The front-step benchmark's workload (steps from 20% to 80% of the way round a
//! 327,680-face sphere), repeated, with its time per sample-step: for profilers and
//! instruction counters (`valgrind --tool=callgrind --toggle-collect='*FireSim::step'`),
//! which criterion's sampling does not suit. `cargo run --release --example front_step -- 5`;
//! `-- 5 calm` runs it without wind coupling (`k_wind` 0), where the calm-only arrival rules
//! (`burn::edges`, `burn::corners`) run.
use mesh_fire::{FireSim, FireSimSettings, IgnitionSite, Surface, shapes};
use std::sync::Arc;
use std::time::{Duration, Instant};
fn main() {
    let surface = Arc::new(Surface::from_mesh(&shapes::icosphere(7)).unwrap());
    let rounds: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(3);
    let calm = std::env::args().nth(2).is_some_and(|a| a == "calm");
    let settings = FireSimSettings {
        k_wind: if calm {
            0.0
        } else {
            FireSimSettings::default().k_wind
        },
        ..FireSimSettings::default()
    };
    let mut best = f64::INFINITY;
    let mut all = Vec::new();
    for _ in 0..rounds {
        let mut fire = FireSim::new(surface.clone(), settings.clone()).unwrap();
        fire.ignite(IgnitionSite::Vertex(0)).unwrap();
        while fire.time() < 0.2 * std::f32::consts::PI {
            fire.step();
        }
        let (mut n, mut el) = (0u64, Duration::ZERO);
        while fire.time() < 0.8 * std::f32::consts::PI {
            n += fire.live_samples() as u64;
            let c = Instant::now();
            fire.step();
            el += c.elapsed();
        }
        let ns = el.as_secs_f64() * 1e9 / n as f64;
        best = best.min(ns);
        all.push(ns);
    }
    all.sort_by(f64::total_cmp);
    println!(
        "front step: median {:.1} ns, best {:.1} ns per sample-step ({} rounds)",
        all[all.len() / 2],
        best,
        rounds
    );
}
