//! Tone mapping: maps the forward pass's HDR colour to the display target, with exposure
//! and a selectable curve (ACES fit, Reinhard, clamp), scaling the HDR target up to the
//! output's size (Catmull-Rom) when the scene was drawn below it (`render.scale`).
//!
//! Input: the HDR target, at the output's size or below it. Output: the caller's colour
//! target (a window surface or an offscreen texture, any 8-bit RGBA/BGRA format; non-sRGB
//! formats are encoded in the shader). Shader: `shaders/tonemap.wgsl`. Curve: Narkowicz
//! 2015, "ACES Filmic Tone Mapping Curve".

use super::bindings;
use super::context::PassContext;
use super::target::{color_attachment, FrameOutput};
use super::uniforms::TonemapUniforms;
use crate::error::Result;
use crate::shaders;
use std::collections::HashMap;

pub struct TonemapPass {
    module: wgpu::ShaderModule,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    /// Per output format: the pipeline reading texel for texel, and the one scaling up.
    pipelines: HashMap<wgpu::TextureFormat, [wgpu::RenderPipeline; 2]>,
    uniforms: wgpu::Buffer,
    /// Bilinear and clamped: the upscale's taps.
    sampler: wgpu::Sampler,
    /// The bind group for the last HDR input, rebuilt only when the input changes.
    bind_group: Option<(wgpu::TextureView, wgpu::BindGroup)>,
}

impl TonemapPass {
    /// The pass's name in CPU and GPU timings (the HUD, `bench`, the `hud:` report).
    pub const NAME: &'static str = "tonemap";

    pub fn new(device: &wgpu::Device) -> Result<Self> {
        let module = shaders::create_module(device, "tonemap.wgsl")?;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("tonemap layout"),
            entries: &[
                bindings::fragment(0, bindings::uniform::<TonemapUniforms>(false)),
                bindings::fragment(1, bindings::texture(wgpu::TextureViewDimension::D2, true)),
                bindings::fragment(2, wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering)),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("tonemap pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tonemap uniforms"),
            size: std::mem::size_of::<TonemapUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("tonemap upscale"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Ok(TonemapPass {
            module,
            layout,
            pipeline_layout,
            pipelines: HashMap::new(),
            uniforms,
            sampler,
            bind_group: None,
        })
    }

    /// Builds (once per output format) the pipelines writing `format`: one reading the
    /// HDR target texel for texel, one scaling it up (`UPSCALE`).
    pub fn prepare_format(&mut self, device: &wgpu::Device, format: wgpu::TextureFormat) -> Result<()> {
        if self.pipelines.contains_key(&format) {
            return Ok(());
        }
        let build = |upscale: bool| {
            let constants = [("UPSCALE", f64::from(u8::from(upscale)))];
            let what = format!("pipeline for {format:?}{}", if upscale { ", scaling up" } else { "" });
            shaders::validated(device, "tonemap.wgsl", &what, || {
                let compilation_options = wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                };
                device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some("tonemap"),
                    layout: Some(&self.pipeline_layout),
                    vertex: wgpu::VertexState {
                        module: &self.module,
                        entry_point: Some("vs_fullscreen"),
                        compilation_options: compilation_options.clone(),
                        buffers: &[],
                    },
                    primitive: Default::default(),
                    depth_stencil: None,
                    multisample: Default::default(),
                    fragment: Some(wgpu::FragmentState {
                        module: &self.module,
                        entry_point: Some("fs_main"),
                        compilation_options,
                        targets: &[Some(wgpu::ColorTargetState {
                            format,
                            blend: None,
                            write_mask: wgpu::ColorWrites::ALL,
                        })],
                    }),
                    multiview_mask: None,
                    cache: None,
                })
            })
        };
        let pipelines = [build(false)?, build(true)?];
        self.pipelines.insert(format, pipelines);
        Ok(())
    }

    /// Records the pass from `hdr` (of `hdr_size` texels) into `output` (its format
    /// prepared beforehand), scaling up when the output is larger.
    pub fn record(
        &mut self,
        ctx: &PassContext,
        encoder: &mut wgpu::CommandEncoder,
        hdr: &wgpu::TextureView,
        hdr_size: (u32, u32),
        output: FrameOutput<'_>,
    ) {
        let (device, queue, settings) = (ctx.device, ctx.queue, ctx.settings);
        let uniforms = TonemapUniforms::new(settings, output.format.is_srgb(), output.size);
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
        if self.bind_group.as_ref().is_none_or(|(view, _)| view != hdr) {
            let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("tonemap inputs"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: self.uniforms.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(hdr),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::Sampler(&self.sampler),
                    },
                ],
            });
            self.bind_group = Some((hdr.clone(), group));
        }
        let pipelines = self
            .pipelines
            .get(&output.format)
            .expect("TonemapPass::prepare_format must be called for the output format");
        let pipeline = &pipelines[usize::from(hdr_size != output.size)];
        let query = ctx.begin_query(Self::NAME, encoder);
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("tonemap"),
                color_attachments: &[Some(color_attachment(
                    output.view,
                    wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                ))],
                depth_stencil_attachment: None,
                timestamp_writes: query.as_ref().and_then(|q| q.render_pass_timestamp_writes()),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &self.bind_group.as_ref().expect("set above").1, &[]);
            pass.draw(0..3, 0..1);
        }
        ctx.end_query(encoder, query);
    }
}
