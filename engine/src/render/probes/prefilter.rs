//! Cube-map filtering for probes: builds a plain-blur mip chain of a freshly baked cube
//! (each level a 4x4 tent filter of the one above), then writes a probe's radiance mips
//! (into a 16-bit cube the atlas stores from), level k convolved with GGX for roughness
//! k / (mips - 1). The same blur
//! chain, alone, gives the transmittance mips LC shadows sample: a plain blur, not the
//! roughness prefilter (docs/techniques.md, "LC shadows").
//!
//! Inputs: the baked cube (all mips allocated, level 0 filled). Outputs: the blur chain
//! (in the input) and the prefiltered levels (in a 16-bit cube that `store.rs`
//! stores into the atlas). Both run as compute
//! dispatches, one per mip level for all six faces (a render pass per face and level
//! cost more than the filtering itself on a tiler or a software rasteriser). Shader:
//! `prefilter.wgsl`. Method: Karis, "Real Shading in Unreal Engine 4" (2013),
//! split-sum prefilter; Křivánek & Colbert, "Real-time Shading with Filtered Importance
//! Sampling" (2008).

use super::atlas::SCRATCH_FORMAT;
use crate::error::Result;
use crate::render::bindings;
use crate::render::uniforms::PrefilterUniforms;
use crate::shaders;

/// GGX samples per texel of the prefiltered levels.
pub const PREFILTER_SAMPLES: u32 = 64;
/// Texels per workgroup edge (`@workgroup_size(8, 8, 1)` in the shader).
const WORKGROUP: u32 = 8;

/// The parameters of blur level `level` of a cube of edge `size` (from level - 1).
fn blur_level(size: u32, level: u32) -> PrefilterUniforms {
    PrefilterUniforms {
        sample_count: 1,
        roughness: 0.0,
        source_size: size as f32,
        target_size: (size >> level).max(1),
    }
}

/// The parameters of prefiltered radiance level `mip` of `mips`, of edge `face_size`
/// >> mip, from a baked cube of edge `source_size`: roughness rises linearly to 1.
fn radiance_level(source_size: u32, face_size: u32, mips: u32, mip: u32) -> PrefilterUniforms {
    let roughness = if mips > 1 { mip as f32 / (mips - 1) as f32 } else { 0.0 };
    PrefilterUniforms {
        sample_count: PREFILTER_SAMPLES,
        roughness,
        source_size: source_size as f32,
        target_size: (face_size >> mip).max(1),
    }
}

/// Every parameter block one probe bake of edge `size` with `mips` radiance levels
/// writes, in dispatch order (the transmittance's blur, the baked cube's blur, the
/// radiance levels): the bake key hashes them (`key.rs`).
pub fn bake_parameters(size: u32, mips: u32) -> Vec<PrefilterUniforms> {
    let chain = super::atlas::full_chain(size);
    let blur = (1..chain).map(|level| blur_level(size, level));
    blur.clone()
        .chain(blur)
        .chain((0..mips).map(|mip| radiance_level(size, size, mips, mip)))
        .collect()
}

pub struct PrefilterPass {
    layout: wgpu::BindGroupLayout,
    downsample: wgpu::ComputePipeline,
    prefilter: wgpu::ComputePipeline,
    sampler: wgpu::Sampler,
    uniforms: wgpu::Buffer,
    blur_uniforms: wgpu::Buffer,
    stride: u64,
    capacity: u64,
}

/// One dispatch: the level it writes, what it reads, its parameters.
struct LevelJob {
    source: wgpu::TextureView,
    target: wgpu::TextureView,
    params_index: usize,
    size: u32,
}

