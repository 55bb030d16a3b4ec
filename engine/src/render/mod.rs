//! The renderer: owns one struct per pass and runs them in the order [`Renderer::render`]
//! shows. Passes take their inputs as arguments and return their outputs; nothing is
//! shared through hidden frame state: the shadow pass returns its maps, the planar pass
//! its view, and the environment bind group of the passes after them is built from what
//! they returned (`environment.rs`). Each frame first decides its shader features
//! (`variant.rs`: what it renders at all) and what reaches each draw (`reach.rs`: its
//! probes and lights); the scene-drawing passes then run only that code.
//!
//! Every pass is a labelled render pass with debug groups inside it. Debug groups are
//! never pushed on the command encoder itself: Mesa's lavapipe (22.3) crashes in
//! `vkCmdBeginDebugUtilsLabelEXT` recorded outside a render pass.

pub mod bake_key;
pub mod bindings;
pub mod context;
pub mod environment;
pub mod forward;
pub mod gpu_scene;
pub mod planar_reflection;
pub mod prefilter;
pub mod probe_bake;
pub mod probe_store;
pub mod probes;
pub mod reach;
pub mod rooms;
pub mod shadow_map;
pub mod target;
pub mod tonemap;
pub mod uniforms;
pub mod variant;
pub mod visibility;

use crate::bounds;
use crate::components::{Camera, GlobalTransform, Light};
use crate::components::{PlanarReflector, ReflectionProbe, ShadowRole};
use crate::error::{EngineError, Result};
use crate::gpu::Gpu;
use crate::settings::RenderSettings;
use crate::settings::{PlanarMode, ShadowMode};
use bake_key::SeenDistances;
use context::PassContext;
use environment::{Environment, EnvironmentInputs};
use forward::{ForwardPass, ForwardView, FrameTargets, Shading, VariantStats};
use glam::{Mat4, Vec3};
use gpu_scene::{DrawItem, GpuScene, ViewBinding};
use hecs::{Entity, World};
use planar_reflection::PlanarReflectionPass;
use probe_bake::{BakeInputs, PendingDepths, ProbeBakePass};
pub use probes::ProbeTexture;
use probes::{ProbeAtlas, ProbeFormats};
use reach::{ProbeChoice, ProbeInfluence};
use shadow_map::{ShadowMapPass, ShadowView};
use std::collections::HashMap;
use tonemap::TonemapPass;
use uniforms::{FrameUniforms, GpuLight, MAX_LIGHTS};
use variant::{FrameFeatures, FrameVariant};
use visibility::{DrawCounts, FrameViews, RoomFilter, ViewDraws};
use web_time::Instant;
use wgpu_profiler::{GpuProfiler, GpuProfilerSettings};

/// Where a frame is seen from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraView {
    pub view: Mat4,
    pub proj: Mat4,
    pub position: Vec3,
}

impl CameraView {
    pub fn new(camera: &Camera, global: &GlobalTransform, aspect: f32) -> Self {
        // Cameras are not scaled: take rotation and translation only.
        let (_, rotation, position) = global.0.to_scale_rotation_translation();
        let view = Mat4::from_rotation_translation(rotation, position).inverse();
        CameraView {
            view,
            proj: camera.projection(aspect),
            position,
        }
    }

    /// The view of camera entity `entity` in `world`.
    pub fn of_entity(world: &World, entity: Entity, aspect: f32) -> Option<Self> {
        let mut q = world.query_one::<(&Camera, &GlobalTransform)>(entity);
        q.get().ok().map(|(c, g)| CameraView::new(c, g, aspect))
    }

    pub fn view_proj(&self) -> Mat4 {
        self.proj * self.view
    }
}

