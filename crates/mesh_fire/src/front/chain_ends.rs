//! Chain ends (module docs of [`crate::sim`], step 4): two ends separated by dead samples
//! rejoin while the ground between them is unburnt; an end beside unburnt shadow grows a
//! sample into it (Huygens), so fronts wrap around holes and along boundaries.
//!
//! A grown sample starts on the front line of now, so it must not be placed ahead of the
//! wave. Beside a chain end that has just passed an obstacle's reflex corner (a notch's, a
//! hole's), the wave in the corner's shadow is a circle about the corner: a sample aimed
//! outside that circle moves back onto it, and one whose nearest surface point lies round
//! the corner (on the far wall, out of the end's sight) is not grown. Without this, a
//! U-shaped domain lit in one arm burnt the other arm 0.6 edge lengths early on average.

use glam::Vec3;

use crate::burn::relax::{around_corners, is_reflex_corner};
use crate::front::FrontSamples;
use crate::geodesic::TraceStop;
use crate::sim::FireSim;
use crate::surface::SurfacePoint;

/// Farthest apart two chain ends rejoin, in units of `h_max`.
const RECONNECT_SPACINGS: f32 = 2.0;
/// How far to the side of a chain end a grown sample starts, in units of `h_max`.
const GROW_SIDE_SPACINGS: f32 = 0.75;
/// How far (units of `h_max`) a grown sample may start ahead of the earliest time the wave
/// can reach it ([`around_corners`]).
const GROW_LEAD_SPACINGS: f32 = 0.1;
/// Burnt corners farther than this (units of `h_max`) from a grown sample do not bound when
/// the wave reaches it (see [`around_corners`]).
const CORNER_REACH_SPACINGS: f32 = 2.0;
/// A grown sample's projection onto the surface must land this close (units of `h_max`) to
/// where it was aimed; farther means the side is off the surface (a hole, past a boundary).
const ON_SURFACE_SPACINGS: f32 = 0.25;
/// Times a grown sample ahead of the wave moves back toward it before it is given up.
const PULL_BACKS: usize = 2;

impl FireSim {
    /// Whether chain ends `a` and `b` (separated by dead samples) should rejoin.
    pub(crate) fn reconnects(&self, a: usize, b: usize) -> bool {
        let (pa, pb) = (self.samples.position[a], self.samples.position[b]);
        if pa.distance(pb) > RECONNECT_SPACINGS * self.h_max {
            return false;
        }
        let mid = self.project_between(a, b, 0.5);
        matches!(self.is_burnt(mid), Ok(false))
    }

    /// Huygens at a chain end: when live sample `end` has moved more than h_max from its
    /// dead neighbour `dead` and the ground beside it on that open side has not burnt (the
    /// shadow behind an obstacle or a hole, a strip along a boundary, a gap between two
    /// fronts), a new sample starts there (see [`Self::grow_beside`]). Fronts so wrap around
    /// obstacles instead of leaving their shadow unburnt.
    pub(crate) fn grow_chain_end(
        &mut self,
        end: usize,
        dead: usize,
        out: &mut FrontSamples,
    ) -> u32 {
        let (pe, pd) = (self.samples.position[end], self.samples.position[dead]);
        let gap = pe.distance(pd);
        if gap <= self.h_max || !gap.is_finite() {
            return 0;
        }
        self.grow_beside(end, pd - pe, self.samples.face[dead], out)
    }

    /// Huygens at an open front's end (a front lit on a boundary vertex): the end has no
    /// neighbour on its open side, which faces the boundary it started on. Where its
    /// straightest geodesic curves away from that boundary (a wavy terrain edge, a rim
    /// that is no geodesic), the strip between them is ground no sample would cross: when
    /// the ground 3/4 h_max beyond the end, away from its one neighbour `inner`, is on the
    /// surface and unburnt, a sample grows there. Right at the boundary that point is off
    /// the surface and nothing grows, so an end running along a straight rim stays alone.
    pub(crate) fn grow_open_end(
        &mut self,
        end: usize,
        inner: usize,
        out: &mut FrontSamples,
    ) -> u32 {
        let side = self.samples.position[end] - self.samples.position[inner];
        self.grow_beside(end, side, self.samples.face[inner], out)
    }

