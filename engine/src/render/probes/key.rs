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
//! Only what the bake can see counts: a draw enters the key when a face draws it (its
//! frustum and, with room culling, the rooms it may see keep it: `inputs.rs`) and its
//! world bounds may be seen from the bake point past the depths the bake recorded
//! ([`SeenDistances`]), in the radiance pass (every static draw) or the transmittance
//! pass (the boundary), with the faces that draw it; and a
//! light only when it reaches one of those draws (the shader skips the others), its
//! LC-shadow fields only where the bake's shading reads them ([`lc_shadow_as_read`]).
//! An occluded draw changes no texel of the bake, so editing it leaves the bake current;
//! moving it into sight makes it seen, and the key changes. The visibility test is
//! conservative (a box for a mesh, depths rounded away from the bake point), so a bake
//! is never judged current when baking again would change it.
//!
//! The key comes in two parts, as the bake does (a surface bake, then a relight,
//! `relight.rs`): the *surface key* hashes what the transmittance and surface passes
//! read, and judges whether the stored bake is current; the *light key* adds what the
//! relight reads (the lights, the ambient, the probe's box, the lamps' shadow maps and
//! every static draw that casts into them), and says whether the stored
//! radiance is, or the probe is to be relit. A light edit changes the light key only.
//!
//! The visibility tests are most of a judgement's cost, and an edit changes few draws: a
//! [`SeenMemo`] keeps each probe's results between judgements, so the next judges only
//! the draws that moved, changed mesh or came into a face's rooms (play's re-baker and
//! the editor judge after every switch or edit this way). The results are the same as
//! a judgement from nothing (a test compares both over random edits).
//!
//! Inputs: the world, its assets and settings, the level's rooms (`rooms.rs`), a probe
//! and its bake's seen distances. Output: a [`BakeKey`] (both keys: load, `game check`,
//! the editor, the web build's served bakes; or the surface key alone: play's
//! background re-bakes).

use super::atlas::full_chain;
use super::bake_shadows::{self, shadowed_lights};
use super::inputs::{
    bake_probe_uniforms, bakes, bakes_boundary, drawing_faces, face_frusta, face_projection, face_rooms, face_uniforms,
    face_view, sky_clear, BakeInputs, RADIANCE_FRAME, TRANSMITTANCE_CLEAR, TRANSMITTANCE_FRAME,
};
use super::key_parts::NamedParts;
use super::prefilter::bake_parameters;
use super::relight::relight_draw;
use super::seen::SeenDistances;
use super::seen_memo::{ProbeMemo, SeenMemo};
use super::surface::SURFACE_CLEAR;
use crate::assets::{Aabb, Assets};
use crate::bounds::Frustum;
use crate::components::{MeshHandle, ReflectionProbe, TextureHandle};
use crate::render::gpu_scene::DrawItem;
use crate::render::room_view::RoomSet;
use crate::render::rooms::RoomGraph;
use crate::render::uniforms::{GpuLight, LIGHT_DIRECTIONAL, NO_SHADOW_MAP};
use crate::render::variant::{FrameVariant, VariantKey};
use crate::scene::SceneRef;
use crate::settings::RenderSettings;
use glam::{Mat4, Vec3};
use hecs::{Entity, World};
use std::collections::HashMap;

/// Bumped whenever the bake's output for the same inputs changes in a way the hashed
/// inputs cannot show (a new pass, another file layout). 3: the storage formats left
/// the key (files name their own). 4: the radiance is relit from a surface bake, stored
/// beside it, and the key split in two. 5: the radiance shades lamps through cube shadow
/// maps of the static scene (`bake_shadows.rs`). 6: each seen draw with the faces that
/// draw it (room culling in bake faces).
pub const BAKE_FORMAT_VERSION: u64 = 6;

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

/// A bake's two keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BakeKey {
    /// What its surfaces are: everything the transmittance and surface passes read (the
    /// draws it may see, its camera, its shape). Judges the stored bake: load, `game
    /// check`, the editor's stale list, play's re-baker. No light is in it.
    pub surface: u64,
    /// The surface key and what the relight reads: the lights as read, the ambient, the
    /// probe's box. Its radiance is current exactly when this matches; else it is relit.
    pub light: u64,
}

