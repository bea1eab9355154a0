//! Small-scale wind: Stam & Fiume (1993) turbulence on a periodic 4-D grid.
//!
//! The field is built once in the frequency domain and brought to space and time by an
//! inverse FFT (rustfft), so it tiles seamlessly in `x`, `y`, `z` and `t`:
//!
//! - every wavevector `κ` (integer, in tile units) with `k_min ≤ |κ| ≤ k_max` gets a random
//!   complex 3-vector (seeded Gaussian components, uniform phases), projected
//!   perpendicular to `κ` so the field is divergence-free, with magnitude `|κ|^(−11/6)`:
//!   spread over a wavenumber shell of area `∝ k²`, that is the Kolmogorov energy spectrum
//!   `E(k) ∝ k^(−5/3)`;
//! - each mode is spread over temporal frequencies with a Gaussian of width
//!   `ω(k) ∝ k^(2/3)` (small eddies change faster, as Kolmogorov's time scale says),
//!   normalised per mode so the spatial spectrum keeps its slope;
//! - the inverse 4-D FFT's real part is scaled to the requested RMS speed.
//!
//! Sampling is quadrilinear with wrap-around in all four axes. The grid is stored with time
//! fastest, so one sample reads 8 runs of 2 adjacent nodes.

use glam::{Vec3, Vec3A};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use rustfft::FftPlannerScalar;
use rustfft::num_complex::Complex32;

/// Settings of a [`Turbulence`] field.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TurbulenceSettings {
    /// RMS wind speed of the field (mesh units per second).
    pub amplitude: f32,
    /// Edge length of the spatial tile: the field repeats every `period` along x, y and z.
    pub period: f32,
    /// The field repeats every `time_period` seconds.
    pub time_period: f32,
    /// Grid nodes along each spatial axis (rounded up to a power of two, at least 4).
    pub resolution: u32,
    /// Grid nodes along time (rounded up to a power of two, at least 2).
    pub time_resolution: u32,
    /// Smallest wavenumber with energy, in cycles per tile (the largest eddies).
    pub k_min: f32,
    /// Largest wavenumber with energy, in cycles per tile (the smallest eddies); at most
    /// `resolution / 2`, and a quarter of the resolution keeps interpolation faithful.
    pub k_max: f32,
    /// Seed of the random phases.
    pub seed: u64,
}

impl Default for TurbulenceSettings {
    fn default() -> Self {
        Self {
            amplitude: 1.0,
            period: 4.0,
            time_period: 8.0,
            resolution: 32,
            time_resolution: 16,
            k_min: 1.0,
            k_max: 8.0,
            seed: 0,
        }
    }
}

/// A periodic turbulent velocity field sampled by quadrilinear interpolation.
#[derive(Clone, Debug)]
pub struct Turbulence {
    settings: TurbulenceSettings,
    n: usize,
    nt: usize,
    /// Node velocities, index `((z·n + y)·n + x)·nt + t` (16-byte SIMD vectors: the
    /// 16 lerps of a sample are the hot path).
    nodes: Vec<Vec3A>,
    inv_period: f32,
    inv_time_period: f32,
}

