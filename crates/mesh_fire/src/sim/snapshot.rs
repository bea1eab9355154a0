//! Saving a [`FireSim`] mid-fire and restoring it bit-identically (format: [`crate::snapshot`]).

use std::sync::Arc;

use glam::Vec3;

use super::{FireSim, check_settings};
use crate::burn::commit::earliest_burn_out;
use crate::front::{FrontId, NO_FRONT};
use crate::geodesic::SurfaceTangent;
use crate::snapshot::{
    Candidate, FireSnapshot, RestoreError, SNAPSHOT_FORMAT, SurfaceKey, check, check_columns,
    check_finite,
};
use crate::surface::{Surface, SurfacePoint};

impl FireSim {
    /// The whole state of this fire, to save and [`FireSim::restore`] later (see
    /// [`crate::snapshot`]). Taken between steps or between stages alike.
    pub fn snapshot(&self) -> FireSnapshot {
        FireSnapshot {
            format: SNAPSHOT_FORMAT,
            surface: SurfaceKey::of(&self.surface),
            settings: self.settings.clone(),
            h_max: self.h_max,
            h_min: self.h_min,
            dt: self.dt,
            time: self.time,
            steps: self.steps,
            fronts: self.fronts.clone(),
            samples: self.samples.clone(),
            next_front_id: self.next_front_id,
            next_sample_id: self.next_sample_id,
            burn: self.burn.clone(),
            burnt_area: self.burnt_area,
            reachable: self.reachable.clone(),
            unburnt_reachable: self.unburnt_reachable as u64,
            burning: self.burning.clone(),
            wet_until: self.wet_until,
            max_samples: self.max_samples as u64,
            candidates: self
                .touched
                .iter()
                .map(|&v| Candidate {
                    vertex: v,
                    time: self.pending_time[v as usize],
                    front: self.pending_front[v as usize],
                    direction: self.pending_dir[v as usize],
                    wind: self.pending_wind[v as usize],
                })
                .collect(),
            enclosed: self.enclosed.clone(),
            relaxed_until: self.relax.until,
            death_seeds: self.death_seeds.clone(),
            wind_at: (self.wind_epoch == self.layout_epoch).then(|| self.wind_at.clone()),
            flagged: (self.flags_epoch == self.layout_epoch).then(|| self.flagged.clone()),
        }
    }

    /// A simulation on `surface` in the state `snapshot` holds (see [`crate::snapshot`]);
    /// its wind is none until [`FireSim::set_wind`].
    pub fn from_snapshot(
        surface: Arc<Surface>,
        snapshot: &FireSnapshot,
    ) -> Result<Self, RestoreError> {
        let mut sim = Self::new(surface, snapshot.settings.clone())?;
        sim.restore(snapshot)?;
        Ok(sim)
    }

