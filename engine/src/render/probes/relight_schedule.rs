//! Relights during play: when the lights change (the sun's day cycle, a lamp moved or
//! switched, the ambient), every probe's radiance is out of date, and the schedule
//! relights a few a frame (`bake.relights_per_frame`), the one lit longest ago first,
//! nearer the camera among equals. A relight is one submission (`relight.rs`), so no
//! frame shows a half-relit probe; a probe shows at most the light of
//! `ceil(probes / budget)` frames ago.
//!
//! What changed is told by a fingerprint of what the relight reads besides the surface
//! bake: the frame's lights and the ambient. It is cheap (a few hundred bytes hashed a
//! frame), where the light key (`key.rs`) would walk every draw; it may ask for a relight
//! the light key would not (a light that reaches no probe moved), never miss one. A probe
//! whose slot changed (a background re-bake swapped in) is relit too: its bake was lit
//! with the lights of the frame it finished in.
//!
//! Inputs: the world (lights, probes), the settings, the camera position. Output: relights
//! recorded into the renderer, and their count.

use super::inputs::bake_lights;
use super::key::Fnv;
use crate::components::scene_probes;
use crate::error::Result;
use crate::gpu::Gpu;
use crate::render::Renderer;
use crate::scene::SceneRef;
use crate::settings::RenderSettings;
use glam::Vec3;
use hecs::{Entity, World};
use std::collections::HashMap;

/// What a probe's radiance was last lit with: the lights' fingerprint, its slot then,
/// and the frame.
#[derive(Clone, Copy, Debug)]
struct Lit {
    lights: u64,
    slot: u32,
    frame: u64,
}

#[derive(Debug, Default)]
pub struct RelightSchedule {
    lit: HashMap<Entity, Lit>,
    frame: u64,
    /// Relights made so far.
    pub relights_done: u32,
}

/// The fingerprint of the lights and ambient a relight of `world` would read.
pub fn lights_fingerprint(world: &World, settings: &RenderSettings) -> u64 {
    let mut h = Fnv::default();
    for light in bake_lights(world) {
        h.bytes(bytemuck::bytes_of(&light));
    }
    let a = &settings.ambient;
    h.f32s(&a.sky).f32s(&a.ground).f32s(&[a.intensity]);
    h.finish()
}

impl RelightSchedule {
    /// Starts with every probe in the atlas lit as `world` is now (after its load or bake).
    pub fn new(renderer: &Renderer, world: &World, settings: &RenderSettings) -> Self {
        let lights = lights_fingerprint(world, settings);
        let lit = scene_probes(world)
            .iter()
            .filter_map(|(e, _)| {
                renderer
                    .probes
                    .slot(*e)
                    .map(|slot| (*e, Lit { lights, slot, frame: 0 }))
            })
            .collect();
        RelightSchedule {
            lit,
            ..Default::default()
        }
    }

    /// The probes whose radiance is out of date, in the order they are relit.
    fn due(&self, renderer: &Renderer, world: &World, lights: u64, camera: Vec3) -> Vec<(Entity, u32)> {
        let mut due: Vec<(Entity, u32, u64, f32)> = scene_probes(world)
            .iter()
            .filter_map(|(e, p)| {
                let slot = renderer.probes.slot(*e)?;
                let lit = self.lit.get(e);
                let current = lit.is_some_and(|l| l.lights == lights && l.slot == slot);
                (!current).then(|| (*e, slot, lit.map_or(0, |l| l.frame), p.bake_position.distance(camera)))
            })
            .collect();
        due.sort_by(|a, b| a.2.cmp(&b.2).then(a.3.total_cmp(&b.3)));
        due.into_iter().map(|(e, slot, _, _)| (e, slot)).collect()
    }

    /// Relights up to `settings.bake.relights_per_frame` out-of-date probes this frame.
    /// Returns how many it relit.
    pub fn run(&mut self, renderer: &mut Renderer, gpu: &Gpu, scene: SceneRef<'_>, camera: Vec3) -> Result<usize> {
        let (world, settings) = (scene.world, scene.settings);
        self.frame += 1;
        let budget = settings.bake.relights_per_frame as usize;
        if budget == 0 {
            return Ok(0);
        }
        let fingerprint = lights_fingerprint(world, settings);
        let due = self.due(renderer, world, fingerprint, camera);
        if due.is_empty() {
            return Ok(0);
        }
        let lights = bake_lights(world);
        let mut done = 0;
        for (entity, slot) in due.into_iter().take(budget) {
            renderer.relight_probe(gpu, scene, &lights, entity)?;
            self.lit.insert(
                entity,
                Lit {
                    lights: fingerprint,
                    slot,
                    frame: self.frame,
                },
            );
            done += 1;
        }
        self.relights_done += done as u32;
        Ok(done)
    }
}
