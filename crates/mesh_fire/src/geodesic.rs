//! Discrete straightest geodesics (Polthier & Schmies 1998), the paths fire-front samples
//! follow.
//!
//! A traced point is a [`SurfaceTangent`]: a [`SurfacePoint`] plus a unit direction in its
//! face's 2-D frame. [`Surface::advance`] moves it by an arc length:
//!
//! 1. **Face**: the barycentrics change linearly along the ray (`b(t) = b + t·∇b·d`), so the
//!    exit edge is the first barycentric to reach zero. If the remaining length ends inside
//!    the face, the point stops there.
//! 2. **Edge**: crossing into the neighbour applies the edge's precomputed 2×2 unfolding map
//!    (the direction keeps its angle with the shared edge). The crossing point's
//!    barycentrics are copied exactly onto the neighbour's corners, so positions never
//!    drift however many edges are crossed.
//! 3. **Vertex**: when the exit point is within [`VERTEX_TOLERANCE`] (in barycentric units)
//!    of a corner, the path leaves that vertex with equal angles on its left and right:
//!    half the vertex's total angle `θ` from the incoming direction, measured around the
//!    vertex through its fan of faces (the *straightest* rule; exact on flat vertices,
//!    and well defined on cones `θ < 2π` and saddles `θ > 2π`).
//! 4. **Boundary**: a boundary edge, a non-manifold edge or a non-interior vertex stops the
//!    trace, which reports [`TraceStop::Boundary`].
//!
//! The tracer never panics and never leaves the surface: every state it produces names a
//! usable face and barycentrics in `[0, 1]` that sum to 1.
//!
//! # Precision
//! The traced state is `f64` internally (see the [`crate::surface`] docs): positions as
//! barycentrics, the direction as a 2-D vector in the face frame, re-normalised after
//! every unfolding. Inputs and outputs are `f32`, Bevy's type.
//!
//! ```
//! use glam::Vec3;
//! use mesh_fire::{shapes, Surface, SurfacePoint, TraceStop};
//! let cube = shapes::cube(4);
//! let surface = Surface::new(&cube.positions, &cube.indices).unwrap();
//! // Start on the z = +0.5 face, heading +x: four faces later we are back.
//! let start = surface.closest_point(Vec3::new(0.1, 0.2, 0.5)).unwrap().point;
//! let trace = surface.trace(start, Vec3::X, 4.0, None).unwrap();
//! assert_eq!(trace.stop, TraceStop::Length);
//! let end = surface.position(trace.end).unwrap();
//! assert!((end - Vec3::new(0.1, 0.2, 0.5)).length() < 1e-4);
//! ```

use glam::{DVec2, DVec3, Vec2, Vec3};

use crate::surface::{NO_TWIN, QueryError, Surface, SurfacePoint, VertexKind, unpack_twin};

/// Barycentric distance from a corner below which an edge crossing counts as a vertex
/// crossing (about 1e-6 of the edge length). It sits above `f32` resolution (6e-8) so that
/// a trace aimed at a vertex with `f32` inputs is recognised as passing through it, and far
/// enough below 1 that a random trace meets the rule about once in a million crossings.
pub const VERTEX_TOLERANCE: f64 = 1e-6;
/// Barycentric distance below which a point counts as lying on an edge.
const EDGE_TOLERANCE: f64 = 1e-12;
/// Radians a direction leaving a vertex keeps from the edges of its face's corner (a sideways
/// offset of 1e-5 of the distance travelled: nothing a fire can see).
const CORNER_INSET: f64 = 1e-5;
/// Radians of rounding a walk round a vertex's fan may carry past its last face.
const FAN_ROUNDING: f64 = 1e-9;
/// A safety valve: no single trace crosses more edges than this (it then stops with
/// [`TraceStop::CrossingLimit`]): about 0.1 s of tracing at 10+ million crossings a
/// second, and a recorded path of at most a million points — a game calling it with an
/// absurd length on a mesh of tiny faces stalls one frame, not several seconds. (Paths
/// that long are a thousand times the width of a thousand-edge mesh.)
pub const MAX_CROSSINGS: u32 = 1 << 20;

