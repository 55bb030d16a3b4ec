//! Probe bake: renders the static scene into the six faces of a cube from the probe's
//! bake position C, then hands the cube to the prefilter pass, which writes the probe's
//! radiance mips into its atlas slot. Before that it renders the transmittance of the
//! room's boundary (static `Boundary` entities) from C into the slot's transmittance cube
//! and blurs its mip chain: LC shadows at run time, and the shadows of the bake's own
//! direct light. Runs on request only (load without a current bake,
//! the editor, `game bake`), never per frame.
//!
//! Inputs: the draws prepared with this probe alone as their probe (only `Static` ones
//! not hidden from this probe are drawn), the lights, the probe. Output: the probe's atlas slot. Faces follow WebGPU's cube
//! convention (+X, -X, +Y, -Y, +Z, -Z; see `shaders/common/cube.wgsl`); seen from inside,
//! a face is a mirror image of an ordinary camera view, so the faces are drawn with
//! clockwise front faces. Shaders: `shaders/forward.wgsl` (`fs_transmittance`, then
//! `fs_main` in its variant with LC shadows and local correction only, shadowed through
//! this probe's transmittance: the bake shows direct light, LC-shadowed, and ambient)
//! and `shaders/prefilter.wgsl`.

use super::context::PassContext;
use super::environment::Environment;
use super::forward::{ForwardPass, ForwardTarget, ForwardView, Shading, VariantStats, DEPTH_FORMAT};
use super::gpu_scene::{DrawItem, GpuScene, ViewBinding};
use super::prefilter::PrefilterPass;
use super::probes::{ProbeAtlas, RADIANCE_FORMAT};
use super::target::texture_2d;
use super::uniforms::{FrameUniforms, GpuProbe, ProbeUniforms};
use super::variant::{FrameFeatures, FrameVariant};
use crate::components::{Mobility, ReflectionProbe, ShadowRole};
use crate::error::Result;
use glam::{Mat4, Vec3, Vec4};

/// (right, up, forward) of each face's camera: the direction through face texel (s, t)
/// in [-1, 1]^2 (t down) is forward + s * right - t * up. Same table as
/// `cube_face_direction` in `shaders/common/cube.wgsl`.
pub const FACE_BASES: [(Vec3, Vec3, Vec3); 6] = [
    (Vec3::NEG_Z, Vec3::Y, Vec3::X),
    (Vec3::Z, Vec3::Y, Vec3::NEG_X),
    (Vec3::X, Vec3::NEG_Z, Vec3::Y),
    (Vec3::X, Vec3::Z, Vec3::NEG_Y),
    (Vec3::X, Vec3::Y, Vec3::Z),
    (Vec3::NEG_X, Vec3::Y, Vec3::NEG_Z),
];

/// World → view matrix of face `face` seen from `c` (view space looks down -Z).
pub fn face_view(face: usize, c: Vec3) -> Mat4 {
    let (right, up, forward) = FACE_BASES[face];
    let back = -forward;
    Mat4::from_cols(
        Vec4::new(right.x, up.x, back.x, 0.0),
        Vec4::new(right.y, up.y, back.y, 0.0),
        Vec4::new(right.z, up.z, back.z, 0.0),
        Vec4::new(-right.dot(c), -up.dot(c), -back.dot(c), 1.0),
    )
}

/// Near and far planes of the face cameras.
const FACE_NEAR: f32 = 0.02;
const FACE_FAR: f32 = 500.0;

struct Scratch {
    size: u32,
    cube: wgpu::Texture,
    depth: wgpu::TextureView,
}

pub struct ProbeBakePass {
    forward: ForwardPass,
    bake_probe_uniforms: wgpu::Buffer,
    transmittance: ForwardPass,
    faces: Vec<ViewBinding>,
    prefilter: PrefilterPass,
    scratch: Option<Scratch>,
}

impl ProbeBakePass {
    pub fn new(device: &wgpu::Device, scene: &GpuScene, environment: &Environment) -> Result<Self> {
        Ok(ProbeBakePass {
            bake_probe_uniforms: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("bake probe uniforms"),
                size: std::mem::size_of::<ProbeUniforms>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            forward: ForwardPass::new(
                device,
                scene,
                &environment.layout,
                wgpu::FrontFace::Cw,
                Shading::Lit,
                false,
                "probe bake",
            )?,
            transmittance: ForwardPass::new(
                device,
                scene,
                &environment.layout,
                wgpu::FrontFace::Cw,
                Shading::Transmittance,
                false,
                "transmittance bake",
            )?,
            faces: (0..6)
                .map(|f| ViewBinding::new(device, &scene.layouts, &format!("probe face {f}")))
                .collect(),
            prefilter: PrefilterPass::new(device)?,
            scratch: None,
        })
    }

