//! Traces straightest geodesics around a sphere and reports how well they close.
//!
//! `cargo run --release --example great_circles -- [SUBDIVISIONS] [TRACES]`

use std::time::Instant;

use bevy_mesh_fire::mesh_fire::{Surface, TracePath, shapes};
use glam::Vec3;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let subdivisions: u32 = args.next().map(|a| a.parse()).transpose()?.unwrap_or(6);
    let traces: usize = args.next().map(|a| a.parse()).transpose()?.unwrap_or(20);
    let mesh = shapes::icosphere(subdivisions);
    let built = Instant::now();
    let sphere = Surface::from_mesh(&mesh)?;
    println!(
        "icosphere({subdivisions}): {} faces, surface built in {:.1} ms",
        sphere.face_count(),
        built.elapsed().as_secs_f64() * 1e3
    );
    let mut path = TracePath::default();
    for k in 0..traces {
        // Start points spread along a spiral; directions rotate with k.
        let t = (k as f32 + 0.5) / traces as f32;
        let (theta, phi) = ((1.0 - 2.0 * t).acos(), 2.4 * k as f32);
        let q = Vec3::new(
            theta.sin() * phi.cos(),
            theta.cos(),
            theta.sin() * phi.sin(),
        );
        let start = sphere.closest_point(q)?;
        let dir = q
            .any_orthonormal_vector()
            .rotate_towards(q.cross(Vec3::Y).normalize_or(Vec3::X), k as f32);
        let trace = sphere.trace(start.point, dir, std::f32::consts::TAU, Some(&mut path))?;
        let end = sphere.position(trace.end)?;
        println!(
            "trace {k:2}: {:4} crossings, closes within {:.5}",
            trace.advance.crossings(),
            end.distance(start.position)
        );
    }
    Ok(())
}
