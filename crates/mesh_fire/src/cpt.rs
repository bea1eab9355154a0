//! The closest-point transform (paper §3.6): a coarse regular grid around a surface storing,
//! at every node, the distance to the surface and the closest surface point.
//!
//! Flame particles test it, by trilinear interpolation, to find out whether they touch a
//! surface and where a new front would start — far cheaper than a closest-point query per
//! particle per step.
//!
//! - **Resolution rule**: `resolution` cells along the bounding box's longest axis (64 by
//!   default); cubic cells; a margin of [`CptSettings::margin_cells`] cells (2 to 16) on
//!   every side, so particles approaching from outside are seen before they touch.
//! - **Sign**: for closed surfaces (no boundary, no non-manifold edge) the distance is signed,
//!   negative inside, decided by the angle-weighted pseudo-normal of the closest feature (face,
//!   edge or vertex; Bærentzen & Aanæs 2005), which is exact for closed manifolds. Open
//!   surfaces store the unsigned distance.
//! - **Build**: exact closest points in a narrow band (every face writes the nodes within 1.5
//!   cells of it; z-slabs in parallel with `std::thread::scope`), then closest points are
//!   propagated outward by two raster sweeps over the 26-neighbourhood (Danielsson-style
//!   vector propagation): linear in the grid size, where one BVH query per node would cost
//!   O(faces) for nodes deep inside a closed surface. Off the band the stored distance can
//!   exceed the true one slightly (tested: within half a cell diagonal). Deterministic
//!   whatever the thread count.

use glam::{IVec3, Vec3};

use crate::spatial::closest_on_triangle;
use crate::surface::{Surface, SurfacePoint};

/// Settings of a [`ClosestPointGrid`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CptSettings {
    /// Cells along the bounding box's longest axis (clamped to 2..=512).
    pub resolution: u32,
    /// Empty cells around the bounding box on every side (clamped to 2..=16).
    pub margin_cells: u32,
    /// Threads used to build (1 builds on the calling thread).
    pub threads: usize,
}

impl Default for CptSettings {
    fn default() -> Self {
        Self {
            resolution: 64,
            margin_cells: 3,
            threads: std::thread::available_parallelism().map_or(1, usize::from),
        }
    }
}

/// What a [`ClosestPointGrid`] says about a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CptSample {
    /// Interpolated distance to the surface (negative inside a closed surface).
    pub distance: f32,
    /// The closest surface point stored at the nearest grid node.
    pub closest: SurfacePoint,
}

/// A closest-point-transform grid over one surface (in the surface's local frame).
///
/// ```
/// use glam::Vec3;
/// use mesh_fire::{shapes, ClosestPointGrid, CptSettings, Surface};
/// let sphere = Surface::from_mesh(&shapes::icosphere(3)).unwrap();
/// let grid = ClosestPointGrid::build(&sphere, CptSettings { resolution: 16, ..Default::default() });
/// assert!(grid.is_signed());
/// let inside = grid.sample(Vec3::ZERO).unwrap();
/// assert!((inside.distance + 1.0).abs() < 0.1); // one unit inside
/// assert!(grid.sample(Vec3::splat(100.0)).is_none()); // off the grid
/// ```
#[derive(Clone, Debug)]
pub struct ClosestPointGrid {
    origin: Vec3,
    cell: f32,
    inv_cell: f32,
    dims: IVec3,
    signed: bool,
    distance: Vec<f32>,
    closest: Vec<SurfacePoint>,
}

impl ClosestPointGrid {
    /// A resolution that follows `surface`: `cells_per_edge` cells along its mean edge, at
    /// most `max` (and at least 8) cells along the bounding box's longest side. A coarse
    /// prop gets a small grid; a fine mesh is capped.
    ///
    /// ```
    /// use mesh_fire::{ClosestPointGrid, Surface, shapes};
    /// let coarse = Surface::from_mesh(&shapes::cube(2)).unwrap();
    /// let fine = Surface::from_mesh(&shapes::icosphere(6)).unwrap();
    /// assert!(ClosestPointGrid::resolution_for(&coarse, 8.0, 64) < 20);
    /// assert_eq!(ClosestPointGrid::resolution_for(&fine, 8.0, 64), 64);
    /// ```
    pub fn resolution_for(surface: &Surface, cells_per_edge: f32, max: u32) -> u32 {
        let [lo, hi] = surface.bounds();
        let longest = (hi - lo).max_element();
        let edge = surface.mean_edge_length();
        let cells = (longest / edge * cells_per_edge).ceil();
        let max = max.max(8);
        if cells.is_finite() && cells > 0.0 {
            (cells as u32).clamp(8, max)
        } else {
            max
        }
    }

