//! What drawing the flames needs from the particle pool, for any engine's renderer:
//! the live particles packed as GPU records ([`pack_particles`], one 32-byte record each,
//! into a buffer reused every frame) and the hottest clusters of flames, where a few point
//! lights make the fire light its surroundings ([`hottest_clusters`]).
//!
//! The Bevy plugin's flame renderer draws from these; both are plain data transforms, so
//! they are tested and benchmarked here, without a GPU.

use glam::{IVec3, Vec3};

use std::sync::Mutex;

use crate::flames::{FlameParticles, FlameRamp, FlameStyle};
use crate::parallel::JobPool;

/// Bytes before the particle records: the live count, padded to 16 (the records' alignment).
pub const HEADER_BYTES: usize = 16;
/// Bytes per particle record: position and size, then temperature, mass, age and style
/// (the [`FlameStyleId`](crate::FlameStyleId) as an `f32`, exact for every style).
pub const PARTICLE_BYTES: usize = 32;

/// Writes the header and one record per live particle (up to `capacity`) into `out`, which
/// keeps its allocation between frames. Positions are carried `ahead` seconds along their
/// velocity: the time the frame is past the last fire tick, so flames simulated at 64 Hz
/// move smoothly at any frame rate. Returns how many particles were packed; past
/// `capacity` the rest are left out (the oldest, which the pool keeps first, stay).
pub fn pack_particles(p: &FlameParticles, ahead: f32, capacity: usize, out: &mut Vec<u8>) -> usize {
    let (n, records) = packed_frame(p, capacity, out);
    pack_records(p, lead(ahead), 0, records);
    n
}

/// The most jobs [`pack_particles_on`] splits a frame into.
pub const MAX_PACK_JOBS: usize = 16;

/// Particles below which one more job of [`pack_particles_on`] does not pay for its
/// hand-off (each job packs at least this many).
pub const PACK_JOB_PARTICLES: usize = 65_536;

/// [`pack_particles`] in up to `jobs` jobs of `pool` (at most [`MAX_PACK_JOBS`], each of at
/// least [`PACK_JOB_PARTICLES`] particles, so a small pool packs on the calling thread):
/// each job writes its own run of records, so the bytes are the same whatever the jobs.
///
/// ```
/// use mesh_fire::flame_view::{pack_particles, pack_particles_on};
/// use mesh_fire::{FlameParticles, ScopedThreads};
/// let mut p = FlameParticles::default();
/// for i in 0..200_000 {
///     p.position.push(glam::Vec3::new(i as f32, 0.0, 0.0));
///     p.velocity.push(glam::Vec3::Y);
///     p.size.push(0.1);
///     p.temperature.push(1.0);
///     p.mass.push(1.0);
///     p.age.push(0.0);
///     p.free.push(false);
///     p.origin.push(0);
///     p.style.push(0);
/// }
/// let (mut one, mut four) = (Vec::new(), Vec::new());
/// pack_particles(&p, 0.01, 1 << 20, &mut one);
/// pack_particles_on(&p, 0.01, 1 << 20, &mut four, &ScopedThreads, 4);
/// assert_eq!(one, four);
/// ```
pub fn pack_particles_on(
    p: &FlameParticles,
    ahead: f32,
    capacity: usize,
    out: &mut Vec<u8>,
    pool: &dyn JobPool,
    jobs: usize,
) -> usize {
    let (n, records) = packed_frame(p, capacity, out);
    let ahead = lead(ahead);
    let jobs = jobs
        .clamp(1, MAX_PACK_JOBS)
        .min(n / PACK_JOB_PARTICLES)
        .max(1);
    if jobs == 1 {
        pack_records(p, ahead, 0, records);
        return n;
    }
    let per = n.div_ceil(jobs);
    // (On the stack: no allocation per frame.)
    let mut runs: [Mutex<&mut [u8]>; MAX_PACK_JOBS] =
        std::array::from_fn(|_| Mutex::new(&mut [][..]));
    for (run, bytes) in runs
        .iter_mut()
        .zip(records.chunks_mut(per * PARTICLE_BYTES))
    {
        *run = Mutex::new(bytes);
    }
    pool.run(jobs, &|k| {
        if let Ok(mut bytes) = runs[k].lock() {
            pack_records(p, ahead, k * per, &mut bytes);
        }
    });
    n
}

