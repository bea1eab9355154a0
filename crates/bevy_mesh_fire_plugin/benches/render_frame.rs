//! The render side's CPU time per frame and its draws, in a real Bevy renderer (offscreen,
//! the first Vulkan adapter: lavapipe on a machine without a GPU):
//!
//! - flames alone: 10k, 100k and 1M particles (the fire clock paused, so the pool stays
//!   full);
//! - 1, 50 and 500 burning props of one shared 320-triangle sphere, drawn with
//!   [`BurnMaterial`] and with the vertex-colour path (`StandardMaterial`), and the same
//!   500 props unlit, for Bevy's own share.
//!
//! Each frame runs in order (no pipelined rendering, so the parts do not overlap):
//! - **writeback**: the main world's `FireSystems::Writeback` (packing the particles, placing
//!   the lights, burn records or colours), between two marker systems in a single-threaded
//!   `PostUpdate`;
//! - **extract**: the render world's whole extract (Bevy's and the fire's);
//! - **prepare + queue**: the render schedule up to its render graph (asset uploads,
//!   specialisation, queueing, sorting, batching, buffer writes, bind groups);
//! - **encode**: the render graph (command encoding and submission), for reference;
//! - **draws**: draw commands in the main passes (opaque and transparent 3-D phases) of the
//!   one view: one per batch set, bin, unbatchable entity or sorted item that draws;
//! - **GPU**: where the adapter has timestamp queries, each render pass's GPU time (Bevy's
//!   `RenderDiagnosticsPlugin`), the mean over the frames it kept, and their sum: on a
//!   real GPU, the flames' cost is the transparent pass's (`main_transparent_pass_3d`).
//!
//! Medians and p90 over the measured frames, milliseconds. Run from the plugin's crate, so
//! Bevy has the renderer but no window system:
//! `cargo bench -p bevy_mesh_fire_plugin --features render --bench render_frame`
//! (`RENDER_FRAME_ONLY=props` runs the scenes whose names contain it;
//! `RENDER_FRAME_PIPELINED=1` keeps Bevy's pipelined rendering, where only the writeback
//! column means what it says; `RENDER_FRAME_SIZE=1920x1080` renders at that size instead of
//! 160 × 120, for a real GPU's time).

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use bevy::app::PluginsState;
use bevy::camera::RenderTarget;
use bevy::core_pipeline::core_3d::{Opaque3d, Transparent3d};
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::diagnostic::DiagnosticsStore;
use bevy::ecs::schedule::SingleThreadedExecutor;
use bevy::prelude::*;
use bevy::render::diagnostic::RenderDiagnosticsPlugin;
use bevy::render::pipelined_rendering::PipelinedRenderingPlugin;
use bevy::render::render_phase::{PhaseItem, ViewBinnedRenderPhases, ViewSortedRenderPhases};
use bevy::render::render_resource::{TextureFormat, TextureUsages};
use bevy::render::{Render, RenderApp, RenderPlugin, RenderSystems};
use bevy::time::TimeUpdateStrategy;
use bevy::window::ExitCondition;
use bevy_mesh_fire_plugin::prelude::*;
use bevy_mesh_fire_plugin::render::{BurnMaterial, burn_material};
use bevy_mesh_fire_plugin::to_bevy_mesh;
use mesh_fire::{FlameSettings, shapes};

/// Frames before measuring: pipelines compile, surfaces build, the fire gets going.
const WARM_UP: u32 = 40;
/// Frames measured.
const MEASURED: u32 = 60;
/// Props are lit at this frame (their surfaces are ready by then).
const LIGHT_AT: u32 = 20;

#[derive(Clone, Copy, PartialEq)]
enum Ground {
    Burn,
    VertexColours,
}

#[derive(Clone, Copy)]
struct Scene {
    name: &'static str,
    particles: usize,
    props: usize,
    lit: bool,
    ground: Ground,
}