    /// Builds the grid for `surface`.
    pub fn build(surface: &Surface, settings: CptSettings) -> Self {
        let [lo, hi] = surface.bounds();
        let extent = (hi - lo).max(Vec3::splat(1e-6));
        let resolution = settings.resolution.clamp(2, 512) as f32;
        let cell = extent.max_element() / resolution;
        let margin_cells = settings.margin_cells.clamp(2, 16) as f32;
        let margin = margin_cells * cell;
        let origin = lo - Vec3::splat(margin);
        // Near f32::MAX the padded box overflows to infinity: clamp the cell counts (such a
        // grid is coarse but valid) instead of overflowing the integer conversion.
        let cells = ((extent + Vec3::splat(2.0 * margin)) / cell).ceil();
        let cells = if cells.is_finite() {
            cells.min(Vec3::splat(resolution + 2.0 * margin_cells + 1.0))
        } else {
            Vec3::splat(resolution + 2.0 * margin_cells)
        };
        let dims = cells.as_ivec3() + IVec3::ONE;
        // Signs need a closed, consistently wound surface.
        let signed = surface.diagnostics().is_closed()
            && surface.diagnostics().inconsistent_winding_edges == 0;
        let count = (dims.x * dims.y * dims.z) as usize;
        let (nx, ny) = (dims.x as usize, dims.y as usize);
        let slab = nx * ny;
        let node_pos =
            |x: usize, y: usize, z: usize| origin + Vec3::new(x as f32, y as f32, z as f32) * cell;
        // 1. Narrow band: every face writes its exact closest points into the nodes within
        //    1.5 cells of it (z-slabs in parallel; each node keeps the nearest face, ties to
        //    the lower face index, so the result does not depend on the thread count).
        let mut best: Vec<(f32, u32, [f32; 3])> = vec![(f32::INFINITY, u32::MAX, [0.0; 3]); count];
        let faces: Vec<(u32, [Vec3; 3])> = (0..surface.face_count() as u32)
            .filter(|&f| !surface.is_degenerate(f))
            .filter_map(|f| {
                let v = surface.face(f)?;
                Some((
                    f,
                    v.map(|i| surface.vertex_position(i).unwrap_or(Vec3::ZERO)),
                ))
            })
            .collect();
        let band = 1.5 * cell;
        let threads = settings.threads.clamp(1, dims.z as usize);
        let slabs_per_task = (dims.z as usize).div_ceil(threads);
        std::thread::scope(|scope| {
            for (t, chunk) in best.chunks_mut(slab * slabs_per_task).enumerate() {
                let faces = &faces;
                let z_lo = t * slabs_per_task;
                let z_hi = z_lo + chunk.len() / slab;
                scope.spawn(move || {
                    for &(f, [a, b, c]) in faces {
                        let lo = ((a.min(b).min(c) - Vec3::splat(band) - origin) / cell)
                            .ceil()
                            .max(Vec3::ZERO);
                        let hi = (a.max(b).max(c) + Vec3::splat(band) - origin) / cell;
                        let (x0, y0, z0) =
                            (lo.x as usize, lo.y as usize, (lo.z as usize).max(z_lo));
                        let (x1, y1) = ((hi.x as usize).min(nx - 1), (hi.y as usize).min(ny - 1));
                        let z1 = (hi.z as usize).min(z_hi.saturating_sub(1));
                        for z in z0..=z1 {
                            for y in y0..=y1 {
                                for x in x0..=x1 {
                                    let q = node_pos(x, y, z);
                                    let (bary, p) = closest_on_triangle(
                                        q.as_dvec3(),
                                        a.as_dvec3(),
                                        b.as_dvec3(),
                                        c.as_dvec3(),
                                    );
                                    let d = (p.as_vec3() - q).length();
                                    let slot = &mut chunk[((z - z_lo) * ny + y) * nx + x];
                                    if d < slot.0 || (d == slot.0 && f < slot.1) {
                                        *slot =
                                            (d, f, [bary.x as f32, bary.y as f32, bary.z as f32]);
                                    }
                                }
                            }
                        }
                    }
                });
            }
        });
        // 2. Propagate closest points outward (two raster sweeps over the 26-neighbourhood,
        //    forward then backward): a node takes a neighbour's closest surface point when
        //    that point is nearer to it than its own.
        let mut point: Vec<Vec3> = best
            .iter()
            .map(|&(_, f, b)| {
                if f == u32::MAX {
                    Vec3::splat(f32::INFINITY)
                } else {
                    surface
                        .position(SurfacePoint::new(f, b))
                        .unwrap_or(Vec3::splat(f32::INFINITY))
                }
            })
            .collect();
        let offsets: Vec<(i32, i32, i32)> = (-1..=1)
            .flat_map(|z| (-1..=1).flat_map(move |y| (-1..=1).map(move |x| (x, y, z))))
            .filter(|&o| o != (0, 0, 0))
            .collect();
        for pass in 0..2 {
            for k in 0..count {
                let i = if pass == 0 { k } else { count - 1 - k };
                let (x, y, z) = ((i % nx) as i32, ((i / nx) % ny) as i32, (i / slab) as i32);
                let q = node_pos(x as usize, y as usize, z as usize);
                for &(ox, oy, oz) in &offsets {
                    let (xx, yy, zz) = (x + ox, y + oy, z + oz);
                    if xx < 0 || yy < 0 || zz < 0 || xx >= dims.x || yy >= dims.y || zz >= dims.z {
                        continue;
                    }
                    let j = ((zz as usize * ny) + yy as usize) * nx + xx as usize;
                    if best[j].1 == u32::MAX {
                        continue;
                    }
                    let d = (point[j] - q).length();
                    if d < best[i].0 {
                        best[i] = (d, best[j].1, best[j].2);
                        point[i] = point[j];
                    }
                }
            }
        }
        let closest: Vec<SurfacePoint> = best
            .iter()
            .map(|&(_, f, b)| SurfacePoint::new(f.min(surface.face_count() as u32 - 1), b))
            .collect();
        let distance: Vec<f32> = best
            .iter()
            .zip(&closest)
            .enumerate()
            .map(|(i, (&(d, _, _), &c))| {
                let q = node_pos(i % nx, (i / nx) % ny, i / slab);
                if signed && surface.is_inside_by_pseudo_normal(q, c) {
                    -d
                } else {
                    d
                }
            })
            .collect();
        Self {
            origin,
            cell,
            inv_cell: 1.0 / cell,
            dims,
            signed,
            distance,
            closest,
        }
    }

