//! Forward pass: draws mesh entities with metallic-roughness shading — direct light from
//! the lights that reach each draw, reflections and refractions from its locally
//! corrected probes (with the hemisphere ambient where no probe reaches), the planar
//! reflection, emissive — into an HDR colour target with a depth buffer, cleared to the
//! ambient sky colour.
//!
//! Inputs: the view binding (group 0), the prepared draw list and its GPU scene (groups 1
//! and 2), the environment (group 3), the frame's shader features, and the draws its
//! view submits (`visibility.rs`). Output: the colour and depth targets given. Each draw is drawn by the
//! pipeline of its variant (`variant.rs`): the frame's features with its material's. The
//! pass owns one pipeline per variant, built on first use and cached, so a feature
//! switched back on costs no rebuild. With a depth prepass (the camera view), the draws
//! first lay down depth with a depth-only pipeline, and the shading pipelines then test
//! for equal depth without writing it: each pixel is shaded once, not once per surface
//! behind it (`@invariant` positions make both passes' depths identical). The same pass
//! renders the camera view (counter-clockwise front faces), the planar reflection and the
//! probe bakes (mirrored views, so clockwise). The camera view's pass may be multisampled
//! (`set_samples`, the `msaa` setting): its targets (`frame_targets.rs`) then hold several
//! samples per pixel, resolved into the HDR texture at the pass's end; its pipelines are
//! built for that count. Shader: `shaders/forward.wgsl`. BRDF: glTF 2.0 spec, appendix B.

use super::context::PassContext;
use super::gpu_scene::{vertex_layout, DrawItem, GpuScene, ViewBinding};
use super::probes::surface::SURFACE_TARGETS;
use super::target::{color_attachment, resolved_color_attachment};
use super::variant::{FrameVariant, VariantKey};
use super::visibility::ViewDraws;
use crate::error::Result;
use crate::shaders;
use std::collections::HashMap;
use web_time::Instant;

pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Where the pass draws, and the colour it clears to.
pub struct ForwardTarget<'a> {
    /// Multisampled when `resolve` is given (the pass's sample count), which it is
    /// resolved into at the pass's end.
    pub color: &'a wgpu::TextureView,
    pub resolve: Option<&'a wgpu::TextureView>,
    pub depth: &'a wgpu::TextureView,
    pub clear: [f32; 4],
    /// The targets after `color` of an entry that writes several (the surface bake's),
    /// cleared to `clear` too; single-sampled.
    pub more_colors: &'a [wgpu::TextureView],
    /// Whether the depth is kept after the pass (a bake reads it back: what its point
    /// saw); views discard it, which spares a tiled GPU writing it out.
    pub keep_depth: bool,
    /// Draws only into the top-left `(width, height)` texels (a planar view's rect);
    /// None: the whole target.
    pub viewport: Option<(u32, u32)>,
}

/// What the pass shades with: the view (group 0), the environment (group 3) and the
/// frame's shader features.
#[derive(Clone, Copy)]
pub struct ForwardView<'a> {
    pub view: &'a ViewBinding,
    pub environment: &'a wgpu::BindGroup,
    pub frame: FrameVariant,
}

/// The fragment entry point a pass shades with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shading {
    /// `fs_main`: the shaded surface.
    Lit,
    /// `fs_transmittance`: the boundary's transmittance (the LC shadow bake).
    Transmittance,
    /// `fs_surface`: what the surface is, into the surface bake's four targets
    /// (`probes/surface.rs`), for the relight.
    Surface,
}

impl Shading {
    fn fragment_entry(self) -> &'static str {
        match self {
            Shading::Lit => "fs_main",
            Shading::Transmittance => "fs_transmittance",
            Shading::Surface => "fs_surface",
        }
    }

    /// The formats of the colour targets the entry writes.
    fn target_formats(self) -> Vec<wgpu::TextureFormat> {
        match self {
            Shading::Lit | Shading::Transmittance => vec![HDR_FORMAT],
            Shading::Surface => SURFACE_TARGETS.iter().map(|t| t.format.wgpu()).collect(),
        }
    }
}

/// Pipelines built so far (by a pass, or summed over passes) and the time it took.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VariantStats {
    pub pipelines: usize,
    pub build_ms: f64,
}

pub struct ForwardPass {
    module: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    front_face: wgpu::FrontFace,
    shading: Shading,
    /// Each variant's pipeline with its readable name (the debug group it records under).
    pipelines: HashMap<VariantKey, (wgpu::RenderPipeline, String)>,
    /// Depth-only pipelines (culled, double-sided) that lay down the depth first, so the
    /// shading pipelines shade each pixel once; None: shade with a plain depth test.
    depth_prepass: Option<[wgpu::RenderPipeline; 2]>,
    /// Samples per pixel of its targets (1 but for a multisampled camera view).
    samples: u32,
    stats: VariantStats,
    label: &'static str,
}

