//! A scene loaded for a run and its renderer, shared by every mode of the game (play,
//! render, bench, bake, edit): the scene file with `--set` overrides, its cameras, and a
//! renderer whose probes are loaded from their bakes or baked when stale.

use super::bad_input::BadInput;
use anyhow::{anyhow, Result};
use engine::components::{Name, Switchable};
use engine::gpu::Gpu;
use engine::hecs::Entity;
use engine::render::probes::cache::{self, ProbeStatus};
use engine::render::probes::rebake::Rebaker;
use engine::render::{CameraView, Renderer};
use engine::scene::Scene;
use std::path::Path;
use std::time::Instant;

/// Loads the scene named on the command line, with `--set` overrides applied.
pub fn load_scene(scene: &Path, overrides: &[String]) -> Result<Scene> {
    let mut scene = Scene::load(scene)?;
    scene.settings.apply_overrides(overrides)?;
    Ok(scene)
}

pub use game::play::session::find_camera;

/// The view from `camera` (or the first camera) at `aspect`.
pub fn camera_view(scene: &Scene, camera: Option<&str>, aspect: f32) -> Result<CameraView> {
    let entity = find_camera(scene, camera)?;
    CameraView::of_entity(&scene.world, entity, aspect).ok_or_else(|| anyhow!("camera entity has no transform"))
}

/// The switches `NAME=STATE` names (as `render --switch` takes them), as (entity, state
/// index), not made yet; errors name the scene, the switch and the states it has.
pub fn switches_named(scene: &Scene, switches: &[String]) -> Result<Vec<(Entity, usize)>> {
    switches
        .iter()
        .map(|arg| {
            let (name, state) = arg
                .split_once('=')
                .ok_or_else(|| BadInput(format!("--switch `{arg}`: expected NAME=STATE")))?;
            switch_target(scene, name, state)
        })
        .collect()
}

/// The switchable `name` and the index of its state `state`.
pub fn switch_target(scene: &Scene, name: &str, state: &str) -> Result<(Entity, usize)> {
    let (entity, switchable) = switchable_named(scene, name)?;
    Ok((entity, state_named(scene, name, &switchable, state)?))
}

/// Makes `switches` on `scene` as play makes them: through play's background re-baker
/// (`engine::render::probes::rebake`), run to its end, which re-bakes into `renderer` (holding the bakes
/// of the scene before the switches) exactly the probes whose bakes the switches change,
/// by the one judgement of bakes. So a switched render shows what play shows once its
/// re-bake is done.
pub fn switch_as_play(
    renderer: &mut Renderer,
    gpu: &Gpu,
    scene: &mut Scene,
    switches: &[(Entity, usize)],
) -> Result<()> {
    let mut rebaker = Rebaker::new(renderer, scene.by_ref());
    for (entity, state) in switches {
        rebaker.switch(&mut scene.world, *entity, *state);
    }
    let mut runs = 0;
    while rebaker.busy(renderer, scene.by_ref()) {
        rebaker.run(renderer, gpu, scene.by_ref(), f32::INFINITY)?;
        runs += 1;
        anyhow::ensure!(
            runs < 10_000,
            "{}: the re-bake after the switches does not end",
            scene.path.display()
        );
    }
    Ok(())
}

/// A renderer for `scene` with its current bakes loaded and the others baked in memory:
/// nothing is written (`game check` without `--bake`).
pub fn renderer_without_writing(gpu: &Gpu, scene: &Scene, format: wgpu::TextureFormat) -> Result<Renderer> {
    let mut renderer = Renderer::new(gpu, format, &scene.settings)?;
    let (_, stale) = cache::load_current(&mut renderer, gpu, scene, &cache::bake_dir(&scene.path), false);
    cache::bake_stale(&mut renderer, gpu, scene, &stale, |_, _, _| {})?;
    Ok(renderer)
}

/// The switchable entity called `name`, or an error naming the scene.
pub fn switchable_named(scene: &Scene, name: &str) -> Result<(engine::hecs::Entity, Switchable)> {
    scene
        .world
        .query::<(engine::hecs::Entity, &Name, &Switchable)>()
        .iter()
        .find(|(_, n, _)| n.0 == name)
        .map(|(e, _, s)| (e, s.clone()))
        .ok_or_else(|| {
            let mut names: Vec<String> = scene
                .world
                .query::<(&Name, &Switchable)>()
                .iter()
                .map(|(n, _)| n.0.clone())
                .collect();
            names.sort();
            anyhow::Error::new(BadInput(format!(
                "{}: no switchable entity named `{name}` (switchables: {})",
                scene.path.display(),
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            )))
        })
}

