//! The surface a fire burns on: welded topology and the geometry the tracer needs.
//!
//! A [`Surface`] is built once from a triangle soup (positions + indices, the way Bevy and
//! every file format hand them over). Building it
//!
//! 1. validates the input (typed [`SurfaceError`]s for empty input, NaN/inf coordinates,
//!    out-of-range indices, index counts that are not a multiple of 3);
//! 2. welds bit-identical positions (`-0.0 == 0.0`) so that split vertices (UV seams, flat
//!    shading) are stitched back into one topology, keeping the map back to the caller's
//!    vertex order ([`Surface::input_vertex_to_vertex`]);
//! 3. builds face adjacency (a twin per face edge) and reports what is ugly about the mesh in
//!    [`SurfaceDiagnostics`]: boundary and non-manifold edges, non-manifold vertices,
//!    degenerate faces, unused vertices, edges whose two faces disagree on winding;
//! 4. precomputes, per face, a 2-D isometric frame with the gradients of the barycentric
//!    coordinates, and per edge the 2×2 unfolding map into the neighbouring face, so that
//!    crossing an edge in the geodesic tracer is one matrix-vector product and no
//!    trigonometry;
//! 5. computes corner angles and vertex angle sums (for the equal-angle vertex rule);
//! 6. builds a BVH (bounding-volume hierarchy) for closest-surface-point queries.
//!
//! # Fallbacks for ugly meshes (documented, tested)
//! | input | outcome |
//! |---|---|
//! | degenerate face (zero area, repeated corner) | kept (face ids stay stable) but skipped: not traceable, not in the BVH, its edges do not connect its neighbours |
//! | non-manifold edge (3+ faces) | a boundary for every face on it, for tracing |
//! | inconsistent winding across an edge | handled: the unfolding map is then a reflection |
//! | duplicated positions | welded (exact match) |
//! | unreferenced vertices | reported, no data attached |
//!
//! # Precision
//! Positions arrive as `f32` (Bevy's and the file formats' type) but every derived quantity
//! (frames, gradients, unfolding maps, angles, BVH distances) is computed and stored in
//! `f64`. Two reasons: squared lengths of coordinates around 1e20 overflow `f32`, and a
//! geodesic crosses thousands of edges, each adding a rounding error to its direction, so
//! the extra 29 bits keep long traces on great circles. The public [`SurfacePoint`] stores
//! `f32` barycentrics: compact for fronts and particles, and more than precise enough to
//! name a place (1e-7 of a face's size).

use glam::{DMat2, DVec2, DVec3, Vec3};
use thiserror::Error;

use crate::spatial::Bvh;

/// Marks "no neighbour" in the packed adjacency.
pub(crate) const NO_TWIN: u32 = u32::MAX;
/// Faces are addressed with 29 bits in the packed adjacency (edge index and order bit take 3).
pub const MAX_FACES: usize = (1 << 29) - 1;
/// A face whose doubled area is below this fraction of its longest squared edge is degenerate.
const DEGENERATE_RELATIVE_AREA: f64 = 1e-12;
/// How many examples each diagnostics list keeps.
const EXAMPLES: usize = 8;

/// A place on the surface: a face and barycentric coordinates of its three corners.
///
/// This is the one way the crate names a point on a surface. `bary[i]` weights corner `i`
/// of face `face` in the order the caller's index buffer gave them.
///
/// ```
/// use mesh_fire::{shapes, Surface, SurfacePoint};
/// let mesh = shapes::grid(4, 4, 1.0);
/// let surface = Surface::new(&mesh.positions, &mesh.indices).unwrap();
/// let centre = SurfacePoint::new(0, [1.0 / 3.0; 3]);
/// let p = surface.position(centre).unwrap();
/// assert!(p.y.abs() < 1e-6);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SurfacePoint {
    /// Face (triangle) index, counting triangles in index-buffer order.
    pub face: u32,
    /// Barycentric coordinates, non-negative, summing to 1.
    pub bary: [f32; 3],
}

impl SurfacePoint {
    /// A point from a face and barycentrics (not validated; see [`Surface::validate_point`]).
    pub const fn new(face: u32, bary: [f32; 3]) -> Self {
        Self { face, bary }
    }

    /// The point at corner `corner` (0, 1 or 2) of `face`.
    ///
    /// ```
    /// let p = mesh_fire::SurfacePoint::at_corner(3, 2);
    /// assert_eq!(p.bary, [0.0, 0.0, 1.0]);
    /// ```
    pub fn at_corner(face: u32, corner: usize) -> Self {
        let mut bary = [0.0; 3];
        bary[corner % 3] = 1.0;
        Self { face, bary }
    }
}

/// Why a surface could not be built.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SurfaceError {
    /// No positions or no indices were given.
    #[error("the mesh is empty ({positions} positions, {indices} indices)")]
    Empty {
        /// Number of positions given.
        positions: usize,
        /// Number of indices given.
        indices: usize,
    },
    /// The index count is not a multiple of three.
    #[error("the index count {0} is not a multiple of 3")]
    IndexCount(usize),
    /// An index points past the position list.
    #[error("index {index} of triangle {face} is out of range ({vertices} vertices)")]
    IndexOutOfRange {
        /// The bad index.
        index: u64,
        /// The triangle it belongs to.
        face: usize,
        /// How many positions there are.
        vertices: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate {position:?}")]
    NonFinitePosition {
        /// The vertex (input order).
        vertex: usize,
        /// Its position.
        position: [f32; 3],
    },
    /// Every face is degenerate: there is no area to trace or burn.
    #[error("all {0} faces are degenerate (zero area)")]
    AllFacesDegenerate(usize),
    /// More faces than the packed adjacency can address.
    #[error("{0} faces is more than the supported {MAX_FACES}")]
    TooManyFaces(usize),
}

