//! Straightest-geodesic tracer against analytic answers.

use std::f32::consts::{PI, TAU};

use glam::{DVec3, Vec3};
use mesh_fire::{Surface, SurfacePoint, TracePath, TraceStop, shapes};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

fn surface(mesh: &shapes::TriangleMesh) -> Surface {
    Surface::new(&mesh.positions, &mesh.indices).expect("valid mesh")
}

fn random_unit(rng: &mut Pcg64) -> Vec3 {
    loop {
        let v = Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let l = v.length();
        if l > 0.1 && l < 1.0 {
            return v / l;
        }
    }
}

#[test]
fn flat_plane_traces_are_straight_lines() {
    let plane = surface(&shapes::grid(40, 40, 4.0));
    let mut rng = Pcg64::seed_from_u64(1);
    let mut path = TracePath::default();
    for _ in 0..200 {
        let start = Vec3::new(
            rng.random_range(-1.0..1.0),
            0.0,
            rng.random_range(-1.0..1.0),
        );
        let a = rng.random_range(0.0..TAU);
        let dir = Vec3::new(a.cos(), 0.0, a.sin());
        let length = rng.random_range(0.01..0.99);
        let p = plane.closest_point(start).unwrap().point;
        let trace = plane.trace(p, dir, length, Some(&mut path)).unwrap();
        assert_eq!(trace.stop, TraceStop::Length);
        assert!((trace.advance.length - length).abs() < 1e-6);
        let end = plane.position(trace.end).unwrap();
        let expected = start + dir * length;
        assert!(
            end.distance(expected) < 1e-5 * length,
            "end {end} expected {expected} (length {length})"
        );
        assert!(trace.end_direction.distance(dir) < 1e-5);
        // Every polyline point lies on the line.
        for q in &path.points {
            let off = (*q - start) - dir * (*q - start).dot(dir);
            assert!(off.length() < 1e-5, "polyline point {q} off the line");
        }
        assert_eq!(path.faces.len(), path.points.len() - 1);
    }
}

#[test]
fn flat_plane_through_vertices_stays_straight() {
    // Along the quads' diagonal the path runs through grid vertices (flat: angle sum 2π).
    let plane = surface(&shapes::grid(10, 10, 1.0));
    let start = plane
        .closest_point(Vec3::new(-0.35, 0.0, -0.35))
        .unwrap()
        .point;
    let dir = Vec3::new(1.0, 0.0, 1.0).normalize();
    let trace = plane.trace(start, dir, 0.9, None).unwrap();
    assert!(trace.advance.vertex_crossings >= 5, "{:?}", trace.advance);
    let end = plane.position(trace.end).unwrap();
    assert!(end.distance(Vec3::new(-0.35, 0.0, -0.35) + dir * 0.9) < 1e-5);
}

#[test]
fn cube_wrap_returns_to_start() {
    let cube = surface(&shapes::cube(5));
    // Around the four sides x = ±0.5, z = ±0.5, at several heights and in both senses.
    for (y, sense) in [(0.05, 1.0), (-0.33, 1.0), (0.41, -1.0), (0.0123, -1.0)] {
        let start = Vec3::new(0.13, y, 0.5);
        let p = cube.closest_point(start).unwrap().point;
        let trace = cube.trace(p, Vec3::X * sense, 4.0, None).unwrap();
        assert_eq!(trace.stop, TraceStop::Length);
        assert!((trace.advance.length - 4.0).abs() < 1e-5);
        let end = cube.position(trace.end).unwrap();
        assert!(end.distance(start) < 1e-4, "y {y}: end {end}");
        assert!(trace.end_direction.distance(Vec3::X * sense) < 1e-4);
    }
}

#[test]
fn cube_diagonal_unfolds_onto_the_next_side() {
    // From the top face heading 45° toward the +x side: unfolding keeps the angle with
    // the shared edge, so on the side the path descends at 45°.
    let cube = surface(&shapes::cube(4));
    let start = Vec3::new(0.3, 0.5, 0.1);
    let dir = Vec3::new(1.0, 0.0, 1.0).normalize();
    let p = cube.closest_point(start).unwrap().point;
    let trace = cube.trace(p, dir, 0.2f32.hypot(0.2) + 0.1, None).unwrap();
    // 0.2·√2 reaches the edge x = 0.5 at z = 0.3; then 0.1 more at 45° down the side.
    let s = 0.1 / 2f32.sqrt();
    let expected = Vec3::new(0.5, 0.5 - s, 0.3 + s);
    let end = cube.position(trace.end).unwrap();
    assert!(
        end.distance(expected) < 1e-5,
        "end {end} expected {expected}"
    );
}

