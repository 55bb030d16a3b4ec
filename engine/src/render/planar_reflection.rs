//! Planar reflection: draws the scene mirrored about a reflector's plane into a reflection
//! target whose alpha marks where something was drawn; the forward pass shows it on the
//! reflector's surface over the local-cubemap reflection.
//!
//! Inputs: the camera, the reflector (plane through its position, normal its +Y axis), the
//! prepared draws, the environment without the planar target. Output: the reflection
//! target (`Rgba16Float`, `resolution_scale` times the view) and its uniforms. The
//! mirrored camera has an oblique near plane on the reflector's plane (Lengyel, "Oblique
//! View Frustum Depth Projection and Clipping", JGT 2005), so nothing behind the mirror
//! leaks in; mirroring flips the winding, so front faces are clockwise. Entities wholly on
//! the far side of the plane are culled. What it draws is `reflections.planar`: dynamic
//! entities only (default) or everything, with the frame's shader features less the
//! planar reflection itself. Shader: `shaders/forward.wgsl`.

use super::context::PassContext;
use super::forward::{ForwardPass, ForwardTarget, ForwardView, Shading, DEPTH_FORMAT, HDR_FORMAT};
use super::gpu_scene::{GpuScene, ViewBinding};
use super::target::texture_2d;
use super::uniforms::{FrameUniforms, PlanarUniforms};
use super::variant::{FrameFeatures, FrameVariant};
use super::visibility::ViewDraws;
use super::CameraView;
use crate::components::Mobility;
use crate::error::Result;
use crate::settings::{PlanarMode, RenderSettings};
use glam::{Mat4, Vec3, Vec4};

/// A reflector's plane in world space: points `p` with `normal·p = offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub normal: Vec3,
    pub offset: f32,
}

impl Plane {
    pub fn from_point_normal(point: Vec3, normal: Vec3) -> Self {
        let normal = normal.normalize();
        Plane {
            normal,
            offset: normal.dot(point),
        }
    }

    pub fn signed_distance(&self, p: Vec3) -> f32 {
        self.normal.dot(p) - self.offset
    }

    /// The reflection about this plane, as an affine matrix.
    pub fn reflection(&self) -> Mat4 {
        let n = self.normal;
        let d = self.offset;
        Mat4::from_cols(
            Vec4::new(1.0 - 2.0 * n.x * n.x, -2.0 * n.y * n.x, -2.0 * n.z * n.x, 0.0),
            Vec4::new(-2.0 * n.x * n.y, 1.0 - 2.0 * n.y * n.y, -2.0 * n.z * n.y, 0.0),
            Vec4::new(-2.0 * n.x * n.z, -2.0 * n.y * n.z, 1.0 - 2.0 * n.z * n.z, 0.0),
            Vec4::new(2.0 * d * n.x, 2.0 * d * n.y, 2.0 * d * n.z, 1.0),
        )
    }
}

/// The mirrored view of `camera` about `plane`, its projection made oblique so the near
/// plane is the reflector's plane (clip z >= 0 exactly on the reflected side).
pub fn mirrored_view(camera: &CameraView, plane: &Plane) -> CameraView {
    let view = camera.view * plane.reflection();
    // The plane in mirrored view space, oriented so the camera's side of the mirror
    // (which the mirrored camera looks through) is positive... i.e. the visible side.
    let world_plane = Vec4::new(plane.normal.x, plane.normal.y, plane.normal.z, -plane.offset);
    let side = if plane.signed_distance(camera.position) >= 0.0 {
        1.0
    } else {
        -1.0
    };
    let c = view.inverse().transpose() * (world_plane * side);
    // Lengyel for depth in [0, 1]: replace the z row with the clip plane scaled so the far
    // plane still passes through the frustum corner opposite the near plane.
    let proj = camera.proj;
    let q = proj.inverse() * Vec4::new(c.x.signum(), c.y.signum(), 1.0, 1.0);
    let row3 = c * (proj.row(3).dot(q) / c.dot(q));
    let mut rows = [proj.row(0), proj.row(1), row3, proj.row(3)];
    if !rows[2].is_finite() {
        rows[2] = proj.row(2);
    }
    let oblique = Mat4::from_cols(rows[0], rows[1], rows[2], rows[3]).transpose();
    CameraView {
        view,
        proj: oblique,
        position: plane.reflection().transform_point3(camera.position),
    }
}