/// A point on the surface with a unit tangent direction: the state a geodesic carries.
///
/// `dir` is expressed in the face's local 2-D frame (x along the face's first edge, y
/// toward its third corner); [`Surface::tangent_direction_3d`] turns it into a 3-D vector.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SurfaceTangent {
    /// Where the point is.
    pub point: SurfacePoint,
    /// Unit direction in the face's 2-D frame.
    pub dir: Vec2,
}

/// Why a trace ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TraceStop {
    /// The full requested length was traced.
    Length,
    /// A boundary (or non-manifold) edge or vertex stopped it.
    Boundary,
    /// The trace hit [`MAX_CROSSINGS`] (a pathological length for the mesh).
    CrossingLimit,
}

/// What [`Surface::advance`] did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Advance {
    /// Arc length actually traced.
    pub length: f32,
    /// Why it ended.
    pub stop: TraceStop,
    /// Edges crossed.
    pub edge_crossings: u32,
    /// Vertices crossed (equal-angle rule).
    pub vertex_crossings: u32,
}

impl Advance {
    /// Edge plus vertex crossings.
    pub fn crossings(&self) -> u32 {
        self.edge_crossings + self.vertex_crossings
    }
}

/// Result of [`Surface::trace`]: where the geodesic ended and how.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trace {
    /// End point.
    pub end: SurfacePoint,
    /// Unit end direction, 3-D, in the end face's plane.
    pub end_direction: Vec3,
    /// Arc length traced, crossings and why it stopped.
    pub advance: Advance,
    /// Shortcut for `advance.stop`.
    pub stop: TraceStop,
}

/// The polyline of a trace: the start, every edge or vertex crossing, the end; and the
/// face each segment runs in (`faces.len() == points.len() - 1`).
///
/// Reuse one across traces to avoid allocating: [`Surface::advance`] clears it first.
#[derive(Clone, Debug, PartialEq)]
pub struct TracePath {
    /// 3-D points (left empty by a [`TracePath::faces_only`] path).
    pub points: Vec<Vec3>,
    /// Face of each segment.
    pub faces: Vec<u32>,
    record_points: bool,
}

impl Default for TracePath {
    fn default() -> Self {
        Self {
            points: Vec::new(),
            faces: Vec::new(),
            record_points: true,
        }
    }
}

impl TracePath {
    /// A path that records only the faces crossed (cheaper: no positions are computed).
    /// Consecutive entries may repeat a face.
    pub fn faces_only() -> Self {
        Self {
            record_points: false,
            ..Self::default()
        }
    }

    /// Total 3-D length of the polyline.
    pub fn length(&self) -> f32 {
        self.points.windows(2).map(|w| w[0].distance(w[1])).sum()
    }
}

/// Where a trace records what it crosses: nothing, faces only, or a whole [`TracePath`].
/// The tracer is compiled once per kind (see [`Surface::advance_into`]).
pub(crate) trait PathSink {
    /// Whether points are recorded (and the end point's repeat test made).
    const POINTS: bool;
    /// Forgets an earlier trace.
    fn clear(&mut self);
    /// Records the face of the segment just traced.
    fn push_face(&mut self, face: u32);
    /// Records a point (only called when `POINTS`).
    fn push_point(&mut self, _point: Vec3) {}
    /// Whether `point` is the last point recorded, with a segment before it (only asked
    /// when `POINTS`).
    fn repeats_last(&self, _point: Vec3) -> bool {
        false
    }
}

/// Records nothing.
pub(crate) struct NoPath;

impl PathSink for NoPath {
    const POINTS: bool = false;
    fn clear(&mut self) {}
    fn push_face(&mut self, _: u32) {}
}

/// Records the faces only.
impl PathSink for Vec<u32> {
    const POINTS: bool = false;
    fn clear(&mut self) {
        Vec::clear(self);
    }
    #[inline(always)]
    fn push_face(&mut self, face: u32) {
        self.push(face);
    }
}

/// Records points and faces.
impl PathSink for TracePath {
    const POINTS: bool = true;
    fn clear(&mut self) {
        self.points.clear();
        self.faces.clear();
    }
    fn push_face(&mut self, face: u32) {
        self.faces.push(face);
    }
    fn push_point(&mut self, point: Vec3) {
        self.points.push(point);
    }
    fn repeats_last(&self, point: Vec3) -> bool {
        self.points.last() == Some(&point) && !self.faces.is_empty()
    }
}

