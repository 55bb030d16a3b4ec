// Local-cubemap probes (bind group 3): the probe list, influence weights, and the blended,
// locally corrected radiance lookup. Needs common/local_correction.wgsl. Mirrors
// `ProbeUniforms` in engine/src/render/uniforms.rs.

const MAX_PROBES: u32 = 8u;

struct GpuProbe {
    // World -> proxy box, the box being [-1, 1]^3.
    proxy_world_to_box: mat4x4<f32>,
    // World -> influence box in metres (rotation + translation only).
    influence_world_to_local: mat4x4<f32>,
    // xyz: bake position C; w: cube array layer.
    bake_position_layer: vec4<f32>,
    // xyz: influence half extents (m); w: blend margin (m).
    influence_half_margin: vec4<f32>,
    // x: radiance mip count; y: 1 = local correction on, 0 = infinite lookup;
    // z: transmittance mip count; w: 1 = shadows only (a bake's own probe, whose
    // radiance is not there yet).
    params: vec4<f32>,
}

struct ProbeUniforms {
    count: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    probes: array<GpuProbe, MAX_PROBES>,
}

@group(3) @binding(0) var<uniform> probe_data: ProbeUniforms;
@group(3) @binding(1) var probe_radiance: texture_cube_array<f32>;
@group(3) @binding(2) var probe_sampler: sampler;
@group(3) @binding(3) var probe_transmittance: texture_cube_array<f32>;

// Weight of probe `i` at `p`: 1 deep inside the influence box, falling linearly to 0
// across the blend margin inside its faces, 0 outside.
fn probe_weight(i: u32, p: vec3<f32>) -> f32 {
    let probe = probe_data.probes[i];
    let q = abs((probe.influence_world_to_local * vec4<f32>(p, 1.0)).xyz);
    let inside = probe.influence_half_margin.xyz - q;
    let depth = min(min(inside.x, inside.y), inside.z);
    let margin = max(probe.influence_half_margin.w, 1e-4);
    return clamp(depth / margin, 0.0, 1.0);
}

// Radiance arriving at `p` from direction `d`, from probe `i`, at roughness `roughness`.
fn probe_radiance_lookup(i: u32, p: vec3<f32>, d: vec3<f32>, roughness: f32) -> vec3<f32> {
    let probe = probe_data.probes[i];
    var dir = d;
    if (probe.params.y > 0.5) {
        dir = local_correct(p, d, probe.proxy_world_to_box, probe.bake_position_layer.xyz);
    }
    let lod = roughness * (probe.params.x - 1.0);
    let layer = i32(probe.bake_position_layer.w);
    return textureSampleLevel(probe_radiance, probe_sampler, dir, layer, lod).rgb;
}

struct ProbeSample {
    radiance: vec3<f32>,
    // Total weight of the probes (<= 1); the rest falls back to the ambient term.
    weight: f32,
}

// Blends every probe whose influence contains `p`; weights are normalised when they
// overlap past 1, so they always sum to at most 1. `pinned` >= 0 uses that probe alone
// (when it is bound: bakes bind no probes at all).
fn sample_probes(p: vec3<f32>, d: vec3<f32>, roughness: f32, pinned: i32) -> ProbeSample {
    if (pinned >= 0 && u32(pinned) < probe_data.count && probe_data.probes[pinned].params.w < 0.5) {
        return ProbeSample(probe_radiance_lookup(u32(pinned), p, d, roughness), 1.0);
    }
    var total = 0.0;
    var radiance = vec3<f32>(0.0);
    for (var i = 0u; i < min(probe_data.count, MAX_PROBES); i++) {
        let w = select(probe_weight(i, p), 0.0, probe_data.probes[i].params.w > 0.5);
        if (w > 0.0) {
            radiance += w * probe_radiance_lookup(i, p, d, roughness);
            total += w;
        }
    }
    if (total > 1.0) {
        return ProbeSample(radiance / total, 1.0);
    }
    return ProbeSample(radiance, total);
}

// LC shadows (DESIGN.md §2.4): how much of a light arrives at `p` along `to_light` through
// the room's boundary. The corrected vector finds where the ray leaves the proxy box (H);
// the farther H is, the blurrier the mip: lod = softness * |H - P|. Blended over the
// probes like radiance; where no probe reaches, the light is unshadowed. The technique
// assumes the light is outside the boundary: a point or spot light (`is_local`, at
// `light_position`) inside a probe's proxy box is not shadowed by that probe.
fn probe_light_visibility(p: vec3<f32>, to_light: vec3<f32>, softness: f32, is_local: bool, light_position: vec3<f32>) -> vec3<f32> {
    var total = 0.0;
    var visibility = vec3<f32>(0.0);
    for (var i = 0u; i < min(probe_data.count, MAX_PROBES); i++) {
        let w = probe_weight(i, p);
        if (w > 0.0) {
            let probe = probe_data.probes[i];
            let light_in_box = abs((probe.proxy_world_to_box * vec4<f32>(light_position, 1.0)).xyz);
            if (is_local && max(max(light_in_box.x, light_in_box.y), light_in_box.z) <= 1.0) {
                visibility += vec3<f32>(w);
                total += w;
                continue;
            }
            let c = probe.bake_position_layer.xyz;
            let corrected = local_correct(p, to_light, probe.proxy_world_to_box, c);
            let lod = clamp(softness * length(corrected + c - p), 0.0, probe.params.z - 1.0);
            var dir = to_light;
            if (probe.params.y > 0.5) {
                dir = corrected;
            }
            let layer = i32(probe.bake_position_layer.w);
            visibility += w * textureSampleLevel(probe_transmittance, probe_sampler, dir, layer, lod).rgb;
            total += w;
        }
    }
    if (total > 1.0) {
        return visibility / total;
    }
    return visibility + vec3<f32>(1.0 - total);
}
