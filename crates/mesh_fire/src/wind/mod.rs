//! Wind: what pushes fire fronts (paper eq. 3) and flame particles.
//!
//! Fronts and particles read wind through the small [`WindSource`] trait, so any field can
//! drive them. The paper's two-scale model is [`WindField`]:
//! `w(x, t) = w_large(x, t) + w_small(x, t)`, where the large scale is a sum of animator
//! [`WindPrimitive`]s (uniform, vortex, source/sink, gust) and closures, and the small scale
//! is Stam–Fiume [`Turbulence`] on a periodic 4-D grid. Runtime additions (a player dragging
//! the wind with the mouse) sum on top and are kept or cleared as the caller chooses.
//!
//! Wind vectors are in the frame the positions are given in (for fronts, the frame the
//! [`crate::Surface`] was built from).

mod primitives;
mod turbulence;

use std::sync::Arc;

use glam::Vec3;

pub use primitives::WindPrimitive;
pub use turbulence::{Turbulence, TurbulenceSettings};

/// A wind velocity field over space and time.
///
/// ```
/// use glam::Vec3;
/// use mesh_fire::{UniformWind, WindSource};
/// let breeze = UniformWind(Vec3::X);
/// assert_eq!(breeze.sample(Vec3::ZERO, 3.0), Vec3::X);
/// // Closures are wind sources too.
/// let swirl = |p: Vec3, _t: f32| Vec3::new(-p.z, 0.0, p.x);
/// assert_eq!(swirl.sample(Vec3::X, 0.0), Vec3::Z);
/// ```
pub trait WindSource: Send + Sync {
    /// Wind velocity at `position` and time `time` (seconds).
    fn sample(&self, position: Vec3, time: f32) -> Vec3;

    /// The wind at `time` when it is the same everywhere (then equal, bit for bit, to
    /// [`WindSource::sample`] at any position), so a caller samples it once instead of at
    /// every sample or particle; `None` (the default) when it may vary in space.
    ///
    /// ```
    /// use glam::Vec3;
    /// use mesh_fire::{UniformWind, WindField, WindPrimitive, WindSource};
    /// assert_eq!(UniformWind(Vec3::X).uniform(0.0), Some(Vec3::X));
    /// let mut field = WindField::new();
    /// field.add(WindPrimitive::Uniform { velocity: Vec3::Z });
    /// assert_eq!(field.uniform(1.0), Some(Vec3::Z));
    /// field.add(WindPrimitive::Source { center: Vec3::ZERO, flux: 1.0, core_radius: 0.1 });
    /// assert_eq!(field.uniform(1.0), None);
    /// ```
    fn uniform(&self, time: f32) -> Option<Vec3> {
        let _ = time;
        None
    }
}

/// The same wind everywhere, always.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct UniformWind(pub Vec3);

impl WindSource for UniformWind {
    #[inline]
    fn sample(&self, _position: Vec3, _time: f32) -> Vec3 {
        self.0
    }

    fn uniform(&self, _time: f32) -> Option<Vec3> {
        Some(self.0)
    }
}

impl<F: Fn(Vec3, f32) -> Vec3 + Send + Sync> WindSource for F {
    #[inline]
    fn sample(&self, position: Vec3, time: f32) -> Vec3 {
        self(position, time)
    }
}

/// A shared field (fronts and flames reading one wind) is a wind source too.
impl<W: WindSource + ?Sized> WindSource for Arc<W> {
    #[inline]
    fn sample(&self, position: Vec3, time: f32) -> Vec3 {
        (**self).sample(position, time)
    }

    fn uniform(&self, time: f32) -> Option<Vec3> {
        (**self).uniform(time)
    }
}

type WindFn = Box<dyn Fn(Vec3, f32) -> Vec3 + Send + Sync>;

/// The two-scale wind field: primitives + closures + turbulence + runtime additions.
///
/// ```
/// use glam::Vec3;
/// use mesh_fire::{Turbulence, TurbulenceSettings, WindField, WindPrimitive, WindSource};
/// let mut wind = WindField::new();
/// wind.add(WindPrimitive::Uniform { velocity: Vec3::X });
/// wind.add_fn(|p: Vec3, _t: f32| Vec3::Y * p.y.max(0.0)); // stronger higher up
/// wind.set_turbulence(Turbulence::new(TurbulenceSettings {
///     amplitude: 0.3, resolution: 8, time_resolution: 4, k_max: 2.0, ..Default::default()
/// }));
/// // A player drags the wind this frame only:
/// wind.add_runtime(WindPrimitive::Uniform { velocity: Vec3::Z });
/// let w = wind.sample(Vec3::new(0.0, 2.0, 0.0), 1.0);
/// wind.clear_runtime();
/// assert!(w.is_finite());
/// ```
#[derive(Default)]
pub struct WindField {
    /// Large-scale animator primitives.
    pub primitives: Vec<WindPrimitive>,
    /// Runtime additions summed on top; [`WindField::clear_runtime`] drops them.
    pub runtime: Vec<WindPrimitive>,
    functions: Vec<WindFn>,
    turbulence: Option<Arc<Turbulence>>,
}

impl std::fmt::Debug for WindField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WindField")
            .field("primitives", &self.primitives)
            .field("runtime", &self.runtime)
            .field("functions", &self.functions.len())
            .field(
                "turbulence",
                &self.turbulence.as_ref().map(|t| *t.settings()),
            )
            .finish()
    }
}

