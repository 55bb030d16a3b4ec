//! `game edit`: the level designer's editor. A window with egui panels (`ui.rs`) around
//! the 3D viewport; edits change the scene document (`document.rs`) and the world is
//! rebuilt from it at once (`state.rs`). Static edits mark the probes they affect stale;
//! "Re-bake" bakes them a few steps per frame (`Renderer::bake_step`) so the UI stays
//! live, then writes the bakes where `play` finds them. Ctrl+S saves atomically.
//!
//! Per frame: UI (with last frame's viewport image) → world rebuild if edited → bake
//! steps → viewport render at the panel's size → debug image → egui over the surface.
//! Viewport camera: the right mouse button looks and, held, lets WASD/QE fly (unless a
//! text field has focus); the wheel dollies over the view; a left click picks, a left
//! drag on a handle moves, turns or scales the selection (W, E, R pick which) or drags
//! a probe's box face or bake point.

mod bakes;
mod create;
mod document;
mod fields;
mod handles;
mod inspector;
mod parts;
mod paths;
mod screen;
mod side_panels;
mod state;
#[cfg(test)]
mod tests;
mod ui;
mod viewport;
mod widgets;

pub use state::{DebugImage, Editor};
pub use ui::editor_ui;
pub use viewport::Viewport;

use crate::app::egui_layer::EguiLayer;
use crate::app::window::WindowGpu;
use crate::{scene_path, EditArgs};
use anyhow::{anyhow, Context, Result};
use bakes::{follow_rebuild, run_bake_steps, run_preview_bakes, run_relights, PreviewBakes};
use engine::components::Transform;
use engine::render::{CameraView, FrameOutput, Renderer};
use game::play::controller::CameraController;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::ActiveEventLoop;
use winit::keyboard::PhysicalKey;
use winit::window::WindowId;

/// The viewport's colour format: egui expects gamma-encoded texels in a non-sRGB texture
/// (the tone-mapping pass encodes for such a target).
const VIEWPORT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

pub fn run(args: EditArgs) -> Result<()> {
    let path = scene_path(&args.scene)?;
    let mut editor = Editor::open(&path)?;
    if let Some(name) = &args.select {
        if editor.index_of(name).is_none() {
            return Err(crate::app::bad_input::BadInput(format!(
                "{}: no entity named `{name}` to select",
                path.display()
            ))
            .into());
        }
        editor.selected = Some(name.clone());
    }
    editor.debug_view = args.view;
    editor.debug_image = match args.image.as_deref() {
        None => DebugImage::None,
        Some("shadow-map") => DebugImage::ShadowMap,
        Some(probe) => {
            let names: Vec<String> = engine::components::scene_probes(&editor.scene.world)
                .into_iter()
                .map(|(_, p)| p.name)
                .collect();
            if !names.iter().any(|n| n == probe) {
                return Err(anyhow!(
                    "{}: --image takes `shadow-map` or a probe ({}), not `{probe}`",
                    path.display(),
                    names.join(", ")
                ));
            }
            DebugImage::ProbeFaces(probe.to_string())
        }
    };
    let start = editor
        .scene
        .camera(None)
        .and_then(|c| editor.scene.world.get::<&Transform>(c).ok().map(|t| *t))
        .unwrap_or_else(|| {
            engine::scene::framing_transform(&editor.scene.bounds(), &screen::viewport_camera(), 16.0 / 9.0)
        });
    let mut app = App {
        camera: CameraController::from_transform(&start, 5.0),
        editor,
        args,
        window: None,
        viewport: Viewport::default(),
        frames: 0,
        last_frame: Instant::now(),
        error: None,
    };
    crate::app::window::run_event_loop(&mut app)?;
    app.error.map_or(Ok(()), Err)
}

struct ViewportTarget {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    id: egui::TextureId,
}