/// Sizes `out` for the header and `min(len, capacity)` records and writes the header;
/// returns the count and the records' bytes. The bytes a previous frame left are
/// overwritten, not zeroed first (at 1M particles that would be 32 MB of extra writes):
/// only growth is zero-filled.
fn packed_frame<'a>(
    p: &FlameParticles,
    capacity: usize,
    out: &'a mut Vec<u8>,
) -> (usize, &'a mut [u8]) {
    let n = p.len().min(capacity);
    let len = HEADER_BYTES + n * PARTICLE_BYTES;
    out.truncate(len);
    out.resize(len, 0);
    let (header, records) = out.split_at_mut(HEADER_BYTES);
    header.fill(0);
    header[..4].copy_from_slice(&(n as u32).to_le_bytes());
    (n, records)
}

/// A lead in seconds the records can use (not negative, 0 if not finite).
fn lead(ahead: f32) -> f32 {
    if ahead.is_finite() {
        ahead.max(0.0)
    } else {
        0.0
    }
}

/// Writes the records of particles `first..` into `records` (as many as it holds).
fn pack_records(p: &FlameParticles, ahead: f32, first: usize, records: &mut [u8]) {
    let end = first + records.len() / PARTICLE_BYTES;
    let columns = p.position[first..end]
        .iter()
        .zip(&p.velocity[first..end])
        .zip(&p.size[first..end])
        .zip(&p.temperature[first..end])
        .zip(&p.mass[first..end])
        .zip(&p.age[first..end])
        .zip(&p.style[first..end]);
    for (record, ((((((&at, &v), &size), &t), &m), &age), &style)) in
        records.chunks_exact_mut(PARTICLE_BYTES).zip(columns)
    {
        let at = at + v * ahead;
        let values = [at.x, at.y, at.z, size, t, m, age, f32::from(style)];
        for (bytes, value) in record.chunks_exact_mut(4).zip(values) {
            bytes.copy_from_slice(&value.to_le_bytes());
        }
    }
}

/// The most particles one frame's clustering reads (every k-th of the pool past it, each
/// standing for k): the lights follow the flames' mass, not each particle.
pub const CLUSTER_SAMPLE: usize = 4096;
/// Particles cooler than this give no light.
pub const MIN_LIGHT_TEMPERATURE: f32 = 0.3;
/// The coolest temperature a light's colour is taken at: dim clusters still light in their
/// flames' colour, not their smoke's.
pub const LIGHT_COLOUR_MIN_TEMPERATURE: f32 = 0.6;

/// Working memory of [`hottest_clusters`], kept between frames.
#[derive(Clone, Debug, Default)]
pub struct ClusterScratch(Vec<(IVec3, f32, Vec3, f32, Vec3)>);

/// One light's worth of flames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightCluster {
    /// Heat-weighted centre of the cluster's particles.
    pub position: Vec3,
    /// Summed temperature × mass (what the light's intensity follows).
    pub heat: f32,
    /// Heat-weighted mean temperature.
    pub temperature: f32,
    /// Heat-weighted mean colour of its particles (linear RGB, each through its style's
    /// ramp at no less than [`LIGHT_COLOUR_MIN_TEMPERATURE`]): the light's colour.
    pub colour: [f32; 3],
}

