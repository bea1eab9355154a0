//! Burn state of a surface: what has burnt, when, by which front, and what burns now;
//! [`relax`]: arrival times relaxed from burnt neighbours, so no reachable ground is lost;
//! [`corners`]: no vertex later than the fire reaches it from a burnt reflex corner;
//! [`edges`]: none later than a burnt vertex beside it allows, through an edge or across
//! two faces.
//!
//! All per-vertex columns are indexed by *welded* vertex ([`crate::Surface`] numbering);
//! [`crate::FireSim::arrival_times_input`] and friends map them back to input order.

use glam::Vec3;

use crate::front::{FrontId, NO_FRONT};

pub mod commit;
pub mod corners;
pub mod edges;
pub mod pockets;
pub mod relax;

/// Per-vertex and per-face burn state (structure of arrays, readable by renderers).
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BurnState {
    /// When the front passed the vertex (`f32::INFINITY` while unburnt), interpolated
    /// within a step.
    #[cfg_attr(feature = "serde", serde(with = "crate::snapshot::nonfinite::column"))]
    pub arrival: Vec<f32>,
    /// The front that burnt the vertex ([`NO_FRONT`] while unburnt). Never changes once set.
    pub front: Vec<FrontId>,
    /// Unit direction of the front when it burnt the vertex (zero at an ignition point).
    pub direction: Vec<Vec3>,
    /// The wind the front felt where it burnt the vertex: the arrival relaxation spreads
    /// from the vertex in it ([`relax`]).
    pub spread_wind: Vec<Vec3>,
    /// Display darkening in `[0, 1]`, only ever increasing (1 once burnt).
    pub level: Vec<f32>,
    /// When the vertex stops burning (its fuel is spent): `arrival + burn_time · fuel`.
    #[cfg_attr(feature = "serde", serde(with = "crate::snapshot::nonfinite::column"))]
    pub burn_out: Vec<f32>,
    /// Until when the vertex is wet (extinguished) and cannot burn.
    #[cfg_attr(feature = "serde", serde(with = "crate::snapshot::nonfinite::column"))]
    pub wet_until: Vec<f32>,
    /// Fuel density (1 = default, 0 = not flammable); scales the front speed.
    pub fuel: Vec<f32>,
    /// Per face: all three vertices burnt.
    pub face_burnt: Vec<bool>,
}

impl BurnState {
    pub(crate) fn new(vertices: usize, faces: usize) -> Self {
        Self {
            arrival: vec![f32::INFINITY; vertices],
            front: vec![NO_FRONT; vertices],
            direction: vec![Vec3::ZERO; vertices],
            spread_wind: vec![Vec3::ZERO; vertices],
            level: vec![0.0; vertices],
            burn_out: vec![f32::NEG_INFINITY; vertices],
            wet_until: vec![f32::NEG_INFINITY; vertices],
            fuel: vec![1.0; vertices],
            face_burnt: vec![false; faces],
        }
    }

    /// True once the front has passed the vertex.
    #[inline]
    pub fn is_burnt(&self, v: u32) -> bool {
        self.front.get(v as usize).is_some_and(|&f| f != NO_FRONT)
    }

    /// True when the vertex can burn at time `time`: has fuel and is not wet.
    #[inline]
    pub fn can_burn(&self, v: u32, time: f32) -> bool {
        let v = v as usize;
        self.fuel.get(v).is_some_and(|&f| f > 0.0) && self.wet_until[v] <= time
    }

    /// True while the vertex is burning (burnt, fuel not yet spent, not extinguished).
    #[inline]
    pub fn is_burning(&self, v: u32, time: f32) -> bool {
        let v = v as usize;
        v < self.arrival.len() && self.arrival[v] <= time && time < self.burn_out[v]
    }
}