struct EditorWindow {
    win: WindowGpu,
    renderer: Renderer,
    egui: EguiLayer,
    target: Option<ViewportTarget>,
    /// The world generation the renderer's uploads belong to.
    generation: u64,
    title: String,
    /// The debug image shown, and what it was made from (kind, bakes done).
    debug: Option<(egui::TextureHandle, DebugImage, usize)>,
    previews: PreviewBakes,
}

struct App {
    args: EditArgs,
    editor: Editor,
    camera: CameraController,
    window: Option<EditorWindow>,
    viewport: Viewport,
    frames: u64,
    last_frame: Instant,
    error: Option<anyhow::Error>,
}

impl App {
    fn create_window(&mut self, event_loop: &ActiveEventLoop) -> Result<EditorWindow> {
        let title = self.editor.title();
        let win = WindowGpu::create(event_loop, &title, self.args.size)?;
        let scene = &self.editor.scene;
        let mut renderer = Renderer::new(&win.gpu, VIEWPORT_FORMAT, &scene.settings)?;
        // Load the bakes from disk (or bake them) like `play`; from here on they match.
        crate::app::session::sync_bakes(
            &mut renderer,
            &win.gpu,
            scene,
            &engine::render::probes::cache::bake_dir(&scene.path),
            false,
        )?;
        for (entity, probe) in engine::components::scene_probes(&scene.world) {
            if let Some(seen) = renderer.seen(entity) {
                self.editor.mark_baked(&probe.name, seen.clone());
            }
        }
        let egui = EguiLayer::new(&win.window, &win.gpu.device, win.ui_format());
        Ok(EditorWindow {
            generation: self.editor.scene_generation,
            win,
            renderer,
            egui,
            target: None,
            title,
            debug: None,
            previews: PreviewBakes::default(),
        })
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let Some(ew) = self.window.as_mut() else { return Ok(()) };
        let Some(frame) = ew.win.acquire()? else {
            return Ok(()); // minimised or reconfigured: skip
        };
        let now = Instant::now();
        let dt = (now - self.last_frame).as_secs_f32();
        self.last_frame = now;
        self.camera.update(dt, std::iter::empty());

        // 1. The panels (they edit the document; the world is rebuilt inside).
        let (editor, viewport) = (&mut self.editor, &mut self.viewport);
        let output = ew
            .egui
            .run(&ew.win.window, |ctx| ctx.root_ui(|ui| editor_ui(ui, editor, viewport)));
        if self.editor.quit {
            event_loop.exit();
        }
        if let Some(t) = self.viewport.camera_request.take() {
            self.camera = CameraController::from_transform(&t, 5.0);
        }
        let title = self.editor.title();
        if title != ew.title {
            ew.win.window.set_title(&title);
            ew.title = title;
        }
        let gpu = &ew.win.gpu;

        // 2. A rebuilt world: new assets to upload, probes to re-slot (a change of shape
        //    reallocates the atlas, whose bakes are then gone).
        if ew.generation != self.editor.scene_generation {
            ew.generation = self.editor.scene_generation;
            follow_rebuild(&mut ew.renderer, gpu, &mut self.editor);
        }

        // 3. Relights for edited lights, a few steps of the re-bake, or of a previewed
        //    switch state's re-bakes.
        run_relights(&mut self.editor, &mut ew.renderer, gpu)?;
        run_bake_steps(&mut self.editor, &mut ew.renderer, gpu)?;
        run_preview_bakes(&mut ew.previews, &self.editor, &mut ew.renderer, gpu)?;

        // 4. The viewport at the size of its panel.
        let ppp = ew.egui.context.pixels_per_point();
        if let Some(rect) = self.viewport.rect {
            let size = (
                (rect.width() * ppp).round() as u32,
                (rect.height() * ppp).round() as u32,
            );
            if size.0 >= 8 && size.1 >= 8 {
                let target = viewport_target(ew, size);
                let view = CameraView::new(
                    &screen::viewport_camera(),
                    &engine::components::GlobalTransform(self.camera.transform().matrix()),
                    size.0 as f32 / size.1 as f32,
                );
                let scene = &self.editor.scene;
                let mut settings = scene.settings;
                settings.debug_view = self.editor.debug_view;
                let times = ew.renderer.render(
                    &ew.win.gpu,
                    scene.by_ref().with_settings(&settings),
                    &view,
                    FrameOutput {
                        view: &target.1,
                        format: VIEWPORT_FORMAT,
                        size,
                    },
                )?;
                self.editor.planar_views = times.planar_views;
                self.viewport.texture = Some(target.0);
                self.viewport.view = Some(view);
            }
        }

        // 5. The debug image, remade when asked for another or after a bake.
        update_debug_image(ew, &self.editor, &mut self.viewport)?;

        // 6. egui over the surface.
        let gpu = &ew.win.gpu;
        let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("editor ui"),
        });
        let ui_view = ew.win.ui_view(&frame);
        let background = wgpu::Color {
            r: 0.02,
            g: 0.02,
            b: 0.025,
            a: 1.0,
        };
        ew.egui
            .paint(gpu, &mut encoder, &ui_view, ew.win.extent(), Some(background), output);
        gpu.queue.submit([encoder.finish()]);

        self.frames += 1;
        let last = self.args.frames.is_some_and(|n| self.frames >= n);
        if last {
            if let Some(path) = &self.args.screenshot {
                let image = ew
                    .win
                    .read_frame(&frame)?
                    .ok_or_else(|| anyhow!("the window surface cannot be read back for a screenshot"))?;
                image
                    .save(path)
                    .with_context(|| format!("writing {}", path.display()))?;
                println!("wrote {}", path.display());
            }
        }
        ew.win.window.pre_present_notify();
        gpu.queue.present(frame);
        if last {
            event_loop.exit();
        }
        Ok(())
    }
}

