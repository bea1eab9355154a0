//! Arrival relaxation: every vertex's arrival time from its burnt neighbours' (the eikonal
//! update of fast marching, Kimmel & Sethian 1998, with the virtual-source unfolding of
//! window propagation), run beside the fronts.
//!
//! # Why
//! Front samples give exact arrival times where they pass, but a sampled curve can lose
//! ground: samples die on boundaries, at vertices, at non-manifold edges and where a front
//! pinches around a thin part, and the front comes back late or never (the vertex under a
//! source on a cylinder's rim, the tip of a thin ear). The relaxation makes the burn state
//! right whatever happened to the samples, on any mesh:
//!
//! - **Coverage.** Each vertex that burns offers every neighbour still unburnt, a little
//!   later ([`OFFER_SPACINGS`] spacings of travel), an arrival time (below). A reachable vertex therefore always gets a finite
//!   estimate once the fire reaches its neighbourhood, and burns when the fire clock passes
//!   it — no ground the fire can reach stays unburnt, whatever the samples did. (The offer
//!   waits because by then the fronts have burnt every neighbour where they are healthy,
//!   which a per-vertex count shows without a walk: the relaxation costs nothing where it
//!   is not needed.)
//! - **Exactness.** The estimate across a face whose other two corners burnt from one arm
//!   of one front (same front, and headings within 60° or turned away from each other)
//!   is the distance from the *virtual source* those two times define — the point in the
//!   face's unfolded plane at distances `t_a·v` and `t_b·v` from them — when the straight
//!   line from it crosses their edge; otherwise the time along the edge from one corner.
//!   For a point source on developable ground the first is the exact geodesic distance;
//!   elsewhere the estimate is first-order accurate. Where two arms meet, their headings
//!   turned toward each other, their two times define no single source, and the "source"
//!   between them would be early: hence the heading test. Headings far apart but turned
//!   away from each other are one wave fanning out from a point: round an obstacle's
//!   corner, or onto the other sheets of a non-manifold edge. A reflex boundary corner
//!   offers its estimates as soon as it burns, since its shadow is where fronts lose
//!   ground.
//! - **Fronts stay the fire line.** A vertex waits for the relaxation only when no sample
//!   has burnt it a *grace* time after its estimate ([`GRACE_SPACINGS`] spacings of travel):
//!   where the fronts are right they burn every vertex first, and their times are kept.
//!   A sample's time later than the estimate by more than [`LATE_SPACINGS`] spacings of
//!   travel is replaced by the estimate, so a front that came back late (round a cylinder,
//!   round a handle) does not leave a late time. Neither rule touches a time once
//!   committed.
//! - **Limits.** The relaxation alone is first-order (about 0.5% of the largest distance
//!   on average, `tests/accuracy`): it is the fallback, the fronts are the method. Accepted
//!   lateness (under a quarter spacing) can add up ring after ring where no front passes,
//!   which is why the fronts grow into strips they leave (`front::chain_ends`).
//!
//! With wind or slope the speed law is anisotropic: fronts move at the speed of their
//! heading (the paper's normal speed), and a point reached along a path at each piece's own
//! speed would run ahead of them (crosswind, then into the wind). There the relaxation only
//! fills, and conservatively: along an edge at the speed of the burnt neighbour's heading,
//! across a face never faster than that heading's speed, in the wind its front felt; its
//! estimates never replace a sample's time. Every reachable vertex still burns, and as the
//! wind goes to zero each estimate tends to the calm one. Wet ground that comes due is
//! dropped, not retried: fire does not come back into ground that stopped it, as fronts do
//! not.
//!
//! The state (estimates per vertex, the vertices yet to offer theirs, a heap of pending
//! ones) is a function of the burn state and of the time it last took due vertices, so a
//! restored simulation rebuilds it and continues bit-identically.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use glam::Vec3;

use super::BurnState;
use crate::front::speed::SpeedLaw;
use crate::front::{FrontId, NO_FRONT};
use crate::surface::Surface;

