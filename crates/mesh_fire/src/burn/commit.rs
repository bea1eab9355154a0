//! Stage 3, the commit: the step's burn candidates become arrival times, front ids and
//! burnt faces; then the arrival relaxation ([`super::relax`]) fills what no sample burnt.

use std::sync::Arc;

use glam::Vec3;

use crate::burn::pockets::{ENCLOSED_CLUSTER, POCKET_CLUSTER};
use crate::burn::relax::{
    GRACE_SPACINGS, LATE_SPACINGS, LONG_EDGE_SPACINGS, OFFER_SPACINGS, RelaxContext,
};
use crate::front::{FrontId, NO_FRONT};
use crate::sim::FireSim;
use crate::surface::prefetch;

/// Steps between prunings of the burning-vertex list.
const BURNING_PRUNE_STEPS: u64 = 8;

impl FireSim {
    /// Stage 3: commits the step's burn candidates (arrival times, burnt faces, enclosed
    /// pockets) and prunes the burning-vertex list. Returns the vertices that burnt.
    pub fn mark_burnt(&mut self) -> u32 {
        let newly_burnt = self.commit();
        // Emitters stop when their ground burns out (or was extinguished); the list is pruned
        // every few steps so its upkeep stays small next to the fronts.
        let now = self.time as f32;
        if self.steps.is_multiple_of(BURNING_PRUNE_STEPS) && self.burning_until <= now {
            let burn_out = &self.burn.burn_out;
            self.burning.retain(|&v| burn_out[v as usize] > now);
            self.burning_until = earliest_burn_out(&self.burning, burn_out);
        }
        newly_burnt
    }

    /// Proposes that vertex `x` burnt at `tau`, by `front` heading `dir`; the earliest
    /// proposal of the step wins (ties go to the lower front id).
    #[inline]
    pub(crate) fn offer(&mut self, x: u32, tau: f32, front: FrontId, dir: Vec3, wind: Vec3) {
        let xi = x as usize;
        let pending = self.pending_time[xi];
        if pending.is_infinite() {
            self.touched.push(x);
        }
        if tau < pending || (tau == pending && front < self.pending_front[xi]) {
            self.pending_time[xi] = tau;
            self.pending_front[xi] = front;
            self.pending_dir[xi] = dir;
            self.pending_wind[xi] = wind;
        }
    }

    /// Commits this step's candidates: arrival times, front ids, burnt faces.
    pub(crate) fn commit(&mut self) -> u32 {
        let mut touched = std::mem::take(&mut self.touched);
        let now = self.time as f32;
        let mut count = 0;
        // Candidates whose time has not come yet (a boundary vertex ahead of a dying sample,
        // an enclosed vertex estimated from its neighbours) wait for a later step.
        let mut later = std::mem::take(&mut self.later);
        later.clear();
        touched.retain(|&x| {
            let xi = x as usize;
            let (t, f) = (self.pending_time[xi], self.pending_front[xi]);
            if f != NO_FRONT && self.burn.front[xi] == NO_FRONT && t > now {
                later.push(x);
                false
            } else {
                true
            }
        });
        // The vertices burning now were last read steps ago, if ever: ask for all of their
        // rows at once, rather than wait on each in turn below.
        for &x in &touched {
            let xi = x as usize;
            prefetch::<_, true>(self.surface.vertex_faces(x), 0);
            prefetch::<_, true>(&self.burn.direction, xi);
            prefetch::<_, true>(&self.burn.burn_out, xi);
            prefetch::<_, true>(&self.burn.arrival, xi);
            prefetch::<_, true>(&self.reachable, xi);
        }
        let late = LATE_SPACINGS * self.h_max;
        // (With wind or slope the estimates only fill: see `burn::relax`.)
        let isotropic = self.speed_law().is_isotropic();
        let mut newly = std::mem::take(&mut self.newly);
        newly.clear();
        for &x in &touched {
            let xi = x as usize;
            let (mut t, mut f) = (self.pending_time[xi], self.pending_front[xi]);
            let (mut dir, mut wind) = (self.pending_dir[xi], self.pending_wind[xi]);
            self.pending_time[xi] = f32::INFINITY;
            self.pending_front[xi] = NO_FRONT;
            // Ground wetted since the candidate was offered does not burn.
            if f == NO_FRONT || self.burn.front[xi] != NO_FRONT || !self.can_burn(x, now) {
                continue;
            }
            // A sample that comes back late (its front went round) does not leave a late
            // time: the neighbours' estimate stands (see `burn::relax`).
            let fuel = self.uniform_fuel.unwrap_or_else(|| self.burn.fuel[xi]);
            if isotropic
                && t > self.relax.estimate_time(x) + late / (self.settings.speed * fuel)
                && let Some(e) = self.relax.estimate(x)
            {
                (t, f, dir, wind) = (e.time, e.front, e.direction, e.wind);
                self.relax.corrected += 1;
            }
            if let Some((bound, front, from)) = self.upper_bound(x, t, late) {
                (t, f, dir, wind) = (bound, front, from, Vec3::ZERO);
                self.relax.corrected += 1;
            }
            count += 1;
            self.burn_vertex(x, t, f, dir, wind);
            newly.push(x);
        }
        // Faces and enclosed neighbours, once every vertex of the step is in.
        let surface = Arc::clone(&self.surface);
        for &x in &touched {
            for &(face, _) in surface.vertex_faces(x) {
                let fi = face as usize;
                if self.burn.face_burnt[fi] {
                    continue;
                }
                let verts = self.surface.face_verts(face);
                self.burn_face_if_done(fi, verts);
                for y in verts {
                    // A vertex some sample is about to burn is no pocket. (The tests read
                    // nothing that changes here, so their order is free: the cheapest first.)
                    if self.burn.is_burnt(y)
                        || !self.few_unburnt_neighbours(y)
                        || self.pending_front[y as usize] != NO_FRONT
                        || !self.can_burn(y, self.time as f32)
                    {
                        continue;
                    }
                    // Each candidate is flooded once a step.
                    let stamp = &mut self.checked[y as usize];
                    if *stamp == self.steps {
                        continue;
                    }
                    *stamp = self.steps;
                    self.collect_enclosed(y, ENCLOSED_CLUSTER);
                }
            }
        }
        let seeds = std::mem::take(&mut self.death_seeds);
        for &y in &seeds {
            if !self.burn.is_burnt(y)
                && self.pending_front[y as usize] == NO_FRONT
                && self.can_burn(y, now)
            {
                self.collect_enclosed(y, POCKET_CLUSTER);
            }
        }
        self.death_seeds = seeds;
        self.death_seeds.clear();
        count += self.relax_arrivals(&mut newly);
        self.newly = newly;
        touched.clear();
        touched.extend_from_slice(&later);
        self.touched = touched;
        self.later = later;
        count
    }

