// Forward pass: direct light from the lights that reach the draw (LC shadows, shadow
// maps), image-based reflections and refractions from the draw's locally corrected
// probes (hemisphere ambient where no probe reaches), the planar reflection, emissive,
// into the HDR target. The same shader draws the planar reflection's mirrored view and
// the probe bakes; common/variant.wgsl's constants say which parts a pipeline contains.
// Bind groups: 0 frame (camera, lights), 1 draw (transform, material factors, probes and
// lights of the draw; dynamic offset), 2 material textures, 3 environment.

//!include common/variant.wgsl
//!include common/frame.wgsl
//!include common/draw.wgsl
//!include common/environment.wgsl
//!include common/brdf.wgsl
//!include common/lights.wgsl
//!include common/local_correction.wgsl
//!include common/probes.wgsl
//!include common/shadows.wgsl

// Roughness at which the planar reflection has faded out entirely: past it a sharp
// mirror image would be wrong and the prefiltered cube is right.
const PLANAR_MAX_ROUGHNESS: f32 = 0.3;

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
@group(1) @binding(0) var<uniform> draw: DrawUniforms;
@group(2) @binding(0) var base_color_texture: texture_2d<f32>;
@group(2) @binding(1) var base_color_sampler: sampler;
@group(2) @binding(2) var normal_texture: texture_2d<f32>;
@group(2) @binding(3) var normal_sampler: sampler;
@group(2) @binding(4) var emissive_texture: texture_2d<f32>;
@group(2) @binding(5) var emissive_sampler: sampler;

struct VertexOutput {
    // Invariant: the depth prepass and the shading pass must compute the same depth.
    @builtin(position) @invariant clip: vec4<f32>,
    @location(0) world_position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    @location(4) tangent: vec4<f32>,
}

@vertex
fn vs_main(in: VertexInput) -> VertexOutput {
    let world = draw.model * vec4<f32>(in.position, 1.0);
    var out: VertexOutput;
    out.clip = frame.view_proj * world;
    out.world_position = world.xyz;
    out.normal = draw.normal_matrix * in.normal;
    out.uv = world_aligned_uv(in.uv, world.xyz, out.normal, draw.world_uv_tile);
    out.color = in.color;
    out.tangent = vec4<f32>((draw.model * vec4<f32>(in.tangent.xyz, 0.0)).xyz, in.tangent.w);
    return out;
}

// The draw's base colour at the fragment: factor x vertex colour x texture.
fn base_color(in: VertexOutput) -> vec4<f32> {
    var base = draw.base_color * in.color;
    if (BASE_COLOR_TEXTURE) {
        base *= textureSample(base_color_texture, base_color_sampler, in.uv);
    }
    return base;
}

// The shading normal: the interpolated normal, flipped on the back face of a
// double-sided material, bent by the tangent-space normal map.
fn surface_normal(in: VertexOutput, leaving: bool) -> vec3<f32> {
    var n = normalize(in.normal);
    var t = in.tangent.xyz - n * dot(n, in.tangent.xyz);
    if (leaving) {
        n = -n;
    }
    // Sampled before the tangent check: implicit-derivative sampling must stay in uniform
    // control flow.
    var normal_sample = vec3<f32>(0.0, 0.0, 1.0);
    if (NORMAL_TEXTURE) {
        normal_sample = textureSample(normal_texture, normal_sampler, in.uv).xyz * 2.0 - 1.0;
    }
    let tangent_len = length(t);
    // Without a normal map the shading normal is the interpolated one, exactly: the
    // tangent frame is not built at all.
    if (NORMAL_TEXTURE && tangent_len > 1e-6) {
        t = t / tangent_len;
        let b = cross(n, t) * in.tangent.w;
        let tn = vec3<f32>(normal_sample.xy * draw.normal_scale, normal_sample.z);
        n = normalize(mat3x3<f32>(t, b, n) * tn);
    }
    return n;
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
}

// Radiance from the probes along `d`, with the ambient where their weights fall short.
fn probe_radiance_or_ambient(s: Surface, d: vec3<f32>) -> vec3<f32> {
    let sampled = sample_probes(s.position, d, s.roughness, s.probe_weights);
    return sampled.radiance + (1.0 - sampled.weight) * s.ambient;
}