impl PrefilterPass {
    pub fn new(device: &wgpu::Device) -> Result<Self> {
        let module = shaders::create_module(device, "probes/prefilter.wgsl")?;
        let compute = wgpu::ShaderStages::COMPUTE;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("prefilter layout"),
            entries: &[
                bindings::entry(0, compute, bindings::uniform::<PrefilterUniforms>(true)),
                bindings::entry(1, compute, bindings::texture(wgpu::TextureViewDimension::Cube, true)),
                bindings::entry(2, compute, bindings::FILTERING_SAMPLER),
                bindings::entry(
                    3,
                    compute,
                    wgpu::BindingType::StorageTexture {
                        access: wgpu::StorageTextureAccess::WriteOnly,
                        format: SCRATCH_FORMAT,
                        view_dimension: wgpu::TextureViewDimension::D2Array,
                    },
                ),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("prefilter pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = |entry: &str| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let (downsample, prefilter) = shaders::validated(device, "probes/prefilter.wgsl", "pipeline", || {
            (pipeline("cs_downsample"), pipeline("cs_prefilter"))
        })?;
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("prefilter sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let stride = bindings::dynamic_stride::<PrefilterUniforms>(device);
        // One entry per level: a blur chain of up to 16 levels and as many prefiltered.
        let capacity = 32;
        let buffer = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: stride * capacity,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let uniforms = buffer("prefilter uniforms");
        let blur_uniforms = buffer("blur uniforms");
        Ok(PrefilterPass {
            layout,
            downsample,
            prefilter,
            sampler,
            uniforms,
            blur_uniforms,
            stride,
            capacity,
        })
    }

    /// Writes `params` (one entry per dispatch) at their dynamic offsets in `buffer`.
    fn write_params(&self, queue: &wgpu::Queue, buffer: &wgpu::Buffer, params: &[PrefilterUniforms]) {
        assert!(
            params.len() as u64 <= self.capacity,
            "more cube levels than the prefilter buffer holds"
        );
        let mut bytes = vec![0u8; (params.len() as u64 * self.stride) as usize];
        for (i, p) in params.iter().enumerate() {
            let at = i * self.stride as usize;
            bytes[at..at + std::mem::size_of::<PrefilterUniforms>()].copy_from_slice(bytemuck::bytes_of(p));
        }
        queue.write_buffer(buffer, 0, &bytes);
    }

    /// A cube view of level `level` (only) of the cube at layers `base_layer..+6`.
    fn cube_level(texture: &wgpu::Texture, base_layer: u32, level: u32, mips: u32) -> wgpu::TextureView {
        texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("prefilter source"),
            dimension: Some(wgpu::TextureViewDimension::Cube),
            base_mip_level: level,
            mip_level_count: Some(mips),
            base_array_layer: base_layer,
            array_layer_count: Some(6),
            ..Default::default()
        })
    }

    /// The six faces of level `level` of the cube at layers `base_layer..+6`, for writing.
    fn faces_level(texture: &wgpu::Texture, base_layer: u32, level: u32) -> wgpu::TextureView {
        texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("prefilter target"),
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            base_mip_level: level,
            mip_level_count: Some(1),
            base_array_layer: base_layer,
            array_layer_count: Some(6),
            ..Default::default()
        })
    }

    /// Records `jobs` in order with `pipeline`, each dispatch over all six faces of its
    /// level (wgpu orders a dispatch after the one that wrote what it reads).
    fn dispatch(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        pipeline: &wgpu::ComputePipeline,
        buffer: &wgpu::Buffer,
        jobs: &[LevelJob],
    ) {
        let groups: Vec<wgpu::BindGroup> = jobs
            .iter()
            .map(|job| {
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("prefilter level"),
                    layout: &self.layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                                buffer,
                                offset: 0,
                                size: wgpu::BufferSize::new(std::mem::size_of::<PrefilterUniforms>() as u64),
                            }),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::TextureView(&job.source),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: wgpu::BindingResource::Sampler(&self.sampler),
                        },
                        wgpu::BindGroupEntry {
                            binding: 3,
                            resource: wgpu::BindingResource::TextureView(&job.target),
                        },
                    ],
                })
            })
            .collect();
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("prefilter"),
            timestamp_writes: None,
        });
        pass.set_pipeline(pipeline);
        for (job, group) in jobs.iter().zip(&groups) {
            pass.set_bind_group(0, group, &[(job.params_index as u64 * self.stride) as u32]);
            let n = job.size.div_ceil(WORKGROUP);
            pass.dispatch_workgroups(n, n, 6);
        }
    }

    /// The blur chain of the cube at layers `base_layer..+6` of `texture`: level k from
    /// level k - 1 (read through a one-level view: a subresource cannot be read and
    /// written by one dispatch), with the parameters `params` gets.
    fn blur_chain(texture: &wgpu::Texture, base_layer: u32, params: &mut Vec<PrefilterUniforms>) -> Vec<LevelJob> {
        let size = texture.width();
        (1..texture.mip_level_count())
            .map(|level| {
                params.push(blur_level(size, level));
                LevelJob {
                    source: Self::cube_level(texture, base_layer, level - 1, 1),
                    target: Self::faces_level(texture, base_layer, level),
                    params_index: params.len() - 1,
                    size: (size >> level).max(1),
                }
            })
            .collect()
    }

    /// Records the blur chain of `baked` (a cube with all mips, level 0 filled) and the
    /// prefiltered radiance levels of `target` (a six-layer cube, one level per roughness).
    pub fn record_radiance(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        baked: &wgpu::Texture,
        target: &wgpu::Texture,
    ) {
        let size = baked.width();
        let (face_size, mips) = (target.width(), target.mip_level_count());
        let mut params = Vec::new();
        let blur = Self::blur_chain(baked, 0, &mut params);
        let prefilter: Vec<LevelJob> = (0..mips)
            .map(|mip| {
                params.push(radiance_level(size, face_size, mips, mip));
                LevelJob {
                    source: Self::cube_level(baked, 0, 0, baked.mip_level_count()),
                    target: Self::faces_level(target, 0, mip),
                    params_index: params.len() - 1,
                    size: (face_size >> mip).max(1),
                }
            })
            .collect();
        self.write_params(queue, &self.uniforms, &params);
        self.dispatch(device, encoder, &self.downsample, &self.uniforms, &blur);
        self.dispatch(device, encoder, &self.prefilter, &self.uniforms, &prefilter);
    }

    /// Records the plain-blur chain of cube `slot` of `texture` (level 0 filled).
    /// Uses its own parameter buffer, so it can share a submission with
    /// [`Self::record_radiance`].
    pub fn record_blur(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        slot: u32,
    ) {
        let mut params = Vec::new();
        let blur = Self::blur_chain(texture, slot * 6, &mut params);
        self.write_params(queue, &self.blur_uniforms, &params);
        self.dispatch(device, encoder, &self.downsample, &self.blur_uniforms, &blur);
    }
}
