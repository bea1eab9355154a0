//! The main demo: a hilly meadow, a log, crates and a torus, all flammable. A fire starts
//! on the meadow; click anything to light it there. The "Fire" window is the authoring
//! panel (feature `egui`): time controls, settings and wind sliders, what burns, a brush,
//! statistics and a quick save.
//!
//! Mouse: left click lights the fire, right drag turns the camera, the wheel zooms. Keys:
//! `F` debug fronts, `W` wind on/off, `X` put out fire around the scene centre, `R` relight
//! the meadow, `P` show or hide the panel.
//!
//! `cargo run --release --example showcase [-- path/to/model.glb]`: a model named on the
//! command line stands in the torus's place (see `common/model.rs`).
//!
//! Headless (no window, software rendering is fine): `MESH_FIRE_SCREENSHOT=out.png` renders
//! the scene offscreen, saves a screenshot after `MESH_FIRE_FRAMES` frames (default 240)
//! and exits (`MESH_FIRE_PANEL=0`: without the panel). Flames, smoke and the fire's light
//! come from the plugin's flame renderer (feature `render`, on in `demo`); the meadow's
//! charred ground and embers from its `BurnMaterial`, the props' from vertex colours.

use bevy::picking::mesh_picking::MeshPickingPlugin;
use bevy::prelude::*;
use bevy_mesh_fire::bevy_egui::EguiPlugin;
use bevy_mesh_fire::mesh_fire::shapes;
use bevy_mesh_fire::panel::FirePanelState;
use bevy_mesh_fire::prelude::*;
use bevy_mesh_fire::to_bevy_mesh;

mod common {
    pub mod model;
    pub mod offscreen;
    pub mod orbit;
    pub mod screenshot;
}
use common::model::{self, UserModel};
use common::orbit::{Orbit, orbit_cameras};
use common::screenshot::{self, Shot};

#[derive(Component)]
struct Meadow;

fn main() -> anyhow::Result<()> {
    let model = UserModel::load(1.0)?;
    let mut app = App::new();
    screenshot::add_window_or_offscreen(&mut app, "bevy_mesh_fire", Shot::from_env());
    app.add_plugins((
        MeshPickingPlugin,
        EguiPlugin::default(),
        MeshFirePlugin::default(),
        // (`MESH_FIRE_PANEL=0` starts with the panel hidden: the README's scene picture.)
        MeshFireEguiPlugin {
            open: std::env::var("MESH_FIRE_PANEL").map_or(true, |v| v != "0"),
        },
    ))
    .insert_resource(Wind {
        velocity: Vec3::new(0.8, 0.0, 0.3),
        turbulence: Some(WindTurbulence::default()),
    })
    .insert_resource(ClearColor(Color::srgb(0.55, 0.65, 0.8)))
    .insert_resource(model)
    .add_systems(Startup, setup)
    .add_systems(Update, (keys, orbit_cameras))
    .add_observer(|e: On<FireJumped>| info!("fire jumped from {} to {}", e.from, e.to))
    .add_observer(|e: On<FullyBurnt>| info!("{} is ash", e.entity))
    .run();
    Ok(())
}

fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut burn_materials: ResMut<Assets<BurnMaterial>>,
    mut images: ResMut<Assets<Image>>,
    shot: Option<ResMut<Shot>>,
    model: Res<UserModel>,
) {
    let material = |materials: &mut Assets<StandardMaterial>, c: Color| {
        materials.add(StandardMaterial {
            base_color: c,
            perceptual_roughness: 0.9,
            ..default()
        })
    };
    // A meadow with two hills (fire runs faster uphill with k_slope).
    let meadow = shapes::heightfield(96, 96, 12.0, |x, z| {
        0.9 * (-((x - 2.5).powi(2) + (z + 1.5).powi(2)) / 4.0).exp()
            + 0.6 * (-((x + 3.0).powi(2) + (z - 2.5).powi(2)) / 3.0).exp()
    });
    // The meadow shows its burn with `BurnMaterial` (char and embers in the shader); the
    // props with the vertex-colour path every material has.
    let grass = burn_materials.add(burn_material(StandardMaterial {
        base_color: Color::srgb(0.35, 0.55, 0.2),
        perceptual_roughness: 0.9,
        ..default()
    }));
    let meadow = commands
        .spawn((
            Meadow,
            Name::new("meadow"),
            Mesh3d(meshes.add(to_bevy_mesh(&meadow))),
            MeshMaterial3d(grass),
            Flammable {
                k_slope: Some(0.8),
                burn_time: Some(4.0),
                ..default()
            },
            IgniteOnClick::default(),
        ))
        .id();
    commands.trigger(Ignite {
        entity: meadow,
        at: IgnitionPoint::World(Vec3::new(-3.0, 0.0, -1.5)),
    });
    let wood = material(&mut materials, Color::srgb(0.55, 0.38, 0.2));
    let log = shapes::cylinder(48, 24, 0.35, 3.0);
    commands.spawn((
        Name::new("log"),
        Mesh3d(meshes.add(to_bevy_mesh(&log))),
        MeshMaterial3d(wood.clone()),
        Transform::from_xyz(0.5, 0.4, 0.5)
            .with_rotation(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2)),
        Flammable::default(),
        IgniteOnClick::default(),
    ));
    let crate_mesh = meshes.add(to_bevy_mesh(&shapes::cube(16)));
    for (k, x) in [-1.5f32, 3.5].into_iter().enumerate() {
        commands.spawn((
            Name::new(format!("crate {k}")),
            Mesh3d(crate_mesh.clone()),
            MeshMaterial3d(wood.clone()),
            Transform::from_xyz(x, 0.55, 2.5 - 2.0 * k as f32).with_scale(Vec3::splat(1.1)),
            Flammable::default(),
            IgniteOnClick::default(),
        ));
    }
    // A closed mesh with a hole through it (the inner side is negatively curved), or the
    // user's model.
    let cloth = material(&mut materials, Color::srgb(0.85, 0.8, 0.7));
    match &model.0 {
        Some(mesh) => {
            let at = Vec3::new(-3.5, 0.4, 1.5);
            let model = model::spawn(&mut commands, &mut meshes, cloth, mesh, at);
            commands.entity(model).insert(IgniteOnClick::default());
        }
        None => {
            commands.spawn((
                Name::new("torus"),
                Mesh3d(meshes.add(to_bevy_mesh(&shapes::torus(96, 48, 0.75, 0.3)))),
                MeshMaterial3d(cloth),
                // Lying on the meadow, a little tilted.
                Transform::from_xyz(-3.6, 0.45, 1.6)
                    .with_rotation(Quat::from_rotation_x(0.25) * Quat::from_rotation_z(0.1)),
                Flammable {
                    speed: Some(1.0),
                    ..default()
                },
                IgniteOnClick::default(),
            ));
        }
    }
    commands.spawn((
        DirectionalLight {
            illuminance: 9_000.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(4.0, 8.0, 3.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    let orbit = Orbit::looking(Vec3::new(-7.0, 7.5, 9.0), Vec3::new(0.0, 0.0, 0.5));
    let camera = screenshot::spawn_camera(&mut commands, &mut images, shot, orbit.transform());
    commands.entity(camera).insert(orbit);
}

fn keys(
    input: Res<ButtonInput<KeyCode>>,
    mut gizmos: ResMut<GizmoConfigStore>,
    mut wind: ResMut<Wind>,
    meadow: Query<Entity, With<Meadow>>,
    mut panel: ResMut<FirePanelState>,
    mut commands: Commands,
) {
    if input.just_pressed(KeyCode::KeyP) {
        panel.open ^= true;
    }
    if input.just_pressed(KeyCode::KeyF) {
        gizmos.config_mut::<FireGizmos>().1.draw_fronts ^= true;
    }
    if input.just_pressed(KeyCode::KeyW) {
        wind.velocity = if wind.velocity == Vec3::ZERO {
            Vec3::new(0.8, 0.0, 0.3)
        } else {
            Vec3::ZERO
        };
    }
    if input.just_pressed(KeyCode::KeyX) {
        commands.trigger(Extinguish {
            center: Vec3::ZERO,
            radius: 3.0,
        });
    }
    if input.just_pressed(KeyCode::KeyR) {
        for entity in &meadow {
            commands.trigger(Ignite {
                entity,
                at: IgnitionPoint::World(Vec3::new(-4.0, 0.0, -3.5)),
            });
        }
    }
}
