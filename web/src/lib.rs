//! Frost Hall in the browser: play mode on the browser's WebGPU, from the same engine
//! crate and the same shaders as native. The page (`web/static/index.html`) checks for
//! WebGPU and loads this module; [`start`] fetches the files the bundle's
//! `manifest.json` lists (progress on the page), loads the scene from them
//! (`engine::files`), creates the GPU on the canvas, loads the served bakes when their
//! hash matches or else bakes in the browser probe by probe (saying so), then runs the
//! frame loop on `requestAnimationFrame`.
//!
//! Input: URL parameters (`scene`, `camera`, `path`, `frames`, `set`, repeatable),
//! keyboard, mouse (pointer lock) and touch (`input.rs`). On a touch screen the render
//! scale is dynamic by default (`render.dynamic`, holding 33 ms), which `set=` overrides.
//! Output: frames on the canvas; `window.lcHud` every frame (what the HUD shows, for
//! which input, the stick, the action button, the render scale); with `frames=N`, after
//! N frames `window.lcReport` (frame times, adapter, errors, crystals, per-pass CPU
//! times) and `window.lcFramePng`, the last frame read back from the GPU as a PNG data
//! URL. Natively this crate is empty.
#![cfg(target_arch = "wasm32")]

mod input;
mod page;

use anyhow::{anyhow, Context, Result};
use engine::gpu::Gpu;
use engine::render::probes::cache::ProbeStatus;
use engine::render::probes::startup::Step;
use engine::render::target::{OffscreenTarget, PendingRead};
use engine::render::FrameOutput;
use engine::scene::Scene;
use game::egui_paint::EguiPainter;
use game::hud::{action_label, Hud};
use game::play::session::{PlaySession, ShellAction};
use game::play_loop::{PlayFrames, PlayStartup};
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use wasm_bindgen::prelude::*;
use web_time::Instant;

#[wasm_bindgen(start)]
pub fn start() {
    page::install_logger();
    std::panic::set_hook(Box::new(|info| page::fail(&format!("the engine panicked: {info}"))));
    wasm_bindgen_futures::spawn_local(async {
        if let Err(e) = run().await {
            page::fail(&format!("{e:#}"));
        }
    });
}

/// What the URL asks for.
struct Params {
    scene: String,
    /// The camera play starts at (the scene's first when absent).
    camera: Option<String>,
    path: Option<String>,
    frames: Option<u64>,
    set: Vec<String>,
    /// `hud=1`: the engine panel open at start (F1 toggles it).
    hud: bool,
}

impl Params {
    fn from_url() -> Result<Params> {
        let search = page::window()?.location().search().map_err(page::js_error)?;
        let q = web_sys::UrlSearchParams::new_with_str(&search).map_err(page::js_error)?;
        let frames = match q.get("frames") {
            Some(n) => Some(
                n.parse::<u64>()
                    .ok()
                    .filter(|n| *n > 0)
                    .ok_or_else(|| anyhow!("frames={n}: expected a whole number above 0"))?,
            ),
            None => None,
        };
        let set = q.get_all("set").iter().filter_map(|v| v.as_string()).collect();
        Ok(Params {
            scene: q.get("scene").unwrap_or_else(|| "default".into()),
            camera: q.get("camera"),
            path: q.get("path"),
            frames,
            set,
            hud: q.get("hud").is_some_and(|v| v == "1"),
        })
    }
}

