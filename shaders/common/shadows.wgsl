// Shadow-map lookups with percentage-closer filtering. Needs common/environment.wgsl and
// common/variant.wgsl (PCF_RADIUS).

// Fraction of shadow map `layer`'s light reaching `p` (normal `n`): 1 lit, 0 shadowed.
fn shadow_map_visibility(layer: u32, p: vec3<f32>, n: vec3<f32>) -> f32 {
    // Normal offset: push the lookup point off the surface, so a surface does not shadow
    // itself (acne) without a depth bias large enough to detach shadows (peter-panning).
    let world = p + n * shadow_data.normal_offset;
    let clip = shadow_data.light_view_proj[layer] * vec4<f32>(world, 1.0);
    let ndc = clip.xyz / clip.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if (clip.w <= 0.0 || any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) || ndc.z > 1.0) {
        return 1.0;
    }
    let depth = ndc.z - shadow_data.depth_bias;
    var lit = 0.0;
    var taps = 0.0;
    for (var y = -PCF_RADIUS; y <= PCF_RADIUS; y++) {
        for (var x = -PCF_RADIUS; x <= PCF_RADIUS; x++) {
            let offset = vec2<f32>(f32(x), f32(y)) * shadow_data.texel_size;
            lit += textureSampleCompareLevel(shadow_maps, shadow_sampler, uv + offset, i32(layer), depth);
            taps += 1.0;
        }
    }
    return lit / taps;
}
