//! Fire fronts against analytic answers: distances, great circles, Voronoi regions, wind
//! and slope factors, plus the front invariants (spacing, simplicity, coverage).

mod common;

use std::sync::Arc;

use glam::Vec3;
use mesh_fire::{
    FireSim, FireSimSettings, Ignition, IgnitionSite, NO_FRONT, Surface, SurfacePoint,
    TriangleMesh, UniformWind, shapes,
};

fn surface(mesh: &TriangleMesh) -> Arc<Surface> {
    Arc::new(Surface::from_mesh(mesh).expect("valid mesh"))
}

use common::{Backwards, check_front_invariants};

fn sim(surface: &Arc<Surface>, settings: FireSimSettings) -> FireSim {
    FireSim::new(Arc::clone(surface), settings).expect("valid settings")
}

/// Runs until every front is dead (bounded).
fn burn_out(fire: &mut FireSim, max_steps: usize) {
    for _ in 0..max_steps {
        if fire.is_finished() {
            return;
        }
        fire.step();
    }
    panic!("fire still running after {max_steps} steps");
}

/// Mean and max of |arrival − expected| over vertices accepted by `select`.
fn arrival_errors(fire: &FireSim, expected: impl Fn(Vec3) -> Option<f32>) -> (f32, f32, usize) {
    let s = fire.surface();
    let (mut sum, mut max, mut n) = (0.0f32, 0.0f32, 0);
    for v in 0..s.vertex_count() as u32 {
        let Some(want) = expected(s.vertex_position(v).unwrap()) else {
            continue;
        };
        let got = fire
            .arrival_time(v)
            .unwrap_or_else(|| panic!("vertex {v} never burnt"));
        let e = (got - want).abs();
        sum += e;
        max = max.max(e);
        n += 1;
    }
    (sum / n as f32, max, n)
}

#[test]
fn flat_plane_arrival_is_distance_over_speed_and_the_front_stays_round() {
    let plane = surface(&shapes::grid(60, 60, 2.0));
    let speed = 0.7;
    let mut fire = sim(
        &plane,
        FireSimSettings {
            speed,
            ..Default::default()
        },
    );
    let c = Vec3::new(0.013, 0.0, -0.021);
    assert_eq!(
        fire.ignite(IgnitionSite::Point(c)).unwrap(),
        Ignition::Started(0)
    );
    let radius = 0.95;
    let mut checked_round = false;
    while !fire.is_finished() {
        fire.step();
        let t = fire.time();
        if !checked_round && t * speed > 0.6 {
            // Live front: every sample at distance speed·t (within 2% spread).
            let samples = fire.samples();
            let d: Vec<f32> = (0..samples.len())
                .filter(|&i| samples.alive[i])
                .map(|i| samples.position[i].distance(c))
                .collect();
            let (lo, hi) = d
                .iter()
                .fold((f32::MAX, 0.0f32), |(lo, hi), &x| (lo.min(x), hi.max(x)));
            let mean = d.iter().sum::<f32>() / d.len() as f32;
            assert!((hi - lo) / mean <= 0.02, "radius spread {lo}..{hi}");
            assert!(
                (mean - speed * t).abs() / (speed * t) < 0.01,
                "mean radius {mean} vs {}",
                speed * t
            );
            checked_round = true;
        }
    }
    assert!(checked_round);
    let edge = plane.mean_edge_length();
    let (mean, max, n) = arrival_errors(&fire, |p| {
        let d = p.distance(c);
        (d > 3.0 * edge && d < radius).then_some(d / speed)
    });
    assert!(n > 1000);
    let scale = radius / speed;
    eprintln!(
        "plane: mean error {:.3}%, max {:.3}% of the radius",
        100.0 * mean / scale,
        100.0 * max / scale
    );
    assert!(
        mean <= 0.01 * scale && max <= 0.03 * scale,
        "mean {mean} max {max} (scale {scale})"
    );
    assert!(fire.burnt_fraction() > 0.999);
}