/// A seen draw's share of the surface key: its hash and the faces that draw it where the
/// bake point may see it.
fn draw_part(draw_hash: u64, faces: u8) -> u64 {
    Fnv::default().u64(draw_hash).u64(faces as u64).finish()
}

/// A surface key in its parts: each seen draw's share (by entity) and the rest (the face
/// cameras, the probe's size, the shaders, the format version). The key is their hash;
/// two bakes' parts, by entity name, say what changed between them.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyParts {
    pub rest: u64,
    pub draws: Vec<(Entity, u64)>,
}

impl KeyParts {
    /// The surface key these parts make (whatever the draws' order).
    pub fn key(&self) -> u64 {
        let mut parts: Vec<u64> = self.draws.iter().map(|(_, p)| *p).collect();
        parts.sort_unstable();
        let mut h = Fnv::default();
        h.u64(self.rest);
        for p in parts {
            h.u64(p);
        }
        h.finish()
    }

    /// The parts by entity name (in `world`), as a bake folder stores them.
    pub fn named(&self, world: &World) -> NamedParts {
        let mut draws = std::collections::BTreeMap::new();
        for (entity, part) in &self.draws {
            let name = path_name(world, *entity);
            // Several draws of one name (a model's meshes) make one part.
            let sum: &mut u64 = draws.entry(name).or_default();
            *sum = sum.wrapping_add(*part);
        }
        NamedParts { rest: self.rest, draws }
    }
}

/// `entity`'s name under its ancestors' (`pillar_2/shaft/pillar/0`), so that the meshes
/// of one model placed twice are told apart; a name already written under its parent's
/// (a part's `pillar_2/shaft`, a model's `ice_sculpture/0`) is not repeated.
fn path_name(world: &World, entity: hecs::Entity) -> String {
    use crate::components::{Name, Parent};
    let name_of = |e: hecs::Entity| {
        world
            .get::<&Name>(e)
            .map_or_else(|_| "(unnamed)".to_string(), |n| n.0.clone())
    };
    let mut path = name_of(entity);
    let mut at = entity;
    // A parent chain is bounded by the scene loader (no loops); the bound is a guard.
    for _ in 0..256 {
        let Ok(parent) = world.get::<&Parent>(at).map(|p| p.0) else {
            break;
        };
        let above = name_of(parent);
        if !path.starts_with(&format!("{above}/")) {
            path = format!("{above}/{path}");
        }
        at = parent;
    }
    path
}

/// The bytes of a draw's mesh, hashed once per mesh.
fn mesh_hash(assets: &Assets, d: &DrawItem, meshes: &mut HashMap<MeshHandle, u64>) -> u64 {
    *meshes.entry(d.mesh).or_insert_with(|| {
        let data = assets.mesh(d.mesh);
        Fnv::default()
            .bytes(bytemuck::cast_slice(&data.vertices))
            .bytes(bytemuck::cast_slice(&data.indices))
            .finish()
    })
}

