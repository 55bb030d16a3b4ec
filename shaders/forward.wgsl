// Forward pass: PBR-lite direct lighting + hemisphere ambient into the HDR target.
// Bind groups: 0 frame (camera, lights), 1 draw (transform + material factors, dynamic
// offset), 2 material textures. Group 3 is left for environment inputs (local cubemaps,
// shadow maps) added by later passes.

//!include common/frame.wgsl
//!include common/brdf.wgsl
//!include common/lights.wgsl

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
    // x: double sided (0/1).
    flags: vec4<u32>,
}

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
@group(1) @binding(0) var<uniform> draw: DrawUniforms;
@group(2) @binding(0) var base_color_texture: texture_2d<f32>;
@group(2) @binding(1) var base_color_sampler: sampler;
@group(2) @binding(2) var normal_texture: texture_2d<f32>;
@group(2) @binding(3) var normal_sampler: sampler;

struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    @location(4) tangent: vec4<f32>,
}

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    @location(4) tangent: vec4<f32>,
}

@vertex
fn vs_main(in: VertexInput) -> VertexOutput {
    let world = draw.model * vec4<f32>(in.position, 1.0);
    let normal_matrix = mat3x3<f32>(draw.normal_col0.xyz, draw.normal_col1.xyz, draw.normal_col2.xyz);
    var out: VertexOutput;
    out.clip = frame.view_proj * world;
    out.world_position = world.xyz;
    out.normal = normal_matrix * in.normal;
    out.uv = in.uv;
    out.color = in.color;
    out.tangent = vec4<f32>((draw.model * vec4<f32>(in.tangent.xyz, 0.0)).xyz, in.tangent.w);
    return out;
}

@fragment
fn fs_main(in: VertexOutput, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    let base = draw.base_color * in.color * textureSample(base_color_texture, base_color_sampler, in.uv);

    var n = normalize(in.normal);
    var t = in.tangent.xyz - n * dot(n, in.tangent.xyz);
    if (!front_facing && draw.flags.x != 0u) {
        n = -n;
    }
    // Tangent-space normal map (a flat 1x1 texture when the material has none).
    let tangent_len = length(t);
    if (tangent_len > 1e-6) {
        t = t / tangent_len;
        let b = cross(n, t) * in.tangent.w;
        var tn = textureSample(normal_texture, normal_sampler, in.uv).xyz * 2.0 - 1.0;
        tn = vec3<f32>(tn.xy * draw.params.y, tn.z);
        n = normalize(mat3x3<f32>(t, b, n) * tn);
    }

    let v = normalize(frame.camera_position.xyz - in.world_position);
    let surface = SurfaceParams(base.rgb, draw.emissive_metallic.a, draw.params.x);
    let color = direct_lighting(surface, in.world_position, n, v)
        + ambient_lighting(surface, n, v)
        + draw.emissive_metallic.rgb;
    return vec4<f32>(color, base.a);
}