/// The tracer's working state, in f64.
#[derive(Clone, Copy, Debug)]
struct State {
    face: usize,
    b: [f64; 3],
    d: DVec2,
}

impl Surface {
    /// Traces the straightest geodesic from `start` in direction `direction` (any 3-D
    /// vector; projected onto the start face's plane) for arc length `length`.
    ///
    /// Starting on a vertex or an edge is fine: the direction decides which face the path
    /// leaves through (around a vertex, by angle measured from the start face). Fills `path`
    /// with the polyline when given.
    ///
    /// ```
    /// use glam::Vec3;
    /// use mesh_fire::{shapes, Surface, SurfacePoint, TraceStop};
    /// let mesh = shapes::grid(10, 10, 1.0); // the square [-0.5, 0.5]² in the xz plane
    /// let plane = Surface::new(&mesh.positions, &mesh.indices).unwrap();
    /// let start = plane.closest_point(Vec3::ZERO).unwrap().point;
    /// let trace = plane.trace(start, Vec3::new(1.0, 0.0, 1.0), 10.0, None).unwrap();
    /// assert_eq!(trace.stop, TraceStop::Boundary); // it ran into the corner
    /// assert!((trace.advance.length - 0.5f32.hypot(0.5)).abs() < 1e-5);
    /// ```
    pub fn trace(
        &self,
        start: SurfacePoint,
        direction: Vec3,
        length: f32,
        path: Option<&mut TracePath>,
    ) -> Result<Trace, QueryError> {
        let tangent = self.tangent_at(start, direction)?;
        self.trace_tangent(tangent, length, path)
    }

    /// Traces from a welded vertex. The direction is projected onto the plane normal to the
    /// vertex's angle-weighted normal and mapped by *normalised polar angle*: its angle from
    /// the vertex's first outgoing edge is scaled by `θ / 2π` (θ the vertex's angle sum), as
    /// geometry-central does. See [`Surface::tangent_at_vertex`].
    pub fn trace_from_vertex(
        &self,
        vertex: u32,
        direction: Vec3,
        length: f32,
        path: Option<&mut TracePath>,
    ) -> Result<Trace, QueryError> {
        let tangent = self.tangent_at_vertex(vertex, direction)?;
        self.trace_tangent(tangent, length, path)
    }

    fn trace_tangent(
        &self,
        mut tangent: SurfaceTangent,
        length: f32,
        path: Option<&mut TracePath>,
    ) -> Result<Trace, QueryError> {
        if !length.is_finite() || length < 0.0 {
            return Err(QueryError::InvalidLength(length));
        }
        let advance = self.advance(&mut tangent, length, path);
        Ok(Trace {
            end: tangent.point,
            end_direction: self.tangent_direction_3d(&tangent),
            advance,
            stop: advance.stop,
        })
    }

    /// A traced-point state at `point` heading along `direction` projected onto the face.
    ///
    /// At a corner or on an edge the state is moved into the face the direction points
    /// into, so the first step never starts by crossing backwards.
    pub fn tangent_at(
        &self,
        point: SurfacePoint,
        direction: Vec3,
    ) -> Result<SurfaceTangent, QueryError> {
        let point = self.validate_point(point)?;
        finite_direction(direction)?;
        let f = point.face as usize;
        let [ex, ey, _] = self.face_axes(f);
        let d3 = direction.as_dvec3();
        let d = DVec2::new(d3.dot(ex), d3.dot(ey));
        if d.length() <= 1e-9 * d3.length() {
            return Err(QueryError::DirectionNotTangent(direction.to_array()));
        }
        let d = d.normalize();
        let b = point.bary.map(f64::from);
        let mut state = State { face: f, b, d };
        if let Some(c) = (0..3).find(|&c| b[c] >= 1.0 - VERTEX_TOLERANCE) {
            self.settle_at_corner(&mut state, c);
        } else if let Some(j) = (0..3).find(|&j| b[j] <= EDGE_TOLERANCE) {
            // On edge j and pointing out through it: start in the neighbour instead.
            if self.hot[f].grad[j].dot(d) < 0.0 && self.hot[f].twin[j] != NO_TWIN {
                state = self.cross_edge(&state, j, b);
            }
        }
        Ok(self.export(&state))
    }

