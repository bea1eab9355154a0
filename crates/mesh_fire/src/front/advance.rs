//! Stage 2, the advance: every live sample moves along its straightest geodesic at the
//! speed law ([`super::speed`]), its front line claims the vertices it swept (burn
//! candidates), and samples on dead ground die (module docs of [`crate::sim`], steps 1–3).

use glam::Vec3;

use crate::burn::BurnState;
use crate::front::speed::SpeedLaw;
use crate::front::{Front, FrontId, NO_FRONT};
use crate::geodesic::{SurfaceTangent, TraceStop};
use crate::sim::{FireSim, MIN_FUEL, corner_weight, interpolate, point_position};
use crate::surface::{Surface, SurfacePoint};

/// A sample in a face its own front burnt dies when all three vertices burnt at least this
/// many steps (plus the time the sample needs to cross one spacing) before now; ground
/// ahead burnt by another front kills it at once. The delay keeps curvature and
/// lateral-span differences between neighbouring samples of one front (a slow upwind
/// sample beside fast ones) from killing a sample that is merely behind its neighbours.
pub const SELF_MERGE_STEPS: f32 = 4.0;

/// Farthest a sample moves in one step, in units of `h_max` (faster fronts are clamped, so
/// that no step can trace millions of edge crossings).
pub const MAX_ADVANCE_SPACINGS: f32 = 16.0;

/// Most edge and vertex crossings a sample may make in one step (on a sane mesh a sample
/// makes a handful): a pathological mesh (tiny faces next to huge ones) cannot make a step
/// take seconds. A sample that reaches it stops there and dies, like at a boundary.
pub const MAX_STEP_CROSSINGS: u32 = 4096;

/// Steps back a sample's front line claims the vertices it passed (module docs, step 2).
const CLAIM_STEPS: f32 = 2.0;

/// Widest lateral span of a sample's front line, in units of `h_max` (gaps wider than two
/// spacings are the relaxation's to fill).
const MAX_SPAN_SPACINGS: f32 = 1.5;

/// Narrowest lateral span of a sample's front line, in units of `h_max`.
const MIN_SPAN_SPACINGS: f32 = 0.5;
/// A sample's lateral span: this fraction of the larger gap to its live neighbours (the
/// neighbours' lines take the rest, with some overlap so no vertex between them is missed).
const SPAN_GAP_FRACTION: f32 = 0.75;
/// A front is young, its arms unable to meet, until it has run this many spacings (at base
/// speed) beyond the self-merge delay.
const YOUNG_FRONT_SPACINGS: f32 = 2.0;
/// How far ahead of a sample vertices are scorched, in units of `h_max`.
const SCORCH_REACH_SPACINGS: f32 = 2.0;
/// Darkening of a vertex just ahead of the front (before it burns), at zero distance.
const SCORCH: f32 = 0.6;

/// Most threads [`FireSim::set_threads`] takes.
pub(crate) const MAX_THREADS: usize = 64;

/// Fewest live samples per thread worth a thread of its own.
const PARALLEL_MIN_SAMPLES: usize = 1024;

/// A front advance spread over several calls ([`FireSim::begin_advance`]): a host that
/// cannot afford a large fire's whole advance in one frame moves a few chunks of its samples
/// per frame. The chunks are those of [`FireSim::set_threads`]; the outcome is the one
/// [`FireSim::advance_fronts`] gives, whatever the split.
///
/// ```
/// use std::sync::Arc;
/// use mesh_fire::{FireSim, FireSimSettings, IgnitionSite, Surface, shapes};
/// let surface = Arc::new(Surface::from_mesh(&shapes::icosphere(5)).unwrap());
/// let lit = || {
///     let mut fire = FireSim::new(surface.clone(), FireSimSettings::default()).unwrap();
///     fire.ignite(IgnitionSite::Vertex(0)).unwrap();
///     for _ in 0..40 {
///         fire.step();
///     }
///     fire.set_threads(4);
///     fire
/// };
/// let (mut whole, mut parts) = (lit(), lit());
/// whole.sample_wind();
/// whole.advance_fronts();
/// parts.sample_wind();
/// let mut advance = parts.begin_advance();
/// while advance.chunks_left() > 0 {
///     parts.advance_chunks(&mut advance, 1); // e.g. one chunk a frame
/// }
/// parts.finish_advance(advance);
/// assert_eq!(whole.samples().position, parts.samples().position);
/// ```
#[derive(Clone, Debug)]
#[must_use = "an advance begun must be finished (`FireSim::finish_advance`)"]
pub struct AdvanceInChunks {
    chunks: usize,
    next: usize,
    t0: f32,
    t1: f32,
    dt: f32,
}

