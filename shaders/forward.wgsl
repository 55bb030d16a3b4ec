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
//!include common/shading.wgsl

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

// What the shading reads of the fragment: its material (factors, vertex colour,
// textures), its normal, its probes' weights, the direction to the viewer.
fn fragment_surface(in: VertexOutput, front_facing: bool) -> Surface {
    let base = base_color(in);
    let leaving = DOUBLE_SIDED && !front_facing;
    let n = surface_normal(in, leaving);
    var probe_weights = vec4<f32>(0.0);
    if (LC_REFLECTIONS || LC_REFRACTION || LC_SHADOWS || DEBUG_VIEW == DEBUG_VIEW_PROXY_ERROR) {
        // The interpolated normal, not the normal map's: the weights follow the surface,
        // not its texels.
        probe_weights = draw_probe_weights(in.world_position, select(1.0, -1.0, leaving) * normalize(in.normal));
    }
    var emitted = draw.emissive;
    if (EMISSIVE_TEXTURE) {
        emitted *= textureSample(emissive_texture, emissive_sampler, in.uv).rgb;
    }
    return Surface(
        in.world_position,
        n,
        normalize(frame.camera_position - in.world_position),
        base.rgb,
        draw.metallic,
        draw.roughness,
        leaving,
        hemisphere_ambient(n),
        probe_weights,
        draw.transmission,
        emitted,
        base.a,
    );
}

@fragment
fn fs_main(in: VertexOutput, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    let s = fragment_surface(in, front_facing);
    if (DEBUG_VIEW == DEBUG_VIEW_PROXY_ERROR) {
        return vec4<f32>(proxy_error_color(proxy_error_deg(s.position, frame.camera_position, s.probe_weights)), 1.0);
    }
    return shade_surface(s, in.clip.xy);
}

// What a probe's surface bake stores per texel of its faces: what `shade_surface` reads
// of the surface (engine/src/render/probes/surface.rs names the targets and formats).
// The relight rebuilds the position from the distance along the texel's direction, the
// viewer direction and the ambient from C and the normal, the weights from the bake's
// probe; `leaving` is read by refraction only, which a bake does not draw.
struct SurfaceTexels {
    @location(0) albedo_alpha: vec4<f32>,
    @location(1) normal_metallic: vec4<f32>,
    @location(2) emitted_roughness: vec4<f32>,
    @location(3) distance_transmission: vec2<f32>,
}

@fragment
fn fs_surface(in: VertexOutput, @builtin(front_facing) front_facing: bool) -> SurfaceTexels {
    let s = fragment_surface(in, front_facing);
    return SurfaceTexels(
        vec4<f32>(s.base_color, s.alpha),
        vec4<f32>(s.normal, s.metallic),
        vec4<f32>(s.emitted, s.roughness),
        vec2<f32>(length(s.position - frame.camera_position), s.transmission),
    );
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
