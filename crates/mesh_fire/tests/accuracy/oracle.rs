//! The oracle's own error, on shapes with closed-form geodesic distance. The Steiner graph
//! is an upper bound, so each check also asserts it is never shorter than the truth.

use geodesic_oracle::{Source, SteinerGraph};
use glam::{DVec2, DVec3};
use mesh_fire::{TriangleMesh, shapes};

use super::harness::ORACLE_POINTS;

fn graph(mesh: &TriangleMesh) -> (Vec<DVec3>, SteinerGraph) {
    let pos: Vec<DVec3> = mesh.positions.iter().map(|p| p.as_dvec3()).collect();
    let faces: Vec<[u32; 3]> = mesh
        .indices
        .chunks_exact(3)
        .map(|f| [f[0], f[1], f[2]])
        .collect();
    let g = SteinerGraph::new(&pos, &faces, ORACLE_POINTS);
    (pos, g)
}

/// Largest error relative to the largest distance, asserting the bound holds (up to
/// rounding) at every vertex the truth reaches.
fn relative_error(found: &[f64], truth: impl Fn(usize) -> Option<f64>) -> f64 {
    let mut largest: f64 = 0.0;
    let mut worst: f64 = 0.0;
    for (v, &d) in found.iter().enumerate() {
        let Some(t) = truth(v) else { continue };
        assert!(d >= t - 1e-6, "vertex {v}: {d} below the exact {t}");
        largest = largest.max(t);
        worst = worst.max(d - t);
    }
    worst / largest
}

#[test]
fn plane_distances_are_straight_lines() {
    let mesh = shapes::jittered_grid(16, 2.0, 0.4, 7);
    let (pos, g) = graph(&mesh);
    let s = 100;
    let d = g.distances(&[Source::Vertex(s)]);
    let e = relative_error(&d.distance, |v| Some(pos[v].distance(pos[s as usize])));
    assert!(e < 4e-3, "plane: {e}");
}

#[test]
fn cylinder_distances_are_unrolled_straight_lines() {
    let (n, rows) = (24u32, 10u32);
    let mesh = shapes::cylinder(n, rows, 0.5, 2.0);
    let (pos, g) = graph(&mesh);
    let chord = pos[0].distance(pos[1]);
    let s = (4 * n + 3) as usize;
    let d = g.distances(&[Source::Vertex(s as u32)]);
    let e = relative_error(&d.distance, |v| {
        let di = (v as i64 % n as i64 - s as i64 % n as i64).rem_euclid(n as i64);
        let around = di.min(n as i64 - di) as f64 * chord;
        Some(around.hypot(pos[v].y - pos[s].y))
    });
    assert!(e < 4e-3, "cylinder: {e}");
}

#[test]
fn cone_distances_are_unrolled_straight_lines() {
    let (n, rows) = (16u32, 8u32);
    let mesh = shapes::cone(n, rows, 1.0, 1.5);
    let (pos, g) = graph(&mesh);
    // One face's angle at the apex; the sector unrolls with vertex i of a ring at i·alpha.
    let (a, b) = (pos[1] - pos[0], pos[2] - pos[0]);
    let alpha = a.angle_between(b);
    // Unrolled polar coordinates (radius, angle) of a vertex.
    let unrolled = |v: usize| {
        let phi = if v == 0 {
            0.0
        } else {
            ((v - 1) % n as usize) as f64 * alpha
        };
        (pos[v].distance(pos[0]), phi)
    };
    let total = n as f64 * alpha;
    for s in [0usize, 1 + 3 * n as usize + 5, 1 + 7 * n as usize] {
        let d = g.distances(&[Source::Vertex(s as u32)]);
        let e = relative_error(&d.distance, |v| {
            let ((r1, p1), (r2, p2)) = (unrolled(s), unrolled(v));
            // The shorter way round the sector, or through the apex.
            let dphi = (p1 - p2).abs();
            let dphi = dphi.min(total - dphi);
            Some(if dphi < std::f64::consts::PI {
                (r1 * r1 + r2 * r2 - 2.0 * r1 * r2 * dphi.cos())
                    .max(0.0)
                    .sqrt()
            } else {
                r1 + r2
            })
        });
        assert!(e < 4e-3, "cone from {s}: {e}");
    }
}