#[test]
fn open_cylinder_trace_is_the_unrolled_helix() {
    let (segments, radius, height) = (24u32, 1.0f32, 4.0f32);
    let cyl = surface(&shapes::cylinder(segments, 16, radius, height));
    // The prism unrolls to a strip whose width is the polygon's perimeter.
    let chord = 2.0 * radius * (PI / segments as f32).sin();
    let ring = |i: u32| {
        let a = TAU * (i % segments) as f32 / segments as f32;
        Vec3::new(radius * a.cos(), 0.0, radius * a.sin())
    };
    let unrolled = |s: f32, y: f32| {
        let s = s.rem_euclid(chord * segments as f32);
        let i = (s / chord).floor() as u32;
        let t = s / chord - i as f32;
        ring(i).lerp(ring(i + 1), t) + Vec3::Y * y
    };
    for alpha in [0.1f32, 0.35, 0.7, -0.25, 1.2] {
        let (s0, y0) = (0.37 * chord, 2.0);
        let start3 = unrolled(s0, y0);
        let p = cyl.closest_point(start3).unwrap().point;
        // Direction at angle alpha above the circumferential direction (increasing angle).
        let tangent = (ring(1) - ring(0)).normalize();
        let dir = tangent * alpha.cos() + Vec3::Y * alpha.sin();
        let length = (1.8 / alpha.sin().abs()).min(15.0);
        let trace = cyl.trace(p, dir, length, None).unwrap();
        assert_eq!(trace.stop, TraceStop::Length, "alpha {alpha}");
        let expected = unrolled(s0 + length * alpha.cos(), y0 + length * alpha.sin());
        let end = cyl.position(trace.end).unwrap();
        assert!(
            end.distance(expected) < 1e-4,
            "alpha {alpha}: end {end} expected {expected}"
        );
    }
}

#[test]
fn sphere_traces_follow_great_circles() {
    let sphere = surface(&shapes::icosphere(6));
    assert_eq!(sphere.face_count(), 81_920);
    let mut rng = Pcg64::seed_from_u64(7);
    let mut path = TracePath::default();
    let mut closures = Vec::new();
    let mut worst_plane = 0.0f32;
    for _ in 0..50 {
        let p = sphere.closest_point(random_unit(&mut rng)).unwrap();
        let tangent = sphere.tangent_at(p.point, random_unit(&mut rng)).unwrap();
        let start = p.position;
        let dir = sphere.tangent_direction_3d(&tangent);
        let trace = sphere.trace(p.point, dir, TAU, Some(&mut path)).unwrap();
        assert_eq!(trace.stop, TraceStop::Length);
        let end = sphere.position(trace.end).unwrap();
        closures.push(end.distance(start));
        let normal = start.cross(dir).normalize();
        for q in &path.points {
            worst_plane = worst_plane.max(q.dot(normal).abs());
        }
    }
    closures.sort_by(f32::total_cmp);
    let median = (closures[24] + closures[25]) / 2.0;
    let max = closures[49];
    eprintln!("sphere: median closure {median}, max {max}, max plane distance {worst_plane}");
    assert!(median <= 0.005, "median closure {median}");
    assert!(max <= 0.02, "max closure {max}");
    assert!(worst_plane <= 0.02, "plane distance {worst_plane}");
}

