//! Snapshots: the whole state of a [`FireSim`](crate::FireSim) or [`Flames`](crate::Flames),
//! to save a game mid-fire and restore it later (or to roll back).
//!
//! A snapshot holds everything that changes while a fire burns — fronts and their samples,
//! the burn state, burn candidates waiting for a later step, the burning-vertex list, time
//! and step counters, flame particles, the flame RNG's state and counters — but not what can
//! be rebuilt from the mesh (the [`Surface`], its closest-point grid, per-face areas and
//! normals) nor the wind source (any closure may be one: give the restored simulation the
//! same wind with [`FireSim::set_wind`](crate::FireSim::set_wind), or keep passing it to
//! [`FireSim::sample_wind_from`](crate::FireSim::sample_wind_from) at the same times). A
//! restored simulation continues **bit-identically** to one that never stopped (same build
//! and platform, see the crate's determinism notes), also when the snapshot went through a
//! file.
//!
//! With the `serde` feature, snapshots serialize with any serde format; the crate tests a
//! compact binary one ([postcard](https://docs.rs/postcard)) and JSON (`serde_json` with its
//! `float_roundtrip` feature, so every float reads back bit for bit; infinities, which JSON
//! lacks, are written as the strings `"inf"` and `"-inf"`).
//!
//! Restoring checks the snapshot before it changes anything: it must be this crate's
//! [`SNAPSHOT_FORMAT`], taken on the same surface ([`SurfaceKey`]: vertex and face counts
//! and a hash of the welded geometry), and internally consistent (column lengths, indices in
//! range, finite values) — a damaged save file gives a [`RestoreError`], never a panic.
//!
//! ```
//! use std::sync::Arc;
//! use mesh_fire::{shapes, FireSim, FireSimSettings, IgnitionSite, Surface};
//!
//! let sphere = Arc::new(Surface::from_mesh(&shapes::icosphere(3))?);
//! let mut fire = FireSim::new(Arc::clone(&sphere), FireSimSettings::default())?;
//! fire.ignite(IgnitionSite::Vertex(0))?;
//! for _ in 0..20 {
//!     fire.step();
//! }
//! let saved = fire.snapshot();
//! let mut restored = FireSim::from_snapshot(sphere, &saved)?;
//! fire.step();
//! restored.step();
//! assert_eq!(fire.snapshot(), restored.snapshot());
//!
//! // Another mesh is refused.
//! let other = Arc::new(Surface::from_mesh(&shapes::icosphere(2))?);
//! assert!(FireSim::from_snapshot(other, &saved).is_err());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use glam::Vec3;
use rand_pcg::Pcg64;
use thiserror::Error;

use crate::burn::BurnState;
use crate::flames::{FlameIgnition, FlameParticles, FlameSettings, FlameStats, Motion};
use crate::front::{Front, FrontId, FrontSamples};
use crate::sim::{FireError, FireSimSettings};
use crate::surface::{Surface, SurfacePoint};

/// The snapshot layout this build writes and reads. Bumped whenever the layout changes;
/// older snapshots are refused with [`RestoreError::Format`] rather than misread.
pub const SNAPSHOT_FORMAT: u32 = 5;

/// Identifies a surface's geometry: welded vertex and face counts and a 64-bit FNV-1a hash
/// of the welded positions and faces. Two surfaces built from the same mesh have the same
/// key; a snapshot restores only onto a surface with its key.
///
/// ```
/// use mesh_fire::{shapes, snapshot::SurfaceKey, Surface};
/// let a = Surface::from_mesh(&shapes::icosphere(2)).unwrap();
/// let b = Surface::from_mesh(&shapes::icosphere(2)).unwrap();
/// assert_eq!(SurfaceKey::of(&a), SurfaceKey::of(&b));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SurfaceKey {
    /// Welded vertices.
    pub vertices: u32,
    /// Faces.
    pub faces: u32,
    /// FNV-1a hash of the welded positions' bits and the faces' vertex indices.
    pub fingerprint: u64,
}

impl SurfaceKey {
    /// The key of `surface`: one pass over its vertices and faces the first time, then
    /// remembered by the surface (which never changes once built), so saving and restoring
    /// a fire do not hash the mesh again.
    pub fn of(surface: &Surface) -> Self {
        *surface.key.get_or_init(|| Self::compute(surface))
    }

    fn compute(surface: &Surface) -> Self {
        const PRIME: u64 = 0x0000_0100_0000_01b3;
        let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
        let mut mix = |word: u64| {
            for byte in word.to_le_bytes() {
                hash = (hash ^ u64::from(byte)).wrapping_mul(PRIME);
            }
        };
        for p in &surface.positions {
            mix(p.x.to_bits());
            mix(p.y.to_bits());
            mix(p.z.to_bits());
        }
        for f in &surface.faces {
            mix(u64::from(f[0]) | u64::from(f[1]) << 32);
            mix(u64::from(f[2]));
        }
        Self {
            vertices: surface.positions.len() as u32,
            faces: surface.faces.len() as u32,
            fingerprint: hash,
        }
    }
}

