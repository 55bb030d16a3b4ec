//! GPU storage of local-cubemap probes: a cube-array texture holding every probe's
//! prefiltered radiance (six layers per probe, all mips), another holding the
//! transmittance of each probe's room boundary (a full chain of plain-blur mips, for LC
//! shadows) and the probe uniforms, handed to the environment bind group (group 3) of
//! scene-drawing passes as [`ProbeBindings`].
//!
//! All probes of a scene share one face size and mip count (a cube array has one size);
//! the scene loader checks it. The environment bind group that exposes the atlas to
//! shaders is built in `environment.rs`. A slot's cubes go to and from the CPU (bake
//! files) through [`ProbeAtlas::upload`] and [`ProbeAtlas::download`].
//!
//! The atlas stores the cubes in the formats `bake.format` stands for on the adapter
//! ([`ProbeFormats::for_adapter`]; `auto` takes the smallest it holds in hardware):
//! radiance as BC6H (1 byte a texel; hardware adapters with BC compression, native
//! builds) or `Rg11b10Ufloat` (4) and transmittance as `Rgba8Unorm` (4), or both as
//! `Rgba16Float` (8). Every WebGPU adapter samples and filters both packed formats, but
//! none has to be able to render to them or write them from a shader, so a bake filters
//! in a 16-bit scratch cube and `store.rs` packs it into the atlas through a copy.

use super::reach::ProbeInfluence;
use crate::components::ReflectionProbe;
use crate::cube_file::{CubeData, TexelFormat};
use crate::error::Result;
use crate::gpu::Gpu;
use crate::render::uniforms::{GpuProbe, ProbeUniforms, MAX_SCENE_PROBES};
use crate::settings::ProbeStorage;
use hecs::Entity;

/// The format a bake draws and filters in before the atlas stores the result.
pub const SCRATCH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// The texel formats of the atlas's two cube arrays.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ProbeFormats {
    pub radiance: TexelFormat,
    pub transmittance: TexelFormat,
}

/// What an adapter and build can hold of the probe formats (`ProbeFormats::for_adapter`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AdapterFormats {
    /// The device samples BC formats (`TEXTURE_COMPRESSION_BC`, asked for where the
    /// adapter has it).
    pub samples_bc: bool,
    /// A software rasterizer (lavapipe, SwiftShader, WARP: `DeviceType::Cpu`): it decodes
    /// every block lookup in software and has no memory bandwidth to save.
    pub software: bool,
    /// The build has a BC6H encoder (native builds; the encoder has no wasm32 kernels).
    pub encodes_bc6h: bool,
}

impl AdapterFormats {
    pub fn of(gpu: &Gpu) -> Self {
        AdapterFormats {
            samples_bc: gpu.device.features().contains(wgpu::Features::TEXTURE_COMPRESSION_BC),
            software: gpu.info.device_type == wgpu::DeviceType::Cpu,
            encodes_bc6h: cfg!(not(target_arch = "wasm32")),
        }
    }
}

impl ProbeFormats {
    pub const PACKED: ProbeFormats = ProbeFormats {
        radiance: TexelFormat::Rg11b10Ufloat,
        transmittance: TexelFormat::Rgba8Unorm,
    };
    pub const FLOAT16: ProbeFormats = ProbeFormats {
        radiance: TexelFormat::Rgba16Float,
        transmittance: TexelFormat::Rgba16Float,
    };
    pub const BC6H: ProbeFormats = ProbeFormats {
        radiance: TexelFormat::Bc6hUfloat,
        transmittance: TexelFormat::Rgba8Unorm,
    };

    /// The formats `storage` names; `None` for `auto`, which the adapter decides
    /// ([`ProbeFormats::for_adapter`]).
    pub fn named(storage: ProbeStorage) -> Option<Self> {
        match storage {
            ProbeStorage::Auto => None,
            ProbeStorage::Packed => Some(Self::PACKED),
            ProbeStorage::Float16 => Some(Self::FLOAT16),
            ProbeStorage::Bc6h => Some(Self::BC6H),
        }
    }