/// Why a query on a surface (a point, a direction, a vertex) was rejected.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum QueryError {
    /// The face index is out of range.
    #[error("face {face} is out of range ({faces} faces)")]
    FaceOutOfRange {
        /// The face asked for.
        face: u32,
        /// How many faces there are.
        faces: usize,
    },
    /// The face has zero area and cannot hold a point.
    #[error("face {0} is degenerate (zero area)")]
    DegenerateFace(u32),
    /// The vertex index is out of range.
    #[error("vertex {vertex} is out of range ({vertices} vertices)")]
    VertexOutOfRange {
        /// The vertex asked for.
        vertex: u32,
        /// How many vertices there are.
        vertices: usize,
    },
    /// The vertex belongs to no usable face.
    #[error("vertex {0} is not part of any non-degenerate face")]
    UnusedVertex(u32),
    /// Barycentric coordinates that are negative, non-finite or sum to zero.
    #[error("invalid barycentric coordinates {0:?} (need finite, >= 0, positive sum)")]
    InvalidBarycentric([f32; 3]),
    /// A non-finite number where a finite one is needed.
    #[error("non-finite {what}: {value:?}")]
    NonFinite {
        /// What the number was.
        what: &'static str,
        /// Its value(s).
        value: [f32; 3],
    },
    /// A direction with no component in the tangent plane.
    #[error("direction {0:?} has no component in the surface's tangent plane")]
    DirectionNotTangent([f32; 3]),
    /// A negative length.
    #[error("length {0} must be finite and >= 0")]
    InvalidLength(f32),
}

/// What kind of vertex a welded vertex is, topologically.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VertexKind {
    /// Its faces form one closed fan: geodesics pass through it with the equal-angle rule.
    Interior,
    /// Its faces form one open fan: it lies on the boundary, geodesics stop there.
    Boundary,
    /// Its faces form several fans (or it lies on a non-manifold edge): treated as boundary.
    NonManifold,
    /// No non-degenerate face uses it.
    Unused,
}

/// What was found while building a surface. Nothing here stops a build; see the module
/// docs for how each case is handled.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceDiagnostics {
    /// Vertices in the input.
    pub input_vertices: usize,
    /// Vertices after welding.
    pub vertices: usize,
    /// Triangles.
    pub faces: usize,
    /// Input vertices merged into an earlier one with the same position.
    pub welded_vertices: usize,
    /// Input vertices that no face references (after welding). Vertices referenced only by
    /// degenerate faces are not counted here; their [`VertexKind`] is `Unused` all the same.
    pub unused_vertices: usize,
    /// Up to 8 of them (input indices).
    pub unused_vertex_examples: Vec<u32>,
    /// Faces with (near) zero area.
    pub degenerate_faces: usize,
    /// Up to 8 of them.
    pub degenerate_face_examples: Vec<u32>,
    /// Edges with exactly one face.
    pub boundary_edges: usize,
    /// Up to 8 of them, as welded vertex pairs.
    pub boundary_edge_examples: Vec<[u32; 2]>,
    /// Edges with three or more faces.
    pub non_manifold_edges: usize,
    /// Up to 8 of them, as welded vertex pairs.
    pub non_manifold_edge_examples: Vec<[u32; 2]>,
    /// Vertices whose faces do not form a single fan.
    pub non_manifold_vertices: usize,
    /// Up to 8 of them (welded indices).
    pub non_manifold_vertex_examples: Vec<u32>,
    /// Interior edges whose two faces traverse them in the same direction.
    pub inconsistent_winding_edges: usize,
    /// Up to 8 of them, as welded vertex pairs.
    pub inconsistent_winding_edge_examples: Vec<[u32; 2]>,
}

impl SurfaceDiagnostics {
    /// True when the surface is an oriented 2-manifold with no defects (boundaries allowed).
    pub fn is_clean(&self) -> bool {
        self.unused_vertices == 0
            && self.degenerate_faces == 0
            && self.non_manifold_edges == 0
            && self.non_manifold_vertices == 0
            && self.inconsistent_winding_edges == 0
    }

    /// True when there is no boundary edge and no non-manifold edge: a closed surface.
    pub fn is_closed(&self) -> bool {
        self.boundary_edges == 0 && self.non_manifold_edges == 0
    }

    /// One line naming the defects found, or `None` for a clean mesh.
    pub fn warning(&self) -> Option<String> {
        let mut parts = Vec::new();
        let mut push = |n: usize, what: &str| {
            if n > 0 {
                parts.push(format!("{n} {what}"));
            }
        };
        push(self.degenerate_faces, "degenerate faces (skipped)");
        push(
            self.non_manifold_edges,
            "non-manifold edges (treated as boundary)",
        );
        push(self.non_manifold_vertices, "non-manifold vertices");
        push(
            self.inconsistent_winding_edges,
            "inconsistently wound edges",
        );
        push(self.unused_vertices, "unused vertices");
        (!parts.is_empty()).then(|| parts.join(", "))
    }
}

