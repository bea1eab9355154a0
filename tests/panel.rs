//! The authoring panel (feature `egui`, on in `demo`), driven headless: each test draws the
//! panel's contents into an egui_kittest harness from a one-shot system, clicks widgets by
//! their labels, and checks the fire the app runs.
//!
//! `cargo test --test panel`

use bevy::ecs::system::RunSystemOnce;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_mesh_fire::panel::{Brush, FirePanel, FirePanelState};
use bevy_mesh_fire::prelude::*;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;

/// A headless app with the fire and its panel; every update runs one fixed tick (1/64 s).
fn app() -> App {
    app_with(())
}

/// [`app`] with `extra` plugins too.
fn app_with<M>(extra: impl bevy::app::Plugins<M>) -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin::default(),
        bevy::mesh::MeshPlugin,
        TransformPlugin,
        MeshFirePlugin::default(),
        MeshFireEguiPlugin::default(),
    ))
    .add_plugins(extra)
    .insert_resource(TimeUpdateStrategy::FixedTimesteps(1));
    app.finish();
    app.cleanup();
    app
}

/// A named, built ball of radius 0.5 at the origin.
fn ball(app: &mut App, name: &str) -> Entity {
    let mesh = app
        .world_mut()
        .resource_mut::<Assets<Mesh>>()
        .add(Sphere::new(0.5).mesh().ico(3).unwrap());
    let ball = app
        .world_mut()
        .spawn((
            Name::new(name.to_owned()),
            Mesh3d(mesh),
            Flammable::default(),
        ))
        .id();
    app.update();
    let state = app.world().get::<FireState>(ball).unwrap();
    assert_eq!(*state.status(), SurfaceStatus::Ready);
    ball
}

/// Draws the panel, lets `act` click on it, and draws it until it settles; the commands its
/// buttons queued are applied when this returns. `act` also sees the panel's labels.
fn with_panel(app: &mut App, mut act: impl FnMut(&mut Harness) + Send + Sync + 'static) {
    app.world_mut()
        .run_system_once(move |mut panel: FirePanel| {
            let mut harness = Harness::new_ui(|ui| panel.ui(ui));
            harness.run();
            act(&mut harness);
            harness.run();
        })
        .unwrap();
}

fn click(app: &mut App, label: &'static str) {
    with_panel(app, move |h| h.get_by_label(label).click());
}

fn state(app: &App, entity: Entity) -> FireState {
    app.world().get::<FireState>(entity).unwrap().clone()
}

#[test]
fn pause_step_and_run_drive_the_fire_clock() {
    let mut app = app();
    app.update();
    click(&mut app, "Pause");
    let paused_at = app.world().resource::<Time<Fire>>().elapsed();
    for _ in 0..5 {
        app.update();
    }
    assert!(app.world().resource::<Time<Fire>>().is_paused());
    assert_eq!(app.world().resource::<Time<Fire>>().elapsed(), paused_at);
    // Step: exactly one run of the fire schedule, then paused again.
    click(&mut app, "Step");
    app.update();
    app.update();
    let time = app.world().resource::<Time<Fire>>();
    assert!(time.is_paused());
    assert_eq!(
        time.elapsed() - paused_at,
        std::time::Duration::from_micros(15_625)
    );
    click(&mut app, "Run");
    app.update();
    assert!(!app.world().resource::<Time<Fire>>().is_paused());
}

#[test]
fn the_table_lights_puts_out_and_resets_an_entity() {
    let mut app = app();
    let log = ball(&mut app, "log");
    // The row shows the entity by name, with its surface status.
    with_panel(&mut app, |h| {
        h.get_by_label("log");
        h.get_by_label("ready");
    });
    click(&mut app, "Ignite");
    for _ in 0..64 {
        app.update();
    }
    assert!(app.world().get::<Burning>(log).is_some());
    let burnt = state(&app, log).burnt_fraction();
    assert!(burnt > 0.0);
    with_panel(&mut app, |h| {
        h.get_by_label("🔥 log");
    });
    click(&mut app, "Put out");
    for _ in 0..(6 * 64) {
        app.update();
    }
    assert_eq!(state(&app, log).live_samples(), 0);
    assert!(app.world().get::<Burning>(log).is_none());
    let burnt_when_out = state(&app, log).burnt_fraction();
    assert!(burnt_when_out >= burnt && burnt_when_out < 1.0);
    click(&mut app, "Reset");
    app.update();
    app.update();
    let reset = state(&app, log);
    assert_eq!(*reset.status(), SurfaceStatus::Ready);
    assert_eq!(reset.burnt_fraction(), 0.0);
    // It burns again from scratch.
    click(&mut app, "Ignite");
    for _ in 0..64 {
        app.update();
    }
    assert!(state(&app, log).burnt_fraction() > 0.0);
}