impl AdvanceInChunks {
    /// Chunks in all.
    pub fn chunks(&self) -> usize {
        self.chunks
    }

    /// Chunks not moved yet.
    pub fn chunks_left(&self) -> usize {
        self.chunks - self.next
    }
}

impl FireSim {
    /// Stage 2: advances time by one step and moves every live sample along its straightest
    /// geodesic, gathering burn candidates (module docs, steps 1–2). Returns the fastest
    /// sample speed. ([`FireSim::begin_advance`] does the same in parts.)
    pub fn advance_fronts(&mut self) -> f32 {
        let mut advance = self.begin_advance();
        let chunks = advance.chunks();
        self.advance_chunks(&mut advance, chunks);
        self.finish_advance(advance)
    }

    /// Stage 2 in parts: advances time by one step and prepares the samples' move, which
    /// [`FireSim::advance_chunks`] makes and [`FireSim::finish_advance`] completes. Between
    /// the two, nothing else may change the simulation.
    pub fn begin_advance(&mut self) -> AdvanceInChunks {
        if self.wind_epoch != self.layout_epoch {
            self.sample_wind();
        }
        // Samples lit since the wind was sampled feel none for their first step.
        self.wind_at.resize(self.samples.len(), Vec3::ZERO);
        let dt = self.dt;
        let t0 = self.time as f32;
        self.time += f64::from(dt);
        self.steps += 1;
        let t1 = self.time as f32;
        self.fill_enclosed();
        self.compute_spans();
        let live: usize = self.fronts.iter().map(|f| f.live as usize).sum();
        let chunks = self
            .threads
            .min(live / PARALLEL_MIN_SAMPLES)
            .clamp(1, MAX_THREADS);
        if self.advance_scratch.len() < chunks {
            self.advance_scratch
                .resize_with(chunks, AdvanceScratch::default);
        }
        self.normal_at.resize(self.samples.len(), Vec3::Y);
        AdvanceInChunks {
            chunks,
            next: 0,
            t0,
            t1,
            dt,
        }
    }

    /// Moves the samples of the next `count` chunks of `advance` (in parallel where more
    /// than one), or of those left.
    pub fn advance_chunks(&mut self, advance: &mut AdvanceInChunks, count: usize) {
        let range = advance.next..(advance.next + count).min(advance.chunks);
        advance.next = range.end;
        if !range.is_empty() {
            self.advance_samples(advance, range);
        }
    }

    /// Completes `advance` (moving the chunks left first): what the chunks found is applied
    /// in chunk order. Returns the fastest sample speed.
    pub fn finish_advance(&mut self, mut advance: AdvanceInChunks) -> f32 {
        let left = advance.chunks_left();
        self.advance_chunks(&mut advance, left);
        let max_speed = self.apply_advance(advance.chunks);
        self.normal_epoch = self.layout_epoch;
        // The wind was for the positions before this advance.
        self.wind_epoch = u64::MAX;
        max_speed
    }

    /// Lateral span of every live sample: how far sideways its front line decides
    /// arrival times (3/4 of the larger gap to its live neighbours, at least h_max / 2).
    pub(crate) fn compute_spans(&mut self) {
        self.span.clear();
        self.span.resize(self.samples.len(), 0.0);
        let base = MIN_SPAN_SPACINGS * self.h_max;
        // A front line is straight: far to the side of its sample the front has curved away
        // (an arm torn open, a gap a swallow tail left), and the line would burn ground early.
        let cap = MAX_SPAN_SPACINGS * self.h_max;
        for front in &self.fronts {
            let r = front.range();
            let len = r.len();
            let (alive, pos) = (
                &self.samples.alive[r.clone()],
                &self.samples.position[r.clone()],
            );
            let span = &mut self.span[r];
            // 3/4 of the gap between samples a and b, or nothing (0) unless both live; each
            // gap is measured once and serves both of its samples.
            let gap = |a: usize, b: usize| {
                if alive[a] && alive[b] {
                    SPAN_GAP_FRACTION * pos[a].distance(pos[b])
                } else {
                    0.0
                }
            };
            let closed = front.closed && len > 1;
            let mut before = if closed { gap(len - 1, 0) } else { 0.0 };
            for k in 0..len {
                let after = if k + 1 < len {
                    gap(k, k + 1)
                } else if closed {
                    gap(k, 0)
                } else {
                    0.0
                };
                if alive[k] {
                    span[k] = base.max(before).max(after).min(cap);
                }
                before = after;
            }
        }
    }

