//! Forward pass: draws every mesh entity with metallic-roughness shading (direct light
//! from the scene's lights plus the hemisphere ambient) into an HDR colour target with a
//! depth buffer, cleared to the ambient sky colour.
//!
//! Inputs: the view binding (group 0), the prepared draw list and its GPU scene (groups 1
//! and 2). Output: the HDR target (`Rgba16Float`), returned for the tone-mapping pass.
//! Shader: `shaders/forward.wgsl`. BRDF: glTF 2.0 spec, appendix B.

use super::gpu_scene::{vertex_layout, DrawItem, GpuScene, ViewBinding};
use crate::error::Result;
use crate::shaders;
use wgpu_profiler::GpuProfiler;

pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

struct Targets {
    size: (u32, u32),
    hdr: wgpu::TextureView,
    depth: wgpu::TextureView,
}

pub struct ForwardPass {
    /// Back faces culled (the glTF default) / drawn (double-sided materials).
    pipeline_culled: wgpu::RenderPipeline,
    pipeline_double_sided: wgpu::RenderPipeline,
    targets: Option<Targets>,
}

impl ForwardPass {
    pub fn new(device: &wgpu::Device, scene: &GpuScene) -> Result<Self> {
        let module = shaders::create_module(device, "forward.wgsl")?;
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("forward layout"),
            bind_group_layouts: &[
                Some(&scene.layouts.frame),
                Some(&scene.layouts.draw),
                Some(&scene.layouts.material),
            ],
            immediate_size: 0,
        });
        let pipeline = |cull: Option<wgpu::Face>, label: &str| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(vertex_layout())],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    cull_mode: cull,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: HDR_FORMAT,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let pipeline_culled = pipeline(Some(wgpu::Face::Back), "forward (culled)");
        let pipeline_double_sided = pipeline(None, "forward (double-sided)");
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(crate::error::EngineError::Shader {
                name: "forward.wgsl".into(),
                message: format!("pipeline: {e}"),
            });
        }
        Ok(ForwardPass {
            pipeline_culled,
            pipeline_double_sided,
            targets: None,
        })
    }

    fn targets(&mut self, device: &wgpu::Device, size: (u32, u32)) -> &Targets {
        if self.targets.as_ref().is_none_or(|t| t.size != size) {
            let make = |label: &str, format| {
                device
                    .create_texture(&wgpu::TextureDescriptor {
                        label: Some(label),
                        size: wgpu::Extent3d {
                            width: size.0,
                            height: size.1,
                            depth_or_array_layers: 1,
                        },
                        mip_level_count: 1,
                        sample_count: 1,
                        dimension: wgpu::TextureDimension::D2,
                        format,
                        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
                        view_formats: &[],
                    })
                    .create_view(&Default::default())
            };
            self.targets = Some(Targets {
                size,
                hdr: make("hdr colour", HDR_FORMAT),
                depth: make("depth", DEPTH_FORMAT),
            });
        }
        self.targets.as_ref().expect("just created")
    }

    /// Records the pass; returns the HDR colour target it wrote.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        profiler: &GpuProfiler,
        size: (u32, u32),
        view: &ViewBinding,
        scene: &GpuScene,
        draws: &[DrawItem],
        clear: [f32; 3],
    ) -> wgpu::TextureView {
        let targets = {
            let t = self.targets(device, size);
            (t.hdr.clone(), t.depth.clone())
        };
        let query = profiler.begin_pass_query("forward", encoder);
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("forward"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &targets.0,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: clear[0] as f64,
                            g: clear[1] as f64,
                            b: clear[2] as f64,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &targets.1,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: query.render_pass_timestamp_writes(),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &view.bind_group, &[]);
            pass.push_debug_group("single-sided");
            pass.set_pipeline(&self.pipeline_culled);
            scene.record_draws(&mut pass, draws, |d| !d.double_sided);
            pass.pop_debug_group();
            pass.push_debug_group("double-sided");
            pass.set_pipeline(&self.pipeline_double_sided);
            scene.record_draws(&mut pass, draws, |d| d.double_sided);
            pass.pop_debug_group();
        }
        profiler.end_query(encoder, query);
        targets.0
    }
}
