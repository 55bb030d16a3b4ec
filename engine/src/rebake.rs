//! Background re-bakes: when the static scene changes during play (a switchable changes
//! state), the probes it affects are re-baked over the following frames within a time
//! budget per frame, one at a time, through the renderer's staged `rebake_step` (the old
//! bake stays bound until the new one swaps in). A probe is affected when the changed
//! entity's world bounds, before or after, meet its proxy or influence box grown by
//! [`REACH_MARGIN`], and its static geometry hash (`bake_hash::geometry_hash`: not the
//! lights, as a moving sun needs no bake) moved. Input: the world and its switches;
//! output: bake steps recorded into the renderer, and the count of finished re-bakes.
//! Dynamic objects are not in the hash, so they never start one.

use crate::assets::{Aabb, Assets};
use crate::bake_hash::geometry_hash;
use crate::components::{GlobalTransform, MeshHandle, ReflectionProbe};
use crate::error::Result;
use crate::gpu::Gpu;
use crate::render::probe_bake::BAKE_STEPS;
use crate::render::{scene_probes, Renderer};
use crate::settings::RenderSettings;
use hecs::{Entity, World};
use std::collections::HashMap;
use web_time::Instant;

/// How far outside a probe's proxy and influence boxes a change still re-bakes it
/// (metres): the proxy marks the inside of the room's walls, and a door or shutter sits
/// in the wall's thickness, or folds back against its outside.
pub const REACH_MARGIN: f32 = 1.0;

/// The re-bake in progress: which probe, towards which scene state, at which step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Job {
    probe: Entity,
    target: u64,
    step: u32,
}

/// Where the static scene changed since the probes were last compared with their bakes.
#[derive(Clone, Debug, Default)]
enum Changed {
    #[default]
    Nothing,
    /// These world regions (a switch's bounds before and after).
    Regions(Vec<Aabb>),
    /// Anywhere: every probe is compared.
    Anywhere,
}

#[derive(Debug, Default)]
pub struct Rebaker {
    /// Per probe, the geometry hash of the scene its bound bake was made from (or that
    /// it was judged current for: a change out of its reach).
    bound: HashMap<Entity, u64>,
    job: Option<Job>,
    /// Probes waiting for a re-bake after the running one, with their target hashes.
    queue: Vec<(Entity, u64)>,
    /// Hashing every static mesh is too costly to do every frame, so probes are
    /// compared with their bakes only after a change.
    changed: Changed,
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

    /// The static scene may have changed anywhere: compare every probe with its bake.
    pub fn changed(&mut self) {
        self.changed = Changed::Anywhere;
    }

    /// The static scene changed within `region` (world bounds): compare the probes that
    /// reach it with their bakes.
    pub fn changed_within(&mut self, region: Aabb) {
        match &mut self.changed {
            Changed::Anywhere => {}
            Changed::Regions(regions) => regions.push(region),
            Changed::Nothing => self.changed = Changed::Regions(vec![region]),
        }
    }

    /// Puts the switchable `entity` in `state` (`systems::set_switch`, then the
    /// hierarchy) and marks where it was and where it is now as changed. Returns whether
    /// anything changed.
    pub fn switch(&mut self, world: &mut World, assets: &Assets, entity: Entity, state: usize) -> bool {
        let before = entity_bounds(world, assets, entity);
        if !crate::systems::set_switch(world, entity, state) {
            return false;
        }
        crate::systems::propagate_transforms(world);
        self.changed_within(before);
        self.changed_within(entity_bounds(world, assets, entity));
        true
    }

    /// Whether a re-bake is running or due.
    pub fn busy(&mut self, world: &World, assets: &Assets) -> bool {
        self.compare(world, assets);
        self.job.is_some() || !self.queue.is_empty()
    }

    /// After a change: queues the probes in reach whose bake no longer matches the
    /// scene, restarts a running re-bake whose target moved, and drops one whose probe
    /// is current again. A probe out of the change's reach keeps its bake, now judged
    /// current.
    fn compare(&mut self, world: &World, assets: &Assets) {
        let changed = std::mem::take(&mut self.changed);
        if matches!(changed, Changed::Nothing) {
            return;
        }
        for (entity, probe) in scene_probes(world) {
            let in_reach = match &changed {
                Changed::Anywhere => true,
                Changed::Regions(regions) => regions.iter().any(|r| reaches(&probe, r)),
                Changed::Nothing => false,
            };
            let running = self.job.filter(|j| j.probe == entity);
            let queued = self.queue.iter().position(|(e, _)| *e == entity);
            if !in_reach && running.is_none() && queued.is_none() {
                continue;
            }
            let now = geometry_hash(world, assets, &probe);
            if self.bound.get(&entity) == Some(&now) {
                // Switched back to what is baked: nothing to do.
                if running.is_some() {
                    self.job = None;
                }
                if let Some(i) = queued {
                    self.queue.remove(i);
                }
            } else if !in_reach {
                // Out of reach of this change: a running or queued re-bake goes on.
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
        let probes: Vec<Entity> = scene_probes(world).into_iter().map(|(e, _)| e).collect();
        self.queue.retain(|(e, _)| probes.contains(e));
        if self.job.is_some_and(|j| !probes.contains(&j.probe)) {
            self.job = None;
        }
    }

    /// Runs bake steps until `budget_ms` is spent this frame (at least one step while a
    /// re-bake is due).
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
        self.compare(world, assets);
        loop {
            if self.job.is_none() && !self.queue.is_empty() {
                let (probe, target) = self.queue.remove(0);
                self.job = Some(Job { probe, target, step: 0 });
            }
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
            }
            if start.elapsed().as_secs_f32() * 1e3 >= budget_ms {
                return Ok(());
            }
        }
    }
}

/// Whether a change within `region` can alter `probe`'s bake (see [`REACH_MARGIN`]).
pub fn reaches(probe: &ReflectionProbe, region: &Aabb) -> bool {
    [&probe.proxy, &probe.influence]
        .iter()
        .any(|b| b.bounds().grown(REACH_MARGIN).intersects(region))
}

/// World bounds of `root`'s meshes and its descendants', hidden ones included.
pub fn entity_bounds(world: &World, assets: &Assets, root: Entity) -> Aabb {
    let mut out = Aabb::EMPTY;
    for e in crate::scene::with_descendants(world, root) {
        if let (Ok(mesh), Ok(global)) = (world.get::<&MeshHandle>(e), world.get::<&GlobalTransform>(e)) {
            out = out.union(&assets.mesh(*mesh).bounds.transformed(&global.0));
        }
    }
    out
}