    /// Moves the samples of `chunks` of `advance`, gathering burn candidates and killing
    /// samples on dead ground.
    ///
    /// Samples move in contiguous chunks (one per thread, see [`FireSim::set_threads`])
    /// that only read the burn state; what they find (burn proposals, scorch, deaths) is
    /// applied afterwards in chunk order ([`FireSim::apply_advance`]), which is sample
    /// order, so every thread count gives the result one thread gives.
    fn advance_samples(&mut self, advance: &AdvanceInChunks, chunks: std::ops::Range<usize>) {
        let AdvanceInChunks { t0, t1, dt, .. } = *advance;
        let ctx = AdvanceContext {
            surface: &self.surface,
            burn: &self.burn,
            vertex_pos: &self.vertex_pos,
            wind_at: &self.wind_at,
            span: &self.span,
            fronts: &self.fronts,
            law: self.speed_law(),
            uniform_fuel: self.uniform_fuel,
            wet: self.wet_until > t0,
            burnable_everywhere: self.burnable_everywhere(t0),
            t0,
            t1,
            h_max: self.h_max,
            self_merge_before: t1 - SELF_MERGE_STEPS * dt,
            grown_after: SELF_MERGE_STEPS * dt
                + YOUNG_FRONT_SPACINGS * self.h_max / self.settings.speed,
            reach_limit: MAX_ADVANCE_SPACINGS * self.h_max,
            dt,
        };
        let n = self.samples.len();
        // Chunk k holds samples k·n/chunks up to (k + 1)·n/chunks.
        let bound = |k: usize| k * n / advance.chunks;
        let columns = SampleColumns {
            base: 0,
            face: &mut self.samples.face,
            bary: &mut self.samples.bary,
            dir: &mut self.samples.dir,
            position: &mut self.samples.position,
            direction: &mut self.samples.direction,
            speed: &mut self.samples.speed,
            alive: &mut self.samples.alive,
            normal: &mut self.normal_at,
        };
        let (_, columns) = columns.split_at(bound(chunks.start));
        let (mut columns, _) = columns.split_at(bound(chunks.end));
        let scratch = &mut self.advance_scratch[chunks.clone()];
        if chunks.len() == 1 {
            advance_chunk(&ctx, columns, &mut scratch[0]);
        } else {
            let ctx = &ctx;
            let work = |cols, out| move || advance_chunk(ctx, cols, out);
            let mut works = [const { None }; MAX_THREADS];
            for ((slot, k), out) in works.iter_mut().zip(chunks).zip(scratch) {
                let (head, tail) = columns.split_at(bound(k + 1));
                columns = tail;
                *slot = Some(work(head, out));
            }
            self.pool.run_each(works);
        }
    }

    /// Applies what the first `chunks` chunks of an advance found, in chunk (sample) order;
    /// returns the fastest sample speed.
    fn apply_advance(&mut self, chunks: usize) -> f32 {
        let mut max_speed = 0.0f32;
        let mut scratch = std::mem::take(&mut self.advance_scratch);
        for out in &scratch[..chunks] {
            max_speed = max_speed.max(out.max_speed);
            for &(x, tau, front, dir, wind) in &out.offers {
                self.offer(x, tau, front, dir, wind);
            }
            for &(x, level) in &out.scorch {
                let l = &mut self.burn.level[x as usize];
                *l = l.max(level);
            }
            self.death_seeds.extend_from_slice(&out.deaths);
            for &(fi, died) in &out.died {
                if let Some(f) = self.fronts.get_mut(fi as usize) {
                    f.live = f.live.saturating_sub(died);
                }
            }
        }
        for out in &mut scratch {
            out.clear();
        }
        self.advance_scratch = scratch;
        max_speed
    }
}