    /// The growth both chain-end rules share: a new sample 3/4 h_max from live sample `end`
    /// toward `side` (perpendicular to its heading), heading 45° toward that side, at the
    /// end's speed — if that point is on the surface (not over a hole or past a boundary)
    /// and unburnt; in a reflex corner's shadow no earlier than the wave and only in the
    /// end's sight (module docs). `neighbour_face` is the face of the end's neighbour on
    /// the chain, where a corner it stopped at would be.
    fn grow_beside(
        &mut self,
        end: usize,
        side: Vec3,
        neighbour_face: u32,
        out: &mut FrontSamples,
    ) -> u32 {
        let pe = self.samples.position[end];
        let d = self.samples.direction[end];
        let side = (side - d * side.dot(d)).normalize_or_zero();
        if side == Vec3::ZERO {
            return 0;
        }
        let heading = (d + side).normalize_or_zero();
        let mut q = pe + side * (GROW_SIDE_SPACINGS * self.h_max);
        // Not ahead of the wave: a new sample starts on the front line of now, so one
        // placed where the fire cannot be yet would burn everything beyond it early. That
        // happens beside a chain end that has just passed an obstacle's corner, where the
        // wave is a circle about the corner (`around_corners`): there the point moves back
        // along the new sample's heading by its lead, to where the wave is now.
        let v = self.samples.speed[end];
        let now = self.time as f32;
        let slack = GROW_LEAD_SPACINGS * self.h_max / v.max(f32::MIN_POSITIVE);
        let lead = |q: Vec3| {
            let point = self.project_near(q, end, end, self.h_max);
            // (The neighbour stopped where the obstacle is: its face holds the corner.)
            let faces = [point.face, self.samples.face[end], neighbour_face];
            let reach = CORNER_REACH_SPACINGS * self.h_max;
            let reached = around_corners(&self.relax_context(), &faces, q, reach);
            if reached.is_finite() {
                reached - now
            } else {
                0.0
            }
        };
        if v > 0.0 {
            for _ in 0..PULL_BACKS {
                let ahead = lead(q);
                if ahead <= slack {
                    break;
                }
                q -= heading * (ahead * v);
            }
            if lead(q) > slack {
                return 0;
            }
        }
        let point = self.project_near(q, end, end, self.h_max);
        // Off the surface (over a hole or past a boundary), or already burnt: nothing to do.
        let on_surface = self
            .surface
            .position(point)
            .is_ok_and(|p| p.distance(q) < ON_SURFACE_SPACINGS * self.h_max);
        if !on_surface || !matches!(self.is_burnt(point), Ok(false)) {
            return 0;
        }
        // Next to an obstacle's corner, the nearest surface point may lie round the corner
        // (on its far wall), where the wave has not come: there the point must be in the
        // end's sight, the straightest geodesic from the end reaching it.
        let faces = [point.face, self.samples.face[end], neighbour_face];
        if self.near_reflex_corner(&faces, pe, CORNER_REACH_SPACINGS * self.h_max) {
            let start = SurfacePoint::new(self.samples.face[end], self.samples.bary[end]);
            let to_q = q - pe;
            let Ok(mut path) = self.surface.tangent_at(start, to_q) else {
                return 0;
            };
            let traced = self.surface.advance(&mut path, to_q.length(), None);
            if traced.stop != TraceStop::Length
                && traced.length < to_q.length() - ON_SURFACE_SPACINGS * self.h_max
            {
                return 0;
            }
        }
        let Ok(t) = self.surface.tangent_at(point, d + side) else {
            return 0;
        };
        let s = self.sample_from(&t, self.samples.speed[end]);
        out.push(s);
        1
    }
}

