//! Planar reflection pass: draws the scene mirrored about each chosen reflector's plane
//! into that reflector's layer of the planar target, whose alpha marks where something
//! was drawn; the forward pass shows each layer on its reflector's surface over the
//! local-cubemap reflection.
//!
//! Inputs: the frame's mirror views (`frame_inputs.rs`: which reflectors, their cropped
//! mirrored cameras, the draws each submits; chosen by `choice.rs`), the prepared draws,
//! the environment without the planar target. Output: [`PlanarView`], the target array
//! (`Rgba16Float`, one layer per view the budget allows) and the uniforms that map a
//! camera fragment into its reflector's layer, with each view's fade weight.
//!
//! One layer per view, rather than an atlas: the layers are the size of the whole view at
//! the largest reflector scale in the scene, allocated once, so nothing is reallocated or
//! repacked as reflectors move on screen; each view renders only the rect its mirror
//! covers (`mirror.rs`), so its cost follows its size on screen. Each mirrored camera has
//! an oblique near plane on its reflector's plane (Lengyel, "Oblique View Frustum Depth
//! Projection and Clipping", JGT 2005), so nothing behind the mirror leaks in; mirroring
//! flips the winding, so front faces are clockwise. What a view draws is
//! `reflections.planar`: dynamic entities only (default) or everything, with the frame's
//! shader features less the planar reflection itself (no mirror in a mirror). Shader:
//! `shaders/forward.wgsl`.

use super::choice::PlanarChoice;
use super::mirror::{Plane, ViewRect};
use crate::components::Mobility;
use crate::error::Result;
use crate::limits::MAX_PLANAR_VIEWS;
use crate::render::camera::CameraView;
use crate::render::context::PassContext;
use crate::render::environment::{Environment, EnvironmentInputs, PlanarView};
use crate::render::forward::{ForwardPass, ForwardTarget, ForwardView, Shading, DEPTH_FORMAT, HDR_FORMAT};
use crate::render::gpu_scene::{GpuScene, ViewBinding};
use crate::render::uniforms::{FrameUniforms, PlanarUniforms, PlanarViewUniforms};
use crate::render::variant::{FrameFeatures, FrameVariant};
use crate::render::visibility::ViewDraws;
use crate::settings::{PlanarMode, RenderSettings};
use glam::{UVec2, Vec3};

/// What step 3 of a frame mirrors: the views of the reflectors chosen for it, drawn with
/// the frame's shader features into layers of `layer_size` texels, for a camera view of
/// `view_size` pixels.
pub struct FrameMirrors<'a> {
    pub views: &'a [MirrorView],
    pub variant: FrameVariant,
    pub layer_size: UVec2,
    pub view_size: (u32, u32),
}

/// One reflector's view this frame, as the frame's inputs hand it to the pass.
pub struct MirrorView {
    pub reflector: hecs::Entity,
    /// Its layer of the planar target.
    pub layer: u32,
    /// How much of it shows over the probes' reflection (it fades in and out).
    pub weight: f32,
    /// The mirrored camera, its projection cropped to `rect`.
    pub camera: CameraView,
    /// The part of the reflector's scaled view grid it renders.
    pub rect: ViewRect,
    /// What it submits of the frame's draws.
    pub draws: ViewDraws,
}

/// The planar target: one colour layer per view, and one depth buffer the views share in
/// turn.
struct Target {
    /// Each layer's size in texels.
    size: UVec2,
    color: wgpu::Texture,
    layers: Vec<wgpu::TextureView>,
    depth: wgpu::TextureView,
}

pub struct PlanarReflectionPass {
    forward: ForwardPass,
    /// One camera binding per layer: the views are recorded before the frame is
    /// submitted, so each needs its own buffer.
    views: Vec<ViewBinding>,
    target: Option<Target>,
    uniforms: wgpu::Buffer,
    /// Which reflectors hold views, and their fades (state between frames).
    choice: PlanarChoice,
}