/// Spacings (`h_max`) of travel a vertex waits past its estimate for a sample to burn it
/// before the relaxation does.
pub const GRACE_SPACINGS: f32 = 1.0;
/// Spacings of travel by which a sample's arrival time may trail the estimate before the
/// estimate replaces it.
pub const LATE_SPACINGS: f32 = 0.25;
/// Spacings of travel a burnt vertex waits before it offers its neighbours estimates: the
/// grace and the lateness a sample is allowed. A neighbour's estimate is rarely earlier than
/// its burnt neighbour's time, so it is offered by the time the neighbour would be due at
/// the latest, up to the allowed lateness. At the default spacing (¾ of an edge) healthy
/// fronts have by then burnt all but about one vertex in 25 of the neighbourhood: on the
/// front-step benchmark 4% of burnt vertices walk their faces to offer, against 45% after
/// one spacing. (On the accuracy matrix the mean error moves from 0.195% to 0.196%.)
pub const OFFER_SPACINGS: f32 = GRACE_SPACINGS + LATE_SPACINGS;

/// Spacings (`h_max`) an edge must exceed for its ends to offer estimates as soon as they
/// burn (as a reflex corner does): twice the offer delay, far above a regular mesh's edges
/// (about 1.33 spacings at the default spacing), reached only by slivers and coarse patches.
pub const LONG_EDGE_SPACINGS: f32 = 2.0 * OFFER_SPACINGS;

/// Corners whose fronts headed more than 60° apart when they burnt belong to different arms
/// of the wave (or two fronts): the edge between them gets no virtual source.
const ONE_ARM_COS: f32 = 0.5;

/// One estimate: when a vertex would burn, from which front, heading where, in what wind.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Estimate {
    pub time: f32,
    pub front: FrontId,
    pub direction: Vec3,
    pub wind: Vec3,
}

impl Estimate {
    const NONE: Self = Self {
        time: f32::INFINITY,
        front: NO_FRONT,
        direction: Vec3::ZERO,
        wind: Vec3::ZERO,
    };

    /// The earlier of two; ties go to the lower front id, then to the lower direction bits,
    /// so the winner never depends on the order offers come in.
    #[inline]
    fn beats(&self, other: &Self) -> bool {
        (
            self.time,
            self.front,
            self.direction.to_array().map(f32::to_bits),
        ) < (
            other.time,
            other.front,
            other.direction.to_array().map(f32::to_bits),
        )
    }
}

/// What an estimate reads.
pub(crate) struct RelaxContext<'a> {
    pub surface: &'a Surface,
    pub vertex_pos: &'a [Vec3],
    pub burn: &'a BurnState,
    pub law: SpeedLaw,
    pub uniform_fuel: Option<f32>,
    /// [`GRACE_SPACINGS`] spacings, as a distance.
    pub grace: f32,
    /// [`OFFER_SPACINGS`] spacings, as a distance.
    pub offer_delay: f32,
    /// [`LONG_EDGE_SPACINGS`] spacings, as a distance.
    pub long_edge: f32,
    /// Per vertex, the unburnt other corners of its faces (`FireSim`'s count).
    pub unburnt_corners: &'a [u32],
}

/// Per-vertex estimates and the heap of pending ones (module docs).
#[derive(Clone, Debug, Default)]
pub(crate) struct ArrivalRelaxation {
    estimate: Vec<Estimate>,
    /// The estimates' times alone (a sample's commit reads only these).
    time: Vec<f32>,
    /// `(due time bits, vertex)`: when a vertex burns unless a sample burns it first (its
    /// estimate plus the grace). Times are never negative, so their bits order as they do.
    /// An entry is stale once its vertex burnt or its estimate improved (the better one's
    /// entry comes first).
    heap: BinaryHeap<Reverse<(u32, u32)>>,
    /// The latest time vertices came due at ([`ArrivalRelaxation::pop_due`]): every entry
    /// due by then has been taken.
    pub until: f32,
    /// Burnt vertices that have not offered their neighbours estimates yet: a vertex offers
    /// [`OFFER_SPACINGS`] after it burnt (see [`ArrivalRelaxation::offer_waiting`]).
    /// Each with the time it offers at, so that the pass over them each step reads this
    /// list alone.
    waiting: Vec<(f32, u32)>,
    /// Vertices burnt by the relaxation rather than by a sample (statistics).
    pub filled: usize,
    /// Sample times replaced by an earlier estimate (statistics).
    pub corrected: usize,
}

