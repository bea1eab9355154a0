//! The two-scale wind field: turbulence statistics and periodicity, primitives against
//! their formulas, and fronts driven by turbulence.

mod common;

use std::f32::consts::{PI, TAU};
use std::sync::Arc;

use glam::Vec3;
use mesh_fire::{
    FireSim, FireSimSettings, IgnitionSite, Surface, Turbulence, TurbulenceSettings, WindField,
    WindPrimitive, WindSource, shapes,
};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex32;

fn field(seed: u64) -> Turbulence {
    Turbulence::new(TurbulenceSettings {
        amplitude: 2.0,
        period: 3.0,
        time_period: 5.0,
        seed,
        ..Default::default()
    })
}

#[test]
fn turbulence_tiles_in_space_and_time() {
    let t = field(1);
    let mut rng = Pcg64::seed_from_u64(2);
    for _ in 0..500 {
        let p = Vec3::new(
            rng.random_range(-5.0..5.0),
            rng.random_range(-5.0..5.0),
            rng.random_range(-5.0..5.0),
        );
        let time = rng.random_range(-3.0..12.0);
        let w = t.sample(p, time);
        for shift in [
            Vec3::X * 3.0,
            Vec3::Y * 3.0,
            Vec3::Z * -3.0,
            Vec3::new(3.0, -6.0, 9.0),
        ] {
            assert!(
                (t.sample(p + shift, time) - w).length() < 2e-3,
                "space period at {p}"
            );
        }
        assert!(
            (t.sample(p, time + 5.0) - w).length() < 2e-3,
            "time period at {p}"
        );
        assert!((t.sample(p, time - 10.0) - w).length() < 2e-3);
    }
    // Continuity across the tile border (x = 3) and the time wrap (t = 5).
    for k in 0..50 {
        let p = Vec3::new(3.0, 0.05 * k as f32, 1.0);
        let jump = (t.sample(p - Vec3::X * 1e-4, 0.7) - t.sample(p + Vec3::X * 1e-4, 0.7)).length();
        assert!(jump < 1e-2, "discontinuous across the border: {jump}");
        let jump = (t.sample(p, 5.0 - 1e-4) - t.sample(p, 5.0 + 1e-4)).length();
        assert!(jump < 1e-2, "discontinuous across the time wrap: {jump}");
    }
}

#[test]
fn turbulence_statistics_match_the_request() {
    let t = field(3);
    let mut rng = Pcg64::seed_from_u64(4);
    let samples: Vec<Vec3> = (0..200_000)
        .map(|_| {
            let p = Vec3::new(
                rng.random_range(0.0..3.0),
                rng.random_range(0.0..3.0),
                rng.random_range(0.0..3.0),
            );
            t.sample(p, rng.random_range(0.0..5.0))
        })
        .collect();
    let mean = samples.iter().copied().sum::<Vec3>() / samples.len() as f32;
    let rms =
        (samples.iter().map(|w| w.length_squared()).sum::<f32>() / samples.len() as f32).sqrt();
    eprintln!("turbulence: mean {mean}, RMS {rms} (requested 2)");
    assert!(mean.length() < 0.05 * 2.0, "mean {mean}");
    assert!((rms - 2.0).abs() < 0.05 * 2.0, "RMS {rms}");
}

