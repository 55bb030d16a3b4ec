// Per-draw inputs of every pass that draws scene meshes (bind group 1) and the vertex
// layout. Mirrors `DrawUniforms` and `Vertex` in engine/src/render/uniforms.rs and
// engine/src/assets/mod.rs.

struct DrawUniforms {
    model: mat4x4<f32>,
    // Inverse-transpose of the model's upper 3x3, as three columns (xyz).
    normal_col0: vec4<f32>,
    normal_col1: vec4<f32>,
    normal_col2: vec4<f32>,
    base_color: vec4<f32>,
    // rgb: emissive (linear); a: metallic.
    emissive_metallic: vec4<f32>,
    // x: roughness, y: normal scale, z: transmission, w: ior.
    params: vec4<f32>,
    // x: double sided (0/1); y: pinned probe index, NO_PROBE for none; z: dispersion
    // as bitcast f32 (IOR spread between red and blue); w: 1 on a planar reflector.
    flags: vec4<u32>,
}

struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    @location(4) tangent: vec4<f32>,
}

