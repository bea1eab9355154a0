//! Edges and face pairs as upper bounds: no vertex burns later than a burnt vertex beside
//! it allows, through the edge between them or straight across the two faces between them.
//!
//! # Why
//! An edge is a path on the surface, and so is the straight line across two faces that
//! share an edge, in their common unfolding, where it crosses that edge. So in a calm fire
//! the far end of either is reached no later than the near end's time plus its length over
//! the speed: the triangle inequality that fast marching and Dijkstra keep (the pair of
//! faces is the unfolding window propagation uses). The fronts and the relaxation do not
//! keep it everywhere. A sample may commit up to [`super::relax::LATE_SPACINGS`] behind the
//! relaxation's estimate, and the estimate only knows the neighbours that have offered
//! theirs, which they do [`super::relax::OFFER_SPACINGS`] after they burn. Where the fronts
//! lose a little ground ring after ring, as where two arms of one wave cross behind a bump
//! and the lagging arm's samples are the ones kept, each ring's accepted lateness adds to
//! the last. Edges alone bound that only along the mesh's own directions (a straight wave
//! across a grid's diagonal gains nothing from them); the face pairs bound it in every
//! direction.
//!
//! # The rule
//! When a vertex commits (by a sample or by the relaxation) later than such a bound by more
//! than the lateness a sample may have, it takes the bound instead, with the burnt vertex's
//! front and heading. The bound is an upper bound of the true arrival whenever the burnt
//! vertex's own time is not early, so the rule only removes lateness, and it passes on no
//! more earliness than that vertex had. Two guards keep early times from spreading:
//! - below the threshold the rule stays out: applied to every small gap, it spreads the
//!   fronts' small early errors ring after ring (worst mean errors of the accuracy matrix
//!   up by half, no maximum lower);
//! - a vertex burnt within [`SETTLED_SPACINGS`] of travel from its front's ignition bounds
//!   nothing: there the sample lines claim the vertices beside them early.
//!
//! Calm fires only: with wind or slope the speed along a path is not the speed of a
//! heading (the relaxation's estimates there only fill, see [`super::relax`]). With varying
//! fuel a path is taken at the lowest fuel of the vertices of its faces: fuel varies
//! linearly over a face, so the fire is nowhere slower on it.

use glam::Vec3;

use crate::front::FrontId;
use crate::sim::FireSim;

/// Spacings (`h_max`) of travel from its front's ignition before a vertex's time bounds its
/// neighbours'. Beside the ignition point the front is a small circle, and the line of each
/// of its few samples claims the vertices beside it early, by up to `span²/2R` at radius
/// `R` (a span is at most 1.5 spacings, [`crate::front::advance`]); at 4 spacings that is
/// the lateness allowed, and a bound from an early vertex would spread its error along every
/// straight line out of it.
pub const SETTLED_SPACINGS: f32 = 4.0;

