// Per-frame inputs shared by every pass that draws the scene from a viewpoint
// (bind group 0). Mirrors `FrameUniforms` and `GpuLight` in
// engine/src/render/uniforms.rs.

const MAX_LIGHTS: u32 = 8u;
const LIGHT_DIRECTIONAL: u32 = 0u;
const LIGHT_POINT: u32 = 1u;
const LIGHT_SPOT: u32 = 2u;
// `GpuLight::shadow_layer` of a light without a shadow map.
const NO_SHADOW_MAP: i32 = -1;

struct GpuLight {
    // World position (point and spot lights).
    position: vec3<f32>,
    // LIGHT_*.
    kind: u32,
    // Unit direction the light travels.
    direction: vec3<f32>,
    // Distance at which a point or spot light's window reaches zero.
    range: f32,
    // Colour times intensity (linear).
    radiance: vec3<f32>,
    cos_outer: f32,
    cos_inner: f32,
    // LC shadow softness k: transmittance mips per metre.
    lc_softness: f32,
    // Layer in the shadow-map array, or NO_SHADOW_MAP.
    shadow_layer: i32,
    // 1 when the probes' boundary transmittance shadows this light (LC shadows).
    lc_shadows: u32,
}

struct FrameUniforms {
    view_proj: mat4x4<f32>,
    camera_position: vec3<f32>,
    _pad0: f32,
    // Hemisphere ambient from above and below, already scaled by its intensity.
    ambient_sky: vec3<f32>,
    _pad1: f32,
    ambient_ground: vec3<f32>,
    _pad2: f32,
    // Each draw says which of these reach it (`DrawUniforms::light_mask`).
    lights: array<GpuLight, MAX_LIGHTS>,
}
