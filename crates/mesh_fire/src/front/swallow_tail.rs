//! Stage 4, swallow tails (paper §3.3): neighbouring samples whose directions converge
//! sharply are flagged for removal, and folds spread over a few samples are found by a
//! local crossing scan (module docs of [`crate::sim`], step 4).

use std::f32::consts::FRAC_PI_2;

use glam::Vec3;

use crate::front::Front;
use crate::sim::FireSim;

/// How many segments ahead a front segment is tested for crossings.
/// Segments with starts farther apart than this many spacings cannot cross in one step's
/// movement (each is at most a spacing long): crossing scans skip them.
pub(crate) const CROSSING_REACH_SPACINGS: f32 = 2.0;
/// A stretch of front whose tangent turns by less than this cannot fold over itself (π, less
/// a margin for the projection onto one tangent plane).
const FOLD_BEND: f32 = 0.75 * std::f32::consts::PI;

/// The swallow-tail rule's scratch, reused every step.
#[derive(Default)]
pub(crate) struct SwallowTailScratch {
    /// Prefix sums of each segment's turning angle (an upper bound).
    turn: Vec<f32>,
    /// Prefix sums of the front polyline's bends.
    bend: Vec<f32>,
    /// Per front sample: dead samples before it.
    dead_before: Vec<u32>,
    /// Samples of overlapping chains that die (front-local indices).
    doomed: Vec<usize>,
}

pub(crate) const LOCAL_CROSSING_SPAN: usize = 16;

impl FireSim {
    /// Stage 4: finds swallow tails (module docs, step 4): samples in a fold die at once;
    /// samples whose directions converge too sharply are flagged, and
    /// [`FireSim::resample`] removes them. Returns the samples that died or were flagged.
    pub fn prune_swallow_tails(&mut self) -> u32 {
        let mut flagged = std::mem::take(&mut self.flagged);
        let mut scratch = std::mem::take(&mut self.swallow_tails);
        flagged.clear();
        flagged.resize(self.samples.len(), false);
        let mut pruned = 0;
        for fi in 0..self.fronts.len() {
            let front = self.fronts[fi];
            let r = front.range();
            let flags = &mut flagged[r.clone()];
            if front.live > 3 {
                scratch.doomed.clear();
                self.flag_swallow_tails(&front, flags, &mut scratch);
                for &k in &scratch.doomed {
                    let i = r.start + k;
                    if self.samples.alive[i] {
                        self.samples.alive[i] = false;
                        self.fronts[fi].live -= 1;
                        flags[k] = false;
                        pruned += 1;
                    }
                }
            }
            // Never prune a front below its initial samples: a young, small front is
            // coarse, not folded.
            let removed = flags.iter().filter(|&&f| f).count() as u32;
            if self.fronts[fi].live.saturating_sub(removed) < self.settings.initial_samples {
                flags.fill(false);
            } else {
                pruned += removed;
            }
        }
        self.flagged = flagged;
        self.swallow_tails = scratch;
        self.flags_epoch = self.layout_epoch;
        pruned
    }