#[test]
fn sphere_distances_are_great_circles() {
    let mesh = shapes::icosphere(4);
    let (pos, g) = graph(&mesh);
    let d = g.distances(&[Source::Vertex(0)]);
    // A polyhedron is not the sphere: allow its own approximation on top.
    let e = relative_error(&d.distance, |v| {
        Some(pos[v].normalize().angle_between(pos[0].normalize()) * 0.995)
    });
    assert!(e < 1e-2, "sphere: {e}");
}

/// Shortest path in the plane around one axis-aligned square hole: straight, or through
/// its corners (a visibility graph).
fn around_square(p: DVec2, q: DVec2, lo: DVec2, hi: DVec2) -> f64 {
    // Does segment ab pass through the open square (shrunk a hair for rounding)? Clip it.
    let blocked = |a: DVec2, b: DVec2| {
        let (lo, hi) = (lo + 1e-7, hi - 1e-7);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, d, l, h) in [(a.x, b.x - a.x, lo.x, hi.x), (a.y, b.y - a.y, lo.y, hi.y)] {
            if d.abs() < 1e-15 {
                if p <= l || p >= h {
                    return false;
                }
            } else {
                let (u, v) = ((l - p) / d, (h - p) / d);
                t0 = t0.max(u.min(v));
                t1 = t1.min(u.max(v));
            }
        }
        t0 < t1
    };
    let nodes = [p, q, lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
    let mut dist = [f64::INFINITY; 6];
    dist[0] = 0.0;
    let mut done = [false; 6];
    for _ in 0..6 {
        let Some(u) = (0..6)
            .filter(|&i| !done[i])
            .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
        else {
            break;
        };
        done[u] = true;
        for w in 0..6 {
            if !done[w] && !blocked(nodes[u], nodes[w]) {
                dist[w] = dist[w].min(dist[u] + nodes[u].distance(nodes[w]));
            }
        }
    }
    dist[1]
}

#[test]
fn plane_with_a_square_hole_wraps_its_corners() {
    let mesh = shapes::grid_where(20, 20, 2.0, |x, z| x.abs() > 0.4 || z.abs() > 0.4);
    let (pos, g) = graph(&mesh);
    let used: std::collections::BTreeSet<u32> = mesh.indices.iter().copied().collect();
    let s = 20 * 21 / 2 + 3; // a vertex left of the hole
    let flat = |v: usize| DVec2::new(pos[v].x, pos[v].z);
    let (lo, hi) = (DVec2::splat(-0.4), DVec2::splat(0.4));
    let d = g.distances(&[Source::Vertex(s as u32)]);
    let e = relative_error(&d.distance, |v| {
        used.contains(&(v as u32))
            .then(|| around_square(flat(s), flat(v), lo, hi))
    });
    assert!(e < 4e-3, "holed plane: {e}");
    // The far side of the hole is reached round a corner, not straight through.
    let far = (0..pos.len())
        .filter(|v| used.contains(&(*v as u32)))
        .min_by(|&a, &b| {
            flat(a)
                .distance(DVec2::new(0.5, 0.0))
                .total_cmp(&flat(b).distance(DVec2::new(0.5, 0.0)))
        })
        .unwrap();
    assert!(d.distance[far] > flat(s).distance(flat(far)) + 0.1);
}

#[test]
fn nearest_source_labels_split_a_plane_in_half() {
    let mesh = shapes::grid(20, 20, 2.0);
    let (pos, g) = graph(&mesh);
    let (a, b) = (21 * 10 + 3, 21 * 10 + 17);
    let d = g.distances(&[Source::Vertex(a), Source::Vertex(b)]);
    for (v, p) in pos.iter().enumerate() {
        let (da, db) = (p.distance(pos[a as usize]), p.distance(pos[b as usize]));
        if (da - db).abs() > 0.05 {
            assert_eq!(d.nearest[v], usize::from(db < da), "vertex {v}");
        }
    }
}
