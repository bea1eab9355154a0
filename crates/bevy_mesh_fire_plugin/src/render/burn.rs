//! The burnt-surface material: [`BurnMaterial`], a [`StandardMaterial`] extended with the
//! burn, so a game keeps its own textures and PBR look while the ground chars and glows.
//!
//! # How it draws
//! Each vertex of the entity's mesh has a 16-byte record in a storage buffer of its own:
//! arrival time, burn-out time and darkening ([`mesh_fire::BurnState`]). The vertex shader
//! reads its record and the fire time (a uniform) and hands the fragment shader the char
//! level and the ember glow; the fragment shader darkens the base colour towards
//! [`crate::Flammable::charred_color`] and adds [`crate::Flammable::ember_color`] light
//! where the ground burns, fading as its fuel is spent, both broken up by a value noise
//! ([`BurnLook::noise_scale`], [`BurnLook::noise_strength`]) so a coarse mesh does not show
//! its vertices. The glowing band moves every frame with the fire time alone.
//!
//! # What is uploaded
//! After a front step, only the records that changed (the vertices the front passed or
//! darkened) are written into the GPU buffer, in runs, with `RenderQueue::write_buffer`; the
//! mesh is never copied nor re-uploaded. Each frame a burning entity's material uniform
//! (48 bytes: the fire time) is written while its fire time moves. For a 100,000-vertex mesh that is about 16 bytes
//! per vertex the front passed in the step, against the vertex-colour path's whole vertex
//! buffer (4.0 MB with positions, normals and colours) at every front step.
//!
//! # Using it
//! Give a flammable entity `MeshMaterial3d<BurnMaterial>` instead of
//! `MeshMaterial3d<StandardMaterial>` ([`burn_material`] wraps a `StandardMaterial`). The
//! plugin gives each such entity its own copy of the material and its own burn buffer once
//! its surface is ready, and leaves its mesh's vertex colours alone. Entities with any
//! other material keep the vertex-colour path. The material's vertex shader has no skinning
//! or morph targets (fire burns static meshes), and it draws in the forward pass.

use std::sync::{Arc, Mutex};

use bevy::asset::{AssetPath, RenderAssetUsages, embedded_path};
use bevy::pbr::{ExtendedMaterial, MaterialExtension};
use bevy::prelude::*;
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::{AsBindGroup, ShaderType};
use bevy::render::renderer::RenderQueue;
use bevy::render::storage::{GpuShaderBuffer, ShaderBuffer};
use bevy::shader::ShaderRef;

use crate::clock::Fire;
use crate::components::{Burning, Flammable};
use crate::settings::FireSettings;
use crate::surfaces::FireBody;
use crate::visuals::{ShadedBurn, burn_records};

/// A `StandardMaterial` that shows the burn itself (module docs).
pub type BurnMaterial = ExtendedMaterial<StandardMaterial, BurnExtension>;

/// `base` with the burn on it, for `MeshMaterial3d<BurnMaterial>`.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::render::{BurnMaterial, burn_material};
/// let material: BurnMaterial = burn_material(StandardMaterial {
///     base_color: Color::srgb(0.4, 0.3, 0.2),
///     ..default()
/// });
/// assert!(material.extension.look.noise_strength > 0.0);
/// ```
pub fn burn_material(base: StandardMaterial) -> BurnMaterial {
    ExtendedMaterial {
        base,
        extension: BurnExtension::default(),
    }
}

/// The burn part of a [`BurnMaterial`].
#[derive(Asset, AsBindGroup, Reflect, Debug, Clone, Default)]
pub struct BurnExtension {
    /// The look, and the fire time (kept by the plugin).
    #[uniform(100)]
    pub look: BurnLook,
    /// One record per mesh vertex (arrival, burn-out, darkening, unused), made and written
    /// by the plugin; the default handle is an empty burn.
    #[storage(101, read_only)]
    pub burn: Handle<ShaderBuffer>,
}