    /// Every set of formats `storage` can stand for, smallest first (`auto`: BC6H, then
    /// packed): what `game inspect`, which has no adapter, prints the costs of.
    pub fn candidates(storage: ProbeStorage) -> Vec<Self> {
        match Self::named(storage) {
            Some(formats) => vec![formats],
            None => vec![Self::BC6H, Self::PACKED],
        }
    }

    /// Whether `adapter` can hold these formats and the build can bake them (BC6H needs
    /// BC sampling and an encoder).
    pub fn holds(self, adapter: AdapterFormats) -> bool {
        let bc = [self.radiance, self.transmittance].contains(&TexelFormat::Bc6hUfloat);
        !bc || (adapter.samples_bc && adapter.encodes_bc6h)
    }

    /// The formats `storage` stands for on `adapter`, or why it cannot hold them. `auto`
    /// takes the smallest candidate the adapter holds in hardware (every candidate keeps
    /// the reference tests' limits): BC6H radiance (1 byte a texel) where it samples BC
    /// and is not a software rasterizer, else packed (4), which every WebGPU adapter holds.
    pub fn for_adapter(storage: ProbeStorage, adapter: AdapterFormats) -> std::result::Result<Self, String> {
        match Self::named(storage) {
            Some(formats) if formats.holds(adapter) => Ok(formats),
            Some(formats) => Err(format!(
                "bake.format={}: this adapter or build cannot store {:?} probes (BC6H needs an \
                 adapter with BC texture compression and a native build); use auto or packed",
                crate::settings::Named::name(storage),
                formats.radiance
            )),
            None if Self::BC6H.holds(adapter) && !adapter.software => Ok(Self::BC6H),
            None => Ok(Self::PACKED),
        }
    }

    pub fn of_texture(self, which: ProbeTexture) -> TexelFormat {
        match which {
            ProbeTexture::Radiance => self.radiance,
            ProbeTexture::Transmittance => self.transmittance,
        }
    }
}

/// GPU bytes of one probe of edge `size` with `mips` radiance levels: (radiance,
/// transmittance), every face and mip.
pub fn probe_gpu_bytes(size: u32, mips: u32, formats: ProbeFormats) -> (usize, usize) {
    (
        CubeData::bytes(size, mips, formats.radiance),
        CubeData::bytes(size, full_chain(size), formats.transmittance),
    )
}

/// The two cubes each probe bakes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProbeTexture {
    /// Prefiltered radiance (reflections, refractions).
    Radiance,
    /// Boundary transmittance with plain-blur mips (LC shadows).
    Transmittance,
}

impl ProbeTexture {
    pub const ALL: [ProbeTexture; 2] = [ProbeTexture::Radiance, ProbeTexture::Transmittance];
}

pub struct ProbeAtlas {
    pub radiance: wgpu::Texture,
    /// RGB: tinted transmittance of the room's boundary; A: scalar transmittance
    /// (1 = light passes, 0 = opaque). Mip k + 1 is a blur (4x4 tent) of mip k.
    pub transmittance: wgpu::Texture,
    /// Each slot's surface bake, which its radiance is relit from (`surface.rs`).
    pub surface: super::surface::SurfaceAtlas,
    pub uniforms: wgpu::Buffer,
    pub sampler: wgpu::Sampler,
    /// Probe entity of each atlas slot (slot i = layers 6i..6i+6); one slot is spare
    /// (`None`): a re-bake draws into it while the probe's old bake stays bound, then
    /// the two swap ([`ProbeAtlas::swap_in`]).
    pub slots: Vec<Option<Entity>>,
    pub face_size: u32,
    pub mips: u32,
    pub formats: ProbeFormats,
}