#[test]
fn sphere_lit_at_a_vertex_burns_along_great_circles_then_every_front_dies() {
    let sphere = surface(&shapes::icosphere(5));
    let mut fire = sim(&sphere, FireSimSettings::default());
    let source = 17u32;
    let c = sphere.vertex_position(source).unwrap().normalize();
    fire.ignite(IgnitionSite::Vertex(source)).unwrap();
    burn_out(&mut fire, 5000);
    let edge = sphere.mean_edge_length();
    let (mean, max, _) = arrival_errors(&fire, |p| {
        let theta = p.normalize().dot(c).clamp(-1.0, 1.0).acos();
        (theta > 3.0 * edge).then_some(theta)
    });
    let scale = std::f32::consts::PI;
    eprintln!(
        "sphere: mean error {:.3}%, max {:.3}% of πR",
        100.0 * mean / scale,
        100.0 * max / scale
    );
    assert!(
        mean <= 0.01 * scale && max <= 0.03 * scale,
        "mean {mean} max {max}"
    );
    let burnt = (0..sphere.vertex_count() as u32)
        .filter(|&v| fire.arrival_time(v).is_some())
        .count();
    assert_eq!(burnt, sphere.vertex_count(), "every vertex burns");
    assert_eq!(fire.unburnt_reachable(), 0);
    assert!(fire.burnt_fraction() > 0.9999);
    assert!(fire.fronts().all(|f| f.front.is_finished()));
}

/// Per-vertex area (a third of each incident face).
fn vertex_areas(s: &Surface) -> Vec<f32> {
    let mut area = vec![0.0; s.vertex_count()];
    for f in 0..s.face_count() as u32 {
        let Some(v) = s.face(f) else { continue };
        let p = v.map(|i| s.vertex_position(i).unwrap());
        let a = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
        for i in v {
            area[i as usize] += a / 3.0;
        }
    }
    area
}

/// Lights `sources` together; checks each vertex's front id is its nearest source (by
/// `distance`) for ≥ 98% of the area, and that ids never change once set.
fn check_voronoi(s: &Arc<Surface>, sources: &[Vec3], distance: impl Fn(Vec3, Vec3) -> f32) {
    let mut fire = sim(s, FireSimSettings::default());
    for (k, &p) in sources.iter().enumerate() {
        assert_eq!(
            fire.ignite(IgnitionSite::Point(p)).unwrap(),
            Ignition::Started(k as u32)
        );
    }
    let mut seen = vec![NO_FRONT; s.vertex_count()];
    let mut steps = 0;
    while !fire.is_finished() {
        fire.step();
        steps += 1;
        assert!(steps < 10_000);
        for (v, seen) in seen.iter_mut().enumerate() {
            let now = fire.front_of(v as u32).unwrap_or(NO_FRONT);
            assert!(
                *seen == NO_FRONT || *seen == now,
                "vertex {v} changed front"
            );
            *seen = now;
        }
    }
    let area = vertex_areas(s);
    let (mut right, mut total) = (0.0, 0.0);
    for (v, &a) in area.iter().enumerate() {
        let p = s.vertex_position(v as u32).unwrap();
        let nearest = (0..sources.len())
            .min_by(|&a, &b| distance(p, sources[a]).total_cmp(&distance(p, sources[b])))
            .unwrap();
        total += a;
        if fire.front_of(v as u32) == Some(nearest as u32) {
            right += a;
        }
    }
    eprintln!(
        "Voronoi agreement {:.4} ({} sources)",
        right / total,
        sources.len()
    );
    assert!(right / total >= 0.98, "Voronoi agreement {}", right / total);
}

#[test]
fn several_sources_split_a_plane_into_voronoi_regions() {
    let plane = surface(&shapes::grid(50, 50, 2.0));
    let flat = |a: Vec3, b: Vec3| a.distance(b);
    check_voronoi(
        &plane,
        &[Vec3::new(-0.4, 0.0, -0.3), Vec3::new(0.5, 0.0, 0.2)],
        flat,
    );
    check_voronoi(
        &plane,
        &[
            Vec3::new(-0.5, 0.0, -0.5),
            Vec3::new(0.6, 0.0, -0.2),
            Vec3::new(-0.1, 0.0, 0.6),
        ],
        flat,
    );
}

#[test]
fn several_sources_split_a_sphere_into_voronoi_regions() {
    let sphere = surface(&shapes::icosphere(5));
    let great = |a: Vec3, b: Vec3| a.normalize().dot(b.normalize()).clamp(-1.0, 1.0).acos();
    check_voronoi(
        &sphere,
        &[Vec3::new(1.0, 0.2, 0.1), Vec3::new(-0.3, -1.0, 0.4)],
        great,
    );
    check_voronoi(
        &sphere,
        &[
            Vec3::new(1.0, 0.2, 0.1),
            Vec3::new(-0.3, -1.0, 0.4),
            Vec3::new(0.1, 0.5, -1.0),
        ],
        great,
    );
}

