// The environment of scene-drawing passes (bind group 3): local-cubemap probes, shadow
// maps and the frame's planar reflection. Built by engine/src/render/environment.rs;
// the structs mirror `ProbeUniforms`, `ShadowUniforms` and `PlanarUniforms` in
// engine/src/render/uniforms.rs.

// Probe slots in the atlas (6 x 42 cube layers fit WebGPU's 256); each draw blends at
// most MAX_DRAW_PROBES of them.
const MAX_PROBES: u32 = 42u;
const MAX_SHADOW_MAPS: u32 = 4u;
// Six layers (one a cube face) per point light with a shadow map.
const POINT_SHADOW_LAYERS: u32 = 24u;

struct GpuProbe {
    // World -> proxy box, the box being [-1, 1]^3.
    proxy_world_to_box: mat4x4<f32>,
    // World -> influence box in metres (rotation and translation only).
    influence_world_to_local: mat4x4<f32>,
    // Where the cube was baked (C).
    bake_position: vec3<f32>,
    radiance_mips: f32,
    influence_half_extents: vec3<f32>,
    // Width (m) of the band inside the influence box's faces where the weight falls to 0.
    blend_margin: f32,
    transmittance_mips: f32,
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
}

// Indexed by atlas slot: probe i's cubes are layer i of each cube array.
struct ProbeUniforms {
    probes: array<GpuProbe, MAX_PROBES>,
}

struct ShadowUniforms {
    light_view_proj: array<mat4x4<f32>, MAX_SHADOW_MAPS>,
    // Point map k's face f: layer 6k + f of `point_shadow_maps` (faces as the cube's).
    point_view_proj: array<mat4x4<f32>, POINT_SHADOW_LAYERS>,
    // 1 / the map's edge in texels.
    texel_size: f32,
    // How far (m) the lookup point is pushed along the normal: about one and a half
    // texels, against acne without a detaching depth bias.
    normal_offset: f32,
    depth_bias: f32,
    // The same two for the point maps' faces.
    point_texel_size: f32,
    point_normal_offset: f32,
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
}

// Planar views a frame renders at most (crate::limits::MAX_PLANAR_VIEWS).
const MAX_PLANAR_VIEWS: u32 = 4u;

// How a camera fragment finds its texel in one planar view's layer:
// uv = screen_position * screen_to_uv_scale + screen_to_uv_offset.
struct PlanarViewUniforms {
    screen_to_uv_scale: vec2<f32>,
    screen_to_uv_offset: vec2<f32>,
    // How much of the view shows over the probes' reflection (it fades in and out).
    weight: f32,
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
}

struct PlanarUniforms {
    // One per layer of the planar target.
    views: array<PlanarViewUniforms, MAX_PLANAR_VIEWS>,
}

@group(3) @binding(0) var<uniform> probe_data: ProbeUniforms;
@group(3) @binding(1) var probe_radiance: texture_cube_array<f32>;
@group(3) @binding(2) var probe_sampler: sampler;
// RGB: tinted transmittance of the room's boundary; A: scalar. Mips blur it.
@group(3) @binding(3) var probe_transmittance: texture_cube_array<f32>;
@group(3) @binding(4) var shadow_maps: texture_depth_2d_array;
@group(3) @binding(5) var shadow_sampler: sampler_comparison;
@group(3) @binding(6) var<uniform> shadow_data: ShadowUniforms;
// The mirrored views, a layer each; alpha marks where a view drew something.
@group(3) @binding(7) var planar_texture: texture_2d_array<f32>;
@group(3) @binding(8) var<uniform> planar_data: PlanarUniforms;
// Point lights' cube shadow maps, six layers each (POINT_SHADOW_LAYERS).
@group(3) @binding(9) var point_shadow_maps: texture_depth_2d_array;
