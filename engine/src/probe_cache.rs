//! Baked probes on disk: two KTX2 cubemaps per probe (`R16G16B16A16_SFLOAT`, six faces,
//! every mip): `<probe>.ktx2` (radiance) and `<probe>.transmittance.ktx2` (LC shadows),
//! next to the scene in `<scene>.bake/`, keyed by a hash of what the
//! bake saw (static entities, their meshes and materials, lights, ambient) and of the
//! probe's settings (and of the bake's shaders). A run loads a bake whose hash matches and re-bakes (saying why) one
//! that is missing, stale or unreadable; nothing is ever used stale.
//!
//! The writer is ours (the `ktx2` crate reads only); the reader is the `ktx2` crate plus
//! the checks a bake needs (format, size, faces, levels, byte lengths, hash).

use crate::assets::Assets;
use crate::components::{
    GlobalTransform, Light, LightKind, Material, MeshHandle, Mobility, ReflectionProbe, ShadowRole, TextureHandle,
};
use crate::error::{EngineError, Result};
use crate::render::{ProbeTexture, Renderer};
use crate::settings::RenderSettings;
use hecs::{Entity, World};
use std::hash::Hash;
use std::path::{Path, PathBuf};

/// Bumped whenever the bake's output for the same inputs changes (shading, prefilter).
pub const BAKE_FORMAT_VERSION: u64 = 1;
/// KTX2 key under which the content hash is stored (hex).
pub const HASH_KEY: &str = "lcengine.bakeHash";

const KTX2_IDENTIFIER: [u8; 12] = [0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A];
const VK_FORMAT_R16G16B16A16_SFLOAT: u32 = 97;
const BYTES_PER_TEXEL: usize = 8;

/// A cube map's texels: `levels[m]` holds the six faces of mip m (+X, -X, +Y, -Y, +Z, -Z),
/// each `size >> m` squared RGBA16F texels, rows from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct CubeData {
    pub size: u32,
    pub levels: Vec<Vec<u8>>,
}

impl CubeData {
    pub fn level_size(&self, mip: usize) -> u32 {
        (self.size >> mip).max(1)
    }
    pub fn level_bytes(size: u32, mip: usize) -> usize {
        let s = (size >> mip).max(1) as usize;
        6 * s * s * BYTES_PER_TEXEL
    }
}

/// FNV-1a, 64 bit: stable across runs, platforms and compiler versions.
#[derive(Clone, Copy)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

/// Lets `#[derive(Hash)]` types feed the same stable hash.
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
        tex.sampler.hash(&mut h);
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

/// Where a scene's bakes live: `<dir>/<scene stem>.bake/`.
pub fn bake_dir(scene_path: &Path) -> PathBuf {
    let stem = scene_path.file_stem().and_then(|s| s.to_str()).unwrap_or("scene");
    scene_path.with_file_name(format!("{stem}.bake"))
}

/// The file of probe `name` in `dir`.
pub fn probe_file(dir: &Path, name: &str) -> PathBuf {
    let safe: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    dir.join(format!("{safe}.ktx2"))
}