/// The `max` hottest clusters of flames on a grid of `cell`-sized cubes, hottest first (ties
/// in grid order, so the result never depends on anything but the pool). `styles` is the
/// flames' style table ([`Flames::styles`](crate::Flames::styles)), for the colours.
/// `scratch` and `out` keep their allocations between frames.
pub fn hottest_clusters(
    p: &FlameParticles,
    styles: &[FlameStyle],
    cell: f32,
    max: usize,
    scratch: &mut ClusterScratch,
    out: &mut Vec<LightCluster>,
) {
    let scratch = &mut scratch.0;
    scratch.clear();
    out.clear();
    if max == 0 || cell.is_nan() || cell <= 0.0 || p.is_empty() {
        return;
    }
    let stride = p.len().div_ceil(CLUSTER_SAMPLE).max(1);
    for i in (0..p.len()).step_by(stride) {
        let (t, m, at) = (p.temperature[i], p.mass[i], p.position[i]);
        if t.is_nan() || t < MIN_LIGHT_TEMPERATURE || !at.is_finite() {
            continue;
        }
        let w = t * m.max(0.0) * stride as f32;
        let ramp = p
            .style
            .get(i)
            .and_then(|&k| styles.get(usize::from(k)))
            .map_or(&FlameRamp::FIRE, |s| &s.ramp);
        let colour = Vec3::from(ramp.colour(t.max(LIGHT_COLOUR_MIN_TEMPERATURE)));
        scratch.push(((at / cell).floor().as_ivec3(), w, at * w, t * w, colour * w));
    }
    scratch.sort_unstable_by_key(|e| (e.0.x, e.0.y, e.0.z));
    let mut k = 0;
    while k < scratch.len() {
        let key = scratch[k].0;
        let (mut heat, mut at, mut temp, mut colour) = (0.0, Vec3::ZERO, 0.0, Vec3::ZERO);
        while k < scratch.len() && scratch[k].0 == key {
            heat += scratch[k].1;
            at += scratch[k].2;
            temp += scratch[k].3;
            colour += scratch[k].4;
            k += 1;
        }
        if heat > 0.0 {
            out.push(LightCluster {
                position: at / heat,
                heat,
                temperature: temp / heat,
                colour: (colour / heat).to_array(),
            });
        }
    }
    // Hottest first; the sort is stable, so equal heats keep grid order.
    out.sort_by(|a, b| b.heat.total_cmp(&a.heat));
    out.truncate(max);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool(n: usize) -> FlameParticles {
        let mut p = FlameParticles::default();
        for i in 0..n {
            p.position.push(Vec3::new(i as f32, 1.0, 2.0));
            p.velocity.push(Vec3::Y);
            p.temperature.push(0.9);
            p.mass.push(0.5);
            p.size.push(0.1);
            p.age.push(0.25);
            p.free.push(false);
            p.origin.push(0);
            p.style.push(0);
        }
        p
    }

    fn f32_at(bytes: &[u8], k: usize) -> f32 {
        f32::from_le_bytes(bytes[k * 4..k * 4 + 4].try_into().unwrap())
    }

    #[test]
    fn records_carry_position_ahead_and_the_look_inputs() {
        let mut out = Vec::new();
        let n = pack_particles(&pool(3), 0.5, 10, &mut out);
        assert_eq!(n, 3);
        assert_eq!(out.len(), HEADER_BYTES + 3 * PARTICLE_BYTES);
        assert_eq!(u32::from_le_bytes(out[..4].try_into().unwrap()), 3);
        let rec = &out[HEADER_BYTES + PARTICLE_BYTES..];
        // x, y + 0.5 s of upward velocity, z, size, temperature, mass, age.
        let want = [1.0, 1.5, 2.0, 0.1, 0.9, 0.5, 0.25];
        for (k, w) in want.into_iter().enumerate() {
            assert_eq!(f32_at(rec, k), w, "field {k}");
        }
    }

    #[test]
    fn packing_in_jobs_writes_the_same_bytes() {
        let p = pool(3 * PACK_JOB_PARTICLES + 17);
        let mut one = Vec::new();
        pack_particles(&p, 0.02, 3 * PACK_JOB_PARTICLES + 5, &mut one);
        for jobs in [0, 1, 2, 3, 7, 100] {
            let mut split = vec![0xAB; 9];
            let n = pack_particles_on(
                &p,
                0.02,
                3 * PACK_JOB_PARTICLES + 5,
                &mut split,
                &crate::ScopedThreads,
                jobs,
            );
            assert_eq!(n, 3 * PACK_JOB_PARTICLES + 5);
            assert!(split == one, "{jobs} jobs");
        }
    }

    #[test]
    fn a_reused_buffer_holds_exactly_this_frame() {
        let mut fresh = Vec::new();
        pack_particles(&pool(3), 0.5, 10, &mut fresh);
        // Left over from a larger frame, with junk in every byte.
        let mut reused = vec![0xAB; HEADER_BYTES + 7 * PARTICLE_BYTES];
        pack_particles(&pool(3), 0.5, 10, &mut reused);
        assert_eq!(reused, fresh);
        let mut grown = vec![0xAB; 5];
        pack_particles(&pool(3), 0.5, 10, &mut grown);
        assert_eq!(grown, fresh);
    }

    #[test]
    fn past_capacity_the_rest_is_left_out_and_the_buffer_is_reused() {
        let mut out = Vec::new();
        assert_eq!(pack_particles(&pool(50), 0.0, 20, &mut out), 20);
        assert_eq!(out.len(), HEADER_BYTES + 20 * PARTICLE_BYTES);
        let (ptr, cap) = (out.as_ptr(), out.capacity());
        assert_eq!(pack_particles(&pool(5), f32::NAN, 20, &mut out), 5);
        assert_eq!((out.as_ptr(), out.capacity()), (ptr, cap), "reallocated");
        // A non-finite lead is no lead.
        assert_eq!(f32_at(&out[HEADER_BYTES..], 1), 1.0);
    }

    fn add(p: &mut FlameParticles, at: Vec3, temperature: f32) {
        p.position.push(at);
        p.velocity.push(Vec3::ZERO);
        p.temperature.push(temperature);
        p.mass.push(1.0);
        p.size.push(0.1);
        p.age.push(0.0);
        p.free.push(false);
        p.origin.push(0);
        p.style.push(0);
    }

    #[test]
    fn lights_sit_at_the_hottest_clusters_hottest_first() {
        let mut p = FlameParticles::default();
        // A big fire at x = 10, a small one at x = -10, smoke (cold) at the origin.
        for k in 0..30 {
            add(&mut p, Vec3::new(10.0 + 0.01 * k as f32, 0.5, 0.5), 0.9);
        }
        for _ in 0..5 {
            add(&mut p, Vec3::new(-10.5, 0.5, 0.5), 0.8);
        }
        for _ in 0..100 {
            add(&mut p, Vec3::new(0.5, 0.5, 0.5), 0.1);
        }
        let (mut scratch, mut out) = (ClusterScratch::default(), Vec::new());
        hottest_clusters(&p, &[], 2.0, 8, &mut scratch, &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        assert!(out[0].position.distance(Vec3::new(10.145, 0.5, 0.5)) < 1e-3);
        assert!((out[0].heat - 27.0).abs() < 1e-3 && (out[0].temperature - 0.9).abs() < 1e-5);
        assert!(out[1].position.distance(Vec3::new(-10.5, 0.5, 0.5)) < 1e-4);
        hottest_clusters(&p, &[], 2.0, 1, &mut scratch, &mut out);
        assert_eq!(out.len(), 1);
        assert!(out[0].position.x > 9.0);
    }

    #[test]
    fn a_large_pool_is_sampled_and_keeps_its_heat() {
        let mut p = FlameParticles::default();
        for k in 0..40_000 {
            add(
                &mut p,
                Vec3::new(0.5 + (k % 7) as f32 * 0.01, 0.5, 0.5),
                0.5,
            );
        }
        let (mut scratch, mut out) = (ClusterScratch::default(), Vec::new());
        hottest_clusters(&p, &[], 1.0, 4, &mut scratch, &mut out);
        assert!(scratch.0.len() <= CLUSTER_SAMPLE);
        assert_eq!(out.len(), 1);
        // 40,000 particles of heat 0.5, read one in ten, each standing for ten.
        assert!((out[0].heat - 20_000.0).abs() < 1.0, "{out:?}");
    }

    #[test]
    fn a_light_takes_its_flames_colours() {
        let mut p = FlameParticles::default();
        for k in 0..20 {
            add(&mut p, Vec3::new(0.5, 0.5, 0.5), 0.9);
            add(&mut p, Vec3::new(5.5, 0.5, 0.5), 0.8);
            p.style[2 * k + 1] = 1;
        }
        let blue = FlameStyle {
            ramp: FlameRamp([[0.0, 0.0, 1.0]; 5]),
            ..FlameStyle::default()
        };
        let styles = [FlameStyle::default(), blue];
        let (mut scratch, mut out) = (ClusterScratch::default(), Vec::new());
        hottest_clusters(&p, &styles, 1.0, 8, &mut scratch, &mut out);
        assert_eq!(out.len(), 2);
        let want = FlameRamp::FIRE.colour(0.9);
        for (c, w) in out[0].colour.iter().zip(want) {
            assert!((c - w).abs() < 1e-5, "{:?}", out[0]);
        }
        assert_eq!(out[1].colour, [0.0, 0.0, 1.0]);
    }
}
