//! Cube-map filtering for probes: builds a plain-blur mip chain of a freshly baked cube
//! (each level a 4x4 tent filter of the one above), then writes a probe's radiance mips
//! into the atlas, level k convolved with GGX for roughness k / (mips - 1). The same blur
//! chain, alone, gives the transmittance mips LC shadows sample (DESIGN.md §2.4: a plain
//! blur, not the roughness prefilter).
//!
//! Inputs: the baked cube (all mips allocated, level 0 filled). Outputs: the blur chain
//! (in the input) and the prefiltered levels of one atlas slot. Shader:
//! `shaders/prefilter.wgsl`. Method: Karis, "Real Shading in Unreal Engine 4" (2013),
//! split-sum prefilter; Křivánek & Colbert, "Real-time Shading with Filtered Importance
//! Sampling" (2008).

use super::bindings;
use super::probes::{ProbeAtlas, RADIANCE_FORMAT};
use super::target::color_attachment;
use super::uniforms::PrefilterUniforms;
use crate::error::Result;
use crate::shaders;

/// GGX samples per texel of the prefiltered levels.
pub const PREFILTER_SAMPLES: u32 = 64;

pub struct PrefilterPass {
    layout: wgpu::BindGroupLayout,
    downsample: wgpu::RenderPipeline,
    prefilter: wgpu::RenderPipeline,
    sampler: wgpu::Sampler,
    uniforms: wgpu::Buffer,
    blur_uniforms: wgpu::Buffer,
    stride: u64,
    capacity: u64,
}

impl PrefilterPass {
    pub fn new(device: &wgpu::Device) -> Result<Self> {
        let module = shaders::create_module(device, "prefilter.wgsl")?;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("prefilter layout"),
            entries: &[
                bindings::fragment(0, bindings::uniform::<PrefilterUniforms>(true)),
                bindings::fragment(1, bindings::texture(wgpu::TextureViewDimension::Cube, true)),
                bindings::fragment(2, bindings::FILTERING_SAMPLER),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("prefilter pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = |entry: &str| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(entry),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_fullscreen"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: Default::default(),
                depth_stencil: None,
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: RADIANCE_FORMAT,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let (downsample, prefilter) = shaders::validated(device, "prefilter.wgsl", "pipeline", || {
            (pipeline("fs_downsample"), pipeline("fs_prefilter"))
        })?;
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("prefilter sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let align = device.limits().min_uniform_buffer_offset_alignment as u64;
        let stride = (std::mem::size_of::<PrefilterUniforms>() as u64).div_ceil(align) * align;
        let capacity = 6 * 32;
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

    /// Writes `params` (one entry per draw) at their dynamic offsets in `buffer`.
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

    fn bind_group(&self, device: &wgpu::Device, buffer: &wgpu::Buffer, view: &wgpu::TextureView) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("prefilter inputs"),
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
                    resource: wgpu::BindingResource::TextureView(view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        })
    }

    /// One full-screen draw into `target` with the parameters at `index`.
    fn draw(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        pipeline: &wgpu::RenderPipeline,
        group: &wgpu::BindGroup,
        target: &wgpu::TextureView,
        index: usize,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("prefilter"),
            color_attachments: &[Some(color_attachment(target, wgpu::LoadOp::Clear(wgpu::Color::BLACK)))],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, group, &[(index as u64 * self.stride) as u32]);
        pass.draw(0..3, 0..1);
    }

    /// Parameters of the blur chain of a cube of `mips` levels of `size`: levels 1.. read
    /// the level above.
    fn blur_params(size: u32, mips: u32) -> Vec<PrefilterUniforms> {
        (1..mips)
            .flat_map(|level| {
                (0..6).map(move |face| PrefilterUniforms {
                    face,
                    sample_count: 1,
                    roughness: 0.0,
                    source_size: size as f32,
                    source_level: (level - 1) as f32,
                    _pad: [0.0; 3],
                })
            })
            .collect()
    }

    /// Records the blur chain of the cube at layers `base_layer..base_layer + 6` of
    /// `texture` (level k from level k - 1), using the parameters from `first_index` on.
    fn record_chain(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        buffer: &wgpu::Buffer,
        texture: &wgpu::Texture,
        base_layer: u32,
        first_index: usize,
    ) {
        for level in 1..texture.mip_level_count() {
            // Level k reads level k - 1 through a one-level cube view: one subresource
            // cannot be read and written in one pass.
            let source = texture.create_view(&wgpu::TextureViewDescriptor {
                label: Some("blur source"),
                dimension: Some(wgpu::TextureViewDimension::Cube),
                base_mip_level: level - 1,
                mip_level_count: Some(1),
                base_array_layer: base_layer,
                array_layer_count: Some(6),
                ..Default::default()
            });
            let group = self.bind_group(device, buffer, &source);
            for face in 0..6u32 {
                let target = texture.create_view(&wgpu::TextureViewDescriptor {
                    label: Some("blur target"),
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: base_layer + face,
                    array_layer_count: Some(1),
                    base_mip_level: level,
                    mip_level_count: Some(1),
                    ..Default::default()
                });
                let index = first_index + ((level - 1) * 6 + face) as usize;
                self.draw(encoder, &self.downsample, &group, &target, index);
            }
        }
    }

    /// Records the blur chain of `baked` (a cube with all mips, level 0 filled) and the
    /// prefiltered radiance levels of atlas slot `slot`.
    pub fn record_radiance(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        baked: &wgpu::Texture,
        atlas: &ProbeAtlas,
        slot: u32,
    ) {
        let size = baked.width();
        let mut params = Self::blur_params(size, baked.mip_level_count());
        let prefilter_start = params.len();
        for mip in 0..atlas.mips {
            let roughness = if atlas.mips > 1 {
                mip as f32 / (atlas.mips - 1) as f32
            } else {
                0.0
            };
            params.extend((0..6).map(|face| PrefilterUniforms {
                face,
                sample_count: PREFILTER_SAMPLES,
                roughness,
                source_size: size as f32,
                source_level: 0.0,
                _pad: [0.0; 3],
            }));
        }
        self.write_params(queue, &self.uniforms, &params);
        self.record_chain(device, encoder, &self.uniforms, baked, 0, 0);
        let full = baked.create_view(&wgpu::TextureViewDescriptor {
            label: Some("baked cube"),
            dimension: Some(wgpu::TextureViewDimension::Cube),
            ..Default::default()
        });
        let group = self.bind_group(device, &self.uniforms, &full);
        for mip in 0..atlas.mips {
            for face in 0..6u32 {
                let index = prefilter_start + (mip * 6 + face) as usize;
                let target = ProbeAtlas::face_view(&atlas.radiance, slot, face, mip);
                self.draw(encoder, &self.prefilter, &group, &target, index);
            }
        }
    }

    /// Records the plain-blur chain of atlas slot `slot` of `texture` (level 0 filled).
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
        let params = Self::blur_params(texture.width(), texture.mip_level_count());
        self.write_params(queue, &self.blur_uniforms, &params);
        self.record_chain(device, encoder, &self.blur_uniforms, texture, slot * 6, 0);
    }
}