    /// A traced-point state at welded vertex `vertex`, direction mapped by normalised polar
    /// angle (see [`Surface::trace_from_vertex`]). Angles are measured from the vertex's
    /// first outgoing edge: in its lowest-numbered face, the edge to the next corner; at a
    /// boundary vertex, the boundary edge that starts its fan.
    pub fn tangent_at_vertex(
        &self,
        vertex: u32,
        direction: Vec3,
    ) -> Result<SurfaceTangent, QueryError> {
        let kind = self.check_vertex(vertex)?;
        finite_direction(direction)?;
        let (f, c, from, total) = self.vertex_fan_start(vertex, kind)?;
        let normal = self.vertex_normal(vertex);
        let p = self.positions[vertex as usize];
        let first = self.corner_position(f, from) - p;
        let e0 = (first - normal * first.dot(normal)).normalize_or_zero();
        let e1 = normal.cross(e0);
        let d3 = direction.as_dvec3();
        let planar = DVec2::new(d3.dot(e0), d3.dot(e1));
        if planar.length() <= 1e-9 * d3.length() || e0 == DVec3::ZERO {
            return Err(QueryError::DirectionNotTangent(direction.to_array()));
        }
        let polar = planar.y.atan2(planar.x).rem_euclid(std::f64::consts::TAU);
        let psi = polar / std::f64::consts::TAU * total;
        Ok(self.tangent_in_fan(f, c, from, psi))
    }

    /// A traced-point state at welded vertex `vertex` heading at fraction `fraction` of the
    /// way around its fan (`0` is the first outgoing edge, `1` a full turn — or, at a
    /// boundary vertex, the other boundary edge). Fire fronts lit at a vertex use it to
    /// spread their samples evenly over the vertex's total angle.
    pub fn tangent_at_vertex_fan(
        &self,
        vertex: u32,
        fraction: f32,
    ) -> Result<SurfaceTangent, QueryError> {
        let kind = self.check_vertex(vertex)?;
        if !fraction.is_finite() {
            return Err(QueryError::NonFinite {
                what: "fan fraction",
                value: [fraction; 3],
            });
        }
        let (f, c, from, total) = self.vertex_fan_start(vertex, kind)?;
        let psi = f64::from(fraction.clamp(0.0, 1.0)) * total;
        Ok(self.tangent_in_fan(f, c, from, psi))
    }

    /// The tangent at the vertex of corner `c` of `f`, turned `psi` from the edge to `from`
    /// through the fan; along that edge when a boundary ends the fan first.
    fn tangent_in_fan(&self, f: usize, c: usize, from: usize, psi: f64) -> SurfaceTangent {
        let state = self
            .place_around_vertex(f, c, from, psi, CORNER_INSET)
            .unwrap_or_else(|| State {
                face: f,
                b: corner_bary(c),
                d: self.dir_in_corner(f, c, from, 0.0),
            });
        self.export(&state)
    }

    /// Where angles around a vertex are measured from, and the fan's total angle: the first
    /// outgoing edge of the lowest-numbered face for interior vertices; the boundary edge
    /// that starts the fan otherwise.
    fn vertex_fan_start(
        &self,
        vertex: u32,
        kind: VertexKind,
    ) -> Result<(usize, usize, usize, f64), QueryError> {
        let &(f0, c0) = self
            .vertex_faces(vertex)
            .first()
            .ok_or(QueryError::UnusedVertex(vertex))?;
        let (mut f, mut c, mut from) = (f0 as usize, c0 as usize, (c0 as usize + 1) % 3);
        let mut total = self.angle_sums[vertex as usize];
        if kind != VertexKind::Interior {
            // Walk backward to the start of this fan.
            from = (c + 2) % 3;
            let valence = self.vertex_faces(vertex).len();
            for _ in 0..valence {
                match self.fan_step(f, c, from) {
                    Some((g, cg, fg)) if g != f0 as usize => (f, c, from) = (g, cg, fg),
                    _ => break,
                }
            }
            // Measure from the far (boundary) edge of the fan's first face, and sum the
            // fan's angles walking forward from there.
            from = 3 - c - from;
            total = 0.0;
            let (mut g, mut cg, mut fg) = (f, c, from);
            for _ in 0..valence {
                total += self.corner_angles[g][cg];
                match self.fan_step(g, cg, fg) {
                    Some(next) if next.0 != f => (g, cg, fg) = next,
                    _ => break,
                }
            }
        }
        Ok((f, c, from, total))
    }