async fn run() -> Result<()> {
    let params = Params::from_url()?;
    page::status("Loading assets…", Some(0.0));
    let manifest: serde_json::Value =
        serde_json::from_slice(&page::fetch_bytes("manifest.json").await?).context("manifest.json is not JSON")?;
    let files = manifest["files"]
        .as_array()
        .ok_or_else(|| anyhow!("manifest.json lists no files"))?;
    let total: f64 = files.iter().filter_map(|f| f["bytes"].as_f64()).sum();
    let mut loaded = 0.0;
    for file in files {
        let path = file["path"]
            .as_str()
            .ok_or_else(|| anyhow!("manifest.json: a file without a path"))?;
        let bytes = page::fetch_bytes(path).await?;
        loaded += bytes.len() as f64;
        engine::files::provide(Path::new(path), bytes);
        page::status(
            &format!("Loading assets: {:.1} of {:.1} MB", loaded / 1e6, total / 1e6),
            Some(loaded / total.max(1.0)),
        );
    }

    let scene_path = PathBuf::from(format!("assets/scenes/{}.ron", params.scene));
    let mut scene = Scene::load(&scene_path)?;
    if page::coarse_pointer() {
        // A phone's GPU cannot shade its display's every pixel at 30 frames a second
        // with this frame: below it, scaled up, holding 33 ms (`set=` overrides).
        scene.settings.render.dynamic = true;
        scene.settings.render.target_ms = 33.3;
    }
    scene.settings.apply_overrides(&params.set)?;
    // The same session as native play: camera, player (walking where there is ground),
    // path and its events, crystals, re-bakes.
    let mut session = PlaySession::new(scene, params.camera.as_deref(), params.path.as_deref(), false)?;

    let canvas = page::canvas()?;
    let size = page::fit_canvas(&canvas);
    let instance = Gpu::new_instance();
    let surface = instance
        .create_surface(wgpu::SurfaceTarget::Canvas(canvas.clone()))
        .context("creating the canvas's WebGPU context")?;
    let gpu = Gpu::new_async(instance, Some(&surface))
        .await
        .map_err(|e| anyhow!("{e} — {}", page::WEBGPU_HELP))?;
    let caps = surface.get_capabilities(&gpu.adapter);
    let format = caps
        .formats
        .iter()
        .copied()
        .find(|f| !f.is_srgb())
        .ok_or_else(|| anyhow!("the canvas offers no format"))?;
    // The canvas is configured with a linear format and drawn through its sRGB view, as
    // WebGPU canvases take no sRGB storage format.
    let view_format = format.add_srgb_suffix();
    let config = wgpu::SurfaceConfiguration {
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        format,
        color_space: wgpu::SurfaceColorSpace::Auto,
        width: size.0,
        height: size.1,
        present_mode: wgpu::PresentMode::AutoVsync,
        desired_maximum_frame_latency: 2,
        alpha_mode: caps.alpha_modes[0],
        view_formats: vec![view_format],
    };
    surface.configure(&gpu.device, &config);

    // The start-up bakes, as native's: the served bakes that are current loaded (those
    // of other lights relit), the rest baked here one probe at a time, the page drawing
    // its progress in between (what a bake point saw comes back on the event loop).
    let bake_dir = engine::render::probes::cache::bake_dir(&scene_path);
    let mut startup = PlayStartup::begin(&gpu, view_format, &session, &bake_dir)?;
    while let Some((done, total, probe)) = startup.next() {
        page::status(
            &format!(
                "Baking probe {} of {total} in the browser ({}: {})…",
                done + 1,
                probe.name,
                probe.why
            ),
            Some(done as f64 / total as f64),
        );
        page::next_frame().await;
        while startup.step(&gpu, &session)? == Step::Waiting {
            page::next_frame().await;
        }
    }
    let mut hud = Hud::default();
    hud.visible = params.hud;
    let (frames, report) = startup.finish(&gpu, &mut session, hud, params.frames)?;
    page::status("", None);
    let baked_in_browser = report.iter().filter(|(_, s)| s.baked()).count();
    let relit_in_browser = report
        .iter()
        .filter(|(_, s)| matches!(s, ProbeStatus::Relit(_)))
        .count();
    let app = Rc::new(RefCell::new(App {
        painter: EguiPainter::new(&gpu.device, config.format),
        readback_painter: params
            .frames
            .map(|_| EguiPainter::new(&gpu.device, OffscreenTarget::UI_FORMAT)),
        egui: egui::Context::default(),
        input: input::Input::install(&canvas)?,
        baked_in_browser,
        relit_in_browser,
        canvas,
        surface,
        config: config.clone(),
        frames,
        session,
        last: Instant::now(),
        readback: None,
        gpu,
    }));
    app.borrow().gpu.check_lost().context("before the first frame")?;
    frame_loop(app);
    Ok(())
}

struct App {
    gpu: Gpu,
    canvas: web_sys::HtmlCanvasElement,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    /// Play's frames, as native's (`game/src/play_loop.rs`): the renderer, the HUD.
    frames: PlayFrames,
    session: PlaySession,
    input: input::Input,
    /// Probes baked in the browser at start-up (0 when the served bakes were current).
    baked_in_browser: usize,
    /// Probes whose served radiance was relit at start-up (the lights differ from the
    /// served bake's, its surfaces do not).
    relit_in_browser: usize,
    last: Instant,
    /// The last frame on its way back from the GPU (scripted runs).
    readback: Option<(PendingRead, OffscreenTarget)>,
    /// The HUD's egui, painted over the canvas as native's.
    egui: egui::Context,
    painter: EguiPainter,
    /// Paints the HUD into the scripted run's read-back target too (kept in step with
    /// egui's textures every frame).
    readback_painter: Option<EguiPainter>,
}

/// The animation-frame callback, which requests itself again.
type FrameCallback = Rc<RefCell<Option<Closure<dyn FnMut()>>>>;

/// Runs `App::frame` on every animation frame until the scripted run has reported.
fn frame_loop(app: Rc<RefCell<App>>) {
    let callback: FrameCallback = Rc::new(RefCell::new(None));
    let again = callback.clone();
    *callback.borrow_mut() = Some(Closure::new(move || {
        let result = app.borrow_mut().frame();
        match result {
            Ok(true) => {
                if let Some(cb) = again.borrow().as_ref() {
                    page::request_frame(cb);
                }
            }
            Ok(false) => {}
            Err(e) => page::fail(&format!("{e:#}")),
        }
    }));
    if let Some(cb) = callback.borrow().as_ref() {
        page::request_frame(cb);
    };
}

