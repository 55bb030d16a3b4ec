//! Background re-bakes: when the static scene changes during play (a switchable changes
//! state), the probes whose bakes it changes are re-baked over the following frames
//! within a time budget per frame, one at a time, through the renderer's staged
//! `rebake_step` (the old bake stays bound until the new one swaps in).
//!
//! Which probes: those whose geometry key (`key.rs`: everything the bake reads but
//! the lights, as a moving sun needs no bake) moved, judged against what each bound
//! bake's point saw. So a switch re-bakes exactly the probes that see the switched
//! entity, in its old state or its new one, through any opening, however far outside
//! their boxes; a switch no bake point sees re-bakes nothing. Each judgement keeps its
//! visibility results (`key.rs`, `SeenMemo`), so the one after a switch tests only the
//! draws the switch moved, hid or showed. Input: the scene (`SceneRef`), the
//! renderer's bound bakes and what they saw; output: bake steps recorded into the
//! renderer, and the count of finished re-bakes. Dynamic objects are not in the key, so
//! they never start one.

use super::bake_pass::BAKE_STEPS;
use super::key::BakeJudge;
use super::seen_memo::SeenMemo;
use crate::components::scene_probes;
use crate::error::Result;
use crate::gpu::Gpu;
use crate::render::Renderer;
use crate::scene::SceneRef;
use hecs::{Entity, World};
use std::collections::HashMap;
use web_time::Instant;

/// The re-bake in progress: which probe, towards which scene state, at which step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Job {
    probe: Entity,
    target: u64,
    step: u32,
}

#[derive(Default)]
pub struct Rebaker {
    /// Per probe, the geometry key of its bound bake (or of the scene it was last judged
    /// current for), judged against what that bake saw.
    bound: HashMap<Entity, u64>,
    job: Option<Job>,
    /// Probes waiting for a re-bake after the running one, with their target keys.
    queue: Vec<(Entity, u64)>,
    /// Finished re-bakes whose bake point's depths have not arrived yet: their key is
    /// recorded when they do.
    finishing: Vec<Entity>,
    /// Judging every probe costs a pass over the static draws, so probes are compared
    /// with their bakes only after a change.
    changed: bool,
    /// What each bound bake's point was found to see, kept between judgements.
    memo: SeenMemo,
    /// Re-bakes finished (swapped in) so far.
    pub rebakes_done: u32,
    /// Re-bakes restarted because the scene changed again while they ran.
    pub restarts: u32,
}

impl Rebaker {
    /// Starts from the renderer's bound bakes, current for `world` as it is.
    pub fn new(renderer: &mut Renderer, scene: SceneRef<'_>) -> Rebaker {
        let mut rebaker = Rebaker::default();
        let rooms = renderer.bake_rooms(scene).clone();
        let judge = BakeJudge::surface_only(scene, &rooms);
        for (e, p) in scene_probes(scene.world) {
            if let Some(seen) = renderer.seen(e) {
                let key = judge.key_remembering((e, &p), seen, &mut rebaker.memo).surface;
                rebaker.bound.insert(e, key);
            }
        }
        rebaker
    }

    /// Draws tested against bakes' depths by this re-baker's judgements so far.
    pub fn draws_tested(&self) -> usize {
        self.memo.tested
    }

    /// The static scene may have changed: compare every probe with its bake.
    pub fn changed(&mut self) {
        self.changed = true;
    }

    /// Puts the switchable `entity` in `state` (`systems::set_switch`, then the
    /// hierarchy) and marks the scene changed. Returns whether anything changed.
    pub fn switch(&mut self, world: &mut World, entity: Entity, state: usize) -> bool {
        if !crate::systems::set_switch(world, entity, state) {
            return false;
        }
        crate::systems::propagate_transforms(world);
        self.changed();
        true
    }

    /// Whether a re-bake is running or due.
    pub fn busy(&mut self, renderer: &mut Renderer, scene: SceneRef<'_>) -> bool {
        self.compare(renderer, scene);
        self.job.is_some() || !self.queue.is_empty() || !self.finishing.is_empty()
    }

