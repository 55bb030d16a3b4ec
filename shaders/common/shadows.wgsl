// Shadow-map lookups with percentage-closer filtering (bind group 3, bindings 4-6).
// Mirrors `ShadowUniforms` in engine/src/render/uniforms.rs.

const MAX_SHADOW_MAPS: u32 = 4u;

struct ShadowUniforms {
    light_view_proj: array<mat4x4<f32>, MAX_SHADOW_MAPS>,
    // x: 1 / map size; y: PCF radius in taps (kernel edge = 2r + 1); z: normal offset
    // in metres (about one and a half shadow-map texels); w: constant depth bias.
    params: vec4<f32>,
}

@group(3) @binding(4) var shadow_maps: texture_depth_2d_array;
@group(3) @binding(5) var shadow_sampler: sampler_comparison;
@group(3) @binding(6) var<uniform> shadow_data: ShadowUniforms;

// Fraction of shadow map `index`'s light reaching `p` (normal `n`): 1 lit, 0 shadowed.
fn shadow_map_visibility(index: u32, p: vec3<f32>, n: vec3<f32>) -> f32 {
    let texel = shadow_data.params.x;
    let radius = i32(shadow_data.params.y);
    // Normal offset: push the lookup point off the surface, so a surface does not shadow
    // itself (acne) without a depth bias large enough to detach shadows (peter-panning).
    let world = p + n * shadow_data.params.z;
    let clip = shadow_data.light_view_proj[index] * vec4<f32>(world, 1.0);
    let ndc = clip.xyz / clip.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if (clip.w <= 0.0 || any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) || ndc.z > 1.0) {
        return 1.0;
    }
    let depth = ndc.z - shadow_data.params.w;
    var lit = 0.0;
    var taps = 0.0;
    for (var y = -radius; y <= radius; y++) {
        for (var x = -radius; x <= radius; x++) {
            let offset = vec2<f32>(f32(x), f32(y)) * texel;
            lit += textureSampleCompareLevel(shadow_maps, shadow_sampler, uv + offset, i32(index), depth);
            taps += 1.0;
        }
    }
    return lit / taps;
}

// The planar reflection of this frame (bindings 7-8): the mirrored view, alpha marking
// where it drew something. Sampled at the fragment's screen position.
struct PlanarUniforms {
    inv_view_size: vec2<f32>,
    enabled: f32,
    _pad: f32,
}

@group(3) @binding(7) var planar_texture: texture_2d<f32>;
@group(3) @binding(8) var<uniform> planar_data: PlanarUniforms;