/// The viewport's render target at `size`, (re)made when the size changes; its egui id
/// and view.
fn viewport_target(ew: &mut EditorWindow, size: (u32, u32)) -> (egui::TextureId, wgpu::TextureView) {
    let current = ew
        .target
        .as_ref()
        .is_some_and(|t| (t.texture.width(), t.texture.height()) == size);
    if !current {
        let texture = engine::render::target::texture_2d(
            &ew.win.gpu.device,
            "editor viewport",
            size,
            VIEWPORT_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let view = texture.create_view(&Default::default());
        let id = ew
            .egui
            .register_texture(&ew.win.gpu.device, &view, ew.target.as_ref().map(|t| t.id));
        ew.target = Some(ViewportTarget { texture, view, id });
    }
    let t = ew.target.as_ref().expect("just made");
    (t.id, t.view.clone())
}

fn update_debug_image(ew: &mut EditorWindow, editor: &Editor, viewport: &mut Viewport) -> Result<()> {
    let wanted = editor.debug_image.clone();
    let bakes = ew.renderer.bakes_done();
    if wanted == DebugImage::None {
        ew.debug = None;
        viewport.debug_texture = None;
        return Ok(());
    }
    let current = ew
        .debug
        .as_ref()
        .is_some_and(|(_, kind, done)| *kind == wanted && (*done == bakes || wanted == DebugImage::ShadowMap));
    if !current || wanted == DebugImage::ShadowMap {
        let gpu = &ew.win.gpu;
        let image = match &wanted {
            DebugImage::ProbeFaces(name) => {
                let probes = engine::components::scene_probes(&editor.scene.world);
                let Some(slot) = probes.iter().position(|(_, p)| &p.name == name) else {
                    viewport.debug_texture = None;
                    return Ok(());
                };
                crate::commands::headless::probe_cross(&ew.renderer, gpu, slot as u32, editor.scene.settings.exposure)?
            }
            DebugImage::ShadowMap => shadow_map_image(&ew.renderer, gpu)?,
            DebugImage::None => unreachable!("handled above"),
        };
        let color =
            egui::ColorImage::from_rgba_unmultiplied([image.width() as usize, image.height() as usize], image.as_raw());
        let handle = match ew.debug.take() {
            Some((mut handle, _, _)) => {
                handle.set(color, egui::TextureOptions::LINEAR);
                handle
            }
            None => ew
                .egui
                .context
                .load_texture("editor debug image", color, egui::TextureOptions::LINEAR),
        };
        ew.debug = Some((handle, wanted, bakes));
    }
    if let Some((handle, _, _)) = &ew.debug {
        let size = handle.size();
        viewport.debug_texture = Some((handle.id(), [size[0] as f32, size[1] as f32]));
    }
    Ok(())
}

/// The first shadow map as grey levels, stretched over the depths it holds (near dark).
fn shadow_map_image(renderer: &Renderer, gpu: &engine::gpu::Gpu) -> Result<image::RgbaImage> {
    let (w, h, depths) = renderer.read_shadow_map(gpu, 0)?;
    let written: Vec<f32> = depths.iter().copied().filter(|d| *d < 1.0).collect();
    let lo = written.iter().copied().fold(1.0f32, f32::min);
    let hi = written.iter().copied().fold(0.0f32, f32::max).max(lo + 1e-6);
    // 512 px is plenty to look at; sample the map down to it.
    let step = (w / 512).max(1);
    let (ow, oh) = (w / step, h / step);
    Ok(image::RgbaImage::from_fn(ow, oh, |x, y| {
        let d = depths[((y * step) * w + x * step) as usize];
        let v = if d >= 1.0 {
            255
        } else {
            (((d - lo) / (hi - lo)) * 230.0) as u8
        };
        image::Rgba([v, v, v, 255])
    }))
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        match self.create_window(event_loop) {
            Ok(ew) => {
                ew.win.window.request_redraw();
                self.window = Some(ew);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(ew) = self.window.as_mut() else { return };
        ew.egui.on_event(&ew.win.window, &event);
        let typing = ew.egui.context.egui_wants_keyboard_input();
        match event {
            WindowEvent::CloseRequested => {
                ui::request_quit(&mut self.editor);
                if self.editor.quit {
                    event_loop.exit();
                }
            }
            WindowEvent::Resized(size) => ew.win.resize(size),
            WindowEvent::Focused(false) => self.camera.release_all(),
            // Fly keys while the right button looks (W, E, R pick the handles otherwise);
            // releases always reach the camera, so no key stays held.
            WindowEvent::KeyboardInput { event, .. } if !typing => {
                if let PhysicalKey::Code(code) = event.physical_key {
                    let pressed = event.state == ElementState::Pressed;
                    if self.viewport.looking || !pressed {
                        self.camera.key(code, pressed);
                    }
                }
            }
            // The viewport takes the right button (look) and the wheel even though egui
            // reports the pointer as its own there.
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Right,
                ..
            } => {
                let pressed = state == ElementState::Pressed;
                if !pressed || self.viewport.hovered {
                    self.camera.mouse_button(false, pressed);
                    self.viewport.looking = pressed;
                    if !pressed {
                        self.camera.release_all();
                    }
                }
            }
            WindowEvent::MouseWheel { delta, .. } if self.viewport.hovered => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.camera.scroll(lines);
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.redraw(event_loop) {
                    self.error = Some(e);
                    event_loop.exit();
                }
            }
            _ => {}
        }
    }

    fn device_event(
        &mut self,
        _event_loop: &ActiveEventLoop,
        _id: winit::event::DeviceId,
        event: winit::event::DeviceEvent,
    ) {
        if let winit::event::DeviceEvent::MouseMotion { delta } = event {
            self.camera
                .mouse_motion(engine::glam::Vec2::new(delta.0 as f32, delta.1 as f32));
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(ew) = &self.window {
            ew.win.window.request_redraw();
        }
    }
}