    /// Burns vertex `x` at time `t`, by front `f` heading `dir` in wind `wind`.
    pub(crate) fn burn_vertex(&mut self, x: u32, t: f32, f: FrontId, dir: Vec3, wind: Vec3) {
        let xi = x as usize;
        self.burn.arrival[xi] = t;
        self.burn.front[xi] = f;
        self.burn.direction[xi] = dir;
        self.burn.spread_wind[xi] = wind;
        self.burn.level[xi] = 1.0;
        let fuel = self.uniform_fuel.unwrap_or_else(|| self.burn.fuel[xi]);
        self.burn.burn_out[xi] = t + self.settings.burn_time * fuel;
        self.burning_until = self.burning_until.min(self.burn.burn_out[xi]);
        self.burning.push(x);
        self.remove_unburnt_corner(x);
        if self.reachable[xi] {
            self.unburnt_reachable = self.unburnt_reachable.saturating_sub(1);
        }
    }

    /// Marks the faces around `x` whose three corners have burnt.
    pub(crate) fn mark_faces_around(&mut self, x: u32) {
        let surface = Arc::clone(&self.surface);
        for &(face, _) in surface.vertex_faces(x) {
            let fi = face as usize;
            if !self.burn.face_burnt[fi] {
                self.burn_face_if_done(fi, surface.face_verts(face));
            }
        }
    }

    /// Marks face `fi` (corners `verts`) burnt once all three corners are.
    #[inline]
    pub(crate) fn burn_face_if_done(&mut self, fi: usize, verts: [u32; 3]) {
        if verts.iter().all(|&v| self.burn.is_burnt(v)) {
            self.burn.face_burnt[fi] = true;
            self.burnt_area += self.face_area[fi];
        }
    }

    /// The earliest time the paths known to be upper bounds give vertex `x` (committing at
    /// `t`), when earlier than `t` by more than `late` (a distance): from a burnt reflex
    /// corner ([`super::corners`]), then from a burnt vertex beside it, through an edge or
    /// across two faces ([`super::edges`]). With it, the front and the heading that time came by.
    fn upper_bound(&self, x: u32, t: f32, late: f32) -> Option<(f32, FrontId, Vec3)> {
        let corner = self.corner_bound(x, t, late);
        let t = corner.map_or(t, |c| c.0);
        self.edge_bound(x, t, late).or(corner)
    }

    pub(crate) fn relax_context(&self) -> RelaxContext<'_> {
        RelaxContext {
            surface: &self.surface,
            vertex_pos: &self.vertex_pos,
            burn: &self.burn,
            law: self.speed_law(),
            uniform_fuel: self.uniform_fuel,
            grace: GRACE_SPACINGS * self.h_max,
            offer_delay: OFFER_SPACINGS * self.h_max,
            long_edge: LONG_EDGE_SPACINGS * self.h_max,
            unburnt_corners: &self.unburnt_corners,
        }
    }

    /// Offers the neighbours of the vertices in `newly` their estimates, then burns every
    /// vertex whose estimate is due and that no sample burnt, in order of due time, each
    /// offering its own neighbours in turn (see [`crate::burn::relax`]). Returns how many.
    pub(crate) fn relax_arrivals(&mut self, newly: &mut Vec<u32>) -> u32 {
        let mut relax = std::mem::take(&mut self.relax);
        let now = self.time as f32;
        let ctx = self.relax_context();
        relax.wait(&ctx, newly);
        relax.offer_waiting(&ctx, now);
        let mut count = 0;
        let late = LATE_SPACINGS * self.h_max;
        while let Some((y, e)) = relax.pop_due(&self.burn, now) {
            let (t, f, dir, wind) = match self.upper_bound(y, e.time, late) {
                Some((bound, front, from)) => (bound, front, from, Vec3::ZERO),
                None => (e.time, e.front, e.direction, e.wind),
            };
            self.burn_vertex(y, t, f, dir, wind);
            self.mark_faces_around(y);
            relax.filled += 1;
            count += 1;
            let ctx = self.relax_context();
            relax.offer_neighbours(&ctx, y);
        }
        relax.drop_stale(&self.burn);
        newly.clear();
        self.relax = relax;
        count
    }
}

/// The earliest burn-out time of `burning` (infinite when empty).
pub(crate) fn earliest_burn_out(burning: &[u32], burn_out: &[f32]) -> f32 {
    burning
        .iter()
        .map(|&v| burn_out[v as usize])
        .fold(f32::INFINITY, f32::min)
}
