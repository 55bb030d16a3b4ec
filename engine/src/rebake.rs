//! Background re-bakes: when the static scene changes during play (a switchable changes
//! state), the probes whose static geometry hash moved (`bake_hash::geometry_hash`: not
//! the lights, as a moving sun needs no bake) are re-baked over the following frames
//! within a time budget per frame, one at a time, through the renderer's staged
//! `rebake_step` (the old bake stays bound until the new one swaps in). Input: the world
//! each frame; output: bake steps recorded into the renderer, and the count of finished
//! re-bakes. Dynamic objects are not in the hash, so they never start one.

use crate::assets::Assets;
use crate::bake_hash::geometry_hash;
use crate::error::Result;
use crate::gpu::Gpu;
use crate::render::probe_bake::BAKE_STEPS;
use crate::render::{scene_probes, Renderer};
use crate::settings::RenderSettings;
use hecs::{Entity, World};
use std::collections::HashMap;
use std::time::Instant;

/// The re-bake in progress: which probe, towards which scene state, at which step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Job {
    probe: Entity,
    target: u64,
    step: u32,
}

#[derive(Debug, Default)]
pub struct Rebaker {
    /// Per probe, the geometry hash of the scene its bound bake was made from.
    bound: HashMap<Entity, u64>,
    job: Option<Job>,
    /// The static scene may have changed since the probes were last compared with their
    /// bakes: hashing every static mesh is too costly to do every frame, so it is done
    /// only after [`Rebaker::changed`] (and after a re-bake, for the next stale probe).
    unchecked: bool,
    /// Re-bakes finished (swapped in) so far.
    pub rebakes_done: u32,
    /// Re-bakes restarted because the scene changed again while they ran.
    pub restarts: u32,
}

impl Rebaker {
    /// Starts from bakes that are current for `world` as it is.
    pub fn new(world: &World, assets: &Assets) -> Rebaker {
        let bound = scene_probes(world)
            .iter()
            .map(|(e, p)| (*e, geometry_hash(world, assets, p)))
            .collect();
        Rebaker {
            bound,
            ..Rebaker::default()
        }
    }

    /// The static scene changed (a switch): compare the probes with their bakes again.
    pub fn changed(&mut self) {
        self.unchecked = true;
    }

    /// Whether a re-bake is running or waiting.
    pub fn busy(&self, world: &World, assets: &Assets) -> bool {
        self.job.is_some() || (self.unchecked && self.next_stale(world, assets).is_some())
    }

    /// The first probe (in slot order) whose bound bake no longer matches the scene.
    fn next_stale(&self, world: &World, assets: &Assets) -> Option<(Entity, u64)> {
        scene_probes(world).iter().find_map(|(e, p)| {
            let now = geometry_hash(world, assets, p);
            (self.bound.get(e) != Some(&now)).then_some((*e, now))
        })
    }

    /// Runs bake steps until `budget_ms` is spent this frame (at least one step while a
    /// re-bake is due). A running re-bake whose target state changed meanwhile restarts
    /// for the latest state; one whose probe is current again stops.
    pub fn run(
        &mut self,
        renderer: &mut Renderer,
        gpu: &Gpu,
        world: &World,
        assets: &Assets,
        settings: &RenderSettings,
        budget_ms: f32,
    ) -> Result<()> {
        let start = Instant::now();
        loop {
            if !self.unchecked && self.job.is_none() {
                return Ok(());
            }
            if let Some(job) = self.job.filter(|_| self.unchecked) {
                let probe = scene_probes(world).into_iter().find(|(e, _)| *e == job.probe);
                let now = probe.map(|(_, p)| geometry_hash(world, assets, &p));
                match now {
                    None => self.job = None,
                    Some(h) if self.bound.get(&job.probe) == Some(&h) => self.job = None,
                    Some(h) if h != job.target => {
                        self.restarts += 1;
                        self.job = Some(Job {
                            target: h,
                            step: 0,
                            ..job
                        });
                    }
                    Some(_) => {}
                }
            }
            if self.job.is_none() {
                self.job = self
                    .next_stale(world, assets)
                    .map(|(probe, target)| Job { probe, target, step: 0 });
            }
            self.unchecked = false;
            let Some(job) = self.job.as_mut() else {
                return Ok(());
            };
            let finished = renderer.rebake_step(gpu, world, assets, settings, job.probe, job.step)?;
            // The budget is of GPU work too: recording a step costs the CPU little.
            gpu.wait_idle();
            job.step += 1;
            if finished.is_some() || job.step >= BAKE_STEPS {
                self.bound.insert(job.probe, job.target);
                self.job = None;
                self.rebakes_done += 1;
                // Another probe may be stale too.
                self.unchecked = true;
            }
            if start.elapsed().as_secs_f32() * 1e3 >= budget_ms {
                return Ok(());
            }
        }
    }
}
