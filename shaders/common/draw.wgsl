// Per-draw inputs of every pass that draws scene meshes (bind group 1) and the vertex
// layout. Mirrors `DrawUniforms` and `Vertex` in engine/src/render/uniforms.rs and
// engine/src/assets/mod.rs.

// At most this many probes shade one draw (`DrawUniforms::probe_slots`).
const MAX_DRAW_PROBES: u32 = 4u;

struct DrawUniforms {
    model: mat4x4<f32>,
    // Inverse transpose of the model's upper 3x3.
    normal_matrix: mat3x3<f32>,
    base_color: vec4<f32>,
    // Linear emissive colour.
    emissive: vec3<f32>,
    metallic: f32,
    roughness: f32,
    normal_scale: f32,
    // KHR_materials_transmission.
    transmission: f32,
    ior: f32,
    // IOR spread between red and blue for refraction.
    dispersion: f32,
    // Metres per texture repeat of world-aligned UVs (0: the mesh's UVs).
    world_uv_tile: f32,
    // The probes whose influence overlaps the draw: slots in the probe atlas, largest
    // overlap first; the first `probe_count` are valid.
    probe_count: u32,
    // The probe a PINNED_PROBE draw reflects and refracts alone.
    pinned_probe: u32,
    probe_slots: vec4<u32>,
    // Bit i set: light i of the frame can reach the draw's bounds.
    light_mask: u32,
    // A planar receiver's view this frame: its layer of the planar target plus one; 0:
    // none (the probes' reflection shows alone).
    planar_view: u32,
    _pad1: u32,
    _pad2: u32,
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