/// Position of a direction around the centre vertex of a `vertex_fan`: the angle from the
/// edge to ring vertex 1, accumulated through faces 0, 1, … (measured in 3-D, so
/// independent of the tracer's own frames).
fn fan_angle(mesh: &shapes::TriangleMesh, face: usize, toward: Vec3) -> f64 {
    let c = mesh.positions[0].as_dvec3();
    let angle = |a: DVec3, b: DVec3| a.angle_between(b);
    let mut total = 0.0;
    for f in 0..face {
        let t = &mesh.indices[3 * f..3 * f + 3];
        total += angle(
            mesh.positions[t[1] as usize].as_dvec3() - c,
            mesh.positions[t[2] as usize].as_dvec3() - c,
        );
    }
    let t = &mesh.indices[3 * face..3 * face + 3];
    total
        + angle(
            mesh.positions[t[1] as usize].as_dvec3() - c,
            toward.as_dvec3() - c,
        )
}

#[test]
fn vertex_crossing_leaves_with_equal_angles() {
    for (name, mesh, expect) in [
        ("flat", shapes::vertex_fan(7, 0.0, 0.0), 0),
        ("cone", shapes::vertex_fan(6, 0.6, 0.0), -1),
        ("saddle", shapes::vertex_fan(8, 0.0, 0.5), 1),
    ] {
        let s = surface(&mesh);
        let theta = s.angle_sum(0).unwrap();
        match expect {
            0 => assert!((theta - std::f64::consts::TAU).abs() < 1e-6),
            -1 => assert!(theta < std::f64::consts::TAU - 0.1),
            _ => assert!(theta > std::f64::consts::TAU + 0.1),
        }
        let ring = mesh.indices.len() / 3;
        for (face, bary) in [
            (0usize, [0.2f32, 0.5, 0.3]),
            (2, [0.4, 0.1, 0.5]),
            (ring - 1, [0.1, 0.45, 0.45]),
        ] {
            let start = SurfacePoint::new(face as u32, bary);
            let p0 = s.position(start).unwrap();
            let dir = mesh.positions[0] - p0;
            let mut path = TracePath::default();
            let trace = s
                .trace(start, dir, dir.length() + 0.3, Some(&mut path))
                .unwrap();
            assert_eq!(
                trace.advance.vertex_crossings, 1,
                "{name}: {:?}",
                trace.advance
            );
            let k = path
                .points
                .iter()
                .position(|q| q.distance(mesh.positions[0]) < 1e-6)
                .expect("passes the vertex");
            let before = fan_angle(&mesh, path.faces[k - 1] as usize, path.points[k - 1]);
            let after_face = path.faces[k] as usize;
            let after = fan_angle(&mesh, after_face, path.points[k + 1]);
            let left = (after - before).rem_euclid(theta);
            let right = theta - left;
            assert!(
                (left - right).abs() < 1e-4,
                "{name} from face {face}: left {left} right {right}"
            );
        }
    }
}

#[test]
fn boundary_stops_the_trace() {
    let plane = surface(&shapes::grid(8, 8, 2.0)); // [-1, 1]²
    let start = plane
        .closest_point(Vec3::new(0.3, 0.0, -0.2))
        .unwrap()
        .point;
    let dir = Vec3::new(1.0, 0.0, 0.5).normalize();
    let trace = plane.trace(start, dir, 5.0, None).unwrap();
    assert_eq!(trace.stop, TraceStop::Boundary);
    let to_edge = 0.7 / dir.x;
    assert!((trace.advance.length - to_edge).abs() < 1e-5);
    let end = plane.position(trace.end).unwrap();
    assert!((end.x - 1.0).abs() < 1e-6 && (end.z - (-0.2 + to_edge * dir.z)).abs() < 1e-5);
    // A boundary vertex stops it too.
    let corner = plane.closest_point(Vec3::new(0.5, 0.0, 0.5)).unwrap().point;
    let trace = plane
        .trace(corner, Vec3::new(1.0, 0.0, 1.0), 5.0, None)
        .unwrap();
    assert_eq!(trace.stop, TraceStop::Boundary);
    assert!((trace.advance.length - 0.5 * 2f32.sqrt()).abs() < 1e-5);
    // Pointing off the surface from a boundary edge: zero length.
    let on_edge = plane.closest_point(Vec3::new(1.0, 0.0, 0.1)).unwrap().point;
    let trace = plane.trace(on_edge, Vec3::X, 1.0, None).unwrap();
    assert_eq!(trace.stop, TraceStop::Boundary);
    assert!(trace.advance.length < 1e-6);
}