#[test]
fn turbulence_spectrum_has_kolmogorov_slope() {
    let t = field(5);
    let n = t.resolution();
    let slice: Vec<Vec3> = t.time_slice(0).collect();
    // 3-D FFT of each component, energy binned by |κ|.
    let mut planner = FftPlanner::<f32>::new();
    let fft = planner.plan_fft_forward(n);
    let mut energy = vec![0.0f64; n];
    for axis in 0..3 {
        let mut data: Vec<Complex32> = slice.iter().map(|v| Complex32::new(v[axis], 0.0)).collect();
        for stride in [1, n, n * n] {
            let span = stride * n;
            let mut line = vec![Complex32::new(0.0, 0.0); n];
            for block in 0..data.len() / span {
                for offset in 0..stride {
                    let start = block * span + offset;
                    for (i, l) in line.iter_mut().enumerate() {
                        *l = data[start + i * stride];
                    }
                    fft.process(&mut line);
                    for (i, l) in line.iter().enumerate() {
                        data[start + i * stride] = *l;
                    }
                }
            }
        }
        let signed = |i: usize| {
            if i < n / 2 {
                i as f32
            } else {
                i as f32 - n as f32
            }
        };
        for z in 0..n {
            for y in 0..n {
                for x in 0..n {
                    let k = Vec3::new(signed(x), signed(y), signed(z)).length().round() as usize;
                    if k < n {
                        energy[k] += f64::from(data[(z * n + y) * n + x].norm_sqr());
                    }
                }
            }
        }
    }
    // Least-squares slope of log E(k) over the inertial range inside [k_min, k_max] = [1, 8].
    let points: Vec<(f64, f64)> = (2..=7).map(|k| ((k as f64).ln(), energy[k].ln())).collect();
    let mx = points.iter().map(|p| p.0).sum::<f64>() / points.len() as f64;
    let my = points.iter().map(|p| p.1).sum::<f64>() / points.len() as f64;
    let slope = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / points.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    eprintln!("turbulence: spectrum slope {slope} (Kolmogorov −5/3)");
    assert!((slope + 5.0 / 3.0).abs() <= 0.3, "slope {slope}");
    // Nothing outside the cutoffs.
    assert!(energy[12] < 1e-6 * energy[3]);
}

#[test]
fn same_seed_same_field_other_seed_other_field() {
    let (a, b, c) = (field(7), field(7), field(8));
    let p = Vec3::new(0.4, 1.1, 2.3);
    assert_eq!(
        a.time_slice(3).collect::<Vec<_>>(),
        b.time_slice(3).collect::<Vec<_>>()
    );
    assert_eq!(a.sample(p, 1.3), b.sample(p, 1.3));
    assert!((a.sample(p, 1.3) - c.sample(p, 1.3)).length() > 1e-3);
}

#[test]
fn primitives_follow_their_formulas() {
    let (gamma, core) = (3.0f32, 0.2f32);
    let vortex = WindPrimitive::Vortex {
        center: Vec3::new(1.0, 0.0, 0.0),
        axis: Vec3::Y * 2.0,
        circulation: gamma,
        core_radius: core,
    };
    for r in [0.05f32, 0.2, 0.5, 2.0] {
        for height in [-1.0f32, 3.0] {
            let p = Vec3::new(1.0 + r, height, 0.0);
            let w = vortex.sample(p, 0.0);
            let expected = gamma / (TAU * r) * (1.0 - (-(r * r) / (core * core)).exp());
            assert!(
                w.dot(Vec3::X).abs() < 1e-6 && w.y.abs() < 1e-6,
                "tangential"
            );
            assert!(
                (w.length() - expected).abs() < 1e-5 * expected.max(1.0),
                "r {r}: {w} vs {expected}"
            );
            assert!(w.z < 0.0, "counter-clockwise about +y");
        }
    }
    assert_eq!(vortex.sample(Vec3::new(1.0, 5.0, 0.0), 0.0), Vec3::ZERO);

    let (flux, soft) = (2.0f32, 0.1f32);
    let source = WindPrimitive::Source {
        center: Vec3::ZERO,
        flux,
        core_radius: soft,
    };
    for p in [Vec3::new(0.3, 0.2, -0.1), Vec3::new(-4.0, 1.0, 2.0)] {
        let w = source.sample(p, 0.0);
        let r = p.length();
        assert!(w.normalize().dot(p.normalize()) > 0.99999, "radial");
        let expected = flux / (4.0 * PI) * r / (r * r + soft * soft).powf(1.5);
        assert!((w.length() - expected).abs() < 1e-5 * expected.max(1e-3));
    }
    let sink = WindPrimitive::Source {
        center: Vec3::ZERO,
        flux: -flux,
        core_radius: soft,
    };
    assert!(sink.sample(Vec3::X, 0.0).x < 0.0);

    let gust = WindPrimitive::Gust {
        direction: Vec3::Z * 3.0,
        speed: 4.0,
        period: 2.0,
        duty: 0.25,
        phase: 0.3,
    };
    let mut on = 0;
    for k in 0..2000 {
        let t = 0.3 + 2.0 * k as f32 / 2000.0;
        let w = gust.sample(Vec3::ZERO, t);
        assert!(
            (gust.sample(Vec3::ONE, t + 2.0) - w).length() < 1e-4,
            "period"
        );
        assert!(w.x == 0.0 && w.y == 0.0 && (0.0..=4.0).contains(&w.z));
        on += usize::from(w.z > 0.0);
    }
    assert!((on as f32 / 2000.0 - 0.25).abs() < 0.01, "duty {on}");
    assert!(
        (gust.sample(Vec3::ZERO, 0.3 + 0.25).z - 4.0).abs() < 1e-3,
        "peak mid-gust"
    );
    assert_eq!(
        WindPrimitive::Uniform { velocity: Vec3::X }.sample(Vec3::ONE, 9.0),
        Vec3::X
    );
}