impl FireSim {
    /// The earliest time a burnt vertex bounds vertex `y`'s arrival at, through an edge
    /// between them or across the two faces between them (module docs), when earlier than
    /// `t` by more than `late` (a distance): that time, the burnt vertex's front and its
    /// heading. `None` for a fire with wind or slope.
    pub(crate) fn edge_bound(&self, y: u32, t: f32, late: f32) -> Option<(f32, FrontId, Vec3)> {
        if !self.speed_law().is_isotropic() {
            return None;
        }
        let yi = y as usize;
        let fuel_at = |v: usize| self.uniform_fuel.unwrap_or_else(|| self.burn.fuel[v]);
        let (speed, fy) = (self.settings.speed, fuel_at(yi));
        if speed * fy <= 0.0 {
            return None;
        }
        let py = self.vertex_pos[yi];
        let mut bar = t - late / (speed * fy);
        let mut best = None;
        let settled = SETTLED_SPACINGS * self.h_max;
        // Takes the path of `len` from burnt vertex `x` at speed `v` if it beats the bar.
        let offer = |x: u32, len: f32, v: f32, bar: &mut f32, best: &mut Option<_>| {
            let xi = x as usize;
            let bound = self.burn.arrival[xi] + len / v;
            // (Beside its ignition point a front's times are not to be built on.)
            let lit = self.fronts.get(self.burn.front[xi] as usize);
            if bound >= *bar
                || lit.is_none_or(|f| self.burn.arrival[xi] < f.ignited_at + settled / v)
            {
                return;
            }
            *bar = bound;
            let heading = self.burn.direction[xi];
            let dir = if heading == Vec3::ZERO {
                (py - self.vertex_pos[xi]) / len
            } else {
                heading
            };
            *best = Some((bound, self.burn.front[xi], dir));
        };
        // Whether a path from `x` at least `lower` long at speed `v` could beat the bar: the
        // cheap test first (most vertices of a healthy front pass none).
        let could = |x: u32, lower: f32, v: f32, bar: f32| {
            v > 0.0 && lower > 0.0 && self.burn.arrival[x as usize] + lower / v < bar
        };
        // (Each edge is seen from both of its faces; the second look finds no better time.)
        for &(face, corner) in self.surface.vertex_faces(y) {
            let verts = self.surface.face_verts(face);
            let c = usize::from(corner);
            let (a, b) = (verts[(c + 1) % 3], verts[(c + 2) % 3]);
            let (fa, fb) = (fuel_at(a as usize), fuel_at(b as usize));
            for (x, fx) in [(a, fa), (b, fb)] {
                let (len, v) = (self.vertex_pos[x as usize].distance(py), speed * fy.min(fx));
                if could(x, len, v, bar) {
                    offer(x, len, v, &mut bar, &mut best);
                }
            }
            // Across the far edge, from the far corner of the face beyond it: the straight
            // line in the two faces' common unfolding, where it crosses that edge (never
            // shorter than the straight line through space, tested first).
            let Some((g, k)) = self.surface.neighbour(face, c) else {
                continue;
            };
            let w = self.surface.face_verts(g)[k];
            let pw = self.vertex_pos[w as usize];
            let v = speed * fy.min(fa).min(fb).min(fuel_at(w as usize));
            if w == y
                || !could(w, pw.distance(py), v, bar)
                || self.surface.is_degenerate(face)
                || self.surface.is_degenerate(g)
            {
                continue;
            }
            let (pa, pb) = (self.vertex_pos[a as usize], self.vertex_pos[b as usize]);
            if let Some(len) = unfolded_distance(pa, pb, py, pw) {
                offer(w, len, v, &mut bar, &mut best);
            }
        }
        best
    }
}

