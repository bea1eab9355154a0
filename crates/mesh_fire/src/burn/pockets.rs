//! Small unburnt pockets enclosed by burnt ground, where samples died or that the front
//! passed around, filled from their neighbours' arrival times; and the per-vertex
//! unburnt-corner counts that make the pocket test cheap.

use std::sync::Arc;

use glam::Vec3;

use crate::front::NO_FRONT;
use crate::sim::{FireSim, MIN_FUEL};
use crate::surface::prefetch;

/// Largest cluster of unburnt vertices, enclosed by burnt ones, that is filled in.
pub(crate) const ENCLOSED_CLUSTER: usize = 12;

/// Largest unburnt pocket filled where samples died (at boundaries and merges, where
/// fronts leave pockets behind most often).
pub(crate) const POCKET_CLUSTER: usize = 64;

/// The corners after corner `c` of a face, in order.
const OTHER_CORNERS: [(usize, usize); 3] = [(1, 2), (2, 0), (0, 1)];

impl FireSim {
    /// Vertices found enclosed by burnt ones last step become candidates now (samples may
    /// still give them a better time this step): each takes the earliest time a neighbour
    /// burnt (or will burn, within the enclosed cluster) plus the edge length over its speed.
    pub(crate) fn fill_enclosed(&mut self) {
        let mut enclosed = std::mem::take(&mut self.enclosed);
        // A few relaxation rounds carry times into clusters of several enclosed vertices.
        for _ in 0..POCKET_CLUSTER {
            let mut progress = false;
            for &y in &enclosed {
                let yi = y as usize;
                if self.burn.is_burnt(y) || self.pending_front[yi] != NO_FRONT {
                    continue;
                }
                let fuel = self.burn.fuel[yi].max(MIN_FUEL);
                let mut best = (f32::INFINITY, NO_FRONT, Vec3::ZERO, Vec3::ZERO);
                for &(f, _) in self.surface.vertex_faces(y) {
                    for n in self.surface.face_verts(f) {
                        let ni = n as usize;
                        let (time, front) = if self.burn.front[ni] != NO_FRONT {
                            (self.burn.arrival[ni], self.burn.front[ni])
                        } else {
                            (self.pending_time[ni], self.pending_front[ni])
                        };
                        if n == y || front == NO_FRONT {
                            continue;
                        }
                        let t = time
                            + self.vertex_pos[yi].distance(self.vertex_pos[ni])
                                / (self.settings.speed * fuel);
                        if t < best.0 || (t == best.0 && front < best.1) {
                            // The front's own heading there, not the edge's: a pocket filled
                            // from its far side must not look like an arm coming back.
                            let (dir, wind) = if self.burn.front[ni] != NO_FRONT {
                                (self.burn.direction[ni], self.burn.spread_wind[ni])
                            } else {
                                (self.pending_dir[ni], self.pending_wind[ni])
                            };
                            best = (t, front, dir, wind);
                        }
                    }
                }
                if best.1 != NO_FRONT {
                    self.offer(y, best.0, best.1, best.2, best.3);
                    progress = true;
                }
            }
            if !progress {
                break;
            }
        }
        enclosed.clear();
        self.enclosed = enclosed;
    }

    /// [`BurnState::can_burn`], without the per-vertex fuel and wetness lookups while every
    /// vertex has the same positive fuel and none is wet at `time`.
    #[inline]
    pub(crate) fn can_burn(&self, v: u32, time: f32) -> bool {
        self.burnable_everywhere(time) || self.burn.can_burn(v, time)
    }

    /// Whether every vertex can burn at `time`: the same positive fuel everywhere, nothing
    /// wet.
    #[inline]
    pub(crate) fn burnable_everywhere(&self, time: f32) -> bool {
        self.wet_until <= time && self.uniform_fuel.is_some_and(|f| f > 0.0)
    }

    /// Vertex `x` has just burnt: one unburnt corner less for its faces' other corners.
    pub(crate) fn remove_unburnt_corner(&mut self, x: u32) {
        for &(f, c) in self.surface.vertex_faces(x) {
            // (Read soon after, if the face has burnt.)
            prefetch::<_, true>(&self.face_area, f as usize);
            let v = self.surface.face_verts(f);
            // (The other two corners, without a division.)
            let (c1, c2) = OTHER_CORNERS[usize::from(c.min(2))];
            for n in [v[c1], v[c2]] {
                let k = &mut self.unburnt_corners[n as usize];
                *k = k.saturating_sub(1);
            }
        }
    }

    /// Whether `y` has at most two unburnt neighbours (each interior edge counted from both
    /// of its faces, at most four): the pocket flood's cheap first test.
    #[inline]
    pub(crate) fn few_unburnt_neighbours(&self, y: u32) -> bool {
        self.unburnt_corners[y as usize] <= 4
    }

