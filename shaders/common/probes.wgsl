// Local-cubemap probes: influence weights, the blended and locally corrected radiance
// lookup, and LC shadows. Each draw blends only its own probes (`draw.probe_slots`,
// chosen on the CPU by overlap with its bounds). Needs common/environment.wgsl,
// common/draw.wgsl (a `draw` uniform), common/variant.wgsl and
// common/local_correction.wgsl.

// Weight of `probe` at `p`: 1 deep inside the influence box, falling linearly to 0
// across the blend margin inside its faces, 0 outside.
fn probe_weight(probe: GpuProbe, p: vec3<f32>) -> f32 {
    let q = abs((probe.influence_world_to_local * vec4<f32>(p, 1.0)).xyz);
    let inside = probe.influence_half_extents - q;
    let depth = min(min(inside.x, inside.y), inside.z);
    let margin = max(probe.blend_margin, 1e-4);
    return clamp(depth / margin, 0.0, 1.0);
}

// The direction to look up in a probe's cube for a ray from `p` along `d`: locally
// corrected against its proxy box, or the ray direction itself (the "infinite" lookup).
fn probe_lookup_direction(probe: GpuProbe, p: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    if (LOCAL_CORRECTION) {
        return local_correct(p, d, probe.proxy_world_to_box, probe.bake_position);
    }
    return d;
}

// Distance-based roughness (Lagarde and de Rousiers, "Moving Frostbite to Physically
// Based Rendering", SIGGRAPH 2014 course notes, on local light probes): the cube was
// prefiltered as seen from the bake point C, but the lobe leaving the shaded point
// spreads only over the distance to where it meets the room (H), and seen from C, at
// |H - C|, it is that much narrower. So the roughness shrinks by |H - p| / |H - C|
// (never grows), blended back to the plain roughness as the surface gets rough, where
// the narrow-lobe approximation no longer holds. A mirror (0) stays 0.
fn distance_roughness(roughness: f32, to_hit: f32, from_bake_point: f32) -> f32 {
    let narrowed = clamp(to_hit / max(from_bake_point, 1e-4) * roughness, 0.0, roughness);
    return mix(narrowed, roughness, roughness);
}

// Radiance arriving at `p` from direction `d`, from the probe in atlas slot `slot`, at
// roughness `roughness` (narrowed by the distance to the room when locally corrected).
fn probe_radiance_lookup(slot: u32, p: vec3<f32>, d: vec3<f32>, roughness: f32) -> vec3<f32> {
    let probe = probe_data.probes[slot];
    let dir = probe_lookup_direction(probe, p, d);
    var r = roughness;
    if (LOCAL_CORRECTION && DISTANCE_ROUGHNESS) {
        // dir is H - C: the hit is C + dir.
        r = distance_roughness(roughness, length(probe.bake_position + dir - p), length(dir));
    }
    let lod = r * (probe.radiance_mips - 1.0);
    return textureSampleLevel(probe_radiance, probe_sampler, dir, i32(slot), lod).rgb;
}

// Normal-aware blending: over this distance (m) of the bake point in front of the
// surface's plane, a probe's share rises from NORMAL_BLEND_FLOOR to full.
const NORMAL_BLEND_DISTANCE: f32 = 0.5;
// The share left to a probe whose bake point is behind the surface: not zero, so that
// where every overlapping probe is behind (the back of a pillar) they keep their plain
// ratio, and the weights stay continuous.
const NORMAL_BLEND_FLOOR: f32 = 1e-3;

// How much a probe whose bake point is `bake_position` may light a surface at `p` with
// geometric normal `n`: a surface facing away from the bake point cannot have been
// seen from it, so it is most likely in another room, behind a wall.
fn bake_point_facing(bake_position: vec3<f32>, p: vec3<f32>, n: vec3<f32>) -> f32 {
    let in_front = dot(n, bake_position - p);
    return mix(NORMAL_BLEND_FLOOR, 1.0, clamp(in_front / NORMAL_BLEND_DISTANCE, 0.0, 1.0));
}

// The weights at `p` (geometric normal `n`) of the draw's probes: component k for
// `draw.probe_slots[k]`, 0 past `draw.probe_count`, summing to at most 1. The coverage
// (the sum) is the influence boxes' alone; where two or more overlap, it is shared in
// proportion to influence x bake_point_facing, so a wall's face takes nothing from the
// probe of the room behind it. A lone probe's weight is its influence, whatever the
// normal: the facing only chooses between probes, it never darkens. Computed once per
// fragment for every lookup below.
fn draw_probe_weights(p: vec3<f32>, n: vec3<f32>) -> vec4<f32> {
    var influence = vec4<f32>(0.0);
    var facing = vec4<f32>(0.0);
    var overlapping = 0u;
    for (var k = 0u; k < draw.probe_count; k++) {
        let probe = probe_data.probes[draw.probe_slots[k]];
        influence[k] = probe_weight(probe, p);
        if (influence[k] > 0.0) {
            overlapping += 1u;
            facing[k] = influence[k] * bake_point_facing(probe.bake_position, p, n);
        }
    }
    // Off, the influences alone (normalised in the lookups where they overlap past 1).
    if (!NORMAL_BLEND || overlapping < 2u) {
        return influence;
    }
    let coverage = min(dot(influence, vec4<f32>(1.0)), 1.0);
    return facing * (coverage / dot(facing, vec4<f32>(1.0)));
}