/// A cube array of `probes` cubes: sampled by the scene's passes, filled by copies
/// (`store.rs`, bake files) and read back (bake files).
pub fn cube_array(
    device: &wgpu::Device,
    label: &str,
    size: u32,
    mips: u32,
    probes: u32,
    format: TexelFormat,
) -> wgpu::Texture {
    // A block-compressed texture is whole blocks wide: the one-texel stand-in of an atlas
    // without probes is one block (its mips below a block are whole blocks in memory).
    let size = size.max(format.block_edge());
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size,
            height: size,
            depth_or_array_layers: 6 * probes.max(1),
        },
        mip_level_count: mips,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: format.wgpu(),
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

pub use crate::limits::full_chain;

/// The atlas as the environment bind group takes it (`environment.rs`): handles to its
/// textures, sampler and probe list, compared by identity.
#[derive(Clone, PartialEq)]
pub struct ProbeBindings {
    pub uniforms: wgpu::Buffer,
    pub radiance: wgpu::Texture,
    pub transmittance: wgpu::Texture,
    pub sampler: wgpu::Sampler,
}

impl ProbeAtlas {
    pub fn new(device: &wgpu::Device, formats: ProbeFormats) -> Self {
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("probe sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe uniforms"),
            size: std::mem::size_of::<ProbeUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        ProbeAtlas {
            radiance: cube_array(device, "probe radiance", 1, 1, 1, formats.radiance),
            transmittance: cube_array(device, "probe transmittance", 1, 1, 1, formats.transmittance),
            surface: super::surface::SurfaceAtlas::new(device, 1, 1),
            uniforms,
            sampler,
            slots: Vec::new(),
            face_size: 1,
            mips: 1,
            formats,
        }
    }

    /// Makes room for `probes` (in slot order) stored in `formats`, reallocating the atlas
    /// when the count, face size, mip count or a format changed. Returns true if it
    /// reallocated (old contents are gone).
    pub fn configure(
        &mut self,
        device: &wgpu::Device,
        probes: &[(Entity, &ReflectionProbe)],
        formats: ProbeFormats,
    ) -> bool {
        // The scene loader refuses more probes than the atlas has slots besides the spare.
        let mut slots: Vec<Option<Entity>> = probes.iter().take(MAX_SCENE_PROBES).map(|(e, _)| Some(*e)).collect();
        if !slots.is_empty() {
            slots.push(None);
        }
        let (size, mips) = probes.first().map(|(_, p)| (p.resolution, p.mips)).unwrap_or((1, 1));
        let same_shape = self.face_size == size
            && self.mips == mips
            && self.formats == formats
            && self.slots.len().max(1) == slots.len().max(1);
        self.slots = slots;
        if same_shape {
            return false;
        }
        self.face_size = size;
        self.mips = mips;
        self.formats = formats;
        let count = self.slots.len() as u32;
        self.radiance = cube_array(device, "probe radiance", size, mips, count, formats.radiance);
        self.transmittance = cube_array(
            device,
            "probe transmittance",
            size,
            full_chain(size),
            count,
            formats.transmittance,
        );
        self.surface = super::surface::SurfaceAtlas::new(device, size, count);
        true
    }

    /// What the scene's passes bind of the atlas.
    pub fn bindings(&self) -> ProbeBindings {
        ProbeBindings {
            uniforms: self.uniforms.clone(),
            radiance: self.radiance.clone(),
            transmittance: self.transmittance.clone(),
            sampler: self.sampler.clone(),
        }
    }

    /// Mips of the transmittance chain (down to 1x1: the softest shadow blurs a whole face).
    pub fn transmittance_mips(&self) -> u32 {
        full_chain(self.face_size)
    }

    pub fn slot(&self, probe: Entity) -> Option<u32> {
        self.slots.iter().position(|e| *e == Some(probe)).map(|i| i as u32)
    }

    /// The slot no probe is bound to: where a re-bake draws.
    pub fn spare_slot(&self) -> Option<u32> {
        self.slots.iter().position(Option::is_none).map(|i| i as u32)
    }

