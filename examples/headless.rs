//! Burn a mesh with no window and no GPU (a server, a bake, a test): a Bevy app of
//! `MinimalPlugins` and the fire plugin lights a mesh at its lowest point and runs fixed
//! ticks as fast as the machine goes until the fire is out, with a progress bar on stderr
//! (on a terminal only), then prints what happened: game and wall time, the cost of a
//! tick, the burnt fraction, fronts and flames.
//!
//! `cargo run --release --example headless [-- path/to/model.glb]`: the mesh is a sphere
//! with fingers (thin parts the fire must climb), or the model named (OBJ, glTF/GLB, PLY;
//! see `common/model.rs`), scaled to 2 m.

use std::time::{Duration, Instant};

use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_mesh_fire::mesh_fire::shapes;
use bevy_mesh_fire::prelude::*;
use bevy_mesh_fire::to_bevy_mesh;
use mesh_fire_cli::progress::Progress;

mod common {
    pub mod model;
}

/// Game seconds after which the run stops even if something still burns.
const MAX_GAME_SECONDS: f32 = 120.0;

fn main() -> anyhow::Result<()> {
    let mesh = match common::model::from_args(2.0)? {
        Some(mesh) => mesh,
        None => {
            let fingers = [
                (Vec3::new(1.0, 0.2, 0.0), 1.1, 0.12),
                (Vec3::new(-0.3, 0.9, 0.3), 0.9, 0.1),
                (Vec3::new(0.1, -0.2, -1.0), 1.2, 0.14),
            ];
            shapes::sphere_with_fingers(4, &fingers)
        }
    };
    let lowest = mesh
        .positions
        .iter()
        .copied()
        .min_by(|a, b| a.y.total_cmp(&b.y))
        .unwrap_or(Vec3::ZERO);

    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin::default(),
        bevy::mesh::MeshPlugin,
        TransformPlugin,
        MeshFirePlugin::default(),
    ))
    // One 64 Hz fixed tick per update, as fast as the machine goes.
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
        1.0 / 64.0,
    )));
    let handle = app
        .world_mut()
        .resource_mut::<Assets<Mesh>>()
        .add(to_bevy_mesh(&mesh));
    let entity = app
        .world_mut()
        .spawn((Name::new("mesh"), Mesh3d(handle), Flammable::default()))
        .id();
    app.world_mut().trigger(Ignite {
        entity,
        at: IgnitionPoint::World(lowest),
    });

    let mut progress = Progress::stderr(false);
    let mut ticks_ms = Vec::new();
    // (The updates until the surface is built are reported apart: the build is not a tick.)
    let (mut build_ms, mut built) = (0.0, false);
    let mut peak_particles = 0;
    let started = Instant::now();
    loop {
        let tick = Instant::now();
        app.update();
        let ms = tick.elapsed().as_secs_f64() * 1e3;
        let world = app.world_mut();
        let game_time = world.resource::<Time<Fire>>().elapsed_secs();
        let state = world.get::<FireState>(entity).cloned();
        let burning = world.get::<Burning>(entity).is_some();
        let Some(state) = state else { break };
        match state.status() {
            SurfaceStatus::Failed(why) => anyhow::bail!("the mesh cannot burn: {why}"),
            SurfaceStatus::Ready if built => ticks_ms.push(ms),
            SurfaceStatus::Ready => (built, build_ms) = (true, build_ms + ms),
            _ => build_ms += ms,
        }
        peak_particles = peak_particles.max(state.live_particles());
        let burnt = state.burnt_fraction();
        progress.update(Some(burnt), || {
            format!(
                "burnt  {game_time:5.1} s  {} samples  {} particles",
                state.live_samples(),
                state.live_particles()
            )
        });
        let lit = state.front_count() > 0;
        if (lit && !burning && game_time > 1.0) || game_time > MAX_GAME_SECONDS {
            progress.finish();
            println!("surface built  in {build_ms:.0} ms");
            report(
                &state,
                game_time,
                started.elapsed(),
                &mut ticks_ms,
                peak_particles,
            );
            return Ok(());
        }
    }
    anyhow::bail!("the flammable entity went away")
}

fn report(state: &FireState, game: f32, wall: Duration, ticks_ms: &mut [f64], particles: u32) {
    if ticks_ms.is_empty() {
        return;
    }
    ticks_ms.sort_by(f64::total_cmp);
    let at = |q: f64| ticks_ms[((ticks_ms.len() - 1) as f64 * q).round() as usize];
    let mean = ticks_ms.iter().sum::<f64>() / ticks_ms.len() as f64;
    println!(
        "game time      {game:.2} s in {:.2} s of wall time",
        wall.as_secs_f64()
    );
    println!(
        "updates        {} (ms: mean {mean:.2}, median {:.2}, p99 {:.2}, worst {:.2})",
        ticks_ms.len(),
        at(0.5),
        at(0.99),
        at(1.0)
    );
    println!(
        "burnt          {:.1}% of the area",
        100.0 * state.burnt_fraction()
    );
    println!("fronts         {} started", state.front_count());
    println!("flames         {particles} particles at most");
}
