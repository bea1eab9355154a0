//! The flame renderer (feature `render`): every live flame particle as a camera-facing
//! billboard in **one draw per view**, and a few point lights at the hottest flames.
//!
//! # How it draws
//! The particle pool stays the structure-of-arrays in [`crate::FireFlames`] (no entity per
//! particle: a fire has tens of thousands, born and dying every tick). Each frame,
//! `PostUpdate` packs the live ones into 32-byte records
//! ([`mesh_fire::flame_view::pack_particles`]); the render world writes them into one GPU
//! storage buffer of fixed size (the settings' `flames.capacity` records, made once). The
//! packed frames pass through three CPU buffers reused frame after frame (one packed into,
//! one handed over, one uploaded from), so with pipelined rendering neither world waits
//! for the other's copy. One mesh of that
//! many quads, each quad's vertices carrying its particle's index, draws them all with a
//! [`FlameMaterial`]: the vertex shader reads the particle, places the quad facing the
//! camera, and collapses the quads past the live count; the fragment shader draws a soft
//! round blob, its colour from the particle's temperature through the same ramp as
//! [`mesh_fire::flame_colour`], its opacity from its mass. The draw count never grows with
//! particles or burning entities.
//!
//! # Flames and smoke in one pass
//! The material blends premultiplied: hot particles write light with alpha 0 (purely
//! additive, so their order does not matter), cool ones write smoke with alpha above 0
//! (which hides what is behind it). Additive flames need no sorting; smoke is drawn
//! unsorted: it is nearly uniform in colour and thin, so the order of two smoke billboards
//! barely shows, while sorting 100k particles back to front each frame would cost more than
//! the whole pack. Weighted blended order-independent transparency would need a second
//! render target and a composite pass in Bevy's graph, out of proportion with the gain.
//!
//! Positions are carried ahead along their velocity by how far the frame is past the last
//! fire tick (`Time<Fixed>`'s overstep when the fire runs in a fixed schedule), so flames
//! simulated at 64 Hz move smoothly at 144 fps. Emissive strength is
//! [`FlameRenderSettings::glow`]: with an HDR camera and bloom the hottest cores bloom;
//! without HDR they saturate to white-yellow, which reads as fire too. With a depth prepass
//! on the camera (`DepthPrepass`), billboards fade where they cut into a surface
//! ([`FlameRenderSettings::soft_edge`]).
//!
//! # Fire light
//! Up to [`FlameRenderSettings::max_lights`] point lights (reused entities, never despawned
//! while the plugin runs) sit at the hottest clusters of flames
//! ([`mesh_fire::flame_view::hottest_clusters`]),
//! their intensity following the clusters' heat, so the ground and walls near a fire glow
//! and flicker with it. Unused lights are switched off, not removed.
//!
//! In an app without a renderer (no `RenderApp`: `MinimalPlugins`, headless tests) the
//! plugin adds nothing. Add it after Bevy's `DefaultPlugins`.

use std::sync::{Arc, Mutex};

use bevy::asset::{AssetPath, RenderAssetUsages, embedded_asset, embedded_path};
use bevy::camera::visibility::NoFrustumCulling;
use bevy::math::Vec4;
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::pbr::{Material, MaterialPlugin};
use bevy::prelude::*;
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::{AsBindGroup, ShaderType};
use bevy::render::renderer::RenderQueue;
use bevy::render::storage::{GpuShaderBuffer, ShaderBuffer};
use bevy::render::{Render, RenderApp, RenderSystems};
use bevy::shader::ShaderRef;

use crate::FireSystems;
use crate::clock::{Fire, FireTime};
use crate::flames::FireFlames;
use crate::settings::FireSettings;

use mesh_fire::flame_view::{self, ClusterScratch, HEADER_BYTES, LightCluster, PARTICLE_BYTES};

mod burn;
pub use burn::{BurnExtension, BurnLook, BurnMaterial, burn_material};

/// Draws the flame particles and lights the scene with them (module docs). Added by
/// `MeshFirePlugin` when the `render` feature is on; it does nothing without a renderer.
#[derive(Default)]
pub struct FlameRenderPlugin {
    /// Whether the fire runs in a fixed schedule (positions are then carried ahead by
    /// `Time<Fixed>`'s overstep).
    pub fixed_schedule: bool,
}

