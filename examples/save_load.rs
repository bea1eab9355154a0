//! Save mid-fire, reload the level, continue. A barn, a haystack and a cart stand close
//! together; the barn is lit. After 3 s of game time the game saves — its own level data
//! (which props exist, by name) and a `FireSave` of the fire, as bytes — then despawns the
//! level, spawns it again as loading a save would, and restores the fire onto the new
//! entities by name. The fire goes on as if nothing happened: a second game that never
//! saves ends in exactly the same state, which the example checks (it fails if not).
//!
//! Headless (no window, no renderer): `cargo run --example save_load [-- path/to/model.glb]`
//! (a model named on the command line is the barn; see `common/model.rs`).

use std::collections::BTreeMap;
use std::time::Duration;

use anyhow::{Context, ensure};
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_mesh_fire::mesh_fire::shapes;
use bevy_mesh_fire::prelude::*;
use bevy_mesh_fire::to_bevy_mesh;

mod common {
    pub mod model;
}
use common::model::UserModel;

/// Fixed ticks per second of game time (one per update).
const HZ: u32 = 64;

fn main() -> anyhow::Result<()> {
    let model = UserModel::load(1.0)?;
    // The game that never saves: where the fire should be after 3 + 4 s.
    let mut reference = new_game(&model);
    start_level(&mut reference)?;
    play(&mut reference, 3 + 4);
    let expected = burn_by_name(&mut reference);

    let mut game = new_game(&model);
    start_level(&mut game)?;
    play(&mut game, 3);

    // Save: the level's props by name, and the fire (a front step still in flight on the
    // background pool lands first, so the save holds no work in progress).
    let names: BTreeMap<Entity, String> = props(&mut game)
        .into_iter()
        .map(|(name, entity)| (entity, name))
        .collect();
    let bytes = FireSave::capture(game.world_mut()).to_bytes()?;
    println!("after 3 s: {}", report(&burn_by_name(&mut game)));
    println!(
        "saved {} props and {} bytes of fire",
        names.len(),
        bytes.len()
    );

    // Load: the level is spawned anew (new entities), then the fire is restored onto it.
    for &entity in names.keys() {
        game.world_mut().despawn(entity);
    }
    game.update();
    spawn_level(game.world_mut());
    wait_until_ready(&mut game)?;
    let by_name: BTreeMap<String, Entity> = props(&mut game).into_iter().collect();
    FireSave::from_bytes(&bytes)?.restore_mapped(game.world_mut(), |saved| {
        names
            .get(&saved)
            .and_then(|name| by_name.get(name))
            .copied()
    })?;
    println!(
        "loaded onto new entities: {}",
        report(&burn_by_name(&mut game))
    );

    play(&mut game, 4);
    let continued = burn_by_name(&mut game);
    println!("after 3 + 4 s, saved and loaded: {}", report(&continued));
    println!("after 7 s, never saved:          {}", report(&expected));
    ensure!(
        continued == expected,
        "the loaded game went on differently from the one that never saved"
    );
    println!("the loaded game continued exactly as the one that never saved");
    Ok(())
}

/// A headless game with the fire plugin: each update is one fixed tick.
fn new_game(model: &UserModel) -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin::default(),
        bevy::mesh::MeshPlugin,
        TransformPlugin,
        MeshFirePlugin::default(),
    ))
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
        1.0 / f64::from(HZ),
    )))
    .insert_resource(model.clone())
    // (Toward the cart: the fire reaches it after the load.)
    .insert_resource(Wind {
        velocity: Vec3::new(-1.0, 0.0, 0.0),
        turbulence: Some(WindTurbulence::default()),
    });
    app
}

/// The level: what a level file would spawn.
fn spawn_level(world: &mut World) {
    // The barn is a unit cube standing on the ground, or the user's model.
    let (barn, barn_at) = match &world.resource::<UserModel>().0 {
        Some(model) => (to_bevy_mesh(model), Vec3::ZERO),
        None => (to_bevy_mesh(&shapes::cube(12)), Vec3::new(0.0, 0.5, 0.0)),
    };
    let mut meshes = world.resource_mut::<Assets<Mesh>>();
    let barn = meshes.add(barn);
    let hay = meshes.add(to_bevy_mesh(&shapes::icosphere(3)));
    let cart = meshes.add(to_bevy_mesh(&shapes::cylinder(32, 12, 0.3, 1.2)));
    world.spawn((
        Name::new("barn"),
        Mesh3d(barn),
        Transform::from_translation(barn_at),
        Flammable::default(),
    ));
    world.spawn((
        Name::new("haystack"),
        Mesh3d(hay),
        Transform::from_xyz(1.05, 0.4, 0.0).with_scale(Vec3::splat(0.55)),
        Flammable {
            speed: Some(1.0),
            ..default()
        },
    ));
    world.spawn((
        Name::new("cart"),
        Mesh3d(cart),
        Transform::from_xyz(-0.95, 0.3, 0.2),
        Flammable::default(),
    ));
}

/// Spawns the level, waits for its surfaces and lights the barn's side.
fn start_level(app: &mut App) -> anyhow::Result<()> {
    spawn_level(app.world_mut());
    wait_until_ready(app)?;
    let barn = props(app)
        .into_iter()
        .find(|(name, _)| name == "barn")
        .map(|(_, entity)| entity)
        .context("the level has a barn")?;
    app.world_mut().trigger(Ignite {
        entity: barn,
        at: IgnitionPoint::World(Vec3::new(0.5, 0.3, 0.0)),
    });
    Ok(())
}

fn play(app: &mut App, seconds: u32) {
    for _ in 0..seconds * HZ {
        app.update();
    }
}

fn wait_until_ready(app: &mut App) -> anyhow::Result<()> {
    for _ in 0..600 {
        app.update();
        let mut states = app.world_mut().query::<&FireState>();
        if states
            .iter(app.world())
            .all(|s| *s.status() == SurfaceStatus::Ready)
        {
            return Ok(());
        }
    }
    anyhow::bail!("the level's surfaces never built")
}

/// The level's props by name.
fn props(app: &mut App) -> Vec<(String, Entity)> {
    let mut query = app
        .world_mut()
        .query_filtered::<(&Name, Entity), With<Flammable>>();
    query
        .iter(app.world())
        .map(|(name, entity)| (name.to_string(), entity))
        .collect()
}

/// Each prop's fire state, by name (entities differ between games; names do not).
fn burn_by_name(app: &mut App) -> BTreeMap<String, FireState> {
    let mut query = app.world_mut().query::<(&Name, &FireState)>();
    query
        .iter(app.world())
        .map(|(name, state)| (name.to_string(), state.clone()))
        .collect()
}

fn report(burn: &BTreeMap<String, FireState>) -> String {
    burn.iter()
        .map(|(name, s)| {
            format!(
                "{name} {:.1}% ({} fronts)",
                100.0 * s.burnt_fraction(),
                s.front_count()
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}
