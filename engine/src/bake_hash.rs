//! The content hash of a probe's bake: everything the bake saw (static entities, their
//! meshes and materials, lights, ambient), the probe's settings and the bake's shaders.
//! A bake on disk is used only while its stored hash equals this one.

use crate::assets::Assets;
use crate::components::{
    GlobalTransform, Hidden, Light, LightKind, Material, MeshHandle, Mobility, ReflectionProbe, ShadowRole,
    TextureHandle,
};
use crate::settings::RenderSettings;
use hecs::{Entity, World};

/// Bumped whenever the bake's output for the same inputs changes (shading, prefilter).
pub const BAKE_FORMAT_VERSION: u64 = 1;

/// FNV-1a, 64 bit: stable across runs, platforms and compiler versions.
#[derive(Clone, Copy)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

/// Lets `Hash` types feed the same stable hash (mind `usize` and enum discriminants,
/// whose width is the platform's).
impl std::hash::Hasher for Fnv {
    fn write(&mut self, bytes: &[u8]) {
        self.bytes(bytes);
    }
    fn finish(&self) -> u64 {
        self.0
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

fn texture_hash(assets: &Assets, t: Option<TextureHandle>) -> u64 {
    let mut h = Fnv::default();
    if let Some(t) = t {
        let tex = assets.texture(t);
        h.u64(tex.width as u64)
            .u64(tex.height as u64)
            .bytes(&tex.rgba8)
            .u64(tex.srgb as u64);
        // Field by field: a derived `Hash` writes enum discriminants as `isize`, whose
        // width differs between native and wasm32, and the browser loads native bakes.
        let sampler = &tex.sampler;
        for v in [
            sampler.wrap_u as u64,
            sampler.wrap_v as u64,
            sampler.mag as u64,
            sampler.min as u64,
        ] {
            h.u64(v);
        }
        h.u64(sampler.mipmap.map_or(0, |f| 1 + f as u64));
    }
    h.finish()
}

fn material_hash(assets: &Assets, m: &Material) -> u64 {
    let mut h = Fnv::default();
    h.f32s(&m.base_color).f32s(&[
        m.metallic,
        m.roughness,
        m.normal_scale,
        m.transmission,
        m.ior,
        m.dispersion,
        m.world_uv_tile,
    ]);
    h.f32s(&m.emissive).u64(m.double_sided as u64);
    for t in [m.base_color_texture, m.normal_texture, m.emissive_texture] {
        h.u64(texture_hash(assets, t));
    }
    h.finish()
}

/// Hash of everything `probe`'s bake depends on. Entity order does not matter.
pub fn probe_hash(world: &World, assets: &Assets, settings: &RenderSettings, probe: &ReflectionProbe) -> u64 {
    let mut parts = static_parts(world, assets, probe);
    for (light, global) in world.query::<(&Light, &GlobalTransform)>().iter() {
        let mut h = Fnv::default();
        match light.kind {
            LightKind::Directional => h.u64(0),
            LightKind::Point { range } => h.u64(1).f32s(&[range]),
            LightKind::Spot {
                range,
                inner_deg,
                outer_deg,
            } => h.u64(2).f32s(&[range, inner_deg, outer_deg]),
        };
        h.f32s(&light.color).f32s(&[light.intensity]);
        h.f32s(&global.0.to_cols_array());
        parts.push(h.finish());
    }
    parts.sort_unstable();
    let mut h = Fnv::default();
    h.u64(BAKE_FORMAT_VERSION);
    // The shaders that produce a bake: editing them makes every bake stale.
    for shader in ["forward.wgsl", "prefilter.wgsl"] {
        h.bytes(crate::shaders::compose(shader).unwrap_or_default().as_bytes());
    }
    for p in parts {
        h.u64(p);
    }
    let a = &settings.ambient;
    h.f32s(&a.sky).f32s(&a.ground).f32s(&[a.intensity]);
    h.f32s(&probe.bake_position.to_array());
    // The proxy box shapes the bake's own LC-shadowed direct light.
    h.f32s(&probe.proxy.center.to_array())
        .f32s(&probe.proxy.rotation.to_array())
        .f32s(&probe.proxy.size.to_array());
    h.u64(probe.resolution as u64).u64(probe.mips as u64);
    h.finish()
}

/// One hash per static, drawn entity the bake of `probe` sees: mesh, world transform,
/// material and shadow role.
fn static_parts(world: &World, assets: &Assets, probe: &ReflectionProbe) -> Vec<u64> {
    let mut parts: Vec<u64> = Vec::new();
    for (entity, mesh, material, global, mobility, role) in world
        .query::<(
            Entity,
            &MeshHandle,
            &Material,
            &GlobalTransform,
            Option<&Mobility>,
            Option<&ShadowRole>,
        )>()
        .without::<&Hidden>()
        .iter()
    {
        if mobility.copied().unwrap_or_default() != Mobility::Static || probe.hidden.contains(&entity) {
            continue;
        }
        let data = assets.mesh(*mesh);
        let mut h = Fnv::default();
        h.bytes(bytemuck::cast_slice(&data.vertices))
            .bytes(bytemuck::cast_slice(&data.indices));
        h.f32s(&global.0.to_cols_array()).u64(material_hash(assets, material));
        // Boundary entities are in the transmittance bake, interior ones are not.
        h.u64((ShadowRole::of(Mobility::Static, role.copied()) == ShadowRole::Boundary) as u64);
        parts.push(h.finish());
    }
    parts
}

/// Hash of the static geometry `probe`'s bake sees, without the lights: what a switch
/// changes and a moving sun does not (LC shadows follow the sun without a bake, so play
/// re-bakes on geometry only).
pub fn geometry_hash(world: &World, assets: &Assets, probe: &ReflectionProbe) -> u64 {
    let mut parts = static_parts(world, assets, probe);
    parts.sort_unstable();
    let mut h = Fnv::default();
    for p in parts {
        h.u64(p);
    }
    h.f32s(&probe.bake_position.to_array());
    h.finish()
}
