//! Probe relight: the radiance of a probe from its surface bake (`surface.rs`) and its
//! transmittance, under the lights and ambient of now, without drawing the scene. One
//! compute dispatch shades every base-level texel of the six faces with the frame's own
//! shading function (`shade_surface` in `shaders/common/shading.wgsl`, in the variant
//! the forward bake draws with: LC shadows through the probe's transmittance, locally
//! corrected, nothing else) into the bake's 16-bit scratch cube; the bake pass then
//! prefilters and stores it as after drawing the faces (`bake_pass.rs`). The radiance
//! bake is this pass run on a fresh surface bake; a light edit runs it alone.
//!
//! Inputs: the atlas (the probe's surface bake and transmittance), the probe, the lights
//! and settings (ambient). Output: level 0 of the scratch cube. Shader: `relight.wgsl`.

use super::atlas::{ProbeAtlas, SCRATCH_FORMAT};
use super::inputs::{face_uniforms, RADIANCE_FRAME};
use super::surface::SURFACE_TARGETS;
use crate::components::ReflectionProbe;
use crate::error::Result;
use crate::render::bindings;
use crate::render::context::PassContext;
use crate::render::gpu_scene::{SceneLayouts, ViewBinding};
use crate::render::uniforms::DrawUniforms;
use crate::render::variant::{MaterialFeatures, VariantKey};
use crate::shaders;
use bytemuck::Zeroable;

/// Texels per workgroup edge (`@workgroup_size(8, 8, 1)` in the shader).
const WORKGROUP: u32 = 8;

/// The one draw a relight shades as: the bake's probe alone, at full weight (its
/// `everywhere` uniforms), every light in its mask. A light that cannot reach a texel
/// adds nothing there (`sample_light` is zero past its range), as in the forward bake,
/// whose per-draw masks only skip such lights.
pub fn relight_draw(slot: u32, lights: usize) -> DrawUniforms {
    let mut draw = DrawUniforms::zeroed();
    draw.probe_count = 1;
    draw.probe_slots[0] = slot;
    draw.light_mask = if lights >= 32 { u32::MAX } else { (1u32 << lights) - 1 };
    draw
}

pub struct RelightPass {
    pipeline: wgpu::ComputePipeline,
    surface_layout: wgpu::BindGroupLayout,
    view: ViewBinding,
    draw_buffer: wgpu::Buffer,
    draw_group: wgpu::BindGroup,
}

impl RelightPass {
    /// `variant`: the relight's shader features, [`RADIANCE_FRAME`] but for the tests that
    /// show a relight in another variant is caught ([`RelightPass::with_frame`]).
    pub fn new(device: &wgpu::Device, layouts: &SceneLayouts, environment: &wgpu::BindGroupLayout) -> Result<Self> {
        Self::with_frame(device, layouts, environment, RADIANCE_FRAME)
    }

    pub fn with_frame(
        device: &wgpu::Device,
        layouts: &SceneLayouts,
        environment: &wgpu::BindGroupLayout,
        frame: crate::render::variant::FrameVariant,
    ) -> Result<Self> {
        let module = shaders::create_module(device, "probes/relight.wgsl")?;
        let compute = wgpu::ShaderStages::COMPUTE;
        let mut entries: Vec<wgpu::BindGroupLayoutEntry> = (0..SURFACE_TARGETS.len() as u32)
            .map(|i| {
                bindings::entry(
                    i,
                    compute,
                    bindings::texture(wgpu::TextureViewDimension::D2Array, false),
                )
            })
            .collect();
        entries.push(bindings::entry(
            SURFACE_TARGETS.len() as u32,
            compute,
            wgpu::BindingType::StorageTexture {
                access: wgpu::StorageTextureAccess::WriteOnly,
                format: SCRATCH_FORMAT,
                view_dimension: wgpu::TextureViewDimension::D2Array,
            },
        ));
        let surface_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("relight surface layout"),
            entries: &entries,
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("relight pipeline layout"),
            bind_group_layouts: &[
                Some(&layouts.frame),
                Some(&layouts.draw),
                Some(&surface_layout),
                Some(environment),
            ],
            immediate_size: 0,
        });
        // The bake's frame features; no material feature changes what a relight reads (the
        // surface bake holds the textures' values, and refraction is not baked).
        let constants = VariantKey::new(frame, MaterialFeatures::empty()).constants();
        let pipeline = shaders::validated(device, "probes/relight.wgsl", "pipeline", || {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("probe relight"),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some("cs_relight"),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                },
                cache: None,
            })
        })?;
        let draw_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("relight draw"),
            size: std::mem::size_of::<DrawUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let draw_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("relight draw"),
            layout: &layouts.draw,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &draw_buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(std::mem::size_of::<DrawUniforms>() as u64),
                }),
            }],
        });
        Ok(RelightPass {
            pipeline,
            surface_layout,
            view: ViewBinding::new(device, layouts, "relight view"),
            draw_buffer,
            draw_group,
        })
    }

    /// Records the relight of `probe` in atlas slot `slot` under `ctx.lights` and
    /// `ctx.settings`' ambient into level 0 of `target` (the scratch cube).
    /// `environment`: the atlas bound with the bake's probe uniforms (the probe alone,
    /// everywhere).
    pub fn record(
        &self,
        ctx: &PassContext,
        encoder: &mut wgpu::CommandEncoder,
        (atlas, environment): (&ProbeAtlas, &wgpu::BindGroup),
        (probe, slot): (&ReflectionProbe, u32),
        target: &wgpu::Texture,
    ) {
        let (device, queue, settings, lights) = (ctx.device, ctx.queue, ctx.settings, ctx.lights);
        // Face 0's uniforms: the relight reads their C, lights and ambient, which every
        // face shares, and not their projection.
        let [uniforms, ..] = face_uniforms(probe, settings, lights);
        self.view.write(queue, &uniforms);
        queue.write_buffer(
            &self.draw_buffer,
            0,
            bytemuck::bytes_of(&relight_draw(slot, lights.len())),
        );
        let surfaces = atlas.surface.slot_views(slot);
        let output = target.create_view(&wgpu::TextureViewDescriptor {
            label: Some("relight target"),
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            base_mip_level: 0,
            mip_level_count: Some(1),
            ..Default::default()
        });
        let mut entries: Vec<wgpu::BindGroupEntry> = surfaces
            .iter()
            .enumerate()
            .map(|(i, view)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: wgpu::BindingResource::TextureView(view),
            })
            .collect();
        entries.push(wgpu::BindGroupEntry {
            binding: SURFACE_TARGETS.len() as u32,
            resource: wgpu::BindingResource::TextureView(&output),
        });
        let surface_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("relight surface"),
            layout: &self.surface_layout,
            entries: &entries,
        });
        let size = probe.resolution;
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("probe relight"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.view.bind_group, &[]);
        pass.set_bind_group(1, &self.draw_group, &[0]);
        pass.set_bind_group(2, &surface_group, &[]);
        pass.set_bind_group(3, environment, &[]);
        let groups = size.div_ceil(WORKGROUP);
        pass.dispatch_workgroups(groups, groups, 6);
    }
}
