//! The global crossing pass (module docs of [`crate::sim`], step 5): live segments that
//! cross another live segment kill their endpoints, so every front stays a simple curve.

use glam::Vec3;

use super::swallow_tail::{CROSSING_REACH_SPACINGS, LOCAL_CROSSING_SPAN, segments_cross};
use crate::sim::FireSim;

/// Added to cell coordinates so that truncation floors them (positions within a million
/// cells of the origin; farther ones saturate, which only merges buckets).
const CELL_OFFSET: f32 = 1_048_576.0;

/// Padding of a chunk's bounding box, in units of `h_max` (float noise on a flat surface
/// cannot hide a crossing).
const BOX_PAD_SPACINGS: f32 = 0.25;
/// Most live segments in one chunk of the crossing pass.
const UNTANGLE_CHUNK: usize = 8;

impl FireSim {
    /// Global crossing pass: live segments anywhere (two arms of one front, or of two
    /// fronts, that have run into each other; folds longer than the local scan) that cross
    /// another live segment kill their four endpoints — the arms have met and stop there.
    ///
    /// Broad phase over *chunks*: runs of up to [`UNTANGLE_CHUNK`] consecutive live segments
    /// of one front, each with its bounding box (padded by `h_max / 4`, so float noise on a
    /// flat surface cannot hide a crossing). Chunks are bucketed in a uniform grid of cells
    /// `UNTANGLE_CHUNK · h_max` wide through a fixed hash table of chained buckets (stamped,
    /// so never cleared); two chunks are compared once, in the first cell they share, when
    /// their boxes overlap and they are far enough apart along their front for the local
    /// scan not to cover them; then their segments are tested pairwise. A front's chunks
    /// overlap only their neighbours until arms meet, so the pass costs little more than one
    /// read of the live samples. Deterministic (a fixed hash, insertion order), no
    /// allocation in steady state.
    pub(crate) fn untangle(&mut self) {
        let mut grid = std::mem::take(&mut self.grid);
        grid.entries.clear();
        grid.chunks.clear();
        grid.chunk_fronts.clear();
        let pad = Vec3::splat(BOX_PAD_SPACINGS * self.h_max);
        grid.segments.clear();
        for front in &self.fronts {
            let r = front.range();
            let n = r.len();
            if n < 4 {
                continue;
            }
            let segments = if front.closed { n } else { n - 1 };
            let mut open: Option<usize> = None;
            for k in 0..segments {
                let b = if k + 1 == n { r.start } else { r.start + k + 1 };
                let a = r.start + k;
                if !self.samples.alive[a] || !self.samples.alive[b] {
                    open = None;
                    continue;
                }
                let (pa, pb) = (self.samples.position[a], self.samples.position[b]);
                // (Unpadded here; padded once per chunk below: the same boxes to the bit,
                // since rounding keeps the order of what it rounds.)
                let (lo, hi) = (pa.min(pb), pa.max(pb));
                grid.segments.push((a as u32, b as u32));
                let s = grid.segments.len() as u32 - 1;
                match open {
                    Some(c) if grid.chunks[c].1 - grid.chunks[c].0 < UNTANGLE_CHUNK as u32 => {
                        let chunk = &mut grid.chunks[c];
                        chunk.1 = s + 1;
                        chunk.2 = chunk.2.min(lo);
                        chunk.3 = chunk.3.max(hi);
                    }
                    _ => {
                        grid.chunks.push((s, s + 1, lo, hi));
                        let cyclic = if front.closed { n as u32 } else { 0 };
                        grid.chunk_fronts.push((r.start as u32, cyclic));
                        open = Some(grid.chunks.len() - 1);
                    }
                }
            }
        }
        for chunk in &mut grid.chunks {
            chunk.2 -= pad;
            chunk.3 += pad;
        }
        let slots = (4 * grid.chunks.len()).next_power_of_two().max(64);
        if grid.heads.len() < slots {
            grid.heads = vec![(0, 0); slots];
        }
        let mask = grid.heads.len() - 1;
        grid.stamp = grid.stamp.wrapping_add(1);
        if grid.stamp == 0 {
            grid.heads.fill((0, 0));
            grid.stamp = 1;
        }
        let stamp = grid.stamp;
        let inv = 1.0 / (UNTANGLE_CHUNK as f32 * self.h_max);
        // Cell coordinates by truncation of offset values: a float floor is a libm call here
        // (no SSE4.1 in the baseline target).
        let cell_of = |q: Vec3| {
            let v = q * inv + Vec3::splat(CELL_OFFSET);
            glam::IVec3::new(v.x as i32, v.y as i32, v.z as i32)
        };
        let hash = |c: glam::IVec3| {
            let h = (c.x as u32).wrapping_mul(0x9E37_79B1)
                ^ (c.y as u32).wrapping_mul(0x85EB_CA77)
                ^ (c.z as u32).wrapping_mul(0xC2B2_AE3D);
            (h ^ (h >> 15)) as usize & mask
        };
        for (ci, chunk) in grid.chunks.iter().enumerate() {
            let (lo, hi) = (cell_of(chunk.2), cell_of(chunk.3));
            for x in lo.x..=hi.x {
                for y in lo.y..=hi.y {
                    for z in lo.z..=hi.z {
                        let cell = glam::IVec3::new(x, y, z);
                        let slot = hash(cell);
                        let (head_stamp, head) = grid.heads[slot];
                        let next = if head_stamp == stamp { head } else { u32::MAX };
                        grid.heads[slot] = (stamp, grid.entries.len() as u32);
                        grid.entries.push((ci as u32, cell, next));
                    }
                }
            }
        }
        let mut kill = std::mem::take(&mut grid.kill);
        kill.clear();
        let reach = CROSSING_REACH_SPACINGS * self.h_max;
        let h2 = reach * reach;
        for e in 0..grid.entries.len() {
            let (ci, cell, mut next) = grid.entries[e];
            let p = grid.chunks[ci as usize];
            while next != u32::MAX {
                let (cj, other_cell, after) = grid.entries[next as usize];
                next = after;
                let q = grid.chunks[cj as usize];
                // Another cell in the same slot, or boxes apart: nothing to compare.
                if other_cell != cell || cj == ci || !(p.2.cmple(q.3).all() && q.2.cmple(p.3).all())
                {
                    continue;
                }
                // Compare each pair once: in the first cell both boxes share.
                if cell_of(p.2).max(cell_of(q.2)) != cell {
                    continue;
                }
                // Every pair of segments of one front this close along it is the local
                // scan's; on a closed front, distances wrap around the loop (so a small
                // loop's last chunk is next to its first, and a loop of at most twice the
                // span has no pair far enough apart at all). Segments of two fronts are
                // always compared, however close the fronts sit in the pool.
                let (fp, fq) = (
                    grid.chunk_fronts[ci as usize],
                    grid.chunk_fronts[cj as usize],
                );
                let same_front = fp == fq;
                let loop_len = if same_front { fp.1 as usize } else { 0 };
                if loop_len > 0 && loop_len <= 2 * LOCAL_CROSSING_SPAN + 1 {
                    continue;
                }
                let (p0, p1) = (
                    grid.segments[p.0 as usize].0,
                    grid.segments[p.1 as usize - 1].0,
                );
                let (q0, q1) = (
                    grid.segments[q.0 as usize].0,
                    grid.segments[q.1 as usize - 1].0,
                );
                if same_front
                    && p1.abs_diff(q0).max(q1.abs_diff(p0)) as usize <= LOCAL_CROSSING_SPAN
                {
                    continue;
                }
                // Along the loop between samples `a` and `c` of one closed front.
                let along = |a: usize, c: usize| {
                    let d = a.abs_diff(c);
                    if loop_len > 0 { d.min(loop_len - d) } else { d }
                };
                // A segment's padded box (what its chunk's box is the union of).
                let boxed = |s: u32| {
                    let (a, b) = grid.segments[s as usize];
                    let (pa, pb) = (
                        self.samples.position[a as usize],
                        self.samples.position[b as usize],
                    );
                    (a as usize, b as usize, pa.min(pb) - pad, pa.max(pb) + pad)
                };
                for s in p.0..p.1 {
                    let (a, b, alo, ahi) = boxed(s);
                    for t in q.0..q.1 {
                        let (c, d, clo, chi) = boxed(t);
                        // Neighbouring segments share an endpoint, and segments a few samples
                        // apart along one front are the local scan's (swallow tails).
                        if c == a
                            || c == b
                            || d == a
                            || d == b
                            || (same_front && along(a, c) <= LOCAL_CROSSING_SPAN)
                            || !(alo.cmple(chi).all() && clo.cmple(ahi).all())
                            || self.samples.position[c].distance_squared(self.samples.position[a])
                                > h2
                        {
                            continue;
                        }
                        // (a, b) is the later chunk's: the tangent plane is taken there.
                        if self.segments_cross_on_surface(a, b, c, d) {
                            kill.extend([a, b, c, d]);
                        }
                    }
                }
            }
        }
        for &i in &kill {
            if self.samples.alive[i] {
                self.samples.alive[i] = false;
                if let Some(front) = self.fronts.iter_mut().find(|f| f.range().contains(&i)) {
                    front.live -= 1;
                }
            }
        }
        grid.kill = kill;
        self.grid = grid;
    }

