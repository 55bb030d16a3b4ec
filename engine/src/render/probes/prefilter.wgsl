// Cube-map filtering for local-cubemap probes, compute shaders writing all six faces of
// one mip level per dispatch (invocation id: texel x, y and face z):
// - cs_downsample: a 4x4 tent filter of the level above (the plain blur chain used as
//   the source of importance sampling, and by LC shadows for their transmittance mips);
// - cs_prefilter: GGX-convolved radiance for one roughness (split-sum prefilter, Karis
//   2013) with filtered importance sampling (Křivánek & Colbert 2008) to avoid noise.

//!include common/cube.wgsl

struct PrefilterUniforms {
    sample_count: u32,
    roughness: f32,
    // Size of the source's base level (for the filtered-importance-sampling LOD).
    source_size: f32,
    // Edge in texels of the level written.
    target_size: u32,
}

@group(0) @binding(0) var<uniform> params: PrefilterUniforms;
// cs_downsample: a view of the one level above the level written; cs_prefilter: the
// whole blur chain.
@group(0) @binding(1) var source: texture_cube<f32>;
@group(0) @binding(2) var source_sampler: sampler;
@group(0) @binding(3) var destination: texture_storage_2d_array<rgba16float, write>;

// The texel centre of `id` in the level written, as a face coordinate in 0..1 (v down).
fn texel_uv(id: vec3<u32>) -> vec2<f32> {
    return (vec2<f32>(id.xy) + 0.5) / f32(params.target_size);
}

@compute @workgroup_size(8, 8, 1)
fn cs_downsample(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= params.target_size || id.y >= params.target_size) {
        return;
    }
    // Four bilinear taps half a texel of this level (one texel of the level above) off
    // the texel centre: a 4x4 tent over the level above. A plain 2x2 box would leave
    // blocks at the coarse levels that soft LC shadows sample. Taps past the face edge
    // fall on the neighbouring face, as directions do.
    let half_texel = 0.5 / f32(params.target_size);
    let uv = texel_uv(id);
    var sum = vec4<f32>(0.0);
    for (var i = 0u; i < 4u; i++) {
        let offset = vec2<f32>(select(-half_texel, half_texel, (i & 1u) != 0u), select(-half_texel, half_texel, (i & 2u) != 0u));
        sum += textureSampleLevel(source, source_sampler, cube_face_direction(id.z, uv + offset), 0.0);
    }
    textureStore(destination, id.xy, id.z, sum * 0.25);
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

@compute @workgroup_size(8, 8, 1)
fn cs_prefilter(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= params.target_size || id.y >= params.target_size) {
        return;
    }
    textureStore(destination, id.xy, id.z, vec4<f32>(prefiltered(cube_face_direction(id.z, texel_uv(id))), 1.0));
}

// The GGX-convolved radiance around `n` at `params.roughness`.
fn prefiltered(n: vec3<f32>) -> vec3<f32> {
    let alpha = max(params.roughness * params.roughness, 1e-4);
    if (params.roughness <= 0.0) {
        return textureSampleLevel(source, source_sampler, n, 0.0).rgb;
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
    return color / max(weight, 1e-6);
}
