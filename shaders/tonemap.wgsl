// Tone mapping: HDR scene colour -> display colour. A full-screen triangle reads the HDR
// target, applies exposure and the chosen curve, and writes the output target (whose
// sRGB format, or `encode_srgb`, does the transfer function). When the scene was drawn
// below the output's size (`render.scale`), the HDR target is scaled up here with a
// Catmull-Rom filter, before the curve, so the filter works on linear light and the HUD,
// drawn after, stays at the output's resolution.

// The curves, as `TonemapUniforms::curve` names them (Rust: `uniforms::TONE_CURVE_*`).
const TONE_CURVE_ACES: u32 = 0u;
const TONE_CURVE_REINHARD: u32 = 1u;
const TONE_CURVE_CLAMP: u32 = 2u;

// The HDR target is smaller than the output and is filtered up; false: the same size,
// fetched texel for texel. A pipeline constant, so a frame at full scale pays nothing
// for the filter (a branch on a uniform would cost it on a CPU rasterizer).
override UPSCALE: bool = false;

struct TonemapUniforms {
    exposure: f32,
    // One of TONE_CURVE_*.
    curve: u32,
    // 1 when the output format is not sRGB and the shader must encode.
    encode_srgb: u32,
    _pad0: u32,
    // 1 / the output's size in pixels: a fragment's uv in the HDR target.
    inv_output_size: vec2<f32>,
    _pad1: f32,
    _pad2: f32,
}

@group(0) @binding(0) var<uniform> tonemap: TonemapUniforms;
@group(0) @binding(1) var hdr_texture: texture_2d<f32>;
// Bilinear, clamped to the edge: the upscale's taps.
@group(0) @binding(2) var hdr_sampler: sampler;

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
}

@vertex
fn vs_fullscreen(@builtin(vertex_index) index: u32) -> VertexOutput {
    // One triangle covering the screen: (-1,-1), (3,-1), (-1,3).
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    var out: VertexOutput;
    out.clip = vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
    return out;
}

// One bilinear tap of the HDR target.
fn tap(u: f32, v: f32) -> vec3<f32> {
    return textureSampleLevel(hdr_texture, hdr_sampler, vec2<f32>(u, v), 0.0).rgb;
}

// Catmull-Rom filtering of the HDR target at `uv`: the 4x4 texels around it, weighted
// by the Catmull-Rom spline, from nine bilinear taps (each pair of middle texels folded
// into one tap between them; Pettineo, "Bicubic filtering in fewer taps"). Sharper than
// bilinear, without its blur; its lobes can undershoot, so the result is kept >= 0.
fn catmull_rom(uv: vec2<f32>) -> vec3<f32> {
    let size = vec2<f32>(textureDimensions(hdr_texture));
    let p = uv * size;
    let centre = floor(p - 0.5) + 0.5;
    let f = p - centre;
    let w0 = f * (-0.5 + f * (1.0 - 0.5 * f));
    let w1 = 1.0 + f * f * (-2.5 + 1.5 * f);
    let w2 = f * (0.5 + f * (2.0 - 1.5 * f));
    let w3 = f * f * (-0.5 + 0.5 * f);
    let w12 = w1 + w2;
    let t0 = (centre - 1.0) / size;
    let t12 = (centre + w2 / w12) / size;
    let t3 = (centre + 2.0) / size;
    var sum = vec3<f32>(0.0);
    sum += (tap(t0.x, t0.y) * w0.x + tap(t12.x, t0.y) * w12.x + tap(t3.x, t0.y) * w3.x) * w0.y;
    sum += (tap(t0.x, t12.y) * w0.x + tap(t12.x, t12.y) * w12.x + tap(t3.x, t12.y) * w3.x) * w12.y;
    sum += (tap(t0.x, t3.y) * w0.x + tap(t12.x, t3.y) * w12.x + tap(t3.x, t3.y) * w3.x) * w3.y;
    return max(sum, vec3<f32>(0.0));
}

// Narkowicz 2015, "ACES Filmic Tone Mapping Curve".
fn aces_fit(x: vec3<f32>) -> vec3<f32> {
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), vec3<f32>(0.0), vec3<f32>(1.0));
}

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    var scene: vec3<f32>;
    if (UPSCALE) {
        scene = catmull_rom(in.clip.xy * tonemap.inv_output_size);
    } else {
        // Same size as the output: fetch texel-exact, no filtering.
        scene = textureLoad(hdr_texture, vec2<i32>(in.clip.xy), 0).rgb;
    }
    let hdr = scene * tonemap.exposure;
    var mapped: vec3<f32>;
    if (tonemap.curve == TONE_CURVE_ACES) {
        mapped = aces_fit(hdr);
    } else if (tonemap.curve == TONE_CURVE_REINHARD) {
        mapped = hdr / (vec3<f32>(1.0) + hdr);
    } else {
        // TONE_CURVE_CLAMP
        mapped = clamp(hdr, vec3<f32>(0.0), vec3<f32>(1.0));
    }
    if (tonemap.encode_srgb != 0u) {
        mapped = linear_to_srgb(mapped);
    }
    return vec4<f32>(mapped, 1.0);
}