    /// Whether segment `ab` crosses segment `cd`, in the tangent plane at `a`.
    pub(crate) fn segments_cross_on_surface(&self, a: usize, b: usize, c: usize, d: usize) -> bool {
        let pos = &self.samples.position;
        let pa = pos[a];
        let normal = self
            .surface
            .face_normal(self.samples.face[a])
            .unwrap_or(Vec3::Y);
        let (u, w) = normal.any_orthonormal_pair();
        let flat = |q: Vec3| glam::Vec2::new((q - pa).dot(u), (q - pa).dot(w));
        segments_cross(glam::Vec2::ZERO, flat(pos[b]), flat(pos[c]), flat(pos[d]))
    }
}

/// A hash table of chained buckets of front segments (see [`FireSim::untangle`]).
#[derive(Default)]
pub(crate) struct SegmentGrid {
    /// Per slot: the stamp of the step that wrote it and its first entry.
    heads: Vec<(u32, u32)>,
    /// Chunk, its cell, and the next entry of its bucket (`u32::MAX` ends it).
    entries: Vec<(u32, glam::IVec3, u32)>,
    /// Live segments `(a, b)`, chunk by chunk.
    segments: Vec<(u32, u32)>,
    /// Chunks: their segments (a range of `segments`) and the union of their boxes.
    chunks: Vec<(u32, u32, Vec3, Vec3)>,
    /// Per chunk: its front's first pool index and, for a closed front, its length (0 for
    /// an open one): distances along a loop wrap around.
    chunk_fronts: Vec<(u32, u32)>,
    stamp: u32,
    /// Sample indices whose segments crossed (they die).
    kill: Vec<usize>,
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use crate::sim::testing::{add_front, line, plane, samples_of};

