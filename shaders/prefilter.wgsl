// Cube-map filtering for local-cubemap probes, one face and mip level per draw:
// - fs_downsample: a 4x4 tent filter of the level above (the plain blur chain used as
//   the source of importance sampling, and by LC shadows for their transmittance mips);
// - fs_prefilter: GGX-convolved radiance for one roughness (split-sum prefilter, Karis
//   2013) with filtered importance sampling (Křivánek & Colbert 2008) to avoid noise.

//!include common/cube.wgsl

struct PrefilterUniforms {
    face: u32,
    sample_count: u32,
    roughness: f32,
    // Size of the source's base level (for the filtered-importance-sampling LOD).
    source_size: f32,
    // Level of the source that fs_downsample reads (the level above the one written).
    source_level: f32,
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
}

@group(0) @binding(0) var<uniform> params: PrefilterUniforms;
@group(0) @binding(1) var source: texture_cube<f32>;
@group(0) @binding(2) var source_sampler: sampler;

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

@vertex
fn vs_fullscreen(@builtin(vertex_index) index: u32) -> VertexOutput {
    let corner = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    var out: VertexOutput;
    out.clip = vec4<f32>(corner * 2.0 - 1.0, 0.0, 1.0);
    // Clip y up, texture v down.
    out.uv = vec2<f32>(corner.x, 1.0 - corner.y);
    return out;
}

@fragment
fn fs_downsample(in: VertexOutput) -> @location(0) vec4<f32> {
    // Four bilinear taps half a texel of this level (one texel of the level above) off
    // the texel centre: a 4x4 tent over the level above. A plain 2x2 box would leave
    // blocks at the coarse levels that soft LC shadows sample. Taps past the face edge
    // fall on the neighbouring face, as directions do.
    let half_texel = 0.5 / (params.source_size / exp2(params.source_level + 1.0));
    var sum = vec4<f32>(0.0);
    for (var i = 0u; i < 4u; i++) {
        let offset = vec2<f32>(select(-half_texel, half_texel, (i & 1u) != 0u), select(-half_texel, half_texel, (i & 2u) != 0u));
        sum += textureSampleLevel(source, source_sampler, cube_face_direction(params.face, in.uv + offset), params.source_level);
    }
    return sum * 0.25;
}

const PI: f32 = 3.14159265358979;

fn radical_inverse_vdc(bits_in: u32) -> f32 {
    var bits = bits_in;
    bits = (bits << 16u) | (bits >> 16u);
    bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
    bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
    bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
    bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
    return f32(bits) * 2.3283064365386963e-10;
}

@fragment
fn fs_prefilter(in: VertexOutput) -> @location(0) vec4<f32> {
    let n = cube_face_direction(params.face, in.uv);
    let alpha = max(params.roughness * params.roughness, 1e-4);
    if (params.roughness <= 0.0) {
        return vec4<f32>(textureSampleLevel(source, source_sampler, n, 0.0).rgb, 1.0);
    }
    // Tangent frame around N (= V = R, the split-sum assumption).
    let up = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 0.0, 1.0), abs(n.z) < 0.999);
    let tx = normalize(cross(up, n));
    let ty = cross(n, tx);
    // Solid angle of one source texel at the base level.
    let texel_solid_angle = 4.0 * PI / (6.0 * params.source_size * params.source_size);
    let max_lod = log2(params.source_size);
    var color = vec3<f32>(0.0);
    var weight = 0.0;
    for (var i = 0u; i < params.sample_count; i++) {
        let xi = vec2<f32>(f32(i) / f32(params.sample_count), radical_inverse_vdc(i));
        // GGX half-vector sample.
        let phi = 2.0 * PI * xi.x;
        let cos_theta = sqrt((1.0 - xi.y) / (1.0 + (alpha * alpha - 1.0) * xi.y));
        let sin_theta = sqrt(1.0 - cos_theta * cos_theta);
        let h = tx * (sin_theta * cos(phi)) + ty * (sin_theta * sin(phi)) + n * cos_theta;
        let l = 2.0 * dot(n, h) * h - n;
        let n_dot_l = dot(n, l);
        if (n_dot_l > 0.0) {
            // pdf of l = D * (N.H) / (4 V.H) with V = N: D / 4.
            let a2 = alpha * alpha;
            let d = cos_theta * cos_theta * (a2 - 1.0) + 1.0;
            let pdf = a2 / (PI * d * d) * 0.25;
            let sample_solid_angle = 1.0 / (f32(params.sample_count) * pdf + 1e-6);
            let lod = clamp(0.5 * log2(sample_solid_angle / texel_solid_angle) + 1.0, 0.0, max_lod);
            color += textureSampleLevel(source, source_sampler, l, lod).rgb * n_dot_l;
            weight += n_dot_l;
        }
    }
    return vec4<f32>(color / max(weight, 1e-6), 1.0);
}
