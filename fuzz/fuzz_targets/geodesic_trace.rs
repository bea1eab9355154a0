//! Straightest geodesics from arbitrary points and directions on arbitrary meshes.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;
use mesh_fire::{Surface, SurfacePoint, TracePath, shapes};

fuzz_target!(|data: &[u8]| {
    let mut b = common::Bytes(data);
    let surface = match b.u8() % 4 {
        0 => Surface::from_mesh(&shapes::icosphere(1)),
        1 => Surface::from_mesh(&shapes::cube(2)),
        2 => Surface::from_mesh(&shapes::grid(3, 3, 2.0)),
        _ => {
            let (p, i) = common::mesh(&mut b);
            Surface::new(&p, &i)
        }
    };
    let Ok(surface) = surface else { return };
    let mut path = TracePath::default();
    while !b.is_empty() {
        let face = b.u32() % (surface.face_count() as u32 + 1);
        let start = SurfacePoint::new(face, [b.f32(), b.f32(), b.f32()]);
        let dir = b.vec3();
        // Lengths up to a few hundred mesh sizes (longer ones only hit MAX_CROSSINGS slowly).
        let length = b.f32().clamp(-1.0, 500.0);
        if let Ok(t) = surface.trace(start, dir, length, Some(&mut path)) {
            assert!(surface.position(t.end).is_ok_and(|p| p.is_finite()));
            assert!(t.advance.length.is_finite());
        }
        let v = b.u32() % (surface.vertex_count() as u32 + 1);
        let _ = surface.trace_from_vertex(v, b.vec3(), length, None);
    }
});
