// Packs one mip level of a probe cube (six faces of a 16-bit float texture) into the
// texel layout of an atlas format, in a buffer whose rows are padded for the copy into
// the atlas (WebGPU renders and writes neither packed format without optional features,
// but copies into both). One entry point per format; invocation id: texel x, y, face z.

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

// An unsigned small float of 5 exponent bits and 11 - `dropped` (6 or 5) mantissa bits:
// the half float's bits without the sign and the `dropped` lowest mantissa bits, rounded
// to nearest. The formats share the half float's exponent bias (15), so denormals carry
// over; `largest` (the format's largest finite value) keeps the rounding off infinity.
fn small_float_bits(value: f32, largest: f32, dropped: u32) -> u32 {
    let half_bits = pack2x16float(vec2<f32>(clamp(value, 0.0, largest), 0.0)) & 0xffffu;
    return (half_bits + (1u << (dropped - 1u))) >> dropped;
}

@compute @workgroup_size(8, 8, 1)
fn cs_store_rgba16float(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= level.size || id.y >= level.size) {
        return;
    }
    let v = textureLoad(source, id.xy, id.z, 0);
    let at = row_start(id.y, id.z) + 2u * id.x;
    packed[at] = pack2x16float(v.rg);
    packed[at + 1u] = pack2x16float(v.ba);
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
    let r = small_float_bits(v.r, 65024.0, 4u);
    let g = small_float_bits(v.g, 65024.0, 4u);
    let b = small_float_bits(v.b, 64512.0, 5u);
    packed[row_start(id.y, id.z) + id.x] = r | (g << 11u) | (b << 22u);
}