    /// Puts this simulation in the state `snapshot` holds; it continues bit-identically to
    /// the one the snapshot was taken of. The surface must be the one the snapshot was
    /// taken on, and the snapshot consistent; otherwise nothing changes and the error says
    /// why. The wind source set here stays.
    pub fn restore(&mut self, snapshot: &FireSnapshot) -> Result<(), RestoreError> {
        self.check_restore(snapshot)?;
        let s = snapshot;
        self.settings = s.settings.clone();
        self.h_max = s.h_max;
        self.h_min = s.h_min;
        self.dt = s.dt;
        self.time = s.time;
        self.steps = s.steps;
        self.fronts.clone_from(&s.fronts);
        self.samples.clone_from(&s.samples);
        // Every sample's 3-D direction is the one its face and face-frame direction give
        // (the advance keeps it for a sample that stays in its face): so too for a
        // snapshot's.
        for i in 0..self.samples.len() {
            let t = SurfaceTangent {
                point: SurfacePoint::new(self.samples.face[i], self.samples.bary[i]),
                dir: self.samples.dir[i],
            };
            self.samples.direction[i] = self.surface.tangent_direction_3d(&t);
        }
        self.next.clear();
        self.next_front_id = s.next_front_id;
        self.next_sample_id = s.next_sample_id;
        self.burn.clone_from(&s.burn);
        self.burnt_area = s.burnt_area;
        self.reachable.clone_from(&s.reachable);
        self.unburnt_reachable = s.unburnt_reachable as usize;
        self.burning.clone_from(&s.burning);
        self.burning_until = earliest_burn_out(&self.burning, &self.burn.burn_out);
        self.wet_until = s.wet_until;
        self.max_samples = s.max_samples as usize;
        let fuel = &self.burn.fuel;
        self.uniform_fuel = fuel
            .first()
            .copied()
            .filter(|&f0| fuel.iter().all(|&f| f == f0));
        self.pending_time.fill(f32::INFINITY);
        self.pending_front.fill(NO_FRONT);
        self.pending_dir.fill(Vec3::ZERO);
        self.pending_wind.fill(Vec3::ZERO);
        self.touched.clear();
        for c in &s.candidates {
            let v = c.vertex as usize;
            self.pending_time[v] = c.time;
            self.pending_front[v] = c.front;
            self.pending_dir[v] = c.direction;
            self.pending_wind[v] = c.wind;
            self.touched.push(c.vertex);
        }
        self.enclosed.clone_from(&s.enclosed);
        self.death_seeds.clone_from(&s.death_seeds);
        // Per-step stamps: reset, so no stale stamp can match a coming step.
        self.checked.fill(u64::MAX);
        self.count_unburnt_corners();
        let mut relax = std::mem::take(&mut self.relax);
        relax.rebuild(&self.relax_context(), s.relaxed_until);
        self.relax = relax;
        self.in_flood.fill(0);
        self.flood_id = 0;
        self.layout_epoch = 0;
        match &s.wind_at {
            Some(w) => {
                self.wind_at.clone_from(w);
                self.wind_epoch = self.layout_epoch;
            }
            None => self.wind_epoch = u64::MAX,
        }
        match &s.flagged {
            Some(f) => {
                self.flagged.clone_from(f);
                self.flags_epoch = self.layout_epoch;
            }
            None => self.flags_epoch = u64::MAX,
        }
        Ok(())
    }

