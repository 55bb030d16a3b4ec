// Probe relight: the radiance of each base-level texel of a probe's faces, computed from
// its surface bake (what the surface seen through the texel is, engine/src/render/probes/
// surface.rs) with the shading the frame and the forward bake use (`shade_surface`,
// common/shading.wgsl): the ambient, the emitted light and every light of the frame
// uniforms, each LC-shadowed through the probe's own transmittance, seen from C. A texel
// that sees no surface takes the sky, as the forward bake's clear colour. Output: level 0
// of the 16-bit scratch cube, which the prefilter then filters as after a forward bake.
// Invocation id: texel x, y and face z.
// Bind groups: 0 frame (C as the camera, the lights, the ambient), 1 the bake's one-probe
// draw (its probe slot, every light in its mask), 2 the surface bake and the target,
// 3 the environment (the atlas, with the bake's probe uniforms).

//!include common/variant.wgsl
//!include common/frame.wgsl
//!include common/draw.wgsl
//!include common/environment.wgsl
//!include common/brdf.wgsl
//!include common/lights.wgsl
//!include common/local_correction.wgsl
//!include common/probes.wgsl
//!include common/shadows.wgsl
//!include common/cube.wgsl
//!include common/shading.wgsl

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
@group(1) @binding(0) var<uniform> draw: DrawUniforms;
@group(2) @binding(0) var albedo_alpha_texture: texture_2d_array<f32>;
@group(2) @binding(1) var normal_metallic_texture: texture_2d_array<f32>;
@group(2) @binding(2) var emitted_roughness_texture: texture_2d_array<f32>;
@group(2) @binding(3) var distance_transmission_texture: texture_2d_array<f32>;
@group(2) @binding(4) var radiance: texture_storage_2d_array<rgba16float, write>;

@compute @workgroup_size(8, 8, 1)
fn cs_relight(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(albedo_alpha_texture).x;
    if (id.x >= size || id.y >= size) {
        return;
    }
    let texel = vec2<i32>(id.xy);
    let face = i32(id.z);
    let distance_transmission = textureLoad(distance_transmission_texture, texel, face, 0).xy;
    if (distance_transmission.x <= 0.0) {
        textureStore(radiance, texel, face, vec4<f32>(frame.ambient_sky, 1.0));
        return;
    }
    let albedo_alpha = textureLoad(albedo_alpha_texture, texel, face, 0);
    let normal_metallic = textureLoad(normal_metallic_texture, texel, face, 0);
    let emitted_roughness = textureLoad(emitted_roughness_texture, texel, face, 0);
    // The face camera's ray through the texel centre, where the rasterizer shaded it.
    let direction = cube_face_direction(id.z, (vec2<f32>(id.xy) + 0.5) / f32(size));
    let position = frame.camera_position + direction * distance_transmission.x;
    let n = normalize(normal_metallic.xyz);
    let s = Surface(
        position,
        n,
        normalize(frame.camera_position - position),
        albedo_alpha.rgb,
        normal_metallic.w,
        emitted_roughness.w,
        false,
        hemisphere_ambient(n),
        draw_probe_weights(position, n),
        distance_transmission.y,
        emitted_roughness.rgb,
        albedo_alpha.a,
    );
    textureStore(radiance, texel, face, shade_surface(s, vec2<f32>(0.0)));
}