fn make_target(device: &wgpu::Device, size: UVec2, layers: u32) -> Target {
    let color = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("planar reflection"),
        size: wgpu::Extent3d {
            width: size.x,
            height: size.y,
            depth_or_array_layers: layers,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: HDR_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    let layer_views = (0..layers)
        .map(|layer| {
            color.create_view(&wgpu::TextureViewDescriptor {
                label: Some("planar reflection layer"),
                dimension: Some(wgpu::TextureViewDimension::D2),
                base_array_layer: layer,
                array_layer_count: Some(1),
                ..Default::default()
            })
        })
        .collect();
    let depth = crate::render::target::texture_2d(
        device,
        "planar reflection depth",
        (size.x, size.y),
        DEPTH_FORMAT,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
    );
    Target {
        size,
        color,
        layers: layer_views,
        depth: depth.create_view(&Default::default()),
    }
}

impl PlanarReflectionPass {
    /// The pass's name in CPU and GPU timings (the HUD, `bench`, the `hud:` report).
    pub const NAME: &'static str = "planar_reflection";

    pub fn new(device: &wgpu::Device, scene: &GpuScene, environment_layout: &wgpu::BindGroupLayout) -> Result<Self> {
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("planar uniforms"),
            size: std::mem::size_of::<PlanarUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut pass = PlanarReflectionPass {
            forward: ForwardPass::new(
                device,
                scene,
                environment_layout,
                wgpu::FrontFace::Cw,
                Shading::Lit,
                false,
                PlanarReflectionPass::NAME,
            )?,
            views: (0..MAX_PLANAR_VIEWS)
                .map(|_| ViewBinding::new(device, &scene.layouts, "mirrored view"))
                .collect(),
            target: None,
            uniforms,
            choice: PlanarChoice::default(),
        };
        pass.prepare(device, UVec2::ONE, 1);
        Ok(pass)
    }

    /// Sizes the target: `layers` layers of `size` texels each (before `record`).
    fn prepare(&mut self, device: &wgpu::Device, size: UVec2, layers: u32) {
        let layers = layers.max(1);
        if self
            .target
            .as_ref()
            .is_none_or(|t| t.size != size || t.layers.len() != layers as usize)
        {
            self.target = Some(make_target(device, size, layers));
        }
    }

    /// Which reflectors hold views and their fades, carried from frame to frame.
    pub(crate) fn choice_mut(&mut self) -> &mut PlanarChoice {
        &mut self.choice
    }

    /// What a mirrored view draws at all: not a mirror itself, not what
    /// `reflections.planar` leaves out.
    pub fn selects(settings: &RenderSettings) -> impl Fn(bool, Mobility) -> bool + Copy {
        let dynamic_only = settings.reflections.planar == PlanarMode::Dynamic;
        move |planar, mobility| !planar && (!dynamic_only || mobility == Mobility::Dynamic)
    }

    /// Whether a draw bounded by `bounds` reaches the camera's side of the mirror, as the
    /// camera at `camera_position` sees it (one wholly behind could never appear in it).
    pub fn in_front(plane: &Plane, camera_position: Vec3, bounds: &crate::bounds::Aabb) -> bool {
        let camera_side = plane.signed_distance(camera_position).signum();
        bounds
            .corners()
            .iter()
            .any(|c| plane.signed_distance(*c) * camera_side > 0.0)
    }

    /// Step 3 of a frame: records each of the frame's mirror views into its layer,
    /// drawing its draws (of [`Self::selects`], culled to its view) with the frame's
    /// features (less the planar reflection), lit by `lit_by` (which holds no planar
    /// view: no pass samples what it writes), and writes how the camera view's fragments
    /// find their texels. Returns the reflection for the forward pass and how many
    /// variants it drew with; without views, none, and nothing is bound or drawn.
    pub fn record(
        &mut self,
        ctx: &PassContext,
        encoder: &mut wgpu::CommandEncoder,
        environment: &mut Environment,
        lit_by: EnvironmentInputs,
        mirrors: FrameMirrors<'_>,
    ) -> Result<(Option<PlanarView>, usize)> {
        if mirrors.views.is_empty() {
            return Ok((None, 0));
        }
        let (device, queue, settings) = (ctx.device, ctx.queue, ctx.settings);
        self.prepare(device, mirrors.layer_size, settings.reflections.planar_views);
        let environment = environment.bind_group(device, lit_by);
        let (frame, view_size) = (Self::frame_variant(mirrors.variant), mirrors.view_size);
        let mirrors = mirrors.views;
        self.forward
            .prepare_variants(device, frame, mirrors.iter().flat_map(|m| m.draws.iter(ctx.draws)))?;
        let target = self.target.as_ref().expect("created in new");
        let mut uniforms = PlanarUniforms::default();
        let mut variants = 0;
        for mirror in mirrors {
            let layer = mirror.layer as usize;
            let (Some(binding), Some(color)) = (self.views.get(layer), target.layers.get(layer)) else {
                log::error!(
                    "planar view in layer {layer}: the target has {} layers",
                    target.layers.len()
                );
                continue;
            };
            let camera = &mirror.camera;
            binding.write(
                queue,
                &FrameUniforms::new(camera.view_proj(), camera.position, settings, ctx.lights),
            );
            let (scale, offset) = mirror.rect.lookup(view_size, target.size);
            uniforms.views[layer] = PlanarViewUniforms {
                screen_to_uv_scale: scale.into(),
                screen_to_uv_offset: offset.into(),
                weight: mirror.weight,
                _pad: [0.0; 3],
            };
            variants += self.forward.record(
                ctx,
                encoder,
                ForwardTarget {
                    color,
                    resolve: None,
                    depth: &target.depth,
                    clear: [0.0; 4],
                    more_colors: &[],
                    keep_depth: false,
                    viewport: Some((mirror.rect.size.x, mirror.rect.size.y)),
                },
                ForwardView {
                    view: binding,
                    environment,
                    frame,
                },
                &mirror.draws,
            );
        }
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
        let reflection = PlanarView {
            color: target.color.clone(),
            uniforms: self.uniforms.clone(),
        };
        Ok((Some(reflection), variants))
    }

    /// The mirrored view's features: the frame's, without the reflection it is drawing.
    pub fn frame_variant(mut frame: FrameVariant) -> FrameVariant {
        frame.features.remove(FrameFeatures::PLANAR_REFLECTION);
        frame
    }

    /// The pass's pipelines.
    pub fn forward(&self) -> &ForwardPass {
        &self.forward
    }

    pub fn forward_mut(&mut self) -> &mut ForwardPass {
        &mut self.forward
    }
}