/// What a shadow map reads of a draw: its mesh and where the draw puts it (the depth
/// pass reads no material).
fn caster_hash(assets: &Assets, d: &DrawItem, meshes: &mut HashMap<MeshHandle, u64>) -> u64 {
    Fnv::default()
        .u64(mesh_hash(assets, d, meshes))
        .bytes(bytemuck::bytes_of(&d.uniforms.model))
        .finish()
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
    h.u64(mesh_hash(assets, d, meshes));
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
    /// Per draw: what a shadow map reads of it ([`caster_hash`]).
    caster_hashes: Vec<u64>,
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
        let caster_hashes = inputs
            .draws
            .iter()
            .map(|d| caster_hash(assets, d, &mut meshes))
            .collect();
        let shapes = inputs
            .draws
            .iter()
            .map(|d| (assets.mesh(d.mesh).bounds, Mat4::from_cols_array_2d(&d.uniforms.model)))
            .collect();
        Scope {
            inputs,
            draw_hashes,
            caster_hashes,
            shapes,
        }
    }

    /// Per draw: the faces of `probe`'s bake that draw it where its bake point may see
    /// it (bit i: face i; 0: it is not in the key). Only the faces that draw it are
    /// tested against the depths; with `memo`, only those not tested before with the
    /// draw in the same place against the same bake.
    fn seen_draws(
        &self,
        probe: &ReflectionProbe,
        seen: &SeenDistances,
        rooms: &BakeRooms,
        mut memo: Option<&mut ProbeMemo>,
    ) -> Vec<u8> {
        let c = probe.bake_position;
        let (frusta, face_rooms) = (face_frusta(c), face_rooms(rooms.graph, c, &rooms.culling));
        if let Some(memo) = memo.as_deref_mut() {
            memo.start(seen, c);
        }
        (self.inputs.draws.iter().zip(&self.shapes).zip(&rooms.touching))
            .map(|((d, (local, model)), touching)| {
                if !bakes(probe, d) {
                    return 0;
                }
                let faces = drawing_faces(&frusta, &face_rooms, &d.bounds, *touching);
                let boundary = bakes_boundary(probe, d);
                match memo.as_deref_mut() {
                    Some(memo) => memo.seen_faces(d, (local, model), boundary, faces, |faces| {
                        seen.seen_faces(c, local, model, boundary, faces)
                    }),
                    None => seen.seen_faces(c, local, model, boundary, faces),
                }
            })
            .collect()
    }

    /// The draws `probe`'s bake may see (`seen_draws`: the faces that draw each), by
    /// hash with those faces (sorted), and which of `lights` (the scope's, as the bake
    /// shadows them) they read; a light none reads is zeroed, with no shadow map.
    fn seen(&self, probe: &ReflectionProbe, seen_draws: &[u8], lights: &[GpuLight]) -> (Vec<u64>, Vec<GpuLight>) {
        let mut draws = Vec::new();
        let mut lights_read = 0u32;
        let mut sees_boundary = false;
        for ((d, hash), faces) in self.inputs.draws.iter().zip(&self.draw_hashes).zip(seen_draws) {
            if *faces != 0 {
                draws.push(draw_part(*hash, *faces));
                lights_read |= d.uniforms.light_mask;
                sees_boundary |= bakes_boundary(probe, d);
            }
        }
        draws.sort_unstable();
        // A light no drawn surface is lit by is never read (the shader walks the mask).
        let lights = lights
            .iter()
            .enumerate()
            .map(|(i, l)| {
                if lights_read & (1 << i) != 0 {
                    lc_shadow_as_read(*l, probe, sees_boundary)
                } else {
                    GpuLight {
                        shadow_layer: NO_SHADOW_MAP,
                        ..GpuLight::default()
                    }
                }
            })
            .collect();
        (draws, lights)
    }

    /// The surface key of `probe`'s bake (of the unlit scope): what the transmittance and
    /// surface passes read. Of the face uniforms those read the camera only (`fs_surface`
    /// writes no light, `fs_transmittance` none either), so the ambient is not in it.
    fn surface_key(&self, shaders: u64, probe: &ReflectionProbe, seen_draws: &[u8]) -> u64 {
        self.surface_parts(shaders, probe, seen_draws).key()
    }

    /// The surface key in its parts: each seen draw's, and the rest.
    fn surface_parts(&self, shaders: u64, probe: &ReflectionProbe, seen_draws: &[u8]) -> KeyParts {
        let mut h = Fnv::default();
        h.u64(BAKE_FORMAT_VERSION).u64(shaders);
        for face in 0..6 {
            let view_proj = face_projection() * face_view(face, probe.bake_position);
            h.f32s(&view_proj.to_cols_array());
        }
        h.f32s(&probe.bake_position.to_array());
        h.f32s(&TRANSMITTANCE_CLEAR).f32s(&SURFACE_CLEAR);
        for block in bake_parameters(probe.resolution, probe.mips) {
            h.bytes(bytemuck::bytes_of(&block));
        }
        h.u64(probe.resolution as u64).u64(probe.mips as u64);
        // Not the formats the cubes are stored in: each file names its own, and the
        // loader takes a bake only into an atlas of those (`cache.rs`,
        // `read_current_bake`).
        let draws = (self.inputs.draws.iter().zip(&self.draw_hashes).zip(seen_draws))
            .filter(|(_, faces)| **faces != 0)
            .map(|((d, hash), faces)| (d.entity, draw_part(*hash, *faces)))
            .collect();
        KeyParts {
            rest: h.finish(),
            draws,
        }
    }

    /// The light key of `probe`'s bake (of the lit scope), over its `surface` key: what
    /// the relight reads besides the surface bake — the face uniforms (C, the lights as
    /// read, the ambient), the probe uniforms (its box, for the LC lookups), the sky
    /// where no surface is seen, the relight's draw.
    fn light_key(&self, surface: u64, settings: &RenderSettings, probe: &ReflectionProbe, seen_draws: &[u8]) -> u64 {
        let shadowed = shadowed_lights(probe, &self.inputs.lights, settings);
        let (_, lights) = self.seen(probe, seen_draws, &shadowed);
        let mut h = Fnv::default();
        h.u64(surface);
        // The maps of the lamps it shadows: how they are looked up, and per face every
        // static draw it draws, seen from the bake point or not (a wall's shadow falls
        // where the wall itself is out of sight).
        let views = bake_shadows::shadow_views(&lights, settings);
        h.bytes(bytemuck::bytes_of(&bake_shadows::uniforms(&views, settings)));
        for view in &views {
            let frustum = Frustum::from_view_proj(&view.view_proj);
            let mut casters: Vec<u64> = (self.inputs.draws.iter().zip(&self.caster_hashes))
                .filter(|(d, _)| bake_shadows::casts(d, &frustum))
                .map(|(_, hash)| *hash)
                .collect();
            // A depth map is the nearest of its casters, whatever their order.
            casters.sort_unstable();
            h.u64(casters.len() as u64);
            for c in casters {
                h.u64(c);
            }
        }
        for face in face_uniforms(probe, settings, &lights) {
            h.bytes(bytemuck::bytes_of(&face));
        }
        h.bytes(bytemuck::bytes_of(&bake_probe_uniforms(
            probe,
            KEY_SLOT,
            full_chain(probe.resolution),
        )));
        h.bytes(bytemuck::bytes_of(&relight_draw(KEY_SLOT, lights.len())));
        h.f32s(&sky_clear(settings));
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

/// What the bake faces cull to of the level's rooms: the graph, the culling settings,
/// and per draw (of the judge's scopes) the rooms it touches.
struct BakeRooms<'a> {
    graph: &'a RoomGraph,
    culling: crate::settings::CullingSettings,
    touching: Vec<RoomSet>,
}