impl Plugin for FlameRenderPlugin {
    fn build(&self, app: &mut App) {
        if app.get_sub_app(RenderApp).is_none() {
            app.insert_resource(NoRendererAtBuild);
            return;
        }
        embedded_asset!(app, "flames.wgsl");
        burn::build(app);
        let staging = FlameStaging::default();
        app.add_plugins(MaterialPlugin::<FlameMaterial>::default())
            .init_resource::<FlameRenderSettings>()
            .register_type::<FlameRenderSettings>()
            .insert_resource(FlameLead {
                fixed: self.fixed_schedule,
            })
            .insert_resource(staging.clone())
            .add_systems(
                PostUpdate,
                (pack_flames, place_fire_lights).in_set(FireSystems::Writeback),
            );
        app.sub_app_mut(RenderApp)
            .insert_resource(staging)
            .add_systems(
                Render,
                upload_flames
                    .in_set(RenderSystems::PrepareResources)
                    .after(RenderSystems::PrepareAssets),
            );
    }

    fn finish(&self, app: &mut App) {
        if app
            .world_mut()
            .remove_resource::<NoRendererAtBuild>()
            .is_some()
            && app.get_sub_app(RenderApp).is_some()
        {
            warn!(
                "bevy_mesh_fire: the renderer was added after MeshFirePlugin, so flames are not \
                 drawn; add MeshFirePlugin after DefaultPlugins"
            );
        }
    }
}

/// Set when the plugin was built in an app without a renderer (yet).
#[derive(Resource)]
struct NoRendererAtBuild;

/// The look of the flames and their light (a resource; change it at any time).
#[derive(Resource, Clone, Debug, Reflect)]
#[reflect(Resource)]
pub struct FlameRenderSettings {
    /// Emissive strength of the hottest flames (1: the colour ramp as is).
    pub glow: f32,
    /// Colour of smoke.
    pub smoke_color: Color,
    /// Opacity of a cold, full-mass particle's smoke (0: no smoke).
    pub smoke_opacity: f32,
    /// How much a billboard grows as its particle cools (smoke billows): 1.5 makes a cold
    /// one 2.5 times its hot size.
    pub smoke_growth: f32,
    /// Depth (metres) over which a billboard fades out where it meets a surface, so flames
    /// do not end in a hard line against the ground. Needs a depth prepass on the camera
    /// (`DepthPrepass`); without one billboards are drawn whole.
    pub soft_edge: f32,
    /// Point lights at the hottest flames, at most (0: none).
    pub max_lights: usize,
    /// Size of the cubes flames are gathered in for one light, metres.
    pub light_cell: f32,
    /// Light intensity (lumens) per unit of a cluster's heat (temperature × mass summed).
    pub light_per_heat: f32,
    /// The most intensity one light gets, lumens.
    pub max_light_intensity: f32,
    /// Range of each light, metres.
    pub light_range: f32,
}

impl Default for FlameRenderSettings {
    fn default() -> Self {
        Self {
            glow: 1.6,
            smoke_color: Color::srgb(0.12, 0.11, 0.1),
            smoke_opacity: 0.35,
            smoke_growth: 1.5,
            soft_edge: 0.1,
            max_lights: 8,
            light_cell: 1.5,
            light_per_heat: 1500.0,
            max_light_intensity: 400_000.0,
            light_range: 8.0,
        }
    }
}

/// The flames' material: the particle buffer and the look (module docs).
#[derive(Asset, TypePath, AsBindGroup, Debug, Clone)]
pub struct FlameMaterial {
    /// Header (live count) and particle records, written by the render world each frame.
    #[storage(0, read_only)]
    pub particles: Handle<ShaderBuffer>,
    /// Glow and smoke parameters.
    #[uniform(1)]
    pub look: FlameLook,
    /// Each flame style's colours and smoke ([`mesh_fire::FlameStyle`], one per
    /// [`crate::FlameEmitter`] look), indexed by the particles' style.
    #[uniform(2)]
    pub styles: FlameStyleLooks,
}

/// One flame style as the shader draws it.
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct FlameStyleLook {
    /// The colour ramp (rgb; a unused) at temperatures 0, ¼, ½, ¾, 1.
    pub ramp: [Vec4; 5],
    /// x: smoke amount (times [`FlameRenderSettings::smoke_opacity`]).
    pub smoke: Vec4,
}

/// The style table, [`mesh_fire::MAX_FLAME_STYLES`] looks (`flames.wgsl` declares as many).
#[derive(Clone, Copy, Debug, PartialEq, ShaderType)]
pub struct FlameStyleLooks {
    /// By style id.
    pub styles: [FlameStyleLook; 64],
}

const _: () = assert!(
    mesh_fire::MAX_FLAME_STYLES == 64,
    "flames.wgsl's style table"
);

