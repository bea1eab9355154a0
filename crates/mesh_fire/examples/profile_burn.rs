//! Burns a 327,680-face icosphere from one vertex and prints timing (for profiling).
use mesh_fire::{FireSim, FireSimSettings, IgnitionSite, Surface, shapes};
use std::sync::Arc;
fn main() {
    let surface = Arc::new(Surface::from_mesh(&shapes::icosphere(7)).unwrap());
    let rounds: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1);
    for _ in 1..rounds {
        let mut fire = FireSim::new(surface.clone(), FireSimSettings::default()).unwrap();
        fire.ignite(IgnitionSite::Vertex(0)).unwrap();
        while !fire.is_finished() {
            fire.step();
        }
    }
    let clock = std::time::Instant::now();
    let mut fire = FireSim::new(surface, FireSimSettings::default()).unwrap();
    fire.ignite(IgnitionSite::Vertex(0)).unwrap();
    let mut sample_steps = 0u64;
    while !fire.is_finished() {
        sample_steps += fire.live_samples() as u64;
        fire.step();
    }
    let s = clock.elapsed().as_secs_f64();
    println!(
        "{} steps, {sample_steps} sample-steps, {s:.3} s, {:.0} ns per sample-step, peak {}",
        fire.steps(),
        s * 1e9 / sample_steps as f64,
        fire.max_samples()
    );
}
