//! Chain ends (module docs of [`crate::sim`], step 4): two ends separated by dead samples
//! rejoin while the ground between them is unburnt; an end beside unburnt shadow grows a
//! sample into it (Huygens), so fronts wrap around holes and along boundaries.

use crate::front::FrontSamples;
use crate::sim::FireSim;

/// Farthest apart two chain ends rejoin, in units of `h_max`.
const RECONNECT_SPACINGS: f32 = 2.0;
/// How far to the side of a chain end a grown sample starts, in units of `h_max`.
const GROW_SIDE_SPACINGS: f32 = 0.75;
/// A grown sample's projection onto the surface must land this close (units of `h_max`) to
/// where it was aimed; farther means the side is off the surface (a hole, past a boundary).
const ON_SURFACE_SPACINGS: f32 = 0.25;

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
    /// fronts), a new sample starts there, 3/4 h_max to the side, heading 45° toward the
    /// open side. Fronts so wrap around obstacles instead of leaving their shadow unburnt.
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
        let d = self.samples.direction[end];
        let side = pd - pe;
        let side = (side - d * side.dot(d)).normalize_or_zero();
        let q = pe + side * (GROW_SIDE_SPACINGS * self.h_max);
        let point = self.project_near(q, end, end, self.h_max);
        // Off the surface (over a hole or past a boundary), or already burnt: nothing to do.
        let on_surface = self
            .surface
            .position(point)
            .is_ok_and(|p| p.distance(q) < ON_SURFACE_SPACINGS * self.h_max);
        if !on_surface || !matches!(self.is_burnt(point), Ok(false)) {
            return 0;
        }
        let Ok(t) = self.surface.tangent_at(point, d + side) else {
            return 0;
        };
        let s = self.sample_from(&t, self.samples.speed[end]);
        out.push(s);
        1
    }
}
