//! The editor's bakes: its re-bake job (a few steps a frame, each finished probe written
//! where `play` finds it), the relights of probes whose lights changed (at once), the background re-bakes of a previewed switch state (as play
//! makes them), and following a rebuilt world (the atlas's slots, and the bakes lost when
//! its shape changed). Input: the editor's state and the renderer; output: bakes in the
//! atlas and on disk, and the editor's record of which are current.

use super::state::Editor;
use anyhow::Result;
use engine::render::Renderer;

/// Bake steps per frame: a 128² probe step takes tens of milliseconds on lavapipe.
pub(super) const BAKE_STEPS_PER_FRAME: u32 = 2;
/// A previewed switch state's re-bakes take this much of a frame (at least a step).
const PREVIEW_BAKE_MS: f32 = 8.0;

/// The background re-bakes of a switch state's preview, as play makes them: a rebaker
/// that knows the atlas's bakes as current for the file's states (made while nothing is
/// previewed), told when the preview starts, changes or ends.
#[derive(Default)]
pub(super) struct PreviewBakes {
    pub(super) rebaker: Option<engine::render::probes::rebake::Rebaker>,
    /// The world generation and preview the rebaker was last told of.
    generation: u64,
    preview: Option<(String, usize)>,
    /// Whether the editor's own bake job ran last frame (its bakes change the atlas).
    baking: bool,
}

/// Points the renderer at a rebuilt world: its meshes and textures are new, its probes
/// get their atlas slots again; when their shape changed the atlas is reallocated and
/// its bakes are gone, so every probe becomes stale.
pub(super) fn follow_rebuild(renderer: &mut Renderer, gpu: &engine::gpu::Gpu, editor: &mut Editor) {
    renderer.forget_scene_assets();
    let atlas_before = renderer.probe_bindings();
    renderer.configure_probes(gpu, &editor.scene.world, &editor.scene.settings);
    if renderer.probe_bindings() != atlas_before {
        editor.baked.clear();
        editor.update_stale();
    }
}

/// Background re-bakes for a previewed switch state (`PreviewBakes`). A world rebuilt
/// during a preview was built in the file's states, so nothing in the atlas is known for
/// it: every probe re-bakes.
pub(super) fn run_preview_bakes(
    previews: &mut PreviewBakes,
    editor: &Editor,
    renderer: &mut Renderer,
    gpu: &engine::gpu::Gpu,
) -> Result<()> {
    let scene = &editor.scene;
    let rebuilt = previews.generation != editor.scene_generation;
    let job_ended = previews.baking && editor.bake_job.is_none();
    previews.baking = editor.bake_job.is_some();
    previews.generation = editor.scene_generation;
    let idle = |p: &mut PreviewBakes, renderer: &mut Renderer| {
        p.rebaker.as_mut().is_none_or(|r| !r.busy(renderer, scene.by_ref()))
    };
    if editor.preview.is_none() && previews.preview.is_none() {
        if (rebuilt || job_ended || previews.rebaker.is_none()) && idle(previews, renderer) {
            previews.rebaker = Some(engine::render::probes::rebake::Rebaker::new(renderer, scene.by_ref()));
        }
    } else if rebuilt {
        let mut rebaker = engine::render::probes::rebake::Rebaker::default();
        rebaker.changed();
        previews.rebaker = Some(rebaker);
    }
    if previews.preview != editor.preview {
        previews.preview = editor.preview.clone();
        if let Some(rebaker) = previews.rebaker.as_mut() {
            rebaker.changed();
        }
    }
    if editor.bake_job.is_none() {
        if let Some(rebaker) = previews.rebaker.as_mut() {
            rebaker.run(renderer, gpu, scene.by_ref(), PREVIEW_BAKE_MS)?;
        }
    }
    Ok(())
}

/// Relights the probes whose lights changed (`Editor::relight_due`), all of them this
/// frame: a relight draws nothing and costs one dispatch a probe, so dragging a light's
/// colour or direction shows in every reflection at once. Not while a bake job runs
/// (its probes are relit when they finish) or a switch state is previewed.
pub(super) fn run_relights(editor: &mut Editor, renderer: &mut Renderer, gpu: &engine::gpu::Gpu) -> Result<()> {
    if editor.relight_due.is_empty() || editor.bake_job.is_some() || editor.preview.is_some() {
        return Ok(());
    }
    let probes = engine::components::scene_probes(&editor.scene.world);
    let due: Vec<engine::hecs::Entity> = probes
        .iter()
        .filter(|(e, p)| editor.relight_due.contains(&p.name) && renderer.atlas_slot(*e).is_some())
        .map(|(e, _)| *e)
        .collect();
    let scene = &editor.scene;
    renderer.relight_probes(gpu, scene.by_ref(), &due)?;
    for name in std::mem::take(&mut editor.relight_due) {
        editor.mark_relit(&name);
    }
    Ok(())
}

/// Advances the editor's bake job by a few steps; a finished probe is recorded as
/// current and written to the scene's bake folder (so `play` loads it).
pub(super) fn run_bake_steps(editor: &mut Editor, renderer: &mut Renderer, gpu: &engine::gpu::Gpu) -> Result<()> {
    for _ in 0..BAKE_STEPS_PER_FRAME {
        let Some(job) = editor.bake_job.as_mut() else {
            return Ok(());
        };
        let Some(name) = job.probes.get(job.probe).cloned() else {
            editor.status = format!("re-baked {}", job.probes.join(", "));
            editor.bake_job = None;
            return Ok(());
        };
        let probes = engine::components::scene_probes(&editor.scene.world);
        // Deleted since the bake began, or not in the atlas: skip it.
        let Some((entity, probe)) = probes
            .iter()
            .find(|(_, p)| p.name == name)
            .filter(|(e, _)| renderer.atlas_slot(*e).is_some())
        else {
            job.probe += 1;
            job.step = 0;
            continue;
        };
        let scene = &editor.scene;
        // Staged: the viewport keeps the old bake until the new one is complete.
        let finished = renderer.rebake_step(gpu, scene.by_ref(), *entity, job.step)?;
        job.step += 1;
        if finished.is_some() {
            job.probe += 1;
            job.step = 0;
            gpu.wait_idle();
            renderer.poll_seen()?;
            let rooms = renderer.bake_rooms(scene.by_ref()).clone();
            let judge = engine::render::probes::key::BakeJudge::new(scene.by_ref(), &rooms);
            let dir = engine::render::probes::cache::bake_dir(&scene.path);
            engine::render::probes::cache::save_probe(renderer, gpu, &judge, (*entity, probe), &dir)?;
            if let Some(seen) = renderer.seen(*entity) {
                editor.mark_baked(&name, seen.clone());
            }
        }
    }
    Ok(())
}
