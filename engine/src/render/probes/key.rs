//! The key of a probe's bake, and the one judgement of whether a bake is current: a bake
//! is current exactly when the key of the scene now, judged against what its bake point
//! saw, equals the key it was baked with.
//!
//! The key is not a list of fields. It hashes what the bake sends to the GPU and reads
//! there, built by the same functions the bake records with (`inputs.rs`):
//! the six face views' uniforms (camera, ambient, lights), the probe uniforms, the clear
//! values, the prefilter's parameter blocks, the composed shader sources and the
//! overridable constants of every pipeline variant it draws with, and for each draw it
//! draws: its uniforms (transform, material, reach), its mesh's vertex and index bytes,
//! its textures' texels and samplers. A field added to a light, a material or a setting
//! reaches the GPU through one of these, so it is in the key without this file changing.
//!
//! Only what the bake can see counts: a draw enters the key when its world bounds may be
//! seen from the bake point past the depths the bake recorded ([`SeenDistances`]), in
//! the radiance pass (every static draw) or the transmittance pass (the boundary), and a
//! light only when it reaches one of those draws (the shader skips the others), its
//! LC-shadow fields only where the bake's shading reads them ([`lc_shadow_as_read`]).
//! An occluded draw changes no texel of the bake, so editing it leaves the bake current;
//! moving it into sight makes it seen, and the key changes. The visibility test is
//! conservative (a box for a mesh, depths rounded away from the bake point), so a bake
//! is never judged current when baking again would change it.
//!
//! Inputs: the world, its assets and settings, a probe and its bake's seen distances.
//! Output: a [`BakeKey`], with the full key (`game check`, load, the editor, the web
//! build's served bakes) and the key of the geometry alone, without the lights (play's
//! background re-bakes: the sun moves every frame, and LC shadows follow it without a
//! bake).

use super::atlas::full_chain;
use super::inputs::{
    bake_probe_uniforms, bakes, bakes_boundary, face_uniforms, radiance_clear, BakeInputs, RADIANCE_FRAME,
    TRANSMITTANCE_CLEAR, TRANSMITTANCE_FRAME,
};
use super::prefilter::bake_parameters;
use super::seen::SeenDistances;
use crate::assets::{Aabb, Assets};
use crate::components::{MeshHandle, ReflectionProbe, TextureHandle};
use crate::render::gpu_scene::DrawItem;
use crate::render::uniforms::{GpuLight, LIGHT_DIRECTIONAL};
use crate::render::variant::{FrameVariant, VariantKey};
use crate::settings::RenderSettings;
use glam::{Mat4, Vec3};
use hecs::World;
use std::collections::HashMap;

/// Bumped whenever the bake's output for the same inputs changes in a way the hashed
/// inputs cannot show (a new pass, another file layout). 3: the storage formats left
/// the key (files name their own).
pub const BAKE_FORMAT_VERSION: u64 = 3;

/// The atlas slot the key is computed for: a bake into any slot draws the same texels,
/// so the slot, an address, is the one uploaded value the key replaces.
const KEY_SLOT: u32 = 0;

/// FNV-1a, 64 bit: stable across runs, platforms and compiler versions.
#[derive(Clone, Copy)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    pub fn bytes(&mut self, data: &[u8]) -> &mut Self {
        for b in data {
            self.0 ^= *b as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
        self
    }
    pub fn f32s(&mut self, values: &[f32]) -> &mut Self {
        for v in values {
            self.bytes(&v.to_le_bytes());
        }
        self
    }
    pub fn u64(&mut self, v: u64) -> &mut Self {
        self.bytes(&v.to_le_bytes())
    }
    pub fn finish(&self) -> u64 {
        self.0
    }
}

/// A bake's key: everything it read, and the same without the lights.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BakeKey {
    pub full: u64,
    pub geometry: u64,
}