#[test]
fn uniform_wind_scales_downwind_and_upwind_speed() {
    let plane = surface(&shapes::grid(80, 16, 2.0));
    let c = Vec3::new(0.0, 0.0, 0.0);
    let run = |wind: Vec3| {
        let mut fire = sim(
            &plane,
            FireSimSettings {
                k_wind: 0.4,
                ..Default::default()
            },
        );
        fire.set_wind(UniformWind(wind));
        fire.ignite(IgnitionSite::Point(c)).unwrap();
        burn_out(&mut fire, 20_000);
        fire
    };
    let calm = run(Vec3::ZERO);
    let windy = run(Vec3::X * 1.5); // k·|w| = 0.6
    // Along the x axis: downwind (x > 0) and upwind (x < 0).
    let ratio = |sign: f32| {
        let s = &plane;
        let (mut num, mut den) = (0.0, 0.0);
        for v in 0..s.vertex_count() as u32 {
            let p = s.vertex_position(v).unwrap();
            if p.z.abs() < 1e-4 && p.x * sign > 0.3 && p.x * sign < 0.9 {
                num += calm.arrival_time(v).unwrap();
                den += windy.arrival_time(v).unwrap();
            }
        }
        num / den // = speed ratio windy / calm
    };
    let down = ratio(1.0);
    let up = ratio(-1.0);
    eprintln!("wind: downwind factor {down} (1.6), upwind {up} (0.4)");
    assert!((down - 1.6).abs() / 1.6 < 0.02, "downwind ratio {down}");
    assert!((up - 0.4).abs() / 0.4 < 0.02, "upwind ratio {up}");
}

/// A floor (y = 0, z < 0) folded up into a wall (z = 0, y > 0) along the x axis.
fn floor_and_wall(n: u32) -> TriangleMesh {
    let mut m = shapes::grid(n, n, 2.0);
    for p in &mut m.positions {
        if p.z > 0.0 {
            *p = Vec3::new(p.x, p.z, 0.0);
        }
    }
    m
}

#[test]
fn slope_speeds_up_climbing_by_eq_4() {
    let mesh = floor_and_wall(60);
    let s = surface(&mesh);
    let k_slope = 0.8;
    let mut fire = sim(
        &s,
        FireSimSettings {
            k_slope,
            ..Default::default()
        },
    );
    let start = (0..s.vertex_count() as u32)
        .find(|&v| s.vertex_position(v).unwrap().length() < 1e-6)
        .expect("a vertex on the crease at the origin");
    fire.ignite(IgnitionSite::Vertex(start)).unwrap();
    burn_out(&mut fire, 20_000);
    let (mut up, mut across) = (Vec::new(), Vec::new());
    for v in 0..s.vertex_count() as u32 {
        let p = s.vertex_position(v).unwrap();
        if p.x.abs() < 1e-4 {
            let t = fire.arrival_time(v).unwrap();
            if p.y > 0.3 && p.y < 0.9 {
                up.push(p.y / t);
            }
            if p.z < -0.3 && p.z > -0.9 {
                across.push(-p.z / t);
            }
        }
    }
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
    let factor = mean(&up) / mean(&across);
    eprintln!("slope: climb factor {factor} ({})", 1.0 + k_slope);
    assert!(
        (factor - (1.0 + k_slope)).abs() / (1.0 + k_slope) < 0.03,
        "climb factor {factor}"
    );
}

#[test]
fn front_past_a_cone_and_a_saddle_stays_simple_and_evenly_sampled() {
    // A cone bump (raised vertex) and a saddle (alternating ring heights) in a plane.
    let n = 48;
    let mut mesh = shapes::grid(n, n, 2.0);
    let step = 2.0 / n as f32;
    for p in &mut mesh.positions {
        let cone = Vec3::new(-0.3, 0.0, 0.0);
        if p.distance(cone) < 1e-4 {
            p.y = 0.25;
        }
        let saddle = Vec3::new(0.35, 0.0, 0.1);
        let r = Vec3::new(p.x, 0.0, p.z) - saddle;
        if r.length() < 2.5 * step {
            p.y = 0.6 * (r.x * r.x - r.z * r.z) / (step * 2.5);
        }
    }
    let s = surface(&mesh);
    let mut fire = sim(&s, FireSimSettings::default());
    fire.ignite(IgnitionSite::Point(Vec3::new(-0.8, 0.0, 0.05)))
        .unwrap();
    let mut steps = 0;
    while !fire.is_finished() {
        fire.step();
        check_front_invariants(&fire, true);
        steps += 1;
        assert!(steps < 10_000);
    }
    assert!(fire.burnt_fraction() > 0.999);
}

