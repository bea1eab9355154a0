//! Procedural test and demo meshes: planes, spheres, boxes, cylinders, tori, terrain.
//!
//! Each returns a [`TriangleMesh`] (a triangle soup with outward, counter-clockwise
//! winding), the same shape of data a Bevy `Mesh` or a file loader provides, so tests,
//! benchmarks and examples exercise the same [`crate::Surface::new`] path as real meshes.

use std::collections::HashMap;
use std::f32::consts::TAU;

use glam::Vec3;

pub use crate::mesh::TriangleMesh;

/// A square of side `size` in the xz plane (y = 0, normal +y), centred at the origin, with
/// `nx × nz` quads split into two triangles each.
///
/// ```
/// let plane = mesh_fire::shapes::grid(3, 2, 1.0);
/// assert_eq!(plane.positions.len(), 12);
/// assert_eq!(plane.triangle_count(), 12);
/// ```
pub fn grid(nx: u32, nz: u32, size: f32) -> TriangleMesh {
    heightfield(nx, nz, size, |_, _| 0.0)
}

/// Like [`grid`] but with `y = height(x, z)`.
pub fn heightfield(nx: u32, nz: u32, size: f32, height: impl Fn(f32, f32) -> f32) -> TriangleMesh {
    let (nx, nz) = (nx.max(1), nz.max(1));
    let mut positions = Vec::with_capacity(((nx + 1) * (nz + 1)) as usize);
    for k in 0..=nz {
        for i in 0..=nx {
            let x = size * (i as f32 / nx as f32 - 0.5);
            let z = size * (k as f32 / nz as f32 - 0.5);
            positions.push(Vec3::new(x, height(x, z), z));
        }
    }
    let mut indices = Vec::with_capacity((nx * nz * 6) as usize);
    let id = |i: u32, k: u32| k * (nx + 1) + i;
    for k in 0..nz {
        for i in 0..nx {
            let (v00, v10, v01, v11) = (id(i, k), id(i + 1, k), id(i, k + 1), id(i + 1, k + 1));
            indices.extend_from_slice(&[v00, v01, v10, v10, v01, v11]);
        }
    }
    TriangleMesh { positions, indices }
}

/// Bumpy terrain: a [`heightfield`] of summed sines, amplitude `amplitude`.
pub fn terrain(n: u32, size: f32, amplitude: f32) -> TriangleMesh {
    heightfield(n, n, size, |x, z| {
        let (u, v) = (x / size * TAU, z / size * TAU);
        amplitude
            * (0.5 * (3.0 * u).sin() * (2.0 * v).cos()
                + 0.3 * (7.0 * u + 5.0 * v).sin()
                + 0.2 * (13.0 * v).cos())
    })
}