#[test]
fn field_sums_scales_and_runtime_additions() {
    let mut wind = WindField::new();
    wind.add(WindPrimitive::Uniform { velocity: Vec3::X });
    wind.add_fn(|p: Vec3, t: f32| Vec3::Y * (p.x + t));
    let p = Vec3::new(2.0, 0.0, 0.0);
    assert_eq!(wind.sample(p, 1.0), Vec3::new(1.0, 3.0, 0.0));
    wind.add_runtime(WindPrimitive::Uniform { velocity: Vec3::Z });
    assert_eq!(wind.sample(p, 1.0), Vec3::new(1.0, 3.0, 1.0));
    wind.clear_runtime();
    assert_eq!(wind.sample(p, 1.0), Vec3::new(1.0, 3.0, 0.0));
    let turbulence = Arc::new(field(9));
    wind.set_shared_turbulence(Arc::clone(&turbulence));
    let q = Vec3::new(0.3, 0.7, 1.9);
    assert_eq!(
        wind.sample(q, 2.0),
        wind.sample_large(q, 2.0) + turbulence.sample(q, 2.0)
    );
}

#[cfg(feature = "serde")]
#[test]
fn primitives_and_settings_serialize() {
    let p = WindPrimitive::Gust {
        direction: Vec3::X,
        speed: 1.0,
        period: 2.0,
        duty: 0.5,
        phase: 0.0,
    };
    let json = serde_json::to_string(&p).unwrap();
    assert_eq!(serde_json::from_str::<WindPrimitive>(&json).unwrap(), p);
    let s = TurbulenceSettings::default();
    let json = serde_json::to_string(&s).unwrap();
    assert_eq!(
        serde_json::from_str::<TurbulenceSettings>(&json).unwrap(),
        s
    );
}

#[test]
fn a_front_in_turbulence_stays_valid_and_is_no_longer_a_circle() {
    let plane = Arc::new(Surface::from_mesh(&shapes::grid(50, 50, 2.0)).unwrap());
    let mut wind = WindField::new();
    wind.set_turbulence(Turbulence::new(TurbulenceSettings {
        amplitude: 1.5,
        period: 2.0,
        seed: 11,
        ..Default::default()
    }));
    let mut fire = FireSim::new(
        Arc::clone(&plane),
        FireSimSettings {
            k_wind: 0.5,
            ..Default::default()
        },
    )
    .unwrap();
    fire.set_wind(wind);
    let c = Vec3::new(0.05, 0.0, -0.03);
    fire.ignite(IgnitionSite::Point(c)).unwrap();
    let mut steps = 0;
    while !fire.is_finished() {
        fire.step();
        common::check_front_invariants(&fire, true);
        steps += 1;
        assert!(steps < 20_000);
    }
    assert_eq!(fire.unburnt_reachable(), 0);
    // Compare with the calm circle: arrival = distance.
    let deviation = (0..plane.vertex_count() as u32)
        .map(|v| {
            (fire.arrival_time(v).unwrap() - plane.vertex_position(v).unwrap().distance(c)).abs()
        })
        .fold(0.0f32, f32::max);
    eprintln!("turbulent front: largest deviation from the calm circle {deviation}");
    assert!(
        deviation > 0.1,
        "turbulence left the front a circle ({deviation})"
    );
}

