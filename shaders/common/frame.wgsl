// Per-frame inputs shared by every pass that draws the scene from the camera
// (bind group 0). Mirrors `FrameUniforms` in engine/src/render/uniforms.rs.

const MAX_LIGHTS: u32 = 8u;
const LIGHT_DIRECTIONAL: u32 = 0u;
const LIGHT_POINT: u32 = 1u;
const LIGHT_SPOT: u32 = 2u;
// FrameUniforms::flags bits.
const SHADOWS_LC: u32 = 1u;
const SHADOWS_MAP: u32 = 2u;
const REFLECTIONS_LC: u32 = 4u;
const REFRACTION_LC: u32 = 8u;

struct GpuLight {
    // xyz: world position (point/spot); w: kind (LIGHT_*), as float.
    position_kind: vec4<f32>,
    // xyz: direction the light travels (unit); w: range (point/spot).
    direction_range: vec4<f32>,
    // rgb: colour * intensity (linear); w: cos(outer cone half-angle).
    radiance_cos_outer: vec4<f32>,
    // x: cos(inner cone half-angle); y: LC shadow softness (mips per metre);
    // z: shadow-map index (-1: none); w: 1 = LC shadows apply to this light.
    params: vec4<f32>,
}

struct FrameUniforms {
    view_proj: mat4x4<f32>,
    // xyz: camera world position.
    camera_position: vec4<f32>,
    // rgb: hemisphere ambient from above / below (already scaled by intensity).
    ambient_sky: vec4<f32>,
    ambient_ground: vec4<f32>,
    light_count: u32,
    // SHADOWS_LC | SHADOWS_MAP | REFLECTIONS_LC | REFRACTION_LC bits.
    flags: u32,
    // 0: the shaded image; 1: LC visibility only; 2: reflection only (editor views).
    debug_view: u32,
    _pad: u32,
    lights: array<GpuLight, MAX_LIGHTS>,
}