/// Per-face data the tracer reads at every crossing, packed in one 128-byte block (two
/// adjacent cache lines): on large meshes the tracer is bound by memory latency, and one
/// block per face is the fewest misses a crossing can cost.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
pub(crate) struct FaceHot {
    /// Gradient of barycentric `i` in the face's 2-D frame (points toward corner `i`).
    pub grad: [DVec2; 3],
    /// Per edge `j` (opposite corner `j`): `twin_face << 3 | twin_edge << 1 | same_order`,
    /// or [`NO_TWIN`]. `same_order` is set when the twin's corner `k+1` is our corner `j+1`
    /// (the two faces disagree on winding).
    pub twin: [u32; 3],
    /// Per edge: `(cos, sin)` of the unfolding map into the twin's frame, a rotation, or a
    /// reflection `[[c, s], [s, −c]]` when `same_order` is set.
    pub turn: [[f64; 2]; 3],
}

/// A face's 2-D frame, used while building.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct FaceFrame {
    /// Corner coordinates in the face's 2-D frame: corner 0 at the origin, corner 1 on +x.
    pub corners: [DVec2; 3],
    /// Gradient of barycentric `i` in the 2-D frame (points toward corner `i`).
    pub grad: [DVec2; 3],
}

/// A triangle surface ready for geodesic tracing and closest-point queries.
///
/// ```
/// use mesh_fire::{shapes, Surface};
/// let mesh = shapes::icosphere(2);
/// let surface = Surface::new(&mesh.positions, &mesh.indices).unwrap();
/// assert!(surface.diagnostics().is_closed());
/// assert_eq!(surface.face_count(), 320);
/// ```
#[derive(Clone, Debug)]
pub struct Surface {
    pub(crate) positions: Vec<DVec3>,
    pub(crate) faces: Vec<[u32; 3]>,
    pub(crate) degenerate: Vec<bool>,
    input_to_vertex: Vec<u32>,
    /// Hot per-face tracer data: gradients, twins, unfolding maps.
    pub(crate) hot: Vec<FaceHot>,
    /// Corner coordinates in each face's 2-D frame (corner 0 at the origin, 1 on +x).
    pub(crate) corners: Vec<[DVec2; 3]>,
    /// Per face, `f32` copies of the face axes (x, y, normal) for the hot paths that only
    /// turn directions into 3-D.
    pub(crate) axes: Vec<[Vec3; 3]>,
    pub(crate) corner_angles: Vec<[f64; 3]>,
    pub(crate) angle_sums: Vec<f64>,
    /// Per vertex, the length of its longest edge.
    longest_edges: Vec<f32>,
    pub(crate) vertex_kinds: Vec<VertexKind>,
    /// CSR: faces (and the corner there) around each vertex, in increasing face order.
    vertex_face_offsets: Vec<u32>,
    vertex_faces: Vec<(u32, u8)>,
    bvh: Bvh,
    diagnostics: SurfaceDiagnostics,
    bounds: [DVec3; 2],
    mean_edge_length: f64,
    /// [`crate::SurfaceKey::of`] this surface, once asked.
    pub(crate) key: std::sync::OnceLock<crate::SurfaceKey>,
}