    /// After a change: queues the probes whose bake no longer matches the scene,
    /// restarts a running re-bake whose target moved, and drops one whose probe is
    /// current again.
    fn compare(&mut self, renderer: &mut Renderer, scene: SceneRef<'_>) {
        if !std::mem::take(&mut self.changed) {
            return;
        }
        let rooms = renderer.bake_rooms(scene).clone();
        let judge = BakeJudge::surface_only(scene, &rooms);
        let probes = scene_probes(scene.world);
        for (entity, probe) in &probes {
            let entity = *entity;
            // A bake without known depths is judged when they arrive.
            let Some(seen) = renderer.seen(entity) else {
                continue;
            };
            let now = judge.key_remembering((entity, probe), seen, &mut self.memo).surface;
            let running = self.job.filter(|j| j.probe == entity);
            let queued = self.queue.iter().position(|(e, _)| *e == entity);
            if self.bound.get(&entity) == Some(&now) {
                // Switched back to what is baked: nothing to do.
                if running.is_some() {
                    self.job = None;
                }
                if let Some(i) = queued {
                    self.queue.remove(i);
                }
            } else if let Some(job) = running {
                if job.target != now {
                    self.restarts += 1;
                    self.job = Some(Job {
                        target: now,
                        step: 0,
                        ..job
                    });
                }
            } else if let Some(i) = queued {
                self.queue[i].1 = now;
            } else {
                self.queue.push((entity, now));
            }
        }
        // Probes no longer in the scene.
        let present = |e: &Entity| probes.iter().any(|(p, _)| p == e);
        self.memo.keep_only(&probes.iter().map(|(e, _)| *e).collect::<Vec<_>>());
        self.queue.retain(|(e, _)| present(e));
        if self.job.is_some_and(|j| !present(&j.probe)) {
            self.job = None;
        }
    }

    /// Records the keys of finished re-bakes whose depths have arrived.
    fn finish(&mut self, renderer: &mut Renderer, scene: SceneRef<'_>) -> Result<()> {
        if self.finishing.is_empty() || !renderer.poll_seen()? {
            return Ok(());
        }
        let rooms = renderer.bake_rooms(scene).clone();
        let judge = BakeJudge::surface_only(scene, &rooms);
        for (entity, probe) in scene_probes(scene.world) {
            if let (true, Some(seen)) = (self.finishing.contains(&entity), renderer.seen(entity)) {
                let key = judge.key_remembering((entity, &probe), seen, &mut self.memo).surface;
                self.bound.insert(entity, key);
            }
        }
        // Only the finished probes' own keys depend on their new depths, and they are
        // recorded above against the world as it is: nothing else to judge.
        self.finishing.clear();
        Ok(())
    }

    /// Runs bake steps until `budget_ms` is spent this frame (at least one step while a
    /// re-bake is due).
    pub fn run(&mut self, renderer: &mut Renderer, gpu: &Gpu, scene: SceneRef<'_>, budget_ms: f32) -> Result<()> {
        let start = Instant::now();
        self.finish(renderer, scene)?;
        self.compare(renderer, scene);
        loop {
            if self.job.is_none() && !self.queue.is_empty() {
                let (probe, target) = self.queue.remove(0);
                self.job = Some(Job { probe, target, step: 0 });
            }
            let Some(job) = self.job.as_mut() else {
                return Ok(());
            };
            let finished = renderer.rebake_step(gpu, scene, job.probe, job.step)?;
            // The budget is of GPU work too: recording a step costs the CPU little.
            gpu.wait_idle();
            job.step += 1;
            if finished.is_some() || job.step >= BAKE_STEPS {
                self.bound.insert(job.probe, job.target);
                self.finishing.push(job.probe);
                self.job = None;
                self.rebakes_done += 1;
                self.finish(renderer, scene)?;
            }
            if start.elapsed().as_secs_f32() * 1e3 >= budget_ms {
                return Ok(());
            }
        }
    }
}
