//! The flames' broad phase: which surfaces' grid boxes a particle may be in, without
//! testing every box (a village of a thousand props), and a lower bound on its distance to
//! all the others (for the clearance that lets far particles skip lookups).
//!
//! The world boxes, padded, are binned in a uniform grid of cells: each box is listed in
//! every cell its padded box overlaps, in box order. A point in a cell can only be in the
//! boxes listed there, and is at least its distance to the cell's walls from every other.
//! With few boxes nothing is binned and every box is a candidate.

use glam::{IVec3, Vec3};

/// Fewest boxes worth binning.
const BIN_FROM: usize = 16;
/// Most cells of the binning grid.
const MAX_CELLS: usize = 1 << 18;

/// World boxes binned for point queries (module docs).
#[derive(Clone, Debug, Default)]
pub(crate) struct BroadPhase {
    count: usize,
    binned: bool,
    origin: Vec3,
    cell: f32,
    dims: IVec3,
    /// Per cell, where its run starts in `entries` (one more at the end).
    starts: Vec<u32>,
    entries: Vec<u32>,
    /// Where each cell's next entry goes (while placing).
    fill: Vec<u32>,
    /// The boxes' sizes (while choosing the cell size).
    sizes: Vec<f32>,
}

/// The boxes a point may be in: every box, or those listed in its cell.
pub(crate) enum Candidates<'a> {
    All(usize),
    Listed(&'a [u32]),
}

impl BroadPhase {
    /// Bins `boxes` (world `(lo, hi)`), each padded by `pad` on every side.
    pub(crate) fn rebuild(
        &mut self,
        boxes: impl ExactSizeIterator<Item = (Vec3, Vec3)> + Clone,
        pad: f32,
    ) {
        self.count = boxes.len();
        self.binned = false;
        self.starts.clear();
        self.entries.clear();
        if self.count < BIN_FROM {
            return;
        }
        let pad = Vec3::splat(pad.max(0.0));
        let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        let mut sizes = std::mem::take(&mut self.sizes);
        sizes.clear();
        for (a, b) in boxes.clone() {
            lo = lo.min(a - pad);
            hi = hi.max(b + pad);
            sizes.push((b - a + 2.0 * pad).max_element());
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return;
        }
        // Cells about the size of a typical box; bigger if that makes too many.
        sizes.sort_unstable_by(f32::total_cmp);
        let extent = (hi - lo).max(Vec3::splat(1e-6));
        let mut cell = sizes[sizes.len() / 2].max(extent.max_element() / 256.0);
        self.sizes = sizes;
        if !(cell.is_finite() && cell > 0.0) {
            return;
        }
        let dims_for = |cell: f32| (extent / cell).ceil().max(Vec3::ONE).as_ivec3();
        while dims_for(cell).as_vec3().element_product() > MAX_CELLS as f32 {
            cell *= 2.0;
        }
        let dims = dims_for(cell);
        (self.origin, self.cell, self.dims) = (lo, cell, dims);
        let cells = (dims.x * dims.y * dims.z) as usize;
        self.starts.resize(cells + 1, 0);
        // Count, then place (each cell's run in box order).
        for (a, b) in boxes.clone() {
            self.each_cell(a - pad, b + pad, |i, starts, _| starts[i + 1] += 1);
        }
        for i in 0..cells {
            self.starts[i + 1] += self.starts[i];
        }
        self.entries.resize(self.starts[cells] as usize, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.starts[..cells]);
        for (k, (a, b)) in boxes.enumerate() {
            self.each_cell(a - pad, b + pad, |i, _, fill| {
                fill.1[fill.0[i] as usize] = k as u32;
                fill.0[i] += 1;
            });
        }
        self.binned = true;
    }

    /// Calls `f(cell index, starts, (fill, entries))` for every cell the box `[a, b]`
    /// overlaps.
    fn each_cell(
        &mut self,
        a: Vec3,
        b: Vec3,
        mut f: impl FnMut(usize, &mut [u32], (&mut [u32], &mut [u32])),
    ) {
        let (c0, c1) = (self.cell_of(a), self.cell_of(b));
        for z in c0.z..=c1.z {
            for y in c0.y..=c1.y {
                for x in c0.x..=c1.x {
                    let i = self.index(IVec3::new(x, y, z));
                    f(i, &mut self.starts, (&mut self.fill, &mut self.entries));
                }
            }
        }
    }

