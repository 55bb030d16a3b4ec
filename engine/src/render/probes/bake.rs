//! The renderer's bake API: sizes the probe atlas for a world's probes, bakes them
//! (all, a selection, or one step of a background re-bake into the spare slot), and keeps
//! what each bound bake saw (its depths, for the bake key) in its `BakeState`
//! (`bake_state.rs`). Inputs: the scene (its world, assets and settings: `SceneRef`);
//! outputs: the atlas's filled slots and the seen distances. The passes themselves are
//! `bake_pass.rs` (faces, transmittance, prefilter) and `store.rs` (packing into the
//! atlas).

use super::atlas::{AdapterFormats, ProbeFormats};
use super::bake_pass;
use super::bake_shadows::shadowed_lights;
use super::inputs::{bake_lights, face_rooms, BakeInputs};
use super::seen::SeenDistances;
use crate::components::scene_probes;
use crate::components::{Light, ReflectionProbe};
use crate::error::{EngineError, Result};
use crate::gpu::Gpu;
use crate::render::context::PassContext;
use crate::render::uniforms::{MAX_LIGHTS, NO_SHADOW_MAP};
use crate::render::Renderer;
use crate::scene::SceneRef;
use crate::settings::RenderSettings;
use hecs::{Entity, World};

impl Renderer {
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
        // Renderer::new refuses settings the adapter cannot hold; a scene edited to them
        // since keeps the atlas's formats rather than make a texture the device cannot hold.
        let formats = ProbeFormats::for_adapter(settings.bake.format, AdapterFormats::of(gpu)).unwrap_or_else(|why| {
            log::error!("{why}; keeping {:?}", self.probes.formats);
            self.probes.formats
        });
        self.probes.configure(&gpu.device, &refs, formats);
        probes
    }

    /// Bakes every probe of `world` from its static entities (and sizes the atlas to
    /// fit). Blocks until the GPU is done. Returns the number of probes baked.
    pub fn bake_probes(
        &mut self,
        gpu: &Gpu,
        scene: SceneRef<'_>,
        progress: impl FnMut(usize, usize, &str),
    ) -> Result<usize> {
        let probes = self.configure_probes(gpu, scene.world, scene.settings);
        let all: Vec<Entity> = probes.iter().map(|(e, _)| *e).collect();
        self.bake_selected(gpu, scene, &all, progress)?;
        Ok(all.len())
    }

    /// Bakes the probes `which` (already configured). Blocks until the GPU is done.
    pub fn bake_selected(
        &mut self,
        gpu: &Gpu,
        scene: SceneRef<'_>,
        which: &[Entity],
        mut progress: impl FnMut(usize, usize, &str),
    ) -> Result<()> {
        gpu.check_lost()?;
        let world = scene.world;
        for (i, entity) in which.iter().enumerate() {
            let name = world
                .get::<&ReflectionProbe>(*entity)
                .map(|p| p.name.clone())
                .unwrap_or_default();
            progress(i, which.len(), &name);
            // One preparation serves the probe's steps: nothing else writes the draws in
            // between.
            let slot = self.probe_slot(world, *entity)?;
            let inputs = self.bake_inputs(gpu, world, scene.assets, slot);
            for step in 0..bake_pass::BAKE_STEPS {
                self.record_bake_step(gpu, scene, &inputs, (*entity, slot), step)?;
            }
            // One probe at a time: the face views are reused by the next bake.
            gpu.wait_idle();
        }
        self.poll_seen()?;
        progress(which.len(), which.len(), "");
        Ok(())
    }

    /// Relights the probes `which` (baked, relit bakes or loaded with their surface
    /// bake) under `world`'s lights and the settings' ambient, each in one submission,
    /// drawing only the shadow maps of the lamps it shadows (`bake_shadows.rs`) where
    /// they changed. Blocks until the GPU is done. Counts each in `relights_done`.
    pub fn relight_probes(&mut self, gpu: &Gpu, scene: SceneRef<'_>, which: &[Entity]) -> Result<()> {
        gpu.check_lost()?;
        let lights = bake_lights(scene.world);
        for entity in which {
            self.relight_probe(gpu, scene, &lights, *entity)?;
        }
        gpu.wait_idle();
        Ok(())
    }

    /// Records and submits the relight of `probe` under `lights` without waiting (play
    /// relights a few probes a frame this way).
    pub fn relight_probe(
        &mut self,
        gpu: &Gpu,
        scene: SceneRef<'_>,
        lights: &[crate::render::uniforms::GpuLight],
        probe: Entity,
    ) -> Result<()> {
        let SceneRef {
            world,
            assets,
            settings,
        } = scene;
        let slot = self.probe_slot(world, probe)?;
        let desc = probe_of(world, probe, "relight")?;
        // The static draws, for the maps of the lamps it shadows (if any).
        let shadows_lamps = shadowed_lights(&desc, lights, settings)
            .iter()
            .any(|l| l.shadow_layer != NO_SHADOW_MAP);
        let inputs = shadows_lamps.then(|| self.bake_inputs(gpu, world, assets, slot));
        let draws = inputs.as_ref().map_or(&[][..], |i| &i.draws);
        let ctx = bake_context(gpu, &self.scene, (draws, lights), settings);
        self.bakes
            .pass_mut()
            .relight(&ctx, &self.probes, &self.environment, &desc, slot)?;
        self.relights_done += 1;
        Ok(())
    }

    /// How bakes make their radiance: relit from their surface bake (always, but for
    /// the tests that prove it equal to the forward bake, the plain path).
    pub fn set_radiance_bake(&mut self, how: bake_pass::RadianceBake) {
        self.bakes.pass_mut().radiance_bake = how;
    }

    /// Relights in shader variant `frame` instead of the bake's: only for the tests that
    /// show a relight that ignores the LC shadow, or shades otherwise, is caught.
    pub fn use_relight_variant(&mut self, gpu: &Gpu, frame: crate::render::variant::FrameVariant) -> Result<()> {
        let pass =
            super::relight::RelightPass::with_frame(&gpu.device, &self.scene.layouts, &self.environment.layout, frame)?;
        self.bakes.pass_mut().set_relight(pass);
        Ok(())
    }

    /// What the bound bake of `probe` saw, once known (after its bake's depths arrived,
    /// or from its bake file).
    pub fn seen(&self, probe: Entity) -> Option<&SeenDistances> {
        self.bakes.seen(probe)
    }

    /// Records what the bake of `probe` loaded from a file saw.
    pub fn set_seen(&mut self, probe: Entity, seen: SeenDistances) {
        self.bakes.set_seen(probe, seen);
    }

    /// Takes in the depths of finished bakes that have arrived. Returns whether none is
    /// still on its way (natively, after a wait for the GPU, never; in the browser, ask
    /// again on a later frame).
    pub fn poll_seen(&mut self) -> Result<bool> {
        self.bakes.poll()
    }

    /// Whether the depths of `probe`'s latest bake are still on their way.
    pub fn seen_pending(&self, probe: Entity) -> bool {
        self.bakes.pending(probe)
    }

    /// Records and submits step `step` (of `bake_pass::BAKE_STEPS`) of a re-bake of the
    /// probe on entity `probe`, without waiting: the editor and play spread a re-bake over
    /// frames this way. The steps draw into the atlas's spare slot while frames go on
    /// sampling the probe's current bake; the last step swaps the two in one step and
    /// returns the probe's new slot, so no frame sees a half-updated cube or faces of two
    /// states. The draws are prepared anew each step, as the frames between steps rewrite
    /// them. The last step counts the bake in `bakes_done`.
    pub fn rebake_step(&mut self, gpu: &Gpu, scene: SceneRef<'_>, probe: Entity, step: u32) -> Result<Option<u32>> {
        gpu.check_lost()?;
        self.probe_slot(scene.world, probe)?;
        let spare = self
            .probes
            .spare_slot()
            .ok_or_else(|| EngineError::Device("the probe atlas has no spare slot".into()))?;
        let inputs = self.bake_inputs(gpu, scene.world, scene.assets, spare);
        self.record_bake_step(gpu, scene, &inputs, (probe, spare), step)?;
        if step + 1 == bake_pass::BAKE_STEPS {
            self.probes.swap_in(probe, spare);
            return Ok(Some(spare));
        }
        Ok(None)
    }

    /// What a bake into atlas slot `slot` draws (`BakeInputs::gather`, which the bake
    /// key hashes too), uploaded. (Each face culls it to its frustum and rooms as it
    /// records: `inputs::face_rooms`.)
    fn bake_inputs(&mut self, gpu: &Gpu, world: &World, assets: &crate::assets::Assets, slot: u32) -> BakeInputs {
        if world.query::<&Light>().iter().count() > MAX_LIGHTS && !self.warned_lights {
            log::warn!("more than {MAX_LIGHTS} lights in the scene; only the first {MAX_LIGHTS} are used");
            self.warned_lights = true;
        }
        let mut inputs = BakeInputs::gather(world, assets, slot, true);
        self.scene.upload(&gpu.device, &gpu.queue, assets, &mut inputs.draws);
        inputs
    }

    /// The rooms bake faces cull to (`inputs::face_rooms`) under `settings`: the level's
    /// graph, kept built for the frames too, or none without room culling. What a
    /// [`BakeJudge`](super::key::BakeJudge) of this world's bakes takes.
    pub fn bake_rooms(&mut self, scene: SceneRef<'_>) -> &crate::render::rooms::RoomGraph {
        self.rooms.for_bakes(scene)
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
    fn record_bake_step(
        &mut self,
        gpu: &Gpu,
        scene: SceneRef<'_>,
        inputs: &BakeInputs,
        (probe, slot): (Entity, u32),
        step: u32,
    ) -> Result<()> {
        let settings = scene.settings;
        let desc = probe_of(scene.world, probe, "bake")?;
        let rooms = face_rooms(self.bake_rooms(scene), desc.bake_position, &settings.culling);
        let ctx = bake_context(gpu, &self.scene, (&inputs.draws, &inputs.lights), settings);
        self.bakes
            .pass_mut()
            .bake_step(&ctx, &self.probes, &self.environment, (&desc, &rooms), slot, step)?;
        if step + 1 == bake_pass::BAKE_STEPS {
            self.bakes_done += 1;
            if let Some(depths) = self.bakes.pass_mut().read_depths(&gpu.device, &gpu.queue) {
                self.bakes.expect_depths(probe, depths);
            }
        }
        Ok(())
    }
}

/// The probe on entity `probe`, for a `what` (bake or relight) of it.
fn probe_of(world: &World, probe: Entity, what: &str) -> Result<ReflectionProbe> {
    world
        .get::<&ReflectionProbe>(probe)
        .map(|p| (*p).clone())
        .map_err(|_| EngineError::Device(format!("{what} of an entity without a probe")))
}

/// The context a bake's or a relight's passes record in: no profiler (bakes are not
/// frame work), these draws and lights.
fn bake_context<'a>(
    gpu: &'a Gpu,
    scene: &'a crate::render::gpu_scene::GpuScene,
    (draws, lights): (
        &'a [crate::render::gpu_scene::DrawItem],
        &'a [crate::render::uniforms::GpuLight],
    ),
    settings: &'a RenderSettings,
) -> PassContext<'a> {
    PassContext {
        device: &gpu.device,
        queue: &gpu.queue,
        profiler: None,
        scene,
        draws,
        lights,
        settings,
    }
}