// Indirect specular light: the LC reflection (or the ambient), with the planar
// reflection over it on a receiver, masked by the mirrored view's alpha and faded out
// as the surface gets rough.
fn reflected_light(s: Surface, screen_position: vec2<f32>) -> vec3<f32> {
    var reflection = s.ambient;
    if (LC_REFLECTIONS) {
        reflection = probe_radiance_or_ambient(s, reflect(-s.to_view, s.normal));
    }
    if (PLANAR_REFLECTION && PLANAR_RECEIVER) {
        let planar = textureSampleLevel(planar_texture, probe_sampler, screen_position * planar_data.inv_view_size, 0.0);
        let w = planar.a * clamp(1.0 - s.roughness / PLANAR_MAX_ROUGHNESS, 0.0, 1.0);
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
            visibility *= shadow_map_visibility(u32(light.shadow_layer), s.position, s.normal);
        }
        out.radiance += unshadowed * visibility;
    }
    return out;
}

@fragment
fn fs_main(in: VertexOutput, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    let base = base_color(in);
    let leaving = DOUBLE_SIDED && !front_facing;
    let n = surface_normal(in, leaving);
    let metallic = draw.metallic;
    let roughness = draw.roughness;
    let transmission = draw.transmission;
    let ambient = mix(frame.ambient_ground, frame.ambient_sky, n.y * 0.5 + 0.5);
    var probe_weights = vec4<f32>(0.0);
    if (LC_REFLECTIONS || LC_REFRACTION || LC_SHADOWS || DEBUG_VIEW == DEBUG_VIEW_PROXY_ERROR) {
        // The interpolated normal, not the normal map's: the weights follow the surface,
        // not its texels.
        probe_weights = draw_probe_weights(in.world_position, select(1.0, -1.0, leaving) * normalize(in.normal));
    }
    if (DEBUG_VIEW == DEBUG_VIEW_PROXY_ERROR) {
        return vec4<f32>(proxy_error_color(proxy_error_deg(in.world_position, frame.camera_position, probe_weights)), 1.0);
    }
    let s = Surface(in.world_position, n, normalize(frame.camera_position - in.world_position), base.rgb, metallic, roughness, leaving, ambient, probe_weights);

    let n_dot_v = max(dot(n, s.to_view), 1e-4);
    let f0 = mix(vec3<f32>(0.04), base.rgb, metallic);
    // Roughness-aware Schlick for image-based light (Fdez-Agüera 2019).
    let f_env = f0 + (max(vec3<f32>(1.0 - roughness), f0) - f0) * pow(1.0 - n_dot_v, 5.0);

    let reflection = reflected_light(s, in.clip.xy);
    var transmitted = ambient * base.rgb;
    if (LC_REFRACTION && TRANSMISSION) {
        transmitted = refracted_light(s, reflection) * base.rgb;
    }
    let diffuse_albedo = (vec3<f32>(1.0) - f_env) * (1.0 - metallic) * base.rgb;
    let indirect = diffuse_albedo * ambient * (1.0 - transmission)
        + (vec3<f32>(1.0) - f_env) * (1.0 - metallic) * transmission * transmitted
        + f_env * reflection;
    let direct = direct_light(s);
    var emitted = draw.emissive;
    if (EMISSIVE_TEXTURE) {
        emitted *= textureSample(emissive_texture, emissive_sampler, in.uv).rgb;
    }
    if (DEBUG_VIEW == DEBUG_VIEW_LC_VISIBILITY) {
        return vec4<f32>(direct.lc_visibility / max(direct.lc_weight, 1e-6), 1.0);
    }
    if (DEBUG_VIEW == DEBUG_VIEW_REFLECTION) {
        return vec4<f32>(reflection, 1.0);
    }
    return vec4<f32>(direct.radiance * (1.0 - transmission * (1.0 - metallic)) + indirect + emitted, base.a);
}

// What the LC shadow bake stores for a boundary surface: its transmittance, RGB tinted
// by the base colour (stained glass), A scalar. Opaque surfaces store 0; where the bake
// sees no surface (an opening) the clear colour, 1.
@fragment
fn fs_transmittance(in: VertexOutput) -> @location(0) vec4<f32> {
    let base = base_color(in);
    let t = draw.transmission;
    return vec4<f32>(base.rgb * t, t);
}

// The depth prepass writes depth only (its colour write mask is empty).
@fragment
fn fs_depth_only() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0);
}