impl App {
    /// One animation frame. Returns whether to go on.
    fn frame(&mut self) -> Result<bool> {
        if let Some((read, _)) = &self.readback {
            // Waiting for the last frame's pixels; then the report.
            if let Some(image) = read.try_finish_rgba8() {
                let image = image?;
                page::publish_frame_png(&image)?;
                page::publish_report(&self.report())?;
                self.readback = None;
                return Ok(false);
            }
            return Ok(true);
        }
        self.gpu
            .check_lost()
            .with_context(|| format!("frame {}", self.session.frames()))?;
        let now = Instant::now();
        let wall_dt = (now - self.last).as_secs_f32();
        self.last = now;
        let size = page::fit_canvas(&self.canvas);
        if size != (self.config.width, self.config.height) {
            self.config.width = size.0;
            self.config.height = size.1;
            self.surface.configure(&self.gpu.device, &self.config);
        }

        // Input → play's frame (as native's): the world, re-bakes, the render, the HUD's times.
        for action in self.input.apply(&mut self.session) {
            match action {
                ShellAction::ToggleHud => self.frames.hud.visible = !self.frames.hud.visible,
                ShellAction::ReleaseCursor => page::exit_pointer_lock(),
                // The browser lets pointer lock go on Esc itself; a page is not quit.
                ShellAction::Escape | ShellAction::None => {}
                ShellAction::ToggleProfiling => log::info!("GPU pass timings are not read back in the browser"),
            }
        }
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.gpu.device, &self.config);
                return Ok(true);
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => return Ok(true),
            other => return Err(anyhow!("canvas surface: {other:?}")),
        };
        let target = frame.texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(self.config.view_formats[0]),
            ..Default::default()
        });
        let output = FrameOutput {
            view: &target,
            format: self.config.view_formats[0],
            size,
        };
        let drawn = self.frames.frame(&mut self.session, &self.gpu, wall_dt, output)?;
        for line in &drawn.collected {
            log::info!("{line}");
        }
        let controller = &self.session.player.controller;
        page::publish_player(controller.position, controller.yaw, controller.pitch);
        let (view, last) = (drawn.view, drawn.last);
        // The HUD: one egui pass, painted over the canvas (and, on a scripted run's last
        // frame, over the read-back target).
        let output = self.run_hud(size);
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("hud") });
        let readback = if last {
            // The canvas's own texture cannot be read back after presenting: the same
            // view goes once more into an offscreen target, which can.
            let offscreen = OffscreenTarget::new(&self.gpu.device, size);
            let output = FrameOutput {
                view: &offscreen.view,
                format: offscreen.format,
                size,
            };
            self.frames.draw(&self.session, &self.gpu, &view, output)?;
            Some(offscreen)
        } else {
            None
        };
        if let Some(painter) = self.readback_painter.as_mut() {
            match &readback {
                Some(offscreen) => painter.paint(
                    &self.egui,
                    &self.gpu,
                    &mut encoder,
                    (&offscreen.ui_view(), size),
                    None,
                    output.clone(),
                ),
                None => painter.update_textures(&self.gpu, output.textures_delta.clone()),
            }
        }
        let ui_view = frame.texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(self.config.format),
            ..Default::default()
        });
        self.painter
            .paint(&self.egui, &self.gpu, &mut encoder, (&ui_view, size), None, output);
        self.gpu.queue.submit([encoder.finish()]);
        self.gpu.queue.present(frame);
        if let Some(offscreen) = readback {
            let read = PendingRead::start(&self.gpu.device, &self.gpu.queue, &offscreen.texture, 0, 0, 4);
            self.readback = Some((read, offscreen));
        }
        Ok(true)
    }

    /// One egui pass of the HUD over a canvas of `size` pixels.
    fn run_hud(&mut self, size: (u32, u32)) -> egui::FullOutput {
        let pixels_per_point = page::device_pixel_ratio() as f32;
        let mut input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(size.0 as f32, size.1 as f32) / pixels_per_point,
            )),
            ..Default::default()
        };
        input
            .viewports
            .entry(egui::ViewportId::ROOT)
            .or_default()
            .native_pixels_per_point = Some(pixels_per_point);
        let status = self.session.status(self.input.shell_input());
        // The page's own button says what the switch in reach does; the test reads the
        // HUD's report as it plays.
        page::show_action(action_label(&status).as_deref());
        if let Err(e) = page::publish_hud(&self.frames.report(&self.session, self.input.shell_input())) {
            log::warn!("lcHud: {e}");
        }
        let hud = &self.frames.hud;
        self.egui.run_pass(input, |ctx| hud.ui(ctx, &status))
    }

    /// `window.lcReport`: the HUD's report, the one native `play --frames` prints as its
    /// `hud:` line, and what only the page knows (adapter, errors, bakes, canvas size).
    fn report(&self) -> serde_json::Value {
        let mut report = self.frames.report(&self.session, self.input.shell_input());
        for (key, value) in [
            ("adapter", serde_json::json!(page::adapter_name(&self.gpu.info))),
            ("backend", serde_json::json!(format!("{:?}", self.gpu.info.backend))),
            ("errors", serde_json::json!(page::errors())),
            ("baked_in_browser", serde_json::json!(self.baked_in_browser)),
            ("relit_in_browser", serde_json::json!(self.relit_in_browser)),
            ("size", serde_json::json!([self.config.width, self.config.height])),
        ] {
            report[key] = value;
        }
        report
    }
}
