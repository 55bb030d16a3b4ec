//! `game play`: the game in a window. The player walks the level (or flies, F), collects
//! the crystals, scrubs the time of day, switches techniques and watches the HUD.
//! `--path NAME` follows a scripted camera path on a fixed 30 Hz clock; `--frames N`
//! exits after N frames and `--screenshot PATH` saves the last one, and then a `hud:`
//! line reports what the HUD measured (for tests under xvfb-run).
//!
//! The frame sequence is play's own (`game::play_loop`, shared with the web build);
//! this file is the window around it: winit's events, the surface it renders into, the
//! start-up bakes' progress bar, the HUD's paint, the screenshot and the report.

use crate::app::egui_layer::EguiLayer;
use crate::app::session::{load_scene, report_bakes, BakeProgress};
use crate::app::window::WindowGpu;
use crate::{scene_path, PlayArgs};
use anyhow::{Context, Result};
use engine::render::probes::cache;
use engine::render::probes::startup::Step;
use engine::render::{CameraView, FrameOutput};
use engine::scene::Scene;
use game::hud::Hud;
use game::play::controller::Mode;
use game::play::session::{PlaySession, ShellAction, ShellInput};
use game::play_loop::{PlayFrames, PlayStartup};
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::{DeviceEvent, ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::ActiveEventLoop;
use winit::keyboard::PhysicalKey;
use winit::window::{CursorGrabMode, WindowId};

pub fn run(args: PlayArgs) -> Result<()> {
    let path = scene_path(&args.scene)?;
    let scene = load_scene(&path, &args.settings.overrides)?;
    let session = PlaySession::new(scene, args.camera.as_deref(), args.path.as_deref(), args.fly)?;
    let mut app = App {
        session,
        grabbed: false,
        args,
        window: None,
        last_frame: Instant::now(),
        error: None,
    };
    crate::app::window::run_event_loop(&mut app)?;
    app.error.map_or(Ok(()), Err)
}

struct WindowState {
    win: WindowGpu,
    /// Play's frames: the renderer and the HUD (`game::play_loop`, shared with the web).
    frames: PlayFrames,
    /// egui on the window, for the HUD.
    egui: EguiLayer,
    profiling: bool,
}

/// The native shell around the play session: the window, winit's events, presenting.
struct App {
    session: PlaySession,
    args: PlayArgs,
    /// The cursor is grabbed for mouse look (walk mode).
    grabbed: bool,
    window: Option<WindowState>,
    last_frame: Instant,
    error: Option<anyhow::Error>,
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        self.error = Some(e);
        event_loop.exit();
    }

    fn create_window(&mut self, event_loop: &ActiveEventLoop) -> Result<WindowState> {
        let scene = &self.session.scene;
        let title = format!("game — {}", scene.path.display());
        let win = WindowGpu::create(event_loop, &title, self.args.size)?;
        // The start-up bakes, probe by probe as the browser makes them, under a bar.
        let dir = cache::bake_dir(&scene.path);
        let started = Instant::now();
        let mut startup = PlayStartup::begin(&win.gpu, win.config.format, &self.session, &dir)?;
        let bar = BakeProgress::new();
        while let Some((done, total, probe)) = startup.next() {
            bar.show(done, total, &probe.name);
            while startup.step(&win.gpu, &self.session)? == Step::Waiting {}
        }
        let mut hud = Hud::default();
        hud.visible = self.args.hud;
        let (frames, report) = startup.finish(&win.gpu, &mut self.session, hud, self.args.frames)?;
        bar.finish();
        report_bakes(&report, &dir, started);
        Ok(WindowState {
            profiling: self.session.scene.settings.profiling,
            egui: EguiLayer::new(&win.window, &win.gpu.device, win.ui_format()),
            win,
            frames,
        })
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let Some(ws) = self.window.as_mut() else { return Ok(()) };
        let Some(frame) = ws.win.acquire()? else {
            return Ok(()); // minimised or the surface was reconfigured: skip this frame
        };
        let now = Instant::now();
        let wall_dt = (now - self.last_frame).as_secs_f32();
        self.last_frame = now;

        let target = frame.texture.create_view(&Default::default());
        let extent = ws.win.extent();
        let output = FrameOutput {
            view: &target,
            format: ws.win.config.format,
            size: extent,
        };
        let drawn = ws.frames.frame(&mut self.session, &ws.win.gpu, wall_dt, output)?;
        for line in &drawn.collected {
            println!("{line}");
        }
        let input = ShellInput {
            grabbed: self.grabbed,
            ..Default::default()
        };
        let status = self.session.status(input);
        let gpu = &ws.win.gpu;
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("hud") });
        let hud_target = ws.win.ui_view(&frame);
        let hud = &ws.frames.hud;
        let output = ws.egui.run(&ws.win.window, |ctx| hud.ui(ctx, &status));
        ws.egui.paint(gpu, &mut encoder, &hud_target, extent, None, output);
        gpu.queue.submit([encoder.finish()]);

        if drawn.last {
            if let Some(path) = &self.args.screenshot {
                save_screenshot(ws, &frame, &self.session.scene, &drawn.view, path)?;
            }
        }
        ws.win.window.pre_present_notify();
        ws.win.gpu.queue.present(frame);
        if drawn.last {
            println!("hud: {}", ws.frames.report(&self.session, input));
            event_loop.exit();
        }
        Ok(())
    }

    /// Grabs the cursor for mouse look (walk mode) or lets it go.
    fn set_grab(&mut self, grab: bool) {
        let Some(ws) = &self.window else { return };
        let window = &ws.win.window;
        if grab {
            let grabbed = window
                .set_cursor_grab(CursorGrabMode::Locked)
                .or_else(|_| window.set_cursor_grab(CursorGrabMode::Confined));
            if let Err(e) = grabbed {
                log::warn!("cannot grab the cursor ({e}); hold the right mouse button to look");
                return;
            }
        } else {
            let _ = window.set_cursor_grab(CursorGrabMode::None);
        }
        window.set_cursor_visible(!grab);
        self.grabbed = grab;
        self.session.player.controller.mouse_look = grab;
    }
}