/// What a chunk of samples found while advancing, applied afterwards in chunk order.
pub(crate) struct AdvanceScratch {
    /// The faces the sample being moved swept.
    path: Vec<u32>,
    /// Burn proposals `(vertex, time, front, direction, wind)`, in sample order.
    offers: Vec<(u32, f32, FrontId, Vec3, Vec3)>,
    /// Scorch levels `(vertex, level)` (applied as a maximum).
    scorch: Vec<(u32, f32)>,
    /// Vertices around samples that died (pocket seeds), in sample order.
    deaths: Vec<u32>,
    /// `(front index, samples that died)`.
    died: Vec<(u32, u32)>,
    max_speed: f32,
}

impl Default for AdvanceScratch {
    fn default() -> Self {
        Self {
            path: Vec::new(),
            offers: Vec::new(),
            scorch: Vec::new(),
            deaths: Vec::new(),
            died: Vec::new(),
            max_speed: 0.0,
        }
    }
}

impl AdvanceScratch {
    pub(crate) fn clear(&mut self) {
        self.offers.clear();
        self.scorch.clear();
        self.deaths.clear();
        self.died.clear();
        self.max_speed = 0.0;
    }
}

/// What advancing samples reads (nothing of it changes while they move).
struct AdvanceContext<'a> {
    surface: &'a Surface,
    burn: &'a BurnState,
    vertex_pos: &'a [Vec3],
    wind_at: &'a [Vec3],
    span: &'a [f32],
    fronts: &'a [Front],
    law: SpeedLaw,
    uniform_fuel: Option<f32>,
    /// Whether any ground is wet at the start of the step.
    wet: bool,
    /// Whether every vertex can burn this step (uniform positive fuel, nothing wet): no
    /// per-vertex fuel or wetness lookups.
    burnable_everywhere: bool,
    t0: f32,
    t1: f32,
    h_max: f32,
    /// Own-front ground burnt before this is "long burnt" (see `merges`).
    self_merge_before: f32,
    /// Age after which a front's arms may meet.
    grown_after: f32,
    /// Longest advance in one step.
    reach_limit: f32,
    dt: f32,
}

/// The columns a chunk of samples moves: samples `base..base + len`.
struct SampleColumns<'a> {
    base: usize,
    face: &'a mut [u32],
    bary: &'a mut [[f32; 3]],
    dir: &'a mut [glam::Vec2],
    position: &'a mut [Vec3],
    direction: &'a mut [Vec3],
    speed: &'a mut [f32],
    alive: &'a mut [bool],
    /// The face normal where each moved sample ends (`FireSim::normal_at`).
    normal: &'a mut [Vec3],
}

impl<'a> SampleColumns<'a> {
    /// Samples before index `at` (absolute) and from it on.
    pub(crate) fn split_at(self, at: usize) -> (Self, Self) {
        let k = at.saturating_sub(self.base).min(self.face.len());
        let (face, face2) = self.face.split_at_mut(k);
        let (bary, bary2) = self.bary.split_at_mut(k);
        let (dir, dir2) = self.dir.split_at_mut(k);
        let (position, position2) = self.position.split_at_mut(k);
        let (direction, direction2) = self.direction.split_at_mut(k);
        let (speed, speed2) = self.speed.split_at_mut(k);
        let (alive, alive2) = self.alive.split_at_mut(k);
        let (normal, normal2) = self.normal.split_at_mut(k);
        (
            Self {
                base: self.base,
                face,
                bary,
                dir,
                position,
                direction,
                speed,
                alive,
                normal,
            },
            Self {
                base: self.base + k,
                face: face2,
                bary: bary2,
                dir: dir2,
                position: position2,
                direction: direction2,
                speed: speed2,
                alive: alive2,
                normal: normal2,
            },
        )
    }
}