impl ForwardPass {
    /// The pass's name in CPU and GPU timings (the HUD, `bench`, the `hud:` report).
    pub const NAME: &'static str = "forward";

    /// `front_face`: `Ccw` for camera views, `Cw` for mirrored views (cube faces, the
    /// planar reflection). `depth_prepass`: lay down depth before shading. Builds only the
    /// depth-only pipelines yet: [`ForwardPass::prepare_variants`] builds the shading ones.
    pub fn new(
        device: &wgpu::Device,
        scene: &GpuScene,
        environment: &wgpu::BindGroupLayout,
        front_face: wgpu::FrontFace,
        shading: Shading,
        depth_prepass: bool,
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
        let mut pass = ForwardPass {
            module,
            layout,
            front_face,
            shading,
            pipelines: HashMap::new(),
            depth_prepass: None,
            samples: 1,
            stats: VariantStats::default(),
            label,
        };
        if depth_prepass {
            pass.depth_prepass = Some(pass.depth_only_pipelines(device)?);
        }
        Ok(pass)
    }

    /// The depth prepass's pipelines (culled, double-sided) at the pass's sample count.
    fn depth_only_pipelines(&self, device: &wgpu::Device) -> Result<[wgpu::RenderPipeline; 2]> {
        let depth_only = |cull| {
            scene_pipeline(
                device,
                &self.module,
                &self.layout,
                PipelineShape {
                    label: "depth prepass",
                    front_face: self.front_face,
                    cull,
                    depth: LAY_DOWN_DEPTH,
                    fragment_entry: "fs_depth_only",
                    targets: self.shading.target_formats(),
                    constants: &[],
                    color_writes: wgpu::ColorWrites::empty(),
                    samples: self.samples,
                },
            )
        };
        shaders::validated(device, "forward.wgsl", "depth prepass", || {
            [depth_only(Some(wgpu::Face::Back)), depth_only(None)]
        })
    }

    /// Draws into targets of `samples` samples per pixel from now on: a change drops the
    /// built pipelines (the next frame's variants are built again at the new count).
    pub fn set_samples(&mut self, device: &wgpu::Device, samples: u32) -> Result<()> {
        if samples == self.samples {
            return Ok(());
        }
        self.samples = samples;
        self.pipelines.clear();
        if self.depth_prepass.is_some() {
            self.depth_prepass = Some(self.depth_only_pipelines(device)?);
        }
        Ok(())
    }

    /// The variant that draws `draw` in a frame of `frame` features.
    pub fn key(&self, frame: FrameVariant, draw: &DrawItem) -> VariantKey {
        match self.shading {
            Shading::Lit | Shading::Surface => VariantKey::new(frame, draw.material),
            Shading::Transmittance => VariantKey::transmittance(draw.material),
        }
    }

