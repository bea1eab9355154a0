//! Surface construction: validation, welding, diagnostics, angles, closest points.

mod common;

use std::f64::consts::{PI, TAU};

use glam::Vec3;
use mesh_fire::{Surface, SurfaceError, SurfacePoint, VertexKind, shapes};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

#[test]
fn invalid_input_is_an_error() {
    let quad = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
    assert!(matches!(
        Surface::new(&[], &[0, 1, 2]),
        Err(SurfaceError::Empty { .. })
    ));
    assert!(matches!(
        Surface::new(&quad, &[]),
        Err(SurfaceError::Empty { .. })
    ));
    assert!(matches!(
        Surface::new(&quad, &[0, 1]),
        Err(SurfaceError::IndexCount(2))
    ));
    assert!(matches!(
        Surface::new(&quad, &[0, 1, 2, 0, 2, 4]),
        Err(SurfaceError::IndexOutOfRange {
            index: 4,
            face: 1,
            ..
        })
    ));
    let mut bad = quad;
    bad[2].y = f32::NAN;
    assert!(matches!(
        Surface::new(&bad, &[0, 1, 2]),
        Err(SurfaceError::NonFinitePosition { vertex: 2, .. })
    ));
    bad[2].y = f32::INFINITY;
    assert!(matches!(
        Surface::new(&bad, &[0, 1, 2]),
        Err(SurfaceError::NonFinitePosition { .. })
    ));
    // Only degenerate faces: nothing to trace.
    let line = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
    assert!(matches!(
        Surface::new(&line, &[0, 1, 2]),
        Err(SurfaceError::AllFacesDegenerate(1))
    ));
}

#[test]
fn welding_keeps_the_input_map() {
    let cube = shapes::cube(3);
    let s = Surface::new(&cube.positions, &cube.indices).unwrap();
    let d = s.diagnostics();
    assert_eq!(d.input_vertices, 6 * 16);
    assert_eq!(d.vertices, 6 * 9 + 2); // V = F/2 + 2 for a closed triangulated sphere
    assert_eq!(d.welded_vertices, 6 * 16 - 56);
    assert!(d.is_clean() && d.is_closed(), "{d:?}");
    for (i, &p) in cube.positions.iter().enumerate() {
        let v = s.input_vertex_to_vertex(i as u32).unwrap();
        assert_eq!(s.vertex_position(v).unwrap(), p);
    }
    // Cube corners: three right angles.
    let corner = s.input_vertex_to_vertex(0).unwrap();
    assert!((s.angle_sum(corner).unwrap() - 1.5 * PI).abs() < 1e-9);
    // -0.0 and 0.0 weld.
    let tris = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::X,
        Vec3::Y,
        Vec3::new(-0.0, 0.0, -0.0),
        Vec3::Y,
        Vec3::NEG_X,
    ];
    let s = Surface::new(&tris, &[0, 1, 2, 3, 4, 5]).unwrap();
    assert_eq!(s.vertex_count(), 4);
    assert_eq!(s.neighbour(0, 0).map(|(g, _)| g), None);
    assert!(
        s.neighbour(0, 1).is_some(),
        "the two triangles share the edge (0,0,0)-(0,1,0)"
    );
}

#[test]
fn diagnostics_report_ugly_meshes() {
    // A fan of three triangles on one edge (non-manifold), a bowtie vertex, a degenerate
    // face, an unused vertex and a flipped triangle.
    let p = vec![
        Vec3::ZERO,                 // 0
        Vec3::X,                    // 1
        Vec3::new(0.5, 1.0, 0.0),   // 2
        Vec3::new(0.5, -1.0, 0.0),  // 3
        Vec3::new(0.5, 0.0, 1.0),   // 4
        Vec3::new(-1.0, 1.0, 5.0),  // 5 bowtie wing
        Vec3::new(-1.0, -1.0, 5.0), // 6
        Vec3::new(9.0, 9.0, 9.0),   // 7 unused
        Vec3::new(2.0, 0.0, 0.0),   // 8 collinear with 0, 1
    ];
    let idx = [
        0, 1, 2, // three faces on edge 0-1
        1, 0, 3, //
        0, 1, 4, //
        0, 5, 6, // bowtie at vertex 0 (separate fan)
        0, 1, 8, // degenerate (collinear)
    ];
    let s = Surface::new(&p, &idx).unwrap();
    let d = s.diagnostics();
    assert_eq!(d.non_manifold_edges, 1, "{d:?}");
    assert_eq!(d.non_manifold_edge_examples, vec![[0, 1]]);
    assert_eq!(d.degenerate_faces, 1);
    assert_eq!(d.degenerate_face_examples, vec![4]);
    assert_eq!(d.unused_vertices, 1);
    assert_eq!(d.unused_vertex_examples, vec![7]);
    assert!(d.non_manifold_vertices >= 1);
    assert_eq!(s.vertex_kind(0), Some(VertexKind::NonManifold));
    assert!(s.is_degenerate(4));
    assert!(d.warning().unwrap().contains("degenerate"));

    // Inconsistent winding across one edge: reported, and the edge still connects.
    let quad = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
    let s = Surface::new(&quad, &[0, 1, 2, 0, 3, 2]).unwrap();
    assert_eq!(s.diagnostics().inconsistent_winding_edges, 1);
    assert!(s.neighbour(0, 1).is_some());
}