/// How a [`BurnMaterial`] shows the burn. The plugin sets the colours from the entity's
/// [`Flammable`] and the fire time every frame; the rest is the game's.
#[derive(Clone, Copy, Debug, Reflect, ShaderType)]
pub struct BurnLook {
    /// What fully charred ground multiplies the base colour by (linear; from
    /// [`Flammable::charred_color`]).
    pub charred: LinearRgba,
    /// The light burning ground gives off (linear; from [`Flammable::ember_color`]).
    pub ember: LinearRgba,
    /// Strength of that light (1: the ember colour as emitted light).
    pub ember_strength: f32,
    /// Cells of the noise per metre.
    pub noise_scale: f32,
    /// How much the noise varies the char and the glow (0: the per-vertex values).
    pub noise_strength: f32,
    /// The fire time of the burn shown (kept by the plugin; below zero nothing glows).
    pub fire_time: f32,
}

impl Default for BurnLook {
    fn default() -> Self {
        let flammable = Flammable::default();
        Self {
            charred: flammable.charred_color.to_linear(),
            ember: flammable.ember_color.to_linear(),
            ember_strength: 2.0,
            noise_scale: 6.0,
            noise_strength: 0.6,
            fire_time: -1.0,
        }
    }
}

impl MaterialExtension for BurnExtension {
    fn vertex_shader() -> ShaderRef {
        burn_shader()
    }

    fn fragment_shader() -> ShaderRef {
        burn_shader()
    }
}

fn burn_shader() -> ShaderRef {
    ShaderRef::Path(AssetPath::from_path_buf(embedded_path!("burn.wgsl")).with_source("embedded"))
}

/// A record of one vertex: arrival, burn-out, darkening, unused (what `burn.wgsl` reads).
const RECORD_BYTES: usize = 16;

/// Unchanged records between two changed runs that are written over rather than split.
const RUN_GAP: usize = 16;

/// The burn shown by one entity's [`BurnMaterial`] (its own copy of the material).
#[derive(Component)]
pub(crate) struct BurnShading {
    material: Handle<BurnMaterial>,
    buffer: Handle<ShaderBuffer>,
    /// Records on the GPU (after the writes staged so far).
    shown: Vec<[f32; 4]>,
    /// Records of the latest state (scratch).
    next: Vec<[f32; 4]>,
    shown_steps: u64,
    shown_revision: u32,
    /// Fire time of the shown state, and the fire clock when it was shown.
    shown_time: f32,
    shown_at: f64,
}

/// Frames a staged write waits for its buffer to be prepared before it is dropped (the
/// buffer's entity is gone).
const WRITE_PATIENCE: u8 = 4;

/// Writes staged for the render world.
#[derive(Resource, Clone, Default)]
pub(crate) struct BurnStaging(Arc<Mutex<StagedBurn>>);

#[derive(Default)]
pub(crate) struct StagedBurn {
    writes: Vec<StagedWrite>,
    bytes: Vec<u8>,
}

/// Records for one run of a buffer: `range` of the staged bytes, at `offset` in the buffer.
struct StagedWrite {
    buffer: AssetId<ShaderBuffer>,
    offset: u64,
    range: std::ops::Range<usize>,
    /// Frames it waited for its buffer.
    waited: u8,
}

fn record_bytes(records: &[[f32; 4]], out: &mut Vec<u8>) {
    for r in records {
        for c in r {
            out.extend_from_slice(&c.to_le_bytes());
        }
    }
}

/// Registers the burn material's systems (from the flame renderer's plugin).
pub(crate) fn build(app: &mut App) {
    bevy::asset::embedded_asset!(app, "burn.wgsl");
    let staging = BurnStaging::default();
    app.add_plugins(MaterialPlugin::<BurnMaterial>::default())
        .register_type::<BurnExtension>()
        .insert_resource(staging.clone())
        .add_systems(
            PostUpdate,
            (adopt_burn_materials, write_burn)
                .chain()
                .in_set(crate::FireSystems::Writeback)
                .before(crate::visuals::sync_burn_colors),
        );
    // The default handle: an empty burn (one record that never burns) for materials no
    // flammable entity has adopted.
    let mut empty = Vec::new();
    record_bytes(&[[f32::MAX, f32::MAX, 0.0, 0.0]], &mut empty);
    let _ = app
        .world_mut()
        .resource_mut::<Assets<ShaderBuffer>>()
        .insert(
            &Handle::<ShaderBuffer>::default(),
            ShaderBuffer::new(&empty, RenderAssetUsages::RENDER_WORLD),
        );
    if let Some(render) = app.get_sub_app_mut(bevy::render::RenderApp) {
        render.insert_resource(staging).add_systems(
            bevy::render::Render,
            upload_burn
                .in_set(bevy::render::RenderSystems::PrepareResources)
                .after(bevy::render::RenderSystems::PrepareAssets),
        );
    }
}

