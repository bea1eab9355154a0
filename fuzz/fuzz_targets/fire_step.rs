//! A short fire on an arbitrary mesh: ignitions, fuel, extinguishing, flames (whole steps,
//! or motion split around emission with sparks, extinguishing and a save in between);
//! every step finishes and nothing turns NaN.
#![no_main]

#[path = "common.rs"]
mod common;

use std::sync::Arc;

use glam::{Affine3A, Vec3};
use libfuzzer_sys::fuzz_target;
use mesh_fire::{
    ClosestPointGrid, CptSettings, FireSim, FireSimSettings, FlameSettings, FlameTarget, Flames,
    IgnitionSite, PlacedGrid, Surface, SurfacePoint, UniformWind,
};

fuzz_target!(|data: &[u8]| {
    let mut b = common::Bytes(data);
    let (positions, indices) = common::mesh(&mut b);
    let Ok(surface) = Surface::new(&positions, &indices) else {
        return;
    };
    let surface = Arc::new(surface);
    let settings = FireSimSettings {
        speed: b.f32(),
        k_wind: b.f32(),
        k_slope: b.f32(),
        initial_samples: u32::from(b.u8() % 16),
        ..FireSimSettings::default()
    };
    let Ok(mut fire) = FireSim::new(Arc::clone(&surface), settings) else {
        return;
    };
    fire.set_wind(UniformWind(b.vec3()));
    if b.u8() < 64 {
        let fuel: Vec<f32> = (0..surface.vertex_count()).map(|_| b.f32()).collect();
        let _ = fire.set_fuel(&fuel);
    }
    let grid = ClosestPointGrid::build(
        &surface,
        CptSettings {
            resolution: 8,
            margin_cells: 2,
            threads: 1,
        },
    );
    let mut flames = Flames::new(FlameSettings {
        capacity: 500,
        ..FlameSettings::default()
    });
    for _ in 0..60 {
        match b.u8() % 8 {
            0 => {
                let _ = fire.ignite(IgnitionSite::Vertex(
                    b.u32() % (surface.vertex_count() as u32 + 1),
                ));
            }
            1 => {
                let _ = fire.ignite(IgnitionSite::Point(b.vec3()));
            }
            2 => {
                let p = SurfacePoint::new(
                    b.u32() % (surface.face_count() as u32 + 1),
                    [b.f32(), b.f32(), b.f32()],
                );
                let _ = fire.ignite(IgnitionSite::Surface(p));
            }
            3 => {
                fire.extinguish(b.vec3(), b.f32(), b.f32());
            }
            _ => {}
        }
        let (time, dt, wind) = (fire.time() + fire.dt(), fire.dt(), UniformWind(Vec3::X));
        let split = b.u8();
        if split % 2 == 0 {
            fire.step();
            flames.step(&mut fire, &grid, &wind, dt);
        } else {
            let placed = [PlacedGrid {
                grid: &grid,
                transform: Affine3A::IDENTITY,
                id: 0,
            }];
            let first = (b.u32() % 600) as usize;
            flames.move_first_particles(&placed, &wind, time, dt, first);
            fire.step();
            if split & 2 != 0 {
                flames.extinguish(b.vec3(), b.f32());
            }
            if split & 4 != 0 {
                flames.spawn(b.vec3(), b.vec3());
            }
            if split & 8 != 0 {
                let saved = flames.snapshot();
                flames = Flames::from_snapshot(&saved).expect("a system's own snapshot restores");
            }
            let mut targets = [FlameTarget {
                fire: &mut fire,
                grid: &grid,
                transform: Affine3A::IDENTITY,
                id: 0,
            }];
            flames.emit(&targets, dt);
            flames.finish_motion(&placed, &wind, time, dt);
            assert!(!flames.is_moving());
            flames.ignite_touched(&mut targets);
        }
        for p in &flames.particles().position {
            assert!(p.is_finite(), "particle position {p}");
        }
        for p in &fire.samples().position {
            assert!(p.is_finite(), "sample position {p}");
        }
        assert!(fire.burnt_fraction().is_finite());
        if fire.live_samples() > 200_000 {
            panic!("sample count exploded: {}", fire.live_samples());
        }
    }
});