impl ArrivalRelaxation {
    /// No estimates, for `vertices` vertices.
    pub fn new(vertices: usize) -> Self {
        Self {
            estimate: vec![Estimate::NONE; vertices],
            time: vec![f32::INFINITY; vertices],
            until: f32::NEG_INFINITY,
            ..Self::default()
        }
    }

    /// The time of `v`'s estimate (infinite when it has none).
    #[inline]
    pub fn estimate_time(&self, v: u32) -> f32 {
        self.time.get(v as usize).copied().unwrap_or(f32::INFINITY)
    }

    /// The estimate of `v`, if any.
    #[inline]
    pub fn estimate(&self, v: u32) -> Option<&Estimate> {
        self.estimate
            .get(v as usize)
            .filter(|e| e.front != NO_FRONT)
    }

    /// Recomputes every estimate from the burn state (after a restore): the same set of
    /// offers the burns made one by one, so the same minima — from the vertices whose offer
    /// was due by `until` (the others wait again) — and of the pending entries, those due
    /// by `until` (taken and dropped before the snapshot) are left out.
    pub fn rebuild(&mut self, ctx: &RelaxContext<'_>, until: f32) {
        self.estimate.clear();
        self.estimate.resize(ctx.burn.front.len(), Estimate::NONE);
        self.time.clear();
        self.time.resize(ctx.burn.front.len(), f32::INFINITY);
        self.heap.clear();
        self.waiting.clear();
        for x in 0..ctx.burn.front.len() as u32 {
            if !ctx.burn.is_burnt(x) {
                continue;
            }
            let due = offer_due(ctx, x);
            if due <= until {
                self.offer_neighbours(ctx, x);
            } else {
                self.waiting.push((due, x));
            }
        }
        let mut heap = std::mem::take(&mut self.heap).into_vec();
        heap.retain(|&Reverse((bits, v))| f32::from_bits(bits) > until && !ctx.burn.is_burnt(v));
        self.heap = heap.into();
        self.until = until;
    }

    /// Vertices just burnt: each offers its neighbours estimates once its offer delay has
    /// passed ([`ArrivalRelaxation::offer_waiting`]).
    pub fn wait(&mut self, ctx: &RelaxContext<'_>, burnt: &[u32]) {
        self.waiting
            .extend(burnt.iter().map(|&x| (offer_due(ctx, x), x)));
    }

    /// Every waiting vertex whose offer delay ([`OFFER_SPACINGS`]) has passed by `now`
    /// offers its unburnt neighbours their estimates.
    ///
    /// Offering late costs little in accuracy — a neighbour comes due a grace time after its
    /// estimate, which is rarely earlier than this vertex's time, so it is offered in time
    /// to burn within the allowed lateness of its due time, and a filled vertex keeps the
    /// estimate's time, not the time it burnt — and saves nearly all the work: by then the
    /// fronts have burnt almost every neighbour, which the unburnt-corner count says
    /// without a walk.
    pub fn offer_waiting(&mut self, ctx: &RelaxContext<'_>, now: f32) {
        let mut waiting = std::mem::take(&mut self.waiting);
        waiting.retain(|&(due, x)| {
            if due <= now {
                self.offer_neighbours(ctx, x);
                false
            } else {
                true
            }
        });
        self.waiting = waiting;
    }