fn ktx_err(path: &Path, message: impl Into<String>) -> EngineError {
    EngineError::Bake {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// KTX2 bytes of `cube`, with `hash` in the key/value data.
pub fn encode_ktx2(cube: &CubeData, hash: u64) -> Vec<u8> {
    let levels = cube.levels.len() as u32;
    let header_len = 12 + 9 * 4 + 4 * 4 + 2 * 8;
    let level_index_len = 24 * levels as usize;

    // Data format descriptor: one basic block, four 16-bit float samples (R, G, B, A).
    let mut dfd = Vec::new();
    let samples = 4usize;
    let block_size = 24 + 16 * samples;
    dfd.extend_from_slice(&((4 + block_size) as u32).to_le_bytes());
    dfd.extend_from_slice(&0u32.to_le_bytes()); // vendor 0 (Khronos), descriptor type 0 (basic)
    dfd.extend_from_slice(&2u16.to_le_bytes()); // version 2
    dfd.extend_from_slice(&(block_size as u16).to_le_bytes());
    dfd.extend_from_slice(&[1, 1, 1, 0]); // RGBSDA model, BT.709 primaries, linear transfer, straight alpha
    dfd.extend_from_slice(&[0, 0, 0, 0]); // texel block 1x1x1x1
    dfd.extend_from_slice(&[8, 0, 0, 0, 0, 0, 0, 0]); // bytes per plane
    for (i, channel) in [0u8, 1, 2, 15].iter().enumerate() {
        dfd.extend_from_slice(&((16 * i) as u16).to_le_bytes()); // bit offset
        dfd.push(15); // bit length - 1
        dfd.push(channel | 0x80 | 0x40); // float, signed
        dfd.extend_from_slice(&[0, 0, 0, 0]); // sample position
        dfd.extend_from_slice(&0xBF80_0000u32.to_le_bytes()); // lower: -1.0
        dfd.extend_from_slice(&0x3F80_0000u32.to_le_bytes()); // upper: 1.0
    }

    // Key/value data: the writer and the content hash.
    let mut kvd = Vec::new();
    for (key, value) in [
        ("KTXwriter", "lc-engine".to_string()),
        (HASH_KEY, format!("{hash:016x}")),
    ] {
        let entry_len = key.len() + 1 + value.len() + 1;
        kvd.extend_from_slice(&(entry_len as u32).to_le_bytes());
        kvd.extend_from_slice(key.as_bytes());
        kvd.push(0);
        kvd.extend_from_slice(value.as_bytes());
        kvd.push(0);
        while kvd.len() % 4 != 0 {
            kvd.push(0);
        }
    }

    let dfd_offset = header_len + level_index_len;
    let kvd_offset = dfd_offset + dfd.len();
    let mut data_offset = kvd_offset + kvd.len();
    // Level data is stored smallest mip first, each level aligned to 8 bytes
    // (lcm of the texel size and 4).
    let align = |v: usize| v.div_ceil(8) * 8;
    let mut level_offsets = vec![0usize; levels as usize];
    for m in (0..levels as usize).rev() {
        data_offset = align(data_offset);
        level_offsets[m] = data_offset;
        data_offset += cube.levels[m].len();
    }

    let mut out = Vec::with_capacity(data_offset);
    out.extend_from_slice(&KTX2_IDENTIFIER);
    for v in [
        VK_FORMAT_R16G16B16A16_SFLOAT,
        2,
        cube.size,
        cube.size,
        0,
        0,
        6,
        levels,
        0,
    ] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for v in [dfd_offset as u32, dfd.len() as u32, kvd_offset as u32, kvd.len() as u32] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&0u64.to_le_bytes()); // no supercompression global data
    out.extend_from_slice(&0u64.to_le_bytes());
    for (level, offset) in cube.levels.iter().zip(&level_offsets) {
        let len = level.len() as u64;
        for v in [*offset as u64, len, len] {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out.extend_from_slice(&dfd);
    out.extend_from_slice(&kvd);
    for m in (0..levels as usize).rev() {
        out.resize(level_offsets[m], 0);
        out.extend_from_slice(&cube.levels[m]);
    }
    out
}

/// Writes `cube` to `path` atomically (temporary file in the same folder, then rename),
/// so an interrupted write never leaves a truncated bake behind.
pub fn write_ktx2(path: &Path, cube: &CubeData, hash: u64) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| EngineError::io(dir, e))?;
    }
    let tmp = path.with_extension("ktx2.tmp");
    std::fs::write(&tmp, encode_ktx2(cube, hash)).map_err(|e| EngineError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| EngineError::io(path, e))
}

/// Reads a probe bake, checking it is a cube of `size` with `mips` RGBA16F levels.
/// Returns the texels and the stored hash.
pub fn read_ktx2(path: &Path, size: u32, mips: u32) -> Result<(CubeData, u64)> {
    let bytes = crate::assets::read_asset_file(path)?;
    decode_ktx2(path, &bytes, size, mips)
}

pub fn decode_ktx2(path: &Path, bytes: &[u8], size: u32, mips: u32) -> Result<(CubeData, u64)> {
    let reader = ktx2::Reader::new(bytes).map_err(|e| ktx_err(path, format!("not a valid KTX2 file: {e:?}")))?;
    let h = reader.header();
    if h.format != Some(ktx2::Format::R16G16B16A16_SFLOAT) {
        return Err(ktx_err(
            path,
            format!("format {:?}, expected R16G16B16A16_SFLOAT", h.format),
        ));
    }
    if h.supercompression_scheme.is_some() {
        return Err(ktx_err(path, "supercompressed data is not supported"));
    }
    if (h.pixel_width, h.pixel_height, h.face_count, h.layer_count) != (size, size, 6, 0) {
        return Err(ktx_err(
            path,
            format!(
                "{}x{}, {} faces, {} layers; expected a {size}x{size} cube",
                h.pixel_width, h.pixel_height, h.face_count, h.layer_count
            ),
        ));
    }
    if h.level_count != mips {
        return Err(ktx_err(path, format!("{} mip levels, expected {mips}", h.level_count)));
    }
    let mut levels = Vec::with_capacity(mips as usize);
    for (m, level) in reader.levels().enumerate() {
        let expected = CubeData::level_bytes(size, m);
        if level.data.len() != expected {
            return Err(ktx_err(
                path,
                format!("level {m} holds {} bytes, expected {expected}", level.data.len()),
            ));
        }
        levels.push(level.data.to_vec());
    }
    let hash = reader
        .key_value_data()
        .find(|(k, _)| *k == HASH_KEY)
        .and_then(|(_, v)| {
            std::str::from_utf8(v)
                .ok()
                .map(|s| s.trim_end_matches('\0').to_string())
        })
        .and_then(|s| u64::from_str_radix(&s, 16).ok())
        .ok_or_else(|| ktx_err(path, format!("no {HASH_KEY} entry")))?;
    Ok((CubeData { size, levels }, hash))
}

