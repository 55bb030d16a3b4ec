// Packs one mip level of a probe cube (six faces of a 16-bit float texture) into the
// texel layout of a packed atlas format, in a buffer whose rows are padded for the copy
// into the atlas (WebGPU renders and writes neither packed format without optional
// features, but copies into both). One entry point per format; invocation id: texel x,
// y, face z. (A 16-bit atlas takes a plain texture copy: no shader.)

struct StoreUniforms {
    // Edge in texels of the level.
    size: u32,
    // Words (u32) per padded row in the buffer.
    row_words: u32,
    // Where the level starts in the buffer, in words.
    level_offset_words: u32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> level: StoreUniforms;
@group(0) @binding(1) var source: texture_2d_array<f32>;
@group(0) @binding(2) var<storage, read_write> packed: array<u32>;

// The first word of texel row `y` of face `face`.
fn row_start(y: u32, face: u32) -> u32 {
    return level.level_offset_words + (face * level.size + y) * level.row_words;
}

// An unsigned small float of 5 exponent bits (bias 15) and `mantissa_bits` (6 or 5)
// mantissa bits, rounded to nearest (ties up) from the f32's bits: adding half of what is
// dropped carries into the exponent where it must, and the two exponent biases differ by
// 112. Below the smallest normal (2^-14) the format has denormals: a plain scaled count.
// `largest` (the format's largest finite value) keeps the rounding off infinity.
fn small_float_bits(value: f32, largest: f32, mantissa_bits: u32) -> u32 {
    let v = clamp(value, 0.0, largest);
    if (v < 6.103515625e-5) {
        return u32(round(v * exp2(14.0 + f32(mantissa_bits))));
    }
    let dropped = 23u - mantissa_bits;
    let rounded = bitcast<u32>(v) + (1u << (dropped - 1u));
    return (rounded >> dropped) - (112u << mantissa_bits);
}

@compute @workgroup_size(8, 8, 1)
fn cs_store_rgba8unorm(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= level.size || id.y >= level.size) {
        return;
    }
    packed[row_start(id.y, id.z) + id.x] = pack4x8unorm(textureLoad(source, id.xy, id.z, 0));
}

// B10G11R11: red in bits 0-10, green 11-21, blue 22-31.
@compute @workgroup_size(8, 8, 1)
fn cs_store_rg11b10ufloat(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= level.size || id.y >= level.size) {
        return;
    }
    let v = textureLoad(source, id.xy, id.z, 0);
    let r = small_float_bits(v.r, 65024.0, 6u);
    let g = small_float_bits(v.g, 65024.0, 6u);
    let b = small_float_bits(v.b, 64512.0, 5u);
    packed[row_start(id.y, id.z) + id.x] = r | (g << 11u) | (b << 22u);
}
