//! The key of a probe's bake, and the one judgement of whether a bake is current: a bake
//! is current exactly when the key of the scene now, judged against what its bake point
//! saw, equals the key it was baked with.
//!
//! The key is not a list of fields. It hashes what the bake sends to the GPU and reads
//! there, built by the same functions the bake records with (`render/probe_bake.rs`):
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

use crate::assets::{Aabb, Assets};
use crate::components::{MeshHandle, ReflectionProbe, TextureHandle};
use crate::cube_file::CubeData;
use crate::render::gpu_scene::DrawItem;
use crate::render::prefilter::bake_parameters;
use crate::render::probe_bake::{
    bake_probe_uniforms, bakes, bakes_boundary, face_uniforms, radiance_clear, BakeInputs, ProbeBakePass, FACE_BASES,
    FACE_FAR, FACE_NEAR, TRANSMITTANCE_CLEAR,
};
use crate::render::probes::full_chain;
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

/// The smallest f16 at or above `x` (x ≥ 0), as f32: a distance stored in a bake file,
/// rounded away from the bake point so the visibility test stays conservative.
fn f16_at_or_above(x: f32) -> f32 {
    let h = half::f16::from_f32(x);
    if h.to_f32() >= x {
        h.to_f32()
    } else {
        half::f16::from_bits(h.to_bits() + 1).to_f32()
    }
}

/// What a finished bake's point saw: for each face texel, the view depth (metres along
/// the face's forward axis) of the nearest surface the bake drew there, in the radiance
/// pass (every static draw) and in the transmittance pass (the boundary alone); the far
/// plane where it saw nothing. Faces in cube order, rows from the top. Values are
/// f16-representable, rounded up, so the file holds them exactly.
#[derive(Clone, Debug, PartialEq)]
pub struct SeenDistances {
    size: u32,
    radiance: Vec<f32>,
    boundary: Vec<f32>,
    /// The farthest depth of each [`TILE`]-texel square of each face, of each pass: a
    /// box nearer than none of a tile's surfaces is hidden in all of it.
    radiance_tiles: Vec<f32>,
    boundary_tiles: Vec<f32>,
}

/// Edge in texels of the tiles whose farthest depth [`SeenDistances`] keeps.
const TILE: usize = 8;

/// The farthest depth of each tile of each face of `depths` (faces of `size`²).
fn tile_maxima(size: usize, depths: &[f32]) -> Vec<f32> {
    let tiles = size.div_ceil(TILE);
    let mut out = vec![0.0f32; 6 * tiles * tiles];
    for (i, d) in depths.iter().enumerate() {
        let (face, y, x) = (i / (size * size), (i / size) % size, i % size);
        let t = &mut out[face * tiles * tiles + (y / TILE) * tiles + x / TILE];
        *t = t.max(*d);
    }
    out
}

impl SeenDistances {
    /// From each face texel's view depth in the radiance and transmittance passes.
    pub fn new(size: u32, radiance: Vec<f32>, boundary: Vec<f32>) -> Self {
        let n = size as usize;
        SeenDistances {
            radiance_tiles: tile_maxima(n, &radiance),
            boundary_tiles: tile_maxima(n, &boundary),
            size,
            radiance,
            boundary,
        }
    }

    /// Face edge in texels.
    pub fn size(&self) -> u32 {
        self.size
    }

    /// From the bake's depth layers (`ProbeBakePass`: transmittance faces 0-5, radiance
    /// faces 6-11), depths in [0, 1] of a perspective with planes `near` and `far`.
    pub fn from_depths(size: u32, near: f32, far: f32, layers: &[Vec<f32>]) -> Self {
        let view_depth = |d: f32| f16_at_or_above((far * near / (far - d.clamp(0.0, 1.0) * (far - near))).min(far));
        let flatten = |faces: &[Vec<f32>]| -> Vec<f32> { faces.iter().flatten().map(|d| view_depth(*d)).collect() };
        SeenDistances::new(size, flatten(&layers[6..12]), flatten(&layers[..6]))
    }

    /// A bake point that saw nothing at all in any direction: every draw may be seen.
    /// (What a key is judged against before a bake's depths are known: conservative.)
    pub fn unobstructed(size: u32) -> Self {
        let n = 6 * (size * size) as usize;
        SeenDistances::new(size, vec![FACE_FAR; n], vec![FACE_FAR; n])
    }

    /// As a bake file stores it: one level, R the radiance pass's depth, G the boundary's.
    pub fn to_cube(&self) -> CubeData {
        let mut bytes = Vec::with_capacity(self.radiance.len() * 8);
        for (r, b) in self.radiance.iter().zip(&self.boundary) {
            for v in [*r, *b, 0.0, 0.0] {
                bytes.extend_from_slice(&half::f16::from_f32(v).to_le_bytes());
            }
        }
        CubeData {
            size: self.size,
            format: crate::cube_file::TexelFormat::Rgba16Float,
            levels: vec![bytes],
        }
    }

    /// From a bake file's cube ([`SeenDistances::to_cube`]).
    pub fn from_cube(cube: &CubeData) -> Self {
        let texel = |t: &[u8], channel: usize| half::f16::from_le_bytes([t[2 * channel], t[2 * channel + 1]]).to_f32();
        let texels = cube
            .levels
            .first()
            .map(Vec::as_slice)
            .unwrap_or_default()
            .chunks_exact(8);
        SeenDistances::new(
            cube.size,
            texels.clone().map(|t| texel(t, 0)).collect(),
            texels.map(|t| texel(t, 1)).collect(),
        )
    }

