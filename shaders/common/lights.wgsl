// Punctual lights: direction and irradiance at a point. Needs common/frame.wgsl.

// Direction towards the light (unit) and the irradiance it delivers at `p`
// (before N.L), for one light.
struct LightSample {
    to_light: vec3<f32>,
    irradiance: vec3<f32>,
}

fn sample_light(light: GpuLight, p: vec3<f32>) -> LightSample {
    if (light.kind == LIGHT_DIRECTIONAL) {
        return LightSample(-light.direction, light.radiance);
    }
    let offset = light.position - p;
    let dist2 = max(dot(offset, offset), 1e-8);
    let to_light = offset * inverseSqrt(dist2);
    // Inverse square with a smooth window reaching zero at `range` (glTF punctual lights).
    let ratio = dist2 / (light.range * light.range);
    let window = clamp(1.0 - ratio * ratio, 0.0, 1.0);
    var attenuation = window * window / dist2;
    if (light.kind == LIGHT_SPOT) {
        let cos_angle = dot(-to_light, light.direction);
        let t = clamp((cos_angle - light.cos_outer) / max(light.cos_inner - light.cos_outer, 1e-4), 0.0, 1.0);
        attenuation *= t * t;
    }
    return LightSample(to_light, light.radiance * attenuation);
}