#[test]
fn trace_from_vertex_uses_normalised_polar_angle() {
    // On a cone of angle sum θ, directions spread evenly by polar angle leave at spacing
    // θ/n in the cone's own angle.
    let mesh = shapes::vertex_fan(6, 0.6, 0.0);
    let s = surface(&mesh);
    let theta = s.angle_sum(0).unwrap();
    let mut last: Option<f64> = None;
    for k in 0..6 {
        let a = TAU * k as f32 / 6.0 + 0.1;
        let dir = Vec3::new(a.cos(), 0.0, -a.sin());
        let mut path = TracePath::default();
        let trace = s.trace_from_vertex(0, dir, 0.3, Some(&mut path)).unwrap();
        assert_eq!(trace.stop, TraceStop::Length);
        let end = s.position(trace.end).unwrap();
        let pos = fan_angle(&mesh, *path.faces.last().unwrap() as usize, end);
        if let Some(prev) = last {
            let step = (pos - prev).rem_euclid(theta);
            assert!((step - theta / 6.0).abs() < 1e-4, "step {step}");
        }
        last = Some(pos);
        assert!((s.position(trace.end).unwrap().distance(mesh.positions[0]) - 0.3).abs() < 1e-5);
    }
}

#[test]
fn bad_queries_are_errors() {
    let plane = surface(&shapes::grid(2, 2, 1.0));
    assert!(
        plane
            .trace(SurfacePoint::new(99, [1.0, 0.0, 0.0]), Vec3::X, 1.0, None)
            .is_err()
    );
    assert!(
        plane
            .trace(SurfacePoint::new(0, [-0.5, 1.0, 0.5]), Vec3::X, 1.0, None)
            .is_err()
    );
    assert!(
        plane
            .trace(
                SurfacePoint::new(0, [f32::NAN, 1.0, 0.5]),
                Vec3::X,
                1.0,
                None
            )
            .is_err()
    );
    assert!(
        plane
            .trace(SurfacePoint::new(0, [0.3; 3]), Vec3::NAN, 1.0, None)
            .is_err()
    );
    assert!(
        plane
            .trace(SurfacePoint::new(0, [0.3; 3]), Vec3::Y, 1.0, None)
            .is_err()
    );
    assert!(
        plane
            .trace(SurfacePoint::new(0, [0.3; 3]), Vec3::X, -1.0, None)
            .is_err()
    );
    assert!(
        plane
            .trace(SurfacePoint::new(0, [0.3; 3]), Vec3::X, f32::INFINITY, None)
            .is_err()
    );
    assert!(plane.trace_from_vertex(1000, Vec3::X, 1.0, None).is_err());
    assert!(plane.closest_point(Vec3::new(f32::NAN, 0.0, 0.0)).is_err());
}