impl FlameStyleLooks {
    /// The looks of `styles` (the rest as style 0).
    fn of(styles: &[mesh_fire::FlameStyle]) -> Self {
        let look = |s: &mesh_fire::FlameStyle| FlameStyleLook {
            ramp: s.ramp.0.map(|[r, g, b]| Vec4::new(r, g, b, 1.0)),
            smoke: Vec4::new(s.smoke, 0.0, 0.0, 0.0),
        };
        let first = styles.first().copied().unwrap_or_default();
        let mut out = Self {
            styles: [look(&first); 64],
        };
        for (slot, s) in out.styles.iter_mut().zip(styles) {
            *slot = look(s);
        }
        out
    }
}

/// [`FlameMaterial`]'s uniform, from [`FlameRenderSettings`].
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct FlameLook {
    /// x: glow; y: smoke growth; z: soft edge.
    pub glow: Vec4,
    /// rgb: smoke colour (linear); a: smoke opacity.
    pub smoke: Vec4,
}

impl FlameLook {
    fn from_settings(s: &FlameRenderSettings) -> Self {
        let smoke = s.smoke_color.to_linear();
        Self {
            glow: Vec4::new(s.glow, s.smoke_growth, s.soft_edge, 0.0),
            smoke: Vec4::new(smoke.red, smoke.green, smoke.blue, s.smoke_opacity),
        }
    }
}

impl Material for FlameMaterial {
    fn vertex_shader() -> ShaderRef {
        flames_shader()
    }

    fn fragment_shader() -> ShaderRef {
        flames_shader()
    }

    fn alpha_mode(&self) -> AlphaMode {
        AlphaMode::Premultiplied
    }

    fn enable_prepass() -> bool {
        false
    }

    fn enable_shadows() -> bool {
        false
    }
}

fn flames_shader() -> ShaderRef {
    ShaderRef::Path(AssetPath::from_path_buf(embedded_path!("flames.wgsl")).with_source("embedded"))
}

/// Packed particles, handed to the render world, which writes them to the GPU. Each side
/// packs or uploads from a buffer of its own and only swaps buffers under the lock, so
/// with pipelined rendering the main world's packing never waits for an upload (at 1M
/// particles each copies 32 MB).
#[derive(Resource, Clone, Default)]
struct FlameStaging(Arc<Mutex<Staged>>);

#[derive(Default)]
struct Staged {
    /// The GPU buffer's asset, once made.
    buffer: Option<AssetId<ShaderBuffer>>,
    /// Header and records of the newest frame packed (or, once taken, a spare buffer).
    bytes: Vec<u8>,
    /// Whether `bytes` holds a frame not uploaded yet.
    fresh: bool,
}

/// Whether particle positions are carried ahead by the fixed clock's overstep.
#[derive(Resource, Clone, Copy)]
struct FlameLead {
    fixed: bool,
}

/// The drawing entity and its assets, made the first frame.
#[derive(Component)]
struct FlameDrawer {
    material: Handle<FlameMaterial>,
    capacity: usize,
}

/// One mesh of `capacity` quads; each vertex is `(corner x, corner y, particle index)`.
fn billboard_mesh(capacity: usize) -> Mesh {
    let mut positions = Vec::with_capacity(capacity * 4);
    let mut indices = Vec::with_capacity(capacity * 6);
    for i in 0..capacity as u32 {
        let k = i as f32;
        positions.extend([
            [-1.0, -1.0, k],
            [1.0, -1.0, k],
            [1.0, 1.0, k],
            [-1.0, 1.0, k],
        ]);
        let b = 4 * i;
        indices.extend([b, b + 1, b + 2, b, b + 2, b + 3]);
    }
    Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::RENDER_WORLD,
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
    .with_inserted_indices(Indices::U32(indices))
}