/// Why a snapshot could not be restored. Nothing was changed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RestoreError {
    /// The snapshot has another layout version.
    #[error("snapshot format {found} is not supported (this build reads format {SNAPSHOT_FORMAT})")]
    Format {
        /// The snapshot's format.
        found: u32,
    },
    /// The snapshot was taken on another surface.
    #[error(
        "the snapshot was taken on a different surface ({saved:?}) than this one ({current:?})"
    )]
    DifferentSurface {
        /// The surface the snapshot was taken on.
        saved: SurfaceKey,
        /// The surface it was restored onto.
        current: SurfaceKey,
    },
    /// The snapshot's settings are invalid.
    #[error("snapshot settings: {0}")]
    Settings(#[from] FireError),
    /// The snapshot is inconsistent (a damaged or hand-edited file).
    #[error("corrupt snapshot: {0}")]
    Corrupt(String),
}

/// A burn candidate waiting for a later step: a vertex a front will reach at `time`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct Candidate {
    pub vertex: u32,
    #[cfg_attr(feature = "serde", serde(with = "nonfinite::scalar"))]
    pub time: f32,
    pub front: FrontId,
    pub direction: Vec3,
    pub wind: Vec3,
}

/// The whole state of a [`FireSim`](crate::FireSim) ([`FireSim::snapshot`](crate::FireSim::snapshot), [`FireSim::restore`](crate::FireSim::restore); module
/// docs). Its contents are private so that a restored simulation is always consistent.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FireSnapshot {
    pub(crate) format: u32,
    pub(crate) surface: SurfaceKey,
    pub(crate) settings: FireSimSettings,
    pub(crate) h_max: f32,
    pub(crate) h_min: f32,
    pub(crate) dt: f32,
    pub(crate) time: f64,
    pub(crate) steps: u64,
    pub(crate) fronts: Vec<Front>,
    pub(crate) samples: FrontSamples,
    pub(crate) next_front_id: FrontId,
    pub(crate) next_sample_id: u32,
    pub(crate) burn: BurnState,
    pub(crate) burnt_area: f64,
    pub(crate) reachable: Vec<bool>,
    pub(crate) unburnt_reachable: u64,
    pub(crate) burning: Vec<u32>,
    #[cfg_attr(feature = "serde", serde(with = "nonfinite::scalar"))]
    pub(crate) wet_until: f32,
    pub(crate) max_samples: u64,
    pub(crate) candidates: Vec<Candidate>,
    pub(crate) enclosed: Vec<u32>,
    /// When the arrival relaxation last took due vertices (see `burn::relax`).
    #[cfg_attr(feature = "serde", serde(with = "nonfinite::scalar"))]
    pub(crate) relaxed_until: f32,
    pub(crate) death_seeds: Vec<u32>,
    /// Wind sampled by [`FireSim::sample_wind_from`](crate::FireSim::sample_wind_from) and not yet used (a snapshot taken
    /// between stages).
    pub(crate) wind_at: Option<Vec<Vec3>>,
    /// Swallow-tail flags found and not yet resampled (between stages).
    pub(crate) flagged: Option<Vec<bool>>,
}

impl FireSnapshot {
    /// The surface it was taken on.
    pub fn surface_key(&self) -> SurfaceKey {
        self.surface
    }

    /// Simulated time when it was taken.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken when it was taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The settings in force when it was taken.
    pub fn settings(&self) -> &FireSimSettings {
        &self.settings
    }

    /// Live samples when it was taken.
    pub fn live_samples(&self) -> usize {
        self.fronts.iter().map(|f| f.live as usize).sum()
    }
}

/// The whole state of a [`Flames`](crate::Flames) system ([`Flames::snapshot`](crate::Flames::snapshot), [`Flames::restore`](crate::Flames::restore)):
/// settings, live particles, the emission RNG's state, counters and the step count the
/// random walk is keyed on.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FlamesSnapshot {
    pub(crate) format: u32,
    pub(crate) settings: FlameSettings,
    /// The style table ([`Flames::styles`](crate::Flames::styles)).
    pub(crate) styles: Vec<crate::FlameStyle>,
    pub(crate) particles: FlameParticles,
    pub(crate) rng: Pcg64,
    pub(crate) stats: FlameStats,
    pub(crate) steps: u64,
    pub(crate) ignited: Vec<FlameIgnition>,
    /// Touches recorded by [`Flames::simulate`](crate::Flames::simulate) and not yet lit (between stages):
    /// (origin, target index, point).
    pub(crate) contacts: Vec<(u32, u64, SurfacePoint)>,
    /// A motion step in progress (taken between
    /// [`Flames::move_particles`](crate::Flames::move_particles) and
    /// [`Flames::finish_motion`](crate::Flames::finish_motion)).
    pub(crate) motion: Option<MotionSnapshot>,
}

