// The shading of a surface point: direct light of the lights that reach the draw (LC
// shadows, shadow maps), image-based reflection and refraction from the draw's probes
// (hemisphere ambient where none reaches), the planar reflection, emissive. One
// function, `shade_surface`, shared by the forward pass (camera view, planar view,
// forward reference bakes) and the probe relight (engine/src/render/probes/relight.wgsl),
// which shades the texels of a probe's surface bake with it: so a relit probe is the
// bake's shading, not a copy of it. Needs the including module to declare `frame`
// (FrameUniforms) and `draw` (DrawUniforms), and common/variant.wgsl, frame.wgsl,
// draw.wgsl, environment.wgsl, brdf.wgsl, lights.wgsl, local_correction.wgsl,
// probes.wgsl and shadows.wgsl.

// Roughness at which the planar reflection has faded out entirely: past it a sharp
// mirror image would be wrong and the prefiltered cube is right.
const PLANAR_MAX_ROUGHNESS: f32 = 0.3;

// Hemisphere ambient along normal `n`: the ground colour below, the sky above.
fn hemisphere_ambient(n: vec3<f32>) -> vec3<f32> {
    return mix(frame.ambient_ground, frame.ambient_sky, n.y * 0.5 + 0.5);
}

// What the shading functions below need to know of the fragment.
struct Surface {
    position: vec3<f32>,
    normal: vec3<f32>,
    // Unit vector towards the viewer.
    to_view: vec3<f32>,
    base_color: vec3<f32>,
    metallic: f32,
    roughness: f32,
    // Seen from inside the medium: the back face of a double-sided material.
    leaving: bool,
    // Hemisphere ambient along the normal: the diffuse indirect term, and the fallback
    // for reflections and refractions where no probe reaches.
    ambient: vec3<f32>,
    // The draw's probes' weights here (draw_probe_weights); zero when no probe is used.
    probe_weights: vec4<f32>,
    // KHR_materials_transmission: the share of the diffuse light that passes through.
    transmission: f32,
    // Emitted radiance (factor x texture).
    emitted: vec3<f32>,
    // The base colour's alpha, passed on as the output's.
    alpha: f32,
}

// Radiance from the probes along `d`, with the ambient where their weights fall short.
fn probe_radiance_or_ambient(s: Surface, d: vec3<f32>) -> vec3<f32> {
    let sampled = sample_probes(s.position, d, s.roughness, s.probe_weights);
    return sampled.radiance + (1.0 - sampled.weight) * s.ambient;
}

// Indirect specular light: the LC reflection (or the ambient), with the planar
// reflection over it on a receiver that has a view this frame, masked by the mirrored
// view's alpha, weighted by the view's fade and faded out as the surface gets rough.
fn reflected_light(s: Surface, screen_position: vec2<f32>) -> vec3<f32> {
    var reflection = s.ambient;
    if (LC_REFLECTIONS) {
        reflection = probe_radiance_or_ambient(s, reflect(-s.to_view, s.normal));
    }
    if (PLANAR_REFLECTION && PLANAR_RECEIVER && draw.planar_view > 0u) {
        let layer = draw.planar_view - 1u;
        let view = planar_data.views[layer];
        let uv = screen_position * view.screen_to_uv_scale + view.screen_to_uv_offset;
        let planar = textureSampleLevel(planar_texture, probe_sampler, uv, layer, 0.0);
        let w = view.weight * planar.a * clamp(1.0 - s.roughness / PLANAR_MAX_ROUGHNESS, 0.0, 1.0);
        reflection = mix(reflection, planar.rgb, w);
    }
    return reflection;
}

// Light refracted through the surface from the probes. Entering (a front face): n1 =
// air, n2 = ior. Leaving: n1 = ior, n2 = air. WGSL's refract takes n1/n2 and returns
// zero on total internal reflection, where the reflection takes over. With dispersion,
// each channel has its own IOR: red bends least, blue most.
fn refracted_light(s: Surface, reflection: vec3<f32>) -> vec3<f32> {
    let ior = max(draw.ior, 1.0);
    if (DISPERSION) {
        let iors = vec3<f32>(ior - draw.dispersion * 0.5, ior, ior + draw.dispersion * 0.5);
        let etas = select(vec3<f32>(1.0) / iors, iors, s.leaving);
        var refracted = vec3<f32>(0.0);
        for (var c = 0; c < 3; c++) {
            let t = refract(-s.to_view, s.normal, etas[c]);
            refracted[c] = probe_radiance_or_ambient(s, select(reflect(-s.to_view, s.normal), t, dot(t, t) > 0.0))[c];
        }
        return refracted;
    }
    let t = refract(-s.to_view, s.normal, select(1.0 / ior, ior, s.leaving));
    if (dot(t, t) > 0.0) {
        return probe_radiance_or_ambient(s, t);
    }
    return reflection;
}