impl Turbulence {
    /// Generates the field (a few tens of milliseconds for the default 32³ × 16 grid).
    /// Non-finite or non-positive sizes fall back to the defaults.
    ///
    /// ```
    /// use glam::{Vec3, Vec3A};
    /// use mesh_fire::{Turbulence, TurbulenceSettings};
    /// let t = Turbulence::new(TurbulenceSettings { resolution: 8, time_resolution: 4, k_max: 2.0, ..Default::default() });
    /// let p = Vec3::new(0.3, 1.2, -0.7);
    /// assert!((t.sample(p, 0.5) - t.sample(p + Vec3::X * 4.0, 0.5)).length() < 1e-4);
    /// ```
    pub fn new(settings: TurbulenceSettings) -> Self {
        let defaults = TurbulenceSettings::default();
        let positive = |v: f32, d: f32| if v.is_finite() && v > 0.0 { v } else { d };
        let mut settings = settings;
        settings.period = positive(settings.period, defaults.period);
        settings.time_period = positive(settings.time_period, defaults.time_period);
        settings.amplitude = if settings.amplitude.is_finite() {
            settings.amplitude.max(0.0)
        } else {
            0.0
        };
        let n = (settings.resolution.clamp(4, 256) as usize).next_power_of_two();
        let nt = (settings.time_resolution.clamp(2, 256) as usize).next_power_of_two();
        settings.resolution = n as u32;
        settings.time_resolution = nt as u32;
        let k_max = positive(settings.k_max, defaults.k_max).min(n as f32 / 2.0);
        let k_min = positive(settings.k_min, defaults.k_min).min(k_max);
        settings.k_max = k_max;
        settings.k_min = k_min;
        let nodes = generate(n, nt, k_min, k_max, settings.amplitude, settings.seed);
        Self {
            inv_period: 1.0 / settings.period,
            inv_time_period: 1.0 / settings.time_period,
            settings,
            n,
            nt,
            nodes,
        }
    }

    /// The settings in force (sizes rounded as described on [`TurbulenceSettings`]).
    pub fn settings(&self) -> &TurbulenceSettings {
        &self.settings
    }

    /// The node velocities at time node `t` (for statistics and visualisation), in
    /// `(z, y, x)` order with x fastest.
    pub fn time_slice(&self, t: usize) -> impl Iterator<Item = Vec3> + '_ {
        let t = t % self.nt;
        (0..self.n * self.n * self.n).map(move |i| Vec3::from(self.nodes[i * self.nt + t]))
    }

    /// Grid nodes along each spatial axis.
    pub fn resolution(&self) -> usize {
        self.n
    }

    /// Velocity at `p` and time `t`, interpolated quadrilinearly with wrap-around.
    #[inline]
    pub fn sample(&self, p: Vec3, t: f32) -> Vec3 {
        if !p.is_finite() || !t.is_finite() {
            return Vec3::ZERO;
        }
        let n = self.n;
        let nf = n as f32;
        // Grid cell and fraction along one axis, wrapped with a bit mask (sizes are powers
        // of two); floor by integer conversion, not the slow float remainder.
        let split = |u: f32, size: usize| {
            // Floor by truncation and correction (a float floor is a libm call on the
            // baseline x86-64 target).
            let t = u as i64;
            let f = if (t as f32) > u { t - 1 } else { t };
            let i = (f & (size as i64 - 1)) as usize;
            (i, (i + 1) & (size - 1), u - f as f32)
        };
        let (x0, x1, fx) = split(p.x * self.inv_period * nf, n);
        let (y0, y1, fy) = split(p.y * self.inv_period * nf, n);
        let (z0, z1, fz) = split(p.z * self.inv_period * nf, n);
        let (t0, t1, ft) = split(t * self.inv_time_period * self.nt as f32, self.nt);
        let node = |x: usize, y: usize, z: usize| {
            let base = ((z * n + y) * n + x) * self.nt;
            self.nodes[base + t0].lerp(self.nodes[base + t1], ft)
        };
        let c00 = node(x0, y0, z0).lerp(node(x1, y0, z0), fx);
        let c10 = node(x0, y1, z0).lerp(node(x1, y1, z0), fx);
        let c01 = node(x0, y0, z1).lerp(node(x1, y0, z1), fx);
        let c11 = node(x0, y1, z1).lerp(node(x1, y1, z1), fx);
        Vec3::from(c00.lerp(c10, fy).lerp(c01.lerp(c11, fy), fz))
    }
}

/// Signed wavenumber of FFT index `i` of `n`.
fn signed(i: usize, n: usize) -> f32 {
    if i < n / 2 {
        i as f32
    } else {
        i as f32 - n as f32
    }
}