    /// Angle-weighted unit normal at a welded vertex.
    pub fn vertex_normal(&self, vertex: u32) -> DVec3 {
        self.vertex_faces(vertex)
            .iter()
            .map(|&(f, c)| {
                self.face_axes(f as usize)[2] * self.corner_angles[f as usize][c as usize]
            })
            .sum::<DVec3>()
            .normalize_or_zero()
    }

    /// The 3-D unit vector of a tangent's face-frame direction.
    pub fn tangent_direction_3d(&self, tangent: &SurfaceTangent) -> Vec3 {
        let Some([ex, ey, _]) = self.axes.get(tangent.point.face as usize) else {
            return Vec3::ZERO;
        };
        (*ex * tangent.dir.x + *ey * tangent.dir.y).normalize_or_zero()
    }

    /// Moves `tangent` along its straightest geodesic by arc length `length`, updating its
    /// point and direction. This is the hot loop fronts run every step: it does not
    /// allocate (unless `path` grows). An invalid tangent (bad face, NaN) or a negative
    /// length leaves it unchanged and reports zero length.
    pub fn advance(
        &self,
        tangent: &mut SurfaceTangent,
        length: f32,
        path: Option<&mut TracePath>,
    ) -> Advance {
        self.advance_limited(tangent, length, path, MAX_CROSSINGS)
    }

    /// [`Surface::advance`] that stops with [`TraceStop::CrossingLimit`] after
    /// `max_crossings` edge and vertex crossings (at most [`MAX_CROSSINGS`]): a caller with a
    /// time budget per step (fire fronts) bounds its work whatever the mesh.
    pub fn advance_limited(
        &self,
        tangent: &mut SurfaceTangent,
        length: f32,
        path: Option<&mut TracePath>,
        max_crossings: u32,
    ) -> Advance {
        match path {
            None => self.advance_into(tangent, length, &mut NoPath, max_crossings),
            Some(p) if p.record_points => self.advance_into(tangent, length, p, max_crossings),
            Some(p) => {
                p.points.clear();
                self.advance_into(tangent, length, &mut p.faces, max_crossings)
            }
        }
    }

    /// [`Surface::advance_limited`] into a path sink of any kind: compiled once per kind, so
    /// the hot loop has no tests for what is recorded.
    #[inline]
    pub(crate) fn advance_into<P: PathSink>(
        &self,
        tangent: &mut SurfaceTangent,
        length: f32,
        path: &mut P,
        max_crossings: u32,
    ) -> Advance {
        path.clear();
        let mut out = Advance {
            length: 0.0,
            stop: TraceStop::Length,
            edge_crossings: 0,
            vertex_crossings: 0,
        };
        let Ok(point) = self.validate_point(tangent.point) else {
            out.stop = TraceStop::Boundary;
            return out;
        };
        let d = tangent.dir.as_dvec2();
        if length.is_nan() || length < 0.0 || !d.is_finite() || d.length_squared() == 0.0 {
            return out;
        }
        // (Normalised once, for the short move and the loop alike.)
        let d = d.normalize();
        if let Some(done) = self.advance_within_face(tangent, point, d, length, path) {
            return done;
        }
        let mut s = State {
            face: point.face as usize,
            b: point.bary.map(f64::from),
            d,
        };
        if P::POINTS {
            path.push_point(self.bary_position(s.face, DVec3::from(s.b)).as_vec3());
        }
        if let Some(c) = (0..3).find(|&c| s.b[c] >= 1.0 - VERTEX_TOLERANCE) {
            self.settle_at_corner(&mut s, c);
        }
        let limit = max_crossings.min(MAX_CROSSINGS);
        let (traced, stop) = self.run(&mut s, f64::from(length), limit, &mut out, path);
        out.length = traced as f32;
        out.stop = stop;
        *tangent = self.export(&s);
        out
    }

