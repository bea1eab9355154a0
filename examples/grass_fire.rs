//! A grass fire on hilly ground (the paper's figure 10): three fires lit upwind spread with
//! the wind, run faster uphill and slower down (`k_slope`), and merge into one front. A
//! stream across the field carries no fuel (`Fuel::Function`), so the fire stops there
//! unless its flames carry it over. Click the grass to light it; `W` turns the wind
//! round by 90°. Right drag turns the camera, the wheel zooms.
//!
//! `cargo run --release --example grass_fire [-- path/to/model.glb]`: a model named on the
//! command line stands in the field, in the fire's way (see `common/model.rs`).
//!
//! Headless: `MESH_FIRE_SCREENSHOT=out.png` (see `common/screenshot.rs`) saves a picture.

use bevy::picking::mesh_picking::MeshPickingPlugin;
use bevy::prelude::*;
use bevy_mesh_fire::mesh_fire::shapes;
use bevy_mesh_fire::prelude::*;
use bevy_mesh_fire::{FuelFn, to_bevy_mesh};

mod common {
    pub mod model;
    pub mod offscreen;
    pub mod orbit;
    pub mod screenshot;
}
use common::model::{self, UserModel};
use common::orbit::{Orbit, orbit_cameras};
use common::screenshot::{self, Shot};

/// The field's side, world units.
const SIZE: f32 = 16.0;

/// The ground's height: two hills and a shallow valley.
fn height(x: f32, z: f32) -> f32 {
    let hill =
        |cx: f32, cz: f32, h: f32, r2: f32| h * (-((x - cx).powi(2) + (z - cz).powi(2)) / r2).exp();
    hill(1.5, -2.0, 1.6, 6.0) + hill(-3.5, 3.0, 1.0, 4.0) - 0.3 * (-(z - 4.5).powi(2) / 2.0).exp()
}

/// Where the stream runs: a band along `z ≈ 4.5` bending with `x`.
fn in_stream(x: f32, z: f32) -> bool {
    (z - 4.5 - 0.6 * (x * 0.5).sin()).abs() < 0.35
}

fn main() -> anyhow::Result<()> {
    let model = UserModel::load(1.5)?;
    let mut app = App::new();
    screenshot::add_window_or_offscreen(&mut app, "bevy_mesh_fire: grass fire", Shot::from_env());
    app.add_plugins((MeshPickingPlugin, MeshFirePlugin::default()))
        .insert_resource(Wind {
            velocity: Vec3::new(1.0, 0.0, 0.5),
            turbulence: Some(WindTurbulence::default()),
        })
        .insert_resource(ClearColor(Color::srgb(0.6, 0.7, 0.85)))
        .insert_resource(model)
        .add_systems(Startup, setup)
        .add_systems(Update, (turn_wind, orbit_cameras))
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
    let field = shapes::heightfield(120, 120, SIZE, height);
    // Dry grass, the stream darker: vertex colours, which the fire chars.
    let colors: Vec<[f32; 4]> = field
        .positions
        .iter()
        .map(|p| {
            if in_stream(p.x, p.z) {
                [0.15, 0.3, 0.45, 1.0]
            } else {
                [0.5, 0.52, 0.22, 1.0]
            }
        })
        .collect();
    let field = to_bevy_mesh(&field).with_inserted_attribute(Mesh::ATTRIBUTE_COLOR, colors);
    let field = commands
        .spawn((
            Name::new("field"),
            Mesh3d(meshes.add(field)),
            MeshMaterial3d(materials.add(StandardMaterial {
                perceptual_roughness: 0.95,
                ..default()
            })),
            Flammable {
                speed: Some(1.2),
                k_slope: Some(0.9),
                k_wind: Some(0.5),
                // Grass burns out fast: a narrow burning band, char behind it.
                burn_time: Some(1.2),
                fuel: Fuel::Function(FuelFn::new(|p| if in_stream(p.x, p.z) { 0.0 } else { 1.0 })),
                ..default()
            },
            // Low, short-lived flames.
            FlameEmitter {
                lifetime: Some(0.5),
                size: Some(0.1),
                ..default()
            },
            IgniteOnClick::default(),
        ))
        .id();
    for (x, z) in [(-6.0, -5.0), (-6.5, 0.5), (-5.0, 5.5)] {
        commands.trigger(Ignite {
            entity: field,
            at: IgnitionPoint::World(Vec3::new(x, height(x, z), z)),
        });
    }
    if let Some(mesh) = &model.0 {
        let straw = materials.add(Color::srgb(0.8, 0.7, 0.45));
        let at = Vec3::new(2.5, height(2.5, 2.0), 2.0);
        let model = model::spawn(&mut commands, &mut meshes, straw, mesh, at);
        commands.entity(model).insert(IgniteOnClick::default());
    }
    commands.spawn((
        DirectionalLight {
            illuminance: 8_000.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(-4.0, 10.0, 6.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    let orbit = Orbit::looking(Vec3::new(-4.0, 16.5, 19.0), Vec3::new(0.5, 0.0, 1.0));
    let camera = screenshot::spawn_camera(&mut commands, &mut images, shot, orbit.transform());
    commands.entity(camera).insert(orbit);
}

/// `W`: the wind turns a quarter round.
fn turn_wind(input: Res<ButtonInput<KeyCode>>, mut wind: ResMut<Wind>) {
    if input.just_pressed(KeyCode::KeyW) {
        wind.velocity = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2) * wind.velocity;
    }
}
