//! Probe bake: renders the static scene into the six faces of a cube from the probe's
//! bake position C, then hands the cube to the prefilter pass, which filters the probe's
//! radiance mips into a 16-bit scratch cube, stored into the atlas slot in the atlas's
//! format (`probe_store.rs`). Before that it renders the transmittance of the room's
//! boundary (static `Boundary` entities) from C into another scratch cube, blurs its mip
//! chain and stores it into the slot's transmittance cube: LC shadows at run time, and
//! the shadows of the bake's own direct light. Runs on request only (load without a
//! current bake, the editor, `game bake`), never per frame.
//!
//! Inputs: the draws prepared with this probe alone as their probe (only `Static` ones
//! not hidden from this probe are drawn, each face culling them to its frustum), the
//! lights, the probe. Output: the probe's atlas slot. Faces follow WebGPU's cube
//! convention (+X, -X, +Y, -Y, +Z, -Z; see `shaders/common/cube.wgsl`); seen from inside,
//! a face is a mirror image of an ordinary camera view, so the faces are drawn with
//! clockwise front faces. Shaders: `shaders/forward.wgsl` (`fs_transmittance`, then
//! `fs_main` in its variant with LC shadows and local correction only, shadowed through
//! this probe's transmittance: the bake shows direct light, LC-shadowed, and ambient),
//! `shaders/prefilter.wgsl` and `shaders/probe_store.wgsl`.

use super::context::PassContext;
use super::environment::{Environment, EnvironmentInputs};
use super::forward::{ForwardPass, ForwardTarget, ForwardView, Shading, VariantStats, DEPTH_FORMAT};
use super::gpu_scene::{DrawItem, GpuScene, ViewBinding};
use super::prefilter::PrefilterPass;
use super::probe_store::{store_bc6h, AtlasSlot, ProbeStorePass};
use super::probes::{ProbeAtlas, ProbeBindings, SCRATCH_FORMAT};
use super::target::PendingRead;
use super::uniforms::{FrameUniforms, GpuLight, GpuProbe, ProbeUniforms};
use super::variant::{FrameFeatures, FrameVariant};
use super::visibility::ViewDraws;
use crate::bounds::Frustum;
use crate::components::{Mobility, ReflectionProbe, ShadowRole};
use crate::cube_file::TexelFormat;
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
pub const FACE_NEAR: f32 = 0.02;
pub const FACE_FAR: f32 = 500.0;

struct Scratch {
    size: u32,
    mips: u32,
    /// The radiance faces as drawn, with their plain-blur chain (the prefilter's source).
    cube: wgpu::Texture,
    /// The boundary's transmittance faces and their blur chain, before the atlas stores
    /// them.
    transmittance: wgpu::Texture,
    /// The prefiltered radiance levels, before the atlas stores them.
    radiance: wgpu::Texture,
    /// One depth layer per face drawn: transmittance faces 0-5, radiance faces 6-11. Kept
    /// to the end of the bake, when they are read back as what the bake point saw.
    depths: wgpu::Texture,
}

/// Depth layers of a bake: six transmittance faces, then six radiance faces.
pub const DEPTH_LAYERS: u32 = 12;

