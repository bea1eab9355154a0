//! Surface construction and queries on arbitrary meshes: errors, never panics or hangs.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;
use mesh_fire::{ClosestPointGrid, CptSettings, Surface, SurfacePoint};

fuzz_target!(|data: &[u8]| {
    let mut b = common::Bytes(data);
    let (positions, indices) = common::mesh(&mut b);
    let Ok(surface) = Surface::new(&positions, &indices) else {
        return;
    };
    let _ = surface.diagnostics().warning();
    for v in 0..surface.vertex_count() as u32 {
        let _ = surface.vertex_kind(v);
        let _ = surface.vertex_normal(v);
    }
    let q = b.vec3();
    if let Ok(c) = surface.closest_point(q) {
        assert!(surface.position(c.point).is_ok());
    }
    let p = SurfacePoint::new(
        b.u32() % (surface.face_count() as u32 + 2),
        [b.f32(), b.f32(), b.f32()],
    );
    let _ = surface.validate_point(p);
    let _ = surface.position(p);
    if b.u8() < 32 {
        let grid = ClosestPointGrid::build(
            &surface,
            CptSettings {
                resolution: 8,
                margin_cells: 2,
                threads: 1,
            },
        );
        let _ = grid.sample(q);
        let _ = grid.push_out(q, 0.01);
    }
});