    /// Recounts [`FireSim::unburnt_corners`] from the burn state (new, or restored).
    pub(crate) fn count_unburnt_corners(&mut self) {
        let surface = Arc::clone(&self.surface);
        self.unburnt_corners.clear();
        self.unburnt_corners.extend(
            (0..surface.vertex_count() as u32)
                .map(|v| u32::try_from(2 * surface.vertex_faces(v).len()).unwrap_or(u32::MAX)),
        );
        for x in 0..self.burn.front.len() as u32 {
            if self.burn.is_burnt(x) {
                self.remove_unburnt_corner(x);
            }
        }
    }

    /// Collects the unburnt cluster around `y` into `enclosed` when it is small (at most
    /// [`ENCLOSED_CLUSTER`] vertices) and surrounded by burnt (or unflammable) vertices:
    /// ground the front passed around but no sample crossed.
    pub(crate) fn collect_enclosed(&mut self, y: u32, limit: usize) {
        let time = self.time as f32;
        // Cheap test first: a vertex on the front line has several unburnt neighbours
        // ahead; only one with at most two (each interior edge counted from both of its
        // faces) is worth a small flood.
        if limit <= ENCLOSED_CLUSTER && !self.few_unburnt_neighbours(y) {
            return;
        }
        let mut cluster = std::mem::take(&mut self.stack);
        cluster.clear();
        cluster.push(y);
        self.flood_id = self.flood_id.wrapping_add(1);
        if self.flood_id == 0 {
            self.in_flood.fill(0);
            self.flood_id = 1;
        }
        let flood = self.flood_id;
        self.in_flood[y as usize] = flood;
        let mut k = 0;
        let mut closed = true;
        'flood: while k < cluster.len() {
            let v = cluster[k];
            k += 1;
            for &(f, _) in self.surface.vertex_faces(v) {
                for n in self.surface.face_verts(f) {
                    if self.in_flood[n as usize] == flood
                        || self.burn.is_burnt(n)
                        || !self.can_burn(n, time)
                    {
                        continue;
                    }
                    if cluster.len() == limit {
                        closed = false;
                        break 'flood;
                    }
                    self.in_flood[n as usize] = flood;
                    cluster.push(n);
                }
            }
        }
        if closed {
            for &v in &cluster {
                if !self.enclosed.contains(&v) {
                    self.enclosed.push(v);
                }
            }
        }
        self.stack = cluster;
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::Vec3;

    use super::ENCLOSED_CLUSTER;
    use crate::sim::testing::plane;
    use crate::sim::{FireSim, FireSimSettings, IgnitionSite};
    use crate::surface::Surface;

    /// Unburnt ground enclosed by burnt ground: a small cluster is filled from its burnt
    /// neighbours (their time plus the edge over the speed); a large one is left to the
    /// fronts and the relaxation.
    #[test]
    fn small_enclosed_pockets_are_filled_from_their_neighbours() {
        // (ring's inner and outer radius, enclosed vertices expected)
        for (inner, outer, filled) in [(0.05, 0.15, 1), (0.25, 0.35, 0)] {
            let mut fire = plane(40, 4.0);
            let centre = (0..fire.vertex_pos.len() as u32)
                .find(|&v| fire.vertex_pos[v as usize].length() < 1e-6)
                .unwrap();
            for v in 0..fire.vertex_pos.len() as u32 {
                let r = fire.vertex_pos[v as usize].length();
                if r > inner && r <= outer {
                    fire.burn_vertex(v, 1.0, 0, Vec3::X, Vec3::ZERO);
                    fire.mark_faces_around(v);
                }
            }
            fire.time = 2.0;
            fire.collect_enclosed(centre, ENCLOSED_CLUSTER);
            assert_eq!(fire.enclosed.len(), filled);
            fire.fill_enclosed();
            fire.commit();
            if filled == 1 {
                // The nearest burnt neighbours are one 0.1 edge away, at speed 1.
                let t = fire.arrival_time(centre).unwrap();
                assert!((t - 1.1).abs() < 1e-5, "{t}");
            } else {
                assert_eq!(fire.arrival_time(centre), None);
            }
        }
    }

    /// The unburnt-corner counts kept as vertices burn equal a recount from the burn
    /// state, step after step, through merging fronts and pockets.
    #[test]
    pub(crate) fn unburnt_corner_counts_stay_exact() {
        let surface = Arc::new(Surface::from_mesh(&crate::shapes::icosphere(3)).unwrap());
        let mut fire = FireSim::new(Arc::clone(&surface), FireSimSettings::default()).unwrap();
        for v in [0, 40, 300] {
            fire.ignite(IgnitionSite::Vertex(v)).unwrap();
        }
        let mut checked = 0;
        while !fire.is_finished() {
            fire.step();
            let kept = fire.unburnt_corners.clone();
            fire.count_unburnt_corners();
            assert_eq!(kept, fire.unburnt_corners, "after step {}", fire.steps());
            checked += 1;
        }
        assert!(checked > 10);
        // Burnt out: no vertex has an unburnt neighbour left.
        assert!(fire.unburnt_corners.iter().all(|&c| c == 0));
    }
}