    /// Binds `probe` to `slot` (the spare, holding its finished re-bake) in one step; its
    /// old slot becomes the spare. Every draw picks the new slot up with the next frame's
    /// probe uniforms, so no frame samples a half-finished cube.
    pub fn swap_in(&mut self, probe: Entity, slot: u32) {
        if let Some(old) = self.slot(probe) {
            self.slots[old as usize] = None;
        }
        self.slots[slot as usize] = Some(probe);
    }

    /// Writes this frame's probes into their slots (cheap: edits apply at once) and
    /// returns what the per-draw probe selection needs of each.
    pub fn write_uniforms(&self, queue: &wgpu::Queue, probes: &[(Entity, &ReflectionProbe)]) -> Vec<ProbeInfluence> {
        let in_atlas: Vec<(u32, &ReflectionProbe, Entity)> = probes
            .iter()
            .filter_map(|(e, p)| self.slot(*e).map(|slot| (slot, *p, *e)))
            .collect();
        let uniforms = ProbeUniforms::new(
            in_atlas
                .iter()
                .map(|(slot, p, _)| (*slot, GpuProbe::new(p, self.transmittance_mips()))),
        );
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
        in_atlas
            .iter()
            .map(|(slot, p, e)| ProbeInfluence::new(*e, *slot, &p.influence))
            .collect()
    }

    /// One of the atlas's two cube arrays.
    pub fn texture(&self, which: ProbeTexture) -> &wgpu::Texture {
        match which {
            ProbeTexture::Radiance => &self.radiance,
            ProbeTexture::Transmittance => &self.transmittance,
        }
    }

    /// Copies one of a probe's baked cubes (all mips) to the CPU.
    pub fn download(&self, gpu: &Gpu, slot: u32, which: ProbeTexture) -> Result<CubeData> {
        super::cube_io::download_cube(gpu, self.texture(which), self.formats.of_texture(which), slot)
    }

    /// Uploads one of a probe's cubes (as read from a bake file, in the atlas's format)
    /// into its atlas slot.
    pub fn upload(&self, gpu: &Gpu, slot: u32, which: ProbeTexture, cube: &CubeData) {
        debug_assert_eq!(cube.format, self.formats.of_texture(which));
        super::cube_io::upload_cube(gpu, self.texture(which), slot, cube);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn adapter(samples_bc: bool, software: bool, encodes_bc6h: bool) -> AdapterFormats {
        AdapterFormats {
            samples_bc,
            software,
            encodes_bc6h,
        }
    }

    #[test]
    fn auto_takes_bc6h_only_where_a_hardware_adapter_samples_it_and_the_build_encodes_it() {
        let auto = |a| ProbeFormats::for_adapter(ProbeStorage::Auto, a).unwrap();
        assert_eq!(auto(adapter(true, false, true)), ProbeFormats::BC6H);
        // A software rasterizer decodes every block lookup in software.
        assert_eq!(auto(adapter(true, true, true)), ProbeFormats::PACKED);
        // No BC sampling (phones), or no encoder (the browser build).
        assert_eq!(auto(adapter(false, false, true)), ProbeFormats::PACKED);
        assert_eq!(auto(adapter(true, false, false)), ProbeFormats::PACKED);
    }

    #[test]
    fn a_named_format_is_taken_as_named_or_refused() {
        let software = adapter(true, true, true);
        for (name, storage) in <ProbeStorage as crate::settings::Named>::NAMES {
            let Some(formats) = ProbeFormats::named(*storage) else {
                continue;
            };
            assert_eq!(ProbeFormats::for_adapter(*storage, software), Ok(formats), "{name}");
        }
        let browser = adapter(true, false, false);
        let refused = ProbeFormats::for_adapter(ProbeStorage::Bc6h, browser).unwrap_err();
        assert!(refused.contains("bake.format=bc6h"), "{refused}");
        assert_eq!(
            ProbeFormats::for_adapter(ProbeStorage::Packed, browser),
            Ok(ProbeFormats::PACKED)
        );
    }
}