#[test]
fn adaptive_sampling_keeps_the_spacing_bound_from_eight_samples() {
    let sphere = surface(&shapes::icosphere(4));
    let mut fire = sim(&sphere, FireSimSettings::default());
    fire.ignite(IgnitionSite::Surface(SurfacePoint::new(5, [0.2, 0.3, 0.5])))
        .unwrap();
    assert_eq!(fire.live_samples(), 8);
    let mut grew = false;
    while !fire.is_finished() {
        fire.step();
        check_front_invariants(&fire, false);
        grew |= fire.live_samples() > 8;
    }
    assert!(grew, "refinement inserted samples");
}

fn check_coverage(mesh: &TriangleMesh, at: Vec3) {
    let s = surface(mesh);
    let mut fire = sim(&s, FireSimSettings::default());
    fire.ignite(IgnitionSite::Point(at)).unwrap();
    let mut steps = 0;
    while !fire.is_finished() {
        fire.step();
        steps += 1;
        assert!(steps < 20_000, "terminates");
    }
    // Reachable = connected to the source through usable faces.
    let reachable = s.vertex_count()
        - (0..s.vertex_count() as u32)
            .filter(|&v| s.vertex_faces(v).is_empty())
            .count();
    let burnt = (0..s.vertex_count() as u32)
        .filter(|&v| fire.arrival_time(v).is_some())
        .count();
    assert!(
        burnt as f64 >= 0.999 * reachable as f64,
        "burnt {burnt} of {reachable} (fronts died early)"
    );
    assert_eq!(fire.unburnt_reachable(), reachable - burnt);
}

#[test]
fn coverage_on_torus_boundaries_and_slivers() {
    check_coverage(&shapes::torus(64, 24, 1.0, 0.35), Vec3::new(1.35, 0.0, 0.0));
    // A plane with a square hole: boundaries inside and out.
    let mut holed = shapes::grid(40, 40, 2.0);
    let keep: Vec<u32> = holed
        .indices
        .chunks(3)
        .filter(|t| {
            let c = t.iter().map(|&i| holed.positions[i as usize]).sum::<Vec3>() / 3.0;
            !(c.x.abs() < 0.3 && c.z.abs() < 0.3)
        })
        .flatten()
        .copied()
        .collect();
    holed.indices = keep;
    check_coverage(&holed, Vec3::new(-0.7, 0.0, -0.6));
    // A coarse, irregular mesh: jittered vertices make slivers.
    let mut coarse = shapes::grid(14, 14, 2.0);
    let mut state = 12345u32;
    for p in &mut coarse.positions {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        let jx = (state >> 8) as f32 / (1u32 << 24) as f32 - 0.5;
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        let jz = (state >> 8) as f32 / (1u32 << 24) as f32 - 0.5;
        if p.x.abs() < 0.99 && p.z.abs() < 0.99 {
            p.x += jx * 0.13;
            p.z += jz * 0.13;
        }
    }
    check_coverage(&coarse, Vec3::new(0.1, 0.0, 0.2));
}

