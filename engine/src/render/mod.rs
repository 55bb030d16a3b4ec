//! The renderer: owns one struct per pass and runs them in the order [`Renderer::render`]
//! shows. Passes take their inputs as arguments and return their outputs; nothing is
//! shared through hidden frame state: the shadow pass returns its maps, the planar pass
//! its view, and the environment bind group of the passes after them is built from what
//! they returned (`environment.rs`). Each frame first decides its shader features
//! (`variant.rs`: what it renders at all) and what reaches each draw (`probes/reach.rs`: its
//! probes and lights); the scene-drawing passes then run only that code.
//!
//! Every pass is a labelled render pass with debug groups inside it. Debug groups are
//! never pushed on the command encoder itself: Mesa's lavapipe (22.3) crashes in
//! `vkCmdBeginDebugUtilsLabelEXT` recorded outside a render pass.

pub mod bindings;
pub mod camera;
pub mod context;
pub mod environment;
pub mod forward;
mod frame;
mod frame_inputs;
pub mod frame_targets;
pub mod gpu_scene;
mod material_textures;
pub mod planar;
pub mod probes;
pub mod room_view;
pub mod rooms;
pub mod scale;
pub mod shadow_map;
pub mod shadow_views;
pub mod target;
pub mod tonemap;
pub mod uniforms;
pub mod variant;
pub mod visibility;

use crate::error::{EngineError, Result};
use crate::gpu::Gpu;
use crate::scene::SceneRef;
use crate::settings::RenderSettings;
pub use camera::CameraView;
use context::PassContext;
use environment::{Environment, EnvironmentInputs};
use forward::{ForwardPass, ForwardView, Shading, VariantStats};
use frame_targets::KeptTargets;
use gpu_scene::{GpuScene, ViewBinding};
use hecs::Entity;
use planar::pass::PlanarReflectionPass;
pub use probes::atlas::ProbeTexture;
use probes::atlas::{AdapterFormats, ProbeAtlas, ProbeFormats};
use probes::bake_pass::ProbeBakePass;
use probes::bake_state::BakeState;
use shadow_map::ShadowMapPass;
pub use target::FrameOutput;
use tonemap::TonemapPass;
use variant::FrameFeatures;
use visibility::DrawCounts;
use web_time::Instant;
use wgpu_profiler::{GpuProfiler, GpuProfilerSettings};