    fn scratch(&mut self, device: &wgpu::Device, size: u32) -> &Scratch {
        if self.scratch.as_ref().is_none_or(|s| s.size != size) {
            let mips = super::probes::full_chain(size);
            let cube = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("probe bake cube"),
                size: wgpu::Extent3d {
                    width: size,
                    height: size,
                    depth_or_array_layers: 6,
                },
                mip_level_count: mips,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: RADIANCE_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::STORAGE_BINDING,
                view_formats: &[],
            });
            let depth = texture_2d(
                device,
                "probe bake depth",
                (size, size),
                DEPTH_FORMAT,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
            .create_view(&Default::default());
            self.scratch = Some(Scratch { size, cube, depth });
        }
        self.scratch.as_ref().expect("just created")
    }

    /// The radiance bake's shader features: LC shadows through the probe's own
    /// transmittance, always locally corrected; no reflections (its radiance is what is
    /// being baked), no shadow maps, never a debug view.
    pub const RADIANCE_FRAME: FrameVariant = FrameVariant {
        features: FrameFeatures::LC_SHADOWS.union(FrameFeatures::LOCAL_CORRECTION),
        pcf_radius: 0,
        debug_view: crate::settings::DebugView::None,
    };

    /// Pipelines built by the bake's two passes.
    pub fn stats(&self) -> [VariantStats; 2] {
        [self.transmittance.stats(), self.forward.stats()]
    }

    /// One step of the bake of `probe` into atlas slot `slot` (`step` in `0..BAKE_STEPS`),
    /// submitted on its own, so a caller can spread a bake over frames (the editor's
    /// re-bake keeps the UI live). First the boundary's transmittance: steps 0-5 draw its
    /// faces, 6 blurs its chain; then the radiance, whose direct light is shadowed
    /// through that transmittance (exactly right for the boundary's own surfaces, which
    /// the radiance cube mostly shows): 7-12 draw its faces, 13 prefilters them into the
    /// atlas. Steps must run in order. `draws` were prepared with this probe as every
    /// draw's only probe.
    pub fn bake_step(
        &mut self,
        ctx: &PassContext,
        atlas: &ProbeAtlas,
        environment: &Environment,
        probe: &ReflectionProbe,
        slot: u32,
        step: u32,
    ) -> Result<()> {
        let (device, queue, draws, settings) = (ctx.device, ctx.queue, ctx.draws, ctx.settings);
        let c = probe.bake_position;
        let proj = glam::camera::rh::proj::directx::perspective(std::f32::consts::FRAC_PI_2, 1.0, FACE_NEAR, FACE_FAR);
        for (face, view) in self.faces.iter().enumerate() {
            view.write(
                queue,
                &FrameUniforms::new(proj * face_view(face, c), c, settings, ctx.lights),
            );
        }
        // The probes the bake sees: this one only, in its slot, applying everywhere, so
        // every baked surface is shadowed through its transmittance.
        let only_this = GpuProbe::new(probe, atlas.transmittance_mips()).everywhere();
        queue.write_buffer(
            &self.bake_probe_uniforms,
            0,
            bytemuck::bytes_of(&ProbeUniforms::new([(slot, only_this)])),
        );
        let bake_environment = environment.bake_bind_group(device, atlas, &self.bake_probe_uniforms);

        let visible = |d: &DrawItem| d.mobility == Mobility::Static && !probe.hidden.contains(&d.entity);
        // Transmittance: the boundary seen from C (interior objects are left to the
        // shadow maps); where no surface is seen, the clear value 1: light passes.
        let boundary = |d: &DrawItem| visible(d) && d.shadow_role == ShadowRole::Boundary;
        let transmittance_frame = FrameVariant::default();
        if step < 6 {
            self.transmittance
                .prepare_variants(device, transmittance_frame, draws, boundary)?;
        } else if (7..13).contains(&step) {
            self.forward
                .prepare_variants(device, Self::RADIANCE_FRAME, draws, visible)?;
        }

        let size = probe.resolution;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("probe bake"),
        });
        let scratch = self.scratch(device, size);
        let (cube, depth) = (scratch.cube.clone(), scratch.depth.clone());
        let faces = CubeFaces {
            ctx,
            views: &self.faces,
            depth: &depth,
        };
        let sky = Vec3::from(settings.ambient.sky) * settings.ambient.intensity;
        match step {
            0..6 => faces.record(
                &mut encoder,
                step as usize,
                &self.transmittance,
                (transmittance_frame, environment.empty()),
                FaceTarget {
                    texture: &atlas.transmittance,
                    slot,
                    clear: [1.0; 4],
                },
                boundary,
            ),
            6 => self
                .prefilter
                .record_blur(device, queue, &mut encoder, &atlas.transmittance, slot),
            // Radiance of the static scene seen from C, then its prefiltered mips.
            7..13 => faces.record(
                &mut encoder,
                step as usize - 7,
                &self.forward,
                (Self::RADIANCE_FRAME, &bake_environment),
                FaceTarget {
                    texture: &cube,
                    slot: 0,
                    clear: sky.extend(1.0).into(),
                },
                visible,
            ),
            13 => self
                .prefilter
                .record_radiance(device, queue, &mut encoder, &cube, atlas, slot),
            _ => return Ok(()),
        }
        queue.submit([encoder.finish()]);
        Ok(())
    }
}

/// Steps of a bake (see [`ProbeBakePass::bake_step`]).
pub const BAKE_STEPS: u32 = 14;

/// What every face draw of a bake shares: the pass context, the six face views, the
/// depth buffer.
struct CubeFaces<'a> {
    ctx: &'a PassContext<'a>,
    views: &'a [ViewBinding],
    depth: &'a wgpu::TextureView,
}

/// Mip 0 of cube `slot` of `texture`, cleared to `clear`.
struct FaceTarget<'a> {
    texture: &'a wgpu::Texture,
    slot: u32,
    clear: [f32; 4],
}

impl CubeFaces<'_> {
    /// Records `pass` (in its frame variant, with its environment) into face `face` of
    /// `target`.
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        face: usize,
        pass: &ForwardPass,
        (frame, environment): (FrameVariant, &wgpu::BindGroup),
        target: FaceTarget<'_>,
        select: impl Fn(&DrawItem) -> bool,
    ) {
        let color = ProbeAtlas::face_view(target.texture, target.slot, face as u32, 0);
        pass.record(
            self.ctx,
            encoder,
            ForwardTarget {
                color: &color,
                depth: self.depth,
                clear: target.clear,
            },
            ForwardView {
                view: &self.views[face],
                environment,
                frame,
            },
            &select,
        );
    }
}