const SCENES: [Scene; 10] = [
    Scene::flames("10k particles", 10_000),
    Scene::flames("100k particles", 100_000),
    Scene::flames("1M particles", 1_000_000),
    Scene::props("500 props, unlit", 500, false, Ground::Burn),
    Scene::props("1 burning prop, burn material", 1, true, Ground::Burn),
    Scene::props("50 burning props, burn material", 50, true, Ground::Burn),
    Scene::props("500 burning props, burn material", 500, true, Ground::Burn),
    Scene::props(
        "1 burning prop, vertex colours",
        1,
        true,
        Ground::VertexColours,
    ),
    Scene::props(
        "50 burning props, vertex colours",
        50,
        true,
        Ground::VertexColours,
    ),
    Scene::props(
        "500 burning props, vertex colours",
        500,
        true,
        Ground::VertexColours,
    ),
];

impl Scene {
    const fn flames(name: &'static str, particles: usize) -> Self {
        Self {
            name,
            particles,
            props: 0,
            lit: false,
            ground: Ground::Burn,
        }
    }

    const fn props(name: &'static str, props: usize, lit: bool, ground: Ground) -> Self {
        Self {
            name,
            particles: 0,
            props,
            lit,
            ground,
        }
    }
}

/// One frame's measures.
#[derive(Clone, Copy, Default, Debug)]
struct Frame {
    writeback: f64,
    extract: f64,
    prepare_queue: f64,
    encode: f64,
    draws: usize,
    particles: usize,
}

/// Marks of the frame in progress, shared by both worlds.
#[derive(Resource, Clone, Default)]
struct Laps(Arc<Mutex<LapState>>);

#[derive(Default)]
struct LapState {
    mark: Option<Instant>,
    frame: Frame,
}

impl Laps {
    fn start(&self) {
        if let Ok(mut l) = self.0.lock() {
            l.mark = Some(Instant::now());
        }
    }

    /// Milliseconds since the last mark, into the field `f` picks.
    fn stop(&self, f: fn(&mut Frame) -> &mut f64) {
        if let Ok(mut l) = self.0.lock()
            && let Some(t) = l.mark.take()
        {
            *f(&mut l.frame) = t.elapsed().as_secs_f64() * 1e3;
        }
    }

    fn take(&self) -> Frame {
        self.0
            .lock()
            .map(|mut l| std::mem::take(&mut l.frame))
            .unwrap_or_default()
    }
}

#[derive(Resource, Clone, Copy)]
struct Chosen(Scene);

#[derive(Component)]
struct Prop;

fn main() {
    let only = std::env::var("RENDER_FRAME_ONLY").unwrap_or_default();
    println!(
        "{:<36} {:>9} {:>17} {:>17} {:>17} {:>17} {:>6}",
        "scene (ms: median / p90)",
        "particles",
        "writeback",
        "extract",
        "prepare+queue",
        "encode",
        "draws"
    );
    for scene in SCENES.iter().filter(|s| s.name.contains(only.as_str())) {
        run(*scene);
    }
}

