//! Render test of the burnt-surface material (feature `demo`): a flammable plane drawn with
//! `BurnMaterial`, seen from above offscreen before and after it is lit (no flames, so the
//! ground itself is seen), pixels read back: once with the front steps in the fire
//! schedule, once with them in the background. Needs a Vulkan adapter (in CI lavapipe);
//! without one it prints SKIPPED and checks nothing (and fails when `CI` is set).
//!
//! `cargo test --test burn_material -- --nocapture`; the pictures are saved as
//! `burn-material-{inline,background}-{before,after}.png` under the target dir's test
//! scratch folder.

use std::sync::{Arc, Mutex};

use bevy::prelude::*;
use bevy_mesh_fire::mesh_fire::shapes;
use bevy_mesh_fire::prelude::*;
use bevy_mesh_fire::render::{BurnMaterial, burn_material};
use bevy_mesh_fire::to_bevy_mesh;

#[path = "../examples/common/offscreen.rs"]
mod offscreen;
#[path = "common/pixels.rs"]
mod pixels;

use pixels::{Shots, mean_luma};

const W: u32 = 160;
const H: u32 = 120;
/// The orthographic view covers this many metres across (x) and down (z).
const VIEW: (f32, f32) = (8.0, 6.0);
const SHOT_BEFORE: u32 = 6;
const IGNITE_AT: u32 = 8;
const SHOT_AFTER: u32 = 90;

/// At the last shot: whether the ground still draws the game's mesh, whether that mesh
/// has vertex colours, and whether both entities still share the game's material.
#[derive(Resource, Clone, Default)]
struct MeshSeen(Arc<Mutex<Option<(bool, bool, bool)>>>);

#[derive(Resource)]
struct Target(Handle<Image>);

/// The run's name, in its pictures' names.
#[derive(Resource)]
struct ShotPrefix(String);

#[derive(Component)]
struct Ground;

/// The game's mesh and material, to check they are left as they were.
#[derive(Resource)]
struct GameMesh(Handle<Mesh>, Handle<BurnMaterial>);

fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<BurnMaterial>>,
    mut images: ResMut<Assets<Image>>,
) {
    // (7,081 vertices: more than the burn buffer first holds, so lighting it makes the
    // buffer again, and the material must bind the new one.)
    let plane = shapes::heightfield(96, 72, 8.0, |_, _| 0.0);
    let mesh = meshes.add(to_bevy_mesh(&plane));
    let material = materials.add(burn_material(StandardMaterial {
        base_color: Color::srgb(0.55, 0.55, 0.55),
        perceptual_roughness: 1.0,
        ..default()
    }));
    commands.insert_resource(GameMesh(mesh.clone(), material.clone()));
    commands.spawn((
        Ground,
        Mesh3d(mesh),
        MeshMaterial3d(material.clone()),
        Flammable {
            // (Short: a glowing band at the front, charred ground behind it.)
            burn_time: Some(0.4),
            ..default()
        },
    ));
    // A second flammable entity with the same material, never lit, in a far corner: it
    // must stay unburnt while the ground burns (its own slot of the burn, or none).
    commands.spawn((
        Mesh3d(meshes.add(to_bevy_mesh(&shapes::heightfield(8, 8, 1.5, |_, _| 0.0)))),
        MeshMaterial3d(material),
        Transform::from_xyz(3.0, 0.02, 2.0),
        Flammable::default(),
    ));
    commands.spawn((
        DirectionalLight {
            illuminance: 1_500.0,
            ..default()
        },
        Transform::from_xyz(1.0, 8.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    let target = offscreen::render_target(&mut images, W, H);
    commands.spawn(pixels::top_down_camera(&target, VIEW));
    commands.insert_resource(Target(target));
}

#[allow(clippy::too_many_arguments)] // a Bevy system
fn script(
    mut commands: Commands,
    mut frame: Local<u32>,
    target: Res<Target>,
    shots: Res<Shots>,
    prefix: Res<ShotPrefix>,
    ground: Query<(Entity, &Mesh3d), With<Ground>>,
    drawn_with: Query<&MeshMaterial3d<BurnMaterial>>,
    game_mesh: Res<GameMesh>,
    meshes: Res<Assets<Mesh>>,
    seen: Res<MeshSeen>,
) {
    *frame += 1;
    let shoot = |commands: &mut Commands, name: &str, last: bool| {
        let path = format!(
            "{}/burn-material-{}-{name}.png",
            env!("CARGO_TARGET_TMPDIR"),
            prefix.0
        );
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
        SHOT_AFTER => {
            shoot(&mut commands, "after", true);
            if let (Ok((_, drawn)), Ok(mut seen)) = (ground.single(), seen.0.lock()) {
                let colours = meshes
                    .get(&game_mesh.0)
                    .is_some_and(|m| m.attribute(Mesh::ATTRIBUTE_COLOR).is_some());
                let shared =
                    drawn_with.iter().count() == 2 && drawn_with.iter().all(|m| m.0 == game_mesh.1);
                *seen = Some((drawn.0 == game_mesh.0, colours, shared));
            }
        }
        _ => {}
    }
}

/// The pixels whose ground point lies between `r0` and `r1` metres from the origin.
fn ring(r0: f32, r1: f32) -> Vec<usize> {
    pixels::ring(W, H, VIEW, r0, r1)
}

/// Ember light on grey ground: clearly red over green over blue.
fn ember_coloured(p: &[u8]) -> bool {
    let (r, g, b) = (i32::from(p[0]), i32::from(p[1]), i32::from(p[2]));
    r > 120 && r > g + 20 && g > b && r - b > 70
}

#[test]
fn the_burn_material_chars_the_ground_and_its_front_glows_without_vertex_colours() {
    if pixels::skip_without_vulkan() {
        return;
    }
    // Front steps inside the fire schedule, then every one in the background (which
    // hands the material its records when it lands).
    for (name, background) in [("inline", None), ("background", Some(1))] {
        burn_and_check(name, background);
    }
}

fn burn_and_check(name: &str, background_step_samples: Option<u32>) {
    let shots = Shots::default();
    let seen = MeshSeen::default();
    let mut app = App::new();
    offscreen::add_offscreen_plugins(&mut app);
    app.insert_resource(GlobalAmbientLight::NONE)
        .insert_resource(ClearColor(Color::BLACK))
        .insert_resource(shots.clone())
        .insert_resource(seen.clone())
        .insert_resource(ShotPrefix(name.to_owned()))
        .add_plugins(MeshFirePlugin::default())
        .insert_resource({
            let mut settings = FireSettings::default();
            settings.fronts.speed = 1.0;
            // (No flames: the ground is what is looked at.)
            settings.flames.emission_rate = 0.0;
            settings.background_step_samples = background_step_samples;
            settings
        })
        .add_systems(Startup, setup)
        .add_systems(Update, script)
        .run();
    // The game's mesh and material are drawn as they were: no copies, no vertex colours.
    assert_eq!(
        *seen.0.lock().unwrap(),
        Some((true, false, true)),
        "(game's mesh, colours, game's material on both)"
    );
    let shots = shots.0.lock().unwrap();
    assert_eq!(shots.len(), 2, "every screenshot taken");
    let (before, after) = (&shots[0], &shots[1]);
    let embers = |img: &[u8], pixels: &[usize]| {
        pixels
            .iter()
            .filter(|&&k| ember_coloured(&img[4 * k..4 * k + 4]))
            .count()
    };
    let all: Vec<usize> = (0..(W * H) as usize).collect();
    assert_eq!(embers(before, &all), 0, "embers before ignition");
    // At speed 1 for ~1.3 s the burn is about 1.3 m across; burnt out behind 0.9 m.
    let inside = ring(0.0, 0.6);
    let (inside_before, inside_after) = (mean_luma(before, &inside), mean_luma(after, &inside));
    let band = ring(0.9, 1.4);
    let glowing = embers(after, &band);
    let far = ring(2.5, 10.0);
    let (far_before, far_after) = (mean_luma(before, &far), mean_luma(after, &far));
    println!(
        "{name}: burnt ground luma {inside_before:.1} -> {inside_after:.1}; ember pixels at the front \
         {glowing} of {}; far ground {far_before:.1} -> {far_after:.1}",
        band.len()
    );
    assert!(inside_before > 40.0, "the ground is not lit");
    assert!(
        inside_after < 0.5 * inside_before,
        "the burnt ground is not charred"
    );
    assert!(glowing * 5 > band.len(), "the front does not glow");
    assert!((far_before - far_after).abs() < 3.0, "far ground changed");
    // The unlit entity that shares the material: as it was.
    let neighbour = pixels::ground_where(W, H, VIEW, |x, z| {
        (2.4..3.6).contains(&x) && (1.4..2.6).contains(&z)
    });
    let (n_before, n_after) = (mean_luma(before, &neighbour), mean_luma(after, &neighbour));
    println!("{name}: the unlit entity with the same material: luma {n_before:.1} -> {n_after:.1}");
    assert!(n_before > 40.0, "the unlit entity is not drawn");
    assert!((n_before - n_after).abs() < 2.0, "the unlit entity changed");
    assert_eq!(embers(after, &neighbour), 0, "the unlit entity glows");
}
