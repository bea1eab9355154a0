//! # geodesic_oracle
//!
//! A test oracle, independent of `mesh_fire`'s own geometry: the polyhedral geodesic
//! distance from a set of sources to every vertex of a triangle mesh, on a
//! **Steiner-point graph** (Lanthier, Maheshwari & Sack; Aleksandrov et al.).
//!
//! Each edge carries `k` evenly spaced Steiner points; the graph's nodes are the mesh
//! vertices and those points, and every pair of nodes on the boundary of one face is joined
//! by the straight segment across that face. Dijkstra on that graph gives, for each vertex,
//! the length of the shortest surface path that crosses edges only at Steiner points. That
//! is a real path on the surface, so the result is an **upper bound** on the exact geodesic
//! distance, and it converges to it as `k` grows (the error of one crossing is second order
//! in the snap distance `ℓ / (2(k + 1))`). The tests in `tests/known.rs` measure the error on
//! shapes with closed-form distances; with `k = 6` it is below 0.3% of the distance on planes,
//! cylinders, cones and spheres (a few times finer than the fire's tolerances).
//!
//! Works on any triangle soup given by shared vertex indices: boundaries, holes and
//! non-manifold edges (a path may go from any face of an edge to any other) are handled
//! alike, and degenerate faces are harmless. Paths do not bend at vertices of total angle
//! above 2π except through the vertex itself, which is what geodesics on polyhedra do.
//!
//! ```
//! use geodesic_oracle::{Source, SteinerGraph};
//! use glam::DVec3;
//! // One right triangle: the far corner is sqrt(2) from the first.
//! let pos = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0)];
//! let graph = SteinerGraph::new(&pos, &[[0, 1, 2]], 4);
//! let d = graph.distances(&[Source::Vertex(0)]);
//! assert!((d.distance[2] - 2f64.sqrt()).abs() < 1e-12);
//! ```
#![warn(missing_docs)]

use std::cmp::Ordering;
use std::collections::{BTreeMap, BinaryHeap};

use glam::DVec3;

/// Where a geodesic distance is measured from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Source {
    /// A mesh vertex.
    Vertex(u32),
    /// A point inside a face, by barycentric coordinates (summing to 1).
    Point {
        /// The face.
        face: u32,
        /// Barycentric coordinates of the point in that face.
        bary: [f64; 3],
    },
}

/// Distances to every vertex, with the nearest source of each.
#[derive(Clone, Debug, PartialEq)]
pub struct Distances {
    /// Per vertex: the shortest path length from any source (`INFINITY` where unreachable).
    pub distance: Vec<f64>,
    /// Per vertex: the index into the sources of the nearest one (`usize::MAX` where
    /// unreachable).
    pub nearest: Vec<usize>,
}

/// The Steiner-point graph of one mesh (module docs).
#[derive(Clone, Debug)]
pub struct SteinerGraph {
    vertices: usize,
    per_edge: usize,
    /// Node positions: vertices first, then `per_edge` points for every edge.
    node_pos: Vec<DVec3>,
    faces: Vec<[u32; 3]>,
    /// Per face, its three edge ids (edge `i` is opposite corner `i`).
    face_edges: Vec<[u32; 3]>,
    /// Faces around each vertex (CSR).
    vertex_faces_start: Vec<u32>,
    vertex_faces: Vec<u32>,
    /// Faces on each edge (CSR; more than two on a non-manifold edge).
    edge_faces_start: Vec<u32>,
    edge_faces: Vec<u32>,
}

#[derive(Clone, Copy, PartialEq)]
struct Entry(f64, u32);

impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        // Min-heap on distance, ties by node for a deterministic order.
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

fn csr(count: usize, pairs: &[(u32, u32)]) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; count + 1];
    for &(k, _) in pairs {
        start[k as usize + 1] += 1;
    }
    for i in 0..count {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut items = vec![0u32; pairs.len()];
    for &(k, v) in pairs {
        items[fill[k as usize] as usize] = v;
        fill[k as usize] += 1;
    }
    (start, items)
}