    /// True when distances are signed (the surface is closed).
    pub fn is_signed(&self) -> bool {
        self.signed
    }

    /// Edge length of a cell.
    pub fn cell_size(&self) -> f32 {
        self.cell
    }

    /// Nodes along x, y and z.
    pub fn dims(&self) -> IVec3 {
        self.dims
    }

    /// World position (surface-local frame) of the grid's first node.
    pub fn origin(&self) -> Vec3 {
        self.origin
    }

    /// Distance (trilinear) and nearest stored closest point at `p`; `None` outside the grid
    /// (nothing there is within the margin of the surface) or for non-finite `p`.
    #[inline]
    pub fn sample(&self, p: Vec3) -> Option<CptSample> {
        let distance = self.distance(p)?;
        let u = (p - self.origin) * self.inv_cell;
        let n = (u + Vec3::splat(0.5))
            .as_ivec3()
            .min(self.dims - IVec3::ONE);
        Some(CptSample {
            distance,
            closest: self.closest[self.index(n.x, n.y, n.z)],
        })
    }

    /// Interpolated distance alone (the common, cheaper query); `None` off the grid or for
    /// non-finite `p`.
    #[inline]
    pub fn distance(&self, p: Vec3) -> Option<f32> {
        let (i, f) = self.locate(p)?;
        let [d000, d100, d010, d110, d001, d101, d011, d111] = self.corners(i)?;
        let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
        let c00 = lerp(d000, d100, f.x);
        let c10 = lerp(d010, d110, f.x);
        let c01 = lerp(d001, d101, f.x);
        let c11 = lerp(d011, d111, f.x);
        Some(lerp(lerp(c00, c10, f.y), lerp(c01, c11, f.y), f.z))
    }

    /// The distances at the eight corners of cell `i` (located, so in range), in the order
    /// x fastest: one index computation and four two-node row reads instead of eight lookups.
    #[inline]
    fn corners(&self, i: IVec3) -> Option<[f32; 8]> {
        let (nx, slab) = (self.dims.x as usize, (self.dims.x * self.dims.y) as usize);
        let base = self.index(i.x, i.y, i.z);
        let row = |at: usize| self.distance.get(at..at + 2);
        let (r00, r10) = (row(base)?, row(base + nx)?);
        let (r01, r11) = (row(base + slab)?, row(base + slab + nx)?);
        Some([
            r00[0], r00[1], r10[0], r10[1], r01[0], r01[1], r11[0], r11[1],
        ])
    }

    /// The cell holding `p` and `p`'s position within it; `None` off the grid or for
    /// non-finite `p`. Range-checked in floats first: far points would saturate the integer
    /// conversion (and overflow `i + 1`; fuzzing found it).
    #[inline]
    fn locate(&self, p: Vec3) -> Option<(IVec3, Vec3)> {
        let u = (p - self.origin) * self.inv_cell;
        if !u.is_finite()
            || u.min_element() < 0.0
            || u.cmpge((self.dims - IVec3::ONE).as_vec3()).any()
        {
            return None;
        }
        let i = u.as_ivec3();
        Some((i, u - i.as_vec3()))
    }