/// `uniform` is the fast path fronts and flames take: it must say "the same everywhere"
/// only when it is, and then be exactly what `sample` gives anywhere.
#[test]
fn a_uniform_wind_says_so_and_matches_every_sample() {
    use mesh_fire::wind::LocalWind;
    let mut wind = WindField::new();
    wind.add(WindPrimitive::Uniform {
        velocity: Vec3::new(0.3, 0.0, 0.1),
    })
    .add(WindPrimitive::Gust {
        direction: Vec3::new(1.0, 0.2, 0.0),
        speed: 2.0,
        period: 3.0,
        duty: 0.4,
        phase: 0.5,
    });
    wind.add_runtime(WindPrimitive::Uniform {
        velocity: Vec3::new(0.0, 0.0, -0.7),
    });
    let to_world = glam::Affine3A::from_scale_rotation_translation(
        Vec3::splat(2.0),
        glam::Quat::from_rotation_y(0.7),
        Vec3::new(1.0, 2.0, 3.0),
    );
    let mut rng = Pcg64::seed_from_u64(5);
    for step in 0..200 {
        let t = step as f32 * 0.037;
        let w = wind.uniform(t).expect("uniform and gusts only");
        let local = LocalWind::new(&wind, to_world, t);
        let lw = local.uniform(t).expect("seen from a surface too");
        for _ in 0..20 {
            let p = Vec3::new(
                rng.random_range(-50.0..50.0),
                rng.random_range(-50.0..50.0),
                rng.random_range(-50.0..50.0),
            );
            assert_eq!(wind.sample(p, t).to_array(), w.to_array());
            assert_eq!(local.sample(p, t).to_array(), lw.to_array());
        }
    }
    // Anything that varies in space is not uniform.
    let mut vortex = WindField::new();
    vortex.add(WindPrimitive::Vortex {
        center: Vec3::ZERO,
        axis: Vec3::Y,
        circulation: 1.0,
        core_radius: 0.5,
    });
    assert_eq!(vortex.uniform(0.0), None);
    let mut closure = WindField::new();
    closure.add_fn(|p: Vec3, _| p);
    assert_eq!(closure.uniform(0.0), None);
    let mut turbulent = WindField::new();
    turbulent.set_turbulence(field(3));
    assert_eq!(turbulent.uniform(0.0), None);
    let mut later = WindField::new();
    later.add_runtime(WindPrimitive::Source {
        center: Vec3::ZERO,
        flux: 1.0,
        core_radius: 0.2,
    });
    assert_eq!(later.uniform(0.0), None);
    let swirl = |p: Vec3, _t: f32| Vec3::new(-p.z, 0.0, p.x);
    assert_eq!(swirl.uniform(0.0), None);
}

/// The turbulence field is the same on every CPU: its FFTs use the scalar planner (the
/// default planner picks AVX, SSE or NEON code at run time, and their last bits differ).
/// The hash of every node of one seeded field is pinned here; a machine that computes
/// another has a different FFT, or a `sin`/`cos`/`powf` that rounds differently.
#[test]
fn the_turbulence_field_of_a_seed_is_pinned_bit_for_bit() {
    let t = field(7);
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for k in 0..t.settings().time_resolution as usize {
        for v in t.time_slice(k) {
            for x in v.to_array() {
                hash = (hash ^ u64::from(x.to_bits())).wrapping_mul(0x0100_0000_01b3);
            }
        }
    }
    println!("turbulence hash {hash:#018x}");
    assert_eq!(hash, PINNED_TURBULENCE_HASH, "{hash:#018x}");
}

const PINNED_TURBULENCE_HASH: u64 = 0x57a7_33bd_e9fd_3931;
