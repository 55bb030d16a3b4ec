//! Probe bake: renders the static scene into the six faces of a cube from the probe's
//! bake position C, then hands the cube to the prefilter pass, which filters the probe's
//! radiance mips into a 16-bit scratch cube, stored into the atlas slot in the atlas's
//! format (`store.rs`). Before that it renders the transmittance of the room's
//! boundary (static `Boundary` entities) from C into another scratch cube, blurs its mip
//! chain and stores it into the slot's transmittance cube: LC shadows at run time, and
//! the shadows of the bake's own direct light. Runs on request only (load without a
//! current bake, the editor, `game bake`), never per frame.
//!
//! Inputs: the draws prepared with this probe alone as their probe (only `Static` ones
//! not hidden from this probe are drawn, each face culling them to its frustum and, with
//! room culling, to the rooms it may see: `inputs::face_rooms`), the lights, the probe. Output: the probe's atlas slot. Faces follow WebGPU's cube
//! convention (+X, -X, +Y, -Y, +Z, -Z; see `shaders/common/cube.wgsl`); seen from inside,
//! a face is a mirror image of an ordinary camera view, so the faces are drawn with
//! clockwise front faces. Shaders: `shaders/forward.wgsl` (`fs_transmittance`, then
//! `fs_main` in its variant with LC shadows and local correction only, shadowed through
//! this probe's transmittance: the bake shows direct light, LC-shadowed, and ambient),
//! `prefilter.wgsl` and `store.wgsl`.

use super::atlas::{ProbeAtlas, ProbeBindings, SCRATCH_FORMAT};
use super::bake_shadows::{self, shadowed_lights};
use super::inputs::{
    bake_probe_uniforms, bakes, bakes_boundary, face_frusta, face_uniforms, sky_clear, FACE_FAR, FACE_NEAR,
    RADIANCE_FRAME, TRANSMITTANCE_CLEAR, TRANSMITTANCE_FRAME,
};
use super::prefilter::PrefilterPass;
use super::relight::RelightPass;
use super::store::{store_bc6h, AtlasSlot, ProbeStorePass};
use super::surface::SURFACE_CLEAR;
use crate::bounds::Frustum;
use crate::components::ReflectionProbe;
use crate::cube_file::TexelFormat;
use crate::error::Result;
use crate::render::context::PassContext;
use crate::render::environment::{Environment, EnvironmentInputs};
use crate::render::forward::{ForwardPass, ForwardTarget, ForwardView, Shading, VariantStats, DEPTH_FORMAT};
use crate::render::gpu_scene::{DrawItem, GpuScene, ViewBinding};
use crate::render::room_view::RoomFilter;
use crate::render::shadow_map::ShadowMapPass;
use crate::render::target::PendingRead;
use crate::render::uniforms::ProbeUniforms;
use crate::render::variant::FrameVariant;
use crate::render::visibility::ViewDraws;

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

/// How a bake computes its radiance faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RadianceBake {
    /// Draws the faces' surfaces (`fs_surface`) into the probe's surface bake, then
    /// relights them (`relight.rs`): the bake every command makes, after which a light
    /// edit is a relight.
    Relit,
    /// Draws the faces shaded (`fs_main`), as a camera view does: the plain path the
    /// relit bake is proven equal to (`tests/tests/relight.rs`). It leaves the slot's
    /// surface bake as it was.
    Forward,
}

pub struct ProbeBakePass {
    forward: ForwardPass,
    surface: ForwardPass,
    relight: RelightPass,
    /// How steps 7-13 make the radiance.
    pub radiance_bake: RadianceBake,
    bake_probe_uniforms: wgpu::Buffer,
    transmittance: ForwardPass,
    faces: Vec<ViewBinding>,
    prefilter: PrefilterPass,
    store: ProbeStorePass,
    scratch: Option<Scratch>,
    /// The lamps' cube shadow maps of the static scene (`bake_shadows.rs`), drawn by the
    /// frame's shadow pass in an instance of their own. It keeps a face whose lamp and
    /// casters did not change, so the probes of one room, relit one after another, draw
    /// their lamps' faces once.
    shadows: ShadowMapPass,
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
            surface: ForwardPass::new(
                device,
                scene,
                &environment.layout,
                wgpu::FrontFace::Cw,
                Shading::Surface,
                false,
                "surface bake",
            )?,
            relight: RelightPass::new(device, &scene.layouts, &environment.layout)?,
            radiance_bake: RadianceBake::Relit,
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
            shadows: ShadowMapPass::new(device, scene)?,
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
            let chain = super::atlas::full_chain(size);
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