    #[inline]
    fn index(&self, x: i32, y: i32, z: i32) -> usize {
        ((z * self.dims.y + y) * self.dims.x + x) as usize
    }

    /// Moves `p` out of the surface until its interpolated distance is at least
    /// `clearance` (along the distance gradient, a few Newton steps); points already clear,
    /// or off the grid, come back unchanged. Flames use it to make particles lick a surface
    /// instead of entering it.
    pub fn push_out(&self, p: Vec3, clearance: f32) -> Vec3 {
        self.push_out_along_gradient(p, clearance).0
    }

    /// [`ClosestPointGrid::push_out`], also returning the distance gradient at the last
    /// point it looked at (`None` when `p` was off the grid): the outward direction there.
    /// Uses the trilinear field's own gradient, so each Newton step is one cell lookup.
    pub fn push_out_along_gradient(&self, p: Vec3, clearance: f32) -> (Vec3, Option<Vec3>) {
        let mut p = p;
        let mut last = None;
        for _ in 0..8 {
            let Some((distance, g)) = self.distance_and_gradient(p) else {
                return (p, last);
            };
            last = Some(g);
            if distance >= clearance {
                return (p, last);
            }
            let g2 = g.length_squared();
            if g2.is_nan() || g2 <= 1e-12 {
                return (p, last);
            }
            // Newton on d(p) = clearance, with a small overshoot for the next check.
            p += g * ((clearance - distance) / g2 + 0.01 * self.cell / g2.sqrt());
        }
        (p, last)
    }

    /// The interpolated distance at `p` and its exact gradient (that of the trilinear
    /// interpolant in `p`'s cell), from one lookup of the cell's eight corners. `None` off
    /// the grid.
    pub fn distance_and_gradient(&self, p: Vec3) -> Option<(f32, Vec3)> {
        let (i, f) = self.locate(p)?;
        let [d000, d100, d010, d110, d001, d101, d011, d111] = self.corners(i)?;
        let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
        let (c00, c10) = (lerp(d000, d100, f.x), lerp(d010, d110, f.x));
        let (c01, c11) = (lerp(d001, d101, f.x), lerp(d011, d111, f.x));
        let (c0, c1) = (lerp(c00, c10, f.y), lerp(c01, c11, f.y));
        let distance = lerp(c0, c1, f.z);
        // d/dx: the x-differences, interpolated in y and z; likewise for y and z.
        let (x00, x10, x01, x11) = (d100 - d000, d110 - d010, d101 - d001, d111 - d011);
        let gx = lerp(lerp(x00, x10, f.y), lerp(x01, x11, f.y), f.z);
        let gy = lerp(c10 - c00, c11 - c01, f.z);
        let gz = c1 - c0;
        Some((distance, Vec3::new(gx, gy, gz) * self.inv_cell))
    }

    /// Distance gradient at `p` by central differences of the interpolated field (points
    /// away from the surface; not normalised). `None` off the grid.
    pub fn gradient(&self, p: Vec3) -> Option<Vec3> {
        let h = 0.5 * self.cell;
        let d = |o: Vec3| self.distance(p + o);
        Some(
            Vec3::new(
                d(Vec3::X * h)? - d(Vec3::NEG_X * h)?,
                d(Vec3::Y * h)? - d(Vec3::NEG_Y * h)?,
                d(Vec3::Z * h)? - d(Vec3::NEG_Z * h)?,
            ) / (2.0 * h),
        )
    }
}

impl Surface {
    /// Whether `q` lies inside the (closed) surface, judged at its closest point `at` by the
    /// angle-weighted pseudo-normal of the closest feature: the face normal inside a face,
    /// the mean of the two face normals on an edge, the angle-weighted vertex normal at a
    /// corner (Bærentzen & Aanæs 2005).
    pub fn is_inside_by_pseudo_normal(&self, q: Vec3, at: SurfacePoint) -> bool {
        let Some(verts) = self.face(at.face) else {
            return false;
        };
        const ON: f32 = 1e-5;
        let on = at.bary.map(|b| b <= ON);
        let zeros = on.iter().filter(|&&z| z).count();
        let normal = match zeros {
            2 => {
                let corner = on.iter().position(|&z| !z).unwrap_or(0);
                self.vertex_normal(verts[corner]).as_vec3()
            }
            1 => {
                let edge = on.iter().position(|&z| z).unwrap_or(0);
                let own = self.face_normal(at.face).unwrap_or(Vec3::ZERO);
                let other = self
                    .neighbour(at.face, edge)
                    .and_then(|(g, _)| self.face_normal(g))
                    .unwrap_or(own);
                own + other
            }
            _ => self.face_normal(at.face).unwrap_or(Vec3::ZERO),
        };
        let p = self.position(at).unwrap_or(q);
        (q - p).dot(normal) < 0.0
    }
}