    /// Builds the pipelines of the variants that `draws` need in a `frame` and that this
    /// pass has not built yet; logs how long it took.
    pub fn prepare_variants<'a>(
        &mut self,
        device: &wgpu::Device,
        frame: FrameVariant,
        draws: impl IntoIterator<Item = &'a DrawItem>,
    ) -> Result<()> {
        let start = Instant::now();
        let mut built = 0;
        for draw in draws {
            let key = self.key(frame, draw);
            if !self.pipelines.contains_key(&key) {
                let pipeline = self.build(device, &key)?;
                self.pipelines.insert(key, pipeline);
                built += 1;
            }
        }
        if built > 0 {
            let ms = start.elapsed().as_secs_f64() * 1e3;
            self.stats.pipelines += built;
            self.stats.build_ms += ms;
            log::info!(
                "{}: built {built} shader variant(s) in {ms:.1} ms ({} in all)",
                self.label,
                self.pipelines.len()
            );
        }
        Ok(())
    }

    fn build(&self, device: &wgpu::Device, key: &VariantKey) -> Result<(wgpu::RenderPipeline, String)> {
        let constants = key.constants();
        let name = key.label();
        let label = format!("{} [{name}]", self.label);
        let shape = PipelineShape {
            label: &label,
            front_face: self.front_face,
            cull: (!key.double_sided()).then_some(wgpu::Face::Back),
            // After a depth prepass, shade only the fragments that laid down the depth.
            depth: if self.depth_prepass.is_some() {
                (false, wgpu::CompareFunction::Equal)
            } else {
                LAY_DOWN_DEPTH
            },
            fragment_entry: self.shading.fragment_entry(),
            targets: self.shading.target_formats(),
            constants: &constants,
            color_writes: wgpu::ColorWrites::ALL,
            samples: self.samples,
        };
        let pipeline = shaders::validated(device, "forward.wgsl", &label, || {
            scene_pipeline(device, &self.module, &self.layout, shape)
        })?;
        Ok((pipeline, name))
    }

    /// Pipelines this pass has built and how long they took.
    pub fn stats(&self) -> VariantStats {
        self.stats
    }

    /// Records the pass over the context's draws that `view_draws` submits, after clearing
    /// the target to its clear colour. Single-sided draws go first, then double-sided
    /// ones, each group by variant in the draws' order. Their pipelines must have been
    /// prepared for `shading.frame`. Returns how many variants it drew with.
    pub fn record(
        &self,
        ctx: &PassContext,
        encoder: &mut wgpu::CommandEncoder,
        target: ForwardTarget<'_>,
        shading: ForwardView<'_>,
        view_draws: &ViewDraws,
    ) -> usize {
        let (scene, frame, clear) = (ctx.scene, shading.frame, target.clear);
        let draws = view_draws.iter(ctx.draws);
        let mut variants = 0;
        let query = ctx.begin_query(self.label, encoder);
        let load = wgpu::LoadOp::Clear(wgpu::Color {
            r: clear[0] as f64,
            g: clear[1] as f64,
            b: clear[2] as f64,
            a: clear[3] as f64,
        });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(self.label),
                color_attachments: &std::iter::once(Some(match target.resolve {
                    Some(resolve) => resolved_color_attachment(target.color, resolve, load),
                    None => color_attachment(target.color, load),
                }))
                .chain(target.more_colors.iter().map(|view| Some(color_attachment(view, load))))
                .collect::<Vec<_>>(),
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: target.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: if target.keep_depth {
                            wgpu::StoreOp::Store
                        } else {
                            wgpu::StoreOp::Discard
                        },
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: query.as_ref().and_then(|q| q.render_pass_timestamp_writes()),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if let Some((width, height)) = target.viewport {
                pass.set_viewport(0.0, 0.0, width as f32, height as f32, 0.0, 1.0);
            }
            pass.set_bind_group(0, &shading.view.bind_group, &[]);
            pass.set_bind_group(3, shading.environment, &[]);
            if let Some(depth_only) = &self.depth_prepass {
                pass.push_debug_group("depth prepass");
                for (pipeline, double_sided) in depth_only.iter().zip([false, true]) {
                    pass.set_pipeline(pipeline);
                    let sided = draws
                        .clone()
                        .filter(|d| self.key(frame, d).double_sided() == double_sided);
                    scene.record_draws(&mut pass, sided);
                }
                pass.pop_debug_group();
            }
            for double_sided in [false, true] {
                let mut keys: Vec<VariantKey> = Vec::new();
                for d in draws.clone() {
                    let key = self.key(frame, d);
                    if key.double_sided() == double_sided && !keys.contains(&key) {
                        keys.push(key);
                    }
                }
                for key in keys {
                    let Some((pipeline, name)) = self.pipelines.get(&key) else {
                        log::error!("{}: variant {} was not prepared", self.label, key.label());
                        continue;
                    };
                    variants += 1;
                    pass.push_debug_group(name);
                    pass.set_pipeline(pipeline);
                    scene.record_draws(&mut pass, draws.clone().filter(|d| self.key(frame, d) == key));
                    pass.pop_debug_group();
                }
            }
        }
        ctx.end_query(encoder, query);
        variants
    }
}

/// Depth write and test of a pass without a prepass, and of the prepass itself.
const LAY_DOWN_DEPTH: (bool, wgpu::CompareFunction) = (true, wgpu::CompareFunction::Less);

/// What differs between the pipelines of a forward pass; the vertex stage, topology and
/// target format are the same for all.
struct PipelineShape<'a> {
    label: &'a str,
    front_face: wgpu::FrontFace,
    cull: Option<wgpu::Face>,
    /// Depth write, depth test.
    depth: (bool, wgpu::CompareFunction),
    fragment_entry: &'a str,
    /// The colour targets' formats.
    targets: Vec<wgpu::TextureFormat>,
    /// Pipeline-overridable constants (both stages).
    constants: &'a [(&'a str, f64)],
    color_writes: wgpu::ColorWrites,
    samples: u32,
}

/// A pipeline drawing scene meshes from `shaders/forward.wgsl` into the HDR target.
fn scene_pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    shape: PipelineShape<'_>,
) -> wgpu::RenderPipeline {
    let compilation_options = wgpu::PipelineCompilationOptions {
        constants: shape.constants,
        ..Default::default()
    };
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(shape.label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: compilation_options.clone(),
            buffers: &[Some(vertex_layout())],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: shape.front_face,
            cull_mode: shape.cull,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(shape.depth.0),
            depth_compare: Some(shape.depth.1),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: shape.samples,
            ..Default::default()
        },
        // A depth-only pipeline keeps the pass's colour target, masked: pipeline and pass
        // must agree on their attachments.
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(shape.fragment_entry),
            compilation_options,
            targets: &shape
                .targets
                .iter()
                .map(|format| {
                    Some(wgpu::ColorTargetState {
                        format: *format,
                        blend: None,
                        write_mask: shape.color_writes,
                    })
                })
                .collect::<Vec<_>>(),
        }),
        multiview_mask: None,
        cache: None,
    })
}