    /// Pipelines built by the bake's passes that draw.
    pub fn stats(&self) -> [VariantStats; 3] {
        [self.transmittance.stats(), self.surface.stats(), self.forward.stats()]
    }

    /// The relight pass a relit bake's step 13 runs (tests swap in a wrong one to show
    /// the comparison with a forward bake catches it).
    pub fn set_relight(&mut self, relight: RelightPass) {
        self.relight = relight;
    }

    /// One step of the bake of `probe` into atlas slot `slot` (`step` in `0..BAKE_STEPS`),
    /// submitted on its own, so a caller can spread a bake over frames (the editor's
    /// re-bake keeps the UI live). First the boundary's transmittance: steps 0-5 draw its
    /// faces, 6 blurs its chain; then the radiance, whose direct light is shadowed
    /// through that transmittance (exactly right for the boundary's own surfaces, which
    /// the radiance cube mostly shows): 7-12 draw its faces (a relit bake: their
    /// surfaces, into the slot's surface bake), 13 (a relit bake: relights them and)
    /// prefilters them into the atlas. Steps must run in order. `draws` were prepared with this probe as every
    /// draw's only probe.
    pub fn bake_step(
        &mut self,
        ctx: &PassContext,
        atlas: &ProbeAtlas,
        environment: &Environment,
        (probe, rooms): (&ReflectionProbe, &[RoomFilter; 6]),
        slot: u32,
        step: u32,
    ) -> Result<()> {
        let (device, queue, draws, settings) = (ctx.device, ctx.queue, ctx.draws, ctx.settings);
        // The lamps this probe's bake shadows get their maps' layers.
        let lights = shadowed_lights(probe, ctx.lights, settings);
        let ctx = &PassContext {
            lights: &lights,
            ..*ctx
        };
        for (view, uniforms) in self.faces.iter().zip(face_uniforms(probe, settings, ctx.lights)) {
            view.write(queue, &uniforms);
        }
        self.write_bake_probe(queue, atlas, probe, slot);

        let visible = |d: &DrawItem| bakes(probe, d);
        let boundary = |d: &DrawItem| bakes_boundary(probe, d);
        let transmittance_frame = TRANSMITTANCE_FRAME;
        if step < 6 {
            self.transmittance
                .prepare_variants(device, transmittance_frame, draws.iter().filter(|d| boundary(d)))?;
        } else if (7..13).contains(&step) {
            let pass = match self.radiance_bake {
                RadianceBake::Relit => &mut self.surface,
                RadianceBake::Forward => &mut self.forward,
            };
            pass.prepare_variants(device, RADIANCE_FRAME, draws.iter().filter(|d| visible(d)))?;
        }

        let size = probe.resolution;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("probe bake"),
        });
        // The atlas with this probe's uniforms and the lamps' maps, for the forward
        // radiance faces that read its transmittance while writing a separate cube.
        let bake_environment = match (step, self.radiance_bake) {
            (7..13, RadianceBake::Forward) => Some(self.bake_environment(ctx, &mut encoder, atlas, environment)),
            _ => None,
        };
        let scratch = self.scratch(device, size, probe.mips);
        let (cube, depths) = (scratch.cube.clone(), scratch.depths.clone());
        let (transmittance, radiance) = (scratch.transmittance.clone(), scratch.radiance.clone());
        let faces = CubeFaces {
            ctx,
            views: &self.faces,
            frusta: settings.culling.frustum.then(|| face_frusta(probe.bake_position)),
            rooms,
            depths: &depths,
        };
        match step {
            0..6 => faces.record(
                &mut encoder,
                step as usize,
                &self.transmittance,
                (transmittance_frame, environment.empty()),
                FaceTarget {
                    colors: vec![super::cube_io::face_view(&transmittance, 0, step, 0)],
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
            // What the static scene seen from C is (a relit bake) or its radiance (a
            // forward one).
            7..13 => {
                let face = step - 7;
                let (pass, frame, target) = match self.radiance_bake {
                    RadianceBake::Relit => (
                        &self.surface,
                        (RADIANCE_FRAME, environment.empty()),
                        FaceTarget {
                            colors: atlas.surface.face_views(slot, face).to_vec(),
                            clear: SURFACE_CLEAR,
                            depth_layer: step - 1,
                        },
                    ),
                    RadianceBake::Forward => (
                        &self.forward,
                        (
                            RADIANCE_FRAME,
                            bake_environment.as_ref().expect("made for forward faces"),
                        ),
                        FaceTarget {
                            colors: vec![super::cube_io::face_view(&cube, 0, face, 0)],
                            clear: sky_clear(settings),
                            depth_layer: step - 1,
                        },
                    ),
                };
                faces.record(&mut encoder, face as usize, pass, frame, target, visible);
            }
            13 => {
                return match self.radiance_bake {
                    RadianceBake::Relit => self.relight(ctx, atlas, environment, probe, slot),
                    RadianceBake::Forward => {
                        self.store_radiance((device, queue), encoder, (atlas, slot), (&cube, &radiance))
                    }
                };
            }
            _ => return Ok(()),
        }
        queue.submit([encoder.finish()]);
        Ok(())
    }

    /// Prefilters level 0 of `cube` into `radiance` (the scratch cubes) and stores it into
    /// `slot` of the atlas, submitting `encoder` with it.
    fn store_radiance(
        &self,
        (device, queue): (&wgpu::Device, &wgpu::Queue),
        mut encoder: wgpu::CommandEncoder,
        (atlas, slot): (&ProbeAtlas, u32),
        (cube, radiance): (&wgpu::Texture, &wgpu::Texture),
    ) -> Result<()> {
        self.prefilter
            .record_radiance(device, queue, &mut encoder, cube, radiance);
        let target = AtlasSlot {
            texture: &atlas.radiance,
            format: atlas.formats.radiance,
            slot,
        };
        if target.format == TexelFormat::Bc6hUfloat {
            // Encoded on the CPU once the filtered levels are done.
            queue.submit([encoder.finish()]);
            return store_bc6h(device, queue, radiance, target);
        }
        self.store.record(device, &mut encoder, radiance, target);
        queue.submit([encoder.finish()]);
        Ok(())
    }

    /// Relights the radiance of `probe` in atlas slot `slot` from its surface bake and
    /// transmittance under `ctx.lights` and the settings' ambient, in one submission: the
    /// frame before sees the old radiance, the frame after the new, never a mix. Draws
    /// nothing (`ctx.draws` is not read).
    pub fn relight(
        &mut self,
        ctx: &PassContext,
        atlas: &ProbeAtlas,
        environment: &Environment,
        probe: &ReflectionProbe,
        slot: u32,
    ) -> Result<()> {
        let (device, queue) = (ctx.device, ctx.queue);
        let lights = shadowed_lights(probe, ctx.lights, ctx.settings);
        let ctx = &PassContext {
            lights: &lights,
            ..*ctx
        };
        self.write_bake_probe(queue, atlas, probe, slot);
        let scratch = self.scratch(device, probe.resolution, probe.mips);
        let (cube, radiance) = (scratch.cube.clone(), scratch.radiance.clone());
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("probe relight"),
        });
        let bake_environment = self.bake_environment(ctx, &mut encoder, atlas, environment);
        self.relight
            .record(ctx, &mut encoder, (atlas, &bake_environment), (probe, slot), &cube);
        self.store_radiance((device, queue), encoder, (atlas, slot), (&cube, &radiance))
    }

    /// Writes the bake's probe uniforms: `probe` alone in `slot`, applying everywhere.
    fn write_bake_probe(&self, queue: &wgpu::Queue, atlas: &ProbeAtlas, probe: &ReflectionProbe, slot: u32) {
        queue.write_buffer(
            &self.bake_probe_uniforms,
            0,
            bytemuck::bytes_of(&bake_probe_uniforms(probe, slot, atlas.transmittance_mips())),
        );
    }

    /// The atlas bound with the bake's probe uniforms (this probe alone, everywhere) and
    /// the maps of the lamps `ctx.lights` gives layers (drawn into `encoder` first, from
    /// the static draws of `ctx.draws`, where they changed): what the radiance faces and
    /// the relight shade with, reading the probe's transmittance.
    fn bake_environment(
        &mut self,
        ctx: &PassContext,
        encoder: &mut wgpu::CommandEncoder,
        atlas: &ProbeAtlas,
        environment: &Environment,
    ) -> wgpu::BindGroup {
        let views = bake_shadows::shadow_views(ctx.lights, ctx.settings);
        let casters: Vec<ViewDraws> = views
            .iter()
            .map(|v| {
                let frustum = Frustum::from_view_proj(&v.view_proj);
                ViewDraws::new(ctx.draws, |d| bake_shadows::casts(d, &frustum), |_| true)
            })
            .collect();
        let (shadow_maps, _) = self
            .shadows
            .record(ctx, encoder, &views, &casters, RADIANCE_FRAME.pcf_radius);
        environment.make(
            ctx.device,
            &EnvironmentInputs {
                probes: ProbeBindings {
                    uniforms: self.bake_probe_uniforms.clone(),
                    ..atlas.bindings()
                },
                shadow_maps,
                planar: None,
            },
            "bake environment",
        )
    }

    /// Starts reading back the depth layers of the bake that just finished (after its
    /// last step): what its bake point saw, for the bake key (`key.rs`).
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
    pub fn try_finish(&mut self) -> Option<Result<super::seen::SeenDistances>> {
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
        Some(Ok(super::seen::SeenDistances::from_depths(
            self.size, FACE_NEAR, FACE_FAR, &layers,
        )))
    }

    /// Natively: waits for the layers.
    pub fn wait(mut self, gpu: &crate::gpu::Gpu) -> Result<super::seen::SeenDistances> {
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

/// What every face draw of a bake shares: the pass context, the six face views, the
/// depth buffer.
struct CubeFaces<'a> {
    ctx: &'a PassContext<'a>,
    views: &'a [ViewBinding],
    /// Each face's frustum, when `culling.frustum` is on.
    frusta: Option<[Frustum; 6]>,
    /// The rooms each face may see (`inputs::face_rooms`: all without room culling).
    rooms: &'a [RoomFilter; 6],
    depths: &'a wgpu::Texture,
}

