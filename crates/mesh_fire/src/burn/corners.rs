//! Reflex corners as pseudo-sources: no vertex burns later than the fire can reach it along
//! a traced path from a burnt reflex boundary corner (a hole's corner, a notch's).
//!
//! # Why
//! In a corner's shadow the wave is a circle about the corner (window propagation calls
//! the corner a pseudo-source). The fronts wrap a corner a little late — a chain end follows
//! the wall, the samples grown beside it start from the end's time — and a front that
//! entered the shadow late stays late by that offset across the whole shadow; the
//! relaxation's estimates there come from the same late neighbours, so they agree with it.
//! The corner itself burns on time (it offers estimates as soon as it burns,
//! [`super::relax`]), and from it the distance is known exactly: along any path on the
//! surface from the corner, the fire arrives no later than the corner's time plus the
//! path's length over the speed.
//!
//! # The rule
//! When a vertex commits (by a sample or by the relaxation) later than a burnt reflex
//! corner within [`CORNER_REACH_SPACINGS`] plus the straight distance from it allows (by
//! more than the lateness a sample may have, [`super::relax::LATE_SPACINGS`]), a
//! straightest geodesic is traced from the vertex toward the corner. If it reaches the
//! corner, its length bounds the arrival: the vertex takes the corner's time plus that
//! length. The bound is an *upper* bound of the true arrival time whenever the corner's own
//! time is not early — the traced path is a path on the surface — so the rule can only
//! remove lateness, never make a time early. On flat ground in the corner's sight the
//! path is the straight line and the bound is the exact distance; where the trace misses
//! the corner (a hole in the way, curved ground bending it away) nothing changes.
//!
//! Calm fires with uniform fuel only: with wind or slope the speed along the path is not
//! the heading's, and with varying fuel not one number (there the estimates only fill, see
//! [`super::relax`]). A mesh without reflex corners pays nothing.

use glam::Vec3;

use crate::front::FrontId;
use crate::sim::FireSim;
use crate::surface::{Surface, SurfacePoint};

/// Spacings (`h_max`) from a reflex corner within which vertices are bounded by it: a
/// corner's shadow where fronts lag, and few corners per vertex to try.
pub const CORNER_REACH_SPACINGS: f32 = 16.0;

/// The reflex boundary corners of a surface ([`super::relax::REFLEX_CORNER_ANGLE`]), in
/// order of their x coordinate, so that a vertex looks only at those in its slab of x: a
/// scanned mesh's jagged boundary has thousands.
#[derive(Clone, Debug, Default)]
pub(crate) struct ReflexCorners {
    /// Each corner's x coordinate, ascending.
    x: Vec<f32>,
    /// The corners, in the same order (vertex order among equal x).
    vertex: Vec<u32>,
}

impl ReflexCorners {
    pub(crate) fn of(surface: &Surface, vertex_pos: &[Vec3]) -> Self {
        let mut corners: Vec<(f32, u32)> = (0..surface.vertex_count() as u32)
            .filter(|&v| super::relax::is_reflex_corner(surface, v))
            .map(|v| (vertex_pos[v as usize].x, v))
            .collect();
        corners.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let (x, vertex) = corners.into_iter().unzip();
        Self { x, vertex }
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.vertex.is_empty()
    }

    /// The corners whose x lies within `reach` of `x`.
    pub(crate) fn near_x(&self, x: f32, reach: f32) -> &[u32] {
        let lo = self.x.partition_point(|&c| c < x - reach);
        let hi = self.x.partition_point(|&c| c <= x + reach);
        &self.vertex[lo..hi.max(lo)]
    }

    #[cfg(test)]
    pub(crate) fn contains(&self, v: u32) -> bool {
        self.vertex.contains(&v)
    }
}

impl FireSim {
    /// The earliest time a burnt reflex corner bounds vertex `x`'s arrival at, when it is
    /// earlier than `t` by more than `late` (a distance): that time, the corner's front and
    /// the direction from the corner. `None` for a fire with wind, slope or varying fuel.
    pub(crate) fn corner_bound(&self, x: u32, t: f32, late: f32) -> Option<(f32, FrontId, Vec3)> {
        if self.reflex_corners.is_empty() || !self.speed_law().is_isotropic() {
            return None;
        }
        let v = self.settings.speed * self.uniform_fuel?;
        if v <= 0.0 {
            return None;
        }
        let reach = CORNER_REACH_SPACINGS * self.h_max;
        let px = self.vertex_pos[x as usize];
        let mut best: Option<(f32, FrontId, Vec3)> = None;
        for &c in self.reflex_corners.near_x(px.x, reach) {
            let ci = c as usize;
            let tc = self.burn.arrival[ci];
            let pc = self.vertex_pos[ci];
            let straight = px.distance(pc);
            // (Straight distance first: the trace runs only where the bound could win.)
            let bar = best.map_or(t - late / v, |b| b.0);
            if !self.burn.is_burnt(c) || straight > reach || straight <= 0.0 {
                continue;
            }
            if tc + straight / v >= bar {
                continue;
            }
            let Some(length) = traced_length(&self.surface, x, px, pc) else {
                continue;
            };
            let bound = tc + length / v;
            if bound < bar {
                best = Some((bound, self.burn.front[ci], (px - pc) / straight));
            }
        }
        best
    }
}