/// Asks the CPU to bring `items[index]` into its caches ahead of use (into L1 when `NEAR`,
/// else L2): the hot paths know which faces they will read next, long before the loads that
/// would otherwise wait on memory. Does nothing out of range or off x86-64.
#[inline(always)]
pub(crate) fn prefetch<T, const NEAR: bool>(items: &[T], index: usize) {
    #[cfg(target_arch = "x86_64")]
    if let Some(item) = items.get(index) {
        use std::arch::x86_64::{_MM_HINT_T0, _MM_HINT_T1, _mm_prefetch};
        let at: *const i8 = (item as *const T).cast();
        // SAFETY: a prefetch is only a hint: it never faults, reads nothing into the
        // program and writes nothing; `at` points into a live slice besides.
        unsafe {
            if NEAR {
                _mm_prefetch::<_MM_HINT_T0>(at);
            } else {
                _mm_prefetch::<_MM_HINT_T1>(at);
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (items, index);
}

impl Surface {
    /// Asks for what advancing a sample in `face` reads (tracer data, axes, corners) to be
    /// brought into L2: for faces a sample will enter a step or two on (see [`prefetch`]).
    #[inline(always)]
    pub(crate) fn prefetch_face_far(&self, face: u32) {
        let f = face as usize;
        prefetch::<_, false>(&self.hot, f);
        prefetch::<_, false>(&self.axes, f);
        prefetch::<_, false>(&self.faces, f);
    }

    /// Builds a surface from positions and a triangle index list (three indices a face).
    ///
    /// ```
    /// use glam::Vec3;
    /// use mesh_fire::{Surface, SurfaceError};
    /// let quad = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
    /// let surface = Surface::new(&quad, &[0, 1, 2, 0, 2, 3]).unwrap();
    /// assert_eq!(surface.diagnostics().boundary_edges, 4);
    /// assert!(matches!(Surface::new(&quad, &[0, 1, 9]), Err(SurfaceError::IndexOutOfRange { .. })));
    /// ```
    pub fn new(positions: &[Vec3], indices: &[u32]) -> Result<Self, SurfaceError> {
        if !indices.len().is_multiple_of(3) {
            return Err(SurfaceError::IndexCount(indices.len()));
        }
        let tris: Vec<[u32; 3]> = indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        Self::from_triangles(positions, &tris)
    }

    /// Builds a surface from a [`crate::TriangleMesh`].
    pub fn from_mesh(mesh: &crate::TriangleMesh) -> Result<Self, SurfaceError> {
        Self::new(&mesh.positions, &mesh.indices)
    }

    /// Builds a surface from positions and triangles.
    pub fn from_triangles(
        positions: &[Vec3],
        triangles: &[[u32; 3]],
    ) -> Result<Self, SurfaceError> {
        if positions.is_empty() || triangles.is_empty() {
            return Err(SurfaceError::Empty {
                positions: positions.len(),
                indices: triangles.len() * 3,
            });
        }
        if triangles.len() > MAX_FACES {
            return Err(SurfaceError::TooManyFaces(triangles.len()));
        }
        if let Some((vertex, p)) = positions.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(SurfaceError::NonFinitePosition {
                vertex,
                position: p.to_array(),
            });
        }
        for (face, tri) in triangles.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i as usize >= positions.len()) {
                return Err(SurfaceError::IndexOutOfRange {
                    index: index.into(),
                    face,
                    vertices: positions.len(),
                });
            }
        }

        let (welded_positions, input_to_vertex) = weld(positions);
        let faces: Vec<[u32; 3]> = triangles
            .iter()
            .map(|t| t.map(|i| input_to_vertex[i as usize]))
            .collect();
        let vertex_count = welded_positions.len();
        let mut diagnostics = SurfaceDiagnostics {
            input_vertices: positions.len(),
            vertices: vertex_count,
            faces: faces.len(),
            welded_vertices: positions.len() - vertex_count,
            ..Default::default()
        };

        // Frames and degeneracy.
        let mut frames = Vec::with_capacity(faces.len());
        let mut degenerate = Vec::with_capacity(faces.len());
        let mut corner_angles = Vec::with_capacity(faces.len());
        for (f, tri) in faces.iter().enumerate() {
            let p = tri.map(|v| welded_positions[v as usize]);
            match face_frame_2d(p) {
                Some(frame) => {
                    frames.push(frame);
                    degenerate.push(false);
                    corner_angles.push(corner_angles_of(p));
                }
                None => {
                    frames.push(FaceFrame::default());
                    degenerate.push(true);
                    corner_angles.push([0.0; 3]);
                    diagnostics.degenerate_faces += 1;
                    push_example(&mut diagnostics.degenerate_face_examples, f as u32);
                }
            }
        }
        if diagnostics.degenerate_faces == faces.len() {
            return Err(SurfaceError::AllFacesDegenerate(faces.len()));
        }

        // Adjacency: sort every edge of every usable face by its undirected key, then pair.
        let mut edges: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(faces.len() * 3);
        for (f, tri) in faces.iter().enumerate() {
            if degenerate[f] {
                continue;
            }
            for j in 0..3 {
                let (a, b) = (tri[(j + 1) % 3], tri[(j + 2) % 3]);
                edges.push((a.min(b), a.max(b), f as u32, j as u8));
            }
        }
        edges.sort_unstable();
        let mut twins = vec![[NO_TWIN; 3]; faces.len()];
        let mut unfold = vec![[DMat2::IDENTITY; 3]; faces.len()];
        let mut start = 0;
        while start < edges.len() {
            let key = (edges[start].0, edges[start].1);
            let mut end = start + 1;
            while end < edges.len() && (edges[end].0, edges[end].1) == key {
                end += 1;
            }
            match end - start {
                1 => {
                    diagnostics.boundary_edges += 1;
                    push_example(&mut diagnostics.boundary_edge_examples, [key.0, key.1]);
                }
                2 => {
                    let (_, _, f, j) = edges[start];
                    let (_, _, g, k) = edges[start + 1];
                    let (f, j, g, k) = (f as usize, j as usize, g as usize, k as usize);
                    let same = faces[g][(k + 1) % 3] == faces[f][(j + 1) % 3];
                    if same {
                        diagnostics.inconsistent_winding_edges += 1;
                        push_example(
                            &mut diagnostics.inconsistent_winding_edge_examples,
                            [key.0, key.1],
                        );
                    }
                    twins[f][j] = pack_twin(g, k, same);
                    twins[g][k] = pack_twin(f, j, same);
                    unfold[f][j] = unfold_map(&frames[f], j, &frames[g], k, same);
                    unfold[g][k] = unfold_map(&frames[g], k, &frames[f], j, same);
                }
                _ => {
                    diagnostics.non_manifold_edges += 1;
                    push_example(&mut diagnostics.non_manifold_edge_examples, [key.0, key.1]);
                }
            }
            start = end;
        }

        // Vertex -> faces (CSR), angle sums.
        let mut counts = vec![0u32; vertex_count + 1];
        for (f, tri) in faces.iter().enumerate() {
            if !degenerate[f] {
                for &v in tri {
                    counts[v as usize + 1] += 1;
                }
            }
        }
        for i in 0..vertex_count {
            counts[i + 1] += counts[i];
        }
        let vertex_face_offsets = counts;
        let mut fill = vertex_face_offsets.clone();
        let mut vertex_faces = vec![(0u32, 0u8); vertex_face_offsets[vertex_count] as usize];
        let mut angle_sums = vec![0.0f64; vertex_count];
        let mut longest_edges = vec![0.0f32; vertex_count];
        for (f, tri) in faces.iter().enumerate() {
            if degenerate[f] {
                continue;
            }
            for (c, &v) in tri.iter().enumerate() {
                let slot = &mut fill[v as usize];
                vertex_faces[*slot as usize] = (f as u32, c as u8);
                *slot += 1;
                angle_sums[v as usize] += corner_angles[f][c];
                let p = welded_positions[v as usize];
                let longest = &mut longest_edges[v as usize];
                for w in [tri[(c + 1) % 3], tri[(c + 2) % 3]] {
                    *longest = longest.max(p.distance(welded_positions[w as usize]) as f32);
                }
            }
        }

        let hot = (0..faces.len())
            .map(|f| FaceHot {
                grad: frames[f].grad,
                twin: twins[f],
                turn: unfold[f].map(|m| [m.x_axis.x, m.x_axis.y]),
            })
            .collect();
        let corners = frames.iter().map(|f| f.corners).collect();
        let mut surface = Surface {
            positions: welded_positions,
            faces,
            degenerate,
            input_to_vertex,
            hot,
            corners,
            axes: Vec::new(),
            corner_angles,
            angle_sums,
            longest_edges,
            vertex_kinds: Vec::new(),
            vertex_face_offsets,
            vertex_faces,
            bvh: Bvh::default(),
            diagnostics: SurfaceDiagnostics::default(),
            bounds: [DVec3::ZERO; 2],
            mean_edge_length: 0.0,
            key: std::sync::OnceLock::new(),
        };

        surface.axes = (0..surface.faces.len())
            .map(|f| surface.face_axes(f).map(|a| a.as_vec3()))
            .collect();
        surface.vertex_kinds = (0..vertex_count as u32)
            .map(|v| surface.classify_vertex(v))
            .collect();
        for (v, kind) in surface.vertex_kinds.iter().enumerate() {
            if *kind == VertexKind::NonManifold {
                diagnostics.non_manifold_vertices += 1;
                push_example(&mut diagnostics.non_manifold_vertex_examples, v as u32);
            }
        }
        let mut referenced = vec![false; vertex_count];
        for tri in &surface.faces {
            for &v in tri {
                referenced[v as usize] = true;
            }
        }
        for (i, &v) in surface.input_to_vertex.iter().enumerate() {
            if !referenced[v as usize] {
                diagnostics.unused_vertices += 1;
                push_example(&mut diagnostics.unused_vertex_examples, i as u32);
            }
        }

        let usable: Vec<u32> = (0..surface.faces.len() as u32)
            .filter(|&f| !surface.degenerate[f as usize])
            .collect();
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        let mut edge_sum = 0.0;
        for &f in &usable {
            for c in 0..3 {
                let p = surface.corner_position(f as usize, c);
                lo = lo.min(p);
                hi = hi.max(p);
                edge_sum += (surface.corner_position(f as usize, (c + 1) % 3) - p).length();
            }
        }
        surface.bounds = [lo, hi];
        surface.mean_edge_length = edge_sum / (3 * usable.len()) as f64;
        surface.bvh = Bvh::build(&surface.positions, &surface.faces, &usable);
        surface.diagnostics = diagnostics;
        Ok(surface)
    }

    /// What was found while building (defects and how many).
    pub fn diagnostics(&self) -> &SurfaceDiagnostics {
        &self.diagnostics
    }

    /// Number of faces (triangles), degenerate ones included: face ids are stable.
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }

    /// Number of welded vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Welded vertex ids of a face's corners, in input order.
    pub fn face(&self, face: u32) -> Option<[u32; 3]> {
        self.faces.get(face as usize).copied()
    }

    /// The corners of a face this surface named itself (from its adjacency, a validated
    /// [`SurfacePoint`], a trace): the fire's inner loops, which need no `Option` for faces
    /// that exist by construction. Out of range is a bug, not bad input.
    #[inline]
    pub(crate) fn face_verts(&self, face: u32) -> [u32; 3] {
        self.faces[face as usize]
    }

    /// True when the face has (near) zero area and is skipped by tracing and queries.
    pub fn is_degenerate(&self, face: u32) -> bool {
        self.degenerate.get(face as usize).copied().unwrap_or(true)
    }

    /// Position of a welded vertex.
    pub fn vertex_position(&self, vertex: u32) -> Option<Vec3> {
        self.positions.get(vertex as usize).map(|p| p.as_vec3())
    }

    /// The welded vertex that input vertex `input` was merged into.
    pub fn input_vertex_to_vertex(&self, input: u32) -> Option<u32> {
        self.input_to_vertex.get(input as usize).copied()
    }

    /// The whole input → welded vertex map, in input order.
    pub fn input_vertex_map(&self) -> &[u32] {
        &self.input_to_vertex
    }

    /// Topological kind of a welded vertex.
    pub fn vertex_kind(&self, vertex: u32) -> Option<VertexKind> {
        self.vertex_kinds.get(vertex as usize).copied()
    }

    /// Sum of the corner angles at a welded vertex (2π for a flat interior vertex).
    pub fn angle_sum(&self, vertex: u32) -> Option<f64> {
        self.angle_sums.get(vertex as usize).copied()
    }

    /// The length of the longest edge at a welded vertex (0 for one no face uses).
    pub fn longest_edge(&self, vertex: u32) -> Option<f32> {
        self.longest_edges.get(vertex as usize).copied()
    }

    /// Corner angles of a face, in radians (zero for degenerate faces).
    pub fn corner_angles(&self, face: u32) -> Option<[f64; 3]> {
        self.corner_angles.get(face as usize).copied()
    }

    /// Non-degenerate faces around a vertex with the vertex's corner in each.
    pub fn vertex_faces(&self, vertex: u32) -> &[(u32, u8)] {
        let v = vertex as usize;
        if v >= self.positions.len() {
            return &[];
        }
        let (a, b) = (
            self.vertex_face_offsets[v] as usize,
            self.vertex_face_offsets[v + 1] as usize,
        );
        &self.vertex_faces[a..b]
    }

    /// The face across edge `edge` (the edge opposite corner `edge`) of `face`, if the edge
    /// is an interior manifold edge, with that edge's index in the neighbour.
    pub fn neighbour(&self, face: u32, edge: usize) -> Option<(u32, usize)> {
        let packed = *self.hot.get(face as usize)?.twin.get(edge)?;
        (packed != NO_TWIN)
            .then(|| unpack_twin(packed))
            .map(|(g, k, _)| (g as u32, k))
    }

    /// Axis-aligned bounds of the usable faces.
    pub fn bounds(&self) -> [Vec3; 2] {
        self.bounds.map(|b| b.as_vec3())
    }

    /// Mean edge length of the usable faces (a natural length scale for settings).
    pub fn mean_edge_length(&self) -> f32 {
        self.mean_edge_length as f32
    }

    /// Unit normal of a face (zero for degenerate faces).
    pub fn face_normal(&self, face: u32) -> Option<Vec3> {
        self.axes.get(face as usize).map(|a| a[2])
    }

    /// Checks a surface point: face in range and usable, barycentrics finite and
    /// non-negative; returns it with barycentrics renormalised to sum 1.
    pub fn validate_point(&self, point: SurfacePoint) -> Result<SurfacePoint, QueryError> {
        self.check_face(point.face)?;
        let b = point.bary;
        let sum: f32 = b.iter().sum();
        // Barycentrics finite and non-negative, their sum finite and positive (NaN fails
        // every comparison; -0.0 passes): four lanes compared at once, since every traced
        // step checks its start.
        let lanes = glam::Vec4::new(b[0], b[1], b[2], sum);
        if !((lanes.cmpge(glam::Vec4::ZERO) & lanes.cmplt(glam::Vec4::INFINITY)).all()
            & (sum > 0.0))
        {
            return Err(QueryError::InvalidBarycentric(b));
        }
        Ok(SurfacePoint::new(point.face, b.map(|x| x / sum)))
    }

    /// 3-D position of a surface point.
    pub fn position(&self, point: SurfacePoint) -> Result<Vec3, QueryError> {
        let point = self.validate_point(point)?;
        let b = DVec3::from(point.bary.map(f64::from));
        Ok(self.bary_position(point.face as usize, b).as_vec3())
    }

    /// The closest surface point to any 3-D point (through the BVH), with its position and
    /// distance. Degenerate faces are never returned.
    ///
    /// ```
    /// use glam::Vec3;
    /// use mesh_fire::{shapes, Surface};
    /// let mesh = shapes::icosphere(3);
    /// let sphere = Surface::new(&mesh.positions, &mesh.indices).unwrap();
    /// let hit = sphere.closest_point(Vec3::new(0.0, 3.0, 0.0)).unwrap();
    /// assert!((hit.distance - 2.0).abs() < 0.01);
    /// ```
    pub fn closest_point(&self, query: Vec3) -> Result<ClosestPoint, QueryError> {
        if !query.is_finite() {
            return Err(QueryError::NonFinite {
                what: "query point",
                value: query.to_array(),
            });
        }
        let q = query.as_dvec3();
        // The BVH is never empty: a surface has at least one usable face.
        let (face, bary, dist2) = self.bvh.closest(&self.positions, &self.faces, q);
        Ok(ClosestPoint {
            point: SurfacePoint::new(face, bary_to_f32(bary)),
            position: self.bary_position(face as usize, bary).as_vec3(),
            distance: dist2.sqrt() as f32,
        })
    }

    /// The closest point to `q` on any of `faces` (degenerate and invalid faces skipped).
    pub fn closest_point_among(&self, q: Vec3, faces: &[u32]) -> Option<ClosestPoint> {
        let qd = q.as_dvec3();
        faces
            .iter()
            .filter(|&&f| !self.is_degenerate(f))
            .map(|&f| {
                let p = self.faces[f as usize].map(|v| self.positions[v as usize]);
                let (bary, point) = crate::spatial::closest_on_triangle(qd, p[0], p[1], p[2]);
                (f, bary, point, (point - qd).length_squared())
            })
            .min_by(|a, b| a.3.total_cmp(&b.3))
            .map(|(f, bary, point, d2)| ClosestPoint {
                point: SurfacePoint::new(f, bary_to_f32(bary)),
                position: point.as_vec3(),
                distance: d2.sqrt() as f32,
            })
    }

    pub(crate) fn check_face(&self, face: u32) -> Result<(), QueryError> {
        match self.degenerate.get(face as usize) {
            None => Err(QueryError::FaceOutOfRange {
                face,
                faces: self.faces.len(),
            }),
            Some(true) => Err(QueryError::DegenerateFace(face)),
            Some(false) => Ok(()),
        }
    }

    pub(crate) fn check_vertex(&self, vertex: u32) -> Result<VertexKind, QueryError> {
        match self.vertex_kinds.get(vertex as usize) {
            None => Err(QueryError::VertexOutOfRange {
                vertex,
                vertices: self.positions.len(),
            }),
            Some(VertexKind::Unused) => Err(QueryError::UnusedVertex(vertex)),
            Some(kind) => Ok(*kind),
        }
    }

    #[inline]
    pub(crate) fn corner_position(&self, face: usize, corner: usize) -> DVec3 {
        self.positions[self.faces[face][corner] as usize]
    }

    #[inline]
    pub(crate) fn bary_position(&self, face: usize, b: DVec3) -> DVec3 {
        let [a, c, d] = self.faces[face].map(|v| self.positions[v as usize]);
        a * b.x + c * b.y + d * b.z
    }

    /// The face's 3-D frame: x axis, y axis (in the face plane) and unit normal. The 2-D
    /// frame of [`FaceFrame`] is `corner0 + x·ex + y·ey`.
    pub(crate) fn face_axes(&self, face: usize) -> [DVec3; 3] {
        face_axes_of(self.faces[face].map(|v| self.positions[v as usize]))
    }

    /// One step around vertex `v` = corner `c` of `face`, leaving through the edge from `c`
    /// to the corner that is neither `c` nor `from`. Returns the next face, the vertex's
    /// corner there and the corner at the far end of the edge we came through.
    #[inline]
    pub(crate) fn fan_step(
        &self,
        face: usize,
        c: usize,
        from: usize,
    ) -> Option<(usize, usize, usize)> {
        let packed = self.hot[face].twin[from];
        if packed == NO_TWIN {
            return None;
        }
        let (g, k, _) = unpack_twin(packed);
        let v = self.faces[face][c];
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        let (cg, fromg) = if self.faces[g][a] == v {
            (a, b)
        } else {
            (b, a)
        };
        Some((g, cg, fromg))
    }

    fn classify_vertex(&self, v: u32) -> VertexKind {
        let around = self.vertex_faces(v);
        let Some(&(f0, c0)) = around.first() else {
            return VertexKind::Unused;
        };
        // Walk the fan through f0 forward; a closed fan covering every face is interior.
        let (f0, c0) = (f0 as usize, c0 as usize);
        let mut seen = 1usize;
        let (mut f, mut c, mut from) = (f0, c0, (c0 + 1) % 3);
        let mut closed = false;
        for _ in 0..around.len() {
            match self.fan_step(f, c, from) {
                Some((g, cg, _)) if g == f0 => {
                    closed = cg == c0;
                    break;
                }
                Some((g, cg, fg)) => {
                    (f, c, from) = (g, cg, fg);
                    seen += 1;
                }
                None => break,
            }
        }
        if closed {
            return if seen == around.len() {
                VertexKind::Interior
            } else {
                VertexKind::NonManifold
            };
        }
        // Open fan: walk backward too.
        let (mut f, mut c, mut from) = (f0, c0, (c0 + 2) % 3);
        for _ in 0..around.len() {
            match self.fan_step(f, c, from) {
                Some((g, cg, fg)) if g != f0 => {
                    (f, c, from) = (g, cg, fg);
                    seen += 1;
                }
                _ => break,
            }
        }
        if seen == around.len() {
            VertexKind::Boundary
        } else {
            VertexKind::NonManifold
        }
    }
}