/// The face views a face draw writes (one, or the surface bake's four), cleared to
/// `clear`, with its depth in layer `depth_layer` of the bake's depths.
struct FaceTarget {
    colors: Vec<wgpu::TextureView>,
    clear: [f32; 4],
    depth_layer: u32,
}

impl CubeFaces<'_> {
    /// Records `pass` (in its frame variant, with its environment) into face `face` of
    /// `target`, drawing what `select` picks and the face's frustum and rooms keep.
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        face: usize,
        pass: &ForwardPass,
        (frame, environment): (FrameVariant, &wgpu::BindGroup),
        target: FaceTarget,
        select: impl Fn(&DrawItem) -> bool,
    ) {
        let frustum = self.frusta.as_ref().map(|f| &f[face]);
        let rooms = &self.rooms[face];
        let view_draws = ViewDraws::new(self.ctx.draws, select, |d| {
            frustum.is_none_or(|f| f.intersects(&d.bounds)) && rooms.keeps(&d.bounds)
        });
        let depth = crate::render::target::layer_view(self.depths, target.depth_layer, "probe bake face depth");
        pass.record(
            self.ctx,
            encoder,
            ForwardTarget {
                color: &target.colors[0],
                resolve: None,
                depth: &depth,
                clear: target.clear,
                more_colors: &target.colors[1..],
                keep_depth: true,
                viewport: None,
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
