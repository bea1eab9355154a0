//! A tiny game on the fire's API, and nothing more: crates and trees stand on a yard.
//! Left-click throws a fireball (a ray cast from the camera, no physics engine) that lights
//! what it hits with `Ignite`; right-click throws water that puts the fire out around the
//! point it hits with `Extinguish`. The HUD counts what burnt to ash from `FullyBurnt`
//! events, and what is `Burning` now. Fire spreads from one prop to the next only through
//! its flames (remote ignition): the yard itself does not burn.
//!
//! `cargo run --release --example gameplay [-- path/to/model.glb]`: a model named on the
//! command line stands beside the crates as one more target (see `common/model.rs`).
//!
//! Headless: `MESH_FIRE_SCREENSHOT=out.png` (see `common/screenshot.rs`) plays a few
//! scripted throws instead of clicks and saves a picture.

use bevy::ecs::system::SystemParam;
use bevy::picking::mesh_picking::ray_cast::{MeshRayCast, MeshRayCastSettings};
use bevy::prelude::*;
use bevy_mesh_fire::bevy_egui::{EguiContexts, EguiPlugin, EguiPrimaryContextPass, egui};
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

/// World units a thrown ball covers per second.
const THROW_SPEED: f32 = 14.0;
/// Radius of fire a splash of water puts out, world units.
const SPLASH_RADIUS: f32 = 0.9;

/// What the HUD shows.
#[derive(Resource, Default)]
struct Score {
    ash: u32,
    fireballs: u32,
    splashes: u32,
}

/// A thrown ball on its way to `target` at `point`: fire or water.
#[derive(Component)]
struct Thrown {
    water: bool,
    target: Entity,
    from: Vec3,
    point: Vec3,
    elapsed: f32,
}

/// The handles thrown balls are drawn with.
#[derive(Resource)]
struct Balls {
    mesh: Handle<Mesh>,
    fire: Handle<StandardMaterial>,
    water: Handle<StandardMaterial>,
}