fn generate(n: usize, nt: usize, k_min: f32, k_max: f32, amplitude: f32, seed: u64) -> Vec<Vec3A> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let total = n * n * n * nt;
    // Three complex components, laid out ((z·n + y)·n + x)·nt + t like the output.
    let mut field: [Vec<Complex32>; 3] =
        std::array::from_fn(|_| vec![Complex32::new(0.0, 0.0); total]);
    // Box–Muller: deterministic for a given seed, no extra dependency.
    let gauss = |rng: &mut Pcg64| {
        let u1: f32 = rng.random_range(f32::EPSILON..1.0);
        let u2: f32 = rng.random_range(0.0..1.0);
        let r = (-2.0 * u1.ln()).sqrt();
        let a = std::f32::consts::TAU * u2;
        Complex32::new(r * a.cos(), r * a.sin())
    };
    let mut weights = vec![0.0f32; nt];
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let kv = Vec3::new(signed(x, n), signed(y, n), signed(z, n));
                let k = kv.length();
                // Draw the randoms for every mode so the sequence does not depend on cutoffs.
                let c = [gauss(&mut rng), gauss(&mut rng), gauss(&mut rng)];
                if k < k_min || k > k_max || k == 0.0 {
                    continue;
                }
                let magnitude = k.powf(-11.0 / 6.0);
                // Temporal spread: Gaussian in ω with width growing like k^(2/3).
                let width = (nt as f32 / 8.0 * (k / k_max).powf(2.0 / 3.0)).max(0.75);
                let mut norm = 0.0;
                for (m, w) in weights.iter_mut().enumerate() {
                    let omega = signed(m, nt);
                    *w = (-(omega / width).powi(2)).exp();
                    norm += *w * *w;
                }
                let norm = norm.sqrt().max(f32::MIN_POSITIVE);
                // Divergence-free: remove the component along κ (real and imaginary parts).
                let khat = kv / k;
                let re = Vec3::new(c[0].re, c[1].re, c[2].re);
                let im = Vec3::new(c[0].im, c[1].im, c[2].im);
                let re = re - khat * re.dot(khat);
                let im = im - khat * im.dot(khat);
                let base = ((z * n + y) * n + x) * nt;
                for (m, w) in weights.iter().enumerate() {
                    // A random phase per temporal frequency decorrelates the time slices.
                    let phase = Complex32::from_polar(
                        1.0,
                        std::f32::consts::TAU * rng.random_range(0.0..1.0f32),
                    );
                    let s = magnitude * w / norm;
                    for (axis, comp) in field.iter_mut().enumerate() {
                        comp[base + m] = Complex32::new(re[axis], im[axis]) * phase * s;
                    }
                }
            }
        }
    }
    // The scalar planner: `FftPlanner` picks AVX, SSE or NEON code at run time, whose last
    // bits differ, and the same seed must give the same wind on every CPU.
    let mut planner = FftPlannerScalar::<f32>::new();
    let fft_n = planner.plan_fft_inverse(n);
    let fft_t = planner.plan_fft_inverse(nt);
    let mut line = vec![Complex32::new(0.0, 0.0); n.max(nt)];
    for comp in &mut field {
        // Time axis: contiguous lines of nt.
        for chunk in comp.chunks_exact_mut(nt) {
            fft_t.process(chunk);
        }
        // Spatial axes: strided lines.
        for stride in [nt, nt * n, nt * n * n] {
            let span = stride * n;
            for block in 0..total / span {
                for offset in 0..stride {
                    let start = block * span + offset;
                    for (i, slot) in line[..n].iter_mut().enumerate() {
                        *slot = comp[start + i * stride];
                    }
                    fft_n.process(&mut line[..n]);
                    for (i, value) in line[..n].iter().enumerate() {
                        comp[start + i * stride] = *value;
                    }
                }
            }
        }
    }
    let mut nodes: Vec<Vec3A> = (0..total)
        .map(|i| Vec3A::new(field[0][i].re, field[1][i].re, field[2][i].re))
        .collect();
    let mean = nodes.iter().copied().sum::<Vec3A>() / total as f32;
    let rms = (nodes
        .iter()
        .map(|v| (*v - mean).length_squared())
        .sum::<f32>()
        / total as f32)
        .sqrt();
    let scale = if rms > 0.0 { amplitude / rms } else { 0.0 };
    for v in &mut nodes {
        *v = (*v - mean) * scale;
    }
    nodes
}
