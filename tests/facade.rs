//! The facade crate exposes the core: a user depending only on `bevy_mesh_fire` can build a
//! surface from a mesh and trace on it.

use bevy_mesh_fire::{Surface, TraceStop, shapes};
use glam::Vec3;

#[test]
fn facade_reexports_the_core() {
    let torus = shapes::torus(48, 24, 1.0, 0.3);
    let surface = Surface::from_mesh(&torus).unwrap();
    assert!(surface.diagnostics().is_closed());
    // Around the outer equator of a torus: a geodesic by symmetry, back after one turn.
    let start = surface.closest_point(Vec3::new(1.3, 0.0, 0.0)).unwrap();
    let ring = 48.0 * 2.0 * 1.3 * (std::f32::consts::PI / 48.0).sin();
    let trace = surface.trace(start.point, Vec3::Z, ring, None).unwrap();
    assert_eq!(trace.stop, TraceStop::Length);
    let end = surface.position(trace.end).unwrap();
    assert!(
        end.distance(start.position) < 1e-3,
        "{end} vs {}",
        start.position
    );
}
