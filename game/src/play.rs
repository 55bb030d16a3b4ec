//! `game play`: the game in a window. The player walks the level (or flies, F), collects
//! the crystals, scrubs the time of day, switches techniques and watches the HUD.
//! `--path NAME` follows a scripted camera path on a fixed 30 Hz clock; `--frames N`
//! exits after N frames and `--screenshot PATH` saves the last one, and then a `hud:`
//! line reports what the HUD measured (for tests under xvfb-run).
//!
//! Per frame, in order: input → player (or path) → animations → hierarchy → gameplay →
//! render → HUD.

use crate::controller::{Mode, EYE_HEIGHT};
use crate::egui_layer::EguiLayer;
use crate::gameplay::CrystalHunt;
use crate::hud::{GameStatus, Hud};
use crate::player::Player;
use crate::session::load_scene;
use crate::window::WindowGpu;
use crate::{scene_path, PlayArgs};
use anyhow::{anyhow, Context, Result};
use engine::camera_path::CameraPath;
use engine::components::{DayCycle, Transform};
use engine::hecs::Entity;
use engine::rebake::Rebaker;
use engine::render::{CameraView, FrameOutput, Renderer};
use engine::scene::Scene;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::{DeviceEvent, ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::ActiveEventLoop;
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{CursorGrabMode, WindowId};

/// The clock of scripted runs (`--path`): every frame advances the world by this much.
const PATH_DT: f32 = 1.0 / 30.0;
/// In-game hours per second while [ or ] is held.
const SCRUB_HOURS_PER_SECOND: f32 = 2.0;

pub fn run(args: PlayArgs) -> Result<()> {
    let path = scene_path(&args.scene)?;
    let scene = load_scene(&path, &args.settings.overrides)?;
    let camera = crate::session::find_camera(&scene, args.camera.as_deref())?;
    let start = *scene
        .world
        .get::<&Transform>(camera)
        .map_err(|_| anyhow!("camera has no transform"))?;
    let path_to_follow = match &args.path {
        Some(name) => Some(scene.camera_path(name)?.clone()),
        None => None,
    };
    let bounds = scene.bounds();
    let orbit = if bounds.is_empty() {
        5.0
    } else {
        (bounds.center() - start.translation).length()
    };
    let mut player = Player::new(&scene.world, &scene.assets, start, orbit);
    // Walk where there is ground under the start (else, e.g. a lone model, fly).
    let has_ground = crate::collision::ground_height(
        player.colliders.boxes.iter(),
        &player.controller.body,
        player.controller.feet(),
    )
    .is_some();
    if has_ground && !args.fly {
        player.controller.set_mode(Mode::Walk);
    }
    let hunt = CrystalHunt::new(&scene.world);
    let events = path_to_follow.as_ref().map(|p| p.events.clone()).unwrap_or_default();
    let mut app = App {
        rebaker: None,
        events,
        rebake_frame_ms_max: 0.0,
        player,
        hunt,
        path: path_to_follow,
        scrub: 0.0,
        grabbed: false,
        args,
        scene,
        camera,
        window: None,
        frames: 0,
        last_frame: Instant::now(),
        error: None,
    };
    crate::window::run_event_loop(&mut app)?;
    app.error.map_or(Ok(()), Err)
}

struct WindowState {
    win: WindowGpu,
    renderer: Renderer,
    hud: Hud,
    /// egui on the window, for the HUD.
    egui: EguiLayer,
    profiling: bool,
}

struct App {
    /// Background re-bakes after a switch (made with the renderer).
    rebaker: Option<Rebaker>,
    /// The scripted path's switch events not yet made.
    events: Vec<engine::camera_path::PathEvent>,
    /// The longest frame while a re-bake ran.
    rebake_frame_ms_max: f64,
    args: PlayArgs,
    scene: Scene,
    camera: Entity,
    player: Player,
    hunt: CrystalHunt,
    path: Option<CameraPath>,
    /// -1, 0 or +1 while [ or ] is held.
    scrub: f32,
    /// The cursor is grabbed for mouse look (walk mode).
    grabbed: bool,
    window: Option<WindowState>,
    frames: u64,
    last_frame: Instant,
    error: Option<anyhow::Error>,
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        self.error = Some(e);
        event_loop.exit();
    }

    fn create_window(&mut self, event_loop: &ActiveEventLoop) -> Result<WindowState> {
        let title = format!("game — {}", self.scene.path.display());
        let win = WindowGpu::create(event_loop, &title, self.args.size)?;
        let renderer = crate::session::scene_renderer(&win.gpu, &self.scene, win.config.format)?;
        // The bakes are current now: re-bake what later switches change.
        let scene = &self.scene;
        self.rebaker = Some(Rebaker::new(&renderer, &scene.world, &scene.assets, &scene.settings));
        let mut hud = Hud::default();
        hud.visible = self.args.hud;
        Ok(WindowState {
            profiling: self.scene.settings.profiling,
            egui: EguiLayer::new(&win.window, &win.gpu.device, win.ui_format()),
            win,
            renderer,
            hud,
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
        let dt = if self.path.is_some() { PATH_DT } else { wall_dt };

        // Systems, in frame order: player (or path) → the engine tick (animations,
        // hierarchy) → gameplay.
        let time = self.frames as f32 * PATH_DT;
        let camera_transform = self
            .player
            .step(&self.scene.world, &self.scene.assets, self.path.as_ref(), time, dt);
        if let Ok(mut t) = self.scene.world.get::<&mut Transform>(self.camera) {
            *t = camera_transform;
        }
        if self.scrub != 0.0 {
            engine::systems::scrub_day(&mut self.scene.world, self.scrub * SCRUB_HOURS_PER_SECOND * dt);
        }
        // Scripted switches whose time has come.
        let (world, assets) = (&mut self.scene.world, &self.scene.assets);
        self.player
            .make_due_switches(world, assets, self.rebaker.as_mut(), &mut self.events, time);
        engine::systems::tick(&mut self.scene.world, dt);
        let feet = camera_transform.translation - engine::glam::Vec3::Y * EYE_HEIGHT;
        for name in self
            .hunt
            .update(&mut self.scene.world, feet, self.player.controller.body.height, dt)
        {
            println!("collected {name} ({})", self.hunt.progress());
        }

        let target = frame.texture.create_view(&Default::default());
        let extent = ws.win.extent();
        let aspect = extent.0 as f32 / extent.1 as f32;
        let view =
            CameraView::of_entity(&self.scene.world, self.camera, aspect).ok_or_else(|| anyhow!("camera lost"))?;
        let gpu = &ws.win.gpu;
        // Re-bakes a switch made due, within the frame's bake budget.
        let mut rebaking = false;
        if let Some(rebaker) = self.rebaker.as_mut() {
            let (world, assets, settings) = (&self.scene.world, &self.scene.assets, &self.scene.settings);
            rebaking = rebaker.busy(&ws.renderer, world, assets, settings);
            rebaker.run(&mut ws.renderer, gpu, world, assets, settings, settings.bake.budget_ms)?;
        }
        if rebaking {
            self.rebake_frame_ms_max = self.rebake_frame_ms_max.max(wall_dt as f64 * 1e3);
        }
        let cpu = ws.renderer.render(
            gpu,
            &self.scene.world,
            &self.scene.assets,
            &self.scene.settings,
            &view,
            FrameOutput {
                view: &target,
                format: ws.win.config.format,
                size: extent,
            },
        )?;
        let gpu_times = ws.renderer.take_gpu_times(gpu);
        ws.hud.record(wall_dt as f64 * 1e3, cpu, gpu_times);
        let status = GameStatus {
            settings: &self.scene.settings,
            hunt: &self.hunt,
            day: self.scene.world.query::<&DayCycle>().iter().next().copied(),
            mode: self.player.controller.mode,
            scripted: self.path.is_some(),
            grabbed: self.grabbed,
            hint: self
                .player
                .switch_in_reach(&self.scene.world)
                .map(|r| r.hint()),
            rebakes_done: self.rebaker.as_ref().map_or(0, |r| r.rebakes_done),
            rebake_frame_ms_max: self.rebake_frame_ms_max,
        };
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("hud") });
        let hud_target = ws.win.ui_view(&frame);
        let output = ws.egui.run(&ws.win.window, |ctx| ws.hud.ui(ctx, &status));
        ws.egui.paint(gpu, &mut encoder, &hud_target, extent, None, output);
        gpu.queue.submit([encoder.finish()]);

        self.frames += 1;
        let last = self.args.frames.is_some_and(|n| self.frames >= n);
        if last {
            if let Some(path) = &self.args.screenshot {
                save_screenshot(ws, &frame, &self.scene, &view, path)?;
            }
        }
        ws.win.window.pre_present_notify();
        ws.win.gpu.queue.present(frame);
        if last {
            println!("hud: {}", ws.hud.report(self.frames, &status));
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
        self.player.controller.mouse_look = grab;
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
        None => ws.renderer.render_image(
            &ws.win.gpu,
            &scene.world,
            &scene.assets,
            &scene.settings,
            view,
            ws.win.extent(),
        )?,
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
            Some(ws) => ws.egui.on_event(&ws.win.window, &event) && ws.hud.visible,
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
                self.player.controller.release_all();
                self.scrub = 0.0;
                self.set_grab(false);
            }
            WindowEvent::KeyboardInput { event, .. } => {
                let PhysicalKey::Code(code) = event.physical_key else {
                    return;
                };
                let pressed = event.state == ElementState::Pressed;
                match code {
                    // Esc first lets the cursor go, then quits.
                    KeyCode::Escape if pressed && self.grabbed => self.set_grab(false),
                    KeyCode::Escape if pressed => event_loop.exit(),
                    KeyCode::KeyF if pressed && !event.repeat => {
                        let mode = match self.player.controller.mode {
                            Mode::Walk => Mode::Fly,
                            Mode::Fly => Mode::Walk,
                        };
                        self.player.controller.set_mode(mode);
                        if mode == Mode::Fly {
                            self.set_grab(false);
                        }
                    }
                    // E switches when walking within reach; flying, it is the controller's "up".
                    KeyCode::KeyE
                        if pressed
                            && !event.repeat
                            && self.path.is_none()
                            && self.player.controller.mode == Mode::Walk
                            && self.player.switch_in_reach(&self.scene.world).is_some() =>
                    {
                        let (world, assets) = (&mut self.scene.world, &self.scene.assets);
                        self.player.switch_nearest(world, assets, self.rebaker.as_mut());
                    }
                    KeyCode::KeyT if pressed && !event.repeat => {
                        for day in self.scene.world.query_mut::<&mut DayCycle>() {
                            day.paused = !day.paused;
                        }
                    }
                    KeyCode::BracketLeft | KeyCode::BracketRight => {
                        let dir = if code == KeyCode::BracketLeft { -1.0 } else { 1.0 };
                        if pressed {
                            self.scrub = dir;
                        } else if self.scrub == dir {
                            self.scrub = 0.0;
                        }
                    }
                    KeyCode::F1 if pressed && !event.repeat => {
                        if let Some(ws) = self.window.as_mut() {
                            ws.hud.visible = !ws.hud.visible;
                        }
                    }
                    code if pressed && !event.repeat && digit(code).is_some() => {
                        // The HUD's rows, numbered from 1 (engine::settings::SETTINGS).
                        self.scene.settings.toggle_hud_setting(digit(code).unwrap_or(0));
                    }
                    KeyCode::F2 if pressed && !event.repeat => {
                        if let Some(ws) = self.window.as_mut() {
                            ws.profiling = !ws.profiling;
                            ws.renderer.set_profiling(&ws.win.gpu, ws.profiling);
                        }
                    }
                    _ if !consumed => self.player.controller.key(code, pressed),
                    _ => {}
                }
            }
            WindowEvent::MouseInput { state, button, .. } if !consumed => {
                let pressed = state == ElementState::Pressed;
                if pressed && self.player.controller.mode == Mode::Walk && !self.grabbed && self.path.is_none() {
                    self.set_grab(true);
                    return;
                }
                match button {
                    MouseButton::Left => self.player.controller.mouse_button(true, pressed),
                    MouseButton::Right => self.player.controller.mouse_button(false, pressed),
                    _ => {}
                }
            }
            WindowEvent::MouseWheel { delta, .. } if !consumed => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.player.controller.scroll(lines);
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
            self.player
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

/// The number keys 1 to 9, as numbers.
fn digit(code: KeyCode) -> Option<usize> {
    use KeyCode::*;
    [Digit1, Digit2, Digit3, Digit4, Digit5, Digit6, Digit7, Digit8, Digit9]
        .iter()
        .position(|&d| d == code)
        .map(|i| i + 1)
}