    /// The pending vertex due first, if it is due at `now` and has not burnt, taken off the
    /// heap with its estimate. One that cannot burn now (wet, no fuel) is dropped: the fire
    /// does not come back into ground that stopped it, as fronts do not.
    pub fn pop_due(&mut self, burn: &BurnState, now: f32) -> Option<(u32, Estimate)> {
        self.until = now;
        while let Some(&Reverse((bits, v))) = self.heap.peek() {
            if f32::from_bits(bits) > now {
                return None;
            }
            self.heap.pop();
            if !burn.is_burnt(v) && burn.can_burn(v, now) {
                return Some((v, self.estimate[v as usize]));
            }
        }
        None
    }

    /// Takes the entries of burnt vertices off the top of the heap, so that
    /// [`ArrivalRelaxation::has_pending`] sees only live ones there.
    pub fn drop_stale(&mut self, burn: &BurnState) {
        while let Some(&Reverse((_, v))) = self.heap.peek() {
            if !burn.is_burnt(v) {
                break;
            }
            self.heap.pop();
        }
    }

    /// Whether some vertex is still waiting for its estimate (after
    /// [`ArrivalRelaxation::drop_stale`]).
    pub fn has_pending(&self) -> bool {
        !self.heap.is_empty() || !self.waiting.is_empty()
    }

    /// Vertex `x` has burnt: offers each unburnt neighbour across each face around `x` its
    /// arrival time from `x` (and from the face's third corner, when that burnt too).
    pub fn offer_neighbours(&mut self, ctx: &RelaxContext<'_>, x: u32) {
        let burn = ctx.burn;
        let xi = x as usize;
        // (Every neighbour burnt: nothing to offer, known without a walk, and tested first:
        // it is the common case.)
        if ctx.unburnt_corners[xi] == 0 {
            return;
        }
        let (tx, fx) = (burn.arrival[xi], burn.front[xi]);
        if fx == NO_FRONT || !tx.is_finite() {
            return;
        }
        let wind = burn.spread_wind[xi];
        let px = ctx.vertex_pos[xi];
        for &(f, c) in ctx.surface.vertex_faces(x) {
            if burn.face_burnt[f as usize] || ctx.surface.is_degenerate(f) {
                continue;
            }
            let verts = ctx.surface.face_verts(f);
            let c = usize::from(c);
            for (y, z) in [
                (verts[(c + 1) % 3], verts[(c + 2) % 3]),
                (verts[(c + 2) % 3], verts[(c + 1) % 3]),
            ] {
                let yi = y as usize;
                // Wetness is tested when the vertex comes due (it changes with time; the
                // estimates must not, see `rebuild`).
                let fuel = ctx.uniform_fuel.unwrap_or(burn.fuel[yi]);
                if burn.is_burnt(y) || fuel <= 0.0 {
                    continue;
                }
                let py = ctx.vertex_pos[yi];
                // Along the edge from x. (Lengths in f64: squared coordinates near 1e20 and
                // beyond overflow f32.)
                let edge = py.as_dvec3() - px.as_dvec3();
                let len64 = edge.length();
                if len64 <= 0.0 || !len64.is_finite() {
                    continue;
                }
                let (len, d) = (len64 as f32, (edge / len64).as_vec3());
                // Fronts move at the speed of their heading (the paper's normal speed), not
                // of the path a point takes: with wind, an edge pointing downwind of the
                // wave would otherwise carry it faster than any front moves.
                let heading = burn.direction[xi];
                let v = if ctx.law.is_isotropic() {
                    ctx.law.speed * fuel
                } else if heading != Vec3::ZERO {
                    ctx.law.at(heading, wind, fuel)
                } else {
                    ctx.law.at(d, wind, fuel)
                };
                let mut best = Estimate::NONE;
                if v > 0.0 {
                    best = Estimate {
                        time: tx + len / v,
                        front: fx,
                        direction: d,
                        wind,
                    };
                }
                // Across the face from the virtual source of x and z, taken from the lower
                // numbered of the two, so that either one's burn offers the same bits.
                let zi = z as usize;
                let (pz, tz) = (ctx.vertex_pos[zi], burn.arrival[zi]);
                // Two arms of one front meeting (headings apart, turned toward each other)
                // define no single source; headings apart but turned away from each other
                // are one wave fanning out from a point (round an obstacle's corner).
                let (hx, hz) = (burn.direction[xi], burn.direction[zi]);
                let one_arm = burn.front[zi] == fx
                    && (hx.dot(hz) > ONE_ARM_COS || (hz - hx).dot(pz - px) > 0.0);
                let across = if !one_arm {
                    None
                } else if x < z {
                    virtual_source(ctx, (px, tx, heading), (pz, tz), py, wind, fuel)
                        .map(|e| (e, wind))
                } else {
                    let wz = burn.spread_wind[zi];
                    let hz = burn.direction[zi];
                    virtual_source(ctx, (pz, tz, hz), (px, tx), py, wz, fuel).map(|e| (e, wz))
                };
                if let Some(((time, direction), wind)) = across
                    && time < best.time
                {
                    best = Estimate {
                        time,
                        front: fx,
                        direction,
                        wind,
                    };
                }
                let grace = ctx.grace / (ctx.law.speed * fuel);
                self.offer(y, best, grace);
            }
        }
    }

