//! Hand-built fronts for the rules' unit tests: each rule is tried on a few samples placed
//! by hand, not only through whole burns.

use std::sync::Arc;

use glam::Vec3;

use super::{FireSim, FireSimSettings};
use crate::front::Front;
use crate::shapes;
use crate::surface::Surface;

/// Sample spacing of the test planes' simulations.
pub(crate) const H_MAX: f32 = 0.2;

/// A simulation on a flat `size × size` grid of `n × n` quads in the xz plane (centred on
/// the origin), with `h_max` = [`H_MAX`] and three initial samples (so the rules, not the
/// initial-count floor, decide), and no front yet.
pub(crate) fn plane(n: u32, size: f32) -> FireSim {
    let surface = Arc::new(Surface::from_mesh(&shapes::grid(n, n, size)).unwrap());
    let settings = FireSimSettings {
        h_max: Some(H_MAX),
        initial_samples: 3,
        dt: Some(0.05),
        ..FireSimSettings::default()
    };
    FireSim::new(surface, settings).unwrap()
}

/// Adds a front of samples at the surface points closest to `points` (x and z on the
/// plane), each heading `dirs[k]` (projected into its face), at base speed; returns its
/// index in `fire.fronts`.
pub(crate) fn add_front(
    fire: &mut FireSim,
    points: &[(f32, f32)],
    dirs: &[Vec3],
    closed: bool,
) -> usize {
    assert_eq!(points.len(), dirs.len());
    let start = fire.samples.len() as u32;
    for (&(x, z), &d) in points.iter().zip(dirs) {
        let p = fire
            .surface
            .closest_point(Vec3::new(x, 0.0, z))
            .unwrap()
            .point;
        let t = fire.surface.tangent_at(p, d).unwrap();
        let s = fire.sample_from(&t, fire.settings.speed);
        fire.samples.push(s);
    }
    let id = fire.next_front_id;
    fire.next_front_id += 1;
    let n = points.len() as u32;
    fire.fronts.push(Front {
        id,
        ignited_at: 0.0,
        closed,
        start,
        len: n,
        live: n,
    });
    fire.layout_epoch += 1;
    fire.fronts.len() - 1
}

/// `n` points along a straight line from `(x0, z0)` in steps of `(dx, dz)`.
pub(crate) fn line(n: usize, (x0, z0): (f32, f32), (dx, dz): (f32, f32)) -> Vec<(f32, f32)> {
    (0..n)
        .map(|k| (x0 + dx * k as f32, z0 + dz * k as f32))
        .collect()
}

/// Kills sample `k` of front `fi`.
pub(crate) fn kill(fire: &mut FireSim, fi: usize, k: usize) {
    let i = fire.fronts[fi].range().start + k;
    assert!(fire.samples.alive[i]);
    fire.samples.alive[i] = false;
    fire.fronts[fi].live -= 1;
}

/// Front `fi`'s samples: (position x, z, alive, id), in front order.
pub(crate) fn samples_of(fire: &FireSim, fi: usize) -> Vec<(f32, f32, bool, u32)> {
    fire.fronts[fi]
        .range()
        .map(|i| {
            let p = fire.samples.position[i];
            (p.x, p.z, fire.samples.alive[i], fire.samples.id[i])
        })
        .collect()
}

/// Burns the vertices within `radius` of `(x, z)` at time 0 (and the faces they complete),
/// by front `front`, heading `dir`.
pub(crate) fn burn_around(fire: &mut FireSim, at: (f32, f32), radius: f32, front: u32, dir: Vec3) {
    burn_around_at(fire, at, radius, 0.0, front, dir);
}

/// [`burn_around`] at time `time`.
pub(crate) fn burn_around_at(
    fire: &mut FireSim,
    (x, z): (f32, f32),
    radius: f32,
    time: f32,
    front: u32,
    dir: Vec3,
) {
    let c = Vec3::new(x, 0.0, z);
    for v in 0..fire.vertex_pos.len() as u32 {
        if fire.vertex_pos[v as usize].distance(c) <= radius && !fire.burn.is_burnt(v) {
            fire.burn_vertex(v, time, front, dir, Vec3::ZERO);
            fire.mark_faces_around(v);
        }
    }
}

/// Burns the ground just beyond each end of open front `fi` (3/4 of a spacing to its open side,
/// square to its heading): a real open front's ends face the boundary it was lit on or burnt ground,
/// where they grow nothing ([`FireSim::grow_open_end`]). Hand-built fronts lying in the
/// middle of a plane call this to be in that state.
pub(crate) fn fence_open_ends(fire: &mut FireSim, fi: usize) {
    let r = fire.fronts[fi].range();
    for (end, inner) in [(r.start, r.start + 1), (r.end - 1, r.end - 2)] {
        let (p, d) = (fire.samples.position[end], fire.samples.direction[end]);
        // Where the end would grow: to the side, square to its heading.
        let side = p - fire.samples.position[inner];
        let beyond = p + (side - d * side.dot(d)).normalize() * (0.75 * H_MAX);
        burn_around(fire, (beyond.x, beyond.z), 0.6 * H_MAX, 99, Vec3::Z);
    }
}