impl WindField {
    /// A calm field.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a large-scale primitive.
    pub fn add(&mut self, primitive: WindPrimitive) -> &mut Self {
        self.primitives.push(primitive);
        self
    }

    /// Adds a user function of position and time.
    pub fn add_fn(&mut self, f: impl Fn(Vec3, f32) -> Vec3 + Send + Sync + 'static) -> &mut Self {
        self.functions.push(Box::new(f));
        self
    }

    /// Sets (or replaces) the small-scale turbulence. Share one generated field between
    /// several wind fields with [`WindField::set_shared_turbulence`].
    pub fn set_turbulence(&mut self, turbulence: Turbulence) -> &mut Self {
        self.turbulence = Some(Arc::new(turbulence));
        self
    }

    /// Sets turbulence shared with other fields (no copy of the grid).
    pub fn set_shared_turbulence(&mut self, turbulence: Arc<Turbulence>) -> &mut Self {
        self.turbulence = Some(turbulence);
        self
    }

    /// Removes the turbulence.
    pub fn clear_turbulence(&mut self) -> &mut Self {
        self.turbulence = None;
        self
    }

    /// The turbulence, if any.
    pub fn turbulence(&self) -> Option<&Arc<Turbulence>> {
        self.turbulence.as_ref()
    }

    /// Adds a runtime primitive (kept until [`WindField::clear_runtime`]).
    pub fn add_runtime(&mut self, primitive: WindPrimitive) -> &mut Self {
        self.runtime.push(primitive);
        self
    }

    /// Drops every runtime addition.
    pub fn clear_runtime(&mut self) -> &mut Self {
        self.runtime.clear();
        self
    }

    /// The large-scale part alone (primitives, functions, runtime additions).
    pub fn sample_large(&self, p: Vec3, t: f32) -> Vec3 {
        let mut w = Vec3::ZERO;
        for primitive in self.primitives.iter().chain(&self.runtime) {
            w += primitive.sample(p, t);
        }
        for f in &self.functions {
            let v = f(p, t);
            if v.is_finite() {
                w += v;
            }
        }
        w
    }
}

impl WindSource for WindField {
    #[inline]
    fn sample(&self, position: Vec3, time: f32) -> Vec3 {
        let large = self.sample_large(position, time);
        match &self.turbulence {
            Some(t) => large + t.sample(position, time),
            None => large,
        }
    }

    /// Uniform and gust primitives alone (no turbulence, closures or fields that vary in
    /// space) are the same everywhere.
    fn uniform(&self, time: f32) -> Option<Vec3> {
        let spatial = |p: &WindPrimitive| {
            !matches!(
                p,
                WindPrimitive::Uniform { .. } | WindPrimitive::Gust { .. }
            )
        };
        if self.turbulence.is_some()
            || !self.functions.is_empty()
            || self.primitives.iter().chain(&self.runtime).any(spatial)
        {
            return None;
        }
        Some(self.sample_large(Vec3::ZERO, time))
    }
}

/// A world-space wind seen from a surface placed in the world: positions are mapped
/// local → world, the wind is sampled there (at a fixed world `time`, so every surface feels
/// one clock), and the wind vector is rotated back into the local frame.
///
/// ```
/// use glam::{Affine3A, Quat, Vec3};
/// use mesh_fire::wind::{LocalWind, UniformWind, WindSource};
///
/// let east = UniformWind(Vec3::X);
/// // A surface turned a quarter turn about +Y: world +X is local +Z.
/// let to_world = Affine3A::from_rotation_y(std::f32::consts::FRAC_PI_2);
/// let local = LocalWind::new(&east, to_world, 0.0);
/// assert!(local.sample(Vec3::ZERO, 99.0).distance(Vec3::Z) < 1e-6);
/// ```
pub struct LocalWind<'a> {
    wind: &'a dyn WindSource,
    to_world: glam::Affine3A,
    to_local: glam::Mat3A,
    time: f32,
}

impl<'a> LocalWind<'a> {
    /// `wind` (world frame) seen through `to_world` (local → world), at world `time`. Scale
    /// in `to_world` is removed from the vector mapping, so a wind keeps its magnitude.
    pub fn new(wind: &'a dyn WindSource, to_world: glam::Affine3A, time: f32) -> Self {
        // Rotation part only: orthonormalise the columns (non-uniform scale is tolerated).
        let m = to_world.matrix3;
        let x = m.x_axis.normalize_or(glam::Vec3A::X);
        let y = (m.y_axis - x * x.dot(m.y_axis)).normalize_or(glam::Vec3A::Y);
        let z = x.cross(y);
        let rotation = glam::Mat3A::from_cols(x, y, z);
        Self {
            wind,
            to_world,
            to_local: rotation.transpose(),
            time,
        }
    }
}

impl WindSource for LocalWind<'_> {
    #[inline]
    fn sample(&self, position: Vec3, _time: f32) -> Vec3 {
        let world = self.to_world.transform_point3(position);
        let w = self.wind.sample(world, self.time);
        Vec3::from(self.to_local * glam::Vec3A::from(w))
    }

    fn uniform(&self, _time: f32) -> Option<Vec3> {
        let w = self.wind.uniform(self.time)?;
        Some(Vec3::from(self.to_local * glam::Vec3A::from(w)))
    }
}