    /// Offers `y` estimate `e`, due `grace` seconds after it.
    #[inline]
    fn offer(&mut self, y: u32, e: Estimate, grace: f32) {
        if e.front == NO_FRONT || !e.time.is_finite() {
            return;
        }
        let slot = &mut self.estimate[y as usize];
        if e.beats(slot) {
            *slot = e;
            self.time[y as usize] = e.time;
            let due = e.time + grace;
            if due.is_finite() {
                // Times are never negative (fires start at time 0 or later).
                self.heap.push(Reverse((due.max(0.0).to_bits(), y)));
            }
        }
    }
}

/// Boundary vertices whose corner angles add up to more than this (radians) are reflex
/// corners of the domain: a wave passing one wraps round it as a circle about it (a
/// notch's corner, a hole's). A wavy or straight rim's vertices sum to about π.
pub(crate) const REFLEX_CORNER_ANGLE: f64 = 1.25 * std::f64::consts::PI;

/// When the wave can reach point `q` round the burnt reflex corners ([`REFLEX_CORNER_ANGLE`])
/// among the corners of `faces` within `reach` of it: the earliest of a corner's time plus
/// the straight distance from it, the exact geodesic distance in a corner's shadow on flat
/// ground; infinite when there is no such corner. Chain ends grow new samples in a
/// corner's shadow no earlier than this ([`crate::front::chain_ends`]).
pub(crate) fn around_corners(ctx: &RelaxContext<'_>, faces: &[u32], q: Vec3, reach: f32) -> f32 {
    let burn = ctx.burn;
    let mut best = f32::INFINITY;
    for &f in faces {
        for c in ctx.surface.face_verts(f) {
            let ci = c as usize;
            if !is_reflex_corner(ctx.surface, c)
                || !burn.is_burnt(c)
                || ctx.vertex_pos[ci].distance(q) > reach
            {
                continue;
            }
            let fuel = ctx.uniform_fuel.unwrap_or(burn.fuel[ci]);
            let heading = burn.direction[ci];
            // (The speed as in the estimates above: the heading's, with wind.)
            let v = if ctx.law.is_isotropic() || heading == Vec3::ZERO {
                ctx.law.speed * fuel
            } else {
                ctx.law.at(heading, burn.spread_wind[ci], fuel)
            };
            if v > 0.0 {
                best = best.min(burn.arrival[ci] + ctx.vertex_pos[ci].distance(q) / v);
            }
        }
    }
    best
}