impl AdvanceContext<'_> {
    #[inline]
    pub(crate) fn point_position(&self, p: SurfacePoint) -> Vec3 {
        point_position(self.surface, self.vertex_pos, p)
    }

    /// Whether a live sample at `p` heading `d` with speed `v`, of front `front`, in face
    /// `face`, has run into burnt ground and dies (see the module docs, step 3).
    pub(crate) fn merges(&self, face: usize, p: Vec3, d: Vec3, v: f32, front: &Front) -> bool {
        if !self.burn.face_burnt[face] {
            return false;
        }
        // A young front (still within a few spacings of its ignition point) has all its
        // directions in the same faces: its arms cannot meet yet.
        let grown = self.t1 - front.ignited_at > self.grown_after;
        let verts = self.surface.face_verts(face as u32);
        // Ground ahead burnt by another front, or by another arm of our own front coming
        // the other way: merge at once.
        let head_on = verts.iter().any(|&x| {
            let x = x as usize;
            (self.vertex_pos[x] - p).dot(d) > 1e-6 * self.h_max
                && (self.burn.front[x] != front.id
                    || (grown && self.burn.direction[x].dot(d) < 0.0))
        });
        // Our own front's ground, burnt well before we could have got here (a slow sample
        // gets the time it needs to cross a spacing).
        let own_before = self.self_merge_before
            - if v > 0.0 {
                self.h_max / v
            } else {
                f32::INFINITY
            };
        head_on
            || verts
                .iter()
                .all(|&x| self.burn.arrival[x as usize] < own_before)
    }

    /// Offers vertex `x` to a sample's front line: behind the line (and within its lateral
    /// span) it burnt `(x−p)·d / v` ago; ahead of it, it is only scorched — unless the sample
    /// is dying on the boundary (`boundary_end`), whose line still sweeps the boundary
    /// vertices ahead of it: those burn when the line reaches them.
    #[inline(always)]
    pub(crate) fn consider(
        &self,
        out: &mut AdvanceScratch,
        x: u32,
        line: &FrontLine,
        boundary_end: bool,
    ) {
        let xi = x as usize;
        if self.burn.front[xi] != NO_FRONT
            || !(self.burnable_everywhere || self.burn.can_burn(x, line.t1))
        {
            return;
        }
        let r = self.vertex_pos[xi] - line.p;
        let ahead = r.dot(line.d);
        if beyond(r - line.d * ahead, line.span) {
            return;
        }
        if ahead > 0.0 {
            if boundary_end && line.v > 0.0 {
                out.offers
                    .push((x, line.t1 + ahead / line.v, line.front, line.d, line.w));
                return;
            }
            // Not reached yet: scorch it a little (display only, monotone).
            let reach = SCORCH_REACH_SPACINGS * self.h_max;
            if ahead < reach {
                let s = SCORCH * (1.0 - ahead / reach).powi(2);
                if s > self.burn.level[xi] {
                    out.scorch.push((x, s));
                }
            }
            return;
        }
        let tau = if line.v > 0.0 {
            line.t1 + ahead / line.v
        } else {
            line.t1
        };
        // A line only claims ground it swept lately (within CLAIM_STEPS steps) and since its
        // front was lit: a vertex farther behind it was passed, if at all, by the line of a
        // sample that was elsewhere then — another arm of the front coming the other way, or
        // the far side of the ignition point — and is another sample's or the relaxation's
        // to burn, never "burnt before this sample got near".
        if tau < line.claim_from {
            return;
        }
        out.offers.push((x, tau, line.front, line.d, line.w));
    }
}

/// A sample's front line at the end of a step: what burn candidates are measured against.
struct FrontLine {
    /// Where the sample is.
    p: Vec3,
    /// Its unit direction.
    d: Vec3,
    /// Its speed.
    v: f32,
    /// The wind it felt.
    w: Vec3,
    /// Its lateral span.
    span: f32,
    /// When the sample got to `p`: the end of the step, or earlier where it stopped short.
    t1: f32,
    /// Its front.
    front: FrontId,
    /// The earliest time it claims: `CLAIM_STEPS` steps back, and never before its front
    /// was lit (see `AdvanceContext::consider`).
    claim_from: f32,
}

/// Whether `a` and `b` are the same vector to the bit.
#[inline(always)]
fn same_bits(a: glam::Vec2, b: glam::Vec2) -> bool {
    a.x.to_bits() == b.x.to_bits() && a.y.to_bits() == b.y.to_bits()
}