    /// The common short move that ends well inside its face (fronts advance a fraction of
    /// an edge per step): the same arithmetic as the tracing loop's first, in-face round
    /// (hence the same result to the bit), without its set-up; `d` is the unit direction.
    /// `None` when the move comes within a margin of an edge, or for anything unusual; the
    /// loop then does it.
    #[inline]
    fn advance_within_face<P: PathSink>(
        &self,
        tangent: &mut SurfaceTangent,
        point: SurfacePoint,
        d: DVec2,
        length: f32,
        path: &mut P,
    ) -> Option<Advance> {
        /// Barycentric clearance from every edge that the fast path keeps: far above the
        /// loop's tolerances, so the loop would not have seen an exit either.
        const MARGIN: f64 = 1e-6;
        if P::POINTS {
            return None;
        }
        let frame = self.hot.get(point.face as usize)?;
        let step = f64::from(length);
        let b = point.bary.map(f64::from);
        let mut nb = [0.0; 3];
        let mut exits = false;
        for j in 0..3 {
            let rate = frame.grad[j].dot(d);
            exits |= rate < 0.0;
            nb[j] = b[j] + rate * step;
            if nb[j].is_nan() || nb[j] < MARGIN {
                return None;
            }
        }
        if !exits {
            return None;
        }
        // The sample will leave through one of the edges it heads for, a step or two on:
        // start fetching the faces beyond them.
        for j in 0..3 {
            if frame.grad[j].dot(d) < 0.0 && frame.twin[j] != NO_TWIN {
                self.prefetch_face_far(frame.twin[j] >> 3);
            }
        }
        let s = State {
            face: point.face as usize,
            b: normalized(nb),
            d,
        };
        path.push_face(point.face);
        *tangent = self.export(&s);
        Some(Advance {
            length: step as f32,
            stop: TraceStop::Length,
            edge_crossings: 0,
            vertex_crossings: 0,
        })
    }

    /// The tracing loop proper.
    fn run<P: PathSink>(
        &self,
        s: &mut State,
        length: f64,
        limit: u32,
        out: &mut Advance,
        path: &mut P,
    ) -> (f64, TraceStop) {
        let mut remaining = length;
        let mut traced = 0.0;
        loop {
            let frame = &self.hot[s.face];
            let mut db = [0.0; 3];
            let mut t_exit = f64::INFINITY;
            let mut j_exit = usize::MAX;
            for (j, rate) in db.iter_mut().enumerate() {
                *rate = frame.grad[j].dot(s.d);
                if *rate < 0.0 {
                    // Lying on edge j and grazing along it is not an exit through it.
                    if s.b[j] <= EDGE_TOLERANCE && *rate > -1e-12 * frame.grad[j].length() {
                        continue;
                    }
                    let t = s.b[j].max(0.0) / -*rate;
                    if t < t_exit {
                        t_exit = t;
                        j_exit = j;
                    }
                }
            }
            if t_exit >= remaining || j_exit == usize::MAX {
                // Ends inside this face. (No exit at all can only mean a direction along
                // an edge we sit on; staying put is the safe answer.)
                let step = if j_exit == usize::MAX { 0.0 } else { remaining };
                for (&rate, &twin) in db.iter().zip(&frame.twin) {
                    if rate < 0.0 && twin != NO_TWIN {
                        self.prefetch_face_far(twin >> 3);
                    }
                }
                for (b, db) in s.b.iter_mut().zip(db) {
                    *b += db * step;
                }
                s.b = normalized(s.b);
                traced += step;
                self.push(path, s, None);
                return (traced, TraceStop::Length);
            }
            let mut b = [0.0; 3];
            for i in 0..3 {
                b[i] = s.b[i] + db[i] * t_exit;
            }
            b[j_exit] = 0.0;
            let b = normalized(b);
            traced += t_exit;
            remaining -= t_exit;
            let (a, c) = ((j_exit + 1) % 3, (j_exit + 2) % 3);
            if out.edge_crossings + out.vertex_crossings >= limit {
                s.b = b;
                self.push(path, s, None);
                return (traced, TraceStop::CrossingLimit);
            }
            if b[a] <= VERTEX_TOLERANCE || b[c] <= VERTEX_TOLERANCE {
                let corner = if b[a] > b[c] { a } else { c };
                let from_face = s.face;
                s.b = corner_bary(corner);
                self.push(path, s, Some(from_face));
                let v = self.faces[s.face][corner] as usize;
                if self.vertex_kinds[v] != VertexKind::Interior {
                    return (traced, TraceStop::Boundary);
                }
                match self.leave_vertex(s.face, corner, s.d) {
                    Some(next) => *s = next,
                    None => return (traced, TraceStop::Boundary),
                }
                out.vertex_crossings += 1;
                continue;
            }
            let from_face = s.face;
            s.b = b;
            self.push(path, s, Some(from_face));
            if self.hot[s.face].twin[j_exit] == NO_TWIN {
                return (traced, TraceStop::Boundary);
            }
            *s = self.cross_edge(s, j_exit, b);
            out.edge_crossings += 1;
        }
    }

