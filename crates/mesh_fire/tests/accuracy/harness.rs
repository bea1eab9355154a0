//! Runs a fire on a mesh and measures it against the geodesic oracle.

use std::sync::Arc;

use geodesic_oracle::{Source, SteinerGraph};
use glam::{DVec3, Vec3};
use mesh_fire::{
    FireSim, FireSimSettings, IgnitionSite, Surface, SurfacePoint, TriangleMesh, UniformWind,
};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// Steiner points per edge of the oracle (its error: tests/accuracy/oracle.rs).
pub const ORACLE_POINTS: usize = 12;

/// Where a fire is lit.
#[derive(Clone, Copy, Debug)]
pub enum Site {
    /// A welded vertex.
    Vertex(u32),
    /// A point in a face.
    Point(u32, [f32; 3]),
}

/// One measured burn.
#[derive(Clone, Debug, Default)]
pub struct Outcome {
    /// Vertices the oracle reaches.
    pub reachable: usize,
    /// Reachable vertices that never burnt.
    pub unburnt: usize,
    /// Unreachable vertices that burnt.
    pub burnt_unreachable: usize,
    /// Mean |arrival·speed − distance| over burnt reachable vertices, over the largest distance.
    pub mean_error: f64,
    /// Mean signed arrival·speed − distance (late is positive), over the largest distance.
    pub bias: f64,
    /// Largest such error, over the largest distance.
    pub max_error: f64,
    /// Largest error over the tolerance allowed for the max (2% of the largest distance, or
    /// one mean edge length where that is larger).
    pub max_over_tolerance: f64,
    /// Area fraction where the vertex's front is not the nearest source's (ties excused).
    pub wrong_region: f64,
    /// The vertex with the largest error, its arrival and its distance.
    pub worst: (u32, Option<f32>, f64),
    /// The largest geodesic distance from the sources.
    pub largest: f64,
    /// The largest error allowed: 2% of `largest`, or one mean edge length if larger.
    pub tolerance: f64,
    /// Steps the burn took.
    pub steps: u64,
    /// Vertices the relaxation burnt, and sample times it corrected.
    pub relaxed: (usize, usize),
}

/// A mesh ready to burn: its surface and oracle graph.
pub struct Case {
    pub name: String,
    pub surface: Arc<Surface>,
    graph: SteinerGraph,
    vertex_area: Vec<f64>,
    edge: f64,
}

impl Case {
    pub fn new(name: impl Into<String>, mesh: &TriangleMesh) -> Self {
        let surface = Arc::new(Surface::from_mesh(mesh).expect("valid test mesh"));
        let pos: Vec<DVec3> = (0..surface.vertex_count() as u32)
            .map(|v| surface.vertex_position(v).expect("vertex").as_dvec3())
            .collect();
        let faces: Vec<[u32; 3]> = (0..surface.face_count() as u32)
            .filter_map(|f| surface.face(f))
            .collect();
        let mut vertex_area = vec![0.0; pos.len()];
        for f in &faces {
            let [a, b, c] = f.map(|v| pos[v as usize]);
            let area = 0.5 * (b - a).cross(c - a).length();
            for &v in f {
                vertex_area[v as usize] += area / 3.0;
            }
        }
        Self {
            name: name.into(),
            graph: SteinerGraph::new(&pos, &faces, ORACLE_POINTS),
            edge: f64::from(surface.mean_edge_length()),
            surface,
            vertex_area,
        }
    }

    /// `count` random sites: vertices (`vertex`) or points inside faces, from `seed`.
    pub fn random_sites(&self, count: usize, vertex: bool, seed: u64) -> Vec<Site> {
        let mut rng = Pcg64::seed_from_u64(seed);
        let faces = self.surface.face_count() as u32;
        let mut sites = Vec::new();
        while sites.len() < count {
            let f = rng.random_range(0..faces);
            if self.surface.is_degenerate(f) {
                continue;
            }
            if vertex {
                let c = rng.random_range(0..3);
                sites.push(Site::Vertex(self.surface.face(f).expect("face")[c]));
            } else {
                let (a, b): (f32, f32) =
                    (rng.random_range(0.05..0.95), rng.random_range(0.05..0.95));
                let (a, b) = if a + b > 0.95 {
                    (0.95 - a, 0.95 - b)
                } else {
                    (a, b)
                };
                let (a, b) = (a.max(0.025), b.max(0.025));
                sites.push(Site::Point(f, [a, b, 1.0 - a - b]));
            }
        }
        sites
    }

    /// Burns from `sites` (all lit at time 0, speed 1, no wind) with time step `dt` (`None`:
    /// the automatic one) and measures the result.
    pub fn burn(&self, sites: &[Site], dt: Option<f32>) -> Outcome {
        let settings = FireSimSettings {
            dt,
            k_wind: 0.0,
            ..FireSimSettings::default()
        };
        self.burn_with(sites, settings, Vec3::ZERO).0
    }