/// One draw's share of the key: its uniforms, mesh, textures and pipeline constants.
fn draw_hash(
    assets: &Assets,
    d: &DrawItem,
    meshes: &mut HashMap<MeshHandle, u64>,
    textures: &mut HashMap<TextureHandle, u64>,
) -> u64 {
    let mut h = Fnv::default();
    h.bytes(bytemuck::bytes_of(&d.uniforms));
    let mesh = *meshes.entry(d.mesh).or_insert_with(|| {
        let data = assets.mesh(d.mesh);
        Fnv::default()
            .bytes(bytemuck::cast_slice(&data.vertices))
            .bytes(bytemuck::cast_slice(&data.indices))
            .finish()
    });
    h.u64(mesh);
    for t in [d.textures.base_color, d.textures.normal, d.textures.emissive] {
        let texture = t.map_or(0, |t| *textures.entry(t).or_insert_with(|| texture_hash(assets, t)));
        h.u64(texture);
    }
    let mut variant = |frame: FrameVariant| {
        for (name, value) in VariantKey::new(frame, d.material).constants() {
            h.bytes(name.as_bytes()).u64(value.to_bits());
        }
    };
    variant(RADIANCE_FRAME);
    if d.shadow_role == crate::components::ShadowRole::Boundary {
        variant(TRANSMITTANCE_FRAME);
    }
    h.finish()
}

/// A texture as the GPU gets it: size, texels, colour space, sampler.
fn texture_hash(assets: &Assets, t: TextureHandle) -> u64 {
    let tex = assets.texture(t);
    let mut h = Fnv::default();
    h.u64(tex.width as u64)
        .u64(tex.height as u64)
        .bytes(&tex.rgba8)
        .u64(tex.srgb as u64);
    // Field by field: a derived `Hash` writes enum discriminants as `isize`, whose width
    // differs between native and wasm32, and the browser loads native bakes.
    let s = &tex.sampler;
    for v in [s.wrap_u as u64, s.wrap_v as u64, s.mag as u64, s.min as u64] {
        h.u64(v);
    }
    h.u64(s.mipmap.map_or(0, |f| 1 + f as u64));
    h.finish()
}

/// The bake inputs of one world, with lights or without, and each draw's hash.
struct Scope {
    inputs: BakeInputs,
    draw_hashes: Vec<u64>,
    /// Per draw: its mesh's bounds and where the draw puts them.
    shapes: Vec<(Aabb, Mat4)>,
}

impl Scope {
    fn new(world: &World, assets: &Assets, lit: bool) -> Self {
        let inputs = BakeInputs::gather(world, assets, KEY_SLOT, lit);
        let (mut meshes, mut textures) = (HashMap::new(), HashMap::new());
        let draw_hashes = inputs
            .draws
            .iter()
            .map(|d| draw_hash(assets, d, &mut meshes, &mut textures))
            .collect();
        let shapes = inputs
            .draws
            .iter()
            .map(|d| (assets.mesh(d.mesh).bounds, Mat4::from_cols_array_2d(&d.uniforms.model)))
            .collect();
        Scope {
            inputs,
            draw_hashes,
            shapes,
        }
    }

    /// Per draw: whether `probe`'s bake draws it where its bake point may see it.
    fn seen_draws(&self, probe: &ReflectionProbe, seen: &SeenDistances) -> Vec<bool> {
        self.inputs
            .draws
            .iter()
            .zip(&self.shapes)
            .map(|(d, (local, model))| {
                bakes(probe, d) && seen.may_see(probe.bake_position, local, model, bakes_boundary(probe, d))
            })
            .collect()
    }

