//! Fire fronts: ordered lists of samples, stored as structure-of-arrays.
//!
//! Every front's samples are contiguous in one [`FrontSamples`] pool, in front order (a
//! closed loop wraps from its last sample to its first). A sample is *alive* (it moves,
//! burns and is resampled) or *dead* (it stopped on a boundary or burnt ground and only
//! keeps the front's contour). Live samples separated by dead ones belong to different open
//! chains of the same front.
//!
//! The pool is rebuilt into a second pool every step (resampling inserts and deletes in the
//! middle of fronts); both keep their capacity, so a steady-state step does not allocate.

use glam::{Vec2, Vec3};

pub mod advance;
pub mod chain_ends;
pub mod resample;
pub mod speed;
pub mod swallow_tail;
pub mod untangle;

/// Unique, increasing id of a front (the k-th front created has id k).
pub type FrontId = u32;

/// Marks "no front" in per-vertex front ids.
pub const NO_FRONT: FrontId = u32::MAX;

/// One front: its id, where its samples are in the pool, and how it started.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Front {
    /// Unique id.
    pub id: FrontId,
    /// Simulated time at which it was ignited.
    pub ignited_at: f32,
    /// True for a closed loop (the last sample neighbours the first). An open front was
    /// lit on a boundary vertex: its two ends face that boundary (or burnt ground).
    pub closed: bool,
    pub(crate) start: u32,
    pub(crate) len: u32,
    /// Live samples after the last step.
    pub live: u32,
}

impl Front {
    /// Sample indices of this front in [`FrontSamples`], in front order.
    pub fn range(&self) -> std::ops::Range<usize> {
        self.start as usize..(self.start + self.len) as usize
    }

    /// True when every sample is dead: the front has finished.
    pub fn is_finished(&self) -> bool {
        self.live == 0
    }
}

/// Structure-of-arrays pool of front samples (all fronts, each contiguous).
///
/// Renderers and debug drawing read the columns directly (`position`, `direction`,
/// `alive`), with [`Front::range`] giving each front's slice.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FrontSamples {
    /// Face the sample is in.
    pub face: Vec<u32>,
    /// Barycentrics in that face.
    pub bary: Vec<[f32; 3]>,
    /// Unit direction in the face's 2-D frame (what the tracer carries).
    pub dir: Vec<Vec2>,
    /// 3-D position (surface-local frame), cached for resampling and rendering.
    pub position: Vec<Vec3>,
    /// 3-D unit direction, in the face plane, pointing away from burnt ground: always
    /// [`crate::Surface::tangent_direction_3d`] of the sample's face and `dir`.
    pub direction: Vec<Vec3>,
    /// Front speed at the last step (mesh units per second).
    pub speed: Vec<f32>,
    /// Stable per-sample id (unique over the simulation).
    pub id: Vec<u32>,
    /// Alive (moving) or dead (contour only).
    pub alive: Vec<bool>,
}

impl FrontSamples {
    /// Bytes of pool storage per sample (the sum of the columns' element sizes).
    pub const BYTES_PER_SAMPLE: usize = size_of::<u32>()
        + size_of::<[f32; 3]>()
        + size_of::<Vec2>()
        + size_of::<Vec3>()
        + size_of::<Vec3>()
        + size_of::<f32>()
        + size_of::<u32>()
        + size_of::<bool>();

    /// Number of samples (live and dead).
    pub fn len(&self) -> usize {
        self.face.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.face.is_empty()
    }

    pub(crate) fn clear(&mut self) {
        self.face.clear();
        self.bary.clear();
        self.dir.clear();
        self.position.clear();
        self.direction.clear();
        self.speed.clear();
        self.id.clear();
        self.alive.clear();
    }

    pub(crate) fn push(&mut self, s: SampleState) {
        self.face.push(s.face);
        self.bary.push(s.bary);
        self.dir.push(s.dir);
        self.position.push(s.position);
        self.direction.push(s.direction);
        self.speed.push(s.speed);
        self.id.push(s.id);
        self.alive.push(s.alive);
    }

    /// Appends the samples `range` of `other`, column by column.
    pub(crate) fn extend_from_range(
        &mut self,
        other: &FrontSamples,
        range: std::ops::Range<usize>,
    ) {
        if range.is_empty() {
            return;
        }
        self.face.extend_from_slice(&other.face[range.clone()]);
        self.bary.extend_from_slice(&other.bary[range.clone()]);
        self.dir.extend_from_slice(&other.dir[range.clone()]);
        self.position
            .extend_from_slice(&other.position[range.clone()]);
        self.direction
            .extend_from_slice(&other.direction[range.clone()]);
        self.speed.extend_from_slice(&other.speed[range.clone()]);
        self.id.extend_from_slice(&other.id[range.clone()]);
        self.alive.extend_from_slice(&other.alive[range]);
    }
}

// A design budget: one front sample's storage fits in a cache line.
const _: () = assert!(FrontSamples::BYTES_PER_SAMPLE <= 64);

/// One sample's columns, for moving samples between pools.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SampleState {
    pub face: u32,
    pub bary: [f32; 3],
    pub dir: Vec2,
    pub position: Vec3,
    pub direction: Vec3,
    pub speed: f32,
    pub id: u32,
    pub alive: bool,
}

/// A front's polyline for debug drawing: positions in order, with alive flags.
#[derive(Clone, Copy, Debug)]
pub struct FrontView<'a> {
    /// The front.
    pub front: &'a Front,
    /// Its samples' positions, in order.
    pub positions: &'a [Vec3],
    /// Its samples' directions.
    pub directions: &'a [Vec3],
    /// Which samples are alive.
    pub alive: &'a [bool],
    /// Their stable ids.
    pub ids: &'a [u32],
}