/// CPU time spent recording each pass this frame, in milliseconds.
#[derive(Clone, Debug, Default)]
pub struct FrameCpuTimes {
    pub passes: Vec<(&'static str, f64)>,
    /// What the shadow pass drew this frame: depth bytes written, layers drawn and kept.
    pub shadow: crate::render::shadow_map::ShadowWork,
    /// Distinct shader variants (pipelines) the frame's scene-drawing passes used.
    pub variants_in_use: usize,
    /// Draws each scene-drawing pass submitted and culled (a pass that draws several
    /// views, like one shadow map per light, counts them all).
    pub draws: Vec<(&'static str, DrawCounts)>,
    /// Draws no view needed: culled everywhere, they got no uniforms this frame.
    pub draws_unneeded: u32,
    /// The planar views rendered this frame, in layer order.
    pub planar_views: Vec<PlanarViewStats>,
    /// The size the scene was drawn at (`render.scale` of the output's).
    pub render_size: (u32, u32),
}

/// One planar view of a frame: whose it is, how big, how strongly it shows, what it drew.
#[derive(Clone, Debug)]
pub struct PlanarViewStats {
    pub reflector: Entity,
    /// Its layer of the planar target.
    pub layer: u32,
    /// Its fade weight (1: whole).
    pub weight: f32,
    /// The texels it rendered (its rect of the reflector's scaled view).
    pub texels: (u32, u32),
    pub draws: DrawCounts,
}

/// The name of a frame's first step (extraction, uniforms, targets) in its timings; the
/// passes' names are their `NAME`s.
pub const PREPARE: &str = "prepare";

impl FrameCpuTimes {
    /// Runs one step of the frame and records its CPU time under `name`.
    pub fn time<T>(&mut self, name: &'static str, step: impl FnOnce() -> T) -> T {
        let start = Instant::now();
        let out = step();
        self.passes.push((name, elapsed_ms(start)));
        out
    }
}

/// GPU time of each pass in one finished frame, in milliseconds.
pub type GpuPassTimes = Vec<(String, f64)>;

pub struct Renderer {
    scene: GpuScene,
    probes: ProbeAtlas,
    shadow_maps: ShadowMapPass,
    planar: PlanarReflectionPass,
    environment: Environment,
    view: ViewBinding,
    targets: KeptTargets,
    forward: ForwardPass,
    /// The bake pass, and what the bakes it made saw (`probes/bake_state.rs`).
    bakes: BakeState,
    tonemap: TonemapPass,
    profiler: GpuProfiler,
    warned_lights: bool,
    /// The multisampling counts above 1 the adapter takes for the camera view's targets.
    sample_counts: Vec<u32>,
    /// Whether the adapter's lack of the asked-for MSAA sample count was logged.
    warned_samples: bool,
    /// Probe bakes performed by this renderer (tests check that moving lights or
    /// dynamic objects never causes one).
    bakes_done: usize,
    /// Probes relit since creation (`relight_probes`, `relight_probe`).
    relights_done: usize,
    /// The level's rooms and openings, rebuilt when what they are built from changes.
    rooms: rooms::KeptRoomGraph,
}

fn elapsed_ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

impl Renderer {
    /// Builds every pipeline up front (shader errors surface here, named), including the
    /// tone-mapping pipeline for `output_format`.
    pub fn new(gpu: &Gpu, output_format: wgpu::TextureFormat, settings: &RenderSettings) -> Result<Self> {
        let device = &gpu.device;
        let scene = GpuScene::new(device, &gpu.queue);
        let view = ViewBinding::new(device, &scene.layouts, "camera view");
        let formats =
            ProbeFormats::for_adapter(settings.bake.format, AdapterFormats::of(gpu)).map_err(EngineError::Device)?;
        let probes = ProbeAtlas::new(device, formats);
        let environment = Environment::new(device);
        let shadow_maps = ShadowMapPass::new(device, &scene)?;
        let forward = ForwardPass::new(
            device,
            &scene,
            &environment.layout,
            wgpu::FrontFace::Ccw,
            Shading::Lit,
            true,
            ForwardPass::NAME,
        )?;
        let probe_bake = ProbeBakePass::new(device, &scene, &environment)?;
        let planar = PlanarReflectionPass::new(device, &scene, &environment.layout)?;
        let mut tonemap = TonemapPass::new(device)?;
        tonemap.prepare_format(device, output_format)?;
        let profiler = GpuProfiler::new(
            device,
            GpuProfilerSettings {
                enable_timer_queries: settings.profiling && gpu.has_timestamps,
                // The profiler's debug groups go on the encoder, which lavapipe cannot take
                // (see above); passes push their own inside themselves.
                enable_debug_groups: false,
                max_num_pending_frames: 4,
            },
        )
        .map_err(|e| EngineError::Device(format!("profiler: {e}")))?;
        Ok(Renderer {
            scene,
            probes,
            shadow_maps,
            planar,
            environment,
            view,
            targets: KeptTargets::default(),
            forward,
            bakes: BakeState::new(probe_bake),
            tonemap,
            profiler,
            warned_lights: false,
            warned_samples: false,
            sample_counts: [2, 4]
                .into_iter()
                .filter(|n| frame_targets::supports_samples(gpu, *n))
                .collect(),
            bakes_done: 0,
            relights_done: 0,
            rooms: rooms::KeptRoomGraph::default(),
        })
    }

    /// Switches GPU timing on or off (takes effect next frame).
    pub fn set_profiling(&mut self, gpu: &Gpu, on: bool) {
        let settings = GpuProfilerSettings {
            enable_timer_queries: on && gpu.has_timestamps,
            ..self.profiler.settings().clone()
        };
        if let Err(e) = self.profiler.change_settings(settings) {
            log::warn!("profiler settings: {e}");
        }
    }

    /// Builds, before the first frame, the pipelines the scene's draws need with the
    /// current settings (in the camera view and the planar reflection), so the first
    /// frames do not stall on shader compilation, and (with room culling) the rooms'
    /// openings. Later frames build what a changed setting or material needs, once.
    pub fn prepare_variants(&mut self, gpu: &Gpu, scene: SceneRef<'_>) -> Result<()> {
        // The extract step builds the camera view's; the mirrored view's follow, for every
        // draw the mirror could show from some camera.
        let inputs = self.extract(gpu, scene, None)?;
        // The rooms' openings too, so the first frame does not pay for finding them.
        if scene.settings.culling.culls_rooms() {
            self.room_graph(scene.world, scene.assets);
        }
        if inputs.variant.features.contains(FrameFeatures::PLANAR_REFLECTION) {
            let mirrored = PlanarReflectionPass::frame_variant(inputs.variant);
            self.planar.forward_mut().prepare_variants(
                &gpu.device,
                mirrored,
                inputs.draws.iter().filter(|d| !d.planar),
            )?;
        }
        Ok(())
    }

    /// Pipelines of the scene shader built so far (camera view, planar reflection, bakes)
    /// and the time their builds took.
    pub fn shader_variant_stats(&self) -> VariantStats {
        [self.forward.stats(), self.planar.forward().stats()]
            .into_iter()
            .chain(self.bakes.pass().stats())
            .fold(VariantStats::default(), |sum, p| VariantStats {
                pipelines: sum.pipelines + p.pipelines,
                build_ms: sum.build_ms + p.build_ms,
            })
    }

    /// Renders one frame of `scene` from `camera` into `output`. This function is the
    /// frame order: each step takes what the ones before returned.
    pub fn render(
        &mut self,
        gpu: &Gpu,
        scene: SceneRef<'_>,
        camera: &CameraView,
        output: FrameOutput<'_>,
    ) -> Result<FrameCpuTimes> {
        gpu.check_lost()?;
        let (device, queue, settings) = (&gpu.device, &gpu.queue, scene.settings);
        let mut cpu = FrameCpuTimes::default();
        self.tonemap.prepare_format(device, output.format)?;

        // 1. What the frame draws: the draws with their probes and lights, the lights
        //    with their shadow maps, the reflectors, the shader features; the camera's
        //    uniforms and targets. The scene is drawn at `render.scale` of the output's size.
        let frame = cpu.time(PREPARE, || {
            self.prepare(
                gpu,
                scene,
                camera,
                scale::render_size(output.size, settings.render.scale),
            )
        })?;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        let ctx = PassContext {
            device,
            queue,
            profiler: Some(&self.profiler),
            scene: &self.scene,
            draws: &frame.inputs.draws,
            lights: &frame.inputs.lights,
            settings,
        };

        // 2. Shadow maps of the casters the shadow mode asks for: interior objects (LC
        //    shadows take the room's shell), or everything in `shadowmap` mode.
        //    Each map draws the casters whose shadow can be seen.
        //    A layer whose view and casters did not change is kept from the frame before.
        let (shadow_maps, shadow_work) = cpu.time(ShadowMapPass::NAME, || {
            self.shadow_maps.record(
                &ctx,
                &mut encoder,
                &frame.inputs.shadow_views,
                &frame.inputs.shadow_draws,
                settings.shadows.pcf_radius(),
            )
        });
        let lit_by = EnvironmentInputs {
            probes: self.probes.bindings(),
            shadow_maps,
            planar: None,
        };

        // 3. Planar reflections: the mirrored view of each reflector chosen this frame,
        //    each into its layer, lit by the probes and the shadow maps.
        let (planar, mirrored_variants) = cpu.time(PlanarReflectionPass::NAME, || {
            self.planar.record(
                &ctx,
                &mut encoder,
                &mut self.environment,
                lit_by.clone(),
                frame.mirrors(),
            )
        })?;

        // 4. Forward shading into HDR, with probes, shadow maps and the planar reflection.
        let camera_variants = cpu.time(ForwardPass::NAME, || {
            let forward_view = ForwardView {
                view: &frame.view,
                environment: self
                    .environment
                    .bind_group(device, EnvironmentInputs { planar, ..lit_by }),
                frame: frame.inputs.variant,
            };
            let hdr = frame.targets.target(probes::inputs::sky_clear(settings));
            self.forward
                .record(&ctx, &mut encoder, hdr, forward_view, &frame.inputs.camera_draws)
        });

        // 5. Tone mapping into the output, scaled up to its size (Catmull-Rom) when the
        //    scene was drawn below it.
        cpu.time(TonemapPass::NAME, || {
            self.tonemap
                .record(&ctx, &mut encoder, &frame.targets.hdr, frame.targets.size, output)
        });

        self.profiler.resolve_queries(&mut encoder);
        queue.submit([encoder.finish()]);
        if let Err(e) = self.profiler.end_frame() {
            log::warn!("profiler: {e}");
        }
        frame.record_stats(&mut cpu, shadow_work, camera_variants + mirrored_variants);
        Ok(cpu)
    }

    /// Probe bakes this renderer has made (each bake's last step counts one): moving
    /// lights or dynamic objects never makes one.
    pub fn bakes_done(&self) -> usize {
        self.bakes_done
    }

    /// Probes relit since creation (`relight_probes`, `relight_probe`).
    pub fn relights_done(&self) -> usize {
        self.relights_done
    }

    /// The probe atlas, to read bakes back from (`ProbeAtlas::download`: the tests that
    /// compare a bake with another bake or with a ray cast).
    pub fn probe_atlas(&self) -> &ProbeAtlas {
        &self.probes
    }

    /// The probe atlas, to put a cube into one of its slots (`ProbeAtlas::upload`: the
    /// tests that round-trip a cube through a slot).
    pub fn probe_atlas_mut(&mut self) -> &mut ProbeAtlas {
        &mut self.probes
    }

    /// The atlas's texel formats: what `bake.format` stands for on this adapter (a bake
    /// loads only in them; `game check` judges bakes and the bench reports costs by them).
    pub fn probe_formats(&self) -> ProbeFormats {
        self.probes.formats
    }

    /// The atlas slot of `probe`'s bake, when the atlas holds one for it.
    pub fn atlas_slot(&self, probe: Entity) -> Option<u32> {
        self.probes.slot(probe)
    }

    /// What the frames bind of the atlas: it changes when the atlas is made anew (a
    /// probe's size or count changed), and every bake it held is gone.
    pub fn probe_bindings(&self) -> probes::atlas::ProbeBindings {
        self.probes.bindings()
    }

    /// Face `face` (mip 0) of the radiance in atlas slot `slot`, linear RGBA texels row
    /// by row, and the face's size (a probe's debug image).
    pub fn read_probe_face(&self, gpu: &Gpu, slot: u32, face: u32) -> Result<(u32, Vec<[f32; 4]>)> {
        let (size, _, texels) =
            target::read_layer_linear(&gpu.device, &gpu.queue, &self.probes.radiance, slot * 6 + face, 0)?;
        Ok((size, texels))
    }

    /// Layer `layer` of the shadow maps' depth array: width, height and depths (the
    /// editor's debug image).
    pub fn read_shadow_map(&self, gpu: &Gpu, layer: u32) -> Result<(u32, u32, Vec<f32>)> {
        target::read_depth_layer(&gpu.device, &gpu.queue, &self.shadow_maps.texture, layer)
    }

    /// Renders one frame into a new offscreen target and reads it back (`game render`,
    /// screenshots, tests).
    pub fn render_image(
        &mut self,
        gpu: &Gpu,
        scene: SceneRef<'_>,
        camera: &CameraView,
        size: (u32, u32),
    ) -> Result<image::RgbaImage> {
        let target = target::OffscreenTarget::new(&gpu.device, size);
        let output = FrameOutput {
            view: &target.view,
            format: target.format,
            size,
        };
        self.render(gpu, scene, camera, output)?;
        target.read_rgba8(&gpu.device, &gpu.queue)
    }

    /// Forgets the uploaded meshes and textures (the world was rebuilt with new assets).
    pub fn forget_scene_assets(&mut self) {
        self.scene.forget_assets();
    }

    /// GPU pass times of the oldest finished frame, if one is ready (profiling on).
    pub fn take_gpu_times(&mut self, gpu: &Gpu) -> Option<GpuPassTimes> {
        let results = self.profiler.process_finished_frame(gpu.queue.get_timestamp_period())?;
        // A pass recorded several times a frame (one shadow map per light) counts once,
        // with the sum of its times.
        let mut times: GpuPassTimes = Vec::new();
        for r in results {
            let Some(t) = r.time else { continue };
            let ms = (t.end - t.start) * 1e3;
            match times.iter_mut().find(|(label, _)| *label == r.label) {
                Some((_, total)) => *total += ms,
                None => times.push((r.label, ms)),
            }
        }
        Some(times)
    }
}