/// Judges the bakes of one world: its bake inputs gathered once, then a key per probe.
pub struct BakeJudge<'a> {
    settings: &'a RenderSettings,
    surface_shaders: u64,
    lit: Option<Scope>,
    unlit: Scope,
    rooms: BakeRooms<'a>,
    /// The world judged: its entities' names, for what a key's parts say.
    world: &'a World,
}

impl<'a> BakeJudge<'a> {
    /// Both keys (load, `game check`, the editor, the web build), for bakes whose faces
    /// cull to `rooms` (the world's room graph: `KeptRoomGraph::for_bakes`).
    pub fn new(scene: SceneRef<'a>, rooms: &'a RoomGraph) -> Self {
        Self::with_scopes(scene, rooms, true)
    }

    /// The surface key only (play's background re-bakes), at half the cost.
    pub fn surface_only(scene: SceneRef<'a>, rooms: &'a RoomGraph) -> Self {
        Self::with_scopes(scene, rooms, false)
    }

    fn with_scopes(scene: SceneRef<'a>, graph: &'a RoomGraph, lit: bool) -> Self {
        let SceneRef {
            world,
            assets,
            settings,
        } = scene;
        let unlit = Scope::new(world, assets, false);
        let touching = unlit
            .inputs
            .draws
            .iter()
            .map(|d| RoomSet::touching(&graph.rooms, &d.bounds))
            .collect();
        BakeJudge {
            settings,
            surface_shaders: shaders_hash(SURFACE_SHADERS, &SURFACE_SHADERS_HASH),
            lit: lit.then(|| Scope::new(world, assets, true)),
            unlit,
            rooms: BakeRooms {
                graph,
                culling: settings.culling,
                touching,
            },
            world,
        }
    }