impl FireSim {
    /// Whether a reflex boundary corner ([`crate::burn::relax::REFLEX_CORNER_ANGLE`]) among
    /// the corners of `faces` lies within `reach` of `p`.
    fn near_reflex_corner(&self, faces: &[u32], p: Vec3, reach: f32) -> bool {
        faces.iter().any(|&f| {
            self.surface.face_verts(f).into_iter().any(|c| {
                is_reflex_corner(&self.surface, c)
                    && self.vertex_pos[c as usize].distance(p) <= reach
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use crate::sim::testing::{H_MAX, add_front, burn_around, kill, line, plane, samples_of};

    /// Two chain ends a dead sample apart rejoin while the ground between them is unburnt
    /// (the gap is refilled), and stay apart, the dead sample between them, once it burnt.
    #[test]
    fn chain_ends_rejoin_over_unburnt_ground_only() {
        for burnt in [false, true] {
            // The plane's edges at x = ±0.6 hold the front's open ends (which grow nothing).
            let mut fire = plane(12, 1.2);
            let fi = add_front(
                &mut fire,
                &line(9, (-0.6, 0.0), (0.15, 0.0)),
                &[Vec3::Z; 9],
                false,
            );
            kill(&mut fire, fi, 4);
            if burnt {
                // Another front burnt the ground at the dead sample.
                burn_around(&mut fire, (0.0, 0.0), 0.12, 7, Vec3::NEG_Z);
            }
            fire.resample();
            let after = samples_of(&fire, fi);
            let dead = after.iter().filter(|s| !s.2).count();
            if burnt {
                assert_eq!(dead, 1, "{after:?}");
            } else {
                assert_eq!(dead, 0, "{after:?}");
                // 0.3 between the ends, h_max 0.2: one sample is inserted between them.
                assert_eq!(after.len(), 9, "{after:?}");
                assert!(after.windows(2).all(|w| (w[1].0 - w[0].0).abs() <= H_MAX));
            }
        }
    }

    /// A chain end that has moved more than a spacing from its dead neighbour grows a new
    /// sample into the unburnt ground on that side (Huygens: the shadow behind an obstacle
    /// fills); with that ground burnt it grows none.
    #[test]
    fn a_chain_end_grows_into_unburnt_shadow() {
        for burnt in [false, true] {
            // The first sample, an open end, sits on the plane's edge at x = -0.6.
            let mut fire = plane(12, 1.2);
            // Live samples along x heading +z; the last one, dead, lags 0.5 to the side.
            let mut points = line(5, (-0.6, 0.0), (0.15, 0.0));
            points.push((0.5, -0.3));
            let fi = add_front(&mut fire, &points, &[Vec3::Z; 6], false);
            kill(&mut fire, fi, 5);
            if burnt {
                burn_around(&mut fire, (0.15, 0.0), 0.2, 7, Vec3::Z);
            }
            fire.resample();
            let after = samples_of(&fire, fi);
            let live = after.iter().filter(|s| s.2).count();
            if burnt {
                assert_eq!(live, 5, "{after:?}");
            } else {
                assert_eq!(live, 6, "{after:?}");
                // 3/4 of a spacing to the side of the end at x = 0, toward the dead sample.
                let grown = after[5];
                assert!(
                    (grown.0 - 0.75 * H_MAX).abs() < 0.02 && grown.1.abs() < 0.02,
                    "{grown:?}"
                );
            }
        }
    }

    /// An open front's end (lit on a boundary) that has left the boundary grows a sample
    /// into the unburnt strip between them, at either end of the chain; an end within 3/4
    /// of a spacing of the boundary, or beside burnt ground, grows none.
    #[test]
    fn an_open_end_that_left_the_boundary_grows_toward_it() {
        // (the end's x, the strip burnt, a sample grows); the plane's edges are at x = ±0.8,
        // and the front's other end sits on the one at -0.8.
        for (end_x, burnt, grows) in [
            (0.55, false, true),
            (0.72, false, false),
            (0.55, true, false),
        ] {
            for end_first in [true, false] {
                let mut fire = plane(16, 1.6);
                let mut points = line(11, (-0.8, 0.0), ((end_x + 0.8) / 10.0, 0.0));
                if end_first {
                    points.reverse();
                }
                let fi = add_front(&mut fire, &points, &[Vec3::Z; 11], false);
                if burnt {
                    burn_around(&mut fire, (end_x + 0.15, 0.0), 0.12, 7, Vec3::Z);
                }
                fire.resample();
                let after = samples_of(&fire, fi);
                let case = format!("end at {end_x}, burnt {burnt}, first {end_first}: {after:?}");
                assert_eq!(after.len(), if grows { 12 } else { 11 }, "{case}");
                if grows {
                    let grown = if end_first { after[0] } else { after[11] };
                    assert!(
                        (grown.0 - (end_x + 0.75 * H_MAX)).abs() < 0.02 && grown.1.abs() < 0.02,
                        "{case}"
                    );
                }
            }
        }
    }

    /// A wave wrapping an obstacle's reflex corner is a circle about the corner: samples
    /// grown into the corner's shadow start on that circle, never ahead of it (else the
    /// whole shadow burns early), and the wave does wrap round.
    #[test]
    fn growth_round_a_corner_starts_no_earlier_than_the_wave() {
        use std::sync::Arc;

        use crate::sim::testing::fence_open_ends;
        use crate::sim::{FireSim, FireSimSettings};
        use crate::surface::Surface;

        // An L: the quadrant x > 0, z > 0 is gone; the corner at the origin is reflex.
        let mesh = crate::shapes::grid_where(40, 40, 4.0, |x, z| x < 0.0 || z < 0.0);
        let surface = Arc::new(Surface::from_mesh(&mesh).unwrap());
        let settings = FireSimSettings {
            h_max: Some(H_MAX / 2.0),
            initial_samples: 3,
            dt: Some(0.025),
            k_wind: 0.0,
            ..FireSimSettings::default()
        };
        let mut fire = FireSim::new(surface, settings).unwrap();
        // A straight front in the left arm heading -z, its right end beside the wall x = 0.
        let fi = add_front(
            &mut fire,
            &line(12, (-0.56, 0.3), (0.05, 0.0)),
            &[Vec3::NEG_Z; 12],
            false,
        );
        fire.time = 0.0;
        fence_open_ends(&mut fire, fi);
        let corner = (0..fire.vertex_pos.len() as u32)
            .find(|&v| fire.vertex_pos[v as usize].length() < 1e-6)
            .unwrap();
        let mut wrapped = false;
        for _ in 0..40 {
            fire.step();
            let Some(tc) = fire.arrival_time(corner) else {
                continue;
            };
            let radius = (fire.time as f32 - tc) * fire.settings.speed;
            for i in 0..fire.samples.len() {
                let p = fire.samples.position[i];
                // In the shadow: past the corner on the far side of the wall x = 0.
                if fire.samples.alive[i] && p.x > 0.0 && p.z < 0.0 {
                    wrapped = true;
                    assert!(
                        p.length() <= radius + 0.15 * fire.h_max,
                        "a sample at {p} is ahead of the wave round the corner (radius {radius})"
                    );
                }
            }
        }
        assert!(wrapped, "the wave never wrapped round the corner");
    }

    /// A sample reaching the plane's edge stops and dies there, and its front line still
    /// sweeps the boundary vertices ahead of it: they burn at about the time the line
    /// reaches them, and no vertex past its span does.
    #[test]
    fn a_chain_end_at_a_boundary_dies_there_and_burns_the_rim() {
        let mut fire = plane(20, 2.0);
        // One sample heading +z, 0.03 below the rim at z = 1 (x = 0 is a vertex column).
        let fi = add_front(
            &mut fire,
            &line(3, (-0.1, 0.97), (0.1, 0.0)),
            &[Vec3::Z; 3],
            false,
        );
        for _ in 0..4 {
            fire.step();
        }
        assert_eq!(fire.fronts[fi].live, 0, "{:?}", samples_of(&fire, fi));
        let rim: Vec<u32> = (0..fire.vertex_pos.len() as u32)
            .filter(|&v| (fire.vertex_pos[v as usize].z - 1.0).abs() < 1e-6)
            .collect();
        let burnt: Vec<(f32, f32)> = rim
            .iter()
            .filter_map(|&v| Some((fire.vertex_pos[v as usize].x, fire.arrival_time(v)?)))
            .collect();
        // The rim vertices at x = -0.1, 0 and 0.1, each at 0.03 / speed.
        for x in [-0.1, 0.0, 0.1] {
            let t = burnt.iter().find(|b| (b.0 - x).abs() < 1e-4).map(|b| b.1);
            assert!(
                t.is_some_and(|t| (t - 0.03).abs() < 0.01),
                "x {x}: {burnt:?}"
            );
        }
    }
}