/// A motion step in progress: its constants, the particles it has moved, and which of them
/// died.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct MotionSnapshot {
    pub(crate) motion: Motion,
    /// Per style, the step's constants.
    pub(crate) styles: Vec<crate::flames::StyleMotion>,
    pub(crate) moved: u64,
    pub(crate) dead: Vec<bool>,
}

impl FlamesSnapshot {
    /// Live particles when it was taken.
    pub fn particle_count(&self) -> usize {
        self.particles.len()
    }

    /// The particles' [`FlameParticles::origin`] ids, rewritten by `map` (`None` becomes
    /// [`crate::NO_ORIGIN`]): for hosts that restore surfaces under new ids.
    pub fn remap_origins(&mut self, mut map: impl FnMut(u32) -> Option<u32>) {
        for origin in &mut self.particles.origin {
            if *origin != crate::NO_ORIGIN {
                *origin = map(*origin).unwrap_or(crate::NO_ORIGIN);
            }
        }
        for lit in &mut self.ignited {
            if lit.origin != crate::NO_ORIGIN {
                lit.origin = map(lit.origin).unwrap_or(crate::NO_ORIGIN);
            }
        }
    }
}

/// Consistency checks shared by the restore paths.
pub(crate) fn check(ok: bool, what: impl FnOnce() -> String) -> Result<(), RestoreError> {
    if ok {
        Ok(())
    } else {
        Err(RestoreError::Corrupt(what()))
    }
}

/// Checks that every column of a structure of arrays has `len` entries.
pub(crate) fn check_columns(name: &str, len: usize, columns: &[usize]) -> Result<(), RestoreError> {
    check(columns.iter().all(|&c| c == len), || {
        format!("{name}: columns of different lengths {columns:?}")
    })
}

/// Checks that every value is finite.
pub(crate) fn check_finite<'a>(
    name: &str,
    values: impl IntoIterator<Item = &'a f32>,
) -> Result<(), RestoreError> {
    check(values.into_iter().all(|v| v.is_finite()), || {
        format!("{name} has a non-finite value")
    })
}

/// Serde helpers for floats that may be infinite (JSON has no infinity).
#[cfg(feature = "serde")]
pub(crate) mod nonfinite {
    use serde::de::{self, Visitor};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    /// One float: a number when finite, else `"inf"`, `"-inf"` or `"nan"` in human-readable
    /// formats; the raw `f32` in binary ones.
    pub(crate) struct Float(pub f32);

    impl Serialize for Float {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let x = self.0;
            if x.is_finite() || !s.is_human_readable() {
                s.serialize_f32(x)
            } else if x.is_nan() {
                s.serialize_str("nan")
            } else if x > 0.0 {
                s.serialize_str("inf")
            } else {
                s.serialize_str("-inf")
            }
        }
    }

    impl<'de> Deserialize<'de> for Float {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct FloatVisitor;
            impl Visitor<'_> for FloatVisitor {
                type Value = Float;
                fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                    f.write_str("a number, \"inf\", \"-inf\" or \"nan\"")
                }
                fn visit_f32<E: de::Error>(self, v: f32) -> Result<Float, E> {
                    Ok(Float(v))
                }
                fn visit_f64<E: de::Error>(self, v: f64) -> Result<Float, E> {
                    Ok(Float(v as f32))
                }
                fn visit_i64<E: de::Error>(self, v: i64) -> Result<Float, E> {
                    Ok(Float(v as f32))
                }
                fn visit_u64<E: de::Error>(self, v: u64) -> Result<Float, E> {
                    Ok(Float(v as f32))
                }
                fn visit_str<E: de::Error>(self, v: &str) -> Result<Float, E> {
                    match v {
                        "inf" => Ok(Float(f32::INFINITY)),
                        "-inf" => Ok(Float(f32::NEG_INFINITY)),
                        "nan" => Ok(Float(f32::NAN)),
                        _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
                    }
                }
            }
            if d.is_human_readable() {
                d.deserialize_any(FloatVisitor)
            } else {
                d.deserialize_f32(FloatVisitor)
            }
        }
    }

    /// `#[serde(with = "nonfinite::scalar")]` for an `f32`.
    pub(crate) mod scalar {
        use super::*;

        pub(crate) fn serialize<S: Serializer>(x: &f32, s: S) -> Result<S::Ok, S::Error> {
            Float(*x).serialize(s)
        }

        pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
            Float::deserialize(d).map(|f| f.0)
        }
    }

    /// `#[serde(with = "nonfinite::column")]` for a `Vec<f32>`.
    pub(crate) mod column {
        use super::*;

        pub(crate) fn serialize<S: Serializer>(v: &[f32], s: S) -> Result<S::Ok, S::Error> {
            if s.is_human_readable() {
                s.collect_seq(v.iter().map(|&x| Float(x)))
            } else {
                v.serialize(s)
            }
        }

        pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f32>, D::Error> {
            if d.is_human_readable() {
                Ok(Vec::<Float>::deserialize(d)?
                    .into_iter()
                    .map(|f| f.0)
                    .collect())
            } else {
                Vec::<f32>::deserialize(d)
            }
        }
    }
}
