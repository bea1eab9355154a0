//! Remote ignition (paper §4.3): hot flame particles that touch another part of a surface,
//! or another flammable entity, start a new front there. A rug is lit; a shelf hangs low
//! (a hand's breadth) above it and catches from the flames rising under it. Beside it two posts stand a
//! hand's width apart; one is lit at its foot and the fire jumps to the other. The first
//! jump between two entities is logged (`FireJumped`: every front flames light on another
//! entity raises one), and so is the count of fronts flames lit (`FireStarted::remote`).
//!
//! `cargo run --release --example remote_ignition [-- path/to/model.glb]`: a model named on
//! the command line stands in for the second post (see `common/model.rs`).
//!
//! Headless: `MESH_FIRE_SCREENSHOT=out.png` (see `common/screenshot.rs`) saves a picture.

use bevy::prelude::*;
use bevy_mesh_fire::mesh_fire::shapes;
use bevy_mesh_fire::prelude::*;
use bevy_mesh_fire::to_bevy_mesh;

mod common {
    pub mod model;
    pub mod offscreen;
    pub mod screenshot;
}
use common::model::{self, UserModel};
use common::screenshot::{self, Shot};

fn main() -> anyhow::Result<()> {
    let model = UserModel::load(0.8)?;
    let mut app = App::new();
    screenshot::add_window_or_offscreen(
        &mut app,
        "bevy_mesh_fire: remote ignition",
        Shot::from_env(),
    );
    app.add_plugins(MeshFirePlugin::default())
        .insert_resource(ClearColor(Color::srgb(0.12, 0.13, 0.16)))
        .insert_resource(model)
        .add_systems(Startup, setup)
        .add_observer(
            |e: On<FireJumped>, names: Query<&Name>, mut seen: Local<Vec<(Entity, Entity)>>| {
                if seen.contains(&(e.from, e.to)) {
                    return;
                }
                seen.push((e.from, e.to));
                let name = |e| names.get(e).map_or("?".into(), |n: &Name| n.to_string());
                info!("fire jumped from {} to {}", name(e.from), name(e.to));
            },
        )
        .add_observer(|e: On<FireStarted>, mut remote: Local<u32>| {
            if e.remote {
                *remote += 1;
                if remote.is_power_of_two() {
                    info!("flames have lit {} fronts", *remote);
                }
            }
        })
        .run();
    Ok(())
}

fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut images: ResMut<Assets<Image>>,
    shot: Option<ResMut<Shot>>,
    model: Res<UserModel>,
) {
    let mut matte = |c: Color| {
        materials.add(StandardMaterial {
            base_color: c,
            perceptual_roughness: 0.9,
            ..default()
        })
    };
    // The ground does not burn; the rug on it does.
    commands.spawn((
        Name::new("ground"),
        Mesh3d(meshes.add(Plane3d::default().mesh().size(10.0, 8.0))),
        MeshMaterial3d(matte(Color::srgb(0.3, 0.3, 0.32))),
    ));
    let rug = commands
        .spawn((
            Name::new("rug"),
            Mesh3d(meshes.add(to_bevy_mesh(&shapes::grid(30, 30, 3.0)))),
            MeshMaterial3d(matte(Color::srgb(0.6, 0.35, 0.25))),
            Transform::from_xyz(-1.0, 0.01, 0.0),
            Flammable {
                speed: Some(0.8),
                burn_time: Some(1.5),
                ..default()
            },
            // A thin rug: fewer flames per burning vertex than wood.
            FlameEmitter {
                density: Some(2.0),
                ..default()
            },
        ))
        .id();
    commands.trigger(Ignite {
        entity: rug,
        at: IgnitionPoint::World(Vec3::new(-2.3, 0.01, 0.0)),
    });
    // The shelf: a thin board whose underside is 0.25 above the rug, over where the fire
    // will pass: the rug's flames are still hot enough to light it there.
    commands.spawn((
        Name::new("shelf"),
        Mesh3d(meshes.add(to_bevy_mesh(&shapes::cube(16)))),
        MeshMaterial3d(matte(Color::srgb(0.75, 0.6, 0.4))),
        Transform::from_xyz(-0.8, 0.28, 0.0).with_scale(Vec3::new(1.4, 0.06, 1.0)),
        Flammable::default(),
    ));
    // Two posts 0.12 apart: the first lit at its foot, the second catches from its flames.
    let post = meshes.add(to_bevy_mesh(&shapes::cylinder(24, 16, 0.15, 1.6)));
    let bark = matte(Color::srgb(0.55, 0.4, 0.25));
    for (k, x) in [1.3f32, 1.72].into_iter().enumerate() {
        if k == 1
            && let Some(mesh) = &model.0
        {
            // Its base's centre 0.12 from the first post's side, plus half its size.
            let at = Vec3::new(1.3 + 0.15 + 0.12 + 0.4, 0.0, 0.0);
            model::spawn(&mut commands, &mut meshes, bark.clone(), mesh, at);
            continue;
        }
        let id = commands
            .spawn((
                Name::new(format!("post {k}")),
                Mesh3d(post.clone()),
                MeshMaterial3d(bark.clone()),
                Transform::from_xyz(x, 0.0, 0.0),
                Flammable::default(),
            ))
            .id();
        if k == 0 {
            commands.trigger(Ignite {
                entity: id,
                at: IgnitionPoint::World(Vec3::new(x - 0.15, 0.05, 0.0)),
            });
        }
    }
    commands.spawn((
        DirectionalLight {
            illuminance: 2_500.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(-2.0, 6.0, 4.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    let camera = Transform::from_xyz(-0.5, 2.4, 5.0).looking_at(Vec3::new(0.0, 0.5, 0.0), Vec3::Y);
    screenshot::spawn_camera(&mut commands, &mut images, shot, camera);
}