#[test]
fn angle_sums_and_vertex_kinds() {
    let plane = shapes::grid(4, 4, 1.0);
    let s = Surface::new(&plane.positions, &plane.indices).unwrap();
    let centre = s.closest_point(Vec3::ZERO).unwrap();
    let f = s.face(centre.point.face).unwrap();
    let v = f[centre.point.bary.iter().position(|&b| b > 0.99).unwrap()];
    assert_eq!(s.vertex_kind(v), Some(VertexKind::Interior));
    assert!((s.angle_sum(v).unwrap() - TAU).abs() < 1e-9);
    assert_eq!(s.vertex_kind(0), Some(VertexKind::Boundary));
    let sphere = shapes::icosphere(3);
    let s = Surface::new(&sphere.positions, &sphere.indices).unwrap();
    let total: f64 = (0..s.vertex_count() as u32)
        .map(|v| TAU - s.angle_sum(v).unwrap())
        .sum();
    assert!((total - 4.0 * PI).abs() < 1e-6, "Gauss-Bonnet: {total}"); // χ = 2
}

#[test]
fn closest_point_matches_brute_force() {
    let mesh = shapes::terrain(24, 2.0, 0.3);
    let s = Surface::new(&mesh.positions, &mesh.indices).unwrap();
    let mut rng = Pcg64::seed_from_u64(3);
    for _ in 0..300 {
        let q = Vec3::new(
            rng.random_range(-1.5..1.5),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.5..1.5),
        );
        let hit = s.closest_point(q).unwrap();
        let brute = mesh
            .indices
            .chunks(3)
            .map(|t| {
                common::triangle_distance(
                    q,
                    mesh.positions[t[0] as usize],
                    mesh.positions[t[1] as usize],
                    mesh.positions[t[2] as usize],
                )
            })
            .fold(f32::INFINITY, f32::min);
        assert!(
            (hit.distance - brute).abs() < 1e-5,
            "bvh {} brute {brute}",
            hit.distance
        );
        assert!((s.position(hit.point).unwrap().distance(q) - hit.distance).abs() < 1e-5);
        assert!(hit.point.bary.iter().all(|&b| (0.0..=1.0).contains(&b)));
    }
    // Huge coordinates stay finite.
    let far = s.closest_point(Vec3::splat(1e20)).unwrap();
    assert!(far.distance.is_finite() && far.distance > 1e19);
}

#[test]
fn huge_and_tiny_meshes_build() {
    let tri = [Vec3::ZERO, Vec3::X * 1e20, Vec3::Y * 1e20];
    let s = Surface::new(&tri, &[0, 1, 2]).unwrap();
    assert_eq!(s.face_count(), 1);
    assert!(
        s.position(SurfacePoint::new(0, [0.2, 0.3, 0.5]))
            .unwrap()
            .is_finite()
    );
    let t = s
        .trace(SurfacePoint::new(0, [0.2, 0.3, 0.5]), Vec3::X, 1e19, None)
        .unwrap();
    assert!(t.advance.length > 0.0 && t.advance.length.is_finite());
    let tiny = [Vec3::ZERO, Vec3::X * 1e-20, Vec3::Y * 1e-20];
    // 1e-20 squared underflows f32 but not f64: still a valid triangle.
    let s = Surface::new(&tiny, &[0, 1, 2]).unwrap();
    assert!(!s.is_degenerate(0));
}

/// Fuzzing found it (surface_build): on a triangle with coordinates up to 1e38, the closest
/// point's f64 barycentrics rounded to -1.9e-28, an invalid point. Closest points are now
/// always valid.
#[test]
fn closest_points_on_huge_triangles_are_valid_points() {
    let positions = [
        Vec3::new(-0.58, 4.59e27, -0.58),
        Vec3::new(-0.58, -0.58, 4.0),
        Vec3::new(4.0, -0.58, 4.0),
        Vec3::new(4.0, -0.867, 3.997),
        Vec3::new(-1.7e38, -0.58, -0.58),
    ];
    let surface = Surface::new(&positions, &[4, 3, 0, 0, 1, 2]).unwrap();
    for q in [
        Vec3::ZERO,
        Vec3::splat(1e30),
        Vec3::new(-1e38, 0.0, 0.0),
        Vec3::Y * 1e27,
    ] {
        let c = surface.closest_point(q).unwrap();
        assert!(surface.position(c.point).is_ok(), "{c:?}");
        let among = surface.closest_point_among(q, &[0, 1]).unwrap();
        assert!(surface.position(among.point).is_ok(), "{among:?}");
    }
}