pub struct ProbeBakePass {
    forward: ForwardPass,
    bake_probe_uniforms: wgpu::Buffer,
    transmittance: ForwardPass,
    faces: Vec<ViewBinding>,
    prefilter: PrefilterPass,
    store: ProbeStorePass,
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
            store: ProbeStorePass::new(device)?,
            scratch: None,
        })
    }

    fn scratch(&mut self, device: &wgpu::Device, size: u32, mips: u32) -> &Scratch {
        if self.scratch.as_ref().is_none_or(|s| s.size != size || s.mips != mips) {
            let cube_of = |label, levels| {
                device.create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: size,
                        height: size,
                        depth_or_array_layers: 6,
                    },
                    mip_level_count: levels,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: SCRATCH_FORMAT,
                    // COPY_SRC: a 16-bit atlas takes the filtered levels by a copy.
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                        | wgpu::TextureUsages::TEXTURE_BINDING
                        | wgpu::TextureUsages::STORAGE_BINDING
                        | wgpu::TextureUsages::COPY_SRC,
                    view_formats: &[],
                })
            };
            let chain = super::probes::full_chain(size);
            let cube = cube_of("probe bake cube", chain);
            let transmittance = cube_of("probe bake transmittance", chain);
            let radiance = cube_of("probe bake radiance", mips);
            let depths = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("probe bake depths"),
                size: wgpu::Extent3d {
                    width: size,
                    height: size,
                    depth_or_array_layers: DEPTH_LAYERS,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: DEPTH_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            self.scratch = Some(Scratch {
                size,
                mips,
                cube,
                transmittance,
                radiance,
                depths,
            });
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

    /// The transmittance bake's shader features: none (it writes the boundary's tint).
    pub const TRANSMITTANCE_FRAME: FrameVariant = FrameVariant {
        features: FrameFeatures::empty(),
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
        for (view, uniforms) in self.faces.iter().zip(face_uniforms(probe, settings, ctx.lights)) {
            view.write(queue, &uniforms);
        }
        queue.write_buffer(
            &self.bake_probe_uniforms,
            0,
            bytemuck::bytes_of(&bake_probe_uniforms(probe, slot, atlas.transmittance_mips())),
        );
        // The atlas with this probe's uniforms, for the radiance faces that read its
        // transmittance (steps 7-12) while writing a separate cube.
        let bake_environment = environment.make(
            device,
            &EnvironmentInputs {
                probes: ProbeBindings {
                    uniforms: self.bake_probe_uniforms.clone(),
                    ..atlas.bindings()
                },
                shadow_maps: None,
                planar: None,
            },
            "bake environment",
        );

        let visible = |d: &DrawItem| bakes(probe, d);
        let boundary = |d: &DrawItem| bakes_boundary(probe, d);
        let transmittance_frame = Self::TRANSMITTANCE_FRAME;
        if step < 6 {
            self.transmittance
                .prepare_variants(device, transmittance_frame, draws.iter().filter(|d| boundary(d)))?;
        } else if (7..13).contains(&step) {
            self.forward
                .prepare_variants(device, Self::RADIANCE_FRAME, draws.iter().filter(|d| visible(d)))?;
        }

        let size = probe.resolution;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("probe bake"),
        });
        let scratch = self.scratch(device, size, probe.mips);
        let (cube, depths) = (scratch.cube.clone(), scratch.depths.clone());
        let (transmittance, radiance) = (scratch.transmittance.clone(), scratch.radiance.clone());
        let c = probe.bake_position;
        let faces = CubeFaces {
            ctx,
            views: &self.faces,
            frusta: settings.culling.frustum.then(|| {
                std::array::from_fn(|face| Frustum::from_view_proj(&(face_projection() * face_view(face, c))))
            }),
            depths: &depths,
        };
        match step {
            0..6 => faces.record(
                &mut encoder,
                step as usize,
                &self.transmittance,
                (transmittance_frame, environment.empty()),
                FaceTarget {
                    texture: &transmittance,
                    slot: 0,
                    clear: TRANSMITTANCE_CLEAR,
                    depth_layer: step,
                },
                boundary,
            ),
            6 => {
                self.prefilter
                    .record_blur(device, queue, &mut encoder, &transmittance, 0);
                let target = AtlasSlot {
                    texture: &atlas.transmittance,
                    format: atlas.formats.transmittance,
                    slot,
                };
                self.store.record(device, &mut encoder, &transmittance, target);
            }
            // Radiance of the static scene seen from C, then its prefiltered mips.
            7..13 => faces.record(
                &mut encoder,
                step as usize - 7,
                &self.forward,
                (Self::RADIANCE_FRAME, &bake_environment),
                FaceTarget {
                    texture: &cube,
                    slot: 0,
                    clear: radiance_clear(settings),
                    depth_layer: step - 1,
                },
                visible,
            ),
            13 => {
                self.prefilter
                    .record_radiance(device, queue, &mut encoder, &cube, &radiance);
                let target = AtlasSlot {
                    texture: &atlas.radiance,
                    format: atlas.formats.radiance,
                    slot,
                };
                if target.format == TexelFormat::Bc6hUfloat {
                    // Encoded on the CPU once the filtered levels are done.
                    queue.submit([encoder.finish()]);
                    return store_bc6h(device, queue, &radiance, target);
                }
                self.store.record(device, &mut encoder, &radiance, target);
            }
            _ => return Ok(()),
        }
        queue.submit([encoder.finish()]);
        Ok(())
    }

    /// Starts reading back the depth layers of the bake that just finished (after its
    /// last step): what its bake point saw, for the bake key (`bake_key.rs`).
    pub fn read_depths(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) -> Option<PendingDepths> {
        let scratch = self.scratch.as_ref()?;
        Some(PendingDepths {
            size: scratch.size,
            reads: (0..DEPTH_LAYERS)
                .map(|layer| Some(PendingRead::start(device, queue, &scratch.depths, layer, 0, 4)))
                .collect(),
            layers: vec![Vec::new(); DEPTH_LAYERS as usize],
        })
    }
}

