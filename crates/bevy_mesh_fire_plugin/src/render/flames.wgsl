// Flames and smoke: one camera-facing billboard per live particle, all in one draw.
// Vertex i of the mesh carries (corner.x, corner.y, particle index); the particle comes
// from the storage buffer the CPU fills each frame (`mesh_fire::flame_view::pack_particles`).
#import bevy_pbr::{mesh_view_bindings::view, view_transformations::position_world_to_clip}
#ifdef TONEMAP_IN_SHADER
#import bevy_core_pipeline::tonemapping::tone_mapping
#endif
#ifdef DEPTH_PREPASS
#import bevy_pbr::{prepass_utils::prepass_depth, view_transformations::depth_ndc_to_view_z}
#endif

struct Particle {
    // World position, billboard size.
    pos_size: vec4<f32>,
    // Temperature (1 hottest), mass (opacity), age in seconds, style.
    heat: vec4<f32>,
}

struct Pool {
    count: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    items: array<Particle>,
}

struct Look {
    // x: emissive intensity of the flames; y: how much smoke billboards grow as they cool;
    // z: the depth over which a billboard fades where it meets a surface.
    glow: vec4<f32>,
    // rgb: smoke colour; a: smoke opacity.
    smoke: vec4<f32>,
}

// One flame style's look (`mesh_fire::FlameStyle`): its colour ramp at temperatures 0, 1/4,
// 1/2, 3/4, 1 and (x) its smoke amount.
struct StyleLook {
    ramp: array<vec4<f32>, 5>,
    smoke: vec4<f32>,
}

// As many as `mesh_fire::MAX_FLAME_STYLES`.
struct StyleLooks {
    styles: array<StyleLook, 64>,
}

@group(#{MATERIAL_BIND_GROUP}) @binding(0) var<storage, read> pool: Pool;
@group(#{MATERIAL_BIND_GROUP}) @binding(1) var<uniform> look: Look;
@group(#{MATERIAL_BIND_GROUP}) @binding(2) var<uniform> looks: StyleLooks;

struct Vertex {
    @location(0) position: vec3<f32>,
}

struct Billboard {
    @builtin(position) clip: vec4<f32>,
    @location(0) corner: vec2<f32>,
    @location(1) heat: vec4<f32>,
    @location(2) @interpolate(flat) style: u32,
}

@vertex
fn vertex(v: Vertex) -> Billboard {
    var out: Billboard;
    let i = u32(v.position.z);
    if i >= pool.count {
        // Past the live particles: every corner at one point outside the clip volume.
        out.clip = vec4<f32>(0.0, 0.0, -2.0, 1.0);
        out.corner = vec2<f32>(0.0);
        out.heat = vec4<f32>(0.0);
        out.style = 0u;
        return out;
    }
    let p = pool.items[i];
    let t = clamp(p.heat.x, 0.0, 1.0);
    // Smoke billows: a particle's billboard grows as it cools.
    let size = p.pos_size.w * (1.0 + look.glow.y * (1.0 - t));
    let right = view.world_from_view[0].xyz;
    let up = view.world_from_view[1].xyz;
    let world = p.pos_size.xyz + (right * v.position.x + up * v.position.y) * size;
    out.clip = position_world_to_clip(world);
    out.corner = v.position.xy;
    out.heat = p.heat;
    out.style = min(u32(p.heat.w), 63u);
    return out;
}

// The colour at temperature `t` through style `style`'s ramp, as `mesh_fire::FlameRamp::colour`.
fn flame_colour(style: u32, t: f32) -> vec3<f32> {
    let x = clamp(t, 0.0, 1.0) * 4.0;
    let k = min(u32(x), 3u);
    // (Indexed in place: a copied array could not be indexed by a run-time value everywhere.)
    return mix(looks.styles[style].ramp[k].rgb, looks.styles[style].ramp[k + 1u].rgb, x - f32(k));
}

@fragment
fn fragment(
    in: Billboard,
#ifdef MULTISAMPLED
    @builtin(sample_index) sample_index: u32,
#endif
) -> @location(0) vec4<f32> {
#ifndef MULTISAMPLED
    let sample_index = 0u;
#endif
    let r2 = dot(in.corner, in.corner);
    if r2 >= 1.0 {
        discard;
    }
    // A soft round blob, no hard quad edge.
    var falloff = (1.0 - r2) * (1.0 - r2);
#ifdef DEPTH_PREPASS
    // Soft where it cuts into a surface: fade with the depth between the billboard and the
    // scene behind it (view-space z is negative in front of the camera).
    let scene_z = depth_ndc_to_view_z(prepass_depth(in.clip, sample_index));
    let own_z = depth_ndc_to_view_z(in.clip.z);
    falloff *= clamp((own_z - scene_z) / max(look.glow.z, 1e-4), 0.0, 1.0);
#endif
    let t = clamp(in.heat.x, 0.0, 1.0);
    let mass = clamp(in.heat.y, 0.0, 1.0);
    // Hot particles glow (added light, alpha 0 in premultiplied blending); cool ones are
    // smoke that hides what is behind it (alpha > 0).
    let hot = smoothstep(0.2, 0.6, t);
    let glow = flame_colour(in.style, t) * look.glow.x * hot * mass * falloff;
    let smoke = look.smoke.a * looks.styles[in.style].smoke.x * (1.0 - hot) * mass * falloff;
    var colour = vec4<f32>(glow + look.smoke.rgb * smoke, smoke);
#ifdef TONEMAP_IN_SHADER
    colour = tone_mapping(colour, view.color_grading);
#endif
    return colour;
}
