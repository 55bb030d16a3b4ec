// Cube-map face conventions (WebGPU = Vulkan = D3D: faces +X, -X, +Y, -Y, +Z, -Z; texel
// row 0 at the top). engine/src/render/probes/inputs.rs builds its face cameras from the
// same table; the six-coloured-room test pins both.

// Direction through face `face` at texture coordinate `uv` (0..1, v down).
fn cube_face_direction(face: u32, uv: vec2<f32>) -> vec3<f32> {
    let s = uv.x * 2.0 - 1.0;
    let t = uv.y * 2.0 - 1.0;
    switch face {
        case 0u: { return normalize(vec3<f32>(1.0, -t, -s)); }
        case 1u: { return normalize(vec3<f32>(-1.0, -t, s)); }
        case 2u: { return normalize(vec3<f32>(s, 1.0, t)); }
        case 3u: { return normalize(vec3<f32>(s, -1.0, -t)); }
        case 4u: { return normalize(vec3<f32>(s, -t, 1.0)); }
        default: { return normalize(vec3<f32>(-s, -t, -1.0)); }
    }
}