    /// The surface key of `probe`'s bake in its parts, by entity name (what a bake
    /// folder keeps beside the bake, and what says which entities changed); with the
    /// probe's entity and a `memo`, testing only what [`BakeJudge::key_remembering`]
    /// did not.
    pub fn named_parts(
        &self,
        probe: &ReflectionProbe,
        seen: &SeenDistances,
        memo: Option<(Entity, &mut SeenMemo)>,
    ) -> NamedParts {
        let seen_draws = self.seen_draws(probe, seen, memo);
        self.unlit
            .surface_parts(self.surface_shaders, probe, &seen_draws)
            .named(self.world)
    }

    /// The key of `probe`'s bake for this world, judged against what its bake saw
    /// (`light` is 0 for a judge made with [`BakeJudge::surface_only`]).
    pub fn key(&self, probe: &ReflectionProbe, seen: &SeenDistances) -> BakeKey {
        self.key_of(probe, self.seen_draws(probe, seen, None))
    }

    /// [`BakeJudge::key`] of the probe on entity `entity`, testing against its bake's
    /// depths only the draws `memo` holds no result for (the first judgement of a bake
    /// tests every draw its faces keep), and keeping the new results in `memo`.
    pub fn key_remembering(
        &self,
        (entity, probe): (Entity, &ReflectionProbe),
        seen: &SeenDistances,
        memo: &mut SeenMemo,
    ) -> BakeKey {
        self.key_of(probe, self.seen_draws(probe, seen, Some((entity, memo))))
    }

    /// The scope's `seen_draws` for `probe`, with the results `memo` keeps for the
    /// probe's entity, if given.
    fn seen_draws(
        &self,
        probe: &ReflectionProbe,
        seen: &SeenDistances,
        memo: Option<(Entity, &mut SeenMemo)>,
    ) -> Vec<u8> {
        let Some((entity, memo)) = memo else {
            return self.unlit.seen_draws(probe, seen, &self.rooms, None);
        };
        let probe_memo = memo.probes.entry(entity).or_default();
        let seen_draws = self.unlit.seen_draws(probe, seen, &self.rooms, Some(probe_memo));
        memo.tested += probe_memo.tested;
        probe_memo.tested = 0;
        seen_draws
    }

    fn key_of(&self, probe: &ReflectionProbe, seen_draws: Vec<u8>) -> BakeKey {
        let surface = self.unlit.surface_key(self.surface_shaders, probe, &seen_draws);
        BakeKey {
            surface,
            light: self.lit.as_ref().map_or(0, |s| {
                let relit_by = Fnv::default()
                    .u64(surface)
                    .u64(shaders_hash(LIGHT_SHADERS, &LIGHT_SHADERS_HASH))
                    .finish();
                s.light_key(relit_by, self.settings, probe, &seen_draws)
            }),
        }
    }
}

/// What the surface key's shaders are: the passes that draw the transmittance and the
/// surface bake and store them (`forward.wgsl` composes the shading too, so an edit of
/// it re-bakes; the relight alone is in [`LIGHT_SHADERS`]).
const SURFACE_SHADERS: &[&str] = &["forward.wgsl", "probes/prefilter.wgsl", "probes/store.wgsl"];
/// What the light key adds: the relight (which composes the shading function) and the
/// lamps' shadow maps it samples.
const LIGHT_SHADERS: &[&str] = &["probes/relight.wgsl", "shadow_map.wgsl"];

/// The composed sources of `shaders`: editing them makes every bake stale. They are
/// embedded in the binary, so each list is hashed once (`kept`).
fn shaders_hash(shaders: &[&str], kept: &std::sync::OnceLock<u64>) -> u64 {
    *kept.get_or_init(|| {
        let mut h = Fnv::default();
        for shader in shaders {
            h.bytes(crate::shaders::compose(shader).unwrap_or_default().as_bytes());
        }
        h.finish()
    })
}
static SURFACE_SHADERS_HASH: std::sync::OnceLock<u64> = std::sync::OnceLock::new();
static LIGHT_SHADERS_HASH: std::sync::OnceLock<u64> = std::sync::OnceLock::new();