    /// Whether [`FireSim::restore`] would accept `snapshot` (same surface, supported format,
    /// consistent contents), without changing anything: hosts restoring several fires at
    /// once check them all first.
    pub fn check_restore(&self, s: &FireSnapshot) -> Result<(), RestoreError> {
        if s.format != SNAPSHOT_FORMAT {
            return Err(RestoreError::Format { found: s.format });
        }
        let current = SurfaceKey::of(&self.surface);
        if s.surface != current {
            return Err(RestoreError::DifferentSurface {
                saved: s.surface,
                current,
            });
        }
        check_settings(&s.settings)?;
        let (vertices, faces) = (self.vertex_pos.len(), self.face_area.len());
        check(
            s.h_max.is_finite() && s.h_max > 0.0 && s.h_min > 0.0 && s.h_min < s.h_max,
            || format!("spacing h_min {} h_max {}", s.h_min, s.h_max),
        )?;
        check(s.dt.is_finite() && s.dt > 0.0, || format!("dt {}", s.dt))?;
        check(s.time.is_finite() && s.time >= 0.0, || {
            format!("time {}", s.time)
        })?;
        let b = &s.burn;
        check_columns(
            "burn state",
            vertices,
            &[
                b.arrival.len(),
                b.front.len(),
                b.direction.len(),
                b.spread_wind.len(),
                b.level.len(),
                b.burn_out.len(),
                b.wet_until.len(),
                b.fuel.len(),
                s.reachable.len(),
            ],
        )?;
        check(b.face_burnt.len() == faces, || {
            format!("{} face flags for {faces} faces", b.face_burnt.len())
        })?;
        check(
            b.fuel.iter().all(|f| f.is_finite() && *f >= 0.0)
                && b.level.iter().all(|l| (0.0..=1.0).contains(l))
                && b.direction.iter().all(|d| d.is_finite())
                && b.spread_wind.iter().all(|w| w.is_finite())
                && b.arrival.iter().all(|t| !t.is_nan())
                && b.burn_out.iter().all(|t| !t.is_nan())
                && b.wet_until.iter().all(|t| !t.is_nan()),
            || "burn state has an invalid value".into(),
        )?;
        let front_ok = |f: FrontId| f == NO_FRONT || f < s.next_front_id;
        check(b.front.iter().all(|&f| front_ok(f)), || {
            "a vertex burnt by a front that does not exist".into()
        })?;
        let sm = &s.samples;
        let n = sm.len();
        check_columns(
            "samples",
            n,
            &[
                sm.bary.len(),
                sm.dir.len(),
                sm.position.len(),
                sm.direction.len(),
                sm.speed.len(),
                sm.id.len(),
                sm.alive.len(),
            ],
        )?;
        check(sm.face.iter().all(|&f| (f as usize) < faces), || {
            "a sample on a face that does not exist".into()
        })?;
        check_finite("sample barycentrics", sm.bary.iter().flatten())?;
        check_finite("sample speeds", &sm.speed)?;
        check(
            sm.dir.iter().all(|d| d.is_finite())
                && sm.position.iter().all(|p| p.is_finite())
                && sm.direction.iter().all(|d| d.is_finite()),
            || "a sample has a non-finite position or direction".into(),
        )?;
        check(sm.id.iter().all(|&id| id < s.next_sample_id), || {
            "a sample id at or above the next id".into()
        })?;
        check(s.fronts.len() == s.next_front_id as usize, || {
            format!("{} fronts, next id {}", s.fronts.len(), s.next_front_id)
        })?;
        let mut start = 0usize;
        for (k, f) in s.fronts.iter().enumerate() {
            let r = f.range();
            check(f.id as usize == k && r.start == start && r.end <= n, || {
                format!("front {k} is out of place")
            })?;
            let live = sm.alive[r.clone()].iter().filter(|&&a| a).count();
            check(live == f.live as usize, || {
                format!("front {k} counts {} live samples, has {live}", f.live)
            })?;
            start = r.end;
        }
        check(start == n, || {
            format!("fronts cover {start} of {n} samples")
        })?;
        let vertex_ok = |v: &u32| (*v as usize) < vertices;
        check(
            s.burning.iter().all(vertex_ok)
                && s.enclosed.iter().all(vertex_ok)
                && s.death_seeds.iter().all(vertex_ok)
                && s.candidates.iter().all(|c| vertex_ok(&c.vertex)),
            || "a vertex index out of range".into(),
        )?;
        check(
            s.candidates.iter().all(|c| {
                front_ok(c.front)
                    && !c.time.is_nan()
                    && c.direction.is_finite()
                    && c.wind.is_finite()
            }),
            || "an invalid burn candidate".into(),
        )?;
        let unburnt_reachable = (0..vertices)
            .filter(|&v| s.reachable[v] && b.front[v] == NO_FRONT)
            .count();
        check(unburnt_reachable as u64 == s.unburnt_reachable, || {
            format!(
                "{} unburnt reachable vertices counted, {unburnt_reachable} flagged",
                s.unburnt_reachable
            )
        })?;
        check(
            s.burnt_area.is_finite()
                && s.burnt_area >= 0.0
                && !s.wet_until.is_nan()
                && !s.relaxed_until.is_nan(),
            || "invalid counters".into(),
        )?;
        if let Some(w) = &s.wind_at {
            check(w.len() == n && w.iter().all(|v| v.is_finite()), || {
                "sampled wind does not match the samples".into()
            })?;
        }
        if let Some(f) = &s.flagged {
            check(f.len() == n, || "flags do not match the samples".into())?;
        }
        Ok(())
    }
}
