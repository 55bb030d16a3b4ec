// Shadow maps: depth of the shadow casters seen from a light, one layer per shadowed
// light. Vertex stage only; bind group 0 holds the light's view-projection in a
// FrameUniforms (its view_proj), group 1 the usual per-draw uniforms.

//!include common/frame.wgsl
//!include common/draw.wgsl

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
@group(1) @binding(0) var<uniform> draw: DrawUniforms;

@vertex
fn vs_depth(in: VertexInput) -> @builtin(position) vec4<f32> {
    return frame.view_proj * draw.model * vec4<f32>(in.position, 1.0);
}