    /// Burns from `sites` with `settings` in a uniform `wind`; the outcome against calm
    /// geodesic distance, and every vertex's arrival time.
    pub fn burn_with(
        &self,
        sites: &[Site],
        settings: FireSimSettings,
        wind: Vec3,
    ) -> (Outcome, Vec<Option<f32>>) {
        let mut fire = FireSim::new(self.surface.clone(), settings).expect("settings");
        fire.set_wind(UniformWind(wind));
        let mut front_source = Vec::new();
        for (s, site) in sites.iter().enumerate() {
            let ignition = match *site {
                Site::Vertex(v) => IgnitionSite::Vertex(v),
                Site::Point(f, b) => IgnitionSite::Surface(SurfacePoint::new(f, b)),
            };
            if let Ok(mesh_fire::Ignition::Started(id)) = fire.ignite(ignition) {
                front_source.push((id, s));
            }
        }
        let limit = 200_000;
        let trace = std::env::var("MESH_FIRE_TRACE").ok();
        let mut traced = String::new();
        while !fire.is_finished() && fire.steps() < limit {
            fire.step();
            if trace.is_some() {
                let s = fire.samples();
                for k in 0..s.alive.len() {
                    if s.alive[k] {
                        let (p, d) = (s.position[k], s.direction[k]);
                        traced += &format!(
                            "{} {} {} {} {} {} {}\n",
                            fire.steps(),
                            p.x,
                            p.y,
                            p.z,
                            d.x,
                            d.z,
                            s.id[k]
                        );
                    }
                }
            }
        }
        if let Some(path) = trace {
            std::fs::write(path, traced).ok();
        }
        let sources: Vec<Source> = sites
            .iter()
            .map(|s| match *s {
                Site::Vertex(v) => Source::Vertex(v),
                Site::Point(face, b) => Source::Point {
                    face,
                    bary: b.map(f64::from),
                },
            })
            .collect();
        let exact = self.graph.distances(&sources);
        let arrivals = (0..exact.distance.len() as u32)
            .map(|v| fire.arrival_time(v))
            .collect();
        // (For looking at one case: `x y z arrival distance` per vertex.)
        if let Ok(path) = std::env::var("MESH_FIRE_DUMP") {
            let mut text = String::new();
            for v in 0..exact.distance.len() as u32 {
                let p = self.surface.vertex_position(v).unwrap_or_default();
                let t = fire.arrival_time(v).unwrap_or(f32::NAN);
                text += &format!(
                    "{} {} {} {} {}\n",
                    p.x, p.y, p.z, t, exact.distance[v as usize]
                );
            }
            std::fs::write(path, text).ok();
        }
        let each: Vec<Vec<f64>> = if sources.len() > 1 {
            sources
                .iter()
                .map(|s| self.graph.distances(std::slice::from_ref(s)).distance)
                .collect()
        } else {
            Vec::new()
        };
        (self.measure(&fire, &exact, &each, &front_source), arrivals)
    }

    fn measure(
        &self,
        fire: &FireSim,
        exact: &geodesic_oracle::Distances,
        each: &[Vec<f64>],
        front_source: &[(u32, usize)],
    ) -> Outcome {
        let mut out = Outcome {
            steps: fire.steps(),
            relaxed: fire.relaxed_vertices(),
            ..Outcome::default()
        };
        let largest = exact
            .distance
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .fold(0.0, f64::max)
            .max(1e-12);
        out.largest = largest;
        let tolerance = (0.02 * largest).max(self.edge);
        out.tolerance = tolerance;
        let (mut sum, mut signed, mut count) = (0.0, 0.0, 0usize);
        let (mut wrong, mut area) = (0.0, 0.0);
        for v in 0..exact.distance.len() {
            let d = exact.distance[v];
            let arrival = fire.arrival_time(v as u32);
            if !d.is_finite() {
                out.burnt_unreachable += usize::from(arrival.is_some());
                continue;
            }
            out.reachable += 1;
            let Some(t) = arrival else {
                out.unburnt += 1;
                continue;
            };
            let e = (f64::from(t) - d).abs();
            sum += e;
            signed += f64::from(t) - d;
            count += 1;
            if e / largest > out.max_error {
                out.max_error = e / largest;
                out.worst = (v as u32, arrival, d);
            }
            if !each.is_empty() {
                area += self.vertex_area[v];
                let source = fire
                    .front_of(v as u32)
                    .and_then(|id| front_source.iter().find(|p| p.0 == id).map(|p| p.1));
                // A tie within the error allowed (2% of the largest distance) is excused.
                let excused = source.is_some_and(|s| each[s][v] - d <= 0.02 * largest);
                if !excused {
                    wrong += self.vertex_area[v];
                }
            }
        }
        if count > 0 {
            out.mean_error = sum / count as f64 / largest;
            out.bias = signed / count as f64 / largest;
        }
        out.max_over_tolerance = out.max_error * largest / tolerance;
        if area > 0.0 {
            out.wrong_region = wrong / area;
        }
        out
    }
}