fn run(scene: Scene) {
    let laps = Laps::default();
    let mut app = App::new();
    let plugins = DefaultPlugins
        .set(WindowPlugin {
            primary_window: None,
            exit_condition: ExitCondition::DontExit,
            ..default()
        })
        .set(RenderPlugin {
            synchronous_pipeline_compilation: true,
            ..default()
        });
    // (Pipelined, the render world's parts overlap the next frame's main world: only the
    // writeback is then read.)
    let plugins = if std::env::var_os("RENDER_FRAME_PIPELINED").is_some() {
        plugins
    } else {
        plugins.disable::<PipelinedRenderingPlugin>()
    };
    app.add_plugins((plugins, RenderDiagnosticsPlugin))
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
            1.0 / 64.0,
        )))
        .add_plugins(MeshFirePlugin::default())
        .insert_resource({
            let mut settings = FireSettings::default();
            settings.fronts.speed = 0.1;
            settings.flames.capacity = scene.particles.max(200_000);
            settings
        })
        .insert_resource(GlobalAmbientLight::NONE)
        .insert_resource(laps.clone())
        .insert_resource(Chosen(scene))
        .add_systems(Startup, setup)
        .add_systems(Update, script)
        .add_systems(
            PostUpdate,
            (
                (|l: Res<Laps>| l.start()).before(FireSystems::Writeback),
                (|l: Res<Laps>| l.stop(|f| &mut f.writeback)).after(FireSystems::Writeback),
            ),
        )
        .edit_schedule(PostUpdate, |s| {
            s.set_executor(SingleThreadedExecutor::new());
        });
    app.sub_app_mut(RenderApp)
        .insert_resource(laps.clone())
        .add_systems(
            Render,
            (
                (|l: Res<Laps>| l.start()).before(RenderSystems::ExtractCommands),
                (
                    |l: Res<Laps>| l.stop(|f| &mut f.prepare_queue),
                    count_draws,
                    |l: Res<Laps>| l.start(),
                )
                    .chain()
                    .after(RenderSystems::PrepareBindGroups)
                    .before(RenderSystems::Render),
                (|l: Res<Laps>| l.stop(|f| &mut f.encode))
                    .after(RenderSystems::Render)
                    .before(RenderSystems::Cleanup),
            ),
        );
    while app.plugins_state() == PluginsState::Adding {
        bevy::tasks::tick_global_task_pools_on_main_thread();
    }
    app.finish();
    app.cleanup();
    // Bevy's extract, timed whole (pipelined, the render app has moved to its thread).
    if let Some(render) = app.get_sub_app_mut(RenderApp)
        && let Some(mut extract) = render.take_extract()
    {
        let laps = laps.clone();
        render.set_extract(move |main, world| {
            let t = Instant::now();
            extract(main, world);
            if let Ok(mut l) = laps.0.lock() {
                l.frame.extract = t.elapsed().as_secs_f64() * 1e3;
            }
        });
    }
    let mut frames = Vec::new();
    for k in 0..WARM_UP + MEASURED {
        app.update();
        let mut f = laps.take();
        f.particles = app.world().resource::<FireFlames>().particles().len();
        if k >= WARM_UP {
            frames.push(f);
        }
    }
    report(scene, &frames);
    report_gpu(app.world().resource::<DiagnosticsStore>());
}

/// Each render pass's mean GPU time over the frames the diagnostics kept, and their sum.
fn report_gpu(store: &DiagnosticsStore) {
    let passes: Vec<(String, f64)> = store
        .iter()
        .filter(|d| d.path().as_str().ends_with("/elapsed_gpu"))
        .filter_map(|d| Some((d.path().as_str().to_owned(), d.average()?)))
        .collect();
    if passes.is_empty() {
        println!("    GPU: no timestamp queries on this adapter");
        return;
    }
    let total: f64 = passes.iter().map(|(_, ms)| ms).sum();
    let each: Vec<String> = passes
        .iter()
        .filter(|(_, ms)| *ms >= 0.01)
        .map(|(path, ms)| format!("{} {ms:.2}", path.trim_end_matches("/elapsed_gpu")))
        .collect();
    println!("    GPU ms: {total:.2} in all; {}", each.join(", "));
}