/// Gives each flammable entity drawn with a [`BurnMaterial`] its own copy of the material
/// and a burn buffer of its mesh's vertices, once its surface is ready.
#[allow(clippy::type_complexity)] // Bevy queries
fn adopt_burn_materials(
    mut commands: Commands,
    fire_time: Res<Time<Fire>>,
    bodies: Query<
        (Entity, &FireBody, &MeshMaterial3d<BurnMaterial>, &Flammable),
        Without<BurnShading>,
    >,
    mut materials: ResMut<Assets<BurnMaterial>>,
    mut buffers: ResMut<Assets<ShaderBuffer>>,
) {
    for (entity, body, material, flammable) in &bodies {
        let (Some(sim), Some(source)) = (body.sim.here(), materials.get(&material.0)) else {
            continue;
        };
        let mut own = source.clone();
        let mut shown = Vec::new();
        burn_records(sim, &mut shown);
        let mut bytes = Vec::with_capacity(shown.len() * RECORD_BYTES);
        record_bytes(&shown, &mut bytes);
        let buffer = buffers.add(ShaderBuffer::new(&bytes, RenderAssetUsages::RENDER_WORLD));
        own.extension.burn = buffer.clone();
        own.extension.look.charred = flammable.charred_color.to_linear();
        own.extension.look.ember = flammable.ember_color.to_linear();
        own.extension.look.fire_time = sim.time();
        let own = materials.add(own);
        commands.entity(entity).insert((
            MeshMaterial3d(own.clone()),
            ShadedBurn,
            BurnShading {
                material: own,
                buffer,
                shown,
                next: Vec::new(),
                shown_steps: sim.steps(),
                shown_revision: body.revision,
                shown_time: sim.time(),
                shown_at: fire_time.elapsed_secs_f64(),
            },
        ));
    }
}

/// After each front step, stages the records that changed (those a background step
/// painted when it lands, or read from the simulation); every frame, moves each burning
/// entity's fire time on (up to one front step past the state shown: the next step's state
/// takes over from there).
#[allow(clippy::type_complexity)] // Bevy queries
fn write_burn(
    settings: Res<FireSettings>,
    fire_time: Res<Time<Fire>>,
    staging: Res<BurnStaging>,
    mut bodies: Query<
        (&mut FireBody, &mut BurnShading, Ref<Flammable>),
        Or<(With<Burning>, Changed<FireBody>, Changed<Flammable>)>,
    >,
    mut materials: ResMut<Assets<BurnMaterial>>,
) {
    let Ok(mut staged) = staging.0.lock() else {
        return;
    };
    let now = fire_time.elapsed_secs_f64();
    for (mut body, mut shading, flammable) in &mut bodies {
        let shading = &mut *shading;
        if let Some(landed) = next_records(&mut body, shading) {
            stage_changes(&shading.buffer, &shading.shown, &shading.next, &mut staged);
            std::mem::swap(&mut shading.shown, &mut shading.next);
            shading.shown_revision = body.revision;
            shading.shown_at = now;
            if landed {
                // (The old records are the next step's to paint into.)
                body.sim.spare_colors = std::mem::take(&mut shading.next);
            }
        }
        continue_look(shading, &flammable, &settings, now, &mut materials);
    }
}

/// Puts the burn to show into `shading.next` if there is a new one: what a background step
/// landed with (returns `Some(true)`), or the simulation's after a step or a change here
/// (`Some(false)`).
fn next_records(body: &mut Mut<FireBody>, shading: &mut BurnShading) -> Option<bool> {
    // (Read first: bodies with nothing new are not marked changed.)
    if body.sim.landed_colors.is_some() {
        let (steps, records) = body.sim.landed_colors.take()?;
        shading.next = records;
        shading.shown_steps = steps;
        shading.shown_time = body.sim.landed_time;
        return Some(true);
    }
    let sim = body.sim.here().filter(|_| !body.sim.landing())?;
    if sim.steps() == shading.shown_steps && body.revision == shading.shown_revision {
        return None;
    }
    burn_records(sim, &mut shading.next);
    shading.shown_steps = sim.steps();
    shading.shown_time = sim.time();
    Some(false)
}

