//! A headless game (no window, no renderer: a server, a test, a tool): a torch — an
//! `Igniter` — is carried along a log lying beside a row of crates; the fire it starts
//! spreads, jumps to the crates and burns out. Prints the gameplay events and, every
//! second, each entity's burnt fraction; exits when everything is out (or after a minute of
//! game time).
//!
//! `cargo run --example torch`

use std::time::Duration;

use bevy::app::AppExit;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_mesh_fire::mesh_fire::shapes;
use bevy_mesh_fire::prelude::*;
use bevy_mesh_fire::to_bevy_mesh;

#[derive(Component)]
struct Torch;

fn main() {
    App::new()
        .add_plugins((
            MinimalPlugins,
            AssetPlugin::default(),
            bevy::mesh::MeshPlugin,
            TransformPlugin,
            MeshFirePlugin::default(),
        ))
        // As fast as the machine goes: one 64 Hz fixed tick per update.
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
            1.0 / 64.0,
        )))
        .insert_resource(Wind {
            velocity: Vec3::new(0.0, 0.0, 0.6),
            turbulence: None,
        })
        .add_systems(Startup, setup)
        .add_systems(FixedUpdate, carry_torch.before(FireStepSystems::Igniters))
        .add_systems(Update, report)
        .add_observer(|e: On<FireStarted>, names: Query<&Name>| {
            let by = e
                .igniter
                .and_then(|i| names.get(i).ok())
                .map_or("a flame".to_string(), |n| n.to_string());
            println!(
                "front {} started on {} by {by}",
                e.front_id,
                name(&names, e.entity)
            );
        })
        .add_observer(|e: On<FireJumped>, names: Query<&Name>| {
            println!(
                "fire jumped from {} to {}",
                name(&names, e.from),
                name(&names, e.to)
            );
        })
        .add_observer(|e: On<FullyBurnt>, names: Query<&Name>| {
            println!("{} is ash", name(&names, e.entity));
        })
        .run();
}

fn name(names: &Query<&Name>, e: Entity) -> String {
    names.get(e).map_or(e.to_string(), |n| n.to_string())
}

fn setup(mut commands: Commands, mut meshes: ResMut<Assets<Mesh>>) {
    // A log along x from -1.5 to 1.5 (the mesh runs up y), its top at y = 0.35.
    commands.spawn((
        Name::new("log"),
        Mesh3d(meshes.add(to_bevy_mesh(&shapes::cylinder(48, 24, 0.35, 3.0)))),
        Transform::from_xyz(1.5, 0.0, 0.0)
            .with_rotation(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2)),
        Flammable::default(),
    ));
    // Crates downwind of it, sharing one mesh (and one surface).
    let crate_mesh = meshes.add(to_bevy_mesh(&shapes::cube(8)));
    for k in 0..3 {
        commands.spawn((
            Name::new(format!("crate {k}")),
            Mesh3d(crate_mesh.clone()),
            Transform::from_xyz(-1.0 + k as f32, 0.0, 0.9).with_scale(Vec3::splat(0.8)),
            Flammable::default(),
        ));
    }
    commands.spawn((
        Name::new("torch"),
        Torch,
        Igniter::new(0.15),
        Transform::from_xyz(-1.2, 0.45, 0.0),
    ));
}

/// The torch walks along the log's top for two seconds, then is put out.
fn carry_torch(time: Res<Time>, mut torch: Query<(&mut Transform, &mut Igniter), With<Torch>>) {
    let t = time.elapsed_secs();
    for (mut at, mut igniter) in &mut torch {
        at.translation.x = -1.2 + 1.2 * t.min(2.0);
        igniter.active = t < 2.0;
    }
}

fn report(
    time: Res<Time>,
    mut next: Local<f32>,
    states: Query<(&Name, &FireState)>,
    burning: Query<(), With<Burning>>,
    mut exit: MessageWriter<AppExit>,
) {
    let t = time.elapsed_secs();
    if t < *next {
        return;
    }
    *next = t.floor() + 1.0;
    let mut line: Vec<String> = states
        .iter()
        .map(|(n, s)| format!("{n} {:.0}%", 100.0 * s.burnt_fraction()))
        .collect();
    // (Query order follows archetypes, which change as things start and stop burning.)
    line.sort();
    println!("t = {t:.0} s: {}", line.join(", "));
    if (t > 3.0 && burning.is_empty()) || t > 60.0 {
        exit.write(AppExit::Success);
    }
}
