//! What the checks render: the GPU and a renderer made on first need (probes from their
//! bakes, or baked in memory), a view of a fresh load of the scene (a path view with its
//! world and switch events advanced as play does), and the frame-time bench. Input: a
//! view or a size; output: images and median frame times.

use super::format::{CameraSpec, View};
use super::runner::{FileRun, Renders};
use crate::app::session::sync_bakes;
use anyhow::{anyhow, Result};
use engine::components::{Camera, GlobalTransform, Transform};
use engine::gpu::Gpu;
use engine::render::probes::cache;
use engine::render::target::OffscreenTarget;
use engine::render::{CameraView, FrameOutput, Renderer};
use engine::scene::Scene;
use engine::settings::RenderSettings;
use std::time::Instant;

impl FileRun<'_> {
    /// The adapter and renderer, made on first use. The probes come from their bakes when
    /// current, else are baked in memory (nothing written without --bake).
    pub(super) fn renders(&mut self, scene: &Scene) -> Result<&mut Renders> {
        if self.renders.is_none() {
            let gpu = Gpu::headless()?;
            let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings)?;
            let dir = cache::bake_dir(&self.scene_path);
            let current = cache::bake_status(scene, &dir, renderer.probe_formats())
                .iter()
                .all(|(_, why)| why.is_none());
            if current {
                // Loaded, and relit in memory where a light changed: nothing written.
                cache::load_current(&mut renderer, &gpu, scene, &dir, false);
            } else {
                renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {})?;
            }
            self.renders = Some(Renders { gpu, renderer });
        }
        Ok(self.renders.as_mut().expect("made above"))
    }

    /// Bakes the probes whose bakes are not current for this adapter's atlas and writes
    /// them (`--bake`). Returns how many it baked.
    pub(super) fn bake_and_write(&mut self, scene: &Scene) -> Result<usize> {
        let gpu = Gpu::headless()?;
        let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings)?;
        let dir = cache::bake_dir(&self.scene_path);
        let report = sync_bakes(&mut renderer, &gpu, scene, &dir, false)?;
        self.renders = Some(Renders { gpu, renderer });
        // `--bake` writes the bakes: one that could not be written is a failure to bake.
        crate::app::session::require_written(&report, &dir)?;
        Ok(report.iter().filter(|(_, status)| status.baked()).count())
    }

    /// Renders `view` of a fresh load of the scene (a path view advances its world).
    pub(super) fn render(&mut self, view: &View) -> Result<image::RgbaImage> {
        let mut scene = Scene::load(&self.scene_path)?;
        let mut settings: RenderSettings = scene.settings;
        settings.apply_overrides(&view.set)?;
        let aspect = view.size.0 as f32 / view.size.1.max(1) as f32;
        let lens = scene.world.query::<&Camera>().iter().next().cloned().unwrap_or(Camera {
            name: "check".into(),
            fov_y_deg: 60.0,
            near: 0.05,
            far: 200.0,
        });
        // A path view's switch events up to its time are made as play makes them: its
        // re-baker then re-bakes the probes they change.
        let mut switches = Vec::new();
        let mut before_switches = None;
        let camera = match &view.camera {
            CameraSpec::Scene(name) => crate::app::session::camera_view(&scene, Some(name), aspect)?,
            CameraSpec::Path(name, time) => {
                let path = scene.camera_path(name)?.clone();
                // The loader keeps events in time order, as play makes them.
                for event in path.events.iter().filter(|e| e.time <= *time) {
                    switches.push(crate::app::session::switch_target(&scene, &event.switch, &event.state)?);
                }
                if !switches.is_empty() {
                    // The bakes of the scene as loaded, nothing written (as `renders`).
                    let gpu = &self.renders(&scene)?.gpu;
                    before_switches = Some(crate::app::session::renderer_without_writing(
                        gpu,
                        &scene,
                        OffscreenTarget::FORMAT,
                    )?);
                }
                // The world moves as in `game play --path`, on its 30 Hz clock.
                let steps = (time * 30.0).round() as u32;
                for _ in 0..steps {
                    engine::systems::tick(&mut scene.world, 1.0 / 30.0);
                }
                let t: Transform = path.sample(*time);
                CameraView::new(&lens, &GlobalTransform(t.matrix()), aspect)
            }
            CameraSpec::LookAt(eye, target) => {
                let t = Transform::looking_at((*eye).into(), (*target).into(), engine::glam::Vec3::Y);
                CameraView::new(&lens, &GlobalTransform(t.matrix()), aspect)
            }
        };
        if let Some(mut renderer) = before_switches {
            // Play's re-bake of what the switches change, at the path's time.
            let gpu = &self.renders(&scene)?.gpu;
            crate::app::session::switch_as_play(&mut renderer, gpu, &mut scene, &switches)?;
            renderer.prepare_variants(gpu, scene.by_ref().with_settings(&settings))?;
            return Ok(renderer.render_image(gpu, scene.by_ref().with_settings(&settings), &camera, view.size)?);
        }
        let renders = self.renders(&scene)?;
        // Each view loads the scene anew: its meshes are uploaded again.
        renders.renderer.forget_scene_assets();
        renders
            .renderer
            .prepare_variants(&renders.gpu, scene.by_ref().with_settings(&settings))?;
        Ok(renders.renderer.render_image(
            &renders.gpu,
            scene.by_ref().with_settings(&settings),
            &camera,
            view.size,
        )?)
    }

    /// The median frame time of `frames` frames at `size` from the scene's first camera,
    /// after a warm-up, each frame waited for.
    pub(super) fn bench(&mut self, size: (u32, u32), frames: u32) -> Result<f64> {
        let mut scene = Scene::load(&self.scene_path)?;
        let camera = crate::app::session::find_camera(&scene, None)?;
        let aspect = size.0 as f32 / size.1 as f32;
        let renders = self.renders(&scene)?;
        renders.renderer.forget_scene_assets();
        let target = OffscreenTarget::new(&renders.gpu.device, size);
        let mut times = Vec::new();
        for i in 0..frames.max(1) + 3 {
            let start = Instant::now();
            engine::systems::tick(&mut scene.world, 1.0 / 30.0);
            let view = CameraView::of_entity(&scene.world, camera, aspect)
                .ok_or_else(|| anyhow!("camera without transform"))?;
            let output = FrameOutput {
                view: &target.view,
                format: target.format,
                size,
            };
            renders.renderer.render(&renders.gpu, scene.by_ref(), &view, output)?;
            renders.gpu.wait_idle();
            if i >= 3 {
                times.push(start.elapsed().as_secs_f64() * 1e3);
            }
        }
        times.sort_by(f64::total_cmp);
        Ok(times[times.len() / 2])
    }
}