/// When burnt vertex `x` offers its neighbours estimates: [`OFFER_SPACINGS`] of travel after
/// it burnt; at once at a reflex corner or at the end of a long edge
/// ([`LONG_EDGE_SPACINGS`]).
///
/// Fronts lose ground in a corner's shadow, where the estimate from the corner is the exact
/// time: offered at once, it corrects a sample that wraps the corner late before that late
/// time spreads. Across long edges (a thin finger's sliver sides, from root to tip) the
/// estimates a vertex has early are along those edges, a spacing or more late where the
/// wave crosses them; the good one often comes from a neighbour that burns just after the
/// vertex was due, and offered a delay later it would find the late time committed.
#[inline]
fn offer_due(ctx: &RelaxContext<'_>, x: u32) -> f32 {
    let xi = x as usize;
    if is_reflex_corner(ctx.surface, x)
        || ctx
            .surface
            .longest_edge(x)
            .is_some_and(|l| l > ctx.long_edge)
    {
        return ctx.burn.arrival[xi];
    }
    let fuel = ctx.uniform_fuel.unwrap_or(ctx.burn.fuel[xi]);
    ctx.burn.arrival[xi] + ctx.offer_delay / (ctx.law.speed * fuel)
}

/// Whether `v` is a reflex corner of the surface's boundary ([`REFLEX_CORNER_ANGLE`]).
#[inline]
pub(crate) fn is_reflex_corner(surface: &Surface, v: u32) -> bool {
    surface.vertex_kind(v) == Some(crate::VertexKind::Boundary)
        && surface
            .angle_sum(v)
            .is_some_and(|a| a > REFLEX_CORNER_ANGLE)
}

