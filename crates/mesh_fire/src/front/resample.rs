//! Stage 5, resampling (paper §3.2): flagged swallow tails removed, samples closer than
//! `h_min` merged, gaps wider than `h_max` filled on the arc the neighbours define; chain
//! ends are handled in [`super::chain_ends`]. Then the crossing pass ([`super::untangle`]).

use glam::Vec3;

use crate::front::FrontSamples;
use crate::sim::FireSim;
use crate::surface::SurfacePoint;

impl FireSim {
    /// Stage 5: resamples every front (module docs, step 4: flagged swallow tails removed,
    /// close samples merged, gaps filled, chain ends reconnected or grown), then the global
    /// crossing pass (step 5) keeps every front a simple curve.
    pub fn resample(&mut self) {
        if self.flags_epoch != self.layout_epoch {
            self.flagged.clear();
        }
        // Samples lit since the flags were computed are not flagged.
        self.flagged.resize(self.samples.len(), false);
        self.resample_fronts();
        self.layout_epoch += 1;
        self.untangle();
        self.max_samples = self.max_samples.max(self.samples.len());
    }

    /// Rebuilds every front into the spare pool: swallow tails, h_min deletion, h_max
    /// insertion, reconnection across dead samples.
    pub(crate) fn resample_fronts(&mut self) {
        let mut next = std::mem::take(&mut self.next);
        next.clear();
        let mut keep = std::mem::take(&mut self.keep);
        let flagged = std::mem::take(&mut self.flagged);
        let min_live = self.settings.initial_samples;
        for fi in 0..self.fronts.len() {
            let front = self.fronts[fi];
            let r = front.range();
            // Closed loops with dead samples start after a dead one, so dead runs never wrap.
            let len = r.len();
            let rotation = if front.closed {
                (0..len)
                    .find(|&k| {
                        !self.samples.alive[r.start + k]
                            && self.samples.alive[r.start + if k + 1 == len { 0 } else { k + 1 }]
                    })
                    .map_or(0, |k| (k + 1) % len)
            } else {
                0
            };
            let mut live = front.live;
            keep.clear();
            for k in 0..len {
                // (k + rotation) mod len, without a division per sample.
                let i = r.start
                    + if k + rotation >= len {
                        k + rotation - len
                    } else {
                        k + rotation
                    };
                if self.samples.alive[i] && flagged[i] {
                    live -= 1;
                    continue;
                }
                let Some(&(last, _)) = keep.last() else {
                    keep.push((i as u32, f32::NAN));
                    continue;
                };
                let last = last as usize;
                let p = self.samples.position[i];
                if !self.samples.alive[i] {
                    // Dead: thin the contour, but keep one dead sample after each live run
                    // so the chain break survives.
                    if self.samples.alive[last]
                        || self.samples.position[last].distance(p) >= self.h_min
                    {
                        keep.push((i as u32, f32::NAN));
                    }
                    continue;
                }
                let mut last = last;
                if !self.samples.alive[last] {
                    // A live sample after a dead run: reconnect to the previous chain end when
                    // they are close and the ground between them has not burnt.
                    let end = keep
                        .iter()
                        .rposition(|&(j, _)| self.samples.alive[j as usize]);
                    match end {
                        Some(pos) if self.reconnects(keep[pos].0 as usize, i) => {
                            keep.truncate(pos + 1);
                            last = keep[pos].0 as usize;
                        }
                        _ => {
                            keep.push((i as u32, f32::NAN));
                            continue;
                        }
                    }
                }
                let gap = p.distance(self.samples.position[last]);
                if gap < self.h_min && live > min_live {
                    live -= 1;
                    continue;
                }
                // (The gap to the sample before, for the write-out's insertion test.)
                keep.push((i as u32, gap));
            }
            // Wrap-around: the closing pair of a loop (and a trailing dead run).
            let mut wrap = false;
            if front.closed && keep.len() > 1 {
                let first = keep[0].0 as usize;
                if let (true, Some(pos)) = (
                    self.samples.alive[first],
                    keep.iter()
                        .rposition(|&(j, _)| self.samples.alive[j as usize]),
                ) {
                    let a = keep[pos].0 as usize;
                    let trailing_dead = pos + 1 < keep.len();
                    if !trailing_dead || self.reconnects(a, first) {
                        keep.truncate(pos + 1);
                        wrap = true;
                        if a != first
                            && self.samples.position[a].distance(self.samples.position[first])
                                < self.h_min
                            && live > min_live
                            && keep.len() > 1
                        {
                            keep.pop();
                            live -= 1;
                        }
                    }
                }
            }
            // Write out, inserting samples into gaps wider than h_max.
            let start = next.len() as u32;
            // Kept samples are copied in runs of consecutive indices (column by column), cut
            // where samples are inserted.
            let mut run = 0..0;
            // An open front's live ends face the boundary it was lit on (`grow_open_end`).
            let open_ends = !front.closed && keep.len() > 1;
            if open_ends {
                let (first, second) = (keep[0].0 as usize, keep[1].0 as usize);
                if self.samples.alive[first] && self.samples.alive[second] {
                    live += self.grow_open_end(first, second, &mut next);
                }
            }
            for k in 0..keep.len() {
                let a = keep[k].0 as usize;
                if run.end == a {
                    run.end += 1;
                } else {
                    next.extend_from_range(&self.samples, run);
                    run = a..a + 1;
                }
                let (b, gap) = if k + 1 < keep.len() {
                    (keep[k + 1].0 as usize, keep[k + 1].1)
                } else if wrap && keep.len() > 2 {
                    (keep[0].0 as usize, f32::NAN)
                } else {
                    continue;
                };
                // The gap was measured above, unless the pair was not consecutive there.
                let wide = || {
                    let gap = if gap.is_nan() {
                        self.samples.position[a].distance(self.samples.position[b])
                    } else {
                        gap
                    };
                    gap > self.h_max
                };
                match (self.samples.alive[a], self.samples.alive[b]) {
                    // (Closer than h_max: nothing to insert, the run goes on.)
                    (true, true) if wide() => {
                        next.extend_from_range(&self.samples, std::mem::replace(&mut run, 0..0));
                        live += self.insert_between(a, b, &mut next);
                    }
                    (true, true) | (false, false) => {}
                    (true, false) => {
                        next.extend_from_range(&self.samples, std::mem::replace(&mut run, 0..0));
                        live += self.grow_chain_end(a, b, &mut next);
                    }
                    (false, true) => {
                        next.extend_from_range(&self.samples, std::mem::replace(&mut run, 0..0));
                        live += self.grow_chain_end(b, a, &mut next);
                    }
                }
            }
            next.extend_from_range(&self.samples, run);
            if open_ends {
                let (last, inner) = (keep[keep.len() - 1].0 as usize, keep[keep.len() - 2].0);
                if self.samples.alive[last] && self.samples.alive[inner as usize] {
                    live += self.grow_open_end(last, inner as usize, &mut next);
                }
            }
            let f = &mut self.fronts[fi];
            f.start = start;
            f.len = next.len() as u32 - start;
            f.live = live;
        }
        std::mem::swap(&mut self.samples, &mut next);
        self.next = next;
        self.keep = keep;
        self.flagged = flagged;
    }

