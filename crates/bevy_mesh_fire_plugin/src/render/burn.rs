//! The burnt-surface material: [`BurnMaterial`], a [`StandardMaterial`] extended with the
//! burn, so a game keeps its own textures and PBR look while the ground chars and glows.
//!
//! # How it draws
//! Every burn material reads one storage buffer, the burn buffer (at the default
//! `Handle<ShaderBuffer>`, where [`BurnExtension::burn`] points). Record 0 is the fire time
//! now. Each entity drawn with a burn material gets a slot in it when it first burns, and
//! its [`MeshTag`] says where: a header (the fire time of the burn shown, when it was
//! shown, how far it may be carried on, the vertex count), the entity's charred and ember
//! colours ([`crate::Flammable::charred_color`], [`crate::Flammable::ember_color`]), then a
//! 16-byte record per mesh vertex: arrival time, burn-out time and darkening
//! ([`mesh_fire::BurnState`]). An entity with tag 0 (not lit yet) is drawn unburnt.
//!
//! The vertex shader reads its record and the fire time and hands the fragment shader the
//! char level and the ember glow; the fragment shader darkens the base colour towards the
//! charred colour and adds ember light where the ground burns, fading as its fuel is spent,
//! both broken up by a value noise ([`BurnLook::noise_scale`], [`BurnLook::noise_strength`])
//! so a coarse mesh does not show its vertices. The glowing band moves every frame with the
//! fire time alone.
//!
//! Entities keep the game's material: props that share a mesh and a material still share
//! one bind group and are drawn in one batch, burning or not, and no material is prepared
//! again while they burn.
//!
//! # What is uploaded
//! After a front step, only the records that changed (the vertices the front passed or
//! darkened) and the entity's header are written into the burn buffer, in runs, with
//! `RenderQueue::write_buffer`; the mesh is never copied nor re-uploaded. Each frame the
//! fire time (16 bytes, for every entity at once) is written while it moves. For a
//! 100,000-vertex mesh that is about 16 bytes per vertex the front passed in the step,
//! against the vertex-colour path's whole vertex buffer (4.0 MB with positions, normals and
//! colours) at every front step. When the slots outgrow the buffer it is made again at
//! twice the size (rare: it only grows).
//!
//! # Using it
//! Give a flammable entity `MeshMaterial3d<BurnMaterial>` instead of
//! `MeshMaterial3d<StandardMaterial>` ([`burn_material`] wraps a `StandardMaterial`); many
//! entities may share one. The plugin leaves its mesh's vertex colours alone and sets its
//! [`MeshTag`] (so a game's own tag on such an entity is overwritten). Entities with any
//! other material keep the vertex-colour path. The material's vertex shader has no skinning
//! or morph targets (fire burns static meshes), and it draws in the forward pass.

use std::sync::{Arc, Mutex};

use bevy::asset::{AssetPath, RenderAssetUsages, embedded_path};
use bevy::mesh::MeshTag;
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
    /// The look.
    #[uniform(100)]
    pub look: BurnLook,
    /// The burn buffer (module docs). Leave it at the default handle: the plugin keeps the
    /// burn of every entity there.
    #[storage(101, read_only)]
    pub burn: Handle<ShaderBuffer>,
}

/// How a [`BurnMaterial`] shows the burn (the colours are each entity's [`Flammable`]'s).
#[derive(Clone, Copy, Debug, Reflect, ShaderType)]
pub struct BurnLook {
    /// Strength of the ember light (1: [`Flammable::ember_color`] as emitted light).
    pub ember_strength: f32,
    /// Cells of the noise per metre.
    pub noise_scale: f32,
    /// How much the noise varies the char and the glow (0: the per-vertex values).
    pub noise_strength: f32,
}