/// Arrival time at `c` from the virtual source that reached `a` at `ta` (heading `ha`) and
/// `b` at `tb`, unfolded into the plane of the face `abc`, and the direction of spread at
/// `c`; `None` when no such source exists or its straight line to `c` misses the edge `ab`.
///
/// Times become distances at the speed of the wave's heading at `a` (calm: `speed · fuel`);
/// with wind that is what makes the fitted source lie where the wave came from (upwind, a
/// slow wave's times would otherwise put it far off to the side, and the "source" would
/// carry the fire crosswind into the wind).
#[inline]
fn virtual_source(
    ctx: &RelaxContext<'_>,
    (a, ta, ha): (Vec3, f32, Vec3),
    (b, tb): (Vec3, f32),
    c: Vec3,
    wind: Vec3,
    fuel: f32,
) -> Option<(f32, Vec3)> {
    if !tb.is_finite() {
        return None;
    }
    let scale = if ctx.law.is_isotropic() || ha == Vec3::ZERO {
        ctx.law.speed * fuel
    } else {
        ctx.law.at(ha, wind, fuel)
    };
    if scale <= 0.0 {
        return None;
    }
    let (da, db) = (f64::from(ta * scale), f64::from(tb * scale));
    let (a, b, c) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
    let e = b - a;
    let l = e.length();
    if l <= 0.0 {
        return None;
    }
    let u = e / l;
    let ac = c - a;
    let cx = ac.dot(u);
    let w = ac - u * cx;
    let cy = w.length();
    if cy <= 1e-9 * l {
        return None;
    }
    let n = w / cy;
    // The source s = (sx, -sy) on the far side of ab from c (differences of squares
    // factored: the times are large next to the edge).
    let sx = ((da - db) * (da + db) / l + l) * 0.5;
    let sy2 = (da - sx) * (da + sx);
    if sy2.is_nan() || sy2 < 0.0 {
        return None;
    }
    let sy = sy2.sqrt();
    // Where the line from s to c crosses ab.
    let px = sx + (cx - sx) * sy / (sy + cy);
    if !(0.0..=l).contains(&px) {
        return None;
    }
    let to_c = u * (cx - sx) + n * (cy + sy);
    let dist = to_c.length();
    if dist <= 0.0 || !dist.is_finite() {
        return None;
    }
    let d = (to_c / dist).as_vec3();
    let dist = dist as f32;
    if ctx.law.is_isotropic() {
        return Some((dist / scale, d));
    }
    // With wind or slope, never faster than the wave's heading at `a` went (see the module
    // docs): the estimate fills, it must not outrun the fronts.
    let v = ctx.law.at(d, wind, fuel).min(scale);
    if v <= 0.0 {
        return None;
    }
    // The piece from the source to the edge at the speed the times were measured in, the
    // rest at the speed of this direction.
    let rest = dist * (cy / (sy + cy)) as f32;
    Some(((dist - rest) / scale + rest / v, d))
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use crate::sim::testing::plane;

    /// A vertex offers its neighbours estimates a delay after it burns, but at once when one
    /// of its edges is long (a coarse plane's edges are 5 spacings, a fine one's half).
    #[test]
    fn the_ends_of_long_edges_offer_at_once() {
        for (n, long) in [(4, true), (40, false)] {
            let mut fire = plane(n, 4.0);
            let v = (0..fire.vertex_pos.len() as u32)
                .find(|&v| fire.vertex_pos[v as usize].length() < 1e-4)
                .unwrap();
            fire.burn_vertex(v, 0.1, 0, Vec3::X, Vec3::ZERO);
            fire.mark_faces_around(v);
            let mut relax = std::mem::take(&mut fire.relax);
            let ctx = fire.relax_context();
            let neighbours: Vec<u32> = fire
                .surface
                .vertex_faces(v)
                .iter()
                .flat_map(|&(f, _)| fire.surface.face_verts(f))
                .filter(|&y| y != v)
                .collect();
            let offered = |relax: &super::ArrivalRelaxation| {
                neighbours
                    .iter()
                    .all(|&y| relax.estimate_time(y).is_finite())
            };
            relax.wait(&ctx, &[v]);
            relax.offer_waiting(&ctx, 0.1);
            assert_eq!(offered(&relax), long, "{n} × {n} quads, at once");
            relax.offer_waiting(&ctx, 0.1 + ctx.offer_delay / ctx.law.speed);
            assert!(offered(&relax), "{n} × {n} quads, after the delay");
        }
    }

    /// Two burnt corners of a face, 0.1 from a point the wave fans out from (round an
    /// obstacle's corner: headings 90° apart, turned away from each other), give the third
    /// corner the distance from that point; turned toward each other (two arms meeting)
    /// they give no source, only the time along an edge.
    #[test]
    fn corners_fanning_out_define_a_source_and_meeting_arms_do_not() {
        for (fanning, want) in [(true, 0.1 * std::f32::consts::SQRT_2), (false, 0.2)] {
            let mut fire = plane(40, 4.0);
            let pos = fire.vertex_pos.clone();
            let at = |p: Vec3| {
                (0..pos.len() as u32)
                    .find(|&v| pos[v as usize].distance(p) < 1e-4)
                    .unwrap()
            };
            // A face with corners (±0.1, 0), (0, 0.1) and (±0.1, 0.1), not the origin.
            let (a, b, x) = [1.0f32, -1.0]
                .into_iter()
                .map(|s| {
                    (
                        at(Vec3::new(0.1 * s, 0.0, 0.0)),
                        at(Vec3::new(0.0, 0.0, 0.1)),
                        at(Vec3::new(0.1 * s, 0.0, 0.1)),
                    )
                })
                .find(|&(a, b, x)| {
                    fire.surface.vertex_faces(a).iter().any(|&(f, _)| {
                        let v = fire.surface.face_verts(f);
                        v.contains(&b) && v.contains(&x)
                    })
                })
                .unwrap();
            let out = |v: u32| pos[v as usize].normalize() * if fanning { 1.0 } else { -1.0 };
            for v in [a, b] {
                fire.burn_vertex(v, 0.1, 0, out(v), Vec3::ZERO);
                fire.mark_faces_around(v);
            }
            let mut relax = std::mem::take(&mut fire.relax);
            let ctx = fire.relax_context();
            relax.offer_neighbours(&ctx, a);
            relax.offer_neighbours(&ctx, b);
            let got = relax.estimate_time(x);
            assert!(
                (got - want).abs() < 1e-4,
                "fanning {fanning}: estimate {got}, want {want}"
            );
        }
    }
}