/// Moves the entity's fire time on (and its colours, if its [`Flammable`] changed),
/// writing its material only when either changed.
fn continue_look(
    shading: &BurnShading,
    flammable: &Ref<Flammable>,
    settings: &FireSettings,
    now: f64,
    materials: &mut Assets<BurnMaterial>,
) {
    let ahead = (now - shading.shown_at).clamp(0.0, settings.max_front_step.as_secs_f64());
    let fire_time = shading.shown_time + ahead as f32;
    // (A material written is prepared again: not when nothing moved, paused or capped.)
    let same = materials
        .get(&shading.material)
        .is_some_and(|m| m.extension.look.fire_time == fire_time);
    if same && !flammable.is_changed() {
        return;
    }
    if let Some(mut material) = materials.get_mut(&shading.material) {
        let look = &mut material.extension.look;
        look.fire_time = fire_time;
        look.charred = flammable.charred_color.to_linear();
        look.ember = flammable.ember_color.to_linear();
    }
}

/// Stages the runs of records where `shown` and `next` differ (runs closer than
/// [`RUN_GAP`] are written as one).
fn stage_changes(
    buffer: &Handle<ShaderBuffer>,
    shown: &[[f32; 4]],
    next: &[[f32; 4]],
    staged: &mut StagedBurn,
) {
    let mut i = 0;
    while i < next.len() {
        if shown.get(i) == Some(&next[i]) {
            i += 1;
            continue;
        }
        let start = i;
        let mut end = i + 1;
        let mut same = 0;
        i += 1;
        while i < next.len() && same < RUN_GAP {
            if shown.get(i) == Some(&next[i]) {
                same += 1;
            } else {
                same = 0;
                end = i + 1;
            }
            i += 1;
        }
        let from = staged.bytes.len();
        record_bytes(&next[start..end], &mut staged.bytes);
        staged.writes.push(StagedWrite {
            buffer: buffer.id(),
            offset: (start * RECORD_BYTES) as u64,
            range: from..staged.bytes.len(),
            waited: 0,
        });
    }
}

/// Render world: writes the staged runs into their GPU buffers (a buffer not prepared yet
/// keeps its writes for a few frames).
fn upload_burn(
    staging: Res<BurnStaging>,
    buffers: Res<RenderAssets<GpuShaderBuffer>>,
    queue: Res<RenderQueue>,
) {
    let Ok(mut staged) = staging.0.lock() else {
        return;
    };
    let StagedBurn { writes, bytes } = &mut *staged;
    writes.retain_mut(|w| {
        let Some(gpu) = buffers.get(w.buffer) else {
            w.waited += 1;
            return w.waited < WRITE_PATIENCE;
        };
        if w.offset + w.range.len() as u64 <= gpu.buffer.size() {
            queue.write_buffer(&gpu.buffer, w.offset, &bytes[w.range.clone()]);
        }
        false
    });
    if writes.is_empty() {
        bytes.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn staged_runs(shown: &[[f32; 4]], next: &[[f32; 4]]) -> Vec<(u64, usize)> {
        let mut staged = StagedBurn::default();
        stage_changes(&Handle::default(), shown, next, &mut staged);
        staged
            .writes
            .iter()
            .map(|w| (w.offset, w.range.len()))
            .collect()
    }

    #[test]
    fn only_the_records_that_changed_are_written_in_runs() {
        let shown = vec![[0.0; 4]; 100];
        let mut next = shown.clone();
        assert!(staged_runs(&shown, &next).is_empty(), "nothing changed");
        next[3] = [1.0; 4];
        next[5] = [1.0; 4];
        next[60] = [1.0; 4];
        // 3..6 in one run (the gap of one is written over), 60 alone.
        assert_eq!(
            staged_runs(&shown, &next),
            [(3 * 16, 3 * 16), (60 * 16, 16)]
        );
    }
}