    /// Flags swallow-tail samples for removal: both samples of a neighbouring pair whose
    /// directions differ by more than the threshold angle and converge (the paper's rule;
    /// diverging pairs are a convex front, not a fold), and, for folds
    /// spread over several samples that the angle test misses, the loop between a segment
    /// and one of the next few segments it crosses (in the tangent plane of the first).
    ///
    /// Crossing tests are skipped where the front turns by less than 90° over the whole
    /// window: there every direction is within 90° of the first, the curve is monotone
    /// along its first tangent, and it cannot cross itself.
    pub(crate) fn flag_swallow_tails(
        &self,
        front: &Front,
        flagged: &mut [bool],
        scratch: &mut SwallowTailScratch,
    ) {
        let SwallowTailScratch {
            turn,
            bend,
            dead_before,
            doomed,
        } = scratch;
        let r = front.range();
        let len = r.len();
        let pos = &self.samples.position[r.clone()];
        let dirs = &self.samples.direction[r.clone()];
        let alive = &self.samples.alive[r.clone()];
        let cos_limit = self.settings.swallow_tail_angle.cos();
        // Local index k + m wrapped into the front (m < len), without a division.
        let wrap = |k: usize| if k >= len { k - len } else { k };
        let segments = if front.closed {
            len
        } else {
            len.saturating_sub(1)
        };
        // Prefix sums of an upper bound of each segment's turning angle (π/2 · chord of the
        // two unit directions bounds the angle between them).
        turn.clear();
        turn.push(0.0);
        let mut total = 0.0;
        // Dead samples split a front into chains; monotonicity says nothing across them.
        dead_before.clear();
        let any_dead = alive.iter().any(|&a| !a);
        if any_dead {
            dead_before.push(0u32);
            let mut dead = 0;
            for &a in alive {
                dead += u32::from(!a);
                dead_before.push(dead);
            }
        }
        let dead_before = &dead_before[..];
        let dead_in = |k: usize, m: usize| {
            if !any_dead {
                return false;
            }
            let end = k + m + 1;
            if end <= len {
                dead_before[end] > dead_before[k]
            } else {
                dead_before[len] > dead_before[k] || dead_before[end - len] > 0
            }
        };
        for k in 0..segments {
            let k1 = wrap(k + 1);
            if alive[k] && alive[k1] {
                // A tail is where neighbours' directions converge (the front folds over
                // itself); a large but diverging jump is only a coarse convex front (a short
                // upwind arc), which insertion refines.
                let converging = (dirs[k1] - dirs[k]).dot(pos[k1] - pos[k]) < 0.0;
                if converging && dirs[k].dot(dirs[k1]) < cos_limit {
                    flagged[k] = true;
                    flagged[k1] = true;
                }
                total += std::f32::consts::FRAC_PI_2 * (dirs[k1] - dirs[k]).length();
            }
            turn.push(total);
        }
        let window = LOCAL_CROSSING_SPAN + 1;
        let turning = |k: usize| {
            if k + window <= segments {
                turn[k + window] - turn[k]
            } else if front.closed {
                (total - turn[k]) + turn[(k + window - segments).min(segments)]
            } else {
                total - turn[k]
            }
        };
        // Prefix sums of the polyline's own bends (an upper bound of the angle between
        // consecutive live segments, at joint k between segments k and k + 1): a chain
        // whose tangent turns by less than π in all cannot cross itself (its segments all
        // advance along one direction), so only sharply bent stretches need the scan below.
        bend.clear();
        bend.push(0.0);
        let mut bent = 0.0;
        let joints = if front.closed {
            len
        } else {
            len.saturating_sub(2)
        };
        // Only a segment whose directions turn by a right angle or more over the window
        // asks for the bend (below); a large, gently curved front never does.
        let needs_bend = (0..segments)
            .any(|k| alive[k] && alive[wrap(k + 1)] && !flagged[k] && turning(k) >= FRAC_PI_2);
        let bent_joints = if needs_bend { joints } else { 0 };
        for k in 0..bent_joints {
            let (k1, k2) = (wrap(k + 1), wrap(k + 2));
            if alive[k] && alive[k1] && alive[k2] {
                let (a, b) = (pos[k1] - pos[k], pos[k2] - pos[k1]);
                let ab = (a.length_squared() * b.length_squared()).sqrt();
                bent += if ab > 0.0 {
                    // The chord c of the two unit tangents: the angle is 2·asin(c/2), at most
                    // c·(1 + c²/18) up to a right angle and π/2·c beyond.
                    let c2 = (2.0 - 2.0 * a.dot(b) / ab).max(0.0);
                    let c = c2.sqrt();
                    if c2 <= 2.0 {
                        c * (1.0 + c2 / 18.0)
                    } else {
                        std::f32::consts::FRAC_PI_2 * c
                    }
                } else {
                    std::f32::consts::PI
                };
            }
            bend.push(bent);
        }
        let bending = |k: usize, window: usize| {
            if !needs_bend {
                // (Never asked; as if sharply bent, which only costs a scan.)
                std::f32::consts::PI
            } else if k + window <= joints {
                bend[k + window] - bend[k]
            } else if front.closed {
                (bent - bend[k]) + bend[(k + window - joints).min(joints)]
            } else {
                bent - bend[k]
            }
        };
        // Nothing below would scan: no segment turns by a right angle over the window, and no
        // dead samples split the front.
        if !needs_bend && !any_dead {
            return;
        }
        let reach = CROSSING_REACH_SPACINGS * self.h_max;
        let reach2 = reach * reach;
        let window = LOCAL_CROSSING_SPAN.min(len / 3);
        for k in 0..segments {
            let k1 = wrap(k + 1);
            if !alive[k]
                || !alive[k1]
                || flagged[k]
                || ((turning(k) < FRAC_PI_2 || bending(k, window) < FOLD_BEND)
                    && !dead_in(k, window))
            {
                continue;
            }
            let p = pos[k];
            let mut basis = None;
            // A loop spanning a third of the front or more is the front itself, not a tail.
            for m in 2..=window {
                if !front.closed && k + m + 1 >= len {
                    break;
                }
                let (j, j1) = (wrap(k + m), wrap(k + m + 1));
                if !alive[j] || !alive[j1] {
                    continue;
                }
                // Segments farther apart than two spacings cannot cross: skip the projection.
                if pos[j].distance_squared(p) > reach2 {
                    continue;
                }
                let (u, w) = *basis.get_or_insert_with(|| {
                    let i = r.start + k;
                    let n = match self.normal_at.get(i) {
                        Some(&n) if self.normal_epoch == self.layout_epoch => n,
                        _ => self
                            .surface
                            .face_normal(self.samples.face[i])
                            .unwrap_or(Vec3::Y),
                    };
                    n.any_orthonormal_pair()
                });
                let flat = |q: Vec3| glam::Vec2::new((q - p).dot(u), (q - p).dot(w));
                if segments_cross(glam::Vec2::ZERO, flat(pos[k1]), flat(pos[j]), flat(pos[j1])) {
                    if dead_in(k, m) {
                        // Two chains of one front overlapping (arms meeting): the samples
                        // that have run into each other's ground die there.
                        doomed.extend([k1, j]);
                    } else {
                        // A fold within one chain: cut the loop.
                        for l in 1..=m {
                            flagged[wrap(k + l)] = true;
                        }
                    }
                    break;
                }
            }
        }
    }
}