    /// Whether something inside the box `local` (a mesh's bounds, placed in the world by
    /// `model`) may show in the bake from `c`: at some face texel centre the ray from `c`
    /// enters the box no farther than the surface the bake drew there (`boundary`: in the
    /// transmittance pass, whose depths lie at or beyond the radiance pass's, so it
    /// covers both). Exact for the box; conservative for the mesh it holds. The box is
    /// tested where the mesh is (oriented), not as its world-axis bounds: a tilted wall's
    /// world bounds are a room's worth of space.
    pub fn may_see(&self, c: Vec3, local: &Aabb, model: &Mat4, boundary: bool) -> bool {
        if local.is_empty() {
            return false;
        }
        let inverse = model.inverse();
        if !inverse.is_finite() {
            return true;
        }
        let c_local = inverse.transform_point3(c);
        if (local.min.cmple(c_local) & c_local.cmple(local.max)).all() {
            return true;
        }
        let (depths, tile_depths) = if boundary {
            (&self.boundary, &self.boundary_tiles)
        } else {
            (&self.radiance, &self.radiance_tiles)
        };
        let tiles = (self.size as usize).div_ceil(TILE);
        let n = self.size as usize;
        if depths.len() != 6 * n * n {
            return true;
        }
        let (near, far) = (FACE_NEAR, FACE_FAR);
        let corners: [Vec3; 8] = std::array::from_fn(|i| {
            model.transform_point3(Vec3::new(
                if i & 1 == 0 { local.min.x } else { local.max.x },
                if i & 2 == 0 { local.min.y } else { local.max.y },
                if i & 4 == 0 { local.min.z } else { local.max.z },
            )) - c
        });
        // Texel centres of a face: s (and t) = (2i + 1) / n - 1.
        let texel_range = |lo: f32, hi: f32| -> Option<(usize, usize)> {
            let first = (((lo + 1.0) * n as f32 - 1.0) * 0.5).ceil().max(0.0);
            let last = (((hi + 1.0) * n as f32 - 1.0) * 0.5).floor().min(n as f32 - 1.0);
            (first <= last).then_some((first as usize, last as usize))
        };
        for (face, (right, up, forward)) in FACE_BASES.iter().enumerate() {
            let view: [Vec3; 8] = corners.map(|v| Vec3::new(v.dot(*right), v.dot(*up), v.dot(*forward)));
            if view.iter().all(|v| v.z <= near) {
                continue;
            }
            // A box across the near plane may cover any texel.
            let (s_range, t_range) = if view.iter().any(|v| v.z <= near) {
                ((-1.0f32, 1.0f32), (-1.0f32, 1.0f32))
            } else {
                let s = view.iter().map(|v| v.x / v.z);
                let t = view.iter().map(|v| -v.y / v.z);
                (
                    (
                        s.clone().fold(f32::INFINITY, f32::min),
                        s.fold(f32::NEG_INFINITY, f32::max),
                    ),
                    (
                        t.clone().fold(f32::INFINITY, f32::min),
                        t.fold(f32::NEG_INFINITY, f32::max),
                    ),
                )
            };
            let (Some((i0, i1)), Some((j0, j1))) = (
                texel_range(s_range.0.max(-1.0), s_range.1.min(1.0)),
                texel_range(t_range.0.max(-1.0), t_range.1.min(1.0)),
            ) else {
                continue;
            };
            let face_depths = &depths[face * n * n..(face + 1) * n * n];
            let face_tiles = &tile_depths[face * tiles * tiles..(face + 1) * tiles * tiles];
            // No point of the box is nearer than its nearest corner (depth is linear).
            let nearest = view.iter().map(|v| v.z).fold(f32::INFINITY, f32::min).max(near);
            // A millimetre and a thousandth: depth-buffer precision at the far end.
            let in_front = |depth: f32, enter: f32| enter <= depth * 1.001 + 1e-3;
            let hit = |i: usize, j: usize| {
                let s = (2 * i + 1) as f32 / n as f32 - 1.0;
                let t = (2 * j + 1) as f32 / n as f32 - 1.0;
                // An affine map keeps the ray's parameter (the view depth, d's forward
                // part being 1): test in the mesh's space.
                let d = inverse.transform_vector3(*forward + s * *right - t * *up);
                let inv = d.recip();
                let a = (local.min - c_local) * inv;
                let b = (local.max - c_local) * inv;
                let enter = a.min(b).max_element().max(near);
                let exit = a.max(b).min_element().min(far);
                enter <= exit && in_front(face_depths[j * n + i], enter)
            };
            // Only tiles holding a surface beyond the box's nearest point can show it.
            for tj in j0 / TILE..=j1 / TILE {
                for ti in i0 / TILE..=i1 / TILE {
                    if !in_front(face_tiles[tj * tiles + ti], nearest) {
                        continue;
                    }
                    for j in (tj * TILE).max(j0)..=(tj * TILE + TILE - 1).min(j1) {
                        for i in (ti * TILE).max(i0)..=(ti * TILE + TILE - 1).min(i1) {
                            if hit(i, j) {
                                return true;
                            }
                        }
                    }
                }
            }
        }
        false
    }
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
    variant(ProbeBakePass::RADIANCE_FRAME);
    if d.shadow_role == crate::components::ShadowRole::Boundary {
        variant(ProbeBakePass::TRANSMITTANCE_FRAME);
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
        // loader takes a bake only into an atlas of those (`probe_cache.rs`,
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
    for shader in ["forward.wgsl", "prefilter.wgsl", "probe_store.wgsl"] {
        h.bytes(crate::shaders::compose(shader).unwrap_or_default().as_bytes());
    }
    h.finish()
}
