//! Large-scale wind: animator primitives, summed (paper §3.1).

use glam::Vec3;

/// One animator wind primitive. Velocities are in mesh units per second, positions in the
/// frame the wind is sampled in, times in seconds.
///
/// ```
/// use glam::Vec3;
/// use mesh_fire::WindPrimitive;
/// let vortex = WindPrimitive::Vortex { center: Vec3::ZERO, axis: Vec3::Y, circulation: 6.0, core_radius: 0.1 };
/// let w = vortex.sample(Vec3::X, 0.0);
/// assert!(w.dot(Vec3::X).abs() < 1e-6 && w.z < 0.0); // tangential, counter-clockwise about +y
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum WindPrimitive {
    /// The same velocity everywhere.
    Uniform {
        /// Wind velocity.
        velocity: Vec3,
    },
    /// A Lamb–Oseen vortex line: tangential speed `Γ / (2π r) · (1 − e^(−r²/r_c²))` at
    /// distance `r` from the axis (solid-body rotation inside the core, `Γ / 2πr` outside),
    /// turning counter-clockwise about `axis` for positive circulation.
    Vortex {
        /// A point on the axis.
        center: Vec3,
        /// Axis direction (normalised when sampled).
        axis: Vec3,
        /// Circulation `Γ` (area per second); the sign sets the sense.
        circulation: f32,
        /// Core radius `r_c`.
        core_radius: f32,
    },
    /// A softened point source (positive flux) or sink (negative): radial velocity
    /// `Q / (4π) · r / (r² + r_c²)^(3/2)`, i.e. `Q / 4πr²` far away and finite at the centre.
    Source {
        /// Where the air comes from (or goes to).
        center: Vec3,
        /// Volume flux `Q` (volume per second); negative for a sink.
        flux: f32,
        /// Softening radius `r_c`.
        core_radius: f32,
    },
    /// Periodic gusts: `speed · direction` during the first `duty` fraction of every
    /// `period`, eased in and out with a `sin²` pulse, and calm the rest of the time.
    Gust {
        /// Gust direction (normalised when sampled).
        direction: Vec3,
        /// Peak gust speed.
        speed: f32,
        /// Seconds from one gust's start to the next.
        period: f32,
        /// Fraction of the period the gust blows, in `(0, 1]`.
        duty: f32,
        /// Time offset of the first gust.
        phase: f32,
    },
}

impl WindPrimitive {
    /// Wind velocity of this primitive at `p`, time `t`. Degenerate parameters (zero axis,
    /// zero period, NaN) give zero wind rather than NaN.
    pub fn sample(&self, p: Vec3, t: f32) -> Vec3 {
        let w = match *self {
            WindPrimitive::Uniform { velocity } => velocity,
            WindPrimitive::Vortex {
                center,
                axis,
                circulation,
                core_radius,
            } => {
                let axis = axis.normalize_or_zero();
                let r = p - center;
                let radial = r - axis * r.dot(axis);
                let dist2 = radial.length_squared();
                if dist2 <= 0.0 {
                    return Vec3::ZERO;
                }
                let core2 = (core_radius * core_radius).max(f32::MIN_POSITIVE);
                // speed / r, so that axis × radial (length r) gives the velocity.
                let speed_over_r =
                    circulation / (std::f32::consts::TAU * dist2) * (1.0 - (-dist2 / core2).exp());
                axis.cross(radial) * speed_over_r
            }
            WindPrimitive::Source {
                center,
                flux,
                core_radius,
            } => {
                let r = p - center;
                let soft = r.length_squared() + core_radius * core_radius;
                if soft <= 0.0 {
                    return Vec3::ZERO;
                }
                r * (flux / (4.0 * std::f32::consts::PI) / (soft * soft.sqrt()))
            }
            WindPrimitive::Gust {
                direction,
                speed,
                period,
                duty,
                phase,
            } => {
                if period.is_nan() || period <= 0.0 || duty.is_nan() || duty <= 0.0 {
                    return Vec3::ZERO;
                }
                let u = ((t - phase) / period).rem_euclid(1.0);
                let duty = duty.min(1.0);
                if u >= duty {
                    return Vec3::ZERO;
                }
                let pulse = (std::f32::consts::PI * u / duty).sin().powi(2);
                direction.normalize_or_zero() * (speed * pulse)
            }
        };
        if w.is_finite() { w } else { Vec3::ZERO }
    }
}