/// CPU time spent recording each pass this frame, in milliseconds.
#[derive(Clone, Debug, Default)]
pub struct FrameCpuTimes {
    pub passes: Vec<(&'static str, f64)>,
    /// Bytes the shadow passes wrote this frame (depth texels of every map rendered).
    pub shadow_bytes: u64,
    /// Distinct shader variants (pipelines) the frame's scene-drawing passes used.
    pub variants_in_use: usize,
    /// Draws each scene-drawing pass submitted and culled (a pass that draws several
    /// views, like one shadow map per light, counts them all).
    pub draws: Vec<(&'static str, DrawCounts)>,
    /// Draws no view needed: culled everywhere, they got no uniforms this frame.
    pub draws_unneeded: u32,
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

/// Where a frame ends up: a texture view of `format`, `size` pixels.
#[derive(Clone, Copy, Debug)]
pub struct FrameOutput<'a> {
    pub view: &'a wgpu::TextureView,
    pub format: wgpu::TextureFormat,
    pub size: (u32, u32),
}

/// What one frame draws, gathered from the world once by `Renderer::extract`.
struct FrameInputs {
    /// The draws some view needs, with their uniforms.
    draws: Vec<DrawItem>,
    /// Draws no view needed (left out of `draws`).
    unneeded: u32,
    /// What the camera's view submits of `draws`.
    camera_draws: ViewDraws,
    /// What each shadow map submits of `draws` (in `shadow_views` order).
    shadow_draws: Vec<ViewDraws>,
    /// The mirrored view of the planar reflection and what it submits.
    mirror: Option<(CameraView, ViewDraws)>,
    /// The scene's lights, each with its shadow-map layer if it has one.
    lights: Vec<GpuLight>,
    /// The shadow maps to render this frame (none when they are off or nothing casts).
    shadow_views: Vec<ShadowView>,
    /// The planar reflector and its plane, when a planar reflection is drawn.
    reflector: Option<(PlanarReflector, planar_reflection::Plane)>,
    /// The frame's shader features.
    frame: FrameVariant,
}

/// Draws no view of a frame needed (left out of its draw list before their uniforms),
/// counted as culled by the views that would have drawn them.
#[derive(Default)]
struct Unneeded {
    all: u32,
    /// Of them, shadow casters (each shadow map would have drawn them).
    casters: u32,
    /// Of them, draws the mirror's pass would have drawn.
    mirrored: u32,
}

impl FrameInputs {
    /// What each scene-drawing pass submits and culls, in frame order.
    fn draw_counts(&self) -> Vec<(&'static str, DrawCounts)> {
        let mut shadow = DrawCounts::default();
        for d in &self.shadow_draws {
            shadow += d.counts();
        }
        let mirror = self.mirror.as_ref().map(|(_, d)| d.counts()).unwrap_or_default();
        vec![
            (ShadowMapPass::NAME, shadow),
            (PlanarReflectionPass::NAME, mirror),
            (ForwardPass::NAME, self.camera_draws.counts()),
        ]
    }
}

/// The shadow roles that cast shadow-map shadows: interior objects, or everything in
/// `shadowmap` mode (LC shadows take the room's shell otherwise).
fn shadow_casters(settings: &RenderSettings) -> impl Fn(ShadowRole) -> bool + Copy {
    let everything = settings.shadows.mode == ShadowMode::Shadowmap;
    move |role: ShadowRole| everything || role == ShadowRole::Interior
}

pub struct Renderer {
    pub scene: GpuScene,
    pub probes: ProbeAtlas,
    pub shadow_maps: ShadowMapPass,
    planar: PlanarReflectionPass,
    environment: Environment,
    view: ViewBinding,
    targets: Option<FrameTargets>,
    forward: ForwardPass,
    probe_bake: ProbeBakePass,
    tonemap: TonemapPass,
    profiler: GpuProfiler,
    warned_lights: bool,
    /// The multisampling counts above 1 the adapter takes for the camera view's targets.
    sample_counts: Vec<u32>,
    /// Whether the adapter's lack of the asked-for MSAA sample count was logged.
    warned_samples: bool,
    /// Probe bakes performed by this renderer (tests check that moving lights or
    /// dynamic objects never causes one).
    pub bakes_done: usize,
    /// What each bound probe bake's point saw (from its bake, or its bake file): what
    /// the bake key judges it against (`bake_key.rs`).
    seen: HashMap<Entity, SeenDistances>,
    /// Finished bakes whose depths are still on their way back from the GPU.
    pending_seen: Vec<(Entity, PendingDepths)>,
    /// The level's rooms and openings, with the key of what they were built from.
    rooms: Option<(u64, rooms::RoomGraph)>,
}

/// The scene's probes in a stable order (by name, then entity).
pub fn scene_probes(world: &World) -> Vec<(Entity, ReflectionProbe)> {
    let mut probes: Vec<(Entity, ReflectionProbe)> = world
        .query::<(Entity, &ReflectionProbe)>()
        .iter()
        .map(|(e, p)| (e, p.clone()))
        .collect();
    probes.sort_by(|a, b| a.1.name.cmp(&b.1.name).then(a.0.cmp(&b.0)));
    probes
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
        let probes = ProbeAtlas::new(device, ProbeFormats::of(settings.bake.format));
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
            targets: None,
            forward,
            probe_bake,
            tonemap,
            profiler,
            warned_lights: false,
            warned_samples: false,
            sample_counts: [2, 4]
                .into_iter()
                .filter(|n| forward::supports_samples(gpu, *n))
                .collect(),
            bakes_done: 0,
            seen: HashMap::new(),
            pending_seen: Vec::new(),
            rooms: None,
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

    /// The scene's lights, gathered once a frame. Lights beyond [`MAX_LIGHTS`] are
    /// dropped, with one warning.
    fn scene_lights(&mut self, world: &World) -> Vec<(Light, GlobalTransform)> {
        let mut lights: Vec<(Light, GlobalTransform)> = world
            .query::<(&Light, &GlobalTransform)>()
            .iter()
            .map(|(l, g)| (*l, *g))
            .collect();
        if lights.len() > MAX_LIGHTS {
            if !self.warned_lights {
                log::warn!(
                    "{} lights in the scene; only the first {MAX_LIGHTS} are used",
                    lights.len()
                );
                self.warned_lights = true;
            }
            lights.truncate(MAX_LIGHTS);
        }
        lights
    }

    /// The probes this frame shades with (none when no technique looks them up), written into
    /// their atlas slots.
    fn frame_probes(&self, queue: &wgpu::Queue, world: &World, settings: &RenderSettings) -> Vec<ProbeInfluence> {
        let mut query = world.query::<(Entity, &ReflectionProbe)>();
        let probes: Vec<(Entity, &ReflectionProbe)> = if settings.uses_probes() {
            query.iter().collect()
        } else {
            Vec::new()
        };
        self.probes.write_uniforms(queue, &probes)
    }

    /// What the frame renders, as shader features: each technique that is switched on
    /// and has something to work with this frame.
    fn frame_variant(settings: &RenderSettings, probes: bool, shadow_maps: bool, planar: bool) -> FrameVariant {
        let mut features = FrameFeatures::empty();
        features.set(FrameFeatures::LC_REFLECTIONS, probes && settings.reflections.lc);
        features.set(FrameFeatures::LOCAL_CORRECTION, settings.lc.correction);
        features.set(FrameFeatures::DISTANCE_ROUGHNESS, settings.lc.distance_roughness);
        features.set(FrameFeatures::NORMAL_BLEND, settings.lc.normal_blend);
        // Refraction also runs without probes: it then shows the ambient, or the
        // reflection past the critical angle.
        features.set(FrameFeatures::LC_REFRACTION, settings.lc.refraction);
        features.set(FrameFeatures::LC_SHADOWS, probes && settings.shadows.lc_on());
        features.set(FrameFeatures::SHADOW_MAPS, shadow_maps);
        features.set(FrameFeatures::PLANAR_REFLECTION, planar);
        FrameVariant {
            features,
            pcf_radius: settings.shadows.pcf_radius(),
            debug_view: settings.debug_view,
        }
    }

    /// The first planar reflector and its plane, if any.
    fn reflector(world: &World) -> Option<(PlanarReflector, planar_reflection::Plane)> {
        world
            .query::<(&PlanarReflector, &GlobalTransform)>()
            .iter()
            .next()
            .map(|(r, g)| {
                (
                    *r,
                    planar_reflection::Plane::from_point_normal(g.translation(), g.0.y_axis.truncate()),
                )
            })
    }

    /// Builds, before the first frame, the pipelines the scene's draws need with the
    /// current settings (in the camera view and the planar reflection), so the first
    /// frames do not stall on shader compilation, and (with room culling) the rooms'
    /// openings. Later frames build what a changed setting or material needs, once.
    pub fn prepare_variants(
        &mut self,
        gpu: &Gpu,
        world: &World,
        assets: &crate::assets::Assets,
        settings: &RenderSettings,
    ) -> Result<()> {
        // The extract step builds the camera view's; the mirrored view's follow, for every
        // draw the mirror could show from some camera.
        let inputs = self.extract(gpu, world, assets, settings, None)?;
        // The rooms' openings too, so the first frame does not pay for finding them.
        if Self::culls_rooms(settings) {
            self.room_graph(world, assets);
        }
        if inputs.reflector.is_some() {
            let mirrored = PlanarReflectionPass::frame_variant(inputs.frame);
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
        let [transmittance, radiance] = self.probe_bake.stats();
        [
            self.forward.stats(),
            self.planar.forward().stats(),
            transmittance,
            radiance,
        ]
        .into_iter()
        .fold(VariantStats::default(), |sum, p| VariantStats {
            pipelines: sum.pipelines + p.pipelines,
            build_ms: sum.build_ms + p.build_ms,
        })
    }

    /// Step 1 of a frame: what it draws, gathered from the world once. Plans the shadow
    /// maps, culls the draws to each view from `camera` (`visibility.rs`; no camera:
    /// every draw, to build every variant), uploads what the needed draws need on first
    /// use, writes their uniforms (with the probes and lights that reach each) and the
    /// probes', and builds the pipelines the frame's variants need that are not built yet.
    fn extract(
        &mut self,
        gpu: &Gpu,
        world: &World,
        assets: &crate::assets::Assets,
        settings: &RenderSettings,
        camera: Option<&CameraView>,
    ) -> Result<FrameInputs> {
        let (device, queue) = (&gpu.device, &gpu.queue);
        let lights = self.scene_lights(world);
        let unshadowed: Vec<GpuLight> = lights.iter().map(|(l, g)| GpuLight::new(l, g, None)).collect();
        let probes = self.frame_probes(queue, world, settings);
        let reflector = Self::reflector(world).filter(|_| settings.reflections.planar != PlanarMode::Off);
        let mirrored = camera
            .zip(reflector.as_ref())
            .map(|(c, (_, plane))| planar_reflection::mirrored_view(c, plane));
        let culling = settings.culling.frustum.then_some(camera).flatten();
        let rooms = match culling.filter(|_| Self::culls_rooms(settings)) {
            Some(camera) => RoomFilter::new(self.room_graph(world, assets), camera.position, &camera.view_proj()),
            None => RoomFilter::default(),
        };
        let shadow_plan = if settings.shadows.maps_on() {
            // Directional maps cover what the views see.
            let scene = crate::scene::world_bounds(world, assets);
            let receivers = camera.filter(|_| settings.shadows.fit_view).map(|c| {
                let views: Vec<Mat4> = std::iter::once(c.view_proj())
                    .chain(mirrored.map(|m| m.view_proj()))
                    .collect();
                visibility::seen_part(&scene, &views)
            });
            self.shadow_maps.plan(&lights, &scene, receivers.as_ref(), settings)
        } else {
            Vec::new()
        };
        let planned: Vec<ShadowView> = shadow_plan.iter().flatten().copied().collect();
        let views = FrameViews {
            camera: culling.map(|c| bounds::Frustum::from_view_proj(&c.view_proj())),
            rooms,
            mirror: mirrored
                .filter(|_| culling.is_some())
                .map(|m| bounds::Frustum::from_view_proj(&m.view_proj())),
            shadows: match culling {
                Some(_) => planned
                    .iter()
                    .map(|v| v.culling(settings.shadows.pcf_radius()))
                    .collect(),
                None => Vec::new(),
            },
        };
        let casts = shadow_casters(settings);
        let mirror_selects = PlanarReflectionPass::selects(settings);
        // Whether anything casts at all (culled or not): a frame whose casters are all
        // out of sight keeps its shadow maps, so its variants do not change.
        let mut any_caster = false;
        let mut unneeded = Unneeded::default();
        let draws = self.scene.prepare(
            device,
            queue,
            world,
            assets,
            ProbeChoice::Overlapping(&probes),
            &unshadowed,
            |d| {
                let caster = casts(d.shadow_role);
                any_caster |= caster;
                let needed = views.needs(&d.bounds, caster && !planned.is_empty());
                if !needed {
                    unneeded.all += 1;
                    unneeded.casters += u32::from(caster);
                    unneeded.mirrored += u32::from(mirrored.is_some() && mirror_selects(d.planar, d.mobility));
                }
                needed
            },
        );
        // Shadow maps only for lights that have something to cast a shadow.
        let maps_on = !planned.is_empty() && any_caster;
        let lights: Vec<GpuLight> = lights
            .iter()
            .enumerate()
            .map(|(i, (l, g))| {
                let layer = shadow_plan
                    .get(i)
                    .copied()
                    .flatten()
                    .filter(|_| maps_on)
                    .map(|v| v.layer);
                GpuLight::new(l, g, layer)
            })
            .collect();
        let shadow_views = if maps_on { planned } else { Vec::new() };
        let shadow_draws = (0..shadow_views.len())
            .map(|i| {
                let mut casters = ViewDraws::new(
                    &draws,
                    |d| casts(d.shadow_role),
                    |d| views.shadows.get(i).is_none_or(|s| views.shadow_needs(s, &d.bounds)),
                );
                casters.add_culled(unneeded.casters);
                casters
            })
            .collect();
        let mut camera_draws = ViewDraws::new(&draws, |_| true, |d| views.camera_sees(&d.bounds));
        camera_draws.add_culled(unneeded.all);
        // A mirrored view exists only with a camera and a reflector.
        let mirror = camera
            .zip(mirrored)
            .zip(reflector.as_ref())
            .map(|((c, m), (_, plane))| {
                let in_view = |d: &DrawItem| {
                    PlanarReflectionPass::in_front(plane, c.position, &d.bounds)
                        && views.mirror.as_ref().is_none_or(|f| f.intersects(&d.bounds))
                };
                let mut mirror_draws = ViewDraws::new(&draws, |d| mirror_selects(d.planar, d.mobility), in_view);
                mirror_draws.add_culled(unneeded.mirrored);
                (m, mirror_draws)
            });
        let frame = Self::frame_variant(settings, !probes.is_empty(), maps_on, reflector.is_some());
        self.forward.prepare_variants(device, frame, &draws)?;
        Ok(FrameInputs {
            draws,
            unneeded: unneeded.all,
            camera_draws,
            shadow_draws,
            mirror,
            lights,
            shadow_views,
            reflector,
            frame,
        })
    }

    /// Whether views skip the rooms no opening in view leads to.
    fn culls_rooms(settings: &RenderSettings) -> bool {
        settings.culling.frustum && settings.culling.rooms
    }

    /// The level's rooms and their openings, rebuilt when the static geometry or the
    /// probes changed (a switched door).
    fn room_graph(&mut self, world: &World, assets: &crate::assets::Assets) -> &rooms::RoomGraph {
        let key = rooms::graph_key(world);
        if self.rooms.as_ref().is_none_or(|(k, _)| *k != key) {
            let start = Instant::now();
            let graph = rooms::RoomGraph::build(world, assets);
            log::info!(
                "rooms: {} rooms, {} openings, found in {:.1} ms",
                graph.rooms.len(),
                graph.openings.len(),
                elapsed_ms(start)
            );
            self.rooms = Some((key, graph));
        }
        &self.rooms.as_ref().expect("built above").1
    }

    /// Renders one frame of `world` from `camera` into `output`. This function is the
    /// frame order.
    pub fn render(
        &mut self,
        gpu: &Gpu,
        world: &World,
        assets: &crate::assets::Assets,
        settings: &RenderSettings,
        camera: &CameraView,
        output: FrameOutput<'_>,
    ) -> Result<FrameCpuTimes> {
        gpu.check_lost()?;
        let (device, queue) = (&gpu.device, &gpu.queue);
        let mut cpu = FrameCpuTimes::default();
        self.tonemap.prepare_format(device, output.format)?;

        // 1. What the frame draws: the draws with their probes and lights, the lights
        //    with their shadow maps, the reflector, the shader features; the camera.
        let inputs = cpu.time(PREPARE, || {
            self.prepare(gpu, world, assets, settings, camera, output.size)
        })?;
        let targets = self.targets.as_ref().expect("made by prepare");
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        let ctx = PassContext {
            device,
            queue,
            profiler: Some(&self.profiler),
            scene: &self.scene,
            draws: &inputs.draws,
            lights: &inputs.lights,
            settings,
        };

        // 2. Shadow maps of the casters the shadow mode asks for: interior objects (LC
        //    shadows take the room's shell), or everything in `shadowmap` mode.
        //    Each map draws the casters whose shadow can be seen.
        let (shadow_maps, shadow_bytes) = cpu.time(ShadowMapPass::NAME, || match inputs.shadow_views.is_empty() {
            true => (None, 0),
            false => {
                let (maps, bytes) =
                    self.shadow_maps
                        .record(&ctx, &mut encoder, &inputs.shadow_views, &inputs.shadow_draws);
                (Some(maps), bytes)
            }
        });
        cpu.shadow_bytes = shadow_bytes;

        // 3. Planar reflection: the mirrored view of the first reflector, if any, lit by
        //    the probes and the shadow maps.
        let lit_by = EnvironmentInputs {
            probes: self.probes.bindings(),
            shadow_maps,
            planar: None,
        };
        let (planar, mirrored_variants) = cpu.time(PlanarReflectionPass::NAME, || {
            match (inputs.reflector, &inputs.mirror) {
                (Some((r, _)), Some((mirrored, mirror_draws))) => {
                    self.planar.prepare(device, output.size, r.resolution_scale);
                    let environment = self.environment.bind_group(device, lit_by.clone());
                    let (view, variants) =
                        self.planar
                            .record(&ctx, &mut encoder, environment, inputs.frame, mirrored, mirror_draws)?;
                    Ok::<_, EngineError>((Some(view), variants))
                }
                _ => Ok((None, 0)),
            }
        })?;

        // 4. Forward shading into HDR, with probes, shadow maps and the planar reflection.
        let environment = self
            .environment
            .bind_group(device, EnvironmentInputs { planar, ..lit_by });
        let sky = Vec3::from(settings.ambient.sky) * settings.ambient.intensity;
        let forward_view = ForwardView {
            view: &self.view,
            environment,
            frame: inputs.frame,
        };
        let hdr_target = targets.target(sky.extend(1.0).into());
        let camera_variants = cpu.time(ForwardPass::NAME, || {
            self.forward
                .record(&ctx, &mut encoder, hdr_target, forward_view, &inputs.camera_draws)
        });
        cpu.variants_in_use = camera_variants + mirrored_variants;
        cpu.draws = inputs.draw_counts();
        cpu.draws_unneeded = inputs.unneeded;

        // 5. Tone mapping into the output.
        cpu.time(TonemapPass::NAME, || {
            self.tonemap
                .record(&ctx, &mut encoder, &targets.hdr, output.view, output.format)
        });

        self.profiler.resolve_queries(&mut encoder);
        queue.submit([encoder.finish()]);
        if let Err(e) = self.profiler.end_frame() {
            log::warn!("profiler: {e}");
        }
        Ok(cpu)
    }

    /// Step 1 of a frame: extracts what it draws, writes the camera's uniforms and makes
    /// the frame's targets at `size`.
    fn prepare(
        &mut self,
        gpu: &Gpu,
        world: &World,
        assets: &crate::assets::Assets,
        settings: &RenderSettings,
        camera: &CameraView,
        size: (u32, u32),
    ) -> Result<FrameInputs> {
        // The camera view's samples: the setting's, or the most the adapter takes below it.
        let samples = [4, 2, 1]
            .into_iter()
            .filter(|n| *n <= settings.msaa.max(1))
            .find(|n| *n == 1 || self.sample_counts.contains(n))
            .unwrap_or(1);
        if samples != settings.msaa && !self.warned_samples {
            self.warned_samples = true;
            log::warn!(
                "msaa {}: the adapter does not take it; drawing with {samples}",
                settings.msaa
            );
        }
        self.forward.set_samples(&gpu.device, samples)?;
        let inputs = self.extract(gpu, world, assets, settings, Some(camera))?;
        self.view.write(
            &gpu.queue,
            &FrameUniforms::new(camera.view_proj(), camera.position, settings, &inputs.lights),
        );
        if self
            .targets
            .as_ref()
            .is_none_or(|t| t.size != size || t.samples != samples)
        {
            self.targets = Some(FrameTargets::new(&gpu.device, size, samples, "frame"));
        }
        Ok(inputs)
    }

    /// Renders one frame into a new offscreen target and reads it back (`game render`,
    /// screenshots, tests).
    pub fn render_image(
        &mut self,
        gpu: &Gpu,
        world: &World,
        assets: &crate::assets::Assets,
        settings: &RenderSettings,
        camera: &CameraView,
        size: (u32, u32),
    ) -> Result<image::RgbaImage> {
        let target = target::OffscreenTarget::new(&gpu.device, size);
        let output = FrameOutput {
            view: &target.view,
            format: target.format,
            size,
        };
        self.render(gpu, world, assets, settings, camera, output)?;
        target.read_rgba8(&gpu.device, &gpu.queue)
    }

    /// Sizes the probe atlas for `world`'s probes (slot i = i-th probe by name), in the
    /// formats `settings` asks for. Returns the probes in slot order. Reallocating loses
    /// baked contents: bake or upload after.
    pub fn configure_probes(
        &mut self,
        gpu: &Gpu,
        world: &World,
        settings: &RenderSettings,
    ) -> Vec<(Entity, ReflectionProbe)> {
        let probes = scene_probes(world);
        let refs: Vec<(Entity, &ReflectionProbe)> = probes.iter().map(|(e, p)| (*e, p)).collect();
        self.probes
            .configure(&gpu.device, &refs, ProbeFormats::of(settings.bake.format));
        probes
    }

    /// Bakes every probe of `world` from its static entities (and sizes the atlas to
    /// fit). Blocks until the GPU is done. Returns the number of probes baked.
    pub fn bake_probes(
        &mut self,
        gpu: &Gpu,
        world: &World,
        assets: &crate::assets::Assets,
        settings: &RenderSettings,
        progress: impl FnMut(usize, usize, &str),
    ) -> Result<usize> {
        let probes = self.configure_probes(gpu, world, settings);
        let all: Vec<Entity> = probes.iter().map(|(e, _)| *e).collect();
        self.bake_selected(gpu, world, assets, settings, &all, progress)?;
        Ok(all.len())
    }

    /// Bakes the probes `which` (already configured). Blocks until the GPU is done.
    pub fn bake_selected(
        &mut self,
        gpu: &Gpu,
        world: &World,
        assets: &crate::assets::Assets,
        settings: &RenderSettings,
        which: &[Entity],
        mut progress: impl FnMut(usize, usize, &str),
    ) -> Result<()> {
        gpu.check_lost()?;
        for (i, entity) in which.iter().enumerate() {
            let name = world
                .get::<&ReflectionProbe>(*entity)
                .map(|p| p.name.clone())
                .unwrap_or_default();
            progress(i, which.len(), &name);
            // One preparation serves the probe's steps: nothing else writes the draws in
            // between.
            let slot = self.probe_slot(world, *entity)?;
            let inputs = self.bake_inputs(gpu, world, assets, slot);
            for step in 0..probe_bake::BAKE_STEPS {
                self.record_bake_step(gpu, world, &inputs, settings, *entity, slot, step)?;
            }
            // One probe at a time: the face views are reused by the next bake.
            gpu.wait_idle();
        }
        self.poll_seen()?;
        progress(which.len(), which.len(), "");
        Ok(())
    }

    /// What the bound bake of `probe` saw, once known (after its bake's depths arrived,
    /// or from its bake file).
    pub fn seen(&self, probe: Entity) -> Option<&SeenDistances> {
        self.seen.get(&probe)
    }

    /// Records what the bake of `probe` loaded from a file saw.
    pub fn set_seen(&mut self, probe: Entity, seen: SeenDistances) {
        self.pending_seen.retain(|(e, _)| *e != probe);
        self.seen.insert(probe, seen);
    }

    /// Takes in the depths of finished bakes that have arrived. Returns whether none is
    /// still on its way (natively, after a wait for the GPU, never; in the browser, ask
    /// again on a later frame).
    pub fn poll_seen(&mut self) -> Result<bool> {
        let mut still = Vec::new();
        for (probe, mut pending) in std::mem::take(&mut self.pending_seen) {
            match pending.try_finish() {
                Some(seen) => {
                    self.seen.insert(probe, seen?);
                }
                None => still.push((probe, pending)),
            }
        }
        self.pending_seen = still;
        Ok(self.pending_seen.is_empty())
    }

    /// Whether the depths of `probe`'s latest bake are still on their way.
    pub fn seen_pending(&self, probe: Entity) -> bool {
        self.pending_seen.iter().any(|(e, _)| *e == probe)
    }

    /// Records and submits step `step` (of `probe_bake::BAKE_STEPS`) of a re-bake of the
    /// probe on entity `probe`, without waiting: the editor and play spread a re-bake over
    /// frames this way. The steps draw into the atlas's spare slot while frames go on
    /// sampling the probe's current bake; the last step swaps the two in one step and
    /// returns the probe's new slot, so no frame sees a half-updated cube or faces of two
    /// states. The draws are prepared anew each step, as the frames between steps rewrite
    /// them. The last step counts the bake in `bakes_done`.
    pub fn rebake_step(
        &mut self,
        gpu: &Gpu,
        world: &World,
        assets: &crate::assets::Assets,
        settings: &RenderSettings,
        probe: Entity,
        step: u32,
    ) -> Result<Option<u32>> {
        gpu.check_lost()?;
        self.probe_slot(world, probe)?;
        let spare = self
            .probes
            .spare_slot()
            .ok_or_else(|| EngineError::Device("the probe atlas has no spare slot".into()))?;
        let inputs = self.bake_inputs(gpu, world, assets, spare);
        self.record_bake_step(gpu, world, &inputs, settings, probe, spare, step)?;
        if step + 1 == probe_bake::BAKE_STEPS {
            self.probes.swap_in(probe, spare);
            return Ok(Some(spare));
        }
        Ok(None)
    }

    /// What a bake into atlas slot `slot` draws (`BakeInputs::gather`, which the bake
    /// key hashes too), uploaded. (Its faces cull by their frustums only: which rooms a
    /// face skips would depend on other probes' proxy boxes, which its bake key does not
    /// hash.)
    fn bake_inputs(&mut self, gpu: &Gpu, world: &World, assets: &crate::assets::Assets, slot: u32) -> BakeInputs {
        if world.query::<&Light>().iter().count() > MAX_LIGHTS && !self.warned_lights {
            log::warn!("more than {MAX_LIGHTS} lights in the scene; only the first {MAX_LIGHTS} are used");
            self.warned_lights = true;
        }
        let mut inputs = BakeInputs::gather(world, assets, slot, true);
        self.scene.upload(&gpu.device, &gpu.queue, assets, &mut inputs.draws);
        inputs
    }

    /// The atlas slot of the probe on entity `probe`.
    fn probe_slot(&self, world: &World, probe: Entity) -> Result<u32> {
        self.probes.slot(probe).ok_or_else(|| {
            let name = world
                .get::<&ReflectionProbe>(probe)
                .map(|p| p.name.clone())
                .unwrap_or_default();
            EngineError::Device(format!("probe `{name}` is not in the atlas"))
        })
    }

    /// Step `step` of the bake of `probe` into atlas slot `slot`.
    #[allow(clippy::too_many_arguments)]
    fn record_bake_step(
        &mut self,
        gpu: &Gpu,
        world: &World,
        inputs: &BakeInputs,
        settings: &RenderSettings,
        probe: Entity,
        slot: u32,
        step: u32,
    ) -> Result<()> {
        let desc = world
            .get::<&ReflectionProbe>(probe)
            .map(|p| (*p).clone())
            .map_err(|_| EngineError::Device("bake of an entity without a probe".into()))?;
        let ctx = PassContext {
            device: &gpu.device,
            queue: &gpu.queue,
            profiler: None,
            scene: &self.scene,
            draws: &inputs.draws,
            lights: &inputs.lights,
            settings,
        };
        self.probe_bake
            .bake_step(&ctx, &self.probes, &self.environment, &desc, slot, step)?;
        if step + 1 == probe_bake::BAKE_STEPS {
            self.bakes_done += 1;
            if let Some(depths) = self.probe_bake.read_depths(&gpu.device, &gpu.queue) {
                self.pending_seen.retain(|(e, _)| *e != probe);
                self.pending_seen.push((probe, depths));
            }
        }
        Ok(())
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