/// What became of each probe when a scene's bakes were synchronised.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ProbeStatus {
    /// A current bake was read from disk.
    Loaded,
    /// Baked now, because of the reason given (missing, stale, unreadable, forced).
    Baked(String),
}

/// The files of probe `name` in `dir`: radiance and transmittance.
pub fn probe_files(dir: &Path, name: &str) -> [(ProbeTexture, PathBuf); 2] {
    let radiance = probe_file(dir, name);
    let transmittance = radiance.with_extension("transmittance.ktx2");
    [
        (ProbeTexture::Radiance, radiance),
        (ProbeTexture::Transmittance, transmittance),
    ]
}

/// Makes the renderer's probes current for `scene`: loads each probe's bakes from `dir`
/// when their hash matches, bakes the others (all of them with `force`) and writes their
/// files. Reports what happened to each probe, by name.
pub fn sync_probes(
    renderer: &mut Renderer,
    gpu: &crate::gpu::Gpu,
    scene: &crate::scene::Scene,
    dir: &Path,
    force: bool,
    mut progress: impl FnMut(usize, usize, &str),
) -> Result<Vec<(String, ProbeStatus)>> {
    let probes = renderer.configure_probes(gpu, &scene.world);
    let mut report = Vec::new();
    let mut to_bake = Vec::new();
    for (entity, probe) in &probes {
        // configure_probes gave every probe a slot (the loader refuses more than fit).
        let Some(slot) = renderer.probes.slot(*entity) else {
            continue;
        };
        let hash = probe_hash(&scene.world, &scene.assets, &scene.settings, probe);
        let shapes = |which| match which {
            ProbeTexture::Radiance => probe.mips,
            ProbeTexture::Transmittance => crate::render::probes::full_chain(probe.resolution),
        };
        let reason = if force {
            Some("forced".to_string())
        } else {
            let mut loaded = Vec::new();
            let mut why = None;
            for (which, file) in probe_files(dir, &probe.name) {
                if !file.exists() {
                    why = Some("no bake on disk".to_string());
                    break;
                }
                match read_ktx2(&file, probe.resolution, shapes(which)) {
                    Ok((cube, stored)) if stored == hash => loaded.push((which, cube)),
                    Ok(_) => {
                        why = Some("the scene changed since the bake (hash differs)".to_string());
                        break;
                    }
                    Err(e) => {
                        why = Some(format!("unreadable bake: {e}"));
                        break;
                    }
                }
            }
            if why.is_none() {
                for (which, cube) in &loaded {
                    renderer.upload_probe(gpu, slot, *which, cube);
                }
            }
            why
        };
        match reason {
            None => report.push((probe.name.clone(), ProbeStatus::Loaded)),
            Some(why) => {
                if !force {
                    log::warn!("probe `{}`: {why}; re-baking", probe.name);
                }
                to_bake.push((slot, *entity, probe, hash, why));
            }
        }
    }
    if to_bake.is_empty() {
        return Ok(report);
    }
    let entities: Vec<Entity> = to_bake.iter().map(|(_, e, _, _, _)| *e).collect();
    let start = std::time::Instant::now();
    renderer.bake_selected(
        gpu,
        &scene.world,
        &scene.assets,
        &scene.settings,
        &entities,
        &mut progress,
    )?;
    let baked = start.elapsed();
    for (slot, _, probe, hash, why) in to_bake {
        save_probe(renderer, gpu, slot, &probe.name, hash, dir)?;
        report.push((probe.name.clone(), ProbeStatus::Baked(why)));
    }
    log::info!(
        "baked {} probe(s) in {:.1} ms on the GPU, then wrote them in {:.1} ms",
        entities.len(),
        baked.as_secs_f64() * 1e3,
        (start.elapsed() - baked).as_secs_f64() * 1e3
    );
    Ok(report)
}

/// Writes the bake in atlas slot `slot` (both cubes) to `dir` with the scene hash it was
/// baked from, so the next load finds it current.
pub fn save_probe(
    renderer: &Renderer,
    gpu: &crate::gpu::Gpu,
    slot: u32,
    name: &str,
    hash: u64,
    dir: &Path,
) -> Result<()> {
    for (which, file) in probe_files(dir, name) {
        let cube = renderer.download_probe(gpu, slot, which)?;
        write_ktx2(&file, &cube, hash)?;
    }
    Ok(())
}