/// `v.length() > span`, to the bit, with the square root taken only in the thin shell
/// where squared lengths cannot decide (a square root is a long wait on the critical path).
#[inline(always)]
fn beyond(v: Vec3, span: f32) -> bool {
    /// Far wider than the rounding of `span²` and of the squared length.
    const SHELL: f32 = 1e-4;
    let (q, s2) = (v.length_squared(), span * span);
    if !s2.is_normal() {
        // (Rounded too coarsely, or overflowed, for the shell test.)
        v.length() > span
    } else if q > s2 * (1.0 + SHELL) {
        true
    } else if q < s2 * (1.0 - SHELL) {
        false
    } else {
        q.sqrt() > span
    }
}

/// Moves the live samples of one chunk (see `FireSim::advance_samples`).
fn advance_chunk(ctx: &AdvanceContext<'_>, cols: SampleColumns<'_>, out: &mut AdvanceScratch) {
    let surface = ctx.surface;
    let base = cols.base;
    let end = base + cols.face.len();
    let mut path = std::mem::take(&mut out.path);
    let first = ctx
        .fronts
        .partition_point(|f| (f.start + f.len) as usize <= base);
    for (fi, front) in ctx.fronts.iter().enumerate().skip(first) {
        let r = front.range();
        if r.start >= end {
            break;
        }
        let mut died = 0;
        for i in r.start.max(base)..r.end.min(end) {
            let k = i - base;
            if !cols.alive[k] {
                continue;
            }
            let (face, bary) = (cols.face[k], cols.bary[k]);
            // Uniform fuel and no wet ground (the common case) need no lookups.
            let fuel = ctx
                .uniform_fuel
                .unwrap_or_else(|| interpolate(surface, face, bary, &ctx.burn.fuel));
            let wet = ctx.wet
                && corner_weight(surface, SurfacePoint::new(face, bary), |v| {
                    ctx.burn.wet_until[v as usize] > ctx.t0
                }) >= 0.5;
            if fuel < MIN_FUEL || wet {
                cols.alive[k] = false;
                died += 1;
                continue;
            }
            let d = cols.direction[k];
            let w = ctx.wind_at[i];
            let v = ctx.law.at(d, w, fuel);
            out.max_speed = out.max_speed.max(v);
            let mut tangent = SurfaceTangent {
                point: SurfacePoint::new(face, bary),
                dir: cols.dir[k],
            };
            // At most MAX_ADVANCE_SPACINGS spacings per step: a step stays bounded whatever
            // the speed (a fire that fast is under-resolved anyway).
            let reach = (v * ctx.dt).min(ctx.reach_limit);
            let adv = surface.advance_into(&mut tangent, reach, &mut path, MAX_STEP_CROSSINGS);
            let p1 = ctx.point_position(tangent.point);
            // A third of the samples end in the face they started in, heading the same way
            // to the bit: their 3-D direction is the one they had (every sample's is
            // `tangent_direction_3d` of its face and direction), without the square root and
            // division that would hold up everything below.
            let d1 = if tangent.point.face == face && same_bits(tangent.dir, cols.dir[k]) {
                d
            } else {
                surface.tangent_direction_3d(&tangent)
            };
            // (The face's axes are in cache: `d1` just read them, or this sample last step.)
            cols.normal[k] = surface.face_normal(tangent.point.face).unwrap_or(Vec3::Y);
            cols.face[k] = tangent.point.face;
            cols.bary[k] = tangent.point.bary;
            cols.dir[k] = tangent.dir;
            cols.position[k] = p1;
            cols.direction[k] = d1;
            cols.speed[k] = v;
            // Burn candidates: the vertices of every face the sample swept. A sample that
            // stopped short (a boundary, a non-manifold edge) got to `p1` when it had traced
            // its length, not at the end of the step: its line is dated then, or the rim
            // ahead of it would burn up to a step late.
            let stopped = adv.stop != TraceStop::Length;
            let reached_at = if stopped && v > 0.0 && adv.length < reach {
                (ctx.t0 + adv.length / v).min(ctx.t1)
            } else {
                ctx.t1
            };
            let line = FrontLine {
                p: p1,
                d: d1,
                v,
                w,
                span: ctx.span[i],
                t1: reached_at,
                front: front.id,
                claim_from: (ctx.t1 - CLAIM_STEPS * ctx.dt).max(front.ignited_at),
            };
            // Consecutive faces share an edge: its two vertices are considered once (a
            // second look would offer the same time and scorch the same level).
            let (mut last_face, mut last_verts) = (u32::MAX, [u32::MAX; 3]);
            for &f in &path {
                // A burnt face has nothing left to offer.
                if f == last_face || ctx.burn.face_burnt[f as usize] {
                    continue;
                }
                last_face = f;
                let verts = surface.face_verts(f);
                for x in verts {
                    if !last_verts.contains(&x) {
                        ctx.consider(out, x, &line, false);
                    }
                }
                last_verts = verts;
            }
            let end_verts = surface.face_verts(tangent.point.face);
            if stopped && v > 0.0 {
                // Dying on a boundary: the front line still sweeps the boundary vertices
                // of this face ahead of it; no later sample may pass them.
                for x in end_verts {
                    if surface.vertex_kind(x) != Some(crate::VertexKind::Interior) {
                        ctx.consider(out, x, &line, true);
                    }
                }
            }
            let merged = ctx.merges(tangent.point.face as usize, p1, d1, v, front);
            if stopped || merged {
                // Where a sample dies, a pocket may be left: look there after the commit.
                out.deaths.extend(end_verts);
                cols.alive[k] = false;
                died += 1;
            }
        }
        if died > 0 {
            out.died.push((fi as u32, died));
        }
    }
    out.path = path;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::testing::{add_front, burn_around_at, line, plane, samples_of};
    use rand::{RngExt, SeedableRng};

    /// Where fronts meet (module docs of `sim`, step 3): a sample moving into burnt ground
    /// dies when another front burnt it, when an arm of its own front burnt it heading the
    /// other way, or when its own front burnt it long ago; it lives on in ground its own
    /// front burnt just now heading its way (it is merely behind its neighbours).
    #[test]
    fn samples_die_on_ground_another_front_or_arm_burnt() {
        // (burnt by, heading, at time, the middle sample survives)
        for (by_other, heading, time, lives) in [
            (true, Vec3::Z, 1.0, false),
            (false, Vec3::Z, 1.0, true),
            (false, Vec3::NEG_Z, 1.0, false),
            (false, Vec3::Z, 0.0, false),
        ] {
            let mut fire = plane(40, 4.0);
            let fi = add_front(
                &mut fire,
                &line(5, (-0.3, 0.0), (0.15, 0.0)),
                &[Vec3::Z; 5],
                false,
            );
            // The front is old enough for its arms to meet.
            fire.time = 1.0;
            let front = if by_other { 7 } else { fire.fronts[fi].id };
            burn_around_at(&mut fire, (0.0, 0.05), 0.35, time, front, heading);
            fire.advance_fronts();
            let middle = samples_of(&fire, fi)[2];
            assert_eq!(middle.2, lives, "{by_other} {heading} {time}: {middle:?}");
        }
    }

    /// The shell test answers exactly what the square root would, near the boundary, far
    /// from it, and at extreme scales.
    #[test]
    pub(crate) fn beyond_is_length_greater_than_span_to_the_bit() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let mut near = 0;
        for _ in 0..200_000 {
            let scale = 10f32.powi(rng.random_range(-30..30));
            let v = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            ) * scale;
            // Spans at, just around and away from the length.
            let len = v.length();
            let span = match rng.random_range(0..4) {
                0 => len,
                1 => f32::from_bits(len.to_bits().wrapping_add(rng.random_range(0..8))),
                2 => f32::from_bits(len.to_bits().saturating_sub(rng.random_range(0..8))),
                _ => len * rng.random_range(0.5..2.0),
            };
            if !span.is_finite() {
                continue;
            }
            near += usize::from((len - span).abs() <= 1e-6 * span);
            assert_eq!(beyond(v, span), v.length() > span, "{v:?} vs {span}");
        }
        assert!(near > 50_000, "boundary cases tried: {near}");
        for (v, span) in [
            (Vec3::ZERO, 0.0),
            (Vec3::splat(f32::MAX), 1.0),
            (Vec3::X, f32::MAX),
            (Vec3::X * 1e-30, 1e-30),
            (Vec3::splat(f32::NAN), 1.0),
            (Vec3::X, f32::INFINITY),
        ] {
            assert_eq!(beyond(v, span), v.length() > span, "{v:?} vs {span}");
        }
    }
}