/// Result of [`Surface::closest_point`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPoint {
    /// The closest point on the surface.
    pub point: SurfacePoint,
    /// Its 3-D position.
    pub position: Vec3,
    /// Distance from the query to it.
    pub distance: f32,
}

fn push_example<T>(list: &mut Vec<T>, item: T) {
    if list.len() < EXAMPLES {
        list.push(item);
    }
}

#[inline]
pub(crate) fn pack_twin(face: usize, edge: usize, same: bool) -> u32 {
    ((face as u32) << 3) | ((edge as u32) << 1) | same as u32
}

#[inline]
pub(crate) fn unpack_twin(packed: u32) -> (usize, usize, bool) {
    (
        (packed >> 3) as usize,
        ((packed >> 1) & 3) as usize,
        packed & 1 == 1,
    )
}

/// Welds bit-identical positions; returns welded positions and the input → welded map.
/// Welded vertices are numbered in order of first appearance, so the result is
/// deterministic and a mesh with no duplicates keeps its numbering.
fn weld(positions: &[Vec3]) -> (Vec<DVec3>, Vec<u32>) {
    let key = |p: Vec3| (p + Vec3::ZERO).to_array().map(f32::to_bits); // + 0 turns -0 into +0
    let mut order: Vec<u32> = (0..positions.len() as u32).collect();
    order.sort_unstable_by_key(|&i| (key(positions[i as usize]), i));
    let mut map = vec![0u32; positions.len()];
    let mut representative = vec![u32::MAX; positions.len()];
    let mut i = 0;
    while i < order.len() {
        let k = key(positions[order[i] as usize]);
        let first = order[i];
        let mut j = i;
        while j < order.len() && key(positions[order[j] as usize]) == k {
            representative[order[j] as usize] = first;
            j += 1;
        }
        i = j;
    }
    let mut welded = Vec::new();
    let mut new_id = vec![u32::MAX; positions.len()];
    for (i, &rep) in representative.iter().enumerate() {
        let rep = rep as usize;
        if new_id[rep] == u32::MAX {
            new_id[rep] = welded.len() as u32;
            welded.push(positions[rep].as_dvec3());
        }
        map[i] = new_id[rep];
    }
    (welded, map)
}