/// Packs the live particles for the render world; makes the drawing entity the first time;
/// passes style changes on to the material.
#[allow(clippy::too_many_arguments)]
fn pack_flames(
    mut commands: Commands,
    flames: Res<FireFlames>,
    fire_settings: Res<FireSettings>,
    settings: Res<FlameRenderSettings>,
    lead: Res<FlameLead>,
    fixed: Res<Time<Fixed>>,
    fire_time: Res<Time<Fire>>,
    staging: Res<FlameStaging>,
    drawer: Query<&FlameDrawer>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut buffers: ResMut<Assets<ShaderBuffer>>,
    mut materials: ResMut<Assets<FlameMaterial>>,
    mut shown_styles: Local<Vec<mesh_fire::FlameStyle>>,
    mut packed: Local<Vec<u8>>,
) {
    let styles = flames.flames().styles();
    let capacity = match drawer.single() {
        Ok(d) => {
            let restyled = *shown_styles != styles;
            if (settings.is_changed() || restyled)
                && let Some(mut m) = materials.get_mut(&d.material)
            {
                m.look = FlameLook::from_settings(&settings);
                m.styles = FlameStyleLooks::of(styles);
                shown_styles.clear();
                shown_styles.extend_from_slice(styles);
            }
            d.capacity
        }
        // Made when the first flames fly: an app that never burns anything keeps no
        // particle buffer or quad mesh.
        Err(_) if flames.particles().is_empty() => return,
        Err(_) => {
            let capacity = fire_settings.flames.capacity.max(1);
            let buffer = buffers.add(ShaderBuffer::with_size(
                HEADER_BYTES + capacity * PARTICLE_BYTES,
                RenderAssetUsages::RENDER_WORLD,
            ));
            let material = materials.add(FlameMaterial {
                particles: buffer.clone(),
                look: FlameLook::from_settings(&settings),
                styles: FlameStyleLooks::of(styles),
            });
            shown_styles.clear();
            shown_styles.extend_from_slice(styles);
            commands.spawn((
                Name::new("Fire flames"),
                Mesh3d(meshes.add(billboard_mesh(capacity))),
                MeshMaterial3d(material.clone()),
                // The quads' bounds mean nothing: they are placed in the shader.
                NoFrustumCulling,
                Transform::IDENTITY,
                FlameDrawer { material, capacity },
            ));
            if let Ok(mut staged) = staging.0.lock() {
                staged.buffer = Some(buffer.id());
            }
            capacity
        }
    };
    let ahead = if lead.fixed && !fire_time.is_paused() {
        fixed.overstep().as_secs_f32() * fire_time.relative_speed() as f32
    } else {
        0.0
    };
    // (A large pool is packed in runs on Bevy's compute pool; the bytes are the same.)
    let jobs = bevy::tasks::ComputeTaskPool::try_get().map_or(1, |pool| pool.thread_num());
    flame_view::pack_particles_on(
        flames.particles(),
        ahead,
        capacity,
        &mut packed,
        &crate::pools::ComputePoolJobs,
        jobs,
    );
    if let Ok(mut staged) = staging.0.lock() {
        std::mem::swap(&mut staged.bytes, &mut *packed);
        staged.fresh = true;
    }
}

/// Render world: writes this frame's particles into the GPU buffer (no allocation: the
/// buffer was made once at full capacity).
fn upload_flames(
    staging: Res<FlameStaging>,
    buffers: Res<RenderAssets<GpuShaderBuffer>>,
    queue: Res<RenderQueue>,
    mut uploading: Local<Vec<u8>>,
) {
    let buffer = {
        let Ok(mut staged) = staging.0.lock() else {
            return;
        };
        if !staged.fresh {
            return;
        }
        let Some(buffer) = staged.buffer.and_then(|id| buffers.get(id)) else {
            return;
        };
        std::mem::swap(&mut staged.bytes, &mut *uploading);
        staged.fresh = false;
        buffer
    };
    let len = uploading.len().min(buffer.buffer.size() as usize);
    if len >= HEADER_BYTES {
        queue.write_buffer(&buffer.buffer, 0, &uploading[..len]);
    }
}

/// A point light of the fire's pool.
#[derive(Component)]
struct FireLight;

/// Places the pool of fire lights at the hottest flames; lights with no flames go dark.
fn place_fire_lights(
    mut commands: Commands,
    flames: Res<FireFlames>,
    settings: Res<FlameRenderSettings>,
    mut lights: Query<(&mut PointLight, &mut Transform), With<FireLight>>,
    mut scratch: Local<(ClusterScratch, Vec<LightCluster>)>,
) {
    let (grid, clusters) = &mut *scratch;
    flame_view::hottest_clusters(
        flames.particles(),
        flames.flames().styles(),
        settings.light_cell,
        settings.max_lights,
        grid,
        clusters,
    );
    let mut next = clusters.iter();
    let mut have = 0;
    for (mut light, mut at) in &mut lights {
        have += 1;
        match next.next() {
            Some(c) => {
                aim_light(&mut light, c, &settings);
                at.translation = c.position;
            }
            None => light.intensity = 0.0,
        }
    }
    // The pool grows to the most lights ever needed, once each.
    for c in next.take(settings.max_lights.saturating_sub(have)) {
        let mut light = PointLight {
            shadow_maps_enabled: false,
            ..default()
        };
        aim_light(&mut light, c, &settings);
        commands.spawn((
            Name::new("Fire light"),
            FireLight,
            light,
            Transform::from_translation(c.position),
        ));
    }
}

/// Colour, intensity and range of a fire light for cluster `c`.
fn aim_light(light: &mut PointLight, c: &LightCluster, settings: &FlameRenderSettings) {
    let [r, g, b] = c.colour;
    light.color = Color::linear_rgb(r, g, b);
    light.intensity = (c.heat * settings.light_per_heat).min(settings.max_light_intensity);
    light.range = settings.light_range;
}