/// The depth layers of a finished bake on their way to the CPU (the browser maps them
/// on its event loop, so a caller may have to ask on a later frame).
pub struct PendingDepths {
    size: u32,
    reads: Vec<Option<PendingRead>>,
    layers: Vec<Vec<f32>>,
}

impl PendingDepths {
    /// The bake point's distances once every layer has arrived; None before.
    pub fn try_finish(&mut self) -> Option<Result<crate::render::bake_key::SeenDistances>> {
        for (read, layer) in self.reads.iter_mut().zip(&mut self.layers) {
            let Some(pending) = read else { continue };
            match pending.try_finish()? {
                Ok(bytes) => {
                    *layer = bytemuck::pod_collect_to_vec(&bytes);
                    *read = None;
                }
                Err(e) => return Some(Err(e)),
            }
        }
        let layers = std::mem::take(&mut self.layers);
        Some(Ok(crate::render::bake_key::SeenDistances::from_depths(
            self.size, FACE_NEAR, FACE_FAR, &layers,
        )))
    }

    /// Natively: waits for the layers.
    pub fn wait(mut self, gpu: &crate::gpu::Gpu) -> Result<crate::render::bake_key::SeenDistances> {
        gpu.wait_idle();
        self.try_finish().unwrap_or_else(|| {
            Err(crate::error::EngineError::Readback(
                "the depth map did not finish".into(),
            ))
        })
    }
}

/// Steps of a bake (see [`ProbeBakePass::bake_step`]).
pub const BAKE_STEPS: u32 = 14;

/// The transmittance cube's clear value: where no boundary surface is seen, light passes.
pub const TRANSMITTANCE_CLEAR: [f32; 4] = [1.0; 4];

/// The radiance cube's clear value: the ambient sky, where the bake point sees out.
pub fn radiance_clear(settings: &crate::settings::RenderSettings) -> [f32; 4] {
    (Vec3::from(settings.ambient.sky) * settings.ambient.intensity)
        .extend(1.0)
        .into()
}

/// The projection of the face cameras.
pub fn face_projection() -> Mat4 {
    glam::camera::rh::proj::directx::perspective(std::f32::consts::FRAC_PI_2, 1.0, FACE_NEAR, FACE_FAR)
}

/// The uniforms of the six face views of `probe`'s bake, lit by `lights` and the
/// settings' ambient.
pub fn face_uniforms(
    probe: &ReflectionProbe,
    settings: &crate::settings::RenderSettings,
    lights: &[GpuLight],
) -> [FrameUniforms; 6] {
    let c = probe.bake_position;
    std::array::from_fn(|face| FrameUniforms::new(face_projection() * face_view(face, c), c, settings, lights))
}

/// The probe uniforms of a bake: `probe` alone, in `slot`, applying everywhere, so every
/// baked surface is shadowed through its own transmittance.
pub fn bake_probe_uniforms(probe: &ReflectionProbe, slot: u32, transmittance_mips: u32) -> ProbeUniforms {
    ProbeUniforms::new([(slot, GpuProbe::new(probe, transmittance_mips).everywhere())])
}

