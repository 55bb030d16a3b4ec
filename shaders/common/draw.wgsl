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
    // x: metres per texture repeat of world-aligned UVs (0: the mesh's UVs).
    uv_params: vec4<f32>,
}

// Texture coordinates of a world-aligned material: the world position projected along
// the normal's dominant axis (walls keep their texel density at any scale); the mesh's
// own UVs when `tile` is 0.
fn world_aligned_uv(mesh_uv: vec2<f32>, world_position: vec3<f32>, world_normal: vec3<f32>, tile: f32) -> vec2<f32> {
    if tile <= 0.0 {
        return mesh_uv;
    }
    let n = abs(world_normal);
    var uv: vec2<f32>;
    if n.x >= n.y && n.x >= n.z {
        uv = vec2<f32>(world_position.z, -world_position.y);
    } else if n.y >= n.z {
        uv = world_position.xz;
    } else {
        uv = vec2<f32>(world_position.x, -world_position.y);
    }
    return uv / tile;
}

struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    @location(4) tangent: vec4<f32>,
}