#[test]
fn an_idle_panel_changes_nothing_and_an_edit_changes_only_its_value() {
    let mut app = app();
    ball(&mut app, "ball");
    app.update();
    let changed = |app: &App| {
        (
            app.world().resource_ref::<FireSettings>().last_changed(),
            app.world().resource_ref::<Wind>().last_changed(),
        )
    };
    let before = changed(&app);
    let settings = app.world().resource::<FireSettings>().clone();
    // Every section open, drawn, nothing touched.
    with_panel(&mut app, |h| {
        h.get_by_label("Fire settings").click();
        h.run();
        h.get_by_label("Wind").click();
    });
    with_panel(&mut app, |_| {});
    assert_eq!(changed(&app), before);
    assert_eq!(*app.world().resource::<FireSettings>(), settings);
    // Arrow keys on the base speed slider move only the base speed.
    with_panel(&mut app, |h| {
        h.get_by_label("Fire settings").click();
        h.run();
        h.get_all_by_label("base speed").next().unwrap().focus();
        h.run();
        h.key_press(bevy_mesh_fire::bevy_egui::egui::Key::ArrowRight);
    });
    let edited = app.world().resource::<FireSettings>().clone();
    assert!(edited.fronts.speed > settings.fronts.speed);
    let mut expected = settings.clone();
    expected.fronts.speed = edited.fronts.speed;
    assert_eq!(edited, expected);
    assert_eq!(changed(&app).1, before.1, "the wind was not touched");
}

#[test]
fn the_turbulence_checkbox_turns_the_wind_grid_on_and_off() {
    let mut app = app();
    app.update();
    with_panel(&mut app, |h| {
        h.get_by_label("Wind").click();
        h.run();
        h.get_by_label("turbulence (Stam–Fiume)").click();
    });
    assert_eq!(
        app.world().resource::<Wind>().turbulence,
        Some(WindTurbulence::default())
    );
    with_panel(&mut app, |h| {
        h.get_by_label("Wind").click();
        h.run();
        h.get_by_label("turbulence (Stam–Fiume)").click();
    });
    assert_eq!(app.world().resource::<Wind>().turbulence, None);
}

#[test]
fn quick_load_returns_the_fire_to_the_quick_save() {
    let mut app = app();
    let ball = ball(&mut app, "ball");
    click(&mut app, "Ignite");
    for _ in 0..32 {
        app.update();
    }
    click(&mut app, "Quick save");
    let saved = state(&app, ball);
    let saved_time = app.world().resource::<Time<Fire>>().elapsed();
    for _ in 0..64 {
        app.update();
    }
    assert!(state(&app, ball).burnt_fraction() > saved.burnt_fraction());
    click(&mut app, "Quick load");
    assert_eq!(state(&app, ball).burnt_fraction(), saved.burnt_fraction());
    assert_eq!(app.world().resource::<Time<Fire>>().elapsed(), saved_time);
    with_panel(&mut app, |h| {
        h.get_by_label("loaded");
    });
}

#[test]
fn the_plot_follows_the_burn() {
    let mut app = app();
    let ball = ball(&mut app, "ball");
    // The plot follows the burn: one point per quarter second of fire time, rising.
    app.world_mut().trigger(Ignite {
        entity: ball,
        at: IgnitionPoint::World(Vec3::Y),
    });
    for _ in 0..(2 * 64) {
        app.update();
    }
    let history = app
        .world()
        .resource::<FirePanelState>()
        .burnt_history()
        .to_vec();
    assert!(history.len() >= 6, "{history:?}");
    assert!(
        history
            .windows(2)
            .all(|w| w[1].0 > w[0].0 && w[1].1 >= w[0].1)
    );
    assert!(history.last().unwrap().1 > 0.0);
}

