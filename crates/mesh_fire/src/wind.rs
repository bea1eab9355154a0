//! Wind: what pushes fire fronts (paper eq. 3) and, later, flame particles.
//!
//! Fronts read wind through the small [`WindSource`] trait, so any field can drive them:
//! a constant [`UniformWind`] here, the two-scale animated field elsewhere, or a closure.
//! Wind vectors are in the surface's local frame (the frame of the positions the
//! [`crate::Surface`] was built from).

use glam::Vec3;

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
    /// Wind velocity at `position` (surface-local frame) and time `time` (seconds).
    fn sample(&self, position: Vec3, time: f32) -> Vec3;
}

/// The same wind everywhere, always.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UniformWind(pub Vec3);

impl WindSource for UniformWind {
    #[inline]
    fn sample(&self, _position: Vec3, _time: f32) -> Vec3 {
        self.0
    }
}

impl<F: Fn(Vec3, f32) -> Vec3 + Send + Sync> WindSource for F {
    #[inline]
    fn sample(&self, position: Vec3, time: f32) -> Vec3 {
        self(position, time)
    }
}