    /// The surface point at fraction `f` along the front from sample `a` to sample `b`.
    ///
    /// The front between two samples is taken as the circular arc their directions define
    /// (the chord pushed out by its sagitta along the mean direction), so refining a
    /// round front does not shrink it; then it is projected onto the surface: onto the
    /// samples' own faces when close, through the BVH otherwise.
    pub(crate) fn project_between(&self, a: usize, b: usize, f: f32) -> SurfacePoint {
        let (pa, pb) = (self.samples.position[a], self.samples.position[b]);
        let (da, db) = (self.samples.direction[a], self.samples.direction[b]);
        let chord = pb - pa;
        let gap = chord.length();
        let mean = (da + db).normalize_or_zero();
        // Angle between the directions; positive when they diverge (a convex front).
        let turn = da.angle_between(db).min(std::f32::consts::FRAC_PI_2);
        let sign = if (db - da).dot(chord) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        let sagitta = 0.5 * gap * (0.25 * turn).tan() * sign;
        let q = pa.lerp(pb, f) + mean * (sagitta * 4.0 * f * (1.0 - f));
        self.project_near(q, a, b, gap)
    }

    /// Projects `q` onto the surface: onto the faces of samples `a` and `b` when it lands
    /// there (within 5% of their gap), through the BVH otherwise.
    pub(crate) fn project_near(&self, q: Vec3, a: usize, b: usize, gap: f32) -> SurfacePoint {
        let (fa, fb) = (self.samples.face[a], self.samples.face[b]);
        match self.surface.closest_point_among(q, &[fa, fb]) {
            Some(hit) if hit.distance <= 0.05 * gap => hit.point,
            _ => self
                .surface
                .closest_point(q)
                .map(|h| h.point)
                .unwrap_or(SurfacePoint::new(fa, self.samples.bary[a])),
        }
    }