    /// Records a point reached from `segment_face` (None: the end point, in the current face).
    #[inline(always)]
    fn push<P: PathSink>(&self, path: &mut P, s: &State, segment_face: Option<usize>) {
        let face = segment_face.unwrap_or(s.face) as u32;
        if !P::POINTS {
            path.push_face(face);
            return;
        }
        let point = self.bary_position(s.face, DVec3::from(s.b)).as_vec3();
        // The end point repeats the last crossing when the trace stopped on it.
        if segment_face.is_none() && path.repeats_last(point) {
            return;
        }
        path.push_point(point);
        path.push_face(face);
    }

    /// Moves a state sitting on edge `j` (barycentrics `b`, `b[j] == 0`) into the neighbour.
    #[inline]
    fn cross_edge(&self, s: &State, j: usize, b: [f64; 3]) -> State {
        let hot = &self.hot[s.face];
        let (g, k, same) = unpack_twin(hot.twin[j]);
        let (a, c) = ((j + 1) % 3, (j + 2) % 3);
        let mut bg = [0.0; 3];
        let (ka, kc) = if same {
            ((k + 1) % 3, (k + 2) % 3)
        } else {
            ((k + 2) % 3, (k + 1) % 3)
        };
        bg[ka] = b[a];
        bg[kc] = b[c];
        let [c, sn] = hot.turn[j];
        let d = if same {
            DVec2::new(c * s.d.x + sn * s.d.y, sn * s.d.x - c * s.d.y)
        } else {
            DVec2::new(c * s.d.x - sn * s.d.y, sn * s.d.x + c * s.d.y)
        };
        State {
            face: g,
            b: bg,
            d: d.normalize(),
        }
    }

    /// The equal-angle rule at interior vertex = corner `c` of `face`, reached heading `d`.
    fn leave_vertex(&self, face: usize, c: usize, d: DVec2) -> Option<State> {
        let from = (c + 1) % 3;
        // Angle of the way back (−d) inside this corner, then half the total angle on.
        let back = self
            .angle_in_corner(face, c, from, -d)
            .clamp(0.0, self.corner_angles[face][c]);
        let v = self.faces[face][c] as usize;
        // (No inset: a straightest geodesic through a vertex along an edge stays on it.)
        self.place_around_vertex(face, c, from, back + 0.5 * self.angle_sums[v], 0.0)
    }

    /// A state sitting on the vertex at corner `c` of its face: moves it into the face of the
    /// fan that holds its direction (its angle measured from the edge to corner c+1, walking
    /// around the vertex when it points outside this face's corner), strictly inside that
    /// corner (see [`Surface::place_around_vertex`]). A direction pointing off a boundary
    /// vertex keeps the state: the first step stops it.
    ///
    /// Without this a trace that starts on a vertex heading along one of its edges (the
    /// ignition fan's first direction, often) would leave its face at distance zero through
    /// the vertex itself, and the equal-angle rule would send it back the way it "came".
    fn settle_at_corner(&self, s: &mut State, c: usize) {
        let f = s.face;
        let psi = self.angle_in_corner(f, c, (c + 1) % 3, s.d);
        let alpha = self.corner_angles[f][c];
        let placed = if psi < 0.0 {
            self.place_around_vertex(f, c, (c + 2) % 3, alpha - psi, CORNER_INSET)
        } else {
            self.place_around_vertex(f, c, (c + 1) % 3, psi, CORNER_INSET)
        };
        if let Some(placed) = placed {
            *s = placed;
        }
    }