fn setup(
    mut commands: Commands,
    scene: Res<Chosen>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut standard: ResMut<Assets<StandardMaterial>>,
    mut burn: ResMut<Assets<BurnMaterial>>,
    mut images: ResMut<Assets<Image>>,
) {
    let scene = scene.0;
    let (w, h) = target_size();
    let mut image = Image::new_target_texture(w, h, TextureFormat::Rgba8UnormSrgb, None);
    image.texture_descriptor.usage |= TextureUsages::COPY_SRC;
    let target = images.add(image);
    let side = (scene.props as f32).sqrt().ceil().max(1.0);
    commands.spawn((
        Camera3d::default(),
        Tonemapping::None,
        RenderTarget::Image(target.into()),
        Transform::from_xyz(0.0, side * 0.9 + 3.0, side * 0.9 + 3.0)
            .looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight::default(),
        Transform::from_xyz(1.0, 8.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    if scene.props == 0 {
        return;
    }
    // One 320-triangle sphere shared by every prop (the plugin shares its surface too).
    let mut sphere = shapes::icosphere(2);
    for p in &mut sphere.positions {
        *p *= 0.3;
    }
    let mesh = meshes.add(to_bevy_mesh(&sphere));
    let base = StandardMaterial {
        base_color: Color::srgb(0.5, 0.4, 0.3),
        ..default()
    };
    let burn_look = burn.add(burn_material(base.clone()));
    let standard_look = standard.add(base);
    let n = side as usize;
    for i in 0..scene.props {
        let at = Vec3::new((i % n) as f32, 0.3, (i / n) as f32) - Vec3::new(side, 0.0, side) * 0.5;
        let mut prop = commands.spawn((
            Prop,
            Mesh3d(mesh.clone()),
            Transform::from_translation(at),
            Flammable {
                burn_time: Some(30.0),
                ..default()
            },
        ));
        match scene.ground {
            Ground::Burn => prop.insert(MeshMaterial3d(burn_look.clone())),
            Ground::VertexColours => prop.insert(MeshMaterial3d(standard_look.clone())),
        };
    }
}

fn script(
    mut commands: Commands,
    scene: Res<Chosen>,
    mut frame: Local<u32>,
    mut flames: ResMut<FireFlames>,
    mut fire_time: ResMut<Time<Fire>>,
    props: Query<(Entity, &Transform), With<Prop>>,
) {
    *frame += 1;
    let scene = scene.0;
    if *frame != LIGHT_AT {
        return;
    }
    if scene.particles > 0 {
        // A full pool that stays: the fire clock stops, so nothing moves or dies.
        let pool = flames.flames_mut();
        // (The settings' capacity reaches the pool with the first flame step; it is needed
        // now.)
        pool.set_settings(FlameSettings {
            capacity: scene.particles,
            ..*pool.settings()
        });
        let side = (scene.particles as f32).cbrt().ceil() as usize;
        for i in 0..scene.particles {
            let (x, y, z) = (i % side, (i / side) % side, i / (side * side));
            let at =
                Vec3::new(x as f32, y as f32, z as f32) * (4.0 / side as f32) - Vec3::splat(2.0);
            pool.spawn(at, Vec3::Y);
        }
        fire_time.pause();
    }
    if scene.lit {
        for (entity, at) in &props {
            commands.trigger(Ignite {
                entity,
                at: IgnitionPoint::World(at.translation + Vec3::Y * 0.3),
            });
        }
    }
}

/// The render target's size: `RENDER_FRAME_SIZE=1920x1080`, or 160 × 120 (small, for a
/// software adapter).
fn target_size() -> (u32, u32) {
    std::env::var("RENDER_FRAME_SIZE")
        .ok()
        .and_then(|v| {
            let (w, h) = v.split_once('x')?;
            Some((w.parse().ok()?, h.parse().ok()?))
        })
        .filter(|&(w, h)| w > 0 && h > 0)
        .unwrap_or((160, 120))
}

/// Draw commands in the view's opaque and transparent 3-D phases.
fn count_draws(
    laps: Res<Laps>,
    opaque: Res<ViewBinnedRenderPhases<Opaque3d>>,
    transparent: Res<ViewSortedRenderPhases<Transparent3d>>,
) {
    let binned: usize = opaque
        .values()
        .map(|p| {
            p.multidrawable_meshes.len()
                + p.batchable_meshes.len()
                + p.unbatchable_meshes
                    .values()
                    .map(|u| u.entities.len())
                    .sum::<usize>()
                + p.non_mesh_items
                    .values()
                    .map(|u| u.entities.len())
                    .sum::<usize>()
        })
        .sum();
    let sorted: usize = transparent
        .values()
        .map(|p| {
            p.items
                .values()
                .filter(|i| !i.batch_range().is_empty())
                .count()
        })
        .sum();
    if let Ok(mut l) = laps.0.lock() {
        l.frame.draws = binned + sorted;
    }
}

fn report(scene: Scene, frames: &[Frame]) {
    let stat = |f: fn(&Frame) -> f64| {
        let mut v: Vec<f64> = frames.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        let at = |q: f64| {
            v.get(((v.len() - 1) as f64 * q).round() as usize)
                .copied()
                .unwrap_or(0.0)
        };
        format!("{:>7.3} / {:>7.3}", at(0.5), at(0.9))
    };
    let particles = frames.iter().map(|f| f.particles).sum::<usize>() / frames.len().max(1);
    let draws = frames.iter().map(|f| f.draws).max().unwrap_or(0);
    println!(
        "{:<36} {:>9} {} {} {} {} {:>6}",
        scene.name,
        particles,
        stat(|f| f.writeback),
        stat(|f| f.extract),
        stat(|f| f.prepare_queue),
        stat(|f| f.encode),
        draws
    );
}