/// The index of `switchable`'s state `state`, or an error naming the states it has.
pub fn state_named(scene: &Scene, name: &str, switchable: &Switchable, state: &str) -> Result<usize> {
    switchable.state(state).ok_or_else(|| {
        let names: Vec<&str> = switchable.states.iter().map(|s| s.name.as_str()).collect();
        anyhow::Error::new(BadInput(format!(
            "{}: `{name}` has no state `{state}` (states: {})",
            scene.path.display(),
            names.join(", ")
        )))
    })
}

/// A renderer for `scene` after `switches`: the scene's bakes as loaded (from their
/// files, or baked and written), then the switches made as play makes them
/// ([`switch_as_play`]). Makes the switches on `scene`.
pub fn switched_renderer(
    gpu: &Gpu,
    scene: &mut Scene,
    switches: &[(Entity, usize)],
    format: wgpu::TextureFormat,
) -> Result<Renderer> {
    let mut renderer = Renderer::new(gpu, format, &scene.settings)?;
    sync_bakes(&mut renderer, gpu, scene, &cache::bake_dir(&scene.path), false)?;
    switch_as_play(&mut renderer, gpu, scene, switches)?;
    renderer.prepare_variants(gpu, scene.by_ref())?;
    Ok(renderer)
}

/// A renderer for `scene` writing `format`, with the scene's probes loaded from their
/// bake files, or baked (with a progress bar) and written when missing or stale.
pub fn scene_renderer(gpu: &Gpu, scene: &Scene, format: wgpu::TextureFormat) -> Result<Renderer> {
    let mut renderer = Renderer::new(gpu, format, &scene.settings)?;
    sync_bakes(&mut renderer, gpu, scene, &cache::bake_dir(&scene.path), false)?;
    renderer.prepare_variants(gpu, scene.by_ref())?;
    Ok(renderer)
}

/// For the commands whose work is the bake files (`bake`, `check --bake`): an error when
/// a probe of `report` was baked but could not be written to `dir`.
pub fn require_written(report: &[(String, ProbeStatus)], dir: &Path) -> Result<()> {
    match report.iter().find_map(|(name, s)| match s {
        ProbeStatus::Unsaved(_, error) => Some((name, error)),
        _ => None,
    }) {
        Some((name, error)) => Err(anyhow!(
            "probe `{name}`: the bake could not be written to {}: {error}",
            dir.display()
        )),
        None => Ok(()),
    }
}

/// The start-up bakes' progress bar on stderr, shown once there is a probe to bake.
pub struct BakeProgress(indicatif::ProgressBar);

impl BakeProgress {
    pub fn new() -> BakeProgress {
        BakeProgress(
            indicatif::ProgressBar::hidden().with_style(
                indicatif::ProgressStyle::with_template("baking probes {bar:30} {pos}/{len} {msg}")
                    .expect("static template"),
            ),
        )
    }

    /// `done` of `total` probes baked, `name` the one under way.
    pub fn show(&self, done: usize, total: usize, name: &str) {
        let bar = &self.0;
        if total > 0 && bar.is_hidden() {
            bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
        }
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        bar.set_message(name.to_string());
    }

    pub fn finish(self) {
        self.0.finish_and_clear();
    }
}

/// Says on stderr what the start-up bakes did (begun at `start`): the probes baked but
/// not written, relit, and baked into `dir`.
pub fn report_bakes(report: &[(String, ProbeStatus)], dir: &Path, start: Instant) {
    let baked = report.iter().filter(|(_, s)| s.baked()).count();
    for (name, status) in report {
        if let ProbeStatus::Unsaved(_, error) = status {
            eprintln!("warning: probe `{name}` was baked but not written ({error}); this run uses it from memory");
        }
    }
    let relit: Vec<String> = report
        .iter()
        .filter_map(|(name, s)| match s {
            ProbeStatus::Relit(why) => Some(format!("`{name}` ({why})")),
            _ => None,
        })
        .collect();
    if !relit.is_empty() {
        eprintln!("relit {} probe(s) at load: {}", relit.len(), relit.join(", "));
    }
    if baked > 0 {
        eprintln!(
            "baked {baked} probe(s) in {:.2} s into {}",
            start.elapsed().as_secs_f64(),
            dir.display()
        );
    }
}

/// Brings the probes up to date with a progress bar; says what was baked and why.
pub fn sync_bakes(
    renderer: &mut Renderer,
    gpu: &Gpu,
    scene: &Scene,
    dir: &Path,
    force: bool,
) -> Result<Vec<(String, ProbeStatus)>> {
    let bar = BakeProgress::new();
    let start = Instant::now();
    let report =
        engine::render::probes::startup::sync_probes(renderer, gpu, scene, dir, force, |done, total, name| {
            bar.show(done, total, name)
        })?;
    bar.finish();
    report_bakes(&report, dir, start);
    Ok(report)
}
