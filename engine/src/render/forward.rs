//! Forward pass: draws mesh entities with metallic-roughness shading — direct light from
//! the scene's lights, reflections and refractions from locally corrected probes (with
//! the hemisphere ambient where no probe reaches), emissive — into an HDR colour target
//! with a depth buffer, cleared to the ambient sky colour.
//!
//! Inputs: the view binding (group 0), the prepared draw list and its GPU scene (groups 1
//! and 2), the environment (group 3), and which draws to include. Output: the colour and
//! depth targets given. The same pass renders the camera view (counter-clockwise front
//! faces) and probe bakes (cube-face views are mirrored, so clockwise). Shader:
//! `shaders/forward.wgsl`. BRDF: glTF 2.0 spec, appendix B.

use super::gpu_scene::{vertex_layout, DrawItem, GpuScene, ViewBinding};
use super::target::color_attachment;
use super::target::texture_2d;
use crate::error::Result;
use crate::shaders;
use wgpu_profiler::GpuProfiler;

pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Where the pass draws.
pub struct ForwardTarget<'a> {
    pub color: &'a wgpu::TextureView,
    pub depth: &'a wgpu::TextureView,
}

pub struct ForwardPass {
    /// Back faces culled (the glTF default) / drawn (double-sided materials).
    pipeline_culled: wgpu::RenderPipeline,
    pipeline_double_sided: wgpu::RenderPipeline,
    label: &'static str,
}

impl ForwardPass {
    /// `front_face`: `Ccw` for camera views, `Cw` for mirrored views (cube faces).
    /// `fragment`: `fs_main` (shading) or `fs_transmittance` (the LC shadow bake).
    pub fn new(
        device: &wgpu::Device,
        scene: &GpuScene,
        environment: &wgpu::BindGroupLayout,
        front_face: wgpu::FrontFace,
        fragment: &str,
        label: &'static str,
    ) -> Result<Self> {
        let module = shaders::create_module(device, "forward.wgsl")?;
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &[
                Some(&scene.layouts.frame),
                Some(&scene.layouts.draw),
                Some(&scene.layouts.material),
                Some(environment),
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
                    front_face,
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
                    entry_point: Some(fragment),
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
        let (pipeline_culled, pipeline_double_sided) = shaders::validated(device, "forward.wgsl", "pipeline", || {
            (
                pipeline(Some(wgpu::Face::Back), "forward (culled)"),
                pipeline(None, "forward (double-sided)"),
            )
        })?;
        Ok(ForwardPass {
            pipeline_culled,
            pipeline_double_sided,
            label,
        })
    }

    /// Records the pass over the draws `select` accepts, after clearing the colour target
    /// to `clear` (RGBA). `profiler` adds GPU timestamps.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        profiler: Option<&GpuProfiler>,
        target: ForwardTarget<'_>,
        view: &ViewBinding,
        scene: &GpuScene,
        environment: &wgpu::BindGroup,
        draws: &[DrawItem],
        select: impl Fn(&DrawItem) -> bool,
        clear: [f32; 4],
    ) {
        let query = profiler.map(|p| p.begin_pass_query(self.label, encoder));
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(self.label),
                color_attachments: &[Some(color_attachment(
                    target.color,
                    wgpu::LoadOp::Clear(wgpu::Color {
                        r: clear[0] as f64,
                        g: clear[1] as f64,
                        b: clear[2] as f64,
                        a: clear[3] as f64,
                    }),
                ))],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: target.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: query.as_ref().and_then(|q| q.render_pass_timestamp_writes()),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &view.bind_group, &[]);
            pass.set_bind_group(3, environment, &[]);
            pass.push_debug_group("single-sided");
            pass.set_pipeline(&self.pipeline_culled);
            scene.record_draws(&mut pass, draws, |d| !d.double_sided && select(d));
            pass.pop_debug_group();
            pass.push_debug_group("double-sided");
            pass.set_pipeline(&self.pipeline_double_sided);
            scene.record_draws(&mut pass, draws, |d| d.double_sided && select(d));
            pass.pop_debug_group();
        }
        if let (Some(p), Some(q)) = (profiler, query) {
            p.end_query(encoder, q);
        }
    }
}

/// Colour (HDR) and depth textures of one size, recreated when the size changes.
pub struct FrameTargets {
    pub size: (u32, u32),
    pub hdr: wgpu::TextureView,
    pub depth: wgpu::TextureView,
}

impl FrameTargets {
    pub fn new(device: &wgpu::Device, size: (u32, u32), label: &str) -> Self {
        let make = |what: &str, format| {
            let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
            texture_2d(device, &format!("{label} {what}"), size, format, usage).create_view(&Default::default())
        };
        FrameTargets {
            size,
            hdr: make("hdr colour", HDR_FORMAT),
            depth: make("depth", DEPTH_FORMAT),
        }
    }

    pub fn target(&self) -> ForwardTarget<'_> {
        ForwardTarget {
            color: &self.hdr,
            depth: &self.depth,
        }
    }
}