#[test]
fn same_input_and_seed_give_bit_identical_arrival_times() {
    let s = surface(&shapes::terrain(40, 2.0, 0.3));
    let run = || {
        let mut fire = sim(
            &s,
            FireSimSettings {
                k_slope: 0.3,
                k_wind: 0.5,
                seed: 9,
                ..Default::default()
            },
        );
        fire.set_wind(UniformWind(Vec3::new(0.5, 0.0, 0.2)));
        fire.ignite(IgnitionSite::Point(Vec3::new(0.2, 0.3, -0.4)))
            .unwrap();
        fire.ignite(IgnitionSite::Vertex(100)).unwrap();
        burn_out(&mut fire, 20_000);
        (0..s.vertex_count() as u32)
            .map(|v| fire.arrival_time(v).map(f32::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(run(), run());
}

/// Moving samples on several threads changes nothing: with varying fuel, a wind that
/// varies in space, wet ground and fronts dying on burnt ground, every step's samples,
/// arrival times and burn levels match the single-threaded run bit for bit.
#[test]
fn thread_count_does_not_change_the_fronts() {
    let s = surface(&shapes::icosphere(6));
    let fuel: Vec<f32> = (0..s.vertex_count() as u32)
        .map(|v| {
            let p = s.vertex_position(v).unwrap();
            if p.y > 0.8 {
                0.0
            } else {
                0.6 + 0.4 * p.x.abs()
            }
        })
        .collect();
    let run = |threads: usize, pool: Option<Arc<Backwards>>| {
        let mut fire = sim(
            &s,
            FireSimSettings {
                k_wind: 0.4,
                k_slope: 0.2,
                ..Default::default()
            },
        );
        fire.set_fuel(&fuel).unwrap();
        fire.set_threads(threads);
        if let Some(pool) = pool {
            fire.set_job_pool(Some(pool));
        }
        fire.set_wind(|p: Vec3, t: f32| Vec3::new(p.z, 0.1 * t, -p.x));
        let mut most = 0;
        let mut trace = Vec::new();
        for step in 0..420u32 {
            if step % 6 == 0 {
                let k = step as f32 * 0.37;
                let at = Vec3::new(k.cos(), (k * 0.7).sin() * 0.6, k.sin());
                let _ = fire.ignite(IgnitionSite::Point(at));
            }
            if step == 300 {
                fire.extinguish(Vec3::new(1.0, 0.0, 0.0), 0.3, 1.0);
            }
            fire.step();
            most = most.max(fire.live_samples());
            let samples = fire.samples();
            trace.push((
                samples
                    .position
                    .iter()
                    .map(|p| p.to_array().map(f32::to_bits))
                    .collect::<Vec<_>>(),
                samples.alive.clone(),
                fire.fronts().map(|f| f.front.live).collect::<Vec<_>>(),
                fire.burn()
                    .level
                    .iter()
                    .map(|l| l.to_bits())
                    .collect::<Vec<_>>(),
                fire.burn()
                    .arrival
                    .iter()
                    .map(|a| a.to_bits())
                    .collect::<Vec<_>>(),
            ));
        }
        (trace, most)
    };
    let (one, most) = run(1, None);
    // Enough live samples for two chunks (split inside fronts) of their own.
    assert!(most >= 2 * 1024, "{most} live samples");
    let pool = Arc::new(Backwards::default());
    // Scoped threads, and a host's pool running the chunks in reverse order.
    for (threads, pool) in [(2, None), (4, None), (3, Some(Arc::clone(&pool)))] {
        let (many, _) = run(threads, pool);
        assert_eq!(one.len(), many.len());
        for (k, (a, b)) in one.iter().zip(&many).enumerate() {
            assert!(a == b, "{threads} threads differ at step {k}");
        }
    }
    assert!(pool.jobs() > 0, "the pool ran them");
}

/// The burning-vertex list drops what burnt out within a few steps, including ground an
/// extinguish put out early and the list of a restored save.
#[test]
fn the_burning_list_drops_burnt_out_and_extinguished_ground() {
    let plane = surface(&shapes::grid(20, 20, 1.0));
    let settings = FireSimSettings {
        burn_time: 1000.0,
        ..Default::default()
    };
    let mut fire = sim(&plane, settings);
    fire.ignite(IgnitionSite::Point(Vec3::ZERO)).unwrap();
    for _ in 0..20 {
        fire.step();
    }
    let lit = fire.burning_vertices().len();
    assert!(lit > 10, "{lit} burning");
    assert!(
        fire.burning_vertices()
            .iter()
            .any(|&v| plane.vertex_position(v).unwrap().x < -0.2)
    );
    let saved = fire.snapshot();
    // Put out the left half: its vertices leave the list, the rest stay (burning for ages).
    fire.extinguish(Vec3::new(-1.0, 0.0, 0.0), 1.0, 1000.0);
    for _ in 0..16 {
        fire.step();
    }
    let now = fire.time();
    assert!(!fire.burning_vertices().is_empty());
    let wet = |v: u32| {
        plane
            .vertex_position(v)
            .unwrap()
            .distance(Vec3::new(-1.0, 0.0, 0.0))
            <= 1.0
    };
    assert!(!fire.burning_vertices().iter().any(|&v| wet(v)));
    assert!(
        fire.burning_vertices()
            .iter()
            .all(|&v| fire.burn().is_burning(v, now)),
        "only burning ground is listed"
    );
    // A restored fire burns out on time too: everything burns out after 1000 s.
    fire.restore(&saved).unwrap();
    fire.set_dt(400.0).unwrap();
    for _ in 0..24 {
        fire.step();
    }
    assert!(fire.burning_vertices().is_empty(), "all burnt out");
}

/// A disc painted fuel-free while the fire spreads toward it never burns; the ground round
/// it does (the fire goes round), and a bad brush is an error that paints nothing.
#[test]
fn a_fuel_brush_keeps_the_fire_out_of_what_it_painted() {
    let plane = surface(&shapes::grid(30, 30, 2.0));
    let mut fire = sim(&plane, FireSimSettings::default());
    fire.ignite(IgnitionSite::Point(Vec3::new(-0.8, 0.0, 0.0)))
        .unwrap();
    for _ in 0..5 {
        fire.step();
    }
    let (center, radius) = (Vec3::new(0.3, 0.0, 0.0), 0.3);
    assert!(fire.paint_fuel(center, f32::NAN, 0.0).is_err());
    assert!(fire.paint_fuel(center, radius, -1.0).is_err());
    assert!(fire.paint_fuel(center, -radius, 0.0).is_err());
    let painted = fire.paint_fuel(center, radius, 0.0).unwrap();
    assert!(painted > 50, "{painted} vertices painted");
    burn_out(&mut fire, 10_000);
    for v in 0..plane.vertex_count() as u32 {
        let p = plane.vertex_position(v).unwrap();
        let inside = p.distance(center) <= radius;
        assert_eq!(
            fire.arrival_time(v).is_some(),
            !inside,
            "vertex at {p}: painted {inside}"
        );
    }
}

#[test]
fn ignition_rules_fuel_and_extinguish() {
    let plane = surface(&shapes::grid(30, 30, 2.0));
    // Fuel 0 on the half x > 0.5: the fire never crosses into it.
    let fuel: Vec<f32> = (0..plane.vertex_count() as u32)
        .map(|v| {
            if plane.vertex_position(v).unwrap().x > 0.5 {
                0.0
            } else {
                1.0
            }
        })
        .collect();
    let mut fire = sim(&plane, FireSimSettings::default());
    fire.set_fuel(&fuel).unwrap();
    assert!(fire.set_fuel(&fuel[1..]).is_err());
    assert_eq!(
        fire.ignite(IgnitionSite::Point(Vec3::new(0.9, 0.0, 0.0)))
            .unwrap(),
        Ignition::NotFlammable
    );
    assert_eq!(
        fire.ignite(IgnitionSite::Point(Vec3::new(-0.5, 0.0, 0.0)))
            .unwrap(),
        Ignition::Started(0)
    );
    burn_out(&mut fire, 10_000);
    for v in 0..plane.vertex_count() as u32 {
        let x = plane.vertex_position(v).unwrap().x;
        assert_eq!(
            fire.arrival_time(v).is_some(),
            x <= 0.5,
            "vertex at x = {x}"
        );
    }
    assert_eq!(
        fire.ignite(IgnitionSite::Point(Vec3::new(-0.5, 0.0, 0.1)))
            .unwrap(),
        Ignition::AlreadyBurnt
    );
    assert_eq!(
        fire.ignite(IgnitionSite::Vertex(0)).unwrap(),
        Ignition::AlreadyBurnt
    );
    assert!(fire.ignite(IgnitionSite::Vertex(1_000_000)).is_err());
    assert!(fire.ignite(IgnitionSite::Point(Vec3::NAN)).is_err());

    // Extinguish: samples in the sphere die, and the wet ground does not burn.
    let mut fire = sim(&plane, FireSimSettings::default());
    fire.ignite(IgnitionSite::Point(Vec3::new(-0.6, 0.0, 0.0)))
        .unwrap();
    for _ in 0..10 {
        fire.step();
    }
    let reached = fire.time() * fire.settings().speed + 2.0 * fire.spacing().1;
    assert!(reached < 0.4);
    let killed = fire.extinguish(Vec3::new(-0.6, 0.0, 0.0), 0.5, 1000.0);
    assert!(killed > 0);
    burn_out(&mut fire, 10_000);
    let wet_burnt = (0..plane.vertex_count() as u32)
        .filter(|&v| {
            let d = plane
                .vertex_position(v)
                .unwrap()
                .distance(Vec3::new(-0.6, 0.0, 0.0));
            d < 0.5 && d > reached
        })
        .filter(|&v| fire.arrival_time(v).is_some())
        .count();
    assert_eq!(wet_burnt, 0, "wet ground burnt");
    // Burning now / burnt out.
    let v = (0..plane.vertex_count() as u32)
        .find(|&v| fire.arrival_time(v).is_some())
        .unwrap();
    let t = fire.arrival_time(v).unwrap();
    assert!(fire.burn().is_burning(v, t + 0.1) || fire.burn().burn_out[v as usize] <= t + 0.1);
    assert!(
        !fire
            .burn()
            .is_burning(v, t + fire.settings().burn_time + 1.0)
    );
}

#[test]
fn wind_and_slope_on_terrain_still_burn_everything_reachable() {
    // Two fronts on bumpy terrain, pushed by wind and slope into boundary corners.
    let s = surface(&shapes::terrain(32, 4.0, 0.4));
    for wind in [Vec3::new(0.8, 0.0, 0.0), Vec3::new(-0.5, 0.0, 0.9)] {
        let mut fire = sim(
            &s,
            FireSimSettings {
                k_slope: 0.5,
                ..Default::default()
            },
        );
        fire.set_wind(UniformWind(wind));
        fire.ignite(IgnitionSite::Point(Vec3::new(-1.0, 0.0, -1.0)))
            .unwrap();
        fire.ignite(IgnitionSite::Point(Vec3::new(1.2, 0.0, 0.3)))
            .unwrap();
        burn_out(&mut fire, 20_000);
        assert_eq!(fire.unburnt_reachable(), 0, "wind {wind}");
    }
    // Upwind and downhill with turbulence: short upwind arcs must not be pruned away.
    let mut wind = mesh_fire::WindField::new();
    wind.add(mesh_fire::WindPrimitive::Uniform {
        velocity: Vec3::new(0.8, 0.0, 0.0),
    });
    wind.set_turbulence(mesh_fire::Turbulence::new(mesh_fire::TurbulenceSettings {
        amplitude: 0.6,
        period: 4.0,
        ..Default::default()
    }));
    let mut fire = sim(
        &s,
        FireSimSettings {
            k_slope: 0.5,
            ..Default::default()
        },
    );
    fire.set_wind(wind);
    fire.ignite(IgnitionSite::Point(Vec3::new(-1.0, 0.0, -1.0)))
        .unwrap();
    fire.ignite(IgnitionSite::Point(Vec3::new(1.2, 0.0, 0.3)))
        .unwrap();
    burn_out(&mut fire, 20_000);
    assert_eq!(fire.unburnt_reachable(), 0, "turbulent wind");
}

/// Fuzzing found it (fire_step timed out): an absurd speed made each sample trace millions
/// of crossings per step. A sample now moves at most `MAX_ADVANCE_SPACINGS · h_max` per step.
#[test]
fn absurd_speeds_keep_steps_bounded() {
    // Fine enough that the clamped reach (16 spacings) is shorter than the diameter.
    let surface = Arc::new(Surface::from_mesh(&shapes::icosphere(4)).unwrap());
    let mut fire = FireSim::new(
        surface,
        FireSimSettings {
            speed: 1e30,
            dt: Some(1.0),
            ..FireSimSettings::default()
        },
    )
    .unwrap();
    fire.ignite(IgnitionSite::Vertex(0)).unwrap();
    let (_, h_max) = fire.spacing();
    let start = fire.samples().position[0];
    fire.step();
    // The first step's samples have moved at most the clamped reach (a geodesic is at
    // least as long as the chord).
    let reach = mesh_fire::sim::MAX_ADVANCE_SPACINGS * h_max;
    assert!(reach < 1.5, "reach {reach}");
    assert!(
        fire.samples()
            .position
            .iter()
            .all(|p| p.is_finite() && p.distance(start) <= reach * 1.01)
    );
    for _ in 0..10 {
        fire.step();
        assert!(fire.samples().position.iter().all(|p| p.is_finite()));
    }
}

/// Fuzzing found it (fire_step): face areas of a mesh with coordinates near 1e30 overflowed
/// f32, and the burnt fraction became NaN. Areas are f64 now.
#[test]
fn huge_meshes_have_a_finite_burnt_fraction() {
    let mut mesh = shapes::grid(4, 4, 2.0);
    mesh.positions.iter_mut().for_each(|p| *p *= 1e30);
    let surface = Arc::new(Surface::from_mesh(&mesh).unwrap());
    let mut fire = FireSim::new(surface, FireSimSettings::default()).unwrap();
    fire.ignite(IgnitionSite::Vertex(12)).unwrap();
    for _ in 0..200 {
        fire.step();
        let f = fire.burnt_fraction();
        assert!(f.is_finite() && (0.0..=1.0).contains(&f), "{f}");
    }
    assert!(fire.burnt_fraction() > 0.0);
}

/// The arrival relaxation alone: every sample of a fire lit on a vertex is killed at once
/// (extinguished in a tiny sphere that wets nothing else), and the whole plane still burns,
/// each vertex at its distance from the source to first order, from its neighbours' times.
#[test]
fn the_relaxation_alone_burns_everything_at_about_its_distance() {
    let plane = surface(&shapes::jittered_grid(20, 2.0, 0.3, 5));
    let mut fire = sim(&plane, FireSimSettings::default());
    let v = 10 * 21 + 10;
    let source = plane.vertex_position(v).unwrap();
    fire.ignite(IgnitionSite::Vertex(v)).unwrap();
    assert!(fire.extinguish(source, 1e-4, 0.0) > 0);
    assert_eq!(fire.live_samples(), 0);
    burn_out(&mut fire, 10_000);
    let (filled, corrected) = fire.relaxed_vertices();
    assert_eq!(
        filled,
        plane.vertex_count() - 1,
        "every other vertex by the relaxation"
    );
    assert_eq!(corrected, 0);
    let (mean, max, n) = arrival_errors(&fire, |p| Some(p.distance(source)));
    assert_eq!(n, plane.vertex_count());
    // First order: a fraction of an edge (0.1) on average, about an edge at worst.
    // (Measured: mean 0.017, max 0.097.)
    assert!(mean < 0.02 && max < 0.15, "mean {mean}, max {max}");
}

/// The relaxation alone in an obstacle's shadow: on an L-shaped plane lit in one arm with
/// every sample killed, the arm out of the source's sight burns at the distance round the
/// corner (the estimates fan out from it), not along the grid's edges.
#[test]
fn the_relaxation_alone_wraps_a_corner_at_the_distance_round_it() {
    // The quadrant x > 0, z > 0 is gone: the corner at the origin is reflex.
    let plane = surface(&shapes::grid_where(20, 20, 2.0, |x, z| x < 0.0 || z < 0.0));
    let mut fire = sim(&plane, FireSimSettings::default());
    let source = Vec3::new(-0.5, 0.0, 0.5);
    let v = (0..plane.vertex_count() as u32)
        .find(|&v| plane.vertex_position(v).unwrap().distance(source) < 1e-4)
        .unwrap();
    fire.ignite(IgnitionSite::Vertex(v)).unwrap();
    assert!(fire.extinguish(source, 1e-4, 0.0) > 0);
    burn_out(&mut fire, 10_000);
    // Straight where the source sees the point, else round the corner.
    let exact = |p: Vec3| {
        let crosses_at = source.z + (p.z - source.z) * (0.0 - source.x) / (p.x - source.x);
        if p.x > 0.0 && crosses_at > 0.0 {
            source.length() + p.length()
        } else {
            p.distance(source)
        }
    };
    let shadow = |p: Vec3| (p.x > 0.0 && p.z < 0.0).then(|| exact(p));
    let (mean, max, n) = arrival_errors(&fire, shadow);
    assert!(n > 50, "{n} vertices in the shadow");
    // A twentieth of an edge (0.1) on average, a third at worst. (Measured: mean 0.0039,
    // max 0.013. Along the grid's edges from the corner, diagonals would be 40% late.)
    assert!(mean < 0.005 && max < 0.03, "mean {mean}, max {max}");
}

/// Fast-forwarding a fire with nothing in flight is stepping it: the same burn state, wet
/// ground drying on time; a fire with live fronts is not fast-forwarded.
#[test]
fn fast_forwarding_an_idle_fire_is_stepping_it() {
    let surface = Arc::new(Surface::from_mesh(&shapes::icosphere(3)).unwrap());
    let settings = FireSimSettings {
        dt: Some(0.05),
        ..FireSimSettings::default()
    };
    let mut stepped = FireSim::new(Arc::clone(&surface), settings.clone()).unwrap();
    let mut skipped = FireSim::new(Arc::clone(&surface), settings).unwrap();
    for fire in [&mut stepped, &mut skipped] {
        fire.ignite(IgnitionSite::Vertex(0)).unwrap();
        assert!(!fire.fast_forward(1.0), "fronts in flight");
        while !fire.is_finished() {
            fire.step();
        }
        // Wet the far side for a second.
        fire.extinguish(Vec3::new(0.0, -1.0, 0.0), 0.5, 1.0);
    }
    for _ in 0..40 {
        stepped.step();
    }
    assert!(skipped.fast_forward(40.0 * 0.05));
    assert!((stepped.time() - skipped.time()).abs() < 1e-5);
    assert_eq!(stepped.burn(), skipped.burn());
    assert!(!skipped.fast_forward(f64::NAN) && !skipped.fast_forward(-1.0));
    // Wet ground on an idle fire dries when its time comes, not before.
    let mut idle = FireSim::new(surface, FireSimSettings::default()).unwrap();
    let wet = Vec3::new(0.0, -1.0, 0.0);
    idle.extinguish(wet, 0.5, 1.0);
    assert!(idle.fast_forward(0.5));
    assert_eq!(
        idle.ignite(IgnitionSite::Point(wet)).unwrap(),
        Ignition::NotFlammable
    );
    assert!(idle.fast_forward(0.6));
    assert!(matches!(
        idle.ignite(IgnitionSite::Point(wet)).unwrap(),
        Ignition::Started(_)
    ));
}
