// Forward pass: direct lighting from the scene's lights, image-based reflections and
// refractions from locally corrected cubemap probes (hemisphere ambient where no probe
// reaches), emissive, into the HDR target.
// Bind groups: 0 frame (camera, lights), 1 draw (transform + material factors, dynamic
// offset), 2 material textures, 3 environment (probes, shadow maps).

//!include common/frame.wgsl
//!include common/draw.wgsl
//!include common/brdf.wgsl
//!include common/lights.wgsl
//!include common/local_correction.wgsl
//!include common/probes.wgsl
//!include common/shadows.wgsl

const NO_PROBE: u32 = 0xffffffffu;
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
    out.uv = world_aligned_uv(in.uv, world.xyz, out.normal, draw.uv_params.x);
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
    // Tangent-space normal map (a flat 1x1 texture when the material has none). Sampled
    // in uniform control flow: implicit-derivative sampling may not sit in a branch.
    let normal_sample = textureSample(normal_texture, normal_sampler, in.uv).xyz * 2.0 - 1.0;
    let tangent_len = length(t);
    if (tangent_len > 1e-6) {
        t = t / tangent_len;
        let b = cross(n, t) * in.tangent.w;
        let tn = vec3<f32>(normal_sample.xy * draw.params.y, normal_sample.z);
        n = normalize(mat3x3<f32>(t, b, n) * tn);
    }

    let p = in.world_position;
    let v = normalize(frame.camera_position.xyz - p);
    let metallic = draw.emissive_metallic.a;
    let roughness = draw.params.x;
    let transmission = draw.params.z;
    let surface = SurfaceParams(base.rgb, metallic, roughness);
    let pinned = select(-1, i32(draw.flags.y), draw.flags.y != NO_PROBE);

    // Hemisphere ambient: the diffuse indirect term, and the fallback for reflections
    // where no probe reaches.
    let ambient = mix(frame.ambient_ground.rgb, frame.ambient_sky.rgb, n.y * 0.5 + 0.5);
    let n_dot_v = max(dot(n, v), 1e-4);
    let f0 = mix(vec3<f32>(0.04), base.rgb, metallic);
    // Roughness-aware Schlick for image-based light (Fdez-Agüera 2019).
    let f_env = f0 + (max(vec3<f32>(1.0 - roughness), f0) - f0) * pow(1.0 - n_dot_v, 5.0);

    var reflected = ProbeSample(vec3<f32>(0.0), 0.0);
    if ((frame.flags & REFLECTIONS_LC) != 0u) {
        reflected = sample_probes(p, reflect(-v, n), roughness, pinned);
    }
    var reflection = reflected.radiance + (1.0 - reflected.weight) * ambient;
    // Planar reflection over the LC one (DESIGN.md §2.2), masked by the mirrored view's
    // alpha; it fades out as the surface gets rough (fully gone at PLANAR_MAX_ROUGHNESS),
    // where a sharp mirror image would be wrong and the prefiltered cube is right.
    if (draw.flags.w != 0u && planar_data.enabled > 0.5) {
        let planar = textureSampleLevel(planar_texture, probe_sampler, in.clip.xy * planar_data.inv_view_size, 0.0);
        let w = planar.a * clamp(1.0 - roughness / PLANAR_MAX_ROUGHNESS, 0.0, 1.0);
        reflection = mix(reflection, planar.rgb, w);
    }

    // Refraction at the surface. Entering (a front face): n1 = air, n2 = ior. Leaving (the
    // back face of a double-sided material, seen from inside the medium): n1 = ior,
    // n2 = air. WGSL's refract takes n1/n2 and returns zero on total internal reflection,
    // where the reflection takes over.
    var transmitted = ambient * base.rgb;
    if (transmission > 0.0 && (frame.flags & REFRACTION_LC) != 0u) {
        let ior = max(draw.params.w, 1.0);
        let leaving = !front_facing && draw.flags.x != 0u;
        let eta = select(1.0 / ior, ior, leaving);
        let dispersion = bitcast<f32>(draw.flags.z);
        var refracted = vec3<f32>(0.0);
        if (dispersion > 0.0) {
            // Per-channel IOR: red bends least, blue most.
            let iors = vec3<f32>(ior - dispersion * 0.5, ior, ior + dispersion * 0.5);
            let etas = select(vec3<f32>(1.0) / iors, iors, leaving);
            for (var c = 0; c < 3; c++) {
                let t = refract(-v, n, etas[c]);
                let sampled = sample_probes(p, select(reflect(-v, n), t, dot(t, t) > 0.0), roughness, pinned);
                refracted[c] = (sampled.radiance + (1.0 - sampled.weight) * ambient)[c];
            }
        } else {
            let t = refract(-v, n, eta);
            if (dot(t, t) > 0.0) {
                let sampled = sample_probes(p, t, roughness, pinned);
                refracted = sampled.radiance + (1.0 - sampled.weight) * ambient;
            } else {
                refracted = reflection;
            }
        }
        transmitted = refracted * base.rgb;
    }

    let diffuse_albedo = (vec3<f32>(1.0) - f_env) * (1.0 - metallic) * base.rgb;
    let indirect = diffuse_albedo * ambient * (1.0 - transmission)
        + (vec3<f32>(1.0) - f_env) * (1.0 - metallic) * transmission * transmitted
        + f_env * reflection;
    // Direct light, each light's share seen through the room's boundary (LC shadows).
    var direct = vec3<f32>(0.0);
    // For the LC-visibility debug view: visibility weighted by each light's share.
    var lc_visibility = vec3<f32>(0.0);
    var lc_weight = 0.0;
    for (var i = 0u; i < min(frame.light_count, MAX_LIGHTS); i++) {
        let light = frame.lights[i];
        let ls = sample_light(light, p);
        let unshadowed = brdf_times_cos(surface, n, v, ls.to_light) * ls.irradiance;
        // Facing away or out of range: no light to shadow, skip the lookups.
        if (all(unshadowed <= vec3<f32>(0.0))) {
            continue;
        }
        var visibility = vec3<f32>(1.0);
        if ((frame.flags & SHADOWS_LC) != 0u && light.params.w > 0.5) {
            let is_local = u32(light.position_kind.w) != LIGHT_DIRECTIONAL;
            visibility = probe_light_visibility(p, ls.to_light, light.params.y, is_local, light.position_kind.xyz);
        }
        let share = dot(unshadowed, vec3<f32>(0.2126, 0.7152, 0.0722));
        lc_visibility += visibility * share;
        lc_weight += share;
        // Final direct visibility = LC visibility x shadow-map visibility (DESIGN.md §2.5).
        if ((frame.flags & SHADOWS_MAP) != 0u && light.params.z >= 0.0) {
            visibility *= shadow_map_visibility(u32(light.params.z), p, n);
        }
        direct += unshadowed * visibility;
    }
    direct *= 1.0 - transmission * (1.0 - metallic);
    let emitted = draw.emissive_metallic.rgb * textureSample(emissive_texture, emissive_sampler, in.uv).rgb;
    if (frame.debug_view == 1u) {
        return vec4<f32>(lc_visibility / max(lc_weight, 1e-6), 1.0);
    }
    if (frame.debug_view == 2u) {
        return vec4<f32>(reflection, 1.0);
    }
    return vec4<f32>(direct + indirect + emitted, base.a);
}

// What the LC shadow bake stores for a boundary surface (DESIGN.md §2.4): its
// transmittance, RGB tinted by the base colour (stained glass), A scalar. Opaque
// surfaces store 0; where the bake sees no surface (an opening) the clear colour, 1.
@fragment
fn fs_transmittance(in: VertexOutput) -> @location(0) vec4<f32> {
    let base = draw.base_color * in.color * textureSample(base_color_texture, base_color_sampler, in.uv);
    let t = draw.params.z;
    return vec4<f32>(base.rgb * t, t);
}