    /// Dead samples of front `fi`, by position in the front.
    fn dead(fire: &crate::FireSim, fi: usize) -> Vec<usize> {
        let s = samples_of(fire, fi);
        (0..s.len()).filter(|&k| !s[k].2).collect()
    }

    /// Two fronts whose arms cross (an X) have met: the two segments that cross lose their
    /// four endpoints, and nothing else dies.
    #[test]
    fn two_fronts_that_cross_kill_the_crossing_segments_endpoints() {
        let mut fire = plane(40, 4.0);
        let a = add_front(
            &mut fire,
            &line(6, (-0.45, 0.05), (0.18, 0.0)),
            &[Vec3::Z; 6],
            false,
        );
        let b = add_front(
            &mut fire,
            &line(6, (0.05, -0.45), (0.0, 0.18)),
            &[Vec3::X; 6],
            false,
        );
        fire.untangle();
        // a's segment 2–3 spans x in [-0.09, 0.09] at z = 0.05; b's 2–3 spans z likewise.
        assert_eq!(dead(&fire, a), vec![2, 3]);
        assert_eq!(dead(&fire, b), vec![2, 3]);
        assert_eq!((fire.fronts[a].live, fire.fronts[b].live), (4, 4));
    }

    /// One long front whose far arms cross (more samples apart along it than the local
    /// swallow-tail scan looks) is untangled the same way.
    #[test]
    fn one_front_whose_far_arms_cross_is_untangled() {
        let mut fire = plane(40, 4.0);
        // Along +x, up, back along -x, then down across the first stretch at x = 0.05.
        let mut points = line(8, (-0.9, 0.0), (0.15, 0.0));
        points.extend(line(6, (0.15, 0.15), (0.0, 0.15)));
        points.extend(line(6, (0.15, 0.9), (-0.15, 0.0)));
        points.extend(line(10, (-0.675, 0.82), (0.0, -0.15)));
        let n = points.len();
        let fi = add_front(&mut fire, &points, &vec![Vec3::Z; n], false);
        fire.untangle();
        let dead = dead(&fire, fi);
        assert_eq!(dead.len(), 4, "{dead:?}");
        // One segment of the first stretch (x from -0.75 to -0.6) and one of the last.
        assert!(dead[0] < 8 && dead[1] == dead[0] + 1, "{dead:?}");
        assert!(dead[2] >= 20 && dead[3] == dead[2] + 1, "{dead:?}");
    }
}
