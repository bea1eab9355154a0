//! Scratch diagnostics (ignored).
use mesh_fire::{FireSim, FireSimSettings, IgnitionSite};

use super::cases;
use super::harness::Site;

#[test]
#[ignore = "diagnostic"]
fn trace_vertex_start() {
    let fam = std::env::var("FAM").unwrap_or("cone".into());
    let site = std::env::var("SITE").unwrap_or("vertex halfway".into());
    for family in cases::families(1, true, 1) {
        if family.case.name != fam {
            continue;
        }
        for (name, sites) in &family.sites {
            if *name != site {
                continue;
            }
            let Site::Vertex(v) = sites[0] else { continue };
            let s = &family.case.surface;
            println!(
                "vertex {v} kind {:?} angle {:?} at {:?}",
                s.vertex_kind(v),
                s.angle_sum(v),
                s.vertex_position(v)
            );
            let settings = FireSimSettings {
                k_wind: 0.0,
                ..FireSimSettings::default()
            };
            let mut fire = FireSim::new(s.clone(), settings).unwrap();
            fire.ignite(IgnitionSite::Vertex(v)).unwrap();
            for step in 0..6 {
                for view in fire.fronts() {
                    let line: Vec<String> = (0..view.positions.len())
                        .map(|i| {
                            format!(
                                "{}{:.2},{:.2},{:.2}",
                                if view.alive[i] { "" } else { "x" },
                                view.positions[i].x,
                                view.positions[i].y,
                                view.positions[i].z
                            )
                        })
                        .collect();
                    println!(
                        "step {step} front {} closed {}: {}",
                        view.front.id,
                        view.front.closed,
                        line.join(" ")
                    );
                }
                fire.step();
            }
        }
    }
}

#[test]
#[ignore = "diagnostic"]
fn fan_directions() {
    let mesh = mesh_fire::shapes::cone(32, 12, 1.0, 1.5);
    let s = mesh_fire::Surface::from_mesh(&mesh).unwrap();
    let v = std::env::var("V")
        .ok()
        .and_then(|x| x.parse().ok())
        .unwrap_or(161u32);
    let p = s.vertex_position(v).unwrap();
    println!("faces around: {:?}", s.vertex_faces(v));
    for k in 0..8 {
        let t = s.tangent_at_vertex_fan(v, k as f32 / 8.0).unwrap();
        let d = s.tangent_direction_3d(&t);
        let mut t2 = t;
        let adv = s.advance(&mut t2, 0.05, None);
        let e = s.position(t2.point).unwrap() - p;
        println!(
            "k {k}: face {} bary {:?} dir3 {:.3?} -> moved {:.3?} ({:?})",
            t.point.face, t.point.bary, d, e, adv.stop
        );
    }
}

#[test]
#[ignore = "diagnostic"]
fn one_case() {
    let fam = std::env::var("FAM").unwrap_or("jittered plane".into());
    let site = std::env::var("SITE").unwrap_or("2 random points".into());
    let scale = std::env::var("MESH_FIRE_SCALE").ok().and_then(|s| s.parse().ok()).unwrap_or(1);
    for family in cases::families(1, true, scale) {
        if family.case.name != fam {
            continue;
        }
        for (name, sites) in &family.sites {
            if *name == site {
                println!("sites {sites:?}");
                let o = family.case.burn(sites, None);
                println!("{o:?}");
            }
        }
    }
}