/// The length of a straightest geodesic from vertex `x` (at `from`) toward the corner at
/// `to`, traced for the straight distance (a little more), when it ends at the corner: the
/// traced length plus the gap left; `None` when it goes elsewhere.
fn traced_length(surface: &Surface, x: u32, from: Vec3, to: Vec3) -> Option<f32> {
    let &(face, corner) = surface.vertex_faces(x).first()?;
    let mut bary = [0.0; 3];
    bary[usize::from(corner)] = 1.0;
    let straight = from.distance(to);
    let trace = surface
        .trace(
            SurfacePoint::new(face, bary),
            to - from,
            straight * (1.0 + 1e-4),
            None,
        )
        .ok()?;
    let gap = surface.position(trace.end).ok()?.distance(to);
    (gap <= 1e-3 * straight).then_some(trace.advance.length + gap)
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::Vec3;

    use crate::burn::relax::LATE_SPACINGS;
    use crate::shapes::grid_where;
    use crate::sim::{FireSim, FireSimSettings};
    use crate::surface::Surface;

    fn nearest(fire: &FireSim, p: Vec3) -> u32 {
        (0..fire.vertex_pos.len() as u32)
            .min_by(|&a, &b| {
                let d = |v: u32| fire.vertex_pos[v as usize].distance(p);
                d(a).total_cmp(&d(b))
            })
            .unwrap()
    }

    /// An L (the quadrant x > 0, z > 0 gone) with a square hole in its lower right: the
    /// reflex corner at the origin, burnt at 1, bounds a late vertex in its shadow by 1 plus
    /// the straight distance, but neither a vertex behind the hole (no straight path) nor
    /// one only a little late, nor anything in a fire with slope coupling.
    #[test]
    fn a_burnt_reflex_corner_bounds_the_late_vertices_in_its_sight() {
        let mesh = grid_where(40, 40, 4.0, |x, z| {
            (x < 0.0 || z < 0.0) && !((x - 0.4).abs() < 0.12 && (z + 0.4).abs() < 0.12)
        });
        let surface = Arc::new(Surface::from_mesh(&mesh).unwrap());
        let fire_with = |k_slope| {
            let settings = FireSimSettings {
                k_slope,
                k_wind: 0.0,
                ..FireSimSettings::default()
            };
            let mut fire = FireSim::new(Arc::clone(&surface), settings).unwrap();
            let corner = nearest(&fire, Vec3::ZERO);
            assert!(fire.reflex_corners.contains(corner));
            fire.burn_vertex(corner, 1.0, 7, Vec3::X, Vec3::ZERO);
            fire
        };
        let fire = fire_with(0.0);
        let late = LATE_SPACINGS * fire.h_max;
        let v = fire.settings.speed;
        let shadow = nearest(&fire, Vec3::new(0.6, 0.0, -0.1));
        let d = fire.vertex_pos[shadow as usize].length();
        let (t, front, from) = fire.corner_bound(shadow, 1.0 + d / v + 0.2, late).unwrap();
        assert!(
            (t - (1.0 + d / v)).abs() < 1e-4,
            "bound {t}, want {}",
            1.0 + d / v
        );
        assert_eq!(front, 7);
        assert!(from.dot(fire.vertex_pos[shadow as usize]) > 0.99 * d);
        // Within the lateness a sample may have: left alone.
        assert!(
            fire.corner_bound(shadow, 1.0 + d / v + 0.5 * late / v, late)
                .is_none()
        );
        // Behind the hole, seen from the corner: no straight path, no bound.
        let behind = nearest(&fire, Vec3::new(0.7, 0.0, -0.7));
        let reach = super::CORNER_REACH_SPACINGS * fire.h_max;
        assert!(fire.vertex_pos[behind as usize].length() < reach);
        assert!(fire.corner_bound(behind, 100.0, late).is_none());
        // The calm fire's rule only.
        assert!(fire_with(1.0).corner_bound(shadow, 100.0, late).is_none());
    }

    /// The corners in a slab of x are exactly those within reach along x, whatever the
    /// order the mesh numbers them in.
    #[test]
    fn corners_are_found_by_their_slab_of_x() {
        // A comb: notches along z = 0, every one a pair of reflex corners.
        let mesh = grid_where(48, 8, 4.0, |x, z| {
            !(z > 0.0 && (x * 3.0).rem_euclid(1.0) < 0.4)
        });
        let surface = Arc::new(Surface::from_mesh(&mesh).unwrap());
        let fire = FireSim::new(Arc::clone(&surface), FireSimSettings::default()).unwrap();
        let corners = &fire.reflex_corners;
        let all: Vec<u32> = (0..fire.vertex_pos.len() as u32)
            .filter(|&v| crate::burn::relax::is_reflex_corner(&surface, v))
            .collect();
        assert!(all.len() >= 10, "{} corners", all.len());
        for (x, reach) in [
            (0.0, 0.3),
            (-1.9, 0.5),
            (1.0, 0.05),
            (5.0, 1.0),
            (0.3, 10.0),
        ] {
            let mut found = corners.near_x(x, reach).to_vec();
            found.sort_unstable();
            let want: Vec<u32> = all
                .iter()
                .copied()
                .filter(|&v| (fire.vertex_pos[v as usize].x - x).abs() <= reach)
                .collect();
            assert_eq!(found, want, "x {x}, reach {reach}");
        }
    }
}
