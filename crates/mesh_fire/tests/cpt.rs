//! The closest-point-transform grid against brute force, signs, and push-out.

mod common;

use glam::Vec3;
use mesh_fire::{ClosestPointGrid, CptSettings, Surface, TriangleMesh, shapes};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// Exact distance from `q` to the mesh by checking every triangle.
fn brute_distance(mesh: &TriangleMesh, q: Vec3) -> f32 {
    mesh.indices
        .chunks(3)
        .map(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
            common::triangle_distance(q, a, b, c)
        })
        .fold(f32::INFINITY, f32::min)
}

fn check_against_brute_force(mesh: &TriangleMesh, resolution: u32, signed: bool) {
    let surface = Surface::from_mesh(mesh).unwrap();
    let grid = ClosestPointGrid::build(
        &surface,
        CptSettings {
            resolution,
            threads: 2,
            ..Default::default()
        },
    );
    assert_eq!(grid.is_signed(), signed);
    let half_diagonal = 0.5 * 3f32.sqrt() * grid.cell_size();
    let (lo, dims) = (grid.origin(), grid.dims().as_vec3() - 1.0);
    let hi = lo + dims * grid.cell_size();
    let mut rng = Pcg64::seed_from_u64(17);
    for _ in 0..2000 {
        let q = common::random_point(&mut rng, lo, hi);
        let Some(sample) = grid.sample(q) else {
            continue;
        };
        let exact = brute_distance(mesh, q);
        assert!(
            (sample.distance.abs() - exact).abs() <= half_diagonal,
            "at {q}: grid {} exact {exact} (half diagonal {half_diagonal})",
            sample.distance
        );
        if !signed {
            assert!(sample.distance >= 0.0);
        }
        assert!(surface.validate_point(sample.closest).is_ok());
    }
}

#[test]
fn grid_distance_matches_brute_force_within_half_a_cell_diagonal() {
    check_against_brute_force(&shapes::icosphere(2), 24, true);
    check_against_brute_force(&shapes::torus(24, 12, 1.0, 0.3), 24, true);
    check_against_brute_force(&shapes::cube(3), 20, true);
    check_against_brute_force(&shapes::terrain(12, 2.0, 0.3), 20, false);
}

#[test]
fn closed_surfaces_are_signed_inside_negative() {
    let sphere = Surface::from_mesh(&shapes::icosphere(3)).unwrap();
    let grid = ClosestPointGrid::build(
        &sphere,
        CptSettings {
            resolution: 32,
            ..Default::default()
        },
    );
    for (p, inside) in [
        (Vec3::ZERO, true),
        (Vec3::new(0.5, 0.2, -0.3), true),
        (Vec3::new(1.15, 0.0, 0.0), false),
        (Vec3::new(0.0, -1.1, 0.2), false),
    ] {
        let d = grid.sample(p).unwrap().distance;
        assert_eq!(d < 0.0, inside, "{p}: {d}");
    }
    // A box's edges and corners (pseudo-normals of edges and vertices).
    let cube = Surface::from_mesh(&shapes::cube(2)).unwrap();
    let grid = ClosestPointGrid::build(
        &cube,
        CptSettings {
            resolution: 20,
            ..Default::default()
        },
    );
    for p in [
        Vec3::splat(0.45),
        Vec3::new(0.45, 0.45, 0.0),
        Vec3::new(0.0, 0.0, 0.45),
    ] {
        assert!(grid.sample(p).unwrap().distance < 0.0, "{p} inside");
    }
    for p in [
        Vec3::splat(0.6),
        Vec3::new(0.6, 0.6, 0.0),
        Vec3::new(0.0, 0.0, 0.6),
    ] {
        assert!(grid.sample(p).unwrap().distance > 0.0, "{p} outside");
    }
}

#[test]
fn push_out_leaves_particles_outside() {
    let sphere = Surface::from_mesh(&shapes::icosphere(3)).unwrap();
    let grid = ClosestPointGrid::build(
        &sphere,
        CptSettings {
            resolution: 32,
            ..Default::default()
        },
    );
    let mut rng = Pcg64::seed_from_u64(3);
    for _ in 0..500 {
        let dir = common::random_point(
            &mut rng,
            Vec3::new(-1.0, -1.0, -1.0),
            Vec3::new(1.0, 1.0, 1.0),
        )
        .normalize_or(Vec3::X);
        let p = dir * rng.random_range(0.3..0.99);
        let out = grid.push_out(p, 0.0);
        let d = grid.sample(out).unwrap().distance;
        assert!(d >= 0.0, "{p} pushed to {out}: {d}");
        assert!(out.length() < 1.2, "pushed too far: {out}");
    }
    // Already outside: unchanged.
    assert_eq!(
        grid.push_out(Vec3::new(1.3, 0.0, 0.0), 0.0),
        Vec3::new(1.3, 0.0, 0.0)
    );
}