/// Whether `probe`'s radiance bake draws `d`: static and not hidden from the probe.
pub fn bakes(probe: &ReflectionProbe, d: &DrawItem) -> bool {
    d.mobility == Mobility::Static && !probe.hidden.contains(&d.entity)
}

/// Whether `probe`'s transmittance bake draws `d`: the room's boundary seen from C
/// (interior objects are left to the shadow maps).
pub fn bakes_boundary(probe: &ReflectionProbe, d: &DrawItem) -> bool {
    bakes(probe, d) && d.shadow_role == ShadowRole::Boundary
}

/// What the bake of one probe draws: the draws, each with the bake's slot alone as its
/// probe, and the lights (no shadow maps in a bake). Built on the CPU: the bake uploads
/// it, and the bake key hashes it.
pub struct BakeInputs {
    pub draws: Vec<DrawItem>,
    pub lights: Vec<GpuLight>,
}

impl BakeInputs {
    /// The bake inputs of `world` for a bake into atlas slot `slot`; with `lit` false,
    /// without its lights (the key of the geometry alone).
    pub fn gather(world: &hecs::World, assets: &crate::assets::Assets, slot: u32, lit: bool) -> Self {
        let lights: Vec<GpuLight> = if lit {
            world
                .query::<(&crate::components::Light, &crate::components::GlobalTransform)>()
                .iter()
                .take(super::uniforms::MAX_LIGHTS)
                .map(|(l, g)| GpuLight::new(l, g, None))
                .collect()
        } else {
            Vec::new()
        };
        // Every static draw: each face culls to its own frustum when it records.
        let mut draws =
            super::gpu_scene::draw_list(world, assets, super::reach::ProbeChoice::Only(slot), &lights, |_| true);
        // Both bake passes read the same draw uniforms; the transmittance pass reads a
        // subset of what the radiance pass reads.
        for d in &mut draws {
            let key = super::variant::VariantKey::new(ProbeBakePass::RADIANCE_FRAME, d.material);
            d.uniforms = d.uniforms.as_read_by(&key);
        }
        BakeInputs { draws, lights }
    }
}

/// What every face draw of a bake shares: the pass context, the six face views, the
/// depth buffer.
struct CubeFaces<'a> {
    ctx: &'a PassContext<'a>,
    views: &'a [ViewBinding],
    /// Each face's frustum, when `culling.frustum` is on.
    frusta: Option<[Frustum; 6]>,
    depths: &'a wgpu::Texture,
}

/// Mip 0 of cube `slot` of `texture`, cleared to `clear`, with its depth in layer
/// `depth_layer` of the bake's depths.
struct FaceTarget<'a> {
    texture: &'a wgpu::Texture,
    slot: u32,
    clear: [f32; 4],
    depth_layer: u32,
}

impl CubeFaces<'_> {
    /// Records `pass` (in its frame variant, with its environment) into face `face` of
    /// `target`, drawing what `select` picks and the face's frustum keeps.
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        face: usize,
        pass: &ForwardPass,
        (frame, environment): (FrameVariant, &wgpu::BindGroup),
        target: FaceTarget<'_>,
        select: impl Fn(&DrawItem) -> bool,
    ) {
        let frustum = self.frusta.as_ref().map(|f| &f[face]);
        let view_draws = ViewDraws::new(self.ctx.draws, select, |d| {
            frustum.is_none_or(|f| f.intersects(&d.bounds))
        });
        let color = ProbeAtlas::face_view(target.texture, target.slot, face as u32, 0);
        let depth = super::target::layer_view(self.depths, target.depth_layer, "probe bake face depth");
        pass.record(
            self.ctx,
            encoder,
            ForwardTarget {
                color: &color,
                resolve: None,
                depth: &depth,
                clear: target.clear,
                keep_depth: true,
            },
            ForwardView {
                view: &self.views[face],
                environment,
                frame,
            },
            &view_draws,
        );
    }
}
