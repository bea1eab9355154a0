//! Render test (feature `demo`): a flammable plane seen from above, rendered offscreen
//! before and after it is lit, and once more after its flame emitter turned blue, pixels
//! read back. Needs a Vulkan adapter (in CI the software
//! driver, lavapipe); without one the test prints SKIPPED and checks nothing (and fails
//! when `CI` is set: CI installs the driver first).
//!
//! `cargo test --test render -- --nocapture`; the pictures are saved as
//! `render-before.png`, `render-after.png` and `render-blue.png` under the target dir's test scratch folder.

use bevy::prelude::*;
use bevy_mesh_fire::mesh_fire::shapes;
use bevy_mesh_fire::prelude::*;
use bevy_mesh_fire::to_bevy_mesh;

#[path = "../examples/common/offscreen.rs"]
mod offscreen;
#[path = "common/pixels.rs"]
mod pixels;

use pixels::{Shots, mean_luma};

const W: u32 = 240;
const H: u32 = 180;
/// The orthographic view covers this many metres across (x) and down (z).
const VIEW: (f32, f32) = (8.0, 6.0);
const SHOT_BEFORE: u32 = 6;
const IGNITE_AT: u32 = 8;
const SHOT_AFTER: u32 = 80;
/// The ground's flames turn blue here; by the last shot the orange ones (2.5 s) are gone.
const TURN_BLUE_AT: u32 = 82;
const SHOT_BLUE: u32 = 260;

#[derive(Resource)]
struct Target(Handle<Image>);

#[derive(Component)]
struct Ground;

fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut images: ResMut<Assets<Image>>,
) {
    let plane = shapes::heightfield(64, 48, 8.0, |_, _| 0.0);
    commands.spawn((
        Ground,
        Mesh3d(meshes.add(to_bevy_mesh(&plane))),
        MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::srgb(0.55, 0.55, 0.55),
            perceptual_roughness: 1.0,
            ..default()
        })),
        Flammable {
            burn_time: Some(30.0),
            ..default()
        },
    ));
    commands.spawn((
        DirectionalLight {
            illuminance: 1_500.0,
            ..default()
        },
        Transform::from_xyz(1.0, 8.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    let target = offscreen::render_target(&mut images, W, H);
    commands.spawn((
        pixels::top_down_camera(&target, VIEW),
        // Soft billboard edges against the ground read the depth prepass.
        bevy::core_pipeline::prepass::DepthPrepass,
    ));
    commands.insert_resource(Target(target));
}

fn script(
    mut commands: Commands,
    mut frame: Local<u32>,
    target: Res<Target>,
    shots: Res<Shots>,
    mut ground: Query<(Entity, &mut FlameEmitter), With<Ground>>,
) {
    *frame += 1;
    let shoot = |commands: &mut Commands, name: &str, last: bool| {
        let path = format!("{}/render-{name}.png", env!("CARGO_TARGET_TMPDIR"));
        pixels::shoot(commands, &target.0, &shots, path, last);
    };
    match *frame {
        SHOT_BEFORE => shoot(&mut commands, "before", false),
        IGNITE_AT => {
            if let Ok((ground, _)) = ground.single() {
                commands.trigger(Ignite {
                    entity: ground,
                    at: IgnitionPoint::World(Vec3::ZERO),
                });
            }
        }
        SHOT_AFTER => shoot(&mut commands, "after", false),
        TURN_BLUE_AT => {
            if let Ok((_, mut emitter)) = ground.single_mut() {
                *emitter = FlameEmitter {
                    // (Gas flames are small: thicker, so they cover the burn as wood's do.)
                    density: Some(12.0),
                    ..FlameEmitter::gas()
                };
            }
        }
        SHOT_BLUE => shoot(&mut commands, "blue", true),
        _ => {}
    }
}

/// The pixels whose ground point lies between `r0` and `r1` metres from the origin.
fn ring(r0: f32, r1: f32) -> Vec<usize> {
    pixels::ring(W, H, VIEW, r0, r1)
}

/// Bright, saturated orange-to-yellow: what flames look like and grey ground never does.
fn fire_coloured(p: &[u8]) -> bool {
    let (r, g, b) = (i32::from(p[0]), i32::from(p[1]), i32::from(p[2]));
    r > 150 && r > g && g > b && r - b > 90
}

/// Bright blue: the blue flames (and their light), never grey ground or orange fire.
fn blue_coloured(p: &[u8]) -> bool {
    let (r, b) = (i32::from(p[0]), i32::from(p[2]));
    b > 150 && b - r > 60
}

#[test]
fn flames_glow_over_the_fire_the_ground_chars_and_the_fire_lights_its_surroundings() {
    if pixels::skip_without_vulkan() {
        return;
    }
    let shots = Shots::default();
    let mut app = App::new();
    offscreen::add_offscreen_plugins(&mut app);
    app.insert_resource(GlobalAmbientLight::NONE)
        .insert_resource(ClearColor(Color::BLACK))
        .insert_resource(shots.clone())
        .add_plugins(MeshFirePlugin::default())
        .insert_resource({
            let mut settings = FireSettings::default();
            settings.fronts.speed = 1.0;
            settings
        })
        .add_systems(Startup, setup)
        .add_systems(Update, script)
        .run();
    let shots = shots.0.lock().unwrap();
    assert_eq!(shots.len(), 3, "every screenshot taken");
    let (before, after, blue) = (&shots[0], &shots[1], &shots[2]);
    let fire = |img: &[u8]| img.chunks(4).filter(|p| fire_coloured(p)).count();
    let (fire_before, fire_after) = (fire(before), fire(after));
    println!("fire-coloured pixels: before {fire_before}, after {fire_after}");
    assert_eq!(fire_before, 0, "fire before ignition");
    // At speed 1 for ~1.1 s the burn is about 1 m across: flames over it.
    let burning = ring(0.0, 0.9);
    let over_fire = burning
        .iter()
        .filter(|&&k| fire_coloured(&after[4 * k..4 * k + 4]))
        .count();
    assert!(
        over_fire * 10 > burning.len(),
        "fire-coloured pixels over the burn: {over_fire} of {}",
        burning.len()
    );
    // Ground far from the fire keeps its colour (the corners, beyond the lights' range).
    let far: Vec<usize> = (0..(W * H) as usize)
        .filter(|&k| {
            let (px, py) = (k as u32 % W, k as u32 / W);
            !(12..W - 12).contains(&px) && !(12..H - 12).contains(&py)
        })
        .collect();
    let (far_before, far_after) = (mean_luma(before, &far), mean_luma(after, &far));
    println!("far ground luma: before {far_before:.1}, after {far_after:.1}");
    assert!((far_before - far_after).abs() < 4.0, "far ground changed");
    // The fire's light brightens the unburnt ground around it.
    let around = ring(1.5, 2.3);
    let (around_before, around_after) = (mean_luma(before, &around), mean_luma(after, &around));
    println!("ground 1.5-2.3 m from the fire: before {around_before:.1}, after {around_after:.1}");
    assert!(
        around_after > around_before + 5.0,
        "the fire does not light the ground beside it"
    );
    // Each particle is drawn through its emitter's colours: once the emitter is blue (and
    // the orange flames have died), the fire is blue.
    let count = |img: &[u8], f: fn(&[u8]) -> bool| img.chunks(4).filter(|p| f(p)).count();
    let (blue_px, orange_px) = (count(blue, blue_coloured), count(blue, fire_coloured));
    let blue_over_fire = burning
        .iter()
        .filter(|&&k| blue_coloured(&blue[4 * k..4 * k + 4]))
        .count();
    println!(
        "blue emitter: {blue_px} blue pixels ({blue_over_fire} of {} over the first burn), \
         {orange_px} fire-coloured (before it: {} blue)",
        burning.len(),
        count(after, blue_coloured)
    );
    assert_eq!(
        count(after, blue_coloured),
        0,
        "blue before the emitter turned blue"
    );
    assert!(
        blue_over_fire * 10 > burning.len(),
        "too few blue pixels over the burn"
    );
    assert!(orange_px * 10 < blue_px, "orange flames left: {orange_px}");
}