struct Target {
    size: (u32, u32),
    color: wgpu::Texture,
    color_view: wgpu::TextureView,
    depth: wgpu::TextureView,
}

/// What the planar pass hands over to the forward pass: handles to the reflection
/// target and its uniforms (the camera view's size it maps fragments with).
#[derive(Clone, PartialEq)]
pub struct PlanarView {
    pub color: wgpu::Texture,
    pub uniforms: wgpu::Buffer,
}

pub struct PlanarReflectionPass {
    forward: ForwardPass,
    view: ViewBinding,
    target: Option<Target>,
    /// The camera view's size, from the last `prepare` (the shader maps fragments of the
    /// camera view into the reflection with it).
    view_size: (u32, u32),
    uniforms: wgpu::Buffer,
}

fn make_target(device: &wgpu::Device, size: (u32, u32)) -> Target {
    let color = texture_2d(
        device,
        "planar reflection",
        size,
        HDR_FORMAT,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
    );
    let depth = texture_2d(
        device,
        "planar reflection depth",
        size,
        DEPTH_FORMAT,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
    );
    Target {
        size,
        color_view: color.create_view(&Default::default()),
        color,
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
            view: ViewBinding::new(device, &scene.layouts, "mirrored view"),
            target: None,
            view_size: (1, 1),
            uniforms,
        };
        pass.ensure_target(device, (1, 1));
        Ok(pass)
    }

    fn ensure_target(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        if self.target.as_ref().is_none_or(|t| t.size != size) {
            self.target = Some(make_target(device, size));
        }
    }

    /// Sizes the target for a `view_size` view at `scale` (before `record`).
    pub fn prepare(&mut self, device: &wgpu::Device, view_size: (u32, u32), scale: f32) {
        self.view_size = view_size;
        let size = (
            ((view_size.0 as f32 * scale).round() as u32).max(1),
            ((view_size.1 as f32 * scale).round() as u32).max(1),
        );
        self.ensure_target(device, size);
    }

    /// What the mirrored view draws at all: not the mirror itself, not what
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

    /// Records `mirrored`, the mirrored view of the camera about `plane`, drawing
    /// `view_draws` (of [`Self::selects`], culled to that view) with the `frame` features
    /// (less the planar reflection). The caller binds `environment` without the planar
    /// target. Returns the reflection for the forward pass and how many variants it drew
    /// with.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &mut self,
        ctx: &PassContext,
        encoder: &mut wgpu::CommandEncoder,
        environment: &wgpu::BindGroup,
        frame: FrameVariant,
        mirrored: &CameraView,
        view_draws: &ViewDraws,
    ) -> Result<(PlanarView, usize)> {
        let (device, queue, settings) = (ctx.device, ctx.queue, ctx.settings);
        let view_size = self.view_size;
        let uniforms = FrameUniforms::new(mirrored.view_proj(), mirrored.position, settings, ctx.lights);
        self.view.write(queue, &uniforms);
        queue.write_buffer(
            &self.uniforms,
            0,
            bytemuck::bytes_of(&PlanarUniforms {
                inv_view_size: [1.0 / view_size.0 as f32, 1.0 / view_size.1 as f32],
                _pad: [0.0; 2],
            }),
        );
        let frame = Self::frame_variant(frame);
        self.forward
            .prepare_variants(device, frame, view_draws.iter(ctx.draws))?;
        let target = self.target.as_ref().expect("created in new");
        let variants = self.forward.record(
            ctx,
            encoder,
            ForwardTarget {
                color: &target.color_view,
                resolve: None,
                depth: &target.depth,
                clear: [0.0; 4],
                more_colors: &[],
                keep_depth: false,
            },
            ForwardView {
                view: &self.view,
                environment,
                frame,
            },
            view_draws,
        );
        let reflection = PlanarView {
            color: target.color.clone(),
            uniforms: self.uniforms.clone(),
        };
        Ok((reflection, variants))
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
