//! GPU storage of local-cubemap probes: one cube-array texture holding every probe's
//! prefiltered radiance (six layers per probe, all mips), the probe uniforms, and the
//! environment bind group (group 3) of scene-drawing passes.
//!
//! All probes of a scene share one face size and mip count (a cube array has one size);
//! the scene loader checks it. Bakes render with [`ProbeAtlas::empty_bind_group`] so a
//! probe never samples the texture it is being written into.

use super::uniforms::{GpuProbe, ProbeUniforms};
use crate::components::ReflectionProbe;
use hecs::Entity;

pub const RADIANCE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

pub struct ProbeAtlas {
    pub layout: wgpu::BindGroupLayout,
    pub radiance: wgpu::Texture,
    uniforms: wgpu::Buffer,
    sampler: wgpu::Sampler,
    bind_group: wgpu::BindGroup,
    empty_bind_group: wgpu::BindGroup,
    /// Probe entity of each atlas slot (slot i = layers 6i..6i+6).
    pub slots: Vec<Entity>,
    pub face_size: u32,
    pub mips: u32,
}

fn cube_array(device: &wgpu::Device, label: &str, size: u32, mips: u32, probes: u32) -> wgpu::Texture {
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
        format: RADIANCE_FORMAT,
        usage: wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

impl ProbeAtlas {
    pub fn new(device: &wgpu::Device) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("environment layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<ProbeUniforms>() as u64),
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::CubeArray,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("probe sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let new_uniforms = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: std::mem::size_of::<ProbeUniforms>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let uniforms = new_uniforms("probe uniforms");
        // The empty environment: no probes, a 1x1 stand-in texture; its uniforms stay zero.
        let empty_uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("no probes"),
            size: std::mem::size_of::<ProbeUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM,
            mapped_at_creation: false,
        });
        let empty_texture = cube_array(device, "no probes", 1, 1, 1);
        let empty_bind_group =
            Self::make_bind_group(device, &layout, &empty_uniforms, &empty_texture, &sampler, "no probes");
        let radiance = cube_array(device, "probe radiance", 1, 1, 1);
        let bind_group = Self::make_bind_group(device, &layout, &uniforms, &radiance, &sampler, "environment");
        ProbeAtlas {
            layout,
            radiance,
            uniforms,
            sampler,
            bind_group,
            empty_bind_group,
            slots: Vec::new(),
            face_size: 1,
            mips: 1,
        }
    }

    fn make_bind_group(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        uniforms: &wgpu::Buffer,
        texture: &wgpu::Texture,
        sampler: &wgpu::Sampler,
        label: &str,
    ) -> wgpu::BindGroup {
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some(label),
            dimension: Some(wgpu::TextureViewDimension::CubeArray),
            ..Default::default()
        });
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(sampler),
                },
            ],
        })
    }

    /// Makes room for `probes` (in slot order), reallocating the atlas when the count, face
    /// size or mip count changed. Returns true if it reallocated (old contents are gone).
    pub fn configure(&mut self, device: &wgpu::Device, probes: &[(Entity, &ReflectionProbe)]) -> bool {
        let slots: Vec<Entity> = probes.iter().map(|(e, _)| *e).collect();
        let (size, mips) = probes.first().map(|(_, p)| (p.resolution, p.mips)).unwrap_or((1, 1));
        let same_shape = self.face_size == size && self.mips == mips && self.slots.len().max(1) == slots.len().max(1);
        self.slots = slots;
        if same_shape {
            return false;
        }
        self.face_size = size;
        self.mips = mips;
        self.radiance = cube_array(device, "probe radiance", size, mips, self.slots.len() as u32);
        self.bind_group = Self::make_bind_group(
            device,
            &self.layout,
            &self.uniforms,
            &self.radiance,
            &self.sampler,
            "environment",
        );
        true
    }

    pub fn slot(&self, probe: Entity) -> Option<u32> {
        self.slots.iter().position(|e| *e == probe).map(|i| i as u32)
    }

    /// Writes the probe list for this frame (cheap: lets edits and the
    /// `lc.correction` toggle apply at once).
    pub fn write_uniforms(&self, queue: &wgpu::Queue, probes: &[(Entity, &ReflectionProbe)], local_correction: bool) {
        let gpu: Vec<GpuProbe> = probes
            .iter()
            .filter_map(|(e, p)| self.slot(*e).map(|slot| GpuProbe::new(p, slot, local_correction)))
            .collect();
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&ProbeUniforms::new(&gpu)));
    }

    /// Group 3 with every baked probe.
    pub fn bind_group(&self) -> &wgpu::BindGroup {
        &self.bind_group
    }

    /// Group 3 with no probes (ambient only): for bakes.
    pub fn empty_bind_group(&self) -> &wgpu::BindGroup {
        &self.empty_bind_group
    }

    /// A 2D view of one face and mip of slot `slot`, for writing.
    pub fn face_view(&self, slot: u32, face: u32, mip: u32) -> wgpu::TextureView {
        self.radiance.create_view(&wgpu::TextureViewDescriptor {
            label: Some("probe face"),
            dimension: Some(wgpu::TextureViewDimension::D2),
            base_array_layer: slot * 6 + face,
            array_layer_count: Some(1),
            base_mip_level: mip,
            mip_level_count: Some(1),
            ..Default::default()
        })
    }
}