    /// Inserts samples between live neighbours `a` and `b` farther apart than h_max.
    pub(crate) fn insert_between(&mut self, a: usize, b: usize, out: &mut FrontSamples) -> u32 {
        let gap = self.samples.position[a].distance(self.samples.position[b]);
        if gap <= self.h_max || !gap.is_finite() {
            return 0;
        }
        // Enough pieces for each to be at most h_max; bounded for safety.
        let pieces = ((gap / self.h_max).ceil() as u32).clamp(2, 1024);
        let mut inserted = 0;
        for k in 1..pieces {
            let f = k as f32 / pieces as f32;
            let point = self.project_between(a, b, f);
            let dir = self.samples.direction[a].lerp(self.samples.direction[b], f);
            if dir.length_squared() < 1e-12 {
                continue;
            }
            let Ok(t) = self.surface.tangent_at(point, dir) else {
                continue;
            };
            let speed = self.samples.speed[a] + (self.samples.speed[b] - self.samples.speed[a]) * f;
            let s = self.sample_from(&t, speed);
            out.push(s);
            inserted += 1;
        }
        inserted
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use crate::sim::testing::{H_MAX, add_front, fence_open_ends, kill, line, plane, samples_of};

    /// A gap wider than `h_max` is split into pieces of at most `h_max` (samples on the
    /// chord of a straight front), and a sample closer than `h_min` to the one before it
    /// goes; nothing else changes.
    #[test]
    fn wide_gaps_are_filled_and_close_samples_merge() {
        let mut fire = plane(40, 4.0);
        let (h_min, h_max) = fire.spacing();
        assert_eq!(h_max, H_MAX);
        let mut points = line(4, (-0.9, 0.0), (0.15, 0.0));
        // A 0.5 gap after x = -0.45, then a sample 0.02 after x = 0.2.
        points.extend(line(3, (0.05, 0.0), (0.15, 0.0)));
        points.push((0.37, 0.0));
        points.extend(line(3, (0.5, 0.0), (0.15, 0.0)));
        let fi = add_front(&mut fire, &points, &vec![Vec3::Z; points.len()], false);
        fence_open_ends(&mut fire, fi);
        let ids: Vec<u32> = samples_of(&fire, fi).iter().map(|s| s.3).collect();
        fire.resample();
        let after = samples_of(&fire, fi);
        let xs: Vec<f32> = after.iter().map(|s| s.0).collect();
        // ceil(0.5 / 0.2) = 3 pieces: two new samples, at a third and two thirds.
        let new: Vec<f32> = after
            .iter()
            .filter(|s| !ids.contains(&s.3))
            .map(|s| s.0)
            .collect();
        assert_eq!(new.len(), 2, "{xs:?}");
        assert!(
            (new[0] + 0.45 - 0.5 / 3.0).abs() < 1e-3 && (new[1] + 0.45 - 1.0 / 3.0).abs() < 1e-3
        );
        // The sample 0.02 after its predecessor (below h_min) is gone.
        assert!(0.02 < h_min);
        assert!(!after.iter().any(|s| s.3 == ids[7]), "{xs:?}");
        assert_eq!(after.len(), ids.len() + 2 - 1);
        assert!(
            xs.windows(2)
                .all(|w| w[1] - w[0] <= h_max && w[1] - w[0] >= h_min),
            "{xs:?}"
        );
    }

    /// Merging close samples never takes a front below its initial sample count.
    #[test]
    fn merging_keeps_the_initial_samples() {
        let mut fire = plane(40, 4.0);
        fire.settings.initial_samples = 4;
        let fi = add_front(
            &mut fire,
            &line(5, (0.0, 0.0), (0.01, 0.0)),
            &[Vec3::Z; 5],
            false,
        );
        fence_open_ends(&mut fire, fi);
        fire.resample();
        assert_eq!(fire.fronts[fi].live, 4);
    }

    /// A closed loop whose seam (the pool's first sample) is dead rejoins across
    /// it over unburnt ground and stays a closed loop with no gap wider than `h_max`; two
    /// samples at the seam closer than `h_min` merge into one.
    #[test]
    fn a_closed_loops_seam_rejoins_and_merges() {
        let circle = |n: usize, r: f32| -> (Vec<(f32, f32)>, Vec<Vec3>) {
            (0..n)
                .map(|k| {
                    let a = std::f32::consts::TAU * k as f32 / n as f32;
                    ((r * a.cos(), r * a.sin()), Vec3::new(a.cos(), 0.0, a.sin()))
                })
                .unzip()
        };
        let gaps = |s: &[(f32, f32, bool, u32)]| -> Vec<f32> {
            (0..s.len())
                .map(|k| {
                    let (a, b) = (s[k], s[(k + 1) % s.len()]);
                    ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
                })
                .collect()
        };
        // Dead across the seam.
        let mut fire = plane(40, 4.0);
        let (points, dirs) = circle(20, 0.6);
        let fi = add_front(&mut fire, &points, &dirs, true);
        // (The ends either side are 0.37 apart, within the reconnection reach.)
        kill(&mut fire, fi, 0);
        fire.resample();
        let after = samples_of(&fire, fi);
        assert!(fire.fronts[fi].closed);
        assert!(after.iter().all(|s| s.2), "{after:?}");
        assert!(
            gaps(&after).iter().all(|&g| g <= H_MAX),
            "{:?}",
            gaps(&after)
        );
        // A near-duplicate at the seam: the loop's last sample sits on its first.
        let mut fire = plane(40, 4.0);
        let (mut points, mut dirs) = circle(20, 0.6);
        points.push((0.6, 0.005));
        dirs.push(Vec3::X);
        let fi = add_front(&mut fire, &points, &dirs, true);
        fire.resample();
        assert_eq!(fire.fronts[fi].live, 20);
        let g = gaps(&samples_of(&fire, fi));
        assert!(g.iter().all(|&g| g >= fire.spacing().0), "{g:?}");
    }
}