/// A primary click on `entity` at `position`, as mesh picking reports it.
fn click_at(app: &mut App, entity: Entity, position: Vec3) {
    use bevy::camera::NormalizedRenderTarget;
    use bevy::picking::backend::HitData;
    use bevy::picking::events::{Click, Pointer};
    use bevy::picking::pointer::{Location, PointerButton, PointerId};
    let location = Location {
        target: NormalizedRenderTarget::None {
            width: 1,
            height: 1,
        },
        position: Vec2::ZERO,
    };
    let click = Click {
        button: PointerButton::Primary,
        hit: HitData::new(Entity::PLACEHOLDER, 1.0, Some(position), Some(Vec3::Y)),
        duration: std::time::Duration::from_millis(80),
        count: 1,
    };
    app.world_mut()
        .trigger(Pointer::new(PointerId::Mouse, location, click, entity));
}

#[test]
fn the_brush_lights_and_puts_out_where_a_mesh_is_clicked() {
    let mut app = app();
    let ball = ball(&mut app, "ball");
    // Off (the default): a click does nothing.
    click_at(&mut app, ball, Vec3::Y * 0.5);
    app.update();
    assert_eq!(state(&app, ball).front_count(), 0);
    with_panel(&mut app, |h| h.get_by_label("ignite").click());
    assert_eq!(
        app.world().resource::<FirePanelState>().brush,
        Brush::Ignite
    );
    click_at(&mut app, ball, Vec3::Y * 0.5);
    for _ in 0..32 {
        app.update();
    }
    assert_eq!(state(&app, ball).front_count(), 1);
    assert!(app.world().get::<Burning>(ball).is_some());
    // Put out, with a radius over the whole ball: the fire dies there.
    with_panel(&mut app, |h| h.get_by_label("put out").click());
    assert!(matches!(
        app.world().resource::<FirePanelState>().brush,
        Brush::Extinguish(_)
    ));
    app.world_mut().resource_mut::<FirePanelState>().brush = Brush::Extinguish(2.0);
    click_at(&mut app, ball, Vec3::Y * 0.5);
    for _ in 0..(6 * 64) {
        app.update();
    }
    assert_eq!(state(&app, ball).live_samples(), 0);
    assert!(app.world().get::<Burning>(ball).is_none());
}

#[test]
fn the_fuel_brush_paints_ground_that_does_not_burn() {
    let mut app = app();
    let (dry, wet) = (ball(&mut app, "painted"), ball(&mut app, "left alone"));
    app.world_mut()
        .entity_mut(wet)
        .insert(Transform::from_xyz(5.0, 0.0, 0.0));
    with_panel(&mut app, |h| h.get_by_label("paint fuel").click());
    assert!(matches!(
        app.world().resource::<FirePanelState>().brush,
        Brush::Fuel { .. }
    ));
    // Fuel 0 over the whole of one ball; the other is out of the brush's reach.
    app.world_mut().resource_mut::<FirePanelState>().brush = Brush::Fuel {
        fuel: 0.0,
        radius: 1.5,
    };
    click_at(&mut app, dry, Vec3::Y * 0.5);
    app.update();
    app.world_mut().resource_mut::<FirePanelState>().brush = Brush::Ignite;
    click_at(&mut app, dry, Vec3::Y * 0.5);
    click_at(&mut app, wet, Vec3::new(5.0, 0.5, 0.0));
    for _ in 0..64 {
        app.update();
    }
    assert_eq!(state(&app, dry).front_count(), 0);
    assert_eq!(state(&app, dry).burnt_fraction(), 0.0);
    assert_eq!(state(&app, wet).front_count(), 1);
    assert!(state(&app, wet).burnt_fraction() > 0.0);
}

#[test]
fn the_view_toggles_switch_the_debug_gizmos() {
    let mut app = app_with(bevy::gizmos::GizmoPlugin);
    app.update();
    let shown = |app: &App| {
        let (_, fire) = app
            .world()
            .resource::<GizmoConfigStore>()
            .config::<FireGizmos>();
        (fire.draw_fronts, fire.draw_wind, fire.draw_distance_slices)
    };
    assert_eq!(shown(&app), (false, false, false));
    click(&mut app, "wind");
    assert_eq!(shown(&app), (false, true, false));
    click(&mut app, "distance slices");
    click(&mut app, "fronts");
    assert_eq!(shown(&app), (true, true, true));
}