impl SteinerGraph {
    /// The graph of the mesh with vertex `positions` and `faces`, with `per_edge` Steiner
    /// points on every edge. Faces naming a vertex out of range are ignored.
    pub fn new(positions: &[DVec3], faces: &[[u32; 3]], per_edge: usize) -> Self {
        let vertices = positions.len();
        let faces: Vec<[u32; 3]> = faces
            .iter()
            .copied()
            .filter(|f| f.iter().all(|&v| (v as usize) < vertices))
            .collect();
        let mut edge_id: BTreeMap<(u32, u32), u32> = BTreeMap::new();
        let mut edges: Vec<(u32, u32)> = Vec::new();
        let mut face_edges = Vec::with_capacity(faces.len());
        let mut edge_face_pairs = Vec::new();
        let mut vertex_face_pairs = Vec::new();
        for (fi, f) in faces.iter().enumerate() {
            let mut ids = [0u32; 3];
            for (i, id) in ids.iter_mut().enumerate() {
                let (a, b) = (f[(i + 1) % 3], f[(i + 2) % 3]);
                let key = (a.min(b), a.max(b));
                *id = *edge_id.entry(key).or_insert_with(|| {
                    edges.push(key);
                    edges.len() as u32 - 1
                });
                edge_face_pairs.push((*id, fi as u32));
                vertex_face_pairs.push((f[i], fi as u32));
            }
            face_edges.push(ids);
        }
        let mut node_pos = positions.to_vec();
        for &(a, b) in &edges {
            let (pa, pb) = (positions[a as usize], positions[b as usize]);
            for j in 0..per_edge {
                let t = (j + 1) as f64 / (per_edge + 1) as f64;
                node_pos.push(pa.lerp(pb, t));
            }
        }
        let (vertex_faces_start, vertex_faces) = csr(vertices, &vertex_face_pairs);
        let (edge_faces_start, edge_faces) = csr(edges.len(), &edge_face_pairs);
        Self {
            vertices,
            per_edge,
            node_pos,
            faces,
            face_edges,
            vertex_faces_start,
            vertex_faces,
            edge_faces_start,
            edge_faces,
        }
    }

    /// Nodes of the graph (vertices and Steiner points).
    pub fn node_count(&self) -> usize {
        self.node_pos.len()
    }

    fn face_nodes(&self, face: u32, out: &mut Vec<u32>) {
        out.clear();
        out.extend_from_slice(&self.faces[face as usize]);
        for &e in &self.face_edges[face as usize] {
            let first = self.vertices + e as usize * self.per_edge;
            out.extend((first..first + self.per_edge).map(|n| n as u32));
        }
    }

    fn node_faces(&self, node: u32) -> &[u32] {
        let n = node as usize;
        let (start, items, k) = if n < self.vertices {
            (&self.vertex_faces_start, &self.vertex_faces, n)
        } else {
            let e = (n - self.vertices) / self.per_edge.max(1);
            (&self.edge_faces_start, &self.edge_faces, e)
        };
        &items[start[k] as usize..start[k + 1] as usize]
    }

    /// Geodesic distance from the nearest of `sources` to every vertex (Dijkstra over the
    /// graph; sources out of range are ignored).
    pub fn distances(&self, sources: &[Source]) -> Distances {
        let nodes = self.node_pos.len();
        let mut dist = vec![f64::INFINITY; nodes];
        let mut label = vec![usize::MAX; nodes];
        let mut heap = BinaryHeap::new();
        let mut around = Vec::new();
        for (s, source) in sources.iter().enumerate() {
            match *source {
                Source::Vertex(v) if (v as usize) < self.vertices && dist[v as usize] > 0.0 => {
                    dist[v as usize] = 0.0;
                    label[v as usize] = s;
                    heap.push(Entry(0.0, v));
                }
                Source::Point { face, bary } if (face as usize) < self.faces.len() => {
                    let f = self.faces[face as usize];
                    let p = self.node_pos[f[0] as usize] * bary[0]
                        + self.node_pos[f[1] as usize] * bary[1]
                        + self.node_pos[f[2] as usize] * bary[2];
                    self.face_nodes(face, &mut around);
                    for &w in &around {
                        let d = p.distance(self.node_pos[w as usize]);
                        if d < dist[w as usize] {
                            dist[w as usize] = d;
                            label[w as usize] = s;
                            heap.push(Entry(d, w));
                        }
                    }
                }
                _ => {}
            }
        }
        while let Some(Entry(d, u)) = heap.pop() {
            if d > dist[u as usize] {
                continue;
            }
            let pu = self.node_pos[u as usize];
            for &f in self.node_faces(u) {
                self.face_nodes(f, &mut around);
                for &w in &around {
                    let nd = d + pu.distance(self.node_pos[w as usize]);
                    if nd < dist[w as usize] {
                        dist[w as usize] = nd;
                        label[w as usize] = label[u as usize];
                        heap.push(Entry(nd, w));
                    }
                }
            }
        }
        dist.truncate(self.vertices);
        label.truncate(self.vertices);
        Distances {
            distance: dist,
            nearest: label,
        }
    }
}