/// The unit icosphere: an icosahedron subdivided `subdivisions` times (20·4ⁿ faces), with
/// vertices projected onto the unit sphere.
///
/// ```
/// assert_eq!(mesh_fire::shapes::icosphere(2).triangle_count(), 320);
/// ```
pub fn icosphere(subdivisions: u32) -> TriangleMesh {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        // The cache is only looked up, never iterated, so numbering stays deterministic.
        let mut midpoint: HashMap<(u32, u32), u32> = HashMap::new();
        let mut mid = |a: u32, b: u32, positions: &mut Vec<Vec3>| {
            *midpoint.entry((a.min(b), a.max(b))).or_insert_with(|| {
                positions.push(((positions[a as usize] + positions[b as usize]) * 0.5).normalize());
                positions.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, b, c] in faces {
            let ab = mid(a, b, &mut positions);
            let bc = mid(b, c, &mut positions);
            let ca = mid(c, a, &mut positions);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    TriangleMesh {
        positions,
        indices: faces.into_iter().flatten().collect(),
    }
}

/// The cube `[-0.5, 0.5]³`, each side an `n × n` grid. Sides carry their own copies of the
/// shared edge vertices (as exported meshes do); [`crate::Surface`] welds them.
pub fn cube(n: u32) -> TriangleMesh {
    let n = n.max(1);
    let coord = |i: u32| i as f32 / n as f32 - 0.5;
    // (normal, u, v) with u × v = normal, so every side winds outward.
    let sides = [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::Z, Vec3::X),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::Y, Vec3::X),
    ];
    let mut mesh = TriangleMesh::default();
    for (normal, u, v) in sides {
        let base = mesh.positions.len() as u32;
        for j in 0..=n {
            for i in 0..=n {
                mesh.positions
                    .push(normal * 0.5 + u * coord(i) + v * coord(j));
            }
        }
        let id = |i: u32, j: u32| base + j * (n + 1) + i;
        for j in 0..n {
            for i in 0..n {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                mesh.indices.extend_from_slice(&[a, b, c, a, c, d]);
            }
        }
    }
    mesh
}

/// An open cylinder (no caps) of radius `radius` around the y axis from `y = 0` to
/// `y = height`: a prism with `segments` sides and `rows` rings of quads.
pub fn cylinder(segments: u32, rows: u32, radius: f32, height: f32) -> TriangleMesh {
    let (segments, rows) = (segments.max(3), rows.max(1));
    let mut mesh = TriangleMesh::default();
    for k in 0..=rows {
        for i in 0..segments {
            let a = TAU * i as f32 / segments as f32;
            let y = height * k as f32 / rows as f32;
            mesh.positions
                .push(Vec3::new(radius * a.cos(), y, radius * a.sin()));
        }
    }
    ring_quads(&mut mesh.indices, 0..rows, segments, |i, k| {
        k * segments + i % segments
    });
    mesh
}

/// Two triangles for each quad between rings `k` and `k + 1` of `rows`, `segments` around,
/// vertex `id(i, k)` (wrapping in `i`).
fn ring_quads(
    indices: &mut Vec<u32>,
    rows: std::ops::Range<u32>,
    segments: u32,
    id: impl Fn(u32, u32) -> u32,
) {
    for k in rows {
        for i in 0..segments {
            let (v00, v10, v01, v11) = (id(i, k), id(i + 1, k), id(i, k + 1), id(i + 1, k + 1));
            indices.extend_from_slice(&[v00, v01, v10, v10, v01, v11]);
        }
    }
}

/// A torus around the y axis: tube radius `minor` at distance `major`, `rings × sides` quads.
pub fn torus(rings: u32, sides: u32, major: f32, minor: f32) -> TriangleMesh {
    let (rings, sides) = (rings.max(3), sides.max(3));
    let mut mesh = TriangleMesh::default();
    for i in 0..rings {
        let u = TAU * i as f32 / rings as f32;
        for j in 0..sides {
            let v = TAU * j as f32 / sides as f32;
            let r = major + minor * v.cos();
            mesh.positions
                .push(Vec3::new(r * u.cos(), minor * v.sin(), r * u.sin()));
        }
    }
    let id = |i: u32, j: u32| (i % rings) * sides + j % sides;
    for i in 0..rings {
        for j in 0..sides {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            mesh.indices.extend_from_slice(&[a, d, b, b, d, c]);
        }
    }
    mesh
}

/// A fan of `ring` triangles around one centre vertex (index 0) at height `apex`; ring
/// vertex `i` sits on the unit circle in the xz plane at height `wave · (−1)ⁱ`.
///
/// `apex > 0, wave = 0` makes a cone vertex (angle sum < 2π), `apex = 0, wave ≠ 0` with an
/// even ring a saddle (angle sum > 2π), and both zero a flat vertex.
pub fn vertex_fan(ring: u32, apex: f32, wave: f32) -> TriangleMesh {
    let ring = ring.max(3);
    let mut mesh = TriangleMesh {
        positions: vec![Vec3::new(0.0, apex, 0.0)],
        indices: Vec::new(),
    };
    for i in 0..ring {
        let a = TAU * i as f32 / ring as f32;
        let y = if i % 2 == 0 { wave } else { -wave };
        mesh.positions.push(Vec3::new(a.cos(), y, -a.sin()));
    }
    for i in 0..ring {
        mesh.indices
            .extend_from_slice(&[0, 1 + i, 1 + (i + 1) % ring]);
    }
    mesh
}

/// An open cone (a pyramid with `segments` sides, no base) with its apex at
/// `(0, height, 0)` over a rim of radius `radius` in the xz plane, `rows` rings from apex to
/// rim. Vertex 0 is the apex (total angle below 2π).
pub fn cone(segments: u32, rows: u32, radius: f32, height: f32) -> TriangleMesh {
    let (segments, rows) = (segments.max(3), rows.max(1));
    let mut mesh = TriangleMesh {
        positions: vec![Vec3::new(0.0, height, 0.0)],
        indices: Vec::new(),
    };
    for k in 1..=rows {
        let s = k as f32 / rows as f32;
        for i in 0..segments {
            let a = TAU * i as f32 / segments as f32;
            mesh.positions.push(Vec3::new(
                s * radius * a.cos(),
                height * (1.0 - s),
                s * radius * a.sin(),
            ));
        }
    }
    let id = |i: u32, k: u32| 1 + (k - 1) * segments + i % segments;
    for i in 0..segments {
        mesh.indices.extend_from_slice(&[0, id(i, 1), id(i + 1, 1)]);
    }
    ring_quads(&mut mesh.indices, 1..rows, segments, id);
    mesh
}

/// A [`grid`] with the quads whose centre fails `keep(x, z)` left out: planes with holes,
/// L- and U-shaped domains. Vertices of left-out quads stay in the list, unreferenced.
///
/// ```
/// // A square with a square hole in the middle.
/// let holed = mesh_fire::shapes::grid_where(8, 8, 2.0, |x, z| x.abs() > 0.5 || z.abs() > 0.5);
/// assert_eq!(holed.triangle_count(), 2 * (64 - 16));
/// ```
pub fn grid_where(nx: u32, nz: u32, size: f32, keep: impl Fn(f32, f32) -> bool) -> TriangleMesh {
    let mut mesh = grid(nx, nz, size);
    let positions = &mesh.positions;
    let mut kept = Vec::with_capacity(mesh.indices.len());
    for quad in mesh.indices.chunks_exact(6) {
        // Both triangles of a quad share its diagonal; its midpoint is the quad's centre.
        let centre = (positions[quad[1] as usize] + positions[quad[2] as usize]) * 0.5;
        if keep(centre.x, centre.z) {
            kept.extend_from_slice(quad);
        }
    }
    mesh.indices = kept;
    mesh
}

/// A [`grid`] whose interior vertices are moved in the plane by up to `jitter` (a fraction
/// of the spacing, below one half so no triangle flips) in a direction drawn from `seed`:
/// irregular triangles, slivers among them, on a plane (geodesics stay straight lines).
pub fn jittered_grid(n: u32, size: f32, jitter: f32, seed: u64) -> TriangleMesh {
    use rand::{RngExt, SeedableRng};
    let n = n.max(1);
    let mut mesh = grid(n, n, size);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let step = size / n as f32;
    let jitter = jitter.clamp(0.0, 0.49) * step;
    for k in 0..=n {
        for i in 0..=n {
            let (dx, dz): (f32, f32) = (rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            if i > 0 && i < n && k > 0 && k < n {
                let p = &mut mesh.positions[(k * (n + 1) + i) as usize];
                p.x += dx * jitter;
                p.z += dz * jitter;
            }
        }
    }
    mesh
}

/// A plane of side `size` whose columns are `ratio` times narrower for `x < 0` than for
/// `x > 0` (a fine region next to a coarse one, graded over a few columns), `n` rows.
pub fn graded_grid(n: u32, size: f32, ratio: f32) -> TriangleMesh {
    let n = n.max(2);
    let ratio = ratio.max(1.0);
    // Column widths: fine on the left half, coarse on the right, doubling across the seam.
    let mut widths = Vec::new();
    let (fine, coarse) = (1.0, ratio);
    let mut left = 0.0;
    while left < 0.5 * n as f32 * coarse {
        widths.push(fine);
        left += fine;
    }
    let mut w = fine;
    let mut right = 0.0;
    while right < 0.5 * n as f32 * coarse {
        w = (w * 2.0).min(coarse);
        widths.push(w);
        right += w;
    }
    let total: f32 = widths.iter().sum();
    let mut xs = vec![0.0f32];
    for w in &widths {
        let last = *xs.last().unwrap_or(&0.0);
        xs.push(last + w);
    }
    let nx = widths.len() as u32;
    let mut mesh = grid(nx, n, size);
    for k in 0..=n {
        for (i, x) in xs.iter().enumerate() {
            mesh.positions[(k * (nx + 1)) as usize + i].x = size * (x / total - 0.5);
        }
    }
    mesh
}

/// A unit [`icosphere`] with thin protrusions ("fingers", "ears"): for each
/// `(direction, half_angle, length)` the cap of that angular radius around `direction` is
/// pulled out into a tube of `length` with a rounded tip. A cap only a few edges across
/// makes a finger a few edges across, as on scanned animals.
pub fn sphere_with_fingers(subdivisions: u32, fingers: &[(Vec3, f32, f32)]) -> TriangleMesh {
    let mut mesh = icosphere(subdivisions);
    for p in &mut mesh.positions {
        for &(dir, half_angle, length) in fingers {
            let u = dir.normalize_or(Vec3::Y);
            let theta = p.dot(u).clamp(-1.0, 1.0).acos();
            if theta < half_angle && half_angle > 0.0 {
                let s = theta / half_angle;
                let q = (*p - u * p.dot(u)).normalize_or_zero();
                *p = u * (half_angle.cos() + length * (1.0 - s * s))
                    + q * half_angle.sin() * s.sqrt();
                break;
            }
        }
    }
    mesh
}

/// Three square sheets of `n × n` quads, side `size`, meeting along one edge (the z axis
/// from `-size/2` to `size/2`): two lie flat in the xz plane, one stands up. That edge is
/// non-manifold (three faces share each of its segments).
pub fn t_junction(n: u32, size: f32) -> TriangleMesh {
    let n = n.max(1);
    let mut mesh = TriangleMesh::default();
    // (direction away from the shared edge) for each sheet; the edge runs along z.
    for away in [Vec3::NEG_X, Vec3::X, Vec3::Y] {
        let base = mesh.positions.len() as u32;
        for k in 0..=n {
            for i in 0..=n {
                let z = size * (k as f32 / n as f32 - 0.5);
                mesh.positions
                    .push(away * (size * i as f32 / n as f32) + Vec3::Z * z);
            }
        }
        let id = |i: u32, k: u32| base + k * (n + 1) + i;
        for k in 0..n {
            for i in 0..n {
                mesh.indices.extend_from_slice(&[
                    id(i, k),
                    id(i + 1, k),
                    id(i, k + 1),
                    id(i + 1, k),
                    id(i + 1, k + 1),
                    id(i, k + 1),
                ]);
            }
        }
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Surface;

    #[test]
    fn shapes_are_clean_and_outward() {
        for (mesh, closed, is_torus) in [
            (grid(5, 3, 2.0), false, false),
            (icosphere(2), true, false),
            (cube(3), true, false),
            (cylinder(12, 4, 1.0, 2.0), false, false),
            (cone(12, 4, 1.0, 1.5), false, false),
            (torus(12, 8, 1.0, 0.3), true, true),
            (vertex_fan(6, 0.5, 0.0), false, false),
        ] {
            let s = Surface::new(&mesh.positions, &mesh.indices).unwrap();
            let d = s.diagnostics();
            assert!(d.is_clean(), "{d:?}");
            assert_eq!(d.is_closed(), closed, "{d:?}");
            // Outward: for closed shapes the normals point away from the centroid.
            if closed {
                for f in 0..s.face_count() as u32 {
                    let c = s
                        .position(crate::SurfacePoint::new(f, [1.0 / 3.0; 3]))
                        .unwrap();
                    let n = s.face_normal(f).unwrap();
                    let radial = if is_torus {
                        c - Vec3::new(c.x, 0.0, c.z).normalize()
                    } else {
                        c
                    };
                    assert!(n.dot(radial) > 0.0, "face {f} winds inward");
                }
            }
        }
    }
}