    /// The key of `probe`'s bake, with `seen_draws` (of [`Scope::seen_draws`]: the lit and
    /// unlit scopes hold the same draws in the same order) the draws it may see.
    fn key(&self, shaders: u64, settings: &RenderSettings, probe: &ReflectionProbe, seen_draws: &[bool]) -> u64 {
        let mut draws = Vec::new();
        let mut lights_read = 0u32;
        let mut sees_boundary = false;
        for ((d, hash), seen) in self.inputs.draws.iter().zip(&self.draw_hashes).zip(seen_draws) {
            if *seen {
                draws.push(*hash);
                lights_read |= d.uniforms.light_mask;
                sees_boundary |= bakes_boundary(probe, d);
            }
        }
        draws.sort_unstable();
        // A light no drawn surface is lit by is never read (the shader walks the mask).
        let lights: Vec<GpuLight> = self
            .inputs
            .lights
            .iter()
            .enumerate()
            .map(|(i, l)| {
                if lights_read & (1 << i) != 0 {
                    lc_shadow_as_read(*l, probe, sees_boundary)
                } else {
                    GpuLight::default()
                }
            })
            .collect();
        let mut h = Fnv::default();
        h.u64(BAKE_FORMAT_VERSION).u64(shaders);
        for face in face_uniforms(probe, settings, &lights) {
            h.bytes(bytemuck::bytes_of(&face));
        }
        h.bytes(bytemuck::bytes_of(&bake_probe_uniforms(
            probe,
            KEY_SLOT,
            full_chain(probe.resolution),
        )));
        h.f32s(&radiance_clear(settings)).f32s(&TRANSMITTANCE_CLEAR);
        for block in bake_parameters(probe.resolution, probe.mips) {
            h.bytes(bytemuck::bytes_of(&block));
        }
        h.u64(probe.resolution as u64).u64(probe.mips as u64);
        // Not the formats the cubes are stored in: each file names its own, and the
        // loader takes a bake only into an atlas of those (`cache.rs`,
        // `read_current_bake`).
        for d in draws {
            h.u64(d);
        }
        h.finish()
    }
}

/// `light` with its LC-shadow fields zeroed where the radiance bake's shading cannot
/// read them (`probe_light_visibility` in `shaders/common/probes.wgsl`, the bake's one
/// probe at weight 1): a light that casts no LC shadow never reads its softness; and
/// the shadow is 1, on or off, when the bake draws no boundary (its transmittance stays
/// the clear value, 1) or when a point or spot light stands inside the proxy box (the
/// technique does not shadow a light inside the room). "Inside" keeps a margin, so the
/// GPU's rounding cannot put a light this judges inside outside.
fn lc_shadow_as_read(mut light: GpuLight, probe: &ReflectionProbe, sees_boundary: bool) -> GpuLight {
    const INSIDE_MARGIN: f32 = 1e-3;
    let in_box = probe
        .proxy
        .world_to_unit()
        .transform_point3(Vec3::from(light.position))
        .abs();
    let local_inside = light.kind != LIGHT_DIRECTIONAL && in_box.max_element() < 1.0 - INSIDE_MARGIN;
    if light.lc_shadows == 0 || !sees_boundary || local_inside {
        light.lc_shadows = 0;
        light.lc_softness = 0.0;
    }
    light
}

/// Judges the bakes of one world: its bake inputs gathered once, then a key per probe.
pub struct BakeJudge<'a> {
    settings: &'a RenderSettings,
    shaders: u64,
    lit: Option<Scope>,
    unlit: Scope,
}

impl<'a> BakeJudge<'a> {
    /// Both keys (load, `game check`, the editor, the web build).
    pub fn new(world: &World, assets: &Assets, settings: &'a RenderSettings) -> Self {
        BakeJudge {
            settings,
            shaders: shaders_hash(),
            lit: Some(Scope::new(world, assets, true)),
            unlit: Scope::new(world, assets, false),
        }
    }

    /// The geometry key only (play's background re-bakes), at half the cost.
    pub fn geometry_only(world: &World, assets: &Assets, settings: &'a RenderSettings) -> Self {
        BakeJudge {
            settings,
            shaders: shaders_hash(),
            lit: None,
            unlit: Scope::new(world, assets, false),
        }
    }

    /// The key of `probe`'s bake for this world, judged against what its bake saw
    /// (`full` is 0 for a judge made with [`BakeJudge::geometry_only`]).
    pub fn key(&self, probe: &ReflectionProbe, seen: &SeenDistances) -> BakeKey {
        let seen_draws = self.unlit.seen_draws(probe, seen);
        BakeKey {
            full: self
                .lit
                .as_ref()
                .map_or(0, |s| s.key(self.shaders, self.settings, probe, &seen_draws)),
            geometry: self.unlit.key(self.shaders, self.settings, probe, &seen_draws),
        }
    }
}

/// The composed sources of the bake's shaders: editing them makes every bake stale.
fn shaders_hash() -> u64 {
    let mut h = Fnv::default();
    for shader in ["forward.wgsl", "probes/prefilter.wgsl", "probes/store.wgsl"] {
        h.bytes(crate::shaders::compose(shader).unwrap_or_default().as_bytes());
    }
    h.finish()
}