/// The distance from `p` to `q`, on either side of edge `a`–`b`, in the plane of the two
/// triangles `a b p` and `a b q` unfolded about the edge, when the straight line between
/// them there crosses the edge (else no straight path joins them across it).
fn unfolded_distance(a: Vec3, b: Vec3, p: Vec3, q: Vec3) -> Option<f32> {
    let edge = b - a;
    let len = edge.length();
    if len <= 0.0 || !len.is_finite() {
        return None;
    }
    let e = edge / len;
    // Each point as (along the edge, distance from its line).
    let flat = |x: Vec3| {
        let along = (x - a).dot(e);
        (along, (x - a - e * along).length())
    };
    let ((xp, yp), (xq, yq)) = (flat(p), flat(q));
    if yp + yq <= 0.0 {
        return None;
    }
    let crossing = xp + (xq - xp) * (yp / (yp + yq));
    (0.0..=len)
        .contains(&crossing)
        .then(|| (xp - xq).hypot(yp + yq))
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::Vec3;

    use super::{SETTLED_SPACINGS, unfolded_distance};
    use crate::burn::relax::LATE_SPACINGS;
    use crate::shapes::grid;
    use crate::sim::{FireSim, FireSimSettings, IgnitionSite};
    use crate::surface::Surface;

    /// Two triangles on an edge along x: flat, the distance across is the straight line;
    /// folded at a right angle, it is the unfolded one (2), not the chord (√2); where the
    /// line would cross the edge's extension, no straight path joins them.
    #[test]
    fn distances_across_an_edge_are_taken_in_the_unfolding() {
        let (a, b) = (Vec3::ZERO, Vec3::X);
        let p = Vec3::new(0.5, 0.0, 1.0);
        let d = |q| unfolded_distance(a, b, p, q);
        assert!((d(Vec3::new(0.5, 0.0, -1.0)).unwrap() - 2.0).abs() < 1e-6);
        assert!((d(Vec3::new(0.5, -1.0, 0.0)).unwrap() - 2.0).abs() < 1e-6);
        assert!(
            (d(Vec3::new(0.8, 0.0, -0.5)).unwrap() - p.distance(Vec3::new(0.8, 0.0, -0.5))).abs()
                < 1e-6
        );
        assert_eq!(d(Vec3::new(3.0, 0.0, -1.0)), None);
        assert_eq!(unfolded_distance(a, a, p, Vec3::NEG_Z), None);
    }

    /// On a flat grid, a vertex burnt at 1 bounds a neighbour committing late by 1 plus the
    /// edge, and the far corner of the face beyond by 1 plus the straight line across the
    /// two faces, each with its front and heading; not a vertex only a little late, nor one
    /// beyond those, nor any in a fire with slope coupling, nor any from a vertex burnt
    /// beside its front's ignition point; and with half the fuel at one end, the edge takes
    /// twice as long.
    #[test]
    fn a_burnt_vertex_bounds_the_late_vertices_around_it() {
        let surface = Arc::new(Surface::from_mesh(&grid(8, 8, 1.0)).unwrap());
        let fire_with = |k_slope, at: f32| {
            let settings = FireSimSettings {
                k_slope,
                k_wind: 0.0,
                ..FireSimSettings::default()
            };
            let mut fire = FireSim::new(Arc::clone(&surface), settings).unwrap();
            // Front 0, lit at time 0 far from vertex 40.
            fire.ignite(IgnitionSite::Vertex(0)).unwrap();
            fire.burn_vertex(40, at, 0, Vec3::X, Vec3::ZERO);
            fire
        };
        let mut fire = fire_with(0.0, 1.0);
        let late = LATE_SPACINGS * fire.h_max;
        let v = fire.settings.speed;
        assert!(1.0 > SETTLED_SPACINGS * fire.h_max / v);
        // Vertex 41 is 40's neighbour along x, an eighth away; 50 the far corner of the
        // square whose diagonal edge runs from 41 to 49.
        let len = fire.vertex_pos[41].distance(fire.vertex_pos[40]);
        assert!((len - 0.125).abs() < 1e-6);
        let (t, front, heading) = fire.edge_bound(41, 1.0 + len / v + 0.3, late).unwrap();
        assert!((t - (1.0 + len / v)).abs() < 1e-6, "bound {t}");
        assert_eq!((front, heading), (0, Vec3::X));
        assert!(
            fire.edge_bound(41, 1.0 + len / v + 0.5 * late / v, late)
                .is_none()
        );
        let across = fire.vertex_pos[50].distance(fire.vertex_pos[40]);
        let (t, _, _) = fire.edge_bound(50, 100.0, late).unwrap();
        assert!((t - (1.0 + across / v)).abs() < 1e-6, "bound {t}");
        // Vertex 42 is two edges along x: neither a neighbour nor across a face.
        assert!(fire.edge_bound(42, 100.0, late).is_none());
        assert!(fire_with(1.0, 1.0).edge_bound(41, 100.0, late).is_none());
        // Burnt beside the ignition (its front's age under the settled travel).
        assert!(fire_with(0.0, 0.01).edge_bound(41, 100.0, late).is_none());
        let mut fuel = vec![1.0; fire.vertex_pos.len()];
        fuel[41] = 0.5;
        fire.set_fuel(&fuel).unwrap();
        let (t, _, _) = fire.edge_bound(41, 100.0, late).unwrap();
        assert!((t - (1.0 + len / (0.5 * v))).abs() < 1e-5, "bound {t}");
    }
}
