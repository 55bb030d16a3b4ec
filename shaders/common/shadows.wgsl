// Shadow-map lookups with percentage-closer filtering. Needs common/environment.wgsl and
// common/variant.wgsl (PCF_RADIUS).

// Fraction of shadow map `layer`'s light reaching `p` (normal `n`): 1 lit, 0 shadowed.
fn shadow_map_visibility(layer: u32, p: vec3<f32>, n: vec3<f32>) -> f32 {
    // Normal offset: push the lookup point off the surface, so a surface does not shadow
    // itself (acne) without a depth bias large enough to detach shadows (peter-panning).
    let world = p + n * shadow_data.normal_offset;
    let clip = shadow_data.light_view_proj[layer] * vec4<f32>(world, 1.0);
    return pcf_visibility(shadow_maps, clip, shadow_data.texel_size, layer);
}

// The cube face (+X, -X, +Y, -Y, +Z, -Z) direction `d` leaves through: its major axis.
fn cube_face_of(d: vec3<f32>) -> u32 {
    let a = abs(d);
    if (a.x >= a.y && a.x >= a.z) {
        return select(1u, 0u, d.x > 0.0);
    }
    if (a.y >= a.z) {
        return select(3u, 2u, d.y > 0.0);
    }
    return select(5u, 4u, d.z > 0.0);
}

// Fraction of a point light's light at `light_position` reaching `p` (normal `n`) through
// its cube shadow map, whose faces are layers `first_layer..first_layer + 6`. The face is
// the one the direction from the light leaves through; each face's frustum is a little
// wider than 90 degrees, so the kernel of a lookup near its edge stays on it.
fn point_shadow_visibility(first_layer: u32, light_position: vec3<f32>, p: vec3<f32>, n: vec3<f32>) -> f32 {
    let world = p + n * shadow_data.point_normal_offset;
    let layer = first_layer + cube_face_of(world - light_position);
    let clip = shadow_data.point_view_proj[layer] * vec4<f32>(world, 1.0);
    return pcf_visibility(point_shadow_maps, clip, shadow_data.point_texel_size, layer);
}

// PCF over layer `layer` of `maps` at `clip` (the lookup point in that layer's light clip
// space), `texel_size` apart.
fn pcf_visibility(maps: texture_depth_2d_array, clip: vec4<f32>, texel_size: f32, layer: u32) -> f32 {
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
            let offset = vec2<f32>(f32(x), f32(y)) * texel_size;
            lit += textureSampleCompareLevel(maps, shadow_sampler, uv + offset, i32(layer), depth);
            taps += 1.0;
        }
    }
    return lit / taps;
}