#[test]
fn the_build_does_not_depend_on_the_thread_count() {
    let sphere = Surface::from_mesh(&shapes::icosphere(2)).unwrap();
    let one = ClosestPointGrid::build(
        &sphere,
        CptSettings {
            resolution: 12,
            threads: 1,
            ..Default::default()
        },
    );
    let two = ClosestPointGrid::build(
        &sphere,
        CptSettings {
            resolution: 12,
            threads: 2,
            ..Default::default()
        },
    );
    let mut rng = Pcg64::seed_from_u64(5);
    for _ in 0..200 {
        let q = common::random_point(
            &mut rng,
            Vec3::new(-1.2, -1.2, -1.2),
            Vec3::new(1.2, 1.2, 1.2),
        );
        assert_eq!(one.sample(q), two.sample(q));
    }
    assert!(one.sample(Vec3::NAN).is_none());
}

#[test]
fn the_trilinear_gradient_matches_the_interpolated_field() {
    let surface = Surface::from_mesh(&shapes::icosphere(3)).unwrap();
    let grid = ClosestPointGrid::build(
        &surface,
        CptSettings {
            resolution: 32,
            ..Default::default()
        },
    );
    let mut rng = Pcg64::seed_from_u64(5);
    let h = 1e-3 * grid.cell_size();
    for _ in 0..500 {
        let p = Vec3::new(
            rng.random_range(-1.1..1.1),
            rng.random_range(-1.1..1.1),
            rng.random_range(-1.1..1.1),
        );
        let (d, g) = grid.distance_and_gradient(p).unwrap();
        assert_eq!(d, grid.distance(p).unwrap());
        // A one-sided difference inside the cell agrees with the analytic gradient.
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            let (Some(a), Some(b)) = (grid.distance(p + axis * h), grid.distance(p - axis * h))
            else {
                continue;
            };
            let numeric = (a - b) / (2.0 * h);
            // Skip points within h of a cell face, where the gradient jumps.
            let u = (p - grid.origin()) / grid.cell_size();
            let frac = u - u.floor();
            if frac.min_element() < 0.01 || frac.max_element() > 0.99 {
                continue;
            }
            assert!(
                (numeric - g.dot(axis)).abs() < 2e-2,
                "{numeric} vs {}",
                g.dot(axis)
            );
        }
    }
    // Off the grid: nothing.
    assert!(grid.distance_and_gradient(Vec3::splat(100.0)).is_none());
}

/// Fuzzing found it (surface_build): a box spanning nearly all of f32 overflowed the grid
/// size. Now it builds a coarse grid and answers without panicking.
#[test]
fn a_surface_spanning_the_f32_range_gets_a_grid() {
    let positions = [
        Vec3::new(-1.7e38, 0.0, 0.0),
        Vec3::new(1.7e38, 0.0, 0.0),
        Vec3::new(0.0, 1.7e38, 3.0),
    ];
    let surface = Surface::new(&positions, &[0, 1, 2]).unwrap();
    for margin_cells in [0, 3, u32::MAX] {
        let grid = ClosestPointGrid::build(
            &surface,
            CptSettings {
                resolution: 16,
                margin_cells,
                threads: 2,
            },
        );
        assert!(grid.dims().max_element() <= 16 + 2 * 16 + 2);
        let _ = grid.sample(Vec3::ZERO);
        let _ = grid.push_out(Vec3::ZERO, 0.1);
    }
}

/// Fuzzing found it (surface_build): a query far outside the grid saturated the cell index
/// and overflowed. Far queries are simply off the grid.
#[test]
fn far_queries_are_off_the_grid() {
    let surface = Surface::from_mesh(&shapes::icosphere(1)).unwrap();
    let grid = ClosestPointGrid::build(&surface, CptSettings::default());
    for q in [
        Vec3::splat(3e9),
        Vec3::new(1e30, 0.0, 0.0),
        Vec3::new(0.0, -1e38, 1e38),
    ] {
        assert!(grid.distance(q).is_none());
        assert!(grid.sample(q).is_none());
        assert!(grid.distance_and_gradient(q).is_none());
        assert_eq!(grid.push_out(q, 0.1), q);
    }
}