// The proxy error debug view: how far off, in degrees, each of the draw's probes'
// corrected lookup of surface point `p` is when a reflector at `eye` sees it: the
// lookup H - C against the true direction p - C, H where the ray from the eye (or from
// where it enters the proxy box, for an eye outside) leaves the box; blended by the
// probes' weights at `p`. Negative where no probe applies. (engine/src/render/probes/fit.rs
// measures the same angle from reflectors on the room's surfaces.)
fn proxy_error_deg(p: vec3<f32>, eye: vec3<f32>, weights: vec4<f32>) -> f32 {
    let d = p - eye;
    var total = 0.0;
    var error = 0.0;
    for (var k = 0u; k < draw.probe_count; k++) {
        let w = weights[k];
        if (w <= 0.0) {
            continue;
        }
        let probe = probe_data.probes[draw.probe_slots[k]];
        // Enter the box first: local_correct needs a ray starting inside it.
        let o_box = (probe.proxy_world_to_box * vec4<f32>(eye, 1.0)).xyz;
        let d_box = (probe.proxy_world_to_box * vec4<f32>(d, 0.0)).xyz;
        let safe = select(d_box, vec3<f32>(1e-9), d_box == vec3<f32>(0.0));
        let t1 = (vec3<f32>(-1.0) - o_box) / safe;
        let t2 = (vec3<f32>(1.0) - o_box) / safe;
        let t_enter = max(max(max(min(t1.x, t2.x), min(t1.y, t2.y)), min(t1.z, t2.z)), 0.0);
        let lookup = local_correct(eye + d * t_enter, d, probe.proxy_world_to_box, probe.bake_position);
        let truth = p - probe.bake_position;
        let angle = atan2(length(cross(lookup, truth)), dot(lookup, truth));
        error += w * degrees(angle);
        total += w;
    }
    if (total <= 0.0) {
        return -1.0;
    }
    return error / total;
}

// The debug view's colour for an error in degrees: green at 0, yellow at 3, red from
// 10; grey for none.
fn proxy_error_color(error_deg: f32) -> vec3<f32> {
    if (error_deg < 0.0) {
        return vec3<f32>(0.25);
    }
    if (error_deg < 3.0) {
        return mix(vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(1.0, 1.0, 0.0), error_deg / 3.0);
    }
    return mix(vec3<f32>(1.0, 1.0, 0.0), vec3<f32>(1.0, 0.0, 0.0), min((error_deg - 3.0) / 7.0, 1.0));
}

struct ProbeSample {
    radiance: vec3<f32>,
    // Total weight of the probes (<= 1); the rest falls back to the ambient term.
    weight: f32,
}

// Blends the draw's probes whose influence contains `p` (`weights` from
// draw_probe_weights); weights are normalised when they overlap past 1 (only without
// NORMAL_BLEND, or by rounding), so they always sum to at most 1. A PINNED_PROBE draw uses
// its pinned probe alone.
fn sample_probes(p: vec3<f32>, d: vec3<f32>, roughness: f32, weights: vec4<f32>) -> ProbeSample {
    if (PINNED_PROBE) {
        return ProbeSample(probe_radiance_lookup(draw.pinned_probe, p, d, roughness), 1.0);
    }
    var total = 0.0;
    var radiance = vec3<f32>(0.0);
    for (var k = 0u; k < draw.probe_count; k++) {
        let w = weights[k];
        if (w > 0.0) {
            radiance += w * probe_radiance_lookup(draw.probe_slots[k], p, d, roughness);
            total += w;
        }
    }
    if (total > 1.0) {
        return ProbeSample(radiance / total, 1.0);
    }
    return ProbeSample(radiance, total);
}

// LC shadows: how much of a light arrives at `p` along `to_light` through the room's
// boundary. The corrected vector finds where the ray leaves the proxy box (H); the
// farther H is, the blurrier the mip: lod = softness * |H - P|. Blended over the draw's
// probes like radiance (`weights` from draw_probe_weights); where none reaches, the light is unshadowed. The technique
// assumes the light is outside the boundary: a point or spot light (`is_local`, at
// `light_position`) inside a probe's proxy box is not shadowed by that probe.
fn probe_light_visibility(p: vec3<f32>, to_light: vec3<f32>, softness: f32, is_local: bool, light_position: vec3<f32>, weights: vec4<f32>) -> vec3<f32> {
    var total = 0.0;
    var visibility = vec3<f32>(0.0);
    for (var k = 0u; k < draw.probe_count; k++) {
        let w = weights[k];
        if (w > 0.0) {
            let slot = draw.probe_slots[k];
            let probe = probe_data.probes[slot];
            if (is_local) {
                let light_in_box = abs((probe.proxy_world_to_box * vec4<f32>(light_position, 1.0)).xyz);
                if (max(max(light_in_box.x, light_in_box.y), light_in_box.z) <= 1.0) {
                    visibility += vec3<f32>(w);
                    total += w;
                    continue;
                }
            }
            // The blur follows the true exit point H even for the infinite lookup.
            let c = probe.bake_position;
            let corrected = local_correct(p, to_light, probe.proxy_world_to_box, c);
            let lod = clamp(softness * length(corrected + c - p), 0.0, probe.transmittance_mips - 1.0);
            let dir = select(to_light, corrected, LOCAL_CORRECTION);
            visibility += w * textureSampleLevel(probe_transmittance, probe_sampler, dir, i32(slot), lod).rgb;
            total += w;
        }
    }
    if (total > 1.0) {
        return visibility / total;
    }
    return visibility + vec3<f32>(1.0 - total);
}