// Direct light of the lights that reach the draw, each one's share seen through the
// room's boundary (LC shadows) and through the shadow map.
struct DirectLight {
    radiance: vec3<f32>,
    // LC visibility weighted by each LC-shadowed light's share, for the LC-visibility
    // debug view.
    lc_visibility: vec3<f32>,
    lc_weight: f32,
}

fn direct_light(s: Surface) -> DirectLight {
    let params = SurfaceParams(s.base_color, s.metallic, s.roughness);
    var out = DirectLight(vec3<f32>(0.0), vec3<f32>(0.0), 0.0);
    var remaining = draw.light_mask;
    while (remaining != 0u) {
        let i = countTrailingZeros(remaining);
        remaining &= remaining - 1u;
        let light = frame.lights[i];
        let ls = sample_light(light, s.position);
        // Past the range window (a big draw only partly in reach): nothing to shade.
        if (all(ls.irradiance <= vec3<f32>(0.0))) {
            continue;
        }
        let unshadowed = brdf_times_cos(params, s.normal, s.to_view, ls.to_light) * ls.irradiance;
        // Facing away: no light to shadow, skip the lookups.
        if (all(unshadowed <= vec3<f32>(0.0))) {
            continue;
        }
        var visibility = vec3<f32>(1.0);
        if (LC_SHADOWS && light.lc_shadows != 0u) {
            visibility = probe_light_visibility(s.position, ls.to_light, light.lc_softness, light.kind != LIGHT_DIRECTIONAL, light.position, s.probe_weights);
            // The LC-visibility view averages the lights LC shadows, and only those: a
            // lamp without LC shadows would weigh in as fully visible.
            if (DEBUG_VIEW == DEBUG_VIEW_LC_VISIBILITY) {
                let share = dot(unshadowed, vec3<f32>(0.2126, 0.7152, 0.0722));
                out.lc_visibility += visibility * share;
                out.lc_weight += share;
            }
        }
        // The direct visibility is LC visibility x shadow-map visibility. Where the room's
        // boundary already blocks the light, the shadow map has nothing to add: skip its
        // taps.
        if (SHADOW_MAPS && light.shadow_layer != NO_SHADOW_MAP && any(visibility > vec3<f32>(0.0))) {
            if (light.kind == LIGHT_POINT) {
                visibility *= point_shadow_visibility(u32(light.shadow_layer), light.position, s.position, s.normal);
            } else {
                visibility *= shadow_map_visibility(u32(light.shadow_layer), s.position, s.normal);
            }
        }
        out.radiance += unshadowed * visibility;
    }
    return out;
}

// Radiance leaving surface point `s` towards the viewer (rgb) and the material's alpha;
// in a debug view, the term it shows. `screen_position`: the pixel, for the planar
// reflection (which only a camera view's receiver reads).
fn shade_surface(s: Surface, screen_position: vec2<f32>) -> vec4<f32> {
    let n_dot_v = max(dot(s.normal, s.to_view), 1e-4);
    let f0 = mix(vec3<f32>(0.04), s.base_color, s.metallic);
    // Roughness-aware Schlick for image-based light (Fdez-Agüera 2019).
    let f_env = f0 + (max(vec3<f32>(1.0 - s.roughness), f0) - f0) * pow(1.0 - n_dot_v, 5.0);

    let reflection = reflected_light(s, screen_position);
    var transmitted = s.ambient * s.base_color;
    if (LC_REFRACTION && TRANSMISSION) {
        transmitted = refracted_light(s, reflection) * s.base_color;
    }
    let diffuse_albedo = (vec3<f32>(1.0) - f_env) * (1.0 - s.metallic) * s.base_color;
    let indirect = diffuse_albedo * s.ambient * (1.0 - s.transmission)
        + (vec3<f32>(1.0) - f_env) * (1.0 - s.metallic) * s.transmission * transmitted
        + f_env * reflection;
    let direct = direct_light(s);
    if (DEBUG_VIEW == DEBUG_VIEW_LC_VISIBILITY) {
        return vec4<f32>(direct.lc_visibility / max(direct.lc_weight, 1e-6), 1.0);
    }
    if (DEBUG_VIEW == DEBUG_VIEW_REFLECTION) {
        return vec4<f32>(reflection, 1.0);
    }
    return vec4<f32>(direct.radiance * (1.0 - s.transmission * (1.0 - s.metallic)) + indirect + s.emitted, s.alpha);
}
