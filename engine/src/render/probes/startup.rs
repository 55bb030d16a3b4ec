//! A scene's probes brought up to date at start-up, one probe a step: the current bakes
//! loaded (those of other lights relit and, natively, written back), then each stale
//! probe baked and what its bake point saw read back, and (natively) the files of all
//! written. A
//! shell that must yield between probes (the browser, whose read-backs arrive on its
//! event loop) calls [`StartupBakes::step`] once a frame; [`sync_probes`] runs the same
//! steps through. Input: the renderer, the scene and its bake folder; output: what each
//! probe's bake now is ([`ProbeStatus`]).

use super::cache::{load_current, save_probe, save_relit, ProbeStatus, StaleProbe};
use super::key::BakeJudge;
use crate::components::ReflectionProbe;
use crate::error::Result;
use crate::render::Renderer;
use crate::scene::Scene;
use std::path::{Path, PathBuf};
use web_time::{Duration, Instant};

/// The start-up bakes of one scene, in progress.
pub struct StartupBakes {
    dir: PathBuf,
    report: Vec<(String, ProbeStatus)>,
    to_bake: Vec<StaleProbe>,
    /// The probe of `to_bake` the next step works on.
    next: usize,
    /// Whether `to_bake[next]` is baked and waits for its seen depths.
    waiting: bool,
    /// Time on the GPU bakes, and on writing them.
    baking: Duration,
    writing: Duration,
}

/// What a step did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// A probe was baked and is done with.
    Baked,
    /// A probe is baked, and what its bake point saw is still on its way back: step
    /// again on a later frame.
    Waiting,
    /// Nothing is left to bake.
    Done,
}

impl StartupBakes {
    /// Sizes the atlas, loads every current bake from `dir` (none with `force`), relights
    /// those of other lights and writes their radiance back, and lists the probes to bake.
    pub fn begin(renderer: &mut Renderer, gpu: &crate::gpu::Gpu, scene: &Scene, dir: &Path, force: bool) -> Self {
        let (mut report, to_bake) = load_current(renderer, gpu, scene, dir, force);
        save_relit(renderer, gpu, scene, dir, &mut report);
        StartupBakes {
            dir: dir.to_path_buf(),
            report,
            to_bake,
            next: 0,
            waiting: false,
            baking: Duration::ZERO,
            writing: Duration::ZERO,
        }
    }

    /// The probe the next step bakes, with how many were baked before it and the count
    /// to bake; none once all are.
    pub fn next(&self) -> Option<(usize, usize, &StaleProbe)> {
        self.to_bake.get(self.next).map(|p| (self.next, self.to_bake.len(), p))
    }

    /// Bakes the next probe, or takes in its seen depths if they are on their way; once
    /// the last probe's are in, every bake made is written (natively) and reported.
    pub fn step(&mut self, renderer: &mut Renderer, gpu: &crate::gpu::Gpu, scene: &Scene) -> Result<Step> {
        let Some(probe) = self.to_bake.get(self.next) else {
            return Ok(Step::Done);
        };
        if !self.waiting {
            let start = Instant::now();
            renderer.bake_selected(gpu, scene.by_ref(), &[probe.entity], |_, _, _| {})?;
            self.baking += start.elapsed();
            self.waiting = true;
        }
        if !renderer.poll_seen()? {
            return Ok(Step::Waiting);
        }
        self.next += 1;
        self.waiting = false;
        if self.next == self.to_bake.len() {
            let start = Instant::now();
            self.save_all(renderer, gpu, scene);
            self.writing += start.elapsed();
        }
        Ok(Step::Baked)
    }

    /// Writes the bakes made where the scene's bakes live (natively), with one judge for
    /// all (the scene does not change while they bake), and reports each: a folder that
    /// cannot take one costs the next run a bake, not this run its frame.
    fn save_all(&mut self, renderer: &mut Renderer, gpu: &crate::gpu::Gpu, scene: &Scene) {
        let baked = |p: &StaleProbe| (p.name.clone(), ProbeStatus::Baked(p.why.clone()));
        if !crate::files::BAKES_PERSIST {
            self.report.extend(self.to_bake.iter().map(baked));
            return;
        }
        let rooms = renderer.bake_rooms(scene.by_ref()).clone();
        let judge = BakeJudge::new(scene.by_ref(), &rooms);
        for probe in &self.to_bake {
            let Ok(desc) = scene.world.get::<&ReflectionProbe>(probe.entity).map(|p| (*p).clone()) else {
                self.report.push(baked(probe));
                continue;
            };
            match save_probe(renderer, gpu, &judge, (probe.entity, &desc), &self.dir) {
                Ok(()) => self.report.push(baked(probe)),
                Err(e) => {
                    log::warn!("probe `{}`: baked, but not written: {e}", probe.name);
                    let status = ProbeStatus::Unsaved(probe.why.clone(), e.to_string());
                    self.report.push((probe.name.clone(), status));
                }
            }
        }
    }

    /// What each probe's bake is: loaded, relit, baked (and written, or why not).
    pub fn finish(self) -> Vec<(String, ProbeStatus)> {
        if !self.to_bake.is_empty() {
            log::info!(
                "baked {} probe(s) in {:.1} ms on the GPU, then wrote them in {:.1} ms",
                self.next,
                self.baking.as_secs_f64() * 1e3,
                self.writing.as_secs_f64() * 1e3
            );
        }
        self.report
    }
}

/// Loads the scene's current bakes from `dir` (none with `force`), relights those of
/// other lights, bakes the rest and writes what it made (natively); `progress` is told
/// each probe as it starts (done, total, name) and the end. Returns each probe's status.
pub fn sync_probes(
    renderer: &mut Renderer,
    gpu: &crate::gpu::Gpu,
    scene: &Scene,
    dir: &Path,
    force: bool,
    mut progress: impl FnMut(usize, usize, &str),
) -> Result<Vec<(String, ProbeStatus)>> {
    let mut bakes = StartupBakes::begin(renderer, gpu, scene, dir, force);
    let total = bakes.to_bake.len();
    while let Some((done, total, probe)) = bakes.next() {
        progress(done, total, &probe.name);
        // Natively a bake's depths are back when it returns; the loop holds either way.
        while bakes.step(renderer, gpu, scene)? == Step::Waiting {}
    }
    if total > 0 {
        progress(total, total, "");
    }
    Ok(bakes.finish())
}