#[test]
fn boundary_vertex_fan_spans_the_whole_wedge() {
    // A corner of a grid split into two 45° triangles: the fan from one boundary edge to
    // the other is 90°, whichever face the vertex's numbering starts in.
    let mut mesh = shapes::grid(4, 4, 2.0);
    mesh.indices.clear();
    for k in 0..4u32 {
        for i in 0..4u32 {
            let a = k * 5 + i;
            mesh.indices
                .extend_from_slice(&[a, a + 5, a + 6, a, a + 6, a + 1]);
        }
    }
    let s = surface(&mesh);
    assert!((s.angle_sum(0).unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    let dirs: Vec<Vec3> = [0.0, 0.5, 1.0]
        .iter()
        .map(|&f| s.tangent_direction_3d(&s.tangent_at_vertex_fan(0, f).unwrap()))
        .collect();
    assert!(dirs[0].dot(Vec3::Z).abs() > 0.9999 || dirs[0].dot(Vec3::X).abs() > 0.9999);
    // (Directions leaving a vertex keep 1e-5 rad inside their face's corner.)
    assert!(
        dirs[0].dot(dirs[2]).abs() < 1e-4,
        "the two boundary edges: {dirs:?}"
    );
    assert!((dirs[1].dot(dirs[0]) - std::f32::consts::FRAC_1_SQRT_2).abs() < 1e-4);
}

/// Fuzzing found it (fire_step timed out on a mesh of tiny faces next to huge ones): a
/// caller can bound a trace's crossings, and fire steps do (`MAX_STEP_CROSSINGS`).
#[test]
fn advance_limited_stops_at_its_crossing_budget() {
    let s = Surface::from_mesh(&shapes::icosphere(3)).unwrap();
    let start = s.closest_point(Vec3::X).unwrap().point;
    let mut t = s.tangent_at(start, Vec3::Y).unwrap();
    let adv = s.advance_limited(&mut t, 100.0, None, 10);
    assert_eq!(adv.stop, TraceStop::CrossingLimit);
    assert_eq!(adv.edge_crossings + adv.vertex_crossings, 10);
    assert!(adv.length > 0.0 && adv.length < 1.0);
    // The end is a valid point.
    assert!(s.position(t.point).is_ok());
}

/// The bad-input table's "absurd lengths" row: a trace of length 1e30 stops at
/// `MAX_CROSSINGS` with a bounded path (fuzzing kept finding slow units before the limit
/// came down to a frame's worth of tracing).
#[test]
fn an_absurd_length_stops_at_the_crossing_limit_with_a_bounded_path() {
    let s = Surface::from_mesh(&shapes::icosphere(2)).unwrap();
    let start = s.closest_point(Vec3::X).unwrap().point;
    let mut path = TracePath::default();
    let trace = s.trace(start, Vec3::Y, 1e30, Some(&mut path)).unwrap();
    assert_eq!(trace.advance.stop, TraceStop::CrossingLimit);
    assert_eq!(
        trace.advance.edge_crossings + trace.advance.vertex_crossings,
        mesh_fire::MAX_CROSSINGS
    );
    assert!(path.points.len() <= mesh_fire::MAX_CROSSINGS as usize + 2);
    assert!(s.position(trace.end).is_ok_and(|p| p.is_finite()));
}

/// However a trace records its path (not at all, faces only, points and faces), it ends in
/// the same place heading the same way, to the bit, and crosses the same faces: the
/// in-face short move that only the first two take agrees with the tracing loop.
#[test]
fn every_kind_of_path_gives_the_same_trace() {
    let sphere = surface(&shapes::icosphere(4));
    let mut rng = Pcg64::seed_from_u64(11);
    let mut full = TracePath::default();
    let mut faces = TracePath::faces_only();
    let (mut short, mut crossing) = (0, 0);
    for _ in 0..2000 {
        let face = rng.random_range(0..sphere.face_count() as u32);
        let (u, v) = (
            rng.random_range(0.01..0.98f32),
            rng.random_range(0.01..0.98f32),
        );
        let (u, v) = if u + v < 0.99 {
            (u, v)
        } else {
            (1.0 - u, 1.0 - v)
        };
        let point = SurfacePoint::new(face, [1.0 - u - v, u, v]);
        let normal = sphere.face_normal(face).unwrap();
        let dir = random_unit(&mut rng).reject_from(normal);
        let Ok(start) = sphere.tangent_at(point, dir) else {
            continue;
        };
        // Mostly short moves, within a face or across an edge or two.
        let length = rng.random_range(0.0..0.1f32);
        let (mut a, mut b, mut c) = (start, start, start);
        let none = sphere.advance(&mut a, length, None);
        let with_faces = sphere.advance(&mut b, length, Some(&mut faces));
        let with_points = sphere.advance(&mut c, length, Some(&mut full));
        assert_eq!(none, with_faces);
        assert_eq!(none, with_points);
        for t in [b, c] {
            assert_eq!(t.point.face, a.point.face);
            assert_eq!(
                t.point.bary.map(f32::to_bits),
                a.point.bary.map(f32::to_bits)
            );
            assert_eq!(
                t.dir.to_array().map(f32::to_bits),
                a.dir.to_array().map(f32::to_bits)
            );
        }
        assert_eq!(faces.faces, full.faces);
        assert!(faces.points.is_empty());
        assert_eq!(full.points.len(), full.faces.len() + 1);
        if none.crossings() == 0 {
            short += 1;
        } else {
            crossing += 1;
        }
    }
    assert!(
        short > 200 && crossing > 200,
        "{short} in-face, {crossing} crossing"
    );
}
