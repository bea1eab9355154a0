// The burnt-surface material (`BurnMaterial`): `StandardMaterial` whose base colour chars and
// whose burning ground glows, from per-vertex burn times and the fire time in a storage
// buffer (`render/burn.rs` says how it is laid out). Static meshes: no skinning or morph targets.

#import bevy_pbr::{
    mesh_bindings::mesh,
    mesh_functions,
    forward_io::{VertexOutput, FragmentOutput},
    view_transformations::position_world_to_clip,
    pbr_fragment::pbr_input_from_standard_material,
    pbr_functions::{alpha_discard, apply_pbr_lighting, main_pass_post_lighting_processing},
}

struct BurnLook {
    ember_strength: f32,
    noise_scale: f32,
    noise_strength: f32,
}

@group(#{MATERIAL_BIND_GROUP}) @binding(100) var<uniform> look: BurnLook;
// The burn of every entity drawn with a burn material. Record 0: x the fire time now. An
// entity's slot starts at its mesh tag (0: not lit, drawn unburnt): x the fire time of the
// burn shown, y the fire clock when it was shown, z how far it may be carried on, w the
// vertex count (u32 bits); its charred colour; its ember colour; then per vertex of its
// mesh: x arrival time, y burn-out time, z darkening (0..1).
@group(#{MATERIAL_BIND_GROUP}) @binding(101) var<storage, read> burn: array<vec4<f32>>;

struct BurnVertex {
    @builtin(instance_index) instance_index: u32,
    @builtin(vertex_index) index: u32,
    @location(0) position: vec3<f32>,
#ifdef VERTEX_NORMALS
    @location(1) normal: vec3<f32>,
#endif
#ifdef VERTEX_UVS_A
    @location(2) uv: vec2<f32>,
#endif
#ifdef VERTEX_UVS_B
    @location(3) uv_b: vec2<f32>,
#endif
#ifdef VERTEX_TANGENTS
    @location(4) tangent: vec4<f32>,
#endif
#ifdef VERTEX_COLORS
    @location(5) color: vec4<f32>,
#endif
};

// `VertexOutput` and the burn: x darkening, y ember glow.
struct BurnVertexOutput {
    @builtin(position) position: vec4<f32>,
    @location(0) world_position: vec4<f32>,
    @location(1) world_normal: vec3<f32>,
#ifdef VERTEX_UVS_A
    @location(2) uv: vec2<f32>,
#endif
#ifdef VERTEX_UVS_B
    @location(3) uv_b: vec2<f32>,
#endif
#ifdef VERTEX_TANGENTS
    @location(4) world_tangent: vec4<f32>,
#endif
#ifdef VERTEX_COLORS
    @location(5) color: vec4<f32>,
#endif
#ifdef VERTEX_OUTPUT_INSTANCE_INDEX
    @location(6) @interpolate(flat) instance_index: u32,
#endif
#ifdef VISIBILITY_RANGE_DITHER
    @location(7) @interpolate(flat) visibility_range_dither: i32,
#endif
    @location(10) burn: vec2<f32>,
    @location(11) @interpolate(flat) charred: vec3<f32>,
    @location(12) @interpolate(flat) ember: vec3<f32>,
}

@vertex
fn vertex(v: BurnVertex) -> BurnVertexOutput {
    var out: BurnVertexOutput;
    let world_from_local = mesh_functions::get_world_from_local(v.instance_index);
#ifdef VERTEX_NORMALS
    out.world_normal = mesh_functions::mesh_normal_local_to_world(v.normal, v.instance_index);
#endif
    out.world_position = mesh_functions::mesh_position_local_to_world(world_from_local, vec4<f32>(v.position, 1.0));
    out.position = position_world_to_clip(out.world_position.xyz);
#ifdef VERTEX_UVS_A
    out.uv = v.uv;
#endif
#ifdef VERTEX_UVS_B
    out.uv_b = v.uv_b;
#endif
#ifdef VERTEX_TANGENTS
    out.world_tangent = mesh_functions::mesh_tangent_local_to_world(world_from_local, v.tangent, v.instance_index);
#endif
#ifdef VERTEX_COLORS
    out.color = v.color;
#endif
#ifdef VERTEX_OUTPUT_INSTANCE_INDEX
    out.instance_index = v.instance_index;
#endif
#ifdef VISIBILITY_RANGE_DITHER
    out.visibility_range_dither = mesh_functions::get_visibility_range_dither_level(v.instance_index, world_from_local[3]);
#endif
    var level = 0.0;
    var glow = 0.0;
    out.charred = vec3(1.0);
    out.ember = vec3(0.0);
    let slot = mesh_functions::get_tag(v.instance_index);
    if slot != 0u {
        let header = burn[slot];
        out.charred = burn[slot + 1u].rgb;
        out.ember = burn[slot + 2u].rgb;
        // (A vertex past the slot's count, as of a mesh changed since, stays unburnt.)
        let local = v.index - mesh[v.instance_index].first_vertex_index;
        if local < bitcast<u32>(header.w) {
            let b = burn[slot + 3u + local];
            let t = header.x + clamp(burn[0].x - header.y, 0.0, header.z);
            level = clamp(b.z, 0.0, 1.0);
            if b.x <= t && t < b.y {
                glow = 1.0 - clamp((t - b.x) / max(b.y - b.x, 1e-6), 0.0, 1.0);
            }
        }
    }
    out.burn = vec2<f32>(level, glow);
    return out;
}

// Value noise on a lattice (hash of the cell corners, smooth blend): breaks up the
// per-vertex look of the char and the embers.
fn hash3(p: vec3<f32>) -> f32 {
    let q = fract(p * 0.1031);
    let r = q + dot(q, q.yzx + 33.33);
    return fract((r.x + r.y) * r.z);
}

fn value_noise(p: vec3<f32>) -> f32 {
    let i = floor(p);
    let f = fract(p);
    let u = f * f * (3.0 - 2.0 * f);
    let a = mix(mix(hash3(i), hash3(i + vec3(1.0, 0.0, 0.0)), u.x),
                mix(hash3(i + vec3(0.0, 1.0, 0.0)), hash3(i + vec3(1.0, 1.0, 0.0)), u.x), u.y);
    let b = mix(mix(hash3(i + vec3(0.0, 0.0, 1.0)), hash3(i + vec3(1.0, 0.0, 1.0)), u.x),
                mix(hash3(i + vec3(0.0, 1.0, 1.0)), hash3(i + vec3(1.0, 1.0, 1.0)), u.x), u.y);
    return mix(a, b, u.z);
}

// (Bevy's `VertexOutput` and the burn's own locations: the same interface as
// `BurnVertexOutput`, read without copying it field by field.)
@fragment
fn fragment(
    in: VertexOutput,
    @location(10) char_glow: vec2<f32>,
    @location(11) @interpolate(flat) charred: vec3<f32>,
    @location(12) @interpolate(flat) ember: vec3<f32>,
    @builtin(front_facing) is_front: bool,
) -> FragmentOutput {
    var pbr_input = pbr_input_from_standard_material(in, is_front);
    pbr_input.material.base_color = alpha_discard(pbr_input.material, pbr_input.material.base_color);
    let n = value_noise(in.world_position.xyz * look.noise_scale) - 0.5;
    let char_level = clamp(char_glow.x * (1.0 + look.noise_strength * n), 0.0, 1.0);
    let base = pbr_input.material.base_color;
    pbr_input.material.base_color = vec4<f32>(base.rgb * mix(vec3(1.0), charred, char_level), base.a);
    var out: FragmentOutput;
    out.color = apply_pbr_lighting(pbr_input);
    let glow = char_glow.y * clamp(1.0 + 2.0 * look.noise_strength * n, 0.0, 2.0);
    out.color = vec4<f32>(out.color.rgb + ember * (glow * look.ember_strength), out.color.a);
    out.color = main_pass_post_lighting_processing(pbr_input, out.color);
    return out;
}