/// True when segments `ab` and `cd` cross properly.
pub(crate) fn segments_cross(a: glam::Vec2, b: glam::Vec2, c: glam::Vec2, d: glam::Vec2) -> bool {
    let side = |p: glam::Vec2, q: glam::Vec2, r: glam::Vec2| (q - p).perp_dot(r - p);
    side(a, b, c) * side(a, b, d) < 0.0 && side(c, d, a) * side(c, d, b) < 0.0
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use crate::sim::testing::{add_front, fence_open_ends, line, plane, samples_of};

    /// Two neighbours heading into each other, more than the threshold angle apart, are a
    /// swallow tail: both are flagged and resampling removes them. The same pair heading
    /// apart is a convex corner of the front and stays.
    #[test]
    fn converging_neighbours_past_the_angle_are_removed_diverging_ones_stay() {
        // Samples 0..=5 head one way, 6.. the other, 120° apart (60° either side of +z).
        let (right, left) = (Vec3::new(0.866, 0.0, 0.5), Vec3::new(-0.866, 0.0, 0.5));
        for (first, second, removed) in [(right, left, true), (left, right, false)] {
            let mut fire = plane(40, 4.0);
            let points = line(12, (-0.9, 0.0), (0.15, 0.0));
            let dirs: Vec<Vec3> = (0..12)
                .map(|k| if k <= 5 { first } else { second })
                .collect();
            let fi = add_front(&mut fire, &points, &dirs, false);
            fence_open_ends(&mut fire, fi);
            let ids: Vec<u32> = samples_of(&fire, fi).iter().map(|s| s.3).collect();
            let flagged = fire.prune_swallow_tails();
            fire.resample();
            let after: Vec<u32> = samples_of(&fire, fi).iter().map(|s| s.3).collect();
            if removed {
                assert_eq!(flagged, 2);
                let expected: Vec<u32> = [&ids[..5], &ids[7..]].concat();
                let kept: Vec<u32> = after
                    .iter()
                    .copied()
                    .filter(|id| ids.contains(id))
                    .collect();
                assert_eq!(kept, expected, "the tail's two samples go, nothing else");
                // The 0.45 gap they leave is refilled at h_max = 0.2: two new samples.
                assert_eq!(after.len(), expected.len() + 2, "{after:?}");
            } else {
                assert_eq!(flagged, 0);
                // Diverging: kept (an inserted sample may refine the corner, none removed).
                assert!(
                    ids.iter().all(|id| after.contains(id)),
                    "{ids:?} -> {after:?}"
                );
            }
        }
    }

    /// A fold spread over a few samples (a small loop the front made over itself, each
    /// neighbour pair within the angle) is found by the local crossing scan and cut out:
    /// what is left is a simple curve from the same first sample to the same last one.
    #[test]
    fn a_small_loop_in_the_front_is_cut_out() {
        let mut fire = plane(40, 4.0);
        let mut points = line(5, (-0.6, 0.0), (0.15, 0.0));
        // The loop: right and up, back left, then down across the first stretch.
        points.extend([(0.15, 0.1), (0.0, 0.2), (-0.1, 0.1), (0.1, -0.05)]);
        points.extend(line(6, (0.25, -0.05), (0.15, 0.0)));
        // Each heading is the polyline's left normal there, as a real front's would be.
        let n = points.len();
        let dirs: Vec<Vec3> = (0..n)
            .map(|k| {
                let (a, b) = (points[k.saturating_sub(1)], points[(k + 1).min(n - 1)]);
                Vec3::new(-(b.1 - a.1), 0.0, b.0 - a.0).normalize()
            })
            .collect();
        let fi = add_front(&mut fire, &points, &dirs, false);
        fence_open_ends(&mut fire, fi);
        let before = samples_of(&fire, fi);
        assert!(crosses(&before), "the hand-built front folds over itself");
        assert!(fire.prune_swallow_tails() >= 2);
        fire.resample();
        let after = samples_of(&fire, fi);
        assert!(!crosses(&after), "{after:?}");
        assert_eq!(after.first().map(|s| s.3), before.first().map(|s| s.3));
        assert_eq!(after.last().map(|s| s.3), before.last().map(|s| s.3));
        assert!(after.len() < before.len());
    }

    /// Whether any two non-adjacent live segments of an open front cross.
    fn crosses(s: &[(f32, f32, bool, u32)]) -> bool {
        let p = |k: usize| glam::Vec2::new(s[k].0, s[k].1);
        let live = |k: usize| s[k].2 && s[k + 1].2;
        (0..s.len() - 1).any(|a| {
            (a + 2..s.len() - 1).any(|c| {
                live(a) && live(c) && super::segments_cross(p(a), p(a + 1), p(c), p(c + 1))
            })
        })
    }
}