    /// Every one of `count` boxes is a candidate for every point (no binning).
    pub(crate) fn sweep_all(&mut self, count: usize) {
        (self.count, self.binned) = (count, false);
    }

    /// The cell holding `p` (clamped to the grid).
    fn cell_of(&self, p: Vec3) -> IVec3 {
        ((p - self.origin) / self.cell)
            .floor()
            .as_ivec3()
            .clamp(IVec3::ZERO, self.dims - 1)
    }

    fn index(&self, c: IVec3) -> usize {
        (c.x + self.dims.x * (c.y + self.dims.y * c.z)) as usize
    }

    /// The boxes `p` may be in (indices ascending), the cell it is in (to tell whether a
    /// moved point is still there), and a lower bound on its distance to every other box.
    pub(crate) fn near(&self, p: Vec3) -> (Candidates<'_>, Option<IVec3>, f32) {
        if !self.binned {
            return (Candidates::All(self.count), None, f32::INFINITY);
        }
        let hi = self.origin + self.dims.as_vec3() * self.cell;
        if p.cmplt(self.origin).any() || p.cmpge(hi).any() || !p.is_finite() {
            // Outside the grid: in no box, and at least as far from all as from the grid.
            let outside = (self.origin - p).max(p - hi).max(Vec3::ZERO).length();
            return (
                Candidates::Listed(&[]),
                None,
                if outside.is_nan() { 0.0 } else { outside },
            );
        }
        let c = self.cell_of(p);
        let i = self.index(c);
        let run = &self.entries[self.starts[i] as usize..self.starts[i + 1] as usize];
        let lo = self.origin + c.as_vec3() * self.cell;
        let wall = (p - lo).min(lo + self.cell - p).min_element().max(0.0);
        (Candidates::Listed(run), Some(c), wall)
    }

    /// Whether `p` is still in cell `c`.
    pub(crate) fn in_cell(&self, p: Vec3, c: IVec3) -> bool {
        let lo = self.origin + c.as_vec3() * self.cell;
        p.cmpge(lo).all() && p.cmplt(lo + self.cell).all()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every box a point is in is a candidate, and the bound never exceeds the distance to
    /// a box that is not.
    #[test]
    fn candidates_hold_every_box_a_point_is_in() {
        let mut boxes = Vec::new();
        for k in 0..400 {
            let at = Vec3::new(
                (k % 20) as f32 * 1.5,
                (k % 3) as f32 * 0.2,
                (k / 20) as f32 * 1.5,
            );
            boxes.push((at, at + Vec3::splat(1.0 + (k % 5) as f32 * 0.3)));
        }
        boxes.push((Vec3::splat(-5.0), Vec3::splat(-2.0)));
        let mut broad = BroadPhase::default();
        broad.rebuild(boxes.iter().copied(), 0.01);
        assert!(broad.binned);
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        for _ in 0..20_000 {
            let p = Vec3::new(next() * 40.0 - 6.0, next() * 6.0 - 3.0, next() * 40.0 - 6.0);
            let (candidates, _, bound) = broad.near(p);
            let listed: Vec<usize> = match candidates {
                Candidates::All(n) => (0..n).collect(),
                Candidates::Listed(run) => run.iter().map(|&k| k as usize).collect(),
            };
            assert!(listed.windows(2).all(|w| w[0] < w[1]), "ascending");
            for (k, &(lo, hi)) in boxes.iter().enumerate() {
                let inside = p.cmpge(lo).all() && p.cmple(hi).all();
                if listed.contains(&k) {
                    continue;
                }
                assert!(!inside, "{p} is in box {k} but not a candidate");
                let d = (lo - p).max(p - hi).max(Vec3::ZERO).length();
                assert!(bound <= d + 1e-5, "bound {bound} > distance {d} to box {k}");
            }
        }
    }
}