    /// Walks around the vertex at corner `c` of `face`, starting from the edge to corner
    /// `from` and turning by `psi` radians through the fan; returns the state at the vertex
    /// heading that way, or `None` when a boundary is reached first.
    ///
    /// The direction keeps `inset` radians (at most a quarter of the corner) from the edges
    /// of the corner it ends in: a trace starting on a vertex needs [`CORNER_INSET`], a
    /// trace passing through one none.
    fn place_around_vertex(
        &self,
        face: usize,
        c: usize,
        from: usize,
        psi: f64,
        inset: f64,
    ) -> Option<State> {
        let v = self.faces[face][c] as usize;
        let (mut f, mut c, mut from, mut psi) = (face, c, from, psi);
        // A full turn plus one face is the most a valid walk needs.
        let limit = 2 * self.vertex_faces(v as u32).len() + 2;
        for _ in 0..limit {
            let alpha = self.corner_angles[f][c];
            let next = self.fan_step(f, c, from);
            // The far edge of a boundary fan, given as the fan's total angle, is reached
            // with a rounding error to spare: that is still this face.
            if psi <= alpha || (next.is_none() && psi <= alpha + FAN_ROUNDING) {
                // Strictly inside the corner: a direction along one of its edges would leave
                // the face through the vertex at distance zero.
                let inset = inset.min(0.25 * alpha);
                return Some(State {
                    face: f,
                    b: corner_bary(c),
                    d: self.dir_in_corner(f, c, from, psi.clamp(inset, alpha - inset)),
                });
            }
            psi -= alpha;
            (f, c, from) = next?;
        }
        None
    }

    /// Signed angle of `d` from the edge (corner `c` → corner `from`), positive toward the
    /// face's third corner.
    fn angle_in_corner(&self, f: usize, c: usize, from: usize, d: DVec2) -> f64 {
        let (u, w) = self.corner_basis(f, c, from);
        d.dot(w).atan2(d.dot(u))
    }

    /// Unit direction at angle `psi` from the edge (corner `c` → corner `from`) toward the
    /// face's third corner.
    fn dir_in_corner(&self, f: usize, c: usize, from: usize, psi: f64) -> DVec2 {
        let (u, w) = self.corner_basis(f, c, from);
        u * psi.cos() + w * psi.sin()
    }

    fn corner_basis(&self, f: usize, c: usize, from: usize) -> (DVec2, DVec2) {
        let k = &self.corners[f];
        let other = 3 - c - from;
        let u = (k[from] - k[c]).normalize();
        let w = u.perp();
        let w = if w.dot(k[other] - k[c]) >= 0.0 { w } else { -w };
        (u, w)
    }

    fn export(&self, s: &State) -> SurfaceTangent {
        SurfaceTangent {
            point: SurfacePoint::new(s.face as u32, s.b.map(|x| x as f32)),
            dir: s.d.as_vec2(),
        }
    }
}

fn finite_direction(direction: Vec3) -> Result<(), QueryError> {
    if direction.is_finite() {
        Ok(())
    } else {
        Err(QueryError::NonFinite {
            what: "direction",
            value: direction.to_array(),
        })
    }
}

#[inline]
fn corner_bary(c: usize) -> [f64; 3] {
    let mut b = [0.0; 3];
    b[c] = 1.0;
    b
}

#[inline]
fn normalized(b: [f64; 3]) -> [f64; 3] {
    let b = b.map(|x| x.max(0.0));
    let sum = b[0] + b[1] + b[2];
    if sum > 0.0 {
        b.map(|x| x / sum)
    } else {
        [1.0 / 3.0; 3]
    }
}