/// Barycentrics from the `f64` closest-point math as a valid `f32` point: rounding on huge
/// or sliver triangles can leave a weight a hair below zero (fuzzing found -1.9e-28), which
/// [`Surface::validate_point`] would reject.
fn bary_to_f32(b: DVec3) -> [f32; 3] {
    let c = b.max(DVec3::ZERO);
    let sum = c.x + c.y + c.z;
    let c = if sum > 0.0 && sum.is_finite() {
        c / sum
    } else {
        DVec3::new(1.0, 0.0, 0.0)
    };
    [c.x as f32, c.y as f32, c.z as f32]
}

pub(crate) fn face_axes_of(p: [DVec3; 3]) -> [DVec3; 3] {
    let e1 = p[1] - p[0];
    let n = e1.cross(p[2] - p[0]).normalize_or_zero();
    let ex = e1.normalize_or_zero();
    [ex, n.cross(ex), n]
}

/// The face's 2-D frame, or `None` when the face is degenerate.
fn face_frame_2d(p: [DVec3; 3]) -> Option<FaceFrame> {
    let (e0, e1, e2) = (p[1] - p[0], p[2] - p[1], p[0] - p[2]);
    let longest2 = e0
        .length_squared()
        .max(e1.length_squared())
        .max(e2.length_squared());
    let double_area = e0.cross(p[2] - p[0]).length();
    if !double_area.is_finite() || double_area <= DEGENERATE_RELATIVE_AREA * longest2 {
        return None;
    }
    let [ex, ey, _] = face_axes_of(p);
    let rel = p[2] - p[0];
    let corners = [
        DVec2::ZERO,
        DVec2::new(e0.length(), 0.0),
        DVec2::new(rel.dot(ex), rel.dot(ey)),
    ];
    let twice_area = corners[1].perp_dot(corners[2]);
    if !twice_area.is_finite() || twice_area <= 0.0 {
        return None;
    }
    let grad = std::array::from_fn(|i| {
        let (a, b) = (corners[(i + 1) % 3], corners[(i + 2) % 3]);
        DVec2::new(a.y - b.y, b.x - a.x) / twice_area
    });
    Some(FaceFrame { corners, grad })
}

