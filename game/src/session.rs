//! A scene loaded for a run and its renderer, shared by every mode of the game (play,
//! render, bench, bake, edit): the scene file with `--set` overrides, its cameras, and a
//! renderer whose probes are loaded from their bakes or baked when stale.

use anyhow::{anyhow, Result};
use engine::components::{Name, Switchable};
use engine::gpu::Gpu;
use engine::probe_cache::{self, ProbeStatus};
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

/// The camera entity named `camera` (or the first camera), or an error naming the scene
/// and the cameras it has.
pub fn find_camera(scene: &Scene, camera: Option<&str>) -> Result<engine::hecs::Entity> {
    scene.camera(camera).ok_or_else(|| match camera {
        Some(name) => anyhow!(
            "{}: no camera named `{name}` (cameras: {})",
            scene.path.display(),
            scene.camera_names().join(", ")
        ),
        None => anyhow!("{}: the scene has no camera", scene.path.display()),
    })
}

/// The view from `camera` (or the first camera) at `aspect`.
pub fn camera_view(scene: &Scene, camera: Option<&str>, aspect: f32) -> Result<CameraView> {
    let entity = find_camera(scene, camera)?;
    CameraView::of_entity(&scene.world, entity, aspect).ok_or_else(|| anyhow!("camera entity has no transform"))
}

/// Puts switchables in the named states (`NAME=STATE`, as `render --switch` takes them)
/// and resolves the hierarchy; errors name the scene, the switch and the states it has.
/// Returns whether any entity changed.
pub fn apply_switches(scene: &mut Scene, switches: &[String]) -> Result<bool> {
    let mut changed = false;
    for arg in switches {
        let (name, state) = arg
            .split_once('=')
            .ok_or_else(|| anyhow!("--switch `{arg}`: expected NAME=STATE"))?;
        changed |= switch_named(scene, name, state)?;
    }
    engine::systems::propagate_transforms(&mut scene.world);
    Ok(changed)
}

/// Puts the switchable `name` in its state `state` (without resolving the hierarchy).
pub fn switch_named(scene: &mut Scene, name: &str, state: &str) -> Result<bool> {
    let (entity, switchable) = switchable_named(scene, name)?;
    let index = state_named(scene, name, &switchable, state)?;
    Ok(engine::systems::set_switch(&mut scene.world, entity, index))
}

/// The switchable entity called `name`, or an error naming the scene.
pub fn switchable_named(scene: &Scene, name: &str) -> Result<(engine::hecs::Entity, Switchable)> {
    scene
        .world
        .query::<(engine::hecs::Entity, &Name, &Switchable)>()
        .iter()
        .find(|(_, n, _)| n.0 == name)
        .map(|(e, _, s)| (e, s.clone()))
        .ok_or_else(|| anyhow!("{}: no switchable entity named `{name}`", scene.path.display()))
}

/// The index of `switchable`'s state `state`, or an error naming the states it has.
pub fn state_named(scene: &Scene, name: &str, switchable: &Switchable, state: &str) -> Result<usize> {
    switchable.state(state).ok_or_else(|| {
        let names: Vec<&str> = switchable.states.iter().map(|s| s.name.as_str()).collect();
        anyhow!(
            "{}: `{name}` has no state `{state}` (states: {})",
            scene.path.display(),
            names.join(", ")
        )
    })
}

/// A renderer for a scene whose switchables may be out of their initial states: the bake
/// files hold the scene as loaded, so its probes are baked in memory (nothing written).
pub fn switched_renderer(gpu: &Gpu, scene: &Scene, format: wgpu::TextureFormat) -> Result<Renderer> {
    let mut renderer = Renderer::new(gpu, format, &scene.settings)?;
    renderer.bake_probes(gpu, &scene.world, &scene.assets, &scene.settings, |_, _, _| {})?;
    renderer.prepare_variants(gpu, &scene.world, &scene.assets, &scene.settings)?;
    Ok(renderer)
}

/// A renderer for `scene` writing `format`, with the scene's probes loaded from their
/// bake files, or baked (with a progress bar) and written when missing or stale.
pub fn scene_renderer(gpu: &Gpu, scene: &Scene, format: wgpu::TextureFormat) -> Result<Renderer> {
    let mut renderer = Renderer::new(gpu, format, &scene.settings)?;
    sync_bakes(&mut renderer, gpu, scene, &probe_cache::bake_dir(&scene.path), false)?;
    renderer.prepare_variants(gpu, &scene.world, &scene.assets, &scene.settings)?;
    Ok(renderer)
}

/// Brings the probes up to date with a progress bar; says what was baked and why.
pub fn sync_bakes(
    renderer: &mut Renderer,
    gpu: &Gpu,
    scene: &Scene,
    dir: &Path,
    force: bool,
) -> Result<Vec<(String, ProbeStatus)>> {
    let bar = indicatif::ProgressBar::hidden().with_style(
        indicatif::ProgressStyle::with_template("baking probes {bar:30} {pos}/{len} {msg}").expect("static template"),
    );
    let start = Instant::now();
    let report = probe_cache::sync_probes(renderer, gpu, scene, dir, force, |done, total, name| {
        if total > 0 && bar.is_hidden() {
            bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
        }
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        bar.set_message(name.to_string());
    })?;
    bar.finish_and_clear();
    let baked = report
        .iter()
        .filter(|(_, s)| matches!(s, ProbeStatus::Baked(_)))
        .count();
    if baked > 0 {
        eprintln!(
            "baked {baked} probe(s) in {:.2} s into {}",
            start.elapsed().as_secs_f64(),
            dir.display()
        );
    }
    Ok(report)
}
