//! Test helpers shared by several test binaries (each uses a subset).
#![allow(dead_code)]

use glam::Vec3;
use mesh_fire::FireSim;
use rand::RngExt;
use rand_pcg::Pcg64;

/// A point uniformly in the box `[lo, hi]`.
pub fn random_point(rng: &mut Pcg64, lo: Vec3, hi: Vec3) -> Vec3 {
    Vec3::new(
        rng.random_range(lo.x..hi.x),
        rng.random_range(lo.y..hi.y),
        rng.random_range(lo.z..hi.z),
    )
}

/// Exact distance from `q` to triangle `abc`: the plane projection when it falls inside,
/// else the nearest point of the three edges (a reference independent of the crate's).
pub fn triangle_distance(q: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let n = (b - a).cross(c - a).normalize();
    let p = q - n * (q - a).dot(n);
    let inside = [(a, b), (b, c), (c, a)]
        .iter()
        .all(|&(u, v)| (v - u).cross(p - u).dot(n) >= 0.0);
    if inside {
        return q.distance(p);
    }
    [(a, b), (b, c), (c, a)]
        .iter()
        .map(|&(u, v)| {
            let t = ((q - u).dot(v - u) / (v - u).length_squared()).clamp(0.0, 1.0);
            q.distance(u + (v - u) * t)
        })
        .fold(f32::INFINITY, f32::min)
}

/// Checks after a step: live neighbours within [h_min, h_max] (the lower bound once a front
/// has more than twice its initial samples), and no two non-neighbouring live segments
/// crossing in the xz projection (for height-field meshes).
pub fn check_front_invariants(fire: &FireSim, check_simple: bool) {
    let (h_min, h_max) = fire.spacing();
    for view in fire.fronts() {
        let n = view.positions.len();
        // Thinning never takes a front below its initial samples, and the same step's
        // insertions can lift it back above: the lower bound holds from twice that count.
        let live = view.alive.iter().filter(|&&a| a).count();
        let thinned = live > 2 * fire.settings().initial_samples as usize;
        let mut segments = Vec::new();
        for i in 0..n {
            let j = (i + 1) % n;
            if n < 2 || (j == 0 && !view.front.closed) || !view.alive[i] || !view.alive[j] {
                continue;
            }
            let d = view.positions[i].distance(view.positions[j]);
            assert!(d <= h_max * 1.001 + 1e-6, "gap {d} > h_max {h_max}");
            if thinned {
                assert!(d >= h_min * 0.999 - 1e-6, "gap {d} < h_min {h_min}");
            }
            segments.push((i, j));
        }
        if !check_simple {
            continue;
        }
        let flat = |i: usize| glam::Vec2::new(view.positions[i].x, view.positions[i].z);
        for (a, &(i, j)) in segments.iter().enumerate() {
            for &(k, l) in &segments[a + 1..] {
                if i == k || i == l || j == k || j == l {
                    continue;
                }
                assert!(
                    !segments_cross(flat(i), flat(j), flat(k), flat(l)),
                    "front {} crosses itself: segments {i}-{j} and {k}-{l} of {n}, at {} and {}",
                    view.front.id,
                    view.positions[i],
                    view.positions[k]
                );
            }
        }
    }
}

fn segments_cross(a: glam::Vec2, b: glam::Vec2, c: glam::Vec2, d: glam::Vec2) -> bool {
    let side = |p: glam::Vec2, q: glam::Vec2, r: glam::Vec2| (q - p).perp_dot(r - p);
    let (d1, d2) = (side(a, b, c), side(a, b, d));
    let (d3, d4) = (side(c, d, a), side(c, d, b));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// A host [`mesh_fire::JobPool`] that runs the jobs in reverse order on one thread, and
/// counts them.
#[derive(Default)]
pub struct Backwards(std::sync::atomic::AtomicUsize);

impl Backwards {
    /// Jobs run so far.
    pub fn jobs(&self) -> usize {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }
}

impl mesh_fire::JobPool for Backwards {
    fn run(&self, count: usize, job: &(dyn Fn(usize) + Sync)) {
        self.0
            .fetch_add(count, std::sync::atomic::Ordering::Relaxed);
        (0..count).rev().for_each(job);
    }
}
