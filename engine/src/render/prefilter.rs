//! Cube-map filtering for probes: builds a plain-blur mip chain of a freshly baked cube
//! (each level a 2x2 box filter of the one above), then writes a probe's radiance mips
//! into the atlas, level k convolved with GGX for roughness k / (mips - 1).
//!
//! Inputs: the baked cube (all mips allocated, level 0 filled). Outputs: the blur chain
//! (in the input) and the prefiltered levels of one atlas slot. Shader:
//! `shaders/prefilter.wgsl`. Method: Karis, "Real Shading in Unreal Engine 4" (2013),
//! split-sum prefilter; Křivánek & Colbert, "Real-time Shading with Filtered Importance
//! Sampling" (2008).

use super::probes::{ProbeAtlas, RADIANCE_FORMAT};
use super::uniforms::PrefilterUniforms;
use crate::error::{EngineError, Result};
use crate::shaders;

/// GGX samples per texel of the prefiltered levels.
pub const PREFILTER_SAMPLES: u32 = 64;

pub struct PrefilterPass {
    layout: wgpu::BindGroupLayout,
    downsample: wgpu::RenderPipeline,
    prefilter: wgpu::RenderPipeline,
    sampler: wgpu::Sampler,
    uniforms: wgpu::Buffer,
    stride: u64,
    capacity: u64,
}

impl PrefilterPass {
    pub fn new(device: &wgpu::Device) -> Result<Self> {
        let module = shaders::create_module(device, "prefilter.wgsl")?;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("prefilter layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: true,
                        min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<PrefilterUniforms>() as u64),
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::Cube,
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
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("prefilter pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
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
        let downsample = pipeline("fs_downsample");
        let prefilter = pipeline("fs_prefilter");
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(EngineError::Shader {
                name: "prefilter.wgsl".into(),
                message: format!("pipeline: {e}"),
            });
        }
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
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("prefilter uniforms"),
            size: stride * capacity,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Ok(PrefilterPass {
            layout,
            downsample,
            prefilter,
            sampler,
            uniforms,
            stride,
            capacity,
        })
    }

    /// Records the blur chain of `baked` (a cube with all mips) and the prefiltered levels
    /// of atlas slot `slot`. One draw per face and level; each draw's parameters sit at
    /// their own dynamic offset, written once before the encoder is submitted.
    pub fn record(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        baked: &wgpu::Texture,
        atlas: &ProbeAtlas,
        slot: u32,
    ) {
        let source_mips = baked.mip_level_count();
        let size = baked.width() as f32;
        let mut params: Vec<PrefilterUniforms> = Vec::new();
        for level in 1..source_mips {
            for face in 0..6 {
                params.push(PrefilterUniforms {
                    face,
                    sample_count: 1,
                    roughness: 0.0,
                    source_size: size,
                    source_level: (level - 1) as f32,
                    _pad: [0.0; 3],
                });
            }
        }
        let downsample_draws = params.len();
        for mip in 0..atlas.mips {
            let roughness = if atlas.mips > 1 {
                mip as f32 / (atlas.mips - 1) as f32
            } else {
                0.0
            };
            for face in 0..6 {
                params.push(PrefilterUniforms {
                    face,
                    sample_count: PREFILTER_SAMPLES,
                    roughness,
                    source_size: size,
                    source_level: 0.0,
                    _pad: [0.0; 3],
                });
            }
        }
        assert!(
            params.len() as u64 <= self.capacity,
            "more cube levels than the prefilter buffer holds"
        );
        let mut bytes = vec![0u8; (params.len() as u64 * self.stride) as usize];
        for (i, p) in params.iter().enumerate() {
            let at = i * self.stride as usize;
            bytes[at..at + std::mem::size_of::<PrefilterUniforms>()].copy_from_slice(bytemuck::bytes_of(p));
        }
        queue.write_buffer(&self.uniforms, 0, &bytes);

        // A cube view per source level range: the downsample of level k reads level k - 1
        // while writing level k, so it must not see level k (one subresource cannot be
        // read and written in one pass).
        let source_view = |base: u32, count: u32| {
            baked.create_view(&wgpu::TextureViewDescriptor {
                label: Some("baked cube"),
                dimension: Some(wgpu::TextureViewDimension::Cube),
                base_mip_level: base,
                mip_level_count: Some(count),
                ..Default::default()
            })
        };
        let bind_group = |view: &wgpu::TextureView| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("prefilter inputs"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                            buffer: &self.uniforms,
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
        };
        let draw = |encoder: &mut wgpu::CommandEncoder,
                    pipeline: &wgpu::RenderPipeline,
                    group: &wgpu::BindGroup,
                    target: &wgpu::TextureView,
                    index: usize| {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("prefilter"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, group, &[(index as u64 * self.stride) as u32]);
            pass.draw(0..3, 0..1);
        };
        for level in 1..source_mips {
            // Level k reads level k - 1 through a one-level view of it.
            let group = bind_group(&source_view(level - 1, 1));
            for face in 0..6u32 {
                let target = baked.create_view(&wgpu::TextureViewDescriptor {
                    label: Some("baked face"),
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: face,
                    array_layer_count: Some(1),
                    base_mip_level: level,
                    mip_level_count: Some(1),
                    ..Default::default()
                });
                let index = ((level - 1) * 6 + face) as usize;
                draw(encoder, &self.downsample, &group, &target, index);
            }
        }
        let full = bind_group(&source_view(0, source_mips));
        for mip in 0..atlas.mips {
            for face in 0..6u32 {
                let index = downsample_draws + (mip * 6 + face) as usize;
                draw(
                    encoder,
                    &self.prefilter,
                    &full,
                    &atlas.face_view(slot, face, mip),
                    index,
                );
            }
        }
    }
}
