// Direct lighting from the frame's light list. Needs common/frame.wgsl and
// common/brdf.wgsl, and a `frame: FrameUniforms` binding.

// Direction towards the light (unit) and the irradiance it delivers at `p`
// (before N.L), for one light.
struct LightSample {
    to_light: vec3<f32>,
    irradiance: vec3<f32>,
}

fn sample_light(light: GpuLight, p: vec3<f32>) -> LightSample {
    let kind = u32(light.position_kind.w);
    let radiance = light.radiance_cos_outer.rgb;
    if (kind == LIGHT_DIRECTIONAL) {
        return LightSample(-light.direction_range.xyz, radiance);
    }
    let offset = light.position_kind.xyz - p;
    let dist2 = max(dot(offset, offset), 1e-8);
    let to_light = offset * inverseSqrt(dist2);
    // Inverse square with a smooth window reaching zero at `range` (glTF punctual lights).
    let range = light.direction_range.w;
    let ratio = dist2 / (range * range);
    let window = clamp(1.0 - ratio * ratio, 0.0, 1.0);
    var attenuation = window * window / dist2;
    if (kind == LIGHT_SPOT) {
        let cos_angle = dot(-to_light, light.direction_range.xyz);
        let cos_outer = light.radiance_cos_outer.w;
        let cos_inner = light.params.x;
        let t = clamp((cos_angle - cos_outer) / max(cos_inner - cos_outer, 1e-4), 0.0, 1.0);
        attenuation *= t * t;
    }
    return LightSample(to_light, radiance * attenuation);
}

fn direct_lighting(s: SurfaceParams, p: vec3<f32>, n: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    var total = vec3<f32>(0.0);
    for (var i = 0u; i < min(frame.light_count, MAX_LIGHTS); i++) {
        let ls = sample_light(frame.lights[i], p);
        total += brdf_times_cos(s, n, v, ls.to_light) * ls.irradiance;
    }
    return total;
}