impl Default for BurnLook {
    fn default() -> Self {
        Self {
            ember_strength: 2.0,
            noise_scale: 6.0,
            noise_strength: 0.6,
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

/// A record: four `f32`s (what `burn.wgsl` reads).
type Record = [f32; 4];

/// Bytes of a record.
const RECORD_BYTES: usize = 16;

/// Records before an entity's vertices in its slot: header, charred and ember colours.
const SLOT_HEADER: usize = 3;

/// Records the burn buffer is first made with (it doubles when the slots outgrow it).
const FIRST_CAPACITY: usize = 4096;

/// Unchanged records between two changed runs that are written over rather than split.
const RUN_GAP: usize = 16;

/// The burn buffer's records as the GPU will hold them once the staged writes are done,
/// and the slots in it.
#[derive(Resource)]
pub(crate) struct BurnBuffer {
    /// Record 0 (the fire time), then the slots and the free runs between them.
    mirror: Vec<Record>,
    /// Records the GPU buffer holds.
    capacity: usize,
    /// Free runs `(start, len)`, in order of start, none touching another.
    free: Vec<(usize, usize)>,
    /// The GPU buffer must be made again from the mirror (it grew) this frame.
    remake: bool,
    /// The materials must be prepared again (the buffer was made again last frame).
    rebind: bool,
}

impl Default for BurnBuffer {
    fn default() -> Self {
        Self {
            mirror: vec![[-1.0, 0.0, 0.0, 0.0]],
            capacity: FIRST_CAPACITY,
            free: Vec::new(),
            remake: false,
            rebind: false,
        }
    }
}

impl BurnBuffer {
    /// A run of `len` records: the first free run that fits (first fit, so the layout
    /// depends only on the order of requests), else at the end, growing the GPU buffer
    /// when it no longer fits.
    fn allocate(&mut self, len: usize) -> usize {
        if let Some(k) = self.free.iter().position(|&(_, n)| n >= len) {
            let (start, n) = self.free[k];
            if n == len {
                self.free.remove(k);
            } else {
                self.free[k] = (start + len, n - len);
            }
            return start;
        }
        let start = self.mirror.len();
        self.mirror.resize(start + len, [0.0; 4]);
        if self.mirror.len() > self.capacity {
            self.capacity = (2 * self.capacity).max(self.mirror.len());
            self.remake = true;
        }
        start
    }

    /// Gives back the run at `start` of `len` records.
    fn release(&mut self, start: usize, len: usize) {
        let k = self.free.partition_point(|&(s, _)| s < start);
        self.free.insert(k, (start, len));
        // Joined with its neighbours where they touch.
        if k + 1 < self.free.len() && self.free[k].0 + self.free[k].1 == self.free[k + 1].0 {
            self.free[k].1 += self.free[k + 1].1;
            self.free.remove(k + 1);
        }
        if k > 0 && self.free[k - 1].0 + self.free[k - 1].1 == self.free[k].0 {
            self.free[k - 1].1 += self.free[k].1;
            self.free.remove(k);
        }
    }

    /// Writes `next` at `start`, staging the runs that differ from what is there.
    fn write(&mut self, start: usize, next: &[Record], staged: &mut StagedBurn) {
        let Some(shown) = self.mirror.get_mut(start..start + next.len()) else {
            return;
        };
        stage_changes(start, shown, next, staged);
        shown.copy_from_slice(next);
    }

    /// The GPU buffer's bytes: the mirror, then zeros up to the capacity.
    fn bytes(&self) -> Vec<u8> {
        let mut bytes = Vec::with_capacity(self.capacity * RECORD_BYTES);
        record_bytes(&self.mirror, &mut bytes);
        bytes.resize(self.capacity * RECORD_BYTES, 0);
        bytes
    }
}

/// A burning entity's slot in the burn buffer, and the burn it shows.
#[derive(Component)]
pub(crate) struct BurnSlot {
    /// Index of its header record (its mesh tag).
    start: usize,
    /// Records: header and colours, then one per vertex.
    len: usize,
    /// Records of the latest state (scratch).
    next: Vec<Record>,
    shown_steps: u64,
    shown_revision: u32,
    /// Fire time of the shown state, and the fire clock when it was shown.
    shown_time: f32,
    shown_at: f64,
}

/// Writes staged for the render world.
#[derive(Resource, Clone, Default)]
pub(crate) struct BurnStaging(Arc<Mutex<StagedBurn>>);

#[derive(Default)]
pub(crate) struct StagedBurn {
    writes: Vec<StagedWrite>,
    bytes: Vec<u8>,
}

/// Records for one run of the burn buffer: `range` of the staged bytes, at `offset`.
struct StagedWrite {
    offset: u64,
    range: std::ops::Range<usize>,
}

fn record_bytes(records: &[Record], out: &mut Vec<u8>) {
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
    let burn = BurnBuffer::default();
    let bytes = burn.bytes();
    app.add_plugins(MaterialPlugin::<BurnMaterial>::default())
        .register_type::<BurnExtension>()
        .insert_resource(staging.clone())
        .insert_resource(burn)
        .add_observer(release_slot)
        .add_systems(
            PostUpdate,
            (shade_burn, write_burn, write_fire_time, remake_burn_buffer)
                .chain()
                .in_set(crate::FireSystems::Writeback)
                .before(crate::visuals::sync_burn_colors),
        );
    let _ = app
        .world_mut()
        .resource_mut::<Assets<ShaderBuffer>>()
        .insert(
            &Handle::<ShaderBuffer>::default(),
            ShaderBuffer::new(&bytes, RenderAssetUsages::RENDER_WORLD),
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

/// Marks the flammable entities drawn with a [`BurnMaterial`] once their surface is ready:
/// their vertex colours are left alone, and background steps paint burn records for them.
#[allow(clippy::type_complexity)] // Bevy queries
fn shade_burn(
    mut commands: Commands,
    bodies: Query<(Entity, &FireBody), (With<MeshMaterial3d<BurnMaterial>>, Without<ShadedBurn>)>,
) {
    for (entity, body) in &bodies {
        if body.sim.here().is_some() {
            commands.entity(entity).insert(ShadedBurn);
        }
    }
}

/// After each front step, writes the records that changed (those a background step painted
/// when it lands, or read from the simulation) and the header into the entity's slot,
/// giving it one (and its mesh tag) when it first has a burn to show.
#[allow(clippy::type_complexity)] // Bevy queries
fn write_burn(
    mut commands: Commands,
    settings: Res<FireSettings>,
    fire_time: Res<Time<Fire>>,
    staging: Res<BurnStaging>,
    mut burn: ResMut<BurnBuffer>,
    mut bodies: Query<
        (Entity, &mut FireBody, Option<&mut BurnSlot>, Ref<Flammable>),
        (
            With<ShadedBurn>,
            Or<(With<Burning>, Changed<FireBody>, Changed<Flammable>)>,
        ),
    >,
) {
    let Ok(mut staged) = staging.0.lock() else {
        return;
    };
    let now = fire_time.elapsed_secs_f64();
    let cap = settings.max_front_step.as_secs_f32();
    for (entity, mut body, slot, flammable) in &mut bodies {
        let mut fresh = None;
        let slot = match slot {
            Some(slot) => slot.into_inner(),
            None => {
                // Unlit entities keep tag 0 (drawn unburnt) and no slot.
                let burnt = body.sim.landed_colors.is_some()
                    || body.sim.here().is_some_and(|sim| sim.steps() > 0);
                if !burnt {
                    continue;
                }
                fresh.insert(BurnSlot {
                    start: 0,
                    len: 0,
                    next: Vec::new(),
                    shown_steps: u64::MAX,
                    shown_revision: body.revision,
                    shown_time: 0.0,
                    shown_at: now,
                })
            }
        };
        let new_records = next_records(&mut body, slot);
        if let Some(landed) = new_records {
            let len = SLOT_HEADER + slot.next.len();
            if len != slot.len {
                // A first slot, or the mesh changed: a run of the right size.
                if slot.len > 0 {
                    burn.release(slot.start, slot.len);
                }
                slot.start = burn.allocate(len);
                slot.len = len;
                // (What the run held before means nothing: written whole.)
                burn.mirror[slot.start..slot.start + len].fill([f32::NAN; 4]);
                commands.entity(entity).insert(MeshTag(slot.start as u32));
            }
            let at = slot.start + SLOT_HEADER;
            burn.write(at, &slot.next, &mut staged);
            slot.shown_revision = body.revision;
            slot.shown_at = now;
            if landed {
                // (The old records are the next step's to paint into.)
                body.sim.spare_colors = std::mem::take(&mut slot.next);
            }
        }
        // (A slot still waiting for its first records, a step being about to land, has no
        // run yet.)
        if slot.len > 0 && (new_records.is_some() || flammable.is_changed()) {
            let header = slot_header(slot, &flammable, cap);
            burn.write(slot.start, &header, &mut staged);
        }
        if let Some(slot) = fresh {
            commands.entity(entity).insert(slot);
        }
    }
}

/// The first records of a slot: x the fire time of the burn shown, y the fire clock when
/// it was shown, z how far it may be carried on (one front step: the next step's state
/// takes over from there), w the vertex count (its bits); then the charred and ember
/// colours (linear).
fn slot_header(slot: &BurnSlot, flammable: &Flammable, cap: f32) -> [Record; SLOT_HEADER] {
    let vertices = (slot.len - SLOT_HEADER) as u32;
    let charred = flammable.charred_color.to_linear().to_f32_array();
    let ember = flammable.ember_color.to_linear().to_f32_array();
    [
        [
            slot.shown_time,
            slot.shown_at as f32,
            cap,
            f32::from_bits(vertices),
        ],
        charred,
        ember,
    ]
}

/// Puts the burn to show into `slot.next` if there is a new one: what a background step
/// landed with (returns `Some(true)`), or the simulation's after a step or a change here
/// (`Some(false)`).
fn next_records(body: &mut Mut<FireBody>, slot: &mut BurnSlot) -> Option<bool> {
    // (Read first: bodies with nothing new are not marked changed.)
    if body.sim.landed_colors.is_some() {
        let (steps, records) = body.sim.landed_colors.take()?;
        slot.next = records;
        slot.shown_steps = steps;
        slot.shown_time = body.sim.landed_time;
        return Some(true);
    }
    let sim = body.sim.here().filter(|_| !body.sim.landing())?;
    if sim.steps() == slot.shown_steps && body.revision == slot.shown_revision {
        return None;
    }
    burn_records(sim, &mut slot.next);
    slot.shown_steps = sim.steps();
    slot.shown_time = sim.time();
    Some(false)
}

/// Record 0: the fire time now, written when it moved.
fn write_fire_time(
    fire_time: Res<Time<Fire>>,
    staging: Res<BurnStaging>,
    mut burn: ResMut<BurnBuffer>,
) {
    let now = [fire_time.elapsed_secs_f64() as f32, 0.0, 0.0, 0.0];
    if burn.mirror[0] != now
        && let Ok(mut staged) = staging.0.lock()
    {
        burn.write(0, &[now], &mut staged);
    }
}

/// Makes the GPU buffer again, from the mirror, when the slots outgrew it; the materials
/// are prepared again the frame after, to bind the new one (Bevy prepares materials and
/// storage buffers in no set order: a material prepared beside the new buffer could keep
/// the old one).
fn remake_burn_buffer(
    staging: Res<BurnStaging>,
    mut burn: ResMut<BurnBuffer>,
    mut buffers: ResMut<Assets<ShaderBuffer>>,
    mut materials: ResMut<Assets<BurnMaterial>>,
) {
    if burn.rebind {
        burn.rebind = false;
        for _ in materials.iter_mut() {}
    }
    if !burn.remake {
        return;
    }
    burn.remake = false;
    burn.rebind = true;
    // (The new buffer holds every write staged so far.)
    if let Ok(mut staged) = staging.0.lock() {
        staged.writes.clear();
        staged.bytes.clear();
    }
    let _ = buffers.insert(
        &Handle::<ShaderBuffer>::default(),
        ShaderBuffer::new(&burn.bytes(), RenderAssetUsages::RENDER_WORLD),
    );
}

/// A slot is given back when its entity goes (or stops burning through the material).
fn release_slot(
    remove: On<Remove, BurnSlot>,
    slots: Query<&BurnSlot>,
    mut burn: ResMut<BurnBuffer>,
) {
    if let Ok(slot) = slots.get(remove.entity)
        && slot.len > 0
    {
        burn.release(slot.start, slot.len);
    }
}

/// Stages the runs of records where `shown` and `next` differ (runs closer than
/// [`RUN_GAP`] are written as one), for records from `start` on in the buffer.
fn stage_changes(start: usize, shown: &[Record], next: &[Record], staged: &mut StagedBurn) {
    let mut i = 0;
    while i < next.len() {
        if shown.get(i) == Some(&next[i]) {
            i += 1;
            continue;
        }
        let first = i;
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
        record_bytes(&next[first..end], &mut staged.bytes);
        staged.writes.push(StagedWrite {
            offset: ((start + first) * RECORD_BYTES) as u64,
            range: from..staged.bytes.len(),
        });
    }
}

/// Render world: writes the staged runs into the burn buffer (once it is prepared; a
/// write past its end, which a buffer being made again would not hold, is dropped).
fn upload_burn(
    staging: Res<BurnStaging>,
    buffers: Res<RenderAssets<GpuShaderBuffer>>,
    queue: Res<RenderQueue>,
) {
    let Some(gpu) = buffers.get(&Handle::<ShaderBuffer>::default()) else {
        return;
    };
    let Ok(mut staged) = staging.0.lock() else {
        return;
    };
    let StagedBurn { writes, bytes } = &mut *staged;
    for w in writes.drain(..) {
        if w.offset + w.range.len() as u64 <= gpu.buffer.size() {
            queue.write_buffer(&gpu.buffer, w.offset, &bytes[w.range.clone()]);
        }
    }
    bytes.clear();
}

#[cfg(test)]
mod tests {
    use super::*;

    fn staged_runs(shown: &[[f32; 4]], next: &[[f32; 4]]) -> Vec<(u64, usize)> {
        let mut staged = StagedBurn::default();
        stage_changes(0, shown, next, &mut staged);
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

    #[test]
    fn slots_are_reused_first_fit_and_the_buffer_grows_only_past_its_capacity() {
        let mut burn = BurnBuffer::default();
        let a = burn.allocate(100);
        let b = burn.allocate(50);
        let c = burn.allocate(100);
        assert_eq!((a, b, c), (1, 101, 151), "after the fire time, in order");
        assert!(!burn.remake);
        burn.release(b, 50);
        burn.release(a, 100);
        // The two freed runs joined: a run of 120 fits where they were.
        assert_eq!(burn.free, [(1, 150)]);
        assert_eq!(burn.allocate(120), 1);
        assert_eq!(burn.free, [(121, 30)]);
        burn.release(c, 100);
        assert_eq!(burn.free, [(121, 130)], "joined with the run before");
        // Past the capacity the buffer is made again at twice the size.
        let big = burn.allocate(FIRST_CAPACITY);
        assert_eq!(big, 251);
        assert!(burn.remake);
        assert_eq!(burn.capacity, 2 * FIRST_CAPACITY);
        assert_eq!(burn.bytes().len(), 2 * FIRST_CAPACITY * RECORD_BYTES);
    }

    #[test]
    fn a_write_stages_only_what_differs_from_the_mirror_and_keeps_it() {
        let mut burn = BurnBuffer::default();
        let at = burn.allocate(4);
        burn.mirror[at..at + 4].fill([f32::NAN; 4]);
        let mut staged = StagedBurn::default();
        let records = [[1.0; 4], [2.0; 4], [3.0; 4], [4.0; 4]];
        burn.write(at, &records, &mut staged);
        assert_eq!(staged.writes.len(), 1, "a fresh slot is written whole");
        assert_eq!(staged.writes[0].offset, (at * RECORD_BYTES) as u64);
        assert_eq!(staged.bytes.len(), 4 * RECORD_BYTES);
        let mut again = StagedBurn::default();
        burn.write(at, &records, &mut again);
        assert!(again.writes.is_empty(), "nothing changed");
        // Out of the mirror: nothing, no panic.
        burn.write(burn.mirror.len(), &records, &mut again);
        assert!(again.writes.is_empty());
    }
}