/// Saves what the window shows. Reads the surface texture when it allows copies; else
/// renders the same view offscreen (without the HUD).
fn save_screenshot(
    ws: &mut WindowState,
    frame: &wgpu::SurfaceTexture,
    scene: &Scene,
    view: &CameraView,
    path: &std::path::Path,
) -> Result<()> {
    let image = match ws.win.read_frame(frame)? {
        Some(image) => image,
        None => ws
            .frames
            .renderer
            .render_image(&ws.win.gpu, scene.by_ref(), view, ws.win.extent())?,
    };
    image
        .save(path)
        .with_context(|| format!("writing {}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        match self.create_window(event_loop) {
            Ok(ws) => {
                ws.win.window.request_redraw();
                self.window = Some(ws);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let consumed = match self.window.as_mut() {
            // egui's answer counts only while the engine panel is up (the corner takes no input).
            Some(ws) => ws.egui.on_event(&ws.win.window, &event) && ws.frames.hud.visible,
            None => return,
        };
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            // A minimised window reports zero size: keep the old configuration (frames are
            // skipped while it is zero).
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                if let Some(ws) = self.window.as_mut() {
                    ws.win.resize(size);
                }
            }
            WindowEvent::Focused(false) => {
                self.session.release_all();
                self.set_grab(false);
            }
            WindowEvent::KeyboardInput { event, .. } => {
                let PhysicalKey::Code(code) = event.physical_key else {
                    return;
                };
                let pressed = event.state == ElementState::Pressed;
                // While the engine panel takes the keyboard, only its own keys act.
                if consumed && !matches!(code, winit::keyboard::KeyCode::F1 | winit::keyboard::KeyCode::Escape) {
                    return;
                }
                match self.session.key(code, pressed, event.repeat) {
                    ShellAction::None => {}
                    // Esc first lets the cursor go, then quits.
                    ShellAction::Escape if self.grabbed => self.set_grab(false),
                    ShellAction::Escape => event_loop.exit(),
                    ShellAction::ReleaseCursor => self.set_grab(false),
                    ShellAction::ToggleHud => {
                        if let Some(ws) = self.window.as_mut() {
                            ws.frames.hud.visible = !ws.frames.hud.visible;
                        }
                    }
                    ShellAction::ToggleProfiling => {
                        if let Some(ws) = self.window.as_mut() {
                            ws.profiling = !ws.profiling;
                            ws.frames.renderer.set_profiling(&ws.win.gpu, ws.profiling);
                        }
                    }
                }
            }
            WindowEvent::MouseInput { state, button, .. } if !consumed => {
                let pressed = state == ElementState::Pressed;
                let controller = &self.session.player.controller;
                if pressed && controller.mode == Mode::Walk && !self.grabbed && !self.session.scripted() {
                    self.set_grab(true);
                    return;
                }
                let controller = &mut self.session.player.controller;
                match button {
                    MouseButton::Left => controller.mouse_button(true, pressed),
                    MouseButton::Right => controller.mouse_button(false, pressed),
                    _ => {}
                }
            }
            WindowEvent::MouseWheel { delta, .. } if !consumed => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.session.player.controller.scroll(lines);
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.redraw(event_loop) {
                    self.fail(event_loop, e);
                }
            }
            _ => {}
        }
    }

    fn device_event(&mut self, _event_loop: &ActiveEventLoop, _id: winit::event::DeviceId, event: DeviceEvent) {
        if let DeviceEvent::MouseMotion { delta } = event {
            self.session
                .player
                .controller
                .mouse_motion(engine::glam::Vec2::new(delta.0 as f32, delta.1 as f32));
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(ws) = &self.window {
            ws.win.window.request_redraw();
        }
    }
}