fn corner_angles_of(p: [DVec3; 3]) -> [f64; 3] {
    std::array::from_fn(|i| {
        let a = p[(i + 1) % 3] - p[i];
        let b = p[(i + 2) % 3] - p[i];
        a.cross(b).length().atan2(a.dot(b))
    })
}

/// The map taking 2-D vectors of face `f` across its edge `j` into the frame of face `g`
/// (whose edge `k` is the same edge): the edge direction maps to itself and `f`'s inward
/// normal maps to `g`'s outward normal, so a direction keeps its angle with the edge.
fn unfold_map(f: &FaceFrame, j: usize, g: &FaceFrame, k: usize, same: bool) -> DMat2 {
    // Edge j of f runs from corner j+1 to j+2; the same 3-D edge in g runs from the corner
    // matching our j+1 to the one matching our j+2.
    let ef = f.corners[(j + 2) % 3] - f.corners[(j + 1) % 3];
    let (ga, gb) = if same {
        ((k + 1) % 3, (k + 2) % 3)
    } else {
        ((k + 2) % 3, (k + 1) % 3)
    };
    let eg = g.corners[gb] - g.corners[ga];
    let uf = ef.normalize();
    let ug = eg.normalize();
    let inward = |u: DVec2, frame: &FaceFrame, corner: usize, from: usize| {
        let n = u.perp();
        if n.dot(frame.corners[corner] - frame.corners[from]) >= 0.0 {
            n
        } else {
            -n
        }
    };
    let nf = inward(uf, f, j, (j + 1) % 3);
    let ng = inward(ug, g, k, ga);
    // M·uf = ug, M·nf = -ng; [uf nf] is orthonormal so M = [ug -ng]·[uf nf]ᵀ.
    DMat2::from_cols(ug, -ng) * DMat2::from_cols(uf, nf).transpose()
}
