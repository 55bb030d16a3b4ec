//! The frame sequence of play, one for both shells (the window's `game play`,
//! `game/src/app/play.rs`, and the browser's page, `web/src/lib.rs`): the start-up bakes
//! probe by probe ([`PlayStartup`], so the browser can draw its progress between them),
//! then each frame ([`PlayFrames::frame`]) the world advanced (the crystals it collected
//! said), the re-bakes and relights within the budget, the camera's view
//! rendered into the shell's target, its times recorded in the HUD, and whether the run's
//! last frame came. A shell keeps its surface, its input and painting the HUD. Input: the
//! session, the shell's target and clock; output: the frame drawn and what it showed.

use crate::hud::Hud;
use crate::play::session::{PlaySession, ShellInput};
use anyhow::{Context, Result};
use engine::gpu::Gpu;
use engine::render::probes::cache::{ProbeStatus, StaleProbe};
use engine::render::probes::startup::{StartupBakes, Step};
use engine::render::{CameraView, FrameCpuTimes, FrameOutput, Renderer};
use std::path::Path;

/// Play's start: a renderer for the session's scene, its probes made current one probe a
/// step.
pub struct PlayStartup {
    renderer: Renderer,
    bakes: StartupBakes,
}

impl PlayStartup {
    /// A renderer writing `format`, with the scene's current bakes loaded from `dir`
    /// (relit where their lights differ) and the rest listed to bake.
    pub fn begin(gpu: &Gpu, format: wgpu::TextureFormat, session: &PlaySession, dir: &Path) -> Result<PlayStartup> {
        let scene = &session.scene;
        let mut renderer = Renderer::new(gpu, format, &scene.settings)?;
        let bakes = StartupBakes::begin(&mut renderer, gpu, scene, dir, false);
        Ok(PlayStartup { renderer, bakes })
    }

    /// The probe the next step bakes: how many were before it, the count, the probe.
    pub fn next(&self) -> Option<(usize, usize, &StaleProbe)> {
        self.bakes.next()
    }

    /// Bakes the next probe, or takes in what its bake point saw (see [`Step`]).
    pub fn step(&mut self, gpu: &Gpu, session: &PlaySession) -> Result<Step> {
        Ok(self.bakes.step(&mut self.renderer, gpu, &session.scene)?)
    }

    /// Play, with the bakes current: the scene's pipelines built, the session's re-baker
    /// started. Returns the frames and what became of each probe's bake.
    pub fn finish(
        mut self,
        gpu: &Gpu,
        session: &mut PlaySession,
        hud: Hud,
        target_frames: Option<u64>,
    ) -> Result<(PlayFrames, Vec<(String, ProbeStatus)>)> {
        let scene = &session.scene;
        self.renderer.prepare_variants(gpu, scene.by_ref())?;
        gpu.check_lost().context("after the start-up bakes")?;
        session.start_rebaker(&mut self.renderer);
        let frames = PlayFrames {
            renderer: self.renderer,
            hud,
            target_frames,
        };
        Ok((frames, self.bakes.finish()))
    }
}

/// Play's frames: the renderer, the HUD and where the run ends.
pub struct PlayFrames {
    pub renderer: Renderer,
    pub hud: Hud,
    /// The run ends after this many frames (`--frames`, `frames=`); none plays on.
    target_frames: Option<u64>,
}

/// What a frame drew.
pub struct Drawn {
    /// The camera's view it rendered (a shell renders it again for a read-back).
    pub view: CameraView,
    /// The run's last frame: the shell keeps its picture and stops after it.
    pub last: bool,
    /// A line for each crystal collected (the window prints them, the page logs them).
    pub collected: Vec<String>,
}

impl PlayFrames {
    /// One frame of play, `wall_dt` seconds after the last, into `output`.
    pub fn frame(&mut self, session: &mut PlaySession, gpu: &Gpu, wall_dt: f32, output: FrameOutput) -> Result<Drawn> {
        let collected = session
            .advance(wall_dt)
            .into_iter()
            .map(|name| format!("collected {name} ({})", session.hunt.progress()))
            .collect();
        session.rebake(&mut self.renderer, gpu, wall_dt)?;
        let size = output.size;
        let view = session.view(size.0 as f32 / size.1 as f32)?;
        let cpu = self.draw(session, gpu, &view, output)?;
        let gpu_times = self.renderer.take_gpu_times(gpu);
        let scale = session.render_settings().render.scale;
        self.hud.record(wall_dt as f64 * 1e3, cpu, gpu_times, scale);
        let last = self.target_frames.is_some_and(|n| session.frames() >= n);
        Ok(Drawn { view, last, collected })
    }

    /// `view` rendered into `output` with the session's settings: the frame's own draw,
    /// and the shells' second one into a target that can be read back.
    pub fn draw(
        &mut self,
        session: &PlaySession,
        gpu: &Gpu,
        view: &CameraView,
        output: FrameOutput,
    ) -> Result<FrameCpuTimes> {
        let scene = &session.scene;
        let settings = session.render_settings();
        Ok(self
            .renderer
            .render(gpu, scene.by_ref().with_settings(&settings), view, output)?)
    }

    /// The HUD's report of the run so far (native prints it as its `hud:` line, the
    /// page publishes it).
    pub fn report(&self, session: &PlaySession, input: ShellInput) -> serde_json::Value {
        self.hud.report(session.frames(), &session.status(input))
    }
}