fn main() -> anyhow::Result<()> {
    let model = UserModel::load(1.0)?;
    let shot = Shot::from_env();
    let mut app = App::new();
    screenshot::add_window_or_offscreen(&mut app, "bevy_mesh_fire: gameplay", shot.clone());
    app.add_plugins((EguiPlugin::default(), MeshFirePlugin::default()))
        .init_resource::<Score>()
        .insert_resource(model)
        .insert_resource(Wind {
            velocity: Vec3::new(0.6, 0.0, 0.0),
            turbulence: Some(WindTurbulence::default()),
        })
        .insert_resource(ClearColor(Color::srgb(0.5, 0.62, 0.78)))
        .add_systems(Startup, setup)
        .add_systems(Update, fly)
        .add_systems(EguiPrimaryContextPass, hud)
        .add_observer(|_: On<FullyBurnt>, mut score: ResMut<Score>| score.ash += 1);
    if shot.is_some() {
        app.add_systems(Update, scripted);
    } else {
        app.add_systems(Update, clicks);
    }
    app.run();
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
    // The yard: not `Flammable`, so only flames carry the fire across it.
    commands.spawn((
        Name::new("yard"),
        Mesh3d(meshes.add(Plane3d::default().mesh().size(14.0, 10.0))),
        MeshMaterial3d(matte(Color::srgb(0.45, 0.42, 0.35))),
    ));
    let wood = matte(Color::srgb(0.6, 0.42, 0.22));
    let crate_mesh = meshes.add(to_bevy_mesh(&shapes::cube(12)));
    for k in 0..4 {
        commands.spawn((
            Name::new(format!("crate {k}")),
            Mesh3d(crate_mesh.clone()),
            MeshMaterial3d(wood.clone()),
            Transform::from_xyz(-3.3 + 1.6 * k as f32, 0.45, 1.5).with_scale(Vec3::splat(0.9)),
            Flammable::default(),
        ));
    }
    let (bark, leaves) = (
        matte(Color::srgb(0.4, 0.28, 0.18)),
        matte(Color::srgb(0.25, 0.5, 0.2)),
    );
    let trunk = meshes.add(to_bevy_mesh(&shapes::cylinder(24, 12, 0.18, 1.4)));
    let crown = meshes.add(to_bevy_mesh(&shapes::icosphere(3)));
    for k in 0..3 {
        let x = -2.5 + 2.5 * k as f32;
        commands.spawn((
            Name::new(format!("trunk {k}")),
            Mesh3d(trunk.clone()),
            MeshMaterial3d(bark.clone()),
            Transform::from_xyz(x, 0.0, -1.5),
            Flammable::default(),
        ));
        commands.spawn((
            Name::new(format!("crown {k}")),
            Mesh3d(crown.clone()),
            MeshMaterial3d(leaves.clone()),
            Transform::from_xyz(x, 1.9, -1.5).with_scale(Vec3::splat(0.75)),
            // Leaves burn fast and briefly.
            Flammable {
                speed: Some(1.2),
                burn_time: Some(2.0),
                ..default()
            },
        ));
    }
    if let Some(mesh) = &model.0 {
        model::spawn(
            &mut commands,
            &mut meshes,
            wood.clone(),
            mesh,
            Vec3::new(3.5, 0.0, 1.5),
        );
    }
    commands.insert_resource(Balls {
        mesh: meshes.add(Sphere::new(0.12)),
        fire: materials.add(StandardMaterial {
            base_color: Color::srgb(1.0, 0.5, 0.1),
            emissive: LinearRgba::rgb(8.0, 2.5, 0.4),
            ..default()
        }),
        water: materials.add(StandardMaterial {
            base_color: Color::srgba(0.3, 0.55, 1.0, 0.8),
            alpha_mode: AlphaMode::Blend,
            ..default()
        }),
    });
    commands.spawn((
        DirectionalLight {
            illuminance: 8_000.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(3.0, 8.0, 4.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    let camera = Transform::from_xyz(0.0, 4.5, 8.5).looking_at(Vec3::new(0.0, 0.8, 0.0), Vec3::Y);
    screenshot::spawn_camera(&mut commands, &mut images, shot, camera);
}

/// What throwing a ball needs: a ray cast against flammable meshes, and the balls' look.
#[derive(SystemParam)]
struct Thrower<'w, 's> {
    commands: Commands<'w, 's>,
    ray_cast: MeshRayCast<'w, 's>,
    flammable: Query<'w, 's, (), With<Flammable>>,
    balls: Res<'w, Balls>,
    score: ResMut<'w, Score>,
}

impl Thrower<'_, '_> {
    /// Throws a ball along `ray` at the first flammable thing it hits, if any.
    fn throw(&mut self, ray: Ray3d, water: bool) {
        let flammable = &self.flammable;
        let only_flammable = |e| flammable.contains(e);
        let settings = MeshRayCastSettings::default().with_filter(&only_flammable);
        let Some(&(target, ref hit)) = self.ray_cast.cast_ray(ray, &settings).first() else {
            return;
        };
        let from = ray.origin + *ray.direction * 0.5;
        let balls = &self.balls;
        self.commands.spawn((
            Thrown {
                water,
                target,
                from,
                point: hit.point,
                elapsed: 0.0,
            },
            Mesh3d(balls.mesh.clone()),
            MeshMaterial3d(if water { &balls.water } else { &balls.fire }.clone()),
            Transform::from_translation(from),
        ));
        if water {
            self.score.splashes += 1;
        } else {
            self.score.fireballs += 1;
        }
    }
}

/// Left click: fire; right click: water.
fn clicks(
    buttons: Res<ButtonInput<MouseButton>>,
    windows: Query<&Window>,
    cameras: Query<(&Camera, &GlobalTransform)>,
    mut thrower: Thrower,
) {
    let water = buttons.just_pressed(MouseButton::Right);
    if !water && !buttons.just_pressed(MouseButton::Left) {
        return;
    }
    let (Ok(window), Ok((camera, at))) = (windows.single(), cameras.single()) else {
        return;
    };
    if let Some(ray) = window
        .cursor_position()
        .and_then(|cursor| camera.viewport_to_world(at, cursor).ok())
    {
        thrower.throw(ray, water);
    }
}

/// Screenshot mode: a fireball at a crate and one at a tree's crown, then water on the
/// crate.
fn scripted(
    mut frame: Local<u32>,
    cameras: Query<&GlobalTransform, With<Camera>>,
    mut thrower: Thrower,
) {
    *frame += 1;
    let (aim, water) = match *frame {
        5 => (Vec3::new(-3.3, 0.6, 1.5), false),
        10 => (Vec3::new(2.5, 1.9, -1.5), false),
        70 => (Vec3::new(-3.3, 0.6, 1.5), true),
        _ => return,
    };
    let Ok(camera) = cameras.single() else {
        return;
    };
    if let Ok(direction) = Dir3::new(aim - camera.translation()) {
        thrower.throw(Ray3d::new(camera.translation(), direction), water);
    }
}

/// Moves thrown balls along a low arc; on arrival fire lights the target there, water puts
/// fire out around the point.
fn fly(
    mut commands: Commands,
    time: Res<Time>,
    mut balls: Query<(Entity, &mut Thrown, &mut Transform)>,
) {
    for (entity, mut ball, mut transform) in &mut balls {
        ball.elapsed += time.delta_secs();
        let length = ball.from.distance(ball.point).max(1e-3);
        let s = (ball.elapsed * THROW_SPEED / length).min(1.0);
        let arc = Vec3::Y * (0.15 * length * 4.0 * s * (1.0 - s));
        transform.translation = ball.from.lerp(ball.point, s) + arc;
        if s < 1.0 {
            continue;
        }
        if ball.water {
            commands.trigger(Extinguish {
                center: ball.point,
                radius: SPLASH_RADIUS,
            });
        } else {
            commands.trigger(Ignite {
                entity: ball.target,
                at: IgnitionPoint::World(ball.point),
            });
        }
        commands.entity(entity).despawn();
    }
}

fn hud(
    mut contexts: EguiContexts,
    score: Res<Score>,
    burning: Query<(), With<Burning>>,
    props: Query<(), With<Flammable>>,
) -> Result {
    egui::Area::new(egui::Id::new("hud"))
        .anchor(egui::Align2::LEFT_TOP, [12.0, 12.0])
        .show(contexts.ctx_mut()?, |ui| {
            egui::Frame::new()
                .fill(egui::Color32::from_black_alpha(170))
                .inner_margin(egui::Margin::same(10))
                .corner_radius(6)
                .show(ui, |ui| {
                    let white = egui::Color32::WHITE;
                    let ash = format!("ash {} / {}", score.ash, props.iter().count());
                    ui.label(egui::RichText::new(ash).heading().color(white));
                    let burning = format!("burning now {}", burning.iter().count());
                    ui.label(egui::RichText::new(burning).color(white));
                    ui.label(format!(
                        "fireballs {}  ·  water {}",
                        score.fireballs, score.splashes
                    ));
                    ui.label("left click: fireball · right click: water");
                });
        });
    Ok(())
}
