// Tone mapping: HDR scene colour -> display colour. A full-screen triangle reads the HDR
// target, applies exposure and the chosen curve, and writes the output target (whose
// sRGB format, or `encode_srgb`, does the transfer function).

// The curves, as `TonemapUniforms::curve` names them (Rust: `uniforms::TONE_CURVE_*`).
const TONE_CURVE_ACES: u32 = 0u;
const TONE_CURVE_REINHARD: u32 = 1u;
const TONE_CURVE_CLAMP: u32 = 2u;

struct TonemapUniforms {
    exposure: f32,
    // One of TONE_CURVE_*.
    curve: u32,
    // 1 when the output format is not sRGB and the shader must encode.
    encode_srgb: u32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> params: TonemapUniforms;
@group(0) @binding(1) var hdr_texture: texture_2d<f32>;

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
    // Same size as the output: fetch texel-exact, no filtering.
    let hdr = textureLoad(hdr_texture, vec2<i32>(in.clip.xy), 0).rgb * params.exposure;
    var mapped: vec3<f32>;
    if (params.curve == TONE_CURVE_ACES) {
        mapped = aces_fit(hdr);
    } else if (params.curve == TONE_CURVE_REINHARD) {
        mapped = hdr / (vec3<f32>(1.0) + hdr);
    } else {
        // TONE_CURVE_CLAMP
        mapped = clamp(hdr, vec3<f32>(0.0), vec3<f32>(1.0));
    }
    if (params.encode_srgb != 0u) {
        mapped = linear_to_srgb(mapped);
    }
    return vec4<f32>(mapped, 1.0);
}
